/* The CLD plugin against exact solutions and its own contracts: element
 * matrices, the simply supported sandwich's closed form (THEORY §10), the
 * three loss factors, masses, frequency-dependent cores, input errors, the
 * layout writer, the paper's Table 3 finding and the rule functions. */
#include <complex.h>
#include <stdlib.h>
#include <string.h>
#include "hda/hda.h"
#include "unit.h"

/* The element and the rules are plain C: compile them in to test them alone. */
#include "../../plugins/cld/cld.h"
#include "../../plugins/sandwich/cld_element.c"
#include "../../plugins/sandwich/cld_rules.c"

/* The node field the cld plugin reserved for role r (CLD_UC_*). */
#define UC(m, r) (((const cld_state *)(m)->patch[0].method_state)->uc_field[r])

static hda_plugins plugins;

/* ---- Helpers ---------------------------------------------------------- */

/* Loads yaml (named t.yaml) with the shipped library; the caller frees. */
static hda_config *load(const char *yaml)
{
    hda_config *cfg = NULL;
    int rc = hda_config_load_string(yaml, "t.yaml", unit_datadir(), &cfg);
    if (rc)
        fprintf(stderr, "  unexpected failure: %s\n", hda_errmsg());
    CU_ASSERT_EQUAL_FATAL(rc, HDA_OK);
    return cfg;
}

/* The model of cfg through the plugin, as hda_model_from_config() builds it,
 * but with end 1's fixed slots replaced by fix1 when set_fix is nonzero
 * (the simply supported sandwich restrains u_b at x = 0 only). */
static int build(const hda_config *cfg, int set_fix, unsigned fix1, hda_model **out)
{
    if (!set_fix)
        return hda_model_from_config(cfg, &plugins, out);
    hda_beam bm = hda_beam_of_config(cfg);
    hda_model *m;
    int rc = hda_model_new(&bm, cfg->analysis.temperature, &m);
    if (rc)
        return rc;
    m->cfg = cfg;
    for (int p = 0; p < cfg->npatch && !rc; p++) {
        const hda_method *meth = hda_plugins_find(&plugins, cfg->patch[p].method);
        void *ms = NULL, *st = NULL;
        for (int k = 0; k < plugins.n; k++)
            if (plugins.plugin[k].method == meth)
                ms = plugins.plugin[k].state;
        rc = meth->patch_parse(ms, cfg, cfg->patch[p].node, &st);
        if (!rc)
            rc = hda_model_add_patch(m, meth, ms, st, cfg->patch[p].span,
                                     meth->patch_fields(ms, st));
    }
    if (!rc)
        rc = hda_model_mesh(m, cfg->mesh.elements);
    if (!rc)
        rc = hda_model_fix(m, 1, fix1);
    if (!rc)
        rc = hda_model_assemble(m);
    if (rc) {
        hda_model_free(m);
        return rc;
    }
    *out = m;
    return HDA_OK;
}

static hda_model *model(const hda_config *cfg)
{
    hda_model *m = NULL;
    int rc = build(cfg, 0, 0, &m);
    if (rc)
        fprintf(stderr, "  model failed: %s\n", hda_errmsg());
    CU_ASSERT_EQUAL_FATAL(rc, HDA_OK);
    return m;
}

/* Mode r at its own frequency, then its complex-eigenvalue frequency and loss
 * factor and its MSE loss factor. */
typedef struct mode_eta {
    double f_real, f, eta, eta_mse, phi_sys;
} mode_eta;

static mode_eta mode_losses(const hda_model *m, int r)
{
    mode_eta out = {0, 0, 0, 0, 0};
    double *phi = malloc((size_t)m->ndof * sizeof *phi);
    CU_ASSERT_FATAL(phi != NULL);
    int rc = hda_mode_at_own_frequency(m, r, 0, &out.f_real, phi);
    if (!rc)
        rc = hda_loss_mse(m, out.f_real, phi, &out.eta_mse, NULL);
    if (!rc)
        rc = hda_energy_ratio(m, out.f_real, phi, &out.phi_sys);
    if (!rc)
        rc = hda_loss_complex(m, out.f_real, phi, &out.f, &out.eta, NULL);
    if (rc)
        fprintf(stderr, "  mode %d failed: %s\n", r, hda_errmsg());
    CU_ASSERT_EQUAL(rc, HDA_OK);
    free(phi);
    return out;
}

/* ---- The element on its own -------------------------------------------- */

static const cld_section sec_top = {2e-3, 0.254e-3, 0.5e-3, 0.031, 1130.0, 2700.0, 1};

#define NL CLD_NLOCAL
#define AT(A, i, j) ((A)[(i) * NL + (j)])

static void test_element_symmetric(void)
{
    double Sv[NL * NL], Sc[NL * NL], M[NL * NL];
    cld_element(&sec_top, 0.00731, Sv, Sc, M);
    for (int i = 0; i < NL; i++)
        for (int j = 0; j < NL; j++) {
            CU_ASSERT_DOUBLE_EQUAL(AT(Sv, i, j), AT(Sv, j, i), 1e-12 * fabs(AT(Sv, i, i)));
            CU_ASSERT_DOUBLE_EQUAL(AT(Sc, i, j), AT(Sc, j, i), 1e-12 * fabs(AT(Sc, i, i)));
            CU_ASSERT_DOUBLE_EQUAL(AT(M, i, j), AT(M, j, i), 1e-12 * fabs(AT(M, i, i)));
        }
    /* The quadrature's weights integrate 1 and xi^7 exactly. */
    double s0 = 0, s7 = 0;
    for (int g = 0; g < 4; g++) {
        s0 += gauss_w[g];
        s7 += gauss_w[g] * pow(gauss_xi[g], 7);
    }
    UNIT_REL(s0, 1.0, 1e-15);
    UNIT_REL(s7, 1.0 / 8.0, 1e-14);
}

/* Rigid-body motions strain neither layer: translation in w, a common axial
 * translation, and a rotation about the base's mid-plane, in which every
 * layer moves by u = -z theta (u_c = -s d theta). */
static void check_null_space(const cld_section *s)
{
    const double l = 0.0123, th = 0.7, d = s->hv + 0.5 * (s->hb + s->hc);
    const double sg = s->face > 0 ? 1 : -1;
    const double x0 = 0.031; /* the element's left end: rotation w = th (x - x0') */
    const double vec[3][NL] = {
        {1, 0, 1, 0, 0, 0, 0, 0},
        {0, 0, 0, 0, 1, 1, 1, 1},
        {th * x0, th, th * (x0 + l), th, 0, 0, -sg * d * th, -sg * d * th}};
    double Sv[NL * NL], Sc[NL * NL];
    cld_element(s, l, Sv, Sc, NULL);
    double scale_v = 0, scale_c = 0;
    for (int i = 0; i < NL; i++) {
        scale_v = fmax(scale_v, fabs(AT(Sv, i, i)));
        scale_c = fmax(scale_c, fabs(AT(Sc, i, i)));
    }
    for (int k = 0; k < 3; k++)
        for (int i = 0; i < NL; i++) {
            double yv = 0, yc = 0;
            for (int j = 0; j < NL; j++) {
                yv += AT(Sv, i, j) * vec[k][j];
                yc += AT(Sc, i, j) * vec[k][j];
            }
            CU_ASSERT(fabs(yv) <= 1e-12 * scale_v);
            CU_ASSERT(fabs(yc) <= 1e-12 * scale_c);
        }
}

static void test_element_null_space(void)
{
    cld_section bot = sec_top;
    bot.face = -1;
    check_null_space(&sec_top);
    check_null_space(&bot);
}

/* The quadrature against the closed-form blocks written in cld_element.c. */
static void test_element_closed_form(void)
{
    const double l = 0.00917;
    const cld_section s = sec_top;
    double Sv[NL * NL], Sc[NL * NL], M[NL * NL];
    cld_element(&s, l, Sv, Sc, M);
    const double Av = s.bc * s.hv, Iv = s.bc * pow(s.hv, 3) / 12, Ac = s.bc * s.hc,
                 Ic = s.bc * pow(s.hc, 3) / 12, d = s.hv + 0.5 * (s.hb + s.hc);
    const double kb[4][4] = {{12, 6 * l, -12, 6 * l}, {6 * l, 4 * l * l, -6 * l, 2 * l * l},
                             {-12, -6 * l, 12, -6 * l}, {6 * l, 2 * l * l, -6 * l, 4 * l * l}};
    const double kg[4][4] = {{36, 3 * l, -36, 3 * l}, {3 * l, 4 * l * l, -3 * l, -l * l},
                             {-36, -3 * l, 36, -3 * l}, {3 * l, -l * l, -3 * l, 4 * l * l}};
    const double cwu[4][2] = {{-0.5, -0.5}, {l / 12, -l / 12}, {0.5, 0.5}, {-l / 12, l / 12}};
    const double uu[2][2] = {{l / 3, l / 6}, {l / 6, l / 3}};
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double v = 3 * Iv * kb[i][j] / pow(l, 3) + Av * d * d / (s.hv * s.hv) * kg[i][j] / (30 * l);
            UNIT_REL(AT(Sv, i, j), v, 1e-12);
            UNIT_REL(AT(Sc, i, j), Ic * kb[i][j] / pow(l, 3), 1e-12);
        }
    /* gamma couples w' with u_c - u_b: A_v d / h_v^2 int N_w'^T (N_c - N_b). */
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 2; j++) {
            UNIT_REL(AT(Sv, i, 6 + j), Av * d / (s.hv * s.hv) * cwu[i][j], 1e-12);
            UNIT_REL(AT(Sv, i, 4 + j), -Av * d / (s.hv * s.hv) * cwu[i][j], 1e-12);
        }
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 2; j++) {
            UNIT_REL(AT(Sv, 4 + i, 4 + j), Av / (s.hv * s.hv) * uu[i][j], 1e-12);
            UNIT_REL(AT(Sv, 6 + i, 6 + j), Av / (s.hv * s.hv) * uu[i][j], 1e-12);
            UNIT_REL(AT(Sv, 4 + i, 6 + j), -Av / (s.hv * s.hv) * uu[i][j], 1e-12);
            UNIT_REL(AT(Sc, 6 + i, 6 + j), Ac / l * (i == j ? 1 : -1), 1e-12);
            CU_ASSERT_EQUAL(AT(Sc, 4 + i, 4 + j), 0.0);
        }
    /* mass of the constraining layer's axial motion: rho_c A_c l/6 [2 1; 1 2]
     * plus the core's quarter share of it */
    const double mv = s.rho_v * Av, mc = s.rho_c * Ac;
    UNIT_REL(AT(M, 6, 6), mc * uu[0][0] + 0.25 * mv * uu[0][0], 1e-12);
    UNIT_REL(AT(M, 4, 7), 0.25 * mv * uu[0][1], 1e-12);
    /* transverse: (m_v + m_c) l / 420 * 156 */
    UNIT_REL(AT(M, 0, 0), (mv + mc) * l / 420 * 156 + mv * pow(0.25 * (s.hc - s.hb), 2) * 36 / (30 * l), 1e-12);
}

/* The bottom face is the top face mirrored in z: w -> -w, u unchanged. */
static void test_element_mirror(void)
{
    cld_section bot = sec_top;
    bot.face = -1;
    double St[NL * NL], Sb[NL * NL], Mt[NL * NL], Mb[NL * NL];
    cld_element(&sec_top, 0.011, St, NULL, Mt);
    cld_element(&bot, 0.011, Sb, NULL, Mb);
    for (int i = 0; i < NL; i++)
        for (int j = 0; j < NL; j++) {
            double t = (i < 4 ? -1 : 1) * (j < 4 ? -1 : 1);
            CU_ASSERT_DOUBLE_EQUAL(AT(Sb, i, j), t * AT(St, i, j), 1e-12 * fabs(AT(St, i, i)));
            CU_ASSERT_DOUBLE_EQUAL(AT(Mb, i, j), t * AT(Mt, i, j), 1e-12 * fabs(AT(Mt, i, i)));
        }
}

/* ---- The simply supported sandwich (THEORY §10) ------------------------- */

#define SS_CONFIG                                                                        \
    "hda: 1\n"                                                                           \
    "materials:\n"                                                                       \
    "  face0: {youngs_modulus: 70 GPa, density: 2700, loss_factor: 0}\n"                 \
    "  core0: {model: constant, shear_modulus: %.17g, loss_factor: %.17g, density: 1000}\n" \
    "beam: {length: %.17g, width: 40 mm, thickness: 2 mm, material: face0,\n"            \
    "       boundary: pinned-pinned}\n"                                                  \
    "mesh: {elements: %d}\n"                                                             \
    "patches:\n"                                                                         \
    "  - method: cld\n"                                                                  \
    "    span: [0, 1]\n"                                                                 \
    "    core: {material: core0, thickness: %.17g}\n"                                    \
    "    constraining: {material: face0, thickness: %.17g}\n"                            \
    "    face: %s\n"                                                                       \
    "    width: %.17g\n"

typedef struct ss_case {
    double L, G, eta_v, hv, hc, bc;
} ss_case;

/* omega*^2 of mode n from the closed form (complex), core bending included
 * (E_v = 3 G*, as in the element; it adds b_c E_v h_v^3/12 to D_f).  A patch
 * narrower than the beam (b_c < b) enters as the width of core and
 * constraining layer: the shear flow is G* b_c gamma. */
static double complex ss_exact(const ss_case *c, int n)
{
    const double b = 0.040, bc = c->bc, E1 = 70e9, h1 = 2e-3, E3 = 70e9, h3 = c->hc;
    const double rho = 2700;
    const double complex G = c->G * (1 + I * c->eta_v);
    const double k = n * M_PI / c->L;
    const double d = c->hv + 0.5 * (h1 + h3);
    const double complex Df =
        (b * E1 * pow(h1, 3) + bc * E3 * pow(h3, 3)) / 12 + 3 * G * bc * pow(c->hv, 3) / 12;
    const double Ebar = 1 / (1 / (b * E1 * h1) + 1 / (bc * E3 * h3));
    const double complex g = G * bc / c->hv / Ebar;
    const double complex D = Df + Ebar * d * d * g / (k * k + g);
    const double mass = b * rho * h1 + bc * (1000 * c->hv + rho * h3);
    return pow(k, 4) * D / mass;
}

static void check_ss(const ss_case *c, const char *face, double ftol, double etol)
{
    char yaml[2048];
    snprintf(yaml, sizeof yaml, SS_CONFIG, c->G, c->eta_v, c->L, 160, c->hv, c->hc, face, c->bc);
    hda_config *cfg = load(yaml);
    hda_model *m = NULL;
    /* pinned: w and u_b fixed at x = 0; w only at x = L */
    int rc = build(cfg, 1, 1u << HDA_SLOT_W, &m);
    CU_ASSERT_EQUAL_FATAL(rc, HDA_OK);
    for (int n = 1; n <= 3; n++) {
        mode_eta r = mode_losses(m, n);
        double complex w2 = ss_exact(c, n);
        double f_exact = sqrt(creal(w2)) / (2 * M_PI), eta_exact = cimag(w2) / creal(w2);
        if (getenv("HDA_VERBOSE"))
            printf("\n  SS %s eta_v %.2f mode %d: f %.6g (exact %.6g, %+.2e)  eta %.6g (exact "
                   "%.6g, %+.2e)  mse %.6g", face, c->eta_v, n, r.f, f_exact,
                   r.f / f_exact - 1, r.eta, eta_exact, r.eta / eta_exact - 1, r.eta_mse);
        UNIT_REL(r.f, f_exact, ftol);
        UNIT_REL(r.eta, eta_exact, etol);
    }
    hda_model_free(m);
    hda_config_free(cfg);
}

static void test_ss_sandwich(void)
{
    /* G and h_v put the shear parameter g* / k^2 at about 3.5, 0.9 and 0.4 for
     * modes 1-3: the loss factor's peak lies among them. */
    const ss_case light = {0.2868, 3e6, 0.1, 0.254e-3, 0.5e-3, 0.040};
    const ss_case heavy = {0.2868, 3e6, 1.0, 0.254e-3, 0.5e-3, 0.040};
    const ss_case narrow = {0.4, 0.8e6, 1.0, 0.508e-3, 1e-3, 0.025};
    check_ss(&light, "top", 5e-3, 1e-2);
    check_ss(&heavy, "top", 5e-3, 1e-2);
    check_ss(&heavy, "bottom", 5e-3, 1e-2);
    check_ss(&narrow, "top", 5e-3, 1e-2);
}

/* ---- MSE against complex eigenvalues ------------------------------------- */

#define CANTILEVER                                                                       \
    "hda: 1\n"                                                                           \
    "materials:\n"                                                                       \
    "  core0: {model: constant, shear_modulus: %.17g, loss_factor: %.17g, density: 1000}\n" \
    "beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082,\n"       \
    "       boundary: clamped-free}\n"                                                   \
    "mesh: {elements: 120}\n"                                                            \
    "patches:\n"                                                                         \
    "  - method: cld\n"                                                                  \
    "    span: [%.17g, %.17g]\n"                                                         \
    "    core: {material: core0, thickness: %s}\n"                                       \
    "    constraining: {material: Al-6082, thickness: %s}\n"

static void test_mse_against_complex(void)
{
    char yaml[2048];
    /* light core damping: the two agree */
    snprintf(yaml, sizeof yaml, CANTILEVER, 1.0e6, 0.05, 0.0, 1.0, "0.5 mm", "0.5 mm");
    hda_config *cfg = load(yaml);
    hda_model *m = model(cfg);
    for (int r = 1; r <= 3; r++) {
        mode_eta e = mode_losses(m, r);
        if (getenv("HDA_VERBOSE"))
            printf("\n  eta_v 0.05 mode %d: mse %.5g complex %.5g", r, e.eta_mse, e.eta);
        UNIT_REL(e.eta_mse, e.eta, 0.02);
    }
    hda_model_free(m);
    hda_config_free(cfg);

    /* heavy: MSE overestimates mode 1 of a fully covered cantilever */
    snprintf(yaml, sizeof yaml, CANTILEVER, 1.0e6, 1.5, 0.0, 1.0, "0.5 mm", "0.5 mm");
    cfg = load(yaml);
    m = model(cfg);
    mode_eta e = mode_losses(m, 1);
    if (getenv("HDA_VERBOSE"))
        printf("\n  eta_v 1.5 mode 1: mse %.4g complex %.4g (%+.0f %%)", e.eta_mse, e.eta,
               100 * (e.eta_mse / e.eta - 1));
    CU_ASSERT(e.eta_mse > 1.2 * e.eta);
    CU_ASSERT(e.eta > 0);
    hda_model_free(m);
    hda_config_free(cfg);
}

/* ---- Half-power bandwidth ------------------------------------------------ */

static void test_half_power(void)
{
    char yaml[2048];
    snprintf(yaml, sizeof yaml, CANTILEVER, 3e6, 0.98, 0.38, 0.64, "0.254 mm", "0.5 mm");
    hda_config *cfg = load(yaml);
    hda_model *m = model(cfg);
    const double L = m->beam.length;
    for (int r = 2; r <= 3; r++) {
        mode_eta e = mode_losses(m, r);
        hda_half_power hp;
        int rc = hda_loss_half_power(m, 0, 0.02 * L, L, e.f / 1.4, e.f * 1.4, &hp);
        if (rc)
            fprintf(stderr, "  half power: %s\n", hda_errmsg());
        CU_ASSERT_EQUAL_FATAL(rc, HDA_OK);
        if (getenv("HDA_VERBOSE"))
            printf("\n  mode %d: half-power %.5g complex %.5g mse %.5g (f %.5g Hz, %d solves)",
                   r, hp.eta, e.eta, e.eta_mse, hp.f_peak, hp.evaluations);
        UNIT_REL(hp.eta, e.eta, 0.03);
        UNIT_REL(hp.f_peak, e.f, 0.01);
    }
    hda_model_free(m);
    hda_config_free(cfg);
}

/* ---- Mass ------------------------------------------------------------------ */

static double xmx(const hda_model *m, const double *x)
{
    double *y = malloc((size_t)m->ndof * sizeof *y), s = 0;
    hda_band_symv(&m->M, x, y);
    for (int i = 0; i < m->ndof; i++)
        s += x[i] * y[i];
    free(y);
    return s;
}

static void test_mass(void)
{
    const char *yaml =
        "hda: 1\n"
        "beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082,\n"
        "       boundary: free-free}\n"
        "mesh: {elements: 90}\n"
        "patches:\n"
        "  - method: cld\n"
        "    span: [0.06, 0.38]\n"
        "    core: {material: ISD112, thickness: 0.254 mm}\n"
        "    constraining: {material: Al-6082, thickness: 0.5 mm}\n"
        "    width: 31 mm\n"
        "  - method: cld\n"
        "    span: [0.5, 0.9]\n"
        "    core: {material: 3M-2552-core, thickness: 0.127 mm}\n"
        "    constraining: {material: 3M-2552-foil, thickness: 0.254 mm}\n"
        "    face: bottom\n";
    hda_config *cfg = load(yaml);
    hda_model *m = model(cfg);
    const double L = 0.2868;
    const double beam = 2700 * L * 0.040 * 0.002;
    const double p0 = (0.38 - 0.06) * L * 0.031 * (1000 * 0.254e-3 + 2700 * 0.5e-3);
    const double p1 = (0.9 - 0.5) * L * 0.040 * (1130 * 0.127e-3 + 2700 * 0.254e-3);
    UNIT_REL(m->beam_mass, beam, 1e-12);
    CU_ASSERT_EQUAL_FATAL(m->npatch, 2);
    UNIT_REL(m->patch[0].mass, p0, 1e-12);
    UNIT_REL(m->patch[1].mass, p1, 1e-12);
    /* The mass matrix carries the same: a unit transverse translation, and a
     * unit axial translation of every layer, each have kinetic energy
     * 1/2 (beam + patches). */
    double *x = calloc((size_t)m->ndof, sizeof *x);
    for (int node = 0; node <= m->ne; node++) {
        int d = m->dof[node * HDA_NSLOT + HDA_SLOT_W];
        if (d >= 0)
            x[d] = 1;
    }
    UNIT_REL(xmx(m, x), beam + p0 + p1, 1e-12);
    memset(x, 0, (size_t)m->ndof * sizeof *x);
    for (int node = 0; node <= m->ne; node++)
        for (int f = HDA_F_UB; f < HDA_NFIELD; f++) {
            int d = m->dof[node * HDA_NSLOT + HDA_SLOT(f)];
            if (d >= 0)
                x[d] = 1;
        }
    UNIT_REL(xmx(m, x), beam + p0 + p1, 1e-12);
    /* the top and the bottom patch carry u_c in fields of their own */
    const cld_patch *a = m->patch[0].state, *b = m->patch[1].state;
    CU_ASSERT_EQUAL(a->field, UC(m, CLD_UC_TOP));
    CU_ASSERT_EQUAL(b->field, UC(m, CLD_UC_BOTTOM));
    CU_ASSERT_EQUAL(m->nlayer, 5);
    free(x);
    hda_model_free(m);
    hda_config_free(cfg);
}

/* ---- Frequency-dependent cores -------------------------------------------- */

#define MASTER_BEAM                                                                      \
    "hda: 1\n"                                                                           \
    "%s"                                                                                 \
    "beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082,\n"       \
    "       boundary: clamped-free}\n"                                                   \
    "mesh: {elements: 100}\n"                                                            \
    "analysis: {temperature: %s}\n"                                                      \
    "patches:\n"                                                                         \
    "  - method: cld\n"                                                                  \
    "    span: [0.3, 0.9]\n"                                                             \
    "    core: {material: %s, thickness: 0.254 mm}\n"                                    \
    "    constraining: {material: Al-6082, thickness: 0.5 mm}\n"

/* Mode r's complex loss factor with the core frozen at G*. */
static mode_eta frozen(double complex G, int r)
{
    char mats[256], yaml[2048];
    snprintf(mats, sizeof mats, "materials:\n  frozen: {model: constant, shear_modulus: %.17g, "
             "loss_factor: %.17g, density: 1000}\n", creal(G), cimag(G) / creal(G));
    snprintf(yaml, sizeof yaml, MASTER_BEAM, mats, "20 degC", "frozen");
    hda_config *cfg = load(yaml);
    hda_model *m = model(cfg);
    mode_eta e = mode_losses(m, r);
    hda_model_free(m);
    hda_config_free(cfg);
    return e;
}

/* ISD112's master curve stiffens with frequency, and a mode sees G* at its
 * own frequency: its loss factor and frequency equal those of a core frozen at
 * G*(f), and a core frozen at f/2 (softer) or 2f (stiffer) gives a lower or
 * higher frequency.  On mode 1 the core is softer than the one that damps
 * best, so eta rises with G': the master-curve value lies between the two
 * frozen ones (on modes 2 and 3 G*(f) sits near that optimum, and both
 * neighbours damp less).  Warming softens the core and lowers frequencies. */
static void test_master_curve_direction(void)
{
    char yaml[2048];
    snprintf(yaml, sizeof yaml, MASTER_BEAM, "", "20 degC", "ISD112-master");
    hda_config *cfg = load(yaml);
    hda_model *m = model(cfg);
    const hda_material *core = ((const cld_patch *)m->patch[0].state)->core.mat;
    for (int r = 1; r <= 3; r++) {
        mode_eta e = mode_losses(m, r);
        double complex g_half, g_at, g_twice;
        CU_ASSERT_FATAL(hda_material_modulus(core, e.f / 2, 293.15, &g_half) == HDA_OK);
        CU_ASSERT_FATAL(hda_material_modulus(core, e.f, 293.15, &g_at) == HDA_OK);
        CU_ASSERT_FATAL(hda_material_modulus(core, 2 * e.f, 293.15, &g_twice) == HDA_OK);
        CU_ASSERT(creal(g_half) < creal(g_at) && creal(g_at) < creal(g_twice));
        mode_eta lo = frozen(g_half, r), at = frozen(g_at, r), hi = frozen(g_twice, r);
        if (getenv("HDA_VERBOSE"))
            printf("\n  mode %d at %.4g Hz: eta %.5g; frozen at f/2 %.5g, f %.5g, 2f %.5g",
                   r, e.f, e.eta, lo.eta, at.eta, hi.eta);
        if (r == 1)
            CU_ASSERT(lo.eta < e.eta && e.eta < hi.eta);
        CU_ASSERT(lo.f < e.f && e.f < hi.f);
        UNIT_REL(at.eta, e.eta, 1e-4);
        UNIT_REL(at.f, e.f, 1e-6);
    }
    hda_model_free(m);
    hda_config_free(cfg);

    snprintf(yaml, sizeof yaml, MASTER_BEAM, "", "40 degC", "ISD112-master");
    hda_config *warm = load(yaml);
    snprintf(yaml, sizeof yaml, MASTER_BEAM, "", "20 degC", "ISD112-master");
    cfg = load(yaml);
    hda_model *mw = model(warm), *mc = model(cfg);
    mode_eta ew = mode_losses(mw, 2), ec = mode_losses(mc, 2);
    CU_ASSERT(ew.f < ec.f);
    hda_model_free(mw);
    hda_model_free(mc);
    hda_config_free(warm);
    hda_config_free(cfg);
}

/* ---- Input errors ----------------------------------------------------------- */

/* Lines 1-7 of every error config (line 5 holds the `materials:` line or a
 * comment); the patch's keys start on line 8. */
#define ERR_HEAD                                                                         \
    "hda: 1\n"                                                                           \
    "beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082,\n"       \
    "       boundary: clamped-free}\n"                                                   \
    "analysis: {temperature: %s}\n"                                                      \
    "%s\n"                                                                               \
    "patches:\n"                                                                         \
    "  - method: cld\n"

/* Loads the config and builds its model; the failure must be status 2 with a
 * message starting with where and containing what. */
static void fails(const char *yaml, const char *where, const char *what, int line)
{
    hda_config *cfg = NULL;
    hda_model *m = NULL;
    int rc = hda_config_load_string(yaml, "t.yaml", unit_datadir(), &cfg);
    if (!rc)
        rc = hda_model_from_config(cfg, &plugins, &m);
    const char *msg = hda_errmsg();
    int at = strncmp(msg, where, strlen(where)) == 0;
    int says = at && strstr(msg + strlen(where), what) != NULL;
    if (rc != HDA_EINPUT || !at || !says || getenv("HDA_VERBOSE"))
        fprintf(stderr, "  test_cld.c:%d: status %d, message\n    \"%s\"\n  want \"%s...%s\"\n",
                line, rc, msg, where, what);
    CU_ASSERT_EQUAL(rc, HDA_EINPUT);
    CU_ASSERT_EQUAL(hda_exit_status(rc), 2);
    CU_ASSERT_PTR_NULL(m);
    CU_ASSERT(at);
    CU_ASSERT(says);
    hda_model_free(m);
    hda_config_free(cfg);
}
#define FAILS(yaml, where, what) fails((yaml), (where), (what), __LINE__)

#define GOOD_CORE "    core: {material: ISD112, thickness: 0.254 mm}\n"
#define GOOD_CONS "    constraining: {material: Al-6082, thickness: 0.5 mm}\n"
#define SPAN "    span: [0.38, 0.64]\n"

static void test_bad_blocks(void)
{
    char y[4096];
    /* negative thickness */
    snprintf(y, sizeof y, ERR_HEAD SPAN "    core: {material: ISD112, thickness: -0.254 mm}\n"
             GOOD_CONS, "20 degC", "# no materials");
    FAILS(y, "t.yaml:9:41: patches[0].core.thickness", "positive");
    /* a missing layer, a missing thickness, an unknown key */
    snprintf(y, sizeof y, ERR_HEAD SPAN GOOD_CONS, "20 degC", "# no materials");
    FAILS(y, "t.yaml:7:5: patches[0]", "missing required key 'core'");
    snprintf(y, sizeof y, ERR_HEAD SPAN GOOD_CORE "    constraining: {material: Al-6082}\n",
             "20 degC", "# no materials");
    FAILS(y, "t.yaml:10:19: patches[0].constraining", "thickness");
    snprintf(y, sizeof y, ERR_HEAD SPAN GOOD_CORE GOOD_CONS "    glue: 0.1 mm\n", "20 degC", "# no materials");
    FAILS(y, "t.yaml:11:5: patches[0].glue", "unknown key 'glue'");
    snprintf(y, sizeof y, ERR_HEAD SPAN "    core: {material: ISD112, thickness: 0.254 mm, "
             "eta: 1}\n" GOOD_CONS, "20 degC", "# no materials");
    FAILS(y, "t.yaml:9:51: patches[0].core.eta", "unknown key 'eta'");
    /* kinds of material */
    snprintf(y, sizeof y, ERR_HEAD SPAN "    core: {material: Al-6082, thickness: 0.254 mm}\n"
             GOOD_CONS, "20 degC", "# no materials");
    FAILS(y, "t.yaml:9:22: patches[0].core.material", "expected a viscoelastic material");
    snprintf(y, sizeof y, ERR_HEAD SPAN GOOD_CORE
             "    constraining: {material: ISD112, thickness: 0.5 mm}\n", "20 degC", "# no materials");
    FAILS(y, "t.yaml:10:30: patches[0].constraining.material", "expected an elastic material");
    snprintf(y, sizeof y, ERR_HEAD SPAN "    core: {material: ISD999, thickness: 0.254 mm}\n"
             GOOD_CONS, "20 degC", "# no materials");
    FAILS(y, "t.yaml:9:22: patches[0].core.material", "unknown material 'ISD999'");
    /* face and width */
    snprintf(y, sizeof y, ERR_HEAD SPAN GOOD_CORE GOOD_CONS "    face: left\n", "20 degC", "# no materials");
    FAILS(y, "t.yaml:11:11: patches[0].face", "expected top or bottom, got 'left'");
    snprintf(y, sizeof y, ERR_HEAD SPAN GOOD_CORE GOOD_CONS "    width: 50 mm\n", "20 degC", "# no materials");
    FAILS(y, "t.yaml:11:12: patches[0].width", "wider than the beam");
    snprintf(y, sizeof y, ERR_HEAD SPAN GOOD_CORE GOOD_CONS "    width: 5 Hz\n", "20 degC", "# no materials");
    FAILS(y, "t.yaml:11:12: patches[0].width", "length");
    /* eta < 0 in the config's library, and inline */
    snprintf(y, sizeof y, ERR_HEAD SPAN "    core: {material: wet, thickness: 0.254 mm}\n"
             GOOD_CONS, "20 degC", "materials: {wet: {model: constant, shear_modulus: 1 MPa, "
             "loss_factor: -0.2, density: 1000}}");
    FAILS(y, "t.yaml:5:71: materials.wet.loss_factor", "must not be negative");
    snprintf(y, sizeof y, ERR_HEAD SPAN "    core:\n      material: {model: constant, "
             "shear_modulus: 1 MPa, loss_factor: -0.2, density: 1000}\n      thickness: 0.254 mm\n"
             GOOD_CONS, "20 degC", "# no materials");
    FAILS(y, "t.yaml:10:70: patches[0].core.material.loss_factor", "must not be negative");
    /* an unknown model */
    snprintf(y, sizeof y, ERR_HEAD SPAN "    core:\n      material: {model: maxwell, "
             "shear_modulus: 1 MPa, density: 1000}\n      thickness: 0.254 mm\n" GOOD_CONS,
             "20 degC", "# no materials");
    FAILS(y, "t.yaml:10:25: patches[0].core.material.model", "unknown model 'maxwell'");
    /* a master curve whose frequencies do not increase */
    snprintf(y, sizeof y, ERR_HEAD SPAN "    core:\n      material:\n        model: master-curve\n"
             "        density: 1000\n        frequency: [1 Hz, 100 Hz, 10 Hz]\n"
             "        storage_modulus: [1 MPa, 2 MPa, 3 MPa]\n"
             "        loss_modulus: [1 MPa, 1 MPa, 1 MPa]\n"
             "        wlf: {c1: 9, c2: 100, t_ref: 20 degC}\n"
             "      thickness: 0.254 mm\n" GOOD_CONS, "20 degC", "# no materials");
    FAILS(y, "t.yaml:13:35: patches[0].core.material.frequency[2]", "must increase");
    /* a temperature outside the shift table */
    snprintf(y, sizeof y, ERR_HEAD SPAN "    core: {material: ISD112-master, thickness: 0.254 mm}\n"
             GOOD_CONS, "150 degC", "# no materials");
    FAILS(y, "t.yaml:9:22: patches[0].core.material", "analysis.temperature");
    FAILS(y, "t.yaml:9:22: patches[0].core.material", "outside its shift table");
}

/* Patches on one face that overlap are refused; touching ones get their own
 * u_c fields, so that the two constraining layers are not joined. */
static void test_patch_fields(void)
{
    char y[4096];
    snprintf(y, sizeof y, ERR_HEAD SPAN GOOD_CORE GOOD_CONS
             "  - method: cld\n    span: [0.6, 0.9]\n" GOOD_CORE GOOD_CONS, "20 degC", "# no materials");
    FAILS(y, "t.yaml:12:11: patches[1].span", "overlaps patches[0]");
    snprintf(y, sizeof y, ERR_HEAD SPAN GOOD_CORE GOOD_CONS
             "  - method: cld\n    span: [0.64, 0.9]\n" GOOD_CORE GOOD_CONS
             "  - method: cld\n    span: [0.1, 0.38]\n" GOOD_CORE GOOD_CONS
             "  - method: cld\n    span: [0.3, 0.7]\n" GOOD_CORE GOOD_CONS "    face: bottom\n",
             "20 degC", "# no materials");
    hda_config *cfg = load(y);
    hda_model *m = model(cfg);
    int f[4];
    for (int p = 0; p < 4; p++)
        f[p] = ((const cld_patch *)m->patch[p].state)->field;
    /* order along the top: [0.1, 0.38] [0.38, 0.64] [0.64, 0.9] */
    CU_ASSERT_EQUAL(f[2], UC(m, CLD_UC_TOP));
    CU_ASSERT_EQUAL(f[0], UC(m, CLD_UC_TOP_ALT));
    CU_ASSERT_EQUAL(f[1], UC(m, CLD_UC_TOP));
    CU_ASSERT_EQUAL(f[3], UC(m, CLD_UC_BOTTOM));
    /* the node at x/L 0.38 holds both top fields */
    int node = -1;
    for (int i = 0; i <= m->ne; i++)
        if (fabs(m->x[i] - 0.38 * m->beam.length) < 1e-9)
            node = i;
    CU_ASSERT_FATAL(node >= 0);
    CU_ASSERT(m->dof[node * HDA_NSLOT + HDA_SLOT(UC(m, CLD_UC_TOP))] >= 0);
    CU_ASSERT(m->dof[node * HDA_NSLOT + HDA_SLOT(UC(m, CLD_UC_TOP_ALT))] >= 0);
    CU_ASSERT(m->dof[node * HDA_NSLOT + HDA_SLOT(UC(m, CLD_UC_BOTTOM))] >= 0);
    hda_model_free(m);
    hda_config_free(cfg);
}

/* ---- Writing a layout and the report -------------------------------------- */

/* Writes the patches of yaml with patch_write, reads the result back as a
 * config and checks that every model frequency and loss factor is the same. */
static void round_trip(const char *yaml)
{
    hda_config *cfg = load(yaml);
    hda_model *m = model(cfg);
    char *text = NULL;
    size_t len = 0;
    FILE *out = open_memstream(&text, &len);
    CU_ASSERT_FATAL(out != NULL);
    fprintf(out, "hda: 1\nbeam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, "
            "material: Al-6082, boundary: clamped-free}\npatches:\n");
    for (int p = 0; p < m->npatch; p++) {
        fprintf(out, "  - method: cld\n    span: [%.17g, %.17g]\n", m->patch[p].span[0],
                m->patch[p].span[1]);
        CU_ASSERT(m->patch[p].method->patch_write(m->patch[p].method_state, m->patch[p].state,
                                                  out, 4) == HDA_OK);
    }
    fclose(out);
    if (getenv("HDA_VERBOSE"))
        printf("\n%s", text);
    hda_config *back = load(text);
    hda_model *mb = model(back);
    CU_ASSERT_EQUAL(mb->ndof, m->ndof);
    for (int p = 0; p < m->npatch; p++) {
        const cld_patch *a = m->patch[p].state, *b = mb->patch[p].state;
        UNIT_REL(b->core.thickness, a->core.thickness, 1e-14);
        UNIT_REL(b->constraining.thickness, a->constraining.thickness, 1e-14);
        UNIT_REL(b->width, a->width, 1e-14);
        CU_ASSERT_EQUAL(b->face, a->face);
        UNIT_REL(mb->patch[p].mass, m->patch[p].mass, 1e-13);
    }
    for (int r = 1; r <= 2; r++) {
        mode_eta ea = mode_losses(m, r), eb = mode_losses(mb, r);
        UNIT_REL(eb.f, ea.f, 1e-12);
        UNIT_REL(eb.eta, ea.eta, 1e-10);
    }
    hda_model_free(mb);
    hda_config_free(back);
    free(text);
    hda_model_free(m);
    hda_config_free(cfg);
}

static void test_write_round_trip(void)
{
    round_trip("hda: 1\n"
               "beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082,\n"
               "       boundary: clamped-free}\n"
               "patches:\n"
               "  - method: cld\n"
               "    span: [0.06, 0.38]\n"
               "    core: {material: ISD112-master, thickness: 0.254 mm}\n"
               "    constraining: {material: Al-6082, thickness: 0.5 mm}\n"
               "    width: 30 mm\n"
               "  - method: cld\n"
               "    span: [0.38, 0.64]\n"
               "    core:\n"
               "      material:\n"
               "        model: master-curve\n"
               "        density: 1100\n"
               "        frequency: [1 Hz, 1 kHz, 1 MHz, 1e9 Hz]\n"
               "        storage_modulus: [20 kPa, 60 kPa, 0.7 MPa, 15 MPa]\n"
               "        loss_modulus: [4 kPa, 17 kPa, 0.65 MPa, 5.6 MPa]\n"
               "        wlf: {c1: 9.5, c2: 110, t_ref: 20 degC}\n"
               "      thickness: 0.381 mm\n"
               "    constraining:\n"
               "      material: {youngs_modulus: 200 GPa, density: 7800, loss_factor: 0.002}\n"
               "      thickness: 0.3 mm\n"
               "    face: bottom\n"
               "  - method: cld\n"
               "    span: [0.7, 0.95]\n"
               "    core:\n"
               "      material: {model: fractional-zener, g0: 0.35 MPa, g_inf: 3 GPa, alpha: 0.675,\n"
               "                 tau: 8.23e-9 s, density: 1000}\n"
               "      thickness: 0.2 mm\n"
               "    constraining: {material: Al-6061, thickness: 0.2 mm}\n");
    round_trip("hda: 1\n"
               "beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082,\n"
               "       boundary: clamped-free}\n"
               "patches:\n"
               "  - method: cld\n"
               "    span: [0.2, 0.5]\n"
               "    core:\n"
               "      material:\n"
               "        model: master-curve\n"
               "        density: 1000\n"
               "        frequency: [1 Hz, 1 kHz, 1 MHz, 1e9 Hz]\n"
               "        storage_modulus: [20 kPa, 60 kPa, 0.7 MPa, 15 MPa]\n"
               "        loss_modulus: [4 kPa, 17 kPa, 0.65 MPa, 5.6 MPa]\n"
               "        shift: {temperature: [0 degC, 20 degC, 40 degC], a_T: [100, 1, 0.01]}\n"
               "      thickness: 0.5 mm\n"
               "    constraining: {material: Al-6082, thickness: 0.5 mm}\n");
}

static void test_report(void)
{
    hda_config *cfg = load("hda: 1\n"
                           "beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, "
                           "material: Al-6082, boundary: clamped-free}\n"
                           "patches:\n"
                           "  - method: cld\n"
                           "    span: [0.38, 0.64]\n"
                           "    core: {material: ISD112, thickness: 0.254 mm}\n"
                           "    constraining: {material: Al-6082, thickness: 0.5 mm}\n");
    hda_model *m = model(cfg);
    hda_patch *p = &m->patch[0];
    CU_ASSERT(p->method->patch_check(p->method_state, p, m) == HDA_OK);
    char *text = NULL;
    size_t len = 0;
    FILE *out = open_memstream(&text, &len);
    fputc('{', out);
    CU_ASSERT(p->method->patch_report(p->method_state, p, m, out, 1) == HDA_OK);
    fputc('}', out);
    fclose(out);
    /* the layers' masses add up to the patch's */
    const cld_patch *cp = p->state;
    const double plen = m->x[p->e1] - m->x[p->e0];
    const double mv = plen * 0.040 * 0.254e-3 * 1000, mc = plen * 0.040 * 0.5e-3 * 2700;
    UNIT_REL(mv + mc, p->mass, 1e-12);
    CU_ASSERT(cp->width == 0.040);
    char want[1024];
    snprintf(want, sizeof want, "{\"face\": \"top\", \"width_m\": 0.04, \"core\": {\"material\": "
             "\"ISD112\", \"model\": \"constant\", \"thickness_m\": 0.000254, \"mass_kg\": %.6g}, "
             "\"constraining\": {\"material\": \"Al-6082\", \"thickness_m\": 0.0005, "
             "\"mass_kg\": %.6g}, \"layers\": [{\"name\": \"core\", \"material\": \"ISD112\", "
             "\"thickness_m\": 0.000254, \"width_m\": 0.04, \"mass_kg\": %.6g, \"face\": \"top\"}, "
             "{\"name\": \"constraining\", \"material\": \"Al-6082\", \"thickness_m\": 0.0005, "
             "\"width_m\": 0.04, \"mass_kg\": %.6g, \"face\": \"top\"}]}", mv, mc, mv, mc);
    if (strcmp(text, want))
        fprintf(stderr, "  report\n    %s\n  want\n    %s\n", text, want);
    CU_ASSERT_STRING_EQUAL(text, want);
    CU_ASSERT(strstr(text, "nan") == NULL && strstr(text, "inf") == NULL);
    free(text);
    out = open_memstream(&text, &len);
    CU_ASSERT(p->method->patch_report(p->method_state, p, m, out, 0) == HDA_OK);
    fclose(out);
    CU_ASSERT(strstr(text, "ISD112 (constant), 0.254 mm") != NULL);
    CU_ASSERT(strstr(text, "top face, width 40 mm") != NULL);
    CU_ASSERT(strstr(text, "added mass") != NULL);
    free(text);
    hda_model_free(m);
    hda_config_free(cfg);
}

/* ---- The paper's Table 3 finding ----------------------------------------------- */

static const char *const table3_cores[4] = {"ISD113", "ISD112", "C-1002-01", "C-1002-03"};
static const char *const table3_layouts[3] = {"full", "ve-peak", "structure-peak"};

/* The structure's mode-2 strain-energy peak of the bare beam of cfg: the x/L
 * of the largest bending strain-energy density in its largest interior lobe. */
static double bare_mode2_peak(const hda_config *cfg)
{
    hda_beam bm = hda_beam_of_config(cfg);
    hda_model *m;
    CU_ASSERT_FATAL(hda_model_new(&bm, cfg->analysis.temperature, &m) == HDA_OK);
    CU_ASSERT_FATAL(hda_model_mesh(m, cfg->mesh.elements) == HDA_OK);
    CU_ASSERT_FATAL(hda_model_assemble(m) == HDA_OK);
    double *phi = malloc((size_t)m->ndof * sizeof *phi), f, x = -1;
    CU_ASSERT_FATAL(hda_mode_at_own_frequency(m, 2, 0, &f, phi) == HDA_OK);
    hda_lobe *lobes;
    int n;
    CU_ASSERT_FATAL(hda_mode_lobes(m, f, phi, HDA_PEAK_LOBE, 0.9, &lobes, &n) == HDA_OK);
    for (int i = 0; i < n; i++)
        if (lobes[i].rank == 1)
            x = lobes[i].x_max;
    free(lobes);
    free(phi);
    hda_model_free(m);
    return x;
}

static void test_table3(void)
{
    double phi[4][3], eta[4][3], freq[4][3];
    double peak = -1;
    for (int c = 0; c < 4; c++)
        for (int k = 0; k < 3; k++) {
            char path[256];
            snprintf(path, sizeof path, "configs/examples/table3-%s-%s.yaml", table3_cores[c],
                     table3_layouts[k]);
            hda_config *cfg = NULL;
            int rc = hda_config_load(path, unit_datadir(), &cfg);
            if (rc)
                fprintf(stderr, "  %s: %s\n", path, hda_errmsg());
            CU_ASSERT_EQUAL_FATAL(rc, HDA_OK);
            CU_ASSERT_EQUAL_FATAL(cfg->npatch, 1);
            const double *span = cfg->patch[0].span;
            if (peak < 0) {
                peak = bare_mode2_peak(cfg);
                CU_ASSERT(peak > 0.4 && peak < 0.6);
            }
            if (k == 0) {
                CU_ASSERT(span[0] == 0 && span[1] == 1);
            } else if (k == 1) {
                CU_ASSERT(span[0] == 0.10 && span[1] == 0.35);
            } else {
                /* 25 % of the beam centred on the bare beam's peak (3 decimals) */
                CU_ASSERT(fabs(0.5 * (span[0] + span[1]) - peak) < 1e-3);
                UNIT_REL(span[1] - span[0], 0.25, 1e-9);
            }
            hda_model *m = model(cfg);
            mode_eta e = mode_losses(m, 2);
            phi[c][k] = e.phi_sys;
            eta[c][k] = e.eta;
            freq[c][k] = e.f;
            CU_ASSERT(e.phi_sys > 0 && e.phi_sys < 1);
            hda_model_free(m);
            hda_config_free(cfg);
        }
    if (getenv("HDA_TABLE3")) {
        printf("\n\nbare beam mode-2 peak at x/L %.4f\n\nphi_system of mode 2\n\n", peak);
        printf("| core | full coverage | x/L 0.10-0.35 | x/L 0.408-0.658 (structure's peak) |\n"
               "|---|---|---|---|\n");
        for (int c = 0; c < 4; c++)
            printf("| %s | %.4f | %.4f | %.4f |\n", table3_cores[c], phi[c][0], phi[c][1],
                   phi[c][2]);
        printf("\nloss factor of mode 2 (complex eigenvalue) and its frequency\n\n");
        printf("| core | full coverage | x/L 0.10-0.35 | x/L 0.408-0.658 |\n|---|---|---|---|\n");
        for (int c = 0; c < 4; c++)
            printf("| %s | %.4f (%.1f Hz) | %.4f (%.1f Hz) | %.4f (%.1f Hz) |\n",
                   table3_cores[c], eta[c][0], freq[c][0], eta[c][1], freq[c][1], eta[c][2],
                   freq[c][2]);
    }
    /* The finding: for every core, centring on the structure's peak wins. */
    for (int c = 0; c < 4; c++)
        CU_ASSERT(phi[c][2] > phi[c][1]);
}

/* ---- The rule functions ------------------------------------------------------- */

static void test_rules(void)
{
    cld_rule_result r;
    const double peak[2] = {0.22, 0.78};
    const cld_coverage_rule cov60 = {0.6, 0.1, 0.1};
    double span[2] = {0.332, 0.668};
    CU_ASSERT_EQUAL(cld_rule_peak_coverage(span, peak, 0.5, &cov60, &r), CLD_RULE_PASS);
    UNIT_REL(r.value, 0.6, 1e-12);
    span[0] = 0.1, span[1] = 0.35;
    CU_ASSERT_EQUAL(cld_rule_peak_coverage(span, peak, 0.5, &cov60, &r), CLD_RULE_FAIL);
    CU_ASSERT(strstr(r.message, "from its centre") != NULL);
    span[0] = 0.45, span[1] = 0.55;
    CU_ASSERT_EQUAL(cld_rule_peak_coverage(span, peak, 0.5, &cov60, &r), CLD_RULE_FAIL);
    CU_ASSERT(strstr(r.message, "covers 18 %") != NULL);

    CU_ASSERT_EQUAL(cld_rule_core_thickness(0.5e-3, 0.5e-3, &r), CLD_RULE_PASS);
    CU_ASSERT_EQUAL(cld_rule_core_thickness(0.254e-3, 0.5e-3, &r), CLD_RULE_FAIL);

    cld_design d2 = {2, {0.38, 0.64}, 3e6}, d3 = {3, {0.6, 0.8}, 20e6};
    CU_ASSERT_EQUAL(cld_rule_shear_order(&d2, &d3, &r), CLD_RULE_PASS);
    CU_ASSERT_EQUAL(cld_rule_shear_order(&d3, &d2, &r), CLD_RULE_PASS);
    d3.shear_modulus = 0.8e6;
    CU_ASSERT_EQUAL(cld_rule_shear_order(&d2, &d3, &r), CLD_RULE_FAIL);
    d3.span[0] = 0.5, d3.span[1] = 0.9; /* not smaller: the rule does not apply */
    CU_ASSERT_EQUAL(cld_rule_shear_order(&d2, &d3, &r), CLD_RULE_NOT_APPLICABLE);

    CU_ASSERT_EQUAL(cld_rule_mass_budget(4e-3, 5e-3, &r), CLD_RULE_PASS);
    CU_ASSERT_EQUAL(cld_rule_mass_budget(6e-3, 5e-3, &r), CLD_RULE_FAIL);
    CU_ASSERT_EQUAL(cld_rule_mass_budget(6e-3, 0, &r), CLD_RULE_NOT_APPLICABLE);
}

static void test_proposals(void)
{
    const double t113[1] = {0.508e-3}, t112[1] = {0.254e-3}, t01[1] = {0.381e-3},
                 t03[1] = {0.762e-3}, tc[3] = {0.25e-3, 0.5e-3, 1e-3};
    const cld_layer_option cores[4] = {{"ISD113", 1000, 0.8e6, 1, t113},
                                       {"ISD112", 1000, 3e6, 1, t112},
                                       {"C-1002-01", 1000, 20e6, 1, t01},
                                       {"C-1002-03", 1000, 20e6, 1, t03}};
    const cld_layer_option cons = {"Al-6082", 2700, 0, 3, tc};
    cld_request req = {2, {0.22, 0.78}, 0.47, 0.6, 0.2868, 0.040, 0, 4, cores, 1, &cons, 0, NULL};
    cld_candidate *c;
    int n;
    cld_proposal_stats st;
    char why[160];
    CU_ASSERT_FATAL(cld_propose(&req, &c, &n, &st, why, sizeof why) == HDA_OK);
    /* h_v >= h_c: ISD113 with 0.25 and 0.5, ISD112 with 0.25, C-1002-01 with
     * 0.25, C-1002-03 with 0.25 and 0.5 */
    CU_ASSERT_EQUAL(n, 6);
    CU_ASSERT_EQUAL(st.considered, 12);
    CU_ASSERT_EQUAL(st.rejected_thickness, 6);
    const cld_coverage_rule rule = {0.6, 1e-9, 0.2};
    for (int i = 0; i < n; i++) {
        cld_rule_result r;
        CU_ASSERT(c[i].hv >= c[i].hc);
        CU_ASSERT_EQUAL(cld_rule_peak_coverage(c[i].span, req.peak, req.centre, &rule, &r),
                        CLD_RULE_PASS);
        UNIT_REL(c[i].span[1] - c[i].span[0], 0.6 * 0.56, 1e-12);
        UNIT_REL(0.5 * (c[i].span[0] + c[i].span[1]), 0.47, 1e-12);
        double mass = 0.040 * 0.6 * 0.56 * 0.2868 *
                      (1000 * c[i].hv + 2700 * c[i].hc);
        UNIT_REL(c[i].mass_kg, mass, 1e-12);
    }
    free(c);
    /* a budget between the lightest and the heaviest drops the heavy ones */
    req.budget_kg = 4.6e-3;
    CU_ASSERT_FATAL(cld_propose(&req, &c, &n, &st, why, sizeof why) == HDA_OK);
    CU_ASSERT_EQUAL(n, 3); /* ISD112, C-1002-01 and ISD113 on 0.25 mm */
    CU_ASSERT_EQUAL(st.rejected_mass, 6 - n);
    for (int i = 0; i < n; i++)
        CU_ASSERT(c[i].mass_kg <= 4.6e-3);
    free(c);
    /* with a longer mode-2 patch chosen for a lower target (mode 1), a mode-2
     * patch that is shorter needs a stiffer core than the mode-1 one */
    req.budget_kg = 0;
    const cld_design lower = {1, {0.06, 0.9}, 3e6};
    req.nother = 1;
    req.other = &lower;
    CU_ASSERT_FATAL(cld_propose(&req, &c, &n, &st, why, sizeof why) == HDA_OK);
    for (int i = 0; i < n; i++)
        CU_ASSERT(c[i].shear_modulus > 3e6);
    CU_ASSERT_EQUAL(n, 3); /* the two C-1002 cores */
    CU_ASSERT_EQUAL(st.rejected_shear, 3);
    free(c);
    /* a lopsided peak: the span moves inside it; the beam's end clips it */
    req.nother = 0;
    req.centre = 0.25;
    double span[2];
    cld_proposal_span(&req, span);
    UNIT_REL(span[0], 0.22, 1e-12);
    req.peak[0] = 0.7, req.peak[1] = 1.0, req.centre = 0.99, req.coverage = 2.0;
    cld_proposal_span(&req, span);
    UNIT_REL(span[1], 1.0, 1e-12);
    UNIT_REL(span[0], 0.4, 1e-12);
    /* nonsense requests */
    req.coverage = 0;
    CU_ASSERT_EQUAL(cld_propose(&req, &c, &n, &st, why, sizeof why), HDA_EINPUT);
    CU_ASSERT(strstr(why, "coverage") != NULL);
    CU_ASSERT_PTR_NULL(c);
}

/* ---- Main ------------------------------------------------------------------------ */

static const unit_test tests[] = {
    {"element symmetric, quadrature exact", test_element_symmetric},
    {"element null space (top, bottom)", test_element_null_space},
    {"element against its closed form", test_element_closed_form},
    {"bottom face mirrors the top", test_element_mirror},
    {"simply supported sandwich against the closed form", test_ss_sandwich},
    {"MSE against complex eigenvalue", test_mse_against_complex},
    {"half-power against complex eigenvalue", test_half_power},
    {"mass of a patched beam", test_mass},
    {"master curve moves eta its way", test_master_curve_direction},
    {"bad cld and material blocks", test_bad_blocks},
    {"u_c fields of touching and overlapping patches", test_patch_fields},
    {"patch_write round trip", test_write_round_trip},
    {"patch_check and patch_report", test_report},
    {"Table 3: the structure's peak beats the viscoelastic one", test_table3},
    {"rule kinds", test_rules},
    {"proposals", test_proposals},
    {NULL, NULL}};

int main(void)
{
    const char *build = getenv("HDA_BUILD") ? getenv("HDA_BUILD") : "build";
    char file[512];
    snprintf(file, sizeof file, "%s/lib/hda/plugins/cld.so", build);
    if (hda_plugins_load_file(&plugins, file) != HDA_OK) {
        fprintf(stderr, "test_cld: %s\n", hda_errmsg());
        return 1;
    }
    hda_set_verbosity(-1);
    int rc = unit_run("cld", tests);
    hda_plugins_unload(&plugins);
    return rc;
}
