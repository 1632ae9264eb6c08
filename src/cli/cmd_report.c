/* cmd_report.c — `crashpulse report` (placeholder until its layer lands). */
#include <stdio.h>

#include "cli/cli.h"

int cp_cmd_report(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "crashpulse report: not available in this build\n");
    return CP_EXIT_FAILURE;
}
