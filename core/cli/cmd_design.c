/* `hda design`, `hda verify`, `hda recommend` and `hda rules`: the rule
 * engine's commands and their reports (text for people, JSON for scripts). */
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "cli.h"
#include "report.h"

#define DESIGN_USAGE                                                                           \
    "Usage: hda design [--json] [-o layout.yaml] [--plot DIR] [--report FILE] [-j N] beam.yaml\n"                           \
    "\nRuns the paper's flowchart (§5.1): for each of design.targets from the highest mode\n"  \
    "down, each method's rule-bounded candidates are evaluated with the FE model and the\n"   \
    "best half-power loss factor within the mass budget wins; once an active method wins,\n"  \
    "lower targets take it.  The patches are then combined, overlaps resolved, controllers\n" \
    "re-tuned from the highest target down and the whole layout verified against every\n"     \
    "rule of design.rulebook.  Exit status 1 when a rule fails.\n"                            \
    "\n  -o FILE    write the layout as a config (the input of hda verify)\n"                   \
    "  --plot DIR also write the plots of `hda plot` for the layout (SVG and PNG) into DIR\n" \
    "  --report FILE\n"                                                                        \
    "             also write the report as one self-contained HTML page with its plots\n"  \
    "  --json     machine output\n"                                                             \
    "  -j N, --jobs N\n"                                                                       \
    "             evaluate each method's candidates on N threads, 1 to 256 (default: the\n"   \
    "             number of processors); the design and its report are the same for any N\n"

#define VERIFY_USAGE                                                                          \
    "Usage: hda verify [--json] [-o FILE] [--report FILE] layout.yaml\n"                                                \
    "\nChecks the patches of a layout (a config, as hda design -o writes) against every\n"   \
    "rule of design.rulebook and the FE model: each target's half-power loss factor and\n"  \
    "frequency on the combined layout.  Exit status 1 when a rule fails.\n"                  \
    "\n  --json     machine output\n  -o FILE    write the report to FILE\n"                      \
    "  --report FILE\n"                                                                        \
    "             also write the report as one self-contained HTML page with its plots\n"

#define RECOMMEND_USAGE                                                                       \
    "Usage: hda recommend [--json] [-o FILE] beam.yaml\n"                                               \
    "\nRules-only advice from the bare beam, without optimisation: the targets from the\n"   \
    "highest down, their strain-energy peaks, the mass budget, and the spans and layers\n"   \
    "each method would try.\n\n  --json     machine output\n  -o FILE    write the advice to FILE\n"

#define RULES_USAGE                                                                           \
    "Usage: hda rules [--json] [-o FILE] [--rulebook NAME|FILE]\n"                                      \
    "\nPrints the rulebook (default paper-2020): every rule's id, source section,\n"         \
    "severity, kind and the method or core that checks it, its text and parameters.\n"      \
    "\n  --rulebook R  a shipped rulebook name or a path to your own\n"                       \
    "  --json        machine output\n  -o FILE       write the listing to FILE\n"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* Who checks a rule kind: "core", a method's name, or "nobody". */
static const char *provider(const hda_plugins *plugins, const char *kind)
{
    const hda_method *owner;
    void *state;
    if (!hda_rule_kind_find(plugins, kind, &owner, &state))
        return "nobody";
    return owner ? owner->name : "core";
}

static void print_rules_text(FILE *out, const hda_design *d)
{
    fputs("\nrules:\n", out);
    for (int i = 0; i < d->noutcome; i++) {
        const hda_rule_outcome *o = &d->outcome[i];
        char where[24] = "";
        if (o->patch >= 0)
            snprintf(where, sizeof where, "patch %d: ", o->patch + 1);
        fprintf(out, "  %-9s %-19s §%-10s %s%s\n", hda_rule_status_name(o->status), o->rule->id,
                o->rule->section, where, o->message);
    }
    int counts[5] = {0};
    for (int i = 0; i < d->noutcome; i++)
        counts[d->outcome[i].status]++;
    fprintf(out, "  %d pass, %d warn, %d fail, %d n/a, %d unchecked\n", counts[HDA_RULE_PASS],
            counts[HDA_RULE_WARN], counts[HDA_RULE_FAIL], counts[HDA_RULE_NA],
            counts[HDA_RULE_NO_KIND]);
}

static void describe(const hda_patch *p, char *buf, size_t len)
{
    buf[0] = '\0';
    if (p->method->patch_describe)
        p->method->patch_describe(p->method_state, p->state, buf, len);
}

/* The report of design (with choices) or verify (without). */
static void print_design_text(FILE *out, const hda_design *d, const hda_design_temps *dt,
                              double seconds)
{
    const hda_config *cfg = d->cfg;
    const double L = cfg->beam.length;
    hda_print(out, "%s %s: %.1f x %.1f x %.2f mm %s, %s-%s; rulebook %s", d->kind ? "Verify" : "Design",
              cfg->name, L * 1e3, cfg->beam.width * 1e3, cfg->beam.thickness * 1e3,
              cfg->beam.material->name, hda_bc_name(cfg->beam.bc[0]), hda_bc_name(cfg->beam.bc[1]),
              d->rules->name);
    if (d->budget_kg > 0)
        hda_print(out, "; budget %.2f g per patch", 1e3 * d->budget_kg);
    fputs("\n\ntargets, highest first:\n", out);
    /* Over a temperature range candidates are ranked by their worst eta. */
    double temps[HDA_MAX_TEMPERATURES];
    const int nt = hda_config_temperatures(cfg, temps, HDA_MAX_TEMPERATURES);
    char ranked[64] = "eta";
    if (nt > 1)
        snprintf(ranked, sizeof ranked, "worst eta over %g-%g \u00B0C", temps[0] - 273.15,
                 temps[nt - 1] - 273.15);
    for (int t = 0; t < d->ntarget; t++) {
        const hda_design_target *tg = &d->target[t];
        const hda_target_result *tr = &d->result[t];
        hda_print(out, "mode %d (%.2f Hz", tg->mode, tg->f_hz);
        if (tg->has_peak)
            hda_print(out, ", peak %.3f-%.3f, max at %.3f", tg->lobe[0], tg->lobe[1], tg->peak_max);
        else
            fputs(", no strain-energy peak", out);
        if (tg->amplitude > 0)
            hda_print(out, ", amplitude %.3g mm", 1e3 * tg->amplitude);
        fputs(")\n", out);
        if (tr->patch < 0) {
            fputs("  no patch", out);
            for (int k = 0; k < tr->nmethod; k++)
                fprintf(out, "; %s: %s", tr->best[k].method->name, tr->best[k].why);
            fputc('\n', out);
        } else {
            const hda_patch *p = &d->layout->patch[tr->patch];
            char desc[256];
            describe(p, desc, sizeof desc);
            hda_print(out, "  %s, x/L %.3f-%.3f (%.1f-%.1f mm), %.2f g%s%s\n", p->method->name,
                      p->span[0], p->span[1], 1e3 * L * p->span[0], 1e3 * L * p->span[1],
                      1e3 * p->mass, *desc ? ": " : "", desc);
            fprintf(out, "  %s", p->method->merit_name ? p->method->merit_name : "eta");
            if (tr->eta_alone > 0)
                hda_print(out, " alone %.4f,", tr->eta_alone);
            if (tr->has_hybrid)
                hda_print(out, " %s%.4f (bare beam %.4g); f %.2f Hz (%+.2f Hz), peak %.2f Hz",
                          tr->eta_alone > 0 ? "in the layout " : "", tr->eta_hybrid, tr->eta_bare,
                          tr->f_layout, tr->f_layout - tr->f_bare, tr->f_hybrid);
            else
                hda_print(out, " (no half-power peak found); f %.2f Hz (%+.2f Hz)", tr->f_layout,
                          tr->f_layout - tr->f_bare);
            if (tr->a_max > 0)
                hda_print(out, "; a_max %.3g mm at x/L %.3g", 1e3 * tr->a_max,
                          cfg->analysis.response_at);
            if (tr->gain_margin > 0)
                hda_print(out, "; gain margin %.3g", tr->gain_margin);
            fputc('\n', out);
            if (dt->n[t]) {
                fputs("  eta over temperature:", out);
                for (int k = 0; k < dt->n[t]; k++) {
                    if (dt->ok[t][k])
                        hda_print(out, "%s %.4f at %g \u00B0C", k ? "," : "", dt->hp[t][k].eta,
                                  dt->t[k] - 273.15);
                    else
                        hda_print(out, "%s no peak at %g \u00B0C", k ? "," : "", dt->t[k] - 273.15);
                }
                int at;
                const double w = hda_worst_over_temperature(dt->n[t], dt->hp[t], dt->ok[t], &at);
                hda_print(out, "; worst %.4f at %g \u00B0C\n", w, dt->t[at] - 273.15);
            }
            if (d->kind == 0 && tr->chosen >= 0 && *tr->best[tr->chosen].placed)
                fprintf(out, "  placed: %s\n", tr->best[tr->chosen].placed);
        }
        if (*tr->dropped)
            fprintf(out, "  %s patch %s\n", tr->best[tr->chosen].method->name, tr->dropped);
        for (int k = 0; d->kind == 0 && k < tr->nmethod; k++) {
            const hda_method_best *b = &tr->best[k];
            if (b->ok)
                hda_print(out, "  %s %s: best %s %.4f of %d candidates (%s)\n",
                          k == tr->chosen ? "*" : " ", b->method->name,
                          b->method->merit_name ? b->method->merit_name : ranked, b->eta,
                          b->evaluated, b->summary);
            else
                fprintf(out, "    %s: %s\n", b->method->name, b->why);
        }
        if (d->kind == 0 && tr->forced_active)
            fputs("    (active by the ordering rule: a higher target took AD)\n", out);
    }
    hda_print(out, "\nmass: beam %.2f g", 1e3 * d->layout->beam_mass);
    for (int p = 0; p < d->layout->npatch; p++)
        hda_print(out, ", patch %d %.2f g", p + 1, 1e3 * d->layout->patch[p].mass);
    fputc('\n', out);
    print_rules_text(out, d);
    if (d->kind == 0)
        hda_print(out, "\n%d candidate models evaluated in %.0f ms\n", d->evaluated, 1e3 * seconds);
}

/* The options of design beyond the shared ones. */
typedef struct design_opts {
    const char *plot_dir; /* --plot DIR, or NULL */
    long jobs;            /* -j N; 0: one per processor */
    const char *report;   /* --report FILE, or NULL */
} design_opts;

static int design_opt(hda_cli *cli, int opt, const char *arg, void *data)
{
    design_opts *o = data;
    if (opt == 'p') {
        o->plot_dir = arg;
        return 0;
    }
    if (opt == 'R') {
        o->report = arg;
        return 0;
    }
    if (opt == 'j')
        return cli_int_option("design", "-j/--jobs", arg, 1, HDA_MAX_JOBS, &o->jobs);
    return -1;
}

/* Plots the designed layout into dir: the config design verified, whose
 * text is the -o file's, so plot messages give that file's lines. */
static int plot_layout(hda_cli *cli, const hda_design *d, cli_outdir *dir)
{
    return cli_plot_all(cli, d->layout_cfg, dir);
}

static int run_design(hda_cli *cli, int argc, char **argv, int kind)
{
    const char *usage = kind == 0 ? DESIGN_USAGE : kind == 1 ? VERIFY_USAGE : RECOMMEND_USAGE;
    design_opts opts = {NULL, 0, NULL};
    static const struct option extra[] = {{"plot", required_argument, NULL, 'p'},
                                          {"jobs", required_argument, NULL, 'j'},
                                          {"report", required_argument, NULL, 'R'},
                                          {NULL, 0, NULL, 0}};
    static const struct option verify_extra[] = {{"report", required_argument, NULL, 'R'},
                                                 {NULL, 0, NULL, 0}};
    int first = cli_parse_file(cli, argc, argv, usage,
                               kind == 0 ? extra : kind == 1 ? verify_extra : NULL,
                               kind == 0 ? "j:" : "", kind < 2 ? design_opt : NULL, &opts);
    if (first < 0)
        return cli->status;
    const char *plot_dir = opts.plot_dir;
    /* For design, -o is the layout; the report goes to stdout.  Every
     * output is opened before the design runs, so that an unwritable one
     * fails at once. */
    hda_config *cfg = NULL;
    int rc = hda_config_load(argv[first], cli->datadir, &cfg);
    if (rc)
        return cli_fail(rc);
    if (kind == 0 && cfg->npatch > 0) {
        /* A given patches: block is left out of the design, but it is still
         * validated exactly as analyze does, so a config design accepts is
         * one every command accepts. */
        hda_model *given = NULL;
        if ((rc = hda_model_from_config_subset(cfg, &cli->plugins, NULL, 1, &given))) {
            hda_config_free(cfg);
            return cli_fail(rc);
        }
        hda_model_free(given);
    }
    cli_inputs in = {0};
    cli_out report = {.fd = -1}, layout = {.fd = -1};
    cli_outdir plots = {0};
    cli_report html = {.path = opts.report};
    /* The config's rulebook is read too when it is a file of its own. */
    if ((rc = cli_inputs_of(cli, argv[first], &in)) ||
        (rc = cli_inputs_add(&in, cfg->design.rulebook)) ||
        (rc = cli_out_open(&report, kind == 0 ? NULL : cli->output, &in)) ||
        (kind == 0 && cli->output && (rc = cli_out_open(&layout, cli->output, &in))))
        rc = cli_fail(rc);
    if (!rc && plot_dir)
        rc = cli_plot_begin(cfg, plot_dir, &in, &plots);
    if (!rc)
        rc = cli_report_begin(&html, &in, kind == 0 ? &layout : &report);
    if (rc) {
        cli_plot_end(rc, &plots, &in);
        cli_out_abort(&report);
        cli_out_abort(&layout);
        cli_inputs_free(&in);
        hda_config_free(cfg);
        return rc;
    }
    hda_design *d = NULL;
    const double t0 = now();
    rc = kind == 0   ? hda_design_run_jobs(cfg, &cli->plugins, cli->datadir, (int)opts.jobs, &d)
         : kind == 1 ? hda_verify_run(cfg, &cli->plugins, cli->datadir, &d)
                     : hda_recommend_run(cfg, &cli->plugins, cli->datadir, &d);
    const double seconds = now() - t0;
    FILE *out = report.fp;
    if (rc) {
        rc = cli_fail(rc);
    } else if (kind == 2) {
        const double L = cfg->beam.length;
        if (cli->json) {
            hda_document_recommend(out, d);
        } else {
            fprintf(out, "Recommendations for %s (rulebook %s, no optimisation)\n", cfg->name,
                    d->rules->name);
            if (d->budget_kg > 0)
                hda_print(out, "mass budget per patch: %.2f g (%s)\n", 1e3 * d->budget_kg,
                          cfg->design.budget_transducer ? "the AD transducer's mass, §3.3" : "design.budget");
            fputs("assign methods from the highest target down (§5.1); once AD wins, lower "
                  "targets take AD\n", out);
            for (int t = 0; t < d->ntarget; t++) {
                const hda_design_target *tg = &d->target[t];
                hda_print(out, "\nmode %d, %.2f Hz: ", tg->mode, tg->f_hz);
                if (tg->has_peak)
                    hda_print(out, "peak %.3f-%.3f (%.1f-%.1f mm), its 90 %% energy %.3f-%.3f, max "
                              "at %.3f\n", tg->lobe[0], tg->lobe[1], 1e3 * L * tg->lobe[0],
                              1e3 * L * tg->lobe[1], tg->energy_span[0], tg->energy_span[1],
                              tg->peak_max);
                else
                    fputs("no strain-energy peak: cover 10-20 % of the beam from near the root "
                          "(§3.1.2)\n", out);
                for (int k = 0; k < d->nmethods; k++) {
                    const hda_candidates *c = hda_design_cands(d, t, k);
                    fprintf(out, "  %-9s %d candidate%s", d->cand_method[k]->name, c->n,
                            c->n == 1 ? "" : "s");
                    for (int i = 0; i < c->n && i < 3; i++)
                        hda_print(out, "%s x/L %.3f-%.3f %.2f g %s", i ? ";" : ":", c->c[i].span[0],
                                  c->c[i].span[1], 1e3 * c->c[i].mass_kg, c->c[i].summary);
                    fputs(c->n > 3 ? "; ...\n" : "\n", out);
                }
            }
        }
    } else {
        /* The loss factors over a temperature range, computed once for
         * either report. */
        if (cli->json) {
            /* A refused number is the commit's to report (below). */
            if ((rc = hda_document_design(out, d, seconds)) && !hda_print_refused())
                rc = cli_fail(rc);
        } else {
            hda_design_temps *dt = calloc(1, sizeof *dt);
            if (!dt)
                rc = cli_fail(hda_error(HDA_ENOMEM, "out of memory for the temperature range"));
            else if ((rc = hda_design_temps_of(d, dt)))
                rc = cli_fail(rc);
            else
                print_design_text(out, d, dt, seconds);
            free(dt);
        }
    }
    if (!rc && layout.fp && (rc = hda_design_write_layout(d, layout.fp)) && !hda_print_refused())
        rc = cli_fail(rc);
    if (hda_print_refused())
        rc = 0; /* the commit says which number and drops the documents */
    if (!rc && plot_dir && !hda_print_refused())
        rc = plot_layout(cli, d, &plots);
    if (!rc && !hda_print_refused())
        rc = cli_report_design(&html, cli, argv[first], d);
    /* The files first, the report last: it describes them. */
    if (!rc && layout.fp)
        rc = cli_end_output(rc, &layout);
    rc = cli_plot_end(rc, &plots, &in);
    rc = cli_report_end(rc, &html);
    rc = cli_end_output(rc, &report);
    cli_out_abort(&layout);
    cli_inputs_free(&in);
    if (!rc && kind != 2 && hda_design_failures(d))
        rc = HDA_ERULES;
    hda_design_free(d);
    hda_config_free(cfg);
    return rc;
}

int cmd_design(hda_cli *cli, int argc, char **argv) { return run_design(cli, argc, argv, 0); }
int cmd_verify(hda_cli *cli, int argc, char **argv) { return run_design(cli, argc, argv, 1); }
int cmd_recommend(hda_cli *cli, int argc, char **argv) { return run_design(cli, argc, argv, 2); }

static int rules_opt(hda_cli *cli, int opt, const char *arg, void *data)
{
    if (opt != 'r')
        return -1;
    *(const char **)data = arg;
    return 0;
}

int cmd_rules(hda_cli *cli, int argc, char **argv)
{
    const char *book = "paper-2020";
    static const struct option extra[] = {{"rulebook", required_argument, NULL, 'r'},
                                          {NULL, 0, NULL, 0}};
    int first = cli_parse(cli, argc, argv, RULES_USAGE, extra, "", rules_opt, &book);
    if (first < 0)
        return cli->status;
    if (first != argc) {
        return cli_usage_error("rules", RULES_USAGE, "unexpected argument '%s': rules takes no "
                               "file", argv[first]);
    }
    hda_rulebook *rb;
    int rc = hda_rulebook_load(book, cli->datadir, &rb);
    if (rc)
        return cli_fail(rc);
    /* The rulebook is an input like the data directory's files. */
    cli_inputs in;
    cli_out doc;
    if ((rc = cli_begin_output(cli, rb->file, cli->output, &in, &doc))) {
        hda_rulebook_free(rb);
        return rc;
    }
    FILE *out = doc.fp;
    if (cli->json) {
        fputs("{\"rulebook\": ", out);
        hda_json_string(out, rb->name);
        fputs(", \"rules\": [", out);
    } else {
        fprintf(out, "rulebook %s (%s)\n\n", rb->name, rb->file);
    }
    for (int i = 0; i < rb->n; i++) {
        const hda_rule *r = &rb->rule[i];
        const char *who = provider(&cli->plugins, r->kind);
        if (cli->json) {
            fprintf(out, "%s\n  {\"id\": ", i ? "," : "");
            hda_json_string(out, r->id);
            fputs(", \"section\": ", out);
            hda_json_string(out, r->section);
            fprintf(out, ", \"severity\": \"%s\", \"kind\": ", r->error ? "error" : "warning");
            hda_json_string(out, r->kind);
            fputs(", \"checked_by\": ", out);
            hda_json_string(out, who);
            if (*r->method) {
                fputs(", \"method\": ", out);
                hda_json_string(out, r->method);
            }
            fputs(", \"text\": ", out);
            hda_json_string(out, r->text);
            fputc('}', out);
        } else {
            fprintf(out, "%-19s §%-11s %-7s %-18s checked by %s%s%s\n    %s\n", r->id, r->section,
                    r->error ? "error" : "warning", r->kind, who, *r->method ? ", for " : "",
                    r->method, r->text);
            if (hda_node_present(r->params)) {
                fputs("    params:", out);
                for (int k = 0; k < hda_node_len(r->params); k++) {
                    hda_node v;
                    const char *key = hda_node_key_at(r->params, k, &v);
                    fprintf(out, " %s=", key);
                    if (hda_node_kind_of(v) == HDA_NODE_SEQ) {
                        fputc('[', out);
                        for (int j = 0; j < hda_node_len(v); j++)
                            fprintf(out, "%s%s", j ? "," : "", hda_node_scalar(hda_node_at(v, j)));
                        fputc(']', out);
                    } else {
                        fputs(hda_node_scalar(v) ? hda_node_scalar(v) : "?", out);
                    }
                }
                fputc('\n', out);
            }
        }
    }
    if (cli->json)
        fputs("]}\n", out);
    rc = cli_end_output(0, &doc);
    cli_inputs_free(&in);
    hda_rulebook_free(rb);
    return rc;
}
