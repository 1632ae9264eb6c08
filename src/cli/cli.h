/* cli.h — the crashpulse subcommands and the option handling they share. */
#ifndef CP_CLI_H
#define CP_CLI_H

#include <stddef.h>

#include "crashpulse/analysis.h"
#include "crashpulse/caseio.h"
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

/* Analyse cs->cases[sel[k]] for k < n_sel with cp_analyze(flags). On failure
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

#endif
