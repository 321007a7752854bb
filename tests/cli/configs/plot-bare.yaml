# A bare cantilever for the plot tests: two modes, a short band.
hda: 1
name: Plot test, bare cantilever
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
