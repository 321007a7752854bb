/* The piezo patch element of THEORY §4 (each bonded layer moves with
 * u = u_b - z w', glue rigid) and the actuator and sensor vectors of §5,
 * which act on the stretch u(x2) - u(x1) of a layer. */
#include <math.h>
#include <string.h>
#include "active.h"

void pz_stack_build(const pz_transducer *tr, int face, double hb, double hg, pz_stack *s)
{
    memset(s, 0, sizeof *s);
    double z = hb / 2 + hg; /* distance of the next layer's inner face */
    const pz_layer cover = {0, tr->cover_thickness, tr->width, tr->cover_modulus,
                            tr->cover_density};
    const pz_layer ceramic = {0, tr->c_thickness, tr->c_width, 1.0 / tr->s11, tr->density};
    pz_layer order[3];
    int n = 0;
    if (tr->cover_thickness > 0)
        order[n++] = cover;
    s->ceramic = n;
    order[n++] = ceramic;
    if (tr->cover_thickness > 0)
        order[n++] = cover;
    for (int k = 0; k < n; k++) {
        s->layer[k] = order[k];
        s->layer[k].z = face * (z + order[k].t / 2);
        z += order[k].t;
    }
    s->n = n;
}

/* Hermite shape functions on xi in [0, 1] of an element of length l: value,
 * first and second derivative with respect to x. */
static void hermite(double xi, double l, double N[4], double d1[4], double d2[4])
{
    N[0] = 1 - 3 * xi * xi + 2 * xi * xi * xi;
    N[1] = l * (xi - 2 * xi * xi + xi * xi * xi);
    N[2] = 3 * xi * xi - 2 * xi * xi * xi;
    N[3] = l * (xi * xi * xi - xi * xi);
    d1[0] = (-6 * xi + 6 * xi * xi) / l;
    d1[1] = 1 - 4 * xi + 3 * xi * xi;
    d1[2] = (6 * xi - 6 * xi * xi) / l;
    d1[3] = 3 * xi * xi - 2 * xi;
    d2[0] = (-6 + 12 * xi) / (l * l);
    d2[1] = (-4 + 6 * xi) / l;
    d2[2] = (6 - 12 * xi) / (l * l);
    d2[3] = (6 * xi - 2) / l;
}

void pz_layer_matrices(const pz_layer *ly, double l, double *K, double *M)
{
    /* Four Gauss-Legendre points integrate the degree-6 products exactly. */
    static const double gx[4] = {-0.861136311594052575, -0.339981043584856265,
                                 0.339981043584856265, 0.861136311594052575};
    static const double gw[4] = {0.347854845137453857, 0.652145154862546143,
                                 0.652145154862546143, 0.347854845137453857};
    const double A = ly->b * ly->t, I0 = ly->b * ly->t * ly->t * ly->t / 12.0, z = ly->z;
    memset(K, 0, 36 * sizeof *K);
    memset(M, 0, 36 * sizeof *M);
    for (int q = 0; q < 4; q++) {
        const double xi = 0.5 * (1 + gx[q]), wq = 0.5 * gw[q] * l;
        double N[4], d1[4], d2[4];
        hermite(xi, l, N, d1, d2);
        /* Curvature, layer strain u' = u_b' - z w'', transverse and axial
         * displacement u = u_b - z w', as rows over the 6 local DOFs. */
        double kap[6] = {d2[0], d2[1], d2[2], d2[3], 0, 0};
        double eps[6] = {-z * d2[0], -z * d2[1], -z * d2[2], -z * d2[3], -1 / l, 1 / l};
        double wv[6] = {N[0], N[1], N[2], N[3], 0, 0};
        double uv[6] = {-z * d1[0], -z * d1[1], -z * d1[2], -z * d1[3], 1 - xi, xi};
        for (int i = 0; i < 6; i++)
            for (int j = 0; j < 6; j++) {
                K[i * 6 + j] += wq * (I0 * kap[i] * kap[j] + A * eps[i] * eps[j]);
                M[i * 6 + j] += wq * ly->rho * A * (wv[i] * wv[j] + uv[i] * uv[j]);
            }
    }
}

void pz_stretch_vector(const hda_model *m, int e0, int e1, double z, double a, double *v)
{
    /* Local DOFs of an element on W|UB: w1 theta1 w2 theta2 ub1 ub2. */
    const unsigned fields = HDA_FIELD_BIT(HDA_F_W) | HDA_FIELD_BIT(HDA_F_UB);
    int map[HDA_LOCAL_MAX];
    pz_host->element_dofs(m, e0, fields, map);
    if (map[1] >= 0)
        v[map[1]] += a * z; /* -(-z theta1) */
    if (map[4] >= 0)
        v[map[4]] -= a;
    pz_host->element_dofs(m, e1 - 1, fields, map);
    if (map[3] >= 0)
        v[map[3]] -= a * z;
    if (map[5] >= 0)
        v[map[5]] += a;
}

/* Moduli do not depend on frequency: the ceramic's 1/s11 and the cover's,
 * each with its loss factor. */
int pz_modulus_const(void *data, double f_hz, double temp_k, double complex *out)
{
    *out = *(const double complex *)data;
    return HDA_OK;
}

/* Adds one face's layers over the patch's elements: unit-modulus stiffness
 * into the ceramic's or the cover's term, mass with density.  Returns the
 * layer mass per metre through *kg_per_m. */
int pz_add_stack(hda_build *b, const hda_patch *pt, const pz_stack *s, int t_ceramic,
                     int t_cover, double *kg_per_m)
{
    const hda_model *m = pz_host->build_model(b);
    const unsigned fields = HDA_FIELD_BIT(HDA_F_W) | HDA_FIELD_BIT(HDA_F_UB);
    double K[36], M[36];
    *kg_per_m = 0;
    for (int k = 0; k < s->n; k++) {
        const pz_layer *ly = &s->layer[k];
        const int term = k == s->ceramic ? t_ceramic : t_cover;
        *kg_per_m += ly->rho * ly->b * ly->t;
        for (int e = pt->e0; e < pt->e1; e++) {
            pz_layer_matrices(ly, m->x[e + 1] - m->x[e], K, M);
            int rc = pz_host->build_add(b, term, e, fields, K);
            if (!rc)
                rc = pz_host->build_add(b, -1, e, fields, M);
            if (rc)
                return rc;
        }
    }
    return HDA_OK;
}

