# The rules of thumb of "Location optimized hybrid damping for one-dimensional
# flexible structures" (2020), as data for hda's rule engine.  Each rule has an
# id, the paper section it comes from, a one-line text, a kind (the check that
# applies it, provided by the core or by a method's plugin), the method it
# constrains (absent: the whole layout), a severity (error: a violation fails
# design/verify; warning: it is reported) and its parameters.  Fractions are of
# the beam length (x/L) or of a strain-energy peak, as each rule says.
hda: 1
name: paper-2020
title: Location optimized hybrid damping for one-dimensional flexible structures (2020)
source: paper §3.1-§3.3 and the flowchart of §5.1 (Fig. 24)
rules:
  - id: BUDGET-TRANSDUCER
    section: "3.3"
    text: The AD transducer's mass sets each patch's mass budget (the sensor is not counted).
    kind: mass-budget
    severity: error
    params: {tolerance: 0.02}

  - id: AD-COVERAGE
    section: "3.1.2"
    method: piezo-ad
    text: >-
      An AD patch covers 20-40 % of its target's strain-energy peak, or 10-20 % of the
      beam starting near the root when the mode has no peak.
    kind: ad-peak-coverage
    severity: warning
    params: {peak: lobe, peak_min: 0.20, peak_max: 0.40, beam_min: 0.10, beam_max: 0.20,
             root_max: 0.10, shifts: [0.0, -0.15, 0.15]}

  - id: CLD-COVERAGE
    section: "3.1.1, 3.3"
    method: cld
    text: >-
      A CLD patch is centred on the structure's strain-energy peak and covers about 90 %
      of it, about 60 % for the second mode.
    kind: cld-peak-coverage
    severity: warning
    params: {peak: energy, coverage: 0.9, coverage_mode2: 0.6, tolerance: 0.15,
             centre_tolerance: 0.15, candidates: [0.6, 0.75, 0.9],
             root_start: 0.06, root_coverage: [0.2, 0.3]}

  - id: CLD-CORE-THICKNESS
    section: "3.3"
    method: cld
    text: The viscoelastic layer is at least as thick as the constraining layer (h_v >= h_c).
    kind: cld-core-thickness
    severity: error

  - id: CLD-SHEAR-ORDER
    section: "5.1"
    method: cld
    text: A higher target takes a core with a higher shear modulus when its patch got smaller.
    kind: cld-shear-order
    severity: warning

  - id: ACLD-COVERAGE
    section: "7 (derived)"
    method: acld
    text: >-
      An ACLD patch covers 20-40 % of its target's strain-energy peak, or 10-20 % of the
      beam starting near the root when the mode has no peak (derived from sweeps in
      docs/acld.md; the paper gives no ACLD rule).
    kind: acld-peak-coverage
    severity: warning
    params: {peak: lobe, peak_min: 0.20, peak_max: 0.40, beam_min: 0.10, beam_max: 0.20,
             root_max: 0.10, shifts: [0.0, -0.15, 0.15]}

  - id: ACLD-CORE-THICKNESS
    section: "3.3"
    method: acld
    text: >-
      The viscoelastic core of an ACLD patch is at least as thick as its piezoelectric
      constraining layer (h_v >= h_c, the CLD rule).
    kind: acld-core-thickness
    severity: error

  - id: ACLD-BUDGET
    section: "3.3"
    method: acld
    text: >-
      An ACLD patch's core and piezoelectric constraining layer weigh at most the per-patch
      budget (the sensor is not counted, as for AD).
    kind: acld-mass-budget
    severity: error

  - id: METHOD-ORDER
    section: "5.1"
    text: >-
      Methods are assigned from the highest target to the lowest; once AD wins, every
      lower target takes AD.
    kind: method-order
    severity: error

  - id: THIN-LAYERS
    section: "3.2.1"
    text: Damping layers are thin against the beam, h/h_b <= 0.26; thicker ones change the mode shapes.
    kind: thin-layers
    severity: warning
    params: {max_ratio: 0.26}

  - id: NO-OVERLAP
    section: "3.3, 5.1"
    text: No two patches on the same face overlap (opposite faces may stack).
    kind: no-overlap
    severity: error

  - id: RETUNE-ORDER
    section: "3.3, App. G"
    text: Controllers are re-tuned on the combined layout from the highest target to the lowest.
    kind: retune-order
    severity: error
    params: {max_setting_gap: 1e-6}

  - id: LOOP-STABILITY
    section: "3.3, App. G"
    text: Every active loop on the combined layout is stable with a gain margin of at least 2.
    kind: loop-stability
    severity: error
    params: {min_gain_margin: 2}

  - id: HARDWARE-LIMITS
    section: "3.3"
    text: >-
      Saturation at the design amplitude and the amplifier's bandwidth decide when
      passive damping wins.
    kind: hardware-limits
    severity: warning

  - id: VERIFY-COMBINED
    section: "3.2.2, 5.1"
    text: Frequencies and damping are verified after combining the patches.
    kind: verify-combined
    severity: warning
    params: {max_frequency_shift: 0.25, min_retained: 0.5}

  - id: ADDS-DAMPING
    section: "5.1"
    text: >-
      Every target's loss factor on the combined layout rises over the bare beam's by a
      real margin, at least min_ratio times; a patch that does not is left out.
    kind: adds-damping
    severity: error
    params: {min_ratio: 1.5}
