# Issue 9: a clamped-clamped steel beam whose modes 1 and 3 both peak at
# mid-span; design must fit the patches side by side.
hda: 1
name: Clamped-clamped steel beam
beam: {length: 600 mm, width: 50 mm, thickness: 3 mm, material: steel, boundary: clamped-clamped}
mesh: {elements: 120}
analysis: {modes: 4, force_at: 0.13, response_at: 0.37, band: [1 Hz, 2000 Hz]}
design:
  targets: [1, 2, 3]
  budget: transducer
