/* The sweep engine of sweep.h: values, the rewrite of the config's text at
 * one key path, and each point's analysis through run.h, on a pool. */
#include <math.h>
#include <stddef.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "hda/error.h"
#include "hda/parallel.h"
#include "hda/plugin.h"
#include "hda/sweep.h"
#include "internal.h"

/* A parameter a method declares: numbers (e.g. a thickness) or names (e.g.
 * a core material). */
#define IS_NUMBER_PARAM(s) ((s)->kind == HDA_SWEEP_PATCH && !(s)->pp->names)
#define IS_NAME_PARAM(s) ((s)->kind == HDA_SWEEP_PATCH && (s)->pp->names)

/* Records a failure of the request (an option or a value): HDA_EINPUT. */
static int uerr(hda_sweep *s, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static int uerr(hda_sweep *s, const char *fmt, ...)
{
    char msg[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    s->usage_error = 1;
    return hda_error(HDA_EINPUT, "%s", msg);
}

/* The parameters method m declares, NULL when none (or a table too short
 * to have the slot). */
static const hda_patch_param *params_of(const hda_method *m)
{
    if (!m || m->size < offsetof(hda_method, patch_params) + sizeof m->patch_params)
        return NULL;
    return m->patch_params;
}

const hda_patch_param *hda_sweep_param_find(const struct hda_plugins *plugins, const char *name,
                                            const char *layer, const char **method)
{
    for (int k = 0; plugins && k < plugins->n; k++) {
        const hda_patch_param *table = params_of(plugins->plugin[k].method);
        if (!table)
            continue;
        for (const hda_patch_param *p = table; p->name; p++)
            if (!strcmp(p->name, name) && (!layer || (p->layer && !strcmp(p->layer, layer)))) {
                if (method)
                    *method = plugins->plugin[k].method->name;
                return p;
            }
    }
    return NULL;
}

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
 * (x/L, or SI for a declared parameter).  Returns HDA_OK or HDA_EINPUT
 * with a message naming the option. */
static int read_number(hda_sweep *s, const char *opt, const char *text, double *x)
{
    char why[400];
    if (IS_NUMBER_PARAM(s)) {
        if (hda_unit_parse_in(text, s->pp->range, 0, x, why, sizeof why))
            return uerr(s, "%s: '%s' is not %s: %s", opt, text, s->pp->what, why);
        return HDA_OK;
    }
    const char *what = s->kind == HDA_SWEEP_LENGTH ? "a patch length" : "a patch position";
    if (along_beam(text, s->length, x, why, sizeof why))
        return uerr(s, "%s: '%s' is not %s (x/L, or a length such as '40 mm'): %s", opt,
                           text, what, why);
    return HDA_OK;
}

/* Sets v's span from its number (a length or a centre), a length's span
 * shifted to stay on the beam.  Returns HDA_OK or HDA_EINPUT. */
static int place_span(hda_sweep *s, hda_sweep_value *v)
{
    const double l0 = s->span0[1] - s->span0[0], c0 = 0.5 * (s->span0[0] + s->span0[1]);
    const double mm = 1e3 * s->length;
    if (s->kind == HDA_SWEEP_LENGTH) {
        const double l = v->x;
        if (!(l > 0) || l > 1 + 1e-12)
            return uerr(s, "patch length %s is %s: it must lie between 0 and the beam's "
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
            return uerr(s, "patch position %s puts the %.1f mm patch off the beam: its "
                               "centre must lie between x/L %.4g and %.4g", v->text, l0 * mm,
                               0.5 * l0, 1 - 0.5 * l0);
        v->span[0] = fmax(0, c - 0.5 * l0);
        v->span[1] = fmin(1, c + 0.5 * l0);
    }
    return HDA_OK;
}

/* Splits --values into s->value.  Returns HDA_OK or HDA_EINPUT. */
static int parse_values(hda_sweep *s, const char *list)
{
    const char sep = strchr(list, ';') ? ';' : ',';
    int n = 1;
    for (const char *p = list; *p; p++)
        n += *p == sep;
    if (n > HDA_SWEEP_MAX_POINTS)
        return uerr(s, "--values: at most %d values, got %d", HDA_SWEEP_MAX_POINTS, n);
    s->value = calloc((size_t)n, sizeof *s->value);
    if (!s->value)
        return uerr(s, "out of memory");
    char *copy = strdup(list);
    if (!copy)
        return uerr(s, "out of memory");
    int rc = HDA_OK, k = 0;
    char *p = copy;
    for (int i = 0; i < n && !rc; i++) {
        char *end = strchr(p, sep);
        if (end)
            *end = '\0';
        char *t = trim(p);
        if (!*t)
            rc = uerr(s, "--values: value %d of '%s' is empty", i + 1, list);
        else if (strlen(t) >= HDA_SWEEP_VALUE_TEXT)
            rc = uerr(s, "--values: value %d is longer than %d characters", i + 1,
                             HDA_SWEEP_VALUE_TEXT - 1);
        else
            snprintf(s->value[k++].text, HDA_SWEEP_VALUE_TEXT, "%s", t);
        p = end ? end + 1 : p + strlen(p);
    }
    free(copy);
    s->nvalue = k;
    return rc;
}

/* Fills s->value from --from, --to and --points.  Returns HDA_OK or
 * HDA_EINPUT. */
static int make_range(hda_sweep *s, const hda_sweep_spec *o)
{
    long n = o->points ? o->points : 11;
    if (n < 2 || n > HDA_SWEEP_MAX_POINTS)
        return uerr(s, "--points expects a whole number from 2 to %d, got %ld",
                    HDA_SWEEP_MAX_POINTS, n);
    double a, b;
    char sa[64] = "", sb[64] = "";
    if (IS_NAME_PARAM(s))
        return uerr(s, "--param %s takes names: give them with --values, e.g. --values %s",
                    s->param, s->pp->example ? s->pp->example : "A,B");
    if (s->kind == HDA_SWEEP_SET) {
        if (!number_and_suffix(o->from, &a, sa, sizeof sa) ||
            !number_and_suffix(o->to, &b, sb, sizeof sb))
            return uerr(s, "--from and --to must be numbers (with the same unit, if any) "
                               "for --param set, got '%s' and '%s'", o->from, o->to);
        if (strcmp(sa, sb))
            return uerr(s, "--from '%s' and --to '%s' have different units", o->from,
                               o->to);
    } else {
        int rc;
        if ((rc = read_number(s, "--from", o->from, &a)) ||
            (rc = read_number(s, "--to", o->to, &b)))
            return rc;
    }
    s->value = calloc((size_t)n, sizeof *s->value);
    if (!s->value)
        return uerr(s, "out of memory");
    s->nvalue = (int)n;
    for (long i = 0; i < n; i++) {
        hda_sweep_value *v = &s->value[i];
        v->x = i == n - 1 ? b : a + (b - a) * (double)i / (double)(n - 1);
        if (s->kind == HDA_SWEEP_SET)
            snprintf(v->text, HDA_SWEEP_VALUE_TEXT, "%.10g%s%s", v->x, sa[0] ? " " : "", sa);
        else if (IS_NUMBER_PARAM(s))
            snprintf(v->text, HDA_SWEEP_VALUE_TEXT, "%.10g %s", s->pp->display_scale * v->x,
                     s->pp->display_unit);
        else
            snprintf(v->text, HDA_SWEEP_VALUE_TEXT, "%.6g", v->x);
    }
    return HDA_OK;
}

/* The numbers of the values (read_number or, for set, a leading number
 * with a unit common to all), spans for length and position, and the
 * abscissa's unit.  Returns HDA_OK or HDA_EINPUT. */
static int value_numbers(hda_sweep *s, int from_range)
{
    s->numeric = !IS_NAME_PARAM(s);
    if (s->kind == HDA_SWEEP_LENGTH || s->kind == HDA_SWEEP_POSITION)
        snprintf(s->unit, sizeof s->unit, "x/L");
    else if (IS_NUMBER_PARAM(s))
        snprintf(s->unit, sizeof s->unit, "%s", s->pp->unit);
    for (int i = 0; i < s->nvalue; i++) {
        hda_sweep_value *v = &s->value[i];
        int rc;
        if (IS_NAME_PARAM(s)) {
            v->x = NAN;
            continue;
        }
        if (s->kind == HDA_SWEEP_SET) {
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
        if ((s->kind == HDA_SWEEP_LENGTH || s->kind == HDA_SWEEP_POSITION) && (rc = place_span(s, v)))
            return rc;
    }
    if (s->kind == HDA_SWEEP_SET && !s->numeric) {
        s->unit[0] = '\0';
        for (int i = 0; i < s->nvalue; i++)
            s->value[i].x = NAN;
    }
    return HDA_OK;
}

/* Reads --modes LIST ("1,3", "1-3") into s->mode.  Returns HDA_OK or
 * HDA_EINPUT. */
static int parse_modes(hda_sweep *s, const char *list, int dflt)
{
    s->nmode = 0;
    if (!list) {
        for (int r = 1; r <= dflt && r <= HDA_MAX_MODES; r++)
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
        if (a < 1 || b < a || b > HDA_MAX_MODES || (*end && *end != ','))
            goto bad;
        for (long r = a; r <= b; r++) {
            for (int k = 0; k < s->nmode; k++)
                if (s->mode[k] == r)
                    return uerr(s, "--modes: mode %ld is listed twice in '%s'", r, list);
            if (s->nmode == HDA_MAX_MODES)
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
    return uerr(s, "--modes expects modes from 1 to %d as a list such as 1,3 or 1-3, got "
                       "'%s'", HDA_MAX_MODES, list);
}

/* ---- Where the value goes ----------------------------------------------------- */

/* Sets the edit to replace node n's text.  Returns HDA_OK or HDA_EINPUT. */
static int edit_replace(hda_sweep *s, hda_node n, const char *prefix, const char *suffix)
{
    if (hda_node_source_range(n, &s->edit.start, &s->edit.end))
        return HDA_EINPUT;
    snprintf(s->edit.prefix, sizeof s->edit.prefix, "%s", prefix);
    snprintf(s->edit.suffix, sizeof s->edit.suffix, "%s", suffix);
    return HDA_OK;
}

/* The node at a key path such as patches[0].controller.gain, or where its
 * missing tail would be added: *at is the deepest present node along the
 * path and *rest the path after it ("" when the whole path is present).
 * Returns HDA_OK or HDA_EINPUT for a malformed path or a missing item of
 * a sequence. */
static int walk_path(hda_sweep *s, const hda_config *cfg, const char *path, hda_node *at,
                     const char **rest)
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
                return uerr(s, "--key '%s': expected an index such as [0] at '%s'", path, p);
            if (hda_node_kind_of(cur) != HDA_NODE_SEQ)
                return uerr(s, "--key '%s': '%.*s' is not a sequence", path,
                                   (int)(p - path), path);
            next = hda_node_at(cur, (int)i);
            p = end + 1;
            if (!hda_node_present(next))
                return uerr(s, "--key '%s': %.*s has %d item%s, no [%ld]", path,
                                   (int)(seg - path), path, hda_node_len(cur),
                                   hda_node_len(cur) == 1 ? "" : "s", i);
        } else {
            if (*p == '.')
                p++;
            size_t k = strcspn(p, ".[");
            char key[128];
            if (k == 0 || k >= sizeof key)
                return uerr(s, "--key '%s': expected a key name at '%s'", path, seg);
            if (hda_node_kind_of(cur) != HDA_NODE_MAP)
                return uerr(s, "--key '%s': '%.*s' is not a mapping", path,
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
 * or a new last pair of a flow one.  Returns HDA_OK or HDA_EINPUT. */
static int edit_insert(hda_sweep *s, hda_node map, const char *rest, const char *path)
{
    if (strchr(rest, '['))
        return uerr(s, "--key '%s': cannot add a sequence item ('%s' is missing)", path,
                           rest);
    size_t a, b, len;
    if (hda_node_source_range(map, &a, &b))
        return HDA_EINPUT;
    const char *src = hda_doc_source(map.doc, &len);
    char head[240] = "", tail[64] = "";
    /* rest "a.b.c" -> "a: {b: {c: " ... "}}" */
    const char *p = rest;
    int depth = 0;
    while (*p) {
        size_t k = strcspn(p, ".");
        size_t used = strlen(head);
        if (used + k + 8 >= sizeof head || depth >= 30)
            return uerr(s, "--key '%s' is too long", path);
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
            return uerr(s, "--key '%s': cannot place the new key", path);
        s->edit.start = s->edit.end = a;
        snprintf(s->edit.prefix, sizeof s->edit.prefix, "%s", head);
        snprintf(s->edit.suffix, sizeof s->edit.suffix, "%s\n%*s", tail, col, "");
    }
    return HDA_OK;
}

/* The declaration of s's parameter by the method of the varied patch,
 * NULL when that method declares none of that name and layer. */
static const hda_patch_param *own_param(const hda_sweep *s, const hda_config *cfg)
{
    const hda_patch_param *table =
        params_of(hda_plugins_find(s->plugins, cfg->patch[s->patch].method));
    if (!table)
        return NULL;
    /* Without --layer the method's own first entry of the name, its
     * default; with it, the entry of that layer. */
    for (const hda_patch_param *p = table; p->name; p++)
        if (!strcmp(p->name, s->pp->name) &&
            (!s->layer_given || (p->layer && !strcmp(p->layer, s->layer))))
            return p;
    return NULL;
}

/* Chooses the node the parameter rewrites in the original config.  Returns
 * HDA_OK or HDA_EINPUT. */
static int choose_edit(hda_sweep *s, const hda_config *cfg)
{
    hda_node n;
    const char *rest = "";
    int rc;
    switch (s->kind) {
    case HDA_SWEEP_LENGTH:
    case HDA_SWEEP_POSITION: {
        /* A point patch (at: x/L) has a position but no length. */
        const hda_patch_cfg *pc = &cfg->patch[s->patch];
        const int point = !(pc->span[0] < pc->span[1]);
        if (point && s->kind == HDA_SWEEP_LENGTH)
            return uerr(s, "patch %d (%s) is attached at one point (at:): it has no length to "
                        "vary; --param position moves it", s->patch + 1, pc->method);
        return edit_replace(s, hda_node_get(pc->node, point ? "at" : "span"), "", "");
    }
    case HDA_SWEEP_PATCH: {
        char path[300];
        snprintf(path, sizeof path, "patches[%d].%s", s->patch, s->pp->key);
        if ((rc = walk_path(s, cfg, path, &n, &rest)))
            return rc;
        if (*rest)
            return uerr(s, "patch %d (%s) has no %s to vary", s->patch + 1,
                        cfg->patch[s->patch].method, s->pp->key);
        return edit_replace(s, n, "", "");
    }
    case HDA_SWEEP_SET:
        if ((rc = walk_path(s, cfg, s->key, &n, &rest)))
            return rc;
        if (!*rest)
            return edit_replace(s, n, "", "");
        if (hda_node_kind_of(n) != HDA_NODE_MAP)
            return uerr(s, "--key '%s': cannot add '%s' under %s, which is not a mapping",
                        s->key, rest, n.path[0] ? n.path : "the top level");
        return edit_insert(s, n, rest, s->key);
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
static char *point_text(const hda_sweep *s, const hda_config *cfg, const hda_sweep_value *v)
{
    char val[2][HDA_SWEEP_VALUE_TEXT + 64];
    if ((s->kind == HDA_SWEEP_LENGTH || s->kind == HDA_SWEEP_POSITION) &&
        !(s->span0[0] < s->span0[1])) /* a point patch's at: */
        snprintf(val[0], sizeof val[0], "%.10g", v->span[0]);
    else if (s->kind == HDA_SWEEP_LENGTH || s->kind == HDA_SWEEP_POSITION)
        snprintf(val[0], sizeof val[0], "[%.10g, %.10g]", v->span[0], v->span[1]);
    else
        snprintf(val[0], sizeof val[0], "%s", v->text);
    const hda_sweep_edit *e[2] = {&s->edit, &s->scale_edit};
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
 * length.  Returns HDA_OK or HDA_EINPUT. */
static int choose_scale(hda_sweep *s, const hda_config *cfg)
{
    hda_node n;
    const char *rest = "";
    int rc = walk_path(s, cfg, s->scale, &n, &rest);
    if (rc)
        return rc;
    const char *text = hda_node_scalar(n);
    if (*rest || !text)
        return uerr(s, "--scale '%s' must name a number in the config, such as a "
                           "transducer's capacitance under transducers:", s->scale);
    if (!number_and_suffix(text, &s->scale0, s->scale_unit, sizeof s->scale_unit) ||
        !(s->scale0 > 0))
        return uerr(s, "--scale '%s' holds '%s', not a positive number", s->scale, text);
    hda_sweep_edit *e = &s->scale_edit;
    if (hda_node_source_range(n, &e->start, &e->end))
        return HDA_EINPUT;
    if (e->start < s->edit.end && s->edit.start < e->end)
        return uerr(s, "--scale '%s' lies inside the patch's span", s->scale);
    return HDA_OK;
}


/* ---- The request ------------------------------------------------------------- */

/* "length, position, NAME, ... or set": every parameter a sweep knows. */
static void param_list(const struct hda_plugins *plugins, char *buf, size_t len)
{
    snprintf(buf, len, "length, position");
    for (int k = 0; plugins && k < plugins->n; k++) {
        const hda_patch_param *table = params_of(plugins->plugin[k].method);
        if (!table)
            continue;
        for (const hda_patch_param *p = table; p->name; p++) {
            /* Each name once, listed by the first method declaring it. */
            if (hda_sweep_param_find(plugins, p->name, NULL, NULL) != p)
                continue;
            size_t used = strlen(buf);
            snprintf(buf + used, len - used, ", %s", p->name);
        }
    }
    size_t used = strlen(buf);
    snprintf(buf + used, len - used, " or set");
}

/* "core or constraining": the layers of a declared name, every method's,
 * each once. */
static void layer_list(const struct hda_plugins *plugins, const char *name, char *buf,
                       size_t len)
{
    const char *layers[64];
    int n = 0;
    for (int k = 0; plugins && k < plugins->n; k++) {
        const hda_patch_param *table = params_of(plugins->plugin[k].method);
        for (const hda_patch_param *p = table; p && p->name && n < 64; p++) {
            if (strcmp(p->name, name) || !p->layer)
                continue;
            int seen = 0;
            for (int j = 0; j < n; j++)
                seen |= !strcmp(layers[j], p->layer);
            if (!seen)
                layers[n++] = p->layer;
        }
    }
    buf[0] = '\0';
    for (int j = 0; j < n; j++) {
        size_t used = strlen(buf);
        snprintf(buf + used, len - used, "%s%s", j == 0 ? "" : j == n - 1 ? " or " : ", ",
                 layers[j]);
    }
}

int hda_sweep_check_spec(const struct hda_plugins *plugins, const hda_sweep_spec *o,
                         hda_sweep *s)
{
    char list[512];
    s->plugins = plugins;
    if (!o->param)
        return uerr(s, "--param is required: %s", (param_list(plugins, list, sizeof list), list));
    s->param = o->param;
    if (!strcmp(o->param, "length"))
        s->kind = HDA_SWEEP_LENGTH;
    else if (!strcmp(o->param, "position"))
        s->kind = HDA_SWEEP_POSITION;
    else if (!strcmp(o->param, "set"))
        s->kind = HDA_SWEEP_SET;
    else if ((s->pp = hda_sweep_param_find(plugins, o->param, NULL, &s->method_of_param)))
        s->kind = HDA_SWEEP_PATCH;
    else
        return uerr(s, "unknown --param '%s'; expected %s", o->param,
                    (param_list(plugins, list, sizeof list), list));
    /* A layer: some method declares the name with it; the patch's own
     * method is asked when the config is known. */
    const hda_patch_param *with_layer =
        o->layer && s->kind == HDA_SWEEP_PATCH
            ? hda_sweep_param_find(plugins, o->param, o->layer, &s->method_of_param)
            : NULL;
    if (with_layer)
        s->pp = with_layer;
    if (o->layer && !with_layer) {
        list[0] = '\0';
        if (s->kind == HDA_SWEEP_PATCH)
            layer_list(plugins, o->param, list, sizeof list);
        if (list[0])
            return uerr(s, "--layer expects %s, got '%s'", list, o->layer);
        /* A parameter that takes a layer, for the message. */
        const char *with = NULL;
        for (int k = 0; plugins && k < plugins->n && !with; k++)
            for (const hda_patch_param *p = params_of(plugins->plugin[k].method);
                 p && p->name && !with; p++)
                with = p->layer ? p->name : NULL;
        return uerr(s, "--layer applies to --param %s only", with ? with : "NAME of a layered parameter");
    }
    s->layer = s->kind == HDA_SWEEP_PATCH ? s->pp->layer : NULL;
    s->layer_given = o->layer != NULL;
    if (o->anchor && s->kind != HDA_SWEEP_LENGTH)
        return uerr(s, "--anchor applies to --param length only");
    if (o->anchor < -1 || o->anchor > 1)
        return uerr(s, "anchor %d: expected -1 (start), 0 (centre) or 1 (end)", o->anchor);
    s->anchor = o->anchor;
    if (o->scale && s->kind != HDA_SWEEP_LENGTH)
        return uerr(s, "--scale applies to --param length only");
    s->scale = o->scale;
    if ((s->kind == HDA_SWEEP_SET) != (o->key != NULL))
        return uerr(s, o->key ? "--key applies to --param set only"
                              : "--param set needs --key PATH, e.g. "
                                "--key patches[0].controller.gain");
    s->key = o->key;
    if (o->values && (o->from || o->to || o->points))
        return uerr(s, "give either --values or --from/--to/--points, not both");
    if (!o->values && !(o->from && o->to))
        return uerr(s, o->from || o->to || o->points
                           ? "--from and --to go together (with --points N)"
                           : "give the values: --values LIST, or --from A --to B --points N");
    if (o->points && (o->points < 2 || o->points > HDA_SWEEP_MAX_POINTS))
        return uerr(s, "--points expects a whole number from 2 to %d, got %d",
                    HDA_SWEEP_MAX_POINTS, o->points);
    if (o->patch < 0)
        return uerr(s, "patch %d: patches are numbered from 0 here", o->patch);
    s->patch = o->patch;
    return HDA_OK;
}

int hda_sweep_new(const hda_config *cfg, const struct hda_plugins *plugins, const char *datadir,
                  const hda_sweep_spec *spec, hda_sweep *s)
{
    memset(s, 0, sizeof *s);
    int rc = hda_sweep_check_spec(plugins, spec, s);
    if (rc)
        return rc;
    s->cfg = cfg;
    s->datadir = datadir;
    /* The points' messages name the config as its own did ("<stdin>" for -). */
    s->file = hda_doc_file(cfg->doc);
    s->length = cfg->beam.length;
    /* set varies any key: a beam without patches is a sweep too. */
    if (cfg->npatch == 0 && s->kind != HDA_SWEEP_SET)
        return uerr(s, "%s has no patches: a sweep varies one of them", s->file);
    if (cfg->npatch && s->patch >= cfg->npatch)
        return uerr(s, "no patch %d: %s has %d patch%s", s->patch + 1, s->file, cfg->npatch,
                    cfg->npatch == 1 ? "" : "es");
    if (cfg->npatch) {
        s->method = cfg->patch[s->patch].method;
        s->span0[0] = cfg->patch[s->patch].span[0];
        s->span0[1] = cfg->patch[s->patch].span[1];
    }
    if (s->kind == HDA_SWEEP_PATCH) {
        /* The patch's own method must declare the parameter: its key path,
         * range and units mean nothing to another method. */
        const hda_patch_param *own = own_param(s, cfg);
        if (!own)
            return uerr(s, "patch %d (%s) has no %s to vary: --param %s needs a patch whose "
                        "method declares it, such as a %s patch", s->patch + 1, s->method,
                        s->pp->key, s->param, s->method_of_param);
        s->pp = own;
        s->layer = own->layer;
    }
    rc = spec->values ? parse_values(s, spec->values) : make_range(s, spec);
    if (!rc && !(rc = value_numbers(s, spec->values == NULL)) &&
        !(rc = parse_modes(s, spec->modes, cfg->analysis.modes)) && !(rc = choose_edit(s, cfg)) &&
        s->scale)
        rc = choose_scale(s, cfg);
    if (!rc) {
        s->point = calloc((size_t)s->nvalue, sizeof *s->point);
        hda_sweep_cell *cells =
            s->point ? calloc((size_t)s->nvalue * s->nmode, sizeof *cells) : NULL;
        if (!cells) {
            free(s->point);
            s->point = NULL;
            rc = hda_error(HDA_ENOMEM, "out of memory");
        }
        for (int i = 0; !rc && i < s->nvalue; i++)
            s->point[i].cell = cells + (size_t)i * s->nmode;
    }
    if (!rc)
        s->ntemp = hda_config_temperatures(cfg, s->temp, HDA_MAX_TEMPERATURES);
    if (!rc && s->ntemp > 1) {
        const size_t n = (size_t)s->nvalue * s->nmode * s->ntemp;
        s->temp_hp = calloc(n, sizeof *s->temp_hp);
        s->temp_ok = calloc(n, 1);
        if (!s->temp_hp || !s->temp_ok)
            rc = hda_error(HDA_ENOMEM, "out of memory");
        for (size_t c = 0; !rc && c < (size_t)s->nvalue * s->nmode; c++) {
            s->point[0].cell[c].hp_t = s->temp_hp + c * s->ntemp;
            s->point[0].cell[c].ok_t = s->temp_ok + c * s->ntemp;
        }
    }
    return rc;
}

void hda_sweep_free(hda_sweep *s)
{
    if (!s)
        return;
    for (int i = 0; s->point && i < s->nvalue; i++) {
        free(s->point[i].notes);
        free(s->point[i].error);
    }
    if (s->point)
        free(s->point[0].cell);
    free(s->temp_hp);
    free(s->temp_ok);
    s->temp_hp = NULL;
    s->temp_ok = NULL;
    free(s->point);
    free(s->value);
    s->point = NULL;
    s->value = NULL;
    s->nvalue = 0;
}

char *hda_sweep_point_text(const hda_sweep *s, int i)
{
    return point_text(s, s->cfg, &s->value[i]);
}

void hda_sweep_value_label(const hda_sweep *s, int i, char *buf, size_t len)
{
    const hda_sweep_value *v = &s->value[i];
    if (s->kind == HDA_SWEEP_LENGTH || s->kind == HDA_SWEEP_POSITION)
        snprintf(buf, len, "%s %.4g x/L", s->param, v->x);
    else if (IS_NUMBER_PARAM(s))
        snprintf(buf, len, "%s%s%s %.4g %s", s->layer ? s->layer : "", s->layer ? " " : "",
                 s->param, s->pp->display_scale * v->x, s->pp->display_unit);
    else
        snprintf(buf, len, "%s %s", s->kind == HDA_SWEEP_SET ? s->key : s->param, v->text);
}

/* ---- The points ----------------------------------------------------------------- */

/* One batch of points being evaluated. */
typedef struct sweep_batch {
    hda_sweep *s;
    const hda_sweep_run_opts *ro;
    int first;                /* index of the batch's first point */
    hda_analysis_opts opts;
} sweep_batch;

/* Appends a note to point i and, with a prefix, prints it among the
 * warnings, so that it stands where one thread would have printed it.  A
 * note lost to memory is dropped. */
static void note(const sweep_batch *b, int i, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void note(const sweep_batch *b, int i, const char *fmt, ...)
{
    hda_sweep_point *pt = &b->s->point[i];
    char line[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    size_t old = pt->notes ? strlen(pt->notes) : 0, add = strlen(line);
    char *t = realloc(pt->notes, old + add + 2);
    if (t) {
        memcpy(t + old, line, add);
        t[old + add] = '\n';
        t[old + add + 1] = '\0';
        pt->notes = t;
    }
    if (b->ro->note_prefix) {
        char label[HDA_SWEEP_VALUE_TEXT + 64], full[1400];
        hda_sweep_value_label(b->s, i, label, sizeof label);
        snprintf(full, sizeof full, "%s%s: %s", b->ro->note_prefix, label, line);
        hda_warn_line(full);
    }
}

/* Records point i's fatal status and message; returns the status. */
static int point_fail(hda_sweep_point *pt, int rc)
{
    pt->status = rc;
    free(pt->error);
    pt->error = strdup(hda_errmsg());
    return rc;
}

/* Point i's config and model, the patch's mass and the checks, with the
 * config's warnings dropped unless verbose: the original config's were
 * shown, each point's repeat them with its own numbers.  The original
 * passed its checks, so a check that fails here fails because of the value
 * (a patch where the mode does not bend, an unstable loop): an empty point
 * with a note (*a NULL), not an error. */
static int point_build(const sweep_batch *b, int i, hda_config **cfg, hda_analysis **a)
{
    hda_sweep *s = b->s;
    hda_sweep_point *pt = &s->point[i];
    hda_warn_buf *sink = hda_warn_capturing(), quiet = {0};
    if (!b->ro->verbose)
        hda_warn_capture(&quiet);
    char *text = hda_sweep_point_text(s, i);
    int rc = text ? hda_config_load_string(text, s->file, s->datadir, cfg)
                  : hda_error(HDA_ENOMEM, "out of memory");
    free(text);
    if (!rc)
        rc = hda_analysis_new(*cfg, s->plugins, &b->opts, a);
    hda_model *m = rc ? NULL : hda_analysis_model(*a);
    if (m && s->patch < m->npatch) {
        pt->mass = m->patch[s->patch].mass;
        pt->has_mass = isfinite(pt->mass);
    }
    const int checked = rc ? HDA_OK : hda_analysis_check(*a);
    hda_warn_capture(sink);
    free(quiet.text);
    /* A length or position sweep changes the span alone, whose other
     * inputs the original config passed: a refusal of the config or model
     * (this span overlaps another patch on its face, say) is one of the
     * value, an empty point as documented, not a failed sweep. */
    const int span_only = s->kind == HDA_SWEEP_LENGTH || s->kind == HDA_SWEEP_POSITION;
    if (rc == HDA_ENUMERIC || (rc == HDA_EINPUT && span_only) ||
        (checked && checked != HDA_ENOMEM)) {
        char why[HDA_NOTE_LEN * 4];
        snprintf(why, sizeof why, "%s", hda_errmsg());
        hda_error_clear();
        note(b, i, "%s", why);
        hda_analysis_free(*a);
        *a = NULL;
        return HDA_OK;
    }
    if (!rc)
        rc = checked;
    return rc ? point_fail(pt, rc) : HDA_OK;
}

/* One point, a task of the pool: built, analysed, into its cells. */
static int point_eval(void *data, int k)
{
    const sweep_batch *b = data;
    hda_sweep *s = b->s;
    const int i = b->first + k;
    hda_sweep_point *pt = &s->point[i];
    hda_config *cfg = NULL;
    hda_analysis *a = NULL;
    int rc = point_build(b, i, &cfg, &a);
    if (!rc && a && (rc = hda_analysis_run(a)))
        point_fail(pt, rc);
    const hda_analysis_result *res = rc ? NULL : hda_analysis_result_of(a);
    if (res)
        pt->active = res->active;
    for (int j = 0; res && j < s->nmode; j++) {
        const int r = s->mode[j];
        const hda_mode_result *mr = &res->mode[r - 1];
        hda_sweep_cell *c = &pt->cell[j];
        if (!mr->found) {
            note(b, i, "mode %d: %s", r, mr->note);
            continue;
        }
        c->f = mr->f;
        c->has_f = 1;
        /* MSE does not see a controller: none for an active layout. */
        c->has_mse = mr->has_mse && !res->active;
        c->mse = c->has_mse ? mr->mse : 0;
        if (mr->has_hp) {
            c->hp = mr->hp.eta;
            c->has_hp = 1;
        } else {
            note(b, i, "mode %d half-power: %s", r, mr->hp_note);
        }
        const double *t;
        const hda_half_power *hp;
        const unsigned char *ok;
        const int nt = hda_analysis_over_temperature(a, r, &t, &hp, &ok);
        if (s->ntemp > 1 && nt == s->ntemp) {
            memcpy(c->hp_t, hp, (size_t)nt * sizeof *hp);
            memcpy(c->ok_t, ok, (size_t)nt);
            c->has_t = 1;
        } else if (s->ntemp > 1 && mr->has_hp) {
            note(b, i, "mode %d: not analysed over the temperature range", r);
        }
    }
    hda_analysis_free(a);
    hda_config_free(cfg);
    return rc;
}

/* Whether every method of cfg's patches allows concurrent evaluation. */
static int concurrent(const hda_sweep *s)
{
    for (int p = 0; p < s->cfg->npatch; p++) {
        const hda_method *m = hda_plugins_find(s->plugins, s->cfg->patch[p].method);
        if (!m || !(m->flags & HDA_METHOD_CONCURRENT))
            return 0;
    }
    return 1;
}

int hda_sweep_run(hda_sweep *s, const hda_sweep_run_opts *ro, int *failed)
{
    *failed = -1;
    const int jobs = concurrent(s) ? hda_parallel_jobs(ro->jobs) : 1;
    /* Batches, for the progress between them; with one job, each point.
     * Each batch ends with threads idle for up to a point's time: 16
     * points a thread keep that to a few per cent. */
    const int per = jobs == 1 ? 1 : 16 * jobs;
    unsigned char select[HDA_MAX_MODES] = {0};
    int top = 0;
    for (int k = 0; k < s->nmode; k++) {
        select[s->mode[k] - 1] = 1;
        top = s->mode[k] > top ? s->mode[k] : top;
    }
    sweep_batch b = {.s = s, .ro = ro};
    b.opts = hda_analysis_defaults();
    b.opts.modes = top;
    b.opts.check = 0; /* after the mass is read: see point_build */
    b.opts.what = HDA_ANALYSIS_HALF_POWER;
    b.opts.select = select;
    b.opts.keep_going = 1;
    b.opts.progress = NULL;
    int rc = HDA_OK;
    hda_blas_serial_begin();
    for (b.first = 0; !rc && b.first < s->nvalue; b.first += per) {
        const int n = s->nvalue - b.first < per ? s->nvalue - b.first : per;
        /* Points below the first that failed are done; its message is
         * hda_errmsg() now. */
        rc = hda_parallel_for(n, jobs, point_eval, &b);
        for (int k = 0; k < n; k++) {
            if (s->point[b.first + k].status) {
                *failed = b.first + k;
                break;
            }
            if (ro->done)
                ro->done(ro->data, s, b.first + k);
        }
        if (rc && *failed < 0)
            *failed = b.first; /* not a point's own failure: the pool's */
    }
    hda_blas_serial_end();
    return rc;
}
