/* Lowest real eigenmodes of (Re K, M) by ARPACK's shift-invert Lanczos on a
 * banded Cholesky factorisation of K - sigma M: O(N b^2) per solve. */
#include <arpack/arpack.h>
#include <float.h>
#include <lapacke.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include "hda/hda.h"

/* ARPACK is not reentrant: dsaupd and the routines under it (dsaup2,
 * dsaitr, dgetv0) keep a reverse-communication run's state in SAVE
 * variables and time themselves into a COMMON block (libarpack.so.2 has
 * 2.2 kB of .bss and the debug_/timing_ blocks), so two runs at once on
 * different threads (hda design -j) corrupt each other.  One run at a time,
 * process-wide; the Lanczos runs take 1.2 % of a design's time (perf on
 * the paper cantilever), so the workers seldom wait here. */
static pthread_mutex_t arpack_lock = PTHREAD_MUTEX_INITIALIZER;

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

/* nev eigenpairs nearest sigma (from below), ascending, M-orthonormal.
 * *converged is 0, with no error recorded, when ARPACK stopped with fewer
 * than nev converged Ritz pairs: the caller retries with more vectors. */
static int lanczos(const hda_band *K, const hda_band *M, double sigma, int nev, double *lambda,
                   double *vec, int *converged)
{
    *converged = 1;
    const int n = K->n, kd = K->kd, ld = kd + 1;
    solve_ws w = {n, kd, malloc((size_t)ld * n * sizeof(double)), M, NULL};
    /* ARPACK's recommended minimum 2 nev + 1 Lanczos vectors: more vectors
     * cost more per restart than the restarts they save here (measured:
     * 0.31 ms against 0.7 ms with 2 nev + 20 at 100 elements). */
    const int ncv = n < 2 * nev + 1 ? n : 2 * nev + 1;
    const int lworkl = ncv * (ncv + 8);
    double *resid = calloc((size_t)n, sizeof *resid);
    double *v = malloc((size_t)n * ncv * sizeof *v);
    double *workd = malloc(3 * (size_t)n * sizeof *workd);
    double *workl = malloc((size_t)lworkl * sizeof *workl);
    double *d = malloc((size_t)ncv * sizeof *d);
    int *select = calloc((size_t)ncv, sizeof *select);
    int rc = HDA_OK;
    if (!w.chol || !resid || !v || !workd || !workl || !d || !select) {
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
    /* A fixed, non-random start vector keeps runs reproducible. */
    for (int i = 0; i < n; i++)
        resid[i] = 1.0 + 0.1 * sin(1.7 * i);
    int iparam[11] = {0}, ipntr[14] = {0};
    iparam[0] = 1;    /* exact shifts */
    iparam[2] = 1000; /* max iterations */
    iparam[6] = 3;    /* shift-invert mode */
    int ido = 0;
    info = 1;
    pthread_mutex_lock(&arpack_lock);
    for (;;) {
        dsaupd_c(&ido, "G", n, "LM", nev, 0.0, resid, ncv, v, n, iparam, ipntr, workd, workl,
                 lworkl, &info);
        double *x = workd + ipntr[0] - 1, *y = workd + ipntr[1] - 1;
        if (ido == -1) {
            hda_band_symv(M, x, y);
            chol_solve(&w, y);
        } else if (ido == 1) {
            memcpy(y, workd + ipntr[2] - 1, (size_t)n * sizeof *y);
            chol_solve(&w, y);
        } else if (ido == 2) {
            hda_band_symv(M, x, y);
        } else {
            break;
        }
    }
    if (info < 0 || (info != 0 && info != 1)) {
        pthread_mutex_unlock(&arpack_lock);
        rc = hda_error(HDA_ENUMERIC, "ARPACK dsaupd failed (info %d)", info);
        goto done;
    }
    if (iparam[4] < nev) {
        /* A multiple eigenvalue with more copies than Ritz vectors (the
         * three rigid modes of a free-free beam against nev = 2) defeats
         * single-vector Lanczos; more vectors resolve the cluster. */
        pthread_mutex_unlock(&arpack_lock);
        *converged = 0;
        goto done;
    }
    dseupd_c(1, "A", select, d, vec, n, sigma, "G", n, "LM", nev, 0.0, resid, ncv, v, n, iparam,
             ipntr, workd, workl, lworkl, &info);
    pthread_mutex_unlock(&arpack_lock);
    if (info) {
        rc = hda_error(HDA_ENUMERIC, "ARPACK dseupd failed (info %d)", info);
        goto done;
    }
    /* dseupd returns ascending eigenvalues already; sort defensively. */
    for (int i = 1; i < nev; i++)
        for (int j = i; j > 0 && d[j] < d[j - 1]; j--) {
            double t = d[j];
            d[j] = d[j - 1];
            d[j - 1] = t;
            for (int k = 0; k < n; k++) {
                double s = vec[k + (size_t)j * n];
                vec[k + (size_t)j * n] = vec[k + (size_t)(j - 1) * n];
                vec[k + (size_t)(j - 1) * n] = s;
            }
        }
    memcpy(lambda, d, (size_t)nev * sizeof *lambda);
done:
    free(w.chol);
    free(resid);
    free(v);
    free(workd);
    free(workl);
    free(d);
    free(select);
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
