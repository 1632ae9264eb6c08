/* test_engine_fit.c — reconstruction of k, cd from a target dt, e (fit.h).
 *
 * Every fit is checked by running the model again with the k, cd it
 * returns (the fit's own dt, e fields are not trusted). Further expected
 * values: the paper's k = 73 kN/m, cd = 96 kN s/m^2 for its test, the exact
 * Hunt-Crossley relation of MODEL.md, and the scaling law of the unbraked
 * equations (dt proportional to sqrt(mbar / k) at fixed cd v0 / k for
 * a = b = c = 1).
 */
#include "support/testutil.h"
#include "support/enginetest.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "crashpulse/fit.h"

/* Fit c to (dt, e), then re-run with the result and check the target. */
static cp_fit fit_and_check(cp_solver *solver, cp_case *c, double dt, double e)
{
    cp_fit f;
    cp_error err;
    cp_status st = cp_fit_solve(solver, c, dt, e, &f, &err);
    if (st != CP_OK)
        print_error("fit dt = %g, e = %g (a %g b %g c %g d %g): %s\n", dt, e, c->contact.a,
                    c->contact.b, c->contact.c, c->contact.d, err.msg);
    assert_int_equal(st, CP_OK);
    assert_true(f.k > 0.0 && f.cd > 0.0);
    cp_case r = *c;
    r.contact.k = f.k;
    r.contact.cd = f.cd;
    r.sim.t_end = fmax(r.sim.t_end, 3.0 * dt);
    cp_run run;
    cp_run_init(&run);
    assert_int_equal(cp_simulate(solver, &r, 0, &run, &err), CP_OK);
    assert_rel(run.dt, dt, 1e-6);
    assert_near(run.e, e, 1e-6);
    cp_run_free(&run);
    return f;
}

/* The paper's test (dt 0.186 s, e 0.228): its trial-and-error values were
 * k = 73 kN/m, cd = 96 kN s/m^2. The paper's own runs with those values
 * report e = 0.232 (text) and 0.219 (Table 1), dt = 0.184 and 0.185 s, so
 * its k, cd are themselves uncertain by a few percent (k ~ 1/dt^2: 2 %
 * per 1 % of dt; cd carries the 6 % spread of e): 5 % and 10 %. */
static void paper_target(void **state)
{
    cp_solver *solver = *state;
    cp_case c;
    cp_case_default(&c);
    cp_fit f = fit_and_check(solver, &c, 0.186, 0.228);
    assert_rel(f.k, 73e3, 0.05);
    assert_rel(f.cd, 96e3, 0.10);
}

/* The practical range of targets from the default start, paper vehicles,
 * a = b = c = 1, d = 3, no braking. */
static void grid_basic_exponents(void **state)
{
    cp_solver *solver = *state;
    const double dts[] = {0.08, 0.12, 0.186, 0.25, 0.35};
    const double es[] = {0.05, 0.1, 0.228, 0.4, 0.55, 0.7};
    for (size_t i = 0; i < sizeof dts / sizeof dts[0]; i++)
        for (size_t j = 0; j < sizeof es / sizeof es[0]; j++) {
            cp_case c;
            cp_case_default(&c);
            fit_and_check(solver, &c, dts[i], es[j]);
        }
}

/* Table 2 exponents C (b = 2) and D (b = 0.25). */
static void grid_table2_exponents(void **state)
{
    cp_solver *solver = *state;
    const double bs[] = {2.0, 0.25};
    const double dts[] = {0.08, 0.186, 0.35};
    const double es[] = {0.05, 0.228, 0.7};
    for (size_t k = 0; k < 2; k++)
        for (size_t i = 0; i < 3; i++)
            for (size_t j = 0; j < 3; j++) {
                cp_case c;
                cp_case_default(&c);
                c.contact.b = bs[k];
                fit_and_check(solver, &c, dts[i], es[j]);
            }
}

/* Hunt-Crossley limit (a = b = c = 1, d = 0, no braking): with
 * xi = cd (v2 - v1) / k, (1 + xi) = (1 - e xi) exp((1 + e) xi) exactly. */
static double hunt_crossley_xi(double e)
{
    /* h(xi) = (1 - e xi) exp((1+e) xi) - (1 + xi): h(0) = 0, h'(0) = 0,
     * h''(0) = (1+e)^2 - 2 e (1+e) = 1 - e^2 > 0, h(1/e) < 0: bisect on
     * (0, 1/e) past the double root at 0. */
    double lo = 1e-6, hi = 1.0 / e;
    for (int i = 0; i < 200; i++) {
        double x = 0.5 * (lo + hi);
        double h = (1.0 - e * x) * exp((1.0 + e) * x) - (1.0 + x);
        if (h > 0.0)
            lo = x;
        else
            hi = x;
    }
    return 0.5 * (lo + hi);
}

static void hunt_crossley_closed_form(void **state)
{
    cp_solver *solver = *state;
    const double es[] = {0.1, 0.3, 0.6};
    for (size_t j = 0; j < 3; j++) {
        cp_case c;
        cp_case_default(&c);
        c.contact.d = 0.0;
        cp_fit f = fit_and_check(solver, &c, 0.2, es[j]);
        assert_rel(f.cd * 1.08 / f.k, hunt_crossley_xi(es[j]), 1e-5);
    }
}

/* Unbraked scaling: doubling dt at the same e divides k and cd by 4. */
static void duration_scaling(void **state)
{
    cp_solver *solver = *state;
    cp_case c;
    cp_case_default(&c);
    cp_fit f1 = fit_and_check(solver, &c, 0.1, 0.3);
    cp_fit f2 = fit_and_check(solver, &c, 0.2, 0.3);
    assert_rel(f2.k, f1.k / 4.0, 1e-5);
    assert_rel(f2.cd, f1.cd / 4.0, 1e-5);
}

/* With braking (the paper's Fig 14: the striking car braked, f = 0.35,
 * dt = 0.15 s, e = 0.26) the fit is a genuine 2-D problem. */
static void braked_striking_car(void **state)
{
    cp_solver *solver = *state;
    cp_case c;
    cp_case_default(&c);
    c.striking.brake = 0.35;
    fit_and_check(solver, &c, 0.15, 0.26);
}

static void unreachable_and_bad_targets(void **state)
{
    cp_solver *solver = *state;
    cp_case c;
    cp_case_default(&c);
    cp_fit f;
    cp_error err;
    assert_int_equal(cp_fit_solve(solver, &c, 0.186, 1.0, &f, &err), CP_ERR_UNREACHABLE);
    assert_non_null(strstr(err.msg, "cannot be reached"));
    assert_int_equal(cp_fit_solve(solver, &c, 0.186, 1.3, &f, &err), CP_ERR_UNREACHABLE);
    assert_int_equal(cp_fit_solve(solver, &c, 0.186, 0.0, &f, &err), CP_ERR_UNREACHABLE);
    assert_int_equal(cp_fit_solve(solver, &c, 0.0, 0.2, &f, &err), CP_ERR_INPUT);
    assert_int_equal(cp_fit_solve(solver, &c, 0.186, (double)NAN, &f, &err), CP_ERR_INPUT);
    c.striking.speed = 0.0; /* no closing speed: no collision */
    assert_int_equal(cp_fit_solve(solver, &c, 0.186, 0.2, &f, &err), CP_ERR_INPUT);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(paper_target),
        cmocka_unit_test(grid_basic_exponents),
        cmocka_unit_test(grid_table2_exponents),
        cmocka_unit_test(hunt_crossley_closed_form),
        cmocka_unit_test(duration_scaling),
        cmocka_unit_test(braked_striking_car),
        cmocka_unit_test(unreachable_and_bad_targets),
    };
    return cmocka_run_group_tests_name("engine_fit", tests, cp_test_solver_setup, cp_test_solver_teardown);
}
