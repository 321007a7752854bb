/* The hda command: global options, data and plugin look-up, then one
 * subcommand. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"

typedef struct command {
    const char *name;
    int (*run)(hda_cli *cli, int argc, char **argv);
    const char *summary;
} command;

static const command commands[] = {
    {"design", cmd_design, "propose and verify a layout (the main job)"},
    {"recommend", cmd_recommend, "rules-only advice from the bare beam"},
    {"verify", cmd_verify, "check a given layout against the rules and the model"},
    {"analyze", cmd_analyze, "modes, loss factors (MSE, complex, half-power), energies"},
    {"modes", cmd_modes, "eigenfrequencies, mode kinds, strain-energy lobes and peaks"},
    {"frf", cmd_frf, "frequency response (CSV or JSON), open and closed loop"},
    {"plugins", cmd_plugins, "loaded methods, their versions and ABI"},
    {"plot", cmd_plot, "FRF, strain energy per layer and layout as SVG or PNG"},
    {"sweep", cmd_sweep, "loss factors against a patch's length, position, layer or core"},
    {"rules", cmd_rules, "the rulebook: every rule, its source section, its parameters"},
    {NULL, NULL, NULL}};

static void usage(FILE *out)
{
    fputs("Usage: hda [--plugin-dir DIR] [--plugin FILE] [-q|-v] COMMAND [options] [FILE]\n"
          "\nhda, the hybrid damping assistant, designs vibration damping for beams.\n"
          "\nCommands:\n", out);
    for (const command *c = commands; c->name; c++)
        fprintf(out, "  %-10s %s\n", c->name, c->summary);
    fputs("\nGlobal options (accepted anywhere on the line):\n"
          "  --plugin-dir DIR  also load plugins from DIR (HDA_PLUGIN_PATH: a colon list)\n"
          "  --plugin FILE     load the plugin FILE\n"
          "  -q, --quiet       no warnings\n"
          "  -v, --verbose     more detail\n"
          "  --json, --csv     machine output, where the command has it\n"
          "  --version         print the version\n"
          "\n`hda COMMAND --help` describes a command.  Exit status: 0 success, 1 failing\n"
          "rules, 2 bad input or usage, 3 numerical failure, 4 plugin load or ABI error.\n",
          out);
}

/* Removes the global options from argv wherever they appear, so every
 * subcommand sees only its own; returns the new argc or -1 on a usage error. */
static int take_globals(hda_cli *cli, int argc, char **argv)
{
    int out = 1;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char **slot = !strcmp(a, "--plugin-dir") ? &cli->plugin_dir
                            : !strcmp(a, "--plugin")   ? &cli->plugin_file
                                                       : NULL;
        if (slot) {
            if (i + 1 >= argc) {
                fprintf(stderr, "hda: %s needs an argument\n", a);
                return -1;
            }
            *slot = argv[++i];
        } else if (!strncmp(a, "--plugin-dir=", 13)) {
            cli->plugin_dir = a + 13;
        } else if (!strncmp(a, "--plugin=", 9)) {
            cli->plugin_file = a + 9;
        } else if (!strcmp(a, "--json")) {
            cli->json = 1;
        } else if (!strcmp(a, "--csv")) {
            cli->csv = 1;
        } else if (!strcmp(a, "-q") || !strcmp(a, "--quiet")) {
            cli->quiet = 1;
        } else if (!strcmp(a, "-v") || !strcmp(a, "--verbose")) {
            cli->verbose = 1;
        } else {
            argv[out++] = argv[i];
        }
    }
    argv[out] = NULL;
    return out;
}

int main(int argc, char **argv)
{
    hda_cli cli;
    memset(&cli, 0, sizeof cli);
    cli.prog = "hda";
    argc = take_globals(&cli, argc, argv);
    if (argc < 0)
        return HDA_EINPUT;
    hda_set_verbosity(cli.quiet ? -1 : cli.verbose);
    if (argc < 2) {
        usage(stderr);
        return HDA_EINPUT;
    }
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
        usage(stdout);
        return 0;
    }
    if (!strcmp(argv[1], "--version")) {
        printf("hda %s (plugin ABI %d)\n", HDA_VERSION, HDA_ABI_VERSION);
        return 0;
    }
    const command *cmd = NULL;
    for (const command *c = commands; c->name; c++)
        if (!strcmp(c->name, argv[1]))
            cmd = c;
    if (!cmd) {
        fprintf(stderr, "hda: unknown command '%s'; try 'hda --help'\n", argv[1]);
        return HDA_EINPUT;
    }
    /* --help needs neither data nor plugins. */
    int wants_help = 0;
    for (int i = 2; i < argc; i++)
        wants_help |= !strcmp(argv[i], "--help") || !strcmp(argv[i], "-h");
    int rc = HDA_OK;
    if (!wants_help) {
        if ((rc = cli_find_datadir(&cli)) || (rc = cli_load_plugins(&cli))) {
            rc = cli_fail(rc);
            hda_plugins_unload(&cli.plugins);
            return rc;
        }
    }
    rc = cmd->run(&cli, argc - 1, argv + 1);
    hda_plugins_unload(&cli.plugins);
    return rc;
}
