/* `hda analyze`: per mode the bare and damped frequency, loss factors by MSE,
 * complex eigenvalue and half-power, energy per layer; mass per patch; and
 * each patch's own report (controller settings, margins, saturation). */
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"

#define USAGE                                                                                 \
    "Usage: hda analyze [--json] [--modes N] [--plot DIR] [-o FILE] beam.yaml\n"               \
    "\nFor each bending mode: the bare beam's frequency, the patched beam's, their\n"         \
    "difference, the loss factor three ways (MSE: modal strain energy; complex: complex\n"    \
    "eigenvalue, iterated until the frequency used for frequency-dependent moduli\n"          \
    "converges; half-power: bandwidth of the receptance force_at -> response_at with the\n"   \
    "loops closed, the only one that holds for active damping) and the strain energy\n"       \
    "per layer.  Then the mass of the beam and of each patch, and each patch's report.\n"     \
    "\n  --modes N   bending modes (default analysis.modes)\n  --json      machine output\n"  \
    "  --plot DIR  also write the plots of `hda plot` (SVG and PNG) into DIR\n"              \
    "  -o FILE     write to FILE\n"

typedef struct mode_result {
    double f_bare, f, f_complex;
    double mse, complex_eta;
    int has_complex;
    hda_half_power hp;
    int has_hp;
    char hp_note[160];
    double *energy; /* by layer name index */
} mode_result;

typedef struct analyze_opts {
    int modes;
    const char *plot_dir; /* --plot DIR */
} analyze_opts;

static int analyze_opt(hda_cli *cli, int opt, const char *arg, void *data)
{
    analyze_opts *o = data;
    if (opt == 'p') {
        o->plot_dir = arg;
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

/* Distinct layer names in order of appearance; returns their count. */
static int layer_names(const hda_model *m, const char **names, int *of_layer)
{
    int n = 0;
    for (int l = 0; l < m->nlayer; l++) {
        int k = 0;
        while (k < n && strcmp(names[k], m->layer[l].name))
            k++;
        if (k == n)
            names[n++] = m->layer[l].name;
        of_layer[l] = k;
    }
    return n;
}

int cmd_analyze(hda_cli *cli, int argc, char **argv)
{
    analyze_opts opts = {0, NULL};
    static const struct option extra[] = {{"modes", required_argument, NULL, 'n'},
                                          {"plot", required_argument, NULL, 'p'},
                                          {NULL, 0, NULL, 0}};
    int first = cli_parse_file(cli, argc, argv, USAGE, extra, "", analyze_opt, &opts);
    int nmodes = opts.modes;
    if (first < 0)
        return first == -2 ? 0 : HDA_EINPUT;
    hda_config *cfg;
    hda_model *m;
    int rc = cli_load_model(cli, argv[first], &cfg, &m);
    if (rc)
        return rc;
    if (!nmodes)
        nmodes = cfg->analysis.modes;
    hda_model *bare = NULL;
    hda_modes *bm = NULL;
    mode_result *res = calloc((size_t)nmodes + 1, sizeof *res);
    double *phi = malloc((size_t)m->ndof * sizeof *phi);
    double *frac = malloc((size_t)(m->nlayer + 1) * sizeof *frac);
    const char **names = malloc((size_t)(m->nlayer + 1) * sizeof *names);
    int *of_layer = malloc((size_t)(m->nlayer + 1) * sizeof *of_layer);
    double *energy = calloc((size_t)(nmodes + 1) * (m->nlayer + 1), sizeof *energy);
    if (!res || !phi || !frac || !names || !of_layer || !energy)
        rc = hda_error(HDA_ENOMEM, "out of memory");
    const int nnames = rc ? 0 : layer_names(m, names, of_layer);
    /* Bare frequencies, one more than reported to bound the last half-power band. */
    if (!rc && !(rc = hda_model_bare(cfg, &bare)))
        rc = hda_modes_solve(bare, 100.0, nmodes + 1, &bm);
    const double L = cfg->beam.length;
    double f_next = 0;
    for (int r = 1; !rc && r <= nmodes + 1; r++) {
        mode_result *mr = &res[r - 1];
        mr->energy = energy + (size_t)(r - 1) * (m->nlayer + 1);
        if ((rc = hda_mode_at_own_frequency(m, r, bm->freq_hz[hda_modes_bending(bm, r)], &mr->f,
                                            phi)))
            break;
        if (r == nmodes + 1) {
            f_next = mr->f;
            break;
        }
        mr->f_bare = bm->freq_hz[hda_modes_bending(bm, r)];
        /* Equal meshes give equal frequencies up to round-off: print 0, not -0.000. */
        if (fabs(mr->f - mr->f_bare) < 1e-9 * mr->f_bare)
            mr->f = mr->f_bare;
        if ((rc = hda_loss_mse(m, mr->f, phi, &mr->mse, frac)))
            break;
        for (int l = 0; l < m->nlayer; l++)
            mr->energy[of_layer[l]] += frac[l];
        if (hda_loss_complex(m, mr->f, phi, &mr->f_complex, &mr->complex_eta, NULL) == HDA_OK)
            mr->has_complex = 1;
        hda_error_clear();
    }
    /* Half-power bands between geometric means of neighbouring modes. */
    for (int r = 1; !rc && r <= nmodes; r++) {
        mode_result *mr = &res[r - 1];
        double lo = r > 1 ? sqrt(res[r - 2].f * mr->f) : mr->f / 3;
        double hi = sqrt(mr->f * (r < nmodes ? res[r].f : f_next));
        if (hda_loss_half_power(m, 1, cfg->analysis.force_at * L, cfg->analysis.response_at * L,
                                lo, hi, &mr->hp) == HDA_OK)
            mr->has_hp = 1;
        else
            snprintf(mr->hp_note, sizeof mr->hp_note, "%s", hda_errmsg());
        hda_error_clear();
    }
    FILE *out = rc ? NULL : cli_output(cli);
    if (rc) {
        rc = cli_fail(rc);
    } else if (!out) {
        rc = HDA_EINPUT;
    } else if (cli->json) {
        fputs("{\"modes\": [", out);
        for (int r = 1; r <= nmodes; r++) {
            const mode_result *mr = &res[r - 1];
            fprintf(out, "%s\n  {\"index\": %d, \"kind\": \"bending\", \"frequency_hz\": %.9g, "
                    "\"bare_frequency_hz\": %.9g, \"delta_f_hz\": %.6g, \"loss_factor\": "
                    "{\"mse\": %.6g", r > 1 ? "," : "", r, mr->f, mr->f_bare, mr->f - mr->f_bare,
                    mr->mse);
            if (mr->has_complex)
                fprintf(out, ", \"complex\": %.6g", mr->complex_eta);
            if (mr->has_hp)
                fprintf(out, ", \"half_power\": %.6g", mr->hp.eta);
            fputs("}", out);
            if (mr->has_complex)
                fprintf(out, ", \"complex_frequency_hz\": %.9g", mr->f_complex);
            if (mr->has_hp)
                fprintf(out, ", \"half_power_peak_hz\": %.9g", mr->hp.f_peak);
            fputs(", \"energy\": {", out);
            for (int k = 0; k < nnames; k++) {
                fprintf(out, "%s", k ? ", " : "");
                cli_json_string(out, names[k]);
                fprintf(out, ": %.6g", mr->energy[k]);
            }
            fputs("}}", out);
        }
        fprintf(out, "],\n \"mass\": {\"beam_kg\": %.6g, \"patches_kg\": [", m->beam_mass);
        for (int p = 0; p < m->npatch; p++)
            fprintf(out, "%s%.6g", p ? ", " : "", m->patch[p].mass);
        fputs("]}", out);
        if (m->npatch) {
            fputs(",\n \"patches\": [", out);
            for (int p = 0; p < m->npatch && !rc; p++) {
                hda_patch *pt = &m->patch[p];
                fprintf(out, "%s\n  {\"method\": ", p ? "," : "");
                cli_json_string(out, pt->method->name);
                fprintf(out, ", \"span\": [%.6g, %.6g], \"mass_kg\": %.6g", pt->span[0],
                        pt->span[1], pt->mass);
                if (pt->method->patch_report) {
                    fputs(", ", out);
                    rc = pt->method->patch_report(pt->method_state, pt, m, out, 1);
                }
                fputc('}', out);
            }
            fputs("]", out);
        }
        fputs("}\n", out);
    } else {
        fprintf(out, "%s: %d elements, %d DOFs, %d patch%s\n", cfg->name, m->ne, m->ndof,
                m->npatch, m->npatch == 1 ? "" : "es");
        fprintf(out, "%4s %11s %11s %9s %9s %9s %10s", "mode", "bare [Hz]", "f [Hz]", "df [Hz]",
                "eta MSE", "eta cplx", "eta 1/2-pw");
        for (int k = 0; k < nnames; k++)
            fprintf(out, " %*s", energy_width(names[k]), names[k]);
        fputc('\n', out);
        for (int r = 1; r <= nmodes; r++) {
            const mode_result *mr = &res[r - 1];
            fprintf(out, "%4d %11.3f %11.3f %+9.3f %9.4g ", r, mr->f_bare, mr->f,
                    mr->f - mr->f_bare, mr->mse);
            if (mr->has_complex)
                fprintf(out, "%9.4g ", mr->complex_eta);
            else
                fprintf(out, "%9s ", "-");
            if (mr->has_hp)
                fprintf(out, "%10.4g", mr->hp.eta);
            else
                fprintf(out, "%10s", "-");
            for (int k = 0; k < nnames; k++)
                fprintf(out, " %*.2f%%", energy_width(names[k]) - 1, 100 * mr->energy[k]);
            fputc('\n', out);
        }
        fputs("(energy: share of the mode's strain energy per layer; '-': see notes)\n", out);
        for (int r = 1; r <= nmodes; r++)
            if (!res[r - 1].has_hp)
                fprintf(out, "note: mode %d half-power: %s\n", r, res[r - 1].hp_note);
        fprintf(out, "\nmass: beam %.2f g", 1e3 * m->beam_mass);
        for (int p = 0; p < m->npatch; p++)
            fprintf(out, ", patch %d (%s %.3f-%.3f) %.2f g", p + 1, m->patch[p].method->name,
                    m->patch[p].span[0], m->patch[p].span[1], 1e3 * m->patch[p].mass);
        fputc('\n', out);
        for (int p = 0; p < m->npatch && !rc; p++) {
            hda_patch *pt = &m->patch[p];
            if (!pt->method->patch_report)
                continue;
            fprintf(out, "\npatch %d: %s, x/L %.3f-%.3f (%.1f-%.1f mm)\n", p + 1, pt->method->name,
                    pt->span[0], pt->span[1], 1e3 * pt->span[0] * L, 1e3 * pt->span[1] * L);
            rc = pt->method->patch_report(pt->method_state, pt, m, out, 0);
        }
    }
    if (rc && out)
        rc = cli_fail(rc);
    cli_close_output(out);
    if (!rc && opts.plot_dir)
        rc = cli_plot_all(cli, cfg, opts.plot_dir);
    free(res);
    free(phi);
    free(frac);
    free(names);
    free(of_layer);
    free(energy);
    hda_modes_free(bm);
    hda_model_free(bare);
    hda_model_free(m);
    hda_config_free(cfg);
    return rc;
}
