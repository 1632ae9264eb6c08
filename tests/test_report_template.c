/* test_report_template.c — the template language: every error names
 * file:line; placeholders expand to values converted here independently
 * (1 m/s = 3.6 km/h exactly; 1 mph = 0.44704 m/s exactly). */
#include "support/testutil.h"

#include <stdio.h>
#include <string.h>

#include "crashpulse/report.h"
#include "report/fields.h"
#include "report/template.h"

static void expect_error(const char *text, int line, const char *needle)
{
    cp_report_template *t = (cp_report_template *)1;
    cp_error err;
    cp_status st = cp_report_template_parse(text, "t.tmpl", &t, &err);
    if (st != CP_ERR_INPUT)
        fail_msg("accepted: %s", text);
    assert_null(t);
    char where[32];
    snprintf(where, sizeof where, "t.tmpl:%d:", line);
    if (strncmp(err.msg, where, strlen(where)) != 0 || !strstr(err.msg, needle))
        fail_msg("message \"%s\" lacks \"%s\" or \"%s\"", err.msg, where, needle);
}

static void errors_name_file_and_line(void **state)
{
    (void)state;
    expect_error("@section title\n@section appendix\n", 2, "unknown section \"appendix\"");
    expect_error("# c\n@section text\n\nSpeed {nonlinear.warp} here\n", 4, "nonlinear.warp");
    expect_error("@section text\n{nonlinear.dv1:kg}\n", 2, "nonlinear.dv1:kg");
    expect_error("@section text\nBrace {nonlinear.dv1\n", 2, "no closing");
    expect_error("@section text\nPage {page}\n", 2, "@header and @footer");
    expect_error("@section text\n@frobnicate\n", 2, "unknown directive @frobnicate");
    expect_error("@section text\n@heading\n", 2, "needs an argument");
    expect_error("@section text\n@inputs now\n", 2, "takes no argument");
    expect_error("@section text\n@results dv1 warp\n", 2, "unknown table row \"warp\"");
    expect_error("@section text\n@results dv1 | nonlinear guess\n", 2, "unknown column");
    expect_error("@section text\n@figure pie\n", 2, "unknown figure \"pie\"");
    expect_error("@section text\n@figure force height=5\n", 2, "expected a number");
    expect_error("@paper a5\n@section text\n", 1, "a4 or letter");
    expect_error("@section text\n@analyst late\n", 2, "before the first @section");
    expect_error("Hello\n", 1, "before the first @section");
    expect_error("@section text\n@@x\n", 2, "malformed directive");
    expect_error("@section text\n{experiment.tp}\n", 2, "has no quantity");

    cp_report_template *t;
    cp_error err;
    assert_int_equal(cp_report_template_parse("# only a comment\n", "e.tmpl", &t, &err),
                     CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "no @section"));
    assert_int_equal(cp_report_template_load("/nonexistent/x.tmpl", &t, &err), CP_ERR_IO);
}

static void shipped_templates_parse(void **state)
{
    (void)state;
    cp_report_template *t;
    cp_error err;
    assert_int_equal(cp_report_template_load(NULL, &t, &err), CP_OK);
    assert_true(t->n_sections >= 3);
    assert_int_equal(strlen(t->sha256), 64);
    cp_report_template_free(t);
    char path[4096];
    snprintf(path, sizeof path, "%s/../templates/report-summary.tmpl", cp_test_dir());
    assert_int_equal(cp_report_template_load(path, &t, &err), CP_OK);
    /* the summary template is on US Letter: 8.5 x 11 in */
    assert_near(t->page_w, 8.5 * 72, 1e-9);
    assert_near(t->page_h, 11 * 72, 1e-9);
    cp_report_template_free(t);
}

static void structure(void **state)
{
    (void)state;
    const char *text = "@analyst Jane Roe\n@paper letter\n@header {case.title} | {page} of {pages}\n"
                       "@section scenarios\n@heading {scenario.title}\nline one\nline two\\\n"
                       "line three\n\nnext paragraph\n@results\n@figure force height=200 Cap\n";
    cp_report_template *t;
    cp_error err;
    assert_int_equal(cp_report_template_parse(text, "s.tmpl", &t, &err), CP_OK);
    assert_string_equal(t->analyst, "Jane Roe");
    /* two parts: left and right */
    assert_string_equal(t->header[0], "{case.title}");
    assert_string_equal(t->header[1], "");
    assert_string_equal(t->header[2], "{page} of {pages}");
    assert_int_equal(t->n_sections, 1);
    const cp_tmpl_section *s = &t->sections[0];
    assert_int_equal(s->kind, CP_SEC_SCENARIOS);
    assert_int_equal(s->n_items, 5);
    assert_int_equal(s->items[0].kind, CP_ITEM_HEADING);
    assert_int_equal(s->items[1].kind, CP_ITEM_PARAGRAPH);
    assert_string_equal(s->items[1].text, "line one line two\nline three");
    assert_int_equal(s->items[1].line, 6);
    assert_string_equal(s->items[2].text, "next paragraph");
    /* @results without rows: the paper's Table 1 rows and five columns */
    assert_int_equal(s->items[3].n_rows, 7);
    assert_string_equal(s->items[3].rows[0]->key, "v20");
    assert_string_equal(s->items[3].rows[6]->key, "pf");
    assert_int_equal(s->items[3].n_cols, 5);
    assert_int_equal(s->items[4].figure, CP_TFIG_FORCE);
    assert_near(s->items[4].height, 200, 0);
    assert_string_equal(s->items[4].text, "Cap");
    cp_report_template_free(t);
}

static void placeholders_expand(void **state)
{
    (void)state;
    cp_analysis a;
    cp_analysis_init(&a);
    cp_case_default(&a.input);
    snprintf(a.input.title, sizeof a.input.title, "Base Δ case");
    a.nonlinear.dv1 = 0.75;
    a.nonlinear.dt = 0.1843;
    a.nonlinear.e = 0.2319;
    a.nonlinear.peak_accel1 = 2 * a.input.g;
    a.have_lin_a = 1;
    a.have_lin_b = 0;
    a.input.experiment.dv2.set = 1;
    a.input.experiment.dv2.value = -0.57;
    cp_report_meta m = {0};
    m.analyst = "J. Roe";
    m.g = a.input.g;
    cp_field_ctx ctx = {.meta = &m, .a = &a, .page = 3, .pages = 9};
    char out[512], want[512];

    cp_field_expand(&ctx, "{scenario.title} by {report.analyst}, {page} of {pages}", out,
                    sizeof out);
    assert_string_equal(out, "Base Δ case by J. Roe, 3 of 9");

    /* default units and decimals of the quantity */
    cp_field_expand(&ctx, "{nonlinear.dv1} {nonlinear.dt} {nonlinear.e} {nonlinear.peak1}", out,
                    sizeof out);
    assert_string_equal(out, "0.750 0.1843 0.232 2.000");

    /* units converted: 0.75 m/s * 3.6 = 2.7 km/h; 0.75 / 0.44704 mph */
    cp_field_expand(&ctx, "{nonlinear.dv1:km/h}|{nonlinear.dv1:mph:2}|{nonlinear.dt:ms:1}", out,
                    sizeof out);
    snprintf(want, sizeof want, "%.3f|%.2f|%.1f", 0.75 * 3.6, 0.75 / 0.44704, 0.1843 * 1000);
    assert_string_equal(out, want);

    /* measured values as given; missing ones "n/a"; braces */
    cp_field_expand(&ctx, "{experiment.dv2} {experiment.dt} {lin_b.dt} {{x}}", out, sizeof out);
    assert_string_equal(out, "-0.57 n/a n/a {x}");

    /* a struck car of 1287 kg weighs 1287 * 9.80665 N = 12.62 kN */
    cp_field_expand(&ctx, "{struck.mass} {struck.weight} {struck.mass:lb}", out, sizeof out);
    /* four significant digits in a unit the template picks */
    snprintf(want, sizeof want, "1287 %.2f %.0f", 1287 * 9.80665 / 1000, 1287 / 0.45359237);
    assert_string_equal(out, want);
    cp_analysis_free(&a);
}

static void number_format(void **state)
{
    (void)state;
    char b[64];
    assert_string_equal(cp_field_number(-0.0001, 3, b, sizeof b), "0.000");
    assert_string_equal(cp_field_number(-0.5, 2, b, sizeof b), "-0.50");
    assert_string_equal(cp_field_number(1.0 / 0.0, 2, b, sizeof b), "n/a");
    const cp_qty *dt = cp_qty_find("dt");
    assert_non_null(dt);
    assert_string_equal(cp_qty_format_measured(dt, 0.186, 9.81, b, sizeof b), "0.186");
    assert_string_equal(cp_qty_format_measured(dt, 0.2, 9.81, b, sizeof b), "0.2");
    assert_string_equal(cp_qty_format(dt, 0.186, 9.81, b, sizeof b), "0.1860");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(errors_name_file_and_line),
        cmocka_unit_test(shipped_templates_parse),
        cmocka_unit_test(structure),
        cmocka_unit_test(placeholders_expand),
        cmocka_unit_test(number_format),
    };
    return cmocka_run_group_tests_name("report_template", tests, NULL, NULL);
}
