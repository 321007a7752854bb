/* The `tmd` example method: a tuned mass damper, a point mass on a spring and
 * a dashpot attached at one x of the beam, with one DOF of its own (the
 * plugin guide's chapter "A point device: the tuned mass damper"). */
#include <complex.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "hda/plugin.h"

#define TMD_VERSION "1.0.0"
#define TMD_PI 3.14159265358979323846

typedef struct tmd_state {
    const hda_host *host;
} tmd_state;

/* One absorber.  k and c are given, or set by tuning to mode `tune` in
 * patch_check (Den Hartog's optimum for the mass ratio to that mode). */
typedef struct tmd_patch {
    const hda_host *host;
    hda_node node, at_node; /* the patch and its `at:`, for messages */
    double mass;            /* kg */
    double k, c;            /* N/m, N*s/m */
    int tune;               /* bending mode tuned to, 0: k and c given */
    double at;              /* x/L */
    hda_field_kind kind[1]; /* its one DOF moves transversely */
    /* From tuning: the bare beam's mode (without the absorber's spring). */
    double f_mode, modal_mass, ratio;
    double phi_io; /* phi(force_at) phi(response_at) of that mode, m^2/kg */
} tmd_patch;

/* The host slots this plugin calls, the last of them in table order being
 * node_dof: a host whose table is shorter is refused at load time. */
#define TMD_HOST_NEEDS (offsetof(hda_host, node_dof) + sizeof((hda_host *)0)->node_dof)

static int tmd_init(const hda_host *host, void **state)
{
    *state = NULL;
    if (!host || host->abi != HDA_ABI_VERSION || host->size < TMD_HOST_NEEDS)
        return host && host->error ? host->error(HDA_EPLUGIN, "tmd: the host's service table "
                                                 "lacks what this plugin needs (ABI %d)",
                                                 HDA_ABI_VERSION)
                                   : HDA_EPLUGIN;
    tmd_state *s = malloc(sizeof *s);
    if (!s)
        return host->error(HDA_ENOMEM, "tmd: out of memory");
    s->host = host;
    *state = s;
    return HDA_OK;
}

static void tmd_fini(void *state) { free(state); }

static tmd_patch *patch_new(const hda_host *h)
{
    tmd_patch *p = calloc(1, sizeof *p);
    if (p) {
        p->host = h;
        p->kind[0] = HDA_FIELD_TRANSVERSE;
    }
    return p;
}

/* ---- The config block -------------------------------------------------- */

/* Reads {method: tmd, at, mass, tune | stiffness and damping}.  Every error
 * goes through the host, so it names file:line:column and the key. */
static int tmd_patch_parse(void *state, const hda_config *cfg, hda_node node, void **out)
{
    static const char *const keys[] = {"method", "at", "target", "mass", "tune",
                                       "stiffness", "damping", NULL};
    const hda_host *h = ((tmd_state *)state)->host;
    *out = NULL;
    int rc = h->node_check_keys(node, keys);
    if (rc)
        return rc;
    tmd_patch *p = patch_new(h);
    if (!p)
        return h->error(HDA_ENOMEM, "tmd: out of memory reading a patch");
    p->node = node;
    p->at_node = h->node_get(node, "at");
    const int tuned = h->node_kind(h->node_get(node, "tune")) != HDA_NODE_NONE;
    const int given = h->node_kind(h->node_get(node, "stiffness")) != HDA_NODE_NONE ||
                      h->node_kind(h->node_get(node, "damping")) != HDA_NODE_NONE;
    long mode = 0;
    if ((rc = h->cfg_number(node, "mass", HDA_DIM_MASS, HDA_REQUIRED | HDA_POSITIVE, &p->mass)))
        goto fail;
    if (tuned == given) {
        rc = h->node_error(node, "give either 'tune: MODE' (Den Hartog's optimum for that "
                           "bending mode) or 'stiffness' and 'damping', not %s",
                           tuned ? "both" : "neither");
        goto fail;
    }
    if (tuned) {
        if ((rc = h->cfg_int(node, "tune", HDA_POSITIVE, &mode)))
            goto fail;
        if (mode > cfg->analysis.modes) {
            rc = h->node_error(h->node_get(node, "tune"), "expected a mode from 1 to %d "
                               "(analysis.modes)", cfg->analysis.modes);
            goto fail;
        }
        p->tune = (int)mode;
    } else if ((rc = h->cfg_number(node, "stiffness", HDA_DIM_STIFFNESS,
                                   HDA_REQUIRED | HDA_POSITIVE, &p->k)) ||
               (rc = h->cfg_number(node, "damping", HDA_DIM_DAMPING, HDA_REQUIRED, &p->c))) {
        goto fail;
    } else if (!(p->c >= 0)) {
        rc = h->node_error(h->node_get(node, "damping"), "expected a damping >= 0 N*s/m");
        goto fail;
    }
    *out = p;
    return HDA_OK;
fail:
    free(p);
    return rc;
}

static void tmd_patch_free(void *state, void *patch) { free(patch); }

static int tmd_patch_dofs(void *state, void *patch, int *n, const hda_field_kind **kinds)
{
    tmd_patch *p = patch;
    *n = 1;
    *kinds = p->kind;
    return HDA_OK;
}

/* ---- Assembly ------------------------------------------------------------ */

/* The spring and dashpot as one complex stiffness k + i omega c. */
static int tmd_modulus(void *data, double f_hz, double temp_k, double complex *out)
{
    const tmd_patch *p = data;
    *out = p->k + I * (2 * TMD_PI * f_hz) * p->c;
    return HDA_OK;
}

/* The absorber's mass on its own DOF z, and the spring between z and the
 * beam's w at the node: k [1 -1; -1 1] on (w, z). */
static int tmd_patch_assemble(void *state, hda_patch *patch, hda_build *b)
{
    const hda_host *h = ((tmd_state *)state)->host;
    tmd_patch *p = patch->state;
    const hda_model *m = h->build_model(b);
    p->at = patch->span[0];
    int node, z, layer, term, rc;
    if ((rc = h->build_node(b, &node)) || (rc = h->build_own_dof(b, 0, &z)))
        return rc;
    const int w = h->node_dof(m, node, HDA_SLOT_W);
    if (w < 0)
        return h->node_error(p->at_node, "x/L %g lies on a support, which holds w: an "
                             "absorber there does nothing", p->at);
    const int dofs[2] = {w, z};
    const double spring[4] = {1, -1, -1, 1};
    if ((rc = h->build_layer(b, "tmd-spring", 1, &layer)) ||
        (rc = h->build_term(b, layer, tmd_modulus, p, &term)) ||
        (rc = h->build_add_dofs(b, term, 2, dofs, spring)) ||
        (rc = h->build_add_dofs(b, -1, 1, &z, &p->mass)))
        return rc;
    return h->build_mass(b, p->mass);
}

/* ---- Tuning and the figure of merit -------------------------------------- */

/* Mode r of the beam without the absorber's spring (the mass then hangs
 * free, a rigid mode of its own that decouples): its frequency, modal mass
 * at the absorber (1 / phi(x)^2 of the mass-normalised mode) and its values
 * at x_in and x_out (m).  Restores k and c. */
static int bare_mode(tmd_patch *p, const hda_patch *patch, const hda_model *m, int r,
                     double x_in, double x_out, double *f, double *modal_mass, double *phi_io)
{
    const hda_host *h = p->host;
    const double k = p->k, c = p->c;
    p->k = p->c = 0;
    hda_modes *md = NULL;
    int rc = h->modes_solve(m, 100.0, r, &md);
    p->k = k;
    p->c = c;
    if (rc)
        return rc;
    int idx = -1;
    for (int i = 0, seen = 0; i < md->n && idx < 0; i++)
        if (md->kind[i] == HDA_MODE_BENDING && ++seen == r)
            idx = i;
    const double *phi = idx >= 0 ? md->phi + (size_t)idx * md->ndof : NULL;
    double *v = phi ? malloc((size_t)m->ndof * sizeof *v) : NULL;
    if (!v) {
        h->modes_free(md);
        return phi ? h->error(HDA_ENOMEM, "tmd: out of memory") : h->error(HDA_ENUMERIC,
                     "tmd: the model has no bending mode %d", r);
    }
    double pin = 0, pout = 0, pat = 0;
    h->point_force(m, x_in, v);
    for (int i = 0; i < m->ndof; i++)
        pin += v[i] * phi[i];
    h->point_force(m, x_out, v);
    for (int i = 0; i < m->ndof; i++)
        pout += v[i] * phi[i];
    h->point_force(m, patch->span[0] * m->beam.length, v);
    for (int i = 0; i < m->ndof; i++)
        pat += v[i] * phi[i];
    *f = md->freq_hz[idx];
    *modal_mass = pat != 0 ? 1.0 / (pat * pat) : INFINITY;
    *phi_io = pin * pout;
    free(v);
    h->modes_free(md);
    return isfinite(*modal_mass) ? HDA_OK
                                 : h->node_error(p->at_node, "mode %d does not move at x/L %g: "
                                                 "an absorber there cannot damp it", r, p->at);
}

/* Den Hartog's optimum for mass ratio mu to mode `tune`: the absorber tuned
 * to f / (1 + mu) with damping ratio sqrt(3 mu / (8 (1 + mu)^3)). */
static int tmd_patch_check(void *state, hda_patch *patch, const hda_model *m)
{
    tmd_patch *p = patch->state;
    if (!p->tune)
        return HDA_OK;
    const double L = m->beam.length;
    const double x_in = m->cfg ? m->cfg->analysis.force_at * L : 0;
    const double x_out = m->cfg ? m->cfg->analysis.response_at * L : 0;
    int rc = bare_mode(p, patch, m, p->tune, x_in, x_out, &p->f_mode, &p->modal_mass,
                       &p->phi_io);
    if (rc)
        return rc;
    const double mu = p->mass / p->modal_mass;
    const double wa = 2 * TMD_PI * p->f_mode / (1 + mu);
    const double zeta = sqrt(3 * mu / (8 * pow(1 + mu, 3)));
    p->ratio = mu;
    p->k = p->mass * wa * wa;
    p->c = 2 * zeta * p->mass * wa;
    return HDA_OK;
}

/* The receptance x_in -> x_out of a model with its loops closed, one
 * factorisation workspace for every frequency of a search. */
typedef struct frf_probe {
    const hda_host *h;
    hda_frf_ws *ws;
    double *F, *r;          /* load and output vectors, ndof */
    double complex *u;
    int n;
} frf_probe;

static int probe_mag(void *data, double f_hz, double *mag)
{
    frf_probe *q = data;
    for (int i = 0; i < q->n; i++)
        q->u[i] = q->F[i];
    int rc = q->h->frf_solve(q->ws, f_hz, 1, q->u, q->u);
    double complex H = 0;
    for (int i = 0; i < q->n; i++)
        H += q->r[i] * q->u[i];
    *mag = cabs(H);
    return rc;
}

/* The largest |H| of force_at -> response_at in [f_lo, f_hi] into *peak; at
 * an edge of the band when it lies there. */
static int response_peak(const hda_host *h, const hda_model *m, double f_lo, double f_hi,
                         double *peak)
{
    const double L = m->beam.length;
    frf_probe q = {h, NULL, malloc((size_t)m->ndof * sizeof(double)),
                   malloc((size_t)m->ndof * sizeof(double)),
                   malloc((size_t)m->ndof * sizeof(double complex)), m->ndof};
    int rc = q.F && q.r && q.u ? h->frf_ws_new(m, &q.ws) : h->error(HDA_ENOMEM, "tmd: out of memory");
    if (!rc) {
        h->point_force(m, m->cfg->analysis.force_at * L, q.F);
        h->point_force(m, m->cfg->analysis.response_at * L, q.r); /* w(x) = r . u */
        hda_half_power hp;
        rc = h->peak_search(probe_mag, &q, f_lo, f_hi, 48, &hp);
        if (rc == HDA_ENUMERIC) /* the largest value at an edge of the band: take it */
            rc = HDA_OK;
        *peak = hp.peak;
    }
    if (q.ws)
        h->frf_ws_free(q.ws);
    free(q.F);
    free(q.r);
    free(q.u);
    return rc;
}

/* The peak-equivalent loss factor: the eta a single mode would need for its
 * receptance force_at -> response_at to peak as low as the highest peak of
 * the damped response in the target's band, |phi(x_in) phi(x_out)| /
 * (omega^2 max|H|) with the bare mode's values.  Half-power eta means
 * nothing on the two peaks an absorber splits a mode into; this compares
 * with it on a single peak, where both agree to first order in eta. */
static int tmd_figure_of_merit(void *state, hda_patch *patch, const hda_model *m,
                               const hda_design_target *target, double *merit)
{
    tmd_patch *p = patch->state;
    const hda_host *h = p->host;
    const double L = m->beam.length;
    /* The bare mode: patch_check's, when it tuned to this one. */
    double f = p->f_mode, modal_mass, phi_io = p->phi_io, peak = 0;
    int rc = p->tune == target->mode && f > 0
                 ? HDA_OK
                 : bare_mode(p, patch, m, target->mode, m->cfg->analysis.force_at * L,
                             m->cfg->analysis.response_at * L, &f, &modal_mass, &phi_io);
    if (!rc)
        rc = response_peak(h, m, target->band[0], target->band[1], &peak);
    if (rc)
        return rc;
    const double w = 2 * TMD_PI * f;
    *merit = fabs(phi_io) / (w * w * peak);
    return isfinite(*merit) ? HDA_OK
                            : h->error(HDA_ENUMERIC, "tmd: the response does not move at the "
                                       "response point in mode %d's band", target->mode);
}

/* ---- Reports, layouts, design ---------------------------------------------- */

/* Prints through the host's checked printf, which refuses a number that is
 * not finite (the command then fails instead of printing it). */
static int put(const hda_host *h, FILE *out, const char *key, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int rc = h->vprint(out, key, fmt, ap);
    va_end(ap);
    return rc;
}

static int tmd_patch_report(void *state, hda_patch *patch, const hda_model *m, FILE *out,
                            int json)
{
    const tmd_patch *p = patch->state;
    const hda_host *h = p->host;
    const double fa = sqrt(p->k / p->mass) / (2 * TMD_PI);
    const double zeta = p->c / (2 * sqrt(p->k * p->mass));
    int rc;
    if (json) {
        rc = put(h, out, "tmd", "\"mass_kg\": %.6g, \"stiffness_n_per_m\": %.6g, "
                 "\"damping_ns_per_m\": %.6g, \"tuned_hz\": %.6g, \"damping_ratio\": %.6g",
                 p->mass, p->k, p->c, fa, zeta);
        if (!rc && p->tune)
            rc = put(h, out, "tmd", ", \"tune_mode\": %d, \"mode_hz\": %.9g, "
                     "\"modal_mass_kg\": %.9g, \"mass_ratio\": %.6g", p->tune, p->f_mode,
                     p->modal_mass, p->ratio);
        return rc;
    }
    rc = put(h, out, "tmd", "  absorber %.2f g on %.4g N/m and %.4g N*s/m: tuned to %.3f Hz, "
             "damping ratio %.4f\n", 1e3 * p->mass, p->k, p->c, fa, zeta);
    if (!rc && p->tune)
        rc = put(h, out, "tmd", "  Den Hartog's optimum for mode %d (%.3f Hz, modal mass "
                 "%.4g g at x/L %.3f): mass ratio %.4f\n", p->tune, p->f_mode,
                 1e3 * p->modal_mass, p->at, p->ratio);
    return rc;
}

static int tmd_patch_write(void *state, void *patch, FILE *out, int indent)
{
    const tmd_patch *p = patch;
    fprintf(out, "%*smass: %.17g kg\n", indent, "", p->mass);
    if (p->tune)
        fprintf(out, "%*stune: %d\n", indent, "", p->tune);
    else
        fprintf(out, "%*sstiffness: %.17g N/m\n%*sdamping: %.17g N*s/m\n", indent, "", p->k,
                indent, "", p->c);
    return ferror(out) ? HDA_EINPUT : HDA_OK;
}

static int tmd_patch_describe(void *state, void *patch, char *buf, size_t len)
{
    const tmd_patch *p = patch;
    snprintf(buf, len, "absorber %.2f g tuned to mode %d (mass ratio %.3f)", 1e3 * p->mass,
             p->tune, p->ratio);
    return HDA_OK;
}

/* Two absorbers per target, at the node where the bare mode moves most:
 * mass ratios of 2 % and 5 % of the modal mass there, within the budget. */
static int tmd_propose(void *state, const hda_rule_ctx *ctx, const hda_design_target *target,
                       hda_candidates *out)
{
    const hda_host *h = ((tmd_state *)state)->host;
    const hda_model *bare = ctx->bare;
    hda_modes *md = NULL;
    int rc = h->modes_solve(bare, 100.0, target->mode, &md);
    if (rc)
        return rc;
    int idx = -1;
    for (int i = 0, seen = 0; i < md->n && idx < 0; i++)
        if (md->kind[i] == HDA_MODE_BENDING && ++seen == target->mode)
            idx = i;
    double best = 0, x_best = 0;
    for (int i = 0; idx >= 0 && i <= bare->ne; i++) {
        int w = h->node_dof(bare, i, HDA_SLOT_W);
        double v = w >= 0 ? fabs(md->phi[(size_t)idx * md->ndof + w]) : 0;
        if (v > best) {
            best = v;
            x_best = bare->x[i] / bare->beam.length;
        }
    }
    h->modes_free(md);
    if (!(best > 0)) {
        snprintf(out->why, sizeof out->why, "mode %d moves nowhere on the beam", target->mode);
        return HDA_OK;
    }
    const double modal_mass = 1.0 / (best * best), ratio[2] = {0.02, 0.05};
    for (int k = 0; k < 2 && !rc; k++) {
        double mass = ratio[k] * modal_mass;
        if (target->budget_kg > 0 && mass > target->budget_kg)
            mass = target->budget_kg;
        tmd_patch *p = patch_new(h);
        if (!p)
            return h->error(HDA_ENOMEM, "tmd: out of memory proposing");
        p->mass = mass;
        p->tune = target->mode;
        p->at = x_best;
        char summary[128];
        snprintf(summary, sizeof summary, "absorber %.2f g at x/L %.3f", 1e3 * mass, x_best);
        const double span[2] = {x_best, x_best};
        rc = h->candidates_add(out, p, span, mass, summary, tmd_patch_free, state);
        if (mass < ratio[k] * modal_mass)
            break; /* the budget caps both */
    }
    return rc;
}

static const hda_method tmd_method = {
    .abi = HDA_ABI_VERSION,
    .size = sizeof(hda_method),
    .name = "tmd",
    .version = TMD_VERSION,
    .summary = "Tuned mass damper: a point mass on a spring and dashpot at one x",
    .init = tmd_init,
    .fini = tmd_fini,
    .patch_parse = tmd_patch_parse,
    .patch_free = tmd_patch_free,
    .patch_assemble = tmd_patch_assemble,
    .patch_write = tmd_patch_write,
    .patch_check = tmd_patch_check,
    .patch_report = tmd_patch_report,
    .flags = HDA_METHOD_POINT | HDA_METHOD_CONCURRENT,
    .propose = tmd_propose,
    .patch_describe = tmd_patch_describe,
    .patch_dofs = tmd_patch_dofs,
    .figure_of_merit = tmd_figure_of_merit,
    .merit_name = "peak-equivalent loss factor",
};

HDA_PLUGIN_DECLARE("tmd");

const hda_method *hda_plugin_entry(void) { return &tmd_method; }
