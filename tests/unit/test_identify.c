/* hda identify's library part: synthetic measurements made by hda's own
 * forward model from ISD112-master on the shipped sandwich and Oberst
 * specimens, recovered by the FE inversion (and by ASTM E756, whose errors
 * are printed), a master curve through them, the closed forms against their
 * own derivation, the paper's constant fit, and every input error. */
#include <complex.h>
#include <stdint.h>
#include <string.h>
#include "hda/hda.h"
#include "hda/identify.h"
#include "hda/master.h"
#include "unit.h"

static hda_plugins plugins;

/* ---- Helpers ---------------------------------------------------------- */

/* xorshift64*: a seeded stream that is the same on every machine. */
static double uniform(uint64_t *s)
{
    *s ^= *s >> 12;
    *s ^= *s << 25;
    *s ^= *s >> 27;
    return ((*s * 2685821657736338717ull) >> 11) * (1.0 / 9007199254740992.0);
}

/* A deviate uniform in [-1, 1): noise of a bounded measurement error. */
static double symmetric(uint64_t *s)
{
    return 2 * uniform(s) - 1;
}

static hda_config *load(const char *file)
{
    hda_config *cfg = NULL;
    int rc = hda_config_load(file, unit_datadir(), &cfg);
    if (rc)
        fprintf(stderr, "  %s: %s\n", file, hda_errmsg());
    CU_ASSERT_EQUAL_FATAL(rc, HDA_OK);
    return cfg;
}

/* The specimen's identify: block, and its measured: one where it has one
 * (the tests replace the points with their own). */
static int spec_read(const hda_config *cfg, hda_identify_spec *spec)
{
    const int has = hda_node_present(hda_node_get(hda_doc_root(cfg->doc), "measured"));
    int rc = hda_identify_spec_read(cfg, has, spec);
    if (rc)
        fprintf(stderr, "  %s\n", hda_errmsg());
    return rc;
}

/* A synthetic campaign: 3 temperatures x 4 modes of cfg's specimen with the
 * identified layer's modulus that of ISD112-master times scale (3 for a
 * free layer's E = 3 G), the loss factors with relative errors uniform in
 * +-sd_eta and the frequencies in +-sd_f (seeded).  truth[i] is the material's
 * modulus (scaled) at the point's true frequency. */
static int synthesize(const hda_config *cfg, hda_identify_spec *spec, double scale,
                      const double T_c[3], uint64_t seed, double sd_eta, double sd_f,
                      double complex *truth)
{
    const hda_material *mat = hda_library_material(cfg->lib, "ISD112-master");
    hda_model *bare = NULL;
    hda_modes *md = NULL;
    int rc = hda_model_bare(cfg, &bare);
    if (!rc)
        rc = hda_modes_solve(bare, 100, 4, &md);
    uint64_t s = seed * 0x9E3779B97F4A7C15ull + 1;
    spec->npoint = 0;
    for (int t = 0; t < 3 && !rc; t++)
        for (int r = 1; r <= 4 && !rc; r++) {
            hda_measured *p = &spec->point[spec->npoint];
            memset(p, 0, sizeof *p);
            p->mode = r;
            p->temp_k = T_c[t] + 273.15;
            p->bare_hz = md->freq_hz[hda_modes_bending(md, r)];
            rc = hda_identify_forward(cfg, &plugins, spec, r, p->temp_k, mat, scale, 0, p->bare_hz,
                                      &p->f_hz, &p->eta);
            if (!rc && !(rc = hda_material_modulus(mat, p->f_hz, p->temp_k,
                                                   &truth[spec->npoint])))
                truth[spec->npoint] *= scale;
            p->f_hz *= 1 + sd_f * symmetric(&s);
            p->bare_hz *= 1 + sd_f * symmetric(&s);
            p->eta *= 1 + sd_eta * symmetric(&s);
            snprintf(p->where, sizeof p->where, "synthetic point %d", spec->npoint + 1);
            spec->npoint++;
        }
    if (rc)
        fprintf(stderr, "  synthesis failed: %s\n", hda_errmsg());
    hda_modes_free(md);
    hda_model_free(bare);
    return rc;
}

typedef struct recovery {
    double fe_storage, fe_eta, astm_storage, astm_eta; /* largest |relative error| */
    int astm_n;                                        /* points ASTM reduced */
    double master_storage, master_eta;                 /* the fit against the material */
} recovery;

/* The master curve through the FE points against the material itself at
 * each measured temperature, at 8 frequencies spanning the measured ones
 * (the reduced frequencies the points cover). */
static int check_master(const hda_identify_spec *spec, const hda_identify_result *res,
                        const hda_material *mat, double scale, recovery *rv)
{
    hda_modulus_point mp[HDA_MAX_MEASURED];
    int n = 0;
    for (int i = 0; i < res->npoint; i++)
        mp[n++] = (hda_modulus_point){spec->point[i].f_hz, spec->point[i].temp_k,
                                      res->fe[i].storage / scale, res->fe[i].eta};
    hda_master_fit *fit = NULL;
    int rc = hda_master_fit_points(mp, n, 0, &fit);
    for (int t = 0; !rc && t < 3; t++) {
        const double T = spec->point[4 * t].temp_k;
        const double f0 = spec->point[4 * t].f_hz, f1 = spec->point[4 * t + 3].f_hz;
        for (int k = 0; k < 8 && !rc; k++) {
            const double f = f0 * pow(f1 / f0, k / 7.0);
            double complex gf, gm;
            if (!(rc = hda_master_fit_modulus(fit, f, T, &gf)) &&
                !(rc = hda_material_modulus(mat, f, T, &gm))) {
                rv->master_storage = fmax(rv->master_storage, fabs(creal(gf) / creal(gm) - 1));
                rv->master_eta = fmax(rv->master_eta, fabs((cimag(gf) / creal(gf)) /
                                                                (cimag(gm) / creal(gm)) - 1));
            }
        }
    }
    hda_master_fit_free(fit);
    return rc;
}

/* Runs the identification of a synthetic campaign and measures the errors. */
static int recover(const char *file, double scale, const double T_c[3], uint64_t seed,
                   double sd_eta, double sd_f, recovery *rv)
{
    hda_config *cfg = load(file);
    hda_identify_spec *spec = calloc(1, sizeof *spec);
    hda_identify_result *res = calloc(1, sizeof *res);
    double complex truth[HDA_MAX_MEASURED];
    memset(rv, 0, sizeof *rv);
    int rc = spec_read(cfg, spec);
    if (!rc)
        rc = synthesize(cfg, spec, scale, T_c, seed, sd_eta, sd_f, truth);
    if (!rc)
        rc = hda_identify_run(cfg, &plugins, spec, res);
    CU_ASSERT_EQUAL(rc, HDA_OK);
    if (!rc) {
        CU_ASSERT_EQUAL(res->nfailed, 0);
        for (int i = 0; i < res->npoint; i++) {
            const double g = creal(truth[i]), eta = cimag(truth[i]) / g;
            if (res->fe[i].status != HDA_OK)
                fprintf(stderr, "  %s seed %llu: %s\n", file, (unsigned long long)seed,
                        res->fe[i].note);
            rv->fe_storage = fmax(rv->fe_storage, fabs(res->fe[i].storage / g - 1));
            rv->fe_eta = fmax(rv->fe_eta, fabs(res->fe[i].eta / eta - 1));
            if (res->astm[i].ok) {
                rv->astm_n++;
                rv->astm_storage = fmax(rv->astm_storage, fabs(res->astm[i].storage / g - 1));
                rv->astm_eta = fmax(rv->astm_eta, fabs(res->astm[i].eta / eta - 1));
            }
        }
        rc = check_master(spec, res, hda_library_material(cfg->lib, "ISD112-master"), scale,
                          rv);
        if (rc)
            fprintf(stderr, "  master curve: %s\n", hda_errmsg());
        CU_ASSERT_EQUAL(rc, HDA_OK);
    }
    free(spec);
    free(res);
    hda_config_free(cfg);
    return rc;
}

static const char *const SANDWICH = "configs/examples/identify/sandwich.yaml";
static const char *const OBERST = "configs/examples/identify/oberst.yaml";
static const double T_SANDWICH[3] = {0, 20, 40}, T_OBERST[3] = {-10, -5, 0};

/* ---- Tests -------------------------------------------------------------- */

/* Without noise the inversion is the forward model's inverse: to 1e-6. */
static void test_exact(void)
{
    recovery rv;
    recover(SANDWICH, 1, T_SANDWICH, 0, 0, 0, &rv);
    printf("\n  sandwich, no noise: FE %.2g / %.2g, ASTM %.3g / %.3g (G', eta; %d points)",
           rv.fe_storage, rv.fe_eta, rv.astm_storage, rv.astm_eta, rv.astm_n);
    UNIT_REL(1 + rv.fe_storage, 1, 1e-6);
    UNIT_REL(1 + rv.fe_eta, 1, 1e-6);
    recover(OBERST, 3, T_OBERST, 0, 0, 0, &rv);
    printf("\n  Oberst, no noise: FE %.2g / %.2g, ASTM %.3g / %.3g (E', eta; %d points)",
           rv.fe_storage, rv.fe_eta, rv.astm_storage, rv.astm_eta, rv.astm_n);
    UNIT_REL(1 + rv.fe_storage, 1, 1e-6);
    UNIT_REL(1 + rv.fe_eta, 1, 1e-6);
}

/* 1 % noise on the loss factors, 0.1 % on the frequencies (docs/identify.md
 * says why), over seeds: the FE inversion within 3 %, the master curve
 * within 5 % of the material over the measured range. */
static void noisy(const char *file, double scale, const double T[3], const char *what)
{
    for (uint64_t seed = 1; seed <= 4; seed++) {
        recovery rv;
        recover(file, scale, T, seed, 0.01, 0.001, &rv);
        printf("\n  %s seed %llu: FE %.2f %% / %.2f %%, ASTM %.1f %% / %.1f %% (%d points), "
               "master %.2f %% / %.2f %%", what, (unsigned long long)seed, 100 * rv.fe_storage,
               100 * rv.fe_eta, 100 * rv.astm_storage, 100 * rv.astm_eta, rv.astm_n,
               100 * rv.master_storage, 100 * rv.master_eta);
        if (!(rv.fe_storage <= 0.03 && rv.fe_eta <= 0.03 && rv.master_storage <= 0.05 &&
              rv.master_eta <= 0.05))
            fprintf(stderr, "  %s seed %llu: FE got %.3g / %.3g, want <= 0.03; master got "
                    "%.3g / %.3g, want <= 0.05\n", what, (unsigned long long)seed, rv.fe_storage,
                    rv.fe_eta, rv.master_storage, rv.master_eta);
        CU_ASSERT(rv.fe_storage <= 0.03);
        CU_ASSERT(rv.fe_eta <= 0.03);
        CU_ASSERT(rv.master_storage <= 0.05);
        CU_ASSERT(rv.master_eta <= 0.05);
    }
}

static void test_noisy_sandwich(void)
{
    noisy(SANDWICH, 1, T_SANDWICH, "sandwich");
}

static void test_noisy_oberst(void)
{
    noisy(OBERST, 3, T_OBERST, "Oberst");
}

/* The closed forms invert their own forward relations exactly: the
 * sandwich's D*(k) of THEORY §10 with k = beta L / L, the Oberst beam's
 * two-layer rigidity and energy share (docs/identify.md). */
static void test_astm_algebra(void)
{
    hda_config *cfg = load(SANDWICH);
    hda_identify_spec spec;
    CU_ASSERT_EQUAL_FATAL(spec_read(cfg, &spec), HDA_OK);
    const double L = 0.18, h1 = 1e-3, h2 = 0.254e-3, h1o = 0.5e-3, E1 = 70e9, rho1 = 2700, rho2 = 1000;
    const double kL[4] = {1.875104, 4.694091, 7.854757, 10.995541};
    uint64_t s = 7;
    for (int k = 0; k < 20; k++) {
        const int r = 1 + k % 4;
        const double complex G = pow(10, 5 + 2 * uniform(&s)) * (1 + I * (0.2 + uniform(&s)));
        const double kk = kL[r - 1] / L, b = 1;
        const double Ebar = b * E1 * h1 / 2, d = h2 + h1, Df = b * E1 * h1 * h1 * h1 / 6;
        const double complex g = (G * b / h2) / Ebar;
        const double complex D = Df + Ebar * d * d * g / (kk * kk + g);
        const double complex ratio2 = D / (b * E1 * h1 * h1 * h1 / 12) /
                                      (2 + rho2 * h2 / (rho1 * h1));
        hda_measured p = {.mode = r, .temp_k = 293.15};
        p.bare_hz = kk * kk * sqrt(E1 * h1 * h1 / (12 * rho1)) / (2 * M_PI);
        p.f_hz = p.bare_hz * sqrt(creal(ratio2));
        p.eta = cimag(ratio2) / creal(ratio2);
        hda_astm_point a;
        const char *kind;
        char why[200];
        CU_ASSERT_EQUAL(hda_identify_astm(cfg, &spec, &p, &a, &kind, why, sizeof why), 1);
        CU_ASSERT(a.ok);
        UNIT_REL(a.storage, creal(G), 1e-6);
        UNIT_REL(a.eta, cimag(G) / creal(G), 1e-6);
    }
    hda_config_free(cfg);
    cfg = load(OBERST);
    CU_ASSERT_EQUAL_FATAL(spec_read(cfg, &spec), HDA_OK);
    const double h2o = 3e-3, T = h2o / h1o, D = 1000.0 / 2700;
    for (int k = 0; k < 20; k++) {
        const int r = 1 + k % 4;
        const double M = pow(10, -4 + 2 * uniform(&s)), eta2 = 0.1 + uniform(&s);
        const double P = 1 + 4 * M * T + 6 * M * T * T + 4 * M * T * T * T + M * M * pow(T, 4);
        const double R = P / (1 + M * T);
        const double share = M * T * (3 + 6 * T + 4 * T * T + 2 * M * T * T * T +
                                      M * M * pow(T, 4)) / ((1 + M * T) * P);
        const double kk = kL[r - 1] / L;
        hda_measured p = {.mode = r, .temp_k = 273.15};
        p.bare_hz = kk * kk * sqrt(E1 * h1o * h1o / (12 * rho1)) / (2 * M_PI);
        p.f_hz = p.bare_hz * sqrt(R / (1 + D * T));
        p.eta = eta2 * share;
        hda_astm_point a;
        const char *kind;
        char why[200];
        CU_ASSERT_EQUAL(hda_identify_astm(cfg, &spec, &p, &a, &kind, why, sizeof why), 1);
        CU_ASSERT(a.ok);
        UNIT_REL(a.storage, M * E1, 1e-6);
        UNIT_REL(a.eta, eta2, 1e-6);
    }
    hda_config_free(cfg);
}

/* The paper's §4: one G and eta from two loss factors, reproduced exactly. */
static void test_constant_fit(void)
{
    hda_config *cfg = load("configs/examples/identify/paper-2020-foil.yaml");
    hda_identify_spec spec;
    hda_identify_result *res = calloc(1, sizeof *res);
    CU_ASSERT_EQUAL_FATAL(hda_identify_spec_read(cfg, 1, &spec), HDA_OK);
    CU_ASSERT_EQUAL(spec.fit, HDA_IDENTIFY_CONSTANT);
    CU_ASSERT_EQUAL(hda_identify_run(cfg, &plugins, &spec, res), HDA_OK);
    CU_ASSERT_EQUAL(res->nfailed, 0);
    CU_ASSERT_PTR_NULL(res->standard);
    UNIT_REL(res->fe[0].eta_model, 0.073, 1e-6);
    UNIT_REL(res->fe[1].eta_model, 0.069, 1e-6);
    printf("\n  3M 2552 core: G' = %.5g Pa, eta = %.4g (%d iterations)", res->fe[0].storage,
           res->fe[0].eta, res->fe[0].iterations);
    CU_ASSERT(res->fe[0].storage > 1e4 && res->fe[0].storage < 1e8);
    free(res);
    hda_config_free(cfg);
}

/* A loss factor no modulus gives: a located note, finite values, no NaN. */
static void test_unreachable(void)
{
    hda_config *cfg = load(SANDWICH);
    hda_identify_spec spec;
    hda_identify_result *res = calloc(1, sizeof *res);
    CU_ASSERT_EQUAL_FATAL(spec_read(cfg, &spec), HDA_OK);
    spec.npoint = 1;
    spec.point[0] = (hda_measured){.mode = 1, .temp_k = 293.15, .bare_hz = 25.39,
                                   .f_hz = 45.9, .eta = 2.5, .where = "here.yaml:3:5"};
    CU_ASSERT_EQUAL(hda_identify_run(cfg, &plugins, &spec, res), HDA_OK);
    CU_ASSERT_EQUAL(res->nfailed, 1);
    CU_ASSERT_EQUAL(res->fe[0].status, HDA_ENUMERIC);
    CU_ASSERT(isfinite(res->fe[0].storage) && isfinite(res->fe[0].eta));
    CU_ASSERT_PTR_NOT_NULL(strstr(res->fe[0].note, "here.yaml:3:5"));
    if (!strstr(res->fe[0].note, "here.yaml:3:5"))
        fprintf(stderr, "  note: %s\n", res->fe[0].note);
    free(res);
    hda_config_free(cfg);
}

/* Every bad block: HDA_EINPUT with the location and the key. */
static void test_bad_blocks(void)
{
    static const struct {
        const char *block, *want;
    } cases[] = {
        {"identify: {layer: skin}\nmeasured: [{mode: 1, temperature: 20 degC, frequency: 40 Hz, "
         "loss_factor: 0.2}]\n", "t.yaml:28:19: identify.layer: expected 'core'"},
        {"identify: {fit: best}\n", "identify.fit: expected 'pointwise'"},
        {"identify: {patch: 2}\n", "identify.patch: expected a patch number from 1 to 1"},
        {"identify: {pach: 1}\n", "pach"},
        {"measured: {mode: 1}\n", "expected a non-empty list"},
        {"measured: []\n", "expected a non-empty list"},
        {"measured: [{mode: 1, temperature: 20 degC, frequency: 40 Hz}]\n", "loss_factor"},
        {"measured: [{mode: 1, temperature: 20 degC, loss_factor: 0.2}]\n",
         "missing required key 'frequency'"},
        {"measured: [{mode: 5, temperature: 20 degC, frequency: 40 Hz, loss_factor: 0.2}]\n",
         "above the 4 modes"},
        {"measured: [{mode: 1, temperature: 20 degC, frequency: 40 Hz, loss_factor: 0.2, "
         "phase: 3}]\n", "phase"},
        {"measured: [{mode: 1, temperature: 20 Hz, frequency: 40 Hz, loss_factor: 0.2}]\n",
         "temperature"},
        {"measured: [{mode: 1, temperature: 20 degC, frequency: 40, bare_frequency: 4000, "
         "loss_factor: 0.2}]\n", "more than a decade apart"},
        {"measured: [{mode: 1, temperature: 20 degC, frequency: 40 Hz, loss_factor: -0.2}]\n",
         "loss_factor"},
        {"", "missing required key 'measured'"},
    };
    hda_config *base = load(SANDWICH);
    size_t len;
    const char *text = hda_doc_source(base->doc, &len);
    /* Everything up to the identify block. */
    const char *cut = strstr(text, "identify:");
    CU_ASSERT_PTR_NOT_NULL_FATAL(cut);
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        char yaml[8192];
        snprintf(yaml, sizeof yaml, "%.*s%s", (int)(cut - text), text, cases[k].block);
        hda_config *cfg = NULL;
        hda_identify_spec *spec = calloc(1, sizeof *spec);
        int rc = hda_config_load_string(yaml, "t.yaml", unit_datadir(), &cfg);
        if (!rc)
            rc = hda_identify_spec_read(cfg, 1, spec);
        const char *msg = hda_errmsg();
        if (rc != HDA_EINPUT || !strstr(msg, cases[k].want))
            fprintf(stderr, "  case %zu: rc %d, message '%s', want '%s'\n", k, rc, msg,
                    cases[k].want);
        CU_ASSERT_EQUAL(rc, HDA_EINPUT);
        CU_ASSERT_PTR_NOT_NULL(strstr(msg, cases[k].want));
        free(spec);
        hda_config_free(cfg);
    }
    hda_config_free(base);
}

/* An Oberst beam on a stiff thin bond (1 GPa, 10 um): its mode 1's complex
 * eigenvalue wandered at 1e-12 of itself and failed for E' = 13.5 MPa
 * before the complex eigenvalue accepted 1e-10 after 30 iterations. */
static void test_stiff_bond(void)
{
    static const char *yaml =
        "hda: 1\n"
        "materials:\n"
        "  bond: {model: constant, shear_modulus: 1 GPa, loss_factor: 0.02, density: 1200}\n"
        "  layer: {youngs_modulus: 30 MPa, loss_factor: 0.5, density: 1000}\n"
        "beam: {length: 180 mm, width: 10 mm, thickness: 1 mm, material: Al-6082,\n"
        "       boundary: clamped-free}\n"
        "analysis: {modes: 2, temperature: 0 degC}\n"
        "patches:\n"
        "  - {method: cld, span: [0, 1], core: {material: bond, thickness: 0.01 mm},\n"
        "     constraining: {material: layer, thickness: 3 mm}}\n"
        "identify: {layer: free-layer}\n";
    hda_config *cfg = NULL;
    CU_ASSERT_EQUAL_FATAL(hda_config_load_string(yaml, "stiff.yaml", unit_datadir(), &cfg),
                          HDA_OK);
    hda_identify_spec spec;
    CU_ASSERT_EQUAL_FATAL(spec_read(cfg, &spec), HDA_OK);
    int failed = 0;
    for (double g = 6e6; g < 1e8; g *= 1.5) {
        double f, eta;
        int rc = hda_identify_forward(cfg, &plugins, &spec, 1, 263.15, NULL, 1, g * (1 + 0.53 * I),
                                      20, &f, &eta);
        if (rc)
            fprintf(stderr, "  E' %.4g Pa: %s\n", g, hda_errmsg());
        failed += rc != HDA_OK;
    }
    CU_ASSERT_EQUAL(failed, 0);
    hda_config_free(cfg);
}

/* A patch with no such layer, and the wrong layer for a method. */
static void test_no_layer(void)
{
    hda_config *cfg = load("configs/examples/ad-mode1.yaml");
    hda_identify_spec spec;
    memset(&spec, 0, sizeof spec);
    spec.npoint = 1;
    spec.point[0] = (hda_measured){.mode = 1, .temp_k = 293.15, .f_hz = 20, .eta = 0.1};
    hda_identify_result *res = calloc(1, sizeof *res);
    hda_plugins all = {0};
    const char *build_dir = getenv("HDA_BUILD") ? getenv("HDA_BUILD") : "build";
    char dir[512];
    snprintf(dir, sizeof dir, "%s/lib/hda/plugins", build_dir);
    CU_ASSERT_EQUAL_FATAL(hda_plugins_load_dirs(&all, dir), HDA_OK);
    int rc = hda_identify_run(cfg, &all, &spec, res);
    CU_ASSERT_EQUAL(rc, HDA_EINPUT);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "has no viscoelastic layer"));
    if (rc != HDA_EINPUT)
        fprintf(stderr, "  rc %d: %s\n", rc, hda_errmsg());
    hda_plugins_unload(&all);
    free(res);
    hda_config_free(cfg);
}

/* `test_identify --measured FILE SCALE T1 T2 T3 SEED [CSV]`: prints the
 * synthetic campaign of the tests (1 % on the loss factors, 0.1 % on the
 * frequencies) as a `measured:` block, or a CSV, for the shipped examples. */
static int print_measured(char **argv, int csv)
{
    hda_config *cfg = NULL;
    hda_identify_spec *spec = calloc(1, sizeof *spec);
    double complex truth[HDA_MAX_MEASURED];
    const double T[3] = {atof(argv[3]), atof(argv[4]), atof(argv[5])};
    int rc = hda_config_load(argv[1], unit_datadir(), &cfg);
    if (!rc)
        rc = spec_read(cfg, spec);
    if (!rc)
        rc = synthesize(cfg, spec, atof(argv[2]), T, strtoull(argv[6], NULL, 10), 0.01, 0.001,
                        truth);
    if (rc)
        fprintf(stderr, "%s\n", hda_errmsg());
    if (!rc && csv)
        printf("mode, temperature [degC], bare_frequency [Hz], frequency [Hz], loss_factor\n");
    else if (!rc)
        printf("measured:\n");
    for (int i = 0; !rc && i < spec->npoint; i++) {
        const hda_measured *p = &spec->point[i];
        if (csv)
            printf("%d, %.4g, %.6g, %.6g, %.5g\n", p->mode, p->temp_k - 273.15, p->bare_hz,
                   p->f_hz, p->eta);
        else
            printf("  - {mode: %d, temperature: %.4g degC, bare_frequency: %.6g Hz, frequency: "
                   "%.6g Hz, loss_factor: %.5g}\n", p->mode, p->temp_k - 273.15, p->bare_hz,
                   p->f_hz, p->eta);
    }
    free(spec);
    hda_config_free(cfg);
    return rc ? 1 : 0;
}

int main(int argc, char **argv)
{
    const char *build_dir = getenv("HDA_BUILD") ? getenv("HDA_BUILD") : "build";
    char file[512];
    snprintf(file, sizeof file, "%s/lib/hda/plugins/cld.so", build_dir);
    if (hda_plugins_load_file(&plugins, file) != HDA_OK) {
        fprintf(stderr, "test_identify: %s\n", hda_errmsg());
        return 1;
    }
    if (argc >= 8 && !strcmp(argv[1], "--measured")) {
        hda_set_verbosity(-1);
        int rc = print_measured(argv + 1, argc > 8);
        hda_plugins_unload(&plugins);
        return rc;
    }
    static const unit_test tests[] = {
        {"no noise: the FE inversion inverts the forward model (sandwich, Oberst)", test_exact},
        {"sandwich, 1 % noise, 4 seeds: FE within 3 %, master curve within 5 %",
         test_noisy_sandwich},
        {"Oberst, 1 % noise, 4 seeds: FE within 3 %, master curve within 5 %", test_noisy_oberst},
        {"ASTM closed forms invert their derivation (40 seeded points)", test_astm_algebra},
        {"constant fit: the paper's two loss factors reproduced", test_constant_fit},
        {"an unreachable loss factor: a located note, no NaN", test_unreachable},
        {"bad identify: and measured: blocks, located", test_bad_blocks},
        {"a patch without the layer", test_no_layer},
        {"a stiff bond's mode 1: the complex eigenvalue settles", test_stiff_bond},
        {NULL, NULL}};
    int rc = unit_run("identify", tests);
    hda_plugins_unload(&plugins);
    return rc;
}
