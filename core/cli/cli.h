/* Shared state and helpers of the hda command's subcommands. */
#ifndef HDA_CLI_H
#define HDA_CLI_H

#include "hda/hda.h"
#include "hda/document.h"
#include "outfile.h"

typedef struct hda_cli {
    const char *prog;        /* "hda" */
    const char *plugin_dir;  /* --plugin-dir, or NULL */
    const char *plugin_file; /* --plugin FILE, or NULL */
    int json, csv, quiet, verbose;
    const char *output;      /* -o FILE */
    int status;              /* the exit status when cli_parse() returns -1 */
    int ready;               /* data and plugins found (cli_parse) */
    hda_plugins plugins;
    char datadir[1024];
} hda_cli;

/* Directory of the running executable (for build-tree and install look-ups). */
int cli_exe_dir(char *buf, size_t len);
/* Finds share/hda beside the executable, else under the install prefix. */
int cli_find_datadir(hda_cli *cli);
/* Loads plugins from --plugin, --plugin-dir, HDA_PLUGIN_PATH and the tree
 * hda runs from (EXE/../lib/hda/plugins), in that order; a broken file in a
 * directory is a warning (see cli_plugins.c). */
int cli_load_plugins(hda_cli *cli);
/* The search path cli_load_plugins() uses, colon-separated; caller frees. */
char *cli_plugin_path(const hda_cli *cli);

/* Shows hda_progress() reports as a bar on standard error when it is a
 * terminal and -q is not given. */
void cli_progress_install(const hda_cli *cli);
/* Takes the bar off the line before a message (nothing when none is shown). */
void cli_progress_clear(void);

/* Prints "hda: <message>" for the last error and returns the exit status. */
int cli_fail(int status);

/* Prints "hda CMD: <message>" and the usage text on stderr; returns exit
 * status 2.  Every usage error of every command words itself this way. */
int cli_usage_error(const char *cmd, const char *usage, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
/* Prints "hda VERSION (plugin ABI N)" (-V and --version, anywhere). */
void cli_print_version(void);

/* Loads the config file and builds its model with the loaded plugins, calling
 * each patch's check.  Returns an exit status; on success the caller frees
 * *cfg and *model (hda_model_free, hda_config_free). */
int cli_load_model(hda_cli *cli, const char *file, hda_config **cfg, hda_model **model);


/* The files a command reading config (may be NULL) must not write over:
 * config, every file of the data directory and the loaded plugins. */
int cli_inputs_of(const hda_cli *cli, const char *config, cli_inputs *in);
/* Collects the inputs of config into *in and opens path (-o FILE, NULL for
 * standard output) as *out before the computation.  Returns an exit
 * status, after a message on failure (then *in is freed). */
int cli_begin_output(hda_cli *cli, const char *config, const char *path, cli_inputs *in,
                     cli_out *out);
/* Commits out when rc is 0, else drops it (rc is an exit status whose
 * message was printed).  Returns the exit status, after a message when the
 * commit fails. */
int cli_end_output(int rc, cli_out *out);

/* The most points of a curve hda frf and hda plot compute: one response
 * solve each, 0.1 ms at 120 elements and 0.7 ms at HDA_MAX_ELEMENTS. */
#define CLI_MAX_CURVE_POINTS HDA_DOCUMENT_MAX_POINTS

/* Parses a whole number option in [lo, hi] into *out; on a bad value prints
 * "hda CMD: --OPT expects a whole number from LO to HI, got 'ARG'" and
 * returns -1 (the option handler's usage error), else 0. */
int cli_int_option(const char *cmd, const char *opt, const char *arg, long lo, long hi, long *out);


/* Loss factors over a temperature range (core/cli/temperature.c): the
 * header of a table of n temperatures t (K) after a first column, one row
 * (mode, eta per temperature, '-' where ok is 0, the worst), and the JSON
 * member "over_temperature": {points: [{temperature_c, half_power, peak_hz}
 * (a note instead where there is no peak)], worst, worst_temperature_c}. */
void cli_temperature_header(FILE *out, const char *first, const double *t, int n);
void cli_temperature_row(FILE *out, int mode, const double *t, const hda_half_power *hp,
                         const unsigned char *ok, int n);

/* Parses the options every command shares (--json, --csv, -o, --help and
 * the global ones: --plugin-dir, --plugin, -q, -v) plus extra ones, GNU
 * style: options anywhere, `--` ends them; handler gets the extra options.
 * POSIXLY_CORRECT does not change this.  -V/--version prints the version;
 * --json with --csv, and --csv on a command without CSV output, are usage
 * errors.  Then finds the data and loads the plugins.  Returns the index of
 * the first operand, or -1 with cli->status the exit status: 0 after --help, 2
 * after a usage message, 4 when a plugin fails to load. */
typedef int (*cli_opt_handler)(hda_cli *cli, int opt, const char *arg, void *data);
struct option;
int cli_parse(hda_cli *cli, int argc, char **argv, const char *usage,
              const struct option *extra, const char *extra_short, cli_opt_handler handler,
              void *data);

/* cli_parse() for commands that take exactly one config file: returns the
 * file's index in argv, or -1 as cli_parse() does. */
int cli_parse_file(hda_cli *cli, int argc, char **argv, const char *usage,
                   const struct option *extra, const char *extra_short, cli_opt_handler handler,
                   void *data);

/* Subcommands: argv[0] is the subcommand's name. */
int cmd_analyze(hda_cli *cli, int argc, char **argv);
int cmd_design(hda_cli *cli, int argc, char **argv);
int cmd_verify(hda_cli *cli, int argc, char **argv);
int cmd_recommend(hda_cli *cli, int argc, char **argv);
int cmd_rules(hda_cli *cli, int argc, char **argv);
int cmd_modes(hda_cli *cli, int argc, char **argv);
int cmd_frf(hda_cli *cli, int argc, char **argv);
int cmd_plugins(hda_cli *cli, int argc, char **argv);
int cmd_plot(hda_cli *cli, int argc, char **argv);
int cmd_sweep(hda_cli *cli, int argc, char **argv);
int cmd_optimize(hda_cli *cli, int argc, char **argv);
int cmd_identify(hda_cli *cli, int argc, char **argv);

/* The --plot DIR option of other commands: every plot of `hda plot` (SVG
 * and PNG).  cli_plot_begin() opens DIR before the computation, refusing a
 * plot file that is one of in (cfg gives the number of modes);
 * cli_plot_all() draws cfg's plots into it; cli_plot_end() puts them in
 * place when rc is 0, else removes them.  Each returns an exit status,
 * after a message on failure. */
int cli_plot_begin(const hda_config *cfg, const char *dir, const cli_inputs *in, cli_outdir *d);
int cli_plot_all(hda_cli *cli, const hda_config *cfg, cli_outdir *d);
int cli_plot_end(int rc, cli_outdir *d, const cli_inputs *in);
/* Every plot of `hda plot` for cfg, drawn as an SVG document in memory and
 * handed to sink with its file stem ("frf", "energy-mode1", "layout",
 * "temperature"), in hda plot's order; no file is written.  Returns an hda
 * status (sink's, or the first failing plot's). */
typedef int (*cli_plot_sink)(void *ctx, const char *stem, const char *svg, size_t len);
int cli_plot_svg(hda_cli *cli, const hda_config *cfg, cli_plot_sink sink, void *ctx);

#endif
