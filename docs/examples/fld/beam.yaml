# The paper's cantilever with a free damping layer over its root half, the
# plugin guide's example config (method: fld needs the fld plugin loaded).
hda: 1
name: Cantilever with a free damping layer
materials:
  damping-polymer:                # a stiff damping polymer, made-up round numbers
    youngs_modulus: 2 GPa
    density: 1200
    loss_factor: 0.5
    source: illustrative values for the plugin guide, not a datasheet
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
  force_at: 0.02
  response_at: 1.0
  band: [1 Hz, 1000 Hz]
patches:
  - method: fld
    span: [0.0, 0.5]
    material: damping-polymer
    thickness: 0.5 mm
    face: top
