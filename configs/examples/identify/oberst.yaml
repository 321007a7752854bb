# An ASTM E756 Oberst beam: an aluminium cantilever with a free layer of the
# damping material on one face, bonded by a thin stiff adhesive.  hda models
# the free layer as a cld patch's constraining layer over a 20 um bond, and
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
  thickness: 0.5 mm               # thin, so that the free layer's stiffness shows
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
    core: {material: bond-epoxy, thickness: 0.02 mm}
    constraining: {material: free-layer-nominal, thickness: 3 mm}
identify: {layer: free-layer}
measured:
  - {mode: 1, temperature: -10 degC, bare_frequency: 12.6811 Hz, frequency: 7.99497 Hz, loss_factor: 0.13441}
  - {mode: 2, temperature: -10 degC, bare_frequency: 79.5542 Hz, frequency: 56.3358 Hz, loss_factor: 0.15264}
  - {mode: 3, temperature: -10 degC, bare_frequency: 222.826 Hz, frequency: 171.547 Hz, loss_factor: 0.15058}
  - {mode: 4, temperature: -10 degC, bare_frequency: 436.711 Hz, frequency: 357.749 Hz, loss_factor: 0.14338}
  - {mode: 1, temperature: -5 degC, bare_frequency: 12.6852 Hz, frequency: 7.57728 Hz, loss_factor: 0.10413}
  - {mode: 2, temperature: -5 degC, bare_frequency: 79.4837 Hz, frequency: 51.3241 Hz, loss_factor: 0.14079}
  - {mode: 3, temperature: -5 degC, bare_frequency: 222.678 Hz, frequency: 153.631 Hz, loss_factor: 0.15026}
  - {mode: 4, temperature: -5 degC, bare_frequency: 436.436 Hz, frequency: 317.575 Hz, loss_factor: 0.15352}
  - {mode: 1, temperature: 0 degC, bare_frequency: 12.702 Hz, frequency: 7.32557 Hz, loss_factor: 0.072029}
  - {mode: 2, temperature: 0 degC, bare_frequency: 79.5683 Hz, frequency: 48.2635 Hz, loss_factor: 0.11448}
  - {mode: 3, temperature: 0 degC, bare_frequency: 222.839 Hz, frequency: 141.243 Hz, loss_factor: 0.1369}
  - {mode: 4, temperature: 0 degC, bare_frequency: 436.258 Hz, frequency: 287.03 Hz, loss_factor: 0.14624}
