/*
 * numfmt.c — the number formatter (crashpulse/numfmt.h).
 *
 * The digits come from an integer, round(|v| * 10^d), and the point is put
 * in by hand: printf's %f would round exact ties to even (0.125 as "0.12")
 * and print the locale's decimal point.
 */
#include "crashpulse/numfmt.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static const double pow10_exact[] = {1e0, 1e1, 1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                     1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15};

#define MINUS_SIGN "\xe2\x88\x92" /* U+2212 */
/* Integers up to this are exact in a double (2^53 is about 9.007e15). */
#define EXACT_LIMIT 9e15

static const char *sign_of(int negative, unsigned flags)
{
    if (!negative)
        return "";
    return (flags & CP_NUM_TYPOGRAPHIC_MINUS) ? MINUS_SIGN : "-";
}

/* "12.500" as "12.5", "3.000" as "3". */
static void trim_zeros(char *buf)
{
    if (!strchr(buf, '.'))
        return;
    size_t len = strlen(buf);
    while (len > 0 && buf[len - 1] == '0')
        buf[--len] = '\0';
    if (len > 0 && buf[len - 1] == '.')
        buf[--len] = '\0';
}

/* Beyond EXACT_LIMIT: four significant digits and the exponent. */
static void format_huge(double v, unsigned flags, char *buf, size_t n)
{
    double a = fabs(v);
    int e = (int)floor(log10(a));
    double m = round(a / pow(10.0, e) * 1000.0);
    if (m >= 10000.0) {
        m = round(m / 10.0);
        e++;
    }
    unsigned long long mi = (unsigned long long)m;
    snprintf(buf, n, "%s%llu.%03llue%d", sign_of(v < 0, flags), mi / 1000, mi % 1000, e);
}

char *cp_format_fixed(double v, int decimals, unsigned flags, const char *nonfinite, char *buf,
                      size_t n)
{
    if (!buf || n == 0)
        return buf;
    if (!isfinite(v)) {
        if (nonfinite)
            snprintf(buf, n, "%s", nonfinite);
        else if (isnan(v))
            snprintf(buf, n, "nan");
        else
            snprintf(buf, n, "%sinf", sign_of(v < 0, flags));
        return buf;
    }
    int d = decimals < 0 ? 0 : decimals > 15 ? 15 : decimals;
    double r = round(fabs(v) * pow10_exact[d]);
    while (r > EXACT_LIMIT && d > 0) {
        d--;
        r = round(fabs(v) * pow10_exact[d]);
    }
    if (r > EXACT_LIMIT) {
        format_huge(v, flags, buf, n);
        return buf;
    }
    unsigned long long u = (unsigned long long)r;
    char digits[24];
    int len = snprintf(digits, sizeof digits, "%llu", u);
    /* at least one digit before the point */
    char padded[40];
    int zeros = d + 1 - len > 0 ? d + 1 - len : 0;
    memset(padded, '0', (size_t)zeros);
    memcpy(padded + zeros, digits, (size_t)len + 1);
    len += zeros;
    const char *sign = sign_of(v < 0 && u != 0, flags);
    if (d == 0)
        snprintf(buf, n, "%s%s", sign, padded);
    else
        snprintf(buf, n, "%s%.*s.%s", sign, len - d, padded, padded + len - d);
    if (flags & CP_NUM_TRIM_ZEROS)
        trim_zeros(buf);
    return buf;
}

int cp_format_sig_decimals(double x, int sig, int max_decimals)
{
    if (!isfinite(x) || x == 0.0)
        return max_decimals;
    int d = sig - 1 - (int)floor(log10(fabs(x)));
    if (d < 0)
        d = 0;
    return d > max_decimals ? max_decimals : d;
}
