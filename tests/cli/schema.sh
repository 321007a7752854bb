#!/bin/sh
# Every command's --json document against docs/schema/ on the shipped examples,
# and mutated documents the schemas must refuse (see tests/cli/schema_check.py).
# Debian's python3 carries python3-jsonschema (scripts/install-deps).
cd "$(dirname "$0")/../.." || exit 1
exec "${HDA_DEBIAN_PYTHON:-/usr/bin/python3}" tests/cli/schema_check.py
