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
#include "crashpulse/status.h"

/* Exit codes (README): 0 success, 1 failure inside (solver, library), 2 bad
 * input (case, option, value, unit, unwritable output). */
enum { CP_EXIT_OK = 0, CP_EXIT_FAILURE = 1, CP_EXIT_USAGE = 2 };

#define CP_CLI_MAX_SETS 256

/* Options every case-driven command takes: [CASE] [--scenario NAME|all]
 * [--set K=V]... */
typedef struct cp_cli_case {
    const char *case_path;  /* NULL: built-in default (or the command's own) */
    const char *scenario;   /* NULL: the command's default */
    const char *sets[CP_CLI_MAX_SETS];
    size_t n_sets;
    int verbose;            /* --verbose: solver diagnostics on stderr */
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

/* The analyses of the selected scenarios, run with one solver. */
typedef struct cp_cli_runs {
    size_t n;                  /* analyses initialised (all of them on success) */
    cp_analysis *an;
    const cp_analysis **ptrs;  /* ptrs[k] = &an[k], for the output functions */
} cp_cli_runs;

/* The selected scenarios' estimated cost (cp_analysis_estimate) against the
 * budgets CP_BUDGET_SAMPLES and CP_BUDGET_RKG_STEPS: CP_ERR_INPUT naming
 * the keys, the estimate and the budget when over. */
cp_status cp_cli_check_budget(const cp_caseset *cs, const size_t *sel, size_t n_sel,
                              unsigned flags, cp_error *err);

/* Analyse cs->cases[sel[k]] for k < n_sel with cp_analyze(flags), after
 * cp_cli_check_budget. On failure
 * err names the scenario; *out must still be freed with cp_cli_runs_free. */
cp_status cp_cli_analyze(const cp_caseset *cs, const size_t *sel, size_t n_sel,
                         unsigned flags, cp_cli_runs *out, cp_error *err);
void cp_cli_runs_free(cp_cli_runs *r);

/* Print "crashpulse: <msg>" on stderr and return the exit code of err. */
int cp_cli_fail(const cp_error *err);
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

/* "crashpulse CMD ARG ..." with each argument quoted for a POSIX shell
 * where it needs it (argv[0] is the command's name); the value of each
 * option named in outputs (NULL-terminated: "-o", "--figures") is written
 * as OUTPUT, so that where a file was written does not change what is
 * recorded in it. malloc'd, NULL when out of memory. */
char *cp_cli_command_line(int argc, char **argv, const char *const *outputs);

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

#endif
