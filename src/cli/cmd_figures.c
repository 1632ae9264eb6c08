/* cmd_figures.c — `crashpulse figures`: regenerate the simulation side of
 * the paper's figures from templates/brach2003.ini as PNG and PDF, into an
 * output directory created here when missing (parents too, as mkdir -p).
 * The set is written all or nothing: on failure no figure file is left and
 * the directories this run created are removed again. */
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "cli/cli.h"
#include "crashpulse/cairo_out.h"
#include "crashpulse/figures.h"
#include "crashpulse/fileio.h"

#define DEFAULT_DIR "reports/figures"

static void help(void)
{
    printf("usage: crashpulse figures [-o DIR] [--dpi N]\n\n"
           "Regenerate the simulation side of the paper's figures (Figs 6-10, 13, 14 and\n"
           "the trend of Figs 2, 3) from templates/brach2003.ini, as PNG and PDF.\n\n"
           "  -o DIR     output directory, created with any missing parents\n"
           "             (default %s)\n"
           "  --dpi N    PNG resolution, 10 to 1200 (default 200)\n\n"
           "All files are written or none: after a failure no new file is left.\n"
           "Exit status: 0 written, 1 failure inside, 2 bad input (including an\n"
           "output path that exists and is not a directory, or cannot be written).\n",
           DEFAULT_DIR);
}

int cp_cmd_figures(int argc, char **argv)
{
    const char *dir = NULL, *dpi_text = NULL;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            help();
            return CP_EXIT_OK;
        }
        if ((strcmp(a, "-o") == 0 || strcmp(a, "--output") == 0) && i + 1 < argc)
            dir = argv[++i];
        else if (strncmp(a, "--output=", 9) == 0)
            dir = a + 9;
        else if (strcmp(a, "--dpi") == 0 && i + 1 < argc)
            dpi_text = argv[++i];
        else if (strncmp(a, "--dpi=", 6) == 0)
            dpi_text = a + 6;
        else if (strcmp(a, "-o") == 0 || strcmp(a, "--output") == 0 || strcmp(a, "--dpi") == 0)
            return cp_cli_usage("figures", "%s needs a value", a);
        else
            return cp_cli_usage("figures", "unknown argument '%s'", a);
    }
    double dpi = 200.0;
    if (dpi_text) {
        if (cp_cli_parse_double("figures", "--dpi", dpi_text, &dpi) != 0)
            return CP_EXIT_USAGE;
        if (!(dpi >= CP_CAIRO_MIN_DPI && dpi <= CP_CAIRO_MAX_DPI))
            return cp_cli_usage("figures", "--dpi: expected %g to %g, found %s",
                                CP_CAIRO_MIN_DPI, CP_CAIRO_MAX_DPI, dpi_text);
    }
    if (!dir)
        dir = DEFAULT_DIR;
    cp_error err;
    size_t made = 0;
    if (cp_make_dirs(dir, &made, &err) != CP_OK) {
        fprintf(stderr, "crashpulse figures: %s\n", err.msg);
        return CP_EXIT_USAGE;
    }
    if (access(dir, W_OK) != 0) {
        fprintf(stderr, "crashpulse figures: %s: output directory is not writable\n", dir);
        cp_remove_made_dirs(dir, made);
        return CP_EXIT_USAGE;
    }

    char path[CP_PATH_MAX];
    cp_data_path(path, sizeof path, "templates", "brach2003.ini");
    cp_caseset cs;
    if (cp_caseset_load(&cs, path, NULL, 0, &err) != CP_OK) {
        cp_remove_made_dirs(dir, made);
        return cp_cli_fail(&err);
    }
    size_t n = 0;
    cp_status s = cp_figures_paper(&cs, dir, dpi, &n, &err);
    cp_caseset_free(&cs);
    if (s != CP_OK) {
        cp_remove_made_dirs(dir, made); /* empty again: the set left no file */
        return cp_cli_fail(&err);
    }
    printf("crashpulse figures: wrote %zu files to %s\n", n, dir);
    return CP_EXIT_OK;
}
