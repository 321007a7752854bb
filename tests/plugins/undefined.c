/* A plugin that calls a function nobody defines, as one linked against a
 * missing library would; RTLD_NOW must refuse it at load time. */
#include "hda/plugin.h"

const hda_method *hda_plugin_entry(void);
int hda_test_no_such_function(void);

static int undefined_init(const hda_host *host, void **state)
{
    return hda_test_no_such_function();
}

static const hda_method method = {
    .abi = HDA_ABI_VERSION,
    .size = sizeof method,
    .name = "test-undefined",
    .version = "1",
    .summary = "Needs a symbol nobody provides",
    .init = undefined_init,
};

HDA_PLUGIN_DECLARE("test-undefined");
const hda_method *hda_plugin_entry(void) { return &method; }
