/*
 * nonlinear.c — cp_simulate: the nonlinear impact model (paper Eq 4-7,
 * MODEL.md) integrated with SUNDIALS ARKODE ERKStep, every event located by
 * root finding.
 *
 * The ODE is piecewise smooth (engine/impact.h): at each located event the
 * mode changes (peak compression, end of contact, a vehicle stopping,
 * sticking, breaking loose or reversing, a second impact) and the integrator
 * is restarted there with ERKStepReInit, so no step ever straddles a
 * discontinuity of the right-hand side. The same driver can use the paper's
 * fixed-step Runge-Kutta-Gill method (engine/rkg.h) as a cross-check.
 *
 * Force maxima change no mode, so ARKODE's root finder does not look for
 * them (its library is built unoptimised: a root function costs every step,
 * a root return far more). After each step ARKODE calls ark_step_done,
 * which watches the sign of dF/dt at the step ends; where it turns from +
 * to -, a stop time at that step's end brings ARKODE back while its dense
 * output still covers the step, and ark_peak places the maximum on it.
 *
 * Results are taken at the end of the first contact; the run then continues
 * (vehicles sliding to rest) up to the case's end time unless the caller
 * asked for the contact only.
 */
#include "crashpulse/model.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <arkode/arkode_erkstep.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include "crashpulse/grow.h"
#include "engine/fastvec.h"
#include "engine/illinois.h"
#include "engine/impact.h"
#include "engine/rkg.h"

/* A contact that has not ended by the case's end time is followed up to
 * this time, so that dt is always the true contact duration. */
#define CP_T_HARD_LIMIT 100.0
/* Mode changes allowed in one run before it is declared chattering. */
#define CP_MAX_RESTARTS 2000

struct cp_solver {
    SUNContext ctx;
    void *ark;       /* ERKStep memory */
    N_Vector y;      /* state, reused for every run */
    N_Vector atol;   /* per-state absolute tolerances */
    double rtol;     /* relative tolerance of the current run */
    cp_impact im;    /* the model of the current run (ARKODE user data) */
    cp_rkg rkg;      /* Runge-Kutta-Gill work space */
    int use_rkg;
    /* ARKODE is given only the root functions the mode can use (its root
     * finder runs unoptimised loops over every function at every step):
     * map[k] is the CP_R_* index of its k-th function, nmap their count
     * as last registered with ERKStepRootInit (0: none yet). */
    int map[CP_NROOT];
    int nmap;
    /* Force maxima (ark_step_done, ark_peak): where they go (NULL: not
     * wanted), the last step end (time, state, peak function), and a
     * maximum found in the step [pk_ta, pk_tb] but not yet placed; stop_set
     * while a stop time set for it may still be ahead of ARKODE. */
    cp_run *pk_run;
    double pk_t, pk_y[CP_NSTATE], pk_g;
    int pk_pend, stop_set;
    /* Peak speed changes (track_dv): the speeds at first contact, the
     * accelerations at the last step end pk_t, and the speed changes found
     * in the last step, held back until ARKODE has gone past their time (a
     * step's end can lie beyond an event that ARKODE then returns at). */
    double pk_v0[2], pk_a[2];
    struct {
        double t, v1, v2;
        double tb; /* end of the step it was found in */
    } dv_pend[3];
    int n_dv_pend;
    /* the start of the last step: time, speeds, accelerations */
    double dv_ta, dv_va[2], dv_aa[2];
    double pk_ta, pk_ya[CP_NSTATE], pk_tb, pk_yb[CP_NSTATE];
    int rhs_bad;     /* the right-hand side met a non-finite value */
    long max_steps;  /* sim.max_steps of the current run, for messages */
    char lib_msg[256]; /* last message of the SUNDIALS error handler */
};

/* --- peak speed changes ------------------------------------------------- */

/* The peak speed changes of the first contact so far, with the speeds v1,
 * v2 at t (v0: the speeds at first contact). */
static void track_dv(cp_run *r, const double *v0, double t, double v1, double v2)
{
    double d1 = v1 - v0[0], d2 = v2 - v0[1];
    if (fabs(d1) > fabs(r->dv1_peak)) {
        r->dv1_peak = d1;
        r->t_dv1_peak = t;
    }
    if (fabs(d2) > fabs(r->dv2_peak)) {
        r->dv2_peak = d2;
        r->t_dv2_peak = t;
    }
}

/* A speed extremum inside the step [ta, tb]: vehicle i's acceleration
 * changed sign between the step's ends. The speed's cubic Hermite
 * interpolant from the ends' speeds and accelerations (error O(h^4), far
 * below the tolerances) is maximised on the step; the place goes to r. */
static void dv_hold(cp_solver *s, double t, double v1, double v2, double tb)
{
    if (s->n_dv_pend < (int)(sizeof s->dv_pend / sizeof s->dv_pend[0])) {
        s->dv_pend[s->n_dv_pend].t = t;
        s->dv_pend[s->n_dv_pend].v1 = v1;
        s->dv_pend[s->n_dv_pend].v2 = v2;
        s->dv_pend[s->n_dv_pend].tb = tb;
        s->n_dv_pend++;
    }
}

/* The held speed changes of steps that ended at or before t_done go to the
 * run; the others stay held. */
static void dv_release(cp_solver *s, double t_done)
{
    int keep = 0;
    for (int k = 0; k < s->n_dv_pend; k++) {
        if (s->dv_pend[k].tb <= t_done) {
            if (s->pk_run)
                track_dv(s->pk_run, s->pk_v0, s->dv_pend[k].t, s->dv_pend[k].v1,
                         s->dv_pend[k].v2);
        } else {
            s->dv_pend[keep++] = s->dv_pend[k];
        }
    }
    s->n_dv_pend = keep;
}

/* Drop what was held from a step that ended after t_cut. */
static void dv_drop_after(cp_solver *s, double t_cut)
{
    int keep = 0;
    for (int k = 0; k < s->n_dv_pend; k++)
        if (s->dv_pend[k].tb <= t_cut)
            s->dv_pend[keep++] = s->dv_pend[k];
    s->n_dv_pend = keep;
}

static void step_speed_extremum(cp_solver *s, int i, double ta, double va, double aa,
                                double tb, double vb, double ab)
{
    double h = tb - ta;
    if (!(h > 0.0) || !(aa * ab < 0.0))
        return;
    /* v(s) on s in [0, 1]; dv/ds = A s^2 + B s + C changes sign once */
    double m0 = aa * h, m1 = ab * h;
    double A = 6.0 * va + 3.0 * m0 - 6.0 * vb + 3.0 * m1;
    double B = -6.0 * va - 4.0 * m0 + 6.0 * vb - 2.0 * m1;
    double C = m0;
    double lo = 0.0, hi = 1.0;
    for (int it = 0; it < 60; it++) {
        double mid = 0.5 * (lo + hi);
        double g = (A * mid + B) * mid + C;
        if ((g > 0.0) == (C > 0.0))
            lo = mid;
        else
            hi = mid;
    }
    double x = 0.5 * (lo + hi), x2 = x * x, x3 = x2 * x;
    double v = (2.0 * x3 - 3.0 * x2 + 1.0) * va + (x3 - 2.0 * x2 + x) * m0
               + (-2.0 * x3 + 3.0 * x2) * vb + (x3 - x2) * m1;
    double t = ta + x * h;
    if (i == 0)
        dv_hold(s, t, v, s->pk_v0[1], tb);
    else
        dv_hold(s, t, s->pk_v0[0], v, tb);
}

/* --- ARKODE callbacks ---------------------------------------------------- */

static int ark_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *user)
{
    cp_solver *s = user;
    if (cp_impact_rhs(&s->im, t, NV_DATA_S(y), NV_DATA_S(ydot)) != 0) {
        s->rhs_bad = 1;
        return -1;
    }
    return 0;
}

static int ark_roots(sunrealtype t, N_Vector y, sunrealtype *g, void *user)
{
    cp_solver *s = user;
    double all[CP_NROOT];
    cp_impact_event_roots(&s->im, t, NV_DATA_S(y), all);
    for (int k = 0; k < s->nmap; k++)
        g[k] = all[s->map[k]];
    return 0;
}

/* After each step, at its end (t, y): a force maximum in the step? Then
 * ARKODE is to return at t, where ark_peak can still read the step's dense
 * output. */
static int ark_step_done(sunrealtype t, N_Vector y, void *user)
{
    cp_solver *s = user;
    if (!s->pk_run || !s->im.contact)
        return 0;
    const double *yd = NV_DATA_S(y);
    cp_impact_point p;
    cp_impact_eval(&s->im, t, yd, &p);
    /* the last step was followed by this one: its speed changes count */
    dv_release(s, HUGE_VAL);
    s->dv_ta = s->pk_t;
    s->dv_va[0] = s->pk_y[CP_Y_V1];
    s->dv_va[1] = s->pk_y[CP_Y_V2];
    s->dv_aa[0] = s->pk_a[0];
    s->dv_aa[1] = s->pk_a[1];
    dv_hold(s, t, yd[CP_Y_V1], yd[CP_Y_V2], t);
    step_speed_extremum(s, 0, s->pk_t, s->pk_y[CP_Y_V1], s->pk_a[0], t, yd[CP_Y_V1], p.a1);
    step_speed_extremum(s, 1, s->pk_t, s->pk_y[CP_Y_V2], s->pk_a[1], t, yd[CP_Y_V2], p.a2);
    s->pk_a[0] = p.a1;
    s->pk_a[1] = p.a2;
    double g = cp_impact_peak_fn(&s->im, t, yd);
    if (s->pk_g > 0.0 && g <= 0.0) {
        s->pk_pend = 1;
        s->pk_ta = s->pk_t;
        memcpy(s->pk_ya, s->pk_y, sizeof s->pk_ya);
        s->pk_tb = t;
        memcpy(s->pk_yb, yd, sizeof s->pk_yb);
        if (ERKStepSetStopTime(s->ark, t) != ARK_SUCCESS)
            return -1;
        s->stop_set = 1;
    }
    s->pk_t = t;
    s->pk_g = g;
    memcpy(s->pk_y, yd, sizeof s->pk_y);
    return 0;
}

/* Error weights 1 / (rtol |y_i| + atol_i), the formula of ARKODE's own
 * scalar-relative, vector-absolute weights (ERKStepSVtolerances), in one
 * native loop instead of four calls into the unoptimised library at every
 * step. */
static int ark_ewt(N_Vector y, N_Vector ewt, void *user)
{
    const cp_solver *s = user;
    const double *yd = NV_DATA_S(y), *ad = NV_DATA_S(s->atol);
    double *w = NV_DATA_S(ewt);
    for (int i = 0; i < CP_NSTATE; i++) {
        double tol = s->rtol * fabs(yd[i]) + ad[i];
        if (!(tol > 0.0))
            return -1;
        w[i] = 1.0 / tol;
    }
    return 0;
}

static void ark_err(int code, const char *module, const char *function, char *msg,
                    void *user)
{
    cp_solver *s = user;
    (void)code;
    (void)module;
    snprintf(s->lib_msg, sizeof s->lib_msg, "%s: %s", function, msg);
}

cp_status cp_solver_new(cp_solver **out, cp_error *err)
{
    *out = NULL;
    cp_solver *s = calloc(1, sizeof *s);
    if (!s)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory creating the solver");
    if (SUNContext_Create(NULL, &s->ctx) != 0) {
        free(s);
        return cp_error_set(err, CP_ERR_SOLVER, "cannot create the SUNDIALS context");
    }
    s->y = N_VNew_Serial(CP_NSTATE, s->ctx);
    s->atol = N_VNew_Serial(CP_NSTATE, s->ctx);
    if (!s->y || !s->atol) {
        cp_solver_free(s);
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory creating the solver vectors");
    }
    /* Optimized kernels (engine/fastvec.h); the integrator's internal
     * vectors are clones of y and inherit them. */
    cp_fastvec_attach(s->y);
    cp_fastvec_attach(s->atol);
    N_VConst(0.0, s->y);
    N_VConst(1e-12, s->atol);
    s->ark = ERKStepCreate(ark_rhs, 0.0, s->y, s->ctx);
    if (!s->ark) {
        cp_solver_free(s);
        return cp_error_set(err, CP_ERR_SOLVER, "cannot create the ARKODE ERKStep integrator");
    }
    /* Cash-Karp 5(4): of the order 4-8 tables ARKODE ships, the least work
     * per run at the tolerances used here (same steps as Dormand-Prince 5(4)
     * with one stage fewer; the order 6 and 8 tables reject more steps at
     * the mode switches); bench/bench_engine.c measures it. */
    int flag = 0;
    flag |= ERKStepSetUserData(s->ark, s);
    flag |= ERKStepSetErrHandlerFn(s->ark, ark_err, s);
    flag |= ERKStepSetTableNum(s->ark, ARKODE_CASH_KARP_6_4_5);
    flag |= ERKStepWFtolerances(s->ark, ark_ewt);
    flag |= ERKStepSetPostprocessStepFn(s->ark, ark_step_done);
    if (flag != 0) {
        /* the message is formatted before s (which holds it) is freed */
        cp_error_set(err, CP_ERR_SOLVER, "cannot configure the ARKODE integrator (%s)",
                     s->lib_msg);
        cp_solver_free(s);
        return CP_ERR_SOLVER;
    }
    *out = s;
    return CP_OK;
}

void cp_solver_free(cp_solver *s)
{
    if (!s)
        return;
    cp_rkg_free(&s->rkg);
    if (s->ark)
        ERKStepFree(&s->ark);
    if (s->atol)
        N_VDestroy(s->atol);
    if (s->y)
        N_VDestroy(s->y);
    if (s->ctx)
        SUNContext_Free(&s->ctx);
    free(s);
}

/* The peaks of the first contact so far, with the point p at t. */
static void track_peaks(cp_run *r, double t, const cp_impact_point *p)
{
    if (p->force > r->peak_force) {
        r->peak_force = p->force;
        r->t_peak_force = t;
    }
    if (p->delta > r->max_crush)
        r->max_crush = p->delta;
    if (p->a1 > r->peak_accel1) {
        r->peak_accel1 = p->a1;
        r->t_peak_accel1 = t;
    }
    if (p->a2 < r->peak_accel2) {
        r->peak_accel2 = p->a2;
        r->t_peak_accel2 = t;
    }
}

/* --- the integrator behind the driver ------------------------------------ */

static cp_status backend_restart(cp_solver *s, double t0, const double *y0, double h0,
                                 cp_error *err)
{
    if (s->use_rkg)
        return cp_rkg_restart(&s->rkg, &s->im, t0, y0, err);
    double *yd = NV_DATA_S(s->y);
    memcpy(yd, y0, CP_NSTATE * sizeof *yd);
    int all[CP_NROOT], dir[CP_NROOT];
    cp_impact_root_dirs(&s->im, all);
    /* force maxima: ark_step_done, not ARKODE */
    unsigned mask = cp_impact_root_mask(&s->im) & ~(1u << CP_R_PEAKF);
    int n = 0;
    for (int r = 0; r < CP_NROOT; r++)
        if (mask & (1u << r)) {
            s->map[n] = r;
            dir[n++] = all[r];
        }
    int flag = 0;
    if (n != s->nmap) {
        /* reallocates ARKODE's root arrays: only when the count changes,
         * which a run of one kind (a benchmark, a fit) never repeats */
        flag |= ERKStepRootInit(s->ark, n, ark_roots);
        flag |= ERKStepSetNoInactiveRootWarn(s->ark);
        s->nmap = n;
    }
    flag |= ERKStepReInit(s->ark, ark_rhs, t0, s->y);
    flag |= ERKStepSetRootDirection(s->ark, dir);
    flag |= ERKStepSetInitStep(s->ark, h0);
    if (s->stop_set) {
        /* a stop time left from the last mode, never reached: moved out
         * of reach (ARKODE has no call that clears it) */
        flag |= ERKStepSetStopTime(s->ark, 1e300);
        s->stop_set = 0;
    }
    s->pk_t = t0;
    memcpy(s->pk_y, y0, sizeof s->pk_y);
    s->pk_g = cp_impact_peak_fn(&s->im, t0, y0);
    cp_impact_point p0;
    cp_impact_eval(&s->im, t0, y0, &p0);
    s->pk_a[0] = p0.a1;
    s->pk_a[1] = p0.a2;
    s->n_dv_pend = 0; /* beyond the restart: never reached */
    s->dv_ta = t0;
    s->dv_va[0] = y0[CP_Y_V1];
    s->dv_va[1] = y0[CP_Y_V2];
    s->dv_aa[0] = p0.a1;
    s->dv_aa[1] = p0.a2;
    s->pk_pend = 0;
    if (flag != 0)
        return cp_error_set(err, CP_ERR_SOLVER,
                            "cannot restart the ARKODE integrator at t = %.9g s (%s)", t0,
                            s->lib_msg);
    return CP_OK;
}

static long backend_steps(cp_solver *s)
{
    if (s->use_rkg)
        return cp_rkg_steps(&s->rkg);
    long n = 0;
    ERKStepGetNumSteps(s->ark, &n);
    return n;
}

static double backend_last_step(cp_solver *s)
{
    if (s->use_rkg)
        return 0.0;
    sunrealtype h = 0.0;
    ERKStepGetLastStep(s->ark, &h);
    return h;
}

/* A failed ERKStepEvolve at tret as a message. */
static cp_status ark_failure(cp_solver *s, int flag, double tret, cp_error *err)
{
    if (s->rhs_bad)
        return cp_error_set(err, CP_ERR_SOLVER,
                            "the contact force or a state became non-finite near t = %.9g s "
                            "(check the contact law's coefficients and exponents)",
                            tret);
    if (flag == ARK_TOO_MUCH_WORK)
        return cp_error_set(err, CP_ERR_SOLVER,
                            "step limit (sim.max_steps = %ld) reached at t = %.9g s",
                            s->max_steps, tret);
    /* the flag name is a malloc'd string owned by the caller */
    char *name = ERKStepGetReturnFlagName(flag);
    cp_error_set(err, CP_ERR_SOLVER, "ARKODE failed at t = %.9g s: %s (%s)", tret,
                 name ? name : "unknown flag", s->lib_msg);
    free(name);
    return CP_ERR_SOLVER;
}

/* dF/dt on the dense output of ARKODE's last step (cp_illinois_fn). */
typedef struct peak_search {
    cp_solver *s;
    cp_error *err;
} peak_search;

static cp_status peak_rate(void *ctx, double t, double *g)
{
    peak_search *ps = ctx;
    int flag = ERKStepGetDky(ps->s->ark, t, 0, ps->s->y);
    if (flag != ARK_SUCCESS)
        return ark_failure(ps->s, flag, t, ps->err);
    *g = cp_impact_force_rate(&ps->s->im, t, NV_DATA_S(ps->s->y));
    return CP_OK;
}

/* The force at an end of the final bracket goes to track_peaks: y0 (the
 * state at t0) if the end never moved, else the dense output at t. */
static cp_status peak_at(cp_solver *s, double t, double t0, const double *y0, cp_error *err)
{
    const double *y = y0;
    if (t != t0) {
        int flag = ERKStepGetDky(s->ark, t, 0, s->y);
        if (flag != ARK_SUCCESS)
            return ark_failure(s, flag, t, err);
        y = NV_DATA_S(s->y);
    }
    cp_impact_point p;
    cp_impact_eval(&s->im, t, y, &p);
    track_peaks(s->pk_run, t, &p);
    return CP_OK;
}

/* dF/dt fell from > 0 at ta to <= 0 at tb, both in ARKODE's last step:
 * bracket its zero, the force maximum, on the dense output to ARKODE's own
 * tolerance on a root's time by the Illinois method on dF/dt itself (the
 * peak function's map flattens it); a few evaluations. Both final ends go
 * to track_peaks (the force there is the maximum to rounding; the larger
 * one counts), also when the search stopped early. */
static cp_status ark_peak(cp_solver *s, double ta, const double *ya, double tb,
                          const double *yb, cp_error *err)
{
    peak_search ps = {s, err};
    cp_illinois_opts o = {100.0 * DBL_EPSILON * (fabs(tb) + (tb - ta)), 0.0, 200};
    cp_illinois_result r;
    if (cp_illinois(peak_rate, &ps, ta, cp_impact_force_rate(&s->im, ta, ya), tb,
                    cp_impact_force_rate(&s->im, tb, yb), &o, &r) == CP_ILLINOIS_FN_FAILED)
        return r.fn_status;
    cp_status st = peak_at(s, r.lo, ta, ya, err);
    if (st == CP_OK)
        st = peak_at(s, r.hi, tb, yb, err);
    return st;
}

/* Advance towards tout; *hit is set when a root stopped the integration.
 * Force maxima on the way go to r (NULL: not wanted). */
static cp_status backend_advance(cp_solver *s, double tout, long max_steps, cp_run *r,
                                 double *t, double *y, int *roots, int *hit, cp_error *err)
{
    if (s->use_rkg)
        return cp_rkg_advance(&s->rkg, tout, max_steps, t, y, roots, hit, err);
    s->pk_run = r;
    long n0 = backend_steps(s), left = max_steps;
    for (;;) {
        ERKStepSetMaxNumSteps(s->ark, left > 0 ? left : 1);
        sunrealtype tret = *t;
        int flag = ERKStepEvolve(s->ark, tout, s->y, &tret, ARK_NORMAL);
        *t = tret;
        if (flag == ARK_ROOT_RETURN && s->pk_run && s->im.contact) {
            /* the step ended beyond the event: what it held is redone on
             * the part up to the event, [dv_ta, tret] */
            dv_drop_after(s, tret);
            if (s->dv_ta < tret) {
                cp_impact_point pe;
                const double *ye = NV_DATA_S(s->y);
                cp_impact_eval(&s->im, tret, ye, &pe);
                step_speed_extremum(s, 0, s->dv_ta, s->dv_va[0], s->dv_aa[0], tret,
                                    ye[CP_Y_V1], pe.a1);
                step_speed_extremum(s, 1, s->dv_ta, s->dv_va[1], s->dv_aa[1], tret,
                                    ye[CP_Y_V2], pe.a2);
            }
        }
        if (flag >= 0)
            dv_release(s, tret);
        memcpy(y, NV_DATA_S(s->y), CP_NSTATE * sizeof *y);
        *hit = 0;
        cp_status st;
        if (flag == ARK_TSTOP_RETURN) {
            /* at the end of a step with a force maximum (ark_step_done) */
            s->stop_set = 0;
            if (s->pk_pend) {
                s->pk_pend = 0;
                if ((st = ark_peak(s, s->pk_ta, s->pk_ya, s->pk_tb, s->pk_yb, err)) != CP_OK)
                    return st;
            }
            if (tret >= tout)
                return CP_OK;
            left = max_steps - (backend_steps(s) - n0);
            if (left <= 0)
                return ark_failure(s, ARK_TOO_MUCH_WORK, tret, err);
            continue;
        }
        if (flag == ARK_ROOT_RETURN) {
            *hit = 1;
            int found[CP_NROOT];
            ERKStepGetRootInfo(s->ark, found);
            for (int i = 0; i < CP_NROOT; i++)
                roots[i] = 0;
            for (int k = 0; k < s->nmap; k++)
                roots[s->map[k]] = found[k];
            if (s->pk_pend && s->pk_run) {
                /* an event inside the step with the maximum: the maximum
                 * is placed now if it comes first, else the step's rest
                 * from the event on is searched later (if the mode goes
                 * on: a restart drops it, as the step is cut there) */
                if (cp_impact_peak_fn(&s->im, tret, y) <= 0.0) {
                    s->pk_pend = 0;
                    if ((st = ark_peak(s, s->pk_ta, s->pk_ya, tret, y, err)) != CP_OK)
                        return st;
                } else {
                    s->pk_ta = tret;
                    memcpy(s->pk_ya, y, sizeof s->pk_ya);
                }
            }
            return CP_OK;
        }
        if (flag >= 0)
            return CP_OK;
        return ark_failure(s, flag, tret, err);
    }
}

/* --- histories ----------------------------------------------------------- */

/* The channels share h->cap: each grows from it, and h->cap moves only once
 * all have, so a failure leaves every array valid and at least h->cap long. */
static int hist_reserve(cp_history *h, size_t need)
{
    if (need <= h->cap)
        return 0;
    double **arr[] = {&h->t, &h->x1, &h->v1, &h->a1, &h->x2,
                      &h->v2, &h->a2, &h->delta, &h->ddelta, &h->force};
    size_t cap = h->cap;
    for (size_t i = 0; i < sizeof arr / sizeof arr[0]; i++) {
        cap = h->cap;
        double *p = cp_grow(*arr[i], &cap, need, sizeof *p);
        if (!p)
            return -1;
        *arr[i] = p;
    }
    h->cap = cap;
    return 0;
}

static cp_status hist_push(cp_history *h, double t, const double *y, const cp_impact_point *p,
                           cp_error *err)
{
    if (hist_reserve(h, h->n + 1) != 0)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory recording the time history");
    size_t i = h->n++;
    h->t[i] = t;
    h->x1[i] = y[CP_Y_X1];
    h->v1[i] = y[CP_Y_V1];
    h->a1[i] = p->a1;
    h->x2[i] = y[CP_Y_X2];
    h->v2[i] = y[CP_Y_V2];
    h->a2[i] = p->a2;
    h->delta[i] = p->delta;
    h->ddelta[i] = p->ddelta;
    h->force[i] = p->force;
    return CP_OK;
}

/* --- bookkeeping of one run ---------------------------------------------- */

typedef struct run_state {
    const cp_case *c;
    cp_impact *im;
    cp_run *out;
    /* friction accounting per mode segment, over the first contact */
    double seg_t, seg_x[2], seg_p;
    double pf[2], pf_static[2], wf;
    int ended;     /* first contact over: results are final */
    int at_rest;   /* both vehicles held at rest: nothing moves any more */
} run_state;

/* A sliding car whose time to stop, |v / a|, exceeds this fraction of the
 * time since first contact is creeping (see handle_roots). */
#define CP_CREEP_FRACTION 0.05

static void add_event(cp_run *r, cp_event_kind kind, int vehicle, double t)
{
    if (r->n_events < CP_MAX_EVENTS) {
        cp_event *e = &r->events[r->n_events++];
        e->kind = kind;
        e->vehicle = vehicle;
        e->t = t;
    }
}

static void open_segment(run_state *rs, double t, const double *y)
{
    rs->seg_t = t;
    rs->seg_x[0] = y[CP_Y_X1];
    rs->seg_x[1] = y[CP_Y_X2];
    rs->seg_p = y[CP_Y_P];
}

/* Friction impulse and work of the mode that ends at t (before the mode
 * changes): sliding drag is f m g, a stuck vehicle is held by exactly the
 * contact force. */
static void close_segment(run_state *rs, double t, const double *y)
{
    if (rs->ended)
        return;
    const cp_impact *im = rs->im;
    double x[2] = {y[CP_Y_X1], y[CP_Y_X2]};
    for (int i = 0; i < 2; i++) {
        if (im->veh[i] == CP_VEH_SLIDE) {
            /* drag f m g against the sliding direction sgn: backward
             * (positive) for a car sliding forward */
            rs->pf[i] += im->sgn[i] * im->fmax[i] * (t - rs->seg_t);
            rs->wf += im->fmax[i] * fabs(x[i] - rs->seg_x[i]);
        } else if (im->veh[i] == CP_VEH_STUCK && im->contact) {
            /* held: the tire force cancels the contact force, which pushes
             * the struck car forward (held backward, +) and the striking
             * car backward (held forward, -) */
            double held = i == 0 ? y[CP_Y_P] - rs->seg_p : rs->seg_p - y[CP_Y_P];
            rs->pf[i] += held;
            rs->pf_static[i] += held;
        }
    }
}

static void finalize(run_state *rs, double t, const double *y, cp_end_reason why)
{
    const cp_case *c = rs->c;
    cp_run *r = rs->out;
    double v1 = c->struck.speed, v2 = c->striking.speed;
    double m1 = c->struck.mass, m2 = c->striking.mass;
    r->dt = t;
    r->end_reason = why;
    r->V1 = y[CP_Y_V1];
    r->V2 = y[CP_Y_V2];
    r->dv1 = r->V1 - v1;
    r->dv2 = r->V2 - v2;
    /* both held at rest: exactly 0, not -0 */
    r->e = why == CP_END_REST ? 0.0 : -(r->V2 - r->V1) / (v2 - v1);
    r->impulse = y[CP_Y_P];
    r->pf1 = rs->pf[0];
    r->pf2 = rs->pf[1];
    r->pf_static1 = rs->pf_static[0];
    r->pf_static2 = rs->pf_static[1];
    r->t_p = rs->im->tau_p;
    r->avg_accel1 = r->dv1 / t;
    r->avg_accel2 = r->dv2 / t;
    /* a zero average (a car braked to rest) has no ratio: NAN, which the
     * outputs print as "—" / null */
    r->ratio1 = r->avg_accel1 != 0.0 ? r->peak_accel1 / r->avg_accel1 : (double)NAN;
    r->ratio2 = r->avg_accel2 != 0.0 ? r->peak_accel2 / r->avg_accel2 : (double)NAN;
    track_dv(r, (const double[2]){v1, v2}, t, r->V1, r->V2);
    r->avg_accel1_pulse = r->t_dv1_peak > 0.0 ? r->dv1_peak / r->t_dv1_peak : 0.0;
    r->ratio1_pulse = r->avg_accel1_pulse != 0.0 ? r->peak_accel1 / r->avg_accel1_pulse
                                                 : (double)NAN;
    double ke0 = 0.5 * (m1 * v1 * v1 + m2 * v2 * v2);
    double ke1 = 0.5 * (m1 * r->V1 * r->V1 + m2 * r->V2 * r->V2);
    r->ke_lost = ke0 - ke1;
    r->friction_work = rs->wf;
    r->contact_dissipated = y[CP_Y_WD];
    r->elastic_stored = cp_law_elastic_energy(&rs->im->law, y[CP_Y_X2] - y[CP_Y_X1]);
    rs->ended = 1;
}

/* Once the contact has ended its results stand: a failure while the motion
 * is followed on (for the histories, to sim.end) ends the run there and is
 * said in the run (t_cut, cut_why), rather than failing it. */
static int cut_after_contact(run_state *rs, double t, cp_error *err)
{
    if (!rs->ended)
        return 0;
    cp_run *r = rs->out;
    r->t_cut = t;
    /* in words for the report: never the integrator library's own text */
    if (strncmp(err->msg, "step limit", 10) == 0)
        snprintf(r->cut_why, sizeof r->cut_why,
                 "the integrator would have needed more than sim.max_steps = %ld steps",
                 rs->c->sim.max_steps);
    else if (strncmp(err->msg, "more than", 9) == 0)
        snprintf(r->cut_why, sizeof r->cut_why,
                 "the motion switched between sliding, rest and contact more than %d times",
                 CP_MAX_RESTARTS);
    else
        snprintf(r->cut_why, sizeof r->cut_why, "the integrator failed");
    cp_error_clear(err);
    return 1;
}

static void reset_run(cp_run *r)
{
    cp_history h = r->hist;
    memset(r, 0, sizeof *r);
    r->hist = h;
    r->hist.n = 0;
    r->peak_force = -HUGE_VAL;
    r->peak_accel1 = -HUGE_VAL;
    r->peak_accel2 = HUGE_VAL;
}

/* Handle the roots found at t. *restart is set when the mode changed. */
static cp_status handle_roots(run_state *rs, double t, double *y, const int *roots,
                              int *restart)
{
    cp_impact *im = rs->im;
    cp_run *r = rs->out;
    double d = y[CP_Y_X2] - y[CP_Y_X1];
    int first_peak = roots[CP_R_DDELTA] && im->contact && im->tau_p <= 0.0;
    int contact_end = im->contact && (roots[CP_R_FORCE] || roots[CP_R_CRUSH]);
    /* After separation the law pushes again only where d > 0. */
    int second = !im->contact && (roots[CP_R_CRUSH] || (roots[CP_R_FORCE] && d > 0.0));
    int veh[2] = {roots[CP_R_VEH1] != 0, roots[CP_R_VEH2] != 0};
    int creep = roots[CP_R_REST] ? cp_impact_creeper(im) : -1;
    if (creep >= 0) {
        /* Only a creep is cut off: a vehicle braking to a stop at a finite
         * deceleration reaches 0 a fraction of a millisecond later and takes
         * its own exact stop event. A creep's speed decays like a power of
         * t, so its time to stop at the present deceleration, |v / a|, is a
         * sizeable part of the time elapsed. */
        cp_impact_point p;
        cp_impact_eval(im, t, y, &p);
        double v = creep == 0 ? y[CP_Y_V1] : y[CP_Y_V2];
        double a = creep == 0 ? p.a1 : p.a2;
        if (!(fabs(v) > CP_CREEP_FRACTION * t * fabs(a)))
            creep = -1;
    }
    *restart = first_peak || contact_end || second || veh[0] || veh[1] || creep >= 0
               || cp_impact_vehicle_due(im, 0, t, y) || cp_impact_vehicle_due(im, 1, t, y);
    if (!*restart)
        return CP_OK;
    close_segment(rs, t, y);

    if (first_peak) {
        im->tau_p = t;
        add_event(r, CP_EV_PEAK_COMPRESSION, 0, t);
    }
    cp_end_reason why = 0;
    if (contact_end) {
        why = roots[CP_R_FORCE] ? CP_END_FORCE : CP_END_CRUSH;
        add_event(r, why == CP_END_FORCE ? CP_EV_SEPARATION : CP_EV_CRUSH_ZERO, 0, t);
        im->contact = 0;
    }
    if (second) {
        add_event(r, CP_EV_SECOND_IMPACT, 0, t);
        if (!r->second_impact) {
            r->second_impact = 1;
            r->t_second_impact = t;
        }
        /* the same law resumes; c_d(t) keeps its clock (MODEL.md, Eq 7) */
        im->contact = 1;
    }
    for (int i = 0; i < 2; i++)
        if (veh[i])
            add_event(r, cp_impact_vehicle_event(im, i, t, y), i + 1, t);
    /* Events that coincide (a vehicle stopping exactly at peak compression
     * when the other one is held, say) can be reported a rounding error
     * apart; a vehicle already at or past zero speed, or a held one already
     * over its friction limit, takes its event now rather than never. */
    for (int i = 0; i < 2; i++)
        if (!veh[i] && cp_impact_vehicle_due(im, i, t, y))
            add_event(r, cp_impact_vehicle_event(im, i, t, y), i + 1, t);

    if (creep >= 0 && !contact_end && cp_impact_creeper(im) == creep) {
        /* sim.rest_speed: the creeping vehicle is taken to be at rest, and
         * with the other one held the collision ends here (after the checks
         * above: held with the bumpers still compressed, the spring alone
         * would exceed f m g again, which is the creep being cut off). The
         * tire friction that takes it from its speed v to rest is counted
         * as such, m v of impulse and m v^2 / 2 of work, so that momentum
         * and energy still balance exactly. */
        int vi = creep == 0 ? CP_Y_V1 : CP_Y_V2;
        double mc = creep == 0 ? rs->c->struck.mass : rs->c->striking.mass;
        rs->pf[creep] += mc * y[vi];
        rs->wf += 0.5 * mc * y[vi] * y[vi];
        y[vi] = 0.0;
        im->veh[creep] = CP_VEH_STUCK;
        add_event(r, CP_EV_CREEP_STOP, creep + 1, t);
    }
    int both = cp_impact_at_rest(im, 0) && cp_impact_at_rest(im, 1);
    if (why && !rs->ended)
        finalize(rs, t, y, why);
    if (both && im->contact) {
        /* MODEL.md: both at rest while in contact ends the collision, e = 0 */
        add_event(r, CP_EV_REST_IN_CONTACT, 0, t);
        if (!rs->ended)
            finalize(rs, t, y, CP_END_REST);
        rs->at_rest = 1;
    } else if (both) {
        add_event(r, CP_EV_ALL_AT_REST, 0, t);
        rs->at_rest = 1;
    }
    open_segment(rs, t, y);
    return CP_OK;
}

/* Time scale of the pulse: mbar v / T ~ k (v T)^a. */
static double pulse_time_scale(const cp_case *c)
{
    double mbar = cp_case_mbar(c);
    double v = c->striking.speed - c->struck.speed;
    double a = c->contact.a;
    return pow(mbar * pow(v, 1.0 - a) / c->contact.k, 1.0 / (a + 1.0));
}

static void atol_scales(const cp_case *c, double atol, double *out)
{
    double mbar = cp_case_mbar(c);
    double v = c->striking.speed - c->struck.speed;
    double x = v * pulse_time_scale(c);
    out[CP_Y_X1] = out[CP_Y_X2] = atol * x;
    out[CP_Y_V1] = out[CP_Y_V2] = atol * v;
    out[CP_Y_P] = atol * mbar * v;
    out[CP_Y_WD] = atol * mbar * v * v;
}

/* The solver's state for a run of case c (validated): the model, the
 * backend, the tolerances, the step limit. */
static void solver_begin(cp_solver *s, const cp_case *c, long max_steps)
{
    cp_impact_setup(&s->im, c);
    s->rhs_bad = 0;
    s->max_steps = max_steps;
    s->lib_msg[0] = '\0';
    s->use_rkg = c->sim.integrator == CP_INTEGRATOR_RKG;
    if (!s->use_rkg) {
        /* read by ark_ewt */
        atol_scales(c, c->sim.atol, NV_DATA_S(s->atol));
        s->rtol = c->sim.rtol;
    } else {
        cp_rkg_setup(&s->rkg, c->sim.rkg_step);
    }
}

/* A run that failed while the bumpers were in contact: where it stopped,
 * before the backend's reason. */
static void say_still_in_contact(const cp_case *c, double t, const double *y, cp_error *err)
{
    /* name the creep only where it is the likely cause: a braked car held
     * or nearly at rest while the other still pushes */
    int creeping = (c->struck.brake > 0.0 || c->striking.brake > 0.0) &&
                   fmin(fabs(y[CP_Y_V1]), fabs(y[CP_Y_V2])) < 1e-2;
    cp_error_prefix(err,
                    "the collision did not end (still in contact at t = %.6g s, struck car at "
                    "%.3g m/s, striking car at %.3g m/s, crush %.4g m%s): ",
                    t, y[CP_Y_V1], y[CP_Y_V2], y[CP_Y_X2] - y[CP_Y_X1],
                    creeping ? "; a braked car pushed close to its friction limit creeps ever "
                               "slower as the damping grows as (t/t_p)^d: raise sim.rest_speed"
                             : "");
}

/* Both vehicles held at rest at t: nothing moves any more, so the history
 * holds the last state at every sample up to the end time. */
static cp_status hold_to_end(cp_history *h, const cp_impact *im, double t, const double *y,
                             long k_next, double sample, double t_end, cp_error *err)
{
    cp_impact_point pt;
    cp_impact_eval(im, t, y, &pt);
    pt.ddelta = 0.0;
    for (;; k_next++) {
        double ts = (double)k_next * sample;
        if (ts > t_end * (1.0 + 1e-12))
            break;
        if (ts < t)
            continue;
        cp_status st = hist_push(h, ts > t_end ? t_end : ts, y, &pt, err);
        if (st != CP_OK)
            return st;
    }
    return CP_OK;
}

static cp_status check_finite(const cp_run *out, cp_error *err)
{
    if (!isfinite(out->dt) || !isfinite(out->e) || !isfinite(out->impulse) ||
        !isfinite(out->peak_force) || !isfinite(out->ke_lost))
        return cp_error_set(err, CP_ERR_SOLVER,
                            "the run produced a non-finite result (dt = %g, e = %g)", out->dt,
                            out->e);
    return CP_OK;
}

cp_status cp_simulate(cp_solver *s, const cp_case *c, unsigned flags, cp_run *out,
                      cp_error *err)
{
    cp_status st = cp_case_validate(c, err);
    if (st != CP_OK)
        return st;
    reset_run(out);
    const int second_only = (flags & CP_SIM_SECOND_IMPACT) != 0;
    const int want_hist = !second_only && (flags & CP_SIM_HISTORY) != 0;
    const int contact_only = !second_only && (flags & CP_SIM_CONTACT_ONLY) != 0;
    const double t_end = c->sim.t_end, sample = c->sim.sample;
    const long max_steps = cp_sim_step_limit(c);

    cp_impact *im = &s->im;
    solver_begin(s, c, max_steps);

    double y[CP_NSTATE] = {0.0, c->struck.speed, 0.0, c->striking.speed, 0.0, 0.0};
    cp_impact_start(im, y);
    run_state rs = {.c = c, .im = im, .out = out};
    open_segment(&rs, 0.0, y);
    double t = 0.0;
    cp_impact_point pt;
    cp_impact_eval(im, t, y, &pt);
    track_peaks(out, t, &pt);
    s->pk_v0[0] = c->struck.speed;
    s->pk_v0[1] = c->striking.speed;
    s->n_dv_pend = 0;
    cp_history *h = &out->hist;
    long k_next = 1;
    if (want_hist && (st = hist_push(h, t, y, &pt, err)) != CP_OK)
        return st;
    /* An explicit first step, so that the run does not depend on the first
     * output time (ARKODE's estimate does) and skips the estimator. */
    double h_first = 0.05 * pulse_time_scale(c) * pow(c->sim.rtol, 0.2);
    if ((st = backend_restart(s, t, y, h_first, err)) != CP_OK)
        return st;

    long steps_done = 0;
    int restarts = 0;
    int roots[CP_NROOT];
    int stopped_at_event = 0; /* the loop ended at an event, its steps counted */
    for (;;) {
        double t_goal, t_ask = HUGE_VAL;
        if (!rs.ended)
            t_goal = t_end > CP_T_HARD_LIMIT ? t_end : CP_T_HARD_LIMIT;
        else if (contact_only || rs.at_rest)
            break;
        else
            t_goal = t_end;
        if (t >= t_goal)
            break;
        if (second_only && rs.ended && !im->contact) {
            /* separated: go on only while the bumpers can still meet */
            t_ask = cp_impact_recontact_check(im, t, y, t_end);
            if (t_ask < 0.0)
                break;
            if (!(t_ask > t))
                t_ask = t_end;
        }
        double tout = t_goal < t_ask ? t_goal : t_ask;
        int to_sample = 0;
        if (want_hist) {
            double ts = (double)k_next * sample;
            if (ts <= t_end * (1.0 + 1e-12)) {
                if (ts > t_end)
                    ts = t_end;
                if (ts <= t + 1e-12 * sample) {
                    /* a sample that coincides with the last event */
                    cp_impact_eval(im, t, y, &pt);
                    if ((st = hist_push(h, ts, y, &pt, err)) != CP_OK)
                        return st;
                    k_next++;
                    continue;
                }
                if (ts <= tout) {
                    tout = ts;
                    to_sample = 1;
                }
            }
        }
        int hit = 0;
        long budget = max_steps - steps_done - backend_steps(s);
        if (budget <= 0) {
            st = cp_error_set(err, CP_ERR_SOLVER,
                              "step limit (sim.max_steps = %ld) reached at t = %.9g s",
                              max_steps, t);
            if (cut_after_contact(&rs, t, err))
                break;
            return st;
        }
        if ((st = backend_advance(s, tout, budget, rs.ended ? NULL : out, &t, y, roots, &hit,
                                  err))
            != CP_OK) {
            if (cut_after_contact(&rs, t, err))
                break;
            if (!rs.ended && im->contact)
                say_still_in_contact(c, t, y, err);
            return st;
        }
        if (!rs.ended)
            track_dv(out, s->pk_v0, t, y[CP_Y_V1], y[CP_Y_V2]);
        if (!hit) {
            if (to_sample) {
                cp_impact_eval(im, t, y, &pt);
                if ((st = hist_push(h, t, y, &pt, err)) != CP_OK)
                    return st;
                k_next++;
            } else if (!rs.ended) {
                return cp_error_set(err, CP_ERR_SOLVER,
                                    "the contact had not ended %.6g s after first contact",
                                    t);
            }
            continue;
        }
        /* an event: record the state just before it */
        cp_impact_eval(im, t, y, &pt);
        if (!rs.ended)
            track_peaks(out, t, &pt);
        if (roots[CP_R_DDELTA] && im->contact && !rs.ended && pt.delta > out->max_crush)
            out->max_crush = pt.delta;
        int restart = 0;
        double ypre[CP_NSTATE];
        memcpy(ypre, y, sizeof ypre);
        if ((st = handle_roots(&rs, t, y, roots, &restart)) != CP_OK)
            return st;
        if (!restart)
            continue;
        if (++restarts > CP_MAX_RESTARTS) {
            st = cp_error_set(err, CP_ERR_SOLVER,
                              "more than %d events by t = %.9g s: the motion chatters "
                              "between modes",
                              CP_MAX_RESTARTS, t);
            if (cut_after_contact(&rs, t, err))
                break;
            return st;
        }
        if (want_hist && t <= t_end) {
            if ((st = hist_push(h, t, ypre, &pt, err)) != CP_OK)
                return st;
            cp_impact_eval(im, t, y, &pt);
            if ((st = hist_push(h, t, y, &pt, err)) != CP_OK)
                return st;
        }
        if (!rs.ended || im->contact) {
            cp_impact_eval(im, t, y, &pt);
            if (!rs.ended)
                track_peaks(out, t, &pt);
        }
        double h0 = backend_last_step(s);
        steps_done += backend_steps(s);
        if (rs.at_rest || (contact_only && rs.ended) || (second_only && out->second_impact)) {
            stopped_at_event = 1;
            break;
        }
        if ((st = backend_restart(s, t, y, h0, err)) != CP_OK) {
            if (cut_after_contact(&rs, t, err))
                break;
            return st;
        }
    }
    /* the steps since the last restart (counted already where the loop
     * ended at an event) */
    steps_done += stopped_at_event ? 0 : backend_steps(s);
    out->steps = steps_done;
    if (!rs.ended)
        return cp_error_set(err, CP_ERR_SOLVER, "the contact did not end");

    if (want_hist && rs.at_rest &&
        (st = hold_to_end(h, im, t, y, k_next, sample, t_end, err)) != CP_OK)
        return st;
    return check_finite(out, err);
}
