#!/bin/sh
# Acceptance tests of issues 5 and 12 on the paper cantilever: the method
# choice among cld, piezo-ad and acld with unlimited hardware, a slow
# amplifier and a large design amplitude; the rules
# every proposed patch meets; design -> layout -> verify round trip; the
# hybrid's loss factors against the paper's; recommend and rules.
. "$(dirname "$0")/lib.sh"

EX=configs/examples
C=tests/cli/configs
J=$T_TMP/design.json

# methods MODE... : the method of each target in the last design --json, as
# "3:piezo-ad 2:cld ..." (highest first).
methods() { python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
print(" ".join("%d:%s" % (l["mode"], l["method"]) for l in d["layout"]))' "$OUT"; }

expect_methods() {
    got=$(methods)
    if [ "$got" = "$1" ]; then ok "$LAST: layout $1"; else
        not_ok "$LAST: layout '$got', want '$1'"
    fi
}

# ---- the method choice (§3.3, §5.1) ----------------------------------------------
expect_status 0 hda design --json $C/design-unlimited.yaml
expect_methods "3:piezo-ad 2:piezo-ad 1:piezo-ad"
# The paper cantilever lists acld too: its plate over a core beats the
# P-876.A12 pair on modes 3 and 1; on mode 2 the pair, fitted beside mode 3's
# patch, beats acld (as docs/acld.md's table has it for mode 2 at 0.3 mm).
expect_status 0 hda design --json $EX/paper-cantilever.yaml
expect_methods "3:acld 2:piezo-ad 1:acld"
cp "$OUT" "$J"
# three_methods: every target of the last design --json lists one candidate
# entry per method it evaluated, the three on the highest target (the
# ordering rule skips cld below an active winner), and the winner is the
# best of them.
three_methods() {
    check "$LAST: cld, piezo-ad and acld on the highest target, each winner its best candidate" \
        python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
top = d["layout"][0]
assert sorted(c["method"] for c in top["candidates"]) == ["acld", "cld", "piezo-ad"], top
for l in d["layout"]:
    ms = [c["method"] for c in l["candidates"]]
    assert "acld" in ms and "piezo-ad" in ms and len(ms) == len(set(ms)), l
    best = max((c for c in l["candidates"] if "eta" in c), key=lambda c: c["eta"])
    chosen = [c for c in l["candidates"] if c["chosen"]]
    assert len(chosen) == 1 and chosen[0] is best and best["method"] == l["method"], l
' "$OUT"
}
three_methods
# With cld and piezo-ad only and slow hardware CLD takes mode 3 and AD mode 1.  Mode 2 is a near tie
# (CLD 0.032, AD 0.031 where the AD patch fits beside mode 3's CLD patch), so
# the test asks for the better of the two, not for a name.
expect_hybrid() {
    check "$LAST: mode 3 cld, mode 1 piezo-ad, each target's winner its best candidate" \
        python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
by = {l["mode"]: l for l in d["layout"]}
assert by[3]["method"] == "cld" and by[1]["method"] == "piezo-ad", by
for l in d["layout"]:
    best = max((c for c in l["candidates"] if "eta" in c), key=lambda c: c["eta"])
    chosen = [c for c in l["candidates"] if c["chosen"]][0]
    assert chosen is best and chosen["method"] == l["method"], l["candidates"]
' "$OUT"
}
awk '/^    acld:/ { skip = 2; next } skip > 0 { skip--; next } { print }' \
    $EX/slow-amplifier.yaml > $T_TMP/slow-two.yaml
expect_status 0 hda design --json $T_TMP/slow-two.yaml
expect_hybrid
expect_status 0 hda design --json $C/design-amplitude.yaml
expect_hybrid
# With acld as well, every target of the slow amplifier goes to acld: its
# core damps where the amplifier cuts the loop, and the loop adds to it.
expect_status 0 hda design --json $EX/slow-amplifier.yaml
expect_methods "3:acld 2:acld 1:acld"
three_methods
check "slow amplifier: AD lost mode 3 on damping, not by default; acld beats both" python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
l3 = [l for l in d["layout"] if l["mode"] == 3][0]
c = {x["method"]: x for x in l3["candidates"]}
assert c["acld"]["eta"] > c["cld"]["eta"] > c["piezo-ad"]["eta"] > 0, c
' "$OUT"

# ---- every proposed patch meets its rules; the report is complete -------------------
expect_status 0 hda design --json $EX/slow-amplifier.yaml
check "slow amplifier: coverage, budget and h_v >= h_c rules pass for every patch" python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
by = {}
for r in d["rules"]:
    by.setdefault(r["id"], []).append(r["status"])
for rid in ("AD-COVERAGE", "CLD-COVERAGE", "CLD-CORE-THICKNESS", "BUDGET-TRANSDUCER",
            "ACLD-COVERAGE", "ACLD-CORE-THICKNESS", "ACLD-BUDGET",
            "NO-OVERLAP", "METHOD-ORDER", "RETUNE-ORDER"):
    assert rid in by and all(s in ("pass", "n/a") for s in by[rid]), (rid, by.get(rid))
assert all(s != "unchecked" for v in by.values() for s in v)
assert all(s == "pass" for rid in ("ACLD-CORE-THICKNESS", "ACLD-BUDGET") for s in by[rid])
for l in d["layout"]:
    assert l["span"][0] < l["span"][1] and l["mass_kg"] > 0 and l["eta_hybrid"] > 0
' "$OUT"
expect_status 0 hda design $EX/slow-amplifier.yaml
expect_stdout '^  acld, x/L 0\.[0-9]+-0\.[0-9]+ \([0-9.]+-[0-9.]+ mm\), [0-9.]+ g: '
expect_stdout '^  acld, x/L .* core [0-9.]+ mm under PIC255-plate, PPF mode 1: [0-9.]+ Hz, g [0-9.]+, zeta'
expect_stdout '^  \* acld: best eta [0-9.]+ of [0-9]+ candidates'
expect_stdout '^    cld: best eta [0-9.]+ of [0-9]+ candidates'
expect_stdout '^    piezo-ad: best eta [0-9.]+ of [0-9]+ candidates'
expect_stdout '^  pass +ACLD-BUDGET +§3\.3 +patch 1: core and constraining piezo: '
expect_stdout 'eta alone [0-9.]+, in the layout [0-9.]+ \(bare beam [0-9.e-]+\); f [0-9.]+ Hz \([+-][0-9.]+ Hz\), peak [0-9.]+ Hz'
expect_stdout '^  pass +METHOD-ORDER +§5\.1 '
expect_stdout '^  pass +RETUNE-ORDER .*modes [0-9, ]*1$'
expect_stdout '^[0-9]+ candidate models evaluated in [0-9]+ ms$'
expect_stdout_count 0 'nan|inf'

# ---- the hybrid's loss factors: within a factor of two of the paper's ------------------
# THEORY.md 8: AD about 0.12 on modes 1-3 (Table 4), CLD 0.07-0.09 (Table 5).
# An acld target must beat the best AD candidate: the paper has no ACLD.
check "paper example: every AD target's hybrid eta within a factor 2 of Table 4's 0.12" python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
for l in d["layout"]:
    if l["method"] == "piezo-ad":
        assert 0.06 <= l["eta_hybrid"] <= 0.24, l
    else:
        ad = [c for c in l["candidates"] if c["method"] == "piezo-ad"][0]
        assert l["eta_hybrid"] > ad["eta"] > 0.06, (l, ad)
' "$J"

# ---- design -> layout.yaml -> verify: the same numbers -----------------------------
expect_status 0 hda design --json -o $T_TMP/layout.yaml $EX/slow-amplifier.yaml
cp "$OUT" "$T_TMP/d.json"
expect_status 0 hda verify --json $T_TMP/layout.yaml
check "verify of the written layout repeats design's spans, eta and frequencies" python3 -c '
import json, sys
d, v = (json.load(open(f)) for f in sys.argv[1:3])
dl = {l["mode"]: l for l in d["layout"]}
vl = {l["mode"]: l for l in v["layout"]}
assert dl.keys() == vl.keys(), (dl.keys(), vl.keys())
for m in dl:
    a, b = dl[m], vl[m]
    assert a["method"] == b["method"]
    assert all(abs(x - y) < 1e-9 for x, y in zip(a["span"], b["span"])), (a["span"], b["span"])
    assert abs(a["eta_hybrid"] - b["eta_hybrid"]) <= 1e-4 * a["eta_hybrid"], (m, a, b)
    assert abs(a["delta_f_hz"] - b["delta_f_hz"]) <= 1e-3, (m, a, b)
' "$T_TMP/d.json" "$OUT"
expect_status 0 hda verify $T_TMP/layout.yaml
expect_stdout '^Verify Paper cantilever, slow amplifier'

# verify fails (exit 1) on a layout that breaks a rule: overlapping patches
# (of cld and piezo-ad: two acld patches on one face are refused as input)
expect_status 0 hda design -o $T_TMP/layout.yaml $C/design-amplitude.yaml
awk '/^    target: 1$/ { t = 1 } t && /^    span:/ { print "    span: [0.30, 0.50]"; t = 0; next } { print }' \
    $T_TMP/layout.yaml > $T_TMP/overlap.yaml
expect_status 1 hda verify $T_TMP/overlap.yaml
expect_stdout '^  fail +NO-OVERLAP'

# ---- recommend: rules only, fast ---------------------------------------------------
expect_status 0 hda recommend $EX/paper-cantilever.yaml
expect_stdout '^mass budget per patch: 3\.[0-9]+ g'
expect_stdout '^mode 3, 350\.9[0-9] Hz: peak 0\.49[0-9]-1\.000'
expect_stdout '^mode 1, 20\.00 Hz: no strain-energy peak'
expect_stdout '^  piezo-ad +[0-9]+ candidates?: x/L'
expect_status 0 hda recommend --json $EX/paper-cantilever.yaml
check "recommend --json: targets highest first, each with proposals" python3 -c '
import json, sys
t = json.load(open(sys.argv[1]))["targets"]
assert [x["mode"] for x in t] == [3, 2, 1]
assert all(x["proposals"] for x in t) and not t[2]["has_peak"]
' "$OUT"

# ---- rules ---------------------------------------------------------------------------
expect_status 0 hda rules
expect_stdout '^AD-COVERAGE +§3\.1\.2 +warning +ad-peak-coverage +checked by piezo-ad'
expect_stdout '^CLD-CORE-THICKNESS +§3\.3 +error +cld-core-thickness +checked by cld'
expect_no_stdout 'checked by nobody'
expect_status 0 hda rules --json
check "rules --json lists every rule with a checker" python3 -c '
import json, sys
r = json.load(open(sys.argv[1]))["rules"]
assert len(r) >= 11 and all(x["checked_by"] != "nobody" for x in r)
' "$OUT"
expect_status 2 hda rules --rulebook no-such-book
expect_stderr "no rulebook 'no-such-book'"

# a rulebook of one's own, selected by path, with a rule nobody checks
sed 's/^name: paper-2020/name: mine/' rules/paper-2020.yaml > $T_TMP/mine.yaml
cat >> $T_TMP/mine.yaml <<'YAML'
  - id: MY-RULE
    section: "0"
    text: A rule no method provides.
    kind: telepathy
    severity: error
YAML
sed "s|  rulebook: paper-2020|  rulebook: $T_TMP/mine.yaml|" $EX/paper-cantilever.yaml > $T_TMP/mine-beam.yaml
expect_status 0 hda design $T_TMP/mine-beam.yaml
expect_stdout '^  unchecked +MY-RULE +§0 +no loaded method provides rule kind .telepathy.'
expect_stdout 'rulebook mine'

# ---- usage ---------------------------------------------------------------------------
for c in design verify recommend rules; do
    expect_status 0 hda $c --help
    expect_stdout "^Usage: hda $c"
done
expect_status 2 hda design
expect_status 2 hda verify --bogus x.yaml

# No cap on the transducers a design lists: ten (the old cap was eight).
sed 's/transducers: \[P-876.A12\]/transducers: [P-876.A12, P-876.A12, P-876.A12, P-876.A12, P-876.A12, P-876.A12, P-876.A12, P-876.A12, P-876.A12, P-876.A12]/' \
    "$EX/paper-cantilever.yaml" >"$T_TMP/ten.yaml"
check "the config lists ten transducers" grep -q 'P-876.A12, P-876.A12, P-876.A12, P-876.A12, P-876.A12, P-876.A12, P-876.A12, P-876.A12, P-876.A12, P-876.A12' "$T_TMP/ten.yaml"
expect_status 0 hda recommend "$T_TMP/ten.yaml"
expect_stdout '^  piezo-ad  3 candidates: '

done_testing
