/*
 * crashpulse/fit.h — reconstruction: k and cd of the nonlinear model such
 * that its run has a target contact duration dt and restitution e, with the
 * exponents a, b, c, d of the case fixed.
 *
 *     cp_fit fit;
 *     if (cp_fit_solve(solver, &c, 0.186, 0.228, &fit, &err) != CP_OK) ...
 *     c.contact.k = fit.k; c.contact.cd = fit.cd;
 *
 * The solver s is borrowed for the duration of the call; *out is plain data.
 */
#ifndef CRASHPULSE_FIT_H
#define CRASHPULSE_FIT_H

#include "crashpulse/case.h"
#include "crashpulse/model.h"

typedef struct cp_fit {
    double k, cd;   /* found coefficients, SI */
    double dt, e;   /* what the run with them achieves */
    int iterations; /* Newton iterations of the final 2-D solve */
    int simulations; /* runs of the model spent on the whole fit */
} cp_fit;

/* Returns CP_ERR_UNREACHABLE with an explanation when no k, cd > 0 give the
 * target with these exponents. c->contact.k and cd are ignored. */
cp_status cp_fit_solve(cp_solver *s, const cp_case *c, double dt, double e,
                       cp_fit *out, cp_error *err);

/* The 2-D Newton solve of cp_fit_solve alone, started at k0, cd0 > 0 instead
 * of the scaling estimate: for callers that know a good start (linear curve
 * B). Returns CP_ERR_UNREACHABLE when it does not converge from there. */
cp_status cp_fit_solve_from(cp_solver *s, const cp_case *c, double dt, double e,
                            double k0, double cd0, cp_fit *out, cp_error *err);

#endif
