/* hda optimize: starting from the rule design, searches the patches'
 * positions and lengths with NLopt for every promising discrete choice of
 * method and layers per target, controllers tuned on each layout, and
 * verifies the best layout found as hda verify does.
 *
 * Why these algorithms: DIRECT-L is a deterministic global search over a
 * box that needs no start point and no random seed, so a result is the
 * same on every run and thread count; BOBYQA then polishes with a
 * quadratic model inside the same box, which suits a smooth loss factor and
 * uses few evaluations.  Both take only bounds: the constraints are kept by
 * the parametrisation (patches in a fixed order along the beam, each
 * length within its budget) or, for stability and gain margin, by a value
 * below every feasible one. */
#include <math.h>
#include <nlopt.h>
#include <stdlib.h>
#include <string.h>
#include "engine.h"
#include "hda/optimize.h"

/* One discrete choice for a target: a method's candidate, as the layout
 * text of its patch without span (the plugin's own keys), with the length
 * range the budget and the method allow. */
typedef struct choice {
    int k;              /* index into d->cand_method */
    int active;
    char *text;         /* the plugin's keys, indented for a patch, controller to be tuned */
    double span[2];     /* where it starts, x/L */
    double len_min, len_max;
} choice;

/* A combination: one choice per served target. */
typedef struct combo {
    int pick[HDA_MAX_TARGETS];   /* per target: index into its choices, -1 none */
    int order[HDA_MAX_TARGETS];  /* the served targets from the root along the beam */
    int n;                       /* served targets */
    double lmin[HDA_MAX_TARGETS], lmax[HDA_MAX_TARGETS]; /* by position in order */
    double x0[2 * HDA_MAX_TARGETS];   /* start point in the unit box */
    /* The coordinates searched: every gap, and the lengths whose range is
     * not a single value (the others stay at x0). */
    int nvar, var[2 * HDA_MAX_TARGETS];
} combo;

typedef struct optimizer {
    const hda_config *cfg;
    const hda_plugins *plugins;
    const char *datadir;
    const hda_optimize_opts *opts;
    hda_design *d;
    char *header;                /* the layout's text up to its patches */
    int nchoice[HDA_MAX_TARGETS];
    choice *choices[HDA_MAX_TARGETS];
    double min_gm, budget_kg;
    int jobs;                    /* threads of the search: 1 unless every method is concurrent */
} optimizer;

/* What one layout evaluation gave. */
typedef struct evaluation {
    int feasible;
    double value;                /* the objective; below -0.5 when infeasible */
    double eta[HDA_MAX_TARGETS];
    int has[HDA_MAX_TARGETS];
} evaluation;

/* One search task: an NLopt run on one combination. */
typedef struct search {
    const optimizer *o;
    const combo *c;
    int algorithm;               /* NLOPT_GN_DIRECT_L or NLOPT_LN_BOBYQA */
    int budget, used;
    double start[2 * HDA_MAX_TARGETS];
    double best_x[2 * HDA_MAX_TARGETS];
    evaluation best;
    int rc;                      /* a failure that is not infeasibility */
    char why[400];
    nlopt_opt nl;
} search;

hda_optimize_opts hda_optimize_defaults(void)
{
    hda_optimize_opts o;
    memset(&o, 0, sizeof o);
    o.evaluations = HDA_OPTIMIZE_EVALUATIONS;
    o.objective = HDA_OBJECTIVE_MIN;
    o.ordering_rule = 1;
    o.keep = 2;
    return o;
}

void hda_optimum_free(hda_optimum *o)
{
    if (!o)
        return;
    if (o->optimum != o->rules)
        hda_design_free(o->optimum);
    hda_design_free(o->rules);
    if (o->optimum_cfg)
        hda_config_free(o->optimum_cfg);
    free(o->layout_text);
    free(o);
}

static void optimizer_free(optimizer *o)
{
    for (int t = 0; t < HDA_MAX_TARGETS; t++) {
        for (int i = 0; i < o->nchoice[t]; i++)
            free(o->choices[t][i].text);
        free(o->choices[t]);
    }
    free(o->header);
}

/* The objective of a set of target etas (targets without a peak count 0). */
static double objective_of(const optimizer *o, const double *eta, const int *has)
{
    const hda_design *d = o->d;
    double v = o->opts->objective == HDA_OBJECTIVE_MIN ? INFINITY : 0;
    for (int t = 0; t < d->ntarget; t++) {
        const double e = has[t] ? eta[t] : 0;
        if (o->opts->objective == HDA_OBJECTIVE_MIN) {
            v = fmin(v, e);
        } else {
            const double w = o->opts->weight[d->target[t].mode];
            v += (w > 0 ? w : 1) * e;
        }
    }
    return d->ntarget ? v : 0;
}

/* ---- Choices ------------------------------------------------------------- */

/* The controller of an active patch's text, to be tuned on each layout:
 * its fixed settings (cutoff, gain, damping) are dropped and tune: true
 * added, keeping the law, the mode and any other key.  Text without a
 * controller line is left as it is. */
static void controller_to_tune(char *text)
{
    char *line = strstr(text, "controller: {");
    if (!line)
        return;
    char *open = strchr(line, '{'), *close = strchr(open, '}');
    if (!close)
        return;
    char fields[600] = "", *rest = strdup(close + 1);
    if (!rest)
        return;
    char body[600];
    snprintf(body, sizeof body, "%.*s", (int)(close - open - 1), open + 1);
    for (char *save = NULL, *f = strtok_r(body, ",", &save); f; f = strtok_r(NULL, ",", &save)) {
        while (*f == ' ')
            f++;
        if (!strncmp(f, "cutoff:", 7) || !strncmp(f, "gain:", 5) || !strncmp(f, "damping:", 8) ||
            !strncmp(f, "tune:", 5))
            continue;
        size_t l = strlen(fields);
        snprintf(fields + l, sizeof fields - l, "%s%s", l ? ", " : "", f);
    }
    sprintf(open, "{%s, tune: true}%s", fields, rest); /* never longer than before */
    free(rest);
}

/* The plugin's keys of candidate patch (what patch_write gives), with the
 * controller to be tuned; NULL when out of memory. */
static char *candidate_text(const hda_method *m, void *mstate, void *patch)
{
    char *text = NULL;
    size_t len = 0;
    FILE *mem = open_memstream(&text, &len);
    if (!mem)
        return NULL;
    int rc = m->patch_write ? m->patch_write(mstate, patch, mem, 4) : HDA_OK;
    if (fclose(mem) || rc) {
        free(text);
        return NULL;
    }
    if (m->flags & HDA_METHOD_ACTIVE)
        controller_to_tune(text);
    return text;
}

static int method_evaluated(const hda_target_result *tr, const hda_method *m)
{
    for (int i = 0; i < tr->nmethod; i++)
        if (tr->best[i].method == m)
            return 1;
    return 0;
}

/* Collects target t's distinct choices from every method's candidates
 * (asking a method the design skipped, under the ordering rule, for its
 * proposals), the rule design's own choice first at its verified span. */
static int collect_choices(optimizer *o, int t)
{
    hda_design *d = o->d;
    const hda_design_target *tg = &d->target[t];
    hda_target_result *tr = &d->result[t];
    hda_rule_ctx ctx = {d->cfg, d->rules, d->bare, d->ntarget, d->target, NULL, NULL, d};
    const int cap = 64;
    choice *ch = calloc((size_t)cap, sizeof *ch);
    if (!ch)
        return hda_error(HDA_ENOMEM, "out of memory for the optimizer's choices");
    o->choices[t] = ch;
    /* The rule design's choice: method k, candidate i. */
    int rule_k = -1, rule_i = -1;
    if (tr->chosen >= 0 && tr->patch >= 0) {
        const hda_method_best *b = &tr->best[tr->chosen];
        for (int k = 0; k < d->nmethods; k++)
            if (d->cand_method[k] == b->method)
                rule_k = k;
        rule_i = b->candidate;
    }
    for (int pass = 0; pass < 2; pass++)
        for (int k = 0; k < d->nmethods; k++) {
            const hda_method *m = d->cand_method[k];
            hda_candidates *list = hda_design_cands(d, t, k);
            if (pass == 1 && list->n == 0 && !method_evaluated(tr, m)) {
                int rc = m->propose(d->cand_state[k], &ctx, tg, list);
                if (rc)
                    return rc;
            }
            for (int i = 0; i < list->n; i++) {
                if ((pass == 0) != (k == rule_k && i == rule_i))
                    continue;
                const hda_candidate *c = &list->c[i];
                char *text = candidate_text(m, d->cand_state[k], c->patch);
                if (!text)
                    return hda_error(HDA_ENOMEM, "out of memory writing a candidate");
                const int active = (m->flags & HDA_METHOD_ACTIVE) != 0;
                const double len = c->span[1] - c->span[0];
                int same = -1;
                for (int j = 0; j < o->nchoice[t] && same < 0; j++)
                    if (ch[j].k == k && !strcmp(ch[j].text, text))
                        same = j;
                if (same >= 0) {
                    /* An active method's candidates differ in span only:
                     * its longest one bounds the length (the transducer). */
                    if (active)
                        ch[same].len_max = fmax(ch[same].len_max, len);
                    free(text);
                    continue;
                }
                if (o->nchoice[t] == cap || !(len > 0)) {
                    free(text);
                    continue;
                }
                choice *e = &ch[o->nchoice[t]++];
                e->k = k;
                e->active = active;
                e->text = text;
                e->span[0] = c->span[0];
                e->span[1] = c->span[1];
                if (pass == 0) { /* the verified layout's span */
                    const hda_patch *pt = &d->layout->patch[tr->patch];
                    e->span[0] = pt->span[0];
                    e->span[1] = pt->span[1];
                }
                /* Lengths: an active patch up to its transducer's, a
                 * passive one up to what the budget pays for (its mass
                 * grows with its length). */
                e->len_max = active ? len : fmin(1.0, 2 * len);
                if (!active && o->budget_kg > 0 && c->mass_kg > 0)
                    e->len_max = fmin(1.0, len * 1.02 * o->budget_kg / c->mass_kg);
            }
        }
    /* An active patch is its transducer, as long as the longest span its
     * method proposed (a transducer spread over a shorter span is a model
     * its plugin warns about); a passive one may shrink to half. */
    for (int j = 0; j < o->nchoice[t]; j++)
        ch[j].len_min = ch[j].active ? ch[j].len_max : 0.5 * ch[j].len_max;
    return HDA_OK;
}

/* ---- Layouts -------------------------------------------------------------- */

/* The spans of combination c at x (unit box: per patch along the beam, the
 * share of the free room left before it and the place of its length in its
 * range); 0 when the lengths alone overrun the beam. */
static int spans_of(const combo *c, const double *x, double (*span)[2])
{
    double len[HDA_MAX_TARGETS], sum = 0;
    for (int i = 0; i < c->n; i++) {
        len[i] = c->lmin[i] + fmin(fmax(x[2 * i + 1], 0), 1) * (c->lmax[i] - c->lmin[i]);
        sum += len[i];
    }
    if (sum > 1)
        return 0;
    double room = 1 - sum, pos = 0;
    for (int i = 0; i < c->n; i++) {
        const double gap = fmin(fmax(x[2 * i], 0), 1) * room;
        room -= gap;
        span[i][0] = pos + gap;
        span[i][1] = fmin(span[i][0] + len[i], 1);
        pos = span[i][1];
    }
    return 1;
}

/* The point of the unit box nearest to the wanted spans (by position in
 * order): lengths clamped to their ranges, overlaps pushed apart. */
static void point_of(combo *c, const double (*want)[2])
{
    double x0[HDA_MAX_TARGETS], len[HDA_MAX_TARGETS], pos = 0, sum = 0;
    for (int i = 0; i < c->n; i++) {
        len[i] = fmin(fmax(want[i][1] - want[i][0], c->lmin[i]), c->lmax[i]);
        x0[i] = fmax(want[i][0], pos);
        pos = x0[i] + len[i];
        sum += len[i];
    }
    for (int i = c->n - 1; i >= 0; i--) { /* back from the free end */
        const double lim = i == c->n - 1 ? 1 : x0[i + 1];
        if (x0[i] + len[i] > lim)
            x0[i] = lim - len[i];
        if (x0[i] < 0)
            x0[i] = 0;
    }
    double room = fmax(1 - sum, 0), end = 0;
    c->nvar = 0;
    for (int i = 0; i < c->n; i++) {
        const double gap = fmax(x0[i] - end, 0);
        c->x0[2 * i] = room > 1e-12 ? fmin(gap / room, 1) : 0;
        room -= fmin(gap, room);
        const int free_len = c->lmax[i] > c->lmin[i] + 1e-9;
        c->x0[2 * i + 1] = free_len ? (len[i] - c->lmin[i]) / (c->lmax[i] - c->lmin[i]) : 0;
        end = x0[i] + len[i];
        c->var[c->nvar++] = 2 * i;
        if (free_len)
            c->var[c->nvar++] = 2 * i + 1;
    }
}

/* The layout text of combination c with the given spans (by position in
 * order): the header, then each served target's patch, highest target
 * first.  Caller frees. */
static char *layout_text(const optimizer *o, const combo *c, const double (*span)[2])
{
    const hda_design *d = o->d;
    char *text = NULL;
    size_t len = 0;
    FILE *mem = open_memstream(&text, &len);
    if (!mem)
        return NULL;
    fputs(o->header, mem);
    fputs(c->n ? "patches:\n" : "patches: []\n", mem);
    for (int t = 0; t < d->ntarget; t++) {
        if (c->pick[t] < 0)
            continue;
        int at = 0;
        while (c->order[at] != t)
            at++;
        const choice *ch = &o->choices[t][c->pick[t]];
        fprintf(mem, "  - method: %s\n    target: %d\n    span: [%.17g, %.17g]\n%s",
                d->cand_method[ch->k]->name, d->target[t].mode, span[at][0], span[at][1], ch->text);
    }
    if (fclose(mem)) {
        free(text);
        return NULL;
    }
    return text;
}

/* The one evaluation of a layout's target loss factors in the search: the
 * layout as a config, its model with every controller tuned (highest target
 * first, by the methods' checks), each passive patch within the budget,
 * each loop's gain margin at least the rulebook's, then every target's
 * damping by hda_layout_targets() as verify measures it.  A layout that
 * breaks a constraint or that the model cannot build (unstable, no
 * convergence) is infeasible, with a value below every feasible one.  With
 * text_out, the layout with its tuned settings is written there.  Returns
 * HDA_OK or a failure that is not the layout's (input, memory, plugin). */
static int evaluate_layout(const optimizer *o, const combo *c, const double *x, evaluation *e,
                           char **text_out)
{
    const hda_design *d = o->d;
    memset(e, 0, sizeof *e);
    e->value = -2;
    double span[HDA_MAX_TARGETS][2];
    if (!spans_of(c, x, span))
        return HDA_OK;
    char *text = layout_text(o, c, (const double(*)[2])span);
    if (!text)
        return hda_error(HDA_ENOMEM, "out of memory for a layout");
    hda_config *cfg = NULL;
    hda_model *m = NULL;
    int rc = hda_config_load_string(text, "optimizer layout", o->datadir, &cfg);
    free(text);
    if (!rc)
        rc = hda_model_from_config(cfg, o->plugins, &m);
    if (!rc)
        rc = hda_model_check_patches(m);
    /* The layout differs from the valid rule layout in its spans alone, so
     * a refusal is of these spans (two acld layers touching on one face,
     * say): infeasible, as a layout the model cannot build is. */
    if (rc == HDA_EINPUT)
        rc = HDA_ENUMERIC;
    int patch_of[HDA_MAX_TARGETS];
    for (int t = 0; t < d->ntarget; t++)
        patch_of[t] = -1;
    double worst_gm = INFINITY;
    int over_budget = 0;
    for (int p = 0; !rc && p < m->npatch; p++) {
        const hda_patch *pt = &m->patch[p];
        for (int t = 0; t < d->ntarget; t++)
            if (d->target[t].mode == pt->target)
                patch_of[t] = p;
        if (pt->method->flags & HDA_METHOD_ACTIVE) {
            if (pt->method->patch_gain_margin)
                worst_gm = fmin(worst_gm, pt->method->patch_gain_margin(pt->method_state, pt->state));
        } else if (o->budget_kg > 0 && pt->mass > 1.02 * o->budget_kg) {
            over_budget = 1;
        }
    }
    hda_layout_target lt[HDA_MAX_TARGETS];
    if (!rc && !over_budget && !(worst_gm < o->min_gm))
        rc = hda_layout_targets(m, d->ntarget, d->target, patch_of, 1, lt);
    if (rc == HDA_ENUMERIC) { /* unstable, not converged: infeasible */
        hda_error_clear();
        e->value = -1;
        rc = HDA_OK;
    } else if (!rc && over_budget) {
        e->value = -1;
    } else if (!rc && worst_gm < o->min_gm) {
        /* Below the margin: the closer, the higher, to lead the search back. */
        e->value = -1 + 0.5 * fmax(worst_gm, 0) / o->min_gm;
    } else if (!rc) {
        for (int t = 0; t < d->ntarget; t++) {
            e->eta[t] = lt[t].eta_worst;
            e->has[t] = lt[t].has;
        }
        e->feasible = 1;
        e->value = objective_of(o, e->eta, e->has);
        if (!isfinite(e->value))
            e->feasible = 0, e->value = -1;
    }
    if (!rc && text_out && e->feasible) {
        FILE *mem;
        size_t len = 0;
        *text_out = NULL;
        hda_design w;
        memset(&w, 0, sizeof w);
        w.cfg = cfg;
        w.layout = m;
        if (!(mem = open_memstream(text_out, &len)))
            rc = hda_error(HDA_ENOMEM, "out of memory for a layout");
        else if ((rc = hda_design_write_layout(&w, mem)), fclose(mem) && !rc)
            rc = hda_error(HDA_ENOMEM, "out of memory for a layout");
    }
    hda_model_free(m);
    hda_config_free(cfg);
    return rc;
}

/* ---- Search ----------------------------------------------------------------- */

static double nlopt_objective(unsigned n, const double *x, double *grad, void *data)
{
    search *s = data;
    (void)grad; /* derivative-free algorithms only */
    if (s->rc || s->used >= s->budget) {
        nlopt_force_stop(s->nl);
        return s->best.value;
    }
    evaluation e;
    double full[2 * HDA_MAX_TARGETS];
    memcpy(full, s->start, sizeof full);
    for (unsigned k = 0; k < n; k++)
        full[s->c->var[k]] = x[k];
    s->used++;
    int rc = evaluate_layout(s->o, s->c, full, &e, NULL);
    if (rc) {
        s->rc = rc;
        snprintf(s->why, sizeof s->why, "%s", hda_errmsg());
        nlopt_force_stop(s->nl);
        return -2;
    }
    if (e.value > s->best.value) {
        s->best = e;
        memcpy(s->best_x, full, sizeof full);
    }
    return e.value;
}

/* One NLopt run (a task of the pool): from s->start, within s->budget
 * evaluations; s->best holds the best point seen, the start included. */
static int run_search(void *data, int i)
{
    search *s = &((search *)data)[i];
    const int n = s->c->nvar;
    s->best.value = -3;
    if (n == 0 || s->budget <= 0)
        return HDA_OK;
    s->nl = nlopt_create((nlopt_algorithm)s->algorithm, (unsigned)n);
    if (!s->nl)
        return hda_error(HDA_ENOMEM, "out of memory for NLopt");
    double lo[2 * HDA_MAX_TARGETS], hi[2 * HDA_MAX_TARGETS], x[2 * HDA_MAX_TARGETS];
    for (int k = 0; k < n; k++) {
        lo[k] = 0;
        hi[k] = 1;
        x[k] = fmin(fmax(s->start[s->c->var[k]], 0), 1);
    }
    nlopt_set_lower_bounds(s->nl, lo);
    nlopt_set_upper_bounds(s->nl, hi);
    nlopt_set_max_objective(s->nl, nlopt_objective, s);
    nlopt_set_maxeval(s->nl, s->budget);
    /* Loss factors are printed to 4 digits: finer steps buy nothing. */
    nlopt_set_xtol_abs1(s->nl, 1e-4);
    if (s->algorithm == NLOPT_LN_BOBYQA)
        nlopt_set_initial_step1(s->nl, 0.1);
    double f;
    nlopt_result r = nlopt_optimize(s->nl, x, &f);
    nlopt_destroy(s->nl);
    s->nl = NULL;
    if (s->rc)
        return hda_error(s->rc, "%s", s->why);
    if (r == NLOPT_OUT_OF_MEMORY)
        return hda_error(HDA_ENOMEM, "NLopt ran out of memory");
    /* Other NLopt failures (a round-off stop) leave the best point seen. */
    return HDA_OK;
}

/* Screening: each combination at its start point (a task of the pool). */
typedef struct screen {
    const optimizer *o;
    const combo *c;
    evaluation *e;
} screen;

static int run_screen(void *data, int i)
{
    const screen *s = data;
    return evaluate_layout(s->o, &s->c[i], s->c[i].x0, &s->e[i], NULL);
}

/* Fills combination c's order, length ranges and start point from its picks. */
static void combo_setup(const optimizer *o, combo *c)
{
    const hda_design *d = o->d;
    double centre[HDA_MAX_TARGETS];
    c->n = 0;
    for (int t = 0; t < d->ntarget; t++)
        if (c->pick[t] >= 0) {
            const choice *ch = &o->choices[t][c->pick[t]];
            centre[c->n] = 0.5 * (ch->span[0] + ch->span[1]);
            c->order[c->n++] = t;
        }
    for (int a = 1; a < c->n; a++) /* along the beam by the start spans' centres */
        for (int b = a; b > 0 && centre[b] < centre[b - 1]; b--) {
            double cc = centre[b];
            int tt = c->order[b];
            centre[b] = centre[b - 1];
            c->order[b] = c->order[b - 1];
            centre[b - 1] = cc;
            c->order[b - 1] = tt;
        }
    double want[HDA_MAX_TARGETS][2];
    for (int i = 0; i < c->n; i++) {
        const int t = c->order[i];
        const choice *ch = &o->choices[t][c->pick[t]];
        c->lmin[i] = ch->len_min;
        c->lmax[i] = ch->len_max;
        want[i][0] = ch->span[0];
        want[i][1] = ch->span[1];
    }
    point_of(c, (const double(*)[2])want);
}

/* Whether target t may take choice i below targets of which one is active
 * (active_above): not a passive one under the ordering rule. */
static int allowed(const optimizer *o, int t, int i, int active_above)
{
    return !(o->opts->ordering_rule && active_above && !o->choices[t][i].active);
}

/* The number of combinations from target t down, below active_above;
 * saturates (a double: the product of the choices overflows any integer). */
static double count_combos(const optimizer *o, int t, int active_above)
{
    if (t == o->d->ntarget)
        return 1;
    if (o->nchoice[t] == 0)
        return count_combos(o, t + 1, active_above);
    double n = 0;
    for (int i = 0; i < o->nchoice[t]; i++)
        if (allowed(o, t, i, active_above))
            n += count_combos(o, t + 1, active_above | o->choices[t][i].active);
    return n;
}

/* Appends to list, up to cap, the combinations that change exactly `left`
 * of targets t and below from the first choice (the rule design's), in
 * index order.  A branch that cannot spend its changes, or that breaks the
 * ordering rule, is cut where it starts, so the work is bounded by the
 * combinations made, not by the product of the choices. */
static void gen_combos(const optimizer *o, int t, int left, int active_above, int *pick,
                       combo *list, int cap, int *n)
{
    const hda_design *d = o->d;
    if (*n >= cap)
        return;
    int room = 0;
    for (int u = t; u < d->ntarget; u++)
        room += o->nchoice[u] > 1;
    if (room < left)
        return;
    if (t == d->ntarget) {
        combo *c = &list[(*n)++];
        memcpy(c->pick, pick, sizeof c->pick);
        combo_setup(o, c);
        return;
    }
    if (o->nchoice[t] == 0) {
        pick[t] = -1;
        gen_combos(o, t + 1, left, active_above, pick, list, cap, n);
        return;
    }
    for (int i = 0; i < o->nchoice[t] && (i == 0 || left > 0) && *n < cap; i++) {
        if (!allowed(o, t, i, active_above))
            continue;
        pick[t] = i;
        gen_combos(o, t + 1, left - (i > 0), active_above | o->choices[t][i].active, pick, list,
                   cap, n);
    }
}

/* Every combination of the targets' choices (the ordering rule's when
 * kept), the rule design's first; at most cap, nearest the rule design
 * (fewest targets changed) first; *total counts them all (at most 10^9).
 * Caller frees *out. */
static int enumerate_combos(const optimizer *o, int cap, combo **out, int *n, int *total)
{
    *out = NULL;
    *n = 0;
    const double all = count_combos(o, 0, 0);
    *total = all < 1e9 ? (int)all : 1000000000;
    combo *list = calloc((size_t)cap, sizeof *list);
    if (!list)
        return hda_error(HDA_ENOMEM, "out of memory for the optimizer's combinations");
    int pick[HDA_MAX_TARGETS];
    for (int changes = 0; changes <= o->d->ntarget && *n < cap; changes++)
        gen_combos(o, 0, changes, 0, pick, list, cap, n);
    *out = list;
    return HDA_OK;
}

/* ---- The run ------------------------------------------------------------------ */

/* Replaces the first (comment) line of layout *text, which names the
 * writer, by one naming hda optimize and its input. */
static int retitle(char **text, const hda_config *cfg)
{
    const char *nl = strchr(*text, '\n');
    char *out = NULL;
    if (!nl || asprintf(&out, "# Layout written by hda optimize from %s; check it with hda "
                        "verify.%s", hda_doc_file(cfg->doc), nl) < 0)
        return hda_error(HDA_ENOMEM, "out of memory for the layout");
    free(*text);
    *text = out;
    return HDA_OK;
}

/* Reads a layout text back and verifies it as hda verify does. */
static int verify_text(const optimizer *o, const char *text, hda_config **cfg, hda_design **v)
{
    char name[1100];
    snprintf(name, sizeof name, "%s (optimum layout, as -o writes it)", hda_doc_file(o->cfg->doc));
    *cfg = NULL;
    *v = NULL;
    int rc = hda_config_load_string(text, name, o->datadir, cfg);
    if (!rc)
        rc = hda_verify_run(*cfg, o->plugins, o->datadir, v);
    if (rc) {
        hda_config_free(*cfg);
        *cfg = NULL;
        rc = hda_error(HDA_ENUMERIC, "internal error: the optimum's layout does not verify: %s",
                       hda_errmsg());
    }
    return rc;
}

/* Each target's eta on verified design v (its worst over a temperature
 * range), by mode, into eta/has in d's order: the same measure as the
 * search's (hda_layout_targets), on the verification's model. */
static int etas_of(const hda_design *d, const hda_design *v, double *eta, int *has)
{
    hda_layout_target lt[HDA_MAX_TARGETS];
    int patch_of[HDA_MAX_TARGETS];
    for (int u = 0; u < v->ntarget; u++)
        patch_of[u] = v->result[u].patch;
    int rc = hda_layout_targets(v->layout, v->ntarget, v->target, patch_of, 1, lt);
    for (int t = 0; t < d->ntarget; t++) {
        eta[t] = 0;
        has[t] = 0;
        for (int u = 0; !rc && u < v->ntarget; u++)
            if (v->target[u].mode == d->target[t].mode && lt[u].has) {
                eta[t] = lt[u].eta_worst;
                has[t] = 1;
            }
    }
    return rc;
}

/* Whether verified design v fails a rule the optimum must keep: the budget,
 * no overlap on a face, loop stability and margin, the hardware's limits.
 * The other rules are the rules of thumb whose price the optimum measures. */
static int breaks_constraint(const hda_design *v)
{
    static const char *const kept[] = {"mass-budget", "no-overlap", "loop-stability",
                                       "hardware-limits", NULL};
    for (int i = 0; i < v->noutcome; i++)
        for (const char *const *k = kept; *k; k++)
            if (v->outcome[i].status == HDA_RULE_FAIL && !strcmp(v->outcome[i].rule->kind, *k))
                return 1;
    return 0;
}

static int by_value_desc(const evaluation *e, int a, int b)
{
    return e[a].value > e[b].value || (e[a].value == e[b].value && a < b);
}

/* The search proper, on the rule design o->d: screening, then DIRECT-L and
 * BOBYQA on the kept combinations; the best layout text into *best_text. */
static int search_all(optimizer *o, hda_optimum *res, char **best_text, double *best_value)
{
    const int jobs = o->jobs, budget = o->opts->evaluations;
    *best_text = NULL;
    *best_value = -INFINITY;
    /* A third of the budget at most for screening the discrete choices. */
    const int cap = budget / 3 > 1 ? budget / 3 : 1;
    combo *c;
    int nc, total;
    int rc = enumerate_combos(o, cap, &c, &nc, &total);
    if (rc)
        return rc;
    res->choices = total;
    res->screened = nc;
    evaluation *ev = calloc((size_t)(nc ? nc : 1), sizeof *ev);
    int *rank = calloc((size_t)(nc ? nc : 1), sizeof *rank);
    if (!ev || !rank) {
        free(ev);
        free(rank);
        free(c);
        return hda_error(HDA_ENOMEM, "out of memory screening");
    }
    /* Progress between the pool's calls (tasks may not report): the
     * screening, the searches, the polish, the optimum's evaluation. */
    const int steps = 4;
    hda_progress("optimize", 0, steps);
    screen sc = {o, c, ev};
    rc = hda_parallel_for(nc, jobs, run_screen, &sc);
    res->evaluations += nc;
    for (int i = 0; i < nc; i++)
        rank[i] = i;
    for (int a = 1; a < nc; a++) /* stable: ties keep the rule design's first */
        for (int b = a; b > 0 && by_value_desc(ev, rank[b], rank[b - 1]); b--) {
            int r = rank[b];
            rank[b] = rank[b - 1];
            rank[b - 1] = r;
        }
    /* The rule design's combination is always searched, then the best others. */
    int keep = o->opts->keep < nc ? o->opts->keep : nc;
    keep = keep < HDA_OPTIMIZE_MAX_KEEP ? keep : HDA_OPTIMIZE_MAX_KEEP;
    int kept[HDA_OPTIMIZE_MAX_KEEP + 1], nk = 0;
    if (nc > 0)
        kept[nk++] = 0;
    for (int i = 0; i < nc && nk < keep; i++)
        if (rank[i] != 0 && ev[rank[i]].feasible)
            kept[nk++] = rank[i];
    res->searched = nk;
    /* What is left: a global search and a local one from the start for
     * each kept combination, then a local one from the global's best. */
    const int left = budget - nc > 3 * nk ? budget - nc : 3 * nk;
    const int per = nk ? left / nk : 0;
    search *s = calloc((size_t)(2 * nk + 1), sizeof *s);
    if (!rc && !s)
        rc = hda_error(HDA_ENOMEM, "out of memory for the searches");
    for (int j = 0; !rc && j < nk; j++) {
        const combo *cc = &c[kept[j]];
        search *g = &s[2 * j], *l = &s[2 * j + 1];
        g->o = l->o = o;
        g->c = l->c = cc;
        g->algorithm = NLOPT_GN_DIRECT_L;
        g->budget = per / 2;
        l->algorithm = NLOPT_LN_BOBYQA;
        l->budget = per / 4; /* the global search's half runs beside it */
        memcpy(g->start, cc->x0, sizeof g->start);
        memcpy(l->start, cc->x0, sizeof l->start);
    }
    hda_progress("optimize", 1, steps);
    if (!rc)
        rc = hda_parallel_for(2 * nk, jobs, run_search, s);
    /* The polish of each global search's best, at once for all. */
    search *p = calloc((size_t)(nk ? nk : 1), sizeof *p);
    if (!rc && !p)
        rc = hda_error(HDA_ENOMEM, "out of memory for the searches");
    for (int j = 0; !rc && j < nk; j++) {
        p[j].o = o;
        p[j].c = s[2 * j].c;
        p[j].algorithm = NLOPT_LN_BOBYQA;
        p[j].budget = per - s[2 * j].used - s[2 * j + 1].used;
        memcpy(p[j].start, s[2 * j].best.value > -3 ? s[2 * j].best_x : s[2 * j].c->x0,
               sizeof p[j].start);
    }
    hda_progress("optimize", 2, steps);
    if (!rc)
        rc = hda_parallel_for(nk, jobs, run_search, p);
    hda_progress("optimize", 3, steps);
    /* The best of everything, in a fixed order: screening, then the searches. */
    const combo *best_c = NULL;
    const double *best_x = NULL;
    for (int i = 0; !rc && i < nc; i++)
        if (ev[i].feasible && ev[i].value > *best_value) {
            *best_value = ev[i].value;
            best_c = &c[i];
            best_x = c[i].x0;
        }
    for (int j = 0; !rc && j < 3 * nk; j++) {
        const search *q = j < 2 * nk ? &s[j] : &p[j - 2 * nk];
        res->evaluations += q->used;
        if (q->best.feasible && q->best.value > *best_value) {
            *best_value = q->best.value;
            best_c = q->c;
            best_x = q->best_x;
        }
    }
    if (!rc && best_c) {
        evaluation e;
        rc = evaluate_layout(o, best_c, best_x, &e, best_text);
        if (!rc && !e.feasible) /* the same layout built twice differs: a defect */
            rc = hda_error(HDA_ENUMERIC, "internal error: the optimum's layout is infeasible on a "
                           "second evaluation");
    }
    hda_progress("optimize", steps, steps);
    free(p);
    free(s);
    free(ev);
    free(rank);
    free(c);
    return rc;
}

int hda_optimize_run(const hda_config *cfg, const hda_plugins *plugins, const char *datadir,
                     const hda_optimize_opts *opts, hda_optimum **out)
{
    *out = NULL;
    hda_optimize_opts op = opts ? *opts : hda_optimize_defaults();
    if (op.evaluations < 10)
        return hda_error(HDA_EINPUT, "the optimizer needs at least 10 evaluations, got %d",
                         op.evaluations);
    if (op.keep < 1 || op.keep > HDA_OPTIMIZE_MAX_KEEP)
        return hda_error(HDA_EINPUT, "the optimizer searches 1 to %d choices, got %d",
                         HDA_OPTIMIZE_MAX_KEEP, op.keep);
    op.jobs = hda_parallel_jobs(op.jobs);
    hda_optimum *res = calloc(1, sizeof *res);
    if (!res)
        return hda_error(HDA_ENOMEM, "out of memory for the optimum");
    /* The same bits for every jobs, as design holds them. */
    hda_blas_serial_begin();
    int rc = hda_design_run_jobs(cfg, plugins, datadir, op.jobs, &res->rules);
    optimizer o;
    memset(&o, 0, sizeof o);
    o.cfg = cfg;
    o.plugins = plugins;
    o.datadir = datadir;
    o.opts = &op;
    o.d = res->rules;
    if (!rc) {
        o.min_gm = hda_design_min_gain_margin(o.d);
        o.budget_kg = o.d->budget_kg;
        /* The header: the rule layout's text up to its patches. */
        const char *text = o.d->layout_text, *at = text ? strstr(text, "\npatches:") : NULL;
        if (!at)
            rc = hda_error(HDA_ENUMERIC, "internal error: the rule layout has no patches: key");
        else if (!(o.header = strndup(text, (size_t)(at - text) + 1)))
            rc = hda_error(HDA_ENOMEM, "out of memory for the layout");
    }
    for (int t = 0; !rc && t < o.d->ntarget; t++)
        rc = collect_choices(&o, t);
    /* Layouts are built on several threads only when every method's patch
     * slots allow it (HDA_METHOD_CONCURRENT), as design's candidates are. */
    o.jobs = op.jobs;
    for (int k = 0; !rc && k < o.d->nmethods; k++)
        if (!(o.d->cand_method[k]->flags & HDA_METHOD_CONCURRENT))
            o.jobs = 1;
    res->ntarget = rc ? 0 : o.d->ntarget;
    double eta_r[HDA_MAX_TARGETS], eta_o[HDA_MAX_TARGETS];
    int has_r[HDA_MAX_TARGETS], has_o[HDA_MAX_TARGETS];
    if (!rc)
        rc = etas_of(o.d, o.d->verified ? o.d->verified : o.d, eta_r, has_r);
    if (!rc)
        res->objective_rules = objective_of(&o, eta_r, has_r);
    char *best = NULL;
    double best_value;
    /* The search's layouts are trials: what their models warn of (a
     * transducer longer than its span, say) would be said hundreds of
     * times; the optimum's verification below says it once. */
    const int verbosity = hda_verbosity();
    if (verbosity <= 0)
        hda_set_verbosity(-1);
    if (!rc)
        rc = search_all(&o, res, &best, &best_value);
    hda_set_verbosity(verbosity);
    /* The optimum verified from its text; never worse than the rules. */
    if (!rc && best && best_value > res->objective_rules && (rc = retitle(&best, cfg)))
        free(best), best = NULL;
    if (!rc && best && best_value > res->objective_rules) {
        rc = verify_text(&o, best, &res->optimum_cfg, &res->optimum);
        if (!rc)
            rc = etas_of(o.d, res->optimum, eta_o, has_o);
        if (!rc) {
            res->objective_optimum = objective_of(&o, eta_o, has_o);
            res->layout_text = best;
            best = NULL;
            if (!(res->objective_optimum > res->objective_rules) ||
                breaks_constraint(res->optimum)) {
                hda_design_free(res->optimum);
                hda_config_free(res->optimum_cfg);
                free(res->layout_text);
                res->optimum = NULL;
                res->optimum_cfg = NULL;
                res->layout_text = NULL;
            }
        }
    }
    free(best);
    if (!rc && !res->optimum) {
        res->from_rules = 1;
        res->optimum = res->rules;
        res->objective_optimum = res->objective_rules;
        memcpy(eta_o, eta_r, sizeof eta_o);
        memcpy(has_o, has_r, sizeof has_o);
        res->layout_text = strdup(o.d->layout_text);
        if (!res->layout_text)
            rc = hda_error(HDA_ENOMEM, "out of memory for the layout");
    }
    for (int t = 0; !rc && t < res->ntarget; t++) {
        hda_optimum_target *ot = &res->target[t];
        ot->mode = o.d->target[t].mode;
        ot->has_rules = has_r[t];
        ot->has_optimum = has_o[t];
        ot->eta_rules = eta_r[t];
        ot->eta_optimum = eta_o[t];
        ot->gap_percent = eta_o[t] > 0 && eta_r[t] > 0 ? 100 * (eta_o[t] - eta_r[t]) / eta_o[t] : 0;
    }
    optimizer_free(&o);
    hda_blas_serial_end();
    if (rc) {
        hda_optimum_free(res);
        return rc;
    }
    *out = res;
    return HDA_OK;
}
