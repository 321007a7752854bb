/* The `acld` damping method: an active constrained layer (THEORY §11), a
 * viscoelastic core under a piezoelectric constraining layer whose induced
 * strain drives its own axial displacement, sensed by a collocated piezo on
 * the opposite face and closed by the shared PPF loop (plugins/active). */
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include "acld.h"

const hda_host *pz_host;

static int acld_init(const hda_host *host, void **state)
{
    /* field_reserve is the last slot called. */
    *state = NULL;
    if (!host || host->abi != HDA_ABI_VERSION ||
        host->size < offsetof(hda_host, field_reserve) + sizeof host->field_reserve)
        return HDA_EPLUGIN;
    pz_host = host;
    acld_state *s = calloc(1, sizeof *s);
    if (!s)
        return host->error(HDA_ENOMEM, "acld: out of memory at initialisation");
    static const char *const name[ACLD_NUP] = {"up_top", "up_bottom"};
    for (int k = 0; k < ACLD_NUP; k++) {
        int rc = host->field_reserve("acld", name[k], HDA_FIELD_AXIAL, &s->up_field[k]);
        if (rc) {
            free(s);
            return rc;
        }
    }
    *state = s;
    return HDA_OK;
}

static void acld_fini(void *state)
{
    if (state)
        acld_design_clear(&((acld_state *)state)->design);
    free(state);
}

/* ---- The constraining layer ------------------------------------------------ */

void acld_constraining(const pz_transducer *tr, double *hc, double *bc, double complex *E,
                       double *rho)
{
    /* The ceramic between its covers moves as one layer in the sandwich:
     * its extension stiffness and mass per length are the sums of the
     * layers' (each over its own width), spread over the ceramic's width
     * and the stack's thickness.  The stack's own bending about its
     * mid-plane comes out slightly stiffer than the layers' sum; it is a
     * thin layer's, small beside the sandwich's (THEORY §3). */
    const double tc = tr->c_thickness, tv = tr->cover_thickness;
    *bc = tr->c_width;
    *hc = tc + 2 * tv;
    const double complex EA = tr->c_width * tc * (1.0 + I * tr->loss_factor) / tr->s11 +
                              2 * tr->width * tv * tr->cover_modulus * (1.0 + I * tr->cover_loss);
    const double mA = tr->c_width * tc * tr->density + 2 * tr->width * tv * tr->cover_density;
    *E = EA / (*bc * *hc);
    *rho = mA / (*bc * *hc);
}

/* ---- Parsing --------------------------------------------------------------- */

/* A piezo layer given by its properties, {thickness, width, d31, s11,
 * density, capacitance, v_max, loss_factor}, as a transducer without covers
 * over the patch's span (width defaults to the beam's). */
static int read_plain(const hda_config *cfg, hda_node n, const double *span, pz_transducer *tr)
{
    static const char *const keys[] = {"thickness", "width", "d31", "s11", "density",
                                       "capacitance", "v_max", "loss_factor", NULL};
    const hda_host *h = pz_host;
    const unsigned R = HDA_REQUIRED | HDA_POSITIVE;
    memset(tr, 0, sizeof *tr);
    snprintf(tr->name, sizeof tr->name, "piezo layer");
    tr->c_width = cfg ? cfg->beam.width : 0;
    int rc;
    if ((rc = h->node_check_keys(n, keys)) ||
        (rc = h->cfg_number_in(n, "thickness", HDA_RANGE_THICKNESS, R, &tr->c_thickness)) ||
        (rc = h->cfg_number_in(n, "width", HDA_RANGE_WIDTH, cfg ? HDA_POSITIVE : R,
                               &tr->c_width)) ||
        (rc = h->cfg_number_in(n, "d31", HDA_RANGE_D31, HDA_REQUIRED | HDA_MAGNITUDE,
                               &tr->d31)) ||
        (rc = h->cfg_number_in(n, "s11", HDA_RANGE_S11, R, &tr->s11)) ||
        (rc = h->cfg_number_in(n, "density", HDA_RANGE_DENSITY, R, &tr->density)) ||
        (rc = h->cfg_number_in(n, "capacitance", HDA_RANGE_CAPACITANCE, R, &tr->capacitance)) ||
        (rc = h->cfg_number_in(n, "v_max", HDA_RANGE_VOLTAGE, R, &tr->v_max)) ||
        (rc = h->cfg_number_in(n, "loss_factor", HDA_RANGE_LOSS_FACTOR, HDA_NONNEG,
                               &tr->loss_factor)))
        return rc;
    tr->width = tr->c_width;
    tr->thickness = tr->c_thickness;
    tr->length = tr->c_length = span && cfg ? (span[1] - span[0]) * cfg->beam.length : 0;
    return HDA_OK;
}

/* Face of an acld patch mapping's constraining layer: +1 top (default), -1
 * bottom, 0 when the value is neither. */
static int face_of(hda_node node)
{
    hda_node n = pz_host->node_get(node, "face");
    if (pz_host->node_kind(n) == HDA_NODE_NONE)
        return 1;
    const char *s = pz_host->node_scalar(n);
    return s && !strcmp(s, "top") ? 1 : s && !strcmp(s, "bottom") ? -1 : 0;
}

/* Two acld patches on one face would join their constraining layers at a
 * shared node (one field per face) and stack where they overlap: refused,
 * naming the other patch. */
static int check_neighbours(const hda_config *cfg, hda_node node, int face)
{
    const double *span = pz_patch_span(cfg, node);
    if (!span)
        return HDA_OK;
    for (int k = 0; k < cfg->npatch; k++) {
        const hda_patch_cfg *o = &cfg->patch[k];
        if ((o->node.doc == node.doc && o->node.id == node.id) || !o->method ||
            strcmp(o->method, "acld") || face_of(o->node) != face)
            continue;
        if (o->span[0] < span[1] + ACLD_TOUCH && span[0] < o->span[1] + ACLD_TOUCH)
            return pz_host->node_error(pz_host->node_get(node, "span"),
                                       "this acld patch %s patches[%d] (x/L %g to %g) on the %s "
                                       "face; acld constraining layers on one face must be "
                                       "apart: move one patch or put it on the other face",
                                       o->span[0] < span[1] - ACLD_TOUCH &&
                                               span[0] < o->span[1] - ACLD_TOUCH
                                           ? "overlaps" : "touches",
                                       k, o->span[0], o->span[1], face > 0 ? "top" : "bottom");
    }
    return HDA_OK;
}

/* Reads the sensor key: top, bottom or none (default: the face opposite
 * the constraining layer). */
static int read_sensor(hda_node node, acld_patch *a)
{
    const hda_host *h = pz_host;
    hda_node n = h->node_get(node, "sensor");
    a->has_sensor = 1;
    a->pz.sen_face = -a->pz.act_face;
    if (h->node_kind(n) == HDA_NODE_NONE)
        return HDA_OK;
    const char *s = h->node_scalar(n);
    if (s && !strcmp(s, "none")) {
        a->has_sensor = 0;
        a->pz.sen_face = 0;
        return HDA_OK;
    }
    if (!s || (strcmp(s, "top") && strcmp(s, "bottom")))
        return h->node_error(n, "expected 'top', 'bottom' or 'none' (the face of the collocated "
                                "piezo sensor, or no sensor and no loop)");
    a->pz.sen_face = !strcmp(s, "top") ? 1 : -1;
    if (a->pz.sen_face == a->pz.act_face)
        return h->node_error(n, "the sensor must be on the face opposite the constraining layer "
                                "(a collocated pair): the constraining layer is on the %s face",
                             a->pz.act_face > 0 ? "top" : "bottom");
    return HDA_OK;
}

static int acld_parse(void *state, const hda_config *cfg, hda_node node, void **out)
{
    /* method, span and target belong to the core. */
    static const char *const keys[] = {"method", "span", "target", "transducer", "piezo", "face",
                                       "sensor", "glue", "core", "controller", "amplifier",
                                       NULL};
    const hda_host *h = pz_host;
    *out = NULL;
    int rc = h->node_check_keys(node, keys);
    if (rc)
        return rc;
    acld_patch *a = calloc(1, sizeof *a);
    if (!a)
        return h->error(HDA_ENOMEM, "acld: out of memory reading a patch");
    pz_patch *p = &a->pz;
    p->method = "acld";
    p->node = node;
    p->loop = -1;
    a->layer_v = a->layer_p = a->layer_s = a->layer_cover = -1;
    const double *span = pz_patch_span(cfg, node);
    hda_node tn = h->node_get(node, "transducer"), pn = h->node_get(node, "piezo");
    const int has_t = h->node_kind(tn) != HDA_NODE_NONE, has_p = h->node_kind(pn) != HDA_NODE_NONE;
    if (has_t == has_p) {
        rc = h->node_error(has_t ? pn : node, "%s", has_t
                           ? "give either 'transducer' or 'piezo', not both"
                           : "an acld patch needs its piezoelectric constraining layer: "
                             "'transducer: NAME' (configs/transducers.yaml) or 'piezo: "
                             "{thickness, d31, s11, density, capacitance, v_max}'");
        goto fail;
    }
    if (has_t) {
        const char *name = NULL;
        if ((rc = h->cfg_string(node, "transducer", HDA_REQUIRED, &name)))
            goto fail;
        hda_node e = h->library_transducer(cfg ? cfg->lib : NULL, name);
        if (h->node_kind(e) == HDA_NODE_NONE) {
            rc = h->node_error(tn, "unknown transducer '%s'; known: %s", name,
                               h->library_transducer_names(cfg ? cfg->lib : NULL));
            goto fail;
        }
        if ((rc = pz_transducer_read(e, name, &p->tr)))
            goto fail;
    } else {
        a->plain = 1;
        if (h->node_kind(pn) != HDA_NODE_MAP) {
            rc = h->node_error(pn, "expected a mapping {thickness, width, d31, s11, density, "
                                   "capacitance, v_max, loss_factor}");
            goto fail;
        }
        if ((rc = read_plain(cfg, pn, span, &p->tr)))
            goto fail;
    }
    p->act_face = face_of(node);
    if (!p->act_face) {
        rc = h->node_error(h->node_get(node, "face"), "expected 'top' or 'bottom' (the face of "
                                                      "the beam the core and constraining layer "
                                                      "are bonded to)");
        goto fail;
    }
    p->glue = p->tr.glue;
    a->glue_given = h->node_kind(h->node_get(node, "glue")) != HDA_NODE_NONE;
    if ((rc = read_sensor(node, a)) ||
        (rc = h->cfg_number_in(node, "glue", HDA_RANGE_GLUE, HDA_NONNEG, &p->glue)) ||
        (rc = cld_layer_parse(h, cfg, node, "core", 1, &a->core, &a->core_mod)) ||
        (cfg && (rc = cld_core_check(h, cfg, &a->core, &a->core_mod))))
        goto fail;
    hda_node cn = h->node_get(node, "controller"), an = h->node_get(node, "amplifier");
    if (!a->has_sensor && h->node_kind(cn) != HDA_NODE_NONE) {
        rc = h->node_error(cn, "a controller needs a sensor: with 'sensor: none' the patch is "
                               "passive");
        goto fail;
    }
    if (!a->has_sensor && h->node_kind(an) != HDA_NODE_NONE) {
        rc = h->node_error(an, "an amplifier needs a loop: with 'sensor: none' the patch is "
                               "passive");
        goto fail;
    }
    if (a->has_sensor && ((rc = pz_controller_read(node, "acld", p)) ||
                          (rc = pz_amplifier_read(node, p))))
        goto fail;
    if (cfg && p->tr.width > cfg->beam.width * (1 + 1e-9)) {
        rc = h->node_error(has_t ? tn : pn, "the piezo layer is %g mm wide, wider than the %g mm "
                           "beam", 1e3 * p->tr.width, 1e3 * cfg->beam.width);
        goto fail;
    }
    if (cfg && (rc = check_neighbours(cfg, node, p->act_face)))
        goto fail;
    if (span && cfg && !a->plain) {
        const double len = (span[1] - span[0]) * cfg->beam.length;
        const double d = (len - p->tr.length) / p->tr.length;
        if (fabs(d) > 0.1)
            h->warn("%s: acld span is %.1f mm but transducer '%s' is %.1f mm long (%+.0f%%); "
                    "the model spreads the transducer over the span", node.path, 1e3 * len,
                    p->tr.name, 1e3 * p->tr.length, 100 * d);
    }
    a->field = ((const acld_state *)state)->up_field[p->act_face > 0 ? ACLD_UP_TOP
                                                                       : ACLD_UP_BOTTOM];
    acld_constraining(&p->tr, &a->hc, &a->bc, &a->E_c, &a->rho_c);
    p->given = p->ctrl;
    *out = a;
    return HDA_OK;
fail:
    free(a);
    return rc;
}

void acld_free(void *state, void *patch)
{
    acld_patch *a = patch;
    if (!a)
        return;
    pz_patch_clear(&a->pz);
    free(a);
}

/* The constraining layer's u_p on its face's field. */
static unsigned acld_fields(void *state, void *patch)
{
    const acld_patch *a = patch;
    return HDA_FIELD_BIT(a ? a->field : ((const acld_state *)state)->up_field[ACLD_UP_TOP]);
}

/* ---- Assembly -------------------------------------------------------------- */

/* Adds a * (e_up(x2) - e_up(x1)) to v: the constraining layer's stretch over
 * the patch, x1 the first node of element e0 and x2 the last of e1 - 1. */
static void stretch_up(const hda_model *m, int e0, int e1, unsigned fields, double a, double *v)
{
    int map[HDA_LOCAL_MAX];
    pz_host->element_dofs(m, e0, fields, map);
    if (map[6] >= 0)
        v[map[6]] -= a;
    pz_host->element_dofs(m, e1 - 1, fields, map);
    if (map[7] >= 0)
        v[map[7]] += a;
}

/* The sensor's layers and the loop: B drives the constraining layer's u_p
 * (THEORY §11), C reads the sensor's stretch as in piezo-ad (§5). */
static int add_loop(acld_patch *a, hda_patch *pt, hda_build *b, unsigned fields)
{
    pz_patch *p = &a->pz;
    const hda_model *m = pz_host->build_model(b);
    pz_stack_build(&p->tr, p->sen_face, m->beam.thickness, p->glue, &p->sen);
    p->E_ceramic = (1.0 + I * p->tr.loss_factor) / p->tr.s11;
    p->E_cover = p->tr.cover_modulus * (1.0 + I * p->tr.cover_loss);
    const int cover = p->tr.cover_thickness > 0;
    int ls, lc = -1, ts, tc = -1, rc;
    if ((rc = pz_host->build_layer(b, "piezo-sensor", 0, &ls)) ||
        (cover && (rc = pz_host->build_layer(b, "sensor-cover", 0, &lc))) ||
        (rc = pz_host->build_term(b, ls, pz_modulus_const, &p->E_ceramic, &ts)) ||
        (cover && (rc = pz_host->build_term(b, lc, pz_modulus_const, &p->E_cover, &tc))))
        return rc;
    a->layer_s = ls;
    a->layer_cover = lc;
    double ms;
    rc = pz_add_stack(b, pt, &p->sen, ts, tc, &ms);
    if (rc)
        return rc;
    a->mass_sensor = ms * (m->x[pt->e1] - m->x[pt->e0]);
    const double Ebd = p->tr.d31 * p->tr.c_width / p->tr.s11;
    p->act_force = Ebd;
    p->sen_volts = Ebd / p->tr.capacitance;
    const int n = m->ndof;
    double *B = calloc((size_t)n, sizeof *B), *C = calloc((size_t)n, sizeof *C);
    free(p->C_act);
    p->C_act = calloc((size_t)n, sizeof *p->C_act);
    if (!B || !C || !p->C_act) {
        free(B);
        free(C);
        return pz_host->error(HDA_ENOMEM, "out of memory for the acld loop vectors");
    }
    stretch_up(m, pt->e0, pt->e1, fields, p->act_force, B);
    stretch_up(m, pt->e0, pt->e1, fields, p->sen_volts, p->C_act);
    pz_stretch_vector(m, pt->e0, pt->e1, p->sen.layer[p->sen.ceramic].z, p->sen_volts, C);
    /* Until patch_check reads the target mode (as piezo-ad). */
    p->ctrl.polarity = p->act_face == p->sen_face ? 1 : -1;
    rc = pz_host->build_loop(b, B, C, pz_gain_fn, &p->ctrl);
    free(B);
    free(C);
    if (rc)
        return rc;
    p->loop = m->nloop - 1;
    if (pt->target == 0)
        pt->target = p->ctrl.mode;
    return HDA_OK;
}

static int acld_assemble(void *state, hda_patch *pt, hda_build *b)
{
    acld_patch *a = pt->state;
    pz_patch *p = &a->pz;
    const hda_model *m = pz_host->build_model(b);
    const cld_section s = {m->beam.thickness, a->core.thickness, a->hc, a->bc,
                           a->core.mat->density, a->rho_c, p->act_face};
    int lv, lp, tv, tp, rc;
    if ((rc = pz_host->build_layer(b, "viscoelastic", 1, &lv)) ||
        (rc = pz_host->build_layer(b, "piezo-constraining", 0, &lp)) ||
        (rc = pz_host->build_term(b, lv, cld_modulus_fn, &a->core_mod, &tv)) ||
        (rc = pz_host->build_term(b, lp, pz_modulus_const, &a->E_c, &tp)))
        return rc;
    a->layer_v = lv;
    a->layer_p = lp;
    const unsigned fields =
        HDA_FIELD_BIT(HDA_F_W) | HDA_FIELD_BIT(HDA_F_UB) | HDA_FIELD_BIT(a->field);
    double Sv[CLD_NLOCAL * CLD_NLOCAL], Sc[CLD_NLOCAL * CLD_NLOCAL], M[CLD_NLOCAL * CLD_NLOCAL];
    for (int e = pt->e0; e < pt->e1; e++) {
        cld_element(&s, m->x[e + 1] - m->x[e], Sv, Sc, M);
        if ((rc = pz_host->build_add(b, tv, e, fields, Sv)) ||
            (rc = pz_host->build_add(b, tp, e, fields, Sc)) ||
            (rc = pz_host->build_add(b, -1, e, fields, M)))
            return rc;
    }
    const double len = m->x[pt->e1] - m->x[pt->e0];
    a->mass_core = len * s.bc * s.hv * s.rho_v;
    a->mass_cons = len * s.bc * s.hc * s.rho_c;
    a->mass_sensor = 0;
    p->prepared = NULL;
    if (a->has_sensor && (rc = add_loop(a, pt, b, fields)))
        return rc;
    return pz_host->build_mass(b, a->mass_core + a->mass_cons + a->mass_sensor);
}

/* ---- Layout, check, report --------------------------------------------------- */

static int acld_write(void *state, void *patch, FILE *out, int indent)
{
    const acld_patch *a = patch;
    const pz_patch *p = &a->pz;
    const pz_transducer *tr = &p->tr;
    const int w = indent;
    /* Every number to 17 digits, so that the layout reads back to the same
     * doubles. */
    if (a->plain)
        fprintf(out, "%*spiezo: {thickness: %.17g m, width: %.17g m, d31: %.17g m/V, "
                "s11: %.17g m^2/N, density: %.17g kg/m^3, capacitance: %.17g F, v_max: %.17g V, "
                "loss_factor: %.17g}\n", w, "", tr->c_thickness, tr->c_width, tr->d31, tr->s11,
                tr->density, tr->capacitance, tr->v_max, tr->loss_factor);
    else
        fprintf(out, "%*stransducer: %s\n", w, "", tr->name);
    fprintf(out, "%*sface: %s\n", w, "", p->act_face > 0 ? "top" : "bottom");
    fprintf(out, "%*ssensor: %s\n", w, "", !a->has_sensor ? "none"
                                                          : p->sen_face > 0 ? "top" : "bottom");
    if (a->glue_given || p->glue != tr->glue)
        fprintf(out, "%*sglue: %.17g m\n", w, "", p->glue);
    cld_put_layer(out, "core", &a->core, indent);
    if (a->has_sensor)
        pz_control_write(p, out, indent);
    return ferror(out) ? pz_host->error(HDA_EINPUT, "cannot write the acld layout") : HDA_OK;
}

static int acld_check(void *state, hda_patch *pt, const hda_model *m)
{
    acld_patch *a = pt->state;
    if (!a->has_sensor)
        return HDA_OK;
    int rc = HDA_OK;
    if (a->pz.prepared != m && (rc = pz_prepare(m, pt->method)))
        return rc;
    return pz_patch_status(pt);
}

/* Share of mode r's strain energy (real mode at its own frequency) in each
 * of the patch's layers, into frac[0..3] (core, constraining layer, sensor,
 * sensor covers; 0 for a layer the patch lacks); *f_hz the mode's frequency. */
static int layer_energies(const acld_patch *a, const hda_model *m, int r, double *f_hz,
                          double frac[4])
{
    double *phi = malloc((size_t)m->ndof * sizeof *phi);
    double *all = calloc((size_t)m->nlayer + 1, sizeof *all);
    int rc = !phi || !all ? pz_host->error(HDA_ENOMEM, "out of memory for the acld energies")
                          : HDA_OK;
    double eta;
    if (!rc)
        rc = pz_host->mode_at_own_frequency(m, r, 0, f_hz, phi);
    if (!rc)
        rc = pz_host->loss_mse(m, *f_hz, phi, &eta, all);
    const int layer[4] = {a->layer_v, a->layer_p, a->layer_s, a->layer_cover};
    for (int k = 0; k < 4; k++)
        frac[k] = !rc && layer[k] >= 0 && layer[k] < m->nlayer ? all[layer[k]] : 0;
    free(phi);
    free(all);
    return rc;
}

/* The report's first failure; acld_report resets it. */
static int report_rc;

static void put(FILE *out, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void put(FILE *out, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    const int rc = pz_host->vprint(out, NULL, fmt, ap);
    va_end(ap);
    if (!report_rc)
        report_rc = rc;
}

/* The layers (named as the model names them), their masses and shares of
 * the target mode's strain energy, then the loop's block (plugins/active):
 * controller settings, margin, poles, a_max and the voltages per mm.  The
 * loss factors are analyze's own (modal strain energy, complex eigenvalue,
 * half-power). */
static int acld_report(void *state, hda_patch *pt, const hda_model *m, FILE *out, int json)
{
    acld_patch *a = pt->state;
    pz_patch *p = &a->pz;
    int rc = HDA_OK;
    if (a->has_sensor && p->prepared != m && (rc = pz_prepare(m, pt->method)))
        return rc;
    const int r = pt->target > 0 ? pt->target : 1;
    double f = 0, frac[4];
    if ((rc = layer_energies(a, m, r, &f, frac)))
        return rc;
    report_rc = HDA_OK;
    const char *face = p->act_face > 0 ? "top" : "bottom";
    const char *sensor = !a->has_sensor ? "none" : p->sen_face > 0 ? "top" : "bottom";
    if (json) {
        /* Each layer names its face; the loop's members (transducer,
         * controller, amplifier, poles, voltages) follow at the same level,
         * as piezo-ad gives them. */
        const char *sface = !a->has_sensor ? face : sensor;
        put(out, "\"face\": \"%s\", \"sensor_face\": \"%s\", \"energy_mode\": %d, "
                 "\"energy_mode_hz\": %.6g, \"layers\": [", face, sensor, r, f);
        fputs("{\"name\": \"viscoelastic\", \"material\": ", out);
        cld_json_string(out, a->core.mat->name);
        put(out, ", \"model\": \"%s\", \"thickness_m\": %.6g, \"width_m\": %.6g, \"mass_kg\": %.6g, "
                 "\"energy_fraction\": %.6g, \"face\": \"%s\"}", cld_model_name(a->core.mat->model),
            a->core.thickness, a->bc, a->mass_core, frac[0], face);
        fputs(", {\"name\": \"piezo-constraining\", \"material\": ", out);
        cld_json_string(out, p->tr.name);
        put(out, ", \"thickness_m\": %.6g, \"width_m\": %.6g, \"modulus_pa\": %.6g, "
                 "\"loss_factor\": %.6g, \"density_kg_per_m3\": %.6g, \"mass_kg\": %.6g, "
                 "\"energy_fraction\": %.6g, \"face\": \"%s\"}", a->hc, a->bc, creal(a->E_c),
            cimag(a->E_c) / creal(a->E_c), a->rho_c, a->mass_cons, frac[1], face);
        if (a->has_sensor) {
            /* The sensor is the whole transducer (ceramic and covers), as
             * piezo-ad reports its two. */
            put(out, ", {\"name\": \"piezo-sensor\", \"material\": \"%s\", \"thickness_m\": "
                     "%.6g, \"width_m\": %.6g, \"mass_kg\": %.6g, \"energy_fraction\": %.6g, "
                     "\"face\": \"%s\"}", p->tr.name, p->tr.thickness, p->tr.width,
                a->mass_sensor, frac[2], sface);
            if (a->layer_cover >= 0)
                put(out, ", {\"name\": \"sensor-cover\", \"material\": \"%s\", "
                         "\"thickness_m\": %.6g, \"width_m\": %.6g, \"energy_fraction\": %.6g, "
                         "\"face\": \"%s\"}", p->tr.name, p->tr.cover_thickness, p->tr.width,
                    frac[3], sface);
        }
        fputs("]", out);
        if (a->has_sensor) {
            fputs(", ", out);
            pz_patch_figures(p, m);
            if ((rc = pz_report(p, m, out, 1)))
                return rc;
        }
    } else {
        put(out, "  layers       %s face: core %s (%s) %.4g mm, %.3g g; constraining %s %.4g mm "
                 "(E %.4g GPa, eta %.3g), %.3g g; sensor %s", face, a->core.mat->name,
            cld_model_name(a->core.mat->model), 1e3 * a->core.thickness, 1e3 * a->mass_core,
            p->tr.name, 1e3 * a->hc, 1e-9 * creal(a->E_c), cimag(a->E_c) / creal(a->E_c),
            1e3 * a->mass_cons, sensor);
        if (a->has_sensor)
            put(out, ", %.3g g", 1e3 * a->mass_sensor);
        put(out, "\n  energies     mode %d (%.4g Hz) strain energy: viscoelastic %.3g%%, "
                 "piezo-constraining %.3g%%", r, f, 100 * frac[0], 100 * frac[1]);
        if (a->has_sensor)
            put(out, ", piezo-sensor %.3g%%", 100 * (frac[2] + frac[3]));
        fputc('\n', out);
        if (a->has_sensor) {
            pz_patch_figures(p, m);
            if ((rc = pz_report(p, m, out, 0)))
                return rc;
        } else {
            fputs("  control      none (sensor: none): a passive constrained layer\n", out);
        }
    }
    if (report_rc)
        return report_rc;
    return ferror(out) ? pz_host->error(HDA_EINPUT, "cannot write the acld report") : HDA_OK;
}

static int acld_retune(void *state, hda_patch *pt, const hda_model *m)
{
    const acld_patch *a = pt->state;
    return a->has_sensor ? pz_patch_retune(pt, m) : HDA_OK;
}

static int acld_tuning_gap(void *state, const hda_patch *pt, const hda_model *m, double *gap,
                           char *derived, size_t size)
{
    const acld_patch *a = pt->state;
    /* A patch with no sensor has no loop to tune: nothing to compare. */
    if (!a->has_sensor) {
        *gap = 0;
        snprintf(derived, size, "no loop");
        return HDA_OK;
    }
    return pz_patch_tuning_gap(pt, m, gap, derived, size);
}

static double acld_thickness(void *state, void *patch)
{
    const acld_patch *a = patch;
    const double sensor = a->has_sensor ? a->pz.glue + a->pz.tr.thickness : 0;
    return fmax(a->core.thickness + a->hc, sensor);
}

static int acld_describe(void *state, void *patch, char *buf, size_t len)
{
    const acld_patch *a = patch;
    const pz_ctrl *c = &a->pz.ctrl;
    if (!a->has_sensor)
        snprintf(buf, len, "%s core %.3g mm under %s, no loop", a->core.mat->name,
                 1e3 * a->core.thickness, a->pz.tr.name);
    else
        snprintf(buf, len, "%s core %.3g mm under %s, PPF mode %d: %.4g Hz, g %.4g, zeta %.3g",
                 a->core.mat->name, 1e3 * a->core.thickness, a->pz.tr.name, c->mode, c->fc, c->g,
                 c->zeta);
    return HDA_OK;
}

static double acld_a_max(void *state, void *patch)
{
    const acld_patch *a = patch;
    const pz_result *r = &a->pz.res;
    return a->has_sensor && isfinite(r->a_max) ? r->a_max : 0;
}

static double acld_gain_margin(void *state, void *patch)
{
    const acld_patch *a = patch;
    return a->has_sensor ? pz_patch_gain_margin(&a->pz) : 0;
}

/* The constraining layer's face (default top) and the sensor's (default
 * the other face; none with sensor: none), from the patch's config node. */
static int acld_faces(void *state, hda_node node, unsigned *faces)
{
    *faces = pz_pair_faces(node, face_of(node) < 0 ? HDA_FACE_BOTTOM : HDA_FACE_TOP);
    return HDA_OK;
}

static const hda_method method = {
    .abi = HDA_ABI_VERSION,
    .size = sizeof(hda_method),
    .name = "acld",
    .version = "0.1.0",
    .summary = "active constrained layer: viscoelastic core under a piezo constraining layer "
               "driven by PPF from a collocated sensor",
    .init = acld_init,
    .fini = acld_fini,
    .patch_parse = acld_parse,
    .patch_free = acld_free,
    .patch_fields = acld_fields,
    .patch_assemble = acld_assemble,
    .patch_write = acld_write,
    .patch_check = acld_check,
    .patch_report = acld_report,
    /* Its candidate slots write only their own patch (audit: rules/design.c). */
    .flags = HDA_METHOD_ACTIVE | HDA_METHOD_CONCURRENT,
    .patch_retune = acld_retune,
    .patch_thickness = acld_thickness,
    .patch_describe = acld_describe,
    .patch_a_max = acld_a_max,
    .patch_gain_margin = acld_gain_margin,
    .patch_faces = acld_faces,
    .patch_tuning_gap = acld_tuning_gap,
    .design_parse = acld_design_parse,
    .propose = acld_propose,
    .rule_kinds = acld_rule_kinds,
};

__attribute__((visibility("default"))) const hda_method *hda_plugin_entry(void);
HDA_PLUGIN_DECLARE("acld");
const hda_method *hda_plugin_entry(void) { return &method; }
