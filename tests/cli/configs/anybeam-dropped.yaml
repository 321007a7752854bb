# Issue 9: pinned-pinned, measured next to mode 2's node at mid-span: mode 2's
# AD patch shows no half-power peak, is left out, and the -o layout must not
# hold it (a stale layout text once kept it).
hda: 1
name: Pinned-pinned, response near a node of mode 2
beam:
  length: 0.254237
  width: 60 mm
  thickness: 0.7971 mm
  material: steel
  boundary: pinned-pinned
mesh: {elements: 40}
analysis:
  modes: 2
  force_at: 0.576
  response_at: 0.5301
  band: [0.01 Hz, 100 kHz]
design:
  targets: [1, 2]
  budget: transducer
  amplitude: {1: 1.66 mm, 2: 1.732 mm}
  methods:
    cld: {cores: [ISD112, C-1002-01], constraining: {material: Al-6082, thickness: [0.25 mm, 0.5 mm]}}
    piezo-ad: {}
