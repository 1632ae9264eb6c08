/* imagecmp.c — see imagecmp.h. */
#include "support/imagecmp.h"

#include "support/testutil.h"

#include <cairo.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int cp_image_load_png(const char *path, cp_image *im)
{
    im->w = im->h = 0;
    im->rgb = NULL;
    cairo_surface_t *s = cairo_image_surface_create_from_png(path);
    if (cairo_surface_status(s) != CAIRO_STATUS_SUCCESS) {
        cairo_surface_destroy(s);
        return -1;
    }
    /* any PNG to RGB24 by painting it over white */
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

void cp_image_free(cp_image *im)
{
    free(im->rgb);
    im->rgb = NULL;
    im->w = im->h = 0;
}

static int block_side(cp_image_tol tol) { return tol.block > 0 ? tol.block : 16; }

/* RMS of the block with top-left (bx, by), over its pixels and channels. */
static double block_rms(const cp_image *a, const cp_image *b, int bx, int by, int bs)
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

int cp_image_compare(const cp_image *a, const cp_image *b, cp_image_tol tol, cp_image_diff *d)
{
    cp_image_diff r;
    memset(&r, 0, sizeof r);
    if (a->w != b->w || a->h != b->h || !a->rgb || !b->rgb) {
        if (d)
            *d = r;
        return 0;
    }
    r.same_size = 1;
    int bs = block_side(tol);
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
        r.pixels += (size_t)differs;
    }
    r.rms = n ? sqrt(sum / (3.0 * (double)n)) : 0.0;
    r.worst = -1.0;
    for (int by = 0; by < a->h; by += bs)
        for (int bx = 0; bx < a->w; bx += bs) {
            double v = block_rms(a, b, bx, by, bs);
            r.blocks++;
            if (v > tol.block_rms)
                r.bad_blocks++;
            if (v > r.worst) {
                r.worst = v;
                r.worst_x = bx;
                r.worst_y = by;
            }
        }
    if (r.worst < 0)
        r.worst = 0.0;
    if (d)
        *d = r;
    return r.bad_blocks == 0 && (tol.rms < 0 || r.rms <= tol.rms);
}

int cp_image_write_diff(const cp_image *a, const cp_image *b, cp_image_tol tol,
                        const char *path)
{
    if (a->w != b->w || a->h != b->h || !a->rgb || !b->rgb)
        return -1;
    cairo_surface_t *s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, a->w, a->h);
    if (cairo_surface_status(s) != CAIRO_STATUS_SUCCESS) {
        cairo_surface_destroy(s);
        return -1;
    }
    cairo_surface_flush(s);
    unsigned char *data = cairo_image_surface_get_data(s);
    int stride = cairo_image_surface_get_stride(s);
    for (int y = 0; y < a->h; y++)
        for (int x = 0; x < a->w; x++) {
            size_t k = 3 * ((size_t)y * (size_t)a->w + (size_t)x);
            uint32_t px = 0;
            for (int c = 0; c < 3; c++) {
                int v = abs((int)a->rgb[k + (size_t)c] - (int)b->rgb[k + (size_t)c]) * 10;
                px = (px << 8) | (uint32_t)(v > 255 ? 255 : v);
            }
            memcpy(data + (size_t)y * (size_t)stride + 4 * (size_t)x, &px, 4);
        }
    cairo_surface_mark_dirty(s);
    cairo_t *cr = cairo_create(s);
    cairo_set_source_rgb(cr, 1, 0, 0);
    cairo_set_line_width(cr, 1.0);
    int bs = block_side(tol);
    for (int by = 0; by < a->h; by += bs)
        for (int bx = 0; bx < a->w; bx += bs)
            if (block_rms(a, b, bx, by, bs) > tol.block_rms) {
                int w = bx + bs < a->w ? bs : a->w - bx, h = by + bs < a->h ? bs : a->h - by;
                cairo_rectangle(cr, bx + 0.5, by + 0.5, w - 1.0, h - 1.0);
                cairo_stroke(cr);
            }
    cairo_destroy(cr);
    int rc = cairo_surface_write_to_png(s, path) == CAIRO_STATUS_SUCCESS ? 0 : -1;
    cairo_surface_destroy(s);
    return rc;
}

char *cp_image_describe(const cp_image_diff *d, cp_image_tol tol, char *buf, size_t n)
{
    if (!d->same_size) {
        snprintf(buf, n, "sizes differ");
        return buf;
    }
    int k = snprintf(buf, n,
                     "worst %dx%d px block RMS %.3f at (%d, %d) (limit %.3f), %zu of %zu blocks "
                     "above it, %zu pixels differ, whole-image RMS %.3f",
                     block_side(tol), block_side(tol), d->worst, d->worst_x, d->worst_y,
                     tol.block_rms, d->bad_blocks, d->blocks, d->pixels, d->rms);
    if (k >= 0 && (size_t)k < n && tol.rms >= 0)
        snprintf(buf + k, n - (size_t)k, " (limit %.3f)", tol.rms);
    return buf;
}

const char *cp_test_out_dir(void)
{
    static char dir[4096];
    snprintf(dir, sizeof dir, "%s/out", cp_test_dir());
    mkdir(dir, 0777); /* exists already, or made now; a failure shows when writing */
    return dir;
}

int cp_test_updating_baselines(void)
{
    const char *v = getenv("CP_UPDATE_BASELINES");
    return v && strcmp(v, "1") == 0;
}

/* Copy the file at from over to, through a temporary file beside it. */
static int copy_file(const char *from, const char *to)
{
    size_t n;
    unsigned char *data = cp_test_slurp(from, &n);
    if (!data)
        return -1;
    char tmp[4200];
    snprintf(tmp, sizeof tmp, "%s.new", to);
    FILE *f = fopen(tmp, "wb");
    int ok = f && fwrite(data, 1, n, f) == n;
    if (f && fclose(f) != 0)
        ok = 0;
    free(data);
    if (!ok || rename(tmp, to) != 0) {
        remove(tmp);
        return -1;
    }
    return 0;
}

void cp_test_assert_image_matches_at(const char *got_path, const char *base_path,
                                     const char *name, cp_image_tol tol, const char *file,
                                     int line)
{
    cp_image got, want;
    if (cp_image_load_png(got_path, &got) != 0) {
        print_error("%s: cannot read the rendered image %s\n", name, got_path);
        _fail(file, line);
        return;
    }
    int have_base = cp_image_load_png(base_path, &want) == 0;
    if (cp_test_updating_baselines()) {
        int identical = have_base && got.w == want.w && got.h == want.h &&
                        memcmp(got.rgb, want.rgb, (size_t)got.w * (size_t)got.h * 3) == 0;
        cp_image_free(&got);
        cp_image_free(&want);
        if (identical) {
            print_message("%s: baseline %s already has these pixels\n", name, base_path);
            return;
        }
        if (copy_file(got_path, base_path) != 0) {
            print_error("%s: cannot rewrite the baseline %s\n", name, base_path);
            _fail(file, line);
            return;
        }
        print_message("%s: baseline %s REWRITTEN from %s (CP_UPDATE_BASELINES=1): review it\n",
                      name, base_path, got_path);
        return;
    }
    if (!have_base) {
        cp_image_free(&got);
        print_error("%s: no baseline %s; look at %s and, if it is right, make it the baseline "
                    "(CP_UPDATE_BASELINES=1, see tests/support/imagecmp.h)\n",
                    name, base_path, got_path);
        _fail(file, line);
        return;
    }
    cp_image_diff d;
    int match = cp_image_compare(&got, &want, tol, &d);
    if (!match) {
        char diff[4200], msg[512];
        snprintf(diff, sizeof diff, "%s/%s-diff.png", cp_test_out_dir(), name);
        int wrote = cp_image_write_diff(&got, &want, tol, diff) == 0;
        if (!d.same_size)
            snprintf(msg, sizeof msg, "size %dx%d, baseline %dx%d", got.w, got.h, want.w,
                     want.h);
        else
            cp_image_describe(&d, tol, msg, sizeof msg);
        print_error("%s: the image differs from its baseline: %s\n"
                    "  rendered: %s\n  baseline: %s\n  diff:     %s\n",
                    name, msg, got_path, base_path, wrote ? diff : "(not written)");
    }
    cp_image_free(&got);
    cp_image_free(&want);
    if (!match)
        _fail(file, line);
}
