/* Supports through a config alone: every pair of end kinds against the
 * Euler-Bernoulli characteristic equation, the simply supported sandwich
 * (pinned-roller) against its closed form (THEORY §10), clamp_holds on a
 * cantilever sandwich, and a seeded family of beams with and without a CLD
 * patch at an end. */
#include <complex.h>
#include <stdint.h>
#include <string.h>
#include "hda/hda.h"
#include "unit.h"

static hda_plugins plugins;

static const hda_bc kinds[5] = {HDA_BC_CLAMPED, HDA_BC_PINNED, HDA_BC_ROLLER, HDA_BC_FREE,
                                HDA_BC_SLIDING};

/* ---- Helpers ---------------------------------------------------------- */

/* Loads yaml (named t.yaml) with the shipped library and builds its model
 * through the plugins; NULL (and a message) on failure.  The caller frees
 * both. */
static hda_model *build(const char *yaml, hda_config **cfg)
{
    hda_model *m = NULL;
    int rc = hda_config_load_string(yaml, "t.yaml", unit_datadir(), cfg);
    if (!rc)
        rc = hda_model_from_config(*cfg, &plugins, &m);
    if (rc)
        fprintf(stderr, "  model failed: %s\n  config:\n%s\n", hda_errmsg(), yaml);
    CU_ASSERT_EQUAL(rc, HDA_OK);
    return m;
}

/* Mode r's complex-eigenvalue frequency and loss factor. */
static int complex_mode(const hda_model *m, int r, double *f, double *eta)
{
    double *phi = malloc((size_t)m->ndof * sizeof *phi), f_real;
    int rc = phi ? hda_mode_at_own_frequency(m, r, 0, &f_real, phi) : HDA_ENOMEM;
    if (!rc)
        rc = hda_loss_complex(m, f_real, phi, f, eta, NULL);
    if (rc)
        fprintf(stderr, "  mode %d failed: %s\n", r, hda_errmsg());
    free(phi);
    return rc;
}

/* Which of w, w', w'', w''' (bits 0-3) support bc sets to zero in bending. */
static unsigned bending_conditions(hda_bc bc)
{
    switch (bc) {
    case HDA_BC_CLAMPED: return 1u | 2u;
    case HDA_BC_PINNED:
    case HDA_BC_ROLLER: return 1u | 4u;
    case HDA_BC_SLIDING: return 2u | 8u;
    case HDA_BC_FREE: return 4u | 8u;
    }
    return 0;
}

/* det of the 4 x 4 end conditions on w = A cosh bx + B sinh bx + C cos bx +
 * D sin bx at beta L = bl, divided by cosh(bl) to stay bounded. */
static double char_det(hda_bc left, hda_bc right, double bl)
{
    double a[4][4];
    int row = 0;
    for (int end = 0; end < 2; end++) {
        const double s = end ? bl : 0.0;
        const double ch = cosh(s) / cosh(bl), sh = sinh(s) / cosh(bl), c = cos(s), sn = sin(s);
        /* derivative k of (cosh, sinh, cos, sin), in units of beta^k */
        const double d[4][4] = {{ch, sh, c, sn}, {sh, ch, -sn, c}, {ch, sh, -c, -sn},
                                {sh, ch, sn, -c}};
        unsigned cond = bending_conditions(end ? right : left);
        for (int k = 0; k < 4; k++)
            if (cond & (1u << k))
                memcpy(a[row++], d[k], sizeof a[0]);
    }
    /* Gaussian elimination with partial pivoting */
    double det = 1.0;
    for (int j = 0; j < 4; j++) {
        int p = j;
        for (int i = j + 1; i < 4; i++)
            if (fabs(a[i][j]) > fabs(a[p][j]))
                p = i;
        if (a[p][j] == 0.0)
            return 0.0;
        if (p != j) {
            for (int k = 0; k < 4; k++) {
                double t = a[j][k];
                a[j][k] = a[p][k];
                a[p][k] = t;
            }
            det = -det;
        }
        det *= a[j][j];
        for (int i = j + 1; i < 4; i++) {
            double f = a[i][j] / a[j][j];
            for (int k = j; k < 4; k++)
                a[i][k] -= f * a[j][k];
        }
    }
    return det;
}

/* The first n elastic beta L of a bare beam with supports left-right, from
 * the characteristic equation by scanning and bisection. */
static void exact_betaL(hda_bc left, hda_bc right, int n, double *bl)
{
    int got = 0;
    const double step = 1e-3;
    double a = 0.3, fa = char_det(left, right, a);
    while (got < n) {
        double b = a + step, fb = char_det(left, right, b);
        if (fa * fb < 0) {
            double lo = a, hi = b, flo = fa;
            for (int it = 0; it < 100; it++) {
                double mid = 0.5 * (lo + hi), fm = char_det(left, right, mid);
                if ((fm < 0) == (flo < 0)) {
                    lo = mid;
                    flo = fm;
                } else {
                    hi = mid;
                }
            }
            bl[got++] = 0.5 * (lo + hi);
        }
        a = b;
        fa = fb;
    }
}

/* Rigid modes a bare beam with supports left-right keeps: w = a + b x where
 * the ends allow it, plus the axial translation when no end holds u_b. */
static int expected_rigid(hda_bc left, hda_bc right)
{
    const hda_bc e[2] = {left, right};
    int holds_w = 0, holds_slope = 0, holds_u = 0;
    for (int k = 0; k < 2; k++) {
        unsigned fixed = hda_bc_fixed_slots(e[k], HDA_CLAMP_BASE);
        holds_w += (fixed >> HDA_SLOT_W) & 1u;
        holds_slope += (fixed >> HDA_SLOT_THETA) & 1u;
        holds_u += (fixed >> HDA_SLOT(HDA_F_UB)) & 1u;
    }
    /* Each end holding w is one condition on (a, b); held slopes, at one
     * end or both, are the one condition b = 0. */
    const int conditions = holds_w + (holds_slope > 0);
    return 2 - (conditions < 2 ? conditions : 2) + (holds_u == 0);
}

/* A small deterministic generator (xorshift64*), so a seed reproduces a case. */
static uint64_t rng_state;
static double uniform(double lo, double hi)
{
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    const double u = (double)((rng_state * 2685821657736338717ull) >> 11) * 0x1.0p-53;
    return lo + (hi - lo) * u;
}

/* ---- Bare beams ------------------------------------------------------- */

static void test_all_pairs_bare(void)
{
    char yaml[512];
    for (int l = 0; l < 5; l++)
        for (int r = 0; r < 5; r++) {
            snprintf(yaml, sizeof yaml,
                     "hda: 1\n"
                     "beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm,\n"
                     "       material: {youngs_modulus: 70 GPa, density: 2700, loss_factor: 0},\n"
                     "       boundary: %s-%s}\n"
                     "mesh: {elements: 80}\n"
                     "analysis: {force_at: 0.31, response_at: 0.77}\n",
                     hda_bc_name(kinds[l]), hda_bc_name(kinds[r]));
            hda_config *cfg = NULL;
            hda_model *m = build(yaml, &cfg);
            hda_modes *md = NULL;
            CU_ASSERT_FATAL(m && hda_modes_solve(m, 100.0, 4, &md) == HDA_OK);
            double bl[4];
            exact_betaL(kinds[l], kinds[r], 4, bl);
            const double EI = 70e9 * 0.040 * pow(0.002, 3) / 12, rA = 2700 * 0.040 * 0.002;
            int rigid = 0;
            for (int i = 0; i < md->n; i++)
                rigid += md->kind[i] == HDA_MODE_RIGID;
            if (rigid != expected_rigid(kinds[l], kinds[r]))
                fprintf(stderr, "  %s-%s: %d rigid modes, want %d\n", hda_bc_name(kinds[l]),
                        hda_bc_name(kinds[r]), rigid, expected_rigid(kinds[l], kinds[r]));
            CU_ASSERT_EQUAL(rigid, expected_rigid(kinds[l], kinds[r]));
            for (int k = 0; k < 4; k++) {
                const double want = bl[k] * bl[k] / (2 * M_PI * 0.2868 * 0.2868) * sqrt(EI / rA);
                const double got = md->freq_hz[hda_modes_bending(md, k + 1)];
                if (!(fabs(got / want - 1) < 1e-5))
                    fprintf(stderr, "  %s-%s mode %d: %.9g Hz, want %.9g (beta L %.6f)\n",
                            hda_bc_name(kinds[l]), hda_bc_name(kinds[r]), k + 1, got, want,
                            bl[k]);
                UNIT_REL(got, want, 1e-5);
            }
            hda_modes_free(md);
            hda_model_free(m);
            hda_config_free(cfg);
        }
    /* The scan itself against THEORY §10's digits. */
    double bl[4];
    exact_betaL(HDA_BC_CLAMPED, HDA_BC_FREE, 4, bl);
    UNIT_REL(bl[0], 1.875104, 1e-6);
    UNIT_REL(bl[3], 10.995541, 1e-6);
    exact_betaL(HDA_BC_CLAMPED, HDA_BC_PINNED, 3, bl);
    UNIT_REL(bl[2], 10.210176, 1e-6);
    exact_betaL(HDA_BC_FREE, HDA_BC_FREE, 3, bl);
    UNIT_REL(bl[1], 7.853205, 1e-6);
}

/* ---- The simply supported sandwich (THEORY §10) ------------------------- */

/* A sandwich covering the whole span; %s is the boundary, %s the clamp_holds. */
#define SANDWICH                                                                        \
    "hda: 1\n"                                                                          \
    "materials:\n"                                                                      \
    "  face: {youngs_modulus: 70 GPa, density: 2700, loss_factor: 0}\n"                 \
    "  core: {model: constant, shear_modulus: 1 MPa, loss_factor: 0.5, density: 1000}\n" \
    "beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: face,\n"         \
    "       boundary: %s, clamp_holds: %s}\n"                                           \
    "mesh: {elements: 160}\n"                                                           \
    "analysis: {modes: 3, response_at: 0.37}\n"                                         \
    "patches:\n"                                                                        \
    "  - method: cld\n"                                                                 \
    "    span: [%s]\n"                                                                  \
    "    core: {material: core, thickness: 0.254 mm}\n"                                 \
    "    constraining: {material: face, thickness: 0.5 mm}\n"

/* omega*^2 of mode n of the SANDWICH, simply supported: THEORY §10's closed
 * form with E_v = 0 (the element's core bending, 3 G b h_v^3 / 12, is below
 * 1e-7 of D_f here). */
static double complex ss_exact(int n)
{
    const double L = 0.2868, b = 0.040, E = 70e9, h1 = 2e-3, h3 = 0.5e-3, hv = 0.254e-3;
    const double complex G = 1e6 * (1 + 0.5 * I);
    const double k = n * M_PI / L, d = hv + 0.5 * (h1 + h3);
    const double Df = b * (E * pow(h1, 3) + E * pow(h3, 3)) / 12;
    const double Ebar = 1 / (1 / (b * E * h1) + 1 / (b * E * h3));
    const double complex g = (G * b / hv) / Ebar;
    const double complex D = Df + Ebar * d * d * g / (k * k + g);
    const double mass = b * (2700 * h1 + 1000 * hv + 2700 * h3);
    return pow(k, 4) * D / mass;
}

static void test_ss_sandwich(void)
{
    char yaml[1024];
    snprintf(yaml, sizeof yaml, SANDWICH, "pinned-roller", "base", "0, 1");
    hda_config *cfg = NULL, *cpp = NULL;
    hda_model *m = build(yaml, &cfg);
    snprintf(yaml, sizeof yaml, SANDWICH, "pinned-pinned", "base", "0, 1");
    hda_model *pp = build(yaml, &cpp);
    CU_ASSERT_FATAL(m && pp);
    for (int n = 1; n <= 3; n++) {
        const double complex w2 = ss_exact(n);
        const double f_exact = sqrt(creal(w2)) / (2 * M_PI), eta_exact = cimag(w2) / creal(w2);
        double f, eta, f_pp, eta_pp;
        CU_ASSERT_FATAL(complex_mode(m, n, &f, &eta) == HDA_OK);
        CU_ASSERT_FATAL(complex_mode(pp, n, &f_pp, &eta_pp) == HDA_OK);
        if (getenv("HDA_VERBOSE"))
            printf("\n  SS mode %d: exact %.6f Hz eta %.6f; pinned-roller %.6f Hz (%+.1e) eta "
                   "%.6f (%+.1e); pinned-pinned %.6f Hz (%+.2e) eta %.6f (%+.2e)", n, f_exact,
                   eta_exact, f, f / f_exact - 1, eta, eta / eta_exact - 1, f_pp,
                   f_pp / f_exact - 1, eta_pp, eta_pp / eta_exact - 1);
        /* The brief asks 0.5 % and 1 %; the model holds 1e-4 and 1e-3. */
        UNIT_REL(f, f_exact, 1e-4);
        UNIT_REL(eta, eta_exact, 1e-3);
        /* Holding u_b at both ends is the stiffer choice. */
        CU_ASSERT(f_pp >= f * (1 - 1e-9));
        if (n == 1) {
            /* ... and far enough off the closed form that this test would
             * fail with it: 2.1 % in f and 17 % in eta, measured. */
            CU_ASSERT(f_pp / f_exact - 1 > 0.01);
            CU_ASSERT(eta_pp / eta_exact - 1 > 0.10);
        }
    }
    hda_model_free(m);
    hda_model_free(pp);
    hda_config_free(cfg);
    hda_config_free(cpp);
}

/* ---- clamp_holds -------------------------------------------------------- */

static void test_cantilever_clamp_holds(void)
{
    char yaml[1024];
    hda_config *cb = NULL, *ca = NULL;
    snprintf(yaml, sizeof yaml, SANDWICH, "clamped-free", "base", "0, 1");
    hda_model *base = build(yaml, &cb);
    snprintf(yaml, sizeof yaml, SANDWICH, "clamped-free", "all", "0, 1");
    hda_model *all = build(yaml, &ca);
    CU_ASSERT_FATAL(base && all);
    /* all fixes the one more slot the clamped node has: the constraining
     * layer's u_c. */
    CU_ASSERT_EQUAL(all->ndof, base->ndof - 1);
    CU_ASSERT_EQUAL(all->fixed[0], HDA_SLOTS_ALL);
    CU_ASSERT_EQUAL(all->fixed[1], 0u);
    int uc0 = 0;
    for (int s = HDA_SLOT(HDA_F_UB + 1); s < HDA_NSLOT; s++)
        uc0 |= all->dof[s] >= 0;
    CU_ASSERT_EQUAL(uc0, 0);
    double f_b, eta_b, f_a, eta_a;
    CU_ASSERT_FATAL(complex_mode(base, 1, &f_b, &eta_b) == HDA_OK);
    CU_ASSERT_FATAL(complex_mode(all, 1, &f_a, &eta_a) == HDA_OK);
    if (getenv("HDA_VERBOSE"))
        printf("\n  cantilever sandwich mode 1: base %.4f Hz eta %.4f; all %.4f Hz (%+.1f %%) "
               "eta %.4f (%+.1f %%)", f_b, eta_b, f_a, 100 * (f_a / f_b - 1), eta_a,
               100 * (eta_a / eta_b - 1));
    /* Clamping the constraining layer too stiffens mode 1 strongly
     * (measured 20.70 -> 25.39 Hz, +22.6 %) and lowers its loss factor
     * (0.0630 -> 0.0453, -28 %): the layer's root can no longer slide over
     * the core there, where a cantilever's mode 1 shears it most. */
    if (!(f_a > 1.15 * f_b) || !(eta_a < 0.85 * eta_b))
        fprintf(stderr, "  mode 1: base %.6g Hz eta %.6g, all %.6g Hz eta %.6g\n", f_b, eta_b,
                f_a, eta_a);
    CU_ASSERT(f_a > 1.15 * f_b);
    CU_ASSERT(eta_a < 0.85 * eta_b);
    hda_model_free(base);
    hda_model_free(all);
    hda_config_free(cb);
    hda_config_free(ca);

    /* A patch away from the clamp: all and base are the same model. */
    snprintf(yaml, sizeof yaml, SANDWICH, "clamped-free", "base", "0.2, 1");
    base = build(yaml, &cb);
    snprintf(yaml, sizeof yaml, SANDWICH, "clamped-free", "all", "0.2, 1");
    all = build(yaml, &ca);
    CU_ASSERT_FATAL(base && all);
    CU_ASSERT_EQUAL(all->ndof, base->ndof);
    CU_ASSERT_FATAL(complex_mode(base, 1, &f_b, &eta_b) == HDA_OK);
    CU_ASSERT_FATAL(complex_mode(all, 1, &f_a, &eta_a) == HDA_OK);
    UNIT_REL(f_a, f_b, 1e-12);
    UNIT_REL(eta_a, eta_b, 1e-12);
    hda_model_free(base);
    hda_model_free(all);
    hda_config_free(cb);
    hda_config_free(ca);
}

/* ---- A generated family ------------------------------------------------- */

/* One generated beam: dimensions, material, mesh and (when patched) a CLD
 * patch touching one end. */
typedef struct family_case {
    double L, h;
    const char *mat;
    int elements;
    int patched, at_right;
    double span, G, eta_v, hv, hc;
    double force_at, response_at;
} family_case;

static void family_yaml(const family_case *c, hda_bc l, hda_bc r, hda_clamp_holds holds,
                        char *yaml, size_t len)
{
    int n = snprintf(yaml, len,
                     "hda: 1\n"
                     "materials:\n"
                     "  core: {model: constant, shear_modulus: %.17g, loss_factor: %.17g, "
                     "density: 1100}\n"
                     "beam: {length: %.17g, width: 30 mm, thickness: %.17g, material: %s,\n"
                     "       boundary: %s-%s, clamp_holds: %s}\n"
                     "mesh: {elements: %d}\n"
                     "analysis: {modes: 3, force_at: %.17g, response_at: %.17g}\n",
                     c->G, c->eta_v, c->L, c->h, c->mat, hda_bc_name(l), hda_bc_name(r),
                     hda_clamp_holds_name(holds), c->elements, c->force_at, c->response_at);
    if (c->patched)
        snprintf(yaml + n, len - (size_t)n,
                 "patches:\n"
                 "  - method: cld\n"
                 "    span: [%.17g, %.17g]\n"
                 "    core: {material: core, thickness: %.17g}\n"
                 "    constraining: {material: %s, thickness: %.17g}\n",
                 c->at_right ? 1 - c->span : 0.0, c->at_right ? 1.0 : c->span, c->hv, c->mat,
                 c->hc);
}

#define FAMILY_MAX_MODES 32

/* Solves the case's first three bending modes into f[3], checking that the
 * model builds, the modes are finite, positive and ascending, the rigid
 * modes are those of the supports and the MSE loss factors lie between 0
 * and the largest material loss factor; every mode solved (rigid, axial,
 * bending, in order, at most FAMILY_MAX_MODES) goes to all[*nall]; for a
 * bare beam exact[3] gets the frequencies of the characteristic equation
 * (NAN otherwise).  Returns 0 when anything failed, with the reason on
 * stderr. */
static int family_solve(const family_case *c, hda_bc l, hda_bc r, hda_clamp_holds holds,
                        const char *label, double f[3], double *all, int *nall, double exact[3])
{
    char yaml[1536];
    family_yaml(c, l, r, holds, yaml, sizeof yaml);
    hda_config *cfg = NULL;
    hda_model *m = build(yaml, &cfg);
    hda_modes *md = NULL;
    int ok = m && hda_modes_solve(m, 100.0, 3, &md) == HDA_OK;
    if (m && !ok)
        fprintf(stderr, "  %s: modes failed: %s\n", label, hda_errmsg());
    int rigid = 0;
    *nall = 0;
    for (int i = 0; ok && i < md->n; i++) {
        rigid += md->kind[i] == HDA_MODE_RIGID;
        if (*nall < FAMILY_MAX_MODES)
            all[(*nall)++] = md->freq_hz[i];
    }
    if (ok && rigid != expected_rigid(l, r)) {
        fprintf(stderr, "  %s: %d rigid modes, want %d\n", label, rigid, expected_rigid(l, r));
        ok = 0;
    }
    double bl[3] = {NAN, NAN, NAN};
    if (!c->patched)
        exact_betaL(l, r, 3, bl);
    double *phi = m ? malloc((size_t)m->ndof * sizeof *phi) : NULL;
    for (int k = 0; ok && k < 3; k++) {
        const hda_material *mat = cfg->beam.material;
        const double EI = mat->youngs_modulus * cfg->beam.width * pow(c->h, 3) / 12;
        const double rA = mat->density * cfg->beam.width * c->h;
        const double eta_max = fmax(mat->loss_factor, c->patched ? c->eta_v : 0);
        exact[k] = bl[k] * bl[k] / (2 * M_PI * c->L * c->L) * sqrt(EI / rA);
        const int i = hda_modes_bending(md, k + 1);
        f[k] = i >= 0 ? md->freq_hz[i] : NAN;
        double eta = NAN;
        if (i >= 0)
            memcpy(phi, md->phi + (size_t)i * m->ndof, (size_t)m->ndof * sizeof *phi);
        if (!(isfinite(f[k]) && f[k] > 0 && (k == 0 || f[k] > f[k - 1])) ||
            hda_loss_mse(m, f[k], phi, &eta, NULL) != HDA_OK ||
            !(eta >= 0 && eta <= eta_max * (1 + 1e-12))) {
            fprintf(stderr, "  %s: mode %d at %g Hz, MSE eta %g (at most %g)\n", label, k + 1,
                    f[k], eta, eta_max);
            ok = 0;
        }
    }
    free(phi);
    hda_modes_free(md);
    hda_model_free(m);
    hda_config_free(cfg);
    return ok;
}

/* Checks one generated case under both clamp_holds; returns 0 on failure. */
static int family_case_check(const family_case *c, hda_bc l, hda_bc r, uint64_t seed)
{
    char label[2][192];
    for (int h = 0; h < 2; h++)
        snprintf(label[h], sizeof label[h], "seed %llu, %s-%s, %s, clamp_holds %s",
                 (unsigned long long)seed, hda_bc_name(l), hda_bc_name(r),
                 !c->patched ? "bare" : c->at_right ? "CLD at the right end" : "CLD at the left end",
                 hda_clamp_holds_name((hda_clamp_holds)h));
    double fb[3], fa[3], exact[3], all_b[FAMILY_MAX_MODES], all_a[FAMILY_MAX_MODES];
    int nb = 0, na = 0;
    int ok = family_solve(c, l, r, HDA_CLAMP_BASE, label[0], fb, all_b, &nb, exact);
    ok = family_solve(c, l, r, HDA_CLAMP_ALL, label[1], fa, all_a, &na, exact) && ok;
    const int clamp_touched = c->patched && (c->at_right ? r : l) == HDA_BC_CLAMPED;
    /* More held, stiffer: holding a slot more raises no eigenvalue (the
     * k-th of all modes, counted in order: a bending mode may trade places
     * with an axial one), and all changes nothing where no patch reaches a
     * clamp. */
    for (int k = 0; ok && k < (na < nb ? na : nb); k++) {
        const int same = fabs(all_a[k] - all_b[k]) <= 1e-12 * fmax(all_b[k], 1.0);
        if (clamp_touched ? !(all_a[k] >= all_b[k] * (1 - 1e-9)) : !same) {
            fprintf(stderr, "  %s: mode %d of all solved: base %.9g Hz, all %.9g Hz\n",
                    label[1], k + 1, all_b[k], all_a[k]);
            ok = 0;
        }
    }
    for (int k = 0; ok && k < 3; k++) {
        /* Hermite cubics at 60 elements or more: well inside 1e-5 for
         * modes 1-3. */
        if (!c->patched && !(fabs(fb[k] / exact[k] - 1) < 1e-5)) {
            fprintf(stderr, "  %s: mode %d %.9g Hz, the characteristic equation %.9g\n",
                    label[0], k + 1, fb[k], exact[k]);
            ok = 0;
        }
    }
    if (!ok)
        fprintf(stderr, "  failed case: %s-%s (rerun with HDA_SEED=%llu)\n", hda_bc_name(l),
                hda_bc_name(r), (unsigned long long)seed);
    return ok;
}

static void test_generated_family(void)
{
    const char *env = getenv("HDA_SEED");
    const uint64_t seed = env ? strtoull(env, NULL, 10) : 20240917u;
    rng_state = seed ? seed : 1;
    int failed = 0, cases = 0;
    for (int l = 0; l < 5; l++)
        for (int r = 0; r < 5; r++)
            for (int patched = 0; patched < 2; patched++) {
                const int steel = uniform(0, 1) < 0.5;
                family_case c = {uniform(0.1, 1.0), uniform(0.5e-3, 6e-3),
                                 steel ? "steel" : "Al-6082", (int)uniform(60, 100), patched,
                                 uniform(0, 1) < 0.5, uniform(0.15, 0.6), uniform(0.3e6, 20e6),
                                 uniform(0.2, 1.5), uniform(0.05e-3, 0.8e-3),
                                 uniform(0.2e-3, 1.5e-3), uniform(0.05, 0.45),
                                 uniform(0.55, 0.95)};
                failed += !family_case_check(&c, kinds[l], kinds[r], seed);
                cases += 2;
            }
    if (getenv("HDA_VERBOSE"))
        printf("\n  family: seed %llu, %d models, %d pairs failed", (unsigned long long)seed,
               cases, failed);
    CU_ASSERT_EQUAL(cases, 100);
    CU_ASSERT_EQUAL(failed, 0);
}

int main(void)
{
    const char *build_dir = getenv("HDA_BUILD") ? getenv("HDA_BUILD") : "build";
    char file[512];
    snprintf(file, sizeof file, "%s/lib/hda/plugins/cld.so", build_dir);
    if (hda_plugins_load_file(&plugins, file) != HDA_OK) {
        fprintf(stderr, "test_supports: %s\n", hda_errmsg());
        return 1;
    }
    /* The family's coarse meshes draw the CLD plugin's shear-lag warning. */
    hda_set_verbosity(-1);
    static const unit_test tests[] = {
        {"bare beam: 25 end pairs against the characteristic equation", test_all_pairs_bare},
        {"simply supported sandwich (pinned-roller) against THEORY 10", test_ss_sandwich},
        {"cantilever sandwich: clamp_holds all against base", test_cantilever_clamp_holds},
        {"generated family: 25 pairs x clamp_holds x bare/CLD at an end", test_generated_family},
        {NULL, NULL}};
    int rc = unit_run("supports", tests);
    hda_plugins_unload(&plugins);
    return rc;
}
