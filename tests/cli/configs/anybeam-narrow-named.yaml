# Issue 9: a 30 mm wide bar with only the 35 mm P-876.A12 allowed.
hda: 1
name: Narrow bar, wide transducer named
beam: {length: 400 mm, width: 30 mm, thickness: 3 mm, material: Al-6082, boundary: clamped-free}
mesh: {elements: 80}
analysis: {modes: 3, force_at: 0.05, response_at: 1.0, band: [1 Hz, 2000 Hz]}
design:
  targets: [1, 2]
  budget: transducer
  methods:
    cld: {}
    piezo-ad: {transducers: [P-876.A12]}
