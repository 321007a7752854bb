/* The piezo-ad block of `hda analyze`: controller settings, stability
 * margins, closed-loop poles and loss factor, saturation amplitude and the
 * voltages per mm of tip amplitude (paper Table 10), as text or JSON. */
#include <math.h>
#include "piezo.h"

/* A number for JSON, or null-free absence handled by the caller; finite
 * values only ever reach here. */
static void jnum(FILE *out, const char *key, double v, int *first)
{
    fprintf(out, "%s\"%s\": %.6g", *first ? "" : ", ", key, v);
    *first = 0;
}

static const char *face(int f) { return f > 0 ? "top" : "bottom"; }

static void report_json(const pz_patch *p, FILE *out)
{
    const pz_result *r = &p->res;
    const pz_ctrl *c = &p->ctrl;
    int first = 1;
    fprintf(out, "\"transducer\": \"%s\", \"actuator\": \"%s\", \"sensor\": \"%s\", ",
            p->tr.name, face(p->act_face), face(p->sen_face));
    fprintf(out, "\"controller\": {\"law\": \"ppf\", \"mode\": %d, ", c->mode);
    jnum(out, "cutoff_hz", c->wc / (2 * M_PI), &first);
    jnum(out, "gain", c->g, &first);
    jnum(out, "damping", c->zeta, &first);
    fprintf(out, ", \"polarity\": %d, \"tuned\": %s", c->polarity, r->tuned ? "true" : "false");
    if (r->tuned)
        fprintf(out, ", \"max_shift\": %.6g, \"shift\": %.6g, \"admissible\": %s", r->tune_bound,
                r->tune_shift, r->tune_ok ? "true" : "false");
    fputs("}, \"amplifier\": {", out);
    first = 1;
    jnum(out, "gain", c->amp.gain, &first);
    if (c->amp.bandwidth > 0) {
        jnum(out, "bandwidth_hz", c->amp.bandwidth, &first);
        jnum(out, "order", c->amp.order, &first);
    }
    jnum(out, "v_max", c->amp.v_max, &first);
    jnum(out, "delay_s", c->amp.delay, &first);
    fputs("}", out);
    fprintf(out, ", \"open_loop_hz\": %.6g, \"stable\": %s", r->f_open,
            p->status || r->others_unstable ? "false" : "true");
    if (isfinite(r->gain_static_max))
        fprintf(out, ", \"gain_static_max\": %.6g", r->gain_static_max);
    if (isfinite(r->gain_max) && isfinite(r->margin))
        fprintf(out, ", \"gain_max\": %.6g, \"gain_margin\": %.6g", r->gain_max, r->margin);
    fputs(", \"poles\": [", out);
    for (int k = 0; k < r->npole; k++)
        fprintf(out, "%s{\"frequency_hz\": %.6g, \"damping_ratio\": %.6g}", k ? ", " : "",
                r->pole[k].f_hz, r->pole[k].zeta);
    fputs("]", out);
    if (r->has_eta)
        fprintf(out, ", \"loss_factor_half_power\": %.6g, \"peak_hz\": %.6g", r->eta, r->f_peak);
    if (r->has_eta_open)
        fprintf(out, ", \"loss_factor_open_loop\": %.6g", r->eta_open);
    if (isfinite(r->a_max) && r->a_max > 0)
        fprintf(out, ", \"a_max_m\": %.6g", r->a_max);
    fprintf(out, ", \"sensor_v_per_mm\": %.6g, \"actuator_v_per_mm\": %.6g", r->v_sensor_mm,
            r->v_actuator_mm);
    fputs(", \"sensor_v_per_mm_by_mode\": [", out);
    for (int k = 0; k < r->nv; k++)
        fprintf(out, "%s%.6g", k ? ", " : "", r->v_sen_mode[k]);
    fputs("], \"actuator_v_per_mm_by_mode\": [", out);
    for (int k = 0; k < r->nv; k++)
        fprintf(out, "%s%.6g", k ? ", " : "", r->v_act_mode[k]);
    fputs("]", out);
    if (r->v_drive_mm > 0)
        fprintf(out, ", \"drive_v_per_mm\": %.6g", r->v_drive_mm);
    if (r->amplitude > 0) {
        fprintf(out, ", \"design_amplitude_m\": %.6g, \"saturated\": %s", r->amplitude,
                r->saturated ? "true" : "false");
        if (r->saturated) {
            fprintf(out, ", \"gain_unsaturated\": %.6g", r->g_unsaturated);
            if (isfinite(r->eta_unsaturated))
                fprintf(out, ", \"loss_factor_unsaturated\": %.6g", r->eta_unsaturated);
        }
    }
}

static void report_text(const pz_patch *p, FILE *out)
{
    const pz_result *r = &p->res;
    const pz_ctrl *c = &p->ctrl;
    fprintf(out, "  transducer   %s, actuator %s, sensor %s", p->tr.name, face(p->act_face),
            face(p->sen_face));
    if (p->glue > 0)
        fprintf(out, ", glue %.3g mm", 1e3 * p->glue);
    fputc('\n', out);
    fprintf(out, "  controller   PPF on mode %d (open loop %.3f Hz): cut-off %.4g Hz, gain %.4g, "
                 "damping %.3g, polarity %+d%s\n",
            c->mode, r->f_open, c->wc / (2 * M_PI), c->g, c->zeta, c->polarity,
            r->tuned ? " (tuned)" : "");
    if (r->tuned)
        fprintf(out, "  tuning       cut-off, then gain, then damping for the largest half-power "
                     "loss factor with one peak, no new peak and a shift of at most %.0f%% "
                     "(got %.1f%%)%s\n",
                100 * r->tune_bound, 100 * r->tune_shift,
                r->tune_ok ? "" : "; no admissible setting found, the start values kept");
    fprintf(out, "  amplifier    gain %.4g", c->amp.gain);
    if (c->amp.bandwidth > 0)
        fprintf(out, ", low-pass %.4g Hz order %d", c->amp.bandwidth, c->amp.order);
    else
        fputs(", no low-pass", out);
    if (c->amp.delay > 0)
        fprintf(out, ", delay %.3g ms", 1e3 * c->amp.delay);
    fprintf(out, ", v_max %.4g V\n", c->amp.v_max);
    fprintf(out, "  stability    %s", p->status ? "UNSTABLE" : r->others_unstable ? "unstable "
            "through another patch's loop (stable with that loop off)" : "stable");
    if (!r->others_unstable) {
        if (isfinite(r->gain_max))
            fprintf(out, ", gain margin %.3g (unstable from g = %.4g", r->margin, r->gain_max);
        else
            fputs(", no gain limit found", out);
        if (isfinite(r->gain_static_max))
            fprintf(out, "%sstatic limit g = %.4g", isfinite(r->gain_max) ? "; " : " (",
                    r->gain_static_max);
        if (isfinite(r->gain_max) || isfinite(r->gain_static_max))
            fputc(')', out);
    }
    fputc('\n', out);
    if (r->npole) {
        fputs("  poles        closed loop", out);
        for (int k = 0; k < r->npole; k++)
            fprintf(out, "%s %.4g Hz (zeta %.3g)", k ? "," : "", r->pole[k].f_hz, r->pole[k].zeta);
        fputc('\n', out);
    }
    if (r->has_eta) {
        fprintf(out, "  damping      eta %.4g by half-power, peak at %.4g Hz", r->eta, r->f_peak);
        if (r->has_eta_open)
            fprintf(out, " (open loop %.3g)", r->eta_open);
        fputc('\n', out);
    } else if (!p->status) {
        fprintf(out, "  damping      no half-power loss factor: %s\n",
                r->eta_note[0] ? r->eta_note : "no clear peak");
    }
    if (isfinite(r->a_max) && r->a_max > 0)
        fprintf(out, "  saturation   a_max %.3g mm of tip amplitude at +/-%.4g V (mode %d)\n",
                1e3 * r->a_max, c->amp.v_max, c->mode);
    if (r->amplitude > 0) {
        if (r->saturated) {
            fprintf(out, "               design amplitude %.3g mm exceeds it: gain lowered from "
                         "%.4g to %.4g",
                    1e3 * r->amplitude, r->g_unsaturated, c->g);
            if (isfinite(r->eta_unsaturated) && r->has_eta)
                fprintf(out, ", eta %.4g -> %.4g", r->eta_unsaturated, r->eta);
            fputc('\n', out);
        } else {
            fprintf(out, "               design amplitude %.3g mm: within it, full gain\n",
                    1e3 * r->amplitude);
        }
    }
    fputs("  voltages     open circuit, per mm of tip amplitude (sensor / actuator):", out);
    for (int k = 0; k < r->nv; k++)
        fprintf(out, "%s mode %d %.3g / %.3g V", k ? "," : "", k + 1, r->v_sen_mode[k],
                r->v_act_mode[k]);
    fputc('\n', out);
    if (r->v_drive_mm > 0)
        fprintf(out, "               actuator drive %.3g V per mm at the closed-loop peak of mode "
                     "%d\n",
                r->v_drive_mm, c->mode);
}

int pz_report(const pz_patch *p, const hda_model *m, FILE *out, int json)
{
    if (json)
        report_json(p, out);
    else
        report_text(p, out);
    return ferror(out) ? pz_host->error(HDA_EINPUT, "cannot write the piezo-ad report") : HDA_OK;
}
