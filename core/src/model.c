/* The beam model: mesh with patch ends on nodes, node-by-node DOF map, banded
 * assembly of the bare Euler-Bernoulli element and of what plugins add. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif
#include "internal.h"

struct hda_build {
    hda_model *m;
    int patch;
};

/* Order of the slots within a node: w, theta, the first reserved field (a
 * constraining layer's u_c), u_b (paper eq. 10), then the other fields. */
static const int slot_order[HDA_NSLOT] = {
    HDA_SLOT_W, HDA_SLOT_THETA, HDA_SLOT(2),  HDA_SLOT(HDA_F_UB), HDA_SLOT(3),  HDA_SLOT(4),
    HDA_SLOT(5), HDA_SLOT(6),   HDA_SLOT(7),  HDA_SLOT(8),        HDA_SLOT(9),  HDA_SLOT(10),
    HDA_SLOT(11), HDA_SLOT(12), HDA_SLOT(13), HDA_SLOT(14),       HDA_SLOT(15)};

int hda_local_size(unsigned fields)
{
    int n = (fields & HDA_FIELD_BIT(HDA_F_W)) ? 4 : 0;
    for (int f = 1; f < HDA_NFIELD; f++)
        if (fields & HDA_FIELD_BIT(f))
            n += 2;
    return n;
}

unsigned hda_bc_fixed_slots(hda_bc bc, hda_clamp_holds holds)
{
    const unsigned w = 1u << HDA_SLOT_W, t = 1u << HDA_SLOT_THETA;
    const unsigned ub = 1u << HDA_SLOT(HDA_F_UB);
    switch (bc) {
    /* A mask may name slots the end node lacks: numbering skips them, so
     * "all" needs no knowledge of which layers reach the end. */
    case HDA_BC_CLAMPED: return holds == HDA_CLAMP_ALL ? HDA_SLOTS_ALL : w | t | ub;
    case HDA_BC_PINNED: return w | ub;
    case HDA_BC_ROLLER: return w;
    case HDA_BC_SLIDING: return t;
    case HDA_BC_FREE: default: return 0;
    }
}

int hda_model_new(const hda_beam *beam, double temp_k, hda_model **out)
{
    *out = NULL;
    if (!(beam->length > 0 && beam->width > 0 && beam->thickness > 0 && beam->youngs_modulus > 0 &&
          beam->density > 0 && beam->loss_factor >= 0))
        return hda_error(HDA_EINPUT, "beam dimensions, modulus and density must be positive");
    hda_model *m = calloc(1, sizeof *m);
    if (!m)
        return hda_error(HDA_ENOMEM, "out of memory creating the model");
    m->beam = *beam;
    m->temperature = temp_k;
    m->fixed[0] = hda_bc_fixed_slots(beam->bc[0], beam->clamp_holds);
    m->fixed[1] = hda_bc_fixed_slots(beam->bc[1], beam->clamp_holds);
    *out = m;
    return HDA_OK;
}

void hda_model_free(hda_model *m)
{
    if (!m)
        return;
    for (int p = 0; p < m->npatch; p++) {
        hda_patch *pt = &m->patch[p];
        if (pt->method && pt->method->patch_free && pt->state && !pt->borrowed)
            pt->method->patch_free(pt->method_state, pt->state);
        free(pt->own_kind);
    }
    for (int t = 0; t < m->nterm; t++) {
        free(m->term[t].S.ab);
        for (int r = 0; r < m->term[t].nrec; r++) {
            free(m->term[t].rec[r].local);
            free(m->term[t].rec[r].dofs);
        }
        free(m->term[t].rec);
    }
    for (int l = 0; l < m->nloop; l++) {
        free(m->loop[l].B);
        free(m->loop[l].C);
    }
    free(m->loop);
    free(m->term);
    free(m->layer);
    free(m->patch);
    free(m->M.ab);
    free(m->x);
    free(m->elem_fields);
    free(m->dof);
    free(m);
}

int hda_model_add_patch(hda_model *m, const struct hda_method *method, void *method_state,
                        void *patch_state, const double span[2], unsigned fields)
{
    /* span[0] == span[1]: a point patch, for a device attached at one x. */
    if (!(span[0] >= 0 && span[1] <= 1 && span[0] <= span[1]))
        return hda_error(HDA_EINPUT, "patch span [%g, %g] must be increasing inside [0, 1]",
                         span[0], span[1]);
    for (int f = 0; f < HDA_NFIELD; f++)
        if ((fields & HDA_FIELD_BIT(f)) && !hda_field_reserved(f))
            return hda_error(HDA_EPLUGIN, "%s: a patch uses node field %d, which no plugin "
                             "reserved (host->field_reserve)",
                             method && method->name ? method->name : "a method", f);
    hda_patch *p = realloc(m->patch, (size_t)(m->npatch + 1) * sizeof *p);
    if (!p)
        return hda_error(HDA_ENOMEM, "out of memory adding a patch");
    m->patch = p;
    hda_patch *pt = &p[m->npatch++];
    memset(pt, 0, sizeof *pt);
    pt->method = method;
    pt->method_state = method_state;
    pt->state = patch_state;
    pt->span[0] = span[0];
    pt->span[1] = span[1];
    pt->fields = fields | HDA_FIELD_BIT(HDA_F_W) | HDA_FIELD_BIT(HDA_F_UB);
    pt->own0 = pt->node = -1;
    return HDA_OK;
}

int hda_model_patch_own_dofs(hda_model *m, int nown, const hda_field_kind *kinds)
{
    if (m->npatch < 1 || nown < 0 || (nown > 0 && !kinds))
        return hda_error(HDA_EINPUT, "own DOFs need a patch, a count >= 0 and their kinds");
    hda_patch *pt = &m->patch[m->npatch - 1];
    for (int i = 0; i < nown; i++)
        if (kinds[i] != HDA_FIELD_TRANSVERSE && kinds[i] != HDA_FIELD_AXIAL &&
            kinds[i] != HDA_FIELD_INTERNAL)
            return hda_error(HDA_EPLUGIN, "%s: own DOF %d has an unknown kind %d",
                             pt->method && pt->method->name ? pt->method->name : "a method", i,
                             (int)kinds[i]);
    hda_field_kind *k = nown ? malloc((size_t)nown * sizeof *k) : NULL;
    if (nown && !k)
        return hda_error(HDA_ENOMEM, "out of memory for own DOFs");
    if (nown)
        memcpy(k, kinds, (size_t)nown * sizeof *k);
    free(pt->own_kind);
    pt->own_kind = k;
    pt->nown = nown;
    return HDA_OK;
}

int hda_model_patch_dofs_of_method(hda_model *m)
{
    if (m->npatch < 1)
        return hda_error(HDA_EINPUT, "own DOFs need a patch");
    const hda_patch *pt = &m->patch[m->npatch - 1];
    if (!pt->method || !pt->method->patch_dofs)
        return HDA_OK;
    int n = 0;
    const hda_field_kind *kinds = NULL;
    int rc = pt->method->patch_dofs(pt->method_state, pt->state, &n, &kinds);
    if (rc)
        return rc;
    if (n < 0 || n > HDA_LOCAL_MAX)
        return hda_error(HDA_EPLUGIN, "%s: a patch asks for %d DOFs of its own (0 to %d)",
                         pt->method->name, n, HDA_LOCAL_MAX);
    return hda_model_patch_own_dofs(m, n, kinds);
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Numbers the DOFs node by node, skipping fixed slots at the ends, and finds
 * the half-bandwidth. */
static int number_dofs(hda_model *m)
{
    const int nn = m->ne + 1;
    unsigned *node_fields = calloc((size_t)nn, sizeof *node_fields);
    int *dof = malloc((size_t)nn * HDA_NSLOT * sizeof *dof);
    if (!node_fields || !dof) {
        free(node_fields);
        free(dof);
        return hda_error(HDA_ENOMEM, "out of memory numbering DOFs");
    }
    for (int e = 0; e < m->ne; e++) {
        node_fields[e] |= m->elem_fields[e];
        node_fields[e + 1] |= m->elem_fields[e];
    }
    int next = 0;
    for (int i = 0; i < nn; i++) {
        unsigned fixed = (i == 0 ? m->fixed[0] : 0) | (i == m->ne ? m->fixed[1] : 0);
        for (int k = 0; k < HDA_NSLOT; k++) {
            int s = slot_order[k];
            int field = s <= HDA_SLOT_THETA ? HDA_F_W : s - 1;
            int present = (node_fields[i] & HDA_FIELD_BIT(field)) != 0;
            dof[i * HDA_NSLOT + s] = (present && !(fixed & (1u << s))) ? next++ : -1;
        }
        /* A patch's own DOFs come right after its node's, so that what ties
         * them to the node stays inside the band. */
        for (int p = 0; p < m->npatch; p++)
            if (m->patch[p].nown > 0 && m->patch[p].node == i) {
                m->patch[p].own0 = next;
                next += m->patch[p].nown;
            }
    }
    free(node_fields);
    /* The band holds every element's DOFs and the own DOFs of its two nodes. */
    int kd = 0;
    for (int e = 0; e < m->ne; e++) {
        int lo = next, hi = -1;
        for (int s = 0; s < 2 * HDA_NSLOT; s++) {
            int d = dof[e * HDA_NSLOT + s];
            if (d >= 0) {
                lo = d < lo ? d : lo;
                hi = d > hi ? d : hi;
            }
        }
        for (int p = 0; p < m->npatch; p++) {
            const hda_patch *pt = &m->patch[p];
            if (pt->nown > 0 && (pt->node == e || pt->node == e + 1)) {
                lo = pt->own0 < lo ? pt->own0 : lo;
                hi = pt->own0 + pt->nown - 1 > hi ? pt->own0 + pt->nown - 1 : hi;
            }
        }
        if (hi - lo > kd)
            kd = hi - lo;
    }
    free(m->dof);
    m->dof = dof;
    m->ndof = next;
    m->kd = kd;
    if (next == 0)
        return hda_error(HDA_EINPUT, "the boundary conditions leave no degree of freedom");
    return HDA_OK;
}

int hda_model_mesh(hda_model *m, int min_elements)
{
    const double L = m->beam.length;
    if (min_elements < 1)
        return hda_error(HDA_EINPUT, "the mesh needs at least one element");
    /* Break points: the ends and every patch end, merged when closer than a
     * tiny fraction of the length. */
    double *bp = malloc((size_t)(2 + 2 * m->npatch) * sizeof *bp);
    if (!bp)
        return hda_error(HDA_ENOMEM, "out of memory meshing");
    int nb = 0;
    bp[nb++] = 0.0;
    bp[nb++] = 1.0;
    for (int p = 0; p < m->npatch; p++) {
        bp[nb++] = m->patch[p].span[0];
        bp[nb++] = m->patch[p].span[1];
    }
    qsort(bp, (size_t)nb, sizeof *bp, cmp_double);
    int nu = 0;
    for (int i = 0; i < nb; i++)
        if (nu == 0 || bp[i] - bp[nu - 1] > 1e-9)
            bp[nu++] = bp[i];
    bp[nu - 1] = 1.0;
    int nseg = nu - 1;
    /* nseg >= 1: 0 and 1 are always break points */
    int *count = malloc((size_t)(nseg > 0 ? nseg : 1) * sizeof *count);
    if (!count) {
        free(bp);
        return hda_error(HDA_ENOMEM, "out of memory meshing");
    }
    int ne = 0;
    for (int s = 0; s < nseg; s++) {
        int c = (int)ceil(min_elements * (bp[s + 1] - bp[s]) - 1e-9);
        count[s] = c < 1 ? 1 : c;
        ne += count[s];
    }
    free(m->x);
    free(m->elem_fields);
    m->x = malloc((size_t)(ne + 1) * sizeof *m->x);
    m->elem_fields = malloc((size_t)ne * sizeof *m->elem_fields);
    if (!m->x || !m->elem_fields) {
        free(bp);
        free(count);
        return hda_error(HDA_ENOMEM, "out of memory meshing");
    }
    int e = 0;
    m->x[0] = 0.0;
    for (int s = 0; s < nseg; s++) {
        for (int k = 0; k < count[s]; k++)
            m->x[e + k + 1] = L * (bp[s] + (bp[s + 1] - bp[s]) * (k + 1) / count[s]);
        e += count[s];
    }
    m->x[ne] = L;
    m->ne = ne;
    free(bp);
    free(count);
    for (int i = 0; i < ne; i++)
        m->elem_fields[i] = HDA_FIELD_BIT(HDA_F_W) | HDA_FIELD_BIT(HDA_F_UB);
    for (int p = 0; p < m->npatch; p++) {
        hda_patch *pt = &m->patch[p];
        pt->node = pt->nown > 0 ? hda_model_node_at(m, pt->span[0] * L) : -1;
        if (pt->span[1] - pt->span[0] <= 1e-9) { /* a point patch covers no element */
            pt->e0 = pt->e1 = hda_model_element_at(m, pt->span[0] * L, NULL);
            continue;
        }
        pt->e0 = hda_model_element_at(m, pt->span[0] * L + 1e-12 * L, NULL);
        pt->e1 = hda_model_element_at(m, pt->span[1] * L - 1e-12 * L, NULL) + 1;
        for (int i = pt->e0; i < pt->e1; i++)
            m->elem_fields[i] |= pt->fields;
    }
    if (ne > 1000)
        hda_warn("%d elements: beyond about 1000 the round-off of solves with the assembled "
                 "fourth-order stiffness (about eps*N^4 relative) exceeds the discretisation "
                 "error; frequencies stay accurate (they are refined element by element), "
                 "responses do not: a coarser mesh is more accurate", ne);
    return number_dofs(m);
}

int hda_model_fix(hda_model *m, int end, unsigned slots)
{
    if (end < 0 || end > 1)
        return hda_error(HDA_EINPUT, "end must be 0 or 1");
    m->fixed[end] = slots;
    return m->x ? number_dofs(m) : HDA_OK;
}

int hda_model_element_at(const hda_model *m, double x, double *xi)
{
    int lo = 0, hi = m->ne - 1;
    while (lo < hi) {
        int mid = (lo + hi + 1) / 2;
        if (m->x[mid] <= x)
            lo = mid;
        else
            hi = mid - 1;
    }
    if (xi) {
        double t = (x - m->x[lo]) / (m->x[lo + 1] - m->x[lo]);
        *xi = t < 0 ? 0 : t > 1 ? 1 : t;
    }
    return lo;
}

int hda_model_node_at(const hda_model *m, double x)
{
    int e = hda_model_element_at(m, x, NULL);
    return fabs(m->x[e + 1] - x) < fabs(x - m->x[e]) ? e + 1 : e;
}

int hda_model_node_dof(const hda_model *m, int i, int s)
{
    if (!m->dof || i < 0 || i > m->ne || s < 0 || s >= HDA_NSLOT)
        return -1;
    return m->dof[i * HDA_NSLOT + s];
}

/* Global DOF indices of element e's local vector for a field mask. */
int hda_model_element_dofs(const hda_model *m, int e, unsigned fields, int *map)
{
    int n = 0;
    const int *a = &m->dof[e * HDA_NSLOT], *b = &m->dof[(e + 1) * HDA_NSLOT];
    if (fields & HDA_FIELD_BIT(HDA_F_W)) {
        map[n++] = a[HDA_SLOT_W];
        map[n++] = a[HDA_SLOT_THETA];
        map[n++] = b[HDA_SLOT_W];
        map[n++] = b[HDA_SLOT_THETA];
    }
    for (int f = 1; f < HDA_NFIELD; f++)
        if (fields & HDA_FIELD_BIT(f)) {
            map[n++] = a[HDA_SLOT(f)];
            map[n++] = b[HDA_SLOT(f)];
        }
    return n;
}

static void band_scatter(hda_band *A, const int *map, int n, const double *local)
{
    const int ld = A->kd + 1;
    for (int i = 0; i < n; i++) {
        int gi = map[i];
        if (gi < 0)
            continue;
        for (int j = 0; j < n; j++) {
            int gj = map[j];
            if (gj < gi)
                continue;
            A->ab[A->kd + gi - gj + (size_t)gj * ld] += local[i * n + j];
        }
    }
}

static int band_alloc(hda_band *A, int n, int kd)
{
    A->n = n;
    A->kd = kd;
    A->ab = calloc((size_t)(kd + 1) * (size_t)n, sizeof *A->ab);
    return A->ab ? HDA_OK : hda_error(HDA_ENOMEM, "out of memory for a %d x %d band matrix", n, kd);
}

void hda_band_symv(const hda_band *A, const double *x, double *y)
{
    const int n = A->n, kd = A->kd, ld = kd + 1;
    for (int i = 0; i < n; i++)
        y[i] = 0.0;
    for (int j = 0; j < n; j++) {
        const double *col = &A->ab[(size_t)j * ld + kd - j];
        int i0 = j - kd > 0 ? j - kd : 0;
        double s = 0.0;
        for (int i = i0; i < j; i++) {
            s += col[i] * x[i];
            y[i] += col[i] * x[j];
        }
        y[j] += s + col[j] * x[j];
    }
}

/* ---- Assembly services (also handed to plugins) ------------------------ */

const hda_model *hda_build_model(const hda_build *b) { return b->m; }

int hda_build_layer(hda_build *b, const char *name, int damping, int *layer)
{
    hda_model *m = b->m;
    *layer = -1;
    if (!name || !*name)
        return hda_error(HDA_EPLUGIN, "a layer needs a name");
    hda_layer *l = realloc(m->layer, (size_t)(m->nlayer + 1) * sizeof *l);
    if (!l)
        return hda_error(HDA_ENOMEM, "out of memory adding a layer");
    m->layer = l;
    hda_layer *ly = &l[m->nlayer];
    memset(ly, 0, sizeof *ly);
    snprintf(ly->name, sizeof ly->name, "%s", name);
    ly->patch = b->patch;
    ly->damping = damping;
    *layer = m->nlayer++;
    return HDA_OK;
}

int hda_build_term(hda_build *b, int layer, hda_modulus_fn modulus, void *data, int *term)
{
    hda_model *m = b->m;
    *term = -1;
    if (layer < 0 || layer >= m->nlayer || !modulus)
        return hda_error(HDA_EPLUGIN, "a stiffness term needs an existing layer and a modulus");
    hda_term *t = realloc(m->term, (size_t)(m->nterm + 1) * sizeof *t);
    if (!t)
        return hda_error(HDA_ENOMEM, "out of memory adding a stiffness term");
    m->term = t;
    hda_term *tm = &t[m->nterm];
    memset(tm, 0, sizeof *tm);
    tm->layer = layer;
    tm->modulus = modulus;
    tm->data = data;
    if (band_alloc(&tm->S, m->ndof, m->kd))
        return HDA_ENOMEM;
    *term = m->nterm++;
    return HDA_OK;
}

/* Whether an element matrix strains nothing under a rigid transverse shift
 * (every transverse DOF of the element moved by one): its rows summed over
 * those DOFs vanish to round-off.  Only such a matrix lets the energies take
 * w1 out first (energy.c). */
static int shift_free(const double *local, int n, const int *transverse)
{
    double big = 0.0, worst = 0.0;
    for (int i = 0; i < n * n; i++)
        big = fmax(big, fabs(local[i]));
    for (int i = 0; i < n; i++) {
        double r = 0.0;
        for (int j = 0; j < n; j++)
            r += transverse[j] ? local[i * n + j] : 0.0;
        worst = fmax(worst, fabs(r));
    }
    return worst <= 1e-9 * big;
}

/* Adds local (n x n over map) to the mass or term's band and keeps a copy for
 * the energies; dofs is the record's own copy of an explicit map, or NULL. */
static int add_matrix(hda_build *b, int term, int element, unsigned fields, const int *map,
                      int n, int *dofs, const double *local, int shift)
{
    hda_model *m = b->m;
    if (term < 0) {
        band_scatter(&m->M, map, n, local);
        free(dofs);
        return HDA_OK;
    }
    hda_term *t = &m->term[term];
    if (t->nrec == t->caprec) {
        int cap = t->caprec ? 2 * t->caprec : 64;
        hda_term_rec *r = realloc(t->rec, (size_t)cap * sizeof *r);
        if (!r) {
            free(dofs);
            return hda_error(HDA_ENOMEM, "out of memory recording element matrices");
        }
        t->rec = r;
        t->caprec = cap;
    }
    double *copy = malloc((size_t)n * n * sizeof *copy);
    if (!copy) {
        free(dofs);
        return hda_error(HDA_ENOMEM, "out of memory recording element matrices");
    }
    memcpy(copy, local, (size_t)n * n * sizeof *copy);
    band_scatter(&t->S, map, n, local);
    t->rec[t->nrec++] = (hda_term_rec){element, fields, copy, dofs ? n : 0, dofs, shift};
    return HDA_OK;
}

/* Whether every value of local is finite. */
static int all_finite(const double *local, int n)
{
    for (int i = 0; i < n * n; i++)
        if (!isfinite(local[i]))
            return 0;
    return 1;
}

int hda_build_add(hda_build *b, int term, int element, unsigned fields, const double *local)
{
    hda_model *m = b->m;
    if (element < 0 || element >= m->ne || term < -1 || term >= m->nterm || !local)
        return hda_error(HDA_EPLUGIN, "element %d or term %d out of range", element, term);
    if ((fields & ~m->elem_fields[element]) != 0)
        return hda_error(HDA_EPLUGIN, "element %d does not carry the fields a matrix asks for",
                         element);
    int map[HDA_LOCAL_MAX], transverse[HDA_LOCAL_MAX] = {0};
    int n = hda_model_element_dofs(m, element, fields, map);
    if (!all_finite(local, n))
        return hda_error(HDA_EPLUGIN, "a matrix of element %d holds a value that is not finite",
                         element);
    int k = 0;
    if (fields & HDA_FIELD_BIT(HDA_F_W)) {
        transverse[0] = transverse[2] = 1;
        k = 4;
    }
    for (int f = 1; f < HDA_NFIELD; f++)
        if (fields & HDA_FIELD_BIT(f)) {
            transverse[k] = transverse[k + 1] = hda_field_kind_of(f) == HDA_FIELD_TRANSVERSE;
            k += 2;
        }
    return add_matrix(b, term, element, fields, map, n, NULL, local,
                      term >= 0 && shift_free(local, n, transverse));
}

int hda_build_add_dofs(hda_build *b, int term, int n, const int *dofs, const double *local)
{
    hda_model *m = b->m;
    if (term < -1 || term >= m->nterm || n < 1 || n > HDA_LOCAL_MAX || !dofs || !local)
        return hda_error(HDA_EPLUGIN, "a matrix on explicit DOFs needs a term (or -1 for the "
                         "mass), 1 to %d DOFs and the matrix", HDA_LOCAL_MAX);
    int lo = m->ndof, hi = -1;
    for (int i = 0; i < n; i++) {
        if (dofs[i] < -1 || dofs[i] >= m->ndof)
            return hda_error(HDA_EPLUGIN, "DOF %d is not in the model (0 to %d, or -1)",
                             dofs[i], m->ndof - 1);
        if (dofs[i] >= 0) {
            lo = dofs[i] < lo ? dofs[i] : lo;
            hi = dofs[i] > hi ? dofs[i] : hi;
        }
    }
    if (hi - lo > m->kd)
        return hda_error(HDA_EPLUGIN, "a matrix couples DOFs %d and %d, farther apart than the "
                         "band's %d: couple own DOFs to their node's DOFs", lo, hi, m->kd);
    if (!all_finite(local, n))
        return hda_error(HDA_EPLUGIN, "a matrix on explicit DOFs holds a value that is not "
                         "finite");
    int *copy = malloc((size_t)n * sizeof *copy);
    if (!copy)
        return hda_error(HDA_ENOMEM, "out of memory recording a matrix");
    memcpy(copy, dofs, (size_t)n * sizeof *copy);
    /* Its energy counts towards the element of the patch's node (the one to
     * its right; the last element at the beam's end). */
    int element = 0;
    if (b->patch >= 0 && m->patch[b->patch].node >= 0)
        element = m->patch[b->patch].node < m->ne ? m->patch[b->patch].node : m->ne - 1;
    else if (hi >= 0)
        for (int e = 0; e < m->ne; e++)
            if (m->dof[e * HDA_NSLOT] <= hi)
                element = e;
    return add_matrix(b, term, element, 0, copy, n, copy, local, 0);
}

int hda_build_own_dof(const hda_build *b, int i, int *dof)
{
    const hda_model *m = b->m;
    *dof = -1;
    if (b->patch < 0 || i < 0 || i >= m->patch[b->patch].nown)
        return hda_error(HDA_EPLUGIN, "own DOF %d: the patch has %d", i,
                         b->patch < 0 ? 0 : m->patch[b->patch].nown);
    *dof = m->patch[b->patch].own0 + i;
    return HDA_OK;
}

int hda_build_node(const hda_build *b, int *node)
{
    const hda_model *m = b->m;
    *node = -1;
    if (b->patch < 0)
        return hda_error(HDA_EPLUGIN, "only a patch has a node");
    const hda_patch *pt = &m->patch[b->patch];
    *node = pt->node >= 0 ? pt->node : hda_model_node_at(m, pt->span[0] * m->beam.length);
    return HDA_OK;
}

int hda_build_loop(hda_build *b, const double *B, const double *C, hda_gain_fn gain, void *data)
{
    return hda_model_add_loop(b->m, b->patch, B, C, gain, data);
}

int hda_model_add_loop(hda_model *m, int patch, const double *B, const double *C,
                       hda_gain_fn gain, void *data)
{
    if (!gain || !B || !C)
        return hda_error(HDA_EINPUT, "a loop needs B, C and a gain");
    hda_loop *l = realloc(m->loop, (size_t)(m->nloop + 1) * sizeof *l);
    if (!l)
        return hda_error(HDA_ENOMEM, "out of memory adding a loop");
    m->loop = l;
    hda_loop *lp = &l[m->nloop];
    lp->patch = patch;
    lp->gain = gain;
    lp->data = data;
    lp->B = malloc((size_t)m->ndof * sizeof *lp->B);
    lp->C = malloc((size_t)m->ndof * sizeof *lp->C);
    if (!lp->B || !lp->C) {
        free(lp->B);
        free(lp->C);
        return hda_error(HDA_ENOMEM, "out of memory adding a loop");
    }
    memcpy(lp->B, B, (size_t)m->ndof * sizeof *B);
    memcpy(lp->C, C, (size_t)m->ndof * sizeof *C);
    m->nloop++;
    return HDA_OK;
}

int hda_build_mass(hda_build *b, double kg)
{
    if (!(isfinite(kg) && kg >= 0))
        return hda_error(HDA_EPLUGIN, "a patch's mass must be finite and >= 0, got %g kg", kg);
    if (b->patch >= 0)
        b->m->patch[b->patch].mass += kg;
    return HDA_OK;
}

void hda_malloc_retain(void)
{
#ifdef __GLIBC__
    /* Blocks up to 64 MB come from the heap, and up to 256 MB of free heap
     * stay with the process: more than any model of 1000 elements needs. */
    mallopt(M_MMAP_THRESHOLD, 64 << 20);
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
}

/* ---- The bare Euler-Bernoulli element (THEORY §2) ----------------------- */

static int beam_modulus(void *data, double f_hz, double temp_k, double complex *out)
{
    const hda_beam *bm = data;
    *out = bm->youngs_modulus * (1.0 + I * bm->loss_factor);
    return HDA_OK;
}

/* Unit-modulus stiffness (E = 1) and mass of a bare element on (w, theta, u_b):
 * local order w1 theta1 w2 theta2 ub1 ub2. */
static void bare_element(const hda_beam *bm, double l, double *K, double *M)
{
    const double A = bm->width * bm->thickness, Iz = bm->width * pow(bm->thickness, 3) / 12.0;
    const double kb = Iz / (l * l * l), ka = A / l;
    const double kh[4][4] = {{12, 6 * l, -12, 6 * l},
                             {6 * l, 4 * l * l, -6 * l, 2 * l * l},
                             {-12, -6 * l, 12, -6 * l},
                             {6 * l, 2 * l * l, -6 * l, 4 * l * l}};
    const double mh[4][4] = {{156, 22 * l, 54, -13 * l},
                             {22 * l, 4 * l * l, 13 * l, -3 * l * l},
                             {54, 13 * l, 156, -22 * l},
                             {-13 * l, -3 * l * l, -22 * l, 4 * l * l}};
    const double mw = bm->density * A * l / 420.0, mu = bm->density * A * l / 6.0;
    memset(K, 0, 36 * sizeof *K);
    memset(M, 0, 36 * sizeof *M);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            K[i * 6 + j] = kb * kh[i][j];
            M[i * 6 + j] = mw * mh[i][j];
        }
    K[4 * 6 + 4] = K[5 * 6 + 5] = ka;
    K[4 * 6 + 5] = K[5 * 6 + 4] = -ka;
    M[4 * 6 + 4] = M[5 * 6 + 5] = 2 * mu;
    M[4 * 6 + 5] = M[5 * 6 + 4] = mu;
}

int hda_model_assemble(hda_model *m)
{
    if (!m->x)
        return hda_error(HDA_EINPUT, "the model must be meshed before assembly");
    if (m->M.ab || m->nterm)
        return hda_error(HDA_EINPUT, "the model is already assembled");
    if (band_alloc(&m->M, m->ndof, m->kd))
        return HDA_ENOMEM;
    hda_build b = {m, -1};
    int layer, term, rc = hda_build_layer(&b, "base", 0, &layer);
    if (rc || (rc = hda_build_term(&b, layer, beam_modulus, &m->beam, &term)))
        return rc;
    const unsigned bare = HDA_FIELD_BIT(HDA_F_W) | HDA_FIELD_BIT(HDA_F_UB);
    double K[36], M[36];
    for (int e = 0; e < m->ne; e++) {
        bare_element(&m->beam, m->x[e + 1] - m->x[e], K, M);
        rc = hda_build_add(&b, term, e, bare, K);
        if (!rc)
            rc = hda_build_add(&b, -1, e, bare, M);
        if (rc)
            return rc;
    }
    m->beam_mass = m->beam.density * m->beam.length * m->beam.width * m->beam.thickness;
    for (int p = 0; p < m->npatch; p++) {
        hda_patch *pt = &m->patch[p];
        b.patch = p;
        pt->mass = 0.0;
        if (pt->method && pt->method->patch_assemble) {
            rc = pt->method->patch_assemble(pt->method_state, pt, &b);
            if (rc)
                return rc;
        }
    }
    return HDA_OK;
}

/* ---- Assembled stiffness and point vectors ------------------------------ */

int hda_model_stiffness_real(const hda_model *m, double f_hz, hda_band *out)
{
    const size_t len = (size_t)(m->kd + 1) * m->ndof;
    out->n = m->ndof;
    out->kd = m->kd;
    memset(out->ab, 0, len * sizeof *out->ab);
    for (int t = 0; t < m->nterm; t++) {
        double complex mod;
        int rc = m->term[t].modulus(m->term[t].data, f_hz, m->temperature, &mod);
        if (rc)
            return rc;
        const double c = creal(mod);
        const double *S = m->term[t].S.ab;
        for (size_t k = 0; k < len; k++)
            out->ab[k] += c * S[k];
    }
    return HDA_OK;
}

int hda_model_stiffness_complex(const hda_model *m, double f_hz, double complex *ab)
{
    const size_t len = (size_t)(m->kd + 1) * m->ndof;
    memset(ab, 0, len * sizeof *ab);
    for (int t = 0; t < m->nterm; t++) {
        double complex mod;
        int rc = m->term[t].modulus(m->term[t].data, f_hz, m->temperature, &mod);
        if (rc)
            return rc;
        const double *S = m->term[t].S.ab;
        for (size_t k = 0; k < len; k++)
            ab[k] += mod * S[k];
    }
    return HDA_OK;
}

void hda_term_constant(const hda_model *m, int t, int *constant, double complex *mod)
{
    const hda_term *tm = &m->term[t];
    double complex a, b, c;
    int rc = tm->modulus(tm->data, 1.0, m->temperature, &a);
    if (!rc)
        rc = tm->modulus(tm->data, 137.0, m->temperature, &b);
    if (!rc)
        rc = tm->modulus(tm->data, 1.0e4, m->temperature, &c);
    if (rc)
        hda_error_clear();
    *constant = !rc && a == b && a == c;
    *mod = rc ? 0 : a;
}

/* Hermite shape functions of w at xi on an element of length l. */
static void hermite(double xi, double l, double N[4])
{
    N[0] = 1 - 3 * xi * xi + 2 * xi * xi * xi;
    N[1] = l * (xi - 2 * xi * xi + xi * xi * xi);
    N[2] = 3 * xi * xi - 2 * xi * xi * xi;
    N[3] = l * (xi * xi * xi - xi * xi);
}

void hda_model_point_force(const hda_model *m, double x, double *F)
{
    memset(F, 0, (size_t)m->ndof * sizeof *F);
    double xi, N[4];
    int e = hda_model_element_at(m, x, &xi);
    hermite(xi, m->x[e + 1] - m->x[e], N);
    int map[HDA_LOCAL_MAX];
    hda_model_element_dofs(m, e, HDA_FIELD_BIT(HDA_F_W), map);
    for (int k = 0; k < 4; k++)
        if (map[k] >= 0)
            F[map[k]] += N[k];
}

void hda_model_point_output(const hda_model *m, double x, double *r)
{
    hda_model_point_force(m, x, r);
}

/* ---- From a config ------------------------------------------------------ */

hda_beam hda_beam_of_config(const hda_config *cfg)
{
    const hda_material *mat = cfg->beam.material;
    return (hda_beam){cfg->beam.length, cfg->beam.width, cfg->beam.thickness,
                      mat->youngs_modulus, mat->density, mat->loss_factor,
                      {cfg->beam.bc[0], cfg->beam.bc[1]}, cfg->beam.clamp_holds};
}

int hda_model_bare(const hda_config *cfg, hda_model **out)
{
    *out = NULL;
    hda_beam bm = hda_beam_of_config(cfg);
    hda_model *m = NULL;
    int rc = hda_model_new(&bm, cfg->analysis.temperature, &m);
    if (!rc && !(rc = hda_model_mesh(m, cfg->mesh.elements)))
        rc = hda_model_assemble(m);
    if (rc) {
        hda_model_free(m);
        return rc;
    }
    m->cfg = cfg;
    *out = m;
    return HDA_OK;
}

int hda_model_check_patches(hda_model *m)
{
    for (int p = 0; p < m->npatch; p++) {
        hda_patch *pt = &m->patch[p];
        int rc;
        if (pt->method->patch_check && (rc = pt->method->patch_check(pt->method_state, pt, m)))
            return rc;
    }
    return HDA_OK;
}

int hda_model_from_config_subset(const hda_config *cfg, const struct hda_plugins *plugins,
                                 const unsigned char *keep, int check, hda_model **out)
{
    *out = NULL;
    hda_beam bm = hda_beam_of_config(cfg);
    hda_model *m;
    int rc = hda_model_new(&bm, cfg->analysis.temperature, &m);
    if (rc)
        return rc;
    m->cfg = cfg;
    /* Each kept patch gets a state of its own from its plugin, so that the
     * model owns and frees it like any other; the config is only read. */
    for (int p = 0; p < cfg->npatch && !rc; p++) {
        if (keep && !keep[p])
            continue;
        const hda_patch_cfg *pc = &cfg->patch[p];
        const hda_method *method = plugins ? hda_plugins_find(plugins, pc->method) : NULL;
        if (!method) {
            rc = hda_plugins_missing(plugins, pc->method, hda_node_get(pc->node, "method"));
            break;
        }
        void *mstate = NULL;
        for (int k = 0; k < plugins->n; k++)
            if (plugins->plugin[k].method == method)
                mstate = plugins->plugin[k].state;
        const int point = !(pc->span[0] < pc->span[1]);
        if (point != !!(method->flags & HDA_METHOD_POINT)) {
            rc = point ? hda_node_error(hda_node_get(pc->node, "at"), "method '%s' takes a "
                                        "span, not a point", method->name)
                       : hda_node_error(hda_node_get(pc->node, "span"), "method '%s' is "
                                        "attached at one point: give 'at: x/L' instead of a "
                                        "span", method->name);
            break;
        }
        void *state = NULL;
        if (method->patch_parse && (rc = method->patch_parse(mstate, cfg, pc->node, &state)))
            break;
        unsigned fields = method->patch_fields ? method->patch_fields(mstate, state) : 0;
        if ((rc = hda_model_add_patch(m, method, mstate, state, pc->span, fields))) {
            if (method->patch_free && state)
                method->patch_free(mstate, state);
            break;
        }
        m->patch[m->npatch - 1].target = pc->target;
        rc = hda_model_patch_dofs_of_method(m);
    }
    if (!rc && !(rc = hda_model_mesh(m, cfg->mesh.elements)))
        rc = hda_model_assemble(m);
    if (check && !rc)
        rc = hda_model_check_patches(m);
    if (rc) {
        hda_model_free(m);
        return rc;
    }
    *out = m;
    return HDA_OK;
}

int hda_model_from_config(const hda_config *cfg, const struct hda_plugins *plugins,
                          hda_model **out)
{
    return hda_model_from_config_subset(cfg, plugins, NULL, 0, out);
}
