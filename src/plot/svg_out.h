/*
 * plot/svg_out.h — crashpulse's SVG writer (svg.c), a cp_canvas backend
 * used by the Cairo output functions for .svg (private to the plot layer).
 *
 *     cp_svgw *s;
 *     if (cp_svgw_open(&s, w_pt, h_pt, svg_text, &err) != CP_OK) ...
 *     cp_figure_render(fig, cp_svgw_canvas(s), 0, 0, w_pt, h_pt, &err);
 *     cp_svgw_finish(s, fp, &err);   // writes the document and frees s
 *
 * Errors of drawing calls are sticky and reported by cp_svgw_finish.
 */
#ifndef CP_PLOT_SVG_OUT_H
#define CP_PLOT_SVG_OUT_H

#include <stdio.h>

#include "crashpulse/canvas.h"
#include "crashpulse/status.h"

typedef struct cp_svgw cp_svgw;

/* A page of w_pt x h_pt points; svg_text: text as <text> elements instead
 * of glyph outlines. *out owned by the caller (finish or free). */
cp_status cp_svgw_open(cp_svgw **out, double w_pt, double h_pt, int svg_text, cp_error *err);
cp_canvas *cp_svgw_canvas(cp_svgw *s);
/* Write the document to fp (kept open), report the first error of any
 * drawing call, free s (also on error). */
cp_status cp_svgw_finish(cp_svgw *s, FILE *fp, cp_error *err);
/* Free without writing. NULL allowed. */
void cp_svgw_free(cp_svgw *s);

#endif
