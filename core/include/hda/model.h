/* The finite-element model of a beam with patches: mesh, DOF map, banded
 * per-layer matrices, and the solvers and post-processing built on them. */
#ifndef HDA_MODEL_H
#define HDA_MODEL_H

#include <complex.h>
#include "hda/config.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Node fields.  HDA_F_W is the Hermite pair (w, theta) and HDA_F_UB the base
 * beam's axial displacement; every other field is reserved by a plugin
 * through the host's field_reserve (fields.c), which gives it a number of its
 * own and records its kind.  Fields other than w are interpolated linearly. */
enum {
    HDA_F_W = 0,
    HDA_F_UB = 1,
    HDA_NFIELD = 16
};
#define HDA_FIELD_BIT(f) (1u << (f))

/* What a field or a DOF of a plugin's own moves: the mode classification
 * counts the kinetic energy of transverse DOFs against that of axial ones
 * (a mode is bending when transverse motion holds at least half); internal
 * DOFs (electrical, or a device's inner state) count for neither. */
typedef enum hda_field_kind {
    HDA_FIELD_TRANSVERSE = 0,
    HDA_FIELD_AXIAL,
    HDA_FIELD_INTERNAL
} hda_field_kind;

/* Reserves a node field for owner (a method name) called name, of the given
 * kind, into *field.  Reserving the same owner and name again gives the same
 * field (plugins are loaded and initialised more than once in a process);
 * HDA_EPLUGIN when the same name was reserved with another kind or every
 * field is taken.  Thread-safe. */
int hda_field_reserve(const char *owner, const char *name, hda_field_kind kind, int *field);
/* The kind of a field, and whether it is reserved (w and u_b always are). */
hda_field_kind hda_field_kind_of(int field);
int hda_field_reserved(int field);
/* "owner.name" of a field, for messages. */
const char *hda_field_name(int field);

/* DOF slots per node: w, theta, then one per further field. */
#define HDA_SLOT_W 0
#define HDA_SLOT_THETA 1
#define HDA_SLOT(field) ((field) + 1)
#define HDA_NSLOT (HDA_NFIELD + 1)
/* Every slot of a node: the fixed mask of an end that holds all layers. */
#define HDA_SLOTS_ALL ((1u << HDA_NSLOT) - 1u)

/* The largest local vector of an element: 4 Hermite DOFs and two per
 * further field. */
#define HDA_LOCAL_MAX (4 + 2 * (HDA_NFIELD - 1))

/* Size of an element's local vector for a field mask: 4 Hermite DOFs
 * (w1, theta1, w2, theta2) when HDA_F_W is set, then (node1, node2) for each
 * further field in increasing field number.  This is the ordering of every
 * element matrix handed to the model. */
int hda_local_size(unsigned fields);

/* A symmetric band matrix in LAPACK 'U' layout: A(i,j), i <= j, is
 * ab[kd + i - j + j * (kd + 1)]. */
typedef struct hda_band {
    int n, kd;
    double *ab;
} hda_band;

/* A complex modulus as a function of frequency (Hz) and temperature (K). */
typedef int (*hda_modulus_fn)(void *data, double f_hz, double temp_k, double complex *out);

/* A layer groups stiffness terms for energies and loss factors. */
typedef struct hda_layer {
    char name[32];   /* "base", "viscoelastic", "constraining", "piezo", ... */
    int patch;       /* -1: the beam itself */
    int damping;     /* 1: counts as damping layer in phi_system */
} hda_layer;

/* One matrix of a term, kept for per-element energies: an element matrix on
 * element's DOFs for a field mask, or (dofs set) a matrix on explicit global
 * DOFs, whose energy counts towards `element`. */
typedef struct hda_term_rec {
    int element;
    unsigned fields;
    double *local; /* n^2, row-major: n = hda_local_size(fields), or ndofs */
    int ndofs;     /* with dofs: their count */
    int *dofs;     /* NULL for an element matrix; else global DOFs (-1: fixed) */
    int shift;     /* 1: unchanged by a rigid transverse shift (checked when
                    * recorded), so energies may take w1 out first */
} hda_term_rec;

/* K(f) = sum over terms of modulus_t(f, T) * S_t. */
typedef struct hda_term {
    int layer;
    hda_modulus_fn modulus;
    void *data;
    hda_band S;
    int nrec, caprec;
    hda_term_rec *rec;
} hda_term;

/* Gain of an active loop at angular frequency omega: the factor g in
 * (K - omega^2 M - g B C) u = F, polarity included. */
typedef int (*hda_gain_fn)(void *data, double omega, double complex *g);

typedef struct hda_loop {
    int patch;
    double *B, *C; /* ndof */
    hda_gain_fn gain;
    void *data;
} hda_loop;

struct hda_method;

typedef struct hda_patch {
    const struct hda_method *method;
    void *method_state;
    void *state;        /* the plugin's parsed patch */
    double span[2];     /* x/L */
    int e0, e1;         /* elements [e0, e1) after meshing */
    double mass;        /* kg, set at assembly */
    unsigned fields;    /* fields the patch's elements use */
    int borrowed;       /* 1: state belongs to someone else; the model won't free it */
    int target;         /* mode the patch damps (1-based), 0 when not said */
    /* DOFs of the patch's own (method->patch_dofs), numbered right after the
     * DOFs of the node at x/L span[0]: own0 .. own0 + nown - 1. */
    int nown;
    int own0;           /* first own DOF, -1 without */
    int node;           /* the node they attach to, -1 without */
    hda_field_kind *own_kind; /* nown kinds, the model's copy */
} hda_patch;

/* Beam data the model needs; filled from a config or by hand in tests. */
typedef struct hda_beam {
    double length, width, thickness;
    double youngs_modulus, density, loss_factor;
    hda_bc bc[2];
    hda_clamp_holds clamp_holds; /* which layers a clamped end holds */
} hda_beam;

typedef struct hda_model {
    hda_beam beam;
    double temperature;      /* K */
    const hda_config *cfg;   /* NULL when built by hand */
    int ne;                  /* elements */
    double *x;               /* ne + 1 node positions, m */
    unsigned *elem_fields;   /* per element */
    int *dof;                /* (ne + 1) * HDA_NSLOT: global index or -1 */
    int ndof, kd;
    unsigned fixed[2];       /* slot masks fixed at the left/right end */
    int nlayer;
    hda_layer *layer;
    int nterm;
    hda_term *term;
    hda_band M;
    int nloop;
    hda_loop *loop;
    int npatch;
    hda_patch *patch;
    double beam_mass;        /* kg */
} hda_model;

/* Slot mask fixed by a support: clamped w, theta, u_b (every slot of the end
 * node with HDA_CLAMP_ALL: a constraining layer's u_c, a plugin's fields);
 * pinned w, u_b; roller w; sliding theta; free nothing.  This is the one
 * home of what each kind holds: whether an end holds w or theta is asked
 * here. */
unsigned hda_bc_fixed_slots(hda_bc bc, hda_clamp_holds holds);

/* The beam of a loaded config (dimensions, material, supports, clamp_holds),
 * as every model built from a config starts. */
hda_beam hda_beam_of_config(const hda_config *cfg);

/* A model of a bare beam; add patches with hda_model_add_patch(), then
 * hda_model_mesh() and hda_model_assemble().  Free with hda_model_free(). */
int hda_model_new(const hda_beam *beam, double temp_k, hda_model **out);
void hda_model_free(hda_model *m);
int hda_model_add_patch(hda_model *m, const struct hda_method *method, void *method_state,
                        void *patch_state, const double span[2], unsigned fields);
/* Gives the last added patch nown DOFs of its own with the given kinds (the
 * array is copied), attached to the node at x/L span[0]; the method's
 * patch_dofs does it for patches built from a config. */
int hda_model_patch_own_dofs(hda_model *m, int nown, const hda_field_kind *kinds);
/* The same from the last added patch's method (its patch_dofs slot; none
 * without it): every builder of a model from patches calls it after
 * hda_model_add_patch(). */
int hda_model_patch_dofs_of_method(hda_model *m);
/* The node nearest x (m). */
int hda_model_node_at(const hda_model *m, double x);
/* Global DOF of slot s (HDA_SLOT_W, HDA_SLOT_THETA, HDA_SLOT(field)) at
 * node i, -1 when fixed or absent (also for i or s out of range). */
int hda_model_node_dof(const hda_model *m, int i, int s);
/* Meshes with at least min_elements elements, every patch end on a node;
 * numbers the DOFs node by node.  fixed[] may be changed between this and
 * hda_model_assemble() only through hda_model_fix(). */
int hda_model_mesh(hda_model *m, int min_elements);
/* Overrides the fixed slot mask at end 0 (x = 0) or 1 (x = L) and renumbers. */
int hda_model_fix(hda_model *m, int end, unsigned slots);
/* Adds an active loop -g(omega) B C^T to the dynamic stiffness after
 * assembly (B and C have ndof entries and are copied); patch is the owning
 * patch or -1.  Plugins add theirs through the host's build_loop. */
int hda_model_add_loop(hda_model *m, int patch, const double *B, const double *C,
                       hda_gain_fn gain, void *data);

/* Builds the bare beam's terms and mass, then each patch's contribution. */
int hda_model_assemble(hda_model *m);

/* For a program that builds many models one after another (hda design
 * builds hundreds of the same size): keeps the memory a freed model held for
 * the next one instead of handing it back to the system.  By default glibc
 * returns blocks over 128 KB (a model's band matrices from about 1600
 * elements on) and the free top of the heap at once, and the next model
 * faults every page of them in again: the model build then grew about 20x
 * from N = 800 to 1600.  Changes the process's malloc settings, so it is the
 * program's call, once at start (the hda CLI and the bench make it); a
 * no-op off glibc. */
void hda_malloc_retain(void);

/* The whole chain from a loaded config: beam, every patch through its plugin,
 * mesh, assembly. */
struct hda_plugins;
int hda_model_from_config(const hda_config *cfg, const struct hda_plugins *plugins,
                          hda_model **out);
/* The same with only the config's patches p whose keep[p] is set (keep has
 * cfg->npatch entries; NULL keeps all), each with a state of its own; with
 * check set, hda_model_check_patches() runs too (tuning, stability), as
 * analyze and verify need.  The one path from a config to a model. */
int hda_model_from_config_subset(const hda_config *cfg, const struct hda_plugins *plugins,
                                 const unsigned char *keep, int check, hda_model **out);
/* Each patch's patch_check on the assembled model, in order: HDA_OK or the
 * first failing check's status. */
int hda_model_check_patches(hda_model *m);

/* Global DOF indices (-1 where fixed) of element e's local vector for a field
 * mask, in the ordering of hda_local_size(); returns the local size. */
int hda_model_element_dofs(const hda_model *m, int e, unsigned fields, int *map);

/* The config's beam without its patches, meshed and assembled. */
int hda_model_bare(const hda_config *cfg, hda_model **out);

/* Element of x (m), clamped to [0, ne-1], and the local coordinate in it. */
int hda_model_element_at(const hda_model *m, double x, double *xi);

/* Real stiffness Re K(f) and complex K(f) as symmetric band matrices of the
 * model's size; out->ab must hold (kd + 1) * ndof values. */
int hda_model_stiffness_real(const hda_model *m, double f_hz, hda_band *out);
int hda_model_stiffness_complex(const hda_model *m, double f_hz, double complex *ab);

/* Whether term t's modulus is the same at 1 Hz, 137 Hz and 10 kHz (an
 * elastic layer, a constant core), into *constant: such a term can be
 * summed once instead of at every frequency.  *mod receives its value at
 * 1 Hz.  A modulus that fails counts as varying, with the error cleared:
 * it is reported where it is evaluated per frequency. */
void hda_term_constant(const hda_model *m, int t, int *constant, double complex *mod);

/* Consistent load vector of a unit transverse force at x (m). */
void hda_model_point_force(const hda_model *m, double x, double *F);
/* Vector r with w(x) = r . u. */
void hda_model_point_output(const hda_model *m, double x, double *r);

/* y = A x for a symmetric band matrix. */
void hda_band_symv(const hda_band *A, const double *x, double *y);

/* ---- Real eigenmodes -------------------------------------------------- */

typedef enum hda_mode_kind { HDA_MODE_BENDING = 0, HDA_MODE_AXIAL, HDA_MODE_RIGID } hda_mode_kind;

typedef struct hda_modes {
    int n, ndof;
    double *lambda;     /* omega^2 */
    double *freq_hz;
    double *phi;        /* ndof x n, column-major, phi^T M phi = 1 */
    hda_mode_kind *kind;
    double f_ref;       /* frequency the stiffness was evaluated at */
} hda_modes;

/* The lowest nbending elastic bending modes of (Re K(f_ref), M), together
 * with every rigid and axial mode below the highest of them, by shift-invert
 * Lanczos (hda's own, reentrant) on a banded Cholesky factorisation.  Free with
 * hda_modes_free(). */
int hda_modes_solve(const hda_model *m, double f_ref, int nbending, hda_modes **out);
void hda_modes_free(hda_modes *modes);
const char *hda_mode_kind_name(hda_mode_kind k);
/* Index into modes of the r-th (1-based) elastic bending mode, or -1. */
int hda_modes_bending(const hda_modes *modes, int r);

/* ---- Complex-symmetric banded solves and the frequency response ------- */

/* Workspace for repeated solves of (K(f) - omega^2 M - loops) u = F. */
typedef struct hda_frf_ws hda_frf_ws;
int hda_frf_ws_new(const hda_model *m, hda_frf_ws **out);
void hda_frf_ws_free(hda_frf_ws *ws);
/* Solves at f (Hz); closed_loop includes the model's active loops by
 * Sherman-Morrison-Woodbury.  F and u have ndof entries (u may alias F). */
int hda_frf_solve(hda_frf_ws *ws, double f_hz, int closed_loop, const double complex *F,
                  double complex *u);
/* Receptance w(x_out)/F(x_in) at nf frequencies. */
int hda_frf_point(const hda_model *m, int closed_loop, double x_in, double x_out, int nf,
                  const double *f_hz, double complex *H);

/* LDL^T of a complex symmetric band matrix in 'U' layout (kd + 1 rows), in
 * place, without pivoting; HDA_ENUMERIC when a pivot vanishes. */
int hda_zsbtrf(int n, int kd, double complex *ab);
/* Solves with the factor of hda_zsbtrf, nrhs columns of b (leading dim n). */
void hda_zsbtrs(int n, int kd, const double complex *ab, int nrhs, double complex *b);
/* Whether hda_zsbtrf and hda_zsbtrs run their AVX kernels: on a CPU with
 * AVX unless the environment sets HDA_NO_AVX.  They give the same bits as
 * the portable loops (the same operations in the same order).  enabled 0
 * or 1 sets it (1 only where the CPU has AVX), -1 only asks; returns the
 * setting in force.  For tests and benchmarks, before any thread solves. */
int hda_band_simd(int enabled);

/* ---- Energies and peaks ----------------------------------------------- */

/* Strain energy per element and layer, U[e * nlayer + l] = 1/2 u^T Re(K_l^e) u
 * for a real vector, or 1/2 u^H Re(K_l^e) u for a complex one, at f. */
int hda_energy_elements(const hda_model *m, double f_hz, const double *u, double *U);
int hda_energy_elements_complex(const hda_model *m, double f_hz, const double complex *u,
                                double *U);

/* A lobe of a mode: beam between adjacent curvature zeros or ends. */
typedef struct hda_lobe {
    double x0, x1;      /* x/L */
    double x_max;       /* x/L of the largest bending strain-energy density */
    double energy;      /* share of the mode's bending strain energy, 0..1 */
    int boundary;       /* maximum at a clamped or sliding end: no peak */
    int rank;           /* among peaks by energy, 1 = largest; 0 for boundary lobes */
    double peak[2];     /* the peak's span by the chosen definition, x/L */
} hda_lobe;

/* Lobes of mode vector u along the beam, in order of x, with strain energies
 * evaluated at f_hz.  Lobes holding less than 0.1 % of the energy (numerical
 * sign flips of a vanishing curvature) merge into a neighbour.  Free *lobes
 * with free(). */
int hda_mode_lobes(const hda_model *m, double f_hz, const double *u, hda_peak_def def,
                   double energy_fraction, hda_lobe **lobes, int *nlobes);

#ifdef __cplusplus
}
#endif
#endif
