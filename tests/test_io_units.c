/* test_io_units.c — every unit and spelling against its definition, weights
 * with a given g, which spellings are read in any case and which are not,
 * each class of bad input with the content of its message (suggestions
 * included), and the US customary output units.
 *
 * Expected values are computed here from the exact definitions (NIST SP 811:
 * lb = 0.45359237 kg, ft = 0.3048 m, in = 0.0254 m, mile = 1609.344 m,
 * lbf = lb x 9.80665 m/s^2, km/h = 1/3.6 m/s), never taken from the parser. */
#include "support/testutil.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "crashpulse/case.h"
#include "crashpulse/caseio.h"
#include "crashpulse/units.h"

#define LB 0.45359237
#define GN 9.80665
#define FT 0.3048
#define IN 0.0254
#define MILE 1609.344
#define LBF (LB * GN)
#define KMH (1.0 / 3.6)

typedef struct unit_case {
    const char *text;
    cp_dim dim;
    double g;
    double want;
} unit_case;

/* Each case parses to its value, to rel relative error. */
static void check_units(const unit_case *cases, size_t n, double rel)
{
    for (size_t i = 0; i < n; i++) {
        double v = (double)NAN;
        cp_error err;
        cp_error_clear(&err);
        cp_status st = cp_units_parse(cases[i].text, cases[i].dim, cases[i].g, &v, &err);
        if (st != CP_OK)
            fail_msg("\"%s\": %s", cases[i].text, err.msg);
        double tol = cases[i].want == 0.0 ? rel : rel * fabs(cases[i].want);
        if (!(fabs(v - cases[i].want) <= tol))
            fail_msg("\"%s\": got %.17g, want %.17g", cases[i].text, v, cases[i].want);
    }
}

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
    check_units(cases, sizeof cases / sizeof cases[0], 1e-14);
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

/* Each case is an input error whose message has every wanted substring and
 * none of the unwanted one (when given); the output is left untouched. */
static void check_refused_but(const bad_case *cases, size_t n, const char *unwanted)
{
    for (size_t i = 0; i < n; i++) {
        double v = 42.0;
        cp_error err;
        cp_error_clear(&err);
        cp_status st = cp_units_parse(cases[i].text, cases[i].dim, GN, &v, &err);
        if (st != CP_ERR_INPUT)
            fail_msg("\"%s\": expected an input error, got status %d (value %.17g)",
                     cases[i].text, (int)st, v);
        assert_true(v == 42.0); /* output untouched on failure */
        for (int k = 0; k < 3 && cases[i].want[k]; k++)
            if (!strstr(err.msg, cases[i].want[k]))
                fail_msg("\"%s\": message \"%s\" lacks \"%s\"", cases[i].text, err.msg,
                         cases[i].want[k]);
        if (unwanted && strstr(err.msg, unwanted))
            fail_msg("\"%s\": message \"%s\" has \"%s\"", cases[i].text, err.msg, unwanted);
    }
}

static void check_refused(const bad_case *cases, size_t n)
{
    check_refused_but(cases, n, NULL);
}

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
    check_refused(cases, sizeof cases / sizeof cases[0]);
}

static void test_weight_needs_g(void **state)
{
    (void)state;
    double v;
    cp_error err;
    assert_int_equal(cp_units_parse("12.6 kN", CP_DIM_MASS, 0.0, &v, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "gravity"));
    assert_int_equal(cp_units_parse("1 g", CP_DIM_ACCEL, (double)NAN, &v, &err), CP_ERR_INPUT);
    /* A mass in kg does not need g at all. */
    assert_int_equal(cp_units_parse("1287 kg", CP_DIM_MASS, (double)NAN, &v, &err), CP_OK);
    assert_rel(v, 1287.0, 0.0);
}

/* The spellings US users write, each against its definition. */
static void test_us_spellings(void **state)
{
    (void)state;
    const double g = 9.81; /* not g_n: "g" and weights use it, lbf does not */
    const unit_case cases[] = {
        /* speed */
        {"3.9 kmh", CP_DIM_SPEED, g, 3.9 * KMH},
        {"3.9 kph", CP_DIM_SPEED, g, 3.9 * KMH},
        {"3.9 km/hr", CP_DIM_SPEED, g, 3.9 * KMH},
        {"3.9 km/h", CP_DIM_SPEED, g, 3.9 * KMH},
        {"2.41 mph", CP_DIM_SPEED, g, 2.41 * MILE / 3600.0},
        {"15 fps", CP_DIM_SPEED, g, 15 * FT},
        {"15 ft/sec", CP_DIM_SPEED, g, 15 * FT},
        {"15 ft/secs", CP_DIM_SPEED, g, 15 * FT},
        {"1.1 m/sec", CP_DIM_SPEED, g, 1.1},
        /* acceleration */
        {"10 ft/s/s", CP_DIM_ACCEL, g, 10 * FT},
        {"10 ft/s\xc2\xb2", CP_DIM_ACCEL, g, 10 * FT},
        {"10 ft/sec^2", CP_DIM_ACCEL, g, 10 * FT},
        {"10 ft/sec2", CP_DIM_ACCEL, g, 10 * FT},
        {"10 ft/sec/sec", CP_DIM_ACCEL, g, 10 * FT},
        {"3 m/s/s", CP_DIM_ACCEL, g, 3.0},
        {"3 m/sec^2", CP_DIM_ACCEL, g, 3.0},
        {"2.5 g's", CP_DIM_ACCEL, g, 2.5 * g},
        {"2.5 G's", CP_DIM_ACCEL, g, 2.5 * g},
        {"2.5 g\xe2\x80\x99s", CP_DIM_ACCEL, g, 2.5 * g}, /* typographic apostrophe */
        {"2.5 gs", CP_DIM_ACCEL, g, 2.5 * g},
        {"2.5 Gs", CP_DIM_ACCEL, g, 2.5 * g},
        {"-0.5 G", CP_DIM_ACCEL, g, -0.5 * g},
        /* time */
        {"0.2 sec", CP_DIM_TIME, g, 0.2},
        {"0.2 secs", CP_DIM_TIME, g, 0.2},
        {"186 msec", CP_DIM_TIME, g, 0.186},
        /* mass: lbs is a pound mass, whatever g is */
        {"4100 lbs", CP_DIM_MASS, g, 4100 * LB},
        {"4100 lb", CP_DIM_MASS, g, 4100 * LB},
        /* force (a weight): lbs and lb are pounds-force */
        {"4100 lbs", CP_DIM_FORCE, g, 4100 * LBF},
        {"4100 lb", CP_DIM_FORCE, g, 4100 * LBF},
        {"4100 lbf", CP_DIM_FORCE, g, 4100 * LBF},
        /* stiffness */
        {"417 lbs/in", CP_DIM_STIFFNESS, g, 417 * LBF / (FT / 12)},
        {"5000 lbs/ft", CP_DIM_STIFFNESS, g, 5000 * LBF / FT},
        /* damping */
        {"2000 lbf-sec/ft^2", CP_DIM_DAMPING, g, 2000 * LBF / (FT * FT)},
        {"2000 lb-sec/ft^2", CP_DIM_DAMPING, g, 2000 * LBF / (FT * FT)},
        {"2000 lbs-sec/ft2", CP_DIM_DAMPING, g, 2000 * LBF / (FT * FT)},
        {"2000 lb-sec/ft/ft", CP_DIM_DAMPING, g, 2000 * LBF / (FT * FT)},
        {"96000 N-sec/m^2", CP_DIM_DAMPING, g, 96000.0},
        /* impulse and energy */
        {"213 lb-sec", CP_DIM_IMPULSE, g, 213 * LBF},
        {"213 lbs-sec", CP_DIM_IMPULSE, g, 213 * LBF},
        {"950 N-sec", CP_DIM_IMPULSE, g, 950.0},
        {"10 ft-lbs", CP_DIM_ENERGY, g, 10 * FT * LBF},
        {"10 ft-lb", CP_DIM_ENERGY, g, 10 * FT * LBF},
        /* KN: no unit is written so, read as kN */
        {"16.1 KN", CP_DIM_FORCE, g, 16100.0},
        {"16.1 KN", CP_DIM_MASS, g, 16100.0 / g},
        {"73 KN/m", CP_DIM_STIFFNESS, g, 73000.0},
        {"96 KN-s/m^2", CP_DIM_DAMPING, g, 96000.0},
    };
    check_units(cases, sizeof cases / sizeof cases[0], 1e-14);
}

/* US customary and informal symbols in any case; the seconds of a US unit
 * as S. */
static void test_case_insensitive(void **state)
{
    (void)state;
    const double g = 9.81;
    const unit_case cases[] = {
        {"2.41 MPH", CP_DIM_SPEED, g, 2.41 * MILE / 3600.0},
        {"2.41 Mph", CP_DIM_SPEED, g, 2.41 * MILE / 3600.0},
        {"3.9 KPH", CP_DIM_SPEED, g, 3.9 * KMH},
        {"3.9 KMH", CP_DIM_SPEED, g, 3.9 * KMH},
        {"3.9 Kmh", CP_DIM_SPEED, g, 3.9 * KMH},
        {"3.9 km/HR", CP_DIM_SPEED, g, 3.9 * KMH},
        {"15 FPS", CP_DIM_SPEED, g, 15 * FT},
        {"15 FT/S", CP_DIM_SPEED, g, 15 * FT},
        {"15 Ft/Sec", CP_DIM_SPEED, g, 15 * FT},
        {"10 FT/SEC^2", CP_DIM_ACCEL, g, 10 * FT},
        {"10 FT/S/S", CP_DIM_ACCEL, g, 10 * FT},
        {"0.2 SEC", CP_DIM_TIME, g, 0.2},
        {"0.2 Secs", CP_DIM_TIME, g, 0.2},
        {"4100 LBS", CP_DIM_MASS, g, 4100 * LB},
        {"4100 Lb", CP_DIM_MASS, g, 4100 * LB},
        {"4100 LBM", CP_DIM_MASS, g, 4100 * LB},
        {"4100 LBF", CP_DIM_MASS, g, 4100 * LBF / g},
        {"4100 LBS", CP_DIM_FORCE, g, 4100 * LBF},
        {"3 IN", CP_DIM_LENGTH, g, 3 * FT / 12},
        {"3 FT", CP_DIM_LENGTH, g, 3 * FT},
        {"417 LBS/IN", CP_DIM_STIFFNESS, g, 417 * LBF / (FT / 12)},
        {"5000 LB/FT", CP_DIM_STIFFNESS, g, 5000 * LBF / FT},
        {"2000 LB-S/FT^2", CP_DIM_DAMPING, g, 2000 * LBF / (FT * FT)},
        {"2000 LBF-SEC/FT2", CP_DIM_DAMPING, g, 2000 * LBF / (FT * FT)},
        {"213 LBF-S", CP_DIM_IMPULSE, g, 213 * LBF},
        {"10 FT-LBF", CP_DIM_ENERGY, g, 10 * FT * LBF},
        {"96000 N-SEC/m^2", CP_DIM_DAMPING, g, 96000.0}, /* N itself stays N */
    };
    check_units(cases, sizeof cases / sizeof cases[0], 1e-14);
}

/* Where case tells SI units apart, the other case is refused, never read
 * as the unit it resembles; the message says why. */
static void test_case_sensitive(void **state)
{
    (void)state;
    const bad_case cases[] = {
        {"25 MM", CP_DIM_LENGTH, {"unknown unit 'MM'", "did you mean 'mm'?", "case-sensitive"}},
        {"25 Mm", CP_DIM_LENGTH, {"unknown unit 'Mm'", "did you mean 'mm'?", "case-sensitive"}},
        {"2 M", CP_DIM_LENGTH, {"unknown unit 'M'", "did you mean 'm'?", NULL}},
        {"186 Ms", CP_DIM_TIME, {"unknown unit 'Ms'", "did you mean 'ms'?", "case-sensitive"}},
        {"186 MS", CP_DIM_TIME, {"unknown unit 'MS'", "did you mean 'ms'?", NULL}},
        {"186 Msec", CP_DIM_TIME, {"unknown unit 'Msec'", "did you mean 'ms'?", NULL}},
        {"186 MSEC", CP_DIM_TIME, {"unknown unit 'MSEC'", NULL, NULL}},
        {"0.2 S", CP_DIM_TIME, {"unknown unit 'S'", "did you mean 's'?", NULL}},
        {"3 n", CP_DIM_FORCE, {"unknown unit 'n'", "did you mean 'N'?", NULL}},
        {"3 kn", CP_DIM_FORCE, {"unknown unit 'kn'", "did you mean 'kN'?", NULL}},
        {"3 Kn", CP_DIM_FORCE, {"unknown unit 'Kn'", NULL, NULL}},
        {"3 kn", CP_DIM_SPEED, {"unknown unit 'kn'", NULL, NULL}}, /* nor a knot */
        {"3 KM/H", CP_DIM_SPEED, {"unknown unit 'KM/H'", "did you mean 'km/h'?", NULL}},
        {"3 M/S", CP_DIM_SPEED, {"unknown unit 'M/S'", "did you mean 'm/s'?", NULL}},
        {"3 N-S/m^2", CP_DIM_DAMPING, {"unknown unit 'N-S/m^2'", "'N\xc2\xb7s/m\xc2\xb2'", NULL}},
        {"73 kN/M", CP_DIM_STIFFNESS, {"unknown unit 'kN/M'", "did you mean 'kN/m'?", NULL}},
        {"1.2 kj", CP_DIM_ENERGY, {"unknown unit 'kj'", "did you mean 'kJ'?", NULL}},
        {"1.2 KJ", CP_DIM_ENERGY, {"unknown unit 'KJ'", NULL, NULL}},
        {"2.5 GS", CP_DIM_ACCEL, {"unknown unit 'GS'", NULL, NULL}},
        /* g is standard gravity's symbol for an acceleration, never a gram */
        {"5 g", CP_DIM_MASS, {"expected a mass", "found an acceleration g", NULL}},
        {"5 G", CP_DIM_MASS, {"expected a mass", "found an acceleration G", NULL}},
        {"5 gs", CP_DIM_MASS, {"found an acceleration gs", NULL, NULL}},
        /* lb is a mass or a force, never a stiffness or a speed */
        {"5000 lbs", CP_DIM_STIFFNESS, {"expected a stiffness", "found a mass lbs", NULL}},
        {"0.2 sec", CP_DIM_NONE, {"expected a plain number", "found a time sec", NULL}},
    };
    check_refused(cases, sizeof cases / sizeof cases[0]);
}

/* A refused unit's message: what was expected (with what the dimension
 * accepts), what was found, and the nearest accepted unit. */
static void test_suggestions(void **state)
{
    (void)state;
    const bad_case cases[] = {
        {"3 kmph", CP_DIM_SPEED,
         {"unknown unit 'kmph' in \"3 kmph\"", "did you mean 'km/h'?",
          "expected a speed (m/s, km/h, mph, ft/s)"}},
        {"15 ft/sex", CP_DIM_SPEED, {"unknown unit 'ft/sex'", "did you mean 'ft/s'?", "a speed ("}},
        {"10 ft/sex^2", CP_DIM_ACCEL, {"did you mean 'ft/s\xc2\xb2'?", "an acceleration (", NULL}},
        {"4100 lbz", CP_DIM_MASS, {"unknown unit 'lbz'", "did you mean 'lb'?", "a mass (kg, lb)"}},
        {"4100 lbsf", CP_DIM_FORCE, {"did you mean 'lbf'?", "a force (N, kN, lbf)", NULL}},
        /* a word for the unit: what to write, not a guess */
        {"3 inch", CP_DIM_LENGTH, {"(write in)", "a length (m, mm, cm, in, ft)", NULL}},
        {"0.2 secx", CP_DIM_TIME, {"unknown unit 'secx'", "a time (s, ms)", NULL}},
        {"5000 lb/fr", CP_DIM_STIFFNESS, {"did you mean 'lb/ft'?", "a stiffness (", NULL}},
        {"2000 lb-sec/ft^3", CP_DIM_DAMPING,
         {"did you mean 'lb\xc2\xb7s/ft\xc2\xb2'?", "a damping coefficient (", NULL}},
        {"213 lbf-sek", CP_DIM_IMPULSE, {"did you mean 'lbf\xc2\xb7s'?", "an impulse (", NULL}},
        {"10 ft-lbx", CP_DIM_ENERGY, {"did you mean 'ft\xc2\xb7lbf'?", "an energy (", NULL}},
    };
    check_refused(cases, sizeof cases / sizeof cases[0]);
    /* Nothing near: no suggestion, still what was expected. */
    const bad_case far[] = {
        {"5 furlongs", CP_DIM_LENGTH, {"unknown unit 'furlongs'", "expected a length (", NULL}},
        {"3 x", CP_DIM_SPEED, {"unknown unit 'x'", "expected a speed (", NULL}},
        {"3 parsecs", CP_DIM_TIME, {"unknown unit 'parsecs'", NULL, NULL}},
    };
    check_refused_but(far, sizeof far / sizeof far[0], "did you mean");

    double f = 0.0;
    cp_error err;
    assert_int_equal(cp_units_factor("kmph", CP_DIM_SPEED, GN, &f, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "unknown unit 'kmph'"));
    assert_non_null(strstr(err.msg, "did you mean 'km/h'?"));
    assert_non_null(strstr(err.msg, cp_units_dim_str(CP_DIM_SPEED)));
    /* The new spellings are units for cp_units_factor too. */
    assert_int_equal(cp_units_factor("MPH", CP_DIM_SPEED, GN, &f, &err), CP_OK);
    assert_rel(f, MILE / 3600.0, 1e-15);
    assert_int_equal(cp_units_factor("lbs", CP_DIM_FORCE, GN, &f, &err), CP_OK);
    assert_rel(f, LBF, 1e-15);
    assert_int_equal(cp_units_factor("G's", CP_DIM_ACCEL, 9.81, &f, &err), CP_OK);
    assert_rel(f, 9.81, 0.0);
}

/* Words people write for units, and units crashpulse does not read, are
 * refused with what to write instead; a misspelt symbol gets the nearest
 * unit of the quantity expected only (never a unit of another quantity: a
 * ton is not one edit from a newton), a transposition counting as one
 * edit. Expected texts: the accepted units of units.h's table, and the
 * definitions 1 min = 60 s, 1 h = 3600 s, 1 t = 1000 kg, 1 short ton =
 * 2000 lb. */
static void test_write_instead(void **state)
{
    (void)state;
    const bad_case cases[] = {
        {"4100 pounds", CP_DIM_MASS, {"unknown unit 'pounds'", "(write lb)", "expected a mass"}},
        {"4100 Pounds", CP_DIM_MASS, {"(write lb)", NULL, NULL}},
        /* a weight in lb is read as pound-force (units_table) */
        {"4100 pounds", CP_DIM_FORCE, {"(write lb)", "expected a force", NULL}},
        {"4100 pounds-force", CP_DIM_FORCE, {"(write lbf)", NULL, NULL}},
        {"1400 kilograms", CP_DIM_MASS, {"(write kg)", NULL, NULL}},
        {"12.6 kilonewtons", CP_DIM_FORCE, {"(write kN)", NULL, NULL}},
        {"6 miles/hour", CP_DIM_SPEED, {"unknown unit 'miles/hour'", "(write mph)", "a speed ("}},
        {"6 miles per hour", CP_DIM_SPEED, {"(write mph)", NULL, NULL}},
        {"6 mi/h", CP_DIM_SPEED, {"(write mph)", NULL, NULL}},
        {"10 km per hour", CP_DIM_SPEED, {"(write km/h)", NULL, NULL}},
        {"10 kilometres/hour", CP_DIM_SPEED, {"(write km/h)", NULL, NULL}},
        {"10 feet per second", CP_DIM_SPEED, {"(write ft/s)", NULL, NULL}},
        {"3 meters per second", CP_DIM_SPEED, {"(write m/s)", NULL, NULL}},
        {"5000 pounds/foot", CP_DIM_STIFFNESS, {"(write lb/ft)", NULL, NULL}},
        {"417 pounds per inch", CP_DIM_STIFFNESS, {"(write lb/in)", NULL, NULL}},
        {"3 feet", CP_DIM_LENGTH, {"(write ft)", NULL, NULL}},
        {"25 millimetres", CP_DIM_LENGTH, {"(write mm)", NULL, NULL}},
        {"0.2 seconds", CP_DIM_TIME, {"(write s)", NULL, NULL}},
        {"186 milliseconds", CP_DIM_TIME, {"(write ms)", NULL, NULL}},
        {"5 minutes", CP_DIM_TIME, {"unknown unit 'minutes'", "(write s: 1 min = 60 s)", "a time ("}},
        {"5 min", CP_DIM_TIME, {"(write s: 1 min = 60 s)", NULL, NULL}},
        {"2 hours", CP_DIM_TIME, {"(write s: 1 h = 3600 s)", NULL, NULL}},
        {"1 ton", CP_DIM_MASS, {"unknown unit 'ton'", "(write kg: 1 t = 1000 kg", "2000 lb"}},
        {"1.5 t", CP_DIM_MASS, {"(write kg: 1 t = 1000 kg", NULL, NULL}},
        {"1 tonne", CP_DIM_MASS, {"(write kg: 1 t = 1000 kg)", NULL, NULL}},
        {"1400 grams", CP_DIM_MASS, {"(write kg: 1 kg = 1000 grams", NULL, NULL}},
        {"100 joules", CP_DIM_ENERGY, {"(write J)", NULL, NULL}},
        /* a transposed pair is one edit: mph, not m/s */
        {"9 mhp", CP_DIM_SPEED, {"unknown unit 'mhp'", "did you mean 'mph'?", NULL}},
        {"9 pmh", CP_DIM_SPEED, {"did you mean 'mph'?", NULL, NULL}},
        {"0.2 sce", CP_DIM_TIME, {"did you mean 's'?", NULL, NULL}},
    };
    check_refused(cases, sizeof cases / sizeof cases[0]);
    /* no suggestion of another quantity's unit, nor a guess for a word of
     * another quantity */
    const bad_case other[] = {
        {"1 ton", CP_DIM_MASS, {"unknown unit 'ton'", NULL, NULL}},
        {"4100 pounds", CP_DIM_SPEED, {"unknown unit 'pounds'", "expected a speed (", NULL}},
        {"5 minutes", CP_DIM_SPEED, {"unknown unit 'minutes'", NULL, NULL}},
        {"1 tonn", CP_DIM_MASS, {"unknown unit 'tonn'", NULL, NULL}},
    };
    check_refused_but(other, sizeof other / sizeof other[0], "'N'");
    check_refused_but(other + 1, 2, "(write");
    /* none of the words is read as a unit */
    double v;
    assert_int_equal(cp_units_parse("4100 pounds", CP_DIM_MASS, GN, &v, NULL), CP_ERR_INPUT);
    assert_int_equal(cp_units_parse("5 minutes", CP_DIM_TIME, GN, &v, NULL), CP_ERR_INPUT);
    /* the suggestion is a unit that is read: the suggested text parses */
    assert_int_equal(cp_units_parse("4100 lb", CP_DIM_MASS, GN, &v, NULL), CP_OK);
    assert_rel(v, 4100 * LB, 1e-15);
    assert_int_equal(cp_units_parse("6 mph", CP_DIM_SPEED, GN, &v, NULL), CP_OK);
    assert_rel(v, 6 * MILE / 3600.0, 1e-15);
}

/* The edit distance, against distances counted by hand: one insertion,
 * deletion, substitution or neighbour transposition each. */
static void test_text_distance(void **state)
{
    (void)state;
    static const struct {
        const char *a, *b;
        size_t d;
    } cases[] = {
        {"mph", "mph", 0}, {"MPH", "mph", 0},   {"mhp", "mph", 1},  {"pmh", "mph", 1},
        {"kmph", "km/h", 1}, {"ton", "N", 2},   {"ton", "kg", 3},   {"", "abc", 3},
        {"brak", "brake", 1}, {"strcuk", "struck", 1}, {"ca", "abc", 3},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
        if (cp_text_distance(cases[i].a, cases[i].b) != cases[i].d)
            fail_msg("distance(%s, %s) = %zu, expected %zu", cases[i].a, cases[i].b,
                     cp_text_distance(cases[i].a, cases[i].b), cases[i].d);
}

/* weight = 4100 lbs and mass = 4100 lbs through the case keys. */
static void test_weight_in_lbs(void **state)
{
    (void)state;
    cp_case c;
    cp_case_default(&c);
    cp_error err;
    assert_int_equal(cp_case_set(&c, "struck.weight", "4100 lbs", &err), CP_OK);
    assert_rel(c.struck.mass, 4100 * LBF / GN, 1e-15);
    assert_rel(c.struck.mass, 4100 * LB, 1e-15); /* the same under standard gravity */
    assert_int_equal(cp_case_set(&c, "striking.mass", "4100 LBS", &err), CP_OK);
    assert_rel(c.striking.mass, 4100 * LB, 1e-15);
    assert_int_equal(cp_case_set(&c, "striking.weight", "4100 lb", &err), CP_OK);
    assert_rel(c.striking.mass, 4100 * LB, 1e-15);
    /* Under another g a weight gives another mass; a mass in lb does not. */
    assert_int_equal(cp_case_set(&c, "g", "9.81", &err), CP_OK);
    assert_int_equal(cp_case_set(&c, "struck.weight", "4100 lbs", &err), CP_OK);
    assert_rel(c.struck.mass, 4100 * LBF / 9.81, 1e-15);
    assert_int_equal(cp_case_set(&c, "struck.mass", "4100 lbs", &err), CP_OK);
    assert_rel(c.struck.mass, 4100 * LB, 1e-15);
    /* A weight is still a force: a mass unit stays refused for it. */
    assert_int_equal(cp_case_set(&c, "struck.weight", "1860 kg", &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "found a mass kg"));
}

typedef struct us_case {
    cp_dim dim;
    const char *si_name;
    const char *us_name; /* NULL: no US unit */
    double factor;       /* SI per US unit */
} us_case;

/* cp_units_si_name and cp_units_us against the definitions, and each
 * printed value read back by cp_units_parse. */
static void test_us_output(void **state)
{
    (void)state;
    const us_case cases[] = {
        {CP_DIM_NONE, "", NULL, 1.0},
        {CP_DIM_MASS, "kg", "lb", LB},
        {CP_DIM_FORCE, "N", "lbf", LBF},
        {CP_DIM_SPEED, "m/s", "mph", MILE / 3600.0},
        {CP_DIM_LENGTH, "m", "in", FT / 12},
        {CP_DIM_TIME, "s", NULL, 1.0},
        {CP_DIM_ACCEL, "m/s\xc2\xb2", "ft/s\xc2\xb2", FT},
        {CP_DIM_STIFFNESS, "N/m", "lb/ft", LBF / FT},
        {CP_DIM_DAMPING, "N\xc2\xb7s/m\xc2\xb2", "lb\xc2\xb7s/ft\xc2\xb2", LBF / (FT * FT)},
        {CP_DIM_IMPULSE, "N\xc2\xb7s", "lbf\xc2\xb7s", LBF},
        {CP_DIM_ENERGY, "J", "ft\xc2\xb7lbf", FT * LBF},
    };
    const double values[] = {1.0, 1859.7, -0.57, 72969.3, 1e-3, 0.0};
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const us_case *k = &cases[i];
        assert_string_equal(cp_units_si_name(k->dim), k->si_name);
        for (size_t j = 0; j < sizeof values / sizeof values[0]; j++) {
            double si = values[j], v = (double)NAN;
            const char *unit = NULL;
            int has = cp_units_us(k->dim, si, &v, &unit);
            assert_non_null(unit);
            if (!k->us_name) {
                assert_int_equal(has, 0);
                assert_rel(v, si, 0.0);
                assert_string_equal(unit, k->si_name);
                continue;
            }
            assert_int_equal(has, 1);
            assert_string_equal(unit, k->us_name);
            assert_rel(v, si / k->factor, 1e-15);
            /* Printed with its unit, the value reads back as si. */
            char text[96];
            snprintf(text, sizeof text, "%.17g %s", v, unit);
            double back = (double)NAN;
            cp_error err;
            if (cp_units_parse(text, k->dim, 9.81, &back, &err) != CP_OK)
                fail_msg("\"%s\": %s", text, err.msg);
            assert_rel(back, si, 1e-15);
        }
        /* The SI name reads back as a factor of 1. */
        if (k->si_name[0]) {
            double f = 0.0;
            assert_int_equal(cp_units_factor(k->si_name, k->dim, GN, &f, NULL), CP_OK);
            assert_rel(f, 1.0, 0.0);
        }
    }
    /* value and unit may be NULL; an unknown dimension has no unit. */
    assert_int_equal(cp_units_us(CP_DIM_SPEED, 1.0, NULL, NULL), 1);
    double v = (double)NAN;
    const char *unit = NULL;
    assert_int_equal(cp_units_us((cp_dim)99, 2.0, &v, &unit), 0);
    assert_rel(v, 2.0, 0.0);
    assert_string_equal(unit, "");
    assert_string_equal(cp_units_si_name((cp_dim)99), "");
    assert_string_equal(cp_units_dim_str((cp_dim)99), "a value");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_every_unit),
        cmocka_unit_test(test_factor),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_weight_needs_g),
        cmocka_unit_test(test_us_spellings),
        cmocka_unit_test(test_case_insensitive),
        cmocka_unit_test(test_case_sensitive),
        cmocka_unit_test(test_suggestions),
        cmocka_unit_test(test_write_instead),
        cmocka_unit_test(test_text_distance),
        cmocka_unit_test(test_weight_in_lbs),
        cmocka_unit_test(test_us_output),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
