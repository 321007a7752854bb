#!/bin/sh
# The SDK's point-device example (docs/examples/tmd), built out of tree against
# an installed hda with pkg-config alone: a tuned mass damper on the paper's
# cantilever splits mode 1 into two bending modes at the classical
# two-degree-of-freedom frequencies in modes, analyze and frf alike, and
# competes in design on its own figure of merit.  Everything under $T_TMP.
. "$(dirname "$0")/lib.sh"

PREFIX_DIR=$T_TMP/prefix
MK="env -u MAKEFLAGS -u MFLAGS -u MAKELEVEL make --no-print-directory"
IHDA="env -u HDA_DATADIR -u HDA_PLUGIN_PATH $HDA_RUN $PREFIX_DIR/bin/hda"
expect_status 0 $MK install BUILD="$BUILD" PREFIX="$PREFIX_DIR"
cp -R docs/examples/tmd "$T_TMP/tmd"
expect_status 0 env PKG_CONFIG_PATH="$PREFIX_DIR/lib/pkgconfig" $MK -C "$T_TMP/tmd" \
    CFLAGS="-O2 -Wall -Wextra -Wno-unused-parameter -Werror"
check "tmd.so built" test -s "$T_TMP/tmd/tmd.so"
TH="$IHDA --plugin-dir $T_TMP/tmd"
EX=docs/examples/tmd/beam.yaml

expect_status 0 $TH plugins
expect_stdout "^tmd +1\.0\.0 +3 +$T_TMP/tmd/tmd\.so\$"

# ---- the tuned absorber: modes and analyze against the 2-DOF estimate ----------
expect_status 0 $TH modes --json $EX
cp "$OUT" "$T_TMP/modes.json"
expect_status 0 $TH analyze --json $EX
cp "$OUT" "$T_TMP/analyze.json"
check "tuned: both split modes bending, within 1 % of the 2-DOF estimate in modes and analyze" python3 -c '
import json, math, sys
md = json.load(open(sys.argv[1]))["modes"]
an = json.load(open(sys.argv[2]))
p = an["patches"][0]
# the modal mass at the tip of a cantilever is a quarter of the beam mass
assert abs(p["modal_mass_kg"] - an["mass"]["beam_kg"] / 4) < 1e-3 * p["modal_mass_kg"], p
m1, w1 = p["modal_mass_kg"], 2 * math.pi * p["mode_hz"]
k1, m2, k2 = m1 * w1 * w1, p["mass_kg"], p["stiffness_n_per_m"]
b, c = (k1 + k2) * m2 + k2 * m1, k1 * k2
want = [math.sqrt((b + s * math.sqrt(b * b - 4 * m1 * m2 * c)) / (2 * m1 * m2)) / (2 * math.pi)
        for s in (-1, 1)]
assert [m["kind"] for m in md[:3]] == ["bending"] * 3, md[:3]
for r in (0, 1):
    for got in (md[r]["frequency_hz"], an["modes"][r]["frequency_hz"]):
        assert abs(got - want[r]) < 0.01 * want[r], (r + 1, got, want[r])
assert abs(md[0]["frequency_hz"] - an["modes"][0]["frequency_hz"]) < 1e-9 * want[0]
print("2-DOF", want, "modes", md[0]["frequency_hz"], md[1]["frequency_hz"], file=sys.stderr)
' "$T_TMP/modes.json" "$T_TMP/analyze.json"

# ---- a lightly damped absorber given in N/m and N*s/m: the FRF's two peaks -------
sed 's/    tune: 1 .*/    stiffness: 11.42 N\/m\n    damping: 0.0005 N*s\/m/' $EX >"$T_TMP/light.yaml"
expect_status 0 $TH analyze --json "$T_TMP/light.yaml"
cp "$OUT" "$T_TMP/light-analyze.json"
expect_status 0 $TH frf --json --band 12:30 --points 2000 "$T_TMP/light.yaml"
check "light: the FRF peaks at both 2-DOF frequencies within 1 %, as analyze has them" python3 -c '
import json, math, sys
an = json.load(open(sys.argv[1])); frf = json.load(open(sys.argv[2]))["frf"]
m1, w1 = an["mass"]["beam_kg"] / 4, 2 * math.pi * an["modes"][0]["bare_frequency_hz"]
k1, m2, k2 = m1 * w1 * w1, 0.8e-3, 11.42
b, c = (k1 + k2) * m2 + k2 * m1, k1 * k2
want = [math.sqrt((b + s * math.sqrt(b * b - 4 * m1 * m2 * c)) / (2 * m1 * m2)) / (2 * math.pi)
        for s in (-1, 1)]
mag = [p["magnitude_m_per_n"] for p in frf]
peaks = [frf[i]["frequency_hz"] for i in range(1, len(mag) - 1) if mag[i - 1] < mag[i] > mag[i + 1]]
assert len(peaks) == 2, peaks
for r in (0, 1):
    assert abs(peaks[r] - want[r]) < 0.01 * want[r], (r + 1, peaks[r], want[r])
    assert abs(an["modes"][r]["frequency_hz"] - want[r]) < 0.01 * want[r]
' "$T_TMP/light-analyze.json" "$OUT"

# ---- design: the absorber competes on its peak-equivalent loss factor ---------------
sed -n '1,/^patches:/p' $EX | sed '/^patches:/d' >"$T_TMP/design.yaml"
cat >>"$T_TMP/design.yaml" <<'YAML'
design:
  targets: [3]
  rulebook: paper-2020
  methods:
    tmd: {}
YAML
expect_status 0 $TH design -o "$T_TMP/layout.yaml" "$T_TMP/design.yaml"
expect_stdout '^  \* tmd: best peak-equivalent loss factor 0\.[0-9]+ of 2 candidates'
check "the layout places the absorber at a point" grep -q '^    at: ' "$T_TMP/layout.yaml"
expect_status 0 $TH analyze "$T_TMP/layout.yaml"
expect_stdout '^patch 1: tmd'
# A third-party method's layout entry: valid JSON by the schema, and without
# the layers and controller a method gives only in its own report's terms.
expect_status 0 $TH design --json "$T_TMP/design.yaml"
cp "$OUT" "$T_TMP/design.json"
check "tmd design --json: valid against docs/schema/design.schema.json" \
    "${HDA_DEBIAN_PYTHON:-/usr/bin/python3}" tests/cli/schema_check.py --validate design "$T_TMP/design.json"
check "tmd design --json: a layout entry without layers, transducer or controller" python3 -c '
import json, sys
e = json.load(open(sys.argv[1]))["layout"][0]
assert e["method"] == "tmd" and not {"layers", "transducer", "controller"} & set(e), e
' "$T_TMP/design.json"
expect_status 0 $TH analyze --json "$T_TMP/layout.yaml"
cp "$OUT" "$T_TMP/layout-analyze.json"
check "tmd analyze --json: valid (a third-party report's members are its own)" \
    "${HDA_DEBIAN_PYTHON:-/usr/bin/python3}" tests/cli/schema_check.py --validate analyze "$T_TMP/layout-analyze.json"

# ---- sweep: a point patch moves along the beam, and has no length to vary --------
expect_status 0 $TH sweep --param position --values 0.6,0.8,1.0 --modes 1 $EX
expect_stdout '^ +0\.8000 +0\.800-0\.800 '
expect_status 2 $TH sweep --param length --values 0.5 $EX
expect_stderr "patch 1 \(tmd\) is attached at one point \(at:\): it has no length to vary; --param position moves it"

# ---- errors: located, exit 2 ----------------------------------------------------------
sed 's/    at: 1.0 .*/    at: 1.0\n    span: [0.5, 0.6]/' $EX >"$T_TMP/bad.yaml"
expect_status 2 $TH analyze "$T_TMP/bad.yaml"
expect_stderr "bad.yaml:[0-9]+:[0-9]+: patches\[0\]\.at: a patch has either a span or a point 'at', not both"
sed 's/    at: 1.0 .*/    span: [0.5, 0.6]/' $EX >"$T_TMP/bad.yaml"
expect_status 2 $TH analyze "$T_TMP/bad.yaml"
expect_stderr "patches\[0\]\.span: method 'tmd' is attached at one point: give 'at: x/L' instead of a span"
sed 's/    at: 1.0 .*/    at: 0.0/' $EX >"$T_TMP/bad.yaml"
expect_status 2 $TH analyze "$T_TMP/bad.yaml"
expect_stderr "patches\[0\]\.at: x/L 0 lies on a support, which holds w: an absorber there does nothing"
sed '/    tune: 1/d' $EX >"$T_TMP/bad.yaml"
expect_status 2 $TH analyze "$T_TMP/bad.yaml"
expect_stderr "give either 'tune: MODE' .* or 'stiffness' and 'damping', not neither"
sed 's/    tune: 1 .*/    stiffness: 23.7 N\/m\n    damping: -1 N*s\/m/' $EX >"$T_TMP/bad.yaml"
expect_status 2 $TH analyze "$T_TMP/bad.yaml"
expect_stderr "patches\[0\]\.damping: expected a damping >= 0 N\*s/m"
sed 's/    tune: 1 .*/    stiffness: 23.7 N\/m/' $EX >"$T_TMP/bad.yaml"
expect_status 2 $TH analyze "$T_TMP/bad.yaml"
expect_stderr "patches\[0\]"
sed 's/    tune: 1 .*/    tune: 1\n    colour: red/' $EX >"$T_TMP/bad.yaml"
expect_status 2 $TH analyze "$T_TMP/bad.yaml"
expect_stderr "colour"
# A span method given a point is refused by the core.
cat >"$T_TMP/cld-at.yaml" <<'YAML'
hda: 1
beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082, boundary: clamped-free}
patches:
  - method: cld
    at: 0.5
YAML
expect_status 2 $IHDA analyze "$T_TMP/cld-at.yaml"
expect_stderr "cld-at.yaml:5:9: patches\[0\]\.at: method 'cld' takes a span, not a point"

done_testing
