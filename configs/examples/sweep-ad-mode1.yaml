# Paper Fig. 13 (section 3.1.2): the loss of an active patch for mode 1
# against its length.  The P-876.A12 pair of Table 9 (x/L 0.06-0.26, actuator
# on top, sensor below) under PPF with the numerical settings of Table 8
# (cut-off 23.8 Hz, gain 4, damping 0.3), held fixed while the patch grows
# from x/L 0.06 towards the tip; docs/sweeps.md runs
#   hda sweep --param length --anchor start --from 0.04 --to 0.5 --points 24 \
#       --modes 1 --scale transducers.P-876.A12-stretched.capacitance \
#       configs/examples/sweep-ad-mode1.yaml
# and the same without --scale; sweep-ad-mode1-tuned.yaml re-tunes instead.
hda: 1
name: Fig. 13, AD patch for mode 1, Table 8 PPF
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
transducers:
  # The library's P-876.A12 under its own name, so that a sweep can scale its
  # capacitance with the span (--scale transducers.P-876.A12-stretched.capacitance):
  # piezo-ad spreads a transducer over its patch's span but keeps the
  # datasheet capacitance, which a real ceramic of that length would not have.
  P-876.A12-stretched:
    length: 61 mm
    width: 35 mm
    thickness: 0.5 mm
    ceramic: {length: 50 mm, width: 30 mm, thickness: 0.2 mm, d31: -180 pC/N,
              s11: 16.1e-12 m^2/N, density: 7800 kg/m^3, k31: 0.35, g31: -11.3e-3 V*m/N,
              loss_factor: 0.0125}
    cover: {thickness: 0.15 mm, youngs_modulus: 2.5 GPa, density: 1420 kg/m^3,
            loss_factor: 0.02}
    capacitance: 90 nF
    v_max: 100 V
    source: configs/transducers.yaml, P-876.A12 (PI DuraAct, THEORY.md 8)
patches:
  - method: piezo-ad
    span: [0.06, 0.26]
    target: 1
    transducer: P-876.A12-stretched
    actuator: top
    sensor: bottom
    controller: {law: ppf, mode: 1, cutoff: 23.8 Hz, gain: 4, damping: 0.3}
    amplifier: {gain: 1, bandwidth: 2 kHz, order: 1, v_max: 100 V}
