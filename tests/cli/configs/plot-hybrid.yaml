# A hybrid layout for the plot tests: CLD on the second mode's peak, active
# damping of the first mode near the root (actuator on top, sensor below).
hda: 1
name: Plot test, hybrid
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
patches:
  - method: cld
    target: 2
    span: [0.38, 0.64]
    core: {material: ISD112, thickness: 0.254 mm}
    constraining: {material: Al-6082, thickness: 0.5 mm}
  - method: piezo-ad
    span: [0.06, 0.26]
    transducer: P-876.A12
    actuator: top
    sensor: bottom
    controller: {law: ppf, mode: 1, cutoff: 23.8 Hz, gain: 4, damping: 0.3}
    amplifier: {gain: 1, bandwidth: 2 kHz, order: 1, v_max: 100 V}
