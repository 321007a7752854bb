/* The master-curve fit (hda/master.h): recovery of the library's ISD112
 * master curve from noisy points over seeds and temperature sets, of an
 * imposed WLF shift on ISD112-zener, the written materials entry loaded
 * back by a config, the plot, and every error path. */
#include <complex.h>
#include <stdint.h>
#include <string.h>
#include <unistd.h>
#include "hda/hda.h"
#include "unit.h"
#include "../../core/cli/plot.h"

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

/* Fits 3 temperatures x 4 modes of ISD112-master (seeded, 1 % noise) into
 * *fit and p; the caller frees. */
static void isd112_fit(hda_master_fit **fit, hda_modulus_point *p, int *n)
{
    rng_state = 7;
    double t[3] = {10 + C0, 20 + C0, 30 + C0};
    *n = sample(material("ISD112-master"), t, 3, 40, 0.01, p);
    int rc = hda_master_fit_points(p, *n, 0, fit);
    if (rc)
        fprintf(stderr, "  %s\n", hda_errmsg());
    CU_ASSERT_EQUAL_FATAL(rc, HDA_OK);
}

/* Loads text (a whole config) from t.yaml, or NULL with the message printed. */
static hda_config *load_text(const char *text)
{
    hda_config *cfg = NULL;
    if (hda_config_load_string(text, "t.yaml", unit_datadir(), &cfg)) {
        fprintf(stderr, "  %s\n  in:\n%s\n", hda_errmsg(), text);
        return NULL;
    }
    return cfg;
}

/* A config whose cld core is the written entry (materials: text) loads,
 * and the library evaluates the entry as the fit does, over the fit's whole
 * range and at every measured temperature. */
static void check_written(const hda_master_fit *fit, const char *name, const double *t, int nt)
{
    char *text = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&text, &len);
    CU_ASSERT_PTR_NOT_NULL_FATAL(f);
    fputs("hda: 1\nmaterials:\n", f);
    int rc = hda_master_fit_write_material(fit, name, "test: \"quoted\" \\ fit", 1130, f);
    if (rc)
        fprintf(stderr, "  %s\n", hda_errmsg());
    CU_ASSERT_EQUAL(rc, HDA_OK);
    fprintf(f, "beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082,"
               " boundary: clamped-free}\n"
               "patches:\n"
               "  - method: cld\n"
               "    span: [0.38, 0.64]\n"
               "    core: {material: %s, thickness: 0.254 mm}\n"
               "    constraining: {material: Al-6082, thickness: 0.5 mm}\n",
            name);
    fclose(f);
    hda_config *cfg = load_text(text);
    CU_ASSERT_PTR_NOT_NULL_FATAL(cfg);
    const hda_material *m = hda_library_material(cfg->lib, name);
    CU_ASSERT_PTR_NOT_NULL_FATAL(m);
    CU_ASSERT_STRING_EQUAL(m->source, "test: \"quoted\" \\ fit");
    CU_ASSERT_DOUBLE_EQUAL(m->density, 1130, 1e-9);
    double lo, hi, worst = 0;
    hda_master_fit_range(fit, &lo, &hi);
    int checked = 0;
    for (int i = 0; i < nt; i++) {
        double la;
        CU_ASSERT_EQUAL_FATAL(hda_master_fit_log_shift(fit, t[i], &la), HDA_OK);
        for (int j = 0; j <= 40; j++) {
            /* The frequency at t[i] whose reduced one sweeps the range. */
            double fr = lo * pow(hi / lo, 0.001 + 0.998 * j / 40.0), f_hz = fr / pow(10, la);
            double complex g, w;
            CU_ASSERT_EQUAL_FATAL(hda_master_fit_modulus(fit, f_hz, t[i], &g), HDA_OK);
            if (hda_material_modulus(m, f_hz, t[i], &w)) {
                fprintf(stderr, "  %s\n", hda_errmsg());
                CU_FAIL("the written material refuses a point the fit accepts");
                continue;
            }
            worst = fmax(worst, fmax(fabs(creal(w) / creal(g) - 1), fabs(cimag(w) / cimag(g) - 1)));
            checked++;
        }
    }
    if (!(worst <= 1e-6))
        fprintf(stderr, "  %s: library vs fit, worst relative difference %.3g (want <= 1e-6)\n",
                name, worst);
    CU_ASSERT(worst <= 1e-6);
    CU_ASSERT(checked == 41 * nt);
    printf("\n  %s: the loaded entry matches the fit at %d points, worst %.2g\n", name, checked,
           worst);
    hda_config_free(cfg);
    free(text);
}

static void test_write_material(void)
{
    hda_master_fit *fit;
    hda_modulus_point p[12];
    int n;
    isd112_fit(&fit, p, &n);
    double t[3] = {10 + C0, 20 + C0, 30 + C0};
    check_written(fit, "ISD112-identified", t, 3);
    /* The entry names its WLF shift; a point below the pole is refused by
     * both. */
    hda_master_params q;
    hda_master_fit_params(fit, &q);
    double complex g;
    CU_ASSERT_EQUAL(hda_master_fit_modulus(fit, 100, q.t_ref_k - q.c2 - 1, &g), HDA_EINPUT);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "WLF limit"));
    /* Beyond the range, refused with the range in the message. */
    double lo, hi;
    hda_master_fit_range(fit, &lo, &hi);
    UNIT_REL(lo, q.fr_min_hz / 10, 1e-9);
    UNIT_REL(hi, q.fr_max_hz * 10, 1e-9);
    CU_ASSERT_EQUAL(hda_master_fit_modulus(fit, hi * 1.01, q.t_ref_k, &g), HDA_EINPUT);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "beyond the fit's"));
    CU_ASSERT_EQUAL(hda_master_fit_modulus(fit, hi * 0.99, q.t_ref_k, &g), HDA_OK);
    hda_master_fit_free(fit);
}

/* One temperature: no shift (C1 = C2 = 0), the fit and its entry hold
 * within 0.5 K of it and refuse other temperatures. */
static void test_one_temperature(void)
{
    rng_state = 3;
    double t = 25 + C0;
    hda_modulus_point p[4];
    int n = sample(material("ISD112-master"), &t, 1, 30, 0.01, p);
    hda_master_fit *fit = NULL;
    CU_ASSERT_EQUAL_FATAL(hda_master_fit_points(p, n, 0, &fit), HDA_OK);
    hda_master_params q;
    hda_master_fit_params(fit, &q);
    CU_ASSERT_EQUAL(q.shifted, 0);
    CU_ASSERT_EQUAL(q.c1, 0);
    CU_ASSERT_EQUAL(q.c2, 0);
    CU_ASSERT_DOUBLE_EQUAL(q.t_ref_k, t, 1e-12);
    double complex g;
    CU_ASSERT_EQUAL(hda_master_fit_modulus(fit, 100, t + 0.4, &g), HDA_OK);
    CU_ASSERT_EQUAL(hda_master_fit_modulus(fit, 100, t + 1, &g), HDA_EINPUT);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "the only temperature measured"));
    check_written(fit, "one-temperature", &t, 1);
    hda_master_fit_free(fit);
}

/* Reads a whole file into a new string (NULL on failure). */
static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    char *s = NULL;
    size_t len = 0, cap = 0, got;
    char buf[4096];
    while ((got = fread(buf, 1, sizeof buf, f)) > 0) {
        if (len + got + 1 > cap) {
            cap = 2 * (len + got + 1);
            char *t = realloc(s, cap);
            if (!t)
                break;
            s = t;
        }
        memcpy(s + len, buf, got);
        len += got;
    }
    fclose(f);
    if (s)
        s[len] = 0;
    return s;
}

static int count(const char *s, const char *what)
{
    int k = 0;
    for (const char *q = s; (q = strstr(q, what)); q += strlen(what))
        k++;
    return k;
}

/* The plot: a well-formed SVG with a dot per point and
 * temperature and the two fitted curves; PNG too; bad input refused. */
static void test_plot(void)
{
    hda_master_fit *fit;
    hda_modulus_point p[12];
    int n;
    isd112_fit(&fit, p, &n);
    char dir[] = "/tmp/hda-master-XXXXXX", svg[64], png[64], cmd[256];
    CU_ASSERT_PTR_NOT_NULL_FATAL(mkdtemp(dir));
    snprintf(svg, sizeof svg, "%s/master.svg", dir);
    snprintf(png, sizeof png, "%s/master.png", dir);
    int rc = cli_plot_master(fit, p, n, svg);
    if (rc)
        fprintf(stderr, "  %s\n", hda_errmsg());
    CU_ASSERT_EQUAL(rc, HDA_OK);
    /* Well-formed XML, by Python's parser as the CLI tests check SVG. */
    snprintf(cmd, sizeof cmd,
             "python3 -c 'import sys, xml.dom.minidom; xml.dom.minidom.parse(sys.argv[1])' %s",
             svg);
    CU_ASSERT_EQUAL(system(cmd), 0);
    char *s = slurp(svg);
    CU_ASSERT_PTR_NOT_NULL_FATAL(s);
    /* The two fitted curves are the only strokes of PLOT_CURVE_WIDTH; cairo
     * fills each point set's dots as one path of one subpath ("M") a dot,
     * and a legend swatch's dot as its own: 2 n dots and 2 a temperature. */
    char width[32];
    snprintf(width, sizeof width, "stroke-width:%g;", PLOT_CURVE_WIDTH);
    int curves = count(s, width), dots = 0;
    const char *fill = "stroke:none;fill-rule:nonzero;fill:rgb(";
    for (const char *q = s; (q = strstr(q, fill)); q += strlen(fill)) {
        if (!strncmp(q + strlen(fill), "100%,100%,100%", 14))
            continue; /* the legend's box */
        const char *d = strstr(q, "d=\""), *end = d ? strchr(d + 3, '"') : NULL;
        for (const char *m = d; m && m < end && (m = strstr(m, "M ")) && m < end; m += 2)
            dots++;
    }
    printf("\n  master plot: %d fitted curves, %d dots (want 2 and %d)\n", curves, dots,
           2 * n + 2 * 3);
    CU_ASSERT_EQUAL(curves, 2);
    CU_ASSERT_EQUAL(dots, 2 * n + 2 * 3);
    free(s);
    CU_ASSERT_EQUAL(cli_plot_master(fit, p, n, png), HDA_OK);
    s = slurp(png);
    CU_ASSERT_PTR_NOT_NULL(s);
    CU_ASSERT(s && memcmp(s, "\x89PNG", 4) == 0);
    free(s);
    /* Refusals: no fit, a point below the WLF pole, too many temperatures,
     * an unknown extension. */
    CU_ASSERT_EQUAL(cli_plot_master(NULL, p, n, svg), HDA_EINPUT);
    hda_master_params q;
    hda_master_fit_params(fit, &q);
    hda_modulus_point cold = p[0];
    cold.temp_k = q.t_ref_k - q.c2 - 5;
    CU_ASSERT_EQUAL(cli_plot_master(fit, &cold, 1, svg), HDA_EINPUT);
    hda_modulus_point many[8];
    for (int i = 0; i < 8; i++)
        many[i] = p[0], many[i].temp_k = p[0].temp_k + i;
    CU_ASSERT_EQUAL(cli_plot_master(fit, many, 8, svg), HDA_EINPUT);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "at most 7 temperatures"));
    snprintf(cmd, sizeof cmd, "%s/master.pdf", dir);
    CU_ASSERT_EQUAL(cli_plot_master(fit, p, n, cmd), HDA_EINPUT);
    unlink(svg);
    unlink(png);
    rmdir(dir);
    plot_cleanup();
    hda_master_fit_free(fit);
}

/* Every refusal of the API, with its status and message. */
static void test_errors(void)
{
    hda_master_fit *fit = (hda_master_fit *)1;
    hda_modulus_point ok[6];
    for (int i = 0; i < 6; i++)
        ok[i] = (hda_modulus_point){100.0 * (i + 1), 290 + 10 * (i % 2), 1e6 * (i + 1), 0.8};
#define REFUSED(call, status, text)                                                      \
    do {                                                                                 \
        int rc_ = (call);                                                                \
        if (rc_ != (status) || !strstr(hda_errmsg(), (text)))                           \
            fprintf(stderr, "  line %d: status %d, \"%s\"; want %d, \"...%s...\"\n",    \
                    __LINE__, rc_, hda_errmsg(), (status), (text));                      \
        CU_ASSERT_EQUAL(rc_, (status));                                                  \
        CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), (text)));                            \
    } while (0)
    REFUSED(hda_master_fit_points(ok, 6, 0, NULL), HDA_EINPUT, "no result pointer");
    REFUSED(hda_master_fit_points(NULL, 6, 0, &fit), HDA_EINPUT, "no modulus points");
    CU_ASSERT_PTR_NULL(fit);
    REFUSED(hda_master_fit_points(ok, 0, 0, &fit), HDA_EINPUT, "no modulus points");
    static const struct {
        int field;
        double v;
        const char *text;
    } bad[] = {{0, NAN, "point 3: frequency f_hz must be positive and finite, got nan"},
               {0, -5, "frequency f_hz must be positive"},
               {1, INFINITY, "point 3: temperature temp_k must lie within 73.15 to 773.15 K, got inf"},
               {1, 50, "temperature temp_k must lie within 73.15 to 773.15 K, got 50"},
               {2, 0, "storage modulus must be positive and finite, got 0"},
               {2, -1e6, "storage modulus must be positive"},
               {3, -0.1, "loss factor eta must be positive and finite, got -0.1"},
               {3, 0, "loss factor eta must be positive"},
               {3, NAN, "loss factor eta must be positive"}};
    for (int k = 0; k < (int)(sizeof bad / sizeof *bad); k++) {
        hda_modulus_point q[6];
        memcpy(q, ok, sizeof q);
        double *f[4] = {&q[2].f_hz, &q[2].temp_k, &q[2].storage, &q[2].eta};
        *f[bad[k].field] = bad[k].v;
        REFUSED(hda_master_fit_points(q, 6, 0, &fit), HDA_EINPUT, bad[k].text);
        CU_ASSERT_PTR_NULL(fit);
    }
    /* Too few points: 3 over two temperatures (4 unknowns), 1 at one. */
    REFUSED(hda_master_fit_points(ok, 3, 0, &fit), HDA_EINPUT,
            "3 modulus points for 4 unknowns per curve (its slope and level, C1, C2); give at "
            "least 4");
    hda_modulus_point one = ok[0];
    REFUSED(hda_master_fit_points(&one, 1, 0, &fit), HDA_EINPUT,
            "1 modulus point for 2 unknowns per curve (its slope and level at one "
            "temperature); give at least 2");
    REFUSED(hda_master_fit_points(ok, 6, NAN, &fit), HDA_EINPUT, "not a number");
    REFUSED(hda_master_fit_points(ok, 6, 1000, &fit), HDA_EINPUT,
            "reference temperature 1000 K lies outside");

    /* Two temperatures whose G' ranges do not meet: the fit would shift
     * them decades apart, where no point fixes the curve or the shift. */
    hda_master_fit *apart = NULL;
    static const hda_modulus_point far[6] = {
        {100, 283.15, 2e6, 0.7},   {400, 283.15, 4e6, 0.5},   {1000, 283.15, 6e6, 0.4},
        {100, 303.15, 5e5, 0.95}, {400, 303.15, 1e6, 0.9}, {1000, 303.15, 1.5e6, 0.85}};
    REFUSED(hda_master_fit_points(far, 6, 0, &apart), HDA_ENUMERIC,
            "so the shift is not determined");
    CU_ASSERT_PTR_NULL(apart);

    CU_ASSERT_EQUAL_FATAL(hda_master_fit_points(ok, 6, 0, &fit), HDA_OK);
    double complex g;
    double v;
    REFUSED(hda_master_fit_modulus(fit, 0, 300, &g), HDA_EINPUT, "frequency 0 Hz must be");
    REFUSED(hda_master_fit_modulus(fit, NAN, 300, &g), HDA_EINPUT, "must be positive");
    REFUSED(hda_master_fit_modulus(fit, 100, NAN, &g), HDA_EINPUT, "not a number");
    REFUSED(hda_master_fit_modulus(fit, 100, 300, NULL), HDA_EINPUT, "no result pointer");
    REFUSED(hda_master_fit_modulus(NULL, 100, 300, &g), HDA_EINPUT, "no fit given");
    REFUSED(hda_master_fit_log_shift(fit, 300, NULL), HDA_EINPUT, "no fit given");
    hda_modulus_point worse = ok[0];
    worse.eta = -1;
    REFUSED(hda_master_fit_residuals(fit, &worse, 1, NULL, NULL), HDA_EINPUT,
            "loss factor eta must be positive");
    REFUSED(hda_master_fit_residuals(NULL, ok, 1, NULL, NULL), HDA_EINPUT, "no fit");
    REFUSED(hda_master_fit_residuals(fit, ok, -1, NULL, NULL), HDA_EINPUT, "no fit");
    hda_error_clear();
    CU_ASSERT_EQUAL(hda_master_fit_param(fit, 4, NULL, &v, NULL), HDA_EINPUT);
    CU_ASSERT_STRING_EQUAL(hda_errmsg(), ""); /* a loop's end is no error */
    REFUSED(hda_master_fit_param(NULL, 0, NULL, &v, NULL), HDA_EINPUT, "no fit given");

    FILE *sink = fopen("/dev/null", "w");
    CU_ASSERT_PTR_NOT_NULL_FATAL(sink);
    REFUSED(hda_master_fit_write_material(fit, "", "s", 1000, sink), HDA_EINPUT,
            "material name '' must be 1 to 63 letters");
    REFUSED(hda_master_fit_write_material(fit, NULL, "s", 1000, sink), HDA_EINPUT,
            "material name");
    REFUSED(hda_master_fit_write_material(fit, "two words", "s", 1000, sink), HDA_EINPUT,
            "material name 'two words'");
    REFUSED(hda_master_fit_write_material(fit, "a:b", "s", 1000, sink), HDA_EINPUT,
            "letters, digits or -_.+");
    char longname[80];
    memset(longname, 'x', 64);
    longname[64] = 0;
    REFUSED(hda_master_fit_write_material(fit, longname, "s", 1000, sink), HDA_EINPUT,
            "must be 1 to 63");
    REFUSED(hda_master_fit_write_material(fit, "m", "", 1000, sink), HDA_EINPUT,
            "needs a source");
    REFUSED(hda_master_fit_write_material(fit, "m", NULL, 1000, sink), HDA_EINPUT,
            "needs a source");
    REFUSED(hda_master_fit_write_material(fit, "m", "s", 0, sink), HDA_EINPUT,
            "density 0 kg/m^3 lies outside");
    REFUSED(hda_master_fit_write_material(fit, "m", "s", NAN, sink), HDA_EINPUT, "density");
    REFUSED(hda_master_fit_write_material(fit, "m", "s", 1000, NULL), HDA_EINPUT, "no fit");
    fclose(sink);
    /* A full device: the write fails as a numerical (I/O) failure. */
    FILE *full = fopen("/dev/full", "w");
    if (full) {
        REFUSED(hda_master_fit_write_material(fit, "m", "s", 1000, full), HDA_ENUMERIC,
                "could not write material 'm'");
        fclose(full);
    }
    hda_master_fit_free(fit);
    hda_master_fit_free(NULL);
#undef REFUSED
}

static const unit_test tests[] = {
    {"ISD112-master recovered within 5 % (seeds x temperature sets)", test_isd112_master_recovery},
    {"imposed WLF shift on ISD112-zener recovered", test_zener_wlf_recovery},
    {"residuals and parameters", test_residuals},
    {"the written material loads and matches the fit", test_write_material},
    {"one temperature: no shift", test_one_temperature},
    {"plot (SVG well-formed, PNG)", test_plot},
    {"errors", test_errors},
    {NULL, NULL}};

int main(void) { return unit_run("master", tests); }
