/* Private declarations of the acld plugin: an active constrained layer (THEORY
 * §11), a Mead-Markus sandwich whose constraining layer is a piezo actuator,
 * with a collocated piezo sensor and the shared PPF loop. */
#ifndef ACLD_H
#define ACLD_H

#include "../active/active.h"
#include "../sandwich/sandwich.h"

#define ACLD_API __attribute__((visibility("hidden")))

/* Roles of the node fields that carry the piezoelectric constraining
 * layer's axial displacement u_p, one per face, reserved through the host
 * at init (acld_state.up_field): fields are never shared between plugins,
 * so an acld and a cld patch never share a constraining layer. */
enum { ACLD_UP_TOP = 0, ACLD_UP_BOTTOM, ACLD_NUP }; /* ABI 2: reserved via the host */

/* Separations below this (x/L) count as one node (the core's mesher merges
 * break points that close). */
#define ACLD_TOUCH 1e-9

/* design.methods.acld as parsed (design.c): the active block's transducers,
 * amplifier and max_shift, and the cores with their thicknesses. */
typedef struct acld_design {
    const hda_config *cfg; /* the config it was parsed from; NULL before */
    pz_state pz;
    int ncore;
    cld_choice *core;      /* malloc'ed, freed by acld_design_clear */
} acld_design;

/* The plugin's state: the fields of the ACLD_UP_* roles and the design block. */
typedef struct acld_state {
    int up_field[ACLD_NUP];
    acld_design design;
} acld_state;

/* A parsed acld patch.  pz comes first: the shared checks (check.c) read
 * every patch of the method as a pz_patch, its act_face being the
 * constraining layer's face and its sen_face the sensor's (0: no sensor). */
typedef struct acld_patch {
    pz_patch pz;
    int plain;                 /* a piezo layer given by its properties, not a transducer */
    int has_sensor;            /* sensor: none makes the patch passive (no loop) */
    int glue_given;
    cld_layer_spec core;
    cld_modulus core_mod;
    int field;                 /* node field of u_p: up_field[ACLD_UP_TOP or _BOTTOM] */
    /* The constraining layer as the sandwich sees it (acld_constraining). */
    double hc, bc, rho_c;      /* thickness, width, density */
    double complex E_c;        /* E (1 + i eta), the covers' stiffness smeared in */
    /* set at assembly */
    int layer_v, layer_p, layer_s, layer_cover;
    double mass_core, mass_cons, mass_sensor; /* kg */
} acld_patch;

/* The homogeneous layer (thickness, width, complex modulus and density) with
 * the extension stiffness and mass per length of transducer tr's ceramic and
 * covers: the constraining layer of the sandwich.  For a bare ceramic it is
 * the ceramic itself. */
ACLD_API void acld_constraining(const pz_transducer *tr, double *hc, double *bc,
                                double complex *E, double *rho);

/* From acld.c: the patch destructor. */
ACLD_API void acld_free(void *state, void *patch);

/* From design.c: the design slots of the method table. */
ACLD_API int acld_design_parse(void *state, const hda_config *cfg, hda_node node);
ACLD_API void acld_design_clear(acld_design *d);
ACLD_API int acld_propose(void *state, const hda_rule_ctx *ctx, const hda_design_target *t,
                          hda_candidates *out);
extern ACLD_API const hda_rule_kind acld_rule_kinds[];

#endif
