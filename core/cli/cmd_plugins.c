/* `hda plugins`: lists the loaded damping methods, their versions, ABI and
 * files, as a table for people or JSON for scripts. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"

#define USAGE "Usage: hda [--plugin FILE] [--plugin-dir DIR] plugins [--json] [-o FILE]\n"

#define HELP                                                                              \
    USAGE                                                                                 \
    "List the damping-method plugins hda loaded: name, version, plugin ABI and file.\n"   \
    "\n"                                                                                  \
    "  --json        print {\"plugins\": [{\"name\", \"version\", \"abi\", \"file\", "         \
    "\"summary\"}]}\n"                                                                     \
    "  -o FILE       write the listing to FILE instead of standard output\n"              \
    "  -h, --help    print this help\n"                                                   \
    "\n"                                                                                  \
    "Plugins are searched in --plugin FILE, --plugin-dir DIR, HDA_PLUGIN_PATH\n"          \
    "(colon-separated), the lib/hda/plugins directory beside hda's bin/, and\n" HDA_PREFIX \
    "/lib/hda/plugins; a file name found earlier shadows later ones.\n"

static void print_json(FILE *out, const hda_plugins *set)
{
    fputs("{\"plugins\": [", out);
    for (int i = 0; i < set->n; i++) {
        const hda_plugin *p = &set->plugin[i];
        fputs(i ? ",\n  {" : "\n  {", out);
        fputs("\"name\": ", out);
        cli_json_string(out, p->method->name);
        fputs(", \"version\": ", out);
        cli_json_string(out, p->method->version);
        fprintf(out, ", \"abi\": %u, \"file\": ", p->method->abi);
        cli_json_string(out, p->file);
        fputs(", \"summary\": ", out);
        cli_json_string(out, p->method->summary);
        fputc('}', out);
    }
    fputs(set->n ? "\n]}\n" : "]}\n", out);
}

static int width(int w, const char *s)
{
    int n = (int)strlen(s);
    return n > w ? n : w;
}

static void print_table(FILE *out, const hda_plugins *set)
{
    int wn = (int)strlen("NAME"), wv = (int)strlen("VERSION");
    for (int i = 0; i < set->n; i++) {
        wn = width(wn, set->plugin[i].method->name);
        wv = width(wv, set->plugin[i].method->version);
    }
    fprintf(out, "%-*s  %-*s  %-3s  %s\n", wn, "NAME", wv, "VERSION", "ABI", "FILE");
    for (int i = 0; i < set->n; i++) {
        const hda_plugin *p = &set->plugin[i];
        fprintf(out, "%-*s  %-*s  %-3u  %s\n", wn, p->method->name, wv, p->method->version,
                p->method->abi, p->file);
    }
}

/* `hda plugins [--json] [-o FILE] [--help]` over the plugins cli_parse()
 * loaded into cli->plugins.  Returns the exit status: 0, 2 for a usage
 * error or an unwritable output, 3 when writing fails. */
int cmd_plugins(hda_cli *cli, int argc, char **argv)
{
    int first = cli_parse(cli, argc, argv, HELP, NULL, "", NULL, NULL);
    if (first < 0)
        return cli->status;
    if (first < argc) {
        fprintf(stderr, "hda plugins: unexpected argument %s\n", argv[first]);
        fputs(USAGE "Run 'hda plugins --help' for details.\n", stderr);
        return HDA_EINPUT;
    }
    cli_inputs in;
    cli_out out;
    int rc = cli_begin_output(cli, NULL, cli->output, &in, &out);
    if (rc)
        return rc;
    if (cli->json)
        print_json(out.fp, &cli->plugins);
    else
        print_table(out.fp, &cli->plugins);
    if (cli->plugins.n == 0 && !cli->quiet && !cli->json) {
        char *path = cli_plugin_path(cli);
        fprintf(stderr, "hda: no plugins found in %s\n", path ? path : "the plugin path");
        free(path);
    }
    rc = cli_end_output(0, &out);
    cli_inputs_free(&in);
    return rc;
}
