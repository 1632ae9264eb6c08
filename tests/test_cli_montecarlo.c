/*
 * test_cli_montecarlo.c — `crashpulse montecarlo` and `crashpulse merge` as
 * separate processes: the same bytes for 1, 2 and 3 threads and for a
 * single run against 4 shards run at once in the background and merged
 * (in any order, and from the batch engines' environment variables); bad
 * [uncertainty] sections and bad shard sets exit 2 and write nothing; the
 * figures are written; stderr has no progress bar when it is not a
 * terminal.
 */
#include "support/testutil.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static char dir[64];

#define CASE_TEXT                                                                           \
    "[struck]\nmass = 1287 kg\nspeed = 0\n"                                                 \
    "[striking]\nmass = 1637 kg\nspeed = 1.08 m/s\n"                                        \
    "[contact]\nk = 73 kN/m\ncd = 96 kN*s/m^2\nd = 3\n"                                     \
    "[uncertainty]\nsamples = 403\nseed = 20031\n"                                          \
    "striking.speed = normal(1.08 m/s, 0.05 m/s)\n"                                         \
    "struck.brake = uniform(0.3, 0.4)\n"                                                    \
    "contact.k = triangular(60 kN/m, 73 kN/m, 90 kN/m)\n"                                   \
    "struck.mass = normal(1287 kg, 20 kg) in [1200 kg, 1400 kg]\n"                          \
    "[scenario targets]\n"                                                                  \
    "uncertainty.contact.k = fixed(73 kN/m)\n"

static void write_file(const char *name, const char *text)
{
    char path[256];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static int exists(const char *name)
{
    char path[256];
    struct stat st;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    return stat(path, &st) == 0;
}

/* Run a shell command line in dir; "BIN" stands for the program. */
static char *sh(const char *line, int *status)
{
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "cd '%s' && BIN='%s' && %s", dir, cp_test_bin(), line);
    return cp_test_run(cmd, status);
}

static void ok(const char *line)
{
    int st;
    char *out = sh(line, &st);
    if (st != 0)
        print_error("%s\n  exit %d\n  %s\n", line, st, out);
    assert_int_equal(st, 0);
    free(out);
}

static void same(const char *a, const char *b)
{
    char pa[256], pb[256];
    snprintf(pa, sizeof pa, "%s/%s", dir, a);
    snprintf(pb, sizeof pb, "%s/%s", dir, b);
    cp_test_assert_same_bytes(pa, pb);
}

static int setup(void **state)
{
    (void)state;
    snprintf(dir, sizeof dir, "/tmp/cp-mc-test-XXXXXX");
    if (!mkdtemp(dir))
        return -1;
    write_file("case.ini", CASE_TEXT);
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    return system(cmd) == 0 ? 0 : -1;
}

static void same_bytes_for_any_thread_count(void **state)
{
    (void)state;
    for (int t = 1; t <= 3; t++) {
        char line[512];
        snprintf(line, sizeof line,
                 "$BIN montecarlo case.ini --scenario all --threads %d --no-figures --format json "
                 "-o t%d.json && $BIN montecarlo case.ini --scenario all --threads %d "
                 "--no-figures --format csv -o t%d.csv && $BIN montecarlo case.ini --threads %d "
                 "--no-figures -o t%d.txt", t, t, t, t, t, t);
        ok(line);
    }
    same("t1.json", "t2.json");
    same("t1.json", "t3.json");
    same("t1.csv", "t3.csv");
    same("t1.txt", "t2.txt");
    /* the JSON is the shape */
    int st;
    char *out = sh("cat t1.json", &st);
    assert_non_null(strstr(out, "\"scenarios\""));
    assert_non_null(strstr(out, "\"failed\""));
    assert_non_null(strstr(out, "\"dv1_peak\""));
    assert_non_null(strstr(out, "\"p99\""));
    assert_non_null(strstr(out, "\"seed\": 20031"));
    assert_non_null(strstr(out, "\"samples\": 403"));
    free(out);
    /* one CSV row per sample and scenario, plus the header */
    out = sh("wc -l < t1.csv", &st);
    assert_int_equal(atoi(out), 2 * 403 + 1);
    free(out);
}

static void four_shards_merge_to_the_single_run(void **state)
{
    (void)state;
    ok("$BIN montecarlo case.ini --scenario all --no-figures --format json -o single.json && "
       "$BIN montecarlo case.ini --scenario all --no-figures --format csv -o single.csv && "
       "$BIN montecarlo case.ini --scenario all --no-figures -o single.txt");
    /* four processes at once, each with one thread */
    ok("for i in 0 1 2 3; do $BIN montecarlo case.ini --scenario all --threads 1 --shard $i/4 "
       "-o s$i.shard & done; wait; ls s0.shard s1.shard s2.shard s3.shard >/dev/null");
    ok("$BIN merge s2.shard s0.shard s3.shard s1.shard --no-figures --format json -o merged.json"
       " && $BIN merge s0.shard s1.shard s2.shard s3.shard --no-figures --format csv -o "
       "merged.csv && $BIN merge s0.shard s1.shard s2.shard s3.shard --no-figures -o merged.txt");
    same("single.json", "merged.json");
    same("single.csv", "merged.csv");
    same("single.txt", "merged.txt");

    /* the batch engines' variables: Slurm (1-based array), Kubernetes, AWS Batch */
    ok("for i in 1 2 3; do SLURM_ARRAY_TASK_ID=$i SLURM_ARRAY_TASK_MIN=1 SLURM_ARRAY_TASK_COUNT=3 "
       "$BIN montecarlo case.ini --scenario all -o slurm$i.shard; done && "
       "$BIN merge slurm1.shard slurm2.shard slurm3.shard --no-figures --format json -o slurm.json");
    same("single.json", "slurm.json");
    ok("for i in 0 1; do JOB_COMPLETION_INDEX=$i $BIN montecarlo case.ini --scenario all "
       "--shards 2 -o k$i.shard; done && $BIN merge k0.shard k1.shard --no-figures --format json "
       "-o k8s.json");
    same("single.json", "k8s.json");
    ok("for i in 0 1 2 3 4; do AWS_BATCH_JOB_ARRAY_INDEX=$i AWS_BATCH_JOB_ARRAY_SIZE=5 "
       "$BIN montecarlo case.ini --scenario all -o a$i.shard; done && $BIN merge a0.shard "
       "a1.shard a2.shard a3.shard a4.shard --no-figures --format json -o aws.json");
    same("single.json", "aws.json");
}

/* The command exits 2, says want on stderr, and out (a file name) is not made. */
static void refused(const char *line, const char *want, const char *out)
{
    int st;
    char *text = sh(line, &st);
    if (st != 2 || !strstr(text, want))
        print_error("%s\n  exit %d (want 2)\n  output: %s\n  want: %s\n", line, st, text, want);
    assert_int_equal(st, 2);
    assert_non_null(strstr(text, want));
    if (out)
        assert_false(exists(out));
    free(text);
}

static void bad_shard_sets(void **state)
{
    (void)state;
    ok("for i in 0 1 2; do $BIN montecarlo case.ini --shard $i/3 -o b$i.shard; done && "
       "$BIN montecarlo case.ini --shard 1/3 --seed 7 -o seed7.shard && "
       "$BIN montecarlo case.ini --shard 1/2 -o half.shard && "
       "$BIN montecarlo case.ini --shard 1/3 --samples 50 -o n50.shard && "
       "printf 'not a shard\\n' > junk.shard && head -c 300 b2.shard > cut.shard && "
       "sed 's/^shard 2 3$/shard 2 -1/' b2.shard > neg.shard && "
       "sed 's/^shard 2 3$/shard 2 1000001/' b2.shard > many.shard");
    refused("$BIN merge b0.shard b1.shard b1.shard b2.shard --format json -o m.json 2>&1",
            "are both shard 1 of 3", "m.json");
    refused("$BIN merge b0.shard b2.shard --format json -o m.json 2>&1", "missing", "m.json");
    refused("$BIN merge b0.shard seed7.shard b2.shard -o m.json 2>&1", "different runs",
            "m.json");
    refused("$BIN merge b0.shard n50.shard b2.shard -o m.json 2>&1", "different runs", "m.json");
    refused("$BIN merge b0.shard half.shard b2.shard -o m.json 2>&1", "shard counts differ",
            "m.json");
    refused("$BIN merge b0.shard b1.shard junk.shard -o m.json 2>&1", "not a crashpulse Monte Carlo shard",
            "m.json");
    refused("$BIN merge b0.shard b1.shard cut.shard -o m.json 2>&1", "damaged", "m.json");
    /* a shard count that is negative or above the most a run is split into */
    refused("$BIN merge b0.shard b1.shard neg.shard -o m.json 2>&1", "damaged", "m.json");
    refused("$BIN merge b0.shard b1.shard many.shard -o m.json 2>&1", "damaged", "m.json");
    refused("$BIN merge b0.shard b1.shard nosuch.shard -o m.json 2>&1", "nosuch.shard", "m.json");
    /* a shard index that is not below the count, a shard without -o */
    refused("$BIN montecarlo case.ini --shard 3/3 -o x.shard 2>&1", "below N", "x.shard");
    refused("$BIN montecarlo case.ini --shard 0/2 2>&1", "give -o FILE", NULL);
    refused("SLURM_ARRAY_TASK_ID=4 SLURM_ARRAY_TASK_COUNT=3 $BIN montecarlo case.ini -o x.shard "
            "2>&1", "not below the count", "x.shard");
    refused("JOB_COMPLETION_INDEX=0 $BIN montecarlo case.ini -o x.shard 2>&1", "--shards N",
            "x.shard");
}

static void bad_sections(void **state)
{
    (void)state;
    static const struct {
        const char *line; /* replaces the striking.speed line */
        const char *want;
    } bad[] = {
        {"striking.speed = normal(1.08 m/s, 0 m/s)", "bad.ini:14: uncertainty.striking.speed: normal(mean, sd): expected sd > 0"},
        {"striking.speed = normal(1.08 m/s, -0.1 m/s)", "bad.ini:14:"},
        {"striking.speed = normal(1.08 kg, 0.05 m/s)", "expected a speed"},
        {"striking.speed = gauss(1.08, 0.05)", "expected a distribution normal(mean, sd)"},
        {"striking.speed = normal(1.08 m/s)", "takes 2 parameters, found 1"},
        {"striking.speed = uniform(1.2 m/s, 1.0 m/s)", "expected lo < hi"},
        {"striking.speed = normal(1.08 m/s, 0.05 m/s) in [2 m/s, 3 m/s]", "bad.ini:14:"},
        {"striking.speed = uniform(1 m/s, 1.2 m/s) in [1.3 m/s, 1.4 m/s]", "holds no value"},
        {"striking.speed = normal(1.08 m/s, 0.05 m/s) in [1.2 m/s]", "takes two bounds"},
        {"striking.speed = normal(1.08 m/s, 0.05 m/s) junk", "unexpected text"},
        {"striking.sped = normal(1.08 m/s, 0.05 m/s)", "bad.ini:14: uncertainty.striking.sped: not an input"},
        {"targets.dt = normal(0.133 s, 0.031 s)", "needs both targets.dt and targets.e"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char text[2048];
        const char *pos = strstr(CASE_TEXT, "striking.speed = normal");
        const char *eol = strchr(pos, '\n');
        snprintf(text, sizeof text, "%.*s%s%s", (int)(pos - CASE_TEXT), CASE_TEXT, bad[i].line, eol);
        write_file("bad.ini", text);
        refused("$BIN montecarlo bad.ini --figures figs-bad -o bad.out 2>&1", bad[i].want,
                "bad.out");
        assert_false(exists("figs-bad"));
    }
    /* seed and samples, in a scenario (line 20 of the file) */
    static const char *const bad_counts[][2] = {
        {"uncertainty.seed = -3\n", "bad.ini:20: uncertainty.seed: expected a whole number"},
        {"uncertainty.samples = 0\n", "bad.ini:20: uncertainty.samples: expected a whole number"},
        {"uncertainty.samples = 1e3\n", "bad.ini:20: uncertainty.samples"},
    };
    for (size_t i = 0; i < 3; i++) {
        char text[2048];
        snprintf(text, sizeof text, "%s%s", CASE_TEXT, bad_counts[i][0]);
        write_file("bad.ini", text);
        refused("$BIN montecarlo bad.ini --scenario all -o bad.out 2>&1", bad_counts[i][1],
                "bad.out");
    }
    /* k and cd are fitted in target mode: their distributions are refused */
    char text[2048];
    snprintf(text, sizeof text, "%s%s", CASE_TEXT,
             "uncertainty.targets.dt = normal(0.133 s, 0.031 s) in [0.08 s, 0.3 s]\n"
             "uncertainty.targets.e = uniform(0.2, 0.6)\nuncertainty.contact.cd = fixed(96000)\n");
    write_file("bad.ini", text);
    refused("$BIN montecarlo bad.ini --scenario targets -o bad.out 2>&1", "remove the distribution",
            "bad.out");
    /* a case without distributions, options out of range */
    refused("$BIN montecarlo -o bad.out 2>&1", "no [uncertainty] distributions", "bad.out");
    refused("$BIN montecarlo case.ini --samples 0 -o bad.out 2>&1", "--samples", "bad.out");
    refused("$BIN montecarlo case.ini --threads many -o bad.out 2>&1", "--threads", "bad.out");
    refused("$BIN montecarlo case.ini --format xml -o bad.out 2>&1", "--format", "bad.out");
    refused("$BIN montecarlo case.ini -o nodir/bad.out 2>&1", "nodir", NULL);
}

static void figures_and_quiet_logs(void **state)
{
    (void)state;
    int st;
    char *err = NULL;
    char cmd[1024];
    snprintf(cmd, sizeof cmd, "cd '%s' && '%s' montecarlo case.ini --figures figs > table.txt",
             dir, cp_test_bin());
    char *out = cp_test_run_split(cmd, &st, &err);
    assert_int_equal(st, 0);
    /* stderr is not a terminal: no progress bar, only the line naming the figures */
    assert_null(strchr(err, '\r'));
    assert_non_null(strstr(err, "wrote 5 figures to figs/"));
    free(out);
    free(err);
    static const char *const figs[] = {
        "figs/base-histogram-dv1_peak.png", "figs/base-cdf-dv1_peak.png",
        "figs/base-histogram-peak_accel1.png", "figs/base-cdf-peak_accel1.png",
        "figs/base-tornado-dv1_peak.png"};
    for (size_t i = 0; i < 5; i++)
        assert_true(exists(figs[i]));
    out = sh("cat table.txt", &st);
    assert_non_null(strstr(out, "Δv1 peak"));
    assert_non_null(strstr(out, "Spearman"));
    assert_non_null(strstr(out, "Tornado"));
    free(out);
    /* plot --figure for a Monte Carlo case */
    ok("$BIN plot case.ini --figure tornado -o tornado.png && "
       "$BIN plot case.ini --figure cdf --quantity peak_accel1 -o cdf.svg && "
       "$BIN plot case.ini --figure histogram -o h.pdf");
    refused("$BIN plot case.ini --figure histogram --quantity speed -o h2.png 2>&1",
            "--quantity", "h2.png");
    snprintf(cmd, sizeof cmd, "cd '%s' && '%s' montecarlo case.ini --quiet --no-figures", dir,
             cp_test_bin());
    out = cp_test_run_split(cmd, &st, &err);
    assert_int_equal(st, 0);
    assert_string_equal(err, "");
    free(out);
    free(err);
}

/* report --samples/--seed: the run uses them, and the report says what they
 * replaced (the case above gives 403 samples and seed 20031). */
static void report_records_its_settings(void **state)
{
    (void)state;
    ok("SOURCE_DATE_EPOCH=1700000000 $BIN report case.ini --samples 60 --seed 5 --threads 2 "
       "-o r.pdf");
    int st;
    char *text = sh("pdftotext r.pdf - | tr -s ' \\n' '  '", &st);
    assert_int_equal(st, 0);
    if (!strstr(text, "--samples 60 (replaced 403); --seed 5 (replaced 20031)"))
        print_error("%s\n", text);
    assert_non_null(strstr(text, "Monte Carlo settings"));
    assert_non_null(strstr(text, "--samples 60 (replaced 403); --seed 5 (replaced 20031)"));
    assert_non_null(strstr(text, "60 samples were drawn"));
    assert_non_null(strstr(text, "seeded with 5,"));
    free(text);
    /* --sobol: the indices with their intervals, and the setting recorded */
    ok("SOURCE_DATE_EPOCH=1700000000 $BIN report case.ini --scenario base --samples 60 --sobol "
       "-o rs.pdf");
    text = sh("pdftotext rs.pdf - | tr -s ' \n' '  '", &st);
    assert_int_equal(st, 0);
    assert_non_null(strstr(text, "--samples 60 (replaced 403); --sobol (Sobol indices)"));
    assert_non_null(strstr(text, "First-order Sobol indices of scenario \"base\""));
    assert_non_null(strstr(text, "Total-order Sobol indices"));
    assert_non_null(strstr(text, " ± "));
    free(text);
    write_file("plain.ini", "[struck]\nmass = 1287 kg\nspeed = 0\n[striking]\nmass = 1637 kg\n"
                            "speed = 1.08 m/s\n[contact]\nk = 73 kN/m\ncd = 96 kN*s/m^2\nd = 3\n");
    refused("$BIN report plain.ini --seed 3 -o p.pdf 2>&1", "no scenario of the report has", "p.pdf");
    refused("$BIN report case.ini --samples 0 -o p.pdf 2>&1", "--samples: expected a whole number",
            "p.pdf");
    refused("$BIN report case.ini --threads 9999 -o p.pdf 2>&1", "--threads: expected", "p.pdf");
    char line[600], top[400];
    assert_non_null(getcwd(top, sizeof top)); /* the checkout, where the tests run */
    snprintf(line, sizeof line, "$BIN report case.ini --template '%s/templates/report-summary.tmpl' "
                                "--samples 50 -o p.pdf 2>&1", top);
    refused(line, "no uncertainty section", "p.pdf");
}

/* Every output is begun before a sample runs: a --figures path that is a
 * file fails at once (a run of two million samples would take far longer
 * than the time allowed) and leaves no result; the result and the figures
 * are committed together, so a figure that cannot be written leaves
 * neither (montecarlo and merge alike). */
static void outputs_checked_first_and_committed_together(void **state)
{
    (void)state;
    write_file("plainfile", "x\n");
    refused("timeout 30 $BIN montecarlo case.ini --samples 2000000 -o r1.txt --figures plainfile "
            "2>&1", "plainfile: exists and is not a directory", "r1.txt");
    refused("timeout 30 $BIN montecarlo case.ini --samples 2000000 -o r1.txt --figures "
            "plainfile/sub 2>&1", "exists and is not a directory", "r1.txt");
    /* a figure's path taken by a directory: found only when the figures are
     * written, after the run; the result is not left behind */
    ok("mkdir -p blocked/base-cdf-peak_accel1.png");
    refused("$BIN montecarlo case.ini -o r2.txt --figures blocked 2>&1", "is a directory",
            "r2.txt");
    assert_false(exists("blocked/base-histogram-dv1_peak.png"));
    assert_false(exists("blocked/base-tornado-dv1_peak.png"));
    /* directories made for the figures go again when the run fails */
    refused("$BIN montecarlo case.ini -o nodir/r3.txt --figures made/deep 2>&1", "nodir",
            NULL);
    assert_false(exists("made"));
    /* merge */
    ok("$BIN montecarlo case.ini --shard 0/2 -o g0.shard && "
       "$BIN montecarlo case.ini --shard 1/2 -o g1.shard");
    refused("$BIN merge g0.shard g1.shard -o m1.txt --figures plainfile 2>&1",
            "exists and is not a directory", "m1.txt");
    refused("$BIN merge g0.shard g1.shard -o m2.txt --figures blocked 2>&1", "is a directory",
            "m2.txt");
    refused("$BIN merge g0.shard nosuch.shard -o m3.txt --figures made2 2>&1", "nosuch.shard",
            "m3.txt");
    assert_false(exists("made2"));
    ok("$BIN merge g0.shard g1.shard -o m4.txt --figures okfigs 2>/dev/null");
    assert_true(exists("m4.txt") && exists("okfigs/base-tornado-dv1_peak.png"));
}

/* The struck car braked lightly or hard, the striking car lighter or
 * heavier: some samples' bumpers meet again after separating. The table,
 * JSON and CSV count the same samples. */
static void second_impacts_in_every_format(void **state)
{
    (void)state;
    write_file("si.ini", "[struck]\nmass = 1287 kg\nspeed = 0\n"
                         "[striking]\nmass = 1637 kg\nspeed = 1.08 m/s\n"
                         "[contact]\nk = 73 kN/m\ncd = 96 kN*s/m^2\nd = 3\n"
                         "[uncertainty]\nsamples = 300\nseed = 3\n"
                         "struck.brake = uniform(0.05, 0.4)\n"
                         "striking.mass = uniform(1200 kg, 3000 kg)\n");
    ok("$BIN montecarlo si.ini --no-figures --format csv -o si.csv && "
       "$BIN montecarlo si.ini --no-figures --format json -o si.json && "
       "$BIN montecarlo si.ini --no-figures -o si.txt");
    int st;
    /* the CSV's second_impact column is the last one */
    char *csv = sh("awk -F, 'NR > 1 && $NF == 1' si.csv | wc -l", &st);
    assert_int_equal(st, 0);
    long n = strtol(csv, NULL, 10);
    free(csv);
    char *rows = sh("awk -F, 'NR > 1 && $3 == \"ok\"' si.csv | wc -l", &st);
    long ok_rows = strtol(rows, NULL, 10);
    free(rows);
    assert_true(n > 0 && n < ok_rows); /* the case has both kinds */
    char *head = sh("head -1 si.csv", &st);
    assert_non_null(strstr(head, ",contact_end,struck_at_rest,striking_at_rest,second_impact\n"));
    free(head);
    char want[200];
    char *json = sh("cat si.json", &st);
    snprintf(want, sizeof want, "\"second_impact\": {\n        \"count\": %ld,", n);
    if (!strstr(json, want))
        print_error("want %s in\n%s\n", want, json);
    assert_non_null(strstr(json, want));
    free(json);
    char *txt = sh("tr -s ' \n' '  ' < si.txt", &st);
    snprintf(want, sizeof want, "Second impact: in %ld of %ld successful samples", n, ok_rows);
    if (!strstr(txt, want))
        print_error("want %s in\n%s\n", want, txt);
    assert_non_null(strstr(txt, want));
    free(txt);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(same_bytes_for_any_thread_count),
        cmocka_unit_test(four_shards_merge_to_the_single_run),
        cmocka_unit_test(bad_shard_sets),
        cmocka_unit_test(bad_sections),
        cmocka_unit_test(figures_and_quiet_logs),
        cmocka_unit_test(report_records_its_settings),
        cmocka_unit_test(outputs_checked_first_and_committed_together),
        cmocka_unit_test(second_impacts_in_every_format),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
