/* cmd_montecarlo.c — `crashpulse montecarlo` (samples of a case's uncertain
 * inputs: percentiles, sensitivity, figures; or one shard of them),
 * `crashpulse merge` (shard files into the result of a single run), and
 * the Monte Carlo figures of `crashpulse plot` and the runs for `report`.
 *
 * Every option is checked, and the output file begun, before a sample
 * runs: bad input costs nothing and writes nothing. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "cli/cli.h"
#include "crashpulse/cairo_out.h"
#include "crashpulse/fileio.h"
#include "crashpulse/mcfigures.h"
#include "crashpulse/mcoutput.h"
#include "crashpulse/montecarlo.h"
#include "crashpulse/uncparse.h"

#define MC_DEFAULT_FIGDIR "reports/montecarlo"
#define MC_MAX_THREADS 256

static void help(void)
{
    printf(
        "usage: crashpulse montecarlo [CASE] [--scenario NAME|all] [--set SECTION.KEY=VALUE]...\n"
        "                             [--samples N] [--seed S] [--threads N] [--sobol]\n"
        "                             [--format table|json|csv] [-o FILE]\n"
        "                             [--figures DIR | --no-figures] [--dpi N] [--quiet]\n"
        "                             [--shard I/N | --shards N]\n\n"
        "Run the case once per sample of its [uncertainty] section (README 'Uncertainty'):\n"
        "each sample is a nonlinear run with inputs drawn from their distributions (in\n"
        "target mode k and c'd are first fitted to the sample's drawn Δt and e), followed\n"
        "after its contact only as far as needed to tell whether the bumpers meet again.\n"
        "Prints mean, sd and percentiles 1 to 99 of Δv1, Δv1 peak, Δv2, the\n"
        "accelerations, Δt, e, peak force and crush, the failures by reason, how many\n"
        "samples had a second impact or ended their contact with a car held at rest,\n"
        "Spearman rank correlations and a tornado table, and writes the histogram and\n"
        "CDF of Δv1 peak and of the struck car's peak acceleration and the tornado chart\n"
        "as PNG. The result and the figures are checked before the run and written\n"
        "together, all or nothing.\n\n"
        "  --scenario NAME   scenario, or 'all' (those with distributions); default: base\n"
        "  --samples N       samples (default: uncertainty.samples, else %ld)\n"
        "  --seed S          seed of the random streams (default: uncertainty.seed, else %llu)\n"
        "  --threads N       threads (default: the machine's cores); results do not depend on it\n"
        "  --sobol           also Sobol indices, first and total order, each with its 95 %% interval\n"
        "                    (inputs + 2 runs a sample)\n"
        "  --format FMT      table (default), json (SI) or csv (one row per sample, SI)\n"
        "  -o FILE           write the result (or the shard) to FILE instead of standard output\n"
        "  --figures DIR     directory of the figures (default %s; created)\n"
        "  --no-figures      no figures\n"
        "  --dpi N           resolution of the figures, 10 to 1200 (default 150)\n"
        "  --quiet           no progress bar (there is none unless stderr is a terminal)\n"
        "  --shard I/N       run only shard I of N (0 <= I < N) and write a shard file (-o)\n"
        "                    for 'crashpulse merge'. Without it the shard comes from\n"
        "                    SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT (less\n"
        "                    SLURM_ARRAY_TASK_MIN), JOB_COMPLETION_INDEX with --shards N,\n"
        "                    or AWS_BATCH_JOB_ARRAY_INDEX with AWS_BATCH_JOB_ARRAY_SIZE\n"
        "                    (or --shards N), when set\n\n"
        "Exit status: 0 done (samples that fail are counted, not an error), 1 failure\n"
        "inside, 2 bad input (nothing written).\n",
        CP_UNC_DEFAULT_SAMPLES, (unsigned long long)CP_UNC_DEFAULT_SEED, MC_DEFAULT_FIGDIR);
}

static void merge_help(void)
{
    printf("usage: crashpulse merge SHARD... [--format table|json|csv] [-o FILE]\n"
           "                        [--figures DIR | --no-figures] [--dpi N]\n\n"
           "Join the shard files of one Monte Carlo run ('crashpulse montecarlo --shard\n"
           "I/N -o SHARD') into the result a single run gives: 'merge ... --format json'\n"
           "prints the same bytes as 'montecarlo ... --format json'. Shards of different\n"
           "cases, seeds, sample counts or shard counts, duplicates and missing shards are\n"
           "refused (exit 2). Figures as for montecarlo (default %s).\n",
           MC_DEFAULT_FIGDIR);
}

/* ---- small parsers ------------------------------------------------------------------ */

/* A whole number in [lo, hi]; 0 on success. */
static int parse_whole(const char *s, unsigned long long lo, unsigned long long hi,
                       unsigned long long *v)
{
    if (!s || !*s)
        return -1;
    for (const char *p = s; *p; p++)
        if (*p < '0' || *p > '9')
            return -1;
    errno = 0;
    char *end;
    unsigned long long x = strtoull(s, &end, 10);
    if (errno || *end || x < lo || x > hi)
        return -1;
    *v = x;
    return 0;
}

static int default_threads(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n >= 1 ? (n > MC_MAX_THREADS ? MC_MAX_THREADS : (int)n) : 1;
}

/* ---- progress ----------------------------------------------------------------------- */

typedef struct progress {
    const char *name;
    struct timespec t0;
    int finished; /* the full bar and its newline are out */
} progress;

static double since(const struct timespec *t0)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)(t.tv_sec - t0->tv_sec) + 1e-9 * (double)(t.tv_nsec - t0->tv_nsec);
}

static void progress_cb(void *ud, size_t done, size_t total)
{
    progress *p = ud;
    if (p->finished)
        return;
    double el = since(&p->t0);
    double rate = el > 0 ? (double)done / el : 0.0;
    double frac = total ? (double)done / (double)total : 1.0;
    char bar[31];
    int fill = (int)(frac * 30.0 + 1e-9);
    for (int k = 0; k < 30; k++)
        bar[k] = k < fill ? '#' : '.';
    bar[30] = '\0';
    char eta[32] = "";
    if (rate > 0 && done < total)
        snprintf(eta, sizeof eta, ", ETA %.0f s", (double)(total - done) / rate);
    fprintf(stderr, "\r%s [%s] %3.0f%% %zu/%zu, %.0f samples/s%s   ", p->name, bar, 100.0 * frac,
            done, total, rate, eta);
    if (done >= total) {
        fputs("\n", stderr);
        p->finished = 1;
    }
    fflush(stderr);
}

/* ---- running ------------------------------------------------------------------------ */

void cp_cli_mc_opts_default(cp_cli_mc_opts *o)
{
    memset(o, 0, sizeof *o);
    o->threads = default_threads();
    o->shard_count = 1;
}

int cp_cli_mc_opts_set(const char *cmd, const char *samples, const char *seed,
                       const char *threads, cp_cli_mc_opts *mo)
{
    unsigned long long v;
    if (samples) {
        if (parse_whole(samples, 1, (unsigned long long)CP_UNC_MAX_SAMPLES, &v) != 0)
            return cp_cli_usage(cmd, "--samples: expected a whole number from 1 to %ld, "
                                "found '%s'", CP_UNC_MAX_SAMPLES, samples);
        mo->samples = (long)v;
        mo->samples_set = 1;
    }
    if (seed) {
        if (parse_whole(seed, 0, 9007199254740991ULL, &v) != 0)
            return cp_cli_usage(cmd, "--seed: expected a whole number from 0 to "
                                "2^53 - 1, found '%s'", seed);
        mo->seed = v;
        mo->seed_set = 1;
    }
    if (threads) {
        if (parse_whole(threads, 1, MC_MAX_THREADS, &v) != 0)
            return cp_cli_usage(cmd, "--threads: expected a whole number from 1 to %d, "
                                "found '%s'", MC_MAX_THREADS, threads);
        mo->threads = (int)v;
    }
    return CP_EXIT_OK;
}

void cp_cli_mc_free(cp_mc_result *r, size_t n)
{
    for (size_t k = 0; r && k < n; k++)
        cp_mc_result_free(&r[k]);
    free(r);
}

cp_status cp_cli_mc_specs(const cp_caseset *cs, const size_t *sel, size_t n_sel,
                          const cp_cli_mc_opts *o, cp_unc_spec *specs, cp_error *err)
{
    for (size_t k = 0; k < n_sel; k++) {
        const cp_case *c = &cs->cases[sel[k]];
        cp_status st = cp_unc_parse_case(c, cs->source, &specs[k], err);
        if (st != CP_OK)
            return st;
        if (o->samples_set)
            specs[k].samples = o->samples;
        if (o->seed_set)
            specs[k].seed = o->seed;
    }
    return CP_OK;
}

cp_status cp_cli_mc_run(const cp_caseset *cs, const size_t *sel, size_t n_sel,
                        const cp_unc_spec *specs, const cp_cli_mc_opts *o, cp_mc_result **out,
                        cp_error *err)
{
    *out = calloc(n_sel ? n_sel : 1, sizeof **out);
    if (!*out)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory");
    int show = !o->quiet && isatty(STDERR_FILENO);
    for (size_t k = 0; k < n_sel; k++) {
        const cp_case *c = &cs->cases[sel[k]];
        if (specs[k].n == 0)
            continue; /* no distributions: no Monte Carlo (the report leaves it out) */
        size_t first = 0, count = (size_t)specs[k].samples;
        if (o->shard_count > 1 || o->sharded)
            cp_mc_shard_range((size_t)specs[k].samples, o->shard_index, o->shard_count, &first,
                              &count);
        cp_mc_opts mo;
        cp_mc_opts_default(&mo);
        mo.threads = o->threads;
        progress pg = {c->name, {0, 0}, 0};
        clock_gettime(CLOCK_MONOTONIC, &pg.t0);
        if (show) {
            mo.progress = progress_cb;
            mo.progress_ud = &pg;
        }
        cp_status st = cp_mc_result_run(c, &specs[k], o->sobol, first, count, &mo, &(*out)[k], err);
        if (st == CP_OK && !o->sharded)
            st = cp_mc_result_summarize(&(*out)[k], err);
        if (st != CP_OK)
            return cp_error_prefix(err, "scenario %s: ", c->name);
    }
    return CP_OK;
}

/* The figures' directory, before any sample runs: made (with its missing
 * parents: *made of them, for cp_remove_made_dirs) and checked to be a
 * writable directory, so that a bad --figures costs no run and leaves
 * nothing. */
static cp_status prepare_figdir(const char *dir, size_t *made, cp_error *err)
{
    cp_status st = cp_make_dirs(dir, made, err);
    if (st != CP_OK)
        return st;
    if (access(dir, W_OK | X_OK) != 0) {
        int e = errno;
        cp_remove_made_dirs(dir, *made);
        *made = 0;
        return cp_error_set(err, CP_ERR_IO, "--figures %s: cannot write into the directory: %s",
                            dir, strerror(e));
    }
    return CP_OK;
}

/* The PNG figures of results r[0..n-1] into dir (prepared), staged in set:
 * they appear only when the set is committed, together with the result. */
static cp_status stage_figures(const cp_mc_result *r, size_t n, const char *dir, double dpi,
                               cp_atomic_set *set, size_t *written, cp_error *err)
{
    static const struct {
        cp_mc_figure_kind kind;
        int out;
    } figs[] = {
        {CP_MC_FIG_HISTOGRAM, CP_MC_DV1_PEAK},    {CP_MC_FIG_CDF, CP_MC_DV1_PEAK},
        {CP_MC_FIG_HISTOGRAM, CP_MC_PEAK_ACCEL1}, {CP_MC_FIG_CDF, CP_MC_PEAK_ACCEL1},
        {CP_MC_FIG_TORNADO, CP_MC_DV1_PEAK},
    };
    *written = 0;
    cp_status st = CP_OK;
    for (size_t k = 0; k < n && st == CP_OK; k++) {
        if (r[k].spec.n == 0)
            continue;
        for (size_t i = 0; i < sizeof figs / sizeof figs[0] && st == CP_OK; i++) {
            if (figs[i].kind != CP_MC_FIG_TORNADO && r[k].summary->n_ok == 0)
                continue;
            cp_figure *fig = NULL;
            st = cp_mc_figure_build(figs[i].kind, &r[k], figs[i].out, NULL, &fig, err);
            if (st == CP_ERR_INPUT && figs[i].kind == CP_MC_FIG_TORNADO) {
                st = CP_OK; /* no tornado without a base run: the table says why */
                continue;
            }
            char path[CP_PATH_MAX];
            snprintf(path, sizeof path, "%s/%s-%s-%s.png", dir, r[k].name,
                     cp_mc_figure_kind_name(figs[i].kind), cp_mc_out_name(figs[i].out));
            if (st == CP_OK)
                st = cp_cairo_write_staged(fig, path, 6.4 * 72, 4.8 * 72, dpi, set, err);
            cp_figure_free(fig);
            *written += st == CP_OK;
        }
    }
    return st;
}

/* The end of montecarlo and merge: the result (already in the set's file,
 * or on standard output) and the figures committed together, all or
 * nothing; on failure the set is aborted and the directories made for the
 * figures removed. */
static cp_status finish_all(cp_atomic_set *set, int to_stdout, const char *figdir,
                            size_t made, size_t nfig, int quiet, cp_status st, cp_error *err)
{
    if (st == CP_OK && to_stdout && (fflush(stdout) != 0 || ferror(stdout)))
        st = cp_error_set(err, CP_ERR_IO, "cannot write to standard output");
    if (st == CP_OK)
        st = cp_atomic_set_commit(set, err);
    else
        cp_atomic_set_abort(set);
    if (st != CP_OK) {
        if (figdir)
            cp_remove_made_dirs(figdir, made);
        return st;
    }
    if (figdir && !quiet)
        fprintf(stderr, "crashpulse: wrote %zu figure%s to %s/\n", nfig, nfig == 1 ? "" : "s",
                figdir);
    return CP_OK;
}

/* Shard index and count from the options and the batch engines' variables.
 * Returns an exit code (messages printed). */
static int find_shard(const char *shard, const char *shards, cp_cli_mc_opts *o)
{
    unsigned long long a, b;
    if (shard) {
        const char *slash = strchr(shard, '/');
        char first[32];
        if (!slash || (size_t)(slash - shard) >= sizeof first)
            return cp_cli_usage("montecarlo", "--shard: expected I/N (e.g. 0/4), found '%s'",
                                shard);
        memcpy(first, shard, (size_t)(slash - shard));
        first[slash - shard] = '\0';
        if (parse_whole(first, 0, CP_MC_MAX_SHARDS, &a) != 0 ||
            parse_whole(slash + 1, 1, CP_MC_MAX_SHARDS, &b) != 0)
            return cp_cli_usage("montecarlo", "--shard: expected I/N with whole numbers, found '%s'",
                                shard);
        if (a >= b)
            return cp_cli_usage("montecarlo", "--shard %s: the index counts from 0 and must be "
                                "below N (0/%llu to %llu/%llu)", shard, b, b - 1, b);
        o->sharded = 1;
        o->shard_index = (unsigned)a;
        o->shard_count = (unsigned)b;
        return CP_EXIT_OK;
    }
    unsigned long long nshards = 0;
    if (shards && parse_whole(shards, 1, CP_MC_MAX_SHARDS, &nshards) != 0)
        return cp_cli_usage("montecarlo", "--shards: expected a whole number from 1, found '%s'",
                            shards);
    const char *sid = getenv("SLURM_ARRAY_TASK_ID"), *scnt = getenv("SLURM_ARRAY_TASK_COUNT");
    const char *kidx = getenv("JOB_COMPLETION_INDEX");
    const char *aidx = getenv("AWS_BATCH_JOB_ARRAY_INDEX"), *asz = getenv("AWS_BATCH_JOB_ARRAY_SIZE");
    const char *idx_name = NULL, *idx = NULL, *cnt_name = NULL, *cnt = NULL;
    unsigned long long offset = 0;
    if (sid && *sid) {
        idx_name = "SLURM_ARRAY_TASK_ID";
        idx = sid;
        cnt_name = "SLURM_ARRAY_TASK_COUNT";
        cnt = scnt;
        const char *smin = getenv("SLURM_ARRAY_TASK_MIN");
        if (smin && *smin && parse_whole(smin, 0, 100000000, &offset) != 0) {
            fprintf(stderr, "crashpulse montecarlo: SLURM_ARRAY_TASK_MIN='%s' is not a whole "
                            "number\n", smin);
            return CP_EXIT_USAGE;
        }
    } else if (kidx && *kidx) {
        idx_name = "JOB_COMPLETION_INDEX";
        idx = kidx;
    } else if (aidx && *aidx) {
        idx_name = "AWS_BATCH_JOB_ARRAY_INDEX";
        idx = aidx;
        cnt_name = "AWS_BATCH_JOB_ARRAY_SIZE";
        cnt = asz;
    }
    if (!idx) {
        if (shards)
            return cp_cli_usage("montecarlo", "--shards %s: no shard index (give --shard I/N, "
                                "or run as a Slurm, Kubernetes or AWS Batch array job)", shards);
        return CP_EXIT_OK;
    }
    if (parse_whole(idx, 0, 100000000, &a) != 0 || a < offset) {
        fprintf(stderr, "crashpulse montecarlo: %s='%s' is not a shard index\n", idx_name, idx);
        return CP_EXIT_USAGE;
    }
    a -= offset;
    if (cnt && *cnt) {
        if (parse_whole(cnt, 1, CP_MC_MAX_SHARDS, &b) != 0) {
            fprintf(stderr, "crashpulse montecarlo: %s='%s' is not a shard count\n", cnt_name, cnt);
            return CP_EXIT_USAGE;
        }
        if (nshards && nshards != b) {
            fprintf(stderr, "crashpulse montecarlo: --shards %llu differs from %s=%llu\n",
                    nshards, cnt_name, b);
            return CP_EXIT_USAGE;
        }
    } else if (nshards) {
        b = nshards;
    } else {
        fprintf(stderr, "crashpulse montecarlo: %s is set but not the number of shards: give "
                        "--shards N%s\n", idx_name,
                cnt_name ? "" : " (the Indexed Job's completions)");
        return CP_EXIT_USAGE;
    }
    if (a >= b) {
        fprintf(stderr, "crashpulse montecarlo: shard index %llu (from %s) is not below the "
                        "count %llu\n", a, idx_name, b);
        return CP_EXIT_USAGE;
    }
    o->sharded = 1;
    o->shard_index = (unsigned)a;
    o->shard_count = (unsigned)b;
    return CP_EXIT_OK;
}

static int parse_format(const char *cmd, const char *format, int *fmt)
{
    if (strcmp(format, "table") == 0)
        *fmt = 0;
    else if (strcmp(format, "json") == 0)
        *fmt = 1;
    else if (strcmp(format, "csv") == 0)
        *fmt = 2;
    else
        return cp_cli_usage(cmd, "--format: expected table, json or csv, found '%s'", format);
    return CP_EXIT_OK;
}

static cp_status write_results(FILE *f, int fmt, const cp_mc_result *r, size_t n,
                               cp_error *err)
{
    const cp_mc_result **ptrs = calloc(n ? n : 1, sizeof *ptrs);
    if (!ptrs)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory");
    size_t m = 0;
    for (size_t k = 0; k < n; k++)
        if (r[k].spec.n > 0)
            ptrs[m++] = &r[k];
    cp_status st = fmt == 0   ? cp_mc_output_table(f, ptrs, m, err)
                   : fmt == 1 ? cp_mc_output_json(f, ptrs, m, err)
                              : cp_mc_output_csv(f, ptrs, m, err);
    free(ptrs);
    return st;
}

static int parse_dpi(const char *cmd, const char *text, double *dpi)
{
    if (!text)
        return CP_EXIT_OK;
    if (cp_cli_parse_double(cmd, "--dpi", text, dpi) != 0)
        return CP_EXIT_USAGE;
    if (!(*dpi >= CP_CAIRO_MIN_DPI && *dpi <= CP_CAIRO_MAX_DPI))
        return cp_cli_usage(cmd, "--dpi: expected %g to %g, found %s", CP_CAIRO_MIN_DPI,
                            CP_CAIRO_MAX_DPI, text);
    return CP_EXIT_OK;
}

int cp_cmd_montecarlo(int argc, char **argv)
{
    cp_cli_case opt = {0};
    cp_cli_mc_opts mo;
    cp_cli_mc_opts_default(&mo);
    const char *format = NULL, *out = NULL, *figdir = MC_DEFAULT_FIGDIR, *dpi_text = NULL;
    const char *samples = NULL, *seed = NULL, *threads = NULL, *shard = NULL, *shards = NULL;
    int figures = 1;
    for (int i = 1; i < argc;) {
        const char *v;
        int missing;
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            help();
            return CP_EXIT_OK;
        }
        if (strcmp(argv[i], "--quiet") == 0 || strcmp(argv[i], "-q") == 0) {
            mo.quiet = 1;
            i++;
        } else if (strcmp(argv[i], "--sobol") == 0) {
            mo.sobol = 1;
            i++;
        } else if (strcmp(argv[i], "--no-figures") == 0) {
            figures = 0;
            i++;
        } else if ((v = cp_cli_take("--format", argc, argv, &i, &missing)))
            format = v;
        else if (!missing && ((v = cp_cli_take("-o", argc, argv, &i, &missing)) ||
                              (!missing && (v = cp_cli_take("--output", argc, argv, &i, &missing)))))
            out = v;
        else if (!missing && (v = cp_cli_take("--figures", argc, argv, &i, &missing)))
            figdir = v;
        else if (!missing && (v = cp_cli_take("--dpi", argc, argv, &i, &missing)))
            dpi_text = v;
        else if (!missing && (v = cp_cli_take("--samples", argc, argv, &i, &missing)))
            samples = v;
        else if (!missing && (v = cp_cli_take("--seed", argc, argv, &i, &missing)))
            seed = v;
        else if (!missing && (v = cp_cli_take("--threads", argc, argv, &i, &missing)))
            threads = v;
        else if (!missing && (v = cp_cli_take("--shards", argc, argv, &i, &missing)))
            shards = v;
        else if (!missing && (v = cp_cli_take("--shard", argc, argv, &i, &missing)))
            shard = v;
        else if (missing)
            return cp_cli_usage("montecarlo", "%s needs a value", argv[i]);
        else {
            int r = cp_cli_case_arg(&opt, argc, argv, &i);
            if (r < 0)
                return CP_EXIT_USAGE;
            if (r == 0)
                return cp_cli_usage("montecarlo", "unknown option '%s'", argv[i]);
        }
    }
    int fmt = 0, rc;
    if (format && (rc = parse_format("montecarlo", format, &fmt)) != CP_EXIT_OK)
        return rc;
    if ((rc = cp_cli_mc_opts_set("montecarlo", samples, seed, threads, &mo)) != CP_EXIT_OK)
        return rc;
    double dpi = 150.0;
    if ((rc = parse_dpi("montecarlo", dpi_text, &dpi)) != CP_EXIT_OK)
        return rc;
    if ((rc = find_shard(shard, shards, &mo)) != CP_EXIT_OK)
        return rc;
    if (mo.sharded) {
        if (!out)
            return cp_cli_usage("montecarlo", "a shard (shard %u of %u) is written to a file: "
                                "give -o FILE", mo.shard_index, mo.shard_count);
        if (format)
            return cp_cli_usage("montecarlo", "--format: a shard is a shard file; give the "
                                "format to 'crashpulse merge'");
        figures = 0;
    }
    if (out && !*out)
        return cp_cli_usage("montecarlo", "-o: empty file name");
    if (figures && !*figdir)
        return cp_cli_usage("montecarlo", "--figures: empty directory name");

    cp_caseset cs;
    size_t *sel, n_sel;
    if ((rc = cp_cli_load(&opt, NULL, &cs, &sel, &n_sel)) != CP_EXIT_OK)
        return rc;
    cp_error err;
    cp_error_clear(&err);
    cp_unc_spec *specs = calloc(n_sel, sizeof *specs);
    cp_status st = specs ? cp_cli_mc_specs(&cs, sel, n_sel, &mo, specs, &err)
                         : cp_error_set(&err, CP_ERR_NOMEM, "out of memory");
    size_t with = 0;
    for (size_t k = 0; st == CP_OK && k < n_sel; k++) {
        with += specs[k].n > 0;
        if (specs[k].n == 0 && !(opt.scenario && strcmp(opt.scenario, "all") == 0))
            st = cp_error_set(&err, CP_ERR_INPUT,
                              "%s: %s '%s' has no [uncertainty] distributions: give some "
                              "(README 'Uncertainty'; templates/brach2003-uncertainty.ini is an "
                              "example)", cs.source, sel[k] ? "scenario" : "case",
                              cs.cases[sel[k]].name);
    }
    if (st == CP_OK && with == 0)
        st = cp_error_set(&err, CP_ERR_INPUT, "%s: no scenario has [uncertainty] distributions",
                          cs.source);
    /* every output is begun now (the file, the figures' directory), so
     * that a bad path costs no samples; the result and the figures are
     * committed together at the end, all or nothing */
    cp_atomic_set set;
    cp_atomic_set_init(&set);
    cp_atomic *a = NULL;
    size_t made = 0;
    if (st == CP_OK && figures)
        st = prepare_figdir(figdir, &made, &err);
    if (st == CP_OK && out)
        st = cp_atomic_set_begin(&set, out, &a, &err);
    cp_mc_result *res = NULL;
    if (st == CP_OK)
        st = cp_cli_mc_run(&cs, sel, n_sel, specs, &mo, &res, &err);
    FILE *f = a ? a->fp : stdout;
    if (st == CP_OK && mo.sharded) {
        cp_mc_shard_id id;
        const cp_case **cases = calloc(n_sel, sizeof *cases);
        if (!cases)
            st = cp_error_set(&err, CP_ERR_NOMEM, "out of memory");
        for (size_t k = 0; cases && k < n_sel; k++)
            cases[k] = &cs.cases[sel[k]];
        if (st == CP_OK)
            st = cp_mc_run_id(cases, specs, n_sel, mo.sobol, &id, &err);
        free(cases);
        id.index = mo.shard_index;
        id.count = mo.shard_count;
        const cp_mc_result **ptrs = st == CP_OK ? calloc(n_sel, sizeof *ptrs) : NULL;
        size_t m = 0;
        if (st == CP_OK && !ptrs)
            st = cp_error_set(&err, CP_ERR_NOMEM, "out of memory");
        for (size_t k = 0; ptrs && k < n_sel; k++)
            if (res[k].spec.n > 0)
                ptrs[m++] = &res[k];
        if (st == CP_OK)
            st = cp_mc_shard_write(f, &id, ptrs, m, &err);
        free(ptrs);
    } else if (st == CP_OK) {
        st = write_results(f, fmt, res, n_sel, &err);
    }
    size_t nfig = 0;
    if (st == CP_OK && figures)
        st = stage_figures(res, n_sel, figdir, dpi, &set, &nfig, &err);
    st = finish_all(&set, !out, figures ? figdir : NULL, made, nfig, mo.quiet, st, &err);
    rc = st == CP_OK ? CP_EXIT_OK : cp_cli_fail(&err);
    cp_cli_mc_free(res, n_sel);
    free(specs);
    free(sel);
    cp_caseset_free(&cs);
    return rc;
}

int cp_cmd_merge(int argc, char **argv)
{
    const char *format = NULL, *out = NULL, *figdir = MC_DEFAULT_FIGDIR, *dpi_text = NULL;
    int figures = 1, quiet = 0;
    const char **paths = calloc((size_t)(argc > 0 ? argc : 1), sizeof *paths);
    size_t np = 0;
    if (!paths) {
        fprintf(stderr, "crashpulse: out of memory\n");
        return CP_EXIT_FAILURE;
    }
    for (int i = 1; i < argc;) {
        const char *v;
        int missing;
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            merge_help();
            free(paths);
            return CP_EXIT_OK;
        }
        if (strcmp(argv[i], "--no-figures") == 0) {
            figures = 0;
            i++;
        } else if (strcmp(argv[i], "--quiet") == 0 || strcmp(argv[i], "-q") == 0) {
            quiet = 1;
            i++;
        } else if ((v = cp_cli_take("--format", argc, argv, &i, &missing)))
            format = v;
        else if (!missing && ((v = cp_cli_take("-o", argc, argv, &i, &missing)) ||
                              (!missing && (v = cp_cli_take("--output", argc, argv, &i, &missing)))))
            out = v;
        else if (!missing && (v = cp_cli_take("--figures", argc, argv, &i, &missing)))
            figdir = v;
        else if (!missing && (v = cp_cli_take("--dpi", argc, argv, &i, &missing)))
            dpi_text = v;
        else if (missing) {
            free(paths);
            return cp_cli_usage("merge", "%s needs a value", argv[i]);
        } else if (argv[i][0] == '-' && argv[i][1]) {
            free(paths);
            return cp_cli_usage("merge", "unknown option '%s'", argv[i]);
        } else {
            paths[np++] = argv[i++];
        }
    }
    int fmt = 0, rc;
    double dpi = 150.0;
    if ((format && (rc = parse_format("merge", format, &fmt)) != CP_EXIT_OK) ||
        (rc = parse_dpi("merge", dpi_text, &dpi)) != CP_EXIT_OK) {
        free(paths);
        return rc;
    }
    if (np == 0) {
        free(paths);
        return cp_cli_usage("merge", "give the shard files to merge");
    }
    if ((out && !*out) || (figures && !*figdir)) {
        free(paths);
        return cp_cli_usage("merge", "empty file or directory name");
    }
    cp_error err;
    cp_error_clear(&err);
    cp_mc_result *res = NULL;
    size_t n = 0;
    /* the outputs first (the figures' directory, the file), then the
     * shards are read; result and figures are committed together */
    cp_atomic_set set;
    cp_atomic_set_init(&set);
    cp_atomic *a = NULL;
    size_t made = 0;
    cp_status st = figures ? prepare_figdir(figdir, &made, &err) : CP_OK;
    if (st == CP_OK && out)
        st = cp_atomic_set_begin(&set, out, &a, &err);
    if (st == CP_OK)
        st = cp_mc_shards_merge(paths, np, &res, &n, &err);
    if (st == CP_OK)
        st = write_results(a ? a->fp : stdout, fmt, res, n, &err);
    size_t nfig = 0;
    if (st == CP_OK && figures)
        st = stage_figures(res, n, figdir, dpi, &set, &nfig, &err);
    st = finish_all(&set, !out, figures ? figdir : NULL, made, nfig, quiet, st, &err);
    rc = st == CP_OK ? CP_EXIT_OK : cp_cli_fail(&err);
    cp_cli_mc_free(res, n);
    free(paths);
    return rc;
}

/* ---- plot --figure histogram|cdf|tornado --------------------------------------------- */

int cp_cli_is_mc_figure(int argc, char **argv)
{
    for (int i = 1; i < argc; i++) {
        const char *v = NULL;
        if (strcmp(argv[i], "--figure") == 0 && i + 1 < argc)
            v = argv[i + 1];
        else if (strncmp(argv[i], "--figure=", 9) == 0)
            v = argv[i] + 9;
        if (v)
            return cp_mc_figure_kind_find(v) >= 0;
    }
    return 0;
}

int cp_cmd_plot_mc(int argc, char **argv)
{
    cp_cli_case opt = {0};
    cp_cli_mc_opts mo;
    cp_cli_mc_opts_default(&mo);
    const char *kind_name = NULL, *out = NULL, *qty = "dv1_peak", *dpi_text = NULL, *size = NULL;
    const char *samples = NULL, *seed = NULL, *threads = NULL;
    for (int i = 1; i < argc;) {
        const char *v;
        int missing;
        if (strcmp(argv[i], "--quiet") == 0 || strcmp(argv[i], "-q") == 0) {
            mo.quiet = 1;
            i++;
        } else if ((v = cp_cli_take("--figure", argc, argv, &i, &missing)))
            kind_name = v;
        else if (!missing && ((v = cp_cli_take("-o", argc, argv, &i, &missing)) ||
                              (!missing && (v = cp_cli_take("--output", argc, argv, &i, &missing)))))
            out = v;
        else if (!missing && (v = cp_cli_take("--quantity", argc, argv, &i, &missing)))
            qty = v;
        else if (!missing && (v = cp_cli_take("--dpi", argc, argv, &i, &missing)))
            dpi_text = v;
        else if (!missing && (v = cp_cli_take("--size", argc, argv, &i, &missing)))
            size = v;
        else if (!missing && (v = cp_cli_take("--samples", argc, argv, &i, &missing)))
            samples = v;
        else if (!missing && (v = cp_cli_take("--seed", argc, argv, &i, &missing)))
            seed = v;
        else if (!missing && (v = cp_cli_take("--threads", argc, argv, &i, &missing)))
            threads = v;
        else if (missing)
            return cp_cli_usage("plot", "%s needs a value", argv[i]);
        else {
            int r = cp_cli_case_arg(&opt, argc, argv, &i);
            if (r < 0)
                return CP_EXIT_USAGE;
            if (r == 0)
                return cp_cli_usage("plot", "unknown option '%s' for a Monte Carlo figure "
                                    "(histogram, cdf, tornado)", argv[i]);
        }
    }
    int kind = cp_mc_figure_kind_find(kind_name);
    int o = cp_mc_out_find(qty);
    if (o < 0) {
        char names[400] = "";
        for (int k = 0, w = 0; k < CP_MC_NOUT; k++)
            w += snprintf(names + w, sizeof names - (size_t)w, "%s%s", k ? ", " : "",
                          cp_mc_out_name(k));
        return cp_cli_usage("plot", "--quantity: expected one of %s, found '%s'", names, qty);
    }
    if (!out)
        return cp_cli_usage("plot", "-o FILE is required (.png, .pdf or .svg)");
    cp_error err;
    cp_cairo_format cf;
    if (cp_cairo_format_from_path(out, &cf, &err) != CP_OK)
        return cp_cli_usage("plot", "%s", err.msg);
    double dpi = 200.0, w_pt = 6.4 * 72, h_pt = 4.8 * 72;
    int rc;
    if ((rc = parse_dpi("plot", dpi_text, &dpi)) != CP_EXIT_OK)
        return rc;
    if (size) {
        double w, h;
        char *end;
        const char *x = strpbrk(size, "xX");
        errno = 0;
        w = x ? strtod(size, &end) : 0;
        int good = x && end == x;
        h = good ? strtod(x + 1, &end) : 0;
        good = good && *end == '\0' && errno == 0 && w >= 1 && w <= 100 && h >= 1 && h <= 100;
        if (!good)
            return cp_cli_usage("plot", "--size: expected WxH in inches, each 1 to 100, found '%s'",
                                size);
        w_pt = w * 72;
        h_pt = h * 72;
    }
    if (cp_cairo_check_size(cf, w_pt, h_pt, dpi, &err) != CP_OK)
        return cp_cli_usage("plot", "%s", err.msg);
    if ((rc = cp_cli_mc_opts_set("plot", samples, seed, threads, &mo)) != CP_EXIT_OK)
        return rc;
    if (opt.scenario && strcmp(opt.scenario, "all") == 0)
        return cp_cli_usage("plot", "a Monte Carlo figure shows one scenario: give --scenario NAME");

    cp_caseset cs;
    size_t *sel, n_sel;
    if ((rc = cp_cli_load(&opt, NULL, &cs, &sel, &n_sel)) != CP_EXIT_OK)
        return rc;
    cp_error_clear(&err);
    cp_unc_spec spec;
    cp_status st = cp_cli_mc_specs(&cs, sel, 1, &mo, &spec, &err);
    if (st == CP_OK && spec.n == 0)
        st = cp_error_set(&err, CP_ERR_INPUT, "%s: '%s' has no [uncertainty] distributions",
                          cs.source, cs.cases[sel[0]].name);
    cp_mc_result *res = NULL;
    if (st == CP_OK)
        st = cp_cli_mc_run(&cs, sel, 1, &spec, &mo, &res, &err);
    cp_figure *fig = NULL;
    if (st == CP_OK)
        st = cp_mc_figure_build((cp_mc_figure_kind)kind, &res[0], o, NULL, &fig, &err);
    if (st == CP_OK)
        st = cp_cairo_write(fig, out, w_pt, h_pt, dpi, &err);
    cp_figure_free(fig);
    rc = st == CP_OK ? CP_EXIT_OK : cp_cli_fail(&err);
    cp_cli_mc_free(res, 1);
    free(sel);
    cp_caseset_free(&cs);
    return rc;
}
