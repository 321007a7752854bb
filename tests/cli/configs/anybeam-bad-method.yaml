hda: 1
name: Unknown method in patches
beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082, boundary: clamped-free}
analysis: {modes: 3, force_at: 0.02, response_at: 1.0, band: [1 Hz, 1000 Hz]}
design:
  targets: [1]
patches:
  - method: magic
    span: [0.1, 0.3]
