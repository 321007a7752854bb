/* Loss factors three ways (THEORY §6): modal strain energy from real modes,
 * complex eigenvalues by Rayleigh-quotient iteration, and the half-power
 * bandwidth of the frequency response located by refinement. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "internal.h"

int hda_loss_mse(const hda_model *m, double f_hz, const double *phi, double *eta,
                 double *layer_fraction)
{
    double *Ut = malloc((size_t)m->nterm * sizeof *Ut);
    if (!Ut)
        return hda_error(HDA_ENOMEM, "out of memory for loss factors");
    int rc = hda_energy_terms(m, f_hz, phi, Ut);
    double num = 0.0, den = 0.0;
    if (layer_fraction)
        memset(layer_fraction, 0, (size_t)m->nlayer * sizeof *layer_fraction);
    for (int t = 0; t < m->nterm && !rc; t++) {
        double complex mod;
        if ((rc = m->term[t].modulus(m->term[t].data, f_hz, m->temperature, &mod)))
            break;
        num += cimag(mod) / creal(mod) * Ut[t];
        den += Ut[t];
        if (layer_fraction)
            layer_fraction[m->term[t].layer] += Ut[t];
    }
    if (!rc && !(den > 0))
        rc = hda_error(HDA_ENUMERIC, "the mode carries no strain energy");
    if (!rc) {
        *eta = num / den;
        if (layer_fraction)
            for (int l = 0; l < m->nlayer; l++)
                layer_fraction[l] /= den;
    }
    free(Ut);
    return rc;
}

int hda_energy_ratio(const hda_model *m, double f_hz, const double *phi, double *ratio)
{
    double *frac = malloc((size_t)m->nlayer * sizeof *frac);
    if (!frac)
        return hda_error(HDA_ENOMEM, "out of memory for energy ratios");
    double eta;
    int rc = hda_loss_mse(m, f_hz, phi, &eta, frac);
    if (!rc) {
        double r = 0.0;
        for (int l = 0; l < m->nlayer; l++)
            if (m->layer[l].damping)
                r += frac[l];
        *ratio = r;
    }
    free(frac);
    return rc;
}

/* Whether any term's modulus changes with frequency (then modes must be
 * re-evaluated at their own frequency). */
static int frequency_dependent(const hda_model *m)
{
    for (int t = 0; t < m->nterm; t++) {
        int constant;
        double complex a;
        hda_term_constant(m, t, &constant, &a);
        if (!constant)
            return 1;
    }
    return 0;
}

int hda_mode_at_own_frequency(const hda_model *m, int r, double f_guess, double *f_hz,
                              double *phi)
{
    const int dep = frequency_dependent(m);
    int rc;
    double f = f_guess > 0 ? f_guess : 100.0;
    for (int it = 0; it < 40; it++) {
        hda_modes *md;
        if ((rc = hda_modes_solve(m, f, r, &md)))
            return rc;
        int i = hda_modes_bending(md, r);
        double fn = md->freq_hz[i];
        memcpy(phi, md->phi + (size_t)i * m->ndof, (size_t)m->ndof * sizeof *phi);
        hda_modes_free(md);
        if (!dep || fabs(fn - f) <= 1e-9 * fn) {
            *f_hz = fn;
            return HDA_OK;
        }
        f = fn;
    }
    return hda_error(HDA_ENUMERIC, "mode %d: the frequency used for the moduli did not converge",
                     r);
}

/* x^T M x (unconjugated) for complex x. */
static double complex xmx(const hda_model *m, const double complex *x, double complex *tmp,
                          double *re, double *im)
{
    const int n = m->ndof;
    for (int i = 0; i < n; i++) {
        re[i] = creal(x[i]);
        im[i] = cimag(x[i]);
    }
    double *yr = (double *)tmp, *yi = yr + n;
    hda_band_symv(&m->M, re, yr);
    hda_band_symv(&m->M, im, yi);
    double complex s = 0;
    for (int i = 0; i < n; i++)
        s += x[i] * (yr[i] + I * yi[i]);
    return s;
}

int hda_loss_complex(const hda_model *m, double f0, const double *phi0, double *f_hz,
                     double *eta, double complex *phi_out)
{
    const int n = m->ndof, kd = m->kd;
    const size_t len = (size_t)(kd + 1) * n;
    double complex *K = malloc(len * sizeof *K), *Z = malloc(len * sizeof *Z);
    double complex *x = malloc((size_t)n * sizeof *x), *y = malloc((size_t)n * sizeof *y);
    double complex *tmp = malloc((size_t)n * sizeof *tmp);
    double *re = malloc(2 * (size_t)n * sizeof *re), *im = re ? re + n : NULL;
    int rc = (!K || !Z || !x || !y || !tmp || !re)
                 ? hda_error(HDA_ENOMEM, "out of memory for the complex eigenvalue") : HDA_OK;
    if (rc)
        goto done;
    for (int i = 0; i < n; i++)
        x[i] = phi0[i];
    double f = f0;
    double complex lambda = 0;
    int converged = 0;
    for (int it = 0; it < 60 && !converged; it++) {
        double complex num;
        if ((rc = hda_model_stiffness_complex(m, f, K)) || (rc = hda_stiffness_form(m, f, x, &num)))
            goto done;
        double complex lam = num / xmx(m, x, tmp, re, im);
        double fn = sqrt(fmax(creal(lam), 0.0)) / (2 * M_PI);
        /* 1e-12 in lambda, or 1e-10 after 30 iterations: a low mode of a
         * model with stiff axial terms (an Oberst beam's bonded free layer)
         * has eigenvalues whose rounding floor lies above 1e-12 of its own,
         * and the iteration then wanders there without settling. */
        const double tol = it < 30 ? 1e-12 : 1e-10;
        if (it > 0 && cabs(lam - lambda) <= tol * cabs(lam) && fabs(fn - f) <= 1e-9 * fn)
            converged = 1;
        lambda = lam;
        f = fn;
        if (converged)
            break;
        /* Inverse iteration with the current Rayleigh quotient as shift:
         * y = (K* - lambda M)^-1 M x. */
        for (size_t k = 0; k < len; k++)
            Z[k] = K[k] - lambda * m->M.ab[k];
        if (hda_zsbtrf(n, kd, Z)) {
            /* The shift is an eigenvalue to working precision. */
            hda_error_clear();
            converged = 1;
            break;
        }
        for (int i = 0; i < n; i++) {
            re[i] = creal(x[i]);
            im[i] = cimag(x[i]);
        }
        double *yr = (double *)tmp, *yi = yr + n;
        hda_band_symv(&m->M, re, yr);
        hda_band_symv(&m->M, im, yi);
        for (int i = 0; i < n; i++)
            y[i] = yr[i] + I * yi[i];
        hda_zsbtrs(n, kd, Z, 1, y);
        double complex s = csqrt(xmx(m, y, tmp, re, im));
        if (!(cabs(s) > 0) || !isfinite(cabs(s))) {
            rc = hda_error(HDA_ENUMERIC, "complex eigenvalue iteration broke down near %.4g Hz",
                           f0);
            goto done;
        }
        for (int i = 0; i < n; i++)
            x[i] = y[i] / s;
    }
    if (!converged) {
        rc = hda_error(HDA_ENUMERIC, "complex eigenvalue near %.4g Hz did not converge", f0);
        goto done;
    }
    if (!(creal(lambda) > 0)) {
        rc = hda_error(HDA_ENUMERIC, "complex eigenvalue near %.4g Hz has no positive real part",
                       f0);
        goto done;
    }
    *f_hz = f;
    *eta = cimag(lambda) / creal(lambda);
    if (phi_out)
        memcpy(phi_out, x, (size_t)n * sizeof *x);
done:
    free(K);
    free(Z);
    free(x);
    free(y);
    free(tmp);
    free(re);
    return rc;
}

/* ---- Half-power bandwidth ------------------------------------------------ */

void hda_mode_band(double f_below, double f, double f_above, double band[2])
{
    band[0] = f_below > 0 ? sqrt(f_below * f) : f / 3;
    band[1] = f_above > 0 ? sqrt(f * f_above) : 3 * f;
}

typedef struct hp_ctx {
    hda_frf_ws *ws;
    int n, closed;
    double *F, *r;
    double complex *u;
} hp_ctx;

static double magnitude(double complex h)
{
    return sqrt(creal(h) * creal(h) + cimag(h) * cimag(h));
}

/* |w(x_out)| for the unit force at x_in, one banded solve. */
static int hp_mag(void *data, double f, double *mag)
{
    hp_ctx *c = data;
    for (int i = 0; i < c->n; i++)
        c->u[i] = c->F[i];
    int rc = hda_frf_solve(c->ws, f, c->closed, c->u, c->u);
    if (rc)
        return rc;
    double complex h = 0;
    for (int i = 0; i < c->n; i++)
        h += c->r[i] * c->u[i];
    *mag = magnitude(h);
    return HDA_OK;
}

/* The grid the full model's search brackets its peak on: the largest of its
 * points says which peak of the band is the resonance.  Coarser grids miss
 * narrow peaks: with 16 or 32 points instead of 48, 10 and 3 of 40
 * generated designs (tests/cli/design_family.py) chose other patches. */
enum { FULL_GRID = 48 };
/* The full model's tolerances after the grid: the peak to 1e-7 in ln f and
 * each half-power point to 1e-6 of its distance from the peak, or |H|^2 to
 * 1e-6 of the level.  eta then moves by at most about 1e-5 of itself
 * against the old 1e-8, 1e-12 and 1e-7, down to peaks as sharp as a bare
 * beam's (eta = 1e-4; with the peak to 1e-6 that one moved by 5e-5).  The
 * reduced models keep 1e-8, 1e-12 and 1e-7, for the tuning holds the shift
 * bound on their peak; here those cost about 11 banded solves more a loss
 * factor (the peak of a closed loop lies in the round-off noise of |H|
 * below about 1e-5 in ln f, where Brent's method takes golden steps). */
static const hda_search_tol full_tol = {1e-7, 1e-6, 1e-6};

/* The reduced receptance (frf_rom.c) the search runs on first, started from
 * ROM_START full solves log-spaced over the band, its ends included.  Each
 * round searches it and then solves the full model at the result's
 * frequencies (the peak and the half-power points), which join the basis.
 * A round's result stands when the basis already held the round before's
 * points and the error it implies for eta is below ROM_TOL.  The full
 * model's own search decides after ROM_ROUNDS rounds, after a round whose
 * solutions the basis held already (another would find the same), or when
 * the reduced search fails (no peak in the band, say), so that its errors
 * and messages are the full model's.
 *
 * The error: with e_i the relative error of the reduced |H| at the peak
 * (i = 0) and at the half-power points, and s_i the slope of ln|H| in ln f
 * there, point i lies (e_i - e_0) / s_i off in ln f, and eta is off by
 * their difference over ln(f2 / f1); each e_i must stay below ROM_SHIFT for
 * that estimate to hold.  A shift of the whole resonance moves both points
 * alike and leaves eta.  A peak alone stands on e_0.  On a peak as sharp as
 * a bare beam's (eta 1e-4) the reduced |H| gets no closer than about 1e-5
 * at the half-power points, as the projection's conditioning allows, and
 * the full search decides about half of them.
 *
 * On the paper cantilever's design this takes 11 full solves a loss factor
 * where the full search takes about 70; on 200 generated beams' designs
 * eta came within 2.4e-6 of the full search's in 999 of 1000 loss factors
 * and within 3.9e-5 in all (a flat peak, eta 0.34, where the reduced
 * search's peak is the higher of the two). */
enum { ROM_START = 5, ROM_ROUNDS = 4, ROM_MAX = ROM_START + 3 * ROM_ROUNDS };
#define ROM_TOL 1e-6
#define ROM_SHIFT 1e-3

typedef int (*search_fn)(hda_magnitude_fn, void *, double, double, int, const hda_search_tol *,
                         hda_half_power *);

static int rom_mag(void *data, double f, double *mag)
{
    double complex h;
    int rc = hda_frf_rom_eval(data, f, &h);
    *mag = magnitude(h);
    return rc;
}

/* The search on the reduced receptance: 1 when its result, into out, stood
 * the check; 0 when the full search must decide (the reduced model failed,
 * found no peak, or did not match).  *solves counts the full solves.  The
 * thread's error state is left as it was found: what failed here is no
 * failure of the caller's. */
static int rom_search(const hda_model *m, int closed_loop, const double *F, const double *r,
                      double f_lo, double f_hi, search_fn search, int half_power,
                      hda_half_power *out, int *solves)
{
    char was[2048];
    const int was_status = hda_errstatus();
    snprintf(was, sizeof was, "%s", hda_errmsg());
    hda_frf_rom *rom = NULL;
    int ok = 0, added;
    double complex h;
    *solves = 0;
    if (!(f_lo > 0 && f_hi > f_lo) || hda_frf_rom_new(m, closed_loop, F, r, ROM_MAX, &rom))
        goto done;
    for (int i = 0; i < ROM_START; i++) {
        const double f =
            i == ROM_START - 1 ? f_hi : f_lo * pow(f_hi / f_lo, (double)i / (ROM_START - 1));
        if (hda_frf_rom_add(rom, f, &h, &added))
            goto done;
        ++*solves;
    }
    for (int round = 0; round < ROM_ROUNDS; round++) {
        hda_half_power hp;
        if (search(rom_mag, rom, f_lo, f_hi, FULL_GRID, &full_tol, &hp))
            goto done;
        const double at[3] = {hp.f_peak, hp.f1, hp.f2};
        const int np = half_power ? 3 : 1;
        double e[3], slope[3] = {0}, err = 0;
        for (int p = 0; p < np; p++)
            if (rom_mag(rom, at[p], &e[p]))
                goto done;
        /* The slope of ln|H| in ln f at each half-power point. */
        const double du = half_power ? 1e-4 * log(hp.f2 / hp.f1) : 0;
        for (int p = 1; p < np; p++) {
            double up, dn;
            if (rom_mag(rom, at[p] * exp(du), &up) || rom_mag(rom, at[p] * exp(-du), &dn))
                goto done;
            slope[p] = log(up / dn) / (2 * du);
        }
        const int held = hda_frf_rom_size(rom);
        for (int p = 0; p < np; p++) {
            if (hda_frf_rom_add(rom, at[p], &h, &added))
                goto done;
            ++*solves;
            const double full = magnitude(h);
            e[p] = full > 0 ? (e[p] - full) / full : INFINITY; /* the reduced |H|'s error */
            err = fmax(err, fabs(e[p]));
        }
        if (half_power) {
            /* eta's own error: each half-power point moves by (e_i - e_0) /
             * slope_i in ln f, e_0 moving the level. */
            const double du1 = (e[1] - e[0]) / slope[1], du2 = (e[2] - e[0]) / slope[2];
            err = err <= ROM_SHIFT ? fabs(du2 - du1) / log(hp.f2 / hp.f1) : INFINITY;
        }
        if (round > 0 && err <= ROM_TOL) {
            *out = hp;
            ok = 1;
            break;
        }
        /* The basis held this round's solutions already: another round
         * would find the same (a sharp peak's reduced receptance does not
         * get closer than its conditioning allows). */
        if (round > 0 && hda_frf_rom_size(rom) == held)
            break;
    }
done:
    if (was_status)
        hda_error(was_status, "%s", was);
    else
        hda_error_clear();
    hda_frf_rom_free(rom);
    return ok;
}

/* hda_loss_half_power() and hda_loss_peak(): search's result over the
 * full model's receptance, from the reduced receptance (with reduced set)
 * when it stands the check of rom_search, else from full solves throughout;
 * out->evaluations counts the full solves of both. */
static int loss_search(const hda_model *m, int closed_loop, double x_in, double x_out,
                       double f_lo, double f_hi, hda_half_power *out, search_fn search,
                       int half_power, int reduced)
{
    const int n = m->ndof;
    hp_ctx c = {NULL, n, closed_loop, malloc((size_t)n * sizeof(double)),
                malloc((size_t)n * sizeof(double)), malloc((size_t)n * sizeof(double complex))};
    int rc = (!c.F || !c.r || !c.u) ? hda_error(HDA_ENOMEM, "out of memory for half-power") : 0;
    int solves = 0;
    if (!rc) {
        hda_model_point_force(m, x_in, c.F);
        hda_model_point_output(m, x_out, c.r);
        if (reduced &&
            rom_search(m, closed_loop, c.F, c.r, f_lo, f_hi, search, half_power, out, &solves)) {
            out->evaluations = solves;
            goto done;
        }
        rc = hda_frf_ws_new(m, &c.ws);
    }
    if (!rc) {
        rc = search(hp_mag, &c, f_lo, f_hi, FULL_GRID, &full_tol, out);
        out->evaluations += solves;
    }
done:
    hda_frf_ws_free(c.ws);
    free(c.F);
    free(c.r);
    free(c.u);
    return rc;
}

int hda_loss_half_power(const hda_model *m, int closed_loop, double x_in, double x_out,
                        double f_lo, double f_hi, hda_half_power *out)
{
    return loss_search(m, closed_loop, x_in, x_out, f_lo, f_hi, out, hda_half_power_search_tol,
                       1, 1);
}

int hda_loss_half_power_full(const hda_model *m, int closed_loop, double x_in, double x_out,
                             double f_lo, double f_hi, hda_half_power *out)
{
    return loss_search(m, closed_loop, x_in, x_out, f_lo, f_hi, out, hda_half_power_search_tol,
                       1, 0);
}

int hda_loss_peak(const hda_model *m, int closed_loop, double x_in, double x_out, double f_lo,
                  double f_hi, hda_half_power *out)
{
    return loss_search(m, closed_loop, x_in, x_out, f_lo, f_hi, out, hda_peak_search_tol, 0, 1);
}
