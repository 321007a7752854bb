#!/bin/sh
# The Python package (python/, installed into $BUILD/venv by make python-venv)
# against the hda command: pytest python/tests, one "ok"/"not ok" line per test.
. "$(dirname "$0")/lib.sh"
VENV=$BUILD/venv
if [ ! -x "$VENV/bin/python" ]; then
    not_ok "no venv at $VENV: run make python-venv (make check does)"
    done_testing
fi
# Under the sanitizers libhda needs their runtimes loaded first; Python's own
# allocations are not libhda's leaks.
PRELOAD=
for rt in libasan libubsan; do
    so=$(ldd "$BUILD/lib/libhda.so" | awk -v rt="$rt" 'index($1, rt) == 1 { print $3 }')
    [ -n "$so" ] && PRELOAD="$PRELOAD${PRELOAD:+:}$so"
done
env ${PRELOAD:+LD_PRELOAD=$PRELOAD ASAN_OPTIONS=detect_leaks=0} HDA_LIBRARY="$BUILD/lib/libhda.so" \
    BUILD="$BUILD" "$VENV/bin/python" -m pytest -p no:cacheprovider -v -rA python/tests \
    >"$T_TMP/pytest" 2>&1
rc=$?
# "python/tests/test_hda.py::test_x PASSED [ 10%]" -> ok/not ok.
awk '/::.* (PASSED|FAILED|ERROR|SKIPPED)/ {
        v = ($2 == "PASSED" || $2 == "SKIPPED") ? "ok" : "not ok"; print v " - pytest " $1 " " $2 }' \
    "$T_TMP/pytest" | sort -u >"$T_TMP/verdicts"
cat "$T_TMP/verdicts"
T_FAILED=$(grep -c '^not ok' "$T_TMP/verdicts")
if [ "$rc" -ne 0 ] || [ "$T_FAILED" -ne 0 ] || ! grep -q '^ok' "$T_TMP/verdicts"; then
    not_ok "pytest python/tests: exit $rc"
    sed -n '/= FAILURES =/,$p' "$T_TMP/pytest" | head -80 | sed 's/^/#   /'
fi
done_testing
