/* A measured FRF against the model: the CSV loaded through the table reader,
 * each target's peak and half-power loss factor found on the samples in the
 * band the model's peak is looked for in, and the differences written out. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "measured.h"

int cli_measured_load(const char *file, cli_measured *out)
{
    *out = (cli_measured){0};
    hda_table *t = NULL;
    int rc = hda_table_load(file, &t);
    if (rc)
        return rc;
    out->table = t;
    out->n = hda_table_rows(t);
    if ((rc = hda_table_column(t, "frequency", HDA_DIM_FREQUENCY, HDA_POSITIVE, &out->f)) ||
        (rc = hda_table_column(t, "magnitude", HDA_DIM_RECEPTANCE, HDA_POSITIVE, &out->mag)) ||
        (rc = hda_table_column(t, "phase", HDA_DIM_ANGLE, HDA_OPTIONAL, &out->phase)))
        goto fail;
    if (out->n < CLI_MEASURED_MIN_POINTS) {
        rc = hda_table_cell_error(t, out->n - 1, "frequency", "%d row%s of measurements, "
                                  "expected at least %d for a peak and its half-power points",
                                  out->n, out->n == 1 ? "" : "s", CLI_MEASURED_MIN_POINTS);
        goto fail;
    }
    for (int i = 1; i < out->n; i++)
        if (!(out->f[i] > out->f[i - 1])) {
            rc = hda_table_cell_error(t, i, "frequency", "%.9g Hz follows %.9g Hz, expected "
                                      "increasing frequencies", out->f[i], out->f[i - 1]);
            goto fail;
        }
    return HDA_OK;
fail:
    cli_measured_free(out);
    return rc;
}

void cli_measured_free(cli_measured *m)
{
    hda_table_free(m->table);
    *m = (cli_measured){0};
}

int cli_measured_compare(hda_cli *cli, const hda_config *cfg, const cli_measured *meas,
                         cli_peak_pair *out, int *n)
{
    *n = 0;
    const int nt = cfg->design.ntarget;
    unsigned char select[HDA_MAX_TARGETS] = {0};
    int modes = 0;
    for (int i = 0; i < nt; i++) {
        const int r = cfg->design.target[i];
        select[r - 1] = 1;
        modes = r > modes ? r : modes;
    }
    if (!modes)
        return hda_error(HDA_EINPUT, "%s: no target modes to compare", hda_doc_file(cfg->doc));
    hda_analysis_opts ao = hda_analysis_defaults();
    ao.modes = modes;
    ao.select = select;
    ao.what = HDA_ANALYSIS_HALF_POWER;
    ao.progress = NULL;
    hda_analysis *an = NULL;
    int rc = hda_analysis_new(cfg, &cli->plugins, &ao, &an);
    if (!rc)
        rc = hda_analysis_run(an);
    const hda_analysis_result *res = rc ? NULL : hda_analysis_result_of(an);
    /* Targets in ascending mode order, as the bands follow each other. */
    for (int r = 1; res && r <= modes; r++) {
        if (!select[r - 1])
            continue;
        const hda_mode_result *mr = &res->mode[r - 1];
        const hda_mode_result *below = r > 1 ? &res->mode[r - 2] : NULL, *above = &res->mode[r];
        cli_peak_pair *p = &out[(*n)++];
        *p = (cli_peak_pair){.mode = r};
        hda_mode_band(below && below->found ? below->f : 0, mr->f, above->found ? above->f : 0,
                      p->band);
        p->has_model = mr->has_hp;
        p->model = mr->hp;
        snprintf(p->model_note, sizeof p->model_note, "%s", mr->hp_note);
        if (hda_half_power_sampled(meas->f, meas->mag, meas->n, p->band[0], p->band[1],
                                   &p->measured) == HDA_OK &&
            isfinite(p->measured.eta) && isfinite(p->measured.f_peak))
            p->has_measured = 1;
        else
            snprintf(p->measured_note, sizeof p->measured_note, "%s",
                     *hda_errmsg() ? hda_errmsg() : "the loss factor is not finite");
        hda_error_clear();
    }
    hda_analysis_free(an);
    return rc;
}

/* The relative difference of measured from model, (measured - model) / model. */
static double rel(double measured, double model)
{
    return (measured - model) / model;
}

int cli_measured_text(FILE *out, const hda_config *cfg, const cli_measured *meas,
                      const cli_peak_pair *p, int n)
{
    const double L = cfg->beam.length;
    int rc = hda_print(out, "Measured FRF %s: %d points, %.6g-%.6g Hz, against the model's "
                       "receptance w(%.1f mm) / F(%.1f mm), loops closed\n",
                       hda_table_file(meas->table), meas->n, meas->f[0], meas->f[meas->n - 1],
                       1e3 * cfg->analysis.response_at * L, 1e3 * cfg->analysis.force_at * L);
    if (!rc)
        rc = hda_print(out, "\nmode  band [Hz]          peak [Hz]: model   measured   "
                       "difference     eta: model   measured  difference\n");
    for (int i = 0; !rc && i < n; i++) {
        const cli_peak_pair *q = &p[i];
        rc = hda_print(out, "%4d  %7.5g-%-9.5g", q->mode, q->band[0], q->band[1]);
        if (!rc && q->has_model)
            rc = hda_print(out, " %16.6g", q->model.f_peak);
        else if (!rc)
            rc = hda_print(out, " %16s", "-");
        if (!rc && q->has_measured)
            rc = hda_print(out, " %10.6g", q->measured.f_peak);
        else if (!rc)
            rc = hda_print(out, " %10s", "-");
        if (!rc && q->has_model && q->has_measured)
            rc = hda_print(out, " %+8.3g %+6.2f%%", q->measured.f_peak - q->model.f_peak,
                           100 * rel(q->measured.f_peak, q->model.f_peak));
        else if (!rc)
            rc = hda_print(out, " %16s", "-");
        if (!rc && q->has_model)
            rc = hda_print(out, " %12.4g", q->model.eta);
        else if (!rc)
            rc = hda_print(out, " %12s", "-");
        if (!rc && q->has_measured)
            rc = hda_print(out, " %10.4g", q->measured.eta);
        else if (!rc)
            rc = hda_print(out, " %10s", "-");
        if (!rc && q->has_model && q->has_measured)
            rc = hda_print(out, " %+9.3g %+6.1f%%\n", q->measured.eta - q->model.eta,
                           100 * rel(q->measured.eta, q->model.eta));
        else if (!rc)
            rc = hda_print(out, " %17s\n", "-");
    }
    for (int i = 0; !rc && i < n; i++) {
        if (!p[i].has_model)
            rc = hda_print(out, "note: mode %d, model: %s\n", p[i].mode, p[i].model_note);
        if (!rc && !p[i].has_measured)
            rc = hda_print(out, "note: mode %d, measured: %s\n", p[i].mode,
                           p[i].measured_note);
    }
    if (!rc)
        rc = hda_print(out, "\nPeaks: the largest |H| in each band; eta = (f2 - f1) / f_peak "
                       "between the half-power points.  Measured: ln|H| linear in ln f "
                       "between samples, the peak a least-squares parabola through the "
                       "samples within 10 %% of the largest.  Differences: measured - "
                       "model.\n");
    return rc;
}

/* Writes a CSV cell: v with fmt when has, else nothing; then sep. */
static int csv_cell(FILE *out, int has, const char *key, const char *fmt, double v,
                    const char *sep)
{
    int rc = has ? hda_print_named(out, key, fmt, v) : HDA_OK;
    if (!rc)
        fputs(sep, out);
    return rc;
}

int cli_measured_csv(FILE *out, const cli_peak_pair *p, int n)
{
    fputs("mode,band_lo_hz,band_hi_hz,model_peak_hz,measured_peak_hz,peak_diff_hz,"
          "peak_diff_rel,model_eta,measured_eta,eta_diff,eta_diff_rel,note\n", out);
    int rc = HDA_OK;
    for (int i = 0; !rc && i < n; i++) {
        const cli_peak_pair *q = &p[i];
        const int both = q->has_model && q->has_measured;
        rc = hda_print(out, "%d,%.9g,%.9g,", q->mode, q->band[0], q->band[1]);
        if (!rc)
            rc = csv_cell(out, q->has_model, "model_peak_hz", "%.9g", q->model.f_peak, ",");
        if (!rc)
            rc = csv_cell(out, q->has_measured, "measured_peak_hz", "%.9g", q->measured.f_peak,
                          ",");
        if (!rc)
            rc = csv_cell(out, both, "peak_diff_hz", "%.6g",
                          q->measured.f_peak - q->model.f_peak, ",");
        if (!rc)
            rc = csv_cell(out, both, "peak_diff_rel", "%.6g",
                          both ? rel(q->measured.f_peak, q->model.f_peak) : 0, ",");
        if (!rc)
            rc = csv_cell(out, q->has_model, "model_eta", "%.6g", q->model.eta, ",");
        if (!rc)
            rc = csv_cell(out, q->has_measured, "measured_eta", "%.6g", q->measured.eta, ",");
        if (!rc)
            rc = csv_cell(out, both, "eta_diff", "%.6g", q->measured.eta - q->model.eta, ",");
        if (!rc)
            rc = csv_cell(out, both, "eta_diff_rel", "%.6g",
                          both ? rel(q->measured.eta, q->model.eta) : 0, ",");
        if (!rc) {
            /* The note as one quoted CSV field: its quotes doubled. */
            const char *note = !q->has_model ? q->model_note : !q->has_measured ? q->measured_note : "";
            if (*note) {
                fprintf(out, "\"%s: ", !q->has_model ? "model" : "measured");
                for (const char *c = note; *c; c++) {
                    if (*c == '"')
                        fputc('"', out);
                    fputc(*c, out);
                }
                fputc('"', out);
            }
            fputc('\n', out);
        }
    }
    return rc;
}

/* The JSON object of one side's half-power figures, or its note. */
static int json_side(FILE *out, const char *name, int has, const hda_half_power *hp,
                     const char *note)
{
    fprintf(out, "\"%s\": ", name);
    if (!has) {
        fputs("{\"note\": ", out);
        hda_json_string(out, note);
        fputc('}', out);
        return HDA_OK;
    }
    return hda_print(out, "{\"peak_hz\": %.9g, \"peak_m_per_n\": %.9g, \"f1_hz\": %.9g, "
                     "\"f2_hz\": %.9g, \"eta\": %.6g}", hp->f_peak, hp->peak, hp->f1, hp->f2,
                     hp->eta);
}

int cli_measured_json(FILE *out, const cli_measured *meas, const cli_peak_pair *p, int n)
{
    fputs("\"measured\": {\"file\": ", out);
    hda_json_string(out, hda_table_file(meas->table));
    int rc = hda_print(out, ", \"points\": %d, \"range_hz\": [%.9g, %.9g], \"phase\": %s, "
                       "\"peaks\": [", meas->n, meas->f[0], meas->f[meas->n - 1],
                       meas->phase ? "true" : "false");
    for (int i = 0; !rc && i < n; i++) {
        const cli_peak_pair *q = &p[i];
        rc = hda_print(out, "%s\n  {\"mode\": %d, \"band_hz\": [%.9g, %.9g], ", i ? "," : "",
                       q->mode, q->band[0], q->band[1]);
        if (!rc)
            rc = json_side(out, "model", q->has_model, &q->model, q->model_note);
        fputs(", ", out);
        if (!rc)
            rc = json_side(out, "measured", q->has_measured, &q->measured, q->measured_note);
        if (!rc && q->has_model && q->has_measured)
            rc = hda_print(out, ", \"difference\": {\"peak_hz\": %.6g, \"peak_rel\": %.6g, "
                           "\"eta\": %.6g, \"eta_rel\": %.6g}",
                           q->measured.f_peak - q->model.f_peak,
                           rel(q->measured.f_peak, q->model.f_peak),
                           q->measured.eta - q->model.eta, rel(q->measured.eta, q->model.eta));
        fputc('}', out);
    }
    fputs("]}", out);
    return rc;
}
