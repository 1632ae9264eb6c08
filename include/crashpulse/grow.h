/*
 * crashpulse/grow.h — the one way crashpulse grows an array (base layer):
 *
 *     item *nv = cp_grow(v, &cap, n + 1, sizeof *nv);
 *     if (!nv)
 *         return cp_error_set(err, CP_ERR_NOMEM, "out of memory ...");
 *     v = nv;
 *     v[n++] = x;
 */
#ifndef CRASHPULSE_GROW_H
#define CRASHPULSE_GROW_H

#include <stddef.h>

/* Room for need (>= 1) elements of elem bytes: p itself when its capacity
 * *cap already holds them, else p reallocated to a capacity doubled from 16
 * until it does (*cap updated). NULL when out of memory or when the size
 * does not fit a size_t; p and *cap are then unchanged. */
void *cp_grow(void *p, size_t *cap, size_t need, size_t elem);

#endif
