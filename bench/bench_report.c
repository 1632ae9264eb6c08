/* bench_report.c — the default report of templates/brach2003.ini: every
 * scenario, every figure as vector graphics, serialised in memory.
 *
 *   bench report.brach2003 median X ms (n=N)   case load, all models, layout, PDF
 *   bench report.layout median X ms (n=N)      layout and PDF only (analyses reused)
 *   bench report.peak_rss median X MB (n=N)    peak resident memory of a child
 *                                              process building the whole report
 *                                              (getrusage ru_maxrss)
 *   bench report.scenarios100 median X ms      a 100-scenario case (striking speeds
 *                                              0.5-2.5 m/s, a third braked): load,
 *                                              models, layout, PDF
 *   bench report.scenarios100_rss median X MB  its peak resident memory
 */
#include "support/benchutil.h"
#include <stdio.h>
#include <stdlib.h>
#include <sys/resource.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "crashpulse/analysis.h"
#include "crashpulse/caseio.h"
#include "crashpulse/fileio.h"
#include "crashpulse/report.h"

#define REPS 11
#define RSS_REPS 5

typedef struct work {
    cp_caseset cs;
    cp_analysis *an;
    const cp_analysis **ptrs;
    cp_report_template *t;
} work;

/* The case file analysed: brach2003.ini, or the generated 100-scenario one. */
static char case_file[CP_PATH_MAX];

static int analyse(work *w, cp_error *err)
{
    const char *ini = case_file;
    if (cp_caseset_load(&w->cs, ini, NULL, 0, err) != CP_OK)
        return -1;
    if (cp_report_template_load(NULL, &w->t, err) != CP_OK)
        return -1;
    w->an = calloc(w->cs.n, sizeof *w->an);
    w->ptrs = calloc(w->cs.n, sizeof *w->ptrs);
    cp_solver *s = NULL;
    if (!w->an || !w->ptrs || cp_solver_new(&s, err) != CP_OK)
        return -1;
    for (size_t i = 0; i < w->cs.n; i++) {
        cp_analysis_init(&w->an[i]);
        if (cp_analyze(s, &w->cs.cases[i], CP_SIM_HISTORY, &w->an[i], err) != CP_OK) {
            cp_solver_free(s);
            return -1;
        }
        w->ptrs[i] = &w->an[i];
    }
    cp_solver_free(s);
    return 0;
}

static void release(work *w)
{
    for (size_t i = 0; w->an && i < w->cs.n; i++)
        cp_analysis_free(&w->an[i]);
    free(w->an);
    free(w->ptrs);
    cp_report_template_free(w->t);
    cp_caseset_free(&w->cs);
}

static int layout(work *w, size_t *bytes, cp_error *err)
{
    cp_report_opts o;
    cp_report_opts_default(&o);
    o.date = 0;
    o.case_path = case_file;
    unsigned char *pdf;
    if (cp_report_build(w->t, &o, w->ptrs, w->cs.n, &pdf, bytes, err) != CP_OK)
        return -1;
    free(pdf);
    return 0;
}

static int whole(size_t *bytes, cp_error *err)
{
    work w = {0};
    int rc = analyse(&w, err);
    if (rc == 0)
        rc = layout(&w, bytes, err);
    release(&w);
    return rc;
}

/* Peak resident memory of RSS_REPS children, each building the whole
 * report of case_file once, MB. */
static int peak_rss(double *rss, size_t *bytes_out, cp_error *err)
{
    size_t bytes = 0;
    /* a fresh child per run, so that each peak belongs to one report */
    for (int i = 0; i < RSS_REPS; i++) {
        fflush(stdout);
        int fd[2];
        if (pipe(fd) != 0) {
            perror("bench_report: pipe");
            return -1;
        }
        pid_t pid = fork();
        if (pid < 0) {
            perror("bench_report: fork");
            return -1;
        }
        if (pid == 0) {
            /* the child reports its own peak (ru_maxrss, kilobytes on Linux) */
            close(fd[0]);
            struct rusage ru;
            long kb = -1;
            if (whole(&bytes, err) == 0 && getrusage(RUSAGE_SELF, &ru) == 0)
                kb = ru.ru_maxrss;
            ssize_t wr = write(fd[1], &kb, sizeof kb);
            _exit(wr == (ssize_t)sizeof kb && kb > 0 ? 0 : 1);
        }
        close(fd[1]);
        long kb = -1;
        ssize_t rd = read(fd[0], &kb, sizeof kb);
        close(fd[0]);
        int status;
        if (waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0 ||
            rd != (ssize_t)sizeof kb) {
            fprintf(stderr, "bench_report: child failed\n");
            return -1;
        }
        rss[i] = (double)kb / 1024.0;
    }
    (void)bytes; /* the children's sizes stay in the children */
    (void)bytes_out;
    return 0;
}

/* A case with 100 scenarios: striking speeds from 0.5 to 2.5 m/s, every
 * third with the struck car braked at 0.35. */
static int write_case100(const char *path)
{
    FILE *f = fopen(path, "w");
    if (!f)
        return -1;
    fprintf(f, "title = 100 scenarios\n[case]\nname = s000\n[struck]\nmass = 1287 kg\n"
               "speed = 0\n[striking]\nmass = 1637 kg\nspeed = 0.5 m/s\n[contact]\n"
               "k = 73 kN/m\ncd = 96 kN*s/m^2\nd = 3\n");
    for (int i = 1; i < 100; i++)
        fprintf(f, "[scenario s%03d]\nstriking.speed = %.4f m/s\nstruck.brake = %s\n", i,
                0.5 + 2.0 * i / 99.0, i % 3 == 0 ? "0.35" : "0");
    return fclose(f) == 0 ? 0 : -1;
}

int main(void)
{
    cp_error err;
    cp_data_path(case_file, sizeof case_file, "templates", "brach2003.ini");
    size_t bytes = 0;
    double t[REPS];
    for (int i = 0; i < REPS; i++) {
        double t0 = cp_bench_now_ms();
        if (whole(&bytes, &err) != 0) {
            fprintf(stderr, "bench_report: %s\n", err.msg);
            return 1;
        }
        t[i] = cp_bench_now_ms() - t0;
    }
    printf("bench report.brach2003 median %.1f ms (n=%d)\n", cp_bench_median(t, REPS), REPS);

    work w = {0};
    if (analyse(&w, &err) != 0) {
        fprintf(stderr, "bench_report: %s\n", err.msg);
        release(&w);
        return 1;
    }
    for (int i = 0; i < REPS; i++) {
        double t0 = cp_bench_now_ms();
        if (layout(&w, &bytes, &err) != 0) {
            fprintf(stderr, "bench_report: %s\n", err.msg);
            release(&w);
            return 1;
        }
        t[i] = cp_bench_now_ms() - t0;
    }
    release(&w);
    printf("bench report.layout median %.1f ms (n=%d)\n", cp_bench_median(t, REPS), REPS);

    double rss[RSS_REPS];
    size_t child_bytes;
    if (peak_rss(rss, &child_bytes, &err) != 0)
        return 1;
    printf("bench report.peak_rss median %.1f MB (n=%d)\n", cp_bench_median(rss, RSS_REPS), RSS_REPS);
    printf("# report size %zu bytes\n", bytes);

    char dir[] = "/tmp/cp_bench_report_XXXXXX";
    if (!mkdtemp(dir)) {
        perror("bench_report: mkdtemp");
        return 1;
    }
    snprintf(case_file, sizeof case_file, "%s/case100.ini", dir);
    if (write_case100(case_file) != 0) {
        perror("bench_report: case100.ini");
        return 1;
    }
    enum { REPS100 = 3 };
    double t100[REPS100];
    for (int i = 0; i < REPS100; i++) {
        double t0 = cp_bench_now_ms();
        if (whole(&bytes, &err) != 0) {
            fprintf(stderr, "bench_report: 100 scenarios: %s\n", err.msg);
            return 1;
        }
        t100[i] = cp_bench_now_ms() - t0;
    }
    printf("bench report.scenarios100 median %.0f ms (n=%d)\n", cp_bench_median(t100, REPS100),
           REPS100);
    size_t unused;
    if (peak_rss(rss, &unused, &err) != 0)
        return 1;
    printf("bench report.scenarios100_rss median %.1f MB (n=%d)\n",
           cp_bench_median(rss, RSS_REPS), RSS_REPS);
    printf("# 100-scenario report size %zu bytes\n", bytes);
    remove(case_file);
    rmdir(dir);
    return 0;
}
