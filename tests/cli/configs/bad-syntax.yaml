hda: 1
beam:
  length: [286.8 mm
