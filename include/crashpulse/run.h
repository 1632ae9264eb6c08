/*
 * crashpulse/run.h — the result of one simulated collision (any contact law):
 * the values at the end of contact, the events, and the time histories.
 *
 * A cp_run owns its history arrays. Initialise with cp_run_init() before the
 * first use, pass it to cp_simulate() as often as you like (it reuses the
 * arrays), and release it with cp_run_free().
 */
#ifndef CRASHPULSE_RUN_H
#define CRASHPULSE_RUN_H

#include <stddef.h>

typedef enum cp_event_kind {
    CP_EV_PEAK_COMPRESSION = 1, /* d' = 0 during contact: t_p */
    CP_EV_SEPARATION,           /* contact force returned to 0 */
    CP_EV_CRUSH_ZERO,           /* crush returned to 0 */
    CP_EV_STOP,                 /* vehicle's speed reached 0 and it sticks */
    CP_EV_REVERSE,              /* vehicle's speed passed 0, it slides on */
    CP_EV_BREAKAWAY,            /* vehicle at rest starts to slide */
    CP_EV_REST_IN_CONTACT,      /* both at rest while in contact: e = 0 */
    CP_EV_SECOND_IMPACT,        /* crush positive again after separation */
    CP_EV_ALL_AT_REST,          /* both at rest after separation */
    CP_EV_CREEP_STOP            /* slid slower than sim.rest_speed while the
                                 * other was held: taken to be at rest */
} cp_event_kind;

typedef struct cp_event {
    cp_event_kind kind;
    int vehicle; /* 1 or 2 where the event belongs to a vehicle, else 0 */
    double t;    /* s from first contact */
} cp_event;

/* Static English description of an event kind ("broke loose", ...). */
const char *cp_event_str(cp_event_kind kind);

#define CP_MAX_EVENTS 32

/* Sampled time histories, SI. Arrays of length n, owned by the cp_run. The
 * samples are at multiples of the sampling interval plus every event instant. */
typedef struct cp_history {
    size_t n, cap;
    double *t;
    double *x1, *v1, *a1; /* struck car */
    double *x2, *v2, *a2; /* striking car */
    double *delta, *ddelta, *force; /* crush x2-x1, its rate, contact force */
} cp_history;

typedef enum cp_end_reason {
    CP_END_FORCE = 1, /* contact force returned to 0 */
    CP_END_CRUSH,     /* crush returned to 0 */
    CP_END_REST       /* both vehicles at rest in contact */
} cp_end_reason;

typedef struct cp_run {
    /* At the end of contact, t = dt (MODEL.md "Results of one run"). */
    double dt;          /* contact duration, s */
    double e;           /* -(V2 - V1)/(v2 - v1) */
    double V1, V2;      /* speeds at dt, m/s */
    double dv1, dv2;    /* V - v, m/s */
    double impulse;     /* P = int F dt over [0, dt], N s */
    /* Net impulse of the tire force on each vehicle over [0, dt], N s,
     * positive backward (against the forward direction the contact pushes
     * the struck car and the striking car travels), so that m1 dv1 =
     * impulse - pf1 and m2 dv2 = -impulse - pf2 hold to rounding
     * (MODEL.md). While a vehicle slides this adds f m g per second; while
     * static friction holds it at rest in contact it adds the holding
     * force, which for the striking car points forward and subtracts. */
    double pf1, pf2;
    /* The held parts of pf1, pf2 alone (static friction over the intervals
     * a vehicle was held at rest in contact), N s, signed as pf1, pf2. */
    double pf_static1, pf_static2;
    cp_end_reason end_reason;

    double t_p;            /* time of peak compression, s (0 if none) */
    double max_crush;      /* m */
    double peak_force;     /* N */
    double t_peak_force;   /* s */
    double peak_accel1;    /* struck car, largest forward accel, m/s^2 */
    double t_peak_accel1;
    double peak_accel2;    /* striking car, most negative accel, m/s^2 */
    double t_peak_accel2;
    double avg_accel1, avg_accel2; /* dv/dt, m/s^2 */
    double ratio1, ratio2;         /* peak / average; NAN where the average
                                    * is 0 (no ratio exists) */
    /* Peak speed changes over [0, dt] (MODEL.md): the v_i(t) - v_i(0) of
     * largest magnitude, signed like dv1, dv2, and its time. For a struck
     * car braked to rest in contact dv1 is 0 but dv1_peak is the speed it
     * reached. Equal to dv1, dv2 (at t = dt) when the speed changes
     * monotonically, as without braking. */
    double dv1_peak, t_dv1_peak;
    double dv2_peak, t_dv2_peak;
    /* The struck car's own pulse, first contact to its peak speed change:
     * average acceleration dv1_peak / t_dv1_peak (m/s^2) and peak / that
     * average (NAN where t_dv1_peak is 0). */
    double avg_accel1_pulse, ratio1_pulse;

    /* Energy over [0, dt], J. ke_lost = contact_dissipated + friction_work
     * + elastic_stored (up to the integration error). */
    double ke_lost, friction_work, contact_dissipated, elastic_stored;

    int second_impact;        /* nonzero if contact resumed after separation */
    double t_second_impact;
    /* 0, or the time after the end of contact past which the motion could
     * not be followed (the integrator's step limit, say, in a renewed
     * contact of two cars coming to rest): the results above stand, the
     * histories end there, and cut_why gives the integrator's reason. */
    double t_cut;
    char cut_why[256];

    size_t n_events;
    cp_event events[CP_MAX_EVENTS];

    long steps;        /* integrator steps taken over the whole run */
    cp_history hist;   /* empty unless histories were requested */
} cp_run;

void cp_run_init(cp_run *r);
void cp_run_free(cp_run *r); /* frees the history; r may be reused after init */

#endif
