/*
 * bench_engine.c — cost of one cp_simulate (contact only, no history, the
 * default tolerances and every event function active), timed per solve with
 * CLOCK_MONOTONIC on one thread; prints "bench NAME median VALUE UNIT (n=N)".
 * analysis.braked times one whole cp_analyze (nonlinear run, linear curves A
 * and B, impulse and momentum) of the paper's struck-braked scenario.
 */
#include "support/benchutil.h"
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "crashpulse/analysis.h"
#include "crashpulse/model.h"

#define N_SOLVES 20000
#define N_ANALYSES 200

/* Median time of n solves of c, in microseconds; -1 on failure. */
static double median_us(cp_solver *s, const cp_case *c, int n, double *times)
{
    cp_run r;
    cp_error err;
    cp_run_init(&r);
    for (int i = 0; i < n; i++) {
        double t0 = cp_bench_now_us();
        if (cp_simulate(s, c, CP_SIM_CONTACT_ONLY, &r, &err) != CP_OK) {
            fprintf(stderr, "bench_engine: %s\n", err.msg);
            cp_run_free(&r);
            return -1.0;
        }
        times[i] = cp_bench_now_us() - t0;
    }
    cp_run_free(&r);
    return cp_bench_median(times, (size_t)n);
}

/* Median time of n analyses of c, in milliseconds; -1 on failure. */
static double analysis_median_ms(cp_solver *s, const cp_case *c, int n, double *times)
{
    cp_analysis a;
    cp_error err;
    for (int i = 0; i < n; i++) {
        cp_analysis_init(&a);
        double t0 = cp_bench_now_ms();
        cp_status st = cp_analyze(s, c, 0, &a, &err);
        times[i] = cp_bench_now_ms() - t0;
        cp_analysis_free(&a);
        if (st != CP_OK) {
            fprintf(stderr, "bench_engine: %s\n", err.msg);
            return -1.0;
        }
    }
    return cp_bench_median(times, (size_t)n);
}

int main(void)
{
    cp_solver *s = NULL;
    cp_error err;
    if (cp_solver_new(&s, &err) != CP_OK) {
        fprintf(stderr, "bench_engine: %s\n", err.msg);
        return 1;
    }
    double *times = malloc(N_SOLVES * sizeof *times);
    if (!times) {
        cp_solver_free(s);
        return 1;
    }
    int rc = 0;
    cp_case c;

    cp_case_default(&c);
    double m = median_us(s, &c, N_SOLVES, times);
    rc |= m < 0.0;
    printf("bench simulate.nobrake median %.2f us (n=%d)\n", m, N_SOLVES);

    cp_case_default(&c);
    c.struck.brake = 0.35;
    m = median_us(s, &c, N_SOLVES, times);
    rc |= m < 0.0;
    printf("bench simulate.struck_braked median %.2f us (n=%d)\n", m, N_SOLVES);

    cp_case_default(&c);
    c.sim.integrator = CP_INTEGRATOR_RKG;
    c.sim.rkg_step = 1e-3;
    m = median_us(s, &c, N_SOLVES / 4, times);
    rc |= m < 0.0;
    printf("bench simulate.rkg median %.2f us (n=%d)\n", m, N_SOLVES / 4);

    /* templates/brach2003.ini, scenario struck-braked: f1 = 0.35, g = 9.81,
     * the test's measured dt and e (e < 0, so the linear curves target the
     * nonlinear run's dt and e, as cp_analyze chooses). */
    cp_case_default(&c);
    c.g = 9.81;
    c.struck.brake = 0.35;
    c.experiment.dt = (cp_opt){1, 0.432};
    c.experiment.e = (cp_opt){1, -0.620};
    m = analysis_median_ms(s, &c, N_ANALYSES, times);
    rc |= m < 0.0;
    printf("bench analysis.braked median %.2f ms (n=%d)\n", m, N_ANALYSES);

    /* throughput: batches of 100 scenarios with varying speeds and braking */
    enum { BATCH = 100, N_BATCH = 200 };
    cp_run r;
    cp_run_init(&r);
    for (int b = 0; b < N_BATCH && rc == 0; b++) {
        double t0 = cp_bench_now_us();
        for (int i = 0; i < BATCH; i++) {
            cp_case_default(&c);
            c.striking.speed = 0.5 + 0.03 * i;
            c.struck.brake = (i % 4 == 0) ? 0.35 : 0.0;
            if (cp_simulate(s, &c, CP_SIM_CONTACT_ONLY, &r, &err) != CP_OK) {
                fprintf(stderr, "bench_engine: %s\n", err.msg);
                rc = 1;
                break;
            }
        }
        times[b] = BATCH / ((cp_bench_now_us() - t0) * 1e-6);
    }
    cp_run_free(&r);
    printf("bench simulate.throughput median %.0f scenarios/s (n=%d)\n",
           cp_bench_median(times, N_BATCH), BATCH * N_BATCH);
    free(times);
    cp_solver_free(s);
    return rc;
}
