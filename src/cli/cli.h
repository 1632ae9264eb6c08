/* cli.h — the crashpulse subcommands and the option handling they share. */
#ifndef CP_CLI_H
#define CP_CLI_H

#include <stddef.h>
#include <stdio.h>

#include "crashpulse/analysis.h"
#include "crashpulse/output.h"
#include "crashpulse/caseio.h"
#include "crashpulse/fileio.h"
#include "crashpulse/montecarlo.h"
#include "crashpulse/cairo_out.h"
#include "crashpulse/caseio.h"
#include "crashpulse/output.h"
#include "crashpulse/status.h"
#include "crashpulse/style.h"

/* Exit codes (README): 0 success, 1 failure inside (solver, library), 2 bad
 * input (case, option, value, unit, unwritable output). */
enum { CP_EXIT_OK = 0, CP_EXIT_FAILURE = 1, CP_EXIT_USAGE = 2 };

#define CP_CLI_MAX_SETS 256
#define CP_CLI_MAX_SCENARIOS 64
#define CP_CLI_MAX_CASES 1024

/* Options every case-driven command takes: [CASE] [--scenario NAME|all]
 * [--set K=V]... */
typedef struct cp_cli_case {
    const char *case_path;  /* NULL: built-in default (or the command's own) */
    const char *scenario;   /* NULL: the command's default; the first --scenario */
    const char *scenarios[CP_CLI_MAX_SCENARIOS]; /* every --scenario, each a
                             * name, a comma-separated list or "all" */
    size_t n_scenarios;
    const char *sets[CP_CLI_MAX_SETS];
    size_t n_sets;
    int verbose;            /* --verbose: solver diagnostics on stderr */
    int many;               /* the command takes several CASE arguments */
    const char *cases[CP_CLI_MAX_CASES]; /* with many: each CASE or DIR given */
    size_t n_cases;
} cp_cli_case;

/* Try to consume argv[*i] (and its value) as a shared case option or the
 * positional CASE. Returns 1 when consumed (and advances *i past it), 0 when
 * the argument is not one of them, -1 on a usage error (already printed). */
int cp_cli_case_arg(cp_cli_case *o, int argc, char **argv, int *i);

/* Load the case set and select scenarios: "all", a name, or (NULL) the given
 * default name or the base case. sel receives indices into cs->cases, *n_sel
 * their count (sel must hold cs->n entries; allocated here, caller frees).
 * Returns an exit code; messages are printed. */
int cp_cli_load(const cp_cli_case *o, const char *default_scenario,
                cp_caseset *cs, size_t **sel, size_t *n_sel);

/* A command's work budgets (CP_BUDGET_SAMPLES, CP_BUDGET_RKG_STEPS and
 * CP_CASESET_MAX_BUILT cases) over every case file it loads, checked on
 * each file's plan (caseio.h) right after it is read, before any case of
 * it is built: cp_cli_budget_check is the cp_caseset_check_fn, with a
 * cp_cli_budget as its user pointer. */
typedef struct cp_cli_budget {
    unsigned flags;           /* the cp_analyze flags the cases will run with */
    const char *const *lists; /* --scenario lists of the next load (cp_cli_budget_lists) */
    size_t n_lists;
    const char *def[1];       /* a default scenario as a list */
    double samples, bytes, rkg_steps; /* of the cases selected so far */
    size_t counted;           /* those cases */
    size_t built;             /* cases the loads so far build */
    int refused;              /* a budget was exceeded: the whole command ends */
    /* NULL, or a check of the command's own made once the budgets hold
     * (counted is then the scenarios selected so far) */
    cp_status (*then)(const struct cp_cli_budget *b, void *user, cp_error *err);
    void *then_user;
} cp_cli_budget;
void cp_cli_budget_init(cp_cli_budget *b, unsigned flags);
/* The selection of the next load: o's --scenario lists, else def. */
void cp_cli_budget_lists(cp_cli_budget *b, const cp_cli_case *o, const char *def);
cp_status cp_cli_budget_check(const cp_caseset_plan *plan, void *user, cp_error *err);
/* cp_cli_load with the cases' cost added to b and checked before any is
 * built (cp_cli_load: a budget of its own, for runs without histories). */
int cp_cli_load_budget(const cp_cli_case *o, const char *default_scenario, cp_cli_budget *b,
                       cp_caseset *cs, size_t **sel, size_t *n_sel);

/* The analyses of the selected scenarios, run with one solver. */
typedef struct cp_cli_runs {
    size_t n;                  /* analyses initialised (all of them on success) */
    cp_analysis *an;
    const cp_analysis **ptrs;  /* ptrs[k] = &an[k], for the output functions */
} cp_cli_runs;

/* The selected scenarios' estimated cost (cp_analysis_estimate) against the
 * budgets CP_BUDGET_SAMPLES and CP_BUDGET_RKG_STEPS: CP_ERR_INPUT naming
 * the keys, the estimate and the budget when over. */
/* What cp_caseset_load_select is to build for o's --scenario (default:
 * default_scenario): one name, CP_CASESET_BASE_ONLY, or NULL (every case)
 * for a list or "all". */
const char *cp_cli_build_select(const cp_cli_case *o, const char *default_scenario);
/* cp_cli_check_budget of the cases themselves (a batch over case files). */
cp_status cp_cli_check_budget_cases(const cp_case *const *cases, size_t n, unsigned flags,
                                    cp_error *err);
/* One scenario's analysis (cp_analyze), with the measured test its case
 * names loaded, attached and filling the experiment column; a[n] must be
 * initialised. */
cp_status cp_cli_analyze_case(cp_solver *solver, const cp_case *c, unsigned flags,
                              cp_analysis *an, cp_error *err);
cp_status cp_cli_check_budget(const cp_caseset *cs, const size_t *sel, size_t n_sel,
                              unsigned flags, cp_error *err);

/* Analyse cs->cases[sel[k]] for k < n_sel with cp_analyze(flags), after
 * cp_cli_check_budget. On failure
 * err names the scenario; *out must still be freed with cp_cli_runs_free. */
cp_status cp_cli_analyze(const cp_caseset *cs, const size_t *sel, size_t n_sel,
                         unsigned flags, cp_cli_runs *out, cp_error *err);
void cp_cli_runs_free(cp_cli_runs *r);

/* Print "crashpulse: <msg>" on stderr and return the exit code of err.
 * With --error-format json the message is one JSON object on a line:
 * {"file", "line", "key", "message", "exit_code"} (file, line and key
 * taken from a message of the form "FILE:LINE: ... section.key ...", null
 * where it has none). */
int cp_cli_fail(const cp_error *err);
/* The same for a message of the program's own (not an error value). */
int cp_cli_fail_msg(int exit_code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
/* Remove "--error-format FMT" from argv (main calls it before dispatch);
 * returns -1 (usage error printed) for a format other than text or json. */
int cp_cli_error_format(int *argc, char **argv);
/* 1 when errors are printed as JSON. */
int cp_cli_json_errors(void);
/* Print a usage error on stderr (with a hint to --help) and return 2. */
int cp_cli_usage(const char *cmd, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
/* Parse a strictly positive decimal number option value. Returns 0 on success. */
int cp_cli_parse_double(const char *cmd, const char *opt, const char *text, double *out);

int cp_cmd_simulate(int argc, char **argv);
int cp_cmd_fit(int argc, char **argv);
int cp_cmd_plot(int argc, char **argv);
int cp_cmd_figures(int argc, char **argv);
int cp_cmd_report(int argc, char **argv);
int cp_cmd_montecarlo(int argc, char **argv);
int cp_cmd_merge(int argc, char **argv);

/* Monte Carlo runs (cmd_montecarlo.c), shared by montecarlo, plot and report. */
typedef struct cp_cli_mc_opts {
    long samples;       /* with samples_set: --samples, over the case's */
    int samples_set;
    unsigned long long seed;
    int seed_set;
    int threads;        /* default: the machine's cores */
    int sobol;
    int quiet;          /* no progress bar (there is none unless stderr is a terminal) */
    int sharded;        /* run only shard shard_index of shard_count */
    unsigned shard_index, shard_count;
} cp_cli_mc_opts;
void cp_cli_mc_opts_default(cp_cli_mc_opts *o);
/* --samples, --seed and --threads (each NULL when not given) into *mo;
 * the exit code (a usage error for `cmd` names the option and its range). */
int cp_cli_mc_opts_set(const char *cmd, const char *samples, const char *seed,
                       const char *threads, cp_cli_mc_opts *mo);
/* The specs of cs->cases[sel[k]] (with --samples / --seed) into specs[k]. */
cp_status cp_cli_mc_specs(const cp_caseset *cs, const size_t *sel, size_t n_sel,
                          const cp_cli_mc_opts *o, cp_unc_spec *specs, cp_error *err);
/* Run them: *out (n_sel results, free with cp_cli_mc_free) summarised
 * unless sharded; a case without distributions gets an empty result
 * (spec.n == 0). Progress on stderr when it is a terminal. */
cp_status cp_cli_mc_run(const cp_caseset *cs, const size_t *sel, size_t n_sel,
                        const cp_unc_spec *specs, const cp_cli_mc_opts *o, cp_mc_result **out,
                        cp_error *err);
void cp_cli_mc_free(cp_mc_result *r, size_t n);
/* plot --figure histogram|cdf|tornado: whether argv asks for one, and the command. */
int cp_cli_is_mc_figure(int argc, char **argv);
int cp_cmd_plot_mc(int argc, char **argv);
int cp_cmd_trace(int argc, char **argv);
/* `fit CASE --trace` for case c: --free list (NULL: k,cd), --vehicle
 * (NULL: the cars measured), JSON or table. Returns the exit code. */
int cp_cli_fit_trace(const cp_case *c, const char *free_list, const char *vehicle, int json);
int cp_cmd_check(int argc, char **argv);

/* --- several case files ---------------------------------------------------- */

/* The case files of the CASE and DIR arguments: a directory stands for
 * every *.ini directly inside it, sorted by name (bytes, not the locale).
 * *out (malloc'd array of malloc'd paths) with cp_cli_paths_free. Returns
 * an exit code; messages printed. */
int cp_cli_expand_cases(const char *const *args, size_t n, char ***out, size_t *n_out);
void cp_cli_paths_free(char **paths, size_t n);
/* The file name of path without directory and extension, into buf. */
char *cp_cli_stem(const char *path, char *buf, size_t n);

/* Select scenarios of cs by o's --scenario lists (default: def, or the
 * base case when def is NULL): indices into sel (cs->n entries), count in
 * *n_sel. CP_ERR_INPUT naming the scenarios there are for an unknown name.
 * Linear in the number of cases and the lists' length (cp_case_select). */
cp_status cp_cli_select(const cp_cli_case *o, const char *def, const cp_caseset *cs,
                        size_t *sel, size_t *n_sel, cp_error *err);

/* Lower-case hex SHA-256 of a file (65 bytes with the NUL). */
cp_status cp_cli_sha256_file(const char *path, char hex[65], cp_error *err);

/* --- batches: several case files, each scenario run on its own -------------- */

typedef struct cp_cli_item {
    size_t case_index;      /* into cp_cli_batch.cases */
    const cp_case *input;   /* the scenario (in its case set) */
    cp_analysis an;
    int ran;                /* an holds an analysis to free */
    cp_status status;       /* CP_OK, or why it failed */
    char error[CP_ERROR_MSG_MAX];
} cp_cli_item;

typedef struct cp_cli_bcase {
    char *path;             /* NULL: the built-in default case */
    char sha256[65];        /* of the file's bytes ("" for the built-in case) */
    cp_caseset cs;
    int loaded;
    cp_status status;       /* CP_OK, or why it could not be loaded */
    char error[CP_ERROR_MSG_MAX];
    size_t first, n_items;  /* its scenarios: items[first .. first + n_items) */
} cp_cli_bcase;

typedef struct cp_cli_batch {
    cp_cli_bcase *cases;
    size_t n_cases;
    cp_cli_item *items;
    size_t n_items;
    size_t failed;          /* failed cases and scenarios */
    int worst;              /* exit code of the worst failure (0 none) */
} cp_cli_batch;

/* Load every case of o (its CASE and DIR arguments; none: def_case, NULL
 * for the built-in default), select the scenarios (o's --scenario, else
 * def_scenario) and analyse each with flags, on up to two threads. Without
 * keep_going the first failure (in file order) stops the batch: its
 * message is printed and its exit code returned. With keep_going every
 * scenario runs and each failure is kept in its item; the return is 0
 * and b->failed counts them. */
int cp_cli_batch_run(cp_cli_batch *b, const cp_cli_case *o, const char *def_case,
                     const char *def_scenario, unsigned flags, int keep_going);
void cp_cli_batch_free(cp_cli_batch *b);
/* The JSON metadata of item k (case path, SHA-256, status). */
void cp_cli_batch_meta(const cp_cli_batch *b, size_t k, cp_output_meta *m);

/* --- figure options (plot, figures, check) ---------------------------------------- */

typedef struct cp_cli_fig {
    const char *style;      /* --style NAME|FILE */
    double font_size;       /* --font-size, 0: the style's */
    const char *title, *xlabel, *ylabel;
    int have_xlim, have_ylim;
    double xlim[2], ylim[2];
    const char *legend;     /* --legend */
    int transparent, svg_text;
    const char *size;       /* --size WxH[in|mm|cm|pt] */
    double dpi;             /* --dpi (default 200) */
} cp_cli_fig;

void cp_cli_fig_init(cp_cli_fig *f);
/* Try to consume argv[*i] as a figure option; as cp_cli_case_arg. */
int cp_cli_fig_arg(cp_cli_fig *f, const char *cmd, int argc, char **argv, int *i);
/* The style these options ask for, and the writer's options. Exit code. */
int cp_cli_fig_resolve(const cp_cli_fig *f, const char *cmd, cp_style *style,
                       cp_cairo_opts *copts);
/* Page size from --size (or the given default, points). Exit code. */
int cp_cli_fig_size(const cp_cli_fig *f, const char *cmd, double *w_pt, double *h_pt);
/* "3.5x2.6", "88x66mm", "9cmx6cm", "3.5inx70mm": sides in in (default),
 * mm, cm or pt. Returns 0, or -1 with a message in msg. */
int cp_cli_parse_size(const char *text, double *w_pt, double *h_pt, char *msg, size_t n);

/* --- manifest of written files ------------------------------------------------ */

typedef struct cp_cli_manifest {
    char **paths;
    size_t n, cap;
} cp_cli_manifest;

void cp_cli_manifest_init(cp_cli_manifest *m);
/* Record a file a command wrote (copied). */
void cp_cli_manifest_add(cp_cli_manifest *m, const char *path);
/* Write {"files": [{"path", "sha256", "bytes"}, ...]} to path (sorted by
 * path; atomically). Exit code. NULL path: nothing. */
int cp_cli_manifest_write(const cp_cli_manifest *m, const char *path);
void cp_cli_manifest_free(cp_cli_manifest *m);

/* "crashpulse CMD ARG ..." with each argument quoted for a POSIX shell
 * where it needs it (argv[0] is the command's name); the value of each
 * option named in outputs (NULL-terminated: "-o", "--figures") is written
 * as OUTPUT, so that where a file was written does not change what is
 * recorded in it. malloc'd, NULL when out of memory. */
char *cp_cli_command_line(int argc, char **argv, const char *const *outputs);

/* --strict: what a CI gate refuses in an analysis (every warning, a second
 * impact, a creep stop, linear curve B not found), each printed on stderr
 * as "crashpulse: strict: SCENARIO: ..." (or as JSON errors). Returns how
 * many. */
size_t cp_cli_strict_issues(const cp_analysis *a, const char *case_path);

/* --verbose: for each analysis, the diagnostics the outputs leave out (a
 * linear curve's solver message, the warnings) on stderr. */
void cp_cli_verbose(const cp_cli_runs *runs);

/* --units si|us|both into *out; -1 (usage message printed) otherwise. */
int cp_cli_units(const char *cmd, const char *text, cp_output_units *out);

/* Where a command's data output goes: standard output (path NULL or "-")
 * or a file written atomically (fileio.h: complete, or not at all). */
typedef struct cp_cli_out {
    FILE *fp;
    int to_file;
    cp_atomic file;
} cp_cli_out;
cp_status cp_cli_out_begin(cp_cli_out *o, const char *path, cp_error *err);
/* Finish with the command's status st: a file is committed when st is
 * CP_OK and abandoned otherwise; standard output is flushed and checked.
 * Returns the final status. */
cp_status cp_cli_out_end(cp_cli_out *o, cp_status st, cp_error *err);

/* Value of "--opt V" or "--opt=V" at argv[*i], advancing *i past it; NULL
 * when argv[*i] is another argument. *missing is set (and NULL returned)
 * when the option has no value. The one option reader of the commands. */
const char *cp_cli_take(const char *opt, int argc, char **argv, int *i, int *missing);

#endif
