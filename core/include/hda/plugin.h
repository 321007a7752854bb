/* The plugin ABI: the table a damping method exports, the host services handed
 * to it, and the loader that finds and checks plugins. */
#ifndef HDA_PLUGIN_H
#define HDA_PLUGIN_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include "hda/error.h"
#include "hda/config.h"
#include "hda/model.h"
#include "hda/analysis.h"
#include "hda/design.h"
#include "hda/print.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Raised whenever hda_method, hda_host or a struct they hand over changes
 * incompatibly: tests/abi/check.py compares every public struct with
 * tests/abi/layout.txt and fails when one changed under the same number.
 * Tables only grow at the end; the host reads a slot only if the plugin's
 * size covers it.  ABI 2: fields reserved through the host, DOFs of a
 * patch's own, one return convention, a method's figure of merit.  ABI 3:
 * loss factors over a temperature range in the sweep's cells. */
#define HDA_ABI_VERSION 3
#define HDA_PLUGIN_ENTRY "hda_plugin_entry"

/* Assembly context handed to a patch (opaque; use the host's build_* calls). */
typedef struct hda_build hda_build;

/* Services the host provides to plugins.  Plugins call the host only through
 * this table, so they never link against the executable.
 *
 * Return convention, for every call: a call that can fail returns HDA_OK (0)
 * or an HDA_E* status (error.h, always positive) with its message recorded
 * for errmsg(), and gives its results through pointers, which it sets to a
 * neutral value (-1, NULL) on failure.  Calls that cannot fail (node and
 * library lookups, element_at, element_dofs, rule parameters, errmsg,
 * term_constant, point_force) return their value directly, as documented at
 * each: a lookup that finds nothing returns NULL or -1. */
typedef struct hda_host {
    unsigned abi;
    size_t size;
    /* errors and messages */
    int (*error)(int status, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
    void (*warn)(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
    int (*node_error)(hda_node n, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
    /* config nodes */
    hda_node (*node_get)(hda_node map, const char *key);
    int (*node_len)(hda_node n);
    hda_node (*node_at)(hda_node seq, int i);
    hda_node_kind (*node_kind)(hda_node n);
    const char *(*node_scalar)(hda_node n);
    int (*node_check_keys)(hda_node n, const char *const *allowed);
    int (*node_number)(hda_node n, hda_dim dim, unsigned flags, double *out);
    int (*cfg_number)(hda_node map, const char *key, hda_dim dim, unsigned flags, double *out);
    int (*cfg_int)(hda_node map, const char *key, unsigned flags, long *out);
    int (*cfg_string)(hda_node map, const char *key, unsigned flags, const char **out);
    int (*cfg_numbers)(hda_node map, const char *key, hda_dim dim, unsigned flags, double *out,
                       int max, int *n);
    /* libraries */
    int (*library_resolve)(const hda_library *lib, hda_node value, int want_viscoelastic,
                           const hda_material **out);
    hda_node (*library_transducer)(const hda_library *lib, const char *name);
    const char *(*library_transducer_names)(const hda_library *lib);
    int (*material_modulus)(const hda_material *m, double f_hz, double temp_k,
                            double complex *out);
    /* assembly */
    const hda_model *(*build_model)(const hda_build *b);
    /* A layer of the patch named name (its energy column in analyze) into
     * *layer; damping 1 counts it in phi_system. */
    int (*build_layer)(hda_build *b, const char *name, int damping, int *layer);
    /* A stiffness term of layer whose modulus is modulus(data, f, T), into
     * *term: its matrices are multiplied by that modulus. */
    int (*build_term)(hda_build *b, int layer, hda_modulus_fn modulus, void *data, int *term);
    /* Adds a local element matrix (ordering of hda_local_size) to a term, or
     * to the mass matrix when term is -1.  Any matrix is allowed: the host
     * checks whether it strains nothing under a rigid transverse shift (the
     * Euler-Bernoulli and sandwich elements do not) and computes its
     * element energies exactly either way (energy.c). */
    int (*build_add)(hda_build *b, int term, int element, unsigned fields, const double *local);
    /* Adds an active loop with full-length vectors B and C (copied). */
    int (*build_loop)(hda_build *b, const double *B, const double *C, hda_gain_fn gain,
                      void *data);
    /* Counts kg (finite, >= 0) towards the patch's mass in reports. */
    int (*build_mass)(hda_build *b, double kg);
    /* solvers, for plugins that tune or analyse */
    int (*modes_solve)(const hda_model *m, double f_ref, int nbending, hda_modes **out);
    void (*modes_free)(hda_modes *modes);
    int (*frf_ws_new)(const hda_model *m, hda_frf_ws **out);
    void (*frf_ws_free)(hda_frf_ws *ws);
    int (*frf_solve)(hda_frf_ws *ws, double f_hz, int closed_loop, const double complex *F,
                     double complex *u);
    /* model geometry and post-processing */
    int (*element_dofs)(const hda_model *m, int e, unsigned fields, int *map);
    int (*element_at)(const hda_model *m, double x, double *xi);
    void (*point_force)(const hda_model *m, double x, double *F);
    int (*energy_elements)(const hda_model *m, double f_hz, const double *u, double *U);
    int (*mode_lobes)(const hda_model *m, double f_hz, const double *u, hda_peak_def def,
                      double energy_fraction, hda_lobe **lobes, int *nlobes);
    int (*frf_point)(const hda_model *m, int closed_loop, double x_in, double x_out, int nf,
                     const double *f_hz, double complex *H);
    /* loss factors */
    int (*loss_mse)(const hda_model *m, double f_hz, const double *phi, double *eta,
                    double *layer_fraction);
    int (*loss_complex)(const hda_model *m, double f0, const double *phi0, double *f_hz,
                        double *eta, double complex *phi_out);
    int (*loss_half_power)(const hda_model *m, int closed_loop, double x_in, double x_out,
                           double f_lo, double f_hi, hda_half_power *out);
    int (*mode_at_own_frequency)(const hda_model *m, int r, double f_guess, double *f_hz,
                                 double *phi);
    /* Added for the CLD plugin (ABI 1, appended): the message of the last
     * failure, so that a plugin can put a library's reason behind the
     * file:line:column of the node it concerns.  May be NULL. */
    const char *(*errmsg)(void);
    /* rulebook parameters and candidates (design) */
    double (*rule_number)(const hda_rule *r, const char *key, double dflt);
    double (*rule_list_number)(const hda_rule *r, const char *key, int i, double dflt);
    int (*rule_list_len)(const hda_rule *r, const char *key);
    const hda_rule *(*rulebook_kind)(const hda_rulebook *rb, const char *kind);
    int (*candidates_add)(hda_candidates *list, void *patch, const double span[2], double mass_kg,
                          const char *summary, void (*free_patch)(void *state, void *patch),
                          void *state);
    /* Added for design proposals (ABI 1, appended): the library's material
     * called name (a method's default choices have no config node to
     * resolve), NULL when absent; no error is recorded. */
    const hda_material *(*library_material)(const hda_library *lib, const char *name);
    /* Added for reports (ABI 1, appended): hda_vprint_named(), the checked
     * printf every number of a patch_report (text or JSON) goes through, so
     * that a non-finite value fails the command instead of reaching the
     * document.  key may be NULL. */
    int (*vprint)(FILE *out, const char *key, const char *fmt, va_list ap);
    /* Added for plausible ranges (ABI 1, appended): node_number, cfg_number
     * and cfg_numbers that also refuse a value outside r with a located
     * message (config.h, HDA_RANGE_*). */
    int (*node_number_in)(hda_node n, hda_range r, unsigned flags, double *out);
    int (*cfg_number_in)(hda_node map, const char *key, hda_range r, unsigned flags,
                         double *out);
    int (*cfg_numbers_in)(hda_node map, const char *key, hda_range r, unsigned flags,
                          double *out, int max, int *n);
    /* Added for one search everywhere (ABI 1, appended): the core's peak and
     * half-power search (analysis.h) over a plugin's own response, e.g. a
     * reduced model's, its Brent maximiser, e.g. for tuning, and the test
     * for a term whose modulus is constant (model.h). */
    int (*peak_search)(hda_magnitude_fn mag, void *data, double f_lo, double f_hi, int grid,
                       hda_half_power *out);
    int (*half_power_search)(hda_magnitude_fn mag, void *data, double f_lo, double f_hi,
                             int grid, hda_half_power *out);
    int (*maximize)(hda_objective_fn fn, void *data, double a, double b, double x, double fx,
                    double tol, double *x_best, double *f_best);
    void (*term_constant)(const hda_model *m, int t, int *constant, double complex *mod);

    /* ---- ABI 2 ---------------------------------------------------------- */
    /* Reserves a node field of the given kind for the method owner under
     * name (model.h, hda_field_reserve): call it in init and keep the number;
     * the same owner and name give the same field again.  Fields are never
     * shared between plugins, and a patch whose patch_fields names a field
     * nobody reserved is refused. */
    int (*field_reserve)(const char *owner, const char *name, hda_field_kind kind, int *field);
    /* Adds an n x n matrix on explicit global DOFs (-1: a fixed DOF, skipped)
     * to a term or, with term -1, to the mass; for what ties a patch's own
     * DOFs (build_own_dof) to the beam's DOFs at its node (node_dof).  Its
     * energy counts towards the element right of the patch's node.  The
     * DOFs must lie within the model's band (m->kd): own DOFs are numbered
     * next to their node's. */
    int (*build_add_dofs)(hda_build *b, int term, int n, const int *dofs, const double *local);
    /* The global index of the patch's i-th own DOF (patch_dofs), into *dof. */
    int (*build_own_dof)(const hda_build *b, int i, int *dof);
    /* The node of the patch's x/L span[0], into *node. */
    int (*build_node)(const hda_build *b, int *node);
    /* The global DOF of slot s (HDA_SLOT_W, HDA_SLOT_THETA, HDA_SLOT(field))
     * at node i; -1 when fixed or absent (cannot fail). */
    int (*node_dof)(const hda_model *m, int i, int s);
} hda_host;

/* A damping method.  Every slot after `summary` may be NULL. */
typedef struct hda_method {
    unsigned abi;          /* HDA_ABI_VERSION the plugin was built with */
    size_t size;           /* sizeof(hda_method) as the plugin saw it */
    const char *name;      /* the `method:` string in configs */
    const char *version;
    const char *summary;
    /* Called once after loading; *state is handed to every later call. */
    int (*init)(const hda_host *host, void **state);
    void (*fini)(void *state);
    /* Parses and validates a patch mapping (the core has read method/span). */
    int (*patch_parse)(void *state, const hda_config *cfg, hda_node node, void **patch);
    void (*patch_free)(void *state, void *patch);
    /* Field mask the patch's elements use besides HDA_F_W and HDA_F_UB. */
    unsigned (*patch_fields)(void *state, void *patch);
    /* Adds layers, terms, element matrices, mass and loops for elements
     * [patch->e0, patch->e1). */
    int (*patch_assemble)(void *state, hda_patch *patch, hda_build *b);
    /* Writes the patch's own keys as YAML at the given indent (layouts). */
    int (*patch_write)(void *state, void *patch, FILE *out, int indent);
    /* Called on the assembled model before any analysis: validates what needs
     * the whole model (stability of a loop, HDA_ENUMERIC when unstable) and
     * may tune the patch's own settings (patch->state is the plugin's). */
    int (*patch_check)(void *state, hda_patch *patch, const hda_model *m);
    /* Writes the patch's analysis results for `hda analyze`: a text block, or
     * with json set the members of a JSON object (no braces). */
    int (*patch_report)(void *state, hda_patch *patch, const hda_model *m, FILE *out, int json);

    /* ---- Design (`hda design`, `verify`, `recommend`) ---------------------- */
    unsigned flags; /* HDA_METHOD_ACTIVE for an active method (the ordering rule) */
    /* Parses and validates design.methods.<name> (node absent: defaults). */
    int (*design_parse)(void *state, const hda_config *cfg, hda_node node);
    /* The mass `design.budget: transducer` stands for (kg), 0 if none. */
    double (*budget_mass)(void *state, const hda_config *cfg);
    /* Appends the rule-bounded candidate patches for one target. */
    int (*propose)(void *state, const hda_rule_ctx *ctx, const hda_design_target *target,
                   hda_candidates *out);
    /* Rule kinds the method checks, terminated by an entry with a NULL name. */
    const hda_rule_kind *rule_kinds;
    /* Re-tunes an active patch's controller on the combined layout m. */
    int (*patch_retune)(void *state, hda_patch *patch, const hda_model *m);
    /* Thickness the patch adds on its thicker face (m), for the thin-layer rule. */
    double (*patch_thickness)(void *state, void *patch);
    /* One line naming layers or transducer and controller settings. */
    int (*patch_describe)(void *state, void *patch, char *buf, size_t len);
    /* Amplitude (m) at the response point (analysis.response_at) at which an
     * active patch's amplifier reaches its v_max, at the closed-loop peak of
     * the patch's target with the settings in use; 0 when passive or never
     * saturating.  Valid after patch_check. */
    double (*patch_a_max)(void *state, void *patch);
    /* Gain margin (limit gain / gain, >= 1 when stable) of an active patch's
     * loop on the model it was checked on; 0 when passive.  Valid after
     * patch_check. (ABI 1, appended) */
    double (*patch_gain_margin)(void *state, void *patch);

    /* ---- ABI 2 ------------------------------------------------------------ */
    /* DOFs of the patch's own: their number into *n and their kinds into
     * *kinds (an array the patch keeps, read at once).  They attach to the
     * node at x/L span[0], which the mesh puts there, and are numbered right
     * after its DOFs; build_own_dof gives their indices at assembly.  NULL:
     * none.  Returns HDA_OK or a status. */
    int (*patch_dofs)(void *state, void *patch, int *n, const hda_field_kind **kinds);
    /* The figure of merit design ranks this method's candidates by (larger
     * is better, dimensionless and comparable with a loss factor: the other
     * methods are ranked by their half-power eta), for target on the model
     * m that holds the patch alone, after patch_check; into *merit.  NULL:
     * the half-power loss factor of the target's resonance peak.  Returns
     * HDA_OK, HDA_ENUMERIC to reject the candidate (the message says why) or
     * another status. */
    int (*figure_of_merit)(void *state, hda_patch *patch, const hda_model *m,
                           const hda_design_target *target, double *merit);
    /* What figure_of_merit gives, for reports ("peak-equivalent loss
     * factor"); NULL with figure_of_merit NULL. */
    const char *merit_name;

    /* ---- Analysis layer (ABI 2) ---- */
    /* The parameters of a patch that `hda sweep --param NAME [--layer L]`
     * may vary (hda/sweep.h: name, layer, the key path under the patch
     * mapping it rewrites, dimension and range, units), ended by an entry
     * with a NULL name; NULL: none.  Static data, read from any thread. */
    const struct hda_patch_param *patch_params;
    /* The faces of the beam the patch of config node `node` covers, for
     * drawings of a layout (no model needed): *faces gets bit 1 for the top
     * face, bit 2 for the bottom one.  HDA_OK or a status (HDA_EINPUT for a
     * node the method would refuse).  NULL: the top face. */
    int (*patch_faces)(void *state, hda_node node, unsigned *faces);
    /* For `hda verify`, whether an active patch's controller is the one the
     * design's re-tuning gives on the combined layout m (every loop tuned
     * from scratch, highest target first, §3.3, App. G): *gap gets the
     * largest relative difference of its settings, and derived (size bytes)
     * those settings in words.  HDA_OK or a status.  NULL: not checked. */
    int (*patch_tuning_gap)(void *state, const hda_patch *patch, const hda_model *m, double *gap,
                            char *derived, size_t size);
} hda_method;

/* The bits of patch_faces: the top and the bottom face. */
#define HDA_FACE_TOP 1u
#define HDA_FACE_BOTTOM 2u

#define HDA_METHOD_ACTIVE 1u
/* The method's patches may be points: `at: x/L` in the config instead of
 * `span:` (a device attached at one x, with DOFs of its own). */
#define HDA_METHOD_POINT 4u
/* hda design -j evaluates the candidates of a method with this flag on
 * several threads at once: patch_fields, patch_assemble (and the modulus and
 * gain functions it installs), patch_check, patch_gain_margin, patch_a_max
 * and patch_describe then run concurrently on different patches.  Set it
 * when those slots write only to the patch they are given (never to the
 * method's state or to static data) and call only the host's services, all
 * of which are safe there but library_resolve (it may add to the library):
 * errors are per thread, warn is kept per candidate and printed in order,
 * modes_solve is reentrant.  Without the flag the method's
 * candidates are evaluated one at a time. */
#define HDA_METHOD_CONCURRENT 2u

/* The one symbol a plugin exports. */
typedef const hda_method *(*hda_plugin_entry_fn)(void);
const hda_method *hda_plugin_entry(void);

/* ---- Declaration read before any plugin code runs ---------------------- */

/* dlopen() runs a shared object's constructors, and the ABI number in the
 * table is only known after hda_plugin_entry() ran, so the host checks an ELF
 * note that it reads from the file itself first: a plugin built for another
 * ABI, or one without the note, is refused before any of its code runs.
 * Every plugin puts one line beside its entry function:
 *
 *     HDA_PLUGIN_DECLARE("cld");
 *
 * naming the method its table defines (the host refuses a mismatch). */
#define HDA_NOTE_OWNER "hda"
#define HDA_NOTE_PLUGIN 1u /* note type: an hda_plugin_note's description */
#define HDA_NOTE_METHOD_MAX 60

/* The note as it lies in the file: the ELF note header (owner "hda" and its
 * NUL in 4 bytes), then the description.  All sizes are multiples of 4, so
 * the compiler adds no padding and the layout is the same on every ELF
 * platform of this byte order. */
typedef struct hda_plugin_note {
    uint32_t namesz; /* sizeof owner */
    uint32_t descsz; /* sizeof abi + sizeof method */
    uint32_t type;   /* HDA_NOTE_PLUGIN */
    char owner[4];   /* HDA_NOTE_OWNER */
    uint32_t abi;    /* HDA_ABI_VERSION the plugin was built with */
    char method[HDA_NOTE_METHOD_MAX]; /* the method's name, NUL-terminated */
} hda_plugin_note;

/* Clang's AddressSanitizer would pad the note with a red zone (and align it
 * to 32 bytes), which breaks the note format; GCC's leaves sections alone
 * and warns about the attribute. */
#if defined(__clang__)
#define HDA_NOTE_NO_ASAN_ __attribute__((no_sanitize("address")))
#else
#define HDA_NOTE_NO_ASAN_
#endif

/* A section whose name starts with ".note" becomes an SHT_NOTE section, which
 * the linker puts in a PT_NOTE segment; `used` keeps the unreferenced object. */
#define HDA_PLUGIN_DECLARE(method_name)                                                  \
    __attribute__((section(".note.hda"), aligned(4), used)) HDA_NOTE_NO_ASAN_            \
    static const hda_plugin_note hda_plugin_note_ = {                                    \
        sizeof HDA_NOTE_OWNER, sizeof(uint32_t) + HDA_NOTE_METHOD_MAX, HDA_NOTE_PLUGIN,    \
        HDA_NOTE_OWNER, HDA_ABI_VERSION, method_name}

/* ---- Loader ----------------------------------------------------------- */

typedef struct hda_plugin {
    char file[512];
    void *handle;
    const hda_method *method;
    void *state;
} hda_plugin;

/* A plugin file that could not be loaded from a directory.  The set keeps it
 * so that `hda plugins` can list it, and a config that names its method can
 * be told why that method is missing, while every other command runs. */
typedef struct hda_plugin_broken {
    char file[512];
    char method[HDA_NOTE_METHOD_MAX]; /* declared name, else the file's base name */
    unsigned abi;                      /* declared ABI, 0 when unknown */
    char reason[1024];                 /* the loader's sentence, naming the file */
} hda_plugin_broken;

typedef struct hda_plugins {
    int n;
    hda_plugin *plugin;
    int nbroken;
    hda_plugin_broken *broken;
} hda_plugins;

/* The host table libhda hands to plugins. */
const hda_host *hda_host_services(void);

/* Loads one plugin file into set; HDA_EPLUGIN with one sentence naming the
 * file on any failure (missing, not a regular file, writable by others, not
 * an ELF shared object for this machine, truncated, no or a wrong ABI note,
 * no entry symbol, table ABI, short table, name unlike the note's, duplicate
 * name, failed init).  Nothing of the file runs before its note is checked. */
int hda_plugins_load_file(hda_plugins *set, const char *file);
/* Loads every *.so of each directory in the colon-separated list dirs, in
 * order; a file name seen in an earlier directory shadows later ones, also
 * when that earlier file is broken.  A file or directory that fails is kept
 * in set->broken and loading goes on: returns HDA_OK, or HDA_ENOMEM. */
int hda_plugins_load_dirs(hda_plugins *set, const char *dirs);
const hda_method *hda_plugins_find(const hda_plugins *set, const char *name);
/* The broken file that declares method name (or is called NAME.so when it
 * declares nothing readable), NULL when none. */
const hda_plugin_broken *hda_plugins_broken_for(const hda_plugins *set, const char *name);
/* Words the failure for a config node naming a method that is not loaded:
 * HDA_EPLUGIN with node's location and the broken file's reason when one
 * would have provided it, else HDA_EINPUT listing the loaded methods. */
int hda_plugins_missing(const hda_plugins *set, const char *name, hda_node node);
/* Comma-separated method names, for messages; caller frees. */
char *hda_plugins_names(const hda_plugins *set);
void hda_plugins_unload(hda_plugins *set);

/* A rule kind provided by the core or by a loaded plugin; *owner receives the
 * providing method (NULL for the core) and *state its state.  NULL when
 * nobody provides it. */
const hda_rule_kind *hda_rule_kind_find(const hda_plugins *plugins, const char *kind,
                                        const hda_method **owner, void **state);

#ifdef __cplusplus
}
#endif
#endif
