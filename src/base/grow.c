/* grow.c — growing an array by doubling (grow.h). */
#include "crashpulse/grow.h"

#include <stdint.h>
#include <stdlib.h>

void *cp_grow(void *p, size_t *cap, size_t need, size_t elem)
{
    if (need <= *cap && p)
        return p;
    size_t c = *cap ? *cap : 16;
    while (c < need) {
        if (c > SIZE_MAX / 2)
            return NULL;
        c *= 2;
    }
    if (elem && c > SIZE_MAX / elem)
        return NULL;
    void *q = realloc(p, c * (elem ? elem : 1));
    if (!q)
        return NULL;
    *cap = c;
    return q;
}
