#!/bin/sh
# The bad-input catalogue: runs every case of tests/bad-inputs/cases.txt (a
# hostile config or command line, its exit status and a pattern for its
# message) under timeout, one "ok - "/"not ok - " line per case; a status-2
# case must also spend at most HDA_BAD_INPUT_SECONDS (1 s, scaled for
# sanitizer builds) of CPU time, and in the normal build hda runs under a
# 1 GiB address-space limit.
# Usage: sh tests/bad-inputs/bad-inputs.sh (BUILD names the tree).
#
# A case line is  STATUS | REGEX | ARGS [| EDITS]
#   STATUS  the exit status wanted, or todo(OWNER) for a placeholder that
#           another part of the work fills (printed, not counted);
#   REGEX   an extended regular expression that some line of stdout or
#           stderr must match;
#   ARGS    the hda command line, read by the shell: quotes and a '<' for
#           standard input work.  @EX is the paper cantilever, @C the
#           configs/ directory beside this file, @T the run's scratch
#           directory (inputs generated below), @E the case's edited config
#           and @P the build's test plugins;
#   EDITS   BASE: FROM => TO [;; FROM => TO ...]: @E is BASE (ex, or a file of
#           @C) with the first FROM replaced by TO, literally ('\n' in TO is a
#           newline); a FROM that is not found fails the case.
# Fields are separated by ' | ' (blank, bar, blank), so a REGEX may hold '|'.

cd "$(dirname "$0")/../.." || exit 1
. tests/cli/lib.sh

DIR=tests/bad-inputs
EX=configs/examples/paper-cantilever.yaml
T=$T_TMP/inputs
mkdir -p "$T"

# Sanitizers slow hda down about tenfold and valgrind far more; their runs
# check the statuses and messages, the normal build the time as well.  The
# time is CPU time (user and system, from the shell's times): the machine
# may be shared, and a case that blocks is caught by the timeout instead.
LIMIT=${HDA_BAD_INPUT_SECONDS:-1}
SCALE=1
if [ "${HDA_VALGRIND:-0}" = 1 ]; then
    SCALE=0
elif command -v ldd >/dev/null 2>&1 && ldd "$HDA_BIN" 2>/dev/null | grep -q libasan; then
    SCALE=20
fi
CASE_TIMEOUT=$((10 * (SCALE > 0 ? SCALE : 60)))

# ---- Generated inputs: large, binary or special files, never committed ------
mkfifo "$T/fifo"
ln -s /dev/zero "$T/zero-link.yaml"
mkdir "$T/dir.yaml"
# 50 MB of 1.5 million patches (issue 10: 2.3 GB and 17 s in analyze before).
{
    cat "$EX"
    echo "patches:"
    yes '  - {method: cld, span: [0.1, 0.2]}' | head -n 1500000
} >"$T/patches-1.5M.yaml"
# Just over the 256 KiB bound, and just under it with a late duplicate key
# among 20,000 (a pairwise comparison of the keys took seconds).
{ cat "$EX"; yes '# padding padding padding padding padding padding padding' | head -n 4600; } \
    >"$T/over-256k.yaml"
{
    echo "hda: 1"
    echo "materials:"
    awk 'BEGIN { for (i = 0; i < 20000; i++) printf "  m%05d: 1\n", i; print "  m00000: 2" }'
} >"$T/dup-20k.yaml"
# 65 patches, past the 64 of ABI 1: no cap refuses them, their overlap does.
{
    cat "$EX"
    echo "patches:"
    yes '  - {method: cld, span: [0.1, 0.2], core: {material: ISD112, thickness: 0.25 mm}, constraining: {material: Al-6082, thickness: 0.5 mm}}' |
        head -n 65
} >"$T/patches-65.yaml"
# 257 materials.
{
    echo "hda: 1"
    echo "materials:"
    awk 'BEGIN { for (i = 0; i < 257; i++) printf "  m%03d: {youngs_modulus: 70 GPa, density: 2700}\n", i }'
    sed -n '/^beam:/,$p' "$EX"
} >"$T/materials-257.yaml"
# UTF-16 with and without a byte-order mark, UTF-32, Latin-1.
iconv -f UTF-8 -t UTF-16 "$EX" >"$T/utf16-bom.yaml"
iconv -f UTF-8 -t UTF-16BE "$EX" | { printf '\376\377'; cat; } >"$T/utf16be-bom.yaml"
iconv -f UTF-8 -t UTF-16LE "$EX" >"$T/utf16-nobom.yaml"
iconv -f UTF-8 -t UTF-32 "$EX" >"$T/utf32-bom.yaml"
printf 'hda: 1\nname: caf\351\n' >"$T/latin1.yaml"
# A NUL byte inside a value, which a string loader would cut short.
{ printf 'hda: 1\nname: "ab'; printf '\000'; printf 'cd"\n'; } >"$T/nul.yaml"
# Nesting 10,000 and 100,000 deep (libyaml's scanner took minutes for the
# latter), and an alias bomb (each level nine times the last).
for n in 10000 100000; do
    awk -v n=$n 'BEGIN { s = "hda: 1\nx: "; for (i = 0; i < n; i++) s = s "["; s = s "1";
                         for (i = 0; i < n; i++) s = s "]"; print s }' >"$T/deep-$n.yaml"
done
{
    echo "hda: 1"
    echo 'a: &a ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]'
    prev=a
    for l in b c d e f g h i j; do
        echo "$l: &$l [*$prev, *$prev, *$prev, *$prev, *$prev, *$prev, *$prev, *$prev, *$prev]"
        prev=$l
    done
} >"$T/bomb.yaml"
cp "$EX" "$T/input.yaml"
ln -s input.yaml "$T/input-link.yaml"
# Plugin directories: one holding a FIFO named like a plugin, one that
# anybody may write to.
mkdir "$T/plugins-fifo" "$T/plugins-world"
mkfifo "$T/plugins-fifo/x.so"
chmod 777 "$T/plugins-world"

# ---- The runner ------------------------------------------------------------------

# Writes $2 to $3 with the edits $1 ("FROM => TO ;; ...") applied to base file
# $4; returns 1 (after saying which) when a FROM is missing.
edit_config() {
    edits=$1 out=$2 base=$3
    cp "$base" "$out"
    while [ -n "$edits" ]; do
        one=${edits%%" ;; "*}
        case $edits in *" ;; "*) edits=${edits#*" ;; "} ;; *) edits= ;; esac
        FROM=${one%%" => "*} TO=${one#*" => "}
        export FROM TO
        if ! awk 'BEGIN { RS = "\001" } { s = $0 } END {
                      from = ENVIRON["FROM"]; gsub(/\\n/, "\n", from)
                      to = ENVIRON["TO"]; gsub(/\\n/, "\n", to)
                      i = index(s, from); if (!i) exit 3
                      printf "%s%s%s", substr(s, 1, i - 1), to, substr(s, i + length(from))
                  }' "$out" >"$out.new"; then
            echo "edit '$FROM' not found in $base"
            return 1
        fi
        mv "$out.new" "$out"
    done
}

# The milliseconds of CPU time in a line of times' output for children
# ("0m0.220000s 0m0.020000s": user, system).
cpu_ms() {
    awk '{ t = 0; for (i = 1; i <= 2; i++) { split($i, a, "m"); sub("s", "", a[2]); t += 60 * a[1] + a[2] }
           printf "%d", 1000 * t }'
}

n=0
todo=0
while IFS= read -r line; do
    case $line in '' | '#'*) continue ;; esac
    n=$((n + 1))
    want=$(printf '%s' "${line%%" | "*}" | tr -d ' ')
    rest=${line#*" | "}
    regex=${rest%%" | "*}
    rest=${rest#*" | "}
    args=${rest%%" | "*}
    edits=
    case $rest in *" | "*) edits=${rest#*" | "} ;; esac
    label="case $n: hda $args"
    case $want in
    todo*)
        echo "# TODO $want: $label: exit ${want#todo}, /$regex/"
        todo=$((todo + 1))
        continue
        ;;
    esac
    E=$T/case-$n.yaml
    if [ -n "$edits" ]; then
        base=${edits%%": "*}
        edits=${edits#*": "}
        [ "$base" = ex ] && base=$EX || base=$DIR/configs/$base
        if ! why=$(edit_config "$edits" "$E" "$base"); then
            not_ok "$label: $why"
            continue
        fi
    fi
    # The placeholders: sed replaces them in the command text before the shell
    # reads it, so quotes and redirections in ARGS keep working.
    cmd=$(printf '%s' "$args" | sed -e "s|@EX|$EX|g" -e "s|@C|$DIR/configs|g" -e "s|@E|$E|g" \
        -e "s|@T|$T|g" -e "s|@P|$BUILD/tests/plugins|g")
    (
        [ "$SCALE" -eq 1 ] && ulimit -v 1048576
        eval "timeout $CASE_TIMEOUT $HDA_RUN \"\$HDA_BIN\" $cmd" >"$OUT" 2>"$ERR" </dev/null
        echo $? >"$T_TMP/status"
        times >"$T_TMP/times"
    )
    STATUS=$(cat "$T_TMP/status")
    ms=$(sed -n 2p "$T_TMP/times" | cpu_ms)
    bad=
    if [ "$STATUS" -ne "$want" ]; then
        bad="exit $STATUS, want $want"
    elif ! cat "$OUT" "$ERR" | grep -E -q -- "$regex"; then
        bad="no line matches /$regex/"
    elif grep -E -q 'AddressSanitizer|LeakSanitizer|runtime error:|Segmentation' "$ERR"; then
        bad="a sanitizer report or crash"
    elif sed "s/'[^']*'//g" "$OUT" "$ERR" | grep -E -i -q '(^|[^a-z])-?(nan|inf)([^a-z]|$)'; then
        bad="a NaN or Inf in the output (outside quoted input)"
    elif [ "$want" -eq 2 ] && [ "$SCALE" -gt 0 ] && [ "$ms" -gt $((LIMIT * SCALE * 1000)) ]; then
        bad="took $ms ms of CPU time, more than $((LIMIT * SCALE)) s"
    fi
    if [ -z "$bad" ]; then
        ok "$label: exit $want, /$regex/, $ms ms CPU"
    else
        not_ok "$label: $bad ($ms ms CPU)"
        show stdout "$OUT"
        show stderr "$ERR"
    fi
done <"$DIR/cases.txt"

echo "# $n cases, $todo placeholders for other parts of the work"
done_testing
