/* test_plot_ticks.c — axis limits, tick steps and labels (plot/ticks.h).
 * Every expected tick below was worked out by hand from the rule in ticks.h:
 * the smallest step q * 10^n, q in {1, 2, 2.5, 5}, giving at most max ticks. */
#include "support/testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "crashpulse/plot.h"
#include "plot/ticks.h"

#define M "\xe2\x88\x92" /* U+2212 minus */

typedef struct tick_case {
    double lo, hi;
    int max;
    double step;
    size_t n;
    const char *labels[12];
    int exp10;
} tick_case;

static const tick_case cases[] = {
    /* unit range: 0.1 gives 11 > 9, 0.2 gives 6 */
    {0.0, 1.0, 9, 0.2, 6, {"0.0", "0.2", "0.4", "0.6", "0.8", "1.0"}, 0},
    /* negative range not including zero: 0.25 gives 10 > 6, 0.5 gives 5 */
    {-3.7, -1.2, 6, 0.5, 5, {M "3.5", M "3.0", M "2.5", M "2.0", M "1.5"}, 0},
    /* symmetric: 0.5 gives 11 > 9, 1 gives 5; zero prints as "0" */
    {-2.5, 2.5, 9, 1.0, 5, {M "2", M "1", "0", "1", "2"}, 0},
    /* tiny: 2.5e-10 gives 13 > 7, 5e-10 gives 7; labels scaled by 1e-9 */
    {0.0, 3e-9, 7, 5e-10, 7, {"0.0", "0.5", "1.0", "1.5", "2.0", "2.5", "3.0"}, -9},
    /* huge: 2.5e11 gives 10 > 9, 5e11 gives 5; labels scaled by 1e12 */
    {0.0, 2.4e12, 9, 5e11, 5, {"0.0", "0.5", "1.0", "1.5", "2.0"}, 12},
    /* far from zero: 0.05 gives 15 > 8, 0.1 gives 8 */
    {1000.2, 1000.9, 8, 0.1, 8,
     {"1000.2", "1000.3", "1000.4", "1000.5", "1000.6", "1000.7", "1000.8", "1000.9"}, 0},
    /* a 2.5 step: 2 gives 6 > 5, 2.5 gives 5 */
    {0.0, 10.0, 5, 2.5, 5, {"0.0", "2.5", "5.0", "7.5", "10.0"}, 0},
    /* tenths never print as 0.30000000000000004: 0.05 gives 15 > 8, 0.1 gives 8 */
    {0.0, 0.7, 8, 0.1, 8, {"0.0", "0.1", "0.2", "0.3", "0.4", "0.5", "0.6", "0.7"}, 0},
    /* flat series 5 widened to [4.75, 5.25]: 0.05 gives 11 > 9, 0.1 gives 5 */
    {4.75, 5.25, 9, 0.1, 5, {"4.8", "4.9", "5.0", "5.1", "5.2"}, 0},
    /* kN-sized forces in N: 500 gives 11 > 9, 1000 gives 6 */
    {-250.0, 5200.0, 9, 1000.0, 6, {"0", "1000", "2000", "3000", "4000", "5000"}, 0},
    /* negative accelerations in g, crossing zero: 0.1 gives 8 > 6, 0.2 gives 4 */
    {-0.62, 0.08, 6, 0.2, 4, {M "0.6", M "0.4", M "0.2", "0.0"}, 0},
};

static void table_of_ticks(void **state)
{
    (void)state;
    char buf[64];
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        const tick_case *tc = &cases[c];
        cp_ticks t;
        cp_ticks_compute(tc->lo, tc->hi, tc->max, &t);
        assert_rel(t.step, tc->step, 1e-12);
        assert_int_equal(t.n, tc->n);
        assert_int_equal(t.exp10, tc->exp10);
        for (size_t i = 0; i < tc->n; i++)
            assert_string_equal(cp_ticks_label(&t, t.v[i], buf, sizeof buf), tc->labels[i]);
    }
}

/* Tick values are the doubles nearest their decimal values. */
static void ticks_are_exact_decimals(void **state)
{
    (void)state;
    cp_ticks t;
    cp_ticks_compute(0.0, 0.7, 8, &t);
    assert_true(t.v[3] == 0.3);
    assert_true(t.v[7] == 0.7);
    cp_ticks_compute(0.0, 0.3, 7, &t); /* step 0.05 */
    assert_rel(t.step, 0.05, 1e-12);
    assert_true(t.v[6] == 0.3);
    char buf[32];
    assert_string_equal(cp_ticks_label(&t, t.v[6], buf, sizeof buf), "0.30");
}

static void scale_text(void **state)
{
    (void)state;
    cp_ticks t;
    char buf[32];
    cp_ticks_compute(0.0, 3e-9, 7, &t);
    assert_string_equal(cp_ticks_scale_text(&t, buf, sizeof buf),
                        "\xc3\x97" "10\xe2\x81\xbb\xe2\x81\xb9"); /* ×10⁻⁹ */
    cp_ticks_compute(0.0, 2.4e12, 9, &t);
    assert_string_equal(cp_ticks_scale_text(&t, buf, sizeof buf),
                        "\xc3\x97" "10\xc2\xb9\xc2\xb2"); /* ×10¹² */
    cp_ticks_compute(0.0, 1.0, 9, &t);
    assert_string_equal(cp_ticks_scale_text(&t, buf, sizeof buf), "");
}

typedef struct lim_case {
    double dmin, dmax, margin;
    double lo, hi;
} lim_case;

static void auto_limits(void **state)
{
    (void)state;
    static const lim_case lc[] = {
        {0.0, 10.0, 0.05, -0.5, 10.5},     /* starts at zero: margin both sides */
        {2.0, 10.0, 0.05, -0.5, 10.5},     /* 2 <= half of the span 8: zero included */
        {6.0, 10.0, 0.05, 5.8, 10.2},      /* 6 > 2: zero not included */
        {-10.0, -3.0, 0.05, -10.5, 0.5},   /* negative, near zero */
        {-10.0, -8.0, 0.0, -10.0, -8.0},   /* negative, far from zero, no margin */
        {5.0, 5.0, 0.05, 4.75, 5.25},      /* flat: 5 % of the value */
        {-2.0, -2.0, 0.05, -2.1, -1.9},    /* flat negative */
        {0.0, 0.0, 0.05, -1.0, 1.0},       /* flat at zero */
        {1000.2, 1000.9, 0.0, 1000.2, 1000.9},
        {HUGE_VAL, -HUGE_VAL, 0.05, 0.0, 1.0}, /* no data */
        {(double)NAN, 1.0, 0.05, 0.0, 1.0},
    };
    for (size_t i = 0; i < sizeof lc / sizeof lc[0]; i++) {
        double lo, hi;
        cp_ticks_auto_limits(lc[i].dmin, lc[i].dmax, lc[i].margin, 1, &lo, &hi);
        assert_near(lo, lc[i].lo, 1e-12 * fmax(1.0, fabs(lc[i].lo)));
        assert_near(hi, lc[i].hi, 1e-12 * fmax(1.0, fabs(lc[i].hi)));
    }
    double lo, hi;
    cp_ticks_auto_limits(2.0, 10.0, 0.0, 0, &lo, &hi); /* near-zero rule off */
    assert_near(lo, 2.0, 0);
    assert_near(hi, 10.0, 0);
}

static void fixed_step(void **state)
{
    (void)state;
    cp_ticks t;
    char buf[32];
    cp_ticks_fixed(0.0, 0.6, 0.1, 9, &t);
    assert_int_equal(t.n, 7);
    assert_string_equal(cp_ticks_label(&t, t.v[3], buf, sizeof buf), "0.3");
    assert_string_equal(cp_ticks_label(&t, t.v[6], buf, sizeof buf), "0.6");
    cp_ticks_fixed(-1.0, 1.0, 0.25, 9, &t);
    assert_int_equal(t.n, 9);
    assert_string_equal(cp_ticks_label(&t, t.v[0], buf, sizeof buf), M "1.00");
    assert_string_equal(cp_ticks_label(&t, t.v[4], buf, sizeof buf), "0.00");
    /* A step giving more than CP_TICKS_MAX ticks falls back to the automatic rule. */
    cp_ticks_fixed(0.0, 1.0, 1e-6, 9, &t);
    assert_rel(t.step, 0.2, 1e-12);
    assert_int_equal(t.n, 6);
}

static void number_format(void **state)
{
    (void)state;
    char b[64];
    assert_string_equal(cp_plot_format_number(-0.0001, 2, b, sizeof b), "0.00");
    assert_string_equal(cp_plot_format_number(-0.0, 0, b, sizeof b), "0");
    assert_string_equal(cp_plot_format_number(0.30000000000000004, 1, b, sizeof b), "0.3");
    assert_string_equal(cp_plot_format_number(-1.26, 1, b, sizeof b), M "1.3");
    assert_string_equal(cp_plot_format_number(1234.5, 0, b, sizeof b), "1235");
    assert_string_equal(cp_plot_format_number(0.05, 3, b, sizeof b), "0.050");
    assert_string_equal(cp_plot_format_number(0.219, 3, b, sizeof b), "0.219");
    assert_string_equal(cp_plot_format_number(1e-20, 3, b, sizeof b), "0.000");
    assert_string_equal(cp_plot_format_number((double)NAN, 2, b, sizeof b), "nan");
    assert_string_equal(cp_plot_format_number(-HUGE_VAL, 2, b, sizeof b), M "inf");
    assert_string_equal(cp_plot_format_number(2.5e16, 0, b, sizeof b), "2.500e16");
}

/* "−0", "−0.00", ...: a label that must never appear. */
static int negative_zero(const char *label)
{
    if (strncmp(label, M, strlen(M)) != 0)
        return 0;
    const char *rest = label + strlen(M);
    return strspn(rest, "0.") == strlen(rest);
}

/* The rule over many ranges: 2..max ticks, inside the limits, nice steps,
 * distinct labels. Ranges from a fixed linear congruential sequence. */
static void rule_holds_over_many_ranges(void **state)
{
    (void)state;
    unsigned long long s = 12345;
    char a[64], b[64];
    for (int it = 0; it < 20000; it++) {
        s = s * 6364136223846793005ULL + 1442695040888963407ULL;
        double u1 = (double)(s >> 11) / 9007199254740992.0;
        s = s * 6364136223846793005ULL + 1442695040888963407ULL;
        double u2 = (double)(s >> 11) / 9007199254740992.0;
        s = s * 6364136223846793005ULL + 1442695040888963407ULL;
        int max = 3 + (int)((s >> 33) % 7);
        double mag = pow(10.0, -12.0 + 24.0 * u1);
        double lo = (u2 - 0.5) * 4.0 * mag, hi = lo + mag * (0.01 + u1 * u2 * 10.0);
        cp_ticks t;
        cp_ticks_compute(lo, hi, max, &t);
        assert_true(t.n >= 2);
        assert_true(t.n <= (size_t)max || t.n == 2);
        double e = floor(log10(t.step));
        double q = t.step / pow(10.0, e);
        assert_true(fabs(q - 1) < 1e-9 || fabs(q - 2) < 1e-9 || fabs(q - 2.5) < 1e-9 ||
                    fabs(q - 5) < 1e-9 || fabs(q - 10) < 1e-9);
        for (size_t i = 0; i < t.n; i++) {
            assert_true(t.v[i] >= lo - 1e-9 * t.step && t.v[i] <= hi + 1e-9 * t.step);
            if (i > 0) {
                assert_string_not_equal(cp_ticks_label(&t, t.v[i - 1], a, sizeof a),
                                        cp_ticks_label(&t, t.v[i], b, sizeof b));
                assert_false(negative_zero(b));
            }
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(table_of_ticks),
        cmocka_unit_test(ticks_are_exact_decimals),
        cmocka_unit_test(scale_text),
        cmocka_unit_test(auto_limits),
        cmocka_unit_test(fixed_step),
        cmocka_unit_test(number_format),
        cmocka_unit_test(rule_holds_over_many_ranges),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
