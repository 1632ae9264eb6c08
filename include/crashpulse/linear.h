/*
 * crashpulse/linear.h — the linear spring-damper model (paper Eq 1-3):
 * F = c_L d' + k_L d, compressive only, with the same end-of-contact rule as
 * the nonlinear model.
 *
 * Curve A: k_L, c_L from Eq 2-3 inverted for a target dt and e.
 * Curve B: k_L, c_L such that the simulated pulse ends (F back to 0) at the
 *          target dt with the target e; a two-unknown root find.
 */
#ifndef CRASHPULSE_LINEAR_H
#define CRASHPULSE_LINEAR_H

#include "crashpulse/case.h"
#include "crashpulse/model.h"
#include "crashpulse/run.h"

/* Eq 2, 3: nominal half period and restitution of the free oscillator. */
void cp_linear_nominal(double k, double c, double mbar, double *dt, double *e);

/* Eq 2, 3 inverted: k, c for a nominal dt > 0 and 0 < e < 1. */
cp_status cp_linear_from_nominal(double dt, double e, double mbar,
                                 double *k, double *c, cp_error *err);

/* Case c with its contact law replaced by the linear one (a = b = 1, c = d = 0). */
void cp_linear_case(const cp_case *c, double k, double cl, cp_case *out);

typedef struct cp_linear {
    double k, c;                    /* N/m, N s/m */
    double dt_target, e_target;
    double dt_nominal, e_nominal;   /* Eq 2-3 of k, c */
    cp_run run;                     /* the simulated linear pulse */
} cp_linear;

void cp_linear_init(cp_linear *l);
void cp_linear_free(cp_linear *l);

cp_status cp_linear_curve_a(cp_solver *s, const cp_case *c, double dt, double e,
                            unsigned flags, cp_linear *out, cp_error *err);
cp_status cp_linear_curve_b(cp_solver *s, const cp_case *c, double dt, double e,
                            unsigned flags, cp_linear *out, cp_error *err);

#endif
