/* The checked number writer hda_print(): what it writes for finite numbers
 * (exactly fprintf's text, valid JSON numbers), and that an infinity or a
 * NaN writes nothing, fails with HDA_ENUMERIC and is named in the message. */
#include <float.h>
#include <stdint.h>
#include <string.h>
#include "hda/hda.h"
#include "unit.h"

/* A memory stream whose text the checks read back. */
typedef struct sink {
    FILE *f;
    char *buf;
    size_t len;
} sink;

static void sink_open(sink *s)
{
    s->buf = NULL;
    s->len = 0;
    s->f = open_memstream(&s->buf, &s->len);
    CU_ASSERT_PTR_NOT_NULL_FATAL(s->f);
}

static const char *sink_text(sink *s)
{
    fflush(s->f);
    return s->buf ? s->buf : "";
}

static void sink_close(sink *s)
{
    fclose(s->f);
    free(s->buf);
}

/* Whether text is one number by JSON's grammar (RFC 8259 section 6). */
static int json_number(const char *p)
{
    if (*p == '-')
        p++;
    if (*p == '0')
        p++;
    else if (*p >= '1' && *p <= '9')
        while (*p >= '0' && *p <= '9')
            p++;
    else
        return 0;
    if (*p == '.') {
        if (!(*++p >= '0' && *p <= '9'))
            return 0;
        while (*p >= '0' && *p <= '9')
            p++;
    }
    if (*p == 'e' || *p == 'E') {
        p++;
        if (*p == '+' || *p == '-')
            p++;
        if (!(*p >= '0' && *p <= '9'))
            return 0;
        while (*p >= '0' && *p <= '9')
            p++;
    }
    return *p == '\0';
}

/* xorshift64*: the same sequence on every machine, so a failure's seed
 * reproduces it. */
static uint64_t rng_next(uint64_t *s)
{
    *s ^= *s >> 12;
    *s ^= *s << 25;
    *s ^= *s >> 27;
    return *s * 2685821657736338717ull;
}

/* A double of any magnitude and sign, sometimes an edge case. */
static double rng_double(uint64_t *s)
{
    static const double edge[] = {0.0, -0.0, DBL_MAX, -DBL_MAX, DBL_MIN, 4.9e-324, 1e-300,
                                  1e300, 0.1, 2.385, 123456789.0};
    const uint64_t r = rng_next(s);
    if (r % 5 == 0)
        return edge[(r >> 8) % (sizeof edge / sizeof *edge)];
    const double mant = (double)(rng_next(s) >> 11) / 9007199254740992.0;
    const int expo = (int)((r >> 16) % 600) - 300;
    return (r & 1 ? -1 : 1) * mant * pow(10, expo);
}

/* Finite numbers: the text is fprintf's, and every %g of them is a JSON
 * number; seeded, with the seed printed on failure. */
static void test_finite_like_fprintf(void)
{
    static const char *const fmts[] = {"%.6g", "%.9g", "%.10g", "%9.4g", "%+9.3f", "%11.3f",
                                       "%.2f%%", "%e"};
    const uint64_t seed0 = 0x5eed2385u;
    uint64_t s = seed0;
    int bad = 0;
    for (int i = 0; i < 20000 && bad < 5; i++) {
        const double v = rng_double(&s);
        const char *fmt = fmts[rng_next(&s) % (sizeof fmts / sizeof *fmts)];
        char want[512];
        snprintf(want, sizeof want, fmt, v);
        sink k;
        sink_open(&k);
        const int rc = hda_print(k.f, fmt, v);
        const char *got = sink_text(&k);
        const int json_ok = fmt[1] != '.' || fmt[3] != 'g' || json_number(got);
        if (rc != HDA_OK || strcmp(got, want) || !json_ok) {
            fprintf(stderr, "  seed %#llx, case %d: hda_print(\"%s\", %.17g) gave rc %d, '%s'; "
                    "want rc 0, '%s'%s\n", (unsigned long long)seed0, i, fmt, v, rc, got, want,
                    json_ok ? "" : " (not a JSON number)");
            bad++;
        }
        sink_close(&k);
    }
    CU_ASSERT_EQUAL(bad, 0);
    CU_ASSERT_PTR_NULL(hda_print_refused());
}

/* Every other argument type is walked correctly: a non-finite number after
 * ints, longs, size_t, strings, '*' widths and %% is still found, and a
 * finite one after them prints exactly as fprintf. */
static void test_argument_walk(void)
{
    sink k;
    sink_open(&k);
    const char *fmt = "%d %ld %lld %zu %s %*.*f %% %c %p %hhd %jd %td \"x\": %g";
    char want[512];
    snprintf(want, sizeof want, fmt, -3, 4L, 5LL, (size_t)6, "seven", 9, 2, 8.25, 'c',
             (void *)k.f, 11, (intmax_t)12, (ptrdiff_t)13, 14.5);
    CU_ASSERT_EQUAL(hda_print(k.f, fmt, -3, 4L, 5LL, (size_t)6, "seven", 9, 2, 8.25, 'c',
                              (void *)k.f, 11, (intmax_t)12, (ptrdiff_t)13, 14.5), HDA_OK);
    CU_ASSERT_STRING_EQUAL(sink_text(&k), want);
    hda_print_reset();
    CU_ASSERT_EQUAL(hda_print(k.f, fmt, -3, 4L, 5LL, (size_t)6, "seven", 9, 2, 8.25, 'c',
                              (void *)k.f, 11, (intmax_t)12, (ptrdiff_t)13, NAN), HDA_ENUMERIC);
    CU_ASSERT_STRING_EQUAL(sink_text(&k), want);
    CU_ASSERT_STRING_EQUAL(hda_errmsg(), "internal error: x is not finite");
    CU_ASSERT_EQUAL(hda_print(k.f, "%Lg", (long double)INFINITY), HDA_ENUMERIC);
    CU_ASSERT_STRING_EQUAL(sink_text(&k), want);
    sink_close(&k);
    hda_print_reset();
}

/* Non-finite numbers of either sign, in any position: nothing written, the
 * status, the message naming the key, and the latch keeping the first. */
static void test_refuses_non_finite(void)
{
    static const struct {
        const char *fmt;
        const char *key; /* the name the message must give */
    } cases[] = {
        {"{\"loss_factor\": {\"mse\": %.6g}", "mse"},
        {", \"span\": [%.6g, %.6g]", "span"},
        {"  stability    stable, gain margin %.3g (unstable from g = %.4g", NULL},
        {"%4d %11.3f %11.3f %+9.3f %9.4g ", NULL},
        {"%.10g,%.6g\n", NULL},
    };
    static const double bad[] = {INFINITY, -INFINITY, NAN, -NAN};
    const uint64_t seed0 = 0xbadf00du;
    uint64_t s = seed0;
    for (int i = 0; i < 400; i++) {
        const int c = (int)(rng_next(&s) % (sizeof cases / sizeof *cases));
        const double nonfinite = bad[rng_next(&s) % 4];
        const double fine = rng_double(&s);
        const int first_bad = (int)(rng_next(&s) & 1);
        sink k;
        sink_open(&k);
        hda_print_reset();
        int rc;
        const char *fmt = cases[c].fmt;
        const char *want_key = cases[c].key;
        char want_words[64] = "";
        switch (c) {
        case 0: rc = hda_print(k.f, fmt, nonfinite); break;
        case 1: rc = hda_print(k.f, fmt, first_bad ? nonfinite : fine,
                               first_bad ? fine : nonfinite); break;
        case 2:
            rc = hda_print(k.f, fmt, first_bad ? nonfinite : fine, first_bad ? fine : nonfinite);
            snprintf(want_words, sizeof want_words, "%s",
                     first_bad ? "stability stable gain margin" : "unstable from g");
            want_key = want_words;
            break;
        case 3:
            rc = hda_print(k.f, fmt, 1, fine, fine, fine, nonfinite);
            want_key = "a number printed as '%9.4g'";
            break;
        default:
            rc = hda_print_named(k.f, "eta_hp_mode2", fmt, fine, nonfinite);
            want_key = "eta_hp_mode2";
        }
        char want[160];
        snprintf(want, sizeof want, "internal error: %s is not finite", want_key);
        const char *got = sink_text(&k);
        if (rc != HDA_ENUMERIC || *got || strcmp(hda_errmsg(), want) ||
            !hda_print_refused() || strcmp(hda_print_refused(), want)) {
            fprintf(stderr, "  seed %#llx, case %d (format '%s', %g): rc %d, wrote '%s', "
                    "message '%s', latched '%s'; want rc 3, nothing, '%s' twice\n",
                    (unsigned long long)seed0, i, fmt, nonfinite, rc, got, hda_errmsg(),
                    hda_print_refused() ? hda_print_refused() : "(null)", want);
            CU_FAIL("refusal");
        }
        sink_close(&k);
    }
    hda_print_reset();
}

/* The latch keeps the first refusal through later errors and clears, and
 * only hda_print_reset() empties it. */
static void test_latch(void)
{
    sink k;
    sink_open(&k);
    hda_print_reset();
    CU_ASSERT_PTR_NULL(hda_print_refused());
    CU_ASSERT_EQUAL(hda_print(k.f, "\"first\": %g", NAN), HDA_ENUMERIC);
    CU_ASSERT_EQUAL(hda_print(k.f, "\"second\": %g", INFINITY), HDA_ENUMERIC);
    CU_ASSERT_EQUAL(hda_print(k.f, "\"fine\": %g", 1.5), HDA_OK);
    hda_error(HDA_EINPUT, "something else");
    hda_error_clear();
    CU_ASSERT_STRING_EQUAL(hda_print_refused(), "internal error: first is not finite");
    CU_ASSERT_STRING_EQUAL(sink_text(&k), "\"fine\": 1.5");
    hda_print_reset();
    CU_ASSERT_PTR_NULL(hda_print_refused());
    sink_close(&k);
}

/* A positional conversion cannot be walked: refused, never misread. */
static void test_positional_refused(void)
{
    sink k;
    sink_open(&k);
    hda_print_reset();
    CU_ASSERT_EQUAL(hda_print_named(k.f, NULL, "%1$g", 2.0), HDA_ENUMERIC);
    CU_ASSERT_STRING_EQUAL(sink_text(&k), "");
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "cannot check the format '%1$g'"));
    sink_close(&k);
    hda_print_reset();
}

/* Plugins reach the writer through the host table. */
static void test_host_slot(void)
{
    const hda_host *h = hda_host_services();
    CU_ASSERT_FATAL(h->size >= offsetof(hda_host, vprint) + sizeof h->vprint);
    CU_ASSERT_PTR_EQUAL(h->vprint, hda_vprint_named);
}

int main(void)
{
    static const unit_test tests[] = {
        {"finite numbers print as fprintf, JSON-valid (seeded)", test_finite_like_fprintf},
        {"every argument type is walked", test_argument_walk},
        {"non-finite numbers refused and named (seeded)", test_refuses_non_finite},
        {"the refusal latch", test_latch},
        {"positional formats refused", test_positional_refused},
        {"the host's vprint slot", test_host_slot},
        {NULL, NULL}};
    return unit_run("print", tests);
}
