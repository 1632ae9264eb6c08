/*
 * fuzz_units.c — libFuzzer harness of the unit parser (units.h): the first
 * byte picks the dimension, the rest is the value text. Every text parses to
 * a finite SI number or fails with a message, and what cp_units_us prints
 * for a parsed value reads back to the same number.
 */
#include "fuzz/fuzz_input.h"

#include <math.h>

#include "crashpulse/units.h"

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
    static const double gs[] = {9.80665, 9.81, 1.62};
    for (size_t k = 0; k < 3; k++) {
        double si = (double)NAN;
        cp_error err;
        cp_status st = cp_units_parse(text, dim, gs[k], &si, &err);
        if (st != CP_OK) {
            FUZZ_CHECK(err.msg[0] != '\0', "an error without a message");
            continue;
        }
        FUZZ_CHECK(isfinite(si), "\"%s\" parsed to %g", text, si);
        double us;
        const char *unit;
        if (cp_units_us(dim, si, &us, &unit) && isfinite(us) && fabs(us) < 1e300) {
            char back[128];
            snprintf(back, sizeof back, "%.17g %s", us, unit);
            double again;
            if (cp_units_parse(back, dim, gs[k], &again, &err) == CP_OK)
                FUZZ_CHECK(fabs(again - si) <= 1e-12 * fabs(si) + 1e-300,
                           "\"%s\" -> %.17g SI -> \"%s\" -> %.17g", text, si, back, again);
        }
    }
    free(text);
    return 0;
}
