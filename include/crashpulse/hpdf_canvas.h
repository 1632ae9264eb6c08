/*
 * crashpulse/hpdf_canvas.h — the libharu backend of the drawing interface
 * (canvas.h): a PDF document of any number of pages, each drawn through one
 * cp_canvas, with the DejaVu fonts of fonts/ embedded (UTF-8 text), an
 * outline (bookmarks), document info and compressed streams.
 *
 *     cp_hpdf *d;
 *     if (cp_hpdf_new(&d, &err) != CP_OK) return ...;
 *     cp_hpdf_add_page(d, 595.276, 841.89);          // A4, becomes current
 *     cp_canvas *cv = cp_hpdf_canvas(d);             // draws on the current page
 *     cp_canvas_text(cv, 72, 72, "Δv₁ = 0.75 m/s", CP_FONT_REGULAR, 10, 0);
 *     cp_hpdf_bookmark(d, -1, "Summary", 72);        // top-level entry
 *     unsigned char *pdf; size_t n;
 *     if (cp_hpdf_finish(d, &pdf, &n, &err) == CP_OK) { ... free(pdf); }
 *     cp_hpdf_free(d);
 *
 * Coordinates are those of canvas.h (points, origin top left, y down); the
 * backend flips them to PDF's bottom-left origin. Paths are buffered and
 * emitted at stroke/fill, so colours and widths may be set at any time, as
 * with Cairo.
 *
 * Errors are sticky: libharu reports through an error handler that records
 * the first failure into the document (no longjmp); drawing calls after a
 * failure do nothing, and cp_hpdf_finish (or cp_hpdf_status) returns it as
 * CP_ERR_INTERNAL naming the libharu error code and the operation.
 *
 * Text extraction: each font's ToUnicode map (written here, not libharu's)
 * maps every character code drawn in that face to its character, so
 * pdftotext finds the text, symbols included, and readers print no warning.
 *
 * Deterministic output: libharu 2.3 writes no /ID and no time of its own;
 * the only dates are those given to cp_hpdf_set_info, so equal input gives
 * equal bytes.
 */
#ifndef CRASHPULSE_HPDF_CANVAS_H
#define CRASHPULSE_HPDF_CANVAS_H

#include <stddef.h>
#include <time.h>

#include "crashpulse/canvas.h"
#include "crashpulse/status.h"

typedef struct cp_hpdf cp_hpdf;

/* Page sizes, points. */
#define CP_HPDF_A4_WIDTH 595.2756
#define CP_HPDF_A4_HEIGHT 841.8898
#define CP_HPDF_LETTER_WIDTH 612.0
#define CP_HPDF_LETTER_HEIGHT 792.0

/* Create an empty document and load the four faces from the fonts
 * directory (cp_data_path). *out is owned by the caller: cp_hpdf_free. */
cp_status cp_hpdf_new(cp_hpdf **out, cp_error *err);
void cp_hpdf_free(cp_hpdf *d); /* NULL is allowed */

/* Append a page of w x h points and make it current. */
cp_status cp_hpdf_add_page(cp_hpdf *d, double w, double h);
size_t cp_hpdf_page_count(const cp_hpdf *d);
/* Make page index (0-based) current again, e.g. to draw running headers
 * once the page count is known. Out-of-range indices record an error. */
void cp_hpdf_select_page(cp_hpdf *d, size_t index);

/* The canvas drawing on the current page; owned by d, valid until
 * cp_hpdf_free. Its width/height follow the current page. */
cp_canvas *cp_hpdf_canvas(cp_hpdf *d);

/* Outline entry pointing at the current page, y points from its top.
 * parent: an id returned earlier, or -1 for a top-level entry. Returns the
 * new entry's id (>= 0), or -1 after an error. title is UTF-8, copied. */
int cp_hpdf_bookmark(cp_hpdf *d, int parent, const char *title, double y);

/* Document info (UTF-8 strings, any may be NULL) and the creation and
 * modification date, seconds since 1970 UTC. */
typedef struct cp_hpdf_info {
    const char *title, *author, *subject, *creator, *keywords;
    time_t date;
} cp_hpdf_info;
void cp_hpdf_set_info(cp_hpdf *d, const cp_hpdf_info *info);

/* The first error recorded so far (CP_OK when none). */
cp_status cp_hpdf_status(const cp_hpdf *d, cp_error *err);

/* Serialise the document. On success *buf is a malloc'd copy of the PDF
 * (caller frees) of *len bytes. d stays valid (free it with cp_hpdf_free). */
cp_status cp_hpdf_finish(cp_hpdf *d, unsigned char **buf, size_t *len, cp_error *err);

#endif
