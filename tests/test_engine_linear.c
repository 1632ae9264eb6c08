/* test_engine_linear.c — the linear model and curves A and B (linear.h).
 *
 * Expected values come from Eq 2-3 as printed in the paper and from the
 * closed form of the free damped oscillator, derived here independently:
 * with wn^2 = k/mbar, zeta = c/(2 mbar wn), wd = wn sqrt(1 - zeta^2),
 *     d(t) = (v0/wd) exp(-zeta wn t) sin(wd t),
 * the force c d' + k d = -mbar d'' vanishes at the inflection of d(t):
 * d'' is proportional to sin(wd t - 2 th) with cos th = zeta, so the pulse
 * ends at wd t = 2 acos(zeta), where d' = -v0 exp(-zeta wn t).
 */
#include "support/testutil.h"
#include "support/enginetest.h"

#include <math.h>
#include <string.h>

#include "crashpulse/linear.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* Closed form of the unbraked pulse (file comment). */
static void oscillator_pulse(double k, double c, double mbar, double *dt, double *e)
{
    double wn = sqrt(k / mbar), zeta = c / (2.0 * mbar * wn);
    double wd = wn * sqrt(1.0 - zeta * zeta);
    *dt = 2.0 * acos(zeta) / wd;
    *e = exp(-zeta * wn * *dt);
}

/* Eq 2, 3 written out from the paper for given k, c. */
static void eq23(double k, double c, double mbar, double *dt, double *e)
{
    double wn = sqrt(k / mbar), zeta = c / (2.0 * mbar * wn);
    *dt = M_PI / (wn * sqrt(1.0 - zeta * zeta));
    *e = exp(-M_PI * zeta / sqrt(1.0 - zeta * zeta));
}

static void nominal_matches_eq23(void **state)
{
    (void)state;
    double mbar = 1287.0 * 1637.0 / (1287.0 + 1637.0);
    double dt, e, dt2, e2;
    cp_linear_nominal(73e3, 5e3, mbar, &dt, &e);
    eq23(73e3, 5e3, mbar, &dt2, &e2);
    assert_rel(dt, dt2, 1e-14);
    assert_rel(e, e2, 1e-14);
    /* Undamped: the half period pi sqrt(mbar/k), e = 1. */
    cp_linear_nominal(73e3, 0.0, mbar, &dt, &e);
    assert_rel(dt, M_PI * sqrt(mbar / 73e3), 1e-14);
    assert_rel(e, 1.0, 1e-15);
}

static void from_nominal_round_trip(void **state)
{
    (void)state;
    double mbar = 720.5, k, c, dt, e;
    const double dts[] = {0.08, 0.187, 0.35}, es[] = {0.05, 0.228, 0.7, 0.95};
    for (size_t i = 0; i < 3; i++)
        for (size_t j = 0; j < 4; j++) {
            assert_int_equal(cp_linear_from_nominal(dts[i], es[j], mbar, &k, &c, NULL), CP_OK);
            eq23(k, c, mbar, &dt, &e);
            assert_rel(dt, dts[i], 1e-12);
            assert_rel(e, es[j], 1e-12);
        }
    cp_error err;
    assert_int_equal(cp_linear_from_nominal(0.187, 1.0, mbar, &k, &c, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "restitution"));
    assert_int_equal(cp_linear_from_nominal(0.187, 0.0, mbar, &k, &c, &err), CP_ERR_INPUT);
    assert_int_equal(cp_linear_from_nominal(-1.0, 0.2, mbar, &k, &c, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "duration"));
    assert_int_equal(cp_linear_from_nominal((double)NAN, 0.2, mbar, &k, &c, &err), CP_ERR_INPUT);
}

static void linear_case_replaces_law(void **state)
{
    (void)state;
    cp_case c, l;
    cp_case_default(&c);
    cp_linear_case(&c, 1e5, 2e3, &l);
    assert_rel(l.contact.k, 1e5, 0);
    assert_rel(l.contact.cd, 2e3, 0);
    assert_rel(l.contact.a, 1.0, 0);
    assert_rel(l.contact.b, 1.0, 0);
    assert_rel(l.contact.c, 0.0, 0);
    assert_rel(l.contact.d, 0.0, 0);
    assert_rel(l.striking.mass, c.striking.mass, 0);
    assert_int_equal(cp_case_validate(&l, NULL), CP_OK);
}

/* Curve A for the paper's Fig 7 target: Eq 2-3 give the target back, and
 * the simulated pulse is the oscillator's closed form. */
static void curve_a_paper_target(void **state)
{
    cp_solver *solver = *state;
    cp_case c;
    cp_case_default(&c);
    double mbar = 1287.0 * 1637.0 / 2924.0, v0 = 1.08;
    cp_linear a;
    cp_linear_init(&a);
    cp_error err;
    assert_int_equal(cp_linear_curve_a(solver, &c, 0.187, 0.228, CP_SIM_HISTORY, &a, &err),
                     CP_OK);
    assert_rel(a.dt_nominal, 0.187, 1e-12); /* Fig 7: "Eq 2 and 3 give 0.187, 0.228" */
    assert_rel(a.e_nominal, 0.228, 1e-12);
    double dt, e;
    eq23(a.k, a.c, mbar, &dt, &e);
    assert_rel(dt, 0.187, 1e-12);
    assert_rel(e, 0.228, 1e-12);
    /* The decay envelope exp(-c t / 2 mbar) over the half period is e:
     * c = 2 mbar ln(1/e) / dt. */
    assert_rel(a.c, 2.0 * mbar * log(1.0 / 0.228) / 0.187, 1e-12);

    oscillator_pulse(a.k, a.c, mbar, &dt, &e);
    assert_rel(a.run.dt, dt, 1e-6);
    assert_rel(a.run.e, e, 1e-6);
    assert_int_equal(a.run.end_reason, CP_END_FORCE);
    /* No braking: P = mbar (1 + e) v0 (MODEL.md, exact). */
    assert_rel(a.run.impulse, mbar * (1.0 + a.run.e) * v0, 1e-6);

    /* The crush history against d(t) = (v0/wd) exp(-zeta wn t) sin(wd t). */
    double wn = sqrt(a.k / mbar), zeta = a.c / (2.0 * mbar * wn);
    double wd = wn * sqrt(1.0 - zeta * zeta), dmax = v0 / wd;
    size_t checked = 0;
    for (size_t i = 0; i < a.run.hist.n; i++) {
        double t = a.run.hist.t[i];
        if (t < 0.0 || t > a.run.dt)
            continue;
        double want = (v0 / wd) * exp(-zeta * wn * t) * sin(wd * t);
        assert_near(a.run.hist.delta[i], want, 1e-6 * dmax);
        checked++;
    }
    assert_true(checked > 100);
    cp_linear_free(&a);
}

/* Damping ratio whose pulse ends with restitution e: zeta q(zeta) = ln(1/e)
 * with q = 2 acos(zeta)/sqrt(1 - zeta^2), increasing in zeta (bisection). */
static double zeta_of_pulse_e(double e)
{
    double lo = 1e-9, hi = 1.0 - 1e-12;
    for (int i = 0; i < 200; i++) {
        double z = 0.5 * (lo + hi);
        double h = z * 2.0 * acos(z) / sqrt(1.0 - z * z);
        if (h < log(1.0 / e))
            lo = z;
        else
            hi = z;
    }
    return 0.5 * (lo + hi);
}

/* Curve B without braking: the simulated pulse ends at the target, and k, c
 * are the closed form's. */
static void curve_b_paper_target(void **state)
{
    cp_solver *solver = *state;
    cp_case c;
    cp_case_default(&c);
    double mbar = 1287.0 * 1637.0 / 2924.0;
    cp_linear b;
    cp_linear_init(&b);
    cp_error err;
    assert_int_equal(cp_linear_curve_b(solver, &c, 0.187, 0.228, 0, &b, &err), CP_OK);
    assert_rel(b.run.dt, 0.187, 1e-6);
    assert_near(b.run.e, 0.228, 1e-6);
    assert_int_equal(b.run.end_reason, CP_END_FORCE);

    double zeta = zeta_of_pulse_e(0.228);
    double wn = 2.0 * acos(zeta) / (0.187 * sqrt(1.0 - zeta * zeta));
    assert_rel(b.k, mbar * wn * wn, 1e-5);
    assert_rel(b.c, 2.0 * mbar * zeta * wn, 1e-5);
    /* Same envelope argument as curve A: c = 2 mbar ln(1/e) / dt. */
    assert_rel(b.c, 2.0 * mbar * log(1.0 / 0.228) / 0.187, 1e-5);

    /* Eq 2-3 of the result (the paper prints 0.491 s and 0.019 for its
     * curve B; MODEL.md's definition gives these instead). */
    double dt, e;
    eq23(b.k, b.c, mbar, &dt, &e);
    assert_rel(b.dt_nominal, dt, 1e-12);
    assert_rel(b.e_nominal, e, 1e-12);
    assert_true(b.dt_nominal > 0.187);
    assert_true(b.e_nominal < 0.228);
    cp_linear_free(&b);
}

/* Curve B with braking (the striking car braked, as in the paper's Fig 14):
 * the reported k, c re-simulated give the target. */
static void curve_b_braked(void **state)
{
    cp_solver *solver = *state;
    cp_case c;
    cp_case_default(&c);
    c.striking.brake = 0.35;
    cp_linear b;
    cp_linear_init(&b);
    cp_error err;
    assert_int_equal(cp_linear_curve_b(solver, &c, 0.15, 0.26, 0, &b, &err), CP_OK);
    cp_case l;
    cp_linear_case(&c, b.k, b.c, &l);
    cp_run r;
    cp_run_init(&r);
    assert_int_equal(cp_simulate(solver, &l, 0, &r, &err), CP_OK);
    assert_rel(r.dt, 0.15, 1e-6);
    assert_near(r.e, 0.26, 1e-6);
    /* Braking breaks the unbraked closed form: it must differ from it. */
    double mbar = cp_case_mbar(&c), zeta = zeta_of_pulse_e(0.26);
    double wn = 2.0 * acos(zeta) / (0.15 * sqrt(1.0 - zeta * zeta));
    assert_true(fabs(b.k / (mbar * wn * wn) - 1.0) > 1e-3);
    cp_run_free(&r);
    cp_linear_free(&b);
}

/* theta in (0, pi/2) with tan(theta) = 2 theta / L, L = ln(1/e) < 2 (bisection:
 * tan(th)/th rises from 1 to infinity). */
static double theta_of(double L)
{
    double lo = 1e-12, hi = M_PI / 2.0 - 1e-12;
    for (int i = 0; i < 200; i++) {
        double th = 0.5 * (lo + hi);
        if (tan(th) / th < 2.0 / L)
            lo = th;
        else
            hi = th;
    }
    return 0.5 * (lo + hi);
}

/* Without braking curve B is curve A moved by a closed-form amount. Both
 * laws decay at sigma = c / (2 mbar), and each curve's e is the envelope
 * exp(-sigma dt) at its own end time dt (curve A: Eq 3 over the half period
 * dt; curve B: the rebound speed where the force returns to 0, file
 * comment), so c_A = c_B = 2 mbar ln(1/e) / dt. Their damped frequencies
 * differ: wd_A dt = pi (Eq 2), wd_B dt = 2 theta with cos theta = zeta_B,
 * so tan theta = wd_B / sigma = 2 theta / ln(1/e). With k = mbar (sigma^2 +
 * wd^2): k_A - k_B = mbar (pi^2 - 4 theta^2) / dt^2 (zeta_B < 1, e > e^-2). */
static void curve_b_is_curve_a_moved_without_braking(void **state)
{
    cp_solver *solver = *state;
    const double dts[] = {0.08, 0.187, 0.35}, es[] = {0.2, 0.228, 0.5, 0.8};
    const double masses[][2] = {{1287.0, 1637.0}, {900.0, 2400.0}};
    for (size_t m = 0; m < 2; m++)
        for (size_t i = 0; i < 3; i++)
            for (size_t j = 0; j < 4; j++) {
                cp_case c;
                cp_case_default(&c);
                c.struck.mass = masses[m][0];
                c.striking.mass = masses[m][1];
                double mbar = cp_case_mbar(&c), dt = dts[i], e = es[j];
                cp_linear a, b;
                cp_linear_init(&a);
                cp_linear_init(&b);
                cp_error err;
                assert_int_equal(cp_linear_curve_a(solver, &c, dt, e, 0, &a, &err), CP_OK);
                assert_int_equal(cp_linear_curve_b(solver, &c, dt, e, 0, &b, &err), CP_OK);
                /* the simulated pulse of curve B ends at the target */
                assert_rel(b.run.dt, dt, 1e-6);
                assert_near(b.run.e, e, 1e-6);
                assert_rel(b.c, a.c, 1e-6);
                assert_rel(a.c, 2.0 * mbar * log(1.0 / e) / dt, 1e-12);
                double th = theta_of(log(1.0 / e));
                assert_rel(a.k - b.k, mbar * (M_PI * M_PI - 4.0 * th * th) / (dt * dt), 1e-5);
                /* the closed form starts the search at the answer */
                assert_true(b.n_sims >= 2 && b.n_sims <= 4);
                assert_int_equal(a.n_sims, 1);
                assert_string_equal(a.detail, "");
                cp_linear_free(&a);
                cp_linear_free(&b);
            }
}

/* A curve B failure: CP_ERR_UNREACHABLE in one plain sentence with the
 * targets and the closest run, the solver's own text only in detail. */
static void assert_plain_unreachable(cp_status st, const cp_error *err, const cp_linear *b)
{
    assert_int_equal(st, CP_ERR_UNREACHABLE);
    const char *words[] = {"ARKODE", "ARK_", "arkStopTests", "cp_", "fit:", "k_L", "Root"};
    for (size_t i = 0; i < sizeof words / sizeof *words; i++)
        if (strstr(err->msg, words[i])) {
            print_error("message names \"%s\": %s\n", words[i], err->msg);
            fail();
        }
    assert_non_null(strstr(err->msg, "no linear spring-damper reproduces both the target"));
    assert_non_null(strstr(err->msg, "the closest found gave"));
    assert_null(strchr(err->msg, '\n'));
    assert_non_null(strstr(b->detail, "simulations"));
    assert_non_null(strstr(b->detail, "closest law"));
    assert_true(isfinite(b->k) && b->k > 0.0 && isfinite(b->c) && b->c > 0.0);
}

/* The braked scenarios of templates/brach2003.ini (g = 9.81), with the
 * targets cp_analyze gives them: the nonlinear run's dt and e (the struck-
 * braked test's measured e = -0.620 is no restitution of an oscillator).
 * Curve B either matches them or says plainly that it cannot, within the
 * cap. */
static void curve_b_braked_paper_scenarios(void **state)
{
    cp_solver *solver = *state;
    const double brakes[][2] = {{0.35, 0.0}, {0.50, 0.0}, {0.0, 0.35}};
    for (size_t i = 0; i < 3; i++) {
        cp_case c;
        cp_case_default(&c);
        c.g = 9.81;
        c.struck.brake = brakes[i][0];
        c.striking.brake = brakes[i][1];
        cp_run nl;
        cp_run_init(&nl);
        cp_test_simulate_ok(solver, &c, 0, &nl);
        cp_linear b;
        cp_linear_init(&b);
        cp_error err;
        cp_error_clear(&err);
        cp_status st = cp_linear_curve_b(solver, &c, nl.dt, nl.e, CP_SIM_HISTORY, &b, &err);
        assert_true(b.n_sims > 0 && b.n_sims <= CP_LINEAR_B_MAX_SIMS);
        assert_non_null(strstr(b.detail, "simulations"));
        if (st == CP_OK) {
            assert_rel(b.run.dt, nl.dt, 1e-6);
            assert_near(b.run.e, nl.e, 1e-6);
            assert_true(b.run.hist.n > 100);
        } else {
            assert_plain_unreachable(st, &err, &b);
        }
        cp_linear_free(&b);
        cp_run_free(&nl);
    }
}

/* Struck car braked hard (f1 = 0.6) at 6 mph, the nonlinear run's target:
 * the cars slide to rest as one, and only a law stiff enough to lock the
 * bumpers gives so long a pulse with so little rebound. Curve B finds it
 * (k_L in the MN/m, millimetres of crush): the definition's answer,
 * however implausible as a bumper. */
static void curve_b_locked_pulse(void **state)
{
    cp_solver *solver = *state;
    cp_case c;
    cp_case_default(&c);
    c.struck.brake = 0.6;
    c.striking.speed = 2.68224;
    cp_run nl;
    cp_run_init(&nl);
    cp_test_simulate_ok(solver, &c, 0, &nl);
    cp_linear b;
    cp_linear_init(&b);
    cp_error err;
    assert_int_equal(cp_linear_curve_b(solver, &c, nl.dt, nl.e, 0, &b, &err), CP_OK);
    assert_rel(b.run.dt, nl.dt, 1e-6);
    assert_near(b.run.e, nl.e, 1e-6);
    assert_true(b.n_sims <= CP_LINEAR_B_MAX_SIMS);
    /* the struck car stops before the contact ends */
    const cp_event *stop = cp_test_find_event(&b.run, CP_EV_STOP, 1);
    assert_non_null(stop);
    assert_true(stop->t < b.run.dt);
    assert_true(b.k > 1e6);
    assert_true(b.run.max_crush < 0.01);
    cp_linear_free(&b);
    cp_run_free(&nl);
}

/* Over braked cases of all kinds, with targets from nonlinear runs (often
 * out of the linear law's reach) and from linear laws (in reach by
 * construction): never more runs than the cap, and a miss is a plain
 * CP_ERR_UNREACHABLE. A law's own target is always found. */
static void curve_b_never_exceeds_the_cap(void **state)
{
    cp_solver *solver = *state;
    const double f[][2] = {{0.35, 0.0}, {0.7, 0.0}, {0.0, 0.5}, {0.5, 0.2}, {0.2, 0.6}};
    const double v[] = {0.6, 1.08, 2.5};
    const double law[][2] = {{1e5, 1e4}, {4e5, 3e4}};
    int checked = 0, found = 0;
    for (size_t i = 0; i < sizeof f / sizeof *f; i++)
        for (size_t j = 0; j < sizeof v / sizeof *v; j++) {
            cp_case c;
            cp_case_default(&c);
            c.g = 9.81;
            c.struck.brake = f[i][0];
            c.striking.brake = f[i][1];
            c.striking.speed = v[j];
            cp_run r;
            cp_run_init(&r);
            for (size_t k = 0; k < 3; k++) {
                cp_case src = c;
                if (k > 0)
                    cp_linear_case(&c, law[k - 1][0], law[k - 1][1], &src);
                cp_test_simulate_ok(solver, &src, CP_SIM_CONTACT_ONLY, &r);
                if (!(r.e > 0.0 && r.e < 1.0))
                    continue;
                cp_linear b;
                cp_linear_init(&b);
                cp_error err;
                cp_error_clear(&err);
                cp_status st = cp_linear_curve_b(solver, &c, r.dt, r.e, 0, &b, &err);
                assert_true(b.n_sims > 0 && b.n_sims <= CP_LINEAR_B_MAX_SIMS);
                if (st == CP_OK) {
                    assert_rel(b.run.dt, r.dt, 1e-6);
                    assert_near(b.run.e, r.e, 1e-6);
                    found++;
                } else {
                    if (k > 0)
                        print_error("a linear law's own target missed: f1 %g f2 %g v %g: %s\n",
                                    c.struck.brake, c.striking.brake, c.striking.speed,
                                    err.msg);
                    assert_int_equal(k, 0);
                    assert_plain_unreachable(st, &err, &b);
                }
                checked++;
                cp_linear_free(&b);
            }
            cp_run_free(&r);
        }
    assert_true(checked >= 30);
    assert_true(found >= checked / 2);
}

/* The paper's struck-braked scenario (f1 = 0.35) and its nonlinear run's
 * dt and e: no linear law gets there (laws a little stiffer than the
 * closest jump to pulses that end before the struck car stops). The search
 * sees it before the cap, and says so plainly. */
static void curve_b_unreachable_stops_early(void **state)
{
    cp_solver *solver = *state;
    cp_case c;
    cp_case_default(&c);
    c.g = 9.81;
    c.struck.brake = 0.35;
    cp_run nl;
    cp_run_init(&nl);
    cp_test_simulate_ok(solver, &c, 0, &nl);
    cp_linear b;
    cp_linear_init(&b);
    cp_error err;
    cp_status st = cp_linear_curve_b(solver, &c, nl.dt, nl.e, 0, &b, &err);
    assert_plain_unreachable(st, &err, &b);
    assert_true(b.n_sims < CP_LINEAR_B_MAX_SIMS);
    assert_null(strstr(b.detail, "budget"));
    cp_linear_free(&b);
    cp_run_free(&nl);
}

static void curve_b_rejects_impossible_targets(void **state)
{
    cp_solver *solver = *state;
    cp_case c;
    cp_case_default(&c);
    cp_linear b;
    cp_linear_init(&b);
    cp_error err;
    assert_int_equal(cp_linear_curve_b(solver, &c, 0.187, 1.2, 0, &b, &err),
                     CP_ERR_UNREACHABLE);
    assert_non_null(strstr(err.msg, "restitution"));
    assert_int_equal(cp_linear_curve_b(solver, &c, 0.187, 1.0, 0, &b, &err),
                     CP_ERR_UNREACHABLE);
    assert_int_equal(cp_linear_curve_b(solver, &c, 0.187, (double)NAN, 0, &b, &err), CP_ERR_INPUT);
    assert_int_equal(cp_linear_curve_b(solver, &c, 0.0, 0.2, 0, &b, &err), CP_ERR_INPUT);
    assert_int_equal(cp_linear_curve_a(solver, &c, 0.187, 0.0, 0, &b, &err), CP_ERR_INPUT);
    cp_linear_free(&b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(nominal_matches_eq23),
        cmocka_unit_test(from_nominal_round_trip),
        cmocka_unit_test(linear_case_replaces_law),
        cmocka_unit_test(curve_a_paper_target),
        cmocka_unit_test(curve_b_paper_target),
        cmocka_unit_test(curve_b_braked),
        cmocka_unit_test(curve_b_is_curve_a_moved_without_braking),
        cmocka_unit_test(curve_b_braked_paper_scenarios),
        cmocka_unit_test(curve_b_locked_pulse),
        cmocka_unit_test(curve_b_never_exceeds_the_cap),
        cmocka_unit_test(curve_b_unreachable_stops_early),
        cmocka_unit_test(curve_b_rejects_impossible_targets),
    };
    return cmocka_run_group_tests_name("engine_linear", tests, cp_test_solver_setup, cp_test_solver_teardown);
}
