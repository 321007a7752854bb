# Helpers of the CLI tests, sourced by each tests/cli/*.sh: run hda, check its
# exit status and output, print "ok - ..."/"not ok - ..." per check.
# Call done_testing last; it exits nonzero when a check failed.

: "${BUILD:=build}"
HDA_BIN=$BUILD/bin/hda
unset HDA_PLUGIN_PATH

T_FAILED=0
T_TMP=$(mktemp -d "${TMPDIR:-/tmp}/hda-cli.XXXXXX") || exit 1
trap 'rm -rf "$T_TMP"' EXIT
OUT=$T_TMP/stdout
ERR=$T_TMP/stderr
STATUS=
LAST=

# Under HDA_VALGRIND=1 the command runs under valgrind too; its exit status 9
# then fails whichever expect_status is checked.
HDA_RUN=
if [ "${HDA_VALGRIND:-0}" = 1 ]; then
    HDA_RUN="valgrind --error-exitcode=9 --leak-check=full --errors-for-leak-kinds=definite --suppressions=tests/valgrind.supp -q"
fi

# The hda command of the build tree under test.
hda() { $HDA_RUN "$HDA_BIN" "$@"; }

ok() { echo "ok - $*"; }
not_ok() {
    echo "not ok - $*"
    T_FAILED=$((T_FAILED + 1))
}

# Prints a file's lines as "#   ..." diagnostics.
show() {
    echo "#   $1:"
    sed 's/^/#     /' "$2"
}

# run CMD...: runs CMD, keeping stdout in $OUT, stderr in $ERR, status in $STATUS.
run() {
    LAST="$*"
    "$@" >"$OUT" 2>"$ERR"
    STATUS=$?
}

# expect_status CODE CMD...: runs CMD and checks its exit status.
expect_status() {
    want=$1
    shift
    run "$@"
    if [ "$STATUS" -eq "$want" ]; then
        ok "$LAST: exit $want"
    else
        not_ok "$LAST: exit $STATUS, want $want"
        show stdout "$OUT"
        show stderr "$ERR"
    fi
}

# expect_stdout PATTERN / expect_stderr PATTERN: the last command's output
# has a line matching the extended regular expression PATTERN.
expect_stdout() {
    if grep -E -q -- "$1" "$OUT"; then ok "$LAST: stdout has /$1/"; else
        not_ok "$LAST: stdout lacks /$1/"
        show stdout "$OUT"
    fi
}
expect_stderr() {
    if grep -E -q -- "$1" "$ERR"; then ok "$LAST: stderr has /$1/"; else
        not_ok "$LAST: stderr lacks /$1/"
        show stderr "$ERR"
    fi
}

# expect_stdout_text TEXT / expect_stderr_text TEXT: fixed-string versions,
# for paths and JSON.
expect_stdout_text() {
    if grep -F -q -- "$1" "$OUT"; then ok "$LAST: stdout has '$1'"; else
        not_ok "$LAST: stdout lacks '$1'"
        show stdout "$OUT"
    fi
}
expect_stderr_text() {
    if grep -F -q -- "$1" "$ERR"; then ok "$LAST: stderr has '$1'"; else
        not_ok "$LAST: stderr lacks '$1'"
        show stderr "$ERR"
    fi
}

# expect_no_stdout PATTERN: no line of stdout matches PATTERN.
expect_no_stdout() {
    if grep -E -q -- "$1" "$OUT"; then
        not_ok "$LAST: stdout has /$1/"
        show stdout "$OUT"
    else ok "$LAST: stdout has no /$1/"; fi
}

# expect_stdout_count N PATTERN: exactly N lines of stdout match PATTERN.
expect_stdout_count() {
    n=$(grep -E -c -- "$2" "$OUT")
    if [ "$n" -eq "$1" ]; then ok "$LAST: $1 stdout line(s) match /$2/"; else
        not_ok "$LAST: $n stdout line(s) match /$2/, want $1"
        show stdout "$OUT"
    fi
}

# expect_stderr_lines N / expect_stdout_empty / expect_stderr_empty.
expect_stderr_lines() {
    n=$(wc -l <"$ERR" | tr -d ' ')
    if [ "$n" -eq "$1" ]; then ok "$LAST: $1 line(s) on stderr"; else
        not_ok "$LAST: $n line(s) on stderr, want $1"
        show stderr "$ERR"
    fi
}
expect_stderr_empty() { expect_stderr_lines 0; }
expect_stdout_empty() {
    if [ -s "$OUT" ]; then
        not_ok "$LAST: stdout not empty"
        show stdout "$OUT"
    else ok "$LAST: stdout empty"; fi
}

# check NAME CMD...: one named check that passes when CMD succeeds.
check() {
    name=$1
    shift
    if "$@" >"$T_TMP/check" 2>&1; then ok "$name"; else
        not_ok "$name"
        show output "$T_TMP/check"
    fi
}

done_testing() {
    [ "$T_FAILED" -eq 0 ]
    exit $?
}

# A missing binary fails every check anyway; say why once, up front.
if [ ! -x "$HDA_BIN" ]; then
    not_ok "$HDA_BIN is built"
fi
