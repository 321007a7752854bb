/* Shared state and helpers of the hda command's subcommands. */
#ifndef HDA_CLI_H
#define HDA_CLI_H

#include "hda/hda.h"

typedef struct hda_cli {
    const char *prog;        /* "hda" */
    const char *plugin_dir;  /* --plugin-dir, or NULL */
    const char *plugin_file; /* --plugin FILE, or NULL */
    int json, csv, quiet, verbose;
    const char *output;      /* -o FILE */
    hda_plugins plugins;
    char datadir[1024];
} hda_cli;

/* Directory of the running executable (for build-tree and install look-ups). */
int cli_exe_dir(char *buf, size_t len);
/* Finds share/hda beside the executable, else under the install prefix. */
int cli_find_datadir(hda_cli *cli);
/* Loads plugins from --plugin, --plugin-dir, HDA_PLUGIN_PATH, the build
 * tree (EXE/../lib/hda/plugins) and the install directory, in that order. */
int cli_load_plugins(hda_cli *cli);
/* The search path cli_load_plugins() uses, colon-separated; caller frees. */
char *cli_plugin_path(const hda_cli *cli);

/* Prints "hda: <message>" for the last error and returns the exit status. */
int cli_fail(int status);

/* Subcommands: argv[0] is the subcommand's name. */
int cmd_modes(hda_cli *cli, int argc, char **argv);
int cmd_frf(hda_cli *cli, int argc, char **argv);
int cmd_plugins(hda_cli *cli, int argc, char **argv);

#endif
