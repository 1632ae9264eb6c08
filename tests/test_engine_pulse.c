/* test_engine_pulse.c — pulse metrics (pulse.h) and amplitude spectra
 * (spectrum.h) of pulses whose answers are known in closed form.
 *
 * A half-sine a(t) = A sin(pi t / D) on [0, D]:
 *   Δv = 2 A D / pi; peak A at D/2; it crosses the fraction q of its peak
 *   at t_s = D asin(q) / pi and D - t_s; the speed change between them is
 *   (2 A D / pi) cos(asin q) = (2 A D / pi) sqrt(1 - q²);
 *   Δv at the end crossing is (A D / pi)(1 + sqrt(1 - q²));
 *   its Fourier transform has |X(f)| = (2 A D / pi) |cos(pi f D)| / |1 - 4 f² D²|.
 * A half-sine contact force F shared by two cars (a1 = F/m1, a2 = -F/m2)
 * conserves momentum exactly, ends at D, and has the restitution of
 * rigid-body impulse-momentum: e = (P / mbar - w0) / w0 for P = 2 F0 D / pi.
 * Sums of samples are trapezoidal rules; their errors, O(T²), are far
 * below the tolerances used (each comment gives the bound).
 */
#include "support/testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <stdint.h>
#include <string.h>

#include "crashpulse/pulse.h"
#include "crashpulse/spectrum.h"

#define GN 9.80665

/* A trace of a half-sine of amplitude A and duration D starting at record
 * time ts, sampled at T from t_first for n samples, plus a bias. */
static void half_sine(cp_trace *t, double A, double D, double ts, double t_first, double T,
                      size_t n, double bias)
{
    cp_trace_init(t);
    assert_int_equal(cp_trace_alloc(t, n, NULL), CP_OK);
    snprintf(t->source, sizeof t->source, "synthetic");
    snprintf(t->channel, sizeof t->channel, "1");
    t->t0 = t_first;
    t->dt = T;
    for (size_t i = 0; i < n; i++) {
        double tt = t_first + (double)i * T - ts;
        t->a[i] = (tt >= 0.0 && tt <= D ? A * sin(M_PI * tt / D) : 0.0) + bias;
    }
}

static void half_sine_metrics(void **state)
{
    (void)state;
    const double A = 5.0 * GN, D = 0.1, T = 1e-4, bias = 0.3;
    cp_trace t;
    /* 0.05 s of pre-trigger, contact at record time 0 */
    half_sine(&t, A, D, 0.0, -0.05, T, 3500, bias);
    cp_pulse_opts o;
    cp_pulse_opts_default(&o);
    o.cfc = 0; /* exact shapes: unfiltered */
    cp_pulse p;
    cp_pulse_init(&p);
    cp_error err;
    assert_int_equal(cp_pulse_make(&t, &o, &p, &err), CP_OK);
    assert_int_equal(p.n_bias, 500);
    assert_near(p.bias, bias, 1e-12);
    assert_int_equal(p.t0_source, 1);
    assert_near(p.t0, 0.0, 0.0);
    assert_rel(p.peak_accel, A, 1e-12);
    assert_near(p.t_peak_accel, D / 2, 1e-12);
    /* trapezoidal rule on the sine: relative error (pi T / D)² / 12 < 1e-6 */
    double q = CP_PULSE_THRESHOLD, dv_e = A * D / M_PI * (1 + sqrt(1 - q * q));
    assert_rel(p.dv_end, dv_e, 1e-6);
    assert_rel(p.dv_peak, dv_e, 1e-6);
    assert_rel(cp_pulse_dv_at(&p, 0.2), 2 * A * D / M_PI, 1e-6);
    double ts = D * asin(CP_PULSE_THRESHOLD) / M_PI;
    /* linear interpolation between samples near a zero of a sine: error
     * below T² max|a''| / (8 |a'|) < 1e-9 s */
    assert_near(p.t_start, ts, 1e-8);
    assert_near(p.t_end, D - ts, 1e-8);
    assert_near(p.duration, D - 2 * ts, 2e-8);
    double dv_mid = 2 * A * D / M_PI * sqrt(1 - CP_PULSE_THRESHOLD * CP_PULSE_THRESHOLD);
    assert_rel(p.avg_accel, dv_mid / (D - 2 * ts), 1e-5);
    assert_rel(p.ratio, A / (dv_mid / (D - 2 * ts)), 1e-5);
    assert_int_equal(p.truncated, 0);

    /* inverted: the same pulse with the other sign */
    o.invert = 1;
    assert_int_equal(cp_pulse_make(&t, &o, &p, &err), CP_OK);
    assert_rel(p.peak_accel, -A, 1e-12);
    assert_rel(p.dv_end, -dv_e, 1e-6);

    /* filtered at CFC 60: the area is kept (unit DC gain), so Δv long after
     * the pulse is the same; the peak of a 10 Hz-wide pulse barely moves */
    o.invert = 0;
    o.cfc = 60;
    assert_int_equal(cp_pulse_make(&t, &o, &p, &err), CP_OK);
    assert_rel(cp_pulse_dv_at(&p, 0.25), 2 * A * D / M_PI, 1e-5);
    assert_rel(p.peak_accel, A, 1e-3);
    cp_pulse_free(&p);
    cp_trace_free(&t);
}

/* No pre-trigger: no bias, first contact detected where the pulse rises
 * from zero; a given t0 wins; a pulse cut by the record's end says so. */
static void detection_and_truncation(void **state)
{
    (void)state;
    const double A = 3.0 * GN, D = 0.12, T = 1e-4;
    cp_trace t;
    half_sine(&t, A, D, 0.0137, 0.0, T, 3000, 0.0);
    cp_pulse_opts o;
    cp_pulse_opts_default(&o);
    o.cfc = 0;
    cp_pulse p;
    cp_pulse_init(&p);
    assert_int_equal(cp_pulse_make(&t, &o, &p, NULL), CP_OK);
    assert_int_equal(p.n_bias, 0);
    assert_int_equal(p.t0_source, 2);
    assert_near(p.t0, 0.0137, T); /* within a sample of the true start */
    assert_rel(cp_pulse_dv_at(&p, 0.2), 2 * A * D / M_PI, 1e-4);
    o.t0_set = 1;
    o.t0 = 0.01;
    assert_int_equal(cp_pulse_make(&t, &o, &p, NULL), CP_OK);
    assert_int_equal(p.t0_source, 0);
    assert_near(p.t_peak_accel, 0.0137 + D / 2 - 0.01, 1e-9);
    o.t0 = 5.0; /* outside the record */
    cp_error err;
    assert_int_equal(cp_pulse_make(&t, &o, &p, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "outside the record"));
    cp_trace_free(&t);

    /* a record that ends mid-pulse */
    half_sine(&t, A, D, 0.0, -0.01, T, 900, 0.0);
    o.t0_set = 0;
    assert_int_equal(cp_pulse_make(&t, &o, &p, NULL), CP_OK);
    assert_int_equal(p.truncated, 1);
    cp_trace_free(&t);
    /* all zero: no pulse */
    half_sine(&t, 0.0, D, 0.0, -0.01, T, 900, 0.0);
    assert_int_equal(cp_pulse_make(&t, &o, &p, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "no pulse"));
    cp_pulse_free(&p);
    cp_trace_free(&t);
}

static void two_vehicles(void **state)
{
    (void)state;
    const double m1 = 1287, m2 = 1637, F0 = 10e3, D = 0.15, T = 1e-4, w0 = 1.08;
    cp_trace t1, t2;
    half_sine(&t1, F0 / m1, D, 0.0, -0.02, T, 4000, 0.0);
    half_sine(&t2, -F0 / m2, D, 0.0, -0.02, T, 4000, 0.0);
    cp_pulse_opts o;
    cp_pulse_opts_default(&o);
    o.cfc = 0;
    cp_pulse p1, p2;
    cp_pulse_init(&p1);
    cp_pulse_init(&p2);
    assert_int_equal(cp_pulse_make(&t1, &o, &p1, NULL), CP_OK);
    assert_int_equal(cp_pulse_make(&t2, &o, &p2, NULL), CP_OK);
    cp_pulse_pair pr;
    assert_int_equal(cp_pulse_pair_make(&p1, &p2, m1, m2, 0.0, w0, &pr, NULL), CP_OK);
    double P = 2 * F0 * D / M_PI, mbar = m1 * m2 / (m1 + m2);
    assert_int_equal(pr.ended, 1);
    assert_near(pr.dt, D, T);
    assert_rel(pr.dv1, P / m1, 1e-6);
    assert_rel(pr.dv2, -P / m2, 1e-6);
    assert_rel(pr.e, (P / mbar - w0) / w0, 1e-5);
    assert_rel(pr.impulse, P, 1e-6);
    assert_near(pr.balance_rel, 0.0, 1e-9);
    /* closing stops where P/mbar (1 - cos(pi t / D)) / 2 = w0 */
    assert_near(pr.t_closed, D / M_PI * acos(1 - 2 * w0 * mbar / P), 2 * T);
    cp_error err;
    assert_int_equal(cp_pulse_pair_make(&p1, &p2, m1, m2, 1.0, 0.5, &pr, &err), CP_ERR_INPUT);
    assert_int_equal(cp_pulse_pair_make(&p1, &p2, 0.0, m2, 0.0, 1.0, &pr, &err), CP_ERR_INPUT);
    cp_pulse_free(&p1);
    cp_pulse_free(&p2);
    cp_trace_free(&t1);
    cp_trace_free(&t2);
}

static void spectrum_half_sine(void **state)
{
    (void)state;
    const double A = 2.0, D = 0.2, T = 5e-4;
    size_t n = (size_t)llround(D / T) + 1;
    double *x = malloc(n * sizeof *x);
    assert_non_null(x);
    for (size_t i = 0; i < n; i++)
        x[i] = A * sin(M_PI * (double)i * T / D);
    size_t N = cp_spectrum_size(n, T, 4.0);
    assert_true(N >= n && (double)N * T >= 4.0 && (N & (N - 1)) == 0);
    double *f = malloc((N / 2 + 1) * sizeof *f), *amp = malloc((N / 2 + 1) * sizeof *amp);
    assert_non_null(f);
    assert_non_null(amp);
    assert_int_equal(cp_spectrum_amplitude(x, n, T, N, f, amp, NULL), CP_OK);
    /* the sum is the trapezoidal rule of the transform (the ends are 0):
     * error <= D T² / 12 max|d²/dt² (x e^{-2 pi i f t})|
     *       <= D T² / 12 A (pi / D + 2 pi f)²  (about 2e-4 at 50 Hz) */
    for (size_t k = 0; k <= N / 2 && f[k] <= 50.0; k++) {
        double fk = f[k];
        assert_near(fk, (double)k / ((double)N * T), 1e-12);
        double den = 1 - 4 * fk * fk * D * D;
        if (fabs(den) < 1e-3)
            continue; /* the removable singularity at f = 1 / (2 D) */
        double want = 2 * A * D / M_PI * fabs(cos(M_PI * fk * D)) / fabs(den);
        double bound = D * T * T / 12 * A * pow(M_PI / D + 2 * M_PI * fk, 2);
        assert_near(amp[k], want, bound + 1e-12);
    }
    /* at 0 Hz: the speed change */
    assert_rel(amp[0], 2 * A * D / M_PI, 1e-5);
    cp_error err;
    assert_int_equal(cp_spectrum_amplitude(x, n, T, n - 1, f, amp, &err), CP_ERR_INPUT);
    free(x);
    free(f);
    free(amp);
}

/* A sample count whose bytes do not fit a size_t is refused, never a
 * short allocation (counts come from files). */
static void sample_count_that_overflows(void **state)
{
    (void)state;
    cp_trace t;
    memset(&t, 0, sizeof t);
    cp_error err;
    assert_int_equal(cp_trace_alloc(&t, SIZE_MAX / 4, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "do not fit"));
    assert_null(t.a);
    assert_int_equal(cp_trace_alloc(&t, 3, &err), CP_OK);
    assert_int_equal(t.n, 3);
    cp_trace_free(&t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(half_sine_metrics),
        cmocka_unit_test(detection_and_truncation),
        cmocka_unit_test(two_vehicles),
        cmocka_unit_test(spectrum_half_sine),
        cmocka_unit_test(sample_count_that_overflows),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
