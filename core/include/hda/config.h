/* YAML configs: unit strings, located nodes for error messages, the material
 * and transducer libraries, and the parsed beam/mesh/analysis/design contract. */
#ifndef HDA_CONFIG_H
#define HDA_CONFIG_H

#include <complex.h>
#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ---- Units ------------------------------------------------------------ */

/* Physical dimensions a config value may have.  HDA_DIM_NONE is a plain
 * number (ratios, loss factors, counts). */
typedef enum hda_dim {
    HDA_DIM_NONE = 0,
    HDA_DIM_LENGTH,      /* m */
    HDA_DIM_PRESSURE,    /* Pa: moduli */
    HDA_DIM_DENSITY,     /* kg/m^3 */
    HDA_DIM_TEMPERATURE, /* K; "20 degC" is 293.15 */
    HDA_DIM_FREQUENCY,   /* Hz */
    HDA_DIM_CAPACITANCE, /* F */
    HDA_DIM_MASS,        /* kg */
    HDA_DIM_VOLTAGE,     /* V */
    HDA_DIM_TIME,        /* s */
    HDA_DIM_CHARGE_PER_FORCE, /* C/N = m/V: d31 */
    HDA_DIM_COMPLIANCE,  /* m^2/N: s11 */
    HDA_DIM_FIELD_PER_STRESS, /* V m/N: g31 */
    HDA_DIM_AREAL_DENSITY, /* kg/m^2 */
    HDA_DIM_CURRENT,     /* A */
    HDA_DIM_STIFFNESS,   /* N/m: a spring, e.g. of a point absorber */
    HDA_DIM_DAMPING,     /* N*s/m: a dashpot */
    HDA_DIM_RECEPTANCE,  /* m/N: a displacement FRF */
    HDA_DIM_ANGLE,       /* rad: a phase */
    HDA_DIM_COUNT_
} hda_dim;

/* Parses "286.8 mm", "3 MPa", "20 degC", "2 kHz" or a plain number (taken as
 * SI) into SI units of dimension dim.  On failure returns HDA_EINPUT and
 * writes a reason ("unit 'mm' is a length, expected a frequency") to why. */
int hda_unit_parse(const char *text, hda_dim dim, double *si, char *why, size_t whylen);

/* The SI unit name of a dimension ("m", "Pa", "K"...) and its description
 * ("length"), for messages. */
const char *hda_dim_unit(hda_dim dim);
const char *hda_dim_name(hda_dim dim);

/* The word of known[0..n) nearest to word (a typo of it: at most a third of
 * its letters changed, moved or missing, at least one), the first of the
 * nearest on a tie; NULL when none is that near.  Unit symbols and the
 * command names of hda share it. */
const char *hda_suggest(const char *word, const char *const *known, int n);

/* ---- Located YAML nodes ----------------------------------------------- */

typedef struct hda_doc hda_doc; /* one loaded YAML file */

/* A node of a loaded document together with its key path ("beam.width",
 * "patches[1].core.thickness").  Plain value; valid while its document lives.
 * id 0 means "absent". */
typedef struct hda_node {
    const hda_doc *doc;
    int id;
    char path[192];
} hda_node;

typedef enum hda_node_kind {
    HDA_NODE_NONE = 0,
    HDA_NODE_SCALAR,
    HDA_NODE_SEQ,
    HDA_NODE_MAP
} hda_node_kind;

/* Loads file; a YAML syntax error is HDA_EINPUT with file:line:column.  The
 * caller frees the document with hda_doc_free(). */
int hda_doc_load(const char *file, hda_doc **out);
/* Same, from text in memory; name is used in messages. */
int hda_doc_load_string(const char *text, const char *name, hda_doc **out);
void hda_doc_free(hda_doc *doc);
const char *hda_doc_file(const hda_doc *doc);
/* The text doc was loaded from, NUL-terminated and owned by doc; its length
 * in bytes into *len (len may be NULL).  "" for a NULL doc. */
const char *hda_doc_source(const hda_doc *doc, size_t *len);

hda_node hda_doc_root(const hda_doc *doc);
hda_node_kind hda_node_kind_of(hda_node n);
int hda_node_present(hda_node n);
int hda_node_line(hda_node n);   /* 1-based */
int hda_node_column(hda_node n); /* 1-based */
/* Byte range [*start, *end) of n's text in hda_doc_source(n.doc): a scalar
 * with any quotes, a flow collection with its brackets, a block collection
 * from its first item to the end of its last.  Replacing that range with
 * other YAML text of the same kind and reloading rewrites n alone.  Returns
 * HDA_OK, or HDA_EINPUT when n is absent or the source is not UTF-8. */
int hda_node_source_range(hda_node n, size_t *start, size_t *end);

/* The value of key in a mapping (absent node if missing or n is no map). */
hda_node hda_node_get(hda_node map, const char *key);
/* Number of items of a sequence or pairs of a mapping. */
int hda_node_len(hda_node n);
hda_node hda_node_at(hda_node seq, int i);
/* The i-th key of a mapping and its value. */
const char *hda_node_key_at(hda_node map, int i, hda_node *value);
/* The text of a scalar, NULL for other kinds. */
const char *hda_node_scalar(hda_node n);

/* Formats "file:line:column: path: message" for node n, records it with
 * hda_error() and returns HDA_EINPUT. */
int hda_node_error(hda_node n, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* Fails (HDA_EINPUT) unless n is a mapping whose keys are all in the
 * NULL-terminated list allowed; the message lists the allowed keys. */
int hda_node_check_keys(hda_node n, const char *const *allowed);
/* Fails unless n is a mapping (what describes the expected content). */
int hda_node_expect_map(hda_node n, const char *what);

/* Flags for the typed getters. */
enum {
    HDA_REQUIRED = 1u << 0, /* missing key is an error */
    HDA_POSITIVE = 1u << 1, /* value > 0 */
    HDA_NONNEG = 1u << 2,   /* value >= 0 */
    HDA_FRACTION = 1u << 3, /* value in [0, 1] */
    /* For the range-checked getters below: the range bounds the magnitude
     * and the value may have either sign (d31, g31). */
    HDA_MAGNITUDE = 1u << 4
};

/* Reads a number of dimension dim from scalar node n into *out (SI). */
int hda_node_number(hda_node n, hda_dim dim, unsigned flags, double *out);
/* Reads map[key]; when absent and not HDA_REQUIRED, leaves *out unchanged. */
int hda_cfg_number(hda_node map, const char *key, hda_dim dim, unsigned flags, double *out);
int hda_cfg_int(hda_node map, const char *key, unsigned flags, long *out);
int hda_cfg_string(hda_node map, const char *key, unsigned flags, const char **out);
int hda_cfg_bool(hda_node map, const char *key, unsigned flags, int *out);
/* A scalar or a sequence of numbers: up to max values into out, count in *n. */
int hda_cfg_numbers(hda_node map, const char *key, hda_dim dim, unsigned flags, double *out,
                    int max, int *n);

/* ---- Plausible ranges and limits -------------------------------------- */

/* The plausible range of a physical input: a value of dimension dim outside
 * [lo, hi] (SI, inclusive) is refused with a message naming the range in
 * readable units and, for a plain number that a unit would bring into range,
 * a hint ("did you mean '600 mm'?").  what names the quantity without an
 * article ("beam length").  docs/user-guide.md, "Limits and bad input",
 * lists every range. */
typedef struct hda_range {
    hda_dim dim;
    double lo, hi;
    const char *what;
} hda_range;

/* The ranges every reader of a config shares: the core, its libraries and
 * the plugins, so that a thickness means the same everywhere. */
#define HDA_RANGE_BEAM_LENGTH ((hda_range){HDA_DIM_LENGTH, 1e-3, 100.0, "beam length"})
#define HDA_RANGE_LENGTH ((hda_range){HDA_DIM_LENGTH, 1e-3, 100.0, "length"})
#define HDA_RANGE_WIDTH ((hda_range){HDA_DIM_LENGTH, 1e-5, 10.0, "width"})
#define HDA_RANGE_THICKNESS ((hda_range){HDA_DIM_LENGTH, 1e-6, 1.0, "thickness"})
#define HDA_RANGE_GLUE ((hda_range){HDA_DIM_LENGTH, 0.0, 1e-3, "glue thickness"})
#define HDA_RANGE_AMPLITUDE ((hda_range){HDA_DIM_LENGTH, 1e-9, 1.0, "amplitude"})
#define HDA_RANGE_YOUNGS_MODULUS                                                             \
    ((hda_range){HDA_DIM_PRESSURE, 1e6, 1e13, "Young's modulus"})
#define HDA_RANGE_MODULUS ((hda_range){HDA_DIM_PRESSURE, 100.0, 1e13, "modulus"})
#define HDA_RANGE_DENSITY ((hda_range){HDA_DIM_DENSITY, 1.0, 3e4, "density"})
#define HDA_RANGE_LOSS_FACTOR ((hda_range){HDA_DIM_NONE, 0.0, 10.0, "loss factor"})
#define HDA_RANGE_TEMPERATURE ((hda_range){HDA_DIM_TEMPERATURE, 73.15, 773.15, "temperature"})
#define HDA_RANGE_FREQUENCY ((hda_range){HDA_DIM_FREQUENCY, 1e-3, 1e7, "frequency"})
#define HDA_RANGE_REDUCED_FREQUENCY                                                          \
    ((hda_range){HDA_DIM_FREQUENCY, 1e-15, 1e15, "reduced frequency"})
#define HDA_RANGE_SHIFT_FACTOR ((hda_range){HDA_DIM_NONE, 1e-20, 1e20, "shift factor a_T"})
#define HDA_RANGE_RELAXATION_TIME ((hda_range){HDA_DIM_TIME, 1e-15, 1e6, "relaxation time"})
#define HDA_RANGE_DELAY ((hda_range){HDA_DIM_TIME, 0.0, 1.0, "delay"})
#define HDA_RANGE_MASS ((hda_range){HDA_DIM_MASS, 1e-6, 1e3, "mass"})
#define HDA_RANGE_VOLTAGE ((hda_range){HDA_DIM_VOLTAGE, 1.0, 1e4, "voltage"})
#define HDA_RANGE_CAPACITANCE ((hda_range){HDA_DIM_CAPACITANCE, 1e-12, 1e-3, "capacitance"})
#define HDA_RANGE_D31 ((hda_range){HDA_DIM_CHARGE_PER_FORCE, 1e-13, 1e-8, "d31"})
#define HDA_RANGE_S11 ((hda_range){HDA_DIM_COMPLIANCE, 1e-13, 1e-8, "compliance s11"})
#define HDA_RANGE_G31 ((hda_range){HDA_DIM_FIELD_PER_STRESS, 1e-4, 1.0, "g31"})
#define HDA_RANGE_GAIN ((hda_range){HDA_DIM_NONE, 0.0, 1e4, "gain"})

/* The most hda reads of one file (config, library, rulebook): the slowest
 * YAML of this size (a flow list of 130,000 numbers) parses in a quarter of
 * a second; a real config holds a few kilobytes. */
#define HDA_MAX_INPUT_BYTES (256 * 1024)
/* Counts a config may ask for, set where `hda analyze` and `hda design`
 * still finish in seconds (docs/user-guide.md, "Limits and bad input"). */
#define HDA_MAX_MODES 20
#define HDA_MAX_ELEMENTS 1000
/* Modes one `hda design` damps (design.targets; by default the first
 * analysed modes up to this many). */
#define HDA_MAX_DESIGN_TARGETS 8
/* Entries of a config's own `materials:` or `transducers:`. */
#define HDA_MAX_LIBRARY_ENTRIES 256

/* Parses text as a number of r.dim (see hda_unit_parse) that must lie in
 * r (by magnitude with HDA_MAGNITUDE in flags).  On failure returns
 * HDA_EINPUT with the reason in why and in hda_errmsg(); *si unchanged. */
int hda_unit_parse_in(const char *text, hda_range r, unsigned flags, double *si, char *why,
                      size_t whylen);
/* Formats an SI value of dimension dim with a readable unit ("1 mm",
 * "70 GPa", "-200 degC") into buf; returns buf. */
const char *hda_unit_format(double si, hda_dim dim, char *buf, size_t len);

/* hda_node_number, hda_cfg_number and hda_cfg_numbers that also refuse a
 * value outside r (located, with the range in the message). */
int hda_node_number_in(hda_node n, hda_range r, unsigned flags, double *out);
int hda_cfg_number_in(hda_node map, const char *key, hda_range r, unsigned flags, double *out);
int hda_cfg_numbers_in(hda_node map, const char *key, hda_range r, unsigned flags, double *out,
                       int max, int *n);

/* ---- Materials -------------------------------------------------------- */

typedef enum hda_ve_model {
    HDA_VE_NONE = 0,   /* elastic material: youngs_modulus, loss_factor */
    HDA_VE_CONSTANT,   /* shear_modulus, loss_factor */
    HDA_VE_MASTER,     /* tabulated G'(f_R), G''(f_R) with temperature shift */
    HDA_VE_ZENER       /* fractional Zener G0, Ginf, alpha, tau */
} hda_ve_model;

typedef struct hda_material {
    char name[64];
    char source[512];
    double density;        /* kg/m^3 */
    double youngs_modulus; /* Pa; for a viscoelastic core 3 G' at the reference point unless given */
    double loss_factor;    /* structural loss factor of an elastic material */
    hda_ve_model model;
    /* HDA_VE_CONSTANT */
    double shear_modulus, shear_loss_factor;
    /* HDA_VE_MASTER: ln-space tables */
    int nf;
    double *log_fr, *log_g1, *log_g2;
    int nt;               /* 0: WLF */
    double *temp, *log_at; /* temperatures in K, ascending, with ln a_T */
    double wlf_c1, wlf_c2, wlf_tref;
    /* HDA_VE_ZENER */
    double g0, ginf, alpha, tau;
    /* `thickness:` of a viscoelastic entry: the layer thicknesses (m) the
     * product comes in, for design proposals; nthickness 0 when not given. */
    int nthickness;
    double thickness[8];
} hda_material;

/* Complex Young's modulus E(1 + i eta) of an elastic material, or complex
 * shear modulus G* of a viscoelastic one, at frequency f (Hz) and temperature
 * T (K).  HDA_EINPUT when T or f lies outside a material's table. */
int hda_material_modulus(const hda_material *m, double f_hz, double temp_k, double complex *out);

typedef struct hda_library hda_library;

/* The material called name (NULL and HDA_EINPUT-free NULL return when absent). */
const hda_material *hda_library_material(const hda_library *lib, const char *name);
/* The YAML node of transducer name (absent node when unknown). */
hda_node hda_library_transducer(const hda_library *lib, const char *name);
/* Comma-separated names for "expected one of ..." messages; owned by lib. */
const char *hda_library_material_names(const hda_library *lib);
const char *hda_library_transducer_names(const hda_library *lib);

/* Resolves a `material:` value: a library name or an inline mapping.  With
 * want_viscoelastic set, only a viscoelastic (shear) material is accepted,
 * otherwise only an elastic one. */
int hda_library_resolve(const hda_library *lib, hda_node value, int want_viscoelastic,
                        const hda_material **out);

/* ---- The parsed config ------------------------------------------------ */

/* The kind of support at one end of the beam (`beam.boundary`).  What each
 * holds is hda_bc_fixed_slots() in model.h.  New kinds are appended so that
 * the values stay what plugins were built with. */
typedef enum hda_bc {
    HDA_BC_CLAMPED = 0, /* w, theta and the base's u_b held */
    HDA_BC_PINNED,      /* w and u_b held: the pivot of a pinned-roller beam */
    HDA_BC_FREE,        /* nothing held */
    HDA_BC_SLIDING,     /* theta held, w and the axial motion free */
    HDA_BC_ROLLER       /* w held, the axial motion and theta free */
} hda_bc;

/* Which layers a clamped end grips (`beam.clamp_holds`). */
typedef enum hda_clamp_holds {
    HDA_CLAMP_BASE = 0, /* the base beam only: w, theta, u_b */
    HDA_CLAMP_ALL       /* every field of the end node: each layer that reaches the clamp */
} hda_clamp_holds;

typedef enum hda_peak_def {
    HDA_PEAK_LOBE = 0, /* the whole lobe between curvature zeros */
    HDA_PEAK_ENERGY    /* the central part of a lobe holding a fraction of its energy */
} hda_peak_def;

#define HDA_MAX_TARGETS 32

typedef struct hda_patch_cfg {
    const char *method; /* owned by the document */
    double span[2];     /* x/L */
    int target;         /* `target:` the mode it damps, 0 when absent */
    hda_node node;      /* the whole patch mapping, for the plugin */
} hda_patch_cfg;

typedef struct hda_config {
    hda_doc *doc;
    hda_library *lib;
    char name[128];
    struct {
        double length, width, thickness; /* m */
        const hda_material *material;
        hda_bc bc[2];
        hda_clamp_holds clamp_holds;
        hda_node node;
    } beam;
    struct {
        int elements;
    } mesh;
    struct {
        int modes;
        double temperature;  /* K */
        double force_at;     /* x/L, never on an end that holds w */
        double response_at;  /* x/L, never on an end that holds w; default the tip */
        double band[2];      /* Hz */
        hda_peak_def peak_def;
        double peak_energy;  /* fraction for HDA_PEAK_ENERGY */
    } analysis;
    int npatch;
    hda_patch_cfg *patch;
    struct {
        int present;
        int ntarget;
        int target[HDA_MAX_TARGETS];
        char rulebook[64];
        int budget_transducer; /* budget: transducer */
        double budget_kg;      /* else a mass */
        double amplitude[HDA_MAX_TARGETS + 1]; /* by mode index, m; 0 = not given */
        hda_node methods;
        hda_node node;
    } design;
} hda_config;

/* Loads a config and the shipped libraries from datadir (materials.yaml,
 * transducers.yaml), applying the config's `materials:`/`transducers:` on top.
 * Validates everything the core owns; plugin blocks are validated when the
 * model is built.  The caller frees the result with hda_config_free(). */
int hda_config_load(const char *file, const char *datadir, hda_config **out);
int hda_config_load_string(const char *text, const char *name, const char *datadir,
                           hda_config **out);
void hda_config_free(hda_config *cfg);

/* The most points of a temperature range (analysis.temperature_points). */
#define HDA_MAX_TEMPERATURES 21
/* The temperatures (K) the analysis covers into t[0..max-1]: the one
 * temperature, or the points of the range `analysis.temperature: [low,
 * high]` (analysis.temperature_points, default 5, evenly spaced, ends
 * included).  Returns how many; cfg->analysis.temperature is the range's
 * middle, where modes, peaks and controllers are found. */
int hda_config_temperatures(const hda_config *cfg, double *t, int max);

/* The config names of a support kind ("clamped") and of a clamp_holds
 * value ("base"); static strings, "?" for a value out of range. */
const char *hda_bc_name(hda_bc bc);
const char *hda_clamp_holds_name(hda_clamp_holds holds);

#ifdef __cplusplus
}
#endif
#endif
