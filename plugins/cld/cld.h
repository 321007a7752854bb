/* Private declarations of the CLD plugin: the Mead-Markus sandwich section,
 * its element matrices and the parsed patch (not installed). */
#ifndef HDA_CLD_H
#define HDA_CLD_H

#include "hda/error.h"
#include "hda/plugin.h"
#include "hda/sweep.h"

#include "../sandwich/sandwich.h"

/* The node fields that carry the constraining layer's axial displacement,
 * reserved through the host at init (cld_state.uc_field).  A patch on the
 * top face uses CLD_UC_TOP; a second top patch that touches the first at a
 * node takes CLD_UC_TOP_ALT so that the two layers are not joined at the
 * shared node; the bottom face has its own pair, so a top and a bottom patch
 * over the same elements stay independent. */
enum { CLD_UC_TOP = 0, CLD_UC_TOP_ALT, CLD_UC_BOTTOM, CLD_UC_BOTTOM_ALT, CLD_NUC };

/* A parsed `method: cld` patch; freed by the plugin's patch_free. */
typedef struct cld_patch {
    const hda_host *host;
    hda_node node;            /* the patch mapping, for messages */
    cld_layer_spec core, constraining;
    int face;                 /* +1 top, -1 bottom */
    double width;             /* m */
    int width_given;
    int field;                /* node field of u_c (one of CLD_F_UC_*) */
    cld_modulus core_mod, cons_mod;
    int layer_v, layer_c;     /* model layers, set at assembly (-1 before) */
} cld_patch;


/* design.methods.cld as parsed (defaults when absent). */
typedef struct cld_design_opts {
    const hda_config *cfg;   /* the config it was parsed from; NULL before */
    hda_node node;           /* design.methods.cld (may be absent) */
    int ncore, ncons;
    cld_choice *core, *cons; /* malloc'ed, freed by cld_design_clear */
    int face;                /* +1 top, -1 bottom */
    double width;            /* m */
    int width_given;
} cld_design_opts;

/* The plugin's state: the host and the design options. */
typedef struct cld_state {
    const hda_host *host;
    cld_design_opts design;
    int uc_field[CLD_NUC]; /* the fields of the CLD_UC_* roles */
} cld_state;

/* From cld.c: the patch destructor. */
CLD_INTERNAL void cld_patch_free(void *state, void *patch);

/* From cld_sweep.c: the analysis-layer slots of the method table. */
CLD_INTERNAL extern const hda_patch_param cld_patch_params[];
CLD_INTERNAL int cld_patch_faces(void *state, hda_node node, unsigned *faces);

/* From cld_design.c: the design slots of the method table. */
CLD_INTERNAL int cld_design_parse(void *state, const hda_config *cfg, hda_node node);
CLD_INTERNAL void cld_design_clear(cld_design_opts *o);
CLD_INTERNAL int cld_design_propose(void *state, const hda_rule_ctx *ctx,
                                    const hda_design_target *target, hda_candidates *out);
CLD_INTERNAL extern const hda_rule_kind cld_rule_kinds[];
CLD_INTERNAL double cld_patch_thickness(void *state, void *patch);
CLD_INTERNAL int cld_patch_describe(void *state, void *patch, char *buf, size_t len);

#endif
