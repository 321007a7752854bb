#!/usr/bin/env python3
"""Property test of `hda design` on a generated family of beams: every design
either exits 0 with a layout that verify, analyze and plot accept with the
same numbers, or exits 1 with a failing rule that says why.

Each case is drawn from its own seed (the run's base seed plus the case
number), so a failure names the seed that reproduces it:
    HDA_FAMILY_SEED=S HDA_FAMILY_SIZE=1 python3 tests/cli/design_family.py
keeps the case's files in $HDA_FAMILY_KEEP when that is set.  Prints one
"ok - " or "not ok - " line per property and case, and a summary."""

import concurrent.futures
import json
import math
import os
import random
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import schema_check  # noqa: E402  (the schemas of docs/schema/, Debian's jsonschema)

BUILD = os.environ.get("BUILD", "build")
HDA = os.path.join(BUILD, "bin", "hda")
# The sanitizer build is several times slower: a smaller family there.
DEFAULT_SIZE = 16 if "asan" in BUILD else 200
SIZE = int(os.environ.get("HDA_FAMILY_SIZE", DEFAULT_SIZE))
BASE_SEED = int(os.environ.get("HDA_FAMILY_SEED", "20261215"))
KEEP = os.environ.get("HDA_FAMILY_KEEP")

ENDS = os.environ.get("HDA_FAMILY_ENDS", "clamped pinned roller free sliding").split()
HOLDS_W = {"clamped", "pinned", "roller"}
REL = 1e-6


def log_uniform(rng, lo, hi):
    return math.exp(rng.uniform(math.log(lo), math.log(hi)))


def point(rng, left, right):
    """An x/L anywhere on the beam but on a support that holds w."""
    lo = 0.0 if left not in HOLDS_W else 0.02
    hi = 1.0 if right not in HOLDS_W else 0.98
    return round(rng.uniform(lo, hi), 4)


def make_case(seed):
    rng = random.Random(seed)
    left, right = rng.choice(ENDS), rng.choice(ENDS)
    length = log_uniform(rng, 0.1, 2.0)
    thickness = log_uniform(rng, 0.5e-3, 10e-3)
    # Narrower and wider than the 30-35 mm wide transducers.
    width = rng.choice([12e-3, 25e-3, 30e-3, 32e-3, 40e-3, 60e-3, 100e-3])
    material = rng.choice(["Al-6082", "steel"])
    targets = rng.choice([[1, 2], [1, 2], [1, 2, 3, 4]])
    amplitude = None
    if rng.random() < 0.4:
        amplitude = {m: round(log_uniform(rng, 0.05, 3.0), 3) for m in targets[:2]}
    text = [
        "hda: 1",
        f"name: family case {seed}",
        "beam:",
        f"  length: {length:.6g}",
        f"  width: {width * 1e3:.4g} mm",
        f"  thickness: {thickness * 1e3:.4g} mm",
        f"  material: {material}",
        f"  boundary: {left}-{right}",
        "mesh: {elements: 40}",
        "analysis:",
        f"  modes: {max(targets)}",
        f"  force_at: {point(rng, left, right)}",
        f"  response_at: {point(rng, left, right)}",
        "  band: [0.01 Hz, 100 kHz]",
        "design:",
        f"  targets: {targets}",
        "  budget: transducer",
    ]
    if amplitude:
        text.append("  amplitude: {" + ", ".join(f"{m}: {a} mm" for m, a in amplitude.items())
                    + "}")
    text += [
        "  methods:",
        "    cld: {cores: [ISD112, C-1002-01], constraining: {material: Al-6082, "
        "thickness: [0.25 mm, 0.5 mm]}}",
        "    piezo-ad: {}",
        # One plate and one core: an acld candidate costs about two cld ones.
        "    acld: {transducers: [PIC255-plate], cores: [C-1002-01]}",
    ]
    what = (f"seed {seed}: {left}-{right} {length * 1e3:.0f} x {width * 1e3:.0f} x "
            f"{thickness * 1e3:.2f} mm {material}, targets {targets}"
            + (f", amplitude {amplitude}" if amplitude else ""))
    return "\n".join(text) + "\n", what, width


# What keeps a target from being damped, by the words of the failing rule.
REASONS = [
    ("wider than", "no transducer as narrow as the beam"),
    ("h_v < h_c", "no CLD within the budget with h_v >= h_c"),
    ("no resonance peak", "no resonance peak at response_at (near a node of the mode)"),
    ("no free room", "no free room beside the higher targets' patches"),
    ("left out", "a patch left out: no half-power peak or no damping in the layout"),
    ("lie outside", "a half-power point outside the mode's band"),
    ("gain margin", "a loop's gain margin under 2"),
]


def reasons_of(message):
    found = [label for key, label in REASONS if key in message]
    return found or ["other: " + message[:80]]


def finite_json(text):
    def refuse(name):
        raise ValueError(f"non-finite number {name} in JSON")
    return json.loads(text, parse_constant=refuse)


def check_schema(check, command, doc):
    """The document is valid by docs/schema/COMMAND.schema.json."""
    errs = schema_check.errors_of(command, doc)
    check(not errs, f"{command} --json is valid by its schema"
          + (f" ({schema_check.describe(errs)})" if errs else ""))


def close(a, b):
    return a == b or abs(a - b) <= REL * max(abs(a), abs(b))


# Each case runs in a directory of its own: paths the environment gives
# relative to the source tree are made absolute.
ENV = dict(os.environ)
if ENV.get("HDA_DATADIR"):
    ENV["HDA_DATADIR"] = os.path.abspath(ENV["HDA_DATADIR"])


def run(args, cwd):
    p = subprocess.run([os.path.abspath(HDA)] + args, cwd=cwd, capture_output=True, text=True,
                       timeout=120, env=ENV)
    return p.returncode, p.stdout, p.stderr


def check_case(n):
    seed = BASE_SEED + n
    text, what, width = make_case(seed)
    tmp = tempfile.mkdtemp(prefix="hda-family.")
    results = []  # (ok, message)
    outcome = None

    def check(ok, msg):
        results.append((bool(ok), f"{what}: {msg}"))
        return ok

    try:
        with open(os.path.join(tmp, "beam.yaml"), "w") as f:
            f.write(text)
        # One thread per design: the family runs its cases on every core.
        rc, out, err = run(["design", "-j", "1", "--json", "-o", "layout.yaml", "beam.yaml"],
                           tmp)
        if not check(rc in (0, 1), f"design exits 0 or 1 (got {rc}; stderr: {err.strip()[-300:]})"):
            return results, ("error", (err.strip().splitlines() or [""])[-1], [])
        try:
            d = finite_json(out)
        except ValueError as e:
            check(False, f"design --json is valid JSON with finite numbers ({e})")
            return results, ("error", str(e), [])
        check_schema(check, "design", d)
        fails = [r for r in d["rules"] if r["status"] == "fail"]
        if rc == 1:
            check(fails and all(r["message"] for r in fails),
                  "exit 1 comes with a failing rule that says why")
            check(not any("proposed no candidate within the rules" in r["message"]
                          for r in fails), "a method that proposes nothing says why")
            outcome = ("exit 1", sorted({r["id"] for r in fails}),
                       sorted({why for r in fails for why in reasons_of(r["message"])}))
        else:
            check(not fails, "exit 0 has no failing rule")
            outcome = ("exit 0", "", [])

        # 1. verify on the written layout: the same status and numbers.
        vrc, vout, verr = run(["verify", "--json", "layout.yaml"], tmp)
        check(vrc == rc, f"verify exits as design did ({vrc} against {rc}; {verr.strip()[-200:]})")
        if vrc in (0, 1):
            v = finite_json(vout)
            check_schema(check, "verify", v)
            dl = {e["mode"]: e for e in d["layout"]}
            vl = {e["mode"]: e for e in v["layout"]}
            check(sorted(dl) == sorted(vl), f"verify serves the same modes ({sorted(vl)} "
                  f"against {sorted(dl)})")
            for mode in set(dl) & set(vl):
                a, b = dl[mode], vl[mode]
                for key in ("span", "frequency_hz", "delta_f_hz", "eta_hybrid", "eta_alone",
                            "peak_hz", "a_max_m", "mass_kg"):
                    x, y = a.get(key), b.get(key)
                    same = (x == y if not isinstance(x, (int, float, list)) or x is None
                            or y is None else
                            all(close(p, q) for p, q in zip(x, y)) if isinstance(x, list)
                            else close(x, y))
                    check(same, f"mode {mode}: {key} {x} in design, {y} in verify")
                ga = a.get("controller", {}).get("gain_margin")
                gb = b.get("controller", {}).get("gain_margin")
                check(ga == gb or (ga and gb and close(ga, gb)),
                      f"mode {mode}: gain margin {ga} in design, {gb} in verify")
            ds = {(r["id"], r.get("patch")): r["status"] for r in d["rules"]}
            vs = {(r["id"], r.get("patch")): r["status"] for r in v["rules"]}
            for key in ds:
                check(ds[key] == vs.get(key), f"rule {key[0]} patch {key[1]}: {ds[key]} in "
                      f"design, {vs.get(key)} in verify")

        # 2. a layout every command accepts: fits, no overlap.
        arc, aout, aerr = run(["analyze", "--json", "layout.yaml"], tmp)
        check(arc == 0, f"analyze accepts the layout (exit {arc}; {aerr.strip()[-200:]})")
        if arc == 0:
            a = finite_json(aout)
            check_schema(check, "analyze", a)
            freq = {m["index"]: m["frequency_hz"] for m in a["modes"]}
            for e in d["layout"]:
                f = freq.get(e["mode"])
                check(f is not None and close(f, e["frequency_hz"]),
                      f"mode {e['mode']}: frequency_hz {e['frequency_hz']} in design, {f} in "
                      "analyze (both undamped)")
        # Every layer of every patch fits the beam's width (narrow beams once
        # got transducers wider than themselves).
        for e in d["layout"]:
            for layer in e.get("layers", []):
                check(layer["width_m"] <= width * (1 + 1e-9),
                      f"mode {e['mode']}: layer {layer['name']} is {layer['width_m']} m wide "
                      f"on a {width} m beam")
        spans = [e["span"] for e in d["layout"]]
        for i in range(len(spans)):
            for j in range(i + 1, len(spans)):
                a, b = spans[i], spans[j]
                check(not (a[0] < b[1] - 1e-9 and b[0] < a[1] - 1e-9),
                      f"patches at {a} and {b} do not overlap")
        # Plotting takes as long as a design: every 16th case draws.
        if n % 16 == 0:
            prc, _, perr = run(["plot", "--dir", "plots", "--format", "svg", "layout.yaml"], tmp)
            check(prc == 0 and os.path.exists(os.path.join(tmp, "plots", "frf.svg")),
                  f"plot draws the layout (exit {prc}; {perr.strip()[-200:]})")

        # 3. and 4. on an exit-0 design: real damping, stable loops.
        if rc == 0:
            bare = {m["index"]: m["bare_loss_factor"] for m in d["modes"]}
            for e in d["layout"]:
                eta = e.get("eta_hybrid")
                check(eta is not None and eta >= 1.5 * bare[e["mode"]] * (1 - 1e-9),
                      f"mode {e['mode']}: eta {eta} is at least 1.5 x the bare {bare[e['mode']]}")
                if e["method"] in ("piezo-ad", "acld"):
                    gm = e.get("controller", {}).get("gain_margin")
                    check(gm is not None and gm >= 2 * (1 - 1e-9),
                          f"mode {e['mode']}: the loop's gain margin {gm} is at least 2")
            served = {e["mode"] for e in d["layout"]}
            check(served == {m["index"] for m in d["modes"]},
                  f"every target has a patch (served {sorted(served)})")
    except (subprocess.TimeoutExpired, OSError, ValueError, KeyError, TypeError) as e:
        check(False, f"the case runs to the end ({type(e).__name__}: {e})")
    finally:
        if KEEP:
            os.makedirs(KEEP, exist_ok=True)
            shutil.copytree(tmp, os.path.join(KEEP, f"case-{seed}"), dirs_exist_ok=True)
        shutil.rmtree(tmp, ignore_errors=True)
    return results, outcome


def main():
    if not os.access(HDA, os.X_OK):
        print(f"not ok - {HDA} is not built")
        return 1
    jobs = int(os.environ.get("HDA_FAMILY_JOBS", os.cpu_count() or 1))
    outcomes = {}
    failed = 0
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        for results, outcome in pool.map(check_case, range(SIZE)):
            bad = [m for ok, m in results if not ok]
            failed += bool(bad)
            for m in bad:
                print(f"not ok - {m}")
            if not bad:
                print(f"ok - {results[0][1].split(':')[0]}: {len(results)} properties hold"
                      if results else "ok - empty case")
            kind, why, whys = outcome or ("error", "", [])
            outcomes.setdefault(kind, []).append((why, whys))
    print(f"# family of {SIZE} cases from seed {BASE_SEED}: " +
          ", ".join(f"{len(v)} {k}" for k, v in sorted(outcomes.items())))
    rules, reasons = {}, {}
    for ids, whys in outcomes.get("exit 1", []):
        for rule in ids:
            rules[rule] = rules.get(rule, 0) + 1
        for why in whys:
            reasons[why] = reasons.get(why, 0) + 1
    if rules:
        print("# exit-1 failing rules: " + ", ".join(f"{k} {v}" for k, v in
                                                     sorted(rules.items())))
        print("# exit-1 cases by reason (a case may have several):")
        for why, count in sorted(reasons.items(), key=lambda kv: -kv[1]):
            print(f"#   {count:4d}  {why}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
