# hda optimize with nothing to search: the only method, cld, finds no layer
# stack within the rules (h_v < h_c), so the rule design has no patch and
# the optimum is the rule layout.
hda: 1
name: Optimize without candidates
beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082, boundary: clamped-free}
mesh: {elements: 40}
analysis: {modes: 3, force_at: 0.02, response_at: 1.0, band: [1 Hz, 1000 Hz]}
design:
  targets: [1, 2]
  budget: 3 g
  methods:
    cld:
      cores: [ISD112]
      core_thickness: [0.127 mm]
      constraining: {material: Al-6082, thickness: [0.5 mm]}
