#!/bin/sh
# CLI tests of the core commands on bare beams: modes, frf, analyze, help,
# usage errors and exit statuses.
. "$(dirname "$0")/lib.sh"

EX=configs/examples/paper-cantilever.yaml

# ---- modes --------------------------------------------------------------------
expect_status 0 hda modes $EX
expect_stdout '^ +1 +bending +19\.99[0-9] Hz +1 +0\.000-1\.000 +0\.000 +100\.0% +boundary lobe$'
expect_stdout '^ +2 +bending +125\.3[0-9]+ Hz'
expect_stdout '^ +3 +bending +350\.9[0-9]+ Hz'
expect_stdout '^ +4 +bending +687\.7[0-9]+ Hz'
expect_stdout 'peak 1: 0\.49[0-9]-1\.000$'
expect_stderr_empty

expect_status 0 hda modes --json $EX
if command -v python3 >/dev/null 2>&1; then
    check "modes --json: 4 bending modes, Table 1 frequencies, mode 1 has no peak" python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
m = [x for x in d["modes"] if x["kind"] == "bending"]
assert len(m) == 4, m
for x, f in zip(m, (20.0, 125.3, 350.9, 687.7)):
    assert abs(x["frequency_hz"] - f) < 0.1, (x["frequency_hz"], f)
assert m[0]["peaks"] == [] and len(m[1]["peaks"]) == 1 and len(m[3]["peaks"]) == 3
' "$OUT"
fi
expect_status 0 hda modes --modes 2 --peaks energy $EX
expect_stdout_count 2 'bending'
expect_stdout 'peak 1: 0\.3[0-9]+-0\.7[0-9]+$'
expect_status 2 hda modes --modes 0 $EX
expect_stderr 'whole number from 1 to 20'
expect_status 2 hda modes --peaks middle $EX
expect_stderr 'lobe or energy'
expect_status 2 hda modes
expect_stderr 'expected one config file'
expect_status 2 hda modes $EX $EX
expect_status 2 hda modes --bogus $EX
expect_stderr "unknown option '--bogus'"
expect_status 2 hda modes tests/cli/configs/does-not-exist.yaml
expect_stderr 'does-not-exist\.yaml'

# ---- frf ----------------------------------------------------------------------
expect_status 0 hda frf --points 50 $EX
expect_stdout_count 1 '^frequency_hz,magnitude_m_per_n,phase_deg$'
expect_stdout_count 50 '^[0-9.e+-]+,[0-9.e+-]+,[0-9.e+-]+$'
expect_no_stdout 'nan|inf'
expect_status 0 hda frf --points 3 --band '10:2 kHz' $EX
expect_stdout '^10,'
expect_stdout '^2000,'
expect_status 0 hda frf --json --points 4 $EX
if command -v python3 >/dev/null 2>&1; then
    check "frf --json has 4 points, rising frequency" python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))["frf"]
assert len(d) == 4 and all(a["frequency_hz"] < b["frequency_hz"] for a, b in zip(d, d[1:]))
assert all(p["magnitude_m_per_n"] > 0 for p in d)
' "$OUT"
fi
expect_status 2 hda frf --points 1 $EX
expect_status 2 hda frf --band 100:10 $EX
expect_stderr 'is not below'
expect_status 2 hda frf --band '100:3 mm' $EX
expect_stderr "--band: unit 'mm' is a length, expected a frequency"

# ---- analyze ------------------------------------------------------------------
expect_status 0 hda analyze $EX
expect_stdout '^ +1 +19\.99[0-9] +19\.99[0-9] +\+0\.000 +0\.0001 +0\.0001 +0\.0001 +100\.00%$'
expect_stdout '^mass: beam 61\.9[0-9] g$'
expect_status 0 hda analyze --json $EX
if command -v python3 >/dev/null 2>&1; then
    check "analyze --json: the three loss factors equal the beam's eta" python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
assert len(d["modes"]) == 4
for m in d["modes"]:
    lf = m["loss_factor"]
    assert abs(lf["mse"] - 1e-4) < 1e-9 and abs(lf["complex"] - 1e-4) < 1e-9
    assert abs(lf["half_power"] - 1e-4) < 2e-6, lf
    assert abs(m["energy"]["base"] - 1) < 1e-12
assert abs(d["mass"]["beam_kg"] - 0.2868 * 0.04 * 0.002 * 2700) < 1e-6
assert "layout" not in d and "rules" not in d
' "$OUT"
fi

# ---- config errors: file:line:column, the key, what was expected; exit 2 ----------
C=tests/cli/configs
expect_status 2 hda modes $C/bad-unit.yaml
expect_stderr_lines 1
expect_stderr_text "$C/bad-unit.yaml:4:10: beam.width:"
expect_stderr 'frequency'
expect_status 2 hda analyze $C/bad-key.yaml
expect_stderr_text "$C/bad-key.yaml:9:3: analysis"
expect_stderr "modez"
expect_status 2 hda frf $C/bad-method.yaml
expect_stderr_text "$C/bad-method.yaml:4:13: patches[0].method: unknown method 'magnets'"
expect_status 2 hda modes $C/bad-syntax.yaml
expect_stderr_text "$C/bad-syntax.yaml:"
expect_stderr 'YAML'

# ---- help and usage on every command --------------------------------------------
for c in modes frf analyze plugins; do
    expect_status 0 hda $c --help
    expect_stdout "^Usage: hda .*$c"
done
expect_status 0 hda --help
expect_stdout '^Commands:$'
expect_status 0 hda --version
expect_stdout '^hda [0-9]+\.[0-9]+\.[0-9]+ \(plugin ABI 3\)$'
expect_status 2 hda
expect_status 2 hda frobnicate
expect_stderr "unknown command 'frobnicate'"
expect_status 2 hda modes --plugin-dir
expect_stderr "missing argument to option '--plugin-dir'"

done_testing
