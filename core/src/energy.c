/* Strain energy per element and layer from the element matrices each term
 * recorded at assembly. */
#include <stdlib.h>
#include <string.h>
#include "internal.h"

/* The DOFs of a record's matrix into *dofs (map is the room for an element
 * matrix's); returns their count. */
static int rec_dofs(const hda_model *m, const hda_term_rec *rec, int *map, const int **dofs)
{
    if (rec->dofs) {
        *dofs = rec->dofs;
        return rec->ndofs;
    }
    *dofs = map;
    return hda_model_element_dofs(m, rec->element, rec->fields, map);
}

/* Positions of a record's vector that a rigid transverse shift moves, other
 * than w1 (position 0), into pos; returns their count, 0 when the record may
 * not be shifted (rec->shift unset: the host found the matrix strained by
 * such a shift).  A transverse translation strains no layer of the others,
 * so removing w1 from their transverse DOFs changes no energy but avoids
 * cancelling large nodal displacements against each other: the round-off
 * then grows like eps N^2 instead of eps N^4 on fine meshes. */
static int shift_positions(const hda_term_rec *rec, int *pos)
{
    if (!rec->shift || !(rec->fields & HDA_FIELD_BIT(HDA_F_W)))
        return 0;
    int n = 0, k = 4;
    pos[n++] = 2;
    for (int f = 1; f < HDA_NFIELD; f++)
        if (rec->fields & HDA_FIELD_BIT(f)) {
            if (hda_field_kind_of(f) == HDA_FIELD_TRANSVERSE) {
                pos[n++] = k;
                pos[n++] = k + 1;
            }
            k += 2;
        }
    return n;
}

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
    int map[HDA_LOCAL_MAX];
    double a[HDA_LOCAL_MAX], b[HDA_LOCAL_MAX];
    for (int t = 0; t < m->nterm; t++) {
        const hda_term *tm = &m->term[t];
        double complex mod;
        int rc = tm->modulus(tm->data, f_hz, m->temperature, &mod);
        if (rc)
            return rc;
        for (int r = 0; r < tm->nrec; r++) {
            const hda_term_rec *rec = &tm->rec[r];
            const int *dofs;
            int n = rec_dofs(m, rec, map, &dofs), pos[HDA_LOCAL_MAX];
            for (int i = 0; i < n; i++) {
                a[i] = dofs[i] >= 0 ? u_re[dofs[i]] : 0.0;
                b[i] = (dofs[i] >= 0 && u_im) ? u_im[dofs[i]] : 0.0;
            }
            int npos = shift_positions(rec, pos);
            for (int k = 0; k < npos; k++) {
                a[pos[k]] -= a[0];
                b[pos[k]] -= b[0];
            }
            if (npos)
                a[0] = b[0] = 0.0;
            /* A real vector's b is 0, and a[i] a[j] + 0 is a[i] a[j] to the
             * bit: the form without it gives the same sum in half the work. */
            double s = 0.0;
            if (u_im)
                for (int i = 0; i < n; i++)
                    for (int j = 0; j < n; j++)
                        s += rec->local[i * n + j] * (a[i] * a[j] + b[i] * b[j]);
            else
                for (int i = 0; i < n; i++)
                    for (int j = 0; j < n; j++)
                        s += rec->local[i * n + j] * (a[i] * a[j]);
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
    int map[HDA_LOCAL_MAX];
    double complex a[HDA_LOCAL_MAX];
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
            const int *dofs;
            int n = rec_dofs(m, rec, map, &dofs), pos[HDA_LOCAL_MAX];
            for (int i = 0; i < n; i++)
                a[i] = dofs[i] >= 0 ? x[dofs[i]] : 0.0;
            int npos = shift_positions(rec, pos);
            for (int k = 0; k < npos; k++)
                a[pos[k]] -= a[0];
            if (npos)
                a[0] = 0.0;
            for (int i = 0; i < n; i++)
                for (int j = 0; j < n; j++)
                    s += rec->local[i * n + j] * a[i] * a[j];
        }
        total += mod * s;
    }
    *out = total;
    return HDA_OK;
}
