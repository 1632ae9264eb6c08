/*
 * crashpulse/style.h — how a figure looks: font size, line widths, the
 * colour, dash and marker cycles of its series, grid, legend position,
 * caption and background. A style is plain data; a figure keeps a copy
 * (cp_figure_set_style, plot.h) and the figure builder (figures.h) takes
 * each series' look from it (cp_style_series).
 *
 *     cp_style st;
 *     if (cp_style_builtin("print", &st, &err) != CP_OK) ...   // or:
 *     if (cp_style_load("journal.ini", &st, &err) != CP_OK) ...
 *     st.font_size = 7.0;                                      // --font-size
 *     cp_series_style s3 = cp_style_series(&st, 3);            // 4th run's look
 *
 * Built-in styles:
 *   default  the look of crashpulse's figures: tab10 colours, solid lines
 *            first, fonts that follow the page (10 pt at 6.4 x 4.8 in,
 *            down to 7 pt on small pages), caption under the plot;
 *   paper    single-column journal figures: 8 pt text, 1 pt lines, thin
 *            axes, no caption (the journal sets it), legend where it
 *            covers no data;
 *   print    black and white: black and grey lines, each series with its
 *            own dash pattern and marker, so that 8 series stay apart
 *            when printed without colour;
 *   slides   large text (14 pt) and 2.5 pt lines for projection.
 *
 * Style files are INI files (libinih) with one [style] section; every key
 * is optional and starts from `based_on` (a built-in, default "default"):
 *
 *     [style]
 *     based_on = paper
 *     font_size = 7          ; pt, or "auto"
 *     line_width = 1.2       ; series, pt
 *     axes_width = 0.6       ; frame and ticks, pt
 *     palette = #000000, #666666   ; or tab10, gray
 *     grayscale = yes        ; every colour to its luminance
 *     dashes = solid, dashed, dotted, dashdot, longdash, dashdotdot
 *     markers = none, circle, square, triangle, diamond, down, plus, cross
 *     marker_size = 4        ; pt
 *     markers_per_line = 10  ; markers along each series
 *     grid = yes
 *     legend = best          ; upper-right, upper-left, lower-left,
 *                            ; lower-right, outside (below the axes), none
 *     caption = yes
 *     background = white     ; transparent, or #rrggbb
 *
 * Errors name the file, line, key, what was expected and what was found.
 * No state: every function is safe from any thread.
 */
#ifndef CRASHPULSE_STYLE_H
#define CRASHPULSE_STYLE_H

#include <stddef.h>

#include "crashpulse/plot.h"
#include "crashpulse/status.h"

#define CP_STYLE_MAX_CYCLE 16

typedef struct cp_style {
    char name[64];
    double font_size;   /* base text size, pt (ticks 0.9x, legend 0.85x); 0: auto */
    double line_width;  /* series, pt */
    double axes_width;  /* frame, ticks, pt */
    cp_color colors[CP_STYLE_MAX_CYCLE];
    size_t n_colors;
    int grayscale;      /* colours drawn as their luminance */
    cp_line_style dashes[CP_STYLE_MAX_CYCLE];
    size_t n_dashes;
    cp_marker markers[CP_STYLE_MAX_CYCLE];
    size_t n_markers;
    double marker_size; /* pt */
    int markers_per_line;
    int grid;
    cp_legend_loc legend;
    int caption;
    int transparent;    /* no background at all (PNG with alpha) */
    cp_color background;
} cp_style;

/* The built-in style name ("default", "paper", "print", "slides") into
 * *out. CP_ERR_INPUT naming the built-ins otherwise. */
cp_status cp_style_builtin(const char *name, cp_style *out, cp_error *err);
/* A built-in name or the path of a style file (a name containing '/' or
 * ending in .ini is a file). */
cp_status cp_style_load(const char *name_or_path, cp_style *out, cp_error *err);
/* The same from the text of a style file; source names it in messages. */
cp_status cp_style_parse(const char *text, const char *source, cp_style *out, cp_error *err);

/* The look of the i-th series: colour i, dash i and marker i of the cycles
 * (each wrapping around on its own), the style's line width and marker
 * size; grey when the style is grayscale. */
cp_series_style cp_style_series(const cp_style *s, size_t i);
/* A colour as the style draws it (its luminance when grayscale). */
cp_color cp_style_color(const cp_style *s, cp_color c);
/* How many distinct looks the style's cycles give before one repeats
 * (the least common multiple of the cycle lengths, capped at 64). */
size_t cp_style_distinct(const cp_style *s);

/* "best", "upper-right", "upper-left", "lower-left", "lower-right",
 * "outside", "none". */
cp_status cp_legend_parse(const char *text, cp_legend_loc *loc, cp_error *err);
const char *cp_legend_name(cp_legend_loc loc);
/* "solid", "dashed", "dotted", "dashdot", "longdash", "dashdotdot". */
const char *cp_line_style_name(cp_line_style ls);
/* "none", "circle", "square", "triangle", "diamond", "down", "plus", "cross". */
const char *cp_marker_name(cp_marker m);

#endif
