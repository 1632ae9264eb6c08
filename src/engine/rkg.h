/*
 * rkg.h — the fixed-step Runge-Kutta-Gill integrator the paper used ("a form
 * of Runge-Kutta-Gill numerical integration"), as a cross-check of the
 * adaptive ARKODE results (private to the engine).
 *
 * Steps of constant size h on a grid that starts at every mode change. An
 * event inside a step is located by bisection, each trial point computed by
 * a Gill step of the reduced size from the start of the grid step, so the
 * event time and state carry the method's 4th-order accuracy. Output times
 * between grid points are computed the same way and leave the grid alone.
 */
#ifndef CP_ENGINE_RKG_H
#define CP_ENGINE_RKG_H

#include "crashpulse/status.h"
#include "engine/impact.h"

typedef struct cp_rkg {
    double h;
    const cp_impact *im;
    int dir[CP_NROOT];
    /* grid point, the next grid point (once computed) and the cursor
     * inside the step (advanced past roots that changed no mode) */
    double t, y[CP_NSTATE];
    double tn, yn[CP_NSTATE], gn[CP_NROOT];
    int have_next;
    double tc, yc[CP_NSTATE], gc[CP_NROOT];
    long steps;
} cp_rkg;

/* Set the step size h (s); the work space is inside the struct. */
void cp_rkg_setup(cp_rkg *r, double h);
void cp_rkg_free(cp_rkg *r); /* nothing to free; kept for symmetry */

/* Start a new grid at (t0, y0) with the current mode of im. */
cp_status cp_rkg_restart(cp_rkg *r, const cp_impact *im, double t0, const double *y0,
                         cp_error *err);

/* Advance to tout or to the first root before it (*hit = 1, roots[] set). */
cp_status cp_rkg_advance(cp_rkg *r, double tout, long max_steps, double *t, double *y,
                         int *roots, int *hit, cp_error *err);

/* Grid steps since the last restart. */
long cp_rkg_steps(const cp_rkg *r);

#endif
