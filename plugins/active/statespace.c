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

int pz_ss_poles(const pz_modal *s, double complex *lambda)
{
    const int N = pz_ss_size(s);
    double *A = malloc(((size_t)N * N + N) * sizeof *A);
    if (!A)
        return pz_host->error(HDA_ENOMEM, "out of memory for the state-space model");
    int rc = build(s, N, A, A + (size_t)N * N);
    if (!rc)
        rc = pz_eig(N, A, lambda);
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
