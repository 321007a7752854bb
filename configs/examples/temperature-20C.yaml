# The paper cantilever damped by CLD with the ISD112 master-curve core
# (SDTools data, shifted in temperature by its a_T table), designed at one
# temperature, 20 degC.  Compare temperature-range.yaml, the same beam designed
# for the worst case over 0-40 degC (docs/user-guide.md, "Designs over a
# temperature range").
hda: 1
name: Paper cantilever, ISD112 master-curve CLD designed at 20 degC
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
design:
  targets: [1, 2, 3]
  budget: 8 g
  methods:
    cld:
      cores: [ISD112-master]
      core_thickness: [0.0508 mm, 0.127 mm, 0.254 mm, 0.508 mm]
      constraining: {material: Al-6082, thickness: [0.127 mm, 0.25 mm, 0.5 mm, 1 mm, 1.5 mm]}
