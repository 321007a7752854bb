/* A reduced closed-loop frequency response: the model's real modes with
 * their modal stiffness re-evaluated at each frequency, plus the static
 * flexibility of the modes left out, and the loops closed on the small
 * loop-by-loop system.  Tuning and saturation call it thousands of times,
 * which the banded solve of the full model could not afford. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "active.h"

static size_t open_stride(const pz_rom *rom);

/* y = A x over columns j0..j1 of a symmetric band matrix in the core's 'U'
 * layout (the rows they reach, from j0 - kd to j1, are written; when the
 * other columns are zero, that is A x there). */
static void band_symv_columns(const hda_band *A, int j0, int j1, const double *x, double *y)
{
    const int kd = A->kd, ld = kd + 1, lo = j0 - kd > 0 ? j0 - kd : 0;
    memset(y + lo, 0, (size_t)(j1 + 1 - lo) * sizeof *y);
    for (int j = j0; j <= j1; j++) {
        const double *col = &A->ab[(size_t)j * ld + kd - j];
        const int i0 = j - kd > 0 ? j - kd : 0;
        double s = 0;
        for (int i = i0; i < j; i++) {
            s += col[i] * x[i];
            y[i] += col[i] * x[j];
        }
        y[j] += s + col[j] * x[j];
    }
}

/* y = A x. */
static void band_symv(const hda_band *A, const double *x, double *y)
{
    band_symv_columns(A, 0, A->n - 1, x, y);
}

static double dot(int n, const double *a, const double *b)
{
    double s = 0;
    for (int i = 0; i < n; i++)
        s += a[i] * b[i];
    return s;
}

/* The first and last nonzero columns of A into *j0, *j1 (j0 > j1: none). */
static void band_columns(const hda_band *A, int *j0, int *j1)
{
    const int n = A->n, ld = A->kd + 1;
    *j0 = n, *j1 = -1;
    for (int j = 0; j < n; j++)
        for (int i = 0; i < ld; i++)
            if (A->ab[(size_t)j * ld + i] != 0) {
                *j0 = j < *j0 ? j : *j0;
                *j1 = j;
                break;
            }
}

/* x^T A x as dot(n, x, A x) gives it, over columns j0..j1 of A alone (the
 * others are zero): a patch's layer term covers a fraction of the beam.
 * Leaving out zero columns and the zero entries of A x they give changes
 * no partial sum, so the value is the same bits.  y holds n. */
static double band_quadratic(const hda_band *A, int j0, int j1, const double *x, double *y)
{
    if (j0 > j1)
        return 0;
    const int lo = j0 - A->kd > 0 ? j0 - A->kd : 0;
    band_symv_columns(A, j0, j1, x, y);
    return dot(j1 + 1 - lo, x + lo, y + lo);
}

void pz_rom_free(pz_rom *rom)
{
    if (!rom)
        return;
    if (rom->modes)
        pz_host->modes_free(rom->modes);
    free(rom->bend);
    free(rom->w2);
    free(rom->kt);
    free(rom->lam);
    free(rom->lam0);
    free(rom->vary);
    free(rom->pF);
    free(rom->pr);
    free(rom->pB);
    free(rom->pC);
    free(rom->RrB);
    free(rom->RCF);
    free(rom->RCB);
    free(rom->work);
    free(rom->open_f);
    free(rom->open_h);
    free(rom);
}

/* The residual flexibility of the modes the reduced model leaves out,
 * R = sum of phi phi^T / omega^2 over them, is what the static correction
 * adds.  It cannot be K^-1 less the kept modes: K is singular on a free
 * structure, and a Cholesky factor of it is either refused or, with a
 * round-off pivot, garbage that changes with the mesh.  The rigid modes have
 * no flexibility (omega = 0); the elastic modes left out have all of it.
 *
 * With A = K + sigma M (positive definite for sigma > 0) and the projector
 * Q = I - Phi Phi^T M onto the modes left out (Phi: every kept mode, rigid
 * ones included, phi^T M phi = 1), x = Q A^-1 Q^T (g + sigma M x) has R g as
 * its fixed point, and each pass multiplies the error in a left-out mode by
 * sigma / (omega^2 + sigma).  The modes left out all lie above the kept ones,
 * so sigma a thousandth of the highest kept omega^2 gains three digits a pass.
 * A mode the mode solve missed below them would stall the iteration: that is
 * reported, not hidden.  Without a rigid mode among the kept ones (a beam
 * held against rigid motion) K itself is positive definite and sigma is 0:
 * x = Q K^-1 Q^T g is then R g in one pass, not six. */
typedef struct resid_ws {
    const hda_model *m;
    const hda_modes *md;
    double sigma;
    double *ab;          /* Cholesky factor of A, 'U' band */
    double *t, *y, *coef; /* ndof, ndof, n */
} resid_ws;

/* g -= M Phi (Phi^T g): removes the loads the kept modes absorb. */
static void project_load(const resid_ws *w, double *g)
{
    const int N = w->m->ndof, n = w->md->n;
    memset(w->y, 0, (size_t)N * sizeof *w->y);
    for (int k = 0; k < n; k++) {
        const double *phi = w->md->phi + (size_t)k * N, a = dot(N, phi, g);
        for (int i = 0; i < N; i++)
            w->y[i] += a * phi[i];
    }
    band_symv(&w->m->M, w->y, w->t);
    for (int i = 0; i < N; i++)
        g[i] -= w->t[i];
}

/* x -= Phi (Phi^T M x): removes the kept modes from a displacement. */
static void project_disp(const resid_ws *w, double *x)
{
    const int N = w->m->ndof, n = w->md->n;
    band_symv(&w->m->M, x, w->y);
    for (int k = 0; k < n; k++)
        w->coef[k] = dot(N, w->md->phi + (size_t)k * N, w->y);
    for (int k = 0; k < n; k++) {
        const double *phi = w->md->phi + (size_t)k * N;
        for (int i = 0; i < N; i++)
            x[i] -= w->coef[k] * phi[i];
    }
}

/* x = R g (ndof each, distinct); HDA_ENUMERIC when the iteration stalls. */
static int residual_flexibility(resid_ws *w, const double *g, double *x)
{
    const hda_model *m = w->m;
    const int N = m->ndof;
    double *u = malloc(2 * (size_t)N * sizeof *u);
    if (!u)
        return pz_host->error(HDA_ENOMEM, "out of memory for the static correction");
    double *Mx = u + N;
    memset(x, 0, (size_t)N * sizeof *x);
    const int passes = w->sigma > 0 ? 40 : 1;
    for (int it = 0; it < passes; it++) {
        band_symv(&m->M, x, Mx);
        for (int i = 0; i < N; i++)
            u[i] = g[i] + w->sigma * Mx[i];
        project_load(w, u);
        pz_band_solve(N, m->kd, w->ab, u);
        project_disp(w, u);
        double change = 0, size = 0;
        for (int i = 0; i < N; i++) {
            change = fmax(change, fabs(u[i] - x[i]));
            size = fmax(size, fabs(u[i]));
        }
        memcpy(x, u, (size_t)N * sizeof *x);
        if (change <= 1e-15 * size || passes == 1) {
            free(u);
            return HDA_OK;
        }
    }
    free(u);
    return pz_host->error(HDA_ENUMERIC, "the static correction of the reduced model did not "
                          "converge: a mode below the %d kept ones is missing", w->md->n);
}

/* K at the reduced model's frequency plus sigma M into ab ('U' band),
 * factored by pz_band_ldlt: 0, or nonzero when the factorisation is
 * refused; *rc receives a modulus function's failure. */
static int shifted_factor(const pz_rom *rom, double sigma, double *ab, int *rc)
{
    const hda_model *m = rom->m;
    const size_t len = (size_t)(m->kd + 1) * m->ndof;
    memset(ab, 0, len * sizeof *ab);
    for (int t = 0; t < m->nterm; t++) {
        double complex mod;
        if ((*rc = m->term[t].modulus(m->term[t].data, rom->f_ref, m->temperature, &mod)))
            return 0;
        for (size_t k = 0; k < len; k++)
            ab[k] += creal(mod) * m->term[t].S.ab[k];
    }
    for (size_t k = 0; k < len; k++)
        ab[k] += sigma * m->M.ab[k];
    return pz_band_ldlt(m->ndof, m->kd, ab);
}

/* Static residuals x^T R y of the vectors F, r, B_j, C_j. */
static int static_residuals(pz_rom *rom, const double *F, const double *r)
{
    const hda_model *m = rom->m;
    const int N = m->ndof, kd = m->kd, nl = rom->nl, n = rom->n;
    const size_t len = (size_t)(kd + 1) * N;
    double top = 0;
    int rigid = 0;
    for (int k = 0; k < n; k++) {
        top = fmax(top, rom->w2[k]);
        rigid |= rom->modes->kind[k] == HDA_MODE_RIGID;
    }
    resid_ws w = {m, rom->modes, rigid ? 1e-3 * top : 0, calloc(len, sizeof(double)),
                  malloc((size_t)N * sizeof(double)), malloc((size_t)N * sizeof(double)),
                  malloc(((size_t)n + 1) * sizeof(double))};
    double *X = malloc((size_t)N * (nl + 1) * sizeof *X);
    int rc = HDA_OK;
    if (!w.ab || !w.t || !w.y || !w.coef || !X)
        rc = pz_host->error(HDA_ENOMEM, "out of memory for the static correction");
    if (!rc && !(top > 0))
        rc = pz_host->error(HDA_ENUMERIC, "the reduced model has no elastic mode");
    /* K + sigma M; should K refuse its factorisation with no rigid mode
     * kept (a mechanism the mode solve did not call rigid), the shift. */
    int refused = !rc ? shifted_factor(rom, w.sigma, w.ab, &rc) : 0;
    if (!rc && refused && w.sigma == 0) {
        w.sigma = 1e-3 * top;
        refused = shifted_factor(rom, w.sigma, w.ab, &rc);
    }
    if (!rc && refused)
        rc = pz_host->error(HDA_ENUMERIC, "K + sigma M is not positive definite: the stiffness "
                            "at %.4g Hz has a negative eigenvalue", rom->f_ref);
    if (!rc)
        rc = residual_flexibility(&w, F, X);
    for (int j = 0; j < nl && !rc; j++)
        rc = residual_flexibility(&w, m->loop[j].B, X + (size_t)(j + 1) * N);
    if (!rc) {
        rom->RrF = dot(N, r, X);
        for (int j = 0; j < nl; j++) {
            const double *RB = X + (size_t)(j + 1) * N;
            rom->RrB[j] = dot(N, r, RB);
            rom->RCF[j] = dot(N, m->loop[j].C, X);
            for (int i = 0; i < nl; i++)
                rom->RCB[i + (size_t)j * nl] = dot(N, m->loop[i].C, RB);
        }
    }
    free(w.ab);
    free(w.t);
    free(w.y);
    free(w.coef);
    free(X);
    return rc;
}

int pz_rom_new(const hda_model *m, double f_ref, int nb, const double *F, const double *r,
               pz_rom **out)
{
    *out = NULL;
    pz_rom *rom = calloc(1, sizeof *rom);
    if (!rom)
        return pz_host->error(HDA_ENOMEM, "out of memory for the reduced model");
    rom->m = m;
    rom->f_ref = f_ref;
    rom->nl = m->nloop;
    rom->nterm = m->nterm;
    rom->lam_f = -1;
    int rc = pz_host->modes_solve(m, f_ref, nb, &rom->modes);
    if (rc) {
        pz_rom_free(rom);
        return rc;
    }
    const hda_modes *md = rom->modes;
    const int n = md->n, nl = rom->nl, N = m->ndof, nt = rom->nterm;
    rom->n = n;
    rom->bend = calloc((size_t)n + 1, sizeof *rom->bend);
    rom->w2 = malloc((size_t)n * sizeof *rom->w2);
    rom->kt = malloc((size_t)n * nt * sizeof *rom->kt);
    rom->lam = malloc((size_t)n * sizeof *rom->lam);
    rom->lam0 = calloc((size_t)n + 1, sizeof *rom->lam0);
    rom->vary = malloc(((size_t)nt + 1) * sizeof *rom->vary);
    rom->pF = malloc((size_t)n * sizeof *rom->pF);
    rom->pr = malloc((size_t)n * sizeof *rom->pr);
    rom->pB = malloc((size_t)n * (nl + 1) * sizeof *rom->pB);
    rom->pC = malloc((size_t)n * (nl + 1) * sizeof *rom->pC);
    rom->RrB = calloc((size_t)nl + 1, sizeof *rom->RrB);
    rom->RCF = calloc((size_t)nl + 1, sizeof *rom->RCF);
    rom->RCB = calloc((size_t)nl * nl + 1, sizeof *rom->RCB);
    rom->work = malloc(((size_t)nl * nl + 3 * (size_t)nl + 1 + open_stride(rom)) * sizeof *rom->work);
    double *tmp = malloc((size_t)N * sizeof *tmp);
    if (!rom->bend || !rom->w2 || !rom->kt || !rom->lam || !rom->pF || !rom->pr || !rom->pB ||
        !rom->pC || !rom->RrB || !rom->RCF || !rom->RCB || !rom->work || !rom->lam0 ||
        !rom->vary || !tmp) {
        free(tmp);
        pz_rom_free(rom);
        return pz_host->error(HDA_ENOMEM, "out of memory for the reduced model");
    }
    int *cols = malloc(2 * ((size_t)nt + 1) * sizeof *cols);
    if (!cols) {
        free(tmp);
        pz_rom_free(rom);
        return pz_host->error(HDA_ENOMEM, "out of memory for the reduced model");
    }
    for (int t = 0; t < nt; t++)
        band_columns(&m->term[t].S, &cols[2 * t], &cols[2 * t + 1]);
    for (int k = 0; k < n; k++) {
        const double *phi = md->phi + (size_t)k * N;
        rom->w2[k] = md->lambda[k];
        if (md->kind[k] == HDA_MODE_BENDING)
            rom->bend[++rom->nbend] = k;
        /* A rigid mode strains nothing: its modal stiffness is 0, not the
         * round-off of phi^T S phi, so that it responds as the mass line
         * -1 / omega^2 of a free body. */
        for (int t = 0; t < nt; t++)
            rom->kt[k + (size_t)t * n] =
                md->kind[k] == HDA_MODE_RIGID
                    ? 0 : band_quadratic(&m->term[t].S, cols[2 * t], cols[2 * t + 1], phi, tmp);
        rom->pF[k] = dot(N, phi, F);
        rom->pr[k] = dot(N, phi, r);
        for (int j = 0; j < nl; j++) {
            rom->pB[k + (size_t)j * n] = dot(N, phi, m->loop[j].B);
            rom->pC[k + (size_t)j * n] = dot(N, phi, m->loop[j].C);
        }
    }
    free(tmp);
    free(cols);
    /* Constant terms are summed into lam0 once; a frequency step re-weights
     * only the others (the reduced model runs at thousands of them). */
    for (int t = 0; t < nt; t++) {
        int constant;
        double complex mod;
        pz_host->term_constant(m, t, &constant, &mod);
        if (!constant) {
            rom->vary[rom->nvary++] = t;
            continue;
        }
        for (int k = 0; k < n; k++)
            rom->lam0[k] += mod * rom->kt[k + (size_t)t * n];
    }
    if ((rc = static_residuals(rom, F, r))) {
        pz_rom_free(rom);
        return rc;
    }
    *out = rom;
    return HDA_OK;
}

/* Modal stiffness phi_k^T K(f) phi_k with every term's modulus at f. */
static int modal_stiffness(pz_rom *rom, double f_hz)
{
    if (rom->lam_f == f_hz)
        return HDA_OK;
    const hda_model *m = rom->m;
    const int n = rom->n;
    for (int k = 0; k < n; k++)
        rom->lam[k] = rom->lam0[k];
    for (int v = 0; v < rom->nvary; v++) {
        const int t = rom->vary[v];
        double complex mod;
        int rc = m->term[t].modulus(m->term[t].data, f_hz, m->temperature, &mod);
        if (rc)
            return rc;
        for (int k = 0; k < n; k++)
            rom->lam[k] += mod * rom->kt[k + (size_t)t * n];
    }
    rom->lam_f = f_hz;
    return HDA_OK;
}

/* ---- The open-loop sums, cached by frequency ------------------------------
 * The modal sums H_rF, H_CF, H_rB and H_CB at a frequency depend on the
 * model alone, not on the controllers; tuning evaluates the same grid
 * frequencies (the peak counts' and the searches' grids) for every setting
 * it tries, hundreds of times each.  They are kept in a small open-addressed
 * table keyed by the frequency's bits, so that a trial's cost there is the
 * loop closure alone; the numbers are the same either way. */

enum { OPEN_CAP = 4096, OPEN_PROBES = 8 };

/* Entries of one frequency's sums: H_rF, H_CF (nl), H_rB (nl), H_CB (nl x nl). */
static size_t open_stride(const pz_rom *rom)
{
    return 1 + 2 * (size_t)rom->nl + (size_t)rom->nl * rom->nl;
}

/* The modal sums at f_hz into h (open_stride entries). */
static int open_sums_compute(pz_rom *rom, double f_hz, double om2, double complex *h)
{
    const int n = rom->n, nl = rom->nl;
    int rc = modal_stiffness(rom, f_hz);
    if (rc)
        return rc;
    double complex HrF = rom->RrF, *HCF = h + 1, *HrB = HCF + nl, *S = HrB + nl;
    for (int j = 0; j < nl; j++) {
        HCF[j] = rom->RCF[j];
        HrB[j] = rom->RrB[j];
        for (int i = 0; i < nl; i++)
            S[i + (size_t)j * nl] = rom->RCB[i + (size_t)j * nl];
    }
    for (int k = 0; k < n; k++) {
        const double complex d = 1.0 / (rom->lam[k] - om2);
        HrF += rom->pr[k] * rom->pF[k] * d;
        for (int j = 0; j < nl; j++) {
            const double complex dB = rom->pB[k + (size_t)j * n] * d;
            HCF[j] += rom->pC[k + (size_t)j * n] * rom->pF[k] * d;
            HrB[j] += rom->pr[k] * dB;
            for (int i = 0; i < nl; i++)
                S[i + (size_t)j * nl] += rom->pC[k + (size_t)i * n] * dB;
        }
    }
    h[0] = HrF;
    return HDA_OK;
}

/* The sums at f_hz: from the table, or computed (into it while it has
 * room, else into scratch, open_stride entries of the caller's). */
static int open_sums(pz_rom *rom, double f_hz, double om2, double complex *scratch,
                     const double complex **out)
{
    const size_t stride = open_stride(rom);
    if (!rom->open_f) {
        rom->open_f = malloc(OPEN_CAP * sizeof *rom->open_f);
        rom->open_h = malloc(OPEN_CAP * stride * sizeof *rom->open_h);
        if (!rom->open_f || !rom->open_h) {
            free(rom->open_f);
            free(rom->open_h);
            rom->open_f = NULL;
            rom->open_h = NULL;
        } else {
            for (int k = 0; k < OPEN_CAP; k++)
                rom->open_f[k] = -1; /* no frequency is negative */
        }
    }
    int slot = -1;
    if (rom->open_f && f_hz >= 0) {
        uint64_t key;
        memcpy(&key, &f_hz, sizeof key);
        key ^= key >> 29;
        key *= 0x9e3779b97f4a7c15u;
        for (int probe = 0; probe < OPEN_PROBES; probe++) {
            const int k = (int)((key >> 40) + (uint64_t)probe) & (OPEN_CAP - 1);
            if (rom->open_f[k] == f_hz) {
                *out = rom->open_h + (size_t)k * stride;
                return HDA_OK;
            }
            if (rom->open_f[k] < 0) {
                slot = k;
                break;
            }
        }
    }
    double complex *h = slot >= 0 ? rom->open_h + (size_t)slot * stride : scratch;
    int rc = open_sums_compute(rom, f_hz, om2, h);
    if (rc)
        return rc;
    if (slot >= 0)
        rom->open_f[slot] = f_hz;
    *out = h;
    return HDA_OK;
}

/* pz_rom_eval's closed loop of a single controller, the receptance alone:
 * the same operations in the same order as the general case (so the same
 * bits), without its loops over controllers and the call of the loop
 * solve, for the candidates' tuning, where it runs a hundred thousand times
 * a design. */
static int eval_one_loop(pz_rom *rom, double f_hz, double om, const double complex *h,
                         double complex *w)
{
    const double complex HrF = h[0], HCF = h[1], HrB = h[2], S = h[3];
    double complex g;
    int rc = rom->m->loop[0].gain(rom->m->loop[0].data, om, &g);
    if (rc)
        return rc;
    /* (1 - H_CB g) y = H_CF, as pz_zsolve solves it for one unknown. */
    const double complex den = 1.0 - S * g;
    const double complex yc = HCF / den;
    if (!(creal(den) * creal(den) + cimag(den) * cimag(den) > 0) || !isfinite(creal(yc)) ||
        !isfinite(cimag(yc)))
        return pz_host->error(HDA_ENUMERIC, "the closed loop is singular at %.6g Hz", f_hz);
    *w = HrF + HrB * g * yc;
    return HDA_OK;
}

int pz_rom_eval(pz_rom *rom, double f_hz, int closed, double complex *w, double complex *y,
                double complex *v)
{
    const int nl = rom->nl;
    const double om = 2 * M_PI * f_hz, om2 = om * om;
    double complex *S = rom->work, *HCF = S + (size_t)nl * nl, *HrB = HCF + nl, *g = HrB + nl;
    const double complex *h;
    /* Scratch for uncached sums: after the work arrays the loop closure
     * uses. */
    int rc = open_sums(rom, f_hz, om2, g + nl, &h);
    if (rc)
        return rc;
    if (nl == 1 && closed && !y && !v)
        return eval_one_loop(rom, f_hz, om, h, w);
    const double complex HrF = h[0];
    memcpy(HCF, h + 1, (size_t)nl * sizeof *HCF);
    memcpy(HrB, h + 1 + nl, (size_t)nl * sizeof *HrB);
    memcpy(S, h + 1 + 2 * nl, (size_t)nl * nl * sizeof *S);
    if (!closed || nl == 0) {
        *w = HrF;
        for (int j = 0; j < nl; j++) {
            if (y)
                y[j] = HCF[j];
            if (v) {
                if ((rc = rom->m->loop[j].gain(rom->m->loop[j].data, om, &g[j])))
                    return rc;
                v[j] = g[j] * HCF[j];
            }
        }
        return HDA_OK;
    }
    /* y = H_CF + H_CB G y  =>  (I - H_CB G) y = H_CF. */
    for (int j = 0; j < nl; j++)
        if ((rc = rom->m->loop[j].gain(rom->m->loop[j].data, om, &g[j])))
            return rc;
    for (int j = 0; j < nl; j++)
        for (int i = 0; i < nl; i++)
            S[i + (size_t)j * nl] = (i == j) - S[i + (size_t)j * nl] * g[j];
    if (pz_zsolve(nl, S, HCF))
        return pz_host->error(HDA_ENUMERIC, "the closed loop is singular at %.6g Hz", f_hz);
    double complex wt = HrF;
    for (int j = 0; j < nl; j++) {
        wt += HrB[j] * g[j] * HCF[j];
        if (y)
            y[j] = HCF[j];
        if (v)
            v[j] = g[j] * HCF[j];
    }
    *w = wt;
    return HDA_OK;
}

static int mag(pz_rom *rom, int closed, double f, double *out)
{
    double complex w;
    int rc = pz_rom_eval(rom, f, closed, &w, NULL, NULL);
    *out = rc ? 0 : sqrt(creal(w) * creal(w) + cimag(w) * cimag(w));
    return rc;
}

typedef struct rom_response {
    pz_rom *rom;
    int closed;
} rom_response;

static int response_mag(void *data, double f, double *out)
{
    const rom_response *r = data;
    return mag(r->rom, r->closed, f, out);
}

enum { NGRID = 40 };

int pz_rom_largest(pz_rom *rom, int closed, double f_lo, double f_hi, double *f_max)
{
    rom_response r = {rom, closed};
    hda_half_power hp;
    const int rc = pz_host->peak_search(response_mag, &r, f_lo, f_hi, NGRID, &hp);
    if (rc && rc != HDA_ENUMERIC)
        return rc;
    *f_max = hp.f_peak;
    return HDA_OK;
}

int pz_rom_half_power(pz_rom *rom, int closed, double f_lo, double f_hi, hda_half_power *out)
{
    rom_response r = {rom, closed};
    return pz_host->half_power_search(response_mag, &r, f_lo, f_hi, NGRID, out);
}

int pz_rom_count_peaks(pz_rom *rom, double f_lo, double f_hi, int npts)
{
    double *h = malloc((size_t)npts * sizeof *h);
    if (!h)
        return -pz_host->error(HDA_ENOMEM, "out of memory counting peaks");
    const double ratio = pow(f_hi / f_lo, 1.0 / (npts - 1));
    double f = f_lo;
    for (int i = 0; i < npts; i++, f *= ratio) {
        int rc = mag(rom, 1, i == npts - 1 ? f_hi : f, &h[i]);
        if (rc) {
            free(h);
            return -rc;
        }
    }
    int count = 0;
    for (int i = 1; i + 1 < npts; i++) {
        if (!(h[i] > h[i - 1] && h[i] >= h[i + 1]))
            continue;
        /* The lowest point on each side before the curve climbs above this
         * peak: a ripple on a flank is not a peak. */
        double lmin = h[i], rmin = h[i];
        for (int j = i - 1; j >= 0 && h[j] <= h[i]; j--)
            lmin = fmin(lmin, h[j]);
        for (int j = i + 1; j < npts && h[j] <= h[i]; j++)
            rmin = fmin(rmin, h[j]);
        if (h[i] >= 1.001 * fmax(lmin, rmin))
            count++;
    }
    free(h);
    return count;
}
