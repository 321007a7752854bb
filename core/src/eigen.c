/* Lowest real eigenmodes of (Re K, M) by shift-invert Lanczos on a banded
 * Cholesky factorisation of K - sigma M: O(N b^2) per solve. */
#include <float.h>
#include <cblas.h>
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "hda/hda.h"

const char *hda_mode_kind_name(hda_mode_kind k)
{
    switch (k) {
    case HDA_MODE_BENDING: return "bending";
    case HDA_MODE_AXIAL: return "axial";
    case HDA_MODE_RIGID: return "rigid";
    }
    return "?";
}

void hda_modes_free(hda_modes *modes)
{
    if (!modes)
        return;
    free(modes->lambda);
    free(modes->freq_hz);
    free(modes->phi);
    free(modes->kind);
    free(modes);
}

int hda_modes_bending(const hda_modes *modes, int r)
{
    int count = 0;
    for (int i = 0; i < modes->n; i++)
        if (modes->kind[i] == HDA_MODE_BENDING && ++count == r)
            return i;
    return -1;
}

/* A reference eigenvalue of the bare beam (first pinned-pinned mode), which
 * sets the shift and the rigid-body threshold. */
static double lambda_ref(const hda_model *m)
{
    const hda_beam *b = &m->beam;
    const double k = M_PI / b->length;
    return pow(k, 4) * b->youngs_modulus * b->thickness * b->thickness / (12.0 * b->density);
}

typedef struct solve_ws {
    int n, kd;
    double *chol; /* Cholesky factor of K - sigma M, 'U' band */
    const hda_band *M;
    double *tmp;
} solve_ws;

/* Solves (U^T U) x = b with the band Cholesky factor of dpbtrf.  Written out
 * rather than calling dpbtrs because the two band triangular solves are tiny
 * and OpenBLAS spent more time scheduling threads for them than solving. */
static void chol_solve(const solve_ws *w, double *x)
{
    const int n = w->n, kd = w->kd, ld = kd + 1;
    const double *U = w->chol;
    for (int j = 0; j < n; j++) { /* U^T y = b */
        const double *col = U + (size_t)j * ld + kd - j;
        double s = x[j];
        for (int i = j - kd > 0 ? j - kd : 0; i < j; i++)
            s -= col[i] * x[i];
        x[j] = s / col[j];
    }
    for (int j = n - 1; j >= 0; j--) { /* U x = y */
        const double *col = U + (size_t)j * ld + kd - j;
        const double xj = x[j] /= col[j];
        for (int i = j - kd > 0 ? j - kd : 0; i < j; i++)
            x[i] -= col[i] * xj;
    }
}

/* Dense fallback for models too small for Lanczos. */
static int dense_eig(const hda_band *K, const hda_band *M, double *lambda, double *vec)
{
    const int n = K->n, kd = K->kd;
    double *B = calloc((size_t)n * n, sizeof *B);
    if (!B)
        return hda_error(HDA_ENOMEM, "out of memory in the dense eigen solver");
    memset(vec, 0, (size_t)n * n * sizeof *vec);
    for (int j = 0; j < n; j++)
        for (int i = j - kd > 0 ? j - kd : 0; i <= j; i++) {
            vec[i + (size_t)j * n] = vec[j + (size_t)i * n] = K->ab[kd + i - j + (size_t)j * (kd + 1)];
            B[i + (size_t)j * n] = B[j + (size_t)i * n] = M->ab[kd + i - j + (size_t)j * (kd + 1)];
        }
    int info = LAPACKE_dsygv(LAPACK_COL_MAJOR, 1, 'V', 'U', n, vec, n, B, n, lambda);
    free(B);
    return info ? hda_error(HDA_ENUMERIC, "dense eigen solve failed (info %d)", info) : HDA_OK;
}

/* M q for the Lanczos vector q into Mq, and the M-norm of q. */
static double m_norm(const hda_band *M, const double *q, double *Mq)
{
    hda_band_symv(M, q, Mq);
    double s = 0;
    for (int i = 0; i < M->n; i++)
        s += q[i] * Mq[i];
    return sqrt(fmax(s, 0.0));
}

/* Removes from w its M-projection on the j basis vectors Q (MQ = M Q),
 * classical Gram-Schmidt twice (enough to keep Q M-orthonormal to round-off
 * whatever the loss in one pass), as matrix-vector products; the
 * coefficients of both passes summed into c (may be NULL); h holds j. */
static void m_orthogonalise(int n, int j, const double *Q, const double *MQ, double *w, double *c,
                            double *h)
{
    for (int pass = 0; pass < 2; pass++) {
        cblas_dgemv(CblasColMajor, CblasTrans, n, j, 1.0, MQ, n, w, 1, 0.0, h, 1);
        cblas_dgemv(CblasColMajor, CblasNoTrans, n, j, -1.0, Q, n, h, 1, 1.0, w, 1);
        if (c)
            for (int i = 0; i < j; i++)
                c[i] += h[i];
    }
}

/* The Ritz values of the j-step tridiagonal (alpha, beta) into theta
 * (ascending) and its eigenvectors into Z (j x j); whether the nev largest
 * have converged: each residual |beta_j z_j| within 1e-14 of its theta. */
static int ritz(int j, const double *alpha, const double *beta, double bj, int nev, double *theta,
                double *e, double *Z, int *done)
{
    memcpy(theta, alpha, (size_t)j * sizeof *theta);
    if (j > 1)
        memcpy(e, beta, (size_t)(j - 1) * sizeof *e);
    const int info = LAPACKE_dstev(LAPACK_COL_MAJOR, 'V', j, theta, e, Z, j);
    if (info)
        return hda_error(HDA_ENUMERIC, "the Lanczos tridiagonal eigenproblem failed (info %d)",
                         info);
    *done = j >= nev;
    for (int k = j - nev; *done && k < j; k++)
        *done = fabs(bj * Z[(j - 1) + (size_t)k * j]) <= 1e-14 * fabs(theta[k]);
    return HDA_OK;
}

/* nev eigenpairs nearest sigma (from below), ascending, M-orthonormal, by
 * Lanczos on the shift-invert operator (K - sigma M)^-1 M, M-symmetric,
 * with full reorthogonalisation and no restart: its eigenvalues
 * 1 / (lambda - sigma) fall off as fast as the bending modes' lambda rise
 * (as r^4), so the lowest ones converge to round-off in 2 nev + 4 to
 * 2 nev + 6 steps (measured on the paper cantilever's design); a Ritz pair
 * is accepted when its residual is within 1e-14 of its Ritz value, near the
 * machine precision ARPACK's tolerance 0 asked for.
 * Written out rather than calling ARPACK, which this replaced: ARPACK keeps
 * a run's state in SAVE variables, so its runs had to be serialised on one
 * lock, and hda design -j's and sweep's workers waited there for a sixth
 * of their time.  This one is reentrant (LAPACK's dstev on the tridiagonal
 * is too).  A breakdown (an invariant subspace, as with a multiple
 * eigenvalue: a free-free beam's rigid modes) goes on from a new start
 * vector M-orthogonal to the basis.  *converged is 0 when the whole space
 * was spanned without nev converged pairs (it cannot happen in exact
 * arithmetic; the caller then retries). */
static int lanczos(const hda_band *K, const hda_band *M, double sigma, int nev, double *lambda,
                   double *vec, int *converged)
{
    *converged = 1;
    const int n = K->n, kd = K->kd, ld = kd + 1;
    solve_ws w = {n, kd, malloc((size_t)ld * n * sizeof(double)), M, NULL};
    /* Room for cap basis vectors (and M times each), grown as needed. */
    int cap = 2 * nev + 30 < n ? 2 * nev + 30 : n + 1;
    double *Q = malloc((size_t)n * cap * sizeof *Q);
    double *MQ = malloc((size_t)n * cap * sizeof *MQ);
    double *alpha = calloc((size_t)n, sizeof *alpha), *beta = calloc((size_t)n, sizeof *beta);
    double *theta = malloc((size_t)n * sizeof *theta), *e = malloc((size_t)n * sizeof *e);
    double *c = malloc((size_t)n * sizeof *c), *h = malloc((size_t)n * sizeof *h);
    double *Z = NULL;
    int rc = HDA_OK;
    if (!w.chol || !Q || !MQ || !alpha || !beta || !theta || !e || !c || !h) {
        rc = hda_error(HDA_ENOMEM, "out of memory in the eigen solver");
        goto done;
    }
    for (size_t k = 0; k < (size_t)ld * n; k++)
        w.chol[k] = K->ab[k] - sigma * M->ab[k];
    int info = LAPACKE_dpbtrf_work(LAPACK_COL_MAJOR, 'U', n, kd, w.chol, ld);
    if (info) {
        rc = hda_error(HDA_ENUMERIC, "K - sigma M is not positive definite (pivot %d): the "
                       "stiffness is not positive semi-definite", info);
        goto done;
    }
    /* A fixed start vector keeps runs reproducible; so do the restarts'. */
    for (int i = 0; i < n; i++)
        Q[i] = 1.0 + 0.1 * sin(1.7 * i);
    int restarts = 0, j = 0, done_ = 0;
    double bj = m_norm(M, Q, MQ);
    for (int i = 0; i < n; i++)
        Q[i] /= bj, MQ[i] /= bj;
    /* The first check after 2 nev + 4 steps, where the wanted pairs
     * converge (checks before it only cost tridiagonal eigenproblems), then
     * every 2. */
    int check = 2 * nev + 4 < n ? 2 * nev + 4 : n;
    while (!done_) {
        if (j + 2 > cap) {
            const int grown = cap + cap / 2 < n + 1 ? cap + cap / 2 : n + 1;
            double *q2 = realloc(Q, (size_t)n * grown * sizeof *Q);
            Q = q2 ? q2 : Q;
            double *m2 = q2 ? realloc(MQ, (size_t)n * grown * sizeof *MQ) : NULL;
            MQ = m2 ? m2 : MQ;
            if (!m2) {
                rc = hda_error(HDA_ENOMEM, "out of memory in the eigen solver");
                goto done;
            }
            cap = grown;
        }
        const double *mq = MQ + (size_t)j * n;
        double *wn = Q + (size_t)(j + 1) * n, *mw = MQ + (size_t)(j + 1) * n;
        memcpy(wn, mq, (size_t)n * sizeof *wn);
        chol_solve(&w, wn);
        memset(c, 0, (size_t)(j + 1) * sizeof *c);
        m_orthogonalise(n, j + 1, Q, MQ, wn, c, h);
        alpha[j] = c[j];
        bj = m_norm(M, wn, mw);
        j++;
        /* Breakdown: w lies in the span of Q to round-off. */
        const int breakdown = j < n && !(bj > 1e-10 * fabs(alpha[j - 1]));
        if (j == check || j == n || breakdown) {
            free(Z);
            Z = malloc((size_t)j * j * sizeof *Z);
            if (!Z) {
                rc = hda_error(HDA_ENOMEM, "out of memory in the eigen solver");
                goto done;
            }
            if ((rc = ritz(j, alpha, beta, breakdown ? 0.0 : bj, nev, theta, e, Z, &done_)))
                goto done;
            if (j == n && !done_) {
                *converged = 0;
                goto done;
            }
            check = j + 2 < n ? j + 2 : n;
        }
        if (done_)
            break;
        if (breakdown) {
            /* A new direction, M-orthogonal to the basis: beta 0 splits T. */
            restarts++;
            for (int i = 0; i < n; i++)
                wn[i] = sin(0.37 * (i + 1) * (restarts + 2)) + 0.5;
            m_orthogonalise(n, j, Q, MQ, wn, NULL, h);
            bj = m_norm(M, wn, mw);
            if (!(bj > 0)) {
                *converged = 0;
                goto done;
            }
            beta[j - 1] = 0;
        } else {
            beta[j - 1] = bj;
        }
        for (int i = 0; i < n; i++)
            wn[i] /= bj, mw[i] /= bj;
    }
    /* The nev largest Ritz values, largest first, are the lowest lambda. */
    for (int k = 0; k < nev; k++) {
        const int col = j - 1 - k;
        cblas_dgemv(CblasColMajor, CblasNoTrans, n, j, 1.0, Q, n, Z + (size_t)col * j, 1, 0.0,
                    vec + (size_t)k * n, 1);
        lambda[k] = sigma + 1.0 / theta[col];
    }
done:
    free(w.chol);
    free(Q);
    free(MQ);
    free(alpha);
    free(beta);
    free(theta);
    free(e);
    free(c);
    free(h);
    free(Z);
    return rc;
}

/* The eigenvalue below which a mode is rigid, for the Rayleigh quotients of
 * rayleigh().  A rigid mode's quotient is round-off, which grows with the
 * mesh and the slenderness, as eps times the largest K_ii / M_ii does (for
 * the axial fields that is E / (rho l^2) of the shortest element).
 * Measured, as a share of lref: 1e-9 on the paper's beam at 120 elements
 * (threshold 2e-5), 4e-8 on a steel strip with L/h = 2000 at 97 elements
 * (threshold 3e-4), 1e-5 with L/h = 4000 and a CLD patch at 1000 elements
 * (threshold 1e-3); a fixed 1e-7 lref called the axial translation of such
 * strips an axial mode.  Elastic bending modes lie far above: beta L = pi/2
 * (roller-sliding, the lowest of any supports) gives lref / 16.  So the
 * threshold is 100 eps max K_ii / M_ii, at least 1e-7 lref, at most 1e-3
 * lref (round-off reaches that only past 3000 elements, 2e-3 at 10000 on
 * the L/h = 2000 strip, far beyond a config's HDA_MAX_ELEMENTS). */
static double rigid_threshold(const hda_model *m, const hda_band *K, double lref)
{
    double q = 0.0;
    for (int i = 0; i < K->n; i++) {
        const double k = K->ab[K->kd + (size_t)i * (K->kd + 1)];
        const double mass = m->M.ab[m->M.kd + (size_t)i * (m->M.kd + 1)];
        if (mass > 0 && k / mass > q)
            q = k / mass;
    }
    return fmin(fmax(100 * DBL_EPSILON * q, 1e-7 * lref), 1e-3 * lref);
}

/* What each global DOF moves, into kind_of[ndof]: w and theta are
 * transverse, a field's DOFs are of its kind, a patch's own DOFs of theirs. */
static void dof_kinds(const hda_model *m, hda_field_kind *kind_of)
{
    for (int d = 0; d < m->ndof; d++)
        kind_of[d] = HDA_FIELD_INTERNAL;
    for (int i = 0; i <= m->ne; i++)
        for (int s = 0; s < HDA_NSLOT; s++) {
            int d = m->dof[i * HDA_NSLOT + s];
            if (d >= 0)
                kind_of[d] = s <= HDA_SLOT_THETA ? HDA_FIELD_TRANSVERSE : hda_field_kind_of(s - 1);
        }
    for (int p = 0; p < m->npatch; p++)
        for (int k = 0; k < m->patch[p].nown; k++)
            if (m->patch[p].own0 >= 0)
                kind_of[m->patch[p].own0 + k] = m->patch[p].own_kind[k];
}

/* Kinetic energy of the transverse DOFs (w, theta, fields and own DOFs
 * declared transverse) against that of the transverse and axial ones
 * together decides the kind (internal DOFs count for neither); below rigid
 * an eigenvalue is a rigid mode; the sign makes the largest transverse
 * displacement positive.  scratch holds 3 ndof values. */
static hda_mode_kind classify(const hda_model *m, const hda_field_kind *kind_of, double *phi,
                              double lambda, double rigid, double *scratch)
{
    const int n = m->ndof;
    double *pw = scratch, *pm = scratch + n, *y = scratch + 2 * n;
    double wmax = 0.0;
    for (int d = 0; d < n; d++) {
        pw[d] = kind_of[d] == HDA_FIELD_TRANSVERSE ? phi[d] : 0.0;
        pm[d] = kind_of[d] == HDA_FIELD_INTERNAL ? 0.0 : phi[d];
    }
    for (int i = 0; i <= m->ne; i++) {
        int dw = m->dof[i * HDA_NSLOT + HDA_SLOT_W];
        if (dw >= 0 && fabs(phi[dw]) > fabs(wmax))
            wmax = phi[dw];
    }
    hda_band_symv(&m->M, pw, y);
    double tb = 0.0, tt = 0.0;
    for (int i = 0; i < n; i++)
        tb += pw[i] * y[i];
    hda_band_symv(&m->M, pm, y);
    for (int i = 0; i < n; i++)
        tt += pm[i] * y[i];
    if (wmax < 0)
        for (int i = 0; i < n; i++)
            phi[i] = -phi[i];
    if (fabs(lambda) < rigid)
        return HDA_MODE_RIGID;
    return tb >= 0.5 * tt ? HDA_MODE_BENDING : HDA_MODE_AXIAL;
}

/* The Rayleigh quotient of phi into *lambda, with the strain energy summed
 * element by element: the vector's error enters squared, and the element
 * sums avoid the eps N^4 cancellation of phi^T K phi on fine meshes, so this
 * is both the refined eigenvalue and what tells a rigid mode (zero strain
 * energy up to round-off) from an elastic one.  U holds ne * nlayer values,
 * y ndof; *lambda is kept when phi has no kinetic energy. */
static int rayleigh(const hda_model *m, double f_ref, const double *phi, double *U, double *y,
                    double *lambda)
{
    int rc = hda_energy_elements(m, f_ref, phi, U);
    if (rc)
        return rc;
    double two_u = 0.0, t = 0.0;
    for (int k = 0; k < m->ne * m->nlayer; k++)
        two_u += 2.0 * U[k];
    hda_band_symv(&m->M, phi, y);
    for (int k = 0; k < m->ndof; k++)
        t += phi[k] * y[k];
    if (t > 0)
        *lambda = two_u / t;
    return HDA_OK;
}

int hda_modes_solve(const hda_model *m, double f_ref, int nbending, hda_modes **out)
{
    *out = NULL;
    const int n = m->ndof;
    if (nbending < 1)
        return hda_error(HDA_EINPUT, "at least one mode must be asked for");
    hda_band K = {n, m->kd, malloc((size_t)(m->kd + 1) * n * sizeof(double))};
    if (!K.ab)
        return hda_error(HDA_ENOMEM, "out of memory for the stiffness matrix");
    int rc = hda_model_stiffness_real(m, f_ref, &K);
    if (rc) {
        free(K.ab);
        return rc;
    }
    const double lref = lambda_ref(m);
    const double sigma = -0.05 * lref, rigid = rigid_threshold(m, &K, lref);
    hda_modes *md = calloc(1, sizeof *md);
    double *lambda = NULL, *vec = NULL, *scratch = malloc(3 * (size_t)n * sizeof *scratch);
    double *U = malloc((size_t)m->ne * m->nlayer * sizeof *U);
    hda_field_kind *kind_of = malloc((size_t)n * sizeof *kind_of);
    hda_mode_kind *kind = NULL;
    if (!md || !scratch || !U || !kind_of) {
        rc = hda_error(HDA_ENOMEM, "out of memory for the modes");
        goto fail;
    }
    dof_kinds(m, kind_of);
    /* One spare mode; when rigid or axial modes crowd the wanted bending ones
     * out, or Lanczos does not converge on them all, ask for twice as many
     * until enough elastic bending modes are in (at worst the dense solve). */
    int nev = nbending + 1, got = 0, last = -1;
    for (;;) {
        const int dense = nev >= n - 1 || n <= 40;
        const int nv = dense ? n : nev;
        free(lambda);
        free(vec);
        free(kind);
        lambda = malloc((size_t)n * sizeof *lambda);
        vec = malloc((size_t)n * (dense ? n : nv) * sizeof *vec);
        kind = malloc((size_t)n * sizeof *kind);
        if (!lambda || !vec || !kind) {
            rc = hda_error(HDA_ENOMEM, "out of memory for the modes");
            goto fail;
        }
        int converged = 1;
        rc = dense ? dense_eig(&K, &m->M, lambda, vec)
                   : lanczos(&K, &m->M, sigma, nv, lambda, vec, &converged);
        if (rc)
            goto fail;
        if (!converged) {
            nev *= 2;
            continue;
        }
        got = 0;
        last = -1;
        for (int i = 0; i < nv; i++) {
            double *phi = vec + (size_t)i * n;
            if ((rc = rayleigh(m, f_ref, phi, U, scratch + 2 * (size_t)n, &lambda[i])))
                goto fail;
            kind[i] = classify(m, kind_of, phi, lambda[i], rigid, scratch);
            if (kind[i] == HDA_MODE_RIGID)
                lambda[i] = 0.0;
            if (kind[i] == HDA_MODE_BENDING && ++got == nbending && last < 0)
                last = i;
        }
        if (last >= 0)
            break;
        if (dense) {
            rc = hda_error(HDA_EINPUT, "the model has only %d bending modes; %d were asked for "
                           "(refine the mesh)", got, nbending);
            goto fail;
        }
        nev *= 2;
    }
    md->n = last + 1;
    md->ndof = n;
    md->f_ref = f_ref;
    md->lambda = lambda;
    md->kind = kind;
    md->phi = vec;
    md->freq_hz = malloc((size_t)md->n * sizeof *md->freq_hz);
    if (!md->freq_hz) {
        rc = hda_error(HDA_ENOMEM, "out of memory for the modes");
        goto fail;
    }
    for (int i = 0; i < md->n; i++)
        md->freq_hz[i] = sqrt(fmax(lambda[i], 0.0)) / (2 * M_PI);
    free(K.ab);
    free(scratch);
    free(U);
    free(kind_of);
    *out = md;
    return HDA_OK;
fail:
    free(K.ab);
    free(scratch);
    free(U);
    free(kind_of);
    free(lambda);
    free(vec);
    free(kind);
    free(md);
    return rc;
}
