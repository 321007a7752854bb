/* A plugin built for an ABI newer than the host's, declared in its note, with
 * a constructor that must never run. */
#include "marker.h"

TEST_MARKER_CONSTRUCTOR("abi-new")

const hda_method *hda_plugin_entry(void);

static const hda_method method = {
    .abi = HDA_ABI_VERSION + 1,
    .size = sizeof method,
    .name = "test-abi-new",
    .version = "2.0",
    .summary = "Built for the plugin ABI after this one",
};

TEST_NOTE(HDA_ABI_VERSION + 1, "test-abi-new");
const hda_method *hda_plugin_entry(void) { return &method; }
