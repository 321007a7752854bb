#!/usr/bin/env python3
"""Guards the plugin ABI: every public type a plugin sees (the structs, unions,
enums and function-pointer typedefs of core/include/hda, as the preprocessor
leaves them, array sizes expanded) is compared with tests/abi/layout.txt.

Under the same HDA_ABI_VERSION a type may not change, except that the two
tables, hda_host and hda_method, may grow at their end (the host reads a slot
only when the plugin's size covers it) and hda_dim may gain dimensions just
before its count HDA_DIM_COUNT_.  Anything else needs a new
HDA_ABI_VERSION and `tests/abi/check.py --update`, which records the new
layout; --update refuses to record an incompatible change under the old
number.  Exit status 0 when the layout is compatible, 1 otherwise."""
import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
# Both may be pointed elsewhere, for the tests of this check (tests/cli/abi.sh).
INCLUDE = os.environ.get("HDA_ABI_INCLUDE", os.path.join(ROOT, "core", "include"))
STORED = os.environ.get("HDA_ABI_LAYOUT", os.path.join(ROOT, "tests", "abi", "layout.txt"))
GROWABLE = {"struct hda_host", "struct hda_method"}
# Enums that may gain members just before their last, a count sentinel: a
# plugin built before passes only the older values, and a host refuses a
# value at or past its own count with a message (hda_dim: units.c).
GROWABLE_ENUMS = {"enum hda_dim"}


def preprocessed():
    cc = os.environ.get("CC", "cc")
    out = subprocess.run([cc, "-E", "-P", "-std=c11", "-D_GNU_SOURCE", "-I", INCLUDE, "-"],
                         # sweep.h: the parameter table a method declares
                         input='#include "hda/plugin.h"\n#include "hda/sweep.h"\n',
                         capture_output=True, text=True, check=True).stdout
    return " ".join(out.split())


def abi_version():
    with open(os.path.join(INCLUDE, "hda", "plugin.h")) as f:
        m = re.search(r"#define HDA_ABI_VERSION (\d+)", f.read())
    return int(m.group(1))


def types(text):
    """{"struct NAME" | "enum NAME" | "typedef NAME": normalised body}."""
    found = {}
    for m in re.finditer(r"\b(struct|union|enum)\s+(\w*)\s*\{", text):
        kind, name = m.group(1), m.group(2)
        depth, i = 0, m.end() - 1
        while True:
            depth += {"{": 1, "}": -1}.get(text[i], 0)
            if depth == 0:
                break
            i += 1
        body = text[m.end():i].strip()
        if not name:  # an anonymous enum or a typedef'd anonymous struct
            tail = re.match(r"\s*(\w+)\s*;", text[i + 1:])
            name = tail.group(1) if tail else ""
            if not name and "HDA_" not in body:
                continue
            name = name or "anonymous " + body.split()[0].rstrip(",=")
        if name.startswith("hda_") or name.startswith("anonymous HDA_"):
            found["%s %s" % (kind, name)] = body
    for m in re.finditer(r"typedef [^;{}]*\(\s*\*\s*(hda_\w+)\s*\)\s*\([^;]*\);", text):
        found["typedef " + m.group(1)] = m.group(0)
    return found


def members(body):
    return [s.strip() for s in body.split(";") if s.strip()]


def incompatible(old, new):
    """Sentences naming each incompatible change from old to new."""
    why = []
    for name, body in sorted(old.items()):
        if name not in new:
            why.append("%s was removed" % name)
        elif new[name] != body:
            o, n = members(body), members(new[name])
            if name in GROWABLE and n[:len(o)] == o:
                continue  # grown at the end
            if name in GROWABLE_ENUMS:
                oe = [x.strip() for x in body.split(",")]
                ne = [x.strip() for x in new[name].split(",")]
                if len(ne) > len(oe) and ne[:len(oe) - 1] == oe[:-1] and ne[-1] == oe[-1]:
                    continue  # grown before its count
            first = next((k for k in range(min(len(o), len(n))) if o[k] != n[k]), None)
            if first is None:
                why.append("%s lost members at its end" % name if len(n) < len(o) else
                           "%s grew, but only the tables may grow" % name)
            else:
                why.append("%s changed at member %d: '%s' is now '%s'" % (name, first + 1, o[first], n[first]))
    return why


def load():
    with open(STORED) as f:
        lines = f.read().splitlines()
    version = int(lines[0].split()[1])
    stored = {}
    for line in lines[1:]:
        name, _, body = line.partition(" = ")
        stored[name] = body
    return version, stored


def save(version, current):
    with open(STORED + ".tmp", "w") as f:
        f.write("abi %d\n" % version)
        for name in sorted(current):
            f.write("%s = %s\n" % (name, current[name]))
    os.replace(STORED + ".tmp", STORED)


def main():
    text = preprocessed()
    version, current = abi_version(), types(text)
    update = "--update" in sys.argv[1:]
    if not os.path.exists(STORED):
        if not update:
            print("tests/abi/layout.txt is missing: run tests/abi/check.py --update")
            return 1
        save(version, current)
        return 0
    stored_version, stored = load()
    if stored_version != version:
        if update:
            save(version, current)
            print("recorded the layout of ABI %d" % version)
            return 0
        print("HDA_ABI_VERSION is %d but tests/abi/layout.txt records ABI %d: run "
              "tests/abi/check.py --update" % (version, stored_version))
        return 1
    why = incompatible(stored, current)
    if why:
        print("the plugin ABI changed without a new HDA_ABI_VERSION (still %d):" % version)
        for w in why:
            print("  " + w)
        print("raise HDA_ABI_VERSION in core/include/hda/plugin.h, then run "
              "tests/abi/check.py --update")
        return 1
    added = sorted(set(current) - set(stored)) + sorted(
        n for n in stored if n in current and current[n] != stored[n])
    if added and not update:
        print("compatible additions not yet recorded (%s): run tests/abi/check.py --update"
              % ", ".join(added))
        return 1
    if update:
        save(version, current)
    print("ABI %d: %d public types as recorded" % (version, len(current)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
