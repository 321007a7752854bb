/* Lobes and strain-energy peaks of a mode (THEORY §7): curvature zeros split
 * the beam; each lobe's energy comes from the element strain energies,
 * distributed inside an element like the square of its linear curvature. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "internal.h"

typedef struct elem_curv {
    double ka, kb; /* curvature at xi = 0 and 1 */
    double E;      /* strain energy of the element, all layers */
    double Q;      /* integral of kappa^2 over xi in [0, 1] */
} elem_curv;

typedef struct lobe_ctx {
    const hda_model *m;
    elem_curv *ec;
    double *cum; /* energy before element e, ne + 1 entries */
} lobe_ctx;

/* Energy of element e over xi in [0, xi]. */
static double elem_cum(const elem_curv *c, double xi)
{
    if (!(c->Q > 0))
        return c->E * xi;
    const double d = c->kb - c->ka;
    return c->E * (c->ka * c->ka * xi + c->ka * d * xi * xi + d * d * xi * xi * xi / 3.0) / c->Q;
}

/* Cumulative strain energy from x = 0 to x (m). */
static double cum_at(const lobe_ctx *L, double x)
{
    double xi;
    int e = hda_model_element_at(L->m, x, &xi);
    return L->cum[e] + elem_cum(&L->ec[e], xi);
}

/* Position where the cumulative energy reaches target, within [a, b]. */
static double cum_inverse(const lobe_ctx *L, double target, double a, double b)
{
    for (int it = 0; it < 200 && b - a > 1e-12 * L->m->beam.length; it++) {
        double c = 0.5 * (a + b);
        if (cum_at(L, c) < target)
            a = c;
        else
            b = c;
    }
    return 0.5 * (a + b);
}

/* Energy density at element e, local xi. */
static double density(const lobe_ctx *L, int e, double xi)
{
    const elem_curv *c = &L->ec[e];
    const double l = L->m->x[e + 1] - L->m->x[e];
    const double k = c->ka + (c->kb - c->ka) * xi;
    return c->Q > 0 ? c->E * k * k / (c->Q * l) : c->E / l;
}

/* Whether support bc holds the slope (clamped, sliding): there the curvature
 * need not vanish, and a lobe peaking at it is a boundary lobe. */
static int fixed_slope(hda_bc bc)
{
    return (hda_bc_fixed_slots(bc, HDA_CLAMP_BASE) >> HDA_SLOT_THETA) & 1u;
}

int hda_mode_lobes(const hda_model *m, double f_hz, const double *u, hda_peak_def def,
                   double energy_fraction, hda_lobe **lobes, int *nlobes)
{
    *lobes = NULL;
    *nlobes = 0;
    const int ne = m->ne;
    const double Lb = m->beam.length;
    double *U = malloc((size_t)ne * m->nlayer * sizeof *U);
    elem_curv *ec = malloc((size_t)ne * sizeof *ec);
    double *cum = malloc((size_t)(ne + 1) * sizeof *cum);
    double *zero = malloc((size_t)(2 * ne + 2) * sizeof *zero);
    hda_lobe *out = NULL;
    int rc = (!U || !ec || !cum || !zero) ? hda_error(HDA_ENOMEM, "out of memory for lobes") : 0;
    if (!rc)
        rc = hda_energy_elements(m, f_hz, u, U);
    if (rc)
        goto done;
    cum[0] = 0.0;
    for (int e = 0; e < ne; e++) {
        int map[4];
        hda_model_element_dofs(m, e, HDA_FIELD_BIT(HDA_F_W), map);
        double q[4];
        for (int k = 0; k < 4; k++)
            q[k] = map[k] >= 0 ? u[map[k]] : 0.0;
        const double l = m->x[e + 1] - m->x[e];
        /* w'' of the Hermite cubic at xi = 0 and 1 */
        ec[e].ka = (-6 * q[0] - 4 * l * q[1] + 6 * q[2] - 2 * l * q[3]) / (l * l);
        ec[e].kb = (6 * q[0] + 2 * l * q[1] - 6 * q[2] + 4 * l * q[3]) / (l * l);
        const double d = ec[e].kb - ec[e].ka;
        ec[e].Q = ec[e].ka * ec[e].ka + ec[e].ka * d + d * d / 3.0;
        double E = 0.0;
        for (int ly = 0; ly < m->nlayer; ly++)
            E += U[e * m->nlayer + ly];
        ec[e].E = E > 0 ? E : 0.0;
        cum[e + 1] = cum[e] + ec[e].E;
    }
    const double total = cum[ne];
    if (!(total > 0)) {
        rc = hda_error(HDA_ENUMERIC, "the mode carries no strain energy (a rigid-body mode?)");
        goto done;
    }
    lobe_ctx L = {m, ec, cum};
    /* Curvature zeros inside elements and sign changes across nodes. */
    int nz = 0;
    zero[nz++] = 0.0;
    for (int e = 0; e < ne; e++) {
        const double l = m->x[e + 1] - m->x[e];
        if (ec[e].ka * ec[e].kb < 0)
            zero[nz++] = m->x[e] + l * ec[e].ka / (ec[e].ka - ec[e].kb);
        else if (e + 1 < ne && ec[e].kb * ec[e + 1].ka < 0)
            zero[nz++] = m->x[e + 1];
    }
    zero[nz++] = Lb;
    /* Merge lobes too small to be real into a neighbour. */
    for (int again = 1; again && nz > 2;) {
        again = 0;
        for (int k = 0; k + 1 < nz; k++) {
            double share = (cum_at(&L, zero[k + 1]) - cum_at(&L, zero[k])) / total;
            if (share < 1e-3) {
                int drop = k == 0 ? 1 : k + 1 == nz - 1 ? k : k + 1;
                if (k > 0 && k + 1 < nz - 1) {
                    double left = cum_at(&L, zero[k]) - cum_at(&L, zero[k - 1]);
                    double right = cum_at(&L, zero[k + 2]) - cum_at(&L, zero[k + 1]);
                    drop = left < right ? k : k + 1;
                }
                memmove(&zero[drop], &zero[drop + 1], (size_t)(nz - drop - 1) * sizeof *zero);
                nz--;
                again = 1;
                break;
            }
        }
    }
    const int n = nz - 1;
    out = calloc((size_t)n, sizeof *out);
    if (!out) {
        rc = hda_error(HDA_ENOMEM, "out of memory for lobes");
        goto done;
    }
    for (int k = 0; k < n; k++) {
        hda_lobe *lb = &out[k];
        const double a = zero[k], b = zero[k + 1];
        const double ca = cum_at(&L, a), cb = cum_at(&L, b);
        lb->x0 = a / Lb;
        lb->x1 = b / Lb;
        lb->energy = (cb - ca) / total;
        /* kappa^2 is convex on an element, so the density peaks at an element
         * end or at a lobe end. */
        double best = -1, xbest = a;
        for (int e = 0; e < ne; e++)
            for (int s = 0; s < 2; s++) {
                double x = m->x[e + s];
                if (x < a - 1e-12 * Lb || x > b + 1e-12 * Lb)
                    continue;
                double dv = density(&L, e, s);
                if (dv > best) {
                    best = dv;
                    xbest = x;
                }
            }
        lb->x_max = xbest / Lb;
        lb->boundary = (xbest <= 1e-12 * Lb && fixed_slope(m->beam.bc[0])) ||
                       (xbest >= Lb * (1 - 1e-12) && fixed_slope(m->beam.bc[1]));
        if (def == HDA_PEAK_ENERGY) {
            double f = energy_fraction > 0 && energy_fraction <= 1 ? energy_fraction : 0.9;
            lb->peak[0] = cum_inverse(&L, ca + 0.5 * (1 - f) * (cb - ca), a, b) / Lb;
            lb->peak[1] = cum_inverse(&L, ca + 0.5 * (1 + f) * (cb - ca), a, b) / Lb;
        } else {
            lb->peak[0] = lb->x0;
            lb->peak[1] = lb->x1;
        }
    }
    for (int k = 0; k < n; k++) {
        if (out[k].boundary)
            continue;
        int rank = 1;
        for (int j = 0; j < n; j++)
            if (j != k && !out[j].boundary &&
                (out[j].energy > out[k].energy || (out[j].energy == out[k].energy && j < k)))
                rank++;
        out[k].rank = rank;
    }
    *lobes = out;
    *nlobes = n;
    out = NULL;
done:
    free(U);
    free(ec);
    free(cum);
    free(zero);
    free(out);
    return rc;
}
