/*
 * momentum.c — rigid-body impulse and momentum with friction impulses
 * (paper section "Impulse and momentum model", MODEL.md):
 *
 *     m1 (V1 - v1) =  P - Pf1
 *     m2 (V2 - v2) = -P - Pf2
 *     V2 - V1      = -e (v2 - v1)
 *
 * Pf_i = s_i f_i m_i g dt, where s_i = +1 or -1 is the direction of vehicle
 * i's motion at first contact; a vehicle starting at rest takes the
 * direction the contact pushes it (struck car forward, striking car back).
 *
 * The no-reversal rule. Solved with the full friction impulses, the three
 * equations can leave a braked vehicle moving against its own drag
 * (s_i V_i < 0): the drag would have reversed it, which Coulomb friction
 * cannot do. Then:
 *   - the contact impulse P keeps its value from the full solution: it is a
 *     property of the contact and did not know the vehicle was about to stop;
 *   - that vehicle ends at rest, V_i = 0, and its friction impulse is what
 *     stopping took, |Pf_i| = m_i |v_i +- P/m_i| <= f_i m_i g dt (the drag
 *     acted until it stopped, then static friction held it);
 *   - the other vehicle's equation is unchanged;
 *   - so the restitution equation is the one that gives way: the separation
 *     speed no longer equals e (v2 - v1), and e_effective reports
 *     -(V2 - V1)/(v2 - v1) as it is. With both vehicles held, e_effective = 0
 *     (MODEL.md: both at rest in contact means e = 0).
 * The one bound on that: e_effective never exceeds 1 (a contact cannot
 * return more energy than the closing motion brought); see below.
 * P is kept >= 0: the contact can only push. If the full solution gives
 * P < 0 (drag alone exceeds what the collision needs), P = 0 and each
 * vehicle just slides towards rest under its own drag.
 * A braked vehicle that the contact impulse alone reverses (a light striking
 * car rebounding) is not stopped by friction: its drag is taken against its
 * motion at the end of the interval, as time-stepping contact schemes do,
 * and may bring it to rest but not past it.
 *
 * With the paper's braked test (f1 = 0.35, dt = 0.432 s, e = 0.030) this
 * rule gives dv1 = 0, dv2 = -1.14 m/s, the impulse-momentum column of
 * Table 1; with dt = 0.411 s the struck car just keeps moving (dv1 ~ 0.002).
 */
#include "crashpulse/momentum.h"

#include <math.h>
#include <string.h>

/* Direction of vehicle i's motion that its drag opposes (see above). */
static double drag_direction(double v, double pushed)
{
    if (v > 0.0)
        return 1.0;
    if (v < 0.0)
        return -1.0;
    return pushed;
}

/* One vehicle with the contact impulse pc (signed, on this vehicle) fixed:
 * final speed and friction impulse actually spent (>= 0) under the
 * no-reversal rule. */
static void settle(double m, double v, double s, double full, double pc,
                   double *V, double *pf, int *stopped)
{
    double u = v + pc / m; /* speed without drag */
    *stopped = 0;
    if (full <= 0.0) {
        *V = u;
        *pf = 0.0;
        return;
    }
    if (s * u > 0.0) {
        /* Still moving its original way without drag: drag opposes s. */
        double vf = u - s * full / m;
        if (s * vf >= 0.0) {
            *V = vf;
            *pf = full;
        } else {
            *V = 0.0;
            *pf = m * fabs(u);
            *stopped = 1;
        }
        return;
    }
    /* The contact alone stops or reverses it: drag against the final motion,
     * never past rest. */
    double vf = u + s * full / m;
    if (s * vf < 0.0) {
        *V = vf;
        *pf = full;
    } else {
        *V = 0.0;
        *pf = m * fabs(u);
        *stopped = 1;
    }
}

cp_status cp_momentum_solve(const cp_case *c, double dt, double e,
                            cp_momentum *out, cp_error *err)
{
    memset(out, 0, sizeof *out);
    cp_status st = cp_case_validate(c, err);
    if (st != CP_OK)
        return st;
    if (!(isfinite(dt) && dt > 0.0))
        return cp_error_set(err, CP_ERR_INPUT,
                            "momentum.dt: expected a contact duration > 0 s, found %g", dt);
    if (!(isfinite(e) && e >= 0.0 && e <= 1.0))
        return cp_error_set(err, CP_ERR_INPUT,
                            "momentum.e: expected a restitution in [0, 1], found %g", e);

    double m1 = c->struck.mass, m2 = c->striking.mass;
    double v1 = c->struck.speed, v2 = c->striking.speed;
    double w = v2 - v1;
    double s1 = drag_direction(v1, 1.0), s2 = drag_direction(v2, -1.0);
    double full1 = c->struck.brake * m1 * c->g * dt;
    double full2 = c->striking.brake * m2 * c->g * dt;

    /* The three equations with the full friction impulses: adding the two
     * momentum equations eliminates P, restitution gives V2 from V1. */
    double mom = m1 * v1 + m2 * v2 - s1 * full1 - s2 * full2;
    double V1 = (mom + m2 * e * w) / (m1 + m2);
    double P = m1 * (V1 - v1) + s1 * full1;
    if (P < 0.0)
        P = 0.0;

    settle(m1, v1, s1, full1, P, &out->V1, &out->pf1, &out->stopped1);
    settle(m2, v2, s2, full2, -P, &out->V2, &out->pf2, &out->stopped2);
    if ((out->stopped1 || out->stopped2) && -(out->V2 - out->V1) / w > 1.0) {
        /* Kept at the full solution's value, the contact impulse can make
         * the other vehicle leave faster than the two closed (a struck car
         * braked far past what the collision needs: the held car acts as a
         * wall and the full P exceeds what a wall returns): e_effective > 1
         * would create energy. P is then lowered to the value at which the
         * separation speed equals the closing speed, e_effective = 1, the
         * most a contact can return; e_effective rises with P, so a
         * bisection finds it. */
        double lo = 0.0, hi = P;
        for (int it = 0; it < 200 && hi - lo > 1e-12 * P; it++) {
            double mid = 0.5 * (lo + hi), V1m, V2m, pfm;
            int sm;
            settle(m1, v1, s1, full1, mid, &V1m, &pfm, &sm);
            settle(m2, v2, s2, full2, -mid, &V2m, &pfm, &sm);
            if (-(V2m - V1m) / w > 1.0)
                hi = mid;
            else
                lo = mid;
        }
        P = lo;
        settle(m1, v1, s1, full1, P, &out->V1, &out->pf1, &out->stopped1);
        settle(m2, v2, s2, full2, -P, &out->V2, &out->pf2, &out->stopped2);
    }

    out->dt = dt;
    out->e = e;
    out->impulse = P;
    out->dv1 = out->V1 - v1;
    out->dv2 = out->V2 - v2;
    out->e_effective = -(out->V2 - out->V1) / w;
    return CP_OK;
}
