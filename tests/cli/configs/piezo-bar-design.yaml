# Issue 9's free-free aluminium bar, 400 x 40 x 4 mm, one P-876.A12 on mode 1:
# the PPF gain came out at 2.6e-6 and eta 0.0016 (below the open loop's).
hda: 1
name: Free-free bar 400 x 40 x 4 mm
beam: {length: 400 mm, width: 40 mm, thickness: 4 mm, material: Al-6082,
       boundary: free-free}
mesh: {elements: 120}
analysis: {modes: 3, temperature: 20 degC, force_at: 0.02, response_at: 1.0,
           band: [1 Hz, 1000 Hz]}
design:
  targets: [1]
  rulebook: paper-2020
  budget: transducer
  methods:
    piezo-ad:
      transducers: [P-876.A12]
