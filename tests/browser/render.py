"""Loads an HTML report of hda in headless chromium and fails on any console
message, any request leaving the file, a blank page or a page whose tables
and SVGs did not reach the rendered DOM (tests/cli/report-browser.sh).

Usage: render.py [--chromium BIN] [--timeout S] REPORT.html OUTDIR
Three runs of chromium, each with the console logged and a net log: the DOM
(--dump-dom), a screenshot (--screenshot) and the printed PDF
(--print-to-pdf), left in OUTDIR.  Prints one "render: ..." line per
failure (with what was got and wanted) and exits 1 when any; 2 when
chromium cannot run at all.
"""
import argparse
import html.parser
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile

from PIL import Image

# Chromium's own traffic (updates, sign-in, dictionaries) is switched off
# where a flag does it; what remains carries no page as its initiator and is
# told apart below.  No name resolves, so nothing reaches a network.
FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--disable-default-apps", "--disable-extensions", "--disable-domain-reliability",
    "--disable-client-side-phishing-detection", "--disable-breakpad",
    "--disable-features=Translate,OptimizationHints,MediaRouter,SpellCheck",
    "--host-resolver-rules=MAP * ~NOTFOUND",
    "--enable-logging=stderr", "--v=0", "--hide-scrollbars",
]


def run_chromium(binary, args, timeout, log):
    """Runs chromium in a fresh profile; its whole process group is killed
    after timeout seconds.  Returns (exit status, stderr text)."""
    profile = tempfile.mkdtemp(prefix="hda-chromium-")
    try:
        with open(log, "w") as err:
            p = subprocess.Popen([binary] + FLAGS + ["--user-data-dir=" + profile] + args,
                                 stdout=subprocess.PIPE, stderr=err, start_new_session=True)
            try:
                out, _ = p.communicate(timeout=timeout)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.communicate()
                return None, b"", open(log, errors="replace").read()
        return p.returncode, out, open(log, errors="replace").read()
    finally:
        shutil.rmtree(profile, ignore_errors=True)


def console_messages(stderr):
    """The page's console lines chromium logged ("INFO:CONSOLE...] msg")."""
    return [ln for ln in stderr.splitlines() if ":CONSOLE" in ln]


def page_requests(netlog, page_url):
    """URLs the page asked for besides itself: requests whose initiator is
    an origin (the file's is "null"), unlike chromium's own ("not an
    origin")."""
    try:
        with open(netlog) as f:
            text = f.read()
    except OSError as e:
        return [f"(no net log: {e})"]
    # Killed chromium leaves the log's last lines unterminated.
    try:
        d = json.loads(text)
    except ValueError:
        d = json.loads(text.rstrip().rstrip(",") + "]}")
    urls = []
    for e in d.get("events", []):
        p = e.get("params", {})
        url = p.get("url")
        if not url or url == page_url or url.startswith("data:"):
            continue
        initiator = p.get("initiator")
        nik = p.get("network_isolation_key", "")
        if (initiator is not None and initiator != "not an origin") or "file://" in nik:
            if url not in urls:
                urls.append(url)
    return urls


class Counts(html.parser.HTMLParser):
    """Tables, SVGs and section ids of a document."""

    def __init__(self):
        super().__init__()
        self.tables = self.svgs = self.rows = 0
        self.sections = []

    def handle_starttag(self, tag, attrs):
        if tag == "table":
            self.tables += 1
        elif tag == "svg":
            self.svgs += 1
        elif tag == "tr":
            self.rows += 1
        elif tag == "section":
            self.sections.append(dict(attrs).get("id"))


def counts_of(text):
    c = Counts()
    c.feed(text)
    c.close()
    return c


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--chromium", default="chromium")
    ap.add_argument("--timeout", type=float, default=90)
    ap.add_argument("report")
    ap.add_argument("outdir")
    a = ap.parse_args()
    binary = shutil.which(a.chromium)
    if not binary:
        print(f"render: {a.chromium} not found (apt-get install chromium)")
        return 2
    report = os.path.abspath(a.report)
    url = "file://" + report
    os.makedirs(a.outdir, exist_ok=True)
    out = lambda name: os.path.join(a.outdir, name)
    bad = []

    runs = {
        "dom": ["--dump-dom"],
        "screenshot": ["--window-size=1200,1600", "--screenshot=" + out("screenshot.png")],
        "pdf": ["--no-pdf-header-footer", "--print-to-pdf=" + out("report.pdf")],
    }
    dom = ""
    for name, args in runs.items():
        netlog = out(f"{name}.netlog.json")
        rc, stdout, stderr = run_chromium(binary, args + ["--log-net-log=" + netlog, url],
                                          a.timeout, out(f"{name}.stderr"))
        if rc is None:
            bad.append(f"{name}: chromium did not finish in {a.timeout:g} s")
            continue
        if rc != 0:
            bad.append(f"{name}: chromium exit status {rc}")
        for msg in console_messages(stderr):
            bad.append(f"{name}: console message: {msg.split('] ', 1)[-1]}")
        for u in page_requests(netlog, url):
            bad.append(f"{name}: a request leaving the file: {u}")
        if name == "dom":
            dom = stdout.decode("utf-8", "replace")
            with open(out("dom.html"), "w") as f:
                f.write(dom)

    # The rendered DOM holds what the file does: every table and SVG.
    src = counts_of(open(report, encoding="utf-8").read())
    got = counts_of(dom)
    if got.tables != src.tables or got.tables < 3:
        bad.append(f"DOM: {got.tables} tables, want the file's {src.tables} (at least 3)")
    if got.svgs != src.svgs or got.svgs < 1:
        bad.append(f"DOM: {got.svgs} SVGs, want the file's {src.svgs} (at least 1)")
    if got.sections != src.sections or not got.sections:
        bad.append(f"DOM: sections {got.sections}, want {src.sections}")

    # Not blank: a share of the first screen is ink, and not one colour.
    try:
        im = Image.open(out("screenshot.png")).convert("L")
        w, h = im.size
        hist = im.histogram()
        ink = sum(hist[:200]) / float(w * h)
        if ink < 0.01:
            bad.append(f"screenshot: {100 * ink:.3f} % of {w}x{h} pixels non-white, want >= 1 %")
    except (OSError, ValueError) as e:
        bad.append(f"screenshot: cannot read it: {e}")

    # The printed PDF: a PDF of several pages (sections start new pages).
    try:
        pdf = open(out("report.pdf"), "rb").read()
        pages = len(re.findall(rb"/Type\s*/Page(?!s)", pdf))
        if not pdf.startswith(b"%PDF-"):
            bad.append("pdf: not a PDF")
        want_pages = max(2, len(src.sections) // 2)
        if pages < want_pages:
            bad.append(f"pdf: {pages} pages, want at least {want_pages}")
    except OSError as e:
        bad.append(f"pdf: none written: {e}")

    for b in bad:
        print(f"render: {b}")
    if not bad:
        print(f"render: ok: {got.tables} tables, {got.svgs} SVGs, {pages} PDF pages, "
              f"{100 * ink:.1f} % ink")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
