/* Complex frequency response: a complex symmetric band LDL^T of
 * K(f) - omega^2 M per frequency (banded LU with pivoting as fallback), with
 * active loops added by Sherman-Morrison-Woodbury on an m x m system. */
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "internal.h"

struct hda_frf_ws {
    const hda_model *m;
    int n, kd;
    double complex *K0;  /* sum of the frequency-independent terms, 'U' band */
    int *vary;           /* indices of the terms that depend on frequency */
    int nvary;
    double complex *Z;   /* (kd + 1) x n, 'U' band */
    double complex *G;   /* (3 kd + 1) x n for the LU fallback */
    int *ipiv;
    double complex *Y;   /* n x nloop: Z^-1 B_i */
    double complex *S;   /* nloop x nloop */
    double complex *c;   /* nloop */
    int *spiv;
};

int hda_frf_ws_new(const hda_model *m, hda_frf_ws **out)
{
    *out = NULL;
    hda_frf_ws *ws = calloc(1, sizeof *ws);
    if (!ws)
        return hda_error(HDA_ENOMEM, "out of memory for the FRF workspace");
    const int n = m->ndof, kd = m->kd, nl = m->nloop;
    ws->m = m;
    ws->n = n;
    ws->kd = kd;
    ws->Z = malloc((size_t)(kd + 1) * n * sizeof *ws->Z);
    ws->Y = malloc((size_t)n * (nl + 1) * sizeof *ws->Y);
    ws->S = malloc((size_t)(nl * nl + 1) * sizeof *ws->S);
    ws->c = malloc((size_t)(nl + 1) * sizeof *ws->c);
    ws->spiv = malloc((size_t)(nl + 1) * sizeof *ws->spiv);
    const size_t len = (size_t)(kd + 1) * n;
    ws->K0 = calloc(len, sizeof *ws->K0);
    ws->vary = malloc((size_t)(m->nterm + 1) * sizeof *ws->vary);
    if (!ws->Z || !ws->Y || !ws->S || !ws->c || !ws->spiv || !ws->K0 || !ws->vary) {
        hda_frf_ws_free(ws);
        return hda_error(HDA_ENOMEM, "out of memory for the FRF workspace");
    }
    /* Terms whose modulus is the same at three frequencies decades apart are
     * constant (elastic layers, constant cores): summed once here, so a
     * frequency step re-weights only the frequency-dependent ones. */
    for (int t = 0; t < m->nterm; t++) {
        int constant;
        double complex a;
        hda_term_constant(m, t, &constant, &a);
        if (!constant) {
            ws->vary[ws->nvary++] = t;
            continue;
        }
        for (size_t k = 0; k < len; k++)
            ws->K0[k] += a * m->term[t].S.ab[k];
    }
    *out = ws;
    return HDA_OK;
}

/* Z = K(f) - omega^2 M from the constant sum and the varying terms. */
static int dynamic_stiffness(hda_frf_ws *ws, double f_hz)
{
    const hda_model *m = ws->m;
    const size_t len = (size_t)(ws->kd + 1) * ws->n;
    const double w2 = 4 * M_PI * M_PI * f_hz * f_hz;
    for (size_t k = 0; k < len; k++)
        ws->Z[k] = ws->K0[k] - w2 * m->M.ab[k];
    for (int v = 0; v < ws->nvary; v++) {
        const hda_term *tm = &m->term[ws->vary[v]];
        double complex mod;
        int rc = tm->modulus(tm->data, f_hz, m->temperature, &mod);
        if (rc)
            return rc;
        for (size_t k = 0; k < len; k++)
            ws->Z[k] += mod * tm->S.ab[k];
    }
    return HDA_OK;
}

const double complex *hda_frf_ws_constant(const hda_frf_ws *ws, const int **vary, int *nvary)
{
    *vary = ws->vary;
    *nvary = ws->nvary;
    return ws->K0;
}

void hda_frf_ws_free(hda_frf_ws *ws)
{
    if (!ws)
        return;
    free(ws->Z);
    free(ws->K0);
    free(ws->vary);
    free(ws->G);
    free(ws->ipiv);
    free(ws->Y);
    free(ws->S);
    free(ws->c);
    free(ws->spiv);
    free(ws);
}

/* Banded LU with partial pivoting of the matrix held in ws->Z, used when the
 * pivot-free LDL^T meets a vanishing pivot.  Leaves ws->Z untouched. */
static int lu_factor(hda_frf_ws *ws)
{
    const int n = ws->n, kd = ws->kd, ldg = 3 * kd + 1;
    if (!ws->G) {
        ws->G = malloc((size_t)ldg * n * sizeof *ws->G);
        ws->ipiv = malloc((size_t)n * sizeof *ws->ipiv);
        if (!ws->G || !ws->ipiv)
            return hda_error(HDA_ENOMEM, "out of memory for the banded LU");
    }
    memset(ws->G, 0, (size_t)ldg * n * sizeof *ws->G);
    for (int j = 0; j < n; j++)
        for (int i = j - kd > 0 ? j - kd : 0; i <= j; i++) {
            double complex a = ws->Z[kd + i - j + (size_t)j * (kd + 1)];
            ws->G[2 * kd + i - j + (size_t)j * ldg] = a; /* A(i, j) */
            ws->G[2 * kd + j - i + (size_t)i * ldg] = a; /* A(j, i) */
        }
    int info = LAPACKE_zgbtrf_work(LAPACK_COL_MAJOR, n, n, kd, kd, (lapack_complex_double *)ws->G, ldg,
                              ws->ipiv);
    return info ? hda_error(HDA_ENUMERIC, "the dynamic stiffness is singular (undamped "
                            "resonance hit exactly?)") : HDA_OK;
}

int hda_frf_solve(hda_frf_ws *ws, double f_hz, int closed_loop, const double complex *F,
                  double complex *u)
{
    const hda_model *m = ws->m;
    const int n = ws->n, kd = ws->kd;
    const double w = 2 * M_PI * f_hz;
    int rc = dynamic_stiffness(ws, f_hz);
    if (rc)
        return rc;
    const int nl = closed_loop ? m->nloop : 0;
    /* Right-hand sides: F, then each loop's B. */
    if (u != F)
        memcpy(u, F, (size_t)n * sizeof *u);
    for (int l = 0; l < nl; l++)
        for (int i = 0; i < n; i++)
            ws->Y[(size_t)l * n + i] = m->loop[l].B[i];
    int use_lu = 0;
    rc = hda_zsbtrf(n, kd, ws->Z);
    if (rc) {
        /* The LDL^T overwrote Z; rebuild it and factor with pivoting. */
        hda_error_clear();
        if ((rc = dynamic_stiffness(ws, f_hz)) || (rc = lu_factor(ws)))
            return rc;
        use_lu = 1;
    }
    if (use_lu) {
        LAPACKE_zgbtrs_work(LAPACK_COL_MAJOR, 'N', n, kd, kd, 1, (lapack_complex_double *)ws->G,
                       3 * kd + 1, ws->ipiv, (lapack_complex_double *)u, n);
        if (nl)
            LAPACKE_zgbtrs_work(LAPACK_COL_MAJOR, 'N', n, kd, kd, nl, (lapack_complex_double *)ws->G,
                           3 * kd + 1, ws->ipiv, (lapack_complex_double *)ws->Y, n);
    } else if (nl) {
        /* One call for all right-hand sides, u behind the loops' columns,
         * so that hda_zsbtrs can take them two at a time. */
        memcpy(ws->Y + (size_t)nl * n, u, (size_t)n * sizeof *u);
        hda_zsbtrs(n, kd, ws->Z, nl + 1, ws->Y);
        memcpy(u, ws->Y + (size_t)nl * n, (size_t)n * sizeof *u);
    } else {
        hda_zsbtrs(n, kd, ws->Z, 1, u);
    }
    if (nl == 0)
        return HDA_OK;
    /* (Z - sum g_i B_i C_i^T) u = F:  u = u0 + Y c,  (I - G C^T Y) c = G C^T u0. */
    for (int i = 0; i < nl; i++) {
        double complex g;
        if ((rc = m->loop[i].gain(m->loop[i].data, w, &g)))
            return rc;
        const double *C = m->loop[i].C;
        double complex cu = 0;
        for (int k = 0; k < n; k++)
            cu += C[k] * u[k];
        ws->c[i] = g * cu;
        for (int j = 0; j < nl; j++) {
            double complex cy = 0;
            const double complex *y = ws->Y + (size_t)j * n;
            for (int k = 0; k < n; k++)
                cy += C[k] * y[k];
            ws->S[i + (size_t)j * nl] = (i == j ? 1.0 : 0.0) - g * cy;
        }
    }
    int info = LAPACKE_zgesv_work(LAPACK_COL_MAJOR, nl, 1, (lapack_complex_double *)ws->S, nl,
                             ws->spiv, (lapack_complex_double *)ws->c, nl);
    if (info)
        return hda_error(HDA_ENUMERIC, "the closed loop is singular at %.6g Hz", f_hz);
    for (int j = 0; j < nl; j++) {
        const double complex *y = ws->Y + (size_t)j * n;
        for (int k = 0; k < n; k++)
            u[k] += y[k] * ws->c[j];
    }
    return HDA_OK;
}

int hda_frf_point(const hda_model *m, int closed_loop, double x_in, double x_out, int nf,
                  const double *f_hz, double complex *H)
{
    const int n = m->ndof;
    hda_frf_ws *ws;
    int rc = hda_frf_ws_new(m, &ws);
    if (rc)
        return rc;
    double *F = malloc((size_t)n * sizeof *F), *r = malloc((size_t)n * sizeof *r);
    double complex *u = malloc((size_t)n * sizeof *u);
    if (!F || !r || !u) {
        rc = hda_error(HDA_ENOMEM, "out of memory for the FRF");
        goto done;
    }
    hda_model_point_force(m, x_in, F);
    hda_model_point_output(m, x_out, r);
    for (int k = 0; k < nf && !rc; k++) {
        for (int i = 0; i < n; i++)
            u[i] = F[i];
        rc = hda_frf_solve(ws, f_hz[k], closed_loop, u, u);
        if (!rc) {
            double complex h = 0;
            for (int i = 0; i < n; i++)
                h += r[i] * u[i];
            H[k] = h;
        }
    }
done:
    free(F);
    free(r);
    free(u);
    hda_frf_ws_free(ws);
    return rc;
}
