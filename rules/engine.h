/* Private interface between the rule engine's files (not installed). */
#ifndef HDA_RULES_ENGINE_H
#define HDA_RULES_ENGINE_H

#include <stdarg.h>
#include <stdio.h>
#include "hda/hda.h"

/* The rule kinds the core provides, terminated by a NULL name. */
const hda_rule_kind *hda_core_rule_kinds(void);
/* Applies every rule of d->rules to ctx, appending to d->outcome. */
int hda_rules_apply(hda_design *d, const hda_plugins *plugins, const hda_rule_ctx *ctx);

/* One target's damping on a layout model, as verify reports it. */
typedef struct hda_layout_target {
    double f_layout;  /* undamped eigenfrequency of the mode on the layout, Hz */
    int has;          /* 0: no half-power peak in its band (eta, f_peak are 0) */
    double eta;       /* half-power loss factor, or the serving method's figure of merit */
    double f_peak;    /* the response's peak in the band, Hz */
    double eta_worst; /* the worst eta over the config's temperature range (eta without one) */
} hda_layout_target;

/* The damping of each of ntarget targets (highest mode first, as
 * hda_design's) on layout model m, with bands around m's own modes:
 * patch_of[t] is the index in m of the patch serving target t, or -1; with
 * over_temperature, also the worst over m->cfg's temperature range (m's
 * temperature is restored).  The one home of "the target loss factors of
 * a layout" for verify, design and optimize.  Returns HDA_OK (a target
 * without a peak is has = 0) or a solver's status. */
int hda_layout_targets(hda_model *m, int ntarget, const hda_design_target *target,
                       const int *patch_of, int over_temperature, hda_layout_target *out);

#endif
