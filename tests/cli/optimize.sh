#!/bin/sh
# hda optimize: the optimum is never worse than the rule design, its -o
# layout verifies with the same numbers, -j does not change a byte, the
# objectives and the ordering rule switch as documented, and every bad
# option or config is a located error with its exit status.
. "$(dirname "$0")/lib.sh"

C=tests/cli/configs
S=$C/optimize-small.yaml
N="--evaluations 24"

# json_check FILE PYTHON: runs PYTHON with d = the JSON document of FILE;
# it prints what it got against what it wanted and exits 1 on a mismatch.
json_check() {
    python3 - "$1" <<PY
import json, math, sys
d = json.load(open(sys.argv[1]))
$2
PY
}

# ---- the command end to end --------------------------------------------------
expect_status 0 hda optimize --json $N -o "$T_TMP/opt.yaml" $S
cp "$OUT" "$T_TMP/opt.json"
check "optimize --json: targets carry mode, eta_rules, eta_optimum and gap_percent" json_check "$T_TMP/opt.json" '
t = d["targets"]
assert [x["mode"] for x in t] == [1, 2], t
for x in t:
    for k in ("eta_rules", "eta_optimum", "gap_percent"):
        assert isinstance(x[k], (int, float)) and math.isfinite(x[k]), (k, x)
    want = 100 * (x["eta_optimum"] - x["eta_rules"]) / x["eta_optimum"]
    assert abs(x["gap_percent"] - want) < 0.01, ("gap", x["gap_percent"], "want", want)'
check "optimize --json: the optimum's smallest eta is no worse than the rules' (min objective)" json_check "$T_TMP/opt.json" '
got = min(x["eta_optimum"] for x in d["targets"]); rules = min(x["eta_rules"] for x in d["targets"])
print("optimum", got, "rules", rules)
assert got >= rules and abs(d["objective_optimum"] - got) < 1e-6 and abs(d["objective_rules"] - rules) < 1e-6'
check "optimize --json: at most the 24 evaluations asked for, at least one per screened choice" json_check "$T_TMP/opt.json" '
print("evaluations", d["evaluations"], "screened", d["screened"])
assert d["screened"] <= d["evaluations"] <= 24 and d["screened"] >= 1 and d["searched"] >= 1'

# -o: hda verify reads the optimum back to the same loss factors (%.6g).
expect_status 0 hda verify --json "$T_TMP/opt.yaml"
cp "$OUT" "$T_TMP/verify.json"
check "optimize -o: hda verify of the layout gives eta_optimum for every target" python3 - "$T_TMP/opt.json" "$T_TMP/verify.json" <<'PY'
import json, sys
o = json.load(open(sys.argv[1])); v = json.load(open(sys.argv[2]))
got = {m["index"]: list(m["loss_factor"].values())[0] for m in v["modes"]}
for t in o["targets"]:
    print("mode", t["mode"], "verify", got[t["mode"]], "optimize", t["eta_optimum"])
    assert got[t["mode"]] == t["eta_optimum"]
PY
check "optimize -o: the layout says who wrote it from which config" \
    grep -q "^# Layout written by hda optimize from $S; check it with hda verify.$" "$T_TMP/opt.yaml"
check "optimize -o: the layout's patches are within the beam and do not overlap" python3 - "$T_TMP/opt.json" <<'PY'
import json, sys
spans = sorted(p["span"] for p in json.load(open(sys.argv[1]))["layout"])
print(spans)
assert all(0 <= a < b <= 1 for a, b in spans)
assert all(spans[i][1] <= spans[i + 1][0] + 1e-12 for i in range(len(spans) - 1))
PY

# The text report: the table, the layout, the rules broken, the counts.
expect_status 0 hda optimize $N $S
expect_stdout '^mode  eta rules  eta optimum  gap$'
expect_stdout '^   1 +[0-9.]+ +[0-9.]+ +-?[0-9.]+ %$'
expect_stdout '^rules the optimum breaks:$'
expect_stdout '^[0-9]+ choices of method and layers, [0-9]+ screened, [0-9]+ searched; [0-9]+ layout models evaluated in [0-9]+ ms$'

# -j: the same bytes (but the time) for 1 and 2 threads.
for j in 1 2; do
    expect_status 0 hda optimize --json $N -j $j -o "$T_TMP/j$j.yaml" $S
    sed 's/"seconds": [0-9.]*//' "$OUT" >"$T_TMP/j$j.json"
done
check "optimize -j 2: the JSON document is -j 1's" cmp "$T_TMP/j1.json" "$T_TMP/j2.json"
check "optimize -j 2: the layout is -j 1's" cmp "$T_TMP/j1.yaml" "$T_TMP/j2.yaml"

# --objective sum with weights: the reported objectives are the weighted sums.
expect_status 0 hda optimize --json $N --objective sum --weights 1:0.5,2:3 $S
cp "$OUT" "$T_TMP/sum.json"
check "optimize --objective sum --weights 1:0.5,2:3: objectives are 0.5 eta1 + 3 eta2, optimum >= rules" json_check "$T_TMP/sum.json" '
w = {1: 0.5, 2: 3}
r = sum(w[x["mode"]] * x["eta_rules"] for x in d["targets"])
o = sum(w[x["mode"]] * x["eta_optimum"] for x in d["targets"])
print("rules", d["objective_rules"], "want", r, "optimum", d["objective_optimum"], "want", o)
assert d["objective"] == "sum" and abs(d["objective_rules"] - r) < 1e-5 and abs(d["objective_optimum"] - o) < 1e-5
assert d["objective_optimum"] >= d["objective_rules"]'

# --no-ordering-rule: reported, and the optimum still no worse than the rules.
expect_status 0 hda optimize --json $N --no-ordering-rule $S
cp "$OUT" "$T_TMP/noorder.json"
check "optimize --no-ordering-rule: ordering_rule false, more choices than with it" python3 - "$T_TMP/noorder.json" "$T_TMP/opt.json" <<'PY'
import json, sys
a = json.load(open(sys.argv[1])); b = json.load(open(sys.argv[2]))
print("choices without", a["choices"], "with", b["choices"])
assert a["ordering_rule"] is False and b["ordering_rule"] is True and a["choices"] > b["choices"]
assert a["objective_optimum"] >= a["objective_rules"]
PY

# A temperature range: every eta is the worst over its points, so at most
# what hda verify reports at the reference temperature (one of the points).
sed -e 's/analysis: {modes: 3,/analysis: {modes: 3, temperature: [0 degC, 40 degC],/' \
    -e 's/cores: \[ISD112\]/cores: [ISD112-master]\n      core_thickness: [0.254 mm]/' -e '/piezo-ad:/,$d' $S >"$T_TMP/range.yaml"
expect_status 0 hda optimize --json --evaluations 12 -o "$T_TMP/range-opt.yaml" "$T_TMP/range.yaml"
cp "$OUT" "$T_TMP/range.json"
expect_status 0 hda verify --json "$T_TMP/range-opt.yaml"
check "optimize over 0-40 degC: 5 points, each eta_optimum (worst) <= verify's eta at 20 degC" python3 - "$T_TMP/range.json" "$OUT" <<'PY'
import json, sys
o = json.load(open(sys.argv[1])); v = json.load(open(sys.argv[2]))
ref = {m["index"]: m["loss_factor"]["half_power"] for m in v["modes"]}
assert o["temperature_points"] == 5, o["temperature_points"]
for t in o["targets"]:
    print("mode", t["mode"], "worst", t["eta_optimum"], "at 20 degC", ref[t["mode"]])
    assert 0 < t["eta_optimum"] <= ref[t["mode"]] * (1 + 1e-9)
PY

# Nothing to search (no method can propose a patch): the rule layout is the
# optimum, said so, and its -o file verifies.
expect_status 0 hda optimize --json $N -o "$T_TMP/none.yaml" $C/optimize-no-candidates.yaml
check "optimize without candidates: from_rules, an empty layout, gaps 0" json_check "$OUT" '
assert d["from_rules"] is True and d["layout"] == [] and all(x["gap_percent"] == 0 for x in d["targets"]), d'
expect_status 1 hda verify "$T_TMP/none.yaml"
expect_stdout 'fail +ADDS-DAMPING'

# A progress bar on a terminal: the design's, then the search's four steps.
if command -v script >/dev/null 2>&1; then
    script -qec "$HDA_BIN optimize $N $S" /dev/null >"$T_TMP/tty" 2>&1 </dev/null
    check "optimize on a terminal: the bar runs from 0/4 to 4/4" sh -c \
        "tr '\r' '\n' <'$T_TMP/tty' | grep -q '^hda optimize \[ *\] 0/4' &&
         tr '\r' '\n' <'$T_TMP/tty' | grep -q '^hda optimize \[#\{30\}\] 4/4'"
    check "optimize on a terminal: the report starts on a clean line" sh -c \
        "tr '\r' '\n' <'$T_TMP/tty' | grep -q '^Optimize Optimize test cantilever: '"
else
    ok "# SKIP the progress bar: no script(1)"
fi
expect_status 0 hda optimize -q $N $S
expect_stderr_empty

# ---- errors: usage (2), config (2, located), plugins (4) ----------------------
expect_status 2 hda optimize
expect_stderr 'Usage: hda optimize'
expect_status 2 hda optimize $S $S
expect_status 2 hda optimize --evaluations 9 $S
expect_stderr_text "hda optimize: --evaluations expects a whole number from 10 to 100000, got '9'"
expect_status 2 hda optimize --evaluations lots $S
expect_stderr_text "got 'lots'"
expect_status 2 hda optimize --keep 0 $S
expect_stderr_text "hda optimize: --keep expects a whole number from 1 to 64, got '0'"
expect_status 2 hda optimize -j 0 $S
expect_stderr_text "hda optimize: -j/--jobs expects a whole number from 1 to 256, got '0'"
expect_status 2 hda optimize --objective max $S
expect_stderr_text "hda optimize: --objective expects min or sum, got 'max'"
expect_status 2 hda optimize --weights 1:2 $S
expect_stderr_text "hda optimize: --weights needs --objective sum"
expect_status 2 hda optimize --objective sum --weights 3:2 $S
expect_stderr_text "hda optimize: --weights item 1: mode 3 is not one of design.targets of $S"
expect_status 2 hda optimize --objective sum --weights 1:2,2:-1 $S
expect_stderr_text "hda optimize: --weights item 2: expected MODE:WEIGHT with a positive weight"
expect_status 2 hda optimize --objective sum --weights 1:2x $S
expect_stderr_text "--weights item 1: expected MODE:WEIGHT"
expect_status 2 hda optimize --bogus $S
expect_status 2 hda optimize "$T_TMP/missing.yaml"
expect_stderr_text "missing.yaml"
# A located config error, before any search.
sed 's/^mesh: {elements: 40}/mesh: {elements: 40, colour: red}/' $S >"$T_TMP/badkey.yaml"
expect_status 2 hda optimize "$T_TMP/badkey.yaml"
expect_stderr "badkey.yaml:7:[0-9]+: .*colour"
# A target beyond analysis.modes: located at design.targets.
sed 's/targets: \[1, 2\]/targets: [1, 5]/' $S >"$T_TMP/badtarget.yaml"
expect_status 2 hda optimize "$T_TMP/badtarget.yaml"
expect_stderr "badtarget.yaml:[0-9]+:[0-9]+: .*mode 5 is beyond"
# A method no plugin provides: located at its key.
sed 's/^    piezo-ad:$/    nosuch:/' $S >"$T_TMP/badmethod.yaml"
expect_status 2 hda optimize "$T_TMP/badmethod.yaml"
expect_stderr "badmethod.yaml:18:[0-9]+: design.methods.nosuch: unknown method 'nosuch'"
# A plugin that cannot load.
expect_status 4 hda optimize --plugin "$BUILD/tests/plugins/not-elf.so" $S
expect_stderr 'not-elf.so'
# -o never over an input.
expect_status 2 hda optimize -o $S $S
check "optimize -o onto its config: the config is unchanged" git diff --quiet -- $S

# A search point the model refuses (two acld layers touching on one face, as
# the slow amplifier's all-acld layout meets) is infeasible, not an error
# (it ended with exit 2 and "this acld patch touches patches[1]").
expect_status 0 hda optimize -q -o "$T_TMP/slow.yaml" configs/examples/slow-amplifier.yaml
expect_stderr_lines 0
expect_status 0 hda verify "$T_TMP/slow.yaml"

done_testing
