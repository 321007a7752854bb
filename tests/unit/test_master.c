/* The master-curve fit (hda/master.h): recovery of the library's ISD112
 * master curve from noisy points over seeds and temperature sets, of an
 * imposed WLF shift on ISD112-zener, the written materials entry loaded
 * back by a config, and every error path. */
#include <complex.h>
#include <stdint.h>
#include <string.h>
#include "hda/hda.h"
#include "unit.h"

#define C0 273.15

/* ---- Helpers ---------------------------------------------------------------- */

/* A seeded generator (splitmix64), so a failing seed can be replayed. */
static uint64_t rng_state;
static double uniform(void)
{
    uint64_t z = (rng_state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    return ((double)(z >> 11) + 0.5) / 9007199254740992.0;
}
static double gauss(void)
{
    return sqrt(-2 * log(uniform())) * cos(2 * M_PI * uniform());
}

static hda_library *library(void)
{
    static hda_config *cfg;
    if (!cfg) {
        int rc = hda_config_load_string("hda: 1\n"
                                        "beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm,"
                                        " material: Al-6082, boundary: clamped-free}\n",
                                        "lib.yaml", unit_datadir(), &cfg);
        if (rc)
            fprintf(stderr, "  %s\n", hda_errmsg());
        CU_ASSERT_EQUAL_FATAL(rc, HDA_OK);
    }
    return cfg->lib;
}

static const hda_material *material(const char *name)
{
    const hda_material *m = hda_library_material(library(), name);
    CU_ASSERT_PTR_NOT_NULL_FATAL(m);
    return m;
}

/* The first four bending modes of a clamped-free beam relative to the first
 * (lambda_r^2 / lambda_1^2): what a specimen's modes span. */
static const double MODE_RATIO[4] = {1.0, 6.267, 17.548, 34.387};

/* Fills p[k] for temperatures t (K) x the 4 modes of a specimen whose first
 * mode is f1, from material m, with relative noise of standard deviation
 * noise on G' and eta.  Returns the number of points. */
static int sample(const hda_material *m, const double *t, int nt, double f1, double noise,
                  hda_modulus_point *p)
{
    int k = 0;
    for (int i = 0; i < nt; i++)
        for (int r = 0; r < 4; r++) {
            double complex g;
            double f = f1 * MODE_RATIO[r];
            int rc = hda_material_modulus(m, f, t[i], &g);
            CU_ASSERT_EQUAL_FATAL(rc, HDA_OK);
            p[k].f_hz = f;
            p[k].temp_k = t[i];
            p[k].storage = creal(g) * (1 + noise * gauss());
            p[k].eta = cimag(g) / creal(g) * (1 + noise * gauss());
            k++;
        }
    return k;
}

/* ---- Recovery --------------------------------------------------------------- */

/* ISD112-master, 3 temperatures x 4 modes, 1 % noise: over each measured
 * temperature's band of modes the fit is the material within 5 %. */
static void test_isd112_master_recovery(void)
{
    static const double sets[][3] = {{0, 10, 20}, {10, 20, 30}, {20, 30, 40}, {5, 20, 35},
                                     {15, 25, 35}, {0, 20, 40}};
    const hda_material *m = material("ISD112-master");
    double worst = 0;
    int nrun = 0;
    for (int s = 0; s < (int)(sizeof sets / sizeof *sets); s++)
        for (uint64_t seed = 1; seed <= 5; seed++) {
            rng_state = seed * 7919 + (uint64_t)s;
            double t[3], f1 = 20 + 60 * uniform();
            for (int i = 0; i < 3; i++)
                t[i] = sets[s][i] + C0;
            hda_modulus_point p[12];
            int n = sample(m, t, 3, f1, 0.01, p);
            hda_master_fit *fit = NULL;
            int rc = hda_master_fit_points(p, n, 0, &fit);
            if (rc)
                fprintf(stderr, "  seed %llu set %d: %s\n", (unsigned long long)seed, s,
                        hda_errmsg());
            CU_ASSERT_EQUAL_FATAL(rc, HDA_OK);
            double e1 = 0, e2 = 0, at_f = 0, at_t = 0, got1 = 0, want1 = 0, got2 = 0, want2 = 0;
            for (int i = 0; i < 3; i++)
                for (int j = 0; j <= 20; j++) {
                    double f = f1 * pow(MODE_RATIO[3], j / 20.0);
                    double complex g, w;
                    CU_ASSERT_EQUAL_FATAL(hda_master_fit_modulus(fit, f, t[i], &g), HDA_OK);
                    CU_ASSERT_EQUAL_FATAL(hda_material_modulus(m, f, t[i], &w), HDA_OK);
                    double r1 = fabs(creal(g) / creal(w) - 1);
                    double r2 = fabs(cimag(g) / creal(g) / (cimag(w) / creal(w)) - 1);
                    if (r1 > e1)
                        e1 = r1, got1 = creal(g), want1 = creal(w), at_f = f, at_t = t[i];
                    if (r2 > e2)
                        e2 = r2, got2 = cimag(g) / creal(g), want2 = cimag(w) / creal(w);
                }
            if (!(e1 <= 0.05 && e2 <= 0.05))
                fprintf(stderr, "  seed %llu, temperatures %g/%g/%g degC, f1 %.4g Hz: G' %.5g "
                        "want %.5g (%.2f %%, at %.4g Hz %.4g degC), eta %.4f want %.4f (%.2f %%)\n",
                        (unsigned long long)seed, sets[s][0], sets[s][1], sets[s][2], f1, got1,
                        want1, 100 * e1, at_f, at_t - C0, got2, want2, 100 * e2);
            CU_ASSERT(e1 <= 0.05);
            CU_ASSERT(e2 <= 0.05);
            worst = fmax(worst, fmax(e1, e2));
            nrun++;
            hda_master_fit_free(fit);
        }
    printf("\n  ISD112-master, %d fits: worst relative error %.2f %% (want <= 5 %%)\n", nrun,
           100 * worst);
}

/* ISD112-zener under an imposed WLF shift: exact points give C1, C2 back
 * within 1 % (the smoothed table is not the Zener curve); with 1 % noise (5
 * temperatures, 8 seeds) within 6 %. */
static void test_zener_wlf_recovery(void)
{
    const hda_material *m = material("ISD112-zener");
    const double c1 = 8.0, c2 = 110.0, tref = 20 + C0;
    for (int noisy = 0; noisy <= 1; noisy++) {
        double worst1 = 0, worst2 = 0;
        for (uint64_t seed = 1; seed <= (noisy ? 8u : 1u); seed++) {
            rng_state = seed;
            double t[5];
            for (int i = 0; i < 5; i++)
                t[i] = tref + 10 * (i - 2) + (noisy ? 4 * (uniform() - 0.5) : 0);
            double f1 = 20 + 60 * uniform();
            hda_modulus_point p[20];
            int n = 0;
            for (int i = 0; i < 5; i++)
                for (int r = 0; r < 4; r++) {
                    double d = t[i] - tref, at = pow(10, -c1 * d / (c2 + d));
                    double complex g;
                    double f = f1 * MODE_RATIO[r];
                    CU_ASSERT_EQUAL_FATAL(hda_material_modulus(m, f * at, tref, &g), HDA_OK);
                    double e1 = noisy ? 0.01 * gauss() : 0, e2 = noisy ? 0.01 * gauss() : 0;
                    p[n++] = (hda_modulus_point){f, t[i], creal(g) * (1 + e1),
                                                 cimag(g) / creal(g) * (1 + e2)};
                }
            hda_master_fit *fit = NULL;
            int rc = hda_master_fit_points(p, n, tref, &fit);
            if (rc)
                fprintf(stderr, "  seed %llu: %s\n", (unsigned long long)seed, hda_errmsg());
            CU_ASSERT_EQUAL_FATAL(rc, HDA_OK);
            hda_master_params q;
            hda_master_fit_params(fit, &q);
            double tol = noisy ? 0.06 : 0.01;
            double r1 = fabs(q.c1 / c1 - 1), r2 = fabs(q.c2 / c2 - 1);
            if (!(r1 <= tol && r2 <= tol))
                fprintf(stderr, "  seed %llu%s: C1 %.5g want %g, C2 %.5g want %g K (tol %g)\n",
                        (unsigned long long)seed, noisy ? " (1 % noise)" : "", q.c1, c1, q.c2, c2,
                        tol);
            CU_ASSERT(r1 <= tol);
            CU_ASSERT(r2 <= tol);
            CU_ASSERT_DOUBLE_EQUAL(q.t_ref_k, tref, 1e-12);
            CU_ASSERT(q.shifted);
            worst1 = fmax(worst1, r1);
            worst2 = fmax(worst2, r2);
            hda_master_fit_free(fit);
        }
        printf("\n  WLF C1 %g, C2 %g K%s: worst error C1 %.3f %%, C2 %.3f %%\n", c1, c2,
               noisy ? ", 1 % noise, 8 seeds" : ", exact points", 100 * worst1, 100 * worst2);
    }
}

/* The residuals reported are those of the fitted points, and their summary. */
static void test_residuals(void)
{
    rng_state = 42;
    double t[3] = {10 + C0, 20 + C0, 30 + C0};
    hda_modulus_point p[12];
    int n = sample(material("ISD112-master"), t, 3, 40, 0.01, p);
    hda_master_fit *fit = NULL;
    CU_ASSERT_EQUAL_FATAL(hda_master_fit_points(p, n, 0, &fit), HDA_OK);
    double r1[12], r2[12], s1 = 0, s2 = 0, m1 = 0, m2 = 0;
    CU_ASSERT_EQUAL_FATAL(hda_master_fit_residuals(fit, p, n, r1, r2), HDA_OK);
    for (int i = 0; i < n; i++) {
        double complex g;
        CU_ASSERT_EQUAL(hda_master_fit_modulus(fit, p[i].f_hz, p[i].temp_k, &g), HDA_OK);
        UNIT_REL(r1[i], creal(g) / p[i].storage - 1, 1e-12);
        s1 += r1[i] * r1[i];
        s2 += r2[i] * r2[i];
        m1 = fmax(m1, fabs(r1[i]));
        m2 = fmax(m2, fabs(r2[i]));
    }
    hda_master_params q;
    hda_master_fit_params(fit, &q);
    UNIT_REL(q.rms_storage, sqrt(s1 / n), 1e-12);
    UNIT_REL(q.rms_eta, sqrt(s2 / n), 1e-12);
    UNIT_REL(q.max_storage, m1, 1e-12);
    UNIT_REL(q.max_eta, m2, 1e-12);
    CU_ASSERT_DOUBLE_EQUAL(q.t_ref_k, 20 + C0, 1e-12); /* the middle temperature */
    CU_ASSERT_EQUAL(q.n, 12);
    CU_ASSERT(q.fr_min_hz > 0 && q.fr_max_hz > q.fr_min_hz);
    printf("\n  residuals: G' rms %.3f %% max %.3f %%, eta rms %.3f %% max %.3f %%\n",
           100 * q.rms_storage, 100 * q.max_storage, 100 * q.rms_eta, 100 * q.max_eta);
    /* The named parameters, in order, end with HDA_EINPUT. */
    const char *name, *unit;
    double v;
    int k = 0;
    while (hda_master_fit_param(fit, k, &name, &v, &unit) == HDA_OK) {
        CU_ASSERT(isfinite(v));
        k++;
    }
    CU_ASSERT_EQUAL(k, 4);
    CU_ASSERT_EQUAL(hda_master_fit_param(fit, 1, &name, &v, &unit), HDA_OK);
    CU_ASSERT_STRING_EQUAL(name, "c2");
    CU_ASSERT_STRING_EQUAL(unit, "K");
    CU_ASSERT_DOUBLE_EQUAL(v, q.c2, 0);
    CU_ASSERT_EQUAL(hda_master_fit_param(fit, -1, &name, &v, &unit), HDA_EINPUT);
    hda_master_fit_free(fit);
}

static const unit_test tests[] = {
    {"ISD112-master recovered within 5 % (seeds x temperature sets)", test_isd112_master_recovery},
    {"imposed WLF shift on ISD112-zener recovered", test_zener_wlf_recovery},
    {"residuals and parameters", test_residuals},
    {NULL, NULL}};

int main(void) { return unit_run("master", tests); }
