/* The plugin's small linear algebra, through LAPACKE: eigenvalues of the
 * closed-loop state matrix, the m x m loop system (inline when small), and
 * the banded Cholesky of the static correction. */
#include <lapacke.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include "active.h"

/* ---- Eigenvalues of a small real matrix ---------------------------------
 * The closed-loop state matrices are 20 to 40 square and tuning asks for
 * their poles about a thousand times a design.  LAPACK's dgeev spends most
 * of such a call outside the arithmetic (dlarfg, dnrm2, dlapy2 and dlamch,
 * called per 3-element reflector): about 1.1 million instructions at
 * n = 25.  The same three steps written out (balancing, Householder
 * reduction to Hessenberg form, the Francis double-shift QR iteration on
 * the active window only, as dgeev does for eigenvalues alone) take a
 * quarter of that; dgeev stays the fallback should the iteration not
 * converge, and the test compares the two. */

#define PZ_QR_EIGENVALUES qr_portable
#define PZ_QR_LINKAGE static
#include "qr.h"

/* Whether pz_eig runs qr_avx.c's copy: on a CPU with AVX unless the
 * environment sets HDA_NO_AVX; found once (pthread_once, so that the
 * workers of hda design -j read it after it was written), reset only by
 * tests. */
static int qr_simd;
static pthread_once_t qr_simd_once = PTHREAD_ONCE_INIT;

static int cpu_avx(void)
{
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx") != 0;
#else
    return 0;
#endif
}

static void qr_simd_init(void) { qr_simd = !getenv("HDA_NO_AVX") && cpu_avx(); }

int pz_eig_simd(int enabled)
{
    pthread_once(&qr_simd_once, qr_simd_init);
    if (enabled >= 0)
        qr_simd = enabled && cpu_avx();
    return qr_simd;
}

static int eig_lapack(int n, double *A, double complex *lambda)
{
    double *wr = malloc(2 * (size_t)n * sizeof *wr);
    if (!wr)
        return pz_host->error(HDA_ENOMEM, "out of memory for a %d x %d eigenproblem", n, n);
    double *wi = wr + n;
    int info = LAPACKE_dgeev(LAPACK_COL_MAJOR, 'N', 'N', n, A, n, wr, wi, NULL, 1, NULL, 1);
    for (int i = 0; i < n && info == 0; i++)
        lambda[i] = wr[i] + I * wi[i];
    free(wr);
    return info ? pz_host->error(HDA_ENUMERIC, "the QR iteration for %d closed-loop poles did not "
                                 "converge (dgeev info %d)", n, info)
                : HDA_OK;
}

int pz_eig(int n, double *A, double complex *lambda)
{
    if (n <= 0)
        return HDA_OK;
    for (size_t k = 0; k < (size_t)n * n; k++)
        if (!isfinite(A[k]))
            return pz_host->error(HDA_ENUMERIC, "the closed-loop state matrix is not finite");
    double *work = malloc(((size_t)n * n + n) * sizeof *work);
    if (!work)
        return pz_host->error(HDA_ENOMEM, "out of memory for a %d x %d eigenproblem", n, n);
    double *v = work + (size_t)n * n;
    memcpy(work, A, (size_t)n * n * sizeof *work);
    int rc = pz_eig_simd(-1) ? pz_qr_avx(n, work, v, lambda) : qr_portable(n, work, v, lambda);
    free(work);
    return rc ? eig_lapack(n, A, lambda) : HDA_OK;
}

/* Up to this size the loop system is solved inline: the reduced model
 * solves it at every frequency of every tuning trial (about half a million
 * times a design), where LAPACK's call, workspace and blocking cost far more
 * than the arithmetic. */
enum { ZSOLVE_INLINE = 8 };

/* Gaussian elimination with partial pivoting, as zgesv does it unblocked. */
static int zsolve_small(int n, double complex *A, double complex *b)
{
    for (int k = 0; k < n; k++) {
        int p = k;
        for (int i = k + 1; i < n; i++)
            if (pz_abs2(A[i + k * n]) > pz_abs2(A[p + k * n]))
                p = i;
        if (!(pz_abs2(A[p + k * n]) > 0))
            return -1;
        if (p != k) {
            for (int j = k; j < n; j++) {
                const double complex t = A[k + j * n];
                A[k + j * n] = A[p + j * n];
                A[p + j * n] = t;
            }
            const double complex t = b[k];
            b[k] = b[p];
            b[p] = t;
        }
        const double complex inv = 1.0 / A[k + k * n];
        for (int i = k + 1; i < n; i++) {
            const double complex l = A[i + k * n] * inv;
            for (int j = k + 1; j < n; j++)
                A[i + j * n] -= l * A[k + j * n];
            b[i] -= l * b[k];
        }
    }
    for (int k = n - 1; k >= 0; k--) {
        double complex s = b[k];
        for (int j = k + 1; j < n; j++)
            s -= A[k + j * n] * b[j];
        b[k] = s / A[k + k * n];
    }
    for (int k = 0; k < n; k++)
        if (!isfinite(creal(b[k])) || !isfinite(cimag(b[k])))
            return -1;
    return 0;
}

int pz_zsolve(int n, double complex *A, double complex *b)
{
    if (n <= ZSOLVE_INLINE)
        return n > 0 ? zsolve_small(n, A, b) : 0;
    int *piv = malloc((size_t)n * sizeof *piv);
    if (!piv)
        return -1;
    int info = LAPACKE_zgesv_work(LAPACK_COL_MAJOR, n, 1, (lapack_complex_double *)A, n, piv,
                                  (lapack_complex_double *)b, n);
    free(piv);
    return info ? -1 : 0;
}

int pz_band_ldlt(int n, int kd, double *ab)
{
    /* A pivot that is not positive means a (near) null space, e.g. rigid
     * modes; dpbtrf reports its 1-based index. */
    return LAPACKE_dpbtrf_work(LAPACK_COL_MAJOR, 'U', n, kd, ab, kd + 1);
}

void pz_band_solve(int n, int kd, const double *ab, double *x)
{
    LAPACKE_dpbtrs_work(LAPACK_COL_MAJOR, 'U', n, kd, 1, ab, kd + 1, x, n);
}
