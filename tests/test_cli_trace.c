/* test_cli_trace.c — `crashpulse trace`, `fit --trace` and a case with a
 * measured test in `plot` and `report`, as a user meets them: the real
 * NHTSA test 10146 (tests/data), exit 2 with nothing on standard output for
 * a bad file, JSON keys, CSV that reads back, overlays in the report. */
#include "support/testutil.h"

#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "crashpulse/csvcols.h"

static char out_dir[600];

static char *run(const char *args, int *status, char **err_text)
{
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "cd '%s' && '%s' %s", cp_test_dir(), cp_test_bin(), args);
    return cp_test_run_split(cmd, status, err_text);
}

static void nhtsa_metrics(void **state)
{
    (void)state;
    int st;
    char *err;
    char *out = run("trace data/nhtsa-10146/v10146.EV5 --channel 93 --channel 94", &st, &err);
    assert_int_equal(st, 0);
    assert_non_null(strstr(out, "NCAP - 2018 TOYOTA CAMRY"));
    assert_non_null(strstr(out, "peak acceleration (g)"));
    assert_non_null(strstr(out, "Δv at end (m/s)"));
    assert_non_null(strstr(out, "LEFT REAR SEAT CROSSMEMBER X"));
    assert_non_null(strstr(out, "500 pre-trigger samples"));
    free(out);
    free(err);
    out = run("trace data/nhtsa-10146/v10146.EV5 --channel 93 --channel 094 --format json", &st,
              &err);
    assert_int_equal(st, 0);
    json_error_t je;
    json_t *root = json_loads(out, 0, &je);
    assert_non_null(root);
    json_t *chs = json_object_get(root, "channels");
    assert_int_equal(json_array_size(chs), 2);
    const char *keys[] = {"channel", "unit", "sample_interval", "bias", "cfc", "peak_accel",
                          "t_peak_accel", "dv_peak", "t_dv_peak", "dv_end", "t_start", "t_end"};
    for (size_t k = 0; k < 2; k++) {
        json_t *c = json_array_get(chs, k);
        for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++)
            assert_non_null(json_object_get(c, keys[i]));
        assert_string_equal(json_string_value(json_object_get(c, "unit")), "G'S");
        assert_near(json_real_value(json_object_get(c, "sample_interval")), 1e-4, 1e-15);
        assert_near(json_real_value(json_object_get(c, "cfc")), 60, 0);
        /* m/s, signed: the car decelerated from 57.09 km/h and rebounded */
        assert_true(json_real_value(json_object_get(c, "dv_end")) < -57.09 / 3.6);
        assert_true(json_real_value(json_object_get(c, "peak_accel")) < 0);
    }
    assert_string_equal(json_string_value(json_object_get(json_array_get(chs, 1), "channel")),
                        "94");
    json_decref(root);
    free(out);
    free(err);
    out = run("trace data/nhtsa-10146/v10146.EV5 --list", &st, &err);
    assert_int_equal(st, 0);
    assert_non_null(strstr(out, "RIGHT REAR SEAT CROSSMEMBER XR"));
    free(out);
    free(err);
    /* ISO-MME: the list shows what channel 001's own file says (a moment in
     * Nm, 6000 samples) and that it disagrees with the channel list */
    out = run("trace data/iso-mme-example/test.chn --list", &st, &err);
    assert_int_equal(st, 0);
    assert_non_null(strstr(out, "M0MBARLEMIUPACXP   moment        Nm           6000"));
    assert_non_null(strstr(out, "warning: channel M0MBARLEMIUPACXP: "));
    assert_non_null(strstr(out, "Channel code is 24NECKUP00P2MOZP"));
    free(out);
    free(err);
    /* one car against a rigid barrier: Δt and e from its own pulse */
    out = run("trace data/nhtsa-10146/v10146.EV5 --striking 93 --barrier struck --set "
              "striking.mass=1719 --set 'striking.speed=57.09 km/h' --format json",
              &st, &err);
    assert_int_equal(st, 0);
    root = json_loads(out, 0, &je);
    assert_non_null(root);
    json_t *pj = json_object_get(root, "pair");
    assert_string_equal(json_string_value(json_object_get(pj, "barrier")), "struck");
    assert_true(json_is_true(json_object_get(pj, "ended")));
    double e = json_real_value(json_object_get(pj, "e"));
    double dv2 = json_real_value(json_object_get(pj, "dv2"));
    /* e is the rebound over the impact speed */
    assert_rel(e, -(57.09 / 3.6 + dv2) / (57.09 / 3.6), 1e-9);
    assert_true(e > 0.02 && e < 0.30);
    assert_true(json_is_null(json_object_get(pj, "momentum_balance")));
    json_decref(root);
    free(out);
    free(err);
}

static void csv_reads_back(void **state)
{
    (void)state;
    int st;
    char *err;
    char *out = run("trace data/nhtsa-10146/v10146.EV5 --channel 93 --format csv --cfc 180", &st,
                    &err);
    assert_int_equal(st, 0);
    cp_csv_table t;
    cp_error e;
    assert_int_equal(cp_csv_parse(out, strlen(out), "stdout", &t, &e), CP_OK);
    assert_int_equal(t.ncol, 3);
    assert_int_equal(t.nrow, 3500);
    assert_int_equal(t.col[0].dim, CP_DIM_TIME);
    assert_int_equal(t.col[1].dim, CP_DIM_ACCEL);
    assert_int_equal(t.col[2].dim, CP_DIM_SPEED);
    assert_near(t.col[0].v[0], -0.05, 1e-9); /* time from first contact */
    /* the velocity column is the trapezoidal integral of the acceleration
     * column (checked here on the printed numbers, 9 digits) */
    double v = t.col[2].v[500];
    for (size_t i = 501; i < 2500; i++)
        v += 0.5 * 1e-4 * (t.col[1].v[i - 1] + t.col[1].v[i]);
    assert_near(t.col[2].v[2499], v, 1e-5);
    cp_csv_free(&t);
    free(out);
    free(err);
}

static void expect_usage(const char *args, const char *want);

/* The metrics of one channel from `trace ... --format json`. */
typedef struct ch_metrics {
    double peak, t_start, t_end, duration, dv_end;
    size_t n_warn;
    char warn0[600];
} ch_metrics;

static void json_metrics(const char *args, int k, ch_metrics *out)
{
    int st;
    char *err;
    char *text = run(args, &st, &err);
    if (st != 0)
        print_error("crashpulse %s: %s\n", args, err);
    assert_int_equal(st, 0);
    json_error_t je;
    json_t *root = json_loads(text, 0, &je);
    assert_non_null(root);
    json_t *c = json_array_get(json_object_get(root, "channels"), (size_t)k);
    assert_non_null(c);
    out->peak = json_real_value(json_object_get(c, "peak_accel"));
    out->t_start = json_real_value(json_object_get(c, "t_start"));
    out->t_end = json_real_value(json_object_get(c, "t_end"));
    out->duration = json_real_value(json_object_get(c, "duration"));
    out->dv_end = json_real_value(json_object_get(c, "dv_end"));
    json_t *w = json_object_get(c, "warnings");
    out->n_warn = json_array_size(w);
    snprintf(out->warn0, sizeof out->warn0, "%s",
             out->n_warn ? json_string_value(json_array_get(w, 0)) : "");
    json_decref(root);
    free(text);
    free(err);
}

/* Twin sensors on one rigid crossmember (README of the data: they measure
 * the same structure) give the same pulse duration, within 5 %; an
 * unfiltered output keeps the CFC 60 start and end and is flagged. */
static void robust_metrics(void **state)
{
    (void)state;
    ch_metrics a, b, u;
    json_metrics("trace data/nhtsa-10146/v10146.EV5 --channel 93 --channel 99 --format json", 0,
                 &a);
    json_metrics("trace data/nhtsa-10146/v10146.EV5 --channel 93 --channel 99 --format json", 1,
                 &b);
    assert_true(fabs(a.duration - b.duration) < 0.05 * a.duration);
    /* channel 99's later excursion is said to be left out */
    assert_int_equal(b.n_warn, 1);
    assert_non_null(strstr(b.warn0, "not counted in the pulse"));
    json_metrics("trace data/nhtsa-10146/v10146.EV5 --channel 93 --cfc 0 --format json", 0, &u);
    assert_near(u.t_start, a.t_start, 1e-12);
    assert_near(u.t_end, a.t_end, 1e-12);
    /* the unfiltered peak is the noise's: several times the CFC 60 one */
    assert_true(fabs(u.peak) > 2 * fabs(a.peak));
    assert_true(u.n_warn >= 1);
    assert_non_null(strstr(u.warn0, "channel 93 is unfiltered"));
    int st;
    char *err;
    char *out = run("trace data/nhtsa-10146/v10146.EV5 --channel 93 --cfc 0", &st, &err);
    assert_int_equal(st, 0);
    assert_non_null(strstr(out, "warning: channel 93 is unfiltered"));
    assert_non_null(strstr(out, "crosses 5 % of its peak"));
    free(out);
    free(err);
}

/* crashpulse's own CSV says it is filtered; read back it is taken as it is
 * (the same numbers as the test it came from), and another filter class is
 * refused with nothing written. */
static void csv_round_trip(void **state)
{
    (void)state;
    char args[1400];
    snprintf(args, sizeof args,
             "trace data/nhtsa-10146/v10146.EV5 --channel 93 --format csv -o '%s/c93.csv'",
             out_dir);
    int st;
    char *err;
    char *out = run(args, &st, &err);
    assert_int_equal(st, 0);
    free(out);
    free(err);
    ch_metrics a, b;
    json_metrics("trace data/nhtsa-10146/v10146.EV5 --channel 93 --format json", 0, &a);
    snprintf(args, sizeof args, "trace '%s/c93.csv' --channel 93_a --format json", out_dir);
    json_metrics(args, 0, &b);
    /* printed to 9 significant digits: equal to about 1e-8 */
    assert_rel(b.peak, a.peak, 1e-6);
    assert_near(b.t_start, a.t_start, 1e-6);
    assert_near(b.t_end, a.t_end, 1e-6);
    assert_rel(b.dv_end, a.dv_end, 1e-6);
    snprintf(args, sizeof args, "trace '%s/c93.csv' --channel 93_a", out_dir);
    out = run(args, &st, &err);
    assert_int_equal(st, 0);
    assert_non_null(strstr(out, "not filtered again"));
    assert_non_null(strstr(out, "bias removed before the file was written"));
    free(out);
    free(err);
    snprintf(args, sizeof args, "trace '%s/c93.csv' --channel 93_a --cfc 180", out_dir);
    expect_usage(args, "c93.csv:2: channel 93_a: the file says its samples are filtered already");
}

static void expect_usage(const char *args, const char *want)
{
    int st;
    char *err;
    char *out = run(args, &st, &err);
    if (st != 2 || out[0] || !strstr(err, want))
        print_error("crashpulse %s\n  exit %d\n  stdout: %s\n  stderr: %s\n  want: %s\n", args, st,
                    out, err, want);
    assert_int_equal(st, 2);
    assert_string_equal(out, ""); /* nothing written */
    assert_non_null(strstr(err, want));
    free(out);
    free(err);
}

static void bad_input(void **state)
{
    (void)state;
    expect_usage("trace data/nhtsa-10146/v10146.EV5 --channel 7", "v10146.EV5:27: channel 7");
    expect_usage("trace data/nhtsa-10146/v10146.EV5 --channel 95", "is missing");
    expect_usage("trace data/nhtsa-10146/nothing.EV5 --channel 93", "no such file");
    expect_usage("trace data/nhtsa-10146/v10146.EV5 --channel 93 --cfc 65", "--cfc");
    expect_usage("trace data/nhtsa-10146/v10146.EV5", "--channel");
    expect_usage("trace data/nhtsa-10146/v10146.EV5 --channel 93 --ends mirror", "--ends");
    expect_usage("trace data/iso-mme-example/test.chn --channel 1", "moment in Nm");
    expect_usage("trace data/iso-mme-example/test.chn --channel 1",
                 "test.chn:3 lists channel 001 as M0MBARLEMIUPACXP");
    expect_usage("trace data/nhtsa-10146/v10146.EV5 --striking 93 --struck 94 --barrier struck",
                 "--barrier struck");
    expect_usage("trace data/paper-values.json --channel a", "");
}

static void write_case(const char *name, const char *extra)
{
    char p[800];
    snprintf(p, sizeof p, "%s/%s", out_dir, name);
    FILE *f = fopen(p, "w");
    assert_non_null(f);
    fprintf(f, "title = Camry into a rigid barrier (NHTSA 10146)\n"
               "[struck]\nname = load-cell barrier\nmass = 30000 kg\nspeed = 0\n"
               "[striking]\nname = 2018 Toyota Camry\nmass = 1719 kg\nspeed = 57.09 km/h\n"
               "[contact]\nk = 800 kN/m\ncd = 40000\nd = 0\n"
               "[experiment]\ntrace = ../../data/nhtsa-10146/v10146.EV5\n"
               "striking.channel = 93\n%s",
            extra);
    fclose(f);
}

/* text with every run of white space (line breaks included) as one space */
static char *squeeze_space(const char *text)
{
    char *out = malloc(strlen(text) + 1);
    assert_non_null(out);
    size_t n = 0;
    for (const char *p = text; *p; p++) {
        int sp = *p == ' ' || *p == '\n' || *p == '\t' || *p == '\f' || *p == '\r';
        if (!sp)
            out[n++] = *p;
        else if (n > 0 && out[n - 1] != ' ')
            out[n++] = ' ';
    }
    out[n] = '\0';
    return out;
}

static void case_with_trace(void **state)
{
    (void)state;
    write_case("camry.ini", "fit = k,cd\n");
    int st;
    char *err;
    char args[2048];
    /* the experiment column from the trace */
    snprintf(args, sizeof args, "simulate %s/camry.ini --format json", out_dir);
    char *out = run(args, &st, &err);
    assert_int_equal(st, 0);
    json_error_t je;
    json_t *root = json_loads(out, 0, &je);
    assert_non_null(root);
    json_t *x = json_object_get(json_array_get(json_object_get(root, "scenarios"), 0),
                                "experiment");
    assert_non_null(x);
    assert_true(json_real_value(json_object_get(x, "dv2")) < -57.09 / 3.6);
    json_decref(root);
    free(out);
    free(err);
    /* the figures overlay test and model; the report says where the
     * numbers came from */
    snprintf(args, sizeof args, "report %s/camry.ini -o %s/camry.pdf --figures %s/camry-fig",
             out_dir, out_dir, out_dir);
    out = run(args, &st, &err);
    if (st != 0)
        print_error("%s\n", err);
    assert_int_equal(st, 0);
    free(out);
    free(err);
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "pdftotext -layout '%s/camry.pdf' -", out_dir);
    char *text = cp_test_tool(cmd);
    assert_non_null(strstr(text, "Measured test:"));
    assert_non_null(strstr(text, "striking car channel 93"));
    assert_non_null(strstr(text, "CFC 60"));
    assert_non_null(strstr(text, "experiment"));
    assert_non_null(strstr(text, "come from these pulses"));
    assert_non_null(strstr(text, "Light lines: the measured test"));
    /* [experiment] fit: the law fitted to the trace, with its residual */
    assert_non_null(strstr(text, "Contact law fitted to the measured"));
    assert_non_null(strstr(text, "residual RMS"));
    /* ... and the judgement beside it: this test is far from the model */
    char *flat0 = squeeze_space(text);
    assert_non_null(strstr(flat0, "The model does not reproduce this test"));
    assert_non_null(strstr(flat0, "not a description of the test"));
    /* one car and no barrier: the measured Δt is the pulse's duration,
     * marked and said under the table */
    assert_non_null(strstr(flat0, "† Measured Δt is the pulse's duration"));
    free(flat0);
    /* the experiment column has the trace's peak acceleration (the value
     * `trace` gives, in g to 3 decimals) */
    {
        int st2;
        char *e2;
        char *js = run("trace data/nhtsa-10146/v10146.EV5 --channel 93 --format json", &st2, &e2);
        assert_int_equal(st2, 0);
        json_t *tr = json_loads(js, 0, &je);
        assert_non_null(tr);
        double pk = json_real_value(json_object_get(
                        json_array_get(json_object_get(tr, "channels"), 0), "peak_accel")) /
                    9.80665;
        json_decref(tr);
        free(js);
        free(e2);
        const char *row = strstr(text, "peak accel. striking car, g");
        assert_non_null(row);
        double cell = strtod(row + strlen("peak accel. striking car, g"), NULL);
        assert_near(cell, pk, 0.0005 + 1e-9);
    }
    /* provenance: the measured data file and its SHA-256 (coreutils' own) */
    snprintf(cmd, sizeof cmd, "sha256sum '%s/data/nhtsa-10146/v10146.093'", cp_test_dir());
    char *sum = cp_test_tool(cmd);
    sum[64] = '\0';
    assert_non_null(strstr(text, sum));
    /* the file as seen from the case file (tests/out/cli-trace/ to
     * tests/data/), so the row does not depend on where the checkout is;
     * a cell may wrap, so runs of white space count as one */
    char *flat = squeeze_space(text);
    assert_non_null(strstr(flat, "Measured data ../../data/nhtsa-10146/v10146.093 (channel 93; "
                                 "path from the case file's directory)"));
    assert_non_null(strstr(flat, "Measured pulses from v10146.EV5 (NHTSA EV5): striking car"));
    free(flat);
    assert_non_null(strstr(text, "Measured data SHA-256"));
    free(sum);
    free(text);
    snprintf(args, sizeof args, "plot %s/camry.ini --figure spectrum -o %s/spec.png --dpi 60",
             out_dir, out_dir);
    out = run(args, &st, &err);
    assert_int_equal(st, 0);
    free(out);
    free(err);
    /* simulate's table says the same under it */
    snprintf(args, sizeof args, "simulate %s/camry.ini", out_dir);
    out = run(args, &st, &err);
    assert_int_equal(st, 0);
    assert_non_null(strstr(out, "note: the experiment's Δt"));
    assert_non_null(strstr(out, "is the measured pulse's duration"));
    free(out);
    free(err);
    /* the same test with the barrier marked rigid: Δt and e of the contact
     * from the car's own pulse, no footnote */
    write_case("camry-bar.ini", "struck.barrier = yes\nfit = k,cd\n");
    snprintf(args, sizeof args, "report %s/camry-bar.ini -o %s/camry-bar.pdf", out_dir, out_dir);
    out = run(args, &st, &err);
    if (st != 0)
        print_error("%s\n", err);
    assert_int_equal(st, 0);
    free(out);
    free(err);
    snprintf(cmd, sizeof cmd, "pdftotext -layout '%s/camry-bar.pdf' -", out_dir);
    text = cp_test_tool(cmd);
    flat = squeeze_space(text);
    assert_null(strstr(flat, "† Measured Δt"));
    {
        snprintf(args, sizeof args, "simulate %s/camry-bar.ini", out_dir);
        char *so = run(args, &st, &err);
        assert_int_equal(st, 0);
        assert_null(strstr(so, "note: the experiment's Δt"));
        free(so);
        free(err);
    }
    assert_non_null(strstr(flat, "the car stopped closing on the barrier"));
    assert_non_null(strstr(flat, "The model does not reproduce this test"));
    free(flat);
    free(text);
    snprintf(args, sizeof args, "fit %s/camry-bar.ini --trace --format json", out_dir);
    out = run(args, &st, &err);
    assert_int_equal(st, 0);
    root = json_loads(out, 0, &je);
    assert_non_null(root);
    assert_string_equal(json_string_value(json_object_get(root, "quality")), "poor");
    assert_true(json_array_size(json_object_get(root, "warnings")) >= 1);
    assert_string_equal(json_string_value(json_object_get(root, "dt_test_kind")), "contact");
    double e_test = json_real_value(json_object_get(root, "e_test"));
    assert_true(e_test > 0.02 && e_test < 0.30); /* a rebound of a few m/s at 57 km/h */
    json_decref(root);
    free(out);
    free(err);
    snprintf(args, sizeof args, "fit %s/camry-bar.ini --trace", out_dir);
    out = run(args, &st, &err);
    assert_int_equal(st, 0);
    assert_non_null(strstr(out, "judgement: poor"));
    assert_non_null(strstr(out, "warning: The model does not reproduce this test"));
    free(out);
    free(err);
    /* fit --trace, JSON */
    snprintf(args, sizeof args, "fit %s/camry.ini --trace --format json", out_dir);
    out = run(args, &st, &err);
    if (st != 0)
        print_error("%s\n", err);
    assert_int_equal(st, 0);
    root = json_loads(out, 0, &je);
    assert_non_null(root);
    const char *keys[] = {"k", "cd", "stderr_k", "stderr_cd", "residual_rms", "iterations",
                          "dt", "e", "quality", "warnings", "undetermined"};
    for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++)
        assert_non_null(json_object_get(root, keys[i]));
    assert_null(json_object_get(root, "stderr_a"));
    json_decref(root);
    free(out);
    free(err);
    /* a trace that is not there: exit 2 and no figure */
    write_case("gone.ini", "");
    snprintf(cmd, sizeof cmd, "%s/gone.ini", out_dir);
    FILE *f = fopen(cmd, "a");
    fclose(f);
    write_case("bad.ini", "striking.invert = yes\n");
    snprintf(args, sizeof args, "plot %s/bad.ini --set experiment.trace=nowhere.EV5 --figure accel "
                                "-o %s/none.png", out_dir, out_dir);
    expect_usage(args, "experiment.trace: nowhere.EV5: no such file");
    snprintf(cmd, sizeof cmd, "%s/none.png", out_dir);
    assert_int_equal(access(cmd, F_OK), -1);
}

static int setup(void **state)
{
    (void)state;
    snprintf(out_dir, sizeof out_dir, "%s/out/cli-trace", cp_test_dir());
    char p[700];
    snprintf(p, sizeof p, "%s/out", cp_test_dir());
    mkdir(p, 0777);
    mkdir(out_dir, 0777);
    return 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(nhtsa_metrics),
        cmocka_unit_test(csv_reads_back),
        cmocka_unit_test(robust_metrics),
        cmocka_unit_test(csv_round_trip),
        cmocka_unit_test(bad_input),
        cmocka_unit_test(case_with_trace),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
