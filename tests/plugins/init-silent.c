/* A plugin whose init fails without saying why. */
#include "hda/plugin.h"

const hda_method *hda_plugin_entry(void);

static int silent_init(const hda_host *host, void **state) { return -1; }

static const hda_method method = {
    .abi = HDA_ABI_VERSION,
    .size = sizeof method,
    .name = "test-init-silent",
    .version = "1",
    .summary = "init() fails and sets no message",
    .init = silent_init,
};

HDA_PLUGIN_DECLARE("test-init-silent");
const hda_method *hda_plugin_entry(void) { return &method; }
