/* test_engine_analysis.c — all models of one case (analysis.h).
 *
 * The analysis only wires the models together, so the checks are about the
 * wiring: which targets each model gets (MODEL.md, analysis.h), that every
 * model's result satisfies its own independent check (the linear pulses'
 * targets, the hand-solved momentum equations, P = mbar (1 + e) w), and
 * that a missing curve B or invalid linear target does not stop the rest.
 */
#include "support/testutil.h"
#include "support/enginetest.h"

#include <math.h>
#include <string.h>

#include "crashpulse/analysis.h"

static cp_opt opt(double v)
{
    cp_opt o = {1, v};
    return o;
}

/* No targets in the case: every model uses the nonlinear run's dt, e. */
static void defaults_follow_nonlinear_run(void **state)
{
    cp_solver *solver = *state;
    cp_case c;
    cp_case_default(&c);
    cp_analysis a;
    cp_analysis_init(&a);
    cp_error err;
    assert_int_equal(cp_analyze(solver, &c, 0, &a, &err), CP_OK);
    assert_rel(a.input.contact.k, c.contact.k, 0);
    assert_string_equal(a.input.name, c.name);

    cp_run r;
    cp_run_init(&r);
    assert_int_equal(cp_simulate(solver, &c, 0, &r, &err), CP_OK);
    assert_rel(a.nonlinear.dt, r.dt, 1e-12);
    assert_rel(a.nonlinear.e, r.e, 1e-12);
    double w = 1.08, mbar = cp_case_mbar(&c);
    assert_rel(a.nonlinear.impulse, mbar * (1.0 + r.e) * w, 1e-6);

    assert_int_equal(a.have_lin_a, 1);
    assert_rel(a.lin_a.dt_target, r.dt, 1e-12);
    assert_rel(a.lin_a.e_target, r.e, 1e-12);
    assert_rel(a.lin_a.dt_nominal, r.dt, 1e-10); /* curve A: Eq 2-3 hit the target */
    assert_rel(a.lin_a.e_nominal, r.e, 1e-10);
    assert_int_equal(a.have_lin_b, 1);
    assert_rel(a.lin_b.run.dt, r.dt, 1e-6); /* curve B: the pulse hits it */
    assert_near(a.lin_b.run.e, r.e, 1e-6);

    /* Impulse & momentum with the run's dt, e (Table 1): by hand. */
    assert_rel(a.momentum.dt, r.dt, 1e-12);
    assert_rel(a.momentum.e, r.e, 1e-12);
    assert_rel(a.momentum.dv1, 1637.0 * (1.0 + r.e) * w / 2924.0, 1e-12);
    assert_rel(a.momentum.dv2, -1287.0 * (1.0 + r.e) * w / 2924.0, 1e-12);
    cp_run_free(&r);
    cp_analysis_free(&a);
}

/* Experiment values are the linear targets unless the case sets its own;
 * momentum.dt / e override the run's. */
static void targets_in_order(void **state)
{
    cp_solver *solver = *state;
    cp_case c;
    cp_case_default(&c);
    c.experiment.dt = opt(0.186);
    c.experiment.e = opt(0.228);
    c.momentum_dt = opt(0.2);
    c.momentum_e = opt(0.3);
    cp_analysis a;
    cp_analysis_init(&a);
    cp_error err;
    assert_int_equal(cp_analyze(solver, &c, CP_SIM_HISTORY, &a, &err), CP_OK);
    assert_rel(a.lin_a.dt_target, 0.186, 0);
    assert_rel(a.lin_a.e_target, 0.228, 0);
    assert_rel(a.lin_b.run.dt, 0.186, 1e-6);
    assert_near(a.lin_b.run.e, 0.228, 1e-6);
    assert_true(a.nonlinear.hist.n > 10);
    assert_true(a.lin_a.run.hist.n > 10);
    assert_rel(a.momentum.dt, 0.2, 0);
    assert_rel(a.momentum.dv1, 1637.0 * 1.3 * 1.08 / 2924.0, 1e-12);
    cp_analysis_free(&a);

    c.linear_dt = opt(0.15);
    c.linear_e = opt(0.4);
    cp_analysis_init(&a);
    assert_int_equal(cp_analyze(solver, &c, 0, &a, &err), CP_OK);
    assert_rel(a.lin_a.dt_target, 0.15, 0);
    assert_rel(a.lin_b.dt_target, 0.15, 0);
    assert_rel(a.lin_b.run.dt, 0.15, 1e-6);
    assert_near(a.lin_b.run.e, 0.4, 1e-6);
    cp_analysis_free(&a);
}

/* The braked test's measured e is negative (Table 1: -0.620): no linear
 * curve can have it; the nonlinear and momentum models still run. */
/* The paper's braked test reports e = -0.620 (Table 1): no linear oscillator
 * has that restitution, so the curves take the nonlinear run's dt and e. */
static void unphysical_measured_target_falls_back(void **state)
{
    cp_solver *solver = *state;
    cp_case c;
    cp_case_default(&c);
    c.struck.brake = 0.35;
    c.experiment.dt = opt(0.432);
    c.experiment.e = opt(-0.620);
    cp_analysis a;
    cp_analysis_init(&a);
    cp_error err;
    assert_int_equal(cp_analyze(solver, &c, 0, &a, &err), CP_OK);
    assert_string_equal(a.lin_target_source, "nonlinear");
    assert_int_equal(a.have_lin_a, 1);
    assert_rel(a.lin_a.dt_target, a.nonlinear.dt, 1e-12);
    assert_rel(a.lin_a.e_target, a.nonlinear.e, 1e-12);
    assert_rel(a.momentum.dt, a.nonlinear.dt, 1e-12);
    cp_analysis_free(&a);
}

/* A target the case itself sets must be physical: validation says which key. */
static void invalid_linear_target_is_rejected(void **state)
{
    cp_solver *solver = *state;
    cp_case c;
    cp_case_default(&c);
    c.linear_dt = opt(0.2);
    c.linear_e = opt(1.5);
    cp_analysis a;
    cp_analysis_init(&a);
    cp_error err;
    /* linear.e = 1.5 is rejected by validation before any model runs */
    assert_int_equal(cp_analyze(solver, &c, 0, &a, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "linear.e"));
    cp_analysis_free(&a);
}

/* A purely elastic contact (cd = 0, a = 1): the pulse is half a period of
 * the undamped oscillator, dt = pi sqrt(mbar / k), with e = 1; the momentum
 * model takes the run's e even when integration puts it a hair above 1. */
static void elastic_contact(void **state)
{
    cp_solver *solver = *state;
    cp_case c;
    cp_case_default(&c);
    c.contact.cd = 0.0;
    cp_analysis a;
    cp_analysis_init(&a);
    cp_error err;
    assert_int_equal(cp_analyze(solver, &c, 0, &a, &err), CP_OK);
    double mbar = c.struck.mass * c.striking.mass / (c.struck.mass + c.striking.mass);
    assert_rel(a.nonlinear.dt, M_PI * sqrt(mbar / c.contact.k), 1e-7);
    assert_rel(a.nonlinear.e, 1.0, 1e-6);
    assert_int_equal(a.nonlinear.end_reason, CP_END_CRUSH);
    assert_rel(a.momentum.e_effective, 1.0, 1e-12);
    cp_analysis_free(&a);
}

static void rejects_bad_case(void **state)
{
    cp_solver *solver = *state;
    cp_case c;
    cp_case_default(&c);
    c.struck.mass = 0.0;
    cp_analysis a;
    cp_analysis_init(&a);
    cp_error err;
    assert_int_equal(cp_analyze(solver, &c, 0, &a, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "struck.mass"));
    cp_analysis_free(&a);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(defaults_follow_nonlinear_run),
        cmocka_unit_test(targets_in_order),
        cmocka_unit_test(unphysical_measured_target_falls_back),
        cmocka_unit_test(invalid_linear_target_is_rejected),
        cmocka_unit_test(elastic_contact),
        cmocka_unit_test(rejects_bad_case),
    };
    return cmocka_run_group_tests_name("engine_analysis", tests, cp_test_solver_setup, cp_test_solver_teardown);
}
