# Paper Fig. 20 (section 3.3): the loss factor of a CLD patch for mode 2
# against its length, grown symmetrically about mode 2's strain-energy
# maximum (x/L 0.533, `hda modes`) and, once it meets the tip, towards the root.
# Core ISD112 (G 3 MPa, Table 2) 0.254 mm thick under 0.5 mm of Al-6082.  Table 5 puts
# the best coverage at 60 % of the peak (the central 90 % of its energy, x/L
# 0.341-0.761; `hda modes --peaks energy`).  docs/sweeps.md runs
#   hda sweep --param length --from 0.05 --to 0.75 --points 29 --modes 2 \
#       configs/examples/sweep-cld-mode2-ISD112.yaml
hda: 1
name: Fig. 20, CLD for mode 2, ISD112 0.254 mm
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
    span: [0.433, 0.633]
    target: 2
    core: {material: ISD112, thickness: 0.254 mm}
    constraining: {material: Al-6082, thickness: 0.5 mm}
