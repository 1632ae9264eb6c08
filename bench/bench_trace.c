/* bench_trace.c — measured traces (issue budgets in parentheses):
 *
 *   bench trace.channel median X ms (n=N)      open the NHTSA test 10146, read
 *                                              channel 93 (10 kHz, 0.35 s),
 *                                              CFC 60, metrics (<= 2 ms)
 *   bench trace.nhtsa_4ch median X ms (n=N)    the same for its four
 *                                              crossmember channels (<= 10 ms)
 *   bench tracefit.k_cd median X ms (n=N)      fit k, cd to a two-car pulse made
 *                                              from the model (<= 100 ms)
 *   bench tracefit.k_cd_a_b_d median X ms (n=N)  k, cd, a, b, d freed (<= 1 s)
 */
#include "support/benchutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "crashpulse/traceio.h"
#include "crashpulse/tracefit.h"

#define EV5 CP_DATA_DIR "/tests/data/nhtsa-10146/v10146.EV5"

static int channels(const char *const *ch, size_t n, double *ms, cp_error *err)
{
    double t0 = cp_bench_now_ms();
    cp_trace_source *src;
    if (cp_trace_open(EV5, &src, err) != CP_OK)
        return 1;
    cp_pulse_opts o;
    cp_pulse_opts_default(&o);
    int rc = 0;
    for (size_t k = 0; k < n && rc == 0; k++) {
        cp_trace t;
        cp_pulse p;
        cp_trace_init(&t);
        cp_pulse_init(&p);
        if (cp_trace_read(src, ch[k], &t, err) != CP_OK || cp_pulse_make(&t, &o, &p, err) != CP_OK)
            rc = 1;
        cp_pulse_free(&p);
        cp_trace_free(&t);
    }
    cp_trace_close(src);
    *ms = cp_bench_now_ms() - t0;
    return rc;
}

/* Two pulses made from the paper's test (10 kHz, 0.05 s pre-trigger). */
static int synthetic(cp_solver *s, cp_measured *m, cp_error *err)
{
    cp_case c;
    cp_case_default(&c);
    c.sim.sample = 1e-4;
    c.sim.t_end = 0.35;
    cp_run r;
    cp_run_init(&r);
    if (cp_simulate(s, &c, CP_SIM_HISTORY, &r, err) != CP_OK)
        return 1;
    cp_trace t[2];
    cp_pulse_opts o;
    cp_pulse_opts_default(&o);
    size_t n = 4000, j = 0;
    for (int v = 0; v < 2; v++) {
        cp_trace_init(&t[v]);
        if (cp_trace_alloc(&t[v], n, err) != CP_OK)
            return 1;
        t[v].t0 = -0.05;
        t[v].dt = 1e-4;
        j = 0;
        for (size_t i = 0; i < n; i++) {
            double tt = cp_trace_time(&t[v], i), a = 0;
            if (tt >= 0) {
                while (j + 2 < r.hist.n && r.hist.t[j + 1] < tt)
                    j++;
                double u = (tt - r.hist.t[j]) / (r.hist.t[j + 1] - r.hist.t[j]);
                u = u < 0 ? 0 : u > 1 ? 1 : u;
                const double *y = v == 0 ? r.hist.a1 : r.hist.a2;
                a = y[j] + u * (y[j + 1] - y[j]);
            }
            t[v].a[i] = a + 0.01 * sin(2 * M_PI * 400 * tt);
        }
        if (cp_pulse_make(&t[v], &o, v == 0 ? &m->p1 : &m->p2, err) != CP_OK)
            return 1;
        cp_trace_free(&t[v]);
    }
    m->have1 = m->have2 = 1;
    if (cp_pulse_pair_make(&m->p1, &m->p2, c.struck.mass, c.striking.mass, c.struck.speed,
                           c.striking.speed, &m->pair, err) != CP_OK)
        return 1;
    m->have_pair = 1;
    cp_run_free(&r);
    return 0;
}

int main(void)
{
    cp_error err;
    static double t[101];
    const char *one[1] = {"93"}, *four[4] = {"93", "94", "99", "100"};
    int rc = 0;
    for (int k = 0; k < 101 && rc == 0; k++)
        rc = channels(one, 1, &t[k], &err);
    if (rc == 0)
        printf("bench trace.channel median %.3f ms (n=%d)\n", cp_bench_median(t, 101), 101);
    for (int k = 0; k < 101 && rc == 0; k++)
        rc = channels(four, 4, &t[k], &err);
    if (rc == 0)
        printf("bench trace.nhtsa_4ch median %.3f ms (n=%d)\n", cp_bench_median(t, 101), 101);

    cp_solver *s = NULL;
    cp_measured m;
    cp_measured_init(&m);
    if (rc == 0 && (cp_solver_new(&s, &err) != CP_OK || synthetic(s, &m, &err) != 0))
        rc = 1;
    cp_case c;
    cp_case_default(&c);
    c.contact.k *= 2.0; /* a start 2x off */
    c.contact.cd *= 0.5;
    const unsigned frees[2] = {(1u << CP_TF_K) | (1u << CP_TF_CD),
                               (1u << CP_TF_K) | (1u << CP_TF_CD) | (1u << CP_TF_A) |
                                   (1u << CP_TF_B) | (1u << CP_TF_D)};
    const char *names[2] = {"tracefit.k_cd", "tracefit.k_cd_a_b_d"};
    const int reps[2] = {21, 7};
    for (int f = 0; f < 2 && rc == 0; f++) {
        cp_tracefit_opts o;
        cp_tracefit_opts_default(&o);
        o.free = frees[f];
        cp_tracefit fit;
        for (int k = 0; k < reps[f] && rc == 0; k++) {
            double t0 = cp_bench_now_ms();
            if (cp_tracefit_solve(s, &c, &m, &o, &fit, &err) != CP_OK)
                rc = 1;
            t[k] = cp_bench_now_ms() - t0;
        }
        if (rc == 0)
            printf("bench %s median %.1f ms (n=%d)\n", names[f], cp_bench_median(t, (size_t)reps[f]),
                   reps[f]);
    }
    if (rc)
        fprintf(stderr, "bench_trace: %s\n", err.msg);
    cp_measured_free(&m);
    cp_solver_free(s);
    return rc;
}
