/*
 * test_cli_reliability.c — what a failed, hostile or oversized command does
 * (README "Errors"): a command's outputs are committed together or not at
 * all; input files that are not regular files, or too large, are refused at
 * once; the work a command would do is bounded before it starts; a value is
 * never cut short; writing help into a full device fails. Each test here
 * reproduces one defect of the reliability review (issue 8).
 */
#include "support/testutil.h"

#include <dirent.h>
#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

static char dir[] = "/tmp/crashpulse-rel-XXXXXX";

static int setup(void **state)
{
    (void)state;
    return mkdtemp(dir) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[256];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    return system(cmd) == 0 ? 0 : -1;
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Run `crashpulse ARGS` in dir; stdout returned, stderr in *err_text (both
 * freed by the caller), exit status in *st, seconds taken in *secs. */
static char *run(const char *args, int *st, char **err_text, double *secs)
{
    char cmd[8192];
    snprintf(cmd, sizeof cmd, "cd '%s' && '%s' %s", dir, cp_test_bin(), args);
    double t0 = now();
    char *out = cp_test_run_split(cmd, st, err_text);
    if (secs)
        *secs = now() - t0;
    return out;
}

static void expect(const char *args, int want, const char *text1, const char *text2)
{
    int st;
    char *e;
    char *out = run(args, &st, &e, NULL);
    if (st != want || (text1 && !strstr(e, text1)) || (text2 && !strstr(e, text2)))
        print_error("crashpulse %s\n  exit %d (want %d)\n  stderr: %s\n  want: %s / %s\n",
                    args, st, want, e, text1 ? text1 : "-", text2 ? text2 : "-");
    assert_int_equal(st, want);
    if (text1)
        assert_non_null(strstr(e, text1));
    if (text2)
        assert_non_null(strstr(e, text2));
    free(out);
    free(e);
}

static void put(const char *name, const char *text)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    fputs(text, f);
    assert_int_equal(fclose(f), 0);
}

static char *slurp_in(const char *name, size_t *n)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    return (char *)cp_test_slurp(path, n);
}

static int exists_in(const char *name)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    return access(path, F_OK) == 0;
}

/* Names in dir/sub starting with '.' other than . and .. (temporary files). */
static int hidden_files(const char *sub)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s", dir, sub);
    DIR *d = opendir(path);
    if (!d)
        return 0;
    int n = 0;
    struct dirent *de;
    while ((de = readdir(d)))
        if (de->d_name[0] == '.' && strcmp(de->d_name, ".") && strcmp(de->d_name, ".."))
            n++;
    closedir(d);
    return n;
}

static int count_files(const char *sub)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s", dir, sub);
    DIR *d = opendir(path);
    if (!d)
        return -1;
    int n = 0;
    struct dirent *de;
    while ((de = readdir(d)))
        if (de->d_name[0] != '.')
            n++;
    closedir(d);
    return n;
}

/* 1. A report whose figures cannot be written leaves the earlier report. */
static void failed_report_keeps_earlier_report(void **state)
{
    (void)state;
    put("r.pdf", "OLD");
    put("afile", "not a directory");
    expect("report -o r.pdf --figures afile/x", 2, "afile", NULL);
    size_t n;
    char *d = slurp_in("r.pdf", &n);
    assert_non_null(d);
    assert_int_equal(n, 3);
    assert_memory_equal(d, "OLD", 3);
    free(d);
    assert_int_equal(hidden_files("."), 0);

    /* A complete report with figures, then a failing one over both: the
     * PDF and every figure stay as they were. */
    expect("report --scenario nobrake -o r.pdf --figures figs", 0, NULL, NULL);
    size_t n_pdf;
    char *pdf = slurp_in("r.pdf", &n_pdf);
    assert_non_null(pdf);
    assert_true(n_pdf > 1000);
    int n_figs = count_files("figs");
    assert_true(n_figs >= 2);
    /* the figures' directory cannot take new files: a figure that already
     * exists there is a directory */
    char path[512];
    snprintf(path, sizeof path, "%s/figs/all-overlay.png", dir);
    assert_int_equal(unlink(path), 0);
    assert_int_equal(mkdir(path, 0777), 0);
    expect("report -o r.pdf --figures figs", 2, "all-overlay.png", NULL);
    char *again = slurp_in("r.pdf", &n);
    assert_non_null(again);
    assert_int_equal(n, n_pdf);
    assert_memory_equal(again, pdf, n);
    free(again);
    free(pdf);
    assert_int_equal(count_files("figs"), n_figs);
    assert_int_equal(hidden_files("figs"), 0);
    assert_int_equal(hidden_files("."), 0);
}

/* 1. Figures into a directory that does not exist yet: made with its
 * parents, and removed again when the report then fails. */
static void failed_report_removes_the_directories_it_made(void **state)
{
    (void)state;
    /* the PDF cannot be written: its directory does not exist */
    expect("report -o nodir/r.pdf --figures new/deeper", 2, "nodir", NULL);
    char path[512];
    snprintf(path, sizeof path, "%s/new", dir);
    struct stat st;
    assert_int_not_equal(stat(path, &st), 0);
}

/* 3. Case files and templates: a device, a FIFO without a writer, a
 * directory and an oversized file are refused at once. */
static void inputs_that_are_not_case_files(void **state)
{
    (void)state;
    char fifo[512];
    snprintf(fifo, sizeof fifo, "%s/fifo", dir);
    assert_int_equal(mkfifo(fifo, 0600), 0);
    /* a sparse file of 17 MiB: larger than the 16 MiB limit */
    char big[512];
    snprintf(big, sizeof big, "%s/big.ini", dir);
    FILE *f = fopen(big, "wb");
    assert_non_null(f);
    assert_int_equal(fseek(f, 17L << 20, SEEK_SET), 0);
    fputc('\n', f);
    assert_int_equal(fclose(f), 0);

    static const struct {
        const char *args, *text;
    } cases[] = {
        {"simulate /dev/zero", "character device"},
        {"simulate /dev/urandom", "character device"},
        {"simulate fifo", "pipe"},
        /* (simulate takes a directory as its *.ini files: fit takes one case) */
        {"fit --dt 0.186 --e 0.228 .", "is a directory"},
        {"simulate big.ini", "larger than 16 MiB"},
        {"report --template /dev/zero -o t.pdf", "character device"},
        {"report --template fifo -o t.pdf", "pipe"},
        {"report --template . -o t.pdf", "is a directory"},
        {"report --template big.ini -o t.pdf", "larger than 16 MiB"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        /* `timeout` ends a command that would block on the FIFO for ever */
        char args[256];
        snprintf(args, sizeof args, "%s", cases[i].args);
        char cmd[512];
        snprintf(cmd, sizeof cmd, "cd '%s' && timeout 20 '%s' %s", dir, cp_test_bin(), args);
        int st;
        char *e;
        double t0 = now();
        char *out = cp_test_run_split(cmd, &st, &e);
        double secs = now() - t0;
        if (st != 2 || !strstr(e, cases[i].text) || secs > 5.0)
            print_error("%s: exit %d after %.1f s, stderr: %s (want 2, \"%s\", < 5 s)\n", args,
                        st, secs, e, cases[i].text);
        assert_int_equal(st, 2);
        assert_non_null(strstr(e, cases[i].text));
        assert_true(secs < 5.0);
        free(out);
        free(e);
    }
    assert_false(exists_in("t.pdf"));
}

/* 4. --scenario NAME builds that scenario only: a bad value elsewhere in
 * the file does not stop it (but its keys are still checked). */
static void one_scenario_is_built_alone(void **state)
{
    (void)state;
    put("two.ini", "[case]\nname = base\n[struck]\nmass = 1287 kg\nspeed = 0\n"
                   "[striking]\nmass = 1637 kg\nspeed = 1.08 m/s\n"
                   "[contact]\nk = 73 kN/m\ncd = 96000\nd = 3\n"
                   "[scenario good]\nstruck.brake = 0.35\n"
                   "[scenario broken]\nstruck.mass = -5 kg\n");
    expect("simulate two.ini --scenario good", 0, NULL, NULL);
    expect("simulate two.ini --scenario broken", 2, "struck.mass", NULL);
    expect("simulate two.ini --scenario all", 2, "broken", NULL);
    expect("simulate two.ini --scenario nope", 2, "no scenario named 'nope'", "good, broken");
    /* a key misspelt anywhere is still found */
    put("typo.ini", "[case]\nname = base\n[struck]\nmass = 1287 kg\nspeed = 0\n"
                    "[striking]\nmass = 1637 kg\nspeed = 1.08 m/s\n"
                    "[contact]\nk = 73 kN/m\ncd = 96000\n"
                    "[scenario good]\nstruck.brake = 0.35\n"
                    "[scenario other]\nstruck.brak = 0.1\n");
    expect("simulate typo.ini --scenario good", 2, "typo.ini:15", "struck.brake");
}

/* 5. Sampling settings that would take gigabytes are refused before any
 * run, naming the keys and the estimate. */
static void sampling_budget_checked_first(void **state)
{
    (void)state;
    const char *cmds[] = {
        "report --set sim.sample=5e-5 --set sim.end=100 -o big.pdf",
        "plot --set sim.sample=5e-5 --set sim.end=100 --figure force -o big.png",
        "simulate --format csv --set sim.sample=5e-5 --set sim.end=100",
    };
    for (size_t i = 0; i < 3; i++) {
        int st;
        char *e;
        double secs;
        char *out = run(cmds[i], &st, &e, &secs);
        if (st != 2 || !strstr(e, "sim.sample") || !strstr(e, "sim.end"))
            print_error("%s: exit %d, stderr %s\n", cmds[i], st, e);
        assert_int_equal(st, 2);
        assert_non_null(strstr(e, "sim.sample"));
        assert_non_null(strstr(e, "sim.end"));
        /* 100 s / 50 us = 2e6 samples for the one case of plot and csv */
        if (i > 0)
            assert_non_null(strstr(e, "2000000 time-history samples"));
        assert_true(secs < 5.0);
        free(out);
        free(e);
    }
    assert_false(exists_in("big.pdf"));
    /* the same run without histories needs no samples */
    expect("simulate --set sim.sample=5e-5 --set sim.end=100", 0, NULL, NULL);
    /* and the Runge-Kutta-Gill steps: 100 s / 1e-7 s = 1e9 */
    expect("simulate --set sim.integrator=rkg --set sim.rkg_step=1e-7 --set sim.end=100", 2,
           "sim.rkg_step", "1e+09 Runge-Kutta-Gill steps");
}

/* dir/name: the paper's base case, a scenario "broken" whose struck car
 * has a negative mass (found only when that scenario is built), then n
 * scenarios s0 ... */
static void put_large(const char *name, size_t n)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    fputs("[case]\nname = base\n[struck]\nmass = 1287 kg\nspeed = 0\n"
          "[striking]\nmass = 1637 kg\nspeed = 1.08 m/s\n"
          "[contact]\nk = 73 kN/m\ncd = 96000\nd = 3\n"
          "[scenario broken]\nstruck.mass = -5 kg\n", f);
    for (size_t i = 0; i < n; i++)
        fprintf(f, "[scenario s%zu]\nstruck.brake = 0.%zu\n", i, i % 10);
    assert_int_equal(fclose(f), 0);
}

/* Every command that runs cases checks its budgets on the case file's plan
 * right after reading it, before any case is built: a refusal names the
 * budget, never the negative mass that building the first scenario would
 * find, and leaves no output. Each budget: samples (the default sim.end of
 * 0.6 s at 0.1 ms is 6000 samples a case, far past 1e6 for 20002 cases;
 * 100 s at 50 us is 2e6 for one), Runge-Kutta-Gill steps (0.6 s at 10 us
 * is 6e4 a case, past 5e7 for 20002; 100 s at 1 us is 1e8 for one) and
 * cases (two files of 33001 cases are more than 65536). */
static void budgets_before_any_case_is_built(void **state)
{
    (void)state;
    put_large("large.ini", 20000);
    put_large("half1.ini", 32999);
    put_large("half2.ini", 32999);
#define RKG " --set sim.integrator=rkg --set sim.rkg_step=1e-5"
#define RKG_LONG " --set sim.integrator=rkg --set sim.rkg_step=1e-6 --set sim.end=100"
    static const struct {
        const char *args, *text, *out;
    } cmds[] = {
        {"simulate large.ini --scenario all --format csv --set sim.sample=1e-4",
         "time-history samples", NULL},
        {"simulate large.ini --scenario broken --format csv --set sim.sample=5e-5 "
         "--set sim.end=100", "2000000 time-history samples", NULL},
        {"plot large.ini --scenario all --figure force --set sim.sample=1e-4 -o bud.png",
         "time-history samples", "bud.png"},
        {"report large.ini --set sim.sample=1e-4 -o bud.pdf", "time-history samples", "bud.pdf"},
        {"figures large.ini -o bud-figs --set sim.sample=1e-4", "time-history samples", "bud-figs"},
        {"check large.ini --baseline bud-base --update --figures --set sim.sample=1e-4",
         "time-history samples", "bud-base"},
        {"simulate large.ini --scenario all" RKG, "Runge-Kutta-Gill steps", NULL},
        {"montecarlo large.ini --scenario all" RKG, "Runge-Kutta-Gill steps", NULL},
        {"fit large.ini --scenario broken --dt 0.1 --e 0.3" RKG_LONG,
         "1e+08 Runge-Kutta-Gill steps", NULL},
        {"simulate half1.ini half2.ini --scenario all", "more than the 65536 cases", NULL},
        {"check half1.ini half2.ini --baseline bud-base", "more than the 65536 cases", "bud-base"},
    };
#undef RKG
#undef RKG_LONG
    for (size_t i = 0; i < sizeof cmds / sizeof cmds[0]; i++) {
        int st;
        char *e;
        char *out = run(cmds[i].args, &st, &e, NULL);
        if (st != 2 || !strstr(e, cmds[i].text) || strstr(e, "struck.mass"))
            print_error("%s: exit %d, stderr %s (want 2, \"%s\")\n", cmds[i].args, st, e,
                        cmds[i].text);
        assert_int_equal(st, 2);
        assert_non_null(strstr(e, cmds[i].text));
        assert_null(strstr(e, "struck.mass"));
        if (cmds[i].out && exists_in(cmds[i].out))
            print_error("%s: left %s behind\n", cmds[i].args, cmds[i].out);
        if (cmds[i].out)
            assert_false(exists_in(cmds[i].out));
        free(out);
        free(e);
    }
    /* the paper's figures: 1e-6 s over the default 0.6 s is 6e5 samples a
     * case, for every case of templates/brach2003.ini */
    expect("figures -o pfigs --set sim.sample=1e-6", 2, "time-history samples", "sim.sample");
    assert_false(exists_in("pfigs"));
    /* within the budgets the same file runs, one scenario built */
    expect("simulate large.ini --scenario s19999 --format csv", 0, NULL, NULL);
}

/* n copies of c. */
static char *repeat(char c, size_t n)
{
    char *s = malloc(n + 1);
    assert_non_null(s);
    memset(s, c, n);
    s[n] = '\0';
    return s;
}

/* Text the report prints is printed whole or refused, never cut: who signs
 * (--analyst, --credentials, --firm at most 159 characters and
 * --case-number at most 63, the lengths of the case file's [report] keys,
 * README "Errors"; the template's @analyst and @firm likewise), a case's
 * notes wherever a template puts them, and --figures DIR. */
static void report_texts_never_cut(void **state)
{
    (void)state;
    char *a5000 = repeat('A', 5000), *a160 = repeat('A', 160);
    char *a159 = repeat('A', 159), *c159 = repeat('C', 159), *f159 = repeat('F', 159);
    char *n63 = repeat('7', 63), *n64 = repeat('7', 64);
    char args[8000];
    const struct {
        const char *opt, *value, *limit;
    } over[] = {
        {"--analyst", a5000, "at most 159"}, {"--analyst", a160, "at most 159"},
        {"--credentials", a160, "at most 159"}, {"--firm", a160, "at most 159"},
        {"--case-number", n64, "at most 63"},
    };
    for (size_t i = 0; i < sizeof over / sizeof over[0]; i++) {
        snprintf(args, sizeof args, "report %s '%s' -o long.pdf", over[i].opt, over[i].value);
        expect(args, 2, over[i].opt, over[i].limit);
        assert_false(exists_in("long.pdf"));
    }
    /* at the limits every character is there: the PDF's author is
     * "analyst, credentials, firm" */
    snprintf(args, sizeof args,
             "report --analyst '%s' --credentials '%s' --firm '%s' --case-number '%s' -o long.pdf",
             a159, c159, f159, n63);
    expect(args, 0, NULL, NULL);
    char cmd[1024], want[600];
    snprintf(cmd, sizeof cmd, "pdfinfo '%s/long.pdf'", dir);
    char *info = cp_test_run(cmd, NULL);
    snprintf(want, sizeof want, "%s, %s, %s\n", a159, c159, f159);
    if (!strstr(info, want))
        print_error("pdfinfo: %s\n", info);
    assert_non_null(strstr(info, want));
    free(info);
    snprintf(cmd, sizeof cmd, "pdftotext '%s/long.pdf' -", dir);
    char *text = cp_test_run(cmd, NULL);
    assert_non_null(strstr(text, n63));
    free(text);

    /* the template's signer likewise, naming its line */
    char tmpl[400];
    snprintf(tmpl, sizeof tmpl, "@firm ok\n@analyst %s\n@section scenarios\n@heading x\n", a160);
    put("signer.tmpl", tmpl);
    expect("report --template signer.tmpl -o long2.pdf", 2, "signer.tmpl:2:", "at most 159");
    assert_false(exists_in("long2.pdf"));

    /* notes of 331 words (some 2000 characters, within the 2047 of
     * case.notes): whole in a paragraph; in the document's title (at most
     * 511) the report fails instead of cutting them */
    char notes[4096] = "";
    size_t o = 0;
    for (int w = 0; w < 330; w++)
        o += (size_t)snprintf(notes + o, sizeof notes - o, "%sw%04d", w == 0 ? ""
                              : w % 20 == 0 ? "\n  " : " ", w);
    snprintf(notes + o, sizeof notes - o, " END");
    char ini[8192];
    snprintf(ini, sizeof ini,
             "[case]\nname = base\nnotes = %s\n[struck]\nmass = 1287 kg\nspeed = 0\n"
             "[striking]\nmass = 1637 kg\nspeed = 1.08 m/s\n[contact]\nk = 73 kN/m\n"
             "cd = 96000\nd = 3\n", notes);
    put("notes.ini", ini);
    put("para.tmpl", "@section scenarios\n@heading {scenario.name}\nNotes: {scenario.notes}\n");
    put("title.tmpl", "@document {scenario.notes}\n@section scenarios\n@heading x\n");
    expect("report notes.ini --template para.tmpl -o notes.pdf", 0, NULL, NULL);
    snprintf(cmd, sizeof cmd, "pdftotext '%s/notes.pdf' - | tr -s ' \\n' '  '", dir);
    text = cp_test_run(cmd, NULL);
    for (int w = 0; w < 330; w++) {
        char word[16];
        snprintf(word, sizeof word, "w%04d", w);
        if (!strstr(text, word))
            print_error("%s missing from the notes in the report\n", word);
        assert_non_null(strstr(text, word));
    }
    assert_non_null(strstr(text, "w0329 END"));
    free(text);
    expect("report notes.ini --template title.tmpl -o notes2.pdf", 2, "nothing was cut", "511");
    assert_false(exists_in("notes2.pdf"));

    /* --figures DIR: DIR/NAME.png (NAME.png up to 163 characters) must fit
     * a path of 4095 characters */
    char figdir[4100];
    o = 0;
    for (int k = 0; k < 26; k++) /* 5 + 25 x 160 = 4005 characters */
        o += (size_t)snprintf(figdir + o, sizeof figdir - o, "%s/", k ? a159 : "deep");
    snprintf(args, sizeof args, "report --figures '%s' -o long3.pdf", figdir);
    expect(args, 2, "--figures", "at most");
    assert_false(exists_in("long3.pdf"));
    assert_false(exists_in("deep"));
    free(a5000);
    free(a160);
    free(a159);
    free(c159);
    free(f159);
    free(n63);
    free(n64);
}

/* A file size limit (ulimit -f, in 512-byte blocks: 20 is 10 KiB, less
 * than any report or figure) stops a write. By default the kernel's
 * SIGXFSZ ends the command (a shell shows 128 + SIGXFSZ); ignored, the
 * write fails with EFBIG (exit 2). Either way no temporary file and no new
 * output is left, and an earlier output keeps its content. */
static void file_size_limit_leaves_nothing(void **state)
{
    (void)state;
    char sub[512];
    snprintf(sub, sizeof sub, "%s/fsz", dir);
    assert_int_equal(mkdir(sub, 0755), 0);
    put("fsz/r.pdf", "OLD");
    static const struct {
        const char *trap, *args;
    } cmds[] = {
        {"", "report -o fsz/r.pdf"},
        {"", "plot --figure summary -o fsz/p.png"},
        {"trap '' XFSZ; ", "report -o fsz/r.pdf"},
        {"trap '' XFSZ; ", "plot --figure summary -o fsz/p.png"},
    };
    for (size_t i = 0; i < sizeof cmds / sizeof cmds[0]; i++) {
        char cmd[8192];
        /* no core file from the default action */
        snprintf(cmd, sizeof cmd, "cd '%s' && sh -c \"%sulimit -c 0; ulimit -f 20; exec '%s' %s\"",
                 dir, cmds[i].trap, cp_test_bin(), cmds[i].args);
        int st;
        char *e;
        char *out = cp_test_run_split(cmd, &st, &e);
        int want = cmds[i].trap[0] ? 2 : 128 + SIGXFSZ;
        if (st != want || hidden_files("fsz") != 0)
            print_error("%s\n  exit %d (want %d), %d temporary files, stderr: %s\n", cmd, st,
                        want, hidden_files("fsz"), e);
        assert_int_equal(st, want);
        if (cmds[i].trap[0])
            assert_non_null(strstr(e, "File too large"));
        assert_int_equal(hidden_files("fsz"), 0);
        assert_false(exists_in("fsz/p.png"));
        size_t n;
        char *old = slurp_in("fsz/r.pdf", &n);
        assert_non_null(old);
        assert_int_equal(n, 3);
        assert_memory_equal(old, "OLD", 3);
        free(old);
        free(out);
        free(e);
    }
}

/* JSON number at "key": of the first vehicle object named who. */
static double vehicle_mass(const char *json, const char *who)
{
    json_error_t je;
    json_t *root = json_loads(json, 0, &je);
    assert_non_null(root);
    json_t *sc = json_array_get(json_object_get(root, "scenarios"), 0);
    json_t *input = json_object_get(sc, "inputs");
    json_t *v = json_object_get(input, who);
    assert_non_null(v);
    double m = json_number_value(json_object_get(v, "mass"));
    json_decref(root);
    return m;
}

/* 6. A long --set value is read whole or refused, never cut. */
static void long_set_values_not_cut(void **state)
{
    (void)state;
    /* "1500" + 1100 spaces + "lb": 1500 lb = 1500 x 0.45359237 kg */
    char args[2048];
    int o = snprintf(args, sizeof args, "simulate --format json --set 'struck.mass=1500");
    for (int i = 0; i < 1100; i++)
        args[o++] = ' ';
    snprintf(args + o, sizeof args - (size_t)o, "lb'");
    int st;
    char *e;
    char *out = run(args, &st, &e, NULL);
    assert_int_equal(st, 0);
    assert_rel(vehicle_mass(out, "struck"), 1500.0 * 0.45359237, 1e-9);
    free(out);
    free(e);

    /* case.notes: 2047 characters as in a file, 2048 refused naming the key
     * and the limit */
    static char big[4200];
    o = snprintf(big, sizeof big, "simulate --set 'case.notes=");
    for (int i = 0; i < 2048; i++)
        big[o++] = 'n';
    snprintf(big + o, sizeof big - (size_t)o, "'");
    expect(big, 2, "case.notes", "2047");
    big[o - 1] = '\'';
    big[o] = '\0';
    expect(big, 0, NULL, NULL);
    /* a title longer than its field: the key and its limit */
    o = snprintf(big, sizeof big, "simulate --set 'case.title=");
    for (int i = 0; i < 300; i++)
        big[o++] = 't';
    snprintf(big + o, sizeof big - (size_t)o, "'");
    expect(big, 2, "case.title", "at most 159");
}

/* 7. The Runge-Kutta-Gill integrator reaches sim.end at every step the
 * case allows, and a run stopped by its step limit says where it stopped. */
static void rkg_small_steps(void **state)
{
    (void)state;
    int st;
    char *e;
    char *ref = run("simulate --format json", &st, &e, NULL);
    assert_int_equal(st, 0);
    free(e);
    char *out = run("simulate --format json --set sim.integrator=rkg --set sim.rkg_step=1e-6",
                    &st, &e, NULL);
    if (st != 0)
        print_error("rkg_step 1e-6: exit %d: %s\n", st, e);
    assert_int_equal(st, 0);
    free(e);
    /* same contact duration as the adaptive integrator (both converged) */
    json_error_t je;
    json_t *a = json_loads(ref, 0, &je), *b = json_loads(out, 0, &je);
    assert_non_null(a);
    assert_non_null(b);
    json_t *na = json_object_get(json_array_get(json_object_get(a, "scenarios"), 0), "nonlinear");
    json_t *nb = json_object_get(json_array_get(json_object_get(b, "scenarios"), 0), "nonlinear");
    assert_rel(json_number_value(json_object_get(nb, "dt")),
               json_number_value(json_object_get(na, "dt")), 1e-5);
    json_decref(a);
    json_decref(b);
    free(ref);
    free(out);

    /* With sim.end = 10 us the limit is max(sim.max_steps = 10,
     * 2 x 1 + 2000) = 2002 steps of 10 us: the run stops at t = 0.02002 s,
     * in contact, with the crush it has there (not the state at t = 0). */
    out = run("simulate --set sim.integrator=rkg --set sim.rkg_step=1e-5 --set sim.end=1e-5 "
              "--set sim.sample=1e-5 --set sim.max_steps=10", &st, &e, NULL);
    assert_int_equal(st, 1);
    const char *p = strstr(e, "still in contact at t = ");
    assert_non_null(p);
    double t = strtod(p + strlen("still in contact at t = "), NULL);
    assert_rel(t, 2002 * 1e-5, 1e-9);
    const char *c = strstr(e, "crush ");
    assert_non_null(c);
    assert_true(strtod(c + 6, NULL) > 0.0);
    assert_non_null(strstr(e, "step limit of 2002 steps"));
    free(out);
    free(e);
}

/* 8. Replacing a product keeps its mode; a dangling link is refused. */
static void replace_keeps_mode(void **state)
{
    (void)state;
    put("p.png", "old");
    char path[512];
    snprintf(path, sizeof path, "%s/p.png", dir);
    assert_int_equal(chmod(path, 0600), 0);
    expect("plot --figure force -o p.png", 0, NULL, NULL);
    struct stat st;
    assert_int_equal(stat(path, &st), 0);
    assert_int_equal(st.st_mode & 07777, 0600);
    assert_true(st.st_size > 1000);

    char link[512];
    snprintf(link, sizeof link, "%s/dangling.png", dir);
    assert_int_equal(symlink("nowhere/target.png", link), 0);
    expect("plot --figure force -o dangling.png", 2, "symbolic link", NULL);
    assert_int_equal(lstat(link, &st), 0);
    assert_true(S_ISLNK(st.st_mode));
}

/* 9. A template that expands to too many items is refused before any run. */
static void template_cost_capped(void **state)
{
    (void)state;
    char path[512];
    snprintf(path, sizeof path, "%s/many.tmpl", dir);
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    fputs("@section scenarios\n@heading {scenario.name}\n", f);
    for (int i = 0; i < 201; i++)
        fputs("@figure force\n", f);
    assert_int_equal(fclose(f), 0);
    int st;
    char *e;
    double secs;
    char *out = run("report --template many.tmpl -o many.pdf", &st, &e, &secs);
    if (st != 2 || !strstr(e, "many.tmpl:27:"))
        print_error("exit %d: %s\n", st, e);
    assert_int_equal(st, 2);
    /* line 27 holds the 25th figure: one past the 24 allowed */
    assert_non_null(strstr(e, "many.tmpl:27:"));
    assert_non_null(strstr(e, "at most 24"));
    assert_true(secs < 2.0);
    free(out);
    free(e);
    assert_false(exists_in("many.pdf"));
}

/* 10. Help into a full device fails; fit names its out-of-range argument. */
static void minor_defects(void **state)
{
    (void)state;
    expect("--help > /dev/full", 2, "No space left", NULL);
    expect("--version > /dev/full", 2, "No space left", NULL);
    expect("simulate --help > /dev/full", 2, "No space left", NULL);
    expect("fit --dt 1e-300 --e 0.2", 2, "--dt 1e-300", "too short");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(failed_report_keeps_earlier_report),
        cmocka_unit_test(failed_report_removes_the_directories_it_made),
        cmocka_unit_test(inputs_that_are_not_case_files),
        cmocka_unit_test(one_scenario_is_built_alone),
        cmocka_unit_test(sampling_budget_checked_first),
        cmocka_unit_test(budgets_before_any_case_is_built),
        cmocka_unit_test(long_set_values_not_cut),
        cmocka_unit_test(report_texts_never_cut),
        cmocka_unit_test(file_size_limit_leaves_nothing),
        cmocka_unit_test(rkg_small_steps),
        cmocka_unit_test(replace_keeps_mode),
        cmocka_unit_test(template_cost_capped),
        cmocka_unit_test(minor_defects),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
