/* What every Mead-Markus sandwich plugin (cld, acld) shares beside the
 * element: the modulus callback of a layer, the reading of a layer block and
 * the check of a core at the analysis temperature. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "sandwich.h"

/* Why material mt could not be evaluated at temperature T: the library's
 * own sentence when the host passes it on, else what the material's data
 * show. */
void cld_reason(const hda_host *h, const hda_material *mt, double T, char *why, size_t len)
{
    if (HOST_HAS(h, errmsg)) {
        snprintf(why, len, "%s", h->errmsg());
        return;
    }
    if (mt->model == HDA_VE_MASTER && mt->nt > 0 &&
        (T < mt->temp[0] || T > mt->temp[mt->nt - 1]))
        snprintf(why, len, "the temperature lies outside its shift table (%.4g to %.4g "
                 "\u00B0C)", mt->temp[0] - 273.15, mt->temp[mt->nt - 1] - 273.15);
    else if (mt->model == HDA_VE_MASTER && mt->nt == 0 && !(mt->wlf_c2 + T - mt->wlf_tref > 0))
        snprintf(why, len, "the temperature lies below the WLF limit t_ref - c2 = %.4g \u00B0C",
                 mt->wlf_tref - mt->wlf_c2 - 273.15);
    else if (mt->model == HDA_VE_MASTER)
        snprintf(why, len, "the reduced frequency lies outside its master curve (%.4g to "
                 "%.4g Hz)", exp(mt->log_fr[0]), exp(mt->log_fr[mt->nf - 1]));
    else
        snprintf(why, len, "the material has no data there");
}

/* ---- Moduli --------------------------------------------------------------- */

/* K = G*(f, T) S_v for the core, E_c(1 + i eta_c) S_c for the constraining
 * layer: both come from the material library at the frequency where they act.
 * A point outside a material's data is an input error located at the
 * material's key. */
int cld_modulus_fn(void *data, double f_hz, double temp_k, double complex *out)
{
    const cld_modulus *md = data;
    const hda_host *h = md->host;
    int rc = h->material_modulus(md->mat, f_hz, temp_k, out);
    if (rc == HDA_OK)
        return HDA_OK;
    if (rc != HDA_EINPUT)
        return rc;
    char why[512];
    cld_reason(h, md->mat, temp_k, why, sizeof why);
    /* An inline material's name is its key path, which the message leads with. */
    if (h->node_kind(md->node) == HDA_NODE_MAP)
        return h->node_error(md->node, "cannot be evaluated at %.4g Hz and %.4g \u00B0C: %s",
                             f_hz, temp_k - 273.15, why);
    return h->node_error(md->node, "material '%s' cannot be evaluated at %.4g Hz and %.4g "
                         "\u00B0C: %s", md->mat->name, f_hz, temp_k - 273.15, why);
}

/* A representative frequency of the analysis: the geometric mean of its band. */
double cld_band_centre(const hda_config *cfg)
{
    double a = cfg->analysis.band[0], b = cfg->analysis.band[1];
    return a > 0 && b > 0 ? sqrt(a * b) : 100.0;
}

/* Reads a layer block {material, thickness} at key of the patch node into
 * spec; viscoelastic selects which kind of material is accepted.  Returns
 * HDA_OK or HDA_EINPUT (message located at the offending node). */
int cld_layer_parse(const hda_host *h, const hda_config *cfg, hda_node patch,
                       const char *key, int viscoelastic, cld_layer_spec *spec,
                       cld_modulus *mod)
{
    static const char *const keys[] = {"material", "thickness", NULL};
    hda_node n = h->node_get(patch, key);
    if (h->node_kind(n) == HDA_NODE_NONE)
        return h->node_error(patch, "missing required key '%s' (%s layer: {material: ..., "
                             "thickness: ...})", key, viscoelastic ? "the viscoelastic core"
                                                                   : "the constraining");
    int rc = h->node_check_keys(n, keys);
    if (rc)
        return rc;
    hda_node mn = h->node_get(n, "material");
    if (h->node_kind(mn) == HDA_NODE_NONE)
        return h->node_error(n, "missing required key 'material'");
    if ((rc = h->library_resolve(cfg->lib, mn, viscoelastic, &spec->mat)) ||
        (rc = h->cfg_number_in(n, "thickness", HDA_RANGE_THICKNESS, HDA_REQUIRED | HDA_POSITIVE,
                               &spec->thickness)))
        return rc;
    spec->inline_material = h->node_kind(mn) == HDA_NODE_MAP;
    mod->host = h;
    mod->mat = spec->mat;
    mod->node = mn;
    return HDA_OK;
}

/* The core must have data at the analysis temperature; finding out at
 * parsing puts the message on the material rather than deep inside a solve. */
int cld_core_check(const hda_host *h, const hda_config *cfg, const cld_layer_spec *core,
                   const cld_modulus *core_mod)
{
    int rc;
    double complex g;
    const double f = cld_band_centre(cfg), T = cfg->analysis.temperature;
    if (h->material_modulus(core->mat, f, T, &g) != HDA_OK) {
        char why[512];
        cld_reason(h, core->mat, T, why, sizeof why);
        rc = h->node_error(core_mod->node, "cannot be evaluated at the analysis temperature "
                           "(analysis.temperature, %.4g \u00B0C) and %.4g Hz: %s",
                           T - 273.15, f, why);
        return rc;
    }
    if (!(creal(g) > 0) || !(cimag(g) >= 0) || !isfinite(creal(g)) || !isfinite(cimag(g))) {
        rc = h->node_error(core_mod->node, "gives G* = %g + %gi Pa at %.4g Hz and %.4g "
                           "\u00B0C; a core needs G' > 0 and G'' >= 0", creal(g), cimag(g),
                           f, T - 273.15);
        return rc;
    }
    return HDA_OK;
}
