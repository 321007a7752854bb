#!/usr/bin/env python3
"""Every `--json` document of hda against its JSON Schema in docs/schema/
(draft 2020-12, Debian's python3-jsonschema): analyze, modes, frf, recommend,
design and verify (on design's -o layout) on every shipped example, sweep on
the sweep-*.yaml (each with its header's command line, on 3 points), optimize
and plot on two examples, identify on its shipped specimens, frf --measured
on the measured example, rules and plugins.  Then seeded mutations of real
documents (a key added, a required key removed, a number mistyped) that each
schema must refuse, so that the schemas cannot silently accept anything.

    python3 tests/cli/schema_check.py          # "ok"/"not ok" lines
    HDA_SCHEMA_SEED=N ...                      # the mutations' seed (printed)
    python3 tests/cli/schema_check.py --validate COMMAND FILE
                                               # one document; exit 1 when invalid

Design runs once per distinct design input: the config without its name and
its patches: block, which design leaves out (the table3-* configs share one).
The commands run on two workers, as the machine has two cores."""

import concurrent.futures
import copy
import glob
import json
import os
import random
import re
import shlex
import subprocess
import sys
import tempfile
import threading

import jsonschema
import yaml

BUILD = os.environ.get("BUILD", "build")
HDA = os.path.join(BUILD, "bin", "hda")
SCHEMAS = "docs/schema"
EXAMPLES = sorted(glob.glob("configs/examples/*.yaml"))
URN = "urn:hda:schema:"
failed = 0
# The checks run on two threads; each verdict is printed whole.
PRINT = threading.Lock()


def ok(msg):
    with PRINT:
        print(f"ok - {msg}", flush=True)


def not_ok(msg, detail=""):
    global failed
    with PRINT:
        failed += 1
        print(f"not ok - {msg}")
        for line in detail.splitlines()[:12]:
            print(f"#   {line}")
        sys.stdout.flush()


def load_schemas():
    store = {}
    for path in sorted(glob.glob(os.path.join(SCHEMAS, "*.schema.json"))):
        with open(path) as f:
            s = json.load(f)
        jsonschema.Draft202012Validator.check_schema(s)
        store[s["$id"]] = s
    return store


STORE = load_schemas()


def validator(command):
    schema = STORE[URN + command]
    resolver = jsonschema.RefResolver.from_schema(schema, store=STORE)
    return jsonschema.Draft202012Validator(schema, resolver=resolver)


def errors_of(command, doc):
    return sorted(validator(command).iter_errors(doc), key=lambda e: list(e.absolute_path))


def describe(errs):
    return "\n".join(f"/{'/'.join(map(str, e.absolute_path))}: {e.message[:200]}" for e in errs)


def run(args, want=(0,)):
    p = subprocess.run([HDA] + args, capture_output=True, text=True, timeout=600)
    return p.returncode, p.stdout, p.stderr


def design_groups():
    """One config per distinct design input, with the examples it stands for."""
    groups = {}
    for c in EXAMPLES:
        with open(c) as f:
            d = yaml.safe_load(f)
        d.pop("patches", None)
        d.pop("name", None)
        groups.setdefault(json.dumps(d, sort_keys=True), []).append(c)
    return list(groups.values())


def sweep_args(config):
    """The `hda sweep` command line in the config's header comment, on 3 points."""
    with open(config) as f:
        head = []
        for line in f:
            if not line.startswith("#"):
                break
            head.append(line[1:].strip())
    text = " ".join(head).replace("\\ ", " ")
    m = re.search(r"hda sweep (.*?%s)" % re.escape(config), text)
    if not m:
        return None
    args = shlex.split(m.group(1))
    if "--points" in args:
        args[args.index("--points") + 1] = "3"
    return ["sweep", "--json"] + args


def jobs(tmp):
    """(label, command, args, statuses accepted, file to verify afterwards)."""
    out = []
    for c in EXAMPLES:
        out += [(c, "analyze", ["analyze", "--json", c], (0,), None),
                (c, "modes", ["modes", "--json", c], (0,), None),
                (c, "frf", ["frf", "--json", "--points", "40", c], (0,), None),
                (c, "recommend", ["recommend", "--json", c], (0,), None)]
    for i, group in enumerate(design_groups()):
        layout = os.path.join(tmp, f"layout{i}.yaml")
        label = group[0] + (f" (and {len(group) - 1} sharing its design)" if len(group) > 1 else "")
        out.append((label, "design", ["design", "-j", "1", "--json", "-o", layout, group[0]],
                    (0, 1), layout))
    for c in EXAMPLES:
        if os.path.basename(c).startswith("sweep-"):
            a = sweep_args(c)
            if a is None:
                not_ok(f"{c}: no 'hda sweep ... {c}' command line in its header")
            else:
                out.append((c, "sweep", a, (0,), None))
    for c in ("configs/examples/experiment-2020-passive.yaml", "configs/examples/temperature-20C.yaml"):
        out.append((c, "optimize", ["optimize", "--json", "-j", "1", "--evaluations", "20", c],
                    (0, 1), None))
        out.append((c, "plot", ["plot", "--json", "--points", "50", "--dir",
                                os.path.join(tmp, os.path.basename(c) + ".plots"), c], (0,), None))
    for c in sorted(glob.glob("configs/examples/identify/*.yaml")):
        if os.path.basename(c) == "sandwich-specimen.yaml":  # its points come from the CSV
            args = ["identify", "--json", "--measured", "configs/examples/identify/sandwich.csv", c]
        else:
            args = ["identify", "--json", c]
        out.append((c, "identify", args, (0,), None))
    out.append(("configs/examples/measured/beam.yaml", "frf",
                ["frf", "--json", "--points", "40", "--measured",
                 "configs/examples/measured/measured.csv", "configs/examples/measured/beam.yaml"],
                (0,), None))
    out.append(("the default rulebook", "rules", ["rules", "--json"], (0,), None))
    out.append(("the build's plugins", "plugins", ["plugins", "--json"], (0,), None))
    return out


def check(label, command, args, want):
    rc, stdout, stderr = run(args)
    name = f"hda {command} --json {label}"
    if rc not in want:
        not_ok(f"{name}: exit {rc}, want {' or '.join(map(str, want))}", stderr)
        return None
    try:
        doc = json.loads(stdout)
    except ValueError as e:
        not_ok(f"{name}: not JSON ({e})", stdout[:400])
        return None
    errs = errors_of(command, doc)
    if errs:
        not_ok(f"{name}: {len(errs)} schema errors", describe(errs))
    else:
        ok(f"{name}: valid against docs/schema/{command}.schema.json")
    return doc


def objects(v, path=()):
    """Every object of a document with its path."""
    if isinstance(v, dict):
        yield path, v
        for k, x in v.items():
            yield from objects(x, path + (k,))
    elif isinstance(v, list):
        for i, x in enumerate(v):
            yield from objects(x, path + (i,))


def numbers(v, path=()):
    if isinstance(v, dict):
        for k, x in v.items():
            yield from numbers(x, path + (k,))
    elif isinstance(v, list):
        for i, x in enumerate(v):
            yield from numbers(x, path + (i,))
    elif isinstance(v, (int, float)) and not isinstance(v, bool):
        yield path


def at(doc, path):
    for k in path:
        doc = doc[k]
    return doc


# Objects whose keys are data, not a fixed set: a mode's energy per layer
# name, a master curve's parameters by name.
OPEN = {"energy", "parameters"}


def mutations(docs, seed):
    """Seeded mutations each schema must refuse: (what, command, document)."""
    rnd = random.Random(seed)
    for command, doc in sorted(docs.items()):
        objs = [(p, o) for p, o in objects(doc) if not (p and p[-1] in OPEN)]
        for _ in range(3):
            p, _o = rnd.choice(objs)
            d = copy.deepcopy(doc)
            at(d, p)["unexpected_key"] = 1
            yield f"key 'unexpected_key' added at /{'/'.join(map(str, p))}", command, d
        nums = [p for p in numbers(doc) if p[-1] != "value"]
        for _ in range(3 if nums else 0):
            p = rnd.choice(nums)
            d = copy.deepcopy(doc)
            at(d, p[:-1])[p[-1]] = str(at(d, p))
            yield f"number at /{'/'.join(map(str, p))} written as a string", command, d
        # A required key, by the schema: the first object carrying one.
        for p, o in objs:
            req = [k for k in REQUIRED.get(command, ()) if k in o]
            if req:
                k = rnd.choice(req)
                d = copy.deepcopy(doc)
                del at(d, p)[k]
                yield f"required key '{k}' removed at /{'/'.join(map(str, p))}", command, d
                break


# Keys the documents may not lose (each schema's required lists name them).
REQUIRED = {
    "analyze": ["modes", "mass", "frequency_hz", "loss_factor", "beam_kg"],
    "modes": ["modes", "kind", "frequency_hz"],
    "frf": ["frf", "magnitude_m_per_n", "phase_deg"],
    "recommend": ["targets", "rules", "budget_kg"],
    "design": ["layout", "rules", "severity", "span_m", "evaluated"],
    "verify": ["layout", "rules", "severity", "span_m"],
    "rules": ["rulebook", "severity", "checked_by"],
    "plugins": ["plugins", "broken", "abi"],
    "sweep": ["sweep", "param", "points"],
    "optimize": ["objective", "layout", "rules_broken", "seconds"],
    "plot": ["plots", "file", "kind"],
    "identify": ["points", "fit", "converged", "storage_pa"],
}


def main():
    seed = int(os.environ.get("HDA_SCHEMA_SEED", random.randrange(1 << 30)))
    ok(f"{len(STORE)} schemas in {SCHEMAS} are valid draft 2020-12 schemas")
    docs = {}
    with tempfile.TemporaryDirectory() as tmp:
        todo = jobs(tmp)
        with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
            futs = {pool.submit(check, label, cmd, args, want): (label, cmd, layout)
                    for label, cmd, args, want, layout in todo}
            verify = []
            for f in concurrent.futures.as_completed(futs):
                label, cmd, layout = futs[f]
                doc = f.result()
                if doc is not None:
                    docs.setdefault(cmd, doc)
                    if cmd == "design" and doc.get("layout"):
                        docs["design"] = doc  # one with patches for the mutations
                if layout and doc is not None:
                    verify.append(pool.submit(check, f"{layout.replace(tmp, '<tmp>')} (design -o of {label})",
                                              "verify", ["verify", "--json", layout], (0, 1)))
            for f in verify:
                doc = f.result()
                if doc is not None and (doc.get("layout") or "verify" not in docs):
                    docs["verify"] = doc
    missing = sorted(set(REQUIRED) - set(docs))
    if missing:
        not_ok(f"no valid document of {', '.join(missing)} to mutate")
    refused = total = 0
    for what, command, d in mutations(docs, seed):
        total += 1
        if errors_of(command, d):
            refused += 1
        else:
            not_ok(f"{command} schema accepts a mutated document: {what} (HDA_SCHEMA_SEED={seed})")
    if total and refused == total:
        ok(f"{refused} of {total} seeded mutations refused by the schemas (HDA_SCHEMA_SEED={seed})")
    return 1 if failed else 0


def validate_file(command, path):
    with open(path) as f:
        errs = errors_of(command, json.load(f))
    if errs:
        print(describe(errs))
    return 1 if errs else 0


if __name__ == "__main__":
    if sys.argv[1:2] == ["--validate"]:
        sys.exit(validate_file(sys.argv[2], sys.argv[3]))
    sys.exit(main())
