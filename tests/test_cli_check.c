/* test_cli_check.c — crashpulse in a CI pipeline: `check --update` then
 * `check` passes; a 1 % change of contact.k fails with a JUnit failure
 * naming the fields that moved; a tolerance file loosens what it names;
 * figures against baseline PNGs with a diff image for a changed one;
 * `simulate` over several files and a directory, --keep-going with each
 * scenario's status, --strict, --manifest (SHA-256 as sha256sum computes
 * it), JSON provenance and --error-format json. */
#include "support/testutil.h"

#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static char out[1024];

static int setup(void **state)
{
    (void)state;
    const char *b = getenv("CP_BUILD");
    snprintf(out, sizeof out, "%s/test-out/cli-check", b ? b : "build");
    char cmd[4096];
    /* two case files: the paper's and a small one; a copy of the paper's
     * with k 1 % higher (73 kN/m -> 73.73 kN/m) */
    snprintf(cmd, sizeof cmd,
             "rm -rf '%s' && mkdir -p '%s/cases' '%s/drift' && "
             "cp '%s/../templates/brach2003.ini' '%s/cases/paper.ini' && "
             "cp '%s/data/cases/good.ini' '%s/cases/small.ini' && "
             "sed 's/^k = 73 kN\\/m/k = 73.73 kN\\/m/' '%s/cases/paper.ini' > '%s/drift/paper.ini' && "
             "! cmp -s '%s/cases/paper.ini' '%s/drift/paper.ini'",
             out, out, out, cp_test_dir(), out, cp_test_dir(), out, out, out, out, out);
    int st;
    free(cp_test_run(cmd, &st));
    return st;
}

static char *cp_split(const char *args, int *status, char **err)
{
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "cd '%s' && CRASHPULSE_DATA_DIR='%s/..' '%s' %s", out,
             cp_test_dir(), cp_test_bin(), args);
    return cp_test_run_split(cmd, status, err);
}

static char *cp(const char *args, int *status)
{
    char *err;
    char *o = cp_split(args, status, &err);
    size_t a = strlen(o), b = strlen(err);
    char *all = malloc(a + b + 1);
    memcpy(all, o, a);
    memcpy(all + a, err, b + 1);
    free(o);
    free(err);
    return all;
}

static void expect(const char *args, int want, const char *text)
{
    int st;
    char *o = cp(args, &st);
    if (st != want || (text && !strstr(o, text)))
        print_error("crashpulse %s\n  exit %d (want %d)\n  %s\n  want: %s\n", args, st, want, o,
                    text ? text : "");
    assert_int_equal(st, want);
    if (text)
        assert_non_null(strstr(o, text));
    free(o);
}

static char *slurp(const char *name)
{
    char path[2048];
    snprintf(path, sizeof path, "%s/%s", out, name);
    size_t len;
    return (char *)cp_test_slurp(path, &len);
}

static void update_then_check(void **state)
{
    (void)state;
    expect("check cases --baseline base --update", 0, "baselines written for 12 scenario(s)");
    expect("check cases --baseline base --junit ok.xml", 0, "12 scenario(s) within tolerance");
    char *x = slurp("ok.xml");
    assert_non_null(x);
    assert_non_null(strstr(x, "<testsuites name=\"crashpulse check\" tests=\"12\" failures=\"0\""));
    assert_non_null(strstr(x, "<testsuite name=\"cases/paper.ini\" tests=\"8\""));
    assert_non_null(strstr(x, "<testcase classname=\"paper\" name=\"struck-braked\"/>"));
    free(x);
    /* the baseline is simulate's JSON with provenance */
    char *b = slurp("base/paper.json");
    json_error_t je;
    json_t *j = json_loads(b, 0, &je);
    assert_non_null(j);
    assert_string_equal(json_string_value(json_object_get(j, "version")),
                        json_string_value(json_object_get(j, "crashpulse")));
    assert_non_null(json_string_value(json_object_get(j, "git_revision")));
    json_t *s0 = json_array_get(json_object_get(j, "scenarios"), 0);
    assert_string_equal(json_string_value(json_object_get(s0, "case")), "cases/paper.ini");
    assert_string_equal(json_string_value(json_object_get(s0, "status")), "ok");
    /* its SHA-256 is the file's, as sha256sum computes it */
    int st;
    char cmd[2300];
    snprintf(cmd, sizeof cmd, "sha256sum '%s/cases/paper.ini' | cut -c1-64", out);
    char *sum = cp_test_run(cmd, &st);
    sum[64] = '\0';
    assert_string_equal(json_string_value(json_object_get(s0, "case_sha256")), sum);
    free(sum);
    json_decref(j);
    free(b);
}

/* k 1 % higher: every scenario that takes the base case's k drifts (the
 * shape scenarios set their own), and the JUnit failure names contact.k
 * and the results it moved. */
static void one_percent_k_fails(void **state)
{
    (void)state;
    expect("check cases --baseline base --update", 0, NULL);
    /* the drifted copy under the same name, in place of the original */
    int st;
    char *o = cp("check drift/paper.ini --baseline base --junit drift.xml", &st);
    assert_int_equal(st, 1);
    assert_non_null(strstr(o, "FAIL paper nobrake"));
    /* the shape scenarios give their own k: they hold */
    assert_non_null(strstr(o, "ok   paper shape-B"));
    assert_non_null(strstr(o, "4 scenario(s) within tolerance, 4 drifted"));
    assert_non_null(strstr(o, "inputs.contact.k: value 73730, baseline 73000"));
    free(o);
    char *x = slurp("drift.xml");
    assert_non_null(x);
    assert_non_null(strstr(x, "failures=\"4\""));
    assert_non_null(strstr(x, "<failure message=\""));
    assert_non_null(strstr(x, "inputs.contact.k"));
    assert_non_null(strstr(x, "nonlinear.dt: value"));
    assert_non_null(strstr(x, "nonlinear.e: value"));
    assert_non_null(strstr(x, "type=\"drift\""));
    free(x);
    /* loose enough tolerances pass it: dt moves 0.3 %, k 1 % */
    expect("check drift/paper.ini --baseline base --rtol 0.05 --atol 1e-3", 0,
           "8 scenario(s) within tolerance");
    /* a tolerance file naming fields: contact.k ignored, the rest 5 % */
    FILE *f;
    char path[2048];
    snprintf(path, sizeof path, "%s/tol.ini", out);
    f = fopen(path, "w");
    fputs("[default]\nrtol = 0.05\natol = 0.001\n[fields]\ninputs.contact.k = ignore\n"
          "nonlinear.dt = rtol 1e-6, atol 0\n", f);
    fclose(f);
    o = cp("check drift/paper.ini --baseline base --tolerances tol.ini", &st);
    assert_int_equal(st, 1);
    assert_null(strstr(o, "inputs.contact.k:"));
    assert_non_null(strstr(o, "nonlinear.dt: value"));
    assert_null(strstr(o, "nonlinear.e: value"));
    free(o);
    f = fopen(path, "w");
    fputs("[fields]\nnonlinear.dt = rtol lots\n", f);
    fclose(f);
    expect("check drift/paper.ini --baseline base --tolerances tol.ini", 2,
           "tol.ini:2: fields.nonlinear.dt");
    expect("check cases --baseline nowhere", 2, "write it with --update");
    expect("check --baseline base", 2, "at least one case file");
}

static void figures_against_baselines(void **state)
{
    (void)state;
    expect("check cases/small.ini --baseline fb --update --figures --scenario test", 0, NULL);
    struct stat sb;
    char p[2048];
    snprintf(p, sizeof p, "%s/fb/small/test-summary.png", out);
    assert_int_equal(stat(p, &sb), 0);
    expect("check cases/small.ini --baseline fb --figures --scenario test --artifacts art", 0,
           "figures: 6 match, 0 differ");
    /* a changed input changes the pictures: each differs, with a diff image */
    int st;
    char *o = cp("check cases/small.ini --baseline fb --figures --scenario test --artifacts art "
                 "--set struck.brake=0.4 --junit fig.xml",
                 &st);
    assert_int_equal(st, 1);
    assert_non_null(strstr(o, "FAIL small test/force"));
    free(o);
    snprintf(p, sizeof p, "%s/art/small/test-force-diff.png", out);
    assert_int_equal(stat(p, &sb), 0);
    char *x = slurp("fig.xml");
    assert_non_null(strstr(x, "name=\"test/velocity\""));
    assert_non_null(strstr(x, "whole-image RMS"));
    free(x);
}

static void simulate_batch(void **state)
{
    (void)state;
    int st;
    char *err;
    char *o = cp_split("simulate cases/small.ini cases/paper.ini --format json", &st, &err);
    assert_int_equal(st, 0);
    json_error_t je;
    json_t *j = json_loads(o, 0, &je);
    assert_non_null(j);
    assert_int_equal(json_array_size(json_object_get(j, "cases")), 2);
    assert_int_equal(json_array_size(json_object_get(j, "scenarios")), 2);
    json_decref(j);
    free(o);
    free(err);
    /* a directory: its *.ini sorted, paper before small */
    o = cp_split("simulate cases --scenario all --format json", &st, &err);
    assert_int_equal(st, 0);
    j = json_loads(o, 0, &je);
    json_t *sc = json_object_get(j, "scenarios");
    assert_int_equal(json_array_size(sc), 8 + 4);
    assert_string_equal(json_string_value(json_object_get(json_array_get(sc, 0), "case")),
                        "cases/paper.ini");
    json_decref(j);
    free(o);
    free(err);

    /* one scenario that fails (ARKODE with a step limit of 10), one case file that
     * cannot be read */
    char cmd[4096];
    snprintf(cmd, sizeof cmd,
             "mkdir -p '%s/kg' && { cat '%s/data/cases/good.ini'; printf '\\n[scenario tiny]\\n"
             "sim.integrator = arkode\\nsim.max_steps = 10\\n'; } > '%s/kg/a.ini' && cp '%s/data/cases/bad-unit.ini' "
             "'%s/kg/b.ini'",
             out, cp_test_dir(), out, cp_test_dir(), out);
    free(cp_test_run(cmd, &st));
    assert_int_equal(st, 0);
    o = cp_split("simulate kg --scenario all --format json", &st, &err);
    assert_int_equal(st, 2); /* stops at the first failure, in file order */
    assert_string_equal(o, "");
    free(o);
    free(err);
    o = cp_split("simulate kg --scenario all --format json --keep-going", &st, &err);
    assert_int_equal(st, 2); /* the unreadable case file is bad input */
    j = json_loads(o, 0, &je);
    assert_non_null(j);
    sc = json_object_get(j, "scenarios");
    assert_int_equal(json_array_size(sc), 5 + 1);
    size_t failed = 0;
    for (size_t i = 0; i < json_array_size(sc); i++) {
        json_t *s = json_array_get(sc, i);
        const char *status = json_string_value(json_object_get(s, "status"));
        if (strcmp(status, "failed") == 0) {
            failed++;
            assert_non_null(json_string_value(json_object_get(s, "error")));
        } else {
            assert_string_equal(status, "ok");
            assert_non_null(json_object_get(s, "nonlinear"));
        }
    }
    assert_int_equal(failed, 2);
    assert_non_null(strstr(err, "step limit"));
    assert_non_null(strstr(err, "furlongs"));
    json_decref(j);
    free(o);
    free(err);
    o = cp_split("simulate kg/a.ini --scenario all --keep-going", &st, &err);
    assert_int_equal(st, 1); /* the solver's failure is a failure inside */
    assert_non_null(strstr(o, "moon")); /* the others are in the table */
    free(o);
    free(err);
}

/* report over a directory: one PDF per case file, named after it; past a
 * bad case file with --keep-going. */
static void report_batch(void **state)
{
    (void)state;
    char args[2300];
    snprintf(args, sizeof args,
             "report kg cases -o reps --template '%s/../templates/report-summary.tmpl' "
             "--keep-going",
             cp_test_dir());
    int st;
    char *o = cp(args, &st);
    assert_int_equal(st, 2); /* kg/b.ini cannot be read */
    assert_non_null(strstr(o, "furlongs"));
    free(o);
    /* kg/a.ini has a scenario the solver cannot finish: no report of it */
    const char *want[] = {"reps/paper.pdf", "reps/small.pdf"};
    for (int i = 0; i < 2; i++) {
        char path[2048];
        struct stat sb;
        snprintf(path, sizeof path, "%s/%s", out, want[i]);
        assert_int_equal(stat(path, &sb), 0);
        assert_true(sb.st_size > 1000);
    }
    char path[2048];
    struct stat sb;
    snprintf(path, sizeof path, "%s/reps/b.pdf", out);
    assert_int_not_equal(stat(path, &sb), 0);
    snprintf(path, sizeof path, "%s/reps/a.pdf", out);
    assert_int_not_equal(stat(path, &sb), 0);
}

static void strict_and_side_channels(void **state)
{
    (void)state;
    /* the paper's braked scenarios warn and have no linear curve B */
    expect("simulate cases/paper.ini --scenario nobrake --strict", 0, NULL);
    expect("simulate cases/paper.ini --scenario struck-braked --strict", 1,
           "strict: cases/paper.ini: struck-braked: linear curve B not found");
    expect("plot cases/paper.ini --scenario nobrake --figure force -o m.png --manifest m.json", 0,
           NULL);
    char *man = slurp("m.json");
    int st;
    char cmd[2300];
    snprintf(cmd, sizeof cmd, "sha256sum '%s/m.png' | cut -c1-64", out);
    char *sum = cp_test_run(cmd, &st);
    sum[64] = '\0';
    assert_non_null(strstr(man, sum));
    assert_non_null(strstr(man, "\"path\": \"m.png\""));
    free(sum);
    free(man);
    /* errors as JSON: one object a line, with file, line and key */
    char *err;
    snprintf(cmd, sizeof cmd,
             "simulate '%s/data/cases/bad-unit.ini' --scenario far --error-format json",
             cp_test_dir());
    char *o = cp_split(cmd, &st, &err);
    assert_int_equal(st, 2);
    json_error_t je;
    json_t *j = json_loads(err, 0, &je);
    assert_non_null(j);
    assert_int_equal(json_integer_value(json_object_get(j, "line")), 13);
    assert_string_equal(json_string_value(json_object_get(j, "key")), "striking.speed");
    assert_int_equal(json_integer_value(json_object_get(j, "exit_code")), 2);
    assert_non_null(strstr(json_string_value(json_object_get(j, "file")), "bad-unit.ini"));
    json_decref(j);
    free(o);
    free(err);
    o = cp_split("plot --figure nosuch -o x.png --error-format=json", &st, &err);
    assert_int_equal(st, 2);
    j = json_loads(err, 0, &je);
    assert_non_null(j);
    assert_true(json_is_null(json_object_get(j, "file")));
    json_decref(j);
    free(o);
    free(err);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(update_then_check),
        cmocka_unit_test(one_percent_k_fails),
        cmocka_unit_test(figures_against_baselines),
        cmocka_unit_test(simulate_batch),
        cmocka_unit_test(report_batch),
        cmocka_unit_test(strict_and_side_channels),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
