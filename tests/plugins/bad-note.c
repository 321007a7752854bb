/* A malformed ELF file: its hda note claims a description of 4096 bytes,
 * far past the end of its note segment, and a constructor that must never
 * run. */
#include <stdint.h>
#include "marker.h"

TEST_MARKER_CONSTRUCTOR("bad-note")

const hda_method *hda_plugin_entry(void);

static const hda_method method = {
    .abi = HDA_ABI_VERSION,
    .size = sizeof method,
    .name = "test-bad-note",
    .version = "1.0",
    .summary = "Its note runs past its segment",
};

/* namesz, descsz, type, "hda\0", then only the ABI number. */
__attribute__((section(".note.hda"), aligned(4), used)) HDA_NOTE_NO_ASAN_
static const uint32_t bad_note[5] = {4, 4096, HDA_NOTE_PLUGIN, 0x00616468u, HDA_ABI_VERSION};

const hda_method *hda_plugin_entry(void) { return &method; }
