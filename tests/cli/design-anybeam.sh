#!/bin/sh
# The cases of issue 9, off the paper's cantilever: peaks that collide on a
# clamped-clamped beam, a free-free bar, a bar narrower than the transducer,
# targets the analysis does not cover, an invalid patches: block; each design
# round-trips through -o, verify, analyze and plot with the same numbers.
. "$(dirname "$0")/lib.sh"

C=tests/cli/configs

# same_numbers DESIGN.json VERIFY.json: spans, frequencies, eta, peak, a_max,
# gain margins and every rule's status but the design-history ones agree.
same_numbers() {
    python3 - "$1" "$2" <<'PY'
import json, sys
d, v = (json.load(open(f)) for f in sys.argv[1:3])
dl = {e["mode"]: e for e in d["layout"]}
vl = {e["mode"]: e for e in v["layout"]}
assert sorted(dl) == sorted(vl), (sorted(dl), sorted(vl))
for m in dl:
    for k in ("span", "frequency_hz", "delta_f_hz", "eta_hybrid", "peak_hz", "a_max_m",
              "controller"):
        assert dl[m].get(k) == vl[m].get(k), (m, k, dl[m].get(k), vl[m].get(k))
ds = {(r["id"], r.get("patch")): r["status"] for r in d["rules"]}
vs = {(r["id"], r.get("patch")): r["status"] for r in v["rules"]}
for k, s in ds.items():
    assert vs.get(k) == s, (k, s, vs.get(k))
PY
}

# round_trip CONFIG: design -o, then verify, analyze and plot on the layout.
round_trip() {
    cfg=$1
    expect_status 0 hda design --json -o "$T_TMP/layout.yaml" "$cfg"
    cp "$OUT" "$T_TMP/design.json"
    expect_status 0 hda verify --json "$T_TMP/layout.yaml"
    cp "$OUT" "$T_TMP/verify.json"
    check "$cfg: design and verify give the same numbers and rule statuses" \
        same_numbers "$T_TMP/design.json" "$T_TMP/verify.json"
    expect_status 0 hda analyze --json "$T_TMP/layout.yaml"
    check "$cfg: frequency_hz of design is analyze's undamped eigenfrequency" python3 -c '
import json, sys
d = json.load(open(sys.argv[1])); a = json.load(open(sys.argv[2]))
f = {m["index"]: m["frequency_hz"] for m in a["modes"]}
for e in d["layout"]:
    assert abs(f[e["mode"]] - e["frequency_hz"]) <= 1e-6 * f[e["mode"]], (e["mode"], f, e)
    assert e["peak_hz"] > 0 and e["eta_hybrid"] > 0
' "$T_TMP/design.json" "$OUT"
    rm -rf "$T_TMP/plots"
    expect_status 0 hda plot --dir "$T_TMP/plots" --format svg "$T_TMP/layout.yaml"
    check "$cfg: plot wrote the FRF, energies and layout" test -s "$T_TMP/plots/frf.svg" -a \
        -s "$T_TMP/plots/layout.svg" -a -s "$T_TMP/plots/energy-mode1.svg"
}

# ---- clamped-clamped: modes 1 and 3 both peak at mid-span ------------------------------
round_trip $C/anybeam-cc-steel.yaml
check "clamped-clamped: no two patches overlap, every loop keeps a gain margin >= 2" python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
s = sorted(e["span"] for e in d["layout"])
assert len(s) == 3, s
assert all(a[1] <= b[0] + 1e-9 for a, b in zip(s, s[1:])), s
for e in d["layout"]:
    assert e["controller"]["gain_margin"] >= 2, e
    assert e["eta_hybrid"] >= 1.5 * [m for m in d["modes"] if m["index"] == e["mode"]][0]["bare_loss_factor"]
' "$T_TMP/design.json"
expect_status 0 hda design $C/anybeam-cc-steel.yaml
expect_stdout '^  placed: fitted into the free room of its peak \(x/L [0-9.]+-[0-9.]+\) beside the mode-3 patch'
expect_stdout 'gain margin [0-9.]+'
expect_stdout 'a_max [0-9.e-]+ mm at x/L 0.37'
expect_stdout '^  pass +LOOP-STABILITY'
expect_stdout '^  pass +ADDS-DAMPING'

# ---- free-free: rigid-body modes must not spoil the loop ----------------------------------
round_trip $C/anybeam-free-free.yaml
check "free-free: the AD patch damps mode 1 well above the bare bar" python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
e = d["layout"][0]
assert e["method"] == "piezo-ad" and e["eta_hybrid"] > 0.05, e
assert e["controller"]["gain_margin"] >= 2 and e["a_max_m"] < 0.05, e
' "$T_TMP/design.json"

# ---- narrower than the transducer -----------------------------------------------------------
round_trip $C/anybeam-narrow.yaml
check "narrow bar: a transducer that fits the 30 mm bar" python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
assert all("P-876.A12" not in e["description"] for e in d["layout"]), d["layout"]
' "$T_TMP/design.json"
expect_status 0 hda design $C/anybeam-narrow-named.yaml
expect_stderr 'piezo-ad: no candidate for mode 2: P-876.A12 is wider than the 30 mm beam'
expect_stdout '^  cld, x/L'

# ---- a patch left out is out of the written layout too --------------------------------------
expect_status 1 hda design --json -o "$T_TMP/dropped.yaml" $C/anybeam-dropped.yaml
cp "$OUT" "$T_TMP/design.json"
expect_stderr "design: mode 2's piezo-ad patch is left out: the layout shows no half-power peak of mode 2"
check "left out: one patch in the report and in the -o file" python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
assert [e["mode"] for e in d["layout"]] == [1], d["layout"]
assert open(sys.argv[2]).read().count("- method:") == 1
fails = {r["id"] for r in d["rules"] if r["status"] == "fail"}
assert fails == {"ADDS-DAMPING"}, fails
' "$T_TMP/design.json" "$T_TMP/dropped.yaml"
expect_status 1 hda verify --json "$T_TMP/dropped.yaml"
check "left out: verify gives the same numbers" same_numbers "$T_TMP/design.json" "$OUT"

# ---- a patch unstable alone: plot leaves its curve out and draws the rest --------------------
rm -rf "$T_TMP/uplots"
expect_status 0 hda verify $C/anybeam-unstable-alone.yaml
expect_status 0 hda plot --dir "$T_TMP/uplots" --format svg $C/anybeam-unstable-alone.yaml
expect_stdout 'patch 2 \(piezo-ad, mode 3, [0-9.]+.[0-9.]+ mm\) alone: unstable, not drawn'
expect_stdout 'patch 3 \(piezo-ad, mode 2, [0-9.]+.[0-9.]+ mm\) alone, loop closed'
expect_stderr 'plot: patch 2 \(piezo-ad, mode 3, [^)]*\) alone is not drawn: .*unstable at gain'
check "unstable alone: every other figure is there" test -s "$T_TMP/uplots/frf.svg" -a \
    -s "$T_TMP/uplots/layout.svg" -a -s "$T_TMP/uplots/energy-mode4.svg"

# ---- what the analysis does not cover is a located error -----------------------------------
expect_status 2 hda design $C/anybeam-target-beyond.yaml
expect_stderr "anybeam-target-beyond.yaml:6:19: design.targets\[2\]: mode 4 is beyond the 3 bending modes of analysis.modes"
expect_status 2 hda verify $C/anybeam-target-beyond.yaml
expect_status 2 hda recommend $C/anybeam-target-beyond.yaml
expect_status 2 hda design $C/anybeam-target-band.yaml
expect_stderr "anybeam-target-band.yaml:6:19: design.targets\[2\]: mode 3 of the bare beam is at 350.9 Hz, outside analysis.band 1-300 Hz"

# ---- design validates patches: as analyze does ------------------------------------------------
for f in anybeam-bad-patches anybeam-bad-method; do
    expect_status 2 hda analyze $C/$f.yaml
    cp "$ERR" "$T_TMP/analyze.err"
    expect_status 2 hda design $C/$f.yaml
    check "design $f: the same message as analyze" cmp -s "$ERR" "$T_TMP/analyze.err"
done
expect_stderr 'anybeam-bad-method.yaml:8:13: patches\[0\].method: unknown method .magic.'

# ---- design --plot on the designed layout ---------------------------------------------------------
rm -rf "$T_TMP/dplots"
expect_status 0 hda design --plot "$T_TMP/dplots" -o "$T_TMP/layout.yaml" $C/anybeam-cc-steel.yaml
check "design --plot: every figure" test -s "$T_TMP/dplots/frf.svg" -a -s "$T_TMP/dplots/layout.svg"

done_testing
