/* main.c — crashpulse command-line entry point: dispatch to a subcommand. */
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli/cli.h"
#include "crashpulse/fileio.h"
#include "crashpulse/version.h"

static const struct {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
} commands[] = {
    {"simulate", cp_cmd_simulate, "simulate a case: Table 1 layout, JSON or CSV"},
    {"fit", cp_cmd_fit, "find k and cd for a target contact duration and restitution"},
    {"plot", cp_cmd_plot, "draw one figure of a case to PNG, PDF, SVG, EPS or PS"},
    {"figures", cp_cmd_figures, "the paper's figures, or every scenario's of case files"},
    {"report", cp_cmd_report, "write a PDF expert report for a case"},
    {"montecarlo", cp_cmd_montecarlo, "percentiles and sensitivity over uncertain inputs"},
    {"merge", cp_cmd_merge, "join Monte Carlo shard files into one result"},
    {"trace", cp_cmd_trace, "inspect a measured crash test: channels, filter, pulse metrics"},
    {"check", cp_cmd_check, "compare results and figures with stored baselines (CI)"},
};

static void usage(FILE *f)
{
    fprintf(f, "usage: crashpulse [--data-dir DIR] COMMAND [OPTIONS]\n"
               "       crashpulse --version | --help\n\ncommands:\n");
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        fprintf(f, "  %-10s %s\n", commands[i].name, commands[i].summary);
    fprintf(f, "\n'crashpulse COMMAND --help' describes a command.\n"
               "Every command takes --error-format json: each error as one JSON object\n"
               "on a line of standard error (file, line, key, message, exit_code).\n"
               "Exit status: 0 success, 1 failure inside (solver, library), 2 bad input.\n\n"
               "Data directory (fonts/ and templates/), the first of: --data-dir DIR;\n"
               "$CRASHPULSE_DATA_DIR; ../share/crashpulse beside the executable; the\n"
               "checkout the program was built in (%s).\n",
            cp_data_dir_built_in());
}

static int is_dir(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISDIR(st.st_mode);
}

/* A directory that holds crashpulse's data (its default report template). */
static int has_data(const char *dir)
{
    char p[CP_PATH_MAX + 64];
    snprintf(p, sizeof p, "%s/templates/report-full.tmpl", dir);
    return access(p, R_OK) == 0;
}

/* The data directory (README "Data directory"): an explicit --data-dir or
 * $CRASHPULSE_DATA_DIR must be a directory; otherwise ../share/crashpulse
 * beside the executable, then the built-in checkout, whichever holds the
 * data. Returns 0, or prints why and returns -1. */
static int find_data_dir(const char *given)
{
    cp_error err;
    const char *how = "--data-dir";
    if (!given || !*given) {
        given = getenv("CRASHPULSE_DATA_DIR");
        how = "CRASHPULSE_DATA_DIR";
    }
    if (given && *given) {
        if (!is_dir(given)) {
            fprintf(stderr, "crashpulse: %s %s: not a directory (%s)\n", how, given,
                    errno ? strerror(errno) : "exists but is not a directory");
            return -1;
        }
        if (cp_set_data_dir(given, &err) != CP_OK) {
            fprintf(stderr, "crashpulse: %s: %s\n", how, err.msg);
            return -1;
        }
        return 0;
    }
    char exe[CP_PATH_MAX];
    ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n > 0 && (size_t)n < sizeof exe - 32) {
        exe[n] = '\0';
        char *slash = strrchr(exe, '/');
        if (slash) {
            snprintf(slash, sizeof exe - (size_t)(slash - exe), "/../share/crashpulse");
            char real[PATH_MAX];
            if (has_data(exe) && realpath(exe, real))
                return cp_set_data_dir(real, &err) == CP_OK ? 0 : -1;
        }
    }
    return 0; /* the built-in checkout; a missing file is reported where used */
}

/* A command that succeeded has still failed when what it printed could not
 * be written (--help into /dev/full): standard output is flushed here and
 * its error reported like any other write error (exit 2). */
static int finish(int rc)
{
    errno = 0;
    if (fflush(stdout) != 0 || ferror(stdout)) {
        int e = errno;
        if (rc == CP_EXIT_OK) {
            fprintf(stderr, "crashpulse: cannot write to standard output: %s\n",
                    strerror(e ? e : EIO));
            rc = CP_EXIT_USAGE;
        }
    }
    return rc;
}

static int dispatch(int argc, char **argv)
{
    if (cp_cli_error_format(&argc, argv) != 0)
        return CP_EXIT_USAGE;
    /* --data-dir DIR (or --data-dir=DIR) anywhere: taken out before the
     * command sees its arguments */
    const char *data_dir = NULL;
    int k = 1;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--data-dir") == 0) {
            if (i + 1 >= argc) {
                fprintf(stderr, "crashpulse: --data-dir needs a directory\n");
                return CP_EXIT_USAGE;
            }
            data_dir = argv[++i];
            continue;
        }
        if (strncmp(argv[i], "--data-dir=", 11) == 0) {
            data_dir = argv[i] + 11;
            continue;
        }
        argv[k++] = argv[i];
    }
    argc = k;
    argv[argc] = NULL;
    if (find_data_dir(data_dir) != 0)
        return CP_EXIT_USAGE;
    if (argc < 2) {
        usage(stderr);
        return CP_EXIT_USAGE;
    }
    if (strcmp(argv[1], "--version") == 0 || strcmp(argv[1], "version") == 0) {
        printf("crashpulse %s (git %s)\ndata directory: %s\n", CP_VERSION, CP_GIT_REV,
               cp_data_dir());
        return CP_EXIT_OK;
    }
    if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0 ||
        strcmp(argv[1], "help") == 0) {
        usage(stdout);
        return CP_EXIT_OK;
    }
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (strcmp(argv[1], commands[i].name) == 0)
            return commands[i].run(argc - 1, argv + 1);
    if (cp_cli_json_errors())
        return cp_cli_fail_msg(CP_EXIT_USAGE, "unknown command '%s'", argv[1]);
    fprintf(stderr, "crashpulse: unknown command '%s'\n", argv[1]);
    usage(stderr);
    return CP_EXIT_USAGE;
}

int main(int argc, char **argv)
{
    /* SIGTERM, SIGINT, SIGHUP remove the temporary files of the outputs
     * being written (fileio.h) before the process ends. */
    cp_atomic_install_signal_cleanup();
    return finish(dispatch(argc, argv));
}
