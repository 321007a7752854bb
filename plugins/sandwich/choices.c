/* The layer choices a sandwich method's design block lists (cores and
 * constraining layers with the thicknesses they come in), shared by the cld
 * and acld proposals: one reading of design.methods.<method>.cores. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "sandwich.h"

/* The shipped cores when a design block names none: the paper's Table 2
 * (§3.1.1), each in its library thicknesses. */
static const char *const default_cores[] = {"ISD113", "ISD112", "C-1002-01", "C-1002-03"};

cld_choice *cld_push_choice(cld_choice **arr, int *n)
{
    cld_choice *grown = realloc(*arr, (size_t)(*n + 1) * sizeof *grown);
    if (!grown)
        return NULL;
    *arr = grown;
    memset(&grown[*n], 0, sizeof *grown);
    return &grown[(*n)++];
}

int cld_choice_room(const hda_host *h, const char *method, cld_choice *c, int n)
{
    free(c->thickness);
    c->thickness = malloc((size_t)(n > 0 ? n : 1) * sizeof *c->thickness);
    c->nthickness = 0;
    return c->thickness ? HDA_OK
                        : h->error(HDA_ENOMEM, "%s: out of memory reading design.methods.%s",
                                   method, method);
}

void cld_choices_free(cld_choice *c, int n)
{
    for (int i = 0; i < n; i++)
        free(c[i].thickness);
    free(c);
}

int cld_list_len(const hda_host *h, hda_node n, const char *key)
{
    hda_node v = h->node_get(n, key);
    return h->node_kind(v) == HDA_NODE_SEQ ? h->node_len(v) : h->node_kind(v) != HDA_NODE_NONE;
}

int cld_default_material(const hda_host *h, const hda_config *cfg, const char *method,
                         hda_node at, const char *name, int viscoelastic,
                         const hda_material **out)
{
    if (!HOST_HAS(h, library_material))
        return h->node_error(at, "this hda cannot look up %s's default materials: give "
                             "cores: and constraining: {material: ..., thickness: [...]}",
                             method);
    const hda_material *m = h->library_material(cfg->lib, name);
    if (!m)
        return h->node_error(at, "the default %s '%s' is not in the material library; give "
                             "%s: explicitly", viscoelastic ? "core" : "constraining layer",
                             name, viscoelastic ? "cores" : "constraining");
    if ((m->model != HDA_VE_NONE) != !!viscoelastic)
        return h->node_error(at, "the library's '%s' is %s, but the default %s needs %s "
                             "material", name, m->model != HDA_VE_NONE ? "viscoelastic"
                                                                      : "elastic",
                             viscoelastic ? "core" : "constraining layer",
                             viscoelastic ? "a viscoelastic" : "an elastic");
    *out = m;
    return HDA_OK;
}

/* Appends the core choice for material node item (absent: the default
 * name): its thicknesses from core_thickness when given, else the library's
 * list, and a check that the core has data at the analysis temperature;
 * block locates the messages of a default. */
static int add_core(const hda_host *h, const hda_config *cfg, const char *method, hda_node block,
                    hda_node item, const char *name, const double *hv, int nhv,
                    cld_choice **core, int *ncore)
{
    cld_choice *c = cld_push_choice(core, ncore);
    if (!c)
        return h->error(HDA_ENOMEM, "%s: out of memory reading design.methods.%s", method,
                        method);
    int rc = name ? cld_default_material(h, cfg, method, block, name, 1, &c->mat)
                  : h->library_resolve(cfg->lib, item, 1, &c->mat);
    if (rc)
        return rc;
    c->node = item;
    c->inline_material = h->node_kind(item) == HDA_NODE_MAP;
    hda_node at = name ? block : item;
    if (nhv > 0) {
        if ((rc = cld_choice_room(h, method, c, nhv)))
            return rc;
        c->nthickness = nhv;
        memcpy(c->thickness, hv, (size_t)nhv * sizeof *hv);
    } else if (c->mat->nthickness > 0) {
        if ((rc = cld_choice_room(h, method, c, c->mat->nthickness)))
            return rc;
        c->nthickness = c->mat->nthickness;
        memcpy(c->thickness, c->mat->thickness, (size_t)c->nthickness * sizeof *c->thickness);
    } else {
        return h->node_error(at, "core '%s' lists no thickness in the material library "
                             "(thickness: [...] under its entry); give "
                             "design.methods.%s.core_thickness", c->mat->name, method);
    }
    double complex g;
    const double f = cld_band_centre(cfg), T = cfg->analysis.temperature;
    if (h->material_modulus(c->mat, f, T, &g) != HDA_OK) {
        char why[512];
        cld_reason(h, c->mat, T, why, sizeof why);
        return h->node_error(at, "core '%s' cannot be evaluated at the analysis temperature "
                             "(analysis.temperature, %.4g \u00B0C) and %.4g Hz: %s",
                             c->mat->name, T - 273.15, f, why);
    }
    if (!(creal(g) > 0) || !(cimag(g) >= 0) || !isfinite(creal(g)) || !isfinite(cimag(g)))
        return h->node_error(at, "core '%s' gives G* = %g + %gi Pa at %.4g Hz and %.4g "
                             "\u00B0C; a core needs G' > 0 and G'' >= 0", c->mat->name,
                             creal(g), cimag(g), f, T - 273.15);
    return HDA_OK;
}

int cld_cores_parse(const hda_host *h, const hda_config *cfg, const char *method,
                    hda_node block, int present, cld_choice **core, int *ncore)
{
    hda_node none = block; /* an absent node at the block's path */
    none.id = 0;
    const int lhv = present ? cld_list_len(h, block, "core_thickness") : 0;
    double *hv = malloc((size_t)(lhv > 0 ? lhv : 1) * sizeof *hv);
    int nhv = 0, rc = HDA_OK;
    if (!hv)
        return h->error(HDA_ENOMEM, "%s: out of memory reading design.methods.%s", method,
                        method);
    if (present)
        rc = h->cfg_numbers_in(block, "core_thickness", HDA_RANGE_THICKNESS, HDA_POSITIVE, hv,
                               lhv, &nhv);
    hda_node cores = present ? h->node_get(block, "cores") : none;
    if (!rc && h->node_kind(cores) == HDA_NODE_NONE) {
        for (size_t i = 0; !rc && i < sizeof default_cores / sizeof *default_cores; i++)
            rc = add_core(h, cfg, method, block, cores, default_cores[i], hv, nhv, core, ncore);
    } else if (!rc && h->node_kind(cores) == HDA_NODE_SEQ) {
        if (h->node_len(cores) == 0)
            rc = h->node_error(cores, "needs at least one core material");
        for (int i = 0; !rc && i < h->node_len(cores); i++)
            rc = add_core(h, cfg, method, block, h->node_at(cores, i), NULL, hv, nhv, core,
                          ncore);
    } else if (!rc) {
        rc = add_core(h, cfg, method, block, cores, NULL, hv, nhv, core, ncore); /* one entry */
    }
    free(hv);
    return rc;
}

double cld_storage_modulus(const hda_host *h, const hda_material *m, double f, double T)
{
    double complex g;
    if (h->material_modulus(m, f, T, &g) != HDA_OK || !(creal(g) > 0) || !isfinite(creal(g)))
        return 0;
    return creal(g);
}
