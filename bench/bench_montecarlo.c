/*
 * bench_montecarlo.c — Monte Carlo throughput (montecarlo.h), samples per
 * second of wall time, each sample a contact-only run of the paper's test:
 *
 *   montecarlo.params_1t / _2t     parameter mode, no braking (speed, masses, k, cd uncertain)
 *   montecarlo.braked25_2t         the same with a quarter of the samples braked (f1 0.3-0.4)
 *   montecarlo.targets_2t          target mode (a fit of k, cd per sample), 2 threads
 *   montecarlo.params_cpu          CPU time per parameter-mode sample, microseconds (the
 *                                  figure that holds on a shared, loaded machine)
 *   montecarlo.params_1e6_2t       10^6 parameter-mode samples on 2 threads and their
 *                                  summary, seconds (the issue asks <= 30 s)
 *   montecarlo.peak_rss_1e6        peak resident memory of that run, MB (asked <= 200 MB)
 *
 * The 10^6 run comes first, in a child process, so that its peak memory is its own.
 */
#include "support/benchutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "crashpulse/montecarlo.h"

#define REPS 5

static void add(cp_unc_spec *u, cp_unc_key k, cp_dist d)
{
    cp_error err;
    u->in[u->n].key = k;
    u->in[u->n].dist = d;
    if (cp_dist_prepare(&u->in[u->n].dist, &err) != CP_OK) {
        fprintf(stderr, "bench_montecarlo: %s\n", err.msg);
        exit(1);
    }
    u->n++;
}

static cp_unc_spec params_spec(long n)
{
    cp_unc_spec u;
    memset(&u, 0, sizeof u);
    u.samples = n;
    u.seed = 20031;
    add(&u, CP_UNC_STRIKING_SPEED, (cp_dist){.kind = CP_DIST_NORMAL, .p = {1.08, 0.05}});
    add(&u, CP_UNC_STRUCK_MASS, (cp_dist){.kind = CP_DIST_NORMAL, .p = {1287, 20}});
    add(&u, CP_UNC_CONTACT_K, (cp_dist){.kind = CP_DIST_TRIANGULAR, .p = {60e3, 73e3, 90e3}});
    add(&u, CP_UNC_CONTACT_CD, (cp_dist){.kind = CP_DIST_UNIFORM, .p = {80e3, 110e3}});
    return u;
}

/* Seconds for the samples of u on case c with t threads (and the summary when sum). */
static double run(const cp_case *c, const cp_unc_spec *u, int t, int sum)
{
    cp_mc_samples s;
    cp_error err;
    if (cp_mc_samples_alloc(&s, u->n, 0, (size_t)u->samples, 0, &err) != CP_OK) {
        fprintf(stderr, "bench_montecarlo: %s\n", err.msg);
        exit(1);
    }
    cp_mc_opts o;
    cp_mc_opts_default(&o);
    o.threads = t;
    double t0 = cp_bench_now_ms();
    if (cp_mc_run(c, u, &o, &s, &err) != CP_OK) {
        fprintf(stderr, "bench_montecarlo: %s\n", err.msg);
        exit(1);
    }
    if (sum) {
        cp_mc_summary *m = NULL;
        if (cp_mc_summarize(&s, &m, &err) != CP_OK) {
            fprintf(stderr, "bench_montecarlo: %s\n", err.msg);
            exit(1);
        }
        cp_mc_summary_free(m);
    }
    double dt = (cp_bench_now_ms() - t0) / 1000.0;
    for (size_t i = 0; i < s.count; i++)
        if (s.fail[i] != CP_MC_OK) {
            fprintf(stderr, "bench_montecarlo: sample %zu failed (%s)\n", i,
                    cp_mc_fail_name(s.fail[i]));
            exit(1);
        }
    cp_mc_samples_free(&s);
    return dt;
}

static double rate(const cp_case *c, const cp_unc_spec *u, int t)
{
    double v[REPS];
    for (int k = 0; k < REPS; k++)
        v[k] = (double)u->samples / run(c, u, t, 0);
    return cp_bench_median(v, REPS);
}

int main(void)
{
    cp_case c;
    cp_case_default(&c);
    c.g = 9.81;

    /* 10^6 samples in a child: wall time and its own peak memory */
    int fd[2];
    if (pipe(fd) != 0)
        return 1;
    pid_t pid = fork();
    if (pid == 0) {
        close(fd[0]);
        cp_unc_spec u = params_spec(1000000);
        double secs = run(&c, &u, 2, 1);
        struct rusage ru;
        getrusage(RUSAGE_SELF, &ru);
        double mb = (double)ru.ru_maxrss / 1024.0;
        if (write(fd[1], &secs, sizeof secs) != sizeof secs || write(fd[1], &mb, sizeof mb) != sizeof mb)
            _exit(1);
        _exit(0);
    }
    close(fd[1]);
    double secs = (double)NAN, mb = (double)NAN;
    int st = 0;
    if (read(fd[0], &secs, sizeof secs) != sizeof secs || read(fd[0], &mb, sizeof mb) != sizeof mb)
        secs = mb = (double)NAN;
    close(fd[0]);
    waitpid(pid, &st, 0);
    if (!WIFEXITED(st) || WEXITSTATUS(st) != 0)
        return 1;
    printf("bench montecarlo.params_1e6_2t median %.1f s (n=1)\n", secs);
    printf("bench montecarlo.peak_rss_1e6 median %.0f MB (n=1)\n", mb);

    cp_unc_spec u = params_spec(20000);
    {
        double v[REPS];
        for (int k = 0; k < REPS; k++) {
            struct rusage a, b;
            getrusage(RUSAGE_SELF, &a);
            (void)run(&c, &u, 1, 0);
            getrusage(RUSAGE_SELF, &b);
            double us = (double)(b.ru_utime.tv_sec - a.ru_utime.tv_sec) * 1e6 +
                        (double)(b.ru_utime.tv_usec - a.ru_utime.tv_usec) +
                        (double)(b.ru_stime.tv_sec - a.ru_stime.tv_sec) * 1e6 +
                        (double)(b.ru_stime.tv_usec - a.ru_stime.tv_usec);
            v[k] = us / (double)u.samples;
        }
        printf("bench montecarlo.params_cpu median %.1f us (n=%d)\n", cp_bench_median(v, REPS),
               REPS);
    }
    printf("bench montecarlo.params_1t median %.0f samples/s (n=%d)\n", rate(&c, &u, 1), REPS);
    printf("bench montecarlo.params_2t median %.0f samples/s (n=%d)\n", rate(&c, &u, 2), REPS);

    /* a quarter braked: 15000 unbraked and 5000 braked samples, timed together */
    {
        cp_case b = c;
        cp_unc_spec ub = params_spec(5000), uu = params_spec(15000);
        add(&ub, CP_UNC_STRUCK_BRAKE, (cp_dist){.kind = CP_DIST_UNIFORM, .p = {0.3, 0.4}});
        double v[REPS];
        for (int k = 0; k < REPS; k++)
            v[k] = 20000.0 / (run(&c, &uu, 2, 0) + run(&b, &ub, 2, 0));
        printf("bench montecarlo.braked25_2t median %.0f samples/s (n=%d)\n",
               cp_bench_median(v, REPS), REPS);
    }
    {
        cp_unc_spec t;
        memset(&t, 0, sizeof t);
        t.samples = 4000;
        t.seed = 20031;
        t.target_mode = 1;
        add(&t, CP_UNC_TARGET_DT, (cp_dist){.kind = CP_DIST_NORMAL, .p = {0.133, 0.031},
                                            .truncated = 1, .lo = 0.08, .hi = 0.3});
        add(&t, CP_UNC_TARGET_E, (cp_dist){.kind = CP_DIST_UNIFORM, .p = {0.2, 0.6}});
        printf("bench montecarlo.targets_2t median %.0f samples/s (n=%d)\n", rate(&c, &t, 2),
               REPS);
    }
    return 0;
}
