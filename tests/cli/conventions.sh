#!/bin/sh
# The command-line conventions of issue 14, part 1, one check each: options
# anywhere and `--` whatever POSIXLY_CORRECT says, --band as one argument,
# -V/--version, hda help CMD, did-you-mean, conflicting and inapplicable
# options, the shared help, plugins' wording, and each documentation claim
# fixed with them (the span warning, stacked faces, sweep's empty points).
. "$(dirname "$0")/lib.sh"

EX=configs/examples/paper-cantilever.yaml
AD=configs/examples/ad-mode1.yaml
MAN=docs/hda.1
GUIDE=docs/user-guide.md
COMMANDS="design recommend verify analyze modes frf plugins plot optimize sweep rules"

# same_stdout NAME "ARGS A" "ARGS B": both runs exit 0 with the same stdout.
same_stdout() {
    name=$1
    # shellcheck disable=SC2086 # the argument lists are split on purpose
    hda $2 >"$T_TMP/a" 2>"$T_TMP/a.err"
    ra=$?
    # shellcheck disable=SC2086
    hda $3 >"$T_TMP/b" 2>"$T_TMP/b.err"
    rb=$?
    if [ "$ra" -eq 0 ] && [ "$rb" -eq 0 ] && [ -s "$T_TMP/a" ] && cmp -s "$T_TMP/a" "$T_TMP/b"; then
        ok "$name: 'hda $2' = 'hda $3'"
    else
        not_ok "$name: 'hda $2' (exit $ra) differs from 'hda $3' (exit $rb)"
        show "first stderr" "$T_TMP/a.err"
        show "second stderr" "$T_TMP/b.err"
        diff "$T_TMP/a" "$T_TMP/b" | head -5 | sed 's/^/#   /'
    fi
}

# A fast design: mode 2 with one cld core (0.1 s instead of 2 s).
sed 's/cores: \[ISD113, ISD112, C-1002-01, C-1002-03\]/cores: [ISD112]/; s/targets: \[1, 2, 3\]/targets: [2]/; /piezo-ad:/,$d' \
    $EX >"$T_TMP/quick.yaml"

# ---- Options anywhere, with their arguments; `--` ends them -------------------------
same_stdout "modes --modes after the file" "modes $EX --modes 2" "modes --modes 2 $EX"
same_stdout "frf --points after the file" "frf $EX --points 3" "frf --points 3 $EX"
same_stdout "frf --points=N after the file" "frf $EX --points=3 --json" "frf --json --points 3 $EX"
same_stdout "analyze --modes between and after" "analyze --json $EX --modes 2" "analyze --modes 2 --json $EX"
expect_status 0 hda design "$T_TMP/quick.yaml" -o "$T_TMP/out.yaml"
check "design FILE -o OUT writes OUT" test -s "$T_TMP/out.yaml"
expect_status 0 hda plot "$T_TMP/quick.yaml" --dir "$T_TMP/plots" --only layout
check "plot FILE --dir DIR writes into DIR" test -s "$T_TMP/plots/layout.svg"
# POSIXLY_CORRECT makes glibc's getopt stop at the first operand; hda ignores it.
for cmd in "modes $EX --modes 2" "frf $EX --points 3 --csv" "analyze $EX --json --modes 2"; do
    # shellcheck disable=SC2086
    POSIXLY_CORRECT=1 hda $cmd >"$T_TMP/posix" 2>"$T_TMP/posix.err"
    rp=$?
    # shellcheck disable=SC2086
    hda $cmd >"$T_TMP/gnu" 2>/dev/null
    if [ "$rp" -eq 0 ] && cmp -s "$T_TMP/posix" "$T_TMP/gnu"; then
        ok "POSIXLY_CORRECT=1 hda $cmd: same output, exit 0"
    else
        not_ok "POSIXLY_CORRECT=1 hda $cmd: exit $rp or a different output"
        show stderr "$T_TMP/posix.err"
    fi
done
POSIXLY_CORRECT=1 hda modes "$EX" --bogus >/dev/null 2>"$T_TMP/posix.err"
check "POSIXLY_CORRECT=1: an option after the file is still read (and an unknown one refused)" \
    grep -q "^hda modes: unknown option '--bogus'" "$T_TMP/posix.err"
cp "$EX" "$T_TMP/-odd.yaml"
expect_status 0 hda modes --modes 2 -- "$T_TMP/-odd.yaml"
# From the file's directory, so that the name itself starts with '-'.
BIN=$(cd "$(dirname "$HDA_BIN")" && pwd)/hda
DATA=${HDA_DATADIR:+$(cd "$HDA_DATADIR" && pwd)}
expect_status 0 sh -c "cd '$T_TMP' && ${DATA:+HDA_DATADIR='$DATA'} $HDA_RUN '$BIN' modes -- -odd.yaml"
expect_stdout '^Paper example cantilever:'
expect_status 2 hda modes -- --modes 2 "$EX"
expect_stderr "^hda modes: expected one config file, got 3: '--modes' and '2' and more$"

# ---- --band is one argument and steals no operand ------------------------------------
same_stdout "--band LO:HI before or after the file" "frf --band 10:500 --points 3 $EX" \
    "frf $EX --points 3 --band 10:500"
same_stdout "--band with units and a comma" "frf --band 10,500 --points 3 $EX" \
    "frf --points 3 --band 10Hz:0.5kHz $EX"
expect_status 0 hda frf --band '10 Hz:2 kHz' --points 2 "$EX"
expect_stdout '^2000,'
expect_status 2 hda frf --band 10 500 "$EX"
expect_stderr "^hda frf: --band expects LO:HI, two frequencies joined by ':' or ',' .*got '10'$"
expect_status 2 hda frf "$EX" --band 500:10
expect_stderr '^hda frf: --band: 500 Hz is not below 10 Hz$'
expect_status 2 hda frf --band '10:5 kHzz' "$EX"
expect_stderr "unknown unit 'kHzz' in '5 kHzz'; a frequency takes .* \(did you mean 'kHz'\?\) \(its HI, in '10:5 kHzz'\)$"

# ---- -V and --version anywhere -------------------------------------------------------
VERSION='^hda [0-9]+\.[0-9]+\.[0-9]+ \(plugin ABI [0-9]+\)$'
for args in "-V" "--version" "design --version" "design -V" "modes $EX -V" "plugins --version" \
    "-q sweep -V" "rules -V"; do
    # shellcheck disable=SC2086
    expect_status 0 hda $args
    expect_stdout "$VERSION"
    expect_stderr_empty
done

# ---- hda help CMD is hda CMD --help ---------------------------------------------------
for c in $COMMANDS; do
    same_stdout "help $c" "help $c" "$c --help"
    run hda "$c" --help
    expect_stdout "^Usage: hda .*$c"
    expect_stdout '^  -h, --help +print this help$'
    expect_stdout "^  -V, --version +print hda's version$"
done
expect_status 0 hda help
expect_stdout '^Commands:$'
expect_stdout '^  -V, --version '
expect_status 2 hda help nosuch
expect_stderr "^hda help: unknown command 'nosuch'; try 'hda --help'$"
expect_stdout_empty
expect_status 2 hda help desing
expect_stderr "^hda help: unknown command 'desing'; did you mean 'design'\? \(try 'hda --help'\)$"
expect_status 2 hda help modes frf
expect_stderr "^hda help: expected one command, got 'modes' and 'frf'"

# ---- A mistyped command gets the nearest one ----------------------------------------
for pair in desing:design anlyze:analyze mdoes:modes verfy:verify plugin:plugins swep:sweep \
    optimise:optimize rulse:rules; do
    typo=${pair%%:*} near=${pair#*:}
    expect_status 2 hda "$typo" "$EX"
    expect_stderr "^hda: unknown command '$typo'; did you mean '$near'\? \(try 'hda --help'\)$"
done
expect_status 2 hda xyzzy
expect_stderr "^hda: unknown command 'xyzzy'; try 'hda --help'$"
expect_status 2 hda --bogus
expect_stderr "^hda: unknown option '--bogus'; try 'hda --help'$"

# ---- Conflicting and inapplicable options -------------------------------------------
for c in frf sweep modes analyze; do
    expect_status 2 hda "$c" --json --csv "$EX"
    expect_stderr "^hda $c: --json and --csv exclude each other; give one$"
    expect_stdout_empty
done
expect_status 2 hda --csv frf --json "$EX"
expect_stderr '^hda frf: --json and --csv exclude each other'
for c in design recommend verify analyze modes plot optimize; do
    expect_status 2 hda "$c" --csv "$EX"
    expect_stderr "^hda $c: --csv does not apply: hda $c has no CSV output \(--json has its data\)$"
    expect_stdout_empty
done
for c in plugins rules; do
    expect_status 2 hda "$c" --csv
    expect_stderr "^hda $c: --csv does not apply: hda $c has no CSV output"
done
expect_status 2 hda --csv modes "$EX"
expect_stderr '^hda modes: --csv does not apply'
# frf and sweep do have CSV.
expect_status 0 hda frf --csv --points 2 "$EX"
expect_stdout '^frequency_hz,magnitude_m_per_n,phase_deg$'

# ---- plugins and rules word their usage errors as every command does --------------
for c in plugins modes rules; do
    expect_status 2 hda "$c" --bogus
    expect_stderr "^hda $c: unknown option '--bogus'$"
    expect_stderr "^Usage: hda "
done
expect_status 2 hda plugins extra
expect_stderr "^hda plugins: unexpected argument 'extra': plugins takes no file$"
expect_stderr '^Usage: hda .*plugins'
expect_status 2 hda rules extra
expect_stderr "^hda rules: unexpected argument 'extra': rules takes no file$"
expect_status 2 hda modes
expect_stderr '^hda modes: expected one config file, got none$'
expect_status 2 hda modes "$EX" "$EX"
expect_stderr "^hda modes: expected one config file, got 2: "

# ---- The documentation says what the commands do ------------------------------------
# Every usage line of every --help is in the user guide, indented as a block.
for c in $COMMANDS; do
    hda "$c" --help | sed -n '1,/^$/p' | sed '/^$/d' >"$T_TMP/usage"
    missing=
    while IFS= read -r line; do
        grep -qxF "    $line" $GUIDE || missing="$missing
$line"
    done <"$T_TMP/usage"
    if [ -z "$missing" ]; then ok "the user guide has hda $c's usage lines"; else
        not_ok "the user guide lacks hda $c's usage lines:$missing"
    fi
done
for c in recommend verify rules plot; do
    run hda "$c" --help
    expect_stdout '^(Usage: hda|   ).*\[-o FILE\]'
    check "hda.1 lists -o for $c" grep -Eq "^\.SS \"hda $c .*\\\\-o FILE" $MAN
done
for opt in scale plot-name plot-y; do
    man_opt=$(printf '%s' "$opt" | sed 's/-/\\\\-/g')
    check "hda.1 describes sweep's --$opt" grep -q "^\.BI \\\\-\\\\-$man_opt " $MAN
    check "the user guide describes sweep's --$opt" grep -q -- "--$opt" $GUIDE
done
check "hda.1 lists sweep's JSON key method" grep -q 'dqpatch\\(dq, \\(dqmethod\\(dq' $MAN
check "the user guide lists sweep's JSON key method" grep -q '"patch", "method", "points"' $GUIDE
check "hda.1 documents --band LO:HI" grep -q '^\.BI \\-\\-band " LO:HI"' $MAN
check "hda.1 documents -V" grep -q '^\.BR \\-V ", " \\-\\-version' $MAN
check "hda.1 says POSIXLY_CORRECT is ignored" grep -q '^\.B POSIXLY_CORRECT' $MAN
check "hda.1 has no two-value --band" sh -c "! grep -q 'band \" LO HI\"' $MAN"
check "the guide has no two-value --band" sh -c "! grep -Eq -- '--band [0-9]+ [0-9]+' $GUIDE"
check "hda.1 renders without warnings" sh -c "groff -man -ww -z $MAN 2>&1 | (! grep .)"

# The span differs from the transducer's length by more than 10 %: one warning,
# in analyze, verify and design alike.
sed 's/span: \[0.06, 0.26\]/span: [0.06, 0.40]/' $AD >"$T_TMP/long.yaml"
for c in analyze verify design; do
    run hda "$c" "$T_TMP/long.yaml"
    expect_stderr_text "hda: warning: patches[0]: piezo-ad span is 97.5 mm but transducer 'P-876.A12' is 61.0 mm long (+60%); the model spreads the transducer over the span"
    n=$(grep -c 'piezo-ad span is 97.5 mm' "$ERR")
    if [ "$n" -eq 1 ]; then ok "hda $c: the span warning once"; else
        not_ok "hda $c: the span warning $n times, want 1"
        show stderr "$ERR"
    fi
done
check "the guide says hda warns about the span" grep -q "differs from the transducer's by more than 10 %, hda" $GUIDE

# "Put it on the other face": two cld patches may stack on opposite faces
# (NO-OVERLAP passes), not on one (a located error with that advice).
sed '/^patches:/,$d' configs/examples/experiment-2020-passive.yaml >"$T_TMP/faces.yaml"
cat >>"$T_TMP/faces.yaml" <<'YAML'
design: {targets: [1, 2], rulebook: paper-2020}
patches:
  - {method: cld, span: [0.1, 0.4], core: {material: 3M-2552-core, thickness: 0.127 mm}, constraining: {material: 3M-2552-foil, thickness: 0.254 mm}}
  - {method: cld, span: [0.3, 0.6], face: FACE, core: {material: 3M-2552-core, thickness: 0.127 mm}, constraining: {material: 3M-2552-foil, thickness: 0.254 mm}}
YAML
sed 's/FACE/top/' "$T_TMP/faces.yaml" >"$T_TMP/one-face.yaml"
sed 's/FACE/bottom/' "$T_TMP/faces.yaml" >"$T_TMP/two-faces.yaml"
expect_status 2 hda verify "$T_TMP/one-face.yaml"
expect_stderr 'this cld patch overlaps patches\[0\] \(x/L 0.1 to 0.4\) on the top face; .*put it on the other face$'
run hda verify "$T_TMP/two-faces.yaml"
expect_stdout '^  pass +NO-OVERLAP .*\(1 pair stacked on opposite faces\)$'
check "the guide says patches stack on opposite faces, never on one" \
    grep -q '^Patches may share a stretch of beam on opposite faces (stacked), never on$' $GUIDE

# A sweep point whose span overlaps another patch leaves empty cells with the
# reason (text, CSV, JSON), and the sweep goes on: exit 0 (it was exit 2).
sed 's/span: \[0.3, 0.6\], face: FACE/span: [0.6, 0.9]/' "$T_TMP/faces.yaml" >"$T_TMP/sweep.yaml"
expect_status 0 hda sweep --param position --values 0.2,0.7,0.4 --modes 1 "$T_TMP/sweep.yaml"
expect_stdout '^ +0\.7000 +0\.550-0\.850 +- +- +-$'
expect_stdout '^ +0\.4000 +0\.250-0\.550 +[0-9.]+ +[0-9.]+ +[0-9.]+$'
expect_stderr '^hda sweep: note: position 0\.7 x/L: .*patches\[1\]\.span: this cld patch overlaps patches\[0\]'
expect_status 0 hda sweep --csv --param position --values 0.2,0.7 --modes 1 "$T_TMP/sweep.yaml"
expect_stdout '^position_xL,eta_hp_mode1,eta_mse_mode1,mass_kg,note$'
expect_stdout '^0\.2,[0-9.e-]+,[0-9.e-]+,[0-9.e-]+,$'
expect_stdout '^0\.7,,,,.*this cld patch overlaps patches\[0\]'
expect_status 0 hda sweep --json --param position --values 0.2,0.7 --modes 1 "$T_TMP/sweep.yaml"
check "sweep --json: the overlapping point has a note and no loss factor" python3 -c '
import json, sys
p = json.load(open(sys.argv[1]))["sweep"]["points"]
assert "note" not in p[0] and p[0]["modes"][0]["half_power"] > 0, p[0]
assert "overlaps patches[0]" in p[1]["note"], p[1]
assert "half_power" not in p[1]["modes"][0] and "mass_kg" not in p[1], p[1]
' "$OUT"
check "sweep --json with an empty point is valid by docs/schema/sweep.schema.json" \
    "${HDA_DEBIAN_PYTHON:-/usr/bin/python3}" tests/cli/schema_check.py --validate sweep "$OUT"
# A value a set sweep cannot use is still the sweep's failure (exit 2).
expect_status 2 hda sweep --param set --key 'patches[1].span' --values '[0.2, 3]' --modes 1 "$T_TMP/sweep.yaml"

# Inline materials carry their name into design's and verify's reports.
sed 's/cores: \[ISD112\]/cores: [{name: soft-acrylic, model: constant, thickness: [0.254 mm], shear_modulus: 3 MPa, loss_factor: 0.98, density: 1000 kg\/m^3}]/' \
    "$T_TMP/quick.yaml" >"$T_TMP/named.yaml"
expect_status 0 hda design -q "$T_TMP/named.yaml" -o "$T_TMP/named-out.yaml"
expect_stdout 'cld: best eta [0-9.]+ of [0-9]+ candidates \(soft-acrylic 0\.254 mm \+ Al-6082'
expect_status 0 hda verify -q "$T_TMP/named-out.yaml"
expect_stdout '^  cld, x/L .*: soft-acrylic 0\.254 mm \+ Al-6082'
expect_no_stdout 'patches\[0\]\.core\.material'

done_testing
