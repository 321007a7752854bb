/* The rule engine: the rule kinds the core provides (budget, ordering,
 * thin layers, overlap, re-tuning, hardware limits, combined verification)
 * and the pass that applies every rule of a rulebook to a layout, finding
 * each kind in the core or in a plugin and reporting any kind nobody knows. */
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "engine.h"

/* The design run behind a rule context (the core's kinds read its log). */
static const hda_design *design_of(const hda_rule_ctx *ctx) { return ctx->engine; }

static int is_active(const hda_method *m) { return m && (m->flags & HDA_METHOD_ACTIVE); }

/* Patch i of m is active when its method is and it closes a loop (an acld
 * patch without a sensor is a passive sandwich). */
static int patch_active(const hda_model *m, int i)
{
    if (!is_active(m->patch[i].method))
        return 0;
    for (int k = 0; k < m->nloop; k++)
        if (m->loop[k].patch == i)
            return 1;
    return 0;
}

static int say(hda_rule_result *out, hda_rule_status s, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static int say(hda_rule_result *out, hda_rule_status s, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(out->message, sizeof out->message, fmt, ap);
    va_end(ap);
    out->status = s;
    return HDA_OK;
}

/* mass-budget: a passive patch weighs at most the budget; an active one's
 * actuator defines it (its sensor is not counted, §3.3). */
static int k_mass_budget(void *state, const hda_rule_ctx *ctx, const hda_rule *rule, int patch,
                         hda_rule_result *out)
{
    const hda_patch *p = &ctx->layout->patch[patch];
    const hda_design *d = design_of(ctx);
    const double budget = d ? d->budget_kg : 0;
    if (patch_active(ctx->layout, patch))
        return say(out, HDA_RULE_NA, "%s: the actuator's mass defines the budget (the sensor "
                   "is not counted)", p->method->name);
    if (!(budget > 0))
        return say(out, HDA_RULE_NA, "no mass budget set (design.budget)");
    const double tol = hda_rule_number(rule, "tolerance", 0.02);
    if (p->mass <= budget * (1 + tol))
        return say(out, HDA_RULE_PASS, "%s patch %.2f g within the budget %.2f g", p->method->name,
                   1e3 * p->mass, 1e3 * budget);
    return say(out, HDA_RULE_FAIL, "%s patch %.2f g exceeds the budget %.2f g", p->method->name,
               1e3 * p->mass, 1e3 * budget);
}

/* method-order: with targets from the highest mode down, once an active
 * method serves a target every lower target is active too (§5.1). */
static int k_method_order(void *state, const hda_rule_ctx *ctx, const hda_rule *rule, int patch,
                          hda_rule_result *out)
{
    const hda_design *d = design_of(ctx);
    if (!d || !ctx->layout)
        return say(out, HDA_RULE_NA, "no layout");
    int active_from = 0; /* mode of the highest active target seen */
    char order[256] = "";
    for (int t = 0; t < ctx->ntarget; t++) {
        const hda_target_result *tr = &d->result[t];
        if (tr->patch < 0)
            continue;
        const hda_method *m = ctx->layout->patch[tr->patch].method;
        size_t len = strlen(order);
        snprintf(order + len, sizeof order - len, "%s%d:%s", len ? ", " : "", tr->mode, m->name);
        if (is_active(m) && !active_from)
            active_from = tr->mode;
        else if (!is_active(m) && active_from)
            return say(out, HDA_RULE_FAIL, "mode %d is passive (%s) below mode %d, which is "
                       "active (%s)", tr->mode, m->name, active_from, order);
    }
    return say(out, HDA_RULE_PASS, "assigned from the highest target down (%s)",
               *order ? order : "no patches");
}

/* thin-layers: what a patch adds on one face against the beam (§3.2.1). */
static int k_thin_layers(void *state, const hda_rule_ctx *ctx, const hda_rule *rule, int patch,
                         hda_rule_result *out)
{
    const hda_patch *p = &ctx->layout->patch[patch];
    if (!p->method->patch_thickness)
        return say(out, HDA_RULE_NA, "%s does not report its thickness", p->method->name);
    const double h = p->method->patch_thickness(p->method_state, p->state);
    const double hb = ctx->layout->beam.thickness, lim = hda_rule_number(rule, "max_ratio", 0.26);
    const double r = h / hb;
    return say(out, r <= lim * (1 + 1e-9) ? HDA_RULE_PASS : HDA_RULE_FAIL,
               "%s adds %.3f mm on a %.3f mm beam: h/h_b = %.3f (limit %.2f)", p->method->name,
               1e3 * h, 1e3 * hb, r, lim);
}

/* Faces patch i of m covers (HDA_FACE_*), from its method's patch_faces on
 * the config node it was read from; both faces (no stacking) for a method
 * without the slot, or for a layout whose patches are not its config's (a
 * design's combined layout). */
static unsigned patch_faces(const hda_model *m, int i)
{
    const hda_patch *p = &m->patch[i];
    const hda_method *me = p->method;
    const hda_config *cfg = m->cfg;
    const unsigned both = HDA_FACE_TOP | HDA_FACE_BOTTOM;
    if (me->size < offsetof(hda_method, patch_faces) + sizeof me->patch_faces ||
        !me->patch_faces || !cfg || cfg->npatch != m->npatch)
        return both;
    const hda_patch_cfg *pc = &cfg->patch[i];
    if (!pc->method || strcmp(pc->method, me->name) || fabs(pc->span[0] - p->span[0]) > 1e-12 ||
        fabs(pc->span[1] - p->span[1]) > 1e-12)
        return both;
    unsigned faces = 0;
    if (me->patch_faces(p->method_state, pc->node, &faces) != HDA_OK || !faces) {
        hda_error_clear();
        return both;
    }
    return faces & both;
}

/* no-overlap: no two patches on the same face share a stretch of beam (§3.3,
 * §5.1); on opposite faces they may stack. */
static int k_no_overlap(void *state, const hda_rule_ctx *ctx, const hda_rule *rule, int patch,
                        hda_rule_result *out)
{
    const hda_model *m = ctx->layout;
    const hda_design *d = design_of(ctx);
    int stacked = 0;
    for (int i = 0; i < m->npatch; i++)
        for (int j = i + 1; j < m->npatch; j++) {
            const double *a = m->patch[i].span, *b = m->patch[j].span;
            if (!(a[0] < b[1] - 1e-9 && b[0] < a[1] - 1e-9))
                continue;
            const unsigned shared = patch_faces(m, i) & patch_faces(m, j);
            if (!shared) {
                stacked++;
                continue;
            }
            return say(out, HDA_RULE_FAIL, "patch %d (%s %.3f-%.3f) overlaps patch %d (%s "
                       "%.3f-%.3f) on the %s face%s%s%s", i + 1, m->patch[i].method->name, a[0],
                       a[1], j + 1, m->patch[j].method->name, b[0], b[1],
                       shared & HDA_FACE_TOP ? "top" : "bottom",
                       shared == (HDA_FACE_TOP | HDA_FACE_BOTTOM) ? " (and the bottom)" : "",
                       d && *d->overlap_note ? "; " : "", d ? d->overlap_note : "");
        }
    if (stacked)
        return say(out, HDA_RULE_PASS, "no two of the %d patches overlap on one face (%d "
                   "pair%s stacked on opposite faces)%s%s", m->npatch, stacked,
                   stacked == 1 ? "" : "s", d && *d->overlap_note ? "; " : "",
                   d ? d->overlap_note : "");
    return say(out, HDA_RULE_PASS, "no two of the %d patches overlap%s%s", m->npatch,
               d && *d->overlap_note ? "; " : "", d ? d->overlap_note : "");
}

/* The active patches' targets, highest first, as "3, 2, 1". */
static void active_targets(const hda_model *m, char *out, size_t size)
{
    int prev = INT_MAX;
    *out = 0;
    for (;;) {
        int next = 0;
        for (int i = 0; i < m->npatch; i++)
            if (patch_active(m, i) && m->patch[i].target < prev && m->patch[i].target > next)
                next = m->patch[i].target;
        if (!next)
            return;
        size_t len = strlen(out);
        snprintf(out + len, size - len, "%s%d", len ? ", " : "", next);
        prev = next;
    }
}

/* retune-order: active patches re-tuned on the combined layout, from the
 * highest target down (§3.3, App. G).  Design checks the order it re-tuned
 * in; verify, which has the layout alone, re-tunes every loop the same way
 * (from scratch, highest target first) and checks that the controllers
 * given are what that gives, to params.max_setting_gap. */
static int k_retune_order(void *state, const hda_rule_ctx *ctx, const hda_rule *rule, int patch,
                          hda_rule_result *out)
{
    const hda_design *d = design_of(ctx);
    const hda_model *m = ctx->layout;
    int active = 0;
    for (int i = 0; i < m->npatch; i++)
        active += patch_active(m, i);
    if (!active)
        return say(out, HDA_RULE_NA, "no active patch to re-tune");
    char order[128] = "";
    if (!d || d->kind != 0) {
        const double tol = hda_rule_number(rule, "max_setting_gap", 1e-6);
        double worst = 0;
        for (int i = 0; i < m->npatch; i++) {
            const hda_patch *p = &m->patch[i];
            if (!patch_active(m, i))
                continue;
            if (!p->method->patch_tuning_gap)
                return say(out, HDA_RULE_NA, "%s does not say how it re-tunes", p->method->name);
            double gap;
            char derived[160] = "";
            int rc = p->method->patch_tuning_gap(p->method_state, p, m, &gap, derived,
                                                 sizeof derived);
            if (rc == HDA_ENUMERIC) {
                say(out, HDA_RULE_FAIL, "re-tuning the controllers on the combined layout "
                    "fails: %s", hda_errmsg());
                hda_error_clear();
                return HDA_OK;
            }
            if (rc)
                return rc;
            if (!(gap <= tol))
                return say(out, HDA_RULE_FAIL, "patch %d: the %s controller is not the one "
                           "re-tuning on the combined layout from the highest target down "
                           "gives (%s): its settings differ by %.3g %% (want <= %.3g %%)",
                           i + 1, p->method->name, derived, 100 * gap, 100 * tol);
            worst = fmax(worst, gap);
        }
        active_targets(m, order, sizeof order);
        char within[48] = "to the last digit";
        if (worst > 0)
            snprintf(within, sizeof within, "within %.2g", worst);
        return say(out, HDA_RULE_PASS, "the controllers are those re-tuning on the combined "
                   "layout gives, for modes %s (settings %s)", order, within);
    }
    for (int k = 0; k < d->nretuned; k++) {
        size_t len = strlen(order);
        snprintf(order + len, sizeof order - len, "%s%d", k ? ", " : "", d->retuned[k]);
        if (k && d->retuned[k] > d->retuned[k - 1])
            return say(out, HDA_RULE_FAIL, "re-tuned out of order: modes %s", order);
    }
    if (d->nretuned < active)
        return say(out, HDA_RULE_FAIL, "%d of %d active patches re-tuned", d->nretuned, active);
    return say(out, HDA_RULE_PASS, "re-tuned on the combined layout for modes %s", order);
}

/* hardware-limits: for each target, whether saturation at the design
 * amplitude or the amplifier made passive damping win (§3.3). */
static int k_hardware(void *state, const hda_rule_ctx *ctx, const hda_rule *rule, int patch,
                      hda_rule_result *out)
{
    const hda_design *d = design_of(ctx);
    char msg[1024] = "";
    hda_rule_status st = HDA_RULE_PASS;
    for (int t = 0; d && t < ctx->ntarget; t++) {
        const hda_design_target *tg = &ctx->target[t];
        const hda_target_result *tr = &d->result[t];
        if (tr->patch < 0)
            continue;
        const hda_patch *p = &ctx->layout->patch[tr->patch];
        size_t len = strlen(msg);
        if (patch_active(ctx->layout, tr->patch)) {
            const double a = p->method->patch_a_max ? p->method->patch_a_max(p->method_state, p->state) : 0;
            if (tg->amplitude > 0 && a > 0 && a < tg->amplitude) {
                snprintf(msg + len, sizeof msg - len, "%smode %d: %s saturates at %.3g mm < %.3g mm "
                         "(gain reduced)", len ? "; " : "", tg->mode, p->method->name, 1e3 * a,
                         1e3 * tg->amplitude);
                st = HDA_RULE_FAIL;
            } else {
                snprintf(msg + len, sizeof msg - len, "%smode %d: %s within its limits",
                         len ? "; " : "", tg->mode, p->method->name);
                if (a > 0) {
                    len = strlen(msg);
                    snprintf(msg + len, sizeof msg - len, " (a_max %.3g mm)", 1e3 * a);
                }
            }
        } else {
            /* Passive chosen: say what the best active candidate achieved
             * (or why the active methods had none). */
            const hda_method_best *ad = NULL;
            for (int k = 0; k < tr->nmethod; k++) {
                const hda_method_best *b = &tr->best[k];
                if (is_active(b->method) && (!ad || (b->ok && (!ad->ok || b->eta > ad->eta))))
                    ad = b;
            }
            if (ad && ad->ok)
                snprintf(msg + len, sizeof msg - len, "%smode %d: passive eta %.3g beats %s %.3g "
                         "under saturation and bandwidth", len ? "; " : "", tg->mode, tr->eta_alone,
                         ad->method->name, ad->eta);
            else if (ad)
                snprintf(msg + len, sizeof msg - len, "%smode %d: %s not usable (%s)",
                         len ? "; " : "", tg->mode, ad->method->name, ad->why);
            else
                snprintf(msg + len, sizeof msg - len, "%smode %d: passive", len ? "; " : "", tg->mode);
        }
    }
    if (!*msg)
        return say(out, HDA_RULE_NA, "no patches");
    return say(out, st, "%s", msg);
}

/* verify-combined: after combining, each target keeps most of its damping
 * and its frequency moves within a bound (§3.2.2, §5.1). */
static int k_verify(void *state, const hda_rule_ctx *ctx, const hda_rule *rule, int patch,
                    hda_rule_result *out)
{
    const hda_design *d = design_of(ctx);
    const double shift = hda_rule_number(rule, "max_frequency_shift", 0.25);
    const double keep = hda_rule_number(rule, "min_retained", 0.5);
    char msg[1024] = "";
    hda_rule_status st = HDA_RULE_PASS;
    for (int t = 0; d && t < ctx->ntarget; t++) {
        const hda_target_result *tr = &d->result[t];
        size_t len = strlen(msg);
        if (!tr->has_hybrid) {
            snprintf(msg + len, sizeof msg - len, "%smode %d: no half-power peak", len ? "; " : "",
                     tr->mode);
            st = HDA_RULE_FAIL;
            continue;
        }
        /* The shift of the undamped eigenfrequency: what added mass and
         * stiffness do, not where damping moves the response peak. */
        const double df = (tr->f_layout - tr->f_bare) / tr->f_bare;
        int bad = fabs(df) > shift || (tr->eta_alone > 0 && tr->eta_hybrid < keep * tr->eta_alone);
        if (bad)
            st = HDA_RULE_FAIL;
        snprintf(msg + len, sizeof msg - len, "%smode %d: eta %.3g", len ? "; " : "", tr->mode,
                 tr->eta_hybrid);
        len = strlen(msg);
        if (tr->eta_alone > 0)
            snprintf(msg + len, sizeof msg - len, " (alone %.3g)", tr->eta_alone);
        len = strlen(msg);
        snprintf(msg + len, sizeof msg - len, ", f %+.1f %%%s", 100 * df, bad ? " [out of bounds]" : "");
    }
    if (!*msg)
        return say(out, HDA_RULE_NA, "no targets");
    return say(out, st, "%s", msg);
}

/* adds-damping: every target's loss factor on the layout rises over the
 * bare beam's by at least params.min_ratio (§5.1's verification: a patch
 * that does not damp its mode is no design). */
static int k_adds_damping(void *state, const hda_rule_ctx *ctx, const hda_rule *rule, int patch,
                          hda_rule_result *out)
{
    const hda_design *d = design_of(ctx);
    const double ratio = hda_rule_number(rule, "min_ratio", 1.5);
    char msg[1024] = "";
    hda_rule_status st = HDA_RULE_PASS;
    for (int t = 0; d && t < ctx->ntarget; t++) {
        const hda_target_result *tr = &d->result[t];
        size_t len = strlen(msg);
        const char *sep = len ? "; " : "";
        if (tr->patch < 0) {
            st = HDA_RULE_FAIL;
            if (*tr->dropped)
                snprintf(msg + len, sizeof msg - len, "%smode %d: no patch (its %s patch was %s)",
                         sep, tr->mode, tr->best[tr->chosen].method->name, tr->dropped);
            else if (d->kind == 0 && tr->nmethod > 0) {
                /* Every method's reason: the one that came closest is not
                 * always the first. */
                snprintf(msg + len, sizeof msg - len, "%smode %d: no method could damp it (", sep,
                         tr->mode);
                for (int k = 0; k < tr->nmethod; k++) {
                    len = strlen(msg);
                    snprintf(msg + len, sizeof msg - len, "%s%s: %s", k ? "; " : "",
                             tr->best[k].method->name, tr->best[k].why);
                }
                len = strlen(msg);
                snprintf(msg + len, sizeof msg - len, ")");
            }
            else
                snprintf(msg + len, sizeof msg - len, "%smode %d: no patch serves it", sep, tr->mode);
            continue;
        }
        const int ok = tr->has_hybrid && tr->eta_hybrid >= ratio * tr->eta_bare;
        if (!ok)
            st = HDA_RULE_FAIL;
        if (tr->has_hybrid)
            snprintf(msg + len, sizeof msg - len, "%smode %d: eta %.3g against the bare beam's "
                     "%.3g (x%.3g, want x%.3g)", sep, tr->mode, tr->eta_hybrid, tr->eta_bare,
                     tr->eta_hybrid / tr->eta_bare, ratio);
        else
            snprintf(msg + len, sizeof msg - len, "%smode %d: no half-power peak", sep, tr->mode);
    }
    if (!*msg)
        return say(out, HDA_RULE_NA, "no targets");
    return say(out, st, "%s", msg);
}

/* loop-stability: every active patch's loop on the combined layout is stable
 * with a gain margin of at least params.min_gain_margin (App. G). */
static int k_loop_stability(void *state, const hda_rule_ctx *ctx, const hda_rule *rule, int patch,
                            hda_rule_result *out)
{
    const hda_patch *p = &ctx->layout->patch[patch];
    if (!patch_active(ctx->layout, patch))
        return say(out, HDA_RULE_NA, "%s is passive", p->method->name);
    if (!p->method->patch_gain_margin)
        return say(out, HDA_RULE_FAIL, "%s does not report its gain margin", p->method->name);
    const double gm = p->method->patch_gain_margin(p->method_state, p->state);
    const double want = hda_rule_number(rule, "min_gain_margin", 2.0);
    return say(out, gm >= want ? HDA_RULE_PASS : HDA_RULE_FAIL,
               "%s loop stable with a gain margin of %.3g on the combined layout (want >= %.3g)",
               p->method->name, gm, want);
}

static const hda_rule_kind core_kinds[] = {
    {"adds-damping", 0, k_adds_damping},
    {"loop-stability", 1, k_loop_stability},
    {"mass-budget", 1, k_mass_budget},
    {"method-order", 0, k_method_order},
    {"thin-layers", 1, k_thin_layers},
    {"no-overlap", 0, k_no_overlap},
    {"retune-order", 0, k_retune_order},
    {"hardware-limits", 0, k_hardware},
    {"verify-combined", 0, k_verify},
    {NULL, 0, NULL}};

const hda_rule_kind *hda_core_rule_kinds(void) { return core_kinds; }

/* Finds a rule kind in the core, then in each plugin; *owner receives the
 * providing plugin's method (NULL for the core) and *state its state. */
const hda_rule_kind *hda_rule_kind_find(const hda_plugins *plugins, const char *kind,
                                        const hda_method **owner, void **state)
{
    *owner = NULL;
    *state = NULL;
    for (const hda_rule_kind *k = core_kinds; k->name; k++)
        if (!strcmp(k->name, kind))
            return k;
    for (int i = 0; plugins && i < plugins->n; i++) {
        const hda_method *m = plugins->plugin[i].method;
        for (const hda_rule_kind *k = m->rule_kinds; k && k->name; k++)
            if (!strcmp(k->name, kind)) {
                *owner = m;
                *state = plugins->plugin[i].state;
                return k;
            }
    }
    return NULL;
}

static int add_outcome(hda_design *d, const hda_rule *rule, int patch, const hda_rule_result *r)
{
    hda_rule_outcome *o = realloc(d->outcome, (size_t)(d->noutcome + 1) * sizeof *o);
    if (!o)
        return hda_error(HDA_ENOMEM, "out of memory for rule outcomes");
    d->outcome = o;
    hda_rule_outcome *x = &o[d->noutcome++];
    x->rule = rule;
    x->patch = patch;
    x->status = r->status;
    /* A violated warning-rule warns; a violated error-rule fails. */
    if (r->status == HDA_RULE_FAIL && !rule->error)
        x->status = HDA_RULE_WARN;
    snprintf(x->message, sizeof x->message, "%s", r->message);
    return HDA_OK;
}

int hda_rules_apply(hda_design *d, const hda_plugins *plugins, const hda_rule_ctx *ctx)
{
    for (int i = 0; i < d->rules->n; i++) {
        const hda_rule *rule = &d->rules->rule[i];
        const hda_method *owner;
        void *state;
        const hda_rule_kind *k = hda_rule_kind_find(plugins, rule->kind, &owner, &state);
        hda_rule_result r = {HDA_RULE_NA, ""};
        int rc;
        if (!k) {
            r.status = HDA_RULE_NO_KIND;
            snprintf(r.message, sizeof r.message, "no loaded method provides rule kind '%s'%s%s",
                     rule->kind, *rule->method ? " (rule for method " : "",
                     *rule->method ? rule->method : "");
            if (*rule->method)
                strncat(r.message, ")", sizeof r.message - strlen(r.message) - 1);
            if ((rc = add_outcome(d, rule, -1, &r)))
                return rc;
            continue;
        }
        if (!ctx->layout) {
            snprintf(r.message, sizeof r.message, "checked on a layout (design or verify)");
            if ((rc = add_outcome(d, rule, -1, &r)))
                return rc;
            continue;
        }
        if (!k->per_patch) {
            if ((rc = k->check(state, ctx, rule, -1, &r)) || (rc = add_outcome(d, rule, -1, &r)))
                return rc;
            continue;
        }
        int any = 0;
        for (int p = 0; p < ctx->layout->npatch; p++) {
            const hda_method *pm = ctx->layout->patch[p].method;
            if (*rule->method && strcmp(rule->method, pm->name))
                continue;
            if (owner && owner != pm)
                continue;
            any = 1;
            hda_rule_result pr = {HDA_RULE_NA, ""};
            if ((rc = k->check(owner ? state : NULL, ctx, rule, p, &pr)) ||
                (rc = add_outcome(d, rule, p, &pr)))
                return rc;
        }
        if (!any) {
            snprintf(r.message, sizeof r.message, "no %s patch in the layout",
                     *rule->method ? rule->method : (owner ? owner->name : "matching"));
            if ((rc = add_outcome(d, rule, -1, &r)))
                return rc;
        }
    }
    return HDA_OK;
}

int hda_design_failures(const hda_design *d)
{
    int n = 0;
    for (int i = 0; i < d->noutcome; i++)
        n += d->outcome[i].status == HDA_RULE_FAIL;
    return n;
}
