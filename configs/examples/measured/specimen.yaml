# The specimen as built, which scripts/make-measured-example.py "measures"
# into measured.csv: beam.yaml with a beam 4 % stiffer (72.8 GPa against
# 70 GPa: every frequency about 2 % higher) and a core that damps less (loss
# factor 0.8 against ISD113's 1.1).  Known, so that tests/cli/measured.sh
# can check that the measured peaks recover this model.
hda: 1
name: Measured specimen, as built
materials:
  Al-6082-specimen:
    youngs_modulus: 72.8 GPa
    density: 2700 kg/m^3
    loss_factor: 1e-4
    poisson: 0.33
    source: Al-6082 with a 4 % stiffer modulus (the example's built-in difference)
  ISD113-specimen:
    model: constant
    shear_modulus: 0.8 MPa
    loss_factor: 0.8
    density: 1000 kg/m^3
    source: ISD113 with loss factor 0.8 instead of 1.1 (the example's built-in difference)
beam:
  length: 286.8 mm
  width: 40 mm
  thickness: 2 mm
  material: Al-6082-specimen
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
    core: {material: ISD113-specimen, thickness: 0.508 mm}
    constraining: {material: Al-6082, thickness: 0.5 mm}
