/* For test plugins that must never run: a constructor that leaves a marker
 * file (named by HDA_TEST_MARKER) and a note of any ABI, so that the tests
 * can prove the loader refused the file before any of its code ran. */
#ifndef HDA_TEST_MARKER_H
#define HDA_TEST_MARKER_H

#include <stdio.h>
#include <stdlib.h>
#include "hda/plugin.h"

/* dlopen() runs this before the loader could look at the table. */
#define TEST_MARKER_CONSTRUCTOR(tag)                                                     \
    __attribute__((constructor)) static void test_marker_constructor(void)               \
    {                                                                                    \
        const char *path = getenv("HDA_TEST_MARKER");                                    \
        FILE *f = path ? fopen(path, "w") : NULL;                                        \
        if (f) {                                                                         \
            fputs(tag " ran\n", f);                                                      \
            fclose(f);                                                                   \
        }                                                                                \
    }

/* HDA_PLUGIN_DECLARE with an ABI number of the test's choosing. */
#define TEST_NOTE(abi_number, method_name)                                               \
    __attribute__((section(".note.hda"), aligned(4), used)) HDA_NOTE_NO_ASAN_            \
    static const hda_plugin_note test_note_ = {                                          \
        sizeof HDA_NOTE_OWNER, sizeof(uint32_t) + HDA_NOTE_METHOD_MAX, HDA_NOTE_PLUGIN,    \
        HDA_NOTE_OWNER, abi_number, method_name}

#endif
