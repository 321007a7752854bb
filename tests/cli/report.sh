#!/bin/sh
# hda design/verify/analyze --report FILE: the page's structure on shipped
# examples (every method, a temperature range, failing rules, no patches),
# escaping of config strings, the config's SHA-256 against sha256sum,
# reproducibility under SOURCE_DATE_EPOCH, and the output's rules: refused
# over the config or an input, nothing written on failure.
. "$(dirname "$0")/lib.sh"
T=$T_TMP/report
mkdir -p "$T"
EX=configs/examples
CHECK="python3 tests/cli/report_check.py"
export SOURCE_DATE_EPOCH=1700000000
DATE=2023-11-14T22:13:20Z

# report NAME EXIT COMMAND CONFIG EXPECT...: runs hda COMMAND --report, checks
# its exit status, that its text report on stdout is unchanged by --report,
# and the page's structure (report_check.py).
report() {
    page=$1 want=$2 cmd=$3 cfg=$4
    shift 4
    expect_status "$want" hda "$cmd" --report "$T/$page.html" "$cfg"
    cp "$ERR" "$T/$page.err"
    grep -v 'candidate models evaluated in' "$OUT" >"$T/$page.out"
    run hda "$cmd" "$cfg"
    grep -v 'candidate models evaluated in' "$OUT" >"$T/$page.plain"
    check "$page: the text report is the same with --report" cmp "$T/$page.plain" "$T/$page.out"
    check "$page: report structure" $CHECK "$T/$page.html" "$cfg" "$cmd" date=$DATE \
        warnings="$T/$page.err" "$@"
}

# cld over a temperature range (its table of 5 temperatures), acld and
# piezo-ad on the paper cantilever, a failing design (exit 1, warnings).
report d-temp 0 design $EX/temperature-range.yaml plots=7 methods=cld,cld,cld fail=0 \
    temperatures=5
report d-paper 0 design $EX/paper-cantilever.yaml plots=6 methods=acld,piezo-ad,acld fail=0
report d-ad1 1 design $EX/ad-mode1.yaml plots=6 fail=1
check "d-ad1: hda printed warnings, and the report lists them" \
    grep -q '^hda: warning: ' "$T/d-ad1.err"
report v-ad1 1 verify $EX/ad-mode1.yaml plots=6 methods=piezo-ad fail=1
report v-bare 1 verify tests/cli/configs/plot-bare.yaml plots=4 patches=0 fail=1
report a-bare 0 analyze tests/cli/configs/plot-bare.yaml plots=4 patches=0
report a-acld 0 analyze $EX/acld-hybrid.yaml plots=6
report a-temp 0 analyze $EX/temperature-range.yaml plots=7 temperatures=5

# The verdict of a failing design says so in words.
check "d-ad1: the page says the design fails" grep -q 'The design FAILS: ' "$T/d-ad1.html"

# The hash is sha256sum's.
sum=$(sha256sum $EX/paper-cantilever.yaml | cut -d' ' -f1)
check "d-paper: SHA-256 $sum" grep -q "<td>$sum</td>" "$T/d-paper.html"

# Reproducible: the same page twice under one SOURCE_DATE_EPOCH; its date
# changes with it.
expect_status 0 hda design --report "$T/again.html" $EX/paper-cantilever.yaml
check "SOURCE_DATE_EPOCH: the same page twice" cmp "$T/d-paper.html" "$T/again.html"
SOURCE_DATE_EPOCH=0 hda analyze --report "$T/epoch0.html" tests/cli/configs/plot-bare.yaml >/dev/null
check "SOURCE_DATE_EPOCH=0: dated 1970-01-01T00:00:00Z" \
    grep -q '<td>1970-01-01T00:00:00Z</td>' "$T/epoch0.html"
for bad in x 1.5 -1 99999999999999999999 ""; do
    SOURCE_DATE_EPOCH=$bad expect_status 2 hda analyze --report "$T/bad-epoch.html" \
        tests/cli/configs/plot-bare.yaml
    expect_stderr_text "SOURCE_DATE_EPOCH: expected a whole number of seconds"
    check "SOURCE_DATE_EPOCH='$bad': no report" test ! -e "$T/bad-epoch.html"
done

# Escaping: a config name and comment with markup appear as text only.
sed -e 's|^name: .*|name: "<script>alert(1)</script> \& <b>bold</b>"|' \
    -e '1i # <img src="http://127.0.0.1:9/x.png"> </pre> \& co' \
    $EX/ad-mode1.yaml >"$T/markup.yaml"
expect_status 1 hda verify --report "$T/markup.html" "$T/markup.yaml"
check "markup: report structure (no script, no reference, config echoed)" \
    $CHECK "$T/markup.html" "$T/markup.yaml" verify fail=1
check "markup: the name escaped in the title" \
    grep -qF '<title>hda verify: &lt;script&gt;alert(1)&lt;/script&gt; &amp; &lt;b&gt;bold&lt;/b&gt;</title>' \
    "$T/markup.html"
check "markup: no <script> or <b> from the config" \
    sh -c "! grep -q -e '<script' -e '<b>' -e '<img' '$T/markup.html'"

# Refusals, each before any computation: exit 2, nothing written.
cp $EX/ad-mode1.yaml "$T/in.yaml"
cp "$T/in.yaml" "$T/in.orig"
for c in design verify analyze; do
    expect_status 2 hda $c --report "$T/in.yaml" "$T/in.yaml"
    expect_stderr_text "is the same file as the input"
    check "$c --report CONFIG: the config is unchanged" cmp "$T/in.yaml" "$T/in.orig"
done
ln -s in.yaml "$T/link.html"
expect_status 2 hda analyze --report "$T/link.html" "$T/in.yaml"
expect_stderr_text "is the same file as the input"
check "--report through a link to the config: unchanged" cmp "$T/in.yaml" "$T/in.orig"
# The report and -o naming one file (by another name, or not yet there).
expect_status 2 hda design -o "$T/out.yaml" --report "$T/./out.yaml" "$T/in.yaml"
expect_stderr_text "cannot write the report $T/./out.yaml: it is the same file as the output $T/out.yaml"
check "design -o F --report F: nothing written" test ! -e "$T/out.yaml"
echo old >"$T/out.txt"
expect_status 2 hda analyze -o "$T/out.txt" --report "$T/../report/out.txt" "$T/in.yaml"
expect_stderr_text "it is the same file as the output"
check "analyze -o F --report F: F kept" grep -qx old "$T/out.txt"
expect_status 2 hda verify --report - "$T/in.yaml"
expect_stderr_text "--report needs a file name"
expect_status 2 hda design --report "$T/no/such/dir/r.html" "$T/in.yaml"
expect_stderr_text "$T/no/such/dir/r.html"
expect_stdout_empty
: >"$T/afile"
expect_status 2 hda analyze --report "$T/afile/r.html" "$T/in.yaml"
expect_stderr_text "$T/afile/r.html"
if [ "$(id -u)" -ne 0 ]; then
    mkdir "$T/ro" && chmod 555 "$T/ro"
    expect_status 2 hda verify --report "$T/ro/r.html" "$T/in.yaml"
    check "read-only directory: no file in it" test -z "$(ls -A "$T/ro")"
fi
expect_status 2 hda design --report "$T/r.html" --nonsense "$T/in.yaml"
check "a usage error: no report" test ! -e "$T/r.html"

# A run that fails after opening the report (a config error found while
# building the model) leaves an existing report as it was and no
# temporary file beside it.
mkdir "$T/keep"
echo old >"$T/keep/r.html"
printf 'hda: 1\nname: broken\nbeam: {length: 1 m, width: 1 cm, thickness: 1 mm, material: Al-6082, boundary: clamped-free}\npatches:\n  - {method: nosuch, span: [0.1, 0.2]}\n' >"$T/broken.yaml"
for c in verify analyze; do
    expect_status 2 hda $c --report "$T/keep/r.html" "$T/broken.yaml"
    check "$c failing: the old report is kept" grep -qx old "$T/keep/r.html"
    check "$c failing: no temporary file left" test "$(ls -A "$T/keep")" = r.html
done
# A number that is not finite (tests/plugins/nan-report.c's patch report):
# exit 3 naming it once, and no page.
printf 'hda: 1\nname: NaN\nbeam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082, boundary: clamped-free}\nmesh: {elements: 40}\nanalysis: {modes: 2}\npatches:\n  - {method: test-nan-report, span: [0.2, 0.4]}\n' >"$T/nan.yaml"
for json in "" --json; do
    # shellcheck disable=SC2086 # an optional word
    expect_status 3 hda --plugin "$BUILD/tests/plugins/nan-report.so" analyze $json \
        --report "$T/keep/r.html" "$T/nan.yaml"
    expect_stderr_text "hda: internal error: ratio is not finite"
    expect_stderr_lines 1
    check "NaN$json: the old report is kept" grep -qx old "$T/keep/r.html"
    check "NaN$json: no temporary file left" test "$(ls -A "$T/keep")" = r.html
done
# A device the page cannot be written to: exit 3 at the commit.
expect_status 3 hda analyze --report /dev/full tests/cli/configs/plot-bare.yaml
expect_stderr_text "/dev/full"

# The option is documented where each command lists its options.
for c in design verify analyze; do
    run hda $c --help
    expect_stdout_text "--report"
done
done_testing
