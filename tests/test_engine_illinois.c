/* test_engine_illinois.c — the Illinois root finder (engine/illinois.h)
 * against roots known in closed form: x^3 - 2 (the cube root of 2),
 * cos x - x (the Dottie number 0.7390851332151607), x - 0.3 beside a
 * region where f is NaN, x^10 - 1 (on which plain regula falsi crawls from
 * one end), a root at a bracket end, no sign change, the iteration limit
 * and a failing function.
 */
#include "support/testutil.h"

#include <math.h>

#include "engine/illinois.h"

typedef struct probe {
    double (*g)(double);
    int calls;
    int fail_at; /* the call that fails (0: none) */
} probe;

static cp_status probe_fn(void *ctx, double x, double *fx)
{
    probe *p = ctx;
    p->calls++;
    if (p->calls == p->fail_at)
        return CP_ERR_SOLVER;
    *fx = p->g(x);
    return CP_OK;
}

static double cube_minus_2(double x) { return x * x * x - 2.0; }
static double cos_minus_x(double x) { return cos(x) - x; }
static double tenth_minus_1(double x) { return pow(x, 10.0) - 1.0; }
static double x_minus_1(double x) { return x - 1.0; }
static double square_plus_1(double x) { return x * x + 1.0; }
static double nan_above(double x) { return x <= 0.6 ? x - 0.3 : (double)NAN; }

/* Search [a, b] for a zero of g; f is evaluated here for the ends. */
static cp_illinois_status run(probe *p, double a, double b, double xtol, double ftol,
                              int max_iter, cp_illinois_result *r)
{
    cp_illinois_opts o = {xtol, ftol, max_iter};
    return cp_illinois(probe_fn, p, a, p->g(a), b, p->g(b), &o, r);
}

/* The root lies in the final bracket, whose ends have the signs they had. */
static void assert_bracket(const cp_illinois_result *r, double root)
{
    assert_true(r->lo <= root && root <= r->hi);
}

static void cube_root_of_2(void **state)
{
    (void)state;
    probe p = {cube_minus_2, 0, 0};
    cp_illinois_result r;
    assert_int_equal(run(&p, 1.0, 2.0, 0.0, 1e-14, 100, &r), CP_ILLINOIS_ROOT);
    /* |x - root| <= ftol / f'(root) = 1e-14 / (3 * 2^(2/3)) */
    assert_near(r.x, cbrt(2.0), 3e-15);
    assert_true(fabs(r.fx) <= 1e-14);
    assert_int_equal(r.iter, p.calls);
    assert_int_equal(r.fn_status, CP_OK);
    /* superlinear (order 1.44): far fewer steps than bisection's 47 */
    assert_true(r.iter <= 15);
}

static void dottie_number_either_order(void **state)
{
    (void)state;
    const double root = 0.7390851332151607;
    for (int k = 0; k < 2; k++) {
        probe p = {cos_minus_x, 0, 0};
        cp_illinois_result r;
        double a = k ? 1.0 : 0.0, b = k ? 0.0 : 1.0;
        assert_int_equal(run(&p, a, b, 1e-15, 0.0, 100, &r), CP_ILLINOIS_ROOT);
        assert_near(r.x, root, 2e-15);
        assert_true(r.lo <= r.hi);
        assert_true(r.hi - r.lo <= 1e-15 || r.fx == 0.0);
        assert_bracket(&r, root);
        /* f > 0 left of the root, as at the start */
        assert_true(r.flo > 0.0 && r.fhi <= 0.0);
    }
}

static void illinois_beats_regula_falsi(void **state)
{
    (void)state;
    /* Regula falsi keeps the end 1.3 for ever here and needs hundreds of
     * steps; the halving moves both ends. */
    probe p = {tenth_minus_1, 0, 0};
    cp_illinois_result r;
    assert_int_equal(run(&p, 0.0, 1.3, 1e-13, 0.0, 60, &r), CP_ILLINOIS_ROOT);
    assert_near(r.x, 1.0, 1e-13);
    assert_bracket(&r, 1.0);
    assert_true(r.hi < 1.3);
}

static void nan_counts_as_positive_and_is_bisected(void **state)
{
    (void)state;
    probe p = {nan_above, 0, 0};
    cp_illinois_result r;
    assert_int_equal(run(&p, 0.0, 1.0, 1e-14, 0.0, 100, &r), CP_ILLINOIS_ROOT);
    assert_near(r.x, 0.3, 1e-14);
    assert_bracket(&r, 0.3);
    assert_true(r.hi <= 0.6); /* the NaN end was replaced */
}

static void root_at_a_bracket_end(void **state)
{
    (void)state;
    probe p = {x_minus_1, 0, 0};
    cp_illinois_result r;
    assert_int_equal(run(&p, 1.0, 3.0, 1e-12, 0.0, 100, &r), CP_ILLINOIS_ROOT);
    assert_true(r.x == 1.0 && r.fx == 0.0);
    assert_int_equal(p.calls, 0);
    assert_int_equal(run(&p, -2.0, 1.0, 1e-12, 0.0, 100, &r), CP_ILLINOIS_ROOT);
    assert_true(r.x == 1.0 && r.fx == 0.0);
    assert_int_equal(p.calls, 0);
}

static void no_sign_change(void **state)
{
    (void)state;
    probe p = {square_plus_1, 0, 0};
    cp_illinois_result r;
    assert_int_equal(run(&p, -1.0, 1.0, 1e-12, 1e-12, 100, &r), CP_ILLINOIS_NO_SIGN_CHANGE);
    assert_int_equal(p.calls, 0);
    assert_int_equal(r.iter, 0);
    /* two NaN ends are on the same side too */
    probe q = {nan_above, 0, 0};
    assert_int_equal(run(&q, 0.7, 0.9, 1e-12, 1e-12, 100, &r), CP_ILLINOIS_NO_SIGN_CHANGE);
    assert_int_equal(q.calls, 0);
}

static void iteration_limit(void **state)
{
    (void)state;
    /* no tolerance can be met: the limit ends the search */
    probe p = {cube_minus_2, 0, 0};
    cp_illinois_result r;
    assert_int_equal(run(&p, 1.0, 2.0, 0.0, 0.0, 3, &r), CP_ILLINOIS_MAX_ITER);
    assert_int_equal(p.calls, 3);
    assert_int_equal(r.iter, 3);
    assert_bracket(&r, cbrt(2.0));
    assert_true(r.flo < 0.0 && r.fhi > 0.0);
    assert_true(r.hi - r.lo < 1.0);
    assert_int_equal(run(&p, 1.0, 2.0, 0.0, 0.0, 0, &r), CP_ILLINOIS_MAX_ITER);
    assert_int_equal(p.calls, 3);
}

static void failing_function(void **state)
{
    (void)state;
    probe p = {cube_minus_2, 0, 2};
    cp_illinois_result r;
    assert_int_equal(run(&p, 1.0, 2.0, 1e-14, 0.0, 100, &r), CP_ILLINOIS_FN_FAILED);
    assert_int_equal(r.fn_status, CP_ERR_SOLVER);
    assert_int_equal(p.calls, 2);
    assert_int_equal(r.iter, 2);
    assert_bracket(&r, cbrt(2.0)); /* what the first step left */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(cube_root_of_2),
        cmocka_unit_test(dottie_number_either_order),
        cmocka_unit_test(illinois_beats_regula_falsi),
        cmocka_unit_test(nan_counts_as_positive_and_is_bisected),
        cmocka_unit_test(root_at_a_bracket_end),
        cmocka_unit_test(no_sign_change),
        cmocka_unit_test(iteration_limit),
        cmocka_unit_test(failing_function),
    };
    return cmocka_run_group_tests_name("engine_illinois", tests, NULL, NULL);
}
