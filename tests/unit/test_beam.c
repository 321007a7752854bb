/* The bare Euler-Bernoulli beam against exact solutions (THEORY §10): element
 * matrices, null spaces, frequencies for the boundary pairs of the closed
 * forms (roller ends included), h^4 convergence, receptance, band solvers and
 * the lobes of cantilever modes. */
#include <complex.h>
#include <lapacke.h>
#include <string.h>
#include "hda/hda.h"
#include "unit.h"

static const hda_beam alu = {0.2868, 0.040, 0.002, 70e9, 2700, 0.0,
                             {HDA_BC_CLAMPED, HDA_BC_FREE}, HDA_CLAMP_BASE};

static hda_model *make_beam(hda_bc left, hda_bc right, int ne, double eta)
{
    hda_beam b = alu;
    b.bc[0] = left;
    b.bc[1] = right;
    b.loss_factor = eta;
    hda_model *m = NULL;
    CU_ASSERT_FATAL(hda_model_new(&b, 293.15, &m) == HDA_OK);
    CU_ASSERT_FATAL(hda_model_mesh(m, ne) == HDA_OK);
    CU_ASSERT_FATAL(hda_model_assemble(m) == HDA_OK);
    return m;
}

/* f = (beta L)^2 / (2 pi L^2) sqrt(EI / rho A) */
static double exact_hz(double betaL)
{
    const double EI = alu.youngs_modulus * alu.width * pow(alu.thickness, 3) / 12.0;
    const double rA = alu.density * alu.width * alu.thickness;
    return betaL * betaL / (2 * M_PI * alu.length * alu.length) * sqrt(EI / rA);
}

static void test_element_symmetric(void)
{
    hda_model *m = make_beam(HDA_BC_FREE, HDA_BC_FREE, 7, 0.0);
    CU_ASSERT_EQUAL(m->nterm, 1);
    for (int r = 0; r < m->term[0].nrec; r++) {
        const hda_term_rec *rec = &m->term[0].rec[r];
        int n = hda_local_size(rec->fields);
        CU_ASSERT_EQUAL(n, 6);
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n; j++)
                CU_ASSERT_EQUAL(rec->local[i * n + j], rec->local[j * n + i]);
    }
    hda_model_free(m);
}

/* Dense eigenvalues of a band matrix (tests only). */
static void dense_eigs(const hda_band *A, double *w)
{
    const int n = A->n, kd = A->kd;
    double *D = calloc((size_t)n * n, sizeof *D);
    for (int j = 0; j < n; j++)
        for (int i = j - kd > 0 ? j - kd : 0; i <= j; i++)
            D[i + j * n] = D[j + i * n] = A->ab[kd + i - j + j * (kd + 1)];
    CU_ASSERT(LAPACKE_dsyev(LAPACK_COL_MAJOR, 'N', 'U', n, D, n, w) == 0);
    free(D);
}

static void test_free_free_null_space(void)
{
    hda_model *m = make_beam(HDA_BC_FREE, HDA_BC_FREE, 12, 0.0);
    const int n = m->ndof;
    CU_ASSERT_EQUAL(n, 13 * 3);
    CU_ASSERT_EQUAL(m->kd, 5);
    hda_band K = {n, m->kd, malloc((size_t)(m->kd + 1) * n * sizeof(double))};
    CU_ASSERT(hda_model_stiffness_real(m, 10.0, &K) == HDA_OK);
    double *w = malloc((size_t)n * sizeof *w);
    dense_eigs(&K, w);
    double wmax = w[n - 1];
    int zeros = 0;
    for (int i = 0; i < n; i++) {
        CU_ASSERT(w[i] > -1e-12 * wmax);
        zeros += fabs(w[i]) < 1e-12 * wmax;
    }
    CU_ASSERT_EQUAL(zeros, 3);
    /* The rigid modes the solver returns: two transverse, one axial. */
    hda_modes *md;
    CU_ASSERT_FATAL(hda_modes_solve(m, 10.0, 2, &md) == HDA_OK);
    int rigid = 0, axial_rigid = 0;
    for (int i = 0; i < md->n; i++) {
        if (md->kind[i] != HDA_MODE_RIGID)
            continue;
        rigid++;
        double ax = 0, all = 0;
        for (int node = 0; node <= m->ne; node++) {
            double ub = md->phi[i * n + m->dof[node * HDA_NSLOT + HDA_SLOT(HDA_F_UB)]];
            double wv = md->phi[i * n + m->dof[node * HDA_NSLOT + HDA_SLOT_W]];
            ax += ub * ub;
            all += ub * ub + wv * wv;
        }
        axial_rigid += ax > 0.5 * all;
    }
    CU_ASSERT_EQUAL(rigid, 3);
    CU_ASSERT_EQUAL(axial_rigid, 1);
    /* 12 elements: discretisation error (beta h)^4 / 720-ish */
    UNIT_REL(md->freq_hz[hda_modes_bending(md, 1)], exact_hz(4.730041), 1e-4);
    UNIT_REL(md->freq_hz[hda_modes_bending(md, 2)], exact_hz(7.853205), 5e-4);
    hda_modes_free(md);
    free(K.ab);
    free(w);
    hda_model_free(m);
}

static void check_pair(hda_bc l, hda_bc r, const double betaL[4])
{
    hda_model *m = make_beam(l, r, 60, 0.0);
    hda_modes *md;
    CU_ASSERT_FATAL(hda_modes_solve(m, 100.0, 4, &md) == HDA_OK);
    for (int k = 0; k < 4; k++) {
        int i = hda_modes_bending(md, k + 1);
        CU_ASSERT_FATAL(i >= 0);
        UNIT_REL(md->freq_hz[i], exact_hz(betaL[k]), 1e-5);
    }
    hda_modes_free(md);
    hda_model_free(m);
}

static void test_five_boundary_pairs(void)
{
    const double cf[4] = {1.875104, 4.694091, 7.854757, 10.995541};
    const double cc[4] = {4.730041, 7.853205, 10.995608, 14.137165};
    const double pp[4] = {M_PI, 2 * M_PI, 3 * M_PI, 4 * M_PI};
    const double cp[4] = {3.926602, 7.068583, 10.210176, 13.351769};
    check_pair(HDA_BC_CLAMPED, HDA_BC_FREE, cf);
    check_pair(HDA_BC_CLAMPED, HDA_BC_CLAMPED, cc);
    check_pair(HDA_BC_FREE, HDA_BC_FREE, cc);
    check_pair(HDA_BC_PINNED, HDA_BC_PINNED, pp);
    check_pair(HDA_BC_CLAMPED, HDA_BC_PINNED, cp);
    /* mirrored: the right end carries the clamp */
    const double pc[4] = {3.926602, 7.068583, 10.210176, 13.351769};
    check_pair(HDA_BC_PINNED, HDA_BC_CLAMPED, pc);
}

/* Rigid modes of a model: how many, and how many of them move axially. */
static void count_rigid(const hda_model *m, const hda_modes *md, int *rigid, int *axial)
{
    *rigid = *axial = 0;
    for (int i = 0; i < md->n; i++) {
        if (md->kind[i] != HDA_MODE_RIGID)
            continue;
        (*rigid)++;
        double ax = 0, all = 0;
        for (int node = 0; node <= m->ne; node++) {
            int du = m->dof[node * HDA_NSLOT + HDA_SLOT(HDA_F_UB)];
            int dw = m->dof[node * HDA_NSLOT + HDA_SLOT_W];
            double ub = du >= 0 ? md->phi[i * m->ndof + du] : 0;
            double wv = dw >= 0 ? md->phi[i * m->ndof + dw] : 0;
            ax += ub * ub;
            all += ub * ub + wv * wv;
        }
        *axial += ax > 0.5 * all;
    }
}

/* A roller holds w only: for the bare beam, whose bending and extension do
 * not couple, it bends like a pin, and an end pair that holds no u_b keeps
 * the axial rigid mode (roller-free also the rotation about the roller). */
static void test_roller_ends(void)
{
    const double pp[4] = {M_PI, 2 * M_PI, 3 * M_PI, 4 * M_PI};
    /* clamped-pinned and pinned-free share tan(beta L) = tanh(beta L) */
    const double cp[4] = {3.926602, 7.068583, 10.210176, 13.351769};
    check_pair(HDA_BC_PINNED, HDA_BC_ROLLER, pp);
    check_pair(HDA_BC_ROLLER, HDA_BC_PINNED, pp);
    check_pair(HDA_BC_ROLLER, HDA_BC_ROLLER, pp);
    check_pair(HDA_BC_CLAMPED, HDA_BC_ROLLER, cp);
    check_pair(HDA_BC_ROLLER, HDA_BC_CLAMPED, cp);
    check_pair(HDA_BC_ROLLER, HDA_BC_FREE, cp);
    check_pair(HDA_BC_FREE, HDA_BC_ROLLER, cp);

    /* Against the pinned end the roller changes only the axial motion: the
     * bending frequencies agree to round-off, the rigid modes differ. */
    static const struct {
        hda_bc l, r, twin_l, twin_r;
        int rigid, axial;
    } cases[] = {
        {HDA_BC_PINNED, HDA_BC_ROLLER, HDA_BC_PINNED, HDA_BC_PINNED, 0, 0},
        {HDA_BC_ROLLER, HDA_BC_ROLLER, HDA_BC_PINNED, HDA_BC_PINNED, 1, 1},
        {HDA_BC_ROLLER, HDA_BC_FREE, HDA_BC_PINNED, HDA_BC_FREE, 2, 1},
        {HDA_BC_CLAMPED, HDA_BC_ROLLER, HDA_BC_CLAMPED, HDA_BC_PINNED, 0, 0},
        {HDA_BC_ROLLER, HDA_BC_SLIDING, HDA_BC_PINNED, HDA_BC_SLIDING, 1, 1},
    };
    for (size_t c = 0; c < sizeof cases / sizeof *cases; c++) {
        hda_model *m = make_beam(cases[c].l, cases[c].r, 40, 0.0);
        hda_model *t = make_beam(cases[c].twin_l, cases[c].twin_r, 40, 0.0);
        hda_modes *md, *mt;
        CU_ASSERT_FATAL(hda_modes_solve(m, 100.0, 3, &md) == HDA_OK);
        CU_ASSERT_FATAL(hda_modes_solve(t, 100.0, 3, &mt) == HDA_OK);
        int rigid, axial;
        count_rigid(m, md, &rigid, &axial);
        if (rigid != cases[c].rigid || axial != cases[c].axial)
            fprintf(stderr, "  %s-%s: %d rigid modes (%d axial), want %d (%d)\n",
                    hda_bc_name(cases[c].l), hda_bc_name(cases[c].r), rigid, axial,
                    cases[c].rigid, cases[c].axial);
        CU_ASSERT_EQUAL(rigid, cases[c].rigid);
        CU_ASSERT_EQUAL(axial, cases[c].axial);
        for (int r = 1; r <= 3; r++)
            UNIT_REL(md->freq_hz[hda_modes_bending(md, r)], mt->freq_hz[hda_modes_bending(mt, r)],
                     1e-10);
        hda_modes_free(md);
        hda_modes_free(mt);
        hda_model_free(m);
        hda_model_free(t);
    }
}

/* A slender strip (L/h = 2000) keeps its rigid modes rigid: their computed
 * eigenvalues carry round-off of order eps E / (rho l^2) from the axial
 * stiffness, which a fixed threshold took for an axial mode. */
static void test_slender_rigid_modes(void)
{
    static const struct {
        hda_bc l, r;
        int rigid, axial;
        double betaL1;
    } cases[] = {{HDA_BC_FREE, HDA_BC_FREE, 3, 1, 4.730041},
                 {HDA_BC_ROLLER, HDA_BC_FREE, 2, 1, 3.926602},
                 {HDA_BC_ROLLER, HDA_BC_ROLLER, 1, 1, M_PI}};
    for (size_t c = 0; c < sizeof cases / sizeof *cases; c++) {
        hda_beam b = {1.0, 0.030, 0.5e-3, 207e9, 7850, 0.0, {cases[c].l, cases[c].r},
                      HDA_CLAMP_BASE};
        hda_model *m = NULL;
        hda_modes *md = NULL;
        CU_ASSERT_FATAL(hda_model_new(&b, 293.15, &m) == HDA_OK);
        CU_ASSERT_FATAL(hda_model_mesh(m, 97) == HDA_OK && hda_model_assemble(m) == HDA_OK);
        CU_ASSERT_FATAL(hda_modes_solve(m, 1.0, 3, &md) == HDA_OK);
        int rigid, axial;
        count_rigid(m, md, &rigid, &axial);
        if (rigid != cases[c].rigid || axial != cases[c].axial)
            fprintf(stderr, "  %s-%s strip: %d rigid modes (%d axial), want %d (%d)\n",
                    hda_bc_name(cases[c].l), hda_bc_name(cases[c].r), rigid, axial,
                    cases[c].rigid, cases[c].axial);
        CU_ASSERT_EQUAL(rigid, cases[c].rigid);
        CU_ASSERT_EQUAL(axial, cases[c].axial);
        const double EI = 207e9 * 0.030 * pow(0.5e-3, 3) / 12, rA = 7850 * 0.030 * 0.5e-3;
        const int i = hda_modes_bending(md, 1);
        CU_ASSERT_FATAL(i >= 0);
        UNIT_REL(md->freq_hz[i], cases[c].betaL1 * cases[c].betaL1 / (2 * M_PI) * sqrt(EI / rA),
                 1e-6);
        hda_modes_free(md);
        hda_model_free(m);
    }
}

static double cantilever_error(int ne, int mode, const double betaL)
{
    hda_model *m = make_beam(HDA_BC_CLAMPED, HDA_BC_FREE, ne, 0.0);
    hda_modes *md;
    CU_ASSERT_FATAL(hda_modes_solve(m, 100.0, mode, &md) == HDA_OK);
    double f = md->freq_hz[hda_modes_bending(md, mode)];
    hda_modes_free(md);
    hda_model_free(m);
    return (f - exact_hz(betaL)) / exact_hz(betaL);
}

static void test_h4_convergence(void)
{
    /* mode 3 on coarse meshes, where the discretisation error dominates */
    double e1 = cantilever_error(6, 3, 7.854757);
    double e2 = cantilever_error(12, 3, 7.854757);
    double e3 = cantilever_error(24, 3, 7.854757);
    CU_ASSERT(e1 > 0 && e2 > 0 && e3 > 0); /* Hermite elements are stiff: from above */
    double r1 = e1 / e2, r2 = e2 / e3;
    if (!(r1 > 12 && r1 < 20 && r2 > 14 && r2 < 18))
        fprintf(stderr, "  convergence ratios %.3f %.3f\n", r1, r2);
    CU_ASSERT(r1 > 12 && r1 < 20);
    CU_ASSERT(r2 > 14 && r2 < 18);
}

static void test_first_frequency_fine_meshes(void)
{
    const int meshes[] = {60, 100, 200, 400, 800};
    for (size_t k = 0; k < sizeof meshes / sizeof *meshes; k++) {
        double e = cantilever_error(meshes[k], 1, 1.875104);
        /* the exact beta L is given to 7 digits: 1e-6 relative in f */
        if (!(fabs(e) < 1e-6))
            fprintf(stderr, "  N=%d: first frequency off by %.3g\n", meshes[k], e);
        CU_ASSERT(fabs(e) < 1e-6);
    }
}

static void test_static_receptance(void)
{
    hda_model *m = make_beam(HDA_BC_CLAMPED, HDA_BC_FREE, 40, 0.0);
    const double EI = alu.youngs_modulus * alu.width * pow(alu.thickness, 3) / 12.0;
    double f = 1e-6; /* (f / f1)^2 below 1e-14: static */
    double complex H;
    CU_ASSERT(hda_frf_point(m, 0, alu.length, alu.length, 1, &f, &H) == HDA_OK);
    UNIT_REL(creal(H), pow(alu.length, 3) / (3 * EI), 1e-9);
    /* a force at mid-span, tip response: a^2 (3L - a) / (6 EI) */
    const double a = 0.5 * alu.length;
    CU_ASSERT(hda_frf_point(m, 0, a, alu.length, 1, &f, &H) == HDA_OK);
    UNIT_REL(creal(H), a * a * (3 * alu.length - a) / (6 * EI), 1e-9);
    hda_model_free(m);
}

/* LDL^T against LAPACK's pivoted banded LU on a damped, indefinite system. */
static void test_zsbtrf_matches_zgbsv(void)
{
    hda_model *m = make_beam(HDA_BC_CLAMPED, HDA_BC_FREE, 30, 0.01);
    const int n = m->ndof, kd = m->kd, ld = kd + 1, ldg = 3 * kd + 1;
    const double w = 2 * M_PI * 400.0; /* between modes 3 and 4 */
    double complex *Z = malloc((size_t)ld * n * sizeof *Z);
    CU_ASSERT(hda_model_stiffness_complex(m, 400.0, Z) == HDA_OK);
    for (int k = 0; k < ld * n; k++)
        Z[k] -= w * w * m->M.ab[k];
    double complex *G = calloc((size_t)ldg * n, sizeof *G);
    for (int j = 0; j < n; j++)
        for (int i = j - kd > 0 ? j - kd : 0; i <= j; i++) {
            G[2 * kd + i - j + j * ldg] = Z[kd + i - j + j * ld];
            G[2 * kd + j - i + i * ldg] = Z[kd + i - j + j * ld];
        }
    double complex *b1 = malloc((size_t)n * sizeof *b1), *b2 = malloc((size_t)n * sizeof *b2);
    for (int i = 0; i < n; i++)
        b1[i] = b2[i] = cos(0.37 * i) + I * sin(0.11 * i);
    int *ipiv = malloc((size_t)n * sizeof *ipiv);
    CU_ASSERT(LAPACKE_zgbsv(LAPACK_COL_MAJOR, n, kd, kd, 1, (lapack_complex_double *)G, ldg, ipiv,
                            (lapack_complex_double *)b2, n) == 0);
    CU_ASSERT(hda_zsbtrf(n, kd, Z) == HDA_OK);
    hda_zsbtrs(n, kd, Z, 1, b1);
    double err = 0, nrm = 0;
    for (int i = 0; i < n; i++) {
        err = fmax(err, cabs(b1[i] - b2[i]));
        nrm = fmax(nrm, cabs(b2[i]));
    }
    CU_ASSERT(err < 1e-9 * nrm);
    free(Z);
    free(G);
    free(b1);
    free(b2);
    free(ipiv);
    hda_model_free(m);
}

/* Property: hda_modes_solve's Lanczos against a dense generalised solve
 * (dsygv on the whole K and M), for every pair of ends on seeded meshes of
 * 20 to 90 elements: each returned eigenvalue is one of the dense solver's
 * to 1e-9 of itself plus 64 eps of the largest (the dense solver's own
 * error, which on the lowest modes of a fine mesh is the larger: hda's
 * Rayleigh quotients are the accurate ones, THEORY §10 holds them to the
 * exact solutions), a rigid mode (returned as 0) one of the dense solver's
 * near zero, none is missed below the highest returned, and the vectors are
 * M-orthonormal to 1e-10.  The seed is printed on failure. */
static void test_lanczos_against_dense(void)
{
    unsigned seed = 20261224u;
    for (int left = HDA_BC_CLAMPED; left <= HDA_BC_ROLLER; left++)
        for (int right = HDA_BC_CLAMPED; right <= HDA_BC_ROLLER; right++) {
            seed = seed * 1103515245u + 12345u;
            const int ne = 20 + (int)((seed >> 8) % 71);
            hda_model *m = make_beam((hda_bc)left, (hda_bc)right, ne, 0.0);
            const int n = m->ndof, kd = m->kd;
            hda_modes *md = NULL;
            CU_ASSERT_FATAL(hda_modes_solve(m, 100.0, 5, &md) == HDA_OK);
            hda_band K = {n, kd, malloc((size_t)(kd + 1) * n * sizeof(double))};
            CU_ASSERT_FATAL(hda_model_stiffness_real(m, 100.0, &K) == HDA_OK);
            double *A = calloc((size_t)n * n, sizeof *A), *B = calloc((size_t)n * n, sizeof *B);
            double *w = malloc((size_t)n * sizeof *w);
            for (int j = 0; j < n; j++)
                for (int i = j - kd > 0 ? j - kd : 0; i <= j; i++) {
                    A[i + j * n] = A[j + i * n] = K.ab[kd + i - j + j * (kd + 1)];
                    B[i + j * n] = B[j + i * n] = m->M.ab[kd + i - j + j * (kd + 1)];
                }
            CU_ASSERT_FATAL(LAPACKE_dsygv(LAPACK_COL_MAJOR, 1, 'N', 'U', n, A, n, B, n, w) == 0);
            const double floor = 64 * 2.220446049250313e-16 * fabs(w[n - 1]);
            int bad = 0, below = 0;
            for (int i = 0; i < md->n; i++) {
                const double lam = md->lambda[i];
                double best = INFINITY;
                for (int q = 0; q < n; q++)
                    best = fmin(best, fabs(w[q] - lam));
                bad += !(best <= 1e-9 * lam + floor);
            }
            /* Every dense eigenvalue up to the highest returned is returned. */
            const double top = md->lambda[md->n - 1];
            for (int q = 0; q < n; q++)
                below += w[q] <= top * (1 + 1e-9);
            double orth = 0;
            double *y = malloc((size_t)n * sizeof *y);
            for (int i = 0; i < md->n; i++) {
                hda_band_symv(&m->M, md->phi + (size_t)i * n, y);
                for (int j = 0; j < md->n; j++) {
                    double s = 0;
                    for (int k = 0; k < n; k++)
                        s += md->phi[k + (size_t)j * n] * y[k];
                    orth = fmax(orth, fabs(s - (i == j)));
                }
            }
            if (bad || below != md->n || !(orth < 1e-10))
                fprintf(stderr, "  seed %u (ends %d-%d, %d elements): %d eigenvalues off, %d "
                        "dense ones up to the top against %d returned, orthonormal to %.2g\n",
                        seed, left, right, ne, bad, below, md->n, orth);
            CU_ASSERT_EQUAL(bad, 0);
            CU_ASSERT_EQUAL(below, md->n);
            CU_ASSERT(orth < 1e-10);
            free(y);
            free(A);
            free(B);
            free(w);
            free(K.ab);
            hda_modes_free(md);
            hda_model_free(m);
        }
}

/* The AVX kernels give the portable loops' bits: the factor, and the
 * solutions of three right-hand sides (a pair and a single one). */
static void test_band_simd_same_bits(void)
{
    hda_model *m = make_beam(HDA_BC_CLAMPED, HDA_BC_FREE, 30, 0.01);
    const int n = m->ndof, kd = m->kd, ld = kd + 1;
    const double w = 2 * M_PI * 400.0;
    double complex *Z[2], *b[2];
    const int had = hda_band_simd(-1);
    for (int v = 0; v < 2; v++) {
        Z[v] = malloc((size_t)ld * n * sizeof *Z[v]);
        b[v] = malloc(3 * (size_t)n * sizeof *b[v]);
        CU_ASSERT(hda_model_stiffness_complex(m, 400.0, Z[v]) == HDA_OK);
        for (int k = 0; k < ld * n; k++)
            Z[v][k] -= w * w * m->M.ab[k];
        for (int i = 0; i < 3 * n; i++)
            b[v][i] = cos(0.37 * i) + I * sin(0.11 * i);
        hda_band_simd(v);
        CU_ASSERT(hda_zsbtrf(n, kd, Z[v]) == HDA_OK);
        hda_zsbtrs(n, kd, Z[v], 3, b[v]);
    }
    hda_band_simd(had);
    CU_ASSERT(memcmp(Z[0], Z[1], (size_t)ld * n * sizeof *Z[0]) == 0);
    CU_ASSERT(memcmp(b[0], b[1], 3 * (size_t)n * sizeof *b[0]) == 0);
    /* The solutions solve the system: against a fresh matrix's product. */
    double complex *A = malloc((size_t)ld * n * sizeof *A);
    CU_ASSERT(hda_model_stiffness_complex(m, 400.0, A) == HDA_OK);
    for (int k = 0; k < ld * n; k++)
        A[k] -= w * w * m->M.ab[k];
    double err = 0, nrm = 0;
    for (int i = 0; i < n; i++) {
        double complex s = 0;
        for (int j = i - kd > 0 ? i - kd : 0; j < n && j <= i + kd; j++)
            s += (j >= i ? A[kd + i - j + (size_t)j * ld] : A[kd + j - i + (size_t)i * ld]) *
                 b[1][2 * (size_t)n + j];
        err = fmax(err, cabs(s - (cos(0.37 * (2 * n + i)) + I * sin(0.11 * (2 * n + i)))));
        nrm = fmax(nrm, 1.0);
    }
    CU_ASSERT(err < 1e-6 * nrm);
    for (int v = 0; v < 2; v++) {
        free(Z[v]);
        free(b[v]);
    }
    free(A);
    hda_model_free(m);
}

/* A singular pivot is reported, not divided by. */
static void test_zsbtrf_zero_pivot(void)
{
    /* 'U' band, kd = 1: A(0,0) = 0, A(0,1) = A(1,1) = A(1,2) = A(2,2) = 1 */
    double complex ab[2 * 3] = {0, 0, 1, 1, 1, 1};
    CU_ASSERT(hda_zsbtrf(3, 1, ab) == HDA_ENUMERIC);
}

/* Analytic cantilever curvature phi''(x) up to a factor. */
static double cant_curv(double bl, double s)
{
    double sig = (sinh(bl) - sin(bl)) / (cosh(bl) + cos(bl));
    return cosh(bl * s) + cos(bl * s) - sig * (sinh(bl * s) + sin(bl * s));
}

static void test_cantilever_lobes(void)
{
    const int ne = 80;
    hda_model *m = make_beam(HDA_BC_CLAMPED, HDA_BC_FREE, ne, 0.0);
    hda_modes *md;
    CU_ASSERT_FATAL(hda_modes_solve(m, 100.0, 4, &md) == HDA_OK);
    const double bl[4] = {1.875104, 4.694091, 7.854757, 10.995541};
    const double h = 1.0 / ne;
    for (int r = 1; r <= 4; r++) {
        hda_lobe *lb;
        int nl;
        const double *phi = md->phi + (size_t)hda_modes_bending(md, r) * m->ndof;
        CU_ASSERT_FATAL(hda_mode_lobes(m, 100.0, phi, HDA_PEAK_LOBE, 0.9, &lb, &nl) == HDA_OK);
        /* analytic zeros and maxima of curvature on a fine grid */
        double zs[8], mx[8];
        int nz = 0, nmx = 0;
        const int G = 20000;
        double prev = cant_curv(bl[r - 1], 0), best = fabs(prev), xb = 0;
        for (int k = 1; k <= G; k++) {
            double s = (double)k / G, c = cant_curv(bl[r - 1], s);
            if (c * prev < 0 && k < G - 10) {
                zs[nz++] = s;
                mx[nmx++] = xb;
                best = 0;
            }
            if (fabs(c) > best) {
                best = fabs(c);
                xb = s;
            }
            prev = c;
        }
        mx[nmx++] = xb;
        CU_ASSERT_EQUAL(nl, r);
        if (nl != r) {
            free(lb);
            continue;
        }
        CU_ASSERT(lb[0].boundary); /* the root lobe of a cantilever is no peak */
        for (int k = 0; k < nl; k++) {
            if (k > 0) {
                CU_ASSERT(fabs(lb[k].x0 - zs[k - 1]) <= h);
                CU_ASSERT(!lb[k].boundary);
                CU_ASSERT(lb[k].rank >= 1);
            }
            CU_ASSERT(fabs(lb[k].x_max - mx[k]) <= h);
            CU_ASSERT(lb[k].energy > 0 && lb[k].energy <= 1);
        }
        hda_lobe *le;
        int ne2;
        CU_ASSERT(hda_mode_lobes(m, 100.0, phi, HDA_PEAK_ENERGY, 0.9, &le, &ne2) == HDA_OK);
        for (int k = 0; k < ne2 && ne2 == nl; k++) {
            CU_ASSERT(le[k].peak[0] > lb[k].x0 && le[k].peak[1] < lb[k].x1);
            CU_ASSERT(le[k].peak[0] < le[k].peak[1]);
        }
        free(le);
        free(lb);
    }
    hda_modes_free(md);
    hda_model_free(m);
}

static void test_mesh_snaps_patch_ends(void)
{
    hda_model *m = NULL;
    CU_ASSERT_FATAL(hda_model_new(&alu, 293.15, &m) == HDA_OK);
    const double span[2] = {0.0613, 0.2587};
    int uc;
    CU_ASSERT_FATAL(hda_field_reserve("test", "u_c", HDA_FIELD_AXIAL, &uc) == HDA_OK);
    CU_ASSERT(hda_model_add_patch(m, NULL, NULL, NULL, span, HDA_FIELD_BIT(uc)) == HDA_OK);
    const double bad[2] = {0.5, 0.4};
    CU_ASSERT(hda_model_add_patch(m, NULL, NULL, NULL, bad, 0) == HDA_EINPUT);
    CU_ASSERT(hda_model_mesh(m, 50) == HDA_OK);
    CU_ASSERT(m->ne >= 50);
    const hda_patch *p = &m->patch[0];
    UNIT_REL(m->x[p->e0], span[0] * alu.length, 1e-12);
    UNIT_REL(m->x[p->e1], span[1] * alu.length, 1e-12);
    /* u_c only at nodes touching the patch */
    int with_uc = 0;
    for (int i = 0; i <= m->ne; i++)
        with_uc += m->dof[i * HDA_NSLOT + HDA_SLOT(uc)] >= 0;
    CU_ASSERT_EQUAL(with_uc, p->e1 - p->e0 + 1);
    CU_ASSERT_EQUAL(m->ndof, 3 * m->ne + 3 - 3 + with_uc); /* clamped root: 3 fixed */
    CU_ASSERT_EQUAL(m->kd, 7);
    hda_model_free(m);
}

int main(void)
{
    static const unit_test tests[] = {
        {"element matrices symmetric", test_element_symmetric},
        {"free-free K null space: 2 bending + 1 axial", test_free_free_null_space},
        {"beta L for five boundary pairs at 60 elements", test_five_boundary_pairs},
        {"roller ends: beta L, rigid modes, the pinned twin", test_roller_ends},
        {"rigid modes of a slender strip stay rigid", test_slender_rigid_modes},
        {"h^4 convergence", test_h4_convergence},
        {"first frequency within 1e-6 from 60 to 800 elements", test_first_frequency_fine_meshes},
        {"static tip receptance", test_static_receptance},
        {"complex symmetric LDL^T equals zgbsv", test_zsbtrf_matches_zgbsv},
        {"zero pivot reported", test_zsbtrf_zero_pivot},
        {"AVX band kernels give the portable loops' bits", test_band_simd_same_bits},
        {"property: Lanczos modes against a dense solve, every pair of ends",
         test_lanczos_against_dense},
        {"cantilever lobes against analytic curvature", test_cantilever_lobes},
        {"mesh snaps patch ends and u_c only where used", test_mesh_snaps_patch_ends},
        {NULL, NULL}};
    return unit_run("beam", tests);
}
