/*
 * test_engine_nonlinear.c — cp_simulate without braking (model.h), against
 * conservation laws and closed forms derived here, independently of the
 * engine:
 *   - momentum m1 v1 + m2 v2 is conserved and P = mbar (1 + e)(v2 - v1);
 *   - kinetic energy lost = damping dissipation + elastic energy left;
 *   - the linear law F = c d' + k d has the damped-oscillator pulse and its
 *     force returns to 0 where tan(wd t) = -c wd / (k - c sigma); its peak
 *     force and time, found between the samples, follow from the same form;
 *   - the Hunt-Crossley law (a = b = c = 1, d = 0) has the restitution that
 *     solves (1 + xi) = (1 - e xi) exp((1 + e) xi), xi = cd (v2 - v1) / k;
 *   - default tolerances agree with rtol 1e-12; the Runge-Kutta-Gill
 *     cross-check converges to the adaptive result at 4th order.
 */
#include "support/testutil.h"
#include "support/enginetest.h"

#include <math.h>
#include <string.h>

#include "crashpulse/model.h"

/* Tight settings for the closed-form checks: they test the model and the
 * event location, not the default tolerance (tested separately). */
static void tight(cp_case *c)
{
    c->sim.rtol = 1e-11;
    c->sim.atol = 1e-11;
}

static void momentum_and_impulse(void **state)
{
    (void)state;
    cp_solver *s = cp_test_solver();
    cp_run r;
    cp_run_init(&r);
    /* the base case and Table 2's pulse shapes B, C, D */
    const double shapes[][6] = {{1, 1, 1, 3, 73e3, 96e3},
                                {1, 1, 1, 1, 90.5e3, 215.5e3},
                                {1, 2, 1, 3, 73e3, 100.6e3},
                                {1, 0.25, 1, 3, 81.7e3, 95.8e3},
                                {1.5, 1, 0.5, 2, 4e5, 5e4}};
    for (size_t i = 0; i < sizeof shapes / sizeof shapes[0]; i++) {
        cp_case c;
        cp_case_default(&c);
        tight(&c);
        c.contact.a = shapes[i][0];
        c.contact.b = shapes[i][1];
        c.contact.c = shapes[i][2];
        c.contact.d = shapes[i][3];
        c.contact.k = shapes[i][4];
        c.contact.cd = shapes[i][5];
        c.struck.speed = 0.3; /* a moving target too */
        c.striking.speed = 1.6;
        cp_test_simulate_ok(s, &c, CP_SIM_CONTACT_ONLY, &r);
        double m1 = c.struck.mass, m2 = c.striking.mass, mbar = cp_case_mbar(&c);
        double p0 = m1 * 0.3 + m2 * 1.6;
        assert_rel(m1 * r.V1 + m2 * r.V2, p0, 1e-10);
        assert_rel(r.impulse, mbar * (1.0 + r.e) * (1.6 - 0.3), 1e-8);
        /* the impulse is integrated on its own; each car's momentum too */
        assert_rel(r.impulse, m1 * r.dv1, 1e-8);
        assert_rel(r.impulse, -m2 * r.dv2, 1e-8);
        assert_true(r.e > 0.0 && r.e < 1.0);
        assert_true(r.t_p > 0.0 && r.t_p < r.dt);
        assert_true(cp_test_find_event(&r, CP_EV_PEAK_COMPRESSION, 0) != NULL);
        /* no braking: the energy lost is in the damper and the crush */
        assert_rel(r.contact_dissipated + r.friction_work + r.elastic_stored, r.ke_lost, 1e-8);
        assert_rel(r.friction_work, 0.0, 0.0);
        assert_rel(r.pf1, 0.0, 0.0);
        /* the only force on each car is F */
        assert_rel(r.peak_accel1, r.peak_force / m1, 1e-12);
        assert_rel(r.peak_accel2, -r.peak_force / m2, 1e-12);
        assert_rel(r.avg_accel1, r.dv1 / r.dt, 1e-12);
    }
    cp_run_free(&r);
    cp_solver_free(s);
}

/* Closed form of the linear oscillator (MODEL.md "Checks that hold
 * exactly"): mbar d'' = -(c d' + k d) with d(0) = 0, d'(0) = v0. */
typedef struct lin_cf {
    double wd, sigma, v0, t_end;
} lin_cf;

static lin_cf linear_closed_form(double k, double cl, double mbar, double v0)
{
    lin_cf f;
    double wn = sqrt(k / mbar), zeta = cl / (2.0 * mbar * wn);
    f.wd = wn * sqrt(1.0 - zeta * zeta);
    f.sigma = zeta * wn;
    f.v0 = v0;
    /* F = 0: c cos(wd t) + (k - c sigma)/wd sin(wd t) = 0, wd t in (0, pi) */
    f.t_end = (M_PI - atan2(cl * f.wd, k - cl * f.sigma)) / f.wd;
    return f;
}

static double lin_d(const lin_cf *f, double t)
{
    return f->v0 / f->wd * exp(-f->sigma * t) * sin(f->wd * t);
}

static double lin_dd(const lin_cf *f, double t)
{
    return f->v0 * exp(-f->sigma * t)
           * (cos(f->wd * t) - f->sigma / f->wd * sin(f->wd * t));
}

/* The default case with the linear law F = c d' + k d (a = b = 1,
 * c = d = 0), tight tolerances and 1 ms samples. */
static void linear_case(cp_case *c, double k, double cl)
{
    cp_case_default(c);
    tight(c);
    c->contact.a = c->contact.b = 1.0;
    c->contact.c = c->contact.d = 0.0;
    c->contact.k = k;
    c->contact.cd = cl;
    c->sim.sample = 1e-3;
}

static void linear_law_closed_form(void **state)
{
    (void)state;
    cp_solver *s = cp_test_solver();
    cp_run r;
    cp_run_init(&r);
    const double kc[][2] = {{73e3, 2000.0}, {150e3, 9000.0}, {40e3, 500.0}};
    for (size_t i = 0; i < 3; i++) {
        cp_case c;
        linear_case(&c, kc[i][0], kc[i][1]);
        cp_test_simulate_ok(s, &c, CP_SIM_HISTORY, &r);
        double v0 = c.striking.speed - c.struck.speed;
        lin_cf f = linear_closed_form(kc[i][0], kc[i][1], cp_case_mbar(&c), v0);
        assert_int_equal(r.end_reason, CP_END_FORCE);
        assert_rel(r.dt, f.t_end, 1e-9);
        assert_rel(r.e, -lin_dd(&f, f.t_end) / v0, 1e-8);
        assert_rel(r.elastic_stored, 0.5 * kc[i][0] * pow(lin_d(&f, f.t_end), 2), 1e-7);
        /* the whole pulse, sample by sample */
        double dmax = v0 / f.wd;
        size_t checked = 0;
        for (size_t j = 0; j < r.hist.n; j++) {
            double t = r.hist.t[j];
            if (t > r.dt)
                break;
            assert_near(r.hist.delta[j], lin_d(&f, t), 1e-8 * dmax);
            assert_near(r.hist.ddelta[j], lin_dd(&f, t), 1e-8 * v0);
            checked++;
        }
        assert_true(checked > 50);
    }
    cp_run_free(&r);
    cp_solver_free(s);
}

/* The peak force of the linear law, between samples: F = c d' + k d is
 * largest where c d'' + k d' = 0, which with the closed form above is
 * tan(wd t) = wd (k - 2 sigma c) / (k sigma - c (sigma^2 - wd^2)). Without
 * braking each car's only force is F, so the peak accelerations come at the
 * same time. A maximum taken from the 1 ms samples alone would be off by
 * about F'' (0.25 ms)^2 / 2, some 1e-3 of the peak. */
static void linear_law_peak_force(void **state)
{
    (void)state;
    cp_solver *s = cp_test_solver();
    cp_run r;
    cp_run_init(&r);
    const double kc[][2] = {{73e3, 2000.0}, {150e3, 9000.0}, {40e3, 500.0}};
    for (size_t i = 0; i < 3; i++) {
        for (int hist = 0; hist < 2; hist++) {
            cp_case c;
            linear_case(&c, kc[i][0], kc[i][1]);
            cp_test_simulate_ok(s, &c, hist ? CP_SIM_HISTORY : CP_SIM_CONTACT_ONLY, &r);
            double k = kc[i][0], cl = kc[i][1];
            double v0 = c.striking.speed - c.struck.speed;
            lin_cf f = linear_closed_form(k, cl, cp_case_mbar(&c), v0);
            double sg = f.sigma, wd = f.wd;
            double tp = atan2(wd * (k - 2.0 * sg * cl), k * sg - cl * (sg * sg - wd * wd)) / wd;
            double fp = cl * lin_dd(&f, tp) + k * lin_d(&f, tp);
            assert_true(tp > 0.0 && tp < f.t_end);
            assert_rel(r.t_peak_force, tp, 1e-9);
            assert_rel(r.peak_force, fp, 1e-10);
            assert_rel(r.t_peak_accel1, tp, 1e-9);
            assert_rel(r.t_peak_accel2, tp, 1e-9);
            assert_rel(r.peak_accel1, fp / c.struck.mass, 1e-10);
            assert_rel(r.peak_accel2, -fp / c.striking.mass, 1e-10);
        }
    }
    cp_run_free(&r);
    cp_solver_free(s);
}

/* Hunt-Crossley restitution from (1 + xi) = (1 - e xi) exp((1 + e) xi),
 * solved by bisection: the left side minus the right is negative at e = 0
 * and positive at e = min(1, 1/xi). */
static double hunt_crossley_e(double xi)
{
    double lo = 0.0, hi = xi > 1.0 ? 1.0 / xi : 1.0;
    for (int i = 0; i < 200; i++) {
        double e = 0.5 * (lo + hi);
        double g = (1.0 + xi) - (1.0 - e * xi) * exp((1.0 + e) * xi);
        if (g < 0.0)
            lo = e;
        else
            hi = e;
    }
    return 0.5 * (lo + hi);
}

static void hunt_crossley_limit(void **state)
{
    (void)state;
    cp_solver *s = cp_test_solver();
    cp_run r;
    cp_run_init(&r);
    const double cases[][4] = {/* m1, m2, v2, cd */
                               {1287, 1637, 1.08, 96e3},
                               {1000, 3000, 2.0, 50e3},
                               {2000, 500, 0.5, 120e3},
                               {1500, 1500, 4.0, 20e3}};
    for (size_t i = 0; i < 4; i++) {
        cp_case c;
        cp_case_default(&c);
        tight(&c);
        c.struck.mass = cases[i][0];
        c.striking.mass = cases[i][1];
        c.striking.speed = cases[i][2];
        c.contact.cd = cases[i][3];
        c.contact.a = c.contact.b = c.contact.c = 1.0;
        c.contact.d = 0.0;
        cp_test_simulate_ok(s, &c, CP_SIM_CONTACT_ONLY, &r);
        double xi = c.contact.cd * c.striking.speed / c.contact.k;
        /* F = d (cd d' + k) reaches 0 with d: the crush ends the contact */
        assert_int_equal(r.end_reason, CP_END_CRUSH);
        assert_rel(r.e, hunt_crossley_e(xi), 1e-7);
        assert_near(r.elastic_stored, 0.0, 1e-9);
    }
    cp_run_free(&r);
    cp_solver_free(s);
}

/* Default tolerances against rtol 1e-12 (case.h promises 1e-6). */
static void default_tolerance_agrees(void **state)
{
    (void)state;
    cp_solver *s = cp_test_solver();
    cp_run a, b;
    cp_run_init(&a);
    cp_run_init(&b);
    const double shapes[][6] = {{1, 1, 1, 3, 73e3, 96e3},
                                {1, 2, 1, 3, 73e3, 100.6e3},
                                {1, 0.25, 1, 3, 81.7e3, 95.8e3},
                                {1, 1, 0, 0, 73e3, 2000}};
    for (size_t i = 0; i < 4; i++) {
        cp_case c;
        cp_case_default(&c);
        c.contact.a = shapes[i][0];
        c.contact.b = shapes[i][1];
        c.contact.c = shapes[i][2];
        c.contact.d = shapes[i][3];
        c.contact.k = shapes[i][4];
        c.contact.cd = shapes[i][5];
        cp_test_simulate_ok(s, &c, CP_SIM_CONTACT_ONLY, &a);
        c.sim.rtol = 1e-12;
        c.sim.atol = 1e-12;
        cp_test_simulate_ok(s, &c, CP_SIM_CONTACT_ONLY, &b);
        assert_rel(a.dt, b.dt, 1e-6);
        assert_rel(a.e, b.e, 1e-6);
        assert_rel(a.dv1, b.dv1, 1e-6);
        assert_rel(a.dv2, b.dv2, 1e-6);
    }
    cp_run_free(&a);
    cp_run_free(&b);
    cp_solver_free(s);
}

/* b = 2 (Table 2 C): F approaches 0 tangentially. A root finder on F alone
 * would place dt with an error of order sqrt(tolerance) (3e-4 at 1e-7);
 * on F/d the crossing is transversal and dt follows the integration error,
 * within a modest multiple of the tolerance (here 100). */
static void quadratic_damping_dt_is_stable(void **state)
{
    (void)state;
    cp_solver *s = cp_test_solver();
    cp_run r;
    cp_run_init(&r);
    cp_case c;
    cp_case_default(&c);
    c.contact.b = 2.0;
    c.contact.cd = 100.6e3;
    c.sim.rtol = 1e-13;
    c.sim.atol = 1e-13;
    cp_test_simulate_ok(s, &c, CP_SIM_CONTACT_ONLY, &r);
    double dt_ref = r.dt;
    const double rtols[] = {1e-7, 1e-9, 1e-11};
    for (int i = 0; i < 3; i++) {
        c.sim.rtol = c.sim.atol = rtols[i];
        cp_test_simulate_ok(s, &c, CP_SIM_CONTACT_ONLY, &r);
        assert_rel(r.dt, dt_ref, 100.0 * rtols[i]);
    }
    cp_run_free(&r);
    cp_solver_free(s);
}

static void history_samples_and_events(void **state)
{
    (void)state;
    cp_solver *s = cp_test_solver();
    cp_run r;
    cp_run_init(&r);
    cp_case c;
    cp_case_default(&c);
    c.sim.sample = 1e-4;
    cp_test_simulate_ok(s, &c, CP_SIM_HISTORY, &r);
    const cp_history *h = &r.hist;
    assert_true(h->n >= 6001);
    assert_rel(h->t[0], 0.0, 0.0);
    assert_rel(h->t[h->n - 1], c.sim.t_end, 1e-12);
    for (size_t i = 1; i < h->n; i++)
        assert_true(h->t[i] >= h->t[i - 1]);
    /* every multiple of the sampling interval is there */
    size_t j = 0;
    for (long k = 0; k <= 6000; k++) {
        double want = k * c.sim.sample;
        while (j < h->n && h->t[j] < want - 1e-12)
            j++;
        assert_true(j < h->n);
        assert_near(h->t[j], want, 1e-12);
    }
    /* and every event instant, exactly */
    for (size_t e = 0; e < r.n_events; e++) {
        int found = 0;
        for (size_t i = 0; i < h->n && !found; i++)
            found = h->t[i] == r.events[e].t;
        assert_true(found);
    }
    /* the run goes on after separation: free flight, no force */
    assert_rel(h->force[h->n - 1], 0.0, 0.0);
    assert_rel(h->v1[h->n - 1], r.V1, 1e-12);
    /* the peak force is the largest force anywhere, found between samples */
    double fmax = 0.0, dmax = 0.0;
    for (size_t i = 0; i < h->n; i++) {
        fmax = fmax > h->force[i] ? fmax : h->force[i];
        dmax = dmax > h->delta[i] ? dmax : h->delta[i];
    }
    assert_true(fmax <= r.peak_force * (1.0 + 1e-12));
    assert_rel(fmax, r.peak_force, 1e-6);
    assert_true(dmax <= r.max_crush * (1.0 + 1e-12));
    assert_rel(dmax, r.max_crush, 1e-6);
    /* the same run without history has the same results (to rounding: the
     * root finder's brackets start at the output times) */
    cp_run q;
    cp_run_init(&q);
    cp_test_simulate_ok(s, &c, 0, &q);
    assert_rel(q.dt, r.dt, 1e-12);
    assert_rel(q.e, r.e, 1e-12);
    assert_int_equal(q.hist.n, 0);
    cp_run_free(&q);
    cp_run_free(&r);
    cp_solver_free(s);
}

/* A solver keeps nothing between runs that changes a result. */
static void solver_reuse_is_stateless(void **state)
{
    (void)state;
    cp_solver *s = cp_test_solver();
    cp_run a, b;
    cp_run_init(&a);
    cp_run_init(&b);
    cp_case c, other;
    cp_case_default(&c);
    cp_case_default(&other);
    other.struck.brake = 0.35;
    other.contact.b = 2.0;
    cp_test_simulate_ok(s, &c, 0, &a);
    cp_test_simulate_ok(s, &other, CP_SIM_HISTORY, &b);
    cp_test_simulate_ok(s, &c, 0, &b);
    assert_rel(b.dt, a.dt, 0.0);
    assert_rel(b.e, a.e, 0.0);
    assert_rel(b.peak_force, a.peak_force, 0.0);
    assert_int_equal(b.n_events, a.n_events);
    assert_int_equal(b.hist.n, 0);
    cp_run_free(&a);
    cp_run_free(&b);
    cp_solver_free(s);
}

static void bad_input_and_solver_failure(void **state)
{
    (void)state;
    cp_solver *s = cp_test_solver();
    cp_run r;
    cp_run_init(&r);
    cp_error err;
    cp_case c;
    cp_case_default(&c);
    c.striking.speed = -1.0;
    assert_int_equal(cp_simulate(s, &c, 0, &r, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "striking.speed"));
    cp_case_default(&c);
    c.contact.k = 0.0 / 0.0;
    assert_int_equal(cp_simulate(s, &c, 0, &r, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "contact.k"));
    /* a step limit too small for the pulse */
    cp_case_default(&c);
    c.sim.max_steps = 10;
    assert_int_equal(cp_simulate(s, &c, 0, &r, &err), CP_ERR_SOLVER);
    assert_non_null(strstr(err.msg, "step limit"));
    /* the solver is still usable after a failure */
    cp_case_default(&c);
    cp_test_simulate_ok(s, &c, 0, &r);
    assert_true(isfinite(r.dt) && r.dt > 0.0);
    cp_run_free(&r);
    cp_solver_free(s);
}

/* The paper's fixed-step Runge-Kutta-Gill converges to the adaptive result
 * at 4th order (events located inside the step). */
static void rkg_converges(void **state)
{
    (void)state;
    cp_solver *s = cp_test_solver();
    cp_run r;
    cp_run_init(&r);
    for (int braked = 0; braked < 2; braked++) {
        cp_case c;
        cp_case_default(&c);
        c.struck.brake = braked ? 0.35 : 0.0;
        c.sim.rtol = c.sim.atol = 1e-12;
        cp_test_simulate_ok(s, &c, CP_SIM_CONTACT_ONLY, &r);
        double dt_ref = r.dt, dv_ref = r.dv2;
        c.sim.integrator = CP_INTEGRATOR_RKG;
        double err_prev = 0.0;
        const double steps[] = {2e-3, 1e-3, 5e-4};
        for (int i = 0; i < 3; i++) {
            c.sim.rkg_step = steps[i];
            cp_test_simulate_ok(s, &c, CP_SIM_CONTACT_ONLY, &r);
            double e = fabs(r.dt - dt_ref) / dt_ref + fabs(r.dv2 - dv_ref) / fabs(dv_ref);
            if (i > 0 && err_prev > 1e-12)
                assert_true(e < err_prev / 8.0); /* 4th order: /16 per halving */
            err_prev = e;
        }
        assert_true(err_prev < 1e-7);
    }
    cp_run_free(&r);
    cp_solver_free(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(momentum_and_impulse),
        cmocka_unit_test(linear_law_closed_form),
        cmocka_unit_test(linear_law_peak_force),
        cmocka_unit_test(hunt_crossley_limit),
        cmocka_unit_test(default_tolerance_agrees),
        cmocka_unit_test(quadratic_damping_dt_is_stable),
        cmocka_unit_test(history_samples_and_events),
        cmocka_unit_test(solver_reuse_is_stateless),
        cmocka_unit_test(bad_input_and_solver_failure),
        cmocka_unit_test(rkg_converges),
    };
    return cmocka_run_group_tests_name("engine_nonlinear", tests, NULL, NULL);
}
