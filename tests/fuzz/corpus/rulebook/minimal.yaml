hda: 1
name: fuzz-minimal
rules:
  - id: ONE
    section: "3.3"
    text: One rule with a parameter list.
    kind: mass-budget
    severity: error
    params: {tolerance: 0.02, range: [0.1, 0.2 mm]}
  - id: TWO
    section: "3.1.2"
    method: piezo-ad
    text: A per-method warning.
    kind: ad-peak-coverage
    severity: warning
    params: {peak: lobe}
