/*
 * plot/figure_impl.h — the figure's data structures, shared by the builder
 * (figure.c) and the renderer (render.c). Private to the plot layer.
 */
#ifndef CP_PLOT_FIGURE_IMPL_H
#define CP_PLOT_FIGURE_IMPL_H

#include <stddef.h>

#include "crashpulse/plot.h"
#include "crashpulse/style.h"

typedef struct cp_series {
    double *x, *y; /* owned copies */
    size_t n;
    char *label;   /* owned, NULL: not in the legend */
    char *id;      /* owned, NULL: named after the label */
    cp_series_style st;
} cp_series;

typedef enum cp_annot_kind { CP_ANNOT_VLINE, CP_ANNOT_POINT, CP_ANNOT_TEXT } cp_annot_kind;

typedef struct cp_annot {
    cp_annot_kind kind;
    double x, y;
    cp_color color;
    char *text; /* owned, may be NULL */
} cp_annot;

typedef struct cp_axis_desc {
    char *label;       /* owned, NULL: none */
    int fixed;         /* limits set by the caller */
    double lo, hi;
    double step;       /* 0: automatic */
    double margin;     /* fraction of the span on each side */
} cp_axis_desc;

struct cp_panel {
    char *title;
    cp_axis_desc x, y;
    double y2_factor; /* 0: no second scale */
    char *y2_label;
    char *x_short, *y_short, *y2_short; /* owned, NULL: none */
    int grid, minor;
    cp_legend_loc legend;
    cp_series *series;
    size_t n_series, cap_series;
    cp_annot *annots;
    size_t n_annots, cap_annots;
};

struct cp_figure {
    char *title, *caption;
    size_t rows, cols; /* 0: stacked, one column */
    int share_x;
    double font_scale;
    cp_style style;
    cp_panel **panels;
    size_t n_panels, cap_panels;
};

#endif
