# The beam and choices of temperature-20C.yaml, designed for the range 0-40
# degC: modes, strain-energy peaks and proposals are found at the range's
# middle (20 degC), and every candidate is ranked by its worst half-power loss
# factor over 5 temperatures from 0 to 40 degC, so that design maximises the
# worst case (docs/user-guide.md, "Designs over a temperature range").
hda: 1
name: Paper cantilever, ISD112 master-curve CLD designed for 0-40 degC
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
  temperature: [0 degC, 40 degC]
  temperature_points: 5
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
