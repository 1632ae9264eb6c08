/*
 * ticks.c — axis limits, nice tick steps and tick labels (see ticks.h).
 *
 * Tick values are computed as k * q * 10^p with integers k, q and an exact
 * power of ten, so a tick is the double nearest its decimal value (0.3, not
 * 0.30000000000000004); labels are printed by the one number formatter
 * (crashpulse/numfmt.h), independent of the C locale.
 */
#include "plot/ticks.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "crashpulse/numfmt.h"
#include "crashpulse/plot.h"

static const double pow10_exact[] = {
    1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
    1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

/* x * 10^p, exact for integer x and |p| <= 22 up to one rounding. */
static double scale10(double x, int p)
{
    int ap = p < 0 ? -p : p;
    double f = ap <= 22 ? pow10_exact[ap] : pow(10.0, ap);
    return p < 0 ? x / f : x * f;
}

char *cp_plot_format_number(double v, int decimals, char *buf, size_t n)
{
    return cp_format_fixed(v, decimals, CP_NUM_TYPOGRAPHIC_MINUS, NULL, buf, n);
}

void cp_ticks_auto_limits(double dmin, double dmax, double margin, int include_zero,
                          double *lo, double *hi)
{
    if (!isfinite(dmin) || !isfinite(dmax) || dmin > dmax) {
        *lo = 0.0;
        *hi = 1.0;
        return;
    }
    double m = fmax(fabs(dmin), fabs(dmax));
    if (dmax - dmin <= 1e-12 * m) {
        /* Flat: a range around the value, without the near-zero rule. */
        double c = 0.5 * (dmin + dmax);
        if (c == 0.0) {
            *lo = -1.0;
            *hi = 1.0;
        } else {
            *lo = c - 0.05 * fabs(c);
            *hi = c + 0.05 * fabs(c);
        }
        return;
    }
    if (include_zero) {
        double span = dmax - dmin;
        if (dmin > 0.0 && dmin <= 0.5 * span)
            dmin = 0.0;
        else if (dmax < 0.0 && -dmax <= 0.5 * span)
            dmax = 0.0;
    }
    double span = dmax - dmin;
    if (!(margin >= 0.0))
        margin = 0.0;
    *lo = dmin - margin * span;
    *hi = dmax + margin * span;
}

/* Exponent of the label scale factor: none for magnitudes in [1e-3, 1e6). */
static int label_exp10(double lo, double hi)
{
    double m = fmax(fabs(lo), fabs(hi));
    if (m == 0.0 || (m >= 1e-3 && m < 1e6))
        return 0;
    return (int)floor(log10(m));
}

static size_t fill_ticks(cp_ticks *t, double qq, int p, long long k0, long long k1)
{
    size_t n = 0;
    for (long long k = k0; k <= k1 && n < CP_TICKS_MAX; k++)
        t->v[n++] = scale10((double)k * qq, p);
    return n;
}

static void fallback_unit(cp_ticks *t)
{
    /* Limits the tick logic cannot serve (non-finite or beyond 1e±200). */
    memset(t, 0, sizeof *t);
    t->lo = 0.0;
    t->hi = 1.0;
    t->step = 0.2;
    t->n = 6;
    for (size_t i = 0; i < 6; i++)
        t->v[i] = scale10((double)(2 * i), -1);
    t->decimals = 1;
    t->minor_step = 0.05;
}

void cp_ticks_compute(double lo, double hi, int max_ticks, cp_ticks *t)
{
    double span = hi - lo;
    if (!isfinite(lo) || !isfinite(hi) || !(span > 0.0) || !isfinite(span) ||
        span < 1e-200 || span > 1e200 || fmax(fabs(lo), fabs(hi)) > 1e200) {
        fallback_unit(t);
        return;
    }
    if (max_ticks < 3)
        max_ticks = 3;
    if (max_ticks > 12)
        max_ticks = 12;
    memset(t, 0, sizeof *t);
    t->lo = lo;
    t->hi = hi;

    /* Candidates in increasing order: q * 10^p for q in {1, 2, 2.5, 5}. */
    static const double qs[4] = {1.0, 2.0, 25.0, 5.0};
    static const int dp[4] = {0, 0, -1, 0};
    int n10 = (int)floor(log10(span / max_ticks)) - 1;
    double best_q = 1.0, prev_q = 1.0;
    int best_p = 0, prev_p = 0, have_prev = 0, found = 0;
    long long best_k0 = 0, best_k1 = 0, prev_k0 = 0, prev_k1 = 0;
    for (int iter = 0; iter < 40 && !found; iter++, n10++) {
        for (int i = 0; i < 4 && !found; i++) {
            int p = n10 + dp[i];
            double step = scale10(qs[i], p);
            long long k0 = (long long)ceil(lo / step - 1e-9);
            long long k1 = (long long)floor(hi / step + 1e-9);
            long long count = k1 - k0 + 1;
            if (count <= max_ticks) {
                found = 1;
                if (count >= 2 || !have_prev) {
                    best_q = qs[i];
                    best_p = p;
                    best_k0 = k0;
                    best_k1 = k1;
                } else {
                    /* Two ticks matter more than the maximum. */
                    best_q = prev_q;
                    best_p = prev_p;
                    best_k0 = prev_k0;
                    best_k1 = prev_k1;
                }
            } else {
                have_prev = 1;
                prev_q = qs[i];
                prev_p = p;
                prev_k0 = k0;
                prev_k1 = k1;
            }
        }
    }
    if (!found) {
        fallback_unit(t);
        return;
    }
    t->step = scale10(best_q, best_p);
    t->n = fill_ticks(t, best_q, best_p, best_k0, best_k1);
    t->exp10 = label_exp10(lo, hi);
    t->decimals = t->exp10 - best_p > 0 ? t->exp10 - best_p : 0;
    /* Minor ticks: 4 between steps of 2, else 5 (as matplotlib's AutoMinorLocator). */
    t->minor_step = t->step / (best_q == 2.0 ? 4.0 : 5.0);
}

void cp_ticks_fixed(double lo, double hi, double step, int max_ticks, cp_ticks *t)
{
    double span = hi - lo;
    if (!(step > 0.0) || !isfinite(step) || !isfinite(span) || !(span > 0.0) ||
        span / step > CP_TICKS_MAX - 1) {
        cp_ticks_compute(lo, hi, max_ticks, t);
        return;
    }
    memset(t, 0, sizeof *t);
    t->lo = lo;
    t->hi = hi;
    t->step = step;
    long long k0 = (long long)ceil(lo / step - 1e-9);
    long long k1 = (long long)floor(hi / step + 1e-9);
    for (long long k = k0; k <= k1 && t->n < CP_TICKS_MAX; k++)
        t->v[t->n++] = (double)k * step;
    /* Decimals of the step itself: the fewest that print it exactly. */
    int d = 0;
    for (; d < 15; d++) {
        double x = step * pow10_exact[d];
        if (fabs(x - round(x)) <= 1e-6 * x)
            break;
    }
    t->exp10 = label_exp10(lo, hi);
    t->decimals = d + t->exp10 > 0 ? d + t->exp10 : 0;
    double mant = step / scale10(1.0, (int)floor(log10(step)));
    t->minor_step = step / (fabs(mant - 2.0) < 1e-9 ? 4.0 : 5.0);
}

char *cp_ticks_label(const cp_ticks *t, double v, char *buf, size_t n)
{
    double s = t->exp10 ? scale10(v, -t->exp10) : v;
    return cp_plot_format_number(s, t->decimals, buf, n);
}

char *cp_ticks_scale_text(const cp_ticks *t, char *buf, size_t n)
{
    static const char *const sup[10] = {
        "\xe2\x81\xb0", "\xc2\xb9", "\xc2\xb2", "\xc2\xb3", "\xe2\x81\xb4",
        "\xe2\x81\xb5", "\xe2\x81\xb6", "\xe2\x81\xb7", "\xe2\x81\xb8", "\xe2\x81\xb9"};
    if (!buf || n == 0)
        return buf;
    buf[0] = '\0';
    if (t->exp10 == 0)
        return buf;
    char digits[16];
    int e = t->exp10 < 0 ? -t->exp10 : t->exp10;
    snprintf(digits, sizeof digits, "%d", e);
    size_t len = (size_t)snprintf(buf, n, "\xc3\x97" "10%s", t->exp10 < 0 ? "\xe2\x81\xbb" : "");
    for (const char *c = digits; *c && len < n; c++) {
        size_t add = strlen(sup[*c - '0']);
        if (len + add >= n)
            break;
        memcpy(buf + len, sup[*c - '0'], add + 1);
        len += add;
    }
    return buf;
}
