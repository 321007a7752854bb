#!/bin/sh
# The ABI guard (tests/abi/check.py): the public types match the layout
# recorded for this HDA_ABI_VERSION, and the guard fails on each kind of
# change it exists to catch, on a copy of the headers and of the record.
. "$(dirname "$0")/lib.sh"

expect_status 0 python3 tests/abi/check.py
expect_stdout '^ABI [0-9]+: [0-9]+ public types as recorded$'

# A copy to break: the headers and the record, found through the variables.
cp -R core/include "$T_TMP/inc"
cp tests/abi/layout.txt "$T_TMP/layout.txt"
guard() { env HDA_ABI_INCLUDE="$T_TMP/inc" HDA_ABI_LAYOUT="$T_TMP/layout.txt" python3 tests/abi/check.py "$@"; }
restore() { rm -rf "$T_TMP/inc"; cp -R core/include "$T_TMP/inc"; cp tests/abi/layout.txt "$T_TMP/layout.txt"; }

# A member inserted in a struct plugins read, under the same number: refused.
sed -i 's/^    double mass;        \/\* kg, set at assembly \*\//    double mass;\n    int extra;/' "$T_TMP/inc/hda/model.h"
expect_status 1 guard
expect_stdout "^  struct hda_patch changed at member 7: 'unsigned fields' is now 'int extra'$"
expect_stdout '^raise HDA_ABI_VERSION in core/include/hda/plugin.h'
# --update will not record it under the old number either.
expect_status 1 guard --update
check "the record is unchanged" cmp -s "$T_TMP/layout.txt" tests/abi/layout.txt

# An array size changed through a macro: refused.
restore
sed -i 's/HDA_NFIELD = 16/HDA_NFIELD = 24/' "$T_TMP/inc/hda/model.h"
expect_status 1 guard
expect_stdout 'enum anonymous HDA_F_W changed'

# A slot appended to the host table is compatible: recorded by --update.
restore
sed -i 's/^} hda_host;/    int (*later)(void);\n} hda_host;/' "$T_TMP/inc/hda/plugin.h"
expect_status 1 guard
expect_stdout '^compatible additions not yet recorded \(struct hda_host\)'
expect_status 0 guard --update
expect_status 0 guard
# ... but a slot inserted in its middle is not.
restore
sed -i 's/^    int (\*build_mass)(hda_build \*b, double kg);/    int (*early)(void);\n&/' "$T_TMP/inc/hda/plugin.h"
expect_status 1 guard
expect_stdout 'struct hda_host changed at member'

# A dimension added just before HDA_DIM_COUNT_ is compatible: recorded
# by --update; one inserted among the others renumbers them and is not.
restore
sed -i 's/^    HDA_DIM_COUNT_$/    HDA_DIM_LATER,\n&/' "$T_TMP/inc/hda/config.h"
expect_status 1 guard
expect_stdout '^compatible additions not yet recorded \(enum hda_dim\)'
expect_status 0 guard --update
expect_status 0 guard
restore
sed -i 's/^    HDA_DIM_LENGTH, .*/    HDA_DIM_EARLY,\n&/' "$T_TMP/inc/hda/config.h"
expect_status 1 guard
expect_stdout 'enum hda_dim changed at member 1'

# A new number without a new record: the guard asks for --update, which
# records it; the record then holds the new number.
restore
sed -i 's/#define HDA_ABI_VERSION [0-9]*/#define HDA_ABI_VERSION 99/' "$T_TMP/inc/hda/plugin.h"
expect_status 1 guard
expect_stdout 'HDA_ABI_VERSION is 99 but tests/abi/layout.txt records ABI'
expect_status 0 guard --update
check "the record names ABI 99" grep -qx 'abi 99' "$T_TMP/layout.txt"
expect_status 0 guard

done_testing
