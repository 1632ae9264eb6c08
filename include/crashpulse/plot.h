/*
 * crashpulse/plot.h — the description of a figure: a page of panels (stacked
 * or in a grid), each with x and y axes, optional second y scale, line
 * series, event lines, peak markers and text, a legend and a caption line.
 * It knows nothing about any output format: cp_figure_render() draws it on
 * any cp_canvas (canvas.h), e.g. the Cairo backend (cairo_out.h) or a report
 * page.
 *
 *     cp_figure *fig;
 *     cp_panel *p;
 *     if (cp_figure_new(&fig, &err) != CP_OK) ...
 *     cp_figure_add_panel(fig, &p, &err);
 *     cp_panel_set_labels(p, "Time (s)", "Force (kN)");
 *     cp_panel_set_y2(p, 224.809, "Force (lbf)");       // right = left * factor
 *     cp_panel_add_series(p, t, f, n, "nonlinear", NULL, &err);   // data copied
 *     cp_panel_add_vline(p, 0.185, "Δt", &err);
 *     cp_figure_set_caption(fig, "Δt = 0.185 s, e = 0.219, f = 0", &err);
 *     cp_cairo_write(fig, "force.png", 460.8, 345.6, 200, &err);
 *     cp_figure_free(fig);
 *
 * Ownership: the figure owns its panels (a cp_panel pointer stays valid until
 * cp_figure_free) and copies every array and string it is given, so callers
 * may free their data right after a call. Functions returning cp_status fail
 * only on bad arguments (CP_ERR_INPUT) or memory (CP_ERR_NOMEM) and leave the
 * figure as it was. A figure is not shared between threads while being built;
 * rendering reads it only, so one figure may be rendered from several threads.
 *
 * Units: data are whatever the caller plots (the plot layer does no unit
 * conversion except the linear factor of a second y scale). Text is UTF-8
 * drawn with DejaVu Sans, which covers Δ, ζ, ², ·, µ and subscripts ₁ ₂ ₚ.
 */
#ifndef CRASHPULSE_PLOT_H
#define CRASHPULSE_PLOT_H

#include <stddef.h>

#include "crashpulse/canvas.h"
#include "crashpulse/status.h"

typedef struct cp_figure cp_figure;
typedef struct cp_panel cp_panel;

typedef enum cp_line_style {
    CP_LINE_SOLID = 0,
    CP_LINE_DASHED,
    CP_LINE_DOTTED,
    CP_LINE_DASHDOT,
    CP_LINE_LONGDASH,
    CP_LINE_DASHDOTDOT
} cp_line_style;

typedef enum cp_marker {
    CP_MARKER_NONE = 0,
    CP_MARKER_CIRCLE,
    CP_MARKER_SQUARE,
    CP_MARKER_TRIANGLE,
    CP_MARKER_DIAMOND,
    CP_MARKER_DOWN,  /* triangle pointing down */
    CP_MARKER_PLUS,
    CP_MARKER_CROSS
} cp_marker;

typedef enum cp_legend_loc {
    CP_LEGEND_BEST = 0, /* a place inside clear of the data, else below the axes */
    CP_LEGEND_NONE,
    CP_LEGEND_UPPER_RIGHT,
    CP_LEGEND_UPPER_LEFT,
    CP_LEGEND_LOWER_LEFT,
    CP_LEGEND_LOWER_RIGHT,
    CP_LEGEND_OUTSIDE /* below the axes, in as many columns as fit */
} cp_legend_loc;

typedef struct cp_series_style {
    cp_color color;
    double width;         /* points */
    cp_line_style line;
    cp_marker marker;
    double marker_size;   /* points (diameter) */
    size_t marker_every;  /* a marker on every n-th point; 0: every point */
    size_t marker_start;  /* index of the first marker (staggers series) */
} cp_series_style;

/* The i-th colour of the palette (tab10-like, wraps around). */
cp_color cp_plot_color(size_t i);
/* Default style of the i-th series of a panel: palette colour i, 1.5 pt,
 * solid, no marker. */
cp_series_style cp_series_style_default(size_t i);

/* Format v with exactly `decimals` digits after the point, independent of the
 * locale, with U+2212 as minus sign and never "−0". Returns buf. decimals is
 * clamped to [0, 15]; non-finite values print "nan"/"inf". */
char *cp_plot_format_number(double v, int decimals, char *buf, size_t n);

/* --- figure -------------------------------------------------------------- */

/* New empty figure; *out is owned by the caller (cp_figure_free). */
cp_status cp_figure_new(cp_figure **out, cp_error *err);
/* Free the figure, its panels and all copied data. NULL is allowed. */
void cp_figure_free(cp_figure *fig);

/* Title above all panels (NULL or "" removes it). String copied. */
cp_status cp_figure_set_title(cp_figure *fig, const char *title, cp_error *err);
/* Caption line under the figure, wrapped when too long. String copied. */
cp_status cp_figure_set_caption(cp_figure *fig, const char *caption, cp_error *err);
/* Arrange panels in rows x cols, filled row by row. Default: one column,
 * as many rows as panels (stacked). */
cp_status cp_figure_set_grid(cp_figure *fig, size_t rows, size_t cols, cp_error *err);
/* share != 0: panels of a column use one x range, and only the bottom one
 * shows x tick labels and the x label. */
void cp_figure_share_x(cp_figure *fig, int share);
/* Scale every font size (default 1). Must be in [0.5, 3]. */
cp_status cp_figure_set_font_scale(cp_figure *fig, double scale, cp_error *err);
/* Look of the figure (style.h): font size, axes width, grid, legend
 * position, caption on or off, background. Copied; NULL restores the
 * built-in "default". Series keep the looks they were added with. */
struct cp_style;
cp_status cp_figure_set_style(cp_figure *fig, const struct cp_style *style, cp_error *err);
/* The figure's style (valid while the figure lives). */
const struct cp_style *cp_figure_style(const cp_figure *fig);

/* Append a panel; *out is owned by the figure. */
cp_status cp_figure_add_panel(cp_figure *fig, cp_panel **out, cp_error *err);
size_t cp_figure_panel_count(const cp_figure *fig);
/* The i-th panel (in the order added), owned by the figure; NULL when i is
 * out of range. */
cp_panel *cp_figure_panel(cp_figure *fig, size_t i);

/* The plot areas of a figure take at least this share of its rectangle:
 * a layout whose legend, caption and labels leave the data less is
 * refused (cp_figure_render). */
#define CP_PLOT_MIN_AREA_SHARE 0.30

/* Draw the whole figure into the rectangle (x, y, w, h) of cv, in points.
 * Reads fig only. The layout is measured from the text (constrained
 * layout): margins from the tick labels, axis labels and titles, the title
 * and caption wrapped to the width, plot areas of equal size. No text is
 * drawn over the data: the legend (unless its corner is named), event
 * labels and peak labels go where they touch no series line, marker, zero
 * line, event line or other text, the legend below the axes when no place
 * inside is clear; an event line whose label finds no place is left out
 * with it (the caption names its label), a peak label without a place is
 * left out. CP_ERR_INPUT, saying what does not fit and the smallest page
 * found on which the figure fits ("it needs at least W x H in"), when the
 * rectangle is too small for the text (nothing is ever clipped), the plot
 * areas would take less than CP_PLOT_MIN_AREA_SHARE of it, or the grid
 * cannot hold the panels. Errors of the canvas itself are reported by the
 * backend when it finishes (canvas.h). */
cp_status cp_figure_render(const cp_figure *fig, cp_canvas *cv, double x, double y,
                           double w, double h, cp_error *err);

/* --- panel --------------------------------------------------------------- */

/* Axis labels and title; NULL leaves a label unchanged, "" removes it. */
cp_status cp_panel_set_labels(cp_panel *p, const char *xlabel, const char *ylabel);
cp_status cp_panel_set_title(cp_panel *p, const char *title);
/* Shorter axis labels ("F (kN)") drawn instead of the labels where those
 * would not fit beside the axes; NULL leaves one unchanged, "" removes it. */
cp_status cp_panel_set_short_labels(cp_panel *p, const char *x, const char *y, const char *y2);
/* Fixed limits (lo < hi, finite); otherwise limits follow the data. */
cp_status cp_panel_set_xlim(cp_panel *p, double lo, double hi, cp_error *err);
cp_status cp_panel_set_ylim(cp_panel *p, double lo, double hi, cp_error *err);
/* The x limits the panel is drawn with: its fixed ones, else the automatic
 * limits of its data. */
void cp_panel_x_limits(const cp_panel *p, double *lo, double *hi);
/* The range of the y values drawn within x in [xlo, xhi] (series points and
 * point annotations); returns 0 (and leaves *dmin, *dmax alone) when none.
 * With cp_panel_y_auto_limits, several figures can be given the limits
 * one figure of all their data would have (the parts of a split figure). */
int cp_panel_y_data_range(const cp_panel *p, double xlo, double xhi, double *dmin,
                          double *dmax);
/* The automatic y limits of data in [dmin, dmax] with the panel's margin. */
void cp_panel_y_auto_limits(const cp_panel *p, double dmin, double dmax, double *lo,
                            double *hi);
/* Fixed major tick step (> 0); 0 returns to automatic ticks. */
cp_status cp_panel_set_xstep(cp_panel *p, double step, cp_error *err);
cp_status cp_panel_set_ystep(cp_panel *p, double step, cp_error *err);
/* Fraction of the data span added on each side of automatic limits
 * (defaults: x 0, y 0.05). In [0, 1]. */
cp_status cp_panel_set_margins(cp_panel *p, double xmargin, double ymargin, cp_error *err);
/* Second y scale on the right: value_right = value_left * factor (factor
 * finite, != 0), with its own ticks and label. factor 0 removes it. */
cp_status cp_panel_set_y2(cp_panel *p, double factor, const char *label, cp_error *err);
void cp_panel_set_grid(cp_panel *p, int on);        /* default on */
void cp_panel_set_minor_ticks(cp_panel *p, int on); /* default off */
void cp_panel_set_legend(cp_panel *p, cp_legend_loc loc);

/* Add a line series of n points (x, y copied). Non-finite points break the
 * line. label NULL: not in the legend. style NULL: cp_series_style_default
 * of the series' index in this panel. */
cp_status cp_panel_add_series(cp_panel *p, const double *x, const double *y, size_t n,
                              const char *label, const cp_series_style *style,
                              cp_error *err);
/* Identifier of the panel's last series in outputs that keep groups (the
 * id of its SVG group, made of letters, digits, '-' and '_'; other
 * characters become '-'). Without one a series is named after its label. */
cp_status cp_panel_set_series_id(cp_panel *p, const char *id, cp_error *err);
/* Vertical dashed line at x (an event such as Δt or tₚ) with a short label at
 * its top (label may be NULL). */
cp_status cp_panel_add_vline(cp_panel *p, double x, const char *label, cp_error *err);
/* Marker at (x, y) in colour c (a peak) with an optional label beside it. */
cp_status cp_panel_add_point(cp_panel *p, double x, double y, cp_color c,
                             const char *label, cp_error *err);
/* Text with its left end at (x, y) in data coordinates. */
cp_status cp_panel_add_text(cp_panel *p, double x, double y, const char *text,
                            cp_error *err);

#endif
