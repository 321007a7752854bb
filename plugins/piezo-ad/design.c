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

/* Room for n transducer names in s->tr; HDA_OK or HDA_ENOMEM. */
static int tr_room(pz_state *s, int n)
{
    pz_name *t = realloc(s->tr, (size_t)(n > 0 ? n : 1) * sizeof *t);
    if (!t)
        return pz_host->error(HDA_ENOMEM, "out of memory for the piezo-ad transducers");
    s->tr = t;
    return HDA_OK;
}

int pz_state_new(pz_state **out)
{
    *out = calloc(1, sizeof **out);
    return *out ? HDA_OK : pz_host->error(HDA_ENOMEM, "out of memory for the piezo-ad state");
}

int pz_design_parse(pz_state *s, const hda_config *cfg, hda_node node)
{
    static const char *const keys[] = {"transducers", "amplifier", "max_shift", NULL};
    const hda_host *h = pz_host;
    free(s->tr);
    memset(s, 0, sizeof *s);
    s->node = node;
    s->amp = (pz_amp){1, 0, 1, 0, 0};
    s->shift_bound = PZ_SHIFT_BOUND;
    int rc;
    if (h->node_kind(node) == HDA_NODE_NONE) {
        if ((rc = tr_room(s, 1)))
            return rc;
        snprintf(s->tr[0], sizeof s->tr[0], "P-876.A12");
        s->ntr = 1;
        s->tr_default = 1;
    } else {
        if ((rc = h->node_check_keys(node, keys)) ||
            (rc = h->cfg_number(node, "max_shift", HDA_DIM_NONE, HDA_POSITIVE, &s->shift_bound)))
            return rc;
        if (s->shift_bound >= 1)
            return h->node_error(h->node_get(node, "max_shift"), "max_shift is a fraction of the "
                                                                 "target frequency, below 1");
        hda_node t = h->node_get(node, "transducers");
        const int n = h->node_kind(t) == HDA_NODE_SEQ ? h->node_len(t) : 0;
        if ((rc = tr_room(s, n > 1 ? n : 1)))
            return rc;
        if (h->node_kind(t) == HDA_NODE_SCALAR) {
            snprintf(s->tr[0], sizeof s->tr[0], "%s", h->node_scalar(t));
            s->ntr = 1;
        } else if (h->node_kind(t) == HDA_NODE_NONE) {
            snprintf(s->tr[0], sizeof s->tr[0], "P-876.A12");
            s->ntr = 1;
            s->tr_default = 1;
        } else if (n < 1) {
            return h->node_error(t, "expected at least one transducer name");
        }
        for (int k = 0; k < n; k++) {
            const char *name = h->node_scalar(h->node_at(t, k));
            if (!name)
                return h->node_error(h->node_at(t, k), "expected a transducer name");
            snprintf(s->tr[k], sizeof s->tr[k], "%s", name);
            s->ntr = k + 1;
        }
        hda_node a = h->node_get(node, "amplifier");
        if (h->node_kind(a) != HDA_NODE_NONE && (rc = pz_amp_read(a, &s->amp)))
            return rc;
    }
    /* Every named transducer must read, now rather than per candidate. */
    for (int k = 0; k < s->ntr; k++) {
        pz_transducer tr = {0};
        hda_node at = h->node_kind(node) == HDA_NODE_NONE ? node : h->node_get(node, "transducers");
        if ((rc = pz_transducer_by_name(cfg, at, s->tr[k], &tr)))
            return rc;
        if (k == 0)
            s->budget_kg = pz_transducer_mass(&tr);
    }
    s->parsed = 1;
    return HDA_OK;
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
    /* The transducers to try: those named, or by default the P-876.A12 and,
     * when it is wider than the beam, every other transducer of the library
     * (a narrow beam gets a narrower one rather than none). */
    const char *all = pz_host->library_transducer_names(cfg->lib);
    int nall = 1;
    for (const char *c = all; c && *c; c++)
        nall += *c == ',';
    pz_name *names = malloc((size_t)(s->ntr + nall) * sizeof *names);
    if (!shifts || !names) {
        free(shifts);
        free(names);
        return pz_host->error(HDA_ENOMEM, "out of memory proposing piezo-ad patches");
    }
    for (int k = 0; k < nshift; k++)
        shifts[k] = nlisted > 0 ? pz_host->rule_list_number(rule, "shifts", k, 0)
                                : (const double[]){0, -0.15, 0.15}[k];
    int nnames = 0;
    for (int k = 0; k < s->ntr; k++)
        snprintf(names[nnames++], sizeof names[0], "%s", s->tr[k]);
    if (s->tr_default) {
        pz_transducer tr0 = {0};
        if ((rc = pz_transducer_by_name(cfg, s->node, s->tr[0], &tr0)))
            goto done;
        while (tr0.width > cfg->beam.width * (1 + 1e-12) && all && *all &&
               nnames < s->ntr + nall) {
            size_t n = strcspn(all, ",");
            if (n > 0 && n < sizeof names[0] && strncmp(all, s->tr[0], n)) {
                memcpy(names[nnames], all, n);
                names[nnames++][n] = '\0';
            }
            all += n;
            all += strspn(all, ", ");
        }
    }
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
