/* Private declarations of the CLD plugin: the Mead-Markus sandwich section,
 * its element matrices and the parsed patch (not installed). */
#ifndef HDA_CLD_H
#define HDA_CLD_H

#include "hda/error.h"
#include "hda/plugin.h"
#include "hda/sweep.h"

/* Functions shared between the plugin's files but not exported from the
 * shared object (the host looks up hda_plugin_entry only). */
#define CLD_INTERNAL __attribute__((visibility("hidden")))

/* The node fields that carry the constraining layer's axial displacement,
 * reserved through the host at init (cld_state.uc_field).  A patch on the
 * top face uses CLD_UC_TOP; a second top patch that touches the first at a
 * node takes CLD_UC_TOP_ALT so that the two layers are not joined at the
 * shared node; the bottom face has its own pair, so a top and a bottom patch
 * over the same elements stay independent. */
enum { CLD_UC_TOP = 0, CLD_UC_TOP_ALT, CLD_UC_BOTTOM, CLD_UC_BOTTOM_ALT, CLD_NUC };

/* Local element size of the CLD element: w1 theta1 w2 theta2, u_b1 u_b2,
 * u_c1 u_c2 (the ordering of hda_local_size(), whichever field holds u_c,
 * since every u_c field comes after HDA_F_UB). */
#define CLD_NLOCAL 8

/* Cross-section of a CLD-covered element (SI units). */
typedef struct cld_section {
    double hb;    /* base beam thickness */
    double hv;    /* viscoelastic core thickness */
    double hc;    /* constraining layer thickness */
    double bc;    /* patch width (core and constraining layer) */
    double rho_v; /* core density */
    double rho_c; /* constraining layer density */
    int face;     /* +1: top (+z) face, -1: bottom face */
} cld_section;

/* Fills the unit-modulus stiffness matrices and the mass matrix of one CLD
 * element of length l, each CLD_NLOCAL x CLD_NLOCAL, row-major, local order
 * w1 theta1 w2 theta2 ub1 ub2 uc1 uc2:
 *   Sv  multiplies the core's G*(f, T): shear of the core and its own bending;
 *   Sc  multiplies the constraining layer's E_c(1 + i eta_c);
 *   M   is the mass of core and constraining layer (the base's is the core's).
 * Any of the three may be NULL. */
CLD_INTERNAL void cld_element(const cld_section *s, double l, double *Sv, double *Sc,
                              double *M);

/* Mass per unit length of the patch's two layers, kg/m. */
CLD_INTERNAL double cld_section_mass_per_length(const cld_section *s);

/* Modulus callback data of one stiffness term. */
typedef struct cld_modulus {
    const hda_host *host;
    const hda_material *mat;
    hda_node node; /* the `material:` value, for messages */
} cld_modulus;

/* One layer of the patch as parsed from the config. */
typedef struct cld_layer_spec {
    const hda_material *mat; /* owned by the config's library */
    double thickness;        /* m */
    int inline_material;     /* given as a mapping rather than a library name */
} cld_layer_spec;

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

/* Whether the host table is long enough to hold slot and the slot is set (a
 * host built before the slot was appended lacks it). */
#define HOST_HAS(h, slot)                                                               \
    ((h)->size >= offsetof(hda_host, slot) + sizeof((h)->slot) && (h)->slot != NULL)

/* One material `hda design` may use for a layer, with its thicknesses. */
typedef struct cld_choice {
    const hda_material *mat; /* owned by the config's library */
    hda_node node;           /* the entry that named it; absent for a default */
    int inline_material;
    int nthickness;
    double *thickness;       /* nthickness, m; malloc'ed, freed by cld_design_clear */
} cld_choice;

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

/* From cld.c: the modulus callback of a layer's stiffness term, the patch
 * destructor, and the frequency patch parsing checks a core at. */
CLD_INTERNAL int cld_modulus_fn(void *data, double f_hz, double temp_k, double complex *out);
CLD_INTERNAL void cld_patch_free(void *state, void *patch);
CLD_INTERNAL double cld_band_centre(const hda_config *cfg);
CLD_INTERNAL void cld_reason(const hda_host *h, const hda_material *mt, double T, char *why,
                             size_t len);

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
