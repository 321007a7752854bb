/* The one-dimensional searches of core/src/search.c against exact answers:
 * Brent's maximiser on smooth and kinked functions, and the half-power
 * search on single-degree-of-freedom receptances whose loss factor is known
 * in closed form, over seeded random families. */
#include <complex.h>
#include <string.h>
#include "hda/hda.h"
#include "unit.h"

/* A seeded generator, so that a failing family member can be rerun. */
static unsigned long long rng_state;
static double uniform(double lo, double hi)
{
    rng_state = rng_state * 6364136223846793005ULL + 1442695040888963407ULL;
    return lo + (hi - lo) * (double)(rng_state >> 11) / 9007199254740992.0;
}
static unsigned long long seed_of_env(void)
{
    const char *s = getenv("HDA_SEARCH_SEED");
    return s ? strtoull(s, NULL, 10) : 20261215ULL;
}

typedef struct quad {
    double x0, c;
    int evals;
} quad;

static int neg_quad(void *data, double x, double *v)
{
    quad *q = data;
    q->evals++;
    *v = -q->c * (x - q->x0) * (x - q->x0);
    return HDA_OK;
}

/* A peak with a kink: |x - x0|, plus a plateau where the value is refused
 * (-1), as a tuning trial that breaks a constraint scores. */
static int kinked(void *data, double x, double *v)
{
    quad *q = data;
    q->evals++;
    *v = x > q->x0 + 0.3 ? -1 : 1 - fabs(x - q->x0);
    return HDA_OK;
}

static int failing(void *data, double x, double *v)
{
    (void)data;
    *v = x;
    return x > 0.7 ? hda_error(HDA_ENUMERIC, "refused at %g", x) : HDA_OK;
}

static void test_maximize(void)
{
    rng_state = seed_of_env();
    int worst_evals = 0;
    for (int k = 0; k < 200; k++) {
        quad q = {uniform(-3, 3), uniform(0.1, 100), 0};
        const double a = q.x0 - uniform(0.01, 2), b = q.x0 + uniform(0.01, 2);
        const double x = uniform(a, b);
        double fx, xb, fb;
        neg_quad(&q, x, &fx);
        CU_ASSERT_EQUAL_FATAL(hda_maximize(neg_quad, &q, a, b, x, fx, 1e-9, &xb, &fb), HDA_OK);
        if (!(fabs(xb - q.x0) <= 1e-7))
            fprintf(stderr, "  seed %llu case %d: x %.12g, want %.12g\n", seed_of_env(), k, xb,
                    q.x0);
        CU_ASSERT(fabs(xb - q.x0) <= 1e-7);
        CU_ASSERT(fb <= 0 && fb >= -q.c * 1e-14);
        worst_evals = q.evals > worst_evals ? q.evals : worst_evals;
    }
    /* A parabola is found in a few parabolic steps, not ~45 golden ones. */
    if (!(worst_evals <= 12))
        fprintf(stderr, "  maximize: up to %d evaluations on a parabola\n", worst_evals);
    CU_ASSERT(worst_evals <= 12);
    /* A kink and a refused plateau: golden steps still close in. */
    for (int k = 0; k < 50; k++) {
        quad q = {uniform(-1, 1), 0, 0};
        double fx, xb, fb;
        const double a = q.x0 - 1, b = q.x0 + 1, x = a + 0.1;
        kinked(&q, x, &fx);
        CU_ASSERT_EQUAL(hda_maximize(kinked, &q, a, b, x, fx, 1e-6, &xb, &fb), HDA_OK);
        CU_ASSERT(fabs(xb - q.x0) <= 1e-5);
        CU_ASSERT(q.evals <= 80);
    }
    /* The objective's failure comes back unchanged, with its message. */
    double xb, fb;
    hda_error_clear();
    CU_ASSERT_EQUAL(hda_maximize(failing, NULL, 0, 1, 0.5, 0.5, 1e-6, &xb, &fb), HDA_ENUMERIC);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "refused at"));
}

/* Receptance of a mass on a spring with hysteretic damping, at f Hz. */
typedef struct sdof {
    double f0, eta, k; /* natural frequency, loss factor, stiffness */
    double f1, eta1;   /* a second mode, 0 for none */
    int evals;
} sdof;

static double complex sdof_h(double f0, double eta, double k, double f)
{
    const double r = f / f0;
    return 1.0 / (k * (1 + I * eta) - k * r * r);
}

static int sdof_mag(void *data, double f, double *mag)
{
    sdof *s = data;
    s->evals++;
    double complex h = sdof_h(s->f0, s->eta, s->k, f);
    if (s->f1 > 0)
        h += sdof_h(s->f1, s->eta1, s->k, f);
    *mag = cabs(h);
    return HDA_OK;
}

/* |H|^2 = 1 / k^2 ((1 - r^2)^2 + eta^2): the peak is at r = 1 and the
 * half-power points at r^2 = 1 -+ eta, so the half-power estimate is
 * sqrt(1 + eta) - sqrt(1 - eta) exactly (slightly above eta). */
static void test_half_power_sdof(void)
{
    rng_state = seed_of_env() + 1;
    int most = 0;
    for (int k = 0; k < 300; k++) {
        sdof s = {exp(uniform(log(2.0), log(5000.0))), exp(uniform(log(1e-4), log(0.5))),
                  exp(uniform(log(1e2), log(1e8))), 0, 0, 0};
        const double lo = s.f0 / uniform(1.3, 3), hi = s.f0 * uniform(1.3, 3);
        hda_half_power hp;
        const int rc = hda_half_power_search(sdof_mag, &s, lo, hi, 48, &hp);
        const double want = sqrt(1 + s.eta) - sqrt(1 - s.eta);
        if (s.eta > 0.3 && rc == HDA_ENUMERIC)
            continue; /* a half-power point may lie outside a narrow band */
        if (rc || !(fabs(hp.eta - want) <= 1e-6 * want) || !(fabs(hp.f_peak - s.f0) <= 1e-7 * s.f0))
            fprintf(stderr, "  seed %llu case %d: f0 %.6g eta %.6g: rc %d, eta %.10g want %.10g, "
                    "peak %.10g\n", seed_of_env() + 1, k, s.f0, s.eta, rc, hp.eta, want, hp.f_peak);
        CU_ASSERT_EQUAL(rc, HDA_OK);
        CU_ASSERT(fabs(hp.eta - want) <= 1e-6 * want);
        CU_ASSERT(fabs(hp.f_peak - s.f0) <= 1e-7 * s.f0);
        /* The peak is placed to 1e-8 in ln f, and its value is second order
         * in that over the peak's width eta. */
        UNIT_REL(hp.peak, 1 / (s.k * s.eta), 1e-7);
        CU_ASSERT_EQUAL(hp.evaluations, s.evals);
        most = s.evals > most ? s.evals : most;
    }
    /* The grid plus a few dozen refinement steps, where bisection and
     * golden section took about 120. */
    if (!(most <= 48 + 40) || getenv("HDA_SEARCH_VERBOSE"))
        fprintf(stderr, "  half-power: up to %d evaluations\n", most);
    CU_ASSERT(most <= 48 + 40);
}

static void test_half_power_errors(void)
{
    hda_half_power hp;
    sdof s = {100, 0.01, 1e4, 0, 0, 0};
    /* No peak inside: the largest value sits at the band's edge, which the
     * peak search still reports. */
    CU_ASSERT_EQUAL(hda_half_power_search(sdof_mag, &s, 120, 300, 48, &hp), HDA_ENUMERIC);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "no resonance peak inside"));
    CU_ASSERT_EQUAL(hda_peak_search(sdof_mag, &s, 120, 300, 48, &hp), HDA_ENUMERIC);
    UNIT_REL(hp.f_peak, 120, 1e-12);
    /* A half-power point outside the band. */
    CU_ASSERT_EQUAL(hda_half_power_search(sdof_mag, &s, 99.6, 130, 48, &hp), HDA_ENUMERIC);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "half-power points of the peak"));
    UNIT_REL(hp.f_peak, 100, 1e-6);
    CU_ASSERT_EQUAL(hda_half_power_search(sdof_mag, &s, 130, 99, 48, &hp), HDA_EINPUT);
    CU_ASSERT_EQUAL(hda_half_power_search(sdof_mag, &s, 0, 99, 48, &hp), HDA_EINPUT);
    /* The magnitude's failure comes back as is. */
    CU_ASSERT_EQUAL(hda_half_power_search((hda_magnitude_fn)failing, NULL, 0.1, 0.9, 48, &hp),
                    HDA_ENUMERIC);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "refused at"));
}

/* Two modes in one band: the search takes the larger peak, and its loss
 * factor is close to that mode's own when the other is far enough. */
static void test_half_power_two_modes(void)
{
    sdof s = {100, 0.02, 1e4, 180, 0.05, 0};
    hda_half_power hp;
    CU_ASSERT_EQUAL_FATAL(hda_half_power_search(sdof_mag, &s, 50, 400, 48, &hp), HDA_OK);
    UNIT_REL(hp.f_peak, 100, 1e-3);
    UNIT_REL(hp.eta, 0.02, 0.02);
}

/* An SDOF sampled on a log grid of q points per half-power bandwidth
 * (spacing eta / q in ln f), shifted at random against f0, into f and mag
 * (n points over [f0 / 2, 2 f0]); noise: a relative normal error of that
 * standard deviation on each magnitude (Box-Muller). */
static int sample_sdof(sdof *s, double q, double noise, double *f, double *mag, int max)
{
    const double du = s->eta / q, u0 = log(s->f0 / 2) + uniform(0, du);
    int n = 0;
    for (double u = u0; u < log(2 * s->f0) && n < max; u += du, n++) {
        f[n] = exp(u);
        sdof_mag(s, f[n], &mag[n]);
        if (noise > 0) {
            const double g = sqrt(-2 * log(uniform(1e-300, 1))) * cos(2 * M_PI * uniform(0, 1));
            mag[n] *= 1 + noise * g;
        }
    }
    return n;
}

/* Sampled SDOF receptances, seeded: the peak and eta from the samples
 * against the closed form, noise-free at 3 to 20 samples per half-power
 * bandwidth, and with 1 % noise at 8 to 20.  Each half-power point takes
 * the noise of the two samples around it, so 1 % noise costs up to about
 * 7 % of eta where the clean samples give 4 % (the worst of seeds 1-60:
 * eta 3.7 % clean, 6.8 % noisy; f_peak 0.022 eta clean, 0.10 eta noisy). */
static void test_half_power_sampled(void)
{
    rng_state = seed_of_env() + 2;
    enum { MAX = 20000 };
    double *f = malloc(2 * MAX * sizeof *f), *mag = f + MAX;
    double worst_f[2] = {0}, worst_eta[2] = {0};
    for (int k = 0; k < 400; k++) {
        const int noisy = k % 2;
        sdof s = {exp(uniform(log(2.0), log(5000.0))), exp(uniform(log(0.005), log(0.2))),
                  exp(uniform(log(1e2), log(1e8))), 0, 0, 0};
        const double q = noisy ? uniform(8, 20) : uniform(3, 20);
        const int n = sample_sdof(&s, q, noisy ? 0.01 : 0, f, mag, MAX);
        hda_half_power hp;
        const int rc = hda_half_power_sampled(f, mag, n, s.f0 / 1.6, s.f0 * 1.6, &hp);
        const double want = sqrt(1 + s.eta) - sqrt(1 - s.eta);
        const double ef = fabs(hp.f_peak / s.f0 - 1), ee = fabs(hp.eta / want - 1);
        const double tol_f = (noisy ? 0.15 : 0.03) * s.eta, tol_eta = noisy ? 0.1 : 0.045;
        if (rc || !(ef <= tol_f) || !(ee <= tol_eta))
            fprintf(stderr, "  seed %llu case %d: f0 %.6g eta %.4g q %.3g noise %d: rc %d, "
                    "f_peak %.8g (rel %.3g), eta %.6g want %.6g (rel %.3g)\n",
                    seed_of_env() + 2, k, s.f0, s.eta, q, noisy, rc, hp.f_peak, ef, hp.eta,
                    want, ee);
        CU_ASSERT_EQUAL(rc, HDA_OK);
        CU_ASSERT(ef <= tol_f);
        CU_ASSERT(ee <= tol_eta);
        worst_f[noisy] = fmax(worst_f[noisy], ef / s.eta);
        worst_eta[noisy] = fmax(worst_eta[noisy], ee);
    }
    if (getenv("HDA_SEARCH_VERBOSE"))
        fprintf(stderr, "  sampled: worst f_peak error / eta %.3g clean, %.3g noisy; worst eta "
                "error %.3g clean, %.3g noisy\n", worst_f[0], worst_f[1], worst_eta[0],
                worst_eta[1]);
    free(f);
}

static void test_half_power_sampled_errors(void)
{
    hda_half_power hp;
    double f[256], mag[256];
    sdof s = {100, 0.05, 1e4, 0, 0, 0};
    rng_state = 7;
    const int n = sample_sdof(&s, 5, 0, f, mag, 256);
    CU_ASSERT_EQUAL(hda_half_power_sampled(f, mag, n, 70, 140, &hp), HDA_OK);
    /* The band beyond the samples shrinks to them. */
    CU_ASSERT_EQUAL(hda_half_power_sampled(f, mag, n, 1, 1e4, &hp), HDA_OK);
    UNIT_REL(hp.f_peak, 100, 2e-3);
    CU_ASSERT_EQUAL(hda_half_power_sampled(f, mag, n, 110, 190, &hp), HDA_ENUMERIC);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "no resonance peak inside 110-190 Hz"));
    CU_ASSERT_EQUAL(hda_half_power_sampled(f, mag, n, 99, 104, &hp), HDA_ENUMERIC);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "half-power points of the peak"));
    CU_ASSERT_EQUAL(hda_half_power_sampled(f, mag, n, 300, 400, &hp), HDA_ENUMERIC);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "0 measured points inside 300-400 Hz"));
    CU_ASSERT_EQUAL(hda_half_power_sampled(f, mag, n, 140, 70, &hp), HDA_EINPUT);
    mag[3] = 0;
    CU_ASSERT_EQUAL(hda_half_power_sampled(f, mag, n, 70, 140, &hp), HDA_EINPUT);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "sample 4:"));
    mag[3] = 1;
    f[5] = f[4];
    CU_ASSERT_EQUAL(hda_half_power_sampled(f, mag, n, 70, 140, &hp), HDA_EINPUT);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "sample 6: frequencies must increase"));
}

int main(void)
{
    static const unit_test tests[] = {
        {"Brent maximiser", test_maximize},
        {"half-power of a hysteretic SDOF, seeded family", test_half_power_sdof},
        {"half-power errors", test_half_power_errors},
        {"half-power with two modes in the band", test_half_power_two_modes},
        {"half-power of sampled SDOFs, seeded family", test_half_power_sampled},
        {"half-power of samples: errors", test_half_power_sampled_errors},
        {NULL, NULL},
    };
    return unit_run("search", tests);
}
