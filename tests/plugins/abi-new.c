/* A plugin built for an ABI newer than the host's. */
#include "hda/plugin.h"

const hda_method *hda_plugin_entry(void);

static const hda_method method = {
    .abi = HDA_ABI_VERSION + 1,
    .size = sizeof method,
    .name = "test-abi-new",
    .version = "9.0",
    .summary = "Built for the next plugin ABI",
};

const hda_method *hda_plugin_entry(void) { return &method; }
