/* bench_plot.c — drawing speed of the plot layer and the paper's figures.
 *
 *   bench plot.summary.png200 median X ms (n=N)  summary figure of the
 *                            no-braking case (three panels, ~400 points a
 *                            series) built and drawn as PNG at 200 dpi
 *   bench plot.summary.pdf   median X ms (n=N)   the same as PDF
 *   bench plot.summary.svg   median X ms (n=N)   the same as SVG
 *   bench plot.summary.FMT.size median X bytes (n=1)  size of each of them
 *   bench figures.all        median X ms (n=N)   cp_figures_paper: every
 *                            paper figure, PNG (200 dpi) and PDF, with the
 *                            simulations and the atomic writes (fsync)
 *
 * The plot.* figures are encoded into /dev/null, so the time is building,
 * drawing and encoding, not the disk. Targets: PNG <= 10 ms, PDF <= 5 ms.
 */
#include "support/benchutil.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "crashpulse/analysis.h"
#include "crashpulse/cairo_out.h"
#include "crashpulse/figures.h"
#include "crashpulse/fileio.h"

#define REPS 41
#define REPS_ALL 5

/* Draw the summary figure once in format fmt into sink (NULL: /dev/null);
 * *bytes (if not NULL) gets the size written. */
static int draw_once_to(const cp_analysis *a, cp_cairo_format fmt, FILE *out, long *bytes,
                        cp_error *err)
{
    const cp_analysis *one[1] = {a};
    cp_figure *fig;
    if (cp_figure_build(CP_FIGURE_SUMMARY, one, 1, NULL, &fig, err) != CP_OK)
        return -1;
    double w, h;
    cp_figure_default_size(CP_FIGURE_SUMMARY, &w, &h);
    FILE *sink = out ? out : fopen("/dev/null", "wb");
    cp_cairo *c;
    int rc = -1;
    if (sink && cp_cairo_open(&c, fmt, sink, w, h, 200.0, err) == CP_OK) {
        if (cp_figure_render(fig, cp_cairo_canvas(c), 0, 0, w, h, err) == CP_OK)
            rc = cp_cairo_finish(c, err) == CP_OK ? 0 : -1;
        else
            cp_cairo_free(c);
    }
    if (bytes)
        *bytes = sink ? ftell(sink) : -1;
    if (sink && !out)
        fclose(sink);
    cp_figure_free(fig);
    return rc;
}

static int draw_once(const cp_analysis *a, cp_cairo_format fmt, cp_error *err)
{
    return draw_once_to(a, fmt, NULL, NULL, err);
}

int main(void)
{
    cp_error err;
    cp_solver *s;
    if (cp_solver_new(&s, &err) != CP_OK) {
        fprintf(stderr, "bench_plot: %s\n", err.msg);
        return 1;
    }
    cp_case c;
    cp_case_default(&c);
    c.sim.sample = c.sim.t_end / 400.0; /* ~400 points a series */
    cp_analysis an;
    cp_analysis_init(&an);
    if (cp_analyze(s, &c, CP_SIM_HISTORY, &an, &err) != CP_OK) {
        fprintf(stderr, "bench_plot: %s\n", err.msg);
        return 1;
    }
    static const char *const names[3] = {"png200", "pdf", "svg"};
    double t[REPS];
    for (int f = 0; f < 3; f++) {
        for (int i = 0; i < REPS; i++) {
            double t0 = cp_bench_now_ms();
            if (draw_once(&an, (cp_cairo_format)f, &err) != 0) {
                fprintf(stderr, "bench_plot: %s\n", err.msg);
                return 1;
            }
            t[i] = cp_bench_now_ms() - t0;
        }
        printf("bench plot.summary.%s median %.3f ms (n=%d) [%zu points a series]\n", names[f],
               cp_bench_median(t, REPS), REPS, an.nonlinear.hist.n);
    }
    /* Output sizes, so a faster encoder cannot quietly cost file size. */
    for (int f = 0; f < 3; f++) {
        FILE *tmp = tmpfile();
        long bytes = -1;
        if (!tmp || draw_once_to(&an, (cp_cairo_format)f, tmp, &bytes, &err) != 0) {
            fprintf(stderr, "bench_plot: %s\n", tmp ? err.msg : "no temporary file");
            return 1;
        }
        fclose(tmp);
        printf("bench plot.summary.%s.size median %ld bytes (n=1)\n", names[f], bytes);
    }
    cp_analysis_free(&an);
    cp_solver_free(s);

    char dir[] = "/tmp/crashpulse-bench-XXXXXX";
    if (!mkdtemp(dir)) {
        perror("bench_plot: mkdtemp");
        return 1;
    }
    char ini[CP_PATH_MAX];
    cp_data_path(ini, sizeof ini, "templates", "brach2003.ini");
    cp_caseset cs;
    if (cp_caseset_load(&cs, ini, NULL, 0, &err) != CP_OK) {
        fprintf(stderr, "bench_plot: %s\n", err.msg);
        return 1;
    }
    double ta[REPS_ALL];
    size_t nfiles = 0;
    for (int i = 0; i < REPS_ALL; i++) {
        double t0 = cp_bench_now_ms();
        if (cp_figures_paper(&cs, dir, 200.0, &nfiles, &err) != CP_OK) {
            fprintf(stderr, "bench_plot: %s\n", err.msg);
            return 1;
        }
        ta[i] = cp_bench_now_ms() - t0;
    }
    printf("bench figures.all median %.1f ms (n=%d) [%zu files]\n", cp_bench_median(ta, REPS_ALL),
           REPS_ALL, nfiles);
    cp_caseset_free(&cs);
    /* Remove what the benchmark wrote: the files it named, then the directory. */
    static const char *const stems[] = {"fig02_03_restitution_duration", "fig06_force",
                                        "fig07_linear", "fig08_struck_braked_f035",
                                        "fig09_struck_braked_f050",
                                        "fig10_velocity_struck_braked", "fig13_pulse_shapes",
                                        "fig14_striking_braked"};
    for (size_t k = 0; k < sizeof stems / sizeof stems[0]; k++) {
        char p[CP_PATH_MAX + 64];
        snprintf(p, sizeof p, "%s/%s.png", dir, stems[k]);
        remove(p);
        snprintf(p, sizeof p, "%s/%s.pdf", dir, stems[k]);
        remove(p);
    }
    rmdir(dir);
    return 0;
}
