# design.methods.cld with a key the plugin does not know (line 15, column 7).
hda: 1
name: CLD design, bad key
beam:
  length: 286.8 mm
  width: 40 mm
  thickness: 2 mm
  material: Al-6082
  boundary: clamped-free
design:
  targets: [2]
  methods:
    cld:
      cores: [ISD112]
      glue: epoxy
