/*
 * test_io_fileio.c — output files (fileio.h): a regular file is replaced
 * only when the new one is complete; a device or FIFO is written through and
 * never replaced; a symbolic link keeps naming the file it names; a set of
 * files appears all at once or not at all; directories are made as by
 * mkdir -p and removed again.
 */
#include "support/testutil.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "crashpulse/fileio.h"

static char dir[] = "/tmp/crashpulse-fileio-XXXXXX";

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

static void put(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    fputs(text, f);
    assert_int_equal(fclose(f), 0);
}

static void expect_text(const char *path, const char *text)
{
    size_t n;
    unsigned char *d = cp_test_slurp(path, &n);
    assert_non_null(d);
    assert_int_equal(n, strlen(text));
    assert_memory_equal(d, text, n);
    free(d);
}

/* Nothing of the new file is visible until commit; abort keeps the old. */
static void regular_file_replaced_on_commit(void **state)
{
    (void)state;
    char path[512];
    snprintf(path, sizeof path, "%s/out.txt", dir);
    put(path, "old");
    cp_atomic a;
    cp_error err;
    assert_int_equal(cp_atomic_begin(&a, path, &err), CP_OK);
    assert_int_equal(a.through, 0);
    fputs("new contents", a.fp);
    expect_text(path, "old");
    cp_atomic_abort(&a);
    expect_text(path, "old");
    assert_int_equal(cp_atomic_begin(&a, path, &err), CP_OK);
    fputs("new contents", a.fp);
    assert_int_equal(cp_atomic_commit(&a, &err), CP_OK);
    expect_text(path, "new contents");
}

static void missing_directory_is_an_error(void **state)
{
    (void)state;
    char path[512];
    snprintf(path, sizeof path, "%s/no/such/dir/out.txt", dir);
    cp_atomic a;
    cp_error err;
    assert_int_equal(cp_atomic_begin(&a, path, &err), CP_ERR_IO);
    assert_non_null(strstr(err.msg, "does not exist"));
    assert_int_equal(cp_atomic_begin(&a, dir, &err), CP_ERR_IO);
    assert_non_null(strstr(err.msg, "is a directory"));
}

/* A FIFO gets the bytes and stays a FIFO (a rename would have put a regular
 * file in its place). The test holds the reading end open itself. */
static void fifo_written_through(void **state)
{
    (void)state;
    char path[512];
    snprintf(path, sizeof path, "%s/pipe.png", dir);
    assert_int_equal(mkfifo(path, 0600), 0);
    int rd = open(path, O_RDONLY | O_NONBLOCK);
    assert_true(rd >= 0);
    cp_atomic a;
    cp_error err;
    assert_int_equal(cp_atomic_begin(&a, path, &err), CP_OK);
    assert_int_equal(a.through, 1);
    fputs("through the pipe", a.fp);
    assert_int_equal(cp_atomic_commit(&a, &err), CP_OK);
    char buf[64] = {0};
    ssize_t got = read(rd, buf, sizeof buf - 1);
    close(rd);
    assert_int_equal(got, (ssize_t)strlen("through the pipe"));
    assert_string_equal(buf, "through the pipe");
    struct stat st;
    assert_int_equal(lstat(path, &st), 0);
    assert_true(S_ISFIFO(st.st_mode));
}

/* /dev/full: its ENOSPC is reported and the device node is still there. */
static void full_device_reports_its_error(void **state)
{
    (void)state;
    struct stat st;
    if (stat("/dev/full", &st) != 0 || !S_ISCHR(st.st_mode))
        skip();
    cp_atomic a;
    cp_error err;
    assert_int_equal(cp_atomic_begin(&a, "/dev/full", &err), CP_OK);
    static char block[1 << 16];
    memset(block, 'x', sizeof block);
    fwrite(block, 1, sizeof block, a.fp);
    assert_int_equal(cp_atomic_commit(&a, &err), CP_ERR_IO);
    assert_non_null(strstr(err.msg, strerror(ENOSPC)));
    assert_int_equal(stat("/dev/full", &st), 0);
    assert_true(S_ISCHR(st.st_mode));
}

/* Through a symbolic link the named file is replaced and the link stays. */
static void symlink_kept(void **state)
{
    (void)state;
    char target[512], link[512];
    snprintf(target, sizeof target, "%s/target.pdf", dir);
    snprintf(link, sizeof link, "%s/link.pdf", dir);
    put(target, "old");
    assert_int_equal(symlink(target, link), 0);
    cp_atomic a;
    cp_error err;
    assert_int_equal(cp_atomic_begin(&a, link, &err), CP_OK);
    fputs("via the link", a.fp);
    assert_int_equal(cp_atomic_commit(&a, &err), CP_OK);
    struct stat st;
    assert_int_equal(lstat(link, &st), 0);
    assert_true(S_ISLNK(st.st_mode));
    expect_text(target, "via the link");
}

static int exists(const char *path)
{
    struct stat st;
    return lstat(path, &st) == 0;
}

/* Entries of d whose name starts with a dot (cp_atomic's temporaries). */
static int dot_files(const char *d)
{
    char cmd[600];
    snprintf(cmd, sizeof cmd, "ls -A '%s' | grep -c '^\\.' || true", d);
    int st;
    char *out = cp_test_run(cmd, &st);
    int n = atoi(out);
    free(out);
    return n;
}

/* Nothing of a set shows before commit; abort leaves the old file. */
static void set_all_or_nothing(void **state)
{
    (void)state;
    char sub[512], p[3][600];
    snprintf(sub, sizeof sub, "%s/set", dir);
    assert_int_equal(mkdir(sub, 0777), 0);
    for (int i = 0; i < 3; i++)
        snprintf(p[i], sizeof p[i], "%s/f%d.txt", sub, i);
    put(p[1], "old");
    cp_atomic_set set;
    cp_atomic *a;
    cp_error err;
    for (int round = 0; round < 2; round++) {
        cp_atomic_set_init(&set);
        for (int i = 0; i < 3; i++) {
            assert_int_equal(cp_atomic_set_begin(&set, p[i], &a, &err), CP_OK);
            fprintf(a->fp, "new %d", i);
        }
        assert_false(exists(p[0]));
        expect_text(p[1], "old");
        if (round == 0) {
            cp_atomic_set_abort(&set);
            assert_false(exists(p[0]));
            assert_false(exists(p[2]));
            expect_text(p[1], "old");
            assert_int_equal(dot_files(sub), 0);
        } else {
            assert_int_equal(cp_atomic_set_commit(&set, &err), CP_OK);
            expect_text(p[0], "new 0");
            expect_text(p[1], "new 1");
            expect_text(p[2], "new 2");
        }
    }
    /* a path that cannot be begun adds nothing to the set */
    cp_atomic_set_init(&set);
    assert_int_equal(cp_atomic_set_begin(&set, sub, &a, &err), CP_ERR_IO);
    assert_null(a);
    assert_int_equal(set.n, 0);
    cp_atomic_set_abort(&set);
}

/* A rename that fails at commit (the second name became a directory
 * meanwhile): the first file, new, is taken away again, the third never
 * appears, no temporary file stays. */
static void set_commit_failure_rolls_back(void **state)
{
    (void)state;
    char sub[512], p[3][600];
    snprintf(sub, sizeof sub, "%s/setfail", dir);
    assert_int_equal(mkdir(sub, 0777), 0);
    for (int i = 0; i < 3; i++)
        snprintf(p[i], sizeof p[i], "%s/g%d.txt", sub, i);
    cp_atomic_set set;
    cp_atomic *a;
    cp_error err;
    cp_atomic_set_init(&set);
    for (int i = 0; i < 3; i++) {
        assert_int_equal(cp_atomic_set_begin(&set, p[i], &a, &err), CP_OK);
        fputs("x", a->fp);
    }
    assert_int_equal(mkdir(p[1], 0777), 0); /* no file is renamed over a directory */
    assert_int_equal(cp_atomic_set_commit(&set, &err), CP_ERR_IO);
    assert_non_null(strstr(err.msg, "g1.txt"));
    assert_false(exists(p[0]));
    assert_false(exists(p[2]));
    assert_int_equal(dot_files(sub), 0);
}

static void make_dirs_like_mkdir_p(void **state)
{
    (void)state;
    char d[600], deep[700], f[700];
    cp_error err;
    size_t made = 99;
    snprintf(d, sizeof d, "%s/mk", dir);
    snprintf(deep, sizeof deep, "%s//a/b/", d);
    assert_int_equal(cp_make_dirs(deep, &made, &err), CP_OK);
    assert_int_equal(made, 3); /* mk, a, b */
    snprintf(f, sizeof f, "%s/a/b", d);
    struct stat st;
    assert_int_equal(stat(f, &st), 0);
    assert_true(S_ISDIR(st.st_mode));
    assert_int_equal(cp_make_dirs(deep, &made, &err), CP_OK);
    assert_int_equal(made, 0); /* all there already */
    assert_int_equal(cp_make_dirs(dir, NULL, &err), CP_OK);

    /* removed again: the three it made, not the directory above them */
    cp_remove_made_dirs(deep, 3);
    assert_false(exists(d));
    assert_true(exists(dir));

    /* a file in the way: CP_ERR_IO naming it, nothing made */
    snprintf(f, sizeof f, "%s/plain", dir);
    put(f, "x");
    assert_int_equal(cp_make_dirs(f, &made, &err), CP_ERR_IO);
    assert_non_null(strstr(err.msg, "not a directory"));
    snprintf(deep, sizeof deep, "%s/plain/sub/deeper", dir);
    assert_int_equal(cp_make_dirs(deep, &made, &err), CP_ERR_IO);
    assert_non_null(strstr(err.msg, "plain: exists and is not a directory"));
    assert_int_equal(made, 0);

    /* a directory with something in it is never removed */
    snprintf(d, sizeof d, "%s/busy/inner", dir);
    assert_int_equal(cp_make_dirs(d, &made, &err), CP_OK);
    assert_int_equal(made, 2);
    snprintf(f, sizeof f, "%s/busy/inner/file", dir);
    put(f, "x");
    cp_remove_made_dirs(d, made);
    assert_true(exists(f));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(regular_file_replaced_on_commit),
        cmocka_unit_test(missing_directory_is_an_error),
        cmocka_unit_test(fifo_written_through),
        cmocka_unit_test(full_device_reports_its_error),
        cmocka_unit_test(symlink_kept),
        cmocka_unit_test(set_all_or_nothing),
        cmocka_unit_test(set_commit_failure_rolls_back),
        cmocka_unit_test(make_dirs_like_mkdir_p),
    };
    return cmocka_run_group_tests_name("io_fileio", tests, setup, teardown);
}
