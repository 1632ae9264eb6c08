/*
 * crashpulse/trace.h — one measured channel of a crash test: evenly spaced
 * samples of a vehicle's acceleration along its x axis, in m/s², with where
 * they came from. Plain data; the readers are in the io layer (traceio.h),
 * filtering in j211.h, the pulse metrics in pulse.h.
 *
 *     cp_trace t;
 *     cp_trace_init(&t);
 *     if (cp_trace_alloc(&t, 3500, &err) != CP_OK) ...
 *     t.t0 = -0.05; t.dt = 1e-4;             // sample i at t0 + i dt
 *     ... t.a[i] = ...;                      // m/s²
 *     cp_trace_free(&t);
 *
 * A cp_trace owns its sample array.
 */
#ifndef CRASHPULSE_TRACE_H
#define CRASHPULSE_TRACE_H

#include <stddef.h>

#include "crashpulse/status.h"

#define CP_TRACE_TEXT_MAX 160
#define CP_TRACE_SOURCE_MAX 1024

typedef struct cp_trace {
    char source[CP_TRACE_SOURCE_MAX]; /* file the samples were read from */
    char channel[64];                 /* the channel as the source names it ("93") */
    char desc[CP_TRACE_TEXT_MAX];     /* sensor and place ("LEFT REAR SEAT CROSSMEMBER X") */
    char unit[32];                    /* the unit as the source writes it ("G'S") */
    size_t n;                         /* samples */
    double t0;                        /* s, time of sample 0 in the record's own clock */
    double dt;                        /* s, sample interval (> 0) */
    double *a;                        /* n accelerations, m/s² */
    /* What the source says was done to the samples before they were
     * written (crashpulse's own CSV says so in its comment lines; other
     * sources leave these 0): the class they were filtered with (0: raw),
     * its variant (1: ISO 6487, else SAE J211), whether the bias was
     * removed, and the line that says so. */
    double filtered_cfc;
    int filtered_iso;
    int bias_removed;
    int described_line;
} cp_trace;

void cp_trace_init(cp_trace *t);
/* (Re)allocate t->a for n >= 1 samples; other fields untouched. */
cp_status cp_trace_alloc(cp_trace *t, size_t n, cp_error *err);
/* Free the samples; t may be reused after cp_trace_init. */
void cp_trace_free(cp_trace *t);

/* Time of sample i, s. */
double cp_trace_time(const cp_trace *t, size_t i);

#endif
