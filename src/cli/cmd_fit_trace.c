/* cmd_fit_trace.c — `crashpulse fit CASE --trace`: the contact law fitted to
 * the measured test the case names (tracefit.h), as a table or JSON. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "crashpulse/tracefit.h"
#include "crashpulse/traceio.h"

/* `fit CASE --trace`: the case's measured test, the fit and its report. */
/* A JSON number, or null for a value that is not finite (no "nan" in JSON). */
static void jnum(const char *key, double v, const char *after)
{
    if (isfinite(v))
        printf("  \"%s\": %.17g%s", key, v, after);
    else
        printf("  \"%s\": null%s", key, after);
}

int cp_cli_fit_trace(const cp_case *c, const char *free_list, const char *vehicle, int json)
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
            {
                char sk[32];
                snprintf(sk, sizeof sk, "stderr_%s", cp_tracefit_param_name(i));
                jnum(cp_tracefit_param_name(i), fit.value[i], ",\n");
                jnum(sk, fit.stderr_[i], ",\n");
            }
        for (int i = 0; i < CP_TF_NPARAM; i++)
            if (!(fit.free & (1u << i)))
                jnum(cp_tracefit_param_name(i), fit.value[i], ",\n");
        printf("  \"free\": [");
        for (int i = 0, k = 0; i < CP_TF_NPARAM; i++)
            if (fit.free & (1u << i))
                printf("%s\"%s\"", k++ ? ", " : "", cp_tracefit_param_name(i));
        printf("],\n  \"vehicle\": \"%s\",\n", fit.vehicle == 1 ? "struck" : fit.vehicle == 2 ? "striking" : "both");
        jnum("residual_rms", fit.residual_rms_g, ",\n");
        jnum("residual_rms_si", fit.residual_rms_g * 9.80665, ",\n");
        printf("  \"samples\": %zu,\n", fit.n_residuals);
        jnum("window", fit.t_window, ",\n");
        printf("  \"iterations\": %d,\n  \"simulations\": %d,\n", fit.iterations, fit.simulations);
        jnum("dt", fit.dt, ",\n");
        jnum("e", fit.e, ",\n");
        jnum("dt_test", fit.dt_test, ",\n");
        jnum("e_test", fit.e_test, "\n}\n");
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

