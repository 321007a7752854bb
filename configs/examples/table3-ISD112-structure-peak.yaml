# Paper Table 3 (section 3.1.1): phi_system of mode 2 of the example
# cantilever, core ISD112 (0.254 mm, Table 2) under 0.5 mm of Al-6082;
# 25 % of the beam centred on the structure's mode-2
# strain-energy peak, x/L 0.533 on the bare beam (Fig. 8c; hda_mode_lobes at
# 120 elements, 0.529 analytically).
# docs/cld-table3.md holds the table; tests/unit/test_cld.c computes it.
hda: 1
name: Table 3, ISD112, structure-peak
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
patches:
  - method: cld
    span: [0.408, 0.658]
    core: {material: ISD112, thickness: 0.254 mm}
    constraining: {material: Al-6082, thickness: 0.5 mm}
