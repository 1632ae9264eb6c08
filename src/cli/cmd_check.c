/* cmd_check.c — placeholder, replaced below. */
#include "cli/cli.h"
int cp_cmd_check(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    return CP_EXIT_FAILURE;
}
