/* Parameter sweeps: one config value varied over a list, each point the
 * config's own text with that node rewritten, loaded and analysed afresh
 * (run.h), on several threads. */
#ifndef HDA_SWEEP_H
#define HDA_SWEEP_H

#include "hda/config.h"
#include "hda/run.h"

#ifdef __cplusplus
extern "C" {
#endif

struct hda_plugins;

/* A parameter of a patch that a method declares for `hda sweep --param
 * NAME [--layer LAYER]` (hda_method.patch_params, a table ended by an entry
 * with a NULL name).  Entries of one name differ by layer; the first is the
 * default. */
typedef struct hda_patch_param {
    const char *name;   /* --param NAME, e.g. "thickness" */
    const char *layer;  /* --layer LAYER this entry is for; NULL when the name has no layers */
    const char *key;    /* the key path under the patch mapping rewritten, e.g. "core.thickness" */
    const char *label;  /* what the plot's axis names, e.g. "core layer thickness" */
    int names;          /* 1: the values are names (e.g. library materials), --values only */
    hda_range range;    /* numbers: dimension and plausible range, SI (config.h) */
    const char *what;   /* a value in messages: "'2 kHz' is not WHAT", e.g. "a layer thickness" */
    const char *unit;   /* the SI unit of the numbers in CSV and JSON, e.g. "m" */
    const char *display_unit; /* unit of tables, plots and generated values, e.g. "mm" */
    double display_scale;     /* display value = display_scale * SI value, e.g. 1e3 */
    const char *example;      /* values in messages, e.g. "ISD112,C-1002-01" */
} hda_patch_param;

/* What a sweep varies. */
typedef enum hda_sweep_kind {
    HDA_SWEEP_LENGTH = 0, /* the span's length: x/L or a length */
    HDA_SWEEP_POSITION,   /* the span's centre: x/L or a length from x = 0 */
    HDA_SWEEP_SET,        /* any key path, the values written as YAML text */
    HDA_SWEEP_PATCH       /* a parameter the patch's method declares */
} hda_sweep_kind;

#define HDA_SWEEP_MAX_POINTS 200
#define HDA_SWEEP_VALUE_TEXT 160

/* The request, as `hda sweep` reads it from its options (strings as
 * given; NULL where not given). */
typedef struct hda_sweep_spec {
    const char *param;        /* length, position, set, or a declared NAME */
    int patch;                /* 0-based; unused by set */
    const char *layer;        /* a declared parameter's layer; NULL: its default */
    const char *key;          /* set: the key path, sequence items numbered from 0 */
    int anchor;               /* length: -1 keeps the start, 0 the centre, 1 the end */
    const char *scale;        /* length: the key path of a number scaled with the length */
    const char *values;       /* comma- (or ';'-) separated values, or NULL ... */
    const char *from, *to;    /* ... evenly spaced from .. to */
    int points;               /* ... this many (0: 11) */
    const char *modes;        /* "1,3", "1-3"; NULL: 1 to analysis.modes */
} hda_sweep_spec;

typedef struct hda_sweep_value {
    char text[HDA_SWEEP_VALUE_TEXT]; /* written into the config */
    double x;                        /* the abscissa (x/L, SI), NAN for a name */
    double span[2];                  /* length and position: the patch's span, x/L */
} hda_sweep_value;

typedef struct hda_sweep_cell {
    double f, hp, mse;               /* Hz; half-power and MSE loss factors */
    int has_f, has_hp, has_mse;
    /* With a temperature range (hda_sweep.ntemp > 1): the half-power loss
     * factor at each temperature, ok_t[k] 0 where there is no peak, valid
     * when has_t (the sweep's own arrays, ntemp entries each). */
    int has_t;
    hda_half_power *hp_t;
    unsigned char *ok_t;
} hda_sweep_cell;

typedef struct hda_sweep_point {
    int status;        /* HDA_OK, or the point's fatal status (input, plugin, memory) */
    double mass;       /* kg, the varied patch's */
    int has_mass;
    int active;        /* the layout has active loops: no MSE */
    hda_sweep_cell *cell; /* one per mode of the sweep */
    char *notes;       /* lines "NOTE\n" (without the value's label) or NULL */
    char *error;       /* with status: the message (libhda's own) */
} hda_sweep_point;

/* Where a value goes: bytes [start, end) of the source are replaced by
 * prefix, the value's text and suffix. */
typedef struct hda_sweep_edit {
    size_t start, end;
    char prefix[256], suffix[256];
} hda_sweep_edit;

/* A prepared sweep: the values and, after hda_sweep_run(), the points. */
typedef struct hda_sweep {
    const hda_config *cfg;     /* the original config */
    hda_sweep_kind kind;
    const char *param;         /* its name */
    const hda_patch_param *pp; /* HDA_SWEEP_PATCH: the declaration */
    const char *method;        /* the varied patch's method, NULL without patches */
    int patch;
    const char *key, *scale;
    int anchor;
    int nvalue;
    hda_sweep_value *value;
    int numeric;               /* every value has a number */
    char unit[64];             /* of the numbers: "x/L", SI, a suffix common to set values */
    int nmode;
    int mode[HDA_MAX_MODES];
    hda_sweep_point *point;
    int usage_error;           /* the last failure is about the request, not the config */
    /* The rest is the sweep's own. */
    const char *layer;         /* HDA_SWEEP_PATCH: pp->layer */
    int layer_given;           /* --layer was given */
    const char *method_of_param; /* HDA_SWEEP_PATCH: a method that declares it */
    double span0[2];           /* the patch's span in the config, x/L */
    double length;             /* the beam's, m */
    hda_sweep_edit edit, scale_edit;
    double scale0;             /* --scale: its number in the config */
    char scale_unit[64];
    const struct hda_plugins *plugins;
    const char *datadir;
    const char *file;          /* the name the points' configs are loaded under */
    int ntemp;                 /* the config's temperatures (hda_config_temperatures) */
    double temp[HDA_MAX_TEMPERATURES]; /* K */
    hda_half_power *temp_hp;   /* nvalue x nmode x ntemp, with a range */
    unsigned char *temp_ok;
} hda_sweep;

/* The declaration of --param name (with --layer layer, NULL: the default)
 * among the loaded methods, or NULL; *method receives its method's name. */
const hda_patch_param *hda_sweep_param_find(const struct hda_plugins *plugins, const char *name,
                                            const char *layer, const char **method);

/* The checks of a request that need no config (the parameter known, its
 * options consistent); sets s's kind, pp and layer.  HDA_OK or HDA_EINPUT
 * with s->usage_error set.  hda_sweep_new() runs them too. */
int hda_sweep_check_spec(const struct hda_plugins *plugins, const hda_sweep_spec *spec,
                         hda_sweep *s);

/* Checks the request against cfg and prepares the values and the rewrite.
 * HDA_OK, or HDA_EINPUT with a sentence naming the option and the value
 * (s->usage_error set) or a located config error.  Free with
 * hda_sweep_free() in every case. */
int hda_sweep_new(const hda_config *cfg, const struct hda_plugins *plugins, const char *datadir,
                  const hda_sweep_spec *spec, hda_sweep *s);

/* The config text of value i (caller frees), NULL when out of memory. */
char *hda_sweep_point_text(const hda_sweep *s, int i);

/* Called on the calling thread for each point i in order, once it is
 * done (its notes and cells are set): e.g. to move a progress bar. */
typedef void (*hda_sweep_done_fn)(void *data, const hda_sweep *s, int i);

typedef struct hda_sweep_run_opts {
    int jobs;                /* threads: hda_parallel_jobs(jobs) */
    int verbose;             /* 1: the points' config warnings show too */
    /* NULL: notes are kept in the points only; else each is also printed
     * on stderr among the warnings, in point order, as
     * "PREFIX LABEL: NOTE" (hda_sweep_value_label). */
    const char *note_prefix;
    hda_sweep_done_fn done;  /* may be NULL */
    void *data;
} hda_sweep_run_opts;

/* Evaluates every point on ro->jobs threads (points of a method without
 * HDA_METHOD_CONCURRENT one at a time), the results the same bits and
 * stderr the same lines for every jobs.  A point that a method cannot
 * evaluate has empty cells and notes; HDA_OK then.  Returns HDA_OK or the
 * lowest failing point's status (an input, plugin or memory failure), its
 * message in hda_errmsg() and *failed its index; the points before it are
 * done. */
int hda_sweep_run(hda_sweep *s, const hda_sweep_run_opts *ro, int *failed);

/* Value i as messages name it: "length 0.1 x/L", "core thickness 0.5 mm",
 * "core ISD112", "patches[0].controller.gain 4". */
void hda_sweep_value_label(const hda_sweep *s, int i, char *buf, size_t len);

void hda_sweep_free(hda_sweep *s);

#ifdef __cplusplus
}
#endif
#endif
