# hda optimize's CLI tests: the paper cantilever on a coarse mesh with two
# targets, one CLD layer stack and the piezo transducer, so that a search of
# a few dozen layouts takes seconds.
hda: 1
name: Optimize test cantilever
beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082, boundary: clamped-free}
mesh: {elements: 40}
analysis: {modes: 3, force_at: 0.02, response_at: 1.0, band: [1 Hz, 1000 Hz]}
design:
  targets: [1, 2]
  budget: transducer
  amplitude: {1: 1 mm, 2: 0.3 mm}
  methods:
    cld:
      cores: [ISD112]
      constraining: {material: Al-6082, thickness: [0.25 mm]}
    piezo-ad:
      transducers: [P-876.A12]
      amplifier: {bandwidth: 200 Hz, v_max: 100 V}
