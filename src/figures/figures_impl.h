/*
 * figures/figures_impl.h — what the figure modules share (private to the
 * figures layer).
 */
#ifndef CP_FIGURES_IMPL_H
#define CP_FIGURES_IMPL_H

#include <stddef.h>

#include "crashpulse/status.h"

/* Return a failed status at once. */
#define TRY(x)                                                                            \
    do {                                                                                  \
        cp_status st_ = (x);                                                              \
        if (st_ != CP_OK)                                                                 \
            return st_;                                                                   \
    } while (0)

/* v with at most dec decimals, trailing zeros dropped ("0.19", "73"). */
char *cp_fig_num(double v, int dec, char *buf, size_t n);

#endif
