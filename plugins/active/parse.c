/* The readers both active plugins' patch blocks share: faces, booleans, the
 * transducer entry, the controller and the amplifier, every key checked and
 * every error located at file:line:column. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "active.h"

int pz_read_bool(hda_node map, const char *key, int *out)
{
    hda_node n = pz_host->node_get(map, key);
    if (pz_host->node_kind(n) == HDA_NODE_NONE)
        return HDA_OK;
    const char *s = pz_host->node_scalar(n);
    static const char *const yes[] = {"true", "True", "TRUE", "yes", "Yes", "on", "On"};
    static const char *const no[] = {"false", "False", "FALSE", "no", "No", "off", "Off"};
    for (size_t k = 0; s && k < sizeof yes / sizeof *yes; k++) {
        if (!strcmp(s, yes[k])) {
            *out = 1;
            return HDA_OK;
        }
        if (!strcmp(s, no[k])) {
            *out = 0;
            return HDA_OK;
        }
    }
    return pz_host->node_error(n, "expected true or false");
}

int pz_read_face(hda_node map, const char *key, int *out)
{
    hda_node n = pz_host->node_get(map, key);
    if (pz_host->node_kind(n) == HDA_NODE_NONE)
        return HDA_OK;
    const char *s = pz_host->node_scalar(n);
    if (s && !strcmp(s, "top"))
        *out = 1;
    else if (s && !strcmp(s, "bottom"))
        *out = -1;
    else
        return pz_host->node_error(n, "expected 'top' or 'bottom' (the face of the beam the "
                                      "layer is bonded to)");
    return HDA_OK;
}

unsigned pz_pair_faces(hda_node map, unsigned act)
{
    const char *s = pz_host->node_scalar(pz_host->node_get(map, "sensor"));
    const unsigned sen = s && !strcmp(s, "none")     ? 0
                         : s && !strcmp(s, "bottom") ? HDA_FACE_BOTTOM
                         : s && !strcmp(s, "top")    ? HDA_FACE_TOP
                                                     : (HDA_FACE_TOP | HDA_FACE_BOTTOM) & ~act;
    return act | sen;
}

int pz_transducer_read(hda_node e, const char *name, pz_transducer *tr)
{
    static const char *const keys[] = {"source", "length", "width", "thickness", "ceramic",
                                       "cover", "capacitance", "v_max", "v_max_optimised",
                                       "glue", NULL};
    static const char *const ckeys[] = {"length", "width", "thickness", "d31", "s11",
                                        "density", "k31", "g31", "loss_factor", NULL};
    static const char *const vkeys[] = {"thickness", "youngs_modulus", "density",
                                        "loss_factor", NULL};
    const hda_host *h = pz_host;
    const unsigned R = HDA_REQUIRED | HDA_POSITIVE;
    memset(tr, 0, sizeof *tr);
    snprintf(tr->name, sizeof tr->name, "%s", name);
    int rc;
    if ((rc = h->node_check_keys(e, keys)) ||
        (rc = h->cfg_number_in(e, "length", HDA_RANGE_LENGTH, R, &tr->length)) ||
        (rc = h->cfg_number_in(e, "width", HDA_RANGE_WIDTH, R, &tr->width)) ||
        (rc = h->cfg_number_in(e, "thickness", HDA_RANGE_THICKNESS, R, &tr->thickness)) ||
        (rc = h->cfg_number_in(e, "capacitance", HDA_RANGE_CAPACITANCE, R, &tr->capacitance)) ||
        (rc = h->cfg_number_in(e, "v_max", HDA_RANGE_VOLTAGE, R, &tr->v_max)) ||
        (rc = h->cfg_number_in(e, "v_max_optimised", HDA_RANGE_VOLTAGE, HDA_POSITIVE,
                               &tr->v_max_optimised)) ||
        (rc = h->cfg_number_in(e, "glue", HDA_RANGE_GLUE, HDA_NONNEG, &tr->glue)))
        return rc;
    hda_node c = h->node_get(e, "ceramic");
    if (h->node_kind(c) == HDA_NODE_NONE)
        return h->node_error(e, "transducer '%s' has no 'ceramic' block (length, width, "
                                "thickness, d31, s11, density)", name);
    /* d31 and g31 are negative for the usual poling; their ranges bound the
     * magnitude, so that a zero d31 (a ceramic that neither actuates nor
     * senses) is refused too. */
    if ((rc = h->node_check_keys(c, ckeys)) ||
        (rc = h->cfg_number_in(c, "length", HDA_RANGE_LENGTH, R, &tr->c_length)) ||
        (rc = h->cfg_number_in(c, "width", HDA_RANGE_WIDTH, R, &tr->c_width)) ||
        (rc = h->cfg_number_in(c, "thickness", HDA_RANGE_THICKNESS, R, &tr->c_thickness)) ||
        (rc = h->cfg_number_in(c, "d31", HDA_RANGE_D31, HDA_REQUIRED | HDA_MAGNITUDE,
                               &tr->d31)) ||
        (rc = h->cfg_number_in(c, "s11", HDA_RANGE_S11, R, &tr->s11)) ||
        (rc = h->cfg_number_in(c, "density", HDA_RANGE_DENSITY, R, &tr->density)) ||
        (rc = h->cfg_number(c, "k31", HDA_DIM_NONE, HDA_FRACTION, &tr->k31)) ||
        (rc = h->cfg_number_in(c, "g31", HDA_RANGE_G31, HDA_MAGNITUDE, &tr->g31)) ||
        (rc = h->cfg_number_in(c, "loss_factor", HDA_RANGE_LOSS_FACTOR, HDA_NONNEG,
                               &tr->loss_factor)))
        return rc;
    hda_node v = h->node_get(e, "cover");
    if (h->node_kind(v) != HDA_NODE_NONE &&
        ((rc = h->node_check_keys(v, vkeys)) ||
         (rc = h->cfg_number_in(v, "thickness", HDA_RANGE_THICKNESS, R, &tr->cover_thickness)) ||
         (rc = h->cfg_number_in(v, "youngs_modulus", HDA_RANGE_YOUNGS_MODULUS, R,
                                &tr->cover_modulus)) ||
         (rc = h->cfg_number_in(v, "density", HDA_RANGE_DENSITY, R, &tr->cover_density)) ||
         (rc = h->cfg_number_in(v, "loss_factor", HDA_RANGE_LOSS_FACTOR, HDA_NONNEG,
                                &tr->cover_loss))))
        return rc;
    if (tr->c_length > tr->length * (1 + 1e-9) || tr->c_width > tr->width * (1 + 1e-9))
        return h->node_error(c, "the ceramic (%g x %g mm) is larger than the transducer "
                                "(%g x %g mm)", 1e3 * tr->c_length, 1e3 * tr->c_width,
                             1e3 * tr->length, 1e3 * tr->width);
    const double stack = tr->c_thickness + 2 * tr->cover_thickness;
    if (fabs(stack - tr->thickness) > 0.05 * tr->thickness)
        return h->node_error(h->node_get(e, "thickness"),
                             "thickness %g mm does not match the ceramic plus two covers "
                             "(%g mm)", 1e3 * tr->thickness, 1e3 * stack);
    return HDA_OK;
}

const double *pz_patch_span(const hda_config *cfg, hda_node node)
{
    for (int i = 0; cfg && i < cfg->npatch; i++)
        if (cfg->patch[i].node.doc == node.doc && cfg->patch[i].node.id == node.id)
            return cfg->patch[i].span;
    return NULL;
}

int pz_controller_read(hda_node node, const char *method, pz_patch *p)
{
    static const char *const keys[] = {"law", "mode", "cutoff", "gain", "damping", "tune",
                                       "max_shift", NULL};
    const hda_host *h = pz_host;
    hda_node c = h->node_get(node, "controller");
    if (h->node_kind(c) == HDA_NODE_NONE)
        return h->node_error(node, "%s %s patch needs a 'controller' block, e.g. "
                                   "{law: ppf, mode: 1, cutoff: 23.8 Hz, gain: 4, damping: 0.3} "
                                   "or {law: ppf, mode: 1, tune: true}",
                                   strchr("aeiou", method[0]) ? "an" : "a", method);
    int rc = h->node_check_keys(c, keys);
    if (rc)
        return rc;
    const char *law = "ppf";
    if ((rc = h->cfg_string(c, "law", 0, &law)))
        return rc;
    if (strcmp(law, "ppf") != 0)
        return h->node_error(h->node_get(c, "law"), "unknown control law '%s'; %s "
                                                    "knows: ppf", law, method);
    long mode = 0;
    if ((rc = h->cfg_int(c, "mode", HDA_REQUIRED | HDA_POSITIVE, &mode)))
        return rc;
    if (mode > HDA_MAX_TARGETS)
        return h->node_error(h->node_get(c, "mode"), "mode %ld is beyond the %d modes hda "
                                                     "targets", mode, HDA_MAX_TARGETS);
    p->ctrl.mode = (int)mode;
    if ((rc = pz_read_bool(c, "tune", &p->tune)))
        return rc;
    const unsigned need = p->tune ? HDA_POSITIVE : HDA_REQUIRED | HDA_POSITIVE;
    double fc = 0;
    p->shift_bound = PZ_SHIFT_BOUND;
    /* A PPF damping ratio lies about 0.05 to 1; beyond 10 it is no filter. */
    const hda_range damping = {HDA_DIM_NONE, 0, 10, "PPF damping ratio"};
    if ((rc = h->cfg_number_in(c, "cutoff", HDA_RANGE_FREQUENCY, need, &fc)) ||
        (rc = h->cfg_number_in(c, "gain", HDA_RANGE_GAIN, need, &p->ctrl.g)) ||
        (rc = h->cfg_number_in(c, "damping", damping, need, &p->ctrl.zeta)) ||
        (rc = h->cfg_number(c, "max_shift", HDA_DIM_NONE, HDA_POSITIVE, &p->shift_bound)))
        return rc;
    if (p->shift_bound >= 1)
        return h->node_error(h->node_get(c, "max_shift"), "max_shift is a fraction of the "
                                                          "target frequency, below 1");
    p->has_cutoff = fc > 0;
    p->has_gain = p->ctrl.g > 0;
    p->has_damping = p->ctrl.zeta > 0;
    p->ctrl.fc = fc;
    p->ctrl.polarity = 1;
    return HDA_OK;
}

int pz_amp_read(hda_node n, pz_amp *a)
{
    static const char *const keys[] = {"gain", "bandwidth", "order", "v_max", "delay", NULL};
    const hda_host *h = pz_host;
    long order = a->order;
    int rc;
    if ((rc = h->node_check_keys(n, keys)) ||
        (rc = h->cfg_number_in(n, "gain", HDA_RANGE_GAIN, HDA_POSITIVE, &a->gain)) ||
        (rc = h->cfg_number_in(n, "bandwidth", HDA_RANGE_FREQUENCY, HDA_POSITIVE,
                               &a->bandwidth)) ||
        (rc = h->cfg_int(n, "order", HDA_POSITIVE, &order)) ||
        (rc = h->cfg_number_in(n, "v_max", HDA_RANGE_VOLTAGE, HDA_POSITIVE, &a->v_max)) ||
        (rc = h->cfg_number_in(n, "delay", HDA_RANGE_DELAY, HDA_NONNEG, &a->delay)))
        return rc;
    if (order > 8)
        return h->node_error(h->node_get(n, "order"), "a low-pass order of %ld is not an "
                                                      "amplifier model (expected 1 to 8)", order);
    a->order = (int)order;
    return HDA_OK;
}

int pz_amplifier_read(hda_node node, pz_patch *p)
{
    pz_amp *a = &p->ctrl.amp;
    a->gain = 1;
    a->bandwidth = 0;
    a->order = 1;
    a->v_max = p->tr.v_max;
    a->delay = 0;
    hda_node n = pz_host->node_get(node, "amplifier");
    if (pz_host->node_kind(n) == HDA_NODE_NONE)
        return HDA_OK;
    return pz_amp_read(n, a);
}

void pz_patch_clear(pz_patch *p)
{
    free(p->C_act);
    p->C_act = NULL;
}

void pz_control_write(const pz_patch *p, FILE *out, int indent)
{
    const pz_ctrl *c = &p->ctrl;
    const int w = indent;
    /* The settings in use: tuned and saturation-limited values once
     * patch_check ran, so that a layout reproduces the design. */
    fprintf(out, "%*scontroller: {law: ppf, mode: %d, cutoff: %.17g Hz, gain: %.17g, "
            "damping: %.17g", w, "", c->mode, c->fc, c->g, c->zeta);
    if (p->shift_bound != PZ_SHIFT_BOUND)
        fprintf(out, ", max_shift: %.17g", p->shift_bound);
    fputs("}\n", out);
    fprintf(out, "%*samplifier: {gain: %.17g", w, "", c->amp.gain);
    if (c->amp.bandwidth > 0)
        fprintf(out, ", bandwidth: %.17g Hz, order: %d", c->amp.bandwidth, c->amp.order);
    fprintf(out, ", v_max: %.17g V, delay: %.17g s}\n", c->amp.v_max, c->amp.delay);
}
