# The base of the bad-input catalogue's patch, library and design cases: the
# paper's cantilever with its own materials of every model, a transducer, a
# CLD and a piezo-ad patch and a design block.  Loads and analyses cleanly;
# each case rewrites one value of it (tests/bad-inputs/cases.txt).
hda: 1
name: Bad-input base
materials:
  my-steel: {youngs_modulus: 207 GPa, density: 7850, loss_factor: 0.001}
  my-core: {model: constant, shear_modulus: 0.69 MPa, loss_factor: 0.6, density: 968}
  my-master:
    model: master-curve
    density: 1000 kg/m^3
    frequency: [1 Hz, 1 kHz, 1 MHz]
    storage_modulus: [0.1 MPa, 1 MPa, 10 MPa]
    loss_modulus: [0.1 MPa, 1 MPa, 5 MPa]
    wlf: {c1: 17.4, c2: 51.6, t_ref: 20 degC}
  my-shifted:
    model: master-curve
    density: 1000 kg/m^3
    frequency: [1 Hz, 1 kHz, 1 MHz]
    storage_modulus: [0.1 MPa, 1 MPa, 10 MPa]
    loss_modulus: [0.1 MPa, 1 MPa, 5 MPa]
    shift: {temperature: [0 degC, 20 degC, 40 degC], a_T: [100, 1, 0.01]}
  my-zener: {model: fractional-zener, density: 1000, g0: 0.35 MPa, g_inf: 3 GPa,
             alpha: 0.675, tau: 8.23e-9 s, thickness: [0.254 mm]}
transducers:
  my-patch:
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
    glue: 0.02 mm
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
    span: [0.38, 0.64]
    core: {material: ISD112, thickness: 0.254 mm}
    constraining: {material: Al-6082, thickness: 0.5 mm}
    width: 30 mm
  - method: piezo-ad
    span: [0.06, 0.26]
    transducer: my-patch
    actuator: top
    sensor: bottom
    glue: 0.02 mm
    controller: {law: ppf, mode: 1, cutoff: 23.8 Hz, gain: 4, damping: 0.3}
    amplifier: {gain: 1, bandwidth: 2 kHz, order: 1, v_max: 100 V, delay: 0 s}
design:
  targets: [1, 2, 3]
  rulebook: paper-2020
  budget: 8 g
  amplitude: {1: 1 mm, 2: 0.3 mm}
  methods:
    cld:
      cores: [ISD112, my-core, my-zener]
      core_thickness: [0.254 mm]
      constraining: {material: Al-6082, thickness: [0.25 mm, 0.5 mm]}
      width: 30 mm
    piezo-ad:
      transducers: [my-patch]
      amplifier: {bandwidth: 2 kHz, v_max: 100 V}
