/* What the libFuzzer harnesses share: the input as text, the build tree's data
 * and plugins found beside the harness, and the caps that keep one input to
 * milliseconds (mesh elements, modes, targets, candidates). */
#ifndef HDA_FUZZ_H
#define HDA_FUZZ_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "hda/hda.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerInitialize(int *argc, char ***argv);

/* Caps: a beam of at most this many elements (patch ends may add a few),
 * this many modes, design targets and candidates per method and target. */
#define FUZZ_MAX_ELEMENTS 24
#define FUZZ_MAX_MODES 3
#define FUZZ_MAX_TARGETS 1
#define FUZZ_MAX_CANDIDATES 1

/* The input as a NUL-terminated string (malloc'd; the caller frees). */
static inline char *fuzz_text(const uint8_t *data, size_t size)
{
    char *s = malloc(size + 1);
    if (!s)
        abort();
    memcpy(s, data, size);
    s[size] = '\0';
    return s;
}

/* The build tree the harness runs from: BUILD/fuzz/NAME -> BUILD. */
static char fuzz_root[1024];
static char fuzz_datadir[1100];

static inline void fuzz_find_root(void)
{
    ssize_t n = readlink("/proc/self/exe", fuzz_root, sizeof fuzz_root - 1);
    if (n <= 0)
        abort();
    fuzz_root[n] = '\0';
    for (int up = 0; up < 2; up++) {
        char *slash = strrchr(fuzz_root, '/');
        if (!slash)
            abort();
        *slash = '\0';
    }
    snprintf(fuzz_datadir, sizeof fuzz_datadir, "%s/share/hda", fuzz_root);
}

/* Keeps the input within the caps; the config is the harness's own copy. */
static inline void fuzz_cap_config(hda_config *cfg)
{
    if (cfg->mesh.elements > FUZZ_MAX_ELEMENTS)
        cfg->mesh.elements = FUZZ_MAX_ELEMENTS;
    if (cfg->analysis.modes > FUZZ_MAX_MODES)
        cfg->analysis.modes = FUZZ_MAX_MODES;
    if (cfg->design.ntarget > FUZZ_MAX_TARGETS)
        cfg->design.ntarget = FUZZ_MAX_TARGETS;
    for (int t = 0; t < cfg->design.ntarget; t++)
        if (cfg->design.target[t] > FUZZ_MAX_MODES)
            cfg->design.target[t] = FUZZ_MAX_MODES;
}

/* The shipped plugins of the fuzz build, loaded once with the real loader. */
static hda_plugins fuzz_plugins;

static inline void fuzz_load_plugins(void)
{
    char dir[1100];
    snprintf(dir, sizeof dir, "%s/lib/hda/plugins", fuzz_root);
    if (hda_plugins_load_dirs(&fuzz_plugins, dir) || fuzz_plugins.n < 2 ||
        fuzz_plugins.nbroken) {
        fprintf(stderr, "fuzz: the plugins of %s did not all load (%d loaded, %d broken): %s\n",
                dir, fuzz_plugins.n, fuzz_plugins.nbroken,
                fuzz_plugins.nbroken ? fuzz_plugins.broken[0].reason : hda_errmsg());
        abort();
    }
}

#endif
