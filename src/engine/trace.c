/* trace.c — the measured channel's plain data (trace.h). */
#include "crashpulse/trace.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

void cp_trace_init(cp_trace *t)
{
    memset(t, 0, sizeof *t);
}

cp_status cp_trace_alloc(cp_trace *t, size_t n, cp_error *err)
{
    if (n == 0)
        return cp_error_set(err, CP_ERR_INPUT, "a trace needs at least one sample");
    if (n > SIZE_MAX / sizeof *t->a)
        return cp_error_set(err, CP_ERR_INPUT, "%zu samples do not fit in memory", n);
    double *a = realloc(t->a, n * sizeof *a);
    if (!a)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory for %zu samples", n);
    t->a = a;
    t->n = n;
    return CP_OK;
}

void cp_trace_free(cp_trace *t)
{
    free(t->a);
    t->a = NULL;
    t->n = 0;
}

double cp_trace_time(const cp_trace *t, size_t i)
{
    return t->t0 + (double)i * t->dt;
}
