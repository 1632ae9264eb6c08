/* benchutil.h — timing helpers shared by the benchmark programs. */
#ifndef CP_BENCHUTIL_H
#define CP_BENCHUTIL_H

#include <stddef.h>

/* Monotonic clock, milliseconds. */
double cp_bench_now_ms(void);
/* The same, microseconds. */
double cp_bench_now_us(void);
/* Median of v[0..n) (sorts v in place); n > 0. */
double cp_bench_median(double *v, size_t n);

#endif
