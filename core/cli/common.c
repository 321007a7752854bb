/* What every file-reading subcommand shares: option parsing, loading a config
 * and its model, output files, JSON strings. */
#include <errno.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"

int cli_parse(hda_cli *cli, int argc, char **argv, const char *usage,
              const struct option *extra, const char *extra_short, cli_opt_handler handler,
              void *data)
{
    struct option opts[32];
    int n = 0;
    opts[n++] = (struct option){"json", no_argument, NULL, 'j'};
    opts[n++] = (struct option){"csv", no_argument, NULL, 'c'};
    opts[n++] = (struct option){"output", required_argument, NULL, 'o'};
    opts[n++] = (struct option){"help", no_argument, NULL, 'h'};
    for (const struct option *o = extra; o && o->name && n < 31; o++)
        opts[n++] = *o;
    opts[n] = (struct option){NULL, 0, NULL, 0};
    char shorts[64];
    snprintf(shorts, sizeof shorts, "+o:h%s", extra_short ? extra_short : "");
    optind = 1;
    opterr = 0;
    int c;
    while ((c = getopt_long(argc, argv, shorts, opts, NULL)) != -1) {
        switch (c) {
        case 'j': cli->json = 1; break;
        case 'c': cli->csv = 1; break;
        case 'o': cli->output = optarg; break;
        case 'h': fputs(usage, stdout); return -2;
        case '?':
        case ':':
            fprintf(stderr, "hda %s: %s option '%s'\n%s", argv[0],
                    c == ':' ? "missing argument to" : "unknown", argv[optind - 1], usage);
            return -1;
        default:
            if (!handler || handler(cli, c, optarg, data)) {
                fprintf(stderr, "%s", usage);
                return -1;
            }
        }
    }
    return optind;
}

int cli_parse_file(hda_cli *cli, int argc, char **argv, const char *usage,
                   const struct option *extra, const char *extra_short, cli_opt_handler handler,
                   void *data)
{
    int first = cli_parse(cli, argc, argv, usage, extra, extra_short, handler, data);
    if (first >= 0 && argc - first != 1) {
        fprintf(stderr, "hda %s: expected one config file\n%s", argv[0], usage);
        return -1;
    }
    return first;
}

int cli_load_model(hda_cli *cli, const char *file, hda_config **cfg, hda_model **model)
{
    *cfg = NULL;
    *model = NULL;
    int rc = hda_config_load(file, cli->datadir, cfg);
    if (rc)
        return cli_fail(rc);
    if ((rc = hda_model_from_config(*cfg, &cli->plugins, model))) {
        hda_config_free(*cfg);
        *cfg = NULL;
        return cli_fail(rc);
    }
    hda_model *m = *model;
    for (int p = 0; p < m->npatch; p++) {
        hda_patch *pt = &m->patch[p];
        if (pt->method->patch_check && (rc = pt->method->patch_check(pt->method_state, pt, m))) {
            hda_model_free(m);
            hda_config_free(*cfg);
            *model = NULL;
            *cfg = NULL;
            return cli_fail(rc);
        }
    }
    return HDA_OK;
}

/* Whether patch p is kept by keep_mask (see cli_model_subset()). */
static int subset_keeps(unsigned long long keep_mask, int p)
{
    return p < 64 ? (int)((keep_mask >> p) & 1u) : keep_mask == ~0ull;
}

int cli_model_subset(const hda_config *cfg, const hda_plugins *plugins,
                     unsigned long long keep_mask, hda_model **model)
{
    *model = NULL;
    const hda_material *mat = cfg->beam.material;
    hda_beam bm = {cfg->beam.length, cfg->beam.width, cfg->beam.thickness, mat->youngs_modulus,
                   mat->density, mat->loss_factor, {cfg->beam.bc[0], cfg->beam.bc[1]}};
    hda_model *m = NULL;
    int rc = hda_model_new(&bm, cfg->analysis.temperature, &m);
    if (rc)
        return rc;
    m->cfg = cfg;
    /* Each kept patch gets a state of its own from its plugin, so that the
     * model owns and frees it like any other; the config is only read. */
    for (int p = 0; p < cfg->npatch && !rc; p++) {
        if (!subset_keeps(keep_mask, p))
            continue;
        const hda_patch_cfg *pc = &cfg->patch[p];
        const hda_method *method = hda_plugins_find(plugins, pc->method);
        if (!method) {
            rc = hda_plugins_missing(plugins, pc->method, hda_node_get(pc->node, "method"));
            break;
        }
        void *mstate = NULL;
        for (int k = 0; k < plugins->n; k++)
            if (plugins->plugin[k].method == method)
                mstate = plugins->plugin[k].state;
        void *state = NULL;
        if (method->patch_parse && (rc = method->patch_parse(mstate, cfg, pc->node, &state)))
            break;
        unsigned fields = method->patch_fields ? method->patch_fields(mstate, state) : 0;
        if ((rc = hda_model_add_patch(m, method, mstate, state, pc->span, fields))) {
            if (method->patch_free && state)
                method->patch_free(mstate, state);
        } else {
            m->patch[m->npatch - 1].target = pc->target;
        }
    }
    if (!rc && !(rc = hda_model_mesh(m, cfg->mesh.elements)))
        rc = hda_model_assemble(m);
    for (int p = 0; !rc && p < m->npatch; p++) {
        hda_patch *pt = &m->patch[p];
        if (pt->method->patch_check)
            rc = pt->method->patch_check(pt->method_state, pt, m);
    }
    if (rc) {
        hda_model_free(m);
        return rc;
    }
    *model = m;
    return HDA_OK;
}

FILE *cli_output(const hda_cli *cli)
{
    if (!cli->output || !strcmp(cli->output, "-"))
        return stdout;
    FILE *f = fopen(cli->output, "w");
    if (!f)
        fprintf(stderr, "hda: cannot write %s: %s\n", cli->output, strerror(errno));
    return f;
}

void cli_close_output(FILE *out)
{
    if (out && out != stdout)
        fclose(out);
    else if (out)
        fflush(out);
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

void cli_json_string(FILE *out, const char *s)
{
    fputc('"', out);
    for (const unsigned char *p = (const unsigned char *)s; p && *p; p++) {
        if (*p == '"' || *p == '\\')
            fprintf(out, "\\%c", *p);
        else if (*p == '\n')
            fputs("\\n", out);
        else if (*p < 0x20)
            fprintf(out, "\\u%04x", *p);
        else
            fputc(*p, out);
    }
    fputc('"', out);
}
