# The paper cantilever with a slow amplifier: a first-order low-pass at 200 Hz
# (below mode 3 at 351 Hz).  Its lag costs the PPF loop on mode 3 most of its
# damping, so passive CLD wins there while modes 2 and 1 stay active: the
# design comes out hybrid (§3.3, §5.1).
hda: 1
name: Paper cantilever, slow amplifier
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
  temperature: 20 degC
  force_at: 0.02
  response_at: 1.0
  band: [1 Hz, 1000 Hz]
design:
  targets: [1, 2, 3]
  rulebook: paper-2020
  budget: transducer              # per-patch mass: the AD transducer's (§3.3)
  amplitude: {1: 1 mm, 2: 0.3 mm} # expected tip amplitude per mode (saturation, §3.3)
  methods:
    cld:
      cores: [ISD113, ISD112, C-1002-01, C-1002-03]
      constraining: {material: Al-6082, thickness: [0.25 mm, 0.5 mm, 1 mm]}
    piezo-ad:
      transducers: [P-876.A12]
      amplifier: {bandwidth: 200 Hz, v_max: 100 V}
    acld:                         # core under a piezo plate, PPF (THEORY §11)
      amplifier: {bandwidth: 200 Hz, v_max: 100 V}
