/* Private interface of plugin_check.c: what the loader verifies about a
 * plugin file before dlopen() may run any of its code. */
#ifndef HDA_PLUGIN_CHECK_H
#define HDA_PLUGIN_CHECK_H

#include "hda/plugin.h"

/* What a file's HDA_PLUGIN_DECLARE note says, as far as it could be read. */
typedef struct hda_plugin_decl {
    int found;                        /* an hda note was found */
    unsigned abi;                     /* its ABI number (0 when !found) */
    char method[HDA_NOTE_METHOD_MAX]; /* its method name ("" when unreadable) */
} hda_plugin_decl;

/* Checks everything about file that can be checked without running it: a
 * regular file (never opens a FIFO or device for long), owned by the user or
 * root and writable by nobody else, in directories nobody else can change;
 * an ELF shared object for this machine, not truncated, whose hda note
 * declares this hda's ABI.  Fills *decl as far as the note was read, also on
 * failure.  Returns HDA_OK, or HDA_EPLUGIN with one sentence naming file. */
int hda_plugin_check_file(const char *file, hda_plugin_decl *decl);

/* Checks that dir and each directory above it can be changed by nobody but
 * the user and root (a sticky directory such as /tmp is fine).  what words
 * the subject of the sentence ("plugin directory D", "plugin F").  Returns
 * HDA_OK, or HDA_EPLUGIN. */
int hda_plugin_check_dir(const char *dir, const char *what);

/* The ELF part of hda_plugin_check_file() on an open descriptor of a file of
 * size bytes, for the tests and the fuzzer: reads with pread() only, so any
 * bytes at all give HDA_OK or HDA_EPLUGIN naming file, never a crash. */
int hda_plugin_scan_elf(int fd, unsigned long long size, const char *file,
                        hda_plugin_decl *decl);

#endif
