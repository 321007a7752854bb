/* `hda identify`: a layer's complex modulus from a specimen's measured
 * resonances by ASTM E756 and by FE inversion side by side, a master curve
 * through the inverted points, and a materials entry (docs/identify.md). */
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"
#include "plot.h"
#include "hda/identify.h"
#include "hda/master.h"
#include "hda/table.h"

#define USAGE                                                                                 \
    "Usage: hda identify [--measured FILE.csv] [--json] [-o FILE] [--material-out FILE]\n"    \
    "                    [--name NAME] [--plot FILE.svg] specimen.yaml\n"                     \
    "\nThe complex modulus of the specimen's identified layer (identify: {patch, layer,\n"   \
    "fit}; by default patch 1's core) at each measured point (measured: or --measured),\n"  \
    "two ways: ASTM E756's closed forms (standard specimens only) and the FE inversion\n"   \
    "(hda's complex eigenvalue matched to the measured frequency and loss factor by\n"     \
    "Newton's method).  Then a master curve (WLF shift, smoothed table) through the\n"    \
    "inverted points, with its residuals; `identify: {fit: constant}` gives one modulus\n"  \
    "from all the loss factors instead.\n"                                                  \
    "\n  --measured FILE   the points from a CSV with units in its header: mode,\n"         \
    "                    temperature [degC], bare_frequency [Hz], frequency [Hz],\n"          \
    "                    loss_factor\n"                                                    \
    "  --material-out FILE  write the identified material as a materials entry\n"          \
    "  --name NAME       its name (default: the specimen's file name + '-identified')\n"     \
    "  --plot FILE       G' and eta of the master curve against reduced frequency, with\n"   \
    "                    the points, SVG or PNG (by the extension)\n"                         \
    "  --json            machine output\n  -o FILE           write to FILE\n"              \
    "\nExit status 3 when a point does not converge (each one named in a note).\n"

typedef struct identify_opts {
    const char *measured, *material_out, *name, *plot;
} identify_opts;

static int identify_opt(hda_cli *cli, int opt, const char *arg, void *data)
{
    identify_opts *o = data;
    switch (opt) {
    case 'm': o->measured = arg; return 0;
    case 'M': o->material_out = arg; return 0;
    case 'N': o->name = arg; return 0;
    case 'P': o->plot = arg; return 0;
    default: return -1;
    }
}

/* The points of --measured FILE into spec; located errors. */
static int read_csv(const hda_config *cfg, const char *file, hda_identify_spec *spec)
{
    hda_table *t;
    int rc = hda_table_load(file, &t);
    if (rc)
        return rc;
    const double *mode, *temp, *bare, *f, *eta;
    const int n = hda_table_rows(t);
    const unsigned need_f = spec->fit == HDA_IDENTIFY_POINTWISE ? 0 : HDA_OPTIONAL;
    if (n > HDA_MAX_MEASURED)
        rc = hda_table_cell_error(t, HDA_MAX_MEASURED, "mode", "%d measured points: at most %d",
                                  n, HDA_MAX_MEASURED);
    if (!rc && !(rc = hda_table_column(t, "mode", HDA_DIM_NONE, HDA_POSITIVE, &mode)) &&
        !(rc = hda_table_column(t, "temperature", HDA_DIM_TEMPERATURE, 0, &temp)) &&
        !(rc = hda_table_column(t, "bare_frequency", HDA_DIM_FREQUENCY,
                                HDA_OPTIONAL | HDA_POSITIVE, &bare)) &&
        !(rc = hda_table_column(t, "frequency", HDA_DIM_FREQUENCY, need_f | HDA_POSITIVE, &f)))
        rc = hda_table_column(t, "loss_factor", HDA_DIM_NONE, HDA_POSITIVE, &eta);
    for (int i = 0; !rc && i < n; i++) {
        hda_measured *p = &spec->point[i];
        memset(p, 0, sizeof *p);
        /* The reader's own location of the row, for notes. */
        hda_table_cell_error(t, i, "mode", "row %d", i + 1);
        snprintf(p->where, sizeof p->where, "%s", hda_errmsg());
        hda_error_clear();
        if (mode[i] != floor(mode[i]) || mode[i] > cfg->analysis.modes)
            rc = hda_table_cell_error(t, i, "mode", "expected a whole mode number from 1 to %d "
                                      "(analysis.modes), got %g", cfg->analysis.modes, mode[i]);
        else if (temp[i] < HDA_RANGE_TEMPERATURE.lo || temp[i] > HDA_RANGE_TEMPERATURE.hi)
            rc = hda_table_cell_error(t, i, "temperature", "expected %g to %g degC, got %g degC",
                                      HDA_RANGE_TEMPERATURE.lo - 273.15,
                                      HDA_RANGE_TEMPERATURE.hi - 273.15, temp[i] - 273.15);
        else if (eta[i] > HDA_RANGE_LOSS_FACTOR.hi)
            rc = hda_table_cell_error(t, i, "loss_factor", "expected at most %g, got %g",
                                      HDA_RANGE_LOSS_FACTOR.hi, eta[i]);
        if (rc)
            break;
        p->mode = (int)mode[i];
        p->temp_k = temp[i];
        p->bare_hz = bare ? bare[i] : 0;
        p->f_hz = f ? f[i] : 0;
        p->eta = eta[i];
        rc = hda_identify_point_check(cfg, spec, p);
    }
    if (!rc) {
        spec->npoint = n;
        snprintf(spec->source, sizeof spec->source, "%s", hda_table_file(t));
    }
    hda_table_free(t);
    return rc;
}

/* What the identified layer's modulus is called: G (a core's shear) or E. */
static const char *modulus_name(const hda_identify_spec *spec)
{
    return spec->layer == HDA_IDENTIFY_CORE ? "G" : "E";
}

/* Relative difference of ASTM's value from the FE one. */
static double rel(double astm, double fe)
{
    return (astm - fe) / fe;
}

/* The FE points a master curve goes through: converged ones, as shear
 * moduli (a free layer's E' / 3: an incompressible polymer). */
static int fit_points(const hda_identify_spec *spec, const hda_identify_result *res,
                      hda_modulus_point *mp)
{
    int n = 0;
    for (int i = 0; i < res->npoint; i++)
        if (res->fe[i].status == HDA_OK)
            mp[n++] = (hda_modulus_point){spec->point[i].f_hz, spec->point[i].temp_k,
                                          res->fe[i].storage /
                                              (spec->layer == HDA_IDENTIFY_CORE ? 1 : 3),
                                          res->fe[i].eta};
    return n;
}

static void text_points(FILE *out, const hda_identify_spec *spec, const hda_identify_result *res)
{
    const char *G = modulus_name(spec);
    char astm[32], fe_head[32], diff[32];
    snprintf(astm, sizeof astm, "ASTM %s' [Pa]", G);
    snprintf(fe_head, sizeof fe_head, "FE %s' [Pa]", G);
    snprintf(diff, sizeof diff, "dASTM %s'", G);
    fprintf(out, "%4s %8s %10s %10s %8s | %12s %8s | %12s %8s %3s %9s | %8s %8s\n", "mode",
            "T [degC]", "bare [Hz]", "f [Hz]", "eta", astm, "eta_v", fe_head, "eta_v", "it",
            "residual", diff, "d eta_v");
    for (int i = 0; i < res->npoint; i++) {
        const hda_measured *p = &spec->point[i];
        const hda_astm_point *a = &res->astm[i];
        const hda_fe_point *fe = &res->fe[i];
        hda_print(out, "%4d %8.2f ", p->mode, p->temp_k - 273.15);
        if (p->bare_hz > 0)
            hda_print(out, "%10.4f ", p->bare_hz);
        else
            fprintf(out, "%10s ", "-");
        if (p->f_hz > 0)
            hda_print(out, "%10.4f ", p->f_hz);
        else
            fprintf(out, "%10s ", "-");
        hda_print(out, "%8.4g | ", p->eta);
        if (a->ok)
            hda_print(out, "%12.5g %8.4g | ", a->storage, a->eta);
        else
            fprintf(out, "%12s %8s | ", "n/a", "");
        if (fe->status == HDA_OK)
            hda_print(out, "%12.5g %8.4g %3d %9.2g | ", fe->storage, fe->eta, fe->iterations,
                      fe->residual);
        else
            fprintf(out, "%12s %8s %3s %9s | ", "failed", "", "", "");
        if (a->ok && fe->status == HDA_OK)
            hda_print(out, "%+7.1f%% %+7.1f%%\n", 100 * rel(a->storage, fe->storage),
                      100 * rel(a->eta, fe->eta));
        else
            fprintf(out, "%8s %8s\n", "-", "-");
    }
}

static void text_report(FILE *out, const hda_config *cfg, const hda_identify_spec *spec,
                        const hda_identify_result *res)
{
    fprintf(out, "%s: patch %d's %s (%s*), %s fit of %d point%s from %s\n", cfg->name,
            spec->patch + 1, spec->layer == HDA_IDENTIFY_CORE ? "core" : "free layer",
            modulus_name(spec), spec->fit == HDA_IDENTIFY_CONSTANT ? "constant" : "pointwise",
            res->npoint, res->npoint == 1 ? "" : "s", spec->source);
    if (res->standard)
        fprintf(out, "ASTM E756: %s specimen\n", res->standard);
    else
        fprintf(out, "ASTM E756: n/a: not a standard specimen: %s\n", res->not_standard);
    if (spec->fit == HDA_IDENTIFY_CONSTANT) {
        const hda_fe_point *fe = &res->fe[0];
        hda_print(out, "FE inversion: %s' = %.5g Pa, eta_v = %.4g (%d iterations, largest "
                  "|ln(model/measured)| %.2g)\n", modulus_name(spec), fe->storage, fe->eta,
                  fe->iterations, fe->residual);
        fprintf(out, "%4s %8s %10s %9s %9s\n", "mode", "T [degC]", "f [Hz]", "eta meas",
                "eta model");
        for (int i = 0; i < res->npoint; i++)
            hda_print(out, "%4d %8.2f %10.4f %9.4g %9.4g\n", spec->point[i].mode,
                      spec->point[i].temp_k - 273.15, res->fe[i].f_model, spec->point[i].eta,
                      res->fe[i].eta_model);
    } else {
        text_points(out, spec, res);
        if (res->standard)
            fputs("(ASTM's closed forms take the bare beam's mode shape, pure shear in the core "
                  "and a massless perfect bond; the FE inversion keeps the specimen's real shear "
                  "field: they part where shear is high, docs/identify.md)\n", out);
        for (int i = 0; i < res->npoint; i++)
            if (!res->astm[i].ok && res->standard)
                fprintf(out, "note: point %d: ASTM n/a: %s\n", i + 1, res->astm[i].why);
    }
    for (int i = 0; i < res->npoint; i++)
        if (res->fe[i].status != HDA_OK) {
            fprintf(out, "note: not converged: %s\n", res->fe[i].note);
            if (spec->fit == HDA_IDENTIFY_CONSTANT)
                break;
        }
}

static void text_master(FILE *out, const hda_master_fit *fit, const hda_modulus_point *mp,
                        int n, const double *rs, const double *re)
{
    hda_master_params pr;
    hda_master_fit_params(fit, &pr);
    fputs("\nMaster curve (WLF shift, smoothed table) through the FE points:\n", out);
    if (pr.shifted)
        hda_print(out, "  WLF: C1 = %.4g, C2 = %.4g K, T_ref = %.2f degC\n", pr.c1, pr.c2,
                  pr.t_ref_k - 273.15);
    else
        hda_print(out, "  one temperature (%.2f degC): no shift fitted\n", pr.t_ref_k - 273.15);
    hda_print(out, "  smoothed table: %d nodes a half decade apart, smoothing %.3g\n", pr.nnode,
              pr.smoothing);
    hda_print(out, "  reduced frequencies %.3g to %.3g Hz\n", pr.fr_min_hz, pr.fr_max_hz);
    fprintf(out, "  %8s %10s %9s %9s\n", "T [degC]", "f [Hz]", "dG' [%]", "deta [%]");
    for (int i = 0; i < n; i++)
        hda_print(out, "  %8.2f %10.4f %+9.2f %+9.2f\n", mp[i].temp_k - 273.15, mp[i].f_hz,
                  100 * rs[i], 100 * re[i]);
    hda_print(out, "  residuals: G' rms %.2f %%, max %.2f %%; eta rms %.2f %%, max %.2f %%\n",
              100 * pr.rms_storage, 100 * pr.max_storage, 100 * pr.rms_eta, 100 * pr.max_eta);
}

static void json_points(FILE *out, const hda_identify_spec *spec, const hda_identify_result *res)
{
    fputs(",\n \"points\": [", out);
    for (int i = 0; i < res->npoint; i++) {
        const hda_measured *p = &spec->point[i];
        const hda_astm_point *a = &res->astm[i];
        const hda_fe_point *fe = &res->fe[i];
        hda_print(out, "%s\n  {\"mode\": %d, \"temperature_c\": %.6g", i ? "," : "", p->mode,
                  p->temp_k - 273.15);
        if (p->bare_hz > 0)
            hda_print(out, ", \"bare_frequency_hz\": %.9g", p->bare_hz);
        if (p->f_hz > 0)
            hda_print(out, ", \"frequency_hz\": %.9g", p->f_hz);
        hda_print(out, ", \"loss_factor\": %.6g", p->eta);
        if (spec->fit == HDA_IDENTIFY_POINTWISE) {
            fputs(", \"astm\": {", out);
            if (a->ok)
                hda_print(out, "\"storage_pa\": %.6g, \"eta\": %.6g}", a->storage, a->eta);
            else {
                fputs("\"note\": ", out);
                hda_json_string(out, a->why);
                fputc('}', out);
            }
            hda_print(out, ", \"fe\": {\"converged\": %s, \"storage_pa\": %.6g, \"eta\": %.6g, "
                      "\"iterations\": %d, \"residual\": %.3g",
                      fe->status == HDA_OK ? "true" : "false", fe->storage, fe->eta,
                      fe->iterations, fe->residual);
            if (fe->status != HDA_OK) {
                fputs(", \"note\": ", out);
                hda_json_string(out, fe->note);
            }
            fputc('}', out);
            if (a->ok && fe->status == HDA_OK)
                hda_print(out, ", \"astm_minus_fe\": {\"storage\": %.4g, \"eta\": %.4g}",
                          rel(a->storage, fe->storage), rel(a->eta, fe->eta));
        } else {
            hda_print(out, ", \"model_frequency_hz\": %.9g, \"model_loss_factor\": %.6g",
                      fe->f_model, fe->eta_model);
        }
        fputc('}', out);
    }
    fputs("]", out);
}

static void json_report(FILE *out, const hda_config *cfg, const hda_identify_spec *spec,
                        const hda_identify_result *res)
{
    fputs("{\"specimen\": ", out);
    hda_json_string(out, cfg->name);
    fputs(", \"source\": ", out);
    hda_json_string(out, spec->source);
    fprintf(out, ", \"patch\": %d, \"layer\": \"%s\", \"modulus\": \"%s\", \"fit\": \"%s\"",
            spec->patch + 1, spec->layer == HDA_IDENTIFY_CORE ? "core" : "free-layer",
            modulus_name(spec), spec->fit == HDA_IDENTIFY_CONSTANT ? "constant" : "pointwise");
    if (res->standard)
        fprintf(out, ",\n \"astm_specimen\": \"%s\"", res->standard);
    else {
        fputs(",\n \"astm_not_applicable\": ", out);
        hda_json_string(out, res->not_standard);
    }
    if (spec->fit == HDA_IDENTIFY_CONSTANT) {
        const hda_fe_point *fe = &res->fe[0];
        hda_print(out, ",\n \"constant\": {\"converged\": %s, \"storage_pa\": %.6g, \"eta\": "
                  "%.6g, \"iterations\": %d, \"residual\": %.3g",
                  fe->status == HDA_OK ? "true" : "false", fe->storage, fe->eta, fe->iterations,
                  fe->residual);
        if (fe->status != HDA_OK) {
            fputs(", \"note\": ", out);
            hda_json_string(out, fe->note);
        }
        fputc('}', out);
    }
    json_points(out, spec, res);
}

static void json_master(FILE *out, const hda_master_fit *fit, const double *rs, const double *re,
                        int n)
{
    hda_master_params pr;
    hda_master_fit_params(fit, &pr);
    fputs(",\n \"master_curve\": {\"parameters\": {", out);
    const char *name, *unit;
    double v;
    for (int i = 0; hda_master_fit_param(fit, i, &name, &v, &unit) == HDA_OK; i++) {
        fprintf(out, "%s", i ? ", " : "");
        hda_json_string(out, name);
        hda_print_named(out, name, ": %.6g", v);
    }
    hda_error_clear();
    fprintf(out, "}, \"shifted\": %s", pr.shifted ? "true" : "false");
    hda_print(out, ", \"reduced_frequency_hz\": [%.6g, %.6g], \"rms_storage\": %.4g, "
              "\"max_storage\": %.4g, \"rms_eta\": %.4g, \"max_eta\": %.4g, \"residuals\": [",
              pr.fr_min_hz, pr.fr_max_hz, pr.rms_storage, pr.max_storage, pr.rms_eta,
              pr.max_eta);
    for (int i = 0; i < n; i++)
        hda_print(out, "%s{\"storage\": %.4g, \"eta\": %.4g}", i ? ", " : "", rs[i], re[i]);
    fputs("]}", out);
}

/* A materials entry of the constant fit, in the format of
 * configs/materials.yaml, indented for a `materials:` mapping. */
static int write_constant_material(FILE *out, const char *name, const char *source,
                                   const hda_identify_spec *spec, const hda_identify_result *res)
{
    const double s = spec->layer == HDA_IDENTIFY_CORE ? 1 : 3;
    fprintf(out, "  %s:\n    model: constant\n", name);
    hda_print(out, "    shear_modulus: %.6g Pa\n    loss_factor: %.6g\n    density: %.6g "
              "kg/m^3\n", res->fe[0].storage / s, res->fe[0].eta, res->density);
    fputs("    source: ", out);
    hda_json_string(out, source); /* a JSON string is a YAML double-quoted scalar */
    fputc('\n', out);
    return HDA_OK;
}

/* The default entry name: the specimen file's base name + "-identified". */
static void default_name(const char *file, char *buf, size_t len)
{
    const char *b = strrchr(file, '/');
    b = b ? b + 1 : file;
    size_t n = strcspn(b, ".");
    snprintf(buf, len, "%.*s-identified", (int)(n < 100 ? n : 100), b);
}

/* The master curve through res's FE points: prints it into doc and writes
 * the materials entry and the plot where asked.  Returns an exit status. */
static int master_part(FILE *out, int json, const identify_opts *o, const char *name,
                       const char *source, const hda_identify_spec *spec,
                       const hda_identify_result *res, FILE *mat_out)
{
    hda_modulus_point mp[HDA_MAX_MEASURED];
    double rs[HDA_MAX_MEASURED], re[HDA_MAX_MEASURED];
    const int n = fit_points(spec, res, mp);
    hda_master_fit *fit = NULL;
    int rc = hda_master_fit_points(mp, n, 0, &fit);
    if (rc) {
        /* Too few points for a curve is no failure of the identification,
         * unless a material was asked for. */
        if (!mat_out && !o->plot && rc == HDA_EINPUT) {
            if (json) {
                fputs(",\n \"master_curve\": {\"note\": ", out);
                hda_json_string(out, hda_errmsg());
                fputc('}', out);
            } else {
                fprintf(out, "\nMaster curve: n/a: %s\n", hda_errmsg());
            }
            hda_error_clear();
            return 0;
        }
        return cli_fail(rc);
    }
    if ((rc = hda_master_fit_residuals(fit, mp, n, rs, re))) {
        hda_master_fit_free(fit);
        return cli_fail(rc);
    }
    if (json)
        json_master(out, fit, rs, re, n);
    else
        text_master(out, fit, mp, n, rs, re);
    if (!rc && mat_out)
        rc = hda_master_fit_write_material(fit, name, source, res->density, mat_out);
    if (!rc && o->plot) {
        rc = cli_plot_master(fit, mp, n, o->plot);
        plot_cleanup(); /* the one plot of the run: release cairo's caches */
    }
    hda_master_fit_free(fit);
    return rc ? cli_fail(rc) : 0;
}

int cmd_identify(hda_cli *cli, int argc, char **argv)
{
    identify_opts o = {0};
    static const struct option extra[] = {{"measured", required_argument, NULL, 'm'},
                                          {"material-out", required_argument, NULL, 'M'},
                                          {"name", required_argument, NULL, 'N'},
                                          {"plot", required_argument, NULL, 'P'},
                                          {NULL, 0, NULL, 0}};
    int first = cli_parse_file(cli, argc, argv, USAGE, extra, "", identify_opt, &o);
    if (first < 0)
        return cli->status;
    const char *file = argv[first];
    cli_inputs in = {0};
    cli_out doc = {0}, mat = {0};
    doc.fd = mat.fd = -1;
    /* The measurement file is an input too: neither output may replace it. */
    int rc = cli_inputs_of(cli, file, &in);
    if (!rc && o.measured)
        rc = cli_inputs_add(&in, o.measured);
    if (!rc)
        rc = cli_out_open(&doc, cli->output, &in);
    if (!rc && o.material_out)
        rc = cli_out_open(&mat, o.material_out, &in);
    if (!rc && o.plot)
        rc = cli_inputs_refuse(&in, o.plot, "the plot");
    if (rc) {
        cli_out_abort(&doc);
        cli_out_abort(&mat);
        cli_inputs_free(&in);
        return cli_fail(rc);
    }
    hda_config *cfg = NULL;
    hda_identify_spec *spec = calloc(1, sizeof *spec);
    hda_identify_result *res = calloc(1, sizeof *res);
    if (!rc && (!spec || !res))
        rc = cli_fail(hda_error(HDA_ENOMEM, "out of memory"));
    if (!rc && (rc = hda_config_load(file, cli->datadir, &cfg)))
        rc = cli_fail(rc);
    if (!rc && (rc = hda_identify_spec_read(cfg, !o.measured, spec)))
        rc = cli_fail(rc);
    if (!rc && o.measured && (rc = read_csv(cfg, o.measured, spec)))
        rc = cli_fail(rc);
    if (!rc && (rc = hda_identify_run(cfg, &cli->plugins, spec, res)))
        rc = cli_fail(rc);
    char name[160], source[600];
    if (!rc) {
        if (o.name)
            snprintf(name, sizeof name, "%s", o.name);
        else
            default_name(file, name, sizeof name);
        snprintf(source, sizeof source, "Identified by hda identify from %s (%s): FE inversion "
                 "of the complex-eigenvalue frequency and loss factor%s.", spec->source,
                 cfg->name, spec->fit == HDA_IDENTIFY_CONSTANT
                                ? ", one constant modulus from the loss factors"
                                : ", fitted by a WLF-shifted smoothed master curve");
        FILE *out = doc.fp;
        if (cli->json)
            json_report(out, cfg, spec, res);
        else
            text_report(out, cfg, spec, res);
        if (spec->fit == HDA_IDENTIFY_POINTWISE)
            rc = master_part(out, cli->json, &o, name, source, spec, res, o.material_out ? mat.fp
                                                                                         : NULL);
        else if (o.material_out && res->nfailed == 0)
            rc = write_constant_material(mat.fp, name, source, spec, res);
        if (cli->json)
            fputs("}\n", out);
        if (!rc && res->nfailed) {
            fprintf(stderr, "hda identify: %d point%s did not converge (see the notes)\n",
                    res->nfailed, res->nfailed == 1 ? "" : "s");
            rc = HDA_ENUMERIC;
            /* The report with its notes is still the answer to give. */
            if (cli_out_commit(&doc))
                rc = cli_fail(HDA_ENUMERIC);
            doc.fp = NULL;
        }
    }
    if (doc.fp)
        rc = cli_end_output(rc, &doc);
    if (o.material_out) {
        if (!rc) {
            if (!cli->quiet)
                fprintf(stderr, "hda identify: material '%s' written to %s\n", name,
                        o.material_out);
            rc = cli_end_output(rc, &mat);
        } else {
            cli_out_abort(&mat);
        }
    }
    cli_inputs_free(&in);
    hda_config_free(cfg);
    free(spec);
    free(res);
    return rc;
}
