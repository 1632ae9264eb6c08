/* main.c — crashpulse command-line entry point: dispatch to a subcommand. */
#include <stdio.h>
#include <string.h>

#include "cli/cli.h"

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
    {"check", cp_cmd_check, "compare results and figures with stored baselines (CI)"},
};

static void usage(FILE *f)
{
    fprintf(f, "usage: crashpulse COMMAND [OPTIONS]\n"
               "       crashpulse --version | --help\n\ncommands:\n");
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        fprintf(f, "  %-10s %s\n", commands[i].name, commands[i].summary);
    fprintf(f, "\n'crashpulse COMMAND --help' describes a command.\n"
               "Every command takes --error-format json: each error as one JSON object\n"
               "on a line of standard error (file, line, key, message, exit_code).\n"
               "Exit status: 0 success, 1 failure inside (solver, library), 2 bad input.\n");
}

int main(int argc, char **argv)
{
    if (cp_cli_error_format(&argc, argv) != 0)
        return CP_EXIT_USAGE;
    if (argc < 2) {
        usage(stderr);
        return CP_EXIT_USAGE;
    }
    if (strcmp(argv[1], "--version") == 0 || strcmp(argv[1], "version") == 0) {
        printf("crashpulse %s (git %s)\n", CP_VERSION, CP_GIT_REV);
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
