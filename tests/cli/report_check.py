"""Structure checks of one HTML report of hda --report (tests/cli/report.sh).

Usage: report_check.py REPORT CONFIG COMMAND [EXPECT...]
Each EXPECT is KEY=VALUE: plots=N (inline SVGs), methods=a,b (the layout
table's methods, in order), fail=0|1 (the verdict), temperatures=N (columns
of the over-temperature table), warnings=FILE (the stderr of the run: its
warning lines, in order, must be the report's list), patches=N (rows of the
layout table).  Prints one line per failed check, naming got and wanted, and
exits 1 when any failed.
"""
import hashlib
import html.parser
import math
import re
import sys


class Page(html.parser.HTMLParser):
    """The parts of the page the checks look at."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.stack = []
        self.sections = []
        self.tables = []          # (class, rows of cells' text)
        self.svgs = 0
        self.refs = []            # every src/href/xlink:href and url(...) value
        self.meta_csp = None
        self.pre_config = None
        self.verdict = None
        self.warnings = []
        self.cell = None
        self.row = None
        self.text_parts = []
        self.capture = None       # ("pre"|"verdict"|"li", buffer)
        self.scripts = 0

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        self.stack.append(tag)
        for k, v in attrs:
            if k in ("src", "href", "xlink:href", "action", "data", "poster") and v is not None:
                self.refs.append(v)
            if k == "style" and v and "url(" in v:
                self.refs.extend(re.findall(r"url\(([^)]*)\)", v))
        if tag == "script":
            self.scripts += 1
        if tag == "meta" and a.get("http-equiv", "").lower() == "content-security-policy":
            self.meta_csp = a.get("content")
        if tag == "section":
            self.sections.append(a.get("id"))
        if tag == "svg":
            self.svgs += 1
        if tag == "table":
            self.tables.append((a.get("class", ""), []))
        if tag == "tr" and self.tables:
            self.row = []
            self.tables[-1][1].append(self.row)
        if tag in ("td", "th"):
            self.cell = []
        if tag == "pre" and a.get("class") == "config":
            self.capture = ("pre", [])
        if tag == "p" and "verdict" in a.get("class", ""):
            self.capture = ("verdict", [], a.get("class"))
        if tag == "li":
            self.capture = ("li", [])

    def handle_endtag(self, tag):
        if self.stack:
            self.stack.pop()
        if tag in ("td", "th") and self.cell is not None and self.row is not None:
            self.row.append("".join(self.cell))
            self.cell = None
        if self.capture and tag == {"pre": "pre", "verdict": "p", "li": "li"}[self.capture[0]]:
            text = "".join(self.capture[1])
            if self.capture[0] == "pre":
                self.pre_config = text
            elif self.capture[0] == "verdict":
                self.verdict = (self.capture[2], text)
            else:
                self.warnings.append(text)
            self.capture = None

    def handle_data(self, data):
        if self.cell is not None:
            self.cell.append(data)
        if self.capture:
            self.capture[1].append(data)
        if "svg" not in self.stack and "style" not in self.stack:
            self.text_parts.append(data)


def main():
    report, config, command = sys.argv[1:4]
    expect = dict(a.split("=", 1) for a in sys.argv[4:])
    raw = open(report, "rb").read()
    text = raw.decode("utf-8")
    page = Page()
    page.feed(text)
    page.close()
    bad = []

    def check(cond, what):
        if not cond:
            bad.append(what)

    check(text.startswith("<!DOCTYPE html>"), "no <!DOCTYPE html> first")
    check(page.meta_csp is not None and "default-src 'none'" in page.meta_csp,
          f"Content-Security-Policy: got {page.meta_csp!r}, want default-src 'none'")
    check(page.scripts == 0, f"{page.scripts} <script> elements, want 0")
    # Nothing may point outside the page: only fragment references (#id).
    css_urls = re.findall(r"url\(\s*['\"]?([^'\")]*)", text)
    external = [r for r in page.refs + css_urls if not r.startswith("#")]
    check(not external, f"references leaving the page: {external[:5]}")
    check("@import" not in text, "an @import in the page")
    check("@media print" in text, "no print stylesheet (@media print)")
    want_sections = ["provenance", "beam", "targets", "candidates", "layout", "loss-factors",
                     "rules", "plots", "warnings", "config"]
    if command == "analyze":
        want_sections = ["provenance", "beam", "loss-factors", "layout", "rules", "plots",
                         "warnings", "config"]
    check(page.sections == want_sections, f"sections {page.sections}, want {want_sections}")
    # Every cairo id was made unique to its plot: no id twice on the page.
    ids = re.findall(r'\bid="([^"]*)"', text)
    dup = sorted({i for i in ids if ids.count(i) > 1})
    check(not dup, f"ids used twice: {dup[:5]}")

    # Provenance.
    kv = {}
    for cls, rows in page.tables:
        if cls == "kv":
            for r in rows:
                if len(r) == 2:
                    kv[r[0]] = r[1]
    digest = hashlib.sha256(open(config, "rb").read()).hexdigest()
    check(kv.get("config SHA-256") == digest,
          f"config SHA-256: got {kv.get('config SHA-256')}, want {digest}")
    check(kv.get("command") == command, f"command: got {kv.get('command')}, want {command}")
    check(re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ", kv.get("date (UTC)", "")) is not None,
          f"date (UTC): got {kv.get('date (UTC)')!r}, want ISO 8601 UTC")
    if "date" in expect:
        check(kv.get("date (UTC)") == expect["date"],
              f"date (UTC): got {kv.get('date (UTC)')}, want {expect['date']}")
    check(re.fullmatch(r"\d+\.\d+\.\d+", kv.get("hda version", "")) is not None,
          f"hda version: got {kv.get('hda version')!r}")
    for key in ("length", "width", "thickness", "material", "supports", "rulebook"):
        check(kv.get(key), f"no {key} in the key/value tables")
    plugins = [rows for cls, rows in page.tables if rows and rows[0][:2] == ["method", "version"]]
    check(plugins and len(plugins[0]) >= 4,
          f"plugins table: got {plugins[0] if plugins else None}, want cld, piezo-ad, acld")

    # The config, echoed byte for byte.
    want_cfg = open(config, encoding="utf-8").read()
    check(page.pre_config == want_cfg, "the config echoed differs from the file")

    # Every number a report shows is finite.
    visible = "".join(page.text_parts)
    for word in re.findall(r"[-+]?(?:nan|inf(?:inity)?)\b", visible, re.I):
        bad.append(f"a non-finite number in the text: {word}")
    for cls, rows in page.tables:
        for r in rows:
            for c in r:
                for num in re.findall(r"(?<![\w.])[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?(?![\w.])", c):
                    check(math.isfinite(float(num)), f"cell {c!r} not finite")

    check(page.svgs == int(expect.get("plots", page.svgs)),
          f"inline SVGs: got {page.svgs}, want {expect.get('plots')}")
    layout = [rows for cls, rows in page.tables if cls == "layout"]
    methods = [r[1] for r in layout[0][1:]] if layout else []
    if "methods" in expect:
        want = [m for m in expect["methods"].split(",") if m]
        check(methods == want, f"layout methods: got {methods}, want {want}")
    if "patches" in expect:
        check(len(methods) == int(expect["patches"]),
              f"layout rows: got {len(methods)}, want {expect['patches']}")
        if int(expect["patches"]) == 0:
            check("The layout has no patches." in visible, "no 'The layout has no patches.'")
    if "fail" in expect:
        failing = expect["fail"] == "1"
        got = page.verdict[0] if page.verdict else None
        check(got == ("verdict fail" if failing else "verdict pass"),
              f"verdict class: got {got}, want {'fail' if failing else 'pass'}")
        check(page.verdict and ("FAILS" in page.verdict[1]) == failing,
              f"verdict text: got {page.verdict[1] if page.verdict else None!r}")
    if command != "analyze":
        rules = [rows for cls, rows in page.tables if cls == "rules"]
        check(rules and len(rules[0]) > 1, "no rules table")
        if rules:
            statuses = {r[0] for r in rules[0][1:]}
            check(statuses <= {"pass", "warn", "fail", "n/a", "unchecked"},
                  f"rule statuses {statuses}")
            sev = {r[3] for r in rules[0][1:]}
            check(sev <= {"error", "warning"}, f"rule severities {sev}")
            check(("fail" in statuses) == (expect.get("fail") == "1") or "fail" not in expect,
                  f"fail status among {statuses} against fail={expect.get('fail')}")
        targets = [rows for cls, rows in page.tables if cls == "targets"]
        check(targets and len(targets[0]) > 1, "no targets table")
        if command == "design":
            cands = [rows for cls, rows in page.tables if cls == "candidates"]
            check(cands, "no candidates tables")
            winners = [sum(1 for r in c[1:] if r[0].startswith("\u2605")) for c in cands]
            check(all(w <= 1 for w in winners), f"winners per target: {winners}")
            check(any(w == 1 for w in winners), f"no winner marked: {winners}")
    loss = [rows for cls, rows in page.tables if cls in ("loss", "modes")]
    check(loss and len(loss[0]) > 1, "no loss factor table")
    if "temperatures" in expect:
        temp = [rows for cls, rows in page.tables if cls == "temperature"]
        n = int(expect["temperatures"])
        got = len(temp[0][0]) - 2 if temp else 0
        check(got == n, f"temperature columns: got {got}, want {n}")
        if temp:
            check(len(temp[0]) > 1, "temperature table without rows")
    if "warnings" in expect:
        want = [ln.rstrip("\n") for ln in open(expect["warnings"], encoding="utf-8")
                if ln.startswith("hda: warning: ")]
        check(page.warnings == want,
              f"warnings: got {page.warnings}, want {want}")
        if not want:
            check("hda printed no warnings." in visible, "no 'hda printed no warnings.'")
    for b in bad:
        print(f"{report}: {b}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
