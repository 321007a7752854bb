#!/bin/sh
# The progress bar of long commands (design, verify, analyze, sweep, plot): drawn on a
# terminal's stderr from the first step to the last, off the line before any
# message and before the result, never with -q or when stderr is no terminal.
. "$(dirname "$0")/lib.sh"

EX=configs/examples/paper-cantilever.yaml
C=tests/cli/configs

if ! command -v script >/dev/null 2>&1; then
    ok "# SKIP progress bars under a pseudo-terminal: no script(1) (bsdutils)"
    done_testing
fi

# on_tty CMD: runs hda CMD under a pseudo-terminal; the transcript (stdout
# and stderr together, with their carriage returns) goes to $OUT.
on_tty() {
    LAST="hda $* (on a terminal)"
    script -qec "$HDA_BIN $*" /dev/null >"$OUT" 2>"$ERR" </dev/null
    STATUS=$?
}
# The transcript's lines, split at carriage returns as a terminal draws them.
frames() { tr '\r' '\n' <"$OUT"; }

on_tty design $EX
check "$LAST: exit 0" test "$STATUS" -eq 0
check "$LAST: the bar starts at 0 of 10 steps (3 targets x 3 methods + the layout)" \
    sh -c "tr '\r' '\n' <'$OUT' | grep -q '^hda design \[ *\] 0/10'"
check "$LAST: the bar ends full at 10/10" \
    sh -c "tr '\r' '\n' <'$OUT' | grep -q '^hda design \[#\{30\}\] 10/10'"
# The bar is blanked before the result: the report's first line starts a
# line of its own, not glued behind a bar.
check "$LAST: the result starts on a clean line" \
    sh -c "tr '\r' '\n' <'$OUT' | grep -q '^Design Paper example cantilever: '"
check "$LAST: no bar text is left in front of the result" \
    sh -c "! tr '\r' '\n' <'$OUT' | grep -q '\] [0-9]*/[0-9]*.*Design Paper'"

# Warnings printed while the bar is up (each point's, with -v) start lines
# of their own: the bar is taken off first.
on_tty -v sweep --csv --param length --values 0.2,0.4 --modes 1 -o "$T_TMP/s.csv" $C/sweep-ad.yaml
check "$LAST: exit 0" test "$STATUS" -eq 0
check "$LAST: the points' warnings are there" grep -q 'warning: .*piezo-ad span is' "$OUT"
check "$LAST: each warning starts a line" \
    sh -c "! tr '\r' '\n' <'$OUT' | grep 'warning:' | grep -v '^hda: warning:'"
check "$LAST: the bar reaches 2/2" \
    sh -c "tr '\r' '\n' <'$OUT' | grep -q '^hda sweep: length \[#\{30\}\] 2/2'"

on_tty analyze $EX
check "$LAST: exit 0" test "$STATUS" -eq 0
check "$LAST: a bar over the half-power bands of 4 modes" \
    sh -c "tr '\r' '\n' <'$OUT' | grep -q '^hda analyze: half-power bands \[#\{30\}\] 4/4'"

# plot: one step per model it computes (the bare beam, each patch alone,
# all patches; each mode's energies) and the layout drawing: 1 + 3 + 1 + 4 + 1
# for the designed cantilever.
expect_status 0 hda design -o "$T_TMP/pc.yaml" $EX
on_tty plot --dir "$T_TMP/plots" "$T_TMP/pc.yaml"
check "$LAST: exit 0" test "$STATUS" -eq 0
check "$LAST: the bar starts at 0/10" \
    sh -c "tr '\r' '\n' <'$OUT' | grep -q '^hda plot \[ *\] 0/10'"
check "$LAST: the bar ends full at 10/10" \
    sh -c "tr '\r' '\n' <'$OUT' | grep -q '^hda plot \[#\{30\}\] 10/10'"
check "$LAST: the file list starts on a clean line" \
    sh -c "tr '\r' '\n' <'$OUT' | grep -q '^$T_TMP/plots/frf.svg: frf, 5 curves'"
check "$LAST: every file is there" test -s "$T_TMP/plots/layout.svg"

# verify: each patch's check, each patch alone, then the targets and rules.
on_tty verify "$T_TMP/pc.yaml"
check "$LAST: exit 0" test "$STATUS" -eq 0
check "$LAST: the bar runs from 0/7 to 7/7 (3 checks, 3 patches alone, the rules)" \
    sh -c "tr '\r' '\n' <'$OUT' | grep -q '^hda verify \[ *\] 0/7' &&
           tr '\r' '\n' <'$OUT' | grep -q '^hda verify \[#\{30\}\] 7/7'"
# design verifies its own layout under its own bar: no verify bar shows.
on_tty design $EX
check "$LAST: no verify bar inside design" sh -c "! grep -q 'hda verify' '$OUT'"

on_tty -q design $EX
check "$LAST: -q: no bar" sh -c "! grep -q 'hda design \[' '$OUT'"

# Without a terminal there is no bar, only the result.
expect_status 0 hda design $EX
expect_stderr_empty
expect_status 0 hda analyze $EX
expect_stderr_empty

done_testing
