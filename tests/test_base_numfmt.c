/* test_base_numfmt.c — the one number formatter (crashpulse/numfmt.h).
 * Every expected text is written out by hand from the rule in numfmt.h:
 * fixed decimals, half away from zero, no sign on a value that rounds to
 * zero. The exact ties below are binary fractions (0.125 = 1/8, 2.5), so
 * the tie is real and not an artefact of the nearest double. */
#include "support/testutil.h"

#include <locale.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "crashpulse/numfmt.h"

#define M "\xe2\x88\x92" /* U+2212 minus */

static const char *fx(double v, int d, unsigned flags, const char *nf)
{
    static char b[64];
    return cp_format_fixed(v, d, flags, nf, b, sizeof b);
}

static void fixed_decimals(void **state)
{
    (void)state;
    assert_string_equal(fx(0.219, 3, 0, NULL), "0.219");
    assert_string_equal(fx(0.05, 3, 0, NULL), "0.050");
    assert_string_equal(fx(73.0, 0, 0, NULL), "73");
    assert_string_equal(fx(0.30000000000000004, 1, 0, NULL), "0.3");
    assert_string_equal(fx(-1.26, 1, 0, NULL), "-1.3");
    assert_string_equal(fx(1e-20, 3, 0, NULL), "0.000");
    assert_string_equal(fx(-7.0, -3, 0, NULL), "-7");    /* decimals clamped at 0 */
    assert_string_equal(fx(0.5, 40, 0, NULL), "0.500000000000000"); /* and at 15 */
}

static void ties_away_from_zero(void **state)
{
    (void)state;
    assert_string_equal(fx(0.125, 2, 0, NULL), "0.13");
    assert_string_equal(fx(-0.125, 2, 0, NULL), "-0.13");
    assert_string_equal(fx(2.5, 0, 0, NULL), "3");
    assert_string_equal(fx(1234.5, 0, 0, NULL), "1235");
    assert_string_equal(fx(0.375, 2, 0, NULL), "0.38");
}

static void zero_has_no_sign(void **state)
{
    (void)state;
    assert_string_equal(fx(-0.0, 0, 0, NULL), "0");
    assert_string_equal(fx(-0.0001, 2, 0, NULL), "0.00");
    assert_string_equal(fx(-0.0004, 3, CP_NUM_TYPOGRAPHIC_MINUS, NULL), "0.000");
    assert_string_equal(fx(-0.0006, 3, CP_NUM_TYPOGRAPHIC_MINUS, NULL), M "0.001");
}

static void flags(void **state)
{
    (void)state;
    assert_string_equal(fx(-0.25, 3, CP_NUM_TYPOGRAPHIC_MINUS, NULL), M "0.250");
    assert_string_equal(fx(0.250, 3, CP_NUM_TRIM_ZEROS, NULL), "0.25");
    assert_string_equal(fx(2.0, 3, CP_NUM_TRIM_ZEROS, NULL), "2");
    assert_string_equal(fx(100.0, 0, CP_NUM_TRIM_ZEROS, NULL), "100"); /* no point: kept */
    assert_string_equal(fx(-0.19, 2, CP_NUM_TRIM_ZEROS | CP_NUM_TYPOGRAPHIC_MINUS, NULL),
                        M "0.19");
}

static void nonfinite_and_huge(void **state)
{
    (void)state;
    assert_string_equal(fx((double)NAN, 2, 0, NULL), "nan");
    assert_string_equal(fx(HUGE_VAL, 2, 0, NULL), "inf");
    assert_string_equal(fx(-HUGE_VAL, 2, CP_NUM_TYPOGRAPHIC_MINUS, NULL), M "inf");
    assert_string_equal(fx(-HUGE_VAL, 2, 0, "n/a"), "n/a");
    /* beyond 2^53 decimals are given up first, then the exponent form */
    assert_string_equal(fx(2.5e16, 0, 0, NULL), "2.500e16");
    assert_string_equal(fx(1e20, 2, CP_NUM_TRIM_ZEROS, NULL), "1.000e20");
    assert_string_equal(fx(-9.9996e20, 0, 0, NULL), "-1.000e21");
    assert_string_equal(fx(1e15, 2, 0, NULL), "1000000000000000");
}

static void small_buffers(void **state)
{
    (void)state;
    char b[4];
    assert_string_equal(cp_format_fixed(12345.0, 0, 0, NULL, b, sizeof b), "123");
    assert_null(cp_format_fixed(1.0, 0, 0, NULL, NULL, 8));
}

static void locale_does_not_matter(void **state)
{
    (void)state;
    /* a program that embeds the library may set a locale with a decimal
     * comma: one is built here from the locales package's German
     * definition (.ci/deps installs it), outside the system's locales */
    char dir[4200], cmd[8600];
    snprintf(dir, sizeof dir, "%s/out/locale", cp_test_dir());
    snprintf(cmd, sizeof cmd,
             "mkdir -p '%s' && localedef -i de_DE -f UTF-8 '%s/de_DE.UTF-8' 2>&1", dir, dir);
    int st;
    char *out = cp_test_run(cmd, &st);
    if (st != 0)
        print_error("localedef failed (is the Debian package locales installed?):\n%s\n", out);
    free(out);
    assert_int_equal(st, 0);
    setenv("LOCPATH", dir, 1);
    assert_non_null(setlocale(LC_ALL, "de_DE.UTF-8"));
    assert_string_equal(localeconv()->decimal_point, ",");
    assert_string_equal(fx(3.25, 2, 0, NULL), "3.25");
    assert_string_equal(fx(-1234.5, 1, 0, NULL), "-1234.5");
    setlocale(LC_ALL, "C");
    unsetenv("LOCPATH");
}

static void significant_decimals(void **state)
{
    (void)state;
    assert_int_equal(cp_format_sig_decimals(1.234, 3, 6), 2);
    assert_int_equal(cp_format_sig_decimals(123.4, 3, 6), 0);
    assert_int_equal(cp_format_sig_decimals(98765.0, 3, 6), 0);
    assert_int_equal(cp_format_sig_decimals(0.0123, 3, 6), 4);
    assert_int_equal(cp_format_sig_decimals(-0.0123, 3, 6), 4);
    assert_int_equal(cp_format_sig_decimals(1e-17, 3, 3), 3);
    assert_int_equal(cp_format_sig_decimals(0.0, 3, 3), 3);
    assert_int_equal(cp_format_sig_decimals((double)NAN, 3, 2), 2);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(fixed_decimals),     cmocka_unit_test(ties_away_from_zero),
        cmocka_unit_test(zero_has_no_sign),   cmocka_unit_test(flags),
        cmocka_unit_test(nonfinite_and_huge), cmocka_unit_test(small_buffers),
        cmocka_unit_test(locale_does_not_matter), cmocka_unit_test(significant_decimals),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
