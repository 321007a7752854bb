# A bare pinned-pinned beam measured on its right support: x/L = 1 holds
# w = 0, so the response there is zero (status 2, located at response_at).
# The tests rewrite line 10 (the boundary) and line 13 (the point).
hda: 1
beam:
  length: 286.8 mm
  width: 40 mm
  thickness: 2 mm
  material: Al-6082
  boundary: pinned-pinned
analysis:
  modes: 2
  response_at: 1.0
  band: [5 Hz, 1000 Hz]
