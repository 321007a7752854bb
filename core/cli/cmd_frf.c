/* `hda frf`: the receptance between the config's force and response points
 * on a logarithmic frequency grid, open or closed loop. */
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"
#include "measured.h"

#define USAGE                                                                                \
    "Usage: hda frf [--csv|--json] [--points N] [--band LO:HI] [--open] [-o FILE] beam.yaml\n" \
    "       hda frf --measured FILE.csv [--csv|--json] [-o FILE] beam.yaml\n"                   \
    "\nReceptance w(response_at) / F(force_at) in m/N on a logarithmic grid over\n"          \
    "analysis.band, with every active loop closed unless --open.  CSV columns:\n"            \
    "frequency_hz, magnitude_m_per_n, phase_deg.\n"                                          \
    "\n  --points N   grid points (default 400, at most 2000)\n"                          \
    "  --band LO:HI  override analysis.band: two frequencies joined by ':' or ',',\n"       \
    "                in Hz or with units ('10:500', '10 Hz:2 kHz', '5,1e3')\n"             \
    "  --open        open loop (controllers off)\n"                                          \
    "  --json        {\"frf\": [{\"frequency_hz\", \"magnitude_m_per_n\", \"phase_deg\"}]}\n"   \
    "  --measured FILE.csv  a measured FRF (header 'frequency [Hz], magnitude [m/N],\n"   \
    "                phase [deg]', phase optional) set against this receptance, loops\n"    \
    "                closed: each target mode's peak and half-power eta, model and\n"       \
    "                measured, and their differences (text table, --csv rows, or the\n"     \
    "                JSON member \"measured\" beside \"frf\")\n"                              \
    "  -o FILE       write to FILE\n"

typedef struct frf_opts {
    long points;
    int open;
    int has_band;         /* --band given */
    double band[2];       /* its frequencies, Hz */
    const char *measured; /* --measured FILE.csv, or NULL */
    int shaped;           /* --points or --band given */
} frf_opts;

/* Parses --band's "LO:HI" (or "LO,HI"), each a frequency with or without
 * a unit, into band[] in Hz.  One argument, so that --band takes no word
 * from the operands.  Returns 0, or HDA_EINPUT after a message. */
static int parse_band(const char *text, double band[2])
{
    const char *sep = strpbrk(text, ":,");
    if (!sep || strpbrk(sep + 1, ":,")) {
        fprintf(stderr, "hda frf: --band expects LO:HI, two frequencies joined by ':' or ',' "
                "(e.g. 10:500 or '10 Hz:2 kHz'), got '%s'\n", text);
        return HDA_EINPUT;
    }
    char part[2][128];
    if ((size_t)(sep - text) >= sizeof part[0] || strlen(sep + 1) >= sizeof part[1]) {
        fprintf(stderr, "hda frf: --band: a frequency of more than %zu characters in '%.40s...'\n",
                sizeof part[0] - 1, text);
        return HDA_EINPUT;
    }
    snprintf(part[0], sizeof part[0], "%.*s", (int)(sep - text), text);
    snprintf(part[1], sizeof part[1], "%s", sep + 1);
    for (int k = 0; k < 2; k++) {
        char why[400] = "";
        if (hda_unit_parse_in(part[k], HDA_RANGE_FREQUENCY, 0, &band[k], why, sizeof why)) {
            fprintf(stderr, "hda frf: --band: %s (its %s, in '%s')\n", why, k ? "HI" : "LO", text);
            return HDA_EINPUT;
        }
    }
    if (!(band[1] > band[0])) {
        fprintf(stderr, "hda frf: --band: %g Hz is not below %g Hz\n", band[0], band[1]);
        return HDA_EINPUT;
    }
    return 0;
}

static int frf_opt(hda_cli *cli, int opt, const char *arg, void *data)
{
    frf_opts *o = data;
    if (opt == 'n' || opt == 'b')
        o->shaped = 1;
    if (opt == 'n')
        return cli_int_option("frf", "--points", arg, 2, CLI_MAX_CURVE_POINTS, &o->points);
    if (opt == 'M') {
        o->measured = arg;
        return 0;
    }
    if (opt == 'O') {
        o->open = 1;
        return 0;
    }
    if (opt == 'b') {
        o->has_band = 1;
        return parse_band(arg, o->band) ? -1 : 0;
    }
    return -1;
}

int cmd_frf(hda_cli *cli, int argc, char **argv)
{
    frf_opts o = {400, 0, 0, {0, 0}, NULL, 0};
    static const struct option extra[] = {{"points", required_argument, NULL, 'n'},
                                          {"open", no_argument, NULL, 'O'},
                                          {"band", required_argument, NULL, 'b'},
                                          {"measured", required_argument, NULL, 'M'},
                                          {NULL, 0, NULL, 0}};
    int first = cli_parse_file(cli, argc, argv, USAGE, extra, "", frf_opt, &o);
    if (first < 0)
        return cli->status;
    if (o.measured && o.open) {
        fprintf(stderr, "hda frf: --open does not apply to --measured, which compares with "
                "the receptance with the loops closed\n%s", USAGE);
        return HDA_EINPUT;
    }
    if (o.measured && o.shaped && !cli->json) {
        fprintf(stderr, "hda frf: --points and --band shape the model's curve, which "
                "--measured prints only with --json\n%s", USAGE);
        return HDA_EINPUT;
    }
    /* With --measured the text and CSV outputs are the comparison alone. */
    const int curve = !o.measured || cli->json;
    cli_inputs in;
    cli_out doc;
    int rc = cli_begin_output(cli, argv[first], cli->output, &in, &doc);
    if (rc)
        return rc;
    cli_measured meas = {0};
    if (o.measured && ((rc = cli_inputs_add(&in, o.measured)) ||
                       (cli->output && (rc = cli_inputs_refuse(&in, cli->output, "the output"))) ||
                       (rc = cli_measured_load(o.measured, &meas)))) {
        cli_out_abort(&doc);
        cli_inputs_free(&in);
        return cli_fail(rc);
    }
    double band[2];
    hda_config *cfg;
    hda_model *m;
    if ((rc = cli_load_model(cli, argv[first], &cfg, &m))) {
        cli_out_abort(&doc);
        cli_inputs_free(&in);
        cli_measured_free(&meas);
        return rc;
    }
    band[0] = cfg->analysis.band[0];
    band[1] = cfg->analysis.band[1];
    if (o.has_band)
        memcpy(band, o.band, sizeof band);
    double *f = NULL;
    double complex *H = NULL;
    if (!rc && curve) {
        f = malloc((size_t)o.points * sizeof *f);
        H = malloc((size_t)o.points * sizeof *H);
        if (!f || !H)
            rc = cli_fail(hda_error(HDA_ENOMEM, "out of memory for %ld points", o.points));
    }
    if (!rc && curve) {
        hda_frf_log_grid(band[0], band[1], (int)o.points, f);
        rc = hda_frf_response(m, !o.open, (int)o.points, f, H);
        if (rc)
            rc = cli_fail(rc);
    }
    cli_peak_pair pairs[HDA_MAX_DESIGN_TARGETS];
    int npairs = 0;
    if (!rc && o.measured && (rc = cli_measured_compare(cli, cfg, &meas, pairs, &npairs)))
        rc = cli_fail(rc);
    if (!rc && o.measured && !cli->json) {
        rc = cli->csv ? cli_measured_csv(doc.fp, pairs, npairs)
                      : cli_measured_text(doc.fp, cfg, &meas, pairs, npairs);
        /* A refused number: the commit below says so and drops the output. */
        if (rc)
            rc = hda_print_refused() ? 0 : cli_fail(rc);
    } else if (!rc) {
        FILE *out = doc.fp;
        if (cli->json && o.measured) {
            /* The model's curve, then the member "measured" beside it. */
            hda_document_frf_curve(out, (int)o.points, f, H);
            fputs(",\n", out);
            if ((rc = cli_measured_json(out, &meas, pairs, npairs)))
                rc = hda_print_refused() ? 0 : cli_fail(rc);
            fputs("}\n", out);
        } else if (cli->json) {
            hda_document_frf(out, (int)o.points, f, H);
        } else {
            fputs("frequency_hz,magnitude_m_per_n,phase_deg\n", out);
            for (long k = 0; k < o.points; k++)
                hda_print_named(out, "a CSV row", "%.9g,%.9g,%.6g\n", f[k], cabs(H[k]),
                                carg(H[k]) * 180 / M_PI);
        }
    }
    rc = cli_end_output(rc, &doc);
    cli_inputs_free(&in);
    free(f);
    free(H);
    cli_measured_free(&meas);
    hda_model_free(m);
    hda_config_free(cfg);
    return rc;
}
