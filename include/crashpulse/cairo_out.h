/*
 * crashpulse/cairo_out.h — the Cairo backend of the drawing interface
 * (canvas.h): PNG at any resolution, PDF (vector, fonts embedded), EPS and
 * PostScript (Cairo's PostScript surface; EPS with the page as its
 * bounding box), and SVG (crashpulse's own writer, svg_out.h, so that each
 * series is a group and text may be real <text>).
 *
 * One call writes a figure to a file, the format taken from the extension
 * (.png, .pdf, .svg, .eps, .ps, any case):
 *
 *     if (cp_cairo_write(fig, "out/force.pdf", 6.4 * 72, 4.8 * 72, 200, &err) != CP_OK)
 *         fprintf(stderr, "crashpulse: %s\n", err.msg);
 *
 * The file is written through a temporary file and renamed when complete
 * (fileio.h): on any error no file, and no partial file, is left, and an
 * earlier file of that name is untouched.
 *
 * Text uses the DejaVu fonts of fonts/ loaded with FreeType by each backend
 * instance (no fontconfig, no system fonts), unhinted with hint metrics off,
 * so text widths and the layout are the same in every format and on every
 * machine. The output bytes depend only on the figure and the size: PDF
 * dates come from SOURCE_DATE_EPOCH, or a fixed date when it is unset.
 *
 * Instances are independent; different threads may each use their own.
 */
#ifndef CRASHPULSE_CAIRO_OUT_H
#define CRASHPULSE_CAIRO_OUT_H

#include <stdio.h>

#include "crashpulse/canvas.h"
#include "crashpulse/fileio.h"
#include "crashpulse/plot.h"
#include "crashpulse/status.h"

typedef enum cp_cairo_format {
    CP_CAIRO_PNG = 0,
    CP_CAIRO_PDF,
    CP_CAIRO_SVG,
    CP_CAIRO_EPS,
    CP_CAIRO_PS
} cp_cairo_format;

/* How a page is written. */
typedef struct cp_cairo_opts {
    double dpi;      /* PNG resolution (and its pHYs chunk); default 200 */
    int transparent; /* no background: PNG with alpha, others unpainted (also
                      * when the figure's style says so) */
    int svg_text;    /* SVG: text as <text> in the font's family (default:
                      * glyph outlines, the same look everywhere) */
} cp_cairo_opts;

void cp_cairo_opts_default(cp_cairo_opts *o);
/* The extension of a format, without the dot ("png", "eps"). */
const char *cp_cairo_format_ext(cp_cairo_format fmt);

/* Limits of a page: points per side and pixels of a PNG. */
#define CP_CAIRO_MAX_PT 14400.0      /* 200 in */
#define CP_CAIRO_MAX_PIXELS 60000000.0 /* 60 Mpx, 240 MB of ARGB */
#define CP_CAIRO_MIN_DPI 10.0
#define CP_CAIRO_MAX_DPI 1200.0

/* Format from the extension of path; CP_ERR_INPUT naming the extension and
 * the accepted ones otherwise. */
cp_status cp_cairo_format_from_path(const char *path, cp_cairo_format *fmt, cp_error *err);

/* Check a page size and resolution before anything is allocated: sides in
 * (0, CP_CAIRO_MAX_PT] points, dpi in [10, 1200] (PNG only), the PNG's
 * pixel count at most CP_CAIRO_MAX_PIXELS. */
cp_status cp_cairo_check_size(cp_cairo_format fmt, double width_pt, double height_pt,
                              double dpi, cp_error *err);

/* Render fig over a whole page of width_pt x height_pt points and write it
 * to path atomically. dpi is used for PNG only. */
cp_status cp_cairo_write(const cp_figure *fig, const char *path, double width_pt,
                         double height_pt, double dpi, cp_error *err);

/* As cp_cairo_write, as one file of a set written all or nothing
 * (fileio.h): the figure is rendered into a temporary file that set holds,
 * renamed into place only by cp_atomic_set_commit. On failure the file may
 * stay in set; the caller then aborts the set. */
cp_status cp_cairo_write_staged(const cp_figure *fig, const char *path, double width_pt,
                                double height_pt, double dpi, cp_atomic_set *set,
                                cp_error *err);

/* The same with options (o NULL: defaults). */
cp_status cp_cairo_write_opts(const cp_figure *fig, const char *path, double width_pt,
                              double height_pt, const cp_cairo_opts *o, cp_error *err);
cp_status cp_cairo_write_staged_opts(const cp_figure *fig, const char *path, double width_pt,
                                     double height_pt, const cp_cairo_opts *o,
                                     cp_atomic_set *set, cp_error *err);

/* Lower level, for callers drawing more than one figure or their own shapes:
 * a backend writing to an open stream fp (kept open; the caller closes it). */
typedef struct cp_cairo cp_cairo;

/* Create a backend for one page. *out is owned by the caller: release it with
 * cp_cairo_finish (which writes the output) or cp_cairo_free (which does
 * not). */
cp_status cp_cairo_open(cp_cairo **out, cp_cairo_format fmt, FILE *fp, double width_pt,
                        double height_pt, double dpi, cp_error *err);
/* The same with options (o NULL: defaults). */
cp_status cp_cairo_open_opts(cp_cairo **out, cp_cairo_format fmt, FILE *fp, double width_pt,
                             double height_pt, const cp_cairo_opts *o, cp_error *err);
/* The drawing interface of the page, valid until the backend is released. */
cp_canvas *cp_cairo_canvas(cp_cairo *c);
/* Finish the page, write it to the stream, report the first error of any
 * drawing call, and free the backend (also on error). */
cp_status cp_cairo_finish(cp_cairo *c, cp_error *err);
/* Free without writing. NULL is allowed. */
void cp_cairo_free(cp_cairo *c);

#endif
