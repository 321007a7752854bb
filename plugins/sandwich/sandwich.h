/* The Mead-Markus sandwich the cld and acld plugins share (libhda-sandwich.a,
 * linked into both, not installed): the section, its element matrices, the
 * layer blocks and their moduli. */
#ifndef HDA_SANDWICH_H
#define HDA_SANDWICH_H

#include <complex.h>
#include <stddef.h>
#include <stdio.h>
#include "hda/error.h"
#include "hda/plugin.h"

/* Functions shared between the plugins' files but not exported from their
 * shared objects (the host looks up hda_plugin_entry only). */
#define CLD_INTERNAL __attribute__((visibility("hidden")))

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

/* Whether the host table is long enough to hold slot and the slot is set (a
 * host built before the slot was appended lacks it). */
#define HOST_HAS(h, slot)                                                               \
    ((h)->size >= offsetof(hda_host, slot) + sizeof((h)->slot) && (h)->slot != NULL)

/* Reads a layer block {material, thickness} at key of the patch node into
 * spec and mod; viscoelastic selects which kind of material is accepted.
 * Returns HDA_OK or HDA_EINPUT (message located at the offending node). */
CLD_INTERNAL int cld_layer_parse(const hda_host *h, const hda_config *cfg, hda_node patch,
                                 const char *key, int viscoelastic, cld_layer_spec *spec,
                                 cld_modulus *mod);
/* HDA_OK when the core's modulus is defined, with G' > 0 and G'' >= 0, at the
 * analysis temperature and the band's centre; else HDA_EINPUT at its node. */
CLD_INTERNAL int cld_core_check(const hda_host *h, const hda_config *cfg,
                                const cld_layer_spec *core, const cld_modulus *core_mod);
/* The modulus callback of a layer's stiffness term (data: a cld_modulus),
 * the frequency patch parsing checks a core at, and why material mt could not
 * be evaluated at temperature T. */
CLD_INTERNAL int cld_modulus_fn(void *data, double f_hz, double temp_k, double complex *out);
CLD_INTERNAL double cld_band_centre(const hda_config *cfg);
CLD_INTERNAL void cld_reason(const hda_host *h, const hda_material *mt, double T, char *why,
                             size_t len);
/* Writes a length in mm (the unit configs use for layers); a layer block at
 * key: flow style {material, thickness} for a library material, block style
 * with the material written out for an inline one (so that a written layout
 * reads back to the same layer). */
CLD_INTERNAL void cld_put_mm(FILE *out, double m);
CLD_INTERNAL void cld_put_layer(FILE *out, const char *key, const cld_layer_spec *l, int ind);
/* Writes s as a JSON string literal; the name of a material model for
 * reports (a static string). */
CLD_INTERNAL void cld_json_string(FILE *out, const char *s);
CLD_INTERNAL const char *cld_model_name(hda_ve_model m);

/* One material `hda design` may use for a layer, with its thicknesses. */
typedef struct cld_choice {
    const hda_material *mat; /* owned by the config's library */
    hda_node node;           /* the entry that named it; absent for a default */
    int inline_material;
    int nthickness;
    double *thickness;       /* nthickness, m; malloc'ed, freed by cld_design_clear */
} cld_choice;

/* Appends a zeroed choice to *arr (count *n); NULL when out of memory. */
CLD_INTERNAL cld_choice *cld_push_choice(cld_choice **arr, int *n);
/* Gives c room for n thicknesses (n >= 1); HDA_OK or HDA_ENOMEM. */
CLD_INTERNAL int cld_choice_room(const hda_host *h, const char *method, cld_choice *c, int n);
/* Frees n choices and their thickness lists. */
CLD_INTERNAL void cld_choices_free(cld_choice *c, int n);
/* The length of the list at key of map n (1 for a scalar, 0 when absent):
 * the room a list of numbers needs. */
CLD_INTERNAL int cld_list_len(const hda_host *h, hda_node n, const char *key);
/* A library material by name for a default choice of method's design
 * block; at locates the message (the block, or where it would have been). */
CLD_INTERNAL int cld_default_material(const hda_host *h, const hda_config *cfg,
                                      const char *method, hda_node at, const char *name,
                                      int viscoelastic, const hda_material **out);
/* Reads the cores (library names or inline materials; absent: the paper's
 * Table 2 cores) and core_thickness (for every core; absent: each core's
 * library thicknesses) of design block `block` of method, present when the
 * block is given, appending to *core (count *ncore; the caller frees them
 * with cld_choices_free, also on failure).  Every core must have data at the
 * analysis temperature.  HDA_OK, HDA_EINPUT located, or HDA_ENOMEM. */
CLD_INTERNAL int cld_cores_parse(const hda_host *h, const hda_config *cfg, const char *method,
                                 hda_node block, int present, cld_choice **core, int *ncore);
/* The core's G' (Pa) at f and T; 0 when the material has no data there. */
CLD_INTERNAL double cld_storage_modulus(const hda_host *h, const hda_material *m, double f,
                                        double T);

#endif
