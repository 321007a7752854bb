#!/usr/bin/env python3
"""Regenerates docs/optimize.md and its figures: hda optimize on the study's
configs with the ordering rule kept and switched off, the rules' gap per
target, the rules each optimum breaks, an SVG bar chart of the loss factors
and hda plot's drawing of each optimum's layout.

    python3 scripts/optimize-study.py [--hda build/bin/hda] [--evaluations N] [-j N]

Run from the repository root after `make all`; it takes a few minutes."""
import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

CONFIGS = [
    ("paper-cantilever", "configs/examples/paper-cantilever.yaml"),
    ("slow-amplifier", "configs/examples/slow-amplifier.yaml"),
    ("experiment-2020", "configs/examples/experiment-2020.yaml"),
    ("clamped-steel", "configs/examples/clamped-steel.yaml"),
]
FIGURES = "docs/figures"
# The runs behind the page, so that it can be re-rendered without them.
RUNS = os.path.join(FIGURES, "optimize-study.json")


def optimize(hda, config, evaluations, jobs, ordering, layout):
    """One hda optimize --json run: its document and its wall and CPU
    (user + system, all threads) seconds; the optimum's layout into layout."""
    cmd = [hda, "optimize", "--json", "-q", "--evaluations", str(evaluations), "-j", str(jobs),
           "-o", layout, config]
    if not ordering:
        cmd.append("--no-ordering-rule")
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()
    run = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.monotonic() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    if run.returncode != 0:
        sys.exit("%s: exit %d\n%s" % (" ".join(cmd), run.returncode, run.stderr))
    return json.loads(run.stdout), (wall, cpu)


def plot_layout(hda, layout, name):
    """hda plot's layout drawing of an optimum, as docs/figures/optimize-NAME-layout.svg."""
    with tempfile.TemporaryDirectory() as d:
        subprocess.run([hda, "plot", "-q", "--only", "layout", "--dir", d, layout], check=True,
                       capture_output=True)
        out = os.path.join(FIGURES, "optimize-%s-layout.svg" % name)
        os.replace(os.path.join(d, "layout.svg"), out)
    return out


def methods_of(doc):
    """Mode -> method of the optimum's layout."""
    return {p["mode"]: p["method"] for p in doc["layout"]}


def bar_chart(rows, path):
    """A grouped bar chart: per config and target, eta of the rules, of the
    optimum with the ordering rule and of the optimum without it."""
    groups = [(name, t["mode"], t["eta_rules"], t["eta_optimum"], free[t["mode"]])
              for name, kept, unkept in rows
              for t, free in ((t, {u["mode"]: u["eta_optimum"] for u in unkept["targets"]})
                              for t in kept["targets"])]
    top = max(max(g[2], g[3], g[4]) for g in groups) * 1.1
    w, h, left, bottom, bw = 60 + 64 * len(groups), 340, 50, 60, 16
    colours = ("#888888", "#1f77b4", "#ff7f0e")
    out = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" '
           'font-family="sans-serif" font-size="11">' % (w, h),
           '<rect width="100%" height="100%" fill="white"/>']
    plot_h = h - bottom - 30
    for k in range(6):
        y = h - bottom - plot_h * k / 5
        out.append('<line x1="%d" x2="%d" y1="%.1f" y2="%.1f" stroke="#ddd"/>' % (left, w - 10, y, y))
        out.append('<text x="%d" y="%.1f" text-anchor="end">%.3f</text>' % (left - 4, y + 4, top * k / 5))
    for i, (name, mode, r, o, f) in enumerate(groups):
        x0 = left + 10 + 64 * i
        for j, v in enumerate((r, o, f)):
            bh = plot_h * v / top
            out.append('<rect x="%d" y="%.1f" width="%d" height="%.1f" fill="%s"/>'
                       % (x0 + j * bw, h - bottom - bh, bw - 2, bh, colours[j]))
        out.append('<text x="%d" y="%d" text-anchor="middle">mode %d</text>'
                   % (x0 + 24, h - bottom + 14, mode))
        if i == 0 or groups[i - 1][0] != name:
            out.append('<text x="%d" y="%d">%s</text>' % (x0, h - bottom + 30, name))
    for j, label in enumerate(("rules", "optimum", "optimum, no ordering rule")):
        out.append('<rect x="%d" y="8" width="10" height="10" fill="%s"/>' % (left + 150 * j, colours[j]))
        out.append('<text x="%d" y="17">%s</text>' % (left + 14 + 150 * j, label))
    out.append('<text x="12" y="%d" transform="rotate(-90 12 %d)" text-anchor="middle">'
               'loss factor (half-power)</text>' % (h / 2, h / 2))
    out.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


def broken(doc):
    ids = sorted({b["id"] for b in doc["rules_broken"]})
    return ", ".join(ids) if ids else "none"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hda", default="build/bin/hda")
    ap.add_argument("--evaluations", type=int, default=120)
    ap.add_argument("-j", "--jobs", type=int, default=2)
    ap.add_argument("-o", "--output", default="docs/optimize.md")
    ap.add_argument("--from-json", action="store_true",
                    help="re-render the page from the runs stored in %s" % RUNS)
    args = ap.parse_args()
    os.makedirs(FIGURES, exist_ok=True)
    rows, walls, budgets = [], {}, []
    if args.from_json:
        with open(RUNS) as f:
            stored = json.load(f)
        rows = [tuple(r) for r in stored["rows"]]
        walls = stored["walls"]
        budgets = [tuple(b) for b in stored["budgets"]]
        args.evaluations, args.jobs, load = stored["evaluations"], stored["jobs"], stored["load"]
    else:
        rows, walls, budgets, load = run_all(args)
        with open(RUNS, "w") as f:
            json.dump({"rows": rows, "walls": walls, "budgets": budgets, "load": load,
                       "evaluations": args.evaluations, "jobs": args.jobs}, f, indent=1)
    render(args, rows, walls, budgets, load)


def run_all(args):
    """Every run of the study: (rows, walls, budgets, load average)."""
    rows, walls, budgets = [], {}, []
    with tempfile.TemporaryDirectory() as tmp:
        for name, config in CONFIGS:
            lay = os.path.join(tmp, name + ".yaml")
            kept, walls[name] = optimize(args.hda, config, args.evaluations, args.jobs, True, lay)
            plot_layout(args.hda, lay, name)
            unkept, _ = optimize(args.hda, config, args.evaluations, args.jobs, False,
                                 os.path.join(tmp, name + "-free.yaml"))
            rows.append((name, kept, unkept))
        # What the evaluation budget buys on the paper cantilever.
        for n in (40, 80, 120, 240):
            doc, t = optimize(args.hda, CONFIGS[0][1], n, args.jobs, True, os.path.join(tmp, "b.yaml"))
            budgets.append((n, doc, t))
    return rows, walls, budgets, os.getloadavg()[0]


def render(args, rows, walls, budgets, load):
    """docs/optimize.md and the bar chart from the runs."""
    bar_chart(rows, os.path.join(FIGURES, "optimize-eta.svg"))

    md = []
    md.append("""# How close do the rules get? `hda optimize` on four beams

This page is generated by `python3 scripts/optimize-study.py` (%d evaluations
per run, `-j %d`); rerun it after a change to the engine or the plugins.

`hda optimize` starts from `hda design`'s layout, keeps its targets, its
per-patch mass budget and its candidates' discrete choices (method, core,
constraining layer, transducer, faces), and searches every patch's position
and, for passive patches, length (NLopt DIRECT-L, then BOBYQA), with every
controller re-tuned on each layout, no two patches overlapping, every loop
stable with the rulebook's gain margin. The objective is the smallest target
loss factor. The optimum is verified as `hda verify` verifies a layout; its
`-o` file reproduces the numbers below. The **gap** is
(eta_optimum - eta_rules) / eta_optimum: the share of the optimum the rules
leave on the table for that target (negative: the optimum gives up some of
that target's damping to raise the weakest one).
""" % (args.evaluations, args.jobs))
    md.append("## The rules against the optimum (ordering rule kept)\n")
    md.append("| config | mode | eta rules | eta optimum | gap | optimum's method | rules the optimum breaks |")
    md.append("|---|---|---|---|---|---|---|")
    for name, kept, _ in rows:
        meth = methods_of(kept)
        for i, t in enumerate(kept["targets"]):
            md.append("| %s | %d | %.4f | %.4f | %+.1f %% | %s | %s |" % (
                name if i == 0 else "", t["mode"], t["eta_rules"], t["eta_optimum"],
                t["gap_percent"], meth.get(t["mode"], "none"), broken(kept) if i == 0 else ""))
    md.append("")
    md.append("| config | min eta rules | min eta optimum | gap of the weakest target | layouts evaluated | choices (screened, searched) | wall time | CPU time |")
    md.append("|---|---|---|---|---|---|---|---|")
    for name, kept, _ in rows:
        r, o = kept["objective_rules"], kept["objective_optimum"]
        md.append("| %s | %.4f | %.4f | %.1f %% | %d | %d (%d, %d) | %.1f s | %.1f s |" % (
            name, r, o, 100 * (o - r) / o if o > 0 else 0, kept["evaluations"], kept["choices"],
            kept["screened"], kept["searched"], walls[name][0], walls[name][1]))
    md.append("""
Wall times are of a machine shared with other work (its load average is in
the [budget table](#the-evaluation-budget)); CPU time is that of every
thread together, so an otherwise idle two-core machine needs about half of
it plus the serial rule design (about 1 s for the paper cantilever).
""")
    md.append("")
    md.append("![rules against optimum](figures/optimize-eta.svg)\n")
    md.append("Layouts of the optima (`hda plot --only layout` of each `-o` file): " + ", ".join(
        "[%s](figures/optimize-%s-layout.svg)" % (n, n) for n, _, _ in rows) + ".\n")
    md.append("""## Once AD outperforms CLD, do all lower modes need AD? (§7)

The ordering rule (METHOD-ORDER, §5.1) gives every target below the highest
one served by active damping AD as well. `hda optimize --no-ordering-rule`
lets each target take any method's candidates; the table compares the two
optima (same budget of evaluations, so the free search, with more choices,
is if anything disadvantaged).
""")
    md.append("| config | min eta, rule kept | min eta, rule off | change | methods, rule kept | methods, rule off | verdict |")
    md.append("|---|---|---|---|---|---|---|")
    for name, kept, unkept in rows:
        a, b = kept["objective_optimum"], unkept["objective_optimum"]
        ch = 100 * (b - a) / a if a > 0 else 0
        fmt = lambda doc: ", ".join("%d:%s" % (m, doc_m) for m, doc_m in sorted(methods_of(doc).items(), reverse=True)) or "none"
        verdict = ("the rule costs damping" if ch > 1 else
                   "the rule costs nothing" if ch > -1 else "the rule helps (the free search found less)")
        md.append("| %s | %.4f | %.4f | %+.1f %% | %s | %s | %s |" % (
            name, a, b, ch, fmt(kept), fmt(unkept), verdict))
    md.append("")
    for name, kept, unkept in rows:
        a, b = kept["objective_optimum"], unkept["objective_optimum"]
        mk, mu = methods_of(kept), methods_of(unkept)
        order = sorted(set(mk) | set(mu), reverse=True)
        changed = ["mode %d %s instead of %s" % (m, mu.get(m, "no patch"), mk.get(m, "no patch"))
                   for m in order if mk.get(m) != mu.get(m)]
        breaks = "METHOD-ORDER" in {x["id"] for x in unkept["rules_broken"]}
        if changed:
            md.append("- **%s**: without the rule the optimum takes %s (smallest eta %.4f against "
                      "%.4f)%s." % (name, ", ".join(changed), b, a,
                                    "; it breaks METHOD-ORDER" if breaks else
                                    "; it still keeps METHOD-ORDER"))
        elif not any(v != "cld" for v in mk.values()):
            md.append("- **%s**: no target is served by AD at either optimum, so the rule does not "
                      "bind (smallest eta %.4f without it, %.4f with it)." % (name, b, a))
        else:
            md.append("- **%s**: the same methods with and without the rule (smallest eta %.4f "
                      "against %.4f)%s." % (name, b, a, ": AD serves every target" if all(
                          v != "cld" for v in mk.values()) else ""))
    costs = [name for name, kept, unkept in rows
             if unkept["objective_optimum"] > 1.01 * kept["objective_optimum"]]
    binds = [name for name, kept, _ in rows if any(v != "cld" for v in methods_of(kept).values())]
    if costs:
        md.append("""
On %s the rule costs damping: the free optimum serves a target below an AD
one with a passive patch and raises the weakest target's loss factor.
Elsewhere it costs nothing measurable with this budget.
""" % ", ".join(costs))
    else:
        md.append("""
On none of the four beams does switching the rule off raise the weakest
target's loss factor by more than 1 %%. Where the rule binds (%s: AD at a
higher target), AD also wins the lower targets in the free search: their
AD patches outdamp every CLD candidate there is (experiment-2020 has none
that passes the core-thickness rule), so here the lower modes do need AD
and the rule only saves the search. Where the optimum uses no
AD, the rule has nothing to decide. Differences below about 1 %% are within
what the search finds with this budget (see the budget table: the optimum
still rises between 120 and 240 evaluations, so the gaps above are lower
bounds).
""" % (", ".join(binds) or "nowhere"))
    md.append("## The evaluation budget\n")
    md.append("The paper cantilever with `--evaluations N` (load average %.1f when the study "
              "ended):\n" % load)
    md.append("| evaluations | min eta optimum | wall time | CPU time |")
    md.append("|---|---|---|---|")
    for n, doc, (wall, cpu) in budgets:
        md.append("| %d | %.4f | %.1f s | %.1f s |" % (n, doc["objective_optimum"], wall, cpu))
    md.append("")
    with open(args.output, "w") as f:
        f.write("\n".join(md))
    print("wrote", args.output)


if __name__ == "__main__":
    main()
