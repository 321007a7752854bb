/* A plugin whose init fails with its own message, set through the host. */
#include "hda/error.h"
#include "hda/plugin.h"

const hda_method *hda_plugin_entry(void);

static int fail_init(const hda_host *host, void **state)
{
    return host->error(HDA_EINPUT, "licence file /nonexistent/test.lic is missing");
}

static void fail_fini(void *state)
{
    /* The loader must not call fini after a failed init; crashing says so. */
    __builtin_trap();
}

static const hda_method method = {
    .abi = HDA_ABI_VERSION,
    .size = sizeof method,
    .name = "test-init-fail",
    .version = "1",
    .summary = "init() fails with a message",
    .init = fail_init,
    .fini = fail_fini,
};

HDA_PLUGIN_DECLARE("test-init-fail");
const hda_method *hda_plugin_entry(void) { return &method; }
