/* bench_batch.c — CI-sized batches through the program itself.
 *
 *   bench batch.figures50 median X ms (n=N)  `crashpulse figures DIR` over 50
 *                         case files, six figures of each (PNG at 200 dpi
 *                         and PDF: 600 files), one call; target <= 5000 ms
 *                         on 2 cores
 *   bench batch.check50 median X ms (n=N)    `crashpulse check DIR` of the
 *                         same 50 cases against their baselines, without
 *                         figures; target <= 2000 ms
 *
 * The case files are the paper's test without braking at 50 closing speeds
 * from 1 to 4.6 m/s, written into a temporary directory under the build
 * directory (on the disk the outputs of a CI job go to: each file's atomic
 * write includes its fsync). The binary is $CP_BIN, else build/crashpulse.
 */
#include "support/benchutil.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "crashpulse/fileio.h"

#define N_CASES 50
#define REPS 3

static int sh(const char *cmd)
{
    int rc = system(cmd);
    return rc == 0 ? 0 : -1;
}

int main(void)
{
    const char *bin = getenv("CP_BIN") ? getenv("CP_BIN") : "build/crashpulse";
    char dir[CP_PATH_MAX], cases[CP_PATH_MAX + 16], cmd[4 * CP_PATH_MAX];
    snprintf(dir, sizeof dir, "%s/bench-batch.%ld", getenv("CP_BUILD") ? getenv("CP_BUILD") : "build",
             (long)getpid());
    snprintf(cases, sizeof cases, "%s/cases", dir);
    snprintf(cmd, sizeof cmd, "rm -rf '%s' && mkdir -p '%s'", dir, cases);
    if (sh(cmd) != 0)
        return 1;
    for (int i = 0; i < N_CASES; i++) {
        char path[CP_PATH_MAX + 32];
        snprintf(path, sizeof path, "%s/c%02d.ini", cases, i);
        FILE *f = fopen(path, "w");
        if (!f)
            return 1;
        fprintf(f,
                "g = 9.81\n[case]\nname = c%02d\ntitle = Closing speed %.3f m/s\n"
                "[struck]\nmass = 1100 kg\nspeed = 0\n[striking]\nmass = 1400 kg\n"
                "speed = %.4f m/s\n[contact]\nk = 73 kN/m\ncd = 96 kN*s/m^2\na = 1\nb = 1\n"
                "c = 1\nd = 3\n[sim]\nend = 0.6 s\nsample = 0.5 ms\n",
                i, 1.0 + 3.6 * i / (N_CASES - 1), 1.0 + 3.6 * i / (N_CASES - 1));
        fclose(f);
    }
    double tf[REPS], tc[REPS];
    int rc = 0;
    for (int r = 0; r < REPS && rc == 0; r++) {
        snprintf(cmd, sizeof cmd, "rm -rf '%s/out' && '%s' figures '%s' -o '%s/out' >/dev/null",
                 dir, bin, cases, dir);
        double t0 = cp_bench_now_ms();
        rc |= sh(cmd);
        tf[r] = cp_bench_now_ms() - t0;
    }
    snprintf(cmd, sizeof cmd, "'%s' check '%s' --baseline '%s/base' --update >/dev/null", bin,
             cases, dir);
    rc |= sh(cmd);
    for (int r = 0; r < REPS && rc == 0; r++) {
        snprintf(cmd, sizeof cmd, "'%s' check '%s' --baseline '%s/base' >/dev/null", bin, cases,
                 dir);
        double t0 = cp_bench_now_ms();
        rc |= sh(cmd);
        tc[r] = cp_bench_now_ms() - t0;
    }
    if (rc != 0) {
        fprintf(stderr, "bench_batch: a command failed\n");
        return 1;
    }
    printf("bench batch.figures50 median %.0f ms (n=%d)\n", cp_bench_median(tf, REPS), REPS);
    printf("bench batch.check50 median %.0f ms (n=%d)\n", cp_bench_median(tc, REPS), REPS);
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    sh(cmd);
    return 0;
}
