# An ASTM E756 Oberst beam: an aluminium cantilever with a free layer of the
# damping material on one face, bonded by a thin stiff adhesive.  hda models
# the free layer as a cld patch's constraining layer over a 50 um bond, and
# `identify: {layer: free-layer}` makes that layer's E* the unknown.  The
# points are synthetic: ISD112-master with E* = 3 G* (an incompressible
# polymer), 1 % noise on the loss factors and 0.1 % on the frequencies
# (tests/unit/test_identify.c; docs/identify.md).
hda: 1
name: Oberst beam (ASTM E756)
materials:
  bond-epoxy: {model: constant, shear_modulus: 20 MPa, loss_factor: 0.02, density: 1200}
  free-layer-nominal: {youngs_modulus: 30 MPa, loss_factor: 0.5, density: 1000}
beam:
  length: 180 mm
  width: 10 mm
  thickness: 1 mm
  material: Al-6082
  boundary: clamped-free
mesh:
  elements: 120
analysis:
  modes: 4
  temperature: 0 degC
  band: [1 Hz, 3 kHz]
patches:
  - method: cld
    span: [0, 1]
    core: {material: bond-epoxy, thickness: 0.05 mm}
    constraining: {material: free-layer-nominal, thickness: 3 mm}
identify: {layer: free-layer}
