#!/bin/sh
# The generated family of beams of issue 9 (tests/cli/design_family.py): every
# boundary pair, sizes, materials, widths, targets, amplitudes and points;
# HDA_FAMILY_SEED / HDA_FAMILY_SIZE reproduce or resize it.  Each document is
# also checked against its JSON Schema (Debian's python3-jsonschema).
cd "$(dirname "$0")/../.." || exit 1
exec "${HDA_DEBIAN_PYTHON:-/usr/bin/python3}" tests/cli/design_family.py
