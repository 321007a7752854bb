#!/bin/sh
# CLI tests of supports: the end kinds and clamp_holds through configs alone
# (the simply supported sandwich against its closed form, a cantilever
# sandwich clamped through all layers), every command on a beam with rigid
# modes, and the located errors for unknown kinds and points on a support.
. "$(dirname "$0")/lib.sh"

C=tests/cli/configs
SS=$C/supports-ss-sandwich.yaml
CANT=$C/supports-cantilever-sandwich.yaml
PTS=$C/supports-points.yaml
RF=$C/supports-roller-free.yaml

# json_mode FIELD INDEX: the number after "FIELD": on mode INDEX's line of the
# last `analyze --json` (one mode per line).
json_mode() {
    grep -E "^ *\{\"index\": $2," "$OUT" | sed -n "s/.*\"$1\": \([-0-9.e+]*\).*/\1/p"
}

# within NAME GOT WANT TOL: GOT is within the relative tolerance TOL of WANT.
within() {
    if awk -v g="$2" -v w="$3" -v t="$4" \
        'BEGIN { r = (g - w) / w; if (r < 0) r = -r; exit !(g != "" && r <= t) }'; then
        ok "$1: $2 (want $3, within $4)"
    else
        not_ok "$1: got '$2', want $3 within $4"
    fi
}

# above NAME A B RATIO: A > RATIO * B.
above() {
    if awk -v a="$2" -v b="$3" -v q="$4" 'BEGIN { exit !(a != "" && b != "" && a > q * b) }'; then
        ok "$1: $2 > $4 x $3"
    else
        not_ok "$1: got $2, want more than $4 x $3"
    fi
}

# with_line FILE N TEXT: prints the name of a new copy of FILE in $T_TMP
# with line N replaced by TEXT (which may hold several lines); N = 0 appends
# TEXT, and TEXT '-' deletes the line.
with_line() {
    dst=$(mktemp "$T_TMP/$(basename "$1" .yaml)-XXXXXX") || exit 1
    awk -v n="$2" -v t="$3" 'NR == n { if (t != "-") print t; next } { print }
        END { if (n == 0) print t }' "$1" >"$dst"
    echo "$dst"
}

# ---- the simply supported sandwich (THEORY §10) ---------------------------------
# Closed form for this sandwich (k = n pi / L, E_v = 0): mode 1 65.95640 Hz,
# eta 0.0877786; mode 2 227.9435 Hz, 0.0878547; mode 3 481.0932 Hz, 0.0586272.
expect_status 0 hda analyze --json $SS
within "pinned-roller mode 1 complex frequency" "$(json_mode complex_frequency_hz 1)" 65.95640 0.005
within "pinned-roller mode 1 complex loss factor" "$(json_mode complex 1)" 0.0877786 0.01
within "pinned-roller mode 2 complex frequency" "$(json_mode complex_frequency_hz 2)" 227.9435 0.005
within "pinned-roller mode 2 complex loss factor" "$(json_mode complex 2)" 0.0878547 0.01
within "pinned-roller mode 3 complex frequency" "$(json_mode complex_frequency_hz 3)" 481.0932 0.005
within "pinned-roller mode 3 complex loss factor" "$(json_mode complex 3)" 0.0586272 0.01
# Holding u_b at both ends is stiffer, and misses the closed form by far more
# than the tolerance above (measured 67.33 Hz, eta 0.1023).
expect_status 0 hda analyze --json "$(with_line $SS 15 '  boundary: pinned-pinned')"
f_pp=$(json_mode complex_frequency_hz 1)
eta_pp=$(json_mode complex 1)
above "pinned-pinned mode 1 frequency above the closed form" "$f_pp" 65.95640 1.01
above "pinned-pinned mode 1 loss factor above the closed form" "$eta_pp" 0.0877786 1.10

# ---- clamp_holds on a cantilever sandwich ----------------------------------------
expect_status 0 hda analyze --json $CANT
f_all=$(json_mode complex_frequency_hz 1)
eta_all=$(json_mode complex 1)
expect_status 0 hda analyze --json "$(with_line $CANT 12 '  clamp_holds: base')"
f_base=$(json_mode complex_frequency_hz 1)
eta_base=$(json_mode complex 1)
# Measured (complex eigenvalues): 22.65 -> 26.57 Hz (+17.3 %), eta 0.0975 -> 0.0290.
above "clamp_holds all raises mode 1 by more than 15 %" "$f_all" "$f_base" 1.15
above "clamp_holds all lowers mode 1's loss factor by more than a half" "$eta_base" "$eta_all" 2
# Without the key the clamp holds the base only.
expect_status 0 hda analyze --json "$(with_line $CANT 12 -)"
within "no clamp_holds is base" "$(json_mode complex_frequency_hz 1)" "$f_base" 1e-12
# The layout that design writes keeps clamp_holds, so verify sees the same
# beam; whether the design's rules pass (0) or not (1) is not the point here.
run hda design -o "$T_TMP/cant-layout.yaml" "$(with_line $CANT 0 'design: {targets: [1]}')"
if [ "$STATUS" -le 1 ] && grep -q '^  clamp_holds: all$' "$T_TMP/cant-layout.yaml"; then
    ok "design -o writes clamp_holds: all (exit $STATUS)"
else
    not_ok "design -o writes clamp_holds: all (exit $STATUS)"
    show stderr "$ERR"
    show layout "$T_TMP/cant-layout.yaml"
fi
run hda verify "$T_TMP/cant-layout.yaml"
if [ "$STATUS" -le 1 ]; then ok "verify reads the layout (exit $STATUS)"; else
    not_ok "verify reads the layout: exit $STATUS"
    show stderr "$ERR"
fi

# ---- every command on a beam with rigid modes --------------------------------------
expect_status 0 hda modes $RF
expect_stdout_count 2 '^ +- +rigid +0\.000 Hz$'
expect_stdout '^ +1 +bending +87\.3[0-9]+ Hz'
expect_status 0 hda analyze $RF
expect_no_stdout 'nan|inf|-  '
expect_status 0 hda frf --points 40 $RF
expect_stdout_count 40 '^[0-9.e+-]+,[0-9.e+-]+,[0-9.e+-]+$'
expect_no_stdout 'nan|inf'
expect_status 0 hda plot --dir "$T_TMP/rf-plots" --format svg $RF
check "plot wrote the layout of a roller-free beam" test -s "$T_TMP/rf-plots/layout.svg"
for bc in roller-roller free-free sliding-roller; do
    expect_status 0 hda analyze "$(with_line "$(with_line $RF 11 "  boundary: $bc")" 17 \
        '  response_at: 0.77')"
    expect_no_stdout 'nan|inf'
    expect_stderr_empty
done
# A mirrored cantilever measures at its own tip, x/L = 0, by default.
run hda frf --points 5 "$(with_line "$(with_line $PTS 10 '  boundary: free-clamped')" 13 -)"
if [ "$STATUS" -eq 0 ] && ! grep -q ',0,' "$OUT" && ! grep -Eq 'nan|inf' "$OUT"; then
    ok "free-clamped without response_at: a finite, nonzero receptance at the free tip"
else
    not_ok "free-clamped without response_at: status $STATUS"
    show stdout "$OUT"
    show stderr "$ERR"
fi

# ---- unknown kinds and clamp_holds: located, status 2 ----------------------------------
F=$(with_line $PTS 10 '  boundary: pinned-hinged')
expect_status 2 hda analyze "$F"
expect_stderr_text "$F:10:13: beam.boundary: unknown boundary 'pinned-hinged'; expected <left>-<right> with each side clamped, pinned, roller, free or sliding"
F=$(with_line $PTS 10 '  boundary: roller')
expect_status 2 hda modes "$F"
expect_stderr_text "$F:10:13: beam.boundary: unknown boundary 'roller'"
F=$(with_line $PTS 10 '  boundary: clamped-free
  clamp_holds: every')
expect_status 2 hda modes "$F"
expect_stderr_text "$F:11:16: beam.clamp_holds: unknown clamp_holds 'every'; expected base (a clamp grips the base beam only) or all (it grips every layer that reaches the clamped end)"
F=$(with_line $PTS 10 '  boundary: clamped-free
  clamp_holds: [all]')
expect_status 2 hda modes "$F"
expect_stderr_text "$F:11:16: beam.clamp_holds: expected a string, got a sequence"
# all with no clamp: a located warning, and the run goes on.
F=$(with_line $SS 15 '  boundary: pinned-roller
  clamp_holds: all')
expect_status 0 hda modes "$F"
expect_stderr_text "hda: warning: $F:16:16: beam.clamp_holds: 'all' has no effect: neither end of a pinned-roller beam is clamped"

# ---- a point on a support: every holding kind, both ends, both keys ------------------
for kind in clamped pinned roller; do
    for end in 0 1; do
        if [ "$end" = 0 ]; then bc=$kind-free side=left; else bc=free-$kind side=right; fi
        for key in force_at response_at; do
            F=$(with_line "$(with_line $PTS 10 "  boundary: $bc")" 13 "  $key: $end")
            expect_status 2 hda analyze "$F"
            col=$((${#key} + 5))
            expect_stderr_text "$F:13:$col: analysis.$key: x/L = $end is the $side end, where the $kind support holds w = 0"
            expect_stderr_lines 1
        done
    done
done
# Every command that reads the points refuses them at load, before any work.
for cmd in analyze frf design verify recommend plot modes; do
    expect_status 2 hda $cmd $PTS
    expect_stderr_text "$PTS:13:16: analysis.response_at: x/L = 1 is the right end, where the pinned support holds w = 0, so the response there is zero at every frequency; expected a point off the supports, 0 < x/L < 1 on a pinned-pinned beam"
done
expect_status 2 hda sweep --param set --key analysis.response_at --values 0.5,1.0 $SS
expect_stderr_text "analysis.response_at: x/L = 1 is the right end, where the roller support holds w = 0"
# The message names what is allowed when one end moves.
F=$(with_line $PTS 10 '  boundary: sliding-clamped')
F=$(with_line "$F" 13 '  force_at: 1')
expect_status 2 hda frf "$F"
expect_stderr_text "expected a point off the supports, 0 <= x/L < 1 on a sliding-clamped beam"
# A point on an end that does not hold w is fine.
F=$(with_line $PTS 10 '  boundary: pinned-sliding')
expect_status 0 hda frf --points 5 "$F"
expect_no_stdout 'nan|inf|,0,'

done_testing
