# The paper cantilever as issue 13 set its design target on it (<= 80 ms):
# configs/examples/paper-cantilever.yaml with the two methods its design
# block listed then, cld and piezo-ad (14 candidates); the example has since
# listed acld as well (56 candidates).  Kept for the benchmark only.
hda: 1
name: Paper example cantilever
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
design:
  targets: [1, 2, 3]
  rulebook: paper-2020
  budget: transducer              # per-patch mass: the AD transducer's (§3.3)
  amplitude: {1: 1 mm, 2: 0.3 mm} # expected tip amplitude per mode (saturation, §3.3)
  methods:
    cld:
      cores: [ISD113, ISD112, C-1002-01, C-1002-03]
      constraining: {material: Al-6082, thickness: [0.25 mm, 0.5 mm, 1 mm]}
    piezo-ad:
      transducers: [P-876.A12]
      amplifier: {bandwidth: 2 kHz, v_max: 100 V}
