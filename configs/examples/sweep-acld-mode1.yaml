# The ACLD coverage sweep of docs/acld.md, mode 1: a 0.254 mm ISD112 core under
# a plain PIC255 layer of the PIC255-plate's section (0.2 x 30 mm) on the top
# face, a collocated sensor below, PPF on mode 1 tuned at every length through
# the shipped 2 kHz amplifier.  The span grows from x/L 0.06 (mode 1 has no strain-energy peak);
# docs/acld.md runs
#   hda sweep --param length --anchor start --from 0.04 --to 0.5 --points 24 --modes 1 \
#       --scale patches[0].piezo.capacitance configs/examples/sweep-acld-mode1.yaml
hda: 1
name: ACLD coverage sweep, mode 1, PPF tuned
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
  - method: acld
    span: [0.06, 0.234]
    piezo: {thickness: 0.2 mm, width: 30 mm, d31: -180 pC/N, s11: 16.1e-12 m^2/N,
            density: 7800 kg/m^3, capacitance: 119 nF, v_max: 100 V, loss_factor: 0.0125}
    face: top
    sensor: bottom
    core: {material: ISD112, thickness: 0.254 mm}
    controller: {law: ppf, mode: 1, tune: true}
    amplifier: {gain: 1, bandwidth: 2 kHz, order: 1, v_max: 100 V, delay: 0 s}
