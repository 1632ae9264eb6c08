/*
 * crashpulse/momentum.h — rigid-body impulse and momentum over a common
 * duration dt with restitution e and friction impulses (MODEL.md):
 *   m1 (V1 - v1) = P - Pf1,  m2 (V2 - v2) = -P - Pf2,  V2 - V1 = -e (v2 - v1)
 * A friction impulse can stop a vehicle but never reverse it.
 */
#ifndef CRASHPULSE_MOMENTUM_H
#define CRASHPULSE_MOMENTUM_H

#include "crashpulse/case.h"

typedef struct cp_momentum {
    double dt, e;
    double V1, V2, dv1, dv2;
    double impulse;  /* P, N s */
    double pf1, pf2; /* friction impulses actually spent, N s (>= 0) */
    int stopped1, stopped2; /* nonzero: friction brought the vehicle to rest */
    double e_effective;     /* -(V2-V1)/(v2-v1) after the no-reversal rule */
} cp_momentum;

cp_status cp_momentum_solve(const cp_case *c, double dt, double e,
                            cp_momentum *out, cp_error *err);

#endif
