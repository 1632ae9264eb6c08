/* cmd_fit.c — `crashpulse fit`: reconstruction of k and cd from a target
 * contact duration and restitution (MODEL.md "Reconstruction"). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "crashpulse/fit.h"
#include "crashpulse/output.h"
#include "crashpulse/analysis.h"
#include "crashpulse/units.h"
#include "crashpulse/tracefit.h"
#include "crashpulse/traceio.h"

static void help(void)
{
    printf("usage: crashpulse fit --dt T --e E [CASE] [--scenario NAME] [--set K=V]...\n"
           "                      [--format table|json]\n\n"
           "Find the stiffness k and damping cd of the nonlinear contact model for which\n"
           "the simulated collision has contact duration T (s) and restitution E, with\n"
           "the masses, speeds, braking and exponents a, b, c, d of the case (default:\n"
           "the paper's test without braking).\n\n"
           "  --dt T          target contact duration, s (bare number or with unit: \"186 ms\")\n"
           "  --e E           target coefficient of restitution, 0 < E < 1\n"
           "  --format FMT    table (default) or json: {\"k\", \"cd\", \"dt\", \"e\", ...} in SI\n\n"
           "       crashpulse fit CASE --trace [--free k,cd,a,b,c,d] [--vehicle struck|striking|both]\n"
           "                      [--scenario NAME] [--set K=V]... [--format table|json]\n\n"
           "Fit the contact law to the measured test the case names ([experiment] trace):\n"
           "least squares on the model's against the filtered measured acceleration over the\n"
           "pulse (GSL gsl_multifit_nlinear).\n\n"
           "  --free LIST     parameters to fit (default k,cd); the others as the case gives\n"
           "  --vehicle V     whose acceleration: struck, striking or both (default: those\n"
           "                  measured)\n");
}

/* `fit CASE --trace`: the case's measured test, the fit and its report. */
static int fit_trace(const cp_case *c, const char *free_list, const char *vehicle, int json)
{
    cp_error err;
    cp_error_clear(&err);
    cp_tracefit_opts o;
    cp_tracefit_opts_default(&o);
    if (free_list && cp_tracefit_parse_free(free_list, &o.free, &err) != CP_OK)
        return cp_cli_usage("fit", "--free: %s", err.msg);
    if (vehicle) {
        if (strcmp(vehicle, "struck") == 0)
            o.vehicle = 1;
        else if (strcmp(vehicle, "striking") == 0)
            o.vehicle = 2;
        else if (strcmp(vehicle, "both") == 0)
            o.vehicle = 3;
        else
            return cp_cli_usage("fit", "--vehicle: expected struck, striking or both, found '%s'",
                                vehicle);
    }
    if (!c->experiment.trace[0])
        return cp_cli_usage("fit", "--trace: the case names no measured test (give "
                                   "experiment.trace and a channel)");
    cp_measured m;
    cp_measured_init(&m);
    cp_status st = cp_measured_load(c, &m, &err);
    cp_solver *solver = NULL;
    if (st == CP_OK)
        st = cp_solver_new(&solver, &err);
    cp_tracefit fit;
    memset(&fit, 0, sizeof fit);
    if (st == CP_OK)
        st = cp_tracefit_solve(solver, c, &m, &o, &fit, &err);
    if (st == CP_OK && json) {
        printf("{\n  \"crashpulse\": \"%s\",\n", CP_VERSION);
        for (int i = 0; i < CP_TF_NPARAM; i++)
            if (fit.free & (1u << i))
                printf("  \"%s\": %.17g,\n  \"stderr_%s\": %.17g,\n", cp_tracefit_param_name(i),
                       fit.value[i], cp_tracefit_param_name(i), fit.stderr_[i]);
        for (int i = 0; i < CP_TF_NPARAM; i++)
            if (!(fit.free & (1u << i)))
                printf("  \"%s\": %.17g,\n", cp_tracefit_param_name(i), fit.value[i]);
        printf("  \"free\": [");
        for (int i = 0, k = 0; i < CP_TF_NPARAM; i++)
            if (fit.free & (1u << i))
                printf("%s\"%s\"", k++ ? ", " : "", cp_tracefit_param_name(i));
        printf("],\n  \"vehicle\": \"%s\",\n", fit.vehicle == 1 ? "struck" : fit.vehicle == 2 ? "striking" : "both");
        printf("  \"residual_rms\": %.17g,\n  \"residual_rms_si\": %.17g,\n", fit.residual_rms_g,
               fit.residual_rms_g * 9.80665);
        printf("  \"samples\": %zu,\n  \"window\": %.17g,\n", fit.n_residuals, fit.t_window);
        printf("  \"iterations\": %d,\n  \"simulations\": %d,\n", fit.iterations, fit.simulations);
        printf("  \"dt\": %.17g,\n  \"e\": %.17g,\n", fit.dt, fit.e);
        if (isfinite(fit.dt_test))
            printf("  \"dt_test\": %.17g,\n", fit.dt_test);
        else
            printf("  \"dt_test\": null,\n");
        if (isfinite(fit.e_test))
            printf("  \"e_test\": %.17g\n}\n", fit.e_test);
        else
            printf("  \"e_test\": null\n}\n");
    } else if (st == CP_OK) {
        printf("fit of the nonlinear model to the measured pulse (%s; %zu samples, 0 to %.4f s)\n",
               fit.vehicle == 1 ? "struck car" : fit.vehicle == 2 ? "striking car" : "both cars",
               fit.n_residuals, fit.t_window);
        printf("  %s\n", m.note);
        for (int i = 0; i < CP_TF_NPARAM; i++) {
            int f = (fit.free & (1u << i)) != 0;
            if (i == CP_TF_K)
                printf("  k   = %.6g N/m^a", fit.value[i]);
            else if (i == CP_TF_CD)
                printf("  c'd = %.6g N·s^b/m^(b+c)", fit.value[i]);
            else
                printf("  %-3s = %.6g", cp_tracefit_param_name(i), fit.value[i]);
            if (f)
                printf("  (standard error %.3g)\n", fit.stderr_[i]);
            else
                printf("  (fixed)\n");
        }
        printf("  residual RMS = %.4f g\n", fit.residual_rms_g);
        printf("  Δt: model %.4f s, test %s", fit.dt, "");
        if (isfinite(fit.dt_test))
            printf("%.4f s%s\n", fit.dt_test,
                   isfinite(fit.e_test) ? "" : " (pulse start to end, 5 % of its peak)");
        else
            printf("—\n");
        printf("  e: model %.3f, test ", fit.e);
        if (isfinite(fit.e_test))
            printf("%.3f\n", fit.e_test);
        else
            printf("— (needs both cars measured)\n");
        printf("  %d iterations, %d simulations\n", fit.iterations, fit.simulations);
    }
    if (st == CP_OK && (fflush(stdout) != 0 || ferror(stdout)))
        st = cp_error_set(&err, CP_ERR_IO, "cannot write to standard output");
    cp_solver_free(solver);
    cp_measured_free(&m);
    return st == CP_OK ? CP_EXIT_OK : cp_cli_fail(&err);
}

int cp_cmd_fit(int argc, char **argv)
{
    cp_cli_case opt = {0};
    const char *format = "table", *dt_text = NULL, *e_text = NULL;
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
        rc = fit_trace(c, free_list, vehicle, json);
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
    if (st == CP_OK)
        st = cp_fit_solve(solver, c, dt, e, &fit, &err);
    if (st == CP_OK)
        st = cp_output_fit_result(stdout, c, dt, e, &fit, json, &err);
    char warning[CP_WARNING_MAX];
    if (st == CP_OK && cp_fit_target_warning(dt, e, warning, sizeof warning))
        fprintf(stderr, "crashpulse: warning: %s\n", warning);
    if (st == CP_OK && (fflush(stdout) != 0 || ferror(stdout)))
        st = cp_error_set(&err, CP_ERR_IO, "cannot write to standard output");
    rc = st == CP_OK ? CP_EXIT_OK : cp_cli_fail(&err);
    cp_solver_free(solver);
    free(sel);
    cp_caseset_free(&cs);
    return rc;
}
