# A clamped-clamped steel beam 600 x 50 x 3 mm for hda optimize's study
# (docs/optimize.md): modes 1 and 3 both peak at mid-span, so the rules must
# fit their patches side by side, and heavier CLD patches (20 g) compete
# with the piezo transducer.
hda: 1
name: Clamped-clamped steel beam
beam:
  length: 600 mm
  width: 50 mm
  thickness: 3 mm
  material: steel
  boundary: clamped-clamped
mesh:
  elements: 120
analysis:
  modes: 4
  temperature: 20 degC
  force_at: 0.13
  response_at: 0.37
  band: [1 Hz, 2000 Hz]
design:
  targets: [1, 2, 3]
  rulebook: paper-2020
  budget: 20 g
  amplitude: {1: 1 mm, 2: 0.3 mm}
  methods:
    cld:
      cores: [ISD113, ISD112, C-1002-01, C-1002-03]
      constraining: {material: Al-6082, thickness: [0.25 mm, 0.5 mm, 1 mm]}
    piezo-ad:
      transducers: [P-876.A12]
      amplifier: {bandwidth: 2 kHz, v_max: 100 V}
