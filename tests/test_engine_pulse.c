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
 * Pulses in humps, a ringing record and one car against a barrier follow
 * from the same closed forms (each test says how).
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

/* Half-sines a(t) = A_k sin(pi (t - s_k) / D_k) on [s_k, s_k + D_k] (and
 * 0 elsewhere), sampled at T from t_first: a pulse in humps. */
static void humps(cp_trace *t, const double *A, const double *s, const double *D, int nh,
                  double t_first, double T, size_t n)
{
    cp_trace_init(t);
    assert_int_equal(cp_trace_alloc(t, n, NULL), CP_OK);
    snprintf(t->source, sizeof t->source, "synthetic");
    snprintf(t->channel, sizeof t->channel, "1");
    t->t0 = t_first;
    t->dt = T;
    for (size_t i = 0; i < n; i++) {
        double tt = t_first + (double)i * T, a = 0.0;
        for (int k = 0; k < nh; k++)
            if (tt >= s[k] && tt <= s[k] + D[k])
                a += A[k] * sin(M_PI * (tt - s[k]) / D[k]);
        t->a[i] = a;
    }
}

/* Start and end bridge dips below the threshold shorter than
 * CP_PULSE_HOLD (10 ms) and leave out a later excursion after a longer
 * gap: a 3 g hump, 5 ms at zero, the 5 g main hump, then 15 ms later a
 * 0.5 g bump. The threshold is 5 % of 5 g = 0.25 g: the pulse starts where
 * the first hump rises through it and ends where the main hump falls
 * through it. */
static void gaps_and_later_excursions(void **state)
{
    (void)state;
    const double T = 1e-4;
    const double A[3] = {3 * GN, 5 * GN, 0.5 * GN}, S[3] = {0.0, 0.045, 0.12},
                 D[3] = {0.04, 0.06, 0.01};
    assert_near(CP_PULSE_HOLD, 0.010, 0.0); /* the documented gap */
    cp_trace t;
    humps(&t, A, S, D, 3, -0.02, T, 2200);
    cp_pulse_opts o;
    cp_pulse_opts_default(&o);
    o.cfc = 0;
    cp_pulse p;
    cp_pulse_init(&p);
    cp_error err;
    assert_int_equal(cp_pulse_make(&t, &o, &p, &err), CP_OK);
    /* a clean record: start and end found on the output itself */
    assert_near(p.detect_cfc, 0.0, 0.0);
    double thr = 0.05 * A[1];
    double t_s = D[0] * asin(thr / A[0]) / M_PI;
    double t_e = S[1] + D[1] - D[1] * asin(0.05) / M_PI;
    /* the gap below the threshold between the humps: 7 ms, under 10 */
    double gap = (S[1] + D[1] * asin(0.05) / M_PI) - (D[0] - t_s);
    assert_true(gap > 0.005 && gap < CP_PULSE_HOLD);
    /* linear interpolation at a crossing of a sine: error below
     * T² max|a''| / (8 |a'|) = T² (pi / D) tan(theta) / 8 < 1e-8 s */
    assert_near(p.t_start, t_s, 2e-8);
    assert_near(p.t_end, t_e, 2e-8);
    assert_near(p.duration, t_e - t_s, 4e-8);
    /* the bump 15 ms after the end is an excursion left out */
    assert_int_equal(p.n_later, 1);
    assert_near(p.t_later, S[2] + D[2] * asin(thr / A[2]) / M_PI, T);
    assert_rel(p.later_peak, A[2], 1e-3);
    assert_int_equal(p.n_warn, 1);
    assert_non_null(strstr(p.warn[0], "not counted in the pulse"));
    /* Δv at the end: the two humps' areas less the main hump's tail past
     * the end, (A D / pi)(1 - cos(pi (D - x)/D)) with x = D asin(q)/pi:
     * (A D / pi)(1 - sqrt(1 - q²)) */
    double area0 = 2 * A[0] * D[0] / M_PI, area1 = 2 * A[1] * D[1] / M_PI;
    double tail = A[1] * D[1] / M_PI * (1 - sqrt(1 - 0.05 * 0.05));
    assert_rel(p.dv_end, area0 + area1 - tail, 1e-5);
    cp_pulse_free(&p);
    cp_trace_free(&t);
}

/* An unfiltered output full of 400 Hz ringing (half the pulse's amplitude,
 * under the pulse's own envelope, so its spectrum lies within 1/(2D) of
 * 400 Hz): its start and end are found on a CFC 60 copy, where the
 * ringing is all but gone, and the output is flagged. The expected times
 * are those of the clean half-sine filtered at CFC 60 (cp_j211_filter,
 * tested against its closed form elsewhere), within what the ringing the
 * filter lets through can move them: its amplitude r = 0.5 A G(400 Hz -
 * 1/(2D)), G the closed-form gain, over the slope A pi / D at the
 * crossing, twice over for safety. */
static void noisy_unfiltered_output(void **state)
{
    (void)state;
    const double A = 5.0 * GN, D = 0.1, T = 1e-4, fr = 400.0;
    const size_t n = 3500;
    cp_trace t;
    half_sine(&t, A, D, 0.0, -0.05, T, n, 0.0);
    double *clean = malloc(n * sizeof *clean), *cf = malloc(n * sizeof *cf);
    assert_non_null(clean);
    assert_non_null(cf);
    memcpy(clean, t.a, n * sizeof *clean);
    for (size_t i = 0; i < n; i++) {
        double tt = -0.05 + (double)i * T;
        if (tt >= 0.0 && tt <= D)
            t.a[i] += 0.5 * A * sin(M_PI * tt / D) * sin(2 * M_PI * fr * tt);
    }
    assert_int_equal(cp_j211_filter(clean, cf, n, T, 60, CP_J211_SAE, CP_ENDS_REFLECT, NULL),
                     CP_OK);
    size_t ipk = 0;
    for (size_t i = 0; i < n; i++)
        if (fabs(cf[i]) > fabs(cf[ipk]))
            ipk = i;
    double thr = 0.05 * fabs(cf[ipk]), want_s = 0, want_e = 0;
    for (size_t i = ipk; i > 0; i--)
        if (cf[i - 1] < thr) {
            want_s = -0.05 + (double)(i - 1) * T + T * (thr - cf[i - 1]) / (cf[i] - cf[i - 1]);
            break;
        }
    for (size_t i = ipk; i + 1 < n; i++)
        if (cf[i + 1] < thr) {
            want_e = -0.05 + (double)i * T + T * (cf[i] - thr) / (cf[i] - cf[i + 1]);
            break;
        }
    double wa = tan(2 * M_PI * 60 * 2.0775 * T / 2);
    double G = 1.0 / (1.0 + pow(tan(M_PI * (fr - 0.5 / D) * T) / wa, 4));
    double tol = 2.0 * 0.5 * A * G / (A * M_PI / D) + 1e-7;
    cp_pulse_opts o;
    cp_pulse_opts_default(&o);
    o.cfc = 0;
    cp_pulse p;
    cp_pulse_init(&p);
    cp_error err;
    assert_int_equal(cp_pulse_make(&t, &o, &p, &err), CP_OK);
    assert_near(p.t_start, want_s, tol);
    assert_near(p.t_end, want_e, tol);
    assert_near(p.detect_cfc, 60.0, 0.0);
    /* the output's own peak is the ringing's too, and it is said so */
    assert_true(fabs(p.peak_accel) > 1.2 * A);
    assert_true(p.n_warn >= 1);
    assert_non_null(strstr(p.warn[0], "unfiltered"));
    assert_non_null(strstr(p.warn[0], "CFC 60"));
    free(clean);
    free(cf);
    cp_pulse_free(&p);
    cp_trace_free(&t);
}

/* One car against a rigid barrier at rest: a half-sine force F0 on the
 * striking car (a2 = -F0/m2 sin(pi t / D)). Closing stops where
 * v20 = (F0 D / (pi m2))(1 - cos(pi t / D)); the force returns to zero at
 * D; there e = -(v20 - 2 F0 D / (pi m2)) / v20 and the impulse 2 F0 D / pi. */
static void barrier_pair(void **state)
{
    (void)state;
    const double m2 = 1500, D = 0.1, T = 1e-4, v20 = 10.0;
    const double F0 = 13.0 * M_PI * m2 / (2 * D); /* Δv2 = -13 m/s: rebound 3 m/s */
    cp_trace t2;
    half_sine(&t2, -F0 / m2, D, 0.0, -0.02, T, 1500, 0.0);
    cp_pulse_opts o;
    cp_pulse_opts_default(&o);
    o.cfc = 0;
    cp_pulse p2;
    cp_pulse_init(&p2);
    assert_int_equal(cp_pulse_make(&t2, &o, &p2, NULL), CP_OK);
    cp_pulse_pair pr;
    cp_error err;
    /* the barrier's mass does not enter: 30 t or none */
    assert_int_equal(cp_pulse_pair_make(NULL, &p2, 0.0, m2, 0.0, v20, &pr, &err), CP_OK);
    assert_int_equal(pr.barrier, 1);
    assert_int_equal(pr.ended, 1);
    /* the sampled force is still positive at D (sin pi rounds to 1e-16), so
     * its zero is found in the interval after: within one and a half samples */
    assert_near(pr.dt, D, 1.5 * T);
    double P = 2 * F0 * D / M_PI;
    assert_rel(pr.dv2, -P / m2, 1e-6);
    assert_near(pr.dv1, 0.0, 0.0);
    assert_rel(pr.e, -(v20 - P / m2) / v20, 1e-5);
    assert_rel(pr.e, 0.3, 1e-5);
    assert_rel(pr.impulse, P, 1e-6);
    assert_true(isnan(pr.balance));
    assert_near(pr.t_closed, D / M_PI * acos(1 - v20 * M_PI * m2 / (F0 * D)), 2 * T);
    /* a barrier is at rest */
    assert_int_equal(cp_pulse_pair_make(NULL, &p2, 0.0, m2, 0.5, v20, &pr, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "rigid barrier is at rest"));
    assert_int_equal(cp_pulse_pair_make(NULL, NULL, 1.0, m2, 0.0, v20, &pr, &err), CP_ERR_INPUT);
    cp_pulse_free(&p2);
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
        cmocka_unit_test(gaps_and_later_excursions),
        cmocka_unit_test(noisy_unfiltered_output),
        cmocka_unit_test(barrier_pair),
        cmocka_unit_test(spectrum_half_sine),
        cmocka_unit_test(sample_count_that_overflows),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
