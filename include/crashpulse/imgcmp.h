/*
 * crashpulse/imgcmp.h — comparing a rendered PNG with a baseline PNG, the
 * method of crashpulse's own image tests: the RMS of the pixel differences
 * (0-255, every channel) of each square block and of the whole image, and
 * a diff image that shows where they differ. `crashpulse check --figures`
 * uses it.
 *
 *     cp_imgcmp_tol tol = CP_IMGCMP_TOL_DEFAULT;
 *     cp_imgcmp_result r;
 *     if (cp_imgcmp_files("new.png", "base.png", tol, "new-diff.png", &r, &err) != CP_OK) ...
 *     if (!r.match) ... r.rms, r.worst ...
 *
 * No state: safe from any thread.
 */
#ifndef CRASHPULSE_IMGCMP_H
#define CRASHPULSE_IMGCMP_H

#include <stddef.h>

#include "crashpulse/status.h"

typedef struct cp_imgcmp_tol {
    int block;        /* block side, px */
    double block_rms; /* no block's RMS above this */
    double rms;       /* nor the whole image's (negative: no limit) */
} cp_imgcmp_tol;

/* 16 x 16 px blocks within RMS 4 and the whole image within RMS 1. */
#define CP_IMGCMP_TOL_DEFAULT ((cp_imgcmp_tol){16, 4.0, 1.0})

typedef struct cp_imgcmp_result {
    int match;          /* same size and within both limits */
    int same_size;
    int w, h, base_w, base_h;
    double rms, worst;  /* whole image; the worst block */
    int worst_x, worst_y;
    size_t bad_blocks, blocks;
    size_t pixels;      /* pixels that differ in any channel */
} cp_imgcmp_result;

/* An 8-bit RGB image, rows top to bottom, w * h * 3 bytes. */
typedef struct cp_imgcmp_image {
    int w, h;
    unsigned char *rgb;
} cp_imgcmp_image;

/* Load any PNG (gray, palette, RGB, with or without alpha), painted over
 * white. 0, or -1 when it cannot be read (im is then empty). */
int cp_imgcmp_load(const char *path, cp_imgcmp_image *im);
void cp_imgcmp_image_free(cp_imgcmp_image *im);
/* Compare a with b within tol into *r (r->match as cp_imgcmp_files). */
void cp_imgcmp_compare(const cp_imgcmp_image *a, const cp_imgcmp_image *b, cp_imgcmp_tol tol,
                       cp_imgcmp_result *r);
/* The diff image of cp_imgcmp_files for a and b (of one size) at path,
 * written atomically. CP_ERR_INPUT when the sizes differ. */
cp_status cp_imgcmp_write_diff(const cp_imgcmp_image *a, const cp_imgcmp_image *b,
                               cp_imgcmp_tol tol, const char *path, cp_error *err);

/* Compare the PNG at got with the one at base (each painted over white);
 * when they do not match and diff_path is not NULL, write there an image of
 * |got - base| x 10 with each block over the limit framed in red (not when
 * the sizes differ). CP_ERR_IO when a file cannot be read or written. */
cp_status cp_imgcmp_files(const char *got, const char *base, cp_imgcmp_tol tol,
                          const char *diff_path, cp_imgcmp_result *r, cp_error *err);

#endif
