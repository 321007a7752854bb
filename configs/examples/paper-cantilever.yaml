# The cantilever of the paper's §3 (THEORY.md §8): an aluminium beam
# 286.8 x 40 x 2 mm, clamped at x = 0, disturbed near the root and measured at
# the tip.  `hda design` chooses the damping for the first three modes.
hda: 1
name: Paper example cantilever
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
      amplifier: {bandwidth: 2 kHz, v_max: 100 V}
    acld:                         # core under a piezo plate, PPF (THEORY §11)
      amplifier: {bandwidth: 2 kHz, v_max: 100 V}
