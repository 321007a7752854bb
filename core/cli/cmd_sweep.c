/* `hda sweep`: the loss factors of chosen modes against one parameter of one
 * patch (its span's length or position, a layer thickness, its core) or any
 * config value.  Each point is the config's own text with one node rewritten,
 * loaded and analysed afresh, so every value passes the checks a config
 * does.  Output as a table, CSV or JSON, and as plots. */
#include <getopt.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "cli.h"
#include "plot.h"

#define USAGE                                                                                 \
    "Usage: hda sweep --param length|position|thickness|core|set [--patch N]\n"               \
    "                 [--values LIST | --from A --to B [--points N]] [--modes LIST]\n"        \
    "                 [--anchor centre|start|end] [--scale PATH]\n"                           \
    "                 [--layer core|constraining] [--key PATH] [--csv|--json]\n"              \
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
    "  thickness  a layer thickness ('0.5 mm'; a plain number is in m) of a cld patch,\n"     \
    "             --layer core (the default) or constraining\n"                               \
    "  core       the core material of a cld patch: library names, e.g. ISD112,C-1002-01\n"   \
    "  set        the value at --key PATH (e.g. patches[0].controller.gain), each\n"          \
    "             value written into the config as YAML text; a missing key is added\n"       \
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
    "  --layer LAYER     thickness: core or constraining\n"                                   \
    "  --key PATH        set: the key path, sequence items numbered from 0\n"                 \
    "  --csv             columns: the value (length_xL, position_xL, thickness_m, core\n"     \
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
    "  -o FILE           write to FILE\n"                                                     \
    "\nWithout --csv or --json the result is a table.  A progress bar goes to stderr\n"         \
    "when stderr is a terminal (not with -q).  The warnings of the points' configs\n"         \
    "show with -v only; the original config's show as usual.\n"

enum { P_LENGTH = 0, P_POSITION, P_THICKNESS, P_CORE, P_SET, P_COUNT };
static const char *const param_names[P_COUNT] = {"length", "position", "thickness", "core",
                                                 "set"};

#define MAX_MODES HDA_MAX_MODES
/* Each point is a whole analysis, about 0.1 s for the shipped examples:
 * 200 of them take half a minute, behind the progress bar. */
#define MAX_POINTS 200
#define VALUE_TEXT 160

typedef struct sweep_opts {
    const char *param, *patch, *values, *from, *to, *points, *modes, *layer, *key, *anchor;
    const char *scale;
    const char *plot_dir, *plot_name, *plot_y;
} sweep_opts;

/* One value of the parameter: the text written into the config and the
 * number on the abscissa (NAN for a name). */
typedef struct sweep_value {
    char text[VALUE_TEXT];
    double x;
    double span[2]; /* length and position: the patch's span, x/L */
} sweep_value;

/* Where the value goes: bytes [start, end) of the source are replaced by
 * prefix, the value's text and suffix. */
typedef struct sweep_edit {
    size_t start, end;
    char prefix[256], suffix[256];
} sweep_edit;

typedef struct mode_cell {
    double f, hp, mse;
    int has_f, has_hp, has_mse;
} mode_cell;

typedef struct sweep_point {
    double mass;
    int has_mass;
    int active; /* the layout has active loops: no MSE */
    mode_cell *cell;
} sweep_point;

typedef struct sweep {
    hda_cli *cli;
    const char *file;
    int param, patch; /* patch 0-based */
    const char *layer, *key;
    int anchor;       /* -1 start, 0 centre, 1 end */
    double span0[2];  /* the patch's span in the config */
    double length;    /* the beam's, m */
    int nvalue;
    sweep_value *value;
    int numeric;      /* every value has a number */
    char unit[64];    /* of the numbers: "x/L", "m", a suffix common to set values, or "" */
    int nmode;
    int mode[MAX_MODES];
    sweep_edit edit;
    const char *scale;  /* --scale PATH: a number scaled with the patch length */
    sweep_edit scale_edit;
    double scale0;      /* its number in the config */
    char scale_unit[64];
    sweep_point *point;
} sweep;

static int sweep_opt(hda_cli *cli, int opt, const char *arg, void *data)
{
    sweep_opts *o = data;
    switch (opt) {
    case 'P': o->param = arg; return 0;
    case 'N': o->patch = arg; return 0;
    case 'V': o->values = arg; return 0;
    case 'F': o->from = arg; return 0;
    case 'T': o->to = arg; return 0;
    case 'K': o->points = arg; return 0;
    case 'M': o->modes = arg; return 0;
    case 'L': o->layer = arg; return 0;
    case 'Y': o->key = arg; return 0;
    case 'A': o->anchor = arg; return 0;
    case 'S': o->scale = arg; return 0;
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

/* ---- Progress and notes -------------------------------------------------- */

/* Reports done of the points to the progress bar (cli_progress_install). */
static void progress(const sweep *s, int done)
{
    char what[64];
    snprintf(what, sizeof what, "sweep: %s", param_names[s->param]);
    hda_progress(what, done, s->nvalue);
}

/* Value i as messages name it: "length 0.1 x/L", "thickness 0.5 mm",
 * "core ISD112", "patches[0].controller.gain 4". */
static void value_label(const sweep *s, int i, char *buf, size_t len)
{
    const sweep_value *v = &s->value[i];
    if (s->param == P_LENGTH || s->param == P_POSITION)
        snprintf(buf, len, "%s %.4g x/L", param_names[s->param], v->x);
    else if (s->param == P_THICKNESS)
        snprintf(buf, len, "%s thickness %.4g mm", s->layer, 1e3 * v->x);
    else
        snprintf(buf, len, "%s %s", s->param == P_SET ? s->key : "core", v->text);
}

/* A note about one point on stderr (not with -q), around the bar. */
static void note(sweep *s, int i, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static void note(sweep *s, int i, const char *fmt, ...)
{
    if (s->cli->quiet)
        return;
    cli_progress_clear();
    char label[VALUE_TEXT + 64];
    value_label(s, i, label, sizeof label);
    fprintf(stderr, "hda sweep: note: %s: ", label);
    va_list ap;
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
}

/* ---- Values ---------------------------------------------------------------- */

/* Trims blanks at both ends of s in place; returns s. */
static char *trim(char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    size_t n = strlen(s);
    while (n && (s[n - 1] == ' ' || s[n - 1] == '\t'))
        s[--n] = '\0';
    return s;
}

/* Reads text as a position or length along the beam: a plain number is
 * x/L, a length is divided by the beam's.  Returns HDA_OK, or HDA_EINPUT
 * with the reason in why. */
static int along_beam(const char *text, double length, double *x, char *why, size_t len)
{
    if (hda_unit_parse(text, HDA_DIM_NONE, x, NULL, 0) == HDA_OK)
        return HDA_OK;
    double v;
    if (hda_unit_parse(text, HDA_DIM_LENGTH, &v, why, len))
        return HDA_EINPUT;
    *x = v / length;
    return HDA_OK;
}

/* The number at the start of text and the unit text after it, for set
 * values; 0 when text does not start with a number. */
static int number_and_suffix(const char *text, double *x, char *suffix, size_t len)
{
    char *end;
    const char *p = text;
    while (*p == ' ')
        p++;
    if (!(*p == '-' || *p == '+' || *p == '.' || (*p >= '0' && *p <= '9')))
        return 0;
    double v = strtod(p, &end);
    if (end == p || !isfinite(v))
        return 0;
    *x = v;
    while (*end == ' ')
        end++;
    snprintf(suffix, len, "%s", end);
    trim(suffix);
    return 1;
}

/* Reads one numeric value of the sweep's parameter from text into *x
 * (x/L, or m for a thickness).  Returns HDA_OK or exit status 2 after a
 * message naming the option. */
static int read_number(const sweep *s, const char *opt, const char *text, double *x)
{
    char why[400];
    if (s->param == P_THICKNESS) {
        if (hda_unit_parse_in(text, HDA_RANGE_THICKNESS, 0, x, why, sizeof why))
            return usage_error("%s: '%s' is not a layer thickness: %s", opt, text, why);
        return HDA_OK;
    }
    const char *what = s->param == P_LENGTH ? "a patch length" : "a patch position";
    if (along_beam(text, s->length, x, why, sizeof why))
        return usage_error("%s: '%s' is not %s (x/L, or a length such as '40 mm'): %s", opt,
                           text, what, why);
    return HDA_OK;
}

/* Sets v's span from its number (a length or a centre), a length's span
 * shifted to stay on the beam.  Returns HDA_OK or exit status 2. */
static int place_span(sweep *s, sweep_value *v)
{
    const double l0 = s->span0[1] - s->span0[0], c0 = 0.5 * (s->span0[0] + s->span0[1]);
    const double mm = 1e3 * s->length;
    if (s->param == P_LENGTH) {
        const double l = v->x;
        if (!(l > 0) || l > 1 + 1e-12)
            return usage_error("patch length %s is %s: it must lie between 0 and the beam's "
                               "%.1f mm (x/L 1)", v->text,
                               l > 0 ? "longer than the beam" : "not positive", mm);
        double a = s->anchor < 0 ? s->span0[0] : s->anchor > 0 ? s->span0[1] - l : c0 - 0.5 * l;
        if (a < 0)
            a = 0;
        if (a + l > 1)
            a = 1 - l;
        v->span[0] = fmax(0, a);
        v->span[1] = fmin(1, a + l);
    } else {
        const double c = v->x;
        if (c - 0.5 * l0 < -1e-12 || c + 0.5 * l0 > 1 + 1e-12)
            return usage_error("patch position %s puts the %.1f mm patch off the beam: its "
                               "centre must lie between x/L %.4g and %.4g", v->text, l0 * mm,
                               0.5 * l0, 1 - 0.5 * l0);
        v->span[0] = fmax(0, c - 0.5 * l0);
        v->span[1] = fmin(1, c + 0.5 * l0);
    }
    return HDA_OK;
}

/* Splits --values into s->value.  Returns HDA_OK or exit status 2. */
static int parse_values(sweep *s, const char *list)
{
    const char sep = strchr(list, ';') ? ';' : ',';
    int n = 1;
    for (const char *p = list; *p; p++)
        n += *p == sep;
    if (n > MAX_POINTS)
        return usage_error("--values: at most %d values, got %d", MAX_POINTS, n);
    s->value = calloc((size_t)n, sizeof *s->value);
    if (!s->value)
        return usage_error("out of memory");
    char *copy = strdup(list);
    if (!copy)
        return usage_error("out of memory");
    int rc = HDA_OK, k = 0;
    char *p = copy;
    for (int i = 0; i < n && !rc; i++) {
        char *end = strchr(p, sep);
        if (end)
            *end = '\0';
        char *t = trim(p);
        if (!*t)
            rc = usage_error("--values: value %d of '%s' is empty", i + 1, list);
        else if (strlen(t) >= VALUE_TEXT)
            rc = usage_error("--values: value %d is longer than %d characters", i + 1,
                             VALUE_TEXT - 1);
        else
            snprintf(s->value[k++].text, VALUE_TEXT, "%s", t);
        p = end ? end + 1 : p + strlen(p);
    }
    free(copy);
    s->nvalue = k;
    return rc;
}

/* Fills s->value from --from, --to and --points.  Returns HDA_OK or exit
 * status 2. */
static int make_range(sweep *s, const sweep_opts *o)
{
    long n = 11;
    if (o->points) {
        char *end;
        n = strtol(o->points, &end, 10);
        if (*end || end == o->points || n < 2 || n > MAX_POINTS)
            return usage_error("--points expects a whole number from 2 to %d, got '%s'",
                               MAX_POINTS, o->points);
    }
    double a, b;
    char sa[64] = "", sb[64] = "";
    if (s->param == P_CORE)
        return usage_error("--param core takes names: give them with --values, e.g. "
                           "--values ISD112,C-1002-01");
    if (s->param == P_SET) {
        if (!number_and_suffix(o->from, &a, sa, sizeof sa) ||
            !number_and_suffix(o->to, &b, sb, sizeof sb))
            return usage_error("--from and --to must be numbers (with the same unit, if any) "
                               "for --param set, got '%s' and '%s'", o->from, o->to);
        if (strcmp(sa, sb))
            return usage_error("--from '%s' and --to '%s' have different units", o->from,
                               o->to);
    } else {
        int rc;
        if ((rc = read_number(s, "--from", o->from, &a)) ||
            (rc = read_number(s, "--to", o->to, &b)))
            return rc;
    }
    s->value = calloc((size_t)n, sizeof *s->value);
    if (!s->value)
        return usage_error("out of memory");
    s->nvalue = (int)n;
    for (long i = 0; i < n; i++) {
        sweep_value *v = &s->value[i];
        v->x = i == n - 1 ? b : a + (b - a) * (double)i / (double)(n - 1);
        if (s->param == P_SET)
            snprintf(v->text, VALUE_TEXT, "%.10g%s%s", v->x, sa[0] ? " " : "", sa);
        else if (s->param == P_THICKNESS)
            snprintf(v->text, VALUE_TEXT, "%.10g mm", 1e3 * v->x);
        else
            snprintf(v->text, VALUE_TEXT, "%.6g", v->x);
    }
    return HDA_OK;
}

/* The numbers of the values (read_number or, for set, a leading number
 * with a unit common to all), spans for length and position, and the
 * abscissa's unit.  Returns HDA_OK or exit status 2. */
static int value_numbers(sweep *s, int from_range)
{
    s->numeric = s->param != P_CORE;
    if (s->param == P_LENGTH || s->param == P_POSITION)
        snprintf(s->unit, sizeof s->unit, "x/L");
    else if (s->param == P_THICKNESS)
        snprintf(s->unit, sizeof s->unit, "m");
    for (int i = 0; i < s->nvalue; i++) {
        sweep_value *v = &s->value[i];
        int rc;
        if (s->param == P_CORE) {
            v->x = NAN;
            continue;
        }
        if (s->param == P_SET) {
            char suffix[64];
            if (!number_and_suffix(v->text, &v->x, suffix, sizeof suffix)) {
                s->numeric = 0;
                v->x = NAN;
            } else if (i == 0) {
                snprintf(s->unit, sizeof s->unit, "%s", suffix);
            } else if (strcmp(suffix, s->unit)) {
                s->numeric = 0;
            }
            continue;
        }
        if (!from_range && (rc = read_number(s, "--values", v->text, &v->x)))
            return rc;
        if ((s->param == P_LENGTH || s->param == P_POSITION) && (rc = place_span(s, v)))
            return rc;
    }
    if (s->param == P_SET && !s->numeric) {
        s->unit[0] = '\0';
        for (int i = 0; i < s->nvalue; i++)
            s->value[i].x = NAN;
    }
    return HDA_OK;
}

/* Reads --modes LIST ("1,3", "1-3") into s->mode.  Returns HDA_OK or exit
 * status 2. */
static int parse_modes(sweep *s, const char *list, int dflt)
{
    s->nmode = 0;
    if (!list) {
        for (int r = 1; r <= dflt && r <= MAX_MODES; r++)
            s->mode[s->nmode++] = r;
        return HDA_OK;
    }
    const char *p = list;
    while (*p) {
        char *end;
        long a = strtol(p, &end, 10), b = a;
        if (end == p)
            goto bad;
        if (*end == '-') {
            const char *q = end + 1;
            b = strtol(q, &end, 10);
            if (end == q)
                goto bad;
        }
        if (a < 1 || b < a || b > MAX_MODES || (*end && *end != ','))
            goto bad;
        for (long r = a; r <= b; r++) {
            for (int k = 0; k < s->nmode; k++)
                if (s->mode[k] == r)
                    return usage_error("--modes: mode %ld is listed twice in '%s'", r, list);
            if (s->nmode == MAX_MODES)
                goto bad;
            s->mode[s->nmode++] = (int)r;
        }
        p = *end ? end + 1 : end;
        if (*end && !*p)
            goto bad;
    }
    if (s->nmode)
        return HDA_OK;
bad:
    return usage_error("--modes expects modes from 1 to %d as a list such as 1,3 or 1-3, got "
                       "'%s'", MAX_MODES, list);
}

/* ---- Where the value goes ----------------------------------------------------- */

/* Sets the edit to replace node n's text.  Returns HDA_OK or exit status 2. */
static int edit_replace(sweep *s, hda_node n, const char *prefix, const char *suffix)
{
    if (hda_node_source_range(n, &s->edit.start, &s->edit.end))
        return cli_fail(HDA_EINPUT);
    snprintf(s->edit.prefix, sizeof s->edit.prefix, "%s", prefix);
    snprintf(s->edit.suffix, sizeof s->edit.suffix, "%s", suffix);
    return HDA_OK;
}

/* The node at a key path such as patches[0].controller.gain, or where its
 * missing tail would be added: *at is the deepest present node along the
 * path and *rest the path after it ("" when the whole path is present).
 * Returns HDA_OK or exit status 2 for a malformed path or a missing item of
 * a sequence. */
static int walk_path(const hda_config *cfg, const char *path, hda_node *at, const char **rest)
{
    hda_node cur = hda_doc_root(cfg->doc);
    const char *p = path;
    while (*p) {
        const char *seg = p;
        hda_node next;
        if (*p == '[') {
            char *end;
            long i = strtol(p + 1, &end, 10);
            if (end == p + 1 || *end != ']' || i < 0 || i > 100000)
                return usage_error("--key '%s': expected an index such as [0] at '%s'", path, p);
            if (hda_node_kind_of(cur) != HDA_NODE_SEQ)
                return usage_error("--key '%s': '%.*s' is not a sequence", path,
                                   (int)(p - path), path);
            next = hda_node_at(cur, (int)i);
            p = end + 1;
            if (!hda_node_present(next))
                return usage_error("--key '%s': %.*s has %d item%s, no [%ld]", path,
                                   (int)(seg - path), path, hda_node_len(cur),
                                   hda_node_len(cur) == 1 ? "" : "s", i);
        } else {
            if (*p == '.')
                p++;
            size_t k = strcspn(p, ".[");
            char key[128];
            if (k == 0 || k >= sizeof key)
                return usage_error("--key '%s': expected a key name at '%s'", path, seg);
            if (hda_node_kind_of(cur) != HDA_NODE_MAP)
                return usage_error("--key '%s': '%.*s' is not a mapping", path,
                                   (int)(seg - path), path);
            /* A key may hold dots itself (P-876.A12): the shortest run of
             * dot-separated parts that names a key wins. */
            for (;;) {
                memcpy(key, p, k);
                key[k] = '\0';
                next = hda_node_get(cur, key);
                if (hda_node_present(next) || p[k] != '.')
                    break;
                size_t more = strcspn(p + k + 1, ".[");
                if (k + 1 + more >= sizeof key)
                    break;
                k += 1 + more;
            }
            if (!hda_node_present(next)) {
                *at = cur;
                *rest = seg[0] == '.' ? seg + 1 : seg;
                return HDA_OK;
            }
            p += k;
        }
        cur = next;
    }
    *at = cur;
    *rest = "";
    return HDA_OK;
}

/* Sets the edit to add the missing keys rest (a.b.c, no indices) under
 * mapping map: "a: {b: {c: VALUE}}" as a new first key of a block mapping,
 * or a new last pair of a flow one.  Returns HDA_OK or exit status 2. */
static int edit_insert(sweep *s, hda_node map, const char *rest, const char *path)
{
    if (strchr(rest, '['))
        return usage_error("--key '%s': cannot add a sequence item ('%s' is missing)", path,
                           rest);
    size_t a, b, len;
    if (hda_node_source_range(map, &a, &b))
        return cli_fail(HDA_EINPUT);
    const char *src = hda_doc_source(map.doc, &len);
    char head[240] = "", tail[64] = "";
    /* rest "a.b.c" -> "a: {b: {c: " ... "}}" */
    const char *p = rest;
    int depth = 0;
    while (*p) {
        size_t k = strcspn(p, ".");
        size_t used = strlen(head);
        if (used + k + 8 >= sizeof head || depth >= 30)
            return usage_error("--key '%s' is too long", path);
        snprintf(head + used, sizeof head - used, "%s%.*s: ", depth ? "{" : "", (int)k, p);
        if (depth)
            strcat(tail, "}");
        depth++;
        p += k + (p[k] == '.');
    }
    if (src[a] == '{') {
        /* A flow mapping: before its closing brace, after a comma if it has pairs. */
        size_t close = b > a ? b - 1 : a;
        while (close > a && src[close] != '}')
            close--;
        s->edit.start = s->edit.end = close;
        snprintf(s->edit.prefix, sizeof s->edit.prefix, "%s%s",
                 hda_node_len(map) ? ", " : "", head);
        snprintf(s->edit.suffix, sizeof s->edit.suffix, "%s", tail);
    } else {
        /* A block mapping: a new line before its first key, at its column. */
        const int col = hda_node_column(map) - 1;
        if (col < 0 || col > 200)
            return usage_error("--key '%s': cannot place the new key", path);
        s->edit.start = s->edit.end = a;
        snprintf(s->edit.prefix, sizeof s->edit.prefix, "%s", head);
        snprintf(s->edit.suffix, sizeof s->edit.suffix, "%s\n%*s", tail, col, "");
    }
    return HDA_OK;
}

/* Chooses the node the parameter rewrites in the original config.  Returns
 * HDA_OK or exit status 2. */
static int choose_edit(sweep *s, const hda_config *cfg)
{
    const hda_patch_cfg *pc = &cfg->patch[s->patch];
    hda_node n;
    switch (s->param) {
    case P_LENGTH:
    case P_POSITION:
        return edit_replace(s, hda_node_get(pc->node, "span"), "", "");
    case P_THICKNESS:
    case P_CORE: {
        const char *layer = s->param == P_CORE ? "core" : s->layer;
        const char *leaf = s->param == P_CORE ? "material" : "thickness";
        n = hda_node_get(hda_node_get(pc->node, layer), leaf);
        if (!hda_node_present(n))
            return usage_error("patch %d (%s) has no %s.%s to vary: --param %s needs a patch "
                               "with a '%s' layer, such as a cld patch", s->patch + 1,
                               pc->method, layer, leaf, param_names[s->param], layer);
        return edit_replace(s, n, "", "");
    }
    case P_SET: {
        const char *rest = "";
        int rc = walk_path(cfg, s->key, &n, &rest);
        if (rc)
            return rc;
        if (!*rest)
            return edit_replace(s, n, "", "");
        if (hda_node_kind_of(n) != HDA_NODE_MAP)
            return usage_error("--key '%s': cannot add '%s' under %s, which is not a mapping",
                               s->key, rest, n.path[0] ? n.path : "the top level");
        return edit_insert(s, n, rest, s->key);
    }
    }
    return HDA_EINPUT;
}

/* Appends src[from, to) to the text being built at *w. */
static void put(char **w, const char *src, size_t from, size_t to)
{
    memcpy(*w, src + from, to - from);
    *w += to - from;
}

/* The config text for value v (caller frees), NULL when out of memory:
 * the source with the parameter's edit and, with --scale, the scaled
 * number, each in its own byte range. */
static char *point_text(const sweep *s, const hda_config *cfg, const sweep_value *v)
{
    char val[2][VALUE_TEXT + 64];
    if (s->param == P_LENGTH || s->param == P_POSITION)
        snprintf(val[0], sizeof val[0], "[%.10g, %.10g]", v->span[0], v->span[1]);
    else
        snprintf(val[0], sizeof val[0], "%s", v->text);
    const sweep_edit *e[2] = {&s->edit, &s->scale_edit};
    int ne = 1;
    if (s->scale) {
        const double l0 = s->span0[1] - s->span0[0], l = v->span[1] - v->span[0];
        snprintf(val[1], sizeof val[1], "%.10g%s%s", s->scale0 * l / l0,
                 s->scale_unit[0] ? " " : "", s->scale_unit);
        ne = 2;
    }
    int order[2] = {0, 1};
    if (ne == 2 && e[1]->start < e[0]->start)
        order[0] = 1, order[1] = 0;
    size_t len;
    const char *src = hda_doc_source(cfg->doc, &len);
    size_t total = len + 1;
    for (int k = 0; k < ne; k++)
        total += strlen(e[k]->prefix) + strlen(val[k]) + strlen(e[k]->suffix);
    char *t = malloc(total);
    if (!t)
        return NULL;
    char *w = t;
    size_t at = 0;
    for (int j = 0; j < ne; j++) {
        const int k = order[j];
        put(&w, src, at, e[k]->start);
        put(&w, e[k]->prefix, 0, strlen(e[k]->prefix));
        put(&w, val[k], 0, strlen(val[k]));
        put(&w, e[k]->suffix, 0, strlen(e[k]->suffix));
        at = e[k]->end;
    }
    put(&w, src, at, len);
    *w = '\0';
    return t;
}

/* With --scale PATH: the number at PATH, which must be in the config and
 * apart from the span, is rewritten in proportion to each point's patch
 * length.  Returns HDA_OK or exit status 2. */
static int choose_scale(sweep *s, const hda_config *cfg)
{
    hda_node n;
    const char *rest = "";
    int rc = walk_path(cfg, s->scale, &n, &rest);
    if (rc)
        return rc;
    const char *text = hda_node_scalar(n);
    if (*rest || !text)
        return usage_error("--scale '%s' must name a number in the config, such as a "
                           "transducer's capacitance under transducers:", s->scale);
    if (!number_and_suffix(text, &s->scale0, s->scale_unit, sizeof s->scale_unit) ||
        !(s->scale0 > 0))
        return usage_error("--scale '%s' holds '%s', not a positive number", s->scale, text);
    sweep_edit *e = &s->scale_edit;
    if (hda_node_source_range(n, &e->start, &e->end))
        return cli_fail(HDA_EINPUT);
    if (e->start < s->edit.end && s->edit.start < e->end)
        return usage_error("--scale '%s' lies inside the patch's span", s->scale);
    return HDA_OK;
}

/* ---- One point -------------------------------------------------------------- */

/* Builds and analyses the model of point i from text.  Failures of a
 * method leave cells empty with a note; returns HDA_OK then.  Input and
 * plugin errors return an exit status after a message naming the value. */
static int eval_point(sweep *s, int i, const char *text)
{
    hda_cli *cli = s->cli;
    sweep_point *pt = &s->point[i];
    hda_config *cfg = NULL;
    hda_model *m = NULL, *bare = NULL;
    hda_modes *bm = NULL;
    double *phi = NULL;
    mode_cell *all = NULL;
    /* The original config's warnings were shown; each point's repeat them
     * with its own numbers, so they show with -v only. */
    const int verbosity = hda_verbosity();
    if (!cli->verbose)
        hda_set_verbosity(-1);
    int rc = hda_config_load_string(text, s->file, cli->datadir, &cfg);
    if (!rc)
        rc = hda_model_from_config(cfg, &cli->plugins, &m);
    if (!rc && s->patch < m->npatch) {
        pt->mass = m->patch[s->patch].mass;
        pt->has_mass = isfinite(pt->mass);
    }
    /* The original config passed its checks, so a check that fails here
     * fails because of the value (a patch where the mode does not bend, an
     * unstable loop): an empty point, not an error. */
    int checked = HDA_OK;
    for (int p = 0; !rc && !checked && p < m->npatch; p++) {
        hda_patch *q = &m->patch[p];
        if (q->method->patch_check)
            checked = q->method->patch_check(q->method_state, q, m);
    }
    hda_set_verbosity(verbosity);
    if (rc == HDA_ENUMERIC || (checked && checked != HDA_ENOMEM)) {
        note(s, i, "%s", hda_errmsg());
        hda_error_clear();
        rc = HDA_OK;
        goto done;
    }
    if (!rc)
        rc = checked;
    if (rc) {
        cli_progress_clear();
        char label[VALUE_TEXT + 64];
        value_label(s, i, label, sizeof label);
        fprintf(stderr, "hda: %s (the config with %s)\n", hda_errmsg(), label);
        rc = hda_exit_status(rc);
        goto done;
    }
    pt->active = m->nloop > 0;
    int top = 0;
    for (int k = 0; k < s->nmode; k++)
        top = s->mode[k] > top ? s->mode[k] : top;
    /* Frequencies of modes 1 to top + 1 bound the half-power bands. */
    all = calloc((size_t)top + 2, sizeof *all);
    phi = malloc((size_t)m->ndof * sizeof *phi);
    if (!all || !phi) {
        rc = cli_fail(hda_error(HDA_ENOMEM, "out of memory"));
        goto done;
    }
    if ((rc = hda_model_bare(cfg, &bare)) || (rc = hda_modes_solve(bare, 100.0, top + 1, &bm))) {
        if (rc == HDA_ENUMERIC) {
            note(s, i, "the bare beam's modes: %s", hda_errmsg());
            hda_error_clear();
            rc = HDA_OK;
        } else {
            rc = cli_fail(rc);
        }
        goto done;
    }
    for (int r = 1; r <= top + 1; r++) {
        mode_cell *c = &all[r];
        const int ib = hda_modes_bending(bm, r);
        if (ib < 0 || hda_mode_at_own_frequency(m, r, bm->freq_hz[ib], &c->f, phi) ||
            !isfinite(c->f)) {
            hda_error_clear();
            continue;
        }
        c->has_f = 1;
        if (r <= top && !pt->active && hda_loss_mse(m, c->f, phi, &c->mse, NULL) == HDA_OK)
            c->has_mse = isfinite(c->mse);
        hda_error_clear();
    }
    for (int k = 0; k < s->nmode; k++) {
        const int r = s->mode[k];
        mode_cell *c = &all[r];
        if (!c->has_f) {
            note(s, i, "mode %d: the mode was not found", r);
            pt->cell[k] = *c;
            continue;
        }
        const double L = cfg->beam.length;
        double band[2];
        hda_mode_band(r > 1 && all[r - 1].has_f ? all[r - 1].f : 0, c->f,
                      all[r + 1].has_f ? all[r + 1].f : 0, band);
        hda_half_power hp;
        if (hda_loss_half_power(m, 1, cfg->analysis.force_at * L, cfg->analysis.response_at * L,
                                band[0], band[1], &hp) == HDA_OK && isfinite(hp.eta)) {
            c->hp = hp.eta;
            c->has_hp = 1;
        } else {
            note(s, i, "mode %d half-power: %s", r, hda_errmsg());
        }
        hda_error_clear();
        pt->cell[k] = *c;
    }
done:
    free(all);
    free(phi);
    hda_modes_free(bm);
    hda_model_free(bare);
    hda_model_free(m);
    hda_config_free(cfg);
    return rc;
}

/* ---- Output ------------------------------------------------------------------ */

/* The column name of the value in CSV. */
static void value_column(const sweep *s, char *buf, size_t len)
{
    if (s->param == P_SET)
        snprintf(buf, len, "%s", s->key);
    else if (s->param == P_CORE)
        snprintf(buf, len, "core");
    else
        snprintf(buf, len, "%s_%s", param_names[s->param],
                 s->param == P_THICKNESS ? "m" : "xL");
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

static void write_csv(const sweep *s, FILE *out)
{
    char col[160];
    value_column(s, col, sizeof col);
    csv_field(out, col);
    for (int k = 0; k < s->nmode; k++)
        fprintf(out, ",eta_hp_mode%d,eta_mse_mode%d", s->mode[k], s->mode[k]);
    fputs(",mass_kg\n", out);
    for (int i = 0; i < s->nvalue; i++) {
        const sweep_value *v = &s->value[i];
        if (s->param == P_CORE || s->param == P_SET)
            csv_field(out, v->text);
        else
            hda_print_named(out, col, "%.10g", v->x);
        const sweep_point *pt = &s->point[i];
        for (int k = 0; k < s->nmode; k++) {
            const mode_cell *c = &pt->cell[k];
            fputc(',', out);
            if (c->has_hp)
                hda_print_named(out, "eta_hp", "%.6g", c->hp);
            fputc(',', out);
            if (c->has_mse)
                hda_print_named(out, "eta_mse", "%.6g", c->mse);
        }
        fputc(',', out);
        if (pt->has_mass)
            hda_print_named(out, "mass_kg", "%.6g", pt->mass);
        fputc('\n', out);
    }
}

static void write_json(const sweep *s, const hda_config *cfg, FILE *out)
{
    fputs("{\"sweep\": {\"param\": ", out);
    cli_json_string(out, param_names[s->param]);
    if (s->param == P_SET) {
        fputs(", \"key\": ", out);
        cli_json_string(out, s->key);
    }
    if (s->param == P_THICKNESS) {
        fputs(", \"layer\": ", out);
        cli_json_string(out, s->layer);
    }
    if (s->scale) {
        fputs(", \"scale\": ", out);
        cli_json_string(out, s->scale);
    }
    fputs(", \"unit\": ", out);
    cli_json_string(out, s->param == P_SET ? "" : s->unit);
    fprintf(out, ", \"patch\": %d, \"method\": ", s->patch + 1);
    cli_json_string(out, cfg->patch[s->patch].method);
    fputs(", \"points\": [", out);
    for (int i = 0; i < s->nvalue; i++) {
        const sweep_value *v = &s->value[i];
        const sweep_point *pt = &s->point[i];
        fputs(i ? ",\n  {\"value\": " : "\n  {\"value\": ", out);
        if (s->param == P_CORE || s->param == P_SET)
            cli_json_string(out, v->text);
        else
            hda_print_named(out, "value", "%.10g", v->x);
        if (s->param == P_LENGTH || s->param == P_POSITION)
            hda_print(out, ", \"span\": [%.10g, %.10g]", v->span[0], v->span[1]);
        fputs(", \"modes\": [", out);
        for (int k = 0; k < s->nmode; k++) {
            const mode_cell *c = &pt->cell[k];
            fprintf(out, "%s{\"index\": %d", k ? ", " : "", s->mode[k]);
            if (c->has_f)
                hda_print(out, ", \"frequency_hz\": %.9g", c->f);
            if (c->has_hp)
                hda_print(out, ", \"half_power\": %.6g", c->hp);
            if (c->has_mse)
                hda_print(out, ", \"mse\": %.6g", c->mse);
            fputc('}', out);
        }
        fputc(']', out);
        if (pt->has_mass)
            hda_print(out, ", \"mass_kg\": %.6g", pt->mass);
        fputc('}', out);
    }
    fputs("]}}\n", out);
}

static void write_table(const sweep *s, const hda_config *cfg, FILE *out)
{
    const int span = s->param == P_LENGTH || s->param == P_POSITION;
    int active = 0, missing = 0;
    for (int i = 0; i < s->nvalue; i++)
        active |= s->point[i].active;
    fprintf(out, "%s: patch %d (%s), %s", cfg->name, s->patch + 1, cfg->patch[s->patch].method,
            s->param == P_SET ? s->key : param_names[s->param]);
    if (s->param == P_THICKNESS)
        fprintf(out, " of the %s layer", s->layer);
    fprintf(out, ", %d point%s\n", s->nvalue, s->nvalue == 1 ? "" : "s");
    char head[64];
    if (s->param == P_THICKNESS)
        snprintf(head, sizeof head, "%s [mm]", param_names[s->param]);
    else if (span)
        snprintf(head, sizeof head, "%s [x/L]", param_names[s->param]);
    else
        snprintf(head, sizeof head, "%s", s->param == P_SET ? "value" : "core");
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
    }
    fprintf(out, " %9s\n", "mass [g]");
    for (int i = 0; i < s->nvalue; i++) {
        const sweep_value *v = &s->value[i];
        const sweep_point *pt = &s->point[i];
        if (s->param == P_THICKNESS)
            hda_print_named(out, "thickness", "%16.4g", 1e3 * v->x);
        else if (span)
            hda_print_named(out, param_names[s->param], "%16.4f", v->x);
        else
            fprintf(out, "%16.16s", v->text);
        if (span)
            hda_print_named(out, "span", "   %.3f-%.3f", v->span[0], v->span[1]);
        for (int k = 0; k < s->nmode; k++) {
            const mode_cell *c = &pt->cell[k];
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
    fputs(")\n", out);
}

/* The plot's file name without extension: --plot-name, else sweep-PARAM. */
static void plot_stem(const sweep *s, const char *name, char *buf, size_t len)
{
    if (name)
        snprintf(buf, len, "%s", name);
    else
        snprintf(buf, len, "sweep-%s", param_names[s->param]);
}

/* DIR/STEM.svg and .png, drawn into d: the half-power loss factor (and
 * MSE, dashed) against the parameter, one colour per mode.  Returns an hda
 * status. */
static int write_plot(const sweep *s, const hda_config *cfg, cli_outdir *d, const char *stem,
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
        x[i] = categorical ? i + 1 : s->param == P_LENGTH ? 100 * v
                                     : s->param == P_THICKNESS ? 1e3 * v : v;
        cat[i] = s->value[i].text;
    }
    double lo = INFINITY, hi = 0;
    for (int k = 0; k < s->nmode; k++)
        for (int w = 0; w < per_mode; w++) {
            plot_curve *c = &p->curve[p->ncurve];
            double *yc = y + (size_t)p->ncurve * n;
            int any = 0;
            for (int i = 0; i < n; i++) {
                const mode_cell *m = &s->point[i].cell[k];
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
    const char *layer = s->param == P_THICKNESS ? s->layer : "";
    switch (s->param) {
    case P_LENGTH:
        snprintf(p->x.label, sizeof p->x.label, "patch length [%% of the beam's %.1f mm]",
                 1e3 * s->length);
        break;
    case P_POSITION:
        snprintf(p->x.label, sizeof p->x.label, "patch centre [x/L]");
        break;
    case P_THICKNESS:
        snprintf(p->x.label, sizeof p->x.label, "%s layer thickness [mm]", layer);
        break;
    case P_CORE:
        snprintf(p->x.label, sizeof p->x.label, "core material");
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
        if (s->param == P_LENGTH || s->param == P_POSITION) {
            /* From zero when the sweep starts near it: coverage reads from nothing. */
            p->x.lo = a < 0.25 * (b - a) ? 0 : a;
            p->x.hi = b;
        }
    }
    const hda_patch_cfg *pc = &cfg->patch[s->patch];
    if (s->param == P_SET)
        snprintf(p->title, sizeof p->title, "%.60s: loss factor against %.60s", cfg->name, s->key);
    else
        snprintf(p->title, sizeof p->title, "%.60s: loss factor against the %s%s of patch %d (%s)",
                 cfg->name, s->param == P_THICKNESS ? layer : "",
                 s->param == P_THICKNESS ? " thickness" : param_names[s->param], s->patch + 1,
                 pc->method);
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
                                          {"values", required_argument, NULL, 'V'},
                                          {"from", required_argument, NULL, 'F'},
                                          {"to", required_argument, NULL, 'T'},
                                          {"points", required_argument, NULL, 'K'},
                                          {"modes", required_argument, NULL, 'M'},
                                          {"layer", required_argument, NULL, 'L'},
                                          {"key", required_argument, NULL, 'Y'},
                                          {"anchor", required_argument, NULL, 'A'},
                                          {"scale", required_argument, NULL, 'S'},
                                          {"plot", required_argument, NULL, 'D'},
                                          {"plot-name", required_argument, NULL, 'G'},
                                          {"plot-y", required_argument, NULL, 'Z'},
                                          {NULL, 0, NULL, 0}};
    int first = cli_parse(cli, argc, argv, USAGE, extra, "", sweep_opt, &o);
    if (first < 0)
        return cli->status;
    if (argc - first != 1)
        return usage_error("expected one config file");
    if (cli->json && cli->csv)
        return usage_error("--csv and --json exclude each other");

    sweep s = {.cli = cli, .file = argv[first], .layer = "core", .key = o.key};
    /* Everything about the options that needs no config, before loading it. */
    if (!o.param)
        return usage_error("--param is required: length, position, thickness, core or set");
    s.param = -1;
    for (int k = 0; k < P_COUNT; k++)
        if (!strcmp(o.param, param_names[k]))
            s.param = k;
    if (s.param < 0)
        return usage_error("unknown --param '%s'; expected length, position, thickness, core or "
                           "set", o.param);
    if (o.layer) {
        if (s.param != P_THICKNESS)
            return usage_error("--layer applies to --param thickness only");
        if (strcmp(o.layer, "core") && strcmp(o.layer, "constraining"))
            return usage_error("--layer expects core or constraining, got '%s'", o.layer);
        s.layer = o.layer;
    }
    if (o.anchor) {
        if (s.param != P_LENGTH)
            return usage_error("--anchor applies to --param length only");
        if (!strcmp(o.anchor, "start"))
            s.anchor = -1;
        else if (!strcmp(o.anchor, "end"))
            s.anchor = 1;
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
    if (o.scale && s.param != P_LENGTH)
        return usage_error("--scale applies to --param length only");
    s.scale = o.scale;
    if ((s.param == P_SET) != (o.key != NULL))
        return usage_error(o.key ? "--key applies to --param set only"
                                 : "--param set needs --key PATH, e.g. "
                                   "--key patches[0].controller.gain");
    if (o.values && (o.from || o.to || o.points))
        return usage_error("give either --values or --from/--to/--points, not both");
    if (!o.values && !(o.from && o.to))
        return usage_error(o.from || o.to || o.points
                               ? "--from and --to go together (with --points N)"
                               : "give the values: --values LIST, or --from A --to B --points N");
    if (o.points) {
        char *end;
        long n = strtol(o.points, &end, 10);
        if (*end || end == o.points || n < 2 || n > MAX_POINTS)
            return usage_error("--points expects a whole number from 2 to %d, got '%s'",
                               MAX_POINTS, o.points);
    }
    if (o.patch) {
        char *end;
        long n = strtol(o.patch, &end, 10);
        if (*end || end == o.patch || n < 1 || n > INT_MAX)
            return usage_error("--patch expects a patch number from 1, got '%s'", o.patch);
        s.patch = (int)n - 1;
    }

    /* The outputs before the long computation, so that an unwritable one
     * fails at once. */
    cli_inputs in;
    cli_out doc;
    cli_outdir plots = {0};
    char stem[256];
    plot_stem(&s, o.plot_name, stem, sizeof stem);
    int rc = cli_begin_output(cli, s.file, cli->output, &in, &doc);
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
    if ((rc = cli_load_model(cli, s.file, &cfg, &m0))) {
        cli_outdir_abort(&plots);
        cli_out_abort(&doc);
        cli_inputs_free(&in);
        return rc;
    }
    hda_model_free(m0);
    /* The points' messages name the config as its own did ("<stdin>" for -). */
    s.file = hda_doc_file(cfg->doc);
    s.length = cfg->beam.length;
    FILE *out = doc.fp;
    if (cfg->npatch == 0)
        rc = usage_error("%s has no patches: a sweep varies one of them", s.file);
    else if (s.patch >= cfg->npatch)
        rc = usage_error("no patch %d: %s has %d patch%s", s.patch + 1, s.file, cfg->npatch,
                         cfg->npatch == 1 ? "" : "es");
    if (!rc) {
        s.span0[0] = cfg->patch[s.patch].span[0];
        s.span0[1] = cfg->patch[s.patch].span[1];
        rc = o.values ? parse_values(&s, o.values) : make_range(&s, &o);
    }
    if (!rc && !(rc = value_numbers(&s, o.values == NULL)) &&
        !(rc = parse_modes(&s, o.modes, cfg->analysis.modes)) && !(rc = choose_edit(&s, cfg)) &&
        s.scale)
        rc = choose_scale(&s, cfg);
    if (!rc) {
        s.point = calloc((size_t)s.nvalue, sizeof *s.point);
        mode_cell *cells = s.point ? calloc((size_t)s.nvalue * s.nmode, sizeof *cells) : NULL;
        if (!cells) {
            free(s.point);
            s.point = NULL;
            rc = cli_fail(hda_error(HDA_ENOMEM, "out of memory"));
        }
        for (int i = 0; !rc && i < s.nvalue; i++)
            s.point[i].cell = cells + (size_t)i * s.nmode;
    }
    for (int i = 0; !rc && i < s.nvalue; i++) {
        progress(&s, i);
        char *text = point_text(&s, cfg, &s.value[i]);
        rc = text ? eval_point(&s, i, text) : cli_fail(hda_error(HDA_ENOMEM, "out of memory"));
        free(text);
    }
    if (!rc)
        progress(&s, s.nvalue);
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
    if (s.point)
        free(s.point[0].cell);
    free(s.point);
    free(s.value);
    hda_config_free(cfg);
    return rc;
}
