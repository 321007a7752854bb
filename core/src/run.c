/* The analysis object of run.h: one pipeline from a config to the per-mode
 * results that analyze, sweep, plot and verify report. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "hda/error.h"
#include "hda/plugin.h"
#include "hda/progress.h"
#include "hda/run.h"

struct hda_analysis {
    const hda_config *cfg;
    hda_analysis_opts opts;   /* modes resolved; select points at own copy */
    unsigned char *select;    /* modes entries, or NULL */
    hda_model *m;
    int ran;
    hda_analysis_result res;
    double *energy;           /* (modes + 1) x (nlayer + 1) */
    int *of_layer;            /* layer -> layer-name index */
    int ntemp;                /* temperatures of the range, 1 for one temperature */
    double temp[HDA_MAX_TEMPERATURES];
    hda_half_power *temp_hp;  /* modes x ntemp, with a range */
    unsigned char *temp_ok;
    unsigned char *temp_done; /* modes: the row was computed */
};

hda_analysis_opts hda_analysis_defaults(void)
{
    return (hda_analysis_opts){.modes = 0, .keep = NULL, .check = 1, .what = HDA_ANALYSIS_ALL,
                               .select = NULL, .keep_going = 0,
                               .progress = "analyze: half-power bands"};
}

/* The options' own errors, before any model is built. */
static int check_opts(const hda_config *cfg, const hda_analysis_opts *o, int modes)
{
    if (modes < 1 || modes > HDA_MAX_MODES)
        return hda_error(HDA_EINPUT, "analysis: %d modes asked for; 1 to %d can be analysed",
                         modes, HDA_MAX_MODES);
    if (o->keep) {
        if (o->nkeep != cfg->npatch)
            return hda_error(HDA_EINPUT, "analysis: the keep array has %d entries but %s has %d "
                             "patch%s", o->nkeep, hda_doc_file(cfg->doc), cfg->npatch,
                             cfg->npatch == 1 ? "" : "es");
        for (int p = 0; p < o->nkeep; p++)
            if (o->keep[p] > 1)
                return hda_error(HDA_EINPUT, "analysis: keep[%d] is %d; expected 0 (drop the "
                                 "patch) or 1 (keep it)", p, o->keep[p]);
    }
    if (o->select) {
        int any = 0;
        for (int r = 0; r < modes; r++)
            any |= o->select[r] != 0;
        if (!any)
            return hda_error(HDA_EINPUT, "analysis: the select array selects no mode");
    }
    if (o->what & ~(unsigned)HDA_ANALYSIS_ALL)
        return hda_error(HDA_EINPUT, "analysis: unknown flags 0x%x in what", o->what);
    return HDA_OK;
}

int hda_analysis_new(const hda_config *cfg, const struct hda_plugins *plugins,
                     const hda_analysis_opts *opts, hda_analysis **out)
{
    *out = NULL;
    hda_analysis_opts o = opts ? *opts : hda_analysis_defaults();
    if (!cfg)
        return hda_error(HDA_EINPUT, "analysis: no config");
    if (!o.modes)
        o.modes = cfg->analysis.modes;
    int rc = check_opts(cfg, &o, o.modes);
    if (rc)
        return rc;
    hda_analysis *a = calloc(1, sizeof *a);
    if (!a)
        return hda_error(HDA_ENOMEM, "out of memory for an analysis");
    a->cfg = cfg;
    a->opts = o;
    a->opts.keep = NULL; /* used here only */
    if (o.select) {
        if (!(a->select = malloc((size_t)o.modes))) {
            free(a);
            return hda_error(HDA_ENOMEM, "out of memory for an analysis");
        }
        memcpy(a->select, o.select, (size_t)o.modes);
        a->opts.select = a->select;
    }
    if ((rc = hda_model_from_config_subset(cfg, plugins, o.keep, o.check, &a->m))) {
        hda_analysis_free(a);
        return rc;
    }
    *out = a;
    return HDA_OK;
}

int hda_analysis_check(hda_analysis *a)
{
    return hda_model_check_patches(a->m);
}

hda_model *hda_analysis_model(hda_analysis *a) { return a ? a->m : NULL; }

const hda_analysis_result *hda_analysis_result_of(const hda_analysis *a)
{
    return a && a->ran ? &a->res : NULL;
}

void hda_analysis_free(hda_analysis *a)
{
    if (!a)
        return;
    free(a->res.mode);
    free(a->res.layer_name);
    free(a->energy);
    free(a->of_layer);
    free(a->select);
    free(a->temp_hp);
    free(a->temp_ok);
    free(a->temp_done);
    hda_model_free(a->m);
    free(a);
}

/* The receptance every command ranks and reports: force_at -> response_at
 * of m's config, loops closed, found in [f_lo, f_hi] by search. */
static int response_search(const hda_model *m, double f_lo, double f_hi, hda_half_power *out,
                           int (*search)(const hda_model *, int, double, double, double,
                                         double, hda_half_power *))
{
    if (!m->cfg)
        return hda_error(HDA_EINPUT, "half-power: the model was not built from a config, so "
                         "it has no force_at and response_at");
    const double L = m->cfg->beam.length;
    return search(m, 1, m->cfg->analysis.force_at * L, m->cfg->analysis.response_at * L, f_lo,
                  f_hi, out);
}

int hda_response_half_power(const hda_model *m, double f_lo, double f_hi, hda_half_power *out)
{
    return response_search(m, f_lo, f_hi, out, hda_loss_half_power);
}

int hda_response_peak(const hda_model *m, double f_lo, double f_hi, hda_half_power *out)
{
    return response_search(m, f_lo, f_hi, out, hda_loss_peak);
}

/* Distinct layer names in order of appearance into res; of_layer maps. */
static void name_layers(hda_analysis *a)
{
    const hda_model *m = a->m;
    hda_analysis_result *res = &a->res;
    for (int l = 0; l < m->nlayer; l++) {
        int k = 0;
        while (k < res->nlayer_names && strcmp(res->layer_name[k], m->layer[l].name))
            k++;
        if (k == res->nlayer_names)
            res->layer_name[res->nlayer_names++] = m->layer[l].name;
        a->of_layer[l] = k;
    }
}

/* A mode that is not there: fatal, or with keep_going a note and HDA_OK. */
static int mode_missing(const hda_analysis *a, hda_mode_result *mr, int rc, const char *what)
{
    if (!a->opts.keep_going)
        return rc;
    snprintf(mr->note, sizeof mr->note, "%s", what);
    hda_error_clear();
    return HDA_OK;
}

/* Mode r at its own frequency into mr (and phi), its MSE, energies and
 * complex loss factor when selected. */
static int one_mode(hda_analysis *a, const hda_modes *bm, int r, hda_mode_result *mr,
                    double *phi, double *frac)
{
    const hda_model *m = a->m;
    const int ib = hda_modes_bending(bm, r);
    if (ib < 0)
        return mode_missing(a, mr, hda_error(HDA_ENUMERIC, "the bare beam has no bending mode "
                                             "%d", r), "the mode was not found");
    int rc = hda_mode_at_own_frequency(m, r, bm->freq_hz[ib], &mr->f, phi);
    if (!rc && !isfinite(mr->f))
        rc = hda_error(HDA_ENUMERIC, "mode %d: the frequency is not finite", r);
    if (rc)
        return mode_missing(a, mr, rc, "the mode was not found");
    mr->found = 1;
    if (r > a->opts.modes)
        return HDA_OK; /* the mode above: its frequency bounds the last band */
    mr->f_bare = bm->freq_hz[ib];
    /* Equal meshes give equal frequencies up to round-off: print 0, not -0.000. */
    if (fabs(mr->f - mr->f_bare) < 1e-9 * mr->f_bare)
        mr->f = mr->f_bare;
    if (a->select && !a->select[r - 1])
        return HDA_OK;
    if ((rc = hda_loss_mse(m, mr->f, phi, &mr->mse, frac))) {
        if (!a->opts.keep_going)
            return rc;
        hda_error_clear();
    } else {
        mr->has_mse = isfinite(mr->mse);
        for (int l = 0; l < m->nlayer; l++)
            mr->energy[a->of_layer[l]] += frac[l];
    }
    if (!(a->opts.what & HDA_ANALYSIS_COMPLEX))
        return HDA_OK;
    /* A loss factor that is not finite is one that was not found: '-'
     * with a note, as the report's legend says. */
    if (hda_loss_complex(m, mr->f, phi, &mr->f_complex, &mr->complex_eta, NULL) != HDA_OK)
        snprintf(mr->complex_note, sizeof mr->complex_note, "%s", hda_errmsg());
    else if (!isfinite(mr->complex_eta) || !isfinite(mr->f_complex))
        snprintf(mr->complex_note, sizeof mr->complex_note, "the loss factor is not finite");
    else
        mr->has_complex = 1;
    hda_error_clear();
    return HDA_OK;
}

/* The half-power loss factor of mode r (index r - 1 of all, which holds
 * modes + 1 entries) in the band between its found neighbours. */
static void one_band(const hda_analysis *a, hda_mode_result *all, int r)
{
    hda_mode_result *mr = &all[r - 1];
    const hda_mode_result *below = r > 1 ? &all[r - 2] : NULL, *above = &all[r];
    double band[2];
    hda_mode_band(below && below->found ? below->f : 0, mr->f, above->found ? above->f : 0,
                  band);
    if (hda_response_half_power(a->m, band[0], band[1], &mr->hp) != HDA_OK)
        snprintf(mr->hp_note, sizeof mr->hp_note, "%s", hda_errmsg());
    else if (!isfinite(mr->hp.eta) || !isfinite(mr->hp.f_peak))
        snprintf(mr->hp_note, sizeof mr->hp_note, "the loss factor is not finite");
    else
        mr->has_hp = 1;
    hda_error_clear();
    if (a->ntemp > 1 && mr->has_hp) {
        const size_t row = (size_t)(r - 1) * a->ntemp;
        if (hda_response_over_temperature(a->m, a->ntemp, a->temp, band[0], band[1],
                                          a->temp_hp + row, a->temp_ok + row) == HDA_OK)
            a->temp_done[r - 1] = 1;
        else
            snprintf(mr->hp_note, sizeof mr->hp_note, "over the temperature range: %s",
                     hda_errmsg());
        hda_error_clear();
    }
}

int hda_analysis_over_temperature(const hda_analysis *a, int r, const double **t,
                                  const hda_half_power **hp, const unsigned char **ok)
{
    if (a->ntemp < 2 || !a->ran || r < 1 || r > a->opts.modes || !a->temp_done[r - 1])
        return 0;
    const size_t row = (size_t)(r - 1) * a->ntemp;
    *t = a->temp;
    *hp = a->temp_hp + row;
    *ok = a->temp_ok + row;
    return a->ntemp;
}

int hda_analysis_run(hda_analysis *a)
{
    if (a->ran || a->res.mode)
        return hda_error(HDA_EINPUT, "analysis: run once per analysis object");
    const hda_model *m = a->m;
    const int n = a->opts.modes;
    hda_analysis_result *res = &a->res;
    res->nmodes = n;
    res->beam_mass = m->beam_mass;
    res->active = m->nloop > 0;
    /* One more mode than reported, to bound the last half-power band. */
    res->mode = calloc((size_t)n + 1, sizeof *res->mode);
    res->layer_name = calloc((size_t)m->nlayer + 1, sizeof *res->layer_name);
    a->of_layer = calloc((size_t)m->nlayer + 1, sizeof *a->of_layer);
    a->energy = calloc((size_t)(n + 1) * (m->nlayer + 1), sizeof *a->energy);
    a->ntemp = hda_config_temperatures(a->cfg, a->temp, HDA_MAX_TEMPERATURES);
    if (a->ntemp > 1) {
        a->temp_hp = calloc((size_t)n * a->ntemp, sizeof *a->temp_hp);
        a->temp_ok = calloc((size_t)n * a->ntemp, 1);
        a->temp_done = calloc((size_t)n, 1);
    }
    double *phi = malloc((size_t)m->ndof * sizeof *phi);
    double *frac = malloc((size_t)(m->nlayer + 1) * sizeof *frac);
    hda_model *bare = NULL;
    hda_modes *bm = NULL;
    int rc = HDA_OK;
    if (!res->mode || !res->layer_name || !a->of_layer || !a->energy || !phi || !frac ||
        (a->ntemp > 1 && (!a->temp_hp || !a->temp_ok || !a->temp_done)))
        rc = hda_error(HDA_ENOMEM, "out of memory for the analysis");
    if (!rc)
        name_layers(a);
    for (int r = 1; !rc && r <= n + 1; r++) {
        res->mode[r - 1].index = r;
        res->mode[r - 1].energy = a->energy + (size_t)(r - 1) * (m->nlayer + 1);
    }
    if (!rc && !(rc = hda_model_bare(a->cfg, &bare)))
        rc = hda_modes_solve(bare, 100.0, n + 1, &bm);
    if (rc == HDA_ENUMERIC && a->opts.keep_going) {
        /* No mode at all: every mode carries the reason. */
        for (int r = 1; r <= n + 1; r++)
            snprintf(res->mode[r - 1].note, HDA_NOTE_LEN, "the bare beam's modes: %s",
                     hda_errmsg());
        hda_error_clear();
        rc = HDA_OK;
    } else {
        for (int r = 1; !rc && r <= n + 1; r++)
            rc = one_mode(a, bm, r, &res->mode[r - 1], phi, frac);
    }
    res->f_next = res->mode[n].found ? res->mode[n].f : 0;
    /* The half-power bands: the slow part (frequency sweeps), so the
     * progress bar follows it. */
    for (int r = 1; !rc && (a->opts.what & HDA_ANALYSIS_HALF_POWER) && r <= n; r++) {
        if (a->opts.progress)
            hda_progress(a->opts.progress, r - 1, n);
        if (res->mode[r - 1].found && (!a->select || a->select[r - 1]))
            one_band(a, res->mode, r);
    }
    if (!rc && (a->opts.what & HDA_ANALYSIS_HALF_POWER) && a->opts.progress)
        hda_progress(a->opts.progress, n, n);
    free(phi);
    free(frac);
    hda_modes_free(bm);
    hda_model_free(bare);
    a->ran = !rc;
    return rc;
}
