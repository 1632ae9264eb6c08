/* test_engine_j211.c — the SAE J211-1 / ISO 6487 filter (j211.h).
 *
 * Expected values come from outside the filter's code:
 *   - the closed-form response of a bilinear-transformed 2-pole
 *     Butterworth, |H(e^{i 2 pi f T})|² = 1 / (1 + (tan(pi f T)/w_a)^4),
 *     evaluated here from the transfer function of the coefficients in
 *     complex arithmetic, and squared for the forward-backward pass;
 *   - J211's own statement that CFC 60 is 3 dB down at F_H = 100 Hz
 *     (F_H = 5/3 CFC);
 *   - an independent implementation in this file of the recursion of
 *     MODEL.md, with each end treatment built here;
 *   - steady sinusoids, whose filtered amplitude and phase are read off by
 *     least squares over whole periods in the middle of the record.
 */
#include "support/testutil.h"

#include <complex.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "crashpulse/j211.h"

/* MODEL.md's coefficients, written out here again from the text. */
static void model_coef(double cfc, double T, double factor, double c[5])
{
    double wd = 2.0 * M_PI * cfc * factor, wa = tan(wd * T / 2.0);
    double den = 1.0 + sqrt(2.0) * wa + wa * wa;
    c[0] = wa * wa / den;
    c[1] = 2.0 * c[0];
    c[2] = c[0];
    c[3] = -2.0 * (wa * wa - 1.0) / den;
    c[4] = (-1.0 + sqrt(2.0) * wa - wa * wa) / den;
}

static void coefficients_match_model(void **state)
{
    (void)state;
    const double classes[] = {60, 180, 600, 1000};
    for (int v = 0; v < 2; v++)
        for (int k = 0; k < 4; k++) {
            cp_j211_coef c;
            cp_error err;
            assert_int_equal(cp_j211_coefficients(classes[k], 1e-4, v ? CP_J211_ISO6487 : CP_J211_SAE,
                                                  &c, &err),
                             CP_OK);
            double m[5];
            model_coef(classes[k], 1e-4, v ? 25.0 / 12.0 : 2.0775, m);
            assert_rel(c.a0, m[0], 1e-14);
            assert_rel(c.a1, m[1], 1e-14);
            assert_rel(c.a2, m[2], 1e-14);
            assert_rel(c.b1, m[3], 1e-14);
            assert_rel(c.b2, m[4], 1e-14);
            /* unit gain at DC: (a0 + a1 + a2) / (1 - b1 - b2) = 1 */
            assert_rel((c.a0 + c.a1 + c.a2) / (1.0 - c.b1 - c.b2), 1.0, 1e-12);
        }
}

/* The transfer function of the coefficients against the closed form. */
static void frequency_response_closed_form(void **state)
{
    (void)state;
    const double T = 1e-4;
    cp_j211_coef c;
    assert_int_equal(cp_j211_coefficients(60, T, CP_J211_SAE, &c, NULL), CP_OK);
    for (double f = 1.0; f < 4900.0; f *= 1.7) {
        double complex z1 = cexp(-(double complex)I * 2.0 * M_PI * f * T); /* z^-1 */
        double complex H = (c.a0 + c.a1 * z1 + c.a2 * z1 * z1) / (1.0 - c.b1 * z1 - c.b2 * z1 * z1);
        double r = tan(M_PI * f * T) / c.wa;
        assert_rel(cabs(H) * cabs(H), 1.0 / (1.0 + r * r * r * r), 1e-10);
    }
}

/* Amplitude and phase of a filtered sine, read in the middle. */
static void sine_gain(double f, double T, double cfc, cp_j211_variant v, double *gain,
                      double *quad)
{
    size_t n = 40000;
    double *x = malloc(n * sizeof *x), *y = malloc(n * sizeof *y);
    assert_non_null(x);
    assert_non_null(y);
    for (size_t i = 0; i < n; i++)
        x[i] = sin(2.0 * M_PI * f * (double)i * T);
    assert_int_equal(cp_j211_filter(x, y, n, T, cfc, v, CP_ENDS_REFLECT, NULL), CP_OK);
    /* whole periods from sample 10000 on: y = A sin + B cos */
    size_t per = (size_t)llround(1.0 / (f * T));
    size_t m = per * ((n - 20000) / per);
    double ss = 0, sc = 0;
    for (size_t i = 10000; i < 10000 + m; i++) {
        double ph = 2.0 * M_PI * f * (double)i * T;
        ss += y[i] * sin(ph);
        sc += y[i] * cos(ph);
    }
    *gain = 2.0 * ss / (double)m;
    *quad = 2.0 * sc / (double)m;
    free(x);
    free(y);
}

static void filtered_sines(void **state)
{
    (void)state;
    const double T = 1e-4;
    cp_j211_coef c;
    assert_int_equal(cp_j211_coefficients(60, T, CP_J211_SAE, &c, NULL), CP_OK);
    /* frequencies with a whole number of samples a period (exact means) */
    const double fs[] = {10.0, 50.0, 100.0, 125.0, 200.0, 400.0};
    for (size_t k = 0; k < sizeof fs / sizeof fs[0]; k++) {
        double g, q;
        sine_gain(fs[k], T, 60, CP_J211_SAE, &g, &q);
        double r = tan(M_PI * fs[k] * T) / c.wa;
        double want = 1.0 / (1.0 + r * r * r * r); /* |H|², forward and backward */
        assert_near(g, want, 1e-6);
        assert_near(q, 0.0, 1e-6); /* no phase shift */
    }
    /* J211: CFC 60 is -3 dB at F_H = 100 Hz */
    double g, q;
    sine_gain(100.0, T, 60, CP_J211_SAE, &g, &q);
    assert_near(20.0 * log10(g), -3.0103, 0.01);
    /* ISO 6487's 25/12: -3 dB at (25/12) CFC (sqrt 2 - 1)^(1/4) for small T,
     * 100.2 Hz at CFC 60 (computed here from the tangent exactly) */
    cp_j211_coef ci;
    assert_int_equal(cp_j211_coefficients(60, T, CP_J211_ISO6487, &ci, NULL), CP_OK);
    double f3 = atan(ci.wa * pow(sqrt(2.0) - 1.0, 0.25)) / (M_PI * T);
    assert_near(f3, 25.0 / 12.0 * 60.0 * pow(sqrt(2.0) - 1.0, 0.25), 0.1);
}

/* The recursion and the end treatments, implemented again here. */
static void pass(const double c[5], double *x, size_t n, int settled)
{
    /* settled: the state after x[0] for ever, y = x (unit DC gain) */
    double x1 = settled ? x[0] : 0, x2 = x1, y1 = x1, y2 = x1;
    for (size_t i = 0; i < n; i++) {
        double y = c[0] * x[i] + c[1] * x1 + c[2] * x2 + c[3] * y1 + c[4] * y2;
        x2 = x1, x1 = x[i], y2 = y1, y1 = y;
        x[i] = y;
    }
}

static void reverse(double *x, size_t n)
{
    for (size_t i = 0; i < n / 2; i++) {
        double t = x[i];
        x[i] = x[n - 1 - i];
        x[n - 1 - i] = t;
    }
}

static void reference(const double *x, double *y, size_t n, double T, double cfc, int ends)
{
    double c[5];
    model_coef(cfc, T, 2.0775, c);
    size_t pad = 0;
    if (ends == 0) {
        pad = (size_t)ceil(1.0 / (cfc * T)); /* the documented length */
        if (pad > n - 1)
            pad = n - 1;
    }
    size_t m = n + 2 * pad;
    double *w = malloc(m * sizeof *w);
    assert_non_null(w);
    for (size_t i = 0; i < n; i++)
        w[pad + i] = x[i];
    for (size_t k = 1; k <= pad; k++) {
        w[pad - k] = 2 * x[0] - x[k];
        w[pad + n - 1 + k] = 2 * x[n - 1] - x[n - 1 - k];
    }
    pass(c, w, m, ends != 2);
    reverse(w, m);
    pass(c, w, m, ends != 2);
    reverse(w, m);
    for (size_t i = 0; i < n; i++)
        y[i] = w[pad + i];
    free(w);
}

static void independent_implementation(void **state)
{
    (void)state;
    const size_t n = 3000;
    const double T = 1e-4;
    double *x = malloc(n * sizeof *x), *y = malloc(n * sizeof *y), *r = malloc(n * sizeof *r);
    assert_non_null(x);
    assert_non_null(y);
    assert_non_null(r);
    unsigned s = 12345;
    for (size_t i = 0; i < n; i++) {
        s = s * 1103515245u + 12345u;
        x[i] = 3.0 * sin(0.004 * (double)i) + ((double)(s >> 16 & 0x7fff) / 32768.0 - 0.5) + 1.5;
    }
    const cp_filter_ends ends[3] = {CP_ENDS_REFLECT, CP_ENDS_HOLD, CP_ENDS_ZERO};
    const double cfcs[4] = {60, 180, 600, 1000};
    for (int e = 0; e < 3; e++)
        for (int k = 0; k < 4; k++) {
            assert_int_equal(cp_j211_filter(x, y, n, T, cfcs[k], CP_J211_SAE, ends[e], NULL), CP_OK);
            reference(x, r, n, T, cfcs[k], e);
            for (size_t i = 0; i < n; i++)
                assert_near(y[i], r[i], 1e-9);
        }
    /* in place */
    memcpy(y, x, n * sizeof *y);
    assert_int_equal(cp_j211_filter(y, y, n, T, 60, CP_J211_SAE, CP_ENDS_REFLECT, NULL), CP_OK);
    reference(x, r, n, T, 60, 0);
    for (size_t i = 0; i < n; i++)
        assert_near(y[i], r[i], 1e-9);
    free(x);
    free(y);
    free(r);
}

/* A constant passes unchanged with reflect and hold ends (unit DC gain and
 * an extension that continues it); the zero start pulls both ends down. */
static void ends_on_a_constant(void **state)
{
    (void)state;
    const size_t n = 2000;
    double x[2000], y[2000];
    for (size_t i = 0; i < n; i++)
        x[i] = 2.5;
    for (int e = 0; e < 2; e++) {
        assert_int_equal(cp_j211_filter(x, y, n, 1e-4, 60, CP_J211_SAE,
                                        e ? CP_ENDS_HOLD : CP_ENDS_REFLECT, NULL),
                         CP_OK);
        for (size_t i = 0; i < n; i++)
            assert_near(y[i], 2.5, 1e-9);
    }
    assert_int_equal(cp_j211_filter(x, y, n, 1e-4, 60, CP_J211_SAE, CP_ENDS_ZERO, NULL), CP_OK);
    assert_true(y[0] < 2.0 && y[n - 1] < 2.0);
    assert_near(y[n / 2], 2.5, 1e-9);
}

static void bad_arguments(void **state)
{
    (void)state;
    double x[8] = {0}, y[8];
    cp_error err;
    assert_int_equal(cp_j211_filter(x, y, 8, 1e-4, 61, CP_J211_SAE, CP_ENDS_REFLECT, &err),
                     CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "60, 180, 600 or 1000"));
    /* CFC 1000 needs samples closer than 1/(2 x 2.0775 x 1000) s = 0.24 ms */
    assert_int_equal(cp_j211_filter(x, y, 8, 1e-3, 1000, CP_J211_SAE, CP_ENDS_REFLECT, &err),
                     CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "closer than"));
    assert_int_equal(cp_j211_filter(x, y, 0, 1e-4, 60, CP_J211_SAE, CP_ENDS_REFLECT, &err),
                     CP_ERR_INPUT);
    /* one sample: every end treatment copes */
    for (int e = 0; e < 3; e++)
        assert_int_equal(cp_j211_filter(x, y, 1, 1e-4, 60, CP_J211_SAE, (cp_filter_ends)e, &err),
                         CP_OK);
    cp_filter_ends fe;
    assert_int_equal(cp_filter_ends_parse("mirror", &fe, &err), CP_ERR_INPUT);
    assert_int_equal(cp_filter_ends_parse("hold", &fe, &err), CP_OK);
    assert_int_equal(fe, CP_ENDS_HOLD);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(coefficients_match_model),
        cmocka_unit_test(frequency_response_closed_form),
        cmocka_unit_test(filtered_sines),
        cmocka_unit_test(independent_implementation),
        cmocka_unit_test(ends_on_a_constant),
        cmocka_unit_test(bad_arguments),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
