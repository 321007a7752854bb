# Active damping of the paper cantilever's first two modes with both PPF
# controllers tuned by hda (paper App. L): cut-off, then gain, then damping
# factor, for the largest half-power loss factor while the target keeps one
# peak, no new peak appears and the target's closed-loop poles and peak move
# by at most max_shift (2 % unless given).  The controllers are tuned from the
# highest target to the lowest (§3.3, App. G).  The design amplitudes are the
# tip amplitudes expected per mode: where one exceeds the amplitude at which
# the actuator reaches v_max (Table 6), the gain is lowered and the lower
# damping is what `hda analyze` reports.
hda: 1
name: Paper cantilever, AD on modes 1 and 2, tuned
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
patches:
  - method: piezo-ad
    span: [0.06, 0.26]
    transducer: P-876.A12
    actuator: top
    sensor: bottom
    controller: {law: ppf, mode: 1, tune: true}
    amplifier: {gain: 1, v_max: 100 V}
  - method: piezo-ad
    span: [0.38, 0.58]
    transducer: P-876.A12
    actuator: top
    sensor: bottom
    controller: {law: ppf, mode: 2, tune: true, max_shift: 0.02}
    amplifier: {gain: 1, v_max: 100 V}
design:
  targets: [1, 2]
  amplitude: {1: 1 mm, 2: 0.4 mm}
