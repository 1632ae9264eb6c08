/* cmd_plot.c — `crashpulse plot`: one standard figure of a case as PNG,
 * PDF, SVG, EPS or PostScript, with the runs of one or more case files and
 * a user's own data overlaid. Every option is checked before the models
 * run, so bad input costs nothing and leaves no file. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli/cli.h"
#include "crashpulse/analysis.h"
#include "crashpulse/cairo_out.h"
#include "crashpulse/csvtrace.h"
#include "crashpulse/figures.h"
#include "crashpulse/fileio.h"

#define MAX_WITH 8

static void help(void)
{
    printf(
        "usage: crashpulse plot [CASE] [--scenario NAME[,NAME...]|all]... [--set SECTION.KEY=VALUE]...\n"
        "                       --figure KIND -o FILE.png|.pdf|.svg|.eps|.ps\n"
        "                       [--with CASE[:SCENARIO]]... [--data FILE.csv:COLUMN]...\n"
        "                       [--style NAME|FILE] [--font-size PT] [--size WxH[in|mm|cm]]\n"
        "                       [--title T] [--xlabel T] [--ylabel T] [--xlim A,B] [--ylim A,B]\n"
        "                       [--legend POS] [--dpi N] [--transparent] [--svg-text]\n"
        "                       [--units si|us] [--linear] [--caption TEXT] [--strict]\n"
        "                       [--manifest FILE]\n\n"
        "Draw one figure of the case (default: the paper's test without braking).\n\n"
        "  --figure KIND     force, accel, velocity, crush, hysteresis, summary, overlay,\n"
        "                    spectrum (overlay: the struck car's acceleration of each run;\n"
        "                    spectrum: amplitude spectra of the measured and simulated\n"
        "                    pulses; a case with [experiment] trace has the measured test\n"
        "                    drawn under the model); histogram, cdf, tornado of a case\n"
        "                    with [uncertainty], with [--quantity NAME] (default dv1_peak)\n"
        "                    [--samples N] [--seed S] [--threads N] (see 'crashpulse\n"
        "                    montecarlo --help')\n"
        "  -o FILE           output; the format follows the extension; - for standard\n"
        "                    output, with --format png|pdf|svg|eps|ps\n"
        "  --scenario LIST   runs of the case file to draw: names separated by commas,\n"
        "                    or all; repeatable (at most %d runs in all)\n"
        "  --with CASE[:S]   add the base case (or scenario S, or a list) of another\n"
        "                    case file; repeatable\n"
        "  --data F.csv:COL  draw column COL (name or number) of a CSV file on the axes of\n"
        "                    its quantity, with its own legend entry; repeatable. The CSV\n"
        "                    has a header row, time first, units in brackets:\n"
        "                    'time [ms], a1 [g]' (README 'Data files')\n"
        "  --data-unit U     unit of data columns whose header gives none\n"
        "  --style S         default, paper (8 pt, single column), print (grayscale, a\n"
        "                    dash and marker per run), slides, or a style file (.ini)\n"
        "  --font-size PT    base text size, 4 to 40 pt (default: the style's)\n"
        "  --size WxH        page size, sides in in (default unit), mm, cm or pt:\n"
        "                    3.5x2.6, 88x66mm (default 6.4x4.8 in, summary 6.4x7.2)\n"
        "  --title, --xlabel, --ylabel TEXT   replace the automatic texts ('' removes)\n"
        "  --xlim A,B --ylim A,B              fixed axis limits (every panel)\n"
        "  --legend POS      best, upper-right, upper-left, lower-left, lower-right,\n"
        "                    outside (below the axes) or none\n"
        "  --dpi N           PNG resolution, 10 to 1200 (default 200; written as pHYs)\n"
        "  --transparent     no background (PNG with alpha)\n"
        "  --svg-text        SVG text as <text> elements (default: glyph outlines)\n"
        "  --units U         si (default) or us: second scales in lbf, ft/s², mph, in\n"
        "  --linear          force: overlay the linear curves A and B\n"
        "  --caption TEXT    caption line (default: Δt, e, f and the contact law)\n"
        "  --strict          exit 1 after writing when a run has a warning, a second\n"
        "                    impact, a creep stop or no linear curve B\n"
        "  --manifest FILE   write a JSON list of the files written with their SHA-256\n\n"
        "A figure whose text cannot fit the size is refused (exit 2), never clipped.\n"
        "Exit status: 0 written, 1 failure inside, 2 bad input (nothing written).\n",
        CP_FIGURE_MAX_ANALYSES);
}

/* The whole figure drawn in memory, then written to standard output: a
 * failure writes nothing. */
static cp_status write_stdout(const cp_figure *fig, cp_cairo_format fmt, double w_pt,
                              double h_pt, const cp_cairo_opts *o, cp_error *err)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *mem = open_memstream(&buf, &len);
    if (!mem)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory for the figure");
    cp_cairo *c = NULL;
    cp_status st = cp_cairo_open_opts(&c, fmt, mem, w_pt, h_pt, o, err);
    if (st == CP_OK) {
        st = cp_figure_render(fig, cp_cairo_canvas(c), 0, 0, w_pt, h_pt, err);
        if (st == CP_OK)
            st = cp_cairo_finish(c, err);
        else
            cp_cairo_free(c);
    }
    if (fclose(mem) != 0 && st == CP_OK)
        st = cp_error_set(err, CP_ERR_NOMEM, "out of memory for the figure");
    if (st == CP_OK && (fwrite(buf, 1, len, stdout) != len || fflush(stdout) != 0))
        st = cp_error_set(err, CP_ERR_IO, "cannot write the figure to standard output");
    free(buf);
    return st;
}

/* The directory of path exists and is writable: 0, else -1 after a usage
 * message. */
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
        cp_cli_fail_msg(CP_EXIT_USAGE, "plot: %s: output directory %s does not exist", path, dir);
        return -1;
    }
    if (access(dir, W_OK) != 0) {
        cp_cli_fail_msg(CP_EXIT_USAGE, "plot: %s: output directory %s is not writable", path,
                        dir);
        return -1;
    }
    return 0;
}

/* "PATH:SUFFIX" split at the last ':' whose suffix holds no '/' (so a
 * path may hold ':' where the suffix is given). */
static void split_suffix(const char *arg, char *path, size_t n, const char **suffix)
{
    const char *c = strrchr(arg, ':');
    *suffix = NULL;
    if (c && c != arg && c[1] && !strchr(c + 1, '/')) {
        snprintf(path, n, "%.*s", (int)(c - arg), arg);
        *suffix = c + 1;
    } else {
        snprintf(path, n, "%s", arg);
    }
}

/* What the command line asks of plot. */
typedef struct plot_args {
    cp_cli_case opt;
    cp_cli_fig fo;
    const char *kind_name, *out, *units, *caption;
    const char *format; /* --format, for -o - (standard output) */
    const char *manifest, *data_unit;
    const char *withs[MAX_WITH], *datas[CP_FIGURE_MAX_DATA];
    size_t n_with, n_data;
    int linear, strict;
} plot_args;

/* Read the options into *a: 0, 1 when --help was printed, or an exit code
 * (> 1) after a usage message. */
static int plot_parse(int argc, char **argv, plot_args *a)
{
    memset(a, 0, sizeof *a);
    cp_cli_fig_init(&a->fo);
    a->units = "si";
    for (int i = 1; i < argc;) {
        const char *v;
        int missing;
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            help();
            return 1;
        }
        if (strcmp(argv[i], "--linear") == 0 || strcmp(argv[i], "--strict") == 0) {
            if (argv[i][2] == 'l')
                a->linear = 1;
            else
                a->strict = 1;
            i++;
            continue;
        }
        int r = cp_cli_fig_arg(&a->fo, "plot", argc, argv, &i);
        if (r < 0)
            return CP_EXIT_USAGE;
        if (r > 0)
            continue;
        if ((v = cp_cli_take("--figure", argc, argv, &i, &missing)))
            a->kind_name = v;
        else if (!missing && ((v = cp_cli_take("-o", argc, argv, &i, &missing)) ||
                              (!missing && (v = cp_cli_take("--output", argc, argv, &i, &missing)))))
            a->out = v;
        else if (!missing && (v = cp_cli_take("--units", argc, argv, &i, &missing)))
            a->units = v;
        else if (!missing && (v = cp_cli_take("--format", argc, argv, &i, &missing)))
            a->format = v;
        else if (!missing && (v = cp_cli_take("--caption", argc, argv, &i, &missing)))
            a->caption = v;
        else if (!missing && (v = cp_cli_take("--manifest", argc, argv, &i, &missing)))
            a->manifest = v;
        else if (!missing && (v = cp_cli_take("--data-unit", argc, argv, &i, &missing)))
            a->data_unit = v;
        else if (!missing && (v = cp_cli_take("--with", argc, argv, &i, &missing))) {
            if (a->n_with >= MAX_WITH)
                return cp_cli_usage("plot", "more than %d --with options", MAX_WITH);
            a->withs[a->n_with++] = v;
        } else if (!missing && (v = cp_cli_take("--data", argc, argv, &i, &missing))) {
            if (a->n_data >= CP_FIGURE_MAX_DATA)
                return cp_cli_usage("plot", "more than %d --data options", CP_FIGURE_MAX_DATA);
            a->datas[a->n_data++] = v;
        } else if (missing)
            return cp_cli_usage("plot", "%s needs a value", argv[i]);
        else {
            r = cp_cli_case_arg(&a->opt, argc, argv, &i);
            if (r < 0)
                return CP_EXIT_USAGE;
            if (r == 0)
                return cp_cli_usage("plot", "unknown option '%s'", argv[i]);
        }
    }

    return 0;
}

/* The output's format: from the file name, or --format for -o -. Exit code. */
static int plot_format(const plot_args *a, cp_cairo_format *fmt, int *to_stdout_out)
{
    cp_error err;
    const char *out = a->out, *format = a->format;
    int to_stdout = strcmp(out, "-") == 0;
    *to_stdout_out = to_stdout;
    if (to_stdout) {
        /* standard output has no name to take the format from */
        char fake[64];
        if (!format)
            return cp_cli_usage("plot", "-o - (standard output) needs --format png, pdf, svg, "
                                        "eps or ps");
        snprintf(fake, sizeof fake, "stdout.%.32s", format);
        if (cp_cairo_format_from_path(fake, fmt, &err) != CP_OK)
            return cp_cli_usage("plot", "--format: expected png, pdf, svg, eps or ps, found "
                                        "'%s'", format);
    } else if (format) {
        return cp_cli_usage("plot", "--format is for -o - only: with a file the format "
                                    "follows its extension");
    } else if (cp_cairo_format_from_path(out, fmt, &err) != CP_OK) {
        return cp_cli_usage("plot", "%s", err.msg);
    }
    return CP_EXIT_OK;
}

/* What the options resolve to, checked before anything is loaded. */
typedef struct plot_setup {
    cp_figure_kind kind;
    cp_cairo_format fmt;
    int to_stdout, us;
    cp_style style;
    cp_cairo_opts copts;
    double w_pt, h_pt;
} plot_setup;

/* Check the options and resolve them into *s: the figure, the output, the
 * style, size and units. Exit code; a usage message where one is wrong. */
static int plot_resolve(const plot_args *a, plot_setup *s)
{
    cp_error err;
    int rc;
    if (!a->kind_name)
        return cp_cli_usage("plot", "--figure is required (force, accel, velocity, crush, "
                                    "hysteresis, summary, overlay or spectrum)");
    if (cp_figure_kind_parse(a->kind_name, &s->kind, &err) != CP_OK)
        return cp_cli_usage("plot", "%s", err.msg);
    if (!a->out)
        return cp_cli_usage("plot", "-o FILE is required (.png, .pdf, .svg, .eps or .ps)");
    s->to_stdout = 0;
    if ((rc = plot_format(a, &s->fmt, &s->to_stdout)) != CP_EXIT_OK)
        return rc;
    rc = cp_cli_fig_resolve(&a->fo, "plot", &s->style, &s->copts);
    if (rc != CP_EXIT_OK)
        return rc;
    cp_figure_default_size(s->kind, &s->w_pt, &s->h_pt);
    if ((rc = cp_cli_fig_size(&a->fo, "plot", &s->w_pt, &s->h_pt)) != CP_EXIT_OK)
        return rc;
    if (cp_cairo_check_size(s->fmt, s->w_pt, s->h_pt, s->copts.dpi, &err) != CP_OK)
        return cp_cli_usage("plot", "%s", err.msg);
    if (strcmp(a->units, "si") == 0)
        s->us = 0;
    else if (strcmp(a->units, "us") == 0)
        s->us = 1;
    else
        return cp_cli_usage("plot", "--units: expected si or us, found '%s'", a->units);
    if (!s->to_stdout && check_out_dir(a->out) != 0)
        return CP_EXIT_USAGE;
    return CP_EXIT_OK;
}

/* A case file of --with, the runs chosen from it and their analyses. */
typedef struct plot_with {
    cp_caseset cs;
    int loaded;
    size_t *sel, n_sel;
    cp_cli_runs runs;
} plot_with;

/* Everything plot loads and runs, released by plot_inputs_free. */
typedef struct plot_inputs {
    cp_caseset cs; /* the case file */
    size_t *sel, n_sel;
    cp_cli_budget budget; /* of the case file and every --with together */
    cp_cli_runs runs;
    plot_with with[MAX_WITH];
    cp_csvtrace traces[CP_FIGURE_MAX_DATA]; /* --data */
    cp_figure_data data[CP_FIGURE_MAX_DATA];
    char labels[CP_FIGURE_MAX_DATA][CP_CSVTRACE_NAME_MAX + 80];
    const cp_analysis *ptrs[CP_FIGURE_MAX_ANALYSES]; /* every run, in legend order */
    size_t na;
} plot_inputs;

/* The runs the case files' plans select so far must fit one figure
 * (cp_cli_budget.then): checked before their cases are built. */
static cp_status plot_runs_fit(const cp_cli_budget *b, void *user, cp_error *err)
{
    (void)user;
    if (b->counted > CP_FIGURE_MAX_ANALYSES)
        return cp_error_set(err, CP_ERR_INPUT,
                            "plot: %zu runs selected; a figure takes at most %d (choose them "
                            "with --scenario a,b,c)",
                            b->counted, CP_FIGURE_MAX_ANALYSES);
    return CP_OK;
}

/* --with: other case files, loaded and checked before anything runs; the
 * runs of all case files together must fit one figure. */
static cp_status plot_load_withs(const plot_args *a, plot_inputs *in, cp_error *err)
{
    cp_status st = CP_OK;
    size_t total = in->n_sel;
    for (size_t k = 0; k < a->n_with && st == CP_OK; k++) {
        plot_with *w = &in->with[k];
        char path[CP_PATH_MAX];
        const char *scen;
        split_suffix(a->withs[k], path, sizeof path, &scen);
        cp_cli_case wo = {0};
        if (scen) {
            wo.scenarios[0] = scen;
            wo.n_scenarios = 1;
        }
        /* the budgets on the file's plan, before its cases are built */
        cp_cli_budget_lists(&in->budget, &wo, NULL);
        if ((st = cp_caseset_load_check(&w->cs, path, NULL, 0, cp_cli_build_select(&wo, NULL),
                                        cp_cli_budget_check, &in->budget, err)) != CP_OK)
            break;
        w->loaded = 1;
        w->sel = calloc(w->cs.n, sizeof *w->sel);
        if (!w->sel)
            st = cp_error_set(err, CP_ERR_NOMEM, "out of memory");
        else
            st = cp_cli_select(&wo, NULL, &w->cs, w->sel, &w->n_sel, err);
        total += w->n_sel;
    }
    if (st == CP_OK && total > CP_FIGURE_MAX_ANALYSES)
        st = cp_error_set(err, CP_ERR_INPUT,
                          "plot: %zu runs selected; a figure takes at most %d (choose them with "
                          "--scenario a,b,c)",
                          total, CP_FIGURE_MAX_ANALYSES);
    return st;
}

/* --data k: the user's column, in SI, with its legend label. */
static cp_status plot_load_data(const plot_args *a, plot_inputs *in, size_t k, cp_error *err)
{
    char path[CP_PATH_MAX];
    const char *col;
    split_suffix(a->datas[k], path, sizeof path, &col);
    if (!col)
        return cp_error_set(err, CP_ERR_INPUT,
                            "--data %s: expected FILE.csv:COLUMN (a column name or number)",
                            a->datas[k]);
    cp_csvtrace_opts to;
    cp_csvtrace_opts_default(&to);
    to.g = in->cs.cases[in->sel[0]].g;
    to.default_unit = a->data_unit;
    cp_status st = cp_csvtrace_load(path, &to, &in->traces[k], err);
    if (st != CP_OK)
        return st;
    const cp_csvtrace_col *c = cp_csvtrace_find(&in->traces[k], col, err);
    if (!c)
        return CP_ERR_INPUT;
    if (c->dim != CP_DIM_FORCE && c->dim != CP_DIM_ACCEL && c->dim != CP_DIM_SPEED &&
        c->dim != CP_DIM_LENGTH)
        return cp_error_set(err, CP_ERR_INPUT,
                            "%s: column '%s' has %s; a figure draws a force, an "
                            "acceleration, a speed or a crush (give its unit in the header, "
                            "\"%s [g]\", or --data-unit)",
                            path, c->name, c->unit[0] ? cp_units_dim_str(c->dim) : "no unit",
                            c->name);
    char stem[256];
    char *label = in->labels[k];
    size_t n = sizeof in->labels[k];
    if (a->n_data > 1)
        snprintf(label, n, "%s (%s)", c->name, cp_cli_stem(path, stem, sizeof stem));
    else
        snprintf(label, n, "%s", c->name);
    in->data[k] = (cp_figure_data){label, c->dim, in->traces[k].t, c->v, in->traces[k].n};
    return CP_OK;
}

/* The runs of the case file, then of each --with, collected in ptrs. */
static cp_status plot_run(const plot_args *a, plot_inputs *in, cp_error *err)
{
    cp_status st = cp_cli_analyze(&in->cs, in->sel, in->n_sel, CP_SIM_HISTORY, &in->runs, err);
    for (size_t k = 0; k < a->n_with && st == CP_OK; k++) {
        plot_with *w = &in->with[k];
        st = cp_cli_analyze(&w->cs, w->sel, w->n_sel, CP_SIM_HISTORY, &w->runs, err);
    }
    if (st != CP_OK)
        return st;
    for (size_t k = 0; k < in->runs.n; k++)
        in->ptrs[in->na++] = &in->runs.an[k];
    for (size_t w = 0; w < a->n_with; w++)
        for (size_t k = 0; k < in->with[w].runs.n; k++)
            in->ptrs[in->na++] = &in->with[w].runs.an[k];
    if (a->opt.verbose) {
        cp_cli_verbose(&in->runs);
        for (size_t w = 0; w < a->n_with; w++)
            cp_cli_verbose(&in->with[w].runs);
    }
    return CP_OK;
}

/* The figure of the runs and the data, as the options ask. */
static cp_status plot_build(const plot_args *a, const plot_setup *s, const plot_inputs *in,
                            cp_figure **fig, cp_error *err)
{
    cp_figure_opts o;
    cp_figure_opts_default(&o);
    o.us_units = s->us;
    o.overlay_linear = a->linear;
    o.caption = a->caption;
    o.style = &s->style;
    o.title = a->fo.title;
    o.xlabel = a->fo.xlabel;
    o.ylabel = a->fo.ylabel;
    o.have_xlim = a->fo.have_xlim;
    o.have_ylim = a->fo.have_ylim;
    memcpy(o.xlim, a->fo.xlim, sizeof o.xlim);
    memcpy(o.ylim, a->fo.ylim, sizeof o.ylim);
    o.data = in->data;
    o.n_data = a->n_data;
    return cp_figure_build(s->kind, in->ptrs, in->na, &o, fig, err);
}

/* The figure to its file (written atomically) or to standard output. */
static cp_status plot_write(const cp_figure *fig, const plot_args *a, const plot_setup *s,
                            cp_error *err)
{
    if (s->to_stdout)
        return write_stdout(fig, s->fmt, s->w_pt, s->h_pt, &s->copts, err);
    return cp_cairo_write_opts(fig, a->out, s->w_pt, s->h_pt, &s->copts, err);
}

/* --strict: the number of issues of the runs drawn. */
static size_t plot_issues(const plot_args *a, const plot_inputs *in)
{
    size_t issues = 0;
    for (size_t k = 0; k < in->na; k++)
        issues += cp_cli_strict_issues(in->ptrs[k], k < in->runs.n ? a->opt.case_path : NULL);
    return issues;
}

static void plot_inputs_free(const plot_args *a, plot_inputs *in)
{
    cp_cli_runs_free(&in->runs);
    for (size_t k = 0; k < MAX_WITH; k++) {
        cp_cli_runs_free(&in->with[k].runs);
        if (in->with[k].loaded)
            cp_caseset_free(&in->with[k].cs);
        free(in->with[k].sel);
    }
    for (size_t k = 0; k < a->n_data; k++)
        cp_csvtrace_free(&in->traces[k]);
    free(in->sel);
    cp_caseset_free(&in->cs);
}

/* --manifest: the list of the one file written. */
static int plot_manifest(const char *out, const char *manifest)
{
    cp_cli_manifest m;
    cp_cli_manifest_init(&m);
    cp_cli_manifest_add(&m, out);
    int rc = cp_cli_manifest_write(&m, manifest);
    cp_cli_manifest_free(&m);
    return rc;
}

int cp_cmd_plot(int argc, char **argv)
{
    if (cp_cli_is_mc_figure(argc, argv))
        return cp_cmd_plot_mc(argc, argv); /* histogram, cdf, tornado */
    plot_args pa;
    int rc = plot_parse(argc, argv, &pa);
    if (rc == 1)
        return CP_EXIT_OK;
    if (rc != 0)
        return rc;
    plot_setup s;
    if ((rc = plot_resolve(&pa, &s)) != CP_EXIT_OK)
        return rc;

    plot_inputs in;
    memset(&in, 0, sizeof in);
    cp_cli_budget_init(&in.budget, CP_SIM_HISTORY);
    in.budget.then = plot_runs_fit;
    rc = cp_cli_load_budget(&pa.opt, NULL, &in.budget, &in.cs, &in.sel, &in.n_sel);
    if (rc != CP_EXIT_OK)
        return rc;
    cp_error err;
    cp_error_clear(&err);
    cp_figure *fig = NULL;
    size_t issues = 0;
    cp_status st = plot_load_withs(&pa, &in, &err);
    for (size_t k = 0; k < pa.n_data && st == CP_OK; k++)
        st = plot_load_data(&pa, &in, k, &err);
    if (st == CP_OK)
        st = plot_run(&pa, &in, &err);
    if (st == CP_OK)
        st = plot_build(&pa, &s, &in, &fig, &err);
    if (st == CP_OK)
        st = plot_write(fig, &pa, &s, &err);
    if (st == CP_OK && pa.strict)
        issues = plot_issues(&pa, &in);
    cp_figure_free(fig);
    plot_inputs_free(&pa, &in);
    if (st != CP_OK)
        return cp_cli_fail(&err);
    if (pa.manifest && (rc = plot_manifest(pa.out, pa.manifest)) != CP_EXIT_OK)
        return rc;
    return issues ? CP_EXIT_FAILURE : CP_EXIT_OK;
}
