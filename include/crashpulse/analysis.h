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
    int have_lin_b;       /* 0 when curve B could not be found (see lin_b_msg) */
    char lin_b_msg[256];
    cp_momentum momentum;
} cp_analysis;

void cp_analysis_init(cp_analysis *a);
void cp_analysis_free(cp_analysis *a);

/* Run all models of case c. flags: CP_SIM_HISTORY to keep time histories. */
cp_status cp_analyze(cp_solver *s, const cp_case *c, unsigned flags,
                     cp_analysis *out, cp_error *err);

#endif
