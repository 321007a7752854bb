# The experiment of the paper's §4, passive: 3M 2552 foil over most of the beam
# ("the performance of full CLD coverage is high").  See experiment-2020.yaml.
hda: 1
name: Experiment 2020, passive (3M 2552 foil)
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
  - method: cld
    span: [0.06, 0.92]                # Table 9, passive
    core: {material: 3M-2552-core, thickness: 0.127 mm}
    constraining: {material: 3M-2552-foil, thickness: 0.254 mm}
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
