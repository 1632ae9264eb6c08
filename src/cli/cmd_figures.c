/* cmd_figures.c — `crashpulse figures` (placeholder until its layer lands). */
#include <stdio.h>

#include "cli/cli.h"

int cp_cmd_figures(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "crashpulse figures: not available in this build\n");
    return CP_EXIT_FAILURE;
}
