/* A plugin whose entry point hands back no table. */
#include "hda/plugin.h"

const hda_method *hda_plugin_entry(void);

HDA_PLUGIN_DECLARE("test-null-entry");
const hda_method *hda_plugin_entry(void) { return NULL; }
