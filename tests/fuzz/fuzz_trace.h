/*
 * fuzz_trace.h — what the trace reader harnesses (fuzz_ev5.c, fuzz_mme.c)
 * check on every test they open (traceio.h): the channel list is sane,
 * and each channel either reads into finite samples on an even, increasing
 * time axis with the count the list gives, or fails with a message; a
 * channel read makes a pulse (pulse.h) with finite metrics or fails with a
 * message. Header only, as fuzz_input.h.
 */
#ifndef CP_FUZZ_TRACE_H
#define CP_FUZZ_TRACE_H

#include <math.h>

#include "crashpulse/pulse.h"
#include "crashpulse/traceio.h"
#include "fuzz/fuzz_input.h"

/* Channels read from one test, at most (each read twice, as an
 * acceleration and as any quantity). */
#define FUZZ_TRACE_READS 8

static inline void fuzz_trace_check_read(const cp_trace_info *info, cp_status st,
                                         const cp_trace *t, const cp_error *err, int accel)
{
    if (st != CP_OK) {
        FUZZ_CHECK(err->msg[0] != '\0', "channel %s: an error without a message", info->id);
        return;
    }
    FUZZ_CHECK(t->n >= 1 && t->a != NULL, "channel %s: %zu samples", info->id, t->n);
    FUZZ_CHECK(isfinite(t->t0) && isfinite(t->dt) && t->dt > 0.0,
               "channel %s: t0 %g, dt %g", info->id, t->t0, t->dt);
    FUZZ_CHECK(info->n == 0 || t->n == info->n, "channel %s: %zu samples, the list says %zu",
               info->id, t->n, info->n);
    for (size_t i = 0; i < t->n; i++)
        FUZZ_CHECK(isfinite(t->a[i]), "channel %s: sample %zu is %g", info->id, i, t->a[i]);
    FUZZ_CHECK(memchr(t->channel, '\0', sizeof t->channel) && memchr(t->unit, '\0', sizeof t->unit),
               "channel %s: unterminated text", info->id);
    if (!accel)
        return;
    cp_pulse_opts o;
    cp_pulse_opts_default(&o);
    cp_pulse p;
    cp_pulse_init(&p);
    cp_error perr;
    cp_error_clear(&perr);
    if (cp_pulse_make(t, &o, &p, &perr) == CP_OK) {
        FUZZ_CHECK(p.n >= 1 && isfinite(p.dt) && p.dt > 0.0, "pulse of %s: %zu samples, dt %g",
                   info->id, p.n, p.dt);
        for (size_t i = 0; i < p.n; i++)
            FUZZ_CHECK(isfinite(p.a[i]) && isfinite(p.v[i]), "pulse of %s: sample %zu: a %g, v %g",
                       info->id, i, p.a[i], p.v[i]);
        FUZZ_CHECK(isfinite(p.peak_accel) && isfinite(p.dv_peak) && isfinite(p.dv_end) &&
                       isfinite(p.t_start) && isfinite(p.t_end) && isfinite(p.duration),
                   "pulse of %s: peak %g, dv peak %g, dv end %g, start %g, end %g, duration %g",
                   info->id, p.peak_accel, p.dv_peak, p.dv_end, p.t_start, p.t_end, p.duration);
        FUZZ_CHECK(p.duration >= 0.0 && p.t_end >= p.t_start, "pulse of %s: %g to %g",
                   info->id, p.t_start, p.t_end);
    } else {
        FUZZ_CHECK(perr.msg[0] != '\0', "pulse of %s: an error without a message", info->id);
    }
    cp_pulse_free(&p);
}

/* Open path and check the test it holds; want: the format expected of a
 * test that opens (-1: any). */
static inline void fuzz_trace_check(const char *path, int want)
{
    cp_trace_source *src = NULL;
    cp_error err;
    cp_error_clear(&err);
    cp_status st = cp_trace_open(path, &src, &err);
    if (st != CP_OK) {
        FUZZ_CHECK(err.msg[0] != '\0', "open: an error without a message");
        FUZZ_CHECK(src == NULL, "open failed but gave a source");
        return;
    }
    FUZZ_CHECK(src != NULL, "open succeeded without a source");
    FUZZ_CHECK(want < 0 || (int)cp_trace_source_format(src) == want, "format %s, expected %s",
               cp_trace_format_name(cp_trace_source_format(src)),
               cp_trace_format_name((cp_trace_format)want));
    size_t n = cp_trace_count(src);
    for (size_t i = 0; i < n; i++) {
        const cp_trace_info *info = cp_trace_info_at(src, i);
        FUZZ_CHECK(info != NULL, "channel %zu of %zu missing", i, n);
        FUZZ_CHECK(memchr(info->id, '\0', sizeof info->id) && memchr(info->unit, '\0', sizeof info->unit) &&
                       memchr(info->desc, '\0', sizeof info->desc),
                   "channel %zu: unterminated text", i);
        FUZZ_CHECK(isfinite(info->t0) && isfinite(info->dt) && info->dt >= 0.0,
                   "channel %s: t0 %g, dt %g", info->id, info->t0, info->dt);
    }
    for (size_t i = 0; i < n && i < FUZZ_TRACE_READS; i++) {
        const cp_trace_info *info = cp_trace_info_at(src, i);
        for (int accel = 1; accel >= 0; accel--) {
            cp_trace t;
            cp_trace_init(&t);
            cp_error_clear(&err);
            st = accel ? cp_trace_read(src, info->id, &t, &err)
                       : cp_trace_read_any(src, info->id, &t, &err);
            fuzz_trace_check_read(info, st, &t, &err, accel);
            cp_trace_free(&t);
        }
    }
    cp_trace_close(src);
}

#endif
