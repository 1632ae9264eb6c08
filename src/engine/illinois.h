/*
 * illinois.h — the Illinois variant of regula falsi, the engine's one
 * bracketing root finder (private to the engine).
 *
 * Secant steps between the two ends of a bracket whose values have opposite
 * signs; each new point replaces the end of its own sign, and when the same
 * end is replaced twice in a row the value kept at the other end is halved,
 * so that both ends move and the bracket shrinks superlinearly.
 *
 *     cp_illinois_opts o = {.xtol = 1e-12, .ftol = 0.0, .max_iter = 100};
 *     cp_illinois_result r;
 *     if (cp_illinois(f, ctx, a, fa, b, fb, &o, &r) == CP_ILLINOIS_ROOT)
 *         use(r.x);
 */
#ifndef CP_ENGINE_ILLINOIS_H
#define CP_ENGINE_ILLINOIS_H

#include "crashpulse/status.h"

/* f(x) into *fx; anything but CP_OK stops the search (the function keeps
 * its own error text in ctx). */
typedef cp_status (*cp_illinois_fn)(void *ctx, double x, double *fx);

typedef struct cp_illinois_opts {
    double xtol; /* done once the bracket is at most this wide (>= 0) */
    double ftol; /* done at a point with |f| <= ftol (0: an exact zero only) */
    int max_iter; /* evaluations of f at most */
} cp_illinois_opts;

typedef enum cp_illinois_status {
    CP_ILLINOIS_ROOT = 0,        /* a point with |f| <= ftol, or a bracket within xtol */
    CP_ILLINOIS_MAX_ITER,        /* max_iter evaluations and neither */
    CP_ILLINOIS_NO_SIGN_CHANGE,  /* f(a) and f(b) on the same side of 0; f not called */
    CP_ILLINOIS_FN_FAILED        /* f failed; its status is in fn_status */
} cp_illinois_status;

typedef struct cp_illinois_result {
    double lo, flo, hi, fhi; /* the last bracket, lo <= hi, with f there */
    double x, fx;            /* the last point evaluated (a or b if none was) */
    int iter;                /* evaluations of f made */
    cp_status fn_status;     /* f's status when it failed, else CP_OK */
} cp_illinois_result;

/* Search [a, b] (either order, both finite) for a zero of f, given
 * fa = f(a) and fb = f(b). An end with |f| <= ftol is the answer at once
 * (r->x). Otherwise one end must have f <= 0 and the other f > 0, where a
 * NaN counts as > 0; each secant point is kept xtol / 2 inside the bracket,
 * so the bracket always shrinks, and it is the midpoint while an end's
 * value is not finite. r is filled in every case. */
cp_illinois_status cp_illinois(cp_illinois_fn f, void *ctx, double a, double fa, double b,
                               double fb, const cp_illinois_opts *o, cp_illinois_result *r);

#endif
