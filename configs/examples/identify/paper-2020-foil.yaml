# The paper's §4 (Table 7, Table 9): a constant G and eta of the 3M 2552
# foil's core from the numerical passive loss factors of the full-foil
# layout, x/L 0.06 to 0.92 of Table 9.  Two loss factors, two unknowns:
# `hda identify` solves eta_model(mode 1) = 0.073 and eta_model(mode 2) =
# 0.069 for G' and eta of the core (docs/identify.md, "The paper's §4").
hda: 1
name: Experiment 2020, full foil (Table 9 passive)
beam:
  length: 286.8 mm
  width: 40 mm
  thickness: 2 mm
  material: Al-6082
  boundary: clamped-free
mesh:
  elements: 120
analysis:
  modes: 2
  temperature: 20 degC
  band: [1 Hz, 250 Hz]
patches:
  - method: cld
    span: [0.06, 0.92]
    core: {material: 3M-2552-core, thickness: 0.127 mm}
    constraining: {material: 3M-2552-foil, thickness: 0.254 mm}
identify: {patch: 1, layer: core, fit: constant}
measured:                         # Table 7, numerical passive column
  - {mode: 1, temperature: 20 degC, loss_factor: 0.073}
  - {mode: 2, temperature: 20 degC, loss_factor: 0.069}
