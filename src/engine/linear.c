/*
 * linear.c — the linear spring-damper model F = c_L d' + k_L d (paper Eq 1)
 * and its two calibrations, curves A and B of the paper's Fig 7.
 *
 * Without braking the crush obeys the free damped oscillator
 *     mbar d'' + c_L d' + k_L d = 0,  d(0) = 0,  d'(0) = v0,
 * with wn^2 = k_L / mbar and zeta = c_L / (2 mbar wn). Eq 2, 3 give its
 * half period and the decay over it (the "nominal" dt, e). The simulated
 * pulse ends earlier: the force c_L d' + k_L d = -mbar d'' vanishes at the
 * inflection of d(t), which for zeta < 1 lies at wd t = 2 acos(zeta), and
 * the rebound speed there is v0 exp(-zeta wn t). So the simulated
 *     dt = q(zeta) / wn,   e = exp(-zeta q(zeta)),
 *     q(zeta) = 2 acos(zeta) / sqrt(1 - zeta^2)   (zeta < 1),
 *             = 2 acosh(zeta) / sqrt(zeta^2 - 1)  (zeta > 1), 2 at zeta = 1,
 * which gives curve B in closed form when there is no braking.
 *
 * Curve B with braking is a root find on the simulation, bounded by
 * CP_LINEAR_B_MAX_SIMS runs, each stopped at the end of contact.
 *
 * Model of the response. A run's dt and e are mapped through the closed form
 * back to the unbraked law that would give them (its "equivalent law"); the
 * residual R is that law minus the target's, in (ln k, ln c). Without
 * braking R(x) = x - x*, so the closed-form start is exact and the Jacobian
 * is I. With braking the search starts from the better of two runs: the
 * closed form (curve A's inversion with the end of the simulated pulse in
 * place of Eq 2's half period), and, when the struck car brakes harder,
 * the law of a locked pulse (lock_law below: the cars slide to rest as one,
 * then the spring pushes the striking car off). For a locked target the
 * duration is mostly the braking time, which no law changes much, so R
 * compares the rebounds after the last stop instead of the whole dt.
 *
 * Method. Powell's dogleg in a trust region, the Jacobian starting at I and
 * kept by Broyden updates, recomputed by forward differences when a step
 * disappoints. Braking splits the plane of laws into modes, told apart by
 * which car stops during contact and how contact ends; dt and e jump
 * between them. A soft law lets the braked car stop while the cars still
 * touch, lengthening the pulse; a stiff one locks the bumpers, and the
 * integrator can then fail to find the end of contact. A run that fails is
 * an infeasible trial and a step into another mode teaches the Jacobian
 * nothing: both only shrink the step. The search stops
 * when matched, when the runs are spent, or early when the target is
 * evidently out of reach: a jump met again and again without getting
 * closer, a local minimum of |R| (|J^T R| ~ 0 with a fresh Jacobian), a
 * collapsed trust region, or no run 1 % closer over LB_STALL runs. The
 * closest run is then reported.
 */
#include "crashpulse/linear.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

void cp_linear_nominal(double k, double c, double mbar, double *dt, double *e)
{
    double wn = sqrt(k / mbar);
    double zeta = c / (2.0 * mbar * wn);
    if (zeta >= 1.0) {
        /* Critically or over-damped: no oscillation, Eq 2 has no half
         * period and Eq 3 no decay over one. */
        *dt = HUGE_VAL;
        *e = 0.0;
        return;
    }
    double s = sqrt(1.0 - zeta * zeta);
    *dt = M_PI / (wn * s);           /* Eq 2 */
    *e = exp(-M_PI * zeta / s);      /* Eq 3 */
}

cp_status cp_linear_from_nominal(double dt, double e, double mbar,
                                 double *k, double *c, cp_error *err)
{
    if (!(isfinite(dt) && dt > 0.0))
        return cp_error_set(err, CP_ERR_INPUT,
                            "linear model: expected a contact duration > 0 s, found %g", dt);
    if (!(isfinite(e) && e > 0.0 && e < 1.0))
        return cp_error_set(err, CP_ERR_INPUT,
                            "linear model: expected a restitution in (0, 1), found %g", e);
    if (!(isfinite(mbar) && mbar > 0.0))
        return cp_error_set(err, CP_ERR_INPUT,
                            "linear model: expected an effective mass > 0 kg, found %g", mbar);
    /* Eq 3 solved for zeta: ln e = -pi zeta / sqrt(1 - zeta^2). */
    double l = -log(e) / M_PI;
    double zeta = l / sqrt(1.0 + l * l);
    /* Eq 2 solved for wn. */
    double wn = M_PI / (dt * sqrt(1.0 - zeta * zeta));
    *k = mbar * wn * wn;
    *c = 2.0 * mbar * zeta * wn;
    return CP_OK;
}

void cp_linear_case(const cp_case *c, double k, double cl, cp_case *out)
{
    if (out != c)
        memcpy(out, c, sizeof *out);
    /* a = b = 1, c = 0: F = cl d' + k d; d = 0: constant damping. */
    out->contact.k = k;
    out->contact.cd = cl;
    out->contact.a = 1.0;
    out->contact.b = 1.0;
    out->contact.c = 0.0;
    out->contact.d = 0.0;
}

void cp_linear_init(cp_linear *l)
{
    memset(l, 0, sizeof *l);
    cp_run_init(&l->run);
}

void cp_linear_free(cp_linear *l)
{
    cp_run_free(&l->run);
    memset(l, 0, sizeof *l);
}

static cp_status check_target(double dt, double e, cp_error *err)
{
    if (!(isfinite(dt) && dt > 0.0))
        return cp_error_set(err, CP_ERR_INPUT,
                            "linear model: expected a target contact duration > 0 s, found %g",
                            dt);
    if (!(isfinite(e) && e > 0.0 && e < 1.0))
        return cp_error_set(err, CP_ERR_INPUT,
                            "linear model: expected a target restitution in (0, 1), found %g", e);
    return CP_OK;
}

/* Simulate the linear law k, cl for case c and fill *out. */
static cp_status simulate(cp_solver *s, const cp_case *c, double k, double cl,
                          double dt, double e, unsigned flags, cp_linear *out,
                          cp_error *err)
{
    cp_case lc;
    cp_linear_case(c, k, cl, &lc);
    out->k = k;
    out->c = cl;
    out->dt_target = dt;
    out->e_target = e;
    cp_linear_nominal(k, cl, cp_case_mbar(c), &out->dt_nominal, &out->e_nominal);
    return cp_simulate(s, &lc, flags, &out->run, err);
}

cp_status cp_linear_curve_a(cp_solver *s, const cp_case *c, double dt, double e,
                            unsigned flags, cp_linear *out, cp_error *err)
{
    cp_status st = check_target(dt, e, err);
    if (st != CP_OK)
        return st;
    if ((st = cp_case_validate(c, err)) != CP_OK)
        return st;
    double k, cl;
    if ((st = cp_linear_from_nominal(dt, e, cp_case_mbar(c), &k, &cl, err)) != CP_OK)
        return st;
    out->n_sims = 1;
    out->detail[0] = '\0';
    return simulate(s, c, k, cl, dt, e, flags, out, err);
}

/* q(zeta) of the file comment: wn times the simulated contact duration. */
static double pulse_q(double zeta)
{
    /* Near zeta = 1 both forms are 0/0; with zeta = cos(th), q = 2 th / sin th
     * = 2 + th^2 / 3 + ..., and th^2 = 2 (1 - zeta) to first order. */
    if (fabs(zeta - 1.0) < 1e-6)
        return 2.0 + 2.0 * (1.0 - zeta) / 3.0;
    if (zeta < 1.0)
        return 2.0 * acos(zeta) / sqrt(1.0 - zeta * zeta);
    return 2.0 * acosh(zeta) / sqrt(zeta * zeta - 1.0);
}

/* Damping ratio whose simulated unbraked pulse has restitution e:
 * zeta q(zeta) = -ln e, the left side increasing from 0 to infinity. */
static double zeta_for_e(double e)
{
    double target = -log(e);
    double lo = 0.0, hi = 1.0;
    while (hi * pulse_q(hi) < target && hi < 1e12)
        hi *= 2.0;
    for (int i = 0; i < 200 && hi - lo > 1e-15 * hi; i++) {
        double mid = 0.5 * (lo + hi);
        if (mid * pulse_q(mid) < target)
            lo = mid;
        else
            hi = mid;
    }
    return 0.5 * (lo + hi);
}

/* The unbraked law (ln k, ln c) whose simulated pulse has this dt and e
 * (the closed form above); e is clamped into (0, 1) so that any run maps to
 * a finite law. */
static void equivalent_law(double mbar, double dt, double e, double X[2])
{
    e = fmin(fmax(e, 1e-15), 1.0 - 1e-15);
    double zeta = zeta_for_e(e);
    double wn = pulse_q(zeta) / dt;
    X[0] = log(mbar * wn * wn);
    X[1] = log(2.0 * mbar * zeta * wn);
}

/* ---- curve B search ---------------------------------------------------- */

/* q(zeta) exp(h(zeta) / 2), h = zeta q: increasing from pi at zeta = 0. */
static double lock_g(double zeta)
{
    double q = pulse_q(zeta);
    return q * exp(0.5 * zeta * q);
}

/* The law (ln k, ln c) that the locked-bumper picture gives for a braked
 * pulse of dt, e, if that picture applies; returns 0 if not.
 *
 * When the struck car brakes harder than the striking one (f1 > f2) and the
 * law is stiff, the cars soon move as one and slide to rest together after
 * t_s = (m1 v1 + m2 v2) / (g (f1 m1 + f2 m2)), the crush held at the static
 * value d_s = m2 a / k_L by the force that makes the striking car decelerate
 * with the struck one, a = g m1 (f1 - f2) / (m1 + m2). The struck car then
 * stays at rest and the spring pushes the striking car back: with
 * w = sqrt(k_L / m2) and zeta = c_L / (2 sqrt(k_L m2)), the force returns to
 * 0 at the inflection of d(t) from d_s at rest, after q(zeta) / (2 w), at
 * the speed d_s w exp(-h(zeta) / 2) (h = zeta q, q of the file comment). So
 * dt = t_s + q / (2 w) and e = a exp(-h / 2) / (w v0): given dt > t_s and
 * e, q exp(h / 2) = 2 (dt - t_s) a / (v0 e) fixes zeta, then q fixes w. */
static int lock_law(const cp_case *c, double dt, double e, double x[2])
{
    double m1 = c->struck.mass, m2 = c->striking.mass;
    double f1 = c->struck.brake, f2 = c->striking.brake;
    double v0 = c->striking.speed - c->struck.speed;
    if (!(f1 > f2) || c->struck.speed < 0.0)
        return 0;
    double ts = (m1 * c->struck.speed + m2 * c->striking.speed) / (c->g * (f1 * m1 + f2 * m2));
    double T = dt - ts, a = c->g * m1 * (f1 - f2) / (m1 + m2);
    double K = 2.0 * T * a / (v0 * e);
    if (!(T > 0.0) || !(K > M_PI) || !isfinite(K))
        return 0;
    double lo = 0.0, hi = 1.0;
    while (lock_g(hi) < K && hi < 1e12)
        hi *= 2.0;
    for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; i++) {
        double mid = 0.5 * (lo + hi);
        if (lock_g(mid) < K)
            lo = mid;
        else
            hi = mid;
    }
    double zeta = 0.5 * (lo + hi), w = pulse_q(zeta) / (2.0 * T);
    double k = m2 * w * w;
    x[0] = log(k);
    x[1] = log(2.0 * zeta * sqrt(k * m2));
    return isfinite(x[0]) && isfinite(x[1]);
}

#define LB_TOL 1e-9       /* matched: |ln(dt/dt_t)| and |e - e_t| below this */
#define LB_ACCEPT 1e-7    /* a stall below this is the integrator's noise */
#define LB_STEP0 1.0      /* first trust radius, in ln k, ln c */
#define LB_STEP_MAX 4.0
#define LB_STEP_MIN 1e-6  /* a trust region this small: nothing left to try */
#define LB_FD_STEP 1e-5   /* finite-difference step in ln k, ln c */
#define LB_SPAN 30.0      /* laws within e^30 of the start in k and c, */
#define LB_WN_DT_MAX 1e4  /* with wn dt_t and c dt_t / mbar at most these: */
#define LB_C_DT_MAX 3e4   /* stiffer laws take the integrator 1e4 steps */
#define LB_MAX_STEPS 5000L /* steps of one trial run at most (a few ms) */
#define LB_FLAT 1e-2      /* |J^T R| / (|J| |R|) below this: a local minimum */
#define LB_CROSS 3        /* jumps met without progress: stop */
#define LB_STALL 8        /* runs without a closest run 1 % closer: stop */

/* One simulated trial law. */
typedef struct lb_trial {
    double x[2];   /* ln k, ln c */
    double R[2];   /* residual the steps solve (lb_try) */
    double merit;  /* |R|: compares trials of one mode */
    double merit0; /* |R| without the stop time: compares any two trials */
    double dt, e;
    double ts;     /* last stop of a car during contact, 0 if none */
    unsigned mode; /* which cars stopped during contact, and how it ended */
} lb_trial;

typedef struct lb_search {
    cp_solver *s;
    cp_case work; /* the linear case whose k, c are varied */
    cp_run run;   /* scratch run of every trial */
    double mbar, dt_t, e_t, X_t[2], x0[2];
    double k_max, c_max; /* LB_WN_DT_MAX, LB_C_DT_MAX */
    int lock;            /* the target is a locked pulse (lock_law) */
    int sims, cap;
    int have_best, best_at; /* best_at: runs when best came 1 % closer */
    lb_trial best;
    int n_failed;
    double fail_k, fail_c;
    char fail_msg[CP_ERROR_MSG_MAX];
    const char *stop; /* why the search ended unmatched */
    cp_error *err;    /* for CP_ERR_NOMEM */
} lb_search;

/* Signature of a run's mode: the stops during contact and the end rule.
 * Dt and e jump where it changes. lb_score adds LB_MODE_SHIFTED. */
#define LB_MODE_SHIFTED (1u << 31)
static unsigned run_mode(const cp_run *r)
{
    unsigned m = (unsigned)r->end_reason & 3u;
    for (size_t i = 0; i < r->n_events; i++) {
        unsigned bit;
        switch (r->events[i].kind) {
        case CP_EV_STOP: bit = 0; break;
        case CP_EV_REVERSE: bit = 1; break;
        case CP_EV_REST_IN_CONTACT: bit = 2; break;
        case CP_EV_CREEP_STOP: bit = 3; break;
        default: continue;
        }
        m |= 1u << (2u + 2u * bit + (r->events[i].vehicle == 2));
    }
    return m;
}

/* Time of the last stop of a car during contact, or 0. */
static double last_stop(const cp_run *r)
{
    double ts = 0.0;
    for (size_t i = 0; i < r->n_events; i++)
        if ((r->events[i].kind == CP_EV_STOP || r->events[i].kind == CP_EV_CREEP_STOP) &&
            r->events[i].t < r->dt)
            ts = r->events[i].t;
    return ts;
}

/* R of a run with ln(dt/dt_t) = rho and restitution e: its equivalent law
 * minus the target's, zero exactly at the target. */
static void lb_residual(const lb_search *ls, double rho, double e, double R[2])
{
    equivalent_law(ls->mbar, ls->dt_t * exp(rho), e, R);
    R[0] -= ls->X_t[0];
    R[1] -= ls->X_t[1];
}

/* R and the merits of trial t from its dt, e and stop time. */
static void lb_score(const lb_search *ls, lb_trial *t)
{
    lb_residual(ls, log(t->dt / ls->dt_t), t->e, t->R);
    t->merit0 = t->merit = hypot(t->R[0], t->R[1]);
    t->mode &= ~LB_MODE_SHIFTED;
    if (ls->lock && t->ts > 0.0 && ls->dt_t > t->ts) {
        /* A car stopped during contact: dt is mostly the time braking
         * takes to stop it, which the law hardly changes, and the rest
         * (the rebound) scales with the law as an unbraked pulse does.
         * Compare the rebounds. */
        double floor = 1e-6 * ls->dt_t;
        lb_residual(ls, log(fmax(t->dt - t->ts, floor) / fmax(ls->dt_t - t->ts, floor)), t->e,
                    t->R);
        t->merit = hypot(t->R[0], t->R[1]);
        t->mode |= LB_MODE_SHIFTED; /* a residual of its own */
    }
}

static int matched(const lb_trial *t, const lb_search *ls, double tol)
{
    return fabs(log(t->dt / ls->dt_t)) <= tol && fabs(t->e - ls->e_t) <= tol;
}

/* Simulate the law x. CP_OK fills *t; CP_ERR_SOLVER is an infeasible trial
 * (the run failed, or x is outside the searched range); CP_ERR_NOMEM ends
 * the search. The caller checks the budget. */
static cp_status lb_try(lb_search *ls, const double x[2], lb_trial *t)
{
    double k = exp(x[0]), c = exp(x[1]);
    if (!(fabs(x[0] - ls->x0[0]) <= LB_SPAN && fabs(x[1] - ls->x0[1]) <= LB_SPAN &&
          k <= ls->k_max && c <= ls->c_max)) {
        ls->n_failed++;
        ls->fail_k = k;
        ls->fail_c = c;
        snprintf(ls->fail_msg, sizeof ls->fail_msg, "outside the searched range");
        return CP_ERR_SOLVER;
    }
    ls->work.contact.k = k;
    ls->work.contact.cd = c;
    ls->sims++;
    cp_error e;
    cp_error_clear(&e);
    cp_status st = cp_simulate(ls->s, &ls->work, CP_SIM_CONTACT_ONLY, &ls->run, &e);
    if (st == CP_ERR_NOMEM)
        return cp_error_set(ls->err, st, "%s", e.msg);
    if (st == CP_OK && !(isfinite(ls->run.dt) && ls->run.dt > 0.0 && isfinite(ls->run.e))) {
        st = CP_ERR_SOLVER;
        snprintf(e.msg, sizeof e.msg, "the run has no contact duration");
    }
    if (st != CP_OK) {
        ls->n_failed++;
        ls->fail_k = k;
        ls->fail_c = c;
        snprintf(ls->fail_msg, sizeof ls->fail_msg, "%s", e.msg);
        return CP_ERR_SOLVER;
    }
    t->x[0] = x[0];
    t->x[1] = x[1];
    t->dt = ls->run.dt;
    t->e = ls->run.e;
    t->mode = run_mode(&ls->run);
    t->ts = last_stop(&ls->run);
    lb_score(ls, t);
    if (!ls->have_best || t->merit0 < 0.99 * ls->best.merit0)
        ls->best_at = ls->sims;
    if (!ls->have_best || t->merit0 < ls->best.merit0) {
        ls->best = *t;
        ls->have_best = 1;
    }
    return CP_OK;
}

/* Forward-difference Jacobian of R at cur into B (a column is kept when
 * both sides fail or change mode). CP_ERR_NOMEM or CP_OK. */
static cp_status lb_jacobian(lb_search *ls, const lb_trial *cur, double B[2][2])
{
    for (int j = 0; j < 2; j++) {
        for (int side = 0; side < 2 && ls->sims < ls->cap; side++) {
            double h = side == 0 ? LB_FD_STEP : -LB_FD_STEP, x[2] = {cur->x[0], cur->x[1]};
            x[j] += h;
            lb_trial t;
            cp_status st = lb_try(ls, x, &t);
            if (st == CP_ERR_NOMEM)
                return st;
            if (st != CP_OK || t.mode != cur->mode)
                continue;
            B[0][j] = (t.R[0] - cur->R[0]) / h;
            B[1][j] = (t.R[1] - cur->R[1]) / h;
            break;
        }
    }
    return CP_OK;
}

/* Powell's dogleg step for R + B s = 0 within |s| <= delta: the Newton
 * step if it fits, else the path from the steepest-descent (Cauchy) point
 * towards it, cut at delta. The Newton step is regularised, (B^T B + mu I)
 * s = -B^T R with mu = 1e-12 |B|^2, so that a singular B gives its
 * least-squares step instead of none. */
static void dogleg(double B[2][2], const double R[2], double delta, double s[2])
{
    /* g = B^T R, the gradient of |R + B s|^2 / 2 at s = 0 */
    double g[2] = {B[0][0] * R[0] + B[1][0] * R[1], B[0][1] * R[0] + B[1][1] * R[1]};
    double a00 = B[0][0] * B[0][0] + B[1][0] * B[1][0];
    double a01 = B[0][0] * B[0][1] + B[1][0] * B[1][1];
    double a11 = B[0][1] * B[0][1] + B[1][1] * B[1][1];
    double mu = 1e-12 * (a00 + a11);
    a00 += mu;
    a11 += mu;
    double det = a00 * a11 - a01 * a01;
    double sn[2] = {-(a11 * g[0] - a01 * g[1]) / det, -(-a01 * g[0] + a00 * g[1]) / det};
    if (hypot(sn[0], sn[1]) <= delta) {
        s[0] = sn[0];
        s[1] = sn[1];
        return;
    }
    double Bg[2] = {B[0][0] * g[0] + B[0][1] * g[1], B[1][0] * g[0] + B[1][1] * g[1]};
    double gg = g[0] * g[0] + g[1] * g[1], bb = Bg[0] * Bg[0] + Bg[1] * Bg[1];
    double gn = sqrt(gg);
    if (!(bb > 0.0) || !(gn > 0.0) || gg / bb * gn >= delta) {
        double f = gn > 0.0 ? delta / gn : 0.0;
        s[0] = -f * g[0];
        s[1] = -f * g[1];
        return;
    }
    double sc[2] = {-gg / bb * g[0], -gg / bb * g[1]};
    /* |sc + tau (sn - sc)| = delta, tau in [0, 1] */
    double d[2] = {sn[0] - sc[0], sn[1] - sc[1]};
    double a = d[0] * d[0] + d[1] * d[1], b = 2.0 * (sc[0] * d[0] + sc[1] * d[1]);
    double cc = sc[0] * sc[0] + sc[1] * sc[1] - delta * delta;
    double tau = (-b + sqrt(fmax(b * b - 4.0 * a * cc, 0.0))) / (2.0 * a);
    s[0] = sc[0] + tau * d[0];
    s[1] = sc[1] + tau * d[1];
}

/* Trust-region quasi-Newton from *cur (file comment). Returns CP_OK with
 * *cur matched to LB_TOL or with ls->stop set, or CP_ERR_NOMEM. */
static cp_status lb_solve(lb_search *ls, lb_trial *cur)
{
    double B[2][2] = {{1.0, 0.0}, {0.0, 1.0}};
    double delta = LB_STEP0;
    int fresh = 0, refresh = 0, crossings = 0;
    double cross_merit = HUGE_VAL;
    cp_status st;
    for (;;) {
        if (matched(cur, ls, LB_TOL)) {
            ls->best = *cur;
            return CP_OK;
        }
        if (ls->sims >= ls->cap) {
            ls->stop = "simulation budget spent";
            return CP_OK;
        }
        if (ls->sims - ls->best_at >= LB_STALL) {
            ls->stop = "the closest run stopped improving";
            return CP_OK;
        }
        if (refresh && !fresh) {
            if ((st = lb_jacobian(ls, cur, B)) != CP_OK)
                return st;
            fresh = 1;
            refresh = 0;
            continue;
        }
        double bn = sqrt(B[0][0] * B[0][0] + B[0][1] * B[0][1] + B[1][0] * B[1][0] +
                         B[1][1] * B[1][1]);
        if (!(bn > 0.0) || !isfinite(bn)) {
            if (fresh) {
                ls->stop = "dt and e stopped responding to k_L and c_L";
                return CP_OK;
            }
            refresh = 1;
            continue;
        }
        if (fresh) {
            /* With the true Jacobian, R orthogonal to its range is a local
             * minimum of |R|: no nearby law comes closer. */
            double g0 = B[0][0] * cur->R[0] + B[1][0] * cur->R[1];
            double g1 = B[0][1] * cur->R[0] + B[1][1] * cur->R[1];
            if (hypot(g0, g1) <= LB_FLAT * bn * cur->merit) {
                ls->stop = "no nearby law comes closer (a local minimum of the mismatch)";
                return CP_OK;
            }
        }
        double s[2];
        dogleg(B, cur->R, delta, s);
        double n = hypot(s[0], s[1]);
        double x[2] = {cur->x[0] + s[0], cur->x[1] + s[1]};
        lb_trial t;
        st = lb_try(ls, x, &t);
        if (st == CP_ERR_NOMEM)
            return st;
        if (st != CP_OK) {
            delta = 0.25 * n; /* infeasible out there: stay closer */
        } else if (t.mode != cur->mode) {
            /* across a jump of dt and e: nothing to learn, stay closer
             * unless it is better there */
            if (t.merit0 < cur->merit0) {
                *cur = t;
                refresh = 1;
                fresh = 0;
            } else {
                delta = 0.25 * n;
                /* a jump met again without getting 10 % closer: the target
                 * lies beyond it */
                if (t.merit0 > 4.0 * cur->merit0) {
                    crossings = cur->merit0 > 0.9 * cross_merit ? crossings + 1 : 1;
                    cross_merit = cur->merit0;
                    if (crossings >= LB_CROSS) {
                        ls->stop = "the target lies beyond a jump of dt and e";
                        return CP_OK;
                    }
                }
            }
        } else {
            double pred[2] = {cur->R[0] + B[0][0] * s[0] + B[0][1] * s[1],
                              cur->R[1] + B[1][0] * s[0] + B[1][1] * s[1]};
            double pred_red = cur->merit - hypot(pred[0], pred[1]);
            double act_red = cur->merit - t.merit;
            double ratio = pred_red > 0.0 ? act_red / pred_red : (act_red > 0.0 ? 1.0 : -1.0);
            /* Broyden: B s = R(t) - R(cur) from now on */
            double ss = s[0] * s[0] + s[1] * s[1];
            for (int i = 0; i < 2; i++) {
                double y = t.R[i] - cur->R[i] - (B[i][0] * s[0] + B[i][1] * s[1]);
                B[i][0] += y * s[0] / ss;
                B[i][1] += y * s[1] / ss;
            }
            fresh = 0;
            if (ratio >= 0.1 && act_red > 0.0) {
                *cur = t;
                if (ratio >= 0.75 && n >= 0.99 * delta)
                    delta = fmin(3.0 * delta, LB_STEP_MAX);
                else if (ratio < 0.25) {
                    delta = 0.5 * n;
                    refresh = 1;
                }
            } else {
                delta = 0.5 * n;
                refresh = 1;
            }
        }
        if (delta < LB_STEP_MIN) {
            ls->stop = "no smaller change of k_L and c_L brought the run closer";
            return CP_OK;
        }
    }
}

/* Enough digits that a and b print differently (3 to 6 significant). */
static int digits_apart(double a, double b)
{
    char sa[32], sb[32];
    for (int d = 3; d < 6; d++) {
        snprintf(sa, sizeof sa, "%.*g", d, a);
        snprintf(sb, sizeof sb, "%.*g", d, b);
        if (strcmp(sa, sb) != 0)
            return d;
    }
    return 6;
}

/* out->detail: simulations, outcome, closest law, last failed trial. */
static void lb_detail(const lb_search *ls, int found, cp_linear *out)
{
    char *p = out->detail;
    size_t n = sizeof out->detail, used = 0;
    int w = snprintf(p, n, "curve B: %d simulations (at most %d)", out->n_sims,
                     CP_LINEAR_B_MAX_SIMS);
    used = w > 0 ? (size_t)w : 0;
    if (used < n && !found && ls->stop) {
        w = snprintf(p + used, n - used, "; stopped: %s", ls->stop);
        used += w > 0 ? (size_t)w : 0;
    }
    if (used < n && !found && ls->have_best) {
        w = snprintf(p + used, n - used,
                     "; closest law k_L = %.6g N/m, c_L = %.6g N s/m gave dt = %.6g s, "
                     "e = %.6g (target %.6g s, %.6g)",
                     exp(ls->best.x[0]), exp(ls->best.x[1]), ls->best.dt, ls->best.e,
                     ls->dt_t, ls->e_t);
        used += w > 0 ? (size_t)w : 0;
    }
    if (used < n && ls->n_failed > 0)
        snprintf(p + used, n - used, "; %d trial%s failed, the last (k_L = %.6g N/m, "
                                     "c_L = %.6g N s/m): %s",
                 ls->n_failed, ls->n_failed == 1 ? "" : "s", ls->fail_k, ls->fail_c,
                 ls->fail_msg);
}

cp_status cp_linear_curve_b(cp_solver *s, const cp_case *c, double dt, double e,
                            unsigned flags, cp_linear *out, cp_error *err)
{
    out->n_sims = 0;
    out->detail[0] = '\0';
    if (isfinite(e) && (e >= 1.0 || e <= 0.0))
        return cp_error_set(err, CP_ERR_UNREACHABLE,
                            "linear curve B: a restitution of %g cannot be reached: a damper "
                            "only dissipates energy (e < 1), and e > 0 for any finite damping",
                            e);
    cp_status st = check_target(dt, e, err);
    if (st != CP_OK)
        return st;
    if ((st = cp_case_validate(c, err)) != CP_OK)
        return st;

    lb_search ls;
    memset(&ls, 0, sizeof ls);
    ls.s = s;
    ls.mbar = cp_case_mbar(c);
    ls.dt_t = dt;
    ls.e_t = e;
    /* two runs are kept for the result: the recorded run, and the same to
     * the end of contact only should the motion after it fail */
    ls.cap = CP_LINEAR_B_MAX_SIMS - 2;
    ls.err = err;
    cp_linear_case(c, 1.0, 1.0, &ls.work);
    if (ls.work.sim.max_steps > LB_MAX_STEPS)
        ls.work.sim.max_steps = LB_MAX_STEPS;
    ls.k_max = ls.mbar * (LB_WN_DT_MAX / dt) * (LB_WN_DT_MAX / dt);
    ls.c_max = ls.mbar * LB_C_DT_MAX / dt;
    cp_run_init(&ls.run);
    /* Starts: the closed form, exact without braking, and the locked-pulse
     * law where that picture applies; the closer run wins. Curve A's law
     * (Eq 2-3 inverted) only if neither can be run. */
    equivalent_law(ls.mbar, dt, e, ls.X_t);
    ls.x0[0] = ls.X_t[0];
    ls.x0[1] = ls.X_t[1];
    double ka, ca, starts[3][2] = {{ls.x0[0], ls.x0[1]}};
    int n_starts = 1, lock_start = -1;
    if (lock_law(c, dt, e, starts[n_starts]))
        lock_start = n_starts++;
    if ((st = cp_linear_from_nominal(dt, e, ls.mbar, &ka, &ca, err)) != CP_OK)
        goto done;
    starts[n_starts][0] = log(ka);
    starts[n_starts][1] = log(ca);
    lb_trial cur = {{0.0, 0.0}, {0.0, 0.0}, 0.0, 0.0, 0.0, 0.0, 0.0, 0u}, t;
    int have = 0;
    for (int i = 0; i <= n_starts && (i < n_starts || !have); i++) {
        st = lb_try(&ls, starts[i], &t);
        if (st == CP_ERR_NOMEM)
            goto done;
        if (st == CP_OK && (!have || t.merit0 < cur.merit0)) {
            cur = t;
            have = 1;
            ls.lock = i == lock_start;
        }
    }
    if (ls.lock)
        lb_score(&ls, &cur); /* its residual as a locked pulse */
    if (have) {
        if ((st = lb_solve(&ls, &cur)) != CP_OK)
            goto done;
    } else {
        ls.stop = "no trial law could be simulated";
    }

    int found = ls.have_best && matched(&ls.best, &ls, LB_ACCEPT);
    const char *braked = c->struck.brake > 0.0 || c->striking.brake > 0.0 ? " and braking" : "";
    if (found) {
        double k = exp(ls.best.x[0]), cl = exp(ls.best.x[1]);
        cp_error ferr;
        cp_error_clear(&ferr);
        st = simulate(s, c, k, cl, dt, e, flags, out, &ferr);
        ls.sims++;
        if (st != CP_OK && st != CP_ERR_NOMEM && !(flags & CP_SIM_CONTACT_ONLY)) {
            /* The pulse ran in the search; what failed is the motion after
             * it. Keep the pulse. */
            ls.n_failed++;
            ls.fail_k = k;
            ls.fail_c = cl;
            snprintf(ls.fail_msg, sizeof ls.fail_msg,
                     "the run after the end of contact (recorded to the end of contact only): %s",
                     ferr.msg);
            st = simulate(s, c, k, cl, dt, e, flags | CP_SIM_CONTACT_ONLY, out, &ferr);
            ls.sims++;
        }
        out->n_sims = ls.sims;
        if (st == CP_OK) {
            lb_detail(&ls, 1, out);
        } else if (st == CP_ERR_NOMEM) {
            cp_error_set(err, st, "%s", ferr.msg);
        } else {
            ls.n_failed++;
            ls.fail_k = k;
            ls.fail_c = cl;
            snprintf(ls.fail_msg, sizeof ls.fail_msg, "%s", ferr.msg);
            lb_detail(&ls, 1, out);
            st = cp_error_set(err, CP_ERR_SOLVER,
                              "the linear spring-damper that gives the target duration %.3g s "
                              "and restitution %.3g with these masses%s could not be simulated "
                              "again",
                              dt, e, braked);
        }
        goto done;
    }
    out->n_sims = ls.sims;
    out->dt_target = dt;
    out->e_target = e;
    if (!ls.have_best) {
        out->k = out->c = out->dt_nominal = out->e_nominal = (double)NAN;
        lb_detail(&ls, 0, out);
        st = cp_error_set(err, CP_ERR_UNREACHABLE,
                          "no linear spring-damper reproduces both the target duration %.3g s "
                          "and restitution %.3g with these masses%s: none of the laws tried "
                          "could be simulated to the end of contact",
                          dt, e, braked);
        goto done;
    }
    out->k = exp(ls.best.x[0]);
    out->c = exp(ls.best.x[1]);
    cp_linear_nominal(out->k, out->c, ls.mbar, &out->dt_nominal, &out->e_nominal);
    lb_detail(&ls, 0, out);
    int dd = digits_apart(dt, ls.best.dt), de = digits_apart(e, ls.best.e);
    st = cp_error_set(err, CP_ERR_UNREACHABLE,
                      "no linear spring-damper reproduces both the target duration %.*g s "
                      "and restitution %.*g with these masses%s; the closest found gave "
                      "%.*g s and %.*g",
                      dd, dt, de, e, braked, dd, ls.best.dt, de, ls.best.e);
done:
    cp_run_free(&ls.run);
    return st;
}
