/* test_report_signable.c — what a report an expert signs must say: the
 * struck car's peak speed change under braking, warnings instead of
 * silence, no solver text, the overrides and the inputs as run, who signs
 * (or an obvious draft), and any number of scenarios. Each report is read
 * back with pdftotext; the expected numbers come from cp_analyze of the
 * same case, run here. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "crashpulse/analysis.h"
#include "crashpulse/caseio.h"
#include "support/enginetest.h"
#include "support/testutil.h"

static char tmpdir[256];

/* A user's own case in US units: the struck sedan braked at 0.6, struck by
 * a pickup at 6 mph. */
static const char *const us_case =
    "title = Pickup into sedan, struck at 6 mph\n"
    "[case]\nname = us-braked\ntitle = Sedan braked, struck at 6 mph\n"
    "notes = Statement of the sedan's driver: foot on the brake.\n"
    "[struck]\nname = Sedan\nweight = 3200 lbs\nspeed = 0 mph\nbrake = 0.6\n"
    "[striking]\nname = Pickup\nweight = 4100 lbs\nspeed = 6 MPH\n"
    "[contact]\nk = 5000 lbs/ft\ncd = 2000 lbf-sec/ft^2\na = 1\nb = 1\nc = 1\nd = 3\n";

static int setup(void **state)
{
    (void)state;
    snprintf(tmpdir, sizeof tmpdir, "/tmp/cp_test_signable_XXXXXX");
    if (!mkdtemp(tmpdir))
        return -1;
    char p[512];
    snprintf(p, sizeof p, "%s/us.ini", tmpdir);
    FILE *f = fopen(p, "w");
    if (!f)
        return -1;
    fputs(us_case, f);
    fclose(f);
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[512];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
    free(cp_test_run(cmd, NULL));
    return 0;
}

/* Run `crashpulse report ARGS -o tmpdir/NAME.pdf`, assert exit 0, return
 * the PDF's text (pdftotext -layout would break sentences; raw order is
 * kept with line breaks joined). */
static char *report_text_mode(const char *name, const char *args, int layout)
{
    char cmd[4096], pdf[512];
    snprintf(pdf, sizeof pdf, "%s/%s.pdf", tmpdir, name);
    snprintf(cmd, sizeof cmd, "SOURCE_DATE_EPOCH=1700000000 '%s' report %s -o '%s' 2>&1",
             cp_test_bin(), args, pdf);
    int rc;
    char *out = cp_test_run(cmd, &rc);
    if (rc != 0)
        fail_msg("report %s: exit %d: %s", args, rc, out ? out : "");
    free(out);
    snprintf(cmd, sizeof cmd, "pdftotext -enc UTF-8 %s '%s' - | tr '\\n' ' '",
             layout ? "-layout" : "", pdf);
    char *text = cp_test_run(cmd, &rc);
    assert_int_equal(rc, 0);
    assert_non_null(text);
    return text;
}

static char *report_text(const char *name, const char *args)
{
    return report_text_mode(name, args, 0);
}

static void analyze_file(const char *path, const char *const *sets, size_t n_sets,
                         cp_analysis *a)
{
    cp_caseset cs;
    cp_error err;
    if (cp_caseset_load(&cs, path, sets, n_sets, &err) != CP_OK)
        fail_msg("%s", err.msg);
    cp_solver *s = cp_test_solver();
    cp_analysis_init(a);
    if (cp_analyze(s, &cs.cases[0], 0, a, &err) != CP_OK)
        fail_msg("%s", err.msg);
    cp_solver_free(s);
    cp_caseset_free(&cs);
}

static void assert_has(const char *text, const char *want)
{
    if (!strstr(text, want))
        fail_msg("the report does not say \"%s\"", want);
}

static void braked_us_case(void **state)
{
    (void)state;
    char ini[512], args[1024], want[256];
    snprintf(ini, sizeof ini, "%s/us.ini", tmpdir);
    cp_analysis a;
    analyze_file(ini, NULL, 0, &a);
    assert_true(a.nonlinear.dv1_peak > 1.0);
    assert_rel(a.nonlinear.dv1, 0.0, 0.0);
    snprintf(args, sizeof args, "'%s'", ini);
    char *t = report_text("us", args);
    /* the summary sentence gives the peak, not the 0 at the end of contact */
    snprintf(want, sizeof want, "peak speed change of the struck car of %.3f m/s",
             a.nonlinear.dv1_peak);
    assert_has(t, want);
    assert_has(t, "Warnings:");
    assert_has(t, "reached a speed change of");
    if (a.lin_b_implausible)
        assert_has(t, "linear B*");
    /* the case's notes, the draft placeholders, and no solver text */
    assert_has(t, "foot on the brake");
    assert_has(t, "[analyst name]");
    assert_has(t, "DRAFT");
    assert_null(strstr(t, "ARK"));
    assert_null(strstr(t, "ARK_"));
    assert_null(strstr(t, "arkStop"));
    /* no [paper] values: no paper column and no comparison */
    assert_null(strstr(t, "paper, curve B"));
    assert_null(strstr(t, "against the paper"));
    /* court-report sections */
    assert_has(t, "Assumptions and limitations");
    assert_has(t, "References");
    assert_has(t, "Table 1.");
    assert_has(t, "Figure 1.");
    free(t);
    cp_analysis_free(&a);
}

static void overrides_are_listed(void **state)
{
    (void)state;
    char ini[512], args[1024];
    snprintf(ini, sizeof ini, "%s/us.ini", tmpdir);
    snprintf(args, sizeof args, "'%s' --set 'striking.speed=9 mph' --analyst 'J. Roe' "
             "--credentials P.E. --firm 'Roe Engineering' --case-number 2026-117", ini);
    char *t = report_text("over", args);
    assert_has(t, "striking.speed = 9 mph (replaced 6 MPH)");
    assert_has(t, "(inputs overridden)");
    assert_has(t, "--set 'striking.speed=9 mph'");
    assert_has(t, "J. Roe, P.E.");
    assert_has(t, "Roe Engineering");
    assert_has(t, "2026-117");
    assert_null(strstr(t, "[analyst name]"));
    assert_null(strstr(t, "DRAFT"));
    /* the results are for 9 mph: the closing speed printed in the text */
    cp_analysis a;
    const char *sets[] = {"striking.speed=9 mph"};
    analyze_file(ini, sets, 1, &a);
    char want[128];
    snprintf(want, sizeof want, "contact duration of %.4f s", a.nonlinear.dt);
    assert_has(t, want);
    free(t);
    cp_analysis_free(&a);
}

/* A scenario whose title states an input (f1 = 0.35) run with that input
 * overridden: every place the title appears — the section heading, the
 * running header (shortened to fit, the mark kept whole), the figure
 * captions, the summary table — says "(overridden)". */
static void overridden_title_marked_everywhere(void **state)
{
    (void)state;
    static const char title[] =
        "braked at 6 mph, f1 = 0.35, the driver's foot firmly on the brake pedal";
    char ini[512], args[1024];
    snprintf(ini, sizeof ini, "%s/six.ini", tmpdir);
    FILE *f = fopen(ini, "w");
    assert_non_null(f);
    fprintf(f,
            "title = Six mph rear impact\n[case]\nname = base\ntitle = Struck at 6 mph\n"
            "[struck]\nweight = 3200 lbs\nspeed = 0\n[striking]\nweight = 4100 lbs\n"
            "speed = 6 mph\n[contact]\nk = 73 kN/m\ncd = 96 kN*s/m^2\nd = 3\n"
            "[scenario braked]\ntitle = %s\nstruck.brake = 0.35\n",
            title);
    assert_int_equal(fclose(f), 0);
    snprintf(args, sizeof args, "'%s' --scenario braked --set braked:struck.brake=0.5", ini);
    char *t = report_text("six", args);
    /* the title's first words, which survive any shortening */
    const char *stem = "braked at 6 mph, f1 = 0.35";
    size_t seen = 0, shortened = 0;
    for (const char *p = strstr(t, stem); p; p = strstr(p + 1, stem)) {
        const char *mark = strstr(p, "(overridden)");
        if (!mark || (size_t)(mark - p) > strlen(title) + 8)
            fail_msg("title without its mark: \"%.120s\"", p);
        /* between the title and the mark: the rest of the title, or an
         * ellipsis where the running header shortened it */
        char between[256];
        snprintf(between, sizeof between, "%.*s", (int)(mark - p), p);
        if (strstr(between, "…"))
            shortened++;
        else if (!strstr(between, title))
            fail_msg("unexpected text between the title and its mark: \"%s\"", between);
        seen++;
    }
    /* heading, four figure captions, the summary table, and running headers */
    assert_true(seen >= 7);
    assert_true(shortened >= 1);
    free(t);
}

/* The SHA-256 of the inputs as run: the same for the same inputs written
 * in other units, different for another input; the file's hash follows the
 * bytes. */
static char *sha_of(const char *text, const char *label)
{
    const char *p = strstr(text, label);
    assert_non_null(p);
    p += strlen(label);
    while (*p == ' ')
        p++;
    char *out = calloc(65, 1);
    assert_non_null(out);
    memcpy(out, p, 64);
    return out;
}

static void inputs_hash_follows_the_inputs(void **state)
{
    (void)state;
    /* 73 kN/m and 73000 N/m are the same number exactly (73 x 1000) */
    static const char *const ks[3] = {"73 kN/m", "73000 N/m", "74 kN/m"};
    char *file_sha[3], *run_sha[3];
    for (int k = 0; k < 3; k++) {
        char ini[512], args[600], name[16];
        snprintf(ini, sizeof ini, "%s/h%d.ini", tmpdir, k);
        FILE *f = fopen(ini, "w");
        assert_non_null(f);
        fprintf(f, "[struck]\nmass = 1287 kg\nspeed = 0\n[striking]\nmass = 1637 kg\n"
                   "speed = 1.08 m/s\n[contact]\nk = %s\ncd = 96 kN*s/m^2\nd = 3\n",
                ks[k]);
        fclose(f);
        snprintf(args, sizeof args, "'%s'", ini);
        snprintf(name, sizeof name, "h%d", k);
        char *t = report_text_mode(name, args, 1);
        file_sha[k] = sha_of(t, "Case file SHA-256");
        run_sha[k] = sha_of(t, "Inputs as run, SHA-256");
        free(t);
    }
    assert_string_not_equal(file_sha[0], file_sha[1]);
    assert_string_equal(run_sha[0], run_sha[1]);
    assert_string_not_equal(run_sha[0], run_sha[2]);
    for (int k = 0; k < 3; k++) {
        free(file_sha[k]);
        free(run_sha[k]);
    }
}

/* The default case and template are named by their place in the data
 * directory, so that the provenance reads the same from the checkout and
 * from a copy of the data directory elsewhere (an installed one). */
static void data_files_named_by_their_place(void **state)
{
    (void)state;
    char cmd[1024];
    snprintf(cmd, sizeof cmd,
             "rm -rf '%s/data-copy' && mkdir -p '%s/data-copy' && cp -r fonts templates "
             "'%s/data-copy/'",
             tmpdir, tmpdir, tmpdir);
    int rc;
    char *out = cp_test_run(cmd, &rc);
    assert_int_equal(rc, 0);
    free(out);
    char args[600];
    snprintf(args, sizeof args, "--data-dir '%s/data-copy'", tmpdir);
    char *texts[2] = {report_text_mode("here", "", 1), report_text_mode("copy", args, 1)};
    for (int k = 0; k < 2; k++) {
        /* the table's columns are padded with spaces: count a run as one */
        char *w = texts[k];
        for (char *r = texts[k]; *r; r++)
            if (*r != ' ' || w == texts[k] || w[-1] != ' ')
                *w++ = *r;
        *w = '\0';
        assert_has(texts[k], "Case file templates/brach2003.ini (crashpulse data directory)");
        assert_has(texts[k],
                   "Report template templates/report-full.tmpl (crashpulse data directory)");
        assert_null(strstr(texts[k], tmpdir));
        free(texts[k]);
    }
}

/* A linear curve that was not found is explained in a sentence, full stop
 * included, below its table and in the notes: the paper's braked scenario,
 * whose curve B no linear law reaches. */
static void missing_curve_reason_is_a_sentence(void **state)
{
    (void)state;
    char path[1024];
    snprintf(path, sizeof path, "%s/../templates/brach2003.ini", cp_test_dir());
    cp_caseset cs;
    cp_error err;
    assert_int_equal(cp_caseset_load_select(&cs, path, NULL, 0, "struck-braked", &err), CP_OK);
    cp_solver *s = cp_test_solver();
    cp_analysis a;
    cp_analysis_init(&a);
    /* as the report runs it: with histories */
    assert_int_equal(
        cp_analyze(s, cp_caseset_find(&cs, "struck-braked"), CP_SIM_HISTORY, &a, &err), CP_OK);
    cp_solver_free(s);
    cp_caseset_free(&cs);
    assert_false(a.have_lin_b);
    size_t ml = strlen(a.lin_b_msg);
    assert_true(ml > 0 && a.lin_b_msg[ml - 1] != '.'); /* the engine's reason, unpunctuated */
    char *t = report_text("sb", "--scenario struck-braked");
    const char *lead[] = {"Linear curve B could not be found: ", "Linear curve B not found: "};
    for (int k = 0; k < 2; k++) {
        char want[1200];
        snprintf(want, sizeof want, "%s%s.", lead[k], a.lin_b_msg);
        assert_has(t, want);
    }
    free(t);
    cp_analysis_free(&a);
}

/* The tick labels of a figure PDF (numbers above its caption), with their
 * positions to the point: "1.4@21,30 1.2@21,58 ...". */
static char *tick_labels(const char *pdf)
{
    char cmd[2048];
    snprintf(cmd, sizeof cmd,
             "pdftotext -bbox '%s' - | awk -F'\"' '/<word/ { t = $0; sub(/.*\">/, \"\", t); "
             "sub(/<\\/word>.*/, \"\", t); if (t == \"Figure\") cap = $4; n++; T[n] = t; "
             "X[n] = $2; Y[n] = $4 } END { for (i = 1; i <= n; i++) if (Y[i] + 0 < cap + 0 && "
             "T[i] ~ /^[0-9.]+$/) printf \"%%s@%%d,%%d \", T[i], X[i], Y[i]; print \"\" }'",
             pdf);
    int rc;
    char *out = cp_test_run(cmd, &rc);
    assert_int_equal(rc, 0);
    assert_non_null(out);
    return out;
}

/* 13 scenarios: a full report, the overlay split into two figures and the
 * summary table listing every scenario. The two parts of the overlay share
 * their axes (the faster scenarios of part 2 once had a y axis to 2.2 g
 * beside part 1's 2.0 g, and a shorter time axis): the same tick labels at
 * the same places. */
static void thirteen_scenarios(void **state)
{
    (void)state;
    char ini[512];
    snprintf(ini, sizeof ini, "%s/many.ini", tmpdir);
    FILE *f = fopen(ini, "w");
    assert_non_null(f);
    fputs("title = Sensitivity to striking speed\n[case]\nname = v100\n[struck]\nmass = 1287 "
          "kg\nspeed = 0\n[striking]\nmass = 1637 kg\nspeed = 1.00 m/s\n[contact]\nk = 73 "
          "kN/m\ncd = 96 kN*s/m^2\nd = 3\n",
          f);
    for (int k = 1; k <= 12; k++)
        fprintf(f, "[scenario v%d]\nstriking.speed = %.2f m/s\n", 100 + 10 * k,
                1.0 + 0.1 * k);
    fclose(f);
    char args[1200], figs[600], p1[700], p2[700];
    snprintf(figs, sizeof figs, "%s/many-figures", tmpdir);
    snprintf(args, sizeof args, "'%s' --figures '%s'", ini, figs);
    char *t = report_text("many", args);
    assert_has(t, "Part 1 of 2: scenarios 1 to 7 of 13");
    assert_has(t, "Part 2 of 2: scenarios 8 to 13 of 13");
    snprintf(p1, sizeof p1, "%s/all-overlay-1.pdf", figs);
    snprintf(p2, sizeof p2, "%s/all-overlay-2.pdf", figs);
    char *l1 = tick_labels(p1), *l2 = tick_labels(p2);
    /* both axes labelled: at least 3 ticks on x and on each y scale */
    size_t n_ticks = 0;
    for (const char *q = l1; (q = strchr(q, '@')); q++)
        n_ticks++;
    assert_true(n_ticks >= 9);
    assert_string_equal(l1, l2);
    free(l1);
    free(l2);
    for (int k = 0; k <= 12; k++) {
        char want[64];
        snprintf(want, sizeof want, "Scenario \"v%d\"", 100 + 10 * k);
        assert_has(t, want);
    }
    free(t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(braked_us_case),
        cmocka_unit_test(overrides_are_listed),
        cmocka_unit_test(overridden_title_marked_everywhere),
        cmocka_unit_test(inputs_hash_follows_the_inputs),
        cmocka_unit_test(data_files_named_by_their_place),
        cmocka_unit_test(thirteen_scenarios),
        cmocka_unit_test(missing_curve_reason_is_a_sentence),
    };
    return cmocka_run_group_tests_name("report_signable", tests, setup, teardown);
}
