/* `hda modes`: eigenfrequencies, mode kinds and strain-energy lobes/peaks. */
#include <getopt.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"

#define USAGE                                                                              \
    "Usage: hda modes [--json] [--modes N] [--peaks lobe|energy] [-o FILE] beam.yaml\n"    \
    "\nEigenfrequencies of the beam with its patches, each mode's kind (bending, axial,\n" \
    "rigid) and its strain-energy lobes: stretches between curvature zeros.  A lobe\n"     \
    "whose maximum sits at a clamped or sliding end is a boundary lobe; the others are\n"  \
    "strain-energy peaks, ranked by the energy they hold.  Spans are in x/L.\n"            \
    "\n  --modes N       bending modes to report (default: analysis.modes)\n"              \
    "  --peaks DEF     peak length: lobe (whole lobe) or energy (the central part\n"       \
    "                  holding analysis.peak_energy of the lobe's energy)\n"               \
    "  --json          machine output\n  -o FILE         write to FILE\n"

typedef struct modes_opts {
    int modes;
    int peak_def; /* -1: from the config */
} modes_opts;

static int modes_opt(hda_cli *cli, int opt, const char *arg, void *data)
{
    modes_opts *o = data;
    if (opt == 'n') {
        long v;
        if (cli_int_option("modes", "--modes", arg, 1, HDA_MAX_MODES, &v))
            return -1;
        o->modes = (int)v;
        return 0;
    }
    if (opt == 'p') {
        if (!strcmp(arg, "lobe"))
            o->peak_def = HDA_PEAK_LOBE;
        else if (!strcmp(arg, "energy"))
            o->peak_def = HDA_PEAK_ENERGY;
        else {
            fprintf(stderr, "hda modes: --peaks expects lobe or energy, got '%s'\n", arg);
            return -1;
        }
        return 0;
    }
    return -1;
}

static void print_text(FILE *out, const hda_config *cfg, const hda_model *m, const hda_modes *md,
                       hda_lobe **lobes, const int *nl)
{
    hda_print(out, "%s: %.1f x %.1f x %.2f mm %s, %s-%s, %d elements, %d DOFs\n", cfg->name,
              cfg->beam.length * 1e3, cfg->beam.width * 1e3, cfg->beam.thickness * 1e3,
              cfg->beam.material->name, hda_bc_name(cfg->beam.bc[0]), hda_bc_name(cfg->beam.bc[1]),
              m->ne, m->ndof);
    fprintf(out, "%4s  %-8s %13s  %4s  %-13s %7s %7s  %s\n", "mode", "kind", "frequency", "lobe",
            "span (x/L)", "max at", "energy", "peak");
    int index = 0;
    for (int i = 0; i < md->n; i++) {
        char idx[16] = "-";
        if (md->kind[i] == HDA_MODE_BENDING)
            snprintf(idx, sizeof idx, "%d", ++index);
        hda_print(out, "%4s  %-8s %10.3f Hz", idx, hda_mode_kind_name(md->kind[i]), md->freq_hz[i]);
        if (md->kind[i] != HDA_MODE_BENDING || !lobes[i]) {
            fputc('\n', out);
            continue;
        }
        for (int k = 0; k < nl[i]; k++) {
            const hda_lobe *lb = &lobes[i][k];
            if (k > 0)
                fprintf(out, "%28s", "");
            hda_print(out, "  %4d  %.3f-%.3f   %7.3f %6.1f%%  ", k + 1, lb->x0, lb->x1, lb->x_max,
                      100 * lb->energy);
            if (lb->boundary)
                fputs("boundary lobe\n", out);
            else
                hda_print(out, "peak %d: %.3f-%.3f\n", lb->rank, lb->peak[0], lb->peak[1]);
        }
    }
}

int cmd_modes(hda_cli *cli, int argc, char **argv)
{
    modes_opts o = {0, -1};
    static const struct option extra[] = {{"modes", required_argument, NULL, 'n'},
                                          {"peaks", required_argument, NULL, 'p'},
                                          {NULL, 0, NULL, 0}};
    int first = cli_parse_file(cli, argc, argv, USAGE, extra, "", modes_opt, &o);
    if (first < 0)
        return cli->status;
    cli_inputs in;
    cli_out doc;
    int rc = cli_begin_output(cli, argv[first], cli->output, &in, &doc);
    if (rc)
        return rc;
    hda_config *cfg;
    hda_model *m;
    if ((rc = cli_load_model(cli, argv[first], &cfg, &m))) {
        cli_out_abort(&doc);
        cli_inputs_free(&in);
        return rc;
    }
    const hda_peak_def def = o.peak_def >= 0 ? (hda_peak_def)o.peak_def : cfg->analysis.peak_def;
    hda_mode_table t;
    rc = hda_mode_table_solve(m, o.modes, def, &t);
    if (!rc && cli->json)
        hda_document_modes(doc.fp, &t);
    else if (!rc)
        print_text(doc.fp, cfg, m, t.modes, t.lobes, t.nlobes);
    else
        rc = cli_fail(rc);
    rc = cli_end_output(rc, &doc);
    cli_inputs_free(&in);
    hda_mode_table_free(&t);
    hda_model_free(m);
    hda_config_free(cfg);
    return rc;
}
