#!/bin/sh
# CLI tests of `hda design`, `verify` and `recommend` with the CLD method
# alone on the paper's cantilever: a CLD patch for every target, every CLD
# rule passing, the layout round-tripping through verify with the same
# numbers, and design.methods.cld errors located (exit 2).
. "$(dirname "$0")/lib.sh"

CFG=tests/cli/configs/design-cld.yaml
LAYOUT=$T_TMP/layout.yaml

# ---- design --------------------------------------------------------------
expect_status 0 hda design -o "$LAYOUT" $CFG
expect_stderr_empty
for m in 3 2 1; do
    expect_stdout "^mode $m \\("
done
expect_stdout_count 3 '^  cld, x/L [01]\.[0-9]+-[01]\.[0-9]+ \(.*mm\), [0-9.]+ g: .* mm \+ Al-6082 .* mm, top$'
expect_stdout_count 3 '^  \* cld: best eta 0\.[0-9]+ of [0-9]+ candidates'
expect_stdout_count 3 '^  pass +CLD-COVERAGE '
expect_stdout_count 3 '^  pass +CLD-CORE-THICKNESS '
expect_stdout '^  (pass|n/a) +CLD-SHEAR-ORDER '
expect_no_stdout '^  (warn|fail) +CLD-'
expect_no_stdout '^  fail '
expect_stdout '^  pass +NO-OVERLAP +.* no two of the 3 patches overlap$'
expect_stdout ', 0 fail, '
check "design -o writes three cld patches with their targets" \
    sh -c "[ \$(grep -c '^  - method: cld\$' '$LAYOUT') -eq 3 ] && grep -q '^    target: 3\$' '$LAYOUT' && grep -q '^    core: {material: ' '$LAYOUT'"

expect_status 0 hda design --json $CFG
cp "$OUT" "$T_TMP/design.json"
if command -v python3 >/dev/null 2>&1; then
    check "design --json: one cld patch per target within the budget, every CLD rule passes" python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
lay = d["layout"]
assert sorted(x["mode"] for x in lay) == [1, 2, 3], lay
for x in lay:
    assert x["method"] == "cld", x
    assert x["mass_kg"] <= 0.008 * 1.02, x
    assert 0.02 < x["eta_alone"] < 0.3, x
    assert 0 <= x["span"][0] < x["span"][1] <= 1, x
cld = [r for r in d["rules"] if r["id"].startswith("CLD-")]
assert len(cld) == 7, cld
for r in cld:
    want = ("pass", "n/a") if r["id"] == "CLD-SHEAR-ORDER" else ("pass",)
    assert r["status"] in want, r
assert not [r for r in d["rules"] if r["status"] == "fail"]
' "$T_TMP/design.json"
fi

# ---- verify: the written layout, the same numbers -------------------------
expect_status 0 hda verify "$LAYOUT"
expect_stdout_count 3 '^  pass +CLD-COVERAGE '
expect_stdout_count 3 '^  pass +CLD-CORE-THICKNESS '
expect_no_stdout '^  fail '
expect_status 0 hda verify --json "$LAYOUT"
if command -v python3 >/dev/null 2>&1; then
    check "verify of the design's layout: the same half-power loss factors and frequencies" python3 -c '
import json, sys
a = json.load(open(sys.argv[1]))
b = json.load(open(sys.argv[2]))
fa = {m["index"]: m for m in a["modes"]}
fb = {m["index"]: m for m in b["modes"]}
for i in (1, 2, 3):
    ea, eb = fa[i]["loss_factor"]["half_power"], fb[i]["loss_factor"]["half_power"]
    assert abs(ea - eb) <= 1e-6 * ea, (i, ea, eb)
    assert abs(fa[i]["frequency_hz"] - fb[i]["frequency_hz"]) <= 1e-6 * fa[i]["frequency_hz"]
' "$T_TMP/design.json" "$OUT"
fi

# ---- recommend: cld candidates for every target, no evaluation ---------------
expect_status 0 hda recommend $CFG
expect_stdout_count 3 '^  cld +[0-9]+ candidates?: x/L '
expect_stdout '% of peak'
expect_stdout '% of the beam from x/L 0\.06'

# ---- design.methods.cld errors -----------------------------------------------
expect_status 2 hda design tests/cli/configs/design-cld-bad.yaml
expect_stderr 'design-cld-bad\.yaml:15:7: .*unknown key .glue.'
expect_stdout_empty
expect_status 2 hda recommend tests/cli/configs/design-cld-bad.yaml
expect_stderr 'design-cld-bad\.yaml:15:7: '

done_testing
