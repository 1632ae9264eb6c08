/* imagecmp.h — comparing rendered images with reviewed baselines, for the
 * test programs (cmocka): report pages rasterised by pdftoppm, plot PNGs.
 *
 * A whole-image RMS hides a local change in a large page (a changed header
 * or one changed number moves the RMS of an A4 page by about 2 on the
 * 0-255 scale, as much as anti-aliasing noise could). So images are cut
 * into square blocks and the RMS of each block is compared with a
 * threshold: one changed glyph fills a good part of a 16 x 16 px block and
 * pushes its RMS far above the threshold, however large the page.
 *
 * Baselines are updated, instead of compared, when the environment has
 * CP_UPDATE_BASELINES=1 (`make update-baselines`): the candidate is copied
 * over the baseline whenever their pixels differ at all, and the test
 * passes, saying which file it rewrote. Review the new images (git diff
 * --stat tests/baselines, and look at them) before committing them.
 */
#ifndef CP_IMAGECMP_H
#define CP_IMAGECMP_H

#include <stddef.h>

#include "crashpulse/imgcmp.h"

/* The images and the comparison are the library's (crashpulse/imgcmp.h,
 * what `crashpulse check --figures` uses); this header adds what only the
 * tests need: descriptions, the output directory and the baseline check. */
typedef cp_imgcmp_image cp_image;

/* Load any PNG (gray, palette, RGB, with or without alpha), painted over
 * white. Returns 0, or -1 when it cannot be read (im is then empty). */
int cp_image_load_png(const char *path, cp_image *im);
void cp_image_free(cp_image *im);

typedef struct cp_image_tol {
    int block;        /* block side in pixels; edge blocks may be smaller */
    double block_rms; /* the RMS of every block must not exceed this */
    double rms;       /* the RMS of the whole image must not exceed this too
                       * (a negative value: no whole-image limit) */
} cp_image_tol;

/* 16 x 16 px blocks, each within RMS 4, no whole-image limit. */
#define CP_IMAGE_TOL_DEFAULT ((cp_image_tol){16, 4.0, -1.0})

typedef struct cp_image_diff {
    int same_size;     /* when 0 nothing else is filled in */
    double rms;        /* whole image, every channel, 0-255 */
    double worst;      /* the largest block RMS */
    int worst_x, worst_y; /* top-left pixel of that block */
    size_t bad_blocks; /* blocks above tol.block_rms */
    size_t blocks;     /* blocks in all */
    size_t pixels;     /* pixels that differ in any channel */
} cp_image_diff;

/* Compare a with b. Returns 1 when they match within tol: the same size,
 * no block above tol.block_rms and (if tol.rms >= 0) the whole image
 * within tol.rms; fills *d (may be NULL). */
int cp_image_compare(const cp_image *a, const cp_image *b, cp_image_tol tol, cp_image_diff *d);

/* Write a PNG showing where a and b differ: |a - b| per channel times 10
 * on black, every block above tol.block_rms framed in red. Returns 0 or
 * -1 (sizes differ, or the file cannot be written). */
int cp_image_write_diff(const cp_image *a, const cp_image *b, cp_image_tol tol,
                        const char *path);

/* One line describing d against tol ("same size, worst block RMS ... at
 * (x, y), n of N blocks above ..., whole-image RMS ...") into buf. */
char *cp_image_describe(const cp_image_diff *d, cp_image_tol tol, char *buf, size_t n);

/* Directory for diff images and other test output: $CP_TEST_DIR/out
 * (tests/out/ in the source tree), created when missing. */
const char *cp_test_out_dir(void);

/* The golden-image check. Compare the PNG at got_path with the baseline
 * at base_path; on a mismatch write <cp_test_out_dir>/<name>-diff.png,
 * print the comparison and the paths of the candidate, the baseline and
 * the diff image, and fail the test. A missing baseline fails too, naming
 * the candidate to review. With CP_UPDATE_BASELINES=1 the baseline is
 * rewritten instead (see above). */
#define cp_test_assert_image_matches(got_path, base_path, name, tol)                       \
    cp_test_assert_image_matches_at((got_path), (base_path), (name), (tol), __FILE__, __LINE__)
void cp_test_assert_image_matches_at(const char *got_path, const char *base_path,
                                     const char *name, cp_image_tol tol, const char *file,
                                     int line);

/* 1 when CP_UPDATE_BASELINES=1 is set. */
int cp_test_updating_baselines(void);

#endif
