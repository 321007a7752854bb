/* A valid minimal damping method, "test-good", whose init and fini the loader
 * tests watch through the counters it exports. */
#include <stdlib.h>
#include "hda/error.h"
#include "hda/plugin.h"

const hda_method *hda_plugin_entry(void);
extern int test_good_inits, test_good_finis, test_good_bad_state;

/* Read by the unit tests with dlsym() while they hold their own reference. */
int test_good_inits, test_good_finis, test_good_bad_state;

static int good_init(const hda_host *host, void **state)
{
    /* A host that hands over a short or foreign table must be noticed here,
     * because the test cannot see what the loader passed. */
    if (!host || host->abi != HDA_ABI_VERSION || host->size < sizeof *host || !host->error)
        return 1;
    int *s = malloc(sizeof *s);
    if (!s)
        return host->error(HDA_ENOMEM, "test-good: out of memory");
    *s = 2385;
    *state = s;
    test_good_inits++;
    return 0;
}

static void good_fini(void *state)
{
    if (!state || *(int *)state != 2385)
        test_good_bad_state++;
    free(state);
    test_good_finis++;
}

static const hda_method method = {
    .abi = HDA_ABI_VERSION,
    .size = sizeof method,
    .name = "test-good",
    .version = "1.2.3",
    .summary = "A valid minimal method for the loader tests",
    .init = good_init,
    .fini = good_fini,
};

HDA_PLUGIN_DECLARE("test-good");
const hda_method *hda_plugin_entry(void) { return &method; }
