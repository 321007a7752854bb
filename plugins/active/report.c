/* The control block of an active patch in `hda analyze`: controller settings, stability
 * margins, closed-loop poles and loss factor, saturation amplitude and the
 * voltages per mm of amplitude at the response point (paper Table 10, where
 * the response point is the tip), as text or JSON. */
#include <math.h>
#include <stdarg.h>
#include "active.h"

/* The first failure of the report being written; pz_report() resets it. */
static int report_rc;

/* Writes to the report through the host's checked printf when it has one,
 * so that a number that is not finite fails the command instead of
 * reaching the report (vfprintf for a host from before that slot); key
 * names the number for the message when fmt does not (NULL: fmt does). */
static void pz_vprint(FILE *out, const char *key, const char *fmt, va_list ap)
{
    const hda_host *h = pz_host;
    int rc = HDA_OK;
    if (h->size >= offsetof(hda_host, vprint) + sizeof h->vprint && h->vprint)
        rc = h->vprint(out, key, fmt, ap);
    else
        vfprintf(out, fmt, ap);
    if (!report_rc)
        report_rc = rc;
}

static void pz_print(FILE *out, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void pz_print(FILE *out, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    pz_vprint(out, NULL, fmt, ap);
    va_end(ap);
}

static void pz_print_named(FILE *out, const char *key, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void pz_print_named(FILE *out, const char *key, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    pz_vprint(out, key, fmt, ap);
    va_end(ap);
}

/* A member "key": v of a JSON object; absent values are left out by the
 * caller. */
static void jnum(FILE *out, const char *key, double v, int *first)
{
    pz_print_named(out, key, "%s\"%s\": %.6g", *first ? "" : ", ", key, v);
    *first = 0;
}

static const char *face(int f) { return f > 0 ? "top" : "bottom"; }

/* x/L of the response point a_max and the voltages refer to. */
static double response_at(const hda_model *m)
{
    return m->cfg ? m->cfg->analysis.response_at : 1.0;
}

static void report_json(const pz_patch *p, const hda_model *m, FILE *out)
{
    const pz_result *r = &p->res;
    const pz_ctrl *c = &p->ctrl;
    int first = 1;
    fprintf(out, "\"transducer\": \"%s\", \"actuator\": \"%s\", \"sensor\": \"%s\", ",
            p->tr.name, face(p->act_face), face(p->sen_face));
    fprintf(out, "\"controller\": {\"law\": \"ppf\", \"mode\": %d, ", c->mode);
    jnum(out, "cutoff_hz", c->fc, &first);
    jnum(out, "gain", c->g, &first);
    jnum(out, "damping", c->zeta, &first);
    fprintf(out, ", \"polarity\": %d, \"tuned\": %s", c->polarity, r->tuned ? "true" : "false");
    if (r->tuned)
        pz_print(out, ", \"max_shift\": %.6g, \"shift\": %.6g, \"admissible\": %s", r->tune_bound,
                 r->tune_shift, r->tune_ok ? "true" : "false");
    const double margin = pz_patch_gain_margin(p);
    if (margin > 0)
        pz_print(out, ", \"gain_margin\": %.6g", margin);
    pz_print(out, ", \"authority\": %.6g", r->authority);
    if (r->has_eta)
        fprintf(out, ", \"adds_damping\": %s", r->adds_damping ? "true" : "false");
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
    pz_print(out, ", \"open_loop_hz\": %.6g, \"stable\": %s", r->f_open,
             p->status || r->others_unstable ? "false" : "true");
    if (isfinite(r->gain_static_max))
        pz_print(out, ", \"gain_static_max\": %.6g", r->gain_static_max);
    if (isfinite(r->gain_max) && isfinite(r->margin))
        pz_print(out, ", \"gain_max\": %.6g, \"gain_margin\": %.6g", r->gain_max, r->margin);
    fputs(", \"poles\": [", out);
    for (int k = 0; k < r->npole; k++)
        pz_print(out, "%s{\"frequency_hz\": %.6g, \"damping_ratio\": %.6g}", k ? ", " : "",
                 r->pole[k].f_hz, r->pole[k].zeta);
    fputs("]", out);
    if (r->has_eta)
        pz_print(out, ", \"loss_factor_half_power\": %.6g, \"peak_hz\": %.6g", r->eta, r->f_peak);
    if (r->has_eta_open)
        pz_print(out, ", \"loss_factor_open_loop\": %.6g", r->eta_open);
    if (r->has_eta_off)
        pz_print(out, ", \"loop_off_hz\": %.6g, \"loss_factor_loop_off\": %.6g", r->f_off,
                 r->eta_off);
    pz_print(out, ", \"response_at\": %.6g", response_at(m));
    if (isfinite(r->a_max) && r->a_max > 0)
        pz_print(out, ", \"a_max_m\": %.6g", r->a_max);
    /* Volts per metre of amplitude: the internal figures are per mm, the
     * document is SI. */
    pz_print(out, ", \"sensor_v_per_m\": %.6g, \"actuator_v_per_m\": %.6g", 1e3 * r->v_sensor_mm,
             1e3 * r->v_actuator_mm);
    fputs(", \"sensor_v_per_m_by_mode\": [", out);
    for (int k = 0; k < r->nv; k++)
        pz_print_named(out, "sensor_v_per_m_by_mode", "%s%.6g", k ? ", " : "",
                       1e3 * r->v_sen_mode[k]);
    fputs("], \"actuator_v_per_m_by_mode\": [", out);
    for (int k = 0; k < r->nv; k++)
        pz_print_named(out, "actuator_v_per_m_by_mode", "%s%.6g", k ? ", " : "",
                       1e3 * r->v_act_mode[k]);
    fputs("]", out);
    if (r->v_drive_mm > 0)
        pz_print(out, ", \"drive_v_per_m\": %.6g", 1e3 * r->v_drive_mm);
    if (r->note[0])
        fprintf(out, ", \"note\": \"%s\"", r->note);
    if (r->amplitude > 0) {
        pz_print(out, ", \"design_amplitude_m\": %.6g, \"saturated\": %s", r->amplitude,
                 r->saturated ? "true" : "false");
        if (r->saturated) {
            pz_print(out, ", \"gain_unsaturated\": %.6g, \"a_max_unsaturated_m\": %.6g",
                     r->g_unsaturated, r->a_max_unsaturated);
            if (isfinite(r->eta_unsaturated))
                pz_print(out, ", \"loss_factor_unsaturated\": %.6g", r->eta_unsaturated);
        }
    }
}

static void report_text(const pz_patch *p, const hda_model *m, FILE *out)
{
    const pz_result *r = &p->res;
    const pz_ctrl *c = &p->ctrl;
    fprintf(out, "  transducer   %s, actuator %s, sensor %s", p->tr.name, face(p->act_face),
            face(p->sen_face));
    if (p->glue > 0)
        pz_print(out, ", glue %.3g mm", 1e3 * p->glue);
    fputc('\n', out);
    pz_print(out, "  controller   PPF on mode %d (open loop %.3f Hz): cut-off %.4g Hz, gain %.4g, "
                  "damping %.3g, polarity %+d%s\n",
             c->mode, r->f_open, c->fc, c->g, c->zeta, c->polarity,
             r->tuned ? " (tuned)" : "");
    if (r->tuned)
        pz_print(out, "  tuning       cut-off, then gain, then damping for the largest half-power "
                      "loss factor with one peak, no new peak, a gain margin of %g and a shift "
                      "of at most %.0f%% from the %.4g Hz peak with this loop off (got %.1f%%)\n",
                 PZ_TUNE_MARGIN, 100 * r->tune_bound, r->f_off, 100 * r->tune_shift);
    pz_print(out, "  amplifier    gain %.4g", c->amp.gain);
    if (c->amp.bandwidth > 0)
        pz_print(out, ", low-pass %.4g Hz order %d", c->amp.bandwidth, c->amp.order);
    else
        fputs(", no low-pass", out);
    if (c->amp.delay > 0)
        pz_print(out, ", delay %.3g ms", 1e3 * c->amp.delay);
    pz_print(out, ", v_max %.4g V\n", c->amp.v_max);
    fprintf(out, "  stability    %s", p->status ? "UNSTABLE" : r->others_unstable ? "unstable "
            "through another patch's loop (stable with that loop off)" : "stable");
    if (!r->others_unstable) {
        if (isfinite(r->gain_max))
            pz_print(out, ", gain margin %.3g (unstable from g = %.4g", r->margin, r->gain_max);
        else
            fputs(", no gain limit found", out);
        if (isfinite(r->gain_static_max))
            pz_print(out, "%sstatic limit g = %.4g", isfinite(r->gain_max) ? "; " : " (",
                     r->gain_static_max);
        if (isfinite(r->gain_max) || isfinite(r->gain_static_max))
            fputc(')', out);
    }
    fputc('\n', out);
    if (r->npole) {
        fputs("  poles        closed loop", out);
        for (int k = 0; k < r->npole; k++)
            pz_print(out, "%s %.4g Hz (zeta %.3g)", k ? "," : "", r->pole[k].f_hz, r->pole[k].zeta);
        fputc('\n', out);
    }
    if (r->has_eta) {
        pz_print(out, "  damping      eta %.4g by half-power, peak at %.4g Hz", r->eta, r->f_peak);
        if (r->has_eta_open)
            pz_print(out, " (open loop %.3g", r->eta_open);
        if (r->has_eta_open && r->has_eta_off && m->nloop > 1)
            pz_print(out, ", %.3g with this loop off", r->eta_off);
        if (r->has_eta_open)
            fputc(')', out);
        if (!r->adds_damping)
            fputs(": the loop adds no damping", out);
        fputc('\n', out);
    } else if (!p->status) {
        fprintf(out, "  damping      no half-power loss factor: %s\n",
                r->eta_note[0] ? r->eta_note : "no clear peak");
    }
    if (isfinite(r->a_max) && r->a_max > 0)
        pz_print(out, "  saturation   a_max %.3g mm of amplitude at the response point (x/L %.3g) "
                      "at +/-%.4g V (mode %d)\n",
                 1e3 * r->a_max, response_at(m), c->amp.v_max, c->mode);
    else if (r->a_max_note[0])
        fprintf(out, "  saturation   no a_max: %s\n", r->a_max_note);
    if (r->amplitude > 0) {
        if (r->saturated) {
            pz_print(out, "               design amplitude %.3g mm exceeded the %.3g mm of the "
                          "tuned gain: gain lowered from %.4g to %.4g",
                     1e3 * r->amplitude, 1e3 * r->a_max_unsaturated, r->g_unsaturated, c->g);
            if (isfinite(r->eta_unsaturated) && r->has_eta)
                pz_print(out, ", eta %.4g -> %.4g", r->eta_unsaturated, r->eta);
            fputc('\n', out);
        } else {
            pz_print(out, "               design amplitude %.3g mm: within it, full gain\n",
                     1e3 * r->amplitude);
        }
    }
    fputs("  voltages     open circuit, per mm of amplitude at the response point (sensor / "
          "actuator):", out);
    for (int k = 0; k < r->nv; k++)
        pz_print(out, "%s mode %d %.3g / %.3g V", k ? "," : "", k + 1, r->v_sen_mode[k],
                 r->v_act_mode[k]);
    fputc('\n', out);
    if (r->v_drive_mm > 0)
        pz_print(out, "               actuator drive %.3g V per mm at the closed-loop peak of mode "
                      "%d\n",
                 r->v_drive_mm, c->mode);
    if (r->note[0])
        fprintf(out, "  note         %s\n", r->note);
}

int pz_layers_json(const pz_patch *p, FILE *out)
{
    report_rc = HDA_OK;
    static const char *const role[2] = {"actuator", "sensor"};
    const int faces[2] = {p->act_face, p->sen_face};
    fputs("\"layers\": [", out);
    for (int k = 0; k < 2; k++) {
        /* The transducer's name is the layer's material: its ceramic,
         * covers and electrodes come from the transducer library. */
        fprintf(out, "%s{\"name\": \"%s\", \"material\": \"%s\"", k ? ", " : "", role[k],
                p->tr.name);
        pz_print(out, ", \"thickness_m\": %.6g, \"width_m\": %.6g, \"face\": \"%s\"}",
                 p->tr.thickness, p->tr.width, face(faces[k]));
    }
    fputs("]", out);
    return report_rc;
}

int pz_report(const pz_patch *p, const hda_model *m, FILE *out, int json)
{
    report_rc = HDA_OK;
    if (json)
        report_json(p, m, out);
    else
        report_text(p, m, out);
    if (report_rc)
        return report_rc;
    return ferror(out) ? pz_host->error(HDA_EINPUT, "cannot write the %s report",
                                                p->method) : HDA_OK;
}
