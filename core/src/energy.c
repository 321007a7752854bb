/* Strain energy per element and layer from the element matrices each term
 * recorded at assembly. */
#include <stdlib.h>
#include <string.h>
#include "internal.h"

/* Shared by the real and complex variants: u_re/u_im are the parts of the
 * vector (u_im NULL for a real one); 1/2 u^H A u = 1/2 (re^T A re + im^T A im)
 * for a real symmetric A. */
static int energy(const hda_model *m, double f_hz, const double *u_re, const double *u_im,
                  double *U, double *Ut)
{
    if (U)
        memset(U, 0, (size_t)m->ne * m->nlayer * sizeof *U);
    if (Ut)
        memset(Ut, 0, (size_t)m->nterm * sizeof *Ut);
    int map[4 + 2 * HDA_NFIELD];
    double a[4 + 2 * HDA_NFIELD], b[4 + 2 * HDA_NFIELD];
    for (int t = 0; t < m->nterm; t++) {
        const hda_term *tm = &m->term[t];
        double complex mod;
        int rc = tm->modulus(tm->data, f_hz, m->temperature, &mod);
        if (rc)
            return rc;
        for (int r = 0; r < tm->nrec; r++) {
            const hda_term_rec *rec = &tm->rec[r];
            int n = hda_model_element_dofs(m, rec->element, rec->fields, map);
            for (int i = 0; i < n; i++) {
                a[i] = map[i] >= 0 ? u_re[map[i]] : 0.0;
                b[i] = (map[i] >= 0 && u_im) ? u_im[map[i]] : 0.0;
            }
            /* A transverse translation strains no layer, so removing the
             * element's w1 changes no energy but avoids cancelling large
             * nodal displacements against each other: the round-off then
             * grows like eps N^2 instead of eps N^4 on fine meshes. */
            if (rec->fields & HDA_FIELD_BIT(HDA_F_W)) {
                a[2] -= a[0];
                a[0] = 0.0;
                b[2] -= b[0];
                b[0] = 0.0;
            }
            double s = 0.0;
            for (int i = 0; i < n; i++)
                for (int j = 0; j < n; j++)
                    s += rec->local[i * n + j] * (a[i] * a[j] + b[i] * b[j]);
            if (U)
                U[rec->element * m->nlayer + tm->layer] += 0.5 * creal(mod) * s;
            if (Ut)
                Ut[t] += 0.5 * creal(mod) * s;
        }
    }
    return HDA_OK;
}

int hda_energy_elements(const hda_model *m, double f_hz, const double *u, double *U)
{
    return energy(m, f_hz, u, NULL, U, NULL);
}

int hda_energy_terms(const hda_model *m, double f_hz, const double *u, double *Ut)
{
    return energy(m, f_hz, u, NULL, NULL, Ut);
}

int hda_energy_elements_complex(const hda_model *m, double f_hz, const double complex *u,
                                double *U)
{
    double *re = malloc(2 * (size_t)m->ndof * sizeof *re);
    if (!re)
        return hda_error(HDA_ENOMEM, "out of memory for energies");
    double *im = re + m->ndof;
    for (int i = 0; i < m->ndof; i++) {
        re[i] = creal(u[i]);
        im[i] = cimag(u[i]);
    }
    int rc = energy(m, f_hz, re, im, U, NULL);
    free(re);
    return rc;
}

int hda_stiffness_form(const hda_model *m, double f_hz, const double complex *x,
                       double complex *out)
{
    int map[4 + 2 * HDA_NFIELD];
    double complex a[4 + 2 * HDA_NFIELD];
    double complex total = 0;
    for (int t = 0; t < m->nterm; t++) {
        const hda_term *tm = &m->term[t];
        double complex mod;
        int rc = tm->modulus(tm->data, f_hz, m->temperature, &mod);
        if (rc)
            return rc;
        double complex s = 0;
        for (int r = 0; r < tm->nrec; r++) {
            const hda_term_rec *rec = &tm->rec[r];
            int n = hda_model_element_dofs(m, rec->element, rec->fields, map);
            for (int i = 0; i < n; i++)
                a[i] = map[i] >= 0 ? x[map[i]] : 0.0;
            if (rec->fields & HDA_FIELD_BIT(HDA_F_W)) { /* see energy() */
                a[2] -= a[0];
                a[0] = 0.0;
            }
            for (int i = 0; i < n; i++)
                for (int j = 0; j < n; j++)
                    s += rec->local[i * n + j] * a[i] * a[j];
        }
        total += mod * s;
    }
    *out = total;
    return HDA_OK;
}
