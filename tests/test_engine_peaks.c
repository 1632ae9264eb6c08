/* test_engine_peaks.c — peak speed changes and net friction impulses
 * (MODEL.md "Results of one run"): the struck car's largest speed change
 * when braking brings it back to rest in contact, and tire impulses that
 * balance each car's momentum in every braking configuration. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <cmocka.h>

#include "crashpulse/model.h"
#include "support/enginetest.h"
#include "support/testutil.h"

/* The struck car braked at 0.6, struck at 6 mph (2.68224 m/s exactly). */
static void braked_case(cp_case *c)
{
    cp_case_default(c);
    c->g = 9.81;
    c->struck.brake = 0.6;
    c->striking.speed = 6.0 * 1609.344 / 3600.0;
}

/* Linear interpolation of history column y at t. */
static double interp(const cp_history *h, const double *y, double t)
{
    for (size_t i = 1; i < h->n; i++)
        if (h->t[i] >= t && h->t[i - 1] <= t) {
            double w = h->t[i] > h->t[i - 1] ? (t - h->t[i - 1]) / (h->t[i] - h->t[i - 1]) : 0.0;
            return y[i - 1] + w * (y[i] - y[i - 1]);
        }
    fail_msg("t = %g outside the history", t);
    return (double)NAN;
}

/* Braked to rest in contact: dv1 at dt is 0, dv1_peak is the speed the car
 * reached. Checked against a densely sampled history (its largest v1) and
 * against the force balance at the peak: a1 = 0 there, so the contact
 * force equals the drag f1 m1 g. */
static void struck_braked_to_rest_keeps_its_peak(void **state)
{
    cp_solver *s = *state;
    cp_case c;
    braked_case(&c);
    c.sim.sample = 2e-5;
    cp_run r;
    cp_run_init(&r);
    cp_test_simulate_ok(s, &c, CP_SIM_HISTORY, &r);
    assert_non_null(cp_test_find_event(&r, CP_EV_STOP, 1));
    assert_rel(r.V1, 0.0, 0.0);
    assert_rel(r.dv1, 0.0, 0.0);
    assert_true(r.dv1_peak > 1.0); /* the issue's ~1.3 m/s */
    assert_true(r.t_dv1_peak > 0.0 && r.t_dv1_peak < r.dt);
    double vmax = -HUGE_VAL;
    for (size_t i = 0; i < r.hist.n && r.hist.t[i] <= r.dt; i++)
        if (r.hist.v1[i] > vmax)
            vmax = r.hist.v1[i];
    /* the peak is a maximum of a smooth v1: samples 20 us apart miss it by
     * at most a1' (dt/2)^2 / 2, far below 1e-6 m/s here */
    assert_true(vmax <= r.dv1_peak + 1e-9);
    assert_near(vmax, r.dv1_peak, 1e-6);
    double f = interp(&r.hist, r.hist.force, r.t_dv1_peak);
    assert_rel(f, c.struck.brake * c.struck.mass * c.g, 1e-3);
    /* the struck car's own pulse */
    assert_rel(r.avg_accel1_pulse, r.dv1_peak / r.t_dv1_peak, 1e-15);
    assert_rel(r.ratio1_pulse, r.peak_accel1 / r.avg_accel1_pulse, 1e-15);
    /* the striking car is not braked: its speed falls monotonically */
    assert_rel(r.dv2_peak, r.dv2, 0.0);
    assert_rel(r.t_dv2_peak, r.dt, 0.0);
    cp_run_free(&r);
}

/* Without braking both speeds change monotonically: the peaks are the
 * values at the end of contact, exactly. */
static void unbraked_peaks_are_the_end_values(void **state)
{
    cp_solver *s = *state;
    cp_case c;
    cp_case_default(&c);
    cp_run r;
    cp_run_init(&r);
    cp_test_simulate_ok(s, &c, 0, &r);
    assert_rel(r.dv1_peak, r.dv1, 0.0);
    assert_rel(r.dv2_peak, r.dv2, 0.0);
    assert_rel(r.t_dv1_peak, r.dt, 0.0);
    assert_rel(r.t_dv2_peak, r.dt, 0.0);
    assert_rel(r.avg_accel1_pulse, r.avg_accel1, 1e-15);
    assert_rel(r.pf_static1, 0.0, 0.0);
    assert_rel(r.pf_static2, 0.0, 0.0);
    cp_run_free(&r);
}

/* m1 dv1 = P - P_f1 and m2 dv2 = -P - P_f2 in every braking configuration,
 * including a striking car that stops in contact and is then held (its
 * holding force points forward: a negative static part). */
static void friction_impulses_balance_momentum(void **state)
{
    cp_solver *s = *state;
    static const struct {
        double f1, f2, v2;
        int held2; /* the striking car stops and is held in contact */
    } cfg[] = {
        {0.35, 0.0, 1.08, 0}, {0.0, 0.35, 1.08, 0}, {0.0, 0.7, 0.5, 1},
        {0.0, 0.7, 0.3, 1},   {0.6, 0.0, 2.68224, 0}, {0.2, 0.5, 2.0, 0},
    };
    for (size_t i = 0; i < sizeof cfg / sizeof cfg[0]; i++) {
        cp_case c;
        cp_case_default(&c);
        c.g = 9.81;
        c.struck.brake = cfg[i].f1;
        c.striking.brake = cfg[i].f2;
        c.striking.speed = cfg[i].v2;
        cp_run r;
        cp_run_init(&r);
        cp_test_simulate_ok(s, &c, 0, &r);
        double m1 = c.struck.mass, m2 = c.striking.mass;
        assert_near(m1 * r.dv1, r.impulse - r.pf1, 1e-9 * r.impulse);
        assert_near(m2 * r.dv2, -r.impulse - r.pf2, 1e-9 * r.impulse);
        /* never more than sliding the whole contact would take */
        assert_true(fabs(r.pf1) <= cfg[i].f1 * m1 * c.g * r.dt * (1.0 + 1e-12) + 1e-9);
        assert_true(fabs(r.pf2) <= cfg[i].f2 * m2 * c.g * r.dt * (1.0 + 1e-12) + 1e-9);
        if (cfg[i].held2) {
            const cp_event *stop = cp_test_find_event(&r, CP_EV_STOP, 2);
            assert_non_null(stop);
            assert_true(stop->t < r.dt);
            assert_true(r.pf_static2 < 0.0);
            /* sliding part: exactly f2 m2 g up to the stop */
            assert_rel(r.pf2 - r.pf_static2, cfg[i].f2 * m2 * c.g * stop->t, 1e-9);
        }
        cp_run_free(&r);
    }
}

/* Fig 8: the struck car is held until the force exceeds f1 m1 g; while held,
 * its tire force cancels the contact force, so the static part equals the
 * contact impulse up to breakaway. */
static void held_part_is_the_impulse_before_breakaway(void **state)
{
    cp_solver *s = *state;
    cp_case c;
    cp_case_default(&c);
    c.g = 9.81;
    c.struck.brake = 0.35;
    c.sim.sample = 1e-5;
    cp_run r;
    cp_run_init(&r);
    cp_test_simulate_ok(s, &c, CP_SIM_HISTORY, &r);
    const cp_event *go = cp_test_find_event(&r, CP_EV_BREAKAWAY, 1);
    assert_non_null(go);
    /* trapezoidal integral of the sampled force up to breakaway */
    double p = 0.0;
    for (size_t i = 1; i < r.hist.n && r.hist.t[i] <= go->t; i++)
        p += 0.5 * (r.hist.force[i] + r.hist.force[i - 1]) * (r.hist.t[i] - r.hist.t[i - 1]);
    /* plus the static part held after the car came to rest again */
    const cp_event *stop = cp_test_find_event(&r, CP_EV_STOP, 1);
    assert_non_null(stop);
    double q = 0.0;
    for (size_t i = 1; i < r.hist.n && r.hist.t[i] <= r.dt; i++)
        if (r.hist.t[i - 1] >= stop->t)
            q += 0.5 * (r.hist.force[i] + r.hist.force[i - 1]) * (r.hist.t[i] - r.hist.t[i - 1]);
    assert_rel(r.pf_static1, p + q, 1e-4);
    assert_true(r.pf_static1 > 0.0);
    cp_run_free(&r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(struck_braked_to_rest_keeps_its_peak),
        cmocka_unit_test(unbraked_peaks_are_the_end_values),
        cmocka_unit_test(friction_impulses_balance_momentum),
        cmocka_unit_test(held_part_is_the_impulse_before_breakaway),
    };
    return cmocka_run_group_tests_name("engine_peaks", tests, cp_test_solver_setup,
                                       cp_test_solver_teardown);
}
