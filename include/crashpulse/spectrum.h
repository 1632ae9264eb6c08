/*
 * crashpulse/spectrum.h — the amplitude spectrum of a sampled pulse (the
 * paper's Fig 5): A(f_k) = T |Σ_j x_j e^(-2πi k j / N)|, the magnitude of
 * the Fourier transform ∫ x(t) e^(-2πi f t) dt approximated by the sum over
 * the samples (x in m/s² gives A in m/s), at f_k = k / (N T), k = 0..N/2.
 * The record is padded with zeros to N samples (a power of two), which
 * samples the same transform more finely and leaves A unchanged. The
 * transform is GSL's (gsl_fft_real_radix2_transform).
 *
 *     size_t N = cp_spectrum_size(n, T, 2.0);   // at least 2 s: 0.5 Hz apart
 *     double *f = malloc((N / 2 + 1) * sizeof *f), *A = ...;
 *     cp_spectrum_amplitude(x, n, T, N, f, A, &err);
 */
#ifndef CRASHPULSE_SPECTRUM_H
#define CRASHPULSE_SPECTRUM_H

#include <stddef.h>

#include "crashpulse/status.h"

/* The smallest power of two >= n and >= min_duration / T (at most 2^24). */
size_t cp_spectrum_size(size_t n, double T, double min_duration);

/* x[0..n-1] at interval T, padded to N (a power of two >= n); freq and amp
 * receive N/2 + 1 values. CP_ERR_INPUT for bad sizes, CP_ERR_NOMEM. */
cp_status cp_spectrum_amplitude(const double *x, size_t n, double T, size_t N, double *freq,
                                double *amp, cp_error *err);

#endif
