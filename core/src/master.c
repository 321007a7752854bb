/* The master-curve fit of identified modulus points: WLF shift factors and a
 * fractional Zener model by least squares (NLopt), with the materials entry
 * it writes (see hda/master.h and docs/master-curve.md). */
#include <complex.h>
#include <math.h>
#include <nlopt.h>
#include <stdlib.h>
#include <string.h>
#include "hda/config.h"
#include "hda/error.h"
#include "hda/master.h"

/* Temperatures closer than this count as one (thermocouple resolution). */
#define SAME_TEMPERATURE_K 0.01
/* The WLF pole T_ref - C2 stays at least this far below the coldest point. */
#define WLF_MARGIN_K 1.0
/* Table density and reach of a written entry beyond the reduced range measured. */
#define TABLE_PER_DECADE 20
#define TABLE_WIDEN_DECADES 3.0

struct hda_master_fit {
    hda_master_params par;
};

/* ---- The model ------------------------------------------------------------ */

/* log10 a_T of par at t; HDA_EINPUT (not recorded) at or below the WLF pole. */
static int wlf_log_shift(const hda_master_params *par, double t, double *log10_at)
{
    if (!par->shifted) {
        *log10_at = 0;
        return HDA_OK;
    }
    double d = t - par->t_ref_k;
    if (!(par->c2 + d > 0))
        return HDA_EINPUT;
    *log10_at = -par->c1 * d / (par->c2 + d);
    return HDA_OK;
}

/* The fractional Zener modulus of par at reduced frequency fr (Hz); the
 * same formula as the library's fractional-zener model (THEORY.md). */
static double complex zener(const hda_master_params *par, double fr)
{
    double x = pow(2.0 * M_PI * fr * par->tau, par->alpha);
    double complex z = x * cexp(I * par->alpha * M_PI / 2.0);
    return (par->g0 + par->g_inf * z) / (1.0 + z);
}

/* ---- Input ---------------------------------------------------------------- */

/* Checks point i; records the error. */
static int check_point(const hda_modulus_point *q, int i)
{
    const char *what = NULL;
    double v = 0;
    if (!(isfinite(q->f_hz) && q->f_hz > 0))
        what = "frequency f_hz", v = q->f_hz;
    else if (!(isfinite(q->temp_k) && q->temp_k > 0))
        what = "temperature temp_k", v = q->temp_k;
    else if (!(isfinite(q->storage) && q->storage > 0))
        what = "storage modulus", v = q->storage;
    else if (!(isfinite(q->eta) && q->eta > 0))
        what = "loss factor eta", v = q->eta;
    if (what)
        return hda_error(HDA_EINPUT, "modulus point %d: %s must be positive and finite, got %g",
                         i + 1, what, v);
    return HDA_OK;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* ---- The fit -------------------------------------------------------------- */

/* Unknowns x: ln G0, ln(Ginf/G0), alpha, ln tau, then C1, C2 when shifted. */
enum { X_LNG0, X_LNRATIO, X_ALPHA, X_LNTAU, X_C1, X_C2, NX };

typedef struct fit_data {
    const hda_modulus_point *p;
    int n;
    hda_master_params par; /* shifted and t_ref_k set; the rest from x */
} fit_data;

static void params_from_x(hda_master_params *par, const double *x)
{
    par->g0 = exp(x[X_LNG0]);
    par->g_inf = par->g0 * exp(x[X_LNRATIO]);
    par->alpha = x[X_ALPHA];
    par->tau = exp(x[X_LNTAU]);
    par->c1 = par->shifted ? x[X_C1] : 0;
    par->c2 = par->shifted ? x[X_C2] : 0;
}

/* Sum of squared residuals of ln G' and ln eta. */
static double objective(unsigned nx, const double *x, double *grad, void *data)
{
    fit_data *d = data;
    params_from_x(&d->par, x);
    double s = 0;
    for (int i = 0; i < d->n; i++) {
        double la;
        if (wlf_log_shift(&d->par, d->p[i].temp_k, &la))
            return HUGE_VAL; /* the bounds keep the pole away; never reached */
        double complex g = zener(&d->par, d->p[i].f_hz * pow(10.0, la));
        double r1 = log(creal(g) / d->p[i].storage);
        double r2 = log(cimag(g) / creal(g) / d->p[i].eta);
        s += r1 * r1 + r2 * r2;
    }
    return isfinite(s) ? s : HUGE_VAL;
}

/* One local BOBYQA search from x (updated); returns the objective reached,
 * HUGE_VAL when NLopt failed. */
static double local_search(fit_data *d, int nx, const double *lo, const double *hi, double *x)
{
    nlopt_opt o = nlopt_create(NLOPT_LN_BOBYQA, (unsigned)nx);
    if (!o)
        return HUGE_VAL;
    double step[NX];
    for (int k = 0; k < nx; k++)
        step[k] = fmin(0.1 * (hi[k] - lo[k]), 1.0);
    nlopt_set_lower_bounds(o, lo);
    nlopt_set_upper_bounds(o, hi);
    nlopt_set_min_objective(o, objective, d);
    nlopt_set_initial_step(o, step);
    nlopt_set_xtol_rel(o, 1e-10);
    nlopt_set_ftol_abs(o, 1e-16);
    nlopt_set_maxeval(o, 20000);
    double f = HUGE_VAL;
    nlopt_result r = nlopt_optimize(o, x, &f);
    nlopt_destroy(o);
    return r > 0 && isfinite(f) ? f : HUGE_VAL;
}

/* The residual summary of par over the fitted points. */
static void summarize(hda_master_params *par, const hda_modulus_point *p, int n)
{
    double s1 = 0, s2 = 0, m1 = 0, m2 = 0, lo = HUGE_VAL, hi = 0;
    for (int i = 0; i < n; i++) {
        double la = 0;
        wlf_log_shift(par, p[i].temp_k, &la); /* inside the bounds: cannot fail */
        double fr = p[i].f_hz * pow(10.0, la);
        double complex g = zener(par, fr);
        double r1 = creal(g) / p[i].storage - 1, r2 = cimag(g) / creal(g) / p[i].eta - 1;
        s1 += r1 * r1;
        s2 += r2 * r2;
        m1 = fmax(m1, fabs(r1));
        m2 = fmax(m2, fabs(r2));
        lo = fmin(lo, fr);
        hi = fmax(hi, fr);
    }
    par->rms_storage = sqrt(s1 / n);
    par->rms_eta = sqrt(s2 / n);
    par->max_storage = m1;
    par->max_eta = m2;
    par->fr_min_hz = lo;
    par->fr_max_hz = hi;
}

int hda_master_fit_points(const hda_modulus_point *p, int n, double t_ref_k,
                          hda_master_fit **out)
{
    int rc;
    if (!out)
        return hda_error(HDA_EINPUT, "master curve: no result pointer given");
    *out = NULL;
    if (!p || n < 1)
        return hda_error(HDA_EINPUT, "master curve: no modulus points given");
    for (int i = 0; i < n; i++)
        if ((rc = check_point(&p[i], i)))
            return rc;
    if (!isfinite(t_ref_k))
        return hda_error(HDA_EINPUT, "master curve: reference temperature is not a number");

    /* The distinct temperatures, ascending. */
    double *t = malloc((size_t)n * sizeof *t);
    if (!t)
        return hda_error(HDA_ENOMEM, "out of memory fitting a master curve");
    for (int i = 0; i < n; i++)
        t[i] = p[i].temp_k;
    qsort(t, (size_t)n, sizeof *t, cmp_double);
    int nt = 1;
    for (int i = 1; i < n; i++)
        if (t[i] - t[nt - 1] > SAME_TEMPERATURE_K)
            t[nt++] = t[i];
    double t_min = t[0], t_max = t[nt - 1], t_mid = t[(nt - 1) / 2];
    free(t);

    fit_data d = {.p = p, .n = n};
    d.par.shifted = nt > 1;
    d.par.t_ref_k = nt == 1 ? t_min : t_ref_k > 0 ? t_ref_k : t_mid;
    d.par.n = n;
    d.par.t_min_k = t_min;
    d.par.t_max_k = t_max;
    const hda_range tr = HDA_RANGE_TEMPERATURE;
    if (d.par.t_ref_k < tr.lo || d.par.t_ref_k > tr.hi)
        return hda_error(HDA_EINPUT, "master curve: reference temperature %g K lies outside "
                         "%g to %g K", d.par.t_ref_k, tr.lo, tr.hi);
    int nx = d.par.shifted ? NX : X_C1;
    if (n < nx)
        return hda_error(HDA_EINPUT, "master curve: %d modulus point%s for %d unknowns (%s); "
                         "give at least %d", n, n == 1 ? "" : "s", nx,
                         d.par.shifted ? "G0, Ginf, alpha, tau, C1, C2"
                                       : "G0, Ginf, alpha, tau at one temperature",
                         nx);

    double smin = HUGE_VAL, smax = 0, fmin_ = HUGE_VAL, fmax_ = 0;
    for (int i = 0; i < n; i++) {
        smin = fmin(smin, p[i].storage);
        smax = fmax(smax, p[i].storage);
        fmin_ = fmin(fmin_, p[i].f_hz);
        fmax_ = fmax(fmax_, p[i].f_hz);
    }
    /* Bounds: the library's ranges (modulus, relaxation time, WLF constants)
     * so that the written entry loads; the WLF pole below every point. */
    const hda_range mr = HDA_RANGE_MODULUS, rt = HDA_RANGE_RELAXATION_TIME;
    double lo[NX] = {log(fmax(smin * 1e-4, mr.lo)), 1e-3, 0.02, log(rt.lo), 1e-6,
                     fmax(d.par.t_ref_k - t_min, 0) + WLF_MARGIN_K};
    double hi[NX] = {log(smax), log(mr.hi / smax), 0.98, log(rt.hi), 100, 1000};
    if (!(hi[X_LNG0] > lo[X_LNG0]) || !(hi[X_LNRATIO] > lo[X_LNRATIO]) ||
        (d.par.shifted && !(hi[X_C2] > lo[X_C2])))
        return hda_error(HDA_EINPUT, "master curve: the points lie outside the moduli "
                         "(%g to %g Pa) and temperatures a material may have",
                         mr.lo, mr.hi);

    /* Several starts: the relaxation time over the measured decades and
     * beyond, two fractional orders, three WLF shapes (BOBYQA is local). */
    static const double alphas[] = {0.3, 0.6};
    static const double wlfs[][2] = {{3, 60}, {10, 100}, {17.4, 51.6}};
    double best[NX], fbest = HUGE_VAL;
    double lf0 = log10(fmin_) - 4, lf1 = log10(fmax_) + 4;
    for (int it = 0; it <= 8; it++)
        for (int ia = 0; ia < 2; ia++)
            for (int iw = 0; iw < (d.par.shifted ? 3 : 1); iw++) {
                double lf = lf0 + (lf1 - lf0) * it / 8.0;
                double x[NX] = {log(smin / 2), log(20 * smax / smin), alphas[ia],
                                -lf * M_LN10 - log(2 * M_PI), wlfs[iw][0],
                                fmax(wlfs[iw][1], lo[X_C2] + 10)};
                for (int k = 0; k < nx; k++)
                    x[k] = fmin(fmax(x[k], lo[k]), hi[k]);
                double f = local_search(&d, nx, lo, hi, x);
                if (f < fbest) {
                    fbest = f;
                    memcpy(best, x, sizeof best);
                }
            }
    /* A restart from the best point, which BOBYQA's shrunken trust region
     * may have left short of the minimum. */
    if (isfinite(fbest)) {
        double x[NX];
        memcpy(x, best, sizeof x);
        double f = local_search(&d, nx, lo, hi, x);
        if (f < fbest) {
            fbest = f;
            memcpy(best, x, sizeof best);
        }
    }
    if (!isfinite(fbest))
        return hda_error(HDA_ENUMERIC, "master curve: the least-squares fit did not converge "
                         "from any start");

    hda_master_fit *fit = calloc(1, sizeof *fit);
    if (!fit)
        return hda_error(HDA_ENOMEM, "out of memory fitting a master curve");
    fit->par = d.par;
    params_from_x(&fit->par, best);
    summarize(&fit->par, p, n);
    *out = fit;
    return HDA_OK;
}

void hda_master_fit_free(hda_master_fit *fit) { free(fit); }

/* ---- Evaluation ----------------------------------------------------------- */

int hda_master_fit_log_shift(const hda_master_fit *fit, double temp_k, double *log10_at)
{
    if (!fit || !log10_at)
        return hda_error(HDA_EINPUT, "master curve: no fit given");
    if (!isfinite(temp_k))
        return hda_error(HDA_EINPUT, "master curve: temperature is not a number");
    if (wlf_log_shift(&fit->par, temp_k, log10_at))
        return hda_error(HDA_EINPUT, "master curve: temperature %g K is at or below the WLF "
                         "limit T_ref - C2 = %g K", temp_k, fit->par.t_ref_k - fit->par.c2);
    return HDA_OK;
}

int hda_master_fit_modulus(const hda_master_fit *fit, double f_hz, double temp_k,
                           double complex *g)
{
    int rc;
    double la;
    if (!g)
        return hda_error(HDA_EINPUT, "master curve: no result pointer given");
    if (!(isfinite(f_hz) && f_hz > 0))
        return hda_error(HDA_EINPUT, "master curve: frequency %g Hz must be positive", f_hz);
    if ((rc = hda_master_fit_log_shift(fit, temp_k, &la)))
        return rc;
    *g = zener(&fit->par, f_hz * pow(10.0, la));
    return HDA_OK;
}

int hda_master_fit_residuals(const hda_master_fit *fit, const hda_modulus_point *p, int n,
                             double *rel_storage, double *rel_eta)
{
    int rc;
    if (!fit || (n > 0 && !p) || n < 0)
        return hda_error(HDA_EINPUT, "master curve: no fit or points given");
    for (int i = 0; i < n; i++) {
        double complex g;
        if ((rc = check_point(&p[i], i)) ||
            (rc = hda_master_fit_modulus(fit, p[i].f_hz, p[i].temp_k, &g)))
            return rc;
        if (rel_storage)
            rel_storage[i] = creal(g) / p[i].storage - 1;
        if (rel_eta)
            rel_eta[i] = cimag(g) / creal(g) / p[i].eta - 1;
    }
    return HDA_OK;
}

void hda_master_fit_params(const hda_master_fit *fit, hda_master_params *out)
{
    if (fit && out)
        *out = fit->par;
}

int hda_master_fit_param(const hda_master_fit *fit, int i, const char **name, double *value,
                         const char **unit)
{
    if (!fit)
        return hda_error(HDA_EINPUT, "master curve: no fit given");
    const hda_master_params *q = &fit->par;
    const struct {
        const char *name, *unit;
        double value;
    } all[] = {{"c1", "", q->c1},     {"c2", "K", q->c2},        {"t_ref", "K", q->t_ref_k},
               {"g0", "Pa", q->g0},   {"g_inf", "Pa", q->g_inf}, {"alpha", "", q->alpha},
               {"tau", "s", q->tau}};
    if (i < 0 || i >= (int)(sizeof all / sizeof *all))
        return HDA_EINPUT; /* the end of a loop, no error */
    if (name)
        *name = all[i].name;
    if (value)
        *value = all[i].value;
    if (unit)
        *unit = all[i].unit;
    return HDA_OK;
}

/* ---- The materials entry -------------------------------------------------- */

/* Writes s as a YAML double-quoted scalar. */
static void yaml_quoted(FILE *out, const char *s)
{
    fputc('"', out);
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\')
            fprintf(out, "\\%c", c);
        else if (c == '\n')
            fputs("\\n", out);
        else if (c < 0x20 || c == 0x7f)
            fprintf(out, "\\x%02x", c);
        else
            fputc(c, out);
    }
    fputc('"', out);
}

/* Writes one flow list of the table's k-th column (0 frequency, 1 G', 2 G''). */
static void write_list(FILE *out, const char *key, const double (*row)[3], int nrow, int k,
                       const char *unit)
{
    fprintf(out, "    %s: [", key);
    for (int i = 0; i < nrow; i++)
        fprintf(out, "%s%.9g %s", i ? (i % 5 ? ", " : ",\n      ") : "", row[i][k], unit);
    fputs("]\n", out);
}

int hda_master_fit_write_material(const hda_master_fit *fit, const char *name,
                                  const char *source, double density, FILE *out)
{
    if (!fit || !out)
        return hda_error(HDA_EINPUT, "master curve: no fit or output given");
    size_t len = name ? strlen(name) : 0;
    if (len == 0 || len >= sizeof ((hda_material *)0)->name ||
        strspn(name, "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_.+") != len)
        return hda_error(HDA_EINPUT, "master curve: material name '%s' must be 1 to %zu "
                         "letters, digits or -_.+", name ? name : "",
                         sizeof ((hda_material *)0)->name - 1);
    if (!source || !*source)
        return hda_error(HDA_EINPUT, "master curve: material '%s' needs a source", name);
    const hda_range dr = HDA_RANGE_DENSITY;
    if (!(density >= dr.lo && density <= dr.hi))
        return hda_error(HDA_EINPUT, "master curve: density %g kg/m^3 lies outside %g to %g",
                         density, dr.lo, dr.hi);

    /* The table: the reduced range measured widened on both sides, cut where
     * the library's modulus or reduced-frequency range would refuse it. */
    const hda_master_params *q = &fit->par;
    const hda_range mr = HDA_RANGE_MODULUS, fr = HDA_RANGE_REDUCED_FREQUENCY;
    double l0 = floor((log10(q->fr_min_hz) - TABLE_WIDEN_DECADES) * TABLE_PER_DECADE);
    double l1 = ceil((log10(q->fr_max_hz) + TABLE_WIDEN_DECADES) * TABLE_PER_DECADE);
    int cap = (int)(l1 - l0) + 1, nrow = 0;
    double(*row)[3] = malloc((size_t)cap * sizeof *row);
    if (!row)
        return hda_error(HDA_ENOMEM, "out of memory writing material '%s'", name);
    for (int i = 0; i < cap; i++) {
        double f = pow(10.0, (l0 + i) / TABLE_PER_DECADE);
        double complex g = zener(q, f);
        int ok = f >= fr.lo && f <= fr.hi && creal(g) >= mr.lo && creal(g) <= mr.hi &&
                 cimag(g) >= mr.lo && cimag(g) <= mr.hi;
        if (ok) {
            row[nrow][0] = f;
            row[nrow][1] = creal(g);
            row[nrow][2] = cimag(g);
            nrow++;
        } else if (nrow > 0) {
            break; /* G' rises and G'' has one peak: the valid rows are one run */
        }
    }
    if (nrow < 2) {
        free(row);
        return hda_error(HDA_ENUMERIC, "master curve: material '%s' would have fewer than 2 "
                         "table rows inside the library's modulus range", name);
    }

    fprintf(out, "  %s:\n    model: master-curve\n    density: %.9g kg/m^3\n", name, density);
    write_list(out, "frequency", (const double(*)[3])row, nrow, 0, "Hz");
    write_list(out, "storage_modulus", (const double(*)[3])row, nrow, 1, "Pa");
    write_list(out, "loss_modulus", (const double(*)[3])row, nrow, 2, "Pa");
    free(row);
    if (q->shifted)
        fprintf(out, "    wlf: {c1: %.9g, c2: %.9g, t_ref: %.9g K}\n", q->c1, q->c2, q->t_ref_k);
    else
        fprintf(out, "    shift: {temperature: [%.9g K, %.9g K], a_T: [1, 1]}\n",
                q->t_ref_k - 0.5, q->t_ref_k + 0.5);
    fputs("    source: ", out);
    yaml_quoted(out, source);
    fputc('\n', out);
    if (fflush(out) || ferror(out))
        return hda_error(HDA_ENUMERIC, "master curve: could not write material '%s'", name);
    return HDA_OK;
}
