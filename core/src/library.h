/* Private interface of the material and transducer library, used by the
 * config loader (not installed). */
#ifndef HDA_LIBRARY_H
#define HDA_LIBRARY_H

#include "hda/config.h"

/* Creates an empty library.  Returns HDA_OK and *out, which the caller frees
 * with hda_library_free(), or HDA_ENOMEM. */
int hda_library_new(hda_library **out);

/* Loads the shipped datadir/materials.yaml and datadir/transducers.yaml into
 * lib (every entry must carry `source:`).  The library keeps the loaded
 * documents until it is freed.  Returns HDA_OK or HDA_EINPUT/HDA_ENOMEM. */
int hda_library_load(hda_library *lib, const char *datadir);

/* Adds the entries of a `materials:` or `transducers:` mapping (absent is
 * fine), replacing entries of the same name.  need_source makes `source:`
 * compulsory.  The nodes' document must outlive lib.  Returns HDA_OK or
 * HDA_EINPUT/HDA_ENOMEM. */
int hda_library_add_materials(hda_library *lib, hda_node map, int need_source);
int hda_library_add_transducers(hda_library *lib, hda_node map, int need_source);

/* Frees lib, its materials and the documents it loaded; NULL is allowed. */
void hda_library_free(hda_library *lib);

#endif
