/*
 * test_cli_simulate.c — the `simulate` and `fit` commands as a user meets
 * them: exit status (0 ok, 1 failure inside, 2 bad input), one clear message
 * on standard error, never a NaN in the output. The JSON output is checked
 * against the engine run in this process on the same case.
 */
#include "support/testutil.h"

#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "crashpulse/analysis.h"

/* Run `crashpulse ARGS` (ARGS is a fixed string of this file); returns the
 * output (stderr merged when stderr_too) and the exit status. */
static char *run(const char *args, int stderr_too, int *status)
{
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "'%s' %s %s", cp_test_bin(), args,
             stderr_too ? "2>&1" : "2>/dev/null");
    return cp_test_run(cmd, status);
}

static void expect(const char *args, int want_status, const char *want_text)
{
    int st;
    char *out = run(args, 1, &st);
    if (st != want_status || (want_text && !strstr(out, want_text)))
        print_error("crashpulse %s\n  exit %d (want %d)\n  output: %s\n  want text: %s\n", args,
                    st, want_status, out, want_text ? want_text : "(any)");
    assert_int_equal(st, want_status);
    if (want_text)
        assert_non_null(strstr(out, want_text));
    /* a NaN never reaches the user, whatever happened (unless quoting
     * the user's own "nan") */
    if (!strstr(args, "nan")) {
        assert_null(strstr(out, "nan"));
        assert_null(strstr(out, "NaN"));
    }
    free(out);
}

static void good_runs(void **state)
{
    (void)state;
    expect("--version", 0, "crashpulse ");
    expect("simulate", 0, "Δt");
    expect("simulate --help", 0, "usage: crashpulse simulate");
    expect("fit --help", 0, "usage: crashpulse fit");
    expect("simulate --set struck.brake=0.35 --set striking.brake=0.35", 0, "at rest");
    expect("simulate --set 'contact.k=5000 lb/ft'", 0, "nonlinear");
    expect("fit --dt '186 ms' --e 0.228 --format json", 0, "\"cd\"");
    expect("simulate --units us", 0, "Δv1, mph");
    expect("simulate --units=both", 0, "P_f1 (struck), lbf·s");
    expect("simulate --units si --format json", 0, "\"scenarios\"");
    expect("simulate --help", 0, "--units");
}

static void bad_input_exit_2(void **state)
{
    (void)state;
    expect("simulate /nonexistent/case.ini", 2, "/nonexistent/case.ini");
    expect("simulate --set struck.brak=0.3", 2, "did you mean 'struck.brake'");
    expect("simulate --set 'struck.mass=3 m/s'", 2, "expected a mass");
    expect("simulate --set striking.speed=0", 2, "no collision");
    expect("simulate --set contact.k=-1", 2, "contact.k");
    expect("simulate --set contact.cd=nan", 2, "contact.cd");
    expect("simulate --set contact.a=50", 2, "contact.a");
    expect("simulate --set 'striking.speed=1 furlong'", 2, "furlong");
    expect("simulate --format xml", 2, "--format");
    expect("simulate --bogus", 2, "unknown option");
    expect("simulate --units bogus", 2, "--units: expected si, us or both, found 'bogus'");
    expect("simulate --units us --format json", 2, "--format json is always SI");
    expect("simulate --format csv --units both", 2, "--format csv is always SI");
    expect("simulate --set nosuchkey", 2, "section.key=value");
    expect("simulate --scenario nope", 2, "no scenario named 'nope'");
    expect("fit --dt 0.2", 2, "both --dt and --e");
    expect("fit --dt 0.2 --e 1.5", 2, "--e");
    expect("fit --dt abc --e 0.2", 2, "--dt");
    expect("nosuchcommand", 2, "unknown command");
}

static void failures_inside_exit_1(void **state)
{
    (void)state;
    /* the solver's step limit */
    expect("simulate --set sim.max_steps=10", 1, "step limit");
    /* a target the braked struck car cannot reach with these exponents */
    expect("fit --dt 0.432 --e 0.03 --set struck.brake=0.35", 1, "no k, cd found");
}

static double num(json_t *o, const char *k)
{
    json_t *v = json_object_get(o, k);
    assert_non_null(v);
    return json_number_value(v);
}

/* The JSON the program prints is the engine's result for the same case. */
static void json_matches_engine(void **state)
{
    (void)state;
    int st;
    char *out = run("simulate --set struck.brake=0.35 --format json", 0, &st);
    assert_int_equal(st, 0);
    json_error_t jerr;
    json_t *root = json_loads(out, 0, &jerr);
    assert_non_null(root);
    json_t *sc = json_array_get(json_object_get(root, "scenarios"), 0);
    assert_non_null(sc);
    json_t *nl = json_object_get(sc, "nonlinear");
    assert_non_null(nl);

    cp_case c;
    cp_case_default(&c);
    c.struck.brake = 0.35;
    cp_solver *s;
    cp_error err;
    assert_int_equal(cp_solver_new(&s, &err), CP_OK);
    cp_analysis a;
    cp_analysis_init(&a);
    assert_int_equal(cp_analyze(s, &c, 0, &a, &err), CP_OK);
    assert_rel(num(nl, "dt"), a.nonlinear.dt, 1e-15);
    assert_rel(num(nl, "e"), a.nonlinear.e, 1e-15);
    assert_rel(num(nl, "dv2"), a.nonlinear.dv2, 1e-15);
    assert_rel(num(nl, "friction_impulse1"), a.nonlinear.pf1, 1e-15);
    json_t *mom = json_object_get(sc, "momentum");
    assert_rel(num(mom, "dv2"), a.momentum.dv2, 1e-15);
    cp_analysis_free(&a);
    cp_solver_free(s);
    json_decref(root);
    free(out);
}

/* --units si is the default table, byte for byte; us and both differ. */
static void units_si_is_default(void **state)
{
    (void)state;
    int st;
    char *def = run("simulate --set struck.brake=0.35", 0, &st);
    assert_int_equal(st, 0);
    char *si = run("simulate --set struck.brake=0.35 --units si", 0, &st);
    assert_int_equal(st, 0);
    assert_string_equal(def, si);
    char *us = run("simulate --set struck.brake=0.35 --units us", 0, &st);
    assert_int_equal(st, 0);
    assert_null(strstr(us, "Δv1, m/s"));
    assert_non_null(strstr(us, "Δv1, mph"));
    char *both = run("simulate --set struck.brake=0.35 --units both", 0, &st);
    assert_int_equal(st, 0);
    assert_non_null(strstr(both, "Δv1, m/s"));
    assert_non_null(strstr(both, "Δv1, mph"));
    free(def);
    free(si);
    free(us);
    free(both);
}

/* CSV: a header naming every column with its unit, then one row per sample:
 * at least t_end / sample + 1 rows, t non-decreasing. */
static void csv_histories(void **state)
{
    (void)state;
    int st;
    char *out = run("simulate --format csv", 0, &st);
    assert_int_equal(st, 0);
    assert_memory_equal(out, "t_s,x1_m,v1_m_s,a1_m_s2,x2_m,v2_m_s,a2_m_s2,delta_m,ddelta_m_s,force_N\n",
                        strlen("t_s,x1_m,v1_m_s,a1_m_s2,x2_m,v2_m_s,a2_m_s2,delta_m,ddelta_m_s,force_N\n"));
    size_t rows = 0;
    double prev = -1.0;
    for (char *line = strchr(out, '\n'); line && line[1]; line = strchr(line + 1, '\n')) {
        double t = strtod(line + 1, NULL);
        assert_true(t >= prev);
        prev = t;
        rows++;
    }
    cp_case c;
    cp_case_default(&c);
    assert_true(rows >= (size_t)(c.sim.t_end / c.sim.sample) + 1);
    assert_rel(prev, c.sim.t_end, 1e-9);
    free(out);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(good_runs),
        cmocka_unit_test(bad_input_exit_2),
        cmocka_unit_test(failures_inside_exit_1),
        cmocka_unit_test(json_matches_engine),
        cmocka_unit_test(csv_histories),
        cmocka_unit_test(units_si_is_default),
    };
    return cmocka_run_group_tests_name("cli_simulate", tests, NULL, NULL);
}
