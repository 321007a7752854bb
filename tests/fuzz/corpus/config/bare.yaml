hda: 1
name: bare aluminium cantilever
beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082, boundary: clamped-free}
mesh: {elements: 12}
analysis: {modes: 2, band: [1 Hz, 500 Hz]}
