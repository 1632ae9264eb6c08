/*
 * crashpulse/uncertainty.h — uncertain inputs of a case (MODEL.md
 * "Uncertainty"): a distribution per input key, drawn by inverse transform
 * from a counter-based uniform stream, so that a sample's values depend
 * only on (seed, sample index, input slot) and never on threads or on how
 * the samples are split across processes.
 *
 *     cp_unc_spec u;                        // filled by cp_unc_parse_case (io layer)
 *     double x[CP_UNC_MAX_INPUTS];
 *     cp_unc_draw(&u, sample, 0, x);        // the sample's drawn inputs, SI
 *     cp_case c = base;
 *     double dt_t, e_t;                     // targets (target mode only)
 *     cp_unc_apply(&u, x, &c, &dt_t, &e_t);
 *
 * Distributions (parameters SI, truncation optional):
 *   normal(mean, sd), uniform(lo, hi), triangular(lo, mode, hi),
 *   lognormal(median, factor)  (ln X normal with mean ln median and sd
 *                               ln factor: factor > 1 is the geometric sd),
 *   fixed(value);  "... in [lo, hi]" keeps only values in [lo, hi].
 * Every distribution is sampled by its quantile function applied to a
 * uniform restricted to [F(lo), F(hi)], which is exact for the truncated
 * distribution and takes one uniform per input.
 *
 * Plain data and pure functions: safe from any thread.
 */
#ifndef CRASHPULSE_UNCERTAINTY_H
#define CRASHPULSE_UNCERTAINTY_H

#include <stddef.h>
#include <stdint.h>

#include "crashpulse/case.h"
#include "crashpulse/status.h"

typedef enum cp_dist_kind {
    CP_DIST_FIXED = 0,
    CP_DIST_NORMAL,     /* p0 mean, p1 sd > 0 */
    CP_DIST_UNIFORM,    /* p0 lo < p1 hi */
    CP_DIST_TRIANGULAR, /* p0 lo <= p1 mode <= p2 hi, lo < hi */
    CP_DIST_LOGNORMAL   /* p0 median > 0, p1 factor > 1 */
} cp_dist_kind;

typedef struct cp_dist {
    cp_dist_kind kind;
    double p[3];
    int truncated; /* "in [lo, hi]" given */
    double lo, hi;
    /* Set by cp_dist_prepare: the untruncated CDF at lo and hi (0 and 1
     * without truncation). */
    double u_lo, u_hi;
} cp_dist;

/* Check the parameters and the truncation (sd > 0, lo < hi, a truncation
 * range that holds some probability) and set u_lo, u_hi. The message says
 * what is wrong without naming the key (the caller adds where). */
cp_status cp_dist_prepare(cp_dist *d, cp_error *err);
/* CDF of the untruncated distribution at x. */
double cp_dist_cdf(const cp_dist *d, double x);
/* Quantile of the (truncated) distribution at probability p in (0, 1). */
double cp_dist_quantile(const cp_dist *d, double p);

/* The inputs that may be uncertain. */
typedef enum cp_unc_key {
    CP_UNC_STRUCK_MASS = 0,
    CP_UNC_STRUCK_WEIGHT, /* a force: mass = W / g */
    CP_UNC_STRUCK_SPEED,
    CP_UNC_STRUCK_BRAKE,
    CP_UNC_STRIKING_MASS,
    CP_UNC_STRIKING_WEIGHT,
    CP_UNC_STRIKING_SPEED,
    CP_UNC_STRIKING_BRAKE,
    CP_UNC_CONTACT_K,
    CP_UNC_CONTACT_CD,
    CP_UNC_CONTACT_A,
    CP_UNC_CONTACT_B,
    CP_UNC_CONTACT_C,
    CP_UNC_CONTACT_D,
    CP_UNC_TARGET_DT, /* target mode: each sample fits k, cd to these */
    CP_UNC_TARGET_E,
    CP_UNC_KEY_COUNT
} cp_unc_key;

/* "striking.speed", "targets.dt", ... (static). */
const char *cp_unc_key_name(cp_unc_key k);
/* The key named name, or -1. */
int cp_unc_key_find(const char *name);

#define CP_UNC_MAX_INPUTS 16
#define CP_UNC_TEXT_MAX 160
#define CP_UNC_DEFAULT_SAMPLES 10000L
#define CP_UNC_DEFAULT_SEED 1ULL
#define CP_UNC_MAX_SAMPLES 100000000L

typedef struct cp_unc_input {
    cp_unc_key key;
    cp_dist dist;                /* SI */
    char text[CP_UNC_TEXT_MAX];  /* the distribution as the case gives it */
    int line;                    /* file line, 0 for the command line */
} cp_unc_input;

typedef struct cp_unc_spec {
    long samples;
    uint64_t seed;
    size_t n;                    /* inputs, in the order the case gives them */
    cp_unc_input in[CP_UNC_MAX_INPUTS];
    int target_mode;             /* targets.dt and targets.e given */
} cp_unc_spec;

/* The uniform in (0, 1) of (seed, sample, slot): a stateless hash, so any
 * sample can be drawn alone. */
double cp_unc_uniform(uint64_t seed, uint64_t sample, uint32_t slot);

/* The inputs of sample `sample` into x[0..n-1] (SI), from the slots
 * slot0 .. slot0 + n - 1 of its stream (slot0 = n gives the independent
 * second matrix of the Saltelli scheme). */
void cp_unc_draw(const cp_unc_spec *u, uint64_t sample, uint32_t slot0, double *x);

/* Put the values x[0..n-1] into case c (a weight becomes a mass with c->g).
 * In target mode *dt_target and *e_target receive the targets (else they
 * are left alone; either may be NULL). */
void cp_unc_apply(const cp_unc_spec *u, const double *x, cp_case *c, double *dt_target,
                  double *e_target);

/* The value case c holds for key k (SI; a weight key gives m g), or NAN for
 * the targets. */
double cp_unc_case_value(const cp_case *c, cp_unc_key k);

#endif
