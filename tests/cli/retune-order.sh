#!/bin/sh
# RETUNE-ORDER in verify: the layout's controllers must be what re-tuning
# every loop on the combined layout from scratch, highest target first,
# gives (as design does).  A layout design wrote passes to the last digit;
# one setting moved by 1e-4 or a hand-set controller fails, and the message
# names the settings hda's re-tuning chooses; `tune: true` passes.
. "$(dirname "$0")/lib.sh"
EX=configs/examples

expect_status 0 hda design -o "$T_TMP/layout.yaml" $EX/paper-cantilever.yaml
expect_stdout '^  pass +RETUNE-ORDER .*re-tuned on the combined layout for modes 3, 2, 1$'
expect_status 0 hda verify "$T_TMP/layout.yaml"
expect_stdout '^  pass +RETUNE-ORDER .*the controllers are those re-tuning on the combined layout gives, for modes 3, 2, 1 \(settings to the last digit\)$'

# One gain off by 1e-4 (relative): no longer the re-tuning's controller.
python3 - "$T_TMP/layout.yaml" "$T_TMP/nudged.yaml" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
m = re.search(r"gain: ([0-9.e+-]+), damping", text)
g = float(m.group(1))
open(sys.argv[2], "w").write(text[:m.start(1)] + repr(g * (1 + 1e-4)) + text[m.end(1):])
PY
expect_status 1 hda verify "$T_TMP/nudged.yaml"
# (patch 1 is mode 3's acld patch since the example lists acld)
expect_stdout '^  fail +RETUNE-ORDER .*patch 1: the acld controller is not the one re-tuning on the combined layout from the highest target down gives \(cut-off [0-9.]+ Hz, gain [0-9.]+, damping 0\.[0-9]+\): its settings differ by 0\.01 % \(want <= 0\.0001 %\)$'
# Every other rule keeps its status: the nudge changes nothing else.
expect_stdout '^ +16 pass, 2 warn, 1 fail, 6 n/a, 0 unchecked$'

# A controller set by hand fails and names the settings to use instead.
expect_status 1 hda verify $EX/ad-mode1.yaml
expect_stdout '^  fail +RETUNE-ORDER .*patch 1: the piezo-ad controller is not the one re-tuning .*gives \(cut-off 23\.9 Hz, gain 5\.91, damping 0\.30\)'

# tune: true, the same layout: hda's own re-tuning, so it passes.
expect_status 0 hda verify $EX/ad-tuned.yaml
expect_stdout '^  pass +RETUNE-ORDER .*for modes 2, 1 \(settings to the last digit\)$'

done_testing
