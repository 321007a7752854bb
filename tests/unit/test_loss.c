/* Loss factors of a beam with a uniform structural loss factor, where all
 * three methods have the exact answer eta_b (stiffness-proportional damping). */
#include <complex.h>
#include <string.h>
#include <lapacke.h>
#include "hda/hda.h"
#include "../../core/src/internal.h"
#include "unit.h"

static hda_model *damped_cantilever(double eta, int ne)
{
    hda_beam b = {0.2868, 0.040, 0.002, 70e9, 2700, eta, {HDA_BC_CLAMPED, HDA_BC_FREE},
                  HDA_CLAMP_BASE};
    hda_model *m = NULL;
    CU_ASSERT_FATAL(hda_model_new(&b, 293.15, &m) == HDA_OK);
    CU_ASSERT_FATAL(hda_model_mesh(m, ne) == HDA_OK);
    CU_ASSERT_FATAL(hda_model_assemble(m) == HDA_OK);
    return m;
}

static void test_three_ways_agree(void)
{
    const double eta_b = 0.0237;
    hda_model *m = damped_cantilever(eta_b, 60);
    double *phi = malloc((size_t)m->ndof * sizeof *phi);
    for (int r = 1; r <= 3; r++) {
        double f, eta_mse, eta_c, fc, frac[1];
        CU_ASSERT_FATAL(hda_mode_at_own_frequency(m, r, 0, &f, phi) == HDA_OK);
        CU_ASSERT(hda_loss_mse(m, f, phi, &eta_mse, frac) == HDA_OK);
        UNIT_REL(eta_mse, eta_b, 1e-12);
        UNIT_REL(frac[0], 1.0, 1e-12);
        CU_ASSERT(hda_loss_complex(m, f, phi, &fc, &eta_c, NULL) == HDA_OK);
        UNIT_REL(eta_c, eta_b, 1e-9);
        /* undamped frequency f; damped Re lambda equals omega^2: same f */
        UNIT_REL(fc, f, 1e-9);
        hda_half_power hp;
        CU_ASSERT(hda_loss_half_power(m, 0, 0.02 * 0.2868, 0.2868, f / 1.5, f * 1.5, &hp) == HDA_OK);
        /* for hysteretic damping the half-power width is eta to O(eta^2) */
        UNIT_REL(hp.eta, eta_b, 0.01);
        UNIT_REL(hp.f_peak, f, 1e-3);
        CU_ASSERT(hp.evaluations < 250);
    }
    free(phi);
    hda_model_free(m);
}

static void test_half_power_errors(void)
{
    hda_model *m = damped_cantilever(0.01, 30);
    hda_half_power hp;
    /* a band between modes holds no peak */
    CU_ASSERT(hda_loss_half_power(m, 0, 0.0057, 0.2868, 40, 90, &hp) == HDA_ENUMERIC);
    CU_ASSERT(strstr(hda_errmsg(), "no resonance peak") != NULL);
    CU_ASSERT(hda_loss_half_power(m, 0, 0.0057, 0.2868, 90, 40, &hp) == HDA_EINPUT);
    /* a band too narrow to hold the half-power points */
    CU_ASSERT(hda_loss_half_power(m, 0, 0.0057, 0.2868, 19.9, 20.15, &hp) == HDA_ENUMERIC);
    hda_model_free(m);
}

/* A loss factor found leaves the caller's error state alone, whether the
 * reduced search stood or the full one decided (a sharp peak's); a band
 * without a peak reports the full search's sentence. */
static void test_half_power_keeps_error_state(void)
{
    const double etas[] = {0.02, 1e-4};
    for (int k = 0; k < 2; k++) {
        hda_model *m = damped_cantilever(etas[k], 30);
        double *phi = malloc((size_t)m->ndof * sizeof *phi), f;
        CU_ASSERT_FATAL(hda_mode_at_own_frequency(m, 1, 0, &f, phi) == HDA_OK);
        hda_half_power hp;
        hda_error(HDA_EINPUT, "an earlier failure");
        CU_ASSERT_EQUAL(hda_loss_half_power(m, 0, 0.0057, 0.2868, f / 1.5, f * 1.5, &hp), HDA_OK);
        CU_ASSERT_STRING_EQUAL(hda_errmsg(), "an earlier failure");
        CU_ASSERT_EQUAL(hda_errstatus(), HDA_EINPUT);
        hda_error_clear();
        CU_ASSERT_EQUAL(hda_loss_half_power(m, 0, 0.0057, 0.2868, 40, 90, &hp), HDA_ENUMERIC);
        CU_ASSERT(strstr(hda_errmsg(), "no resonance peak inside 40-90 Hz") != NULL);
        free(phi);
        hda_model_free(m);
    }
}

static void test_energy_ratio_bare(void)
{
    hda_model *m = damped_cantilever(0.01, 20);
    double *phi = malloc((size_t)m->ndof * sizeof *phi), f, ratio = -1;
    CU_ASSERT_FATAL(hda_mode_at_own_frequency(m, 1, 0, &f, phi) == HDA_OK);
    CU_ASSERT(hda_energy_ratio(m, f, phi, &ratio) == HDA_OK);
    CU_ASSERT_EQUAL(ratio, 0.0); /* the base is no damping layer */
    free(phi);
    hda_model_free(m);
}

/* A constant complex gain, for the loop test. */
static int const_gain(void *data, double omega, double complex *g)
{
    *g = *(const double complex *)data * (1.0 + 1e-3 * omega);
    return HDA_OK;
}

/* Two rank-one loops coupling distant DOFs, solved by Woodbury, against a
 * dense solve of the same matrix. */
static void test_woodbury_equals_dense(void)
{
    hda_model *m = damped_cantilever(0.01, 12);
    const int n = m->ndof, kd = m->kd;
    double *B1 = calloc((size_t)n, sizeof *B1), *C1 = calloc((size_t)n, sizeof *C1);
    double *B2 = calloc((size_t)n, sizeof *B2), *C2 = calloc((size_t)n, sizeof *C2);
    B1[1] = 0.7; B1[n - 2] = -0.4; C1[4] = 1.3e2; C1[n - 1] = 2.2e1;
    B2[7] = 1.1; C2[10] = -0.9e2; C2[2] = 0.3e2;
    double complex g1 = 3.0e3 + 1.0e3 * I, g2 = -2.0e3 + 0.5e3 * I;
    CU_ASSERT_FATAL(hda_model_add_loop(m, -1, B1, C1, const_gain, &g1) == HDA_OK);
    CU_ASSERT_FATAL(hda_model_add_loop(m, -1, B2, C2, const_gain, &g2) == HDA_OK);
    CU_ASSERT(hda_model_add_loop(m, -1, B2, C2, NULL, &g2) == HDA_EINPUT);
    hda_frf_ws *ws;
    CU_ASSERT_FATAL(hda_frf_ws_new(m, &ws) == HDA_OK);
    double complex *F = malloc((size_t)n * sizeof *F), *u = malloc((size_t)n * sizeof *u);
    double complex *Zb = malloc((size_t)(kd + 1) * n * sizeof *Zb);
    double complex *A = calloc((size_t)n * n, sizeof *A);
    int *piv = malloc((size_t)n * sizeof *piv);
    const double freqs[] = {7.3, 130.0, 512.5};
    for (int k = 0; k < 3; k++) {
        const double f = freqs[k], w = 2 * M_PI * f;
        for (int i = 0; i < n; i++)
            F[i] = cos(0.3 * i) + 0.2 * I * sin(0.7 * i);
        CU_ASSERT_FATAL(hda_frf_solve(ws, f, 1, F, u) == HDA_OK);
        /* dense (K - w^2 M - g1 B1 C1^T - g2 B2 C2^T) x = F */
        CU_ASSERT(hda_model_stiffness_complex(m, f, Zb) == HDA_OK);
        memset(A, 0, (size_t)n * n * sizeof *A); /* zgesv left its factors here */
        for (int j = 0; j < n; j++)
            for (int i = j - kd > 0 ? j - kd : 0; i <= j; i++) {
                double complex a = Zb[kd + i - j + j * (kd + 1)] - w * w * m->M.ab[kd + i - j + j * (kd + 1)];
                A[i + j * n] = A[j + i * n] = a;
            }
        double complex G1, G2;
        const_gain(&g1, w, &G1);
        const_gain(&g2, w, &G2);
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n; j++)
                A[i + j * n] -= G1 * B1[i] * C1[j] + G2 * B2[i] * C2[j];
        double complex *x = malloc((size_t)n * sizeof *x);
        for (int i = 0; i < n; i++)
            x[i] = cos(0.3 * i) + 0.2 * I * sin(0.7 * i);
        CU_ASSERT(LAPACKE_zgesv(LAPACK_COL_MAJOR, n, 1, (lapack_complex_double *)A, n, piv,
                                (lapack_complex_double *)x, n) == 0);
        double err = 0, nrm = 0;
        for (int i = 0; i < n; i++) {
            err = fmax(err, cabs(u[i] - x[i]));
            nrm = fmax(nrm, cabs(x[i]));
        }
        if (!(err <= 1e-10 * nrm))
            fprintf(stderr, "  f = %g: Woodbury vs dense %.3g relative\n", f, err / nrm);
        CU_ASSERT(err <= 1e-10 * nrm);
        /* the loops matter: the open-loop answer differs */
        double complex *v = malloc((size_t)n * sizeof *v);
        CU_ASSERT(hda_frf_solve(ws, f, 0, F, v) == HDA_OK);
        double diff = 0;
        for (int i = 0; i < n; i++)
            diff = fmax(diff, cabs(v[i] - x[i]));
        CU_ASSERT(diff > 1e-6 * nrm);
        free(v);
        free(x);
    }
    free(F); free(u); free(Zb); free(A); free(piv);
    free(B1); free(C1); free(B2); free(C2);
    hda_frf_ws_free(ws);
    hda_model_free(m);
}

/* The reduced receptance (core/src/frf_rom.c): exact at every snapshot,
 * open loop and with a loop closed; a frequency already held adds
 * nothing; a basis grown to its size adds nothing more; no snapshot, no
 * value. */
static void test_reduced_receptance(void)
{
    hda_model *m = damped_cantilever(0.02, 40);
    const int n = m->ndof;
    /* a loop from the deflection at 0.15 m to a force at 0.25 m */
    double *B = calloc((size_t)n, sizeof *B), *C = calloc((size_t)n, sizeof *C);
    hda_model_point_force(m, 0.25, B);
    hda_model_point_output(m, 0.15, C);
    double complex g = 300.0 + 100.0 * I;
    CU_ASSERT_FATAL(hda_model_add_loop(m, -1, B, C, const_gain, &g) == HDA_OK);
    double *F = calloc((size_t)n, sizeof *F), *r = calloc((size_t)n, sizeof *r);
    hda_model_point_force(m, 0.1, F);
    hda_model_point_output(m, 0.2868, r);
    const double freqs[] = {12.0, 20.5, 31.0, 95.0, 20.5};
    /* the loop matters */
    double complex ho, hc;
    CU_ASSERT_FATAL(hda_frf_point(m, 0, 0.1, 0.2868, 1, &freqs[1], &ho) == HDA_OK);
    CU_ASSERT_FATAL(hda_frf_point(m, 1, 0.1, 0.2868, 1, &freqs[1], &hc) == HDA_OK);
    CU_ASSERT(cabs(hc - ho) > 0.1 * cabs(ho));
    for (int closed = 0; closed <= 1; closed++) {
        hda_frf_rom *rom;
        CU_ASSERT_FATAL(hda_frf_rom_new(m, closed, F, r, 4, &rom) == HDA_OK);
        double complex h, hr;
        int added;
        CU_ASSERT_EQUAL(hda_frf_rom_eval(rom, 20.0, &h), HDA_EINPUT);
        hda_error_clear();
        for (int k = 0; k < 5; k++) {
            CU_ASSERT_EQUAL_FATAL(hda_frf_rom_add(rom, freqs[k], &h, &added), HDA_OK);
            /* the fifth repeats the second; the basis has room for four */
            CU_ASSERT_EQUAL(added, k < 4);
            CU_ASSERT_EQUAL(hda_frf_rom_size(rom), k < 4 ? k + 1 : 4);
            double complex want;
            CU_ASSERT_FATAL(hda_frf_point(m, closed, 0.1, 0.2868, 1, &freqs[k], &want) == HDA_OK);
            CU_ASSERT(cabs(h - want) <= 1e-12 * cabs(want));
            for (int j = 0; j <= (k < 4 ? k : 3); j++) {
                CU_ASSERT_FATAL(hda_frf_rom_eval(rom, freqs[j], &hr) == HDA_OK);
                CU_ASSERT_FATAL(hda_frf_point(m, closed, 0.1, 0.2868, 1, &freqs[j], &want) ==
                                HDA_OK);
                if (!(cabs(hr - want) <= 1e-8 * cabs(want)))
                    fprintf(stderr, "  closed %d: snapshot %g Hz off by %.3g\n", closed,
                            freqs[j], cabs(hr - want) / cabs(want));
                CU_ASSERT(cabs(hr - want) <= 1e-8 * cabs(want));
            }
        }
        hda_frf_rom_free(rom);
    }
    hda_frf_rom_free(NULL);
    free(B);
    free(C);
    free(F);
    free(r);
    hda_model_free(m);
}

int main(void)
{
    static const unit_test tests[] = {
        {"MSE, complex and half-power equal eta_b", test_three_ways_agree},
        {"half-power errors", test_half_power_errors},
        {"a loss factor found keeps the error state", test_half_power_keeps_error_state},
        {"energy ratio of a bare beam", test_energy_ratio_bare},
        {"Woodbury closed loop equals a dense solve", test_woodbury_equals_dense},
        {"the reduced receptance is exact at its snapshots", test_reduced_receptance},
        {NULL, NULL}};
    return unit_run("loss", tests);
}
