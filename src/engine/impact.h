/*
 * impact.h — the equations of motion of two vehicles in a rear-end impact
 * (paper Eq 4, 5 with the contact law of Eq 6, 7), written as a piecewise
 * smooth ODE whose pieces ("modes") are switched at located events. Private
 * to the engine; shared by the ARKODE driver and the Runge-Kutta-Gill
 * cross-check.
 *
 * State y: x1, v1, x2, v2 (vehicle 1 struck, in front; vehicle 2 striking),
 * plus two quadratures: P = int F dt and W_d = int (damping force) d' dt.
 *
 * A mode says whether the bumpers are in contact and, for each vehicle,
 * whether it rolls freely (no braking), slides against Coulomb drag in a
 * fixed direction, or sticks at rest. No sgn(v) appears in the right-hand
 * side: the direction of drag is part of the mode (MODEL.md "Braking").
 *
 * Root functions (fixed set, unused ones held at a constant 1):
 *   CP_R_DDELTA  d' = 0 during contact (peak compression, crush maxima)
 *   CP_R_FORCE   F / d^min(a,c) = 0: force back to 0 (down) in contact;
 *                after separation (up) the law would push again
 *   CP_R_CRUSH   d = 0: crush back to zero (down), or closing again (up)
 *   CP_R_PEAKF   dF/dt = 0 during contact (force maxima; no mode change).
 *                The ARKODE driver leaves it out of ARKODE's root finder
 *                and locates the maxima itself (cp_impact_peak_fn,
 *                cp_impact_force_rate); the Runge-Kutta-Gill backend
 *                finds them as roots
 *   CP_R_VEH1/2  sliding: speed reaches 0; sticking: |force| exceeds f m g
 *   CP_R_REST    in contact, one vehicle held and the other sliding: its
 *                speed falls below the rest speed (case.h, sim.rest_speed)
 */
#ifndef CP_ENGINE_IMPACT_H
#define CP_ENGINE_IMPACT_H

#include "crashpulse/case.h"
#include "crashpulse/run.h"
#include "engine/contact.h"

enum { CP_Y_X1, CP_Y_V1, CP_Y_X2, CP_Y_V2, CP_Y_P, CP_Y_WD, CP_NSTATE };
enum { CP_R_DDELTA, CP_R_FORCE, CP_R_CRUSH, CP_R_PEAKF, CP_R_VEH1, CP_R_VEH2, CP_R_REST,
       CP_NROOT };

typedef enum cp_veh_mode {
    CP_VEH_FREE = 0, /* no braking (f = 0) */
    CP_VEH_SLIDE,    /* sliding, drag against the direction in sgn */
    CP_VEH_STUCK     /* at rest, held by static friction */
} cp_veh_mode;

typedef struct cp_impact {
    cp_law law;
    double m[2];    /* masses, kg (index 0 = vehicle 1) */
    double inv_m[2]; /* 1 / m, for the right-hand side */
    double drag[2]; /* f_i g, m/s^2 */
    double fmax[2]; /* f_i m_i g, N */
    double rest_speed; /* m/s, 0: off */
    /* the mode */
    int contact;    /* bumpers in contact */
    double tau_p;   /* time of peak compression, s; <= 0 before it. Like
                     * t in Eq 7 it counts from first contact, also for a
                     * second contact (MODEL.md) */
    cp_veh_mode veh[2];
    double sgn[2];  /* direction of sliding, +1 or -1 */
} cp_impact;

/* Constants from case c (validated) and the mode at first contact, given the
 * initial state y0 (which has v exactly 0 for a vehicle that starts stuck). */
void cp_impact_setup(cp_impact *im, const cp_case *c);
void cp_impact_start(cp_impact *im, const double *y0);

/* Right-hand side; returns 0, or -1 when a value is not finite. */
int cp_impact_rhs(const cp_impact *im, double t, const double *y, double *ydot);

/* Root functions and their directions for the current mode. */
void cp_impact_roots(const cp_impact *im, double t, const double *y, double *g);
/* The same without the force-peak function (g[CP_R_PEAKF] = 1), for a
 * driver that locates force maxima itself. */
void cp_impact_event_roots(const cp_impact *im, double t, const double *y, double *g);
void cp_impact_root_dirs(const cp_impact *im, int *dir);

/* The force-peak function g[CP_R_PEAKF] of cp_impact_roots alone: the sign
 * of dF/dt in contact (a monotone map of it into [-1, 1]); 1 out of
 * contact. A change from + to - brackets a force maximum. */
double cp_impact_peak_fn(const cp_impact *im, double t, const double *y);

/* dF/dt itself in contact (0 out of contact), smooth where the force is, for
 * locating a maximum once bracketed; +-inf or NaN where an exponent below 1
 * meets a zero. */
double cp_impact_force_rate(const cp_impact *im, double t, const double *y);

/* The root functions that the current mode can use (bit r for CP_R_*); the
 * others are held at 1 by cp_impact_roots and can never cross zero, so a
 * root finder may skip them. */
unsigned cp_impact_root_mask(const cp_impact *im);

/* Contact force (0 out of contact), accelerations, crush and its rate. */
typedef struct cp_impact_point {
    double force, a1, a2, delta, ddelta;
} cp_impact_point;
void cp_impact_eval(const cp_impact *im, double t, const double *y, cp_impact_point *p);

/* Vehicle i (0 or 1) reached speed 0 while sliding, or its static friction
 * limit while stuck: choose the new mode from the force balance, zeroing its
 * speed in y when it comes to rest. Returns the event kind recorded. */
cp_event_kind cp_impact_vehicle_event(cp_impact *im, int i, double t, double *y);

/* Nonzero if vehicle i's mode no longer fits the state: sliding with its
 * speed at or past 0, or held with the force over its friction limit. */
int cp_impact_vehicle_due(const cp_impact *im, int i, double t, const double *y);

/* The vehicle that slides while the other is held in contact (0 or 1), or
 * -1 when that is not the mode. */
int cp_impact_creeper(const cp_impact *im);

/* Nonzero if vehicle i is held at rest. */
int cp_impact_at_rest(const cp_impact *im, int i);

/* After separation (not in contact), from the state y at t: can the
 * bumpers still meet again before t_end? Out of contact the motion is
 * known in closed form: each car rolls on at its speed (no braking),
 * slides to rest at its constant drag f g, or stays at rest, so the crush
 * d(t) is piecewise quadratic. Returns a negative number when no
 * re-contact can happen before t_end: every local maximum of d after t is
 * at or below 0, and, where the bumpers still overlap (d > 0 after the
 * force returned to 0), the law cannot push again while they part (c <= a,
 * c_d(t) not falling, d' < 0 and not rising). Otherwise the time (<= t_end)
 * at which to ask again: while they overlap the time d would reach 0, else
 * t_end (they close in again; the integrator finds where). */
double cp_impact_recontact_check(const cp_impact *im, double t, const double *y,
                                 double t_end);

#endif
