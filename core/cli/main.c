/* The hda command: global options, data and plugin look-up, then one
 * subcommand. */
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"
#include "outfile.h"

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
    {"optimize", cmd_optimize, "the best layout under the same budget, and the rules' gap to it"},
    {"sweep", cmd_sweep, "loss factors against a patch's length, position, layer or core"},
    {"rules", cmd_rules, "the rulebook: every rule, its source section, its parameters"},
    {"identify", cmd_identify, "a core's G*(f, T) from measured resonances, and a master curve"},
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
          "  -h, --help        print this help\n"
          "  -V, --version     print the version\n"
          "\n`hda help COMMAND` or `hda COMMAND --help` describes a command.  Options go\n"
          "before or after the file; `--` ends them.  Exit status: 0 success, 1 failing\n"
          "rules, 2 bad input or usage (an unwritable output included), 3 numerical\n"
          "failure or a failed write, 4 plugin load or ABI error.\n",
          out);
}

static const command *find_command(const char *name)
{
    for (const command *c = commands; c->name; c++)
        if (!strcmp(c->name, name))
            return c;
    return NULL;
}

/* "unknown command 'desing'; did you mean 'design'?" (or an unknown
 * option); returns exit status 2. */
static int unknown_command(const char *who, const char *name)
{
    const char *names[sizeof commands / sizeof commands[0]];
    int n = 0;
    for (const command *c = commands; c->name; c++)
        names[n++] = c->name;
    const char *near = name[0] == '-' ? NULL : hda_suggest(name, names, n);
    if (near)
        fprintf(stderr, "%s: unknown command '%s'; did you mean '%s'? (try 'hda --help')\n", who,
                name, near);
    else
        fprintf(stderr, "%s: unknown %s '%s'; try 'hda --help'\n", who,
                name[0] == '-' ? "option" : "command", name);
    return HDA_EINPUT;
}

/* Reads the global options before the command's name into cli (after it,
 * the command's own parser takes them, anywhere on the line); returns the
 * index of the command's name, or -1 after a message. */
static int take_globals(hda_cli *cli, int argc, char **argv)
{
    int i = 1;
    for (; i < argc && argv[i][0] == '-'; i++) {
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
        } else if (!strcmp(a, "--")) {
            return i + 1;
        } else {
            break; /* --help, --version or an unknown option: main() says */
        }
    }
    return i;
}

/* OpenBLAS's pthread build starts a worker per core as it loads, and each
 * spins (sched_yield) for about a tenth of a second before it sleeps: that
 * is the whole of a typical design, and it takes a core from hda design
 * -j's own workers (measured on the paper cantilever: -j 2 in 0.25 s wall
 * with them, 0.20 s without, and 0.09 s of system time gone).  The command
 * holds OpenBLAS at one thread throughout (hda_blas_serial_begin), so the
 * workers are stopped at once, before any thread of hda's exists; another
 * BLAS, or an OpenBLAS without them, has no such symbol. */
static void blas_workers_stop(void)
{
    void *sym = dlsym(RTLD_DEFAULT, "blas_thread_shutdown_");
    int (*stop)(void) = NULL;
    memcpy(&stop, &sym, sizeof stop);
    if (stop)
        stop();
}

int main(int argc, char **argv)
{
    cli_reserve_std_fds();
    hda_malloc_retain();
    hda_cli cli;
    memset(&cli, 0, sizeof cli);
    cli.prog = "hda";
    const int at = take_globals(&cli, argc, argv);
    if (at < 0)
        return HDA_EINPUT;
    hda_set_verbosity(cli.quiet ? -1 : cli.verbose);
    cli_progress_install(&cli);
    int rc = HDA_OK;
    const command *cmd = NULL;
    char *help_argv[3] = {NULL, "--help", NULL};
    int cmd_argc = argc - at;
    char **cmd_argv = argv + at;
    if (at >= argc) {
        usage(stderr);
        rc = HDA_EINPUT;
    } else if (!strcmp(argv[at], "--help") || !strcmp(argv[at], "-h") ||
               (!strcmp(argv[at], "help") && at + 1 >= argc)) {
        usage(stdout);
    } else if (!strcmp(argv[at], "--version") || !strcmp(argv[at], "-V")) {
        cli_print_version();
    } else if (!strcmp(argv[at], "help") && at + 2 < argc) {
        fprintf(stderr, "hda help: expected one command, got '%s' and '%s'; try 'hda --help'\n",
                argv[at + 1], argv[at + 2]);
        rc = HDA_EINPUT;
    } else {
        /* `hda help CMD` is `hda CMD --help`. */
        const int help = !strcmp(argv[at], "help");
        const char *name = argv[at + help];
        cmd = find_command(name);
        if (!cmd) {
            rc = unknown_command(help ? "hda help" : "hda", name);
        } else if (help) {
            help_argv[0] = argv[at + 1];
            cmd_argc = 2;
            cmd_argv = help_argv;
        }
    }
    /* The command finds the data and loads the plugins once it has read its
     * options (cli_parse), so that --help needs neither.  OpenBLAS stays at
     * one thread for every command: design holds it (its bits must not
     * depend on -j), and verify, analyze and the rest then compute with the
     * same rounding, so that their numbers agree with design's. */
    hda_blas_serial_begin();
    blas_workers_stop();
    if (cmd)
        rc = cmd->run(&cli, cmd_argc, cmd_argv);
    hda_blas_serial_end();
    hda_plugins_unload(&cli.plugins);
    const int written = cli_close_stdout();
    return rc ? rc : written;
}
