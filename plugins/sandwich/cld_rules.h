/* The rule kinds the CLD method knows (paper §3.1.1, §3.3, §5.1) and its
 * proposal of rule-bounded candidate patches for a target mode: plain
 * functions over plain data, for the rule engine to call. */
#ifndef HDA_CLD_RULES_H
#define HDA_CLD_RULES_H

#include <stddef.h>

typedef enum cld_rule_status {
    CLD_RULE_PASS = 0,
    CLD_RULE_FAIL = 1,
    CLD_RULE_NOT_APPLICABLE = 2 /* the rule's condition does not arise */
} cld_rule_status;

/* Outcome of one rule: the status, the quantity measured and the bound it
 * was held against, and one sentence saying so. */
typedef struct cld_rule_result {
    cld_rule_status status;
    double value, limit;
    char message[256];
} cld_rule_result;

/* Parameters of the coverage rule (the rulebook's): the fraction of the
 * peak to cover (about 0.6 for mode 2, 0.9 above), the tolerance on it, and
 * how far the patch's middle may sit from the peak's centre, as a fraction of
 * the peak's length. */
typedef struct cld_coverage_rule {
    double target, tolerance, centre_tolerance;
} cld_coverage_rule;

/* CLD coverage of a strain-energy peak (§3.1.1, §3.3, App. K).  span and peak
 * in x/L, centre the x/L the patch should be centred on (the peak's maximum).
 * Coverage is |span ∩ peak| / |peak|.  Fills *out and returns its status. */
cld_rule_status cld_rule_peak_coverage(const double span[2], const double peak[2], double centre,
                                       const cld_coverage_rule *rule, cld_rule_result *out);

/* The core is at least as thick as the constraining layer, h_v >= h_c
 * (§3.3, from Fig. 20).  Thicknesses in m. */
cld_rule_status cld_rule_core_thickness(double hv, double hc, cld_rule_result *out);

/* A CLD patch chosen for one target, as the shear-modulus rule sees it. */
typedef struct cld_design {
    int mode;             /* target mode, 1-based */
    double span[2];       /* x/L */
    double shear_modulus; /* the core's G' (Pa) at its target */
} cld_design;

/* A higher shear modulus for a higher target when the patch got smaller
 * (§5.1): of two CLD designs, if the one for the higher mode is shorter, its
 * core must be stiffer in shear.  Not applicable when the higher target's
 * patch is not shorter or both target the same mode. */
cld_rule_status cld_rule_shear_order(const cld_design *a, const cld_design *b,
                                     cld_rule_result *out);

/* The patch's mass lies within the budget (§3.3: the AD transducer's mass).
 * A budget <= 0 means none: not applicable. */
cld_rule_status cld_rule_mass_budget(double mass_kg, double budget_kg, cld_rule_result *out);

/* ---- Proposals -------------------------------------------------------- */

/* A material the design may use, with the thicknesses it comes in. */
typedef struct cld_layer_option {
    const char *name;        /* not copied */
    double density;          /* kg/m^3 */
    double shear_modulus;    /* G' at the target (Pa) for a core; unused otherwise */
    int nthickness;
    const double *thickness; /* m, nthickness values */
} cld_layer_option;

/* What to propose for: a target mode, its strain-energy peak and the
 * rulebook's coverage, the allowed cores and constraining layers, the mass
 * budget and the CLD designs already chosen for other targets. */
typedef struct cld_request {
    int mode;
    double peak[2];     /* x/L */
    double centre;      /* x/L to centre on: the peak's maximum */
    double coverage;    /* fraction of the peak's length, > 0 */
    double beam_length; /* m */
    double width;       /* patch width, m */
    double budget_kg;   /* <= 0: no budget */
    int ncore;
    const cld_layer_option *core;
    int nconstraining;
    const cld_layer_option *constraining;
    int nother;
    const cld_design *other; /* may be NULL when nother is 0 */
} cld_request;

/* One candidate: a span, a core and a constraining layer with thicknesses. */
typedef struct cld_candidate {
    double span[2];       /* x/L */
    int core;             /* index into the request's core options */
    int constraining;     /* index into its constraining options */
    double hv, hc;        /* m */
    double mass_kg;
    double shear_modulus; /* the core's G' (Pa) */
} cld_candidate;

/* How many combinations were looked at and why the others were dropped. */
typedef struct cld_proposal_stats {
    int considered;
    int rejected_thickness; /* h_v < h_c */
    int rejected_mass;      /* over the budget */
    int rejected_shear;     /* against the shear-modulus rule with another target */
} cld_proposal_stats;

/* The span a patch takes for req: req->coverage of the peak's length,
 * centred on req->centre, then moved (length kept) to lie inside the peak
 * when it fits there and inside the beam always. */
void cld_proposal_span(const cld_request *req, double span[2]);

/* The rule-bounded candidates for req: one span (cld_proposal_span), every
 * core and constraining option with each of their thicknesses, keeping
 * h_v >= h_c, mass within the budget and the shear-modulus rule against
 * every design in req->other.  Returns 0 (HDA_OK) with *out holding *n
 * candidates (the caller frees *out with free(); NULL when *n is 0), 2
 * (HDA_EINPUT) for a request that makes no sense, or 5 (HDA_ENOMEM); on
 * failure why (may be NULL) receives a sentence.  stats may be NULL. */
int cld_propose(const cld_request *req, cld_candidate **out, int *n, cld_proposal_stats *stats,
                char *why, size_t whylen);

#endif
