/* A plugin from before HDA_PLUGIN_DECLARE: a valid table but no note, and a
 * constructor that must never run. */
#include "marker.h"

TEST_MARKER_CONSTRUCTOR("no-note")

const hda_method *hda_plugin_entry(void);

static const hda_method method = {
    .abi = HDA_ABI_VERSION,
    .size = sizeof method,
    .name = "test-no-note",
    .version = "1.0",
    .summary = "Declares no ABI in a note",
};

const hda_method *hda_plugin_entry(void) { return &method; }
