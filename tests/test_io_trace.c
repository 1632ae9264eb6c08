/* test_io_trace.c — measured traces (traceio.h, csvcols.h, tracefit.h).
 *
 *   - Traces made from the model itself (known k, c'_d, d): a pre-trigger
 *     segment, a bias, noise, 400 Hz ringing, written here as an NHTSA EV5
 *     test, an ISO-MME folder (CRLF, Latin-1) and a CSV (time in ms, one
 *     column in g, one in m/s²): the three give the same numbers, and the
 *     fit to them recovers k, c'_d, Δv and Δt.
 *   - The real NHTSA test 10146 (tests/data/nhtsa-10146, a 2018 Camry into
 *     a rigid barrier at 57.09 km/h): the header's counts and interval are
 *     honoured; each crossmember channel's Δv exceeds the impact speed by a
 *     plausible rebound, the four agree, peak and duration are physical.
 *   - The real ISO-MME channel header (tests/data/iso-mme-example) parses.
 *   - Bad files: each gives CP_ERR_INPUT naming file:line.
 */
#include "support/testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "crashpulse/caseio.h"
#include "crashpulse/csvcols.h"
#include "crashpulse/model.h"
#include "crashpulse/traceio.h"
#include "crashpulse/tracefit.h"

#define GN 9.80665
/* The fit's judgement limits as the README states them ("Fitting the
 * model to a measured pulse"); the header's constants must agree. */
#define DOC_RMS_MAX 0.10
#define DOC_PEAK_MAX 0.20
#define DOC_DURATION_MAX 0.20
#define DOC_DV_MAX 0.10
#define DOC_DT_MAX 0.20
#define DOC_E_MAX 0.10
#define T_S 1e-4   /* 10 kHz */
#define N_PRE 500  /* 0.05 s before contact */
#define N_ALL 4500 /* to 0.4 s */

static char dir[512];

static const char *path(const char *name)
{
    static char buf[4][1024];
    static int k;
    k = (k + 1) % 4;
    snprintf(buf[k], sizeof buf[k], "%s/%s", dir, name);
    return buf[k];
}

static void write_file(const char *p, const char *text)
{
    FILE *f = fopen(p, "wb");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

/* ---- the synthetic test ------------------------------------------------------ */

static const double K_TRUE = 73e3, CD_TRUE = 96e3;
static double a1s[N_ALL], a2s[N_ALL]; /* as written, in g */
static double dv1_true, dv2_true, dt_true, e_true;

/* The paper's unbraked test with the true law; accelerations on the grid. */
static void make_signals(void)
{
    cp_case c;
    cp_case_default(&c);
    c.contact.k = K_TRUE;
    c.contact.cd = CD_TRUE;
    c.sim.sample = T_S;
    c.sim.t_end = 0.36;
    cp_solver *s;
    assert_int_equal(cp_solver_new(&s, NULL), CP_OK);
    cp_run r;
    cp_run_init(&r);
    assert_int_equal(cp_simulate(s, &c, CP_SIM_HISTORY, &r, NULL), CP_OK);
    dv1_true = r.dv1;
    dv2_true = r.dv2;
    dt_true = r.dt;
    e_true = r.e;
    const cp_history *h = &r.hist;
    size_t j = 0;
    unsigned seed = 2024;
    for (size_t i = 0; i < N_ALL; i++) {
        double t = ((double)i - N_PRE) * T_S, m1 = 0, m2 = 0;
        if (t >= 0) {
            while (j + 2 < h->n && h->t[j + 1] < t)
                j++;
            double u = (t - h->t[j]) / (h->t[j + 1] - h->t[j]);
            u = u < 0 ? 0 : u > 1 ? 1 : u;
            m1 = h->a1[j] + u * (h->a1[j + 1] - h->a1[j]);
            m2 = h->a2[j] + u * (h->a2[j + 1] - h->a2[j]);
        }
        /* noise: a sum of three uniforms, sigma about 0.005 g */
        double nz[2];
        for (int k = 0; k < 2; k++) {
            double sum = 0;
            for (int q = 0; q < 3; q++) {
                seed = seed * 1103515245u + 12345u;
                sum += (double)(seed >> 16 & 0x7fff) / 32768.0 - 0.5;
            }
            nz[k] = 0.01 * sum;
        }
        double ring = t >= 0 ? 0.05 * sin(2 * M_PI * 400.0 * t) * exp(-t / 0.1) : 0.0;
        a1s[i] = m1 / GN + 0.02 + nz[0] + ring;  /* bias +0.02 g */
        a2s[i] = m2 / GN - 0.03 + nz[1] - ring;  /* bias -0.03 g */
    }
    cp_run_free(&r);
    cp_solver_free(s);
}

static void write_ev5(void)
{
    FILE *f = fopen(path("syn.EV5"), "wb");
    assert_non_null(f);
    fprintf(f, "----- EV5 -----\n----- TEST -----\nV5|SYNTHETIC REAR IMPACT|X\n"
               "----- INSTRUMENTATION -----\n");
    for (int ch = 1; ch <= 2; ch++)
        fprintf(f, "%d|%d|AC|NA|CG|XG|SEC|G'S|2800|MFG|DATE|50|1|0|%d|%d|100|AM|P|%s CAR X\n",
                ch, ch, -N_PRE, N_ALL - N_PRE - 1, ch == 1 ? "STRUCK" : "STRIKING");
    fprintf(f, "----- END -----\n");
    fclose(f);
    for (int ch = 1; ch <= 2; ch++) {
        char name[32];
        snprintf(name, sizeof name, "syn.%03d", ch);
        FILE *g = fopen(path(name), "wb");
        assert_non_null(g);
        for (size_t i = 0; i < N_ALL; i++)
            fprintf(g, "%.6f\t%.17g\n", ((double)i - N_PRE) * T_S, ch == 1 ? a1s[i] : a2s[i]);
        fclose(g);
    }
}

static void write_mme(void)
{
    char d[1024];
    snprintf(d, sizeof d, "%s/mme", dir);
    mkdir(d, 0777);
    snprintf(d, sizeof d, "%s/mme/Channel", dir);
    mkdir(d, 0777);
    write_file(path("mme/SYN.mme"), "Data format edition number  :1.6\r\nTitle :synthetic test\r\n");
    write_file(path("mme/Channel/SYN.chn"),
               "Instrumentation standard    :SAEJ211\r\nNumber of channels          :2\r\n"
               "Name of channel 001         :10VEHCCG0000ACXP\r\n"
               "Name of channel 002         :11VEHCCG0000ACXP\r\n");
    for (int ch = 1; ch <= 2; ch++) {
        char name[64];
        snprintf(name, sizeof name, "mme/Channel/SYN.%03d", ch);
        FILE *g = fopen(path(name), "wb");
        assert_non_null(g);
        /* Latin-1: 0xB0 is the degree sign */
        fprintf(g, "Channel code                :%dVEHCCG0000ACXP\r\nName of the channel         :"
                   "Beschleunigung X 0\xb0\r\nReference channel           :implicit\r\n"
                   "Channel frequency class     :NOVALUE\r\nSampling interval           :%.17g\r\n"
                   "Unit                        :g\r\nTime of first sample        :%.17g\r\n"
                   "Number of samples           :%d\r\n",
                ch == 1 ? 10 : 11, T_S, -N_PRE * T_S, N_ALL);
        for (size_t i = 0; i < N_ALL; i++)
            fprintf(g, "%.17g\r\n", ch == 1 ? a1s[i] : a2s[i]);
        fclose(g);
    }
}

static void write_csv(void)
{
    FILE *f = fopen(path("syn.csv"), "wb");
    assert_non_null(f);
    fprintf(f, "# synthetic rear impact\ntime [ms]; struck_ax [g]; striking_ax [m/s^2]\n");
    for (size_t i = 0; i < N_ALL; i++) {
        char line[256];
        snprintf(line, sizeof line, "%.6f;%.17g;%.17g\n", ((double)i - N_PRE) * T_S * 1e3,
                 a1s[i], a2s[i] * GN);
        fputs(line, f);
    }
    fclose(f);
}

static int setup(void **state)
{
    (void)state;
    snprintf(dir, sizeof dir, "%s/out/trace-XXXXXX", cp_test_dir());
    char out[600];
    snprintf(out, sizeof out, "%s/out", cp_test_dir());
    mkdir(out, 0777);
    if (!mkdtemp(dir))
        return -1;
    make_signals();
    write_ev5();
    write_mme();
    write_csv();
    return 0;
}

/* A case with the true masses and speeds, a start 2x off, and a trace. */
static void trace_case(cp_case *c, const char *trace, const char *ch1, const char *ch2)
{
    cp_case_default(c);
    c->contact.k = 2 * K_TRUE;
    c->contact.cd = 0.5 * CD_TRUE;
    snprintf(c->experiment.trace, sizeof c->experiment.trace, "%s", trace);
    snprintf(c->experiment.struck_channel, sizeof c->experiment.struck_channel, "%s", ch1);
    snprintf(c->experiment.striking_channel, sizeof c->experiment.striking_channel, "%s", ch2);
}

static void three_formats_agree(void **state)
{
    (void)state;
    /* the header's judgement limits are the README's */
    assert_near(CP_TF_RMS_MAX, DOC_RMS_MAX, 0);
    assert_near(CP_TF_PEAK_MAX, DOC_PEAK_MAX, 0);
    assert_near(CP_TF_DURATION_MAX, DOC_DURATION_MAX, 0);
    assert_near(CP_TF_DV_MAX, DOC_DV_MAX, 0);
    assert_near(CP_TF_DT_MAX, DOC_DT_MAX, 0);
    assert_near(CP_TF_E_MAX, DOC_E_MAX, 0);
    const char *src[3][3] = {{path("syn.EV5"), "1", "2"},
                             {path("mme"), "10VEHCCG0000ACXP", "002"},
                             {path("syn.csv"), "struck_ax", "striking_ax"}};
    cp_measured m[3];
    for (int k = 0; k < 3; k++) {
        cp_case c;
        trace_case(&c, src[k][0], src[k][1], src[k][2]);
        cp_measured_init(&m[k]);
        cp_error err;
        cp_status st = cp_measured_load(&c, &m[k], &err);
        if (st != CP_OK)
            print_error("%s: %s\n", src[k][0], err.msg);
        assert_int_equal(st, CP_OK);
        assert_true(m[k].have1 && m[k].have2 && m[k].have_pair);
        assert_int_equal(m[k].p1.n, N_ALL);
        assert_int_equal(m[k].p1.n_bias, N_PRE);
        assert_rel(m[k].p1.dt, T_S, 1e-9);
    }
    for (int k = 1; k < 3; k++) {
        const double a[] = {m[0].p1.bias, m[0].p2.bias, m[0].p1.peak_accel, m[0].p2.dv_end,
                            m[0].pair.dt, m[0].pair.e, m[0].pair.dv1, m[0].p1.t_start};
        const double b[] = {m[k].p1.bias, m[k].p2.bias, m[k].p1.peak_accel, m[k].p2.dv_end,
                            m[k].pair.dt, m[k].pair.e, m[k].pair.dv1, m[k].p1.t_start};
        for (size_t i = 0; i < sizeof a / sizeof a[0]; i++)
            assert_rel(b[i], a[i], 1e-12); /* only rounding of the unit conversion differs */
    }
    /* bias recovered: the pre-trigger mean of noise with sigma 0.005 g over
     * 500 samples is within 4 sigma / sqrt(500) = 0.001 g */
    assert_near(m[0].p1.bias / GN, 0.02, 0.001);
    assert_near(m[0].p2.bias / GN, -0.03, 0.001);
    /* speed changes: the filter keeps areas; noise integrates to
     * sigma T sqrt(n) < 1e-4 m/s; the bias residue (< 0.001 g) over the
     * 0.19 s pulse to 2e-3 m/s */
    assert_near(m[0].pair.dv1, dv1_true, 5e-3);
    assert_near(m[0].pair.dv2, dv2_true, 5e-3);
    assert_near(m[0].pair.dt, dt_true, 2e-3); /* the filter spreads the force's end over ~2 ms */
    assert_near(m[0].pair.e, e_true, 0.01);
    assert_near(m[0].pair.balance_rel, 0.0, 0.01);
    /* the Latin-1 name became UTF-8 */
    assert_non_null(strstr(m[1].p1.desc, "0\xc2\xb0"));
    for (int k = 0; k < 3; k++)
        cp_measured_free(&m[k]);
}

static void fit_recovers_the_law(void **state)
{
    (void)state;
    const char *src[3] = {path("syn.EV5"), path("mme/SYN.mme"), path("syn.csv")};
    const char *c1[3] = {"1", "001", "struck_ax"}, *c2[3] = {"2", "002", "striking_ax"};
    cp_solver *s;
    assert_int_equal(cp_solver_new(&s, NULL), CP_OK);
    double k0 = 0;
    for (int f = 0; f < 3; f++) {
        cp_case c;
        trace_case(&c, src[f], c1[f], c2[f]);
        cp_measured m;
        cp_measured_init(&m);
        assert_int_equal(cp_measured_load(&c, &m, NULL), CP_OK);
        cp_tracefit fit;
        cp_error err;
        cp_status st = cp_tracefit_solve(s, &c, &m, NULL, &fit, &err);
        if (st != CP_OK)
            print_error("%s\n", err.msg);
        assert_int_equal(st, CP_OK);
        /* the filtered measurement against the unfiltered model: CFC 60
         * rounds the force's onset and end over about 2 ms of the 0.19 s
         * pulse, a bias of about 1 % in the law; noise adds far less
         * (the standard errors below) */
        assert_rel(fit.value[CP_TF_K], K_TRUE, 0.02);
        assert_rel(fit.value[CP_TF_CD], CD_TRUE, 0.02);
        assert_true(fit.stderr_[CP_TF_K] > 0 && fit.stderr_[CP_TF_K] < 0.01 * K_TRUE);
        assert_true(fit.stderr_[CP_TF_CD] > 0 && fit.stderr_[CP_TF_CD] < 0.01 * CD_TRUE);
        assert_near(fit.dt, dt_true, 2e-3);
        assert_near(fit.e, e_true, 0.01);
        /* what is left is the noise and ringing: well under 0.02 g */
        assert_true(fit.residual_rms_g < 0.02);
        /* judged good by the documented rule: the residual against the
         * measured peak (taken here from the samples), the fitted model's
         * Δt and e against the test's, all far inside their limits */
        double pk = 0;
        for (int k = 0; k < 2; k++) {
            const cp_pulse *q = k ? &m.p2 : &m.p1;
            for (size_t i = 0; i < q->n; i++)
                if (cp_pulse_time(q, i) >= 0 && fabs(q->a[i]) > pk)
                    pk = fabs(q->a[i]);
        }
        assert_true(fit.residual_rms_g * GN / pk < DOC_RMS_MAX);
        assert_true(fabs(fit.dt - m.pair.dt) / m.pair.dt < DOC_DT_MAX);
        assert_true(fabs(fit.e - m.pair.e) < DOC_E_MAX);
        assert_int_equal(fit.poor, 0);
        assert_int_equal(fit.weak, 0);
        if (fit.n_warnings)
            print_error("%s\n", fit.warnings[0]);
        assert_int_equal(fit.n_warnings, 0);
        if (f == 0)
            k0 = fit.value[CP_TF_K];
        else
            assert_rel(fit.value[CP_TF_K], k0, 1e-6); /* the same data, the same fit */
        cp_measured_free(&m);
    }
    cp_solver_free(s);
}

/* The exponents freed: a trace made from the model with a = 1.3, b = 0.8,
 * d = 2 (and k, c'_d in the units those exponents give), unfiltered (so
 * that the data are the model's exactly but for the noise) with white
 * noise of 0.005 g, fitted from a start 15-25 % off. The estimates are
 * then unbiased to first order, and each lies within 4 of the fit's own
 * standard errors of the truth (a 6e-5 chance per parameter of failing
 * for Gaussian errors). */
static void fit_frees_exponents(void **state)
{
    (void)state;
    const double kt = 400e3, cdt = 60e3, at = 1.3, bt = 0.8, dt_ = 2.0;
    cp_case c;
    cp_case_default(&c);
    c.contact.k = kt;
    c.contact.cd = cdt;
    c.contact.a = at;
    c.contact.b = bt;
    c.contact.d = dt_;
    c.sim.sample = T_S;
    c.sim.t_end = 0.36;
    cp_solver *s;
    assert_int_equal(cp_solver_new(&s, NULL), CP_OK);
    cp_run r;
    cp_run_init(&r);
    assert_int_equal(cp_simulate(s, &c, CP_SIM_HISTORY, &r, NULL), CP_OK);
    FILE *f = fopen(path("exp.csv"), "wb");
    assert_non_null(f);
    fprintf(f, "time [s],a1 [m/s^2],a2 [m/s^2]\n");
    unsigned seed = 99;
    size_t j = 0;
    const cp_history *h = &r.hist;
    for (int i = 0; i < 3600; i++) {
        double t = i * T_S, m1, m2;
        while (j + 2 < h->n && h->t[j + 1] < t)
            j++;
        double u = (t - h->t[j]) / (h->t[j + 1] - h->t[j]);
        u = u < 0 ? 0 : u > 1 ? 1 : u;
        m1 = h->a1[j] + u * (h->a1[j + 1] - h->a1[j]);
        m2 = h->a2[j] + u * (h->a2[j + 1] - h->a2[j]);
        double nz[2];
        for (int k = 0; k < 2; k++) {
            double sum = 0;
            for (int q = 0; q < 3; q++) {
                seed = seed * 1103515245u + 12345u;
                sum += (double)(seed >> 16 & 0x7fff) / 32768.0 - 0.5;
            }
            nz[k] = 0.01 * GN * sum;
        }
        fprintf(f, "%.6f,%.17g,%.17g\n", t, m1 + nz[0], m2 + nz[1]);
    }
    fclose(f);
    cp_run_free(&r);
    cp_case fc = c;
    fc.contact.k = 1.2 * kt;
    fc.contact.cd = 0.8 * cdt;
    fc.contact.a = 1.15;
    fc.contact.b = 1.0;
    fc.contact.d = 2.5;
    snprintf(fc.experiment.trace, sizeof fc.experiment.trace, "%s", path("exp.csv"));
    snprintf(fc.experiment.struck_channel, sizeof fc.experiment.struck_channel, "a1");
    snprintf(fc.experiment.striking_channel, sizeof fc.experiment.striking_channel, "a2");
    fc.experiment.cfc.set = 1;
    fc.experiment.cfc.value = 0; /* the model's own samples: nothing to filter */
    fc.experiment.t0.set = 1;
    fc.experiment.t0.value = 0;
    cp_measured m;
    cp_measured_init(&m);
    cp_error err;
    cp_status st = cp_measured_load(&fc, &m, &err);
    if (st != CP_OK)
        print_error("%s\n", err.msg);
    assert_int_equal(st, CP_OK);
    cp_tracefit_opts o;
    cp_tracefit_opts_default(&o);
    assert_int_equal(cp_tracefit_parse_free("k,cd,a,b,d", &o.free, NULL), CP_OK);
    cp_tracefit fit;
    st = cp_tracefit_solve(s, &fc, &m, &o, &fit, &err);
    if (st != CP_OK)
        print_error("%s\n", err.msg);
    assert_int_equal(st, CP_OK);
    const int idx[5] = {CP_TF_K, CP_TF_CD, CP_TF_A, CP_TF_B, CP_TF_D};
    const double truth[5] = {kt, cdt, at, bt, dt_};
    for (int k = 0; k < 5; k++) {
        double v = fit.value[idx[k]], se = fit.stderr_[idx[k]];
        if (!(se > 0) || fabs(v - truth[k]) > 4 * se)
            print_error("%s = %.9g, true %.9g, standard error %.3g\n",
                        cp_tracefit_param_name(idx[k]), v, truth[k], se);
        assert_true(se > 0);
        assert_true(fabs(v - truth[k]) <= 4 * se);
    }
    /* c stays as the case has it */
    assert_near(fit.value[CP_TF_C], 1.0, 0.0);
    /* the noise is what is left: sigma 0.005 g (three uniforms of 0.01 g) */
    assert_near(fit.residual_rms_g, 0.01 * sqrt(3.0 / 12.0), 0.0005);
    assert_int_equal(fit.poor, 0);
    assert_int_equal(fit.weak, 0);
    cp_measured_free(&m);
    cp_solver_free(s);
}

/* ---- the real files --------------------------------------------------------- */

static void real_nhtsa_test(void **state)
{
    (void)state;
    char p[1024];
    snprintf(p, sizeof p, "%s/data/nhtsa-10146/v10146.EV5", cp_test_dir());
    cp_trace_source *src;
    cp_error err;
    assert_int_equal(cp_trace_open(p, &src, &err), CP_OK);
    assert_int_equal(cp_trace_source_format(src), CP_TRACE_EV5);
    assert_int_equal(cp_trace_count(src), 634); /* INSTRUMENTATION lines 1..634 */
    const char *ch[4] = {"93", "94", "99", "100"};
    const double v_impact = 57.09 / 3.6; /* TEST field 15, km/h */
    double dv[4];
    cp_pulse_opts o;
    cp_pulse_opts_default(&o);
    for (int k = 0; k < 4; k++) {
        cp_trace t;
        cp_trace_init(&t);
        assert_int_equal(cp_trace_read(src, ch[k], &t, &err), CP_OK);
        /* NFP -500, NLP 2999, DELT 100 µs */
        assert_int_equal(t.n, 3500);
        assert_rel(t.dt, 1e-4, 1e-12);
        assert_rel(t.t0, -0.05, 1e-12);
        cp_pulse pl;
        cp_pulse_init(&pl);
        assert_int_equal(cp_pulse_make(&t, &o, &pl, &err), CP_OK);
        dv[k] = cp_pulse_dv_at(&pl, 0.2);
        /* the car stops and rebounds: |Δv| is the impact speed plus a
         * rebound of 2 % to 30 % of it (barrier tests rebound at a few m/s) */
        assert_true(dv[k] < -1.02 * v_impact && dv[k] > -1.30 * v_impact);
        /* a frontal NCAP pulse: tens of g within the first 0.1 s, lasting
         * 50 to 150 ms */
        assert_true(pl.peak_accel < -20 * GN && pl.peak_accel > -80 * GN);
        assert_true(pl.t_peak_accel > 0.01 && pl.t_peak_accel < 0.1);
        assert_true(pl.duration > 0.05 && pl.duration < 0.15);
        cp_pulse_free(&pl);
        cp_trace_free(&t);
    }
    /* one rigid crossmember: the four agree within 5 % (sensor tolerances
     * of 1-2 % each; a wrong scale or sign would be off by far more) */
    double lo = dv[0], hi = dv[0];
    for (int k = 1; k < 4; k++)
        lo = fmin(lo, dv[k]), hi = fmax(hi, dv[k]);
    assert_true((hi - lo) < 0.05 * fabs(lo));
    /* a force channel asked for as an acceleration: channel 7, NWT */
    cp_trace t;
    cp_trace_init(&t);
    assert_int_equal(cp_trace_read(src, "7", &t, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "v10146.EV5:27: channel 7"));
    assert_non_null(strstr(err.msg, "force"));
    assert_int_equal(cp_trace_read(src, "95", &t, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "data file"));
    assert_int_equal(cp_trace_read(src, "9999", &t, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "no channel '9999'"));
    cp_trace_close(src);
}

/* The real NHTSA test against the model: a car into a fixed barrier at
 * 57 km/h, far outside what the model was made for. The barrier is marked
 * rigid, so the test's Δt and e come from the car alone; the least-squares
 * law is the model's best and is judged poor by the documented rule, with
 * the residual recomputed here from a simulation of the fitted law. */
static void nhtsa_fit_is_poor(void **state)
{
    (void)state;
    cp_case c;
    cp_case_default(&c);
    c.struck.mass = 30000;
    c.struck.speed = 0;
    c.striking.mass = 1719;
    c.striking.speed = 57.09 / 3.6;
    c.contact.k = 800e3;
    c.contact.cd = 40e3;
    c.contact.d = 0;
    snprintf(c.experiment.trace, sizeof c.experiment.trace, "%s/data/nhtsa-10146/v10146.EV5",
             cp_test_dir());
    snprintf(c.experiment.striking_channel, sizeof c.experiment.striking_channel, "93");
    c.experiment.struck_barrier = 1;
    assert_int_equal(cp_case_validate(&c, NULL), CP_OK);
    cp_measured m;
    cp_measured_init(&m);
    cp_error err;
    assert_int_equal(cp_measured_load(&c, &m, &err), CP_OK);
    /* against the barrier: contact ends after the car has stopped and its
     * deceleration is back to zero; it rebounds (README: a few m/s, 2 % to
     * 30 % of the impact speed), and e is that rebound over the impact speed */
    assert_true(m.have_pair && m.pair.barrier == 1 && m.pair.ended);
    double v20 = c.striking.speed;
    assert_true(m.pair.t_closed < m.pair.dt && m.pair.dt < 0.2);
    assert_true(m.pair.e > 0.02 && m.pair.e < 0.30);
    assert_rel(m.pair.e, -(v20 + cp_pulse_dv_at(&m.p2, m.pair.dt)) / v20, 1e-9);
    assert_true(isnan(m.pair.balance));
    cp_solver *s;
    assert_int_equal(cp_solver_new(&s, NULL), CP_OK);
    cp_tracefit fit;
    assert_int_equal(cp_tracefit_solve(s, &c, &m, NULL, &fit, &err), CP_OK);
    /* the residual, recomputed: the fitted law's striking-car acceleration
     * at each measured sample of the window, linear between history samples */
    cp_case fc = c;
    fc.contact.k = fit.value[CP_TF_K];
    fc.contact.cd = fit.value[CP_TF_CD];
    fc.sim.sample = 1e-4;
    fc.sim.t_end = fit.t_window + 1e-3;
    cp_run r;
    cp_run_init(&r);
    assert_int_equal(cp_simulate(s, &fc, CP_SIM_HISTORY, &r, NULL), CP_OK);
    const cp_history *h = &r.hist;
    double ss = 0, pk = 0;
    size_t n = 0, j = 0;
    for (size_t i = 0; i < m.p2.n; i++) {
        double t = cp_pulse_time(&m.p2, i);
        if (t < 0 || t > fit.t_window)
            continue;
        while (j + 2 < h->n && h->t[j + 1] < t)
            j++;
        double u = (t - h->t[j]) / (h->t[j + 1] - h->t[j]);
        u = u < 0 ? 0 : u > 1 ? 1 : u;
        double am = h->a2[j] + u * (h->a2[j + 1] - h->a2[j]);
        ss += pow((am - m.p2.a[i]) / GN, 2);
        n++;
        pk = fmax(pk, fabs(m.p2.a[i]));
    }
    double rms = sqrt(ss / (double)n);
    assert_int_equal(n, fit.n_residuals);
    assert_rel(fit.residual_rms_g, rms, 1e-4); /* the integrator's steps differ a little */
    /* the documented rule: RMS over a tenth of the peak is poor, and e is
     * off by more than 0.10 */
    assert_true(rms * GN / pk > DOC_RMS_MAX);
    assert_true(fabs(r.e - m.pair.e) > DOC_E_MAX);
    assert_int_equal(fit.poor, 1);
    assert_true(fit.n_warnings >= 1);
    assert_non_null(strstr(fit.warnings[0], "The model does not reproduce this test"));
    assert_non_null(strstr(fit.warnings[0], "not a description of the test"));
    assert_non_null(strstr(fit.warnings[0], "residual RMS"));
    assert_true(fit.dt_test_contact);
    assert_rel(fit.dt_test, m.pair.dt, 1e-12);
    assert_rel(fit.e_test, m.pair.e, 1e-12);
    cp_run_free(&r);
    /* with the exponents freed too, from the two-parameter law (as the
     * template has it): b and d end up undetermined or at the edge of their
     * range, each flagged as the rule says */
    c.contact.k = fit.value[CP_TF_K];
    c.contact.cd = fit.value[CP_TF_CD];
    cp_tracefit_opts o;
    cp_tracefit_opts_default(&o);
    assert_int_equal(cp_tracefit_parse_free("k,cd,a,b,d", &o.free, NULL), CP_OK);
    assert_int_equal(cp_tracefit_solve(s, &c, &m, &o, &fit, &err), CP_OK);
    const double lo[6] = {0, 0, 0.1, 0, 0, 0}, hi[6] = {1e12, 1e15, 5, 5, 5, 10};
    unsigned want = 0;
    for (int i = 0; i < 6; i++) {
        if (!(o.free & (1u << i)))
            continue;
        double v = fit.value[i], se = fit.stderr_[i];
        double edge = i <= CP_TF_CD ? 2 * se : fmax(2 * se, 0.01 * (hi[i] - lo[i]));
        if (se > fabs(v) || fabs(v - lo[i]) <= edge || fabs(v - hi[i]) <= edge)
            want |= 1u << i;
    }
    assert_int_equal(fit.weak, want);
    assert_true(fit.weak & (1u << CP_TF_B));
    assert_true(fit.weak & (1u << CP_TF_D));
    cp_measured_free(&m);
    cp_solver_free(s);
}

static void real_iso_mme_header(void **state)
{
    (void)state;
    char p[1024];
    snprintf(p, sizeof p, "%s/data/iso-mme-example/test.chn", cp_test_dir());
    cp_trace_source *src;
    cp_error err;
    assert_int_equal(cp_trace_open(p, &src, &err), CP_OK);
    assert_int_equal(cp_trace_source_format(src), CP_TRACE_MME);
    assert_int_equal(cp_trace_count(src), 79); /* "Number of channels :79" */
    assert_string_equal(cp_trace_info_at(src, 6)->id, "M0MBARCG0000ACXP");
    assert_string_equal(cp_trace_info_at(src, 6)->quantity, "acceleration");
    /* test.chn line 3 lists channel 001 as M0MBARLEMIUPACXP, but test.001's
     * own header (its line 1) says 24NECKUP00P2MOZP, a neck moment in Nm:
     * the list shows what the file says, with a warning naming both, and
     * the channel is refused either way (as an acceleration or as is) */
    const cp_trace_info *c1 = cp_trace_info_at(src, 0);
    assert_string_equal(c1->id, "M0MBARLEMIUPACXP");
    assert_string_equal(c1->unit, "Nm");          /* test.001: "Unit :Nm" */
    assert_string_equal(c1->quantity, "moment");  /* its code's MO, "Dimension :MO" */
    assert_int_equal(c1->n, 6000);                /* "Number of samples :6000" */
    assert_non_null(strstr(c1->warning, "test.001:1: Channel code is 24NECKUP00P2MOZP"));
    assert_non_null(strstr(c1->warning, "test.chn:3 lists channel 001 as M0MBARLEMIUPACXP"));
    assert_string_equal(cp_trace_info_at(src, 6)->warning, ""); /* no file to disagree */
    cp_trace t;
    cp_trace_init(&t);
    assert_int_equal(cp_trace_read(src, "1", &t, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "moment in Nm"));
    assert_non_null(strstr(err.msg, "test.001:1: Channel code is 24NECKUP00P2MOZP"));
    assert_non_null(strstr(err.msg, "test.chn:3 lists channel 001 as M0MBARLEMIUPACXP"));
    assert_int_equal(cp_trace_read_any(src, "001", &t, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "disagree"));
    /* a channel listed whose file the example does not ship */
    assert_int_equal(cp_trace_read(src, "7", &t, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "missing"));
    cp_trace_close(src);
    /* the same channel file under a list that names it by its own code
     * reads as it is: its header's counts, interval, start and unit */
    char cmd[2400];
    snprintf(cmd, sizeof cmd, "mkdir -p '%s/iso-ok' && cp '%s/data/iso-mme-example/test.001' "
                              "'%s/iso-ok/ok.001'",
             dir, cp_test_dir(), dir);
    assert_int_equal(system(cmd), 0);
    write_file(path("iso-ok/ok.chn"), "Number of channels :1\n"
                                      "Name of channel 001 :24NECKUP00P2MOZP\n");
    assert_int_equal(cp_trace_open(path("iso-ok/ok.chn"), &src, &err), CP_OK);
    assert_string_equal(cp_trace_info_at(src, 0)->warning, "");
    assert_int_equal(cp_trace_read(src, "1", &t, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "moment in Nm"));
    assert_int_equal(cp_trace_read_any(src, "001", &t, &err), CP_OK);
    assert_int_equal(t.n, 6000);
    assert_rel(t.dt, 1e-4, 1e-12);
    assert_rel(t.t0, -0.1, 1e-12);
    assert_rel(t.a[0], -6.774550e-4, 1e-12);
    assert_string_equal(t.unit, "Nm");
    cp_trace_free(&t);
    cp_trace_close(src);
}

/* ---- bad files ------------------------------------------------------------------ */

static void expect_bad(const char *file, const char *channel, const char *want)
{
    cp_trace_source *src = NULL;
    cp_error err;
    cp_status st = cp_trace_open(file, &src, &err);
    if (st == CP_OK) {
        cp_trace t;
        cp_trace_init(&t);
        st = cp_trace_read(src, channel, &t, &err);
        cp_trace_free(&t);
        cp_trace_close(src);
    }
    if (st != CP_ERR_INPUT || !strstr(err.msg, want))
        print_error("%s: status %d, message: %s\n  want: %s\n", file, st, err.msg, want);
    assert_int_equal(st, CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, want));
}

static void bad_files(void **state)
{
    (void)state;
    /* EV5: a truncated channel, and one with more samples than NFP..NLP */
    write_file(path("bad.EV5"), "----- INSTRUMENTATION -----\n"
                                "1|1|AC|NA|CG|XG|SEC|G'S|2800|M|D|50|1|0|0|4|100|AM|P|A\n"
                                "1|2|AC|NA|CG|XG|SEC|G'S|2800|M|D|50|1|0|0|1|100|AM|P|B\n"
                                "1|3|AC|NA|CG|XG|SEC|G'S|2800|M|D|50|1|0|0|2|100|AM|P|C\n"
                                "1|4|AC|NA|CG|XG|SEC|G'S|2800|M|D|50|1|0|0|2|100|AM|P|D\n");
    write_file(path("bad.001"), "0.000000\t1\n0.000100\t2\n0.000200\t3\n");
    expect_bad(path("bad.EV5"), "1", "bad.001:4: truncated: expected 5 samples");
    write_file(path("bad.002"), "0.000000\t1\n0.000100\t2\n0.000200\t3\n");
    expect_bad(path("bad.EV5"), "2", "bad.002:3: more samples than the description gives");
    write_file(path("bad.003"), "0.000000\t1\n0.000200\t2\n0.000300\t3\n");
    expect_bad(path("bad.EV5"), "3", "bad.003:2: expected time 0.0001 s");
    write_file(path("bad.004"), "0.000000\t1\n0.000100\tNaN\n0.000200\t3\n");
    expect_bad(path("bad.EV5"), "4", "bad.004:2: expected two finite numbers");
    expect_bad(path("bad.EV5"), "5", "no channel '5'");
    /* CSV: non-monotonic and uneven time, NaN, a missing column, a ragged row */
    write_file(path("nm.csv"), "time [s],a [g]\n0,0\n0.001,1\n0.0005,2\n0.003,0\n");
    expect_bad(path("nm.csv"), "a", "nm.csv:4: time does not increase");
    write_file(path("un.csv"), "time [s],a [g]\n0,0\n0.001,1\n0.002,2\n0.0035,0\n0.004,0\n");
    expect_bad(path("un.csv"), "a", "un.csv:5: uneven time");
    /* a gap: the line it is on and the step expected (the usual 1 ms), not a
     * mean interval */
    write_file(path("c5.csv"), "time [s],a [g]\n0,0\n0.001,1\n0.003,2\n0.004,0\n");
    expect_bad(path("c5.csv"), "a", "c5.csv:4: uneven time: 0.003 s is 0.002 s after the line "
                                    "before (0.001 s at line 3); expected a step of 0.001 s");
    /* the odd step first: named where it is */
    write_file(path("c6.csv"), "time [s],a [g]\n0,0\n0.002,1\n0.003,2\n0.004,0\n");
    expect_bad(path("c6.csv"), "a", "c6.csv:3: uneven time: 0.002 s is 0.002 s after");
    /* a slow drift, every step within 1 % of the usual, the sum not */
    {
        char buf[8192] = "time [s],a [g]\n";
        double tt = 0;
        for (int i = 0; i < 300; i++) {
            size_t l = strlen(buf);
            snprintf(buf + l, sizeof buf - l, "%.9f,0\n", tt);
            tt += i < 150 ? 0.001 * 1.009 : 0.001;
        }
        write_file(path("drift.csv"), buf);
        expect_bad(path("drift.csv"), "a", "uneven time: the steps drift");
    }
    write_file(path("nan.csv"), "# comment\ntime [s],a [g]\n0,0\n0.001,nan\n");
    expect_bad(path("nan.csv"), "a", "nan.csv:4: column 2 (a): expected a finite number");
    expect_bad(path("un.csv"), "b", "no channel 'b'");
    write_file(path("rag.csv"), "time [s],a [g]\n0,0\n0.001\n");
    expect_bad(path("rag.csv"), "a", "rag.csv:3: expected 2 fields");
    write_file(path("force.csv"), "time [s],F [kN]\n0,0\n0.001,1\n");
    expect_bad(path("force.csv"), "F", "has a force in kN; expected an acceleration");
    write_file(path("notime.csv"), "t [g],a [g]\n0,0\n0.001,1\n");
    expect_bad(path("notime.csv"), "a", "notime.csv:1: the first column must be the time");
    /* a "# filtered:" line crashpulse cannot read */
    write_file(path("desc.csv"), "# filtered: gently\ntime [s],a [g]\n0,0\n0.001,1\n");
    expect_bad(path("desc.csv"), "a", "desc.csv:1: expected \"# filtered: SAE J211 CFC N\"");
    write_file(path("desc2.csv"), "# filtered: SAE J211 CFC 60; bias: maybe\ntime [s],a [g]\n"
                                  "0,0\n0.001,1\n");
    expect_bad(path("desc2.csv"), "a", "desc2.csv:1: expected");
    /* binary */
    FILE *f = fopen(path("bin.csv"), "wb");
    assert_non_null(f);
    fwrite("time [s],a [g]\n0,\0\0\1", 1, 20, f);
    fclose(f);
    expect_bad(path("bin.csv"), "a", "not a text file");
    /* ISO-MME: sample count against the header */
    write_file(path("iso.chn"), "Number of channels :1\nName of channel 001 :10VEHCCG0000ACXP\n");
    write_file(path("iso.001"), "Sampling interval :0.001\nUnit :g\nTime of first sample :0\n"
                                "Number of samples :4\n1\n2\n3\n");
    expect_bad(path("iso.chn"), "1", "truncated: Number of samples is 4");
    write_file(path("iso2.chn"), "Number of channels :2\nName of channel 001 :X\n");
    expect_bad(path("iso2.chn"), "1", "iso2.chn:1: Number of channels is 2");
}

/* A CSV that says how its samples were treated ("# filtered: ...", as
 * `trace --format csv` writes) is taken as it is: not filtered or
 * de-biased again by default; another class asked for is refused. */
static void csv_says_filtered(void **state)
{
    (void)state;
    /* a ramp with a pre-trigger offset: filtering or a bias would change it */
    char buf[65536] = "# crashpulse trace\n# filtered: SAE J211 CFC 60 (ends: reflect); "
                      "bias: removed\ntime [s],a [m/s^2]\n";
    for (int i = 0; i < 400; i++) {
        size_t l = strlen(buf);
        double tt = (i - 100) * 1e-4, a = i < 100 ? 0.5 : i < 250 ? 0.5 + (i - 100) : 0.5;
        snprintf(buf + l, sizeof buf - l, "%.4f,%.17g\n", tt, a);
    }
    write_file(path("own.csv"), buf);
    cp_trace_source *src;
    cp_error err;
    assert_int_equal(cp_trace_open(path("own.csv"), &src, &err), CP_OK);
    cp_trace t;
    cp_trace_init(&t);
    assert_int_equal(cp_trace_read(src, "a", &t, &err), CP_OK);
    assert_near(t.filtered_cfc, 60, 0);
    assert_int_equal(t.bias_removed, 1);
    assert_int_equal(t.described_line, 2);
    cp_pulse_opts o;
    cp_pulse_opts_default(&o);
    cp_pulse p;
    cp_pulse_init(&p);
    assert_int_equal(cp_pulse_make(&t, &o, &p, &err), CP_OK);
    assert_int_equal(p.prefiltered, 1);
    assert_int_equal(p.prebiased, 1);
    assert_int_equal(p.n_bias, 0);
    assert_near(p.cfc, 60, 0);
    for (size_t i = 0; i < t.n; i++)
        assert_near(p.a[i], t.a[i], 0.0); /* the samples as written */
    /* the same class asked for is what they are; another is refused */
    o.cfc = 60, o.cfc_set = 1;
    assert_int_equal(cp_pulse_make(&t, &o, &p, &err), CP_OK);
    assert_near(p.a[200], t.a[200], 0.0);
    o.cfc = 180;
    assert_int_equal(cp_pulse_make(&t, &o, &p, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "own.csv:2: channel a: the file says its samples are "
                                    "filtered already (SAE J211 CFC 60)"));
    cp_pulse_free(&p);
    cp_trace_free(&t);
    cp_trace_close(src);
    /* "# filtered: none": raw samples, filtered as usual */
    buf[0] = '\0';
    snprintf(buf, sizeof buf, "# filtered: none; bias: not removed\ntime [s],a [g]\n0,0\n"
                              "0.001,1\n");
    write_file(path("raw.csv"), buf);
    assert_int_equal(cp_trace_open(path("raw.csv"), &src, &err), CP_OK);
    assert_int_equal(cp_trace_read(src, "a", &t, &err), CP_OK);
    assert_near(t.filtered_cfc, 0, 0);
    assert_int_equal(t.bias_removed, 0);
    cp_trace_free(&t);
    cp_trace_close(src);
}

/* The general CSV reader: units to SI, decimal commas with ';'. */
static void csv_columns(void **state)
{
    (void)state;
    const char *text = "\xEF\xBB\xBF# rig\r\ntime [ms]; a1 [g]; v [km/h]; n\r\n0; 0,5; 36; 1\r\n"
                       "1; 1,5; 72; 2\r\n";
    cp_csv_table t;
    cp_error err;
    assert_int_equal(cp_csv_parse(text, strlen(text), "rig.csv", &t, &err), CP_OK);
    assert_int_equal(t.ncol, 4);
    assert_int_equal(t.nrow, 2);
    assert_int_equal(t.sep, ';');
    assert_int_equal(t.header_line, 2);
    assert_int_equal(t.line[1], 4);
    assert_int_equal(t.col[0].dim, CP_DIM_TIME);
    assert_near(t.col[0].v[1], 1e-3, 1e-15);
    assert_near(t.col[1].v[0], 0.5 * GN, 1e-12); /* g is standard gravity */
    assert_near(t.col[2].v[1], 20.0, 1e-12);      /* 72 km/h */
    assert_int_equal(t.col[3].dim, CP_DIM_NONE);
    assert_int_equal(cp_csv_find(&t, "A1"), 1);
    assert_int_equal(cp_csv_find(&t, "zz"), -1);
    cp_csv_free(&t);
    const char *dup = "time [s],a [g],a [g]\n0,0,0\n";
    assert_int_equal(cp_csv_parse(dup, strlen(dup), "d.csv", &t, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "appears twice"));
}

/* Numbers read exactly as strtod, which rounds correctly, reads them. */
static void numbers_as_strtod(void **state)
{
    (void)state;
    unsigned seed = 7;
    for (int k = 0; k < 120000; k++) {
        seed = seed * 1103515245u + 12345u;
        double mant = (double)(seed >> 8) / 16777216.0 - 0.5;
        int ex = (int)(seed % 23u) - 11;
        double x = mant * pow(10.0, ex);
        char buf[64];
        switch (k % 6) {
        case 0: snprintf(buf, sizeof buf, "%.6f", x); break;
        case 1: snprintf(buf, sizeof buf, "%.17g", x); break;
        case 2: snprintf(buf, sizeof buf, "%.9e", x); break;
        case 3: snprintf(buf, sizeof buf, "%.3f", x); break;
        case 4: snprintf(buf, sizeof buf, "%.0f", x); break;
        default: snprintf(buf, sizeof buf, "%g", x); break;
        }
        double got, want = strtod(buf, NULL);
        assert_true(cp_csv_number(buf, 0, &got));
        if (memcmp(&got, &want, sizeof got) != 0)
            print_error("%s: %.17g, strtod %.17g\n", buf, got, want);
        assert_memory_equal(&got, &want, sizeof got);
    }
    double v;
    assert_false(cp_csv_number("nan", 0, &v));
    assert_false(cp_csv_number("inf", 0, &v));
    assert_false(cp_csv_number("0x10", 0, &v));
    assert_false(cp_csv_number("1e", 0, &v));
    assert_false(cp_csv_number("1.2.3", 0, &v));
    assert_false(cp_csv_number("", 0, &v));
    assert_false(cp_csv_number("1e999", 0, &v));
    assert_true(cp_csv_number("-.5", 0, &v) && v == -0.5);
    assert_true(cp_csv_number("1,25", 1, &v) && v == 1.25);
}

/* The case keys: a relative trace path is relative to the case file. */
static void case_keys(void **state)
{
    (void)state;
    write_file(path("case.ini"), "[struck]\nmass = 1287 kg\nspeed = 0\n[striking]\n"
                                 "mass = 1637 kg\nspeed = 1.08 m/s\n[contact]\nk = 73 kN/m\n"
                                 "cd = 96000\n[experiment]\ntrace = syn.csv\n"
                                 "struck.channel = struck_ax\nstriking.channel = striking_ax\n"
                                 "striking.invert = no\ncfc = 180\nt0 = 0 ms\n");
    cp_caseset cs;
    cp_error err;
    cp_status st = cp_caseset_load(&cs, path("case.ini"), NULL, 0, &err);
    if (st != CP_OK)
        print_error("%s\n", err.msg);
    assert_int_equal(st, CP_OK);
    const cp_experiment *x = &cs.cases[0].experiment;
    assert_string_equal(x->trace, path("syn.csv"));
    assert_string_equal(x->struck_channel, "struck_ax");
    assert_true(x->cfc.set && x->cfc.value == 180);
    assert_true(x->t0.set && x->t0.value == 0);
    assert_int_equal(x->striking_invert, 0);
    cp_caseset_free(&cs);
    const char *bad[] = {"experiment.cfc=65", "experiment.struck.invert=maybe",
                         "experiment.trace=", "experiment.fit=k,q",
                         "experiment.struck.barrier=yes", "experiment.striking.barrier=yes"};
    const char *want[] = {"experiment.cfc", "expected yes or no", "without experiment.trace",
                          "experiment.fit: unknown parameter 'q'",
                          "experiment.struck.barrier: a rigid barrier does not move, so it is "
                          "not measured",
                          "experiment.striking.barrier: a rigid barrier does not move"};
    for (int k = 0; k < 6; k++) {
        const char *sets[1] = {bad[k]};
        assert_int_equal(cp_caseset_load(&cs, path("case.ini"), sets, 1, &err), CP_ERR_INPUT);
        if (!strstr(err.msg, want[k]))
            print_error("%s: %s\n", bad[k], err.msg);
        assert_non_null(strstr(err.msg, want[k]));
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(three_formats_agree),
        cmocka_unit_test(fit_recovers_the_law),
        cmocka_unit_test(fit_frees_exponents),
        cmocka_unit_test(nhtsa_fit_is_poor),
        cmocka_unit_test(real_nhtsa_test),
        cmocka_unit_test(real_iso_mme_header),
        cmocka_unit_test(bad_files),
        cmocka_unit_test(csv_says_filtered),
        cmocka_unit_test(csv_columns),
        cmocka_unit_test(numbers_as_strtod),
        cmocka_unit_test(case_keys),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
