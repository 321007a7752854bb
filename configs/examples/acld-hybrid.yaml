# The paper cantilever designed with all three methods at a 1 mm design
# amplitude on every mode behind the 200 Hz slow amplifier (docs/acld.md):
# mode 3's loops saturate, so CLD takes it; on modes 2 and 1 the piezo plate
# over a core (acld) beats both CLD and the P-876.A12 pair.  `hda design -o`
# writes the layout; `hda verify` on it repeats design's numbers.
hda: 1
name: Paper cantilever, CLD and ACLD hybrid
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
  amplitude: {1: 1 mm, 2: 1 mm, 3: 1 mm}
  methods:
    cld:
      cores: [ISD113, ISD112, C-1002-01, C-1002-03]
      constraining: {material: Al-6082, thickness: [0.25 mm, 0.5 mm, 1 mm]}
    piezo-ad:
      transducers: [P-876.A12]
      amplifier: {bandwidth: 200 Hz, v_max: 100 V}
    acld:
      transducers: [PIC255-plate, PZT-5A-plate]
      cores: [ISD112, C-1002-01]
      amplifier: {bandwidth: 200 Hz, v_max: 100 V}
