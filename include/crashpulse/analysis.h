/*
 * crashpulse/analysis.h — every model of the paper for one case: the
 * nonlinear run, linear curves A and B, impulse and momentum. This is what
 * the command line, the plots and the reports consume.
 */
#ifndef CRASHPULSE_ANALYSIS_H
#define CRASHPULSE_ANALYSIS_H

#include <stddef.h>

#include "crashpulse/case.h"
#include "crashpulse/linear.h"
#include "crashpulse/model.h"
#include "crashpulse/momentum.h"
#include "crashpulse/pulse.h"

#define CP_MAX_WARNINGS 16
#define CP_WARNING_MAX 480

/* Plausibility rules of the warnings (README "Warnings"). */
#define CP_IMPLAUSIBLE_FACTOR 5.0  /* linear law vs nonlinear: peak force, crush */
#define CP_CALIBRATED_SPEED 4.6    /* m/s: closing speeds of the paper's tests */
#define CP_MASS_MIN 300.0          /* kg: plausible road vehicles */
#define CP_MASS_MAX 40000.0
/* The range of targets over which the fit is tested (tests/test_engine_fit.c). */
#define CP_FIT_DT_MIN 0.08
#define CP_FIT_DT_MAX 0.35
#define CP_FIT_E_MIN 0.05
#define CP_FIT_E_MAX 0.7

/* cp_analysis.extended: whose contact outlasted sim.end */
#define CP_EXTENDED_NONLINEAR 1
#define CP_EXTENDED_LIN_A 2
#define CP_EXTENDED_LIN_B 4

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
    /* The solver's own diagnostic of a curve that was not found (may name
     * library functions): for JSON and --verbose, never for reports. */
    char lin_b_detail[512];
    cp_momentum momentum;

    /* A linear curve whose law is implausible next to the nonlinear pulse
     * (CP_IMPLAUSIBLE_FACTOR): kept, marked, and kept out of force scales. */
    int lin_a_implausible, lin_b_implausible;
    /* Whose contact outlasted sim.end (CP_EXTENDED_* bits): the runs (and
     * their histories, when asked for) were continued to the end of
     * contact. */
    int extended;
    /* Sentences a reader must see beside the results (README "Warnings"),
     * in a fixed order; the case's input warnings come first. */
    size_t n_warnings;
    char warnings[CP_MAX_WARNINGS][CP_WARNING_MAX];

    /* The measured test the case names ([experiment] trace), or NULL:
     * owned by the analysis (cp_analysis_free frees it); attached with
     * cp_analysis_attach_measured. measured_filled: which experiment values
     * came from it (cp_measured_fill_experiment bits: 1 dv1, 2 dv2, 4 dt,
     * 8 e). */
    cp_measured *measured;
    unsigned measured_filled;
    /* The contact law fitted to the measured pulse when the case asks
     * ([experiment] fit), or NULL; owned, freed by cp_analysis_free. When
     * the fit failed, trace_fit_msg says why (and trace_fit is NULL). */
    struct cp_tracefit *trace_fit;
    char trace_fit_msg[512];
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

/* What one cp_analyze will cost, estimated from the case before it runs.
 * A command sums these over its scenarios and refuses work beyond the
 * budgets below (README "Errors"). */
typedef struct cp_analysis_cost {
    double samples;   /* time-history samples kept (0 without CP_SIM_HISTORY) */
    double bytes;     /* memory those samples take, with the figures built on them */
    double rkg_steps; /* Runge-Kutta-Gill steps of the nonlinear run to sim.end */
} cp_analysis_cost;

/* Memory per history sample: three runs (nonlinear, linear A, B) of ten
 * doubles each, the arrays' doubling and a figure's copy (a 2e5-sample
 * plot measured 370 bytes a sample). */
#define CP_ANALYSIS_BYTES_PER_SAMPLE 400.0
/* Budgets of one command, summed over its scenarios: about 400 MiB of
 * histories, and about 15 s of Runge-Kutta-Gill steps. */
#define CP_BUDGET_SAMPLES 1e6
#define CP_BUDGET_RKG_STEPS 5e7

void cp_analysis_estimate(const cp_case *c, unsigned flags, cp_analysis_cost *out);
/* The same from a case's [sim] settings alone (all the estimate reads),
 * as a case file's plan gives them before the case is built (caseio.h). */
void cp_analysis_estimate_sim(const cp_sim_opts *o, unsigned flags, cp_analysis_cost *out);
/* Give a the measured test m (malloc'd; a owns it from here, also on
 * failure) and add the warnings its data call for: a pulse that reaches
 * the end of its record, a contact that does not end within it, and a
 * momentum balance off by more than CP_MEASURED_BALANCE_WARN of the
 * impulse. */
#define CP_MEASURED_BALANCE_WARN 0.10
void cp_analysis_attach_measured(cp_analysis *a, cp_measured *m, unsigned filled);

/* A sentence for a fit target outside the tested range, into buf; returns
 * 0 (buf empty) when the target is inside it. */
int cp_fit_target_warning(double dt, double e, char *buf, size_t n);

#endif
