# The nominal model of a measured specimen (docs/user-guide.md, "Measured
# responses"): the paper's cantilever with a CLD patch of ISD113 under
# 0.5 mm of Al-6082 over the root half.  measured.csv is what the specimen
# gave; compare with `hda frf --measured measured.csv beam.yaml`.
hda: 1
name: Measured specimen, nominal model
beam:
  length: 286.8 mm
  width: 40 mm
  thickness: 2 mm
  material: Al-6082
  boundary: clamped-free
mesh:
  elements: 120
analysis:
  modes: 3
  temperature: 20 degC
  force_at: 0.02
  response_at: 1.0
  band: [5 Hz, 1000 Hz]
patches:
  - method: cld
    span: [0, 0.5]
    core: {material: ISD113, thickness: 0.508 mm}
    constraining: {material: Al-6082, thickness: 0.5 mm}
