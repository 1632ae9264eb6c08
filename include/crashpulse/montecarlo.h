/*
 * crashpulse/montecarlo.h — Monte Carlo over a case's uncertain inputs
 * (uncertainty.h): every sample is one nonlinear run to the end of contact,
 * then followed only as far as needed to tell whether the bumpers meet
 * again (in target mode first a fit of k, cd to the sample's drawn dt and
 * e), run on POSIX threads, and the summary of the samples: mean, sd and
 * percentiles of each output, failures by reason, second impacts and cars
 * held at rest at the end of contact, Spearman rank correlations of inputs
 * with outputs, optionally first- and total-order Sobol indices with their
 * standard errors, and the one-at-a-time tornado runs.
 *
 *     cp_mc_samples s;
 *     cp_mc_samples_alloc(&s, u.n, 0, u.samples, 0, &err);   // all samples
 *     cp_mc_opts o; cp_mc_opts_default(&o); o.threads = 2;
 *     cp_mc_run(&c, &u, &o, &s, &err);
 *     cp_mc_summary *sum; cp_mc_summarize(&s, &sum, &err);  ... cp_mc_summary_free(sum);
 *     cp_mc_samples_free(&s);
 *
 * Sample i's inputs depend only on (u.seed, i) and its run on nothing else,
 * and every sample is written to its own slot: the samples, and so the
 * summary, are the same bit for bit for any thread count and for any split
 * of [0, samples) into ranges run apart and joined (cp_mc_samples_join).
 *
 * Percentiles are exact: the successful samples of an output are sorted
 * and the p-th percentile is interpolated linearly between the order
 * statistics around rank (n - 1) p / 100 (Hyndman and Fan's type 7, the
 * default of R and NumPy; gsl_stats_quantile_from_sorted_data). Memory:
 * (inputs + 13 outputs) doubles and 2 bytes per sample, plus one sorted
 * column and the input ranks while summarising: about 150 MB for 10^6
 * samples of 4 inputs (the Sobol option adds (inputs + 1) x 13 doubles per
 * sample).
 */
#ifndef CRASHPULSE_MONTECARLO_H
#define CRASHPULSE_MONTECARLO_H

#include <stddef.h>
#include <stdint.h>

#include "crashpulse/case.h"
#include "crashpulse/model.h"
#include "crashpulse/status.h"
#include "crashpulse/uncertainty.h"

/* The outputs of one sample, SI (names as simulate's JSON). */
typedef enum cp_mc_out {
    CP_MC_DV1 = 0,
    CP_MC_DV1_PEAK,
    CP_MC_DV2,
    CP_MC_PEAK_ACCEL1,
    CP_MC_PEAK_ACCEL2,
    CP_MC_AVG_ACCEL1,
    CP_MC_AVG_ACCEL2,
    CP_MC_DT,
    CP_MC_E,
    CP_MC_PEAK_FORCE,
    CP_MC_MAX_CRUSH,
    CP_MC_K,  /* the run's contact law: drawn or fitted (target mode) */
    CP_MC_CD,
    CP_MC_NOUT
} cp_mc_out;

/* "dv1", "dv1_peak", ..., "k", "cd" (static); NULL out of range. */
const char *cp_mc_out_name(int o);
/* The output named name, or -1. */
int cp_mc_out_find(const char *name);

/* Why a sample has no result. */
typedef enum cp_mc_fail {
    CP_MC_OK = 0,
    CP_MC_FAIL_INPUT,       /* the drawn inputs are outside the model (v2 <= v1, m <= 0, ...) */
    CP_MC_FAIL_UNREACHABLE, /* target mode: no k, cd > 0 give the drawn dt and e */
    CP_MC_FAIL_SOLVER,      /* the integrator failed (step limit, ...) */
    CP_MC_FAIL_OTHER,       /* out of memory or another failure inside */
    CP_MC_FAIL_COUNT
} cp_mc_fail;

/* "invalid_input", "fit_unreachable", "solver", "other" (static). */
const char *cp_mc_fail_name(int f);
/* A phrase for a reader: "drawn inputs outside the model's range ..." (static). */
const char *cp_mc_fail_text(int f);

/* How a successful sample's collision ended, bits of cp_mc_samples.info:
 * the end of its first contact (cp_end_reason: force, crush, or both cars
 * at rest in contact), which cars were at rest (held by their brakes) when
 * it ended, and whether the bumpers met again after separating. A sample
 * with a second impact keeps the results of its first contact, as a single
 * run does; SECOND_UNKNOWN marks one whose motion after the contact could
 * not be followed far enough to tell (the integrator's step limit, say). */
enum {
    CP_MC_INFO_END_MASK = 3u,       /* cp_end_reason: 1 force, 2 crush, 3 rest */
    CP_MC_INFO_SECOND = 4u,         /* a second impact after separation */
    CP_MC_INFO_SECOND_UNKNOWN = 8u, /* not followed far enough to tell */
    CP_MC_INFO_REST1 = 16u,         /* struck car at rest at the end of contact */
    CP_MC_INFO_REST2 = 32u          /* striking car at rest at the end of contact */
};

/* Samples first .. first + count - 1 of a run. The arrays are owned. */
typedef struct cp_mc_samples {
    size_t n_in;          /* inputs per sample (cp_unc_spec.n) */
    uint64_t first;
    size_t count;
    int sobol;            /* the Saltelli runs are held too */
    double *in;           /* count x n_in, drawn inputs (SI) */
    double *out;          /* count x CP_MC_NOUT; NAN where the sample failed */
    unsigned char *fail;  /* count, cp_mc_fail */
    unsigned char *info;  /* count, CP_MC_INFO_* bits (0 where the sample failed) */
    /* Sobol only: count x (n_in + 1) x CP_MC_NOUT, the outputs of the
     * sample's B row, then of A with column i from B for each i; sob_fail
     * is nonzero when any of those runs failed. */
    double *sob;
    unsigned char *sob_fail;
} cp_mc_samples;

cp_status cp_mc_samples_alloc(cp_mc_samples *s, size_t n_in, uint64_t first, size_t count,
                              int sobol, cp_error *err);
void cp_mc_samples_free(cp_mc_samples *s); /* safe on a zeroed struct */
/* Append b (which must start where a ends, with the same n_in and sobol)
 * to a; b is left as it was. */
cp_status cp_mc_samples_join(cp_mc_samples *a, const cp_mc_samples *b, cp_error *err);

typedef struct cp_mc_opts {
    int threads; /* >= 1 */
    /* Called from the calling thread about every 0.2 s while samples run
     * (done of total), and once at the end; NULL for none. */
    void (*progress)(void *ud, size_t done, size_t total);
    void *progress_ud;
} cp_mc_opts;

void cp_mc_opts_default(cp_mc_opts *o); /* 1 thread, no progress */

/* The outputs of case c with inputs x (u's order) put in: one run to the
 * end of contact and then only as far as needed to tell whether the
 * bumpers meet again (model.h, CP_SIM_SECOND_IMPACT), after a fit of k, cd
 * in target mode (made without braking: the targets describe the bumpers
 * in an unbraked impact, as the tests of the paper's Figs 2 and 3 do; the
 * run then has the case's braking). Returns the failure reason (CP_MC_OK
 * with out[] filled; NAN outputs otherwise); *info (may be NULL) receives
 * the CP_MC_INFO_* bits (0 for a failure). */
cp_mc_fail cp_mc_eval(cp_solver *s, const cp_case *c, const cp_unc_spec *u, const double *x,
                      double out[CP_MC_NOUT], unsigned char *info);

/* Run the samples s->first .. s->first + s->count - 1 of case c with
 * o->threads threads (s allocated with cp_mc_samples_alloc for u->n
 * inputs). Samples that fail are recorded by reason; the call itself fails
 * only when a thread or solver cannot be created. */
cp_status cp_mc_run(const cp_case *c, const cp_unc_spec *u, const cp_mc_opts *o,
                    cp_mc_samples *s, cp_error *err);

/* One-at-a-time sensitivity: every input at its median (base), then each
 * alone at its 5th and its 95th percentile, the others at their medians. */
typedef struct cp_mc_tornado {
    size_t n_in;
    double in_base[CP_UNC_MAX_INPUTS], in_lo[CP_UNC_MAX_INPUTS], in_hi[CP_UNC_MAX_INPUTS];
    double base[CP_MC_NOUT];
    unsigned char base_fail;
    double lo[CP_UNC_MAX_INPUTS][CP_MC_NOUT], hi[CP_UNC_MAX_INPUTS][CP_MC_NOUT];
    unsigned char lo_fail[CP_UNC_MAX_INPUTS], hi_fail[CP_UNC_MAX_INPUTS];
    /* CP_MC_INFO_* of each run */
    unsigned char base_info, lo_info[CP_UNC_MAX_INPUTS], hi_info[CP_UNC_MAX_INPUTS];
} cp_mc_tornado;

cp_status cp_mc_tornado_run(const cp_case *c, const cp_unc_spec *u, cp_mc_tornado *t,
                            cp_error *err);

/* The swing of input i in output o: |high - low| where both runs have a
 * result; where only one end has, the one side that ran, |end - base| (a
 * lower bound of the swing); -1 where neither end (or the base run, for
 * one side) has a result. */
double cp_mc_tornado_swing(const cp_mc_tornado *t, size_t i, int o);
/* The inputs in tornado order for output o into order[0..t->n_in-1]:
 * widest swing first (cp_mc_tornado_swing), ties in input order. */
void cp_mc_tornado_order(const cp_mc_tornado *t, int o, size_t *order);

#define CP_MC_NPCT 7
/* 1, 5, 25, 50, 75, 95, 99 */
extern const double cp_mc_percentiles[CP_MC_NPCT];

typedef struct cp_mc_stat {
    size_t n;      /* successful samples */
    double mean, sd, min, max; /* NAN when n == 0 (sd: when n < 2) */
    double p[CP_MC_NPCT];
} cp_mc_stat;

typedef struct cp_mc_summary {
    size_t total, n_ok;
    size_t failed[CP_MC_FAIL_COUNT]; /* [CP_MC_OK] unused (0) */
    /* Of the successful samples: how the first contact ended (by
     * cp_end_reason; [0] unused), how many had the struck [0] or the
     * striking car [1] at rest at its end, how many had either, how many
     * had a second impact, and how many could not be followed far enough
     * to tell. */
    size_t ended[4];
    size_t at_rest[2], n_rest;
    size_t n_second, n_second_unknown;
    /* Ranges of dt and e over the n_rest samples with a car at rest at the
     * end of contact (its dt includes the time held, its e is near 0) and
     * over the others; NAN where there are none. */
    double dt_rest[2], e_rest[2], dt_moving[2], e_moving[2];
    size_t n_in;
    cp_mc_stat out[CP_MC_NOUT];
    cp_mc_stat in[CP_UNC_MAX_INPUTS]; /* of the successful samples' inputs */
    /* Spearman's rank correlation of input i with output o over the
     * successful samples (ties take their mean rank); NAN where either
     * does not vary. */
    double spearman[CP_UNC_MAX_INPUTS][CP_MC_NOUT];
    /* Sobol indices over the sobol_n samples whose d + 2 runs all
     * succeeded, with every output centred by its mean over the A and B
     * rows f0 and V their variance (Saltelli et al. 2010, Comput. Phys.
     * Commun. 181, 259):
     *   first order  S_i  = mean[(f(B) - f0) (f(A_B^i) - f(A))] / V
     *   total order  ST_i = mean[(f(A) - f(A_B^i))^2] / (2 V)   (Jansen)
     * Each is a ratio of two sample means over independent rows, so its
     * standard error follows from the delta method: sd of the rows'
     * X - S Y over sqrt(n) mean(Y), with X the numerator's and Y =
     * ((f(A) - f0)^2 + (f(B) - f0)^2) / 2 the variance's row terms. The
     * estimates are not clamped: a value below 0 or above 1 is sampling
     * error, which its standard error shows. NAN where the output does
     * not vary. */
    int have_sobol;
    size_t sobol_n;
    double sobol[CP_UNC_MAX_INPUTS][CP_MC_NOUT];       /* first-order indices */
    double sobol_se[CP_UNC_MAX_INPUTS][CP_MC_NOUT];    /* their standard errors */
    double sobol_total[CP_UNC_MAX_INPUTS][CP_MC_NOUT]; /* total-order indices */
    double sobol_total_se[CP_UNC_MAX_INPUTS][CP_MC_NOUT];
} cp_mc_summary;

/* Plain sentences on how the successful samples' collisions ended, for
 * tables and reports (UTF-8, no line breaks; "" when there is nothing to
 * say): CP_MC_TEXT_SECOND, how many had a second impact (also when none)
 * and that they keep their first contact's results; CP_MC_TEXT_REST, how
 * many ended their contact with a car held at rest by its brakes, and why
 * their dt and e are of another kind. t_end is the case's sim.end (the
 * motion is followed up to it). Returns buf. */
enum { CP_MC_TEXT_SECOND, CP_MC_TEXT_REST };
char *cp_mc_ending_text(const cp_mc_summary *sum, int which, double t_end, char *buf,
                        size_t n);

/* Summarise s (which should hold every sample of the run). *out malloc'd,
 * free with cp_mc_summary_free. */
cp_status cp_mc_summarize(const cp_mc_samples *s, cp_mc_summary **out, cp_error *err);
void cp_mc_summary_free(cp_mc_summary *sum);

/* Everything a Monte Carlo run of one scenario gives, for the outputs,
 * the figures, the report and the shard files. Owns its arrays. */
typedef struct cp_mc_result {
    char name[CP_NAME_MAX];
    char title[CP_TITLE_MAX];
    double g;                /* the case's, for accelerations in g */
    double t_end;            /* the case's sim.end: how far each sample's motion is followed */
    double exp_a, exp_b, exp_c; /* the case's contact exponents, for the units of k and cd */
    cp_unc_spec spec;        /* samples, seed, the inputs as given */
    int sobol;               /* the Saltelli runs were made */
    cp_mc_samples samples;   /* the samples held (all of them once complete) */
    cp_mc_tornado tornado;
    cp_mc_summary *summary;  /* NULL until cp_mc_result_summarize */
} cp_mc_result;

/* Samples first .. first + count - 1 of case c (u->samples in all) and the
 * tornado runs into *out (zeroed first; free with cp_mc_result_free, also
 * after a failure). Does not summarise. */
cp_status cp_mc_result_run(const cp_case *c, const cp_unc_spec *u, int sobol, uint64_t first,
                           size_t count, const cp_mc_opts *o, cp_mc_result *out,
                           cp_error *err);
/* Summarise r->samples, which must hold every sample of the run. */
cp_status cp_mc_result_summarize(cp_mc_result *r, cp_error *err);
void cp_mc_result_free(cp_mc_result *r);

/* Whether output o says something for this run: every output but k and cd,
 * which only vary in target mode or when they are uncertain. */
int cp_mc_out_shown(const cp_mc_result *r, int o);

/* The successful values of output o of s, sorted ascending, into a
 * malloc'd array (*n values; caller frees). For plots. */
cp_status cp_mc_sorted_output(const cp_mc_samples *s, int o, double **vals, size_t *n,
                              cp_error *err);

#endif
