/*
 * crashpulse/model.h — the nonlinear impact model (paper Eq 4-7, MODEL.md)
 * integrated with SUNDIALS ARKODE, every event located by root finding.
 *
 * A cp_solver holds the integrator and its work space. Create one per thread
 * and reuse it for any number of runs; it keeps no state between runs that
 * changes a result.
 *
 *     cp_solver *s; cp_run r; cp_error err;
 *     cp_solver_new(&s, &err);
 *     cp_run_init(&r);
 *     cp_simulate(s, &c, CP_SIM_HISTORY, &r, &err);
 *     ... r.dt, r.e, r.hist.force[i] ...
 *     cp_run_free(&r); cp_solver_free(s);
 */
#ifndef CRASHPULSE_MODEL_H
#define CRASHPULSE_MODEL_H

#include "crashpulse/case.h"
#include "crashpulse/run.h"
#include "crashpulse/status.h"

typedef struct cp_solver cp_solver;

enum {
    CP_SIM_HISTORY = 1u << 0, /* record sampled time histories */
    CP_SIM_CONTACT_ONLY = 1u << 1, /* stop at the end of contact (fits, bench) */
    /* No histories; after the end of contact follow the motion only as far
     * as needed to tell whether the bumpers meet again (run.h,
     * second_impact): until they do, until they no longer can (both at
     * rest, or the closed-form motion of the separated cars keeps them
     * apart up to sim.end), or until sim.end. The results are those of a
     * full run; the events stop there. Overrides CP_SIM_HISTORY and
     * CP_SIM_CONTACT_ONLY (Monte Carlo samples). */
    CP_SIM_SECOND_IMPACT = 1u << 2
};

/* Create a solver; *out is owned by the caller, free with cp_solver_free. */
cp_status cp_solver_new(cp_solver **out, cp_error *err);
void cp_solver_free(cp_solver *s); /* NULL is allowed */

/* Simulate case c (validated here) with its contact law and braking, using
 * c->sim. Fills *out (initialised by cp_run_init). flags: CP_SIM_*. */
cp_status cp_simulate(cp_solver *s, const cp_case *c, unsigned flags,
                      cp_run *out, cp_error *err);

#endif
