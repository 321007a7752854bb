# Issue 9: the paper cantilever with a PIC255 plate at x/L 0.748-0.835, where
# mode 1 bends little.  It was refused with 13 modes kept and accepted with
# fewer; its share of the static authority decides, whatever the number.
hda: 1
name: Cantilever, patch near the tip
beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082,
       boundary: clamped-free}
mesh: {elements: 120}
analysis: {modes: 4, temperature: 20 degC, force_at: 0.02, response_at: 1.0,
           band: [1 Hz, 1000 Hz]}
patches:
  - method: piezo-ad
    span: [0.748, 0.835]
    transducer: PIC255-plate
    controller: {law: ppf, mode: 1, tune: true}
