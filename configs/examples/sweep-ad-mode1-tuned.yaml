# Paper Fig. 13 (section 3.1.2) with the controller tuned at every length, as
# App. L tunes it: cut-off, gain and damping for the largest half-power loss
# factor while the peak of mode 1 moves by at most 2 % (piezo-ad's
# max_shift).  Otherwise sweep-ad-mode1.yaml; docs/sweeps.md runs
#   hda sweep --param length --anchor start --from 0.04 --to 0.5 --points 24 \
#       --modes 1 configs/examples/sweep-ad-mode1-tuned.yaml
hda: 1
name: Fig. 13, AD patch for mode 1, PPF tuned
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
    target: 1
    transducer: P-876.A12
    actuator: top
    sensor: bottom
    controller: {law: ppf, mode: 1, tune: true}
    amplifier: {gain: 1, bandwidth: 2 kHz, order: 1, v_max: 100 V}
