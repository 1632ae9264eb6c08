/* cmd_report.c — `crashpulse report`: the PDF expert report of a case file
 * (every scenario by default), laid out by a template (report.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli/cli.h"
#include "crashpulse/analysis.h"
#include "crashpulse/fileio.h"
#include "crashpulse/report.h"

static void help(void)
{
    printf("usage: crashpulse report [CASE] [--template FILE] [--scenario NAME|all]\n"
           "                         [--set SECTION.KEY=VALUE]... [-o FILE.pdf] [--figures DIR]\n\n"
           "Write a PDF report of the case: title page with provenance, inputs, the\n"
           "results in the layout of the paper's Table 1, linear curves A and B,\n"
           "figures, notes on events and differences from the paper, and a summary.\n\n"
           "  CASE               case file (default: templates/brach2003.ini); several, or\n"
           "                     directories of them (every *.ini): one report each, as\n"
           "                     DIR/<case name>.pdf with -o DIR (default reports/)\n"
           "  --keep-going       with several case files: go on after one fails\n"
           "  --template FILE    report template (default: templates/report-full.tmpl;\n"
           "                     templates/report-summary.tmpl is a one-page summary)\n"
           "  --scenario NAME    one scenario, or 'all' (default: all)\n"
           "  --set K=V          override a case key in every scenario; repeatable\n"
           "  -o FILE.pdf        output (default: reports/<case name>.pdf); - for standard output\n"
           "  --figures DIR      also write every figure as PNG and PDF into DIR\n"
           "  --analyst TEXT     who signs (else the case's [report] analyst)\n"
           "  --credentials TEXT the analyst's credentials (else [report] credentials)\n"
           "  --firm TEXT        the firm (else [report] firm)\n"
           "  --case-number TEXT the case number (else [report] case_number)\n"
           "  --units U          results in si (default), us (mph, lbf·s, in, lbf) or\n"
           "                     both (a US row under each SI row); inputs show both\n"
           "  --verbose          solver diagnostics and warnings on stderr (never in the PDF)\n"
           "  --style S          look of the figures: default, paper, print, slides or a\n"
           "                     style file (README 'Figures for papers'); captions stay\n"
           "  --samples N        Monte Carlo samples of the uncertainty section (else the\n"
           "                     case's [uncertainty] samples); recorded in the report\n"
           "  --seed S           its random seed (else the case's); recorded likewise\n"
           "  --threads N        threads for it (default: the machine's cores; the\n"
           "                     numbers do not depend on it)\n"
           "  --sobol            also Sobol indices with their 95 %% intervals in the\n"
           "                     uncertainty section (inputs + 2 runs a sample); recorded too\n"
           "Without an analyst the report prints [analyst name] and says it is a draft.\n"
           "The title page lists the command line and every --set with the value it\n"
           "replaced, and the SHA-256 of the inputs as run beside the case file's.\n\n"
           "SOURCE_DATE_EPOCH (seconds since 1970) fixes the report date; with it the\n"
           "PDF is byte-for-byte reproducible.\n");
}

/* A figure's file name in --figures DIR: its name (at most 159
 * characters, report.c) and ".png" or ".pdf"; with the '/' the directory's
 * name leaves room for it within CP_PATH_MAX. */
#define REPORT_FIGNAME_MAX (159 + 4)
#define REPORT_FIGDIR_MAX (CP_PATH_MAX - 1 - 1 - REPORT_FIGNAME_MAX)

/* reports/<basename of case without extension>.pdf; *made is set when
 * reports/ was created here (removed again should the report fail). */
static int default_output(const char *case_path, char *out, size_t n, int *made)
{
    const char *base = strrchr(case_path, '/');
    base = base ? base + 1 : case_path;
    size_t len = strlen(base);
    const char *dot = strrchr(base, '.');
    if (dot && dot != base)
        len = (size_t)(dot - base);
    struct stat st;
    *made = 0;
    if (stat("reports", &st) != 0) {
        if (mkdir("reports", 0777) != 0)
            return -1;
        *made = 1;
    }
    snprintf(out, n, "reports/%.*s.pdf", (int)len, base);
    return 0;
}

static int option_value(int argc, char **argv, int *i, const char *name, const char **val)
{
    size_t n = strlen(name);
    if (strcmp(argv[*i], name) == 0) {
        if (*i + 1 >= argc)
            return -1;
        *val = argv[*i + 1];
        *i += 2;
        return 1;
    }
    if (strncmp(argv[*i], name, n) == 0 && argv[*i][n] == '=') {
        *val = argv[*i] + n + 1;
        *i += 1;
        return 1;
    }
    return 0;
}

/* What --samples and --seed changed, in the words of the report ("--samples
 * 500 (replaced 2000)"), from the settings of the first scenario that has
 * distributions; "" when neither was given or no scenario has any. */
static cp_status mc_settings_note(const cp_caseset *cs, const size_t *sel, size_t n_sel,
                                  const cp_cli_mc_opts *mo, char *note, size_t n, cp_error *err)
{
    note[0] = '\0';
    if (!mo->samples_set && !mo->seed_set && !mo->sobol)
        return CP_OK;
    cp_cli_mc_opts from_case;
    cp_cli_mc_opts_default(&from_case);
    for (size_t k = 0; k < n_sel; k++) {
        cp_unc_spec spec;
        cp_status st = cp_cli_mc_specs(cs, &sel[k], 1, &from_case, &spec, err);
        if (st != CP_OK)
            return st;
        if (spec.n == 0)
            continue;
        int w = 0;
        if (mo->samples_set)
            w = snprintf(note, n, "--samples %ld (replaced %ld)", mo->samples, spec.samples);
        if (mo->seed_set && w >= 0 && (size_t)w < n)
            w += snprintf(note + w, n - (size_t)w, "%s--seed %llu (replaced %llu)",
                          w ? "; " : "", mo->seed, (unsigned long long)spec.seed);
        if (mo->sobol && w >= 0 && (size_t)w < n)
            snprintf(note + w, n - (size_t)w, "%s--sobol (Sobol indices)", w ? "; " : "");
        return CP_OK;
    }
    return cp_error_set(err, CP_ERR_INPUT,
                        "%s: no scenario of the report has [uncertainty] distributions, so "
                        "there is nothing for --samples, --seed or --sobol to change",
                        cs->source);
}

/* The template's limits for the scenarios a case file's plan selects
 * (cp_cli_budget.then). */
static cp_status report_check(const cp_cli_budget *b, void *user, cp_error *err)
{
    return cp_report_template_check(user, b->counted, err);
}

static int report_one(int argc, char **argv)
{
    cp_cli_case opt = {0};
    const char *tmpl_path = NULL, *out = NULL, *figdir = NULL;
    const char *analyst = NULL, *credentials = NULL, *firm = NULL, *case_number = NULL;
    const char *units = "si", *style_name = NULL;
    const char *samples = NULL, *seed = NULL, *threads = NULL;
    int sobol = 0;
    for (int i = 1; i < argc;) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            help();
            return CP_EXIT_OK;
        }
        if (strcmp(argv[i], "--sobol") == 0) {
            sobol = 1;
            i++;
            continue;
        }
        int r = option_value(argc, argv, &i, "--template", &tmpl_path);
        if (r == 0)
            r = option_value(argc, argv, &i, "-o", &out);
        if (r == 0)
            r = option_value(argc, argv, &i, "--output", &out);
        if (r == 0)
            r = option_value(argc, argv, &i, "--figures", &figdir);
        if (r == 0)
            r = option_value(argc, argv, &i, "--analyst", &analyst);
        if (r == 0)
            r = option_value(argc, argv, &i, "--credentials", &credentials);
        if (r == 0)
            r = option_value(argc, argv, &i, "--firm", &firm);
        if (r == 0)
            r = option_value(argc, argv, &i, "--case-number", &case_number);
        if (r == 0)
            r = option_value(argc, argv, &i, "--units", &units);
        if (r == 0)
            r = option_value(argc, argv, &i, "--style", &style_name);
        if (r == 0)
            r = option_value(argc, argv, &i, "--samples", &samples);
        if (r == 0)
            r = option_value(argc, argv, &i, "--seed", &seed);
        if (r == 0)
            r = option_value(argc, argv, &i, "--threads", &threads);
        if (r < 0)
            return cp_cli_usage("report", "option '%s' needs a value", argv[i]);
        if (r > 0)
            continue;
        r = cp_cli_case_arg(&opt, argc, argv, &i);
        if (r < 0)
            return CP_EXIT_USAGE;
        if (r > 0)
            continue;
        return cp_cli_usage("report", "unknown option '%s'", argv[i]);
    }
    if ((out && !*out) || (figdir && !*figdir) || (tmpl_path && !*tmpl_path))
        return cp_cli_usage("report", "empty file name given to an option");
    /* Texts the report prints whole: each at most as long as the case
     * file's [report] key it stands for; longer is refused, never cut. */
    const struct {
        const char *opt, *value, *key;
        size_t max;
    } texts[] = {
        {"--analyst", analyst, "analyst", CP_TITLE_MAX - 1},
        {"--credentials", credentials, "credentials", CP_TITLE_MAX - 1},
        {"--firm", firm, "firm", CP_TITLE_MAX - 1},
        {"--case-number", case_number, "case_number", CP_NAME_MAX - 1},
    };
    for (size_t k = 0; k < sizeof texts / sizeof texts[0]; k++)
        if (texts[k].value && strlen(texts[k].value) > texts[k].max)
            return cp_cli_usage("report",
                                "%s: the text is %zu characters long; at most %zu are allowed "
                                "(as for [report] %s in a case file): nothing was cut, shorten it",
                                texts[k].opt, strlen(texts[k].value), texts[k].max,
                                texts[k].key);
    /* DIR/NAME.png of every figure must fit a path (REPORT_FIGDIR_MAX) */
    if (figdir && strlen(figdir) > REPORT_FIGDIR_MAX)
        return cp_cli_usage("report",
                            "--figures: the directory's name is %zu characters long; at most %d "
                            "are allowed (a figure's file name of up to %d characters is added "
                            "to it, within a path of %d)",
                            strlen(figdir), REPORT_FIGDIR_MAX, REPORT_FIGNAME_MAX,
                            CP_PATH_MAX - 1);
    if (out && strcmp(out, "-") == 0 && figdir)
        return cp_cli_usage("report", "-o - (standard output) takes no --figures: the "
                                      "figures are files; give -o FILE.pdf");

    cp_output_units ounits;
    if (cp_cli_units("report", units, &ounits) != 0)
        return CP_EXIT_USAGE;
    cp_cli_mc_opts mo;
    cp_cli_mc_opts_default(&mo);
    int mrc = cp_cli_mc_opts_set("report", samples, seed, threads, &mo);
    if (mrc != CP_EXIT_OK)
        return mrc;
    mo.sobol = sobol;

    cp_style style;
    if (style_name) {
        cp_error serr;
        if (cp_style_load(style_name, &style, &serr) != CP_OK)
            return cp_cli_fail(&serr);
    }

    char def_case[CP_PATH_MAX];
    if (!opt.case_path)
        opt.case_path = cp_data_path(def_case, sizeof def_case, "templates", "brach2003.ini");

    /* The template first: what it expands to for the scenarios selected,
     * and the work budgets, are checked on the case file's plan, before
     * any case is built. */
    cp_error err;
    cp_error_clear(&err);
    cp_report_template *tmpl = NULL;
    if (cp_report_template_load(tmpl_path, &tmpl, &err) != CP_OK)
        return cp_cli_fail(&err);
    cp_cli_budget budget;
    cp_cli_budget_init(&budget, CP_SIM_HISTORY);
    budget.then = report_check;
    budget.then_user = tmpl;
    cp_caseset cs;
    size_t *sel, n_sel;
    int rc = cp_cli_load_budget(&opt, "all", &budget, &cs, &sel, &n_sel);
    if (rc != CP_EXIT_OK) {
        cp_report_template_free(tmpl);
        return rc;
    }
    /* as built: the plan's count again */
    cp_status st = cp_report_template_check(tmpl, n_sel, &err);

    char def_out[CP_PATH_MAX];
    int made_reports = 0;
    if (st == CP_OK && !out) {
        if (default_output(opt.case_path, def_out, sizeof def_out, &made_reports) != 0)
            st = cp_error_set(&err, CP_ERR_IO, "cannot create the directory reports/ for the "
                                               "default output (give -o FILE.pdf)");
        out = def_out;
    }

    cp_cli_runs runs = {0};
    if (st == CP_OK)
        st = cp_cli_analyze(&cs, sel, n_sel, CP_SIM_HISTORY, &runs, &err);
    /* @uncertainty: the Monte Carlo runs of the scenarios with distributions */
    cp_mc_result *mc = NULL;
    cp_unc_spec *specs = NULL;
    char mc_note[256] = "";
    if (st == CP_OK && (mo.samples_set || mo.seed_set) &&
        !cp_report_template_has_uncertainty(tmpl))
        st = cp_error_set(&err, CP_ERR_INPUT,
                          "%s: the template has no uncertainty section (@uncertainty), so "
                          "there is nothing for --samples or --seed to change",
                          tmpl_path ? tmpl_path : "templates/report-full.tmpl");
    if (st == CP_OK && cp_report_template_has_uncertainty(tmpl)) {
        specs = calloc(n_sel, sizeof *specs);
        st = specs ? cp_cli_mc_specs(&cs, sel, n_sel, &mo, specs, &err)
                   : cp_error_set(&err, CP_ERR_NOMEM, "out of memory");
        if (st == CP_OK)
            st = mc_settings_note(&cs, sel, n_sel, &mo, mc_note, sizeof mc_note, &err);
        if (st == CP_OK)
            st = cp_cli_mc_run(&cs, sel, n_sel, specs, &mo, &mc, &err);
    }
    if (st == CP_OK && opt.verbose)
        cp_cli_verbose(&runs);
    /* the overrides of the reported cases, for the title page */
    cp_override *ovr = NULL;
    size_t n_ovr = 0;
    if (st == CP_OK && cs.n_overrides) {
        ovr = malloc(cs.n_overrides * sizeof *ovr);
        if (!ovr)
            st = cp_error_set(&err, CP_ERR_NOMEM, "out of memory");
        for (size_t k = 0; ovr && k < cs.n_overrides; k++)
            for (size_t j = 0; j < n_sel; j++)
                if (cs.overrides[k].case_index == sel[j]) {
                    ovr[n_ovr++] = cs.overrides[k];
                    break;
                }
    }
    static const char *const outputs[] = {"-o", "--output", "--figures", NULL};
    char *cmdline = st == CP_OK ? cp_cli_command_line(argc, argv, outputs) : NULL;
    if (st == CP_OK && !cmdline)
        st = cp_error_set(&err, CP_ERR_NOMEM, "out of memory");
    if (st == CP_OK) {
        cp_report_opts ro;
        cp_report_opts_default(&ro);
        ro.case_path = opt.case_path;
        ro.out_path = out;
        ro.figures_dir = figdir;
        ro.command_line = cmdline;
        ro.overrides = ovr;
        ro.n_overrides = n_ovr;
        ro.analyst = analyst;
        ro.credentials = credentials;
        ro.firm = firm;
        ro.case_number = case_number;
        ro.units = ounits;
        ro.mc = mc;
        ro.mc_note = mc_note[0] ? mc_note : NULL;
        ro.style = style_name ? &style : NULL;
        if (strcmp(out, "-") == 0) {
            /* standard output: the whole PDF is built in memory first, so
             * that a failure writes nothing */
            unsigned char *pdf = NULL;
            size_t len = 0;
            st = cp_report_build(tmpl, &ro, runs.ptrs, n_sel, &pdf, &len, &err);
            if (st == CP_OK && (fwrite(pdf, 1, len, stdout) != len || fflush(stdout) != 0))
                st = cp_error_set(&err, CP_ERR_IO, "cannot write the report to standard output");
            free(pdf);
        } else {
            st = cp_report_write(tmpl, &ro, runs.ptrs, n_sel, &err);
        }
    }
    cp_cli_mc_free(mc, mc ? n_sel : 0);
    free(specs);
    free(ovr);
    free(cmdline);
    rc = st == CP_OK ? CP_EXIT_OK : cp_cli_fail(&err);
    if (st != CP_OK && made_reports)
        (void)rmdir("reports"); /* only if still empty */
    cp_cli_runs_free(&runs);
    cp_report_template_free(tmpl);
    free(sel);
    cp_caseset_free(&cs);
    return rc;
}

/* Several case files (or directories of them): one report each, as
 * DIR/<case name>.pdf with -o DIR (default reports/), its figures in
 * FIGDIR/<case name>/ with --figures FIGDIR; each made by the one-case
 * command with that case and those outputs. */
int cp_cmd_report(int argc, char **argv)
{
    static const char *const valued[] = {"--template", "-o",          "--output", "--figures",
                                         "--analyst",  "--credentials", "--firm", "--case-number",
                                         "--units",    "--style",     "--set",    "--scenario",
                                         "--samples",  "--seed",      "--threads", NULL};
    const char *cases[CP_CLI_MAX_CASES];
    size_t n_cases = 0;
    int keep_going = 0, many_dir = 0;
    const char *out = NULL, *figdir = NULL;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0)
            return report_one(argc, argv);
        if (strcmp(a, "--keep-going") == 0) {
            keep_going = 1;
            continue;
        }
        int takes = 0;
        for (int k = 0; valued[k]; k++)
            if (strcmp(a, valued[k]) == 0)
                takes = 1;
        if (takes) {
            if (i + 1 < argc && (strcmp(a, "-o") == 0 || strcmp(a, "--output") == 0))
                out = argv[i + 1];
            if (i + 1 < argc && strcmp(a, "--figures") == 0)
                figdir = argv[i + 1];
            i++;
            continue;
        }
        if (a[0] != '-' && n_cases < CP_CLI_MAX_CASES) {
            struct stat sb;
            if (stat(a, &sb) == 0 && S_ISDIR(sb.st_mode))
                many_dir = 1;
            cases[n_cases++] = a;
        }
    }
    if (n_cases <= 1 && !many_dir && !keep_going)
        return report_one(argc, argv);
    char **paths = NULL;
    size_t np = 0;
    int rc = cp_cli_expand_cases(cases, n_cases, &paths, &np);
    if (rc != CP_EXIT_OK)
        return rc;
    const char *dir = out ? out : "reports";
    /* every report's paths, before anything is made: each must fit */
    for (size_t c = 0; c < np; c++) {
        char stem[256], pdf[CP_PATH_MAX], figs[CP_PATH_MAX];
        cp_cli_stem(paths[c], stem, sizeof stem);
        int wp = snprintf(pdf, sizeof pdf, "%s/%s.pdf", dir, stem);
        int wf = figdir ? snprintf(figs, sizeof figs, "%s/%s", figdir, stem) : 0;
        int long_pdf = wp < 0 || (size_t)wp >= sizeof pdf;
        if (long_pdf || wf < 0 || (figdir && (size_t)wf > REPORT_FIGDIR_MAX)) {
            cp_cli_paths_free(paths, np);
            return cp_cli_usage("report",
                                "%s: the report of %s needs a path longer than %d "
                                "characters (%s/%s%s): choose a shorter directory",
                                long_pdf ? "-o" : "--figures", paths[c],
                                long_pdf ? CP_PATH_MAX - 1 : REPORT_FIGDIR_MAX,
                                long_pdf ? dir : figdir, stem, long_pdf ? ".pdf" : "/");
        }
    }
    cp_error err;
    if (cp_make_dirs(dir, NULL, &err) != CP_OK) {
        cp_cli_paths_free(paths, np);
        return cp_cli_fail(&err);
    }
    char **av = malloc((size_t)(argc + 6) * sizeof *av);
    if (!av) {
        cp_cli_paths_free(paths, np);
        return cp_cli_fail_msg(CP_EXIT_FAILURE, "out of memory");
    }
    int worst = CP_EXIT_OK;
    for (size_t c = 0; c < np; c++) {
        char stem[256], pdf[CP_PATH_MAX], figs[CP_PATH_MAX];
        cp_cli_stem(paths[c], stem, sizeof stem);
        snprintf(pdf, sizeof pdf, "%s/%s.pdf", dir, stem);
        int n = 0;
        av[n++] = argv[0];
        av[n++] = paths[c];
        for (int i = 1; i < argc; i++) {
            const char *a = argv[i];
            if (strcmp(a, "--keep-going") == 0)
                continue;
            int drop = strcmp(a, "-o") == 0 || strcmp(a, "--output") == 0 ||
                       strcmp(a, "--figures") == 0;
            int takes = 0;
            for (int k = 0; valued[k]; k++)
                if (strcmp(a, valued[k]) == 0)
                    takes = 1;
            if (takes) {
                if (!drop && i + 1 < argc) {
                    av[n++] = argv[i];
                    av[n++] = argv[i + 1];
                }
                i++;
                continue;
            }
            if (a[0] != '-')
                continue; /* the cases, given one at a time */
            av[n++] = argv[i];
        }
        av[n++] = (char *)"-o";
        av[n++] = pdf;
        if (figdir) {
            snprintf(figs, sizeof figs, "%s/%s", figdir, stem);
            av[n++] = (char *)"--figures";
            av[n++] = figs;
        }
        av[n] = NULL;
        rc = report_one(n, av);
        if (rc == CP_EXIT_OK) {
            printf("crashpulse report: wrote %s\n", pdf);
            continue;
        }
        worst = rc > worst ? rc : worst;
        if (!keep_going)
            break;
    }
    free(av);
    cp_cli_paths_free(paths, np);
    return worst;
}
