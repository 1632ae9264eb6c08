/*
 * cairo.c — the Cairo backend of cp_canvas (cairo_out.h): PNG, PDF, EPS,
 * PostScript; SVG through crashpulse's own writer (svg.c).
 *
 * Fonts: each backend instance opens its own FreeType library and faces from
 * fonts/ (cp_data_path), wrapped with cairo_ft_font_face_create_for_ft_face.
 * Cairo may keep a font face alive in its caches after the backend is gone,
 * so each FT_Face is released by a destroy callback on the cairo face, and
 * the FT_Library is reference-counted by the backend and its faces: the last
 * one out closes it. Hinting is off and metrics unhinted, and widths are
 * measured with an identity device matrix, so layout does not depend on
 * the output format or resolution.
 *
 * Errors are sticky: the first failing call is recorded with its message,
 * later drawing calls do nothing, and cp_cairo_finish reports it.
 */
#include "crashpulse/cairo_out.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <cairo-ft.h>
#include <cairo-pdf.h>
#include <cairo-ps.h>
#include <cairo.h>
#include <ft2build.h>
#include FT_FREETYPE_H

#include "crashpulse/fileio.h"
#include "crashpulse/grow.h"
#include "crashpulse/style.h"
#include "plot/png_write.h"
#include "plot/svg_out.h"

/* The FreeType library shared by one backend and the faces it created. */
typedef struct ft_shared {
    FT_Library lib;
    atomic_int refs;
} ft_shared;

typedef struct face_ref {
    FT_Face face;
    ft_shared *ft;
} face_ref;

struct cp_cairo {
    cp_cairo_format fmt;
    FILE *fp;
    int discard;     /* drop output (cp_cairo_free) */
    int write_error; /* a write to fp failed */
    int write_errno;
    cairo_surface_t *surf;
    cairo_t *cr;
    ft_shared *ft;
    cairo_font_face_t *faces[CP_FONT_COUNT];
    cairo_font_options_t *fopts;
    int clip_depth;
    cp_cairo_opts opts;
    unsigned char *svg;     /* PostScript output, held until its date is fixed */
    size_t svg_len, svg_cap;
    cp_canvas canvas;
    cp_error err; /* first error, status CP_OK while none */
    cp_svgw *svgw; /* .svg: crashpulse's own writer instead of Cairo's */
};

/* Address used as the key of the FT_Face attached to a cairo face. */
static const cairo_user_data_key_t face_key;

static void ft_release(ft_shared *ft)
{
    if (ft && atomic_fetch_sub(&ft->refs, 1) == 1) {
        FT_Done_FreeType(ft->lib);
        free(ft);
    }
}

static void face_destroy(void *p)
{
    face_ref *r = p;
    FT_Done_Face(r->face);
    ft_release(r->ft);
    free(r);
}

static void fail(cp_cairo *c, cp_status st, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

static void fail(cp_cairo *c, cp_status st, const char *fmt, ...)
{
    if (c->err.status != CP_OK)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(c->err.msg, sizeof c->err.msg, fmt, ap);
    va_end(ap);
    c->err.status = st;
}

static int check(cp_cairo *c)
{
    if (c->err.status != CP_OK)
        return 0;
    cairo_status_t s = cairo_status(c->cr);
    if (s != CAIRO_STATUS_SUCCESS) {
        fail(c, CP_ERR_INTERNAL, "cairo drawing failed: %s", cairo_status_to_string(s));
        return 0;
    }
    return 1;
}

/* Cairo puts a shared scaled font in a permanent error state when it is
 * given bad UTF-8, so text is checked here first. */
static int valid_utf8(const char *s)
{
    const unsigned char *p = (const unsigned char *)s;
    while (*p) {
        int n;
        unsigned cp;
        if (*p < 0x80) {
            p++;
            continue;
        } else if ((*p & 0xe0) == 0xc0) {
            n = 1;
            cp = *p & 0x1f;
        } else if ((*p & 0xf0) == 0xe0) {
            n = 2;
            cp = *p & 0x0f;
        } else if ((*p & 0xf8) == 0xf0) {
            n = 3;
            cp = *p & 0x07;
        } else {
            return 0;
        }
        p++;
        for (int i = 0; i < n; i++, p++) {
            if ((*p & 0xc0) != 0x80)
                return 0;
            cp = (cp << 6) | (*p & 0x3f);
        }
        if ((n == 1 && cp < 0x80) || (n == 2 && cp < 0x800) || (n == 3 && cp < 0x10000) ||
            cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff))
            return 0;
    }
    return 1;
}

static cairo_font_face_t *get_face(cp_cairo *c, cp_font_face face)
{
    if ((int)face < 0 || face >= CP_FONT_COUNT)
        face = CP_FONT_REGULAR;
    if (c->faces[face])
        return c->faces[face];
    if (c->err.status != CP_OK)
        return NULL;
    char path[CP_PATH_MAX];
    cp_data_path(path, sizeof path, "fonts", cp_font_file(face));
    FT_Face ftf;
    FT_Error fe = FT_New_Face(c->ft->lib, path, 0, &ftf);
    if (fe) {
        fail(c, CP_ERR_IO,
             "font %s cannot be loaded (FreeType error %d); set CRASHPULSE_DATA_DIR to the "
             "directory holding fonts/",
             path, fe);
        return NULL;
    }
    face_ref *ref = malloc(sizeof *ref);
    if (!ref) {
        FT_Done_Face(ftf);
        fail(c, CP_ERR_NOMEM, "out of memory loading font %s", path);
        return NULL;
    }
    ref->face = ftf;
    ref->ft = c->ft;
    cairo_font_face_t *cf = cairo_ft_font_face_create_for_ft_face(ftf, FT_LOAD_NO_HINTING);
    cairo_status_t s = cairo_font_face_status(cf);
    if (s == CAIRO_STATUS_SUCCESS) {
        atomic_fetch_add(&c->ft->refs, 1);
        s = cairo_font_face_set_user_data(cf, &face_key, ref, face_destroy);
        if (s != CAIRO_STATUS_SUCCESS)
            atomic_fetch_sub(&c->ft->refs, 1);
    }
    if (s != CAIRO_STATUS_SUCCESS) {
        cairo_font_face_destroy(cf);
        FT_Done_Face(ftf);
        free(ref);
        fail(c, CP_ERR_INTERNAL, "font %s: %s", path, cairo_status_to_string(s));
        return NULL;
    }
    c->faces[face] = cf;
    return cf;
}

/* A scaled font of face at size with an identity device matrix (for
 * measuring); caller destroys. NULL on error (recorded). */
static cairo_scaled_font_t *measuring_font(cp_cairo *c, cp_font_face face, double size)
{
    cairo_font_face_t *ff = get_face(c, face);
    if (!ff)
        return NULL;
    cairo_matrix_t fm, ctm;
    cairo_matrix_init_scale(&fm, size, size);
    cairo_matrix_init_identity(&ctm);
    cairo_scaled_font_t *sf = cairo_scaled_font_create(ff, &fm, &ctm, c->fopts);
    cairo_status_t s = cairo_scaled_font_status(sf);
    if (s != CAIRO_STATUS_SUCCESS) {
        cairo_scaled_font_destroy(sf);
        fail(c, CP_ERR_INTERNAL, "cairo font: %s", cairo_status_to_string(s));
        return NULL;
    }
    return sf;
}

/* --- canvas operations -------------------------------------------------------- */

static void op_set_color(void *impl, cp_color col)
{
    cp_cairo *c = impl;
    cairo_set_source_rgba(c->cr, col.r, col.g, col.b, col.a);
}

static void op_set_line_width(void *impl, double w)
{
    cp_cairo *c = impl;
    cairo_set_line_width(c->cr, w);
}

static void op_set_dash(void *impl, const double *d, int n, double off)
{
    cp_cairo *c = impl;
    cairo_set_dash(c->cr, n > 0 ? d : NULL, n > 0 ? n : 0, off);
    check(c);
}

static void op_move_to(void *impl, double x, double y)
{
    cp_cairo *c = impl;
    cairo_move_to(c->cr, x, y);
}

static void op_line_to(void *impl, double x, double y)
{
    cp_cairo *c = impl;
    cairo_line_to(c->cr, x, y);
}

static void op_close_path(void *impl)
{
    cp_cairo *c = impl;
    cairo_close_path(c->cr);
}

static void op_rectangle(void *impl, double x, double y, double w, double h)
{
    cp_cairo *c = impl;
    cairo_rectangle(c->cr, x, y, w, h);
}

static void op_circle(void *impl, double cx, double cy, double r)
{
    cp_cairo *c = impl;
    cairo_new_sub_path(c->cr);
    cairo_arc(c->cr, cx, cy, r, 0.0, 2.0 * 3.14159265358979323846);
    cairo_close_path(c->cr);
}

static void op_stroke(void *impl)
{
    cp_cairo *c = impl;
    cairo_stroke(c->cr);
    check(c);
}

static void op_fill(void *impl)
{
    cp_cairo *c = impl;
    cairo_fill(c->cr);
    check(c);
}

static void op_clip_push(void *impl, double x, double y, double w, double h)
{
    cp_cairo *c = impl;
    cairo_save(c->cr);
    cairo_new_path(c->cr);
    cairo_rectangle(c->cr, x, y, w, h);
    cairo_clip(c->cr);
    c->clip_depth++;
    check(c);
}

static void op_clip_pop(void *impl)
{
    cp_cairo *c = impl;
    if (c->clip_depth <= 0) {
        fail(c, CP_ERR_INTERNAL, "canvas: clip_pop without clip_push");
        return;
    }
    c->clip_depth--;
    cairo_restore(c->cr);
    check(c);
}

static void op_text(void *impl, double x, double y, const char *s, cp_font_face face,
                    double size, double angle)
{
    cp_cairo *c = impl;
    if (c->err.status != CP_OK || !s || !*s)
        return;
    if (!valid_utf8(s)) {
        fail(c, CP_ERR_INPUT, "text is not valid UTF-8: \"%.40s\"", s);
        return;
    }
    cairo_font_face_t *ff = get_face(c, face);
    if (!ff)
        return;
    cairo_save(c->cr);
    cairo_new_path(c->cr);
    cairo_set_font_face(c->cr, ff);
    cairo_set_font_size(c->cr, size);
    cairo_set_font_options(c->cr, c->fopts);
    cairo_translate(c->cr, x, y);
    if (angle != 0.0)
        cairo_rotate(c->cr, -angle); /* canvas angles are counter-clockwise, y down */
    cairo_move_to(c->cr, 0.0, 0.0);
    cairo_show_text(c->cr, s);
    cairo_new_path(c->cr);
    cairo_restore(c->cr);
    check(c);
}

static double op_text_width(void *impl, const char *s, cp_font_face face, double size)
{
    cp_cairo *c = impl;
    if (!s || !*s || c->err.status != CP_OK)
        return 0.0;
    if (!valid_utf8(s)) {
        fail(c, CP_ERR_INPUT, "text is not valid UTF-8: \"%.40s\"", s);
        return 0.0;
    }
    cairo_scaled_font_t *sf = measuring_font(c, face, size);
    if (!sf)
        return 0.0;
    cairo_text_extents_t ext;
    cairo_scaled_font_text_extents(sf, s, &ext);
    cairo_scaled_font_destroy(sf);
    return ext.x_advance;
}

static void op_font_extents(void *impl, cp_font_face face, double size, double *asc,
                            double *desc)
{
    cp_cairo *c = impl;
    *asc = 0.0;
    *desc = 0.0;
    cairo_scaled_font_t *sf = measuring_font(c, face, size);
    if (!sf) {
        /* Keep layouts sane after an error; nothing is drawn anyway. */
        *asc = 0.93 * size;
        *desc = 0.24 * size;
        return;
    }
    cairo_font_extents_t fe;
    cairo_scaled_font_extents(sf, &fe);
    cairo_scaled_font_destroy(sf);
    *asc = fe.ascent;
    *desc = fe.descent;
}

static const cp_canvas_ops cairo_ops = {
    op_set_color, op_set_line_width, op_set_dash, op_move_to,   op_line_to,
    op_close_path, op_rectangle,     op_circle,   op_stroke,    op_fill,
    op_clip_push, op_clip_pop,       op_text,     op_text_width, op_font_extents,
    NULL,         NULL};

/* --- output ---------------------------------------------------------------------- */

static cairo_status_t write_cb(void *closure, const unsigned char *data, unsigned int len)
{
    cp_cairo *c = closure;
    if (c->discard)
        return CAIRO_STATUS_SUCCESS;
    if (c->write_error)
        return CAIRO_STATUS_WRITE_ERROR;
    if (c->fmt == CP_CAIRO_EPS || c->fmt == CP_CAIRO_PS) {
        unsigned char *nb = cp_grow(c->svg, &c->svg_cap, c->svg_len + len, 1);
        if (!nb) {
            c->write_error = 1;
            c->write_errno = ENOMEM;
            return CAIRO_STATUS_NO_MEMORY;
        }
        c->svg = nb;
        memcpy(c->svg + c->svg_len, data, len);
        c->svg_len += len;
        return CAIRO_STATUS_SUCCESS;
    }
    if (len > 0 && fwrite(data, 1, len, c->fp) != len) {
        c->write_error = 1;
        c->write_errno = errno;
        return CAIRO_STATUS_WRITE_ERROR;
    }
    return CAIRO_STATUS_SUCCESS;
}

static void pdf_date(char *buf, size_t n);

/* Cairo's PostScript header dates the file by the clock. Write the buffered
 * output with that one line replaced by the date of SOURCE_DATE_EPOCH (or
 * the fixed date of PDFs), so the bytes depend on the figure only. */
static int write_ps_stable(cp_cairo *c)
{
    const char *key = "%%CreationDate:";
    size_t klen = strlen(key);
    const unsigned char *p = c->svg, *end = c->svg + c->svg_len;
    const unsigned char *hit = NULL;
    /* the header comments come first: look only at the start */
    for (const unsigned char *q = p; q + klen < end && q < p + 4096; q++)
        if ((q == p || q[-1] == '\n') && memcmp(q, key, klen) == 0) {
            hit = q;
            break;
        }
    if (!hit)
        return fwrite(p, 1, (size_t)(end - p), c->fp) == (size_t)(end - p) ? 0 : -1;
    const unsigned char *eol = hit;
    while (eol < end && *eol != '\n')
        eol++;
    char date[32];
    pdf_date(date, sizeof date);
    if (fwrite(p, 1, (size_t)(hit - p), c->fp) != (size_t)(hit - p) ||
        fprintf(c->fp, "%s %s", key, date) < 0 ||
        fwrite(eol, 1, (size_t)(end - eol), c->fp) != (size_t)(end - eol))
        return -1;
    return ferror(c->fp) ? -1 : 0;
}

/* PNG through the encoder of png_write.h: cairo's own writer uses zlib's
 * default level and took 60 ms for a 200 dpi page. */
static int write_png_fast(cp_cairo *c)
{
    cairo_surface_flush(c->surf);
    const unsigned char *data = cairo_image_surface_get_data(c->surf);
    if (!data)
        return -1;
    cp_png_info info = {c->opts.dpi, c->opts.transparent};
    int e = cp_png_write(c->fp, data, cairo_image_surface_get_width(c->surf),
                         cairo_image_surface_get_height(c->surf),
                         cairo_image_surface_get_stride(c->surf), &info);
    if (e == 0)
        return 0;
    c->write_error = 1;
    c->write_errno = e;
    return -1;
}

static const char *fmt_name(cp_cairo_format f)
{
    static const char *const names[] = {"PNG", "PDF", "SVG", "EPS", "PostScript"};
    return (unsigned)f < 5 ? names[f] : "?";
}

const char *cp_cairo_format_ext(cp_cairo_format f)
{
    static const char *const ext[] = {"png", "pdf", "svg", "eps", "ps"};
    return (unsigned)f < 5 ? ext[f] : "";
}

void cp_cairo_opts_default(cp_cairo_opts *o)
{
    memset(o, 0, sizeof *o);
    o->dpi = 200.0;
}

cp_status cp_cairo_format_from_path(const char *path, cp_cairo_format *fmt, cp_error *err)
{
    const char *dot = path ? strrchr(path, '.') : NULL;
    const char *slash = path ? strrchr(path, '/') : NULL;
    if (dot && (!slash || dot > slash)) {
        char ext[8];
        size_t n = strlen(dot + 1);
        if (n < sizeof ext) {
            for (size_t i = 0; i <= n; i++)
                ext[i] = (char)tolower((unsigned char)dot[1 + i]);
            if (strcmp(ext, "png") == 0) {
                *fmt = CP_CAIRO_PNG;
                return CP_OK;
            }
            if (strcmp(ext, "pdf") == 0) {
                *fmt = CP_CAIRO_PDF;
                return CP_OK;
            }
            if (strcmp(ext, "svg") == 0) {
                *fmt = CP_CAIRO_SVG;
                return CP_OK;
            }
            if (strcmp(ext, "eps") == 0) {
                *fmt = CP_CAIRO_EPS;
                return CP_OK;
            }
            if (strcmp(ext, "ps") == 0) {
                *fmt = CP_CAIRO_PS;
                return CP_OK;
            }
        }
        return cp_error_set(err, CP_ERR_INPUT,
                            "%s: unknown output format '%s'; expected .png, .pdf, .svg, .eps "
                            "or .ps",
                            path, dot);
    }
    return cp_error_set(err, CP_ERR_INPUT,
                        "%s: no file extension; expected .png, .pdf, .svg, .eps or .ps",
                        path ? path : "(null)");
}

static void png_pixels(double w_pt, double h_pt, double dpi, double *wpx, double *hpx)
{
    *wpx = ceil(w_pt * dpi / 72.0 - 1e-9);
    *hpx = ceil(h_pt * dpi / 72.0 - 1e-9);
}

cp_status cp_cairo_check_size(cp_cairo_format fmt, double w_pt, double h_pt, double dpi,
                              cp_error *err)
{
    if (!(w_pt > 0.0 && w_pt <= CP_CAIRO_MAX_PT) || !(h_pt > 0.0 && h_pt <= CP_CAIRO_MAX_PT))
        return cp_error_set(err, CP_ERR_INPUT,
                            "page size %g x %g pt: expected each side in (0, %g] pt (%g in)",
                            w_pt, h_pt, CP_CAIRO_MAX_PT, CP_CAIRO_MAX_PT / 72.0);
    if (fmt != CP_CAIRO_PNG)
        return CP_OK;
    if (!(dpi >= CP_CAIRO_MIN_DPI && dpi <= CP_CAIRO_MAX_DPI))
        return cp_error_set(err, CP_ERR_INPUT, "resolution %g dpi: expected %g to %g dpi", dpi,
                            CP_CAIRO_MIN_DPI, CP_CAIRO_MAX_DPI);
    double wpx, hpx;
    png_pixels(w_pt, h_pt, dpi, &wpx, &hpx);
    if (wpx > 32767.0 || hpx > 32767.0 || wpx * hpx > CP_CAIRO_MAX_PIXELS)
        return cp_error_set(err, CP_ERR_INPUT,
                            "PNG of %.3g x %.3g in at %g dpi would be %.0f x %.0f pixels; "
                            "the limit is %.0f Mpx and 32767 pixels a side: lower --dpi or "
                            "--size",
                            w_pt / 72.0, h_pt / 72.0, dpi, wpx, hpx, CP_CAIRO_MAX_PIXELS / 1e6);
    return CP_OK;
}

/* PDF dates from SOURCE_DATE_EPOCH (reproducible builds), else a fixed day
 * (the paper's SAE World Congress, 2003-03-03), so output bytes never
 * depend on the clock. */
static void pdf_date(char *buf, size_t n)
{
    long long t = 1046649600LL; /* 2003-03-03T00:00:00Z */
    const char *env = getenv("SOURCE_DATE_EPOCH");
    if (env && *env) {
        char *end = NULL;
        errno = 0;
        long long v = strtoll(env, &end, 10);
        if (errno == 0 && end && *end == '\0' && v >= 0 && v < 253402300800LL)
            t = v;
    }
    time_t tt = (time_t)t;
    struct tm tm;
    if (!gmtime_r(&tt, &tm)) {
        snprintf(buf, n, "2003-03-03T00:00:00Z");
        return;
    }
    snprintf(buf, n, "%04d-%02d-%02dT%02d:%02d:%02dZ", tm.tm_year + 1900, tm.tm_mon + 1,
             tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec);
}

void cp_cairo_free(cp_cairo *c)
{
    if (!c)
        return;
    c->discard = 1;
    cp_svgw_free(c->svgw);
    if (c->cr)
        cairo_destroy(c->cr);
    if (c->surf)
        cairo_surface_destroy(c->surf);
    for (int i = 0; i < CP_FONT_COUNT; i++)
        if (c->faces[i])
            cairo_font_face_destroy(c->faces[i]);
    if (c->fopts)
        cairo_font_options_destroy(c->fopts);
    ft_release(c->ft);
    free(c->svg);
    free(c);
}

cp_status cp_cairo_open(cp_cairo **out, cp_cairo_format fmt, FILE *fp, double w_pt,
                        double h_pt, double dpi, cp_error *err)
{
    cp_cairo_opts o;
    cp_cairo_opts_default(&o);
    o.dpi = dpi;
    return cp_cairo_open_opts(out, fmt, fp, w_pt, h_pt, &o, err);
}

cp_status cp_cairo_open_opts(cp_cairo **out, cp_cairo_format fmt, FILE *fp, double w_pt,
                             double h_pt, const cp_cairo_opts *opts, cp_error *err)
{
    *out = NULL;
    cp_cairo_opts defo;
    cp_cairo_opts_default(&defo);
    if (!opts)
        opts = &defo;
    double dpi = opts->dpi;
    if (!fp)
        return cp_error_set(err, CP_ERR_INPUT, "cairo backend: no output stream");
    cp_status st = cp_cairo_check_size(fmt, w_pt, h_pt, dpi, err);
    if (st != CP_OK)
        return st;
    cp_cairo *c = calloc(1, sizeof *c);
    if (!c)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory for a %s page", fmt_name(fmt));
    c->fmt = fmt;
    c->fp = fp;
    c->opts = *opts;
    if (fmt == CP_CAIRO_SVG) {
        /* groups per series and optional <text>: svg.c, not Cairo */
        cp_status sst = cp_svgw_open(&c->svgw, w_pt, h_pt, opts->svg_text, err);
        if (sst != CP_OK) {
            free(c);
            return sst;
        }
        *out = c;
        return CP_OK;
    }
    if (fmt != CP_CAIRO_PNG)
        c->opts.dpi = 0.0;
    c->ft = calloc(1, sizeof *c->ft);
    if (!c->ft) {
        free(c);
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory for a %s page", fmt_name(fmt));
    }
    FT_Error fe = FT_Init_FreeType(&c->ft->lib);
    if (fe) {
        free(c->ft);
        free(c);
        return cp_error_set(err, CP_ERR_INTERNAL, "FreeType cannot start (error %d)", fe);
    }
    atomic_init(&c->ft->refs, 1);

    double scale = 1.0;
    switch (fmt) {
    case CP_CAIRO_PNG: {
        double wpx, hpx;
        png_pixels(w_pt, h_pt, dpi, &wpx, &hpx);
        c->surf = cairo_image_surface_create(
            opts->transparent ? CAIRO_FORMAT_ARGB32 : CAIRO_FORMAT_RGB24, (int)wpx, (int)hpx);
        scale = dpi / 72.0;
        break;
    }
    case CP_CAIRO_EPS:
    case CP_CAIRO_PS:
        c->surf = cairo_ps_surface_create_for_stream(write_cb, c, w_pt, h_pt);
        if (fmt == CP_CAIRO_EPS)
            cairo_ps_surface_set_eps(c->surf, 1);
        break;
    case CP_CAIRO_PDF:
        c->surf = cairo_pdf_surface_create_for_stream(write_cb, c, w_pt, h_pt);
        break;
    case CP_CAIRO_SVG: /* svg.c, above */
        break;
    }
    cairo_status_t s = cairo_surface_status(c->surf);
    if (s != CAIRO_STATUS_SUCCESS) {
        cp_cairo_free(c);
        return cp_error_set(err, s == CAIRO_STATUS_NO_MEMORY ? CP_ERR_NOMEM : CP_ERR_INTERNAL,
                            "cannot create the %s surface: %s", fmt_name(fmt),
                            cairo_status_to_string(s));
    }
    if (fmt == CP_CAIRO_PDF) {
        char date[32];
        pdf_date(date, sizeof date);
        cairo_pdf_surface_set_metadata(c->surf, CAIRO_PDF_METADATA_CREATE_DATE, date);
        cairo_pdf_surface_set_metadata(c->surf, CAIRO_PDF_METADATA_MOD_DATE, date);
        cairo_pdf_surface_set_metadata(c->surf, CAIRO_PDF_METADATA_CREATOR, "crashpulse");
    }
    c->cr = cairo_create(c->surf);
    c->fopts = cairo_font_options_create();
    s = cairo_status(c->cr);
    if (s == CAIRO_STATUS_SUCCESS)
        s = cairo_font_options_status(c->fopts);
    if (s != CAIRO_STATUS_SUCCESS) {
        cp_cairo_free(c);
        return cp_error_set(err, CP_ERR_INTERNAL, "cairo: %s", cairo_status_to_string(s));
    }
    cairo_font_options_set_hint_metrics(c->fopts, CAIRO_HINT_METRICS_OFF);
    cairo_font_options_set_hint_style(c->fopts, CAIRO_HINT_STYLE_NONE);
    cairo_font_options_set_antialias(c->fopts, CAIRO_ANTIALIAS_GRAY);
    cairo_scale(c->cr, scale, scale);
    cairo_set_line_join(c->cr, CAIRO_LINE_JOIN_ROUND);
    cairo_set_line_cap(c->cr, CAIRO_LINE_CAP_BUTT);
    /* White page, as the figure's background (an EPS's bounding box is
     * then the page; without a background it is what is drawn). */
    if (!opts->transparent) {
        cairo_set_source_rgb(c->cr, 1, 1, 1);
        cairo_paint(c->cr);
    }
    cairo_set_source_rgb(c->cr, 0, 0, 0);
    c->canvas.ops = &cairo_ops;
    c->canvas.impl = c;
    c->canvas.width = w_pt;
    c->canvas.height = h_pt;
    *out = c;
    return CP_OK;
}

cp_canvas *cp_cairo_canvas(cp_cairo *c) { return c->svgw ? cp_svgw_canvas(c->svgw) : &c->canvas; }

cp_status cp_cairo_finish(cp_cairo *c, cp_error *err)
{
    if (!c)
        return cp_error_set(err, CP_ERR_INTERNAL, "cairo backend: finish without a page");
    if (c->svgw) {
        cp_svgw *s = c->svgw;
        c->svgw = NULL;
        cp_status sst = cp_svgw_finish(s, c->fp, err);
        free(c);
        return sst;
    }
    check(c);
    if (c->err.status == CP_OK) {
        if (c->fmt == CP_CAIRO_PNG) {
            if (write_png_fast(c) != 0)
                fail(c, c->write_error ? CP_ERR_IO : CP_ERR_INTERNAL, "writing PNG: %s",
                     c->write_error ? strerror(c->write_errno) : "no pixel data");
        } else {
            cairo_show_page(c->cr);
            cairo_destroy(c->cr);
            c->cr = NULL;
            cairo_surface_finish(c->surf);
            cairo_status_t s = cairo_surface_status(c->surf);
            if (s == CAIRO_STATUS_SUCCESS && !c->write_error &&
                (c->fmt == CP_CAIRO_EPS || c->fmt == CP_CAIRO_PS) && write_ps_stable(c) != 0) {
                c->write_error = 1;
                c->write_errno = errno;
            }
            if (s != CAIRO_STATUS_SUCCESS || c->write_error)
                fail(c, c->write_error ? CP_ERR_IO : CP_ERR_INTERNAL, "writing %s: %s",
                     fmt_name(c->fmt),
                     c->write_error ? strerror(c->write_errno) : cairo_status_to_string(s));
        }
    }
    cp_status st = c->err.status;
    if (st != CP_OK && err)
        *err = c->err;
    cp_cairo_free(c);
    return st;
}

/* Check, then begin the output file of path: alone (set NULL) or as one
 * more file of set. */
static cp_status begin_output(const cp_figure *fig, const char *path, double w_pt, double h_pt,
                              const cp_cairo_opts *o, cp_atomic_set *set, cp_atomic *alone,
                              cp_atomic **a, cp_cairo_format *fmt, cp_error *err)
{
    cp_status st = cp_cairo_format_from_path(path, fmt, err);
    if (st != CP_OK)
        return st;
    if (!fig)
        return cp_error_set(err, CP_ERR_INPUT, "%s: no figure to write", path);
    st = cp_cairo_check_size(*fmt, w_pt, h_pt, o->dpi, err);
    if (st != CP_OK)
        return cp_error_prefix(err, "%s: ", path);
    if (set)
        return cp_atomic_set_begin(set, path, a, err);
    *a = alone;
    return cp_atomic_begin(alone, path, err);
}

/* Render fig into the open output a (of format fmt, for path). */
static cp_status render_into(const cp_figure *fig, cp_cairo_format fmt, cp_atomic *a,
                             const char *path, double w_pt, double h_pt,
                             const cp_cairo_opts *opts, cp_error *err)
{
    cp_cairo *c;
    cp_cairo_opts o = *opts;
    if (cp_figure_style(fig)->transparent)
        o.transparent = 1;
    cp_status st = cp_cairo_open_opts(&c, fmt, a->fp, w_pt, h_pt, &o, err);
    if (st != CP_OK)
        return cp_error_prefix(err, "%s: ", path);
    st = cp_figure_render(fig, cp_cairo_canvas(c), 0.0, 0.0, w_pt, h_pt, err);
    if (st != CP_OK) {
        cp_cairo_free(c);
        return cp_error_prefix(err, "%s: ", path);
    }
    st = cp_cairo_finish(c, err);
    if (st != CP_OK)
        return cp_error_prefix(err, "%s: ", path);
    return CP_OK;
}

cp_status cp_cairo_write_opts(const cp_figure *fig, const char *path, double w_pt,
                              double h_pt, const cp_cairo_opts *o, cp_error *err)
{
    cp_cairo_opts defo;
    cp_cairo_opts_default(&defo);
    if (!o)
        o = &defo;
    cp_atomic alone, *a;
    cp_cairo_format fmt;
    cp_status st = begin_output(fig, path, w_pt, h_pt, o, NULL, &alone, &a, &fmt, err);
    if (st != CP_OK)
        return st;
    st = render_into(fig, fmt, a, path, w_pt, h_pt, o, err);
    if (st != CP_OK) {
        cp_atomic_abort(a);
        return st;
    }
    return cp_atomic_commit(a, err);
}

cp_status cp_cairo_write(const cp_figure *fig, const char *path, double w_pt, double h_pt,
                         double dpi, cp_error *err)
{
    cp_cairo_opts o;
    cp_cairo_opts_default(&o);
    o.dpi = dpi;
    return cp_cairo_write_opts(fig, path, w_pt, h_pt, &o, err);
}

cp_status cp_cairo_write_staged_opts(const cp_figure *fig, const char *path, double w_pt,
                                     double h_pt, const cp_cairo_opts *o, cp_atomic_set *set,
                                     cp_error *err)
{
    cp_cairo_opts defo;
    cp_cairo_opts_default(&defo);
    if (!o)
        o = &defo;
    cp_atomic *a;
    cp_cairo_format fmt;
    cp_status st = begin_output(fig, path, w_pt, h_pt, o, set, NULL, &a, &fmt, err);
    if (st != CP_OK)
        return st;
    /* on failure the file stays in the set, aborted with it by the caller */
    st = render_into(fig, fmt, a, path, w_pt, h_pt, o, err);
    /* complete and closed now: a set of hundreds of figures holds no
     * descriptor per file until it is committed */
    return st == CP_OK ? cp_atomic_finish(a, err) : st;
}

cp_status cp_cairo_write_staged(const cp_figure *fig, const char *path, double w_pt,
                                double h_pt, double dpi, cp_atomic_set *set, cp_error *err)
{
    cp_cairo_opts o;
    cp_cairo_opts_default(&o);
    o.dpi = dpi;
    return cp_cairo_write_staged_opts(fig, path, w_pt, h_pt, &o, set, err);
}
