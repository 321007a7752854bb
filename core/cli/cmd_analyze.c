/* `hda analyze`: per mode the bare and damped frequency, loss factors by MSE,
 * complex eigenvalue and half-power, energy per layer; mass per patch; and
 * each patch's own report (controller settings, margins, saturation). */
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"
#include "report.h"

#define USAGE                                                                                 \
    "Usage: hda analyze [--json] [--modes N] [--plot DIR] [--report FILE] [-o FILE] beam.yaml\n"               \
    "\nFor each bending mode: the bare beam's frequency, the patched beam's, their\n"         \
    "difference, the loss factor three ways (MSE: modal strain energy; complex: complex\n"    \
    "eigenvalue, iterated until the frequency used for frequency-dependent moduli\n"          \
    "converges; half-power: bandwidth of the receptance force_at -> response_at with the\n"   \
    "loops closed, the only one that holds for active damping) and the strain energy\n"       \
    "per layer.  Then the mass of the beam and of each patch, and each patch's report.\n"     \
    "\n  --modes N   bending modes (default analysis.modes)\n  --json      machine output\n"  \
    "  --plot DIR  also write the plots of `hda plot` (SVG and PNG) into DIR\n"              \
    "  --report FILE  also write the report as one self-contained HTML page with its plots\n" \
    "  -o FILE     write to FILE\n"

typedef struct analyze_opts {
    int modes;
    const char *plot_dir; /* --plot DIR */
    const char *report;   /* --report FILE */
} analyze_opts;

static int analyze_opt(hda_cli *cli, int opt, const char *arg, void *data)
{
    analyze_opts *o = data;
    if (opt == 'p') {
        o->plot_dir = arg;
        return 0;
    }
    if (opt == 'R') {
        o->report = arg;
        return 0;
    }
    long v;
    if (opt != 'n' || cli_int_option("analyze", "--modes", arg, 1, HDA_MAX_MODES, &v))
        return -1;
    o->modes = (int)v;
    return 0;
}

/* Width of a layer's energy column: its name, at least 8. */
static int energy_width(const char *name)
{
    int n = (int)strlen(name);
    return n < 8 ? 8 : n;
}

/* The text report: the modes' table and notes, masses, each patch's
 * report; returns the first failing report's status. */
static int write_text(FILE *out, const hda_config *cfg, hda_model *m, const hda_analysis *an,
                      const hda_analysis_result *res)
{
    int rc = HDA_OK;
    const double L = cfg->beam.length;
    fprintf(out, "%s: %d elements, %d DOFs, %d patch%s\n", cfg->name, m->ne, m->ndof,
            m->npatch, m->npatch == 1 ? "" : "es");
    fprintf(out, "%4s %11s %11s %9s %9s %9s %10s", "mode", "bare [Hz]", "f [Hz]", "df [Hz]",
            "eta MSE", "eta cplx", "eta 1/2-pw");
    for (int k = 0; k < res->nlayer_names; k++)
        fprintf(out, " %*s", energy_width(res->layer_name[k]), res->layer_name[k]);
    fputc('\n', out);
    for (int r = 1; r <= res->nmodes; r++) {
        const hda_mode_result *mr = &res->mode[r - 1];
        hda_print_named(out, "a frequency", "%4d %11.3f %11.3f %+9.3f ", r, mr->f_bare, mr->f,
                        mr->f - mr->f_bare);
        hda_print_named(out, "eta MSE", "%9.4g ", mr->mse);
        if (mr->has_complex)
            hda_print_named(out, "eta cplx", "%9.4g ", mr->complex_eta);
        else
            fprintf(out, "%9s ", "-");
        if (mr->has_hp)
            hda_print_named(out, "eta 1/2-pw", "%10.4g", mr->hp.eta);
        else
            fprintf(out, "%10s", "-");
        for (int k = 0; k < res->nlayer_names; k++)
            hda_print_named(out, res->layer_name[k], " %*.2f%%", energy_width(res->layer_name[k]) - 1,
                            100 * mr->energy[k]);
        fputc('\n', out);
    }
    fputs("(energy: share of the mode's strain energy per layer; '-': see notes)\n", out);
    for (int r = 1; r <= res->nmodes; r++) {
        if (!res->mode[r - 1].has_complex)
            fprintf(out, "note: mode %d complex: %s\n", r, res->mode[r - 1].complex_note);
        if (!res->mode[r - 1].has_hp)
            fprintf(out, "note: mode %d half-power: %s\n", r, res->mode[r - 1].hp_note);
    }
    for (int r = 1, header = 0; r <= res->nmodes; r++) {
        const double *t;
        const hda_half_power *hp;
        const unsigned char *ok;
        const int nt = hda_analysis_over_temperature(an, r, &t, &hp, &ok);
        if (!nt)
            continue;
        if (!header++) {
            hda_print(out, "\nhalf-power loss factor over %g-%g \u00B0C (modes and controllers as at "
                      "%g \u00B0C; '-': no peak in the mode's band)\n", t[0] - 273.15,
                      t[nt - 1] - 273.15, cfg->analysis.temperature - 273.15);
            cli_temperature_header(out, "mode", t, nt);
        }
        cli_temperature_row(out, r, t, hp, ok, nt);
    }
    hda_print(out, "\nmass: beam %.2f g", 1e3 * m->beam_mass);
    for (int p = 0; p < m->npatch; p++)
        hda_print(out, ", patch %d (%s %.3f-%.3f) %.2f g", p + 1, m->patch[p].method->name,
                  m->patch[p].span[0], m->patch[p].span[1], 1e3 * m->patch[p].mass);
    fputc('\n', out);
    for (int p = 0; p < m->npatch && !rc; p++) {
        hda_patch *pt = &m->patch[p];
        if (!pt->method->patch_report)
            continue;
        hda_print(out, "\npatch %d: %s, x/L %.3f-%.3f (%.1f-%.1f mm)\n", p + 1,
                  pt->method->name, pt->span[0], pt->span[1], 1e3 * pt->span[0] * L,
                  1e3 * pt->span[1] * L);
        rc = pt->method->patch_report(pt->method_state, pt, m, out, 0);
    }
    return rc;
}

int cmd_analyze(hda_cli *cli, int argc, char **argv)
{
    analyze_opts opts = {0, NULL, NULL};
    static const struct option extra[] = {{"modes", required_argument, NULL, 'n'},
                                          {"plot", required_argument, NULL, 'p'},
                                          {"report", required_argument, NULL, 'R'},
                                          {NULL, 0, NULL, 0}};
    int first = cli_parse_file(cli, argc, argv, USAGE, extra, "", analyze_opt, &opts);
    int nmodes = opts.modes;
    if (first < 0)
        return cli->status;
    /* Outputs first: an unwritable one fails before the computation. */
    cli_inputs in;
    cli_out doc;
    cli_outdir plots = {0};
    cli_report html = {.path = opts.report};
    int rc = cli_begin_output(cli, argv[first], cli->output, &in, &doc);
    if (rc)
        return rc;
    hda_config *cfg = NULL;
    hda_analysis *an = NULL;
    hda_analysis_opts ao = hda_analysis_defaults();
    ao.modes = nmodes;
    if ((rc = hda_config_load(argv[first], cli->datadir, &cfg)))
        rc = cli_fail(rc);
    else if ((rc = hda_analysis_new(cfg, &cli->plugins, &ao, &an)))
        rc = cli_fail(rc);
    else if (opts.plot_dir)
        rc = cli_plot_begin(cfg, opts.plot_dir, &in, &plots);
    if (!rc)
        rc = cli_report_begin(&html, &in, &doc);
    if (rc) {
        cli_plot_end(rc, &plots, &in);
        cli_out_abort(&doc);
        cli_inputs_free(&in);
        hda_analysis_free(an);
        hda_config_free(cfg);
        return rc;
    }
    hda_model *m = hda_analysis_model(an);
    rc = hda_analysis_run(an);
    const hda_analysis_result *res = hda_analysis_result_of(an);
    FILE *out = doc.fp;
    const int computed = !rc;
    if (rc) {
        rc = cli_fail(rc);
    } else if (cli->json) {
        rc = hda_document_analyze(out, an);
    } else {
        rc = write_text(out, cfg, m, an, res);
    }
    /* A patch report that failed; when it refused a number, the commit
     * says so and drops the report. */
    if (computed && rc)
        rc = hda_print_refused() ? 0 : cli_fail(rc);
    if (!rc && opts.plot_dir && !hda_print_refused())
        rc = cli_plot_all(cli, cfg, &plots);
    if (!rc && !hda_print_refused())
        rc = cli_report_analysis(&html, cli, argv[first], cfg, an);
    rc = cli_report_end(rc, &html);
    rc = cli_end_output(rc, &doc);
    rc = cli_plot_end(rc, &plots, &in);
    cli_inputs_free(&in);
    hda_analysis_free(an);
    hda_config_free(cfg);
    return rc;
}
