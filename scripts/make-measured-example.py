#!/usr/bin/env python3
"""Writes configs/examples/measured/measured.csv: the receptance of the known
model specimen.yaml (hda frf --json, 2000 points over its band), as a
measurement would give it, with seeded noise: each magnitude times
1 + noise * N(0, 1), each phase plus phase_noise * N(0, 1) degrees.

Usage: scripts/make-measured-example.py [--hda PATH] [--seed N] [--noise REL]
       [--phase-noise DEG] [--points N] [-o FILE]
The defaults reproduce the shipped file byte for byte (tests/cli/measured.sh
checks that)."""
import argparse
import json
import os
import random
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXAMPLE = os.path.join("configs", "examples", "measured")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--hda", default=os.path.join(ROOT, "build", "bin", "hda"))
    ap.add_argument("--seed", type=int, default=2026)
    ap.add_argument("--noise", type=float, default=0.01, help="relative, on the magnitude")
    ap.add_argument("--phase-noise", type=float, default=0.5, help="degrees")
    ap.add_argument("--points", type=int, default=2000)
    ap.add_argument("-o", "--output", default=os.path.join(ROOT, EXAMPLE, "measured.csv"))
    a = ap.parse_args()
    specimen = os.path.join(ROOT, EXAMPLE, "specimen.yaml")
    run = subprocess.run([a.hda, "frf", "--json", "--points", str(a.points), specimen],
                         capture_output=True, text=True)
    if run.returncode:
        sys.stderr.write(run.stderr)
        return run.returncode
    rows = json.loads(run.stdout)["frf"]
    rng = random.Random(a.seed)
    with open(a.output, "w") as out:
        out.write("# A measured-looking FRF for docs/user-guide.md, \"Measured responses\":\n"
                  "# the receptance of %s (tip response, force\n"
                  "# near the root) from hda frf, %d points, with seeded noise (seed %d):\n"
                  "# magnitude times 1 + %g N(0,1), phase plus %g N(0,1) deg.\n"
                  "# Written by scripts/make-measured-example.py; do not edit.\n"
                  % (EXAMPLE + "/specimen.yaml", len(rows), a.seed, a.noise, a.phase_noise))
        out.write("frequency [Hz], magnitude [m/N], phase [deg]\n")
        for r in rows:
            mag = r["magnitude_m_per_n"] * (1 + a.noise * rng.gauss(0, 1))
            phase = r["phase_deg"] + a.phase_noise * rng.gauss(0, 1)
            out.write("%.6f, %.5e, %.2f\n" % (r["frequency_hz"], mag, phase))
    return 0


if __name__ == "__main__":
    sys.exit(main())
