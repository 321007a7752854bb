# A plate centred on a free-free bar: mode 2 bends antisymmetrically about
# the centre, so the pair can neither drive nor sense it.
hda: 1
name: Free-free bar, plate centred, mode 2
beam: {length: 207.9 mm, width: 40 mm, thickness: 2 mm, material: Al-6082,
       boundary: free-free}
mesh: {elements: 80}
analysis: {modes: 4, temperature: 20 degC, force_at: 0.02, response_at: 1.0,
           band: [1 Hz, 1000 Hz]}
patches:
  - method: piezo-ad
    span: [0.38, 0.62]
    transducer: PIC255-plate
    controller: {law: ppf, mode: 2, tune: true}
