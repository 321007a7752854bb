/* The CSV table reader: headers with units, SI conversion, and every way a
 * table is refused, each message located at file:line:column. */
#include <stdint.h>
#include <string.h>
#include <unistd.h>
#include "hda/hda.h"
#include "unit.h"

/* Loads text as a table named "t.csv"; fails the test when it is refused. */
static hda_table *load_ok(const char *text, int line)
{
    hda_table *t = NULL;
    int rc = hda_table_load_string(text, "t.csv", &t);
    if (rc)
        fprintf(stderr, "  test_table.c:%d: refused: %s\n", line, hda_errmsg());
    CU_ASSERT_EQUAL(rc, HDA_OK);
    return t;
}
#define LOAD_OK(text) load_ok((text), __LINE__)

/* Checks that text is refused at load with HDA_EINPUT and a message that
 * starts with "t.csv:" + where and contains want. */
static void refused(const char *text, const char *where, const char *want, int line)
{
    hda_table *t = (hda_table *)0x1;
    int rc = hda_table_load_string(text, "t.csv", &t);
    char prefix[64];
    snprintf(prefix, sizeof prefix, "t.csv:%s: ", where);
    const char *msg = hda_errmsg();
    int ok = rc == HDA_EINPUT && !strncmp(msg, prefix, strlen(prefix)) && strstr(msg, want);
    if (!ok)
        fprintf(stderr, "  test_table.c:%d: status %d, message \"%s\", want \"%s...%s\"\n",
                line, rc, msg, prefix, want);
    CU_ASSERT(ok);
    CU_ASSERT_PTR_EQUAL(t, (hda_table *)0x1); /* *out untouched on failure */
}
#define REFUSED(text, where, want) refused((text), (where), (want), __LINE__)

/* Checks that column name of text, read as dim with flags, is refused at
 * where with a message containing want. */
static void column_refused(const char *text, const char *name, hda_dim dim, unsigned flags,
                           const char *where, const char *want, int line)
{
    hda_table *t = load_ok(text, line);
    if (!t)
        return;
    const double *v = (const double *)0x1;
    int rc = hda_table_column(t, name, dim, flags, &v);
    char prefix[64];
    snprintf(prefix, sizeof prefix, "t.csv:%s%s ", where, *where ? ":" : "");
    const char *msg = hda_errmsg();
    int ok = rc == HDA_EINPUT && !strncmp(msg, prefix, strlen(prefix)) && strstr(msg, want);
    if (!ok)
        fprintf(stderr, "  test_table.c:%d: status %d, message \"%s\", want \"%s...%s\"\n",
                line, rc, msg, prefix, want);
    CU_ASSERT(ok);
    CU_ASSERT_PTR_NULL(v);
    hda_table_free(t);
}
#define COLUMN_REFUSED(text, name, dim, flags, where, want)                                 \
    column_refused((text), (name), (dim), (flags), (where), (want), __LINE__)

static void test_reads_units_into_si(void)
{
    hda_table *t = LOAD_OK("# a measured FRF\n"
                           "\n"
                           "Frequency [kHz], magnitude (mm/N),phase [deg] , gain [-]\n"
                           "0.0125, 2.385, -90, 3\r\n"
                           "  # a comment between rows\n"
                           "1.5e-2 ,1e-3,180,0.5\n");
    if (!t)
        return;
    CU_ASSERT_EQUAL(hda_table_rows(t), 2);
    CU_ASSERT_EQUAL(hda_table_columns(t), 4);
    CU_ASSERT_STRING_EQUAL(hda_table_column_name(t, 0), "Frequency");
    CU_ASSERT_STRING_EQUAL(hda_table_column_unit(t, 1), "mm/N");
    CU_ASSERT_STRING_EQUAL(hda_table_column_unit(t, 3), "");
    CU_ASSERT_STRING_EQUAL(hda_table_column_name(t, 4), "");
    CU_ASSERT_STRING_EQUAL(hda_table_file(t), "t.csv");
    const double *f, *m, *p, *g, *absent = (const double *)0x1;
    CU_ASSERT_EQUAL(hda_table_column(t, "FREQUENCY", HDA_DIM_FREQUENCY, 0, &f), HDA_OK);
    CU_ASSERT_EQUAL(hda_table_column(t, "magnitude", HDA_DIM_RECEPTANCE, HDA_POSITIVE, &m),
                    HDA_OK);
    CU_ASSERT_EQUAL(hda_table_column(t, "phase", HDA_DIM_ANGLE, 0, &p), HDA_OK);
    CU_ASSERT_EQUAL(hda_table_column(t, "gain", HDA_DIM_NONE, HDA_NONNEG, &g), HDA_OK);
    CU_ASSERT_EQUAL(hda_table_column(t, "coherence", HDA_DIM_NONE, HDA_OPTIONAL, &absent),
                    HDA_OK);
    CU_ASSERT_PTR_NULL(absent);
    if (f && m && p && g) {
        UNIT_REL(f[0], 12.5, 1e-15);
        UNIT_REL(f[1], 15.0, 1e-15);
        UNIT_REL(m[0], 2.385e-3, 1e-15);
        UNIT_REL(m[1], 1e-6, 1e-15);
        UNIT_REL(p[0], -1.5707963267948966, 1e-15);
        UNIT_REL(p[1], 3.141592653589793, 1e-15);
        UNIT_REL(g[0], 3, 0);
        UNIT_REL(g[1], 0.5, 0);
    }
    hda_table_free(t);
}

static void test_decibels_and_temperature(void)
{
    hda_table *t = LOAD_OK("\xEF\xBB\xBF"
                           "frequency [Hz],magnitude [dB re 1 m/N],T [degC],n []\n"
                           "100,-120,20,1\n"
                           "200,-60,-40,2\n");
    if (!t)
        return;
    const double *m, *temp, *n;
    CU_ASSERT_EQUAL(hda_table_column(t, "magnitude", HDA_DIM_RECEPTANCE, 0, &m), HDA_OK);
    CU_ASSERT_EQUAL(hda_table_column(t, "t", HDA_DIM_TEMPERATURE, 0, &temp), HDA_OK);
    CU_ASSERT_EQUAL(hda_table_column(t, "n", HDA_DIM_NONE, 0, &n), HDA_OK);
    if (m && temp) {
        UNIT_REL(m[0], 1e-6, 1e-14);
        UNIT_REL(m[1], 1e-3, 1e-14);
        UNIT_REL(temp[0], 293.15, 1e-15);
        UNIT_REL(temp[1], 233.15, 1e-15);
    }
    hda_table_free(t);
}

/* xorshift64*, so that a failing seed replays exactly. */
static uint64_t rng_state;
static double rng_uniform(void)
{
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return (double)((rng_state * 0x2545F4914F6CDD1DULL) >> 11) / 9007199254740992.0;
}

/* Seeded tables of random size, units and values, written with %.17g: every
 * cell reads back as its value times its unit's scale, to 1e-15. */
static void test_round_trip_seeded(void)
{
    static const struct {
        const char *unit;
        hda_dim dim;
        double scale;
    } units[] = {
        {"Hz", HDA_DIM_FREQUENCY, 1}, {"kHz", HDA_DIM_FREQUENCY, 1e3},
        {"m/N", HDA_DIM_RECEPTANCE, 1}, {"um/N", HDA_DIM_RECEPTANCE, 1e-6},
        {"rad", HDA_DIM_ANGLE, 1}, {"deg", HDA_DIM_ANGLE, 3.14159265358979323846 / 180},
        {"", HDA_DIM_NONE, 1}, {"-", HDA_DIM_NONE, 1},
    };
    const int nunits = (int)(sizeof units / sizeof units[0]);
    for (unsigned seed = 1; seed <= 40; seed++) {
        rng_state = 0x9E3779B97F4A7C15ULL * seed;
        const int ncols = 1 + (int)(rng_uniform() * 6), nrows = 1 + (int)(rng_uniform() * 300);
        int which[6];
        size_t cap = 64 + (size_t)nrows * (size_t)ncols * 32, used = 0;
        char *text = malloc(cap);
        double *want = malloc((size_t)nrows * (size_t)ncols * sizeof *want);
        for (int c = 0; c < ncols; c++) {
            which[c] = (int)(rng_uniform() * nunits);
            const char *u = units[which[c]].unit;
            used += (size_t)snprintf(text + used, cap - used, "%sc%d%s%s%s", c ? ", " : "", c,
                                     *u ? (seed % 2 ? " [" : " (") : "", u,
                                     *u ? (seed % 2 ? "]" : ")") : "");
        }
        used += (size_t)snprintf(text + used, cap - used, "\n");
        for (int r = 0; r < nrows; r++) {
            if (rng_uniform() < 0.05)
                used += (size_t)snprintf(text + used, cap - used, "# note\n\n");
            for (int c = 0; c < ncols; c++) {
                double x = (rng_uniform() - 0.3) * pow(10, 12 * rng_uniform() - 6);
                want[r * ncols + c] = x * units[which[c]].scale;
                used += (size_t)snprintf(text + used, cap - used, "%s%.17g", c ? "," : "", x);
            }
            used += (size_t)snprintf(text + used, cap - used, "\n");
        }
        hda_table *t = NULL;
        int rc = hda_table_load_string(text, "seeded.csv", &t);
        if (rc)
            fprintf(stderr, "  seed %u: %s\n", seed, hda_errmsg());
        CU_ASSERT_EQUAL_FATAL(rc, HDA_OK);
        CU_ASSERT_EQUAL(hda_table_rows(t), nrows);
        int bad = 0;
        for (int c = 0; c < ncols; c++) {
            char name[16];
            snprintf(name, sizeof name, "C%d", c);
            const double *v = NULL;
            CU_ASSERT_EQUAL(hda_table_column(t, name, units[which[c]].dim, 0, &v), HDA_OK);
            for (int r = 0; v && r < nrows; r++) {
                double w = want[r * ncols + c];
                if (fabs(v[r] - w) > 1e-15 * fabs(w) && !bad++)
                    fprintf(stderr, "  seed %u: row %d column %d: got %.17g, want %.17g\n",
                            seed, r, c, v[r], w);
            }
        }
        CU_ASSERT_EQUAL(bad, 0);
        hda_table_free(t);
        free(text);
        free(want);
    }
}

static void test_load_refusals(void)
{
    REFUSED("", "1:1", "the table is empty, expected a header line");
    REFUSED("# only a comment\n\n", "1:1", "the table is empty");
    REFUSED("frequency [Hz], magnitude [m/N]\n# no rows\n", "1:1",
            "the table has a header but no rows of numbers");
    REFUSED("\n1.5, 2e-6\n", "2:1", "the first line holds numbers, expected a header");
    REFUSED("frequency [Hz], inf\n", "1:17", "the first line holds numbers");
    REFUSED("frequency [Hz], [m/N]\n1,2\n", "1:17", "header column 2 has no name");
    REFUSED("frequency [Hz],\n1,2\n", "1:16", "header column 2 has no name");
    REFUSED("frequency [Hz, magnitude [m/N]\n", "1:11",
            "the unit of column 'frequency' has no closing ']'");
    REFUSED("frequency (Hz], magnitude [m/N]\n", "1:11", "no closing ')'");
    REFUSED("frequency [[Hz]]\n", "1:12", "holds a bracket");
    REFUSED("f [Hz], F [m/N]\n1,2\n", "1:9", "column 'F' appears twice in the header (also "
            "column 1)");
    REFUSED("f [Hz], m [m/N]\n1, 2\n3, x2\n", "3:4", "column 'm': 'x2' is not a number");
    REFUSED("f [Hz], m [m/N]\n1, 2 m/N\n", "2:4", "the unit belongs in the header");
    REFUSED("f [Hz], m [m/N]\n1, 0x10\n", "2:4", "'0x10' is not a number");
    REFUSED("f [Hz], m [m/N]\n1,\n", "2:3", "column 'm': empty cell, expected a number");
    REFUSED("f [Hz], m [m/N]\n ,1\n", "2:2", "column 'f': empty cell");
    REFUSED("f [Hz], m [m/N]\n1, 2, 3\n", "2:6", "this row has more cells than the "
            "header's 2 columns");
    REFUSED("f [Hz], m [m/N], p [deg]\n1, 2\n", "2:5", "this row has 2 cells, the header 3 "
            "columns: column 'p' is missing");
    REFUSED("f [Hz], m [m/N]\n1, nan\n", "2:4", "column 'm': non-finite value 'nan'");
    REFUSED("f [Hz], m [m/N]\n-Inf, 1\n", "2:1", "column 'f': non-finite value '-Inf'");
    REFUSED("f [Hz], m [m/N]\n1, 1e999\n", "2:4", "non-finite value '1e999' (beyond the range");
    char longcell[200];
    memset(longcell, '1', sizeof longcell);
    memcpy(longcell, "f [Hz]\n", 7);
    longcell[sizeof longcell - 1] = '\0';
    REFUSED(longcell, "2:1", "is too long for a number");
}

static void test_column_refusals(void)
{
    const char *frf = "# header on line 2\nfrequency [Hz], magnitude [mm], phase, T [degC]\n"
                      "10, 1, 0, 20\n20, -2, 1, -300\n";
    COLUMN_REFUSED(frf, "coherence", HDA_DIM_NONE, 0, "2:1", "the header has no column "
                   "'coherence' (a plain number); its columns are 'frequency', 'magnitude', "
                   "'phase', 'T'");
    COLUMN_REFUSED(frf, "force", HDA_DIM_RECEPTANCE, 0, "2:1", "no column 'force' (a "
                   "receptance, e.g. 'force [m/N]')");
    COLUMN_REFUSED(frf, "magnitude", HDA_DIM_RECEPTANCE, 0, "2:28", "column 'magnitude': unit "
                   "'mm' is a length, expected a receptance");
    COLUMN_REFUSED(frf, "magnitude", HDA_DIM_NONE, HDA_OPTIONAL, "2:28", "column "
                   "'magnitude': unit 'mm' is a length, expected a plain number");
    COLUMN_REFUSED(frf, "phase", HDA_DIM_ANGLE, 0, "2:33", "column 'phase' has no unit, "
                   "expected an angle with its unit in the header, e.g. 'phase [rad]'");
    COLUMN_REFUSED(frf, "magnitude", HDA_DIM_LENGTH, HDA_POSITIVE, "4:5", "column "
                   "'magnitude': -2 mm, expected a positive length");
    COLUMN_REFUSED(frf, "T", HDA_DIM_TEMPERATURE, 0, "4:12", "column 'T': temperature "
                   "'-300 degC' is at or below absolute zero");
    COLUMN_REFUSED("f [Hz], m [furlong/N]\n1, 2\n", "m", HDA_DIM_RECEPTANCE, 0, "1:12",
                   "unknown unit 'furlong/N' in '1 furlong/N'; a receptance takes m/N, mm/N");
    COLUMN_REFUSED("f [Hz], m [dB re 1 mm]\n1, 2\n", "m", HDA_DIM_RECEPTANCE, 0, "1:12",
                   "unit 'mm' is a length, expected a receptance");
    COLUMN_REFUSED("f [Hz], m [dB]\n1, 2\n", "m", HDA_DIM_RECEPTANCE, 0, "1:12",
                   "column 'm': a level in dB needs its reference, e.g. 'm [dB re 1 m/N]'");
    COLUMN_REFUSED("f [Hz], m [dB re 2 m/N]\n1, 2\n", "m", HDA_DIM_RECEPTANCE, 0, "1:12",
                   "column 'm': a level in dB needs its reference");
    COLUMN_REFUSED("E [GPa]\n1e300\n", "e", HDA_DIM_PRESSURE, 0, "2:1",
                   "1e+300 GPa is beyond the range of a double in Pa");
    COLUMN_REFUSED("f [Hz]\n1\n", "f", (hda_dim)99, 0, "", "invalid dimension 99");
}

/* HDA_NONNEG lets a zero pass that HDA_POSITIVE refuses. */
static void test_column_flags_pass(void)
{
    hda_table *t = LOAD_OK("p []\n0\n1\n");
    const double *v = NULL;
    if (!t)
        return;
    CU_ASSERT_EQUAL(hda_table_column(t, "p", HDA_DIM_NONE, HDA_NONNEG, &v), HDA_OK);
    CU_ASSERT_EQUAL(hda_table_column(t, "p", HDA_DIM_NONE, HDA_POSITIVE, &v), HDA_EINPUT);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "t.csv:2:1: column 'p': 0, expected a "
                                  "positive plain number"));
    hda_table_free(t);
}

static void test_cell_error(void)
{
    hda_table *t = LOAD_OK("frequency [Hz], m [m/N]\n10, 1\n 5,2\n");
    if (!t)
        return;
    CU_ASSERT_EQUAL(hda_table_cell_error(t, 1, "Frequency", "%g Hz follows %g Hz, expected "
                                         "increasing frequencies", 5.0, 10.0), HDA_EINPUT);
    CU_ASSERT_STRING_EQUAL(hda_errmsg(), "t.csv:3:2: column 'frequency': 5 Hz follows 10 Hz, "
                           "expected increasing frequencies");
    CU_ASSERT_EQUAL(hda_table_cell_error(t, -1, "m", "too few rows"), HDA_EINPUT);
    CU_ASSERT_STRING_EQUAL(hda_errmsg(), "t.csv:1:1: column 'm': too few rows");
    hda_table_free(t);
}

static void test_files(void)
{
    char dir[] = "/tmp/hda-table.XXXXXX";
    CU_ASSERT_PTR_NOT_NULL_FATAL(mkdtemp(dir));
    char path[64], missing[64];
    snprintf(path, sizeof path, "%s/frf.csv", dir);
    snprintf(missing, sizeof missing, "%s/missing.csv", dir);
    FILE *f = fopen(path, "w");
    CU_ASSERT_PTR_NOT_NULL_FATAL(f);
    fputs("frequency [Hz], magnitude [m/N]\n10, 1e-5\n20, 2e-5\n", f);
    fclose(f);
    char nul[64];
    snprintf(nul, sizeof nul, "%s/nul.csv", dir);
    f = fopen(nul, "w");
    CU_ASSERT_PTR_NOT_NULL_FATAL(f);
    fwrite("f [Hz]\n1\n2\0\n", 1, 12, f);
    fclose(f);
    hda_table *bad = NULL;
    CU_ASSERT_EQUAL(hda_table_load(nul, &bad), HDA_EINPUT);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "nul.csv:3:2: the line holds a NUL byte"));
    unlink(nul);
    hda_table *t = NULL;
    CU_ASSERT_EQUAL(hda_table_load(path, &t), HDA_OK);
    CU_ASSERT_EQUAL(hda_table_rows(t), 2);
    CU_ASSERT_STRING_EQUAL(hda_table_file(t), path);
    hda_table_free(t);
    CU_ASSERT_EQUAL(hda_table_load(missing, &t), HDA_EINPUT);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "missing.csv': No such file or directory"));
    CU_ASSERT_EQUAL(hda_table_load(dir, &t), HDA_EINPUT);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "is a directory, expected a CSV table"));
    CU_ASSERT_EQUAL(hda_table_load("/dev/null", &t), HDA_EINPUT);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "is a character device"));
    unlink(path);
    rmdir(dir);
    hda_table_free(NULL);
    CU_ASSERT_EQUAL(hda_table_rows(NULL), 0);
}

int main(void)
{
    static const unit_test tests[] = {
        {"reads units into SI", test_reads_units_into_si},
        {"decibels and temperature", test_decibels_and_temperature},
        {"round trip, seeded", test_round_trip_seeded},
        {"load refusals", test_load_refusals},
        {"column refusals", test_column_refusals},
        {"column flags", test_column_flags_pass},
        {"cell errors for the caller's checks", test_cell_error},
        {"files", test_files},
        {NULL, NULL},
    };
    return unit_run("table", tests);
}
