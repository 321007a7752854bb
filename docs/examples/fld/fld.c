/* fld: free-layer damping, the plugin guide's complete example of an hda
 * damping method built out of tree against the installed headers. */
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include "hda/plugin.h"
#include "hda/sweep.h"

/*
 * The physics.  A layer of thickness h_f and modulus E_f (1 + i eta_f) is
 * bonded to one face of the beam and nothing constrains it: it stretches and
 * bends with the face.  Its mid-plane sits at z = s (h_b + h_f)/2, s = +1 on
 * the top face and -1 on the bottom, so its axial displacement is
 *
 *     u_f = u_b - z w'          (u_b: the beam's mid-plane displacement)
 *
 * and its strain energy per unit modulus over an element is
 *
 *     1/2 int ( A_f u_f'^2 + I_f w''^2 ) dx,   A_f = b h_f,  I_f = b h_f^3/12.
 *
 * With the Hermite cubics N_w for (w1 theta1 w2 theta2) and the linear N_u
 * for (u_b1 u_b2), u_f' = N_u' q - z N_w'' q, which gives the unit-modulus
 * stiffness on the local vector (w1 theta1 w2 theta2 u_b1 u_b2)
 *
 *     S = (I_f + z^2 A_f) Kww + A_f Kuu - z A_f (Kuw + Kuw^T)
 *
 *     Kww = int N_w''^T N_w'' dx,  Kuu = int N_u'^T N_u' dx,
 *     Kuw = int N_u'^T N_w'' dx
 *
 * all in closed form below.  The mass adds rho_f A_f times
 * int (N_w^T N_w + N_f^T N_f) dx with N_f = N_u - z N_w'.
 *
 * The host multiplies S by the modulus this plugin returns for the frequency
 * and temperature of each solve, so a frequency-dependent material would
 * work unchanged.
 */

#define FLD_VERSION "1.0.0"
#define NLOC 6 /* w1 theta1 w2 theta2 ub1 ub2 */

typedef struct fld_state {
    const hda_host *host;
} fld_state;

/* A parsed `method: fld` patch: the plugin's own data, freed by fld_patch_free. */
typedef struct fld_patch {
    const hda_host *host;
    const hda_material *mat; /* owned by the config's library */
    hda_node mat_node;       /* for messages about the material */
    double thickness;        /* m */
    int named;               /* given as a library name rather than inline */
    int face;                /* +1 top, -1 bottom */
} fld_patch;

/* The host slots this plugin calls, the last of them in table order being
 * build_mass: a host whose table is shorter is refused at load time. */
#define FLD_HOST_NEEDS (offsetof(hda_host, build_mass) + sizeof ((hda_host *)0)->build_mass)

static int fld_init(const hda_host *host, void **state)
{
    *state = NULL;
    if (!host || host->abi != HDA_ABI_VERSION || host->size < FLD_HOST_NEEDS)
        return host && host->error ? host->error(HDA_EPLUGIN, "fld: the host's service table "
                                                 "lacks what this plugin needs (ABI %d)",
                                                 HDA_ABI_VERSION)
                                   : HDA_EPLUGIN;
    fld_state *s = malloc(sizeof *s);
    if (!s)
        return host->error(HDA_ENOMEM, "fld: out of memory");
    s->host = host;
    *state = s;
    return HDA_OK;
}

static void fld_fini(void *state) { free(state); }

/* ---- The config block -------------------------------------------------- */

/* Reads {method: fld, span, material, thickness, face} into a new fld_patch.
 * Every error goes through the host, so it names file:line:column and the
 * key and becomes exit status 2. */
static int fld_patch_parse(void *state, const hda_config *cfg, hda_node node, void **out)
{
    /* method, span and target are the core's; the plugin must still allow them. */
    static const char *const keys[] = {"method", "span", "target", "material", "thickness",
                                       "face", NULL};
    const hda_host *h = ((fld_state *)state)->host;
    *out = NULL;
    int rc = h->node_check_keys(node, keys);
    if (rc)
        return rc;
    fld_patch *p = calloc(1, sizeof *p);
    if (!p)
        return h->error(HDA_ENOMEM, "fld: out of memory reading a patch");
    p->host = h;
    p->face = 1;
    p->mat_node = h->node_get(node, "material");
    if (h->node_kind(p->mat_node) == HDA_NODE_NONE) {
        rc = h->node_error(node, "missing required key 'material' (a library name or "
                           "{youngs_modulus, density, loss_factor})");
        goto fail;
    }
    /* want_viscoelastic = 0: an elastic material with E and its loss factor.
     * The thickness goes through the host's range-checked getter, a slot
     * appended later than FLD_HOST_NEEDS, so only when the host has it. */
    const unsigned need = HDA_REQUIRED | HDA_POSITIVE;
    const int ranged = h->size >= offsetof(hda_host, cfg_number_in) + sizeof h->cfg_number_in &&
                       h->cfg_number_in;
    if ((rc = h->library_resolve(cfg->lib, p->mat_node, 0, &p->mat)) ||
        (rc = ranged ? h->cfg_number_in(node, "thickness", HDA_RANGE_THICKNESS, need,
                                        &p->thickness)
                     : h->cfg_number(node, "thickness", HDA_DIM_LENGTH, need, &p->thickness)))
        goto fail;
    p->named = h->node_kind(p->mat_node) == HDA_NODE_SCALAR;
    const char *face = NULL;
    if ((rc = h->cfg_string(node, "face", 0, &face)))
        goto fail;
    if (face && !strcmp(face, "bottom"))
        p->face = -1;
    else if (face && strcmp(face, "top")) {
        rc = h->node_error(h->node_get(node, "face"), "expected top or bottom, got '%s'", face);
        goto fail;
    }
    *out = p;
    return HDA_OK;
fail:
    free(p);
    return rc;
}

static void fld_patch_free(void *state, void *patch) { free(patch); }

/* The element uses only the beam's own fields (w, theta, u_b). */
static unsigned fld_patch_fields(void *state, void *patch) { return 0; }

/* ---- Element matrices -------------------------------------------------- */

/* E_f (1 + i eta_f) from the material library at the solve's frequency and
 * temperature. */
static int fld_modulus(void *data, double f_hz, double temp_k, double complex *out)
{
    const fld_patch *p = data;
    return p->host->material_modulus(p->mat, f_hz, temp_k, out);
}

/* Unit-modulus stiffness S and mass M (row-major NLOC x NLOC) of an element
 * of length l under a layer of width b on a beam of thickness hb. */
static void fld_element(const fld_patch *p, double b, double hb, double l, double *S,
                        double *M)
{
    const double hf = p->thickness, z = p->face * 0.5 * (hb + hf);
    const double A = b * hf, If = b * hf * hf * hf / 12.0, m = p->mat->density * A;
    const double l2 = l * l;
    const double kww[4][4] = {{12, 6 * l, -12, 6 * l},
                              {6 * l, 4 * l2, -6 * l, 2 * l2},
                              {-12, -6 * l, 12, -6 * l},
                              {6 * l, 2 * l2, -6 * l, 4 * l2}};          /* times 1/l^3 */
    const double kuw[2][4] = {{0, 1, 0, -1}, {0, -1, 0, 1}};           /* times 1/l */
    const double mww[4][4] = {{156, 22 * l, 54, -13 * l},
                              {22 * l, 4 * l2, 13 * l, -3 * l2},
                              {54, 13 * l, 156, -22 * l},
                              {-13 * l, -3 * l2, -22 * l, 4 * l2}};      /* times l/420 */
    const double mrot[4][4] = {{36, 3 * l, -36, 3 * l},
                               {3 * l, 4 * l2, -3 * l, -l2},
                               {-36, -3 * l, 36, -3 * l},
                               {3 * l, -l2, -3 * l, 4 * l2}};           /* times 1/(30 l) */
    const double muw[2][4] = {{-0.5, l / 12, 0.5, -l / 12},
                              {-0.5, -l / 12, 0.5, l / 12}};           /* int N_u N_w' */
    memset(S, 0, NLOC * NLOC * sizeof *S);
    memset(M, 0, NLOC * NLOC * sizeof *M);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            S[i * NLOC + j] = (If + z * z * A) * kww[i][j] / (l2 * l);
            M[i * NLOC + j] = m * (l * mww[i][j] / 420.0 + z * z * mrot[i][j] / (30.0 * l));
        }
    for (int a = 0; a < 2; a++) {
        for (int c = 0; c < 2; c++) {
            S[(4 + a) * NLOC + 4 + c] = A * (a == c ? 1 : -1) / l;
            M[(4 + a) * NLOC + 4 + c] = m * l * (a == c ? 2 : 1) / 6.0;
        }
        for (int j = 0; j < 4; j++) {
            const double s = -z * A * kuw[a][j] / l, mm = -z * m * muw[a][j];
            S[(4 + a) * NLOC + j] = S[j * NLOC + 4 + a] = s;
            M[(4 + a) * NLOC + j] = M[j * NLOC + 4 + a] = mm;
        }
    }
}

/* Adds the layer, its stiffness term and each element's matrices for
 * elements [e0, e1), and the layer's mass to the patch. */
static int fld_patch_assemble(void *state, hda_patch *patch, hda_build *b)
{
    const hda_host *h = ((fld_state *)state)->host;
    fld_patch *p = patch->state;
    const hda_model *m = h->build_model(b);
    /* Every host call returns HDA_OK or a status; indices come back through
     * the last argument. */
    int layer, term, rc;
    if ((rc = h->build_layer(b, "free-layer", 1, &layer)) ||
        (rc = h->build_term(b, layer, fld_modulus, p, &term)))
        return rc;
    const unsigned fields = HDA_FIELD_BIT(HDA_F_W) | HDA_FIELD_BIT(HDA_F_UB);
    double S[NLOC * NLOC], M[NLOC * NLOC];
    for (int e = patch->e0; e < patch->e1; e++) {
        fld_element(p, m->beam.width, m->beam.thickness, m->x[e + 1] - m->x[e], S, M);
        if ((rc = h->build_add(b, term, e, fields, S)) || (rc = h->build_add(b, -1, e, fields, M)))
            return rc;
    }
    const double length = m->x[patch->e1] - m->x[patch->e0];
    return h->build_mass(b, p->mat->density * m->beam.width * p->thickness * length);
}

/* ---- Output ------------------------------------------------------------ */

/* Writes the patch's own keys back in the config format (layouts). */
static int fld_patch_write(void *state, void *patch, FILE *out, int indent)
{
    const fld_patch *p = patch;
    const hda_material *mt = p->mat;
    if (p->named)
        fprintf(out, "%*smaterial: %s\n", indent, "", mt->name);
    else
        fprintf(out, "%*smaterial: {youngs_modulus: %.15g Pa, density: %.15g, loss_factor: "
                "%.15g}\n", indent, "", mt->youngs_modulus, mt->density, mt->loss_factor);
    fprintf(out, "%*sthickness: %.15g mm\n%*sface: %s\n", indent, "", p->thickness * 1e3,
            indent, "", p->face > 0 ? "top" : "bottom");
    return HDA_OK;
}

/* printf through the host's vprint, which refuses a number that is not
 * finite (the command then fails instead of printing "inf"); plain vfprintf
 * for a host from before that slot.  Returns the host's status. */
static int fld_print(const hda_host *h, FILE *out, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static int fld_print(const hda_host *h, FILE *out, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int rc = HDA_OK;
    if (h->size >= offsetof(hda_host, vprint) + sizeof h->vprint && h->vprint)
        rc = h->vprint(out, NULL, fmt, ap);
    else
        vfprintf(out, fmt, ap);
    va_end(ap);
    return rc;
}

/* The layer for `hda analyze`: a text line, or JSON members. */
static int fld_patch_report(void *state, hda_patch *patch, const hda_model *m, FILE *out,
                            int json)
{
    const fld_patch *p = patch->state;
    const hda_host *h = ((fld_state *)state)->host;
    if (json)
        return fld_print(h, out, "\"face\": \"%s\", \"thickness_m\": %.6g, \"loss_factor\": %.6g",
                         p->face > 0 ? "top" : "bottom", p->thickness, p->mat->loss_factor);
    return fld_print(h, out, "  free layer %.4g mm on the %s face, E %.4g GPa, loss factor "
                     "%.3g, mass %.3g g\n", p->thickness * 1e3, p->face > 0 ? "top" : "bottom",
                     p->mat->youngs_modulus * 1e-9, p->mat->loss_factor, patch->mass * 1e3);
}

/* The thickness the layer adds to its face (m), for the thin-layer rule. */
static double fld_patch_thickness(void *state, void *patch)
{
    return ((const fld_patch *)patch)->thickness;
}

/* One line for design and verify reports. */
static int fld_patch_describe(void *state, void *patch, char *buf, size_t len)
{
    const fld_patch *p = patch;
    snprintf(buf, len, "free layer %.4g mm %s, %s face", p->thickness * 1e3, p->mat->name,
             p->face > 0 ? "top" : "bottom");
    return HDA_OK;
}

/* ---- The table the host loads ------------------------------------------ */

/* What `hda sweep --param thickness` varies in a fld patch: the layer's
 * thickness, read as the config reads it. */
static const hda_patch_param fld_params[] = {
    {"thickness", NULL, "thickness", "free layer thickness", 0, HDA_RANGE_THICKNESS,
     "a layer thickness", "m", "mm", 1e3, "0.5 mm"},
    {NULL, NULL, NULL, NULL, 0, {HDA_DIM_NONE, 0, 0, NULL}, NULL, NULL, NULL, 0, NULL},
};

/* The face a patch node names, for layout drawings (top by default). */
static int fld_patch_faces(void *state, hda_node node, unsigned *faces)
{
    const hda_host *h = ((fld_state *)state)->host;
    const char *face = h->node_scalar(h->node_get(node, "face"));
    *faces = face && !strcmp(face, "bottom") ? 2u : 1u;
    return HDA_OK;
}

static const hda_method fld_method = {
    .abi = HDA_ABI_VERSION,
    .size = sizeof(hda_method),
    .name = "fld",
    .version = FLD_VERSION,
    .summary = "free-layer damping: an unconstrained damping layer on one face (example)",
    .init = fld_init,
    .fini = fld_fini,
    .patch_parse = fld_patch_parse,
    .patch_free = fld_patch_free,
    .patch_fields = fld_patch_fields,
    .patch_assemble = fld_patch_assemble,
    .patch_write = fld_patch_write,
    .patch_report = fld_patch_report,
    .patch_thickness = fld_patch_thickness,
    .patch_describe = fld_patch_describe,
    .patch_params = fld_params,
    .patch_faces = fld_patch_faces,
};

/* The one exported symbol (plugin.h declares it). */
HDA_PLUGIN_DECLARE("fld");
const hda_method *hda_plugin_entry(void) { return &fld_method; }
