/* A plugin whose table size stops before `summary`, shorter than the ABI allows. */
#include <stddef.h>
#include "hda/plugin.h"

const hda_method *hda_plugin_entry(void);

static const hda_method method = {
    .abi = HDA_ABI_VERSION,
    .size = offsetof(hda_method, summary),
    .name = "test-short",
    .version = "1",
    .summary = "Never read: the size does not cover it",
};

HDA_PLUGIN_DECLARE("test-short");
const hda_method *hda_plugin_entry(void) { return &method; }
