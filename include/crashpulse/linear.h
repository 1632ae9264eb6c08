/*
 * crashpulse/linear.h — the linear spring-damper model (paper Eq 1-3):
 * F = c_L d' + k_L d, compressive only, with the same end-of-contact rule as
 * the nonlinear model.
 *
 * Curve A: k_L, c_L from Eq 2-3 inverted for a target dt and e.
 * Curve B: k_L, c_L such that the simulated pulse ends (F back to 0) at the
 *          target dt with the target e; a two-unknown root find on the
 *          simulation, bounded by CP_LINEAR_B_MAX_SIMS runs.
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

/* Most simulations curve B spends on one target: the contact-only runs of
 * its search and the final recorded run together. A target not matched
 * within them is reported as CP_ERR_UNREACHABLE with the closest law found. */
#define CP_LINEAR_B_MAX_SIMS 40

typedef struct cp_linear {
    double k, c;                    /* N/m, N s/m */
    double dt_target, e_target;
    double dt_nominal, e_nominal;   /* Eq 2-3 of k, c */
    cp_run run;                     /* the simulated linear pulse */
    /* Simulations spent: 1 for curve A; for curve B the search's runs and
     * the final one, never more than CP_LINEAR_B_MAX_SIMS. */
    int n_sims;
    /* Curve B's diagnostic for a log or the JSON output, "" when there is
     * none: the number of simulations, why the search stopped, the closest
     * law and what its run gave, and the last trial law that could not be
     * simulated with the engine's own message (which may name the
     * integrator). err->msg never carries that text; this field does. */
    char detail[512];
} cp_linear;

void cp_linear_init(cp_linear *l);
void cp_linear_free(cp_linear *l);

cp_status cp_linear_curve_a(cp_solver *s, const cp_case *c, double dt, double e,
                            unsigned flags, cp_linear *out, cp_error *err);
/* Curve B. On success out->run is the recorded pulse of the law found (with
 * flags), matching dt (relative) and e to 1e-7; should the motion after the
 * contact fail to simulate, the run ends at the end of contact and detail
 * says why. When no law matches within CP_LINEAR_B_MAX_SIMS simulations it
 * returns CP_ERR_UNREACHABLE with one plain sentence in err->msg (the
 * targets and the closest dt and e found); out->k, out->c and the nominal
 * values are then the closest law's, out->n_sims and out->detail are set,
 * and out->run is left as it was. A peak force or crush far from the
 * case's own (out->run.peak_force, max_crush) marks a law no bumper has:
 * with hard braking of the struck car only a stiff law that locks the cars
 * together may give the target. */
cp_status cp_linear_curve_b(cp_solver *s, const cp_case *c, double dt, double e,
                            unsigned flags, cp_linear *out, cp_error *err);

#endif
