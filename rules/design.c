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

void hda_design_free(hda_design *d)
{
    if (!d)
        return;
    hda_model_free(d->layout);
    hda_model_free(d->bare);
    for (int t = 0; t < HDA_MAX_TARGETS; t++)
        for (int k = 0; k < d->nmethods; k++) {
            hda_candidates *c = &d->cand[t][k];
            for (int i = 0; i < c->n; i++)
                if (c->c[i].patch && d->cand_method[k]->patch_free)
                    d->cand_method[k]->patch_free(d->cand_state[k], c->c[i].patch);
            free(c->c);
        }
    hda_rulebook_free(d->rules);
    free(d->outcome);
    free(d);
}

/* The highest-ranked peak of a mode, by both definitions. */
static int target_peaks(const hda_model *bare, const double *phi, double f, double energy,
                        hda_design_target *t)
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

static int cmp_desc(const void *a, const void *b) { return *(const int *)b - *(const int *)a; }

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
    int nt = cfg->design.ntarget;
    memcpy(modes, cfg->design.target, (size_t)nt * sizeof *modes);
    /* verify: the patches' own targets, when they say */
    if (!rc && kind == 1) {
        for (int p = 0; p < cfg->npatch; p++) {
            int m = cfg->patch[p].target, seen = 0;
            for (int k = 0; k < nt; k++)
                seen |= modes[k] == m;
            if (m > 0 && !seen && nt < HDA_MAX_TARGETS)
                modes[nt++] = m;
        }
    }
    if (!rc && nt == 0)
        rc = hda_error(HDA_EINPUT, "%s: no targets (design.targets)", hda_doc_file(cfg->doc));
    qsort(modes, (size_t)nt, sizeof *modes, cmp_desc);
    hda_modes *md = NULL;
    if (!rc)
        rc = hda_modes_solve(d->bare, 100.0, modes[0] + 1, &md);
    for (int t = 0; !rc && t < nt; t++) {
        hda_design_target *tg = &d->target[t];
        const int r = modes[t];
        const int i = hda_modes_bending(md, r);
        tg->mode = r;
        tg->f_hz = md->freq_hz[i];
        const double below = r > 1 ? md->freq_hz[hda_modes_bending(md, r - 1)] : tg->f_hz / 9;
        const double above = md->freq_hz[hda_modes_bending(md, r + 1)];
        tg->band[0] = sqrt(below * tg->f_hz);
        tg->band[1] = sqrt(tg->f_hz * above);
        tg->amplitude = cfg->design.amplitude[r];
        rc = target_peaks(d->bare, md->phi + (size_t)i * d->bare->ndof, tg->f_hz,
                          cfg->analysis.peak_energy, tg);
        d->result[t].mode = r;
        d->result[t].f_bare = tg->f_hz;
        d->result[t].chosen = -1;
        d->result[t].patch = -1;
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
        if (d->nmethods == 8) {
            rc = hda_error(HDA_EINPUT, "at most 8 methods can take part in a design");
            break;
        }
        if (m->design_parse && (rc = m->design_parse(plugins->plugin[i].state, cfg, own)))
            break;
        d->cand_method[d->nmethods] = m;
        d->cand_state[d->nmethods] = plugins->plugin[i].state;
        d->nmethods++;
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
    const hda_material *mat = cfg->beam.material;
    hda_beam bm = {cfg->beam.length, cfg->beam.width, cfg->beam.thickness, mat->youngs_modulus,
                   mat->density, mat->loss_factor, {cfg->beam.bc[0], cfg->beam.bc[1]}};
    int rc = hda_model_new(&bm, cfg->analysis.temperature, &m);
    for (int i = 0; !rc && i < n; i++) {
        unsigned fields = method[i]->patch_fields ? method[i]->patch_fields(mstate[i], patch[i]) : 0;
        rc = hda_model_add_patch(m, method[i], mstate[i], patch[i], span[i], fields);
        if (!rc) {
            m->patch[m->npatch - 1].borrowed = 1;
            m->patch[m->npatch - 1].target = target[i];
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

/* Half-power loss factor of target t on model m, closed loop. */
static int target_eta(const hda_config *cfg, const hda_model *m, const hda_design_target *t,
                      hda_half_power *hp)
{
    const double L = cfg->beam.length;
    return hda_loss_half_power(m, 1, cfg->analysis.force_at * L, cfg->analysis.response_at * L,
                               t->band[0], t->band[1], hp);
}

/* Evaluates every candidate of method k for target t alone on the beam and
 * keeps the best by half-power eta within the budget. */
static int evaluate_method(hda_design *d, int t, int k, hda_method_best *best)
{
    const hda_method *m = d->cand_method[k];
    hda_candidates *list = &d->cand[t][k];
    const hda_design_target *tg = &d->target[t];
    hda_rule_ctx ctx = ctx_of(d);
    ctx.layout = NULL;
    memset(best, 0, sizeof *best);
    best->method = m;
    best->candidate = -1;
    int rc = m->propose(d->cand_state[k], &ctx, tg, list);
    if (rc)
        return rc;
    if (list->n == 0)
        snprintf(best->why, sizeof best->why, "%s proposed no candidate within the rules",
                 m->name);
    for (int i = 0; i < list->n; i++) {
        hda_candidate *c = &list->c[i];
        if (d->budget_kg > 0 && !is_active(m) && c->mass_kg > d->budget_kg * 1.02) {
            snprintf(best->why, sizeof best->why, "candidate %.2f g over the %.2f g budget",
                     1e3 * c->mass_kg, 1e3 * d->budget_kg);
            continue;
        }
        hda_model *model;
        void *mstate = d->cand_state[k];
        const int target = tg->mode;
        rc = build_layout(d->cfg, 1, &m, &mstate, &c->patch, (const double(*)[2])c->span, &target,
                          &model);
        d->evaluated++;
        best->evaluated++;
        if (rc == HDA_ENUMERIC) { /* unstable or not converged: rejected */
            snprintf(best->why, sizeof best->why, "%s", hda_errmsg());
            hda_error_clear();
            continue;
        }
        if (rc)
            return rc;
        hda_half_power hp;
        rc = target_eta(d->cfg, model, tg, &hp);
        if (rc == HDA_ENUMERIC) {
            snprintf(best->why, sizeof best->why, "%s", hda_errmsg());
            hda_error_clear();
            hda_model_free(model);
            continue;
        }
        if (rc) {
            hda_model_free(model);
            return rc;
        }
        if (!best->ok || hp.eta > best->eta) {
            best->ok = 1;
            best->eta = hp.eta;
            best->span[0] = c->span[0];
            best->span[1] = c->span[1];
            best->mass_kg = model->patch[0].mass;
            best->a_max = m->patch_a_max ? m->patch_a_max(mstate, c->patch) : 0;
            best->candidate = i;
            if (m->patch_describe)
                m->patch_describe(mstate, c->patch, best->summary, sizeof best->summary);
            else
                snprintf(best->summary, sizeof best->summary, "%s", c->summary);
        }
        hda_model_free(model);
    }
    return HDA_OK;
}

/* Moves a later-chosen patch off an earlier one, keeping its length, to the
 * side its centre lies on; gives up (and says so) when it would leave the
 * beam or hit a third patch. */
static void resolve_overlaps(hda_design *d, int n, double (*span)[2], const int *order_mode,
                             const char *const *name)
{
    for (int j = 1; j < n; j++)
        for (int i = 0; i < j; i++) {
            double *a = span[i], *b = span[j];
            if (!(a[0] < b[1] - 1e-9 && b[0] < a[1] - 1e-9))
                continue;
            const double len = b[1] - b[0];
            double nb[2];
            if (0.5 * (b[0] + b[1]) < 0.5 * (a[0] + a[1])) {
                nb[0] = a[0] - len;
                nb[1] = a[0];
            } else {
                nb[0] = a[1];
                nb[1] = a[1] + len;
            }
            int ok = nb[0] >= -1e-12 && nb[1] <= 1 + 1e-12;
            for (int k = 0; ok && k < n; k++)
                if (k != j && k != i && span[k][0] < nb[1] - 1e-9 && nb[0] < span[k][1] - 1e-9)
                    ok = 0;
            size_t l = strlen(d->overlap_note);
            if (ok) {
                snprintf(d->overlap_note + l, sizeof d->overlap_note - l,
                         "%smoved the %s patch of mode %d from %.3f-%.3f to %.3f-%.3f off the "
                         "mode-%d patch", l ? "; " : "", name[j], order_mode[j], b[0], b[1],
                         fmax(nb[0], 0), fmin(nb[1], 1), order_mode[i]);
                b[0] = fmax(nb[0], 0);
                b[1] = fmin(nb[1], 1);
            } else {
                snprintf(d->overlap_note + l, sizeof d->overlap_note - l,
                         "%scould not move the mode-%d patch off the mode-%d patch",
                         l ? "; " : "", order_mode[j], order_mode[i]);
            }
        }
}

/* Frequencies and half-power damping of every target on the layout. */
static int verify_targets(hda_design *d)
{
    hda_modes *md;
    int rc = hda_modes_solve(d->layout, 100.0, d->target[0].mode + 1, &md);
    for (int t = 0; !rc && t < d->ntarget; t++) {
        hda_design_target *tg = &d->target[t];
        hda_target_result *tr = &d->result[t];
        /* Bands around the layout's own (open-loop) frequencies. */
        const int r = tg->mode;
        const double f = md->freq_hz[hda_modes_bending(md, r)];
        const double below = r > 1 ? md->freq_hz[hda_modes_bending(md, r - 1)] : f / 9;
        const double above = md->freq_hz[hda_modes_bending(md, r + 1)];
        hda_design_target probe = *tg;
        probe.band[0] = sqrt(below * f);
        probe.band[1] = sqrt(f * above);
        hda_half_power hp;
        rc = target_eta(d->cfg, d->layout, &probe, &hp);
        if (rc == HDA_ENUMERIC) {
            hda_error_clear();
            rc = HDA_OK;
            tr->has_hybrid = 0;
            continue;
        }
        tr->has_hybrid = !rc;
        tr->eta_hybrid = hp.eta;
        tr->f_hybrid = hp.f_peak;
        if (tr->patch >= 0) {
            const hda_patch *p = &d->layout->patch[tr->patch];
            tr->a_max = p->method->patch_a_max ? p->method->patch_a_max(p->method_state, p->state) : 0;
        }
    }
    hda_modes_free(md);
    return rc;
}

/* Common end of design and verify: each target's damping on the layout, then
 * every rule; hands d to *out, or frees it when anything failed (rc). */
static int design_finish(hda_design *d, const hda_plugins *plugins, int rc, hda_design **out)
{
    if (!rc)
        rc = verify_targets(d);
    if (!rc) {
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

int hda_design_run(const hda_config *cfg, const hda_plugins *plugins, const char *datadir,
                   hda_design **out)
{
    hda_design *d;
    int rc = design_begin(cfg, plugins, datadir, 0, &d);
    if (rc)
        return rc;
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
    for (int t = 0; t < d->ntarget && !rc; t++) {
        hda_target_result *tr = &d->result[t];
        tr->forced_active = active_won;
        for (int k = 0; k < d->nmethods && !rc; k++) {
            if (active_won && !is_active(d->cand_method[k]))
                continue;
            rc = evaluate_method(d, t, k, &tr->best[tr->nmethod]);
            tr->nmethod++;
        }
        for (int k = 0; k < tr->nmethod; k++)
            if (tr->best[k].ok && (tr->chosen < 0 || tr->best[k].eta > tr->best[tr->chosen].eta))
                tr->chosen = k;
        if (tr->chosen >= 0) {
            tr->eta_alone = tr->best[tr->chosen].eta;
            active_won |= is_active(tr->best[tr->chosen].method);
        }
    }
    /* Combination, in the order of choice (highest target first). */
    const hda_method *method[HDA_MAX_TARGETS];
    void *mstate[HDA_MAX_TARGETS], *patch[HDA_MAX_TARGETS];
    double span[HDA_MAX_TARGETS][2];
    int target[HDA_MAX_TARGETS], of[HDA_MAX_TARGETS];
    const char *name[HDA_MAX_TARGETS];
    int n = 0;
    for (int t = 0; t < d->ntarget && !rc; t++) {
        hda_target_result *tr = &d->result[t];
        if (tr->chosen < 0)
            continue;
        const hda_method_best *b = &tr->best[tr->chosen];
        int k = 0;
        while (d->cand_method[k] != b->method)
            k++;
        method[n] = b->method;
        mstate[n] = d->cand_state[k];
        patch[n] = d->cand[t][k].c[b->candidate].patch;
        span[n][0] = b->span[0];
        span[n][1] = b->span[1];
        target[n] = tr->mode;
        name[n] = b->method->name;
        of[n] = t;
        n++;
    }
    if (!rc)
        resolve_overlaps(d, n, span, target, name);
    if (!rc && n > 0)
        rc = build_layout(cfg, n, method, mstate, patch, (const double(*)[2])span, target,
                          &d->layout);
    if (!rc && n == 0)
        rc = hda_model_bare(cfg, &d->layout);
    for (int i = 0; !rc && i < n; i++) {
        d->patch_target[i] = of[i];
        d->result[of[i]].patch = i;
    }
    /* Re-tune the controllers from the highest target down (§3.3). */
    for (int i = 0; !rc && i < n; i++) {
        hda_patch *pt = &d->layout->patch[i];
        if (!is_active(pt->method) || !pt->method->patch_retune)
            continue;
        rc = pt->method->patch_retune(pt->method_state, pt, d->layout);
        d->retuned[d->nretuned++] = target[i];
    }
    return design_finish(d, plugins, rc, out);
}

int hda_verify_run(const hda_config *cfg, const hda_plugins *plugins, const char *datadir,
                   hda_design **out)
{
    hda_design *d;
    int rc = design_begin(cfg, plugins, datadir, 1, &d);
    if (rc)
        return rc;
    if (cfg->npatch > 64) {
        hda_design_free(d);
        return hda_error(HDA_EINPUT, "at most 64 patches can be verified");
    }
    rc = hda_model_from_config(cfg, plugins, &d->layout);
    for (int p = 0; !rc && p < d->layout->npatch; p++) {
        hda_patch *pt = &d->layout->patch[p];
        if (pt->method->patch_check)
            rc = pt->method->patch_check(pt->method_state, pt, d->layout);
    }
    /* Each patch serves its `target:`; without one, the target whose peak
     * it overlaps most. */
    for (int p = 0; !rc && p < d->layout->npatch; p++) {
        const hda_patch *pt = &d->layout->patch[p];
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
    return design_finish(d, plugins, rc, out);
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
            rc = d->cand_method[k]->propose(d->cand_state[k], &ctx, &d->target[t], &d->cand[t][k]);
    if (!rc)
        rc = hda_rules_apply(d, plugins, &ctx);
    if (rc) {
        hda_design_free(d);
        return rc;
    }
    *out = d;
    return HDA_OK;
}
