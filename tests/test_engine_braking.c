/*
 * test_engine_braking.c — Coulomb braking in cp_simulate (paper Eq 4, 5,
 * MODEL.md "Braking"). Expected values come from closed forms and from an
 * independent fixed-step RK4 integration of the one-mass problem written
 * here: while the braked struck car is held, it is a wall, and the striking
 * car follows m2 d'' = -F(d, d') - F_B2 alone.
 */
#include "support/testutil.h"
#include "support/enginetest.h"

#include <math.h>
#include <string.h>

#include "crashpulse/model.h"

/* One mass m2 against a wall, before peak compression (c_d = cd), with
 * drag2 = f2 g: d'' = -(cd d' d + k d)/m2 - drag2 (a = b = c = 1). RK4 with
 * a fixed small step; stops where stop(d, d') changes sign and returns the
 * time, located by linear interpolation between steps. */
typedef double (*wall_fn)(double d, double dd, const double *p);

static void wall_rhs(const double *p, const double *y, double *f)
{
    double k = p[0], cd = p[1], m2 = p[2], drag2 = p[3];
    f[0] = y[1];
    f[1] = -(cd * y[1] * y[0] + k * y[0]) / m2 - drag2;
}

static double wall_until(const double *p, double v0, wall_fn stop)
{
    double y[2] = {0.0, v0}, h = 2e-6, t = 0.0;
    double g0 = stop(y[0], y[1], p);
    for (int n = 0; n < 10000000; n++) {
        double k1[2], k2[2], k3[2], k4[2], w[2], yn[2];
        wall_rhs(p, y, k1);
        for (int i = 0; i < 2; i++) w[i] = y[i] + 0.5 * h * k1[i];
        wall_rhs(p, w, k2);
        for (int i = 0; i < 2; i++) w[i] = y[i] + 0.5 * h * k2[i];
        wall_rhs(p, w, k3);
        for (int i = 0; i < 2; i++) w[i] = y[i] + h * k3[i];
        wall_rhs(p, w, k4);
        for (int i = 0; i < 2; i++)
            yn[i] = y[i] + h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
        double g1 = stop(yn[0], yn[1], p);
        if ((g0 < 0.0) != (g1 < 0.0))
            return t + h * g0 / (g0 - g1);
        g0 = g1;
        y[0] = yn[0];
        y[1] = yn[1];
        t += h;
    }
    return -1.0;
}

/* F - f1 m1 g: where the held struck car breaks loose (p[4] = f1 m1 g) */
static double force_minus_limit(double d, double dd, const double *p)
{
    return p[1] * dd * d + p[0] * d - p[4];
}

static double closing_rate(double d, double dd, const double *p)
{
    (void)d;
    (void)p;
    return dd;
}

/* Table 1 braked case (f = 0.35 on the struck car), Fig 8: the struck car
 * stays still until F exceeds f m1 g (~25 ms in the paper). */
static void struck_car_breaks_loose(void **state)
{
    (void)state;
    cp_solver *s = cp_test_solver();
    cp_run r;
    cp_run_init(&r);
    cp_case c;
    cp_case_default(&c);
    c.g = 9.81;
    c.struck.brake = 0.35;
    c.sim.sample = 1e-4;
    cp_test_simulate_ok(s, &c, CP_SIM_HISTORY, &r);
    double limit = 0.35 * c.struck.mass * c.g;
    const cp_event *b = cp_test_find_event(&r, CP_EV_BREAKAWAY, 1);
    assert_non_null(b);
    double p[5] = {c.contact.k, c.contact.cd, c.striking.mass, 0.0, limit};
    double t_wall = wall_until(p, c.striking.speed, force_minus_limit);
    assert_true(t_wall > 0.0);
    assert_rel(b->t, t_wall, 1e-6);
    assert_true(b->t > 0.015 && b->t < 0.035); /* "about 25 ms" */
    /* the recorded history: held exactly still, and F = f m1 g at the event */
    int seen = 0;
    for (size_t i = 0; i < r.hist.n && r.hist.t[i] <= b->t; i++) {
        assert_rel(r.hist.x1[i], 0.0, 0.0);
        assert_rel(r.hist.v1[i], 0.0, 0.0);
        if (r.hist.t[i] < b->t)
            assert_rel(r.hist.a1[i], 0.0, 0.0);
        if (r.hist.t[i] == b->t) {
            assert_rel(r.hist.force[i], limit, 1e-6);
            /* sliding starts from zero acceleration: F equals the drag */
            assert_near(r.hist.a1[i], 0.0, 1e-6 * limit / c.struck.mass);
            seen = 1;
        }
    }
    assert_true(seen);
    cp_run_free(&r);
    cp_solver_free(s);
}

/* Table 1 braked: the struck car is pushed, slides, stops and is held while
 * the unbraked striking car rebounds off it. The striking car cannot be held
 * at rest, so the collision ends when F returns to 0 with a small e > 0 (the
 * paper's 0.030), not by MODEL.md's both-at-rest rule. */
static void struck_braked_table1_mechanics(void **state)
{
    (void)state;
    cp_solver *s = cp_test_solver();
    cp_run r;
    cp_run_init(&r);
    cp_case c;
    cp_case_default(&c);
    c.g = 9.81;
    c.struck.brake = 0.35;
    cp_test_simulate_ok(s, &c, CP_SIM_HISTORY, &r);
    double m1 = c.struck.mass, m2 = c.striking.mass;
    const cp_event *stop = cp_test_find_event(&r, CP_EV_STOP, 1);
    assert_non_null(stop);
    assert_true(stop->t < r.dt);
    assert_int_equal(r.end_reason, CP_END_FORCE);
    assert_rel(r.V1, 0.0, 0.0); /* held: exactly zero */
    /* no average acceleration, so no peak-to-average ratio */
    assert_rel(r.avg_accel1, 0.0, 0.0);
    assert_true(isnan(r.ratio1));
    assert_true(r.e > 0.0 && r.e < 0.1);
    /* momentum of each car with its own external impulses: the struck car's
     * drag always points backwards here, the striking car has none */
    assert_near(m1 * r.dv1, r.impulse - r.pf1, 1e-8 * r.impulse);
    assert_rel(m2 * r.dv2, -r.impulse, 1e-8);
    /* energy: damper + friction work + crush */
    assert_rel(r.contact_dissipated + r.friction_work + r.elastic_stored, r.ke_lost, 1e-7);
    assert_true(r.friction_work > 0.0);
    /* the friction work is f m1 g times the distance slid, all forward */
    size_t i_stop = 0;
    for (size_t i = 0; i < r.hist.n; i++)
        if (r.hist.t[i] == stop->t)
            i_stop = i;
    assert_rel(r.friction_work, 0.35 * m1 * c.g * r.hist.x1[i_stop], 1e-9);
    /* every event instant up to the end time is sampled */
    for (size_t e = 0; e < r.n_events; e++) {
        if (r.events[e].t > c.sim.t_end)
            continue;
        int found = 0;
        for (size_t i = 0; i < r.hist.n && !found; i++)
            found = r.hist.t[i] == r.events[e].t;
        assert_true(found);
    }
    cp_run_free(&r);
    cp_solver_free(s);
}

/* Both cars braked hard enough that the striking car is held when it stops
 * at peak compression, while the struck car never breaks loose: both at
 * rest in contact ends the collision with e = 0 (MODEL.md). Before that the
 * struck car is a wall, so dt is where the one-mass problem has d' = 0. */
static void both_at_rest_in_contact(void **state)
{
    (void)state;
    cp_solver *s = cp_test_solver();
    cp_run r;
    cp_run_init(&r);
    cp_case c;
    cp_case_default(&c);
    c.struck.brake = 0.9;
    c.striking.brake = 0.6;
    cp_test_simulate_ok(s, &c, CP_SIM_HISTORY, &r);
    double p[5] = {c.contact.k, c.contact.cd, c.striking.mass, 0.6 * c.g, 0.0};
    double t_stop = wall_until(p, c.striking.speed, closing_rate);
    assert_int_equal(r.end_reason, CP_END_REST);
    assert_rel(r.e, 0.0, 0.0);
    assert_rel(r.V1, 0.0, 0.0);
    assert_rel(r.V2, 0.0, 0.0);
    assert_rel(r.dt, t_stop, 1e-6);
    assert_rel(r.t_p, r.dt, 1e-9); /* the coincident events */
    assert_true(r.peak_force < 0.9 * c.struck.mass * c.g);
    assert_null(cp_test_find_event(&r, CP_EV_BREAKAWAY, 1));
    assert_non_null(cp_test_find_event(&r, CP_EV_STOP, 2));
    assert_non_null(cp_test_find_event(&r, CP_EV_REST_IN_CONTACT, 0));
    /* held forever: the history stays put to the end time */
    const cp_history *h = &r.hist;
    assert_rel(h->t[h->n - 1], c.sim.t_end, 1e-12);
    assert_rel(h->v2[h->n - 1], 0.0, 0.0);
    assert_rel(h->force[h->n - 1], c.contact.k * h->delta[h->n - 1], 1e-12);
    /* momentum: everything the striking car had went into the brakes */
    assert_rel(c.striking.mass * r.dv2, -r.impulse - r.pf2, 1e-8);
    assert_rel(r.pf1, r.impulse, 1e-8);
    cp_run_free(&r);
    cp_solver_free(s);
}

/* Fig 14: the striking car braked, f = 0.35, the struck car free. The
 * striking car slides forward throughout, so its friction impulse is
 * f m2 g dt, and after separation it stops at V2 / (f g) later. */
static void striking_car_braked(void **state)
{
    (void)state;
    cp_solver *s = cp_test_solver();
    cp_run r;
    cp_run_init(&r);
    cp_case c;
    cp_case_default(&c);
    c.g = 9.81;
    c.striking.brake = 0.35;
    cp_test_simulate_ok(s, &c, 0, &r);
    double m1 = c.struck.mass, m2 = c.striking.mass;
    assert_true(r.V2 > 0.0);
    assert_rel(r.pf2, 0.35 * m2 * c.g * r.dt, 1e-10);
    assert_rel(m1 * r.dv1, r.impulse, 1e-8);
    assert_rel(m2 * r.dv2, -r.impulse - r.pf2, 1e-8);
    assert_rel(r.contact_dissipated + r.friction_work + r.elastic_stored, r.ke_lost, 1e-7);
    const cp_event *stop = cp_test_find_event(&r, CP_EV_STOP, 2);
    assert_non_null(stop);
    assert_rel(stop->t, r.dt + r.V2 / (0.35 * c.g), 1e-8);
    assert_null(cp_test_find_event(&r, CP_EV_ALL_AT_REST, 0)); /* the struck car rolls on */
    cp_run_free(&r);
    cp_solver_free(s);
}

/* A second impact: the struck car lightly braked slides on after the
 * separation and slows, the unbraked striking car coasts and catches up.
 * After separation both motions are closed forms: the crush is
 * d(tau) = d_s + (V2 - V1) tau + f1 g tau^2 / 2 while the struck car slides. */
static void second_impact_detected(void **state)
{
    (void)state;
    cp_solver *s = cp_test_solver();
    cp_run r;
    cp_run_init(&r);
    cp_case c;
    cp_case_default(&c);
    c.struck.brake = 0.02;
    c.sim.t_end = 3.0;
    cp_test_simulate_ok(s, &c, CP_SIM_HISTORY, &r);
    double d_s = -1.0;
    for (size_t i = 0; i < r.hist.n; i++)
        if (r.hist.t[i] == r.dt)
            d_s = r.hist.delta[i];
    assert_true(d_s > 0.0);
    double a = 0.5 * 0.02 * c.g, b = r.V2 - r.V1;
    double disc = b * b - 4.0 * a * d_s;
    assert_true(disc > 0.0); /* the crush does go back through zero */
    double tau2 = (-b + sqrt(disc)) / (2.0 * a);
    assert_true(tau2 < r.V1 / (0.02 * c.g)); /* still sliding then */
    assert_true(r.second_impact);
    assert_rel(r.t_second_impact, r.dt + tau2, 1e-8);
    const cp_event *ev = cp_test_find_event(&r, CP_EV_SECOND_IMPACT, 0);
    assert_non_null(ev);
    assert_rel(ev->t, r.t_second_impact, 0.0);
    /* results stay those of the first contact */
    assert_true(r.dt < 0.3);
    cp_run_free(&r);
    cp_solver_free(s);
}

/* Default tolerances against rtol 1e-12 with braking. */
static void braked_tolerance_agrees(void **state)
{
    (void)state;
    cp_solver *s = cp_test_solver();
    cp_run a, b;
    cp_run_init(&a);
    cp_run_init(&b);
    const double brakes[][2] = {{0.35, 0.0}, {0.5, 0.0}, {0.0, 0.35}, {0.9, 0.6}, {0.1, 0.1}};
    for (size_t i = 0; i < sizeof brakes / sizeof brakes[0]; i++) {
        cp_case c;
        cp_case_default(&c);
        c.struck.brake = brakes[i][0];
        c.striking.brake = brakes[i][1];
        cp_test_simulate_ok(s, &c, CP_SIM_CONTACT_ONLY, &a);
        c.sim.rtol = c.sim.atol = 1e-12;
        cp_test_simulate_ok(s, &c, CP_SIM_CONTACT_ONLY, &b);
        assert_rel(a.dt, b.dt, 1e-6);
        /* e near 0 is a difference of speeds: compare it on the scale of 1 */
        assert_near(a.e, b.e, 1e-6);
        assert_near(a.dv1, b.dv1, 1e-6 * c.striking.speed);
        assert_near(a.dv2, b.dv2, 1e-6 * c.striking.speed);
    }
    cp_run_free(&a);
    cp_run_free(&b);
    cp_solver_free(s);
}

/* Both cars braked, f = 0.35: the striking car stops, the struck car is
 * pushed on at its friction limit by the spring against the growing damping
 * and only creeps to rest asymptotically. sim.rest_speed ends the collision
 * where its speed falls below the threshold: both at rest, e = 0 exactly. */
static void creep_ends_at_rest_speed(void **state)
{
    (void)state;
    cp_solver *s = cp_test_solver();
    cp_run r;
    cp_run_init(&r);
    cp_case c;
    cp_case_default(&c);
    c.struck.brake = 0.35;
    c.striking.brake = 0.35;
    double prev_dt = 0.0;
    const double speeds[] = {1e-2, 1e-3, 1e-4};
    for (size_t k = 0; k < 3; k++) {
        c.sim.rest_speed = speeds[k];
        cp_test_simulate_ok(s, &c, CP_SIM_HISTORY, &r);
        assert_int_equal(r.end_reason, CP_END_REST);
        assert_true(r.e == 0.0 && !signbit(r.e));
        assert_rel(r.V1, 0.0, 0.0);
        assert_rel(r.V2, 0.0, 0.0);
        const cp_event *ev = cp_test_find_event(&r, CP_EV_CREEP_STOP, 1);
        assert_non_null(ev);
        assert_rel(ev->t, r.dt, 0.0);
        assert_non_null(cp_test_find_event(&r, CP_EV_STOP, 2));
        /* the struck car was still faster than the threshold just before */
        const cp_history *h = &r.hist;
        size_t i = 0;
        while (i + 1 < h->n && h->t[i + 1] < r.dt)
            i++;
        assert_true(h->v1[i] >= speeds[k] * (1.0 - 1e-6));
        /* the friction that takes the creeping car to rest is in its
         * friction impulse and work: momentum and energy balance exactly */
        double m1 = c.struck.mass, m2 = c.striking.mass;
        double scale = m2 * c.striking.speed;
        assert_true(fabs(m1 * r.dv1 - (r.impulse - r.pf1)) <= 1e-9 * scale);
        assert_true(fabs(m2 * r.dv2 - (-r.impulse - r.pf2)) <= 1e-9 * scale);
        double ke0 = 0.5 * m2 * c.striking.speed * c.striking.speed;
        assert_true(fabs(r.ke_lost - (r.contact_dissipated + r.friction_work +
                                      r.elastic_stored)) <= 1e-6 * ke0);
        /* a lower threshold cuts the creep later */
        assert_true(r.dt > prev_dt);
        prev_dt = r.dt;
    }
    cp_run_free(&r);
    cp_solver_free(s);
}

/* With the rest speed off, a braked car that creeps against its friction
 * limit makes the run fail with a sentence, not a hang or NaN. */
static void creeping_fails_clearly(void **state)
{
    (void)state;
    cp_solver *s = cp_test_solver();
    cp_run r;
    cp_run_init(&r);
    cp_case c;
    cp_case_default(&c);
    c.g = 9.81;
    c.struck.brake = 0.35;
    c.striking.brake = 0.35;
    c.sim.max_steps = 3000;
    c.sim.rest_speed = 0.0;
    cp_error err;
    assert_int_equal(cp_simulate(s, &c, 0, &r, &err), CP_ERR_SOLVER);
    assert_non_null(strstr(err.msg, "did not end"));
    cp_run_free(&r);
    cp_solver_free(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(struck_car_breaks_loose),
        cmocka_unit_test(struck_braked_table1_mechanics),
        cmocka_unit_test(both_at_rest_in_contact),
        cmocka_unit_test(striking_car_braked),
        cmocka_unit_test(second_impact_detected),
        cmocka_unit_test(braked_tolerance_agrees),
        cmocka_unit_test(creep_ends_at_rest_speed),
        cmocka_unit_test(creeping_fails_clearly),
    };
    return cmocka_run_group_tests_name("engine_braking", tests, NULL, NULL);
}
