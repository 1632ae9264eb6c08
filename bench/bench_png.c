/* bench_png.c — crashpulse's own PNG encoder against libpng with zlib's
 * run-length strategy (Z_RLE, the closest thing a Debian library offers)
 * on the same pixels: the 200 dpi summary figure of the no-braking case.
 *
 *   bench png.own median X ms (n=N)            cp_png_write_rgb24
 *   bench png.libpng_rle1 median X ms (n=N)    libpng, Up filter, zlib level 1, Z_RLE
 *   bench png.libpng_rle6 median X ms (n=N)    the same at level 6
 *   bench png.libpng_fast median X ms (n=N)    libpng, Up filter, zlib level 1 (default strategy)
 *   bench png.NAME.size median X bytes (n=1)   the size of each
 *
 * Every encoder writes into /dev/null for the times and into a temporary
 * file for the sizes; the pixels are the figure decoded once with libpng.
 */
#include "support/benchutil.h"
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <zlib.h>

#include "crashpulse/analysis.h"
#include "crashpulse/cairo_out.h"
#include "crashpulse/figures.h"
#include "plot/png_write.h"

#define REPS 21

typedef struct pixels {
    unsigned char *bgra; /* native-endian 0xAARRGGBB words, as Cairo's RGB24 */
    unsigned char *rgb;  /* the same as RGB rows, for libpng */
    int w, h;
} pixels;

static int make_figure(const char *path, cp_error *err)
{
    cp_case c;
    cp_case_default(&c);
    cp_solver *s = NULL;
    cp_analysis a;
    cp_analysis_init(&a);
    int rc = -1;
    if (cp_solver_new(&s, err) == CP_OK && cp_analyze(s, &c, CP_SIM_HISTORY, &a, err) == CP_OK) {
        const cp_analysis *one[1] = {&a};
        cp_figure *fig = NULL;
        double w, h;
        cp_figure_default_size(CP_FIGURE_SUMMARY, &w, &h);
        if (cp_figure_build(CP_FIGURE_SUMMARY, one, 1, NULL, &fig, err) == CP_OK &&
            cp_cairo_write(fig, path, w, h, 200.0, err) == CP_OK)
            rc = 0;
        cp_figure_free(fig);
    }
    cp_analysis_free(&a);
    cp_solver_free(s);
    return rc;
}

static int load(const char *path, pixels *p)
{
    png_image im;
    memset(&im, 0, sizeof im);
    im.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&im, path))
        return -1;
    im.format = PNG_FORMAT_BGRA;
    p->w = (int)im.width;
    p->h = (int)im.height;
    p->bgra = malloc(PNG_IMAGE_SIZE(im));
    p->rgb = malloc((size_t)p->w * (size_t)p->h * 3);
    if (!p->bgra || !p->rgb || !png_image_finish_read(&im, NULL, p->bgra, 0, NULL))
        return -1;
    for (size_t i = 0; i < (size_t)p->w * (size_t)p->h; i++) {
        p->rgb[3 * i] = p->bgra[4 * i + 2];
        p->rgb[3 * i + 1] = p->bgra[4 * i + 1];
        p->rgb[3 * i + 2] = p->bgra[4 * i];
    }
    return 0;
}

/* libpng with the Up filter at zlib level `level` and `strategy`. */
static int libpng_write(FILE *fp, const pixels *p, int level, int strategy)
{
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    png_infop info = png ? png_create_info_struct(png) : NULL;
    if (!info) {
        png_destroy_write_struct(&png, NULL);
        return -1;
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        return -1;
    }
    png_init_io(png, fp);
    png_set_IHDR(png, info, (png_uint_32)p->w, (png_uint_32)p->h, 8, PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_filter(png, 0, PNG_FILTER_UP);
    png_set_compression_level(png, level);
    png_set_compression_strategy(png, strategy);
    png_write_info(png, info);
    for (int y = 0; y < p->h; y++)
        png_write_row(png, p->rgb + (size_t)y * (size_t)p->w * 3);
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    return 0;
}

enum { OWN, RLE1, RLE6, FAST, N_ENC };
static const char *const names[N_ENC] = {"own", "libpng_rle1", "libpng_rle6", "libpng_fast"};

static int encode(int which, FILE *fp, const pixels *p)
{
    switch (which) {
    case OWN: return cp_png_write_rgb24(fp, p->bgra, p->w, p->h, 4 * p->w) == 0 ? 0 : -1;
    case RLE1: return libpng_write(fp, p, 1, Z_RLE);
    case RLE6: return libpng_write(fp, p, 6, Z_RLE);
    default: return libpng_write(fp, p, 1, Z_DEFAULT_STRATEGY);
    }
}

int main(void)
{
    cp_error err;
    char dir[] = "/tmp/cp_bench_png_XXXXXX", path[64];
    if (!mkdtemp(dir)) {
        perror("bench_png");
        return 1;
    }
    snprintf(path, sizeof path, "%s/summary.png", dir);
    pixels p = {0};
    if (make_figure(path, &err) != 0 || load(path, &p) != 0) {
        fprintf(stderr, "bench_png: cannot make the figure: %s\n", err.msg);
        remove(path);
        rmdir(dir);
        return 1;
    }
    FILE *null = fopen("/dev/null", "wb");
    for (int k = 0; k < N_ENC && null; k++) {
        double t[REPS];
        for (int i = 0; i < REPS; i++) {
            double t0 = cp_bench_now_ms();
            if (encode(k, null, &p) != 0) {
                fprintf(stderr, "bench_png: %s failed\n", names[k]);
                return 1;
            }
            t[i] = cp_bench_now_ms() - t0;
        }
        FILE *f = fopen(path, "wb");
        long size = -1;
        if (f && encode(k, f, &p) == 0)
            size = ftell(f);
        if (f)
            fclose(f);
        printf("bench png.%s median %.2f ms (n=%d) [%d x %d px]\n", names[k],
               cp_bench_median(t, REPS), REPS, p.w, p.h);
        printf("bench png.%s.size median %ld bytes (n=1)\n", names[k], size);
    }
    if (null)
        fclose(null);
    remove(path);
    rmdir(dir);
    free(p.bgra);
    free(p.rgb);
    return 0;
}
