# A cantilever fully covered by a CLD patch and clamped through all layers,
# as ASTM E756 sandwich specimens are: the clamp holds the constraining
# layer's u_c too (clamp_holds: all; base holds w, theta and u_b only).
hda: 1
name: Cantilever sandwich clamped through all layers
beam:
  length: 286.8 mm
  width: 40 mm
  thickness: 2 mm
  material: Al-6082
  boundary: clamped-free
  clamp_holds: all
mesh:
  elements: 160
analysis:
  modes: 3
  band: [2 Hz, 1000 Hz]
patches:
  - method: cld
    span: [0, 1]
    core: {material: ISD112, thickness: 0.254 mm}
    constraining: {material: Al-6082, thickness: 0.5 mm}
