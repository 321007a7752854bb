/* Reading and validating a piezo-ad patch block: the transducer it names,
 * the faces of the pair, controller and amplifier. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "piezo.h"

int pz_patch_parse(const hda_config *cfg, hda_node node, pz_patch **out)
{
    /* method, span and target belong to the core. */
    static const char *const keys[] = {"method", "span", "target", "transducer", "actuator",
                                       "sensor", "glue", "controller", "amplifier", NULL};
    const hda_host *h = pz_host;
    *out = NULL;
    pz_patch *p = calloc(1, sizeof *p);
    if (!p)
        return h->error(HDA_ENOMEM, "out of memory reading a piezo-ad patch");
    p->method = "piezo-ad";
    p->node = node;
    p->loop = -1;
    p->act_face = 1;
    p->sen_face = 0;
    const char *name = NULL;
    int rc;
    if ((rc = h->node_check_keys(node, keys)) ||
        (rc = h->cfg_string(node, "transducer", HDA_REQUIRED, &name)))
        goto fail;
    hda_node e = h->library_transducer(cfg ? cfg->lib : NULL, name);
    if (h->node_kind(e) == HDA_NODE_NONE) {
        rc = h->node_error(h->node_get(node, "transducer"), "unknown transducer '%s'; known: %s",
                           name, h->library_transducer_names(cfg ? cfg->lib : NULL));
        goto fail;
    }
    if ((rc = pz_transducer_read(e, name, &p->tr)))
        goto fail;
    p->glue = p->tr.glue;
    if ((rc = pz_read_face(node, "actuator", &p->act_face)) ||
        (rc = pz_read_face(node, "sensor", &p->sen_face)) ||
        (rc = h->cfg_number_in(node, "glue", HDA_RANGE_GLUE, HDA_NONNEG, &p->glue)))
        goto fail;
    if (p->sen_face == 0)
        p->sen_face = -p->act_face;
    if (p->sen_face == p->act_face) {
        rc = h->node_error(h->node_get(node, "sensor"),
                           "the sensor must be on the face opposite the actuator (a collocated "
                           "pair, paper Fig. 7): actuator is %s",
                           p->act_face > 0 ? "top" : "bottom");
        goto fail;
    }
    if ((rc = pz_controller_read(node, "piezo-ad", p)) || (rc = pz_amplifier_read(node, p)))
        goto fail;
    if (cfg && p->tr.width > cfg->beam.width * (1 + 1e-9)) {
        rc = h->node_error(h->node_get(node, "transducer"), "transducer '%s' is %g mm wide, "
                           "wider than the %g mm beam", name, 1e3 * p->tr.width,
                           1e3 * cfg->beam.width);
        goto fail;
    }
    const double *span = pz_patch_span(cfg, node);
    if (span && cfg) {
        const double len = (span[1] - span[0]) * cfg->beam.length;
        const double d = (len - p->tr.length) / p->tr.length;
        if (fabs(d) > 0.1)
            h->warn("%s: piezo-ad span is %.1f mm but transducer '%s' is %.1f mm long (%+.0f%%); "
                    "the model spreads the transducer over the span", node.path, 1e3 * len,
                    name, 1e3 * p->tr.length, 100 * d);
    }
    p->given = p->ctrl;
    *out = p;
    return HDA_OK;
fail:
    free(p);
    return rc;
}

void pz_patch_free(pz_patch *p)
{
    if (!p)
        return;
    pz_patch_clear(p);
    free(p);
}
