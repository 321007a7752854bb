/* printf for documents: every number hda prints passes here, so that an
 * infinity or a NaN never reaches a report, a CSV file or a JSON document
 * (where "inf" is not even valid syntax); the refusal names the number. */
#include <ctype.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include "hda/error.h"
#include "hda/print.h"

static _Thread_local char refused[192];

const char *hda_print_refused(void) { return refused[0] ? refused : NULL; }
void hda_print_reset(void) { refused[0] = '\0'; }

/* What one conversion of a format consumes from the argument list. */
typedef enum {
    ARG_NONE, ARG_INT, ARG_LONG, ARG_LLONG, ARG_INTMAX, ARG_SIZE, ARG_PTRDIFF,
    ARG_DOUBLE, ARG_LDOUBLE, ARG_POINTER, ARG_BAD
} arg_kind;

/* Parses the conversion whose '%' is fmt[i]: *kind is what it consumes
 * after *stars int arguments for a '*' width or precision.  Returns the
 * index just past it.  A positional argument or an unknown conversion
 * gives ARG_BAD (this writer does not know which argument is which). */
static size_t conversion(const char *fmt, size_t i, arg_kind *kind, int *stars)
{
    *stars = 0;
    i++;
    if (fmt[i] == '%') {
        *kind = ARG_NONE;
        return i + 1;
    }
    while (fmt[i] && strchr("-+ #0'I", fmt[i]))
        i++;
    if (fmt[i] == '*') {
        ++*stars;
        i++;
    }
    while (isdigit((unsigned char)fmt[i]))
        i++;
    if (fmt[i] == '$') {
        *kind = ARG_BAD;
        return i + 1;
    }
    if (fmt[i] == '.') {
        i++;
        if (fmt[i] == '*') {
            ++*stars;
            i++;
        }
        while (isdigit((unsigned char)fmt[i]))
            i++;
    }
    int len = 0; /* 1 l, 2 ll, 'L', 'j', 'z', 't', 'h' */
    if (fmt[i] == 'h') {
        i += fmt[i + 1] == 'h' ? 2 : 1;
        len = 'h';
    } else if (fmt[i] == 'l') {
        len = fmt[i + 1] == 'l' ? 2 : 1;
        i += (size_t)len;
    } else if (fmt[i] && strchr("LqjzZt", fmt[i])) {
        len = fmt[i] == 'q' ? 2 : fmt[i] == 'Z' ? 'z' : fmt[i];
        i++;
    }
    const char c = fmt[i];
    if (c && strchr("diouxXc", c))
        *kind = len == 1 ? ARG_LONG : len == 2 ? ARG_LLONG : len == 'j' ? ARG_INTMAX
              : len == 'z' ? ARG_SIZE : len == 't' ? ARG_PTRDIFF : ARG_INT;
    else if (c && strchr("eEfFgGaA", c))
        *kind = len == 'L' ? ARG_LDOUBLE : ARG_DOUBLE;
    else if (c && strchr("spnSC", c))
        *kind = c == 'C' ? ARG_INT : ARG_POINTER;
    else if (c == 'm')
        *kind = ARG_NONE;
    else
        *kind = ARG_BAD;
    return c ? i + 1 : i;
}

/* The JSON key of the last `"key":` in fmt[0, end), into buf; 0 if none. */
static int json_key(const char *fmt, size_t end, char *buf, size_t len)
{
    for (size_t i = end; i-- > 1;) {
        if (fmt[i] != ':' || fmt[i - 1] != '"')
            continue;
        size_t close = i - 1, open = close;
        while (open > 0 && fmt[open - 1] != '"')
            open--;
        /* A key the format makes ("\"%s\": %g") is no name. */
        if (open == 0 || open == close || memchr(fmt + open, '%', close - open))
            return 0;
        snprintf(buf, len, "%.*s", (int)(close - open), fmt + open);
        return 1;
    }
    return 0;
}

/* The words of fmt[from, end) (letters, digits, '_' and '-', single
 * spaces between them) into buf; 0 when there is no letter among them. */
static int words(const char *fmt, size_t from, size_t end, char *buf, size_t len)
{
    size_t n = 0;
    int letters = 0, space = 0;
    for (size_t i = from; i < end && n + 2 < len; i++) {
        const unsigned char c = (unsigned char)fmt[i];
        if (isalnum(c) || c == '_' || c == '-' || c >= 0x80) {
            if (space && n)
                buf[n++] = ' ';
            space = 0;
            buf[n++] = (char)c;
            letters |= isalpha(c);
        } else if (c == '%') {
            /* Another conversion: its number is not part of the name. */
            arg_kind k;
            int s;
            i = conversion(fmt, i, &k, &s) - 1;
            space = 1;
        } else {
            space = 1;
        }
    }
    buf[n] = '\0';
    return letters;
}

/* Names the number converted at fmt[at, end) for the refusal message. */
static void name_number(const char *fmt, size_t seg, size_t at, size_t end, char *buf,
                        size_t len)
{
    if (json_key(fmt, at, buf, len) || words(fmt, seg, at, buf, len) || words(fmt, 0, at, buf, len))
        return;
    snprintf(buf, len, "a number printed as '%.*s'", (int)(end - at), fmt + at);
}

/* Walks the arguments of fmt in ap (a copy); returns 1 when all numbers are
 * finite, 0 with the first bad one named into key, -1 for a format this
 * writer cannot walk. */
static int all_finite(const char *fmt, va_list ap, char *key, size_t len)
{
    size_t seg = 0;
    for (size_t i = 0; fmt[i];) {
        if (fmt[i] != '%') {
            i++;
            continue;
        }
        arg_kind kind;
        int stars;
        const size_t next = conversion(fmt, i, &kind, &stars);
        for (int s = 0; s < stars; s++)
            (void)va_arg(ap, int);
        double v = 0;
        switch (kind) {
        case ARG_NONE: break;
        case ARG_INT: (void)va_arg(ap, int); break;
        case ARG_LONG: (void)va_arg(ap, long); break;
        case ARG_LLONG: (void)va_arg(ap, long long); break;
        case ARG_INTMAX: (void)va_arg(ap, intmax_t); break;
        case ARG_SIZE: (void)va_arg(ap, size_t); break;
        case ARG_PTRDIFF: (void)va_arg(ap, ptrdiff_t); break;
        case ARG_POINTER: (void)va_arg(ap, void *); break;
        case ARG_DOUBLE: v = va_arg(ap, double); break;
        case ARG_LDOUBLE: v = isfinite(va_arg(ap, long double)) ? 0 : INFINITY; break;
        case ARG_BAD: return -1;
        }
        if (!isfinite(v)) {
            name_number(fmt, seg, i, next, key, len);
            return 0;
        }
        i = next;
        if (kind != ARG_NONE)
            seg = i;
    }
    return 1;
}

int hda_vprint_named(FILE *out, const char *key, const char *fmt, va_list ap)
{
    char name[128];
    va_list check;
    va_copy(check, ap);
    const int ok = all_finite(fmt, check, name, sizeof name);
    va_end(check);
    if (ok > 0) {
        vfprintf(out, fmt, ap);
        return HDA_OK;
    }
    int rc = ok < 0 ? hda_error(HDA_ENUMERIC, "internal error: hda_print cannot check the "
                                "format '%s'", fmt)
                    : hda_error(HDA_ENUMERIC, "internal error: %s is not finite", key ? key : name);
    if (!refused[0])
        snprintf(refused, sizeof refused, "%s", hda_errmsg());
    return rc;
}

int hda_print(FILE *out, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int rc = hda_vprint_named(out, NULL, fmt, ap);
    va_end(ap);
    return rc;
}

int hda_print_named(FILE *out, const char *key, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int rc = hda_vprint_named(out, key, fmt, ap);
    va_end(ap);
    return rc;
}
