/* hda optimize: the best layout under the rule design's budget and physical
 * constraints, searched with NLopt, and the rules' gap to it. */
#ifndef HDA_OPTIMIZE_H
#define HDA_OPTIMIZE_H

#include "hda/design.h"

#ifdef __cplusplus
extern "C" {
#endif

struct hda_plugins;

/* What the optimum maximises. */
typedef enum hda_objective {
    HDA_OBJECTIVE_MIN = 0, /* the smallest target loss factor (max-min) */
    HDA_OBJECTIVE_SUM      /* the weighted sum of the target loss factors */
} hda_objective;

/* The evaluation budget hda_optimize_defaults() gives: fits the paper
 * cantilever into 10 s on two cores (docs/optimize.md). */
#define HDA_OPTIMIZE_EVALUATIONS 120
/* The most discrete choices searched continuously (--keep). */
#define HDA_OPTIMIZE_MAX_KEEP 64

typedef struct hda_optimize_opts {
    int jobs;               /* threads (hda_parallel_jobs(): <= 0 every processor) */
    int evaluations;        /* layout models the search may build, >= 10 */
    hda_objective objective;
    /* HDA_OBJECTIVE_SUM: weight[r] of mode r (1 when 0 or not a target) */
    double weight[HDA_MAX_TARGETS + 1];
    int ordering_rule;      /* 1: once an active method serves a target, lower ones are active (METHOD-ORDER) */
    int keep;               /* discrete choices (methods, layers, transducers) searched after screening */
} hda_optimize_opts;

/* jobs 0, HDA_OPTIMIZE_EVALUATIONS, the min objective with unit weights,
 * the ordering rule kept, 2 choices searched. */
hda_optimize_opts hda_optimize_defaults(void);

/* One target: its loss factor (or figure of merit) on the rule design's
 * layout and on the optimum's, both from hda verify of the written layout. */
typedef struct hda_optimum_target {
    int mode;
    int has_rules, has_optimum;   /* 0: no half-power peak (the eta is 0) */
    double eta_rules, eta_optimum;
    double gap_percent;           /* (eta_optimum - eta_rules) / eta_optimum, %; 0 when either is 0 */
} hda_optimum_target;

typedef struct hda_optimum {
    hda_design *rules;            /* the rule design, as hda design reports it */
    hda_design *optimum;          /* hda verify of the optimum's layout (its rules broken) */
    hda_config *optimum_cfg;      /* the optimum's layout, read back (optimum's cfg) */
    char *layout_text;            /* the optimum's layout, as -o writes it */
    int ntarget;
    hda_optimum_target target[HDA_MAX_TARGETS]; /* highest mode first */
    double objective_rules, objective_optimum;
    int evaluations;              /* layout models built by the search */
    int choices;                  /* discrete combinations of methods and layers */
    int screened, searched;       /* of them: evaluated at their start, searched continuously */
    int from_rules;               /* 1: nothing better was found; the optimum is the rule layout */
} hda_optimum;

/* Runs the rule design, then searches patch positions and lengths (NLopt:
 * DIRECT-L globally, BOBYQA locally) for each of the best discrete choices
 * of method, layers and transducer per target, with the controllers tuned
 * on every layout; keeps each patch within the design's budget, no two
 * patches overlapping, every loop stable with the rulebook's gain margin;
 * verifies the best layout as hda verify does and returns it, or the rule
 * layout when nothing is better.  The result is the same for every jobs.
 * Free with hda_optimum_free(). */
int hda_optimize_run(const hda_config *cfg, const struct hda_plugins *plugins,
                     const char *datadir, const hda_optimize_opts *opts, hda_optimum **out);
void hda_optimum_free(hda_optimum *o);

#ifdef __cplusplus
}
#endif
#endif
