/*
 * momentum.c — rigid-body impulse and momentum with friction impulses
 * (paper section "Impulse and momentum model", MODEL.md):
 *
 *     m1 (V1 - v1) =  P - Pf1
 *     m2 (V2 - v2) = -P - Pf2
 *     V2 - V1      = -e (v2 - v1)
 *
 * Pf_i = s_i f_i m_i g dt, with s_i = +1 or -1 the direction in which
 * vehicle i slides, so that its drag opposes that motion. Pf_i is reported
 * positive backward, like the nonlinear run's net tire impulse, so both
 * momentum equations hold as written whichever way a car moves.
 *
 * The no-reversal rule. Solved with the full friction impulses, the three
 * equations can leave a braked vehicle moving against its own drag: the
 * drag would have reversed it, which Coulomb friction cannot do. Then:
 *   - the contact impulse P keeps its value from the full solution: it is a
 *     property of the contact and did not know the vehicle was about to stop;
 *   - that vehicle ends at rest, V_i = 0, and its friction impulse is what
 *     stopping took, |Pf_i| = m_i |v_i +- P/m_i| <= f_i m_i g dt (the drag
 *     acted until it stopped, then static friction held it);
 *   - the other vehicle's equation is unchanged;
 *   - so the restitution equation is the one that gives way: e_effective
 *     reports -(V2 - V1)/(v2 - v1) as it is. With both vehicles held,
 *     e_effective = 0 (MODEL.md: both at rest in contact means e = 0).
 * With P fixed, each vehicle is "settled" by the implicit (time-stepping)
 * Coulomb rule: its drag opposes u_i, the speed it would have without drag
 * (u1 = v1 + P/m1, u2 = v2 - P/m2), and takes it at most to rest.
 *
 * Which way each vehicle slides. The paper takes each drag against the
 * vehicle's initial motion (the way the contact pushes it, for a vehicle at
 * rest), and that is kept whenever it is consistent: the direction assumed
 * for the full solution is the one the settled vehicle's drag really has
 * (s_i = sign u_i), and the striking car does not end faster than the
 * struck car (e_effective >= 0). It is not consistent when the contact
 * turns a vehicle round: a struck car backing into the striking car is
 * pushed forward and slides forward (its drag then acts backward for most
 * of the contact), a light striking car is thrown back. The full solution
 * with the initial directions then gives a contact impulse computed with
 * the drag pointing the wrong way, down to P = 0 and cars passing through
 * each other (e_effective < 0). Of the four direction pairs, the first
 * consistent one in this order is then taken:
 *   1. the plain solution: both vehicles keep sliding the way their drag
 *      opposes (at most one pair does), restitution holds exactly;
 *   2. otherwise, of the consistent pairs in which a vehicle ends at rest,
 *      the one with the least contact impulse.
 * When no pair is consistent (drag far beyond what the collision needs:
 * friction alone would part the cars), P is raised from the initial
 * directions' value to the least that keeps the striking car from ending
 * faster than the struck car: e_effective = 0, limit = NO_PASS.
 * The one bound the other way: e_effective never exceeds 1 (a contact
 * cannot return more energy than the closing motion brought; limit =
 * NO_GAIN); see below. When even P = 0 leaves the cars parting faster than
 * they closed, the drag alone has parted them (a struck car backing under
 * brakes away from a striking car that backs more slowly, say, with a dt
 * far longer than such a contact lasts): P = 0, each car slides under its
 * own drag, and e_effective is not defined (NaN, limit = DRAG_PARTS).
 *
 * With the paper's braked test (f1 = 0.35, dt = 0.432 s, e = 0.030) this
 * rule gives dv1 = 0, dv2 = -1.14 m/s, the impulse-momentum column of
 * Table 1; with dt = 0.411 s the struck car just keeps moving (dv1 ~ 0.002).
 */
#include "crashpulse/momentum.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* Direction of vehicle i's initial motion (the way the contact pushes it,
 * for a vehicle at rest). */
static double initial_direction(double v, double pushed)
{
    if (v > 0.0)
        return 1.0;
    if (v < 0.0)
        return -1.0;
    return pushed;
}

/* One vehicle with the contact impulse pc (signed, on this vehicle) fixed:
 * final speed and friction impulse fx (signed along x) under the implicit
 * Coulomb rule: drag opposes u = v + pc/m and takes it at most to rest. */
static void settle(double m, double v, double full, double pc, double *V, double *fx,
                   int *stopped)
{
    double u = v + pc / m; /* speed without drag */
    *stopped = 0;
    if (full <= 0.0 || u == 0.0) {
        *V = u;
        *fx = 0.0;
        return;
    }
    if (m * fabs(u) <= full) {
        *V = 0.0;
        *fx = -m * u;
        *stopped = 1;
        return;
    }
    double s = u > 0.0 ? 1.0 : -1.0;
    *V = u - s * full / m;
    *fx = -s * full;
}

typedef struct mom_in {
    double m1, m2, v1, v2, w, e, full1, full2;
} mom_in;

typedef struct mom_state {
    double P, V1, V2, fx1, fx2, e_eff;
    int st1, st2;
} mom_state;

static void state_at(const mom_in *in, double P, mom_state *o)
{
    o->P = P;
    settle(in->m1, in->v1, in->full1, P, &o->V1, &o->fx1, &o->st1);
    settle(in->m2, in->v2, in->full2, -P, &o->V2, &o->fx2, &o->st2);
    o->e_eff = -(o->V2 - o->V1) / in->w;
}

/* The three equations with the full friction impulses in directions s1, s2:
 * adding the two momentum equations eliminates P, restitution gives V2 from
 * V1. P is kept >= 0: the contact can only push. */
static double full_solution_P(const mom_in *in, double s1, double s2)
{
    double mom = in->m1 * in->v1 + in->m2 * in->v2 - s1 * in->full1 - s2 * in->full2;
    double V1 = (mom + in->m2 * in->e * in->w) / (in->m1 + in->m2);
    double P = in->m1 * (V1 - in->v1) + s1 * in->full1;
    return P > 0.0 ? P : 0.0;
}

/* Is direction s the one the settled vehicle's drag opposes? (A vehicle
 * without drag, or with nothing to oppose, fits either.) */
static int fits(double full, double u, double s)
{
    return full <= 0.0 || u == 0.0 || (u > 0.0) == (s > 0.0);
}

/* The pair (s1, s2) gives a consistent, admissible state? */
static int consistent(const mom_in *in, double s1, double s2, mom_state *o)
{
    double P = full_solution_P(in, s1, s2);
    state_at(in, P, o);
    return fits(in->full1, in->v1 + P / in->m1, s1) &&
           fits(in->full2, in->v2 - P / in->m2, s2) && o->e_eff >= 0.0;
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

    mom_in in = {.m1 = c->struck.mass,
                 .m2 = c->striking.mass,
                 .v1 = c->struck.speed,
                 .v2 = c->striking.speed,
                 .e = e,
                 .full1 = c->struck.brake * c->struck.mass * c->g * dt,
                 .full2 = c->striking.brake * c->striking.mass * c->g * dt};
    in.w = in.v2 - in.v1;
    double d1 = initial_direction(in.v1, 1.0), d2 = initial_direction(in.v2, -1.0);

    mom_state s;
    if (!consistent(&in, d1, d2, &s)) {
        static const double pairs[4][2] = {{1, 1}, {1, -1}, {-1, 1}, {-1, -1}};
        mom_state best, t;
        int have_plain = 0, have_best = 0;
        for (int k = 0; k < 4 && !have_plain; k++) {
            if (!consistent(&in, pairs[k][0], pairs[k][1], &t))
                continue;
            if (!t.st1 && !t.st2) {
                best = t;
                have_plain = have_best = 1;
            } else if (!have_best || t.P < best.P) {
                best = t;
                have_best = 1;
            }
        }
        if (have_best) {
            s = best;
        } else {
            /* No consistent pair: raise P from the initial directions'
             * value until the striking car no longer ends faster than the
             * struck car. e_effective rises with P (V1 does not fall, V2
             * does not rise), so a bisection finds the least such P. */
            double lo = full_solution_P(&in, d1, d2);
            double hi = lo > 0.0 ? 2.0 * lo : in.m1 * in.m2 / (in.m1 + in.m2) * in.w;
            state_at(&in, hi, &t);
            for (int it = 0; it < 200 && t.e_eff < 0.0; it++) {
                lo = hi;
                hi *= 2.0;
                state_at(&in, hi, &t);
            }
            for (int it = 0; it < 200 && hi - lo > 1e-12 * hi; it++) {
                double mid = 0.5 * (lo + hi);
                state_at(&in, mid, &t);
                if (t.e_eff >= 0.0)
                    hi = mid;
                else
                    lo = mid;
            }
            state_at(&in, hi, &s);
            out->limit = CP_MOMENTUM_LIMIT_NO_PASS;
        }
    }
    mom_state at0;
    state_at(&in, 0.0, &at0);
    if (at0.e_eff > 1.0) {
        s = at0;
        out->limit = CP_MOMENTUM_LIMIT_DRAG_PARTS;
    } else if (s.e_eff > 1.0) {
        /* Kept at the full solution's value, the contact impulse can make
         * the other vehicle leave faster than the two closed (a struck car
         * braked far past what the collision needs: the held car acts as a
         * wall and the full P exceeds what a wall returns): e_effective > 1
         * would create energy. P is then lowered to the value at which the
         * separation speed equals the closing speed, e_effective = 1, the
         * most a contact can return; e_effective rises with P, so a
         * bisection finds it. */
        double lo = 0.0, hi = s.P;
        mom_state t;
        for (int it = 0; it < 200 && hi - lo > 1e-12 * s.P; it++) {
            double mid = 0.5 * (lo + hi);
            state_at(&in, mid, &t);
            if (t.e_eff > 1.0)
                hi = mid;
            else
                lo = mid;
        }
        state_at(&in, lo, &s);
        out->limit = CP_MOMENTUM_LIMIT_NO_GAIN;
    }

    out->dt = dt;
    out->e = e;
    out->impulse = s.P;
    out->V1 = s.V1;
    out->V2 = s.V2;
    out->pf1 = 0.0 - s.fx1; /* +0 when there is no friction */
    out->pf2 = 0.0 - s.fx2;
    out->stopped1 = s.st1;
    out->stopped2 = s.st2;
    /* drag along the initial motion: x-impulse fx_i with the sign of d_i */
    out->turned1 = s.fx1 * d1 > 0.0;
    out->turned2 = s.fx2 * d2 > 0.0;
    out->dv1 = out->V1 - in.v1;
    out->dv2 = out->V2 - in.v2;
    out->e_effective = out->limit == CP_MOMENTUM_LIMIT_DRAG_PARTS ? (double)NAN : s.e_eff;
    return CP_OK;
}

static size_t add(char *buf, size_t n, size_t at, const char *text)
{
    if (at < n) {
        int k = snprintf(buf + at, n - at, "%s%s", at ? " " : "", text);
        if (k > 0)
            at += (size_t)k;
    }
    return at < n ? at : n;
}

int cp_momentum_explain(const cp_momentum *m, char *buf, size_t n)
{
    if (n == 0)
        return 0;
    buf[0] = '\0';
    size_t at = 0;
    static const char *car[2] = {"struck car", "striking car"};
    const int turned[2] = {m->turned1, m->turned2}, stopped[2] = {m->stopped1, m->stopped2};
    char line[256];
    for (int i = 0; i < 2; i++) {
        if (turned[i]) {
            /* only a struck car backing, or a striking car moving forward, can
             * be turned: the contact pushes them the other way */
            snprintf(line, sizeof line,
                     "The %s was moving %s and the contact pushes it %s: its brakes act "
                     "against that push (it slides %s once its %s motion is stopped), not "
                     "against its initial motion.",
                     car[i], i == 0 ? "backward" : "forward", i == 0 ? "forward" : "back",
                     i == 0 ? "forward" : "backward", i == 0 ? "backward" : "forward");
            at = add(buf, n, at, line);
        }
        if (stopped[i]) {
            snprintf(line, sizeof line,
                     "Friction brings the %s to rest within the contact (it does not "
                     "reverse it); its friction impulse is what stopping took.",
                     car[i]);
            at = add(buf, n, at, line);
        }
    }
    switch (m->limit) {
    case CP_MOMENTUM_LIMIT_NO_PASS:
        at = add(buf, n, at,
                 "The friction impulses over the whole contact exceed what the collision needs: "
                 "the contact impulse is the least that keeps the striking car from passing "
                 "through the struck car, and e is 0.");
        break;
    case CP_MOMENTUM_LIMIT_NO_GAIN:
        at = add(buf, n, at,
                 "The contact impulse is lowered so that the cars part no faster than they "
                 "closed (e = 1).");
        break;
    case CP_MOMENTUM_LIMIT_DRAG_PARTS:
        at = add(buf, n, at,
                 "The tire drag alone parts the cars faster than they closed within this "
                 "contact duration: no contact impulse, and no restitution is defined.");
        break;
    default:
        break;
    }
    return at > 0;
}
