# Issue 9: a free-free aluminium bar with one P-876.A12 patch target.
hda: 1
name: Free-free aluminium bar
beam: {length: 400 mm, width: 40 mm, thickness: 4 mm, material: Al-6082, boundary: free-free}
mesh: {elements: 80}
analysis: {modes: 2, force_at: 0.0, response_at: 1.0, band: [1 Hz, 3000 Hz]}
design:
  targets: [1]
  budget: transducer
  methods:
    piezo-ad: {transducers: [P-876.A12]}
