/* Declarations of the active-control code the piezo-ad and acld plugins share
 * (libhda-active.a, linked into both, not installed): the transducer and loop
 * data, the sensor layers and loop vectors, the PPF controller with its
 * amplifier, the dense eigen solver, the modal state-space and reduced
 * frequency-response models, stability, tuning, saturation and the report. */
#ifndef PZ_ACTIVE_H
#define PZ_ACTIVE_H

#include <complex.h>
#include <stdio.h>
#include "hda/plugin.h"

/* Everything but a plugin's entry symbol stays inside its shared object. */
#define PZ_API __attribute__((visibility("hidden")))

/* The host table handed to init(); tests and the benchmark set it to
 * hda_host_services() when they compile these sources in. */
extern PZ_API const hda_host *pz_host;

/* ---- Transducers and patches -------------------------------------------- */

/* A transducer entry of the library: a ceramic layer, optionally between two
 * equal polymer covers (the DuraAct build); SI units throughout. */
typedef struct pz_transducer {
    char name[64];
    double length, width, thickness;          /* overall */
    double c_length, c_width, c_thickness;    /* ceramic */
    double d31, s11, density, k31, g31, loss_factor; /* loss_factor: 1/Q_m */
    double cover_thickness, cover_modulus, cover_density, cover_loss; /* 0 = no cover */
    double capacitance, v_max, v_max_optimised, glue;
} pz_transducer;

/* One layer of a face's stack, at mid-plane offset z (m), with its own
 * modulus, density, width and thickness. */
typedef struct pz_layer {
    double z, t, b, E, rho;
} pz_layer;

/* The layers bonded on one face: cover, ceramic, cover (or the ceramic alone). */
typedef struct pz_stack {
    int n, ceramic; /* number of layers, index of the ceramic */
    pz_layer layer[3];
} pz_stack;

/* The amplifier between controller and actuator (THEORY §5, App. N.3.2):
 * A(w) = gain / (1 + i w / w_a)^order * exp(-i w delay). */
typedef struct pz_amp {
    double gain;
    double bandwidth; /* Hz; 0 = ideal (no low-pass) */
    int order;
    double v_max;     /* V */
    double delay;     /* s */
} pz_amp;

/* A PPF controller (eq. 54) with its amplifier and polarity: the loop gain is
 * polarity * A(w) * H(w). */
typedef struct pz_ctrl {
    int mode;        /* target bending mode, 1-based */
    double fc;       /* cut-off, Hz: the unit of configs and layouts, so that a
                      * written layout reads back bit for bit */
    double g;        /* dimensionless gain of H */
    double zeta;     /* damping factor of H */
    int polarity;    /* s = +1 or -1 */
    pz_amp amp;
} pz_ctrl;

/* Complex loop factor s A(w) H(w) of c at angular frequency w (rad/s). */
PZ_API double complex pz_ctrl_gain(const pz_ctrl *c, double w);
/* H(w) alone and A(w) alone. */
PZ_API double complex pz_ppf(const pz_ctrl *c, double w);
PZ_API double complex pz_amp_response(const pz_amp *a, double w);
/* hda_gain_fn for the core: data is a pz_ctrl. */
PZ_API int pz_gain_fn(void *data, double w, double complex *g);

/* Results of patch_check, kept for patch_report. */
typedef struct pz_pole {
    double f_hz, zeta;
} pz_pole;

/* Modes whose voltages per mm the report lists. */
#define PZ_NV 8

typedef struct pz_result {
    int valid;
    double f_open;           /* open-loop frequency of the target mode, Hz */
    double b_r, c_r;         /* modal input and output of the target mode */
    double authority;        /* b_r c_r / (omega_r^2 C G_e B): the target's share of the
                              * loop's static authority */
    int polarity;
    double gain_static_max;  /* static limit of g with the other loops as set */
    double gain_max;         /* first unstable g (static or dynamic) */
    double margin;           /* gain_max / g; NAN with others_unstable */
    double gain_top;         /* highest gain tried when gain_max is INFINITY */
    int others_unstable;     /* unstable even with this loop off */
    int npole;
    pz_pole pole[4];         /* closed-loop poles nearest the target */
    /* The full model's half-power figures, which only the report prints:
     * computed on demand by pz_patch_figures (a design checks every
     * candidate and never reads them). */
    int figures_done;
    double eta_band[2], x_in, x_out; /* where they are taken: the target's neighbourhood */
    int has_eta;
    double eta, f_peak;      /* closed-loop half-power loss factor and peak */
    char eta_note[160];
    int has_eta_open;
    double eta_open;         /* open loop, reduced model */
    int has_eta_off;
    double f_off, eta_off;   /* target's peak and eta with this loop off, the others as
                              * set (reduced model): the reference of the shift and of
                              * adds_damping */
    int adds_damping;        /* eta exceeds eta_off by PZ_MIN_ADDED */
    char fail[400];          /* why status is HDA_ENUMERIC */
    char note[400];          /* what a check that passed flags (see verdict in check.c) */
    double a_max;            /* m, amplitude at the response point where |V_act| = v_max;
                              * INFINITY when not found (a_max_note says why) */
    char a_max_note[160];
    double v_sensor_mm, v_actuator_mm, v_drive_mm; /* V per mm at the response point */
    int nv;                  /* modes 1..nv in the per-mode voltages */
    double v_sen_mode[PZ_NV], v_act_mode[PZ_NV];
    /* tuning */
    int tuned, tune_ok;      /* tuned; an admissible setting was found */
    double tune_bound;       /* allowed relative frequency shift */
    double tune_shift;       /* achieved shift */
    double tune_eta;         /* reduced-model eta at the tuned point */
    /* saturation */
    int saturated;
    double amplitude;        /* design amplitude of the target, m */
    double g_unsaturated, eta_unsaturated;
    double a_max_unsaturated; /* a_max at the gain before it was lowered */
} pz_result;

/* Default bound on the relative shift of the target's closed-loop poles and
 * response peak a tuned controller may cause (controller.max_shift): with it
 * the tuning lands near the paper's Table 8 settings. */
#define PZ_SHIFT_BOUND 0.02
/* Gain margin a tuned controller keeps (a factor on its gain, 6 dB). */
#define PZ_TUNE_MARGIN 2.0
/* Relative excess over the loss factor with the loop off that a loop must
 * reach to count as adding damping. */
#define PZ_MIN_ADDED 0.01

/* A parsed active patch: a piezo-ad pair, or the loop part of an acld patch
 * (whose own struct begins with one, so that the shared checks find it). */
typedef struct pz_patch {
    const char *method;      /* the plugin's name, for messages */
    hda_node node;
    pz_transducer tr;
    int act_face, sen_face;  /* +1 top, -1 bottom */
    double glue;             /* m */
    pz_ctrl ctrl;            /* settings in use (the loop reads these) */
    pz_ctrl given;           /* settings as configured */
    int tune;                /* controller.tune */
    double shift_bound;      /* controller.max_shift */
    int has_cutoff, has_gain, has_damping;
    /* set at assembly */
    int loop;                /* index into m->loop, -1 before assembly */
    pz_stack act, sen;
    double complex E_ceramic, E_cover; /* moduli E (1 + i eta) the terms read */
    double act_force;        /* N/V: E_p d31 b_p of the actuator */
    double sen_volts;        /* V/m: E_p d31 b_p / C_p of the sensor */
    double *C_act;           /* ndof: the actuator patch read as a sensor */
    /* set by patch_check */
    int index;               /* patch number in the model, 0-based */
    const hda_model *prepared; /* model the results belong to */
    int status;              /* HDA_ENUMERIC when its loop is unstable */
    pz_result res;
    /* set by pz_patch_tuning_gap: the settings re-tuning from scratch gives */
    pz_ctrl derived;
    const hda_model *derived_for; /* model derived belongs to */
} pz_patch;

/* Frees what assembly allocated in p (C_act), for a plugin whose patch
 * embeds a pz_patch. */
PZ_API void pz_patch_clear(pz_patch *p);
/* Reads and validates a transducer entry (node) called name into tr;
 * HDA_OK or HDA_EINPUT. */
PZ_API int pz_transducer_read(hda_node node, const char *name, pz_transducer *tr);
/* Reads an `amplifier:` block (gain, bandwidth, order, v_max, delay) over
 * the defaults in *a, each key range-checked; HDA_OK or HDA_EINPUT. */
PZ_API int pz_amp_read(hda_node node, pz_amp *a);
/* Reads the patch's optional `amplifier:` key into p->ctrl.amp over the
 * defaults (ideal, unit gain, the transducer's v_max): p->tr must be read. */
PZ_API int pz_amplifier_read(hda_node node, pz_patch *p);
/* Reads the patch's required `controller:` block into p (mode, law, tune,
 * cut-off, gain, damping, max_shift); method names the plugin in messages. */
PZ_API int pz_controller_read(hda_node node, const char *method, pz_patch *p);
/* Writes the controller and amplifier keys of p as a layout reads them
 * back: the settings in use, every number to 17 digits. */
PZ_API void pz_control_write(const pz_patch *p, FILE *out, int indent);
/* A YAML boolean scalar (true/false, yes/no, on/off) of map's key, and a
 * face name (top: +1, bottom: -1); *out stays when the key is absent. */
PZ_API int pz_read_bool(hda_node map, const char *key, int *out);
PZ_API int pz_read_face(hda_node map, const char *key, int *out);
/* The faces (HDA_FACE_*) a patch mapping's actuator face act and its
 * `sensor:` key cover, for patch_faces: the sensor is on the face named,
 * none for "none", else on the face opposite the actuator (its default). */
PZ_API unsigned pz_pair_faces(hda_node map, unsigned act);
/* The span the core read for this patch mapping, by node identity; NULL
 * when cfg has none. */
PZ_API const double *pz_patch_span(const hda_config *cfg, hda_node node);

/* ---- Element (THEORY §4) and loop vectors (§5) -------------------------- */

/* The layers of transducer tr bonded on face (+1 top, -1 bottom) of a beam of
 * thickness hb with glue thickness hg. */
PZ_API void pz_stack_build(const pz_transducer *tr, int face, double hb, double hg,
                           pz_stack *s);
/* Unit-modulus stiffness (E = 1) and mass (density included) of one layer on
 * an element of length l, local order w1 theta1 w2 theta2 ub1 ub2, row-major
 * 6 x 6 each. */
PZ_API void pz_layer_matrices(const pz_layer *ly, double l, double *K, double *M);
/* Adds a * [N_p(x2) - N_p(x1)] for a layer at offset z to v (ndof), x1 the
 * first node of element e0 and x2 the last node of element e1 - 1 of m;
 * N_p = N_b - z N_w'. */
PZ_API void pz_stretch_vector(const hda_model *m, int e0, int e1, double z, double a,
                              double *v);

/* hda_modulus_fn of a constant modulus: data is a double complex. */
PZ_API int pz_modulus_const(void *data, double f_hz, double temp_k, double complex *out);
/* Adds the layers of stack s over patch pt's elements: unit-modulus
 * stiffness into term t_ceramic (the ceramic) or t_cover (the covers), mass
 * with density; *kg_per_m receives the stack's mass per metre. */
PZ_API int pz_add_stack(hda_build *b, const hda_patch *pt, const pz_stack *s, int t_ceramic,
                        int t_cover, double *kg_per_m);

/* ---- Dense linear algebra ----------------------------------------------- */

/* Eigenvalues of a real n x n matrix A (column-major, may be destroyed):
 * balancing, Householder reduction to Hessenberg form and the Francis
 * double-shift QR iteration (dense.c), LAPACK's dgeev should that not
 * converge.  Returns HDA_OK, or HDA_ENUMERIC when neither converges. */
PZ_API int pz_eig(int n, double *A, double complex *lambda);
/* pz_eig's QR as compiled for AVX (qr_avx.c): the eigenvalues of the n x n
 * matrix A (destroyed; v holds n) into lambda, 0 or -1 unconverged. */
PZ_API int pz_qr_avx(int n, double *A, double *v, double complex *lambda);
/* Whether pz_eig runs that copy: on a CPU with AVX unless the environment
 * sets HDA_NO_AVX; the same bits either way.  enabled 0 or 1 sets it (1
 * only where the CPU has AVX), -1 only asks; returns the setting in force.
 * For tests, before any thread solves. */
PZ_API int pz_eig_simd(int enabled);
/* Solves the complex n x n system A x = b in place (A column-major,
 * destroyed): inline elimination with partial pivoting up to 8 x 8,
 * LAPACK's zgesv beyond; -1 if singular. */
PZ_API int pz_zsolve(int n, double complex *A, double complex *b);
/* Banded Cholesky (dpbtrf) in the core's 'U' layout, in place; returns 0,
 * or the 1-based index of the first pivot that is not positive.
 * pz_band_solve solves with that factor (dpbtrs). */
PZ_API int pz_band_ldlt(int n, int kd, double *ab);
PZ_API void pz_band_solve(int n, int kd, const double *ab, double *x);

/* ---- Modal state space (THEORY §5 stability) ---------------------------- */

/* |z|^2: a complex number's size for pivoting and convergence tests,
 * without the hypot of cabs. */
static inline double pz_abs2(double complex z)
{
    return creal(z) * creal(z) + cimag(z) * cimag(z);
}

/* The poles pz_ss_poles found last, where the next call of a tuning's
 * search (a setting moved a little) starts its root finder from. */
enum { PZ_WARM_MAX = 160 };
typedef struct pz_warm {
    int N;
    double complex z[PZ_WARM_MAX];
} pz_warm;

/* Modal data of a closed loop: n elastic modes (w > 0, zeta), nl
 * controllers with modal inputs b (n x nl, column-major: b[k + j n] =
 * phi_k^T B_j), outputs c (c[j + k nl] = C_j phi_k) and static residual D
 * (nl x nl: the static flexibility of the modes left out, D[i + j nl] =
 * C_i R B_j).  Rigid modes do not enter (check.c, rigid_decoupled). */
typedef struct pz_modal {
    int n, nl;
    const double *w, *zeta;
    const double *b, *c, *D;
    const pz_ctrl *const *ctrl;
    pz_warm *warm; /* may be NULL: no warm start */
} pz_modal;

/* Number of states of the closed loop of s. */
PZ_API int pz_ss_size(const pz_modal *s);
/* Closed-loop poles of s into lambda (pz_ss_size entries, caller's);
 * HDA_OK, HDA_ENOMEM or HDA_ENUMERIC. */
PZ_API int pz_ss_poles(const pz_modal *s, double complex *lambda);
/* Whether pz_ss_poles finds one loop's poles as the roots of its
 * characteristic function (1, the default) or by the QR iteration (0);
 * enabled < 0 only asks.  For tests. */
PZ_API int pz_ss_char(int enabled);
/* Largest Re lambda / |lambda| over the N poles lam of s (|lambda| floored
 * at 1e-6 of the highest modal frequency, for a pole at the origin). */
PZ_API double pz_ss_worst(const pz_modal *s, const double complex *lam, int N);
/* Stable means every pole has Re lambda <= PZ_STABLE_TOL |lambda|: modes
 * the loop cannot see keep Re lambda at round-off. */
#define PZ_STABLE_TOL 1e-9
/* 1 when stable, 0 when not, -status on failure; *worst (may be NULL)
 * receives pz_ss_worst(). */
PZ_API int pz_ss_stable(const pz_modal *s, double *worst);

/* ---- Reduced frequency response ----------------------------------------- */

/* The closed loop on a modal basis with static correction: receptance from a
 * force vector F to an output vector r, sensor and actuator signals of every
 * loop of the model, at a cost independent of the mesh. */
typedef struct pz_rom {
    const hda_model *m;
    int n, nl, nterm;
    double f_ref;
    hda_modes *modes;
    int *bend;              /* index of the r-th bending mode in modes (1-based r) */
    int nbend;
    double *w2;             /* n: omega_k^2 at f_ref */
    double *kt;             /* n x nterm: phi_k^T S_t phi_k */
    double complex *lam;    /* n: modal stiffness at the frequency last set */
    double complex *lam0;   /* n: the part of it from terms whose modulus is constant */
    int *vary, nvary;       /* the terms whose modulus changes with frequency */
    double lam_f;           /* the frequency lam was last set at, Hz */
    double *pF, *pr;        /* n: phi^T F, r^T phi */
    double *pB, *pC;        /* n x nl: phi^T B_j, C_j phi (column j) */
    double RrF, *RrB, *RCF, *RCB; /* static residuals x^T R y: 1, nl, nl, nl x nl */
    double complex *work;   /* nl x nl + 3 nl, then the open-loop sums of one frequency */
    double *open_f;         /* the open-loop sums' table (rom.c): frequencies, -1 free */
    double complex *open_h; /* and their sums */
} pz_rom;

/* Builds the reduced model of m at f_ref with nb bending modes for force
 * vector F and output r (ndof each).  Free with pz_rom_free(). */
PZ_API int pz_rom_new(const hda_model *m, double f_ref, int nb, const double *F,
                      const double *r, pz_rom **out);
PZ_API void pz_rom_free(pz_rom *rom);
/* Closed-loop (closed = 1) or open-loop receptance r^T u at f (Hz); y and v
 * (nl each, may be NULL) receive the sensor signals and actuator voltages
 * per unit force. */
PZ_API int pz_rom_eval(pz_rom *rom, double f_hz, int closed, double complex *w,
                       double complex *y, double complex *v);

/* Half-power loss factor of |w(f)| of the reduced model in [f_lo, f_hi], by
 * the core's search (hda_half_power_search) on a 64-point grid.  Returns
 * HDA_OK, or HDA_ENUMERIC when the band holds no peak or a half-power point
 * lies outside it. */
PZ_API int pz_rom_half_power(pz_rom *rom, int closed, double f_lo, double f_hi,
                             hda_half_power *out);
/* The frequency of the largest |w| in [f_lo, f_hi]: the refined peak where
 * there is one, an end of the band when the loop has flattened the
 * resonance. */
PZ_API int pz_rom_largest(pz_rom *rom, int closed, double f_lo, double f_hi, double *f_max);
/* Number of peaks of the closed-loop |w| in [f_lo, f_hi] on an npts log grid
 * (a peak must rise 0.1 % above the valleys beside it), or -status. */
PZ_API int pz_rom_count_peaks(pz_rom *rom, double f_lo, double f_hi, int npts);

/* ---- Checks, tuning, saturation, report --------------------------------- */

/* The full-model half-power loss factor of p's target on m (res.eta, and
 * res.eta_unsaturated for a saturated loop) and the "adds no damping" note,
 * once per prepare: the report's figures.  p must be prepared on m. */
PZ_API void pz_patch_figures(pz_patch *p, const hda_model *m);

/* What the checks share: this plugin's patches and loops in m, the force
 * and output vectors, the reduced model and its modal loop data. */
typedef struct pz_ctx {
    const hda_model *m;
    const hda_method *self;
    int np;
    pz_patch **p;
    int nl;                  /* this plugin's loops, one per patch */
    const pz_ctrl **ctrl;    /* nl */
    int *loop_of;            /* nl: index into m->loop */
    double x_in, x_out, band[2];
    double *F, *r;           /* ndof each */
    pz_rom *rom;
    int nband;               /* open-loop bending modes inside the band */
    double *w, *zeta, *b, *c, *D;
    pz_modal modal;
    pz_warm warm;            /* modal.warm */
} pz_ctx;

/* Whether method's patches are built on this code (their state begins with
 * a pz_patch): piezo-ad and acld.  Their loops are checked together, so
 * that a model mixing them sees every loop in its stability and margins. */
PZ_API int pz_method_shared(const hda_method *method);
/* Builds the context of m's patches of method self and of every method
 * pz_method_shared names; free with pz_ctx_free(). */
PZ_API int pz_ctx_new(const hda_model *m, const hda_method *self, pz_ctx **out);
PZ_API void pz_ctx_free(pz_ctx *c);
/* Everything patch_check does for all patches pz_ctx_new gathers in m at once:
 * polarity, tuning (highest target first), saturation, stability margins and
 * the figures of the report, stored in each patch's res; a patch whose loop
 * is unstable gets status HDA_ENUMERIC. */
PZ_API int pz_prepare(const hda_model *m, const hda_method *self);
/* HDA_OK, or the patch's status after pz_prepare (HDA_ENUMERIC: its loop is
 * unstable) recorded with the sentence saying why. */
PZ_API int pz_patch_status(const hda_patch *pt);
/* Tunes one controller (App. L): cut-off, then gain, then damping, each
 * maximising the reduced-model half-power loss factor of its target under
 * the no-new-peak, no-split and frequency-shift constraints, the other loops
 * as set.  Needs the polarity set (res.f_open and ctrl.polarity). */
PZ_API int pz_tune(pz_ctx *c, pz_patch *p);
/* Re-tunes every patch of c that asks for tuning, from the highest target
 * frequency to the lowest. */
PZ_API int pz_retune(pz_ctx *c);
/* Writes the report block (text, or JSON members without braces). */
PZ_API int pz_report(const pz_patch *p, const hda_model *m, FILE *out, int json);
/* Writes the JSON member "layers": the actuator and the sensor, each with
 * its transducer (material), thickness_m, width_m and face. */
PZ_API int pz_layers_json(const pz_patch *p, FILE *out);

/* The loop's gain margin after patch_check (see hda_method), 0 before or
 * when another loop makes it unstable. */
PZ_API double pz_patch_gain_margin(const pz_patch *p);
/* Re-tunes the patch's controller on the combined layout m; the loop's
 * verdict is patch_check's (pz_patch_status) to report. */
PZ_API int pz_patch_retune(hda_patch *pt, const hda_model *m);
/* The largest relative difference (*gap) between the patch's controller
 * settings on m and those re-tuning every loop of m from scratch gives,
 * highest target first, as design does on its combined layout; the derived
 * settings go to derived in words.  The patches' own results are left as
 * they were (hda_method.patch_tuning_gap). */
PZ_API int pz_patch_tuning_gap(const hda_patch *pt, const hda_model *m, double *gap, char *derived,
                               size_t size);

/* A transducer's name as a design block (design.methods.piezo-ad or
 * .acld) lists it. */
typedef char pz_name[64];

/* What an active method's design block said: transducers, amplifier, the
 * tuning's peak-shift bound. */
typedef struct pz_state {
    int parsed;
    const char *method;                  /* "piezo-ad" or "acld", for messages */
    hda_node node;                       /* the design block, for messages */
    int ntr;
    pz_name *tr;                         /* ntr transducers to propose (malloc'ed) */
    pz_amp amp;                          /* v_max 0: the transducer's */
    double shift_bound;
    double budget_kg;                    /* mass of the first transducer */
    int tr_default;                      /* transducers not named: the library's
                                            others are tried when the default
                                            does not fit the beam */
    int every_default;                   /* ... or always (set by the method) */
} pz_state;

/* Parses design block node of method (absent: the defaults, P-876.A12
 * through an ideal amplifier at its own v_max) with the allowed keys
 * (transducers, amplifier, max_shift and the method's own); every named
 * transducer must be in the library.  HDA_OK or a located HDA_EINPUT. */
PZ_API int pz_block_parse(pz_state *s, const hda_config *cfg, hda_node node, const char *method,
                          const char *const *keys);
/* Frees what pz_block_parse allocated and zeroes s. */
PZ_API void pz_block_clear(pz_state *s);
/* The transducers to try: those named, or by default the P-876.A12 and,
 * when it is wider than the beam (or always, with every_default), every
 * other transducer of the library (a narrow beam gets a narrower one
 * rather than none).  *out malloc'ed (the caller frees it), *n names. */
PZ_API int pz_block_names(const pz_state *s, const hda_config *cfg, pz_name **out, int *n);

/* ---- Proposals (propose.c): what piezo-ad and acld design share --------- */

/* Mass of one transducer as built: the ceramic and its two covers at their
 * own sizes (the sensor is not counted, §3.3). */
PZ_API double pz_transducer_mass(const pz_transducer *tr);
/* Reads library transducer name into tr; at locates the message of an
 * unknown name. */
PZ_API int pz_transducer_by_name(const hda_config *cfg, hda_node at, const char *name,
                                 pz_transducer *tr);
/* A number of a rule's params, or dflt (also when r is NULL). */
PZ_API double pz_rule_param(const hda_rule *r, const char *key, double dflt);
/* The target's peak as a coverage rule reads it: the whole lobe, or its
 * central energy part when params.peak is "energy". */
PZ_API void pz_rule_peak(const hda_rule *r, const hda_design_target *t, double span[2]);
/* Length len (x/L) bounded by the rule: peak_min-peak_max of the peak, or
 * beam_min-beam_max of the beam for a mode without a peak. */
PZ_API double pz_rule_length(const hda_rule *r, const hda_design_target *t, double len);
/* The span of length len for one of the rule's shifts: centred on the
 * peak's maximum and moved by shift x len, or for a mode without a peak
 * starting within root_max of the root; kept inside the beam. */
PZ_API void pz_rule_span(const hda_rule *r, const hda_design_target *t, double len,
                         double shift, double span[2]);
/* The coverage verdict (pass or fail) of rule r, with the AD rule's params
 * (peak, peak_min, peak_max, beam_min, beam_max, root_max), on span sp for
 * target tg, with the sentence that says it into msg. */
PZ_API hda_rule_status pz_rule_coverage(const hda_rule *r, const hda_design_target *tg,
                                        const double sp[2], char *msg, size_t len);

#endif
