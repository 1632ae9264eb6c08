/* common.c — option handling shared by the case-driven commands (cli.h). */
#include "cli/cli.h"
#include "crashpulse/grow.h"
#include "crashpulse/tracefit.h"
#include "crashpulse/traceio.h"

#include <dirent.h>
#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stdarg.h>
#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "crashpulse/fileio.h"
#include "report/provenance.h"

/* How errors are printed: set once by main from --error-format, before any
 * command runs (the process's only such setting). */
static int json_errors;

int cp_cli_json_errors(void) { return json_errors; }

int cp_cli_error_format(int *argc, char **argv)
{
    for (int i = 1; i < *argc; i++) {
        const char *v = NULL;
        int take = 0;
        if (strcmp(argv[i], "--error-format") == 0 && i + 1 < *argc) {
            v = argv[i + 1];
            take = 2;
        } else if (strncmp(argv[i], "--error-format=", 15) == 0) {
            v = argv[i] + 15;
            take = 1;
        } else if (strcmp(argv[i], "--error-format") == 0) {
            fprintf(stderr, "crashpulse: --error-format needs a value: text or json\n");
            return -1;
        }
        if (!v)
            continue;
        if (strcmp(v, "json") == 0)
            json_errors = 1;
        else if (strcmp(v, "text") == 0)
            json_errors = 0;
        else {
            fprintf(stderr, "crashpulse: --error-format: expected text or json, found '%s'\n", v);
            return -1;
        }
        for (int k = i; k + take <= *argc; k++)
            argv[k] = argv[k + take];
        *argc -= take;
        i--;
    }
    return 0;
}

/* {"file", "line", "key", "message", "exit_code"} of a message written
 * "FILE:LINE: KEY: text" (each part optional), on one line of stderr. */
static void print_json_error(const char *msg, int code)
{
    json_t *o = json_object();
    const char *p = msg, *file_end = NULL;
    long line = -1;
    /* FILE:LINE: — the first ':' followed by digits and ':' */
    for (const char *q = msg; *q; q++)
        if (*q == ':' && isdigit((unsigned char)q[1])) {
            const char *d = q + 1;
            while (isdigit((unsigned char)*d))
                d++;
            if (*d == ':') {
                file_end = q;
                line = strtol(q + 1, NULL, 10);
                p = d + 1;
                break;
            }
        }
    while (*p == ' ')
        p++;
    const char *key_end = NULL;
    if (file_end) {
        /* KEY: a word with a dot (section.key), then ':' */
        const char *q = p;
        int dot = 0;
        while (*q && (isalnum((unsigned char)*q) || *q == '_' || *q == '.' || *q == '-')) {
            dot |= *q == '.';
            q++;
        }
        if (dot && q > p && *q == ':')
            key_end = q;
    }
    json_object_set_new(o, "file", file_end ? json_stringn(msg, (size_t)(file_end - msg))
                                            : json_null());
    json_object_set_new(o, "line", line >= 0 ? json_integer(line) : json_null());
    json_object_set_new(o, "key", key_end ? json_stringn(p, (size_t)(key_end - p)) : json_null());
    json_object_set_new(o, "message", json_string(msg));
    json_object_set_new(o, "exit_code", json_integer(code));
    char *text = json_dumps(o, JSON_COMPACT | JSON_ENSURE_ASCII);
    if (text) {
        fprintf(stderr, "%s\n", text);
        free(text);
    } else {
        fprintf(stderr, "{\"message\": \"out of memory\", \"exit_code\": %d}\n", code);
    }
    json_decref(o);
}

int cp_cli_fail(const cp_error *err)
{
    int code = cp_status_exit_code(err->status);
    const char *msg = err->msg[0] ? err->msg : cp_status_str(err->status);
    if (json_errors)
        print_json_error(msg, code);
    else
        fprintf(stderr, "crashpulse: %s\n", msg);
    return code;
}

int cp_cli_fail_msg(int code, const char *fmt, ...)
{
    char msg[CP_ERROR_MSG_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (json_errors)
        print_json_error(msg, code);
    else
        fprintf(stderr, "crashpulse: %s\n", msg);
    return code;
}

int cp_cli_usage(const char *cmd, const char *fmt, ...)
{
    va_list ap;
    if (json_errors) {
        char msg[CP_ERROR_MSG_MAX];
        int k = snprintf(msg, sizeof msg, "%s: ", cmd);
        va_start(ap, fmt);
        vsnprintf(msg + k, sizeof msg - (size_t)k, fmt, ap);
        va_end(ap);
        print_json_error(msg, CP_EXIT_USAGE);
        return CP_EXIT_USAGE;
    }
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
        if (o->n_scenarios >= CP_CLI_MAX_SCENARIOS) {
            cp_cli_usage(cmd, "more than %d --scenario options", CP_CLI_MAX_SCENARIOS);
            return -1;
        }
        if (!o->scenario)
            o->scenario = v;
        o->scenarios[o->n_scenarios++] = v;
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
        if (o->many) {
            if (o->n_cases >= CP_CLI_MAX_CASES) {
                cp_cli_usage(cmd, "more than %d case arguments", CP_CLI_MAX_CASES);
                return -1;
            }
            if (!o->case_path)
                o->case_path = a;
            o->cases[o->n_cases++] = a;
            (*i)++;
            return 1;
        }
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

const char *cp_cli_build_select(const cp_cli_case *o, const char *default_scenario)
{
    const char *one = o->n_scenarios == 1 ? o->scenarios[0]
                      : o->n_scenarios == 0 ? default_scenario
                                            : NULL;
    if (o->n_scenarios == 0 && !default_scenario)
        return CP_CASESET_BASE_ONLY;
    if (one && !strchr(one, ',') && strcmp(one, "all") != 0)
        return one;
    return NULL; /* every scenario */
}

/* The --scenario lists of o, or its default def as one list (none: the
 * base case). */
static void cli_lists(const cp_cli_case *o, const char *const *def, const char *const **lists,
                      size_t *n)
{
    *lists = o->n_scenarios ? o->scenarios : def;
    *n = o->n_scenarios ? o->n_scenarios : def[0] ? 1 : 0;
}

void cp_cli_budget_init(cp_cli_budget *b, unsigned flags)
{
    memset(b, 0, sizeof *b);
    b->flags = flags;
}

void cp_cli_budget_lists(cp_cli_budget *b, const cp_cli_case *o, const char *def)
{
    b->def[0] = def;
    cli_lists(o, b->def, &b->lists, &b->n_lists);
}

int cp_cli_load(const cp_cli_case *o, const char *default_scenario, cp_caseset *cs,
                size_t **sel, size_t *n_sel)
{
    cp_cli_budget b;
    cp_cli_budget_init(&b, 0);
    return cp_cli_load_budget(o, default_scenario, &b, cs, sel, n_sel);
}

int cp_cli_load_budget(const cp_cli_case *o, const char *default_scenario, cp_cli_budget *b,
                       cp_caseset *cs, size_t **sel, size_t *n_sel)
{
    cp_error err;
    *sel = NULL;
    *n_sel = 0;
    /* Only the scenarios asked for are built (caseio.h) where that is one
     * name or none; lists and "all" need every scenario. The budgets are
     * checked on the file's plan, before any case is built. */
    cp_cli_budget_lists(b, o, default_scenario);
    if (cp_caseset_load_check(cs, o->case_path, o->sets, o->n_sets,
                              cp_cli_build_select(o, default_scenario), cp_cli_budget_check, b,
                              &err) != CP_OK)
        return cp_cli_fail(&err);
    size_t *idx = calloc(cs->n, sizeof *idx);
    if (!idx) {
        cp_caseset_free(cs);
        cp_error_set(&err, CP_ERR_NOMEM, "out of memory");
        return cp_cli_fail(&err);
    }
    cp_status st = cp_cli_select(o, default_scenario, cs, idx, n_sel, &err);
    if (st != CP_OK) {
        free(idx);
        cp_caseset_free(cs);
        return cp_cli_fail(&err);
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

/* Add the cost of n cases (names[k], sims[k]) to b's totals; CP_ERR_INPUT
 * naming the case that asks most when a budget is exceeded. */
static cp_status budget_add(cp_cli_budget *b, const char *const *names,
                            const cp_sim_opts *const *sims, size_t n, cp_error *err)
{
    size_t worst_s = 0, worst_r = 0; /* the scenario asking most of each */
    double most_s = -1.0, most_r = -1.0;
    for (size_t k = 0; k < n; k++) {
        cp_analysis_cost c;
        cp_analysis_estimate_sim(sims[k], b->flags, &c);
        b->samples += c.samples;
        b->bytes += c.bytes;
        b->rkg_steps += c.rkg_steps;
        if (c.samples > most_s) {
            most_s = c.samples;
            worst_s = k;
        }
        if (c.rkg_steps > most_r) {
            most_r = c.rkg_steps;
            worst_r = k;
        }
    }
    int many = b->counted + n > 1;
    b->counted += n;
    char need[32], cap[32];
    /* !(x <= cap): a NaN estimate is over too */
    if (!(b->samples <= CP_BUDGET_SAMPLES)) {
        const cp_sim_opts *o = sims[worst_s];
        bytes_text(b->bytes, need, sizeof need);
        bytes_text(CP_BUDGET_SAMPLES * CP_ANALYSIS_BYTES_PER_SAMPLE, cap, sizeof cap);
        b->refused = 1;
        return cp_error_set(err, CP_ERR_INPUT,
                            "sim.sample = %.6g s up to sim.end = %.6g s%s%s: this command would "
                            "keep about %.0f time-history samples (about %s of memory); a "
                            "command keeps at most %.0f (about %s): raise sim.sample or "
                            "shorten sim.end",
                            o->sample, o->t_end, many ? " in scenario " : "",
                            many ? names[worst_s] : "", b->samples, need, CP_BUDGET_SAMPLES, cap);
    }
    if (!(b->rkg_steps <= CP_BUDGET_RKG_STEPS)) {
        const cp_sim_opts *o = sims[worst_r];
        b->refused = 1;
        return cp_error_set(err, CP_ERR_INPUT,
                            "sim.rkg_step = %.6g s up to sim.end = %.6g s%s%s: this command "
                            "would take about %.3g Runge-Kutta-Gill steps; a command takes at "
                            "most %.0e (about 15 s): raise sim.rkg_step or shorten sim.end",
                            o->rkg_step, o->t_end, many ? " in scenario " : "",
                            many ? names[worst_r] : "", b->rkg_steps, CP_BUDGET_RKG_STEPS);
    }
    return CP_OK;
}

cp_status cp_cli_budget_check(const cp_caseset_plan *plan, void *user, cp_error *err)
{
    cp_cli_budget *b = user;
    if (plan->n > (size_t)CP_CASESET_MAX_BUILT - b->built) {
        b->refused = 1;
        return cp_error_set(err, CP_ERR_INPUT,
                            "%s: its %zu cases and the %zu of the case files before it are "
                            "more than the %d cases one command builds at once: give fewer "
                            "case files to one command, or select scenarios with --scenario",
                            plan->source, plan->n, b->built, CP_CASESET_MAX_BUILT);
    }
    size_t *sel = malloc(plan->n * sizeof *sel);
    const cp_sim_opts **sims = malloc(plan->n * sizeof *sims);
    const char **names = malloc(plan->n * sizeof *names);
    size_t n_sel = 0;
    cp_status st = sel && sims && names ? CP_OK
                                        : cp_error_set(err, CP_ERR_NOMEM, "out of memory");
    if (st == CP_OK)
        st = cp_case_select(plan->names, plan->n, plan->source, b->lists, b->n_lists, sel,
                            &n_sel, NULL, err);
    for (size_t k = 0; st == CP_OK && k < n_sel; k++) {
        sims[k] = &plan->sim[sel[k]];
        names[k] = plan->names[sel[k]];
    }
    if (st == CP_OK)
        st = budget_add(b, names, sims, n_sel, err);
    if (st == CP_OK && b->then)
        st = b->then(b, b->then_user, err);
    if (st == CP_OK)
        b->built += plan->n;
    free(sel);
    free(sims);
    free(names);
    return st;
}

cp_status cp_cli_check_budget(const cp_caseset *cs, const size_t *sel, size_t n_sel,
                              unsigned flags, cp_error *err)
{
    const cp_case **cases = malloc((n_sel ? n_sel : 1) * sizeof *cases);
    if (!cases)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory");
    for (size_t k = 0; k < n_sel; k++)
        cases[k] = &cs->cases[sel[k]];
    cp_status st = cp_cli_check_budget_cases(cases, n_sel, flags, err);
    free(cases);
    return st;
}

cp_status cp_cli_check_budget_cases(const cp_case *const *cases, size_t n_sel, unsigned flags,
                                    cp_error *err)
{
    const char **names = malloc((n_sel ? n_sel : 1) * sizeof *names);
    const cp_sim_opts **sims = malloc((n_sel ? n_sel : 1) * sizeof *sims);
    cp_status st = names && sims ? CP_OK : cp_error_set(err, CP_ERR_NOMEM, "out of memory");
    for (size_t k = 0; st == CP_OK && k < n_sel; k++) {
        names[k] = cases[k]->name;
        sims[k] = &cases[k]->sim;
    }
    cp_cli_budget b;
    cp_cli_budget_init(&b, flags);
    if (st == CP_OK)
        st = budget_add(&b, names, sims, n_sel, err);
    free(names);
    free(sims);
    return st;
}

cp_status cp_cli_select(const cp_cli_case *o, const char *def, const cp_caseset *cs,
                        size_t *sel, size_t *n_sel, cp_error *err)
{
    const char *one[1] = {def};
    const char *const *lists;
    size_t nl;
    cli_lists(o, one, &lists, &nl);
    const char **names = malloc((cs->n ? cs->n : 1) * sizeof *names);
    if (!names)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory");
    for (size_t k = 0; k < cs->n; k++)
        names[k] = cs->cases[k].name;
    cp_status st = cp_case_select(names, cs->n, cs->source, lists, nl, sel, n_sel, NULL, err);
    free(names);
    return st;
}

/* One scenario's analysis, with its measured test where the case names one
 * (its values fill the experiment column the case leaves empty, before the
 * models: linear curves may target them). */
cp_status cp_cli_analyze_case(cp_solver *solver, const cp_case *c, unsigned flags,
                              cp_analysis *an, cp_error *err)
{
    cp_status st = CP_OK;
    cp_measured *m = NULL;
    cp_case *work = NULL;
    unsigned filled = 0;
    if (c->experiment.trace[0]) {
        m = malloc(sizeof *m);
        work = malloc(sizeof *work);
        if (!m || !work) {
            free(m);
            free(work);
            return cp_error_set(err, CP_ERR_NOMEM, "out of memory");
        }
        cp_measured_init(m);
        if ((st = cp_measured_load(c, m, err)) != CP_OK) {
            cp_measured_free(m);
            free(m);
            free(work);
            return st;
        }
        *work = *c;
        filled = cp_measured_fill_experiment(m, work);
        c = work;
    }
    st = cp_analyze(solver, c, flags, an, err);
    if (m)
        cp_analysis_attach_measured(an, m, filled);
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
            an->trace_fit = tf;
        } else {
            free(tf);
            snprintf(an->trace_fit_msg, sizeof an->trace_fit_msg, "%s", ferr.msg);
        }
    }
    free(work);
    return st;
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
        st = cp_cli_analyze_case(solver, c, flags, &out->an[k], err);
        if (st != CP_OK)
            cp_error_prefix(err, "scenario %s: ", c->name);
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

/* --- several case files ------------------------------------------------------ */

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

void cp_cli_paths_free(char **paths, size_t n)
{
    for (size_t i = 0; paths && i < n; i++)
        free(paths[i]);
    free(paths);
}

static int paths_add(char ***v, size_t *n, size_t *cap, const char *p)
{
    char **nv = cp_grow(*v, cap, *n + 1, sizeof *nv);
    if (!nv)
        return -1;
    *v = nv;
    size_t len = strlen(p) + 1;
    if (!((*v)[*n] = malloc(len)))
        return -1;
    memcpy((*v)[*n], p, len);
    (*n)++;
    return 0;
}

int cp_cli_expand_cases(const char *const *args, size_t n, char ***out, size_t *n_out)
{
    char **v = NULL;
    size_t nv = 0, cap = 0;
    *out = NULL;
    *n_out = 0;
    for (size_t i = 0; i < n; i++) {
        struct stat sb;
        if (stat(args[i], &sb) != 0) {
            cp_cli_paths_free(v, nv);
            return cp_cli_fail_msg(CP_EXIT_USAGE, "%s: cannot open: %s", args[i],
                                   strerror(errno));
        }
        if (!S_ISDIR(sb.st_mode)) {
            if (paths_add(&v, &nv, &cap, args[i]) != 0)
                goto nomem;
            continue;
        }
        DIR *d = opendir(args[i]);
        if (!d) {
            cp_cli_paths_free(v, nv);
            return cp_cli_fail_msg(CP_EXIT_USAGE, "%s: cannot read the directory: %s", args[i],
                                   strerror(errno));
        }
        size_t first = nv;
        struct dirent *de;
        while ((de = readdir(d))) {
            size_t len = strlen(de->d_name);
            if (len < 5 || strcmp(de->d_name + len - 4, ".ini") != 0 || de->d_name[0] == '.')
                continue;
            char path[CP_PATH_MAX];
            size_t dl = strlen(args[i]);
            int slash = dl > 0 && args[i][dl - 1] == '/';
            snprintf(path, sizeof path, "%s%s%s", args[i], slash ? "" : "/", de->d_name);
            struct stat fs;
            if (stat(path, &fs) != 0 || !S_ISREG(fs.st_mode))
                continue;
            if (paths_add(&v, &nv, &cap, path) != 0) {
                closedir(d);
                goto nomem;
            }
        }
        closedir(d);
        if (nv == first) {
            cp_cli_paths_free(v, nv);
            return cp_cli_fail_msg(CP_EXIT_USAGE, "%s: the directory holds no case file (*.ini)",
                                   args[i]);
        }
        qsort(v + first, nv - first, sizeof *v, cmp_str);
    }
    *out = v;
    *n_out = nv;
    return CP_EXIT_OK;
nomem:
    cp_cli_paths_free(v, nv);
    return cp_cli_fail_msg(CP_EXIT_FAILURE, "out of memory");
}

char *cp_cli_stem(const char *path, char *buf, size_t n)
{
    const char *base = strrchr(path, '/');
    base = base ? base + 1 : path;
    size_t len = strlen(base);
    const char *dot = strrchr(base, '.');
    if (dot && dot != base)
        len = (size_t)(dot - base);
    snprintf(buf, n, "%.*s", (int)len, base);
    return buf;
}

cp_status cp_cli_sha256_file(const char *path, char hex[65], cp_error *err)
{
    return cp_prov_sha256_file(path, hex, err);
}

/* --- figure options ----------------------------------------------------------- */

void cp_cli_fig_init(cp_cli_fig *f)
{
    memset(f, 0, sizeof *f);
    f->dpi = 200.0;
}

static int parse_range(const char *cmd, const char *opt, const char *v, double out[2])
{
    char a[64], b[64];
    const char *comma = strchr(v, ',');
    if (!comma || strchr(comma + 1, ',') || (size_t)(comma - v) >= sizeof a ||
        strlen(comma + 1) >= sizeof b) {
        cp_cli_usage(cmd, "%s: expected LO,HI (e.g. 0,0.3), found '%s'", opt, v);
        return -1;
    }
    snprintf(a, sizeof a, "%.*s", (int)(comma - v), v);
    snprintf(b, sizeof b, "%s", comma + 1);
    if (cp_cli_parse_double(cmd, opt, a, &out[0]) != 0 ||
        cp_cli_parse_double(cmd, opt, b, &out[1]) != 0)
        return -1;
    if (!(out[0] < out[1])) {
        cp_cli_usage(cmd, "%s: expected LO < HI, found '%s'", opt, v);
        return -1;
    }
    return 0;
}

int cp_cli_fig_arg(cp_cli_fig *f, const char *cmd, int argc, char **argv, int *i)
{
    static const char *const valued[] = {"--style",  "--font-size", "--title", "--xlabel",
                                         "--ylabel", "--xlim",      "--ylim",  "--legend",
                                         "--size",   "--dpi",       NULL};
    const char *a = argv[*i];
    if (strcmp(a, "--transparent") == 0) {
        f->transparent = 1;
        (*i)++;
        return 1;
    }
    if (strcmp(a, "--svg-text") == 0) {
        f->svg_text = 1;
        (*i)++;
        return 1;
    }
    for (int k = 0; valued[k]; k++) {
        int m;
        const char *v = opt_value(valued[k], argc, argv, i, &m);
        if (!m)
            continue;
        if (!v) {
            cp_cli_usage(cmd, "%s needs a value", valued[k]);
            return -1;
        }
        (*i)++;
        switch (k) {
        case 0: f->style = v; break;
        case 1:
            if (cp_cli_parse_double(cmd, "--font-size", v, &f->font_size) != 0)
                return -1;
            if (!(f->font_size >= 4.0 && f->font_size <= 40.0)) {
                cp_cli_usage(cmd, "--font-size: expected 4 to 40 pt, found '%s'", v);
                return -1;
            }
            break;
        case 2: f->title = v; break;
        case 3: f->xlabel = v; break;
        case 4: f->ylabel = v; break;
        case 5:
            if (parse_range(cmd, "--xlim", v, f->xlim) != 0)
                return -1;
            f->have_xlim = 1;
            break;
        case 6:
            if (parse_range(cmd, "--ylim", v, f->ylim) != 0)
                return -1;
            f->have_ylim = 1;
            break;
        case 7: f->legend = v; break;
        case 8: f->size = v; break;
        case 9:
            if (cp_cli_parse_double(cmd, "--dpi", v, &f->dpi) != 0)
                return -1;
            if (!(f->dpi >= CP_CAIRO_MIN_DPI && f->dpi <= CP_CAIRO_MAX_DPI)) {
                cp_cli_usage(cmd, "--dpi: expected %g to %g, found %s", CP_CAIRO_MIN_DPI,
                             CP_CAIRO_MAX_DPI, v);
                return -1;
            }
            break;
        }
        return 1;
    }
    return 0;
}

int cp_cli_fig_resolve(const cp_cli_fig *f, const char *cmd, cp_style *style,
                       cp_cairo_opts *copts)
{
    cp_error err;
    if (cp_style_load(f->style ? f->style : "default", style, &err) != CP_OK) {
        if (err.status == CP_ERR_IO)
            return cp_cli_fail(&err);
        return f->style && (strchr(f->style, '/') || strstr(f->style, ".ini"))
                   ? cp_cli_fail(&err)
                   : cp_cli_usage(cmd, "--style: %s", err.msg);
    }
    if (f->font_size > 0.0)
        style->font_size = f->font_size;
    if (f->legend && cp_legend_parse(f->legend, &style->legend, &err) != CP_OK)
        return cp_cli_usage(cmd, "--legend: %s", err.msg);
    if (f->transparent)
        style->transparent = 1;
    cp_cairo_opts_default(copts);
    copts->dpi = f->dpi;
    copts->transparent = style->transparent;
    copts->svg_text = f->svg_text;
    return CP_EXIT_OK;
}

/* One side: a number and an optional unit (in, mm, cm, pt); *unit_given
 * says whether it had one. Points through *pt (with unit_default when none). */
static int parse_side(const char *s, size_t len, double *v, const char **unit)
{
    char buf[64];
    if (len == 0 || len >= sizeof buf)
        return -1;
    memcpy(buf, s, len);
    buf[len] = '\0';
    size_t k = len;
    while (k > 0 && isalpha((unsigned char)buf[k - 1]))
        k--;
    static const char *const units[] = {"in", "mm", "cm", "pt"};
    *unit = NULL;
    if (k < len) {
        for (int u = 0; u < 4; u++)
            if (strcmp(buf + k, units[u]) == 0)
                *unit = units[u];
        if (!*unit)
            return -1;
        buf[k] = '\0';
    }
    /* strtod alone would read "0x3" as hexadecimal: digits and '.' only */
    if (k == 0 || strspn(buf, "0123456789.") != k)
        return -1;
    char *end = NULL;
    errno = 0;
    *v = strtod(buf, &end);
    return end == buf || *end != '\0' || errno != 0 ? -1 : 0;
}

static double to_pt(double v, const char *unit)
{
    if (!unit || strcmp(unit, "in") == 0)
        return v * 72.0;
    if (strcmp(unit, "mm") == 0)
        return v / 25.4 * 72.0;
    if (strcmp(unit, "cm") == 0)
        return v / 2.54 * 72.0;
    return v;
}

int cp_cli_parse_size(const char *text, double *w_pt, double *h_pt, char *msg, size_t n)
{
    /* split at the 'x' that separates the sides (never inside a unit) */
    const char *x = NULL;
    for (const char *p = text; *p; p++)
        if ((*p == 'x' || *p == 'X') && p > text && (isdigit((unsigned char)p[-1]) ||
                                                      isalpha((unsigned char)p[-1])))
            x = p;
    double w, h;
    const char *uw, *uh;
    if (!x || parse_side(text, (size_t)(x - text), &w, &uw) != 0 ||
        parse_side(x + 1, strlen(x + 1), &h, &uh) != 0) {
        snprintf(msg, n, "expected WxH with sides in in (default), mm, cm or pt, e.g. 3.5x2.6, "
                         "88x66mm or 9cmx6cm; found '%s'", text);
        return -1;
    }
    if (!uw)
        uw = uh; /* "88x66mm": the unit of the last side for both */
    *w_pt = to_pt(w, uw);
    *h_pt = to_pt(h, uh);
    double lo = 72.0, hi = 7200.0; /* 1 to 100 in */
    if (!(*w_pt >= lo - 1e-9 && *w_pt <= hi && *h_pt >= lo - 1e-9 && *h_pt <= hi)) {
        snprintf(msg, n, "expected each side from 1 to 100 in (25.4 to 2540 mm), found '%s'",
                 text);
        return -1;
    }
    return 0;
}

int cp_cli_fig_size(const cp_cli_fig *f, const char *cmd, double *w_pt, double *h_pt)
{
    if (!f->size)
        return CP_EXIT_OK;
    char msg[256];
    if (cp_cli_parse_size(f->size, w_pt, h_pt, msg, sizeof msg) != 0)
        return cp_cli_usage(cmd, "--size: %s", msg);
    return CP_EXIT_OK;
}

/* --- manifest ------------------------------------------------------------------- */

void cp_cli_manifest_init(cp_cli_manifest *m) { memset(m, 0, sizeof *m); }

void cp_cli_manifest_add(cp_cli_manifest *m, const char *path)
{
    paths_add(&m->paths, &m->n, &m->cap, path);
}

void cp_cli_manifest_free(cp_cli_manifest *m)
{
    cp_cli_paths_free(m->paths, m->n);
    memset(m, 0, sizeof *m);
}

int cp_cli_manifest_write(const cp_cli_manifest *m, const char *path)
{
    if (!path)
        return CP_EXIT_OK;
    cp_error err;
    qsort(m->paths, m->n, sizeof *m->paths, cmp_str);
    json_t *root = json_object(), *files = json_array();
    int ok = root && files;
    for (size_t i = 0; ok && i < m->n; i++) {
        char hex[65];
        struct stat sb;
        if (cp_cli_sha256_file(m->paths[i], hex, &err) != CP_OK || stat(m->paths[i], &sb) != 0) {
            json_decref(root);
            json_decref(files);
            return cp_cli_fail(&err);
        }
        json_t *f = json_object();
        ok = f && json_object_set_new(f, "path", json_string(m->paths[i])) == 0 &&
             json_object_set_new(f, "sha256", json_string(hex)) == 0 &&
             json_object_set_new(f, "bytes", json_integer((json_int_t)sb.st_size)) == 0 &&
             json_array_append_new(files, f) == 0;
    }
    ok = ok && json_object_set_new(root, "crashpulse", json_string(CP_VERSION)) == 0 &&
         json_object_set_new(root, "files", files) == 0;
    if (!ok) {
        json_decref(root);
        return cp_cli_fail_msg(CP_EXIT_FAILURE, "out of memory writing the manifest");
    }
    cp_atomic a;
    if (cp_atomic_begin(&a, path, &err) != CP_OK) {
        json_decref(root);
        return cp_cli_fail(&err);
    }
    int rc = json_dumpf(root, a.fp, JSON_INDENT(2));
    json_decref(root);
    fputc('\n', a.fp);
    if (rc != 0 || ferror(a.fp)) {
        cp_atomic_abort(&a);
        return cp_cli_fail_msg(CP_EXIT_USAGE, "%s: cannot write the manifest", path);
    }
    if (cp_atomic_commit(&a, &err) != CP_OK)
        return cp_cli_fail(&err);
    return CP_EXIT_OK;
}

/* --- --strict ---------------------------------------------------------------------- */

size_t cp_cli_strict_issues(const cp_analysis *a, const char *case_path)
{
    size_t n = 0;
    const char *name = a->input.name;
    const char *cf = case_path ? case_path : "(built-in case)";
    for (size_t i = 0; i < a->n_warnings; i++, n++)
        cp_cli_fail_msg(CP_EXIT_FAILURE, "strict: %s: %s: warning: %s", cf, name, a->warnings[i]);
    if (a->nonlinear.second_impact) {
        cp_cli_fail_msg(CP_EXIT_FAILURE, "strict: %s: %s: a second impact at t = %.4g s", cf,
                        name, a->nonlinear.t_second_impact);
        n++;
    }
    for (size_t i = 0; i < a->nonlinear.n_events && i < CP_MAX_EVENTS; i++)
        if (a->nonlinear.events[i].kind == CP_EV_CREEP_STOP) {
            cp_cli_fail_msg(CP_EXIT_FAILURE,
                            "strict: %s: %s: vehicle %d taken to be at rest by the creep rule "
                            "(sim.rest_speed) at t = %.4g s",
                            cf, name, a->nonlinear.events[i].vehicle, a->nonlinear.events[i].t);
            n++;
        }
    if (!a->have_lin_b) {
        cp_cli_fail_msg(CP_EXIT_FAILURE, "strict: %s: %s: linear curve B not found: %s", cf, name,
                        a->lin_b_msg);
        n++;
    }
    return n;
}

const char *cp_cli_take(const char *opt, int argc, char **argv, int *i, int *missing)
{
    size_t n = strlen(opt);
    *missing = 0;
    if (strncmp(argv[*i], opt, n) != 0)
        return NULL;
    if (argv[*i][n] == '=') {
        (*i)++;
        return argv[*i - 1] + n + 1;
    }
    if (argv[*i][n] != '\0')
        return NULL;
    if (*i + 1 >= argc) {
        *missing = 1;
        return NULL;
    }
    *i += 2;
    return argv[*i - 1];
}
