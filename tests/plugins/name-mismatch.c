/* A plugin whose note names another method than its table does. */
#include "hda/plugin.h"

const hda_method *hda_plugin_entry(void);

static const hda_method method = {
    .abi = HDA_ABI_VERSION,
    .size = sizeof method,
    .name = "test-table-name",
    .version = "1.0",
    .summary = "Its note says test-note-name",
};

HDA_PLUGIN_DECLARE("test-note-name");
const hda_method *hda_plugin_entry(void) { return &method; }
