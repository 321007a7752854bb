/* A plugin whose note's method name fills its field without a NUL. */
#include "marker.h"

const hda_method *hda_plugin_entry(void);

static const hda_method method = {
    .abi = HDA_ABI_VERSION,
    .size = sizeof method,
    .name = "test-long-name",
    .version = "1.0",
    .summary = "Its declared name has no end",
};

/* Sixty characters: C lets the array drop the terminating NUL. */
TEST_NOTE(HDA_ABI_VERSION, "test-long-name-test-long-name-test-long-name-test-long-name-");
const hda_method *hda_plugin_entry(void) { return &method; }
