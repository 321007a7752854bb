# Paper Table 3 (section 3.1.1): phi_system of mode 2 of the example
# cantilever, core ISD112 (0.254 mm, Table 2) under 0.5 mm of Al-6082;
# 25 % of the beam at the viscoelastic layer's strain peak,
# x/L 0.10-0.35 (Fig. 8b).
# docs/cld-table3.md holds the table; tests/unit/test_cld.c computes it.
hda: 1
name: Table 3, ISD112, ve-peak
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
    span: [0.10, 0.35]
    core: {material: ISD112, thickness: 0.254 mm}
    constraining: {material: Al-6082, thickness: 0.5 mm}
