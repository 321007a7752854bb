/* The CLD method in `hda design`, `verify` and `recommend`: its design block
 * (design.methods.cld), the rule-bounded candidate patches it proposes for a
 * target (paper §3.1.1, §3.3, §5.1) and the rule kinds it checks on a layout
 * (cld-peak-coverage, cld-core-thickness, cld-shear-order). */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cld.h"
#include "../sandwich/cld_rules.h"

/* The shipped constraining layer when design.methods.cld names none: the
 * paper's aluminium (§3.1.1), in the thicknesses Fig. 20 varies (the cores'
 * defaults are cld_cores_parse's). */
static const char *const default_constraining = "Al-6082";
static const double default_cons_thickness[] = {0.25e-3, 0.5e-3, 1e-3};
#define NDEFAULT_CONS (int)(sizeof default_cons_thickness / sizeof *default_cons_thickness)

/* Bounds of one rule evaluation met exactly must not fail on rounding. */
#define SLACK 1e-9

/* ---- design.methods.cld ----------------------------------------------------- */

void cld_design_clear(cld_design_opts *o)
{
    cld_choices_free(o->core, o->ncore);
    cld_choices_free(o->cons, o->ncons);
    memset(o, 0, sizeof *o);
}

/* Reads one constraining entry {material, thickness} (absent: the default). */
static int add_constraining(const hda_host *h, const hda_config *cfg, cld_design_opts *o,
                            hda_node n)
{
    static const char *const keys[] = {"material", "thickness", NULL};
    cld_choice *c = cld_push_choice(&o->cons, &o->ncons);
    if (!c)
        return h->error(HDA_ENOMEM, "cld: out of memory reading design.methods.cld");
    int rc;
    if (h->node_kind(n) == HDA_NODE_NONE) {
        if ((rc = cld_default_material(h, cfg, "cld", o->node, default_constraining, 0, &c->mat)))
            return rc;
    } else {
        if ((rc = h->node_check_keys(n, keys)))
            return rc;
        hda_node mn = h->node_get(n, "material");
        if (h->node_kind(mn) == HDA_NODE_NONE)
            return h->node_error(n, "missing required key 'material'");
        if ((rc = h->library_resolve(cfg->lib, mn, 0, &c->mat)))
            return rc;
        c->node = mn;
        c->inline_material = h->node_kind(mn) == HDA_NODE_MAP;
        const int len = cld_list_len(h, n, "thickness");
        if ((rc = cld_choice_room(h, "cld", c, len)) ||
            (rc = h->cfg_numbers_in(n, "thickness", HDA_RANGE_THICKNESS, HDA_POSITIVE,
                                    c->thickness, len, &c->nthickness)))
            return rc;
    }
    if (c->nthickness == 0) {
        if ((rc = cld_choice_room(h, "cld", c, NDEFAULT_CONS)))
            return rc;
        c->nthickness = NDEFAULT_CONS;
        memcpy(c->thickness, default_cons_thickness, sizeof default_cons_thickness);
    }
    return HDA_OK;
}

/* Parses design.methods.cld (node; absent: the defaults) into the state:
 * cores (library names or inline materials), core_thickness (lengths, for
 * every core; default each core's library thicknesses), constraining (one
 * {material, thickness: [...]} or a list of them), face and width.  May be
 * called again for another config; the previous options are dropped.
 * Returns HDA_OK, HDA_EINPUT with file:line:column, or HDA_ENOMEM. */
int cld_design_parse(void *state, const hda_config *cfg, hda_node node)
{
    static const char *const keys[] = {"cores", "core_thickness", "constraining", "face",
                                       "width", NULL};
    cld_state *st = state;
    const hda_host *h = st->host;
    cld_design_opts *o = &st->design;
    cld_design_clear(o);
    o->node = node;
    o->face = 1;
    o->width = cfg->beam.width;
    /* `cld:` with no value (or ~) asks for the defaults, as an absent block. */
    const char *text = h->node_kind(node) == HDA_NODE_SCALAR ? h->node_scalar(node) : NULL;
    const int null = text && (!*text || !strcmp(text, "~") || !strcmp(text, "null"));
    const int present = h->node_kind(node) != HDA_NODE_NONE && !null;
    int rc = present ? h->node_check_keys(node, keys) : HDA_OK;
    hda_node none = node; /* an absent node at the block's path */
    none.id = 0;

    if (!rc)
        rc = cld_cores_parse(h, cfg, "cld", node, present, &o->core, &o->ncore);

    hda_node cons = present ? h->node_get(node, "constraining") : none;
    if (!rc && h->node_kind(cons) == HDA_NODE_SEQ) {
        if (h->node_len(cons) == 0)
            rc = h->node_error(cons, "needs at least one {material: ..., thickness: [...]}");
        for (int i = 0; !rc && i < h->node_len(cons); i++)
            rc = add_constraining(h, cfg, o, h->node_at(cons, i));
    } else if (!rc) {
        rc = add_constraining(h, cfg, o, cons);
    }

    hda_node fn = present ? h->node_get(node, "face") : none;
    if (!rc && h->node_kind(fn) != HDA_NODE_NONE) {
        const char *s = h->node_scalar(fn);
        o->face = s && !strcmp(s, "top") ? 1 : s && !strcmp(s, "bottom") ? -1 : 0;
        if (!o->face)
            rc = s ? h->node_error(fn, "expected top or bottom, got '%s'", s)
                   : h->node_error(fn, "expected top or bottom");
    }
    hda_node wn = present ? h->node_get(node, "width") : none;
    if (!rc && h->node_kind(wn) != HDA_NODE_NONE) {
        rc = h->cfg_number_in(node, "width", HDA_RANGE_WIDTH, HDA_POSITIVE, &o->width);
        if (!rc && o->width > cfg->beam.width * (1 + 1e-12))
            rc = h->node_error(wn, "the patches (%g mm) would be wider than the beam (%g mm)",
                               o->width * 1e3, cfg->beam.width * 1e3);
        o->width_given = 1;
    }
    if (rc) {
        cld_design_clear(o);
        return rc;
    }
    o->cfg = cfg;
    return HDA_OK;
}

/* ---- The coverage rule ---------------------------------------------------------- */

/* The coverage rule's parameters for one target, from the rulebook's
 * cld-peak-coverage rule (NULL: its defaults). */
typedef struct coverage_params {
    int energy;            /* params.peak: "energy" (central part) or "lobe" */
    double target;         /* coverage, or coverage_mode2 for mode 2 */
    double tolerance, centre_tolerance;
    double root_start, root_tolerance;
    double root_min, root_max; /* of root_coverage */
} coverage_params;

static coverage_params coverage_of(const hda_host *h, const hda_rule *r, int mode)
{
    coverage_params c;
    const char *peak = r ? h->node_scalar(h->node_get(r->params, "peak")) : NULL;
    c.energy = peak && !strcmp(peak, "energy");
    const double cov = h->rule_number(r, "coverage", 0.9);
    c.target = mode == 2 ? h->rule_number(r, "coverage_mode2", 0.6) : cov;
    c.tolerance = h->rule_number(r, "tolerance", 0.15);
    c.centre_tolerance = h->rule_number(r, "centre_tolerance", 0.15);
    c.root_start = h->rule_number(r, "root_start", 0.06);
    c.root_tolerance = h->rule_number(r, "root_tolerance", 0.05);
    int n = h->rule_list_len(r, "root_coverage");
    c.root_min = c.root_max = n > 0 ? h->rule_list_number(r, "root_coverage", 0, 0.2) : 0.2;
    if (n == 0)
        c.root_max = 0.3;
    for (int i = 1; i < n; i++) {
        double v = h->rule_list_number(r, "root_coverage", i, c.root_min);
        c.root_min = fmin(c.root_min, v);
        c.root_max = fmax(c.root_max, v);
    }
    return c;
}

/* The target's peak span as the rule defines it (hda_rule_peak's reading). */
static void peak_of(const coverage_params *c, const hda_design_target *t, double span[2])
{
    span[0] = c->energy ? t->energy_span[0] : t->lobe[0];
    span[1] = c->energy ? t->energy_span[1] : t->lobe[1];
}

/* The coverage rule on a patch spanning span (x/L) for target t: centred on
 * the peak covering about c->target of it, or for a mode without a peak
 * starting near root_start and covering root_coverage of the beam.  Fills
 * out and returns its status (PASS, FAIL or NA). */
static hda_rule_status coverage_verdict(const coverage_params *c, const hda_design_target *t,
                                        const double span[2], hda_rule_result *out)
{
    if (!t->has_peak) {
        const double len = span[1] - span[0];
        const int start_ok = fabs(span[0] - c->root_start) <= c->root_tolerance + SLACK;
        const int len_ok = len >= c->root_min - c->root_tolerance - SLACK &&
                           len <= c->root_max + c->root_tolerance + SLACK;
        out->status = start_ok && len_ok ? HDA_RULE_PASS : HDA_RULE_FAIL;
        snprintf(out->message, sizeof out->message,
                 "mode %d has no strain-energy peak: the patch starts at x/L %.3f and covers "
                 "%.0f %% of the beam (rule: from x/L %.3g +- %.3g, %.0f-%.0f %% of the beam "
                 "+- %.0f %%)", t->mode, span[0], 100 * len, c->root_start, c->root_tolerance,
                 100 * c->root_min, 100 * c->root_max, 100 * c->root_tolerance);
        return out->status;
    }
    double peak[2];
    peak_of(c, t, peak);
    const cld_coverage_rule rule = {c->target, c->tolerance, c->centre_tolerance};
    cld_rule_result r;
    cld_rule_status s = cld_rule_peak_coverage(span, peak, t->peak_max, &rule, &r);
    out->status = s == CLD_RULE_PASS ? HDA_RULE_PASS
                : s == CLD_RULE_FAIL ? HDA_RULE_FAIL : HDA_RULE_NA;
    snprintf(out->message, sizeof out->message, "mode %d, %s x/L %.3f-%.3f: %s", t->mode,
             c->energy ? "peak (its central energy part)" : "peak (its lobe)", peak[0], peak[1],
             r.message);
    return out->status;
}

/* ---- Proposals ---------------------------------------------------------------- */

/* Whether method m is this plugin (the host copies method tables, so the
 * table's address is not ours; its functions are). */
static int is_cld(const hda_method *m) { return m && m->patch_free == cld_patch_free; }

/* A CLD patch chosen for a higher target of the design run behind ctx. */
typedef struct chosen_cld {
    cld_design design;    /* mode, span, G' at its target */
    const cld_patch *patch;
} chosen_cld;

/* The CLD patches the engine has chosen so far for targets above tg (they
 * come first: the flowchart runs from the highest target down), read from
 * the engine's run (ctx->engine, an hda_design).  Up to max into out. */
static int chosen_above(const hda_host *h, const hda_rule_ctx *ctx,
                        const hda_design_target *tg, chosen_cld *out, int max)
{
    const hda_design *d = ctx->engine;
    if (!d || d->kind != 0 || ctx->target != d->target)
        return 0;
    int t = -1;
    for (int i = 0; i < ctx->ntarget; i++)
        if (&ctx->target[i] == tg)
            t = i;
    int n = 0;
    for (int u = 0; u < t && n < max; u++) {
        const hda_target_result *tr = &d->result[u];
        if (tr->chosen < 0 || tr->chosen >= tr->nmethod || !is_cld(tr->best[tr->chosen].method))
            continue;
        const hda_method_best *b = &tr->best[tr->chosen];
        for (int k = 0; k < d->nmethods; k++) {
            const hda_candidates *cl = hda_design_cands(d, u, k);
            if (d->cand_method[k] != b->method || b->candidate < 0 || b->candidate >= cl->n)
                continue;
            const cld_patch *p = cl->c[b->candidate].patch;
            out[n].patch = p;
            out[n].design.mode = tr->mode;
            out[n].design.span[0] = b->span[0];
            out[n].design.span[1] = b->span[1];
            out[n].design.shear_modulus = cld_storage_modulus(h, p->core.mat, d->target[u].f_hz,
                                                          ctx->cfg->analysis.temperature);
            n++;
        }
    }
    return n;
}

/* The u_c field of a candidate at span: the engine may move a later patch
 * against an earlier one (overlaps are resolved by butting them), and two
 * constraining layers on one face must not share a node's u_c.  So a
 * candidate takes the other field than its neighbours along the beam among
 * the higher targets' chosen patches on its face (the nearer one's when the
 * two differ); patch_parse's alternation gives the same topology when the
 * written layout is read back. */
static int design_field(const cld_state *st, int face, const double span[2],
                        const chosen_cld *ch, int nch)
{
    const int base = st->uc_field[face > 0 ? CLD_UC_TOP : CLD_UC_BOTTOM];
    const int alt = st->uc_field[face > 0 ? CLD_UC_TOP_ALT : CLD_UC_BOTTOM_ALT];
    const double mid = 0.5 * (span[0] + span[1]);
    int pred = -1, succ = -1;
    double gp = 0, gs = 0;
    for (int i = 0; i < nch; i++) {
        if (!ch[i].patch || ch[i].patch->face != face)
            continue;
        const double *s = ch[i].design.span;
        const double m = 0.5 * (s[0] + s[1]);
        if (m <= mid && (pred < 0 || m > 0.5 * (ch[pred].design.span[0] + ch[pred].design.span[1]))) {
            pred = i;
            gp = span[0] - s[1];
        }
        if (m > mid && (succ < 0 || m < 0.5 * (ch[succ].design.span[0] + ch[succ].design.span[1]))) {
            succ = i;
            gs = s[0] - span[1];
        }
    }
    int avoid = -1;
    if (pred >= 0 && succ >= 0)
        avoid = ch[pred].patch->field == ch[succ].patch->field || gp <= gs
                    ? ch[pred].patch->field : ch[succ].patch->field;
    else if (pred >= 0)
        avoid = ch[pred].patch->field;
    else if (succ >= 0)
        avoid = ch[succ].patch->field;
    return avoid == base ? alt : base;
}

/* Writes a thickness in mm with few digits ("0.254 mm"). */
static void mm(char *buf, size_t len, double m) { snprintf(buf, len, "%.4g mm", m * 1e3); }

/* A new cld_patch for candidate c, as patch_parse makes one (no config node). */
static cld_patch *candidate_patch(const cld_state *st, const cld_choice *core,
                                  const cld_choice *cons, double hv, double hc, int field)
{
    const cld_design_opts *o = &st->design;
    cld_patch *p = calloc(1, sizeof *p);
    if (!p)
        return NULL;
    p->host = st->host;
    p->node = o->node;
    p->core = (cld_layer_spec){core->mat, hv, core->inline_material};
    p->constraining = (cld_layer_spec){cons->mat, hc, cons->inline_material};
    p->face = o->face;
    p->width = o->width;
    p->width_given = o->width_given;
    p->field = field;
    p->core_mod = (cld_modulus){st->host, core->mat, core->node};
    p->cons_mod = (cld_modulus){st->host, cons->mat, cons->node};
    p->layer_v = p->layer_c = -1;
    return p;
}

/* Whether spans a and b share a stretch of beam (the engine's test). */
static int overlap(const double a[2], const double b[2])
{
    return a[0] < b[1] - 1e-9 && b[0] < a[1] - 1e-9;
}

/* The spans of the patches chosen so far for higher targets, whatever their
 * method (the engine's run behind ctx; none outside a design).  Up to max. */
static int obstacles_above(const hda_rule_ctx *ctx, const hda_design_target *tg,
                           double (*out)[2], int max)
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
        n++;
    }
    return n;
}

/* The span s moved and, if it must, shortened to share no beam with the
 * obstacles while its middle stays within delta of centre (the coverage
 * rule's centre tolerance): into out.  Returns 0 when s overlaps nothing
 * (out = s), 1 when fitted, -1 when the centre itself is taken. */
static int fit_centred(const double s[2], double centre, double delta, const double (*ob)[2],
                       int nob, double out[2])
{
    out[0] = s[0];
    out[1] = s[1];
    int hit = 0;
    for (int i = 0; i < nob; i++)
        hit |= overlap(s, ob[i]);
    if (!hit)
        return 0;
    double g0 = 0, g1 = 1; /* the free stretch around the centre */
    for (int i = 0; i < nob; i++) {
        if (ob[i][0] < centre - 1e-9 && centre + 1e-9 < ob[i][1])
            return -1;
        if (ob[i][1] <= centre + 1e-9)
            g0 = fmax(g0, ob[i][1]);
        else
            g1 = fmin(g1, ob[i][0]);
    }
    const double len = s[1] - s[0];
    if (g1 - g0 >= len) { /* the whole length fits: as near the centre as it can */
        double m = fmin(fmax(centre, g0 + 0.5 * len), g1 - 0.5 * len);
        if (fabs(m - centre) <= delta) {
            out[0] = m - 0.5 * len;
            out[1] = m + 0.5 * len;
            return 1;
        }
    }
    /* Shorter: the middle as far into the stretch as the tolerance allows. */
    double m = fmin(fmax(0.5 * (g0 + g1), centre - delta), centre + delta);
    double l = fmin(len, 2 * fmin(m - g0, g1 - m));
    if (!(l > 0))
        return -1;
    out[0] = m - 0.5 * l;
    out[1] = m + 0.5 * l;
    return 1;
}

/* A root span s cut short before the first obstacle it runs into; returns
 * 0 when s overlaps nothing, 1 when cut, -1 when its start is taken. */
static int fit_root(const double s[2], const double (*ob)[2], int nob, double out[2])
{
    out[0] = s[0];
    out[1] = s[1];
    int hit = 0;
    for (int i = 0; i < nob; i++) {
        if (!overlap(s, ob[i]))
            continue;
        if (ob[i][0] <= s[0] + 1e-9)
            return -1;
        out[1] = fmin(out[1], ob[i][0]);
        hit = 1;
    }
    return hit;
}

/* One span to propose (x/L) and what the summary says about it. */
typedef struct span_request {
    double span[2];
    char what[96];
} span_request;

/* Appends span to out unless it is there already; the summary names the
 * peak share it covers (or the beam share from the root). */
static int push_span(span_request *out, int n, int max, const double span[2],
                     const coverage_params *c, const hda_design_target *tg, int fitted)
{
    for (int i = 0; i < n; i++)
        if (fabs(out[i].span[0] - span[0]) < 1e-9 && fabs(out[i].span[1] - span[1]) < 1e-9)
            return n;
    if (n >= max)
        return n;
    out[n].span[0] = span[0];
    out[n].span[1] = span[1];
    const char *tail = fitted ? ", beside the higher targets' patches" : "";
    if (!tg->has_peak) {
        snprintf(out[n].what, sizeof out[n].what, "%.0f %% of the beam from x/L %.2f%s",
                 100 * (span[1] - span[0]), span[0], tail);
    } else {
        double peak[2];
        peak_of(c, tg, peak);
        double cov = (fmin(span[1], peak[1]) - fmax(span[0], peak[0])) / (peak[1] - peak[0]);
        snprintf(out[n].what, sizeof out[n].what, "%.0f %% of peak%s", 100 * fmax(cov, 0), tail);
    }
    return n + 1;
}

/* The spans the coverage rule bounds for target tg: each `candidates`
 * coverage within the rule's tolerance, centred on the peak's maximum; for a
 * mode without a peak, each root_coverage fraction of the beam from
 * root_start.  A span that would overlap a patch chosen for a higher target
 * is fitted beside it (patches do not overlap, §3.3, §5.1) when the fitted
 * span still passes the coverage rule; otherwise it is offered as it is and
 * the engine's overlap resolution has the last word.  Spans outside the
 * rule (clipped by the beam's end) are dropped.  The count into *count, the
 * spans into *out (malloc'ed, the caller frees).  Returns HDA_OK or
 * HDA_ENOMEM. */
static int span_requests(const hda_host *h, const hda_rule *r, const coverage_params *c,
                         const hda_design_target *tg, const double (*ob)[2], int nob,
                         span_request **out, int *count)
{
    /* As many spans as the rule lists coverages (at least the defaults). */
    const int nr = h->rule_list_len(r, "root_coverage"), nc = h->rule_list_len(r, "candidates");
    const int max = (nr > nc ? nr : nc) + 2;
    double(*want)[2] = malloc((size_t)max * sizeof *want);
    double *cov = malloc((size_t)max * sizeof *cov);
    *out = malloc((size_t)max * sizeof **out);
    *count = 0;
    if (!want || !cov || !*out) {
        free(want);
        free(cov);
        free(*out);
        *out = NULL;
        return h->error(HDA_ENOMEM, "cld: out of memory proposing spans");
    }
    int nwant = 0;
    double peak[2] = {0, 1}, centre = 0.5;
    if (!tg->has_peak) {
        for (int i = 0; i < (nr ? nr : 2); i++) {
            double f = h->rule_list_number(r, "root_coverage", i, i ? 0.3 : 0.2);
            double a = fmax(0, fmin(c->root_start, 1)), b = fmin(1, a + f);
            if (b > a) {
                want[nwant][0] = a;
                want[nwant++][1] = b;
            }
        }
    } else {
        peak_of(c, tg, peak);
        centre = fmin(fmax(tg->peak_max, peak[0]), peak[1]);
        int ncov = 0;
        for (int i = 0; i < nc; i++) {
            double v = h->rule_list_number(r, "candidates", i, c->target);
            if (v > 0 && fabs(v - c->target) <= c->tolerance + SLACK)
                cov[ncov++] = v; /* within the rule-bounded range */
        }
        if (ncov == 0) /* no listed coverage within the rule: its own */
            cov[ncov++] = c->target;
        for (int i = 0; i < ncov; i++) {
            cld_request q = {tg->mode, {peak[0], peak[1]}, centre, cov[i], 1, 1, 0, 0, NULL,
                             0, NULL, 0, NULL};
            cld_proposal_span(&q, want[nwant++]);
        }
    }
    int n = 0;
    for (int i = 0; i < nwant; i++) {
        double fit[2];
        const double delta = c->centre_tolerance * (peak[1] - peak[0]);
        int how = tg->has_peak ? fit_centred(want[i], centre, delta, ob, nob, fit)
                               : fit_root(want[i], ob, nob, fit);
        hda_rule_result v;
        if (how == 1 && coverage_verdict(c, tg, fit, &v) == HDA_RULE_PASS)
            n = push_span(*out, n, max, fit, c, tg, 1);
        else if (coverage_verdict(c, tg, want[i], &v) == HDA_RULE_PASS)
            n = push_span(*out, n, max, want[i], c, tg, 0);
    }
    free(want);
    free(cov);
    *count = n;
    return HDA_OK;
}

#define MAX_CHOSEN HDA_MAX_TARGETS

/* Proposes the rule-bounded CLD patches for target tg: every span the
 * coverage rule allows (span_requests) with every core and constraining
 * option and thickness, keeping h_v >= h_c, the mass budget and the
 * shear-modulus rule against the CLD patches already chosen for higher
 * targets.  Each candidate is a cld_patch as patch_parse would make it; the
 * list owns it.  When nothing is left, a warning says what ruled it out. */
int cld_design_propose(void *state, const hda_rule_ctx *ctx, const hda_design_target *tg,
                       hda_candidates *out)
{
    cld_state *st = state;
    const hda_host *h = st->host;
    const hda_config *cfg = ctx->cfg;
    int rc;
    if (st->design.cfg != cfg &&
        (rc = cld_design_parse(state, cfg, h->node_get(cfg->design.methods, "cld"))))
        return rc;
    const cld_design_opts *o = &st->design;
    const hda_rule *rule = ctx->rules ? h->rulebook_kind(ctx->rules, "cld-peak-coverage") : NULL;
    const coverage_params cp = coverage_of(h, rule, tg->mode);
    const double T = cfg->analysis.temperature;

    span_request *req = NULL; /* the spans, from span_requests() */
    int nreq = 0;
    /* Options with the cores' G' at the target. */
    cld_layer_option *core = calloc((size_t)o->ncore, sizeof *core);
    cld_layer_option *cons = calloc((size_t)o->ncons, sizeof *cons);
    int *core_of = calloc((size_t)o->ncore, sizeof *core_of);
    chosen_cld *chosen = malloc(MAX_CHOSEN * sizeof *chosen);
    cld_design *other = malloc(MAX_CHOSEN * sizeof *other);
    double(*ob)[2] = malloc(MAX_CHOSEN * sizeof *ob);
    if (!core || !cons || !core_of || !chosen || !other || !ob) {
        rc = h->error(HDA_ENOMEM, "cld: out of memory proposing patches");
        goto done;
    }
    int ncore = 0;
    for (int i = 0; i < o->ncore; i++) {
        const cld_choice *c = &o->core[i];
        double g = cld_storage_modulus(h, c->mat, tg->f_hz, T);
        if (!(g > 0)) {
            h->warn("cld: core '%s' has no data at mode %d's %.4g Hz and %.4g \u00B0C; not "
                    "proposed", c->mat->name, tg->mode, tg->f_hz, T - 273.15);
            continue;
        }
        core[ncore] = (cld_layer_option){c->mat->name, c->mat->density, g, c->nthickness,
                                         c->thickness};
        core_of[ncore++] = i;
    }
    for (int k = 0; k < o->ncons; k++)
        cons[k] = (cld_layer_option){o->cons[k].mat->name, o->cons[k].mat->density, 0,
                                     o->cons[k].nthickness, o->cons[k].thickness};
    const int nchosen = chosen_above(h, ctx, tg, chosen, MAX_CHOSEN);
    for (int i = 0; i < nchosen; i++)
        other[i] = chosen[i].design;
    const int nob = obstacles_above(ctx, tg, ob, MAX_CHOSEN);
    rc = HDA_OK;
    if (ncore == 0)
        goto done;

    if ((rc = span_requests(h, rule, &cp, tg, (const double(*)[2])ob, nob, &req, &nreq)))
        goto done;
    cld_proposal_stats sum = {0, 0, 0, 0};
    const int before = out->n;
    for (int q = 0; q < nreq && !rc; q++) {
        const double *sp = req[q].span;
        /* The span itself as the request's peak, covered in full. */
        cld_request cr = {tg->mode, {sp[0], sp[1]}, 0.5 * (sp[0] + sp[1]), 1.0,
                          cfg->beam.length, o->width, tg->budget_kg, ncore, core, o->ncons,
                          cons, nchosen, nchosen ? other : NULL};
        cld_candidate *cand = NULL;
        int n = 0;
        cld_proposal_stats stq;
        char why[256] = "";
        rc = cld_propose(&cr, &cand, &n, &stq, why, sizeof why);
        if (rc) {
            rc = h->error(rc, "cld: proposing for mode %d: %s", tg->mode, why);
            break;
        }
        sum.considered += stq.considered;
        sum.rejected_thickness += stq.rejected_thickness;
        sum.rejected_mass += stq.rejected_mass;
        sum.rejected_shear += stq.rejected_shear;
        for (int i = 0; i < n && !rc; i++) {
            const cld_candidate *c = &cand[i];
            const cld_choice *cc = &o->core[core_of[c->core]], *kc = &o->cons[c->constraining];
            cld_patch *p = candidate_patch(st, cc, kc, c->hv, c->hc,
                                           design_field(st, o->face, c->span, chosen, nchosen));
            if (!p) {
                rc = h->error(HDA_ENOMEM, "cld: out of memory proposing patches");
                break;
            }
            char a[32], b[32], summary[200];
            mm(a, sizeof a, c->hv);
            mm(b, sizeof b, c->hc);
            snprintf(summary, sizeof summary, "%s %s + %s %s, %s", cc->mat->name, a,
                     kc->mat->name, b, req[q].what);
            rc = h->candidates_add(out, p, c->span, c->mass_kg, summary, cld_patch_free, state);
        }
        free(cand);
    }
    if (!rc && out->n == before) {
        if (nreq == 0)
            snprintf(out->why, sizeof out->why, "no span for mode %d passes the coverage rule",
                     tg->mode);
        else
            snprintf(out->why, sizeof out->why, "of %d layer combinations on %d span%s, %d have "
                     "h_v < h_c, %d exceed the %.3g g budget and %d break the shear-modulus "
                     "order with a higher target's patch", sum.considered, nreq,
                     nreq == 1 ? "" : "s", sum.rejected_thickness, sum.rejected_mass,
                     1e3 * tg->budget_kg, sum.rejected_shear);
        h->warn("cld: no candidate for mode %d: %s", tg->mode, out->why);
    }
done:
    free(req);
    free(core);
    free(cons);
    free(core_of);
    free(chosen);
    free(other);
    free(ob);
    return rc;
}

/* ---- Rule kinds ------------------------------------------------------------------ */

/* The CLD patch at index patch of the layout, or NULL when it is not ours. */
static const cld_patch *layout_cld(const hda_rule_ctx *ctx, int patch)
{
    if (!ctx->layout || patch < 0 || patch >= ctx->layout->npatch)
        return NULL;
    const hda_patch *p = &ctx->layout->patch[patch];
    return is_cld(p->method) ? p->state : NULL;
}

/* The target patch serves, or NULL. */
static const hda_design_target *target_of(const hda_rule_ctx *ctx, int patch)
{
    int t = ctx->patch_target ? ctx->patch_target[patch] : -1;
    return t >= 0 && t < ctx->ntarget ? &ctx->target[t] : NULL;
}

static int na(hda_rule_result *out, const char *msg)
{
    out->status = HDA_RULE_NA;
    snprintf(out->message, sizeof out->message, "%s", msg);
    return HDA_OK;
}

/* cld-peak-coverage (§3.1.1, §3.3): the patch is centred on its target's
 * strain-energy peak and covers about 90 % of it (60 % for mode 2); for a
 * mode without a peak it starts near the root. */
static int k_coverage(void *state, const hda_rule_ctx *ctx, const hda_rule *rule, int patch,
                      hda_rule_result *out)
{
    const cld_state *st = state;
    if (!layout_cld(ctx, patch))
        return na(out, "not a cld patch");
    const hda_design_target *t = target_of(ctx, patch);
    if (!t)
        return na(out, "patch serves no target");
    const coverage_params cp = coverage_of(st->host, rule, t->mode);
    coverage_verdict(&cp, t, ctx->layout->patch[patch].span, out);
    return HDA_OK;
}

/* cld-core-thickness (§3.3): h_v >= h_c. */
static int k_core_thickness(void *state, const hda_rule_ctx *ctx, const hda_rule *rule,
                            int patch, hda_rule_result *out)
{
    const cld_patch *p = layout_cld(ctx, patch);
    if (!p)
        return na(out, "not a cld patch");
    cld_rule_result r;
    cld_rule_status s = cld_rule_core_thickness(p->core.thickness, p->constraining.thickness, &r);
    out->status = s == CLD_RULE_PASS ? HDA_RULE_PASS : HDA_RULE_FAIL;
    snprintf(out->message, sizeof out->message, "%s", r.message);
    return HDA_OK;
}

/* cld-shear-order (§5.1), over the whole layout: of every two CLD patches
 * serving different targets, when the higher target's patch is shorter its
 * core has the higher G' (each at its own target's frequency). */
static int k_shear_order(void *state, const hda_rule_ctx *ctx, const hda_rule *rule, int patch,
                         hda_rule_result *out)
{
    const cld_state *st = state;
    const hda_model *m = ctx->layout;
    if (!m)
        return na(out, "no layout");
    cld_design *d = malloc((size_t)(m->npatch ? m->npatch : 1) * sizeof *d);
    int *idx = malloc((size_t)(m->npatch ? m->npatch : 1) * sizeof *idx);
    if (!d || !idx) {
        free(d);
        free(idx);
        return st->host->error(HDA_ENOMEM, "cld: out of memory checking the shear order");
    }
    int n = 0;
    for (int i = 0; i < m->npatch; i++) {
        const cld_patch *p = layout_cld(ctx, i);
        const hda_design_target *t = p ? target_of(ctx, i) : NULL;
        if (!t)
            continue;
        d[n] = (cld_design){t->mode, {m->patch[i].span[0], m->patch[i].span[1]},
                            cld_storage_modulus(st->host, p->core.mat, t->f_hz, m->temperature)};
        idx[n++] = i;
    }
    int pass = 0;
    out->status = HDA_RULE_NA;
    snprintf(out->message, sizeof out->message, "%s",
             n < 2 ? "fewer than two cld patches serve targets"
                   : "no higher target's cld patch is shorter than a lower one's");
    for (int i = 0; i < n && out->status != HDA_RULE_FAIL; i++)
        for (int j = i + 1; j < n; j++) {
            cld_rule_result r;
            cld_rule_status s = cld_rule_shear_order(&d[i], &d[j], &r);
            if (s == CLD_RULE_FAIL) {
                out->status = HDA_RULE_FAIL;
                snprintf(out->message, sizeof out->message, "patches %d and %d: %s", idx[i] + 1,
                         idx[j] + 1, r.message);
                break;
            }
            if (s == CLD_RULE_PASS) {
                if (!pass++)
                    snprintf(out->message, sizeof out->message, "patches %d and %d: %s",
                             idx[i] + 1, idx[j] + 1, r.message);
                out->status = HDA_RULE_PASS;
            }
        }
    if (out->status == HDA_RULE_PASS && pass > 1) {
        size_t len = strlen(out->message);
        snprintf(out->message + len, sizeof out->message - len, " (and %d more pair%s)",
                 pass - 1, pass > 2 ? "s" : "");
    }
    free(d);
    free(idx);
    return HDA_OK;
}

const hda_rule_kind cld_rule_kinds[] = {
    {"cld-peak-coverage", 1, k_coverage},
    {"cld-core-thickness", 1, k_core_thickness},
    {"cld-shear-order", 0, k_shear_order},
    {NULL, 0, NULL}};

/* ---- Describing a patch -------------------------------------------------------- */

/* What the patch adds on its face: core and constraining layer (m). */
double cld_patch_thickness(void *state, void *patch)
{
    const cld_patch *p = patch;
    return p->core.thickness + p->constraining.thickness;
}

/* "ISD112 0.254 mm + Al-6082 0.5 mm, top" (and the width when given). */
int cld_patch_describe(void *state, void *patch, char *buf, size_t len)
{
    const cld_patch *p = patch;
    char a[32], b[32];
    mm(a, sizeof a, p->core.thickness);
    mm(b, sizeof b, p->constraining.thickness);
    int n = snprintf(buf, len, "%s %s + %s %s, %s", p->core.mat->name, a,
                     p->constraining.mat->name, b, p->face > 0 ? "top" : "bottom");
    if (p->width_given && n >= 0 && (size_t)n < len)
        snprintf(buf + n, len - (size_t)n, ", width %.4g mm", p->width * 1e3);
    return HDA_OK;
}
