# A roller-free beam with a CLD patch at the roller: two rigid modes (the
# axial translation and the rotation about the roller) below the bending
# modes, which every command must step over.
hda: 1
name: Roller-free beam with a CLD patch
beam:
  length: 286.8 mm
  width: 40 mm
  thickness: 2 mm
  material: Al-6082
  boundary: roller-free
mesh:
  elements: 80
analysis:
  modes: 3
  force_at: 0.13
  response_at: 1.0
  band: [5 Hz, 1500 Hz]
patches:
  - method: cld
    span: [0, 0.3]
    core: {material: ISD112, thickness: 0.254 mm}
    constraining: {material: Al-6082, thickness: 0.5 mm}
