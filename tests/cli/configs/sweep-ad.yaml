# A piezo-ad patch for the sweep tests: the paper's mode-1 pair at x/L
# 0.06-0.26 (Table 9) with the Table 8 PPF settings, no amplifier block.
hda: 1
name: Sweep test, AD on mode 1
beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082,
       boundary: clamped-free}
mesh: {elements: 60}
analysis: {modes: 2, temperature: 20 degC, force_at: 0.02, response_at: 1.0,
           band: [1 Hz, 1000 Hz]}
patches:
  - method: piezo-ad
    span: [0.06, 0.26]
    transducer: P-876.A12
    actuator: top
    sensor: bottom
    controller: {law: ppf, mode: 1, cutoff: 23.8 Hz, gain: 4, damping: 0.3}
