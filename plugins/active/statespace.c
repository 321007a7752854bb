/* The closed loop as a state-space model on a modal basis with static
 * correction (THEORY §5): modes, PPF filters, amplifier low-pass stages and
 * a Pade delay, whose eigenvalues are the closed-loop poles. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "active.h"

/* States a controller adds: the PPF filter, one per low-pass stage, two for
 * the delay's (2, 2) Pade approximant. */
static int ctrl_states(const pz_ctrl *c)
{
    return 2 + (c->amp.bandwidth > 0 ? c->amp.order : 0) + (c->amp.delay > 0 ? 2 : 0);
}

/* Whether one loop's poles come from its characteristic function (below)
 * or, as for several loops, from the QR iteration; only tests change it. */
static int use_char = 1;

int pz_ss_char(int enabled)
{
    if (enabled >= 0)
        use_char = enabled != 0;
    return use_char;
}

int pz_ss_size(const pz_modal *s)
{
    int n = 2 * s->n;
    for (int j = 0; j < s->nl; j++)
        n += ctrl_states(s->ctrl[j]);
    return n;
}

/* Fills the N x N state matrix A (column-major).  Mode k has states
 * sigma_k q_k and dq_k/dt with sigma_k = omega_k, so that the blocks are of
 * the size of omega_k (sigma_k = 1 for a mode at omega = 0, which the
 * plugin's checks keep out: see rigid_decoupled in check.c); the PPF filter
 * has eta and deta/dt / omega_c for the same reason. */
static int build(const pz_modal *s, int N, double *A, double *row)
{
    const int n = s->n, nl = s->nl;
    double *V = calloc((size_t)nl * N, sizeof *V); /* actuator voltage rows */
    int *off = malloc((size_t)(nl + 1) * sizeof *off);
    if (!V || !off) {
        free(V);
        free(off);
        return pz_host->error(HDA_ENOMEM, "out of memory for the state-space model");
    }
#define AA(i, j) A[(size_t)(i) + (size_t)(j) * N]
    memset(A, 0, (size_t)N * N * sizeof *A);
    off[0] = 2 * n;
    for (int j = 0; j < nl; j++)
        off[j + 1] = off[j] + ctrl_states(s->ctrl[j]);
    for (int j = 0; j < nl; j++) {
        const pz_ctrl *c = s->ctrl[j];
        double *Vj = V + (size_t)j * N;
        int p1 = off[j], st = p1 + 2;
        /* The amplifier input is the PPF output g eta. */
        memset(row, 0, (size_t)N * sizeof *row);
        row[p1] = c->amp.gain * c->g;
        if (c->amp.bandwidth > 0) {
            const double wa = 2 * M_PI * c->amp.bandwidth;
            for (int k = 0; k < c->amp.order; k++, st++) {
                for (int i = 0; i < N; i++)
                    AA(st, i) += wa * row[i];
                AA(st, st) -= wa;
                memset(row, 0, (size_t)N * sizeof *row);
                row[st] = 1;
            }
        }
        if (c->amp.delay > 0) {
            /* exp(-s tau) ~ 1 - (12/tau) s / (s^2 + (6/tau) s + 12/tau^2). */
            const double wd = sqrt(12.0) / c->amp.delay, zd = 3.0 / sqrt(12.0);
            AA(st, st + 1) = wd;
            AA(st + 1, st) = -wd;
            AA(st + 1, st + 1) = -2 * zd * wd;
            for (int i = 0; i < N; i++)
                AA(st + 1, i) += wd * row[i];
            row[st + 1] -= sqrt(12.0);
        }
        memcpy(Vj, row, (size_t)N * sizeof *row);
    }
    for (int k = 0; k < n; k++) {
        const double w = s->w[k], sig = w > 0 ? w : 1.0;
        const int x1 = 2 * k, x2 = 2 * k + 1;
        AA(x1, x2) = sig;
        AA(x2, x1) = -w * w / sig;
        AA(x2, x2) = -2 * s->zeta[k] * w;
        for (int j = 0; j < nl; j++) {
            const double f = s->b[k + (size_t)j * n] * s->ctrl[j]->polarity;
            const double *Vj = V + (size_t)j * N;
            for (int i = 0; i < N; i++)
                AA(x2, i) += f * Vj[i];
        }
    }
    for (int i = 0; i < nl; i++) {
        const pz_ctrl *c = s->ctrl[i];
        /* Sensor signal: modal part plus the static flexibility of the
         * modes left out, driven by every actuator. */
        memset(row, 0, (size_t)N * sizeof *row);
        for (int k = 0; k < n; k++) {
            const double w = s->w[k], sig = w > 0 ? w : 1.0;
            row[2 * k] += s->c[i + (size_t)k * nl] / sig;
        }
        if (s->D)
            for (int j = 0; j < nl; j++) {
                const double d = s->D[i + (size_t)j * nl] * s->ctrl[j]->polarity;
                const double *Vj = V + (size_t)j * N;
                for (int q = 0; q < N; q++)
                    row[q] += d * Vj[q];
            }
        const int p1 = off[i], p2 = p1 + 1;
        const double wc = 2 * M_PI * c->fc;
        AA(p1, p2) += wc;
        AA(p2, p1) += -wc;
        AA(p2, p2) += -2 * c->zeta * wc;
        for (int q = 0; q < N; q++)
            AA(p2, q) += wc * row[q];
    }
#undef AA
    free(V);
    free(off);
    return HDA_OK;
}

/* ---- One loop: the poles as the roots of its characteristic function ----
 *
 * With one loop the state matrix is block diagonal in the modes but for
 * two rank-one couplings: each mode's velocity row is driven by the
 * controller's states (row u_k), and the modes' positions drive one row r
 * of the controller (column w_k).  By the Schur complement on the modal
 * blocks and the matrix determinant lemma,
 *   det(sI - A) = prod_k q_k(s) det(sI - C) (1 - sum_k t_k(s) u_k^T z(s)),
 * q_k the mode's open-loop polynomial, t_k = A12_k w_k[r] / q_k, C the
 * controller block and z = (sI - C)^-1 e_r.  Its logarithmic derivative
 * costs O(n + nc^3) operations where the QR iteration costs O(N^3).  From
 * the poles of the call before (a tuning trial moves one setting a little)
 * Newton's iteration takes about three evaluations a root, on half of them
 * (warm_roots), from the open loop Aberth's simultaneous iteration about
 * ten; on the paper cantilever's design the poles then cost 16 % of its
 * time where the QR took 37 %.  Of the one-loop calls there, 83 % settle
 * from the warm start, 11 % after its repair, 2 % from the open loop, and
 * 4 % go to the QR.  The
 * roots are accepted only when every one converged, their sum and the sum
 * of their squares are the trace of A and of A^2, and the complex ones come
 * in conjugate pairs; otherwise, and for more loops (whose determinant is
 * no scalar), the QR decides. */

enum { CHAR_MAXC = 12, CHAR_MAXN = PZ_WARM_MAX, CHAR_ITER = 60 };

typedef struct charfn {
    int n, nc, r;
    double tr[CHAR_MAXN / 2], det[CHAR_MAXN / 2]; /* q_k = s^2 - tr_k s + det_k */
    double cw[CHAR_MAXN / 2]; /* A12_k w_k[r] beta_k, with u_k = beta_k u */
    double u[CHAR_MAXC];      /* the controller row all modes are driven by */
    double C[CHAR_MAXC * CHAR_MAXC]; /* the controller block, nc x nc */
    double complex mu[CHAR_MAXC];    /* its eigenvalues */
} charfn;

/* |re| + |im|: a pivot's size.  (Pivoting on pz_abs2 instead left 36 more
 * of test_piezo's 300 systems to the QR.) */
static double cabs1(double complex x) { return fabs(creal(x)) + fabs(cimag(x)); }

/* z = (sI - C)^-1 e_r and z2 = (sI - C)^-1 z by Gaussian elimination with
 * partial pivoting; 0, or -1 when sI - C is singular. */
static int controller_solve(const charfn *c, double complex s, double complex *z,
                            double complex *z2)
{
    const int nc = c->nc;
    double complex M[CHAR_MAXC * CHAR_MAXC], inv[CHAR_MAXC];
    int piv[CHAR_MAXC];
    for (int j = 0; j < nc; j++)
        for (int i = 0; i < nc; i++)
            M[i + j * nc] = (i == j ? s : 0) - c->C[i + j * nc];
    for (int k = 0; k < nc; k++) {
        int p = k;
        for (int i = k + 1; i < nc; i++)
            if (cabs1(M[i + k * nc]) > cabs1(M[p + k * nc]))
                p = i;
        if (!(cabs1(M[p + k * nc]) > 0))
            return -1;
        piv[k] = p;
        for (int j = 0; p != k && j < nc; j++) {
            const double complex t = M[k + j * nc];
            M[k + j * nc] = M[p + j * nc];
            M[p + j * nc] = t;
        }
        /* The pivot's reciprocal once: divisions are the latency here. */
        inv[k] = 1 / M[k + k * nc];
        for (int i = k + 1; i < nc; i++) {
            const double complex l = M[i + k * nc] * inv[k];
            M[i + k * nc] = l;
            for (int j = k + 1; j < nc; j++)
                M[i + j * nc] -= l * M[k + j * nc];
        }
    }
    for (int i = 0; i < nc; i++)
        z[i] = i == c->r;
    for (int pass = 0; pass < 2; pass++) {
        double complex *b = pass ? z2 : z;
        for (int i = 0; pass && i < nc; i++)
            b[i] = z[i];
        for (int k = 0; k < nc; k++) {
            const double complex t = b[k];
            b[k] = b[piv[k]];
            b[piv[k]] = t;
            for (int i = k + 1; i < nc; i++)
                b[i] -= M[i + k * nc] * b[k];
        }
        for (int k = nc - 1; k >= 0; k--) {
            for (int j = k + 1; j < nc; j++)
                b[k] -= M[k + j * nc] * b[j];
            b[k] *= inv[k];
        }
    }
    return 0;
}

/* f'(s) / f(s) for f = det(sI - A) (NAN where sI - C is singular):
 * f = prod q_k det(sI - C) (1 - P(s) h(s)), P = sum_k cw_k / q_k the
 * plant and h = u^T z the controller. */
static double complex log_derivative(const charfn *c, double complex s)
{
    double complex z[CHAR_MAXC], z2[CHAR_MAXC];
    if (controller_solve(c, s, z, z2))
        return NAN;
    double complex L = 0, P = 0, dP = 0, h = 0, dh = 0;
    for (int i = 0; i < c->nc; i++) {
        L += 1 / (s - c->mu[i]);
        h += c->u[i] * z[i];
        dh -= c->u[i] * z2[i];
    }
    for (int k = 0; k < c->n; k++) {
        const double complex dq = 2 * s - c->tr[k], iq = 1 / (s * s - c->tr[k] * s + c->det[k]);
        L += dq * iq;
        const double complex t = c->cw[k] * iq;
        P += t;
        dP -= t * dq * iq;
    }
    return L - (dP * h + P * dh) / (1 - P * h);
}

#define AA(i, j) A[(size_t)(i) + (size_t)(j) * N]

/* Whether A has the structure above, filling c: no coupling between modes,
 * none into a mode's position row or out of its velocity column, the
 * modes' positions driving a single controller row and their velocity rows
 * driven by multiples of one controller row. */
static int char_setup(charfn *c, int n, int N, const double *A)
{
    const int nc = N - 2 * n, c0 = 2 * n;
    if (nc < 1 || nc > CHAR_MAXC || N > CHAR_MAXN)
        return 0;
    c->n = n;
    c->nc = nc;
    c->r = -1;
    for (int j = 0; j < N; j++)
        for (int i = 0; i < c0; i++) {
            const int same = i / 2 == j / 2 && j < c0;
            const int drive = i % 2 == 1 && j >= c0; /* the velocity rows */
            if (!same && !drive && AA(i, j) != 0)
                return 0;
        }
    /* The driving row: the largest of the modes' rows, the others its
     * multiples to round-off. */
    int kref = 0;
    double big = 0;
    for (int k = 0; k < n; k++)
        for (int j = 0; j < nc; j++)
            if (fabs(AA(2 * k + 1, c0 + j)) > big) {
                big = fabs(AA(2 * k + 1, c0 + j));
                kref = k;
            }
    int jref = 0;
    for (int j = 0; j < nc; j++) {
        c->u[j] = AA(2 * kref + 1, c0 + j);
        if (fabs(c->u[j]) > fabs(c->u[jref]))
            jref = j;
    }
    for (int k = 0; k < n; k++) {
        const int x1 = 2 * k, x2 = x1 + 1;
        c->tr[k] = AA(x1, x1) + AA(x2, x2);
        c->det[k] = AA(x1, x1) * AA(x2, x2) - AA(x1, x2) * AA(x2, x1);
        double w = 0;
        for (int i = 0; i < nc; i++) {
            if (AA(c0 + i, x2) != 0)
                return 0;
            if (AA(c0 + i, x1) != 0) {
                if (c->r >= 0 && c->r != i)
                    return 0;
                c->r = i;
                w = AA(c0 + i, x1);
            }
        }
        const double beta = big > 0 ? AA(x2, c0 + jref) / c->u[jref] : 0;
        for (int j = 0; j < nc; j++)
            if (fabs(AA(x2, c0 + j) - beta * c->u[j]) > 1e-13 * fabs(beta * c->u[j]) + 1e-300)
                return 0;
        c->cw[k] = AA(x1, x2) * w * beta;
    }
    if (c->r < 0)
        c->r = 0; /* nothing couples: the open-loop poles */
    for (int j = 0; j < nc; j++)
        for (int i = 0; i < nc; i++)
            c->C[i + j * nc] = AA(c0 + i, c0 + j);
    double Cw[CHAR_MAXC * CHAR_MAXC];
    memcpy(Cw, c->C, (size_t)nc * nc * sizeof *Cw);
    return pz_eig(nc, Cw, c->mu) == HDA_OK;
}

/* The roots of s^2 - tr s + det, the larger first and the other from the
 * product when they are real, so that neither is lost to cancellation. */
static void quadratic_roots(double tr, double det, double complex *r1, double complex *r2)
{
    const double h = 0.5 * tr, disc = h * h - det;
    if (disc >= 0) {
        const double big = h >= 0 ? h + sqrt(disc) : h - sqrt(disc);
        *r1 = big;
        *r2 = big != 0 ? det / big : 0;
    } else {
        *r1 = h + I * sqrt(-disc);
        *r2 = h - I * sqrt(-disc);
    }
}

/* Whether z is real to round-off: what the QR would give as real. */
static int is_real(double complex z) { return fabs(cimag(z)) <= 1e-12 * cabs(z); }

/* One step for root i of f from z[i]: Newton's, f / f', or with the other
 * roots' repulsion (rep, Aberth's, which keeps two roots off one root);
 * 0 with the step in *w, -1 where f'/f is not finite. */
static int root_step(const charfn *c, const double complex *z, int N, int i, int repel,
                     double complex *w)
{
    const double complex L = log_derivative(c, z[i]);
    if (!(isfinite(creal(L)) && isfinite(cimag(L))) || L == 0)
        return -1;
    const double complex newton = 1 / L;
    *w = newton;
    if (repel) {
        double complex rep = 0;
        for (int j = 0; j < N; j++)
            if (j != i)
                rep += 1 / (z[i] - z[j]);
        *w = newton / (1 - newton * rep);
    }
    return 0;
}

/* Iterates the roots z[0..m) not marked done (each alone, or with the
 * repulsion of all N roots of z when repel) until every step falls below
 * done_at (squared, relative) or after iters sweeps; the roots left. */
static int iterate_roots(const charfn *c, double complex *z, int m, int N, unsigned char *done,
                         int repel, double done_at, int iters)
{
    int left = 0;
    for (int i = 0; i < m; i++)
        left += !done[i];
    for (int it = 0; it < iters && left; it++)
        for (int i = 0; i < m; i++) {
            if (done[i])
                continue;
            double complex w;
            if (root_step(c, z, N, i, repel, &w)) {
                z[i] *= 1 + 1e-7 * cexp(I * (1.1 + i));
                continue;
            }
            z[i] -= w;
            if (pz_abs2(w) / pz_abs2(z[i]) <= done_at) {
                done[i] = 1;
                left--;
            }
        }
    return left;
}

/* Moves each start z[idx[k]], k < n, by 1e-3 of its size in a direction
 * of its own, so that no two coincide, none sits on a pole of f'/f and a
 * real one can leave the real axis. */
static void kick(double complex *z, const int *idx, int n)
{
    for (int k = 0; k < n; k++) {
        double complex *x = &z[idx[k]];
        const double a = cabs(*x) > 0 ? cabs(*x) : 1;
        *x += 1e-3 * a * cexp(I * (0.4 + 2.3 * idx[k]));
    }
}

/* Newton's iteration from warm, on and above the real axis only: a real
 * matrix's roots are real or come in conjugate pairs, and Newton moves each
 * root alone, so the others are the conjugates (half the work).  Where
 * that fails (a root that does not settle in WARM_ITER sweeps: two real
 * filter poles that must become a pair; two roots that went to one: a mode
 * and the filter it couples with, after a large step of the setting), the
 * roots that settled, one of each coincident pair, are kept as they are,
 * the others start again from the warm roots none of them took, and
 * Aberth's iteration moves those alone against all.  The N roots into z;
 * 0, or -1 when that too fails. */
static int warm_roots(const charfn *c, int N, const double complex *warm, double complex *z)
{
    enum { WARM_ITER = 12 };
    unsigned char done[CHAR_MAXN] = {0};
    double complex h[CHAR_MAXN];
    int m = 0, up = 0, real = 0;
    for (int i = 0; i < N; i++) {
        real += is_real(warm[i]);
        up += !is_real(warm[i]) && cimag(warm[i]) > 0;
    }
    if (2 * up + real != N)
        return -1;
    for (int i = 0; i < N; i++)
        if (is_real(warm[i]) || cimag(warm[i]) > 0)
            h[m++] = warm[i];
    const int stuck = iterate_roots(c, h, m, m, done, 0, 1e-16, WARM_ITER);
    /* The settled roots and their conjugates, apart from one another. */
    int k = 0;
    for (int i = 0; i < m; i++) {
        if (!done[i])
            continue;
        const int pair = !is_real(h[i]);
        int seen = 0;
        for (int j = 0; j < k && !seen; j++)
            seen = pz_abs2(z[j] - h[i]) <= 1e-12 * pz_abs2(h[i]);
        if (seen || k + 1 + pair > N)
            continue;
        z[k++] = h[i];
        if (pair)
            z[k++] = conj(h[i]);
    }
    if (!stuck && k == N)
        return 0;
    /* The rest start from the warm roots the settled ones did not take
     * (each settled root takes its nearest). */
    unsigned char taken[CHAR_MAXN] = {0};
    for (int j = 0; j < k; j++) {
        int best = -1;
        double bd = INFINITY;
        for (int i = 0; i < N; i++)
            if (!taken[i] && pz_abs2(warm[i] - z[j]) < bd) {
                bd = pz_abs2(warm[i] - z[j]);
                best = i;
            }
        taken[best] = 1;
    }
    int idx[CHAR_MAXN], nfree = 0;
    memset(done, 1, (size_t)k);
    for (int i = 0; i < N; i++)
        if (!taken[i]) {
            done[k] = 0;
            idx[nfree++] = k;
            z[k++] = warm[i];
        }
    kick(z, idx, nfree);
    return iterate_roots(c, z, N, N, done, 1, 1e-12, CHAR_ITER) ? -1 : 0;
}

/* The N roots of f: from warm (N roots) when given, by warm_roots; else by
 * Aberth's iteration, whose repulsion keeps them apart, from the open-loop
 * poles, kicked.  A root is done when its step falls below 1e-8 (Newton)
 * or 1e-6 (Aberth) of its size, which leaves about the step squared or
 * cubed relative to the roots' separation; one that cannot get there
 * (where f'/f loses digits, beside a nearly uncoupled open-loop pole) fails
 * the call, as do roots that fail the checks below.  0 with the roots in
 * z, or -1. */
static int char_roots(const charfn *c, int N, const double *A, const double complex *warm,
                      double complex *z)
{
    const int n = c->n, nc = c->nc;
    if (N < 1 || N > CHAR_MAXN)
        return -1;
    if (warm) {
        if (warm_roots(c, N, warm, z))
            return -1;
    } else {
        unsigned char done[CHAR_MAXN] = {0};
        int idx[CHAR_MAXN];
        for (int k = 0; k < n; k++)
            quadratic_roots(c->tr[k], c->det[k], &z[2 * k], &z[2 * k + 1]);
        for (int i = 0; i < nc; i++)
            z[2 * n + i] = c->mu[i];
        for (int i = 0; i < N; i++)
            idx[i] = i;
        kick(z, idx, N);
        if (iterate_roots(c, z, N, N, done, 1, 1e-12, CHAR_ITER))
            return -1;
    }
    /* The roots' sum and sum of squares against tr A and tr A^2. */
    double complex s1 = 0, s2 = 0;
    double a1 = 0, a2 = 0, t1 = 0, t2 = 0;
    for (int i = 0; i < N; i++) {
        s1 += z[i];
        s2 += z[i] * z[i];
        a1 += cabs(z[i]);
        a2 += cabs(z[i]) * cabs(z[i]);
        t1 += AA(i, i);
        for (int j = 0; j < N; j++)
            t2 += AA(i, j) * AA(j, i);
    }
    if (!(cabs(s1 - t1) <= 1e-9 * a1 && cabs(s2 - t2) <= 1e-9 * a2))
        return -1;
    /* A real matrix's complex roots come in conjugate pairs: one without its
     * partner to 1e-10 did not converge where it was left.  The partner is
     * then made the exact conjugate, as the QR gives it. */
    for (int i = 0; i < N; i++) {
        if (is_real(z[i]))
            continue;
        int j = 0;
        while (j < N && !(j != i && pz_abs2(z[j] - conj(z[i])) <= 1e-20 * pz_abs2(z[i])))
            j++;
        if (j == N)
            return -1;
        if (cimag(z[i]) > 0)
            z[j] = conj(z[i]);
    }
    /* Real roots come out with round-off imaginary parts: made real, as the
     * QR gives them. */
    for (int i = 0; i < N; i++)
        if (is_real(z[i]))
            z[i] = creal(z[i]);
    return 0;
}
#undef AA

/* Whether loop j feeds nothing back: its PPF output gain g is 0, as for a
 * controller not yet tuned while those above it are (pz_prepare). */
static int idle(const pz_ctrl *c) { return c->amp.gain * c->g == 0; }

/* pz_ss_poles of s with its idle loops taken out.  With g = 0 nothing
 * drives an idle loop's amplifier, and its filter drives nothing, so the
 * state matrix is block triangular: the poles are those of the loops that
 * act (one alone gets the characteristic function) and, in closed form,
 * each idle loop's own: its filter's pair, its low-pass stages' -omega_a
 * (a Jordan block, which the QR would spread by eps^(1/order)) and its
 * delay's pair. */
static int poles_without_idle(const pz_modal *s, double complex *lambda)
{
    const int n = s->n, nl = s->nl;
    double *b = malloc(((size_t)2 * n * nl + (size_t)nl * nl) * sizeof *b);
    const pz_ctrl **ctrl = malloc((size_t)nl * sizeof *ctrl);
    int *act = malloc((size_t)nl * sizeof *act), na = 0;
    if (!b || !ctrl || !act) {
        free(b);
        free(ctrl);
        free(act);
        return pz_host->error(HDA_ENOMEM, "out of memory for the state-space model");
    }
    double *c = b + (size_t)n * nl, *D = c + (size_t)n * nl;
    for (int j = 0; j < nl; j++)
        if (!idle(s->ctrl[j]))
            act[na++] = j;
    for (int a = 0; a < na; a++) {
        ctrl[a] = s->ctrl[act[a]];
        for (int k = 0; k < n; k++) {
            b[k + (size_t)a * n] = s->b[k + (size_t)act[a] * n];
            c[a + (size_t)k * na] = s->c[act[a] + (size_t)k * nl];
        }
        for (int e = 0; s->D && e < na; e++)
            D[a + (size_t)e * na] = s->D[act[a] + (size_t)act[e] * nl];
    }
    const pz_modal r = {n, na, s->w, s->zeta, b, c, s->D ? D : NULL, ctrl, s->warm};
    int rc = pz_ss_poles(&r, lambda);
    int k = pz_ss_size(&r);
    for (int j = 0; !rc && j < nl; j++) {
        const pz_ctrl *q = s->ctrl[j];
        if (!idle(q))
            continue;
        const double wc = 2 * M_PI * q->fc;
        quadratic_roots(-2 * q->zeta * wc, wc * wc, &lambda[k], &lambda[k + 1]);
        k += 2;
        for (int st = 0; q->amp.bandwidth > 0 && st < q->amp.order; st++)
            lambda[k++] = -2 * M_PI * q->amp.bandwidth;
        if (q->amp.delay > 0) {
            const double wd = sqrt(12.0) / q->amp.delay, zd = 3.0 / sqrt(12.0);
            quadratic_roots(-2 * zd * wd, wd * wd, &lambda[k], &lambda[k + 1]);
            k += 2;
        }
    }
    free(b);
    free(ctrl);
    free(act);
    return rc;
}

int pz_ss_poles(const pz_modal *s, double complex *lambda)
{
    int nidle = 0;
    for (int j = 0; j < s->nl; j++)
        nidle += idle(s->ctrl[j]);
    if (nidle > 0 && s->nl > 1)
        return poles_without_idle(s, lambda);
    const int N = pz_ss_size(s);
    double *A = malloc(((size_t)N * N + N) * sizeof *A);
    if (!A)
        return pz_host->error(HDA_ENOMEM, "out of memory for the state-space model");
    int rc = build(s, N, A, A + (size_t)N * N);
    charfn c;
    pz_warm *wm = s->warm;
    int found = 0;
    if (!rc && s->nl == 1 && use_char && N <= PZ_WARM_MAX && char_setup(&c, s->n, N, A)) {
        found = wm && wm->N == N && !char_roots(&c, N, A, wm->z, lambda);
        found = found || !char_roots(&c, N, A, NULL, lambda);
    }
    if (!rc && !found)
        rc = pz_eig(N, A, lambda);
    if (!rc && wm && N <= PZ_WARM_MAX) {
        wm->N = N;
        memcpy(wm->z, lambda, (size_t)N * sizeof *lambda);
    }
    free(A);
    return rc;
}

double pz_ss_worst(const pz_modal *s, const double complex *lam, int N)
{
    double wmax = 0, w = -INFINITY;
    for (int k = 0; k < s->n; k++)
        wmax = fmax(wmax, s->w[k]);
    for (int k = 0; k < N; k++) {
        /* Relative to the pole's size, so that undamped modes the loop
         * cannot see (Re = round-off) count as stable; a real pole near the
         * origin, where a static limit is crossed, counts against the
         * highest modal frequency's scale. */
        const double scale = fmax(cabs(lam[k]), 1e-6 * wmax);
        w = fmax(w, creal(lam[k]) / (scale > 0 ? scale : 1.0));
    }
    return w;
}

int pz_ss_stable(const pz_modal *s, double *worst)
{
    const int N = pz_ss_size(s);
    double complex *lam = malloc((size_t)N * sizeof *lam);
    if (!lam)
        return -pz_host->error(HDA_ENOMEM, "out of memory for the closed-loop poles");
    int rc = pz_ss_poles(s, lam);
    if (rc) {
        free(lam);
        return -rc;
    }
    const double w = pz_ss_worst(s, lam, N);
    free(lam);
    if (worst)
        *worst = w;
    return w <= PZ_STABLE_TOL;
}
