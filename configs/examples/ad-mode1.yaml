# Active damping of the paper cantilever's first mode (paper §3.3): a PI
# P-876.A12 actuator on the top face and a second one as sensor on the bottom
# face over x/L 0.06-0.26 (Table 9), PPF with the numerical settings of
# Table 8, through an amplifier with a 2 kHz first-order low-pass and the
# transducer's +-100 V.  `hda analyze` reports the controller, gain margin,
# closed-loop poles, half-power loss factor (Table 4: 0.12), the tip amplitude
# at which the actuator saturates (Table 6: 1.7 mm) and the voltages per mm of
# tip amplitude (Table 10).
hda: 1
name: Paper cantilever, AD on mode 1 (Table 8 settings)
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
    controller: {law: ppf, mode: 1, cutoff: 23.8 Hz, gain: 4, damping: 0.3}
    amplifier: {gain: 1, bandwidth: 2 kHz, order: 1, v_max: 100 V, delay: 0 s}
