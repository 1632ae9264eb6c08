/* imgcmp.c — PNG against a baseline by block and whole-image RMS
 * (imgcmp.h). PNGs are read with Cairo (libpng underneath) and converted
 * to RGB over white; the diff image goes through crashpulse's encoder. */
#include "crashpulse/imgcmp.h"

#include <cairo.h>
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "crashpulse/fileio.h"
#include "plot/png_write.h"

typedef cp_imgcmp_image img;

int cp_imgcmp_load(const char *path, cp_imgcmp_image *im)
{
    im->w = im->h = 0;
    im->rgb = NULL;
    cairo_surface_t *s = cairo_image_surface_create_from_png(path);
    if (cairo_surface_status(s) != CAIRO_STATUS_SUCCESS) {
        cairo_surface_destroy(s);
        return -1;
    }
    int w = cairo_image_surface_get_width(s), h = cairo_image_surface_get_height(s);
    cairo_surface_t *d = cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h);
    cairo_t *cr = cairo_create(d);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    cairo_set_source_surface(cr, s, 0, 0);
    cairo_paint(cr);
    cairo_destroy(cr);
    cairo_surface_flush(d);
    unsigned char *rgb = malloc((size_t)w * (size_t)h * 3 + 1);
    if (!rgb || cairo_surface_status(d) != CAIRO_STATUS_SUCCESS) {
        free(rgb);
        cairo_surface_destroy(d);
        cairo_surface_destroy(s);
        return -1;
    }
    const unsigned char *data = cairo_image_surface_get_data(d);
    int stride = cairo_image_surface_get_stride(d);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            uint32_t px;
            memcpy(&px, data + (size_t)y * (size_t)stride + 4 * (size_t)x, 4);
            unsigned char *o = rgb + 3 * ((size_t)y * (size_t)w + (size_t)x);
            o[0] = (unsigned char)((px >> 16) & 0xff);
            o[1] = (unsigned char)((px >> 8) & 0xff);
            o[2] = (unsigned char)(px & 0xff);
        }
    cairo_surface_destroy(d);
    cairo_surface_destroy(s);
    im->w = w;
    im->h = h;
    im->rgb = rgb;
    return 0;
}

static double block_rms(const img *a, const img *b, int bx, int by, int bs)
{
    double sum = 0.0;
    int x1 = bx + bs < a->w ? bx + bs : a->w, y1 = by + bs < a->h ? by + bs : a->h;
    for (int y = by; y < y1; y++) {
        size_t k = 3 * ((size_t)y * (size_t)a->w + (size_t)bx);
        for (int i = 0; i < 3 * (x1 - bx); i++) {
            double e = (double)a->rgb[k + (size_t)i] - (double)b->rgb[k + (size_t)i];
            sum += e * e;
        }
    }
    return sqrt(sum / (3.0 * (double)(x1 - bx) * (double)(y1 - by)));
}

void cp_imgcmp_image_free(cp_imgcmp_image *im)
{
    free(im->rgb);
    im->rgb = NULL;
    im->w = im->h = 0;
}

static int write_diff(const img *a, const img *b, cp_imgcmp_tol tol, const char *path,
                      cp_error *err)
{
    int bs = tol.block > 0 ? tol.block : 16;
    size_t n = (size_t)a->w * (size_t)a->h;
    uint32_t *px = malloc(n * sizeof *px);
    if (!px) {
        cp_error_set(err, CP_ERR_NOMEM, "out of memory for a diff image");
        return -1;
    }
    for (size_t i = 0; i < n; i++) {
        uint32_t v = 0;
        for (int c = 0; c < 3; c++) {
            int d = abs((int)a->rgb[3 * i + (size_t)c] - (int)b->rgb[3 * i + (size_t)c]) * 10;
            v = v << 8 | (uint32_t)(d > 255 ? 255 : d);
        }
        px[i] = v;
    }
    for (int by = 0; by < a->h; by += bs)
        for (int bx = 0; bx < a->w; bx += bs) {
            if (block_rms(a, b, bx, by, bs) <= tol.block_rms)
                continue;
            int x1 = bx + bs < a->w ? bx + bs : a->w, y1 = by + bs < a->h ? by + bs : a->h;
            for (int x = bx; x < x1; x++)
                px[(size_t)by * (size_t)a->w + (size_t)x] =
                    px[(size_t)(y1 - 1) * (size_t)a->w + (size_t)x] = 0xff0000u;
            for (int y = by; y < y1; y++)
                px[(size_t)y * (size_t)a->w + (size_t)bx] =
                    px[(size_t)y * (size_t)a->w + (size_t)(x1 - 1)] = 0xff0000u;
        }
    cp_atomic at;
    if (cp_atomic_begin(&at, path, err) != CP_OK) {
        free(px);
        return -1;
    }
    int e = cp_png_write_rgb24(at.fp, (const unsigned char *)px, a->w, a->h, 4 * a->w);
    free(px);
    if (e != 0) {
        cp_atomic_abort(&at);
        cp_error_set(err, CP_ERR_IO, "%s: %s", path, strerror(e));
        return -1;
    }
    return cp_atomic_commit(&at, err) == CP_OK ? 0 : -1;
}

cp_status cp_imgcmp_write_diff(const cp_imgcmp_image *a, const cp_imgcmp_image *b,
                               cp_imgcmp_tol tol, const char *path, cp_error *err)
{
    if (a->w != b->w || a->h != b->h || !a->rgb || !b->rgb)
        return cp_error_set(err, CP_ERR_INPUT, "%s: the images differ in size", path);
    return write_diff(a, b, tol, path, err) == 0 ? CP_OK : (err ? err->status : CP_ERR_IO);
}

void cp_imgcmp_compare(const cp_imgcmp_image *a, const cp_imgcmp_image *b, cp_imgcmp_tol tol,
                       cp_imgcmp_result *r)
{
    memset(r, 0, sizeof *r);
    r->w = a->w;
    r->h = a->h;
    r->base_w = b->w;
    r->base_h = b->h;
    r->same_size = a->w == b->w && a->h == b->h && a->rgb && b->rgb;
    if (!r->same_size)
        return;
    int bs = tol.block > 0 ? tol.block : 16;
    double sum = 0.0;
    size_t n = (size_t)a->w * (size_t)a->h;
    for (size_t i = 0; i < n; i++) {
        const unsigned char *p = a->rgb + 3 * i, *q = b->rgb + 3 * i;
        int differs = 0;
        for (int c = 0; c < 3; c++) {
            double e = (double)p[c] - (double)q[c];
            sum += e * e;
            differs |= p[c] != q[c];
        }
        r->pixels += (size_t)differs;
    }
    r->rms = n ? sqrt(sum / (3.0 * (double)n)) : 0.0;
    for (int by = 0; by < a->h; by += bs)
        for (int bx = 0; bx < a->w; bx += bs) {
            double v = block_rms(a, b, bx, by, bs);
            r->blocks++;
            if (v > tol.block_rms)
                r->bad_blocks++;
            if (v > r->worst) {
                r->worst = v;
                r->worst_x = bx;
                r->worst_y = by;
            }
        }
    r->match = r->bad_blocks == 0 && (tol.rms < 0.0 || r->rms <= tol.rms);
}

cp_status cp_imgcmp_files(const char *got, const char *base, cp_imgcmp_tol tol,
                          const char *diff_path, cp_imgcmp_result *r, cp_error *err)
{
    memset(r, 0, sizeof *r);
    img a, b;
    if (cp_imgcmp_load(got, &a) != 0)
        return cp_error_set(err, CP_ERR_IO, "%s: cannot be read as a PNG", got);
    if (cp_imgcmp_load(base, &b) != 0) {
        cp_imgcmp_image_free(&a);
        return cp_error_set(err, CP_ERR_IO, "%s: cannot be read as a PNG", base);
    }
    cp_imgcmp_compare(&a, &b, tol, r);
    cp_status st = CP_OK;
    if (r->same_size && !r->match && diff_path && write_diff(&a, &b, tol, diff_path, err) != 0)
        st = err ? err->status : CP_ERR_IO;
    cp_imgcmp_image_free(&a);
    cp_imgcmp_image_free(&b);
    return st;
}
