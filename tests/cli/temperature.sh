#!/bin/sh
# Temperature ranges: analysis.temperature: [low, high] with temperature_points.
# Bad ranges are located errors; analyze, sweep, design, verify and plot give
# the half-power loss factor at each temperature, the middle one equal to the
# analysis at the range's middle; a constant-modulus core is flat over
# temperature; design ranks by the worst case and its -o layout verifies with
# the same numbers.
. "$(dirname "$0")/lib.sh"
EX=configs/examples

# beam FILE TEMPERATURE-LINES...: the full-coverage ISD112 sandwich of Table 3.
beam() {
    f=$1
    shift
    {
        printf '%s\n' 'hda: 1' 'name: temperature' \
            'beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082, boundary: clamped-free}' \
            'mesh: {elements: 60}' 'analysis:' '  modes: 3' '  band: [1 Hz, 1000 Hz]'
        for l in "$@"; do printf '  %s\n' "$l"; done
        printf '%s\n' 'patches:' \
            "  - {method: cld, span: [0, 1], target: 1, core: {material: $CORE, thickness: 0.254 mm}, constraining: {material: Al-6082, thickness: 0.5 mm}}"
    } >"$f"
}
CORE=ISD112-master

# ---- bad ranges: located, exit 2 ---------------------------------------------------------
bad() {
    beam "$T_TMP/bad.yaml" "$1" ${2:+"$2"}
    expect_status 2 hda analyze "$T_TMP/bad.yaml"
    expect_stderr_text "$3"
}
bad 'temperature: [0 degC]' '' 'bad.yaml:8:16: analysis.temperature: expected one temperature or a range [low, high], e.g. [0 degC, 40 degC]'
bad 'temperature: [40 degC, 0 degC]' '' 'bad.yaml:8:16: analysis.temperature: the range must run from low to high, got 40 degC to 0 degC'
bad 'temperature: 20 degC' 'temperature_points: 3' 'bad.yaml:9:23: analysis.temperature_points: applies to a temperature range only: give analysis.temperature as [low, high]'
bad 'temperature: [0 degC, 40 degC]' 'temperature_points: 1' 'bad.yaml:9:23: analysis.temperature_points: a range needs at least 2 points, got 1'
bad 'temperature: [0 degC, 40 degC]' 'temperature_points: 22' 'bad.yaml:9:23: analysis.temperature_points'
bad 'temperature: [0 degC, 40 degC]' 'temperature_points: many' 'bad.yaml:9:23: analysis.temperature_points'
bad 'temperature: [-300 degC, 40 degC]' '' 'analysis.temperature'
bad 'temperature: [0 degC, hot]' '' 'analysis.temperature'

# ---- analyze: one column per temperature, the middle one the analysis itself -------------
beam "$T_TMP/range.yaml" 'temperature: [0 degC, 40 degC]'
expect_status 0 hda analyze "$T_TMP/range.yaml"
expect_stdout_text "half-power loss factor over 0-40 °C (modes and controllers as at 20 °C; '-': no peak in the mode's band)"
expect_stdout '^mode +0 °C +10 °C +20 °C +30 °C +40 °C +worst$'
expect_stdout_count 3 '^   [123] +[0-9.e-]+ +[0-9.e-]+ +[0-9.e-]+ +[0-9.e-]+ +[0-9.e-]+ [0-9.e-]+ at (0|10|20|30|40) °C$'
expect_status 0 hda analyze --json "$T_TMP/range.yaml"
cp "$OUT" "$T_TMP/range.json"
beam "$T_TMP/mid.yaml" 'temperature: 20 degC'
expect_status 0 hda analyze --json "$T_TMP/mid.yaml"
check "analyze: 5 temperatures, the middle one the 20 degC analysis, the worst the least, the ISD112 core softening the loss factor at 40 degC" python3 - "$T_TMP/range.json" "$OUT" <<'PY'
import json, sys
r, m = (json.load(open(f)) for f in sys.argv[1:3])
for a, b in zip(r["modes"], m["modes"]):
    t = a["over_temperature"]
    ts = [p["temperature_c"] for p in t["points"]]
    eta = [p["half_power"] for p in t["points"]]
    peak = [p["peak_hz"] for p in t["points"]]
    assert ts == [0, 10, 20, 30, 40], t
    assert abs(eta[2] - b["loss_factor"]["half_power"]) <= 1e-9 * b["loss_factor"]["half_power"], (t, b)
    assert abs(a["loss_factor"]["half_power"] - b["loss_factor"]["half_power"]) <= 1e-12, (a, b)
    assert t["worst"] == min(eta), t
    assert t["worst_temperature_c"] == ts[eta.index(t["worst"])]
    assert all(x > 0 for x in eta) and len(set(eta)) == 5, t
    assert peak[0] > peak[4], t  # the core is stiffer when cold
PY

# A core of constant modulus: the same loss factor at every temperature.
CORE=ISD112
beam "$T_TMP/flat.yaml" 'temperature: [0 degC, 40 degC]' 'temperature_points: 3'
expect_status 0 hda analyze --json "$T_TMP/flat.yaml"
check "a constant-modulus core is flat over temperature" python3 -c '
import json, sys
for m in json.load(open(sys.argv[1]))["modes"]:
    eta = [p["half_power"] for p in m["over_temperature"]["points"]]
    assert len(eta) == 3 and max(eta) - min(eta) <= 1e-12 * max(eta), eta
' "$OUT"
CORE=ISD112-master

# ---- sweep: a column per temperature and the worst -------------------------------------
expect_status 0 hda sweep --csv --param thickness --layer core --values '0.127 mm,0.254 mm' --modes 1,2 "$T_TMP/range.yaml"
expect_stdout '^thickness_m,eta_hp_mode1,eta_mse_mode1,eta_hp_mode1_0C,eta_hp_mode1_10C,eta_hp_mode1_20C,eta_hp_mode1_30C,eta_hp_mode1_40C,eta_hp_worst_mode1,eta_hp_mode2,'
check "sweep: the worst column is the least per-temperature value, the 20 degC one the hp column" python3 -c '
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 2
for r in rows:
    for m in (1, 2):
        ts = [float(r[f"eta_hp_mode{m}_{t}C"]) for t in (0, 10, 20, 30, 40)]
        assert float(r[f"eta_hp_worst_mode{m}"]) == min(ts), r
        assert abs(ts[2] - float(r[f"eta_hp_mode{m}"])) <= 1e-5 * ts[2], r
' "$OUT"
expect_status 0 hda sweep --param thickness --layer core --values '0.127 mm,0.254 mm' --modes 1 "$T_TMP/range.yaml"
expect_stdout 'mode 1 worst'
expect_stdout_text "worst: the least hp over 0-40 °C (5 temperatures; --csv and --json give each), and where"

# ---- design: the worst case ranks, and the layout verifies with the same numbers ----------
expect_status 0 hda design --json -o "$T_TMP/range-layout.yaml" $EX/temperature-range.yaml
cp "$OUT" "$T_TMP/design.json"
expect_status 0 hda verify --json "$T_TMP/range-layout.yaml"
cp "$OUT" "$T_TMP/verify.json"
expect_status 0 hda design -o "$T_TMP/20C-layout.yaml" $EX/temperature-20C.yaml
expect_stdout_count 0 'over temperature'
sed 's/^  temperature: 20 degC$/  temperature: [0 degC, 40 degC]/' "$T_TMP/20C-layout.yaml" >"$T_TMP/20C-over-range.yaml"
expect_status 0 hda verify --json "$T_TMP/20C-over-range.yaml"
check "design over 0-40 degC: verify gives its numbers; its worst case beats the 20 degC design's on every target" python3 - "$T_TMP/design.json" "$T_TMP/verify.json" "$OUT" <<'PY'
import json, sys
d, v, c = (json.load(open(f)) for f in sys.argv[1:4])
dl = {e["mode"]: e for e in d["layout"]}
vl = {e["mode"]: e for e in v["layout"]}
cl = {e["mode"]: e for e in c["layout"]}
assert sorted(dl) == sorted(vl) == sorted(cl) == [1, 2, 3]
for m in dl:
    assert dl[m]["over_temperature"] == vl[m]["over_temperature"], m
    w, w20 = dl[m]["over_temperature"]["worst"], cl[m]["over_temperature"]["worst"]
    assert w >= w20, (m, w, w20)
    # Candidates were ranked by their worst case: the winner's is its best.
    ch = [x for x in dl[m]["candidates"] if x["chosen"]][0]
    assert all(x["eta"] <= ch["eta"] for x in dl[m]["candidates"] if "eta" in x)
assert any(dl[m]["over_temperature"]["worst"] > 1.05 * cl[m]["over_temperature"]["worst"] for m in dl)
PY
expect_status 0 hda design $EX/temperature-range.yaml
expect_stdout_count 3 '^  eta over temperature: [0-9.]+ at 0 °C, [0-9.]+ at 10 °C, [0-9.]+ at 20 °C, [0-9.]+ at 30 °C, [0-9.]+ at 40 °C; worst [0-9.]+ at [0-9]+ °C$'
expect_stdout_count 3 '^  \* cld: best worst eta over 0-40 °C [0-9.]+ of [0-9]+ candidates'

# ---- plot: the loss factor against temperature ------------------------------------------
expect_status 0 hda plot --dir "$T_TMP/plots" --only temperature "$T_TMP/range.yaml"
expect_stdout_text "$T_TMP/plots/temperature.svg: temperature, 3 curves: mode 1; mode 2; mode 3"
check "temperature.svg is drawn" test -s "$T_TMP/plots/temperature.svg"
expect_status 2 hda plot --dir "$T_TMP/plots2" --only temperature "$T_TMP/mid.yaml"
expect_stderr_text 'mid.yaml:8:16: analysis.temperature: plot --only temperature needs analysis.temperature as a range [low, high]'
expect_status 0 hda plot --dir "$T_TMP/plots3" --only frf,layout "$T_TMP/range.yaml"
expect_stdout_count 0 'temperature'
done_testing
