/* testutil.c — see testutil.h. */
#include "support/testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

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
