hda: 1
name: both methods offered for modes 1 and 2 on a short mesh
beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082, boundary: clamped-free}
mesh: {elements: 12}
analysis: {modes: 2}
patches:
  - method: cld
    span: [0.38, 0.64]
    core: {material: ISD112, thickness: 0.254 mm}
    constraining: {material: Al-6082, thickness: 0.25 mm}
design:
  targets: [1, 2]
  rulebook: paper-2020
  budget: transducer
  methods:
    cld: {cores: [ISD112, C-1002-01], constraining: {material: Al-6082, thickness: [0.25 mm]}}
    piezo-ad: {transducers: [P-876.A12]}
