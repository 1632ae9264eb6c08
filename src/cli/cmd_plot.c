/* cmd_plot.c — `crashpulse plot`: one standard figure of a case as PNG, PDF
 * or SVG. Every option is checked before the models run, so bad input costs
 * nothing and leaves no file. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli/cli.h"
#include "crashpulse/analysis.h"
#include "crashpulse/cairo_out.h"
#include "crashpulse/figures.h"
#include "crashpulse/fileio.h"

#define SIZE_MIN_IN 1.0
#define SIZE_MAX_IN 100.0

static void help(void)
{
    printf(
        "usage: crashpulse plot [CASE] [--scenario NAME|all] [--set SECTION.KEY=VALUE]...\n"
        "                       --figure KIND -o FILE.png|FILE.pdf|FILE.svg\n"
        "                       [--dpi N] [--size WxH] [--units si|us] [--linear]\n"
        "                       [--caption TEXT]\n\n"
        "Draw one figure of the case (default: the paper's test without braking).\n\n"
        "  --figure KIND   force, accel, velocity, crush, hysteresis, summary, overlay,\n"
        "                  spectrum (overlay: the struck car's acceleration of each\n"
        "                  scenario; spectrum: amplitude spectra of the measured and\n"
        "                  simulated pulses). A case with [experiment] trace has the\n"
        "                  measured test drawn under the model; histogram, cdf,\n"
        "                  tornado of a case with [uncertainty], with\n"
        "                  [--quantity NAME] (default dv1_peak) [--samples N] [--seed S]\n"
        "                  [--threads N] (see 'crashpulse montecarlo --help')\n"
        "  -o FILE         output; the format follows the extension (.png .pdf .svg)\n"
        "  --dpi N         PNG resolution, 10 to 1200 (default 200)\n"
        "  --size WxH      page size in inches, each 1 to 100 (default 6.4x4.8,\n"
        "                  summary 6.4x7.2)\n"
        "  --units U       si (default) or us: second scales in lbf, ft/s², mph, in\n"
        "  --linear        force: overlay the linear curves A and B\n"
        "  --caption TEXT  caption line (default: Δt, e, f and the contact law)\n"
        "  --scenario all  overlay every scenario of the case file (at most %d)\n\n"
        "Exit status: 0 written, 1 failure inside, 2 bad input (nothing written).\n",
        CP_FIGURE_MAX_ANALYSES);
}

/* Value of "--opt V" / "--opt=V" at argv[*i]; NULL when argv[*i] is not opt.
 * *missing is set when the option has no value. */
static const char *take(const char *opt, int argc, char **argv, int *i, int *missing)
{
    size_t n = strlen(opt);
    *missing = 0;
    if (strncmp(argv[*i], opt, n) != 0)
        return NULL;
    if (argv[*i][n] == '=') {
        (*i)++;
        return argv[*i - 1] + n + 1;
    }
    if (argv[*i][n] != '\0')
        return NULL;
    if (*i + 1 >= argc) {
        *missing = 1;
        return NULL;
    }
    *i += 2;
    return argv[*i - 1];
}

/* "WxH" in inches. Split at the 'x' first: strtod alone would read "0x3"
 * as a hexadecimal number. */
static int parse_size(const char *text, double *w, double *h)
{
    const char *x = strpbrk(text, "xX");
    if (!x || x == text || x[1] == '\0' || strlen(text) >= 64)
        return -1;
    char first[64];
    memcpy(first, text, (size_t)(x - text));
    first[x - text] = '\0';
    const char *parts[2] = {first, x + 1};
    double *outs[2] = {w, h};
    for (int k = 0; k < 2; k++) {
        char *end;
        errno = 0;
        if (strpbrk(parts[k], "xX"))
            return -1;
        *outs[k] = strtod(parts[k], &end);
        if (end == parts[k] || *end != '\0' || errno != 0)
            return -1;
    }
    return 0;
}

/* The directory of path exists and is writable. */
static int check_out_dir(const char *path)
{
    char dir[CP_PATH_MAX];
    const char *slash = strrchr(path, '/');
    if (!slash)
        snprintf(dir, sizeof dir, ".");
    else if (slash == path)
        snprintf(dir, sizeof dir, "/");
    else
        snprintf(dir, sizeof dir, "%.*s", (int)(slash - path), path);
    struct stat st;
    if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode)) {
        fprintf(stderr, "crashpulse plot: %s: output directory %s does not exist\n", path, dir);
        return -1;
    }
    if (access(dir, W_OK) != 0) {
        fprintf(stderr, "crashpulse plot: %s: output directory %s is not writable\n", path,
                dir);
        return -1;
    }
    return 0;
}

int cp_cmd_plot(int argc, char **argv)
{
    if (cp_cli_is_mc_figure(argc, argv))
        return cp_cmd_plot_mc(argc, argv); /* histogram, cdf, tornado */
    cp_cli_case opt = {0};
    const char *kind_name = NULL, *out = NULL, *size = NULL, *units = "si", *caption = NULL;
    const char *dpi_text = NULL;
    int linear = 0;
    for (int i = 1; i < argc;) {
        const char *v;
        int missing;
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            help();
            return CP_EXIT_OK;
        }
        if (strcmp(argv[i], "--linear") == 0) {
            linear = 1;
            i++;
            continue;
        }
        if ((v = take("--figure", argc, argv, &i, &missing)))
            kind_name = v;
        else if ((v = take("-o", argc, argv, &i, &missing)) ||
                 (!missing && (v = take("--output", argc, argv, &i, &missing))))
            out = v;
        else if (!missing && (v = take("--dpi", argc, argv, &i, &missing)))
            dpi_text = v;
        else if (!missing && (v = take("--size", argc, argv, &i, &missing)))
            size = v;
        else if (!missing && (v = take("--units", argc, argv, &i, &missing)))
            units = v;
        else if (!missing && (v = take("--caption", argc, argv, &i, &missing)))
            caption = v;
        else if (missing)
            return cp_cli_usage("plot", "%s needs a value", argv[i]);
        else {
            int r = cp_cli_case_arg(&opt, argc, argv, &i);
            if (r < 0)
                return CP_EXIT_USAGE;
            if (r == 0)
                return cp_cli_usage("plot", "unknown option '%s'", argv[i]);
        }
    }

    cp_error err;
    cp_figure_kind kind;
    if (!kind_name)
        return cp_cli_usage("plot", "--figure is required (force, accel, velocity, crush, "
                                    "hysteresis, summary, overlay or spectrum)");
    if (cp_figure_kind_parse(kind_name, &kind, &err) != CP_OK)
        return cp_cli_usage("plot", "%s", err.msg);
    if (!out)
        return cp_cli_usage("plot", "-o FILE is required (.png, .pdf or .svg)");
    cp_cairo_format fmt;
    if (cp_cairo_format_from_path(out, &fmt, &err) != CP_OK)
        return cp_cli_usage("plot", "%s", err.msg);
    double dpi = 200.0;
    if (dpi_text) {
        if (cp_cli_parse_double("plot", "--dpi", dpi_text, &dpi) != 0)
            return CP_EXIT_USAGE;
        if (!(dpi >= CP_CAIRO_MIN_DPI && dpi <= CP_CAIRO_MAX_DPI))
            return cp_cli_usage("plot", "--dpi: expected %g to %g, found %s", CP_CAIRO_MIN_DPI,
                                CP_CAIRO_MAX_DPI, dpi_text);
    }
    double w_pt, h_pt;
    cp_figure_default_size(kind, &w_pt, &h_pt);
    if (size) {
        double w, h;
        if (parse_size(size, &w, &h) != 0)
            return cp_cli_usage("plot", "--size: expected WxH in inches (e.g. 6.4x4.8), found '%s'",
                                size);
        if (!(w >= SIZE_MIN_IN && w <= SIZE_MAX_IN && h >= SIZE_MIN_IN && h <= SIZE_MAX_IN))
            return cp_cli_usage("plot", "--size: expected each side %g to %g in, found '%s'",
                                SIZE_MIN_IN, SIZE_MAX_IN, size);
        w_pt = w * 72.0;
        h_pt = h * 72.0;
    }
    if (cp_cairo_check_size(fmt, w_pt, h_pt, dpi, &err) != CP_OK)
        return cp_cli_usage("plot", "%s", err.msg);
    int us;
    if (strcmp(units, "si") == 0)
        us = 0;
    else if (strcmp(units, "us") == 0)
        us = 1;
    else
        return cp_cli_usage("plot", "--units: expected si or us, found '%s'", units);
    if (check_out_dir(out) != 0)
        return CP_EXIT_USAGE;

    cp_caseset cs;
    size_t *sel, n_sel;
    int rc = cp_cli_load(&opt, NULL, &cs, &sel, &n_sel);
    if (rc != CP_EXIT_OK)
        return rc;
    if (n_sel > CP_FIGURE_MAX_ANALYSES) {
        free(sel);
        cp_caseset_free(&cs);
        return cp_cli_usage("plot", "--scenario all: %zu scenarios, a figure takes at most %d",
                            n_sel, CP_FIGURE_MAX_ANALYSES);
    }

    cp_error_clear(&err);
    cp_cli_runs runs = {0};
    cp_status st = cp_cli_analyze(&cs, sel, n_sel, CP_SIM_HISTORY, &runs, &err);
    if (st == CP_OK && opt.verbose)
        cp_cli_verbose(&runs);
    cp_figure *fig = NULL;
    if (st == CP_OK) {
        cp_figure_opts o;
        cp_figure_opts_default(&o);
        o.us_units = us;
        o.overlay_linear = linear;
        o.caption = caption;
        st = cp_figure_build(kind, runs.ptrs, n_sel, &o, &fig, &err);
    }
    if (st == CP_OK)
        st = cp_cairo_write(fig, out, w_pt, h_pt, dpi, &err);
    cp_figure_free(fig);
    cp_cli_runs_free(&runs);
    free(sel);
    cp_caseset_free(&cs);
    if (st != CP_OK)
        return cp_cli_fail(&err);
    return CP_EXIT_OK;
}
