/* The `cld` damping method: a constrained viscoelastic layer (Mead-Markus
 * sandwich, THEORY §3) as a plugin, from parsing its patch block to the
 * element matrices it adds and the report `hda analyze` prints. */
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cld.h"

#define CLD_VERSION "1.0.0"

/* Separations below this (x/L) count as one node: the core's mesher merges
 * break points that close. */
#define CLD_TOUCH 1e-9

/* Checks that the host's table has every service this plugin calls and
 * keeps it in a new state (*state, freed by cld_fini).  Returns HDA_OK,
 * HDA_EPLUGIN for a host that is too old, or HDA_ENOMEM. */
static int cld_init(const hda_host *host, void **state)
{
    *state = NULL;
    /* field_reserve is the last slot the plugin calls. */
    if (!host || host->abi != HDA_ABI_VERSION ||
        host->size < offsetof(hda_host, field_reserve) + sizeof host->field_reserve)
        return host && host->error ? host->error(HDA_EPLUGIN, "cld: the host's service table "
                                                 "is older than this plugin (ABI %u)",
                                                 HDA_ABI_VERSION)
                                   : HDA_EPLUGIN;
    cld_state *s = calloc(1, sizeof *s);
    if (!s)
        return host->error(HDA_ENOMEM, "cld: out of memory at initialisation");
    s->host = host;
    static const char *const uc_name[CLD_NUC] = {"uc_top", "uc_top_alt", "uc_bottom",
                                                 "uc_bottom_alt"};
    for (int k = 0; k < CLD_NUC; k++) {
        int rc = host->field_reserve("cld", uc_name[k], HDA_FIELD_AXIAL, &s->uc_field[k]);
        if (rc) {
            free(s);
            return rc;
        }
    }
    *state = s;
    return HDA_OK;
}

/* Frees the state and the design options it holds. */
static void cld_fini(void *state)
{
    if (state)
        cld_design_clear(&((cld_state *)state)->design);
    free(state);
}

/* ---- Parsing -------------------------------------------------------------- */

/* Face of a patch node: +1 top (the default), -1 bottom, 0 when the value is
 * neither (*text then holds it, or NULL when it is no scalar). */
static int face_of(const hda_host *h, hda_node patch, const char **text)
{
    *text = NULL;
    hda_node n = h->node_get(patch, "face");
    if (h->node_kind(n) == HDA_NODE_NONE)
        return 1;
    const char *s = h->node_scalar(n);
    *text = s;
    if (!s)
        return 0;
    return !strcmp(s, "top") ? 1 : !strcmp(s, "bottom") ? -1 : 0;
}

/* Chooses the node field of this patch's u_c so that constraining layers of
 * different patches are never tied together: on one face, patches that touch
 * at a node alternate between two fields, and overlapping ones are refused
 * (stacked layers are not modelled).  Returns HDA_OK with p->field set, or
 * HDA_EINPUT naming both patches. */
static int choose_field(const cld_state *st, const hda_config *cfg, hda_node node, int face,
                        cld_patch *p)
{
    const hda_host *h = st->host;
    const int base = st->uc_field[face > 0 ? CLD_UC_TOP : CLD_UC_BOTTOM];
    const int alt = st->uc_field[face > 0 ? CLD_UC_TOP_ALT : CLD_UC_BOTTOM_ALT];
    p->field = base;
    int self = -1;
    for (int k = 0; k < cfg->npatch; k++)
        if (cfg->patch[k].node.doc == node.doc && cfg->patch[k].node.id == node.id)
            self = k;
    if (self < 0)
        return HDA_OK; /* a patch built outside the config's list stands alone */

    /* The same-face CLD patches in order of their start. */
    int *idx = malloc((size_t)cfg->npatch * sizeof *idx);
    if (!idx)
        return h->error(HDA_ENOMEM, "cld: out of memory ordering patches");
    int n = 0;
    for (int k = 0; k < cfg->npatch; k++) {
        const char *t;
        if (!cfg->patch[k].method || strcmp(cfg->patch[k].method, "cld") ||
            face_of(h, cfg->patch[k].node, &t) != face)
            continue;
        int at = n++;
        while (at > 0 && cfg->patch[idx[at - 1]].span[0] > cfg->patch[k].span[0]) {
            idx[at] = idx[at - 1];
            at--;
        }
        idx[at] = k;
    }
    int use_alt = 0, rc = HDA_OK;
    for (int i = 0; i < n; i++) {
        const hda_patch_cfg *cur = &cfg->patch[idx[i]];
        if (i > 0) {
            const hda_patch_cfg *prev = &cfg->patch[idx[i - 1]];
            double gap = cur->span[0] - prev->span[1];
            if (gap < -CLD_TOUCH && (idx[i] == self || idx[i - 1] == self)) {
                rc = h->node_error(h->node_get(cur->node, "span"),
                                   "this cld patch overlaps patches[%d] (x/L %g to %g) on "
                                   "the %s face; stacked constraining layers are not "
                                   "modelled: move one patch or put it on the other face",
                                   idx[i - 1], prev->span[0], prev->span[1],
                                   face > 0 ? "top" : "bottom");
                break;
            }
            use_alt = gap <= CLD_TOUCH ? !use_alt : 0;
        }
        if (idx[i] == self)
            p->field = use_alt ? alt : base;
    }
    free(idx);
    return rc;
}

/* Parses and validates a `method: cld` patch mapping (the core has read its
 * method and span) into a new cld_patch *out, which the model frees through
 * cld_patch_free.  Returns HDA_OK, HDA_EINPUT with file:line:column and key
 * path, or HDA_ENOMEM; *out is NULL on failure. */
static int cld_patch_parse(void *state, const hda_config *cfg, hda_node node, void **out)
{
    /* `target:` is the core's (the mode the patch damps, as hda design writes). */
    static const char *const keys[] = {"method", "span", "target", "core", "constraining",
                                       "face", "width", NULL};
    const hda_host *h = ((cld_state *)state)->host;
    *out = NULL;
    int rc = h->node_check_keys(node, keys);
    if (rc)
        return rc;
    cld_patch *p = calloc(1, sizeof *p);
    if (!p)
        return h->error(HDA_ENOMEM, "cld: out of memory reading a patch");
    p->host = h;
    p->node = node;
    p->layer_v = p->layer_c = -1;
    if ((rc = cld_layer_parse(h, cfg, node, "core", 1, &p->core, &p->core_mod)) ||
        (rc = cld_layer_parse(h, cfg, node, "constraining", 0, &p->constraining, &p->cons_mod)))
        goto fail;

    const char *face_text;
    p->face = face_of(h, node, &face_text);
    if (p->face == 0) {
        rc = face_text ? h->node_error(h->node_get(node, "face"),
                                       "expected top or bottom, got '%s'", face_text)
                       : h->node_error(h->node_get(node, "face"), "expected top or bottom");
        goto fail;
    }
    p->width = cfg->beam.width;
    hda_node wn = h->node_get(node, "width");
    if (h->node_kind(wn) != HDA_NODE_NONE) {
        if ((rc = h->cfg_number_in(node, "width", HDA_RANGE_WIDTH, HDA_POSITIVE, &p->width)))
            goto fail;
        if (p->width > cfg->beam.width * (1 + 1e-12)) {
            rc = h->node_error(wn, "the patch (%g mm) is wider than the beam (%g mm)",
                               p->width * 1e3, cfg->beam.width * 1e3);
            goto fail;
        }
        p->width_given = 1;
    }

    if ((rc = cld_core_check(h, cfg, &p->core, &p->core_mod)))
        goto fail;
    if ((rc = choose_field(state, cfg, node, p->face, p)))
        goto fail;
    *out = p;
    return HDA_OK;
fail:
    free(p);
    return rc;
}

void cld_patch_free(void *state, void *patch) { free(patch); }

/* The one node field the patch adds: its constraining layer's u_c. */
static unsigned cld_patch_fields(void *state, void *patch)
{
    const cld_patch *p = patch;
    return HDA_FIELD_BIT(p ? p->field : ((const cld_state *)state)->uc_field[CLD_UC_TOP]);
}

/* ---- Assembly ------------------------------------------------------------- */

/* The section of patch p on the beam of model m. */
static cld_section section_of(const cld_patch *p, const hda_model *m)
{
    cld_section s = {m->beam.thickness, p->core.thickness, p->constraining.thickness,
                     p->width, p->core.mat->density, p->constraining.mat->density, p->face};
    return s;
}

/* Adds the patch's two layers ("viscoelastic", counted as damping, and
 * "constraining"), one stiffness term each with its modulus, every covered
 * element's matrices and the patch's mass.  Returns HDA_OK or the status of
 * the failing host call. */
static int cld_patch_assemble(void *state, hda_patch *patch, hda_build *b)
{
    const hda_host *h = ((cld_state *)state)->host;
    cld_patch *p = patch->state;
    const hda_model *m = h->build_model(b);
    const cld_section s = section_of(p, m);
    int lv, lc, tv, tc, rc;
    if ((rc = h->build_layer(b, "viscoelastic", 1, &lv)) ||
        (rc = h->build_layer(b, "constraining", 0, &lc)) ||
        (rc = h->build_term(b, lv, cld_modulus_fn, &p->core_mod, &tv)) ||
        (rc = h->build_term(b, lc, cld_modulus_fn, &p->cons_mod, &tc)))
        return rc;
    p->layer_v = lv;
    p->layer_c = lc;
    const unsigned fields =
        HDA_FIELD_BIT(HDA_F_W) | HDA_FIELD_BIT(HDA_F_UB) | HDA_FIELD_BIT(p->field);
    double Sv[CLD_NLOCAL * CLD_NLOCAL], Sc[CLD_NLOCAL * CLD_NLOCAL], M[CLD_NLOCAL * CLD_NLOCAL];
    for (int e = patch->e0; e < patch->e1; e++) {
        cld_element(&s, m->x[e + 1] - m->x[e], Sv, Sc, M);
        if ((rc = h->build_add(b, tv, e, fields, Sv)) || (rc = h->build_add(b, tc, e, fields, Sc)) ||
            (rc = h->build_add(b, -1, e, fields, M)))
            return rc;
    }
    return h->build_mass(b, cld_section_mass_per_length(&s) *
                                (m->x[patch->e1] - m->x[patch->e0]));
}

/* ---- Checks on the assembled model --------------------------------------- */

/* Warns when the mesh cannot resolve the shear lag: near a patch end the
 * core's shear decays over l_s = 1/sqrt(g), g = (G' b_c/h_v)(1/E_bA_b +
 * 1/E_cA_c) (THEORY §10's g*), and the linear axial fields need several
 * elements over that length: four keep the loss factor within 0.5 % of the
 * converged one for a C-1002-01 patch on the paper's beam, one and a half
 * leave it 3 % off.  Returns HDA_OK, or the moduli's error. */
static int cld_patch_check(void *state, hda_patch *patch, const hda_model *m)
{
    const hda_host *h = ((cld_state *)state)->host;
    const cld_patch *p = patch->state;
    double f = m->cfg ? cld_band_centre(m->cfg) : 100.0;
    double complex G, Ec;
    int rc;
    if ((rc = cld_modulus_fn((void *)&p->core_mod, f, m->temperature, &G)) ||
        (rc = cld_modulus_fn((void *)&p->cons_mod, f, m->temperature, &Ec)))
        return rc;
    const double EAb = m->beam.youngs_modulus * m->beam.width * m->beam.thickness;
    const double EAc = creal(Ec) * p->width * p->constraining.thickness;
    const double g = creal(G) * p->width / p->core.thickness * (1 / EAb + 1 / EAc);
    const double ls = 1 / sqrt(g);
    double hmax = 0;
    for (int e = patch->e0; e < patch->e1; e++)
        hmax = fmax(hmax, m->x[e + 1] - m->x[e]);
    if (hmax > 0.25 * ls) {
        double need = ceil(4 * m->beam.length / ls);
        /* A thin, stiff core can ask for more elements than a config may
         * have: then say so rather than print a count nobody can use. */
        if (need <= HDA_MAX_ELEMENTS)
            h->warn("cld patch at x/L %g to %g: its elements (%.3g mm) are long against the "
                    "core's shear-lag length (%.3g mm); mesh.elements of at least %.0f gives "
                    "converged loss factors", patch->span[0], patch->span[1], hmax * 1e3,
                    ls * 1e3, need);
        else
            h->warn("cld patch at x/L %g to %g: its elements (%.3g mm) are long against the "
                    "core's shear-lag length (%.3g mm); converged loss factors would need "
                    "%.3g elements, more than the %d a mesh may have, so its loss factors are "
                    "approximate", patch->span[0], patch->span[1], hmax * 1e3, ls * 1e3, need,
                    HDA_MAX_ELEMENTS);
    }
    return HDA_OK;
}

/* ---- Writing a layout ----------------------------------------------------- */

/* Writes the patch's own keys (core, constraining, face, and width when it
 * was given) in the config format, so that a written layout reads back to
 * the same patch. */
static int cld_patch_write(void *state, void *patch, FILE *out, int indent)
{
    const cld_patch *p = patch;
    cld_put_layer(out, "core", &p->core, indent);
    cld_put_layer(out, "constraining", &p->constraining, indent);
    fprintf(out, "%*sface: %s\n", indent, "", p->face > 0 ? "top" : "bottom");
    if (p->width_given) {
        fprintf(out, "%*swidth: ", indent, "");
        cld_put_mm(out, p->width);
        fputc('\n', out);
    }
    return ferror(out) ? ((cld_state *)state)->host->error(HDA_EINPUT, "cld: writing the "
                                                          "layout failed")
                       : HDA_OK;
}

/* ---- Report --------------------------------------------------------------- */

/* A report being written: its stream, the host and the first failure. */
typedef struct cld_report_out {
    const hda_host *host;
    FILE *f;
    int rc;
} cld_report_out;

/* Writes to the report through the host's checked printf when it has one,
 * so that a number that is not finite fails the command instead of
 * reaching the report (vfprintf for a host from before that slot); keeps
 * the first failure in o->rc. */
static void cld_print(cld_report_out *o, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));
static void cld_print(cld_report_out *o, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int rc = HDA_OK;
    if (HOST_HAS(o->host, vprint))
        rc = o->host->vprint(o->f, NULL, fmt, ap);
    else
        vfprintf(o->f, fmt, ap);
    va_end(ap);
    if (!o->rc)
        o->rc = rc;
}

/* Writes the patch's layers and their masses: a text block of indented
 * lines, or with json the members "face", "width_m", "core" and
 * "constraining" (no braces around them).  The host writes the patch's total
 * "mass_kg" itself, so the JSON gives each layer's share inside its object. */
static int cld_patch_report(void *state, hda_patch *patch, const hda_model *m, FILE *out,
                            int json)
{
    const cld_patch *p = patch->state;
    const double len = m->x[patch->e1] - m->x[patch->e0];
    const double mv = len * p->width * p->core.thickness * p->core.mat->density;
    const double mc = len * p->width * p->constraining.thickness * p->constraining.mat->density;
    const char *face = p->face > 0 ? "top" : "bottom";
    cld_report_out o = {((cld_state *)state)->host, out, HDA_OK};
    if (json) {
        cld_print(&o, "\"face\": \"%s\", \"width_m\": %.6g, \"core\": {\"material\": ", face,
                  p->width);
        cld_json_string(out, p->core.mat->name);
        cld_print(&o, ", \"model\": \"%s\", \"thickness_m\": %.6g, \"mass_kg\": %.6g}, ",
                  cld_model_name(p->core.mat->model), p->core.thickness, mv);
        fputs("\"constraining\": {\"material\": ", out);
        cld_json_string(out, p->constraining.mat->name);
        cld_print(&o, ", \"thickness_m\": %.6g, \"mass_kg\": %.6g}", p->constraining.thickness,
                  mc);
        /* The same two layers as a list, the shape every method's report
         * gives its layers in (design's layout[] entries copy it). */
        const struct {
            const char *name;
            const cld_layer_spec *l;
            double mass;
        } layer[2] = {{"core", &p->core, mv}, {"constraining", &p->constraining, mc}};
        fputs(", \"layers\": [", out);
        for (int k = 0; k < 2; k++) {
            fprintf(out, "%s{\"name\": \"%s\", \"material\": ", k ? ", " : "", layer[k].name);
            cld_json_string(out, layer[k].l->mat->name);
            cld_print(&o, ", \"thickness_m\": %.6g, \"width_m\": %.6g, \"mass_kg\": %.6g, "
                      "\"face\": \"%s\"}", layer[k].l->thickness, p->width, layer[k].mass, face);
        }
        fputs("]", out);
    } else {
        cld_print(&o, "  core          %s (%s), %.4g mm, %.3g g\n", p->core.mat->name,
                  cld_model_name(p->core.mat->model), p->core.thickness * 1e3, mv * 1e3);
        cld_print(&o, "  constraining  %s, %.4g mm, %.3g g\n", p->constraining.mat->name,
                  p->constraining.thickness * 1e3, mc * 1e3);
        cld_print(&o, "  %s face, width %.4g mm, added mass %.3g g\n", face, p->width * 1e3,
                  (mv + mc) * 1e3);
    }
    if (o.rc)
        return o.rc;
    return ferror(out) ? ((cld_state *)state)->host->error(HDA_EINPUT, "cld: writing the "
                                                          "report failed")
                       : HDA_OK;
}

/* ---- The method table ----------------------------------------------------- */

static const hda_method cld_method = {
    .abi = HDA_ABI_VERSION,
    .size = sizeof(hda_method),
    .name = "cld",
    .version = CLD_VERSION,
    .summary = "constrained layer damping: viscoelastic core under a stiff layer "
               "(Mead-Markus sandwich)",
    .init = cld_init,
    .fini = cld_fini,
    .patch_parse = cld_patch_parse,
    .patch_free = cld_patch_free,
    .patch_fields = cld_patch_fields,
    .patch_assemble = cld_patch_assemble,
    .patch_write = cld_patch_write,
    .patch_check = cld_patch_check,
    .patch_report = cld_patch_report,
    /* Its candidate slots write only their own patch (audit: rules/design.c). */
    .flags = HDA_METHOD_CONCURRENT,
    .design_parse = cld_design_parse,
    .budget_mass = NULL,
    .propose = cld_design_propose,
    .rule_kinds = cld_rule_kinds,
    .patch_retune = NULL,
    .patch_thickness = cld_patch_thickness,
    .patch_describe = cld_patch_describe,
    .patch_a_max = NULL,
    .patch_params = cld_patch_params,
    .patch_faces = cld_patch_faces,
};

/* The plugin's one exported symbol; the table is static and never freed. */
const hda_method *hda_plugin_entry(void);
HDA_PLUGIN_DECLARE("cld");
const hda_method *hda_plugin_entry(void) { return &cld_method; }
