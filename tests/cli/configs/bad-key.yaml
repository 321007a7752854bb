hda: 1
beam:
  length: 286.8 mm
  width: 40 mm
  thickness: 2 mm
  material: Al-6082
  boundary: clamped-free
analysis:
  modez: 4
