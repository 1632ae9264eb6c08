/*
 * crashpulse/pulse.h — a measured acceleration pulse and its metrics
 * (MODEL.md "Measured pulses"): the bias removed, the channel filtered
 * (j211.h), Δv(t) integrated, and peak, start, end, duration and average
 * taken from it; for two vehicles measured in one test, the contact
 * duration, restitution and momentum balance.
 *
 * Definitions (README "Measured pulses"):
 *   bias     the mean of the pre-trigger samples (record time t < 0) when
 *            there are at least CP_PULSE_MIN_BIAS of them, else none is
 *            removed and n_bias is 0;
 *   t0       time of first contact in the record's clock: given, or 0 when
 *            the record has a pre-trigger part (its trigger is contact),
 *            else detected: the last time before the pulse start at which
 *            the filtered acceleration was at or below zero in the pulse's
 *            direction. Every time below is from t0;
 *   Δv(t)    the trapezoidal integral of the filtered acceleration from t0;
 *   peak     the filtered acceleration of largest magnitude (signed) and
 *            its time;
 *   start    found on the detection copy: the output itself when it is
 *            filtered at CP_PULSE_DETECT_CFC or carries nothing that class
 *            would remove (its peak within CP_PULSE_CLEAN of a CFC 60 copy's),
 *            else that copy of the bias-removed samples, whatever class the
 *            output uses, so that noise and ringing in an unfiltered or
 *            lightly filtered output do not move them. Its peak's sign is
 *            the pulse's direction and CP_PULSE_THRESHOLD of its magnitude
 *            the threshold. Start: the latest rise through the threshold
 *            before the peak that follows at least CP_PULSE_HOLD below it
 *            (or the record's start); end: the earliest fall through it
 *            after the peak that is followed by at least CP_PULSE_HOLD
 *            below it (or by the record's end): dips below the threshold
 *            shorter than CP_PULSE_HOLD are part of the pulse, and a later
 *            excursion above it after such a gap is not (n_later counts
 *            them). Both interpolated between samples. A pulse still above
 *            the threshold at the record's end ends there (truncated = 1);
 *   dv_end   Δv at the end; dv_peak: the Δv of largest magnitude over
 *            [0, end] and its time; duration = end - start;
 *            avg_accel = (Δv(end) - Δv(start)) / duration; ratio =
 *            peak / avg_accel.
 *
 * Two vehicles (cp_pulse_pair): with masses m1, m2 and impact speeds v10,
 * v20, V_i(t) = v_i0 + Δv_i(t); the contact force is estimated as
 * F = (m1 a1 - m2 a2) / 2; contact ends at the first time after the
 * vehicles stop closing (V2 - V1 reaches 0) at which F returns to zero.
 * Δt = that end (contact began at t0 = 0); e = -(V2 - V1)/(v20 - v10) at
 * it; the impulse m1 Δv1 and the momentum balance m1 Δv1 + m2 Δv2, which
 * is 0 for good data and no braking.
 *
 * A cp_pulse owns its arrays (cp_pulse_free). Plain data otherwise.
 */
#ifndef CRASHPULSE_PULSE_H
#define CRASHPULSE_PULSE_H

#include <stddef.h>

#include "crashpulse/j211.h"
#include "crashpulse/status.h"
#include "crashpulse/trace.h"

#define CP_PULSE_THRESHOLD 0.05 /* of |peak|: start and end of a pulse */
#define CP_PULSE_HOLD 0.010     /* s below the threshold that ends (or precedes) a pulse */
#define CP_PULSE_MIN_BIAS 10    /* pre-trigger samples needed for a bias */
#define CP_PULSE_DEFAULT_CFC 60.0
#define CP_PULSE_DETECT_CFC 60.0 /* start and end are found at this class */
#define CP_PULSE_CLEAN 0.02     /* an output whose peak is within this of its
                                   CFC 60 copy's is clean: detected on itself */
#define CP_PULSE_MAX_WARN 4
#define CP_PULSE_WARN_LEN 400

typedef struct cp_pulse_opts {
    double cfc;               /* 60, 180, 600, 1000; 0 = unfiltered */
    int cfc_set;              /* cfc was asked for (not the default): a trace
                                 its source says is filtered already is
                                 refused at another class */
    cp_j211_variant variant;
    cp_filter_ends ends;
    int invert;               /* the sensor's x axis points backward */
    int t0_set;               /* t0 given (record time of first contact, s) */
    double t0;
} cp_pulse_opts;

void cp_pulse_opts_default(cp_pulse_opts *o); /* CFC 60, SAE, reflect, t0 unset */

typedef struct cp_pulse {
    /* where it came from */
    char source[CP_TRACE_SOURCE_MAX];
    char channel[64], desc[CP_TRACE_TEXT_MAX], unit[32];
    int inverted;
    double cfc;
    cp_j211_variant variant;
    cp_filter_ends ends;
    /* samples: time of sample i from first contact is t_first + i dt */
    size_t n;
    double dt, t_first;
    double t0;        /* record time taken as first contact, s */
    int t0_source;    /* 0 given, 1 pre-trigger (0), 2 detected */
    double *a;        /* filtered, bias removed, m/s² */
    double *raw;      /* bias removed, unfiltered, m/s² (spectrum) */
    double *det;      /* the detection copy (see start above), m/s² */
    double *v;        /* Δv(t), m/s, 0 at t0 */
    double bias;      /* m/s² removed (in the sensor's own sign) */
    size_t n_bias;    /* pre-trigger samples averaged; 0: no bias removed */
    int prefiltered;  /* the source says the samples are filtered at cfc
                         already: not filtered again */
    int prebiased;    /* the source says the bias was removed already */
    double detect_cfc; /* class of the samples start and end were found on */
    /* metrics, times from first contact */
    double peak_accel, t_peak_accel; /* m/s², signed */
    double peak_ref;                 /* the peak of the samples at CFC 60 (NAN where
                                        the record is sampled too slowly for it) */
    double dv_peak, t_dv_peak;       /* m/s, signed */
    double dv_end;
    double t_start, t_end, duration;
    double avg_accel, ratio;         /* ratio NAN where avg is 0 */
    int truncated;                   /* the pulse reaches the record's end */
    size_t n_later;                  /* excursions above the threshold after the end */
    double t_later, later_peak;      /* the first one's start (s) and the largest
                                        value of them all (m/s², signed) */
    /* Plain sentences on metrics that would mislead unread: an output
     * unfiltered or filtered above CP_PULSE_DETECT_CFC whose peak is not
     * its CFC 60 copy's (peak and peak/average not comparable with a
     * model), later excursions left out of the pulse, no CFC 60 copy. */
    size_t n_warn;
    char warn[CP_PULSE_MAX_WARN][CP_PULSE_WARN_LEN];
} cp_pulse;

void cp_pulse_init(cp_pulse *p);
void cp_pulse_free(cp_pulse *p);

/* The record time of first contact for tr with o (given, 0 with a
 * pre-trigger, or detected), without making the pulse. */
cp_status cp_pulse_first_contact(const cp_trace *tr, const cp_pulse_opts *o, double *t0,
                                 int *source, cp_error *err);

/* Make the pulse of trace tr: bias, inversion, filter, Δv and metrics.
 * CP_ERR_INPUT when the trace has fewer than 4 samples, no pulse (all
 * zero after the bias), or a bad filter class. *out initialised. */
cp_status cp_pulse_make(const cp_trace *tr, const cp_pulse_opts *o, cp_pulse *out,
                        cp_error *err);

/* Filtered acceleration and Δv at time t from first contact, linear
 * between samples; 0 and 0 before the record, the last values after it. */
double cp_pulse_accel_at(const cp_pulse *p, double t);
double cp_pulse_dv_at(const cp_pulse *p, double t);
double cp_pulse_time(const cp_pulse *p, size_t i);

typedef struct cp_pulse_pair {
    int barrier;          /* 0 both measured; 1 (2): the struck (striking) body is
                             a rigid barrier fixed at rest, not measured */
    double m1, m2, v10, v20;
    double t_closed;      /* V2 - V1 first reached 0 (s); NAN if never */
    double dt;            /* end of contact, s from first contact */
    int ended;            /* 0: contact did not end within the records */
    double dv1, dv2, V1, V2, e;
    double impulse;       /* m1 Δv1 (a struck barrier: -m2 Δv2), N s */
    double balance;       /* m1 Δv1 + m2 Δv2, N s; NAN with a barrier (the
                             ground holds it) */
    double balance_rel;   /* balance / |impulse| */
} cp_pulse_pair;

/* Two-vehicle metrics of p1 (struck) and p2 (striking), made with the same
 * t0 and sample interval. CP_ERR_INPUT for bad masses, v20 <= v10, or
 * records of different sampling.
 * One of p1, p2 may be NULL: that body is a rigid barrier fixed at rest
 * (its speed v_i0 must be 0; its acceleration and speed change are 0; its
 * mass does not enter), the contact force is the measured car's own, m a
 * (struck) or -m a (striking), and the rest is as with two cars: contact
 * ends at the first time after the car stops closing on the barrier at
 * which that force returns to zero, e = -(V2 - V1)/(v20 - v10) with the
 * barrier's V = 0. */
cp_status cp_pulse_pair_make(const cp_pulse *p1, const cp_pulse *p2, double m1, double m2,
                             double v10, double v20, cp_pulse_pair *out, cp_error *err);

/* The measured test a case names ([experiment] trace): the struck and
 * striking cars' pulses where given, their pair metrics where both are,
 * and a sentence saying where they come from for a report. */
typedef struct cp_measured {
    int have1, have2, have_pair;
    cp_pulse p1, p2;
    cp_pulse_pair pair;
    char note[1024]; /* "Measured values from ...: struck car channel 93 (...), CFC 60 ..." */
} cp_measured;

void cp_measured_init(cp_measured *m);
void cp_measured_free(cp_measured *m); /* frees the pulses; not m itself */

#endif
