/* A reduced model of one receptance over a band: the Galerkin projection of
 * K(f) - omega^2 M - sum g_i B_i C_i^T onto full solutions at a few
 * frequencies (snapshots), exact at each of them, for loss.c's search. */
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "internal.h"

/* The test space is the basis itself, unconjugated (V^T A V), as K - omega^2
 * M is complex symmetric.  k x k blocks are stored with leading dimension
 * kmax. */
struct hda_frf_rom {
    const hda_model *m;
    hda_frf_ws *ws;
    int n, closed, nl, k, kmax;
    const double *F, *r;
    const int *vary;     /* the terms whose modulus depends on frequency */
    int nvary;
    const double complex *K0; /* (kd + 1) x n, 'U' band: the constant terms' sum */
    double complex *V;   /* n x kmax: orthonormal basis of the snapshots */
    double complex *K0r; /* the constant terms, projected */
    double complex *Sr;  /* nvary blocks: each varying term's S, projected */
    double complex *Mr;  /* M, projected */
    double complex *Br, *Cr; /* nl x kmax: V^T B_i and C_i^T V */
    double complex *Fr, *rr; /* kmax: V^T F and r^T V */
    double complex *A, *x, *u; /* the reduced solve's matrix and vector, a full solve */
    double *re, *im, *yr, *yi; /* n each: a real band matrix's product */
    int *piv;
};

void hda_frf_rom_free(hda_frf_rom *rom)
{
    if (!rom)
        return;
    hda_frf_ws_free(rom->ws);
    free(rom->V);
    free(rom->K0r);
    free(rom->Sr);
    free(rom->Mr);
    free(rom->Br);
    free(rom->Cr);
    free(rom->Fr);
    free(rom->rr);
    free(rom->A);
    free(rom->x);
    free(rom->u);
    free(rom->re);
    free(rom->piv);
    free(rom);
}

int hda_frf_rom_new(const hda_model *m, int closed_loop, const double *F, const double *r,
                    int kmax, hda_frf_rom **out)
{
    *out = NULL;
    hda_frf_rom *rom = calloc(1, sizeof *rom);
    if (!rom)
        return hda_error(HDA_ENOMEM, "out of memory for the reduced receptance");
    const int n = m->ndof, nl = closed_loop ? m->nloop : 0;
    const size_t kk = (size_t)kmax * kmax;
    *rom = (hda_frf_rom){.m = m, .n = n, .closed = closed_loop, .nl = nl, .kmax = kmax,
                         .F = F, .r = r};
    rom->V = malloc((size_t)n * kmax * sizeof *rom->V);
    rom->K0r = calloc(kk, sizeof *rom->K0r);
    rom->Mr = calloc(kk, sizeof *rom->Mr);
    rom->Br = calloc((size_t)(nl + 1) * kmax, sizeof *rom->Br);
    rom->Cr = calloc((size_t)(nl + 1) * kmax, sizeof *rom->Cr);
    rom->Fr = calloc((size_t)kmax, sizeof *rom->Fr);
    rom->rr = calloc((size_t)kmax, sizeof *rom->rr);
    rom->A = malloc(kk * sizeof *rom->A);
    rom->x = malloc((size_t)kmax * sizeof *rom->x);
    rom->u = malloc((size_t)n * sizeof *rom->u);
    rom->re = malloc(4 * (size_t)n * sizeof *rom->re);
    rom->piv = malloc((size_t)kmax * sizeof *rom->piv);
    if (!rom->V || !rom->K0r || !rom->Mr || !rom->Br ||
        !rom->Cr || !rom->Fr || !rom->rr || !rom->A || !rom->x || !rom->u || !rom->re ||
        !rom->piv) {
        hda_frf_rom_free(rom);
        return hda_error(HDA_ENOMEM, "out of memory for the reduced receptance");
    }
    rom->im = rom->re + n;
    rom->yr = rom->im + n;
    rom->yi = rom->yr + n;
    int rc = hda_frf_ws_new(m, &rom->ws);
    if (rc) {
        hda_frf_rom_free(rom);
        return rc;
    }
    /* The constant terms are projected as the one matrix frf.c sums. */
    rom->K0 = hda_frf_ws_constant(rom->ws, &rom->vary, &rom->nvary);
    rom->Sr = calloc(kk * (rom->nvary + 1), sizeof *rom->Sr);
    if (!rom->Sr) {
        hda_frf_rom_free(rom);
        return hda_error(HDA_ENOMEM, "out of memory for the reduced receptance");
    }
    *out = rom;
    return HDA_OK;
}

/* Row and column k of the reduced matrix P from y = A v, v = V_k the new
 * basis vector and A symmetric: P(j, k) = P(k, j) += V_j^T y for j <= k. */
static void project(hda_frf_rom *rom, const double complex *y, double complex *P)
{
    const int n = rom->n, k = rom->k, ld = rom->kmax;
    for (int j = 0; j <= k; j++) {
        const double complex *vj = rom->V + (size_t)j * n;
        double complex s = 0;
        for (int i = 0; i < n; i++)
            s += vj[i] * y[i];
        P[j + (size_t)k * ld] += s;
        if (j < k)
            P[k + (size_t)j * ld] += s;
    }
}

/* y = A v for a real symmetric band matrix A and v = V_k, whose parts are
 * in rom->re and rom->im. */
static void band_times(hda_frf_rom *rom, const hda_band *A, double complex *y)
{
    hda_band_symv(A, rom->re, rom->yr);
    hda_band_symv(A, rom->im, rom->yi);
    for (int i = 0; i < rom->n; i++)
        y[i] = rom->yr[i] + I * rom->yi[i];
}

/* y = K0 v for the complex symmetric band K0 ('U' layout). */
static void k0_times(const hda_frf_rom *rom, const double complex *v, double complex *y)
{
    const int n = rom->n, kd = rom->m->kd, ld = kd + 1;
    for (int i = 0; i < n; i++)
        y[i] = 0;
    for (int j = 0; j < n; j++) {
        const double complex *col = rom->K0 + (size_t)j * ld + kd - j;
        double complex s = 0;
        for (int i = j - kd > 0 ? j - kd : 0; i < j; i++) {
            s += col[i] * v[i];
            y[i] += col[i] * v[j];
        }
        y[j] += s + col[j] * v[j];
    }
}

int hda_frf_rom_add(hda_frf_rom *rom, double f_hz, double complex *h_full, int *added)
{
    const hda_model *m = rom->m;
    const int n = rom->n;
    double complex *u = rom->u;
    *added = 0;
    for (int i = 0; i < n; i++)
        u[i] = rom->F[i];
    int rc = hda_frf_solve(rom->ws, f_hz, rom->closed, u, u);
    if (rc)
        return rc;
    double complex h = 0;
    for (int i = 0; i < n; i++)
        h += rom->r[i] * u[i];
    *h_full = h;
    if (rom->k == rom->kmax)
        return HDA_OK;
    /* Classical Gram-Schmidt twice against the basis (orthonormal in the
     * Hermitian product, which keeps the reduced matrix well scaled); a
     * solution the basis already holds to round-off adds nothing. */
    double norm0 = 0;
    for (int i = 0; i < n; i++)
        norm0 += creal(u[i] * conj(u[i]));
    norm0 = sqrt(norm0);
    for (int pass = 0; pass < 2; pass++)
        for (int j = 0; j < rom->k; j++) {
            const double complex *vj = rom->V + (size_t)j * n;
            double complex c = 0;
            for (int i = 0; i < n; i++)
                c += conj(vj[i]) * u[i];
            for (int i = 0; i < n; i++)
                u[i] -= c * vj[i];
        }
    double norm = 0;
    for (int i = 0; i < n; i++)
        norm += creal(u[i] * conj(u[i]));
    norm = sqrt(norm);
    if (!(norm > 1e-12 * norm0))
        return HDA_OK;
    const int k = rom->k, ld = rom->kmax;
    double complex *v = rom->V + (size_t)k * n;
    for (int i = 0; i < n; i++) {
        v[i] = u[i] / norm;
        rom->re[i] = creal(v[i]);
        rom->im[i] = cimag(v[i]);
    }
    const size_t kk = (size_t)ld * ld;
    double complex *y = u; /* u is spent */
    k0_times(rom, v, y);
    project(rom, y, rom->K0r);
    for (int iv = 0; iv < rom->nvary; iv++) {
        band_times(rom, &m->term[rom->vary[iv]].S, y);
        project(rom, y, rom->Sr + kk * iv);
    }
    band_times(rom, &m->M, y);
    project(rom, y, rom->Mr);
    double complex fr = 0, rr = 0;
    for (int i = 0; i < n; i++) {
        fr += v[i] * rom->F[i];
        rr += rom->r[i] * v[i];
    }
    rom->Fr[k] = fr;
    rom->rr[k] = rr;
    for (int l = 0; l < rom->nl; l++) {
        double complex b = 0, c = 0;
        for (int i = 0; i < n; i++) {
            b += v[i] * m->loop[l].B[i];
            c += m->loop[l].C[i] * v[i];
        }
        rom->Br[l + (size_t)k * rom->nl] = b;
        rom->Cr[l + (size_t)k * rom->nl] = c;
    }
    rom->k++;
    *added = 1;
    return HDA_OK;
}

int hda_frf_rom_eval(hda_frf_rom *rom, double f_hz, double complex *h)
{
    const hda_model *m = rom->m;
    const int k = rom->k, ld = rom->kmax;
    const size_t kk = (size_t)ld * ld;
    if (k == 0)
        return hda_error(HDA_EINPUT, "the reduced receptance has no snapshot yet");
    const double w = 2 * M_PI * f_hz, w2 = w * w;
    double complex *A = rom->A;
    for (int j = 0; j < k; j++)
        for (int i = 0; i < k; i++)
            A[i + (size_t)j * k] = rom->K0r[i + (size_t)j * ld] - w2 * rom->Mr[i + (size_t)j * ld];
    for (int v = 0; v < rom->nvary; v++) {
        const hda_term *tm = &m->term[rom->vary[v]];
        double complex mod;
        int rc = tm->modulus(tm->data, f_hz, m->temperature, &mod);
        if (rc)
            return rc;
        const double complex *S = rom->Sr + kk * v;
        for (int j = 0; j < k; j++)
            for (int i = 0; i < k; i++)
                A[i + (size_t)j * k] += mod * S[i + (size_t)j * ld];
    }
    for (int l = 0; l < rom->nl; l++) {
        double complex g;
        int rc = m->loop[l].gain(m->loop[l].data, w, &g);
        if (rc)
            return rc;
        for (int j = 0; j < k; j++) {
            const double complex gc = g * rom->Cr[l + (size_t)j * rom->nl];
            for (int i = 0; i < k; i++)
                A[i + (size_t)j * k] -= rom->Br[l + (size_t)i * rom->nl] * gc;
        }
    }
    memcpy(rom->x, rom->Fr, (size_t)k * sizeof *rom->x);
    int info = LAPACKE_zgesv_work(LAPACK_COL_MAJOR, k, 1, (lapack_complex_double *)A, k,
                                  rom->piv, (lapack_complex_double *)rom->x, k);
    if (info)
        return hda_error(HDA_ENUMERIC, "the reduced receptance is singular at %.6g Hz", f_hz);
    double complex s = 0;
    for (int i = 0; i < k; i++)
        s += rom->rr[i] * rom->x[i];
    *h = s;
    return HDA_OK;
}

int hda_frf_rom_size(const hda_frf_rom *rom) { return rom->k; }
