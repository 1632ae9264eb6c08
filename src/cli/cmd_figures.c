/* cmd_figures.c — `crashpulse figures`: without a case, the simulation side
 * of the paper's figures from templates/brach2003.ini; with case files (or
 * directories of them), six figures of every scenario of each case. The
 * output directory is created when missing (parents too, as mkdir -p).
 * Each set — the paper's figures, or one case's — is written all or
 * nothing: on failure no figure file of it is left. Each case is simulated
 * once for all its figures, and cases are drawn on two threads. */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli/cli.h"
#include "crashpulse/cairo_out.h"
#include "crashpulse/figures.h"
#include "crashpulse/fileio.h"

#define DEFAULT_DIR "reports/figures"
#define THREADS 2

static const cp_figure_kind case_kinds[] = {CP_FIGURE_FORCE,      CP_FIGURE_ACCEL,
                                            CP_FIGURE_VELOCITY,   CP_FIGURE_CRUSH,
                                            CP_FIGURE_HYSTERESIS, CP_FIGURE_SUMMARY};
#define N_KINDS (sizeof case_kinds / sizeof case_kinds[0])

static void help(void)
{
    printf("usage: crashpulse figures [CASE|DIR]... [-o DIR] [--format png,pdf,svg,eps,ps]\n"
           "                          [--size WxH[in|mm|cm]] [--style NAME|FILE] [--font-size PT]\n"
           "                          [--dpi N] [--transparent] [--svg-text] [--legend POS]\n"
           "                          [--scenario LIST]... [--set K=V]... [--keep-going]\n"
           "                          [--strict] [--manifest FILE]\n\n"
           "Without CASE: the simulation side of the paper's figures (Figs 6-10, 13, 14 and\n"
           "the trend of Figs 2, 3) from templates/brach2003.ini.\n"
           "With case files (a DIR: every *.ini in it): force, accel, velocity, crush,\n"
           "hysteresis and summary of every scenario (--scenario: of those chosen), named\n"
           "SCENARIO-KIND.EXT; with several case files each case in DIR/<case name>/.\n\n"
           "  -o DIR          output directory, created with any missing parents\n"
           "                  (default %s)\n"
           "  --format LIST   formats, separated by commas (default png,pdf)\n"
           "  --size WxH      one page size for every figure (default: each its own);\n"
           "                  the summary (three panels) 1.5 times as tall\n"
           "  --style S       default, paper, print, slides or a style file\n"
           "  --dpi N         PNG resolution, 10 to 1200 (default 200)\n"
           "  --keep-going    draw every case even when some fail; exit 1 (2 for a case\n"
           "                  file that cannot be read) at the end\n"
           "  --strict        exit 1 when a scenario has a warning, a second impact, a\n"
           "                  creep stop or no linear curve B\n"
           "  --manifest FILE a JSON list of every file written with its SHA-256\n\n"
           "Each set of figures (the paper's, or one case's) is written all or nothing.\n"
           "Exit status: 0 written, 1 failure inside, 2 bad input (including an\n"
           "output path that exists and is not a directory, or cannot be written).\n",
           DEFAULT_DIR);
}

static int parse_formats(const char *v, unsigned *out)
{
    *out = 0;
    char buf[128];
    if (strlen(v) >= sizeof buf)
        return -1;
    snprintf(buf, sizeof buf, "%s", v);
    for (char *p = strtok(buf, ","); p; p = strtok(NULL, ",")) {
        int k;
        for (k = 0; k <= CP_CAIRO_PS; k++)
            if (strcmp(p, cp_cairo_format_ext((cp_cairo_format)k)) == 0)
                break;
        if (k > CP_CAIRO_PS)
            return -1;
        *out |= 1u << k;
    }
    return *out ? 0 : -1;
}

static void record(void *user, const char *path) { cp_cli_manifest_add(user, path); }

/* --- figures of case files ------------------------------------------------------- */

typedef struct case_job {
    cp_cli_batch *b;
    const cp_figures_out *out;
    const char *dir;
    int per_case_dir;
    pthread_mutex_t lock;
    size_t next;
    int stop, keep_going;
    /* results per case */
    cp_status *status;
    char (*error)[CP_ERROR_MSG_MAX];
    cp_cli_manifest *written; /* one per case */
    size_t *count;
} case_job;

static cp_status draw_case(case_job *j, size_t c, cp_error *err)
{
    cp_cli_bcase *bc = &j->b->cases[c];
    char dir[CP_PATH_MAX], stem[256];
    if (j->per_case_dir) {
        snprintf(dir, sizeof dir, "%s/%s", j->dir, cp_cli_stem(bc->path, stem, sizeof stem));
        if (cp_make_dirs(dir, NULL, err) != CP_OK)
            return err->status;
    } else {
        snprintf(dir, sizeof dir, "%s", j->dir);
    }
    const cp_figures_out *o = j->out;
    cp_cairo_opts co;
    cp_cairo_opts_default(&co);
    co.dpi = o->dpi;
    co.transparent = o->transparent;
    co.svg_text = o->svg_text;
    unsigned formats = o->formats ? o->formats : (1u << CP_CAIRO_PNG) | (1u << CP_CAIRO_PDF);
    cp_atomic_set set;
    cp_atomic_set_init(&set);
    cp_status st = CP_OK;
    for (size_t k = 0; st == CP_OK && k < bc->n_items; k++) {
        const cp_cli_item *it = &j->b->items[bc->first + k];
        if (it->status != CP_OK) {
            st = cp_error_set(err, it->status, "%s", it->error);
            break;
        }
        const cp_analysis *one[1] = {&it->an};
        for (size_t f = 0; st == CP_OK && f < N_KINDS; f++) {
            cp_figure_opts fo;
            cp_figure_opts_default(&fo);
            fo.style = o->style;
            fo.overlay_linear = case_kinds[f] == CP_FIGURE_FORCE;
            cp_figure *fig;
            if ((st = cp_figure_build(case_kinds[f], one, 1, &fo, &fig, err)) != CP_OK)
                break;
            double w, h;
            cp_figure_default_size(case_kinds[f], &w, &h);
            if (o->w_pt > 0.0 && o->h_pt > 0.0) {
                /* the summary's three panels keep it half as tall again */
                h = o->h_pt * h / (4.8 * 72.0);
                w = o->w_pt;
            }
            for (int x = 0; st == CP_OK && x <= CP_CAIRO_PS; x++) {
                if (!(formats & (1u << x)))
                    continue;
                char path[CP_PATH_MAX];
                snprintf(path, sizeof path, "%s/%s-%s.%s", dir, it->input->name,
                         cp_figure_kind_name(case_kinds[f]),
                         cp_cairo_format_ext((cp_cairo_format)x));
                st = cp_cairo_write_staged_opts(fig, path, w, h, &co, &set, err);
                if (st == CP_OK) {
                    cp_cli_manifest_add(&j->written[c], path);
                    j->count[c]++;
                }
            }
            cp_figure_free(fig);
        }
    }
    if (st == CP_OK)
        st = cp_atomic_set_commit(&set, err);
    else
        cp_atomic_set_abort(&set);
    if (st != CP_OK) {
        cp_cli_manifest_free(&j->written[c]);
        j->count[c] = 0;
        cp_error_prefix(err, "%s: ", bc->path);
    }
    return st;
}

static void *case_worker(void *arg)
{
    case_job *j = arg;
    for (;;) {
        pthread_mutex_lock(&j->lock);
        size_t c = j->next++;
        int stop = j->stop && !j->keep_going;
        pthread_mutex_unlock(&j->lock);
        if (stop || c >= j->b->n_cases)
            break;
        if (j->b->cases[c].status != CP_OK) {
            j->status[c] = j->b->cases[c].status;
            snprintf(j->error[c], CP_ERROR_MSG_MAX, "%s", j->b->cases[c].error);
        } else {
            cp_error err;
            cp_error_clear(&err);
            j->status[c] = draw_case(j, c, &err);
            if (j->status[c] != CP_OK)
                snprintf(j->error[c], CP_ERROR_MSG_MAX, "%s", err.msg);
        }
        if (j->status[c] != CP_OK) {
            pthread_mutex_lock(&j->lock);
            j->stop = 1;
            pthread_mutex_unlock(&j->lock);
        }
    }
    return NULL;
}

static int figures_of_cases(const cp_cli_case *opt, const char *dir, const cp_figures_out *out,
                            int keep_going, int strict, cp_cli_manifest *m)
{
    cp_cli_batch b;
    int rc = cp_cli_batch_run(&b, opt, NULL, "all", CP_SIM_HISTORY, keep_going);
    if (rc != CP_EXIT_OK)
        return rc;
    case_job j;
    memset(&j, 0, sizeof j);
    j.b = &b;
    j.out = out;
    j.dir = dir;
    j.per_case_dir = b.n_cases > 1;
    j.keep_going = keep_going;
    j.status = calloc(b.n_cases, sizeof *j.status);
    j.error = calloc(b.n_cases, sizeof *j.error);
    j.written = calloc(b.n_cases, sizeof *j.written);
    j.count = calloc(b.n_cases, sizeof *j.count);
    if (!j.status || !j.error || !j.written || !j.count) {
        free(j.status);
        free(j.error);
        free(j.written);
        free(j.count);
        cp_cli_batch_free(&b);
        return cp_cli_fail_msg(CP_EXIT_FAILURE, "out of memory");
    }
    /* the names of the per-case directories must differ */
    for (size_t i = 0; j.per_case_dir && i < b.n_cases; i++)
        for (size_t k = 0; k < i; k++) {
            char s1[256], s2[256];
            if (strcmp(cp_cli_stem(b.cases[i].path, s1, sizeof s1),
                       cp_cli_stem(b.cases[k].path, s2, sizeof s2)) == 0) {
                rc = cp_cli_fail_msg(CP_EXIT_USAGE,
                                     "figures: %s and %s would both be drawn into %s/%s; "
                                     "rename one",
                                     b.cases[k].path, b.cases[i].path, dir, s1);
                goto done;
            }
        }
    pthread_mutex_init(&j.lock, NULL);
    pthread_t th[THREADS];
    int started = 0;
    for (int t = 1; t < THREADS && (size_t)t < b.n_cases; t++)
        if (pthread_create(&th[started], NULL, case_worker, &j) == 0)
            started++;
    case_worker(&j);
    for (int t = 0; t < started; t++)
        pthread_join(th[t], NULL);
    pthread_mutex_destroy(&j.lock);

    size_t files = 0, failed = 0, issues = 0;
    int worst = 0;
    for (size_t c = 0; c < b.n_cases; c++) {
        if (j.status[c] != CP_OK) {
            failed++;
            int code = cp_status_exit_code(j.status[c]);
            worst = code > worst ? code : worst;
            cp_cli_fail_msg(code, "figures: %s", j.error[c]);
            if (!keep_going)
                break;
            continue;
        }
        files += j.count[c];
        for (size_t k = 0; k < j.written[c].n; k++)
            cp_cli_manifest_add(m, j.written[c].paths[k]);
        if (strict)
            for (size_t k = 0; k < b.cases[c].n_items; k++)
                issues += cp_cli_strict_issues(&b.items[b.cases[c].first + k].an, b.cases[c].path);
    }
    printf("crashpulse figures: wrote %zu files to %s\n", files, dir);
    rc = failed ? (worst ? worst : CP_EXIT_FAILURE) : issues ? CP_EXIT_FAILURE : CP_EXIT_OK;
done:
    for (size_t c = 0; c < b.n_cases; c++)
        cp_cli_manifest_free(&j.written[c]);
    free(j.status);
    free(j.error);
    free(j.written);
    free(j.count);
    cp_cli_batch_free(&b);
    return rc;
}

int cp_cmd_figures(int argc, char **argv)
{
    cp_cli_case opt = {0};
    opt.many = 1;
    cp_cli_fig fo;
    cp_cli_fig_init(&fo);
    const char *dir = NULL, *formats_text = NULL, *manifest = NULL;
    int keep_going = 0, strict = 0;
    for (int i = 1; i < argc;) {
        const char *a = argv[i];
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            help();
            return CP_EXIT_OK;
        }
        if (strcmp(a, "--keep-going") == 0 || strcmp(a, "--strict") == 0) {
            if (a[2] == 'k')
                keep_going = 1;
            else
                strict = 1;
            i++;
            continue;
        }
        const char **slot = NULL;
        size_t skip = 0;
        if (strcmp(a, "-o") == 0 || strcmp(a, "--output") == 0)
            slot = &dir;
        else if (strncmp(a, "--output=", 9) == 0)
            slot = &dir, skip = 9;
        else if (strcmp(a, "--format") == 0)
            slot = &formats_text;
        else if (strncmp(a, "--format=", 9) == 0)
            slot = &formats_text, skip = 9;
        else if (strcmp(a, "--manifest") == 0)
            slot = &manifest;
        else if (strncmp(a, "--manifest=", 11) == 0)
            slot = &manifest, skip = 11;
        if (slot && skip) {
            *slot = a + skip;
            i++;
            continue;
        }
        if (slot) {
            if (i + 1 >= argc)
                return cp_cli_usage("figures", "%s needs a value", a);
            *slot = argv[i + 1];
            i += 2;
            continue;
        }
        int r = cp_cli_fig_arg(&fo, "figures", argc, argv, &i);
        if (r < 0)
            return CP_EXIT_USAGE;
        if (r > 0)
            continue;
        r = cp_cli_case_arg(&opt, argc, argv, &i);
        if (r < 0)
            return CP_EXIT_USAGE;
        if (r == 0)
            return cp_cli_usage("figures", "unknown argument '%s'", a);
    }
    cp_figures_out out;
    memset(&out, 0, sizeof out);
    if (formats_text && parse_formats(formats_text, &out.formats) != 0)
        return cp_cli_usage("figures", "--format: expected png, pdf, svg, eps or ps separated by "
                                       "commas, found '%s'",
                            formats_text);
    cp_style style;
    cp_cairo_opts co;
    int rc = cp_cli_fig_resolve(&fo, "figures", &style, &co);
    if (rc != CP_EXIT_OK)
        return rc;
    if ((rc = cp_cli_fig_size(&fo, "figures", &out.w_pt, &out.h_pt)) != CP_EXIT_OK)
        return rc;
    if (fo.title || fo.xlabel || fo.ylabel || fo.have_xlim || fo.have_ylim)
        return cp_cli_usage("figures", "--title, --xlabel, --ylabel, --xlim and --ylim are for "
                                       "one figure: use 'crashpulse plot'");
    out.style = &style;
    out.dpi = co.dpi;
    out.transparent = co.transparent;
    out.svg_text = co.svg_text;
    if (dir && strcmp(dir, "-") == 0)
        return cp_cli_usage("figures", "-o - (standard output): figures writes many files, "
                                       "give a directory (crashpulse plot -o - writes one "
                                       "figure to standard output)");
    if (!dir)
        dir = DEFAULT_DIR;
    cp_error err;
    size_t made = 0;
    if (cp_make_dirs(dir, &made, &err) != CP_OK)
        return cp_cli_fail_msg(CP_EXIT_USAGE, "figures: %s", err.msg);
    if (access(dir, W_OK) != 0) {
        cp_remove_made_dirs(dir, made);
        return cp_cli_fail_msg(CP_EXIT_USAGE, "figures: %s: output directory is not writable",
                               dir);
    }
    cp_cli_manifest m;
    cp_cli_manifest_init(&m);
    if (opt.n_cases > 0) {
        rc = figures_of_cases(&opt, dir, &out, keep_going, strict, &m);
        if (rc != CP_EXIT_OK && m.n == 0)
            cp_remove_made_dirs(dir, made);
    } else {
        char path[CP_PATH_MAX];
        cp_data_path(path, sizeof path, "templates", "brach2003.ini");
        cp_caseset cs;
        /* every case of the file is run with histories: the budgets on its
         * plan, before any is built */
        cp_cli_budget budget;
        cp_cli_budget_init(&budget, CP_SIM_HISTORY);
        cp_cli_case every = {0};
        every.scenarios[0] = "all";
        every.n_scenarios = 1;
        cp_cli_budget_lists(&budget, &every, NULL);
        if (cp_caseset_load_check(&cs, path, opt.sets, opt.n_sets, NULL, cp_cli_budget_check,
                                  &budget, &err) != CP_OK) {
            cp_remove_made_dirs(dir, made);
            cp_cli_manifest_free(&m);
            return cp_cli_fail(&err);
        }
        size_t n = 0;
        out.written = record;
        out.user = &m;
        cp_status s = cp_figures_paper_out(&cs, dir, &out, &n, &err);
        cp_caseset_free(&cs);
        if (s != CP_OK) {
            cp_remove_made_dirs(dir, made); /* empty again: the set left no file */
            cp_cli_manifest_free(&m);
            return cp_cli_fail(&err);
        }
        printf("crashpulse figures: wrote %zu files to %s\n", n, dir);
        rc = CP_EXIT_OK;
    }
    if (manifest) {
        int w = cp_cli_manifest_write(&m, manifest);
        if (w != CP_EXIT_OK && rc == CP_EXIT_OK)
            rc = w;
    }
    cp_cli_manifest_free(&m);
    return rc;
}
