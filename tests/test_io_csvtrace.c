/* test_io_csvtrace.c — reading time series from CSV (csvtrace.h): units in
 * brackets turned into SI by their definitions (ms = 1e-3 s, g = 9.80665
 * m/s² or the case's g, km/h = 1/3.6 m/s, mm = 1e-3 m, kN = 1e3 N),
 * separators, decimal commas, comments, quoting, missing values, and each
 * kind of bad input with the line and column its message names. */
#include "support/testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "crashpulse/csvtrace.h"

#define GN 9.80665

static cp_status parse(const char *text, const cp_csvtrace_opts *o, cp_csvtrace *t,
                       cp_error *err)
{
    return cp_csvtrace_parse(text, strlen(text), "t.csv", o, t, err);
}

static void comma_with_units(void **state)
{
    (void)state;
    cp_csvtrace t;
    cp_error err;
    const char *text = "# sled test\n"
                       "time [ms], a1 [g], v1 [km/h], crush [mm], F [kN]\n"
                       "0, 0, 0, 0, 0\n"
                       "\n"
                       "# a comment between rows\n"
                       "2.5, 0.5, 3.6, 12.5, 4\n"
                       "5, -0.25, 7.2, 25, 8.5\n";
    assert_int_equal(parse(text, NULL, &t, &err), CP_OK);
    assert_int_equal(t.n, 3);
    assert_int_equal(t.ncols, 4);
    assert_int_equal(t.sep, ',');
    assert_string_equal(t.time.name, "time");
    assert_string_equal(t.time.unit, "ms");
    assert_rel(t.t[1], 2.5e-3, 1e-15);
    assert_rel(t.t[2], 5e-3, 1e-15);
    assert_string_equal(t.cols[0].name, "a1");
    assert_int_equal(t.cols[0].dim, CP_DIM_ACCEL);
    assert_rel(t.cols[0].v[1], 0.5 * GN, 1e-15);
    assert_rel(t.cols[0].v[2], -0.25 * GN, 1e-15);
    assert_int_equal(t.cols[1].dim, CP_DIM_SPEED);
    assert_rel(t.cols[1].v[1], 1.0, 1e-15);
    assert_int_equal(t.cols[2].dim, CP_DIM_LENGTH);
    assert_rel(t.cols[2].v[2], 0.025, 1e-15);
    assert_int_equal(t.cols[3].dim, CP_DIM_FORCE);
    assert_rel(t.cols[3].v[2], 8500.0, 1e-15);
    const cp_csvtrace_col *c = cp_csvtrace_find(&t, "v1", &err);
    assert_ptr_equal(c, &t.cols[1]);
    assert_ptr_equal(cp_csvtrace_find(&t, "3", &err), &t.cols[2]);
    assert_null(cp_csvtrace_find(&t, "a2", &err));
    assert_non_null(strstr(err.msg, "a1, v1, crush, F"));
    assert_null(cp_csvtrace_find(&t, "5", &err));
    cp_csvtrace_free(&t);
}

static void semicolon_decimal_comma(void **state)
{
    (void)state;
    cp_csvtrace t;
    cp_error err;
    cp_csvtrace_opts o;
    cp_csvtrace_opts_default(&o);
    o.g = 9.81; /* the case's g for columns in g */
    const char *text = "\xEF\xBB\xBF\"time [s]\";\"a 1 [g]\"\r\n"
                       "0,000;0,5\r\n"
                       "0,010;;\r\n"; /* a missing value, then a trailing empty field */
    /* three fields in the last row: the header has two */
    assert_int_equal(parse(text, &o, &t, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "t.csv:3:"));
    assert_non_null(strstr(err.msg, "expected 2 fields"));
    text = "\xEF\xBB\xBF\"time [s]\";\"a 1 [g]\"\r\n"
           "0,000;0,5\r\n"
           "0,010;\r\n"
           "0,020;1,25\r\n";
    assert_int_equal(parse(text, &o, &t, &err), CP_OK);
    assert_int_equal(t.sep, ';');
    assert_int_equal(t.n, 3);
    assert_string_equal(t.cols[0].name, "a 1");
    assert_rel(t.cols[0].v[0], 0.5 * 9.81, 1e-15);
    assert_true(isnan(t.cols[0].v[1]));
    assert_rel(t.cols[0].v[2], 1.25 * 9.81, 1e-15);
    assert_rel(t.t[2], 0.02, 1e-15);
    cp_csvtrace_free(&t);
}

static void units_missing(void **state)
{
    (void)state;
    cp_csvtrace t;
    cp_error err;
    cp_csvtrace_opts o;
    cp_csvtrace_opts_default(&o);
    /* no unit for time: seconds; none for the value: dimensionless */
    assert_int_equal(parse("t, x\n0, 1\n1, 2\n", &o, &t, &err), CP_OK);
    assert_int_equal(t.cols[0].dim, CP_DIM_NONE);
    assert_rel(t.t[1], 1.0, 0.0);
    cp_csvtrace_free(&t);
    o.default_unit = "g";
    assert_int_equal(parse("t, x\n0, 1\n1, 2\n", &o, &t, &err), CP_OK);
    assert_int_equal(t.cols[0].dim, CP_DIM_ACCEL);
    assert_rel(t.cols[0].v[1], 2.0 * GN, 1e-15);
    cp_csvtrace_free(&t);
}

static void expect_error(const char *text, const char *where, const char *what)
{
    cp_csvtrace t;
    cp_error err;
    cp_error_clear(&err);
    cp_status st = parse(text, NULL, &t, &err);
    if (st != CP_ERR_INPUT || !strstr(err.msg, where) || !strstr(err.msg, what))
        print_error("input: %s\nmessage: %s\nwant: %s ... %s\n", text, err.msg, where, what);
    assert_int_equal(st, CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, where));
    assert_non_null(strstr(err.msg, what));
    assert_int_equal(t.n, 0);
    assert_null(t.t);
}

static void bad_input(void **state)
{
    (void)state;
    expect_error("", "t.csv", "no header");
    expect_error("# only a comment\n", "t.csv", "no header");
    expect_error("time [s]\n0\n", "t.csv:1:", "at least one more");
    expect_error("time [s], a [g]\n", "t.csv", "no rows");
    expect_error("time [s], a [furlong]\n0, 1\n", "t.csv:1:", "unknown unit 'furlong'");
    expect_error("time [g], a [g]\n0, 1\n", "t.csv:1:", "unit of time");
    expect_error("time [s], a [g, b\n0, 1, 2\n", "t.csv:1:", "square brackets");
    expect_error("time [s], a [g], a [g]\n0, 1, 2\n", "t.csv:1:", "named twice");
    expect_error("time [s], a [g]\n0, 1\n0.1, x\n", "t.csv:3:", "column 2 (a)");
    expect_error("time [s], a [g]\n0, 1\n0.1, 1,5\n", "t.csv:3:", "expected 2 fields");
    expect_error("time [s], a [g]\n0, 1\n0.1, nan\n", "t.csv:3:", "'nan'");
    expect_error("time [s], a [g]\n0, 1\n0x1, 1\n", "t.csv:3:", "expected a time");
    expect_error("time [s], a [g]\n0.2, 1\n0.1, 1\n", "t.csv:3:", "goes back");
    expect_error("time [s], a [g]\n, 1\n", "t.csv:2:", "an empty field");
    expect_error("\"time [s], a [g]\n0, 1\n", "t.csv:1:", "quote is not closed");
    /* a decimal comma is read only beside semicolons */
    expect_error("time [s], a [g]\n0, 1\n\"0,1\", 1\n", "t.csv:3:", "expected a time");
}

static void load_file(void **state)
{
    (void)state;
    char path[1024];
    const char *b = getenv("CP_BUILD");
    snprintf(path, sizeof path, "%s/test-out/trace.csv", b ? b : "build");
    char dir[1024];
    snprintf(dir, sizeof dir, "%s/test-out", b ? b : "build");
    char cmd[2200];
    snprintf(cmd, sizeof cmd, "mkdir -p '%s' && printf 'time [ms];a1 [m/s^2]\\n0;1\\n10;2\\n' > '%s'",
             dir, path);
    int st;
    free(cp_test_run(cmd, &st));
    assert_int_equal(st, 0);
    cp_csvtrace t;
    cp_error err;
    assert_int_equal(cp_csvtrace_load(path, NULL, &t, &err), CP_OK);
    assert_int_equal(t.n, 2);
    assert_rel(t.t[1], 0.01, 1e-15);
    assert_rel(t.cols[0].v[1], 2.0, 0.0);
    cp_csvtrace_free(&t);
    cp_csvtrace_opts o;
    cp_csvtrace_opts_default(&o);
    o.max_bytes = 8;
    assert_int_equal(cp_csvtrace_load(path, &o, &t, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "limit"));
    assert_int_equal(cp_csvtrace_load("/nonexistent/x.csv", NULL, &t, &err), CP_ERR_IO);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(comma_with_units),
        cmocka_unit_test(semicolon_decimal_comma),
        cmocka_unit_test(units_missing),
        cmocka_unit_test(bad_input),
        cmocka_unit_test(load_file),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
