/* Private declarations of the piezo-ad plugin: its patch parsing and its
 * design slots, over the shared active-control code. */
#ifndef PZ_PIEZO_H
#define PZ_PIEZO_H

#include "../active/active.h"

/* Parses and validates a piezo-ad patch mapping; HDA_EINPUT
 * with file:line:column on bad input.  The caller frees *out with
 * pz_patch_free(). */
PZ_API int pz_patch_parse(const hda_config *cfg, hda_node node, pz_patch **out);
PZ_API void pz_patch_free(pz_patch *p);

/* ---- Design (`hda design`) ------------------------------------------------ */

PZ_API int pz_state_new(pz_state **out);
PZ_API void pz_state_free(pz_state *s);
/* Parses design.methods.piezo-ad (an absent node gives the defaults:
 * P-876.A12 through an ideal amplifier at its own v_max). */
PZ_API int pz_design_parse(pz_state *s, const hda_config *cfg, hda_node node);
/* Mass of one transducer of the design (§3.3: the sensor is not counted). */
PZ_API double pz_budget_mass(pz_state *s, const hda_config *cfg);
/* Appends candidate patches for target t within the ad-peak-coverage rule. */
PZ_API int pz_propose(pz_state *s, const hda_rule_ctx *ctx, const hda_design_target *t,
                      hda_candidates *out);
extern PZ_API const hda_rule_kind pz_rule_kinds[];
PZ_API double pz_patch_thickness(const pz_patch *p);
PZ_API int pz_patch_describe(const pz_patch *p, char *buf, size_t len);
/* Amplitude at the response point at which the patch's amplifier saturates
 * (m) with the settings in use, 0 when it never does. */
PZ_API double pz_patch_a_max(const pz_patch *p);

#endif
