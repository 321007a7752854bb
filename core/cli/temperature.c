/* The loss factors over a temperature range as analyze and design print
 * them: a table row per mode in text, an "over_temperature" member in JSON. */
#include <math.h>
#include "cli.h"

void cli_temperature_header(FILE *out, const char *first, const double *t, int n)
{
    fprintf(out, "%-6s", first);
    for (int k = 0; k < n; k++)
        hda_print_named(out, "temperature", " %8.4g \u00B0C", t[k] - 273.15);
    fprintf(out, " %12s\n", "worst");
}

void cli_temperature_row(FILE *out, int mode, const double *t, const hda_half_power *hp,
                         const unsigned char *ok, int n)
{
    fprintf(out, "%4d  ", mode);
    for (int k = 0; k < n; k++) {
        if (ok[k])
            hda_print_named(out, "eta", " %11.4g", hp[k].eta);
        else
            fprintf(out, " %11s", "-");
    }
    int at;
    const double worst = hda_worst_over_temperature(n, hp, ok, &at);
    hda_print_named(out, "worst eta", " %6.4g at %g \u00B0C\n", worst, t[at] - 273.15);
}
