/*
 * hpdf_canvas.c — the libharu backend of the canvas interface
 * (hpdf_canvas.h).
 *
 * libharu only accepts colour and line settings outside a path, while the
 * canvas interface (like Cairo) lets a caller set them between move_to and
 * stroke. So the path is buffered here and the wanted graphics state is
 * tracked separately; both are emitted when the path is painted, and a
 * setting is written only when it differs from what the page already has.
 * The state applied to the page is saved and restored together with the
 * PDF graphics state around each clip (q ... Q).
 *
 * Each font's ToUnicode CMap is written here rather than by libharu; see
 * write_to_unicode below for why.
 */
#include "crashpulse/hpdf_canvas.h"

#include <hpdf.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "crashpulse/fileio.h"
#include "crashpulse/grow.h"

enum { OP_MOVE, OP_LINE, OP_CLOSE, OP_RECT, OP_CIRCLE };

typedef struct path_op {
    int op;
    double a, b, c, d;
} path_op;

/* Graphics state as the caller wants it, and as the page has it. */
typedef struct gstate {
    cp_color stroke_color, fill_color; /* fill == stroke: one current colour */
    double line_width;
    int n_dash;
    HPDF_UINT16 dash[8];
    HPDF_UINT dash_phase;
    double alpha;
} gstate;

#define MAX_CLIP_DEPTH 24
#define MAX_ALPHAS 32
#define N_CODES 65536 /* libharu's UTF-8 encoder writes two-byte codes */

struct cp_hpdf {
    HPDF_Doc pdf;
    HPDF_Font font[CP_FONT_COUNT];
    HPDF_Encoder utf8;
    /* the character codes shown in each face, one bit per code */
    unsigned char used[CP_FONT_COUNT][N_CODES / 8];

    HPDF_Page *pages;
    size_t n_pages, cap_pages;
    HPDF_Page page; /* current */
    double page_h;

    HPDF_Outline *outlines;
    size_t n_outlines, cap_outlines;

    path_op *path;
    size_t n_path, cap_path;

    cp_color color;   /* wanted colour (canvas has one for stroke and fill) */
    gstate want;
    gstate have;      /* what the page has; valid only if have_valid */
    int have_valid;
    gstate saved[MAX_CLIP_DEPTH];
    int saved_valid[MAX_CLIP_DEPTH];
    int clip_depth;

    HPDF_ExtGState alpha_gs[MAX_ALPHAS];
    double alpha_val[MAX_ALPHAS];
    int n_alpha;

    /* First error: libharu codes and what crashpulse was doing. */
    cp_status status;
    unsigned long hpdf_error, hpdf_detail;
    const char *doing;
    char msg[512];

    cp_canvas canvas;
};

/* ---- errors -------------------------------------------------------------- */

static void on_hpdf_error(HPDF_STATUS error_no, HPDF_STATUS detail_no, void *user)
{
    cp_hpdf *d = user;
    if (d->status != CP_OK)
        return;
    d->status = CP_ERR_INTERNAL;
    d->hpdf_error = (unsigned long)error_no;
    d->hpdf_detail = (unsigned long)detail_no;
    snprintf(d->msg, sizeof d->msg, "PDF library (libharu) error 0x%04lX (detail %lu) while %s",
             d->hpdf_error, d->hpdf_detail, d->doing ? d->doing : "writing the PDF");
}

static void fail(cp_hpdf *d, cp_status st, const char *what)
{
    if (d->status != CP_OK)
        return;
    d->status = st;
    snprintf(d->msg, sizeof d->msg, "%s", what);
}

static int ok(const cp_hpdf *d) { return d->status == CP_OK && d->page != NULL; }

/* ---- coordinates --------------------------------------------------------- */

static HPDF_REAL X(double x) { return (HPDF_REAL)x; }
static HPDF_REAL Y(const cp_hpdf *d, double y) { return (HPDF_REAL)(d->page_h - y); }

static double clamp01(double v)
{
    if (!(v >= 0.0))
        return 0.0;
    return v > 1.0 ? 1.0 : v;
}

/* ---- state --------------------------------------------------------------- */

static int same_color(cp_color a, cp_color b)
{
    return a.r == b.r && a.g == b.g && a.b == b.b;
}

static HPDF_ExtGState alpha_state(cp_hpdf *d, double alpha)
{
    for (int i = 0; i < d->n_alpha; i++)
        if (d->alpha_val[i] == alpha)
            return d->alpha_gs[i];
    if (d->n_alpha == MAX_ALPHAS) {
        fail(d, CP_ERR_INTERNAL, "too many distinct transparency levels in one document");
        return NULL;
    }
    d->doing = "creating a transparency state";
    HPDF_ExtGState gs = HPDF_CreateExtGState(d->pdf);
    if (!gs)
        return NULL;
    HPDF_ExtGState_SetAlphaFill(gs, (HPDF_REAL)alpha);
    HPDF_ExtGState_SetAlphaStroke(gs, (HPDF_REAL)alpha);
    d->alpha_val[d->n_alpha] = alpha;
    d->alpha_gs[d->n_alpha++] = gs;
    return gs;
}

/* Write the wanted state to the page where it differs. stroke: the path is
 * to be stroked (line width and dash matter), else filled or text. */
static void apply_state(cp_hpdf *d, int stroke)
{
    gstate *w = &d->want, *h = &d->have;
    int all = !d->have_valid;
    cp_color c = d->color;
    d->doing = "setting colours";
    if (stroke) {
        if (all || !same_color(h->stroke_color, c)) {
            HPDF_Page_SetRGBStroke(d->page, (HPDF_REAL)c.r, (HPDF_REAL)c.g, (HPDF_REAL)c.b);
            h->stroke_color = c;
        }
        if (all || h->line_width != w->line_width) {
            d->doing = "setting the line width";
            HPDF_Page_SetLineWidth(d->page, (HPDF_REAL)w->line_width);
            h->line_width = w->line_width;
        }
        if (all || h->n_dash != w->n_dash || h->dash_phase != w->dash_phase ||
            memcmp(h->dash, w->dash, sizeof h->dash) != 0) {
            d->doing = "setting a dash pattern";
            HPDF_Page_SetDash(d->page, w->n_dash ? w->dash : NULL, (HPDF_UINT)w->n_dash,
                              w->n_dash ? w->dash_phase : 0);
            h->n_dash = w->n_dash;
            h->dash_phase = w->dash_phase;
            memcpy(h->dash, w->dash, sizeof h->dash);
        }
    } else if (all || !same_color(h->fill_color, c)) {
        HPDF_Page_SetRGBFill(d->page, (HPDF_REAL)c.r, (HPDF_REAL)c.g, (HPDF_REAL)c.b);
        h->fill_color = c;
    }
    /* A new page starts opaque (have.alpha 1); a page selected again has an
     * unknown alpha (-1). Only a change needs an ExtGState. */
    double alpha = floor(clamp01(d->color.a) * 255.0 + 0.5) / 255.0;
    if (alpha != h->alpha) {
        HPDF_ExtGState gs = alpha_state(d, alpha);
        d->doing = "setting transparency";
        if (gs)
            HPDF_Page_SetExtGState(d->page, gs);
    }
    h->alpha = alpha;
    if (all) {
        /* The other half of the state is unknown: force it next time. */
        if (stroke)
            h->fill_color = (cp_color){-1, -1, -1, 1};
        else {
            h->stroke_color = (cp_color){-1, -1, -1, 1};
            h->line_width = -1;
            h->n_dash = -1;
        }
        d->have_valid = 1;
    }
}

/* ---- canvas operations --------------------------------------------------- */

static void op_set_color(void *impl, cp_color c)
{
    cp_hpdf *d = impl;
    d->color = (cp_color){clamp01(c.r), clamp01(c.g), clamp01(c.b), clamp01(c.a)};
}

static void op_set_line_width(void *impl, double w)
{
    cp_hpdf *d = impl;
    d->want.line_width = (isfinite(w) && w > 0) ? w : 0;
}

/* libharu 2.3 takes whole-point dash lengths; round, keeping each >= 1. */
static void op_set_dash(void *impl, const double *dashes, int n, double offset)
{
    cp_hpdf *d = impl;
    if (n < 0 || !dashes)
        n = 0;
    if (n > 8)
        n = 8;
    memset(d->want.dash, 0, sizeof d->want.dash);
    for (int i = 0; i < n; i++) {
        double v = isfinite(dashes[i]) ? floor(dashes[i] + 0.5) : 1;
        d->want.dash[i] = (HPDF_UINT16)(v < 1 ? 1 : (v > 1000 ? 1000 : v));
    }
    d->want.n_dash = n;
    d->want.dash_phase =
        (n && isfinite(offset) && offset > 0) ? (HPDF_UINT)floor(offset + 0.5) : 0;
}

static void push_op(cp_hpdf *d, int op, double a, double b, double c, double e)
{
    if (d->status != CP_OK)
        return;
    path_op *np = cp_grow(d->path, &d->cap_path, d->n_path + 1, sizeof *np);
    if (!np) {
        fail(d, CP_ERR_NOMEM, "out of memory while building a PDF path");
        return;
    }
    d->path = np;
    d->path[d->n_path++] = (path_op){op, a, b, c, e};
}

static void op_move_to(void *impl, double x, double y) { push_op(impl, OP_MOVE, x, y, 0, 0); }
static void op_line_to(void *impl, double x, double y) { push_op(impl, OP_LINE, x, y, 0, 0); }
static void op_close_path(void *impl) { push_op(impl, OP_CLOSE, 0, 0, 0, 0); }
static void op_rectangle(void *impl, double x, double y, double w, double h)
{
    push_op(impl, OP_RECT, x, y, w, h);
}
static void op_circle(void *impl, double cx, double cy, double r)
{
    push_op(impl, OP_CIRCLE, cx, cy, r, 0);
}

static int finite_op(const path_op *p)
{
    return isfinite(p->a) && isfinite(p->b) && isfinite(p->c) && isfinite(p->d);
}

/* Emit the buffered path; returns 0 when there is nothing to paint. A
 * line_to without a current point starts a subpath, as in Cairo. Segments
 * with non-finite coordinates are skipped (a gap, never a broken file). */
static int emit_path(cp_hpdf *d)
{
    int any = 0, have_point = 0;
    d->doing = "drawing a path";
    for (size_t i = 0; i < d->n_path && d->status == CP_OK; i++) {
        const path_op *p = &d->path[i];
        if (!finite_op(p)) {
            have_point = 0;
            continue;
        }
        switch (p->op) {
        case OP_MOVE:
            HPDF_Page_MoveTo(d->page, X(p->a), Y(d, p->b));
            have_point = 1;
            break;
        case OP_LINE:
            if (have_point)
                HPDF_Page_LineTo(d->page, X(p->a), Y(d, p->b));
            else
                HPDF_Page_MoveTo(d->page, X(p->a), Y(d, p->b));
            have_point = 1;
            any = 1;
            break;
        case OP_CLOSE:
            if (have_point)
                HPDF_Page_ClosePath(d->page);
            break;
        case OP_RECT:
            HPDF_Page_Rectangle(d->page, X(p->a), Y(d, p->b + p->d), (HPDF_REAL)p->c,
                                (HPDF_REAL)p->d);
            have_point = 0;
            any = 1;
            break;
        case OP_CIRCLE:
            if (p->c > 0) {
                HPDF_Page_Circle(d->page, X(p->a), Y(d, p->b), (HPDF_REAL)p->c);
                any = 1;
            }
            have_point = 0;
            break;
        }
    }
    if (!any && d->status == CP_OK && have_point)
        HPDF_Page_EndPath(d->page); /* a lone move_to: discard it */
    return any;
}

static void paint(cp_hpdf *d, int stroke)
{
    if (!ok(d)) {
        d->n_path = 0;
        return;
    }
    apply_state(d, stroke);
    if (d->status == CP_OK && emit_path(d) && d->status == CP_OK) {
        d->doing = stroke ? "stroking a path" : "filling a path";
        if (stroke)
            HPDF_Page_Stroke(d->page);
        else
            HPDF_Page_Fill(d->page);
    }
    d->n_path = 0;
}

static void op_stroke(void *impl) { paint(impl, 1); }
static void op_fill(void *impl) { paint(impl, 0); }

static void op_clip_push(void *impl, double x, double y, double w, double h)
{
    cp_hpdf *d = impl;
    if (!ok(d))
        return;
    if (d->clip_depth == MAX_CLIP_DEPTH) {
        fail(d, CP_ERR_INTERNAL, "clip regions nested too deeply");
        return;
    }
    d->saved[d->clip_depth] = d->have;
    d->saved_valid[d->clip_depth] = d->have_valid;
    d->clip_depth++;
    d->doing = "setting a clip region";
    HPDF_Page_GSave(d->page);
    HPDF_Page_Rectangle(d->page, X(x), Y(d, y + h), (HPDF_REAL)w, (HPDF_REAL)h);
    HPDF_Page_Clip(d->page);
    HPDF_Page_EndPath(d->page);
}

static void op_clip_pop(void *impl)
{
    cp_hpdf *d = impl;
    if (!ok(d))
        return;
    if (d->clip_depth == 0) {
        fail(d, CP_ERR_INTERNAL, "clip_pop without a matching clip_push");
        return;
    }
    d->doing = "restoring a clip region";
    HPDF_Page_GRestore(d->page);
    d->clip_depth--;
    d->have = d->saved[d->clip_depth];
    d->have_valid = d->saved_valid[d->clip_depth];
}

static int face_index(cp_font_face face)
{
    return (face >= 0 && face < CP_FONT_COUNT) ? (int)face : (int)CP_FONT_REGULAR;
}

static HPDF_Font face_font(const cp_hpdf *d, cp_font_face face)
{
    return d->font[face_index(face)];
}

/* Note the codes libharu writes into the page for utf8 in face, for the
 * ToUnicode CMap. They come from the same encoder function that
 * HPDF_Page_ShowText uses, on the same bytes (capped at the same length),
 * so the map covers exactly the codes in the content streams, including
 * libharu's own treatment of malformed UTF-8. */
static void note_codes(cp_hpdf *d, cp_font_face face, const char *utf8)
{
    size_t len = strlen(utf8);
    if (len > HPDF_LIMIT_MAX_STRING_LEN)
        len = HPDF_LIMIT_MAX_STRING_LEN;
    if (len == 0 || !d->utf8 || !d->utf8->encode_text_fn)
        return;
    HPDF_UINT n = 0;
    char *codes = d->utf8->encode_text_fn(d->utf8, utf8, (HPDF_UINT)len, &n);
    if (!codes) {
        fail(d, CP_ERR_NOMEM, "out of memory noting the characters of a text");
        return;
    }
    unsigned char *bits = d->used[face_index(face)];
    for (HPDF_UINT i = 0; i + 1 < n; i += 2) {
        unsigned code = (unsigned)(unsigned char)codes[i] << 8 | (unsigned char)codes[i + 1];
        bits[code >> 3] |= (unsigned char)(1u << (code & 7));
    }
    free(codes); /* the encoder allocates with malloc */
}

static void op_text(void *impl, double x, double y, const char *utf8, cp_font_face face,
                    double size, double angle)
{
    cp_hpdf *d = impl;
    if (!ok(d) || !utf8 || !*utf8 || !(size > 0) || !isfinite(x) || !isfinite(y) ||
        !isfinite(angle))
        return;
    apply_state(d, 0);
    double c = cos(angle), s = sin(angle);
    d->doing = "drawing text";
    HPDF_Page_BeginText(d->page);
    HPDF_Page_SetFontAndSize(d->page, face_font(d, face), (HPDF_REAL)size);
    /* Counter-clockwise on the page is counter-clockwise in PDF space too. */
    HPDF_Page_SetTextMatrix(d->page, (HPDF_REAL)c, (HPDF_REAL)s, (HPDF_REAL)-s,
                            (HPDF_REAL)c, X(x), Y(d, y));
    HPDF_Page_ShowText(d->page, utf8);
    HPDF_Page_EndText(d->page);
    if (d->status == CP_OK)
        note_codes(d, face, utf8);
}

/* Widths come from the embedded font's own metrics (1/1000 em), the same
 * advance widths a viewer uses to place the glyphs. */
static double op_text_width(void *impl, const char *utf8, cp_font_face face, double size)
{
    cp_hpdf *d = impl;
    if (!utf8 || !*utf8 || d->status != CP_OK)
        return 0.0;
    HPDF_TextWidth tw =
        HPDF_Font_TextWidth(face_font(d, face), (const HPDF_BYTE *)utf8, (HPDF_UINT)strlen(utf8));
    return tw.width * size / 1000.0;
}

static void op_font_extents(void *impl, cp_font_face face, double size, double *ascent,
                            double *descent)
{
    cp_hpdf *d = impl;
    HPDF_Font f = face_font(d, face);
    double a = f ? HPDF_Font_GetAscent(f) : 928, de = f ? HPDF_Font_GetDescent(f) : -236;
    if (ascent)
        *ascent = a * size / 1000.0;
    if (descent)
        *descent = fabs(de) * size / 1000.0;
}

static const cp_canvas_ops hpdf_ops = {
    op_set_color, op_set_line_width, op_set_dash, op_move_to,   op_line_to,
    op_close_path, op_rectangle,     op_circle,   op_stroke,    op_fill,
    op_clip_push,  op_clip_pop,      op_text,     op_text_width, op_font_extents,
    NULL,          NULL,
};

/* ---- document ------------------------------------------------------------ */

cp_status cp_hpdf_new(cp_hpdf **out, cp_error *err)
{
    *out = NULL;
    cp_hpdf *d = calloc(1, sizeof *d);
    if (!d)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory creating a PDF document");
    d->color = (cp_color){0, 0, 0, 1};
    d->want.line_width = 1.0;
    d->canvas.ops = &hpdf_ops;
    d->canvas.impl = d;
    d->doing = "creating the PDF document";
    d->pdf = HPDF_New(on_hpdf_error, d);
    if (!d->pdf) {
        free(d);
        return cp_error_set(err, CP_ERR_INTERNAL, "PDF library (libharu) could not start");
    }
    HPDF_SetCompressionMode(d->pdf, HPDF_COMP_ALL);
    HPDF_UseUTFEncodings(d->pdf);
    HPDF_SetCurrentEncoder(d->pdf, "UTF-8");
    d->utf8 = HPDF_GetEncoder(d->pdf, "UTF-8");
    for (int f = 0; f < CP_FONT_COUNT && d->status == CP_OK; f++) {
        char path[CP_PATH_MAX];
        cp_data_path(path, sizeof path, "fonts", cp_font_file((cp_font_face)f));
        FILE *probe = fopen(path, "rb");
        if (!probe) {
            cp_error_set(err, CP_ERR_IO,
                         "%s: font file cannot be read (set CRASHPULSE_DATA_DIR to the "
                         "directory holding fonts/)",
                         path);
            cp_hpdf_free(d);
            return CP_ERR_IO;
        }
        fclose(probe);
        d->doing = "loading a font";
        const char *name = HPDF_LoadTTFontFromFile(d->pdf, path, HPDF_TRUE);
        if (name)
            d->font[f] = HPDF_GetFont(d->pdf, name, "UTF-8");
        if (!d->font[f])
            fail(d, CP_ERR_INTERNAL, "a font could not be loaded");
    }
    if (d->status != CP_OK) {
        cp_status st = cp_hpdf_status(d, err);
        cp_hpdf_free(d);
        return st;
    }
    *out = d;
    return CP_OK;
}

void cp_hpdf_free(cp_hpdf *d)
{
    if (!d)
        return;
    /* libharu frees a page's saved graphics states only when popped */
    while (d->pdf && d->page && d->clip_depth > 0) {
        HPDF_Page_GRestore(d->page);
        d->clip_depth--;
    }
    if (d->pdf)
        HPDF_Free(d->pdf);
    free(d->pages);
    free(d->outlines);
    free(d->path);
    free(d);
}

static void reset_page_state(cp_hpdf *d, double alpha)
{
    d->have_valid = 0;
    d->have.alpha = alpha;
    d->clip_depth = 0;
    d->n_path = 0;
}

cp_status cp_hpdf_add_page(cp_hpdf *d, double w, double h)
{
    if (d->status != CP_OK)
        return d->status;
    if (!(w >= 3 && h >= 3 && w <= 14400 && h <= 14400)) {
        fail(d, CP_ERR_INTERNAL, "page size out of range");
        return d->status;
    }
    HPDF_Page *np = cp_grow(d->pages, &d->cap_pages, d->n_pages + 1, sizeof *np);
    if (!np) {
        fail(d, CP_ERR_NOMEM, "out of memory adding a PDF page");
        return d->status;
    }
    d->pages = np;
    d->doing = "adding a page";
    HPDF_Page p = HPDF_AddPage(d->pdf);
    if (!p) {
        fail(d, CP_ERR_INTERNAL, "a page could not be added");
        return d->status;
    }
    HPDF_Page_SetWidth(p, (HPDF_REAL)w);
    HPDF_Page_SetHeight(p, (HPDF_REAL)h);
    d->pages[d->n_pages++] = p;
    d->page = p;
    d->page_h = h;
    d->canvas.width = w;
    d->canvas.height = h;
    reset_page_state(d, 1.0);
    return d->status;
}

size_t cp_hpdf_page_count(const cp_hpdf *d) { return d->n_pages; }

void cp_hpdf_select_page(cp_hpdf *d, size_t index)
{
    if (d->status != CP_OK)
        return;
    if (index >= d->n_pages) {
        fail(d, CP_ERR_INTERNAL, "page index out of range");
        return;
    }
    if (d->clip_depth != 0) {
        fail(d, CP_ERR_INTERNAL, "page left with a clip region still pushed");
        return;
    }
    d->page = d->pages[index];
    d->page_h = (double)HPDF_Page_GetHeight(d->page);
    d->canvas.width = (double)HPDF_Page_GetWidth(d->page);
    d->canvas.height = d->page_h;
    reset_page_state(d, -1.0);
}

cp_canvas *cp_hpdf_canvas(cp_hpdf *d) { return &d->canvas; }

int cp_hpdf_bookmark(cp_hpdf *d, int parent, const char *title, double y)
{
    if (!ok(d))
        return -1;
    if (parent >= (int)d->n_outlines) {
        fail(d, CP_ERR_INTERNAL, "bookmark parent does not exist");
        return -1;
    }
    HPDF_Outline *no = cp_grow(d->outlines, &d->cap_outlines, d->n_outlines + 1, sizeof *no);
    if (!no) {
        fail(d, CP_ERR_NOMEM, "out of memory adding a bookmark");
        return -1;
    }
    d->outlines = no;
    d->doing = "adding a bookmark";
    HPDF_Outline o = HPDF_CreateOutline(d->pdf, parent >= 0 ? d->outlines[parent] : NULL,
                                        title ? title : "", HPDF_GetEncoder(d->pdf, "UTF-8"));
    if (!o)
        return -1;
    HPDF_Outline_SetOpened(o, HPDF_TRUE);
    HPDF_Destination dst = HPDF_Page_CreateDestination(d->page);
    if (!dst)
        return -1;
    /* FitH: page width fills the window, the entry's line at the top. */
    HPDF_Destination_SetFitH(dst, Y(d, y));
    HPDF_Outline_SetDestination(o, dst);
    if (d->status != CP_OK)
        return -1;
    d->outlines[d->n_outlines] = o;
    return (int)d->n_outlines++;
}

void cp_hpdf_set_info(cp_hpdf *d, const cp_hpdf_info *info)
{
    if (d->status != CP_OK)
        return;
    d->doing = "setting the document info";
    const struct {
        HPDF_InfoType type;
        const char *value;
    } s[] = {
        {HPDF_INFO_TITLE, info->title},
        {HPDF_INFO_AUTHOR, info->author},
        {HPDF_INFO_SUBJECT, info->subject},
        {HPDF_INFO_CREATOR, info->creator},
        {HPDF_INFO_KEYWORDS, info->keywords},
    };
    for (size_t i = 0; i < sizeof s / sizeof s[0]; i++)
        if (s[i].value && *s[i].value)
            HPDF_SetInfoAttr(d->pdf, s[i].type, s[i].value);
    struct tm tm;
    time_t t = info->date;
    if (!gmtime_r(&t, &tm)) {
        fail(d, CP_ERR_INTERNAL, "document date out of range");
        return;
    }
    HPDF_Date date = {tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min,
                      tm.tm_sec > 59 ? 59 : tm.tm_sec, 'Z', 0, 0};
    HPDF_SetInfoDateAttr(d->pdf, HPDF_INFO_CREATION_DATE, date);
    HPDF_SetInfoDateAttr(d->pdf, HPDF_INFO_MOD_DATE, date);
}

cp_status cp_hpdf_status(const cp_hpdf *d, cp_error *err)
{
    if (d->status == CP_OK)
        return CP_OK;
    return cp_error_set(err, d->status, "%s", d->msg);
}

/* ---- ToUnicode CMaps ------------------------------------------------------ */

/* Why: libharu 2.3.0 gives each UTF-8 TrueType font (Type0, Identity-H,
 * two-byte codes equal to the characters' UCS-2 values) a ToUnicode entry
 * that is a copy of its encoding CMap: "begincidrange <0000> <FFFF> 0",
 * code-to-CID syntax that has no place in a ToUnicode CMap (PDF 1.7,
 * 9.10.3: bfchar and bfrange only), plus /Type /CMap, /CMapName and
 * /CIDSystemInfo keys in the stream dictionary. Poppler rejects such a map
 * with a warning ("Invalid 'begincidrange' operator in ToUnicode CMap") on
 * every font each time a report is read (pdftotext, pdffonts, pdfinfo:
 * some 78 lines for a report), and text extraction then rests on its
 * guesses. So before saving, the same stream object is emptied and given a
 * proper map: every code shown in that face (note_codes) to the UTF-16BE
 * of the same character, in ascending order of code, so equal documents
 * keep equal bytes. */

typedef struct text_buf {
    char *p;
    size_t n, cap;
    int oom;
} text_buf;

static void put(text_buf *b, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

static void put(text_buf *b, const char *fmt, ...)
{
    if (b->oom)
        return;
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        size_t room = b->cap - b->n;
        int k = vsnprintf(b->p ? b->p + b->n : NULL, b->p ? room : 0, fmt, ap);
        va_end(ap);
        if (k < 0) {
            b->oom = 1;
            return;
        }
        if (b->p && (size_t)k < room) {
            b->n += (size_t)k;
            return;
        }
        char *np = cp_grow(b->p, &b->cap, b->n + (size_t)k + 1, 1);
        if (!np) {
            b->oom = 1;
            return;
        }
        b->p = np;
    }
}

static int code_used(const unsigned char *bits, unsigned code)
{
    /* 0xD800-0xDFFF are not characters: such a code (from malformed
     * UTF-8) stays unmapped rather than mapped to a lone surrogate */
    if (code >= 0xD800 && code <= 0xDFFF)
        return 0;
    return (bits[code >> 3] >> (code & 7)) & 1;
}

typedef struct cmap_block {
    int ranges, n;
    unsigned lo[100], hi[100]; /* 100: the most entries a CMap block may hold */
} cmap_block;

static void flush_block(text_buf *b, cmap_block *k)
{
    if (k->n == 0)
        return;
    put(b, "%d %s\n", k->n, k->ranges ? "beginbfrange" : "beginbfchar");
    for (int i = 0; i < k->n; i++) {
        if (k->ranges)
            put(b, "<%04X> <%04X> <%04X>\n", k->lo[i], k->hi[i], k->lo[i]);
        else
            put(b, "<%04X> <%04X>\n", k->lo[i], k->lo[i]);
    }
    put(b, "%s\n", k->ranges ? "endbfrange" : "endbfchar");
    k->n = 0;
}

/* Runs of used codes that share their high byte (a bfrange may vary only
 * the last byte): with ranges set, the runs of two or more codes as bfrange
 * entries; else the single codes as bfchar entries. Every code maps to the
 * character of the same value. */
static void cmap_mappings(text_buf *b, const unsigned char *bits, int ranges)
{
    cmap_block k;
    k.ranges = ranges;
    k.n = 0;
    for (unsigned c = 0; c < N_CODES;) {
        if (!code_used(bits, c)) {
            c++;
            continue;
        }
        unsigned e = c;
        while ((e & 0xFF) != 0xFF && code_used(bits, e + 1))
            e++;
        if ((e > c) == (ranges != 0)) {
            k.lo[k.n] = c;
            k.hi[k.n] = e;
            if (++k.n == 100)
                flush_block(b, &k);
        }
        c = e + 1;
    }
    flush_block(b, &k);
}

static void write_to_unicode(cp_hpdf *d)
{
    static const char *const stale[] = {"Type", "CMapName", "CIDSystemInfo", "WMode",
                                        "UseCMap"};
    d->doing = "writing a ToUnicode map";
    for (int f = 0; f < CP_FONT_COUNT && d->status == CP_OK; f++) {
        HPDF_Dict map = HPDF_Dict_GetItem(d->font[f], "ToUnicode", HPDF_OCLASS_DICT);
        if (!map || !map->stream || map->stream->type != HPDF_STREAM_MEMORY) {
            fail(d, CP_ERR_INTERNAL,
                 "a font has no ToUnicode stream to rewrite (not the libharu 2.3 layout)");
            return;
        }
        text_buf b = {0};
        put(&b, "/CIDInit /ProcSet findresource begin\n"
                "12 dict begin\n"
                "begincmap\n"
                "/CIDSystemInfo << /Registry (Adobe) /Ordering (UCS) /Supplement 0 >> def\n"
                "/CMapName /Adobe-Identity-UCS def\n"
                "/CMapType 2 def\n"
                "1 begincodespacerange\n<0000> <FFFF>\nendcodespacerange\n");
        cmap_mappings(&b, d->used[f], 1);
        cmap_mappings(&b, d->used[f], 0);
        put(&b, "endcmap\n"
                "CMapName currentdict /CMap defineresource pop\n"
                "end\n"
                "end\n");
        if (b.oom) {
            free(b.p);
            fail(d, CP_ERR_NOMEM, "out of memory writing a ToUnicode map");
            return;
        }
        for (size_t i = 0; i < sizeof stale / sizeof stale[0]; i++)
            HPDF_Dict_RemoveElement(map, stale[i]); /* absent keys are fine */
        HPDF_MemStream_FreeData(map->stream);
        HPDF_STATUS st = HPDF_Stream_Write(map->stream, (const HPDF_BYTE *)b.p, (HPDF_UINT)b.n);
        free(b.p);
        if (st != HPDF_OK && d->status == CP_OK) {
            d->status = CP_ERR_INTERNAL;
            snprintf(d->msg, sizeof d->msg,
                     "PDF library (libharu) error 0x%04lX while writing a ToUnicode map",
                     (unsigned long)st);
        }
    }
}

cp_status cp_hpdf_finish(cp_hpdf *d, unsigned char **buf, size_t *len, cp_error *err)
{
    *buf = NULL;
    *len = 0;
    if (d->status == CP_OK && d->clip_depth != 0)
        fail(d, CP_ERR_INTERNAL, "document finished with a clip region still pushed");
    if (d->status == CP_OK && d->n_pages == 0)
        fail(d, CP_ERR_INTERNAL, "document has no pages");
    if (d->status != CP_OK)
        return cp_hpdf_status(d, err);
    write_to_unicode(d);
    if (d->status != CP_OK)
        return cp_hpdf_status(d, err);
    d->doing = "serialising the PDF";
    HPDF_SaveToStream(d->pdf);
    if (d->status != CP_OK)
        return cp_hpdf_status(d, err);
    HPDF_UINT32 size = HPDF_GetStreamSize(d->pdf);
    unsigned char *out = malloc(size ? size : 1);
    if (!out)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory holding a %lu-byte PDF",
                            (unsigned long)size);
    HPDF_ResetStream(d->pdf);
    size_t got = 0;
    while (got < size && d->status == CP_OK) {
        HPDF_UINT32 n = size - (HPDF_UINT32)got;
        HPDF_STATUS st = HPDF_ReadFromStream(d->pdf, out + got, &n);
        got += n;
        if (st == HPDF_STREAM_EOF || n == 0)
            break;
    }
    if (d->status != CP_OK || got != size) {
        free(out);
        if (d->status == CP_OK)
            fail(d, CP_ERR_INTERNAL, "the PDF stream ended early");
        return cp_hpdf_status(d, err);
    }
    *buf = out;
    *len = got;
    return CP_OK;
}
