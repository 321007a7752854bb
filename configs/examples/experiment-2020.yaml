# The experiment of the paper's §4: the cantilever of §3 with P-876.A12
# transducers driven through PiezoDrive BD300 amplifiers, and 3M 2552 damping
# foil as the passive treatment.  The layout is the hybrid of Table 7: AD on
# mode 1 at its Table 9 span, CLD (the foil) on mode 2.  Compare with
# experiment-2020-active.yaml (AD on modes 1 and 2) and
# experiment-2020-passive.yaml (the foil only).  `hda design` on this file
# designs for modes 1 and 2 with the foil as the only core.
#
# The BD300's current limit gives f_max = sqrt(2) I_rms / (pi V_pp C), about
# 180 Hz at 300 Vpp into 90 nF (THEORY.md 9): modelled as a first-order
# low-pass at 180 Hz, the slow hardware that lowers AD on mode 2 (Table 7).
hda: 1
name: Experiment 2020, hybrid (AD mode 1, CLD mode 2)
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
  - method: cld
    target: 2
    span: [0.28, 0.72]                # Table 9, hybrid: the foil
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
