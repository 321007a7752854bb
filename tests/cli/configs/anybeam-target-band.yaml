hda: 1
name: Target outside analysis.band
beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082, boundary: clamped-free}
analysis: {modes: 4, force_at: 0.02, response_at: 1.0, band: [1 Hz, 300 Hz]}
design:
  targets: [1, 2, 3]
