#!/bin/sh
# Runs every CUnit suite and CLI test of one build tree and prints the total
# as "N passed, N failed"; exits 1 when any check failed or any suite crashed.
# Usage: sh tests/run.sh BUILD   (HDA_VALGRIND=1 runs the suites under valgrind)

cd "$(dirname "$0")/.." || exit 1
BUILD=${1:-build}
HDA_BUILD=$BUILD
HDA_DATADIR=$BUILD/share/hda
export BUILD HDA_BUILD HDA_DATADIR
# The tests choose their own plugins; a user's search path must not leak in.
unset HDA_PLUGIN_PATH

tmp=$(mktemp -d "${TMPDIR:-/tmp}/hda-run.XXXXXX") || exit 1
trap 'rm -rf "$tmp"' EXIT
# Interrupted, the run stops: its counts would be meaningless without $tmp.
trap 'exit 130' INT TERM

VALGRIND=
if [ "${HDA_VALGRIND:-0}" = 1 ]; then
    VALGRIND="valgrind --error-exitcode=9 --leak-check=full --errors-for-leak-kinds=definite --suppressions=tests/valgrind.supp -q"
fi
# A hung suite must fail the run rather than eat CI's whole time budget.
TIMEOUT=
if command -v timeout >/dev/null 2>&1; then
    TIMEOUT="timeout ${HDA_TEST_TIMEOUT:-1200}"
fi

passed=0
failed=0

# Counts one CUnit suite from the "tests" row of its Run Summary
# (Type Total Ran Passed Failed Inactive).  A suite that exits nonzero with
# no failed test (a crash, a sanitizer or valgrind report) counts as one
# failure; so does one whose summary is missing.
count_suite() {
    name=$1 rc=$2 out=$3
    row=$(awk '$1 == "tests" && NF >= 6 { p = $4; f = $5 } END { if (p != "") print p, f }' "$out")
    if [ -z "$row" ]; then
        echo "not ok - $name: no CUnit summary (exit status $rc)"
        failed=$((failed + 1))
        return
    fi
    # shellcheck disable=SC2086 # two numbers, split on purpose
    set -- $row
    passed=$((passed + $1))
    failed=$((failed + $2))
    if [ "$rc" -ne 0 ] && [ "$2" -eq 0 ]; then
        echo "not ok - $name: exit status $rc with every test passed (crash, sanitizer or valgrind report)"
        failed=$((failed + 1))
    fi
}

for t in "$BUILD"/tests/test_*; do
    if ! { [ -f "$t" ] && [ -x "$t" ]; }; then
        continue
    fi
    name=$(basename "$t")
    echo "== $name"
    # shellcheck disable=SC2086 # the prefixes are command words
    $TIMEOUT $VALGRIND "$t" >"$tmp/out" 2>&1
    rc=$?
    cat "$tmp/out"
    count_suite "$name" "$rc" "$tmp/out"
done

# Counts one CLI script (and the bad-input catalogue, one check per case)
# from its "ok - " and "not ok - " lines; a nonzero exit without any
# "not ok" line counts as one failure.
for s in tests/cli/*.sh tests/bad-inputs/bad-inputs.sh; do
    [ -f "$s" ] || continue
    [ "$(basename "$s")" = lib.sh ] && continue
    name=$(basename "$s")
    echo "== $name"
    $TIMEOUT sh "$s" >"$tmp/out" 2>&1
    rc=$?
    cat "$tmp/out"
    ok=$(grep -c '^ok - ' "$tmp/out")
    bad=$(grep -c '^not ok - ' "$tmp/out")
    passed=$((passed + ok))
    failed=$((failed + bad))
    if [ "$rc" -ne 0 ] && [ "$bad" -eq 0 ]; then
        echo "not ok - $name: exit status $rc without a failed check"
        failed=$((failed + 1))
    fi
done

echo
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
