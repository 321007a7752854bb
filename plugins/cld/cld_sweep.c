/* What the cld method tells the core's analysis layer: the parameters a
 * sweep may vary, and the face a patch covers in drawings. */
#include <string.h>
#include "cld.h"

/* A thickness is read as a layer's is in a config (HDA_RANGE_THICKNESS). */
const hda_patch_param cld_patch_params[] = {
    {"thickness", "core", "core.thickness", "core layer thickness", 0, HDA_RANGE_THICKNESS,
     "a layer thickness", "m", "mm", 1e3, "0.5 mm"},
    {"thickness", "constraining", "constraining.thickness", "constraining layer thickness", 0,
     HDA_RANGE_THICKNESS, "a layer thickness", "m", "mm", 1e3, "0.5 mm"},
    {"core", NULL, "core.material", "core material", 1, {HDA_DIM_NONE, 0, 0, "core material"},
     "a core material", "", "", 1, "ISD112,C-1002-01"},
    {NULL, NULL, NULL, NULL, 0, {HDA_DIM_NONE, 0, 0, NULL}, NULL, NULL, NULL, 0, NULL},
};

int cld_patch_faces(void *state, hda_node node, unsigned *faces)
{
    const hda_host *h = ((cld_state *)state)->host;
    const char *s = h->node_scalar(h->node_get(node, "face"));
    /* The default face is the top one, as cld_patch_parse reads it. */
    *faces = s && !strcmp(s, "bottom") ? 2u : 1u;
    return HDA_OK;
}
