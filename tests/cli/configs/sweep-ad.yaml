# A piezo-ad patch for the sweep tests: the paper's mode-1 pair at x/L
# 0.06-0.26 (Table 9) with the Table 8 PPF settings, no amplifier block.
# The transducer is a copy of the library's P-876.A12 under a name with a
# dot in it, for --scale transducers.P-876.A12-copy.capacitance.
hda: 1
name: Sweep test, AD on mode 1
beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082,
       boundary: clamped-free}
mesh: {elements: 60}
analysis: {modes: 2, temperature: 20 degC, force_at: 0.02, response_at: 1.0,
           band: [1 Hz, 1000 Hz]}
transducers:
  P-876.A12-copy:
    length: 61 mm
    width: 35 mm
    thickness: 0.5 mm
    ceramic: {length: 50 mm, width: 30 mm, thickness: 0.2 mm, d31: -180 pC/N,
              s11: 16.1e-12 m^2/N, density: 7800 kg/m^3, k31: 0.35, g31: -11.3e-3 V*m/N,
              loss_factor: 0.0125}
    cover: {thickness: 0.15 mm, youngs_modulus: 2.5 GPa, density: 1420 kg/m^3,
            loss_factor: 0.02}
    capacitance: 90 nF
    v_max: 100 V
    source: configs/transducers.yaml, P-876.A12
patches:
  - method: piezo-ad
    span: [0.06, 0.26]
    transducer: P-876.A12-copy
    actuator: top
    sensor: bottom
    controller: {law: ppf, mode: 1, cutoff: 23.8 Hz, gain: 4, damping: 0.3}
