#!/bin/sh
# CLI tests of hda identify: the shipped sandwich and Oberst specimens (YAML
# and CSV), JSON, the materials entry it writes loaded by another config, the
# paper's §4 constant fit and the hybrid it predicts, and every error path.
. "$(dirname "$0")/lib.sh"

E=configs/examples/identify
SW=$E/sandwich.yaml

# within NAME GOT WANT TOL: GOT is within the relative tolerance TOL of WANT.
within() {
    if awk -v g="$2" -v w="$3" -v t="$4" \
        'BEGIN { r = (g - w) / w; if (r < 0) r = -r; exit !(g != "" && r <= t) }'; then
        ok "$1: $2 (want $3, within $4)"
    else
        not_ok "$1: got '$2', want $3 within $4"
    fi
}

# fe_storage N: the FE storage modulus of point N (1-based) of the last --json.
fe_storage() {
    python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); print(d["points"][int(sys.argv[2])-1]["fe"]["storage_pa"])' "$OUT" "$1"
}

# ---- The sandwich specimen, text and JSON -------------------------------
expect_status 0 hda identify $SW
expect_stdout '^ASTM E756: sandwich specimen$'
expect_stdout '^Master curve \(WLF shift, smoothed table\)'
expect_stdout 'residuals: G'"'"' rms [0-9.]+ %, max'
expect_stdout_count 12 '^ +[1-4] +(0|20|40)\.00 '
if grep -E -qiw 'nan|inf' "$OUT"; then not_ok "sandwich: no NaN or inf"; else ok "sandwich: no NaN or inf"; fi

expect_status 0 hda identify --json $SW
check "sandwich --json: 12 converged points, ASTM beside FE, a master curve" python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
assert d["astm_specimen"] == "sandwich" and d["layer"] == "core" and d["modulus"] == "G"
p = d["points"]
assert len(p) == 12 and all(x["fe"]["converged"] for x in p), p
assert all("storage_pa" in x["astm"] and "astm_minus_fe" in x for x in p)
m = d["master_curve"]
assert set(m["parameters"]) >= {"c1", "c2", "t_ref"} and m["max_storage"] < 0.05, m
assert len(m["residuals"]) == 12
' "$OUT"
cp "$OUT" "$T_TMP/yaml.json"
G5=$(fe_storage 5)

# ---- The same points from the CSV ----------------------------------------
expect_status 0 hda identify --measured $E/sandwich.csv $E/sandwich-specimen.yaml --json
within "CSV and YAML give the same FE point 5" "$(fe_storage 5)" "$G5" 1e-6
expect_status 0 hda identify $E/sandwich-specimen.yaml --measured=$E/sandwich.csv
expect_stdout 'pointwise fit of 12 points from .*sandwich\.csv'

# ---- The Oberst beam ----------------------------------------------------
expect_status 0 hda identify --json $E/oberst.yaml
check "Oberst --json: free layer E, 12 converged points" python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
assert d["astm_specimen"] == "oberst" and d["layer"] == "free-layer" and d["modulus"] == "E"
assert len(d["points"]) == 12 and all(x["fe"]["converged"] for x in d["points"])
' "$OUT"

# ---- The materials entry, used by a config at once ----------------------
expect_status 0 hda identify $SW --material-out "$T_TMP/mat.yaml" --name my-core -o "$T_TMP/report.txt"
expect_stderr "material 'my-core' written to"
check "the entry is a master-curve material with its source" grep -q 'source: .*sandwich\.yaml' "$T_TMP/mat.yaml"
{
    echo "hda: 1"
    echo "materials:"
    cat "$T_TMP/mat.yaml"
    echo "beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082, boundary: clamped-free}"
    echo "analysis: {modes: 2, temperature: 25 degC}"
    echo "patches:"
    echo "  - {method: cld, span: [0.38, 0.64], core: {material: my-core, thickness: 0.254 mm}, constraining: {material: Al-6082, thickness: 0.5 mm}}"
} >"$T_TMP/uses.yaml"
expect_status 0 hda analyze "$T_TMP/uses.yaml"
expect_stdout '^ +2 +125\.335 '

# ---- The master curve's plot ---------------------------------------------
expect_status 0 hda identify $SW --plot "$T_TMP/master.svg" -o "$T_TMP/r.txt"
check "the plot is well-formed SVG with the 12 points' 24 markers or more" python3 -c '
import sys, xml.etree.ElementTree as ET
root = ET.parse(sys.argv[1]).getroot()
assert root.tag.endswith("svg")
n = sum(1 for e in root.iter() if e.tag.split("}")[-1] in ("circle", "path", "use"))
assert n >= 24, n
' "$T_TMP/master.svg"
expect_status 2 hda identify $SW --plot $SW

# ---- The paper's §4: a constant fit from two loss factors ---------------
P=$E/paper-2020-foil.yaml
expect_status 0 hda identify $P --material-out "$T_TMP/foil.yaml" --name foil-core
expect_stdout '^ASTM E756: n/a: not a standard specimen: the patch covers x/L 0.06 to 0.92'
expect_stdout '^ +1 +20\.00 +[0-9.]+ +0\.073 +0\.073$'
expect_stdout '^ +2 +20\.00 +[0-9.]+ +0\.069 +0\.069$'
check "the constant entry" grep -q 'model: constant' "$T_TMP/foil.yaml"
# The shipped library's entry is the one identified (its source says so).
expect_status 0 hda identify --json $P
check "library 3M-2552-core = the identified G and eta (0.1 %)" python3 -c '
import json, re, sys
d = json.load(open(sys.argv[1]))["constant"]
lib = open("configs/materials.yaml").read()
e = lib[lib.index("  3M-2552-core:"):]
g = float(re.search(r"shear_modulus: ([0-9.]+) kPa", e).group(1)) * 1e3
eta = float(re.search(r"loss_factor: ([0-9.]+)", e).group(1))
assert abs(g / d["storage_pa"] - 1) < 1e-3 and abs(eta / d["eta"] - 1) < 1e-3, (g, eta, d)
assert "identified by hda identify" in e.split("source:")[1][:600].replace("\n", " ")
' "$OUT"
# The hybrid of Table 7 (not fitted): half-power loss factors of modes 1, 2.
expect_status 0 hda analyze --json configs/examples/experiment-2020.yaml
HP1=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["modes"][0]["loss_factor"]["half_power"])' "$OUT")
HP2=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["modes"][1]["loss_factor"]["half_power"])' "$OUT")
within "hybrid mode 1 (Table 7: 0.13; docs/identify.md)" "$HP1" 0.1643 0.01
within "hybrid mode 2 (Table 7: 0.080; docs/identify.md)" "$HP2" 0.104 0.01

# ---- Errors ---------------------------------------------------------------
expect_status 2 hda identify --measured $E/sandwich.csv $SW
expect_stderr 'sandwich\.yaml:[0-9]+:[0-9]+: measured: the points come from --measured FILE'
expect_status 2 hda identify $E/sandwich-specimen.yaml
expect_stderr "missing required key 'measured'"
expect_status 2 hda identify --measured "$T_TMP/none.csv" $E/sandwich-specimen.yaml
printf 'mode, temperature [degC], frequency [Hz]\n1, 20, 45\n' >"$T_TMP/noloss.csv"
expect_status 2 hda identify --measured "$T_TMP/noloss.csv" $E/sandwich-specimen.yaml
expect_stderr 'loss_factor'
printf 'mode, temperature [Hz], frequency [Hz], loss_factor\n1, 20, 45, 0.2\n' >"$T_TMP/badunit.csv"
expect_status 2 hda identify --measured "$T_TMP/badunit.csv" $E/sandwich-specimen.yaml
expect_stderr 'badunit\.csv:1:'
printf 'mode, temperature [degC], frequency [Hz], loss_factor\n1.5, 20, 45, 0.2\n' >"$T_TMP/halfmode.csv"
expect_status 2 hda identify --measured "$T_TMP/halfmode.csv" $E/sandwich-specimen.yaml
expect_stderr 'halfmode\.csv:2:.*whole mode number'
printf 'mode, temperature [degC], frequency [Hz], loss_factor\n9, 20, 45, 0.2\n' >"$T_TMP/mode9.csv"
expect_status 2 hda identify --measured "$T_TMP/mode9.csv" $E/sandwich-specimen.yaml
expect_stderr 'mode9\.csv:2:.*from 1 to 4'
# A point no modulus reproduces: exit 3, a located note, no NaN.
sed 's/loss_factor: 0.24[0-9]*}/loss_factor: 2.5}/' $SW >"$T_TMP/unreachable.yaml"
expect_status 3 hda identify "$T_TMP/unreachable.yaml"
expect_stdout 'note: not converged: .*unreachable\.yaml:[0-9]+:[0-9]+: measured\[4\]: mode 1 at 20 degC'
expect_stderr '1 point did not converge'
if grep -E -qiw 'nan' "$OUT"; then not_ok "unreachable: no NaN"; else ok "unreachable: no NaN"; fi
expect_status 3 hda identify --json "$T_TMP/unreachable.yaml"
check "unreachable --json: converged false with a note" python3 -c '
import json, sys
p = json.load(open(sys.argv[1]))["points"][4]["fe"]
assert p["converged"] is False and "measured[4]" in p["note"], p
' "$OUT"
# A constant fit needs two loss factors for its two unknowns.
sed '/mode: 2, temperature: 20 degC, loss_factor: 0.069/d' $E/paper-2020-foil.yaml >"$T_TMP/one.yaml"
expect_status 2 hda identify "$T_TMP/one.yaml"
expect_stderr 'needs at least two measured loss factors, got 1'
# A patch without the layer asked for.
{
    sed -n '/^hda:/,/^patches:/p' $SW | sed 's/width: 10 mm/width: 40 mm/'
    echo "  - {method: piezo-ad, span: [0.06, 0.26], transducer: P-876.A12, actuator: top, sensor: bottom, controller: {law: ppf, mode: 1, cutoff: 25 Hz, gain: 0.5, damping: 0.3}}"
    echo "measured: [{mode: 1, temperature: 20 degC, frequency: 26 Hz, loss_factor: 0.1}]"
} >"$T_TMP/piezo.yaml"
expect_status 2 hda identify "$T_TMP/piezo.yaml"
expect_stderr 'patch 1 \(piezo-ad\) has no viscoelastic layer'
expect_status 2 hda identify $SW --material-out $SW
expect_stderr 'sandwich\.yaml'
cp $E/sandwich.csv "$T_TMP/points.csv"
expect_status 2 hda identify --measured "$T_TMP/points.csv" $E/sandwich-specimen.yaml -o "$T_TMP/points.csv"
check "the CSV is not written over" cmp -s $E/sandwich.csv "$T_TMP/points.csv"
expect_status 2 hda identify $SW --bogus
expect_status 2 hda identify
expect_status 0 hda identify --help
expect_stdout '^Usage: hda identify'

done_testing
