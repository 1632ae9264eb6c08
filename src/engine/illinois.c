/* illinois.c — the Illinois variant of regula falsi (illinois.h). */
#include "engine/illinois.h"

#include <math.h>

cp_illinois_status cp_illinois(cp_illinois_fn f, void *ctx, double a, double fa, double b,
                               double fb, const cp_illinois_opts *o, cp_illinois_result *r)
{
    if (b < a) {
        double t = a, ft = fa;
        a = b;
        fa = fb;
        b = t;
        fb = ft;
    }
    r->lo = a;
    r->flo = fa;
    r->hi = b;
    r->fhi = fb;
    r->iter = 0;
    r->fn_status = CP_OK;
    r->x = b;
    r->fx = fb;
    if (fabs(fa) <= o->ftol) {
        r->x = a;
        r->fx = fa;
        return CP_ILLINOIS_ROOT;
    }
    if (fabs(fb) <= o->ftol)
        return CP_ILLINOIS_ROOT;
    /* A NaN is "not <= 0": it takes the positive end's side. */
    if ((fa <= 0.0) == (fb <= 0.0))
        return CP_ILLINOIS_NO_SIGN_CHANGE;
    const int lo_pos = !(fa <= 0.0);
    /* the values the secant uses: f at the ends, halved by the Illinois rule */
    double wlo = fa, whi = fb;
    int moved = 0; /* +1: lo was replaced last, -1: hi was */
    for (;;) {
        if (r->hi - r->lo <= o->xtol)
            return CP_ILLINOIS_ROOT;
        if (r->iter >= o->max_iter)
            return CP_ILLINOIS_MAX_ITER;
        double lo = r->lo, hi = r->hi;
        double x = hi - whi * ((hi - lo) / (whi - wlo));
        if (!isfinite(wlo) || !isfinite(whi))
            x = 0.5 * (lo + hi);
        double xa = lo + 0.5 * o->xtol, xb = hi - 0.5 * o->xtol;
        x = x > xa ? (x < xb ? x : xb) : xa; /* (a NaN lands on xa) */
        double fx;
        cp_status st = f(ctx, x, &fx);
        r->iter++;
        if (st != CP_OK) {
            r->fn_status = st;
            return CP_ILLINOIS_FN_FAILED;
        }
        r->x = x;
        r->fx = fx;
        const int pos = !(fx <= 0.0);
        if (pos == lo_pos) {
            r->lo = x;
            r->flo = wlo = fx;
            if (moved > 0)
                whi *= 0.5;
            moved = 1;
        } else {
            r->hi = x;
            r->fhi = whi = fx;
            if (moved < 0)
                wlo *= 0.5;
            moved = -1;
        }
        if (fabs(fx) <= o->ftol)
            return CP_ILLINOIS_ROOT;
    }
}
