/*
 * layout.h — page layout of the reports: a cursor flowing down the pages
 * of a cp_hpdf document, wrapped paragraphs, headings with bookmarks,
 * tables that never split a row across pages (their header rows repeat on
 * the next page), and blocks (figures) that move to a new page rather
 * than run off the bottom. Private to the report layer.
 *
 *     cp_layout l;
 *     cp_layout_init(&l, doc, CP_HPDF_A4_WIDTH, CP_HPDF_A4_HEIGHT);
 *     cp_layout_heading(&l, "Summary", 1, -1);
 *     cp_layout_paragraph(&l, "Free text ...", CP_FONT_REGULAR, 9.5);
 *     double y = cp_layout_block(&l, 300);     // room for a 300 pt figure
 *     ... draw at (l.left, y, cp_layout_width(&l), 300) ...
 *
 * Errors are those of the document (cp_hpdf_status).
 */
#ifndef CP_REPORT_LAYOUT_H
#define CP_REPORT_LAYOUT_H

#include <stddef.h>

#include "crashpulse/canvas.h"
#include "crashpulse/hpdf_canvas.h"
#include "crashpulse/status.h"

typedef struct cp_layout {
    cp_hpdf *doc;
    cp_canvas *cv;
    double page_w, page_h;
    double left, right, top, bottom; /* content box: x in [left, page_w - right] */
    double y;                        /* top of the free space on the current page */
    int page_empty;                  /* nothing drawn since the page began */
    size_t pages;
} cp_layout;

void cp_layout_init(cp_layout *l, cp_hpdf *doc, double page_w, double page_h);
double cp_layout_width(const cp_layout *l);
/* Start a new page (the first call creates page 1). */
void cp_layout_new_page(cp_layout *l);
/* Make sure `need` points are free below the cursor; a new page otherwise
 * (unless the page is still empty). */
void cp_layout_ensure(cp_layout *l, double need);
void cp_layout_gap(cp_layout *l, double pts);
/* Reserve a block of height h; returns its top y on the (possibly new) page. */
double cp_layout_block(cp_layout *l, double h);

/* Wrapped paragraph; "\n" breaks a line. Lines may continue on the next page. */
void cp_layout_paragraph(cp_layout *l, const char *utf8, cp_font_face face, double size);
/* Heading of level 1 (large) or 2, kept with the next 80 points. Returns
 * the bookmark id (parent: the id of the enclosing heading, or -1). */
int cp_layout_heading(cp_layout *l, const char *utf8, int level, int parent);
/* Centered large title. */
void cp_layout_title(cp_layout *l, const char *utf8);

/* Tables ------------------------------------------------------------------ */

/* GROUP and SPAN rows print their first cell across the whole table. */
enum { CP_ROW_BODY = 0, CP_ROW_HEADER, CP_ROW_GROUP, CP_ROW_SPAN };
enum { CP_ALIGN_LEFT = 0, CP_ALIGN_RIGHT, CP_ALIGN_CENTER };

#define CP_TABLE_MAX_COLS 8

typedef struct cp_table {
    size_t n_cols;
    double width[CP_TABLE_MAX_COLS]; /* fractions of the content width */
    int align[CP_TABLE_MAX_COLS];
    int mono[CP_TABLE_MAX_COLS];     /* column in the monospace face */
    double size;                     /* font size, points */
    size_t n_rows, cap_rows;
    struct cp_table_row {
        int style;
        char *cell[CP_TABLE_MAX_COLS];
    } *rows;
} cp_table;

/* n_cols <= CP_TABLE_MAX_COLS; widths equal, first column left, others right. */
void cp_table_init(cp_table *t, size_t n_cols, double size);
/* Append a row; cells copied (NULL cells are empty). CP_ERR_NOMEM on failure. */
cp_status cp_table_add(cp_table *t, int style, const char *const *cells);
void cp_table_free(cp_table *t);
/* Draw t at the cursor; a row that does not fit goes to the next page,
 * preceded by the table's header rows. */
void cp_layout_table(cp_layout *l, const cp_table *t);

/* Running header (top) or footer (bottom) of the current page: three parts,
 * left, centred and right, any may be "". */
void cp_layout_running(cp_layout *l, int footer, const char *left, const char *center,
                       const char *right);

#endif
