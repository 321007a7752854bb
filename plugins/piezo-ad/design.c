/* What `hda design` asks of the piezo-ad method: its design block, the mass
 * budget a transducer stands for (§3.3), rule-bounded candidate patches for a
 * target (§3.1.2: 20-40 % of the strain-energy peak, or 10-20 % of the beam
 * from near the root), the AD coverage rule, re-tuning on the combined
 * layout, and the patch's thickness, description and saturation amplitude. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "piezo.h"

void pz_state_free(pz_state *s)
{
    if (s)
        free(s->tr);
    free(s);
}

int pz_state_new(pz_state **out)
{
    *out = calloc(1, sizeof **out);
    return *out ? HDA_OK : pz_host->error(HDA_ENOMEM, "out of memory for the piezo-ad state");
}

int pz_design_parse(pz_state *s, const hda_config *cfg, hda_node node)
{
    static const char *const keys[] = {"transducers", "amplifier", "max_shift", NULL};
    return pz_block_parse(s, cfg, node, "piezo-ad", keys);
}

double pz_budget_mass(pz_state *s, const hda_config *cfg)
{
    if (!s->parsed && pz_design_parse(s, cfg, (hda_node){NULL, 0, ""}))
        return 0;
    return s->budget_kg;
}

/* A candidate patch for target mode r on transducer tr: tuned PPF through
 * the design block's amplifier, actuator on top, sensor below. */
static pz_patch *candidate(const pz_state *s, const pz_transducer *tr, int r)
{
    pz_patch *p = calloc(1, sizeof *p);
    if (!p)
        return NULL;
    p->method = "piezo-ad";
    p->node = s->node;
    p->tr = *tr;
    p->act_face = 1;
    p->sen_face = -1;
    p->glue = tr->glue;
    p->loop = -1;
    p->tune = 1;
    p->shift_bound = s->shift_bound;
    p->ctrl.mode = r;
    p->ctrl.polarity = -1;
    p->ctrl.amp = s->amp;
    if (!(p->ctrl.amp.v_max > 0))
        p->ctrl.amp.v_max = tr->v_max;
    p->given = p->ctrl;
    return p;
}

static void free_candidate(void *state, void *patch) { pz_patch_free(patch); }

int pz_propose(pz_state *s, const hda_rule_ctx *ctx, const hda_design_target *t,
               hda_candidates *out)
{
    const hda_config *cfg = ctx->cfg;
    int rc;
    if (!s->parsed && (rc = pz_design_parse(s, cfg, (hda_node){NULL, 0, ""})))
        return rc;
    const hda_rule *rule = ctx->rules ? pz_host->rulebook_kind(ctx->rules, "ad-peak-coverage") : NULL;
    const double L = cfg->beam.length;
    /* The rule's shifts of the span along the beam, every one listed. */
    const int nlisted = rule ? pz_host->rule_list_len(rule, "shifts") : 0;
    int nshift = nlisted > 0 ? nlisted : 3;
    double *shifts = malloc((size_t)nshift * sizeof *shifts);
    pz_name *names = NULL;
    int nnames = 0;
    rc = pz_block_names(s, cfg, &names, &nnames);
    if (rc || !shifts) {
        free(shifts);
        free(names);
        return rc ? rc : pz_host->error(HDA_ENOMEM, "out of memory proposing piezo-ad patches");
    }
    for (int k = 0; k < nshift; k++)
        shifts[k] = nlisted > 0 ? pz_host->rule_list_number(rule, "shifts", k, 0)
                                : (const double[]){0, -0.15, 0.15}[k];
    int fits = 0;
    for (int k = 0; k < nnames; k++) {
        pz_transducer tr = {0};
        if ((rc = pz_transducer_by_name(cfg, s->node, names[k], &tr)))
            goto done;
        /* A transducer wider than the beam is no candidate: the layout
         * would be refused by every command that reads it. */
        if (tr.width > cfg->beam.width * (1 + 1e-12))
            continue;
        fits++;
        /* A transducer's patch is as long as the transducer; the rule's
         * coverage bounds it where the two disagree. */
        const double len = pz_rule_length(rule, t, tr.length / L);
        if (!(len > 0))
            continue;
        const double kg = 2 * L * len *
                          (tr.density * tr.c_width * tr.c_thickness +
                           2 * tr.cover_density * tr.width * tr.cover_thickness);
        for (int q = 0; q < nshift; q++) {
            double span[2];
            pz_rule_span(rule, t, len, shifts[q], span);
            int dup = 0;
            for (int i = 0; i < out->n; i++)
                dup |= fabs(out->c[i].span[0] - span[0]) < 1e-6 &&
                       fabs(out->c[i].span[1] - span[1]) < 1e-6;
            if (dup)
                continue;
            pz_patch *p = candidate(s, &tr, t->mode);
            if (!p) {
                rc = pz_host->error(HDA_ENOMEM, "out of memory proposing piezo-ad patches");
                goto done;
            }
            char sum[200];
            snprintf(sum, sizeof sum, "%s at x/L %.3f-%.3f, PPF on mode %d (tuned)", tr.name,
                     span[0], span[1], t->mode);
            if ((rc = pz_host->candidates_add(out, p, span, kg, sum, free_candidate, s)))
                goto done;
        }
    }
    if (!fits && nnames > 0) {
        snprintf(out->why, sizeof out->why, "%s %s wider than the %g mm beam (name one that "
                 "fits under design.methods.piezo-ad.transducers)",
                 nnames == 1 ? names[0] : "every transducer tried", "is", 1e3 * cfg->beam.width);
        pz_host->warn("piezo-ad: no candidate for mode %d: %s", t->mode, out->why);
    }
    rc = HDA_OK;
done:
    free(shifts);
    free(names);
    return rc;
}

/* ad-peak-coverage (§3.1.2): the patch covers 20-40 % of its target's peak,
 * or, for a mode without a peak, 10-20 % of the beam starting near the root. */
static int k_coverage(void *state, const hda_rule_ctx *ctx, const hda_rule *rule, int patch,
                      hda_rule_result *out)
{
    const hda_patch *pt = &ctx->layout->patch[patch];
    const int t = ctx->patch_target ? ctx->patch_target[patch] : -1;
    if (t < 0 || t >= ctx->ntarget) {
        out->status = HDA_RULE_NA;
        snprintf(out->message, sizeof out->message, "patch %d serves no design target",
                 patch + 1);
        return HDA_OK;
    }
    out->status = pz_rule_coverage(rule, &ctx->target[t], pt->span, out->message,
                                   sizeof out->message);
    return HDA_OK;
}

const hda_rule_kind pz_rule_kinds[] = {{"ad-peak-coverage", 1, k_coverage}, {NULL, 0, NULL}};

double pz_patch_thickness(const pz_patch *p) { return p->glue + p->tr.thickness; }

int pz_patch_describe(const pz_patch *p, char *buf, size_t len)
{
    const pz_ctrl *c = &p->ctrl;
    snprintf(buf, len, "%s (actuator %s, sensor %s), PPF on mode %d: cut-off %.4g Hz, gain %.3g, "
                       "damping %.2f%s",
             p->tr.name, p->act_face > 0 ? "top" : "bottom", p->sen_face > 0 ? "top" : "bottom",
             c->mode, c->fc, c->g, c->zeta, p->res.saturated ? " (saturation)" : "");
    return HDA_OK;
}

double pz_patch_a_max(const pz_patch *p)
{
    /* At the gain in use, the one a layout writes: a saturation cut leaves
     * it at or just above the design amplitude, and verify reads the same. */
    const double a = p->res.a_max;
    return isfinite(a) && a > 0 ? a : 0;
}
