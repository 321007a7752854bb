#!/bin/sh
# ACLD in hda design (issue 12): the shipped configs/examples/acld-hybrid.yaml
# designs with an acld winner, its -o layout verifies with the same numbers;
# the ACLD rules hold their physics on seeded random patches
# (acld_rules.py); and design picks the method docs/acld.md's study table
# says is best, ACLD among them, for a few of its cells.
. "$(dirname "$0")/lib.sh"

EX=configs/examples

# ---- design -> -o -> verify: an acld winner, the same numbers ------------------------
expect_status 0 hda design --json -o "$T_TMP/layout.yaml" $EX/acld-hybrid.yaml
cp "$OUT" "$T_TMP/d.json"
check "acld-hybrid: cld on mode 3, acld on modes 2 and 1, all three methods evaluated on mode 3" \
    python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
got = [(l["mode"], l["method"]) for l in d["layout"]]
assert got == [(3, "cld"), (2, "acld"), (1, "acld")], got
top = d["layout"][0]
assert sorted(c["method"] for c in top["candidates"]) == ["acld", "cld", "piezo-ad"], top
for l in d["layout"]:
    chosen = [c for c in l["candidates"] if c["chosen"]]
    best = max((c for c in l["candidates"] if "eta" in c), key=lambda c: c["eta"])
    assert len(chosen) == 1 and chosen[0] is best and best["method"] == l["method"], l
' "$T_TMP/d.json"
check "acld-hybrid: the layout names acld patches with a tuned controller" \
    grep -q '^  - method: acld$' "$T_TMP/layout.yaml"
expect_status 0 hda verify --json "$T_TMP/layout.yaml"
check "acld-hybrid: verify of the written layout repeats design's methods, spans, eta, f, a_max and margins" \
    python3 -c '
import json, sys
d, v = (json.load(open(f)) for f in sys.argv[1:3])
dl = {l["mode"]: l for l in d["layout"]}
vl = {l["mode"]: l for l in v["layout"]}
assert dl.keys() == vl.keys(), (dl.keys(), vl.keys())
for m in dl:
    a, b = dl[m], vl[m]
    assert a["method"] == b["method"], (m, a["method"], b["method"])
    assert all(abs(x - y) < 1e-9 for x, y in zip(a["span"], b["span"])), (a["span"], b["span"])
    for k in ("eta_hybrid", "frequency_hz", "mass_kg", "a_max_m"):
        if k in a or k in b:
            assert abs(a[k] - b[k]) <= 1e-6 * abs(a[k]), (m, k, a[k], b[k])
    ga, gb = a.get("controller", {}).get("gain_margin"), b.get("controller", {}).get("gain_margin")
    assert ga == gb or abs(ga - gb) <= 1e-6 * ga, (m, ga, gb)
' "$T_TMP/d.json" "$OUT"
expect_status 0 hda verify "$T_TMP/layout.yaml"
expect_stdout '^  pass +ACLD-CORE-THICKNESS +§3\.3 +patch 2: the core'
expect_stdout '^  pass +ACLD-BUDGET +§3\.3 +patch 2: core and constraining piezo: '
expect_stdout '^  pass +ACLD-COVERAGE '
expect_stdout_count 0 'nan|inf'
expect_status 0 hda analyze "$T_TMP/layout.yaml"
expect_stdout '^patch 2: acld, x/L '

# recommend lists acld's proposals beside the others'
expect_status 0 hda recommend $EX/acld-hybrid.yaml
expect_stdout '^  acld +[0-9]+ candidates?: x/L'

# ---- the rules against their physics (seeded) ----------------------------------------
if python3 tests/cli/acld_rules.py >"$T_TMP/rules.txt" 2>&1; then
    ok "acld_rules.py: $(tail -1 "$T_TMP/rules.txt" | sed 's/^# //')"
else
    not_ok "acld_rules.py failed"
    grep -v '^ok' "$T_TMP/rules.txt" | sed 's/^/#   /'
fi

# ---- design picks what the study table says is best ----------------------------------
# Cells of docs/acld.md: ACLD best (modes 1, 2 and 3), AD best and CLD best.
CELLS="1|2 kHz|1 mm;2|200 Hz|0.3 mm;3|2 kHz|0.3 mm;2|2 kHz|0.3 mm;3|200 Hz|4 mm"
set --
IFS=';'
for c in $CELLS; do set -- "$@" --cell "$c"; done
unset IFS
if python3 scripts/acld-study.py --json "$@" >"$T_TMP/cells.json" 2>"$T_TMP/cells.err"; then
    check "study cells: design picks the method docs/acld.md's table names best" python3 -c '
import json, re, sys
rows = {}
for line in open("docs/acld.md"):
    f = [x.strip() for x in line.strip().strip("|").split("|")]
    if len(f) == 9 and f[0].isdigit():
        rows[(int(f[0]), f[1], f[2])] = f
cells = json.load(open(sys.argv[1]))["cells"]
assert sum(c["chosen"] == "acld" for c in cells) >= 3, cells
for c in cells:
    f = rows[(c["mode"], c["amplifier"], c["amplitude"])]
    assert c["chosen"] == c["best"] == f[6] == f[7], (c, f)
    for m, col in (("cld", 3), ("piezo-ad", 4), ("acld", 5)):
        assert abs(float(f[col]) - c["eta"][m]) <= 5e-5 + 1e-3 * c["eta"][m], (m, c, f)
' "$T_TMP/cells.json"
else
    not_ok "scripts/acld-study.py failed"
    sed 's/^/#   /' "$T_TMP/cells.err"
fi

done_testing
