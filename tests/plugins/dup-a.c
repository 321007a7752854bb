/* One of two plugins that both call their method "test-dup". */
#include "hda/plugin.h"

const hda_method *hda_plugin_entry(void);

static const hda_method method = {
    .abi = HDA_ABI_VERSION,
    .size = sizeof method,
    .name = "test-dup",
    .version = "a",
    .summary = "Clashes with dup-b.so",
};

HDA_PLUGIN_DECLARE("test-dup");
const hda_method *hda_plugin_entry(void) { return &method; }
