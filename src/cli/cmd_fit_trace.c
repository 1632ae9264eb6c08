/* cmd_fit_trace.c — `crashpulse fit CASE --trace`: the contact law fitted to
 * the measured test the case names (tracefit.h), as a table or JSON. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "crashpulse/tracefit.h"
#include "crashpulse/traceio.h"

/* A JSON string (quotes, backslashes and control characters escaped). */
static void json_string_print(const char *s)
{
    putchar('"');
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        if (*p == '"' || *p == '\\')
            printf("\\%c", *p);
        else if (*p < 0x20)
            printf("\\u%04x", *p);
        else
            putchar(*p);
    }
    putchar('"');
}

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
        printf("  \"dt_test_kind\": \"%s\",\n", fit.dt_test_contact ? "contact" : "pulse");
        jnum("e_test", fit.e_test, ",\n");
        /* the judgement: the fitted model's pulse against the test's */
        for (int k = 0; k < 2; k++) {
            const char *v = k == 0 ? "struck" : "striking";
            char key[48];
            const struct { const char *name; double val; } q[] = {
                {"peak_accel_model", fit.peak_model[k]}, {"peak_accel_test", fit.peak_test[k]},
                {"duration_model", fit.duration_model[k]}, {"duration_test", fit.duration_test[k]},
                {"dv_model", fit.dv_model[k]},           {"dv_test", fit.dv_test[k]},
            };
            if (!isfinite(fit.peak_test[k]))
                continue;
            for (size_t i = 0; i < sizeof q / sizeof q[0]; i++) {
                snprintf(key, sizeof key, "%s_%s", q[i].name, v);
                jnum(key, q[i].val, ",\n");
            }
        }
        jnum("residual_rel", fit.rms_rel, ",\n");
        printf("  \"quality\": \"%s\",\n", fit.poor ? "poor" : "good");
        printf("  \"undetermined\": [");
        for (int i = 0, k = 0; i < CP_TF_NPARAM; i++)
            if (fit.weak & (1u << i))
                printf("%s\"%s\"", k++ ? ", " : "", cp_tracefit_param_name(i));
        printf("],\n  \"warnings\": [");
        for (size_t i = 0; i < fit.n_warnings; i++) {
            printf("%s\n    ", i ? "," : "");
            json_string_print(fit.warnings[i]);
        }
        printf("%s]\n}\n", fit.n_warnings ? "\n  " : "");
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
        printf("  residual RMS = %.4f g (%.1f %% of the measured peak)\n", fit.residual_rms_g,
               100.0 * fit.rms_rel);
        if (fit.dt_test_contact)
            printf("  Δt (contact, force back to zero): model %.4f s, test %.4f s\n", fit.dt,
                   fit.dt_test);
        else
            printf("  Δt (contact, force back to zero): model %.4f s, test — (the contact's "
                   "end needs both cars measured, or one against a barrier: "
                   "experiment.struck.barrier)\n",
                   fit.dt);
        printf("  e: model %.3f, test ", fit.e);
        if (isfinite(fit.e_test))
            printf("%.3f\n", fit.e_test);
        else
            printf("— (needs both cars measured, or one against a barrier)\n");
        for (int k = 0; k < 2; k++) {
            if (!isfinite(fit.peak_test[k]))
                continue;
            printf("  %s car's pulse, model against test (both filtered and measured alike):\n"
                   "    peak %.2f g against %.2f g; duration (5 %% of peak) %.4f s against "
                   "%.4f s; Δv at its end %.3f m/s against %.3f m/s\n",
                   k == 0 ? "struck" : "striking", fit.peak_model[k] / 9.80665,
                   fit.peak_test[k] / 9.80665, fit.duration_model[k], fit.duration_test[k],
                   fit.dv_model[k], fit.dv_test[k]);
        }
        printf("  %d iterations, %d simulations\n", fit.iterations, fit.simulations);
        if (fit.poor)
            printf("judgement: poor: the model does not reproduce this test\n");
        else
            printf("judgement: good: the fitted model reproduces this test within the limits "
                   "(README \"Fitting the model to a measured pulse\")%s\n",
                   fit.weak ? ", but some parameters are not determined (below)" : "");
        for (size_t i = 0; i < fit.n_warnings; i++)
            printf("warning: %s\n", fit.warnings[i]);
        for (size_t i = 0; m.have1 && i < m.p1.n_warn; i++)
            printf("warning: %s\n", m.p1.warn[i]);
        for (size_t i = 0; m.have2 && i < m.p2.n_warn; i++)
            printf("warning: %s\n", m.p2.warn[i]);
    }
    if (st == CP_OK && (fflush(stdout) != 0 || ferror(stdout)))
        st = cp_error_set(&err, CP_ERR_IO, "cannot write to standard output");
    cp_solver_free(solver);
    cp_measured_free(&m);
    return st == CP_OK ? CP_EXIT_OK : cp_cli_fail(&err);
}

