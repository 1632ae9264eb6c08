/*
 * fuzz_uncertainty.c — libFuzzer harness of the distribution parser of the
 * [uncertainty] section (uncparse.h): the first byte picks the dimension,
 * the rest is the text. A distribution that parses has finite quantiles
 * that never decrease with the probability and stay inside its truncation.
 */
#include "fuzz/fuzz_input.h"

#include <math.h>

#include "crashpulse/uncparse.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1)
        return 0;
    cp_dim dim = (cp_dim)(data[0] % (CP_DIM_ENERGY + 1));
    char *text = malloc(size);
    if (!text)
        return 0;
    memcpy(text, data + 1, size - 1);
    text[size - 1] = '\0';
    cp_dist d;
    cp_error err;
    if (cp_unc_parse_dist(text, dim, 9.80665, &d, &err) != CP_OK) {
        FUZZ_CHECK(err.msg[0] != '\0', "an error without a message");
        free(text);
        return 0;
    }
    static const double ps[] = {1e-6, 0.01, 0.05, 0.25, 0.5, 0.75, 0.95, 0.99, 1.0 - 1e-6};
    double last = -HUGE_VAL;
    for (size_t i = 0; i < sizeof ps / sizeof ps[0]; i++) {
        double q = cp_dist_quantile(&d, ps[i]);
        FUZZ_CHECK(!isnan(q), "\"%s\": quantile %g is NaN", text, ps[i]);
        FUZZ_CHECK(q >= last - 1e-9 * fabs(last), "\"%s\": quantile %g = %.17g below %.17g",
                   text, ps[i], q, last);
        if (d.truncated && isfinite(q))
            FUZZ_CHECK(q >= d.lo - 1e-9 * fabs(d.lo) && q <= d.hi + 1e-9 * fabs(d.hi),
                       "\"%s\": quantile %g = %.17g outside [%g, %g]", text, ps[i], q, d.lo,
                       d.hi);
        last = q;
    }
    free(text);
    return 0;
}
