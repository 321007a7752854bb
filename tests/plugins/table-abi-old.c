/* A plugin whose note declares this ABI but whose table says ABI 0: the
 * table is checked too, after loading. */
#include "hda/plugin.h"

const hda_method *hda_plugin_entry(void);

static const hda_method method = {
    .abi = 0,
    .size = sizeof method,
    .name = "test-table-abi-old",
    .version = "0.9",
    .summary = "Table built for plugin ABI 0",
};

HDA_PLUGIN_DECLARE("test-table-abi-old");
const hda_method *hda_plugin_entry(void) { return &method; }
