#!/bin/sh
# Regenerates the worked example of docs/user-guide.md, "Designs over a
# temperature range": the paper cantilever with the ISD112 master-curve core,
# designed at 20 degC and for the worst case over 0-40 degC.  Both layouts are
# then analysed over 0-40 degC at 9 temperatures; prints the table of the
# guide and draws docs/figures/temperature-20C.svg and temperature-range.svg.
# Run from the top of the repository after `make`.
set -eu
HDA=${HDA:-build/bin/hda}
E=configs/examples F=docs/figures
T=$(mktemp -d "${TMPDIR:-/tmp}/hda-temperature.XXXXXX")
trap 'rm -rf "$T"' EXIT
for d in 20C range; do
    "$HDA" design -o "$T/$d.yaml" "$E/temperature-$d.yaml" >/dev/null
    # The same layout analysed over the whole range, at 9 temperatures.
    sed -e 's/^  temperature: .*/  temperature: [0 degC, 40 degC]/' \
        -e '/^  temperature_points:/d' -e 's/^  modes: 4$/  modes: 3\n  temperature_points: 9/' \
        "$T/$d.yaml" >"$T/$d-over.yaml"
    "$HDA" analyze --json "$T/$d-over.yaml" >"$T/$d.json"
    "$HDA" plot --dir "$T/$d" --only temperature "$T/$d-over.yaml" >/dev/null
    cp "$T/$d/temperature.svg" "$F/temperature-$d.svg"
done
python3 - "$T/20C.json" "$T/range.json" <<'PY'
import json, sys
a, b = (json.load(open(f))["modes"] for f in sys.argv[1:3])
print("| mode | designed at 20 °C: η at 20 °C | its worst (at) | designed for 0–40 °C: η at 20 °C | its worst (at) | worst-case gain |")
print("|---|---|---|---|---|---|")
def at20(t):
    return [p["half_power"] for p in t["points"] if p["temperature_c"] == 20][0]
for x, y in zip(a, b):
    tx, ty = x["over_temperature"], y["over_temperature"]
    print(f"| {x['index']} | {at20(tx):.4f} | {tx['worst']:.4f} ({tx['worst_temperature_c']:g} °C) "
          f"| {at20(ty):.4f} | {ty['worst']:.4f} ({ty['worst_temperature_c']:g} °C) "
          f"| {100 * (ty['worst'] / tx['worst'] - 1):+.0f} % |")
PY
