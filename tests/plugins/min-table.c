/* A plugin built against a header that knew only the table's mandatory head:
 * the smallest table the ABI accepts, with every optional slot absent. */
#include "hda/plugin.h"

const hda_method *hda_plugin_entry(void);

/* The layout of hda_method up to, not including, init. */
struct head_only {
    unsigned abi;
    size_t size;
    const char *name, *version, *summary;
};

static const struct head_only table = {
    HDA_ABI_VERSION, sizeof table, "test-min", "1.0", "Only the mandatory slots",
};

HDA_PLUGIN_DECLARE("test-min");
const hda_method *hda_plugin_entry(void) { return (const hda_method *)(const void *)&table; }
