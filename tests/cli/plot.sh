#!/bin/sh
# CLI tests of `hda plot` and `hda analyze --plot`: every file is a valid SVG
# (parsed) or PNG (signature and IHDR size), and holds as many curves or patch
# rectangles as the config implies, counted in the SVG itself.
. "$(dirname "$0")/lib.sh"

C=tests/cli/configs
P=$T_TMP/plots

# check_svg FILE CURVES PATCHES W H: FILE parses as XML, is W x H points, and
# has exactly CURVES paths stroked at the curve width (1.75) and PATCHES at
# the patch outline width (1.25), the widths plot.c reserves for them; each
# curve has more than ten segments, so an empty curve cannot pass.
svg_ok() {
    python3 -c '
import sys, re, xml.dom.minidom
f, curves, patches, w, h = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4], sys.argv[5]
doc = xml.dom.minidom.parse(f)
svg = doc.documentElement
assert svg.tagName == "svg", svg.tagName
assert svg.getAttribute("width") == w + "pt" and svg.getAttribute("height") == h + "pt", \
    (svg.getAttribute("width"), svg.getAttribute("height"))
nc = npch = 0
for p in doc.getElementsByTagName("path"):
    style = p.getAttribute("style")
    d = p.getAttribute("d")
    assert "nan" not in d.lower() and "inf" not in d.lower(), "non-finite coordinates"
    if "stroke-width:1.75;" in style:
        nc += 1
        segs = len(re.findall(r"[LC]", d))
        assert segs > 10, "a curve with %d segments" % segs
    elif "stroke-width:1.25;" in style:
        npch += 1
assert nc == curves, "%d curves, want %d" % (nc, curves)
assert npch == patches, "%d patch outlines, want %d" % (npch, patches)
' "$1" "$2" "$3" "$4" "$5"
}
check_svg() { check "$1: valid SVG, $4x$5, $2 curve(s), $3 patch(es)" svg_ok "$@"; }

# check_png FILE W H: the PNG signature and an IHDR of W x H pixels.
check_png() {
    check "$1: PNG of $2x$3" python3 -c '
import sys, struct
data = open(sys.argv[1], "rb").read()
assert data[:8] == b"\x89PNG\r\n\x1a\n", "no PNG signature"
length, kind, w, h = struct.unpack(">I4sII", data[8:24])
assert kind == b"IHDR" and length == 13, kind
assert (w, h) == (int(sys.argv[2]), int(sys.argv[3])), (w, h)
assert data[-8:-4] == b"IEND", "no IEND chunk"
' "$1" "$2" "$3"
}

# ---- a bare beam: one FRF curve, per mode energy + shape, no patches ----------
expect_status 0 hda plot --dir "$P/bare" --format both --size 800x500 --points 150 $C/plot-bare.yaml
expect_stderr_empty
expect_stdout_count 8 '\.(svg|png): '
expect_stdout_text "$P/bare/frf.svg: frf, 1 curve: bare beam"
expect_stdout_text "$P/bare/energy-mode2.png: energy, 2 curves: energy: base; mode shape (right axis)"
expect_stdout_text "$P/bare/layout.svg: layout, 0 patches"
check_svg "$P/bare/frf.svg" 1 0 800 500
check_svg "$P/bare/energy-mode1.svg" 2 0 800 500
check_svg "$P/bare/energy-mode2.svg" 2 0 800 500
check_svg "$P/bare/layout.svg" 0 0 800 500
for f in frf energy-mode1 energy-mode2 layout; do
    check_png "$P/bare/$f.png" 800 500
done
check "no third energy plot for analysis.modes 2" test ! -e "$P/bare/energy-mode3.svg"

# ---- two CLD patches: bare, each alone, both; three layers; two rectangles ----
expect_status 0 hda plot --dir "$P/cld" --format both --points 150 $C/plot-cld.yaml
expect_stdout_text "$P/cld/frf.svg: frf, 4 curves: bare beam; patch 1 (cld, 109.0–183.6 mm) alone; patch 2 (cld, 17.2–74.6 mm) alone; all patches"
expect_stdout_text "energy, 5 curves: energy: base; energy: viscoelastic; energy: constraining; mode shape, with patches (right axis); mode shape, bare beam (right axis)"
expect_stdout_text "$P/cld/layout.svg: layout, 2 patches: cld, 109.0–183.6 mm, top face; cld, 17.2–74.6 mm, bottom face"
check_svg "$P/cld/frf.svg" 4 0 960 600
check_svg "$P/cld/energy-mode1.svg" 5 0 960 600
check_svg "$P/cld/energy-mode2.svg" 5 0 960 600
check_svg "$P/cld/layout.svg" 0 2 960 600
check_png "$P/cld/frf.png" 960 600
check_png "$P/cld/layout.png" 960 600

# The counting must be able to fail: one curve is not four, no rectangle is
# not two.
if svg_ok "$P/bare/frf.svg" 4 0 800 500 2>/dev/null; then
    not_ok "svg_ok tells one curve from four"
else ok "svg_ok tells one curve from four"; fi
if svg_ok "$P/bare/layout.svg" 0 2 800 500 2>/dev/null; then
    not_ok "svg_ok tells no patch from two"
else ok "svg_ok tells no patch from two"; fi

# ---- a hybrid layout: targets named, a loop closed, an active pair on both faces ----
expect_status 0 hda plot --dir "$P/hyb" --only frf,layout --points 150 $C/plot-hybrid.yaml
expect_stdout_text "frf, 4 curves: bare beam; patch 1 (cld, mode 2, 109.0–183.6 mm) alone; patch 2 (piezo-ad, mode 1, 17.2–74.6 mm) alone, loop closed; all patches, loops closed"
expect_stdout_text "layout, 2 patches: cld, mode 2, 109.0–183.6 mm, top face; piezo-ad, mode 1, 17.2–74.6 mm, both faces"
check_svg "$P/hyb/frf.svg" 4 0 960 600
# The active pair covers both faces: three rectangles for two patches.
check_svg "$P/hyb/layout.svg" 0 3 960 600

# ---- options -------------------------------------------------------------------
expect_status 0 hda plot --dir "$P/only" --only layout --format png --size 640x300 $C/plot-cld.yaml
expect_stdout_count 1 '\.(svg|png): '
check_png "$P/only/layout.png" 640 300
check "--only layout writes nothing else" test ! -e "$P/only/frf.png"
expect_status 0 hda plot --json --dir "$P/json" --only frf,layout --format both $C/plot-cld.yaml
check "plot --json lists four files with their curves and patches" python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))["plots"]
assert [p["kind"] for p in d] == ["frf", "frf", "layout", "layout"], d
assert len(d[0]["curves"]) == 4 and len(d[2]["patches"]) == 2, d
assert d[1]["file"].endswith("/frf.png")
' "$OUT"
# The directory is made with its parents.
expect_status 0 hda plot --dir "$P/a/b/c" --only layout $C/plot-bare.yaml
check "--dir creates missing parents" test -f "$P/a/b/c/layout.svg"

# ---- analyze --plot ------------------------------------------------------------
expect_status 0 hda analyze --json --plot "$P/an" $C/plot-cld.yaml
check "analyze --plot leaves its JSON intact" python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
assert len(d["modes"]) == 2
' "$OUT"
check_svg "$P/an/frf.svg" 4 0 960 600
check_svg "$P/an/energy-mode2.svg" 5 0 960 600
check_png "$P/an/layout.png" 960 600

# ---- usage and errors ------------------------------------------------------------
expect_status 0 hda plot --help
expect_stdout '^Usage: hda plot'
expect_status 2 hda plot --format gif $C/plot-bare.yaml
expect_stderr "svg, png or both, got 'gif'"
expect_status 2 hda plot --size 10x10 $C/plot-bare.yaml
expect_stderr 'WIDTHxHEIGHT'
expect_status 2 hda plot --only frf,bogus $C/plot-bare.yaml
expect_stderr 'frf, energy, layout and temperature'
expect_status 2 hda plot --points 3 $C/plot-bare.yaml
expect_status 2 hda plot --modes 0 $C/plot-bare.yaml
expect_status 2 hda plot
expect_stderr 'expected one config file'
expect_status 2 hda plot --csv $C/plot-bare.yaml
touch "$T_TMP/file"
expect_status 2 hda plot --dir "$T_TMP/file" $C/plot-bare.yaml
expect_stderr 'is not a directory'
expect_status 2 hda plot --dir "$P/err" $C/bad-unit.yaml
expect_stderr_text "$C/bad-unit.yaml:4:10: beam.width:"
check "a config error writes no plot" test ! -e "$P/err/frf.svg"

done_testing
