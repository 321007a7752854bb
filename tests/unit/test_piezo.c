/* The piezo-ad plugin against exact solutions and its own contracts: the
 * one-mode PPF system of THEORY §10, the dense eigen solver, the layer
 * element, the sensor under a uniform curvature, polarity, the Woodbury
 * closed loop against a dense solve, the reduced model, the paper
 * cantilever's loss factor and saturation amplitude, tuning, saturation,
 * instability and bad input. */
#include <complex.h>
#include <stdlib.h>
#include <string.h>
#include "hda/hda.h"
#include "unit.h"

/* The plugin's math is plain C: compile it in to test it alone, and to read
 * the results the loaded plugin stores in its patches. */
#include "../../plugins/active/check.c"
#include "../../plugins/active/control.c"
#include "../../plugins/active/dense.c"
#include "../../plugins/piezo-ad/design.c"
#include "../../plugins/active/element.c"
#include "../../plugins/active/parse.c"
#include "../../plugins/piezo-ad/parse.c"
#include "../../plugins/active/propose.c"
#include "../../plugins/active/report.c"
#include "../../plugins/active/rom.c"
#include "../../plugins/active/statespace.c"

const hda_host *pz_host;
static hda_plugins plugins;
static const hda_method *piezo;

/* ---- Helpers ---------------------------------------------------------- */

/* The paper's cantilever (THEORY §8) followed by the given patches block. */
static char *paper_yaml(const char *extra)
{
    static const char head[] = "hda: 1\n"
                               "name: paper cantilever\n"
                               "beam:\n"
                               "  length: 286.8 mm\n"
                               "  width: 40 mm\n"
                               "  thickness: 2 mm\n"
                               "  material: Al-6082\n"
                               "  boundary: clamped-free\n"
                               "mesh:\n"
                               "  elements: 120\n"
                               "analysis:\n"
                               "  modes: 4\n"
                               "  temperature: 20 degC\n"
                               "  force_at: 0.02\n"
                               "  response_at: 1.0\n"
                               "  band: [1 Hz, 1000 Hz]\n";
    size_t n = sizeof head + strlen(extra) + 1;
    char *s = malloc(n);
    snprintf(s, n, "%s%s", head, extra);
    return s;
}

/* One AD patch on mode 1 at the paper's Table 9 span with the given
 * controller and amplifier flow mappings. */
static char *ad_yaml(const char *controller, const char *amplifier, const char *more)
{
    char buf[4096];
    snprintf(buf, sizeof buf,
             "%spatches:\n"
             "  - method: piezo-ad\n"
             "    span: [0.06, 0.26]\n"
             "    transducer: P-876.A12\n"
             "    actuator: top\n"
             "    sensor: bottom\n"
             "    controller: %s\n"
             "    amplifier: %s\n",
             more ? more : "", controller, amplifier);
    return paper_yaml(buf);
}

static const char *table8_mode1 = "{law: ppf, mode: 1, cutoff: 23.8 Hz, gain: 4, damping: 0.3}";
static const char *amp_2k = "{gain: 1, bandwidth: 2 kHz, order: 1, v_max: 100 V, delay: 0 s}";

/* Config and model of yaml; rc receives the first failure (model NULL). */
static hda_model *model_of(const char *yaml, hda_config **cfg, int *rc)
{
    *cfg = NULL;
    hda_model *m = NULL;
    *rc = hda_config_load_string(yaml, "x.yaml", unit_datadir(), cfg);
    if (!*rc)
        *rc = hda_model_from_config(*cfg, &plugins, &m);
    return m;
}

/* Model of yaml that must build and pass patch_check. */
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
    /* The report's figures (res.eta and the like), as the report slot has them. */
    for (int p = 0; p < m->npatch; p++)
        if (!strcmp(m->patch[p].method->name, "piezo-ad"))
            pz_patch_figures(m->patch[p].state, m);
    return m;
}

static void done(hda_model *m, hda_config *cfg)
{
    hda_model_free(m);
    hda_config_free(cfg);
}

/* Tip receptance of m at f, open or closed loop, by the core's full solve. */
static double complex tip(const hda_model *m, int closed, double f)
{
    double complex H;
    const double L = m->beam.length;
    CU_ASSERT_EQUAL(hda_frf_point(m, closed, 0.02 * L, L, 1, &f, &H), HDA_OK);
    return H;
}

/* The static gain limit 1 / (s C K^-1 B) of m's only loop from one direct
 * banded solve: K must be nonsingular (a beam without rigid modes). */
static double direct_static_limit(const hda_model *m)
{
    const int n = m->ndof, kd = m->kd;
    double *ab = calloc((size_t)(kd + 1) * n, sizeof *ab), *x = malloc((size_t)n * sizeof *x);
    hda_band K = {n, kd, ab};
    CU_ASSERT_EQUAL(hda_model_stiffness_real(m, 20.0, &K), HDA_OK);
    CU_ASSERT_EQUAL(pz_band_ldlt(n, kd, ab), 0);
    memcpy(x, m->loop[0].B, (size_t)n * sizeof *x);
    pz_band_solve(n, kd, ab, x);
    double P0 = 0;
    for (int i = 0; i < n; i++)
        P0 += m->loop[0].C[i] * x[i];
    free(ab);
    free(x);
    const pz_patch *p = m->patch[0].state;
    return 1.0 / (p->ctrl.polarity * P0);
}

/* Status and message of a config that must fail. */
static int fails(const char *yaml, const char *want, const char *where)
{
    hda_config *cfg;
    int rc;
    hda_model *m = model_of(yaml, &cfg, &rc);
    if (!rc)
        for (int p = 0; p < m->npatch && !rc; p++)
            rc = m->patch[p].method->patch_check(m->patch[p].method_state, &m->patch[p], m);
    const char *msg = hda_errmsg();
    int ok = rc != HDA_OK && strstr(msg, want) && (!where || strstr(msg, where));
    if (!ok)
        fprintf(stderr, "  status %d, message '%s', wanted '%s' at '%s'\n", rc, msg, want,
                where ? where : "");
    CU_ASSERT(ok);
    done(m, cfg);
    return rc;
}

/* A beam of any boundary pair with one piezo-ad patch (transducer tr at x/L
 * [x0, x1], controller ctrl) or none (tr NULL); lengths in mm; the force at
 * x/L 0.02, the response at x_out.  The caller frees the text. */
static char *beam_yaml_at(double L_mm, double b_mm, double h_mm, const char *material,
                          const char *boundary, int elements, const char *tr, double x0,
                          double x1, const char *ctrl, double x_out)
{
    char *s = NULL;
    size_t n = 0;
    FILE *f = open_memstream(&s, &n);
    fprintf(f, "hda: 1\n"
               "name: generated beam\n"
               "beam: {length: %.17g mm, width: %.17g mm, thickness: %.17g mm, material: %s, "
               "boundary: %s}\n"
               "mesh: {elements: %d}\n"
               "analysis: {modes: 4, temperature: 20 degC, force_at: 0.02, response_at: %.17g, "
               "band: [1 Hz, 100 kHz]}\n",
            L_mm, b_mm, h_mm, material, boundary, elements, x_out);
    if (tr)
        fprintf(f, "patches:\n"
                   "  - method: piezo-ad\n"
                   "    span: [%.17g, %.17g]\n"
                   "    transducer: %s\n"
                   "    controller: %s\n",
                x0, x1, tr, ctrl);
    fclose(f);
    return s;
}

/* beam_yaml_at with the response at the tip (x/L 1). */
static char *beam_yaml(double L_mm, double b_mm, double h_mm, const char *material,
                       const char *boundary, int elements, const char *tr, double x0, double x1,
                       const char *ctrl)
{
    return beam_yaml_at(L_mm, b_mm, h_mm, material, boundary, elements, tr, x0, x1, ctrl, 1.0);
}

/* The free-free bar of the independent model in issue 9: 207.9 mm, with the
 * paper cantilever's 40 x 2 mm Al-6082 section, at the meshes of the issue. */
static const int ff_meshes[] = {40, 45, 50, 51, 52, 53, 56, 70, 80, 100, 200};
#define FF_NMESH ((int)(sizeof ff_meshes / sizeof *ff_meshes))

/* ---- Modes of a free-free beam ------------------------------------------- */

/* Asking for one bending mode of a free-free beam used to fail with "the
 * eigen solver converged on 0 of 2 modes": two Ritz vectors against the
 * triple eigenvalue 0 of the rigid modes.  From 250 elements the rigid
 * modes' Lanczos eigenvalues, carrying the round-off of K - sigma M, passed
 * the rigid threshold and counted as bending modes near 0 Hz.  Every mesh
 * must give the three rigid modes and the first bending mode at
 * beta L = 4.730041. */
static void test_free_free_modes(void)
{
    const double L = 0.2079, h = 0.002, E = 70e9, rho = 2700;
    const double f1 = pow(4.730041, 2) / (2 * M_PI * L * L) * sqrt(E * h * h / (12 * rho));
    int meshes[FF_NMESH + 3];
    memcpy(meshes, ff_meshes, sizeof ff_meshes);
    meshes[FF_NMESH] = 250;
    meshes[FF_NMESH + 1] = 400;
    meshes[FF_NMESH + 2] = 600;
    for (int q = 0; q < FF_NMESH + 3; q++) {
        char *y = beam_yaml(207.9, 40, 2, "Al-6082", "free-free", meshes[q], NULL, 0, 0, NULL);
        hda_config *cfg;
        hda_model *m = NULL;
        CU_ASSERT_EQUAL_FATAL(hda_config_load_string(y, "x.yaml", unit_datadir(), &cfg), HDA_OK);
        CU_ASSERT_EQUAL_FATAL(hda_model_bare(cfg, &m), HDA_OK);
        for (int nb = 1; nb <= 3; nb++) {
            hda_modes *md = NULL;
            int rc = hda_modes_solve(m, 100.0, nb, &md);
            if (rc)
                fprintf(stderr, "  %d elements, %d bending modes: %s\n", m->ne, nb, hda_errmsg());
            CU_ASSERT_EQUAL(rc, HDA_OK);
            if (rc)
                continue;
            int rigid = 0;
            for (int k = 0; k < md->n; k++)
                rigid += md->kind[k] == HDA_MODE_RIGID;
            if (rigid != 3)
                fprintf(stderr, "  %d elements: %d rigid modes, want 3\n", m->ne, rigid);
            CU_ASSERT_EQUAL(rigid, 3);
            UNIT_REL(md->freq_hz[hda_modes_bending(md, 1)], f1, 1e-5);
            hda_modes_free(md);
        }
        done(m, cfg);
        free(y);
    }
}

/* ---- Rigid modes: the static correction and the stability model -------- */

/* The bar of the independent model with the paper's PPF-style filter on
 * mode 1 through an ideal amplifier, on a mesh of ne elements. */
static char *ff_yaml(const char *boundary, int ne, const char *ctrl)
{
    return beam_yaml(207.9, 40, 2, "Al-6082", boundary, ne, "PIC255-plate", 0.2805, 0.5121, ctrl);
}

static const char *ff_ctrl = "{law: ppf, mode: 1, cutoff: 260 Hz, gain: 1, damping: 0.3}";

/* Issue 9: on the free-free bar the static gain limit went from 202.75 to
 * 177.97 with the mesh and the loop was "unstable at gain 1e-09" on others:
 * the static correction factored the singular K, and the rigid modes' Jordan
 * blocks sat in the state space.  The limit must be the same on every mesh,
 * equal to the clamped-free bar's from a direct solve (a clamp is an
 * isostatic support: a self-equilibrated load strains a free bar as it
 * strains a clamped one), and the loop stable just below it. */
static void test_free_free_static_limit(void)
{
    hda_config *c0;
    char *y = ff_yaml("clamped-free", 100, ff_ctrl);
    hda_model *m0 = checked(y, &c0);
    const double want = direct_static_limit(m0);
    free(y);
    done(m0, c0);
    double eta40 = 0;
    for (int q = 0; q < FF_NMESH; q++) {
        hda_config *cfg;
        y = ff_yaml("free-free", ff_meshes[q], ff_ctrl);
        hda_model *m = checked(y, &cfg);
        pz_patch *p = m->patch[0].state;
        const pz_result *r = &p->res;
        if (fabs(r->gain_static_max - want) > 1e-6 * want || getenv("PZ_VERBOSE"))
            fprintf(stderr, "  %3d elements: static limit %.12g, want %.12g\n", m->ne,
                    r->gain_static_max, want);
        UNIT_REL(r->gain_static_max, want, 1e-6);
        /* An ideal amplifier: collocated PPF is stable up to the static
         * limit (THEORY 5), so the first unstable gain is that limit. */
        UNIT_REL(r->gain_max, want, 1e-6);
        CU_ASSERT_EQUAL(p->status, HDA_OK);
        pz_ctx *c;
        CU_ASSERT_EQUAL_FATAL(pz_ctx_new(m, piezo, &c), HDA_OK);
        /* Three rigid modes in the reduced model, none in the state space. */
        int rigid = 0;
        for (int k = 0; k < c->rom->n; k++)
            rigid += c->rom->modes->kind[k] == HDA_MODE_RIGID;
        CU_ASSERT_EQUAL(rigid, 3);
        CU_ASSERT_EQUAL(c->modal.n, c->rom->n - 3);
        const double g0 = p->ctrl.g;
        p->ctrl.g = want * (1 - 1e-6);
        double worst;
        CU_ASSERT_EQUAL(pz_ss_stable(&c->modal, &worst), 1);
        p->ctrl.g = want * (1 + 1e-6);
        CU_ASSERT_EQUAL(pz_ss_stable(&c->modal, &worst), 0);
        p->ctrl.g = 1e-9;
        CU_ASSERT_EQUAL(pz_ss_stable(&c->modal, &worst), 1);
        p->ctrl.g = g0;
        pz_ctx_free(c);
        free(y);
        done(m, cfg);
        /* Tuned, the loop damps the free bar as it damps a clamped one, the
         * same on every mesh. */
        y = ff_yaml("free-free", ff_meshes[q], "{law: ppf, mode: 1, tune: true}");
        m = checked(y, &cfg);
        r = &((const pz_patch *)m->patch[0].state)->res;
        CU_ASSERT(r->tune_ok && r->margin >= PZ_TUNE_MARGIN);
        CU_ASSERT(r->eta > 0.1 && r->eta > 10 * r->eta_open);
        if (q == 0)
            eta40 = r->eta;
        UNIT_REL(r->eta, eta40, 1e-4);
        free(y);
        done(m, cfg);
    }
}

/* Free-sliding has two rigid modes (translation and axial slide); its elastic
 * compliance is the free-clamped bar's, whose clamp adds just the two missing
 * supports.  The response is read off the clamp. */
static void test_free_sliding_static_limit(void)
{
    hda_config *c0, *c1;
    char *y0 = beam_yaml_at(207.9, 40, 2, "Al-6082", "free-clamped", 80, "PIC255-plate", 0.2805,
                            0.5121, ff_ctrl, 0.9);
    char *y1 = beam_yaml_at(207.9, 40, 2, "Al-6082", "free-sliding", 80, "PIC255-plate", 0.2805,
                            0.5121, ff_ctrl, 0.9);
    hda_model *m0 = checked(y0, &c0), *m1 = checked(y1, &c1);
    const pz_result *r = &((const pz_patch *)m1->patch[0].state)->res;
    UNIT_REL(r->gain_static_max, direct_static_limit(m0), 1e-6);
    UNIT_REL(r->gain_max, r->gain_static_max, 1e-6);
    pz_ctx *c;
    CU_ASSERT_EQUAL_FATAL(pz_ctx_new(m1, piezo, &c), HDA_OK);
    CU_ASSERT_EQUAL(c->rom->n - c->modal.n, 2);
    pz_ctx_free(c);
    free(y0);
    free(y1);
    done(m0, c0);
    done(m1, c1);
}

/* The reduced model of m (at 1000 Hz, 6 bending modes) for the force at
 * x/L 0.02 and the response at x/L x_out; *Fr receives F and r after it
 * (ndof each, one block the caller frees). */
static pz_rom *rom_of(hda_model *m, double x_out, double **Fr)
{
    const int N = m->ndof;
    double *F = calloc(2 * (size_t)N, sizeof *F);
    CU_ASSERT_FATAL(F != NULL);
    hda_model_point_force(m, 0.02 * m->beam.length, F);
    hda_model_point_output(m, x_out * m->beam.length, F + N);
    pz_rom *rom = NULL;
    CU_ASSERT_EQUAL_FATAL(pz_rom_new(m, 1000, 6, F, F + N, &rom), HDA_OK);
    *Fr = F;
    return rom;
}

/* A loop vector that is not self-equilibrated drives the rigid modes: the
 * checks refuse it rather than leave a free body under feedback; and a
 * static correction missing a rigid mode stalls instead of returning
 * garbage. */
static void test_rigid_contract(void)
{
    hda_config *cfg;
    char *y = ff_yaml("free-free", 60, ff_ctrl);
    int rc;
    hda_model *m = model_of(y, &cfg, &rc);
    CU_ASSERT_EQUAL_FATAL(rc, HDA_OK);
    double *B = m->loop[0].B, bmax = 0;
    for (int i = 0; i < m->ndof; i++)
        bmax = fmax(bmax, fabs(B[i]));
    const int dw = m->dof[10 * HDA_NSLOT + HDA_SLOT_W];
    B[dw] += 1e-3 * bmax; /* a net transverse force */
    pz_ctx *c = NULL;
    CU_ASSERT_EQUAL(pz_ctx_new(m, piezo, &c), HDA_ENUMERIC);
    CU_ASSERT(strstr(hda_errmsg(), "rigid-body mode") && strstr(hda_errmsg(), "patch 1"));
    pz_ctx_free(c);
    B[dw] -= 1e-3 * bmax;
    /* The reduced model without its first rigid mode. */
    const int N = m->ndof;
    double *F;
    pz_rom *rom = rom_of(m, 1.0, &F);
    const double *r = F + N;
    CU_ASSERT_EQUAL_FATAL(rom->modes->kind[0], HDA_MODE_RIGID);
    hda_modes *md = rom->modes;
    md->phi += N;
    md->n--;
    rom->w2++;
    rom->n--;
    CU_ASSERT_EQUAL(static_residuals(rom, F, r), HDA_ENUMERIC);
    CU_ASSERT(strstr(hda_errmsg(), "did not converge") != NULL);
    md->phi -= N;
    md->n++;
    rom->w2--;
    rom->n++;
    pz_rom_free(rom);
    free(F);
    free(y);
    done(m, cfg);
}

/* r^T R g for the residual flexibility R of the modes md leaves out, from
 * its definition: the sum of r^T phi phi^T g / lambda over the modes above
 * the md->n kept, all of them from LAPACK's dense dsygv on (K at f_ref, M).
 * (K^-1 less the kept modes would do in exact arithmetic, but the solve's
 * error along mode 1 is cond(K) eps, 1e-6 of the residual on a cantilever.) */
static double spectral_residual(const hda_model *m, const hda_modes *md, double f_ref,
                                const double *g, const double *r)
{
    const int N = m->ndof, kd = m->kd;
    hda_band K = {N, kd, malloc((size_t)(kd + 1) * N * sizeof(double))};
    double *A = calloc((size_t)N * N, sizeof *A), *B = calloc((size_t)N * N, sizeof *B);
    double *lam = malloc((size_t)N * sizeof *lam);
    CU_ASSERT_FATAL(K.ab && A && B && lam);
    CU_ASSERT_EQUAL_FATAL(hda_model_stiffness_real(m, f_ref, &K), HDA_OK);
    for (int j = 0; j < N; j++)
        for (int i = j - kd > 0 ? j - kd : 0; i <= j; i++) {
            const size_t at = (size_t)kd + i - j + (size_t)j * (kd + 1);
            A[i + (size_t)j * N] = A[j + (size_t)i * N] = K.ab[at];
            B[i + (size_t)j * N] = B[j + (size_t)i * N] = m->M.ab[at];
        }
    CU_ASSERT_EQUAL_FATAL(LAPACKE_dsygv(LAPACK_COL_MAJOR, 1, 'V', 'U', N, A, N, B, N, lam), 0);
    /* The same modes are kept.  (The dense solve's lowest eigenvalues are
     * good to cond(K) eps, about 1e-6; the ones summed lie far above.) */
    for (int k = 0; k < md->n; k++)
        UNIT_REL(lam[k], md->lambda[k], 1e-4);
    double s = 0;
    for (int k = md->n; k < N; k++) {
        const double *phi = A + (size_t)k * N;
        double pg = 0, pr = 0;
        for (int i = 0; i < N; i++) {
            pg += phi[i] * g[i];
            pr += phi[i] * r[i];
        }
        s += pr * pg / lam[k];
    }
    free(K.ab);
    free(A);
    free(B);
    free(lam);
    return s;
}

/* The static correction of a beam held against rigid motion comes from K
 * itself in one pass (static_residuals with sigma 0): r^T R F, r^T R B,
 * C^T R F and C^T R B against spectral_residual, on a cantilever and a
 * clamped-clamped beam with a patch in two places.  And when K refuses its
 * factorisation though no kept mode is called rigid (provoked: a free bar's
 * rigid modes relabelled), the shifted iteration takes over and gives what
 * it gives with the labels right. */
static void test_static_residuals_one_pass(void)
{
    static const char *const ends[2] = {"clamped-free", "clamped-clamped"};
    static const double at[2][2] = {{0.06, 0.26}, {0.40, 0.55}};
    for (int e = 0; e < 2; e++)
        for (int q = 0; q < 2; q++) {
            hda_config *cfg;
            const double x_out = e ? 0.7 : 1.0;
            char *y = beam_yaml_at(286.8, 40, 2, "Al-6082", ends[e], 120, "PIC255-plate",
                                   at[q][0], at[q][1], "{law: ppf, mode: 1, tune: true}", x_out);
            hda_model *m = checked(y, &cfg);
            double *F;
            pz_rom *rom = rom_of(m, x_out, &F);
            const double *r = F + m->ndof;
            for (int k = 0; k < rom->n; k++)
                CU_ASSERT(rom->modes->kind[k] != HDA_MODE_RIGID);
            const double *B = m->loop[0].B, *C = m->loop[0].C;
            const double want[4] = {spectral_residual(m, rom->modes, 1000, F, r),
                                    spectral_residual(m, rom->modes, 1000, B, r),
                                    spectral_residual(m, rom->modes, 1000, F, C),
                                    spectral_residual(m, rom->modes, 1000, B, C)};
            const double got[4] = {rom->RrF, rom->RrB[0], rom->RCF[0], rom->RCB[0]};
            for (int k = 0; k < 4; k++) {
                if (!(fabs(got[k] - want[k]) <= 1e-9 * fabs(want[k])))
                    fprintf(stderr, "  %s, x/L %.2f: residual %d is %.12g, spectrally %.12g\n",
                            ends[e], at[q][0], k, got[k], want[k]);
                UNIT_REL(got[k], want[k], 1e-9);
            }
            pz_rom_free(rom);
            free(F);
            free(y);
            done(m, cfg);
        }
    /* The fallback: a free bar whose rigid modes are labelled elastic. */
    hda_config *cfg;
    char *y = ff_yaml("free-free", 60, ff_ctrl);
    hda_model *m = checked(y, &cfg);
    double *F;
    pz_rom *rom = rom_of(m, 1.0, &F);
    const double *r = F + m->ndof;
    const double RrF = rom->RrF;
    int relabelled = 0;
    for (int k = 0; k < rom->n; k++)
        if (rom->modes->kind[k] == HDA_MODE_RIGID) {
            rom->modes->kind[k] = HDA_MODE_BENDING;
            relabelled++;
        }
    CU_ASSERT(relabelled >= 2);
    CU_ASSERT_EQUAL(static_residuals(rom, F, r), HDA_OK);
    UNIT_REL(rom->RrF, RrF, 1e-9);
    pz_rom_free(rom);
    free(F);
    free(y);
    done(m, cfg);
}

/* The reduced model of a free beam against the full solve: with the rigid
 * modes as mass lines and the elastic residual, the receptance agrees as it
 * does on the cantilever. */
static void test_free_free_reduced_model(void)
{
    hda_config *cfg;
    char *y = ff_yaml("free-free", 80, ff_ctrl);
    hda_model *m = checked(y, &cfg);
    pz_ctx *c;
    CU_ASSERT_EQUAL_FATAL(pz_ctx_new(m, piezo, &c), HDA_OK);
    enum { NF = 120 };
    double f[NF];
    double complex H[NF];
    for (int k = 0; k < NF; k++)
        f[k] = 2.0 * pow(1500.0, (double)k / (NF - 1));
    for (int closed = 0; closed < 2; closed++) {
        CU_ASSERT_EQUAL(hda_frf_point(m, closed, c->x_in, c->x_out, NF, f, H), HDA_OK);
        double worst = 0;
        for (int k = 0; k < NF; k++) {
            double complex w;
            CU_ASSERT_EQUAL(pz_rom_eval(c->rom, f[k], closed, &w, NULL, NULL), HDA_OK);
            worst = fmax(worst, cabs(w - H[k]) / cabs(H[k]));
        }
        if (!(worst < 1.5e-2) || getenv("PZ_VERBOSE"))
            fprintf(stderr, "  free-free reduced model against full (%s loop): %.3g\n",
                    closed ? "closed" : "open", worst);
        CU_ASSERT(worst < 1.5e-2);
    }
    pz_ctx_free(c);
    free(y);
    done(m, cfg);
}

/* ---- The authority threshold ---------------------------------------------- */

/* Issue 9: a cantilever patch at x/L 0.748-0.835 was refused because its
 * b_1 c_1 fell under 1e-6 of the largest product over the 13 modes kept; the
 * same patch passed with fewer.  Its share of the static authority is the
 * same whatever the number kept, and it is accepted with its small real
 * authority; a patch centred on a free bar, where mode 2 bends
 * antisymmetrically, is refused with every number. */
static void test_authority_independent_of_modes(void)
{
    static const int kept[] = {4, 8, 13, 20};
    hda_config *cfg;
    char *y = beam_yaml(286.8, 40, 2, "Al-6082", "clamped-free", 120, "PIC255-plate", 0.748,
                        0.835, "{law: ppf, mode: 1, tune: true}");
    hda_model *m = checked(y, &cfg);
    const pz_patch *p = m->patch[0].state;
    CU_ASSERT(p->res.tune_ok && p->res.adds_damping);
    CU_ASSERT(p->res.eta > 2 * p->res.eta_open);
    double kappa[4], old[4];
    for (int k = 0; k < 4; k++) {
        pz_ctx *c;
        CU_ASSERT_EQUAL_FATAL(ctx_new_modes(m, piezo, kept[k], &c), HDA_OK);
        CU_ASSERT_EQUAL(c->rom->nbend, kept[k]);
        CU_ASSERT_EQUAL(set_polarity(c), HDA_OK);
        kappa[k] = p->res.authority;
        /* The old measure, against the largest product kept. */
        double big = 0;
        for (int j = 0; j < c->rom->n; j++)
            big = fmax(big, fabs(c->rom->pB[j] * c->rom->pC[j]));
        old[k] = fabs(p->res.b_r * p->res.c_r) / big;
        pz_ctx_free(c);
        UNIT_REL(kappa[k], kappa[0], 1e-8);
    }
    if (getenv("PZ_VERBOSE"))
        fprintf(stderr, "  x/L 0.748-0.835: authority %.4g; b1c1 / max bkck %.3g .. %.3g\n",
                kappa[0], old[0], old[3]);
    CU_ASSERT(kappa[0] > 1e3 * PZ_AUTHORITY_MIN);
    CU_ASSERT(old[3] < 1e-6 && old[0] > 1e-6); /* the old verdict flipped */
    free(y);
    done(m, cfg);
    y = beam_yaml(207.9, 40, 2, "Al-6082", "free-free", 80, "PIC255-plate", 0.38, 0.62,
                  "{law: ppf, mode: 2, tune: true}");
    int rc;
    m = model_of(y, &cfg, &rc);
    CU_ASSERT_EQUAL_FATAL(rc, HDA_OK);
    for (int k = 0; k < 4; k++) {
        pz_ctx *c;
        CU_ASSERT_EQUAL_FATAL(ctx_new_modes(m, piezo, kept[k], &c), HDA_OK);
        CU_ASSERT_EQUAL(set_polarity(c), HDA_EINPUT);
        CU_ASSERT(strstr(hda_errmsg(), "neither drive nor sense mode 2") != NULL);
        CU_ASSERT(strstr(hda_errmsg(), "x.yaml:") != NULL);
        pz_ctx_free(c);
    }
    free(y);
    done(m, cfg);
}

/* ---- THEORY §10: PPF on one mode --------------------------------------- */

/* xi'' + 2 zeta w xi' + w^2 xi = g w^2 eta, eta'' + 2 zeta_f w_f eta' +
 * w_f^2 eta = w_f^2 xi: one mode with b = w^2, c = 1 and an ideal
 * amplifier. */
static int one_mode(double g, double complex lam[4])
{
    static const double w = 1, zeta = 0.01, b = 1, c = 1;
    pz_ctrl ctrl = {1, 1.0 / (2 * M_PI), g, 0.3, 1, {1, 0, 1, 100, 0}}; /* w_f = 1 rad/s */
    const pz_ctrl *cp = &ctrl;
    pz_modal s = {1, 1, &w, &zeta, &b, &c, NULL, &cp, NULL};
    CU_ASSERT_EQUAL(pz_ss_size(&s), 4);
    CU_ASSERT_EQUAL(pz_ss_poles(&s, lam), HDA_OK);
    return pz_ss_stable(&s, NULL);
}

static void test_ppf_one_mode(void)
{
    double complex lam[4];
    CU_ASSERT_EQUAL(one_mode(0.5, lam), 1);
    /* Two pole pairs: 0.558 rad/s (zeta 0.296) and 1.267 rad/s (zeta 0.114). */
    const double want_w[2] = {0.558, 1.267}, want_z[2] = {0.296, 0.114};
    for (int q = 0; q < 2; q++) {
        int found = 0;
        for (int k = 0; k < 4; k++) {
            const double a = cabs(lam[k]), z = -creal(lam[k]) / a;
            if (cimag(lam[k]) > 0 && fabs(a - want_w[q]) < 1e-3) {
                found = 1;
                CU_ASSERT(fabs(z - want_z[q]) < 1e-3);
            }
        }
        CU_ASSERT(found);
    }
    const double stable[] = {0.1, 0.5, 0.9, 0.999}, unstable[] = {1.001, 1.1, 2, 10};
    for (int k = 0; k < 4; k++) {
        CU_ASSERT_EQUAL(one_mode(stable[k], lam), 1);
        CU_ASSERT_EQUAL(one_mode(unstable[k], lam), 0);
    }
}

/* The amplifier's low-pass stages and the delay's Pade approximant in the
 * state space: every pole of one mode under PPF through them is a root of
 * s^2 + 2 zeta w s + w^2 - b c s_p A(s) H(s), evaluated here directly. */
static void test_ppf_amplifier_delay(void)
{
    static const double w = 1, zeta = 0.01, b = 1, c = 1;
    const pz_ctrl ctrl = {1, 1.3 / (2 * M_PI), 0.4, 0.25, 1, {1.7, 3.0 / (2 * M_PI), 2, 100, 0.2}};
    const pz_ctrl *cp = &ctrl;
    pz_modal s = {1, 1, &w, &zeta, &b, &c, NULL, &cp, NULL};
    const int N = pz_ss_size(&s);
    CU_ASSERT_EQUAL_FATAL(N, 2 + 2 + 2 + 2);
    double complex lam[8];
    CU_ASSERT_EQUAL_FATAL(pz_ss_poles(&s, lam), HDA_OK);
    for (int k = 0; k < N; k++) {
        const double complex z = lam[k], wc = 2 * M_PI * ctrl.fc, wa = 3.0, tau = 0.2;
        const double complex H = ctrl.g * wc * wc / (z * z + 2 * ctrl.zeta * wc * z + wc * wc);
        const double complex pade = (1 - z * tau / 2 + z * z * tau * tau / 12) /
                                    (1 + z * tau / 2 + z * z * tau * tau / 12);
        const double complex A = 1.7 / ((1 + z / wa) * (1 + z / wa)) * pade;
        /* Multiply out the denominators so that the residual is a
         * polynomial, of the size of its largest term. */
        const double complex den = (z * z + 2 * ctrl.zeta * wc * z + wc * wc) * (1 + z / wa) *
                                   (1 + z / wa) * (1 + z * tau / 2 + z * z * tau * tau / 12);
        const double complex res = (z * z + 2 * zeta * w * z + w * w) * den - b * c * A * H * den;
        const double scale = pow(fmax(cabs(z), 1.0), 8);
        CU_ASSERT(cabs(res) < 1e-9 * scale);
    }
    /* The frequency response of the same chain: H and A at s = i w. */
    const double om = 0.77;
    const double complex si = I * om, wc = 2 * M_PI * ctrl.fc;
    const double complex H = ctrl.g * wc * wc / (si * si + 2 * ctrl.zeta * wc * si + wc * wc);
    const double complex A = 1.7 / ((1 + si / 3.0) * (1 + si / 3.0)) * cexp(-si * 0.2);
    CU_ASSERT(cabs(pz_ctrl_gain(&ctrl, om) - A * H) < 1e-13 * cabs(A * H));
}

/* ---- Dense eigenvalues -------------------------------------------------- */

static void test_eig(void)
{
    /* Known eigenvalues a_k +- i b_k in 2 x 2 blocks, hidden by a
     * similarity with a dense unit lower-triangular T. */
    enum { N = 30 };
    double A[N * N] = {0}, T[N * N] = {0}, TA[N * N], S[N * N];
    double complex want[N], got[N];
    unsigned seed = 12345;
    for (int k = 0; k < N / 2; k++) {
        const double a = -0.1 * k + 0.05, b = 1 + 0.37 * k;
        A[2 * k + 2 * k * N] = A[2 * k + 1 + (2 * k + 1) * N] = a;
        A[2 * k + (2 * k + 1) * N] = b;
        A[2 * k + 1 + 2 * k * N] = -b;
        want[2 * k] = a + I * b;
        want[2 * k + 1] = a - I * b;
    }
    for (int i = 0; i < N; i++) {
        T[i + i * N] = 1;
        for (int j = 0; j < i; j++) {
            seed = seed * 1103515245u + 12345u;
            T[i + j * N] = ((seed >> 16) % 2000) / 1000.0 - 1;
        }
    }
    for (int i = 0; i < N; i++)
        for (int j = 0; j < N; j++) {
            double s = 0;
            for (int k = 0; k < N; k++)
                s += T[i + k * N] * A[k + j * N];
            TA[i + j * N] = s;
        }
    /* S = TA T^-1 by back substitution on the unit lower triangle. */
    for (int i = 0; i < N; i++)
        for (int j = N - 1; j >= 0; j--) {
            double s = TA[i + j * N];
            for (int k = j + 1; k < N; k++)
                s -= S[i + k * N] * T[k + j * N];
            S[i + j * N] = s;
        }
    CU_ASSERT_EQUAL_FATAL(pz_eig(N, S, got), HDA_OK);
    double worst = 0;
    for (int k = 0; k < N; k++) {
        double best = INFINITY;
        for (int q = 0; q < N; q++)
            best = fmin(best, cabs(got[k] - want[q]));
        worst = fmax(worst, best);
    }
    CU_ASSERT(worst < 1e-9);
    /* A companion matrix of (x - 1)(x - 2)(x - 3)(x + 0.5) = x^4 - 5.5 x^3 + 8 x^2
     * - 0.5 x - 3: badly scaled, real roots. */
    double Cm[16] = {0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 3, 0.5, -8, 5.5};
    double complex r[4];
    CU_ASSERT_EQUAL_FATAL(pz_eig(4, Cm, r), HDA_OK);
    const double roots[4] = {1, 2, 3, -0.5};
    for (int q = 0; q < 4; q++) {
        double best = INFINITY;
        for (int k = 0; k < 4; k++)
            best = fmin(best, cabs(r[k] - roots[q]));
        CU_ASSERT(best < 1e-10);
    }
}

/* Greedy nearest-pair distance between two spectra of n eigenvalues, each
 * difference relative to max(|a|, floor). */
static double spectra_apart(int n, const double complex *a, const double complex *b,
                            double floor)
{
    unsigned char used[64] = {0};
    double worst = 0;
    for (int k = 0; k < n; k++) {
        int best = -1;
        double bd = INFINITY;
        for (int q = 0; q < n; q++)
            if (!used[q] && cabs(a[k] - b[q]) < bd) {
                bd = cabs(a[k] - b[q]);
                best = q;
            }
        used[best] = 1;
        worst = fmax(worst, bd / fmax(cabs(a[k]), floor));
    }
    return worst;
}

static double urand(unsigned *seed)
{
    *seed = *seed * 1103515245u + 12345u;
    return ((*seed >> 8) & 0xffffff) / (double)0x1000000;
}

/* Random closed-loop modal data: 4 to 17 modes with frequencies over four
 * decades and light damping, loops (one to three when 0) with random
 * couplings, lag and delay.  The arrays live in the struct, which s points into. */
typedef struct random_loops {
    double w[20], zeta[20], b[20 * 3], c[3 * 20], D[9];
    pz_ctrl ctrl[3];
    const pz_ctrl *cp[3];
    pz_modal s;
} random_loops;

static void random_loops_new(unsigned *seed, int loops, random_loops *r)
{
    const int n = 4 + (int)(urand(seed) * 14), drawn = 1 + (int)(urand(seed) * 3);
    const int nl = loops ? loops : drawn;
    for (int k = 0; k < n; k++) {
        r->w[k] = 2 * M_PI * 10 * pow(1e4, (k + urand(seed)) / n);
        r->zeta[k] = 1e-5 + 1e-2 * urand(seed);
    }
    for (int j = 0; j < nl; j++) {
        for (int k = 0; k < n; k++) {
            r->b[k + j * n] = (2 * urand(seed) - 1) * r->w[k];
            r->c[j + k * nl] = (2 * urand(seed) - 1) * r->w[k];
        }
        for (int i = 0; i < nl; i++)
            r->D[i + j * nl] = 0.01 * (2 * urand(seed) - 1);
        r->ctrl[j] = (pz_ctrl){.mode = 1, .fc = r->w[j] / (2 * M_PI) * (0.9 + 0.3 * urand(seed)),
                               .g = 0.05 * urand(seed), .zeta = 0.05 + urand(seed),
                               .polarity = urand(seed) < 0.5 ? -1 : 1,
                               .amp = {1, urand(seed) < 0.5 ? 2000 : 0, 1, 100,
                                       urand(seed) < 0.3 ? 5e-5 : 0}};
        r->cp[j] = &r->ctrl[j];
    }
    r->s = (pz_modal){n, nl, r->w, r->zeta, r->b, r->c, r->D, r->cp, NULL};
}

/* The inline QR (pz_eig) against LAPACK's dgeev (eig_lapack): seeded random
 * dense matrices of every size to 40, and closed-loop state matrices of
 * random modal data (frequencies over four decades, light damping, one to
 * three loops with lag and delay), where the stability verdict must agree
 * too. */
static void test_eig_against_lapack(void)
{
    enum { NMAX = 48 };
    double A[NMAX * NMAX], B[NMAX * NMAX], row[NMAX];
    double complex mine[NMAX], ref[NMAX];
    double worst_dense = 0, worst_state = 0;
    for (unsigned trial = 0; trial < 200; trial++) {
        unsigned seed = 1000 + trial;
        const int n = 1 + (int)(trial % 40);
        for (int k = 0; k < n * n; k++)
            A[k] = B[k] = 2 * urand(&seed) - 1;
        CU_ASSERT_EQUAL_FATAL(pz_eig(n, A, mine), HDA_OK);
        CU_ASSERT_EQUAL_FATAL(eig_lapack(n, B, ref), HDA_OK);
        const double d = spectra_apart(n, ref, mine, 1e-3);
        worst_dense = fmax(worst_dense, d);
        if (!(d < 1e-10))
            fprintf(stderr, "  dense trial %u (n %d): apart %.3g\n", trial, n, d);
        CU_ASSERT(d < 1e-10);
    }
    for (unsigned trial = 0; trial < 200; trial++) {
        unsigned seed = 5000 + trial;
        random_loops r;
        random_loops_new(&seed, 0, &r);
        const pz_modal s = r.s;
        const int N = pz_ss_size(&s);
        CU_ASSERT_FATAL(N <= NMAX);
        CU_ASSERT_EQUAL_FATAL(build(&s, N, A, row), HDA_OK);
        memcpy(B, A, (size_t)N * N * sizeof *A);
        CU_ASSERT_EQUAL_FATAL(pz_eig(N, A, mine), HDA_OK);
        CU_ASSERT_EQUAL_FATAL(eig_lapack(N, B, ref), HDA_OK);
        const double d = spectra_apart(N, ref, mine, 1.0);
        const double wm = pz_ss_worst(&s, mine, N), wr = pz_ss_worst(&s, ref, N);
        worst_state = fmax(worst_state, d);
        const int same = (wm <= PZ_STABLE_TOL) == (wr <= PZ_STABLE_TOL);
        if (!(d < 1e-9) || !same)
            fprintf(stderr, "  state trial %u (seed %u, N %d): apart %.3g, worst %.3g and %.3g\n",
                    trial, 5000 + trial, N, d, wm, wr);
        CU_ASSERT(d < 1e-9);
        CU_ASSERT(same);
    }
    fprintf(stderr, "  inline QR against dgeev: dense %.2g, state matrices %.2g apart\n",
            worst_dense, worst_state);
}

/* One loop's poles as the roots of its characteristic function
 * (statespace.c: char_setup, char_roots) against the QR iteration, on 300
 * seeded one-loop systems (4 to 17 modes over four decades, lag, delay):
 * from the open loop, and warm from the poles of the same system with its
 * gain 2 % and cut-off 1 % away, as tuning's searches call it.  Both give
 * the QR's spectrum to 1e-9 and its stability verdict; nearly all succeed
 * (the rest fall back to the QR in pz_ss_poles). */
static void test_char_against_qr(void)
{
    enum { NMAX = 64 };
    double A[NMAX * NMAX], B[NMAX * NMAX], row[NMAX];
    double complex qr[NMAX], cold[NMAX], warm[NMAX];
    int solved = 0, warmed = 0;
    double worst = 0;
    for (unsigned trial = 0; trial < 300; trial++) {
        unsigned seed = 11000 + trial;
        random_loops r;
        random_loops_new(&seed, 1, &r);
        const int N = pz_ss_size(&r.s);
        CU_ASSERT_FATAL(N <= NMAX);
        for (int pass = 0; pass < 2; pass++) {
            if (pass) {
                r.ctrl[0].g *= 1.02;
                r.ctrl[0].fc *= 0.99;
            }
            CU_ASSERT_EQUAL_FATAL(build(&r.s, N, A, row), HDA_OK);
            memcpy(B, A, (size_t)N * N * sizeof *A);
            CU_ASSERT_EQUAL_FATAL(pz_eig(N, B, qr), HDA_OK);
            charfn c;
            CU_ASSERT_FATAL(char_setup(&c, r.s.n, N, A));
            double complex *got = pass ? warm : cold;
            if (char_roots(&c, N, A, pass ? cold : NULL, got))
                break; /* pz_ss_poles would ask the QR */
            const double d = spectra_apart(N, qr, got, 1.0);
            const int same = (pz_ss_worst(&r.s, qr, N) <= PZ_STABLE_TOL) ==
                             (pz_ss_worst(&r.s, got, N) <= PZ_STABLE_TOL);
            worst = fmax(worst, d);
            if (!(d < 1e-9) || !same)
                fprintf(stderr, "  trial %u (N %d, %s): apart %.3g, verdicts %s\n", trial, N,
                        pass ? "warm" : "cold", d, same ? "agree" : "differ");
            CU_ASSERT(d < 1e-9);
            CU_ASSERT(same);
            solved += !pass;
            warmed += pass;
        }
    }
    if (!(solved >= 150 && warmed >= 150))
        fprintf(stderr, "  %d of 300 solved cold, %d warm; apart at most %.3g\n", solved, warmed,
                worst);
    CU_ASSERT(solved >= 150);
    CU_ASSERT(warmed >= 150);
    /* pz_ss_poles with and without it: the same poles. */
    double complex lam[2][NMAX];
    unsigned seed = 11500;
    random_loops r;
    random_loops_new(&seed, 1, &r);
    const int N = pz_ss_size(&r.s);
    const int had = pz_ss_char(-1);
    for (int v = 0; v < 2; v++) {
        pz_ss_char(v);
        CU_ASSERT_EQUAL_FATAL(pz_ss_poles(&r.s, lam[v]), HDA_OK);
    }
    pz_ss_char(had);
    CU_ASSERT(spectra_apart(N, lam[0], lam[1], 1.0) < 1e-9);
}

/* A loop with g = 0 feeds nothing back, and pz_ss_poles takes it out
 * (poles_without_idle): the loops that act get their own poles, the idle
 * ones their filter's, low-pass stages' and delay's in closed form.  On 200
 * seeded systems of two and three loops, some or all of them idle, with one
 * or two low-pass stages: the QR's spectrum of the whole state matrix and
 * its stability verdict.  (Two stages are a Jordan block, which the QR
 * spreads by about sqrt(eps): there 1e-6.) */
static void test_idle_loops_against_qr(void)
{
    enum { NMAX = 64 };
    double A[NMAX * NMAX], row[NMAX];
    double complex qr[NMAX], got[NMAX];
    int cases = 0;
    for (unsigned trial = 0; trial < 200; trial++) {
        unsigned seed = 13000 + trial;
        random_loops r;
        random_loops_new(&seed, 2 + (int)(trial % 2), &r);
        const int nl = r.s.nl, order = 1 + (int)(trial / 2 % 2);
        /* Idle loops: a nonempty subset, all of them one time in eight. */
        int mask = 1 + (int)(urand(&seed) * ((1 << nl) - 1));
        if (trial % 8 == 7)
            mask = (1 << nl) - 1;
        for (int j = 0; j < nl; j++) {
            r.ctrl[j].amp.order = order;
            if (mask >> j & 1)
                r.ctrl[j].g = 0;
        }
        const int N = pz_ss_size(&r.s);
        CU_ASSERT_FATAL(N <= NMAX);
        CU_ASSERT_EQUAL_FATAL(build(&r.s, N, A, row), HDA_OK);
        CU_ASSERT_EQUAL_FATAL(pz_eig(N, A, qr), HDA_OK);
        CU_ASSERT_EQUAL_FATAL(pz_ss_poles(&r.s, got), HDA_OK);
        const double d = spectra_apart(N, qr, got, 1.0), tol = order > 1 ? 1e-6 : 1e-9;
        const int same = (pz_ss_worst(&r.s, qr, N) <= PZ_STABLE_TOL) ==
                         (pz_ss_worst(&r.s, got, N) <= PZ_STABLE_TOL);
        if (!(d < tol) || !same)
            fprintf(stderr, "  trial %u (N %d, %d loops, idle mask %d): apart %.3g, verdicts %s\n",
                    trial, N, nl, mask, d, same ? "agree" : "differ");
        CU_ASSERT(d < tol);
        CU_ASSERT(same);
        cases++;
    }
    CU_ASSERT_EQUAL(cases, 200);
}

/* The warm start iterates only the roots on and above the real axis and
 * takes the others as their conjugates, and repairs what that leaves
 * (char_roots, warm_roots).  On 100 seeded systems, from the poles of one
 * setting to another: a filter damped 0.5 (a complex pair) to 1.6 (two
 * real filter poles) and back, where a pair must meet or leave the real
 * axis; 0.5 to 0.55, a tuning step; and a jump of the gain by 3 and the
 * cut-off by 0.8, a grid step, where Newton sends a mode and its filter to
 * one root.  Each call either gives the QR's spectrum, with exact conjugate
 * pairs, or refuses (the QR then decides); the repair must solve a good
 * share of the crossings, and some calls must refuse. */
static void test_char_warm_crossing(void)
{
    enum { NMAX = 64 };
    double A[NMAX * NMAX], B[NMAX * NMAX], row[NMAX];
    double complex qr[NMAX], from[NMAX], got[NMAX];
    int refused = 0, solved_leg[4] = {0};
    for (unsigned trial = 0; trial < 100; trial++) {
        unsigned seed = 12000 + trial;
        random_loops r;
        random_loops_new(&seed, 1, &r);
        const int N = pz_ss_size(&r.s);
        CU_ASSERT_FATAL(N <= NMAX);
        charfn c;
        /* Across the real axis both ways, a step, a jump (g and fc). */
        static const double zeta[4][2] = {{0.5, 1.6}, {1.6, 0.5}, {0.5, 0.55}, {0.5, 0.5}};
        const double g0 = r.ctrl[0].g, fc0 = r.ctrl[0].fc;
        for (int leg = 0; leg < 4; leg++) {
            r.ctrl[0].zeta = zeta[leg][0];
            r.ctrl[0].g = g0;
            r.ctrl[0].fc = fc0;
            CU_ASSERT_EQUAL_FATAL(build(&r.s, N, A, row), HDA_OK);
            memcpy(B, A, (size_t)N * N * sizeof *A);
            CU_ASSERT_EQUAL_FATAL(pz_eig(N, B, from), HDA_OK);
            r.ctrl[0].zeta = zeta[leg][1];
            if (leg == 3) {
                r.ctrl[0].g = 3 * g0;
                r.ctrl[0].fc = 0.8 * fc0;
            }
            CU_ASSERT_EQUAL_FATAL(build(&r.s, N, A, row), HDA_OK);
            memcpy(B, A, (size_t)N * N * sizeof *A);
            CU_ASSERT_EQUAL_FATAL(pz_eig(N, B, qr), HDA_OK);
            CU_ASSERT_FATAL(char_setup(&c, r.s.n, N, A));
            if (char_roots(&c, N, A, from, got)) {
                refused++;
                continue;
            }
            solved_leg[leg]++;
            const double d = spectra_apart(N, qr, got, 1.0);
            if (!(d < 1e-9))
                fprintf(stderr, "  trial %u leg %d (N %d): apart %.3g\n", trial, leg, N, d);
            CU_ASSERT(d < 1e-9);
            for (int i = 0; i < N; i++) {
                if (cimag(got[i]) == 0)
                    continue;
                int exact = 0;
                for (int j = 0; j < N; j++)
                    exact |= j != i && got[j] == conj(got[i]);
                CU_ASSERT(exact);
            }
        }
    }
    /* Measured: 41, 67, 67 and 73 (without the repair 0, 0, 67 and 73: the
     * rest are systems whose roots f'/f cannot place, left to the QR). */
    const int most = solved_leg[0] >= 30 && solved_leg[1] >= 50 && solved_leg[2] >= 55 &&
                     solved_leg[3] >= 60;
    if (!(refused > 0 && most) || getenv("PZ_VERBOSE"))
        fprintf(stderr, "  %d warm calls refused; solved of 100: %d, %d, %d, %d\n", refused,
                solved_leg[0], solved_leg[1], solved_leg[2], solved_leg[3]);
    CU_ASSERT(refused > 0);
    CU_ASSERT(most);
}

/* pz_eig's AVX copy of the QR (qr_avx.c, -mavx -O3) gives the portable
 * copy's bits: seeded dense matrices of every size to 40 and closed-loop
 * state matrices of random modal data (random_loops_new). */
static void test_eig_simd_same_bits(void)
{
    enum { NMAX = 64 };
    double A[NMAX * NMAX], B[NMAX * NMAX], row[NMAX];
    double complex got[2][NMAX];
    const int had = pz_eig_simd(-1);
    int differ = 0, trials = 0;
    for (unsigned trial = 0; trial < 160; trial++) {
        unsigned seed = 7000 + trial;
        int n;
        if (trial < 80) {
            n = 1 + (int)(trial % 40);
            for (int k = 0; k < n * n; k++)
                A[k] = 2 * urand(&seed) - 1;
        } else {
            random_loops r;
            random_loops_new(&seed, 0, &r);
            n = pz_ss_size(&r.s);
            CU_ASSERT_FATAL(n <= NMAX);
            CU_ASSERT_EQUAL_FATAL(build(&r.s, n, A, row), HDA_OK);
        }
        for (int v = 0; v < 2; v++) {
            memcpy(B, A, (size_t)n * n * sizeof *A);
            pz_eig_simd(v);
            CU_ASSERT_EQUAL_FATAL(pz_eig(n, B, got[v]), HDA_OK);
        }
        differ += memcmp(got[0], got[1], (size_t)n * sizeof got[0][0]) != 0;
        trials++;
    }
    pz_eig_simd(had);
    if (differ)
        fprintf(stderr, "  %d of %d spectra differ between the copies\n", differ, trials);
    CU_ASSERT_EQUAL(differ, 0);
}

/* gain_limit's root search (root_next: regula falsi on the worst pole once
 * the bracket is within a factor 2) against plain bisection to 1e-10, on
 * seeded random modal systems with one to three loops, lag and delay: the
 * limit it returns brackets a change of stability to 1e-6, and where the
 * loop's stability changes once over the gains searched (200 sampled) it is
 * bisection's limit to 1e-6. */
static void test_gain_limit_against_bisection(void)
{
    int compared = 0, single = 0;
    for (unsigned trial = 0; trial < 300; trial++) {
        unsigned seed = 9000 + trial;
        const int n = 3 + (int)(urand(&seed) * 8), nl = 1 + (int)(urand(&seed) * 3);
        double w[12], zeta[12], b[12 * 3], cc[3 * 12], D[9];
        pz_ctrl ctrl[3];
        const pz_ctrl *cp[3];
        for (int k = 0; k < n; k++) {
            w[k] = 2 * M_PI * 10 * pow(300.0, (k + urand(&seed)) / n);
            zeta[k] = 1e-4 + 1e-2 * urand(&seed);
        }
        for (int j = 0; j < nl; j++) {
            for (int k = 0; k < n; k++) {
                /* Collocated-like pairs: c_k of the sign of b_k mostly. */
                b[k + j * n] = (2 * urand(&seed) - 1) * w[k];
                cc[j + k * nl] = b[k + j * n] * (0.5 + urand(&seed)) * (urand(&seed) < 0.9 ? 1 : -1);
            }
            for (int i = 0; i < nl; i++)
                D[i + j * nl] = i == j ? 1e-3 * urand(&seed) : 0;
            ctrl[j] = (pz_ctrl){.mode = 1, .fc = w[j] / (2 * M_PI) * (0.9 + 0.3 * urand(&seed)),
                                .g = 1e-3, .zeta = 0.1 + 0.5 * urand(&seed), .polarity = 1,
                                .amp = {1, urand(&seed) < 0.5 ? 20 * w[n - 1] / (2 * M_PI) : 0, 1,
                                        100, urand(&seed) < 0.3 ? 0.2 / w[n - 1] : 0}};
            cp[j] = &ctrl[j];
        }
        pz_ctx c = {0};
        c.nl = nl;
        c.ctrl = cp;
        c.w = w;
        c.zeta = zeta;
        c.b = b;
        c.c = cc;
        c.D = D;
        c.modal = (pz_modal){n, nl, w, zeta, b, cc, D, cp, NULL};
        if (dyn_stable(&c) != 1)
            continue;
        double gs, gmax;
        CU_ASSERT_EQUAL_FATAL(gain_limit(&c, 0, &gs, &gmax), HDA_OK);
        CU_ASSERT_EQUAL(ctrl[0].g, 1e-3); /* left as it was */
        if (!isfinite(gmax) || !(gmax > 0) || (isfinite(gs) && gmax >= gs))
            continue;
        compared++;
        ctrl[0].g = gmax * (1 - 2e-6);
        const int below = dyn_stable(&c);
        ctrl[0].g = gmax * (1 + 2e-6);
        const int above = dyn_stable(&c);
        if (below != 1 || above != 0)
            fprintf(stderr, "  gain_limit trial %u (seed %u): limit %.9g does not bracket a "
                    "change (%d below, %d above)\n", trial, 9000 + trial, gmax, below, above);
        CU_ASSERT(below == 1 && above == 0);
        /* One change of stability over [g0, top]?  Then bisection must agree. */
        const double top = isfinite(gs) ? gs : gain_search_top(1e-3);
        int changes = 0, prev = 1;
        for (int q = 1; q <= 200; q++) {
            ctrl[0].g = 1e-3 * pow(top / 1e-3, q / 200.0) * (q == 200 ? 1 - 1e-9 : 1);
            const int st = dyn_stable(&c);
            changes += st != prev;
            prev = st;
        }
        if (changes == 1) {
            double lo = 1e-3, hi = top;
            while (hi - lo > 1e-10 * hi) {
                ctrl[0].g = sqrt(lo * hi);
                if (dyn_stable(&c))
                    lo = ctrl[0].g;
                else
                    hi = ctrl[0].g;
            }
            single++;
            if (!(fabs(gmax - lo) <= 1e-6 * lo))
                fprintf(stderr, "  gain_limit trial %u (seed %u): %.9g, bisection %.9g\n", trial,
                        9000 + trial, gmax, lo);
            CU_ASSERT(fabs(gmax - lo) <= 1e-6 * lo);
        }
        ctrl[0].g = 1e-3;
    }
    fprintf(stderr, "  gain_limit: %d limits bracketed, %d against bisection\n", compared, single);
    CU_ASSERT(single >= 40);
}

/* ---- The layer element -------------------------------------------------- */

static void test_layer_element(void)
{
    const pz_layer ly = {1.25e-3, 0.2e-3, 0.03, 1.0, 7800};
    const double l = 0.0123;
    double K[36], M[36];
    pz_layer_matrices(&ly, l, K, M);
    double kmax = 0, mmax = 0;
    for (int i = 0; i < 36; i++) {
        kmax = fmax(kmax, fabs(K[i]));
        mmax = fmax(mmax, fabs(M[i]));
    }
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 6; j++) {
            CU_ASSERT(fabs(K[i * 6 + j] - K[j * 6 + i]) <= 1e-14 * kmax);
            CU_ASSERT(fabs(M[i * 6 + j] - M[j * 6 + i]) <= 1e-14 * mmax);
        }
    /* Rigid motions strain nothing: translation, rotation (the layer moves
     * by -z theta), axial slide. */
    const double rigid[3][6] = {{1, 0, 1, 0, 0, 0}, {0, 1, l, 1, 0, 0}, {0, 0, 0, 0, 1, 1}};
    for (int r = 0; r < 3; r++)
        for (int i = 0; i < 6; i++) {
            double s = 0, scale = 0;
            for (int j = 0; j < 6; j++) {
                s += K[i * 6 + j] * rigid[r][j];
                scale += fabs(K[i * 6 + j]);
            }
            CU_ASSERT(fabs(s) <= 1e-12 * scale);
        }
    /* Closed forms: the bending block is (I0 + A z^2) times the Hermite
     * stiffness, the axial block A / l, the coupling -z A (N_b'^T N_w'')
     * with the integral of N_w'' = (0, -1, 0, 1). */
    const double A = ly.b * ly.t, I0 = ly.b * ly.t * ly.t * ly.t / 12, z = ly.z;
    const double EI = I0 + A * z * z;
    UNIT_REL(K[0 * 6 + 0], 12 * EI / (l * l * l), 1e-12);
    UNIT_REL(K[1 * 6 + 1], 4 * EI / l, 1e-12);
    UNIT_REL(K[1 * 6 + 3], 2 * EI / l, 1e-12);
    UNIT_REL(K[4 * 6 + 4], A / l, 1e-12);
    UNIT_REL(K[1 * 6 + 4], -z * A / l, 1e-12);
    UNIT_REL(K[3 * 6 + 4], z * A / l, 1e-12);
    UNIT_REL(K[3 * 6 + 5], -z * A / l, 1e-12);
    CU_ASSERT(fabs(K[0 * 6 + 4]) < 1e-12 * kmax);
    /* Mass: a unit translation carries rho A l, in w and in u. */
    double mw = 0, mu = 0;
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 6; j++) {
            mw += rigid[0][i] * M[i * 6 + j] * rigid[0][j];
            mu += rigid[2][i] * M[i * 6 + j] * rigid[2][j];
        }
    UNIT_REL(mw, ly.rho * A * l, 1e-12);
    UNIT_REL(mu, ly.rho * A * l, 1e-12);
}

static void test_stack(void)
{
    pz_transducer tr = {0};
    tr.width = 0.035;
    tr.c_width = 0.030;
    tr.c_thickness = 0.2e-3;
    tr.s11 = 16.1e-12;
    tr.density = 7800;
    tr.cover_thickness = 0.15e-3;
    tr.cover_modulus = 2.5e9;
    tr.cover_density = 1420;
    pz_stack top, bot;
    pz_stack_build(&tr, 1, 2e-3, 0.05e-3, &top);
    pz_stack_build(&tr, -1, 2e-3, 0.05e-3, &bot);
    CU_ASSERT_EQUAL(top.n, 3);
    CU_ASSERT_EQUAL(top.ceramic, 1);
    /* z_p = h_b/2 + h_g + h_cover + h_p/2 (THEORY §4, with the cover). */
    UNIT_REL(top.layer[1].z, 1e-3 + 0.05e-3 + 0.15e-3 + 0.1e-3, 1e-14);
    UNIT_REL(top.layer[0].z, 1e-3 + 0.05e-3 + 0.075e-3, 1e-14);
    UNIT_REL(top.layer[2].z, 1e-3 + 0.05e-3 + 0.35e-3 + 0.075e-3, 1e-14);
    for (int k = 0; k < 3; k++)
        UNIT_REL(bot.layer[k].z, -top.layer[k].z, 1e-14);
    UNIT_REL(top.layer[1].E, 1 / 16.1e-12, 1e-14);
    tr.cover_thickness = 0;
    pz_stack_build(&tr, 1, 2e-3, 0, &top);
    CU_ASSERT_EQUAL(top.n, 1);
    UNIT_REL(top.layer[0].z, 1e-3 + 0.1e-3, 1e-14);
}

/* ---- Sensor and actuator vectors ---------------------------------------- */

static void test_sensor_uniform_curvature(void)
{
    hda_config *cfg;
    char *y = ad_yaml(table8_mode1, amp_2k, NULL);
    int rc;
    hda_model *m = model_of(y, &cfg, &rc);
    CU_ASSERT_EQUAL_FATAL(rc, HDA_OK);
    /* w = k x^2 / 2, theta = k x, u_b = 0: a uniform curvature k. */
    const double k = 0.1;
    double *u = calloc((size_t)m->ndof, sizeof *u);
    for (int i = 0; i <= m->ne; i++) {
        const int dw = m->dof[i * HDA_NSLOT + HDA_SLOT_W], dt = m->dof[i * HDA_NSLOT + HDA_SLOT_THETA];
        if (dw >= 0)
            u[dw] = 0.5 * k * m->x[i] * m->x[i];
        if (dt >= 0)
            u[dt] = k * m->x[i];
    }
    const pz_patch *p = m->patch[0].state;
    double vs = 0, va = 0;
    for (int i = 0; i < m->ndof; i++) {
        vs += m->loop[0].C[i] * u[i];
        va += p->C_act[i] * u[i];
    }
    /* By hand: the bottom ceramic's mid-plane is z = -(1 + 0.15 + 0.1) mm and
     * stretches by -z k l; V = (d31 / s11) (b_p / C_p) (-z k l)
     * = (-180/16.1) (0.03 / 90e-9) (1.25e-3 * 0.1 * 0.05736) = -26.72 V. */
    const double l = 0.2 * 0.2868;
    const double want = (-180e-12 / 16.1e-12) * (0.030 / 90e-9) * (1.25e-3 * k * l);
    UNIT_REL(vs, want, 1e-9);
    UNIT_REL(vs, -26.72, 1e-3);
    /* The actuator face stretches the other way. */
    UNIT_REL(va, -want, 1e-9);
    /* And a voltage on the actuator loads the patch ends with the moment
     * E_p d31 b_p z_a V and no net axial force. */
    double mom = 0, ax = 0;
    const double *B = m->loop[0].B;
    for (int i = 0; i <= m->ne; i++) {
        const int dt = m->dof[i * HDA_NSLOT + HDA_SLOT_THETA];
        const int du = m->dof[i * HDA_NSLOT + HDA_SLOT(HDA_F_UB)];
        if (dt >= 0)
            mom += fabs(B[dt]);
        if (du >= 0)
            ax += B[du];
    }
    UNIT_REL(0.5 * mom, (180e-12 / 16.1e-12) * 0.030 * 1.25e-3, 1e-9);
    CU_ASSERT(fabs(ax) < 1e-12);
    free(u);
    free(y);
    done(m, cfg);
}

/* ---- Polarity ----------------------------------------------------------- */

static void test_polarity(void)
{
    hda_config *c1, *c2;
    char *y1 = ad_yaml(table8_mode1, amp_2k, NULL);
    char *y2 = paper_yaml("patches:\n"
                          "  - method: piezo-ad\n"
                          "    span: [0.06, 0.26]\n"
                          "    transducer: P-876.A12\n"
                          "    actuator: bottom\n"
                          "    sensor: top\n"
                          "    controller: {law: ppf, mode: 1, cutoff: 23.8 Hz, gain: 4, damping: 0.3}\n"
                          "    amplifier: {gain: 1, bandwidth: 2 kHz, order: 1, v_max: 100 V}\n");
    hda_model *m1 = checked(y1, &c1), *m2 = checked(y2, &c2);
    const pz_patch *p1 = m1->patch[0].state, *p2 = m2->patch[0].state;
    /* Opposite faces: b_r c_r < 0 for bending, so the wiring inverts. */
    CU_ASSERT_EQUAL(p1->ctrl.polarity, -1);
    CU_ASSERT_EQUAL(p2->ctrl.polarity, -1);
    CU_ASSERT(p1->res.b_r * p1->res.c_r < 0);
    /* The mirrored pair is the same closed loop. */
    const double f[] = {5, 18, 21.5, 22.2, 23, 60, 125, 340};
    for (int k = 0; k < 8; k++) {
        double complex a = tip(m1, 1, f[k]), b = tip(m2, 1, f[k]);
        CU_ASSERT(cabs(a - b) <= 1e-9 * cabs(a));
    }
    /* Reversing the sensor's wiring (C -> -C) flips the chosen polarity and
     * leaves the closed loop as it was. */
    double complex before[8];
    for (int k = 0; k < 8; k++)
        before[k] = tip(m1, 1, f[k]);
    for (int i = 0; i < m1->ndof; i++)
        m1->loop[0].C[i] = -m1->loop[0].C[i];
    ((pz_patch *)m1->patch[0].state)->prepared = NULL;
    CU_ASSERT_EQUAL(piezo->patch_check(m1->patch[0].method_state, &m1->patch[0], m1), HDA_OK);
    CU_ASSERT_EQUAL(p1->ctrl.polarity, 1);
    for (int k = 0; k < 8; k++)
        CU_ASSERT(cabs(tip(m1, 1, f[k]) - before[k]) <= 1e-9 * cabs(before[k]));
    /* With the wrong polarity the filter's phase lag turns into negative
     * damping: the loop is unstable. */
    pz_ctx *c;
    CU_ASSERT_EQUAL_FATAL(pz_ctx_new(m1, piezo, &c), HDA_OK);
    CU_ASSERT_EQUAL(pz_ss_stable(&c->modal, NULL), 1);
    ((pz_patch *)m1->patch[0].state)->ctrl.polarity = -1;
    CU_ASSERT_EQUAL(pz_ss_stable(&c->modal, NULL), 0);
    pz_ctx_free(c);
    free(y1);
    free(y2);
    done(m1, c1);
    done(m2, c2);
}

/* The open-loop sums' table (rom.c) changes no bit: every output of
 * pz_rom_eval (open and closed loop, sensor signals, voltages, and the
 * receptance alone, the one-loop path) at seeded random frequencies equals
 * that of a reduced model whose table is emptied before each call, on
 * first and repeated evaluation, with a controller changed in between, and
 * once the table is full (more frequencies than OPEN_CAP); one loop and
 * two. */
static void test_rom_open_cache(void)
{
    static const char *const patches[2] = {
        "patches:\n"
        "  - method: piezo-ad\n"
        "    span: [0.06, 0.26]\n"
        "    transducer: P-876.A12\n"
        "    controller: {law: ppf, mode: 1, cutoff: 23.8 Hz, gain: 4, damping: 0.3}\n",
        "patches:\n"
        "  - method: piezo-ad\n"
        "    span: [0.06, 0.26]\n"
        "    transducer: P-876.A12\n"
        "    controller: {law: ppf, mode: 1, cutoff: 23.8 Hz, gain: 4, damping: 0.3}\n"
        "  - method: piezo-ad\n"
        "    span: [0.5, 0.75]\n"
        "    transducer: P-876.A12\n"
        "    controller: {law: ppf, mode: 2, cutoff: 133.1 Hz, gain: 2, damping: 0.25}\n"
        "    amplifier: {bandwidth: 2 kHz, delay: 50 us}\n"};
    enum { NF = OPEN_CAP + 600 };
    double *f = malloc(NF * sizeof *f);
    for (int q = 0; q < 2; q++) {
        hda_config *cfg;
        char *y = paper_yaml(patches[q]);
        hda_model *m = checked(y, &cfg);
        pz_ctx *a, *b;
        CU_ASSERT_EQUAL_FATAL(pz_ctx_new(m, piezo, &a), HDA_OK);
        CU_ASSERT_EQUAL_FATAL(pz_ctx_new(m, piezo, &b), HDA_OK);
        CU_ASSERT_EQUAL_FATAL(a->rom->nl, q + 1);
        unsigned seed = 4242 + q;
        for (int k = 0; k < NF; k++)
            f[k] = pow(10.0, 3 * urand(&seed));
        int differ = 0, cached = 0;
        pz_patch *p0 = m->patch[0].state;
        for (int pass = 0; pass < 3; pass++) {
            /* Pass 1 changes a gain: the table holds open-loop sums only. */
            p0->ctrl.g = pass == 1 ? 2.5 : 4;
            for (int k = 0; k < NF; k++) {
                double complex w1, w2, y1[2], y2[2], v1[2], v2[2];
                const int closed = k % 2, alone = k % 3 == 0;
                if (b->rom->open_f)
                    for (int e = 0; e < OPEN_CAP; e++)
                        b->rom->open_f[e] = -1;
                CU_ASSERT_EQUAL(pz_rom_eval(a->rom, f[k], closed, &w1, alone ? NULL : y1,
                                            alone ? NULL : v1), HDA_OK);
                CU_ASSERT_EQUAL(pz_rom_eval(b->rom, f[k], closed, &w2, y2, v2), HDA_OK);
                differ += memcmp(&w1, &w2, sizeof w1) != 0;
                if (!alone)
                    differ += memcmp(y1, y2, (size_t)(q + 1) * sizeof *y1) != 0 ||
                              memcmp(v1, v2, (size_t)(q + 1) * sizeof *v1) != 0;
            }
        }
        for (int e = 0; e < OPEN_CAP; e++)
            cached += a->rom->open_f[e] >= 0;
        if (differ || cached < OPEN_CAP / 2)
            fprintf(stderr, "  open-loop table, %d loop(s): %d evaluations differ, %d of %d "
                    "entries used (seed %u)\n", q + 1, differ, cached, OPEN_CAP, 4242 + q);
        CU_ASSERT_EQUAL(differ, 0);
        CU_ASSERT(cached >= OPEN_CAP / 2);
        pz_ctx_free(a);
        pz_ctx_free(b);
        free(y);
        done(m, cfg);
    }
    free(f);
}

/* ---- Woodbury against a dense solve ------------------------------------- */

static void test_woodbury_dense(void)
{
    hda_config *cfg;
    /* Two loops (one with a delay) on an 8-element beam, small enough for a
     * dense solve. */
    char *y = paper_yaml("patches:\n"
                   "  - method: piezo-ad\n"
                   "    span: [0.125, 0.375]\n"
                   "    transducer: P-876.A12\n"
                   "    controller: {law: ppf, mode: 1, cutoff: 23.8 Hz, gain: 4, damping: 0.3}\n"
                   "    amplifier: {bandwidth: 2 kHz, delay: 50 us}\n"
                   "  - method: piezo-ad\n"
                   "    span: [0.5, 0.75]\n"
                   "    transducer: PIC255-plate\n"
                   "    actuator: bottom\n"
                   "    controller: {law: ppf, mode: 2, cutoff: 133.1 Hz, gain: 2, damping: 0.25}\n");
    memcpy(strstr(y, "elements: 120"), "elements:   8", 13);
    memcpy(strstr(y, "modes: 4"), "modes: 2", 8);
    hda_model *m = checked(y, &cfg);
    CU_ASSERT_EQUAL(m->ne, 8);
    CU_ASSERT_EQUAL(m->nloop, 2);
    const int n = m->ndof, kd = m->kd;
    double *F = calloc((size_t)n, sizeof *F), *r = calloc((size_t)n, sizeof *r);
    hda_model_point_force(m, 0.3 * m->beam.length, F);
    hda_model_point_output(m, m->beam.length, r);
    double complex *Z = malloc((size_t)(kd + 1) * n * sizeof *Z);
    double complex *D = malloc((size_t)n * n * sizeof *D), *x = malloc((size_t)n * sizeof *x);
    double complex *u = malloc((size_t)n * sizeof *u);
    hda_frf_ws *ws;
    CU_ASSERT_EQUAL_FATAL(hda_frf_ws_new(m, &ws), HDA_OK);
    const double freqs[] = {3.3, 21.7, 24.1, 118.4, 133.3, 512.0};
    double worst = 0;
    for (int q = 0; q < 6; q++) {
        const double f = freqs[q], w = 2 * M_PI * f;
        /* Dense (K* - w^2 M - sum g_i B_i C_i^T) from the band and loops. */
        CU_ASSERT_EQUAL(hda_model_stiffness_complex(m, f, Z), HDA_OK);
        memset(D, 0, (size_t)n * n * sizeof *D);
        for (int j = 0; j < n; j++)
            for (int i = j - kd > 0 ? j - kd : 0; i <= j; i++) {
                const size_t at = (size_t)kd + i - j + (size_t)j * (kd + 1);
                const double complex a = Z[at] - w * w * m->M.ab[at];
                D[i + (size_t)j * n] = a;
                D[j + (size_t)i * n] = a;
            }
        for (int l = 0; l < m->nloop; l++) {
            double complex g;
            CU_ASSERT_EQUAL(m->loop[l].gain(m->loop[l].data, w, &g), HDA_OK);
            for (int j = 0; j < n; j++)
                for (int i = 0; i < n; i++)
                    D[i + (size_t)j * n] -= g * m->loop[l].B[i] * m->loop[l].C[j];
        }
        for (int i = 0; i < n; i++)
            x[i] = F[i];
        CU_ASSERT_EQUAL_FATAL(pz_zsolve(n, D, x), 0);
        for (int i = 0; i < n; i++)
            u[i] = F[i];
        CU_ASSERT_EQUAL(hda_frf_solve(ws, f, 1, u, u), HDA_OK);
        double num = 0, den = 0;
        for (int i = 0; i < n; i++) {
            num = fmax(num, cabs(u[i] - x[i]));
            den = fmax(den, cabs(x[i]));
        }
        worst = fmax(worst, num / den);
    }
    if (!(worst <= 1e-10) || getenv("PZ_VERBOSE"))
        fprintf(stderr, "  Woodbury against dense: %.3g\n", worst);
    CU_ASSERT(worst <= 1e-10);
    hda_frf_ws_free(ws);
    free(F);
    free(r);
    free(Z);
    free(D);
    free(x);
    free(u);
    free(y);
    done(m, cfg);
}

/* ---- The paper cantilever ------------------------------------------------ */

static void test_paper_cantilever(void)
{
    hda_config *cfg;
    char *y = ad_yaml(table8_mode1, amp_2k, NULL);
    hda_model *m = checked(y, &cfg);
    const pz_patch *p = m->patch[0].state;
    const pz_result *r = &p->res;
    CU_ASSERT(r->valid);
    CU_ASSERT(r->has_eta);
    /* Table 4's 0.12 for the paper's settings; the issue's range. */
    CU_ASSERT(r->eta > 0.05 && r->eta < 0.2);
    /* Table 6: a = 1.7 mm at +-100 V, within a factor of two. */
    CU_ASSERT(r->a_max > 1.7e-3 / 2 && r->a_max < 1.7e-3 * 2);
    /* The paper's g = 4 is stable with a margin: the static limit is
     * 1 / (s C K^-1 B), computed here from a separate static solve. */
    CU_ASSERT(r->margin > 2);
    UNIT_REL(r->gain_static_max, direct_static_limit(m), 1e-6);
    /* Voltages per mm of tip amplitude (Table 10's model: 9.2 V). */
    CU_ASSERT(r->v_sensor_mm > 9.2 / 2 && r->v_sensor_mm < 9.2 * 2);
    UNIT_REL(r->v_actuator_mm, r->v_sensor_mm, 1e-3);
    /* The closed loop damps: the peak drops by more than 20 times (the open
     * loop has the transducer's own loss factors only). */
    CU_ASSERT(cabs(tip(m, 1, r->f_peak)) < 5e-2 * cabs(tip(m, 0, r->f_open)));
    free(y);
    done(m, cfg);
}

/* The reduced model the tuning uses against the full solve. */
static void test_reduced_model(void)
{
    hda_config *cfg;
    char *y = ad_yaml(table8_mode1, amp_2k, NULL);
    hda_model *m = checked(y, &cfg);
    pz_ctx *c;
    CU_ASSERT_EQUAL_FATAL(pz_ctx_new(m, piezo, &c), HDA_OK);
    enum { NF = 200 };
    double f[NF];
    double complex H[NF];
    for (int k = 0; k < NF; k++)
        f[k] = pow(1000.0, (double)k / (NF - 1));
    CU_ASSERT_EQUAL(hda_frf_point(m, 1, c->x_in, c->x_out, NF, f, H), HDA_OK);
    double worst = 0, hmax = 0;
    for (int k = 0; k < NF; k++) {
        double complex w;
        CU_ASSERT_EQUAL(pz_rom_eval(c->rom, f[k], 1, &w, NULL, NULL), HDA_OK);
        worst = fmax(worst, cabs(w - H[k]) / cabs(H[k]));
        hmax = fmax(hmax, cabs(H[k]));
    }
    /* Real modes cannot carry the non-proportional damping of the lossy
     * ceramic and covers exactly: about 1 % near anti-resonances. */
    if (!(worst < 1.5e-2) || getenv("PZ_VERBOSE"))
        fprintf(stderr, "  reduced model against full: %.3g\n", worst);
    CU_ASSERT(worst < 1.5e-2);
    /* Its half-power loss factor is the full model's. */
    hda_half_power hp;
    double lo, hi;
    neighbourhood(c, 1, &lo, &hi);
    CU_ASSERT_EQUAL(pz_rom_half_power(c->rom, 1, lo, hi, &hp), HDA_OK);
    UNIT_REL(hp.eta, ((const pz_patch *)m->patch[0].state)->res.eta, 1e-3);
    /* Also for the sharp open-loop peak (structural damping only), where the
     * largest grid value lies below the half-power level. */
    hda_half_power full;
    CU_ASSERT_EQUAL(hda_loss_half_power(m, 0, c->x_in, c->x_out, lo, hi, &full), HDA_OK);
    CU_ASSERT_EQUAL(pz_rom_half_power(c->rom, 0, lo, hi, &hp), HDA_OK);
    CU_ASSERT(full.eta < 5e-3);
    UNIT_REL(hp.eta, full.eta, 1e-3);
    UNIT_REL(hp.f_peak, full.f_peak, 1e-5);
    pz_ctx_free(c);
    free(y);
    done(m, cfg);
}

/* ---- Tuning, saturation, instability ------------------------------------- */

static void test_tuning(void)
{
    hda_config *c0, *c1;
    char *y0 = ad_yaml(table8_mode1, amp_2k, NULL);
    char *y1 = ad_yaml("{law: ppf, mode: 1, tune: true}", amp_2k, NULL);
    hda_model *m0 = checked(y0, &c0), *m1 = checked(y1, &c1);
    const pz_patch *p0 = m0->patch[0].state, *p1 = m1->patch[0].state;
    const pz_result *r = &p1->res;
    CU_ASSERT(r->tuned && r->tune_ok);
    /* Within its bound, stable with the margin tuning keeps, and at least as
     * good as the paper's hand-tuned settings. */
    CU_ASSERT(r->tune_shift <= PZ_SHIFT_BOUND * (1 + 1e-9));
    CU_ASSERT(r->margin >= PZ_TUNE_MARGIN);
    CU_ASSERT(r->eta >= p0->res.eta);
    /* The cut-off near the mode, the damping factor in PPF's usual range. */
    CU_ASSERT(p1->ctrl.fc > 0.9 * r->f_open && p1->ctrl.fc < 1.4 * r->f_open);
    CU_ASSERT(p1->ctrl.zeta > 0.05 && p1->ctrl.zeta < 1.5);
    /* The full model agrees with the reduced one the tuning used. */
    UNIT_REL(r->eta, r->tune_eta, 5e-3);
    /* A tighter bound gives less damping. */
    hda_config *c2;
    char *y2 = ad_yaml("{law: ppf, mode: 1, tune: true, max_shift: 0.005}", amp_2k, NULL);
    hda_model *m2 = checked(y2, &c2);
    const pz_result *r2 = &((const pz_patch *)m2->patch[0].state)->res;
    CU_ASSERT(r2->tune_shift <= 0.005 * (1 + 1e-9));
    CU_ASSERT(r2->eta < r->eta);
    free(y0);
    free(y1);
    free(y2);
    done(m0, c0);
    done(m1, c1);
    done(m2, c2);
}

/* Two controllers tuned from the highest target down, on a transducer with
 * the ceramic's mechanical loss (PIC255 Q_m 80) so that both loops can work
 * with a 2 kHz amplifier. */
static void test_retune_two(void)
{
    hda_config *cfg;
    char *y = paper_yaml(
        "transducers:\n"
        "  lossy:\n"
        "    source: P-876.A12 with the ceramic's 1/Q_m = 0.0125 and a polymer loss of 0.02\n"
        "    length: 61 mm\n"
        "    width: 35 mm\n"
        "    thickness: 0.5 mm\n"
        "    ceramic: {length: 50 mm, width: 30 mm, thickness: 0.2 mm, d31: -180 pC/N,\n"
        "              s11: 16.1e-12 m^2/N, density: 7800 kg/m^3, loss_factor: 0.0125}\n"
        "    cover: {thickness: 0.15 mm, youngs_modulus: 2.5 GPa, density: 1420 kg/m^3,\n"
        "            loss_factor: 0.02}\n"
        "    capacitance: 90 nF\n"
        "    v_max: 100 V\n"
        "patches:\n"
        "  - method: piezo-ad\n"
        "    span: [0.06, 0.26]\n"
        "    transducer: lossy\n"
        "    controller: {law: ppf, mode: 1, tune: true}\n"
        "    amplifier: {bandwidth: 2 kHz}\n"
        "  - method: piezo-ad\n"
        "    span: [0.38, 0.58]\n"
        "    transducer: lossy\n"
        "    controller: {law: ppf, mode: 2, tune: true}\n"
        "    amplifier: {bandwidth: 2 kHz}\n");
    hda_model *m = checked(y, &cfg);
    for (int k = 0; k < 2; k++) {
        const pz_result *r = &((const pz_patch *)m->patch[k].state)->res;
        CU_ASSERT(r->tuned && r->tune_ok);
        CU_ASSERT(r->has_eta && r->eta > 0.05);
        CU_ASSERT(!r->others_unstable && r->margin > 1);
    }
    /* Table 6's second mode: 0.28 mm at +-100 V, within a factor of two. */
    const pz_result *r2 = &((const pz_patch *)m->patch[1].state)->res;
    CU_ASSERT(r2->a_max > 0.28e-3 / 2 && r2->a_max < 0.28e-3 * 2);
    free(y);
    done(m, cfg);
}

static void test_saturation(void)
{
    hda_config *c0, *c1;
    char *y0 = ad_yaml(table8_mode1, amp_2k, NULL);
    char *y1 = ad_yaml(table8_mode1, amp_2k,
                       "design:\n  targets: [1]\n  amplitude: {1: 5 mm}\n");
    hda_model *m0 = checked(y0, &c0), *m1 = checked(y1, &c1);
    const pz_patch *p0 = m0->patch[0].state, *p1 = m1->patch[0].state;
    CU_ASSERT(p0->res.a_max < 5e-3);
    CU_ASSERT(p1->res.saturated);
    CU_ASSERT(p1->ctrl.g < p0->ctrl.g);
    UNIT_REL(p1->res.g_unsaturated, p0->ctrl.g, 1e-12);
    /* The lowered gain reaches the design amplitude (reduced model) and
     * damps less. */
    UNIT_REL(p1->res.a_max, 5e-3, 2e-2);
    CU_ASSERT(p1->res.eta < p0->res.eta);
    UNIT_REL(p1->res.eta_unsaturated, p0->res.eta, 1e-6);
    /* Below a_max nothing changes. */
    hda_config *c2;
    char *y2 = ad_yaml(table8_mode1, amp_2k, "design:\n  targets: [1]\n  amplitude: {1: 1 mm}\n");
    hda_model *m2 = checked(y2, &c2);
    const pz_patch *p2 = m2->patch[0].state;
    CU_ASSERT(!p2->res.saturated);
    CU_ASSERT_EQUAL(p2->ctrl.g, p0->ctrl.g);
    free(y0);
    free(y1);
    free(y2);
    done(m0, c0);
    done(m1, c1);
    done(m2, c2);
}

static void test_unstable(void)
{
    char *y = ad_yaml("{law: ppf, mode: 1, cutoff: 23.8 Hz, gain: 60, damping: 0.3}", amp_2k,
                      NULL);
    int rc = fails(y, "unstable", "gain margin");
    CU_ASSERT_EQUAL(rc, HDA_ENUMERIC);
    CU_ASSERT_EQUAL(hda_exit_status(rc), 3);
    free(y);
    /* Just below the static limit it is stable, just above it is not. */
    hda_config *cfg;
    y = ad_yaml(table8_mode1, amp_2k, NULL);
    hda_model *m = checked(y, &cfg);
    const double gs = ((const pz_patch *)m->patch[0].state)->res.gain_static_max;
    free(y);
    done(m, cfg);
    char ctrl[160];
    snprintf(ctrl, sizeof ctrl, "{law: ppf, mode: 1, cutoff: 23.8 Hz, gain: %.9g, damping: 0.3}",
             gs * 0.999);
    y = ad_yaml(ctrl, "{}", NULL);
    m = checked(y, &cfg);
    free(y);
    done(m, cfg);
    snprintf(ctrl, sizeof ctrl, "{law: ppf, mode: 1, cutoff: 23.8 Hz, gain: %.9g, damping: 0.3}",
             gs * 1.001);
    y = ad_yaml(ctrl, "{}", NULL);
    CU_ASSERT_EQUAL(fails(y, "unstable", NULL), HDA_ENUMERIC);
    free(y);
}

/* ---- Bad input ------------------------------------------------------------ */

static void bad(const char *controller, const char *amplifier, const char *more, const char *want,
                const char *where)
{
    char *y = ad_yaml(controller, amplifier, more);
    CU_ASSERT_EQUAL(fails(y, want, where), HDA_EINPUT);
    free(y);
}

static void test_bad_blocks(void)
{
    /* The controller line is line 23 of ad_yaml's text, amplifier 24. */
    bad("{law: lqr, mode: 1, cutoff: 23.8 Hz, gain: 4, damping: 0.3}", amp_2k, NULL,
        "unknown control law 'lqr'", "x.yaml:23:");
    bad("{law: ppf, cutoff: 23.8 Hz, gain: 4, damping: 0.3}", amp_2k, NULL, "mode", "x.yaml:23:");
    bad("{law: ppf, mode: 1, gain: 4, damping: 0.3}", amp_2k, NULL, "cutoff", "x.yaml:23:");
    bad("{law: ppf, mode: 1, cutoff: 23.8 Hz, gain: -4, damping: 0.3}", amp_2k, NULL, "gain",
        "x.yaml:23:");
    bad("{law: ppf, mode: 1, cutoff: 23.8 mm, gain: 4, damping: 0.3}", amp_2k, NULL, "cutoff",
        "x.yaml:23:");
    bad("{law: ppf, mode: 1, cutoff: 23.8 Hz, gain: 4, damping: 0.3, ki: 2}", amp_2k, NULL, "ki",
        "x.yaml:23:");
    bad("{law: ppf, mode: 1, tune: maybe}", amp_2k, NULL, "true or false", "x.yaml:23:");
    bad("{law: ppf, mode: 1, tune: true, max_shift: 2}", amp_2k, NULL, "max_shift", "x.yaml:23:");
    bad(table8_mode1, "{gain: 1, bandwidth: 2 kHz, order: 0}", NULL, "order", "x.yaml:24:");
    bad(table8_mode1, "{v_max: 100 Hz}", NULL, "v_max", "x.yaml:24:");
    bad(table8_mode1, "{gain: 1, slew: 3}", NULL, "slew", "x.yaml:24:");
    /* A mode the model does not have. */
    bad("{law: ppf, mode: 40, cutoff: 23.8 Hz, gain: 4, damping: 0.3}", amp_2k, NULL,
        "beyond the 32 modes", "x.yaml:23:");
    /* Patch-level keys. */
    char *y = paper_yaml("patches:\n"
                         "  - method: piezo-ad\n"
                         "    span: [0.06, 0.26]\n"
                         "    transducer: P-999\n"
                         "    controller: {law: ppf, mode: 1, tune: true}\n");
    CU_ASSERT_EQUAL(fails(y, "unknown transducer 'P-999'", "x.yaml:20:"), HDA_EINPUT);
    free(y);
    y = paper_yaml("patches:\n"
                   "  - method: piezo-ad\n"
                   "    span: [0.06, 0.26]\n"
                   "    transducer: P-876.A12\n"
                   "    actuator: top\n"
                   "    sensor: top\n"
                   "    controller: {law: ppf, mode: 1, tune: true}\n");
    CU_ASSERT_EQUAL(fails(y, "opposite", "x.yaml:22:"), HDA_EINPUT);
    free(y);
    y = paper_yaml("patches:\n"
                   "  - method: piezo-ad\n"
                   "    span: [0.06, 0.26]\n"
                   "    transducer: P-876.A12\n"
                   "    actuator: left\n"
                   "    controller: {law: ppf, mode: 1, tune: true}\n");
    CU_ASSERT_EQUAL(fails(y, "'top' or 'bottom'", "x.yaml:21:"), HDA_EINPUT);
    free(y);
    y = paper_yaml("patches:\n"
                   "  - method: piezo-ad\n"
                   "    span: [0.06, 0.26]\n"
                   "    transducer: P-876.A12\n");
    CU_ASSERT_EQUAL(fails(y, "needs a 'controller'", "x.yaml:18:"), HDA_EINPUT);
    free(y);
    y = paper_yaml("patches:\n"
                   "  - method: piezo-ad\n"
                   "    span: [0.06, 0.26]\n"
                   "    transducer: P-876.A12\n"
                   "    glue: -0.05 mm\n"
                   "    controller: {law: ppf, mode: 1, tune: true}\n");
    CU_ASSERT_EQUAL(fails(y, "glue", "x.yaml:21:"), HDA_EINPUT);
    free(y);
    /* Transducer entries: a missing d31, an unknown key, a stack that does
     * not add up, a zero capacitance. */
    static const char *const entries[][3] = {
        {"    ceramic: {length: 50 mm, width: 30 mm, thickness: 0.2 mm, s11: 16.1e-12 m^2/N, "
         "density: 7800 kg/m^3}\n    capacitance: 90 nF\n",
         "d31", "x.yaml:6:"},
        {"    ceramic: {length: 50 mm, width: 30 mm, thickness: 0.2 mm, d31: -180 pC/N, "
         "s11: 16.1e-12 m^2/N, density: 7800 kg/m^3, d33: 400 pC/N}\n    capacitance: 90 nF\n",
         "d33", "x.yaml:6:"},
        {"    ceramic: {length: 50 mm, width: 30 mm, thickness: 0.3 mm, d31: -180 pC/N, "
         "s11: 16.1e-12 m^2/N, density: 7800 kg/m^3}\n    capacitance: 90 nF\n",
         "does not match", "x.yaml:9:"},
        {"    ceramic: {length: 50 mm, width: 30 mm, thickness: 0.2 mm, d31: -180 pC/N, "
         "s11: 16.1e-12 m^2/N, density: 7800 kg/m^3}\n    capacitance: 0 nF\n",
         "capacitance", "x.yaml:7:"},
        {"    ceramic: {length: 50 mm, width: 30 mm, thickness: 0.2 mm, d31: -180 pC/m, "
         "s11: 16.1e-12 m^2/N, density: 7800 kg/m^3}\n    capacitance: 90 nF\n",
         "d31", "x.yaml:6:"},
    };
    for (size_t k = 0; k < sizeof entries / sizeof *entries; k++) {
        char buf[2048];
        snprintf(buf, sizeof buf,
                 "hda: 1\n"
                 "transducers:\n"
                 "  bad:\n"
                 "    source: a test entry\n"
                 "    length: 50 mm\n"
                 "%s"
                 "    width: 30 mm\n"
                 "    thickness: 0.2 mm\n"
                 "    v_max: 100 V\n"
                 "beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082,\n"
                 "       boundary: clamped-free}\n"
                 "mesh: {elements: 60}\n"
                 "patches:\n"
                 "  - method: piezo-ad\n"
                 "    span: [0.06, 0.26]\n"
                 "    transducer: bad\n"
                 "    controller: {law: ppf, mode: 1, tune: true}\n",
                 entries[k][0]);
        CU_ASSERT_EQUAL(fails(buf, entries[k][1], entries[k][2]), HDA_EINPUT);
    }
}

/* ---- Report and layout ---------------------------------------------------- */

static void test_report(void)
{
    hda_config *cfg;
    char *y = ad_yaml("{law: ppf, mode: 1, tune: true}", amp_2k,
                      "design:\n  targets: [1]\n  amplitude: {1: 3 mm}\n");
    hda_model *m = checked(y, &cfg);
    hda_patch *pt = &m->patch[0];
    for (int json = 0; json < 2; json++) {
        char *buf = NULL;
        size_t len = 0;
        FILE *f = open_memstream(&buf, &len);
        CU_ASSERT_EQUAL(piezo->patch_report(pt->method_state, pt, m, f, json), HDA_OK);
        fclose(f);
        CU_ASSERT(!strstr(buf, "nan") && !strstr(buf, "inf"));
        if (json) {
            CU_ASSERT(strstr(buf, "\"gain_margin\": ") != NULL);
            CU_ASSERT(strstr(buf, "\"loss_factor_half_power\": ") != NULL);
            CU_ASSERT(strstr(buf, "\"a_max_m\": ") != NULL);
            CU_ASSERT(strstr(buf, "\"sensor_v_per_m\": ") != NULL);
            CU_ASSERT(strstr(buf, "\"saturated\": true") != NULL);
            CU_ASSERT(buf[0] == '"' && buf[len - 1] != '}');
        } else {
            CU_ASSERT(strstr(buf, "gain margin") != NULL);
            CU_ASSERT(strstr(buf, "by half-power") != NULL);
            CU_ASSERT(strstr(buf, "a_max") != NULL);
            CU_ASSERT(strstr(buf, "(tuned)") != NULL);
            CU_ASSERT(strstr(buf, "gain lowered") != NULL);
        }
        free(buf);
    }
    /* The layout a design writes reproduces the settings in use. */
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    CU_ASSERT_EQUAL(piezo->patch_write(pt->method_state, pt->state, f, 4), HDA_OK);
    fclose(f);
    char *y2 = paper_yaml("patches:\n"
                          "  - method: piezo-ad\n"
                          "    span: [0.06, 0.26]\n");
    size_t n2 = strlen(y2) + len + 1;
    y2 = realloc(y2, n2);
    strcat(y2, buf);
    hda_config *cfg2;
    hda_model *m2 = checked(y2, &cfg2);
    const pz_patch *a = pt->state, *b = m2->patch[0].state;
    UNIT_REL(b->ctrl.fc, a->ctrl.fc, 1e-8);
    UNIT_REL(b->ctrl.g, a->ctrl.g, 1e-8);
    UNIT_REL(b->ctrl.zeta, a->ctrl.zeta, 1e-8);
    UNIT_REL(b->res.eta, a->res.eta, 1e-6);
    free(buf);
    free(y2);
    free(y);
    done(m2, cfg2);
    done(m, cfg);
}

/* ---- Round trip, a_max, the verdict ---------------------------------------- */

/* The layout text of patch 0 of m: its span at full precision, then what
 * patch_write writes; the caller frees it. */
static char *written_patch(const hda_model *m)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    const hda_patch *pt = &m->patch[0];
    fprintf(f, "patches:\n  - method: piezo-ad\n    span: [%.17g, %.17g]\n", pt->span[0],
            pt->span[1]);
    CU_ASSERT_EQUAL(piezo->patch_write(pt->method_state, pt->state, f, 4), HDA_OK);
    fclose(f);
    return buf;
}

/* Issue 9: design reported mode 2's a_max as 0.262 mm and verify, on the
 * written layout, 0.3 mm.  Tuned (with and without a saturation cut, on a
 * cantilever and a free bar), written and read back, the loop must be the
 * same doubles, and a_max, gain margin and loss factor the same to 1e-12;
 * the gain read back is not cut again. */
static void test_round_trip(void)
{
    static const char *const heads[][2] = {
        {"hda: 1\nbeam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082, "
         "boundary: clamped-free}\nmesh: {elements: 120}\nanalysis: {modes: 4, force_at: 0.02, "
         "response_at: 1.0, band: [1 Hz, 1000 Hz]}\n"
         "design: {targets: [2], amplitude: {2: 0.3 mm}}\n",
         "span: [0.38, 0.58], transducer: P-876.A12, controller: {law: ppf, mode: 2, tune: true}, "
         "amplifier: {bandwidth: 2 kHz}"},
        {"hda: 1\nbeam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082, "
         "boundary: clamped-free}\nmesh: {elements: 120}\nanalysis: {modes: 4, force_at: 0.02, "
         "response_at: 1.0, band: [1 Hz, 1000 Hz]}\n",
         "span: [0.06, 0.26], transducer: P-876.A12, glue: 0.0123 mm, "
         "controller: {law: ppf, mode: 1, tune: true, max_shift: 0.03}, "
         "amplifier: {bandwidth: 1.7 kHz, order: 2, v_max: 87.5 V, delay: 13 us}"},
        {"hda: 1\nbeam: {length: 207.9 mm, width: 40 mm, thickness: 2 mm, material: Al-6082, "
         "boundary: free-free}\nmesh: {elements: 60}\nanalysis: {modes: 4, force_at: 0.02, "
         "response_at: 0.9, band: [1 Hz, 1000 Hz]}\n"
         "design: {targets: [1], amplitude: {1: 0.3 mm}}\n",
         "span: [0.2805, 0.5121], transducer: PIC255-plate, "
         "controller: {law: ppf, mode: 1, tune: true}"},
    };
    for (size_t k = 0; k < sizeof heads / sizeof *heads; k++) {
        char y[2048];
        snprintf(y, sizeof y, "%spatches:\n  - {method: piezo-ad, %s}\n", heads[k][0], heads[k][1]);
        hda_config *c1, *c2;
        hda_model *m1 = checked(y, &c1);
        const pz_patch *a = m1->patch[0].state;
        char *w = written_patch(m1);
        char *y2 = malloc(strlen(heads[k][0]) + strlen(w) + 1);
        sprintf(y2, "%s%s", heads[k][0], w);
        hda_model *m2 = checked(y2, &c2);
        const pz_patch *b = m2->patch[0].state;
        CU_ASSERT(a->res.tuned && !b->res.tuned);
        CU_ASSERT(a->ctrl.fc == b->ctrl.fc && a->ctrl.g == b->ctrl.g &&
                  a->ctrl.zeta == b->ctrl.zeta && a->glue == b->glue);
        CU_ASSERT(memcmp(&a->ctrl.amp, &b->ctrl.amp, sizeof a->ctrl.amp) == 0);
        CU_ASSERT_EQUAL(a->shift_bound, b->shift_bound);
        CU_ASSERT(!b->res.saturated);
        CU_ASSERT(a->res.a_max > 0 && isfinite(a->res.a_max));
        UNIT_REL(piezo->patch_a_max(NULL, (void *)b), piezo->patch_a_max(NULL, (void *)a), 1e-12);
        UNIT_REL(piezo->patch_gain_margin(NULL, (void *)b),
                 piezo->patch_gain_margin(NULL, (void *)a), 1e-12);
        UNIT_REL(b->res.eta, a->res.eta, 1e-12);
        if (k != 1) {
            /* Cut to the design amplitude: a_max sits at it, from above. */
            CU_ASSERT(a->res.saturated);
            const double A = c1->design.amplitude[a->ctrl.mode];
            CU_ASSERT(a->res.a_max >= A * (1 + 1e-6) && a->res.a_max < A * (1 + 1e-5));
            CU_ASSERT(b->res.a_max >= A);
            CU_ASSERT(a->res.a_max_unsaturated < A);
        }
        free(w);
        free(y2);
        done(m1, c1);
        done(m2, c2);
    }
}

/* a_max is the amplitude at the response point, not at a tip: moving the
 * point scales it as the closed-loop receptance to that point does at the
 * peak, and the report says where. */
static void test_a_max_response_point(void)
{
    hda_config *c1, *c2;
    char *y1 = ff_yaml("free-free", 60, ff_ctrl);
    char *y2 = beam_yaml_at(207.9, 40, 2, "Al-6082", "free-free", 60, "PIC255-plate", 0.2805,
                            0.5121, ff_ctrl, 0.7);
    hda_model *m1 = checked(y1, &c1), *m2 = checked(y2, &c2);
    const pz_result *r1 = &((const pz_patch *)m1->patch[0].state)->res;
    const pz_result *r2 = &((const pz_patch *)m2->patch[0].state)->res;
    const double L = m1->beam.length, f = r1->f_peak;
    double complex H1, H2;
    CU_ASSERT_EQUAL(hda_frf_point(m1, 1, 0.02 * L, L, 1, &f, &H1), HDA_OK);
    CU_ASSERT_EQUAL(hda_frf_point(m1, 1, 0.02 * L, 0.7 * L, 1, &f, &H2), HDA_OK);
    UNIT_REL(r2->a_max / r1->a_max, cabs(H2) / cabs(H1), 2e-3);
    CU_ASSERT(fabs(r2->a_max / r1->a_max - 1) > 0.1);
    char *buf = NULL;
    size_t len = 0;
    FILE *out = open_memstream(&buf, &len);
    CU_ASSERT_EQUAL(pz_report(m2->patch[0].state, m2, out, 0), HDA_OK);
    fclose(out);
    CU_ASSERT(strstr(buf, "amplitude at the response point (x/L 0.7)") != NULL);
    CU_ASSERT(strstr(buf, "tip") == NULL);
    free(buf);
    free(y1);
    free(y2);
    done(m1, c1);
    done(m2, c2);
}

/* Every branch of the verdict on a loop, on results set by hand: only an
 * unstable loop fails the check; a tuned loop's shortcomings are flagged. */
static void test_verdict(void)
{
    struct {
        int tune, tune_ok;
        double margin, eta, eta_off;
        int status;
        const char *fail, *note;
    } cases[] = {
        {0, 0, 0.5, 0.1, 0.01, HDA_ENUMERIC, "is unstable at gain 3: it is stable only below", ""},
        {1, 1, 0.9, 0.1, 0.01, HDA_ENUMERIC, "is unstable at gain", ""},
        {1, 0, 3.0, 0.1, 0.01, HDA_OK, "", "tuning found no PPF setting on mode 2"},
        {1, 1, 1.7, 0.1, 0.01, HDA_OK, "", "keeps a gain margin of only 1.7, under the 2"},
        {1, 1, 3.0, 0.0101, 0.01, HDA_OK, "", "adds no damping: loss factor 0.0101 against 0.01"},
        {1, 1, 3.0, 0.0102, 0.01, HDA_OK, "", ""},
        {0, 0, 1.7, 0.0101, 0.01, HDA_OK, "", ""}, /* by hand: stable is enough */
    };
    for (size_t k = 0; k < sizeof cases / sizeof *cases; k++) {
        pz_patch p = {0};
        p.tune = cases[k].tune;
        p.shift_bound = 0.02;
        p.prepared = (const hda_model *)&p; /* anything but NULL: checked */
        p.ctrl.mode = 2;
        p.ctrl.g = 3;
        p.res.tuned = p.tune;
        p.res.tune_ok = cases[k].tune_ok;
        p.res.margin = cases[k].margin;
        p.res.gain_max = 3 * cases[k].margin;
        p.res.has_eta = p.res.has_eta_off = 1;
        p.res.eta = cases[k].eta;
        p.res.eta_off = cases[k].eta_off;
        verdict(&p);
        damping_verdict(&p);
        const int ok = p.status == cases[k].status && strstr(p.res.fail, cases[k].fail) &&
                       strstr(p.res.note, cases[k].note) && (*cases[k].fail || !*p.res.fail) &&
                       (*cases[k].note || !*p.res.note);
        if (!ok)
            fprintf(stderr, "  verdict case %zu: status %d fail '%s' note '%s', want %d '%s' '%s'\n",
                    k, p.status, p.res.fail, p.res.note, cases[k].status, cases[k].fail,
                    cases[k].note);
        CU_ASSERT(ok);
        CU_ASSERT_EQUAL(p.res.adds_damping, cases[k].eta > 1.01 * cases[k].eta_off);
    }
}

/* What a tuned or saturated loop flags: no admissible setting within a shift
 * bound nothing meets, also when re-tuned for a design; a design amplitude
 * no gain reaches.  The checks pass, the report says so. */
static void test_tuning_flags(void)
{
    hda_config *cfg;
    char *y = ad_yaml("{law: ppf, mode: 1, tune: true, max_shift: 1e-5}", amp_2k, NULL);
    hda_model *m = checked(y, &cfg);
    const pz_patch *p = m->patch[0].state;
    CU_ASSERT(p->res.tuned && !p->res.tune_ok);
    CU_ASSERT(strstr(p->res.note, "tuning found no PPF setting on mode 1") != NULL);
    char *buf = NULL;
    size_t len = 0;
    FILE *out = open_memstream(&buf, &len);
    CU_ASSERT_EQUAL(pz_report(p, m, out, 1), HDA_OK);
    fclose(out);
    CU_ASSERT(strstr(buf, "\"admissible\": false") && strstr(buf, "\"note\": \"tuning found"));
    free(buf);
    free(y);
    done(m, cfg);
    y = ad_yaml("{law: ppf, mode: 1, cutoff: 23.8 Hz, gain: 4, damping: 0.3, max_shift: 1e-5}",
                amp_2k, NULL);
    m = checked(y, &cfg);
    hda_patch *pt = &m->patch[0];
    CU_ASSERT_EQUAL(piezo->patch_retune(pt->method_state, pt, m), HDA_OK);
    CU_ASSERT_EQUAL(piezo->patch_check(pt->method_state, pt, m), HDA_OK);
    p = pt->state;
    CU_ASSERT(p->res.tuned && !p->res.tune_ok && *p->res.note);
    free(y);
    done(m, cfg);
    /* At +-1 V a_max is 22 um at the paper's gain, 0.2 m at 1e-4 of it. */
    y = ad_yaml(table8_mode1, "{gain: 1, bandwidth: 2 kHz, order: 1, v_max: 1 V}",
                "design:\n  targets: [1]\n  amplitude: {1: 1 m}\n");
    m = checked(y, &cfg);
    p = m->patch[0].state;
    CU_ASSERT(p->res.saturated);
    UNIT_REL(p->ctrl.g, 4e-4, 1e-12);
    CU_ASSERT(p->res.a_max < 1 && p->res.a_max > 0.1);
    CU_ASSERT(strstr(p->res.note, "even 1e-4 of the gain 4 saturates the amplifier below the "
                                  "design amplitude 1e+03 mm") != NULL);
    free(y);
    done(m, cfg);
}

/* ---- A seeded property test over generated beams ---------------------------- */

static double uniform(unsigned long long *s)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*s >> 11) / 9007199254740992.0;
}

/* Any boundary pair, 0.1-2 m, 0.5-10 mm, aluminium or steel, the patch
 * anywhere on the beam, PPF on mode 1-4 tuned: the check either refuses the
 * patch for its authority, flags a tuned loop that found no admissible
 * setting, keeps less than a margin of 2 or adds no damping, or gives a loop
 * that is stable with a gain margin of at least 2, a finite positive static
 * limit, more damping than the open loop and a finite positive a_max.
 * PZ_SEED picks another seed; the seed and case are printed on failure. */
static void test_property_generated_beams(void)
{
    static const char *const ends[] = {"clamped", "pinned", "free", "sliding"};
    const char *env = getenv("PZ_SEED");
    const unsigned long long seed = env ? strtoull(env, NULL, 10) : 20240917ULL;
    unsigned long long st = seed;
    enum { NCASE = 32 };
    int good = 0, refused = 0, flagged = 0;
    for (int k = 0; k < NCASE; k++) {
        char bc[32];
        snprintf(bc, sizeof bc, "%s-%s", ends[k % 4], ends[(k / 4) % 4]);
        const double L = 0.1 * pow(20.0, uniform(&st));  /* m */
        const double h = 0.5 * pow(20.0, uniform(&st));  /* mm */
        const char *mat = uniform(&st) < 0.5 ? "Al-6082" : "steel";
        const int mode = 1 + (int)(4 * uniform(&st));
        const double len = fmin(0.061 / L, 0.5), x0 = (1 - len) * uniform(&st);
        char ctrl[64], what[256];
        snprintf(ctrl, sizeof ctrl, "{law: ppf, mode: %d, tune: true}", mode);
        snprintf(what, sizeof what, "seed %llu case %d: %s, L %.4g m, h %.4g mm, %s, x/L "
                 "%.4f-%.4f, mode %d", seed, k, bc, L, h, mat, x0, x0 + len, mode);
        /* The response away from the ends, which a support may hold still. */
        char *y = beam_yaml_at(1e3 * L, 40, h, mat, bc, 48, "P-876.A12", x0, x0 + len, ctrl,
                               0.9137);
        hda_config *cfg;
        int rc;
        hda_model *m = model_of(y, &cfg, &rc);
        if (rc) {
            fprintf(stderr, "  %s: %s\n", what, hda_errmsg());
            CU_FAIL("a generated beam did not build");
            free(y);
            done(m, cfg);
            continue;
        }
        hda_patch *pt = &m->patch[0];
        rc = piezo->patch_check(pt->method_state, pt, m);
        if (!rc)
            pz_patch_figures(pt->state, m);
        const pz_patch *p = pt->state;
        const pz_result *r = &p->res;
        const char *msg = rc ? hda_errmsg() : r->note;
        int ok;
        if (rc == HDA_EINPUT && strstr(msg, "neither drive nor sense")) {
            ok = r->authority < PZ_AUTHORITY_MIN;
            refused++;
        } else if (rc == HDA_OK && *r->note) {
            /* Flagged, and still a stable loop with a finite static limit. */
            ok = (!r->tune_ok || !r->adds_damping ||
                  piezo->patch_gain_margin(pt->method_state, pt->state) < PZ_TUNE_MARGIN) &&
                 r->margin > 1 && r->gain_static_max > 0 && isfinite(r->gain_static_max);
            if (!ok)
                fprintf(stderr, "  %s: flagged '%s' but tune_ok %d, adds_damping %d, margin "
                        "%.4g, static limit %.4g\n", what, r->note, r->tune_ok, r->adds_damping,
                        r->margin, r->gain_static_max);
            flagged++;
        } else {
            const double gm = piezo->patch_gain_margin(pt->method_state, pt->state);
            const double a = piezo->patch_a_max(pt->method_state, pt->state);
            ok = rc == HDA_OK && r->tune_ok && gm >= PZ_TUNE_MARGIN * (1 - 1e-6) &&
                 r->gain_static_max > 0 && isfinite(r->gain_static_max) && r->has_eta &&
                 r->has_eta_open && r->eta > r->eta_open && r->adds_damping && a > 0 &&
                 isfinite(a);
            if (!ok)
                fprintf(stderr, "  %s: status %d (%s), margin %.4g, static limit %.4g, eta %.4g "
                        "against %.4g open, a_max %.4g\n", what, rc, msg, gm,
                        r->gain_static_max, r->eta, r->eta_open, a);
            good++;
        }
        if (!ok && (rc == HDA_EINPUT || rc == HDA_ENUMERIC) && !strstr(msg, "status"))
            fprintf(stderr, "  %s: %s\n", what, msg);
        if (getenv("PZ_VERBOSE"))
            fprintf(stderr, "  %s: %s%s\n", what, rc ? "" : "ok", msg);
        CU_ASSERT(ok);
        free(y);
        done(m, cfg);
    }
    /* The properties must be met, not dodged: most cases give a loop. */
    if (good < NCASE * 3 / 4)
        fprintf(stderr, "  seed %llu: %d of %d cases gave a loop (%d refused, %d flagged)\n",
                seed, good, NCASE, refused, flagged);
    CU_ASSERT(good >= NCASE * 3 / 4);
}

/* ---- Design slots -------------------------------------------------------- */

static void test_design(void)
{
    hda_config *cfg;
    char *y = ad_yaml(table8_mode1, amp_2k, NULL);
    hda_model *m = checked(y, &cfg);
    pz_state st = {0};
    const hda_node none = {NULL, 0, ""};
    CU_ASSERT_EQUAL_FATAL(pz_design_parse(&st, cfg, none), HDA_OK);
    CU_ASSERT_EQUAL(st.ntr, 1);
    CU_ASSERT_STRING_EQUAL(st.tr[0], "P-876.A12");
    /* One transducer: the 50 x 30 x 0.2 mm ceramic and two 61 x 35 x 0.15 mm
     * covers, 2.340 g + 0.909 g. */
    UNIT_REL(pz_budget_mass(&st, cfg), 7800 * 0.05 * 0.03 * 0.2e-3 + 2 * 1420 * 0.061 * 0.035 * 0.15e-3,
             1e-12);
    /* Mode 1 of a cantilever has no peak: 10-20 % of the beam from within
     * the first 10 %. */
    hda_design_target t1 = {0}, t2 = {0};
    t1.mode = 1;
    t1.f_hz = 20;
    t2.mode = 2;
    t2.f_hz = 125;
    t2.has_peak = 1;
    t2.lobe[0] = 0.217;
    t2.lobe[1] = 1.0;
    t2.peak_max = 0.533;
    hda_rule_ctx ctx = {0};
    ctx.cfg = cfg;
    hda_candidates list = {0};
    CU_ASSERT_EQUAL_FATAL(pz_propose(&st, &ctx, &t1, &list), HDA_OK);
    CU_ASSERT_EQUAL(list.n, 3);
    for (int k = 0; k < list.n; k++) {
        const double *sp = list.c[k].span;
        UNIT_REL(sp[1] - sp[0], 0.2, 1e-12);
        CU_ASSERT(sp[0] >= 0 && sp[0] <= 0.1 + 1e-12);
        const pz_patch *p = list.c[k].patch;
        CU_ASSERT(p->tune && p->ctrl.mode == 1);
        pz_patch_free(list.c[k].patch);
    }
    list.n = 0;
    /* Mode 2's lobe 0.217-1: the 61 mm transducer covers 27 % of it, inside
     * 20-40 %, centred on the maximum and shifted by +-15 % of its length. */
    CU_ASSERT_EQUAL_FATAL(pz_propose(&st, &ctx, &t2, &list), HDA_OK);
    CU_ASSERT_EQUAL(list.n, 3);
    const double len = 0.061 / 0.2868;
    for (int k = 0; k < list.n; k++) {
        const double *sp = list.c[k].span;
        UNIT_REL(sp[1] - sp[0], len, 1e-9);
        const double c = 0.5 * (sp[0] + sp[1]);
        CU_ASSERT(fabs(c - 0.533) < 0.15 * len + 1e-9);
        pz_patch_free(list.c[k].patch);
    }
    free(list.c);
    /* The coverage rule on the checked model: 0.06-0.26 for mode 1 passes,
     * and fails once the patch starts beyond 10 % of the beam. */
    int target = 0;
    ctx.layout = m;
    ctx.ntarget = 1;
    ctx.target = &t1;
    ctx.patch_target = &target;
    hda_rule_result res;
    CU_ASSERT_EQUAL(pz_rule_kinds[0].check(&st, &ctx, NULL, 0, &res), HDA_OK);
    CU_ASSERT_EQUAL(res.status, HDA_RULE_PASS);
    m->patch[0].span[0] += 0.1;
    m->patch[0].span[1] += 0.1;
    CU_ASSERT_EQUAL(pz_rule_kinds[0].check(&st, &ctx, NULL, 0, &res), HDA_OK);
    CU_ASSERT_EQUAL(res.status, HDA_RULE_FAIL);
    m->patch[0].span[0] -= 0.1;
    m->patch[0].span[1] -= 0.1;
    /* Thickness, description, saturation amplitude. */
    pz_patch *p = m->patch[0].state;
    UNIT_REL(piezo->patch_thickness(m->patch[0].method_state, p), 0.5e-3, 1e-12);
    char buf[200];
    CU_ASSERT_EQUAL(piezo->patch_describe(m->patch[0].method_state, p, buf, sizeof buf), HDA_OK);
    CU_ASSERT(strstr(buf, "P-876.A12") && strstr(buf, "mode 1"));
    UNIT_REL(piezo->patch_a_max(m->patch[0].method_state, p), p->res.a_max, 1e-12);
    CU_ASSERT(piezo->flags & HDA_METHOD_ACTIVE);
    /* Re-tuning a hand-set controller on the layout tunes it from there. */
    CU_ASSERT(!p->res.tuned);
    CU_ASSERT_EQUAL(piezo->patch_retune(m->patch[0].method_state, &m->patch[0], m), HDA_OK);
    CU_ASSERT(p->res.tuned && p->res.tune_ok);
    pz_patch_figures((pz_patch *)p, m);
    CU_ASSERT(p->res.eta > 0.1);
    /* A bad design block. */
    char *bad = ad_yaml(table8_mode1, amp_2k,
                        "design:\n  methods:\n    piezo-ad: {transducers: [P-000], amplifier: {}}\n");
    hda_config *c2;
    CU_ASSERT_EQUAL_FATAL(hda_config_load_string(bad, "x.yaml", unit_datadir(), &c2), HDA_OK);
    CU_ASSERT_EQUAL(pz_design_parse(&st, c2, hda_node_get(c2->design.methods, "piezo-ad")),
                    HDA_EINPUT);
    CU_ASSERT(strstr(hda_errmsg(), "unknown transducer 'P-000'") != NULL);
    CU_ASSERT(strstr(hda_errmsg(), "x.yaml:19:") != NULL);
    free(st.tr);
    hda_config_free(c2);
    free(bad);
    free(y);
    done(m, cfg);
}

static const unit_test tests[] = {
    {"free-free modes: one bending mode beside three rigid ones", test_free_free_modes},
    {"free-free static limit on every mesh, stable below it", test_free_free_static_limit},
    {"free-sliding static limit: the free-clamped compliance", test_free_sliding_static_limit},
    {"rigid modes: loop contract and a missing rigid mode", test_rigid_contract},
    {"free-free reduced model against the full solve", test_free_free_reduced_model},
    {"a beam held against rigid motion gets its static correction from K in one pass", test_static_residuals_one_pass},
    {"authority threshold independent of the modes kept", test_authority_independent_of_modes},
    {"PPF on one mode: poles and stability (THEORY 10)", test_ppf_one_mode},
    {"amplifier lag and delay lower the limit", test_ppf_amplifier_delay},
    {"dense eigenvalues against known ones", test_eig},
    {"property: inline QR against dgeev, random and state matrices", test_eig_against_lapack},
    {"pz_eig's AVX copy gives the portable one's bits", test_eig_simd_same_bits},
    {"one loop's poles from its characteristic function equal the QR's", test_char_against_qr},
    {"a warm start whose filter poles cross the real axis is solved or refused", test_char_warm_crossing},
    {"idle loops (g = 0) come out of the poles as the QR of the whole system gives them", test_idle_loops_against_qr},
    {"property: gain_limit against bisection on random loops", test_gain_limit_against_bisection},
    {"layer element: symmetry, rigid modes, closed form", test_layer_element},
    {"layer stack offsets", test_stack},
    {"sensor voltage under a uniform curvature", test_sensor_uniform_curvature},
    {"polarity: mirrored pair and reversed sensor", test_polarity},
    {"Woodbury closed loop against a dense solve", test_woodbury_dense},
    {"paper cantilever, Table 8 settings", test_paper_cantilever},
    {"reduced model against the full solve", test_reduced_model},
    {"property: the open-loop sums' table changes no bit", test_rom_open_cache},
    {"PPF tuning", test_tuning},
    {"two controllers re-tuned high to low", test_retune_two},
    {"saturation lowers the gain", test_saturation},
    {"an unstable gain is reported", test_unstable},
    {"bad controller, amplifier and transducer blocks", test_bad_blocks},
    {"report and layout", test_report},
    {"design: budget, proposals, coverage rule, re-tuning", test_design},
    {"round trip: written layout reads back the same loop", test_round_trip},
    {"a_max at the response point", test_a_max_response_point},
    {"the verdict on a loop, every branch", test_verdict},
    {"tuning and saturation shortcomings are flagged", test_tuning_flags},
    {"property: generated beams, any boundary pair", test_property_generated_beams},
    {NULL, NULL}};

int main(void)
{
    const char *build = getenv("HDA_BUILD") ? getenv("HDA_BUILD") : "build";
    char file[512];
    snprintf(file, sizeof file, "%s/lib/hda/plugins/piezo-ad.so", build);
    if (hda_plugins_load_file(&plugins, file) != HDA_OK) {
        fprintf(stderr, "test_piezo: %s\n", hda_errmsg());
        return 1;
    }
    piezo = hda_plugins_find(&plugins, "piezo-ad");
    pz_host = hda_host_services();
    hda_set_verbosity(-1);
    int rc = unit_run("piezo", tests);
    hda_plugins_unload(&plugins);
    return rc;
}
