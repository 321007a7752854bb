#!/bin/sh
# CLI tests of `hda sweep`: the CSV has the points asked for, a monotone
# abscissa and loss factors that change with the parameter; the JSON parses
# and agrees with `hda analyze` at the config's own value; a point a method
# cannot evaluate is an empty cell with a note; the progress bar appears on
# a terminal only; --plot writes valid SVG and PNG; each usage error exits 2.
. "$(dirname "$0")/lib.sh"

C=tests/cli/configs
CLD=$C/sweep-cld.yaml
AD=$C/sweep-ad.yaml

# csv_check FILE ROWS COLUMN...: FILE is CSV with a header and ROWS rows,
# its first column strictly monotone (when numeric), no NaN or inf, and
# each named COLUMN numeric in every row and not constant.
csv_check() {
    python3 -c '
import csv, math, sys
f, rows, cols = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
text = open(f).read()
assert "nan" not in text.lower() and "inf" not in text.lower(), "non-finite values"
r = list(csv.reader(open(f)))
head, body = r[0], r[1:]
assert len(body) == rows, "%d rows, want %d" % (len(body), rows)
assert all(len(x) == len(head) for x in body), "ragged rows"
try:
    xs = [float(x[0]) for x in body]
except ValueError:
    xs = None
if xs:
    d = [b - a for a, b in zip(xs, xs[1:])]
    assert all(v > 0 for v in d) or all(v < 0 for v in d), "abscissa not monotone: %s" % xs
for c in cols:
    k = head.index(c)
    v = [float(x[k]) for x in body]
    assert all(math.isfinite(a) and a > 0 for a in v), (c, v)
    assert max(v) > min(v) * (1 + 1e-6), "%s is constant: %s" % (c, v)
' "$@"
}

# ---- length: CSV -----------------------------------------------------------------
expect_status 0 hda sweep --csv --param length --from 0.1 --to 0.4 --points 4 --modes 2,3 $CLD
expect_stderr_empty
expect_stdout '^length_xL,eta_hp_mode2,eta_mse_mode2,eta_hp_mode3,eta_mse_mode3,mass_kg,note$'
cp "$OUT" "$T_TMP/length.csv"
check "length CSV: 4 points, monotone, loss factors and mass change" \
    csv_check "$T_TMP/length.csv" 4 eta_hp_mode2 eta_mse_mode2 eta_hp_mode3 mass_kg
# The checker itself must be able to fail: on a wrong row count, a
# non-monotone abscissa and a constant column.
if csv_check "$T_TMP/length.csv" 5 >/dev/null 2>&1; then
    not_ok "csv_check tells 4 rows from 5"
else ok "csv_check tells 4 rows from 5"; fi
printf 'x,eta\n0.1,0.5\n0.2,0.5\n0.15,0.5\n' >"$T_TMP/bad.csv"
if csv_check "$T_TMP/bad.csv" 3 >/dev/null 2>&1; then
    not_ok "csv_check refuses a non-monotone abscissa"
else ok "csv_check refuses a non-monotone abscissa"; fi
printf 'x,eta\n0.1,0.5\n0.2,0.5\n' >"$T_TMP/bad.csv"
if csv_check "$T_TMP/bad.csv" 2 eta >/dev/null 2>&1; then
    not_ok "csv_check refuses a constant column"
else ok "csv_check refuses a constant column"; fi

# A descending list is kept as given, and still monotone.
expect_status 0 hda sweep --csv --param length --values 0.3,0.2,0.1 --modes 2 $CLD
cp "$OUT" "$T_TMP/down.csv"
check "values in the order given (descending)" csv_check "$T_TMP/down.csv" 3 eta_hp_mode2
check "the first value is 0.3" sh -c "sed -n 2p '$T_TMP/down.csv' | grep -q '^0.3,'"

# Lengths with units are x/L in the output (57.36 mm = 0.2 of 286.8 mm).
expect_status 0 hda sweep --csv --param length --values "28.68 mm,57.36 mm" --modes 2 $CLD
expect_stdout '^0.1,'
expect_stdout '^0.2,'

# ---- JSON, and the config's own value gives what analyze gives ---------------------
# The span is a block sequence after a comment with multi-byte characters:
# the rewritten text must reproduce the config exactly at its own length.
expect_status 0 hda sweep --json --param length --values 0.2,0.3 --modes 2 $CLD
cp "$OUT" "$T_TMP/sweep.json"
expect_status 0 hda analyze --json $CLD
cp "$OUT" "$T_TMP/analyze.json"
check "JSON parses; at the config's own length it equals hda analyze" python3 -c '
import json, sys
s = json.load(open(sys.argv[1]))["sweep"]
a = json.load(open(sys.argv[2]))
assert s["param"] == "length" and s["unit"] == "x/L" and s["patch"] == 1, s
assert s["method"] == "cld"
p = s["points"]
assert [q["value"] for q in p] == [0.2, 0.3], p
assert abs(p[0]["span"][0] - 0.433) < 1e-9 and abs(p[0]["span"][1] - 0.633) < 1e-9, p[0]
m = p[0]["modes"][0]
assert m["index"] == 2
ref = a["modes"][1]["loss_factor"]
for k, r in (("half_power", "half_power"), ("mse", "mse")):
    assert abs(m[k] - ref[r]) <= 1e-5 * ref[r], (k, m[k], ref[r])
assert abs(p[0]["mass_kg"] - a["mass"]["patches_kg"][0]) < 1e-9
assert p[1]["modes"][0]["half_power"] > 1.2 * m["half_power"], "longer patch, more damping"
' "$T_TMP/sweep.json" "$T_TMP/analyze.json"

# ---- thickness, core ------------------------------------------------------------------
expect_status 0 hda sweep --csv --param thickness --layer constraining \
    --values "0.25 mm,0.5 mm,1 mm" --modes 2 $CLD
expect_stdout '^thickness_m,'
expect_stdout '^0.00025,'
cp "$OUT" "$T_TMP/thick.csv"
check "constraining thickness: 3 points, loss factor and mass change" \
    csv_check "$T_TMP/thick.csv" 3 eta_hp_mode2 mass_kg
expect_status 0 hda sweep --csv --param thickness --from 0.1mm --to 0.5mm --points 3 --modes 2 $CLD
expect_stdout '^0.0003,'
expect_status 0 hda sweep --json --param core --values ISD113,ISD112,C-1002-01 --modes 2 $CLD
check "core JSON: names as values, three different loss factors" python3 -c '
import json, sys
p = json.load(open(sys.argv[1]))["sweep"]["points"]
assert [q["value"] for q in p] == ["ISD113", "ISD112", "C-1002-01"], p
eta = [q["modes"][0]["half_power"] for q in p]
assert len(set(eta)) == 3, eta
' "$OUT"

# ---- set: a key that exists, a key that is added ---------------------------------------
expect_status 0 hda sweep --csv --param set --key 'patches[0].controller.gain' \
    --values 1,2,4 --modes 1 $AD
expect_stderr_empty
expect_stdout '^patches\[0\]\.controller\.gain,eta_hp_mode1,eta_mse_mode1,mass_kg,note$'
cp "$OUT" "$T_TMP/gain.csv"
check "gain sweep: the loss factor grows with the gain" csv_check "$T_TMP/gain.csv" 3 eta_hp_mode1
check "an active loop leaves the MSE cells empty" \
    sh -c "sed -n 2p '$T_TMP/gain.csv' | grep -Eq '^1,[0-9.e-]+,,[0-9.e-]+,$'"
# amplifier: is absent from the config: the key is added (block mapping),
# controller.tune to a flow mapping.
expect_status 0 hda sweep --json --param set --key 'patches[0].amplifier.bandwidth' \
    --values '50 Hz,2 kHz' --modes 1 $AD
check "an added key takes effect (a 50 Hz low-pass costs damping)" python3 -c '
import json, sys
p = json.load(open(sys.argv[1]))["sweep"]["points"]
assert [q["value"] for q in p] == ["50 Hz", "2 kHz"], p
a, b = (q["modes"][0]["half_power"] for q in p)
assert a < 0.95 * b, (a, b)
' "$OUT"
expect_status 0 hda sweep --csv --param set --key 'patches[0].controller.tune' \
    --values false,true --modes 1 $AD
cp "$OUT" "$T_TMP/tune.csv"
check "tune: false and true differ" csv_check "$T_TMP/tune.csv" 2 eta_hp_mode1

# ---- --anchor, --scale, the tip ------------------------------------------------------------
# --anchor start keeps x/L 0.06; the key of --scale holds dots in a name.
expect_status 0 hda sweep --json --param length --anchor start --values 0.2,0.4 --modes 1 $AD
cp "$OUT" "$T_TMP/plain.json"
expect_status 0 hda sweep --json --param length --anchor start --values 0.2,0.4 --modes 1 \
    --scale transducers.P-876.A12-copy.capacitance $AD
cp "$OUT" "$T_TMP/scaled.json"
check "--anchor start keeps the start; --scale changes nothing at the config's own length, less gain when longer" python3 -c '
import json, sys
a = json.load(open(sys.argv[1]))["sweep"]
b = json.load(open(sys.argv[2]))["sweep"]
assert b["scale"] == "transducers.P-876.A12-copy.capacitance" and "scale" not in a
for s in (a, b):
    assert [abs(p["span"][0] - 0.06) < 1e-12 for p in s["points"]] == [True, True], s
eta = lambda s, i: s["points"][i]["modes"][0]["half_power"]
assert abs(eta(a, 0) - eta(b, 0)) <= 1e-9 * eta(a, 0), (eta(a, 0), eta(b, 0))
assert eta(b, 1) < 0.8 * eta(a, 1), (eta(a, 1), eta(b, 1))
' "$T_TMP/plain.json" "$T_TMP/scaled.json"
# A span that would pass the tip is shifted towards the root, keeping its length.
expect_status 0 hda sweep --json --param length --values 0.95 --modes 2 $CLD
check "a span longer than the room at the tip grows towards the root" python3 -c '
import json, sys
p = json.load(open(sys.argv[1]))["sweep"]["points"][0]
assert abs(p["span"][0] - 0.05) < 1e-9 and p["span"][1] == 1, p["span"]
' "$OUT"
expect_status 2 hda sweep --param position --values 0.3 --scale transducers.P-876.A12-copy.capacitance $AD
expect_stderr '--scale applies to --param length only'
expect_status 2 hda sweep --param length --values 0.3 --scale transducers.P-876.A12-copy.source $AD
expect_stderr "--scale 'transducers.P-876.A12-copy.source' holds 'configs/transducers.yaml, P-876.A12', not a positive number"
expect_status 2 hda sweep --param length --values 0.3 --scale transducers.none.capacitance $AD
expect_stderr 'must name a number in the config'

# ---- a point a method cannot evaluate -----------------------------------------------------
# At g = 60 the loop is past its static limit (g = 40.4): unstable.
expect_status 0 hda sweep --csv --param set --key 'patches[0].controller.gain' --values 4,60 \
    --modes 1,2 $AD
expect_stderr 'note: patches\[0\]\.controller\.gain 60: .*unstable at gain 60'
expect_stdout '^60,,,,,[0-9.e-]+,"patch 1 \(piezo-ad.*unstable at gain 60.*"$'
check "no NaN in a sweep with a failed point" sh -c "! grep -qi 'nan' '$OUT'"
expect_status 0 hda -q sweep --csv --param set --key 'patches[0].controller.gain' --values 4,60 \
    --modes 1 $AD
expect_stderr_empty

# Warnings of the points' configs show with -v only (a 57 mm transducer
# spread over 115 mm).
expect_status 0 hda sweep --csv --param length --values 0.2,0.4 --modes 1 $AD
expect_stderr_empty
expect_status 0 hda -v sweep --csv --param length --values 0.2,0.4 --modes 1 $AD
expect_stderr 'warning: .*piezo-ad span is 114.7 mm'

# ---- progress bar: only on a terminal -------------------------------------------------------
if command -v script >/dev/null 2>&1; then
    cmd="$HDA_BIN sweep --csv --param length --values 0.1,0.2,0.3 --modes 2 -o $T_TMP/tty.csv $CLD"
    run script -qec "$cmd" /dev/null
    check "script ran the sweep" test "$STATUS" -eq 0 -a -s "$T_TMP/tty.csv"
    expect_stdout 'hda sweep: length \[#+ *\] 3/3'
    run script -qec "$HDA_BIN -q sweep --csv --param length --values 0.1,0.2 --modes 2 -o $T_TMP/tty.csv $CLD" /dev/null
    expect_no_stdout 'hda sweep: length \['
else
    ok "# SKIP progress bar under a pseudo-terminal: no script(1) (bsdutils)"
fi

# ---- plots --------------------------------------------------------------------------------
# svg_curves FILE N: FILE parses as a 960 x 600 SVG with N paths stroked at
# the curve width (plot.c's PLOT_CURVE_WIDTH, 1.75) and finite coordinates.
svg_curves() {
    python3 -c '
import sys, xml.dom.minidom
doc = xml.dom.minidom.parse(sys.argv[1])
svg = doc.documentElement
assert svg.tagName == "svg"
assert (svg.getAttribute("width"), svg.getAttribute("height")) == ("960pt", "600pt")
n = 0
for p in doc.getElementsByTagName("path"):
    d = p.getAttribute("d").lower()
    assert "nan" not in d and "inf" not in d, "non-finite coordinates"
    n += "stroke-width:1.75;" in p.getAttribute("style")
assert n == int(sys.argv[2]), "%d curves, want %s" % (n, sys.argv[2])
' "$1" "$2"
}
png_ok() {
    python3 -c '
import sys, struct
data = open(sys.argv[1], "rb").read()
assert data[:8] == b"\x89PNG\r\n\x1a\n", "no PNG signature"
length, kind, w, h = struct.unpack(">I4sII", data[8:24])
assert kind == b"IHDR" and (w, h) == (960, 600), (kind, w, h)
assert data[-8:-4] == b"IEND"
' "$1"
}
P=$T_TMP/plots
expect_status 0 hda sweep --csv --param length --from 0.1 --to 0.4 --points 4 --modes 2,3 \
    --plot "$P/cld" $CLD
check "CLD length plot: 4 curves (half-power and MSE for 2 modes)" svg_curves "$P/cld/sweep-length.svg" 4
check "CLD length plot: PNG 960x600" png_ok "$P/cld/sweep-length.png"
if svg_curves "$P/cld/sweep-length.svg" 2 >/dev/null 2>&1; then
    not_ok "svg_curves tells 4 curves from 2"
else ok "svg_curves tells 4 curves from 2"; fi
expect_status 0 hda sweep --csv --param set --key 'patches[0].controller.gain' --values 1,2,4 \
    --modes 1 --plot "$P/ad" $AD
check "AD gain plot: 1 curve (no MSE with a loop)" svg_curves "$P/ad/sweep-set.svg" 1
check "AD gain plot: PNG" png_ok "$P/ad/sweep-set.png"
expect_status 0 hda sweep --csv --param core --values ISD113,ISD112,C-1002-01 --modes 2 \
    --plot "$P/core" $CLD
check "core plot: 2 curves over named cores" svg_curves "$P/core/sweep-core.svg" 2
expect_status 0 hda sweep --csv --param length --values 0.1,0.2 --modes 2 --plot "$P/named" \
    --plot-name cld-length $CLD
check "--plot-name names the files" svg_curves "$P/named/cld-length.svg" 2
check "--plot-name PNG" png_ok "$P/named/cld-length.png"
expect_status 2 hda sweep --param length --values 0.1 --plot-name x $CLD
expect_stderr '--plot-name goes with --plot DIR'
# --plot-y: a log and a linear axis make different drawings of one sweep.
expect_status 0 hda sweep --csv --param length --values 0.05,0.1,0.4 --modes 2 --plot "$P/y" \
    --plot-name log --plot-y log $CLD
expect_status 0 hda sweep --csv --param length --values 0.05,0.1,0.4 --modes 2 --plot "$P/y" \
    --plot-name lin --plot-y linear $CLD
check "--plot-y log and linear draw different axes" sh -c "! cmp -s '$P/y/log.svg' '$P/y/lin.svg'"
check "--plot-y: both valid" svg_curves "$P/y/log.svg" 2
expect_status 2 hda sweep --param length --values 0.1 --plot "$P/y" --plot-y cubic $CLD
expect_stderr "--plot-y expects linear, log or auto, got 'cubic'"

# ---- -o and --help -------------------------------------------------------------------------
expect_status 0 hda sweep --csv --param length --values 0.1,0.2 --modes 2 -o "$T_TMP/o.csv" $CLD
expect_stdout_empty
check "-o wrote the CSV" csv_check "$T_TMP/o.csv" 2 eta_hp_mode2
expect_status 0 hda sweep --help
expect_stdout '^Usage: hda sweep --param length\|position\|set\|NAME '
# The help names no plugin's layer or method: the methods declare their own.
expect_no_stdout 'constraining|cld|--layer core'

# ---- usage and input errors: exit 2 with the reason ---------------------------------------------
expect_status 2 hda sweep --param bogus --values 1 $CLD
expect_stderr "unknown --param 'bogus'; expected length, position, thickness, core or set"
expect_status 2 hda sweep --param length --patch 2 --values 0.1 $CLD
expect_stderr "no patch 2: .*sweep-cld.yaml has 1 patch"
expect_status 2 hda sweep --param length --values 0.1,3MPa $CLD
expect_stderr "'3MPa' is not a patch length .*unit 'MPa' is a pressure, expected a length"
expect_status 2 hda sweep --param thickness --values '2 kHz' $CLD
expect_stderr "'2 kHz' is not a layer thickness"
expect_status 2 hda sweep --param length --from 0.1 --to 0.5 --points 1 $CLD
expect_stderr "--points expects a whole number from 2"
expect_status 2 hda sweep --param length $CLD
expect_stderr 'give the values'
expect_status 2 hda sweep --param length --values 0.1 --from 0.1 --to 0.2 $CLD
expect_stderr 'either --values or --from'
expect_status 2 hda sweep --param length --values 1.5 $CLD
expect_stderr 'longer than the beam'
expect_status 2 hda sweep --param position --values 0.95 $CLD
expect_stderr 'off the beam'
expect_status 2 hda sweep --param thickness --values 0.5mm $AD
expect_stderr 'patch 1 \(piezo-ad\) has no core.thickness'
expect_status 2 hda sweep --param set --values 1 $CLD
expect_stderr 'needs --key PATH'
expect_status 2 hda sweep --param set --key 'patches[4].span' --values 1 $CLD
expect_stderr "patches has 1 item, no \[4\]"
expect_status 2 hda sweep --param core --values ISD112,no-such-core --modes 2 $CLD
expect_stderr_text "sweep-cld.yaml:27:22: patches[0].core.material: unknown material 'no-such-core'"
expect_stdout_empty
expect_status 2 hda sweep --param length --values 0.1 --modes 0 $CLD
expect_stderr '--modes expects modes'
expect_status 2 hda sweep --param length --values 0.1 --layer core $CLD
expect_stderr '--layer applies to --param thickness only'
expect_status 2 hda sweep --csv --json --param length --values 0.1 $CLD
expect_status 2 hda sweep --param length --values 0.1 $C/bad-unit.yaml
expect_stderr_text "$C/bad-unit.yaml:4:10: beam.width:"

done_testing
