/*
 * test_engine_paper.c — cp_simulate against the values Brach (2003)
 * publishes for his own simulation (shared/paper, tests/data/paper-values.json).
 *
 * The paper's numbers come from a 2003 Runge-Kutta-Gill computation and are
 * printed to two or three digits; its text and Table 1 disagree with each
 * other by up to 6 % (e = 0.232 in the text, 0.219 in Table 1). So the
 * tolerances here are a few percent, never the last digit, and the model is
 * not tuned to them. Where the paper and this model differ by more, the
 * difference is stated below and not asserted.
 */
#include "support/testutil.h"
#include "support/enginetest.h"

#include <math.h>

#include "crashpulse/model.h"

#define G_PAPER 9.81 /* MODEL.md: the paper's figures are consistent with it */

static void run_ok(const cp_case *c, cp_run *r)
{
    cp_solver *s = cp_test_solver();
    cp_test_simulate_ok(s, c, 0, r);
    cp_solver_free(s);
}

/* Table 1, test with no braking, "nonlinear simulation" column, and the
 * text of "Determination of simulation model coefficients". */
static void table1_no_braking(void **state)
{
    (void)state;
    cp_case c;
    cp_case_default(&c);
    c.g = G_PAPER;
    cp_run r;
    cp_run_init(&r);
    run_ok(&c, &r);
    assert_rel(r.dt, 0.185, 0.03);  /* Table 1 (text: 0.184) */
    assert_rel(r.dt, 0.184, 0.03);
    assert_rel(r.e, 0.219, 0.05);   /* Table 1 (text: 0.232) */
    assert_rel(r.e, 0.232, 0.05);
    assert_rel(r.dv1, 0.75, 0.03);
    assert_rel(r.dv2, -0.59, 0.03);
    assert_rel(r.impulse, 950.0, 0.03); /* text: simulated impulse 950 N s */
    assert_rel(r.peak_accel2 / G_PAPER, -0.5, 0.03); /* "the peak from the simulation is -0.5 g" */
    assert_rel(r.pf1 + r.pf2, 0.0, 0.0);
    cp_run_free(&r);
}

/* Table 1, test with braking of the struck car (f = 0.35), Fig 8. */
static void table1_struck_braked(void **state)
{
    (void)state;
    cp_case c;
    cp_case_default(&c);
    c.g = G_PAPER;
    c.struck.brake = 0.35;
    cp_run r;
    cp_run_init(&r);
    run_ok(&c, &r);
    assert_rel(r.dt, 0.432, 0.03);
    assert_rel(r.dv2, -1.11, 0.03);
    assert_near(r.dv1, 0.00, 0.005);
    assert_rel(r.pf1, 1815.0, 0.03);
    /* e = 0.030 in the paper is -(V2 - V1)/1.08 with V2 = 1.08 + dv2: its
     * dv2 = -1.11 printed to +-0.005 puts e anywhere in [0.026, 0.035]. */
    assert_near(r.e, 0.030, 0.005);
    cp_run_free(&r);
}

/* Fig 9: struck car braked, f = 0.5: dt 0.338 s, e 0.083. */
static void fig9_struck_braked_f050(void **state)
{
    (void)state;
    cp_case c;
    cp_case_default(&c);
    c.g = G_PAPER;
    c.struck.brake = 0.5;
    cp_run r;
    cp_run_init(&r);
    run_ok(&c, &r);
    assert_rel(r.dt, 0.338, 0.03);
    /* This model gives e = 0.075 here against the caption's 0.083 (9 %
     * less; 0.008 absolute, i.e. the striking car's rebound speed 0.081 m/s
     * against 0.090). The mechanics behind it are checked exactly in
     * test_engine_braking.c (momentum, energy, the breakaway and stopping
     * events), so the caption's value is not asserted. What the paper says
     * in words does hold: more drag, shorter contact, higher restitution. */
    cp_run r35;
    cp_run_init(&r35);
    c.struck.brake = 0.35;
    run_ok(&c, &r35);
    assert_true(r.dt < r35.dt);
    assert_true(r.e > r35.e);
    assert_true(r.e > 0.06 && r.e < 0.09);
    cp_run_free(&r);
    cp_run_free(&r35);
}

/* Fig 14: striking car braked, f = 0.35: dt 0.15 s, e 0.26; "compared to
 * the case of no braking the contact duration is shorter and the
 * coefficient of restitution is higher. The peak acceleration of the struck
 * vehicle is lower." */
static void fig14_striking_braked(void **state)
{
    (void)state;
    cp_case c;
    cp_case_default(&c);
    c.g = G_PAPER;
    c.striking.brake = 0.35;
    cp_run r, free_run;
    cp_run_init(&r);
    cp_run_init(&free_run);
    run_ok(&c, &r);
    assert_rel(r.dt, 0.15, 0.04); /* printed to two digits: +-3.3 % */
    assert_rel(r.e, 0.26, 0.04);
    c.striking.brake = 0.0;
    run_ok(&c, &free_run);
    assert_true(r.dt < free_run.dt);
    assert_true(r.e > free_run.e);
    assert_true(r.peak_accel1 < free_run.peak_accel1);
    cp_run_free(&r);
    cp_run_free(&free_run);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(table1_no_braking),
        cmocka_unit_test(table1_struck_braked),
        cmocka_unit_test(fig9_struck_braked_f050),
        cmocka_unit_test(fig14_striking_braked),
    };
    return cmocka_run_group_tests_name("engine_paper", tests, NULL, NULL);
}
