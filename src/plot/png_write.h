/*
 * plot/png_write.h — the PNG encoder of the Cairo backend (private to the
 * plot layer; the tests use it directly).
 *
 *     int e = cp_png_write_rgb24(fp, cairo_image_surface_get_data(s), w, h,
 *                                cairo_image_surface_get_stride(s));
 *     if (e != 0) ... strerror(e) ...
 *
 * Writes an 8-bit RGB, non-interlaced PNG of a Cairo RGB24 image. A plot is
 * mostly flat colour, so every row is filtered against the row above (PNG
 * filter "Up") and the zlib stream holds runs of one byte value (copies at
 * distance 1) and literals, Huffman-coded per block: several times faster
 * than zlib at level 1 for a file about as large. The bytes depend only on
 * the pixels; nothing is shared between calls (thread-safe).
 */
#ifndef CP_PLOT_PNG_WRITE_H
#define CP_PLOT_PNG_WRITE_H

#include <stdio.h>

/* Encode the w x h pixels at data (rows stride bytes apart, each pixel a
 * native-endian uint32 0x??RRGGBB; the top byte is ignored) and write the
 * whole PNG to fp, which stays open. w and h in [1, 2^31 - 1]. Returns 0, or
 * an errno value: ENOMEM, EINVAL (bad size), or the error of a failed
 * write. */
int cp_png_write_rgb24(FILE *fp, const unsigned char *data, int w, int h, int stride);

/* What else the PNG says: its resolution (a pHYs chunk of dpi / 0.0254
 * pixels per metre, rounded; 0: none) and whether it has an alpha channel
 * (then data is a Cairo ARGB32 image, premultiplied, written as 8-bit
 * RGBA with straight alpha). */
typedef struct cp_png_info {
    double dpi;
    int alpha;
} cp_png_info;

/* As cp_png_write_rgb24 with info (NULL: RGB, no pHYs). */
int cp_png_write(FILE *fp, const unsigned char *data, int w, int h, int stride,
                 const cp_png_info *info);

#endif
