/* What `hda design` asks of the acld method (THEORY §11): its design block
 * (design.methods.acld), rule-bounded candidates for a target, whose passive
 * part takes the CLD rules (h_v >= h_c, the per-patch mass budget) and whose
 * active part the AD ones (a transducer that fits the beam, the AD coverage
 * of the strain-energy peak, PPF tuned by the shared tuning), and the rule
 * kinds that check them on a layout. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "acld.h"
#include "../sandwich/cld_rules.h"

/* The keys of design.methods.acld: the active block's and the cores'. */
static const char *const design_keys[] = {"transducers", "amplifier", "max_shift", "cores",
                                          "core_thickness", NULL};

void acld_design_clear(acld_design *d)
{
    pz_block_clear(&d->pz);
    cld_choices_free(d->core, d->ncore);
    memset(d, 0, sizeof *d);
}

int acld_design_parse(void *state, const hda_config *cfg, hda_node node)
{
    acld_design *d = &((acld_state *)state)->design;
    const hda_host *h = pz_host;
    acld_design_clear(d);
    /* `acld:` with no value (or ~) asks for the defaults, as an absent block. */
    const char *text = h->node_kind(node) == HDA_NODE_SCALAR ? h->node_scalar(node) : NULL;
    if (text && (!*text || !strcmp(text, "~") || !strcmp(text, "null")))
        node.id = 0;
    const int present = h->node_kind(node) != HDA_NODE_NONE;
    int rc = pz_block_parse(&d->pz, cfg, node, "acld", design_keys);
    /* P-876.A12 with a core is over its own mass: by default every
     * transducer of the library is tried, the budget keeps what fits. */
    d->pz.every_default = 1;
    if (!rc)
        rc = cld_cores_parse(h, cfg, "acld", node, present, &d->core, &d->ncore);
    if (rc) {
        acld_design_clear(d);
        return rc;
    }
    d->cfg = cfg;
    return HDA_OK;
}

/* Whether method m is acld (the host copies method tables; the functions
 * are ours). */
static int is_acld(const hda_method *m) { return m && m->patch_free == acld_free; }

/* The room left between an acld candidate and an acld patch of a higher
 * target (x/L): their constraining layers must not share a node (one u_p
 * field per face), and 0.5 % of the beam keeps the element between them
 * well shaped. */
#define ACLD_GAP 0.005

/* The spans of the patches chosen so far for higher targets, whatever their
 * method (none outside a design run), and whether each is an acld patch.
 * Up to max into out and acld. */
static int taken_above(const hda_rule_ctx *ctx, const hda_design_target *tg, double (*out)[2],
                       int *acld, int max)
{
    const hda_design *d = ctx->engine;
    if (!d || d->kind != 0 || ctx->target != d->target)
        return 0;
    int n = 0;
    for (int u = 0; u < ctx->ntarget && &ctx->target[u] != tg && n < max; u++) {
        const hda_target_result *tr = &d->result[u];
        if (tr->chosen < 0 || tr->chosen >= tr->nmethod)
            continue;
        out[n][0] = tr->best[tr->chosen].span[0];
        out[n][1] = tr->best[tr->chosen].span[1];
        acld[n] = is_acld(tr->best[tr->chosen].method);
        n++;
    }
    return n;
}

/* Moves span (its length kept) off the higher targets' patches it overlaps,
 * to the side of each that its middle lies on: butted against a patch of
 * another method, ACLD_GAP away from an acld one.  The engine then keeps
 * it where it is.  Returns 0 when it overlaps nothing (span unchanged), 1
 * when moved, -1 when no free place is found that way on the beam. */
static int fit_beside(double span[2], const double (*ob)[2], const int *acld, int n)
{
    const double len = span[1] - span[0];
    int moved = 0;
    for (int round = 0; round <= 2 * n; round++) {
        int hit = -1;
        for (int i = 0; i < n && hit < 0; i++) {
            const double gap = acld[i] ? ACLD_GAP : 0;
            if (span[0] < ob[i][1] + gap - 1e-12 && ob[i][0] - gap + 1e-12 < span[1])
                hit = i;
        }
        if (hit < 0)
            return moved;
        const double gap = acld[hit] ? ACLD_GAP : 0;
        if (span[0] + span[1] <= ob[hit][0] + ob[hit][1]) {
            span[1] = ob[hit][0] - gap;
            span[0] = span[1] - len;
        } else {
            span[0] = ob[hit][1] + gap;
            span[1] = span[0] + len;
        }
        if (span[0] < -1e-12 || span[1] > 1 + 1e-12)
            return -1;
        moved = 1;
    }
    return -1;
}

/* The mass the budget counts: core and constraining layer over len metres
 * (the sensor is not counted, as for AD, §3.3). */
static double budget_mass(double len, double bc, double hv, double rho_v, double hc,
                          double rho_c)
{
    return len * bc * (hv * rho_v + hc * rho_c);
}

/* A candidate acld patch as acld_parse makes one from a layout: core c of
 * thickness hv under transducer tr on the top face, the sensor below, PPF on
 * mode r tuned through the block's amplifier. */
static acld_patch *candidate(const acld_state *st, const pz_transducer *tr,
                             const cld_choice *c, double hv, int r)
{
    const acld_design *d = &st->design;
    acld_patch *a = calloc(1, sizeof *a);
    if (!a)
        return NULL;
    pz_patch *p = &a->pz;
    p->method = "acld";
    p->node = d->pz.node;
    p->tr = *tr;
    p->act_face = 1;
    p->sen_face = -1;
    p->glue = tr->glue;
    p->loop = -1;
    p->tune = 1;
    p->shift_bound = d->pz.shift_bound;
    p->ctrl.mode = r;
    p->ctrl.polarity = -1;
    p->ctrl.amp = d->pz.amp;
    if (!(p->ctrl.amp.v_max > 0))
        p->ctrl.amp.v_max = tr->v_max;
    p->given = p->ctrl;
    a->has_sensor = 1;
    a->core = (cld_layer_spec){c->mat, hv, c->inline_material};
    a->core_mod = (cld_modulus){pz_host, c->mat, c->node};
    a->field = st->up_field[ACLD_UP_TOP];
    a->layer_v = a->layer_p = a->layer_s = a->layer_cover = -1;
    acld_constraining(tr, &a->hc, &a->bc, &a->E_c, &a->rho_c);
    return a;
}

/* What ruled candidates out, for the sentence when none is left. */
typedef struct acld_tally {
    int transducers, wide, spans, taken, combos, nodata, thick, heavy;
} acld_tally;

int acld_propose(void *state, const hda_rule_ctx *ctx, const hda_design_target *t,
                 hda_candidates *out)
{
    acld_state *st = state;
    acld_design *d = &st->design;
    const hda_host *h = pz_host;
    const hda_config *cfg = ctx->cfg;
    int rc;
    if (d->cfg != cfg &&
        (rc = acld_design_parse(state, cfg, h->node_get(cfg->design.methods, "acld"))))
        return rc;
    const hda_rule *rule = ctx->rules ? h->rulebook_kind(ctx->rules, "acld-peak-coverage") : NULL;
    const double L = cfg->beam.length, T = cfg->analysis.temperature;
    const int nlisted = rule ? h->rule_list_len(rule, "shifts") : 0;
    const int nshift = nlisted > 0 ? nlisted : 3;
    double *shifts = malloc((size_t)nshift * sizeof *shifts);
    double(*taken)[2] = malloc(HDA_MAX_TARGETS * sizeof *taken);
    int taken_acld[HDA_MAX_TARGETS];
    pz_name *names = NULL;
    int nnames = 0;
    rc = pz_block_names(&d->pz, cfg, &names, &nnames);
    if (rc || !shifts || !taken) {
        rc = rc ? rc : h->error(HDA_ENOMEM, "out of memory proposing acld patches");
        goto done;
    }
    for (int k = 0; k < nshift; k++)
        shifts[k] = nlisted > 0 ? h->rule_list_number(rule, "shifts", k, 0)
                                : (const double[]){0, -0.15, 0.15}[k];
    const int ntaken = taken_above(ctx, t, taken, taken_acld, HDA_MAX_TARGETS);
    acld_tally n = {0};
    for (int k = 0; k < nnames; k++) {
        pz_transducer tr = {0};
        if ((rc = pz_transducer_by_name(cfg, d->pz.node, names[k], &tr)))
            goto done;
        n.transducers++;
        if (tr.width > cfg->beam.width * (1 + 1e-12)) {
            n.wide++;
            continue;
        }
        double hc, bc, rho_c;
        double complex E_c;
        acld_constraining(&tr, &hc, &bc, &E_c, &rho_c);
        /* As long as the transducer, bounded by the coverage rule (the AD
         * rule's reading of the peak). */
        const double len = pz_rule_length(rule, t, tr.length / L);
        if (!(len > 0))
            continue;
        for (int q = 0; q < nshift; q++) {
            double span[2];
            pz_rule_span(rule, t, len, shifts[q], span);
            /* Fitted beside the higher targets' patches while the coverage
             * rule still holds; else not offered (the engine would move it
             * against them, and two acld constraining layers on one face
             * must stay apart). */
            const int fit = fit_beside(span, (const double(*)[2])taken, taken_acld, ntaken);
            char why[512];
            if (fit < 0 || (fit && pz_rule_coverage(rule, t, span, why, sizeof why) !=
                                       HDA_RULE_PASS)) {
                n.spans++;
                n.taken++;
                continue;
            }
            int dup = 0;
            for (int i = 0; i < out->n; i++)
                dup |= fabs(out->c[i].span[0] - span[0]) < 1e-6 &&
                       fabs(out->c[i].span[1] - span[1]) < 1e-6 &&
                       !strncmp(out->c[i].summary, tr.name, strlen(tr.name));
            if (dup)
                continue;
            n.spans++;
            for (int c = 0; c < d->ncore; c++) {
                const cld_choice *cc = &d->core[c];
                if (!(cld_storage_modulus(h, cc->mat, t->f_hz, T) > 0)) {
                    n.nodata++;
                    continue;
                }
                for (int j = 0; j < cc->nthickness; j++) {
                    const double hv = cc->thickness[j];
                    cld_rule_result r;
                    n.combos++;
                    if (cld_rule_core_thickness(hv, hc, &r) == CLD_RULE_FAIL) {
                        n.thick++;
                        continue;
                    }
                    const double kg = budget_mass((span[1] - span[0]) * L, bc, hv,
                                                  cc->mat->density, hc, rho_c);
                    if (cld_rule_mass_budget(kg, t->budget_kg, &r) == CLD_RULE_FAIL) {
                        n.heavy++;
                        continue;
                    }
                    acld_patch *a = candidate(st, &tr, cc, hv, t->mode);
                    if (!a) {
                        rc = h->error(HDA_ENOMEM, "out of memory proposing acld patches");
                        goto done;
                    }
                    char sum[200];
                    snprintf(sum, sizeof sum, "%s over %s %.4g mm at x/L %.3f-%.3f, PPF on mode "
                             "%d (tuned)%s", tr.name, cc->mat->name, 1e3 * hv, span[0], span[1],
                             t->mode, fit ? ", beside the higher targets' patches" : "");
                    if ((rc = h->candidates_add(out, a, span, kg, sum, acld_free, state)))
                        goto done;
                }
            }
        }
    }
    if (out->n == 0) {
        if (n.wide == n.transducers)
            snprintf(out->why, sizeof out->why, "%s %s wider than the %g mm beam (name one that "
                     "fits under design.methods.acld.transducers)",
                     nnames == 1 ? names[0] : "every transducer tried", "is", 1e3 * cfg->beam.width);
        else if (n.spans == n.taken)
            snprintf(out->why, sizeof out->why, "each of the %d span%s the coverage rule allows "
                     "for mode %d overlaps a higher target's patch, and beside them it breaks the coverage "
                     "rule or leaves the beam", n.spans,
                     n.spans == 1 ? "" : "s", t->mode);
        else
            snprintf(out->why, sizeof out->why, "of %d core and transducer combinations on "
                     "free spans, %d have h_v < h_c and %d exceed the %.3g g budget (core and "
                     "constraining piezo), %d cores have no data at %.4g Hz", n.combos, n.thick,
                     n.heavy, 1e3 * t->budget_kg, n.nodata, t->f_hz);
        h->warn("acld: no candidate for mode %d: %s", t->mode, out->why);
    }
    rc = HDA_OK;
done:
    free(shifts);
    free(taken);
    free(names);
    return rc;
}

/* ---- Rule kinds ------------------------------------------------------------ */

/* The acld patch at index patch of the layout, or NULL when it is not ours. */
static const acld_patch *layout_acld(const hda_rule_ctx *ctx, int patch)
{
    if (!ctx->layout || patch < 0 || patch >= ctx->layout->npatch)
        return NULL;
    const hda_patch *p = &ctx->layout->patch[patch];
    return is_acld(p->method) ? p->state : NULL;
}

static int na(hda_rule_result *out, const char *msg)
{
    out->status = HDA_RULE_NA;
    snprintf(out->message, sizeof out->message, "%s", msg);
    return HDA_OK;
}

/* acld-peak-coverage (derived in docs/acld.md): the patch covers its
 * target's peak as the rule's params say (the AD rule's reading), or for a
 * mode without a peak a share of the beam from near the root. */
static int k_coverage(void *state, const hda_rule_ctx *ctx, const hda_rule *rule, int patch,
                      hda_rule_result *out)
{
    if (!layout_acld(ctx, patch))
        return na(out, "not an acld patch");
    const int t = ctx->patch_target ? ctx->patch_target[patch] : -1;
    if (t < 0 || t >= ctx->ntarget)
        return na(out, "patch serves no design target");
    out->status = pz_rule_coverage(rule, &ctx->target[t], ctx->layout->patch[patch].span,
                                   out->message, sizeof out->message);
    return HDA_OK;
}

/* acld-core-thickness (§3.3, the CLD rule): h_v >= h_c, h_c the piezo
 * constraining layer's (ceramic and covers). */
static int k_core_thickness(void *state, const hda_rule_ctx *ctx, const hda_rule *rule,
                            int patch, hda_rule_result *out)
{
    const acld_patch *a = layout_acld(ctx, patch);
    if (!a)
        return na(out, "not an acld patch");
    cld_rule_result r;
    const cld_rule_status s = cld_rule_core_thickness(a->core.thickness, a->hc, &r);
    out->status = s == CLD_RULE_PASS ? HDA_RULE_PASS : HDA_RULE_FAIL;
    snprintf(out->message, sizeof out->message, "%s", r.message);
    return HDA_OK;
}

/* acld-mass-budget (§3.3): core and constraining piezo within the per-patch
 * budget (the sensor is not counted, as for AD). */
static int k_mass_budget(void *state, const hda_rule_ctx *ctx, const hda_rule *rule, int patch,
                         hda_rule_result *out)
{
    const acld_patch *a = layout_acld(ctx, patch);
    if (!a)
        return na(out, "not an acld patch");
    const hda_design *d = ctx->engine;
    cld_rule_result r;
    const cld_rule_status s = cld_rule_mass_budget(a->mass_core + a->mass_cons,
                                                   d ? d->budget_kg : 0, &r);
    out->status = s == CLD_RULE_PASS ? HDA_RULE_PASS
                : s == CLD_RULE_FAIL ? HDA_RULE_FAIL : HDA_RULE_NA;
    snprintf(out->message, sizeof out->message, "core and constraining piezo: %s", r.message);
    return HDA_OK;
}

const hda_rule_kind acld_rule_kinds[] = {
    {"acld-peak-coverage", 1, k_coverage},
    {"acld-core-thickness", 1, k_core_thickness},
    {"acld-mass-budget", 1, k_mass_budget},
    {NULL, 0, NULL}};
