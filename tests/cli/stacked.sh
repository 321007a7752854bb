#!/bin/sh
# Stacked patches: two patches may share a span on opposite faces (a cld on
# the bottom under a passive acld on the top passes NO-OVERLAP, and analyze
# carries both), never on one face (two layers on the top, or a cld under a
# piezo-ad pair, whose sensor covers the bottom, fail it); a passive acld
# is passive to the rules.
. "$(dirname "$0")/lib.sh"

# layout FILE PATCH...: the paper cantilever with the given patch blocks.
layout() {
    f=$1
    shift
    cat >"$f" <<'YAML'
hda: 1
name: stacked
beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082, boundary: clamped-free}
mesh: {elements: 60}
analysis: {modes: 3, temperature: 20 degC, force_at: 0.02, response_at: 1.0, band: [1 Hz, 1000 Hz]}
patches:
YAML
    for p in "$@"; do
        printf '%s\n' "$p" >>"$f"
    done
}

CLD_BOTTOM='  - {method: cld, span: [0.1, 0.4], target: 1, face: bottom, core: {material: ISD112, thickness: 0.254 mm}, constraining: {material: Al-6082, thickness: 0.5 mm}}'
CLD_TOP='  - {method: cld, span: [0.1, 0.4], target: 1, face: top, core: {material: ISD112, thickness: 0.254 mm}, constraining: {material: Al-6082, thickness: 0.5 mm}}'
ACLD_TOP='  - {method: acld, span: [0.1, 0.4], target: 1, transducer: PIC255-plate, face: top, sensor: none, core: {material: C-1002-01, thickness: 0.381 mm}}'
AD='  - {method: piezo-ad, span: [0.2, 0.4], target: 1, transducer: P-876.A12, actuator: top, sensor: bottom, controller: {law: ppf, mode: 1, cutoff: 23.8 Hz, gain: 4, damping: 0.3}}'

layout "$T_TMP/stack.yaml" "$CLD_BOTTOM" "$ACLD_TOP"
# Exit 1: the layout breaks rules of its own (budget, core thickness).
expect_status 1 hda verify "$T_TMP/stack.yaml"
expect_stdout '^  pass +NO-OVERLAP .*no two of the 2 patches overlap on one face \(1 pair stacked on opposite faces\)$'
# An acld patch without a sensor closes no loop: passive for the rules.
expect_stdout '^  n/a +LOOP-STABILITY .*patch 2: acld is passive$'
expect_status 0 hda analyze --json "$T_TMP/stack.yaml"
check "analyze of the stack counts both patches' mass" python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
p = d["patches"]
assert [x["method"] for x in p] == ["cld", "acld"], p
assert all(x["mass_kg"] > 0.003 for x in p), [x["mass_kg"] for x in p]
' "$OUT"

layout "$T_TMP/same-face.yaml" "$CLD_TOP" "$ACLD_TOP"
expect_status 1 hda verify "$T_TMP/same-face.yaml"
expect_stdout '^  fail +NO-OVERLAP .*patch 1 \(cld 0\.100-0\.400\) overlaps patch 2 \(acld 0\.100-0\.400\) on the top face$'

layout "$T_TMP/under-ad.yaml" "$CLD_BOTTOM" "$AD"
expect_status 1 hda verify "$T_TMP/under-ad.yaml"
expect_stdout '^  fail +NO-OVERLAP .*patch 1 \(cld 0\.100-0\.400\) overlaps patch 2 \(piezo-ad 0\.200-0\.400\) on the bottom face$'

# The sensor's face when the pair does not name it: the other face, as the
# plugin reads it (patch_faces once gave the top face alone here).
AD_IMPLICIT='  - {method: piezo-ad, span: [0.2, 0.4], target: 1, transducer: P-876.A12, controller: {law: ppf, mode: 1, cutoff: 23.8 Hz, gain: 4, damping: 0.3}}'
layout "$T_TMP/under-ad-implicit.yaml" "$CLD_BOTTOM" "$AD_IMPLICIT"
expect_status 1 hda verify "$T_TMP/under-ad-implicit.yaml"
expect_stdout '^  fail +NO-OVERLAP .*overlaps patch 2 \(piezo-ad 0\.200-0\.400\) on the bottom face$'

done_testing
