# Issue 9: a designed layout (roller-pinned family case 20261247) whose mode-3
# AD loop is stable with the other patches but unstable alone: plot must draw
# everything else and say why that curve is missing.
hda: 1
name: family case 20261247
beam:
  length: 0.248749
  width: 30 mm
  thickness: 8.023 mm
  material: Al-6082
  boundary: roller-pinned
mesh:
  elements: 40
analysis:
  modes: 4
  force_at: 0.8038
  response_at: 0.589
  band: [0.01 Hz, 100 kHz]
design:
  targets: [1, 2, 3, 4]
  budget: transducer
  amplitude: {1: 0.671 mm, 2: 0.503 mm}
  methods: {cld: {cores: [ISD112, C-1002-01], constraining: {material: Al-6082, thickness: [0.25 mm, 0.5 mm]}}, piezo-ad: {}}
patches:
  - method: cld
    target: 4
    span: [0.80793307209646625, 0.94206692790353364]
    core: {material: C-1002-01, thickness: 0.381 mm}
    constraining: {material: Al-6082, thickness: 0.25 mm}
    face: top
  - method: piezo-ad
    target: 3
    span: [0.43333401961433138, 0.56666598038566862]
    transducer: PIC255-plate
    actuator: top
    sensor: bottom
    controller: {law: ppf, mode: 3, cutoff: 2796.6302701542545 Hz, gain: 39.133072605131403, damping: 0.25951581364459936}
    amplifier: {gain: 1, v_max: 100 V, delay: 0 s}
  - method: piezo-ad
    target: 2
    span: [0.14999999999999999, 0.34999999999999998]
    transducer: PIC255-plate
    actuator: top
    sensor: bottom
    controller: {law: ppf, mode: 2, cutoff: 1261.7834043349044 Hz, gain: 0.18017981204840847, damping: 0.29999999999999999}
    amplifier: {gain: 1, v_max: 100 V, delay: 0 s}
  - method: piezo-ad
    target: 1
    span: [0.56666598038566862, 0.76767181357494785]
    transducer: PIC255-plate
    actuator: top
    sensor: bottom
    controller: {law: ppf, mode: 1, cutoff: 303.20641550274041 Hz, gain: 1.1528796362640126, damping: 0.29999999999999999}
    amplifier: {gain: 1, v_max: 100 V, delay: 0 s}
