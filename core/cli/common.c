/* What every file-reading subcommand shares: option parsing, loading a config
 * and its model, output files, JSON strings. */
#include <errno.h>
#include <stdarg.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"

/* Codes of the long options without a short form, above every short
 * option's character (so that a command may take -j or -c for itself). */
enum { OPT_PLUGIN_DIR = 0x100, OPT_PLUGIN, OPT_JSON, OPT_CSV };

/* The commands with a CSV output; every command has JSON. */
static const char *const csv_commands[] = {"frf", "sweep"};

/* What --help adds to every command's own text: the options all share. */
static const char common_help[] =
    "\nOptions of every command:\n"
    "  -h, --help         print this help\n"
    "  -V, --version      print hda's version\n"
    "  -q, --quiet        no warnings\n"
    "  -v, --verbose      more detail\n"
    "  --plugin-dir DIR   also load plugins from DIR\n"
    "  --plugin FILE      load the plugin FILE\n";

void cli_print_version(void)
{
    printf("hda %s (plugin ABI %d)\n", HDA_VERSION, HDA_ABI_VERSION);
}

int cli_usage_error(const char *cmd, const char *usage, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "hda %s: ", cmd);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fprintf(stderr, "\n%s", usage);
    return HDA_EINPUT;
}

/* The output formats asked for must exist and agree: --json and --csv
 * exclude each other, and --csv needs a command that writes CSV.  Returns
 * 0, or -1 after a usage message. */
static int check_formats(const hda_cli *cli, const char *cmd, const char *usage)
{
    if (cli->json && cli->csv) {
        cli_usage_error(cmd, usage, "--json and --csv exclude each other; give one");
        return -1;
    }
    int has_csv = 0;
    for (size_t i = 0; i < sizeof csv_commands / sizeof csv_commands[0]; i++)
        has_csv |= !strcmp(cmd, csv_commands[i]);
    if (cli->csv && !has_csv) {
        cli_usage_error(cmd, usage, "--csv does not apply: hda %s has no CSV output (--json has "
                        "its data)", cmd);
        return -1;
    }
    return 0;
}

/* Parses the options into cli and the handler; returns the first operand's
 * index or -1 with cli->status set.  No data or plugins are looked up yet,
 * so that --help and usage errors need neither. */
static int parse_options(hda_cli *cli, int argc, char **argv, const char *usage,
                         const struct option *extra, const char *extra_short,
                         cli_opt_handler handler, void *data)
{
    struct option opts[40];
    int n = 0;
    opts[n++] = (struct option){"json", no_argument, NULL, OPT_JSON};
    opts[n++] = (struct option){"csv", no_argument, NULL, OPT_CSV};
    opts[n++] = (struct option){"output", required_argument, NULL, 'o'};
    opts[n++] = (struct option){"help", no_argument, NULL, 'h'};
    opts[n++] = (struct option){"version", no_argument, NULL, 'V'};
    opts[n++] = (struct option){"quiet", no_argument, NULL, 'q'};
    opts[n++] = (struct option){"verbose", no_argument, NULL, 'v'};
    opts[n++] = (struct option){"plugin-dir", required_argument, NULL, OPT_PLUGIN_DIR};
    opts[n++] = (struct option){"plugin", required_argument, NULL, OPT_PLUGIN};
    for (const struct option *o = extra; o && o->name && n < 39; o++)
        opts[n++] = *o;
    opts[n] = (struct option){NULL, 0, NULL, 0};
    /* No leading '+': GNU permutation, so options may follow the file. */
    char shorts[64];
    snprintf(shorts, sizeof shorts, ":o:hVqv%s", extra_short ? extra_short : "");
    /* optind 0 makes glibc start afresh, permutation state included. */
    optind = 0;
    opterr = 0;
    cli->status = HDA_EINPUT;
    int c;
    while ((c = getopt_long(argc, argv, shorts, opts, NULL)) != -1) {
        switch (c) {
        case OPT_JSON: cli->json = 1; break;
        case OPT_CSV: cli->csv = 1; break;
        case 'o': cli->output = optarg; break;
        case 'q': cli->quiet = 1; break;
        case 'v': cli->verbose = 1; break;
        case OPT_PLUGIN_DIR: cli->plugin_dir = optarg; break;
        case OPT_PLUGIN: cli->plugin_file = optarg; break;
        case 'h':
            fputs(usage, stdout);
            fputs(common_help, stdout);
            cli->status = 0;
            return -1;
        case 'V':
            cli_print_version();
            cli->status = 0;
            return -1;
        case '?':
        case ':': {
            /* A long option is its word; a short one is optopt, as a word
             * may hold several ("-qx"). */
            const char *word = argv[optind - 1];
            char shortopt[3] = {'-', (char)optopt, '\0'};
            cli_usage_error(argv[0], usage, "%s option '%s'",
                            c == ':' ? "missing argument to" : "unknown",
                            !strncmp(word, "--", 2) || optopt <= 0 || optopt >= 0x100 ? word
                                                                                     : shortopt);
            return -1;
        }
        default:
            if (!handler || handler(cli, c, optarg, data)) {
                fprintf(stderr, "%s", usage);
                return -1;
            }
        }
    }
    return check_formats(cli, argv[0], usage) ? -1 : optind;
}

/* parse_options() with POSIXLY_CORRECT out of the environment: glibc's
 * getopt then stops at the first operand, and `hda design beam.yaml -o
 * out.yaml` would mean something else in a POSIX shell session.  hda's
 * conventions are GNU's whatever the environment says; the variable is put
 * back for whatever runs later (nothing runs in parallel this early). */
static int parse_options_gnu(hda_cli *cli, int argc, char **argv, const char *usage,
                             const struct option *extra, const char *extra_short,
                             cli_opt_handler handler, void *data)
{
    const char *posix = getenv("POSIXLY_CORRECT");
    char *saved = posix ? strdup(posix) : NULL;
    if (posix)
        unsetenv("POSIXLY_CORRECT");
    int first = parse_options(cli, argc, argv, usage, extra, extra_short, handler, data);
    if (saved) {
        setenv("POSIXLY_CORRECT", saved, 1);
        free(saved);
    }
    return first;
}

/* Finds the data and loads the plugins once; returns an exit status. */
static int setup(hda_cli *cli)
{
    hda_set_verbosity(cli->quiet ? -1 : cli->verbose);
    if (cli->ready)
        return 0;
    int rc = cli_find_datadir(cli);
    if (!rc)
        rc = cli_load_plugins(cli);
    if (rc)
        return cli_fail(rc);
    cli->ready = 1;
    return 0;
}

int cli_parse(hda_cli *cli, int argc, char **argv, const char *usage,
              const struct option *extra, const char *extra_short, cli_opt_handler handler,
              void *data)
{
    int first = parse_options_gnu(cli, argc, argv, usage, extra, extra_short, handler, data);
    if (first >= 0 && (cli->status = setup(cli)))
        return -1;
    return first;
}

int cli_parse_file(hda_cli *cli, int argc, char **argv, const char *usage,
                   const struct option *extra, const char *extra_short, cli_opt_handler handler,
                   void *data)
{
    int first = parse_options_gnu(cli, argc, argv, usage, extra, extra_short, handler, data);
    if (first >= 0 && argc - first != 1) {
        if (argc - first > 1)
            cli->status = cli_usage_error(argv[0], usage, "expected one config file, got %d: "
                                          "'%s' and '%s'%s", argc - first, argv[first],
                                          argv[first + 1], argc - first > 2 ? " and more" : "");
        else
            cli->status = cli_usage_error(argv[0], usage, "expected one config file, got none");
        return -1;
    }
    if (first >= 0 && (cli->status = setup(cli)))
        return -1;
    return first;
}

int cli_load_model(hda_cli *cli, const char *file, hda_config **cfg, hda_model **model)
{
    *cfg = NULL;
    *model = NULL;
    int rc = hda_config_load(file, cli->datadir, cfg);
    if (rc)
        return cli_fail(rc);
    if ((rc = hda_model_from_config_subset(*cfg, &cli->plugins, NULL, 1, model))) {
        hda_config_free(*cfg);
        *cfg = NULL;
        return cli_fail(rc);
    }
    return HDA_OK;
}

int cli_inputs_of(const hda_cli *cli, const char *config, cli_inputs *in)
{
    int rc = cli_inputs_add(in, config);
    if (!rc)
        rc = cli_inputs_add_dir(in, cli->datadir);
    for (int k = 0; !rc && k < cli->plugins.n; k++)
        rc = cli_inputs_add(in, cli->plugins.plugin[k].file);
    return rc;
}

int cli_begin_output(hda_cli *cli, const char *config, const char *path, cli_inputs *in,
                     cli_out *out)
{
    memset(in, 0, sizeof *in);
    int rc = cli_inputs_of(cli, config, in);
    if (!rc)
        rc = cli_out_open(out, path, in);
    if (rc) {
        cli_inputs_free(in);
        return cli_fail(rc);
    }
    return 0;
}

int cli_end_output(int rc, cli_out *out)
{
    if (rc) {
        cli_out_abort(out);
        return rc;
    }
    rc = cli_out_commit(out);
    return rc ? cli_fail(rc) : 0;
}

int cli_int_option(const char *cmd, const char *opt, const char *arg, long lo, long hi, long *out)
{
    char *end;
    long v = strtol(arg, &end, 10);
    if (end == arg || *end || v < lo || v > hi) {
        fprintf(stderr, "hda %s: %s expects a whole number from %ld to %ld, got '%s'\n", cmd, opt,
                lo, hi, arg);
        return -1;
    }
    *out = v;
    return 0;
}
