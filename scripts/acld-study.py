#!/usr/bin/env python3
"""The ACLD study of docs/acld.md: the paper cantilever's modes 1-3, each
designed alone by `hda design --json` with cld, piezo-ad and acld under the
same per-patch budget and rulebook, behind the shipped 2 kHz amplifier and
the 200 Hz slow one, at design amplitudes of 0.3, 1 and 4 mm.  For each cell
it prints the half-power loss factor of each method's best candidate (the
number design ranks by), the best method, and the method design chose.

    python3 scripts/acld-study.py            # the Markdown table
    python3 scripts/acld-study.py --json     # the cells as JSON
    python3 scripts/acld-study.py --json --cell '1|2 kHz|1 mm' ...   # some cells

BUILD names the build tree (default build); HDA_DATADIR is passed on."""

import json
import os
import subprocess
import sys
import tempfile

BUILD = os.environ.get("BUILD", "build")
HDA = os.path.join(BUILD, "bin", "hda")
METHODS = ["cld", "piezo-ad", "acld"]
MODES = [1, 2, 3]
AMPLIFIERS = [("2 kHz", "2 kHz"), ("200 Hz", "200 Hz")]
AMPLITUDES = ["0.3 mm", "1 mm", "4 mm"]


def config(mode, bandwidth, amplitude):
    """The paper cantilever (configs/examples/paper-cantilever.yaml) with one
    target and the three methods, each active one behind the amplifier."""
    amp = "{bandwidth: %s, v_max: 100 V}" % bandwidth
    return f"""hda: 1
name: ACLD study, mode {mode}, {bandwidth}, {amplitude}
beam: {{length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082,
       boundary: clamped-free}}
mesh: {{elements: 120}}
analysis: {{modes: 4, temperature: 20 degC, force_at: 0.02, response_at: 1.0,
           band: [1 Hz, 1000 Hz]}}
design:
  targets: [{mode}]
  rulebook: paper-2020
  budget: transducer
  amplitude: {{{mode}: {amplitude}}}
  methods:
    cld:
      cores: [ISD113, ISD112, C-1002-01, C-1002-03]
      constraining: {{material: Al-6082, thickness: [0.25 mm, 0.5 mm, 1 mm]}}
    piezo-ad: {{transducers: [P-876.A12], amplifier: {amp}}}
    acld: {{amplifier: {amp}}}
"""


def cell(mode, bandwidth, amplitude):
    with tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False) as f:
        f.write(config(mode, bandwidth, amplitude))
        path = f.name
    try:
        p = subprocess.run([HDA, "-q", "design", "--json", path], capture_output=True,
                           text=True, timeout=300)
    finally:
        os.unlink(path)
    if p.returncode not in (0, 1):
        sys.exit(f"hda design failed (exit {p.returncode}) on mode {mode}, {bandwidth}, "
                 f"{amplitude}: {p.stderr.strip()}")
    d = json.loads(p.stdout)
    layout = [l for l in d["layout"] if l["mode"] == mode]
    eta = {m: None for m in METHODS}
    chosen = None
    if layout:
        for c in layout[0]["candidates"]:
            eta[c["method"]] = c.get("eta")
        chosen = layout[0]["method"]
    known = {m: e for m, e in eta.items() if e is not None}
    best = max(known, key=known.get) if known else None
    return {"mode": mode, "amplifier": bandwidth, "amplitude": amplitude, "eta": eta,
            "best": best, "chosen": chosen, "exit": p.returncode}


def main():
    args = sys.argv[1:]
    picked = [args[i + 1].split("|") for i, a in enumerate(args[:-1]) if a == "--cell"]
    if picked:
        cells = [cell(int(m), bw, a) for m, bw, a in picked]
    else:
        cells = [cell(m, bw, a) for m in MODES for _, bw in AMPLIFIERS for a in AMPLITUDES]
    if "--json" in args:
        json.dump({"cells": cells}, sys.stdout, indent=1)
        print()
        return
    print("| mode | amplifier | amplitude | CLD | AD | ACLD | best | design picks | ACLD / next |")
    print("|---:|---|---|---:|---:|---:|---|---|---:|")
    for c in cells:
        e = c["eta"]
        fmt = lambda v: "-" if v is None else f"{v:.4f}"
        others = [v for m, v in e.items() if m != "acld" and v is not None]
        ratio = (f"{e['acld'] / max(others):.2f}" if e["acld"] is not None and others
                 and max(others) > 0 else "-")
        print(f"| {c['mode']} | {c['amplifier']} | {c['amplitude']} | {fmt(e['cld'])} | "
              f"{fmt(e['piezo-ad'])} | {fmt(e['acld'])} | {c['best'] or '-'} | "
              f"{c['chosen'] or '-'} | {ratio} |")


if __name__ == "__main__":
    main()
