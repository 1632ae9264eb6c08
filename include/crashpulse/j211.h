/*
 * crashpulse/j211.h — the channel frequency class filter of SAE J211-1
 * (and its ISO 6487 variant): a 2-pole Butterworth low-pass made digital
 * by the bilinear transform, run forward and then backward over the record
 * so that it shifts no phase (MODEL.md "Measured pulses").
 *
 * With sample interval T and w_d = 2 pi CFC 2.0775 (ISO 6487: 25/12 in
 * place of 2.0775), w_a = tan(w_d T / 2):
 *     a0 = w_a² / (1 + √2 w_a + w_a²),  a1 = 2 a0,  a2 = a0,
 *     b1 = -2 (w_a² - 1) / (1 + √2 w_a + w_a²),
 *     b2 = (-1 + √2 w_a - w_a²) / (1 + √2 w_a + w_a²),
 *     y_n = a0 x_n + a1 x_{n-1} + a2 x_{n-2} + b1 y_{n-1} + b2 y_{n-2}.
 * One pass has |H(f)|² = 1 / (1 + (tan(pi f T) / w_a)^4); forward and
 * backward the gain is that, |H|², so the response is -3 dB at
 * f = 1.6667 CFC for J211 (its F_H, 100 Hz for CFC 60).
 *
 * Ends. The recursion needs values before the first sample; what it is
 * given changes the first and last samples of the result:
 *   CP_ENDS_REFLECT (default): the record is extended at each end by its
 *     point reflection about the end sample (x_{-k} = 2 x_0 - x_k), for
 *     cp_j211_pad_len samples, each pass starts settled at its first value
 *     (the state of a filter that has seen it for ever), and the extension
 *     is dropped; a slope at an end is kept and no step is made up;
 *   CP_ENDS_HOLD: no extension; each pass starts settled at its first
 *     value, as if the end samples went on for ever before and after;
 *   CP_ENDS_ZERO: no extension, zero initial state: the raw recursion, as
 *     if the signal were 0 before and after the record.
 * A constant record comes out unchanged with REFLECT and HOLD.
 *
 *     double y[n];
 *     if (cp_j211_filter(x, y, n, 1e-4, 60, CP_J211_SAE, CP_ENDS_REFLECT, &err) != CP_OK) ...
 *
 * No state; safe from any thread.
 */
#ifndef CRASHPULSE_J211_H
#define CRASHPULSE_J211_H

#include <stddef.h>

#include "crashpulse/status.h"

typedef enum cp_j211_variant {
    CP_J211_SAE = 0, /* SAE J211-1: 2.0775 */
    CP_J211_ISO6487  /* ISO 6487: 25/12 */
} cp_j211_variant;

typedef enum cp_filter_ends {
    CP_ENDS_REFLECT = 0,
    CP_ENDS_HOLD,
    CP_ENDS_ZERO
} cp_filter_ends;

typedef struct cp_j211_coef {
    double a0, a1, a2, b1, b2;
    double wa; /* tan(w_d T / 2) */
} cp_j211_coef;

/* True when cfc is one of the classes crashpulse filters: 60, 180, 600, 1000. */
int cp_j211_class_ok(double cfc);

/* Coefficients for class cfc at sample interval T (s). CP_ERR_INPUT for a
 * class other than 60, 180, 600, 1000, or a T too long for it (the design
 * frequency 2.0775 CFC at or above half the sample rate). */
cp_status cp_j211_coefficients(double cfc, double T, cp_j211_variant v, cp_j211_coef *out,
                               cp_error *err);

/* Samples added at each end by CP_ENDS_REFLECT for a record of n samples:
 * about ten time constants of the filter, ceil(1 / (CFC T)), at least 2
 * and at most n - 1. */
size_t cp_j211_pad_len(double cfc, double T, size_t n);

/* Filter x[0..n-1] (n >= 1) forward and backward into y (y may be x). */
cp_status cp_j211_filter(const double *x, double *y, size_t n, double T, double cfc,
                         cp_j211_variant v, cp_filter_ends ends, cp_error *err);

/* "reflect", "hold", "zero"; "sae", "iso6487". */
cp_status cp_filter_ends_parse(const char *name, cp_filter_ends *out, cp_error *err);
const char *cp_filter_ends_name(cp_filter_ends e);
cp_status cp_j211_variant_parse(const char *name, cp_j211_variant *out, cp_error *err);
const char *cp_j211_variant_name(cp_j211_variant v);

#endif
