/* pulse.c — a measured pulse and its metrics (pulse.h, MODEL.md "Measured
 * pulses"). Every definition is stated in pulse.h and the README. */
#include "crashpulse/pulse.h"
#include "crashpulse/textlist.h"

#include <math.h>
#include <stdarg.h>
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
    free(p->det);
    p->a = p->raw = p->v = p->det = NULL;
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

/* Add a warning to p (past CP_PULSE_MAX_WARN the last says that more were raised). */
static void pulse_warn(cp_pulse *p, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

static void pulse_warn(cp_pulse *p, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    cp_textlist_vadd(&p->warn[0][0], CP_PULSE_WARN_LEN, CP_PULSE_MAX_WARN, &p->n_warn, fmt, ap);
    va_end(ap);
}

/* The value of largest magnitude of y[0..n-1], signed. */
static double peak_of(const double *y, size_t n)
{
    double m = 0.0;
    for (size_t i = 0; i < n; i++)
        if (fabs(y[i]) > fabs(m))
            m = y[i];
    return m;
}

/* Bias, sign and filter: p->raw, p->a and the detection copy p->det, in
 * the record's clock. */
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
    /* samples the source says are filtered already are not filtered again:
     * another class asked for is refused, since filtering them again would
     * give neither that class nor theirs */
    double cfc = o->cfc;
    cp_j211_variant variant = o->variant;
    int pre = tr->filtered_cfc > 0.0;
    if (pre && o->cfc_set && o->cfc != 0.0 && o->cfc != tr->filtered_cfc)
        return cp_error_set(err, CP_ERR_INPUT,
                            "%s:%d: channel %s: the file says its samples are filtered already "
                            "(%s CFC %g); filtering them again at CFC %g would give neither "
                            "class: leave the class out (or give %g or 0) to take them as they "
                            "are",
                            tr->source, tr->described_line, tr->channel,
                            tr->filtered_iso ? "ISO 6487" : "SAE J211", tr->filtered_cfc,
                            o->cfc, tr->filtered_cfc);
    if (pre) {
        cfc = tr->filtered_cfc;
        variant = tr->filtered_iso ? CP_J211_ISO6487 : CP_J211_SAE;
    }
    snprintf(p->source, sizeof p->source, "%s", tr->source);
    snprintf(p->channel, sizeof p->channel, "%s", tr->channel);
    snprintf(p->desc, sizeof p->desc, "%s", tr->desc);
    snprintf(p->unit, sizeof p->unit, "%s", tr->unit);
    p->inverted = o->invert;
    p->cfc = cfc;
    p->variant = variant;
    p->ends = o->ends;
    p->prefiltered = pre;
    p->prebiased = tr->bias_removed != 0;
    p->n = tr->n;
    p->dt = tr->dt;
    p->a = malloc(tr->n * sizeof *p->a);
    p->raw = malloc(tr->n * sizeof *p->raw);
    p->v = malloc(tr->n * sizeof *p->v);
    p->det = malloc(tr->n * sizeof *p->det);
    if (!p->a || !p->raw || !p->v || !p->det)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory for %zu samples", tr->n);
    size_t nb = pretrigger_count(tr);
    double bias = 0.0;
    if (nb >= CP_PULSE_MIN_BIAS && !p->prebiased) {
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
    cp_status st = CP_OK;
    if (pre || cfc == 0.0)
        memcpy(p->a, p->raw, tr->n * sizeof *p->a);
    else
        st = cp_j211_filter(p->raw, p->a, tr->n, tr->dt, cfc, variant, o->ends, err);
    if (st != CP_OK)
        return cp_error_prefix(err, "%s: channel %s: ", tr->source, tr->channel);
    /* the detection copy: the output where it is filtered at the detection
     * class, or carries nothing that class would remove (its peak within
     * CP_PULSE_CLEAN of the copy's); else the copy */
    p->detect_cfc = cfc;
    p->peak_ref = (double)NAN;
    if (cfc == CP_PULSE_DETECT_CFC) {
        memcpy(p->det, p->a, tr->n * sizeof *p->det);
        p->peak_ref = peak_of(p->a, tr->n);
        return CP_OK;
    }
    cp_error derr;
    if (cp_j211_filter(p->raw, p->det, tr->n, tr->dt, CP_PULSE_DETECT_CFC, CP_J211_SAE, o->ends,
                       &derr) != CP_OK) {
        memcpy(p->det, p->a, tr->n * sizeof *p->det);
        return CP_OK; /* sampled too slowly for the class: the output itself */
    }
    p->peak_ref = peak_of(p->det, tr->n);
    double pa = peak_of(p->a, tr->n);
    if (fabs(pa - p->peak_ref) <= CP_PULSE_CLEAN * fabs(p->peak_ref))
        memcpy(p->det, p->a, tr->n * sizeof *p->det);
    else
        p->detect_cfc = CP_PULSE_DETECT_CFC;
    return CP_OK;
}

/* Index of the sample of largest |y| at or after record time tmin. */
static size_t pulse_peak_index(const cp_pulse *p, const double *y, double rec_t0, double tmin)
{
    size_t best = 0;
    double m = -1.0;
    for (size_t i = 0; i < p->n; i++) {
        double t = rec_t0 + (double)i * p->dt;
        if (t < tmin - 1e-9 * p->dt)
            continue;
        if (fabs(y[i]) > m) {
            m = fabs(y[i]);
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

/* Samples of CP_PULSE_HOLD at interval dt (at least 1). */
static size_t hold_samples(double dt)
{
    double h = ceil(CP_PULSE_HOLD / dt - 1e-9);
    return h < 1.0 ? 1 : h > 1e9 ? (size_t)1e9 : (size_t)h;
}

/* Index-time (in samples, fractional) of the pulse start on y: the latest
 * rise through thr (in direction s) before ipk that follows at least nh
 * samples below thr, or the record's start. */
static double start_index(const double *y, size_t ipk, double s, double thr, size_t nh)
{
    size_t i = ipk;
    for (;;) {
        while (i > 0 && s * y[i - 1] >= thr)
            i--;
        if (i == 0)
            return 0.0;
        /* y[i-1] is below: is it a gap of nh samples (or one to the start)? */
        size_t j = i - 1, below = 0;
        while (below < nh && s * y[j] < thr) {
            below++;
            if (j == 0)
                break;
            j--;
        }
        if (below >= nh || s * y[j] < thr)
            return (double)(i - 1) + cross(s * y[i - 1], s * y[i], thr);
        i = j; /* a short dip: part of the pulse */
    }
}

/* Index (fractional) of the pulse end on y after ipk: the earliest fall
 * through thr followed by at least nh samples below it, or by the record's
 * end; *truncated when it never falls. */
static double end_index(const double *y, size_t n, size_t ipk, double s, double thr, size_t nh,
                        int *truncated)
{
    size_t i = ipk;
    *truncated = 0;
    for (;;) {
        while (i + 1 < n && s * y[i + 1] >= thr)
            i++;
        if (i + 1 >= n) {
            *truncated = 1;
            return (double)(n - 1);
        }
        size_t j = i + 1, below = 0;
        while (j < n && below < nh && s * y[j] < thr) {
            below++;
            j++;
        }
        if (below >= nh || j >= n)
            return (double)i + cross(s * y[i], s * y[i + 1], thr);
        i = j; /* a short dip: part of the pulse */
    }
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
        const double *y = p.det;
        size_t ipk = pulse_peak_index(&p, y, tr->t0, tr->t0);
        double s = y[ipk] >= 0.0 ? 1.0 : -1.0;
        double thr = CP_PULSE_THRESHOLD * fabs(y[ipk]);
        double u = start_index(y, ipk, s, thr, hold_samples(p.dt));
        /* back from the start to where the rise began: the last sample at
         * or below zero in the pulse's direction */
        size_t i = (size_t)u;
        while (i > 0 && s * y[i] > 0.0)
            i--;
        double f = i + 1 < p.n && s * y[i] <= 0.0 ? cross(s * y[i], s * y[i + 1], 0.0) : 0.0;
        *t0 = tr->t0 + ((double)i + f) * tr->dt;
        *source = 2;
    }
    cp_pulse_free(&p);
    return st;
}

/* The sentences of cp_pulse.warn for a made pulse. */
static void pulse_warnings(cp_pulse *p)
{
    const double gn = 9.80665;
    p->n_warn = 0;
    if (!isfinite(p->peak_ref))
        pulse_warn(p,
                   "channel %s is sampled too slowly (%.6g s) for a CFC %g copy: its start and "
                   "end are found on the %s samples themselves",
                   p->channel, p->dt, CP_PULSE_DETECT_CFC, p->cfc > 0 ? "filtered" : "unfiltered");
    else if (p->detect_cfc == CP_PULSE_DETECT_CFC && p->cfc != CP_PULSE_DETECT_CFC) {
        char cls[48];
        if (p->cfc > 0.0)
            snprintf(cls, sizeof cls, "filtered only at CFC %g", p->cfc);
        else
            snprintf(cls, sizeof cls, "unfiltered");
        char ratio[32] = "none";
        if (isfinite(p->ratio))
            snprintf(ratio, sizeof ratio, "%.2f", p->ratio);
        pulse_warn(p,
                   "channel %s is %s: its peak acceleration (%.1f g) and peak/average (%s) "
                   "include ringing and noise that SAE J211-1 filters out of a vehicle's pulse "
                   "(at CFC %g its peak is %.1f g); compare them with a model only at CFC %g. "
                   "Its start and end are found on a CFC %g copy",
                   p->channel, cls, p->peak_accel / gn, ratio, CP_PULSE_DETECT_CFC,
                   p->peak_ref / gn, CP_PULSE_DETECT_CFC, CP_PULSE_DETECT_CFC);
    }
    char times[32] = "";
    if (p->n_later > 1)
        snprintf(times, sizeof times, ", %zu times", p->n_later);
    if (p->n_later)
        pulse_warn(p,
                   "channel %s: after the pulse's end at %.4f s the acceleration rises above "
                   "%g %% of its peak again%s (%s %.4f s, at most %.2f g); "
                   "%s more than %g ms after the end and %s not counted in the pulse",
                   p->channel, p->t_end, 100.0 * CP_PULSE_THRESHOLD,
                   times,
                   p->n_later == 1 ? "from" : "first at", p->t_later, p->later_peak / gn,
                   p->n_later == 1 ? "it comes" : "they come", 1e3 * CP_PULSE_HOLD,
                   p->n_later == 1 ? "is" : "are");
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

    size_t ipk = pulse_peak_index(p, p->a, p->t_first, 0.0);
    double pk = p->a[ipk];
    size_t idk = pulse_peak_index(p, p->det, p->t_first, 0.0);
    double pkd = p->det[idk];
    if (!(fabs(pk) > 0.0) || !(fabs(pkd) > 0.0))
        return cp_error_set(err, CP_ERR_INPUT,
                            "%s: channel %s: no pulse: the acceleration is zero after first "
                            "contact",
                            tr->source, tr->channel);
    p->peak_accel = pk;
    p->t_peak_accel = cp_pulse_time(p, ipk);
    /* start and end on the detection copy */
    double s = pkd >= 0.0 ? 1.0 : -1.0, thr = CP_PULSE_THRESHOLD * fabs(pkd);
    size_t nh = hold_samples(p->dt);
    double us = start_index(p->det, idk, s, thr, nh);
    double ue = end_index(p->det, p->n, idk, s, thr, nh, &p->truncated);
    p->t_start = p->t_first + us * p->dt;
    p->t_end = p->t_first + ue * p->dt;
    if (p->t_start < 0.0)
        p->t_start = 0.0;
    p->duration = p->t_end - p->t_start;
    /* excursions above the threshold after the end, left out of the pulse */
    p->n_later = 0;
    p->t_later = (double)NAN;
    p->later_peak = 0.0;
    if (!p->truncated) {
        int above = 0;
        for (size_t i = (size_t)ue + 1; i < p->n; i++) {
            int up = s * p->det[i] >= thr;
            if (up && !above) {
                if (!p->n_later++)
                    p->t_later = cp_pulse_time(p, i);
            }
            if (up && fabs(p->det[i]) > fabs(p->later_peak))
                p->later_peak = p->det[i];
            above = up;
        }
    }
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
    pulse_warnings(p);
    return CP_OK;
}

cp_status cp_pulse_pair_make(const cp_pulse *p1, const cp_pulse *p2, double m1, double m2,
                             double v10, double v20, cp_pulse_pair *out, cp_error *err)
{
    memset(out, 0, sizeof *out);
    if (!p1 && !p2)
        return cp_error_set(err, CP_ERR_INPUT, "two-vehicle metrics need a measured car");
    /* a barrier's mass does not enter */
    if ((p1 && (!(m1 > 0.0) || !isfinite(m1))) || (p2 && (!(m2 > 0.0) || !isfinite(m2))))
        return cp_error_set(err, CP_ERR_INPUT,
                            "two-vehicle metrics need the mass (> 0) of each measured car, found "
                            "%g and %g kg",
                            m1, m2);
    if (!isfinite(v10) || !isfinite(v20) || !(v20 > v10))
        return cp_error_set(err, CP_ERR_INPUT,
                            "two-vehicle metrics need the striking car faster than the struck "
                            "car at impact, found %g and %g m/s",
                            v20, v10);
    if ((!p1 && v10 != 0.0) || (!p2 && v20 != 0.0))
        return cp_error_set(err, CP_ERR_INPUT,
                            "a rigid barrier is at rest: the %s body's speed at impact is %g "
                            "m/s, expected 0",
                            !p1 ? "struck" : "striking", !p1 ? v10 : v20);
    if (p1 && p2 && fabs(p1->dt - p2->dt) > 1e-9 * p1->dt)
        return cp_error_set(err, CP_ERR_INPUT,
                            "channels %s and %s are sampled at different intervals (%g and %g s)",
                            p1->channel, p2->channel, p1->dt, p2->dt);
    out->barrier = !p1 ? 1 : !p2 ? 2 : 0;
    out->m1 = m1;
    out->m2 = m2;
    out->v10 = v10;
    out->v20 = v20;
    out->t_closed = (double)NAN;
    /* the common record, on the samples of the first measured pulse */
    const cp_pulse *q = p1 ? p1 : p2;
    double t_hi = cp_pulse_time(q, q->n - 1);
    if (p1 && p2)
        t_hi = fmin(t_hi, cp_pulse_time(p2, p2->n - 1));
    double wprev = v20 - v10, fprev = 0.0, tprev = 0.0;
    int closed = 0;
    out->dt = t_hi;
    for (size_t i = 0; i < q->n; i++) {
        double t = cp_pulse_time(q, i);
        if (t <= 0.0)
            continue;
        if (t > t_hi)
            break;
        double d1 = p1 ? cp_pulse_dv_at(p1, t) : 0.0, d2 = p2 ? cp_pulse_dv_at(p2, t) : 0.0;
        double a1 = p1 ? cp_pulse_accel_at(p1, t) : 0.0, a2 = p2 ? cp_pulse_accel_at(p2, t) : 0.0;
        double w = (v20 + d2) - (v10 + d1);
        /* the force on the cars: with a barrier, the measured car's own */
        double f = !p1 ? -m2 * a2 : !p2 ? m1 * a1 : 0.5 * (m1 * a1 - m2 * a2);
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
    out->dv1 = p1 ? cp_pulse_dv_at(p1, out->dt) : 0.0;
    out->dv2 = p2 ? cp_pulse_dv_at(p2, out->dt) : 0.0;
    out->V1 = v10 + out->dv1;
    out->V2 = v20 + out->dv2;
    out->e = -(out->V2 - out->V1) / (v20 - v10);
    out->impulse = p1 ? m1 * out->dv1 : -m2 * out->dv2;
    if (p1 && p2) {
        out->balance = m1 * out->dv1 + m2 * out->dv2;
        out->balance_rel = out->impulse != 0.0 ? out->balance / fabs(out->impulse) : (double)NAN;
    } else {
        out->balance = out->balance_rel = (double)NAN;
    }
    return CP_OK;
}
