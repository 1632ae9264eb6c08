/* test_report_pdf.c — the report end to end, through the crashpulse
 * binary: it builds; qpdf, pdfinfo, pdffonts, pdfimages and pdftotext read
 * it without a word on standard error (tests/support: cp_test_tool); its
 * text holds each scenario's title and the Table 1 values the engine
 * computes (run here with cp_analyze, formatted here); its bytes repeat
 * under one SOURCE_DATE_EPOCH; a page matches a reviewed baseline image;
 * faults leave earlier reports alone. Commands are built from fixed text
 * and paths chosen by this test only. */
#include "support/testutil.h"
#include "support/imagecmp.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include "crashpulse/analysis.h"
#include "crashpulse/caseio.h"
#include "crashpulse/fileio.h"

static char tmpdir[256];
static char pdf[512]; /* the default report, built once */
static char *text;    /* its pdftotext -layout output */
static char *text_err; /* and what pdftotext wrote to standard error */



static char *case_path(char *buf, size_t n)
{
    return cp_data_path(buf, n, "templates", "brach2003.ini");
}

static int setup(void **state)
{
    (void)state;
    snprintf(tmpdir, sizeof tmpdir, "/tmp/cp_test_report_XXXXXX");
    if (!mkdtemp(tmpdir))
        return -1;
    snprintf(pdf, sizeof pdf, "%s/brach2003.pdf", tmpdir);
    char cmd[2048], ini[CP_PATH_MAX];
    snprintf(cmd, sizeof cmd, "SOURCE_DATE_EPOCH=1700000000 '%s' report '%s' -o '%s' 2>&1",
             cp_test_bin(), case_path(ini, sizeof ini), pdf);
    int rc;
    char *out = cp_test_run(cmd, &rc);
    if (rc != 0) {
        fprintf(stderr, "report failed (%d): %s\n", rc, out);
        free(out);
        return -1;
    }
    free(out);
    snprintf(cmd, sizeof cmd, "pdftotext -layout '%s' -", pdf);
    text = cp_test_run_split(cmd, &rc, &text_err);
    return rc == 0 ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    free(text);
    free(text_err);
    char cmd[512];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
    return system(cmd) == 0 ? 0 : -1;
}

static void qpdf_check(void **state)
{
    (void)state;
    char cmd[1024];
    snprintf(cmd, sizeof cmd, "qpdf --check '%s'", pdf);
    char *out = cp_test_tool(cmd);
    assert_non_null(strstr(out, "No syntax or stream encoding errors"));
    free(out);
}

/* The helper the checks below rely on keeps standard error apart. */
static void stderr_is_captured(void **state)
{
    (void)state;
    int rc;
    char *err_text;
    char *out = cp_test_run_split("printf 'out\\n'; printf 'Syntax Warning: x\\n' >&2; exit 3",
                                  &rc, &err_text);
    assert_int_equal(rc, 3);
    assert_string_equal(out, "out\n");
    assert_string_equal(err_text, "Syntax Warning: x\n");
    free(out);
    free(err_text);
    out = cp_test_run_split("printf 'quiet'", &rc, &err_text);
    assert_int_equal(rc, 0);
    assert_string_equal(out, "quiet");
    assert_string_equal(err_text, "");
    free(out);
    free(err_text);
}

/* Readers say nothing while reading the report: no warning on standard
 * error from pdftotext (the run in setup and a plain one), pdffonts,
 * pdfinfo or qpdf (libharu's own ToUnicode maps made poppler warn ~78
 * times, "Invalid 'begincidrange' operator in ToUnicode CMap"). */
static void readers_print_no_warning(void **state)
{
    (void)state;
    if (text_err[0] != '\0') {
        print_error("pdftotext -layout %s wrote to standard error:\n%s", pdf, text_err);
        fail();
    }
    static const char *const tools[] = {"pdftotext", "pdffonts", "pdfinfo", "qpdf --check"};
    for (size_t i = 0; i < sizeof tools / sizeof tools[0]; i++) {
        char cmd[1024];
        snprintf(cmd, sizeof cmd, "%s '%s'%s", tools[i], pdf, i == 0 ? " -" : "");
        free(cp_test_tool(cmd));
    }
}

static void info_fonts_images(void **state)
{
    (void)state;
    char cmd[1024], ini[CP_PATH_MAX];
    cp_caseset cs;
    cp_error err;
    assert_int_equal(cp_caseset_load(&cs, case_path(ini, sizeof ini), NULL, 0, &err), CP_OK);

    snprintf(cmd, sizeof cmd, "pdfinfo '%s'", pdf);
    char *out = cp_test_tool(cmd);
    /* title from the template: the case file's own title */
    assert_true(cs.cases[0].case_title[0] != '\0');
    assert_non_null(strstr(out, cs.cases[0].case_title));
    assert_non_null(strstr(out, "Creator:         crashpulse " CP_VERSION));
    assert_non_null(strstr(out, "Author:"));
    assert_non_null(strstr(out, "Subject:"));
    /* SOURCE_DATE_EPOCH 1700000000 = 2023-11-14 22:13:20 UTC */
    assert_non_null(strstr(out, "Nov 14 22:13:20 2023"));
    const char *pg = strstr(out, "Pages:");
    assert_non_null(pg);
    long pages = strtol(pg + 6, NULL, 10);
    /* title page, at least one page per scenario, and the summary */
    assert_true(pages >= (long)cs.n + 2);
    free(out);

    /* "n of N" on the last page */
    char last[64];
    snprintf(last, sizeof last, "%ld of %ld", pages, pages);
    assert_non_null(strstr(text, last));
    assert_non_null(strstr(text, "1 of "));

    /* every font embedded, with libharu's Identity-H encoding */
    assert_true(cp_test_pdf_fonts(pdf, NULL, "Identity-H") >= 3);

    snprintf(cmd, sizeof cmd, "pdfimages -list '%s'", pdf);
    out = cp_test_tool(cmd);
    int lines = 0;
    for (char *p = out; *p; p++)
        lines += *p == '\n';
    assert_int_equal(lines, 2); /* the two header lines: no raster image at all */
    free(out);

    /* bookmarks: every scenario title and the summary */
    snprintf(cmd, sizeof cmd, "qpdf --json --json-key=outlines '%s'", pdf);
    out = cp_test_tool(cmd);
    for (size_t i = 0; i < cs.n; i++)
        assert_non_null(strstr(out, cs.cases[i].title));
    assert_non_null(strstr(out, "Summary across scenarios"));
    free(out);
    cp_caseset_free(&cs);
}

/* Find the line of text, after from, that starts (after spaces) with label. */
static const char *row(const char *from, const char *label, char *line, size_t n)
{
    const char *p = from;
    while ((p = strstr(p, label)) != NULL) {
        const char *bol = p;
        while (bol > text && bol[-1] != '\n')
            bol--;
        int only_space = 1;
        for (const char *q = bol; q < p; q++)
            if (*q != ' ')
                only_space = 0;
        if (only_space) {
            const char *eol = strchr(p, '\n');
            size_t len = eol ? (size_t)(eol - p) : strlen(p);
            if (len >= n)
                len = n - 1;
            memcpy(line, p, len);
            line[len] = '\0';
            return line;
        }
        p++;
    }
    return NULL;
}

/* The numbers of a table row, in order. */
static int numbers(const char *line, double *v, int max)
{
    int k = 0;
    const char *p = line;
    while (*p && k < max) {
        if ((*p == '-' && p[1] >= '0' && p[1] <= '9') || (*p >= '0' && *p <= '9')) {
            char *end;
            v[k++] = strtod(p, &end);
            p = end;
        } else {
            p++;
        }
    }
    return k;
}

static void has_token(const char *line, const char *tok)
{
    if (!strstr(line, tok))
        fail_msg("row \"%s\" lacks \"%s\"", line, tok);
}

/* Each scenario's title and its Table 1 rows as cp_analyze computes them,
 * and the experiment column as the case file gives it. */
static void table1_values(void **state)
{
    (void)state;
    char ini[CP_PATH_MAX], line[1024], want[64];
    cp_caseset cs;
    cp_error err;
    cp_solver *s;
    assert_int_equal(cp_caseset_load(&cs, case_path(ini, sizeof ini), NULL, 0, &err), CP_OK);
    assert_int_equal(cp_solver_new(&s, &err), CP_OK);
    const char *pos = text;
    for (size_t i = 0; i < cs.n; i++) {
        const cp_case *c = &cs.cases[i];
        cp_analysis an;
        cp_analysis_init(&an);
        assert_int_equal(cp_analyze(s, c, CP_SIM_HISTORY, &an, &err), CP_OK);
        const char *title = strstr(pos, c->title);
        if (!title)
            fail_msg("scenario title \"%s\" not found in order", c->title);
        /* the results table of this scenario follows its inputs */
        const char *res = strstr(title, "Results (layout");
        assert_non_null(res);

        /* Δt row: [experiment] nonlinear linA linB momentum */
        assert_non_null(row(res, "Δt, s", line, sizeof line));
        double v[8];
        int k = numbers(line, v, 8);
        int has_exp = c->experiment.dt.set;
        assert_int_equal(k, (has_exp ? 5 : 4) - !an.have_lin_a - !an.have_lin_b);
        if (has_exp) {
            snprintf(want, sizeof want, "%g", c->experiment.dt.value);
            has_token(line, want);
            assert_near(v[0], c->experiment.dt.value, 0);
        }
        snprintf(want, sizeof want, "%.4f", an.nonlinear.dt);
        has_token(line, want);
        assert_near(v[has_exp], an.nonlinear.dt, 0.00005);
        if (an.have_lin_a) {
            snprintf(want, sizeof want, "%.4f", an.lin_a.run.dt);
            has_token(line, want);
        }
        snprintf(want, sizeof want, "%.4f", an.momentum.dt);
        has_token(line, want);

        assert_non_null(row(res, "e  ", line, sizeof line));
        snprintf(want, sizeof want, "%.3f", an.nonlinear.e);
        has_token(line, want);
        if (c->experiment.e.set) {
            snprintf(want, sizeof want, "%g", c->experiment.e.value);
            has_token(line, want);
        }

        assert_non_null(row(res, "Δv₁, m/s", line, sizeof line));
        snprintf(want, sizeof want, "%.3f", an.nonlinear.dv1);
        /* "-0.000" is printed "0.000" */
        if (fabs(an.nonlinear.dv1) < 0.0005)
            snprintf(want, sizeof want, "0.000");
        has_token(line, want);
        if (c->experiment.dv1.set) {
            snprintf(want, sizeof want, "%g", c->experiment.dv1.value);
            has_token(line, want);
        }
        assert_non_null(row(res, "Δv₂, m/s", line, sizeof line));
        snprintf(want, sizeof want, "%.3f", an.nonlinear.dv2);
        has_token(line, want);
        snprintf(want, sizeof want, "%.3f", an.momentum.dv2);
        has_token(line, want);
        if (c->experiment.dv2.set) {
            snprintf(want, sizeof want, "%g", c->experiment.dv2.value);
            has_token(line, want);
        }
        assert_non_null(row(res, "P_f, N·s", line, sizeof line));
        snprintf(want, sizeof want, "%.0f", an.nonlinear.pf1 + an.nonlinear.pf2);
        has_token(line, want);

        /* peak acceleration of the struck car in g, with the case's g */
        assert_non_null(row(res, "peak accel. struck car, g", line, sizeof line));
        snprintf(want, sizeof want, "%.3f", an.nonlinear.peak_accel1 / c->g);
        has_token(line, want);
        pos = res;
        cp_analysis_free(&an);
    }
    assert_non_null(strstr(pos, "Summary across scenarios"));
    cp_solver_free(s);
    cp_caseset_free(&cs);
}

static void reproducible(void **state)
{
    (void)state;
    char cmd[2048], again[512], ini[CP_PATH_MAX];
    snprintf(again, sizeof again, "%s/again.pdf", tmpdir);
    snprintf(cmd, sizeof cmd, "SOURCE_DATE_EPOCH=1700000000 '%s' report '%s' -o '%s' 2>&1",
             cp_test_bin(), case_path(ini, sizeof ini), again);
    int rc;
    free(cp_test_run(cmd, &rc));
    assert_int_equal(rc, 0);
    cp_test_assert_same_bytes(pdf, again);
}

/* The scenario page of the baseline: a template written here so that
 * nothing on the page depends on the revision or the date. */
static const char page_template[] =
    "@analyst A. Tester\n@firm Baseline Lab\n@paper a4\n"
    "@header {case.title} | | {report.firm}\n@footer {report.analyst} | | {page} of {pages}\n"
    "@section scenarios\n@heading {scenario.title}\n"
    "Closing speed {closing_speed} m/s ({closing_speed:km/h} km/h).\n"
    "@inputs\n@results v20 dv2 v10 dv1 dt e pf\n";

/* 16 x 16 px blocks at 80 dpi (about 5 x 5 mm of the page), each within
 * RMS 4 of the baseline, and the whole page within its former limit of
 * RMS 2 (0-255 scale). */
#define PAGE_TOL ((cp_image_tol){16, 4.0, 2.0})

/* Write template text to tmpdir/<name>.tmpl, report the nobrake scenario
 * with it (and extra, fixed options), rasterise page 1 at 80 dpi into
 * png (tmpdir/<name>.png). */
static void render_page(const char *name, const char *template_text, const char *extra,
                        char *png, size_t png_n)
{
    char tmpl[512], out[512], cmd[4096], ini[CP_PATH_MAX], stem[512];
    snprintf(tmpl, sizeof tmpl, "%s/%s.tmpl", tmpdir, name);
    FILE *f = fopen(tmpl, "w");
    assert_non_null(f);
    fputs(template_text, f);
    assert_int_equal(fclose(f), 0);
    snprintf(out, sizeof out, "%s/%s.pdf", tmpdir, name);
    snprintf(cmd, sizeof cmd,
             "SOURCE_DATE_EPOCH=0 '%s' report '%s' --scenario nobrake --template '%s' %s "
             "-o '%s' 2>&1",
             cp_test_bin(), case_path(ini, sizeof ini), tmpl, extra, out);
    int rc;
    char *msg = cp_test_run(cmd, &rc);
    if (rc != 0)
        fail_msg("report failed: %s", msg);
    free(msg);
    snprintf(stem, sizeof stem, "%s/%s", tmpdir, name);
    snprintf(cmd, sizeof cmd, "pdftoppm -r 80 -png -f 1 -l 1 -singlefile '%s' '%s'", out, stem);
    free(cp_test_tool(cmd));
    snprintf(png, png_n, "%s.png", stem);
}

/* The scenario page against tests/baselines/report-scenario-page.png
 * (CP_UPDATE_BASELINES=1 rewrites it: tests/support/imagecmp.h). */
static void baseline_page(void **state)
{
    (void)state;
    char png[600], base[1024];
    render_page("page", page_template, "", png, sizeof png);
    snprintf(base, sizeof base, "%s/baselines/report-scenario-page.png", cp_test_dir());
    cp_test_assert_image_matches(png, base, "report-scenario-page", PAGE_TOL);
}

/* The comparison sees what a whole-page RMS of 2 let through: the
 * stiffness 73 -> 74 kN/m (page RMS about 2.4) and a one-letter change of
 * the firm in the running header; the same inputs rendered again match. */
static void baseline_comparison_is_sensitive(void **state)
{
    (void)state;
    char a[600], again[600], stiff[600], head[600], msg[512];
    render_page("sens-a", page_template, "", a, sizeof a);
    render_page("sens-again", page_template, "", again, sizeof again);
    render_page("sens-k74", page_template, "--set 'contact.k=74 kN/m'", stiff, sizeof stiff);
    char changed[sizeof page_template];
    snprintf(changed, sizeof changed, "%s", page_template);
    char *firm = strstr(changed, "@firm Baseline Lab");
    assert_non_null(firm);
    firm[strlen("@firm Baseline La")] = 'p'; /* "Baseline Lap" */
    render_page("sens-header", changed, "", head, sizeof head);

    cp_image ia, iagain, istiff, ihead;
    assert_int_equal(cp_image_load_png(a, &ia), 0);
    assert_int_equal(cp_image_load_png(again, &iagain), 0);
    assert_int_equal(cp_image_load_png(stiff, &istiff), 0);
    assert_int_equal(cp_image_load_png(head, &ihead), 0);
    cp_image_diff d;
    int same = cp_image_compare(&iagain, &ia, PAGE_TOL, &d);
    print_message("same inputs: %s\n", cp_image_describe(&d, PAGE_TOL, msg, sizeof msg));
    assert_true(same);
    int k_match = cp_image_compare(&istiff, &ia, PAGE_TOL, &d);
    print_message("k = 74 kN/m: %s\n", cp_image_describe(&d, PAGE_TOL, msg, sizeof msg));
    assert_false(k_match);
    int h_match = cp_image_compare(&ihead, &ia, PAGE_TOL, &d);
    print_message("header: %s\n", cp_image_describe(&d, PAGE_TOL, msg, sizeof msg));
    assert_false(h_match);
    cp_image_free(&ia);
    cp_image_free(&iagain);
    cp_image_free(&istiff);
    cp_image_free(&ihead);
}

/* Faults: the error is reported (exit 2) and the earlier report stays. */
static void faults_leave_reports_alone(void **state)
{
    (void)state;
    char cmd[2048], ini[CP_PATH_MAX], bad[512];
    int rc;
    size_t n0, n1;
    char *before = (char *)cp_test_slurp(pdf, &n0);
    assert_non_null(before);
    case_path(ini, sizeof ini);

    /* a broken template: the message names file:line, the report stays */
    snprintf(bad, sizeof bad, "%s/bad.tmpl", tmpdir);
    FILE *f = fopen(bad, "w");
    assert_non_null(f);
    fputs("# broken\n@section scenarios\n@figure spaghetti\n", f);
    fclose(f);
    snprintf(cmd, sizeof cmd, "'%s' report '%s' --template '%s' -o '%s' 2>&1", cp_test_bin(), ini,
             bad, pdf);
    char *out = cp_test_run(cmd, &rc);
    assert_int_equal(rc, 2);
    char where[600];
    snprintf(where, sizeof where, "%s:3:", bad);
    if (!strstr(out, where) || !strstr(out, "spaghetti"))
        fail_msg("message lacks %s: %s", where, out);
    free(out);

    /* an unknown placeholder, an unknown section */
    f = fopen(bad, "w");
    fputs("@section text\nSpeed {nonlinear.warp}\n", f);
    fclose(f);
    out = cp_test_run(cmd, &rc);
    assert_int_equal(rc, 2);
    snprintf(where, sizeof where, "%s:2:", bad);
    assert_non_null(strstr(out, where));
    assert_non_null(strstr(out, "nonlinear.warp"));
    free(out);
    f = fopen(bad, "w");
    fputs("@section appendix\n", f);
    fclose(f);
    out = cp_test_run(cmd, &rc);
    assert_int_equal(rc, 2);
    assert_non_null(strstr(out, "unknown section"));
    free(out);

    /* a directory that cannot be written (as root too: /proc) */
    snprintf(cmd, sizeof cmd, "'%s' report '%s' -o /proc/crashpulse-report.pdf 2>&1",
             cp_test_bin(), ini);
    out = cp_test_run(cmd, &rc);
    assert_int_equal(rc, 2);
    assert_non_null(strstr(out, "/proc"));
    free(out);
    snprintf(cmd, sizeof cmd, "'%s' report '%s' -o '%s/no/such/dir/r.pdf' 2>&1", cp_test_bin(),
             ini, tmpdir);
    out = cp_test_run(cmd, &rc);
    assert_int_equal(rc, 2);
    assert_non_null(strstr(out, "does not exist"));
    free(out);

    /* a full disk: /dev/full is written through and stays a device */
    snprintf(cmd, sizeof cmd, "'%s' report '%s' -o /dev/full 2>&1", cp_test_bin(), ini);
    out = cp_test_run(cmd, &rc);
    assert_int_equal(rc, 2);
    assert_non_null(strstr(out, "No space left on device"));
    free(out);
    struct stat st;
    assert_int_equal(stat("/dev/full", &st), 0);
    assert_true(S_ISCHR(st.st_mode));

    /* a bad case file: no report either */
    snprintf(cmd, sizeof cmd, "'%s' report '%s/missing.ini' -o '%s' 2>&1", cp_test_bin(), tmpdir,
             pdf);
    out = cp_test_run(cmd, &rc);
    assert_int_equal(rc, 2);
    free(out);

    char *after = (char *)cp_test_slurp(pdf, &n1);
    assert_non_null(after);
    assert_int_equal(n0, n1);
    assert_memory_equal(before, after, n0);
    free(before);
    free(after);
    /* and no temporary file was left behind */
    snprintf(cmd, sizeof cmd, "ls -A '%s' | grep -c '^\\.' ", tmpdir);
    out = cp_test_run(cmd, &rc);
    assert_int_equal(atoi(out), 0);
    free(out);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(qpdf_check),
        cmocka_unit_test(stderr_is_captured),
        cmocka_unit_test(readers_print_no_warning),
        cmocka_unit_test(info_fonts_images),
        cmocka_unit_test(table1_values),
        cmocka_unit_test(reproducible),
        cmocka_unit_test(baseline_page),
        cmocka_unit_test(baseline_comparison_is_sensitive),
        cmocka_unit_test(faults_leave_reports_alone),
    };
    return cmocka_run_group_tests_name("report_pdf", tests, setup, teardown);
}
