/* A plugin built against a later header of the same ABI, whose table has a
 * slot this host does not know; the host must ignore it. */
#include "hda/plugin.h"

const hda_method *hda_plugin_entry(void);

struct longer {
    hda_method m;
    int (*future_slot)(void *state);
};

static const struct longer table = {
    .m = {
        .abi = HDA_ABI_VERSION,
        .size = sizeof table,
        .name = "test-long",
        .version = "1.1",
        .summary = "Has one slot more than this host knows",
    },
    .future_slot = NULL,
};

HDA_PLUGIN_DECLARE("test-long");
const hda_method *hda_plugin_entry(void) { return &table.m; }
