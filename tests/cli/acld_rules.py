#!/usr/bin/env python3
"""Seeded property test of the ACLD rules on `hda verify`: random acld patches
(transducer, core, core thickness, span) on the paper cantilever, each rule's
verdict held against the physics behind it computed here from the library's
numbers: ACLD-CORE-THICKNESS passes iff h_v >= h_c, ACLD-BUDGET iff core and
constraining piezo weigh at most the budget, ACLD-COVERAGE iff the span covers
20-40 % of mode 3's lobe (10-20 % of the beam from x/L <= 0.1 for mode 1); and
verify exits 1 exactly when an error rule fails.  The patches are passive
(sensor: none): the rules do not need a loop, and no tuning slows the test.

    HDA_ACLD_SEED=S HDA_ACLD_CASES=N python3 tests/cli/acld_rules.py
Prints one "ok - "/"not ok - " line per case, naming its seed."""

import json
import os
import random
import subprocess
import sys
import tempfile

BUILD = os.environ.get("BUILD", "build")
HDA = os.path.join(BUILD, "bin", "hda")
SEED = int(os.environ.get("HDA_ACLD_SEED", "20261215"))
CASES = int(os.environ.get("HDA_ACLD_CASES", "40"))
L = 0.2868
# The library's numbers (configs/transducers.yaml, configs/materials.yaml):
# constraining layer thickness h_c and extension mass per length (kg/m).
TRANSDUCERS = {
    "PIC255-plate": (0.2e-3, 0.03 * 0.2e-3 * 7800),
    "PZT-5A-plate": (0.2e-3, 0.03 * 0.2e-3 * 7750),
    "P-876.A12": (0.5e-3, 0.03 * 0.2e-3 * 7800 + 2 * 0.035 * 0.15e-3 * 1420),
}
WIDTH = {"PIC255-plate": 0.03, "PZT-5A-plate": 0.03, "P-876.A12": 0.03}
CORES = {"ISD112": 1000, "ISD113": 1000, "C-1002-01": 1000, "C-1002-03": 1000}
THICKNESS = [0.1e-3, 0.254e-3, 0.381e-3, 0.762e-3]
ERROR_RULES = {"BUDGET-TRANSDUCER", "ACLD-CORE-THICKNESS", "ACLD-BUDGET", "METHOD-ORDER",
               "NO-OVERLAP", "RETUNE-ORDER", "LOOP-STABILITY", "ADDS-DAMPING"}
HEAD = """hda: 1
name: acld rules case {seed}
beam: {{length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082, boundary: clamped-free}}
mesh: {{elements: 80}}
analysis: {{modes: 4, temperature: 20 degC, force_at: 0.02, response_at: 1.0, band: [1 Hz, 1000 Hz]}}
design: {{targets: [{mode}], rulebook: paper-2020, budget: transducer}}
patches:
  - {{method: acld, target: {mode}, span: [{a!r}, {b!r}], transducer: {tr}, face: top, sensor: none,
     core: {{material: {core}, thickness: {hv_mm!r} mm}}}}
"""


def run(args):
    p = subprocess.run([HDA] + args, capture_output=True, text=True, timeout=120)
    return p.returncode, p.stdout, p.stderr


def main():
    rc, out, err = run(["recommend", "--json", "configs/examples/paper-cantilever.yaml"])
    if rc != 0:
        print(f"not ok - recommend on the paper cantilever: exit {rc}: {err.strip()}")
        return 1
    targets = {t["mode"]: t for t in json.loads(out)["targets"]}
    budget = targets[3]["budget_kg"]
    lobe = targets[3]["lobe"]
    failed = 0
    tally = {"ACLD-CORE-THICKNESS": set(), "ACLD-BUDGET": set(), "ACLD-COVERAGE": set()}
    tmp = tempfile.mkdtemp(prefix="hda-acld-rules.")
    for n in range(CASES):
        seed = SEED + n
        rng = random.Random(seed)
        tr = rng.choice(sorted(TRANSDUCERS))
        core = rng.choice(sorted(CORES))
        hv = rng.choice(THICKNESS)
        mode = rng.choice([1, 3])
        length = round(rng.uniform(0.05, 0.3), 4)
        if mode == 3:
            c = round(rng.uniform(0.55, 0.85), 4)
            a, b = round(max(0.0, c - length / 2), 5), round(min(1.0, c + length / 2), 5)
        else:
            a = round(rng.uniform(0.0, 0.15), 4)
            b = min(1.0, a + length)
        path = os.path.join(tmp, f"case-{seed}.yaml")
        with open(path, "w") as f:
            f.write(HEAD.format(seed=seed, mode=mode, a=a, b=b, tr=tr, core=core,
                                hv_mm=round(hv * 1e3, 6)))
        rc, out, err = run(["verify", "--json", path])
        what = f"seed {seed}: {tr} over {core} {hv * 1e3:g} mm at x/L {a}-{b}, mode {mode}"
        if rc not in (0, 1):
            print(f"not ok - {what}: exit {rc}: {err.strip()}")
            failed += 1
            continue
        rules = {}
        for r in json.loads(out)["rules"]:
            rules.setdefault(r["id"], []).append(r)
        hc, mass_per_len = TRANSDUCERS[tr]
        kg = (b - a) * L * (WIDTH[tr] * hv * CORES[core] + mass_per_len)
        if mode == 3:
            cover = max(0.0, min(b, lobe[1]) - max(a, lobe[0])) / (lobe[1] - lobe[0])
            cover_ok = 0.2 * (1 - 1e-9) <= cover <= 0.4 * (1 + 1e-9)
        else:
            cover = b - a
            cover_ok = 0.1 * (1 - 1e-9) <= cover <= 0.2 * (1 + 1e-9) and a <= 0.1 + 1e-9
        want = {
            # A hair from equality the rounding of the written numbers decides.
            "ACLD-CORE-THICKNESS": "pass" if hv >= hc * (1 - 1e-12) else "fail",
            "ACLD-BUDGET": "pass" if kg <= budget * (1 + 1e-12) else "fail",
            "ACLD-COVERAGE": "pass" if cover_ok else "warn",
        }
        bad = []
        for rid, status in want.items():
            got = [r["status"] for r in rules.get(rid, [])]
            tally[rid].add(status)
            if got != [status]:
                bad.append(f"{rid} {got}, want {status} (h_v {hv * 1e3:g} mm, h_c "
                           f"{hc * 1e3:g} mm, {kg * 1e3:.4g} g of {budget * 1e3:.4g} g, "
                           f"cover {cover:.3f})")
        err_fail = any(r["status"] == "fail" for rid in ERROR_RULES for r in rules.get(rid, []))
        if (rc == 1) != err_fail:
            bad.append(f"exit {rc} with an error rule {'failing' if err_fail else 'passing'}")
        if bad:
            print(f"not ok - {what}: " + "; ".join(bad))
            failed += 1
        else:
            print(f"ok - {what}: ACLD rules as the physics says (exit {rc})")
    # The seeds must reach both verdicts of every rule, or the test proves little.
    for rid, seen in tally.items():
        if len(seen) < 2 and CASES >= 12:
            print(f"not ok - {rid}: the {CASES} cases from seed {SEED} only saw {sorted(seen)}")
            failed += 1
        else:
            print(f"ok - {rid}: both verdicts reached ({', '.join(sorted(seen))})")
    print(f"# {CASES} acld rule cases from seed {SEED}, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
