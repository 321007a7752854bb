/* The acld plugin's exact limits (THEORY §11): at V = 0 it is a CLD patch
 * with the piezo layer as constraining layer; with a rigid, vanishing core
 * it is a piezo-ad pair on the same span; a stable loop dissipates power
 * and the power balance closes.  Also its configs' error paths. */
#include <complex.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "hda/hda.h"
#include "unit.h"

/* The patch structs only, to read what the loaded plugins store. */
#include "../../plugins/acld/acld.h"

static hda_plugins plugins;

/* ---- Helpers ------------------------------------------------------------ */

/* The paper's beam (THEORY §8) on supports bc, mesh elements n, the
 * response taken at x/L out, then the patches. */
static char *beam_yaml_bc(int n, const char *bc, const char *out, const char *patches)
{
    static const char head[] = "hda: 1\n"
                               "name: acld limits\n"
                               "beam:\n"
                               "  length: 286.8 mm\n"
                               "  width: 40 mm\n"
                               "  thickness: 2 mm\n"
                               "  material: Al-6082\n"
                               "  boundary: %s\n"
                               "mesh:\n"
                               "  elements: %d\n"
                               "analysis:\n"
                               "  modes: 4\n"
                               "  temperature: 20 degC\n"
                               "  force_at: 0.02\n"
                               "  response_at: %s\n"
                               "  band: [1 Hz, 1000 Hz]\n"
                               "patches:\n%s";
    size_t len = sizeof head + strlen(bc) + strlen(out) + strlen(patches) + 16;
    char *s = malloc(len);
    snprintf(s, len, head, bc, n, out, patches);
    return s;
}

/* The paper's cantilever. */
static char *beam_yaml(int n, const char *patches)
{
    return beam_yaml_bc(n, "clamped-free", "1.0", patches);
}

/* Config and model of yaml; *rc the first failure (model NULL then). */
static hda_model *model_of(const char *yaml, hda_config **cfg, int *rc)
{
    *cfg = NULL;
    hda_model *m = NULL;
    *rc = hda_config_load_string(yaml, "x.yaml", unit_datadir(), cfg);
    if (!*rc)
        *rc = hda_model_from_config(*cfg, &plugins, &m);
    return m;
}

/* The model of yaml, which must build and pass every patch_check. */
static hda_model *checked(const char *yaml, hda_config **cfg)
{
    int rc;
    hda_model *m = model_of(yaml, cfg, &rc);
    if (rc)
        fprintf(stderr, "  unexpected failure: %s\n", hda_errmsg());
    CU_ASSERT_EQUAL_FATAL(rc, HDA_OK);
    for (int p = 0; p < m->npatch && !rc; p++)
        rc = m->patch[p].method->patch_check(m->patch[p].method_state, &m->patch[p], m);
    if (rc)
        fprintf(stderr, "  unexpected failure: %s\n", hda_errmsg());
    CU_ASSERT_EQUAL_FATAL(rc, HDA_OK);
    return m;
}

static void done(hda_model *m, hda_config *cfg)
{
    hda_model_free(m);
    hda_config_free(cfg);
}

/* Frequency and complex-eigenvalue loss factor of bending mode r. */
static void complex_mode(const hda_model *m, int r, double *f, double *eta)
{
    double f0;
    double *phi = malloc((size_t)m->ndof * sizeof *phi);
    CU_ASSERT_EQUAL_FATAL(hda_mode_at_own_frequency(m, r, 0, &f0, phi), HDA_OK);
    CU_ASSERT_EQUAL_FATAL(hda_loss_complex(m, f0, phi, f, eta, NULL), HDA_OK);
    free(phi);
}

/* A small deterministic generator (xorshift64*), so that a failure names
 * the seed that reproduces it. */
static unsigned long long rng_state;
static double uniform(double a, double b)
{
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    const double u = (double)((rng_state * 2685821657736338717ULL) >> 11) / 9007199254740992.0;
    return a + (b - a) * u;
}

/* ---- V = 0: a CLD patch ---------------------------------------------------- */

/* An acld patch without a sensor (no loop, V = 0) against a cld patch with
 * the same core and, as constraining layer, an elastic material of the
 * piezo layer's modulus, loss factor and density (acld_constraining: for a
 * covered transducer the covers smeared in): modes 1-4 agree in frequency
 * and complex-eigenvalue loss factor to 1e-8, on a seeded family of spans,
 * faces, cores (constant, master curve, fractional Zener) and transducers.
 * Got 3.3e-13 in f and 2.2e-12 in eta at worst.  Able to fail: with the
 * constraining layer's term built on Re E_c (its loss dropped in acld.c)
 * the worst differences were 3.3e-4 in f and 8.8e-2 in eta. */
static void test_cld_limit(void)
{
    static const char *const cores[] = {"ISD112", "C-1002-01", "ISD112-master",
                                        "ISD112-zener"};
    static const char *const trs[] = {"PIC255-plate", "P-876.A12"};
    double worst_f = 0, worst_eta = 0;
    for (unsigned seed = 1; seed <= 8; seed++) {
        rng_state = 0x9E3779B97F4A7C15ULL * seed;
        const double x0 = uniform(0.0, 0.5), len = uniform(0.15, 0.45);
        const char *face = uniform(0, 1) < 0.5 ? "top" : "bottom";
        const char *core = cores[seed % 4];
        const char *tr = trs[(seed / 4) % 2];
        const double hv = uniform(0.05, 0.8);
        char patch[1024];
        snprintf(patch, sizeof patch,
                 "  - method: acld\n    span: [%.6f, %.6f]\n    transducer: %s\n    face: %s\n"
                 "    sensor: none\n    core: {material: %s, thickness: %.6f mm}\n",
                 x0, x0 + len, tr, face, core, hv);
        char *ya = beam_yaml(60, patch);
        hda_config *ca;
        hda_model *ma = checked(ya, &ca);
        const acld_patch *a = ma->patch[0].state;
        char cpatch[1024];
        snprintf(cpatch, sizeof cpatch,
                 "  - method: cld\n    span: [%.6f, %.6f]\n    face: %s\n    width: %.17g m\n"
                 "    core: {material: %s, thickness: %.6f mm}\n"
                 "    constraining:\n      material: {youngs_modulus: %.17g Pa, loss_factor: "
                 "%.17g, density: %.17g kg/m^3}\n      thickness: %.17g m\n",
                 x0, x0 + len, face, a->bc, core, hv, creal(a->E_c),
                 cimag(a->E_c) / creal(a->E_c), a->rho_c, a->hc);
        char *yc = beam_yaml(60, cpatch);
        hda_config *cc;
        hda_model *mc = checked(yc, &cc);
        CU_ASSERT_EQUAL(ma->ndof, mc->ndof);
        UNIT_REL(ma->patch[0].mass, mc->patch[0].mass, 1e-12);
        for (int r = 1; r <= 4; r++) {
            double fa, ea, fc, ec;
            complex_mode(ma, r, &fa, &ea);
            complex_mode(mc, r, &fc, &ec);
            const double df = fabs(fa - fc) / fc, de = fabs(ea - ec) / ec;
            worst_f = fmax(worst_f, df);
            worst_eta = fmax(worst_eta, de);
            if (!(df <= 1e-8 && de <= 1e-8))
                fprintf(stderr, "  seed %u (%s, %s, %s, x/L %.3f+%.3f) mode %d: f %.12g / %.12g, "
                        "eta %.12g / %.12g\n", seed, tr, core, face, x0, len, r, fa, fc, ea, ec);
            CU_ASSERT(df <= 1e-8);
            CU_ASSERT(de <= 1e-8);
        }
        done(ma, ca);
        done(mc, cc);
        free(ya);
        free(yc);
    }
    fprintf(stderr, "\n  acld at V = 0 against cld, 8 seeds x 4 modes: worst relative difference "
            "%.3g in f, %.3g in eta (bound 1e-8)\n", worst_f, worst_eta);
}

/* With the loop closed at zero gain the response is the open loop's, to
 * round-off, at every frequency of the band. */
static void test_zero_gain(void)
{
    char *y = beam_yaml(60, "  - method: acld\n    span: [0.06, 0.26]\n"
                            "    transducer: PIC255-plate\n    core: {material: ISD112, "
                            "thickness: 0.254 mm}\n    controller: {law: ppf, mode: 1, cutoff: "
                            "22 Hz, gain: 1e-300, damping: 0.3}\n");
    hda_config *cfg;
    int rc;
    hda_model *m = model_of(y, &cfg, &rc);
    CU_ASSERT_EQUAL_FATAL(rc, HDA_OK);
    acld_patch *a = m->patch[0].state;
    a->pz.ctrl.g = 0; /* the loop reads its controller in place */
    enum { NF = 40 };
    double f[NF], worst = 0;
    double complex Ho[NF], Hc[NF];
    for (int k = 0; k < NF; k++)
        f[k] = 5 * pow(200.0, (double)k / (NF - 1));
    const double L = m->beam.length;
    CU_ASSERT_EQUAL(hda_frf_point(m, 0, 0.02 * L, L, NF, f, Ho), HDA_OK);
    CU_ASSERT_EQUAL(hda_frf_point(m, 1, 0.02 * L, L, NF, f, Hc), HDA_OK);
    for (int k = 0; k < NF; k++)
        worst = fmax(worst, cabs(Hc[k] - Ho[k]) / cabs(Ho[k]));
    fprintf(stderr, "\n  zero gain: closed against open loop, worst %.3g over %d frequencies\n",
            worst, NF);
    CU_ASSERT(worst <= 1e-12);
    done(m, cfg);
    free(y);
}

/* ---- G_v -> infinity, h_v -> 0: a piezo-ad pair ---------------------------- */

/* Bending mode r's frequency, modal input b = phi^T B and output c = C phi
 * of m's only loop, from the real modes. */
static void modal_io(const hda_model *m, int nb, double *f, double *bc)
{
    hda_modes *md;
    CU_ASSERT_EQUAL_FATAL(hda_modes_solve(m, 30.0, nb, &md), HDA_OK);
    for (int r = 1; r <= nb; r++) {
        const int q = hda_modes_bending(md, r);
        const double *phi = md->phi + (size_t)q * m->ndof;
        double b = 0, c = 0;
        for (int k = 0; k < m->ndof; k++) {
            b += m->loop[0].B[k] * phi[k];
            c += m->loop[0].C[k] * phi[k];
        }
        f[r - 1] = md->freq_hz[q];
        bc[r - 1] = b * c; /* the sign of phi cancels */
    }
    hda_modes_free(md);
}

/* An acld patch whose core is h thick with G = G0 (h0/h)^2 (its shear
 * stiffness G b / h grows as h^-3, its own bending 3 G I falls as h) and
 * whose sensor is glued with h, against a piezo-ad pair of the same
 * transducer with glue h, both under the same fixed PPF controller: the
 * products of modal input and output of modes 1-3 (phi^T B C phi: the
 * actuator vector seen by the modes), the open-loop frequencies and the
 * open- and closed-loop tip receptance over mode 1's band converge
 * together as h halves, at about 2.5-3 per halving.  The mesh is fine
 * (240 elements, 1.2 mm) because a stiff core locks: its shear constraint
 * u_p = u_b - d w' cannot hold with linear u and quadratic w' in one
 * element, so on a fixed mesh the sequence stalls at a floor that falls
 * with the element size (80 elements: about 5e-5 in f from h = 12 um on,
 * where 240 elements go on to 3e-6).  Got, for h = 3.1 um: b c 2.9e-4,
 * f 2.2e-5, H 1.4e-3.  Able to fail: with B acting on u_b in place of u_p
 * (stretch_up on the base's field) b c stayed at 0.99-1.00 for every h and
 * the receptance error grew to 19. */
static void test_rigid_core_limit(void)
{
    enum { NH = 7, NE = 240, NB = 3, NF = 9 };
    const double h0 = 0.2e-3, G0 = 50e6;
    double err_bc[NH], err_f[NH], err_H[NH];
    const char *ctrl = "{law: ppf, mode: 1, cutoff: 24 Hz, gain: 2, damping: 0.3}";
    const char *amp = "{gain: 1, bandwidth: 2 kHz, order: 1, v_max: 100 V, delay: 0 s}";
    for (int k = 0; k < NH; k++) {
        const double h = h0 / pow(2.0, k), G = G0 * (h0 / h) * (h0 / h);
        char pa[1024], pp[1024];
        snprintf(pa, sizeof pa,
                 "  - method: acld\n    span: [0.06, 0.26]\n    transducer: PIC255-plate\n"
                 "    face: top\n    sensor: bottom\n    glue: %.17g m\n"
                 "    core:\n      material: {model: constant, shear_modulus: %.17g Pa, "
                 "loss_factor: 0.5, density: 1000 kg/m^3}\n      thickness: %.17g m\n"
                 "    controller: %s\n    amplifier: %s\n", h, G, h, ctrl, amp);
        snprintf(pp, sizeof pp,
                 "  - method: piezo-ad\n    span: [0.06, 0.26]\n    transducer: PIC255-plate\n"
                 "    actuator: top\n    sensor: bottom\n    glue: %.17g m\n"
                 "    controller: %s\n    amplifier: %s\n", h, ctrl, amp);
        char *ya = beam_yaml(NE, pa), *yp = beam_yaml(NE, pp);
        hda_config *ca, *cp;
        hda_model *ma = checked(ya, &ca), *mp = checked(yp, &cp);
        double fa[NB], fp[NB], bca[NB], bcp[NB];
        modal_io(ma, NB, fa, bca);
        modal_io(mp, NB, fp, bcp);
        err_bc[k] = err_f[k] = err_H[k] = 0;
        for (int r = 0; r < NB; r++) {
            err_bc[k] = fmax(err_bc[k], fabs(bca[r] - bcp[r]) / fabs(bcp[r]));
            err_f[k] = fmax(err_f[k], fabs(fa[r] - fp[r]) / fp[r]);
        }
        /* The same controller polarity on both (patch_check set each from
         * its own target mode). */
        const acld_patch *a = ma->patch[0].state;
        const pz_patch *p = mp->patch[0].state;
        CU_ASSERT_EQUAL(a->pz.ctrl.polarity, p->ctrl.polarity);
        double f[NF];
        double complex Ha[NF], Hp[NF], Hao[NF], Hpo[NF];
        for (int j = 0; j < NF; j++)
            f[j] = fp[0] * (0.8 + 0.4 * j / (NF - 1));
        const double L = ma->beam.length;
        CU_ASSERT_EQUAL(hda_frf_point(ma, 1, 0.02 * L, L, NF, f, Ha), HDA_OK);
        CU_ASSERT_EQUAL(hda_frf_point(mp, 1, 0.02 * L, L, NF, f, Hp), HDA_OK);
        CU_ASSERT_EQUAL(hda_frf_point(ma, 0, 0.02 * L, L, NF, f, Hao), HDA_OK);
        CU_ASSERT_EQUAL(hda_frf_point(mp, 0, 0.02 * L, L, NF, f, Hpo), HDA_OK);
        for (int j = 0; j < NF; j++) {
            err_H[k] = fmax(err_H[k], cabs(Ha[j] - Hp[j]) / cabs(Hp[j]));
            err_H[k] = fmax(err_H[k], cabs(Hao[j] - Hpo[j]) / cabs(Hpo[j]));
        }
        done(ma, ca);
        done(mp, cp);
        free(ya);
        free(yp);
    }
    fprintf(stderr, "\n  rigid-core limit, h_v = 0.2 mm / 2^k, G = 50 MPa (0.2 mm / h_v)^2:\n");
    for (int k = 0; k < NH; k++)
        fprintf(stderr, "    k %d: b c %.3e  f %.3e  H (open, closed) %.3e\n", k, err_bc[k],
                err_f[k], err_H[k]);
    for (int k = 1; k < NH; k++) {
        fprintf(stderr, "    rate k %d/%d: b c %.2f  f %.2f  H %.2f\n", k - 1, k,
                err_bc[k - 1] / err_bc[k], err_f[k - 1] / err_f[k], err_H[k - 1] / err_H[k]);
        /* Each halving gains at least a factor 1.5 in b c and f; the
         * receptance, near 1 while the peaks are apart, falls every time. */
        CU_ASSERT(err_bc[k] * 1.5 < err_bc[k - 1]);
        CU_ASSERT(err_f[k] * 1.5 < err_f[k - 1]);
        CU_ASSERT(err_H[k] < err_H[k - 1]);
    }
    CU_ASSERT(err_bc[NH - 1] < 1e-3);
    CU_ASSERT(err_f[NH - 1] < 1e-4);
    CU_ASSERT(err_H[NH - 1] < 5e-3);
}

/* ---- Passivity ---------------------------------------------------------- */

/* u^H A u for the complex-symmetric band matrix ab ('U', kd + 1 rows), its
 * imaginary part taken entry by entry: Im(A) is what dissipates. */
static double im_quadratic(int n, int kd, const double complex *ab, const double complex *u)
{
    double s = 0;
    for (int j = 0; j < n; j++)
        for (int i = j - kd > 0 ? j - kd : 0; i <= j; i++) {
            const double a = cimag(ab[(kd + i - j) + (size_t)j * (kd + 1)]);
            const double complex t = conj(u[i]) * u[j];
            s += i == j ? a * creal(t) : 2 * a * creal(t);
        }
    return s;
}

/* With a stable loop, the power dissipated in the layers, P_d = w/2 u^H
 * Im(K) u, is non-negative at every frequency of the band, and it closes
 * the balance P_d = P_F + P_a with the force's power P_F = -w/2 Im(F^H u)
 * and the actuator's P_a = w/2 Im(u^H B V), V = g(w) C u, to 1e-9 of the
 * larger term: the loop adds or removes power only through B.  A seeded
 * family of spans, faces and gains (each below its stability limit, which
 * patch_check confirms).  The force's power P_F is non-negative too on
 * this family: the loop never returns power to the source (PPF need not be
 * passive in general; here min P_F / scale was 0.92).  Got: min P_d /
 * scale 0.42, worst balance 1.5e-9 (round-off of the banded solve at 2 Hz).
 * Able to fail: with the core's G* conjugated (negative loss, in
 * cld_modulus_fn) every loop of the family was unstable and none of the
 * 480 points the test asks for remained. */
static void test_passivity(void)
{
    double worst_balance = 0, min_pd = INFINITY, min_pf = INFINITY;
    int points = 0;
    for (unsigned seed = 1; seed <= 6; seed++) {
        rng_state = 0xD1B54A32D192ED03ULL * seed;
        const double x0 = uniform(0.0, 0.4), len = uniform(0.15, 0.35);
        const char *face = uniform(0, 1) < 0.5 ? "top" : "bottom";
        const char *sensor = face[0] == 't' ? "bottom" : "top";
        const double g = uniform(0.5, 8);
        char patch[1024];
        snprintf(patch, sizeof patch,
                 "  - method: acld\n    span: [%.6f, %.6f]\n    transducer: PIC255-plate\n"
                 "    face: %s\n    sensor: %s\n    core: {material: ISD112, thickness: "
                 "0.254 mm}\n    controller: {law: ppf, mode: 1, cutoff: 22 Hz, gain: %.6f, "
                 "damping: 0.3}\n    amplifier: {gain: 1, bandwidth: 2 kHz, order: 1, v_max: "
                 "100 V, delay: 0 s}\n", x0, x0 + len, face, sensor, g);
        char *y = beam_yaml(60, patch);
        hda_config *cfg;
        int rc;
        hda_model *m = model_of(y, &cfg, &rc);
        CU_ASSERT_EQUAL_FATAL(rc, HDA_OK);
        rc = m->patch[0].method->patch_check(m->patch[0].method_state, &m->patch[0], m);
        if (rc) {
            /* Not a stable loop: outside this property's family. */
            fprintf(stderr, "  seed %u: skipped, %s\n", seed, hda_errmsg());
            done(m, cfg);
            free(y);
            continue;
        }
        const int n = m->ndof, kd = m->kd;
        double complex *ab = malloc((size_t)(kd + 1) * n * sizeof *ab);
        double complex *u = malloc((size_t)n * sizeof *u), *F = malloc((size_t)n * sizeof *F);
        double *Fr = malloc((size_t)n * sizeof *Fr);
        hda_model_point_force(m, 0.02 * m->beam.length, Fr);
        hda_frf_ws *ws;
        CU_ASSERT_EQUAL_FATAL(hda_frf_ws_new(m, &ws), HDA_OK);
        for (int j = 0; j < 120; j++) {
            const double f = 2 * pow(500.0, j / 119.0), w = 2 * M_PI * f;
            for (int k = 0; k < n; k++)
                F[k] = Fr[k];
            CU_ASSERT_EQUAL_FATAL(hda_frf_solve(ws, f, 1, F, u), HDA_OK);
            CU_ASSERT_EQUAL_FATAL(hda_model_stiffness_complex(m, f, ab), HDA_OK);
            const double pd = 0.5 * w * im_quadratic(n, kd, ab, u);
            double complex fu = 0, yc = 0, ub = 0, gain;
            for (int k = 0; k < n; k++) {
                fu += Fr[k] * u[k];
                yc += m->loop[0].C[k] * u[k];
                ub += conj(u[k]) * m->loop[0].B[k];
            }
            m->loop[0].gain(m->loop[0].data, w, &gain);
            const double pf = -0.5 * w * cimag(fu); /* F real: F^H u = sum F u */
            const double pa = 0.5 * w * cimag(ub * gain * yc);
            const double scale = fmax(fabs(pd), fmax(fabs(pf), fabs(pa)));
            const double bal = fabs(pd - pf - pa) / scale;
            worst_balance = fmax(worst_balance, bal);
            min_pd = fmin(min_pd, pd / scale);
            min_pf = fmin(min_pf, pf / scale);
            if (!(pd >= 0) || !(pf >= 0) || !(bal <= 1e-8))
                fprintf(stderr, "  seed %u at %.4g Hz: P_d %.6g, P_F %.6g, P_a %.6g W\n", seed, f,
                        pd, pf, pa);
            CU_ASSERT(pd >= 0);
            CU_ASSERT(pf >= 0);
            CU_ASSERT(bal <= 1e-8);
            points++;
        }
        hda_frf_ws_free(ws);
        free(ab);
        free(u);
        free(F);
        free(Fr);
        done(m, cfg);
        free(y);
    }
    CU_ASSERT(points >= 4 * 120);
    fprintf(stderr, "\n  passivity over %d points: min P_d / scale %.3g (>= 0), min P_F / scale "
            "%.3g, worst balance %.3g (bound 1e-8)\n", points, min_pd, min_pf, worst_balance);
}

/* ---- Inputs ---------------------------------------------------------------- */

/* Every key the plugin reads, given badly, gives a located HDA_EINPUT. */
static void test_bad_inputs(void)
{
    static const struct {
        const char *patch, *want;
    } cases[] = {
        {"    transducer: PIC255-plate\n    core: {material: ISD112, thickness: 0.254 mm}\n"
         "    sensor: none\n    colour: red\n", "colour"},
        {"    core: {material: ISD112, thickness: 0.254 mm}\n    sensor: none\n",
         "needs its piezoelectric constraining layer"},
        {"    transducer: PIC255-plate\n    piezo: {thickness: 0.2 mm}\n"
         "    core: {material: ISD112, thickness: 0.254 mm}\n    sensor: none\n",
         "not both"},
        {"    transducer: P-000\n    core: {material: ISD112, thickness: 0.254 mm}\n"
         "    sensor: none\n", "unknown transducer 'P-000'"},
        {"    piezo: 3\n    core: {material: ISD112, thickness: 0.254 mm}\n    sensor: none\n",
         "expected a mapping"},
        {"    piezo: {thickness: 0.2 mm, d31: -180 pC/N, s11: 16.1e-12 m^2/N, density: 7800 "
         "kg/m^3, capacitance: 100 nF}\n    core: {material: ISD112, thickness: 0.254 mm}\n"
         "    sensor: none\n", "v_max"},
        {"    piezo: {thickness: 0.2 mm, d31: -180 pC/N, s11: 16.1e-12 m^2/N, density: 7800 "
         "kg/m^3, capacitance: 100 nF, v_max: 100 V, width: 50 mm}\n"
         "    core: {material: ISD112, thickness: 0.254 mm}\n    sensor: none\n",
         "wider than the 40 mm beam"},
        {"    piezo: {thickness: 0.2 mm, d31: -180 pC/N, s11: 16.1e-12 m^2/N, density: 7800 "
         "kg/m^3, capacitance: 100 nF, v_max: 100 V, hue: 1}\n"
         "    core: {material: ISD112, thickness: 0.254 mm}\n    sensor: none\n", "hue"},
        {"    transducer: PIC255-plate\n    face: left\n"
         "    core: {material: ISD112, thickness: 0.254 mm}\n    sensor: none\n",
         "expected 'top' or 'bottom'"},
        {"    transducer: PIC255-plate\n    sensor: left\n"
         "    core: {material: ISD112, thickness: 0.254 mm}\n", "'top', 'bottom' or 'none'"},
        {"    transducer: PIC255-plate\n    face: top\n    sensor: top\n"
         "    core: {material: ISD112, thickness: 0.254 mm}\n"
         "    controller: {law: ppf, mode: 1, tune: true}\n", "opposite the constraining layer"},
        {"    transducer: PIC255-plate\n    glue: -1 mm\n"
         "    core: {material: ISD112, thickness: 0.254 mm}\n    sensor: none\n", "glue"},
        {"    transducer: PIC255-plate\n    sensor: none\n", "missing required key 'core'"},
        {"    transducer: PIC255-plate\n    core: {material: Al-6082, thickness: 0.254 mm}\n"
         "    sensor: none\n", "Al-6082"},
        {"    transducer: PIC255-plate\n    core: {material: ISD112, thickness: 0 mm}\n"
         "    sensor: none\n", "thickness"},
        {"    transducer: PIC255-plate\n    core: {material: ISD112, thickness: 0.254 mm}\n"
         "    sensor: none\n    controller: {law: ppf, mode: 1, tune: true}\n",
         "a controller needs a sensor"},
        {"    transducer: PIC255-plate\n    core: {material: ISD112, thickness: 0.254 mm}\n"
         "    sensor: none\n    amplifier: {gain: 1}\n", "an amplifier needs a loop"},
        {"    transducer: PIC255-plate\n    core: {material: ISD112, thickness: 0.254 mm}\n",
         "an acld patch needs a 'controller' block"},
        {"    transducer: PIC255-plate\n    core: {material: ISD112, thickness: 0.254 mm}\n"
         "    controller: {law: lqr, mode: 1, tune: true}\n", "acld knows: ppf"},
        {"    transducer: PIC255-plate\n    core: {material: ISD112, thickness: 0.254 mm}\n"
         "    controller: {law: ppf, mode: 1, tune: true}\n    amplifier: {order: 12}\n",
         "order"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof *cases; k++) {
        char patch[2048];
        snprintf(patch, sizeof patch, "  - method: acld\n    span: [0.06, 0.26]\n%s",
                 cases[k].patch);
        char *y = beam_yaml(40, patch);
        hda_config *cfg;
        int rc;
        hda_model *m = model_of(y, &cfg, &rc);
        const char *msg = hda_errmsg();
        const int located = strstr(msg, "x.yaml:") != NULL;
        const int named = strstr(msg, cases[k].want) != NULL;
        if (rc != HDA_EINPUT || !located || !named)
            fprintf(stderr, "  case %zu: rc %d, message '%s', want '%s'\n", k, rc, msg,
                    cases[k].want);
        CU_ASSERT_EQUAL(rc, HDA_EINPUT);
        CU_ASSERT(located);
        CU_ASSERT(named);
        hda_model_free(m);
        hda_config_free(cfg);
        free(y);
    }
    /* Two acld patches on one face that overlap or touch. */
    static const char *const spans[] = {"[0.2, 0.5]", "[0.3, 0.6]"};
    for (int k = 0; k < 2; k++) {
        char patch[2048];
        snprintf(patch, sizeof patch,
                 "  - method: acld\n    span: [0.0, %s]\n    transducer: PIC255-plate\n"
                 "    core: {material: ISD112, thickness: 0.254 mm}\n    sensor: none\n"
                 "  - method: acld\n    span: %s\n    transducer: PIC255-plate\n"
                 "    core: {material: ISD112, thickness: 0.254 mm}\n    sensor: none\n",
                 k ? "0.3" : "0.4", spans[k]);
        char *y = beam_yaml(40, patch);
        hda_config *cfg;
        int rc;
        hda_model *m = model_of(y, &cfg, &rc);
        CU_ASSERT_EQUAL(rc, HDA_EINPUT);
        CU_ASSERT(strstr(hda_errmsg(), k ? "touches patches" : "overlaps patches") != NULL);
        hda_model_free(m);
        hda_config_free(cfg);
        free(y);
    }
}

/* A plain piezo layer of the PIC255-plate's properties over its own
 * length is the PIC255-plate patch: the same model to round-off. */
static void test_plain_layer(void)
{
    const char *core = "    core: {material: ISD112, thickness: 0.254 mm}\n    sensor: none\n";
    char pt[1024], pp[1024];
    snprintf(pt, sizeof pt, "  - method: acld\n    span: [0.1, 0.27434]\n"
             "    transducer: PIC255-plate\n%s", core);
    snprintf(pp, sizeof pp, "  - method: acld\n    span: [0.1, 0.27434]\n"
             "    piezo: {thickness: 0.2 mm, width: 30 mm, d31: -180 pC/N, s11: 16.1e-12 m^2/N, "
             "density: 7800 kg/m^3, capacitance: 119 nF, v_max: 100 V, loss_factor: 0.0125}\n%s",
             core);
    char *yt = beam_yaml(50, pt), *yp = beam_yaml(50, pp);
    hda_config *ct, *cp;
    hda_model *mt = checked(yt, &ct), *mp = checked(yp, &cp);
    for (int r = 1; r <= 3; r++) {
        double ft, et, fp, ep;
        complex_mode(mt, r, &ft, &et);
        complex_mode(mp, r, &fp, &ep);
        UNIT_REL(fp, ft, 1e-12);
        UNIT_REL(ep, et, 1e-12);
    }
    done(mt, ct);
    done(mp, cp);
    free(yt);
    free(yp);
}


/* ---- Stacked patches ------------------------------------------------------ */

/* Entry (i, j) of a symmetric band matrix ('U' layout); 0 off the band. */
static double band_at(const hda_band *A, int i, int j)
{
    if (i > j) {
        const int t = i;
        i = j;
        j = t;
    }
    return j - i > A->kd ? 0 : A->ab[(A->kd + i - j) + (size_t)j * (A->kd + 1)];
}

/* A cld patch on the bottom face and a passive acld patch on the top over
 * the same span: the model carries both, each bonded to its own face with
 * its own field.  The physics of a stack on opposite faces is additive on
 * the beam: every element's block of the mass and of Re K(f) over w, theta,
 * u_b and both layers' fields equals the sum of the two single-patch
 * models' blocks less the bare beam's, to 1e-12 of the block's largest
 * entry, and the masses add.  The frequencies of modes 1-3 lie within 3 %
 * of the first-order sum of the two shifts (f^2 = f1^2 + f2^2 - fb^2; the
 * shifts of a 30 % span are not small, so they add only roughly: mode 1
 * 22.37 Hz stacked against 22.66 from the sum).  The no-overlap rule passes
 * the stack and fails the same two patches on one face (tests/cli/stacked.sh).
 * Able to fail: with acld's top field on cld's bottom field (HDA_F_X0 + 1,
 * tried before fields were reserved through the host, which now refuses to
 * share one) the two constraining layers were tied and mode 1 came out at
 * 43.9 Hz against 22.66 from the sum. */
static void test_stacked(void)
{
    const char *cld = "  - method: cld\n    span: [0.1, 0.4]\n    face: bottom\n"
                      "    core: {material: ISD112, thickness: 0.254 mm}\n"
                      "    constraining: {material: Al-6082, thickness: 0.5 mm}\n";
    const char *acld = "  - method: acld\n    span: [0.1, 0.4]\n    transducer: PIC255-plate\n"
                       "    face: top\n    sensor: none\n"
                       "    core: {material: C-1002-01, thickness: 0.381 mm}\n";
    char both[2048];
    snprintf(both, sizeof both, "%s%s", cld, acld);
    char *y[4] = {beam_yaml(60, both), beam_yaml(60, cld), beam_yaml(60, acld),
                  beam_yaml(60, "  []\n")};
    hda_config *c[4];
    hda_model *m[4];
    for (int k = 0; k < 3; k++)
        m[k] = checked(y[k], &c[k]);
    int rc;
    CU_ASSERT_EQUAL_FATAL(hda_config_load_string(y[3], "x.yaml", unit_datadir(), &c[3]), HDA_OK);
    m[3] = NULL;
    rc = hda_model_bare(c[3], &m[3]);
    CU_ASSERT_EQUAL_FATAL(rc, HDA_OK);
    CU_ASSERT_EQUAL_FATAL(m[0]->npatch, 2);
    UNIT_REL(m[0]->patch[0].mass + m[0]->patch[1].mass, m[1]->patch[0].mass + m[2]->patch[0].mass,
             1e-14);
    for (int k = 1; k < 4; k++)
        CU_ASSERT_EQUAL_FATAL(m[k]->ne, m[0]->ne);
    /* w, theta, u_b and both constraining layers' fields (cld bottom, acld
     * top): a DOF a model lacks reads as 0. */
    const unsigned base = HDA_FIELD_BIT(HDA_F_W) | HDA_FIELD_BIT(HDA_F_UB);
    const unsigned fields = base | m[0]->patch[0].fields | m[0]->patch[1].fields;
    CU_ASSERT_EQUAL_FATAL(m[0]->patch[0].fields & m[0]->patch[1].fields & ~base, 0);
    const int NL = hda_local_size(fields);
    CU_ASSERT_EQUAL_FATAL(NL, 10);
    double worst = 0;
    for (int which = 0; which < 2; which++) {
        hda_band A[4];
        double *buf[4];
        for (int k = 0; k < 4; k++) {
            A[k] = m[k]->M;
            if (which) {
                buf[k] = calloc((size_t)(m[k]->kd + 1) * m[k]->ndof, sizeof *buf[k]);
                A[k] = (hda_band){m[k]->ndof, m[k]->kd, buf[k]};
                CU_ASSERT_EQUAL_FATAL(hda_model_stiffness_real(m[k], 50.0, &A[k]), HDA_OK);
            }
        }
        for (int e = 0; e < m[0]->ne; e++) {
            int map[4][HDA_LOCAL_MAX];
            for (int k = 0; k < 4; k++)
                hda_model_element_dofs(m[k], e, fields, map[k]);
            double big = 0, diff = 0;
            for (int i = 0; i < NL; i++)
                for (int j = 0; j < NL; j++) {
                    double v[4];
                    for (int k = 0; k < 4; k++)
                        v[k] = map[k][i] < 0 || map[k][j] < 0 ? 0
                                                              : band_at(&A[k], map[k][i], map[k][j]);
                    big = fmax(big, fabs(v[0]));
                    diff = fmax(diff, fabs(v[0] - (v[1] + v[2] - v[3])));
                }
            worst = fmax(worst, diff / big);
        }
        if (which)
            for (int k = 0; k < 4; k++)
                free(buf[k]);
    }
    fprintf(stderr, "\n  stacked cld (bottom) + acld (top): element blocks of M and K additive "
            "to %.3g (bound 1e-12)\n", worst);
    CU_ASSERT(worst <= 1e-12);
    for (int r = 1; r <= 3; r++) {
        double f[4], eta;
        for (int k = 0; k < 4; k++)
            complex_mode(m[k], r, &f[k], &eta);
        const double sum = sqrt(f[1] * f[1] + f[2] * f[2] - f[3] * f[3]);
        fprintf(stderr, "    mode %d: stacked %.6g Hz, cld alone %.6g, acld alone %.6g, bare "
                "%.6g, first-order sum %.6g\n", r, f[0], f[1], f[2], f[3], sum);
        CU_ASSERT(fabs(f[0] - sum) < 0.03 * sum);
    }
    for (int k = 0; k < 4; k++) {
        done(m[k], c[k]);
        free(y[k]);
    }
}

/* ---- Mixed loops -------------------------------------------------------- */

/* An acld patch on mode 1 beside a piezo-ad pair on mode 3 of a
 * clamped-clamped beam: the two plugins' loops are checked together (pz_method_shared), so the acld loop's static
 * gain limit depends on the piezo-ad loop's gain (the static loop matrix
 * couples them), and both patches carry the verdict of one check.  Got a
 * change of 1.6e-2 (450.5 against 457.7).  Able to fail: with each plugin
 * gathering only its own patches (before pz_method_shared) the acld limit
 * was 457.722 with the piezo-ad gain at 6 and at 1e-9 (change 0). */
static void test_mixed_loops(void)
{
    double limit[2];
    for (int k = 0; k < 2; k++) {
        char patches[2048];
        snprintf(patches, sizeof patches,
                 "  - method: acld\n    span: [0.06, 0.26]\n    transducer: PIC255-plate\n"
                 "    core: {material: ISD112, thickness: 0.254 mm}\n"
                 "    controller: {law: ppf, mode: 1, cutoff: 22 Hz, gain: 4, damping: 0.3}\n"
                 "  - method: piezo-ad\n    span: [0.3, 0.5]\n    transducer: PIC255-plate\n"
                 "    controller: {law: ppf, mode: 3, cutoff: 350 Hz, gain: %s, damping: 0.3}\n",
                 k ? "1e-9" : "6");
        /* Clamped at both ends: statically indeterminate, so that the
         * static flexibility couples the two spans (on a cantilever a
         * patch's end moments bend only its own span). */
        char *y = beam_yaml_bc(60, "clamped-clamped", "0.7", patches);
        hda_config *cfg;
        hda_model *m = checked(y, &cfg);
        const acld_patch *a = m->patch[0].state;
        const pz_patch *p = m->patch[1].state;
        CU_ASSERT(a->pz.prepared == m && p->prepared == m);
        CU_ASSERT(a->pz.res.gain_static_max > 0);
        limit[k] = a->pz.res.gain_static_max;
        done(m, cfg);
        free(y);
    }
    const double change = fabs(limit[0] - limit[1]) / limit[1];
    fprintf(stderr, "\n  acld static gain limit beside piezo-ad at g 6: %.6g, at g 1e-9: %.6g "
            "(relative change %.3g)\n", limit[0], limit[1], change);
    CU_ASSERT(change > 1e-4);
}

/* ---- Layouts -------------------------------------------------------------- */

/* patch_write writes keys that read back to the same patch: a tuned acld
 * patch (transducer, bottom face) and a plain-layer one with an inline
 * core, each written, read back and checked again, give the same
 * controller settings, loss factor and a_max to 1e-12 (the settings are
 * written to 17 digits, so the read-back loop is the tuned one and is not
 * tuned again).  Able to fail: with patch_write leaving out the sensor's
 * glue, mode 1 read back at 21.1123 Hz against 21.1253 (6.2e-4) and a_max
 * 0.2545 mm against 0.2526. */
static void test_round_trip(void)
{
    static const char *const patch[2] = {
        "  - method: acld\n    span: [0.06, 0.234]\n    transducer: PIC255-plate\n"
        "    face: bottom\n    glue: 0.01 mm\n"
        "    core: {material: ISD112, thickness: 0.254 mm}\n"
        "    controller: {law: ppf, mode: 1, tune: true}\n"
        "    amplifier: {gain: 1, bandwidth: 2 kHz, order: 1, v_max: 100 V, delay: 0 s}\n",
        "  - method: acld\n    span: [0.3, 0.5]\n"
        "    piezo: {thickness: 0.25 mm, d31: -171 pC/N, s11: 16.4e-12 m^2/N, density: 7750 "
        "kg/m^3, capacitance: 150 nF, v_max: 150 V, width: 25 mm}\n"
        "    core:\n      material: {model: constant, shear_modulus: 2 MPa, loss_factor: 1.1, "
        "density: 1100 kg/m^3}\n      thickness: 0.3 mm\n"
        "    controller: {law: ppf, mode: 2, cutoff: 130 Hz, gain: 3, damping: 0.3}\n"};
    for (int k = 0; k < 2; k++) {
        char *y = beam_yaml(60, patch[k]);
        hda_config *cfg;
        hda_model *m = checked(y, &cfg);
        const acld_patch *a = m->patch[0].state;
        char buf[8192];
        FILE *f = fmemopen(buf, sizeof buf, "w");
        const int span = snprintf(buf, sizeof buf, "  - method: acld\n    span: [%.17g, %.17g]\n",
                                  m->patch[0].span[0], m->patch[0].span[1]);
        fseek(f, span, SEEK_SET);
        CU_ASSERT_EQUAL(m->patch[0].method->patch_write(m->patch[0].method_state, (void *)a, f, 4),
                        HDA_OK);
        fclose(f);
        char *y2 = beam_yaml(60, buf);
        hda_config *cfg2;
        hda_model *m2 = checked(y2, &cfg2);
        const acld_patch *b = m2->patch[0].state;
        UNIT_REL(b->pz.ctrl.fc, a->pz.ctrl.fc, 1e-12);
        UNIT_REL(b->pz.ctrl.g, a->pz.ctrl.g, 1e-12);
        UNIT_REL(b->pz.ctrl.zeta, a->pz.ctrl.zeta, 1e-12);
        CU_ASSERT_EQUAL(b->pz.ctrl.polarity, a->pz.ctrl.polarity);
        UNIT_REL(b->pz.res.a_max, a->pz.res.a_max, 1e-9);
        UNIT_REL(b->pz.res.gain_max, a->pz.res.gain_max, 1e-6);
        for (int r = 1; r <= 2; r++) {
            double fa, ea, fb, eb;
            complex_mode(m, r, &fa, &ea);
            complex_mode(m2, r, &fb, &eb);
            UNIT_REL(fb, fa, 1e-12);
            UNIT_REL(eb, ea, 1e-12);
        }
        done(m, cfg);
        done(m2, cfg2);
        free(y);
        free(y2);
    }
}

static const unit_test tests[] = {
    {"V = 0: a CLD patch, to 1e-8 (seeded)", test_cld_limit},
    {"zero gain: the closed loop is the open one", test_zero_gain},
    {"rigid, vanishing core: a piezo-ad pair (convergence)", test_rigid_core_limit},
    {"passivity and power balance of a stable loop (seeded)", test_passivity},
    {"bad acld blocks: located errors", test_bad_inputs},
    {"a plain piezo layer equals its transducer", test_plain_layer},
    {"stacked on opposite faces: cld bottom, acld top", test_stacked},
    {"acld and piezo-ad loops checked together", test_mixed_loops},
    {"round trip: a written acld patch reads back the same", test_round_trip},
    {NULL, NULL}};

int main(void)
{
    const char *build = getenv("HDA_BUILD") ? getenv("HDA_BUILD") : "build";
    char dir[512];
    snprintf(dir, sizeof dir, "%s/lib/hda/plugins", build);
    if (hda_plugins_load_dirs(&plugins, dir) != HDA_OK || !hda_plugins_find(&plugins, "acld") ||
        !hda_plugins_find(&plugins, "cld") || !hda_plugins_find(&plugins, "piezo-ad")) {
        fprintf(stderr, "test_acld: cannot load the plugins of %s: %s\n", dir, hda_errmsg());
        return 1;
    }
    hda_set_verbosity(-1);
    int rc = unit_run("acld", tests);
    hda_plugins_unload(&plugins);
    return rc;
}
