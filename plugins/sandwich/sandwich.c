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

/* ---- Writing layers ------------------------------------------------------- */

/* Writes a length in mm (the unit configs use for layers). */
void cld_put_mm(FILE *out, double m) { fprintf(out, "%.15g mm", m * 1e3); }

/* Writes a list of n values exp(v[i]) (or v[i] when raw) with a unit. */
static void put_list(FILE *out, const double *v, int n, int raw, const char *unit)
{
    fputc('[', out);
    for (int i = 0; i < n; i++)
        fprintf(out, "%s%.15g%s%s", i ? ", " : "", raw ? v[i] : exp(v[i]), unit ? " " : "",
                unit ? unit : "");
    fputc(']', out);
}

/* Writes a material as an inline mapping at indent ind (an inline material has
 * no library name another config could look up). */
static void put_material(FILE *out, const hda_material *mt, int ind)
{
    const int i = ind;
    /* Its name (the `name:` it was given, else the key path it was read
     * at), so that verify's report names it as design's did. */
    fprintf(out, "%*sname: ", i, "");
    cld_json_string(out, mt->name); /* a JSON string is a YAML double-quoted one */
    fputc('\n', out);
    switch (mt->model) {
    case HDA_VE_NONE:
        fprintf(out, "%*syoungs_modulus: %.15g Pa\n%*sloss_factor: %.15g\n", i, "",
                mt->youngs_modulus, i, "", mt->loss_factor);
        break;
    case HDA_VE_CONSTANT:
        fprintf(out, "%*smodel: constant\n%*sshear_modulus: %.15g Pa\n%*sloss_factor: %.15g\n",
                i, "", i, "", mt->shear_modulus, i, "", mt->shear_loss_factor);
        break;
    case HDA_VE_ZENER:
        fprintf(out, "%*smodel: fractional-zener\n%*sg0: %.15g Pa\n%*sg_inf: %.15g Pa\n"
                "%*salpha: %.15g\n%*stau: %.15g s\n", i, "", i, "", mt->g0, i, "", mt->ginf,
                i, "", mt->alpha, i, "", mt->tau);
        break;
    case HDA_VE_MASTER:
        fprintf(out, "%*smodel: master-curve\n%*sfrequency: ", i, "", i, "");
        put_list(out, mt->log_fr, mt->nf, 0, "Hz");
        fprintf(out, "\n%*sstorage_modulus: ", i, "");
        put_list(out, mt->log_g1, mt->nf, 0, "Pa");
        fprintf(out, "\n%*sloss_modulus: ", i, "");
        put_list(out, mt->log_g2, mt->nf, 0, "Pa");
        fputc('\n', out);
        if (mt->nt > 0) {
            fprintf(out, "%*sshift:\n%*stemperature: ", i, "", i + 2, "");
            put_list(out, mt->temp, mt->nt, 1, "K");
            fprintf(out, "\n%*sa_T: ", i + 2, "");
            put_list(out, mt->log_at, mt->nt, 0, NULL);
            fputc('\n', out);
        } else {
            fprintf(out, "%*swlf: {c1: %.15g, c2: %.15g, t_ref: %.15g K}\n", i, "", mt->wlf_c1,
                    mt->wlf_c2, mt->wlf_tref);
        }
        break;
    }
    fprintf(out, "%*sdensity: %.15g kg/m^3\n", i, "", mt->density);
}

/* Writes a layer block: flow style {material, thickness} for a library
 * material, block style with the material written out for an inline one. */
void cld_put_layer(FILE *out, const char *key, const cld_layer_spec *l, int ind)
{
    if (!l->inline_material) {
        fprintf(out, "%*s%s: {material: %s, thickness: ", ind, "", key, l->mat->name);
        cld_put_mm(out, l->thickness);
        fputs("}\n", out);
        return;
    }
    fprintf(out, "%*s%s:\n%*smaterial:\n", ind, "", key, ind + 2, "");
    put_material(out, l->mat, ind + 4);
    fprintf(out, "%*sthickness: ", ind + 2, "");
    cld_put_mm(out, l->thickness);
    fputc('\n', out);
}

/* Writes s as a JSON string literal. */
void cld_json_string(FILE *out, const char *s)
{
    fputc('"', out);
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\')
            fprintf(out, "\\%c", c);
        else if (c < 0x20)
            fprintf(out, "\\u%04x", c);
        else
            fputc(c, out);
    }
    fputc('"', out);
}

/* The name of a material model for reports; a static string. */
const char *cld_model_name(hda_ve_model m)
{
    switch (m) {
    case HDA_VE_CONSTANT: return "constant";
    case HDA_VE_MASTER: return "master curve";
    case HDA_VE_ZENER: return "fractional Zener";
    case HDA_VE_NONE: default: return "elastic";
    }
}

