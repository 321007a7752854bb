#!/bin/sh
# hda analyze --json on every shipped example against tests/stored/ (see
# tests/cli/stored_outputs.py): a refactoring must not move the numbers.
cd "$(dirname "$0")/../.." || exit 1
exec python3 tests/cli/stored_outputs.py
