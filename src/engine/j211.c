/* j211.c — SAE J211-1 / ISO 6487 channel frequency class filter (j211.h):
 * the coefficients MODEL.md states, run forward then backward with the
 * chosen treatment of the ends.
 *
 * Written out rather than taken from a library: it is ten lines of
 * recursion whose coefficients the standard fixes, and GSL's filters
 * (Gaussian, median, impulse detection) have no recursive one. */
#include "crashpulse/j211.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const double j211_classes[] = {60.0, 180.0, 600.0, 1000.0};

int cp_j211_class_ok(double cfc)
{
    for (size_t i = 0; i < sizeof j211_classes / sizeof j211_classes[0]; i++)
        if (cfc == j211_classes[i])
            return 1;
    return 0;
}

cp_status cp_j211_coefficients(double cfc, double T, cp_j211_variant v, cp_j211_coef *c,
                               cp_error *err)
{
    if (!cp_j211_class_ok(cfc))
        return cp_error_set(err, CP_ERR_INPUT,
                            "filter class CFC %g: expected 60, 180, 600 or 1000 (0 for none)",
                            cfc);
    if (!(T > 0.0) || !isfinite(T))
        return cp_error_set(err, CP_ERR_INPUT, "sample interval %g s: expected > 0", T);
    double factor = v == CP_J211_ISO6487 ? 25.0 / 12.0 : 2.0775;
    double wd = 2.0 * M_PI * cfc * factor;
    /* tan(wd T / 2) is finite and positive only below half the sample rate */
    if (!(wd * T / 2.0 < M_PI / 2.0 * 0.999))
        return cp_error_set(err, CP_ERR_INPUT,
                            "CFC %g needs samples closer than %.3g s (1/(2 x %.4g x CFC)); "
                            "found %.3g s",
                            cfc, 1.0 / (2.0 * factor * cfc), factor, T);
    double wa = tan(wd * T / 2.0);
    double den = 1.0 + M_SQRT2 * wa + wa * wa;
    c->wa = wa;
    c->a0 = wa * wa / den;
    c->a1 = 2.0 * c->a0;
    c->a2 = c->a0;
    c->b1 = -2.0 * (wa * wa - 1.0) / den;
    c->b2 = (-1.0 + M_SQRT2 * wa - wa * wa) / den;
    return CP_OK;
}

size_t cp_j211_pad_len(double cfc, double T, size_t n)
{
    double m = ceil(1.0 / (cfc * T));
    size_t p = m < 2.0 ? 2 : m > 1e7 ? 10000000 : (size_t)m;
    if (p > n - 1)
        p = n > 1 ? n - 1 : 0;
    return p;
}

/* One pass of the recursion over x[0..n-1] in place: from rest (zero
 * state) or settled at the first value (the state of a filter that has
 * seen x[0] for ever: unit DC gain). */
static void j211_pass(const cp_j211_coef *c, double *x, size_t n, int settled)
{
    double s0 = settled ? x[0] : 0.0;
    double x1 = s0, x2 = s0, y1 = s0, y2 = s0;
    for (size_t i = 0; i < n; i++) {
        double x0 = x[i];
        double y0 = c->a0 * x0 + c->a1 * x1 + c->a2 * x2 + c->b1 * y1 + c->b2 * y2;
        x2 = x1;
        x1 = x0;
        y2 = y1;
        y1 = y0;
        x[i] = y0;
    }
}

static void j211_reverse(double *x, size_t n)
{
    for (size_t i = 0, j = n - 1; i < j; i++, j--) {
        double t = x[i];
        x[i] = x[j];
        x[j] = t;
    }
}

cp_status cp_j211_filter(const double *x, double *y, size_t n, double T, double cfc,
                         cp_j211_variant v, cp_filter_ends ends, cp_error *err)
{
    if (n == 0)
        return cp_error_set(err, CP_ERR_INPUT, "no samples to filter");
    cp_j211_coef c;
    cp_status st = cp_j211_coefficients(cfc, T, v, &c, err);
    if (st != CP_OK)
        return st;
    size_t pad = ends == CP_ENDS_REFLECT ? cp_j211_pad_len(cfc, T, n) : 0;
    int settled = ends != CP_ENDS_ZERO;
    size_t m = n + 2 * pad;
    double *w = malloc(m * sizeof *w);
    if (!w)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory filtering %zu samples", n);
    memcpy(w + pad, x, n * sizeof *w);
    for (size_t k = 1; k <= pad; k++) {
        w[pad - k] = 2.0 * x[0] - x[k];
        w[pad + n - 1 + k] = 2.0 * x[n - 1] - x[n - 1 - k];
    }
    j211_pass(&c, w, m, settled);
    j211_reverse(w, m);
    j211_pass(&c, w, m, settled);
    j211_reverse(w, m);
    memcpy(y, w + pad, n * sizeof *y);
    free(w);
    return CP_OK;
}

cp_status cp_filter_ends_parse(const char *name, cp_filter_ends *out, cp_error *err)
{
    static const char *const names[] = {"reflect", "hold", "zero"};
    for (int i = 0; i < 3; i++)
        if (name && strcmp(name, names[i]) == 0) {
            *out = (cp_filter_ends)i;
            return CP_OK;
        }
    return cp_error_set(err, CP_ERR_INPUT, "filter ends '%s': expected reflect, hold or zero",
                        name ? name : "");
}

const char *cp_filter_ends_name(cp_filter_ends e)
{
    return e == CP_ENDS_HOLD ? "hold" : e == CP_ENDS_ZERO ? "zero" : "reflect";
}

cp_status cp_j211_variant_parse(const char *name, cp_j211_variant *out, cp_error *err)
{
    if (name && (strcmp(name, "sae") == 0 || strcmp(name, "j211") == 0)) {
        *out = CP_J211_SAE;
        return CP_OK;
    }
    if (name && (strcmp(name, "iso6487") == 0 || strcmp(name, "iso") == 0)) {
        *out = CP_J211_ISO6487;
        return CP_OK;
    }
    return cp_error_set(err, CP_ERR_INPUT, "filter '%s': expected sae or iso6487",
                        name ? name : "");
}

const char *cp_j211_variant_name(cp_j211_variant v)
{
    return v == CP_J211_ISO6487 ? "ISO 6487" : "SAE J211";
}
