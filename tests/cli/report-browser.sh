#!/bin/sh
# The --report page in a real browser: Debian's headless chromium loads it,
# prints it to PDF and takes a screenshot (tests/browser/render.py); any
# console message, any request leaving the file, a blank page or tables and
# SVGs missing from the rendered DOM fail.  Variants of a page with an
# external image, a console.error script and an empty body must fail, so
# that the checks are known to bite.  Without chromium this fails: CI
# installs it (scripts/install-deps).
. "$(dirname "$0")/lib.sh"
T=$T_TMP/browser
mkdir -p "$T"
EX=configs/examples
export SOURCE_DATE_EPOCH=1700000000

# Debian's python3 has python3-pil; a python3 of another origin first on
# PATH may not.
PY=python3
$PY -c 'import PIL' 2>/dev/null || PY=/usr/bin/python3
check "python3 with PIL (python3-pil)" $PY -c 'import PIL'
check "chromium is installed (apt-get install chromium)" sh -c 'command -v chromium'

RENDER="$PY tests/browser/render.py --timeout 120"

# render NAME: renders $T/NAME.html and expects it clean.
render() {
    run $RENDER "$T/$1.html" "$T/$1"
    if [ "$STATUS" -eq 0 ]; then ok "$1: renders clean: $(cat "$OUT")"; else
        not_ok "$1: rendering, exit $STATUS"
        show output "$OUT"
    fi
}

# render_fails NAME PATTERN...: renders the variant and expects it to fail
# with a message matching each PATTERN.
render_fails() {
    variant=$1
    shift
    run $RENDER "$T/$variant.html" "$T/$variant"
    for pattern in "$@"; do
        if [ "$STATUS" -eq 1 ] && grep -q -- "$pattern" "$OUT"; then
            ok "$variant: fails: /$pattern/"
        else
            not_ok "$variant: want exit 1 and /$pattern/, got exit $STATUS"
            show output "$OUT"
        fi
    done
}

expect_status 0 hda design --report "$T/design.html" $EX/temperature-range.yaml
render design
expect_status 1 hda verify --report "$T/verify.html" $EX/ad-mode1.yaml
render verify
expect_status 0 hda analyze --report "$T/analyze.html" tests/cli/configs/plot-bare.yaml
render analyze

# The variants, from the analyze page.
NOCSP='s|<meta http-equiv="Content-Security-Policy"[^>]*>||'
sed -e "$NOCSP" -e 's|</body>|<img src="http://127.0.0.1:9/x.png" alt="x"></body>|' \
    "$T/analyze.html" >"$T/external-image.html"
render_fails external-image "a request leaving the file: http://127.0.0.1:9/x.png"
sed -e "$NOCSP" -e 's|</body>|<script>console.error("report test error")</script></body>|' \
    "$T/analyze.html" >"$T/console-error.html"
render_fails console-error 'console message: "report test error"'
# With the policy in place the image is blocked, and the block is itself a
# console message.
sed -e 's|</body>|<img src="http://127.0.0.1:9/x.png" alt="x"></body>|' \
    "$T/analyze.html" >"$T/blocked-image.html"
render_fails blocked-image "console message: .*Content Security Policy"
printf '<!DOCTYPE html>\n<html><head><title>blank</title></head><body></body></html>\n' \
    >"$T/blank.html"
render_fails blank "non-white, want >= 1 %" "DOM: 0 tables" "DOM: 0 SVGs"
done_testing
