/* common.c — option handling shared by the case-driven commands (cli.h). */
#include "cli/cli.h"
#include "crashpulse/tracefit.h"
#include "crashpulse/traceio.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int cp_cli_fail(const cp_error *err)
{
    fprintf(stderr, "crashpulse: %s\n", err->msg[0] ? err->msg : cp_status_str(err->status));
    return cp_status_exit_code(err->status);
}

int cp_cli_usage(const char *cmd, const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "crashpulse %s: ", cmd);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fprintf(stderr, "\n(see 'crashpulse %s --help')\n", cmd);
    return CP_EXIT_USAGE;
}

int cp_cli_parse_double(const char *cmd, const char *opt, const char *text, double *out)
{
    char *end = NULL;
    errno = 0;
    double v = strtod(text, &end);
    if (end == text || *end != '\0' || errno != 0 || !isfinite(v)) {
        cp_cli_usage(cmd, "%s: expected a number, found '%s'", opt, text);
        return -1;
    }
    *out = v;
    return 0;
}

/* Value of an option given as "--opt VALUE" or "--opt=VALUE". */
static const char *opt_value(const char *name, int argc, char **argv, int *i, int *matched)
{
    size_t n = strlen(name);
    const char *a = argv[*i];
    *matched = 0;
    if (strncmp(a, name, n) != 0)
        return NULL;
    if (a[n] == '=') {
        *matched = 1;
        return a + n + 1;
    }
    if (a[n] != '\0')
        return NULL;
    *matched = 1;
    if (*i + 1 >= argc)
        return NULL;
    (*i)++;
    return argv[*i];
}

int cp_cli_case_arg(cp_cli_case *o, int argc, char **argv, int *i)
{
    int m;
    const char *v;
    const char *cmd = argv[0];
    if ((v = opt_value("--set", argc, argv, i, &m)) || m) {
        if (!v) {
            cp_cli_usage(cmd, "--set needs a value: --set section.key=value");
            return -1;
        }
        if (!strchr(v, '=')) {
            cp_cli_usage(cmd, "--set %s: expected section.key=value", v);
            return -1;
        }
        if (o->n_sets >= CP_CLI_MAX_SETS) {
            cp_cli_usage(cmd, "more than %d --set options", CP_CLI_MAX_SETS);
            return -1;
        }
        o->sets[o->n_sets++] = v;
        (*i)++;
        return 1;
    }
    if ((v = opt_value("--scenario", argc, argv, i, &m)) || m) {
        if (!v) {
            cp_cli_usage(cmd, "--scenario needs a name (or 'all')");
            return -1;
        }
        o->scenario = v;
        (*i)++;
        return 1;
    }
    if (strcmp(argv[*i], "--verbose") == 0 || strcmp(argv[*i], "-v") == 0) {
        o->verbose = 1;
        (*i)++;
        return 1;
    }
    const char *a = argv[*i];
    if (a[0] != '-' || strcmp(a, "-") == 0) {
        if (o->case_path) {
            cp_cli_usage(cmd, "more than one case file: '%s' and '%s'", o->case_path, a);
            return -1;
        }
        o->case_path = a;
        (*i)++;
        return 1;
    }
    return 0;
}

int cp_cli_load(const cp_cli_case *o, const char *default_scenario, cp_caseset *cs,
                size_t **sel, size_t *n_sel)
{
    cp_error err;
    *sel = NULL;
    *n_sel = 0;
    const char *want = o->scenario ? o->scenario : default_scenario;
    /* only the scenarios asked for are built (caseio.h) */
    if (cp_caseset_load_select(cs, o->case_path, o->sets, o->n_sets,
                               want ? want : CP_CASESET_BASE_ONLY, &err) != CP_OK)
        return cp_cli_fail(&err);
    size_t *idx = calloc(cs->n, sizeof *idx);
    if (!idx) {
        cp_caseset_free(cs);
        cp_error_set(&err, CP_ERR_NOMEM, "out of memory");
        return cp_cli_fail(&err);
    }
    if (want && strcmp(want, "all") == 0) {
        for (size_t k = 0; k < cs->n; k++)
            idx[k] = k;
        *n_sel = cs->n;
    } else {
        /* the base case, or the one scenario built beside it */
        idx[0] = want && cs->n > 1 ? 1 : 0;
        *n_sel = 1;
    }
    *sel = idx;
    return CP_EXIT_OK;
}

/* "12 MiB", "3.2 GiB": a size for a message. */
static void bytes_text(double b, char *buf, size_t n)
{
    if (b >= 1024.0 * 1024.0 * 1024.0)
        snprintf(buf, n, "%.1f GiB", b / (1024.0 * 1024.0 * 1024.0));
    else
        snprintf(buf, n, "%.0f MiB", b / (1024.0 * 1024.0));
}

cp_status cp_cli_check_budget(const cp_caseset *cs, const size_t *sel, size_t n_sel,
                              unsigned flags, cp_error *err)
{
    double samples = 0.0, bytes = 0.0, steps = 0.0;
    size_t worst_s = 0, worst_r = 0; /* the scenario asking most of each */
    double most_s = -1.0, most_r = -1.0;
    for (size_t k = 0; k < n_sel; k++) {
        cp_analysis_cost c;
        cp_analysis_estimate(&cs->cases[sel[k]], flags, &c);
        samples += c.samples;
        bytes += c.bytes;
        steps += c.rkg_steps;
        if (c.samples > most_s) {
            most_s = c.samples;
            worst_s = sel[k];
        }
        if (c.rkg_steps > most_r) {
            most_r = c.rkg_steps;
            worst_r = sel[k];
        }
    }
    char need[32], cap[32];
    if (samples > CP_BUDGET_SAMPLES) {
        const cp_case *c = &cs->cases[worst_s];
        bytes_text(bytes, need, sizeof need);
        bytes_text(CP_BUDGET_SAMPLES * CP_ANALYSIS_BYTES_PER_SAMPLE, cap, sizeof cap);
        return cp_error_set(err, CP_ERR_INPUT,
                            "sim.sample = %.6g s up to sim.end = %.6g s%s%s: this command would "
                            "keep about %.0f time-history samples (about %s of memory); a "
                            "command keeps at most %.0f (about %s): raise sim.sample or "
                            "shorten sim.end",
                            c->sim.sample, c->sim.t_end, n_sel > 1 ? " in scenario " : "",
                            n_sel > 1 ? c->name : "", samples, need, CP_BUDGET_SAMPLES, cap);
    }
    if (steps > CP_BUDGET_RKG_STEPS) {
        const cp_case *c = &cs->cases[worst_r];
        return cp_error_set(err, CP_ERR_INPUT,
                            "sim.rkg_step = %.6g s up to sim.end = %.6g s%s%s: this command "
                            "would take about %.3g Runge-Kutta-Gill steps; a command takes at "
                            "most %.0e (about 15 s): raise sim.rkg_step or shorten sim.end",
                            c->sim.rkg_step, c->sim.t_end, n_sel > 1 ? " in scenario " : "",
                            n_sel > 1 ? c->name : "", steps, CP_BUDGET_RKG_STEPS);
    }
    return CP_OK;
}

cp_status cp_cli_analyze(const cp_caseset *cs, const size_t *sel, size_t n_sel,
                         unsigned flags, cp_cli_runs *out, cp_error *err)
{
    out->n = 0;
    cp_status bst = cp_cli_check_budget(cs, sel, n_sel, flags, err);
    if (bst != CP_OK)
        return bst;
    out->an = calloc(n_sel ? n_sel : 1, sizeof *out->an);
    out->ptrs = calloc(n_sel ? n_sel : 1, sizeof *out->ptrs);
    if (!out->an || !out->ptrs)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory");
    cp_solver *solver = NULL;
    cp_status st = cp_solver_new(&solver, err);
    for (size_t k = 0; st == CP_OK && k < n_sel; k++) {
        const cp_case *c = &cs->cases[sel[k]];
        cp_analysis_init(&out->an[k]);
        out->n = k + 1;
        out->ptrs[k] = &out->an[k];
        /* a measured test: its values fill the experiment column the case
         * leaves empty, before the models (linear curves may target them) */
        cp_measured *m = NULL;
        cp_case *work = NULL;
        unsigned filled = 0;
        if (c->experiment.trace[0]) {
            m = malloc(sizeof *m);
            work = malloc(sizeof *work);
            if (!m || !work) {
                free(m);
                free(work);
                st = cp_error_set(err, CP_ERR_NOMEM, "out of memory");
                break;
            }
            cp_measured_init(m);
            if ((st = cp_measured_load(c, m, err)) != CP_OK) {
                cp_measured_free(m);
                free(m);
                free(work);
                cp_error_prefix(err, "scenario %s: ", c->name);
                break;
            }
            *work = *c;
            filled = cp_measured_fill_experiment(m, work);
            c = work;
        }
        st = cp_analyze(solver, c, flags, &out->an[k], err);
        if (m)
            cp_analysis_attach_measured(&out->an[k], m, filled);
        if (st == CP_OK && m && c->experiment.fit[0]) {
            /* the report shows the law fitted to the trace: a fit that
             * does not converge is reported there, not fatal */
            cp_tracefit_opts fo;
            cp_tracefit_opts_default(&fo);
            cp_tracefit_parse_free(c->experiment.fit, &fo.free, NULL);
            cp_tracefit *tf = malloc(sizeof *tf);
            cp_error ferr;
            if (!tf) {
                st = cp_error_set(err, CP_ERR_NOMEM, "out of memory");
            } else if (cp_tracefit_solve(solver, c, m, &fo, tf, &ferr) == CP_OK) {
                out->an[k].trace_fit = tf;
            } else {
                free(tf);
                snprintf(out->an[k].trace_fit_msg, sizeof out->an[k].trace_fit_msg, "%s",
                         ferr.msg);
            }
        }
        if (st != CP_OK)
            cp_error_prefix(err, "scenario %s: ", c->name);
        free(work);
    }
    cp_solver_free(solver);
    return st;
}

void cp_cli_runs_free(cp_cli_runs *r)
{
    for (size_t k = 0; k < r->n; k++)
        cp_analysis_free(&r->an[k]);
    free(r->an);
    free(r->ptrs);
    r->an = NULL;
    r->ptrs = NULL;
    r->n = 0;
}

static int cli_is_output_opt(const char *a, const char *const *outputs, int *inline_value)
{
    for (size_t k = 0; outputs && outputs[k]; k++) {
        size_t l = strlen(outputs[k]);
        if (strcmp(a, outputs[k]) == 0) {
            *inline_value = 0;
            return 1;
        }
        if (strncmp(a, outputs[k], l) == 0 && a[l] == '=') {
            *inline_value = 1;
            return 1;
        }
    }
    return 0;
}

char *cp_cli_command_line(int argc, char **argv, const char *const *outputs)
{
    size_t cap = 16;
    for (int i = 0; i < argc; i++)
        cap += 4 * strlen(argv[i]) + 3;
    char *out = malloc(cap);
    if (!out)
        return NULL;
    size_t o = (size_t)snprintf(out, cap, "crashpulse");
    int hide_next = 0;
    char opt_buf[64];
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        int inl = 0;
        if (hide_next) {
            a = "OUTPUT";
            hide_next = 0;
        } else if (i > 0 && cli_is_output_opt(a, outputs, &inl)) {
            if (inl) {
                snprintf(opt_buf, sizeof opt_buf, "%.*s=OUTPUT", (int)(strchr(a, '=') - a), a);
                a = opt_buf;
            } else {
                hide_next = 1;
            }
        }
        int plain = a[0] != '\0';
        for (const char *p = a; *p; p++)
            if (!(isalnum((unsigned char)*p) || strchr("-_./=:,+@%", *p)))
                plain = 0;
        out[o++] = ' ';
        if (plain) {
            size_t l = strlen(a);
            memcpy(out + o, a, l);
            o += l;
            continue;
        }
        /* single quotes, a ' inside written as '\'' */
        out[o++] = '\'';
        for (const char *p = a; *p; p++) {
            if (*p == '\'') {
                memcpy(out + o, "'\\''", 4);
                o += 4;
            } else {
                out[o++] = *p;
            }
        }
        out[o++] = '\'';
    }
    out[o] = '\0';
    return out;
}

void cp_cli_verbose(const cp_cli_runs *runs)
{
    for (size_t k = 0; k < runs->n; k++) {
        const cp_analysis *a = &runs->an[k];
        const char *name = a->input.name;
        fprintf(stderr, "crashpulse: %s: nonlinear run: %ld steps, %zu events\n", name,
                a->nonlinear.steps, a->nonlinear.n_events);
        if (!a->have_lin_a)
            fprintf(stderr, "crashpulse: %s: linear curve A: %s\n", name, a->lin_a_msg);
        if (!a->have_lin_b)
            fprintf(stderr, "crashpulse: %s: linear curve B: %s\n", name, a->lin_b_msg);
        if (a->lin_b_detail[0])
            fprintf(stderr, "crashpulse: %s: linear curve B, solver: %s\n", name,
                    a->lin_b_detail);
        for (size_t i = 0; i < a->n_warnings; i++)
            fprintf(stderr, "crashpulse: %s: warning: %s\n", name, a->warnings[i]);
    }
}

int cp_cli_units(const char *cmd, const char *text, cp_output_units *out)
{
    static const struct { const char *name; cp_output_units u; } names[] = {
        {"si", CP_UNITS_SI}, {"us", CP_UNITS_US}, {"both", CP_UNITS_BOTH}};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
        if (strcmp(text, names[i].name) == 0) {
            *out = names[i].u;
            return 0;
        }
    cp_cli_usage(cmd, "--units: expected si, us or both, found '%s'", text);
    return -1;
}

cp_status cp_cli_out_begin(cp_cli_out *o, const char *path, cp_error *err)
{
    memset(o, 0, sizeof *o);
    if (!path || strcmp(path, "-") == 0) {
        o->fp = stdout;
        return CP_OK;
    }
    cp_status st = cp_atomic_begin(&o->file, path, err);
    if (st != CP_OK)
        return st;
    o->to_file = 1;
    o->fp = o->file.fp;
    return CP_OK;
}

cp_status cp_cli_out_end(cp_cli_out *o, cp_status st, cp_error *err)
{
    if (!o->to_file) {
        if (st == CP_OK && (fflush(stdout) != 0 || ferror(stdout)))
            st = cp_error_set(err, CP_ERR_IO, "cannot write to standard output");
        return st;
    }
    if (st != CP_OK) {
        cp_atomic_abort(&o->file);
        return st;
    }
    return cp_atomic_commit(&o->file, err);
}
