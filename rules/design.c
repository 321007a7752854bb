/* The paper's flowchart (§5.1, Fig. 24) end to end: targets from the highest
 * mode down, each method's rule-bounded candidates evaluated on the FE model,
 * the choice with the ordering rule, then combination, overlap resolution,
 * re-tuning from high to low, final verification and the rulebook's verdict.
 * Also the verification of a given layout and rules-only advice. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "engine.h"

static int is_active(const hda_method *m) { return m && (m->flags & HDA_METHOD_ACTIVE); }

hda_candidates *hda_design_cands(const hda_design *d, int t, int k)
{
    return &d->cand[(size_t)t * d->nmethods + k];
}

void hda_design_free(hda_design *d)
{
    if (!d)
        return;
    if (d->verified) /* d->layout is the verification's */
        hda_design_free(d->verified);
    else
        hda_model_free(d->layout);
    hda_config_free(d->layout_cfg);
    free(d->layout_text);
    hda_model_free(d->bare);
    for (int t = 0; d->cand && t < d->ntarget; t++)
        for (int k = 0; k < d->nmethods; k++) {
            hda_candidates *c = hda_design_cands(d, t, k);
            for (int i = 0; i < c->n; i++)
                if (c->c[i].patch && d->cand_method[k]->patch_free)
                    d->cand_method[k]->patch_free(d->cand_state[k], c->c[i].patch);
            free(c->c);
        }
    for (int t = 0; t < HDA_MAX_TARGETS; t++) {
        free(d->result[t].best);
        free(d->result[t].lobe);
    }
    free(d->cand);
    free(d->cand_method);
    free(d->cand_state);
    free(d->patch_target);
    hda_rulebook_free(d->rules);
    free(d->outcome);
    free(d);
}

/* The highest-ranked peak of a mode, by both definitions. */
static int target_peaks(const hda_model *bare, const double *phi, double f, double energy,
                        hda_design_target *t, hda_target_result *tr)
{
    hda_lobe *lobes = NULL, *elobes = NULL;
    int n, ne;
    int rc = hda_mode_lobes(bare, f, phi, HDA_PEAK_LOBE, energy, &lobes, &n);
    if (!rc)
        rc = hda_mode_lobes(bare, f, phi, HDA_PEAK_ENERGY, energy, &elobes, &ne);
    t->has_peak = 0;
    for (int k = 0; !rc && k < n && k < ne; k++)
        if (lobes[k].rank == 1) {
            t->has_peak = 1;
            t->lobe[0] = lobes[k].x0;
            t->lobe[1] = lobes[k].x1;
            t->energy_span[0] = elobes[k].peak[0];
            t->energy_span[1] = elobes[k].peak[1];
            t->peak_max = lobes[k].x_max;
        }
    /* Every lobe, peaks by rank and then the boundary lobes, for fitting a
     * patch beside earlier ones. */
    tr->nlobe = 0;
    free(tr->lobe);
    tr->lobe = rc ? NULL : malloc((size_t)(n > 0 ? n : 1) * sizeof *tr->lobe);
    if (!rc && !tr->lobe)
        rc = hda_error(HDA_ENOMEM, "out of memory for a mode's lobes");
    for (int rank = 1; !rc && rank <= n; rank++)
        for (int k = 0; k < n; k++)
            if (lobes[k].rank == rank)
                tr->lobe[tr->nlobe++] = (hda_target_lobe){lobes[k].x0, lobes[k].x1,
                                                          lobes[k].x_max, rank};
    for (int k = 0; !rc && k < n; k++)
        if (lobes[k].rank == 0)
            tr->lobe[tr->nlobe++] = (hda_target_lobe){lobes[k].x0, lobes[k].x1, lobes[k].x_max, 0};
    if (!rc && !t->has_peak && n > 0) {
        /* No interior peak (a cantilever's first mode): the boundary lobe. */
        t->lobe[0] = lobes[0].x0;
        t->lobe[1] = lobes[0].x1;
        t->energy_span[0] = elobes[0].peak[0];
        t->energy_span[1] = elobes[0].peak[1];
        t->peak_max = lobes[0].x_max;
    }
    free(lobes);
    free(elobes);
    return rc;
}

/* The node of design.targets[k] (the sequence's k-th entry, or the scalar). */
static hda_node target_node(const hda_config *cfg, int k)
{
    hda_node seq = hda_node_get(cfg->design.node, "targets");
    return hda_node_kind_of(seq) == HDA_NODE_SEQ ? hda_node_at(seq, k) : seq;
}

void hda_target_band(const hda_modes *md, int r, double band[2])
{
    hda_mode_band(r > 1 ? md->freq_hz[hda_modes_bending(md, r - 1)] : 0,
                  md->freq_hz[hda_modes_bending(md, r)], md->freq_hz[hda_modes_bending(md, r + 1)],
                  band);
}

/* Common start of design, verify and recommend: the rulebook, the bare beam,
 * its modes and the targets from the highest down, the methods and budget. */
static int design_begin(const hda_config *cfg, const hda_plugins *plugins, const char *datadir,
                        int kind, hda_design **out)
{
    *out = NULL;
    hda_design *d = calloc(1, sizeof *d);
    if (!d)
        return hda_error(HDA_ENOMEM, "out of memory for the design");
    d->cfg = cfg;
    d->kind = kind;
    int rc = hda_rulebook_load(cfg->design.rulebook, datadir, &d->rules);
    if (!rc)
        rc = hda_model_bare(cfg, &d->bare);
    int modes[HDA_MAX_TARGETS];
    hda_node where[HDA_MAX_TARGETS]; /* the config node that asked for each target */
    int nt = cfg->design.ntarget;
    memcpy(modes, cfg->design.target, (size_t)nt * sizeof *modes);
    for (int k = 0; k < nt; k++)
        where[k] = target_node(cfg, k);
    /* verify: the patches' own targets, when they say */
    if (!rc && kind == 1) {
        for (int p = 0; p < cfg->npatch; p++) {
            int m = cfg->patch[p].target, seen = 0;
            for (int k = 0; k < nt; k++)
                seen |= modes[k] == m;
            if (m > 0 && !seen && nt < HDA_MAX_TARGETS) {
                where[nt] = hda_node_get(cfg->patch[p].node, "target");
                modes[nt++] = m;
            }
        }
    }
    if (!rc && nt == 0)
        rc = hda_error(HDA_EINPUT, "%s: no targets (design.targets)", hda_doc_file(cfg->doc));
    /* A target is one of the modes the analysis reports. */
    for (int k = 0; !rc && k < nt; k++)
        if (modes[k] > cfg->analysis.modes)
            rc = hda_node_error(where[k], "mode %d is beyond the %d bending modes of "
                                "analysis.modes; raise analysis.modes or drop the target",
                                modes[k], cfg->analysis.modes);
    /* Highest first, keeping each target's node with it. */
    for (int a = 1; a < nt; a++)
        for (int b = a; b > 0 && modes[b] > modes[b - 1]; b--) {
            int m = modes[b];
            hda_node n = where[b];
            modes[b] = modes[b - 1];
            where[b] = where[b - 1];
            modes[b - 1] = m;
            where[b - 1] = n;
        }
    hda_modes *md = NULL;
    if (!rc)
        rc = hda_modes_solve(d->bare, 100.0, modes[0] + 1, &md);
    for (int t = 0; !rc && t < nt; t++) {
        hda_design_target *tg = &d->target[t];
        hda_target_result *tr = &d->result[t];
        const int r = modes[t];
        const int i = hda_modes_bending(md, r);
        tg->mode = r;
        tg->f_hz = md->freq_hz[i];
        if (tg->f_hz < cfg->analysis.band[0] || tg->f_hz > cfg->analysis.band[1]) {
            rc = hda_node_error(where[t], "mode %d of the bare beam is at %.4g Hz, outside "
                                "analysis.band %.4g-%.4g Hz; widen the band or drop the target",
                                r, tg->f_hz, cfg->analysis.band[0], cfg->analysis.band[1]);
            break;
        }
        hda_target_band(md, r, tg->band);
        tg->amplitude = cfg->design.amplitude[r];
        const double *phi = md->phi + (size_t)i * d->bare->ndof;
        rc = target_peaks(d->bare, phi, tg->f_hz, cfg->analysis.peak_energy, tg, tr);
        if (!rc)
            rc = hda_loss_mse(d->bare, tg->f_hz, phi, &tr->eta_bare, NULL);
        tr->mode = r;
        tr->f_bare = tg->f_hz;
        tr->chosen = -1;
        tr->patch = -1;
    }
    d->ntarget = nt;
    hda_modes_free(md);
    /* Methods: those named under design.methods, else every plugin that can
     * propose; each parses its own design block. */
    hda_node methods = cfg->design.methods;
    for (int i = 0; !rc && plugins && i < plugins->n; i++) {
        const hda_method *m = plugins->plugin[i].method;
        hda_node own = hda_node_get(methods, m->name);
        if (hda_node_present(methods) && !hda_node_present(own))
            continue;
        if (!m->propose)
            continue;
        if (m->design_parse && (rc = m->design_parse(plugins->plugin[i].state, cfg, own)))
            break;
        const hda_method **cm = realloc(d->cand_method, (size_t)(d->nmethods + 1) * sizeof *cm);
        if (cm)
            d->cand_method = cm;
        void **cs = cm ? realloc(d->cand_state, (size_t)(d->nmethods + 1) * sizeof *cs) : NULL;
        if (cs)
            d->cand_state = cs;
        if (!cs) {
            rc = hda_error(HDA_ENOMEM, "out of memory listing the design's methods");
            break;
        }
        d->cand_method[d->nmethods] = m;
        d->cand_state[d->nmethods] = plugins->plugin[i].state;
        d->nmethods++;
    }
    /* A candidate list per target and method, and a best per method. */
    if (!rc && d->nmethods > 0) {
        d->cand = calloc((size_t)nt * d->nmethods, sizeof *d->cand);
        for (int t = 0; d->cand && t < nt; t++)
            if (!(d->result[t].best = calloc((size_t)d->nmethods, sizeof *d->result[t].best)))
                break;
        if (!d->cand || (nt > 0 && !d->result[nt - 1].best))
            rc = hda_error(HDA_ENOMEM, "out of memory for the candidates");
    }
    for (int i = 0; !rc && hda_node_present(methods) && i < hda_node_len(methods); i++) {
        hda_node v;
        const char *name = hda_node_key_at(methods, i, &v);
        if (!hda_plugins_find(plugins, name))
            rc = hda_plugins_missing(plugins, name, v);
    }
    /* The budget: the active method's transducer (§3.3) or a mass. */
    if (!rc) {
        d->budget_kg = cfg->design.budget_kg;
        for (int k = 0; cfg->design.budget_transducer && k < d->nmethods; k++)
            if (d->cand_method[k]->budget_mass && !(d->budget_kg > 0))
                d->budget_kg = d->cand_method[k]->budget_mass(d->cand_state[k], cfg);
        if (cfg->design.budget_transducer && !(d->budget_kg > 0))
            hda_warn("design.budget is 'transducer' but no method names a transducer mass: "
                     "patches have no mass budget");
        for (int t = 0; t < nt; t++)
            d->target[t].budget_kg = d->budget_kg;
    }
    if (rc) {
        hda_design_free(d);
        return rc;
    }
    *out = d;
    return HDA_OK;
}

static hda_rule_ctx ctx_of(const hda_design *d)
{
    return (hda_rule_ctx){d->cfg, d->rules, d->bare, d->ntarget, d->target, d->layout,
                          d->patch_target, d};
}

/* A model of the bare beam with the given (borrowed) patches; each patch's
 * check runs (stability, tuning, saturation). */
static int build_layout(const hda_config *cfg, int n, const hda_method *const *method,
                        void *const *mstate, void *const *patch, const double (*span)[2],
                        const int *target, hda_model **out)
{
    *out = NULL;
    hda_model *m = NULL;
    hda_beam bm = hda_beam_of_config(cfg);
    int rc = hda_model_new(&bm, cfg->analysis.temperature, &m);
    for (int i = 0; !rc && i < n; i++) {
        unsigned fields = method[i]->patch_fields ? method[i]->patch_fields(mstate[i], patch[i]) : 0;
        rc = hda_model_add_patch(m, method[i], mstate[i], patch[i], span[i], fields);
        if (!rc) {
            m->patch[m->npatch - 1].borrowed = 1;
            m->patch[m->npatch - 1].target = target[i];
            rc = hda_model_patch_dofs_of_method(m);
        }
    }
    if (m)
        m->cfg = cfg;
    if (!rc)
        rc = hda_model_mesh(m, cfg->mesh.elements);
    if (!rc)
        rc = hda_model_assemble(m);
    for (int i = 0; !rc && i < n; i++) {
        hda_patch *pt = &m->patch[i];
        if (pt->method->patch_check)
            rc = pt->method->patch_check(pt->method_state, pt, m);
    }
    if (rc) {
        hda_model_free(m);
        return rc;
    }
    *out = m;
    return HDA_OK;
}

/* The loss factor a candidate without a figure of merit of its own is
 * ranked by: the half-power eta of the target's peak or, over a temperature
 * range (analysis.temperature: [low, high]), its worst over the range, so
 * that design maximises the worst case; into hp->eta. */
static int ranked_eta(const hda_config *cfg, hda_model *m, const hda_design_target *tg,
                      hda_half_power *hp)
{
    double t[HDA_MAX_TEMPERATURES];
    const int n = hda_config_temperatures(cfg, t, HDA_MAX_TEMPERATURES);
    if (n < 2)
        return hda_response_half_power(m, tg->band[0], tg->band[1], hp);
    /* The range's points alone: the middle one is among them when n is
     * odd, and a temperature without a peak counts as no damping. */
    hda_half_power at_t[HDA_MAX_TEMPERATURES];
    unsigned char ok[HDA_MAX_TEMPERATURES];
    int rc = hda_response_over_temperature(m, n, t, tg->band[0], tg->band[1], at_t, ok);
    if (rc)
        return rc;
    int worst;
    hp->eta = hda_worst_over_temperature(n, at_t, ok, &worst);
    hp->f_peak = ok[worst] ? at_t[worst].f_peak : 0;
    return HDA_OK;
}

int hda_design_over_temperature(hda_design *d, int t, double *temps, hda_half_power *hp,
                                unsigned char *ok)
{
    const int n = hda_config_temperatures(d->cfg, temps, HDA_MAX_TEMPERATURES);
    const hda_target_result *tr = &d->result[t];
    if (n < 2 || tr->patch < 0 || !tr->has_hybrid)
        return 0;
    const hda_design_target *tg = &d->target[t];
    int rc = hda_response_over_temperature(d->layout, n, temps, tg->band[0], tg->band[1], hp, ok);
    return rc ? -rc : n;
}

int hda_design_temps_of(hda_design *d, hda_design_temps *dt)
{
    for (int t = 0; t < d->ntarget; t++) {
        dt->n[t] = hda_design_over_temperature(d, t, dt->t, dt->hp[t], dt->ok[t]);
        if (dt->n[t] < 0)
            return -dt->n[t];
    }
    return HDA_OK;
}

/* Target t's figure of merit on model m: the figure_of_merit of the method
 * of patch p (its index in m, -1 for none) when it has one, else the
 * half-power eta of the target's peak; into hp->eta, with the response's
 * peak in the band in hp->f_peak either way. */
static int target_merit(const hda_model *m, int p, const hda_design_target *t,
                        hda_half_power *hp)
{
    const hda_method *meth = p >= 0 ? m->patch[p].method : NULL;
    if (!meth || !meth->figure_of_merit)
        return hda_response_half_power(m, t->band[0], t->band[1], hp);
    int rc = hda_response_peak(m, t->band[0], t->band[1], hp);
    if (rc == HDA_ENUMERIC) { /* the largest value at an edge: reported as it is */
        hda_error_clear();
        rc = HDA_OK;
    }
    hp->f1 = hp->f2 = 0;
    return rc ? rc : meth->figure_of_merit(m->patch[p].method_state, &m->patch[p], m, t, &hp->eta);
}

/* A number from the rulebook's first rule of a kind, or dflt without one:
 * the engine keeps its guarantees under a rulebook that omits the rule. */
static double kind_param(const hda_design *d, const char *kind, const char *key, double dflt)
{
    const hda_rule *r = hda_rulebook_kind(d->rules, kind);
    return r ? hda_rule_number(r, key, dflt) : dflt;
}

double hda_design_min_gain_margin(const hda_design *d)
{
    return kind_param(d, "loop-stability", "min_gain_margin", 2.0);
}

double hda_design_min_damping_ratio(const hda_design *d)
{
    return kind_param(d, "adds-damping", "min_ratio", 1.5);
}

/* The spans taken by the patches chosen for targets before t. */
static int taken_spans(const hda_design *d, int t, double (*taken)[2], int *mode)
{
    int n = 0;
    for (int u = 0; u < t; u++) {
        const hda_target_result *tr = &d->result[u];
        if (tr->chosen < 0)
            continue;
        taken[n][0] = tr->best[tr->chosen].span[0];
        taken[n][1] = tr->best[tr->chosen].span[1];
        mode[n++] = tr->mode;
    }
    return n;
}

static int spans_overlap(const double a[2], const double b[2])
{
    return a[0] < b[1] - 1e-9 && b[0] < a[1] - 1e-9;
}

/* The free position of a span of length len inside region [r0, r1] whose
 * centre is nearest c, avoiding the taken spans; 0 when none fits. */
static int fit_in(double r0, double r1, double len, double c, const double (*taken)[2], int n,
                  double out[2])
{
    /* Free gaps of the region: between consecutive taken ends. */
    double edge[2 * HDA_MAX_TARGETS + 2];
    int ne = 0;
    edge[ne++] = r0;
    for (int i = 0; i < n; i++) {
        edge[ne++] = taken[i][0];
        edge[ne++] = taken[i][1];
    }
    edge[ne++] = r1;
    int found = 0;
    double best = INFINITY;
    for (int i = 0; i < ne; i++)
        for (int j = 0; j < ne; j++) {
            const double g0 = fmax(edge[i], r0), g1 = fmin(edge[j], r1);
            if (g1 - g0 < len - 1e-12)
                continue;
            const double lo = g0 + 0.5 * len, hi = g1 - 0.5 * len;
            const double cc = fmin(fmax(c, lo), hi);
            const double s[2] = {cc - 0.5 * len, cc + 0.5 * len};
            int free = s[0] >= -1e-12 && s[1] <= 1 + 1e-12;
            for (int k = 0; free && k < n; k++)
                free = !spans_overlap(s, taken[k]);
            if (free && fabs(cc - c) < best) {
                best = fabs(cc - c);
                out[0] = fmax(s[0], 0);
                out[1] = fmin(s[1], 1);
                found = 1;
            }
        }
    return found;
}

/* Fits a candidate's span beside the patches of higher targets, keeping its
 * length: unchanged when free; else the free room of the lobe it lies in,
 * nearest its centre; else the mode's next strain-energy peaks by rank, at
 * their maxima.  Returns 1 with note saying what was done, 0 when nothing
 * fits (note says why). */
static int place_span(const hda_design *d, int t, const double want[2], double out[2],
                      char *note, size_t len)
{
    double taken[HDA_MAX_TARGETS][2];
    int mode[HDA_MAX_TARGETS];
    const int n = taken_spans(d, t, taken, mode);
    const hda_target_result *tr = &d->result[t];
    const double l = want[1] - want[0], c = 0.5 * (want[0] + want[1]);
    note[0] = '\0';
    out[0] = want[0];
    out[1] = want[1];
    int hit = -1;
    for (int i = 0; i < n && hit < 0; i++)
        if (spans_overlap(want, taken[i]))
            hit = i;
    if (hit < 0)
        return 1;
    int own = -1;
    for (int k = 0; k < tr->nlobe && own < 0; k++)
        if (c >= tr->lobe[k].x0 - 1e-9 && c <= tr->lobe[k].x1 + 1e-9)
            own = k;
    if (own >= 0 && fit_in(tr->lobe[own].x0, tr->lobe[own].x1, l, c, taken, n, out)) {
        snprintf(note, len, "fitted into the free room of its peak (x/L %.3f-%.3f) beside the "
                 "mode-%d patch at %.3f-%.3f", tr->lobe[own].x0, tr->lobe[own].x1, mode[hit],
                 taken[hit][0], taken[hit][1]);
        return 1;
    }
    for (int k = 0; k < tr->nlobe; k++) {
        const hda_target_lobe *lb = &tr->lobe[k];
        if (k == own)
            continue;
        if (fit_in(lb->x0, lb->x1, l, lb->x_max, taken, n, out)) {
            snprintf(note, len, "moved to the mode's %s strain-energy %s (x/L %.3f-%.3f): the "
                     "mode-%d patch at %.3f-%.3f takes its own place", lb->rank ? "next" :
                     "boundary", lb->rank ? "peak" : "lobe", lb->x0, lb->x1, mode[hit],
                     taken[hit][0], taken[hit][1]);
            return 1;
        }
    }
    snprintf(note, len, "no free room of x/L %.3f in any strain-energy lobe of mode %d beside "
             "the patches of higher targets (mode-%d patch at %.3f-%.3f)", l, tr->mode, mode[hit],
             taken[hit][0], taken[hit][1]);
    return 0;
}

/* Thread safety of a candidate evaluation (build_layout, the gain margin,
 * the figure of merit, a_max and the description), audited for design -j:
 *   libhda: the error message and status and hda_print's latch are
 *     _Thread_local; the verbosity and the progress hook are set before any
 *     worker exists and only read (workers never call hda_progress: their
 *     hda_warn lines are kept per task by the pool); models, FRF workspaces,
 *     band factorisations, energies, lobes and loss-factor searches live in
 *     objects of their own; config nodes and the material library are only
 *     read (the library's inline cache grows in hda_library_resolve, which
 *     runs while parsing and proposing, on the calling thread).
 *   cld: its state (host table, design options) is written by init and
 *     design_parse only; assembly writes the patch's layer indices, check
 *     only reads and warns; the modulus functions read the patch's material.
 *   piezo-ad: pz_host is set once by init; pz_state by design_parse only;
 *     assembly, pz_prepare (tuning, saturation, margins), the gain function
 *     and a_max/describe read the model and write only their own patch;
 *     report.c's static report_rc serves patch_report, which design never
 *     calls on a worker.
 *   acld: as piezo-ad (the same shared loop code); its state (fields, design
 *     block) is written by init and design_parse only, assembly writes its
 *     own patch's layer indices and masses, and acld.c's report_rc, like
 *     report.c's, serves patch_report only.
 *   LAPACK (reference LAPACK, as OpenBLAS ships it) keeps no SAVE state
 *     and LAPACKE allocates its work per call; OpenBLAS's pthread build is
 *     thread-safe and is held at one thread of its own
 *     (hda_blas_serial_begin); libm is reentrant.  hda_modes_solve's
 *     Lanczos is hda's own and keeps its state per call (ARPACK, which it
 *     replaced, kept it in SAVE variables and had to be serialised: two
 *     solves at once corrupted the heap, test_parallel).
 *   ThreadSanitizer (gcc -fsanitize=thread) on design -j 2 and -j 4 and on
 *     test_parallel, and helgrind on design -j 2, report nothing in hda or
 *     its plugins. */

/* What evaluating one candidate alone on the beam gave. */
typedef struct cand_eval {
    int todo;             /* within the budget and fitted: its model is built */
    int built;            /* a model was built (it counts as evaluated) */
    int ok;               /* it passed every check; the numbers below hold */
    double eta, gain_margin, mass_kg, a_max;
    char placed[200];     /* how its span was fitted, "" if not moved */
    char summary[200];
    char why[300];        /* why it was rejected, when !ok */
} cand_eval;

/* The candidates of method k for target t, one task of the pool each. */
typedef struct method_eval {
    const hda_design *d;
    int t, k;
    double min_gm, min_ratio;
    cand_eval *ev;
} method_eval;

/* Builds candidate i's model alone on the beam and judges it: a loop whose
 * gain margin is too small, or a patch that does not raise the mode's loss
 * factor over the bare beam's by the rulebook's ratio, is rejected with the
 * reason.  Writes only ev[i] and the candidate's own patch state, so that
 * the candidates of one method can run at once (hda_parallel_for).
 * Returns HDA_OK, or the status of a failure that is not a rejection. */
static int evaluate_candidate(void *data, int i)
{
    const method_eval *me = data;
    cand_eval *e = &me->ev[i];
    if (!e->todo)
        return HDA_OK;
    const hda_design *d = me->d;
    const hda_method *m = d->cand_method[me->k];
    void *mstate = d->cand_state[me->k];
    hda_candidate *c = &hda_design_cands(d, me->t, me->k)->c[i];
    const hda_design_target *tg = &d->target[me->t];
    const int target = tg->mode;
    hda_model *model;
    int rc = build_layout(d->cfg, 1, &m, &mstate, &c->patch, (const double(*)[2])c->span, &target,
                          &model);
    e->built = 1;
    if (rc == HDA_ENUMERIC) { /* unstable or not converged: rejected */
        snprintf(e->why, sizeof e->why, "%s", hda_errmsg());
        hda_error_clear();
        return HDA_OK;
    }
    if (rc)
        return rc;
    const double gm = m->patch_gain_margin ? m->patch_gain_margin(mstate, c->patch) : 0;
    /* The figure of merit: the method's own when it has one, else the
     * half-power eta of the target's peak. */
    hda_half_power hp;
    if (is_active(m) && m->patch_gain_margin && !(gm >= me->min_gm)) {
        snprintf(e->why, sizeof e->why, "its loop keeps a gain margin of %.3g, below %.3g", gm,
                 me->min_gm);
    } else if ((rc = m->figure_of_merit
                         ? m->figure_of_merit(mstate, &model->patch[0], model, tg, &hp.eta)
                         : ranked_eta(d->cfg, model, tg, &hp)) ==
                     HDA_ENUMERIC) {
        snprintf(e->why, sizeof e->why, "%s", hda_errmsg());
        hda_error_clear();
        rc = HDA_OK;
    } else if (!rc && !(hp.eta >= me->min_ratio * d->result[me->t].eta_bare)) {
        snprintf(e->why, sizeof e->why, "adds no damping: %s %.4g at x/L %.3f-%.3f is below "
                 "%.3g x the bare beam's %.4g", m->merit_name ? m->merit_name : "eta", hp.eta,
                 c->span[0], c->span[1], me->min_ratio, d->result[me->t].eta_bare);
    } else if (!rc) {
        e->ok = 1;
        e->eta = hp.eta;
        e->gain_margin = gm;
        e->mass_kg = model->patch[0].mass;
        e->a_max = m->patch_a_max ? m->patch_a_max(mstate, c->patch) : 0;
        if (m->patch_describe)
            m->patch_describe(mstate, c->patch, e->summary, sizeof e->summary);
        else
            snprintf(e->summary, sizeof e->summary, "%s", c->summary);
    }
    hda_model_free(model);
    return rc;
}

/* Proposes method k's candidates for target t and fits each beside the
 * patches chosen for higher targets, within the budget; *ev (NULL when
 * there is none) gets one entry a candidate, todo set for those whose
 * models are to be built.  The budget and the fitting depend only on the
 * higher targets and run in order. */
static int method_begin(hda_design *d, int t, int k, hda_method_best *best, cand_eval **ev_out)
{
    const hda_method *m = d->cand_method[k];
    hda_candidates *list = hda_design_cands(d, t, k);
    const hda_design_target *tg = &d->target[t];
    hda_rule_ctx ctx = ctx_of(d);
    ctx.layout = NULL;
    memset(best, 0, sizeof *best);
    best->method = m;
    best->candidate = -1;
    *ev_out = NULL;
    int rc = m->propose(d->cand_state[k], &ctx, tg, list);
    if (rc)
        return rc;
    if (list->n == 0) {
        if (*list->why)
            snprintf(best->why, sizeof best->why, "no candidate: %s", list->why);
        else
            snprintf(best->why, sizeof best->why, "%s proposed no candidate within the rules",
                     m->name);
        return HDA_OK;
    }
    cand_eval *ev = calloc((size_t)list->n, sizeof *ev);
    if (!ev)
        return hda_error(HDA_ENOMEM, "out of memory evaluating the %s candidates", m->name);
    for (int i = 0; i < list->n; i++) {
        hda_candidate *c = &list->c[i];
        cand_eval *e = &ev[i];
        if (d->budget_kg > 0 && !is_active(m) && c->mass_kg > d->budget_kg * 1.02) {
            snprintf(e->why, sizeof e->why, "candidate %.2f g over the %.2f g budget",
                     1e3 * c->mass_kg, 1e3 * d->budget_kg);
            continue;
        }
        double span[2];
        if (!place_span(d, t, c->span, span, e->placed, sizeof e->placed)) {
            snprintf(e->why, sizeof e->why, "%s", e->placed);
            continue;
        }
        c->span[0] = span[0];
        c->span[1] = span[1];
        e->todo = 1;
    }
    *ev_out = ev;
    return HDA_OK;
}

/* Keeps the best of method k's evaluated candidates by half-power eta (in
 * candidate order, so that the result is the same for any number of
 * threads); best->why holds the last rejection's reason.  Frees ev. */
static void method_end(hda_design *d, int t, int k, hda_method_best *best, cand_eval *ev)
{
    const hda_candidates *list = hda_design_cands(d, t, k);
    for (int i = 0; ev && i < list->n; i++) {
        const cand_eval *e = &ev[i];
        d->evaluated += e->built;
        best->evaluated += e->built;
        if (!e->ok) {
            snprintf(best->why, sizeof best->why, "%s", e->why);
            continue;
        }
        if (!best->ok || e->eta > best->eta) {
            best->ok = 1;
            best->eta = e->eta;
            best->span[0] = list->c[i].span[0];
            best->span[1] = list->c[i].span[1];
            best->mass_kg = e->mass_kg;
            best->a_max = e->a_max;
            best->gain_margin = e->gain_margin;
            best->candidate = i;
            snprintf(best->placed, sizeof best->placed, "%s", e->placed);
            snprintf(best->summary, sizeof best->summary, "%s", e->summary);
        }
    }
    free(ev);
}

/* The candidates of every method for one target, as one pool's tasks:
 * task j is candidate cand[j] of method[j] (an index into me). */
typedef struct target_eval {
    method_eval *me;
    int *method, *cand;
} target_eval;

static int evaluate_task(void *data, int j)
{
    const target_eval *te = data;
    return evaluate_candidate(&te->me[te->method[j]], te->cand[j]);
}

/* Evaluates every candidate of the methods in use[] for target t alone on
 * the beam into best[] (one entry a method in use): the candidates of all
 * of them in one pool on d->jobs threads, so that a method with fewer
 * candidates than threads leaves none idle, the active methods' (the
 * costlier) first so that the pool ends on short tasks.  A method without
 * HDA_METHOD_CONCURRENT has its candidates evaluated one at a time, on the
 * calling thread, before the pool. */
static int evaluate_target(hda_design *d, int t, const int *use, int nuse, hda_method_best *best)
{
    method_eval *me = calloc((size_t)nuse, sizeof *me);
    int ntask = 0, rc = me ? HDA_OK : hda_error(HDA_ENOMEM, "out of memory for the candidates");
    for (int u = 0; u < nuse && !rc; u++) {
        me[u] = (method_eval){d, t, use[u], hda_design_min_gain_margin(d),
                              hda_design_min_damping_ratio(d), NULL};
        rc = method_begin(d, t, use[u], &best[u], &me[u].ev);
        if (!rc && me[u].ev && (d->cand_method[use[u]]->flags & HDA_METHOD_CONCURRENT))
            ntask += hda_design_cands(d, t, use[u])->n;
    }
    target_eval te = {me, malloc((size_t)(ntask + 1) * sizeof(int)),
                      malloc((size_t)(ntask + 1) * sizeof(int))};
    if (!rc && (!te.method || !te.cand))
        rc = hda_error(HDA_ENOMEM, "out of memory for the candidates");
    int j = 0;
    for (int pass = 0; pass < 2 && !rc; pass++)
        for (int u = 0; u < nuse; u++) {
            const hda_method *m = d->cand_method[use[u]];
            if (!me[u].ev || !(m->flags & HDA_METHOD_CONCURRENT) || is_active(m) != !pass)
                continue;
            for (int i = 0; i < hda_design_cands(d, t, use[u])->n; i++)
                te.method[j] = u, te.cand[j++] = i;
        }
    for (int u = 0; u < nuse && !rc; u++)
        if (me[u].ev && !(d->cand_method[use[u]]->flags & HDA_METHOD_CONCURRENT))
            rc = hda_parallel_for(hda_design_cands(d, t, use[u])->n, 1, evaluate_candidate,
                                  &me[u]);
    if (!rc)
        rc = hda_parallel_for(ntask, d->jobs, evaluate_task, &te);
    for (int u = 0; u < nuse && me; u++) {
        if (!rc)
            method_end(d, t, use[u], &best[u], me[u].ev);
        else
            free(me[u].ev);
    }
    free(te.method);
    free(te.cand);
    free(me);
    return rc;
}

int hda_layout_targets(hda_model *m, int ntarget, const hda_design_target *target,
                       const int *patch_of, int over_temperature, hda_layout_target *out)
{
    double temps[HDA_MAX_TEMPERATURES];
    const int nt = over_temperature && m->cfg
                       ? hda_config_temperatures(m->cfg, temps, HDA_MAX_TEMPERATURES) : 1;
    hda_modes *md;
    int rc = hda_modes_solve(m, 100.0, target[0].mode + 1, &md);
    for (int t = 0; !rc && t < ntarget; t++) {
        /* Bands around the layout's own (open-loop) frequencies. */
        const int r = target[t].mode;
        hda_layout_target *o = &out[t];
        o->f_layout = md->freq_hz[hda_modes_bending(md, r)];
        hda_design_target probe = target[t];
        hda_target_band(md, r, probe.band);
        hda_half_power hp;
        rc = target_merit(m, patch_of[t], &probe, &hp);
        o->has = !rc;
        o->eta = o->eta_worst = rc ? 0 : hp.eta;
        o->f_peak = rc ? 0 : hp.f_peak;
        if (rc == HDA_ENUMERIC) { /* no peak: has = 0, not a failure */
            hda_error_clear();
            rc = HDA_OK;
        }
        /* Over a temperature range: the worst half-power eta at its points,
         * as design ranks candidates (a method's own figure of merit is
         * taken at the reference temperature only). */
        const int own_merit = patch_of[t] >= 0 && m->patch[patch_of[t]].method->figure_of_merit;
        if (!rc && o->has && nt > 1 && !own_merit) {
            hda_half_power at_t[HDA_MAX_TEMPERATURES];
            unsigned char ok[HDA_MAX_TEMPERATURES];
            int worst;
            rc = hda_response_over_temperature(m, nt, temps, probe.band[0], probe.band[1], at_t, ok);
            if (!rc)
                o->eta_worst = hda_worst_over_temperature(nt, at_t, ok, &worst);
        }
    }
    hda_modes_free(md);
    return rc;
}

/* Frequencies and half-power damping of every target on the layout. */
static int verify_targets(hda_design *d)
{
    hda_layout_target lt[HDA_MAX_TARGETS];
    int patch_of[HDA_MAX_TARGETS];
    for (int t = 0; t < d->ntarget; t++)
        patch_of[t] = d->result[t].patch;
    int rc = hda_layout_targets(d->layout, d->ntarget, d->target, patch_of, 0, lt);
    for (int t = 0; !rc && t < d->ntarget; t++) {
        hda_target_result *tr = &d->result[t];
        tr->f_layout = lt[t].f_layout;
        if (tr->patch >= 0) {
            const hda_patch *p = &d->layout->patch[tr->patch];
            tr->a_max = p->method->patch_a_max ? p->method->patch_a_max(p->method_state, p->state) : 0;
            tr->gain_margin = p->method->patch_gain_margin
                                  ? p->method->patch_gain_margin(p->method_state, p->state) : 0;
        }
        tr->has_hybrid = lt[t].has;
        if (lt[t].has) {
            tr->eta_hybrid = lt[t].eta;
            tr->f_hybrid = lt[t].f_peak;
        }
    }
    return rc;
}

/* Target t's loss factor with its patch alone on the bare beam (if served), as
 * the layout gives it (controller settings included): what VERIFY-COMBINED
 * measures the combination against, the same in design (which reports this
 * verification) and in verify.  A patch that cannot be evaluated alone (no
 * peak, unstable) leaves eta_alone at 0, and the rule does without it. */
static int alone_target(hda_design *d, const hda_plugins *plugins, int t)
{
    hda_target_result *tr = &d->result[t];
    tr->eta_alone = 0;
    if (tr->patch < 0)
        return HDA_OK;
    hda_model *m = NULL;
    unsigned char *keep = calloc((size_t)d->cfg->npatch + 1, 1);
    int rc = keep ? HDA_OK : hda_error(HDA_ENOMEM, "out of memory verifying");
    if (keep) {
        keep[tr->patch] = 1;
        rc = hda_model_from_config_subset(d->cfg, plugins, keep, 1, &m);
        free(keep);
    }
    hda_modes *md = NULL;
    if (!rc)
        rc = hda_modes_solve(m, 100.0, tr->mode + 1, &md);
    if (!rc) {
        hda_design_target probe = d->target[t];
        hda_target_band(md, tr->mode, probe.band);
        hda_half_power hp;
        if (!(rc = target_merit(m, 0, &probe, &hp)))
            tr->eta_alone = hp.eta;
    }
    hda_modes_free(md);
    hda_model_free(m);
    if (rc == HDA_ENUMERIC) {
        hda_error_clear();
        rc = HDA_OK;
    }
    return rc;
}

/* The verification's tasks: 0 is the layout (its model from the config,
 * each patch's check, with a progress step each when steps > 0, and the
 * targets' damping on it), i > 0 target i - 1's patch alone. */
typedef struct verify_pool {
    hda_design *d;
    const hda_plugins *plugins;
    int steps;
} verify_pool;

static int verify_task(void *data, int i)
{
    const verify_pool *v = data;
    hda_design *d = v->d;
    if (i > 0) {
        if (v->steps && d->result[i - 1].patch >= 0) {
            int done = 0;
            for (int t = 0; t < i - 1; t++)
                done += d->result[t].patch >= 0;
            hda_progress("verify", d->cfg->npatch + done, v->steps);
        }
        return alone_target(d, v->plugins, i - 1);
    }
    int rc = hda_model_from_config(d->cfg, v->plugins, &d->layout);
    for (int p = 0; !rc && p < d->layout->npatch; p++) {
        hda_patch *pt = &d->layout->patch[p];
        if (pt->method->patch_check)
            rc = pt->method->patch_check(pt->method_state, pt, d->layout);
        if (v->steps)
            hda_progress("verify", p + 1, v->steps);
    }
    return rc ? rc : verify_targets(d);
}

/* Common end of design and verify: each target's damping on the layout
 * unless targets is 0 (done already), then every rule unless rules is 0;
 * hands d to *out, or frees it when anything failed (rc).  A design's
 * numbers already come from the verification of its written layout. */
static int design_finish(hda_design *d, const hda_plugins *plugins, int rc, int targets,
                         int rules, hda_design **out)
{
    if (!rc && targets)
        rc = verify_targets(d);
    if (!rc && d->kind == 1 && d->layout->npatch == 1)
        for (int t = 0; t < d->ntarget; t++)
            if (d->result[t].patch >= 0 && d->result[t].has_hybrid)
                d->result[t].eta_alone = d->result[t].eta_hybrid;
    if (!rc && rules) {
        hda_rule_ctx ctx = ctx_of(d);
        rc = hda_rules_apply(d, plugins, &ctx);
    }
    if (rc) {
        hda_design_free(d);
        return rc;
    }
    *out = d;
    return HDA_OK;
}

/* Builds the combined layout of the chosen patches that are not left out, in
 * the order of choice (highest target first), and re-tunes its controllers
 * from the highest target down (§3.3). */
static int combine(hda_design *d, int *dropped)
{
    *dropped = 0;
    const hda_method *method[HDA_MAX_TARGETS];
    void *mstate[HDA_MAX_TARGETS], *patch[HDA_MAX_TARGETS];
    double span[HDA_MAX_TARGETS][2];
    int target[HDA_MAX_TARGETS], of[HDA_MAX_TARGETS];
    int n = 0, rc = HDA_OK;
    d->overlap_note[0] = '\0';
    for (int t = 0; t < d->ntarget; t++) {
        hda_target_result *tr = &d->result[t];
        tr->patch = -1;
        if (tr->chosen < 0 || *tr->dropped)
            continue;
        const hda_method_best *b = &tr->best[tr->chosen];
        int k = 0;
        while (d->cand_method[k] != b->method)
            k++;
        method[n] = b->method;
        mstate[n] = d->cand_state[k];
        patch[n] = hda_design_cands(d, t, k)->c[b->candidate].patch;
        span[n][0] = b->span[0];
        span[n][1] = b->span[1];
        target[n] = tr->mode;
        of[n] = t;
        if (*b->placed) {
            size_t l = strlen(d->overlap_note);
            snprintf(d->overlap_note + l, sizeof d->overlap_note - l, "%smode %d's %s patch %s",
                     l ? "; " : "", tr->mode, b->method->name, b->placed);
        }
        n++;
    }
    if (d->verified) {
        hda_design_free(d->verified);
        d->verified = NULL;
    } else {
        hda_model_free(d->layout);
    }
    d->layout = NULL;
    d->nretuned = 0;
    rc = n > 0 ? build_layout(d->cfg, n, method, mstate, patch, (const double(*)[2])span, target,
                              &d->layout)
               : hda_model_bare(d->cfg, &d->layout);
    if (!rc && n > 0) {
        int *pt = realloc(d->patch_target, (size_t)n * sizeof *pt);
        if (pt)
            d->patch_target = pt;
        else
            rc = hda_error(HDA_ENOMEM, "out of memory for the layout");
    }
    for (int i = 0; !rc && i < n; i++) {
        d->patch_target[i] = of[i];
        d->result[of[i]].patch = i;
    }
    for (int i = 0; !rc && i < n; i++) {
        hda_patch *pt = &d->layout->patch[i];
        if (!is_active(pt->method) || !pt->method->patch_retune)
            continue;
        rc = pt->method->patch_retune(pt->method_state, pt, d->layout);
        d->retuned[d->nretuned++] = target[i];
    }
    /* The check verify will run on the written layout, run here first, so
     * that a loop the combination made unstable is left out, not reported. */
    for (int i = 0; !rc && i < n; i++) {
        hda_patch *pt = &d->layout->patch[i];
        if (!pt->method->patch_check)
            continue;
        rc = pt->method->patch_check(pt->method_state, pt, d->layout);
        if (rc == HDA_ENUMERIC) {
            hda_target_result *tr = &d->result[of[i]];
            snprintf(tr->dropped, sizeof tr->dropped, "left out: on the combined layout %s",
                     hda_errmsg());
            hda_error_clear();
            *dropped = 1;
            return HDA_OK;
        }
    }
    return rc;
}

static int verify_run(const hda_config *cfg, const hda_plugins *plugins, const char *datadir,
                      int progress, int rules, int jobs, hda_design **out);

/* Writes the combined layout as hda design -o does, loads it back and runs
 * hda verify on it; the design then reports that verification's numbers, so
 * that design, its -o file and verify agree by construction, and a layout the
 * model cannot build is never reported. */
static int verify_written(hda_design *d, const hda_plugins *plugins, const char *datadir)
{
    char *text = NULL;
    size_t len = 0;
    FILE *mem = open_memstream(&text, &len);
    if (!mem)
        return hda_error(HDA_ENOMEM, "out of memory for the layout");
    /* The text of an earlier round is stale: write d->layout afresh. */
    free(d->layout_text);
    d->layout_text = NULL;
    int rc = hda_design_write_layout(d, mem);
    if (fclose(mem) && !rc)
        rc = hda_error(HDA_ENOMEM, "out of memory for the layout");
    char name[1100];
    snprintf(name, sizeof name, "%s (designed layout, as -o writes it)",
             hda_doc_file(d->cfg->doc));
    hda_config *cfg = NULL;
    hda_design *v = NULL;
    if (!rc)
        rc = hda_config_load_string(text, name, datadir, &cfg);
    if (!rc)
        rc = verify_run(cfg, plugins, datadir, 0, 0, d->jobs, &v); /* design applies the rules */
    if (rc) {
        /* The engine wrote a layout its own model refuses: a defect of the
         * engine or a plugin, not of the user's input. */
        rc = hda_error(HDA_ENUMERIC, "internal error: the designed layout does not verify: %s",
                       hda_errmsg());
        hda_config_free(cfg);
        free(text);
        return rc;
    }
    free(d->layout_text);
    d->layout_text = text;
    for (int t = 0; t < d->ntarget; t++) {
        hda_target_result *tr = &d->result[t];
        for (int u = 0; u < v->ntarget; u++) {
            const hda_target_result *vr = &v->result[u];
            if (vr->mode != tr->mode)
                continue;
            tr->patch = vr->patch;
            tr->f_layout = vr->f_layout;
            tr->f_hybrid = vr->f_hybrid;
            tr->eta_hybrid = vr->eta_hybrid;
            tr->has_hybrid = vr->has_hybrid;
            tr->a_max = vr->a_max;
            tr->gain_margin = vr->gain_margin;
            tr->eta_alone = vr->eta_alone;
        }
    }
    free(d->patch_target);
    d->patch_target = v->patch_target; /* the verification's, handed over */
    v->patch_target = NULL;
    hda_model_free(d->layout);
    hda_config_free(d->layout_cfg);
    d->verified = v;
    d->layout_cfg = cfg;
    d->layout = v->layout;
    return HDA_OK;
}

/* Whether target t's damping on the verified layout falls short: no
 * half-power peak, or a loss factor under the rulebook's ratio of the bare
 * beam's.  Says why in tr->dropped. */
static int falls_short(const hda_design *d, hda_target_result *tr)
{
    const double ratio = hda_design_min_damping_ratio(d);
    if (tr->patch < 0)
        return 0;
    if (!tr->has_hybrid)
        snprintf(tr->dropped, sizeof tr->dropped, "left out: the layout shows no half-power peak "
                 "of mode %d with it", tr->mode);
    else if (!(tr->eta_hybrid >= ratio * tr->eta_bare))
        snprintf(tr->dropped, sizeof tr->dropped, "left out: in the combined layout it adds no "
                 "damping (eta %.4g, below %.3g x the bare beam's %.4g)", tr->eta_hybrid, ratio,
                 tr->eta_bare);
    else
        return 0;
    return 1;
}

static int design_run(const hda_config *cfg, const hda_plugins *plugins, const char *datadir,
                      int jobs, hda_design **out);

int hda_design_run(const hda_config *cfg, const hda_plugins *plugins, const char *datadir,
                   hda_design **out)
{
    return hda_design_run_jobs(cfg, plugins, datadir, 1, out);
}

int hda_design_run_jobs(const hda_config *cfg, const hda_plugins *plugins, const char *datadir,
                        int jobs, hda_design **out)
{
    /* The same bits for every jobs: OpenBLAS's own split held fixed. */
    hda_blas_serial_begin();
    int rc = design_run(cfg, plugins, datadir, hda_parallel_jobs(jobs), out);
    hda_blas_serial_end();
    return rc;
}

/* hda_design_run_jobs() with jobs resolved and OpenBLAS held. */
static int design_run(const hda_config *cfg, const hda_plugins *plugins, const char *datadir,
                      int jobs, hda_design **out)
{
    hda_design *d;
    int rc = design_begin(cfg, plugins, datadir, 0, &d);
    if (rc)
        return rc;
    d->jobs = jobs;
    if (d->nmethods == 0) {
        hda_design_free(d);
        return hda_error(HDA_EINPUT, "no loaded method can propose patches");
    }
    if (cfg->npatch > 0)
        hda_warn("%s: the %d patch%s given under patches: %s left out; design proposes its own "
                 "(hda verify checks a given layout)", hda_doc_file(cfg->doc), cfg->npatch,
                 cfg->npatch == 1 ? "" : "es", cfg->npatch == 1 ? "is" : "are");
    /* Per target, highest first: each method's best alone; once an active
     * method wins, lower targets take it (§5.1). */
    int active_won = 0;
    /* Progress: one step per target and method, one for the layout. */
    const int steps = d->ntarget * d->nmethods + 1;
    hda_progress("design", 0, steps);
    for (int t = 0; t < d->ntarget && !rc; t++) {
        hda_target_result *tr = &d->result[t];
        tr->forced_active = active_won;
        hda_progress("design", t * d->nmethods, steps);
        int *use = malloc((size_t)d->nmethods * sizeof *use);
        if (!use) {
            rc = hda_error(HDA_ENOMEM, "out of memory for the candidates");
            break;
        }
        for (int k = 0; k < d->nmethods; k++)
            if (!active_won || is_active(d->cand_method[k]))
                use[tr->nmethod++] = k;
        rc = evaluate_target(d, t, use, tr->nmethod, tr->best);
        free(use);
        for (int k = 0; k < tr->nmethod; k++)
            if (tr->best[k].ok && (tr->chosen < 0 || tr->best[k].eta > tr->best[tr->chosen].eta))
                tr->chosen = k;
        if (tr->chosen >= 0) {
            tr->eta_alone = tr->best[tr->chosen].eta;
            active_won |= is_active(tr->best[tr->chosen].method);
        }
    }
    /* Combine, verify the written layout, and leave out a patch that adds no
     * damping there, one at a time (the others may recover without it),
     * until every remaining one does. */
    for (int round = 0; !rc && round <= d->ntarget; round++) {
        int dropped = 0;
        rc = combine(d, &dropped);
        if (!rc && !dropped)
            rc = verify_written(d, plugins, datadir);
        for (int t = 0; !rc && !dropped && t < d->ntarget; t++)
            dropped = falls_short(d, &d->result[t]);
        if (!dropped)
            break;
    }
    hda_progress("design", steps, steps);
    for (int t = 0; !rc && t < d->ntarget; t++)
        if (*d->result[t].dropped)
            hda_warn("design: mode %d's %s patch is %s", d->result[t].mode,
                     d->result[t].best[d->result[t].chosen].method->name, d->result[t].dropped);
    return design_finish(d, plugins, rc, !d->verified, 1, out);
}

/* hda_verify_run, with a progress bar when progress is set (not when design
 * verifies its own layout under its own bar), on jobs threads where the
 * work allows (the progress bar takes one).  Steps: each patch's check, each patch alone (with two or
 * more), the targets and rules. */
static int verify_run(const hda_config *cfg, const hda_plugins *plugins, const char *datadir,
                      int progress, int rules, int jobs, hda_design **out)
{
    hda_design *d;
    int rc = design_begin(cfg, plugins, datadir, 1, &d);
    if (rc)
        return rc;
    if (cfg->npatch > 64) {
        hda_design_free(d);
        return hda_error(HDA_EINPUT, "at most 64 patches can be verified");
    }
    const int steps = cfg->npatch + (cfg->npatch > 1 ? cfg->npatch : 0) + 1;
    if (progress)
        hda_progress("verify", 0, steps);
    /* Each patch serves its `target:`; without one, the target whose peak
     * it overlaps most. */
    if (cfg->npatch > 0 && !(d->patch_target = calloc((size_t)cfg->npatch, sizeof *d->patch_target)))
        rc = hda_error(HDA_ENOMEM, "out of memory for the layout");
    for (int p = 0; !rc && p < cfg->npatch; p++) {
        const hda_patch_cfg *pt = &cfg->patch[p];
        int best = -1;
        double most = 0;
        for (int t = 0; t < d->ntarget; t++) {
            if (pt->target > 0) {
                if (d->target[t].mode == pt->target)
                    best = t;
                continue;
            }
            const double *l = d->target[t].lobe;
            double ov = fmin(l[1], pt->span[1]) - fmax(l[0], pt->span[0]);
            if (ov > most && d->result[t].patch < 0) {
                most = ov;
                best = t;
            }
        }
        d->patch_target[p] = best;
        if (best >= 0 && d->result[best].patch < 0) {
            d->result[best].patch = p;
            d->result[best].chosen = -1;
        }
    }
    /* The layout (its model, each patch's check, the targets' damping on
     * it) and, with two patches or more, each patch alone on the bare beam
     * are independent: one pool on jobs threads when every patch's
     * method allows it (HDA_METHOD_CONCURRENT), else in order, with
     * hda verify's progress steps between them. */
    verify_pool v = {d, plugins, progress ? steps : 0};
    const int nalone = cfg->npatch > 1 ? d->ntarget : 0;
    int threads = progress ? 1 : jobs;
    for (int p = 0; p < cfg->npatch; p++) {
        const hda_method *m = hda_plugins_find(plugins, cfg->patch[p].method);
        if (!m || !(m->flags & HDA_METHOD_CONCURRENT))
            threads = 1;
    }
    if (!rc)
        rc = hda_parallel_for(1 + nalone, threads, verify_task, &v);
    rc = design_finish(d, plugins, rc, 0, rules, out);
    if (progress)
        hda_progress(rc ? NULL : "verify", steps, steps);
    return rc;
}

int hda_verify_run(const hda_config *cfg, const hda_plugins *plugins, const char *datadir,
                   hda_design **out)
{
    return verify_run(cfg, plugins, datadir, 1, 1, 1, out);
}

int hda_recommend_run(const hda_config *cfg, const hda_plugins *plugins, const char *datadir,
                      hda_design **out)
{
    hda_design *d;
    int rc = design_begin(cfg, plugins, datadir, 2, &d);
    if (rc)
        return rc;
    hda_rule_ctx ctx = ctx_of(d);
    for (int t = 0; t < d->ntarget && !rc; t++)
        for (int k = 0; k < d->nmethods && !rc; k++)
            rc = d->cand_method[k]->propose(d->cand_state[k], &ctx, &d->target[t], hda_design_cands(d, t, k));
    if (!rc)
        rc = hda_rules_apply(d, plugins, &ctx);
    if (rc) {
        hda_design_free(d);
        return rc;
    }
    *out = d;
    return HDA_OK;
}
