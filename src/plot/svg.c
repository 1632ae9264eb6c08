/*
 * svg.c — crashpulse's SVG writer, a backend of cp_canvas (svg_out.h).
 *
 * Written here rather than with Cairo's SVG surface, which can name no
 * group (each series of a figure is a <g id> here) and writes no <text>
 * (every glyph a <symbol>). Paths, fills, dashes and clips map one to one
 * onto SVG elements. Text is either glyph outlines (the default: each glyph
 * used is one <path> in <defs>, in font units, read from the DejaVu fonts
 * of fonts/ with FreeType, placed with <use>), which looks the same in
 * every viewer, or, with svg_text, <text> elements in the font's family for
 * editing in Inkscape or Illustrator. Text widths are the fonts' unhinted
 * advances without kerning, as the Cairo backend measures them, so a
 * figure is laid out alike in every format.
 *
 * Numbers are printed with at most 3 decimals in the "C" locale (crashpulse
 * never calls setlocale); ids are numbered in drawing order, so the same
 * figure gives the same bytes.
 */
#include "plot/svg_out.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ft2build.h>
#include FT_FREETYPE_H
#include FT_OUTLINE_H

#include "crashpulse/fileio.h"
#include "crashpulse/grow.h"

typedef struct sbuf {
    char *p;
    size_t n, cap;
    int oom;
} sbuf;

static void sb_grow(sbuf *b, size_t more)
{
    if (b->oom)
        return;
    char *np = cp_grow(b->p, &b->cap, b->n + more + 1, 1);
    if (!np) {
        b->oom = 1;
        return;
    }
    b->p = np;
}

static void sb_add(sbuf *b, const char *s, size_t n)
{
    sb_grow(b, n);
    if (b->oom)
        return;
    memcpy(b->p + b->n, s, n);
    b->n += n;
    b->p[b->n] = '\0';
}

/* A string literal, its length counted by the compiler. */
#define SB_LIT(b, lit) sb_add((b), (lit), sizeof(lit) - 1)

static void sb_printf(sbuf *b, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

static void sb_printf(sbuf *b, const char *fmt, ...)
{
    char tmp[512];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(tmp, sizeof tmp, fmt, ap);
    va_end(ap);
    if (n < 0)
        return;
    if ((size_t)n < sizeof tmp) {
        sb_add(b, tmp, (size_t)n);
        return;
    }
    sb_grow(b, (size_t)n);
    if (b->oom)
        return;
    va_start(ap, fmt);
    vsnprintf(b->p + b->n, (size_t)n + 1, fmt, ap);
    va_end(ap);
    b->n += (size_t)n;
}

/* A number with at most 3 decimals, no trailing zeros, never "-0". */
static void sb_num(sbuf *b, double v)
{
    char t[64];
    if (!isfinite(v))
        v = 0.0;
    snprintf(t, sizeof t, "%.3f", v);
    size_t n = strlen(t);
    while (n > 0 && t[n - 1] == '0')
        n--;
    if (n > 0 && t[n - 1] == '.')
        n--;
    t[n] = '\0';
    if (strcmp(t, "-0") == 0)
        snprintf(t, sizeof t, "0");
    sb_add(b, t, strlen(t));
}

typedef struct glyph_key {
    int face;
    unsigned gid;
} glyph_key;

struct cp_svgw {
    double w, h;
    int svg_text;
    FT_Library ft;
    FT_Face faces[CP_FONT_COUNT];
    sbuf defs, body, path;
    glyph_key *glyphs; /* emitted into defs */
    size_t n_glyphs, cap_glyphs;
    char **ids;        /* group ids used */
    size_t n_ids, cap_ids;
    cp_color color;
    double line_width;
    double dash[8];
    int n_dash;
    int clips, clip_depth, group_depth;
    cp_canvas canvas;
    cp_error err;
};

static void fail(cp_svgw *s, cp_status st, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

static void fail(cp_svgw *s, cp_status st, const char *fmt, ...)
{
    if (s->err.status != CP_OK)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(s->err.msg, sizeof s->err.msg, fmt, ap);
    va_end(ap);
    s->err.status = st;
}

static FT_Face face_of(cp_svgw *s, cp_font_face f)
{
    if ((int)f < 0 || f >= CP_FONT_COUNT)
        f = CP_FONT_REGULAR;
    if (s->faces[f])
        return s->faces[f];
    if (s->err.status != CP_OK)
        return NULL;
    char path[CP_PATH_MAX];
    cp_data_path(path, sizeof path, "fonts", cp_font_file(f));
    FT_Error e = FT_New_Face(s->ft, path, 0, &s->faces[f]);
    if (e) {
        s->faces[f] = NULL;
        fail(s, CP_ERR_IO,
             "font %s cannot be loaded (FreeType error %d); set CRASHPULSE_DATA_DIR to the "
             "directory holding fonts/",
             path, e);
        return NULL;
    }
    return s->faces[f];
}

/* The next code point of UTF-8 text at *p; -1 for invalid UTF-8. */
static long next_cp(const unsigned char **p)
{
    const unsigned char *q = *p;
    long cp;
    int n;
    if (*q < 0x80) {
        *p = q + 1;
        return *q;
    } else if ((*q & 0xe0) == 0xc0) {
        n = 1;
        cp = *q & 0x1f;
    } else if ((*q & 0xf0) == 0xe0) {
        n = 2;
        cp = *q & 0x0f;
    } else if ((*q & 0xf8) == 0xf0) {
        n = 3;
        cp = *q & 0x07;
    } else {
        return -1;
    }
    q++;
    for (int i = 0; i < n; i++, q++) {
        if ((*q & 0xc0) != 0x80)
            return -1;
        cp = (cp << 6) | (*q & 0x3f);
    }
    if ((n == 1 && cp < 0x80) || (n == 2 && cp < 0x800) || (n == 3 && cp < 0x10000) ||
        cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff))
        return -1;
    *p = q;
    return cp;
}

static int valid_utf8(const char *t)
{
    const unsigned char *p = (const unsigned char *)t;
    while (*p)
        if (next_cp(&p) < 0)
            return 0;
    return 1;
}

/* Advance of glyph gid in font units (unhinted). */
static long advance(FT_Face f, unsigned gid)
{
    if (FT_Load_Glyph(f, gid, FT_LOAD_NO_SCALE | FT_LOAD_NO_HINTING | FT_LOAD_NO_BITMAP))
        return 0;
    return f->glyph->advance.x;
}

/* --- glyph outlines -------------------------------------------------------- */

typedef struct outline_ctx {
    sbuf *b;
    int open;
} outline_ctx;

static void pt(sbuf *b, const FT_Vector *v)
{
    sb_printf(b, "%ld %ld", (long)v->x, (long)v->y);
}

static int o_move(const FT_Vector *to, void *u)
{
    outline_ctx *c = u;
    if (c->open)
        SB_LIT(c->b, "Z");
    SB_LIT(c->b, "M");
    pt(c->b, to);
    c->open = 1;
    return 0;
}

static int o_line(const FT_Vector *to, void *u)
{
    outline_ctx *c = u;
    SB_LIT(c->b, "L");
    pt(c->b, to);
    return 0;
}

static int o_conic(const FT_Vector *ctl, const FT_Vector *to, void *u)
{
    outline_ctx *c = u;
    SB_LIT(c->b, "Q");
    pt(c->b, ctl);
    SB_LIT(c->b, " ");
    pt(c->b, to);
    return 0;
}

static int o_cubic(const FT_Vector *c1, const FT_Vector *c2, const FT_Vector *to, void *u)
{
    outline_ctx *c = u;
    SB_LIT(c->b, "C");
    pt(c->b, c1);
    SB_LIT(c->b, " ");
    pt(c->b, c2);
    SB_LIT(c->b, " ");
    pt(c->b, to);
    return 0;
}

/* Make sure glyph gid of face f is in <defs>; its id is g<f>-<gid>. */
static void need_glyph(cp_svgw *s, int fi, FT_Face f, unsigned gid)
{
    for (size_t i = 0; i < s->n_glyphs; i++)
        if (s->glyphs[i].face == fi && s->glyphs[i].gid == gid)
            return;
    glyph_key *ng = cp_grow(s->glyphs, &s->cap_glyphs, s->n_glyphs + 1, sizeof *ng);
    if (!ng) {
        fail(s, CP_ERR_NOMEM, "out of memory for SVG glyphs");
        return;
    }
    s->glyphs = ng;
    s->glyphs[s->n_glyphs++] = (glyph_key){fi, gid};
    sb_printf(&s->defs, "<path id=\"g%d-%u\" d=\"", fi, gid);
    if (FT_Load_Glyph(f, gid, FT_LOAD_NO_SCALE | FT_LOAD_NO_HINTING | FT_LOAD_NO_BITMAP) == 0 &&
        f->glyph->format == FT_GLYPH_FORMAT_OUTLINE) {
        FT_Outline_Funcs fn = {o_move, o_line, o_conic, o_cubic, 0, 0};
        outline_ctx c = {&s->defs, 0};
        FT_Outline_Decompose(&f->glyph->outline, &fn, &c);
        if (c.open)
            SB_LIT(&s->defs, "Z");
    }
    SB_LIT(&s->defs, "\"/>\n");
}

/* --- drawing --------------------------------------------------------------- */

static void color_attr(sbuf *b, const char *what, cp_color c)
{
    int r = (int)lround(fmin(1.0, fmax(0.0, c.r)) * 255.0);
    int g = (int)lround(fmin(1.0, fmax(0.0, c.g)) * 255.0);
    int bl = (int)lround(fmin(1.0, fmax(0.0, c.b)) * 255.0);
    sb_printf(b, " %s=\"#%02x%02x%02x\"", what, r, g, bl);
    if (c.a < 1.0) {
        sb_printf(b, " %s-opacity=\"", what);
        sb_num(b, fmax(0.0, c.a));
        SB_LIT(b, "\"");
    }
}

static void op_set_color(void *impl, cp_color c) { ((cp_svgw *)impl)->color = c; }
static void op_set_line_width(void *impl, double w) { ((cp_svgw *)impl)->line_width = w; }

static void op_set_dash(void *impl, const double *d, int n, double off)
{
    cp_svgw *s = impl;
    (void)off;
    s->n_dash = n > 0 && n <= 8 ? n : 0;
    for (int i = 0; i < s->n_dash; i++)
        s->dash[i] = d[i];
}

static void path_xy(cp_svgw *s, char op, double x, double y)
{
    sb_add(&s->path, &op, 1);
    sb_num(&s->path, x);
    SB_LIT(&s->path, " ");
    sb_num(&s->path, y);
}

static void op_move_to(void *impl, double x, double y) { path_xy(impl, 'M', x, y); }
static void op_line_to(void *impl, double x, double y) { path_xy(impl, 'L', x, y); }
static void op_close_path(void *impl) { SB_LIT(&((cp_svgw *)impl)->path, "Z"); }

static void op_rectangle(void *impl, double x, double y, double w, double h)
{
    cp_svgw *s = impl;
    path_xy(s, 'M', x, y);
    path_xy(s, 'L', x + w, y);
    path_xy(s, 'L', x + w, y + h);
    path_xy(s, 'L', x, y + h);
    SB_LIT(&s->path, "Z");
}

static void op_circle(void *impl, double cx, double cy, double r)
{
    cp_svgw *s = impl;
    path_xy(s, 'M', cx - r, cy);
    for (int k = 0; k < 2; k++) {
        SB_LIT(&s->path, "A");
        sb_num(&s->path, r);
        SB_LIT(&s->path, " ");
        sb_num(&s->path, r);
        SB_LIT(&s->path, " 0 1 0 ");
        sb_num(&s->path, k == 0 ? cx + r : cx - r);
        SB_LIT(&s->path, " ");
        sb_num(&s->path, cy);
    }
    SB_LIT(&s->path, "Z");
}

static void emit_path(cp_svgw *s, int stroke)
{
    if (s->path.n == 0 || s->err.status != CP_OK) {
        s->path.n = 0;
        return;
    }
    SB_LIT(&s->body, "<path d=\"");
    sb_add(&s->body, s->path.p, s->path.n);
    SB_LIT(&s->body, "\"");
    if (stroke) {
        SB_LIT(&s->body, " fill=\"none\"");
        color_attr(&s->body, "stroke", s->color);
        SB_LIT(&s->body, " stroke-width=\"");
        sb_num(&s->body, s->line_width);
        SB_LIT(&s->body, "\" stroke-linejoin=\"round\"");
        if (s->n_dash > 0) {
            SB_LIT(&s->body, " stroke-dasharray=\"");
            for (int i = 0; i < s->n_dash; i++) {
                if (i)
                    SB_LIT(&s->body, " ");
                sb_num(&s->body, s->dash[i]);
            }
            SB_LIT(&s->body, "\"");
        }
    } else {
        color_attr(&s->body, "fill", s->color);
    }
    SB_LIT(&s->body, "/>\n");
    s->path.n = 0;
    if (s->path.p)
        s->path.p[0] = '\0';
}

static void op_stroke(void *impl) { emit_path(impl, 1); }
static void op_fill(void *impl) { emit_path(impl, 0); }

static void op_clip_push(void *impl, double x, double y, double w, double h)
{
    cp_svgw *s = impl;
    int id = ++s->clips;
    sb_printf(&s->body, "<clipPath id=\"clip%d\"><rect x=\"", id);
    sb_num(&s->body, x);
    SB_LIT(&s->body, "\" y=\"");
    sb_num(&s->body, y);
    SB_LIT(&s->body, "\" width=\"");
    sb_num(&s->body, w);
    SB_LIT(&s->body, "\" height=\"");
    sb_num(&s->body, h);
    sb_printf(&s->body, "\"/></clipPath>\n<g clip-path=\"url(#clip%d)\">\n", id);
    s->clip_depth++;
}

static void op_clip_pop(void *impl)
{
    cp_svgw *s = impl;
    if (s->clip_depth <= 0) {
        fail(s, CP_ERR_INTERNAL, "canvas: clip_pop without clip_push");
        return;
    }
    s->clip_depth--;
    SB_LIT(&s->body, "</g>\n");
}

static void op_group_begin(void *impl, const char *id)
{
    cp_svgw *s = impl;
    char uniq[160];
    snprintf(uniq, sizeof uniq, "%s", id && *id ? id : "group");
    /* ids are unique in a document: a repeated one gets -2, -3, ... */
    for (int k = 2;; k++) {
        size_t i;
        for (i = 0; i < s->n_ids; i++)
            if (strcmp(s->ids[i], uniq) == 0)
                break;
        if (i == s->n_ids)
            break;
        snprintf(uniq, sizeof uniq, "%.140s-%d", id && *id ? id : "group", k);
    }
    char **ni = cp_grow(s->ids, &s->cap_ids, s->n_ids + 1, sizeof *ni);
    if (!ni) {
        fail(s, CP_ERR_NOMEM, "out of memory for SVG ids");
        return;
    }
    s->ids = ni;
    size_t len = strlen(uniq) + 1;
    if (!(s->ids[s->n_ids] = malloc(len))) {
        fail(s, CP_ERR_NOMEM, "out of memory for SVG ids");
        return;
    }
    memcpy(s->ids[s->n_ids++], uniq, len);
    sb_printf(&s->body, "<g id=\"%s\" class=\"series\">\n", uniq);
    s->group_depth++;
}

static void op_group_end(void *impl)
{
    cp_svgw *s = impl;
    if (s->group_depth <= 0)
        return;
    s->group_depth--;
    SB_LIT(&s->body, "</g>\n");
}

static void xml_escape(sbuf *b, const char *t)
{
    for (; *t; t++) {
        switch (*t) {
        case '&': SB_LIT(b, "&amp;"); break;
        case '<': SB_LIT(b, "&lt;"); break;
        case '>': SB_LIT(b, "&gt;"); break;
        case '"': SB_LIT(b, "&quot;"); break;
        default: sb_add(b, t, 1);
        }
    }
}

static void op_text(void *impl, double x, double y, const char *t, cp_font_face face,
                    double size, double angle)
{
    cp_svgw *s = impl;
    if (s->err.status != CP_OK || !t || !*t)
        return;
    if (!valid_utf8(t)) {
        fail(s, CP_ERR_INPUT, "text is not valid UTF-8: \"%.40s\"", t);
        return;
    }
    FT_Face f = face_of(s, face);
    if (!f)
        return;
    int fi = (int)face < 0 || face >= CP_FONT_COUNT ? 0 : (int)face;
    sbuf *b = &s->body;
    if (s->svg_text) {
        SB_LIT(b, "<text x=\"");
        sb_num(b, x);
        SB_LIT(b, "\" y=\"");
        sb_num(b, y);
        SB_LIT(b, "\" font-family=\"DejaVu Sans");
        if (face == CP_FONT_MONO)
            SB_LIT(b, " Mono");
        SB_LIT(b, "\" font-size=\"");
        sb_num(b, size);
        SB_LIT(b, "\"");
        if (face == CP_FONT_BOLD)
            SB_LIT(b, " font-weight=\"bold\"");
        if (face == CP_FONT_ITALIC)
            SB_LIT(b, " font-style=\"oblique\"");
        color_attr(b, "fill", s->color);
        if (angle != 0.0) {
            SB_LIT(b, " transform=\"rotate(");
            sb_num(b, -angle * 180.0 / 3.14159265358979323846);
            SB_LIT(b, " ");
            sb_num(b, x);
            SB_LIT(b, " ");
            sb_num(b, y);
            SB_LIT(b, ")\"");
        }
        SB_LIT(b, " xml:space=\"preserve\">");
        xml_escape(b, t);
        SB_LIT(b, "</text>\n");
        return;
    }
    double sc = size / (double)f->units_per_EM;
    SB_LIT(b, "<g");
    color_attr(b, "fill", s->color);
    SB_LIT(b, " transform=\"translate(");
    sb_num(b, x);
    SB_LIT(b, " ");
    sb_num(b, y);
    SB_LIT(b, ")");
    if (angle != 0.0) {
        SB_LIT(b, " rotate(");
        sb_num(b, -angle * 180.0 / 3.14159265358979323846);
        SB_LIT(b, ")");
    }
    SB_LIT(b, " scale(");
    sb_printf(b, "%.6g %.6g", sc, -sc);
    SB_LIT(b, ")\">");
    long pen = 0;
    const unsigned char *p = (const unsigned char *)t;
    while (*p) {
        long cp = next_cp(&p);
        unsigned gid = FT_Get_Char_Index(f, (FT_ULong)cp);
        if (cp != ' ' && cp != 0xa0) {
            need_glyph(s, fi, f, gid);
            sb_printf(b, "<use xlink:href=\"#g%d-%u\" x=\"%ld\"/>", fi, gid, pen);
        }
        pen += advance(f, gid);
    }
    SB_LIT(b, "</g>\n");
}

static double op_text_width(void *impl, const char *t, cp_font_face face, double size)
{
    cp_svgw *s = impl;
    if (!t || !*t || s->err.status != CP_OK)
        return 0.0;
    if (!valid_utf8(t)) {
        fail(s, CP_ERR_INPUT, "text is not valid UTF-8: \"%.40s\"", t);
        return 0.0;
    }
    FT_Face f = face_of(s, face);
    if (!f)
        return 0.0;
    long pen = 0;
    const unsigned char *p = (const unsigned char *)t;
    while (*p)
        pen += advance(f, FT_Get_Char_Index(f, (FT_ULong)next_cp(&p)));
    return (double)pen * size / (double)f->units_per_EM;
}

static void op_font_extents(void *impl, cp_font_face face, double size, double *asc,
                            double *desc)
{
    cp_svgw *s = impl;
    FT_Face f = face_of(s, face);
    if (!f) {
        *asc = 0.93 * size;
        *desc = 0.24 * size;
        return;
    }
    *asc = (double)f->ascender * size / (double)f->units_per_EM;
    *desc = -(double)f->descender * size / (double)f->units_per_EM;
}

static const cp_canvas_ops svg_ops = {
    op_set_color,  op_set_line_width, op_set_dash, op_move_to,    op_line_to,
    op_close_path, op_rectangle,      op_circle,   op_stroke,     op_fill,
    op_clip_push,  op_clip_pop,       op_text,     op_text_width, op_font_extents,
    op_group_begin, op_group_end};

/* --- document ---------------------------------------------------------------- */

void cp_svgw_free(cp_svgw *s)
{
    if (!s)
        return;
    for (int i = 0; i < CP_FONT_COUNT; i++)
        if (s->faces[i])
            FT_Done_Face(s->faces[i]);
    if (s->ft)
        FT_Done_FreeType(s->ft);
    free(s->defs.p);
    free(s->body.p);
    free(s->path.p);
    free(s->glyphs);
    for (size_t i = 0; i < s->n_ids; i++)
        free(s->ids[i]);
    free(s->ids);
    free(s);
}

cp_status cp_svgw_open(cp_svgw **out, double w_pt, double h_pt, int svg_text, cp_error *err)
{
    *out = NULL;
    cp_svgw *s = calloc(1, sizeof *s);
    if (!s)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory for an SVG page");
    if (FT_Init_FreeType(&s->ft)) {
        free(s);
        return cp_error_set(err, CP_ERR_INTERNAL, "FreeType cannot start");
    }
    s->w = w_pt;
    s->h = h_pt;
    s->svg_text = svg_text;
    s->color = (cp_color){0, 0, 0, 1};
    s->line_width = 1.0;
    s->canvas.ops = &svg_ops;
    s->canvas.impl = s;
    s->canvas.width = w_pt;
    s->canvas.height = h_pt;
    *out = s;
    return CP_OK;
}

cp_canvas *cp_svgw_canvas(cp_svgw *s) { return &s->canvas; }

cp_status cp_svgw_finish(cp_svgw *s, FILE *fp, cp_error *err)
{
    if (s->err.status == CP_OK && (s->defs.oom || s->body.oom || s->path.oom))
        fail(s, CP_ERR_NOMEM, "out of memory writing an SVG page");
    while (s->err.status == CP_OK && s->group_depth > 0)
        op_group_end(s);
    if (s->err.status == CP_OK) {
        sbuf head = {0};
        SB_LIT(&head, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
        SB_LIT(&head, "<svg xmlns=\"http://www.w3.org/2000/svg\" "
                      "xmlns:xlink=\"http://www.w3.org/1999/xlink\" width=\"");
        sb_num(&head, s->w);
        SB_LIT(&head, "pt\" height=\"");
        sb_num(&head, s->h);
        SB_LIT(&head, "pt\" viewBox=\"0 0 ");
        sb_num(&head, s->w);
        SB_LIT(&head, " ");
        sb_num(&head, s->h);
        SB_LIT(&head, "\" version=\"1.1\">\n");
        int bad = head.oom;
        if (!bad) {
            bad |= fwrite(head.p, 1, head.n, fp) != head.n;
            if (s->defs.n)
                bad |= fputs("<defs>\n", fp) < 0 ||
                       fwrite(s->defs.p, 1, s->defs.n, fp) != s->defs.n ||
                       fputs("</defs>\n", fp) < 0;
            if (s->body.n)
                bad |= fwrite(s->body.p, 1, s->body.n, fp) != s->body.n;
            bad |= fputs("</svg>\n", fp) < 0;
        }
        int e = errno;
        free(head.p);
        if (bad)
            fail(s, head.oom ? CP_ERR_NOMEM : CP_ERR_IO, "writing SVG: %s",
                 head.oom ? "out of memory" : strerror(e));
    }
    cp_status st = s->err.status;
    if (st != CP_OK && err)
        *err = s->err;
    cp_svgw_free(s);
    return st;
}
