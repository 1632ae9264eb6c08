/*
 * crashpulse/fit.h — reconstruction: k and cd of the nonlinear model such
 * that its run has a target contact duration dt and restitution e, with the
 * exponents a, b, c, d of the case fixed.
 */
#ifndef CRASHPULSE_FIT_H
#define CRASHPULSE_FIT_H

#include "crashpulse/case.h"
#include "crashpulse/model.h"

typedef struct cp_fit {
    double k, cd;   /* found coefficients, SI */
    double dt, e;   /* what the run with them achieves */
    int iterations;
} cp_fit;

/* Returns CP_ERR_UNREACHABLE with an explanation when no k, cd > 0 give the
 * target with these exponents. c->contact.k and cd are ignored. */
cp_status cp_fit_solve(cp_solver *s, const cp_case *c, double dt, double e,
                       cp_fit *out, cp_error *err);

#endif
