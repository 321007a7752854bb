# The paper cantilever with two CLD patches, one on each face, for the plot
# tests: four FRF curves (bare, each alone, both), three layer names.
hda: 1
name: Plot test, two CLD patches
beam:
  length: 286.8 mm
  width: 40 mm
  thickness: 2 mm
  material: Al-6082
  boundary: clamped-free
mesh:
  elements: 60
analysis:
  modes: 2
  force_at: 0.02
  response_at: 1.0
  band: [5 Hz, 400 Hz]
patches:
  - method: cld
    span: [0.38, 0.64]
    core: {material: ISD112, thickness: 0.254 mm}
    constraining: {material: Al-6082, thickness: 0.5 mm}
  - method: cld
    span: [0.06, 0.26]
    face: bottom
    core: {material: ISD112, thickness: 0.254 mm}
    constraining: {material: Al-6082, thickness: 0.5 mm}
