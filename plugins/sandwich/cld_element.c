/* The Mead-Markus constrained-layer element (THEORY §3, paper App. C): the
 * unit-modulus stiffness matrices of core and constraining layer and the mass
 * of both, integrated exactly by Gauss quadrature. */
#include <math.h>
#include <string.h>
#include "sandwich.h"

/*
 * Kinematics.  The base beam's mid-plane is z = 0; u_b and u_c are the
 * mid-plane axial displacements of base and constraining layer, and every
 * layer follows u(z) = u_layer - (z - z_layer) w' (Euler-Bernoulli faces).
 * On the top face the constraining layer's mid-plane sits at
 * z_c = d = h_v + (h_b + h_c)/2; the core's top and bottom then move by
 * u_c + (h_c/2) w' and u_b - (h_b/2) w', so its shear strain and mid-plane
 * displacement are
 *
 *     gamma = (u_c - u_b)/h_v + (d/h_v) w'                  (eq. 39)
 *     u_v   = (u_b + u_c)/2 + (h_c - h_b)/4 w'             (eq. 38)
 *
 * On the bottom face z_c = -d: the same steps give gamma with d -> -d (up to
 * an overall sign, which the quadratic energy does not see) and u_v with
 * (h_c - h_b)/4 -> -(h_c - h_b)/4.  So with s = +1 (top) or -1 (bottom):
 *
 *     N_gamma = (N_c - N_b)/h_v + s (d/h_v) N_w'
 *     N_v     = (N_b + N_c)/2 + s (h_c - h_b)/4 N_w'
 *
 * where N_w are the Hermite cubics and N_b, N_c the linear functions of
 * THEORY §1 placed in the 8-vector (w1 theta1 w2 theta2 ub1 ub2 uc1 uc2).
 *
 * Matrices (per unit modulus; A_v = b_c h_v, I_v = b_c h_v^3/12, likewise
 * A_c, I_c):
 *
 *     Sv = 3 I_v int N_w''^T N_w'' dx + A_v int N_gamma^T N_gamma dx   (eq. 36)
 *     Sc =   I_c int N_w''^T N_w'' dx + A_c int N_c'^T N_c' dx         (eq. 35)
 *     M  = rho_v A_v int (N_w^T N_w + N_v^T N_v) dx
 *        + rho_c A_c int (N_w^T N_w + N_c^T N_c) dx                    (eqs. 32, 33)
 *
 * The core's own bending uses E_v = 3 G* (an incompressible isotropic
 * polymer, nu = 1/2), so both parts of Sv scale with the one modulus G*(f, T)
 * and the core is a single term; the term is small (THEORY §3) but costs
 * nothing.  Core extension is neglected (Mead-Markus), and, as in the bare
 * element, rotary inertia is left out.
 *
 * In closed form, with l the element length, the blocks are
 *
 *     int N_w''^T N_w'' dx = 1/l^3 [12 6l -12 6l; 6l 4l^2 -6l 2l^2; ...]
 *     int N_w'^T N_w' dx   = 1/(30 l) [36 3l -36 3l; 3l 4l^2 -3l -l^2;
 *                                      -36 -3l 36 -3l; 3l -l^2 -3l 4l^2]
 *     int N_w'^T [1-xi, xi] dx = [-1/2 -1/2; l/12 -l/12; 1/2 1/2; -l/12 l/12]
 *     int [1-xi, xi]^T [1-xi, xi] dx = l/6 [2 1; 1 2]
 *
 * and N_gamma^T N_gamma is their combination with the factors above; the
 * unit test checks the quadrature below against these.  The integrands are
 * polynomials of degree <= 6 in xi (N_w^T N_w), so the 4-point Gauss rule,
 * exact to degree 7, integrates every one of them exactly.
 */

static const double gauss_xi[4] = {
    0.5 - 0.5 * 0.86113631159405257522, 0.5 - 0.5 * 0.33998104358485626480,
    0.5 + 0.5 * 0.33998104358485626480, 0.5 + 0.5 * 0.86113631159405257522};
static const double gauss_w[4] = {
    0.5 * 0.34785484513745386, 0.5 * 0.65214515486254613,
    0.5 * 0.65214515486254613, 0.5 * 0.34785484513745386};

/* Adds c * a a^T to the 8x8 matrix A. */
static void add_outer(double *A, double c, const double *a)
{
    for (int i = 0; i < CLD_NLOCAL; i++) {
        if (a[i] == 0.0)
            continue;
        for (int j = 0; j < CLD_NLOCAL; j++)
            A[i * CLD_NLOCAL + j] += c * a[i] * a[j];
    }
}

void cld_element(const cld_section *s, double l, double *Sv, double *Sc, double *M)
{
    const size_t bytes = CLD_NLOCAL * CLD_NLOCAL * sizeof(double);
    if (Sv)
        memset(Sv, 0, bytes);
    if (Sc)
        memset(Sc, 0, bytes);
    if (M)
        memset(M, 0, bytes);
    const double sg = s->face < 0 ? -1.0 : 1.0;
    const double d = s->hv + 0.5 * (s->hb + s->hc);
    const double Av = s->bc * s->hv, Iv = s->bc * s->hv * s->hv * s->hv / 12.0;
    const double Ac = s->bc * s->hc, Ic = s->bc * s->hc * s->hc * s->hc / 12.0;
    const double uv_w = sg * 0.25 * (s->hc - s->hb);

    for (int g = 0; g < 4; g++) {
        const double x = gauss_xi[g], wt = gauss_w[g] * l; /* dx = l dxi */
        /* Hermite cubics and their x-derivatives. */
        const double Nw[4] = {1 - 3 * x * x + 2 * x * x * x, l * (x - 2 * x * x + x * x * x),
                              3 * x * x - 2 * x * x * x, l * (x * x * x - x * x)};
        const double dNw[4] = {(-6 * x + 6 * x * x) / l, 1 - 4 * x + 3 * x * x,
                               (6 * x - 6 * x * x) / l, 3 * x * x - 2 * x};
        const double d2Nw[4] = {(-6 + 12 * x) / (l * l), (-4 + 6 * x) / l,
                                (6 - 12 * x) / (l * l), (6 * x - 2) / l};
        const double lin[2] = {1 - x, x}, dlin[2] = {-1 / l, 1 / l};

        double curv[CLD_NLOCAL] = {0}, gam[CLD_NLOCAL] = {0}, dc[CLD_NLOCAL] = {0};
        double wv[CLD_NLOCAL] = {0}, uv[CLD_NLOCAL] = {0}, uc[CLD_NLOCAL] = {0};
        for (int k = 0; k < 4; k++) {
            curv[k] = d2Nw[k];
            gam[k] = sg * d / s->hv * dNw[k];
            wv[k] = Nw[k];
            uv[k] = uv_w * dNw[k];
        }
        for (int k = 0; k < 2; k++) {
            gam[4 + k] = -lin[k] / s->hv;
            gam[6 + k] = lin[k] / s->hv;
            dc[6 + k] = dlin[k];
            uv[4 + k] = 0.5 * lin[k];
            uv[6 + k] = 0.5 * lin[k];
            uc[6 + k] = lin[k];
        }
        if (Sv) {
            add_outer(Sv, wt * 3.0 * Iv, curv);
            add_outer(Sv, wt * Av, gam);
        }
        if (Sc) {
            add_outer(Sc, wt * Ic, curv);
            add_outer(Sc, wt * Ac, dc);
        }
        if (M) {
            const double mv = s->rho_v * Av, mc = s->rho_c * Ac;
            add_outer(M, wt * (mv + mc), wv);
            add_outer(M, wt * mv, uv);
            add_outer(M, wt * mc, uc);
        }
    }
}

double cld_section_mass_per_length(const cld_section *s)
{
    return s->bc * (s->rho_v * s->hv + s->rho_c * s->hc);
}
