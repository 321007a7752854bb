/* The rule engine's data: rulebooks, rule kinds and their results, design
 * targets and the candidate patches methods propose for them. */
#ifndef HDA_DESIGN_H
#define HDA_DESIGN_H

#include "hda/config.h"
#include "hda/model.h"
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum hda_rule_status {
    HDA_RULE_PASS = 0,
    HDA_RULE_WARN,
    HDA_RULE_FAIL,
    HDA_RULE_NA,        /* the rule's condition does not arise */
    HDA_RULE_NO_KIND    /* nobody provides the rule's kind: reported, never skipped */
} hda_rule_status;

const char *hda_rule_status_name(hda_rule_status s);

/* One rule of thumb as data. */
typedef struct hda_rule {
    char id[48];
    char section[24];
    char text[320];
    char kind[48];
    char method[32];    /* the method it constrains, "" for the whole layout */
    int error;          /* severity: 1 error (a violation fails), 0 warning */
    hda_node params;    /* the rule's `params:` mapping (may be absent) */
} hda_rule;

typedef struct hda_rulebook {
    char name[64];
    char file[1024];
    hda_doc *doc;
    int n;
    hda_rule *rule;
} hda_rulebook;

/* Loads rulebook `name` (datadir/NAME.yaml) or a file path (containing '/'
 * or ending in .yaml).  Free with hda_rulebook_free(). */
int hda_rulebook_load(const char *name, const char *datadir, hda_rulebook **out);
void hda_rulebook_free(hda_rulebook *rb);
/* The first rule of a kind (NULL when none). */
const hda_rule *hda_rulebook_kind(const hda_rulebook *rb, const char *kind);
/* A number from a rule's params (plain, or SI when it carries a unit), or
 * dflt when absent or malformed (the rulebook loader validated it). */
double hda_rule_number(const hda_rule *r, const char *key, double dflt);
/* The number params[key][i] of a list, or params[key] for i = 0 of a scalar;
 * dflt when absent. */
double hda_rule_list_number(const hda_rule *r, const char *key, int i, double dflt);
int hda_rule_list_len(const hda_rule *r, const char *key);
/* A string param ("lobe"), or dflt. */
const char *hda_rule_string(const hda_rule *r, const char *key, const char *dflt);

/* A target eigenfrequency as the methods see it. */
typedef struct hda_design_target {
    int mode;          /* 1-based bending mode */
    double f_hz;       /* bare beam's frequency */
    double band[2];    /* where its half-power peak is looked for, Hz */
    int has_peak;      /* 0: no strain-energy peak (a cantilever's mode 1) */
    double lobe[2];    /* the largest peak as its whole lobe, x/L */
    double energy_span[2]; /* its central part holding the rulebook's energy fraction */
    double peak_max;   /* x/L of its maximum */
    double amplitude;  /* design.amplitude of this mode, m; 0 when not given */
    double budget_kg;  /* mass budget of a patch; 0 = none */
} hda_design_target;

/* The band in which mode r's half-power peak is looked for: from the
 * geometric mean with the bending mode below (f/3 for mode 1) to
 * the geometric mean with the one above; md must hold mode r + 1. */
void hda_target_band(const hda_modes *md, int r, double band[2]);

/* A rule's peak span for a target: params.peak "energy" gives the central
 * energy part, anything else the whole lobe. */
void hda_rule_peak(const hda_rule *r, const hda_design_target *t, double span[2]);

/* What a rule check sees: the config, the rulebook, the bare beam and its
 * targets, and the layout under test with the target each patch serves. */
typedef struct hda_rule_ctx {
    const hda_config *cfg;
    const hda_rulebook *rules;
    const hda_model *bare;
    int ntarget;
    const hda_design_target *target;
    const hda_model *layout;  /* NULL for rules-only advice */
    const int *patch_target;  /* per layout patch: index into target[], or -1 */
    const void *engine;       /* the engine's run (an hda_design), for the core's kinds */
} hda_rule_ctx;

typedef struct hda_rule_result {
    hda_rule_status status;
    char message[1024];
} hda_rule_result;

/* A kind of rule a method (or the core) knows how to check.  per_patch
 * kinds are called once for each layout patch of their method (patch is its
 * index in ctx->layout); the others once with patch = -1. */
typedef struct hda_rule_kind {
    const char *name;
    int per_patch;
    int (*check)(void *state, const hda_rule_ctx *ctx, const hda_rule *rule, int patch,
                 hda_rule_result *out);
} hda_rule_kind;

/* One proposed patch: a plugin patch state (as patch_parse makes), its span
 * and mass, and a one-line description. */
typedef struct hda_candidate {
    void *patch;
    double span[2];
    double mass_kg;
    char summary[200];
} hda_candidate;

typedef struct hda_candidates {
    int n, cap;
    hda_candidate *c;
    /* Why the method proposed none, when it proposed none: the design's
     * report and its ADDS-DAMPING rule quote it.  Added at the end (ABI 1):
     * the host clears it, and a plugin that leaves it empty gets a generic
     * sentence. */
    char why[400];
} hda_candidates;

/* Appends a candidate; the list owns patch from then on (also on failure,
 * when it is freed with free_patch). */
int hda_candidates_add(hda_candidates *list, void *patch, const double span[2], double mass_kg,
                       const char *summary, void (*free_patch)(void *state, void *patch),
                       void *state);

/* ---- The engine: design, verify, recommend ------------------------------ */

struct hda_plugins;
struct hda_method;

/* One rule's verdict on one patch (patch >= 0) or on the layout (-1). */
typedef struct hda_rule_outcome {
    const hda_rule *rule;
    int patch;
    hda_rule_status status;
    char message[1024];
} hda_rule_outcome;

/* The best candidate of one method for one target. */
typedef struct hda_method_best {
    const struct hda_method *method;
    int ok;               /* a candidate was evaluated successfully */
    int evaluated;        /* candidates evaluated */
    double eta;           /* half-power loss factor of the patch alone */
    double span[2];
    double mass_kg;
    double a_max;         /* m at the response point, active methods */
    double gain_margin;   /* of an active patch's loop alone on the beam; 0 passive */
    char summary[200];
    char why[480];        /* why nothing was chosen, when !ok */
    char placed[200];     /* how the span was fitted beside earlier patches, "" if not moved */
    int candidate;        /* index into the method's candidate list */
} hda_method_best;

/* A strain-energy lobe of a target mode, x/L. */
typedef struct hda_target_lobe {
    double x0, x1, x_max;
    int rank;             /* 1 = the largest peak; 0 for a boundary lobe */
} hda_target_lobe;

/* What happened to one target. */
typedef struct hda_target_result {
    int mode;
    int forced_active;    /* given AD by the ordering rule */
    int nmethod;
    hda_method_best *best;  /* nmethod: one per method of the design */
    int chosen;           /* index into best, -1 when no method could serve */
    int patch;            /* index into the layout, -1 when none */
    double f_bare;        /* undamped eigenfrequency of the bare beam, Hz */
    double f_layout;      /* undamped eigenfrequency on the layout, Hz */
    double f_hybrid;      /* half-power response peak on the layout, Hz */
    double eta_bare;      /* the bare beam's loss factor of the mode (MSE) */
    double eta_alone, eta_hybrid, a_max;
    double gain_margin;   /* of the serving active patch on the layout; 0 passive */
    int has_hybrid;
    int nlobe;            /* the mode's strain-energy lobes on the bare beam */
    hda_target_lobe *lobe;
    char dropped[300];    /* why a chosen patch was left out of the layout, "" if not */
} hda_target_result;

typedef struct hda_design {
    const hda_config *cfg;
    hda_rulebook *rules;
    hda_model *bare;
    hda_model *layout;         /* the combined layout, NULL for recommend */
    int ntarget;
    hda_design_target target[HDA_MAX_TARGETS]; /* highest mode first */
    hda_target_result result[HDA_MAX_TARGETS];
    int *patch_target;         /* per layout patch: index into target[] or -1 */
    int kind;                  /* 0 design, 1 verify, 2 recommend */
    int retuned[HDA_MAX_TARGETS]; /* modes re-tuned, in order */
    int nretuned;
    char overlap_note[400];
    int evaluated;             /* candidate models evaluated */
    int noutcome;
    hda_rule_outcome *outcome;
    /* candidate lists, per target and method, owning their patch states */
    hda_candidates *cand;      /* ntarget x nmethods: hda_design_cands() */
    const struct hda_method **cand_method; /* nmethods */
    void **cand_state;
    int nmethods;
    double budget_kg;
    /* design: the layout as written (-o), loaded back and verified; the
     * numbers and rules above are that verification's */
    hda_config *layout_cfg;
    struct hda_design *verified;
    char *layout_text;         /* the layout as written and verified */
    int jobs;                  /* threads evaluating candidates (hda_design_run_jobs) */
} hda_design;

/* Runs the §5.1 flowchart on a config's beam: targets from the highest down,
 * each method's candidates evaluated on the model, the choice, combination,
 * overlap and thin-layer checks, re-tuning high to low, final verification
 * and every rule of the rulebook.  Free with hda_design_free(). */
int hda_design_run(const hda_config *cfg, const struct hda_plugins *plugins, const char *datadir,
                   hda_design **out);
/* hda_design_run() with the candidates of each target and method evaluated
 * on jobs threads (hda_parallel_jobs(): <= 0 is every online processor) when
 * the method sets HDA_METHOD_CONCURRENT; hda_design_run() is jobs = 1.  The
 * design, its messages and its warnings are the same for every jobs. */
int hda_design_run_jobs(const hda_config *cfg, const struct hda_plugins *plugins,
                        const char *datadir, int jobs, hda_design **out);
/* Checks the layout given in cfg's patches against the rules and the model. */
int hda_verify_run(const hda_config *cfg, const struct hda_plugins *plugins, const char *datadir,
                   hda_design **out);
/* Rules-only advice from the bare beam: targets, peaks, budgets, order and
 * each method's proposals, without evaluating any. */
int hda_recommend_run(const hda_config *cfg, const struct hda_plugins *plugins,
                      const char *datadir, hda_design **out);
void hda_design_free(hda_design *d);
/* The candidate list of target t (index into d->target) and method k (index
 * into d->cand_method). */
hda_candidates *hda_design_cands(const hda_design *d, int t, int k);
/* The gain margin every active loop of a design keeps (the rulebook's
 * loop-stability min_gain_margin, 2 without that rule) and the ratio over the
 * bare beam's loss factor a patch must reach (adds-damping min_ratio, 1.5). */
double hda_design_min_gain_margin(const hda_design *d);
double hda_design_min_damping_ratio(const hda_design *d);
/* Number of rule outcomes with status fail. */
int hda_design_failures(const hda_design *d);
/* Writes the layout as a config (the input's keys, with `patches:` filled). */
int hda_design_write_layout(const hda_design *d, FILE *out);
/* With a temperature range (hda_config_temperatures), target t's half-power
 * loss factor on the layout at each temperature into temps (K), hp and ok
 * (as hda_response_over_temperature); returns their number, 0 with one
 * temperature or no damped peak for t, or -status on failure. */
int hda_design_over_temperature(hda_design *d, int t, double *temps, hda_half_power *hp,
                                unsigned char *ok);
/* Every target's hda_design_over_temperature at once: what design's text,
 * JSON and HTML reports print.  n[t] is 0 for a target without a table. */
typedef struct hda_design_temps {
    int n[HDA_MAX_TARGETS];
    double t[HDA_MAX_TEMPERATURES]; /* K */
    hda_half_power hp[HDA_MAX_TARGETS][HDA_MAX_TEMPERATURES];
    unsigned char ok[HDA_MAX_TARGETS][HDA_MAX_TEMPERATURES];
} hda_design_temps;
/* Fills *dt; HDA_OK or the first failure's status. */
int hda_design_temps_of(hda_design *d, hda_design_temps *dt);

#ifdef __cplusplus
}
#endif
#endif
