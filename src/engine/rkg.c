/* rkg.c — Runge-Kutta-Gill with event location by bisection (see rkg.h). */
#include "engine/rkg.h"

#include <math.h>
#include <string.h>

void cp_rkg_setup(cp_rkg *r, double h)
{
    memset(r, 0, sizeof *r);
    r->h = h;
}

void cp_rkg_free(cp_rkg *r)
{
    (void)r;
}

/* One Gill step of size h from (t, y) into out (Gill 1951: the classical
 * 4th-order scheme with the sqrt(2) weights). Returns -1 on a non-finite
 * value. */
static int gill_step(const cp_impact *im, double t, const double *y, double h, double *out)
{
    const double r2 = sqrt(0.5);
    double k1[CP_NSTATE], k2[CP_NSTATE], k3[CP_NSTATE], k4[CP_NSTATE], w[CP_NSTATE];
    int bad = cp_impact_rhs(im, t, y, k1);
    for (int i = 0; i < CP_NSTATE; i++)
        w[i] = y[i] + 0.5 * h * k1[i];
    bad |= cp_impact_rhs(im, t + 0.5 * h, w, k2);
    for (int i = 0; i < CP_NSTATE; i++)
        w[i] = y[i] + h * ((r2 - 0.5) * k1[i] + (1.0 - r2) * k2[i]);
    bad |= cp_impact_rhs(im, t + 0.5 * h, w, k3);
    for (int i = 0; i < CP_NSTATE; i++)
        w[i] = y[i] + h * (-r2 * k2[i] + (1.0 + r2) * k3[i]);
    bad |= cp_impact_rhs(im, t + h, w, k4);
    for (int i = 0; i < CP_NSTATE; i++)
        out[i] = y[i] + h / 6.0 * (k1[i] + (2.0 - 2.0 * r2) * k2[i] + (2.0 + 2.0 * r2) * k3[i]
                                   + k4[i]);
    return bad ? -1 : 0;
}

cp_status cp_rkg_restart(cp_rkg *r, const cp_impact *im, double t0, const double *y0,
                         cp_error *err)
{
    (void)err;
    r->im = im;
    cp_impact_root_dirs(im, r->dir);
    r->t = r->tc = t0;
    memcpy(r->y, y0, sizeof r->y);
    memcpy(r->yc, y0, sizeof r->yc);
    cp_impact_roots(im, t0, y0, r->gc);
    r->have_next = 0;
    r->steps = 0;
    return CP_OK;
}

long cp_rkg_steps(const cp_rkg *r)
{
    return r->steps;
}

/* Did root function i cross in its direction between values a and b? A
 * function that starts exactly at 0 (an event just handled) has not. */
static int crossed(int dir, double a, double b)
{
    if (dir < 0)
        return a > 0.0 && b <= 0.0;
    if (dir > 0)
        return a < 0.0 && b >= 0.0;
    return 0;
}

static int any_crossed(const cp_rkg *r, const double *g)
{
    for (int i = 0; i < CP_NROOT; i++)
        if (crossed(r->dir[i], r->gc[i], g[i]))
            return 1;
    return 0;
}

static cp_status bad_value(cp_error *err, double t)
{
    return cp_error_set(err, CP_ERR_SOLVER,
                        "the contact force or a state became non-finite near t = %.9g s "
                        "(Runge-Kutta-Gill; check the contact law or reduce sim.rkg_step)",
                        t);
}

cp_status cp_rkg_advance(cp_rkg *r, double tout, long max_steps, double *t, double *y,
                         int *roots, int *hit, cp_error *err)
{
    const cp_impact *im = r->im;
    *hit = 0;
    for (;;) {
        if (!r->have_next) {
            if (r->steps >= max_steps) {
                /* report where it stopped: the last grid point */
                *t = r->t;
                memcpy(y, r->y, sizeof r->y);
                return cp_error_set(err, CP_ERR_SOLVER,
                                    "step limit of %ld steps (the larger of sim.max_steps "
                                    "and 2 sim.end / sim.rkg_step + 2000) reached at t = "
                                    "%.9g s with the Runge-Kutta-Gill step %.3g s",
                                    max_steps, r->t, r->h);
            }
            r->tn = r->t + r->h;
            if (gill_step(im, r->t, r->y, r->h, r->yn) != 0)
                return bad_value(err, r->tn);
            cp_impact_roots(im, r->tn, r->yn, r->gn);
            r->have_next = 1;
            r->steps++;
        }
        if (any_crossed(r, r->gn)) {
            /* bisection on the fraction of the grid step */
            double lo = (r->tc - r->t) / r->h, hi = 1.0;
            double ym[CP_NSTATE], gm[CP_NROOT], yhi[CP_NSTATE], ghi[CP_NROOT];
            memcpy(yhi, r->yn, sizeof yhi);
            memcpy(ghi, r->gn, sizeof ghi);
            double tol = 4e-16 * (1.0 + fabs(r->t) / r->h);
            while (hi - lo > tol) {
                double mid = 0.5 * (lo + hi);
                if (mid <= lo || mid >= hi)
                    break;
                if (gill_step(im, r->t, r->y, mid * r->h, ym) != 0)
                    return bad_value(err, r->t + mid * r->h);
                cp_impact_roots(im, r->t + mid * r->h, ym, gm);
                if (any_crossed(r, gm)) {
                    hi = mid;
                    memcpy(yhi, ym, sizeof yhi);
                    memcpy(ghi, gm, sizeof ghi);
                } else {
                    lo = mid;
                }
            }
            double tr = hi >= 1.0 ? r->tn : r->t + hi * r->h;
            if (tr <= tout) {
                for (int i = 0; i < CP_NROOT; i++)
                    roots[i] = crossed(r->dir[i], r->gc[i], ghi[i])
                                   ? (ghi[i] > r->gc[i] ? 1 : -1)
                                   : 0;
                /* the cursor moves past this root; the grid stays */
                r->tc = tr;
                memcpy(r->yc, yhi, sizeof r->yc);
                memcpy(r->gc, ghi, sizeof r->gc);
                *t = tr;
                memcpy(y, yhi, CP_NSTATE * sizeof *y);
                *hit = 1;
                return CP_OK;
            }
        }
        if (r->tn >= tout) {
            if (r->tn == tout) {
                memcpy(y, r->yn, CP_NSTATE * sizeof *y);
            } else if (gill_step(im, r->t, r->y, tout - r->t, y) != 0) {
                return bad_value(err, tout);
            }
            *t = tout;
            return CP_OK;
        }
        r->t = r->tc = r->tn;
        memcpy(r->y, r->yn, sizeof r->y);
        memcpy(r->yc, r->yn, sizeof r->yc);
        memcpy(r->gc, r->gn, sizeof r->gc);
        r->have_next = 0;
    }
}
