#!/bin/sh
# The piezo-ad plugin off the cantilever (issue 9): a free-free bar's static
# gain limit the same on every mesh, a tuned loop with a gain margin of 2 that
# damps it, the authority threshold whatever the number of modes kept, the
# failures a tuned loop reports, and design -> layout -> verify giving the
# same a_max and margin.
. "$(dirname "$0")/lib.sh"

C=tests/cli/configs

# json_get FILE EXPR: prints a Python expression over the patch report p of
# the first patch of `hda analyze --json` output FILE.
json_get() { python3 -c '
import json, sys
p = json.load(open(sys.argv[1]))["patches"][0]
print(eval(sys.argv[2]))' "$1" "$2"; }

# with_key FILE KEY VALUE OUT: FILE with the line "  KEY: ..." set to VALUE.
with_key() { sed "s/^\(  $2:\).*/\1 $3/" "$1" >"$4"; }

# ---- the free-free bar -------------------------------------------------------------------
expect_status 0 hda analyze $C/piezo-free-free.yaml
expect_stdout 'controller   PPF on mode 1 .*\(tuned\)'
expect_stdout 'stability    stable, gain margin [0-9.]+ \(unstable from g = 78\.72; static limit g = 78\.72'
expect_stdout 'a_max [0-9.]+ mm of amplitude at the response point \(x/L 1\)'
expect_no_stdout 'tip'
expect_status 0 hda analyze --json $C/piezo-free-free.yaml
cp "$OUT" "$T_TMP/ff.json"
check "free-free: the tuned loop keeps a gain margin of 2 and damps the bar" python3 -c '
import json, sys
p = json.load(open(sys.argv[1]))["patches"][0]
c = p["controller"]
assert set(["law", "mode", "cutoff_hz", "gain", "damping", "gain_margin"]) <= set(c), c
assert c["law"] == "ppf" and c["mode"] == 1 and c["tuned"] and c["admissible"], c
assert c["gain_margin"] >= 2 and c["gain_margin"] == p["gain_margin"], c
assert c["adds_damping"] is True, c
assert p["loss_factor_half_power"] > 0.1 > 10 * p["loss_factor_open_loop"], p
assert 0 < p["a_max_m"] < 1e-2 and p["response_at"] == 1, p
' "$T_TMP/ff.json"
# Meshes of the issue (test_piezo runs them all), where the old model gave
# 202.75, 177.97, 8.3e-6, "converged on 0 of 2 modes" or "unstable at gain 1e-09".
for ne in 40 50 53 56 100 200; do
    with_key $C/piezo-free-free.yaml elements $ne "$T_TMP/ff$ne.yaml"
    expect_status 0 hda analyze --json "$T_TMP/ff$ne.yaml"
    check "free-free, $ne elements: static limit and tuned loss factor as at 52" python3 -c '
import json, sys
a = json.load(open(sys.argv[1]))["patches"][0]
b = json.load(open(sys.argv[2]))["patches"][0]
def near(x, y, tol):
    assert abs(x - y) <= tol * abs(y), (x, y)
near(b["gain_static_max"], a["gain_static_max"], 1e-6)
near(b["gain_max"], b["gain_static_max"], 1e-6)
near(b["loss_factor_half_power"], a["loss_factor_half_power"], 1e-4)
assert b["controller"]["gain_margin"] >= 2, b["controller"]
' "$T_TMP/ff.json" "$OUT"
done

# ---- the authority threshold -------------------------------------------------------------
# The reduced model keeps six bending modes beyond analysis.modes.
for n in 4 8 13 20; do
    sed "s/modes: 4,/modes: $n,/" $C/piezo-tip-patch.yaml >"$T_TMP/tip$n.yaml"
    expect_status 0 hda analyze --json "$T_TMP/tip$n.yaml"
    cp "$OUT" "$T_TMP/tip$n.json"
done
check "x/L 0.748-0.835: accepted, the same authority with 10 to 26 modes kept" python3 -c '
import json, sys
p = [json.load(open(f))["patches"][0] for f in sys.argv[1:]]
k = [q["controller"]["authority"] for q in p]
assert all(abs(x - k[0]) <= 1e-5 * k[0] for x in k), k
assert 1e-6 < k[0] < 1e-2, k
assert all(q["controller"]["adds_damping"] for q in p), p
assert all(q["loss_factor_half_power"] > 2 * q["loss_factor_open_loop"] for q in p), p
' "$T_TMP/tip4.json" "$T_TMP/tip8.json" "$T_TMP/tip13.json" "$T_TMP/tip20.json"
for n in 4 13 20; do
    sed "s/modes: 4,/modes: $n,/" $C/piezo-centred.yaml >"$T_TMP/centred$n.yaml"
    expect_status 2 hda analyze "$T_TMP/centred$n.yaml"
    expect_stderr 'centred'"$n"'\.yaml:11:5: patches\[0\]: the patch can neither drive nor sense mode 2'
done

# ---- what a tuned loop flags, what fails -------------------------------------------------
# No admissible setting: flagged in the report, the start values kept.
expect_status 0 hda analyze $C/piezo-tight-shift.yaml
expect_stdout '^  note         tuning found no PPF setting on mode 1 that is stable with a gain margin of 2,'
expect_stdout 'keeps one peak within a 0.001% shift and adds damping: the start values are kept$'
expect_status 0 hda analyze --json $C/piezo-tight-shift.yaml
check "tight shift bound: admissible false and the note in the JSON" python3 -c '
import json, sys
p = json.load(open(sys.argv[1]))["patches"][0]
assert p["controller"]["tuned"] and p["controller"]["admissible"] is False, p["controller"]
assert p["note"].startswith("tuning found no PPF setting on mode 1"), p
' "$OUT"
# Past the static limit by hand: unstable, in words, exit 3.
sed 's/tune: true}/cutoff: 260 Hz, gain: 80, damping: 0.3}/' $C/piezo-free-free.yaml \
    >"$T_TMP/ff-unstable.yaml"
expect_status 3 hda analyze "$T_TMP/ff-unstable.yaml"
expect_stderr 'the PPF loop on mode 1 is unstable at gain 80: it is stable only below g = 78\.72'
# Bad controller settings: file:line:column, the key, exit 2.
sed 's/tune: true}/tune: true, max_shift: 0}/' $C/piezo-free-free.yaml >"$T_TMP/ff-bad.yaml"
expect_status 2 hda analyze "$T_TMP/ff-bad.yaml"
expect_stderr 'ff-bad\.yaml:27:[0-9]+: patches\[0\]\.controller\.max_shift: must be positive'

# ---- design -> layout -> verify -----------------------------------------------------------
expect_status 0 hda design --json -o "$T_TMP/bar-layout.yaml" $C/piezo-bar-design.yaml
cp "$OUT" "$T_TMP/bar-design.json"
expect_status 0 hda verify --json "$T_TMP/bar-layout.yaml"
cp "$OUT" "$T_TMP/bar-verify.json"
check "free-free bar: design damps mode 1, verify of its layout reads the same a_max" python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))["layout"][0]
v = json.load(open(sys.argv[2]))["layout"][0]
assert d["method"] == "piezo-ad" and d["eta_hybrid"] > 0.1, d
assert d["a_max_m"] == v["a_max_m"] and d["eta_hybrid"] == v["eta_hybrid"], (d, v)
' "$T_TMP/bar-design.json" "$T_TMP/bar-verify.json"
check "the layout carries the settings at full precision" \
    grep -Eq 'cutoff: [0-9]+\.[0-9]{12,} Hz, gain: [0-9]+\.[0-9]{12,}' "$T_TMP/bar-layout.yaml"
expect_status 0 hda analyze --json "$T_TMP/bar-layout.yaml"
check "the layout's loop keeps its gain margin of 2" python3 -c '
import json, sys
p = json.load(open(sys.argv[1]))["patches"][0]
assert p["controller"]["gain_margin"] >= 2 and p["stable"], p
' "$OUT"
# A saturation cut (mode 2 at 0.3 mm) survives the round trip: the same
# a_max and HARDWARE-LIMITS verdict.
expect_status 0 hda design --json -o "$T_TMP/paper-layout.yaml" configs/examples/paper-cantilever.yaml
cp "$OUT" "$T_TMP/paper-design.json"
expect_status 0 hda verify --json "$T_TMP/paper-layout.yaml"
check "paper cantilever: design and verify agree on a_max and hardware limits" python3 -c '
import json, sys
d, v = (json.load(open(f)) for f in sys.argv[1:])
a = {l["mode"]: l.get("a_max_m") for l in d["layout"]}
b = {l["mode"]: l.get("a_max_m") for l in v["layout"]}
assert a == b, (a, b)
assert abs(a[2] - 3e-4) < 1e-9, a
hw = lambda x: [(r["status"], r["message"]) for r in x["rules"] if r["id"] == "HARDWARE-LIMITS"]
assert hw(d) == hw(v), (hw(d), hw(v))
' "$T_TMP/paper-design.json" "$OUT"

done_testing
