/* test_engine_montecarlo.c — distributions, their random streams and the
 * Monte Carlo engine (uncertainty.h, montecarlo.h).
 *
 * Expected values come from closed forms: the moments and quantiles of
 * each distribution (standard normal quantiles to 16 digits, erf from the
 * C library for the truncated normal), the sampling error of a mean, a
 * variance and a quantile (sd / sqrt(n), sd^2 sqrt(2 / n),
 * sqrt(p (1 - p) / n) / f(x_p)) with a 5-sigma margin, and the
 * Hunt-Crossley restitution of MODEL.md solved here by bisection, through
 * which Δv1 = m2 (1 + e) (v2 - v1) / (m1 + m2) is a rising function of v2.
 */
#include "support/testutil.h"
#include "support/enginetest.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "crashpulse/montecarlo.h"
#include "crashpulse/uncertainty.h"

#define N_DRAW 200000
#define Z95 1.6448536269514722 /* standard normal quantile at 0.95 */
#define Z75 0.6744897501960817 /* at 0.75 */

static double phi(double z) { return exp(-0.5 * z * z) / sqrt(2.0 * M_PI); }
static double Phi(double z) { return 0.5 * (1.0 + erf(z / sqrt(2.0))); }

static cp_unc_spec one_input(cp_unc_key key, cp_dist d)
{
    cp_unc_spec u;
    memset(&u, 0, sizeof u);
    u.samples = N_DRAW;
    u.seed = 12345;
    u.n = 1;
    u.in[0].key = key;
    u.in[0].dist = d;
    cp_error err;
    if (cp_dist_prepare(&u.in[0].dist, &err) != CP_OK)
        print_error("%s\n", err.msg);
    assert_int_equal(cp_dist_prepare(&u.in[0].dist, &err), CP_OK);
    return u;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* n draws of u's input (sample i uses stream i), sorted; mean and sd too. */
static double *draws(const cp_unc_spec *u, size_t n, double *mean, double *sd)
{
    double *v = malloc(n * sizeof *v);
    assert_non_null(v);
    double s = 0.0, ss = 0.0;
    for (size_t i = 0; i < n; i++) {
        cp_unc_draw(u, i, 0, &v[i]);
        s += v[i];
    }
    *mean = s / (double)n;
    for (size_t i = 0; i < n; i++)
        ss += (v[i] - *mean) * (v[i] - *mean);
    *sd = sqrt(ss / (double)(n - 1));
    qsort(v, n, sizeof *v, cmp);
    return v;
}

/* The sample p-quantile (type 7) of sorted v. */
static double quantile(const double *v, size_t n, double p)
{
    double h = (double)(n - 1) * p;
    size_t lo = (size_t)floor(h);
    if (lo + 1 >= n)
        return v[n - 1];
    return v[lo] + (h - (double)lo) * (v[lo + 1] - v[lo]);
}

/* Sample moments and quantiles within 5 standard errors of the closed forms. */
static void check(const cp_unc_spec *u, double mean, double sd, const double *p,
                  const double *xp, const double *fp, int np)
{
    double m, s;
    double *v = draws(u, N_DRAW, &m, &s);
    double n = (double)N_DRAW;
    assert_near(m, mean, 5.0 * sd / sqrt(n));
    assert_near(s, sd, 5.0 * sd * sqrt(0.5 / n) * 1.5); /* kurtosis margin */
    for (int k = 0; k < np; k++)
        assert_near(quantile(v, N_DRAW, p[k]), xp[k], 5.0 * sqrt(p[k] * (1 - p[k]) / n) / fp[k]);
    free(v);
}

static void normal_moments_and_quantiles(void **state)
{
    (void)state;
    double mu = 1.08, sig = 0.05;
    cp_unc_spec u = one_input(CP_UNC_STRIKING_SPEED, (cp_dist){.kind = CP_DIST_NORMAL, .p = {mu, sig}});
    const double p[3] = {0.05, 0.5, 0.75};
    const double xp[3] = {mu - Z95 * sig, mu, mu + Z75 * sig};
    const double fp[3] = {phi(Z95) / sig, phi(0) / sig, phi(Z75) / sig};
    check(&u, mu, sig, p, xp, fp, 3);
    /* the quantile function itself, exactly */
    assert_near(cp_dist_quantile(&u.in[0].dist, 0.95), mu + Z95 * sig, 1e-12);
    assert_near(cp_dist_quantile(&u.in[0].dist, 0.5), mu, 1e-14);
}

static void uniform_triangular_lognormal(void **state)
{
    (void)state;
    /* uniform(0.3, 0.4): mean 0.35, sd 0.1/sqrt(12), x_p = lo + p (hi - lo), f = 10 */
    cp_unc_spec u = one_input(CP_UNC_STRUCK_BRAKE, (cp_dist){.kind = CP_DIST_UNIFORM, .p = {0.3, 0.4}});
    const double p[3] = {0.05, 0.5, 0.95};
    const double xu[3] = {0.305, 0.35, 0.395}, fu[3] = {10, 10, 10};
    check(&u, 0.35, 0.1 / sqrt(12.0), p, xu, fu, 3);

    /* triangular(60, 73, 90) kN/m: mean (a+b+c)/3, variance (a²+b²+c²-ab-ac-bc)/18;
     * below the mode F(x) = (x-a)²/((b-a)(c-a)), f(x) = 2(x-a)/((b-a)(c-a)) */
    double a = 60e3, c = 73e3, b = 90e3;
    u = one_input(CP_UNC_CONTACT_K, (cp_dist){.kind = CP_DIST_TRIANGULAR, .p = {a, c, b}});
    double var = (a * a + b * b + c * c - a * b - a * c - b * c) / 18.0;
    double x05 = a + sqrt(0.05 * (b - a) * (c - a));
    double x95 = b - sqrt(0.05 * (b - a) * (b - c));
    double xm = (c - a) / (b - a) >= 0.5 ? a + sqrt(0.5 * (b - a) * (c - a))
                                         : b - sqrt(0.5 * (b - a) * (b - c));
    double ft[3] = {2 * (x05 - a) / ((b - a) * (c - a)), 2 * (b - xm) / ((b - a) * (b - c)),
                    2 * (b - x95) / ((b - a) * (b - c))};
    const double xt[3] = {x05, xm, x95};
    check(&u, (a + b + c) / 3.0, sqrt(var), p, xt, ft, 3);

    /* lognormal(median 1287, factor 1.02): sigma = ln 1.02, mean m exp(s²/2),
     * sd mean sqrt(exp(s²) - 1), x_0.95 = m f^z95, f(x) = phi(z) / (x s) */
    double med = 1287.0, s = log(1.02);
    u = one_input(CP_UNC_STRUCK_MASS, (cp_dist){.kind = CP_DIST_LOGNORMAL, .p = {med, 1.02}});
    double mean = med * exp(0.5 * s * s);
    const double xl[3] = {med * pow(1.02, -Z95), med, med * pow(1.02, Z95)};
    const double fl[3] = {phi(Z95) / (xl[0] * s), phi(0) / (med * s), phi(Z95) / (xl[2] * s)};
    check(&u, mean, mean * sqrt(exp(s * s) - 1.0), p, xl, fl, 3);
}

static void truncation_honoured(void **state)
{
    (void)state;
    /* normal(0, 1) in [-1, 2]: mean (phi(-1) - phi(2)) / (Phi(2) - Phi(-1)) */
    cp_unc_spec u = one_input(CP_UNC_CONTACT_D,
                              (cp_dist){.kind = CP_DIST_NORMAL, .p = {0, 1}, .truncated = 1,
                                        .lo = -1, .hi = 2});
    double Z = Phi(2) - Phi(-1);
    double mean = (phi(-1) - phi(2)) / Z;
    double var = 1.0 + (-1.0 * phi(-1) - 2.0 * phi(2)) / Z - mean * mean;
    double m, sd;
    double *v = draws(&u, N_DRAW, &m, &sd);
    assert_true(v[0] >= -1.0 && v[N_DRAW - 1] <= 2.0);
    assert_near(m, mean, 5.0 * sqrt(var / N_DRAW));
    assert_near(sd, sqrt(var), 5.0 * sqrt(var) * sqrt(1.0 / N_DRAW) * 1.5);
    /* the median of the truncated distribution: Phi(x) = Phi(-1) + Z / 2 */
    double lo = -1, hi = 2, want = Phi(-1) + 0.5 * Z;
    for (int it = 0; it < 200; it++) {
        double mid = 0.5 * (lo + hi);
        if (Phi(mid) < want)
            lo = mid;
        else
            hi = mid;
    }
    assert_near(cp_dist_quantile(&u.in[0].dist, 0.5), 0.5 * (lo + hi), 1e-9);
    free(v);

    /* a range far in the upper tail keeps its precision: normal(0, 1) in
     * [4, 5], whose median solves Q(x) = (Q(4) + Q(5)) / 2 (Q by erfc) */
    u = one_input(CP_UNC_CONTACT_D, (cp_dist){.kind = CP_DIST_NORMAL, .p = {0, 1},
                                              .truncated = 1, .lo = 4, .hi = 5});
    for (int i = 0; i < 1000; i++) {
        double x;
        cp_unc_draw(&u, (uint64_t)i, 0, &x);
        assert_true(x >= 4.0 && x <= 5.0);
    }
    double qwant = 0.25 * (erfc(4.0 / sqrt(2.0)) + erfc(5.0 / sqrt(2.0)));
    lo = 4;
    hi = 5;
    for (int it = 0; it < 200; it++) {
        double mid = 0.5 * (lo + hi);
        if (0.5 * erfc(mid / sqrt(2.0)) > qwant)
            lo = mid;
        else
            hi = mid;
    }
    assert_near(cp_dist_quantile(&u.in[0].dist, 0.5), 0.5 * (lo + hi), 1e-9);
    /* a range with next to no probability is refused (a unit slip, say) */
    cp_dist far = {.kind = CP_DIST_NORMAL, .p = {0, 1}, .truncated = 1, .lo = 6, .hi = 7};
    cp_error err;
    assert_int_equal(cp_dist_prepare(&far, &err), CP_ERR_INPUT);

    /* fixed() and triangular truncated */
    u = one_input(CP_UNC_STRUCK_BRAKE, (cp_dist){.kind = CP_DIST_FIXED, .p = {0.35}});
    double x;
    cp_unc_draw(&u, 77, 0, &x);
    assert_true(x == 0.35);
    u = one_input(CP_UNC_CONTACT_K, (cp_dist){.kind = CP_DIST_TRIANGULAR, .p = {0, 1, 2},
                                              .truncated = 1, .lo = 0.5, .hi = 1.0});
    for (int i = 0; i < 1000; i++) {
        cp_unc_draw(&u, (uint64_t)i, 0, &x);
        assert_true(x >= 0.5 && x <= 1.0);
    }
}

static void bad_distributions(void **state)
{
    (void)state;
    cp_error err;
    cp_dist d = {.kind = CP_DIST_NORMAL, .p = {1, 0}};
    assert_int_equal(cp_dist_prepare(&d, &err), CP_ERR_INPUT);
    d = (cp_dist){.kind = CP_DIST_NORMAL, .p = {1, -1}};
    assert_int_equal(cp_dist_prepare(&d, &err), CP_ERR_INPUT);
    d = (cp_dist){.kind = CP_DIST_UNIFORM, .p = {2, 1}};
    assert_int_equal(cp_dist_prepare(&d, &err), CP_ERR_INPUT);
    d = (cp_dist){.kind = CP_DIST_TRIANGULAR, .p = {0, 3, 2}};
    assert_int_equal(cp_dist_prepare(&d, &err), CP_ERR_INPUT);
    d = (cp_dist){.kind = CP_DIST_LOGNORMAL, .p = {1, 1}};
    assert_int_equal(cp_dist_prepare(&d, &err), CP_ERR_INPUT);
    /* empty truncation: outside a uniform's support, reversed, or no mass */
    d = (cp_dist){.kind = CP_DIST_UNIFORM, .p = {0.3, 0.4}, .truncated = 1, .lo = 0.5, .hi = 0.6};
    assert_int_equal(cp_dist_prepare(&d, &err), CP_ERR_INPUT);
    d = (cp_dist){.kind = CP_DIST_NORMAL, .p = {0, 1}, .truncated = 1, .lo = 2, .hi = 1};
    assert_int_equal(cp_dist_prepare(&d, &err), CP_ERR_INPUT);
    d = (cp_dist){.kind = CP_DIST_NORMAL, .p = {1287, 20}, .truncated = 1, .lo = 12000, .hi = 14000};
    assert_int_equal(cp_dist_prepare(&d, &err), CP_ERR_INPUT);
    d = (cp_dist){.kind = CP_DIST_FIXED, .p = {3}, .truncated = 1, .lo = 0, .hi = 1};
    assert_int_equal(cp_dist_prepare(&d, &err), CP_ERR_INPUT);
}

static void streams_depend_on_seed_and_index_only(void **state)
{
    (void)state;
    /* the same (seed, sample, slot) whatever was drawn before */
    double a = cp_unc_uniform(7, 123456, 2);
    for (int i = 0; i < 100; i++)
        (void)cp_unc_uniform(7, (uint64_t)i, 0);
    assert_true(cp_unc_uniform(7, 123456, 2) == a);
    assert_true(cp_unc_uniform(8, 123456, 2) != a);
    assert_true(cp_unc_uniform(7, 123457, 2) != a);
    assert_true(cp_unc_uniform(7, 123456, 3) != a);
    /* uniform on (0, 1): mean 1/2, variance 1/12; neighbouring samples and
     * slots uncorrelated (|r| < 5 / sqrt(n)) */
    double s = 0, ss = 0, sab = 0, sac = 0;
    const int n = N_DRAW;
    for (int i = 0; i < n; i++) {
        double x = cp_unc_uniform(1, (uint64_t)i, 0), y = cp_unc_uniform(1, (uint64_t)i + 1, 0);
        double z = cp_unc_uniform(1, (uint64_t)i, 1);
        assert_true(x > 0.0 && x < 1.0);
        s += x;
        ss += (x - 0.5) * (x - 0.5);
        sab += (x - 0.5) * (y - 0.5);
        sac += (x - 0.5) * (z - 0.5);
    }
    assert_near(s / n, 0.5, 5.0 * sqrt(1.0 / 12.0 / n));
    assert_near(ss / n, 1.0 / 12.0, 5.0 * sqrt(1.0 / 180.0 / n));
    assert_near(sab / n * 12.0, 0.0, 5.0 / sqrt(n));
    assert_near(sac / n * 12.0, 0.0, 5.0 / sqrt(n));
}

/* ---- the Hunt-Crossley map ------------------------------------------------------------ */

/* e of (1 + xi) = (1 - e xi) exp((1 + e) xi), by bisection on [0, 1]. */
static double hc_e(double xi)
{
    double lo = 0.0, hi = 1.0;
    for (int it = 0; it < 200; it++) {
        double e = 0.5 * (lo + hi);
        double g = (1.0 - e * xi) * exp((1.0 + e) * xi) - (1.0 + xi);
        if (g > 0.0)
            lo = e;
        else
            hi = e;
    }
    return 0.5 * (lo + hi);
}

#define HC_M1 1287.0
#define HC_M2 1637.0
#define HC_K 73000.0
#define HC_CD 20000.0

static double hc_dv1(double v2)
{
    double e = hc_e(HC_CD * v2 / HC_K);
    return HC_M2 * (1.0 + e) * v2 / (HC_M1 + HC_M2);
}

static cp_case hc_case(void)
{
    cp_case c;
    cp_case_default(&c);
    c.struck.mass = HC_M1;
    c.striking.mass = HC_M2;
    c.struck.speed = 0.0;
    c.contact.k = HC_K;
    c.contact.cd = HC_CD;
    c.contact.a = c.contact.b = c.contact.c = 1.0;
    c.contact.d = 0.0;
    c.struck.brake = c.striking.brake = 0.0;
    return c;
}

static void hunt_crossley_percentiles(void **state)
{
    (void)state;
    cp_case c = hc_case();
    const double mu = 1.5, sig = 0.3;
    cp_unc_spec u = one_input(CP_UNC_STRIKING_SPEED,
                              (cp_dist){.kind = CP_DIST_NORMAL, .p = {mu, sig}, .truncated = 1,
                                        .lo = 0.3, .hi = 2.7});
    u.samples = 4000;
    u.seed = 99;
    cp_mc_samples s;
    cp_error err;
    assert_int_equal(cp_mc_samples_alloc(&s, 1, 0, (size_t)u.samples, 0, &err), CP_OK);
    cp_mc_opts o;
    cp_mc_opts_default(&o);
    o.threads = 2;
    assert_int_equal(cp_mc_run(&c, &u, &o, &s, &err), CP_OK);
    cp_mc_summary *sum = NULL;
    assert_int_equal(cp_mc_summarize(&s, &sum, &err), CP_OK);
    assert_int_equal(sum->n_ok, (size_t)u.samples);

    /* each sample is the closed form at its own speed */
    for (size_t i = 0; i < s.count; i += 97)
        assert_rel(s.out[i * CP_MC_NOUT + CP_MC_DV1], hc_dv1(s.in[i]), 1e-6);
    /* a rising map: Spearman's rho of v2 with dv1 is 1 */
    assert_near(sum->spearman[0][CP_MC_DV1], 1.0, 1e-12);
    assert_near(sum->spearman[0][CP_MC_DV2], -1.0, 1e-12);

    /* each percentile of dv1 is the map at that percentile of v2, within
     * the percentile's sampling error sqrt(p(1-p)/n)/f(v_p) carried
     * through the map's slope */
    const double n = (double)u.samples, Z = Phi((2.7 - mu) / sig) - Phi((0.3 - mu) / sig);
    for (int k = 0; k < CP_MC_NPCT; k++) {
        double p = cp_mc_percentiles[k] / 100.0;
        double vp = cp_dist_quantile(&u.in[0].dist, p);
        double f = phi((vp - mu) / sig) / (sig * Z);
        double h = 1e-4, slope = (hc_dv1(vp + h) - hc_dv1(vp - h)) / (2 * h);
        double se = sqrt(p * (1 - p) / n) / f * slope;
        assert_near(sum->out[CP_MC_DV1].p[k], hc_dv1(vp), 5.0 * se + 1e-6);
    }
    /* and the summary's percentiles are the order statistics interpolated (type 7) */
    double *v = malloc(s.count * sizeof *v);
    assert_non_null(v);
    for (size_t i = 0; i < s.count; i++)
        v[i] = s.out[i * CP_MC_NOUT + CP_MC_DV1];
    qsort(v, s.count, sizeof *v, cmp);
    for (int k = 0; k < CP_MC_NPCT; k++)
        assert_near(sum->out[CP_MC_DV1].p[k], quantile(v, s.count, cp_mc_percentiles[k] / 100.0),
                    1e-15);
    free(v);

    /* tornado: the map at the input's 5th and 95th percentiles */
    cp_mc_tornado t;
    assert_int_equal(cp_mc_tornado_run(&c, &u, &t, &err), CP_OK);
    assert_rel(t.lo[0][CP_MC_DV1], hc_dv1(cp_dist_quantile(&u.in[0].dist, 0.05)), 1e-6);
    assert_rel(t.hi[0][CP_MC_DV1], hc_dv1(cp_dist_quantile(&u.in[0].dist, 0.95)), 1e-6);
    assert_rel(t.base[CP_MC_DV1], hc_dv1(cp_dist_quantile(&u.in[0].dist, 0.5)), 1e-6);
    cp_mc_summary_free(sum);
    cp_mc_samples_free(&s);
}

static void same_samples_any_threads_and_split(void **state)
{
    (void)state;
    cp_case c = hc_case();
    c.struck.brake = 0.3; /* some runs end at rest, some rebound */
    cp_unc_spec u;
    memset(&u, 0, sizeof u);
    u.samples = 600;
    u.seed = 5;
    u.n = 2;
    u.in[0].key = CP_UNC_STRIKING_SPEED;
    u.in[0].dist = (cp_dist){.kind = CP_DIST_UNIFORM, .p = {0.8, 1.6}};
    u.in[1].key = CP_UNC_STRUCK_BRAKE;
    u.in[1].dist = (cp_dist){.kind = CP_DIST_UNIFORM, .p = {0.0, 0.5}};
    cp_error err;
    for (size_t i = 0; i < u.n; i++)
        assert_int_equal(cp_dist_prepare(&u.in[i].dist, &err), CP_OK);
    cp_mc_samples s[3];
    for (int t = 0; t < 3; t++) {
        assert_int_equal(cp_mc_samples_alloc(&s[t], 2, 0, 600, 1, &err), CP_OK);
        cp_mc_opts o;
        cp_mc_opts_default(&o);
        o.threads = t + 1;
        assert_int_equal(cp_mc_run(&c, &u, &o, &s[t], &err), CP_OK);
    }
    /* split in three ranges and joined */
    cp_mc_samples a, b, d;
    assert_int_equal(cp_mc_samples_alloc(&a, 2, 0, 250, 1, &err), CP_OK);
    assert_int_equal(cp_mc_samples_alloc(&b, 2, 250, 1, 1, &err), CP_OK);
    assert_int_equal(cp_mc_samples_alloc(&d, 2, 251, 349, 1, &err), CP_OK);
    cp_mc_opts o;
    cp_mc_opts_default(&o);
    assert_int_equal(cp_mc_run(&c, &u, &o, &a, &err), CP_OK);
    assert_int_equal(cp_mc_run(&c, &u, &o, &b, &err), CP_OK);
    assert_int_equal(cp_mc_run(&c, &u, &o, &d, &err), CP_OK);
    assert_int_equal(cp_mc_samples_join(&a, &b, &err), CP_OK);
    assert_int_equal(cp_mc_samples_join(&a, &d, &err), CP_OK);
    cp_mc_samples *all[4] = {&s[0], &s[1], &s[2], &a};
    for (int t = 1; t < 4; t++) {
        assert_memory_equal(all[t]->in, s[0].in, 600 * 2 * sizeof(double));
        assert_memory_equal(all[t]->out, s[0].out, 600 * CP_MC_NOUT * sizeof(double));
        assert_memory_equal(all[t]->fail, s[0].fail, 600);
        assert_memory_equal(all[t]->sob, s[0].sob, 600 * 3 * CP_MC_NOUT * sizeof(double));
    }
    /* the Sobol indices of v2 and f1 for dv1_peak lie in [0, 1] up to their
     * sampling error and add up to at most 1 (first order only) */
    cp_mc_summary *sum = NULL;
    assert_int_equal(cp_mc_summarize(&s[0], &sum, &err), CP_OK);
    assert_true(sum->have_sobol && sum->sobol_n > 500);
    double s0 = sum->sobol[0][CP_MC_DV1_PEAK], s1 = sum->sobol[1][CP_MC_DV1_PEAK];
    assert_true(s0 > -0.15 && s0 < 1.15 && s1 > -0.15 && s1 < 1.15);
    assert_true(s0 + s1 < 1.2);
    cp_mc_summary_free(sum);
    for (int t = 0; t < 3; t++)
        cp_mc_samples_free(&s[t]);
    cp_mc_samples_free(&a);
    cp_mc_samples_free(&b);
    cp_mc_samples_free(&d);
}

static void sobol_of_an_additive_model(void **state)
{
    (void)state;
    /* Without braking and d = 0, a = b = c = 1, e depends on cd v2 / k
     * only; dv1 = m2 (1 + e) v2 / (m1 + m2). With cd fixed tiny, e ~ 1
     * and dv1 ~ 2 m2 v2 / (m1 + m2): linear in v2, independent of k.
     * So S(v2) ~ 1 and S(k) ~ 0. */
    cp_case c = hc_case();
    c.contact.cd = 1.0;
    cp_unc_spec u;
    memset(&u, 0, sizeof u);
    u.samples = 2000;
    u.seed = 3;
    u.n = 2;
    u.in[0].key = CP_UNC_STRIKING_SPEED;
    u.in[0].dist = (cp_dist){.kind = CP_DIST_UNIFORM, .p = {0.5, 2.0}};
    u.in[1].key = CP_UNC_CONTACT_K;
    u.in[1].dist = (cp_dist){.kind = CP_DIST_UNIFORM, .p = {50e3, 100e3}};
    cp_error err;
    for (size_t i = 0; i < u.n; i++)
        assert_int_equal(cp_dist_prepare(&u.in[i].dist, &err), CP_OK);
    cp_mc_samples s;
    assert_int_equal(cp_mc_samples_alloc(&s, 2, 0, 2000, 1, &err), CP_OK);
    cp_mc_opts o;
    cp_mc_opts_default(&o);
    o.threads = 2;
    assert_int_equal(cp_mc_run(&c, &u, &o, &s, &err), CP_OK);
    cp_mc_summary *sum = NULL;
    assert_int_equal(cp_mc_summarize(&s, &sum, &err), CP_OK);
    assert_near(sum->sobol[0][CP_MC_DV1], 1.0, 0.05);
    assert_near(sum->sobol[1][CP_MC_DV1], 0.0, 0.05);
    cp_mc_summary_free(sum);
    cp_mc_samples_free(&s);
}

/* Target mode as in templates/brach2003-uncertainty.ini: dt from the
 * scatter of the paper's Fig 2 (normal 0.133 s, sd 0.031 s, kept within
 * 0.08-0.30 s), e uniform in 0.2-0.6; the distributions prepared. */
static cp_unc_spec target_spec(long samples, unsigned long long seed)
{
    cp_unc_spec u;
    memset(&u, 0, sizeof u);
    u.samples = samples;
    u.seed = seed;
    u.n = 2;
    u.target_mode = 1;
    u.in[0].key = CP_UNC_TARGET_DT;
    u.in[0].dist = (cp_dist){.kind = CP_DIST_NORMAL, .p = {0.133, 0.031}, .truncated = 1,
                             .lo = 0.08, .hi = 0.3};
    u.in[1].key = CP_UNC_TARGET_E;
    u.in[1].dist = (cp_dist){.kind = CP_DIST_UNIFORM, .p = {0.2, 0.6}};
    cp_error err;
    for (size_t i = 0; i < u.n; i++)
        assert_int_equal(cp_dist_prepare(&u.in[i].dist, &err), CP_OK);
    return u;
}

static void target_mode_and_failures(void **state)
{
    (void)state;
    cp_case c = hc_case();
    c.contact.d = 3.0;
    cp_unc_spec u = target_spec(120, 11);
    cp_error err;
    cp_mc_samples s;
    assert_int_equal(cp_mc_samples_alloc(&s, 2, 0, 120, 0, &err), CP_OK);
    cp_mc_opts o;
    cp_mc_opts_default(&o);
    o.threads = 2;
    assert_int_equal(cp_mc_run(&c, &u, &o, &s, &err), CP_OK);
    /* every sample's run has its drawn targets */
    for (size_t i = 0; i < s.count; i++) {
        assert_int_equal(s.fail[i], CP_MC_OK);
        assert_rel(s.out[i * CP_MC_NOUT + CP_MC_DT], s.in[i * 2], 1e-6);
        assert_near(s.out[i * CP_MC_NOUT + CP_MC_E], s.in[i * 2 + 1], 1e-6);
    }
    cp_mc_samples_free(&s);

    /* drawn speeds at or below the struck car's: counted as invalid input,
     * about a third of uniform(-0.5, 1) */
    cp_case p = hc_case();
    cp_unc_spec v;
    memset(&v, 0, sizeof v);
    v.samples = 900;
    v.seed = 4;
    v.n = 1;
    v.in[0].key = CP_UNC_STRIKING_SPEED;
    v.in[0].dist = (cp_dist){.kind = CP_DIST_UNIFORM, .p = {-0.5, 1.0}};
    assert_int_equal(cp_dist_prepare(&v.in[0].dist, &err), CP_OK);
    assert_int_equal(cp_mc_samples_alloc(&s, 1, 0, 900, 0, &err), CP_OK);
    assert_int_equal(cp_mc_run(&p, &v, &o, &s, &err), CP_OK);
    cp_mc_summary *sum = NULL;
    assert_int_equal(cp_mc_summarize(&s, &sum, &err), CP_OK);
    size_t want = 0;
    for (size_t i = 0; i < s.count; i++)
        want += s.in[i] <= 0.0;
    assert_int_equal(sum->failed[CP_MC_FAIL_INPUT], want);
    assert_int_equal(sum->n_ok + want, 900);
    assert_near((double)want / 900.0, 1.0 / 3.0, 5.0 * sqrt(2.0 / 9.0 / 900.0));
    /* statistics over the successful samples only */
    assert_int_equal(sum->out[CP_MC_DV1].n, sum->n_ok);
    assert_true(sum->out[CP_MC_DV1].p[0] > 0.0);
    cp_mc_summary_free(sum);
    cp_mc_samples_free(&s);
}


/* The braked scenario of templates/brach2003-uncertainty.ini: the struck
 * car braked (f1 = 0.35), k and cd fitted to drawn dt and e. */
static cp_unc_spec braked_targets(cp_case *c, long samples)
{
    *c = hc_case();
    c->contact.d = 3.0;
    c->struck.brake = 0.35;
    return target_spec(samples, 20031);
}

/* Whether vehicle v of run r was held at rest when its first contact
 * ended, from the run's events: the last of its stop, creep stop,
 * break-away and reversal events up to dt (held0: held from the start,
 * a braked car at rest at first contact). */
static int held_at_end(const cp_run *r, int v, int held0)
{
    int held = held0;
    for (size_t k = 0; k < r->n_events; k++) {
        const cp_event *e = &r->events[k];
        if (e->vehicle != v || e->t > r->dt)
            continue;
        if (e->kind == CP_EV_STOP || e->kind == CP_EV_CREEP_STOP)
            held = 1;
        else if (e->kind == CP_EV_BREAKAWAY || e->kind == CP_EV_REVERSE)
            held = 0;
    }
    return held;
}

/* Each sample says whether its bumpers met again, as the full run of the
 * same collision (followed to sim.end, independently of the early stop)
 * does, and how its first contact ended; the summary counts them. */
static void second_impacts_as_the_full_run(void **state)
{
    cp_solver *solver = *state;
    cp_case c;
    cp_unc_spec u = braked_targets(&c, 160);
    cp_error err;
    cp_mc_samples s;
    assert_int_equal(cp_mc_samples_alloc(&s, 2, 0, (size_t)u.samples, 0, &err), CP_OK);
    cp_mc_opts o;
    cp_mc_opts_default(&o);
    o.threads = 2;
    assert_int_equal(cp_mc_run(&c, &u, &o, &s, &err), CP_OK);
    size_t second = 0, rest = 0, ok = 0;
    cp_run r;
    cp_run_init(&r);
    for (size_t i = 0; i < s.count; i++) {
        if (s.fail[i] != CP_MC_OK) {
            assert_int_equal(s.info[i], 0);
            continue;
        }
        ok++;
        cp_case w = c;
        w.contact.k = s.out[i * CP_MC_NOUT + CP_MC_K];
        w.contact.cd = s.out[i * CP_MC_NOUT + CP_MC_CD];
        cp_test_simulate_ok(solver, &w, 0, &r);
        assert_rel(r.dt, s.out[i * CP_MC_NOUT + CP_MC_DT], 1e-12);
        assert_int_equal((s.info[i] & CP_MC_INFO_SECOND) != 0, r.second_impact != 0);
        assert_int_equal(s.info[i] & CP_MC_INFO_END_MASK, r.end_reason);
        assert_int_equal(s.info[i] & CP_MC_INFO_SECOND_UNKNOWN, 0);
        int held = held_at_end(&r, 1, w.struck.speed == 0.0);
        assert_int_equal((s.info[i] & CP_MC_INFO_REST1) != 0, held);
        assert_false(s.info[i] & CP_MC_INFO_REST2); /* the striking car is not braked */
        second += r.second_impact != 0;
        rest += held;
    }
    cp_run_free(&r);
    /* the scenario has both kinds in numbers: the test says something */
    assert_true(second > 10 && second < ok - 10);
    assert_true(rest > 10);
    cp_mc_summary *sum = NULL;
    assert_int_equal(cp_mc_summarize(&s, &sum, &err), CP_OK);
    assert_int_equal(sum->n_ok, ok);
    assert_int_equal(sum->n_second, second);
    assert_int_equal(sum->at_rest[0], rest);
    assert_int_equal(sum->n_rest, rest);
    assert_int_equal(sum->at_rest[1], 0);
    assert_int_equal(sum->ended[CP_END_FORCE] + sum->ended[CP_END_CRUSH] +
                         sum->ended[CP_END_REST], ok);
    /* the two kinds of dt: a contact that held the struck car at rest
     * lasts longer than any that separated with both cars moving */
    assert_true(sum->dt_rest[0] > sum->dt_moving[1]);
    assert_true(sum->e_rest[1] < sum->e_moving[0]);
    cp_mc_summary_free(sum);
    cp_mc_samples_free(&s);
}

/* Kinematics after separation, in closed form: with the struck car braked
 * and the striking car rolling freely, the struck car stops and the
 * striking car, if it still moves forward (V2 > 0), reaches it again; if
 * it does not (V2 <= 0), the gap only grows. Without braking both roll on
 * at V1 > V2 and never meet again. */
static void second_impacts_by_kinematics(void **state)
{
    (void)state;
    cp_case c = hc_case();
    c.contact.d = 3.0;
    c.struck.brake = 0.1;
    c.sim.t_end = 100.0; /* a slow striking car takes long to close the gap */
    /* heavier striking cars go on forward after the contact, lighter ones
     * roll back */
    cp_unc_spec u = one_input(CP_UNC_STRIKING_MASS, (cp_dist){.kind = CP_DIST_UNIFORM,
                                                               .p = {300.0, 3000.0}});
    u.samples = 300;
    cp_error err;
    cp_mc_samples s;
    assert_int_equal(cp_mc_samples_alloc(&s, 1, 0, (size_t)u.samples, 0, &err), CP_OK);
    cp_mc_opts o;
    cp_mc_opts_default(&o);
    assert_int_equal(cp_mc_run(&c, &u, &o, &s, &err), CP_OK);
    size_t forward = 0, back = 0;
    for (size_t i = 0; i < s.count; i++) {
        assert_int_equal(s.fail[i], CP_MC_OK);
        double V2 = c.striking.speed + s.out[i * CP_MC_NOUT + CP_MC_DV2];
        if ((s.info[i] & CP_MC_INFO_END_MASK) == CP_END_REST)
            continue; /* never separated */
        /* a striking car crawling at under 1 mm/s may need longer than
         * sim.end to close a gap of centimetres */
        if (V2 > 1e-3) {
            forward++;
            assert_true(s.info[i] & CP_MC_INFO_SECOND);
        } else if (V2 <= 0.0) {
            back++;
            assert_false(s.info[i] & CP_MC_INFO_SECOND);
        }
    }
    assert_true(forward > 20 && back > 20);
    cp_mc_samples_free(&s);

    c.struck.brake = 0.0;
    assert_int_equal(cp_mc_samples_alloc(&s, 1, 0, (size_t)u.samples, 0, &err), CP_OK);
    assert_int_equal(cp_mc_run(&c, &u, &o, &s, &err), CP_OK);
    cp_mc_summary *sum = NULL;
    assert_int_equal(cp_mc_summarize(&s, &sum, &err), CP_OK);
    assert_int_equal(sum->n_ok, s.count);
    assert_int_equal(sum->n_second, 0);
    assert_int_equal(sum->ended[CP_END_REST], 0);
    cp_mc_summary_free(sum);
    cp_mc_samples_free(&s);
}

/* Joining sample ranges whose sizes overflow a size_t is an error, never a
 * short allocation (the counts can come from shard files). */
static void join_refuses_sizes_that_overflow(void **state)
{
    (void)state;
    cp_error err;
    cp_mc_samples a, b;
    assert_int_equal(cp_mc_samples_alloc(&a, 2, 0, 4, 0, &err), CP_OK);
    memset(&b, 0, sizeof b); /* a range claiming a count no memory holds */
    b.n_in = 2;
    b.first = 4;
    b.count = SIZE_MAX / 16;
    assert_int_equal(cp_mc_samples_join(&a, &b, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "more than memory can be asked for"));
    assert_int_equal(a.count, 4); /* a is left whole */
    b.count = SIZE_MAX - 2;
    assert_int_equal(cp_mc_samples_join(&a, &b, &err), CP_ERR_INPUT);
    assert_int_equal(a.count, 4);
    cp_mc_samples_free(&a);
}

/* Tornado order: widest swing first; an input with no result at one end
 * ranks by the side that ran (|end - base|), one with none at all last. */
static void tornado_order_with_failed_ends(void **state)
{
    (void)state;
    cp_mc_tornado t;
    memset(&t, 0, sizeof t);
    t.n_in = 4;
    const int o = CP_MC_DV1_PEAK;
    t.base[o] = 1.0;
    t.lo[0][o] = 0.95; /* swing 0.1 */
    t.hi[0][o] = 1.05;
    t.lo_fail[1] = CP_MC_FAIL_INPUT; /* one side: 1.5 - 1.0 = 0.5 */
    t.hi[1][o] = 1.5;
    t.lo_fail[2] = t.hi_fail[2] = CP_MC_FAIL_SOLVER; /* nothing: last */
    t.lo[3][o] = 0.8; /* swing 0.3 */
    t.hi[3][o] = 1.1;
    assert_near(cp_mc_tornado_swing(&t, 0, o), 0.1, 1e-15);
    assert_near(cp_mc_tornado_swing(&t, 1, o), 0.5, 1e-15);
    assert_true(cp_mc_tornado_swing(&t, 2, o) < 0.0);
    size_t order[4];
    cp_mc_tornado_order(&t, o, order);
    assert_int_equal(order[0], 1);
    assert_int_equal(order[1], 3);
    assert_int_equal(order[2], 0);
    assert_int_equal(order[3], 2);
    /* without the base run a one-sided swing has no reference: last too,
     * in input order */
    t.base_fail = CP_MC_FAIL_SOLVER;
    cp_mc_tornado_order(&t, o, order);
    assert_int_equal(order[0], 3);
    assert_int_equal(order[1], 0);
    assert_int_equal(order[2], 1);
    assert_int_equal(order[3], 2);
}

/* Target mode without braking: each sample's k and cd are fitted to its
 * drawn dt and e, so Δv1 = m2 (1 + e) v2 / (m1 + m2) depends on targets.e
 * alone and the contact duration on targets.dt alone: their first- and
 * total-order indices are exactly 1 and 0. Δv1 has a mean some 12 times
 * its sd, where an estimator that does not centre the outputs is far off.
 * Each estimate must lie within 4 of its own standard errors of the truth
 * (plus 1e-4 for an index of 0: the fit meets its targets to about 1e-6,
 * so an output depends on the other target by that much), and the
 * standard errors must be small enough for that to mean something. */
static void sobol_indices_in_target_mode(void **state)
{
    (void)state;
    cp_case c = hc_case();
    c.contact.d = 3.0;
    cp_unc_spec u = target_spec(2000, 20031);
    cp_error err;
    cp_mc_samples s;
    assert_int_equal(cp_mc_samples_alloc(&s, 2, 0, (size_t)u.samples, 1, &err), CP_OK);
    cp_mc_opts o;
    cp_mc_opts_default(&o);
    o.threads = 2;
    assert_int_equal(cp_mc_run(&c, &u, &o, &s, &err), CP_OK);
    cp_mc_summary *sum = NULL;
    assert_int_equal(cp_mc_summarize(&s, &sum, &err), CP_OK);
    assert_true(sum->have_sobol && sum->sobol_n > 1900);
    const cp_mc_stat *dv1 = &sum->out[CP_MC_DV1];
    assert_true(dv1->mean > 10.0 * dv1->sd); /* the hard case */
    /* truth[input][k]: 0 targets.dt, 1 targets.e; k 0 dv1, 1 dt */
    const int outs[2] = {CP_MC_DV1, CP_MC_DT};
    const double truth[2][2] = {{0.0, 1.0}, {1.0, 0.0}};
    for (int k = 0; k < 2; k++)
        for (int i = 0; i < 2; i++) {
            int out = outs[k];
            double allow = truth[i][k] == 0.0 ? 1e-4 : 0.0;
            double s1 = sum->sobol[i][out], se1 = sum->sobol_se[i][out];
            double st = sum->sobol_total[i][out], set = sum->sobol_total_se[i][out];
            assert_true(isfinite(se1) && se1 < 0.05 && isfinite(set) && set < 0.05);
            if (!(fabs(s1 - truth[i][k]) <= 4.0 * se1 + allow) ||
                !(fabs(st - truth[i][k]) <= 4.0 * set + allow))
                print_error("input %d output %d: S = %g +- %g, ST = %g +- %g, truth %g\n", i,
                            out, s1, se1, st, set, truth[i][k]);
            assert_true(fabs(s1 - truth[i][k]) <= 4.0 * se1 + allow);
            assert_true(fabs(st - truth[i][k]) <= 4.0 * set + allow);
        }
    cp_mc_summary_free(sum);
    cp_mc_samples_free(&s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(normal_moments_and_quantiles),
        cmocka_unit_test(uniform_triangular_lognormal),
        cmocka_unit_test(truncation_honoured),
        cmocka_unit_test(bad_distributions),
        cmocka_unit_test(streams_depend_on_seed_and_index_only),
        cmocka_unit_test(hunt_crossley_percentiles),
        cmocka_unit_test(same_samples_any_threads_and_split),
        cmocka_unit_test(sobol_of_an_additive_model),
        cmocka_unit_test(sobol_indices_in_target_mode),
        cmocka_unit_test(target_mode_and_failures),
        cmocka_unit_test(second_impacts_as_the_full_run),
        cmocka_unit_test(second_impacts_by_kinematics),
        cmocka_unit_test(join_refuses_sizes_that_overflow),
        cmocka_unit_test(tornado_order_with_failed_ends),
    };
    return cmocka_run_group_tests(tests, cp_test_solver_setup, cp_test_solver_teardown);
}
