/* Private declarations shared between libhda's source files (not installed). */
#ifndef HDA_INTERNAL_H
#define HDA_INTERNAL_H

#include "hda/hda.h"

/* Assembly services of model.c, exported to plugins through the host table. */
const hda_model *hda_build_model(const hda_build *b);
int hda_build_layer(hda_build *b, const char *name, int damping);
int hda_build_term(hda_build *b, int layer, hda_modulus_fn modulus, void *data);
int hda_build_add(hda_build *b, int term, int element, unsigned fields, const double *local);
int hda_build_loop(hda_build *b, const double *B, const double *C, hda_gain_fn gain, void *data);
void hda_build_mass(hda_build *b, double kg);

#endif
