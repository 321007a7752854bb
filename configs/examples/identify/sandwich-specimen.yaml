# An ASTM E756 sandwich specimen: two equal aluminium beams bonded by the
# viscoelastic core under test, clamped through all its layers.  `hda
# identify` gives the core's G' and eta at each measured resonance by the
# standard's closed forms and by inverting hda's model, then a master curve.
# The points come from a CSV: hda identify --measured sandwich.csv this file.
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
