# Paper Fig. 20 (section 3.3): the loss factor of a CLD patch for mode 3
# against its length, grown symmetrically about mode 3's strain-energy
# maximum (x/L 0.708, `hda modes`) and, once it meets the tip, towards the root.
# Core C-1002-01 (G 20 MPa, Table 2) 0.381 mm thick under 0.5 mm of Al-6082.  Table 5 puts
# the best coverage at 90 % of the peak (the central 90 % of its energy, x/L
# 0.583-0.852; `hda modes --peaks energy`).  docs/sweeps.md runs
#   hda sweep --param length --from 0.05 --to 0.75 --points 29 --modes 3 \
#       configs/examples/sweep-cld-mode3-C-1002-01.yaml
hda: 1
name: Fig. 20, CLD for mode 3, C-1002-01 0.381 mm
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
  force_at: 0.02
  response_at: 1.0
  band: [1 Hz, 1000 Hz]
patches:
  - method: cld
    span: [0.608, 0.808]
    target: 3
    core: {material: C-1002-01, thickness: 0.381 mm}
    constraining: {material: Al-6082, thickness: 0.5 mm}
