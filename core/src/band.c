/* LDL^T factorisation of complex symmetric band matrices: LAPACK has banded
 * LU (zgbtrf) and Hermitian Cholesky, but nothing that exploits the complex
 * symmetry of K* - omega^2 M, which halves storage and work. */
#include <math.h>
#include "hda/hda.h"

static double abs2(double complex z) { return creal(z) * creal(z) + cimag(z) * cimag(z); }

#define AB(i, j) ab[(size_t)kd + (size_t)(i) - (size_t)(j) + (size_t)(j) * ld]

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
    for (int k = 0; k < n; k++) {
        const double complex d = AB(k, k);
        /* Without pivoting a vanishing pivot means the matrix is (nearly)
         * singular or needs pivoting; the caller falls back to banded LU.
         * |d| > 1e-13 max |a_jj|, squared. */
        if (!(abs2(d) > 1e-26 * scale2))
            return hda_error(HDA_ENUMERIC, "zero pivot %d in the complex symmetric band "
                             "factorisation", k);
        const int jmax = k + kd < n - 1 ? k + kd : n - 1;
        /* One division a pivot: the row's multipliers by its reciprocal
         * (a complex quotient costs as much as the row's whole update). */
        const double complex dinv = 1.0 / d;
        for (int j = k + 1; j <= jmax; j++) {
            const double complex t = AB(k, j) * dinv;
            for (int i = k + 1; i <= j; i++)
                AB(i, j) -= t * AB(k, i);
        }
        for (int j = k + 1; j <= jmax; j++)
            AB(k, j) *= dinv;
    }
    return HDA_OK;
}

void hda_zsbtrs(int n, int kd, const double complex *ab, int nrhs, double complex *b)
{
    const size_t ld = (size_t)kd + 1;
    for (int r = 0; r < nrhs; r++) {
        double complex *x = b + (size_t)r * n;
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
}
