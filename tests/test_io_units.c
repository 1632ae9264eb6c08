/* test_io_units.c — every unit against its definition, weights with a given
 * g, and each class of bad input with the content of its message.
 *
 * Expected values are computed here from the exact definitions (NIST SP 811:
 * lb = 0.45359237 kg, ft = 0.3048 m, in = 0.0254 m, mph = 0.44704 m/s,
 * lbf = lb x 9.80665 m/s^2), never taken from the parser. */
#include "support/testutil.h"

#include <math.h>
#include <string.h>

#include "crashpulse/units.h"

#define LB 0.45359237
#define GN 9.80665
#define FT 0.3048
#define IN 0.0254

typedef struct unit_case {
    const char *text;
    cp_dim dim;
    double g;
    double want;
} unit_case;

static void test_every_unit(void **state)
{
    (void)state;
    const double g = 9.81; /* not g_n, so that lbf and weights are told apart */
    const unit_case cases[] = {
        /* bare numbers are SI */
        {"1287", CP_DIM_MASS, g, 1287.0},
        {"  1.08 ", CP_DIM_SPEED, g, 1.08},
        {"0.35", CP_DIM_NONE, g, 0.35},
        {"-0.57", CP_DIM_SPEED, g, -0.57},
        {"+2.5e-3", CP_DIM_TIME, g, 2.5e-3},
        {".5", CP_DIM_NONE, g, 0.5},
        {"5.", CP_DIM_NONE, g, 5.0},
        {"1E3", CP_DIM_NONE, g, 1000.0},
        {"\xe2\x88\x92" "0.33 m/s", CP_DIM_SPEED, g, -0.33}, /* U+2212 minus */
        /* mass */
        {"1287 kg", CP_DIM_MASS, g, 1287.0},
        {"2837 lb", CP_DIM_MASS, g, 2837 * LB},
        {"2837 lbm", CP_DIM_MASS, g, 2837 * LB},
        {"2837lbs", CP_DIM_MASS, g, 2837 * LB},
        /* weights for a mass: m = W / g with the g given */
        {"12.6 kN", CP_DIM_MASS, g, 12600.0 / g},
        {"12600 N", CP_DIM_MASS, g, 12600.0 / g},
        {"2837 lbf", CP_DIM_MASS, g, 2837 * LB * GN / g},
        {"16.1 kN", CP_DIM_MASS, 9.80665, 16100.0 / 9.80665},
        /* force */
        {"3 N", CP_DIM_FORCE, g, 3.0},
        {"16.1 kN", CP_DIM_FORCE, g, 16100.0},
        {"3610 lbf", CP_DIM_FORCE, g, 3610 * LB * GN},
        /* speed */
        {"1.08 m/s", CP_DIM_SPEED, g, 1.08},
        {"3.9 km/h", CP_DIM_SPEED, g, 3.9 * 1000.0 / 3600.0},
        {"3.9 km/hr", CP_DIM_SPEED, g, 3.9 * 1000.0 / 3600.0},
        {"3.9 kph", CP_DIM_SPEED, g, 3.9 * 1000.0 / 3600.0},
        {"2.41 mph", CP_DIM_SPEED, g, 2.41 * 5280 * FT / 3600.0},
        {"15 ft/s", CP_DIM_SPEED, g, 15 * FT},
        /* length */
        {"2 m", CP_DIM_LENGTH, g, 2.0},
        {"25 mm", CP_DIM_LENGTH, g, 0.025},
        {"2.5 cm", CP_DIM_LENGTH, g, 0.025},
        {"3 in", CP_DIM_LENGTH, g, 3 * IN},
        {"3 ft", CP_DIM_LENGTH, g, 3 * FT},
        /* time */
        {"0.186 s", CP_DIM_TIME, g, 0.186},
        {"186 ms", CP_DIM_TIME, g, 0.186},
        {"186ms", CP_DIM_TIME, g, 0.186},
        /* acceleration: "g" uses the g given */
        {"3.14 m/s^2", CP_DIM_ACCEL, g, 3.14},
        {"3.14 m/s2", CP_DIM_ACCEL, g, 3.14},
        {"3.14 m/s\xc2\xb2", CP_DIM_ACCEL, g, 3.14},
        {"-0.5 g", CP_DIM_ACCEL, g, -0.5 * g},
        {"10 ft/s^2", CP_DIM_ACCEL, g, 10 * FT},
        /* stiffness */
        {"73000 N/m", CP_DIM_STIFFNESS, g, 73000.0},
        {"73 kN/m", CP_DIM_STIFFNESS, g, 73000.0},
        {"73 N/mm", CP_DIM_STIFFNESS, g, 73000.0},
        {"5000 lb/ft", CP_DIM_STIFFNESS, g, 5000 * LB * GN / FT},
        {"5000 lbf/ft", CP_DIM_STIFFNESS, g, 5000 * LB * GN / FT},
        {"417 lbf/in", CP_DIM_STIFFNESS, g, 417 * LB * GN / IN},
        {"417 lb/in", CP_DIM_STIFFNESS, g, 417 * LB * GN / IN},
        /* damping, every spelling */
        {"96000 N\xc2\xb7s/m\xc2\xb2", CP_DIM_DAMPING, g, 96000.0},
        {"96000 N s/m^2", CP_DIM_DAMPING, g, 96000.0},
        {"96000 N*s/m2", CP_DIM_DAMPING, g, 96000.0},
        {"96 kN\xc2\xb7s/m\xc2\xb2", CP_DIM_DAMPING, g, 96000.0},
        {"96 kN-s/m^2", CP_DIM_DAMPING, g, 96000.0},
        {"96 kN s / m^2", CP_DIM_DAMPING, g, 96000.0},
        {"2000 lb\xc2\xb7s/ft\xc2\xb2", CP_DIM_DAMPING, g, 2000 * LB * GN / (FT * FT)},
        {"2000 lb-s/ft^2", CP_DIM_DAMPING, g, 2000 * LB * GN / (FT * FT)},
        {"2000 lbf*s/ft^2", CP_DIM_DAMPING, g, 2000 * LB * GN / (FT * FT)},
        /* impulse */
        {"950 N\xc2\xb7s", CP_DIM_IMPULSE, g, 950.0},
        {"950 N-s", CP_DIM_IMPULSE, g, 950.0},
        {"0.95 kN-s", CP_DIM_IMPULSE, g, 950.0},
        {"213 lb-s", CP_DIM_IMPULSE, g, 213 * LB * GN},
        {"213 lb\xc2\xb7s", CP_DIM_IMPULSE, g, 213 * LB * GN},
        /* energy */
        {"12 J", CP_DIM_ENERGY, g, 12.0},
        {"1.2 kJ", CP_DIM_ENERGY, g, 1200.0},
        {"10 ft-lbf", CP_DIM_ENERGY, g, 10 * FT * LB * GN},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        double v = NAN;
        cp_error err;
        cp_error_clear(&err);
        cp_status st = cp_units_parse(cases[i].text, cases[i].dim, cases[i].g, &v, &err);
        if (st != CP_OK)
            fail_msg("\"%s\": %s", cases[i].text, err.msg);
        assert_rel(v, cases[i].want, 1e-14);
    }
}

static void test_factor(void **state)
{
    (void)state;
    double f = 0.0;
    assert_int_equal(cp_units_factor("km/h", CP_DIM_SPEED, GN, &f, NULL), CP_OK);
    assert_rel(f, 1.0 / 3.6, 1e-15);
    assert_int_equal(cp_units_factor("kN\xc2\xb7s/m\xc2\xb2", CP_DIM_DAMPING, GN, &f, NULL),
                     CP_OK);
    assert_rel(f, 1000.0, 1e-15);
    assert_int_equal(cp_units_factor("lb/ft", CP_DIM_STIFFNESS, GN, &f, NULL), CP_OK);
    assert_rel(f, LB * GN / FT, 1e-15);
    assert_int_equal(cp_units_factor("g", CP_DIM_ACCEL, 9.81, &f, NULL), CP_OK);
    assert_rel(f, 9.81, 1e-15);
    assert_int_equal(cp_units_factor("kN", CP_DIM_MASS, 9.81, &f, NULL), CP_OK);
    assert_rel(f, 1000.0 / 9.81, 1e-15);
    cp_error err;
    assert_int_equal(cp_units_factor("mph", CP_DIM_TIME, GN, &f, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "found a speed mph"));
    assert_int_equal(cp_units_factor("furlong", CP_DIM_LENGTH, GN, &f, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "unknown unit 'furlong'"));
}

typedef struct bad_case {
    const char *text;
    cp_dim dim;
    const char *want[3]; /* substrings the message must contain */
} bad_case;

static void test_errors(void **state)
{
    (void)state;
    const bad_case cases[] = {
        {"abc", CP_DIM_SPEED, {"expected a number", "\"abc\"", "speed"}},
        {"", CP_DIM_MASS, {"expected a number", "mass", NULL}},
        {"5 furlongs", CP_DIM_LENGTH, {"unknown unit 'furlongs'", "a length (m, mm", NULL}},
        {"3 m/s", CP_DIM_MASS,
         {"expected a mass (kg, lb) or weight (N, kN, lbf)", "found a speed m/s", NULL}},
        {"3 kg", CP_DIM_FORCE, {"expected a force", "found a mass kg", NULL}},
        {"73 kN/m", CP_DIM_DAMPING, {"expected a damping coefficient", "found a stiffness", NULL}},
        {"0.2 s", CP_DIM_NONE, {"expected a plain number", "found a time s", NULL}},
        {"nan", CP_DIM_SPEED, {"finite", "NaN", NULL}},
        {"-inf m/s", CP_DIM_SPEED, {"finite", "\"-inf m/s\"", NULL}},
        {"Infinity", CP_DIM_NONE, {"finite", NULL, NULL}},
        {"1e999", CP_DIM_NONE, {"out of range", NULL, NULL}},
        {"1e308 kN", CP_DIM_FORCE, {"out of range", NULL, NULL}},
        {"5 kg extra", CP_DIM_MASS, {"unexpected text 'extra'", "\"5 kg\"", NULL}},
        {"5 5", CP_DIM_MASS, {"unexpected text '5'", NULL, NULL}},
        {"0.35x", CP_DIM_NONE, {"unexpected text 'x'", NULL, NULL}},
        {"1,08", CP_DIM_SPEED, {"unknown unit ',08'", NULL, NULL}},
        {"--1", CP_DIM_NONE, {"expected a number", NULL, NULL}},
        {"0x10", CP_DIM_NONE, {"unexpected text 'x10'", NULL, NULL}},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        double v = 42.0;
        cp_error err;
        cp_error_clear(&err);
        cp_status st = cp_units_parse(cases[i].text, cases[i].dim, GN, &v, &err);
        if (st != CP_ERR_INPUT)
            fail_msg("\"%s\": expected an input error, got status %d", cases[i].text, (int)st);
        assert_true(v == 42.0); /* output untouched on failure */
        for (int k = 0; k < 3 && cases[i].want[k]; k++)
            if (!strstr(err.msg, cases[i].want[k]))
                fail_msg("\"%s\": message \"%s\" lacks \"%s\"", cases[i].text, err.msg,
                         cases[i].want[k]);
    }
}

static void test_weight_needs_g(void **state)
{
    (void)state;
    double v;
    cp_error err;
    assert_int_equal(cp_units_parse("12.6 kN", CP_DIM_MASS, 0.0, &v, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "gravity"));
    assert_int_equal(cp_units_parse("1 g", CP_DIM_ACCEL, NAN, &v, &err), CP_ERR_INPUT);
    /* A mass in kg does not need g at all. */
    assert_int_equal(cp_units_parse("1287 kg", CP_DIM_MASS, NAN, &v, &err), CP_OK);
    assert_rel(v, 1287.0, 0.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_every_unit),
        cmocka_unit_test(test_factor),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_weight_needs_g),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
