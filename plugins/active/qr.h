/* The eigenvalues of a small real matrix: balancing, Householder reduction
 * to Hessenberg form and the Francis double-shift QR iteration, for
 * pz_eig.  Included twice: by dense.c as the portable copy, and by
 * qr_avx.c, which the Makefile compiles for AVX at -O3.  The vectoriser
 * keeps every sum in its order and fuses no multiply-add, so both copies
 * give the same bits (test_piezo compares them).  The includer defines
 * PZ_QR_EIGENVALUES, the name of the function this defines, and
 * PZ_QR_LINKAGE, its linkage. */
#include <complex.h>
#include <math.h>
#include <stddef.h>

#define H(i, j) A[(size_t)(i) + (size_t)(j) * n]

/* Scales rows and columns by powers of 2 until each row and column pair
 * has about equal off-diagonal norms (a similarity, exact in binary): the
 * iteration's accuracy follows the matrix's norm, and state matrices mix
 * omega^2 with unit couplings. */
static void balance(int n, double *A)
{
    for (int pass = 0, done = 0; !done && pass < 100; pass++) {
        done = 1;
        for (int i = 0; i < n; i++) {
            double c = 0, r = 0;
            for (int j = 0; j < n; j++)
                if (j != i) {
                    c += fabs(H(j, i));
                    r += fabs(H(i, j));
                }
            if (c == 0 || r == 0)
                continue;
            const double sum = c + r;
            double f = 1;
            while (c < 0.5 * r) {
                f *= 2;
                c *= 4;
            }
            while (c > 2 * r) {
                f *= 0.5;
                c *= 0.25;
            }
            if ((c + r) / f < 0.95 * sum) {
                /* Column i times f, row i divided by f. */
                done = 0;
                for (int j = 0; j < n; j++) {
                    H(i, j) /= f;
                    H(j, i) *= f;
                }
            }
        }
    }
}

/* Householder reduction to upper Hessenberg form, in place. */
static void hessenberg(int n, double *A, double *v)
{
    for (int k = 0; k + 2 < n; k++) {
        double scale = 0;
        for (int i = k + 1; i < n; i++)
            scale += fabs(H(i, k));
        if (scale == 0)
            continue;
        double norm2 = 0;
        for (int i = k + 1; i < n; i++) {
            v[i] = H(i, k) / scale;
            norm2 += v[i] * v[i];
        }
        /* alpha of the sign opposite to x1 = v[k + 1], so that v = x - alpha
         * e1 suffers no cancellation: v^T v = 2 (norm2 - alpha x1). */
        const double alpha = v[k + 1] > 0 ? -sqrt(norm2) : sqrt(norm2);
        const double beta = 1 / (norm2 - alpha * v[k + 1]);
        v[k + 1] -= alpha;
        /* A = (I - beta v v^T) A (I - beta v v^T) on rows and columns k+1.. */
        for (int j = k; j < n; j++) {
            double s = 0;
            for (int i = k + 1; i < n; i++)
                s += v[i] * H(i, j);
            s *= beta;
            for (int i = k + 1; i < n; i++)
                H(i, j) -= s * v[i];
        }
        for (int i = 0; i < n; i++) {
            double s = 0;
            for (int j = k + 1; j < n; j++)
                s += H(i, j) * v[j];
            s *= beta;
            for (int j = k + 1; j < n; j++)
                H(i, j) -= s * v[j];
        }
        H(k + 1, k) = alpha * scale;
        for (int i = k + 2; i < n; i++)
            H(i, k) = 0;
    }
}

/* Eigenvalues of the 2 x 2 block [a b; c d] into l1, l2. */
static void eig2(double a, double b, double c, double d, double complex *l1,
                 double complex *l2)
{
    const double p = 0.5 * (a - d), bc = b * c, q = p * p + bc;
    if (q >= 0) {
        /* Real pair: the larger root first, the other from the product, so
         * that neither is lost to cancellation. */
        const double z = p >= 0 ? p + sqrt(q) : p - sqrt(q);
        *l1 = d + z;
        *l2 = z != 0 ? d - bc / z : d;
    } else {
        const double im = sqrt(-q);
        *l1 = (d + p) + I * im;
        *l2 = (d + p) - I * im;
    }
}

/* The Francis double-shift QR iteration on the Hessenberg matrix A: the
 * eigenvalues into lambda, 0, or -1 when a window took more than 30
 * iterations. */
static int francis(int n, double *A, double complex *lambda)
{
    const double eps = 2.220446049250313e-16;
    double norm = 0;
    for (int j = 0; j < n; j++)
        for (int i = 0; i <= (j + 1 < n ? j + 1 : j); i++)
            norm += fabs(H(i, j));
    int hi = n - 1, its = 0;
    while (hi >= 0) {
        /* The lowest negligible subdiagonal entry splits off [lo, hi]. */
        int lo = hi;
        for (; lo > 0; lo--) {
            double s = fabs(H(lo - 1, lo - 1)) + fabs(H(lo, lo));
            if (s == 0)
                s = norm;
            if (fabs(H(lo, lo - 1)) <= eps * s) {
                H(lo, lo - 1) = 0;
                break;
            }
        }
        if (lo == hi) {
            lambda[hi] = H(hi, hi);
            hi--;
            its = 0;
            continue;
        }
        if (lo == hi - 1) {
            eig2(H(hi - 1, hi - 1), H(hi - 1, hi), H(hi, hi - 1), H(hi, hi), &lambda[hi - 1],
                 &lambda[hi]);
            hi -= 2;
            its = 0;
            continue;
        }
        if (its == 30)
            return -1;
        /* Shifts: the trailing 2 x 2 block's eigenvalues (sum x + y,
         * product x y - w), or an ad hoc pair after 10 and 20 iterations
         * without a split, to break a cycle. */
        double x = H(hi, hi), y = H(hi - 1, hi - 1), w = H(hi, hi - 1) * H(hi - 1, hi);
        if (its == 10 || its == 20) {
            const double s = fabs(H(hi, hi - 1)) + fabs(H(hi - 1, hi - 2));
            x = y = x + 0.75 * s;
            w = -0.4375 * s * s;
        }
        its++;
        const double tr = x + y, det = x * y - w;
        /* First column of (H - s1)(H - s2), then the bulge chased down. */
        double p = H(lo, lo) * (H(lo, lo) - tr) + H(lo, lo + 1) * H(lo + 1, lo) + det;
        double q = H(lo + 1, lo) * (H(lo, lo) + H(lo + 1, lo + 1) - tr);
        double r = H(lo + 1, lo) * H(lo + 2, lo + 1);
        for (int k = lo; k <= hi - 1; k++) {
            const int three = k < hi - 1;
            if (k > lo) {
                p = H(k, k - 1);
                q = H(k + 1, k - 1);
                r = three ? H(k + 2, k - 1) : 0;
            }
            const double scale = fabs(p) + fabs(q) + fabs(r);
            if (scale == 0)
                continue;
            p /= scale;
            q /= scale;
            r /= scale;
            const double s = p >= 0 ? sqrt(p * p + q * q + r * r) : -sqrt(p * p + q * q + r * r);
            if (k > lo) {
                H(k, k - 1) = -s * scale;
                H(k + 1, k - 1) = 0;
                if (three)
                    H(k + 2, k - 1) = 0;
            }
            /* The reflector I - u u^T / (s (s + p)) with u = (p + s, q, r),
             * as (x, y, z) = u / s and (1, q, r) / (p + s) scaled. */
            p += s;
            const double ux = p / s, uy = q / s, uz = r / s;
            q /= p;
            r /= p;
            for (int j = k; j <= hi; j++) {
                double t = H(k, j) + q * H(k + 1, j);
                if (three) {
                    t += r * H(k + 2, j);
                    H(k + 2, j) -= t * uz;
                }
                H(k + 1, j) -= t * uy;
                H(k, j) -= t * ux;
            }
            const int imax = k + 3 < hi ? k + 3 : hi;
            for (int i = lo; i <= imax; i++) {
                double t = ux * H(i, k) + uy * H(i, k + 1);
                if (three) {
                    t += uz * H(i, k + 2);
                    H(i, k + 2) -= t * r;
                }
                H(i, k + 1) -= t * q;
                H(i, k) -= t;
            }
        }
    }
    return 0;
}

#undef H

#define H(i, j) A[(size_t)(i) + (size_t)(j) * n]
/* The eigenvalues of the n x n matrix A (destroyed; v holds n) into
 * lambda: 0, or -1 when the iteration did not converge. */
PZ_QR_LINKAGE int PZ_QR_EIGENVALUES(int n, double *A, double *v, double complex *lambda)
{
    balance(n, A);
    hessenberg(n, A, v);
    return francis(n, A, lambda);
}
#undef H
