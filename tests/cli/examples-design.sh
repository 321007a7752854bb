#!/bin/sh
# Every shipped example whose design block takes every method (acld listed,
# or no methods: block) designs (exit 0, or 1 with a failing rule, never an
# input error) and shows the three methods, cld, piezo-ad and acld, on its
# highest target.  The temperature examples choose CLD alone on purpose, and
# clamped-steel.yaml (docs/optimize.md) the paper's two methods.
. "$(dirname "$0")/lib.sh"
for f in configs/examples/*.yaml; do
    grep -q '^design:' "$f" || continue
    grep -q '^    acld:' "$f" || ! grep -q '^  methods:' "$f" || continue
    run hda design --json "$f"
    check "$f: design exits 0 or 1 (got $STATUS)" test "$STATUS" -le 1
    check "$f: cld, piezo-ad and acld on the highest target" python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
top = d["layout"][0]
assert sorted(c["method"] for c in top["candidates"]) == ["acld", "cld", "piezo-ad"], top
' "$OUT"
done
done_testing
