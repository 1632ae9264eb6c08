/* spectrum.c — amplitude spectrum with GSL's real radix-2 FFT (spectrum.h). */
#include "crashpulse/spectrum.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_fft_real.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

size_t cp_spectrum_size(size_t n, double T, double min_duration)
{
    double want = T > 0.0 && min_duration > 0.0 ? min_duration / T : 0.0;
    size_t N = 1;
    while ((N < n || (double)N < want) && N < ((size_t)1 << 24))
        N <<= 1;
    return N;
}

cp_status cp_spectrum_amplitude(const double *x, size_t n, double T, size_t N, double *freq,
                                double *amp, cp_error *err)
{
    if (n == 0 || N < n || N < 2 || (N & (N - 1)) != 0 || !(T > 0.0))
        return cp_error_set(err, CP_ERR_INPUT,
                            "spectrum: expected samples (n >= 1), a power of two N >= n and "
                            "T > 0; found n = %zu, N = %zu, T = %g",
                            n, N, T);
    double *w = calloc(N, sizeof *w);
    if (!w)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory for a spectrum of %zu points", N);
    memcpy(w, x, n * sizeof *w);
    /* GSL reports errors through a handler that aborts by default: off
     * here, the status is checked instead */
    gsl_error_handler_t *old = gsl_set_error_handler_off();
    int rc = gsl_fft_real_radix2_transform(w, 1, N);
    gsl_set_error_handler(old);
    if (rc != GSL_SUCCESS) {
        free(w);
        return cp_error_set(err, CP_ERR_INTERNAL, "spectrum: the Fourier transform failed");
    }
    /* half-complex order: w[k] = Re z_k (k <= N/2), w[N-k] = Im z_k */
    for (size_t k = 0; k <= N / 2; k++) {
        double re = w[k], im = (k == 0 || k == N / 2) ? 0.0 : w[N - k];
        freq[k] = (double)k / ((double)N * T);
        amp[k] = T * hypot(re, im);
    }
    free(w);
    return CP_OK;
}
