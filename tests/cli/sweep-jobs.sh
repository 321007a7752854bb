#!/bin/sh
# hda sweep -j N: the CSV, the --json document, standard error (notes and
# the points' warnings, in point order) and the exit status are the same
# bytes for -j 1, 2 and 4 and the default, on shipped examples and on
# sweeps with empty points and a failing point; bad -j values are usage
# errors.
. "$(dirname "$0")/lib.sh"

C=tests/cli/configs
EX=configs/examples

# sweep_as TAG ARGS...: the run's stdout, stderr and status into
# $T_TMP/TAG.{out,err,rc}.
sweep_as() {
    tag=$1
    shift
    "$HDA_BIN" sweep "$@" >"$T_TMP/$tag.out" 2>"$T_TMP/$tag.err"
    echo $? >"$T_TMP/$tag.rc"
}

# same TAG REF WHAT: every output of TAG is byte for byte REF's.
same() {
    for ext in out err rc; do
        if cmp -s "$T_TMP/$1.$ext" "$T_TMP/$2.$ext"; then
            ok "$3: $1 $ext is $2's"
        else
            not_ok "$3: $1 $ext differs from $2's"
            diff "$T_TMP/$2.$ext" "$T_TMP/$1.$ext" | head -20 | sed 's/^/#   /'
        fi
    done
}

# Each case: the sweep's arguments; the first on the paper cantilever (a
# beam without patches: --param set needs none).
n=0
while IFS='|' read -r what args; do
    [ -z "$what" ] && continue
    # shellcheck disable=SC2086
    sweep_as j1 -j 1 $args
    # shellcheck disable=SC2086
    sweep_as j2 -j2 $args
    # shellcheck disable=SC2086
    sweep_as j4 --jobs=4 $args
    same j2 j1 "$what"
    same j4 j1 "$what"
    if [ $n -eq 0 ]; then
        # shellcheck disable=SC2086
        sweep_as jdefault $args
        same jdefault j1 "$what (default -j)"
    fi
    cp "$T_TMP/j1.out" "$T_TMP/case$n.out"
    cp "$T_TMP/j1.err" "$T_TMP/case$n.err"
    cp "$T_TMP/j1.rc" "$T_TMP/case$n.rc"
    n=$((n + 1))
done <<EOF
paper cantilever, beam thickness, 20 points|--json --param set --key beam.thickness --from 1.5mm --to 2.5mm --points 20 $EX/paper-cantilever.yaml
cld length, CSV|--csv --param length --from 0.1 --to 0.6 --points 7 --modes 1-3 $C/sweep-cld.yaml
cld core thickness|--json --param thickness --values 0.05mm,0.1mm,0.2mm,0.4mm,0.8mm $C/sweep-cld.yaml
piezo-ad gain with unstable points (notes)|--param set --key patches[0].controller.gain --values 1,60,3,80,5 $C/sweep-ad.yaml
piezo-ad length, warnings shown (-v)|-v --param length --values 0.1,0.4,0.2,0.5,0.3 $C/sweep-ad.yaml
EOF

# The cases did what they claim: 20 points, notes where a loop is
# unstable, warnings in the -v run, each one's notes in point order.
check "paper cantilever: 20 points" \
    test "$(grep -o '"value"' "$T_TMP/case0.out" | wc -l)" -eq 20
check "paper cantilever: exit 0, stderr empty" test "$(cat "$T_TMP/case0.rc")" = 0 -a ! -s "$T_TMP/case0.err"
check "piezo-ad gain: notes for gains 60 and 80, in that order" \
    sh -c "grep -o 'controller.gain [0-9]*' '$T_TMP/case3.err' | uniq | tr '\n' ' ' | grep -qx 'controller.gain 60 controller.gain 80 '"
check "piezo-ad length -v: the points' warnings reach stderr" grep -q "warning: .*piezo-ad span" "$T_TMP/case4.err"

# A failing point (an unknown core at the second value): the first point's
# notes and the error, the same for every -j.
sweep_as f1 -j 1 --param core --values ISD112,no-such-core,C-1002-01 --modes 2 $C/sweep-cld.yaml
sweep_as f2 -j 2 --param core --values ISD112,no-such-core,C-1002-01 --modes 2 $C/sweep-cld.yaml
same f2 f1 "a failing point"
check "a failing point: exit 2" test "$(cat "$T_TMP/f1.rc")" = 2
check "a failing point: the error names the value" grep -q "unknown material 'no-such-core'" "$T_TMP/f1.err"

# ---- bad -j values: usage errors ---------------------------------------------------
for v in 0 -1 257 x 2.5 ""; do
    expect_status 2 hda sweep -j "$v" --param length --values 0.1 $C/sweep-cld.yaml
    expect_stderr_text "hda sweep: -j/--jobs expects a whole number from 1 to 256, got '$v'"
    expect_stdout_empty
done

done_testing
