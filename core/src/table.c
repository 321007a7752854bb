/* CSV tables with a unit in each header cell, read into SI columns by the unit
 * parser so that a table means what a config would (see hda/table.h). */
#include <ctype.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include "hda/error.h"
#include "hda/table.h"
#include "internal.h"

/* One column: its header cell, and its SI values once asked for. */
typedef struct table_column {
    char *name; /* as written, blanks trimmed */
    char *unit; /* inside the brackets, trimmed; "" for a plain number */
    int name_col, unit_col; /* 1-based byte columns in the header line */
    double *si;             /* rows values, from hda_table_column() */
} table_column;

struct hda_table {
    char *file;
    int header_line;
    int ncols, nrows, cap;
    table_column *col;
    double *cell;   /* nrows * ncols numbers as written, row by row */
    int *cell_col;  /* the 1-based byte column of each cell */
    int *row_line;  /* the 1-based line of each row */
};

/* "dB re 1 " in front of a unit: the cells are 20 log10(|x| / 1 unit). */
#define DB_PREFIX "dB re 1 "

/* An example header, for the messages that say what a table should hold. */
#define HEADER_EXAMPLE "'frequency [Hz], magnitude [m/N], phase [deg]'"

/* Records "file:line:column: message" and returns HDA_EINPUT. */
static int located(const char *file, int line, int col, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static int located(const char *file, int line, int col, const char *fmt, ...)
{
    char msg[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return hda_error(HDA_EINPUT, "%s:%d:%d: %s", file, line, col, msg);
}

/* "a" or "an" before a dimension name. */
static const char *article(const char *word)
{
    return strchr("aeiou", word[0]) ? "an" : "a";
}

/* The bounds [*b, *e) of s[b, e) without blanks at either end. */
static void trim(const char *s, size_t *b, size_t *e)
{
    while (*b < *e && (s[*b] == ' ' || s[*b] == '\t'))
        (*b)++;
    while (*e > *b && (s[*e - 1] == ' ' || s[*e - 1] == '\t'))
        (*e)--;
}

/* A new NUL-terminated copy of s[b, e); NULL when out of memory. */
static char *copy_span(const char *s, size_t b, size_t e)
{
    char *c = malloc(e - b + 1);
    if (c) {
        memcpy(c, s + b, e - b);
        c[e - b] = '\0';
    }
    return c;
}

/* Whether text (a cell, trimmed) spells infinity or not-a-number, which
 * the unit parser calls "not a number" but a reader should hear named. */
static int spells_nonfinite(const char *text)
{
    if (*text == '+' || *text == '-')
        text++;
    return !strncasecmp(text, "inf", 3) || !strncasecmp(text, "nan", 3);
}

/* Parses the header line s[0, len) (line lineno) into t's columns. */
static int parse_header(hda_table *t, const char *s, size_t len, int lineno)
{
    const char *f = t->file;
    int n = 1;
    for (size_t i = 0; i < len; i++)
        n += s[i] == ',';
    t->col = calloc((size_t)n, sizeof *t->col);
    if (!t->col)
        return hda_error(HDA_ENOMEM, "%s: out of memory", f);
    t->header_line = lineno;
    size_t start = 0;
    for (int c = 0; c < n; c++) {
        size_t end = start;
        while (end < len && s[end] != ',')
            end++;
        size_t b = start, e = end;
        trim(s, &b, &e);
        const int at = (int)b + 1;
        char *cell = copy_span(s, b, e);
        if (!cell)
            return hda_error(HDA_ENOMEM, "%s: out of memory", f);
        double v;
        if (*cell && (!hda_unit_parse(cell, HDA_DIM_NONE, &v, NULL, 0) || spells_nonfinite(cell))) {
            int rc = located(f, lineno, at, "the first line holds numbers, expected a header "
                             "naming each column with its unit, e.g. %s", HEADER_EXAMPLE);
            free(cell);
            return rc;
        }
        free(cell);
        size_t open = b;
        while (open < e && s[open] != '[' && s[open] != '(')
            open++;
        size_t nb = b, ne = open;
        trim(s, &nb, &ne);
        if (nb == ne) {
            return located(f, lineno, at, "header column %d has no name, expected a name and "
                           "its unit, e.g. %s", c + 1, HEADER_EXAMPLE);
        }
        size_t ub = open, ue = open;
        if (open < e) {
            const char close = s[open] == '[' ? ']' : ')';
            if (s[e - 1] != close)
                return located(f, lineno, (int)open + 1, "the unit of column '%.*s' has no "
                               "closing '%c' at the end of its header cell", (int)(ne - nb),
                               s + nb, close);
            ub = open + 1;
            ue = e - 1;
            trim(s, &ub, &ue);
            if (memchr(s + ub, '[', ue - ub) || memchr(s + ub, ']', ue - ub) ||
                memchr(s + ub, '(', ue - ub) || memchr(s + ub, ')', ue - ub))
                return located(f, lineno, (int)ub + 1, "the unit of column '%.*s' holds a "
                               "bracket, expected one unit such as [Hz]", (int)(ne - nb),
                               s + nb);
            /* "[-]" and "[1]" are the usual spellings of "no unit". */
            if (ue - ub == 1 && (s[ub] == '-' || s[ub] == '1'))
                ub = ue;
        }
        table_column *col = &t->col[c];
        col->name = copy_span(s, nb, ne);
        col->unit = copy_span(s, ub, ue);
        col->name_col = (int)nb + 1;
        col->unit_col = (int)ub + 1;
        t->ncols = c + 1;
        if (!col->name || !col->unit)
            return hda_error(HDA_ENOMEM, "%s: out of memory", f);
        for (int k = 0; k < c; k++)
            if (!strcasecmp(t->col[k].name, col->name))
                return located(f, lineno, col->name_col, "column '%s' appears twice in the "
                               "header (also column %d); column names are case-insensitive",
                               col->name, k + 1);
        start = end + 1;
    }
    return HDA_OK;
}

/* Makes room for one more row. */
static int grow_rows(hda_table *t)
{
    if (t->nrows < t->cap)
        return HDA_OK;
    const int cap = t->cap ? 2 * t->cap : 64;
    const size_t cells = (size_t)cap * (size_t)t->ncols;
    double *cell = realloc(t->cell, cells * sizeof *cell);
    if (cell)
        t->cell = cell;
    int *cell_col = realloc(t->cell_col, cells * sizeof *cell_col);
    if (cell_col)
        t->cell_col = cell_col;
    int *row_line = realloc(t->row_line, (size_t)cap * sizeof *row_line);
    if (row_line)
        t->row_line = row_line;
    if (!cell || !cell_col || !row_line)
        return hda_error(HDA_ENOMEM, "%s: out of memory", t->file);
    t->cap = cap;
    return HDA_OK;
}

/* Parses data line s[0, len) (line lineno) as one more row of t. */
static int parse_row(hda_table *t, const char *s, size_t len, int lineno)
{
    const char *f = t->file;
    int rc = grow_rows(t);
    if (rc)
        return rc;
    const int r = t->nrows;
    size_t start = 0;
    for (int c = 0;; c++) {
        size_t end = start;
        while (end < len && s[end] != ',')
            end++;
        if (c == t->ncols)
            return located(f, lineno, (int)start + 1, "this row has more cells than the "
                           "header's %d columns", t->ncols);
        size_t b = start, e = end;
        trim(s, &b, &e);
        const int at = (int)b + 1;
        const char *name = t->col[c].name;
        if (b == e)
            return located(f, lineno, at, "column '%s': empty cell, expected a number", name);
        char text[128];
        if (e - b >= sizeof text)
            return located(f, lineno, at, "column '%s': cell '%.20s...' is too long for a "
                           "number", name, s + b);
        memcpy(text, s + b, e - b);
        text[e - b] = '\0';
        double v;
        char why[256];
        if (spells_nonfinite(text))
            return located(f, lineno, at, "column '%s': non-finite value '%s', expected a "
                           "finite number", name, text);
        if (hda_unit_parse(text, HDA_DIM_NONE, &v, why, sizeof why)) {
            if (strstr(why, "out of range"))
                return located(f, lineno, at, "column '%s': non-finite value '%s' (beyond "
                               "the range of a double), expected a finite number", name, text);
            return located(f, lineno, at, "column '%s': '%s' is not a number (a cell holds "
                           "a plain number; the unit belongs in the header)", name, text);
        }
        t->cell[(size_t)r * (size_t)t->ncols + (size_t)c] = v;
        t->cell_col[(size_t)r * (size_t)t->ncols + (size_t)c] = at;
        if (end >= len) {
            if (c + 1 < t->ncols)
                return located(f, lineno, (int)len + 1, "this row has %d cells, the header "
                               "%d columns: column '%s' is missing", c + 1, t->ncols,
                               t->col[c + 1].name);
            break;
        }
        start = end + 1;
    }
    t->row_line[r] = lineno;
    t->nrows++;
    return HDA_OK;
}

/* Parses the whole text (len bytes) into t. */
static int parse_text(hda_table *t, const char *text, size_t len)
{
    const char *f = t->file;
    size_t pos = 0;
    /* A byte order mark, which spreadsheet programs write in front. */
    if (len >= 3 && !memcmp(text, "\xEF\xBB\xBF", 3))
        pos = 3;
    int lineno = 0;
    while (pos < len) {
        lineno++;
        const char *nl = memchr(text + pos, '\n', len - pos);
        size_t end = nl ? (size_t)(nl - text) : len;
        const char *s = text + pos;
        size_t n = end - pos;
        if (n && s[n - 1] == '\r')
            n--;
        pos = end + 1;
        const char *nul = memchr(s, '\0', n);
        if (nul)
            return located(f, lineno, (int)(nul - s) + 1, "the line holds a NUL byte; a "
                           "table is text");
        size_t b = 0, e = n;
        trim(s, &b, &e);
        if (b == e || s[b] == '#')
            continue;
        int rc = t->col ? parse_row(t, s, n, lineno) : parse_header(t, s, n, lineno);
        if (rc)
            return rc;
    }
    if (!t->col)
        return located(f, 1, 1, "the table is empty, expected a header line naming each "
                       "column with its unit, e.g. %s, then rows of numbers", HEADER_EXAMPLE);
    if (!t->nrows)
        return located(f, t->header_line, 1, "the table has a header but no rows of numbers");
    return HDA_OK;
}

/* Builds a table named name from text (len bytes). */
static int load_text(const char *text, size_t len, const char *name, hda_table **out)
{
    hda_table *t = calloc(1, sizeof *t);
    if (!t || !(t->file = strdup(name))) {
        free(t);
        return hda_error(HDA_ENOMEM, "%s: out of memory", name);
    }
    int rc = parse_text(t, text, len);
    if (rc) {
        hda_table_free(t);
        return rc;
    }
    *out = t;
    return HDA_OK;
}

int hda_table_load(const char *file, hda_table **out)
{
    char *text = NULL;
    size_t len = 0;
    int rc = hda_read_input(file, "CSV table", &text, &len);
    if (rc)
        return rc;
    rc = load_text(text, len, !strcmp(file, "-") ? "<stdin>" : file, out);
    free(text);
    return rc;
}

int hda_table_load_string(const char *text, const char *name, hda_table **out)
{
    return load_text(text ? text : "", text ? strlen(text) : 0, name ? name : "<string>", out);
}

int hda_table_rows(const hda_table *t) { return t ? t->nrows : 0; }
int hda_table_columns(const hda_table *t) { return t ? t->ncols : 0; }
const char *hda_table_file(const hda_table *t) { return t ? t->file : ""; }

const char *hda_table_column_name(const hda_table *t, int i)
{
    return t && i >= 0 && i < t->ncols ? t->col[i].name : "";
}

const char *hda_table_column_unit(const hda_table *t, int i)
{
    return t && i >= 0 && i < t->ncols ? t->col[i].unit : "";
}

/* The index of column name (case-insensitive), -1 when absent. */
static int column_index(const hda_table *t, const char *name)
{
    for (int c = 0; t && name && c < t->ncols; c++)
        if (!strcasecmp(t->col[c].name, name))
            return c;
    return -1;
}

/* Checks that the unit text u converts into dim, with the parser's reason
 * located at the header cell of column c. */
static int check_unit(const hda_table *t, int c, const char *u, hda_dim dim)
{
    const table_column *col = &t->col[c];
    char text[96], why[400];
    double v;
    snprintf(text, sizeof text, "1 %s", u);
    if (hda_unit_parse(text, dim, &v, why, sizeof why))
        return located(t->file, t->header_line, col->unit_col, "column '%s': %s", col->name,
                       why);
    return HDA_OK;
}

int hda_table_column(const hda_table *t, const char *name, hda_dim dim, unsigned flags,
                     const double **values)
{
    *values = NULL;
    if (!t)
        return hda_error(HDA_EINPUT, "no table");
    if ((unsigned)dim >= HDA_DIM_COUNT_)
        return hda_error(HDA_EINPUT, "%s: invalid dimension %d", t->file, (int)dim);
    const int c = column_index(t, name);
    const char *what = hda_dim_name(dim);
    if (c < 0) {
        if (flags & HDA_OPTIONAL)
            return HDA_OK;
        char have[512];
        size_t used = 0;
        have[0] = '\0';
        for (int k = 0; k < t->ncols && used < sizeof have; k++) {
            int w = snprintf(have + used, sizeof have - used, "%s'%s'", k ? ", " : "",
                             t->col[k].name);
            if (w < 0)
                break;
            used += (size_t)w;
        }
        if (dim == HDA_DIM_NONE)
            return located(t->file, t->header_line, 1, "the header has no column '%s' (a "
                           "plain number); its columns are %s", name, have);
        return located(t->file, t->header_line, 1, "the header has no column '%s' (%s %s, "
                       "e.g. '%s [%s]'); its columns are %s", name, article(what), what, name,
                       hda_dim_unit(dim), have);
    }
    table_column *col = &t->col[c];
    const char *unit = col->unit;
    const int db = !strncmp(unit, DB_PREFIX, sizeof DB_PREFIX - 1);
    if (db)
        unit += sizeof DB_PREFIX - 1;
    if (!db && !strncmp(unit, "dB", 2) && (!unit[2] || unit[2] == ' '))
        return located(t->file, t->header_line, col->unit_col, "column '%s': a level in dB "
                       "needs its reference, e.g. '%s [" DB_PREFIX "%s]'", col->name, col->name,
                       dim != HDA_DIM_NONE ? hda_dim_unit(dim) : "m/N");
    if (dim != HDA_DIM_NONE && !*unit)
        return located(t->file, t->header_line, col->name_col, "column '%s' has no unit, "
                       "expected %s %s with its unit in the header, e.g. '%s [%s]'",
                       col->name, article(what), what, col->name, hda_dim_unit(dim));
    int rc = *unit ? check_unit(t, c, unit, dim) : HDA_OK;
    if (rc)
        return rc;
    if (!col->si && !(col->si = malloc((size_t)t->nrows * sizeof *col->si)))
        return hda_error(HDA_ENOMEM, "%s: out of memory", t->file);
    for (int r = 0; r < t->nrows; r++) {
        const size_t k = (size_t)r * (size_t)t->ncols + (size_t)c;
        const int line = t->row_line[r], at = t->cell_col[k];
        double x = t->cell[k], v = x;
        if (db)
            x = pow(10.0, x / 20.0);
        char text[160], why[400];
        snprintf(text, sizeof text, "%.17g %s", x, unit);
        /* Each cell through the unit parser itself, so that a table's
         * "20 degC" means what a config's does, limits included. */
        if (*unit && hda_unit_parse(text, dim, &v, why, sizeof why))
            return located(t->file, line, at, "column '%s': %s", col->name, why);
        /* The cell as written, for the messages below. */
        char cell[160];
        snprintf(cell, sizeof cell, "%.15g%s%s", t->cell[k], *col->unit ? " " : "",
                 col->unit);
        if (!isfinite(v))
            return located(t->file, line, at, "column '%s': %s is beyond the range of a "
                           "double in %s", col->name, cell, hda_dim_unit(dim));
        if ((flags & HDA_POSITIVE) && !(v > 0))
            return located(t->file, line, at, "column '%s': %s, expected a positive %s",
                           col->name, cell, what);
        if ((flags & HDA_NONNEG) && !(v >= 0))
            return located(t->file, line, at, "column '%s': %s, expected a non-negative %s",
                           col->name, cell, what);
        col->si[r] = v;
    }
    *values = col->si;
    return HDA_OK;
}

int hda_table_cell_error(const hda_table *t, int row, const char *name, const char *fmt, ...)
{
    char msg[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (!t)
        return hda_error(HDA_EINPUT, "%s", msg);
    const int c = column_index(t, name);
    int line = t->header_line, at = 1;
    if (row >= 0 && row < t->nrows) {
        line = t->row_line[row];
        if (c >= 0)
            at = t->cell_col[(size_t)row * (size_t)t->ncols + (size_t)c];
    }
    return located(t->file, line, at, "column '%s': %s", c >= 0 ? t->col[c].name : name, msg);
}

void hda_table_free(hda_table *t)
{
    if (!t)
        return;
    for (int c = 0; c < t->ncols; c++) {
        free(t->col[c].name);
        free(t->col[c].unit);
        free(t->col[c].si);
    }
    free(t->col);
    free(t->cell);
    free(t->cell_col);
    free(t->row_line);
    free(t->file);
    free(t);
}
