#!/bin/sh
# Runs each libFuzzer harness of a fuzz build for SECONDS over its corpus and
# prints per harness: executions, exec/s, peak RSS, crashes, timeouts.
# Usage: sh tests/fuzz/run.sh BUILD SECONDS [HARNESS...]   (default: all)
# Exits 1 when a harness found a crash, a leak or a timeout; the input is in
# BUILD/fuzz-artifacts/ (add it to tests/fuzz/corpus/NAME/ as a regression).

cd "$(dirname "$0")/../.." || exit 1
BUILD=${1:?usage: run.sh BUILD SECONDS [HARNESS...]}
SECONDS_EACH=${2:?usage: run.sh BUILD SECONDS [HARNESS...]}
shift 2
HARNESSES=${*:-config rulebook plugin_elf model design table}

ART=$BUILD/fuzz-artifacts
mkdir -p "$ART"
failed=0
for h in $HARNESSES; do
    bin=$BUILD/fuzz/fuzz_$h
    if [ ! -x "$bin" ]; then
        echo "fuzz $h: no harness $bin (run make fuzz-build)"
        failed=1
        continue
    fi
    # The first corpus directory takes what the run finds (not committed);
    # the committed corpus and the shipped files are read-only seeds.
    work=$BUILD/fuzz-corpus/$h
    mkdir -p "$work"
    # A harness without a committed corpus (plugin_elf: its seeds are the
    # built test plugins) has no such directory in a clean clone.
    seeds=
    [ -d "tests/fuzz/corpus/$h" ] && seeds="tests/fuzz/corpus/$h"
    max_len=8192 timeout=10 dict=
    case $h in
        config | model)
            seeds="$seeds configs/examples tests/cli/configs"
            dict=-dict=tests/fuzz/config.dict ;;
        # A design input takes seconds under ASan, so its seeds are a few
        # small ones rather than every shipped config.
        design)
            dict=-dict=tests/fuzz/config.dict ;;
        rulebook)
            seeds="$seeds rules"
            dict=-dict=tests/fuzz/config.dict ;;
        plugin_elf)
            seeds="$seeds $BUILD/tests/plugins"
            max_len=65536 ;;
    esac
    # Tuning a piezo controller under ASan and coverage takes seconds (0.25 s
    # without them), and much longer on a loaded machine: not a hang.
    [ "$h" = model ] && timeout=60
    [ "$h" = design ] && timeout=120
    log=$BUILD/fuzz-$h.log
    start=$(date +%s)
    # shellcheck disable=SC2086 # seeds is a list of directories
    "$bin" -max_total_time="$SECONDS_EACH" -max_len=$max_len -timeout=$timeout \
        -print_final_stats=1 -artifact_prefix="$ART/$h-" $dict "$work" $seeds >"$log" 2>&1
    rc=$?
    # Wall time, seed corpus included (libFuzzer's own count stops at a crash).
    time=$(($(date +%s) - start))
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
    rss=$(sed -n 's/^stat::peak_rss_mb: *//p' "$log" | tail -1)
    crashes=$(grep -c -E '^==[0-9]+==ERROR|^SUMMARY: .*Sanitizer|deadly signal' "$log")
    timeouts=$(grep -c 'ALARM: working on the last Unit for' "$log")
    rate=?
    [ "$time" -gt 0 ] && rate=$((${execs:-0} / time))
    echo "fuzz $h: ${execs:-?} executions in $time s (${rate} exec/s), peak RSS ${rss:-?} MB, crashes $crashes, timeouts $timeouts, exit $rc"
    if [ "$rc" -ne 0 ]; then
        failed=1
        echo "fuzz $h: failed; the end of $log:"
        tail -40 "$log" | sed 's/^/#   /'
    fi
done
exit $failed
