#!/usr/bin/env python3
"""`hda analyze --json` on every shipped example against its stored output in
tests/stored/: the same keys, the same strings, and every number within a
relative 1e-4 (round-off of a different BLAS kernel moves the tuned ones by
about 1e-5; a change of the physics or of a search moves them by more).

    python3 tests/cli/stored_outputs.py            # compare, "ok"/"not ok" lines
    python3 tests/cli/stored_outputs.py --update   # rewrite the stored outputs

Rewrite them only for a change that is meant to move numbers, and say why in
the commit."""

import glob
import json
import os
import subprocess
import sys

BUILD = os.environ.get("BUILD", "build")
HDA = os.path.join(BUILD, "bin", "hda")
STORED = "tests/stored"
REL, ABS = 1e-4, 1e-12
# What a run may change without a change of the answer.
VOLATILE = {"seconds"}


def diffs(a, b, path=""):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k in VOLATILE:
                continue
            if k not in a or k not in b:
                yield f"{path}/{k}: {'only stored' if k in a else 'new'}"
            else:
                yield from diffs(a[k], b[k], f"{path}/{k}")
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            yield f"{path}: {len(a)} items stored, {len(b)} now"
        for i, (x, y) in enumerate(zip(a, b)):
            yield from diffs(x, y, f"{path}[{i}]")
    elif (isinstance(a, (int, float)) and isinstance(b, (int, float))
          and not isinstance(a, bool) and not isinstance(b, bool)):
        if abs(a - b) > max(REL * max(abs(a), abs(b)), ABS):
            yield f"{path}: {a!r} stored, {b!r} now"
    elif a != b:
        yield f"{path}: {str(a)[:60]!r} stored, {str(b)[:60]!r} now"


def analyze(config):
    p = subprocess.run([HDA, "analyze", "--json", config], capture_output=True, text=True,
                       timeout=300)
    return p.returncode, p.stdout, p.stderr


def main():
    update = "--update" in sys.argv[1:]
    configs = sorted(glob.glob("configs/examples/*.yaml"))
    failed = 0
    for config in configs:
        name = os.path.splitext(os.path.basename(config))[0]
        stored = os.path.join(STORED, f"{name}.analyze.json")
        rc, out, err = analyze(config)
        if rc != 0:
            print(f"not ok - hda analyze --json {config}: exit {rc}: {err.strip()[-200:]}")
            failed += 1
            continue
        if update:
            with open(stored + ".tmp", "w") as f:
                f.write(out)
            os.replace(stored + ".tmp", stored)
            print(f"ok - {stored} rewritten")
            continue
        if not os.path.exists(stored):
            print(f"not ok - {config}: no stored output {stored} (run with --update)")
            failed += 1
            continue
        with open(stored) as f:
            want = json.load(f)
        bad = list(diffs(want, json.loads(out)))
        for d in bad[:10]:
            print(f"not ok - hda analyze --json {config}: {d}")
        if bad:
            failed += 1
        else:
            print(f"ok - hda analyze --json {config}: the stored numbers to {REL:g}")
    # A stored output whose example is gone is stale.
    for stored in sorted(glob.glob(os.path.join(STORED, "*.analyze.json"))):
        name = os.path.basename(stored)[: -len(".analyze.json")]
        if not os.path.exists(os.path.join("configs/examples", name + ".yaml")):
            print(f"not ok - {stored}: its example configs/examples/{name}.yaml is gone")
            failed += 1
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
