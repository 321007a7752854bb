/* The one-dimensional searches of hda: Brent's maximisation, and on it the
 * peak and half-power search of any response magnitude (a log grid brackets
 * the peak, Brent refines it, the Illinois variant of regula falsi finds each
 * half-power point, all in ln f). */
#include <math.h>
#include <stdlib.h>
#include "internal.h"

/* The tolerances of hda_half_power_search (the reduced models' search, which
 * tuning ranks settings by, so that they hold the shift bound to its last
 * digit).  How far the peak is located in ln f: near a maximum |H| is flat
 * to second order, so function values cannot place it much closer than the
 * square root of the machine epsilon; 1e-8 is as close as is meaningful and
 * far below what any loss factor prints.  A half-power point is done when
 * |H|^2 is cross of the level's, or when its bracket in ln f is cross_rel of
 * its distance from the peak: eta is then good to about that fraction,
 * whatever its size, far below the digits printed.  (A relative bracket also
 * stops the search where the response's round-off, near a lightly damped
 * peak, makes ln|H| noisy.) */
static const hda_search_tol hda_search_tight = {1e-8, 1e-12, 1e-7};

typedef struct search {
    hda_magnitude_fn mag;
    void *data;
    hda_search_tol tol;
    int n, evals;
    double *u, *h; /* grid: ln f and |H| */
} search;

static int eval(search *s, double u, double *h)
{
    const double f = exp(u);
    int rc = s->mag(s->data, f, h);
    s->evals++;
    if (!rc && !(isfinite(*h) && *h >= 0))
        rc = hda_error(HDA_ENUMERIC, "non-finite response at %g Hz", f);
    return rc;
}

int hda_maximize(hda_objective_fn fn, void *data, double a, double b, double x, double fx,
                 double tol, double *x_best, double *f_best)
{
    /* Brent's method, written for a maximum: parabolic steps through the
     * three best points where they fall well inside the bracket and shrink
     * fast enough, golden-section steps where they would not. */
    const double cg = 0.5 * (3.0 - sqrt(5.0));
    double w = x, v = x, fw = fx, fv = fx, d = 0, e = 0;
    for (int it = 0; it < 200; it++) {
        const double mid = 0.5 * (a + b), tol2 = 2 * tol;
        if (fabs(x - mid) <= tol2 - 0.5 * (b - a))
            break;
        int golden = 1;
        if (fabs(e) > tol) {
            /* Minimising -f: the parabola through (x, -fx), (w, -fw), (v, -fv). */
            double r = (x - w) * (fv - fx), q = (x - v) * (fw - fx), p = (x - v) * q - (x - w) * r;
            q = 2 * (q - r);
            if (q > 0)
                p = -p;
            else
                q = -q;
            const double e_old = e;
            e = d;
            if (fabs(p) < fabs(0.5 * q * e_old) && p > q * (a - x) && p < q * (b - x)) {
                d = p / q;
                const double u = x + d;
                if (u - a < tol2 || b - u < tol2)
                    d = mid > x ? tol : -tol;
                golden = 0;
            }
        }
        if (golden) {
            e = (x >= mid ? a : b) - x;
            d = cg * e;
        }
        const double u = x + (fabs(d) >= tol ? d : (d > 0 ? tol : -tol));
        double fu;
        int rc = fn(data, u, &fu);
        if (rc)
            return rc;
        if (fu >= fx) {
            if (u < x)
                b = x;
            else
                a = x;
            v = w, fv = fw, w = x, fw = fx, x = u, fx = fu;
        } else {
            if (u < x)
                a = u;
            else
                b = u;
            if (fu >= fw || w == x) {
                v = w, fv = fw, w = u, fw = fu;
            } else if (fu >= fv || v == x || v == w) {
                v = u, fv = fu;
            }
        }
    }
    *x_best = x;
    *f_best = fx;
    return HDA_OK;
}

/* The search works on psi = 1 / |H|^2: near a resonance it is close to a
 * parabola in ln f far beyond the half-power band (for one mode with loss
 * factor eta, psi ~ k^2 ((1 - f^2/f0^2)^2 + eta^2)), so parabolic steps and
 * secants converge from brackets of the grid's coarse spacing, where ln|H|
 * would be a narrow spike. */
static double psi_of(double h) { return h > 0 ? 1 / (h * h) : INFINITY; }

/* -psi(e^u), the objective the peak search maximises. */
static int neg_psi(void *data, double u, double *value)
{
    search *s = data;
    double h;
    int rc = eval(s, u, &h);
    *value = -psi_of(h);
    return rc;
}

/* Distance from the half-power level of a magnitude h: (level / h)^2 - 1,
 * negative above the level, positive below. */
static double below(double h, double level)
{
    return h > 0 ? (level / h) * (level / h) - 1 : INFINITY;
}

/* Where g, a parabola with its vertex (v, gv <= 0) through (x, gx), is 0. */
static double vertex_root(double v, double gv, double x, double gx)
{
    return gx > gv ? v + (x - v) * sqrt(-gv / (gx - gv)) : NAN;
}

/* The ln f between u_in (at or above the level: g_in <= 0) and u_out (below
 * it: g_out > 0) where |H| crosses level.  The first steps take g as a
 * parabola with its vertex at u_in, right when u_in is the peak; then
 * secants through the last two points.  A step that would leave the bracket
 * is replaced by regula falsi on it, Illinois-style (the stale end's value
 * halved when the same end moves twice), so that it always closes in. */
static int cross(search *s, double u_in, double g_in, double u_out, double g_out, double level,
                 double u_peak, double *out)
{
    const double v = u_in, gv = g_in;
    int side = 0;
    double c = vertex_root(v, gv, u_out, g_out), p = NAN, gp = NAN, last = u_in;
    for (int it = 0; it < 200; it++) {
        if (!(c > fmin(u_in, u_out) && c < fmax(u_in, u_out)))
            c = isfinite(g_out) && g_out != g_in
                    ? (u_in * g_out - u_out * g_in) / (g_out - g_in)
                    : 0.5 * (u_in + u_out);
        if (!(c > fmin(u_in, u_out) && c < fmax(u_in, u_out)))
            c = 0.5 * (u_in + u_out);
        double h;
        int rc = eval(s, c, &h);
        if (rc)
            return rc;
        const double gc = below(h, level);
        last = c;
        if (fabs(gc) <= s->tol.cross || fabs(u_out - u_in) <= s->tol.cross_rel * fabs(c - u_peak))
            break;
        if (gc > 0) {
            u_out = c, g_out = gc;
            if (side == -1)
                g_in *= 0.5;
            side = -1;
        } else {
            u_in = c, g_in = gc;
            if (side == 1)
                g_out *= 0.5;
            side = 1;
        }
        const double next = isnan(p) ? vertex_root(v, gv, c, gc)
                            : gc != gp ? c - gc * (c - p) / (gc - gp) : NAN;
        p = c, gp = gc, c = next;
    }
    *out = exp(last);
    return HDA_OK;
}

/* The grid and the refined peak; *k the grid's largest point.  On
 * HDA_ENUMERIC (largest at an edge) out holds that edge point. */
static int find_peak(search *s, double f_lo, double f_hi, hda_half_power *out, int *k)
{
    if (!(f_lo > 0 && f_hi > f_lo))
        return hda_error(HDA_EINPUT, "half-power band [%g, %g] Hz is not increasing", f_lo, f_hi);
    const double a = log(f_lo), b = log(f_hi);
    *k = 0;
    for (int i = 0; i < s->n; i++) {
        s->u[i] = i == s->n - 1 ? b : a + (b - a) * i / (s->n - 1);
        int rc = eval(s, s->u[i], &s->h[i]);
        if (rc)
            return rc;
        if (s->h[i] > s->h[*k])
            *k = i;
    }
    out->f_peak = exp(s->u[*k]);
    out->peak = s->h[*k];
    if (*k == 0 || *k == s->n - 1)
        return hda_error(HDA_ENUMERIC, "no resonance peak inside %.4g-%.4g Hz (the response "
                         "is largest at the band's edge)", f_lo, f_hi);
    double u, p;
    int rc = hda_maximize(neg_psi, s, s->u[*k - 1], s->u[*k + 1], s->u[*k], -psi_of(s->h[*k]),
                          s->tol.peak, &u, &p);
    if (!rc) {
        out->f_peak = exp(u);
        out->peak = 1 / sqrt(-p);
    }
    return rc;
}

static int search_new(hda_magnitude_fn mag, void *data, const hda_search_tol *tol, int grid,
                      search *s)
{
    *s = (search){mag, data, *tol, grid < 8 ? 8 : grid, 0, NULL, NULL};
    s->u = malloc(2 * (size_t)s->n * sizeof *s->u);
    if (!s->u)
        return hda_error(HDA_ENOMEM, "out of memory for the half-power search");
    s->h = s->u + s->n;
    return HDA_OK;
}

/* The two half-power points around the peak find_peak left in out. */
static int crossings(search *s, int k, double f_lo, double f_hi, hda_half_power *out)
{
    const double up = log(out->f_peak), level = out->peak / sqrt(2.0);
    /* Outward from the peak to the first grid point below the level on each
     * side; the inner end of each bracket is the last grid point above it,
     * or the peak itself when a sharp peak leaves every grid point below. */
    int il = k, ir = k;
    while (il >= 0 && s->u[il] >= up)
        il--;
    while (ir < s->n && s->u[ir] <= up)
        ir++;
    int jl = il, jr = ir;
    while (jl >= 0 && s->h[jl] >= level)
        jl--;
    while (jr < s->n && s->h[jr] >= level)
        jr++;
    if (jl < 0 || jr >= s->n)
        return hda_error(HDA_ENUMERIC, "the half-power points of the peak at %.4g Hz lie "
                         "outside %.4g-%.4g Hz (too much damping or overlapping modes)",
                         out->f_peak, f_lo, f_hi);
    const double gp = below(out->peak, level);
    const double ul = jl < il ? s->u[jl + 1] : up, ur = jr > ir ? s->u[jr - 1] : up;
    const double gl = jl < il ? below(s->h[jl + 1], level) : gp;
    const double gr = jr > ir ? below(s->h[jr - 1], level) : gp;
    int rc = cross(s, ul, gl, s->u[jl], below(s->h[jl], level), level, up, &out->f1);
    if (!rc)
        rc = cross(s, ur, gr, s->u[jr], below(s->h[jr], level), level, up, &out->f2);
    if (!rc)
        out->eta = (out->f2 - out->f1) / out->f_peak;
    return rc;
}

/* The grid, the peak and, with half_power set, the half-power points. */
static int search_run(hda_magnitude_fn mag, void *data, double f_lo, double f_hi, int grid,
                      const hda_search_tol *tol, int half_power, hda_half_power *out)
{
    search s;
    int k = 0, rc = search_new(mag, data, tol, grid, &s);
    *out = (hda_half_power){0};
    if (!rc)
        rc = find_peak(&s, f_lo, f_hi, out, &k);
    if (!rc && half_power)
        rc = crossings(&s, k, f_lo, f_hi, out);
    out->evaluations = s.evals;
    free(s.u);
    return rc;
}

int hda_peak_search_tol(hda_magnitude_fn mag, void *data, double f_lo, double f_hi, int grid,
                        const hda_search_tol *tol, hda_half_power *out)
{
    return search_run(mag, data, f_lo, f_hi, grid, tol, 0, out);
}

int hda_half_power_search_tol(hda_magnitude_fn mag, void *data, double f_lo, double f_hi,
                              int grid, const hda_search_tol *tol, hda_half_power *out)
{
    return search_run(mag, data, f_lo, f_hi, grid, tol, 1, out);
}

int hda_peak_search(hda_magnitude_fn mag, void *data, double f_lo, double f_hi, int grid,
                    hda_half_power *out)
{
    return search_run(mag, data, f_lo, f_hi, grid, &hda_search_tight, 0, out);
}

int hda_half_power_search(hda_magnitude_fn mag, void *data, double f_lo, double f_hi, int grid,
                          hda_half_power *out)
{
    return search_run(mag, data, f_lo, f_hi, grid, &hda_search_tight, 1, out);
}

/* ---- Measured samples ------------------------------------------------------ */

/* The magnitude between samples, for the search above: ln|H| linear in ln f
 * between neighbouring samples, except over the peak's window of samples
 * [w0, w1] around the band's largest one, where the least-squares parabola
 * in ln f through them stands for the peak the sampling straddles.  The
 * window's end samples take the parabola's values, so that the curve is
 * continuous. */
typedef struct sampled {
    const double *u, *y; /* ln f and ln|H| of n samples, u increasing */
    int n, w0, w1;       /* the peak's window, 0 < w0 < w1 < n - 1 */
    double uc, c0, c1, c2; /* the parabola: c0 + c1 (u - uc) + c2 (u - uc)^2 */
} sampled;

static double parabola(const sampled *s, double u)
{
    const double d = u - s->uc;
    return s->c0 + d * (s->c1 + d * s->c2);
}

static int sampled_mag(void *data, double f, double *mag)
{
    const sampled *s = data;
    const double u = log(f);
    double y;
    if (u >= s->u[s->w0] && u <= s->u[s->w1]) {
        y = parabola(s, u);
    } else {
        int lo = 0, hi = s->n - 1; /* u[lo] <= u <= u[hi] */
        while (hi - lo > 1) {
            const int mid = (lo + hi) / 2;
            if (s->u[mid] <= u)
                lo = mid;
            else
                hi = mid;
        }
        const double ylo = lo == s->w1 ? parabola(s, s->u[lo]) : s->y[lo];
        const double yhi = hi == s->w0 ? parabola(s, s->u[hi]) : s->y[hi];
        y = ylo + (u - s->u[lo]) / (s->u[hi] - s->u[lo]) * (yhi - ylo);
    }
    *mag = exp(y);
    return HDA_OK;
}

/* The peak's window: the contiguous samples around k within PEAK_WINDOW of
 * its magnitude, at least k - 1 to k + 1, inside [lo, hi].  Over that top
 * a resonance's ln|H| is a parabola in ln f to within a few parts in a
 * thousand of its curvature (1 - |H|/|H|max up to 0.1), and fitting all its
 * samples averages their noise: the largest of many noisy samples alone
 * lies above the peak, which narrowed eta by 6 % at 1 % noise. */
#define PEAK_WINDOW 0.9

/* Least squares of the parabola through the window's samples into s
 * (about the middle sample, which keeps the normal equations well
 * conditioned); 0, or -1 when the samples give no concave parabola. */
static int fit_peak(sampled *s, int k)
{
    s->uc = s->u[k];
    double m[3][4] = {{0}};
    for (int i = s->w0; i <= s->w1; i++) {
        const double d = s->u[i] - s->uc, p[3] = {1, d, d * d};
        for (int r = 0; r < 3; r++) {
            for (int c = 0; c < 3; c++)
                m[r][c] += p[r] * p[c];
            m[r][3] += p[r] * s->y[i];
        }
    }
    /* Gaussian elimination on the 3 x 3 normal equations (positive
     * definite: at least three distinct abscissae). */
    for (int c = 0; c < 3; c++) {
        if (!(fabs(m[c][c]) > 0))
            return -1;
        for (int r = c + 1; r < 3; r++) {
            const double t = m[r][c] / m[c][c];
            for (int j = c; j < 4; j++)
                m[r][j] -= t * m[c][j];
        }
    }
    double x[3];
    for (int r = 2; r >= 0; r--) {
        double v = m[r][3];
        for (int j = r + 1; j < 3; j++)
            v -= m[r][j] * x[j];
        x[r] = v / m[r][r];
    }
    s->c0 = x[0], s->c1 = x[1], s->c2 = x[2];
    return s->c2 < 0 && isfinite(s->c0) && isfinite(s->c1) ? 0 : -1;
}

int hda_half_power_sampled(const double *f, const double *mag, int n, double f_lo, double f_hi,
                           hda_half_power *out)
{
    *out = (hda_half_power){0};
    if (!(f_lo > 0 && f_hi > f_lo))
        return hda_error(HDA_EINPUT, "half-power band [%g, %g] Hz is not increasing", f_lo, f_hi);
    for (int i = 0; i < n; i++)
        if (!(isfinite(f[i]) && f[i] > 0 && isfinite(mag[i]) && mag[i] > 0) ||
            (i && !(f[i] > f[i - 1])))
            return hda_error(HDA_EINPUT, "sample %d: frequencies must increase and be "
                             "positive, magnitudes positive and finite", i + 1);
    /* The samples inside the band, with one neighbour beyond each end so
     * that the curve reaches the band's edges; the band shrinks to the
     * samples where they stop short of it. */
    int a = 0, b = n - 1;
    while (a < n - 1 && f[a + 1] <= f_lo)
        a++;
    while (b > 0 && f[b - 1] >= f_hi)
        b--;
    const double lo = fmax(f_lo, f[a]), hi = fmin(f_hi, f[b]);
    int k = -1, inside = 0;
    for (int i = a; i <= b; i++)
        if (f[i] >= lo && f[i] <= hi) {
            inside++;
            if (k < 0 || mag[i] > mag[k])
                k = i;
        }
    if (inside < 3 || !(hi > lo))
        return hda_error(HDA_ENUMERIC, "%d measured point%s inside %.4g-%.4g Hz, too few for "
                         "a peak", inside, inside == 1 ? "" : "s", f_lo, f_hi);
    if (k == a || k == b || !(f[k - 1] >= lo && f[k + 1] <= hi))
        return hda_error(HDA_ENUMERIC, "no resonance peak inside %.4g-%.4g Hz (the measured "
                         "response is largest at the band's edge)", f_lo, f_hi);
    const int m = b - a + 1;
    double *u = malloc(2 * (size_t)m * sizeof *u);
    if (!u)
        return hda_error(HDA_ENOMEM, "out of memory for the measured half-power points");
    double *y = u + m;
    for (int i = 0; i < m; i++) {
        u[i] = log(f[a + i]);
        y[i] = log(mag[a + i]);
    }
    sampled s = {u, y, m, k - a - 1, k - a + 1, 0, 0, 0, 0};
    const double top = log(PEAK_WINDOW) + y[k - a];
    while (s.w0 > 0 && f[a + s.w0 - 1] >= lo && y[s.w0 - 1] >= top)
        s.w0--;
    while (s.w1 < m - 1 && f[a + s.w1 + 1] <= hi && y[s.w1 + 1] >= top)
        s.w1++;
    if (fit_peak(&s, k - a)) {
        free(u);
        return hda_error(HDA_ENUMERIC, "no resonance peak inside %.4g-%.4g Hz (the measured "
                         "samples around the largest give no peak)", f_lo, f_hi);
    }
    /* A grid finer than the sampling, so that the search sees every
     * sample's interval; the rule of the peak and its half-power points is
     * then the search's, as for a model. */
    const int grid = 4 * inside + 48;
    int rc = hda_half_power_search(sampled_mag, &s, lo, hi, grid, out);
    free(u);
    return rc;
}
