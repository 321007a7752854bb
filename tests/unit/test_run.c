/* Unit tests of the analysis object (hda/run.h): on a seeded family of
 * beams with and without a cld patch its results are those of the
 * lower-level calls; every error path; its lifecycle at every stage. */
#include <string.h>
#include "hda/hda.h"
#include "../../core/src/internal.h"
#include "unit.h"

static hda_plugins plugins;

/* A deterministic generator (xorshift64*), so that a failure names its seed. */
static unsigned long long rng_state;
static double uniform(double a, double b)
{
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    const double u = (double)((rng_state * 2685821657736338717ull) >> 11) * 0x1.0p-53;
    return a + (b - a) * u;
}

static hda_config *load(const char *yaml)
{
    hda_config *cfg = NULL;
    if (hda_config_load_string(yaml, "t.yaml", unit_datadir(), &cfg) != HDA_OK) {
        fprintf(stderr, "  config: %s\n%s\n", hda_errmsg(), yaml);
        return NULL;
    }
    return cfg;
}

/* The analysis of cfg with the default options and no progress bar, run:
 * its status, the analysis in *a either way (NULL when it could not be
 * made). */
static int analyse(const hda_config *cfg, hda_analysis **a)
{
    hda_analysis_opts o = hda_analysis_defaults();
    o.progress = NULL;
    int rc = hda_analysis_new(cfg, &plugins, &o, a);
    return rc ? rc : hda_analysis_run(*a);
}

/* Beam k of the family of seed: length, thickness, supports, mesh and,
 * for odd k, a cld patch somewhere along it. */
static void family_beam(unsigned long long seed, int k, char *buf, size_t len)
{
    rng_state = seed * 0x9E3779B97F4A7C15ull + (unsigned long long)k + 1;
    static const char *const bcs[] = {"clamped-free", "clamped-clamped", "pinned-pinned",
                                      "clamped-pinned"};
    const char *bc = bcs[(int)uniform(0, 4) % 4];
    const double L = uniform(150, 500), t = uniform(1, 4), x0 = uniform(0.05, 0.5);
    const double l = uniform(0.1, 0.4);
    int n = snprintf(buf, len,
                     "hda: 1\nname: family %d\nbeam: {length: %.3f mm, width: 30 mm, thickness: "
                     "%.3f mm, material: %s, boundary: %s}\nmesh: {elements: %d}\n"
                     "analysis: {modes: 3, temperature: 20 degC, force_at: 0.03, response_at: "
                     "0.9, band: [1 Hz, 5000 Hz]}\n",
                     k, L, t, k % 4 < 2 ? "Al-6082" : "steel", bc, 40 + 10 * (k % 5));
    if (k % 2)
        snprintf(buf + n, len - (size_t)n,
                 "patches:\n  - method: cld\n    span: [%.4f, %.4f]\n    core: {material: "
                 "ISD112, thickness: 0.254 mm}\n    constraining: {material: Al-6082, "
                 "thickness: 0.5 mm}\n",
                 x0, x0 + l);
}

/* The analysis against hda_model_from_config_subset, hda_modes_solve,
 * hda_mode_at_own_frequency, hda_loss_mse, hda_loss_complex, hda_mode_band
 * and hda_loss_half_power called one by one: the same numbers. */
static void test_family(void)
{
    const unsigned long long seed = getenv("HDA_SEED") ? strtoull(getenv("HDA_SEED"), NULL, 0)
                                                       : 20261215ull;
    int compared = 0;
    for (int k = 0; k < 8; k++) {
        char yaml[2048];
        family_beam(seed, k, yaml, sizeof yaml);
        hda_config *cfg = load(yaml);
        CU_ASSERT_PTR_NOT_NULL_FATAL(cfg);
        hda_analysis *a = NULL;
        int rc = analyse(cfg, &a);
        if (rc)
            fprintf(stderr, "  seed %llu beam %d: %s\n", seed, k, hda_errmsg());
        CU_ASSERT_EQUAL_FATAL(rc, HDA_OK);
        const hda_analysis_result *res = hda_analysis_result_of(a);
        CU_ASSERT_PTR_NOT_NULL_FATAL(res);
        CU_ASSERT_EQUAL(res->nmodes, 3);
        /* The same pipeline by hand. */
        hda_model *m = NULL, *bare = NULL;
        hda_modes *bm = NULL;
        CU_ASSERT_EQUAL_FATAL(hda_model_from_config_subset(cfg, &plugins, NULL, 1, &m), HDA_OK);
        CU_ASSERT_EQUAL_FATAL(hda_model_bare(cfg, &bare), HDA_OK);
        CU_ASSERT_EQUAL_FATAL(hda_modes_solve(bare, 100.0, 4, &bm), HDA_OK);
        CU_ASSERT_EQUAL(m->npatch, k % 2);
        CU_ASSERT_EQUAL(res->active, 0);
        UNIT_REL(res->beam_mass, m->beam_mass, 1e-15);
        double f[5] = {0}, *phi = malloc((size_t)m->ndof * sizeof *phi);
        double *frac = malloc((size_t)m->nlayer * sizeof *frac);
        for (int r = 1; r <= 4; r++) {
            const int ib = hda_modes_bending(bm, r);
            CU_ASSERT_FATAL(ib >= 0);
            CU_ASSERT_EQUAL_FATAL(hda_mode_at_own_frequency(m, r, bm->freq_hz[ib], &f[r], phi),
                                  HDA_OK);
            if (r == 4)
                break;
            const hda_mode_result *mr = &res->mode[r - 1];
            double mse, fc, ec;
            CU_ASSERT_EQUAL(hda_loss_mse(m, f[r], phi, &mse, frac), HDA_OK);
            CU_ASSERT_EQUAL(hda_loss_complex(m, f[r], phi, &fc, &ec, NULL), HDA_OK);
            const double fr = fabs(f[r] - bm->freq_hz[ib]) < 1e-9 * bm->freq_hz[ib]
                                  ? bm->freq_hz[ib] : f[r];
            if (!(fabs(mr->f - fr) <= 1e-12 * fr))
                fprintf(stderr, "  seed %llu beam %d mode %d\n", seed, k, r);
            UNIT_REL(mr->f, fr, 1e-12);
            UNIT_REL(mr->f_bare, bm->freq_hz[ib], 1e-15);
            CU_ASSERT(mr->found && mr->has_mse && mr->has_complex);
            UNIT_REL(mr->mse, mse, 1e-12);
            UNIT_REL(mr->complex_eta, ec, 1e-12);
            UNIT_REL(mr->f_complex, fc, 1e-12);
            /* Energies by layer name: the shares add up to one. */
            double sum = 0;
            for (int j = 0; j < res->nlayer_names; j++)
                sum += mr->energy[j];
            UNIT_REL(sum, 1.0, 1e-9);
            compared++;
        }
        for (int r = 1; r <= 3; r++) {
            const hda_mode_result *mr = &res->mode[r - 1];
            double band[2];
            hda_half_power hp;
            hda_mode_band(r > 1 ? res->mode[r - 2].f : 0, mr->f, r < 3 ? res->mode[r].f : f[4],
                          band);
            const double L = cfg->beam.length;
            const int hrc = hda_loss_half_power(m, 1, cfg->analysis.force_at * L,
                                                cfg->analysis.response_at * L, band[0], band[1],
                                                &hp);
            CU_ASSERT_EQUAL(mr->has_hp, hrc == HDA_OK && isfinite(hp.eta));
            if (mr->has_hp)
                UNIT_REL(mr->hp.eta, hp.eta, 1e-12);
            else
                CU_ASSERT(mr->hp_note[0] != '\0'); /* a reason, never an empty note */
            hda_error_clear();
        }
        UNIT_REL(res->f_next, f[4], 1e-12);
        free(phi);
        free(frac);
        hda_modes_free(bm);
        hda_model_free(bare);
        hda_model_free(m);
        hda_analysis_free(a);
        hda_config_free(cfg);
    }
    CU_ASSERT_EQUAL(compared, 24);
}

static const char *const two_patches =
    "hda: 1\nname: two\nbeam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: "
    "Al-6082, boundary: clamped-free}\nmesh: {elements: 60}\nanalysis: {modes: 2, temperature: "
    "20 degC, force_at: 0.02, response_at: 1.0, band: [1 Hz, 1000 Hz]}\npatches:\n"
    "  - {method: cld, span: [0.1, 0.3], core: {material: ISD112, thickness: 0.254 mm}, "
    "constraining: {material: Al-6082, thickness: 0.5 mm}}\n"
    "  - {method: cld, span: [0.5, 0.7], core: {material: ISD112, thickness: 0.254 mm}, "
    "constraining: {material: Al-6082, thickness: 0.5 mm}}\n";

/* keep drops patches: the model has the kept ones only, and keeping none is
 * the bare beam's frequencies. */
static void test_keep(void)
{
    hda_config *cfg = load(two_patches);
    CU_ASSERT_PTR_NOT_NULL_FATAL(cfg);
    const unsigned char keep1[2] = {0, 1}, none[2] = {0, 0};
    hda_analysis_opts o = hda_analysis_defaults();
    o.progress = NULL;
    o.keep = keep1;
    o.nkeep = 2;
    hda_analysis *a = NULL;
    CU_ASSERT_EQUAL_FATAL(hda_analysis_new(cfg, &plugins, &o, &a), HDA_OK);
    CU_ASSERT_EQUAL(hda_analysis_model(a)->npatch, 1);
    CU_ASSERT_DOUBLE_EQUAL(hda_analysis_model(a)->patch[0].span[0], 0.5, 1e-15);
    hda_analysis_free(a);
    o.keep = none;
    o.what = 0; /* modes only */
    CU_ASSERT_EQUAL_FATAL(hda_analysis_new(cfg, &plugins, &o, &a), HDA_OK);
    CU_ASSERT_EQUAL_FATAL(hda_analysis_run(a), HDA_OK);
    const hda_analysis_result *res = hda_analysis_result_of(a);
    for (int r = 1; r <= 2; r++) {
        CU_ASSERT_DOUBLE_EQUAL(res->mode[r - 1].f, res->mode[r - 1].f_bare, 0);
        CU_ASSERT(!res->mode[r - 1].has_hp && !res->mode[r - 1].has_complex);
    }
    /* run twice: refused */
    CU_ASSERT_EQUAL(hda_analysis_run(a), HDA_EINPUT);
    hda_analysis_free(a);
    hda_config_free(cfg);
}

/* Each error path: a clear status and sentence, *out NULL, nothing leaked. */
static void test_errors(void)
{
    hda_config *cfg = load(two_patches);
    CU_ASSERT_PTR_NOT_NULL_FATAL(cfg);
    hda_analysis *a = (hda_analysis *)&a; /* must be set to NULL */
    const unsigned char keep3[3] = {1, 1, 1}, keep2[2] = {1, 7}, sel[2] = {0, 0};
    hda_analysis_opts o = hda_analysis_defaults();
    struct {
        const char *what, *says;
        hda_analysis_opts o;
        int status;
    } cases[] = {
        {"keep array too long", "keep array has 3 entries but t.yaml has 2 patches", o, HDA_EINPUT},
        {"keep value 7", "keep[1] is 7", o, HDA_EINPUT},
        {"too many modes", "21 modes asked for", o, HDA_EINPUT},
        {"negative modes", "-1 modes asked for", o, HDA_EINPUT},
        {"select selects none", "selects no mode", o, HDA_EINPUT},
        {"unknown what flag", "unknown flags 0x8", o, HDA_EINPUT},
    };
    cases[0].o.keep = keep3, cases[0].o.nkeep = 3;
    cases[1].o.keep = keep2, cases[1].o.nkeep = 2;
    cases[2].o.modes = 21;
    cases[3].o.modes = -1;
    cases[4].o.select = sel, cases[4].o.modes = 2;
    cases[5].o.what = 8;
    for (size_t k = 0; k < sizeof cases / sizeof *cases; k++) {
        a = (hda_analysis *)&a;
        const int rc = hda_analysis_new(cfg, &plugins, &cases[k].o, &a);
        const int says = strstr(hda_errmsg(), cases[k].says) != NULL;
        if (rc != cases[k].status || !says || a)
            fprintf(stderr, "  %s: status %d, want %d; message '%s', want '%s'\n", cases[k].what,
                    rc, cases[k].status, hda_errmsg(), cases[k].says);
        CU_ASSERT_EQUAL(rc, cases[k].status);
        CU_ASSERT(says);
        CU_ASSERT_PTR_NULL(a);
    }
    CU_ASSERT_EQUAL(hda_analysis_new(NULL, &plugins, NULL, &a), HDA_EINPUT);
    hda_config_free(cfg);

    /* A patch whose method is not loaded: the plugin's absence, located. */
    hda_config *unknown = load("hda: 1\nname: u\nbeam: {length: 286.8 mm, width: 40 mm, "
                               "thickness: 2 mm, material: Al-6082, boundary: clamped-free}\n"
                               "patches:\n  - {method: tmd, span: [0.1, 0.2]}\n");
    CU_ASSERT_PTR_NOT_NULL_FATAL(unknown);
    a = (hda_analysis *)&a;
    int rc = hda_analysis_new(unknown, &plugins, NULL, &a);
    if (rc == HDA_OK || !strstr(hda_errmsg(), "tmd"))
        fprintf(stderr, "  unknown method: status %d, '%s'\n", rc, hda_errmsg());
    CU_ASSERT(rc == HDA_EINPUT || rc == HDA_EPLUGIN);
    CU_ASSERT(strstr(hda_errmsg(), "t.yaml:5:14: patches[0].method: unknown method 'tmd'") != NULL);
    CU_ASSERT_PTR_NULL(a);
    /* keeping none of its patches needs no method */
    const unsigned char none[1] = {0};
    hda_analysis_opts o0 = hda_analysis_defaults();
    o0.keep = none, o0.nkeep = 1, o0.progress = NULL, o0.what = 0;
    CU_ASSERT_EQUAL(hda_analysis_new(unknown, &plugins, &o0, &a), HDA_OK);
    hda_analysis_free(a);
    hda_config_free(unknown);

    /* A model that fails: two cld patches overlapping on one face fail the
     * build, located, and leave no half-built object. */
    hda_config *overlap =
        load("hda: 1\nname: o\nbeam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, "
             "material: Al-6082, boundary: clamped-free}\npatches:\n"
             "  - {method: cld, span: [0.1, 0.3], core: {material: ISD112, thickness: 0.254 mm}, "
             "constraining: {material: Al-6082, thickness: 0.5 mm}}\n"
             "  - {method: cld, span: [0.2, 0.4], core: {material: ISD112, thickness: 0.254 mm}, "
             "constraining: {material: Al-6082, thickness: 0.5 mm}}\n");
    CU_ASSERT_PTR_NOT_NULL_FATAL(overlap);
    a = (hda_analysis *)&a;
    rc = hda_analysis_new(overlap, &plugins, NULL, &a);
    if (rc != HDA_EINPUT || !strstr(hda_errmsg(), "t.yaml:6:25: patches[1].span"))
        fprintf(stderr, "  overlap: status %d, '%s'\n", rc, hda_errmsg());
    CU_ASSERT_EQUAL(rc, HDA_EINPUT);
    CU_ASSERT(strstr(hda_errmsg(), "t.yaml:6:25: patches[1].span") != NULL);
    CU_ASSERT_PTR_NULL(a);
    hda_config_free(overlap);
    hda_error_clear();
}

/* hda_analysis_free at every stage, and NULL: ASan and valgrind see no leak
 * or double free. */
static void test_lifecycle(void)
{
    hda_analysis_free(NULL);
    hda_config *cfg = load(two_patches);
    CU_ASSERT_PTR_NOT_NULL_FATAL(cfg);
    hda_analysis *a = NULL;
    hda_analysis_opts o = hda_analysis_defaults();
    o.progress = NULL;
    o.check = 0;
    CU_ASSERT_EQUAL_FATAL(hda_analysis_new(cfg, &plugins, &o, &a), HDA_OK);
    CU_ASSERT_PTR_NULL(hda_analysis_result_of(a)); /* not run yet */
    hda_analysis_free(a);                          /* built, never checked or run */
    CU_ASSERT_EQUAL_FATAL(hda_analysis_new(cfg, &plugins, &o, &a), HDA_OK);
    CU_ASSERT_EQUAL(hda_analysis_check(a), HDA_OK);
    hda_analysis_free(a); /* checked, not run */
    const unsigned char sel[2] = {0, 1};
    o.select = sel;
    o.modes = 2;
    CU_ASSERT_EQUAL_FATAL(hda_analysis_new(cfg, &plugins, &o, &a), HDA_OK);
    CU_ASSERT_EQUAL(hda_analysis_run(a), HDA_OK);
    const hda_analysis_result *res = hda_analysis_result_of(a);
    /* mode 1 not selected: its frequency only */
    CU_ASSERT(res->mode[0].found && !res->mode[0].has_mse && !res->mode[0].has_hp);
    CU_ASSERT(res->mode[1].has_mse && res->mode[1].has_hp);
    hda_analysis_free(a); /* run */
    hda_config_free(cfg);
    /* the response rule refuses a model without a config */
    hda_beam b = {0.3, 0.04, 0.002, 70e9, 2700, 1e-4, {HDA_BC_CLAMPED, HDA_BC_FREE},
                  HDA_CLAMP_BASE};
    hda_model *m = NULL;
    CU_ASSERT_EQUAL_FATAL(hda_model_new(&b, 293.15, &m), HDA_OK);
    hda_half_power hp;
    CU_ASSERT_EQUAL(hda_response_half_power(m, 10, 30, &hp), HDA_EINPUT);
    hda_model_free(m);
}

/* The half-power search on the reduced receptance against the same search
 * on full solves throughout (hda_loss_half_power_full, core/src/loss.c): on
 * a seeded family of beams with every pair of ends, bare (a peak as sharp
 * as eta = 1e-4), with a cld patch (a core whose modulus changes with
 * frequency) or with a tuned PPF loop closed, the same status and, where
 * both find the peak, eta and f_peak within 2e-5 of each other; and on most
 * of them in at most 17 full solves, against some 70. */
static void test_reduced_half_power(void)
{
    const unsigned long long seed = getenv("HDA_SEED") ? strtoull(getenv("HDA_SEED"), NULL, 0)
                                                       : 20261225ull;
    static const char *const ends[] = {"clamped", "pinned", "roller", "free", "sliding"};
    int compared = 0, reduced = 0, statuses = 0;
    for (int k = 0; k < 30; k++) {
        rng_state = seed * 0x9E3779B97F4A7C15ull + (unsigned long long)k + 1;
        const int kind = k % 3;
        const double L = uniform(150, 600), t = uniform(1, 5), x0 = uniform(0.05, 0.5);
        char yaml[2048];
        int n = snprintf(yaml, sizeof yaml,
                         "hda: 1\nname: reduced %d\nbeam: {length: %.3f mm, width: 40 mm, "
                         "thickness: %.3f mm, material: %s, boundary: %s-%s}\nmesh: "
                         "{elements: %d}\nanalysis: {modes: 3, temperature: 20 degC, force_at: "
                         "%.3f, response_at: %.3f, band: [1 Hz, 8000 Hz]}\n",
                         k, L, t, k % 4 < 2 ? "Al-6082" : "steel", ends[k % 5],
                         ends[(k / 5 + k) % 5], 40 + 20 * (k % 4), uniform(0.02, 0.4),
                         uniform(0.6, 1.0));
        if (kind == 1)
            snprintf(yaml + n, sizeof yaml - (size_t)n,
                     "patches:\n  - {method: cld, span: [%.4f, %.4f], core: {material: ISD112, "
                     "thickness: 0.254 mm}, constraining: {material: Al-6082, thickness: "
                     "0.5 mm}}\n", x0, x0 + uniform(0.1, 0.4));
        else if (kind == 2)
            snprintf(yaml + n, sizeof yaml - (size_t)n,
                     "patches:\n  - {method: piezo-ad, span: [%.4f, %.4f], transducer: "
                     "P-876.A12, actuator: top, sensor: bottom, controller: {law: ppf, mode: 1, "
                     "tune: true}, amplifier: {gain: 1, v_max: 100 V}}\n", x0, x0 + 0.2);
        hda_config *cfg = load(yaml);
        CU_ASSERT_PTR_NOT_NULL_FATAL(cfg);
        hda_analysis *a = NULL;
        int rc = analyse(cfg, &a);
        if (rc) {
            /* A loop the tuning cannot close on this beam: no receptance to
             * compare, and the status says why. */
            CU_ASSERT(kind == 2 && hda_errmsg()[0]);
            hda_error_clear();
            hda_analysis_free(a);
            hda_config_free(cfg);
            continue;
        }
        const hda_analysis_result *res = hda_analysis_result_of(a);
        const hda_model *m = hda_analysis_model(a);
        for (int r = 1; r <= res->nmodes; r++) {
            double band[2];
            hda_mode_band(r > 1 ? res->mode[r - 2].f : 0, res->mode[r - 1].f,
                          r < res->nmodes ? res->mode[r].f : res->f_next, band);
            const double xi = cfg->analysis.force_at * L * 1e-3;
            const double xo = cfg->analysis.response_at * L * 1e-3;
            hda_half_power hr, hf;
            const int rr = hda_loss_half_power(m, 1, xi, xo, band[0], band[1], &hr);
            hda_error_clear();
            const int rf = hda_loss_half_power_full(m, 1, xi, xo, band[0], band[1], &hf);
            hda_error_clear();
            CU_ASSERT_EQUAL(rr, rf);
            statuses++;
            if (rr || rf)
                continue;
            const double de = fabs(hr.eta - hf.eta) / hf.eta;
            const double dp = fabs(hr.f_peak - hf.f_peak) / hf.f_peak;
            if (!(de <= 2e-5 && dp <= 2e-5))
                fprintf(stderr, "  seed %llu beam %d mode %d: eta %.9g against %.9g, f_peak "
                        "%.9g against %.9g\n", seed, k, r, hr.eta, hf.eta, hr.f_peak, hf.f_peak);
            CU_ASSERT(de <= 2e-5 && dp <= 2e-5);
            compared++;
            reduced += hr.evaluations <= 17;
        }
        hda_analysis_free(a);
        hda_config_free(cfg);
    }
    if (!(compared >= 45 && reduced >= 0.8 * compared))
        fprintf(stderr, "  seed %llu: %d of %d statuses found a peak, %d on the reduced model\n",
                seed, compared, statuses, reduced);
    CU_ASSERT(compared >= 45);
    CU_ASSERT(reduced >= 0.8 * compared);
}

static const unit_test tests[] = {
    {"a family of beams: the lower-level calls' numbers", test_family},
    {"keep arrays", test_keep},
    {"error paths", test_errors},
    {"lifecycle", test_lifecycle},
    {"the reduced half-power search against full solves", test_reduced_half_power},
    {NULL, NULL}};

int main(void)
{
    const char *build = getenv("HDA_BUILD") ? getenv("HDA_BUILD") : "build";
    char file[512];
    static const char *const names[] = {"cld", "piezo-ad", NULL};
    for (int i = 0; names[i]; i++) {
        snprintf(file, sizeof file, "%s/lib/hda/plugins/%s.so", build, names[i]);
        if (hda_plugins_load_file(&plugins, file) != HDA_OK) {
            fprintf(stderr, "test_run: %s\n", hda_errmsg());
            return 1;
        }
    }
    hda_set_verbosity(-1);
    int rc = unit_run("run", tests);
    hda_plugins_unload(&plugins);
    return rc;
}
