/* test_engine_momentum.c — impulse and momentum (momentum.h).
 *
 * Expected values: the paper's Table 1 (impulse & momentum column, as
 * printed, with the paper's rounding), and the three equations of MODEL.md
 * solved by hand here:
 *   no braking:  dv1 = m2 (1+e) w / (m1+m2),  dv2 = -m1 (1+e) w / (m1+m2),
 *                P = mbar (1+e) w,  w = v2 - v1;
 *   full drag:   (m1+m2) V1 = m1 v1 + m2 v2 - Pf1 - Pf2 + m2 e w,
 *                P = m1 (V1 - v1) + Pf1.
 */
#include "support/testutil.h"

#include <math.h>
#include <string.h>

#include "crashpulse/momentum.h"

/* Table 1 vehicles: struck 1287 kg at rest, striking 1637 kg at 1.08 m/s.
 * The paper's numbers are consistent with g = 9.81. */
static void paper_case(cp_case *c)
{
    cp_case_default(c);
    c->g = 9.81;
}

static void no_braking_closed_form_and_table1(void **state)
{
    (void)state;
    cp_case c;
    paper_case(&c);
    const double m1 = 1287.0, m2 = 1637.0, w = 1.08, e = 0.219, dt = 0.185;
    cp_momentum m;
    cp_error err;
    assert_int_equal(cp_momentum_solve(&c, dt, e, &m, &err), CP_OK);
    assert_rel(m.dv1, m2 * (1.0 + e) * w / (m1 + m2), 1e-12);
    assert_rel(m.dv2, -m1 * (1.0 + e) * w / (m1 + m2), 1e-12);
    assert_rel(m.impulse, m1 * m2 / (m1 + m2) * (1.0 + e) * w, 1e-12);
    /* Momentum conserved, restitution exact, no friction. */
    assert_rel(m1 * m.V1 + m2 * m.V2, m2 * 1.08, 1e-12);
    assert_rel(m.e_effective, e, 1e-12);
    assert_rel(m.pf1, 0.0, 0);
    assert_rel(m.pf2, 0.0, 0);
    assert_int_equal(m.stopped1, 0);
    assert_int_equal(m.stopped2, 0);
    /* Table 1, no braking, impulse & momentum: dv2 -0.58, dv1 0.73 (two
     * decimals as printed; 0.737 rounds to 0.74, so the paper's last digit
     * is within 0.01). */
    assert_near(m.dv2, -0.58, 0.01);
    assert_near(m.dv1, 0.73, 0.01);
}

/* Table 1, struck car braked f = 0.35, with the column's dt = 0.411 s and
 * e = 0.030: Pf = f m1 g dt = 1815 N s, dv1 = 0.00. */
static void braked_table1(void **state)
{
    (void)state;
    cp_case c;
    paper_case(&c);
    c.struck.brake = 0.35;
    const double m1 = 1287.0, m2 = 1637.0, w = 1.08, e = 0.030, dt = 0.411;
    cp_momentum m;
    assert_int_equal(cp_momentum_solve(&c, dt, e, &m, NULL), CP_OK);
    double pf = 0.35 * m1 * 9.81 * dt;
    assert_rel(m.pf1, pf, 1e-12);
    assert_rel(m.pf1, 1815.0, 0.002); /* paper, 4 digits */
    /* By hand: the struck car ends just forward of rest, so the full drag
     * applies and restitution holds. */
    double V1 = (m2 * 1.08 - pf + m2 * e * w) / (m1 + m2);
    assert_true(V1 > 0.0);
    assert_rel(m.V1, V1, 1e-12);
    assert_rel(m.V2, V1 - e * w, 1e-12);
    assert_rel(m.impulse, m1 * V1 + pf, 1e-12);
    assert_int_equal(m.stopped1, 0);
    assert_rel(m.e_effective, e, 1e-12);
    assert_near(m.dv1, 0.00, 0.005);
    /* Table 1 prints -1.14 for dv2 in this column, and -1.11 (the value the
     * equations give with dt = 0.411 s) for the simulation: the table's own
     * columns differ by 0.03. */
    assert_near(m.dv2, -1.14, 0.035);
}

/* With the simulation's dt = 0.432 s the full drag would push the struck car
 * backwards: it ends at rest, its friction impulse is what stopping took,
 * P is the full-drag solution's, restitution gives way. */
static void braked_struck_car_stops(void **state)
{
    (void)state;
    cp_case c;
    paper_case(&c);
    c.struck.brake = 0.35;
    const double m1 = 1287.0, m2 = 1637.0, w = 1.08, e = 0.030, dt = 0.432;
    double pf = 0.35 * m1 * 9.81 * dt;
    double V1 = (m2 * 1.08 - pf + m2 * e * w) / (m1 + m2);
    assert_true(V1 < 0.0); /* the equations would reverse it */
    double P = m1 * V1 + pf;
    cp_momentum m;
    assert_int_equal(cp_momentum_solve(&c, dt, e, &m, NULL), CP_OK);
    assert_int_equal(m.stopped1, 1);
    assert_int_equal(m.stopped2, 0);
    assert_rel(m.V1, 0.0, 0);
    assert_rel(m.impulse, P, 1e-12);
    assert_rel(m.pf1, P, 1e-12); /* m1 (0 - 0) = P - Pf1 */
    assert_true(m.pf1 < pf);
    assert_rel(m.V2, 1.08 - P / m2, 1e-12);
    assert_rel(m.e_effective, -(m.V2 - 0.0) / w, 1e-12);
    /* Table 1's impulse & momentum column: dv1 0.00, dv2 -1.14. */
    assert_near(m.dv1, 0.00, 0.005);
    assert_near(m.dv2, -1.14, 0.005);
}

/* Both cars braked hard: both end at rest, e_effective = 0 and friction took
 * all the momentum. */
static void both_stop(void **state)
{
    (void)state;
    cp_case c;
    paper_case(&c);
    c.struck.brake = 0.8;
    c.striking.brake = 0.8;
    const double m1 = 1287.0, m2 = 1637.0, dt = 0.5;
    cp_momentum m;
    assert_int_equal(cp_momentum_solve(&c, dt, 0.2, &m, NULL), CP_OK);
    assert_int_equal(m.stopped1, 1);
    assert_int_equal(m.stopped2, 1);
    assert_rel(m.V1, 0.0, 0);
    assert_rel(m.V2, 0.0, 0);
    assert_rel(m.e_effective, 0.0, 0);
    assert_rel(m.pf1 + m.pf2, m2 * 1.08, 1e-12);
    assert_true(m.pf1 <= 0.8 * m1 * 9.81 * dt);
    assert_true(m.pf2 <= 0.8 * m2 * 9.81 * dt);
    assert_true(m.pf1 >= 0.0 && m.pf2 >= 0.0);
    assert_true(m.impulse >= 0.0);
}

/* A light, lightly braked striking car rebounds off a heavy one: the contact
 * reverses it, its drag then opposes the rebound (at most to rest). */
static void light_striking_car_rebounds(void **state)
{
    (void)state;
    cp_case c;
    paper_case(&c);
    c.struck.mass = 2000.0;
    c.striking.mass = 500.0;
    c.striking.brake = 0.1;
    const double m1 = 2000.0, m2 = 500.0, w = 1.08, e = 0.5, dt = 0.1;
    double pf = 0.1 * m2 * 9.81 * dt;
    double V1 = (m2 * 1.08 - pf + m2 * e * w) / (m1 + m2);
    double P = m1 * V1;
    double u2 = 1.08 - P / m2;
    assert_true(u2 < 0.0); /* the contact alone reverses it */
    cp_momentum m;
    assert_int_equal(cp_momentum_solve(&c, dt, e, &m, NULL), CP_OK);
    assert_rel(m.V1, V1, 1e-12);
    assert_rel(m.V2, u2 + pf / m2, 1e-12);
    assert_true(m.V2 < 0.0);
    assert_rel(m.pf2, pf, 1e-12);
    assert_int_equal(m.stopped2, 0);
    assert_true(m.e_effective < e);

    /* More drag: it cannot carry the car past rest. */
    c.striking.brake = 0.3;
    assert_int_equal(cp_momentum_solve(&c, dt, e, &m, NULL), CP_OK);
    assert_true(m.V2 >= 0.0);
    if (m.V2 == 0.0)
        assert_int_equal(m.stopped2, 1);
    assert_true(m.pf2 <= 0.3 * m2 * 9.81 * dt + 1e-9);
}

static void rejects_bad_input(void **state)
{
    (void)state;
    cp_case c;
    paper_case(&c);
    cp_momentum m;
    cp_error err;
    assert_int_equal(cp_momentum_solve(&c, 0.0, 0.2, &m, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "momentum.dt"));
    assert_int_equal(cp_momentum_solve(&c, 0.185, 1.5, &m, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "momentum.e"));
    assert_int_equal(cp_momentum_solve(&c, (double)NAN, 0.2, &m, &err), CP_ERR_INPUT);
    c.striking.speed = -1.0;
    assert_int_equal(cp_momentum_solve(&c, 0.185, 0.2, &m, &err), CP_ERR_INPUT);
}

/* A struck car braked far beyond what the collision needs is held like a
 * wall: the striking car may leave no faster than it came. Without the
 * bound the full solution's impulse threw it back at 1.06 times its closing
 * speed (found by fuzzing): energy from nowhere. Checked against energy
 * conservation, the bound's case: the held car does not move, so an
 * e_effective of 1 is an elastic rebound, V2 = -v2. */
static void held_struck_car_returns_no_energy(void **state)
{
    (void)state;
    cp_case c;
    cp_case_default(&c);
    c.g = 9.81;
    c.struck.brake = 1.35;
    cp_momentum m;
    cp_error err;
    assert_int_equal(cp_momentum_solve(&c, 0.282, 0.225, &m, &err), CP_OK);
    double m1 = c.struck.mass, m2 = c.striking.mass, v2 = c.striking.speed;
    assert_true(m.stopped1);
    assert_rel(m.V1, 0.0, 0.0);
    assert_true(m.e_effective <= 1.0 + 1e-9);
    double ke0 = 0.5 * m2 * v2 * v2;
    double ke1 = 0.5 * m1 * m.V1 * m.V1 + 0.5 * m2 * m.V2 * m.V2;
    assert_true(ke1 <= ke0 * (1.0 + 1e-9));
    assert_rel(m.V2, -v2, 1e-9);
    /* both momentum equations with the friction the struck car spent */
    assert_rel(m1 * m.dv1 + 0.0, m.impulse - m.pf1, 1e-9);
    assert_rel(m2 * m.dv2, -m.impulse - m.pf2, 1e-9);
    assert_true(m.pf1 <= 1.35 * m1 * c.g * 0.282);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(held_struck_car_returns_no_energy),
        cmocka_unit_test(no_braking_closed_form_and_table1),
        cmocka_unit_test(braked_table1),
        cmocka_unit_test(braked_struck_car_stops),
        cmocka_unit_test(both_stop),
        cmocka_unit_test(light_striking_car_rebounds),
        cmocka_unit_test(rejects_bad_input),
    };
    return cmocka_run_group_tests_name("engine_momentum", tests, NULL, NULL);
}
