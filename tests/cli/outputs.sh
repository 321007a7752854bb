#!/bin/sh
# CLI tests of hda's outputs: never over an input (also through symbolic and
# hard links), write errors are exit status 3 (-o /dev/full, standard output
# on /dev/full), a failing command leaves an existing output untouched and no
# temporary file behind, a plot set that fails halfway leaves nothing, a
# number that is not finite never reaches a document, and options follow the
# GNU conventions (anywhere on the line, `--` ends them).
. "$(dirname "$0")/lib.sh"

C=tests/cli/configs
TP=$BUILD/tests/plugins
T=$T_TMP/work
mkdir -p "$T"
cp "$C/plot-cld.yaml" "$T/in.yaml"
cp "$C/sweep-cld.yaml" "$T/sweep.yaml"
cp "$C/design-cld.yaml" "$T/design.yaml"
cp "$HDA_DATADIR/paper-2020.yaml" "$T/rules.yaml"
# For the checks that run hda from another directory.
HDA_ABS=$(cd "$(dirname "$HDA_BIN")" && pwd)/hda
DATADIR_ABS=$(cd "$HDA_DATADIR" && pwd)

# sum FILE: a checksum line, to compare a file before and after.
sum() { cksum <"$1"; }

# no_temps DIR: no temporary file or directory of hda's is left in DIR.
no_temps() {
    left=$(find "$1" -name '.hda-*' 2>/dev/null)
    if [ -z "$left" ]; then ok "$LAST: no temporary file left in $1"; else
        not_ok "$LAST: temporaries left: $left"
    fi
}

# unchanged FILE SUM: FILE still has checksum SUM.
unchanged() {
    if [ "$(sum "$1")" = "$2" ]; then ok "$LAST: $1 unchanged"; else
        not_ok "$LAST: $1 changed"
    fi
}

# ---- Never over an input ----------------------------------------------------

ln -s in.yaml "$T/link.yaml"
ln "$T/in.yaml" "$T/hard.yaml"
ln -s sweep.yaml "$T/sweep-link.yaml"
ln "$T/sweep.yaml" "$T/sweep-hard.yaml"
ln -s design.yaml "$T/design-link.yaml"
ln "$T/design.yaml" "$T/design-hard.yaml"
IN_SUM=$(sum "$T/in.yaml")
SWEEP_SUM=$(sum "$T/sweep.yaml")
DESIGN_SUM=$(sum "$T/design.yaml")

# refuses OUT INPUT SUM CMD...: CMD (writing OUT) exits 2 before writing,
# naming OUT and INPUT, and INPUT keeps checksum SUM.
refuses() {
    out=$1 input=$2 was=$3
    shift 3
    expect_status 2 "$@"
    expect_stderr_text "cannot write $out: it is the same file as the input $input"
    expect_stdout_empty
    unchanged "$input" "$was"
}

# The commands whose -o takes the report; plot's -o is its listing (its
# files go to --dir).
CMDS="analyze modes frf verify recommend plot"
cmd_words() { if [ "$1" = plot ]; then echo "plot --dir $T/plot-o"; else echo "$1"; fi; }
for out in "$T/in.yaml" "$T/link.yaml" "$T/hard.yaml"; do
    for cmd in $CMDS; do
        # shellcheck disable=SC2046 # the command's words on purpose
        refuses "$out" "$T/in.yaml" "$IN_SUM" hda $(cmd_words "$cmd") -o "$out" "$T/in.yaml"
    done
    # The input named through the link, the output the file itself.
    refuses "$T/in.yaml" "$out" "$IN_SUM" hda analyze "$out" -o "$T/in.yaml"
done
for out in "$T/sweep.yaml" "$T/sweep-link.yaml" "$T/sweep-hard.yaml"; do
    refuses "$out" "$T/sweep.yaml" "$SWEEP_SUM" \
        hda sweep --param length --values 0.1,0.2 -o "$out" "$T/sweep.yaml"
done
# design -o is the layout; the report goes to standard output.
for out in "$T/design.yaml" "$T/design-link.yaml" "$T/design-hard.yaml"; do
    refuses "$out" "$T/design.yaml" "$DESIGN_SUM" hda design -o "$out" "$T/design.yaml"
    refuses "$out" "$T/design.yaml" "$DESIGN_SUM" hda design --json -o "$out" "$T/design.yaml"
done
RULES_SUM=$(sum "$T/rules.yaml")
refuses "$T/rules.yaml" "$T/rules.yaml" "$RULES_SUM" hda rules --rulebook "$T/rules.yaml" -o "$T/rules.yaml"
# A config's own rulebook file is an input of verify.
sed 's|rulebook: paper-2020|rulebook: '"$T"'/rules.yaml|' "$T/design.yaml" >"$T/own-rules.yaml"
refuses "$T/rules.yaml" "$T/rules.yaml" "$RULES_SUM" hda verify -o "$T/rules.yaml" "$T/own-rules.yaml"
# A loaded plugin is an input.
cp "$TP/good.so" "$T/good.so"
GOOD_SUM=$(sum "$T/good.so")
refuses "$T/good.so" "$T/good.so" "$GOOD_SUM" hda --plugin "$T/good.so" plugins -o "$T/good.so"
# A file of the data directory is an input (a copy of it, so that a failure
# of this test cannot damage the build tree).
cp -r "$HDA_DATADIR" "$T/share"
MAT_SUM=$(sum "$T/share/materials.yaml")
SAVED_DATADIR=$HDA_DATADIR
HDA_DATADIR=$T/share
ln -s share/materials.yaml "$T/materials-link.yaml"
refuses "$T/materials-link.yaml" "$T/share/materials.yaml" "$MAT_SUM" \
    hda analyze -o "$T/materials-link.yaml" "$T/in.yaml"
HDA_DATADIR=$SAVED_DATADIR

# The plot files of --plot DIR and plot --dir DIR: a file of the set that is
# the config, through a hard or a symbolic link, is refused before anything
# is computed or drawn.
mkdir -p "$T/pl-hard" "$T/pl-soft"
ln "$T/in.yaml" "$T/pl-hard/energy-mode2.svg"
ln -s ../in.yaml "$T/pl-soft/layout.png"
for d in pl-hard pl-soft; do
    f=$T/$d/energy-mode2.svg
    [ "$d" = pl-soft ] && f=$T/$d/layout.png
    refuses "$f" "$T/in.yaml" "$IN_SUM" hda analyze --plot "$T/$d" "$T/in.yaml"
    refuses "$f" "$T/in.yaml" "$IN_SUM" hda plot --dir "$T/$d" --format both "$T/in.yaml"
    expect_status 0 hda plot --dir "$T/$d" --only frf "$T/in.yaml"
    unchanged "$T/in.yaml" "$IN_SUM"
    no_temps "$T/$d"
done
ln "$T/design.yaml" "$T/pl-hard/frf.png"
refuses "$T/pl-hard/frf.png" "$T/design.yaml" "$DESIGN_SUM" hda design --plot "$T/pl-hard" "$T/design.yaml"
ln "$T/sweep.yaml" "$T/pl-hard/gain.svg"
refuses "$T/pl-hard/gain.svg" "$T/sweep.yaml" "$SWEEP_SUM" \
    hda sweep --param length --values 0.1,0.2 --plot "$T/pl-hard" --plot-name gain "$T/sweep.yaml"

# Standard output appended to the config is refused as well.
LAST="hda analyze in.yaml >> in.yaml"
"$HDA_BIN" analyze "$T/in.yaml" >>"$T/in.yaml" 2>"$ERR"
STATUS=$?
if [ "$STATUS" -eq 2 ] && grep -q "cannot write standard output: it is the same file as the input" "$ERR"; then
    ok "$LAST: exit 2, refused"
else
    not_ok "$LAST: exit $STATUS"
    show stderr "$ERR"
fi
unchanged "$T/in.yaml" "$IN_SUM"

# ---- Write errors: exit status 3 ------------------------------------------------

# full CMD...: CMD's standard output on /dev/full.
full() {
    LAST="$* > /dev/full"
    "$@" >/dev/full 2>"$ERR"
    STATUS=$?
    if [ "$STATUS" -eq 3 ] && grep -q '^hda: cannot write standard output: No space left on device$' "$ERR" &&
        [ "$(wc -l <"$ERR")" -eq 1 ]; then
        ok "$LAST: exit 3, one message"
    else
        not_ok "$LAST: exit $STATUS, want 3 with one message"
        show stderr "$ERR"
    fi
}
full "$HDA_BIN" analyze "$T/in.yaml"
full "$HDA_BIN" analyze --json "$T/in.yaml"
full "$HDA_BIN" modes "$T/in.yaml"
full "$HDA_BIN" frf --points 20 "$T/in.yaml"
full "$HDA_BIN" frf --json --points 20 "$T/in.yaml"
full "$HDA_BIN" verify "$T/in.yaml"
full "$HDA_BIN" recommend --json "$T/in.yaml"
full "$HDA_BIN" design --json "$T/design.yaml"
full "$HDA_BIN" plot --only layout --dir "$T/full-plots" "$T/in.yaml"
full "$HDA_BIN" sweep --param length --values 0.1,0.2 --csv "$T/sweep.yaml"
full "$HDA_BIN" rules
full "$HDA_BIN" plugins --json
full "$HDA_BIN" --help
full "$HDA_BIN" --version
full "$HDA_BIN" analyze --help

# -o /dev/full: the device is written at the end, and its error reported.
for cmd in $CMDS; do
    # shellcheck disable=SC2046 # the command's words on purpose
    expect_status 3 hda $(cmd_words "$cmd") -o /dev/full "$T/in.yaml"
    expect_stderr_text "cannot write /dev/full: No space left on device"
done
expect_status 3 hda design -o /dev/full "$T/design.yaml"
expect_stderr_text "cannot write /dev/full: No space left on device"
expect_status 3 hda sweep --param length --values 0.1,0.2 -o /dev/full "$T/sweep.yaml"
expect_stderr_text "cannot write /dev/full: No space left on device"
expect_status 3 hda rules -o /dev/full
expect_status 3 hda plugins -o /dev/full

# Standard output closed: an error too, not silence.
LAST="hda analyze >&-"
"$HDA_BIN" analyze "$T/in.yaml" >&- 2>"$ERR"
STATUS=$?
if [ "$STATUS" -eq 3 ] && grep -q 'cannot write standard output: Bad file descriptor' "$ERR"; then
    ok "$LAST: exit 3"
else
    not_ok "$LAST: exit $STATUS, want 3"
    show stderr "$ERR"
fi

# ---- Unwritable outputs fail before the computation -----------------------------

expect_status 2 hda analyze -o "$T/no/such/dir/out.txt" "$T/in.yaml"
expect_stderr_text "cannot write $T/no/such/dir/out.txt: No such file or directory"
expect_stdout_empty
# design fails at once rather than after its search: no report at all.
expect_status 2 hda design -o "$T/no/such/layout.yaml" "$T/design.yaml"
expect_stderr_text "cannot write $T/no/such/layout.yaml: No such file or directory"
expect_stdout_empty
expect_status 2 hda frf -o "$T" "$T/in.yaml"
expect_stderr_text "cannot write $T: it is a directory"
echo text >"$T/a-file"
expect_status 2 hda analyze --plot "$T/a-file/plots" "$T/in.yaml"
expect_stderr_text "cannot write into $T/a-file: it is not a directory"
expect_stdout_empty
expect_status 2 hda sweep --param length --values 0.1 --plot "$T/a-file" "$T/sweep.yaml"
expect_stderr_text "cannot write into $T/a-file: it is not a directory"
expect_status 2 hda modes -o '' "$T/in.yaml"
expect_stderr_text "cannot write '': No such file or directory"
expect_status 2 hda analyze --plot '' "$T/in.yaml"
expect_stderr_text "cannot write into '': No such file or directory"
if [ "$(id -u)" -ne 0 ]; then
    # Permissions mean nothing to root, so this runs for other users only.
    mkdir -p "$T/ro"
    echo old >"$T/ro/out.txt"
    chmod 555 "$T/ro"
    expect_status 2 hda modes -o "$T/ro/new.txt" "$T/in.yaml"
    expect_stderr_text "cannot write $T/ro/new.txt: Permission denied"
    expect_status 2 hda modes -o "$T/ro/out.txt" "$T/in.yaml"
    expect_stderr_text "cannot write $T/ro/out.txt: no temporary file can be made beside it in $T/ro"
    chmod 755 "$T/ro"
    chmod 444 "$T/ro/out.txt"
    expect_status 2 hda modes -o "$T/ro/out.txt" "$T/in.yaml"
    expect_stderr_text "cannot write $T/ro/out.txt: Permission denied"
fi

# ---- Whole or not at all --------------------------------------------------------

A=$T/atomic
mkdir -p "$A"
echo "the user's old output" >"$A/out.txt"
OLD_SUM=$(sum "$A/out.txt")
# A failing config: the old output stays, nothing is left beside it.
for cmd in $CMDS; do
    # shellcheck disable=SC2046 # the command's words on purpose
    expect_status 2 hda $(cmd_words "$cmd") -o "$A/out.txt" "$C/bad-key.yaml"
    unchanged "$A/out.txt" "$OLD_SUM"
    no_temps "$A"
done
expect_status 2 hda design -o "$A/out.txt" "$C/bad-key.yaml"
unchanged "$A/out.txt" "$OLD_SUM"
expect_status 2 hda sweep --param length --values 0.1 -o "$A/out.txt" "$C/bad-key.yaml"
unchanged "$A/out.txt" "$OLD_SUM"
expect_status 2 hda frf --band 10:5 -o "$A/out.txt" "$T/in.yaml"
unchanged "$A/out.txt" "$OLD_SUM"
no_temps "$A"

# Success replaces the file with the mode a new file gets (0666 less the
# umask), and writes through a symbolic link to the file it names.
LAST="hda modes -o out.txt under umask 027"
(umask 027 && "$HDA_BIN" modes -o "$A/out.txt" "$T/in.yaml")
mode=$(stat -c %a "$A/out.txt")
if [ "$mode" = 640 ] && grep -q '^Plot test, two CLD patches' "$A/out.txt"; then
    ok "$LAST: replaced, mode $mode"
else not_ok "$LAST: mode $mode, want 640, or not the report"; fi
no_temps "$A"
echo old >"$A/target.txt"
ln -s target.txt "$A/out-link.txt"
expect_status 0 hda frf --points 5 -o "$A/out-link.txt" "$T/in.yaml"
check "frf -o LINK wrote the linked file" grep -q '^frequency_hz,' "$A/target.txt"
check "frf -o LINK kept the link" test -L "$A/out-link.txt"
no_temps "$A"

echo "the user's old output" >"$A/out.txt"
OLD_SUM=$(sum "$A/out.txt")

# block_size: the unit of the shell's `ulimit -f`, measured (512 in dash).
probe=$T_TMP/probe
(ulimit -f 2 && trap '' XFSZ && head -c 8192 /dev/zero >"$probe") 2>/dev/null
BLOCK=$(($(wc -c <"$probe") / 2))
# limited BYTES CMD...: runs CMD with files limited to about BYTES, the
# write beyond failing with EFBIG (SIGXFSZ ignored) rather than a signal.
limited() {
    lim=$1
    shift
    LAST="$* (files limited to $lim bytes)"
    (ulimit -f $((lim / BLOCK)) && trap '' XFSZ && exec "$@") >"$OUT" 2>"$ERR"
    STATUS=$?
}

# A write that fails halfway: exit 3, the old file intact, no temporary.
expect_status 0 hda frf --points 2000 -o "$A/ref.csv" "$T/in.yaml"
size=$(wc -c <"$A/ref.csv")
limited $((size / 2)) "$HDA_BIN" frf --points 2000 -o "$A/out.txt" "$T/in.yaml"
if [ "$STATUS" -eq 3 ] && grep -q "cannot write $A/out.txt: File too large" "$ERR"; then
    ok "$LAST: exit 3, File too large"
else
    not_ok "$LAST: exit $STATUS, want 3"
    show stderr "$ERR"
fi
unchanged "$A/out.txt" "$OLD_SUM"
no_temps "$A"
# The same killed by SIGXFSZ: the signal's status, and still no temporary.
LAST="frf -o killed by SIGXFSZ"
(ulimit -f $((size / 2 / BLOCK)) && exec "$HDA_BIN" frf --points 2000 -o "$A/out.txt" "$T/in.yaml") \
    >/dev/null 2>&1
STATUS=$?
if [ "$STATUS" -gt 128 ]; then ok "$LAST: killed (status $STATUS)"; else not_ok "$LAST: status $STATUS"; fi
unchanged "$A/out.txt" "$OLD_SUM"
no_temps "$A"

# Interrupted while computing: SIGTERM once the temporary file exists.
LAST="hda sweep -o, SIGTERM while computing"
"$HDA_BIN" -q sweep --param length --from 0.05 --to 0.4 --points 200 --modes 1,2,3 -o "$A/out.txt" \
    "$T/sweep.yaml" >/dev/null 2>&1 &
pid=$!
n=0
while [ -z "$(find "$A" -name '.hda-out.txt.*')" ] && [ $n -lt 100 ]; do
    sleep 0.1
    n=$((n + 1))
done
if [ $n -lt 100 ]; then ok "$LAST: the temporary file is there while computing"; else
    not_ok "$LAST: no temporary file within 10 s"
fi
kill -TERM $pid
wait $pid
STATUS=$?
if [ "$STATUS" -eq 143 ]; then ok "$LAST: exit 143 (SIGTERM)"; else not_ok "$LAST: exit $STATUS"; fi
unchanged "$A/out.txt" "$OLD_SUM"
no_temps "$A"

# ---- A plot set that fails halfway --------------------------------------------

# The files of the set in the order they are drawn (as hda plot lists
# them), with their sizes; the limit lets the first ones through and stops
# the first file larger than all before it.  With this config frf.svg is
# about 115 kB and each energy-modeR.svg about 140 kB.
cp configs/examples/table3-ISD112-structure-peak.yaml "$T/plot.yaml"
R=$T/plots-ref
expect_status 0 hda plot --dir "$R" --format both "$T/plot.yaml"
ORDER=$(sed "s|^$R/||; s|: .*||" "$OUT")
lim=0 stop= n=0
for f in $ORDER; do
    size=$(wc -c <"$R/$f")
    n=$((n + 1))
    if [ "$n" -ge 2 ] && [ "$size" -gt "$lim" ]; then
        stop=$f
        break
    fi
    [ $(((size / BLOCK + 1) * BLOCK)) -gt "$lim" ] && lim=$(((size / BLOCK + 1) * BLOCK))
done
if [ -n "$stop" ]; then
    ok "plot sizes allow a failure halfway: the files before $stop fit in $lim bytes"
    P=$T/plots
    mkdir -p "$P"
    echo "the user's" >"$P/mine.txt"
    echo "old frf" >"$P/frf.svg"
    FRF_SUM=$(sum "$P/frf.svg")
    limited "$lim" "$HDA_BIN" plot --dir "$P" --format both "$T/plot.yaml"
    if [ "$STATUS" -eq 3 ]; then ok "$LAST: exit 3"; else not_ok "$LAST: exit $STATUS, want 3"; fi
    expect_stderr_text "cannot write $P/$stop"
    expect_stdout_empty
    unchanged "$P/frf.svg" "$FRF_SUM"
    check "the user's file is still there" grep -q "the user's" "$P/mine.txt"
    check "nothing else in the plot directory" test "$(ls -A "$P" | tr '\n' ' ')" = "frf.svg mine.txt "
    no_temps "$P"
    # A directory hda made for the set goes again with it.
    limited "$lim" "$HDA_BIN" plot --dir "$T/new/plots" --format both "$T/plot.yaml"
    if [ "$STATUS" -eq 3 ]; then ok "$LAST: exit 3"; else not_ok "$LAST: exit $STATUS, want 3"; fi
    check "the directories made for the failed set are gone" test ! -e "$T/new"
    # analyze --plot (SVG and PNG): the report is not written either.
    limited "$lim" "$HDA_BIN" analyze -o "$A/out.txt" --plot "$P" "$T/plot.yaml"
    if [ "$STATUS" -eq 3 ]; then ok "$LAST: exit 3"; else not_ok "$LAST: exit $STATUS, want 3"; fi
    unchanged "$A/out.txt" "$OLD_SUM"
    unchanged "$P/frf.svg" "$FRF_SUM"
    no_temps "$P"
    no_temps "$A"
    # Killed by the signal instead: no temporary and no made directory.
    LAST="plot killed by SIGXFSZ halfway"
    (ulimit -f $((lim / BLOCK)) && exec "$HDA_BIN" plot --dir "$T/new2/plots" --format both "$T/plot.yaml") \
        >/dev/null 2>&1
    STATUS=$?
    if [ "$STATUS" -gt 128 ]; then ok "$LAST: killed (status $STATUS)"; else not_ok "$LAST: status $STATUS"; fi
    check "the directories made for the killed set are gone" test ! -e "$T/new2"
    # Complete, the set replaces the old files and keeps the user's.
    expect_status 0 hda plot --dir "$P" --format both "$T/plot.yaml"
    for f in $ORDER; do
        check "the complete set has $f as drawn" cmp -s "$P/$f" "$R/$f"
    done
    check "the user's file kept" grep -q "the user's" "$P/mine.txt"
    expect_stdout_text "$P/frf.svg: frf, 2 curves"
    no_temps "$P"
else
    not_ok "plot sizes: no file after the first is larger than those before it"
fi

# ---- Numbers that are not finite never reach a document ---------------------------

# The host refuses a plugin's NaN: exit 3, the number named, no document.
cat >"$T/nan.yaml" <<'EOF'
hda: 1
name: A report with a NaN
beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082, boundary: clamped-free}
mesh: {elements: 40}
analysis: {modes: 2}
patches:
  - method: test-nan-report
    span: [0.2, 0.4]
EOF
NAN="--plugin $TP/nan-report.so"
# shellcheck disable=SC2086 # two words on purpose
for json in "" --json; do
    expect_status 3 hda $NAN analyze $json "$T/nan.yaml"
    expect_stderr_text "hda: internal error: ratio is not finite"
    expect_stderr_lines 1
    expect_stdout_empty
    expect_status 3 hda $NAN analyze $json -o "$A/out.txt" "$T/nan.yaml"
    unchanged "$A/out.txt" "$OLD_SUM"
    no_temps "$A"
done

# A material whose loss factor is 1e308 gives an MSE loss factor of inf:
# whatever the checks on inputs make of it (exit 2 at the input, or the
# writer's exit 3 naming the number), no document holds inf or nan.
sed 's/material: Al-6082/material: {youngs_modulus: 70 GPa, density: 2700, loss_factor: 1e308}/' \
    "$C/plot-bare.yaml" >"$T/huge.yaml"
for args in "analyze" "analyze --json" "modes --json" "frf --csv --points 5" "sweep --param length --values 0.1"; do
    # shellcheck disable=SC2086 # the words of args on purpose
    run hda $args "$T/huge.yaml"
    case $STATUS in
    2) ok "$LAST: refused at the input (exit 2)" ;;
    3) if grep -q -e 'internal error: .* is not finite' -e 'not finite' "$ERR"; then
        ok "$LAST: exit 3, said in words"
    else
        not_ok "$LAST: exit 3 without a reason"
        show stderr "$ERR"
    fi ;;
    0) if grep -q -i -E '(^|[^a-z])(inf|nan)([^a-z]|$)' "$OUT"; then
        not_ok "$LAST: exit 0 with a non-finite number"
        show stdout "$OUT"
    else ok "$LAST: exit 0, every number finite"; fi ;;
    *) not_ok "$LAST: exit $STATUS"
       show stderr "$ERR" ;;
    esac
    if [ "$STATUS" -ne 0 ]; then expect_stdout_empty; fi
done
run hda analyze --json "$T/huge.yaml"
if [ "$STATUS" -eq 3 ]; then expect_stderr_text "hda: internal error: mse is not finite"; fi

# ---- GNU option order and -- -------------------------------------------------------

# same_output NAME "ARGS A" "ARGS B": both command lines succeed with equal
# output (the words split on spaces; the paths here hold none).
G=$T/gnu
mkdir -p "$G"
same_output() {
    # shellcheck disable=SC2086 # the words of each line on purpose
    "$HDA_BIN" $2 >"$G/a" 2>&1
    first=$?
    # shellcheck disable=SC2086
    "$HDA_BIN" $3 >"$G/b" 2>&1
    second=$?
    if [ "$first" -eq "$second" ] && [ "$first" -le 1 ] && cmp -s "$G/a" "$G/b" && [ -s "$G/a" ]; then
        ok "$1: 'hda $2' = 'hda $3'"
    else
        not_ok "$1: 'hda $2' (exit $first) and 'hda $3' (exit $second) differ"
        show first "$G/a"
        show second "$G/b"
    fi
}
same_output "options after the file" "analyze $T/in.yaml --modes 2 --json" \
    "analyze --json --modes 2 $T/in.yaml"
same_output "options after the file" "modes $T/in.yaml --peaks energy --modes 2" \
    "modes --peaks energy --modes 2 $T/in.yaml"
same_output "--band after the file" "frf $T/in.yaml --band 10:100 --points 7 --csv" \
    "frf --band 10:100 --points 7 --csv $T/in.yaml"
same_output "--band between options" "frf --points 7 $T/in.yaml --band 10:100 --csv" \
    "frf --band 10:100 --points 7 --csv $T/in.yaml"
same_output "options after the file" "verify $T/in.yaml --json" "verify --json $T/in.yaml"
same_output "options after the file" "recommend $T/in.yaml -q --json" "recommend --json $T/in.yaml"
same_output "options after the file" \
    "sweep $T/sweep.yaml --param length --values 0.1,0.2 --modes 2 --csv" \
    "sweep --param length --values 0.1,0.2 --modes 2 --csv $T/sweep.yaml"
same_output "options after the file" "plot $T/in.yaml --json --only layout --dir $G/p" \
    "plot --json --only layout --dir $G/p $T/in.yaml"
same_output "options in any order" "rules --json --rulebook paper-2020" "rules --rulebook paper-2020 --json"
same_output "global options after the command" "plugins --json --plugin $TP/good.so" \
    "--plugin $TP/good.so plugins --json"
expect_status 0 hda design "$T/design.yaml" --json -o "$G/layout.yaml"
check "design FILE --json -o LAYOUT wrote the layout" grep -q '^patches:' "$G/layout.yaml"
expect_stdout_text '"layout": ['
# `--` ends the options: a file whose name starts with '-'.
cp "$T/in.yaml" "$G/-x.yaml"
(cd "$G" && HDA_DATADIR=$DATADIR_ABS "$HDA_ABS" modes -- -x.yaml >"$OUT" 2>"$ERR")
STATUS=$?
LAST="hda modes -- -x.yaml"
if [ "$STATUS" -eq 0 ] && grep -q '^Plot test, two CLD patches' "$OUT"; then ok "$LAST: read the file"; else
    not_ok "$LAST: exit $STATUS"
    show stderr "$ERR"
fi
(cd "$G" && HDA_DATADIR=$DATADIR_ABS "$HDA_ABS" modes -x.yaml >"$OUT" 2>"$ERR")
STATUS=$?
LAST="hda modes -x.yaml"
if [ "$STATUS" -eq 2 ] && grep -q "unknown option '-x'" "$ERR"; then ok "$LAST: an option, exit 2"; else
    not_ok "$LAST: exit $STATUS"
    show stderr "$ERR"
fi
expect_status 2 hda analyze -- --json
expect_stderr_text "cannot open '--json'"
expect_status 2 hda analyze "$T/in.yaml" -- --modes
expect_stderr_text "expected one config file"
expect_status 2 hda analyze -o
expect_stderr_text "missing argument to option '-o'"
expect_status 2 hda analyze "$T/in.yaml" --modes
expect_stderr_text "missing argument to option '--modes'"
# An option's argument is never taken for an option: -o --json writes the
# file '--json' and leaves the config alone (global options used to be
# picked out of the whole line, so that -o took the config).
(cd "$G" && HDA_DATADIR=$DATADIR_ABS "$HDA_ABS" analyze -o --json "$T/in.yaml" >"$OUT" 2>"$ERR")
STATUS=$?
LAST="hda analyze -o --json in.yaml"
if [ "$STATUS" -eq 0 ] && grep -q '^Plot test, two CLD patches' "$G/--json"; then
    ok "$LAST: wrote the file --json"
else
    not_ok "$LAST: exit $STATUS"
    show stderr "$ERR"
fi
unchanged "$T/in.yaml" "$IN_SUM"
expect_status 0 hda analyze --plugin-dir "$T" "$T/in.yaml" -v
expect_stderr "plugin test-good 1.2.3 from $T/good.so"

done_testing
