/*
 * fit.c — reconstruction (MODEL.md "Reconstruction"): k and cd such that
 * the nonlinear run of a case, its exponents a, b, c, d fixed, has a target
 * contact duration dt and restitution e.
 *
 * Scaling. Without braking the crush obeys
 *     mbar d'' = -(cd (t/t_p)^d' d'^b d^c + k d^a),  d(0) = 0, d'(0) = v0
 * (d' the exponent of Eq 7 only after t_p). With d = v0 tau X, t = tau T
 * and tau^(a+1) = mbar v0^(1-a) / k this becomes X'' = -(Pi X'^b X^c + X^a),
 * X'(0) = 1, with the single group
 *     Pi = (cd / k) v0^(b+c-a) tau^(c-a)
 * (t/t_p is scale free). So e depends on Pi alone and dt = tau T(Pi): the
 * unbraked fit is a 1-D root find of e(Pi) = e_target followed by choosing
 * tau, hence k, for dt. For a = b = c = 1 this is Pi = cd v0 / k, the xi of
 * the Hunt-Crossley limit.
 *
 * Method. (1) Bracket e(Pi) - e_target in ln Pi from Pi = 1 and solve it by
 * the Illinois variant of regula falsi on the unbraked case; a target that
 * no Pi in [1e-12, 1e12] reaches is CP_ERR_UNREACHABLE with the range seen.
 * (2) Newton in (ln k, ln cd) on r = (ln(dt/dt_target), e - e_target) for
 * the real case (braking included), finite-difference Jacobian, backtracking
 * on |r|. Without braking (1) already solves it and (2) confirms it in one
 * run; with braking (2) does the work, and when it stalls the braking is
 * switched on in stages (continuation), each stage starting from the last.
 * One cp_solver and one cp_run serve every run of the fit.
 */
#include "crashpulse/fit.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "crashpulse/run.h"
#include "engine/illinois.h"

/* Converged when |ln(dt/dt_t)| and |e - e_t| are both below this; a stall
 * below FIT_ACCEPT is the integrator's noise floor, not a failure. */
#define FIT_TOL 1e-9
#define FIT_ACCEPT 1e-7
#define FIT_MAX_NEWTON 40
#define FIT_MAX_BACKTRACK 12
#define FIT_FD_STEP 1e-6
#define FIT_LNPI_RANGE 27.6 /* |ln Pi| <= 27.6: Pi in about [1e-12, 1e12] */

typedef struct fit_ctx {
    cp_solver *s;
    cp_case work; /* the case whose k, cd are varied */
    cp_run run;   /* reused by every run */
    double dt_t, e_t;
    int sims;
    cp_error *err;
} fit_ctx;

/* Run the work case with k, cd; dt and e of the run. */
static cp_status run_at(fit_ctx *x, double k, double cd, double *dt, double *e)
{
    /* A target the case's ranges cannot reach is the target's fault, not the
     * trial law's: say so in terms of the target. */
    if (!(k <= CP_CASE_K_MAX) || !(cd <= CP_CASE_CD_MAX)) {
        int is_k = !(k <= CP_CASE_K_MAX);
        double v = is_k ? k : cd;
        char need[48];
        if (isfinite(v))
            snprintf(need, sizeof need, "of about %.3g", v);
        else
            snprintf(need, sizeof need, "beyond any finite number");
        return cp_error_set(x->err, CP_ERR_INPUT,
                            "fit: the target contact duration %.6g s is too short for this "
                            "case: it needs a %s %s, more than the %.0e a case may have",
                            x->dt_t, is_k ? "stiffness k" : "damping cd", need,
                            is_k ? CP_CASE_K_MAX : CP_CASE_CD_MAX);
    }
    x->work.contact.k = k;
    x->work.contact.cd = cd;
    x->sims++;
    cp_status st = cp_simulate(x->s, &x->work, CP_SIM_CONTACT_ONLY, &x->run, x->err);
    if (st != CP_OK)
        return st;
    *dt = x->run.dt;
    *e = x->run.e;
    if (!(isfinite(*dt) && *dt > 0.0 && isfinite(*e)))
        return cp_error_set(x->err, CP_ERR_SOLVER,
                            "fit: the run with k = %.6g, cd = %.6g has no contact duration",
                            k, cd);
    return CP_OK;
}

/* Residual in the Newton variables (ln k, ln cd). */
static cp_status residual(fit_ctx *x, const double p[2], double r[2], double *dt,
                          double *e)
{
    double dt_, e_;
    cp_status st = run_at(x, exp(p[0]), exp(p[1]), &dt_, &e_);
    if (st != CP_OK)
        return st;
    r[0] = log(dt_ / x->dt_t);
    r[1] = e_ - x->e_t;
    if (dt)
        *dt = dt_;
    if (e)
        *e = e_;
    return CP_OK;
}

static double rnorm(const double r[2])
{
    return fmax(fabs(r[0]), fabs(r[1]));
}

/* Safeguarded Newton from p (updated in place). Returns CP_OK on convergence,
 * CP_ERR_UNREACHABLE (message in x->err) when it stalls, or a run's error. */
static cp_status newton(fit_ctx *x, double p[2], cp_fit *out)
{
    double r[2], dt = 0.0, e = 0.0;
    cp_status st = residual(x, p, r, &dt, &e);
    if (st != CP_OK)
        return st;
    int it;
    for (it = 0; it < FIT_MAX_NEWTON; it++) {
        if (fabs(r[0]) <= FIT_TOL && fabs(r[1]) <= FIT_TOL)
            break;
        /* Forward-difference Jacobian in the log variables. */
        double J[2][2];
        for (int j = 0; j < 2; j++) {
            double q[2] = {p[0], p[1]}, rq[2], h = FIT_FD_STEP;
            q[j] += h;
            st = residual(x, q, rq, NULL, NULL);
            if (st != CP_OK && st != CP_ERR_NOMEM) {
                /* The run failed just beside p: difference the other way. */
                h = -h;
                q[j] = p[j] + h;
                st = residual(x, q, rq, NULL, NULL);
            }
            if (st != CP_OK)
                return st;
            J[0][j] = (rq[0] - r[0]) / h;
            J[1][j] = (rq[1] - r[1]) / h;
        }
        double det = J[0][0] * J[1][1] - J[0][1] * J[1][0];
        double scale = fabs(J[0][0] * J[1][1]) + fabs(J[0][1] * J[1][0]);
        if (!(fabs(det) > 1e-12 * scale) || !isfinite(det)) {
            if (rnorm(r) <= FIT_ACCEPT)
                break;
            return cp_error_set(x->err, CP_ERR_UNREACHABLE,
                                "fit: dt and e stopped responding independently to k and cd "
                                "(singular Jacobian) at k = %.6g, cd = %.6g, where dt = %.6g s, "
                                "e = %.6g",
                                exp(p[0]), exp(p[1]), dt, e);
        }
        double step[2] = {-(J[1][1] * r[0] - J[0][1] * r[1]) / det,
                          -(-J[1][0] * r[0] + J[0][0] * r[1]) / det};
        /* At most a factor e^2 per iteration in k or cd. */
        double big = fmax(fabs(step[0]), fabs(step[1]));
        if (big > 2.0) {
            step[0] *= 2.0 / big;
            step[1] *= 2.0 / big;
        }
        double lam = 1.0, n0 = rnorm(r);
        int accepted = 0;
        for (int b = 0; b < FIT_MAX_BACKTRACK; b++, lam *= 0.5) {
            double q[2] = {p[0] + lam * step[0], p[1] + lam * step[1]}, rq[2], dq, eq;
            st = residual(x, q, rq, &dq, &eq);
            if (st == CP_ERR_NOMEM)
                return st;
            if (st != CP_OK)
                continue; /* the run failed out there: a shorter step */
            if (rnorm(rq) < (1.0 - 1e-4 * lam) * n0) {
                p[0] = q[0];
                p[1] = q[1];
                r[0] = rq[0];
                r[1] = rq[1];
                dt = dq;
                e = eq;
                accepted = 1;
                break;
            }
        }
        if (!accepted) {
            if (n0 <= FIT_ACCEPT)
                break;
            return cp_error_set(x->err, CP_ERR_UNREACHABLE,
                                "fit: no k, cd found for dt = %.6g s, e = %.6g with these "
                                "exponents; the closest run (k = %.6g N/m^a, cd = %.6g) has "
                                "dt = %.6g s, e = %.6g",
                                x->dt_t, x->e_t, exp(p[0]), exp(p[1]), dt, e);
        }
    }
    if (it == FIT_MAX_NEWTON && rnorm(r) > FIT_ACCEPT)
        return cp_error_set(x->err, CP_ERR_UNREACHABLE,
                            "fit: no convergence in %d iterations for dt = %.6g s, e = %.6g; "
                            "last run (k = %.6g, cd = %.6g) has dt = %.6g s, e = %.6g",
                            FIT_MAX_NEWTON, x->dt_t, x->e_t, exp(p[0]), exp(p[1]), dt, e);
    out->k = exp(p[0]);
    out->cd = exp(p[1]);
    out->dt = dt;
    out->e = e;
    out->iterations = it;
    return CP_OK;
}

static cp_status check_target(const cp_case *c, double dt, double e, cp_error *err)
{
    if (!(isfinite(dt) && dt > 0.0))
        return cp_error_set(err, CP_ERR_INPUT,
                            "fit: expected a target contact duration > 0 s, found %g", dt);
    if (!isfinite(e))
        return cp_error_set(err, CP_ERR_INPUT,
                            "fit: expected a finite target restitution, found %g", e);
    if (e >= 1.0)
        return cp_error_set(err, CP_ERR_UNREACHABLE,
                            "fit: a restitution of %g cannot be reached: the contact law only "
                            "dissipates energy, so e < 1 (e -> 1 as cd -> 0)", e);
    if (e <= 0.0)
        return cp_error_set(err, CP_ERR_UNREACHABLE,
                            "fit: a restitution of %g cannot be reached: e > 0 for every finite "
                            "damping (e -> 0 only as cd -> infinity)", e);
    cp_case v = *c;
    v.contact.k = 1.0; /* ignored by the fit; any valid value */
    v.contact.cd = 1.0;
    return cp_case_validate(&v, err);
}

/* The work case: c with enough simulated time for the target duration. */
static void setup(fit_ctx *x, cp_solver *s, const cp_case *c, double dt, double e,
                  cp_error *err)
{
    x->s = s;
    x->work = *c;
    cp_run_init(&x->run);
    x->dt_t = dt;
    x->e_t = e;
    x->sims = 0;
    x->err = err;
    if (x->work.sim.t_end < 20.0 * dt)
        x->work.sim.t_end = fmin(100.0, 20.0 * dt);
    if (x->work.sim.sample < x->work.sim.t_end / 1e6)
        x->work.sim.sample = x->work.sim.t_end / 1e6;
}

cp_status cp_fit_solve_from(cp_solver *s, const cp_case *c, double dt, double e,
                            double k0, double cd0, cp_fit *out, cp_error *err)
{
    memset(out, 0, sizeof *out);
    cp_status st = check_target(c, dt, e, err);
    if (st != CP_OK)
        return st;
    if (!(isfinite(k0) && k0 > 0.0 && isfinite(cd0) && cd0 > 0.0))
        return cp_error_set(err, CP_ERR_INPUT,
                            "fit: expected a start k0, cd0 > 0, found %g, %g", k0, cd0);
    fit_ctx x;
    setup(&x, s, c, dt, e, err);
    double p[2] = {log(k0), log(cd0)};
    st = newton(&x, p, out);
    out->simulations = x.sims;
    cp_run_free(&x.run);
    return st;
}

/* ---- 1-D searches ------------------------------------------------------ */

/* g(y) = value - target of one 1-D search; arg is the search's own data. */
typedef cp_status (*fit_fn)(fit_ctx *x, void *arg, double y, double *g);

typedef struct root1 {
    double y, g;    /* the last point run, which is the root when found */
    double gmin, gmax; /* range of g seen */
    int found;
    cp_error edge;  /* why the bracket search stopped, if a run failed */
} root1;

/* One 1-D search's g as a cp_illinois_fn. */
typedef struct fit_eval {
    fit_ctx *x;
    fit_fn f;
    void *arg;
} fit_eval;

static cp_status fit_eval_fn(void *ctx, double y, double *g)
{
    fit_eval *fe = ctx;
    return fe->f(fe->x, fe->arg, y, g);
}

/* Root of g(y) = 0 for g monotone with the sign of slope: expand a bracket
 * from y0 in steps growing by 1.5 (within |y - y0| <= span), then Illinois
 * regula falsi to |g| <= tol. A run failing during the expansion marks the
 * edge of the usable range (r->edge); r->found = 0 when no bracket exists
 * there, and the caller words the message. */
static cp_status root_find(fit_ctx *x, fit_fn f, void *arg, double y0, double step,
                           double span, double slope, double tol, root1 *r)
{
    cp_error *user = x->err;
    cp_error_clear(&r->edge);
    r->found = 0;
    double ya = y0, ga;
    cp_status st = f(x, arg, ya, &ga);
    if (st != CP_OK)
        return st;
    r->y = ya;
    r->g = r->gmin = r->gmax = ga;
    if (fabs(ga) <= tol) {
        r->found = 1;
        return CP_OK;
    }
    double dir = (ga > 0.0) == (slope > 0.0) ? -1.0 : 1.0;
    double yb = ya, gb = ga;
    for (;;) {
        ya = yb;
        ga = gb;
        yb = ya + dir * step;
        step *= 1.5;
        if (fabs(yb - y0) > span)
            return CP_OK;
        x->err = &r->edge;
        st = f(x, arg, yb, &gb);
        x->err = user;
        if (st == CP_ERR_NOMEM)
            return cp_error_set(user, st, "%s", r->edge.msg);
        if (st != CP_OK)
            return CP_OK; /* cannot be run further out */
        cp_error_clear(&r->edge);
        r->y = yb;
        r->g = gb;
        r->gmin = fmin(r->gmin, gb);
        r->gmax = fmax(r->gmax, gb);
        if (fabs(gb) <= tol) {
            r->found = 1;
            return CP_OK;
        }
        if ((ga > 0.0) != (gb > 0.0))
            break;
    }
    /* the last point run is the root (callers read their run's results) */
    fit_eval fe = {x, f, arg};
    cp_illinois_opts o = {1e-14 * fmax(1.0, fmax(fabs(ya), fabs(yb))), tol, 60};
    cp_illinois_result ir;
    switch (cp_illinois(fit_eval_fn, &fe, ya, ga, yb, gb, &o, &ir)) {
    case CP_ILLINOIS_FN_FAILED:
        return ir.fn_status;
    case CP_ILLINOIS_NO_SIGN_CHANGE: /* only for a NaN, which is no root */
        return CP_OK;
    case CP_ILLINOIS_ROOT:
    case CP_ILLINOIS_MAX_ITER: /* the best point reached */
        break;
    }
    r->y = ir.x;
    r->g = ir.fx;
    r->found = 1;
    return CP_OK;
}

/* ---- scaling (file comment) -------------------------------------------- */

typedef struct fit_scale {
    double mbar, v0, a, b, c;
} fit_scale;

/* k whose time scale is tau: tau^(a+1) = mbar v0^(1-a) / k. */
static double scale_k(const fit_scale *q, double tau)
{
    return q->mbar * pow(q->v0, 1.0 - q->a) / pow(tau, q->a + 1.0);
}

/* cd of the group Pi for k and its tau. */
static double scale_cd(const fit_scale *q, double pi, double k, double tau)
{
    return pi * k * pow(q->v0, q->a - q->b - q->c) * pow(tau, q->a - q->c);
}

/* Phase 1: e(Pi) - e_t of the unbraked run at ln Pi = y, tau fixed. */
typedef struct pi_search {
    fit_scale q;
    double tau;
    double T; /* dt / tau of the last run */
} pi_search;

static cp_status pi_fn(fit_ctx *x, void *arg, double y, double *g)
{
    pi_search *ps = arg;
    double k = scale_k(&ps->q, ps->tau), dt, e;
    cp_status st = run_at(x, k, scale_cd(&ps->q, exp(y), k, ps->tau), &dt, &e);
    if (st != CP_OK)
        return st;
    ps->T = dt / ps->tau;
    *g = e - x->e_t;
    return CP_OK;
}

/* Braked search: for ln Pi = y, the tau (hence k) that gives the target
 * duration, found by an inner 1-D search on ln tau; g = e - e_t there. */
typedef struct braked_search {
    fit_scale q;
    double pi;     /* of the current outer point */
    double z;      /* ln tau of the last inner solution: next inner start */
    double k, cd;  /* of the last inner solution */
} braked_search;

static cp_status tau_fn(fit_ctx *x, void *arg, double z, double *g)
{
    braked_search *bs = arg;
    double tau = exp(z);
    double k = scale_k(&bs->q, tau), cd = scale_cd(&bs->q, bs->pi, k, tau), dt, e;
    cp_status st = run_at(x, k, cd, &dt, &e);
    if (st != CP_OK)
        return st;
    bs->k = k;
    bs->cd = cd;
    *g = log(dt / x->dt_t);
    return CP_OK;
}

static cp_status braked_fn(fit_ctx *x, void *arg, double y, double *g)
{
    braked_search *bs = arg;
    bs->pi = exp(y);
    root1 r;
    cp_status st = root_find(x, tau_fn, bs, bs->z, 0.3, 12.0, 1.0, 0.1 * FIT_TOL, &r);
    if (st != CP_OK)
        return st;
    if (!r.found)
        return cp_error_set(x->err, CP_ERR_UNREACHABLE,
                            "fit: no stiffness gives dt = %.6g s at Pi = %.6g (durations "
                            "seen: %.6g to %.6g s)%s%s",
                            x->dt_t, bs->pi, x->dt_t * exp(r.gmin), x->dt_t * exp(r.gmax),
                            r.edge.status != CP_OK ? "; " : "", r.edge.msg);
    bs->z = r.y;
    *g = x->run.e - x->e_t; /* the inner search's last run is its root */
    return CP_OK;
}

/* ---- the fit ----------------------------------------------------------- */

cp_status cp_fit_solve(cp_solver *s, const cp_case *c, double dt, double e,
                       cp_fit *out, cp_error *err)
{
    memset(out, 0, sizeof *out);
    cp_status st = check_target(c, dt, e, err);
    if (st != CP_OK)
        return st;
    fit_ctx x;
    setup(&x, s, c, dt, e, err);
    fit_scale q = {cp_case_mbar(c), c->striking.speed - c->struck.speed, c->contact.a,
                   c->contact.b, c->contact.c};
    int braked = c->struck.brake > 0.0 || c->striking.brake > 0.0;

    /* (1) The unbraked problem: e(Pi) = e_t, then tau for dt. */
    x.work.struck.brake = 0.0;
    x.work.striking.brake = 0.0;
    pi_search ps = {q, dt / 3.0, 0.0}; /* any tau would do; dt/3 keeps runs short */
    root1 r;
    if ((st = root_find(&x, pi_fn, &ps, 0.0, 1.5, FIT_LNPI_RANGE, -1.0, 0.1 * FIT_TOL,
                        &r)) != CP_OK)
        goto done;
    x.work.struck.brake = c->struck.brake;
    x.work.striking.brake = c->striking.brake;
    if (!r.found && !braked) {
        st = cp_error_set(err, CP_ERR_UNREACHABLE,
                          "fit: a restitution of %.6g cannot be reached with exponents "
                          "a = %g, b = %g, c = %g, d = %g at a closing speed of %.6g m/s: "
                          "runs reach only e in [%.4g, %.4g]%s%s",
                          e, c->contact.a, c->contact.b, c->contact.c, c->contact.d, q.v0,
                          r.gmin + e, r.gmax + e, r.edge.status != CP_OK ? "; beyond that: " : "",
                          r.edge.msg);
        goto done;
    }
    double p[2] = {0.0, 0.0};
    if (r.found) {
        double tau = dt / ps.T;
        double k0 = scale_k(&q, tau);
        p[0] = log(k0);
        p[1] = log(scale_cd(&q, exp(r.y), k0, tau));
        /* (2) Newton on the real case: one confirming run without braking. */
        st = newton(&x, p, out);
        if (st == CP_OK || st == CP_ERR_NOMEM || !braked)
            goto done;
    }

    /* (3) Braking moves the answer too far for Newton from the unbraked
     * start: search e(Pi) with the duration held at the target by an inner
     * search on the stiffness, then polish with Newton. */
    braked_search bs = {q, 1.0, log(dt / 3.0), 0.0, 0.0};
    cp_error_clear(&r.edge);
    if ((st = root_find(&x, braked_fn, &bs, 0.0, 1.0, FIT_LNPI_RANGE, -1.0, 0.1 * FIT_TOL,
                        &r)) != CP_OK)
        goto done;
    if (!r.found) {
        st = cp_error_set(err, CP_ERR_UNREACHABLE,
                          "fit: a restitution of %.6g cannot be reached with exponents "
                          "a = %g, b = %g, c = %g, d = %g and this braking: runs lasting "
                          "%.6g s reach only e in [%.4g, %.4g]%s%s",
                          e, c->contact.a, c->contact.b, c->contact.c, c->contact.d, dt,
                          r.gmin + e, r.gmax + e, r.edge.status != CP_OK ? "; beyond that: " : "",
                          r.edge.msg);
        goto done;
    }
    p[0] = log(bs.k);
    p[1] = log(bs.cd);
    st = newton(&x, p, out);
done:
    out->simulations = x.sims;
    cp_run_free(&x.run);
    return st;
}
