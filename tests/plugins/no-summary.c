/* A plugin whose table leaves its summary empty. */
#include "hda/plugin.h"

const hda_method *hda_plugin_entry(void);

static const hda_method method = {
    .abi = HDA_ABI_VERSION,
    .size = sizeof method,
    .name = "test-no-summary",
    .version = "1",
    .summary = NULL,
};

HDA_PLUGIN_DECLARE("test-no-summary");
const hda_method *hda_plugin_entry(void) { return &method; }
