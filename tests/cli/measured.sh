#!/bin/sh
# hda frf and hda plot --measured: the shipped measured example recovers the
# known model it was generated from (specimen.yaml), the comparison with the
# nominal model reports the difference built into it, and every bad measured
# file is refused with a located message and exit status 2.
. "$(dirname "$0")/lib.sh"

EX=configs/examples/measured
M=$EX/measured.csv

# The shipped CSV is what the script writes from the known model.
check "scripts/make-measured-example.py reproduces $M" sh -c \
    "python3 scripts/make-measured-example.py --hda '$HDA_BIN' -o '$T_TMP/regen.csv' && cmp '$T_TMP/regen.csv' '$M'"

expect_status 0 hda analyze --json $EX/specimen.yaml
cp "$OUT" "$T_TMP/specimen.json"
expect_status 0 hda analyze --json $EX/beam.yaml
cp "$OUT" "$T_TMP/nominal.json"
expect_status 0 hda frf --measured $M --json $EX/beam.yaml
cp "$OUT" "$T_TMP/frf.json"

# Measured peaks against the specimen's own half-power figures; the
# tolerances are those of the seeded SDOF family at 1 % noise
# (tests/unit/test_search.c): f_peak within 0.15 eta, eta within 10 %.
# The differences against the nominal model: the built-in ones (specimen -
# nominal, from analyze) within the same tolerances.
check "measured peaks recover specimen.yaml; differences are the built-in ones" python3 - \
    "$T_TMP/specimen.json" "$T_TMP/nominal.json" "$T_TMP/frf.json" <<'PY'
import json, sys
spec, nom, frf = (json.load(open(f)) for f in sys.argv[1:4])
peaks = frf["measured"]["peaks"]
assert [p["mode"] for p in peaks] == [1, 2, 3], peaks
assert frf["measured"]["points"] == 2000 and frf["measured"]["phase"] is True
assert len(frf["frf"]) == 400
bad = []
for p in peaks:
    r = p["mode"]
    s, n = spec["modes"][r - 1], nom["modes"][r - 1]
    want_f, want_eta = s["half_power_peak_hz"], s["loss_factor"]["half_power"]
    got_f, got_eta = p["measured"]["peak_hz"], p["measured"]["eta"]
    ef, ee = abs(got_f / want_f - 1), abs(got_eta / want_eta - 1)
    print("mode %d: peak %.6g Hz, want %.6g (rel %.2g, tol %.2g); eta %.5g, want %.5g (rel %.3g, tol 0.1)"
          % (r, got_f, want_f, ef, 0.15 * want_eta, got_eta, want_eta, ee))
    if not (ef <= 0.15 * want_eta and ee <= 0.1):
        bad.append(r)
    # The model side is the nominal model's half-power, as analyze gives it.
    assert abs(p["model"]["eta"] / n["loss_factor"]["half_power"] - 1) < 1e-6, (p, n)
    assert abs(p["model"]["peak_hz"] / n["half_power_peak_hz"] - 1) < 1e-9, (p, n)
    built_df = s["half_power_peak_hz"] - n["half_power_peak_hz"]
    built_deta = s["loss_factor"]["half_power"] / n["loss_factor"]["half_power"] - 1
    d = p["difference"]
    print("  difference: %+.4g Hz (built in %+.4g), eta %+.3g rel (built in %+.3g)"
          % (d["peak_hz"], built_df, d["eta_rel"], built_deta))
    assert abs(d["peak_hz"] - (got_f - p["model"]["peak_hz"])) < 1e-5 * got_f
    if not (abs(d["peak_hz"] - built_df) <= 0.15 * want_eta * want_f and
            abs(d["eta_rel"] - built_deta) <= 0.1 * (1 + built_deta)):
        bad.append(r)
    # The built-in differences: f about +1.8 %, eta about -29 %.
    assert 0.01 < built_df / n["half_power_peak_hz"] < 0.03 and -0.35 < built_deta < -0.25
assert not bad, "modes %s" % bad
PY
cat "$T_TMP/check" | sed 's/^/# /'

# Text and CSV: the same figures, no NaN, the response named.
expect_status 0 hda frf --measured $M $EX/beam.yaml
expect_stdout_text "Measured FRF $M: 2000 points, 5-1000 Hz, against the model's receptance w(286.8 mm) / F(5.7 mm), loops closed"
expect_stdout_count 3 '^ +[123] +[0-9.]+-[0-9.]+ +[0-9.]+ +[0-9.]+ +\+[0-9.]+ +\+[0-9.]+% +[0-9.]+ +[0-9.]+ +-[0-9.]+ +-[0-9.]+%$'
expect_no_stdout '[Nn]a[Nn]|inf'
expect_status 0 hda frf --measured $M --csv $EX/beam.yaml
expect_stdout '^mode,band_lo_hz,band_hi_hz,model_peak_hz,measured_peak_hz,peak_diff_hz,peak_diff_rel,model_eta,measured_eta,eta_diff,eta_diff_rel,note$'
expect_stdout_count 3 '^[123],([0-9.e+-]+,){10}$'
check "the CSV rows match the JSON" python3 - "$OUT" "$T_TMP/frf.json" <<'PY'
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1])))
peaks = json.load(open(sys.argv[2]))["measured"]["peaks"]
for r, p in zip(rows, peaks):
    assert float(r["measured_eta"]) == p["measured"]["eta"], (r, p)
    assert float(r["eta_diff_rel"]) == p["difference"]["eta_rel"], (r, p)
PY
# -o writes the comparison; it may not replace the measured file.
expect_status 0 hda frf --measured $M --csv -o "$T_TMP/cmp.csv" $EX/beam.yaml
check "-o holds the CSV comparison" grep -q '^3,' "$T_TMP/cmp.csv"
cp $M "$T_TMP/m.csv"
expect_status 2 hda frf --measured "$T_TMP/m.csv" -o "$T_TMP/m.csv" $EX/beam.yaml
expect_stderr "cannot write the output: it is the same file as the input .*m\.csv"
check "the measured file is unchanged" cmp -s "$T_TMP/m.csv" $M

# Options that shape or open the curve: with --json they shape its "frf";
# else the comparison alone is printed and they are refused, not ignored.
expect_status 0 hda frf --measured $M --json --points 10 --band 10:500 $EX/beam.yaml
check "--points and --band shape the JSON curve; the peaks stay" python3 - "$OUT" "$T_TMP/frf.json" <<'PY'
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
assert len(a["frf"]) == 10 and a["frf"][0]["frequency_hz"] == 10 and a["frf"][-1]["frequency_hz"] == 500, a["frf"]
assert a["measured"] == b["measured"]
PY
expect_status 2 hda frf --measured $M --points 10 $EX/beam.yaml
expect_stderr "^hda frf: --points and --band shape the model's curve, which --measured prints only with --json$"
expect_status 2 hda frf --measured $M --csv --band 10:500 $EX/beam.yaml
expect_stderr "^hda frf: --points and --band shape"
expect_status 2 hda frf --measured $M --open --json $EX/beam.yaml
expect_stderr "^hda frf: --open does not apply to --measured, which compares with the receptance with the loops closed$"

# A mode whose band holds no measured peak gets a note, not a NaN: the
# measurement stops at 150 Hz, inside mode 2's band and below mode 3's.
awk -F, '/^#/ || /^frequency/ || $1 + 0 <= 150' $M >"$T_TMP/short.csv"
expect_status 0 hda frf --measured "$T_TMP/short.csv" $EX/beam.yaml
expect_stdout '^note: mode 3, measured: 0 measured points inside 199.3-465.1 Hz, too few for a peak$'
expect_stdout '^ +3 +[0-9.]+-[0-9.]+ +[0-9.]+ +- +- +[0-9.]+ +- +-$'
expect_no_stdout '[Nn]a[Nn]|inf'
expect_status 0 hda frf --measured "$T_TMP/short.csv" --json $EX/beam.yaml
expect_stdout_text '"measured": {"note": "0 measured points inside 199.3-465.1 Hz, too few for a peak"}}'
expect_status 0 hda frf --measured "$T_TMP/short.csv" --csv $EX/beam.yaml
expect_stdout_text '3,199.329786,465.101366,335.71148,,,,0.0421511,,,,"measured: 0 measured points inside 199.3-465.1 Hz, too few for a peak"'

# Units: mm/N and dB re 1 m/N give the same peaks as m/N.
awk -F', ' '/^frequency/ {print "frequency [kHz], magnitude [dB re 1 m/N], phase [rad]"; next}
    /^#/ {next} {printf "%.9g, %.9g, %.9g\n", $1 / 1000, 20 * log($2) / log(10), $3 * 3.14159265358979 / 180}' $M >"$T_TMP/db.csv"
expect_status 0 hda frf --measured "$T_TMP/db.csv" --json $EX/beam.yaml
check "dB re 1 m/N, kHz and rad give the peaks of m/N, Hz and deg" python3 - "$OUT" "$T_TMP/frf.json" <<'PY'
import json, sys
a, b = (json.load(open(f))["measured"]["peaks"] for f in sys.argv[1:3])
for p, q in zip(a, b):
    for k in ("peak_hz", "eta"):
        assert abs(p["measured"][k] / q["measured"][k] - 1) < 1e-6, (k, p, q)
PY

# ---- Bad measured files: located messages, exit 2 --------------------------
bad() { # bad NAME TEXT: writes $T_TMP/NAME.csv
    printf '%b' "$2" >"$T_TMP/$1.csv"
}
rows='10, 1e-5\n20, 2e-5\n30, 3e-5\n40, 4e-5\n50, 5e-5\n60, 6e-5\n70, 7e-5\n80, 8e-5\n'
expect_status 2 hda frf --measured "$T_TMP/missing.csv" $EX/beam.yaml
expect_stderr "^hda: cannot open '.*/missing\.csv': No such file or directory$"
expect_status 2 hda frf --measured "$T_TMP" $EX/beam.yaml
expect_stderr "^hda: cannot read '.*': is a directory, expected a CSV table$"
bad noheader "$rows"
expect_status 2 hda frf --measured "$T_TMP/noheader.csv" $EX/beam.yaml
expect_stderr "^hda: .*/noheader\.csv:1:1: the first line holds numbers, expected a header naming each column with its unit"
bad bracket "frequency [Hz, magnitude [m/N]\n$rows"
expect_status 2 hda frf --measured "$T_TMP/bracket.csv" $EX/beam.yaml
expect_stderr "bracket\.csv:1:11: the unit of column 'frequency' has no closing ']'"
bad nomag "frequency [Hz], receptance [m/N]\n$rows"
expect_status 2 hda frf --measured "$T_TMP/nomag.csv" $EX/beam.yaml
expect_stderr "nomag\.csv:1:1: the header has no column 'magnitude' \(a receptance, e\.g\. 'magnitude \[m/N\]'\); its columns are 'frequency', 'receptance'"
bad unitmm "frequency [Hz], magnitude [mm]\n$rows"
expect_status 2 hda frf --measured "$T_TMP/unitmm.csv" $EX/beam.yaml
expect_stderr "unitmm\.csv:1:28: column 'magnitude': unit 'mm' is a length, expected a receptance"
bad unitfreq "frequency [s], magnitude [m/N]\n$rows"
expect_status 2 hda frf --measured "$T_TMP/unitfreq.csv" $EX/beam.yaml
expect_stderr "unitfreq\.csv:1:12: column 'frequency': unit 's' is a time, expected a frequency"
bad phase "frequency [Hz], magnitude [m/N], phase [Hz]\n10, 1e-5, 0\n"
expect_status 2 hda frf --measured "$T_TMP/phase.csv" $EX/beam.yaml
expect_stderr "phase\.csv:1:41: column 'phase': unit 'Hz' is a frequency, expected an angle"
bad nounit "frequency, magnitude [m/N]\n$rows"
expect_status 2 hda frf --measured "$T_TMP/nounit.csv" $EX/beam.yaml
expect_stderr "nounit\.csv:1:1: column 'frequency' has no unit, expected a frequency with its unit in the header, e\.g\. 'frequency \[Hz\]'"
bad few "frequency [Hz], magnitude [m/N]\n10, 1e-5\n20, 2e-5\n30, 3e-5\n"
expect_status 2 hda frf --measured "$T_TMP/few.csv" $EX/beam.yaml
expect_stderr "few\.csv:4:1: column 'frequency': 3 rows of measurements, expected at least 8 for a peak and its half-power points"
bad order "frequency [Hz], magnitude [m/N]\n$rows 75, 1e-5\n"
expect_status 2 hda frf --measured "$T_TMP/order.csv" $EX/beam.yaml
expect_stderr "order\.csv:10:2: column 'frequency': 75 Hz follows 80 Hz, expected increasing frequencies"
bad repeat "frequency [Hz], magnitude [m/N]\n$rows 80, 1e-5\n"
expect_status 2 hda frf --measured "$T_TMP/repeat.csv" $EX/beam.yaml
expect_stderr "repeat\.csv:10:2: column 'frequency': 80 Hz follows 80 Hz"
bad negative "frequency [Hz], magnitude [m/N]\n$rows 90, -1e-5\n"
expect_status 2 hda frf --measured "$T_TMP/negative.csv" $EX/beam.yaml
expect_stderr "negative\.csv:10:6: column 'magnitude': -1e-05 m/N, expected a positive receptance"
bad text "frequency [Hz], magnitude [m/N]\n$rows 90, n/a\n"
expect_status 2 hda frf --measured "$T_TMP/text.csv" $EX/beam.yaml
expect_stderr "text\.csv:10:6: column 'magnitude': 'n/a' is not a number"
bad nan "frequency [Hz], magnitude [m/N]\n$rows 90, NaN\n"
expect_status 2 hda frf --measured "$T_TMP/nan.csv" $EX/beam.yaml
expect_stderr "nan\.csv:10:6: column 'magnitude': non-finite value 'NaN', expected a finite number"
bad ragged "frequency [Hz], magnitude [m/N]\n$rows 90\n"
expect_status 2 hda frf --measured "$T_TMP/ragged.csv" $EX/beam.yaml
expect_stderr "ragged\.csv:10:4: this row has 1 cells, the header 2 columns: column 'magnitude' is missing"
bad empty ""
expect_status 2 hda frf --measured "$T_TMP/empty.csv" $EX/beam.yaml
expect_stderr "empty\.csv:1:1: the table is empty"
expect_stdout_empty
expect_status 2 hda frf --measured $EX/beam.yaml
expect_stderr "expected one config file|--measured"

# ---- hda plot --measured ---------------------------------------------------
expect_status 0 hda plot --measured $M --only frf --dir "$T_TMP/plots" $EX/beam.yaml
expect_stdout_text "$T_TMP/plots/frf.svg: frf, 3 curves: bare beam; patch 1 (cld, 0.0–143.4 mm); measured (measured.csv)"
# Two model curves stroked at the curve width; the 2000 samples as filled
# dots in vermillion (Okabe-Ito 213, 94, 0), each a sub-path of one fill.
check "frf.svg: 2 stroked curves and 2000 measured dots (plus 4 in the legend)" python3 - "$T_TMP/plots/frf.svg" <<'PY'
import re, sys
svg = open(sys.argv[1]).read()
curves = len(re.findall(r"stroke-width:1\.75;", svg))
assert curves == 2, "%d curves" % curves
dots = 0
for m in re.finditer(r'<path style="([^"]*)" d="([^"]*)"', svg):
    style, d = m.groups()
    if "fill:rgb(83.5%,36.9%,0%)" in style and "stroke:none" in style:
        dots += d.count("M ")
print("dots", dots)
assert dots == 2000 + 4, dots
PY
cat "$T_TMP/check" | sed 's/^/# /'
expect_status 2 hda plot --measured $M --only layout --dir "$T_TMP/plots2" $EX/beam.yaml
expect_stderr "^hda plot: --measured draws on the FRF plot, which --only leaves out$"
expect_status 2 hda plot --measured "$T_TMP/order.csv" --dir "$T_TMP/plots3" $EX/beam.yaml
expect_stderr "order\.csv:10:2: column 'frequency': 75 Hz follows 80 Hz"
check "a refused measured file writes no plot" test ! -e "$T_TMP/plots3/frf.svg"

done_testing
