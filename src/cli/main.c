/* main.c — crashpulse command-line entry point (placeholder until the CLI lands). */
#include <stdio.h>
#include <string.h>

int main(int argc, char **argv)
{
    if (argc > 1 && strcmp(argv[1], "--version") == 0) {
        printf("crashpulse %s (%s)\n", CP_VERSION, CP_GIT_REV);
        return 0;
    }
    fprintf(stderr, "crashpulse: no command yet\n");
    return 2;
}
