hda: 1
name: design for mode 2 on a short mesh
beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082, boundary: clamped-free}
mesh: {elements: 12}
analysis: {modes: 2}
design:
  targets: [2]
  rulebook: paper-2020
  budget: 8 g
  methods:
    cld: {cores: [ISD112], constraining: {material: Al-6082, thickness: [0.25 mm]}}
