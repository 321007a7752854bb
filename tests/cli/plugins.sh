#!/bin/sh
# CLI tests of `hda plugins`: the listing, its JSON, usage errors, the search
# path, every way the loader refuses a plugin (exit 4, one line naming it),
# and what a broken plugin in a directory costs the commands that do not use it.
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
expect_stdout_count 1 '^test-good +1\.2\.3 +3 +.*/plugins-good/good\.so$'
expect_stderr_empty

expect_status 0 hda --plugin-dir "$GOOD" plugins --json
expect_stdout_text '{"name": "test-good", "version": "1.2.3", "abi": 3, "file": "'"$GOOD"'/good.so", "summary": "A valid minimal method for the loader tests"}'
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
for name in acld cld piezo-ad; do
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
expect_stderr "^hda plugins: unexpected argument 'extra': plugins takes no file$"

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
refused "$TP/abi-old.so" 'declares hda plugin ABI 0, this hda speaks ABI 3'
refused "$TP/abi-new.so" 'declares hda plugin ABI 4, this hda speaks ABI 3; upgrade hda'
refused "$TP/no-note.so" 'declares no hda plugin ABI \(it lacks the HDA_PLUGIN_DECLARE line'
refused "$TP/bad-note.so" 'malformed ELF note at byte [0-9]+: it runs past its segment'
refused "$TP/truncated.so" 'is truncated \(segment [0-9]+ ends at byte [0-9]+ of a 2048-byte file\)'
refused "$TP/long-name.so" 'malformed hda note'
refused "$TP/name-mismatch.so" 'declares method "test-note-name" .* table defines "test-table-name"'
refused "$TP/table-abi-old.so" 'was built for hda plugin ABI 0, this hda speaks ABI 3'
refused "$TP/table-abi-new.so" 'was built for hda plugin ABI 4, newer than ABI 3'
refused "$TP/short-table.so" 'short method table'
refused "$TP/no-summary.so" 'summary empty'
refused "$TP/init-fail.so" 'failed to initialise: licence file /nonexistent/test.lic is missing'
refused "$TP/init-silent.so" 'failed to initialise and gave no reason'
refused "$TP/undefined.so" 'undefined symbol: hda_test_no_such_function'

# Nothing of a refused plugin runs: its constructor would leave a marker.
for so in abi-new abi-old no-note bad-note; do
    rm -f "$T_TMP/marker"
    expect_status 4 env HDA_TEST_MARKER="$T_TMP/marker" "$HDA_BIN" --plugin "$TP/$so.so" plugins
    check "$so.so: its constructor never ran" test ! -e "$T_TMP/marker"
done

# ---- A broken plugin in a directory ----------------------------------------
# `hda plugins` lists it as broken and exits 4; the reason is a warning.
BAD=$BUILD/tests/plugins-bad
fresh_dir "$BAD"
cp "$TP/good.so" "$BAD/a-good.so"
cp "$TP/abi-old.so" "$BAD/b-old.so"
expect_status 4 hda --plugin-dir "$BAD" plugins
expect_stdout_count 1 "^test-good +1\.2\.3 +3 +$BAD/a-good\.so\$"
expect_stdout_count 1 "^test-abi-old +broken +- +$BAD/b-old\.so\$"
expect_stderr_lines 2
expect_stderr_text "hda: warning: plugin $BAD/b-old.so declares hda plugin ABI 0, this hda speaks ABI 3"
expect_stderr_text "hda: 1 plugin file or directory could not be loaded: $BAD/b-old.so"
expect_status 4 hda --plugin-dir "$BAD" plugins --json
expect_stdout_text '  {"name": "test-abi-old", "file": "'"$BAD"'/b-old.so", "reason": "plugin '"$BAD"'/b-old.so declares hda plugin ABI 0'
if command -v python3 >/dev/null 2>&1; then
    check "hda plugins --json with a broken plugin is valid JSON" \
        python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); assert [b["name"] for b in d["broken"]] == ["test-abi-old"] and "abi" not in d["broken"][0], d' "$OUT"
fi

# A command that does not use the broken method runs, with the warning.
C=tests/cli/configs
expect_status 0 hda --plugin-dir "$BAD" modes "$C/plot-bare.yaml"
expect_stdout '^ +1 +bending'
expect_stderr_lines 1
expect_stderr_text "hda: warning: plugin $BAD/b-old.so declares hda plugin ABI 0"
expect_status 0 hda -q --plugin-dir "$BAD" modes "$C/plot-bare.yaml"
expect_stderr_empty

# A config that uses it fails with exit 4, at the method's line and column.
cat >"$T_TMP/uses-old.yaml" <<'YAML'
hda: 1
beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082, boundary: clamped-free}
patches:
  - method: test-abi-old
    span: [0.1, 0.3]
YAML
for cmd in modes analyze verify; do
    expect_status 4 hda --plugin-dir "$BAD" $cmd "$T_TMP/uses-old.yaml"
    expect_stderr_text "hda: $T_TMP/uses-old.yaml:4:13: patches[0].method: method 'test-abi-old' is unavailable: plugin $BAD/b-old.so declares hda plugin ABI 0"
done
# A method named nowhere is still a usage error (exit 2).
expect_status 2 hda --plugin-dir "$BAD" modes "$C/bad-method.yaml"
expect_stderr_text "unknown method 'magnets'; loaded methods: test-good, acld, cld, piezo-ad"

# A broken file shadows a later one of its name rather than being replaced.
SHADOW2=$BUILD/tests/plugins-shadow2
fresh_dir "$SHADOW2"
cp "$TP/good.so" "$SHADOW2/b-old.so"
HDA_PLUGIN_PATH="$BAD:$SHADOW2"
export HDA_PLUGIN_PATH
expect_status 4 hda plugins
expect_stdout_count 1 '^test-good '
expect_stdout_count 1 "^test-abi-old +broken "
expect_no_stdout "$SHADOW2"
unset HDA_PLUGIN_PATH

# A FIFO named like a plugin used to hang every command in dlopen().
FIFO=$BUILD/tests/plugins-fifo
fresh_dir "$FIFO"
if mkfifo "$FIFO/x.so" 2>/dev/null; then
    expect_status 4 timeout 20 "$HDA_BIN" --plugin-dir "$FIFO" plugins
    expect_stdout_count 1 "^x +broken +- +$FIFO/x\.so\$"
    expect_stderr_text "hda: warning: plugin $FIFO/x.so is a FIFO, not a shared object"
    expect_status 0 timeout 20 "$HDA_BIN" --plugin-dir "$FIFO" modes "$C/plot-bare.yaml"
    expect_status 4 timeout 20 "$HDA_BIN" --plugin "$FIFO/x.so" plugins
    expect_stderr_text "hda: plugin $FIFO/x.so is a FIFO, not a shared object"
fi

# Files and directories others can change are refused, as ssh refuses loose keys.
LOOSE=$BUILD/tests/plugins-loose
fresh_dir "$LOOSE"
cp "$TP/good.so" "$LOOSE/good.so"
chmod 0646 "$LOOSE/good.so"
expect_status 4 hda --plugin-dir "$LOOSE" plugins
expect_stdout_count 1 "^good +broken +- +$LOOSE/good\.so\$"
expect_stderr_text "hda: warning: plugin $LOOSE/good.so is writable by others (mode 0646), who could make hda run their code as you; run chmod go-w $LOOSE/good.so"
expect_status 4 hda --plugin "$LOOSE/good.so" plugins
expect_stderr_lines 1
chmod 0644 "$LOOSE/good.so"
expect_status 0 hda --plugin-dir "$LOOSE" plugins
chmod 0777 "$LOOSE"
# Named with --plugin-dir: strict.
expect_status 4 hda --plugin-dir "$LOOSE" plugins
expect_stderr_lines 1
expect_stderr_text "hda: plugin directory $LOOSE is writable by others (mode 0777, not sticky), who could make hda run their code as you; run chmod go-w "
expect_stdout_empty
# On HDA_PLUGIN_PATH: a warning, and the other plugins still load.
HDA_PLUGIN_PATH=$LOOSE
export HDA_PLUGIN_PATH
expect_status 0 hda modes "$C/plot-bare.yaml"
expect_stderr_text "hda: warning: plugin directory $LOOSE is writable by others (mode 0777, not sticky)"
unset HDA_PLUGIN_PATH
# A sticky directory (like /tmp) is fine: others cannot replace the file.
chmod 1777 "$LOOSE"
expect_status 0 hda --plugin-dir "$LOOSE" plugins
expect_stdout_count 1 '^test-good '
chmod 0755 "$LOOSE"

# Two files defining one method name: both are named.
DUP=$BUILD/tests/plugins-dup
fresh_dir "$DUP"
cp "$TP/dup-b.so" "$DUP/"
expect_status 4 hda --plugin "$TP/dup-a.so" --plugin-dir "$DUP" plugins
expect_stderr_text "plugin $DUP/dup-b.so defines method \"test-dup\", which $TP/dup-a.so already loaded"
expect_stdout_count 1 "^test-dup +a +3 +$TP/dup-a\.so\$"
expect_stdout_count 1 "^test-dup +broken +3 +$DUP/dup-b\.so\$"

# ---- No installed plugins from a build tree ------------------------------
# An hda beside an empty lib/hda/plugins searches only that directory, never
# the install prefix compiled into it.
TREE=$T_TMP/tree
mkdir -p "$TREE/bin" "$TREE/lib"
cp "$HDA_BIN" "$TREE/bin/hda"
cp "$BUILD/lib/libhda.so" "$TREE/lib/"
expect_status 0 env -u HDA_PLUGIN_PATH HDA_DATADIR="$BUILD/share/hda" $HDA_RUN "$TREE/bin/hda" plugins
expect_stderr_lines 1
expect_stderr "^hda: warning: no plugins found in [^:]*$TREE/lib/hda/plugins\$"

done_testing
