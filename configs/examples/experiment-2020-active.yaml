# The experiment of the paper's §4, fully active: AD on modes 1 and 2 at their
# Table 9 spans with Table 8's settings, through the 180 Hz BD300 model.
# See experiment-2020.yaml for the set-up.
hda: 1
name: Experiment 2020, active (AD modes 1 and 2)
beam:
  length: 286.8 mm
  width: 40 mm
  thickness: 2 mm
  material: Al-6082
  boundary: clamped-free
mesh:
  elements: 120
analysis:
  modes: 3
  temperature: 20 degC
  force_at: 0.02
  response_at: 1.0
  band: [1 Hz, 250 Hz]
patches:
  - method: piezo-ad
    target: 1
    span: [0.06, 0.26]
    transducer: P-876.A12
    actuator: top
    sensor: bottom
    controller: {law: ppf, mode: 1, cutoff: 24.3 Hz, gain: 4, damping: 0.3}
    amplifier: {gain: 1, bandwidth: 180 Hz, order: 1, v_max: 100 V}
  - method: piezo-ad
    target: 2
    span: [0.38, 0.58]
    transducer: P-876.A12
    actuator: top
    sensor: bottom
    controller: {law: ppf, mode: 2, cutoff: 133.1 Hz, gain: 4, damping: 0.25}
    amplifier: {gain: 1, bandwidth: 180 Hz, order: 1, v_max: 100 V}
design:
  targets: [1, 2]
  rulebook: paper-2020
  budget: transducer
  methods:
    cld:
      cores: [3M-2552-core]
      core_thickness: [0.127 mm]
      constraining: {material: 3M-2552-foil, thickness: [0.254 mm]}
    piezo-ad:
      transducers: [P-876.A12]
      amplifier: {bandwidth: 180 Hz, v_max: 100 V}
    acld:                         # the core under a piezo plate, PPF (THEORY §11)
      cores: [3M-2552-core]
      core_thickness: [0.254 mm]  # two plies of the tape: h_v >= the plate's 0.2 mm
      amplifier: {bandwidth: 180 Hz, v_max: 100 V}
