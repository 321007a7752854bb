# The paper's mode-1 pair tuned within a shift bound no PPF setting meets:
# the report must say so rather than keep its start values silently.
hda: 1
name: Paper cantilever, AD on mode 1, impossible shift bound
beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082,
       boundary: clamped-free}
mesh: {elements: 120}
analysis: {modes: 4, temperature: 20 degC, force_at: 0.02, response_at: 1.0,
           band: [1 Hz, 1000 Hz]}
patches:
  - method: piezo-ad
    span: [0.06, 0.26]
    transducer: P-876.A12
    controller: {law: ppf, mode: 1, tune: true, max_shift: 1e-5}
    amplifier: {bandwidth: 2 kHz}
