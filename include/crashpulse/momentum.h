/*
 * crashpulse/momentum.h — rigid-body impulse and momentum over a common
 * duration dt with restitution e and friction impulses (MODEL.md):
 *   m1 (V1 - v1) = P - Pf1,  m2 (V2 - v2) = -P - Pf2,  V2 - V1 = -e (v2 - v1)
 * Each friction impulse opposes the way its vehicle slides; it can stop a
 * vehicle but never reverse it.
 */
#ifndef CRASHPULSE_MOMENTUM_H
#define CRASHPULSE_MOMENTUM_H

#include "crashpulse/case.h"

/* When the contact impulse had to be limited (see momentum.c). */
typedef enum cp_momentum_limit {
    CP_MOMENTUM_LIMIT_NONE = 0,
    CP_MOMENTUM_LIMIT_NO_PASS, /* raised: the striking car would have ended
                                  faster than the struck car; e_effective = 0 */
    CP_MOMENTUM_LIMIT_NO_GAIN, /* lowered: the cars would have separated faster
                                  than they closed; e_effective = 1 */
    CP_MOMENTUM_LIMIT_DRAG_PARTS /* P = 0: the tire drag alone parts the cars
                                    faster than they closed within dt;
                                    e_effective is not defined (NaN) */
} cp_momentum_limit;

typedef struct cp_momentum {
    double dt, e;
    double V1, V2, dv1, dv2;
    double impulse;  /* P, N s (>= 0) */
    /* Net friction impulses, N s, positive backward (as the nonlinear run's):
     * m1 dv1 = P - pf1 and m2 dv2 = -P - pf2 hold to rounding. */
    double pf1, pf2;
    int stopped1, stopped2; /* nonzero: friction brought the vehicle to rest */
    /* nonzero: the vehicle's friction acts along its initial motion, against
     * the way the contact pushes it (a struck car backing into the striking
     * car, a light striking car thrown back) */
    int turned1, turned2;
    cp_momentum_limit limit;
    /* -(V2-V1)/(v2-v1) of the result, in [0, 1]; NaN (not defined) with
     * limit = CP_MOMENTUM_LIMIT_DRAG_PARTS */
    double e_effective;
} cp_momentum;

/* A plain sentence saying how the no-reversal rule or a limit shaped the
 * result (stopped or turned vehicles, a limited contact impulse), written
 * into buf; returns 0 (and buf "") when the three equations held as they
 * stand. */
int cp_momentum_explain(const cp_momentum *m, char *buf, size_t n);

cp_status cp_momentum_solve(const cp_case *c, double dt, double e,
                            cp_momentum *out, cp_error *err);

#endif
