/*
 * plot/ticks.h — axis limits, tick positions and tick labels, written once
 * for every axis of every figure (private to the plot layer; the tests use
 * it directly).
 *
 * Rules (matplotlib's MaxNLocator and ScalarFormatter are the model):
 *  - automatic limits: the data range, extended to zero when the data come
 *    within half their span of it, plus a margin fraction on each side; a
 *    flat range is widened by 5 % of its value (or to [-1, 1] at zero);
 *  - steps from {1, 2, 2.5, 5} x 10^n: the smallest step giving at most
 *    max_ticks ticks inside the limits, and never fewer than two;
 *  - labels with the fewest decimals that tell the ticks apart, locale
 *    independent, U+2212 as minus, never "−0"; values of magnitude >= 1e6 or
 *    < 1e-3 are shown scaled by 10^exp10 (exp10 a multiple of 3), the factor
 *    printed once beside the axis.
 */
#ifndef CP_PLOT_TICKS_H
#define CP_PLOT_TICKS_H

#include <stddef.h>

#define CP_TICKS_MAX 64

typedef struct cp_ticks {
    double lo, hi;      /* axis limits */
    double step;        /* major step */
    size_t n;           /* number of major ticks inside [lo, hi] */
    double v[CP_TICKS_MAX];
    int decimals;       /* digits after the point in the (scaled) labels */
    int exp10;          /* labels show v / 10^exp10; 0: no scaling */
    double minor_step;  /* spacing of minor ticks */
} cp_ticks;

/* Automatic limits of data in [dmin, dmax] (dmin <= dmax; non-finite or
 * dmin > dmax: no data, gives [0, 1]). include_zero != 0 applies the
 * near-zero rule. */
void cp_ticks_auto_limits(double dmin, double dmax, double margin, int include_zero,
                          double *lo, double *hi);

/* Automatic ticks for limits lo < hi, at most max_ticks (clamped to [3, 12]). */
void cp_ticks_compute(double lo, double hi, int max_ticks, cp_ticks *t);

/* Ticks at multiples of a caller's step; falls back to automatic ticks with
 * max_ticks when the step gives more than CP_TICKS_MAX ticks. */
void cp_ticks_fixed(double lo, double hi, double step, int max_ticks, cp_ticks *t);

/* Label of a tick value v of t (scaled by t->exp10). Returns buf. */
char *cp_ticks_label(const cp_ticks *t, double v, char *buf, size_t n);

/* "×10⁻⁹" for t->exp10 (empty string when exp10 == 0). Returns buf. */
char *cp_ticks_scale_text(const cp_ticks *t, char *buf, size_t n);

#endif
