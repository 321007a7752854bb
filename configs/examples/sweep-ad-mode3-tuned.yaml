# Paper Fig. 12 (section 3.1.2) with the controller tuned at every length
# (App. L: cut-off, gain, damping for the largest half-power loss factor with
# the peak moved by at most 2 %).  Otherwise sweep-ad-mode3.yaml;
# docs/sweeps.md runs
#   hda sweep --param length --from 0.04 --to 0.5 --points 24 --modes 3 \
#       configs/examples/sweep-ad-mode3-tuned.yaml
hda: 1
name: Fig. 12, AD patch for mode 3, PPF tuned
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
    span: [0.608, 0.808]
    target: 3
    transducer: P-876.A12
    actuator: top
    sensor: bottom
    controller: {law: ppf, mode: 3, tune: true}
    amplifier: {gain: 1, bandwidth: 2 kHz, order: 1, v_max: 100 V}
