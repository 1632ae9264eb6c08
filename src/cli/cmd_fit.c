/* cmd_fit.c — `crashpulse fit`: reconstruction of k and cd from a target
 * contact duration and restitution (MODEL.md "Reconstruction"). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "crashpulse/fit.h"
#include "crashpulse/output.h"
#include "crashpulse/analysis.h"
#include "crashpulse/units.h"

static void help(void)
{
    printf("usage: crashpulse fit --dt T --e E [CASE] [--scenario NAME] [--set K=V]...\n"
           "                      [--format table|json] [-o FILE]\n\n"
           "Find the stiffness k and damping cd of the nonlinear contact model for which\n"
           "the simulated collision has contact duration T (s) and restitution E, with\n"
           "the masses, speeds, braking and exponents a, b, c, d of the case (default:\n"
           "the paper's test without braking).\n\n"
           "  --dt T          target contact duration, s (bare number or with unit: \"186 ms\")\n"
           "  --e E           target coefficient of restitution, 0 < E < 1\n"
           "  --format FMT    table (default) or json: {\"k\", \"cd\", \"dt\", \"e\", ...} in SI\n"
           "  -o FILE         write to FILE (complete or not at all) instead of standard output\n\n"
           "       crashpulse fit CASE --trace [--free k,cd,a,b,c,d] [--vehicle struck|striking|both]\n"
           "                      [--scenario NAME] [--set K=V]... [--format table|json]\n\n"
           "Fit the contact law to the measured test the case names ([experiment] trace):\n"
           "least squares on the model's against the filtered measured acceleration over the\n"
           "pulse (GSL gsl_multifit_nlinear).\n\n"
           "  --free LIST     parameters to fit (default k,cd); the others as the case gives\n"
           "  --vehicle V     whose acceleration: struck, striking or both (default: those\n"
           "                  measured)\n\n"
           "The fit is judged against the test (README \"Fitting the model to a measured\n"
           "pulse\"): \"judgement: poor\" and a warning when the fitted model does not\n"
           "reproduce it (residual RMS over 10 %% of the measured peak; peak, pulse\n"
           "duration, Δt off by over 20 %%; Δv by over 10 %%; e by over 0.10), and a warning\n"
           "for each freed parameter not determined by the test or at the edge of its\n"
           "range. JSON: \"quality\", \"warnings\", \"undetermined\".\n");
}

int cp_cmd_fit(int argc, char **argv)
{
    cp_cli_case opt = {0};
    const char *format = "table", *dt_text = NULL, *e_text = NULL, *out = NULL;
    const char *free_list = NULL, *vehicle = NULL;
    int trace = 0;
    for (int i = 1; i < argc;) {
        const char *a = argv[i];
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            help();
            return CP_EXIT_OK;
        }
        if (strcmp(a, "--trace") == 0) {
            trace = 1;
            i++;
            continue;
        }
        const char **slot = NULL;
        size_t len = 0;
        if (strncmp(a, "--dt", 4) == 0 && (a[4] == '\0' || a[4] == '='))
            slot = &dt_text, len = 4;
        else if (strncmp(a, "--e", 3) == 0 && (a[3] == '\0' || a[3] == '='))
            slot = &e_text, len = 3;
        else if (strncmp(a, "--format", 8) == 0 && (a[8] == '\0' || a[8] == '='))
            slot = &format, len = 8;
        else if (strcmp(a, "-o") == 0)
            slot = &out, len = 2;
        else if (strncmp(a, "--free", 6) == 0 && (a[6] == '\0' || a[6] == '='))
            slot = &free_list, len = 6;
        else if (strncmp(a, "--vehicle", 9) == 0 && (a[9] == '\0' || a[9] == '='))
            slot = &vehicle, len = 9;
        if (slot) {
            if (a[len] == '=') {
                *slot = a + len + 1;
                i++;
            } else if (i + 1 < argc) {
                *slot = argv[i + 1];
                i += 2;
            } else {
                return cp_cli_usage("fit", "%s needs a value", a);
            }
            continue;
        }
        int r = cp_cli_case_arg(&opt, argc, argv, &i);
        if (r < 0)
            return CP_EXIT_USAGE;
        if (r == 0)
            return cp_cli_usage("fit", "unknown option '%s'", a);
    }
    if (trace && (dt_text || e_text))
        return cp_cli_usage("fit", "--trace fits the measured pulse: give it without --dt and --e");
    if (!trace && (free_list || vehicle))
        return cp_cli_usage("fit", "--free and --vehicle go with --trace");
    if (!trace && (!dt_text || !e_text))
        return cp_cli_usage("fit", "both --dt and --e are required (or --trace)");
    int json;
    if (strcmp(format, "table") == 0)
        json = 0;
    else if (strcmp(format, "json") == 0)
        json = 1;
    else
        return cp_cli_usage("fit", "--format: expected table or json, found '%s'", format);

    cp_caseset cs;
    size_t *sel, n_sel;
    int rc = cp_cli_load(&opt, NULL, &cs, &sel, &n_sel);
    if (rc != CP_EXIT_OK)
        return rc;
    const cp_case *c = &cs.cases[sel[0]];
    if (trace) {
        rc = cp_cli_fit_trace(c, free_list, vehicle, json);
        free(sel);
        cp_caseset_free(&cs);
        return rc;
    }
    cp_error err;
    cp_error_clear(&err);
    double dt, e;
    cp_status st = cp_units_parse(dt_text, CP_DIM_TIME, c->g, &dt, &err);
    if (st != CP_OK)
        cp_error_prefix(&err, "--dt: ");
    if (st == CP_OK && (st = cp_units_parse(e_text, CP_DIM_NONE, c->g, &e, &err)) != CP_OK)
        cp_error_prefix(&err, "--e: ");
    if (st == CP_OK && !(dt > 0.0 && dt <= 10.0))
        st = cp_error_set(&err, CP_ERR_INPUT, "--dt: expected a duration in (0, 10] s, found %s",
                          dt_text);
    if (st == CP_OK && !(e > 0.0 && e < 1.0))
        st = cp_error_set(&err, CP_ERR_INPUT, "--e: expected a restitution in (0, 1), found %s",
                          e_text);
    cp_solver *solver = NULL;
    cp_fit fit;
    memset(&fit, 0, sizeof fit);
    if (st == CP_OK)
        st = cp_solver_new(&solver, &err);
    if (st == CP_OK && (st = cp_fit_solve(solver, c, dt, e, &fit, &err)) == CP_ERR_INPUT)
        /* the case was checked: bad input now is the target's */
        cp_error_prefix(&err, "--dt %s: ", dt_text);
    cp_cli_out o;
    if (st == CP_OK && (st = cp_cli_out_begin(&o, out, &err)) == CP_OK)
        st = cp_cli_out_end(&o, cp_output_fit_result(o.fp, c, dt, e, &fit, json, &err), &err);
    char warning[CP_WARNING_MAX];
    if (st == CP_OK && cp_fit_target_warning(dt, e, warning, sizeof warning))
        fprintf(stderr, "crashpulse: warning: %s\n", warning);
    rc = st == CP_OK ? CP_EXIT_OK : cp_cli_fail(&err);
    cp_solver_free(solver);
    free(sel);
    cp_caseset_free(&cs);
    return rc;
}
