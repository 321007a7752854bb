#!/bin/sh
# Install test: `make install` into a temporary prefix, the plugin guide's
# example plugin (docs/examples/fld) built out of tree through pkg-config
# alone, and the installed hda loading it and analysing a config that uses
# it, without any environment variable.  Everything lives under $T_TMP.
. "$(dirname "$0")/lib.sh"

PREFIX_DIR=$T_TMP/prefix
# A make started from inside `make -j check` must not try the parent's
# jobserver, whose descriptors it does not inherit.
MK="env -u MAKEFLAGS -u MFLAGS -u MAKELEVEL make --no-print-directory"
# The installed hda must find its data and plugins by itself.
IHDA="env -u HDA_DATADIR -u HDA_PLUGIN_PATH $HDA_RUN $PREFIX_DIR/bin/hda"

# ---- make install ------------------------------------------------------------
expect_status 0 $MK install BUILD="$BUILD" PREFIX="$PREFIX_DIR"
for f in bin/hda lib/libhda.so lib/hda/hda-plot.so lib/pkgconfig/hda.pc lib/hda/plugins/cld.so \
    share/hda/materials.yaml share/hda/transducers.yaml share/man/man1/hda.1; do
    check "installed $f" test -s "$PREFIX_DIR/$f"
done
for h in core/include/hda/*.h; do
    check "installed include/hda/$(basename "$h")" cmp -s "$h" "$PREFIX_DIR/include/hda/$(basename "$h")"
done
for r in rules/*.yaml; do
    [ -f "$r" ] && check "installed share/hda/$(basename "$r")" test -s "$PREFIX_DIR/share/hda/$(basename "$r")"
done
check "installed hda is executable" test -x "$PREFIX_DIR/bin/hda"

# ---- pkg-config ----------------------------------------------------------------
PC="env PKG_CONFIG_PATH=$PREFIX_DIR/lib/pkgconfig pkg-config"
expect_status 0 $PC --cflags hda
expect_stdout "^-I$PREFIX_DIR/include *\$"
expect_status 0 $PC --libs hda
expect_stdout "^-L$PREFIX_DIR/lib -lhda *\$"
expect_status 0 $PC --variable=plugindir hda
expect_stdout "^$PREFIX_DIR/lib/hda/plugins\$"
expect_status 0 $PC --modversion hda
expect_stdout '^[0-9]+\.[0-9]+\.[0-9]+$'

# ---- the example plugin, built outside the source tree -------------------------
cp -R docs/examples/fld "$T_TMP/fld"
expect_status 0 env PKG_CONFIG_PATH="$PREFIX_DIR/lib/pkgconfig" $MK -C "$T_TMP/fld" \
    CFLAGS="-O2 -Wall -Wextra -Wno-unused-parameter -Werror"
check "fld.so built" test -s "$T_TMP/fld/fld.so"
# Without the prefix on pkg-config's path the example says why it cannot build.
expect_status 2 env -u MAKEFLAGS -u MFLAGS -u MAKELEVEL PKG_CONFIG_PATH="$T_TMP/none" \
    PKG_CONFIG_LIBDIR="$T_TMP/none" make --no-print-directory -C "$T_TMP/fld" fld.so
expect_stderr 'pkg-config finds no hda'

# Loaded by --plugin-dir first, then from the prefix's plugin directory.
expect_status 0 $IHDA --plugin-dir "$T_TMP/fld" plugins
expect_stdout "^fld +1\.0\.0 +3 +$T_TMP/fld/fld\.so\$"
expect_status 0 env PKG_CONFIG_PATH="$PREFIX_DIR/lib/pkgconfig" $MK -C "$T_TMP/fld" install
expect_status 0 $IHDA plugins
expect_stdout "^cld +[0-9.]+ +3 +$PREFIX_DIR/lib/hda/plugins/cld\.so\$"
expect_stdout "^fld +1\.0\.0 +3 +$PREFIX_DIR/lib/hda/plugins/fld\.so\$"
expect_stderr_empty

# ---- a config using method: fld analyzes, with more damping than the bare beam ----
expect_status 0 $IHDA analyze docs/examples/fld/beam.yaml
expect_stdout 'free-layer'
expect_stdout '^  free layer 0.5 mm on the top face'
expect_no_stdout 'nan|inf'
expect_status 0 $IHDA analyze --json docs/examples/fld/beam.yaml
check "fld raises every mode's loss factor over 50 times the bare beam's 1e-4" python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
assert len(d["modes"]) == 3
for m in d["modes"]:
    lf = m["loss_factor"]
    assert lf["mse"] > 0.005 and lf["half_power"] > 0.005, lf
    assert m["energy"]["free-layer"] > 0.01, m["energy"]
assert d["patches"][0]["method"] == "fld" and d["mass"]["patches_kg"][0] > 0
' "$OUT"

# Full coverage against Oberst's closed form for a free layer in bending:
# eta/eta_f = e h (3 + 6h + 4h^2 + 2eh^3 + e^2h^4) /
#             ((1 + eh)(1 + 4eh + 6eh^2 + 4eh^3 + e^2h^4)),  e = E_f/E_b, h = h_f/h_b.
sed 's/span: \[0\.0, 0\.5\]/span: [0.0, 1.0]/' docs/examples/fld/beam.yaml >"$T_TMP/full.yaml"
expect_status 0 $IHDA analyze --json "$T_TMP/full.yaml"
check "fully covered: MSE loss factor within 0.5 % of Oberst's for modes 1-3" python3 -c '
import json, sys
e, h, eta_f, eta_b = 2.0 / 70.0, 0.25, 0.5, 1e-4
r = e*h*(3 + 6*h + 4*h*h + 2*e*h**3 + e*e*h**4) / ((1 + e*h)*(1 + 4*e*h + 6*e*h*h + 4*e*h**3 + e*e*h**4))
want = r*eta_f + (1 - r)*eta_b
for m in json.load(open(sys.argv[1]))["modes"]:
    got = m["loss_factor"]["mse"]
    assert abs(got - want) < 5e-3 * want, (m["index"], got, want)
' "$OUT"

# fld declares its thickness for sweeps (patch_params): a thicker free layer
# damps more, the first value's point is the config's own analysis, and
# cld's layers mean nothing to a fld patch.
expect_status 0 $IHDA sweep --csv --param thickness --values 0.5mm,1mm --modes 1 docs/examples/fld/beam.yaml
expect_stdout '^thickness_m,eta_hp_mode1,eta_mse_mode1,mass_kg,note$'
cp "$OUT" "$T_TMP/fld-sweep.csv"
expect_status 0 $IHDA analyze --json docs/examples/fld/beam.yaml
check "fld sweep: 0.5 mm is analyze's MSE, 1 mm damps more" python3 -c '
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1])))
mse = json.load(open(sys.argv[2]))["modes"][0]["loss_factor"]["mse"]
a, b = float(rows[0]["eta_mse_mode1"]), float(rows[1]["eta_mse_mode1"])
assert abs(a - mse) < 1e-5 * mse, (a, mse)
assert b > 1.5 * a, (a, b)
' "$T_TMP/fld-sweep.csv" "$OUT"
expect_status 2 $IHDA sweep --param thickness --layer constraining --values 1mm docs/examples/fld/beam.yaml
expect_stderr "patch 1 \(fld\) has no constraining.thickness to vary"
# its face reaches the layout drawing
sed 's/face: top/face: bottom/' docs/examples/fld/beam.yaml >"$T_TMP/bottom.yaml"
expect_status 0 $IHDA plot --only layout --format svg --dir "$T_TMP/plots" "$T_TMP/bottom.yaml"
expect_stdout 'layout, 1 patch: fld, 0\.0.+143\.4 mm, bottom face$'

# The plotter is loaded only by a command that draws: without lib/hda/hda-plot.so
# the rest works, and a plot fails with the path and the loader's reason (exit 4).
check "the hda executable does not link cairo" sh -c "! ldd '$PREFIX_DIR/bin/hda' | grep -q cairo"
mv "$PREFIX_DIR/lib/hda/hda-plot.so" "$T_TMP/hda-plot.so"
expect_status 0 $IHDA analyze docs/examples/fld/beam.yaml
expect_status 4 $IHDA plot --only layout --format svg --dir "$T_TMP/noplot" "$T_TMP/bottom.yaml"
expect_stderr "cannot load the plotter: $PREFIX_DIR/lib/hda/hda-plot\\.so: cannot open shared object file"
check "no plot was written" test ! -e "$T_TMP/noplot/layout.svg"
mv "$T_TMP/hda-plot.so" "$PREFIX_DIR/lib/hda/hda-plot.so"

# Bad fld blocks are located input errors, exit 2.
sed 's/thickness: 0.5 mm/thickness: -0.5 mm/' docs/examples/fld/beam.yaml >"$T_TMP/bad.yaml"
expect_status 2 $IHDA analyze "$T_TMP/bad.yaml"
expect_stderr "$T_TMP/bad.yaml:[0-9]+:[0-9]+: patches\[0\]\.thickness"
sed 's/face: top/face: side/' docs/examples/fld/beam.yaml >"$T_TMP/bad.yaml"
expect_status 2 $IHDA analyze "$T_TMP/bad.yaml"
expect_stderr "expected top or bottom, got 'side'"

# ---- DESTDIR stages under another root; uninstall removes what install put ------
expect_status 0 $MK install BUILD="$BUILD" DESTDIR="$T_TMP/stage" PREFIX=/opt/hda
check "DESTDIR: bin/hda under the staging root" test -x "$T_TMP/stage/opt/hda/bin/hda"
check "DESTDIR: hda.pc names the final prefix" grep -qx 'prefix=/opt/hda' \
    "$T_TMP/stage/opt/hda/lib/pkgconfig/hda.pc"
expect_status 0 $MK uninstall BUILD="$BUILD" DESTDIR="$T_TMP/stage" PREFIX=/opt/hda
check "uninstall: bin/hda removed" test ! -e "$T_TMP/stage/opt/hda/bin/hda"
check "uninstall: plugins removed" test ! -e "$T_TMP/stage/opt/hda/lib/hda/plugins/cld.so"
check "uninstall: the plotter removed" test ! -e "$T_TMP/stage/opt/hda/lib/hda/hda-plot.so"

done_testing
