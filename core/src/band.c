/* LDL^T factorisation of complex symmetric band matrices: LAPACK has banded
 * LU (zgbtrf) and Hermitian Cholesky, but nothing that exploits the complex
 * symmetry of K* - omega^2 M, which halves storage and work. */
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include "hda/hda.h"

static double abs2(double complex z) { return creal(z) * creal(z) + cimag(z) * cimag(z); }

#define AB(i, j) ab[(size_t)kd + (size_t)(i) - (size_t)(j) + (size_t)(j) * ld]

/* ---- Kernels -------------------------------------------------------------
 * The factorisation and the solves spend their time in complex
 * multiply-and-subtract loops of the band's length.  On a CPU with AVX two
 * complex numbers go through one instruction: the same products, sums and
 * differences in the same order as the scalar loop's (no fused
 * multiply-add, no reordered sum), so both paths give the same bits and a
 * result does not depend on the machine it was computed on. */
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define HDA_BAND_AVX 1

/* t x for the complex t = (tr, ti) (each broadcast) and two complex numbers
 * x: per lane (tr xr - ti xi, tr xi + ti xr), the scalar product's terms
 * (multiplication commutes exactly, so the order of factors is free). */
__attribute__((target("avx"), always_inline)) static inline __m256d cmul_pair(__m256d tr,
                                                                            __m256d ti,
                                                                            __m256d x)
{
    return _mm256_addsub_pd(_mm256_mul_pd(tr, x), _mm256_mul_pd(ti, _mm256_permute_pd(x, 0x5)));
}

/* Pivot k's elimination from the columns right of it (k < j <= jmax):
 * column j gets AB(i, j) -= t_j row[i - k] for k < i <= j, t_j its
 * multiplier row[j - k] dinv; row holds pivot row k from offset 1. */
__attribute__((target("avx"))) static void eliminate_avx(int k, int jmax, size_t kd,
                                                        double complex *ab,
                                                        const double complex *row,
                                                        double complex dinv)
{
    const size_t ld = kd + 1;
    for (int j = k + 1; j <= jmax; j++) {
        const double complex t = row[j - k] * dinv;
        const __m256d tr = _mm256_set1_pd(creal(t)), ti = _mm256_set1_pd(cimag(t));
        const double complex *x = row + 1;
        double complex *y = &AB(k + 1, j);
        const int len = j - k;
        int i = 0;
        for (; i + 2 <= len; i += 2)
            _mm256_storeu_pd((double *)(y + i),
                             _mm256_sub_pd(_mm256_loadu_pd((double *)(y + i)),
                                           cmul_pair(tr, ti, _mm256_loadu_pd((const double *)(x + i)))));
        for (; i < len; i++)
            y[i] -= t * x[i];
    }
}

/* Both passes of hda_zsbtrs on two right-hand sides at once, interleaved in
 * xy (x0[0], x1[0], x0[1], ...): each lane runs the scalar loops' sums in
 * their order. */
__attribute__((target("avx"))) static void solve_pair_avx(int n, int kd,
                                                          const double complex *ab,
                                                          double complex *xy)
{
    const size_t ld = (size_t)kd + 1;
    double *v = (double *)xy;
    for (int j = 1; j < n; j++) {
        const int k0 = j - kd > 0 ? j - kd : 0;
        __m256d s = _mm256_loadu_pd(v + 4 * (size_t)j);
        for (int k = k0; k < j; k++) {
            const double complex a = AB(k, j);
            const __m256d x = _mm256_loadu_pd(v + 4 * (size_t)k);
            s = _mm256_sub_pd(s, cmul_pair(_mm256_set1_pd(creal(a)), _mm256_set1_pd(cimag(a)), x));
        }
        _mm256_storeu_pd(v + 4 * (size_t)j, s);
    }
    for (int j = 0; j < n; j++) {
        xy[2 * (size_t)j] /= AB(j, j);
        xy[2 * (size_t)j + 1] /= AB(j, j);
    }
    for (int k = n - 2; k >= 0; k--) {
        const int jmax = k + kd < n - 1 ? k + kd : n - 1;
        __m256d s = _mm256_loadu_pd(v + 4 * (size_t)k);
        for (int j = k + 1; j <= jmax; j++) {
            const double complex a = AB(k, j);
            const __m256d x = _mm256_loadu_pd(v + 4 * (size_t)j);
            s = _mm256_sub_pd(s, cmul_pair(_mm256_set1_pd(creal(a)), _mm256_set1_pd(cimag(a)), x));
        }
        _mm256_storeu_pd(v + 4 * (size_t)k, s);
    }
}

/* Whether the AVX kernels run: found once (pthread_once, so that workers
 * of hda design -j read it after it was written), reset only by tests. */
static int simd;
static pthread_once_t simd_once = PTHREAD_ONCE_INIT;

static int cpu_avx(void)
{
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx") != 0;
}

static void simd_init(void) { simd = !getenv("HDA_NO_AVX") && cpu_avx(); }

static int have_avx(void)
{
    pthread_once(&simd_once, simd_init);
    return simd;
}

int hda_band_simd(int enabled)
{
    pthread_once(&simd_once, simd_init);
    if (enabled >= 0)
        simd = enabled && cpu_avx();
    return simd;
}
#else
#define HDA_BAND_AVX 0
static int have_avx(void) { return 0; }
int hda_band_simd(int enabled) { return 0; }
#endif

/* Pivot k's elimination (as eliminate_avx has it): by the AVX kernel on a
 * CPU with AVX, else in the portable loops. */
static void eliminate(int k, int jmax, size_t kd, double complex *ab, const double complex *row,
                      double complex dinv)
{
#if HDA_BAND_AVX
    if (have_avx()) {
        eliminate_avx(k, jmax, kd, ab, row, dinv);
        return;
    }
#endif
    const size_t ld = kd + 1;
    for (int j = k + 1; j <= jmax; j++) {
        const double complex t = row[j - k] * dinv;
        for (int i = k + 1; i <= j; i++)
            AB(i, j) -= t * row[i - k];
    }
}

int hda_zsbtrf(int n, int kd, double complex *ab)
{
    const size_t ld = (size_t)kd + 1;
    /* Squared magnitudes, so that no pivot costs a hypot (cabs): two per
     * row were 2 % of the paper cantilever design's instructions. */
    double scale2 = 0.0;
    for (int j = 0; j < n; j++)
        scale2 = fmax(scale2, abs2(AB(j, j)));
    if (!(scale2 > 0) || !isfinite(scale2))
        return hda_error(HDA_ENUMERIC, "the dynamic stiffness matrix is zero or not finite");
    /* Row k of the band, contiguous: column j's update reads it at i <= j. */
    double complex *row = malloc(((size_t)kd + 1) * sizeof *row);
    if (!row)
        return hda_error(HDA_ENOMEM, "out of memory for the band factorisation");
    for (int k = 0; k < n; k++) {
        const double complex d = AB(k, k);
        /* Without pivoting a vanishing pivot means the matrix is (nearly)
         * singular or needs pivoting; the caller falls back to banded LU.
         * |d| > 1e-13 max |a_jj|, squared. */
        if (!(abs2(d) > 1e-26 * scale2)) {
            free(row);
            return hda_error(HDA_ENUMERIC, "zero pivot %d in the complex symmetric band "
                             "factorisation", k);
        }
        const int jmax = k + kd < n - 1 ? k + kd : n - 1;
        for (int j = k + 1; j <= jmax; j++)
            row[j - k] = AB(k, j);
        /* One division a pivot: the row's multipliers by its reciprocal
         * (a complex quotient costs as much as the row's whole update). */
        const double complex dinv = 1.0 / d;
        eliminate(k, jmax, (size_t)kd, ab, row, dinv);
        for (int j = k + 1; j <= jmax; j++)
            AB(k, j) *= dinv;
    }
    free(row);
    return HDA_OK;
}

/* hda_zsbtrs on one right-hand side x. */
static void solve_one(int n, int kd, const double complex *ab, double complex *x)
{
    const size_t ld = (size_t)kd + 1;
    /* U^T y = b, where U(k, j) = AB(k, j) for j > k. */
    for (int j = 1; j < n; j++) {
        const int k0 = j - kd > 0 ? j - kd : 0;
        double complex s = x[j];
        for (int k = k0; k < j; k++)
            s -= AB(k, j) * x[k];
        x[j] = s;
    }
    for (int j = 0; j < n; j++)
        x[j] /= AB(j, j);
    /* U x = z */
    for (int k = n - 2; k >= 0; k--) {
        const int jmax = k + kd < n - 1 ? k + kd : n - 1;
        double complex s = x[k];
        for (int j = k + 1; j <= jmax; j++)
            s -= AB(k, j) * x[j];
        x[k] = s;
    }
}

void hda_zsbtrs(int n, int kd, const double complex *ab, int nrhs, double complex *b)
{
    int r = 0;
#if HDA_BAND_AVX
    /* Pairs of right-hand sides through the AVX kernel, interleaved. */
    double complex *xy = nrhs >= 2 && have_avx() ? malloc(2 * (size_t)n * sizeof *xy) : NULL;
    for (; xy && r + 2 <= nrhs; r += 2) {
        double complex *x0 = b + (size_t)r * n, *x1 = x0 + n;
        for (int i = 0; i < n; i++)
            xy[2 * (size_t)i] = x0[i], xy[2 * (size_t)i + 1] = x1[i];
        solve_pair_avx(n, kd, ab, xy);
        for (int i = 0; i < n; i++)
            x0[i] = xy[2 * (size_t)i], x1[i] = xy[2 * (size_t)i + 1];
    }
    free(xy);
#endif
    for (; r < nrhs; r++)
        solve_one(n, kd, ab, b + (size_t)r * n);
}
