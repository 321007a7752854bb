/* A plugin whose note declares this ABI but whose table says a newer one. */
#include "hda/plugin.h"

const hda_method *hda_plugin_entry(void);

static const hda_method method = {
    .abi = HDA_ABI_VERSION + 1,
    .size = sizeof method,
    .name = "test-table-abi-new",
    .version = "2.0",
    .summary = "Table built for the plugin ABI after this one",
};

HDA_PLUGIN_DECLARE("test-table-abi-new");
const hda_method *hda_plugin_entry(void) { return &method; }
