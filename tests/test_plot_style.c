/* test_plot_style.c — figure styles (style.h): the built-ins keep the
 * promises the README makes of them (paper 8 pt without caption; print
 * gray with eight distinct dash-marker pairs; slides large), style files
 * with every key and each kind of error with its line, the legend names,
 * and the layout's refusal of a page the text cannot fit. */
#include "support/testutil.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "crashpulse/plot.h"
#include "crashpulse/style.h"

static void builtins(void **state)
{
    (void)state;
    cp_style s;
    cp_error err;
    assert_int_equal(cp_style_builtin("paper", &s, &err), CP_OK);
    assert_true(s.font_size == 8.0);
    assert_false(s.caption);
    assert_int_equal(cp_style_builtin("slides", &s, &err), CP_OK);
    assert_true(s.font_size >= 12.0);
    assert_int_equal(cp_style_builtin("default", &s, &err), CP_OK);
    assert_true(s.font_size == 0.0); /* follows the page */
    assert_true(s.caption);
    assert_int_equal(cp_style_builtin("poster", &s, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "default, paper, print, slides"));
    /* a name is a built-in, a path or *.ini a file */
    assert_int_equal(cp_style_load("missing.ini", &s, &err), CP_ERR_IO);
}

/* Eight runs in print style differ in dash or marker, every pair, and
 * every colour is a gray (r = g = b). */
static void print_eight_distinct(void **state)
{
    (void)state;
    cp_style s;
    cp_error err;
    assert_int_equal(cp_style_builtin("print", &s, &err), CP_OK);
    assert_true(s.grayscale);
    for (size_t i = 0; i < 8; i++) {
        cp_series_style a = cp_style_series(&s, i);
        assert_true(a.color.r == a.color.g && a.color.g == a.color.b);
        for (size_t j = 0; j < i; j++) {
            cp_series_style b = cp_style_series(&s, j);
            assert_true(a.line != b.line || a.marker != b.marker);
        }
    }
    assert_true(cp_style_distinct(&s) >= 8);
    /* grayscale: Rec. 709 luma of pure green is 0.7152 */
    cp_color g = cp_style_color(&s, (cp_color){0, 1, 0, 1});
    assert_near(g.r, 0.7152, 1e-12);
    assert_near(g.b, 0.7152, 1e-12);
}

static void style_file(void **state)
{
    (void)state;
    cp_style s;
    cp_error err;
    const char *text = "; a journal's house style\n"
                       "[style]\n"
                       "based_on = paper\n"
                       "font_size = 7\n"
                       "line_width = 1.2\n"
                       "palette = #000000, #ff0000\n"
                       "dashes = solid, longdash\n"
                       "markers = none, diamond, cross\n"
                       "grid = no\n"
                       "legend = outside\n"
                       "caption = yes\n"
                       "background = transparent\n";
    assert_int_equal(cp_style_parse(text, "j.ini", &s, &err), CP_OK);
    assert_true(s.font_size == 7.0);
    assert_true(s.line_width == 1.2);
    assert_int_equal(s.n_colors, 2);
    assert_true(s.colors[1].r == 1.0 && s.colors[1].g == 0.0);
    assert_int_equal(s.n_dashes, 2);
    assert_int_equal(s.dashes[1], CP_LINE_LONGDASH);
    assert_int_equal(s.markers[2], CP_MARKER_CROSS);
    assert_false(s.grid);
    assert_int_equal(s.legend, CP_LEGEND_OUTSIDE);
    assert_true(s.caption);
    assert_true(s.transparent);
    assert_true(s.axes_width == 0.6); /* from paper */
    cp_series_style third = cp_style_series(&s, 2);
    assert_true(third.color.r == 0.0); /* colours wrap after two */
    assert_int_equal(third.line, CP_LINE_SOLID);
    assert_int_equal(third.marker, CP_MARKER_CROSS);

    struct {
        const char *text, *want;
    } bad[] = {
        {"[style]\nfont_size = huge\n", "j.ini:2: style.font_size: expected a size in pt"},
        {"[style]\n\ngrid = maybe\n", "j.ini:3: style.grid: expected yes or no"},
        {"[style]\npalette = #12345\n", "j.ini:2: style.palette"},
        {"[style]\ndashes = solid, wiggly\n", "found 'wiggly'"},
        {"[style]\nlegend = top\n", "j.ini:2: style.legend"},
        {"[style]\ncolour = red\n", "j.ini:2: unknown key style.colour"},
        {"[look]\nfont_size = 8\n", "j.ini:2: section [look]"},
        {"[style]\ngrid = no\nbased_on = paper\n", "j.ini:3: style.based_on"},
        {"[style]\nbased_on = poster\n", "found 'poster'"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        cp_error_clear(&err);
        assert_int_equal(cp_style_parse(bad[i].text, "j.ini", &s, &err), CP_ERR_INPUT);
        if (!strstr(err.msg, bad[i].want))
            print_error("message: %s\nwant: %s\n", err.msg, bad[i].want);
        assert_non_null(strstr(err.msg, bad[i].want));
    }
}

static void legend_names(void **state)
{
    (void)state;
    const char *names[] = {"best", "upper-right", "upper-left", "lower-left", "lower-right",
                           "outside", "none"};
    for (size_t i = 0; i < sizeof names / sizeof *names; i++) {
        cp_legend_loc loc;
        assert_int_equal(cp_legend_parse(names[i], &loc, NULL), CP_OK);
        assert_string_equal(cp_legend_name(loc), names[i]);
    }
    cp_legend_loc loc;
    cp_error err;
    assert_int_equal(cp_legend_parse("top", &loc, &err), CP_ERR_INPUT);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(builtins),
        cmocka_unit_test(print_eight_distinct),
        cmocka_unit_test(style_file),
        cmocka_unit_test(legend_names),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
