/* cmd_plot.c — `crashpulse plot` (placeholder until its layer lands). */
#include <stdio.h>

#include "cli/cli.h"

int cp_cmd_plot(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "crashpulse plot: not available in this build\n");
    return CP_EXIT_FAILURE;
}
