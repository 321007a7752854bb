#!/bin/sh
# hda design -j N: the text report, the --json document, the -o layout,
# standard error and the exit status are the same bytes for -j 1, 2 and 4
# (and the default), and with the band solver's portable loops
# (HDA_NO_AVX), on every distinct shipped example, a clamped-clamped
# and a free-free beam and a design whose cld checks warn from the workers;
# bad -j values are usage errors.
. "$(dirname "$0")/lib.sh"

C=tests/cli/configs

# The shipped examples, one per distinct design: configs that differ only in
# name: and patches: (which design leaves out) design the same beam.
distinct_examples() {
    python3 - configs/examples/*.yaml <<'PY'
import json, sys, yaml
seen = set()
for f in sys.argv[1:]:
    d = yaml.safe_load(open(f))
    d.pop("name", None)
    d.pop("patches", None)
    key = json.dumps(d, sort_keys=True)
    if key not in seen:
        seen.add(key)
        print(f)
PY
}

CONFIGS="$(distinct_examples) $C/anybeam-cc-steel.yaml $C/anybeam-free-free.yaml \
$C/anybeam-unstable-alone.yaml"
# The sanitizer build is several times slower: one config, with cld and
# piezo-ad candidates and warnings from the workers.
case $BUILD in
*asan*) CONFIGS="$C/anybeam-unstable-alone.yaml" ;;
esac

# design_as TAG OPTS... CONFIG: the --json -o run into
# $T_TMP/TAG.{json,jerr,jrc,yaml}, its time dropped; with TEXT=1 also the
# text run into TAG.{txt,err,rc}.
design_as() {
    tag=$1
    shift
    rm -f "$T_TMP/$tag".*
    if [ "${TEXT:-0}" = 1 ]; then
        "$HDA_BIN" design "$@" >"$T_TMP/$tag.raw" 2>"$T_TMP/$tag.err"
        echo $? >"$T_TMP/$tag.rc"
        sed 's/^\([0-9]* candidate models evaluated in\) [0-9]* ms$/\1 (time) ms/' \
            "$T_TMP/$tag.raw" >"$T_TMP/$tag.txt"
    fi
    "$HDA_BIN" design --json -o "$T_TMP/$tag.yaml" "$@" >"$T_TMP/$tag.jraw" 2>"$T_TMP/$tag.jerr"
    echo $? >"$T_TMP/$tag.jrc"
    sed 's/"seconds": [0-9.e+-]*/"seconds": (time)/' "$T_TMP/$tag.jraw" >"$T_TMP/$tag.json"
}

# same TAG REF CONFIG: every output of run TAG is byte for byte REF's.
same() {
    for ext in txt err rc json jerr jrc yaml; do
        if [ ! -e "$T_TMP/$1.$ext" ]; then
            continue # not run as text, or no layout written (a refused config)
        fi
        if cmp -s "$T_TMP/$1.$ext" "$T_TMP/$2.$ext"; then
            ok "$3: $1 $ext is $2's"
        else
            not_ok "$3: $1 $ext differs from $2's"
            diff "$T_TMP/$2.$ext" "$T_TMP/$1.$ext" | head -20 | sed 's/^/#   /'
        fi
    done
}

# JSON and layout at -j 1, 2 (the machine's cores in CI) and 4 (more
# threads than cores); the text report too for the beams and the paper
# cantilever; the first config also with the default and with three.
# -jN, --jobs=N and an option after the file: GNU style.  A config whose
# -j 1 design is one already compared adds nothing and is not run again.
n=0
: >"$T_TMP/seen"
for cfg in $CONFIGS; do
    case $cfg in
    *paper-cantilever* | *anybeam*) text=1 ;;
    *) text=0 ;;
    esac
    TEXT=$text design_as j1 -j 1 "$cfg"
    sum=$(cat "$T_TMP/j1.json" "$T_TMP/j1.jrc" | cksum)
    earlier=$(grep -F "$sum " "$T_TMP/seen" | head -1 | cut -d' ' -f3-)
    if [ -n "$earlier" ]; then
        ok "$cfg: its -j 1 design is that of $earlier, compared there"
        continue
    fi
    echo "$sum $cfg" >>"$T_TMP/seen"
    TEXT=$text design_as j2 -j2 "$cfg"
    design_as j4 "$cfg" --jobs=4
    same j2 j1 "$cfg"
    same j4 j1 "$cfg"
    # The portable band loops give the AVX kernels' bits (HDA_NO_AVX).
    HDA_NO_AVX=1 design_as noavx -j2 "$cfg"
    same noavx j1 "$cfg"
    if [ $n -eq 0 ]; then
        design_as jdefault "$cfg"
        same jdefault j1 "$cfg"
        design_as jspaced --jobs 3 "$cfg"
        same jspaced j1 "$cfg"
    fi
    case $cfg in
    *unstable-alone*)
        # the cld checks warn from the workers: the lines are there, in order
        check "$cfg: warnings from the candidates' checks reach stderr" \
            grep -q "cld patch at x/L .* shear-lag length" "$T_TMP/j2.err" ;;
    esac
    n=$((n + 1))
done
# The designs actually produced layouts (not only matching refusals).
check "the last config designed a layout" test -s "$T_TMP/j1.yaml"

# ---- SIGTERM while the workers compute: killed, nothing left behind ---------------
K=$T_TMP/killed
mkdir -p "$K"
LAST="hda design -j 4 -o, SIGTERM while evaluating candidates"
# A finer mesh than the example's, so that the design lasts well past the
# kill (the example itself is done in a quarter of a second).
sed 's/^  elements: 120$/  elements: 800/' configs/examples/paper-cantilever.yaml >"$T_TMP/fine.yaml"
check "the fine-mesh copy of the example has 800 elements" grep -q "elements: 800" "$T_TMP/fine.yaml"
"$HDA_BIN" -q design -j 4 -o "$K/layout.yaml" "$T_TMP/fine.yaml" >/dev/null 2>&1 &
pid=$!
n=0
while [ -z "$(find "$K" -name '.hda-layout.yaml.*')" ] && [ $n -lt 100 ]; do
    sleep 0.1
    n=$((n + 1))
done
sleep 0.3 # past the bare beam's modes, into the first target's candidates
kill -TERM $pid
wait $pid
STATUS=$?
if [ "$STATUS" -eq 143 ]; then ok "$LAST: exit 143 (SIGTERM)"; else not_ok "$LAST: exit $STATUS"; fi
check "$LAST: no layout and no temporary file" test -z "$(ls -A "$K")"

# ---- bad -j values: usage errors ---------------------------------------------------
EX=configs/examples/paper-cantilever.yaml
for v in 0 -1 257 x 2.5 "" 1e2; do
    expect_status 2 hda design -j "$v" $EX
    expect_stderr_text "hda design: -j/--jobs expects a whole number from 1 to 256, got '$v'"
    expect_stdout_empty
done
expect_status 2 hda design --jobs=0 $EX
expect_stderr_text "hda design: -j/--jobs expects a whole number from 1 to 256, got '0'"
expect_status 2 hda design -j999999999999999999999 $EX
expect_stderr_text "expects a whole number from 1 to 256, got '999999999999999999999'"
expect_status 2 hda design $EX -j
expect_stderr_text "hda design: missing argument to option '-j'"
expect_stderr_text "Usage: hda design"
expect_status 2 hda design $EX --jobs
expect_stderr_text "hda design: missing argument to option '--jobs'"
# -j takes the next word: a file there is not a number
expect_status 2 hda design -j $EX
expect_stderr_text "got '$EX'"
# only design evaluates candidates: verify and the rest refuse -j
expect_status 2 hda verify -j 2 $EX
expect_stderr_text "hda verify: unknown option '-j'"
expect_status 0 hda design --help
expect_stdout_text "-j N, --jobs N"

done_testing
