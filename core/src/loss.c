/* Loss factors three ways (THEORY §6): modal strain energy from real modes,
 * complex eigenvalues by Rayleigh-quotient iteration, and the half-power
 * bandwidth of the frequency response located by refinement. */
#include <math.h>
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
static int frequency_dependent(const hda_model *m, int *dep)
{
    *dep = 0;
    for (int t = 0; t < m->nterm; t++) {
        double complex a, b;
        int rc = m->term[t].modulus(m->term[t].data, 10.0, m->temperature, &a);
        if (!rc)
            rc = m->term[t].modulus(m->term[t].data, 1000.0, m->temperature, &b);
        if (rc)
            return rc;
        if (a != b)
            *dep = 1;
    }
    return HDA_OK;
}

int hda_mode_at_own_frequency(const hda_model *m, int r, double f_guess, double *f_hz,
                              double *phi)
{
    int dep, rc = frequency_dependent(m, &dep);
    if (rc)
        return rc;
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
        if (it > 0 && cabs(lam - lambda) <= 1e-12 * cabs(lam) && fabs(fn - f) <= 1e-9 * fn)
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

typedef struct hp_ctx {
    const hda_model *m;
    hda_frf_ws *ws;
    int closed;
    double *F, *r;
    double complex *u;
    int evals;
} hp_ctx;

static int hp_mag(hp_ctx *c, double f, double *mag)
{
    const int n = c->m->ndof;
    for (int i = 0; i < n; i++)
        c->u[i] = c->F[i];
    int rc = hda_frf_solve(c->ws, f, c->closed, c->u, c->u);
    if (rc)
        return rc;
    double complex h = 0;
    for (int i = 0; i < n; i++)
        h += c->r[i] * c->u[i];
    c->evals++;
    *mag = cabs(h);
    return isfinite(*mag) ? HDA_OK : hda_error(HDA_ENUMERIC, "non-finite response at %g Hz", f);
}

/* Frequency in [a, b] where |H| crosses level, |H(a)| >= level > |H(b)| or
 * the reverse, by bisection in ln f. */
static int hp_cross(hp_ctx *c, double a, double b, double level, double *out)
{
    double ma;
    int rc = hp_mag(c, a, &ma);
    const int above_a = ma >= level;
    for (int it = 0; it < 60 && !rc && fabs(b - a) > 1e-12 * b; it++) {
        double mid = sqrt(a * b), mm;
        if ((rc = hp_mag(c, mid, &mm)))
            break;
        if ((mm >= level) == above_a)
            a = mid;
        else
            b = mid;
    }
    *out = sqrt(a * b);
    return rc;
}

int hda_loss_half_power(const hda_model *m, int closed_loop, double x_in, double x_out,
                        double f_lo, double f_hi, hda_half_power *out)
{
    if (!(f_lo > 0 && f_hi > f_lo))
        return hda_error(HDA_EINPUT, "half-power band [%g, %g] Hz is not increasing", f_lo, f_hi);
    const int n = m->ndof, G = 48;
    hp_ctx c = {m, NULL, closed_loop, malloc((size_t)n * sizeof(double)),
                malloc((size_t)n * sizeof(double)), malloc((size_t)n * sizeof(double complex)), 0};
    double f[48], mag[48];
    int rc = (!c.F || !c.r || !c.u) ? hda_error(HDA_ENOMEM, "out of memory for half-power") : 0;
    if (!rc)
        rc = hda_frf_ws_new(m, &c.ws);
    if (rc)
        goto done;
    hda_model_point_force(m, x_in, c.F);
    hda_model_point_output(m, x_out, c.r);
    /* Bracket the peak on a coarse logarithmic grid. */
    int k = 0;
    for (int i = 0; i < G && !rc; i++) {
        f[i] = f_lo * pow(f_hi / f_lo, (double)i / (G - 1));
        rc = hp_mag(&c, f[i], &mag[i]);
        if (!rc && mag[i] > mag[k])
            k = i;
    }
    if (rc)
        goto done;
    if (k == 0 || k == G - 1) {
        rc = hda_error(HDA_ENUMERIC, "no resonance peak inside %.4g-%.4g Hz (the response "
                       "is largest at the band's edge)", f_lo, f_hi);
        goto done;
    }
    /* Golden section on ln f inside the bracket. */
    const double gr = 0.5 * (sqrt(5.0) - 1.0);
    double a = log(f[k - 1]), b = log(f[k + 1]);
    double x1 = b - gr * (b - a), x2 = a + gr * (b - a), m1, m2;
    if ((rc = hp_mag(&c, exp(x1), &m1)) || (rc = hp_mag(&c, exp(x2), &m2)))
        goto done;
    while (b - a > 1e-10) {
        if (m1 > m2) {
            b = x2;
            x2 = x1;
            m2 = m1;
            x1 = b - gr * (b - a);
            if ((rc = hp_mag(&c, exp(x1), &m1)))
                goto done;
        } else {
            a = x1;
            x1 = x2;
            m1 = m2;
            x2 = a + gr * (b - a);
            if ((rc = hp_mag(&c, exp(x2), &m2)))
                goto done;
        }
    }
    const double fp = exp(0.5 * (a + b));
    double peak;
    if ((rc = hp_mag(&c, fp, &peak)))
        goto done;
    const double level = peak / sqrt(2.0);
    /* Walk outward on the grid to the first point below the level. */
    int lo = k - 1, hi = k + 1;
    while (lo >= 0 && mag[lo] >= level)
        lo--;
    while (hi < G && mag[hi] >= level)
        hi++;
    if (lo < 0 || hi >= G) {
        rc = hda_error(HDA_ENUMERIC, "the half-power points of the peak at %.4g Hz lie outside "
                       "%.4g-%.4g Hz (too much damping or overlapping modes)", fp, f_lo, f_hi);
        goto done;
    }
    double f1, f2;
    if ((rc = hp_cross(&c, f[lo], lo == k - 1 ? fp : f[lo + 1], level, &f1)) ||
        (rc = hp_cross(&c, hi == k + 1 ? fp : f[hi - 1], f[hi], level, &f2)))
        goto done;
    out->f_peak = fp;
    out->f1 = f1;
    out->f2 = f2;
    out->eta = (f2 - f1) / fp;
    out->peak = peak;
    out->evaluations = c.evals;
done:
    hda_frf_ws_free(c.ws);
    free(c.F);
    free(c.r);
    free(c.u);
    return rc;
}
