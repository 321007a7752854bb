# The simply supported sandwich of THEORY §10 through a config alone: a
# pinned-roller beam (w held at both ends, u_b at the pin only) fully covered
# by a CLD patch, whose complex eigenvalues match the closed form.  No
# response_at: a beam held at both ends measures at 1 - force_at (0.98).
hda: 1
name: Simply supported sandwich
materials:
  face: {youngs_modulus: 70 GPa, density: 2700, loss_factor: 0}
  core: {model: constant, shear_modulus: 1 MPa, loss_factor: 0.5, density: 1000}
beam:
  length: 286.8 mm
  width: 40 mm
  thickness: 2 mm
  material: face
  boundary: pinned-roller
mesh:
  elements: 160
analysis:
  modes: 3
  band: [5 Hz, 1000 Hz]
patches:
  - method: cld
    span: [0, 1]
    core: {material: core, thickness: 0.254 mm}
    constraining: {material: face, thickness: 0.5 mm}
