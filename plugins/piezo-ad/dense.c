/* Small dense linear algebra the plugin needs without linking LAPACK (a
 * plugin links nothing but libm): eigenvalues of a real matrix, a complex
 * pivoted solve, and a real symmetric band LDL^T for static solves. */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "piezo.h"

#define A_(i, j) A[(size_t)(i) + (size_t)(j) * n]

/* Scales rows and columns by powers of two until each row and column have
 * similar norms (Parlett-Reinsch): state-space matrices mix omega^2 ~ 1e7
 * with unit couplings, and QR's accuracy depends on the norm. */
static void balance(int n, double *A)
{
    int done = 0;
    for (int sweep = 0; sweep < 100 && !done; sweep++) {
        done = 1;
        for (int i = 0; i < n; i++) {
            double c = 0, r = 0;
            for (int k = 0; k < n; k++)
                if (k != i) {
                    c += fabs(A_(k, i));
                    r += fabs(A_(i, k));
                }
            if (c == 0 || r == 0)
                continue;
            double f = 1, s = c + r;
            while (c < r / 2) {
                c *= 2;
                r /= 2;
                f *= 2;
            }
            while (c >= r * 2) {
                c /= 2;
                r *= 2;
                f /= 2;
            }
            if ((c + r) < 0.95 * s) {
                done = 0;
                for (int k = 0; k < n; k++) {
                    A_(i, k) /= f;
                    A_(k, i) *= f;
                }
            }
        }
    }
}

/* Householder reduction to upper Hessenberg form, a similarity transform. */
static void hessenberg(int n, double *A, double *v)
{
    for (int k = 0; k + 2 < n; k++) {
        double alpha = 0;
        for (int i = k + 1; i < n; i++)
            alpha += A_(i, k) * A_(i, k);
        alpha = sqrt(alpha);
        if (alpha == 0)
            continue;
        if (A_(k + 1, k) > 0)
            alpha = -alpha;
        double vn = 0;
        for (int i = k + 1; i < n; i++) {
            v[i] = A_(i, k) - (i == k + 1 ? alpha : 0);
            vn += v[i] * v[i];
        }
        if (vn == 0)
            continue;
        /* A = P A P with P = I - 2 v v^T / v^T v on rows/columns k+1.. */
        for (int j = 0; j < n; j++) {
            double s = 0;
            for (int i = k + 1; i < n; i++)
                s += v[i] * A_(i, j);
            s *= 2 / vn;
            for (int i = k + 1; i < n; i++)
                A_(i, j) -= s * v[i];
        }
        for (int i = 0; i < n; i++) {
            double s = 0;
            for (int j = k + 1; j < n; j++)
                s += A_(i, j) * v[j];
            s *= 2 / vn;
            for (int j = k + 1; j < n; j++)
                A_(i, j) -= s * v[j];
        }
        for (int i = k + 2; i < n; i++)
            A_(i, k) = 0;
    }
}

#define H_(i, j) H[(size_t)(i) + (size_t)(j) * n]

/* Eigenvalues of the upper Hessenberg H (complex, destroyed) by explicit
 * single-shift QR steps with Givens rotations, Wilkinson shifts and
 * deflation; complex arithmetic handles the conjugate pairs of a real matrix
 * without the double-shift bookkeeping. */
static int hessenberg_qr(int n, double complex *H, double complex *lambda, double *cs,
                         double complex *sn)
{
    int hi = n - 1, iter = 0, total = 0;
    double norm = 0;
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++)
            norm = fmax(norm, cabs(H_(i, j)));
    while (hi >= 0) {
        if (hi == 0) {
            lambda[0] = H_(0, 0);
            break;
        }
        int l = hi;
        while (l > 0) {
            double s = cabs(H_(l - 1, l - 1)) + cabs(H_(l, l));
            if (s == 0)
                s = norm;
            if (cabs(H_(l, l - 1)) <= DBL_EPSILON * s) {
                H_(l, l - 1) = 0;
                break;
            }
            l--;
        }
        if (l == hi) {
            lambda[hi] = H_(hi, hi);
            hi--;
            iter = 0;
            continue;
        }
        if (++total > 60 * n)
            return -1;
        iter++;
        double complex mu;
        if (iter % 11 == 0) {
            /* An exceptional shift breaks the rare cycles of the
             * Wilkinson shift. */
            mu = H_(hi, hi) + 0.75 * cabs(H_(hi, hi - 1)) * (1 + I);
        } else {
            double complex a = H_(hi - 1, hi - 1), b = H_(hi - 1, hi), c = H_(hi, hi - 1),
                           d = H_(hi, hi);
            double complex h = 0.5 * (a - d), r = csqrt(h * h + b * c);
            double complex m1 = 0.5 * (a + d) + r, m2 = 0.5 * (a + d) - r;
            mu = cabs(m1 - d) < cabs(m2 - d) ? m1 : m2;
        }
        for (int i = l; i <= hi; i++)
            H_(i, i) -= mu;
        for (int k = l; k < hi; k++) {
            double complex x = H_(k, k), y = H_(k + 1, k);
            double ax = cabs(x), ay = cabs(y), rho = hypot(ax, ay);
            double c;
            double complex s;
            if (ay == 0) {
                c = 1;
                s = 0;
            } else if (ax == 0) {
                c = 0;
                s = conj(y) / ay;
            } else {
                c = ax / rho;
                s = (x / ax) * conj(y) / rho;
            }
            cs[k] = c;
            sn[k] = s;
            for (int j = k; j <= hi; j++) {
                double complex t1 = H_(k, j), t2 = H_(k + 1, j);
                H_(k, j) = c * t1 + s * t2;
                H_(k + 1, j) = -conj(s) * t1 + c * t2;
            }
        }
        for (int k = l; k < hi; k++) {
            const double c = cs[k];
            const double complex s = sn[k];
            int imax = k + 2 < hi ? k + 2 : hi;
            for (int i = l; i <= imax; i++) {
                double complex t1 = H_(i, k), t2 = H_(i, k + 1);
                H_(i, k) = c * t1 + conj(s) * t2;
                H_(i, k + 1) = -s * t1 + c * t2;
            }
        }
        for (int i = l; i <= hi; i++)
            H_(i, i) += mu;
    }
    return 0;
}

int pz_eig(int n, double *A, double complex *lambda)
{
    if (n <= 0)
        return HDA_OK;
    for (size_t k = 0; k < (size_t)n * n; k++)
        if (!isfinite(A[k]))
            return pz_host->error(HDA_ENUMERIC, "the closed-loop state matrix is not finite");
    double *v = malloc((size_t)n * sizeof *v + (size_t)n * sizeof(double));
    double complex *H = malloc((size_t)n * n * sizeof *H + (size_t)n * sizeof(double complex));
    if (!v || !H) {
        free(v);
        free(H);
        return pz_host->error(HDA_ENOMEM, "out of memory for a %d x %d eigenproblem", n, n);
    }
    balance(n, A);
    hessenberg(n, A, v);
    for (size_t k = 0; k < (size_t)n * n; k++)
        H[k] = A[k];
    int rc = hessenberg_qr(n, H, lambda, v + n, H + (size_t)n * n);
    free(v);
    free(H);
    return rc ? pz_host->error(HDA_ENUMERIC, "the QR iteration for %d closed-loop poles did not "
                               "converge", n)
              : HDA_OK;
}

int pz_zsolve(int n, double complex *A, double complex *b)
{
    for (int k = 0; k < n; k++) {
        int p = k;
        for (int i = k + 1; i < n; i++)
            if (cabs(A_(i, k)) > cabs(A_(p, k)))
                p = i;
        if (A_(p, k) == 0)
            return -1;
        if (p != k) {
            for (int j = k; j < n; j++) {
                double complex t = A_(k, j);
                A_(k, j) = A_(p, j);
                A_(p, j) = t;
            }
            double complex t = b[k];
            b[k] = b[p];
            b[p] = t;
        }
        for (int i = k + 1; i < n; i++) {
            double complex f = A_(i, k) / A_(k, k);
            if (f == 0)
                continue;
            for (int j = k + 1; j < n; j++)
                A_(i, j) -= f * A_(k, j);
            b[i] -= f * b[k];
        }
    }
    for (int k = n - 1; k >= 0; k--) {
        double complex s = b[k];
        for (int j = k + 1; j < n; j++)
            s -= A_(k, j) * b[j];
        b[k] = s / A_(k, k);
    }
    return 0;
}

#define AB_(i, j) ab[(size_t)kd + (size_t)(i) - (size_t)(j) + (size_t)(j) * ld]

int pz_band_ldlt(int n, int kd, double *ab)
{
    const size_t ld = (size_t)kd + 1;
    double scale = 0;
    for (int j = 0; j < n; j++)
        scale = fmax(scale, fabs(AB_(j, j)));
    for (int k = 0; k < n; k++) {
        const double d = AB_(k, k);
        /* A positive definite matrix keeps every pivot positive; a pivot at
         * round-off level means a (near) null space, e.g. rigid modes. */
        if (!(d > 1e-13 * scale))
            return k + 1;
        const int jmax = k + kd < n - 1 ? k + kd : n - 1;
        for (int j = k + 1; j <= jmax; j++) {
            const double t = AB_(k, j) / d;
            for (int i = k + 1; i <= j; i++)
                AB_(i, j) -= t * AB_(k, i);
        }
        for (int j = k + 1; j <= jmax; j++)
            AB_(k, j) /= d;
    }
    return 0;
}

void pz_band_solve(int n, int kd, const double *ab, double *x)
{
    const size_t ld = (size_t)kd + 1;
    for (int j = 1; j < n; j++) {
        const int k0 = j - kd > 0 ? j - kd : 0;
        double s = x[j];
        for (int k = k0; k < j; k++)
            s -= AB_(k, j) * x[k];
        x[j] = s;
    }
    for (int j = 0; j < n; j++)
        x[j] /= AB_(j, j);
    for (int k = n - 2; k >= 0; k--) {
        const int jmax = k + kd < n - 1 ? k + kd : n - 1;
        double s = x[k];
        for (int j = k + 1; j <= jmax; j++)
            s -= AB_(k, j) * x[j];
        x[k] = s;
    }
}
