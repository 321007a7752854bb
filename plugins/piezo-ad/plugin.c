/* The piezo-ad method table: a collocated pair of piezo patches (actuator on
 * one face, sensor on the other) closed by a PPF controller through an
 * amplifier, as one loop of the core's Woodbury frequency response. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "piezo.h"

const hda_host *pz_host;

static int pz_init(const hda_host *host, void **state)
{
    /* Every slot up to term_constant is called; errmsg is read only
     * after a size check. */
    if (!host || host->abi != HDA_ABI_VERSION ||
        host->size < offsetof(hda_host, term_constant) + sizeof host->term_constant)
        return HDA_EPLUGIN;
    pz_host = host;
    pz_state *s;
    int rc = pz_state_new(&s);
    *state = rc ? NULL : s;
    return rc;
}

static void pz_fini(void *state) { pz_state_free(state); }

static int pz_parse(void *state, const hda_config *cfg, hda_node node, void **patch)
{
    pz_patch *p;
    int rc = pz_patch_parse(cfg, node, &p);
    *patch = rc ? NULL : p;
    return rc;
}

static void pz_free(void *state, void *patch) { pz_patch_free(patch); }

/* u_p = u_b - z_p w' needs no field of its own. */
static unsigned pz_fields(void *state, void *patch) { return 0; }

static int pz_assemble(void *state, hda_patch *pt, hda_build *b)
{
    pz_patch *p = pt->state;
    const hda_model *m = pz_host->build_model(b);
    const double hb = m->beam.thickness;
    pz_stack_build(&p->tr, p->act_face, hb, p->glue, &p->act);
    pz_stack_build(&p->tr, p->sen_face, hb, p->glue, &p->sen);
    p->E_ceramic = (1.0 + I * p->tr.loss_factor) / p->tr.s11;
    p->E_cover = p->tr.cover_modulus * (1.0 + I * p->tr.cover_loss);
    int la, ls, lc = -1, ta, ts, tc = -1, rc;
    const int cover = p->tr.cover_thickness > 0;
    if ((rc = pz_host->build_layer(b, "piezo-actuator", 0, &la)) ||
        (rc = pz_host->build_layer(b, "piezo-sensor", 0, &ls)) ||
        (cover && (rc = pz_host->build_layer(b, "cover", 0, &lc))) ||
        (rc = pz_host->build_term(b, la, pz_modulus_const, &p->E_ceramic, &ta)) ||
        (rc = pz_host->build_term(b, ls, pz_modulus_const, &p->E_ceramic, &ts)) ||
        (cover && (rc = pz_host->build_term(b, lc, pz_modulus_const, &p->E_cover, &tc))))
        return rc;
    double ma, ms;
    rc = pz_add_stack(b, pt, &p->act, ta, tc, &ma);
    if (!rc)
        rc = pz_add_stack(b, pt, &p->sen, ts, tc, &ms);
    if (rc)
        return rc;
    const double len = m->x[pt->e1] - m->x[pt->e0];
    if ((rc = pz_host->build_mass(b, (ma + ms) * len)))
        return rc;
    /* Actuator: f = B V with B = E_p d31 b_p [N_p(x2) - N_p(x1)]^T; sensor:
     * V_s = C u with C = E_p d31 b_p / C_p [N_p(x2) - N_p(x1)] (THEORY §5). */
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
        return pz_host->error(HDA_ENOMEM, "out of memory for the piezo loop vectors");
    }
    const double za = p->act.layer[p->act.ceramic].z, zs = p->sen.layer[p->sen.ceramic].z;
    pz_stretch_vector(m, pt->e0, pt->e1, za, p->act_force, B);
    pz_stretch_vector(m, pt->e0, pt->e1, zs, p->sen_volts, C);
    pz_stretch_vector(m, pt->e0, pt->e1, za, p->sen_volts, p->C_act);
    /* Until patch_check reads the target mode: a bending mode strains
     * opposite faces oppositely, so b_r c_r < 0 and the wiring inverts. */
    p->ctrl.polarity = p->act_face == p->sen_face ? 1 : -1;
    rc = pz_host->build_loop(b, B, C, pz_gain_fn, &p->ctrl);
    free(B);
    free(C);
    if (rc)
        return rc;
    p->loop = m->nloop - 1;
    p->prepared = NULL;
    /* The mode the patch damps is its controller's, unless the layout says. */
    if (pt->target == 0)
        pt->target = p->ctrl.mode;
    return HDA_OK;
}

static int pz_write(void *state, void *patch, FILE *out, int indent)
{
    const pz_patch *p = patch;
    const int w = indent;
    fprintf(out, "%*stransducer: %s\n", w, "", p->tr.name);
    fprintf(out, "%*sactuator: %s\n", w, "", p->act_face > 0 ? "top" : "bottom");
    fprintf(out, "%*ssensor: %s\n", w, "", p->sen_face > 0 ? "top" : "bottom");
    /* Every number in the unit it is held in and to 17 digits, so that the
     * layout reads back to the same doubles: the same loop, a_max and
     * margin. */
    if (p->glue != p->tr.glue)
        fprintf(out, "%*sglue: %.17g m\n", w, "", p->glue);
    pz_control_write(p, out, indent);
    return ferror(out) ? pz_host->error(HDA_EINPUT, "cannot write the piezo-ad layout") : HDA_OK;
}

static int pz_check(void *state, hda_patch *pt, const hda_model *m)
{
    pz_patch *p = pt->state;
    int rc = HDA_OK;
    if (p->prepared != m && (rc = pz_prepare(m, pt->method)))
        return rc;
    return pz_patch_status(pt);
}

static int pz_report_slot(void *state, hda_patch *pt, const hda_model *m, FILE *out, int json)
{
    pz_patch *p = pt->state;
    int rc = HDA_OK;
    if (p->prepared != m && (rc = pz_prepare(m, pt->method)))
        return rc;
    pz_patch_figures(p, m);
    if (json) {
        if ((rc = pz_layers_json(p, out)))
            return rc;
        fputs(", ", out);
    }
    return pz_report(p, m, out, json);
}

/* ---- Design slots (design.c) -------------------------------------------- */

static int pz_design_parse_slot(void *state, const hda_config *cfg, hda_node node)
{
    return pz_design_parse(state, cfg, node);
}

static double pz_budget_slot(void *state, const hda_config *cfg)
{
    return pz_budget_mass(state, cfg);
}

static int pz_propose_slot(void *state, const hda_rule_ctx *ctx, const hda_design_target *t,
                           hda_candidates *out)
{
    return pz_propose(state, ctx, t, out);
}

static int pz_retune_slot(void *state, hda_patch *pt, const hda_model *m)
{
    return pz_patch_retune(pt, m);
}

static int pz_tuning_gap_slot(void *state, const hda_patch *pt, const hda_model *m, double *gap,
                              char *derived, size_t size)
{
    return pz_patch_tuning_gap(pt, m, gap, derived, size);
}

static double pz_thickness_slot(void *state, void *patch) { return pz_patch_thickness(patch); }

static int pz_describe_slot(void *state, void *patch, char *buf, size_t len)
{
    return pz_patch_describe(patch, buf, len);
}

static double pz_a_max_slot(void *state, void *patch) { return pz_patch_a_max(patch); }

/* The loop's gain margin from the last check (pz_patch_gain_margin). */
static double pz_gain_margin_slot(void *state, void *patch)
{
    return pz_patch_gain_margin(patch);
}

/* The faces of the actuator (default top) and of the sensor (default the
 * other face, as parsing reads it): a pair covers both. */
static int pz_faces_slot(void *state, hda_node node, unsigned *faces)
{
    const char *a = pz_host->node_scalar(pz_host->node_get(node, "actuator"));
    *faces = pz_pair_faces(node, a && !strcmp(a, "bottom") ? HDA_FACE_BOTTOM : HDA_FACE_TOP);
    return HDA_OK;
}

static const hda_method method = {
    .abi = HDA_ABI_VERSION,
    .size = sizeof(hda_method),
    .name = "piezo-ad",
    .version = "0.1.0",
    .summary = "active damping: collocated piezo patch pair with PPF control, amplifier limits, "
               "tuning and saturation",
    .init = pz_init,
    .fini = pz_fini,
    .patch_parse = pz_parse,
    .patch_free = pz_free,
    .patch_fields = pz_fields,
    .patch_assemble = pz_assemble,
    .patch_write = pz_write,
    .patch_check = pz_check,
    .patch_report = pz_report_slot,
    /* Its candidate slots write only their own patch (audit: rules/design.c). */
    .flags = HDA_METHOD_ACTIVE | HDA_METHOD_CONCURRENT,
    .design_parse = pz_design_parse_slot,
    .budget_mass = pz_budget_slot,
    .propose = pz_propose_slot,
    .rule_kinds = pz_rule_kinds,
    .patch_retune = pz_retune_slot,
    .patch_thickness = pz_thickness_slot,
    .patch_describe = pz_describe_slot,
    .patch_a_max = pz_a_max_slot,
    .patch_gain_margin = pz_gain_margin_slot,
    .patch_faces = pz_faces_slot,
    .patch_tuning_gap = pz_tuning_gap_slot,
};

__attribute__((visibility("default"))) const hda_method *hda_plugin_entry(void);
HDA_PLUGIN_DECLARE("piezo-ad");
const hda_method *hda_plugin_entry(void) { return &method; }
