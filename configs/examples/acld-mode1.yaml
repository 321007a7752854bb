# Active constrained layer on the paper cantilever's first mode (THEORY §11):
# a 0.254 mm ISD112 core under a bare PIC255 plate as constraining layer on
# the top face over the AD span of Table 9, a second plate as collocated
# sensor on the bottom, PPF tuned through a 2 kHz first-order amplifier at
# +-100 V.  `hda analyze` reports the three loss factors, the layers' masses
# and strain energies, the tuned controller, its gain margin, a_max and the
# voltages per mm of tip amplitude.
hda: 1
name: Paper cantilever, ACLD on mode 1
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
  - method: acld
    span: [0.06, 0.234]
    transducer: PIC255-plate
    face: top
    sensor: bottom
    core: {material: ISD112, thickness: 0.254 mm}
    controller: {law: ppf, mode: 1, tune: true}
    amplifier: {gain: 1, bandwidth: 2 kHz, order: 1, v_max: 100 V, delay: 0 s}
