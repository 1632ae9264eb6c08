/* montecarlo.c — samples of a case's uncertain inputs on POSIX threads, the
 * one-at-a-time tornado runs, and the summary statistics (montecarlo.h).
 *
 * Threads take chunks of sample indices from an atomic counter; each sample
 * is drawn from its own (seed, index) stream and written to its own slot,
 * so which thread runs it changes nothing. The summary reads the samples in
 * index order only, so it is the same for any thread count or split.
 */
#include "crashpulse/montecarlo.h"

#include <gsl/gsl_statistics_double.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "crashpulse/fit.h"
#include "crashpulse/numfmt.h"
#include "crashpulse/run.h"

#define MC_CHUNK 64

const double cp_mc_percentiles[CP_MC_NPCT] = {1, 5, 25, 50, 75, 95, 99};

static const char *const mc_out_names[CP_MC_NOUT] = {
    "dv1", "dv1_peak", "dv2", "peak_accel1", "peak_accel2", "avg_accel1", "avg_accel2",
    "dt",  "e",        "peak_force", "max_crush", "k", "cd",
};

const char *cp_mc_out_name(int o)
{
    return o >= 0 && o < CP_MC_NOUT ? mc_out_names[o] : NULL;
}

int cp_mc_out_find(const char *name)
{
    for (int o = 0; o < CP_MC_NOUT; o++)
        if (strcmp(mc_out_names[o], name) == 0)
            return o;
    return -1;
}

const char *cp_mc_fail_name(int f)
{
    switch (f) {
    case CP_MC_OK: return "ok";
    case CP_MC_FAIL_INPUT: return "invalid_input";
    case CP_MC_FAIL_UNREACHABLE: return "fit_unreachable";
    case CP_MC_FAIL_SOLVER: return "solver";
    default: return "other";
    }
}

const char *cp_mc_fail_text(int f)
{
    switch (f) {
    case CP_MC_OK: return "no failure";
    case CP_MC_FAIL_INPUT:
        return "drawn inputs outside the model's range (the striking car not faster than the "
               "struck car, a mass, k or cd not positive, a negative drag)";
    case CP_MC_FAIL_UNREACHABLE:
        return "a drawn contact duration and restitution that no k, c'd > 0 reach";
    case CP_MC_FAIL_SOLVER: return "the integrator failed (step limit)";
    default: return "another failure inside (memory, a result that is not a number)";
    }
}

/* ---- samples ------------------------------------------------------------------ */

cp_status cp_mc_samples_alloc(cp_mc_samples *s, size_t n_in, uint64_t first, size_t count,
                              int sobol, cp_error *err)
{
    memset(s, 0, sizeof *s);
    if (n_in > CP_UNC_MAX_INPUTS)
        return cp_error_set(err, CP_ERR_INPUT, "at most %d uncertain inputs", CP_UNC_MAX_INPUTS);
    s->n_in = n_in;
    s->first = first;
    s->count = count;
    s->sobol = sobol;
    size_t c = count ? count : 1;
    s->in = malloc(c * (n_in ? n_in : 1) * sizeof *s->in);
    s->out = malloc(c * CP_MC_NOUT * sizeof *s->out);
    s->fail = calloc(c, 1);
    s->info = calloc(c, 1);
    if (sobol) {
        s->sob = malloc(c * (n_in + 1) * CP_MC_NOUT * sizeof *s->sob);
        s->sob_fail = calloc(c, 1);
    }
    if (!s->in || !s->out || !s->fail || !s->info || (sobol && (!s->sob || !s->sob_fail))) {
        cp_mc_samples_free(s);
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory for %zu samples", count);
    }
    return CP_OK;
}

void cp_mc_samples_free(cp_mc_samples *s)
{
    if (!s)
        return;
    free(s->in);
    free(s->out);
    free(s->fail);
    free(s->info);
    free(s->sob);
    free(s->sob_fail);
    memset(s, 0, sizeof *s);
}

/* p resized to n x per elements of size bytes; p kept and *bad set to 1
 * when that fails, to 2 when the byte count would not fit a size_t. */
static void *mc_grow(void *p, size_t n, size_t per, size_t size, int *bad)
{
    if (n == 0)
        n = 1;
    if (per == 0)
        per = 1;
    if (n > SIZE_MAX / per || n * per > SIZE_MAX / size) {
        *bad = 2;
        return p;
    }
    void *q = realloc(p, n * per * size);
    if (!q)
        *bad = 1;
    return q ? q : p;
}

cp_status cp_mc_samples_join(cp_mc_samples *a, const cp_mc_samples *b, cp_error *err)
{
    if (a->n_in != b->n_in || a->sobol != b->sobol || b->first != a->first + a->count)
        return cp_error_set(err, CP_ERR_INPUT, "sample ranges do not join");
    if (a->n_in > CP_UNC_MAX_INPUTS || b->count > SIZE_MAX - a->count)
        return cp_error_set(err, CP_ERR_INPUT,
                            "%zu + %zu samples of %zu inputs are more than memory can be "
                            "asked for", a->count, b->count, a->n_in);
    size_t n = a->count + b->count, ni = a->n_in, ns = (a->n_in + 1) * CP_MC_NOUT;
    /* every array is sized before any is touched, so that a count too large
     * for memory is an error and never a short allocation */
    int bad = 0;
    a->in = mc_grow(a->in, n, ni, sizeof *a->in, &bad);
    if (!bad)
        a->out = mc_grow(a->out, n, CP_MC_NOUT, sizeof *a->out, &bad);
    if (!bad)
        a->fail = mc_grow(a->fail, n, 1, 1, &bad);
    if (!bad)
        a->info = mc_grow(a->info, n, 1, 1, &bad);
    if (!bad && a->sobol)
        a->sob = mc_grow(a->sob, n, ns, sizeof *a->sob, &bad);
    if (!bad && a->sobol)
        a->sob_fail = mc_grow(a->sob_fail, n, 1, 1, &bad);
    if (bad == 2)
        return cp_error_set(err, CP_ERR_INPUT,
                            "%zu + %zu samples of %zu inputs%s are more than memory can be "
                            "asked for", a->count, b->count, ni, a->sobol ? " with Sobol runs" : "");
    if (bad)
        return cp_error_set(err, CP_ERR_NOMEM,
                            "out of memory joining %zu + %zu samples of %zu inputs", a->count,
                            b->count, ni);
    memcpy(a->in + a->count * ni, b->in, b->count * ni * sizeof *a->in);
    memcpy(a->out + a->count * CP_MC_NOUT, b->out, b->count * CP_MC_NOUT * sizeof *a->out);
    memcpy(a->fail + a->count, b->fail, b->count);
    memcpy(a->info + a->count, b->info, b->count);
    if (a->sobol) {
        memcpy(a->sob + a->count * ns, b->sob, b->count * ns * sizeof *a->sob);
        memcpy(a->sob_fail + a->count, b->sob_fail, b->count);
    }
    a->count = n;
    return CP_OK;
}

/* ---- one sample ------------------------------------------------------------------ */

static cp_mc_fail mc_fail_of(cp_status st)
{
    switch (st) {
    case CP_OK: return CP_MC_OK;
    case CP_ERR_INPUT: return CP_MC_FAIL_INPUT;
    case CP_ERR_UNREACHABLE: return CP_MC_FAIL_UNREACHABLE;
    case CP_ERR_SOLVER: return CP_MC_FAIL_SOLVER;
    default: return CP_MC_FAIL_OTHER;
    }
}

static void mc_nan(double out[CP_MC_NOUT])
{
    for (int o = 0; o < CP_MC_NOUT; o++)
        out[o] = (double)NAN;
}

/* The CP_MC_INFO_* bits of a run made with CP_SIM_SECOND_IMPACT. */
static unsigned char mc_info_of(const cp_run *r)
{
    unsigned v = (unsigned)r->end_reason & CP_MC_INFO_END_MASK;
    /* a car that stops is held with its speed set to exactly 0 */
    if (r->V1 == 0.0)
        v |= CP_MC_INFO_REST1;
    if (r->V2 == 0.0)
        v |= CP_MC_INFO_REST2;
    if (r->second_impact)
        v |= CP_MC_INFO_SECOND;
    else if (r->t_cut > 0.0)
        v |= CP_MC_INFO_SECOND_UNKNOWN; /* cut before a re-contact could be ruled out */
    return (unsigned char)v;
}

/* Sample with inputs x on the work case w (changed: its uncertain fields,
 * and k, cd in target mode), run r reused; *info its CP_MC_INFO_* bits. */
static cp_mc_fail mc_eval_work(cp_solver *s, cp_case *w, cp_run *r, const cp_unc_spec *u,
                               const double *x, double out[CP_MC_NOUT], unsigned char *info)
{
    *info = 0;
    double dt_t = (double)NAN, e_t = (double)NAN;
    cp_unc_apply(u, x, w, &dt_t, &e_t);
    cp_status st;
    if (u->target_mode) {
        /* The targets describe the bumpers in an unbraked impact (as the
         * tests of the paper's Figs 2 and 3 do): fit without braking, then
         * run the sample with its braking. */
        double f1 = w->struck.brake, f2 = w->striking.brake;
        cp_fit fit;
        w->struck.brake = w->striking.brake = 0.0;
        st = cp_fit_solve(s, w, dt_t, e_t, &fit, NULL);
        w->struck.brake = f1;
        w->striking.brake = f2;
        if (st != CP_OK) {
            mc_nan(out);
            return mc_fail_of(st);
        }
        w->contact.k = fit.k;
        w->contact.cd = fit.cd;
    }
    /* to the end of contact, and on only as far as a second impact could
     * still come (MODEL.md: never ignored silently) */
    if ((st = cp_simulate(s, w, CP_SIM_SECOND_IMPACT, r, NULL)) != CP_OK) {
        mc_nan(out);
        return mc_fail_of(st);
    }
    out[CP_MC_DV1] = r->dv1;
    out[CP_MC_DV1_PEAK] = r->dv1_peak;
    out[CP_MC_DV2] = r->dv2;
    out[CP_MC_PEAK_ACCEL1] = r->peak_accel1;
    out[CP_MC_PEAK_ACCEL2] = r->peak_accel2;
    out[CP_MC_AVG_ACCEL1] = r->avg_accel1;
    out[CP_MC_AVG_ACCEL2] = r->avg_accel2;
    out[CP_MC_DT] = r->dt;
    out[CP_MC_E] = r->e;
    out[CP_MC_PEAK_FORCE] = r->peak_force;
    out[CP_MC_MAX_CRUSH] = r->max_crush;
    out[CP_MC_K] = w->contact.k;
    out[CP_MC_CD] = w->contact.cd;
    for (int o = 0; o < CP_MC_NOUT; o++)
        if (!isfinite(out[o])) {
            mc_nan(out);
            return CP_MC_FAIL_OTHER;
        }
    *info = mc_info_of(r);
    return CP_MC_OK;
}

cp_mc_fail cp_mc_eval(cp_solver *s, const cp_case *c, const cp_unc_spec *u, const double *x,
                      double out[CP_MC_NOUT], unsigned char *info)
{
    unsigned char inf = 0;
    if (info)
        *info = 0;
    cp_case *w = malloc(sizeof *w);
    if (!w) {
        mc_nan(out);
        return CP_MC_FAIL_OTHER;
    }
    *w = *c;
    cp_run r;
    cp_run_init(&r);
    cp_mc_fail f = mc_eval_work(s, w, &r, u, x, out, &inf);
    if (info)
        *info = inf;
    cp_run_free(&r);
    free(w);
    return f;
}

/* ---- threads ------------------------------------------------------------------ */

typedef struct mc_job {
    const cp_case *c;
    const cp_unc_spec *u;
    cp_mc_samples *s;
    atomic_size_t next, done;
    atomic_int stop;
    pthread_mutex_t lock;
    cp_status st; /* first failure of a thread's set-up */
    cp_error err;
} mc_job;

static void mc_job_fail(mc_job *j, const cp_error *e, cp_status st)
{
    pthread_mutex_lock(&j->lock);
    if (j->st == CP_OK) {
        j->st = st;
        if (e)
            j->err = *e;
        else
            cp_error_set(&j->err, st, "out of memory for a Monte Carlo thread");
    }
    pthread_mutex_unlock(&j->lock);
    atomic_store(&j->stop, 1);
}

static void mc_one(mc_job *j, cp_solver *solver, cp_case *w, cp_run *r, size_t i)
{
    const cp_unc_spec *u = j->u;
    cp_mc_samples *s = j->s;
    size_t ni = s->n_in;
    uint64_t idx = s->first + i;
    double x[CP_UNC_MAX_INPUTS], xb[CP_UNC_MAX_INPUTS], xab[CP_UNC_MAX_INPUTS];
    cp_unc_draw(u, idx, 0, x);
    memcpy(s->in + i * ni, x, ni * sizeof *x);
    s->fail[i] = (unsigned char)mc_eval_work(solver, w, r, u, x, s->out + i * CP_MC_NOUT,
                                             &s->info[i]);
    if (!s->sobol)
        return;
    double *sob = s->sob + i * (ni + 1) * CP_MC_NOUT;
    unsigned char inf;
    cp_unc_draw(u, idx, (uint32_t)ni, xb);
    int bad = s->fail[i] != CP_MC_OK;
    bad |= mc_eval_work(solver, w, r, u, xb, sob, &inf) != CP_MC_OK;
    for (size_t k = 0; k < ni; k++) {
        memcpy(xab, x, ni * sizeof *x);
        xab[k] = xb[k];
        bad |= mc_eval_work(solver, w, r, u, xab, sob + (k + 1) * CP_MC_NOUT, &inf) != CP_MC_OK;
    }
    s->sob_fail[i] = (unsigned char)bad;
}

static void *mc_worker(void *arg)
{
    mc_job *j = arg;
    cp_solver *solver = NULL;
    cp_error e;
    cp_status st = cp_solver_new(&solver, &e);
    if (st != CP_OK) {
        mc_job_fail(j, &e, st);
        return NULL;
    }
    cp_case *w = malloc(sizeof *w);
    if (!w) {
        cp_solver_free(solver);
        mc_job_fail(j, NULL, CP_ERR_NOMEM);
        return NULL;
    }
    *w = *j->c;
    cp_run r;
    cp_run_init(&r);
    for (;;) {
        if (atomic_load(&j->stop))
            break;
        size_t i0 = atomic_fetch_add(&j->next, MC_CHUNK);
        if (i0 >= j->s->count)
            break;
        size_t i1 = i0 + MC_CHUNK < j->s->count ? i0 + MC_CHUNK : j->s->count;
        for (size_t i = i0; i < i1; i++)
            mc_one(j, solver, w, &r, i);
        atomic_fetch_add(&j->done, i1 - i0);
    }
    cp_run_free(&r);
    free(w);
    cp_solver_free(solver);
    return NULL;
}

void cp_mc_opts_default(cp_mc_opts *o)
{
    memset(o, 0, sizeof *o);
    o->threads = 1;
}

cp_status cp_mc_run(const cp_case *c, const cp_unc_spec *u, const cp_mc_opts *o,
                    cp_mc_samples *s, cp_error *err)
{
    if (s->n_in != u->n)
        return cp_error_set(err, CP_ERR_INTERNAL, "samples allocated for %zu inputs, not %zu",
                            s->n_in, u->n);
    int nt = o && o->threads > 0 ? o->threads : 1;
    if (nt > 1024)
        nt = 1024;
    mc_job *j = calloc(1, sizeof *j);
    pthread_t *th = calloc((size_t)nt, sizeof *th);
    if (!j || !th) {
        free(j);
        free(th);
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory starting the threads");
    }
    j->c = c;
    j->u = u;
    j->s = s;
    atomic_init(&j->next, 0);
    atomic_init(&j->done, 0);
    atomic_init(&j->stop, 0);
    pthread_mutex_init(&j->lock, NULL);
    j->st = CP_OK;
    int started = 0;
    for (; started < nt; started++)
        if (pthread_create(&th[started], NULL, mc_worker, j) != 0)
            break;
    if (started == 0) {
        pthread_mutex_destroy(&j->lock);
        free(j);
        free(th);
        return cp_error_set(err, CP_ERR_INTERNAL, "cannot start a Monte Carlo thread");
    }
    if (o && o->progress) {
        /* the calling thread reports while the workers run */
        struct timespec ts = {0, 200000000L};
        for (;;) {
            size_t d = atomic_load(&j->done);
            o->progress(o->progress_ud, d, s->count);
            if (d >= s->count || atomic_load(&j->stop))
                break;
            nanosleep(&ts, NULL);
        }
    }
    for (int k = 0; k < started; k++)
        pthread_join(th[k], NULL);
    if (o && o->progress)
        o->progress(o->progress_ud, atomic_load(&j->done), s->count);
    cp_status st = j->st;
    if (st != CP_OK && err)
        *err = j->err;
    pthread_mutex_destroy(&j->lock);
    free(j);
    free(th);
    return st;
}

/* ---- tornado ------------------------------------------------------------------ */

cp_status cp_mc_tornado_run(const cp_case *c, const cp_unc_spec *u, cp_mc_tornado *t,
                            cp_error *err)
{
    memset(t, 0, sizeof *t);
    t->n_in = u->n;
    for (size_t i = 0; i < u->n; i++) {
        const cp_dist *d = &u->in[i].dist;
        t->in_base[i] = cp_dist_quantile(d, 0.5);
        t->in_lo[i] = cp_dist_quantile(d, 0.05);
        t->in_hi[i] = cp_dist_quantile(d, 0.95);
    }
    cp_solver *s = NULL;
    cp_status st = cp_solver_new(&s, err);
    if (st != CP_OK)
        return st;
    double x[CP_UNC_MAX_INPUTS];
    t->base_fail = (unsigned char)cp_mc_eval(s, c, u, t->in_base, t->base, &t->base_info);
    for (size_t i = 0; i < u->n; i++) {
        memcpy(x, t->in_base, u->n * sizeof *x);
        x[i] = t->in_lo[i];
        t->lo_fail[i] = (unsigned char)cp_mc_eval(s, c, u, x, t->lo[i], &t->lo_info[i]);
        x[i] = t->in_hi[i];
        t->hi_fail[i] = (unsigned char)cp_mc_eval(s, c, u, x, t->hi[i], &t->hi_info[i]);
    }
    cp_solver_free(s);
    return CP_OK;
}

double cp_mc_tornado_swing(const cp_mc_tornado *t, size_t i, int o)
{
    int lo = !t->lo_fail[i], hi = !t->hi_fail[i];
    if (lo && hi)
        return fabs(t->hi[i][o] - t->lo[i][o]);
    if ((lo || hi) && !t->base_fail)
        return fabs((lo ? t->lo[i][o] : t->hi[i][o]) - t->base[o]);
    return -1.0;
}

void cp_mc_tornado_order(const cp_mc_tornado *t, int o, size_t *order)
{
    double swing[CP_UNC_MAX_INPUTS];
    size_t n = t->n_in < CP_UNC_MAX_INPUTS ? t->n_in : CP_UNC_MAX_INPUTS;
    for (size_t i = 0; i < n; i++) {
        order[i] = i;
        swing[i] = cp_mc_tornado_swing(t, i, o);
        if (!(swing[i] >= 0.0))
            swing[i] = -1.0; /* NAN too */
    }
    for (size_t i = 1; i < n; i++) /* insertion sort: widest first, stable */
        for (size_t j = i; j > 0 && swing[order[j]] > swing[order[j - 1]]; j--) {
            size_t x = order[j];
            order[j] = order[j - 1];
            order[j - 1] = x;
        }
}

/* ---- summary ------------------------------------------------------------------ */

static int mc_cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Mean ranks (1-based, ties averaged) of v[0..n-1], given w, the same
 * values sorted: each value's run of equals in w, found by binary search,
 * spans ranks lo+1 .. hi. Stored as float: exact for the half-integers of
 * up to 2^23 samples, and half the memory of a double. */
static void mc_rank(const double *v, const double *w, size_t n, float *rank)
{
    for (size_t i = 0; i < n; i++) {
        size_t lo = 0, hi = n;
        while (lo < hi) { /* first index with w >= v[i] */
            size_t mid = lo + (hi - lo) / 2;
            if (w[mid] < v[i])
                lo = mid + 1;
            else
                hi = mid;
        }
        size_t a = lo;
        hi = n;
        while (lo < hi) { /* first index with w > v[i] */
            size_t mid = lo + (hi - lo) / 2;
            if (w[mid] <= v[i])
                lo = mid + 1;
            else
                hi = mid;
        }
        rank[i] = (float)(0.5 * (double)(a + 1 + lo));
    }
}

/* Pearson correlation of two rank vectors (mean (n + 1) / 2 each). */
static double mc_rank_corr(const float *a, const float *b, size_t n)
{
    double m = 0.5 * ((double)n + 1.0), sab = 0.0, saa = 0.0, sbb = 0.0;
    for (size_t i = 0; i < n; i++) {
        double x = (double)a[i] - m, y = (double)b[i] - m;
        sab += x * y;
        saa += x * x;
        sbb += y * y;
    }
    if (!(saa > 0.0) || !(sbb > 0.0))
        return (double)NAN;
    return sab / sqrt(saa * sbb);
}

/* Statistics of v[0..n-1] (index order) into st, with w receiving the
 * values sorted. */
static void mc_stat(const double *v, double *w, size_t n, cp_mc_stat *st)
{
    st->n = n;
    st->mean = st->sd = st->min = st->max = (double)NAN;
    for (int k = 0; k < CP_MC_NPCT; k++)
        st->p[k] = (double)NAN;
    if (n == 0)
        return;
    st->mean = gsl_stats_mean(v, 1, n);
    if (n >= 2)
        st->sd = gsl_stats_sd_m(v, 1, n, st->mean);
    memcpy(w, v, n * sizeof *w);
    qsort(w, n, sizeof *w, mc_cmp_double);
    st->min = w[0];
    st->max = w[n - 1];
    for (int k = 0; k < CP_MC_NPCT; k++)
        st->p[k] = gsl_stats_quantile_from_sorted_data(w, 1, n, cp_mc_percentiles[k] / 100.0);
}

/* mean[x] / mean[y] and its delta-method standard error over n rows:
 * sd(x - r y) / (sqrt(n) mean[y]). */
typedef struct mc_ratio {
    double sx, sy;            /* sums of x and y */
    double sxx, sxy, syy;     /* sums of products */
} mc_ratio;

static void mc_ratio_add(mc_ratio *a, double x, double y)
{
    a->sx += x;
    a->sy += y;
    a->sxx += x * x;
    a->sxy += x * y;
    a->syy += y * y;
}

static void mc_ratio_get(const mc_ratio *a, size_t n, double *r, double *se)
{
    *r = *se = (double)NAN;
    if (n < 2 || !(a->sy > 0.0))
        return;
    double N = (double)n, mx = a->sx / N, my = a->sy / N;
    double q = mx / my;
    /* var(x - q y) from the sums, about its mean mx - q my */
    double m = mx - q * my;
    double v = (a->sxx - 2.0 * q * a->sxy + q * q * a->syy) / N - m * m;
    v = v > 0.0 ? v * N / (N - 1.0) : 0.0;
    *r = q;
    *se = sqrt(v / N) / my;
}

/* First- and total-order Sobol indices with their standard errors
 * (cp_mc_summary). Two passes over the rows: the means f0, then the sums.
 * The sums of products are of centred values, so they stay well
 * conditioned whatever the outputs' mean. */
static void mc_sobol(const cp_mc_samples *s, cp_mc_summary *sum)
{
    size_t n = s->count, ni = s->n_in, ns = (ni + 1) * CP_MC_NOUT;
    sum->have_sobol = 1;
    sum->sobol_n = 0;
    for (size_t i = 0; i < n; i++)
        sum->sobol_n += s->fail[i] == CP_MC_OK && !s->sob_fail[i];
    size_t N = sum->sobol_n;
    for (int o = 0; o < CP_MC_NOUT; o++) {
        double f0 = 0.0;
        for (size_t i = 0; i < n; i++)
            if (s->fail[i] == CP_MC_OK && !s->sob_fail[i])
                f0 += s->out[i * CP_MC_NOUT + (size_t)o] + s->sob[i * ns + (size_t)o];
        f0 = N ? f0 / (2.0 * (double)N) : (double)NAN;
        for (size_t k = 0; k < ni; k++) {
            mc_ratio first = {0}, total = {0};
            for (size_t i = 0; i < n; i++) {
                if (s->fail[i] != CP_MC_OK || s->sob_fail[i])
                    continue;
                const double *row = s->sob + i * ns;
                double fa = s->out[i * CP_MC_NOUT + (size_t)o] - f0;
                double fb = row[o] - f0;
                double fab = row[(k + 1) * CP_MC_NOUT + (size_t)o] - f0;
                double y = 0.5 * (fa * fa + fb * fb);
                mc_ratio_add(&first, fb * (fab - fa), y);
                mc_ratio_add(&total, 0.5 * (fa - fab) * (fa - fab), y);
            }
            mc_ratio_get(&first, N, &sum->sobol[k][o], &sum->sobol_se[k][o]);
            mc_ratio_get(&total, N, &sum->sobol_total[k][o], &sum->sobol_total_se[k][o]);
        }
    }
}

void cp_mc_summary_free(cp_mc_summary *sum)
{
    free(sum);
}

cp_status cp_mc_summarize(const cp_mc_samples *s, cp_mc_summary **out, cp_error *err)
{
    *out = NULL;
    cp_mc_summary *sum = calloc(1, sizeof *sum);
    if (!sum)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory");
    size_t n = s->count, ni = s->n_in;
    sum->total = n;
    sum->n_in = ni;
    double *rg[4] = {sum->dt_rest, sum->e_rest, sum->dt_moving, sum->e_moving};
    for (int k = 0; k < 4; k++) {
        rg[k][0] = HUGE_VAL;
        rg[k][1] = -HUGE_VAL;
    }
    for (size_t i = 0; i < n; i++) {
        int f = s->fail[i] < CP_MC_FAIL_COUNT ? s->fail[i] : CP_MC_FAIL_OTHER;
        if (f != CP_MC_OK) {
            sum->failed[f]++;
            continue;
        }
        sum->n_ok++;
        unsigned inf = s->info[i];
        sum->ended[inf & CP_MC_INFO_END_MASK]++;
        sum->at_rest[0] += (inf & CP_MC_INFO_REST1) != 0;
        sum->at_rest[1] += (inf & CP_MC_INFO_REST2) != 0;
        int rest = (inf & (CP_MC_INFO_REST1 | CP_MC_INFO_REST2)) != 0;
        sum->n_rest += (size_t)rest;
        sum->n_second += (inf & CP_MC_INFO_SECOND) != 0;
        sum->n_second_unknown += (inf & CP_MC_INFO_SECOND_UNKNOWN) != 0;
        double v[2] = {s->out[i * CP_MC_NOUT + CP_MC_DT], s->out[i * CP_MC_NOUT + CP_MC_E]};
        for (int k = 0; k < 2; k++) {
            double *g = rg[(rest ? 0 : 2) + k];
            g[0] = fmin(g[0], v[k]);
            g[1] = fmax(g[1], v[k]);
        }
    }
    for (int k = 0; k < 4; k++)
        if (!(rg[k][0] <= rg[k][1]))
            rg[k][0] = rg[k][1] = (double)NAN;
    size_t m = sum->n_ok;
    double *v = malloc((m ? m : 1) * sizeof *v);
    double *w = malloc((m ? m : 1) * sizeof *w);
    float *rin = malloc((m ? m : 1) * (ni ? ni : 1) * sizeof *rin);
    float *rout = malloc((m ? m : 1) * sizeof *rout);
    if (!v || !w || !rin || !rout) {
        free(v);
        free(w);
        free(rin);
        free(rout);
        free(sum);
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory summarising %zu samples", n);
    }
    /* inputs: statistics and ranks */
    for (size_t k = 0; k < ni; k++) {
        size_t j = 0;
        for (size_t i = 0; i < n; i++)
            if (s->fail[i] == CP_MC_OK)
                v[j++] = s->in[i * ni + k];
        mc_stat(v, w, m, &sum->in[k]);
        mc_rank(v, w, m, rin + k * m);
    }
    for (int o = 0; o < CP_MC_NOUT; o++) {
        size_t j = 0;
        for (size_t i = 0; i < n; i++)
            if (s->fail[i] == CP_MC_OK)
                v[j++] = s->out[i * CP_MC_NOUT + (size_t)o];
        mc_stat(v, w, m, &sum->out[o]);
        mc_rank(v, w, m, rout);
        for (size_t k = 0; k < ni; k++)
            sum->spearman[k][o] = m >= 3 ? mc_rank_corr(rin + k * m, rout, m) : (double)NAN;
    }
    free(v);
    free(w);
    free(rin);
    free(rout);

    if (s->sobol)
        mc_sobol(s, sum);
    *out = sum;
    return CP_OK;
}

/* v with three significant digits ("0.0874", "0.41", "12.3"). */
static const char *mc_sig3(double v, char *buf, size_t n)
{
    return cp_format_fixed(v, cp_format_sig_decimals(v, 3, 6), 0, "?", buf, n);
}

/* "95 of 160 samples (59.4 %)" */
static void mc_share(size_t k, size_t n, char *buf, size_t len)
{
    char p[48];
    cp_format_fixed(n ? 100.0 * (double)k / (double)n : 0.0, 1, 0, "?", p, sizeof p);
    snprintf(buf, len, "%zu of %zu successful sample%s (%s %%)", k, n, n == 1 ? "" : "s", p);
}

char *cp_mc_ending_text(const cp_mc_summary *sum, int which, double t_end, char *buf,
                        size_t n)
{
    char sh[96], te[48];
    buf[0] = '\0';
    if (!sum || sum->n_ok == 0)
        return buf;
    cp_format_fixed(t_end, cp_format_sig_decimals(t_end, 3, 6), CP_NUM_TRIM_ZEROS, "?", te,
                    sizeof te);
    if (which == CP_MC_TEXT_SECOND) {
        char unk[300] = "";
        if (sum->n_second_unknown) {
            char su[96];
            mc_share(sum->n_second_unknown, sum->n_ok, su, sizeof su);
            snprintf(unk, sizeof unk,
                     " In %s the motion after the contact could not be followed far enough "
                     "to tell (the integrator stopped), so a second impact there is not ruled "
                     "out.", su);
        }
        if (sum->n_second == 0) {
            snprintf(buf, n,
                     "No sample had a second impact: after separating, each was followed "
                     "until the bumpers could no longer meet, or to sim.end = %s s.%s",
                     te, unk);
            return buf;
        }
        mc_share(sum->n_second, sum->n_ok, sh, sizeof sh);
        snprintf(buf, n,
                 "Second impact: in %s the bumpers met again after separating (within "
                 "sim.end = %s s). Those samples keep the results of their first contact, "
                 "as a single run reports them; what the second impact adds to the speed "
                 "changes is in no statistic here.%s",
                 sh, te, unk);
        return buf;
    }
    if (which != CP_MC_TEXT_REST || sum->n_rest == 0)
        return buf;
    mc_share(sum->n_rest, sum->n_ok, sh, sizeof sh);
    char whob[128];
    if (sum->at_rest[0] && sum->at_rest[1])
        snprintf(whob, sizeof whob, "a car (the struck car in %zu, the striking car in %zu)",
                 sum->at_rest[0], sum->at_rest[1]);
    else
        snprintf(whob, sizeof whob, "%s", sum->at_rest[0] ? "the struck car" : "the striking car");
    char a[48], b[48], c[48], d[48];
    int len = snprintf(buf, n,
                       "At rest at the end of contact: in %s the brakes had brought %s to rest "
                       "while the bumpers were still in contact%s. Their contact duration "
                       "(%s to %s s) includes the time held at rest and their restitution "
                       "(%s to %s) is near 0",
                       sh, whob,
                       sum->ended[CP_END_REST]
                           ? " (both cars at rest in contact, where e is 0 by definition, in "
                             "some of them)"
                           : "",
                       mc_sig3(sum->dt_rest[0], a, sizeof a), mc_sig3(sum->dt_rest[1], b, sizeof b),
                       mc_sig3(sum->e_rest[0], c, sizeof c), mc_sig3(sum->e_rest[1], d, sizeof d));
    if (len < 0 || (size_t)len >= n)
        return buf;
    if (sum->n_rest < sum->n_ok)
        snprintf(buf + len, n - (size_t)len,
                 ", unlike the contact duration (%s to %s s) and restitution (%s to %s) of "
                 "the samples that separated with both cars moving. The percentiles of Δt "
                 "and e mix the two kinds.",
                 mc_sig3(sum->dt_moving[0], a, sizeof a), mc_sig3(sum->dt_moving[1], b, sizeof b),
                 mc_sig3(sum->e_moving[0], c, sizeof c), mc_sig3(sum->e_moving[1], d, sizeof d));
    else
        snprintf(buf + len, n - (size_t)len, ", for every sample.");
    return buf;
}

cp_status cp_mc_sorted_output(const cp_mc_samples *s, int o, double **vals, size_t *n,
                              cp_error *err)
{
    *vals = NULL;
    *n = 0;
    if (o < 0 || o >= CP_MC_NOUT)
        return cp_error_set(err, CP_ERR_INPUT, "no output %d", o);
    size_t m = 0;
    for (size_t i = 0; i < s->count; i++)
        m += s->fail[i] == CP_MC_OK;
    double *v = malloc((m ? m : 1) * sizeof *v);
    if (!v)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory");
    size_t j = 0;
    for (size_t i = 0; i < s->count; i++)
        if (s->fail[i] == CP_MC_OK)
            v[j++] = s->out[i * CP_MC_NOUT + (size_t)o];
    qsort(v, m, sizeof *v, mc_cmp_double);
    *vals = v;
    *n = m;
    return CP_OK;
}

/* ---- the result of one scenario ------------------------------------------------ */

cp_status cp_mc_result_run(const cp_case *c, const cp_unc_spec *u, int sobol, uint64_t first,
                           size_t count, const cp_mc_opts *o, cp_mc_result *out,
                           cp_error *err)
{
    memset(out, 0, sizeof *out);
    snprintf(out->name, sizeof out->name, "%s", c->name);
    snprintf(out->title, sizeof out->title, "%s", c->title);
    out->g = c->g;
    out->t_end = c->sim.t_end;
    out->exp_a = c->contact.a;
    out->exp_b = c->contact.b;
    out->exp_c = c->contact.c;
    out->spec = *u;
    out->sobol = sobol;
    cp_status st = cp_mc_samples_alloc(&out->samples, u->n, first, count, sobol, err);
    if (st == CP_OK)
        st = cp_mc_run(c, u, o, &out->samples, err);
    if (st == CP_OK)
        st = cp_mc_tornado_run(c, u, &out->tornado, err);
    return st;
}

cp_status cp_mc_result_summarize(cp_mc_result *r, cp_error *err)
{
    cp_mc_summary_free(r->summary);
    r->summary = NULL;
    if (r->samples.first != 0 || r->samples.count != (size_t)r->spec.samples)
        return cp_error_set(err, CP_ERR_INTERNAL,
                            "scenario %s: samples %llu to %llu of %ld held, not all of them",
                            r->name, (unsigned long long)r->samples.first,
                            (unsigned long long)(r->samples.first + r->samples.count),
                            r->spec.samples);
    return cp_mc_summarize(&r->samples, &r->summary, err);
}

void cp_mc_result_free(cp_mc_result *r)
{
    if (!r)
        return;
    cp_mc_samples_free(&r->samples);
    cp_mc_summary_free(r->summary);
    r->summary = NULL;
}

int cp_mc_out_shown(const cp_mc_result *r, int o)
{
    if (o < 0 || o >= CP_MC_NOUT)
        return 0;
    if (o != CP_MC_K && o != CP_MC_CD)
        return 1;
    if (r->spec.target_mode)
        return 1;
    cp_unc_key want = o == CP_MC_K ? CP_UNC_CONTACT_K : CP_UNC_CONTACT_CD;
    for (size_t i = 0; i < r->spec.n; i++)
        if (r->spec.in[i].key == want && r->spec.in[i].dist.kind != CP_DIST_FIXED)
            return 1;
    return 0;
}
