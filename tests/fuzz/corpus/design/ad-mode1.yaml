hda: 1
name: active damping of mode 1 on a short mesh
beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082, boundary: clamped-free}
mesh: {elements: 12}
analysis: {modes: 2}
design:
  targets: [1]
  rulebook: paper-2020
  budget: transducer
  amplitude: {1: 1 mm}
  methods:
    piezo-ad: {transducers: [P-876.A12], amplifier: {bandwidth: 2 kHz, v_max: 100 V}}
