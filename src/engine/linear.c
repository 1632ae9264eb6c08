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
 * which gives curve B in closed form when there is no braking. With braking
 * curve B is a genuine two-unknown root find (fit.c) started from it.
 */
#include "crashpulse/linear.h"

#include <math.h>
#include <string.h>

#include "crashpulse/fit.h"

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
        *dt = INFINITY;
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

cp_status cp_linear_curve_b(cp_solver *s, const cp_case *c, double dt, double e,
                            unsigned flags, cp_linear *out, cp_error *err)
{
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
    double mbar = cp_case_mbar(c);
    /* Closed form of the unbraked pulse: exact without braking, the start of
     * the root find with it. */
    double zeta = zeta_for_e(e);
    double wn = pulse_q(zeta) / dt;
    double k0 = mbar * wn * wn, c0 = 2.0 * mbar * zeta * wn;

    cp_case lc;
    cp_linear_case(c, k0, c0, &lc);
    cp_fit fit;
    cp_error ferr;
    cp_error_clear(&ferr);
    st = cp_fit_solve_from(s, &lc, dt, e, k0, c0, &fit, &ferr);
    if (st != CP_OK && st != CP_ERR_NOMEM) {
        /* A poor start (heavy braking): the full search of fit.c. */
        st = cp_fit_solve(s, &lc, dt, e, &fit, &ferr);
    }
    if (st != CP_OK) {
        if (err) {
            *err = ferr;
            cp_error_prefix(err, "searching k_L, c_L for a simulated pulse ending at %.4g s "
                                 "with e = %.4g: ", dt, e);
        }
        return st;
    }
    return simulate(s, c, fit.k, fit.cd, dt, e, flags, out, err);
}
