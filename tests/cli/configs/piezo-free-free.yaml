# Issue 9's free-free bar: 207.9 mm with the paper cantilever's 40 x 2 mm
# Al-6082 section (configs/examples/paper-cantilever.yaml), a PIC255 plate at
# x/L 0.2805-0.5121 tuned on mode 1 through an ideal amplifier.  At 52
# elements the old model said "the eigen solver converged on 0 of 2 modes".
hda: 1
name: Free-free bar, PIC255 plate on mode 1
beam:
  length: 207.9 mm
  width: 40 mm
  thickness: 2 mm
  material: Al-6082
  boundary: free-free
mesh:
  elements: 52
analysis:
  modes: 4
  temperature: 20 degC
  force_at: 0.02
  response_at: 1.0
  band: [1 Hz, 1000 Hz]
patches:
  - method: piezo-ad
    span: [0.2805, 0.5121]
    transducer: PIC255-plate
    actuator: top
    sensor: bottom
    controller: {law: ppf, mode: 1, tune: true}
