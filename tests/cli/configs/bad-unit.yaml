hda: 1
beam:
  length: 286.8 mm
  width: 40 Hz
  thickness: 2 mm
  material: Al-6082
  boundary: clamped-free
