/* Unit strings: every dimension's symbols, plain numbers, and each way a value
 * can be refused. */
#include <string.h>
#include "hda/hda.h"
#include "unit.h"

/* Parses text as dim and checks the SI value within a relative tolerance. */
#define PARSES(text, dim, want)                                                          \
    do {                                                                                 \
        double v_ = -12345.678;                                                          \
        char why_[256] = "";                                                             \
        int rc_ = hda_unit_parse((text), (dim), &v_, why_, sizeof why_);                 \
        if (rc_)                                                                         \
            fprintf(stderr, "  %s:%d: '%s': %s\n", __FILE__, __LINE__, (text), why_);     \
        CU_ASSERT_EQUAL(rc_, HDA_OK);                                                    \
        UNIT_REL(v_, (want), 1e-12);                                                     \
    } while (0)

/* Checks that text is refused as dim with a reason containing want, and that
 * the value is left alone and the reason also reaches hda_errmsg(). */
static void refuses(const char *text, hda_dim dim, const char *want, int line)
{
    double v = -12345.678;
    char why[256] = "";
    int rc = hda_unit_parse(text, dim, &v, why, sizeof why);
    CU_ASSERT_EQUAL(rc, HDA_EINPUT);
    CU_ASSERT_EQUAL(v, -12345.678);
    if (!strstr(why, want) || strcmp(why, hda_errmsg()) != 0)
        fprintf(stderr, "  test_units.c:%d: '%s': reason \"%s\", want \"%s\"\n", line,
                text ? text : "(null)", why, want);
    CU_ASSERT_PTR_NOT_NULL(strstr(why, want));
    CU_ASSERT_STRING_EQUAL(why, hda_errmsg());
}
#define REFUSES(text, dim, want) refuses((text), (dim), (want), __LINE__)

static void test_length(void)
{
    PARSES("286.8 mm", HDA_DIM_LENGTH, 0.2868);
    PARSES("286.8mm", HDA_DIM_LENGTH, 0.2868);
    PARSES("0.2868", HDA_DIM_LENGTH, 0.2868);
    PARSES("1.5 m", HDA_DIM_LENGTH, 1.5);
    PARSES("3.81 cm", HDA_DIM_LENGTH, 0.0381);
    PARSES("254 um", HDA_DIM_LENGTH, 254e-6);
    PARSES("254 \u00B5m", HDA_DIM_LENGTH, 254e-6);
    PARSES("254 \u03BCm", HDA_DIM_LENGTH, 254e-6);
    PARSES("2 in", HDA_DIM_LENGTH, 0.0508);
    PARSES("  .5 mm  ", HDA_DIM_LENGTH, 0.5e-3);
    PARSES("5. mm", HDA_DIM_LENGTH, 5e-3);
    PARSES("+2.5e-3 m", HDA_DIM_LENGTH, 2.5e-3);
    PARSES("-1E2 mm", HDA_DIM_LENGTH, -0.1);
}

static void test_pressure_density(void)
{
    PARSES("70 GPa", HDA_DIM_PRESSURE, 70e9);
    PARSES("0.69 MPa", HDA_DIM_PRESSURE, 0.69e6);
    PARSES("800 kPa", HDA_DIM_PRESSURE, 8e5);
    PARSES("1.72688e4 Pa", HDA_DIM_PRESSURE, 1.72688e4);
    PARSES("10 psi", HDA_DIM_PRESSURE, 68947.57293168361);
    PARSES("2.7 g/cm^3", HDA_DIM_DENSITY, 2700);
    PARSES("2.7 g/cm3", HDA_DIM_DENSITY, 2700);
    PARSES("7850 kg/m^3", HDA_DIM_DENSITY, 7850);
    PARSES("968 kg/m3", HDA_DIM_DENSITY, 968);
    PARSES("968", HDA_DIM_DENSITY, 968);
}

static void test_temperature(void)
{
    PARSES("20 degC", HDA_DIM_TEMPERATURE, 293.15);
    PARSES("20degC", HDA_DIM_TEMPERATURE, 293.15);
    PARSES("20 \u00B0C", HDA_DIM_TEMPERATURE, 293.15);
    PARSES("-10 degC", HDA_DIM_TEMPERATURE, 263.15);
    PARSES("68 degF", HDA_DIM_TEMPERATURE, 293.15);
    PARSES("-40 degF", HDA_DIM_TEMPERATURE, 233.15);
    PARSES("300 K", HDA_DIM_TEMPERATURE, 300);
    PARSES("20 K", HDA_DIM_TEMPERATURE, 20);
    PARSES("293.15", HDA_DIM_TEMPERATURE, 293.15);
    PARSES("150", HDA_DIM_TEMPERATURE, 150);
}

static void test_plain_temperature_hint(void)
{
    REFUSES("20", HDA_DIM_TEMPERATURE, "write e.g. \"20 degC\"");
    REFUSES("149.9", HDA_DIM_TEMPERATURE, "almost surely meant in degrees Celsius");
    REFUSES("-5", HDA_DIM_TEMPERATURE, "\"-5 degC\"");
    REFUSES("-300 degC", HDA_DIM_TEMPERATURE, "at or below absolute zero");
    REFUSES("0 K", HDA_DIM_TEMPERATURE, "at or below absolute zero");
}

static void test_frequency_time(void)
{
    PARSES("23.8 Hz", HDA_DIM_FREQUENCY, 23.8);
    PARSES("2 kHz", HDA_DIM_FREQUENCY, 2000);
    PARSES("1.5 MHz", HDA_DIM_FREQUENCY, 1.5e6);
    PARSES("6.283185307179586 rad/s", HDA_DIM_FREQUENCY, 1.0);
    PARSES("8.230e-9 s", HDA_DIM_TIME, 8.23e-9);
    PARSES("2.5 ms", HDA_DIM_TIME, 2.5e-3);
    PARSES("3 us", HDA_DIM_TIME, 3e-6);
    PARSES("3 \u00B5s", HDA_DIM_TIME, 3e-6);
    PARSES("7 ns", HDA_DIM_TIME, 7e-9);
}

static void test_electrical(void)
{
    PARSES("90 nF", HDA_DIM_CAPACITANCE, 90e-9);
    PARSES("1.2 uF", HDA_DIM_CAPACITANCE, 1.2e-6);
    PARSES("1.2 \u00B5F", HDA_DIM_CAPACITANCE, 1.2e-6);
    PARSES("470 pF", HDA_DIM_CAPACITANCE, 470e-12);
    PARSES("1e-7 F", HDA_DIM_CAPACITANCE, 1e-7);
    PARSES("100 V", HDA_DIM_VOLTAGE, 100);
    PARSES("1.5 kV", HDA_DIM_VOLTAGE, 1500);
    PARSES("250 mV", HDA_DIM_VOLTAGE, 0.25);
    PARSES("23.7 N/m", HDA_DIM_STIFFNESS, 23.7);
    PARSES("2.5 N/mm", HDA_DIM_STIFFNESS, 2500);
    PARSES("1.2 kN/m", HDA_DIM_STIFFNESS, 1200);
    PARSES("3 kN/mm", HDA_DIM_STIFFNESS, 3e6);
    PARSES("0.4 N*s/m", HDA_DIM_DAMPING, 0.4);
    PARSES("0.4 Ns/m", HDA_DIM_DAMPING, 0.4);
    PARSES("0.4 N\u00B7s/m", HDA_DIM_DAMPING, 0.4);
    PARSES("0.4 kg/s", HDA_DIM_DAMPING, 0.4);
    REFUSES("23.7 N/m", HDA_DIM_DAMPING, "damping coefficient");
    REFUSES("0.4 N*s/m", HDA_DIM_STIFFNESS, "stiffness");
    PARSES("50 mA", HDA_DIM_CURRENT, 0.05);
    PARSES("1.1 A", HDA_DIM_CURRENT, 1.1);
}

static void test_mass(void)
{
    PARSES("8 g", HDA_DIM_MASS, 8e-3);
    PARSES("350 mg", HDA_DIM_MASS, 350e-6);
    PARSES("0.062 kg", HDA_DIM_MASS, 0.062);
    PARSES("0.83 kg/m^2", HDA_DIM_AREAL_DENSITY, 0.83);
    PARSES("0.83 kg/m2", HDA_DIM_AREAL_DENSITY, 0.83);
    PARSES("830 g/m^2", HDA_DIM_AREAL_DENSITY, 0.83);
    PARSES("830 g/m2", HDA_DIM_AREAL_DENSITY, 0.83);
}

static void test_piezo_constants(void)
{
    PARSES("-180 pC/N", HDA_DIM_CHARGE_PER_FORCE, -180e-12);
    PARSES("-180 pm/V", HDA_DIM_CHARGE_PER_FORCE, -180e-12);
    PARSES("-1.71e-10 C/N", HDA_DIM_CHARGE_PER_FORCE, -1.71e-10);
    PARSES("-1.71e-10 m/V", HDA_DIM_CHARGE_PER_FORCE, -1.71e-10);
    PARSES("16.1e-12 m^2/N", HDA_DIM_COMPLIANCE, 16.1e-12);
    PARSES("16.4e-12 m2/N", HDA_DIM_COMPLIANCE, 16.4e-12);
    PARSES("-11.3e-3 V*m/N", HDA_DIM_FIELD_PER_STRESS, -11.3e-3);
    PARSES("-11.3e-3 Vm/N", HDA_DIM_FIELD_PER_STRESS, -11.3e-3);
    PARSES("-11.3e-3 V\u00B7m/N", HDA_DIM_FIELD_PER_STRESS, -11.3e-3);
    PARSES("-11.3 mV*m/N", HDA_DIM_FIELD_PER_STRESS, -11.3e-3);
}

static void test_plain_numbers(void)
{
    PARSES("0.35", HDA_DIM_NONE, 0.35);
    PARSES("1e-4", HDA_DIM_NONE, 1e-4);
    PARSES("-3", HDA_DIM_NONE, -3);
    PARSES("90e-9", HDA_DIM_CAPACITANCE, 90e-9);
}

/* A measured FRF's magnitude and phase (hda frf --measured). */
static void test_receptance_angle(void)
{
    PARSES("2.385e-5 m/N", HDA_DIM_RECEPTANCE, 2.385e-5);
    PARSES("2.385 mm/N", HDA_DIM_RECEPTANCE, 2.385e-3);
    PARSES("2.385 um/N", HDA_DIM_RECEPTANCE, 2.385e-6);
    PARSES("2.385 \u00B5m/N", HDA_DIM_RECEPTANCE, 2.385e-6);
    PARSES("2.385 \u03BCm/N", HDA_DIM_RECEPTANCE, 2.385e-6);
    PARSES("2.385 nm/N", HDA_DIM_RECEPTANCE, 2.385e-9);
    PARSES("-90 deg", HDA_DIM_ANGLE, -1.5707963267948966);
    PARSES("180 \u00B0", HDA_DIM_ANGLE, 3.14159265358979323846);
    PARSES("2.385 rad", HDA_DIM_ANGLE, 2.385);
    REFUSES("2 m/V", HDA_DIM_RECEPTANCE, "unit 'm/V' is a charge per force, expected a receptance");
    REFUSES("2 m/N", HDA_DIM_COMPLIANCE, "unit 'm/N' is a receptance, expected a compliance");
    REFUSES("2 rad/s", HDA_DIM_ANGLE, "unit 'rad/s' is a frequency, expected an angle");
    REFUSES("2 M/N", HDA_DIM_RECEPTANCE, "did you mean 'm/N'");
    REFUSES("2 grad", HDA_DIM_ANGLE, "an angle takes rad, deg");
    char buf[64];
    CU_ASSERT_STRING_EQUAL(hda_unit_format(2.385e-6, HDA_DIM_RECEPTANCE, buf, sizeof buf),
                           "2.385 um/N");
    CU_ASSERT_STRING_EQUAL(hda_unit_format(3.14159265358979323846 / 4, HDA_DIM_ANGLE, buf,
                                           sizeof buf), "45 deg");
}

static void test_wrong_dimension(void)
{
    REFUSES("286.8 mm", HDA_DIM_FREQUENCY, "unit 'mm' is a length, expected a frequency");
    REFUSES("3 MPa", HDA_DIM_LENGTH, "unit 'MPa' is a pressure, expected a length");
    REFUSES("8 g", HDA_DIM_AREAL_DENSITY, "unit 'g' is a mass, expected an areal density");
    REFUSES("20 degC", HDA_DIM_TIME, "unit 'degC' is a temperature, expected a time");
    REFUSES("2 mm", HDA_DIM_NONE, "unit 'mm' is a length, expected a plain number");
    REFUSES("-180 pC/N", HDA_DIM_COMPLIANCE,
            "unit 'pC/N' is a charge per force, expected a compliance");
}

static void test_bad_text(void)
{
    REFUSES("5 furlongs", HDA_DIM_LENGTH, "unknown unit 'furlongs' in '5 furlongs'");
    REFUSES("5 furlongs", HDA_DIM_LENGTH, "a length takes m, mm, cm, um");
    REFUSES("2 khz", HDA_DIM_FREQUENCY, "did you mean 'kHz'?");
    REFUSES("2 mhz", HDA_DIM_FREQUENCY, "unknown unit 'mhz'");
    REFUSES("5 %", HDA_DIM_NONE, "unknown unit '%' in '5 %', expected a plain number");
    REFUSES("5 mm x", HDA_DIM_LENGTH, "unexpected text 'mm x' after the number");
    REFUSES("5 mm 3", HDA_DIM_LENGTH, "unexpected text");
    REFUSES("", HDA_DIM_LENGTH, "empty value, expected a length");
    REFUSES("   ", HDA_DIM_LENGTH, "empty value");
    REFUSES(NULL, HDA_DIM_LENGTH, "no value given");
    REFUSES("mm", HDA_DIM_LENGTH, "'mm' is not a number, expected a length (e.g. '2 m')");
    REFUSES("abc", HDA_DIM_NONE, "'abc' is not a number, expected a plain number");
    REFUSES("nan", HDA_DIM_NONE, "not a number");
    REFUSES("NaN", HDA_DIM_LENGTH, "not a number");
    REFUSES("inf", HDA_DIM_PRESSURE, "not a number");
    REFUSES("-inf", HDA_DIM_PRESSURE, "not a number");
    REFUSES("1e999 Pa", HDA_DIM_PRESSURE, "out of range");
    REFUSES("0x10", HDA_DIM_NONE, "unknown unit 'x10'");
    REFUSES("1,5 mm", HDA_DIM_LENGTH, "unexpected text ',5 mm'");
}

static void test_no_reason_buffer(void)
{
    double v = 1;
    CU_ASSERT_EQUAL(hda_unit_parse("2 Hz", HDA_DIM_LENGTH, &v, NULL, 0), HDA_EINPUT);
    CU_ASSERT_EQUAL(v, 1);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "is a frequency, expected a length"));
    char tiny[8];
    CU_ASSERT_EQUAL(hda_unit_parse("2 Hz", HDA_DIM_LENGTH, &v, tiny, sizeof tiny), HDA_EINPUT);
    CU_ASSERT_STRING_EQUAL(tiny, "unit 'H");
    CU_ASSERT_EQUAL(hda_unit_parse("2 Hz", (hda_dim)99, &v, NULL, 0), HDA_EINPUT);
}

static void test_dim_names(void)
{
    CU_ASSERT_STRING_EQUAL(hda_dim_unit(HDA_DIM_LENGTH), "m");
    CU_ASSERT_STRING_EQUAL(hda_dim_unit(HDA_DIM_PRESSURE), "Pa");
    CU_ASSERT_STRING_EQUAL(hda_dim_unit(HDA_DIM_TEMPERATURE), "K");
    CU_ASSERT_STRING_EQUAL(hda_dim_unit(HDA_DIM_COMPLIANCE), "m^2/N");
    CU_ASSERT_STRING_EQUAL(hda_dim_unit(HDA_DIM_NONE), "");
    CU_ASSERT_STRING_EQUAL(hda_dim_name(HDA_DIM_LENGTH), "length");
    CU_ASSERT_STRING_EQUAL(hda_dim_name(HDA_DIM_FREQUENCY), "frequency");
    CU_ASSERT_STRING_EQUAL(hda_dim_name(HDA_DIM_AREAL_DENSITY), "areal density");
    CU_ASSERT_STRING_EQUAL(hda_dim_unit(HDA_DIM_COUNT_), "?");
    CU_ASSERT_STRING_EQUAL(hda_dim_name((hda_dim)-1), "unknown dimension");
    for (int d = 0; d < HDA_DIM_COUNT_; d++) {
        CU_ASSERT_PTR_NOT_NULL(hda_dim_unit((hda_dim)d));
        CU_ASSERT(strlen(hda_dim_name((hda_dim)d)) > 0);
    }
}

/* Every dimension's SI unit symbol parses as exactly 1 of itself. */
static void test_si_symbols_round_trip(void)
{
    for (int d = 1; d < HDA_DIM_COUNT_; d++) {
        char text[64];
        snprintf(text, sizeof text, "2.385 %s", hda_dim_unit((hda_dim)d));
        double v = 0;
        CU_ASSERT_EQUAL(hda_unit_parse(text, (hda_dim)d, &v, NULL, 0), HDA_OK);
        CU_ASSERT_DOUBLE_EQUAL(v, 2.385, 1e-15);
    }
}

/* The nearest word: typos (a change, an insertion, a deletion, two letters
 * swapped) within a third of the word's length are found; far words and
 * near ties resolve as documented; and a unit typo gets the hint. */
static void test_suggest(void)
{
    static const char *const cmds[] = {"design", "recommend", "verify", "analyze", "modes",
                                       "frf", "plugins", "plot", "optimize", "sweep", "rules"};
    const int n = (int)(sizeof cmds / sizeof cmds[0]);
    static const struct {
        const char *word, *want;
    } cases[] = {
        {"desing", "design"},  {"desgn", "design"},    {"verfy", "verify"},
        {"analyse", "analyze"}, {"mode", "modes"},      {"plugin", "plugins"},
        {"swep", "sweep"},     {"optimise", "optimize"}, {"design", "design"},
        {"xyz", NULL},         {"", NULL},             {"completelyunrelated", NULL},
        {"fr", "frf"},         {"plto", "plot"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const char *got = hda_suggest(cases[i].word, cmds, n);
        const int same = got && cases[i].want ? !strcmp(got, cases[i].want) : got == cases[i].want;
        if (!same)
            fprintf(stderr, "  test_units.c: hda_suggest(\"%s\") = %s, want %s\n", cases[i].word,
                    got ? got : "NULL", cases[i].want ? cases[i].want : "NULL");
        CU_ASSERT(same);
    }
    /* A word longer than the distance table is far from everything. */
    char longword[100];
    memset(longword, 'a', sizeof longword - 1);
    longword[sizeof longword - 1] = '\0';
    CU_ASSERT_PTR_NULL(hda_suggest(longword, cmds, n));
    CU_ASSERT_PTR_NULL(hda_suggest("design", cmds, 0));
    REFUSES("5 mmm", HDA_DIM_LENGTH, "(did you mean 'mm'?)");
    REFUSES("5 furlongs", HDA_DIM_LENGTH, "um");
}

int main(void)
{
    static const unit_test tests[] = {
        {"length", test_length},
        {"pressure and density", test_pressure_density},
        {"temperature", test_temperature},
        {"plain temperature hint", test_plain_temperature_hint},
        {"frequency and time", test_frequency_time},
        {"electrical", test_electrical},
        {"mass and areal density", test_mass},
        {"piezo constants", test_piezo_constants},
        {"receptance and angle", test_receptance_angle},
        {"plain numbers are SI", test_plain_numbers},
        {"wrong dimension", test_wrong_dimension},
        {"bad text", test_bad_text},
        {"no reason buffer", test_no_reason_buffer},
        {"dimension names", test_dim_names},
        {"SI symbols round trip", test_si_symbols_round_trip},
        {"nearest word", test_suggest},
        {NULL, NULL},
    };
    return unit_run("units", tests);
}
