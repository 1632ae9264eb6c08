/* bench_caseio.c — time of loading a case file of 60000 scenarios (each a
 * one-key override of the paper's base case), built in memory here:
 *
 *   bench caseio.load_60k median X ms (n=N)      every case built
 *   bench caseio.load_60k_one median X ms (n=N)  --scenario NAME: the base
 *                                                case and one scenario
 *   bench caseio.load_240k_one median X ms (n=N) the same with 4x the
 *                                                scenarios: linear means
 *                                                about 4x the time
 */
#include "support/benchutil.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "crashpulse/caseio.h"

static char *make_case(size_t n, size_t *len)
{
    static const char base[] = "[case]\nname = base\n"
                               "[struck]\nmass = 1287 kg\nspeed = 0\n"
                               "[striking]\nmass = 1637 kg\nspeed = 1.08 m/s\n"
                               "[contact]\nk = 73 kN/m\ncd = 96 kN s/m^2\nd = 3\n";
    size_t cap = sizeof base + n * 64;
    char *t = malloc(cap);
    if (!t)
        return NULL;
    size_t o = (size_t)snprintf(t, cap, "%s", base);
    for (size_t i = 0; i < n; i++)
        o += (size_t)snprintf(t + o, cap - o, "[scenario s%zu]\nstruck.brake = %.2f\n\n", i,
                              (double)(i % 50) / 100.0);
    *len = o;
    return t;
}

static int bench(const char *name, size_t n, const char *select, int reps)
{
    size_t len;
    char *text = make_case(n, &len);
    if (!text)
        return 1;
    const char *sets[] = {"striking.speed=2.41 mph"};
    double t[16];
    for (int r = 0; r < reps; r++) {
        cp_caseset cs;
        cp_error err;
        double t0 = cp_bench_now_ms();
        if (cp_caseset_load_text(&cs, "bench.ini", text, len, sets, 1, select, &err) != CP_OK) {
            fprintf(stderr, "bench_caseio: %s\n", err.msg);
            free(text);
            return 1;
        }
        t[r] = cp_bench_now_ms() - t0;
        cp_caseset_free(&cs);
    }
    printf("bench %s median %.1f ms (n=%d)\n", name, cp_bench_median(t, (size_t)reps), reps);
    free(text);
    return 0;
}

int main(void)
{
    int rc = bench("caseio.load_60k", 60000, "all", 3);
    rc |= bench("caseio.load_60k_one", 60000, "s59999", 9);
    rc |= bench("caseio.load_240k_one", 240000, "s239999", 3);
    return rc;
}
