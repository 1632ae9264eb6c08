/*
 * crashpulse/numfmt.h — the one number formatter (base layer) behind every
 * number crashpulse prints: tick labels, captions, report tables and the
 * command-line tables.
 *
 * A value is rounded to a fixed number of decimals, half away from zero
 * (0.125 to two decimals is 0.13), from integers, so the text does not
 * depend on the C locale. A value that rounds to zero never has a sign.
 */
#ifndef CRASHPULSE_NUMFMT_H
#define CRASHPULSE_NUMFMT_H

#include <stddef.h>

enum {
    CP_NUM_TYPOGRAPHIC_MINUS = 1u << 0, /* U+2212 for a negative value, not '-' */
    CP_NUM_TRIM_ZEROS = 1u << 1         /* "0.250" as "0.25", "2.000" as "2" */
};

/* v with `decimals` digits after the point (clamped to [0, 15]); fewer only
 * where more would not be exact, beyond 9e15, which prints as mantissa and
 * exponent ("2.500e16"). A non-finite v prints `nonfinite`, or "nan",
 * "inf" and "-inf" (signed as the flags say) when it is NULL. The text is
 * cut to fit n bytes only if buf is smaller than the 48 bytes that any
 * number needs. Returns buf. */
char *cp_format_fixed(double v, int decimals, unsigned flags, const char *nonfinite, char *buf,
                      size_t n);

/* The decimals that show x with `sig` significant digits, within
 * [0, max_decimals]: 2 for 1.234 at three, 0 for 123.4; max_decimals for
 * zero and for a non-finite x. */
int cp_format_sig_decimals(double x, int sig, int max_decimals);

#endif
