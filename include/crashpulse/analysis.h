/*
 * crashpulse/analysis.h — every model of the paper for one case: the
 * nonlinear run, linear curves A and B, impulse and momentum. This is what
 * the command line, the plots and the reports consume.
 */
#ifndef CRASHPULSE_ANALYSIS_H
#define CRASHPULSE_ANALYSIS_H

#include "crashpulse/case.h"
#include "crashpulse/linear.h"
#include "crashpulse/model.h"
#include "crashpulse/momentum.h"

typedef struct cp_analysis {
    cp_case input;        /* copy of the case analysed */
    cp_run nonlinear;
    cp_linear lin_a, lin_b;
    /* Where the linear curves' target dt, e came from: "case" ([linear]),
     * "experiment" (measured, when it is a physical 0 < e < 1), or
     * "nonlinear" (the nonlinear run's). Static string. */
    const char *lin_target_source;
    /* have_lin_a/b: 0 when a curve could not be computed; lin_a/b_msg then
     * holds the reason, a sentence without the curve's name (callers say
     * "linear curve B not computed: <reason>"). */
    int have_lin_a;
    char lin_a_msg[512];
    int have_lin_b;
    char lin_b_msg[512];
    cp_momentum momentum;
} cp_analysis;

void cp_analysis_init(cp_analysis *a);
void cp_analysis_free(cp_analysis *a); /* frees the runs; init before reuse */

/* Run all models of case c. flags: CP_SIM_HISTORY to keep time histories.
 * Targets of curves A and B: the case's linear.dt / linear.e when set, else
 * the experiment's dt / e, else the nonlinear run's. Impulse and momentum:
 * momentum.dt / momentum.e when set, else the nonlinear run's (Table 1).
 * A linear curve that cannot be made for its target (curve B not found, or a
 * target restitution outside (0, 1), as with a braked test's measured e)
 * clears have_lin_a / have_lin_b with the reason; the analysis still
 * succeeds. *out must be initialised (cp_analysis_init); it owns the runs,
 * also after a failure: release with cp_analysis_free. */
cp_status cp_analyze(cp_solver *s, const cp_case *c, unsigned flags,
                     cp_analysis *out, cp_error *err);

#endif
