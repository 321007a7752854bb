/* The master-curve fit of identified modulus points: WLF shift factors by
 * NLopt over smoothed tables of ln G' and ln eta fitted by penalized linear
 * least squares, with the materials entry it writes (see hda/master.h and
 * docs/master-curve.md). */
#include <complex.h>
#include <lapacke.h>
#include <math.h>
#include <nlopt.h>
#include <stdlib.h>
#include <string.h>
#include "hda/config.h"
#include "hda/error.h"
#include "hda/master.h"

/* An unshifted fit (one temperature) holds this close to it. */
#define ONE_TEMPERATURE_K 0.5
/* The WLF pole T_ref - C2 stays at least this far below the coldest point. */
#define WLF_MARGIN_K 1.0
/* How far beyond the reduced range measured the curves continue (decades). */
#define REACH_DECADES 1.0
/* Node spacing (decades): fine enough for a polymer's transition, which
 * spans several decades, and on the decade grid published tables use. */
#define NODES_PER_DECADE 2
#define NODE_STEP (1.0 / NODES_PER_DECADE)
/* The widest reduced range a fit may span, and so its most nodes (integers,
 * so that the check below is a constant expression for every compiler). */
#define MAX_SPAN_DECADES 40
#define MAX_NODES 83
_Static_assert(MAX_NODES >= MAX_SPAN_DECADES * NODES_PER_DECADE + 3, "MAX_NODES too small");
/* The weight of the squared second differences of the node values against
 * the squared ln residuals of the points (see docs/master-curve.md). */
#define SMOOTHING 0.1

struct hda_master_fit {
    hda_master_params par;
    double node_x[MAX_NODES], node_g1[MAX_NODES], node_eta[MAX_NODES];
};

/* ---- The model ------------------------------------------------------------ */

/* The curves: nodes every NODE_STEP decades from x0, values in ln. */
typedef struct table {
    int n;
    double x0;
    const double *g1, *eta;
} table;

/* log10 a_T under (shifted, c1, c2, t_ref) at t; HDA_EINPUT (not recorded)
 * at or below the WLF pole, or away from the one temperature of an
 * unshifted fit. */
static int wlf_log_shift(const hda_master_params *par, double t, double *log10_at)
{
    double d = t - par->t_ref_k;
    if (!par->shifted) {
        *log10_at = 0;
        return fabs(d) <= ONE_TEMPERATURE_K ? HDA_OK : HDA_EINPUT;
    }
    if (!(par->c2 + d > 0))
        return HDA_EINPUT;
    *log10_at = -par->c1 * d / (par->c2 + d);
    return HDA_OK;
}

/* ln G' and ln eta of tab at lfr = log10 f_R: linear between nodes, along
 * the end segments beyond them (G' never falling there). */
static void curves(const table *tab, double lfr, double *ln_g1, double *ln_eta)
{
    double u = (lfr - tab->x0) / NODE_STEP;
    int j = (int)floor(u);
    j = j < 0 ? 0 : j > tab->n - 2 ? tab->n - 2 : j;
    double t = u - j;
    double s1 = tab->g1[j + 1] - tab->g1[j];
    if (t < 0 || t > 1)
        s1 = fmax(s1, 0);
    *ln_g1 = t > 1 ? tab->g1[j + 1] + s1 * (t - 1) : tab->g1[j] + s1 * t;
    *ln_eta = tab->eta[j] + (tab->eta[j + 1] - tab->eta[j]) * t;
}

static table table_of(const hda_master_fit *fit)
{
    return (table){fit->par.nnode, fit->node_x[0], fit->node_g1, fit->node_eta};
}

/* The reduced range the fit accepts, in log10 Hz. */
static void reach(const hda_master_params *par, double *lo, double *hi)
{
    *lo = log10(par->fr_min_hz) - REACH_DECADES;
    *hi = log10(par->fr_max_hz) + REACH_DECADES;
}

/* ---- Input ---------------------------------------------------------------- */

/* Checks point i; records the error. */
static int check_point(const hda_modulus_point *q, int i)
{
    const hda_range tr = HDA_RANGE_TEMPERATURE;
    const char *what = NULL;
    double v = 0;
    if (!(isfinite(q->f_hz) && q->f_hz > 0))
        what = "frequency f_hz", v = q->f_hz;
    else if (!(q->temp_k >= tr.lo && q->temp_k <= tr.hi))
        return hda_error(HDA_EINPUT, "modulus point %d: temperature temp_k must lie within "
                         "%g to %g K, got %g", i + 1, tr.lo, tr.hi, q->temp_k);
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

typedef struct fit_data {
    const hda_modulus_point *p;
    int n;
    hda_master_params par;        /* the shift of the evaluation */
    double *a, *b, *x;            /* LS matrix, right-hand sides, reduced log10 f */
    int nnode;                    /* the curves of the last evaluation */
    double x0, g1[MAX_NODES], eta[MAX_NODES];
    double lo, hi;                /* reduced range measured, log10 Hz */
    int failed;                   /* dgelsd's nonzero status, 0 when it never failed */
} fit_data;

/* Fits both tables to the points under d->par's shift; returns the penalized
 * sum of squares of ln G' and ln eta (HUGE_VAL for a shift spreading the
 * points over more than MAX_SPAN_DECADES). */
static double fit_curves(fit_data *d)
{
    int n = d->n;
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (int i = 0; i < n; i++) {
        double la;
        if (wlf_log_shift(&d->par, d->p[i].temp_k, &la))
            return HUGE_VAL; /* the bounds keep the pole away; never reached */
        d->x[i] = log10(d->p[i].f_hz) + la;
        lo = fmin(lo, d->x[i]);
        hi = fmax(hi, d->x[i]);
    }
    if (!(hi - lo <= MAX_SPAN_DECADES))
        return HUGE_VAL;
    int k0 = (int)floor(lo / NODE_STEP), k1 = (int)ceil(hi / NODE_STEP);
    if (k1 <= k0)
        k1 = k0 + 1;
    int m = k1 - k0 + 1, rows = n + m - 2;
    double x0 = k0 * NODE_STEP, w = sqrt(SMOOTHING);
    memset(d->a, 0, (size_t)rows * (size_t)m * sizeof *d->a);
    for (int i = 0; i < n; i++) {
        double u = (d->x[i] - x0) / NODE_STEP;
        int j = (int)floor(u);
        j = j < 0 ? 0 : j > m - 2 ? m - 2 : j;
        d->a[i * m + j] = 1 - (u - j);
        d->a[i * m + j + 1] = u - j;
        d->b[i * 2] = log(d->p[i].storage);
        d->b[i * 2 + 1] = log(d->p[i].eta);
    }
    for (int j = 1; j < m - 1; j++) {
        double *r = d->a + (size_t)(n + j - 1) * (size_t)m;
        r[j - 1] = w;
        r[j] = -2 * w;
        r[j + 1] = w;
        d->b[(n + j - 1) * 2] = d->b[(n + j - 1) * 2 + 1] = 0;
    }
    /* SVD least squares: with one reduced frequency only, the minimum-norm
     * table (flat) rather than a failure.  dgelsd returns the solution in
     * b's first m rows, so b has max(rows, m) of them. */
    double sv[MAX_NODES];
    lapack_int rank;
    lapack_int info = LAPACKE_dgelsd(LAPACK_ROW_MAJOR, rows, m, 2, d->a, m, d->b, 2, sv,
                                     1e-12, &rank);
    if (info) {
        d->failed = (int)info;
        return HUGE_VAL;
    }
    d->nnode = m;
    d->x0 = x0;
    d->lo = lo;
    d->hi = hi;
    for (int k = 0; k < m; k++) {
        d->g1[k] = d->b[k * 2];
        d->eta[k] = d->b[k * 2 + 1];
    }
    table tab = {m, x0, d->g1, d->eta};
    double s = 0;
    for (int i = 0; i < n; i++) {
        double g1, eta;
        curves(&tab, d->x[i], &g1, &eta);
        double r1 = g1 - log(d->p[i].storage), r2 = eta - log(d->p[i].eta);
        s += r1 * r1 + r2 * r2;
    }
    for (int k = 1; k < m - 1; k++) {
        double q1 = d->g1[k - 1] - 2 * d->g1[k] + d->g1[k + 1];
        double q2 = d->eta[k - 1] - 2 * d->eta[k] + d->eta[k + 1];
        s += SMOOTHING * (q1 * q1 + q2 * q2);
    }
    return isfinite(s) ? s : HUGE_VAL;
}

static double objective(unsigned nx, const double *x, double *grad, void *data)
{
    fit_data *d = data;
    d->par.c1 = x[0];
    d->par.c2 = x[1];
    return fit_curves(d);
}

/* One BOBYQA search of C1, C2 from x (updated); returns the objective
 * reached, HUGE_VAL when NLopt failed. */
static double search_shift(fit_data *d, const double *lo, const double *hi, double *x)
{
    nlopt_opt o = nlopt_create(NLOPT_LN_BOBYQA, 2);
    if (!o)
        return HUGE_VAL;
    double step[2] = {fmin(0.1 * (hi[0] - lo[0]), 1.0), fmin(0.1 * (hi[1] - lo[1]), 10.0)};
    nlopt_set_lower_bounds(o, lo);
    nlopt_set_upper_bounds(o, hi);
    nlopt_set_min_objective(o, objective, d);
    nlopt_set_initial_step(o, step);
    nlopt_set_xtol_rel(o, 1e-8);
    nlopt_set_ftol_rel(o, 1e-12);
    nlopt_set_maxeval(o, 600);
    double f = HUGE_VAL;
    nlopt_result r = nlopt_optimize(o, x, &f);
    nlopt_destroy(o);
    return r > 0 && isfinite(f) ? f : HUGE_VAL;
}

/* The residual summary of fit over the fitted points. */
static void summarize(hda_master_fit *fit, const hda_modulus_point *p, int n)
{
    hda_master_params *par = &fit->par;
    table tab = table_of(fit);
    double s1 = 0, s2 = 0, m1 = 0, m2 = 0;
    for (int i = 0; i < n; i++) {
        double la = 0, g1, eta;
        wlf_log_shift(par, p[i].temp_k, &la); /* inside the bounds: cannot fail */
        curves(&tab, log10(p[i].f_hz) + la, &g1, &eta);
        double r1 = exp(g1) / p[i].storage - 1, r2 = exp(eta) / p[i].eta - 1;
        s1 += r1 * r1;
        s2 += r2 * r2;
        m1 = fmax(m1, fabs(r1));
        m2 = fmax(m2, fabs(r2));
    }
    par->rms_storage = sqrt(s1 / n);
    par->rms_eta = sqrt(s2 / n);
    par->max_storage = m1;
    par->max_eta = m2;
}

/* Refuses a shift that leaves more than REACH_DECADES between neighbouring
 * reduced frequencies (d->x, as last fitted; d->a is scratch): the curve
 * across the gap rests on no point, and the points do not fix the shift
 * (moving one temperature's points away costs the fit next to nothing). */
static int check_overlap(fit_data *d)
{
    double *x = d->a, widest = 0, gap_lo = 0;
    memcpy(x, d->x, (size_t)d->n * sizeof *x);
    qsort(x, (size_t)d->n, sizeof *x, cmp_double);
    for (int i = 1; i < d->n; i++)
        if (x[i] - x[i - 1] > widest)
            widest = x[i] - x[i - 1], gap_lo = x[i - 1];
    if (widest > REACH_DECADES)
        return hda_error(HDA_ENUMERIC, "master curve: no point between reduced frequencies "
                         "%.4g and %.4g Hz (%.2g decades, at most %g allowed), so the shift "
                         "is not determined; measure at temperatures closer together",
                         pow(10.0, gap_lo), pow(10.0, gap_lo + widest), widest, REACH_DECADES);
    return HDA_OK;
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
        if (t[i] - t[nt - 1] > HDA_MASTER_SAME_TEMPERATURE_K)
            t[nt++] = t[i];
    double t_min = t[0], t_max = t[nt - 1], t_mid = t[(nt - 1) / 2];
    free(t);

    hda_master_params par = {0};
    par.shifted = nt > 1;
    par.t_ref_k = !par.shifted ? t_min : t_ref_k > 0 ? t_ref_k : t_mid;
    par.smoothing = SMOOTHING;
    par.n = n;
    par.t_min_k = t_min;
    par.t_max_k = t_max;
    const hda_range tr = HDA_RANGE_TEMPERATURE;
    if (par.t_ref_k < tr.lo || par.t_ref_k > tr.hi)
        return hda_error(HDA_EINPUT, "master curve: reference temperature %g K lies outside "
                         "%g to %g K", par.t_ref_k, tr.lo, tr.hi);
    /* Per curve a line's two unknowns (the smoothing fixes the rest), and
     * the shift's two constants. */
    int need = par.shifted ? 4 : 2;
    if (n < need)
        return hda_error(HDA_EINPUT, "master curve: %d modulus point%s for %d unknowns per "
                         "curve (%s); give at least %d", n, n == 1 ? "" : "s", need,
                         par.shifted ? "its slope and level, C1, C2"
                                     : "its slope and level at one temperature",
                         need);

    fit_data d = {.p = p, .n = n, .par = par};
    size_t rows = (size_t)n + MAX_NODES;
    d.a = malloc(rows * MAX_NODES * sizeof *d.a);
    d.b = malloc(rows * 2 * sizeof *d.b);
    d.x = malloc((size_t)n * sizeof *d.x);
    if (!d.a || !d.b || !d.x) {
        rc = hda_error(HDA_ENOMEM, "out of memory fitting a master curve");
        goto done;
    }

    double fbest = HUGE_VAL, best[2] = {0, 0};
    if (!par.shifted) {
        fbest = fit_curves(&d);
    } else {
        /* WLF constants within the library's ranges, so that the written
         * entry loads, and the pole below every point; several starts, as
         * BOBYQA is local. */
        /* (The temperatures' range, 700 K, keeps lo[1] below hi[1].) */
        double lo[2] = {1e-6, fmax(par.t_ref_k - t_min, 0) + WLF_MARGIN_K}, hi[2] = {100, 1000};
        static const double c1s[] = {1, 4, 10, 20}, c2s[] = {5, 50, 120, 300};
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                double x[2] = {c1s[i], fmin(fmax(c2s[j], lo[1] + 5), hi[1])};
                double f = search_shift(&d, lo, hi, x);
                if (f < fbest) {
                    fbest = f;
                    memcpy(best, x, sizeof best);
                }
            }
        d.par.c1 = best[0];
        d.par.c2 = best[1];
        if (isfinite(fbest))
            fbest = fit_curves(&d); /* the curves of the best shift */
    }
    if (d.failed) {
        rc = d.failed == LAPACK_WORK_MEMORY_ERROR
                 ? hda_error(HDA_ENOMEM, "out of memory in the master curve's least squares")
                 : hda_error(HDA_ENUMERIC, "master curve: LAPACK's least squares (dgelsd) "
                             "failed with status %d", d.failed);
        goto done;
    }
    if (!isfinite(fbest)) {
        rc = hda_error(HDA_ENUMERIC, "master curve: the least-squares fit found no shift "
                       "that keeps the points within %d decades of reduced frequency",
                       MAX_SPAN_DECADES);
        goto done;
    }
    if (par.shifted && (rc = check_overlap(&d)))
        goto done;
    hda_master_fit *fit = calloc(1, sizeof *fit);
    if (!fit) {
        rc = hda_error(HDA_ENOMEM, "out of memory fitting a master curve");
        goto done;
    }
    fit->par = d.par;
    fit->par.nnode = d.nnode;
    for (int k = 0; k < d.nnode; k++) {
        fit->node_x[k] = d.x0 + k * NODE_STEP;
        fit->node_g1[k] = d.g1[k];
        fit->node_eta[k] = d.eta[k];
    }
    fit->par.node_log10_hz = fit->node_x;
    fit->par.node_ln_storage = fit->node_g1;
    fit->par.node_ln_eta = fit->node_eta;
    fit->par.fr_min_hz = pow(10.0, d.lo);
    fit->par.fr_max_hz = pow(10.0, d.hi);
    summarize(fit, p, n);
    *out = fit;
    rc = HDA_OK;
done:
    free(d.a);
    free(d.b);
    free(d.x);
    return rc;
}

void hda_master_fit_free(hda_master_fit *fit) { free(fit); }

/* ---- Evaluation ----------------------------------------------------------- */

int hda_master_fit_log_shift(const hda_master_fit *fit, double temp_k, double *log10_at)
{
    if (!fit || !log10_at)
        return hda_error(HDA_EINPUT, "master curve: no fit given");
    if (!isfinite(temp_k))
        return hda_error(HDA_EINPUT, "master curve: temperature is not a number");
    if (wlf_log_shift(&fit->par, temp_k, log10_at)) {
        if (!fit->par.shifted)
            return hda_error(HDA_EINPUT, "master curve: temperature %g K lies more than %g K "
                             "from %g K, the only temperature measured", temp_k,
                             ONE_TEMPERATURE_K, fit->par.t_ref_k);
        return hda_error(HDA_EINPUT, "master curve: temperature %g K is at or below the WLF "
                         "limit T_ref - C2 = %g K", temp_k, fit->par.t_ref_k - fit->par.c2);
    }
    return HDA_OK;
}

void hda_master_fit_range(const hda_master_fit *fit, double *fr_lo_hz, double *fr_hi_hz)
{
    double lo = 0, hi = 0;
    if (fit)
        reach(&fit->par, &lo, &hi);
    if (fr_lo_hz)
        *fr_lo_hz = fit ? pow(10.0, lo) : 0;
    if (fr_hi_hz)
        *fr_hi_hz = fit ? pow(10.0, hi) : 0;
}

int hda_master_fit_modulus(const hda_master_fit *fit, double f_hz, double temp_k,
                           double complex *g)
{
    int rc;
    double la, lo, hi;
    if (!g)
        return hda_error(HDA_EINPUT, "master curve: no result pointer given");
    if (!(isfinite(f_hz) && f_hz > 0))
        return hda_error(HDA_EINPUT, "master curve: frequency %g Hz must be positive", f_hz);
    if ((rc = hda_master_fit_log_shift(fit, temp_k, &la)))
        return rc;
    double lfr = log10(f_hz) + la, g1, eta;
    reach(&fit->par, &lo, &hi);
    if (lfr < lo - 1e-9 || lfr > hi + 1e-9)
        return hda_error(HDA_EINPUT, "master curve: reduced frequency %.4g Hz (%g Hz at %g K) "
                         "lies beyond the fit's %.4g to %.4g Hz, the range measured and %g "
                         "decade each side", pow(10.0, lfr), f_hz, temp_k, pow(10.0, lo),
                         pow(10.0, hi), REACH_DECADES);
    table tab = table_of(fit);
    curves(&tab, fmin(fmax(lfr, lo), hi), &g1, &eta);
    *g = exp(g1) * (1.0 + I * exp(eta));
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
    } all[] = {{"c1", "", q->c1},
               {"c2", "K", q->c2},
               {"t_ref", "K", q->t_ref_k},
               {"smoothing", "", q->smoothing}};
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
        fprintf(out, "%s%.12g %s", i ? (i % 4 ? ", " : ",\n      ") : "", row[i][k], unit);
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

    /* The rows: the ends of the fit's range and the nodes between, which the
     * library interpolates (ln-ln linear) exactly as the fit does; then the
     * longest run inside the library's modulus range. */
    const hda_master_params *q = &fit->par;
    const hda_range mr = HDA_RANGE_MODULUS;
    table tab = table_of(fit);
    double lo, hi, x[MAX_NODES + 2];
    reach(q, &lo, &hi);
    int nx = 0;
    x[nx++] = lo;
    for (int k = 0; k < q->nnode; k++)
        if (fit->node_x[k] > lo + 1e-9 && fit->node_x[k] < hi - 1e-9)
            x[nx++] = fit->node_x[k];
    x[nx++] = hi;
    double row[MAX_NODES + 2][3];
    int start = 0, best = 0;
    for (int i = 0, run = 0; i < nx; i++) {
        double g1, eta;
        curves(&tab, x[i], &g1, &eta);
        row[i][0] = pow(10.0, x[i]);
        row[i][1] = exp(g1);
        row[i][2] = exp(g1 + eta);
        int ok = row[i][1] >= mr.lo && row[i][1] <= mr.hi && row[i][2] >= mr.lo &&
                 row[i][2] <= mr.hi;
        run = ok ? run + 1 : 0;
        if (run > best)
            best = run, start = i - run + 1;
    }
    if (best < 2)
        return hda_error(HDA_ENUMERIC, "master curve: material '%s' would have fewer than 2 "
                         "table rows inside the library's modulus range", name);

    fprintf(out, "  %s:\n    model: master-curve\n    density: %.9g kg/m^3\n", name, density);
    const double(*rows)[3] = (const double(*)[3])(row + start);
    write_list(out, "frequency", rows, best, 0, "Hz");
    write_list(out, "storage_modulus", rows, best, 1, "Pa");
    write_list(out, "loss_modulus", rows, best, 2, "Pa");
    if (q->shifted)
        fprintf(out, "    wlf: {c1: %.12g, c2: %.12g, t_ref: %.12g K}\n", q->c1, q->c2,
                q->t_ref_k);
    else
        fprintf(out, "    shift: {temperature: [%.12g K, %.12g K], a_T: [1, 1]}\n",
                q->t_ref_k - ONE_TEMPERATURE_K, q->t_ref_k + ONE_TEMPERATURE_K);
    fputs("    source: ", out);
    yaml_quoted(out, source);
    fputc('\n', out);
    if (fflush(out) || ferror(out))
        return hda_error(HDA_ENUMERIC, "master curve: could not write material '%s'", name);
    return HDA_OK;
}
