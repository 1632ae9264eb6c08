/* test_io_uncparse.c — the [uncertainty] section (uncparse.h, caseio.h):
 * distributions read with their units into SI, scenarios inheriting the
 * base's distributions and a plain value taking one away, --set adding
 * one, the canonical text following them, and any text fed to the parser
 * giving an answer, never a crash. Expected SI values are the units'
 * definitions (3.6 km/h = 1 m/s, lb = 0.45359237 kg). */
#include "support/testutil.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "crashpulse/caseio.h"
#include "crashpulse/uncparse.h"

static void dist_with_units(void **state)
{
    (void)state;
    cp_dist d;
    cp_error err;
    assert_int_equal(cp_unc_parse_dist("normal(3.6 km/h, 0.36 km/h) in [2.88 km/h, 4.32 km/h]",
                                       CP_DIM_SPEED, 9.81, &d, &err), CP_OK);
    assert_int_equal(d.kind, CP_DIST_NORMAL);
    assert_rel(d.p[0], 1.0, 1e-15);
    assert_rel(d.p[1], 0.1, 1e-15);
    assert_true(d.truncated);
    assert_rel(d.lo, 0.8, 1e-15);
    assert_rel(d.hi, 1.2, 1e-15);
    assert_int_equal(cp_unc_parse_dist("lognormal(2837 lb, 1.05)", CP_DIM_MASS, 9.81, &d, &err),
                     CP_OK);
    assert_rel(d.p[0], 2837 * 0.45359237, 1e-15);
    assert_rel(d.p[1], 1.05, 1e-15);
    assert_int_equal(cp_unc_parse_dist("  triangular( 60 kN/m ,73 kN/m,90 kN/m )  ",
                                       CP_DIM_STIFFNESS, 9.81, &d, &err), CP_OK);
    assert_rel(d.p[2], 90e3, 1e-15);
    assert_int_equal(cp_unc_parse_dist("fixed(0.35)", CP_DIM_NONE, 9.81, &d, &err), CP_OK);
    /* a lognormal's factor has no unit */
    assert_int_equal(cp_unc_parse_dist("lognormal(1 m/s, 1.1 m/s)", CP_DIM_SPEED, 9.81, &d, &err),
                     CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "factor"));
}

static void any_text_is_answered(void **state)
{
    (void)state;
    static const char *const texts[] = {
        "", "(", ")", "normal", "normal(", "normal()", "normal(,)", "normal(1,2", "normal(1,2)in",
        "normal(1,2) in [", "normal(1,2) in [1", "normal(1,2) in [1,]", "normal(1,2) in [,2]",
        "normal(1,2) in [1,2", "normal(1,2) in [1,2] x", "uniform(nan, 1)", "uniform(1, inf)",
        "fixed(1,2,3,4,5,6)", "triangular(1,1,1)", "\xff\xfe(1,2)", "normal(1e308, 1e308)",
    };
    cp_dist d;
    cp_error err;
    for (size_t i = 0; i < sizeof texts / sizeof texts[0]; i++) {
        cp_status st = cp_unc_parse_dist(texts[i], CP_DIM_SPEED, 9.81, &d, &err);
        assert_true(st == CP_OK || st == CP_ERR_INPUT);
    }
    cp_case c;
    cp_case_default(&c);
    cp_unc_spec u;
    static const char *const lines[] = {"x", "1\tstriking.speed", "\t\t", "1\t\tnormal(1,2)",
                                        "0\tsamples\t\n0\tseed\tx",
                                        /* one line after another: mass and weight both */
                                        ("9\tstruck.mass\tfixed(1)\n"
                                         "9\tstruck.weight\tfixed(10)")};
    for (size_t i = 0; i < sizeof lines / sizeof lines[0]; i++)
        assert_int_equal(cp_unc_parse_lines(lines[i], "t.ini", &c, &u, &err), CP_ERR_INPUT);
}

static char *write_case(const char *text)
{
    static char path[64];
    snprintf(path, sizeof path, "/tmp/cp-unc-XXXXXX");
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *f = fdopen(fd, "w");
    fputs(text, f);
    fclose(f);
    return path;
}

static void scenarios_and_overrides(void **state)
{
    (void)state;
    const char *text = "[struck]\nmass = 1287 kg\nspeed = 0\n[striking]\nmass = 1637 kg\n"
                       "speed = 1.08 m/s\n[contact]\nk = 73 kN/m\ncd = 96 kN*s/m^2\n"
                       "[uncertainty]\nsamples = 500\nstriking.speed = uniform(1 m/s, 1.2 m/s)\n"
                       "struck.brake = uniform(0.3, 0.4)\n"
                       "[scenario fixed-brake]\nstruck.brake = 0.35\n"
                       "[scenario own]\nuncertainty.struck.brake = uniform(0.1, 0.2)\n"
                       "uncertainty.seed = 42\n";
    char *path = write_case(text);
    cp_caseset cs;
    cp_error err;
    const char *sets[] = {"own:uncertainty.contact.k=normal(73 kN/m, 5 kN/m)"};
    cp_status st = cp_caseset_load(&cs, path, sets, 1, &err);
    if (st != CP_OK)
        print_error("%s\n", err.msg);
    assert_int_equal(st, CP_OK);
    cp_unc_spec u;
    /* base: two inputs, in the file's order, 500 samples, the default seed */
    assert_int_equal(cp_unc_parse_case(&cs.cases[0], path, &u, &err), CP_OK);
    assert_int_equal(u.n, 2);
    assert_int_equal(u.samples, 500);
    assert_true(u.seed == CP_UNC_DEFAULT_SEED);
    assert_int_equal(u.in[0].key, CP_UNC_STRIKING_SPEED);
    assert_int_equal(u.in[0].line, 12);
    assert_string_equal(u.in[1].text, "uniform(0.3, 0.4)");
    /* a plain value in a scenario makes that input certain there */
    assert_int_equal(cp_unc_parse_case(&cs.cases[1], path, &u, &err), CP_OK);
    assert_int_equal(u.n, 1);
    assert_int_equal(u.in[0].key, CP_UNC_STRIKING_SPEED);
    assert_true(cs.cases[1].struck.brake == 0.35);
    /* a scenario's own distribution replaces the base's in place; --set adds one */
    assert_int_equal(cp_unc_parse_case(&cs.cases[2], path, &u, &err), CP_OK);
    assert_int_equal(u.n, 3);
    assert_int_equal(u.in[1].key, CP_UNC_STRUCK_BRAKE);
    assert_rel(u.in[1].dist.p[1], 0.2, 1e-15);
    assert_int_equal(u.in[1].line, 17);
    assert_int_equal(u.in[2].key, CP_UNC_CONTACT_K);
    assert_int_equal(u.in[2].line, 0);
    assert_true(u.seed == 42);
    /* the canonical text (the inputs hash) carries the distributions */
    char *a = NULL, *b = NULL;
    size_t la, lb;
    assert_int_equal(cp_case_canonical(&cs.cases[0], &a, &la, &err), CP_OK);
    assert_int_equal(cp_case_canonical(&cs.cases[2], &b, &lb, &err), CP_OK);
    assert_non_null(strstr(a, "uncertainty.struck.brake = uniform(0.3, 0.4)\n"));
    assert_non_null(strstr(b, "uncertainty.struck.brake = uniform(0.1, 0.2)\n"));
    assert_non_null(strstr(b, "uncertainty.contact.k = normal(73 kN/m, 5 kN/m)\n"));
    free(a);
    free(b);
    /* the override is recorded with its own key and text */
    assert_int_equal(cs.n_overrides, 1);
    assert_string_equal(cs.overrides[0].key, "uncertainty.contact.k");
    assert_string_equal(cs.overrides[0].value, "normal(73 kN/m, 5 kN/m)");
    cp_caseset_free(&cs);

    /* a --set plain value takes the distribution away everywhere */
    const char *plain[] = {"striking.speed=1.1 m/s"};
    assert_int_equal(cp_caseset_load(&cs, path, plain, 1, &err), CP_OK);
    assert_int_equal(cp_unc_parse_case(&cs.cases[0], path, &u, &err), CP_OK);
    assert_int_equal(u.n, 1);
    assert_int_equal(u.in[0].key, CP_UNC_STRUCK_BRAKE);
    cp_caseset_free(&cs);

    /* duplicate keys of the section are refused with both lines */
    char bad[1024];
    snprintf(bad, sizeof bad, "%sstriking.speed = fixed(1 m/s)\n",
             "[struck]\nmass = 1287 kg\nspeed = 0\n[striking]\nmass = 1637 kg\n"
             "speed = 1.08 m/s\n[contact]\nk = 73 kN/m\ncd = 96 kN*s/m^2\n"
             "[uncertainty]\nstriking.speed = uniform(1 m/s, 1.2 m/s)\n");
    unlink(path);
    path = write_case(bad);
    assert_int_equal(cp_caseset_load(&cs, path, NULL, 0, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, ":12: uncertainty.striking.speed: duplicate key (first given at line 11)"));
    unlink(path);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(dist_with_units),
        cmocka_unit_test(any_text_is_answered),
        cmocka_unit_test(scenarios_and_overrides),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
