/* Material identification (THEORY §13): reads a specimen's measured
 * resonances, reduces them by ASTM E756's closed forms where the specimen is
 * a standard one, and inverts hda's own model for the layer's complex modulus
 * at each point by Newton's method (docs/identify.md derives both). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "hda/identify.h"
#include "hda/analysis.h"
#include "hda/error.h"
#include "hda/plugin.h"

/* ---- Reading the blocks ------------------------------------------------ */

/* "file:line:column: path" of n, for notes that are not errors. */
static void node_where(hda_node n, char *buf, size_t len)
{
    snprintf(buf, len, "%s:%d:%d: %s", hda_doc_file(n.doc), hda_node_line(n),
             hda_node_column(n), n.path);
}

static int read_identify_block(const hda_config *cfg, hda_identify_spec *spec)
{
    static const char *const keys[] = {"patch", "layer", "fit", NULL};
    hda_node b = hda_node_get(hda_doc_root(cfg->doc), "identify");
    spec->patch = 0;
    spec->layer = HDA_IDENTIFY_CORE;
    spec->fit = HDA_IDENTIFY_POINTWISE;
    int rc;
    if (hda_node_present(b) && (rc = hda_node_check_keys(b, keys)))
        return rc;
    long patch = 1;
    const char *layer = NULL, *fit = NULL;
    if ((rc = hda_cfg_int(b, "patch", HDA_POSITIVE, &patch)) ||
        (rc = hda_cfg_string(b, "layer", 0, &layer)) || (rc = hda_cfg_string(b, "fit", 0, &fit)))
        return rc;
    if (cfg->npatch == 0)
        return hda_error(HDA_EINPUT, "%s: the specimen has no patch: identify needs the patch "
                         "whose layer it identifies (patches: [{method: cld, ...}])",
                         hda_doc_file(cfg->doc));
    if (patch > cfg->npatch)
        return hda_node_error(hda_node_get(b, "patch"), "expected a patch number from 1 to %d, "
                              "got %ld", cfg->npatch, patch);
    spec->patch = (int)patch - 1;
    if (layer && !strcmp(layer, "free-layer"))
        spec->layer = HDA_IDENTIFY_FREE_LAYER;
    else if (layer && strcmp(layer, "core"))
        return hda_node_error(hda_node_get(b, "layer"), "expected 'core' (a sandwich's "
                              "viscoelastic core: G*) or 'free-layer' (an Oberst beam's free "
                              "layer, the cld patch's constraining layer: E*), got '%s'", layer);
    if (fit && !strcmp(fit, "constant"))
        spec->fit = HDA_IDENTIFY_CONSTANT;
    else if (fit && strcmp(fit, "pointwise"))
        return hda_node_error(hda_node_get(b, "fit"), "expected 'pointwise' (a modulus per "
                              "measured point) or 'constant' (one modulus from all the loss "
                              "factors), got '%s'", fit);
    return HDA_OK;
}

int hda_identify_point_check(const hda_config *cfg, const hda_identify_spec *spec,
                             const hda_measured *p)
{
    if (p->mode < 1 || p->mode > HDA_MAX_MODES)
        return hda_error(HDA_EINPUT, "%s: mode %d: expected a bending mode from 1 to %d",
                         p->where, p->mode, HDA_MAX_MODES);
    if (spec->fit == HDA_IDENTIFY_POINTWISE && !(p->f_hz > 0))
        return hda_error(HDA_EINPUT, "%s: missing the specimen's frequency (a pointwise fit "
                         "inverts frequency and loss factor; `identify: {fit: constant}` uses "
                         "the loss factors alone)", p->where);
    if (!(p->eta > 0) || !isfinite(p->eta))
        return hda_error(HDA_EINPUT, "%s: expected a loss factor above 0, got %g", p->where,
                         p->eta);
    if (p->bare_hz > 0 && p->f_hz > 0 && !(p->bare_hz < 10 * p->f_hz && p->f_hz < 10 * p->bare_hz))
        return hda_error(HDA_EINPUT, "%s: the bare beam's frequency %.6g Hz and the "
                         "specimen's %.6g Hz lie more than a decade apart: not the same mode",
                         p->where, p->bare_hz, p->f_hz);
    (void)cfg;
    return HDA_OK;
}

/* One item of `measured:` into *p. */
static int read_point(const hda_config *cfg, const hda_identify_spec *spec, hda_node item,
                      hda_measured *p)
{
    static const char *const keys[] = {"mode", "temperature", "bare_frequency", "frequency",
                                       "loss_factor", NULL};
    int rc;
    if ((rc = hda_node_expect_map(item, "a measured point {mode, temperature, bare_frequency, "
                                        "frequency, loss_factor}")) ||
        (rc = hda_node_check_keys(item, keys)))
        return rc;
    long mode = 0;
    memset(p, 0, sizeof *p);
    node_where(item, p->where, sizeof p->where);
    if ((rc = hda_cfg_int(item, "mode", HDA_REQUIRED | HDA_POSITIVE, &mode)))
        return rc;
    if (mode > cfg->analysis.modes)
        return hda_node_error(hda_node_get(item, "mode"), "mode %ld lies above the %d modes the "
                              "analysis computes (analysis.modes)", mode, cfg->analysis.modes);
    p->mode = (int)mode;
    if ((rc = hda_cfg_number_in(item, "temperature", HDA_RANGE_TEMPERATURE, HDA_REQUIRED,
                                &p->temp_k)) ||
        (rc = hda_cfg_number_in(item, "bare_frequency", HDA_RANGE_FREQUENCY, HDA_POSITIVE,
                                &p->bare_hz)) ||
        (rc = hda_cfg_number_in(item, "frequency", HDA_RANGE_FREQUENCY,
                                spec->fit == HDA_IDENTIFY_POINTWISE ? HDA_REQUIRED | HDA_POSITIVE
                                                                    : HDA_POSITIVE,
                                &p->f_hz)) ||
        (rc = hda_cfg_number_in(item, "loss_factor", HDA_RANGE_LOSS_FACTOR,
                                HDA_REQUIRED | HDA_POSITIVE, &p->eta)))
        return rc;
    return hda_identify_point_check(cfg, spec, p);
}

int hda_identify_spec_read(const hda_config *cfg, int want_points, hda_identify_spec *spec)
{
    memset(spec, 0, sizeof *spec);
    int rc = read_identify_block(cfg, spec);
    if (rc)
        return rc;
    snprintf(spec->source, sizeof spec->source, "%s", hda_doc_file(cfg->doc));
    hda_node list = hda_node_get(hda_doc_root(cfg->doc), "measured");
    if (!want_points) {
        if (hda_node_present(list))
            return hda_node_error(list, "the points come from --measured FILE; remove this "
                                  "block or the option");
        return HDA_OK;
    }
    if (!hda_node_present(list))
        return hda_error(HDA_EINPUT, "%s: missing required key 'measured' (a list of {mode, "
                         "temperature, bare_frequency, frequency, loss_factor}), or give "
                         "--measured FILE.csv", hda_doc_file(cfg->doc));
    if (hda_node_kind_of(list) != HDA_NODE_SEQ || hda_node_len(list) == 0)
        return hda_node_error(list, "expected a non-empty list of measured points");
    const int n = hda_node_len(list);
    if (n > HDA_MAX_MEASURED)
        return hda_node_error(list, "%d measured points: at most %d", n, HDA_MAX_MEASURED);
    for (int i = 0; i < n; i++)
        if ((rc = read_point(cfg, spec, hda_node_at(list, i), &spec->point[i])))
            return rc;
    spec->npoint = n;
    return HDA_OK;
}

/* ---- The specimen's geometry, for ASTM E756 ----------------------------- */

/* Mode r's beta*L of a uniform beam clamped-free or free-free (THEORY §10;
 * beyond the tabulated four, the asymptotes (2r - 1) pi / 2 and (2r + 1) pi / 2). */
static double beta_l(hda_bc left, hda_bc right, int r)
{
    static const double cf[] = {1.875104, 4.694091, 7.854757, 10.995541};
    static const double ff[] = {4.730041, 7.853205, 10.995608};
    if (left == HDA_BC_CLAMPED && right == HDA_BC_FREE)
        return r <= 4 ? cf[r - 1] : (2 * r - 1) * M_PI / 2;
    return r <= 3 ? ff[r - 1] : (2 * r + 1) * M_PI / 2;
}

typedef struct specimen_geometry {
    double L, h1, rho1, E1;      /* base beam */
    double h2, rho2;             /* the identified layer */
    double hc, rhoc, Ec;         /* the other layer of the patch (constraining or bond) */
    double width, patch_width;
} specimen_geometry;

/* A layer block {material, thickness} of the patch: thickness and material. */
static int patch_layer(const hda_config *cfg, hda_node patch, const char *key, int viscoelastic,
                       double *h, const hda_material **mat)
{
    hda_node n = hda_node_get(patch, key);
    int rc = hda_library_resolve(cfg->lib, hda_node_get(n, "material"), viscoelastic, mat);
    if (!rc)
        rc = hda_cfg_number_in(n, "thickness", HDA_RANGE_THICKNESS, HDA_REQUIRED, h);
    return rc;
}

/* Whether cfg's specimen is one of ASTM E756's for spec's layer: 1 and
 * *kind, or 0 with why.  The geometry is read from the cld patch's keys
 * (the plugin has validated them when the model was built). */
static int astm_standard(const hda_config *cfg, const hda_identify_spec *spec,
                         specimen_geometry *g, const char **kind, char *why, size_t len)
{
    const hda_patch_cfg *pc = &cfg->patch[spec->patch];
    const int cf = cfg->beam.bc[0] == HDA_BC_CLAMPED && cfg->beam.bc[1] == HDA_BC_FREE;
    const int ff = cfg->beam.bc[0] == HDA_BC_FREE && cfg->beam.bc[1] == HDA_BC_FREE;
    *kind = NULL;
    if (!cf && !ff)
        return snprintf(why, len, "the supports are %s-%s; ASTM E756 tests a clamped-free or "
                        "free-free beam", hda_bc_name(cfg->beam.bc[0]),
                        hda_bc_name(cfg->beam.bc[1])), 0;
    if (cfg->npatch != 1)
        return snprintf(why, len, "%d patches; the standard specimen has one treatment",
                        cfg->npatch), 0;
    if (strcmp(pc->method, "cld"))
        return snprintf(why, len, "the patch is %s, not a cld sandwich", pc->method), 0;
    if (pc->span[0] > 1e-9 || pc->span[1] < 1 - 1e-9)
        return snprintf(why, len, "the patch covers x/L %.4g to %.4g; the closed forms need "
                        "full coverage (0 to 1)", pc->span[0], pc->span[1]), 0;
    const hda_material *mv, *mc;
    double hv, hc;
    if (patch_layer(cfg, pc->node, "core", 1, &hv, &mv) ||
        patch_layer(cfg, pc->node, "constraining", 0, &hc, &mc)) {
        hda_error_clear();
        return snprintf(why, len, "the patch's layers cannot be read"), 0;
    }
    g->L = cfg->beam.length;
    g->h1 = cfg->beam.thickness;
    g->rho1 = cfg->beam.material->density;
    g->E1 = cfg->beam.material->youngs_modulus;
    g->width = cfg->beam.width;
    g->patch_width = g->width;
    if (hda_cfg_number_in(pc->node, "width", HDA_RANGE_WIDTH, 0, &g->patch_width))
        hda_error_clear();
    if (fabs(g->patch_width - g->width) > 1e-9 * g->width)
        return snprintf(why, len, "the patch is %.4g mm wide on a %.4g mm beam; the closed "
                        "forms need the full width", g->patch_width * 1e3, g->width * 1e3), 0;
    if (spec->layer == HDA_IDENTIFY_CORE) {
        g->h2 = hv;
        g->rho2 = mv->density;
        g->hc = hc;
        g->rhoc = mc->density;
        g->Ec = mc->youngs_modulus;
        if (fabs(hc - g->h1) > 1e-6 * g->h1 || fabs(mc->density - g->rho1) > 1e-6 * g->rho1 ||
            fabs(mc->youngs_modulus - g->E1) > 1e-6 * g->E1)
            return snprintf(why, len, "the constraining layer differs from the base beam "
                            "(%.4g mm, %.4g kg/m^3, %.4g GPa against %.4g mm, %.4g, %.4g); the "
                            "sandwich closed forms need two equal faces", hc * 1e3,
                            mc->density, mc->youngs_modulus / 1e9, g->h1 * 1e3, g->rho1,
                            g->E1 / 1e9), 0;
        if (cf && cfg->beam.clamp_holds != HDA_CLAMP_ALL)
            return snprintf(why, len, "the clamp holds the base beam only; a sandwich specimen "
                            "is clamped through all its layers (beam.clamp_holds: all)"), 0;
        *kind = "sandwich";
    } else {
        g->h2 = hc;
        g->rho2 = mc->density;
        g->hc = hv;
        g->rhoc = mv->density;
        if (hv > 0.05 * hc)
            return snprintf(why, len, "the bond under the free layer is %.4g mm, above 5 %% of "
                            "the layer's %.4g mm; the Oberst closed forms assume a perfect bond",
                            hv * 1e3, hc * 1e3), 0;
        *kind = "oberst";
    }
    return 1;
}

/* The base beam's modulus from its own measured frequency of mode r, as the
 * standard prescribes: E1 = 12 rho1 omega_n^2 L^4 / (h1^2 (beta L)^4). */
static double base_modulus(const hda_config *cfg, const specimen_geometry *g, int r,
                           double f_bare)
{
    const double bl = beta_l(cfg->beam.bc[0], cfg->beam.bc[1], r), w = 2 * M_PI * f_bare;
    return 12 * g->rho1 * w * w * pow(g->L, 4) / (g->h1 * g->h1 * pow(bl, 4));
}

/* Oberst beam (docs/identify.md): the layer's modulus ratio M = E2/E1 is the
 * root of M^2 T^4 + M T (beta - alpha) + 1 - alpha = 0, alpha = (f_c/f_n)^2
 * (1 + D T), beta = 4 + 6T + 4T^2; its loss factor the composite's over the
 * layer's share of the bending energy. */
static void astm_oberst(const specimen_geometry *g, double E1, const hda_measured *p,
                        hda_astm_point *a)
{
    const double T = g->h2 / g->h1, D = g->rho2 / g->rho1;
    const double ratio = p->f_hz / p->bare_hz;
    const double alpha = ratio * ratio * (1 + D * T), beta = 4 + 6 * T + 4 * T * T;
    const double disc = (alpha - beta) * (alpha - beta) - 4 * T * T * (1 - alpha);
    const double M = (alpha - beta + sqrt(fmax(disc, 0))) / (2 * T * T * T);
    if (!(disc >= 0) || !(M > 0)) {
        snprintf(a->why, sizeof a->why, "the frequency ratio %.6g gives no positive modulus "
                 "(the layer's mass outweighs its stiffness)", ratio);
        return;
    }
    const double share = M * T * (3 + 6 * T + 4 * T * T + 2 * M * T * T * T + M * M * pow(T, 4)) /
                         ((1 + M * T) * (1 + 4 * M * T + 6 * M * T * T + 4 * M * pow(T, 3) +
                                         M * M * pow(T, 4)));
    a->storage = M * E1;
    a->eta = p->eta / share;
    a->ok = 1;
}

/* Symmetric sandwich (docs/identify.md): with A = (f_s/f_n)^2 (2 + D T) B/2
 * and B = 1/(6 (1 + T)^2), the shear parameter z = g* / (k^2 + g*) is
 * 2 (A - B + i A eta_s), and G* = k^2 E1 h1 h2 z / (2 (1 - z)). */
static void astm_sandwich(const hda_config *cfg, const specimen_geometry *g, double E1,
                          const hda_measured *p, hda_astm_point *a)
{
    const double T = g->h2 / g->h1, D = g->rho2 / g->rho1;
    const double ratio = p->f_hz / p->bare_hz;
    const double B = 1 / (6 * (1 + T) * (1 + T));
    const double A = ratio * ratio * (2 + D * T) * B / 2;
    const double complex z = 2 * (A - B + I * A * p->eta);
    const double bl = beta_l(cfg->beam.bc[0], cfg->beam.bc[1], p->mode), k = bl / g->L;
    const double complex G = k * k * E1 * g->h1 * g->h2 * z / (2 * (1 - z));
    if (!(creal(G) > 0) || !(cimag(G) > 0) || !isfinite(creal(G)) || !isfinite(cimag(G))) {
        snprintf(a->why, sizeof a->why, "the frequency ratio %.6g and loss factor %.4g give "
                 "no positive modulus (A - B = %.4g)", ratio, p->eta, A - B);
        return;
    }
    a->storage = creal(G);
    a->eta = cimag(G) / creal(G);
    a->ok = 1;
}

int hda_identify_astm(const hda_config *cfg, const hda_identify_spec *spec,
                      const hda_measured *p, hda_astm_point *astm, const char **kind,
                      char *why, size_t whylen)
{
    specimen_geometry g;
    memset(astm, 0, sizeof *astm);
    if (!astm_standard(cfg, spec, &g, kind, why, whylen))
        return 0;
    if (!(p->bare_hz > 0) || !(p->f_hz > 0)) {
        snprintf(astm->why, sizeof astm->why, "the point gives no %s frequency",
                 p->bare_hz > 0 ? "specimen" : "bare beam");
        return 1;
    }
    const double E1 = base_modulus(cfg, &g, p->mode, p->bare_hz);
    if (spec->layer == HDA_IDENTIFY_CORE)
        astm_sandwich(cfg, &g, E1, p, astm);
    else
        astm_oberst(&g, E1, p, astm);
    return 1;
}

/* ---- The model with the identified layer's modulus as the unknown ------ */

/* The modulus the identified layer's terms take: a material's scaled, or a
 * constant. */
typedef struct layer_modulus {
    const hda_material *mat;
    double scale;
    double complex g;
} layer_modulus;

static int layer_modulus_fn(void *data, double f_hz, double temp_k, double complex *out)
{
    const layer_modulus *lm = data;
    if (!lm->mat) {
        *out = lm->g;
        return HDA_OK;
    }
    int rc = hda_material_modulus(lm->mat, f_hz, temp_k, out);
    *out *= lm->scale;
    return rc;
}

#define MAX_LAYER_TERMS 8

typedef struct specimen {
    hda_model *m;
    int nterm, term[MAX_LAYER_TERMS];
    hda_modulus_fn orig_fn;
    void *orig_data;
    layer_modulus lm;
    double *phi;
} specimen;

static void specimen_close(specimen *s)
{
    hda_model_free(s->m);
    free(s->phi);
    memset(s, 0, sizeof *s);
}

/* Builds cfg's model and points the identified layer's stiffness terms at
 * s->lm.  HDA_EINPUT when the patch has no such layer. */
static int specimen_open(const hda_config *cfg, const struct hda_plugins *plugins,
                         const hda_identify_spec *spec, specimen *s)
{
    memset(s, 0, sizeof *s);
    int rc = hda_model_from_config_subset(cfg, plugins, NULL, 0, &s->m);
    if (rc)
        return rc;
    const char *want = spec->layer == HDA_IDENTIFY_CORE ? "viscoelastic" : "constraining";
    for (int t = 0; t < s->m->nterm; t++) {
        const hda_layer *l = &s->m->layer[s->m->term[t].layer];
        if (l->patch != spec->patch || strcmp(l->name, want) || s->nterm == MAX_LAYER_TERMS)
            continue;
        if (!s->nterm) {
            s->orig_fn = s->m->term[t].modulus;
            s->orig_data = s->m->term[t].data;
        }
        s->term[s->nterm++] = t;
        s->m->term[t].modulus = layer_modulus_fn;
        s->m->term[t].data = &s->lm;
    }
    if (!s->nterm) {
        specimen_close(s);
        return hda_node_error(cfg->patch[spec->patch].node, "patch %d (%s) has no %s layer to "
                              "identify (identify.layer: %s needs a cld patch)",
                              spec->patch + 1, cfg->patch[spec->patch].method, want,
                              spec->layer == HDA_IDENTIFY_CORE ? "core" : "free-layer");
    }
    if (!(s->phi = malloc((size_t)s->m->ndof * sizeof *s->phi))) {
        specimen_close(s);
        return hda_error(HDA_ENOMEM, "out of memory for the specimen's modes");
    }
    return HDA_OK;
}

/* Mode r's complex-eigenvalue frequency and loss factor at temp_k with the
 * modulus s->lm holds. */
static int specimen_eval(specimen *s, int r, double temp_k, double f_guess, double *f, double *eta)
{
    double f_real;
    s->m->temperature = temp_k;
    int rc = hda_mode_at_own_frequency(s->m, r, f_guess, &f_real, s->phi);
    if (!rc)
        rc = hda_loss_complex(s->m, f_real, s->phi, f, eta, NULL);
    if (!rc && (!isfinite(*f) || !isfinite(*eta) || !(*f > 0) || !(*eta > 0)))
        rc = hda_error(HDA_ENUMERIC, "mode %d gives f = %g Hz, eta = %g", r, *f, *eta);
    return rc;
}

int hda_identify_forward(const hda_config *cfg, const struct hda_plugins *plugins,
                         const hda_identify_spec *spec, int r, double temp_k,
                         const hda_material *mat, double scale, double complex g, double f_guess,
                         double *f_hz, double *eta)
{
    specimen s;
    int rc = specimen_open(cfg, plugins, spec, &s);
    if (rc)
        return rc;
    s.lm = (layer_modulus){mat, scale, g};
    rc = specimen_eval(&s, r, temp_k, f_guess, f_hz, eta);
    specimen_close(&s);
    return rc;
}

/* ---- Newton's method on (ln storage, ln eta) -------------------------- */

/* Residuals of a point with unknowns x = (ln storage, ln eta): ln(f/f_m) and
 * ln(eta/eta_m) (the frequency's only where wanted). */
typedef struct newton_target {
    specimen *s;
    int npoint;
    const hda_measured *p; /* npoint points */
    int use_f;             /* pointwise: f and eta of one point; constant: eta of each */
    double *f_model, *eta_model;
} newton_target;

static int residuals(newton_target *t, const double x[2], double *res, int *nres)
{
    t->s->lm = (layer_modulus){NULL, 1, exp(x[0]) * (1 + I * exp(x[1]))};
    int k = 0;
    for (int i = 0; i < t->npoint; i++) {
        const hda_measured *p = &t->p[i];
        double f, eta;
        const double guess = t->f_model[i] > 0 ? t->f_model[i] : p->f_hz > 0 ? p->f_hz : p->bare_hz;
        int rc = specimen_eval(t->s, p->mode, p->temp_k, guess, &f, &eta);
        if (rc)
            return rc;
        t->f_model[i] = f;
        t->eta_model[i] = eta;
        if (t->use_f)
            res[k++] = log(f / p->f_hz);
        res[k++] = log(eta / p->eta);
    }
    *nres = k;
    return HDA_OK;
}

static double max_abs(const double *r, int n)
{
    double m = 0;
    for (int i = 0; i < n; i++)
        m = fmax(m, fabs(r[i]));
    return m;
}

static double sum_sq(const double *r, int n)
{
    double s = 0;
    for (int i = 0; i < n; i++)
        s += r[i] * r[i];
    return s;
}

/* Converged when every residual is below this: the complex eigenvalue is
 * good to about 1e-12 and the frequency iteration to 1e-9. */
#define NEWTON_TOL 1e-8
#define NEWTON_MAX_IT 40
/* The largest step in ln storage or ln eta: a factor e, so that a far start
 * cannot jump out of the model's range in one go. */
#define NEWTON_MAX_STEP 1.0

/* Gauss-Newton (Newton for two residuals) from x with finite-difference
 * Jacobians and a halving line search; fills out.  Returns HDA_OK (out->status
 * says whether it converged) or a failure of the model. */
static int newton(newton_target *t, double x[2], hda_fe_point *out)
{
    const int nmax = 2 * HDA_MAX_MEASURED;
    double *r = malloc(3 * (size_t)nmax * sizeof *r), *r1 = r + nmax, *rt = r1 + nmax;
    if (!r)
        return hda_error(HDA_ENOMEM, "out of memory for the inversion");
    int nres, rc = residuals(t, x, r, &nres), it = 0;
    out->status = HDA_ENUMERIC;
    if (rc == HDA_ENUMERIC) {
        /* The model fails at the start itself: a note, and the caller's scan. */
        snprintf(out->note, sizeof out->note, "%s", hda_errmsg());
        hda_error_clear();
        out->storage = exp(x[0]);
        out->eta = exp(x[1]);
        free(r);
        return HDA_OK;
    }
    double norm = rc ? 0 : sum_sq(r, nres);
    for (; !rc && it < NEWTON_MAX_IT; it++) {
        if (max_abs(r, nres) < NEWTON_TOL) {
            out->status = HDA_OK;
            break;
        }
        /* J by forward differences of 1e-6 in each unknown (relative 1e-6 in
         * the modulus): the residuals are smooth, good to 1e-12. */
        double J[2][2 * HDA_MAX_MEASURED];
        for (int j = 0; j < 2 && !rc; j++) {
            double xh[2] = {x[0], x[1]};
            xh[j] += 1e-6;
            int n1;
            rc = residuals(t, xh, r1, &n1);
            for (int k = 0; k < nres && !rc; k++)
                J[j][k] = (r1[k] - r[k]) / 1e-6;
        }
        if (rc)
            break;
        /* Normal equations (2 x 2): J^T J dx = -J^T r. */
        double a = 0, b = 0, c = 0, g0 = 0, g1 = 0;
        for (int k = 0; k < nres; k++) {
            a += J[0][k] * J[0][k];
            b += J[0][k] * J[1][k];
            c += J[1][k] * J[1][k];
            g0 -= J[0][k] * r[k];
            g1 -= J[1][k] * r[k];
        }
        const double det = a * c - b * b;
        if (!(fabs(det) > 1e-14 * (a * c + 1e-300))) {
            snprintf(out->note, sizeof out->note, "the measured values do not determine both "
                     "unknowns here (singular Jacobian at G' = %.4g Pa, eta = %.4g)",
                     exp(x[0]), exp(x[1]));
            break;
        }
        double dx[2] = {(c * g0 - b * g1) / det, (a * g1 - b * g0) / det};
        const double big = fmax(fabs(dx[0]), fabs(dx[1]));
        if (big > NEWTON_MAX_STEP) {
            dx[0] *= NEWTON_MAX_STEP / big;
            dx[1] *= NEWTON_MAX_STEP / big;
        }
        /* Halve the step until the residual falls (at most 12 times). */
        int accepted = 0;
        double step = 0;
        for (int h = 0; h < 12 && !rc && !accepted; h++) {
            double xt[2] = {x[0] + dx[0], x[1] + dx[1]};
            int nt;
            rc = residuals(t, xt, rt, &nt);
            if (rc == HDA_ENUMERIC) {
                /* The model failed at this trial modulus (a complex
                 * eigenvalue that did not settle): a shorter step. */
                hda_error_clear();
                rc = HDA_OK;
                dx[0] /= 2;
                dx[1] /= 2;
                continue;
            }
            if (!rc && sum_sq(rt, nt) < norm) {
                x[0] = xt[0];
                x[1] = xt[1];
                memcpy(r, rt, (size_t)nt * sizeof *r);
                norm = sum_sq(r, nres);
                accepted = 1;
                step = max_abs(dx, 2);
            }
            dx[0] /= 2;
            dx[1] /= 2;
        }
        if (!rc && accepted && nres > 2 && step < 1e-10) {
            /* A least-squares fit (more residuals than unknowns) has
             * converged when its step vanishes, not its residual. */
            out->status = HDA_OK;
            it++;
            break;
        }
        if (!rc && !accepted) {
            /* A least-squares fit ends here at its minimum; an exact one
             * has no minimum above zero: a stall. */
            if (nres > 2 && max_abs(dx, 2) < 1e-9) {
                out->status = HDA_OK;
            } else {
                snprintf(out->note, sizeof out->note, "no step lowers the residual %.3g at G' = "
                         "%.4g Pa, eta = %.4g: no modulus reproduces the measured values",
                         max_abs(r, nres), exp(x[0]), exp(x[1]));
            }
            break;
        }
    }
    if (!rc && it == NEWTON_MAX_IT && out->status != HDA_OK)
        snprintf(out->note, sizeof out->note, "not converged in %d iterations (residual %.3g)",
                 NEWTON_MAX_IT, max_abs(r, nres));
    if (!rc) {
        out->storage = exp(x[0]);
        out->eta = exp(x[1]);
        out->iterations = it;
        out->residual = max_abs(r, nres);
        if (out->status == HDA_OK)
            out->note[0] = '\0';
    }
    free(r);
    return rc;
}

/* A start for point p: ASTM's estimate, else the config's own material for
 * the layer at the measured frequency, else 1 MPa (scaled to a Young's
 * modulus for a free layer) and eta = 0.5. */
static void start_of(const specimen *s, const hda_identify_spec *spec, const hda_measured *p,
                     const hda_astm_point *astm, double x[2])
{
    if (astm && astm->ok) {
        x[0] = log(astm->storage);
        x[1] = log(astm->eta);
        return;
    }
    double complex g;
    const double f = p->f_hz > 0 ? p->f_hz : p->bare_hz > 0 ? p->bare_hz : 100;
    if (s->orig_fn(s->orig_data, f, p->temp_k, &g) == HDA_OK && creal(g) > 0 && cimag(g) > 0 &&
        isfinite(creal(g)) && isfinite(cimag(g))) {
        x[0] = log(creal(g));
        x[1] = log(cimag(g) / creal(g));
        return;
    }
    hda_error_clear();
    x[0] = log(spec->layer == HDA_IDENTIFY_CORE ? 1e6 : 3e6);
    x[1] = log(0.5);
}

/* Where a point did not converge from its start, a scan over decades of the
 * storage modulus (100 Pa to 10 GPa) at the start's eta picks the start
 * with the smallest residual, and Newton runs again from there. */
static int scan_start(newton_target *t, double x[2])
{
    double best = HUGE_VAL, r[2 * HDA_MAX_MEASURED], x0 = x[0];
    for (int d = 2; d <= 10; d++) {
        double xt[2] = {d * log(10.0), x[1]};
        int n;
        int rc = residuals(t, xt, r, &n);
        if (rc == HDA_ENOMEM)
            return rc;
        if (rc) {
            hda_error_clear();
            continue;
        }
        if (sum_sq(r, n) < best) {
            best = sum_sq(r, n);
            x0 = xt[0];
        }
    }
    x[0] = x0;
    return HDA_OK;
}

static int invert(newton_target *t, double x[2], hda_fe_point *out)
{
    int rc = newton(t, x, out);
    if (!rc && out->status != HDA_OK) {
        hda_fe_point again = {0};
        const int it = out->iterations;
        if (!(rc = scan_start(t, x)) && !(rc = newton(t, x, &again)) && again.status == HDA_OK) {
            again.iterations += it;
            *out = again;
        }
    }
    return rc;
}

/* The constant fit: one modulus for every point's loss factor. */
static int run_constant(specimen *s, const hda_identify_spec *spec, hda_identify_result *res)
{
    if (spec->npoint < 2)
        return hda_error(HDA_EINPUT, "%s: a constant fit has two unknowns (G' and eta) and "
                         "needs at least two measured loss factors, got %d", spec->source,
                         spec->npoint);
    double f_model[HDA_MAX_MEASURED] = {0}, eta_model[HDA_MAX_MEASURED] = {0};
    newton_target t = {s, spec->npoint, spec->point, 0, f_model, eta_model};
    double x[2];
    start_of(s, spec, &spec->point[0], &res->astm[0], x);
    hda_fe_point common = {0};
    int rc = invert(&t, x, &common);
    for (int i = 0; !rc && i < spec->npoint; i++) {
        res->fe[i] = common;
        res->fe[i].f_model = f_model[i];
        res->fe[i].eta_model = eta_model[i];
        if (common.status != HDA_OK)
            snprintf(res->fe[i].note, sizeof res->fe[i].note, "%.255s: %.300s",
                     spec->point[i].where, common.note);
    }
    res->nfailed = !rc && common.status != HDA_OK ? spec->npoint : 0;
    return rc;
}

/* The pointwise inversion of point i into res->fe[i]; a point that does not
 * converge gets a located note and counts in res->nfailed. */
static int run_point(specimen *s, const hda_identify_spec *spec, int i, hda_identify_result *res)
{
    double f_model = 0, eta_model = 0, x[2];
    newton_target t = {s, 1, &spec->point[i], 1, &f_model, &eta_model};
    start_of(s, spec, &spec->point[i], &res->astm[i], x);
    hda_fe_point *fe = &res->fe[i];
    int rc = invert(&t, x, fe);
    if (rc == HDA_ENUMERIC) {
        /* The model itself failed at some trial modulus: a note on the
         * point, not the end of the run. */
        snprintf(fe->note, sizeof fe->note, "%s", hda_errmsg());
        hda_error_clear();
        fe->status = HDA_ENUMERIC;
        rc = HDA_OK;
    }
    if (rc)
        return rc;
    fe->f_model = f_model;
    fe->eta_model = eta_model;
    if (fe->status != HDA_OK) {
        char note[sizeof fe->note];
        snprintf(note, sizeof note, "%.255s: mode %d at %.4g degC: %.300s", spec->point[i].where,
                 spec->point[i].mode, spec->point[i].temp_k - 273.15, fe->note);
        memcpy(fe->note, note, sizeof note);
        res->nfailed++;
    }
    return HDA_OK;
}

int hda_identify_run(const hda_config *cfg, const struct hda_plugins *plugins,
                     const hda_identify_spec *spec, hda_identify_result *res)
{
    memset(res, 0, sizeof *res);
    res->npoint = spec->npoint;
    specimen s;
    int rc = specimen_open(cfg, plugins, spec, &s);
    if (rc)
        return rc;
    const hda_material *mat;
    double h;
    if (!patch_layer(cfg, cfg->patch[spec->patch].node,
                     spec->layer == HDA_IDENTIFY_CORE ? "core" : "constraining",
                     spec->layer == HDA_IDENTIFY_CORE, &h, &mat))
        res->density = mat->density;
    hda_error_clear();
    for (int i = 0; i < spec->npoint; i++) {
        const char *kind = NULL;
        if (hda_identify_astm(cfg, spec, &spec->point[i], &res->astm[i], &kind,
                              res->not_standard, sizeof res->not_standard))
            res->standard = kind;
        else
            snprintf(res->astm[i].why, sizeof res->astm[i].why, "not a standard specimen");
    }
    if (spec->fit == HDA_IDENTIFY_CONSTANT)
        rc = run_constant(&s, spec, res);
    for (int i = 0; spec->fit == HDA_IDENTIFY_POINTWISE && !rc && i < spec->npoint; i++)
        rc = run_point(&s, spec, i, res);
    specimen_close(&s);
    return rc;
}
