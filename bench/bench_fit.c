/* bench_fit.c — time of one inverse fit and of one linear curve B.
 *
 *   bench fit.paper median X ms (n=N)        cp_fit_solve, paper's test
 *                                            (dt 0.186 s, e 0.228)
 *   bench linear.curve_b median X ms (n=N)   cp_linear_curve_b, Fig 7
 *                                            target (0.187 s, 0.228)
 *
 * One cp_solver serves every repetition, as in the command line.
 */
#include "support/benchutil.h"
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "crashpulse/fit.h"
#include "crashpulse/linear.h"

#define REPS 201

int main(void)
{
    cp_solver *s = NULL;
    cp_error err;
    if (cp_solver_new(&s, &err) != CP_OK) {
        fprintf(stderr, "bench_fit: %s\n", err.msg);
        return 1;
    }
    cp_case c;
    cp_case_default(&c);
    static double t[REPS];
    int rc = 0;

    cp_fit f;
    for (size_t i = 0; i < REPS && rc == 0; i++) {
        double t0 = cp_bench_now_ms();
        if (cp_fit_solve(s, &c, 0.186, 0.228, &f, &err) != CP_OK) {
            fprintf(stderr, "bench_fit: %s\n", err.msg);
            rc = 1;
        }
        t[i] = cp_bench_now_ms() - t0;
    }
    if (rc == 0)
        printf("bench fit.paper median %.3f ms (n=%d)\n", cp_bench_median(t, REPS), REPS);

    cp_linear l;
    cp_linear_init(&l);
    for (size_t i = 0; i < REPS && rc == 0; i++) {
        double t0 = cp_bench_now_ms();
        if (cp_linear_curve_b(s, &c, 0.187, 0.228, 0, &l, &err) != CP_OK) {
            fprintf(stderr, "bench_fit: %s\n", err.msg);
            rc = 1;
        }
        t[i] = cp_bench_now_ms() - t0;
    }
    if (rc == 0)
        printf("bench linear.curve_b median %.3f ms (n=%d)\n", cp_bench_median(t, REPS), REPS);
    cp_linear_free(&l);
    cp_solver_free(s);
    return rc;
}
