/* A plugin declaring ABI 0, from before the ABI was versioned. */
#include "marker.h"

TEST_MARKER_CONSTRUCTOR("abi-old")

const hda_method *hda_plugin_entry(void);

static const hda_method method = {
    .abi = 0,
    .size = sizeof method,
    .name = "test-abi-old",
    .version = "0.9",
    .summary = "Built for plugin ABI 0",
};

TEST_NOTE(0, "test-abi-old");
const hda_method *hda_plugin_entry(void) { return &method; }
