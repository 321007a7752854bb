#!/bin/sh
# CLI tests of `hda plugins`: the listing, its JSON, usage errors, the search
# path, and every way the loader refuses a plugin (exit 4, one line naming it).
. "$(dirname "$0")/lib.sh"

TP=$BUILD/tests/plugins
SHIPPED=$BUILD/lib/hda/plugins

# Fresh directories with exactly the plugins each check needs.
fresh_dir() {
    rm -rf "$1"
    mkdir -p "$1"
}
GOOD=$BUILD/tests/plugins-good
fresh_dir "$GOOD"
cp "$TP/good.so" "$GOOD/"

# ---- Listing ----------------------------------------------------------------
expect_status 0 hda --plugin-dir "$GOOD" plugins
expect_stdout '^NAME +VERSION +ABI +FILE$'
expect_stdout_count 1 '^test-good +1\.2\.3 +1 +.*/plugins-good/good\.so$'
expect_stderr_empty

expect_status 0 hda --plugin-dir "$GOOD" plugins --json
expect_stdout_text '{"name": "test-good", "version": "1.2.3", "abi": 1, "file": "'"$GOOD"'/good.so", "summary": "A valid minimal method for the loader tests"}'
if command -v python3 >/dev/null 2>&1; then
    check "hda plugins --json is valid JSON with a plugins array" \
        python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); assert isinstance(d["plugins"], list)' "$OUT"
fi
expect_status 0 hda --json --plugin-dir "$GOOD" plugins
expect_stdout_text '"name": "test-good"'

expect_status 0 hda --plugin "$TP/good.so" plugins
expect_stdout_count 1 "^test-good .* $TP/good\\.so\$"

expect_status 0 hda --plugin-dir "$GOOD" plugins -o "$T_TMP/list"
expect_stdout_empty
check "hda plugins -o FILE writes the table to FILE" grep -q '^test-good ' "$T_TMP/list"

# The shipped plugins of the build tree, each listed once under its name.
expect_status 0 hda plugins
for so in "$SHIPPED"/*.so; do
    [ -f "$so" ] || continue
    expect_stdout_count 1 "/lib/hda/plugins/$(basename "$so")\$"
done
for name in cld piezo-ad; do
    [ -f "$SHIPPED/$name.so" ] && expect_stdout_count 1 "^$name "
done

# ---- Usage ----------------------------------------------------------------
expect_status 0 hda plugins --help
expect_stdout '^Usage: hda .*plugins'
expect_stderr_empty
expect_status 2 hda --plugin-dir "$GOOD" plugins --bogus
expect_stderr "unknown option '--bogus'"
expect_stderr '^Usage: '
expect_stdout_empty
expect_status 2 hda --plugin-dir "$GOOD" plugins extra
expect_stderr 'unexpected argument extra'

# ---- Search path ----------------------------------------------------------
# A missing directory in HDA_PLUGIN_PATH is skipped silently, and a file
# name seen in an earlier directory shadows a later one.
SHADOW=$BUILD/tests/plugins-shadow
fresh_dir "$SHADOW"
cp "$TP/dup-a.so" "$SHADOW/good.so"
HDA_PLUGIN_PATH="$BUILD/tests/no-such-dir:$GOOD:$SHADOW"
export HDA_PLUGIN_PATH
expect_status 0 hda plugins
expect_stdout_count 1 '^test-good '
expect_no_stdout '^test-dup '
expect_stderr_empty
HDA_PLUGIN_PATH="$SHADOW:$GOOD"
expect_status 0 hda plugins
expect_stdout_count 1 '^test-dup '
expect_no_stdout '^test-good '
unset HDA_PLUGIN_PATH

# An explicit --plugin-dir must exist.
expect_status 4 hda --plugin-dir "$BUILD/tests/no-such-dir" plugins
expect_stderr_lines 1
expect_stderr_text "$BUILD/tests/no-such-dir does not exist"
expect_status 4 hda --plugin-dir "$TP/good.so" plugins
expect_stderr_text "$TP/good.so is not a directory"

# ---- Refusals -------------------------------------------------------------
# refused FILE PATTERN: `hda --plugin FILE plugins` exits 4 with one line on
# stderr that names FILE and matches PATTERN, and prints no listing.
refused() {
    expect_status 4 hda --plugin "$1" plugins
    expect_stderr_lines 1
    expect_stderr_text "hda: plugin $1 "
    expect_stderr "$2"
    expect_stdout_empty
}
refused "$TP/no-such-plugin.so" 'does not exist'
refused "$TP/not-elf.so" 'is not a loadable shared object \(.+\)'
refused "$TP/no-entry.so" 'exports no hda_plugin_entry symbol'
refused "$TP/null-entry.so" 'returned no method table'
refused "$TP/abi-old.so" 'was built for hda plugin ABI 0, this hda speaks ABI 1'
refused "$TP/abi-new.so" 'was built for hda plugin ABI 2, newer than ABI 1'
refused "$TP/short-table.so" 'short method table'
refused "$TP/no-summary.so" 'summary empty'
refused "$TP/init-fail.so" 'failed to initialise: licence file /nonexistent/test.lic is missing'
refused "$TP/init-silent.so" 'failed to initialise and gave no reason'
refused "$TP/undefined.so" 'undefined symbol: hda_test_no_such_function'

# The same refusal through a directory.
BAD=$BUILD/tests/plugins-bad
fresh_dir "$BAD"
cp "$TP/good.so" "$BAD/a-good.so"
cp "$TP/abi-old.so" "$BAD/b-old.so"
expect_status 4 hda --plugin-dir "$BAD" plugins
expect_stderr_lines 1
expect_stderr_text "hda: plugin $BAD/b-old.so was built for hda plugin ABI 0"
expect_stdout_empty

# Two files defining one method name: both are named.
DUP=$BUILD/tests/plugins-dup
fresh_dir "$DUP"
cp "$TP/dup-b.so" "$DUP/"
expect_status 4 hda --plugin "$TP/dup-a.so" --plugin-dir "$DUP" plugins
expect_stderr_lines 1
expect_stderr_text "plugin $DUP/dup-b.so defines method \"test-dup\", which $TP/dup-a.so already loaded"

done_testing
