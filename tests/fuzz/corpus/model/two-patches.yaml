hda: 1
name: one patch of each plugin on a short mesh
beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082, boundary: clamped-free}
mesh: {elements: 12}
analysis: {modes: 2}
patches:
  - method: cld
    span: [0.38, 0.64]
    core: {material: ISD112, thickness: 0.254 mm}
    constraining: {material: Al-6082, thickness: 0.5 mm}
  - method: piezo-ad
    span: [0.06, 0.26]
    transducer: P-876.A12
    actuator: top
    sensor: bottom
    controller: {law: ppf, mode: 1, cutoff: 23.8 Hz, gain: 4, damping: 0.3}
    amplifier: {gain: 1, bandwidth: 2 kHz, order: 1, v_max: 100 V}
