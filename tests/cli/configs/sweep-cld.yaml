# A CLD patch for the sweep tests, centred on mode 2's strain-energy maximum
# (x/L ≈ 0.533 — see `hda modes`).  The span is a block sequence and this
# comment holds multi-byte characters (≈, —, °), so that rewriting the span
# must map libyaml's character marks onto bytes correctly.
hda: 1
name: Sweep test, CLD on mode 2
beam:
  length: 286.8 mm
  width: 40 mm
  thickness: 2 mm
  material: Al-6082
  boundary: clamped-free
mesh:
  elements: 60
analysis:
  modes: 3
  temperature: 20 degC   # 20 °C
  force_at: 0.02
  response_at: 1.0
  band: [1 Hz, 1000 Hz]
patches:
  - method: cld
    span:
      - 0.433
      - 0.633   # 20 % of the beam

    core: {material: ISD112, thickness: 0.254 mm}
    constraining:
      material: Al-6082
      thickness: 0.5 mm
