/* test_plot_png.c — the PNG encoder (plot/png_write.h).
 *
 * Every image is decoded again by libpng (which checks each chunk's CRC and,
 * through zlib, the stream's Adler-32) and must give back exactly the pixels
 * encoded. The images are made to reach the encoder's corners: one pixel,
 * noise (every literal, several blocks), flat colour (runs longer than one
 * copy, whole rows equal to the row above), runs of every length around the
 * 258-byte copy limit, and a skewed byte histogram whose optimal Huffman code
 * is deeper than deflate's 15 bits. */
#include "support/testutil.h"

#include <errno.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plot/png_write.h"

typedef struct img {
    int w, h, stride;
    uint32_t *px; /* 0x??RRGGBB, stride / 4 words a row */
} img;

static img img_new(int w, int h, int pad)
{
    img im = {w, h, 4 * (w + pad), NULL};
    im.px = calloc((size_t)(w + pad) * (size_t)h, 4);
    assert_non_null(im.px);
    return im;
}

static uint32_t *at(const img *im, int x, int y)
{
    return im->px + (size_t)y * (size_t)(im->stride / 4) + (size_t)x;
}

/* xorshift64: a fixed pseudo-random sequence, state held by the caller. */
static uint64_t rnd(uint64_t *s)
{
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    return *s;
}

/* Encode im into memory; returns the bytes (caller frees). */
static unsigned char *encode(const img *im, size_t *len)
{
    FILE *fp = tmpfile();
    assert_non_null(fp);
    assert_int_equal(cp_png_write_rgb24(fp, (const unsigned char *)im->px, im->w, im->h, im->stride), 0);
    long n = ftell(fp);
    assert_true(n > 0);
    unsigned char *buf = malloc((size_t)n);
    assert_non_null(buf);
    rewind(fp);
    assert_int_equal(fread(buf, 1, (size_t)n, fp), (size_t)n);
    fclose(fp);
    *len = (size_t)n;
    return buf;
}

static uint32_t be32(const unsigned char *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

/* Encode, check the file's frame, decode with libpng and compare every
 * pixel. Returns the file size. */
static size_t round_trip(const img *im)
{
    size_t n;
    unsigned char *buf = encode(im, &n);
    static const unsigned char sig[8] = {137, 80, 78, 71, 13, 10, 26, 10};
    assert_true(n > 8 + 25 + 12);
    assert_memory_equal(buf, sig, 8);
    /* IHDR: 13 bytes, width, height, depth 8, colour type 2 (RGB). */
    assert_int_equal(be32(buf + 8), 13);
    assert_memory_equal(buf + 12, "IHDR", 4);
    assert_int_equal(be32(buf + 16), (uint32_t)im->w);
    assert_int_equal(be32(buf + 20), (uint32_t)im->h);
    assert_int_equal(buf[24], 8);
    assert_int_equal(buf[25], 2);
    /* IEND: empty, its CRC-32 is the constant AE 42 60 82 of every PNG. */
    static const unsigned char iend[12] = {0, 0, 0, 0, 'I', 'E', 'N', 'D', 0xae, 0x42, 0x60, 0x82};
    assert_memory_equal(buf + n - 12, iend, 12);

    png_image pi;
    memset(&pi, 0, sizeof pi);
    pi.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_memory(&pi, buf, n))
        fail_msg("libpng: %s", pi.message);
    assert_int_equal(pi.width, (png_uint_32)im->w);
    assert_int_equal(pi.height, (png_uint_32)im->h);
    pi.format = PNG_FORMAT_RGB;
    unsigned char *rgb = malloc(PNG_IMAGE_SIZE(pi));
    assert_non_null(rgb);
    if (!png_image_finish_read(&pi, NULL, rgb, 0, NULL))
        fail_msg("libpng: %s", pi.message);
    size_t bad = 0;
    for (int y = 0; y < im->h; y++)
        for (int x = 0; x < im->w; x++) {
            uint32_t p = *at(im, x, y);
            const unsigned char *q = rgb + 3 * ((size_t)y * (size_t)im->w + (size_t)x);
            bad += q[0] != ((p >> 16) & 0xff) || q[1] != ((p >> 8) & 0xff) || q[2] != (p & 0xff);
        }
    assert_int_equal(bad, 0);
    free(rgb);
    free(buf);
    return n;
}

static void one_pixel(void **state)
{
    (void)state;
    img im = img_new(1, 1, 0);
    *at(&im, 0, 0) = 0x00c08040u;
    round_trip(&im);
    free(im.px);
}

/* Random pixels: no runs to speak of, every byte value a literal, and more
 * tokens than one block holds. Padding between rows must be skipped. */
static void noise(void **state)
{
    (void)state;
    uint64_t s = 88172645463325252ull;
    img im = img_new(301, 203, 3);
    for (int y = 0; y < im.h; y++)
        for (int x = 0; x < im.w; x++)
            *at(&im, x, y) = (uint32_t)rnd(&s);
    round_trip(&im);
    free(im.px);
}

/* One colour: the first row is one run of 9000 equal bytes, every later row
 * equals the row above. Deflate cannot beat about 1032:1 (a 258-byte copy
 * takes at least 2 bits); the file must be within twice that. Then the same
 * with a different first row. */
static void flat(void **state)
{
    (void)state;
    img im = img_new(3000, 400, 0);
    for (int y = 0; y < im.h; y++)
        for (int x = 0; x < im.w; x++)
            *at(&im, x, y) = 0x00ffffffu;
    size_t n = round_trip(&im);
    print_message("flat %d x %d: %zu bytes\n", im.w, im.h, n);
    assert_true(n < (size_t)im.w * (size_t)im.h * 3 / 516);
    for (int x = 0; x < im.w; x++)
        *at(&im, x, 0) = 0x00333333u;
    round_trip(&im);
    free(im.px);
}

/* Horizontal runs of grey (all three bytes equal, so the filtered bytes run
 * across pixels) of every length from 1 to 300 pixels, shifted by one pixel
 * each row, so rows differ from the row above at many places. */
static void runs_of_every_length(void **state)
{
    (void)state;
    img im = img_new(1500, 60, 0);
    uint64_t s = 1;
    for (int y = 0; y < im.h; y++) {
        int x = 0, len = 1 + y;
        while (x < im.w) {
            uint32_t g = (uint32_t)(rnd(&s) & 0xff);
            for (int k = 0; k < len && x < im.w; k++, x++)
                *at(&im, (x + y) % im.w, y) = g * 0x010101u;
            len = len % 300 + 1;
        }
    }
    round_trip(&im);
    /* Byte runs of 255..263 (85..88 grey pixels less or more) in row 0, against zero. */
    img im2 = img_new(1200, 2, 0);
    int x = 0;
    for (int r = 255; r <= 263 && x < im2.w; r++) {
        for (int k = 0; k < r && x < im2.w; k++, x++)
            *at(&im2, x, 0) = (r & 1) ? 0x00ffffffu : 0x00000000u;
        if (x < im2.w)
            *at(&im2, x++, 0) = 0x00102030u;
    }
    round_trip(&im2);
    free(im.px);
    free(im2.px);
}

/* A single row whose bytes follow Fibonacci counts (1, 1, 2, 3, 5, ...): the
 * optimal Huffman code for them is 17 bits deep, more than deflate
 * allows, so the encoder has to limit it. */
static void skewed_histogram(void **state)
{
    (void)state;
    enum { NSYM = 30 };
    size_t count[NSYM], total = 0;
    count[0] = count[1] = 1;
    for (int i = 2; i < NSYM; i++)
        count[i] = count[i - 1] + count[i - 2];
    for (int i = 0; i < NSYM; i++)
        total += count[i];
    int w = (int)((total + 2) / 3);
    unsigned char *bytes = calloc((size_t)w * 3, 1);
    assert_non_null(bytes);
    /* Deal the symbols round-robin, so equal bytes rarely touch. */
    size_t k = 0;
    while (k < total)
        for (int i = 0; i < NSYM && k < total; i++)
            if (count[i] > 0) {
                count[i]--;
                bytes[k++] = (unsigned char)(17 * i + 3);
            }
    img im = img_new(w, 1, 0);
    for (int x = 0; x < w; x++)
        *at(&im, x, 0) = (uint32_t)bytes[3 * x] << 16 | (uint32_t)bytes[3 * x + 1] << 8 | bytes[3 * x + 2];
    round_trip(&im);
    free(bytes);
    free(im.px);
}

/* The top byte of a pixel is not part of the picture: it changes neither
 * the decoded pixels nor the file. The same image gives the same bytes. */
static void top_byte_ignored_and_same_bytes(void **state)
{
    (void)state;
    uint64_t s = 7;
    img a = img_new(257, 31, 1), b = img_new(257, 31, 1);
    for (int y = 0; y < a.h; y++)
        for (int x = 0; x < a.w; x++) {
            uint32_t p = (x / 40 + y / 8) % 3 == 0 ? 0xffffffu : (uint32_t)(rnd(&s) & 0xffffffu);
            *at(&a, x, y) = p;
            *at(&b, x, y) = p | (uint32_t)(rnd(&s) & 0xff) << 24;
        }
    round_trip(&b);
    size_t na, nb, na2;
    unsigned char *fa = encode(&a, &na), *fb = encode(&b, &nb), *fa2 = encode(&a, &na2);
    assert_int_equal(na, nb);
    assert_memory_equal(fa, fb, na);
    assert_int_equal(na, na2);
    assert_memory_equal(fa, fa2, na);
    free(fa);
    free(fb);
    free(fa2);
    free(a.px);
    free(b.px);
}

static void bad_arguments_and_write_errors(void **state)
{
    (void)state;
    uint32_t px[4] = {0};
    FILE *fp = tmpfile();
    assert_non_null(fp);
    assert_int_equal(cp_png_write_rgb24(fp, (const unsigned char *)px, 0, 1, 4), EINVAL);
    assert_int_equal(cp_png_write_rgb24(fp, (const unsigned char *)px, 2, 0, 8), EINVAL);
    assert_int_equal(cp_png_write_rgb24(fp, (const unsigned char *)px, 2, 2, 4), EINVAL);
    assert_int_equal(cp_png_write_rgb24(fp, NULL, 2, 2, 8), EINVAL);
    assert_int_equal(cp_png_write_rgb24(NULL, (const unsigned char *)px, 2, 2, 8), EINVAL);
    assert_int_equal(ftell(fp), 0);
    fclose(fp);
    /* A full device: the encoder reports the failed write (noise is far
     * larger than a stdio buffer, so the error shows before fclose). */
    FILE *full = fopen("/dev/full", "wb");
    if (!full) {
        skip();
        return;
    }
    uint64_t s = 99;
    img im = img_new(300, 300, 0);
    for (int y = 0; y < im.h; y++)
        for (int x = 0; x < im.w; x++)
            *at(&im, x, y) = (uint32_t)rnd(&s);
    assert_int_equal(cp_png_write_rgb24(full, (const unsigned char *)im.px, im.w, im.h, im.stride),
                     ENOSPC);
    fclose(full);
    free(im.px);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(one_pixel),
        cmocka_unit_test(noise),
        cmocka_unit_test(flat),
        cmocka_unit_test(runs_of_every_length),
        cmocka_unit_test(skewed_histogram),
        cmocka_unit_test(top_byte_ignored_and_same_bytes),
        cmocka_unit_test(bad_arguments_and_write_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
