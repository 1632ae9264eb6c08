/*
 * crashpulse/canvas.h — the small drawing interface every plot backend
 * implements (Cairo for PNG/PDF/SVG in the plot layer, libharu for report
 * pages in the report layer). No backend types appear here.
 *
 * Coordinates are points (1/72 in), origin at the top left, y downwards.
 * Colours are sRGB components in [0, 1]. Text is UTF-8, drawn with the
 * fonts shipped in fonts/ (DejaVu), baseline at (x, y); angle is in radians,
 * counter-clockwise (pi/2 draws upwards, for a y-axis label).
 *
 * A backend fills a cp_canvas_ops table and hands out a cp_canvas whose impl
 * points at its own state; the plot layer calls only the cp_canvas_* wrappers.
 * Errors inside a backend are sticky: the backend records the first one and
 * reports it when the caller finishes the output (e.g. cp_cairo_finish).
 */
#ifndef CRASHPULSE_CANVAS_H
#define CRASHPULSE_CANVAS_H

typedef struct cp_color {
    double r, g, b, a;
} cp_color;

typedef enum cp_font_face {
    CP_FONT_REGULAR = 0, /* DejaVuSans.ttf */
    CP_FONT_BOLD,        /* DejaVuSans-Bold.ttf */
    CP_FONT_ITALIC,      /* DejaVuSans-Oblique.ttf */
    CP_FONT_MONO,        /* DejaVuSansMono.ttf */
    CP_FONT_COUNT
} cp_font_face;

typedef struct cp_canvas_ops {
    void (*set_color)(void *impl, cp_color c);
    void (*set_line_width)(void *impl, double w);
    /* n == 0: solid. Lengths in points, alternating on/off. */
    void (*set_dash)(void *impl, const double *dashes, int n, double offset);
    void (*move_to)(void *impl, double x, double y);
    void (*line_to)(void *impl, double x, double y);
    void (*close_path)(void *impl);
    void (*rectangle)(void *impl, double x, double y, double w, double h);
    void (*circle)(void *impl, double cx, double cy, double r);
    void (*stroke)(void *impl);
    void (*fill)(void *impl);
    /* Intersect the clip with a rectangle; pop restores the previous clip. */
    void (*clip_push)(void *impl, double x, double y, double w, double h);
    void (*clip_pop)(void *impl);
    void (*text)(void *impl, double x, double y, const char *utf8,
                 cp_font_face face, double size, double angle);
    /* Advance width of utf8 at size, points, unhinted (same on every backend). */
    double (*text_width)(void *impl, const char *utf8, cp_font_face face, double size);
    /* Ascent and descent (both >= 0) of a face at size, points. */
    void (*font_extents)(void *impl, cp_font_face face, double size,
                         double *ascent, double *descent);
    /* Optional (NULL: ignored): what is drawn between begin and end forms
     * one named group in outputs that keep structure (an SVG <g id>). */
    void (*group_begin)(void *impl, const char *id);
    void (*group_end)(void *impl);
} cp_canvas_ops;

typedef struct cp_canvas {
    const cp_canvas_ops *ops;
    void *impl;
    double width, height; /* drawable size, points */
} cp_canvas;

/* Thin wrappers over ops, so call sites read like a drawing API. */
void cp_canvas_set_color(cp_canvas *cv, cp_color c);
void cp_canvas_set_line_width(cp_canvas *cv, double w);
void cp_canvas_set_dash(cp_canvas *cv, const double *dashes, int n, double offset);
void cp_canvas_move_to(cp_canvas *cv, double x, double y);
void cp_canvas_line_to(cp_canvas *cv, double x, double y);
void cp_canvas_close_path(cp_canvas *cv);
void cp_canvas_rectangle(cp_canvas *cv, double x, double y, double w, double h);
void cp_canvas_circle(cp_canvas *cv, double cx, double cy, double r);
void cp_canvas_stroke(cp_canvas *cv);
void cp_canvas_fill(cp_canvas *cv);
void cp_canvas_clip_push(cp_canvas *cv, double x, double y, double w, double h);
void cp_canvas_clip_pop(cp_canvas *cv);
void cp_canvas_text(cp_canvas *cv, double x, double y, const char *utf8,
                    cp_font_face face, double size, double angle);
double cp_canvas_text_width(cp_canvas *cv, const char *utf8, cp_font_face face,
                            double size);
void cp_canvas_font_extents(cp_canvas *cv, cp_font_face face, double size,
                            double *ascent, double *descent);
void cp_canvas_group_begin(cp_canvas *cv, const char *id);
void cp_canvas_group_end(cp_canvas *cv);

/* File name of a face inside the fonts directory ("DejaVuSans.ttf"). */
const char *cp_font_file(cp_font_face face);

#endif
