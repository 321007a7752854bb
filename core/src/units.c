/* Unit strings in configs: "286.8 mm", "3 MPa", "20 degC" parsed into SI by a
 * hand-written table, with messages that name the dimensions involved. */
#include <ctype.h>
#include <stdarg.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include "hda/config.h"
#include "hda/error.h"

/* One accepted unit symbol: SI value = number * scale + offset. */
typedef struct unit {
    const char *symbol;
    hda_dim dim;
    double scale, offset;
} unit;

#define PI_ 3.14159265358979323846
#define MICRO "\u00B5" /* the micro sign most keyboards produce */
#define MU "\u03BC"    /* the Greek letter mu, which looks the same */

/* Every symbol is spelled out: a prefix parser would accept nonsense such as
 * "kkg" or "mdegC", and the list is short enough to read. */
static const unit units[] = {
    {"m", HDA_DIM_LENGTH, 1, 0},
    {"mm", HDA_DIM_LENGTH, 1e-3, 0},
    {"cm", HDA_DIM_LENGTH, 1e-2, 0},
    {"um", HDA_DIM_LENGTH, 1e-6, 0},
    {MICRO "m", HDA_DIM_LENGTH, 1e-6, 0},
    {MU "m", HDA_DIM_LENGTH, 1e-6, 0},
    {"nm", HDA_DIM_LENGTH, 1e-9, 0},
    {"in", HDA_DIM_LENGTH, 0.0254, 0},

    {"Pa", HDA_DIM_PRESSURE, 1, 0},
    {"kPa", HDA_DIM_PRESSURE, 1e3, 0},
    {"MPa", HDA_DIM_PRESSURE, 1e6, 0},
    {"GPa", HDA_DIM_PRESSURE, 1e9, 0},
    /* 1 lbf/in^2 = 0.45359237 kg * 9.80665 m/s^2 / (0.0254 m)^2, exactly. */
    {"psi", HDA_DIM_PRESSURE, 0.45359237 * 9.80665 / (0.0254 * 0.0254), 0},

    {"kg/m^3", HDA_DIM_DENSITY, 1, 0},
    {"kg/m3", HDA_DIM_DENSITY, 1, 0},
    {"g/cm^3", HDA_DIM_DENSITY, 1e3, 0},
    {"g/cm3", HDA_DIM_DENSITY, 1e3, 0},

    {"K", HDA_DIM_TEMPERATURE, 1, 0},
    {"degC", HDA_DIM_TEMPERATURE, 1, 273.15},
    {"\u00B0C", HDA_DIM_TEMPERATURE, 1, 273.15},
    {"degF", HDA_DIM_TEMPERATURE, 5.0 / 9.0, 273.15 - 32.0 * 5.0 / 9.0},
    {"\u00B0F", HDA_DIM_TEMPERATURE, 5.0 / 9.0, 273.15 - 32.0 * 5.0 / 9.0},

    {"Hz", HDA_DIM_FREQUENCY, 1, 0},
    {"kHz", HDA_DIM_FREQUENCY, 1e3, 0},
    {"MHz", HDA_DIM_FREQUENCY, 1e6, 0},
    {"rad/s", HDA_DIM_FREQUENCY, 1.0 / (2.0 * PI_), 0},

    {"F", HDA_DIM_CAPACITANCE, 1, 0},
    {"uF", HDA_DIM_CAPACITANCE, 1e-6, 0},
    {MICRO "F", HDA_DIM_CAPACITANCE, 1e-6, 0},
    {MU "F", HDA_DIM_CAPACITANCE, 1e-6, 0},
    {"nF", HDA_DIM_CAPACITANCE, 1e-9, 0},
    {"pF", HDA_DIM_CAPACITANCE, 1e-12, 0},

    {"kg", HDA_DIM_MASS, 1, 0},
    {"g", HDA_DIM_MASS, 1e-3, 0},
    {"mg", HDA_DIM_MASS, 1e-6, 0},

    {"V", HDA_DIM_VOLTAGE, 1, 0},
    {"mV", HDA_DIM_VOLTAGE, 1e-3, 0},
    {"kV", HDA_DIM_VOLTAGE, 1e3, 0},

    {"s", HDA_DIM_TIME, 1, 0},
    {"ms", HDA_DIM_TIME, 1e-3, 0},
    {"us", HDA_DIM_TIME, 1e-6, 0},
    {MICRO "s", HDA_DIM_TIME, 1e-6, 0},
    {MU "s", HDA_DIM_TIME, 1e-6, 0},
    {"ns", HDA_DIM_TIME, 1e-9, 0},

    {"C/N", HDA_DIM_CHARGE_PER_FORCE, 1, 0},
    {"pC/N", HDA_DIM_CHARGE_PER_FORCE, 1e-12, 0},
    {"m/V", HDA_DIM_CHARGE_PER_FORCE, 1, 0},
    {"pm/V", HDA_DIM_CHARGE_PER_FORCE, 1e-12, 0},

    {"m^2/N", HDA_DIM_COMPLIANCE, 1, 0},
    {"m2/N", HDA_DIM_COMPLIANCE, 1, 0},

    {"V*m/N", HDA_DIM_FIELD_PER_STRESS, 1, 0},
    {"Vm/N", HDA_DIM_FIELD_PER_STRESS, 1, 0},
    {"V\u00B7m/N", HDA_DIM_FIELD_PER_STRESS, 1, 0},
    {"mV*m/N", HDA_DIM_FIELD_PER_STRESS, 1e-3, 0},
    {"mV\u00B7m/N", HDA_DIM_FIELD_PER_STRESS, 1e-3, 0},

    {"kg/m^2", HDA_DIM_AREAL_DENSITY, 1, 0},
    {"kg/m2", HDA_DIM_AREAL_DENSITY, 1, 0},
    {"g/m^2", HDA_DIM_AREAL_DENSITY, 1e-3, 0},
    {"g/m2", HDA_DIM_AREAL_DENSITY, 1e-3, 0},

    {"A", HDA_DIM_CURRENT, 1, 0},
    {"mA", HDA_DIM_CURRENT, 1e-3, 0},

    {"N/m", HDA_DIM_STIFFNESS, 1, 0},
    {"N/mm", HDA_DIM_STIFFNESS, 1e3, 0},
    {"kN/m", HDA_DIM_STIFFNESS, 1e3, 0},
    {"kN/mm", HDA_DIM_STIFFNESS, 1e6, 0},
    {"MN/m", HDA_DIM_STIFFNESS, 1e6, 0},

    {"N*s/m", HDA_DIM_DAMPING, 1, 0},
    {"Ns/m", HDA_DIM_DAMPING, 1, 0},
    {"N\u00B7s/m", HDA_DIM_DAMPING, 1, 0},
    {"kg/s", HDA_DIM_DAMPING, 1, 0},

    {"m/N", HDA_DIM_RECEPTANCE, 1, 0},
    {"mm/N", HDA_DIM_RECEPTANCE, 1e-3, 0},
    {"um/N", HDA_DIM_RECEPTANCE, 1e-6, 0},
    {MICRO "m/N", HDA_DIM_RECEPTANCE, 1e-6, 0},
    {MU "m/N", HDA_DIM_RECEPTANCE, 1e-6, 0},
    {"nm/N", HDA_DIM_RECEPTANCE, 1e-9, 0},

    {"rad", HDA_DIM_ANGLE, 1, 0},
    {"deg", HDA_DIM_ANGLE, PI_ / 180.0, 0},
    {"\u00B0", HDA_DIM_ANGLE, PI_ / 180.0, 0},
};
#define NUNITS (sizeof units / sizeof units[0])

/* Below this a plain temperature is taken to be a forgotten "degC". */
#define PLAIN_KELVIN_MIN 150.0

static const struct {
    const char *unit, *name;
} dims[HDA_DIM_COUNT_] = {
    [HDA_DIM_NONE] = {"", "plain number"},
    [HDA_DIM_LENGTH] = {"m", "length"},
    [HDA_DIM_PRESSURE] = {"Pa", "pressure"},
    [HDA_DIM_DENSITY] = {"kg/m^3", "density"},
    [HDA_DIM_TEMPERATURE] = {"K", "temperature"},
    [HDA_DIM_FREQUENCY] = {"Hz", "frequency"},
    [HDA_DIM_CAPACITANCE] = {"F", "capacitance"},
    [HDA_DIM_MASS] = {"kg", "mass"},
    [HDA_DIM_VOLTAGE] = {"V", "voltage"},
    [HDA_DIM_TIME] = {"s", "time"},
    [HDA_DIM_CHARGE_PER_FORCE] = {"C/N", "charge per force"},
    [HDA_DIM_COMPLIANCE] = {"m^2/N", "compliance"},
    [HDA_DIM_FIELD_PER_STRESS] = {"V*m/N", "field per stress"},
    [HDA_DIM_AREAL_DENSITY] = {"kg/m^2", "areal density"},
    [HDA_DIM_CURRENT] = {"A", "current"},
    [HDA_DIM_STIFFNESS] = {"N/m", "stiffness"},
    [HDA_DIM_DAMPING] = {"N*s/m", "damping coefficient"},
    [HDA_DIM_RECEPTANCE] = {"m/N", "receptance"},
    [HDA_DIM_ANGLE] = {"rad", "angle"},
};

/* Returns the SI unit symbol of dim ("" for a plain number, "?" for an
 * invalid dim); a static string, never freed. */
const char *hda_dim_unit(hda_dim dim)
{
    return (unsigned)dim < HDA_DIM_COUNT_ ? dims[dim].unit : "?";
}

/* Returns the description of dim ("length"), for messages; a static string. */
const char *hda_dim_name(hda_dim dim)
{
    return (unsigned)dim < HDA_DIM_COUNT_ ? dims[dim].name : "unknown dimension";
}

/* "a" or "an" before a dimension name, so messages read as sentences. */
static const char *article(const char *word)
{
    return strchr("aeiou", word[0]) ? "an" : "a";
}

/* Records a failure of hda_unit_parse: the reason goes to why (if given) and
 * through hda_error(); returns HDA_EINPUT. */
static int fail(char *why, size_t whylen, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static int fail(char *why, size_t whylen, const char *fmt, ...)
{
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    if (why && whylen)
        snprintf(why, whylen, "%s", buf);
    return hda_error(HDA_EINPUT, "%s", buf);
}

/* Length of the decimal number at the start of s (sign, digits, optional
 * fraction and exponent), 0 if there is none.  strtod alone would also take
 * "inf", "nan" and hexadecimal, which a config should never contain. */
static size_t number_span(const char *s)
{
    size_t i = 0, digits = 0;
    if (s[i] == '+' || s[i] == '-')
        i++;
    while (isdigit((unsigned char)s[i]))
        i++, digits++;
    if (s[i] == '.') {
        i++;
        while (isdigit((unsigned char)s[i]))
            i++, digits++;
    }
    if (!digits)
        return 0;
    if (s[i] == 'e' || s[i] == 'E') {
        size_t j = i + 1;
        if (s[j] == '+' || s[j] == '-')
            j++;
        if (isdigit((unsigned char)s[j])) {
            while (isdigit((unsigned char)s[j]))
                j++;
            i = j;
        }
    }
    return i;
}

/* Writes the comma-separated symbols of dim into buf (truncated to len). */
static void list_units(hda_dim dim, char *buf, size_t len)
{
    size_t used = 0;
    buf[0] = '\0';
    for (size_t i = 0; i < NUNITS && used < len; i++) {
        if (units[i].dim != dim)
            continue;
        int n = snprintf(buf + used, len - used, "%s%s", used ? ", " : "", units[i].symbol);
        if (n < 0)
            break;
        used += (size_t)n;
    }
}

/* Parses text into SI units of dimension dim; *plain says whether it was a
 * number without a unit.  See hda_unit_parse(). */
static int parse_text(const char *text, hda_dim dim, double *si, int *plain, char *why,
                      size_t whylen)
{
    if ((unsigned)dim >= HDA_DIM_COUNT_)
        return fail(why, whylen, "invalid dimension %d", (int)dim);
    if (!text)
        return fail(why, whylen, "no value given, expected %s %s", article(dims[dim].name),
                    dims[dim].name);

    const char *p = text;
    while (*p == ' ' || *p == '\t')
        p++;
    if (!*p)
        return fail(why, whylen, "empty value, expected %s %s", article(dims[dim].name),
                    dims[dim].name);

    size_t nlen = number_span(p);
    if (!nlen)
        return fail(why, whylen, "'%s' is not a number, expected %s %s%s%s%s", text,
                    article(dims[dim].name), dims[dim].name, dim ? " (e.g. '2 " : "",
                    dim ? dims[dim].unit : "", dim ? "')" : "");
    char num[64];
    if (nlen >= sizeof num)
        return fail(why, whylen, "number '%.20s...' is too long", p);
    memcpy(num, p, nlen);
    num[nlen] = '\0';
    double value = strtod(num, NULL);
    if (!isfinite(value))
        return fail(why, whylen, "'%s' is out of range", num);

    /* The unit is what follows the number and optional blanks, up to
     * trailing blanks. */
    const char *u = p + nlen;
    while (*u == ' ' || *u == '\t')
        u++;
    size_t ulen = strlen(u);
    while (ulen && (u[ulen - 1] == ' ' || u[ulen - 1] == '\t'))
        ulen--;

    if (ulen == 0) {
        if (dim == HDA_DIM_TEMPERATURE && value < PLAIN_KELVIN_MIN)
            return fail(why, whylen,
                        "a plain temperature is in kelvin and %s K is almost surely meant "
                        "in degrees Celsius: write e.g. \"%s degC\"",
                        num, num);
        *si = value;
        *plain = 1;
        return HDA_OK;
    }

    char sym[32];
    if (ulen >= sizeof sym || memchr(u, ' ', ulen) || memchr(u, '\t', ulen))
        return fail(why, whylen, "unexpected text '%s' after the number in '%s'", u, text);
    memcpy(sym, u, ulen);
    sym[ulen] = '\0';

    const unit *found = NULL, *nocase = NULL;
    for (size_t i = 0; i < NUNITS; i++) {
        if (strcmp(units[i].symbol, sym) == 0) {
            found = &units[i];
            break;
        }
        if (!nocase && units[i].dim == dim && strcasecmp(units[i].symbol, sym) == 0)
            nocase = &units[i];
    }
    if (!found) {
        char known[256];
        if (dim == HDA_DIM_NONE)
            return fail(why, whylen, "unknown unit '%s' in '%s', expected a plain number", sym,
                        text);
        if (nocase)
            return fail(why, whylen, "unknown unit '%s' in '%s' (units are case-sensitive: "
                        "did you mean '%s'?)", sym, text, nocase->symbol);
        list_units(dim, known, sizeof known);
        const char *symbols[NUNITS];
        int nsym = 0;
        for (size_t i = 0; i < NUNITS; i++)
            if (units[i].dim == dim)
                symbols[nsym++] = units[i].symbol;
        const char *near = hda_suggest(sym, symbols, nsym);
        return fail(why, whylen, "unknown unit '%s' in '%s'; %s %s takes %s%s%s%s", sym, text,
                    article(dims[dim].name), dims[dim].name, known,
                    near ? " (did you mean '" : "", near ? near : "", near ? "'?)" : "");
    }
    if (found->dim != dim)
        return fail(why, whylen, "unit '%s' is %s %s, expected %s %s", sym,
                    article(dims[found->dim].name), dims[found->dim].name,
                    article(dims[dim].name), dims[dim].name);

    double v = value * found->scale + found->offset;
    if (dim == HDA_DIM_TEMPERATURE && !(v > 0))
        return fail(why, whylen, "temperature '%s' is at or below absolute zero", text);
    *si = v;
    *plain = 0;
    return HDA_OK;
}

/* Parses text into SI units of dimension dim.  Returns HDA_OK and sets *si,
 * or HDA_EINPUT with a reason in why (whylen bytes, may be NULL) and in
 * hda_errmsg(); *si is left unchanged on failure. */
int hda_unit_parse(const char *text, hda_dim dim, double *si, char *why, size_t whylen)
{
    int plain;
    return parse_text(text, dim, si, &plain, why, whylen);
}

/* ---- Plausible ranges ----------------------------------------------------- */

/* The units messages use, smallest first within each dimension: the
 * engineering prefixes, none of the look-alikes or imperial units. */
static const char *const display_units[] = {
    "nm", "um", "mm", "m", "Pa", "kPa", "MPa", "GPa", "kg/m^3", "Hz", "kHz", "MHz",
    "pF", "nF", "uF", "F", "mg", "g", "kg", "mV", "V", "kV", "ns", "us", "ms", "s",
    "pC/N", "C/N", "m^2/N", "mV*m/N", "V*m/N", "g/m^2", "kg/m^2", "mA", "A",
    "N/m", "kN/m", "MN/m", "N*s/m", "nm/N", "um/N", "mm/N", "m/N", "deg", "rad",
};
#define NDISPLAY (sizeof display_units / sizeof display_units[0])

/* The unit table's entry for symbol; NULL when unknown (never for the
 * display list). */
static const unit *unit_named(const char *symbol)
{
    for (size_t i = 0; i < NUNITS; i++)
        if (!strcmp(units[i].symbol, symbol))
            return &units[i];
    return NULL;
}

/* Writes si, of dimension dim, as "<number> <unit>" with the largest
 * display unit not above it (the smallest for tiny values), or in SI with
 * an exponent when that would need more than six digits; temperatures in
 * degrees Celsius.  Returns buf. */
const char *hda_unit_format(double si, hda_dim dim, char *buf, size_t len)
{
    if (dim == HDA_DIM_TEMPERATURE) {
        snprintf(buf, len, "%.5g degC", si - 273.15);
        return buf;
    }
    const unit *best = NULL;
    for (size_t i = 0; i < NDISPLAY; i++) {
        const unit *u = unit_named(display_units[i]);
        if (!u || u->dim != dim)
            continue;
        if (!best || fabs(si) >= u->scale * (1 - 1e-12))
            best = u;
    }
    if (!best || dim == HDA_DIM_NONE || si == 0) {
        snprintf(buf, len, "%.6g%s%s", si, dim ? " " : "", hda_dim_unit(dim));
        return buf;
    }
    const double mantissa = si / best->scale;
    if (fabs(mantissa) >= 1e6 || fabs(mantissa) < 1e-3)
        snprintf(buf, len, "%.6g %s", si, hda_dim_unit(dim));
    else
        snprintf(buf, len, "%.6g %s", mantissa, best->symbol);
    return buf;
}

/* Whether v lies in r (by magnitude when magnitude is set), with a relative
 * slack of 1e-12 so that a bound written in another unit ("10 um" for
 * 1e-5 m) is inside despite rounding. */
static int in_range(double v, hda_range r, int magnitude)
{
    const double a = magnitude ? fabs(v) : v;
    return a >= r.lo - 1e-12 * fabs(r.lo) && a <= r.hi + 1e-12 * fabs(r.hi);
}

/* For a plain number (text, value) that units of r.dim would bring well
 * into r (a decade inside either end, so that no hint lands on a bound):
 * "; did you mean '207 MPa' or '207 GPa'?" into buf, smallest unit first;
 * "" when no unit does. */
static void unit_hint(const char *text, double value, hda_range r, int magnitude, char *buf,
                      size_t len)
{
    const hda_range inner = {r.dim, 10 * r.lo, r.hi / 10, r.what};
    const char *fit[NDISPLAY];
    size_t n = 0;
    for (size_t i = 0; value != 0 && i < NDISPLAY; i++) {
        const unit *u = unit_named(display_units[i]);
        if (u && u->dim == r.dim && u->scale != 1 && in_range(value * u->scale, inner, magnitude))
            fit[n++] = u->symbol;
    }
    buf[0] = '\0';
    while (*text == ' ' || *text == '\t')
        text++;
    const int digits = (int)number_span(text);
    size_t used = 0;
    for (size_t k = 0; k < n && used < len; k++) {
        int w = snprintf(buf + used, len - used, "%s'%.*s %s'%s", k ? "" : "; did you mean ",
                         digits, text, fit[k],
                         k + 1 == n ? "?" : k + 2 == n ? " or " : ", ");
        if (w < 0)
            break;
        used += (size_t)w;
    }
}

/* Parses text as a number of r.dim that must lie in r (by magnitude with
 * HDA_MAGNITUDE).  Returns HDA_OK and *si, or HDA_EINPUT with the reason
 * ("expected a beam length from 1 mm to 100 m, got '600', which is 600 m
 * (a plain number is SI); did you mean '600 mm'?") in why and in
 * hda_errmsg(); *si is left unchanged on failure. */
int hda_unit_parse_in(const char *text, hda_range r, unsigned flags, double *si, char *why,
                      size_t whylen)
{
    double v;
    int plain;
    int rc = parse_text(text, r.dim, &v, &plain, why, whylen);
    if (rc)
        return rc;
    const int magnitude = (flags & HDA_MAGNITUDE) != 0;
    if (in_range(v, r, magnitude)) {
        *si = v;
        return HDA_OK;
    }
    char lo[48], hi[48], got[96] = "", hint[160] = "";
    hda_unit_format(r.lo, r.dim, lo, sizeof lo);
    hda_unit_format(r.hi, r.dim, hi, sizeof hi);
    const char *what = r.what ? r.what : hda_dim_name(r.dim);
    if (plain && r.dim == HDA_DIM_TEMPERATURE) {
        snprintf(got, sizeof got, ", which is %.6g K (a plain temperature is in kelvin)", v);
    } else if (plain && r.dim != HDA_DIM_NONE) {
        char sival[48];
        snprintf(got, sizeof got, ", which is %s (a plain number is SI)",
                 hda_unit_format(v, r.dim, sival, sizeof sival));
        unit_hint(text, v, r, magnitude, hint, sizeof hint);
    }
    return fail(why, whylen, "expected %s %s %sfrom %s to %s, got '%s'%s%s", article(what),
                what, magnitude ? "of magnitude " : "", lo, hi, text, got, hint);
}
