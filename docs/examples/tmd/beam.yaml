# The paper's cantilever with a tuned mass damper at its tip, tuned to mode 1
# (the plugin guide's point-device example; method: tmd needs the tmd plugin
# loaded, e.g. hda --plugin-dir DIR, where DIR holds tmd.so).
hda: 1
name: Cantilever with a tuned mass damper
beam:
  length: 286.8 mm
  width: 40 mm
  thickness: 2 mm
  material: Al-6082
  boundary: clamped-free
mesh:
  elements: 120
analysis:
  modes: 4
  force_at: 0.02
  response_at: 1.0
  band: [1 Hz, 1000 Hz]
patches:
  - method: tmd
    at: 1.0            # x/L: the tip, where mode 1 moves most
    mass: 0.8 g        # about 5 % of mode 1's modal mass there (15.5 g)
    tune: 1            # Den Hartog's optimum for mode 1
