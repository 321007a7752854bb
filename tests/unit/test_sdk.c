/* The plugin SDK's guarantees (ABI 2), through the host table a plugin gets:
 * fields reserved with a kind, DOFs of a patch's own, matrices on explicit
 * DOFs, exact element energies for any matrix, and one return convention,
 * each against an exact solution or a provoked error. */
#include <complex.h>
#include <string.h>
#include "hda/hda.h"
#include "unit.h"

static const hda_host *H;

/* A pinned-pinned aluminium strip: f_n = (n pi / L)^2 sqrt(EI / rho A) / 2 pi. */
static const hda_beam strip = {0.5, 0.030, 0.003, 70e9, 2700, 0.0,
                               {HDA_BC_PINNED, HDA_BC_PINNED}, HDA_CLAMP_BASE};
static double EI(void) { return strip.youngs_modulus * strip.width * pow(strip.thickness, 3) / 12; }
static double rhoA(void) { return strip.density * strip.width * strip.thickness; }
static double k_n(int n) { return n * M_PI / strip.length; }

static int says(const char *part)
{
    if (strstr(hda_errmsg(), part))
        return 1;
    fprintf(stderr, "  message \"%s\" lacks \"%s\"\n", hda_errmsg(), part);
    return 0;
}

/* ---- A Winkler foundation: a matrix a rigid shift does strain ------------ */

typedef struct foundation {
    double kf, eta; /* N/m^2 per unit length, its loss factor */
} foundation;

static int foundation_modulus(void *data, double f_hz, double temp_k, double complex *out)
{
    const foundation *fd = data;
    *out = fd->kf * (1 + I * fd->eta);
    return HDA_OK;
}

/* k_f times the consistent matrix of the Hermite shape functions, int N^T N. */
static int foundation_assemble(void *state, hda_patch *pt, hda_build *b)
{
    const hda_model *m = H->build_model(b);
    int layer, term, rc;
    if ((rc = H->build_layer(b, "foundation", 1, &layer)) ||
        (rc = H->build_term(b, layer, foundation_modulus, pt->state, &term)))
        return rc;
    for (int e = pt->e0; e < pt->e1; e++) {
        const double l = m->x[e + 1] - m->x[e], c = l / 420;
        const double K[16] = {156 * c,     22 * l * c,     54 * c,      -13 * l * c,
                              22 * l * c,  4 * l * l * c,  13 * l * c,  -3 * l * l * c,
                              54 * c,      13 * l * c,     156 * c,     -22 * l * c,
                              -13 * l * c, -3 * l * l * c, -22 * l * c, 4 * l * l * c};
        if ((rc = H->build_add(b, term, e, HDA_FIELD_BIT(HDA_F_W), K)))
            return rc;
    }
    return H->build_mass(b, 0);
}

static const hda_method foundation_method = {
    .abi = HDA_ABI_VERSION, .size = sizeof(hda_method), .name = "test-foundation",
    .patch_assemble = foundation_assemble};

static hda_model *on_foundation(foundation *fd, int ne)
{
    hda_model *m = NULL;
    const double span[2] = {0, 1};
    CU_ASSERT_FATAL(hda_model_new(&strip, 293.15, &m) == HDA_OK);
    CU_ASSERT_FATAL(hda_model_add_patch(m, &foundation_method, NULL, fd, span, 0) == HDA_OK);
    m->patch[0].borrowed = 1;
    CU_ASSERT_FATAL(hda_model_mesh(m, ne) == HDA_OK);
    CU_ASSERT_FATAL(hda_model_assemble(m) == HDA_OK);
    return m;
}

/* omega_n^2 = (EI k_n^4 + k_f) / rho A with the modes unchanged, and the MSE
 * loss factor eta_f k_f / (EI k_n^4 + k_f).  Before ABI 2 the energies took
 * w1 out of every matrix, which is wrong for this one: forcing that back
 * shows how far off the Rayleigh refinement then is. */
static void test_foundation_exact(void)
{
    foundation fd = {3 * EI() * pow(k_n(1), 4), 0.2};
    hda_model *m = on_foundation(&fd, 120);
    CU_ASSERT_EQUAL(m->nterm, 2);
    for (int r = 0; r < m->term[1].nrec; r++)
        CU_ASSERT_EQUAL(m->term[1].rec[r].shift, 0);
    for (int r = 0; r < m->term[0].nrec; r++)
        CU_ASSERT_EQUAL(m->term[0].rec[r].shift, 1); /* the beam's own elements */
    hda_modes *md;
    CU_ASSERT_FATAL(hda_modes_solve(m, 100.0, 4, &md) == HDA_OK);
    double *phi = malloc((size_t)m->ndof * sizeof *phi);
    for (int n = 1; n <= 4; n++) {
        const double stiff = EI() * pow(k_n(n), 4);
        const int i = hda_modes_bending(md, n);
        CU_ASSERT_FATAL(i >= 0);
        UNIT_REL(md->freq_hz[i], sqrt((stiff + fd.kf) / rhoA()) / (2 * M_PI), 1e-7);
        double eta;
        memcpy(phi, md->phi + (size_t)i * m->ndof, (size_t)m->ndof * sizeof *phi);
        CU_ASSERT(hda_loss_mse(m, md->freq_hz[i], phi, &eta, NULL) == HDA_OK);
        UNIT_REL(eta, fd.eta * fd.kf / (stiff + fd.kf), 1e-6);
    }
    free(phi);
    hda_modes_free(md);
    /* The rule the host no longer assumes, forced on: the energies then miss
     * the foundation's share of a rigid shift and the frequencies are off. */
    for (int r = 0; r < m->term[1].nrec; r++)
        m->term[1].rec[r].shift = 1;
    CU_ASSERT_FATAL(hda_modes_solve(m, 100.0, 1, &md) == HDA_OK);
    const double f1 = sqrt((EI() * pow(k_n(1), 4) + fd.kf) / rhoA()) / (2 * M_PI);
    fprintf(stderr, "  with the rigid-shift rule forced: f1 %.6g Hz, exact %.6g Hz\n",
            md->freq_hz[hda_modes_bending(md, 1)], f1);
    CU_ASSERT(fabs(md->freq_hz[hda_modes_bending(md, 1)] - f1) > 0.01 * f1);
    hda_modes_free(md);
    hda_model_free(m);
}

/* ---- An absorber on a DOF of its own --------------------------------------- */

typedef struct absorber {
    double mass, k;
    hda_field_kind kind[1];
    int misuse; /* which error the assembly provokes, 0: none */
} absorber;

static int absorber_dofs(void *state, void *patch, int *n, const hda_field_kind **kinds)
{
    absorber *a = patch;
    *n = 1;
    *kinds = a->kind;
    return HDA_OK;
}

static int absorber_modulus(void *data, double f_hz, double temp_k, double complex *out)
{
    *out = ((const absorber *)data)->k;
    return HDA_OK;
}

static int absorber_assemble(void *state, hda_patch *pt, hda_build *b)
{
    absorber *a = pt->state;
    const hda_model *m = H->build_model(b);
    int node, z, layer, term, rc;
    if ((rc = H->build_node(b, &node)) || (rc = H->build_own_dof(b, a->misuse == 1 ? 1 : 0, &z)))
        return rc;
    int dofs[2] = {H->node_dof(m, node, HDA_SLOT_W), z};
    if (a->misuse == 2)
        dofs[0] = 0; /* far from z: outside the band */
    if (a->misuse == 3)
        dofs[0] = m->ndof;
    const double spring[4] = {1, -1, -1, 1}, nan_spring[4] = {NAN, 0, 0, 1};
    if ((rc = H->build_layer(b, a->misuse == 4 ? "" : "spring", 1, &layer)) ||
        (rc = H->build_term(b, a->misuse == 5 ? 99 : layer, absorber_modulus, a, &term)) ||
        (rc = H->build_add_dofs(b, term, 2, dofs, a->misuse == 6 ? nan_spring : spring)) ||
        (rc = H->build_add_dofs(b, -1, 1, &z, &a->mass)))
        return rc;
    return H->build_mass(b, a->misuse == 7 ? -a->mass : a->mass);
}

static const hda_method absorber_method = {
    .abi = HDA_ABI_VERSION, .size = sizeof(hda_method), .name = "test-absorber",
    .patch_assemble = absorber_assemble, .flags = HDA_METHOD_POINT, .patch_dofs = absorber_dofs};

static int build_absorbed(absorber *a, double at, int ne, hda_model **out)
{
    hda_model *m = NULL;
    const double span[2] = {at, at};
    CU_ASSERT_FATAL(hda_model_new(&strip, 293.15, &m) == HDA_OK);
    CU_ASSERT_FATAL(hda_model_add_patch(m, &absorber_method, NULL, a, span, 0) == HDA_OK);
    m->patch[0].borrowed = 1;
    int rc = hda_model_patch_dofs_of_method(m);
    if (!rc)
        rc = hda_model_mesh(m, ne);
    if (!rc)
        rc = hda_model_assemble(m);
    if (rc)
        hda_model_free(m);
    *out = rc ? NULL : m;
    return rc;
}

/* Tuned to mode 1 at mid-span (modal mass rho A L / 2), it splits the mode
 * into two bending modes at the two-degree-of-freedom frequencies; mode 2
 * has a node there and keeps its frequency.  Seeded over mass ratios and
 * detunings. */
static void test_absorber_splits_mode(void)
{
    unsigned seed = 20261215u;
    for (int trial = 0; trial < 8; trial++) {
        seed = seed * 1103515245u + 12345u;
        const double mu = 0.01 + 0.09 * (seed >> 16 & 0xffff) / 65535.0;
        seed = seed * 1103515245u + 12345u;
        const double nu = 0.9 + 0.2 * (seed >> 16 & 0xffff) / 65535.0;
        const double m1 = rhoA() * strip.length / 2, w1 = sqrt(EI() / rhoA()) * k_n(1) * k_n(1);
        absorber a = {mu * m1, mu * m1 * pow(nu * w1, 2), {HDA_FIELD_TRANSVERSE}, 0};
        hda_model *m;
        CU_ASSERT_FATAL(build_absorbed(&a, 0.5, 100, &m) == HDA_OK);
        CU_ASSERT_EQUAL(m->patch[0].nown, 1);
        CU_ASSERT_EQUAL(m->ndof, 3 * 101 - 4 + 1); /* w, theta, u_b; pins hold w, u_b; z */
        hda_modes *md;
        CU_ASSERT_FATAL(hda_modes_solve(m, 100.0, 3, &md) == HDA_OK);
        const double k1 = m1 * w1 * w1, m2 = a.mass, k2 = a.k;
        const double bq = (k1 + k2) * m2 + k2 * m1, disc = sqrt(bq * bq - 4 * m1 * m2 * k1 * k2);
        const double want[3] = {sqrt((bq - disc) / (2 * m1 * m2)) / (2 * M_PI),
                                sqrt((bq + disc) / (2 * m1 * m2)) / (2 * M_PI),
                                sqrt(EI() / rhoA()) * k_n(2) * k_n(2) / (2 * M_PI)};
        for (int r = 1; r <= 3; r++) {
            const int i = hda_modes_bending(md, r);
            CU_ASSERT_FATAL(i >= 0);
            if (fabs(md->freq_hz[i] - want[r - 1]) > 5e-3 * want[r - 1])
                fprintf(stderr, "  seed %u trial %d (mu %.4f, nu %.4f): mode %d %.6g Hz, want "
                        "%.6g\n", 20261215u, trial, mu, nu, r, md->freq_hz[i], want[r - 1]);
            CU_ASSERT(fabs(md->freq_hz[i] - want[r - 1]) <= 5e-3 * want[r - 1]);
        }
        hda_modes_free(md);
        hda_model_free(m);
    }
}

/* The kind decides the classification: an absorber declared internal moves
 * no kinetic energy the classification counts, declared axial it makes the
 * mode in which it swings most an axial one. */
static void test_own_dof_kinds(void)
{
    const double m1 = rhoA() * strip.length / 2, w1 = sqrt(EI() / rhoA()) * k_n(1) * k_n(1);
    absorber a = {0.05 * m1, 0.05 * m1 * w1 * w1, {HDA_FIELD_AXIAL}, 0};
    hda_model *m;
    CU_ASSERT_FATAL(build_absorbed(&a, 0.5, 60, &m) == HDA_OK);
    hda_modes *md;
    CU_ASSERT_FATAL(hda_modes_solve(m, 100.0, 2, &md) == HDA_OK);
    int axial = 0;
    for (int i = 0; i < md->n; i++)
        axial += md->kind[i] == HDA_MODE_AXIAL;
    CU_ASSERT(axial >= 1);
    hda_modes_free(md);
    hda_model_free(m);
    a.kind[0] = HDA_FIELD_TRANSVERSE;
    CU_ASSERT_FATAL(build_absorbed(&a, 0.5, 60, &m) == HDA_OK);
    CU_ASSERT_FATAL(hda_modes_solve(m, 100.0, 2, &md) == HDA_OK);
    CU_ASSERT_EQUAL(md->kind[0], HDA_MODE_BENDING);
    CU_ASSERT_EQUAL(md->kind[1], HDA_MODE_BENDING);
    hda_modes_free(md);
    hda_model_free(m);
}

/* Every misuse of the assembly calls is HDA_EPLUGIN with a sentence. */
static void test_build_errors(void)
{
    static const char *const why[] = {
        NULL, "own DOF 1: the patch has 1", "farther apart than the band",
        "is not in the model", "a layer needs a name",
        "a stiffness term needs an existing layer", "holds a value that is not finite",
        "a patch's mass must be finite and >= 0"};
    for (int k = 1; k <= 7; k++) {
        absorber a = {0.01, 100, {HDA_FIELD_TRANSVERSE}, k};
        hda_model *m = NULL;
        CU_ASSERT_EQUAL(build_absorbed(&a, 0.5, 20, &m), HDA_EPLUGIN);
        CU_ASSERT(says(why[k]));
        CU_ASSERT_PTR_NULL(m);
    }
    /* a point patch asking for a negative count of own DOFs */
    hda_model *m = NULL;
    const double span[2] = {0.5, 0.5};
    CU_ASSERT_FATAL(hda_model_new(&strip, 293.15, &m) == HDA_OK);
    CU_ASSERT_FATAL(hda_model_add_patch(m, &absorber_method, NULL, NULL, span, 0) == HDA_OK);
    CU_ASSERT_EQUAL(hda_model_patch_own_dofs(m, -1, NULL), HDA_EINPUT);
    const hda_field_kind bad[1] = {(hda_field_kind)7};
    CU_ASSERT_EQUAL(hda_model_patch_own_dofs(m, 1, bad), HDA_EPLUGIN);
    CU_ASSERT(says("unknown kind 7"));
    hda_model_free(m);
}

/* ---- Fields ---------------------------------------------------------------- */

static void test_field_reserve(void)
{
    int a, b, c;
    CU_ASSERT_EQUAL(H->field_reserve("test-sdk", "u", HDA_FIELD_AXIAL, &a), HDA_OK);
    CU_ASSERT(a > HDA_F_UB && a < HDA_NFIELD);
    CU_ASSERT_EQUAL(H->field_reserve("test-sdk", "u", HDA_FIELD_AXIAL, &b), HDA_OK);
    CU_ASSERT_EQUAL(a, b); /* the same owner and name: the same field */
    CU_ASSERT_EQUAL(H->field_reserve("test-other", "u", HDA_FIELD_AXIAL, &c), HDA_OK);
    CU_ASSERT_NOT_EQUAL(a, c); /* never shared between owners */
    CU_ASSERT_EQUAL(hda_field_kind_of(a), HDA_FIELD_AXIAL);
    CU_ASSERT_STRING_EQUAL(hda_field_name(a), "test-sdk.u");
    CU_ASSERT_EQUAL(H->field_reserve("test-sdk", "u", HDA_FIELD_TRANSVERSE, &b), HDA_EPLUGIN);
    CU_ASSERT(says("test-sdk: field 'u' is already reserved as axial, not transverse"));
    CU_ASSERT_EQUAL(b, -1);
    CU_ASSERT_EQUAL(H->field_reserve("", "u", HDA_FIELD_AXIAL, &b), HDA_EPLUGIN);
    CU_ASSERT_EQUAL(H->field_reserve("test-sdk", "v", (hda_field_kind)9, &b), HDA_EPLUGIN);
    CU_ASSERT(says("unknown kind 9"));
    CU_ASSERT(hda_field_reserved(HDA_F_W) && hda_field_reserved(HDA_F_UB));
    CU_ASSERT_EQUAL(hda_field_kind_of(HDA_F_W), HDA_FIELD_TRANSVERSE);
    CU_ASSERT_EQUAL(hda_field_kind_of(HDA_F_UB), HDA_FIELD_AXIAL);
}

/* A patch naming a field nobody reserved is refused; then every field is
 * taken (run last: the table is the process's). */
static void test_field_unreserved_and_full(void)
{
    int f = HDA_NFIELD - 1;
    while (f > HDA_F_UB && hda_field_reserved(f))
        f--;
    CU_ASSERT_FATAL(f > HDA_F_UB);
    hda_model *m = NULL;
    const double span[2] = {0.2, 0.4};
    CU_ASSERT_FATAL(hda_model_new(&strip, 293.15, &m) == HDA_OK);
    CU_ASSERT_EQUAL(hda_model_add_patch(m, &foundation_method, NULL, NULL, span,
                                        HDA_FIELD_BIT(f)), HDA_EPLUGIN);
    CU_ASSERT(says("test-foundation: a patch uses node field"));
    CU_ASSERT(says("which no plugin reserved"));
    hda_model_free(m);
    int got = 0, rc = HDA_OK;
    for (int k = 0; k < HDA_NFIELD && rc == HDA_OK; k++) {
        char name[16];
        snprintf(name, sizeof name, "fill%d", k);
        rc = H->field_reserve("test-fill", name, HDA_FIELD_INTERNAL, &got);
    }
    CU_ASSERT_EQUAL(rc, HDA_EPLUGIN);
    CU_ASSERT(says("no node field is left"));
}

int main(void)
{
    H = hda_host_services();
    static const unit_test tests[] = {
        {"a Winkler foundation: exact frequencies and MSE eta", test_foundation_exact},
        {"an absorber's own DOF splits mode 1 as the 2-DOF model does", test_absorber_splits_mode},
        {"own DOF kinds decide the classification", test_own_dof_kinds},
        {"assembly misuse: HDA_EPLUGIN with a sentence", test_build_errors},
        {"fields: reserved once per owner and name, kinds kept", test_field_reserve},
        {"fields: an unreserved one refused, then none left", test_field_unreserved_and_full},
        {NULL, NULL}};
    return unit_run("sdk", tests);
}
