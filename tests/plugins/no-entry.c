/* A shared object that misspells the entry symbol, so it is no plugin. */
#include "hda/plugin.h"

const hda_method *hda_plugin_entri(void);

static const hda_method method = {
    .abi = HDA_ABI_VERSION,
    .size = sizeof method,
    .name = "test-no-entry",
    .version = "1",
    .summary = "Exports hda_plugin_entri instead of hda_plugin_entry",
};

const hda_method *hda_plugin_entri(void) { return &method; }

HDA_PLUGIN_DECLARE("test-no-entry");
