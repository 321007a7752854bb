/* "test-nan-report": a method that adds nothing to the beam and whose report
 * holds a number that is not finite, written through the host's checked
 * printf, so that the CLI tests can watch the host refuse a plugin's NaN. */
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include "hda/error.h"
#include "hda/plugin.h"

const hda_method *hda_plugin_entry(void);

static const hda_host *host;

static int nan_init(const hda_host *h, void **state)
{
    if (!h || h->abi != HDA_ABI_VERSION || h->size < offsetof(hda_host, vprint) + sizeof h->vprint)
        return HDA_EPLUGIN;
    host = h;
    *state = NULL;
    return HDA_OK;
}

static int print(FILE *out, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int rc = host->vprint(out, NULL, fmt, ap);
    va_end(ap);
    return rc;
}

/* A finite number, then NaN: the first must not leave a half document. */
static int nan_report(void *state, hda_patch *patch, const hda_model *m, FILE *out, int json)
{
    int rc = json ? print(out, "\"gain\": %.6g, ", 2.385) : print(out, "  gain %.4g\n", 2.385);
    if (!rc)
        rc = json ? print(out, "\"ratio\": %.6g", NAN) : print(out, "  ratio %.4g\n", NAN);
    return rc;
}

static const hda_method method = {
    .abi = HDA_ABI_VERSION,
    .size = sizeof method,
    .name = "test-nan-report",
    .version = "0.0.1",
    .summary = "A report with a NaN, for the output tests",
    .init = nan_init,
    .patch_report = nan_report,
};

HDA_PLUGIN_DECLARE("test-nan-report");
const hda_method *hda_plugin_entry(void) { return &method; }
