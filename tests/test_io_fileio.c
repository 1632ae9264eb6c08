/*
 * test_io_fileio.c — output files (fileio.h): a regular file is replaced
 * only when the new one is complete; a device or FIFO is written through and
 * never replaced; a symbolic link keeps naming the file it names.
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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(regular_file_replaced_on_commit),
        cmocka_unit_test(missing_directory_is_an_error),
        cmocka_unit_test(fifo_written_through),
        cmocka_unit_test(full_device_reports_its_error),
        cmocka_unit_test(symlink_kept),
    };
    return cmocka_run_group_tests_name("io_fileio", tests, setup, teardown);
}
