/* pulse.c — a measured pulse and its metrics (pulse.h, MODEL.md "Measured
 * pulses"). Every definition is stated in pulse.h and the README. */
#include "crashpulse/pulse.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void cp_pulse_opts_default(cp_pulse_opts *o)
{
    memset(o, 0, sizeof *o);
    o->cfc = CP_PULSE_DEFAULT_CFC;
    o->variant = CP_J211_SAE;
    o->ends = CP_ENDS_REFLECT;
}

void cp_pulse_init(cp_pulse *p)
{
    memset(p, 0, sizeof *p);
}

void cp_pulse_free(cp_pulse *p)
{
    free(p->a);
    free(p->raw);
    free(p->v);
    p->a = p->raw = p->v = NULL;
    p->n = 0;
}

void cp_measured_init(cp_measured *m)
{
    memset(m, 0, sizeof *m);
    cp_pulse_init(&m->p1);
    cp_pulse_init(&m->p2);
}

void cp_measured_free(cp_measured *m)
{
    cp_pulse_free(&m->p1);
    cp_pulse_free(&m->p2);
}

double cp_pulse_time(const cp_pulse *p, size_t i)
{
    return p->t_first + (double)i * p->dt;
}

/* Linear interpolation of y (samples of p) at time t from first contact. */
static double pulse_interp(const cp_pulse *p, const double *y, double t, double before)
{
    if (p->n == 0)
        return 0.0;
    double u = (t - p->t_first) / p->dt;
    if (u < 0.0)
        return before;
    if (u >= (double)(p->n - 1))
        return y[p->n - 1];
    size_t i = (size_t)u;
    double f = u - (double)i;
    return y[i] + f * (y[i + 1] - y[i]);
}

double cp_pulse_accel_at(const cp_pulse *p, double t)
{
    return pulse_interp(p, p->a, t, 0.0);
}

double cp_pulse_dv_at(const cp_pulse *p, double t)
{
    return pulse_interp(p, p->v, t, 0.0);
}

/* Samples of tr before the record's time zero. */
static size_t pretrigger_count(const cp_trace *tr)
{
    size_t k = 0;
    while (k < tr->n && cp_trace_time(tr, k) < -1e-9 * tr->dt)
        k++;
    return k;
}

/* Bias, sign and filter: p->raw and p->a, in the record's clock. */
static cp_status pulse_prepare(const cp_trace *tr, const cp_pulse_opts *o, cp_pulse *p,
                               cp_error *err)
{
    if (tr->n < 4)
        return cp_error_set(err, CP_ERR_INPUT, "%s: channel %s: %zu samples, expected at least 4",
                            tr->source, tr->channel, tr->n);
    if (!(tr->dt > 0.0) || !isfinite(tr->dt) || !isfinite(tr->t0))
        return cp_error_set(err, CP_ERR_INPUT, "%s: channel %s: bad sample interval %g s",
                            tr->source, tr->channel, tr->dt);
    if (o->cfc != 0.0 && !cp_j211_class_ok(o->cfc))
        return cp_error_set(err, CP_ERR_INPUT,
                            "filter class CFC %g: expected 60, 180, 600 or 1000 (0 for none)",
                            o->cfc);
    snprintf(p->source, sizeof p->source, "%s", tr->source);
    snprintf(p->channel, sizeof p->channel, "%s", tr->channel);
    snprintf(p->desc, sizeof p->desc, "%s", tr->desc);
    snprintf(p->unit, sizeof p->unit, "%s", tr->unit);
    p->inverted = o->invert;
    p->cfc = o->cfc;
    p->variant = o->variant;
    p->ends = o->ends;
    p->n = tr->n;
    p->dt = tr->dt;
    p->a = malloc(tr->n * sizeof *p->a);
    p->raw = malloc(tr->n * sizeof *p->raw);
    p->v = malloc(tr->n * sizeof *p->v);
    if (!p->a || !p->raw || !p->v)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory for %zu samples", tr->n);
    size_t nb = pretrigger_count(tr);
    double bias = 0.0;
    if (nb >= CP_PULSE_MIN_BIAS) {
        for (size_t i = 0; i < nb; i++)
            bias += tr->a[i];
        bias /= (double)nb;
    } else {
        nb = 0;
    }
    p->bias = bias;
    p->n_bias = nb;
    double sg = o->invert ? -1.0 : 1.0;
    for (size_t i = 0; i < tr->n; i++) {
        if (!isfinite(tr->a[i]))
            return cp_error_set(err, CP_ERR_INPUT, "%s: channel %s: sample %zu is not a number",
                                tr->source, tr->channel, i);
        p->raw[i] = sg * (tr->a[i] - bias);
    }
    if (o->cfc == 0.0) {
        memcpy(p->a, p->raw, tr->n * sizeof *p->a);
        return CP_OK;
    }
    cp_status st = cp_j211_filter(p->raw, p->a, tr->n, tr->dt, o->cfc, o->variant, o->ends, err);
    if (st != CP_OK)
        return cp_error_prefix(err, "%s: channel %s: ", tr->source, tr->channel);
    return CP_OK;
}

/* Index of the sample of largest |a| at or after record time tmin. */
static size_t pulse_peak_index(const cp_pulse *p, double rec_t0, double tmin)
{
    size_t best = 0;
    double m = -1.0;
    for (size_t i = 0; i < p->n; i++) {
        double t = rec_t0 + (double)i * p->dt;
        if (t < tmin - 1e-9 * p->dt)
            continue;
        if (fabs(p->a[i]) > m) {
            m = fabs(p->a[i]);
            best = i;
        }
    }
    return best;
}

/* Fraction f in [0, 1] at which y crosses level between samples y0, y1. */
static double cross(double y0, double y1, double level)
{
    double d = y1 - y0;
    if (d == 0.0)
        return 0.0;
    double f = (level - y0) / d;
    return f < 0.0 ? 0.0 : f > 1.0 ? 1.0 : f;
}

/* Index-time (in samples, fractional) of the pulse start: the last rise
 * through thr (in direction s) before ipk. */
static double start_index(const cp_pulse *p, size_t ipk, double s, double thr)
{
    size_t i = ipk;
    while (i > 0 && s * p->a[i - 1] >= thr)
        i--;
    if (i == 0)
        return 0.0;
    return (double)(i - 1) + cross(s * p->a[i - 1], s * p->a[i], thr);
}

cp_status cp_pulse_first_contact(const cp_trace *tr, const cp_pulse_opts *o, double *t0,
                                 int *source, cp_error *err)
{
    if (o->t0_set) {
        *t0 = o->t0;
        *source = 0;
        return CP_OK;
    }
    if (pretrigger_count(tr) >= CP_PULSE_MIN_BIAS) {
        *t0 = 0.0;
        *source = 1;
        return CP_OK;
    }
    cp_pulse p;
    cp_pulse_init(&p);
    cp_status st = pulse_prepare(tr, o, &p, err);
    if (st == CP_OK) {
        size_t ipk = pulse_peak_index(&p, tr->t0, tr->t0);
        double s = p.a[ipk] >= 0.0 ? 1.0 : -1.0;
        double thr = CP_PULSE_THRESHOLD * fabs(p.a[ipk]);
        double u = start_index(&p, ipk, s, thr);
        /* back from the start to where the rise began: the last sample at
         * or below zero in the pulse's direction */
        size_t i = (size_t)u;
        while (i > 0 && s * p.a[i] > 0.0)
            i--;
        double f = i + 1 < p.n && s * p.a[i] <= 0.0 ? cross(s * p.a[i], s * p.a[i + 1], 0.0) : 0.0;
        *t0 = tr->t0 + ((double)i + f) * tr->dt;
        *source = 2;
    }
    cp_pulse_free(&p);
    return st;
}

cp_status cp_pulse_make(const cp_trace *tr, const cp_pulse_opts *o, cp_pulse *p, cp_error *err)
{
    cp_pulse_free(p);
    cp_pulse_init(p);
    double t0;
    int src;
    cp_status st = cp_pulse_first_contact(tr, o, &t0, &src, err);
    if (st != CP_OK)
        return st;
    double rec_end = cp_trace_time(tr, tr->n - 1);
    if (!isfinite(t0) || t0 < tr->t0 - 1e-9 || t0 >= rec_end)
        return cp_error_set(err, CP_ERR_INPUT,
                            "%s: channel %s: first contact t0 = %g s is outside the record "
                            "(%g to %g s)",
                            tr->source, tr->channel, t0, tr->t0, rec_end);
    if ((st = pulse_prepare(tr, o, p, err)) != CP_OK)
        return st;
    p->t0 = t0;
    p->t0_source = src;
    p->t_first = tr->t0 - t0;
    /* Δv: trapezoidal integral from the record's start, then 0 at t0 */
    p->v[0] = 0.0;
    for (size_t i = 1; i < p->n; i++)
        p->v[i] = p->v[i - 1] + 0.5 * p->dt * (p->a[i - 1] + p->a[i]);
    double v0 = pulse_interp(p, p->v, 0.0, 0.0);
    for (size_t i = 0; i < p->n; i++)
        p->v[i] -= v0;

    size_t ipk = pulse_peak_index(p, p->t_first, 0.0);
    double pk = p->a[ipk];
    if (!(fabs(pk) > 0.0))
        return cp_error_set(err, CP_ERR_INPUT,
                            "%s: channel %s: no pulse: the acceleration is zero after first "
                            "contact",
                            tr->source, tr->channel);
    double s = pk >= 0.0 ? 1.0 : -1.0, thr = CP_PULSE_THRESHOLD * fabs(pk);
    p->peak_accel = pk;
    p->t_peak_accel = cp_pulse_time(p, ipk);
    double us = start_index(p, ipk, s, thr);
    size_t ie = p->n - 1;
    while (ie > ipk && s * p->a[ie] < thr)
        ie--;
    double ue;
    if (ie == p->n - 1) {
        p->truncated = 1;
        ue = (double)ie;
    } else {
        ue = (double)ie + cross(s * p->a[ie], s * p->a[ie + 1], thr);
    }
    p->t_start = p->t_first + us * p->dt;
    p->t_end = p->t_first + ue * p->dt;
    if (p->t_start < 0.0)
        p->t_start = 0.0;
    p->duration = p->t_end - p->t_start;
    p->dv_end = cp_pulse_dv_at(p, p->t_end);
    p->dv_peak = p->dv_end;
    p->t_dv_peak = p->t_end;
    for (size_t i = 0; i < p->n; i++) {
        double t = cp_pulse_time(p, i);
        if (t < 0.0 || t > p->t_end)
            continue;
        if (fabs(p->v[i]) > fabs(p->dv_peak)) {
            p->dv_peak = p->v[i];
            p->t_dv_peak = t;
        }
    }
    p->avg_accel = p->duration > 0.0
                       ? (p->dv_end - cp_pulse_dv_at(p, p->t_start)) / p->duration
                       : 0.0;
    p->ratio = p->avg_accel != 0.0 ? p->peak_accel / p->avg_accel : (double)NAN;
    return CP_OK;
}

cp_status cp_pulse_pair_make(const cp_pulse *p1, const cp_pulse *p2, double m1, double m2,
                             double v10, double v20, cp_pulse_pair *out, cp_error *err)
{
    memset(out, 0, sizeof *out);
    if (!(m1 > 0.0) || !(m2 > 0.0) || !isfinite(m1) || !isfinite(m2))
        return cp_error_set(err, CP_ERR_INPUT,
                            "two-vehicle metrics need both masses (> 0), found %g and %g kg", m1,
                            m2);
    if (!isfinite(v10) || !isfinite(v20) || !(v20 > v10))
        return cp_error_set(err, CP_ERR_INPUT,
                            "two-vehicle metrics need the striking car faster than the struck "
                            "car at impact, found %g and %g m/s",
                            v20, v10);
    if (fabs(p1->dt - p2->dt) > 1e-9 * p1->dt)
        return cp_error_set(err, CP_ERR_INPUT,
                            "channels %s and %s are sampled at different intervals (%g and %g s)",
                            p1->channel, p2->channel, p1->dt, p2->dt);
    out->m1 = m1;
    out->m2 = m2;
    out->v10 = v10;
    out->v20 = v20;
    out->t_closed = (double)NAN;
    /* the common record, on p1's samples */
    double t_hi = fmin(cp_pulse_time(p1, p1->n - 1), cp_pulse_time(p2, p2->n - 1));
    double wprev = v20 - v10, fprev = 0.0, tprev = 0.0;
    int closed = 0;
    out->dt = t_hi;
    for (size_t i = 0; i < p1->n; i++) {
        double t = cp_pulse_time(p1, i);
        if (t <= 0.0)
            continue;
        if (t > t_hi)
            break;
        double w = (v20 + cp_pulse_dv_at(p2, t)) - (v10 + cp_pulse_dv_at(p1, t));
        double f = 0.5 * (m1 * cp_pulse_accel_at(p1, t) - m2 * cp_pulse_accel_at(p2, t));
        if (!closed && w <= 0.0) {
            closed = 1;
            out->t_closed = tprev + cross(wprev, w, 0.0) * (t - tprev);
        } else if (closed && f <= 0.0 && fprev > 0.0) {
            out->dt = tprev + cross(fprev, f, 0.0) * (t - tprev);
            out->ended = 1;
            break;
        }
        wprev = w;
        fprev = f;
        tprev = t;
    }
    out->dv1 = cp_pulse_dv_at(p1, out->dt);
    out->dv2 = cp_pulse_dv_at(p2, out->dt);
    out->V1 = v10 + out->dv1;
    out->V2 = v20 + out->dv2;
    out->e = -(out->V2 - out->V1) / (v20 - v10);
    out->impulse = m1 * out->dv1;
    out->balance = m1 * out->dv1 + m2 * out->dv2;
    out->balance_rel = out->impulse != 0.0 ? out->balance / fabs(out->impulse) : (double)NAN;
    return CP_OK;
}
