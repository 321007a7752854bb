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

#endif
