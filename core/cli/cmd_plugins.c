/* `hda plugins`: lists the loaded damping methods, their versions, ABI and
 * files, as a table for people or JSON for scripts. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"

#define USAGE "Usage: hda [--plugin FILE] [--plugin-dir DIR] plugins [--json] [-o FILE]\n"

#define HELP                                                                              \
    USAGE                                                                                 \
    "\nList the damping-method plugins hda loaded: name, version, plugin ABI and file,\n"  \
    "and those it could not load (version \"broken\"; exit status 4).\n"                  \
    "\n"                                                                                  \
    "  --json        print {\"plugins\": [{\"name\", \"version\", \"abi\", \"file\", "         \
    "\"summary\"}],\n"                                                                    \
    "                \"broken\": [{\"name\", \"abi\", \"file\", \"reason\"}]}\n"               \
    "  -o FILE       write the listing to FILE instead of standard output\n"              \
    "\n"                                                                                  \
    "Plugins are searched in --plugin FILE, --plugin-dir DIR, HDA_PLUGIN_PATH\n"          \
    "(colon-separated) and the lib/hda/plugins directory beside hda's bin/; a file\n"     \
    "name found earlier shadows later ones.  A plugin must be a regular file that\n"      \
    "nobody but you and root can change, in directories nobody else can change.\n"

static void print_json(FILE *out, const hda_plugins *set)
{
    fputs("{\"plugins\": [", out);
    for (int i = 0; i < set->n; i++) {
        const hda_plugin *p = &set->plugin[i];
        fputs(i ? ",\n  {" : "\n  {", out);
        fputs("\"name\": ", out);
        hda_json_string(out, p->method->name);
        fputs(", \"version\": ", out);
        hda_json_string(out, p->method->version);
        fprintf(out, ", \"abi\": %u, \"file\": ", p->method->abi);
        hda_json_string(out, p->file);
        fputs(", \"summary\": ", out);
        hda_json_string(out, p->method->summary);
        fputc('}', out);
    }
    fputs(set->n ? "\n], \"broken\": [" : "], \"broken\": [", out);
    for (int i = 0; i < set->nbroken; i++) {
        const hda_plugin_broken *b = &set->broken[i];
        fputs(i ? ",\n  {" : "\n  {", out);
        fputs("\"name\": ", out);
        hda_json_string(out, b->method);
        /* An ABI number only when the file declared one. */
        if (b->abi)
            fprintf(out, ", \"abi\": %u", b->abi);
        fputs(", \"file\": ", out);
        hda_json_string(out, b->file);
        fputs(", \"reason\": ", out);
        hda_json_string(out, b->reason);
        fputc('}', out);
    }
    fputs(set->nbroken ? "\n]}\n" : "]}\n", out);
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
    for (int i = 0; i < set->nbroken; i++)
        wn = width(wn, set->broken[i].method[0] ? set->broken[i].method : "-");
    if (set->nbroken)
        wv = width(wv, "broken");
    fprintf(out, "%-*s  %-*s  %-3s  %s\n", wn, "NAME", wv, "VERSION", "ABI", "FILE");
    for (int i = 0; i < set->n; i++) {
        const hda_plugin *p = &set->plugin[i];
        fprintf(out, "%-*s  %-*s  %-3u  %s\n", wn, p->method->name, wv, p->method->version,
                p->method->abi, p->file);
    }
    /* A broken file's name is what it declares (or its file name), its ABI
     * only when declared: nothing of it was run to ask. */
    for (int i = 0; i < set->nbroken; i++) {
        const hda_plugin_broken *b = &set->broken[i];
        char abi[16] = "-";
        if (b->abi)
            snprintf(abi, sizeof abi, "%u", b->abi);
        fprintf(out, "%-*s  %-*s  %-3s  %s\n", wn, b->method[0] ? b->method : "-", wv, "broken",
                abi, b->file);
    }
}

/* Records "N plugin files or directories could not be loaded: A, B" and
 * returns HDA_EPLUGIN;
 * the reasons were the warnings of cli_load_plugins(). */
static int broken_error(const hda_plugins *set)
{
    char files[1536] = "";
    size_t used = 0;
    for (int i = 0; i < set->nbroken && used < sizeof files; i++) {
        int w = snprintf(files + used, sizeof files - used, "%s%s", i ? ", " : "",
                         set->broken[i].file);
        if (w < 0)
            break;
        used += (size_t)w;
    }
    if (set->nbroken == 1)
        return hda_error(HDA_EPLUGIN, "1 plugin file or directory could not be loaded: %s",
                         files);
    return hda_error(HDA_EPLUGIN, "%d plugin files or directories could not be loaded: %s",
                     set->nbroken, files);
}

/* `hda plugins [--json] [-o FILE] [--help]` over the plugins cli_parse()
 * loaded into cli->plugins.  Returns the exit status: 0, 2 for a usage
 * error or an unwritable output, 3 when writing fails, 4 when a plugin file
 * could not be loaded (it is listed all the same). */
int cmd_plugins(hda_cli *cli, int argc, char **argv)
{
    int first = cli_parse(cli, argc, argv, HELP, NULL, "", NULL, NULL);
    if (first < 0)
        return cli->status;
    if (first < argc) {
        return cli_usage_error("plugins", USAGE, "unexpected argument '%s': plugins takes no file",
                               argv[first]);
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
    if (cli->plugins.n == 0 && cli->plugins.nbroken == 0 && !cli->quiet && !cli->json) {
        char *path = cli_plugin_path(cli);
        hda_warn("no plugins found in %s", path ? path : "the plugin path");
        free(path);
    }
    rc = cli_end_output(0, &out);
    cli_inputs_free(&in);
    if (!rc && cli->plugins.nbroken)
        return cli_fail(broken_error(&cli->plugins));
    return rc;
}
