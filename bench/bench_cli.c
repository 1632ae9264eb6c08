/* bench_cli.c — a large case file through the program itself:
 *
 *   bench cli.simulate_all_15k median X ms (n=N)  `crashpulse simulate FILE
 *                         --scenario all` of 15000 scenarios (the paper's
 *                         test without braking at 100 closing speeds)
 *   bench cli.simulate_all_30k median X ms (n=N)  the same with 30000:
 *                         reading, choosing the scenarios and running them
 *                         are linear, so about twice the time
 *
 * The files are written under the build directory. The binary is $CP_BIN,
 * else build/crashpulse.
 */
#include "support/benchutil.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "crashpulse/fileio.h"

#define REPS 3

static int write_case(const char *path, size_t n)
{
    FILE *f = fopen(path, "w");
    if (!f)
        return -1;
    fprintf(f, "[case]\nname = base\n[struck]\nmass = 1287 kg\nspeed = 0\n"
               "[striking]\nmass = 1637 kg\nspeed = 1.08 m/s\n"
               "[contact]\nk = 73 kN/m\ncd = 96 kN s/m^2\nd = 3\n");
    for (size_t i = 0; i < n; i++)
        fprintf(f, "[scenario s%zu]\nstriking.speed = %.2f m/s\n", i, 1.0 + (double)(i % 100) / 100.0);
    return fclose(f) == 0 ? 0 : -1;
}

static int bench(const char *bin, const char *dir, const char *name, size_t n)
{
    char path[CP_PATH_MAX + 32], cmd[2 * CP_PATH_MAX + 128];
    snprintf(path, sizeof path, "%s/%s.ini", dir, name);
    if (write_case(path, n) != 0)
        return 1;
    snprintf(cmd, sizeof cmd, "'%s' simulate '%s' --scenario all -o /dev/null", bin, path);
    double t[REPS];
    for (int r = 0; r < REPS; r++) {
        double t0 = cp_bench_now_ms();
        if (system(cmd) != 0) {
            fprintf(stderr, "bench_cli: %s failed\n", cmd);
            return 1;
        }
        t[r] = cp_bench_now_ms() - t0;
    }
    printf("bench cli.%s median %.0f ms (n=%d)\n", name, cp_bench_median(t, REPS), REPS);
    return 0;
}

int main(void)
{
    const char *bin = getenv("CP_BIN") ? getenv("CP_BIN") : "build/crashpulse";
    char dir[CP_PATH_MAX], cmd[CP_PATH_MAX + 32];
    snprintf(dir, sizeof dir, "%s/bench-cli.%ld", getenv("CP_BUILD") ? getenv("CP_BUILD") : "build",
             (long)getpid());
    snprintf(cmd, sizeof cmd, "mkdir -p '%s'", dir);
    if (system(cmd) != 0)
        return 1;
    int rc = bench(bin, dir, "simulate_all_15k", 15000);
    rc |= bench(bin, dir, "simulate_all_30k", 30000);
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    rc |= system(cmd) != 0;
    return rc;
}
