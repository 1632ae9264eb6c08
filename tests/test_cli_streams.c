/* test_cli_streams.c — standard output and -o FILE for the commands that
 * print data: the same bytes either way, a figure or report on standard
 * output only with its format named, and figures (many files) refused. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <cmocka.h>

#include "support/testutil.h"

static char dir[] = "/tmp/cp_test_streams_XXXXXX";

static int setup(void **state)
{
    (void)state;
    return mkdtemp(dir) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    free(cp_test_run(cmd, NULL));
    return 0;
}

/* Run "crashpulse ARGS" in dir with stdout into file name; exit status. */
static int run_to(const char *args, const char *name)
{
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "cd '%s' && SOURCE_DATE_EPOCH=1700000000 '%s' %s > '%s' 2>err.txt",
             dir, cp_test_bin(), args, name);
    int st;
    free(cp_test_run(cmd, &st));
    return st;
}

static char *path_of(const char *name, char *buf, size_t n)
{
    snprintf(buf, n, "%s/%s", dir, name);
    return buf;
}

static void same_bytes_on_stdout_and_in_a_file(void **state)
{
    (void)state;
    char a[512], b[512];
    assert_int_equal(run_to("simulate --format json", "s1.json"), 0);
    assert_int_equal(run_to("simulate --format json -o s2.json", "empty1"), 0);
    cp_test_assert_same_bytes(path_of("s1.json", a, sizeof a), path_of("s2.json", b, sizeof b));
    assert_int_equal(run_to("fit --dt 0.186 --e 0.228", "f1.txt"), 0);
    assert_int_equal(run_to("fit --dt 0.186 --e 0.228 -o f2.txt", "empty2"), 0);
    cp_test_assert_same_bytes(path_of("f1.txt", a, sizeof a), path_of("f2.txt", b, sizeof b));
    char tr[1024];
    snprintf(tr, sizeof tr, "trace '%s/data/nhtsa-10146/v10146.EV5' --channel 93 --format json",
             cp_test_dir());
    assert_int_equal(run_to(tr, "t1.json"), 0);
    size_t k = strlen(tr);
    snprintf(tr + k, sizeof tr - k, " -o t2.json");
    assert_int_equal(run_to(tr, "empty5"), 0);
    cp_test_assert_same_bytes(path_of("t1.json", a, sizeof a), path_of("t2.json", b, sizeof b));
    assert_int_equal(run_to("plot --figure force -o p.png", "empty3"), 0);
    assert_int_equal(run_to("plot --figure force -o - --format png", "p-stdout.png"), 0);
    cp_test_assert_same_bytes(path_of("p.png", a, sizeof a),
                              path_of("p-stdout.png", b, sizeof b));
    assert_int_equal(run_to("report -o r.pdf", "empty4"), 0);
    assert_int_equal(run_to("report -o -", "r-stdout.pdf"), 0);
    cp_test_assert_same_bytes(path_of("r.pdf", a, sizeof a),
                              path_of("r-stdout.pdf", b, sizeof b));
    /* nothing named "-" was made */
    struct stat sb;
    assert_int_not_equal(stat(path_of("-", a, sizeof a), &sb), 0);
}

static void refused_without_a_format_or_for_many_files(void **state)
{
    (void)state;
    char a[512];
    struct stat sb;
    assert_int_equal(run_to("plot --figure force -o -", "none1"), 2);
    assert_int_equal(stat(path_of("none1", a, sizeof a), &sb), 0);
    assert_int_equal(sb.st_size, 0);
    assert_int_equal(run_to("plot --figure force -o - --format bmp", "none2"), 2);
    assert_int_equal(run_to("plot --figure force -o p2.png --format pdf", "none3"), 2);
    assert_int_equal(run_to("figures -o -", "none4"), 2);
    assert_int_not_equal(stat(path_of("-", a, sizeof a), &sb), 0);
    size_t len;
    unsigned char *e = cp_test_slurp(path_of("err.txt", a, sizeof a), &len);
    assert_non_null(e);
    assert_non_null(strstr((char *)e, "many files"));
    free(e);
    /* a failed write to -o FILE leaves no file */
    assert_int_equal(run_to("simulate --set struck.mass=-1 -o bad.json", "none5"), 2);
    assert_int_not_equal(stat(path_of("bad.json", a, sizeof a), &sb), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(same_bytes_on_stdout_and_in_a_file),
        cmocka_unit_test(refused_without_a_format_or_for_many_files),
    };
    return cmocka_run_group_tests_name("cli_streams", tests, setup, teardown);
}
