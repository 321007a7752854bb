# The paper's cantilever (THEORY §8) designed with CLD alone: targets 1-3, a
# fixed per-patch budget (no AD transducer to take it from), the Table 2 cores
# under 0.25-1 mm aluminium.  tests/cli/design-cld.sh runs design, verify and
# recommend on it.
hda: 1
name: CLD-only design of the paper cantilever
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
  budget: 8 g
  amplitude: {1: 1 mm, 2: 0.3 mm}
  methods:
    cld:
      cores: [ISD113, ISD112, C-1002-01, C-1002-03]
      constraining: {material: Al-6082, thickness: [0.25 mm, 0.5 mm, 1 mm]}
