/* testutil.c — see testutil.h. */
#include "support/testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/wait.h>

void cp_assert_rel(double got, double want, double rel, const char *expr,
                   const char *file, int line)
{
    double scale = want != 0.0 ? fabs(want) : 1.0;
    double err = fabs(got - want) / scale;
    if (!(err <= rel)) {
        print_error("%s = %.10g, expected %.10g (relative error %.3g > %.3g)\n",
                    expr, got, want, err, rel);
        _fail(file, line);
    }
}

void cp_assert_near(double got, double want, double tol, const char *expr,
                    const char *file, int line)
{
    if (!(fabs(got - want) <= tol)) {
        print_error("%s = %.10g, expected %.10g +- %.3g\n", expr, got, want, tol);
        _fail(file, line);
    }
}

const char *cp_test_dir(void)
{
    const char *d = getenv("CP_TEST_DIR");
    return d ? d : "tests";
}

const char *cp_test_bin(void)
{
    const char *b = getenv("CP_BIN");
    return b ? b : "build/crashpulse";
}

char *cp_test_run(const char *cmd, int *exit_status)
{
    FILE *p = popen(cmd, "r");
    assert_non_null(p);
    size_t cap = 1 << 16, n = 0, got;
    char *out = malloc(cap);
    assert_non_null(out);
    while ((got = fread(out + n, 1, cap - 1 - n, p)) > 0) {
        n += got;
        if (n + 1 >= cap) {
            cap *= 2;
            out = realloc(out, cap);
            assert_non_null(out);
        }
    }
    out[n] = '\0';
    int st = pclose(p);
    if (exit_status)
        *exit_status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return out;
}

unsigned char *cp_test_slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    size_t cap = 1 << 16, n = 0, got;
    unsigned char *buf = malloc(cap);
    assert_non_null(buf);
    while ((got = fread(buf + n, 1, cap - n, f)) > 0) {
        n += got;
        if (n == cap) {
            cap *= 2;
            buf = realloc(buf, cap);
            assert_non_null(buf);
        }
    }
    fclose(f);
    if (len)
        *len = n;
    return buf;
}
