/* test_base_path.c — cp_path_relative (fileio.h) on a small tree built here:
 *     R/cases/nhtsa/      (a case file's directory)
 *     R/data/test.EV5
 *     R/data2/x           (shares the prefix "data" but is not under data/)
 *     R/link -> cases     (a symbolic link, resolved before comparing)
 * Every expected path is read off that tree by hand. */
#include "support/testutil.h"

#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "crashpulse/fileio.h"

static char root[PATH_MAX];

static void touch(const char *rel)
{
    char p[PATH_MAX + 64];
    snprintf(p, sizeof p, "%s/%s", root, rel);
    FILE *f = fopen(p, "w");
    assert_non_null(f);
    fclose(f);
}

static const char *rel(const char *from, const char *to)
{
    static char out[PATH_MAX];
    char a[PATH_MAX + 64], b[PATH_MAX + 64];
    snprintf(a, sizeof a, "%s/%s", root, from);
    snprintf(b, sizeof b, "%s/%s", root, to);
    const char *r = cp_path_relative(a, b, out, sizeof out);
    return r ? r : "(null)";
}

static int setup(void **state)
{
    (void)state;
    char cmd[PATH_MAX * 2];
    snprintf(root, sizeof root, "%s/out/path-relative", cp_test_dir());
    snprintf(cmd, sizeof cmd,
             "rm -rf '%s' && mkdir -p '%s/cases/nhtsa' '%s/data' '%s/data2' && ln -s cases "
             "'%s/link'",
             root, root, root, root, root);
    return system(cmd) == 0 ? 0 : -1;
}

static void relative_paths(void **state)
{
    (void)state;
    touch("data/test.EV5");
    touch("data2/x");
    touch("cases/nhtsa/case.ini");
    assert_string_equal(rel("cases/nhtsa", "data/test.EV5"), "../../data/test.EV5");
    assert_string_equal(rel("cases", "cases/nhtsa/case.ini"), "nhtsa/case.ini");
    assert_string_equal(rel("data", "data2/x"), "../data2/x");
    assert_string_equal(rel("data", "data"), ".");
    assert_string_equal(rel("cases/nhtsa", "."), "../..");
    /* the dir/../ of a joined path and a symbolic link are resolved first */
    assert_string_equal(rel("link/nhtsa", "cases/nhtsa/../../data/test.EV5"),
                        "../../data/test.EV5");
    assert_string_equal(rel("data", "link/nhtsa/case.ini"), "../cases/nhtsa/case.ini");
}

static void from_the_root(void **state)
{
    (void)state;
    char out[PATH_MAX];
    assert_string_equal(cp_path_relative("/", "/tmp", out, sizeof out), "tmp");
    assert_string_equal(cp_path_relative("/tmp", "/", out, sizeof out), "..");
}

static void refused(void **state)
{
    (void)state;
    char out[8];
    /* a file that does not exist, and a result longer than the buffer */
    assert_null(cp_path_relative(root, "/no/such/file/anywhere", out, sizeof out));
    touch("data/test.EV5");
    char from[PATH_MAX + 32], to[PATH_MAX + 32];
    snprintf(from, sizeof from, "%s/cases/nhtsa", root);
    snprintf(to, sizeof to, "%s/data/test.EV5", root);
    assert_null(cp_path_relative(from, to, out, sizeof out));
    assert_null(cp_path_relative(NULL, to, out, sizeof out));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(relative_paths),
        cmocka_unit_test(from_the_root),
        cmocka_unit_test(refused),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
