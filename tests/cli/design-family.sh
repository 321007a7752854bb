#!/bin/sh
# The generated family of beams of issue 9 (tests/cli/design_family.py): every
# boundary pair, sizes, materials, widths, targets, amplitudes and points;
# HDA_FAMILY_SEED / HDA_FAMILY_SIZE reproduce or resize it.
cd "$(dirname "$0")/../.." || exit 1
exec python3 tests/cli/design_family.py
