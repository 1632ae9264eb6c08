/* bench_report.c — the default report of templates/brach2003.ini: every
 * scenario, every figure as vector graphics, serialised in memory.
 *
 *   bench report.brach2003 median X ms (n=N)   case load, all models, layout, PDF
 *   bench report.layout median X ms (n=N)      layout and PDF only (analyses reused)
 *   bench report.peak_rss median X MB (n=N)    peak resident memory of a child
 *                                              process building the whole report
 *                                              (getrusage ru_maxrss)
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

static int analyse(work *w, cp_error *err)
{
    char ini[CP_PATH_MAX];
    cp_data_path(ini, sizeof ini, "templates", "brach2003.ini");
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
    char ini[CP_PATH_MAX];
    o.case_path = cp_data_path(ini, sizeof ini, "templates", "brach2003.ini");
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

int main(void)
{
    cp_error err;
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

    /* a fresh child per run, so that each peak belongs to one report */
    double rss[RSS_REPS];
    for (int i = 0; i < RSS_REPS; i++) {
        fflush(stdout);
        int fd[2];
        if (pipe(fd) != 0) {
            perror("bench_report: pipe");
            return 1;
        }
        pid_t pid = fork();
        if (pid < 0) {
            perror("bench_report: fork");
            return 1;
        }
        if (pid == 0) {
            /* the child reports its own peak (ru_maxrss, kilobytes on Linux) */
            close(fd[0]);
            struct rusage ru;
            long kb = -1;
            if (whole(&bytes, &err) == 0 && getrusage(RUSAGE_SELF, &ru) == 0)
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
            return 1;
        }
        rss[i] = (double)kb / 1024.0;
    }
    printf("bench report.peak_rss median %.1f MB (n=%d)\n", cp_bench_median(rss, RSS_REPS), RSS_REPS);
    printf("# report size %zu bytes\n", bytes);
    return 0;
}
