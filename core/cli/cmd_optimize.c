/* `hda optimize`: the best layout under the rule design's budget and
 * constraints, the rules' gap to it, and the rules the optimum breaks. */
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "cli.h"
#include "hda/optimize.h"

#define OPTIMIZE_USAGE                                                                         \
    "Usage: hda optimize [--json] [-o layout.yaml] [-j N] [--evaluations N] [--keep N]\n"      \
    "                    [--objective min|sum] [--weights MODE:W,...] [--no-ordering-rule]\n"  \
    "                    beam.yaml\n"                                                          \
    "\nRuns hda design, then searches the patches' positions and lengths (NLopt DIRECT-L,\n"   \
    "then BOBYQA) for the best discrete choices of method, layers and transducer per\n"      \
    "target, controllers tuned on every layout, within the design's per-patch budget,\n"     \
    "without overlap and with every loop's gain margin at least the rulebook's.  Reports\n"   \
    "each target's loss factor under the rules and at the optimum, the gap in per cent and\n" \
    "the rules the optimum breaks; the optimum is never worse than the rule design.\n"       \
    "\n  -o FILE            write the optimum as a layout (the input of hda verify)\n"         \
    "  --json             machine output\n"                                                    \
    "  -j N, --jobs N     threads, 1 to 256 (default: the number of processors); the\n"       \
    "                     result is the same for any N\n"                                      \
    "  --evaluations N    layout models the search may build, 10 to 100000 (default 120)\n"   \
    "  --keep N           discrete choices searched after screening, 1 to 64 (default 2)\n"   \
    "  --objective min    maximise the smallest target loss factor (default)\n"               \
    "  --objective sum    maximise the weighted sum of the target loss factors\n"             \
    "  --weights LIST     weights of --objective sum, e.g. 1:2,3:0.5 (mode:weight; 1 when\n"  \
    "                     not listed)\n"                                                        \
    "  --no-ordering-rule let a lower target use a passive method after a higher one took\n"  \
    "                     an active one (METHOD-ORDER off)\n"

typedef struct optimize_args {
    hda_optimize_opts opts;
    long jobs, evaluations, keep;
    const char *weights;  /* --weights, parsed once the config is read */
} optimize_args;

static int optimize_opt(hda_cli *cli, int opt, const char *arg, void *data)
{
    optimize_args *a = data;
    switch (opt) {
    case 'j':
        return cli_int_option("optimize", "-j/--jobs", arg, 1, HDA_MAX_JOBS, &a->jobs);
    case 'e':
        return cli_int_option("optimize", "--evaluations", arg, 10, 100000, &a->evaluations);
    case 'k':
        return cli_int_option("optimize", "--keep", arg, 1, HDA_OPTIMIZE_MAX_KEEP, &a->keep);
    case 'b':
        if (!strcmp(arg, "min"))
            a->opts.objective = HDA_OBJECTIVE_MIN;
        else if (!strcmp(arg, "sum"))
            a->opts.objective = HDA_OBJECTIVE_SUM;
        else {
            fprintf(stderr, "hda optimize: --objective expects min or sum, got '%s'\n", arg);
            return -1;
        }
        return 0;
    case 'w':
        a->weights = arg;
        return 0;
    case 'n':
        a->opts.ordering_rule = 0;
        return 0;
    default:
        return -1;
    }
}

/* Parses --weights "MODE:W,..." into opts.weight; each mode must be one of
 * the config's design.targets and each weight a positive finite number.
 * Returns 0, or 2 after a message. */
static int parse_weights(const char *list, const hda_config *cfg, hda_optimize_opts *opts)
{
    if (opts->objective != HDA_OBJECTIVE_SUM) {
        fprintf(stderr, "hda optimize: --weights needs --objective sum\n");
        return HDA_EINPUT;
    }
    const char *p = list;
    for (int item = 1;; item++) {
        char *end;
        long mode = strtol(p, &end, 10);
        int target = 0;
        for (int k = 0; k < cfg->design.ntarget; k++)
            target |= cfg->design.target[k] == mode;
        double w = 0;
        if (end != p && *end == ':') {
            const char *q = end + 1;
            w = strtod(q, &end);
            if (end == q)
                w = 0;
        }
        if (!(w > 0) || !isfinite(w) || (*end && *end != ',') || mode < 1) {
            fprintf(stderr, "hda optimize: --weights item %d: expected MODE:WEIGHT with a "
                    "positive weight (e.g. 1:2,3:0.5), got '%s'\n", item, list);
            return HDA_EINPUT;
        }
        if (!target) {
            fprintf(stderr, "hda optimize: --weights item %d: mode %ld is not one of "
                    "design.targets of %s\n", item, mode, hda_doc_file(cfg->doc));
            return HDA_EINPUT;
        }
        opts->weight[mode] = w;
        if (!*end)
            return 0;
        p = end + 1;
    }
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* Whether a rule outcome counts as broken: failed, or a warning. */
static int broken(const hda_rule_outcome *o)
{
    return o->status == HDA_RULE_FAIL || o->status == HDA_RULE_WARN;
}

static void print_json(FILE *out, const hda_optimum *r, const hda_optimize_opts *opts,
                       double seconds)
{
    double temps[HDA_MAX_TEMPERATURES];
    fprintf(out, "{\"objective\": \"%s\", \"ordering_rule\": %s, \"temperature_points\": %d, "
            "\"targets\": [", opts->objective == HDA_OBJECTIVE_SUM ? "sum" : "min",
            opts->ordering_rule ? "true" : "false",
            hda_config_temperatures(r->rules->cfg, temps, HDA_MAX_TEMPERATURES));
    for (int t = r->ntarget - 1; t >= 0; t--) {
        const hda_optimum_target *ot = &r->target[t];
        hda_print(out, "%s\n  {\"mode\": %d, \"eta_rules\": %.6g, \"eta_optimum\": %.6g, "
                  "\"gap_percent\": %.6g}", t == r->ntarget - 1 ? "" : ",", ot->mode,
                  ot->eta_rules, ot->eta_optimum, ot->gap_percent);
    }
    hda_print(out, "],\n \"objective_rules\": %.6g, \"objective_optimum\": %.6g, "
              "\"from_rules\": %s,\n \"layout\": [", r->objective_rules, r->objective_optimum,
              r->from_rules ? "true" : "false");
    const hda_model *m = r->optimum->layout;
    for (int p = 0; m && p < m->npatch; p++) {
        fprintf(out, "%s\n  {\"mode\": %d, \"method\": ", p ? "," : "", m->patch[p].target);
        hda_json_string(out, m->patch[p].method->name);
        hda_print(out, ", \"span\": [%.6g, %.6g], \"mass_kg\": %.6g}", m->patch[p].span[0],
                  m->patch[p].span[1], m->patch[p].mass);
    }
    fputs("],\n \"rules_broken\": [", out);
    int any = 0;
    for (int i = 0; i < r->optimum->noutcome; i++) {
        const hda_rule_outcome *o = &r->optimum->outcome[i];
        if (!broken(o))
            continue;
        fputs(any++ ? ",\n  " : "\n  ", out);
        hda_json_rule_outcome(out, o, 0);
    }
    hda_print(out, "],\n \"choices\": %d, \"screened\": %d, \"searched\": %d, \"evaluations\": %d, "
              "\"seconds\": %.4f}\n", r->choices, r->screened, r->searched, r->evaluations,
              seconds);
}

static void print_text(FILE *out, const hda_optimum *r, const hda_optimize_opts *opts,
                       double seconds)
{
    const hda_config *cfg = r->rules->cfg;
    const double L = cfg->beam.length;
    fprintf(out, "Optimize %s: objective %s of the target loss factors, ordering rule %s\n\n",
            cfg->name, opts->objective == HDA_OBJECTIVE_SUM ? "weighted sum" : "smallest",
            opts->ordering_rule ? "kept" : "off");
    double temps[HDA_MAX_TEMPERATURES];
    const int nt = hda_config_temperatures(cfg, temps, HDA_MAX_TEMPERATURES);
    if (nt > 1)
        hda_print(out, "eta: the worst over %d temperatures from %.1f to %.1f degC\n\n", nt,
                  temps[0] - 273.15, temps[nt - 1] - 273.15);
    fputs("mode  eta rules  eta optimum  gap\n", out);
    for (int t = r->ntarget - 1; t >= 0; t--) {
        const hda_optimum_target *ot = &r->target[t];
        hda_print(out, "%4d  %9.4f  %11.4f  %5.1f %%\n", ot->mode, ot->eta_rules, ot->eta_optimum,
                  ot->gap_percent);
    }
    hda_print(out, "objective: rules %.4f, optimum %.4f%s\n", r->objective_rules,
              r->objective_optimum, r->from_rules ? " (nothing better found: the rule layout)" : "");
    fputs("\noptimum layout:\n", out);
    const hda_model *m = r->optimum->layout;
    for (int p = 0; m && p < m->npatch; p++) {
        const hda_patch *pt = &m->patch[p];
        char desc[256] = "";
        if (pt->method->patch_describe)
            pt->method->patch_describe(pt->method_state, pt->state, desc, sizeof desc);
        hda_print(out, "  mode %d: %s, x/L %.3f-%.3f (%.1f-%.1f mm), %.2f g%s%s\n", pt->target,
                  pt->method->name, pt->span[0], pt->span[1], 1e3 * L * pt->span[0],
                  1e3 * L * pt->span[1], 1e3 * pt->mass, *desc ? ": " : "", desc);
    }
    fputs("\nrules the optimum breaks:\n", out);
    int any = 0;
    for (int i = 0; i < r->optimum->noutcome; i++) {
        const hda_rule_outcome *o = &r->optimum->outcome[i];
        if (!broken(o))
            continue;
        char where[24] = "";
        if (o->patch >= 0)
            snprintf(where, sizeof where, "patch %d: ", o->patch + 1);
        fprintf(out, "  %-5s %-19s §%-10s %s%s\n", hda_rule_status_name(o->status), o->rule->id,
                o->rule->section, where, o->message);
        any++;
    }
    if (!any)
        fputs("  none\n", out);
    hda_print(out, "\n%d choices of method and layers, %d screened, %d searched; %d layout models "
              "evaluated in %.0f ms\n", r->choices, r->screened, r->searched, r->evaluations,
              1e3 * seconds);
}

int cmd_optimize(hda_cli *cli, int argc, char **argv)
{
    optimize_args a;
    memset(&a, 0, sizeof a);
    a.opts = hda_optimize_defaults();
    a.evaluations = a.opts.evaluations;
    a.keep = a.opts.keep;
    static const struct option extra[] = {{"jobs", required_argument, NULL, 'j'},
                                          {"evaluations", required_argument, NULL, 'e'},
                                          {"keep", required_argument, NULL, 'k'},
                                          {"objective", required_argument, NULL, 'b'},
                                          {"weights", required_argument, NULL, 'w'},
                                          {"no-ordering-rule", no_argument, NULL, 'n'},
                                          {NULL, 0, NULL, 0}};
    int first = cli_parse_file(cli, argc, argv, OPTIMIZE_USAGE, extra, "j:", optimize_opt, &a);
    if (first < 0)
        return cli->status;
    a.opts.jobs = (int)a.jobs;
    a.opts.evaluations = (int)a.evaluations;
    a.opts.keep = (int)a.keep;
    hda_config *cfg = NULL;
    int rc = hda_config_load(argv[first], cli->datadir, &cfg);
    if (rc)
        return cli_fail(rc);
    if (a.weights && (rc = parse_weights(a.weights, cfg, &a.opts))) {
        hda_config_free(cfg);
        return rc;
    }
    /* -o is the layout; the report goes to stdout.  Both open before the
     * search, so that an unwritable file fails at once. */
    cli_inputs in = {0};
    cli_out report = {.fd = -1}, layout = {.fd = -1};
    if ((rc = cli_inputs_of(cli, argv[first], &in)) ||
        (rc = cli_inputs_add(&in, cfg->design.rulebook)) ||
        (rc = cli_out_open(&report, NULL, &in)) ||
        (cli->output && (rc = cli_out_open(&layout, cli->output, &in))))
        rc = cli_fail(rc);
    hda_optimum *r = NULL;
    const double t0 = now();
    if (!rc && (rc = hda_optimize_run(cfg, &cli->plugins, cli->datadir, &a.opts, &r)))
        rc = cli_fail(rc);
    const double seconds = now() - t0;
    if (!rc) {
        if (cli->json)
            print_json(report.fp, r, &a.opts, seconds);
        else
            print_text(report.fp, r, &a.opts, seconds);
    }
    if (!rc && layout.fp) {
        fputs(r->layout_text, layout.fp);
        if (ferror(layout.fp))
            rc = cli_fail(hda_error(HDA_EINPUT, "could not write the layout"));
    }
    if (hda_print_refused())
        rc = 0; /* the commit says which number and drops the documents */
    /* The layout first, the report last: it describes it. */
    if (!rc && layout.fp)
        rc = cli_end_output(rc, &layout);
    rc = cli_end_output(rc, &report);
    cli_out_abort(&layout);
    cli_inputs_free(&in);
    hda_optimum_free(r);
    hda_config_free(cfg);
    return rc;
}
