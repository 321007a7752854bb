# An ASTM E756 sandwich specimen: two equal aluminium beams bonded by the
# viscoelastic core under test, clamped through all its layers.  `hda
# identify` gives the core's G' and eta at each measured resonance by the
# standard's closed forms and by inverting hda's model, then a master curve.
# The points here are synthetic: hda's own forward model with ISD112-master
# as the core, 1 % noise on the loss factors and 0.1 % on the frequencies
# (tests/unit/test_identify.c makes them; docs/identify.md).
hda: 1
name: Sandwich specimen (ASTM E756)
beam:
  length: 180 mm
  width: 10 mm
  thickness: 1 mm
  material: Al-6082
  boundary: clamped-free
  clamp_holds: all                # the clamp grips both beams and the core
mesh:
  elements: 120
analysis:
  modes: 4
  temperature: 20 degC
  band: [1 Hz, 3 kHz]
patches:
  - method: cld
    span: [0, 1]
    core: {material: ISD112-master, thickness: 0.254 mm}   # nominal: the start only
    constraining: {material: Al-6082, thickness: 1 mm}
identify: {layer: core}
measured:
  - {mode: 1, temperature: 0 degC, bare_frequency: 25.3623 Hz, frequency: 55.2739 Hz, loss_factor: 0.077676}
  - {mode: 2, temperature: 0 degC, bare_frequency: 159.108 Hz, frequency: 297.984 Hz, loss_factor: 0.13439}
  - {mode: 3, temperature: 0 degC, bare_frequency: 445.652 Hz, frequency: 760.19 Hz, loss_factor: 0.13682}
  - {mode: 4, temperature: 0 degC, bare_frequency: 873.421 Hz, frequency: 1367.77 Hz, loss_factor: 0.13385}
  - {mode: 1, temperature: 20 degC, bare_frequency: 25.3704 Hz, frequency: 45.9274 Hz, loss_factor: 0.2457}
  - {mode: 2, temperature: 20 degC, bare_frequency: 158.967 Hz, frequency: 224.83 Hz, loss_factor: 0.27572}
  - {mode: 3, temperature: 20 degC, bare_frequency: 445.356 Hz, frequency: 568.67 Hz, loss_factor: 0.25595}
  - {mode: 4, temperature: 20 degC, bare_frequency: 872.872 Hz, frequency: 1032.07 Hz, loss_factor: 0.20293}
  - {mode: 1, temperature: 40 degC, bare_frequency: 25.404 Hz, frequency: 36.2859 Hz, loss_factor: 0.27971}
  - {mode: 2, temperature: 40 degC, bare_frequency: 159.137 Hz, frequency: 189.137 Hz, loss_factor: 0.20669}
  - {mode: 3, temperature: 40 degC, bare_frequency: 445.679 Hz, frequency: 489.899 Hz, loss_factor: 0.17437}
  - {mode: 4, temperature: 40 degC, bare_frequency: 872.515 Hz, frequency: 925.376 Hz, loss_factor: 0.13054}
