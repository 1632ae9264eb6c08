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
#include <signal.h>
#include <sys/wait.h>
#include <time.h>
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

/* Replacing a file keeps its permission bits; a new file gets 0666 less
 * the umask. */
static void mode_kept_on_replace(void **state)
{
    (void)state;
    char path[512], fresh[512];
    snprintf(path, sizeof path, "%s/private.pdf", dir);
    snprintf(fresh, sizeof fresh, "%s/fresh.pdf", dir);
    put(path, "old");
    assert_int_equal(chmod(path, 0640), 0);
    cp_atomic a;
    cp_error err;
    assert_int_equal(cp_atomic_begin(&a, path, &err), CP_OK);
    fputs("new", a.fp);
    assert_int_equal(cp_atomic_commit(&a, &err), CP_OK);
    struct stat st;
    assert_int_equal(stat(path, &st), 0);
    assert_int_equal(st.st_mode & 07777, 0640);
    expect_text(path, "new");

    mode_t mask = umask(022);
    assert_int_equal(cp_atomic_begin(&a, fresh, &err), CP_OK);
    assert_int_equal(cp_atomic_commit(&a, &err), CP_OK);
    umask(mask);
    assert_int_equal(stat(fresh, &st), 0);
    assert_int_equal(st.st_mode & 07777, 0644);
}

/* A link to nothing is refused, and stays a link. */
static void dangling_link_refused(void **state)
{
    (void)state;
    char link[512];
    snprintf(link, sizeof link, "%s/dangling.pdf", dir);
    assert_int_equal(symlink("no/such/file.pdf", link), 0);
    cp_atomic a;
    cp_error err;
    assert_int_equal(cp_atomic_begin(&a, link, &err), CP_ERR_IO);
    assert_non_null(strstr(err.msg, "symbolic link"));
    struct stat st;
    assert_int_equal(lstat(link, &st), 0);
    assert_true(S_ISLNK(st.st_mode));
    assert_int_equal(cp_atomic_open_count(), 0);
}

/* A write error in any file of a set (a full device) is found before any
 * file is renamed: an earlier file is kept, not replaced. */
static void set_write_error_renames_nothing(void **state)
{
    (void)state;
    char sub[512], p[600];
    snprintf(sub, sizeof sub, "%s/setfull", dir);
    assert_int_equal(mkdir(sub, 0777), 0);
    snprintf(p, sizeof p, "%s/report.pdf", sub);
    put(p, "old");
    cp_atomic_set set;
    cp_atomic *a;
    cp_error err;
    cp_atomic_set_init(&set);
    assert_int_equal(cp_atomic_set_begin(&set, p, &a, &err), CP_OK);
    fputs("new", a->fp);
    assert_int_equal(cp_atomic_set_begin(&set, "/dev/full", &a, &err), CP_OK);
    fputs("more", a->fp);
    assert_int_equal(cp_atomic_set_commit(&set, &err), CP_ERR_IO);
    assert_non_null(strstr(err.msg, "/dev/full"));
    expect_text(p, "old");
    assert_int_equal(dot_files(sub), 0);
    assert_int_equal(cp_atomic_open_count(), 0);
}

/* SIGTERM, SIGINT and SIGHUP remove every temporary file of the process
 * and end it by that signal; a file committed before stays. */
static void signals_remove_temporaries(void **state)
{
    (void)state;
    static const int sigs[] = {SIGTERM, SIGINT, SIGHUP};
    for (size_t k = 0; k < 3; k++) {
        char sub[512], done[600], p[3][600];
        snprintf(sub, sizeof sub, "%s/sig%zu", dir, k);
        assert_int_equal(mkdir(sub, 0777), 0);
        snprintf(done, sizeof done, "%s/done.png", sub);
        for (int i = 0; i < 3; i++)
            snprintf(p[i], sizeof p[i], "%s/p%d.png", sub, i);
        pid_t pid = fork();
        assert_true(pid >= 0);
        if (pid == 0) {
            cp_atomic_install_signal_cleanup();
            cp_error err;
            cp_atomic d, one;
            cp_atomic_set set;
            cp_atomic *a;
            if (cp_atomic_begin(&d, done, &err) != CP_OK || cp_atomic_commit(&d, &err) != CP_OK)
                _exit(3);
            if (cp_atomic_begin(&one, p[0], &err) != CP_OK)
                _exit(3);
            fputs("partial", one.fp);
            cp_atomic_set_init(&set);
            for (int i = 1; i < 3; i++)
                if (cp_atomic_set_begin(&set, p[i], &a, &err) != CP_OK)
                    _exit(3);
            if (cp_atomic_open_count() != 3 || dot_files(sub) != 3)
                _exit(4);
            kill(getpid(), sigs[k]);
            _exit(5); /* not reached: the signal ends the process */
        }
        int status;
        assert_int_equal(waitpid(pid, &status, 0), pid);
        if (!WIFSIGNALED(status))
            print_error("child exited %d instead of being ended by signal %d\n",
                        WEXITSTATUS(status), sigs[k]);
        assert_true(WIFSIGNALED(status));
        assert_int_equal(WTERMSIG(status), sigs[k]);
        assert_int_equal(dot_files(sub), 0);
        for (int i = 0; i < 3; i++)
            assert_false(exists(p[i]));
        assert_true(exists(done));
    }
}

static double secs_since(const struct timespec *t0)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)(t.tv_sec - t0->tv_sec) + 1e-9 * (double)(t.tv_nsec - t0->tv_nsec);
}

/* Input files: regular files within the size limit only, refused at once. */
static void read_refuses_what_is_not_a_file(void **state)
{
    (void)state;
    char fifo[512], f100[512], f101[512];
    snprintf(fifo, sizeof fifo, "%s/in.fifo", dir);
    snprintf(f100, sizeof f100, "%s/f100", dir);
    snprintf(f101, sizeof f101, "%s/f101", dir);
    assert_int_equal(mkfifo(fifo, 0600), 0);
    char text[102];
    memset(text, 'a', 101);
    text[101] = '\0';
    put(f101, text);
    text[100] = '\0';
    put(f100, text);
    static const struct {
        const char *path;
        cp_status st;
        const char *msg;
    } cases[] = {
        {"/dev/zero", CP_ERR_IO, "character device"},
        {"/dev/null", CP_ERR_IO, "character device"},
        {NULL, CP_ERR_IO, "pipe"},          /* the FIFO, no writer */
        {"/", CP_ERR_IO, "is a directory"},
        {"", CP_ERR_IO, "cannot open"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const char *path = cases[i].path ? cases[i].path : fifo;
        char *data = (char *)1;
        size_t len = 7;
        cp_error err;
        struct timespec t0;
        clock_gettime(CLOCK_MONOTONIC, &t0);
        assert_int_equal(cp_read_file_max(path, 100, &data, &len, &err), cases[i].st);
        assert_true(secs_since(&t0) < 1.0);
        assert_null(data);
        assert_int_equal(len, 0);
        if (!strstr(err.msg, cases[i].msg))
            print_error("%s: %s (want \"%s\")\n", path, err.msg, cases[i].msg);
        assert_non_null(strstr(err.msg, cases[i].msg));
    }
    char *data;
    size_t len;
    cp_error err;
    assert_int_equal(cp_read_file_max(f100, 100, &data, &len, &err), CP_OK);
    assert_int_equal(len, 100);
    assert_int_equal(data[100], '\0');
    free(data);
    assert_int_equal(cp_read_file_max(f101, 100, &data, &len, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "larger than 100 bytes"));
    assert_int_equal(cp_read_file_max(f101, (size_t)16 << 20, &data, NULL, &err), CP_OK);
    free(data);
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
        cmocka_unit_test(mode_kept_on_replace),
        cmocka_unit_test(dangling_link_refused),
        cmocka_unit_test(set_write_error_renames_nothing),
        cmocka_unit_test(signals_remove_temporaries),
        cmocka_unit_test(read_refuses_what_is_not_a_file),
    };
    return cmocka_run_group_tests_name("io_fileio", tests, setup, teardown);
}
