/* `hda sweep`: the options and the output (table, CSV, JSON, plots) of the
 * sweep engine of hda/sweep.h, which varies one parameter of one patch (its
 * span, one its method declares) or any config value. */
#include <getopt.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "cli.h"
#include "plot.h"

/* A parameter of the patch's method: numbers, or names. */
#define IS_NUMBER(s) ((s)->kind == HDA_SWEEP_PATCH && !(s)->pp->names)
#define IS_NAMES(s) ((s)->kind == HDA_SWEEP_PATCH && (s)->pp->names)

#define USAGE                                                                                 \
    "Usage: hda sweep --param length|position|set|NAME [--patch N] [-j N]\n"                  \
    "                 [--values LIST | --from A --to B [--points N]] [--modes LIST]\n"        \
    "                 [--anchor centre|start|end] [--scale PATH]\n"                           \
    "                 [--layer LAYER] [--key PATH] [--csv|--json]\n"                          \
    "                 [--plot DIR [--plot-name STEM] [--plot-y SCALE]] [-o FILE]\n"           \
    "                 beam.yaml\n"                                                            \
    "\n"                                                                                      \
    "The loss factors of chosen modes against one parameter of one patch.  For each\n"        \
    "value the config's text is rewritten at that one key, then loaded, meshed and\n"         \
    "analysed afresh (tuned controllers are tuned again).  Per point and mode: the\n"         \
    "half-power loss factor of the receptance force_at -> response_at with every loop\n"      \
    "closed, in the band between the neighbouring modes as `hda analyze` has it; the\n"       \
    "modal strain energy (MSE) loss factor where the layout has no active loop (MSE\n"        \
    "does not see a controller); and the patch's mass.  A value a method cannot\n"            \
    "evaluate (an unstable loop, no half-power peak, a patch where the mode does not\n"       \
    "bend) leaves its cells empty, with a note on stderr.\n"                                  \
    "\n"                                                                                      \
    "Parameters (--param):\n"                                                                 \
    "  length     the span's length: x/L, or a length such as '40 mm'.  The span keeps\n"     \
    "             its centre (--anchor start or end: that end) and is shifted to stay\n"      \
    "             on the beam, so it grows towards the root once it meets the tip\n"          \
    "  position   the span's centre: x/L, or a length from x = 0; the length is kept\n"       \
    "  set        the value at --key PATH (e.g. patches[0].controller.gain), each\n"          \
    "             value written into the config as YAML text; a missing key is added.\n"      \
    "             The only parameter of a beam without patches\n"                             \
    "  NAME       a parameter the patch's method declares (a layer thickness, a core\n"       \
    "             material, ...), with --layer LAYER where it has several; an unknown\n"      \
    "             --param lists those of the loaded methods\n"                                \
    "\n"                                                                                      \
    "Options:\n"                                                                              \
    "  --patch N         the patch to vary, numbered from 1 as `hda analyze` does\n"          \
    "                    (default 1)\n"                                                       \
    "  --values LIST     the values, comma-separated (';'-separated when a value holds\n"     \
    "                    a comma), kept in the order given\n"                                 \
    "  --from A --to B   evenly spaced values from A to B (units allowed) ...\n"              \
    "  --points N        ... N of them, 2 to 200 (default 11; --values too: at most 200)\n"    \
    "  --modes LIST      bending modes, e.g. 1,3 or 1-3 (default 1 to analysis.modes)\n"      \
    "  --anchor END      length: keep the centre (default), the start or the end\n"           \
    "  --scale PATH      length: also scale the number at PATH (in the config) with the\n"    \
    "                    length, e.g. transducers.NAME.capacitance of a transducer\n"         \
    "                    stretched over the span, whose capacitance grows with its area\n"    \
    "  --layer LAYER     NAME: which of the parameter's layers (default: its first)\n"        \
    "  --key PATH        set: the key path, sequence items numbered from 0\n"                 \
    "  --csv             columns: the value (length_xL, position_xL, NAME_UNIT, NAME\n"       \
    "                    or the key path), then eta_hp_modeR and eta_mse_modeR for each\n"    \
    "                    mode, then mass_kg; a value not computed is an empty cell\n"         \
    "  --json            {\"sweep\": {\"param\", \"unit\", \"patch\", \"method\", \"points\":\n" \
    "                    [{\"value\", \"span\", \"modes\": [{\"index\", \"frequency_hz\",\n"  \
    "                    \"half_power\", \"mse\"}], \"mass_kg\"}]}}; a value not computed is\n" \
    "                    absent\n"                                                            \
    "  --plot DIR        also write DIR/sweep-PARAM.svg and .png: the loss factors\n"         \
    "                    against the parameter, one colour per mode, MSE dashed\n"            \
    "  --plot-name STEM  name those files DIR/STEM.svg and DIR/STEM.png\n"                    \
    "  --plot-y SCALE    the loss factor axis: linear, log, or auto (the default: log\n"      \
    "                    when the curves span more than two decades)\n"                       \
    "  -j N, --jobs N    evaluate N points at once (default: one per processor); the\n"      \
    "                    output is the same bytes for every N\n"                             \
    "  -o FILE           write to FILE\n"                                                     \
    "\nWithout --csv or --json the result is a table.  A progress bar goes to stderr\n"         \
    "when stderr is a terminal (not with -q).  The warnings of the points' configs\n"         \
    "show with -v only; the original config's show as usual.\n"

typedef struct sweep_opts {
    const char *param, *patch, *values, *from, *to, *points, *modes, *layer, *key, *anchor;
    const char *scale, *jobs;
    const char *plot_dir, *plot_name, *plot_y;
} sweep_opts;

static int sweep_opt(hda_cli *cli, int opt, const char *arg, void *data)
{
    sweep_opts *o = data;
    switch (opt) {
    case 'P': o->param = arg; return 0;
    case 'N': o->patch = arg; return 0;
    case 'W': o->values = arg; return 0;
    case 'F': o->from = arg; return 0;
    case 'T': o->to = arg; return 0;
    case 'K': o->points = arg; return 0;
    case 'M': o->modes = arg; return 0;
    case 'L': o->layer = arg; return 0;
    case 'Y': o->key = arg; return 0;
    case 'A': o->anchor = arg; return 0;
    case 'S': o->scale = arg; return 0;
    case 'j': o->jobs = arg; return 0;
    case 'D': o->plot_dir = arg; return 0;
    case 'G': o->plot_name = arg; return 0;
    case 'Z': o->plot_y = arg; return 0;
    }
    return -1;
}

/* Prints "hda sweep: message" and the usage hint; returns exit status 2. */
static int usage_error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static int usage_error(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fputs("hda sweep: ", stderr);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputs("\n(see 'hda sweep --help')\n", stderr);
    return HDA_EINPUT;
}

/* A failure of the sweep library: a usage error as such, else located. */
static int sweep_fail(const hda_sweep *s, int rc)
{
    return s->usage_error ? usage_error("%s", hda_errmsg()) : cli_fail(rc);
}

/* After each point, in order: the progress bar. */
static void point_done(void *data, const hda_sweep *s, int i)
{
    char what[64];
    snprintf(what, sizeof what, "sweep: %s", s->param);
    hda_progress(what, i + 1, s->nvalue);
}

/* ---- Output ------------------------------------------------------------------ */

/* The column name of the value in CSV. */
static void value_column(const hda_sweep *s, char *buf, size_t len)
{
    if (s->kind == HDA_SWEEP_SET)
        snprintf(buf, len, "%s", s->key);
    else if (IS_NAMES(s))
        snprintf(buf, len, "%s", s->param);
    else
        snprintf(buf, len, "%s_%s", s->param, IS_NUMBER(s) ? s->pp->unit : "xL");
}

/* Writes a CSV field, quoted when it holds a comma, quote or line break. */
static void csv_field(FILE *out, const char *t)
{
    if (!strpbrk(t, ",\"\n\r")) {
        fputs(t, out);
        return;
    }
    fputc('"', out);
    for (; *t; t++) {
        if (*t == '"')
            fputc('"', out);
        fputc(*t, out);
    }
    fputc('"', out);
}

/* A point's notes on one line, "; "-separated (truncated to len): why
 * its cells are empty. */
static const char *point_note(const hda_sweep_point *pt, char *buf, size_t len)
{
    size_t n = 0;
    for (const char *p = pt->notes ? pt->notes : ""; *p && n + 3 < len; p++) {
        if (*p != '\n')
            buf[n++] = *p;
        else if (p[1]) {
            buf[n++] = ';';
            buf[n++] = ' ';
        }
    }
    buf[n] = '\0';
    return buf;
}

static void write_csv(const hda_sweep *s, FILE *out)
{
    char col[160], note[2048];
    value_column(s, col, sizeof col);
    csv_field(out, col);
    for (int k = 0; k < s->nmode; k++) {
        fprintf(out, ",eta_hp_mode%d,eta_mse_mode%d", s->mode[k], s->mode[k]);
        for (int j = 0; s->ntemp > 1 && j < s->ntemp; j++)
            hda_print_named(out, "temperature", ",eta_hp_mode%d_%gC", s->mode[k],
                            s->temp[j] - 273.15);
        if (s->ntemp > 1)
            fprintf(out, ",eta_hp_worst_mode%d", s->mode[k]);
    }
    fputs(",mass_kg,note\n", out);
    for (int i = 0; i < s->nvalue; i++) {
        const hda_sweep_value *v = &s->value[i];
        if (IS_NAMES(s) || s->kind == HDA_SWEEP_SET)
            csv_field(out, v->text);
        else
            hda_print_named(out, col, "%.10g", v->x);
        const hda_sweep_point *pt = &s->point[i];
        for (int k = 0; k < s->nmode; k++) {
            const hda_sweep_cell *c = &pt->cell[k];
            fputc(',', out);
            if (c->has_hp)
                hda_print_named(out, "eta_hp", "%.6g", c->hp);
            fputc(',', out);
            if (c->has_mse)
                hda_print_named(out, "eta_mse", "%.6g", c->mse);
            for (int j = 0; s->ntemp > 1 && j < s->ntemp; j++) {
                fputc(',', out);
                if (c->has_t && c->ok_t[j])
                    hda_print_named(out, "eta_hp", "%.6g", c->hp_t[j].eta);
            }
            if (s->ntemp > 1) {
                int at;
                fputc(',', out);
                if (c->has_t)
                    hda_print_named(out, "eta_hp_worst", "%.6g",
                                    hda_worst_over_temperature(s->ntemp, c->hp_t, c->ok_t, &at));
            }
        }
        fputc(',', out);
        if (pt->has_mass)
            hda_print_named(out, "mass_kg", "%.6g", pt->mass);
        fputc(',', out);
        if (pt->notes)
            csv_field(out, point_note(pt, note, sizeof note));
        fputc('\n', out);
    }
}

static void write_json(const hda_sweep *s, const hda_config *cfg, FILE *out)
{
    fputs("{\"sweep\": {\"param\": ", out);
    hda_json_string(out, s->param);
    if (s->kind == HDA_SWEEP_SET) {
        fputs(", \"key\": ", out);
        hda_json_string(out, s->key);
    }
    if (s->layer) {
        fputs(", \"layer\": ", out);
        hda_json_string(out, s->layer);
    }
    if (s->scale) {
        fputs(", \"scale\": ", out);
        hda_json_string(out, s->scale);
    }
    fputs(", \"unit\": ", out);
    hda_json_string(out, s->kind == HDA_SWEEP_SET ? "" : s->unit);
    if (s->method) {
        fprintf(out, ", \"patch\": %d, \"method\": ", s->patch + 1);
        hda_json_string(out, s->method);
    }
    fputs(", \"points\": [", out);
    for (int i = 0; i < s->nvalue; i++) {
        const hda_sweep_value *v = &s->value[i];
        const hda_sweep_point *pt = &s->point[i];
        fputs(i ? ",\n  {\"value\": " : "\n  {\"value\": ", out);
        if (IS_NAMES(s) || s->kind == HDA_SWEEP_SET)
            hda_json_string(out, v->text);
        else
            hda_print_named(out, "value", "%.10g", v->x);
        if (s->kind == HDA_SWEEP_LENGTH || s->kind == HDA_SWEEP_POSITION)
            hda_print(out, ", \"span\": [%.10g, %.10g]", v->span[0], v->span[1]);
        fputs(", \"modes\": [", out);
        for (int k = 0; k < s->nmode; k++) {
            const hda_sweep_cell *c = &pt->cell[k];
            fprintf(out, "%s{\"index\": %d", k ? ", " : "", s->mode[k]);
            if (c->has_f)
                hda_print(out, ", \"frequency_hz\": %.9g", c->f);
            if (c->has_hp)
                hda_print(out, ", \"half_power\": %.6g", c->hp);
            if (c->has_mse)
                hda_print(out, ", \"mse\": %.6g", c->mse);
            if (c->has_t) {
                fputs(", ", out);
                hda_json_over_temperature(out, s->temp, c->hp_t, c->ok_t, s->ntemp);
            }
            fputc('}', out);
        }
        fputc(']', out);
        if (pt->has_mass)
            hda_print(out, ", \"mass_kg\": %.6g", pt->mass);
        if (pt->notes) {
            char note[2048];
            fputs(", \"note\": ", out);
            hda_json_string(out, point_note(pt, note, sizeof note));
        }
        fputc('}', out);
    }
    fputs("]}}\n", out);
}

static void write_table(const hda_sweep *s, const hda_config *cfg, FILE *out)
{
    const int span = s->kind == HDA_SWEEP_LENGTH || s->kind == HDA_SWEEP_POSITION;
    int active = 0, missing = 0;
    for (int i = 0; i < s->nvalue; i++)
        active |= s->point[i].active;
    fprintf(out, "%s: ", cfg->name);
    if (s->method)
        fprintf(out, "patch %d (%s), ", s->patch + 1, s->method);
    fprintf(out, "%s", s->kind == HDA_SWEEP_SET ? s->key : s->param);
    if (s->layer)
        fprintf(out, " of the %s layer", s->layer);
    fprintf(out, ", %d point%s\n", s->nvalue, s->nvalue == 1 ? "" : "s");
    char head[64];
    if (IS_NUMBER(s))
        snprintf(head, sizeof head, "%s [%s]", s->param, s->pp->display_unit);
    else if (span)
        snprintf(head, sizeof head, "%s [x/L]", s->param);
    else
        snprintf(head, sizeof head, "%s", s->kind == HDA_SWEEP_SET ? "value" : s->param);
    fprintf(out, "%16s", head);
    if (span)
        fprintf(out, " %13s", "span [x/L]");
    for (int k = 0; k < s->nmode; k++) {
        char h[32];
        snprintf(h, sizeof h, "mode %d hp", s->mode[k]);
        fprintf(out, " %11s", h);
        if (!active) {
            snprintf(h, sizeof h, "mode %d MSE", s->mode[k]);
            fprintf(out, " %11s", h);
        }
        if (s->ntemp > 1) {
            snprintf(h, sizeof h, "mode %d worst", s->mode[k]);
            fprintf(out, " %14s", h);
        }
    }
    fprintf(out, " %9s\n", "mass [g]");
    for (int i = 0; i < s->nvalue; i++) {
        const hda_sweep_value *v = &s->value[i];
        const hda_sweep_point *pt = &s->point[i];
        if (IS_NUMBER(s))
            hda_print_named(out, s->param, "%16.4g", s->pp->display_scale * v->x);
        else if (span)
            hda_print_named(out, s->param, "%16.4f", v->x);
        else
            fprintf(out, "%16.16s", v->text);
        if (span)
            hda_print_named(out, "span", "   %.3f-%.3f", v->span[0], v->span[1]);
        for (int k = 0; k < s->nmode; k++) {
            const hda_sweep_cell *c = &pt->cell[k];
            if (c->has_hp)
                hda_print_named(out, "hp", " %11.4g", c->hp);
            else
                fprintf(out, " %11s", "-");
            if (!active) {
                if (c->has_mse)
                    hda_print_named(out, "MSE", " %11.4g", c->mse);
                else
                    fprintf(out, " %11s", "-");
            }
            if (s->ntemp > 1) {
                int at;
                if (c->has_t) {
                    const double w = hda_worst_over_temperature(s->ntemp, c->hp_t, c->ok_t, &at);
                    hda_print_named(out, "worst", " %7.4g %3g \u00B0C", w, s->temp[at] - 273.15);
                } else {
                    fprintf(out, " %14s", "-");
                }
                missing |= !c->has_t;
            }
            missing |= !c->has_hp || (!active && !c->has_mse);
        }
        if (pt->has_mass)
            hda_print_named(out, "mass", " %9.3f\n", 1e3 * pt->mass);
        else
            fprintf(out, " %9s\n", "-");
    }
    fputs("(hp: half-power loss factor with the loops closed; MSE: modal strain energy", out);
    fputs(active ? "; no MSE column: the layout has active loops, which MSE does not see" : "",
          out);
    fputs(missing ? "; '-': see the notes" : "", out);
    if (s->ntemp > 1)
        hda_print(out, "; worst: the least hp over %g-%g \u00B0C (%d temperatures; --csv and --json "
                  "give each), and where", s->temp[0] - 273.15, s->temp[s->ntemp - 1] - 273.15,
                  s->ntemp);
    fputs(")\n", out);
}

/* The plot's file name without extension: --plot-name, else sweep-PARAM. */
static void plot_stem(const hda_sweep *s, const char *name, char *buf, size_t len)
{
    if (name)
        snprintf(buf, len, "%s", name);
    else
        snprintf(buf, len, "sweep-%s", s->param);
}

/* DIR/STEM.svg and .png, drawn into d: the half-power loss factor (and
 * MSE, dashed) against the parameter, one colour per mode.  Returns an hda
 * status. */
static int write_plot(const hda_sweep *s, const hda_config *cfg, cli_outdir *d, const char *stem,
                      int ylog)
{
    int active = 0;
    for (int i = 0; i < s->nvalue; i++)
        active |= s->point[i].active;
    const int per_mode = active ? 1 : 2;
    if (s->nmode * per_mode > PLOT_MAX_CURVES)
        return hda_error(HDA_EINPUT, "a sweep plot shows at most %d modes%s; %d were asked for",
                         PLOT_MAX_CURVES / per_mode, active ? "" : " (with MSE)", s->nmode);
    int rc = HDA_OK;
    const int n = s->nvalue;
    plot_line *p = calloc(1, sizeof *p);
    double *x = malloc((size_t)n * sizeof *x);
    double *y = malloc((size_t)n * PLOT_MAX_CURVES * sizeof *y);
    const char **cat = calloc((size_t)n, sizeof *cat);
    if (!p || !x || !y || !cat) {
        rc = hda_error(HDA_ENOMEM, "out of memory plotting");
        goto done;
    }
    const int categorical = !s->numeric;
    for (int i = 0; i < n; i++) {
        const double v = s->value[i].x;
        x[i] = categorical ? i + 1 : s->kind == HDA_SWEEP_LENGTH ? 100 * v
                                     : IS_NUMBER(s) ? s->pp->display_scale * v : v;
        cat[i] = s->value[i].text;
    }
    double lo = INFINITY, hi = 0;
    for (int k = 0; k < s->nmode; k++)
        for (int w = 0; w < per_mode; w++) {
            plot_curve *c = &p->curve[p->ncurve];
            double *yc = y + (size_t)p->ncurve * n;
            int any = 0;
            for (int i = 0; i < n; i++) {
                const hda_sweep_cell *m = &s->point[i].cell[k];
                const int has = w == 0 ? m->has_hp : m->has_mse;
                yc[i] = has ? (w == 0 ? m->hp : m->mse) : NAN;
                if (has && yc[i] > 0) {
                    lo = fmin(lo, yc[i]);
                    hi = fmax(hi, yc[i]);
                    any = 1;
                }
            }
            if (w == 1 && !any)
                continue; /* no MSE at all for this mode */
            *c = (plot_curve){.x = x, .y = yc, .n = n, .color = k % PLOT_NCOLOR_CYCLE,
                              .dashed = w == 1, .markers = n <= 40};
            snprintf(c->label, sizeof c->label, "mode %d, %s", s->mode[k],
                     w == 0 ? "half-power" : "MSE");
            p->ncurve++;
        }
    if (!(hi > 0)) {
        rc = hda_error(HDA_ENUMERIC, "no loss factor of the sweep could be computed, so there "
                       "is nothing to plot");
        goto done;
    }
    /* By default a log scale where the curves span more than two decades,
     * so that small loss factors still read; linear otherwise. */
    p->y.log = ylog < 0 ? hi / lo > 100 : ylog;
    snprintf(p->y.label, sizeof p->y.label, "loss factor \u03b7 [\u2013]");
    if (!p->y.log) {
        p->y.lo = 0;
        p->y.hi = 1.1 * hi;
    }
    switch (s->kind) {
    case HDA_SWEEP_LENGTH:
        snprintf(p->x.label, sizeof p->x.label, "patch length [%% of the beam's %.1f mm]",
                 1e3 * s->length);
        break;
    case HDA_SWEEP_POSITION:
        snprintf(p->x.label, sizeof p->x.label, "patch centre [x/L]");
        break;
    case HDA_SWEEP_PATCH:
        snprintf(p->x.label, sizeof p->x.label, "%.80s%s%.20s%s", s->pp->label,
                 IS_NUMBER(s) ? " [" : "", IS_NUMBER(s) ? s->pp->display_unit : "",
                 IS_NUMBER(s) ? "]" : "");
        break;
    default:
        snprintf(p->x.label, sizeof p->x.label, "%.60s%s%.20s%s", s->key, s->unit[0] ? " [" : "",
                 s->unit, s->unit[0] ? "]" : "");
    }
    if (categorical) {
        p->x.ncat = n;
        p->x.cat = cat;
    } else {
        double a = INFINITY, b = -INFINITY;
        for (int i = 0; i < n; i++)
            a = fmin(a, x[i]), b = fmax(b, x[i]);
        if (s->kind == HDA_SWEEP_LENGTH || s->kind == HDA_SWEEP_POSITION) {
            /* From zero when the sweep starts near it: coverage reads from nothing. */
            p->x.lo = a < 0.25 * (b - a) ? 0 : a;
            p->x.hi = b;
        }
    }
    if (s->kind == HDA_SWEEP_SET)
        snprintf(p->title, sizeof p->title, "%.60s: loss factor against %.60s", cfg->name, s->key);
    else
        snprintf(p->title, sizeof p->title, "%.60s: loss factor against the %s%s%s of patch %d (%s)",
                 cfg->name, s->layer ? s->layer : "", s->layer ? " " : "", s->param,
                 s->patch + 1, s->method);
    for (int f = 0; f < 2 && !rc; f++) {
        char name[300];
        snprintf(name, sizeof name, "%s.%s", stem, f == 0 ? "svg" : "png");
        const char *file = cli_outdir_file(d, name);
        rc = cli_outdir_error(d, file ? plot_line_write(p, file, 960, 600) : hda_errstatus());
    }
done:
    plot_cleanup();
    free(p);
    free(x);
    free(y);
    free(cat);
    return rc;
}

/* ---- The command ---------------------------------------------------------------- */

int cmd_sweep(hda_cli *cli, int argc, char **argv)
{
    sweep_opts o = {0};
    static const struct option extra[] = {{"param", required_argument, NULL, 'P'},
                                          {"patch", required_argument, NULL, 'N'},
                                          {"values", required_argument, NULL, 'W'},
                                          {"from", required_argument, NULL, 'F'},
                                          {"to", required_argument, NULL, 'T'},
                                          {"points", required_argument, NULL, 'K'},
                                          {"modes", required_argument, NULL, 'M'},
                                          {"layer", required_argument, NULL, 'L'},
                                          {"key", required_argument, NULL, 'Y'},
                                          {"anchor", required_argument, NULL, 'A'},
                                          {"scale", required_argument, NULL, 'S'},
                                          {"jobs", required_argument, NULL, 'j'},
                                          {"plot", required_argument, NULL, 'D'},
                                          {"plot-name", required_argument, NULL, 'G'},
                                          {"plot-y", required_argument, NULL, 'Z'},
                                          {NULL, 0, NULL, 0}};
    int first = cli_parse(cli, argc, argv, USAGE, extra, "j:", sweep_opt, &o);
    if (first < 0)
        return cli->status;
    if (argc - first != 1)
        return usage_error("expected one config file");

    /* Everything about the options that needs no config, before loading it. */
    hda_sweep_spec spec = {.param = o.param, .layer = o.layer, .key = o.key, .scale = o.scale,
                           .values = o.values, .from = o.from, .to = o.to, .modes = o.modes};
    if (o.anchor) {
        if (!strcmp(o.anchor, "start"))
            spec.anchor = -1;
        else if (!strcmp(o.anchor, "end"))
            spec.anchor = 1;
        else if (strcmp(o.anchor, "centre") && strcmp(o.anchor, "center"))
            return usage_error("--anchor expects centre, start or end, got '%s'", o.anchor);
    }
    if (o.plot_name && (!o.plot_dir || !*o.plot_name || strchr(o.plot_name, '/')))
        return usage_error(o.plot_dir ? "--plot-name takes a file name without '/', got '%s'"
                                      : "--plot-name goes with --plot DIR",
                           o.plot_name);
    int ylog = -1;
    if (o.plot_y) {
        if (!o.plot_dir)
            return usage_error("--plot-y goes with --plot DIR");
        if (!strcmp(o.plot_y, "log"))
            ylog = 1;
        else if (!strcmp(o.plot_y, "linear"))
            ylog = 0;
        else if (strcmp(o.plot_y, "auto"))
            return usage_error("--plot-y expects linear, log or auto, got '%s'", o.plot_y);
    }
    if (o.points) {
        char *end;
        long n = strtol(o.points, &end, 10);
        if (*end || end == o.points || n < 2 || n > HDA_SWEEP_MAX_POINTS)
            return usage_error("--points expects a whole number from 2 to %d, got '%s'",
                               HDA_SWEEP_MAX_POINTS, o.points);
        spec.points = (int)n;
    }
    if (o.patch) {
        char *end;
        long n = strtol(o.patch, &end, 10);
        if (*end || end == o.patch || n < 1 || n > INT_MAX)
            return usage_error("--patch expects a patch number from 1, got '%s'", o.patch);
        spec.patch = (int)n - 1;
    }
    long jobs = 0;
    if (o.jobs && cli_int_option("sweep", "-j/--jobs", o.jobs, 1, HDA_MAX_JOBS, &jobs))
        return HDA_EINPUT;
    hda_sweep s = {0};
    if (hda_sweep_check_spec(&cli->plugins, &spec, &s))
        return sweep_fail(&s, HDA_EINPUT);

    /* The outputs before the long computation, so that an unwritable one
     * fails at once. */
    cli_inputs in;
    cli_out doc;
    cli_outdir plots = {0};
    char stem[256];
    plot_stem(&s, o.plot_name, stem, sizeof stem);
    int rc = cli_begin_output(cli, argv[first], cli->output, &in, &doc);
    if (rc)
        return rc;
    if (o.plot_dir) {
        char svg[300], png[300];
        snprintf(svg, sizeof svg, "%s.svg", stem);
        snprintf(png, sizeof png, "%s.png", stem);
        if ((rc = cli_outdir_open(&plots, o.plot_dir)) ||
            (rc = cli_outdir_refuse(&plots, svg, &in)) ||
            (rc = cli_outdir_refuse(&plots, png, &in))) {
            rc = cli_fail(rc);
            cli_outdir_abort(&plots);
            cli_out_abort(&doc);
            cli_inputs_free(&in);
            return rc;
        }
    }
    /* The original config and its model: its errors and warnings are
     * reported once, located in the file, as `hda analyze` reports them. */
    hda_config *cfg = NULL;
    hda_model *m0 = NULL;
    if ((rc = cli_load_model(cli, argv[first], &cfg, &m0))) {
        cli_outdir_abort(&plots);
        cli_out_abort(&doc);
        cli_inputs_free(&in);
        return rc;
    }
    hda_model_free(m0);
    FILE *out = doc.fp;
    if ((rc = hda_sweep_new(cfg, &cli->plugins, cli->datadir, &spec, &s))) {
        rc = sweep_fail(&s, rc);
    } else {
        char what[64];
        snprintf(what, sizeof what, "sweep: %s", s.param);
        hda_progress(what, 0, s.nvalue);
        int failed = -1;
        /* Notes on stderr (not with -q), among the points' warnings. */
        const hda_sweep_run_opts ro = {(int)jobs, cli->verbose,
                                       cli->quiet ? NULL : "hda sweep: note: ", point_done, NULL};
        if ((rc = hda_sweep_run(&s, &ro, &failed))) {
            cli_progress_clear();
            char label[HDA_SWEEP_VALUE_TEXT + 64] = "";
            if (failed >= 0)
                hda_sweep_value_label(&s, failed, label, sizeof label);
            fprintf(stderr, "hda: %s (the config with %s)\n", hda_errmsg(), label);
            rc = hda_exit_status(rc);
        }
    }
    if (!rc) {
        if (cli->csv)
            write_csv(&s, out);
        else if (cli->json)
            write_json(&s, cfg, out);
        else
            write_table(&s, cfg, out);
    }
    if (!rc && o.plot_dir && !hda_print_refused() &&
        (rc = write_plot(&s, cfg, &plots, stem, ylog)))
        rc = cli_fail(rc);
    rc = cli_end_output(rc, &doc);
    rc = o.plot_dir ? cli_plot_end(rc, &plots, &in) : rc;
    cli_inputs_free(&in);
    hda_sweep_free(&s);
    hda_config_free(cfg);
    return rc;
}
