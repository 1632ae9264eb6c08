/*
 * simulate_case.c — crashpulse used as a library: a case built in code (the
 * paper's test with the struck car braked), one simulation, its contact
 * duration and restitution, and the contact-force figure as a PNG.
 *
 *     cc simulate_case.c $(pkg-config --cflags --libs crashpulse) -o simulate_case
 *     ./simulate_case [DATA_DIR] [force.png]
 *
 * DATA_DIR (fonts/ and templates/) defaults to the one the library was
 * built for; an installed library uses PREFIX/share/crashpulse.
 */
#include <crashpulse.h>

#include <stdio.h>
#include <string.h>

int main(int argc, char **argv)
{
    cp_error err;
    if (cp_version_number() / 10000 != CP_VERSION_MAJOR) {
        fprintf(stderr, "linked crashpulse %s, built against %s\n", cp_version(),
                CP_VERSION_STRING);
        return 1;
    }
    if (argc > 1 && cp_set_data_dir(argv[1], &err) != CP_OK) {
        fprintf(stderr, "%s\n", err.msg);
        return 2;
    }
    const char *png = argc > 2 ? argv[2] : "force.png";

    cp_case c;
    cp_case_default(&c); /* the paper's test without braking */
    c.g = 9.81;
    c.struck.brake = 0.35; /* Table 1, struck car braked */
    snprintf(c.name, sizeof c.name, "struck-braked");

    cp_solver *s = NULL;
    cp_analysis a;
    cp_analysis_init(&a);
    int rc = 1;
    if (cp_solver_new(&s, &err) != CP_OK || cp_analyze(s, &c, CP_SIM_HISTORY, &a, &err) != CP_OK) {
        fprintf(stderr, "%s\n", err.msg);
        goto done;
    }
    printf("crashpulse %s: dt = %.4f s, e = %.4f, dv1 peak = %.3f m/s\n", cp_version(),
           a.nonlinear.dt, a.nonlinear.e, a.nonlinear.dv1_peak);

    const cp_analysis *set[1] = {&a};
    cp_figure *fig = NULL;
    double w, h;
    cp_figure_default_size(CP_FIGURE_FORCE, &w, &h);
    if (cp_figure_build(CP_FIGURE_FORCE, set, 1, NULL, &fig, &err) != CP_OK ||
        cp_cairo_write(fig, png, w, h, 100, &err) != CP_OK) {
        fprintf(stderr, "%s\n", err.msg);
        cp_figure_free(fig);
        goto done;
    }
    cp_figure_free(fig);
    printf("wrote %s\n", png);
    rc = 0;
done:
    cp_analysis_free(&a);
    cp_solver_free(s);
    return rc;
}
