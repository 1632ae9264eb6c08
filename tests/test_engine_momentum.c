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
 * turns it round and it slides backward, so its drag acts forward (against
 * the rebound) in the equations as in the result. By hand, with the drag
 * pf = f2 m2 g dt forward on the striking car:
 *   (m1+m2) V1 = m2 v2 + pf + m2 e w,  P = m1 V1,  V2 = v2 - P/m2 + pf/m2,
 * and restitution holds exactly. */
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
    double V1 = (m2 * 1.08 + pf + m2 * e * w) / (m1 + m2);
    double P = m1 * V1;
    double u2 = 1.08 - P / m2;
    assert_true(u2 < 0.0); /* the contact alone reverses it */
    assert_true(m2 * -u2 > pf); /* and its drag cannot stop the rebound */
    cp_momentum m;
    assert_int_equal(cp_momentum_solve(&c, dt, e, &m, NULL), CP_OK);
    assert_rel(m.impulse, P, 1e-12);
    assert_rel(m.V1, V1, 1e-12);
    assert_rel(m.V2, u2 + pf / m2, 1e-12);
    assert_rel(m.V2, V1 - e * w, 1e-12);
    assert_true(m.V2 < 0.0);
    assert_rel(m.pf2, -pf, 1e-12); /* forward: negative, positive backward */
    assert_rel(m2 * m.dv2, -m.impulse - m.pf2, 1e-12);
    assert_int_equal(m.stopped2, 0);
    assert_int_equal(m.turned2, 1);
    assert_rel(m.e_effective, e, 1e-12);

    /* More drag: it cannot carry the car past rest. */
    c.striking.brake = 0.3;
    assert_int_equal(cp_momentum_solve(&c, dt, e, &m, NULL), CP_OK);
    assert_true(m.V2 <= 0.0);
    if (m.V2 == 0.0)
        assert_int_equal(m.stopped2, 1);
    assert_true(fabs(m.pf2) <= 0.3 * m2 * 9.81 * dt + 1e-9);
}

/* A struck car backing into the striking car (v1 < 0), braked: the contact
 * pushes it forward, and it slides forward for most of the contact, so its
 * drag acts backward. Taken forward for the whole contact (its initial
 * motion), the equations give too small a contact impulse, P_b (with
 * -0.2 m/s and f1 = 0.7 a negative one, so P = 0): the struck car still
 * backs without drag and the striking car goes on forward, through it
 * (e = -0.84 and -0.59 were reported, and a friction impulse of the wrong
 * sign: m1 dv1 = P - Pf1 off by 515 and 816 N s).
 * By hand, with the drag F1 = f1 m1 g dt backward:
 *   (m1+m2) V1f = m1 v1 + m2 v2 - F1 + m2 e w,  P = m1 (V1f - v1) + F1;
 * V1f < 0 (the drag would reverse it), so the struck car ends at rest; its
 * speed without drag u1 = v1 + P/m1 is forward and within what its drag
 * stops, Pf1 = m1 u1 (backward, positive), and V2 = v2 - P/m2. The dt and e
 * are those the nonlinear run gives for these cars (rounded). */
static void check_struck_car_backing(double v1, double f1, double dt, double e)
{
    cp_case c;
    paper_case(&c);
    c.struck.speed = v1;
    c.struck.brake = f1;
    const double m1 = 1287.0, m2 = 1637.0, v2 = 1.08, w = v2 - v1, g = 9.81;
    const double F1 = f1 * m1 * g * dt;
    /* with the drag forward throughout: the striking car would end
     * moving forward while the struck car ends backing or at rest */
    double V1b = (m1 * v1 + m2 * v2 + F1 + m2 * e * w) / (m1 + m2);
    double Pb = fmax(m1 * (V1b - v1) - F1, 0.0);
    assert_true(v1 + Pb / m1 < 0.0 && v2 - Pb / m2 > 0.0);
    double V1f = (m1 * v1 + m2 * v2 - F1 + m2 * e * w) / (m1 + m2);
    assert_true(V1f < 0.0);
    double P = m1 * (V1f - v1) + F1;
    double u1 = v1 + P / m1;
    assert_true(u1 > 0.0 && m1 * u1 <= F1);
    double V2 = v2 - P / m2;

    cp_momentum m;
    cp_error err;
    assert_int_equal(cp_momentum_solve(&c, dt, e, &m, &err), CP_OK);
    assert_rel(m.impulse, P, 1e-12);
    assert_rel(m.V1, 0.0, 0);
    assert_rel(m.V2, V2, 1e-12);
    assert_rel(m.pf1, m1 * u1, 1e-12);
    assert_rel(m.pf2, 0.0, 0);
    assert_int_equal(m.stopped1, 1);
    assert_int_equal(m.turned1, 1);
    assert_int_equal(m.stopped2, 0);
    assert_int_equal(m.limit, CP_MOMENTUM_LIMIT_NONE);
    /* both momentum equations, and e in [0, 1] */
    assert_rel(m1 * m.dv1, m.impulse - m.pf1, 1e-12);
    assert_rel(m2 * m.dv2, -m.impulse - m.pf2, 1e-12);
    assert_rel(m.e_effective, -V2 / w, 1e-12);
    assert_true(m.e_effective >= 0.0 && m.e_effective <= 1.0);
}

static void struck_car_backing_braked(void **state)
{
    (void)state;
    check_struck_car_backing(-0.2, 0.7, 0.290, 0.138);
    check_struck_car_backing(-0.5, 0.3, 0.433, 0.014);
}

/* The result says in words how the rule shaped it, and nothing when the
 * three equations hold as they stand. */
static void explains_in_words(void **state)
{
    (void)state;
    cp_case c;
    paper_case(&c);
    cp_momentum m;
    char why[1024];
    assert_int_equal(cp_momentum_solve(&c, 0.185, 0.219, &m, NULL), CP_OK);
    assert_int_equal(cp_momentum_explain(&m, why, sizeof why), 0);
    assert_string_equal(why, "");
    c.struck.speed = -0.2;
    c.struck.brake = 0.7;
    assert_int_equal(cp_momentum_solve(&c, 0.290, 0.138, &m, NULL), CP_OK);
    assert_int_equal(cp_momentum_explain(&m, why, sizeof why), 1);
    assert_non_null(strstr(why, "struck car was moving backward"));
    assert_non_null(strstr(why, "to rest"));
    assert_null(strstr(why, "ARK"));
}

/* Both cars backing (struck car -2 m/s, striking car -0.5 m/s braked 0.5):
 * the struck car backs into the striking car and pushes it further back;
 * the striking car's drag acts forward (against its motion), and it is
 * brought to rest. By hand, struck car unbraked, drag F2 forward:
 *   (m1+m2) V1 = m1 v1 + m2 v2 + F2 + m2 e w,  P = m1 (V1 - v1),
 *   u2 = v2 - P/m2 < 0 with m2 |u2| <= F2: V2 = 0, Pf2 = m2 u2 (forward, < 0).
 * Once Pf2 was reported as +3469 N s, the striking car's momentum off by
 * 6937 N s. */
static void both_backing_striking_braked(void **state)
{
    (void)state;
    cp_case c;
    paper_case(&c);
    c.struck.speed = -2.0;
    c.striking.speed = -0.5;
    c.striking.brake = 0.5;
    const double m1 = 1287.0, m2 = 1637.0, v1 = -2.0, v2 = -0.5, w = 1.5, g = 9.81;
    const double dt = 0.439, e = 0.018, F2 = 0.5 * m2 * g * dt;
    double V1 = (m1 * v1 + m2 * v2 + F2 + m2 * e * w) / (m1 + m2);
    double P = m1 * (V1 - v1);
    double u2 = v2 - P / m2;
    assert_true(u2 < 0.0 && m2 * -u2 <= F2);
    cp_momentum m;
    assert_int_equal(cp_momentum_solve(&c, dt, e, &m, NULL), CP_OK);
    assert_rel(m.impulse, P, 1e-12);
    assert_rel(m.V1, V1, 1e-12);
    assert_rel(m.V2, 0.0, 0);
    assert_rel(m.pf2, m2 * u2, 1e-12);
    assert_true(m.pf2 < 0.0);
    assert_int_equal(m.stopped2, 1);
    assert_int_equal(m.turned2, 0);
    assert_rel(m1 * m.dv1, m.impulse - m.pf1, 1e-12);
    assert_rel(m2 * m.dv2, -m.impulse - m.pf2, 1e-12);
    assert_rel(m.e_effective, V1 / w, 1e-12);
    assert_true(m.e_effective >= 0.0 && m.e_effective <= 1.0);
}

/* Drag far beyond what the collision needs: the striking car (3.7 m/s,
 * f2 = 1.2 over 0.57 s: 6.7 m/s of drag) stops by itself, and the struck
 * car, backing slowly at 0.03 m/s and unbraked, runs into it. With the drag
 * against the striking car's motion the equations give P < 0 (P = 0: the
 * struck car would back on through the stopped car, e < 0); with it
 * forward, the striking car's speed without drag stays forward, against
 * that assumption. No direction fits: the contact impulse is the least that
 * keeps the cars from passing through each other, here what stops the
 * struck car, P = m1 |v1|: both end at rest, e_effective = 0. */
static void no_pass_through(void **state)
{
    (void)state;
    cp_case c;
    paper_case(&c);
    const double m1 = 650.0, m2 = 1780.0, v1 = -0.03, v2 = 3.7, g = 9.81;
    const double dt = 0.57, e = 0.39, w = v2 - v1, F2 = 1.2 * m2 * g * dt;
    c.struck.mass = m1;
    c.struck.speed = v1;
    c.striking.mass = m2;
    c.striking.speed = v2;
    c.striking.brake = 1.2;
    double Pback = m1 * m2 / (m1 + m2) * (1.0 + e) * w - m1 * F2 / (m1 + m2);
    assert_true(Pback < 0.0);
    double Pfwd = m1 * m2 / (m1 + m2) * (1.0 + e) * w + m1 * F2 / (m1 + m2);
    assert_true(v2 - Pfwd / m2 > 0.0);
    assert_true(m2 * v2 < F2);
    cp_momentum m;
    assert_int_equal(cp_momentum_solve(&c, dt, e, &m, NULL), CP_OK);
    assert_int_equal(m.limit, CP_MOMENTUM_LIMIT_NO_PASS);
    assert_rel(m.impulse, m1 * -v1, 1e-9);
    assert_true(fabs(m.V1) <= 1e-9 * -v1);
    assert_rel(m.V2, 0.0, 0);
    assert_true(m.e_effective >= 0.0 && m.e_effective <= 1e-9);
    assert_rel(m.pf2, m2 * v2 - m.impulse, 1e-9);
    assert_rel(m1 * m.dv1, m.impulse - m.pf1, 1e-12);
    assert_rel(m2 * m.dv2, -m.impulse - m.pf2, 1e-12);
}

/* Over a grid of speeds (either car backing, at rest or moving forward),
 * masses, drags, durations and restitutions: both momentum equations hold,
 * 0 <= e_effective <= 1 (or it is not defined, and then the drag alone
 * parts the cars faster than they closed), P >= 0, each friction impulse is at most
 * f m g dt, never carries its car past rest (V_i is 0 or has the sign of
 * the speed u_i the car would have without drag), and opposes the car's
 * final motion. */
static void grid_balances_and_bounds(void **state)
{
    (void)state;
    static const double v1s[] = {-2.0, -0.5, -0.2, 0.0, 0.5};
    static const double ws[] = {0.3, 1.08, 3.0};
    static const double fs[] = {0.0, 0.3, 0.7, 1.35};
    static const double dts[] = {0.1, 0.29, 0.6};
    static const double es[] = {0.0, 0.14, 0.6, 1.0};
    static const double mass[][2] = {{1287.0, 1637.0}, {2000.0, 500.0}, {500.0, 2500.0}};
    int n = 0, undefined = 0;
    for (size_t im = 0; im < 3; im++)
        for (size_t a = 0; a < 5; a++)
            for (size_t b = 0; b < 3; b++)
                for (size_t i = 0; i < 4; i++)
                    for (size_t j = 0; j < 4; j++)
                        for (size_t k = 0; k < 3; k++)
                            for (size_t l = 0; l < 4; l++) {
                                cp_case c;
                                paper_case(&c);
                                double m1 = mass[im][0], m2 = mass[im][1];
                                double v1 = v1s[a], v2 = v1s[a] + ws[b], dt = dts[k];
                                c.struck.mass = m1;
                                c.striking.mass = m2;
                                c.struck.speed = v1;
                                c.striking.speed = v2;
                                c.struck.brake = fs[i];
                                c.striking.brake = fs[j];
                                cp_momentum m;
                                assert_int_equal(cp_momentum_solve(&c, dt, es[l], &m, NULL),
                                                 CP_OK);
                                double scale = m1 * fabs(v1) + m2 * fabs(v2) + m.impulse;
                                assert_true(fabs(m1 * m.dv1 - (m.impulse - m.pf1)) <=
                                            1e-12 * scale);
                                assert_true(fabs(m2 * m.dv2 - (-m.impulse - m.pf2)) <=
                                            1e-12 * scale);
                                double F1 = fs[i] * m1 * 9.81 * dt, F2 = fs[j] * m2 * 9.81 * dt;
                                if (m.limit == CP_MOMENTUM_LIMIT_DRAG_PARTS) {
                                    /* not defined: the drag alone (P = 0, each car
                                     * slowed towards rest by its own) parts the cars
                                     * faster than they closed */
                                    assert_true(isnan(m.e_effective));
                                    assert_rel(m.impulse, 0.0, 0);
                                    double W1 = v1 > 0.0 ? fmax(v1 - F1 / m1, 0.0)
                                                         : fmin(v1 + F1 / m1, 0.0);
                                    double W2 = v2 > 0.0 ? fmax(v2 - F2 / m2, 0.0)
                                                         : fmin(v2 + F2 / m2, 0.0);
                                    assert_true(W1 - W2 > v2 - v1);
                                    assert_rel(m.V1, W1, 1e-12);
                                    assert_rel(m.V2, W2, 1e-12);
                                    undefined++;
                                } else if (!(m.e_effective >= -1e-12 &&
                                      m.e_effective <= 1.0 + 1e-12))
                                    fail_msg("e_effective %.17g: m %g %g v %g %g f %g %g "
                                             "dt %g e %g",
                                             m.e_effective, m1, m2, v1, v2, fs[i], fs[j], dt,
                                             es[l]);
                                assert_true(m.impulse >= 0.0);
                                assert_true(fabs(m.pf1) <= F1 * (1.0 + 1e-12));
                                assert_true(fabs(m.pf2) <= F2 * (1.0 + 1e-12));
                                double u1 = v1 + m.impulse / m1, u2 = v2 - m.impulse / m2;
                                assert_true(m.V1 * u1 >= 0.0 && fabs(m.V1) <= fabs(u1) + 1e-12);
                                assert_true(m.V2 * u2 >= 0.0 && fabs(m.V2) <= fabs(u2) + 1e-12);
                                /* a sliding car's drag is full and against its motion
                                 * (pf positive backward) */
                                if (m.V1 != 0.0 && F1 > 0.0)
                                    assert_rel(m.pf1, m.V1 > 0.0 ? F1 : -F1, 1e-12);
                                if (m.V2 != 0.0 && F2 > 0.0)
                                    assert_rel(m.pf2, m.V2 > 0.0 ? F2 : -F2, 1e-12);
                                n++;
                            }
    assert_int_equal(n, 3 * 5 * 3 * 4 * 4 * 3 * 4);
    /* the not-defined case is rare: drag far beyond the collision's needs */
    assert_true(undefined > 0 && undefined < n / 20);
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
        cmocka_unit_test(struck_car_backing_braked),
        cmocka_unit_test(explains_in_words),
        cmocka_unit_test(both_backing_striking_braked),
        cmocka_unit_test(no_pass_through),
        cmocka_unit_test(grid_balances_and_bounds),
        cmocka_unit_test(rejects_bad_input),
    };
    return cmocka_run_group_tests_name("engine_momentum", tests, NULL, NULL);
}
