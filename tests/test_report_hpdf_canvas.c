/* test_report_hpdf_canvas.c — the libharu canvas backend (hpdf_canvas.h):
 * geometry lands where canvas.h says (top-left origin), clips clip, text is
 * embedded UTF-8 and measured with the font's own advance widths, errors
 * surface as values. External checks use qpdf, pdffonts, pdftotext and
 * pdftoppm with arguments chosen here. */
#include "support/testutil.h"

#include <ft2build.h>
#include FT_FREETYPE_H
#include FT_ADVANCES_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "crashpulse/fileio.h"
#include "crashpulse/hpdf_canvas.h"

static char tmpdir[256];

static int setup(void **state)
{
    (void)state;
    snprintf(tmpdir, sizeof tmpdir, "/tmp/cp_test_hpdf_XXXXXX");
    return mkdtemp(tmpdir) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[512];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
    return system(cmd) == 0 ? 0 : -1;
}


static void write_pdf(cp_hpdf *d, const char *path)
{
    unsigned char *buf;
    size_t len;
    cp_error err;
    cp_status st = cp_hpdf_finish(d, &buf, &len, &err);
    if (st != CP_OK)
        print_error("cp_hpdf_finish: %s\n", err.msg);
    assert_int_equal(st, CP_OK);
    assert_true(len > 100);
    assert_memory_equal(buf, "%PDF-", 5);
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(buf, 1, len, f), len);
    assert_int_equal(fclose(f), 0);
    free(buf);
}

/* Binary PPM (P6) reader for pdftoppm output. */
typedef struct ppm {
    int w, h;
    unsigned char *px;
} ppm;

static ppm read_ppm(const char *path)
{
    ppm im = {0, 0, NULL};
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    int maxv;
    assert_int_equal(fscanf(f, "P6 %d %d %d", &im.w, &im.h, &maxv), 3);
    fgetc(f);
    im.px = malloc((size_t)im.w * (size_t)im.h * 3);
    assert_non_null(im.px);
    assert_int_equal(fread(im.px, 3, (size_t)im.w * (size_t)im.h, f),
                     (size_t)im.w * (size_t)im.h);
    fclose(f);
    return im;
}

static const unsigned char *pixel(const ppm *im, int x, int y)
{
    return im->px + ((size_t)y * (size_t)im->w + (size_t)x) * 3;
}

/* A 200 x 100 pt page at 72 dpi: one pixel per point, so canvas
 * coordinates can be checked directly in the raster. */
static void geometry_and_clip(void **state)
{
    (void)state;
    cp_hpdf *d;
    cp_error err;
    assert_int_equal(cp_hpdf_new(&d, &err), CP_OK);
    assert_int_equal(cp_hpdf_add_page(d, 200, 100), CP_OK);
    cp_canvas *cv = cp_hpdf_canvas(d);
    assert_true(cv->width == 200 && cv->height == 100);

    /* Red square at the top left: canvas y grows downwards. */
    cp_canvas_set_color(cv, (cp_color){1, 0, 0, 1});
    cp_canvas_rectangle(cv, 10, 10, 30, 20);
    cp_canvas_fill(cv);

    /* Blue fill of the whole right half, clipped to x in [120, 160]. */
    cp_canvas_clip_push(cv, 120, 0, 40, 100);
    /* colour set after the path is begun, as Cairo allows */
    cp_canvas_rectangle(cv, 100, 0, 100, 100);
    cp_canvas_set_color(cv, (cp_color){0, 0, 1, 1});
    cp_canvas_fill(cv);
    cp_canvas_clip_pop(cv);

    /* Green circle centred at (60, 70), radius 10, filled. */
    cp_canvas_set_color(cv, (cp_color){0, 1, 0, 1});
    cp_canvas_circle(cv, 60, 70, 10);
    cp_canvas_fill(cv);

    /* A thick dashed black line along y = 90 from x = 0 to 100 (dash 10 on 10 off). */
    double dash[2] = {10, 10};
    cp_canvas_set_color(cv, (cp_color){0, 0, 0, 1});
    cp_canvas_set_line_width(cv, 4);
    cp_canvas_set_dash(cv, dash, 2, 0);
    cp_canvas_move_to(cv, 0, 90);
    cp_canvas_line_to(cv, 100, 90);
    cp_canvas_stroke(cv);

    char pdf[512], cmd[1200], png[512];
    snprintf(pdf, sizeof pdf, "%s/geom.pdf", tmpdir);
    write_pdf(d, pdf);
    cp_hpdf_free(d);

    snprintf(png, sizeof png, "%s/geom", tmpdir);
    snprintf(cmd, sizeof cmd, "pdftoppm -r 72 -singlefile '%s' '%s'", pdf, png);
    free(cp_test_tool(cmd));
    snprintf(png, sizeof png, "%s/geom.ppm", tmpdir);
    ppm im = read_ppm(png);
    assert_int_equal(im.w, 200);
    assert_int_equal(im.h, 100);

    const unsigned char *p = pixel(&im, 25, 20); /* inside the red square */
    assert_true(p[0] > 200 && p[1] < 50 && p[2] < 50);
    p = pixel(&im, 25, 80); /* same x, near the bottom: white */
    assert_true(p[0] > 240 && p[1] > 240 && p[2] > 240);
    p = pixel(&im, 140, 50); /* inside the clip: blue */
    assert_true(p[0] < 50 && p[1] < 50 && p[2] > 200);
    p = pixel(&im, 110, 50); /* filled rectangle, but outside the clip */
    assert_true(p[0] > 240 && p[1] > 240 && p[2] > 240);
    p = pixel(&im, 180, 50);
    assert_true(p[0] > 240 && p[1] > 240 && p[2] > 240);
    p = pixel(&im, 60, 70); /* circle centre */
    assert_true(p[0] < 50 && p[1] > 200 && p[2] < 50);
    p = pixel(&im, 60, 57); /* 13 pt above the centre: outside r = 10 */
    assert_true(p[0] > 240 && p[1] > 240 && p[2] > 240);
    p = pixel(&im, 5, 90); /* first dash, on */
    assert_true(p[0] < 60 && p[1] < 60 && p[2] < 60);
    p = pixel(&im, 15, 90); /* first gap, off */
    assert_true(p[0] > 200 && p[1] > 200 && p[2] > 200);
    p = pixel(&im, 25, 90); /* second dash */
    assert_true(p[0] < 60 && p[1] < 60 && p[2] < 60);
    free(im.px);
}

/* Advance width of utf8 in the TTF, computed here with FreeType from the
 * font's hmtx table, points at size. */
static double ft_width(const char *font_file, const unsigned int *codepoints, int n,
                       double size)
{
    FT_Library lib;
    FT_Face face;
    char path[CP_PATH_MAX];
    cp_data_path(path, sizeof path, "fonts", font_file);
    assert_int_equal(FT_Init_FreeType(&lib), 0);
    assert_int_equal(FT_New_Face(lib, path, 0, &face), 0);
    double sum = 0;
    for (int i = 0; i < n; i++) {
        FT_Fixed adv;
        FT_UInt gi = FT_Get_Char_Index(face, codepoints[i]);
        assert_true(gi != 0);
        assert_int_equal(FT_Get_Advance(face, gi, FT_LOAD_NO_SCALE, &adv), 0);
        sum += (double)adv;
    }
    double w = sum / face->units_per_EM * size;
    FT_Done_Face(face);
    FT_Done_FreeType(lib);
    return w;
}

static void text_metrics(void **state)
{
    (void)state;
    cp_hpdf *d;
    cp_error err;
    assert_int_equal(cp_hpdf_new(&d, &err), CP_OK);
    assert_int_equal(cp_hpdf_add_page(d, 300, 200), CP_OK);
    cp_canvas *cv = cp_hpdf_canvas(d);

    /* "Δv₁ = 0.75" : U+0394 v U+2081 space = space 0 . 7 5 */
    const unsigned int cps[] = {0x394, 'v', 0x2081, ' ', '=', ' ', '0', '.', '7', '5'};
    double want = ft_width("DejaVuSans.ttf", cps, 10, 12.0);
    double got = cp_canvas_text_width(cv, "Δv₁ = 0.75", CP_FONT_REGULAR, 12.0);
    /* the PDF's width table rounds each glyph to 1/1000 em: <= 10 glyphs * 0.012 pt */
    assert_near(got, want, 10 * 0.012);

    const unsigned int bold[] = {'W', 'i', 'd', 't', 'h'};
    assert_near(cp_canvas_text_width(cv, "Width", CP_FONT_BOLD, 20.0),
                ft_width("DejaVuSans-Bold.ttf", bold, 5, 20.0), 5 * 0.02);
    const unsigned int mono[] = {'0', '1', '2', '3'};
    assert_near(cp_canvas_text_width(cv, "0123", CP_FONT_MONO, 10.0),
                ft_width("DejaVuSansMono.ttf", mono, 4, 10.0), 4 * 0.01);
    assert_near(cp_canvas_text_width(cv, "", CP_FONT_REGULAR, 10.0), 0.0, 0.0);

    /* DejaVu Sans hhea: ascender 1901, descender -483 units of 2048 per em. */
    double asc, desc;
    cp_canvas_font_extents(cv, CP_FONT_REGULAR, 10.0, &asc, &desc);
    assert_near(asc, 10.0 * 1901 / 2048, 0.01);
    assert_near(desc, 10.0 * 483 / 2048, 0.01);

    cp_canvas_set_color(cv, (cp_color){0, 0, 0, 1});
    cp_canvas_text(cv, 20, 40, "Δv₁ = 0.75 m/s, ζ², 5 µs · x", CP_FONT_REGULAR, 12, 0);
    cp_canvas_text(cv, 20, 70, "Bold heading", CP_FONT_BOLD, 12, 0);
    cp_canvas_text(cv, 20, 100, "Oblique note", CP_FONT_ITALIC, 12, 0);
    cp_canvas_text(cv, 20, 130, "mono 0123", CP_FONT_MONO, 12, 0);
    cp_canvas_text(cv, 280, 190, "upwards", CP_FONT_REGULAR, 12, 1.5707963267948966);
    cp_hpdf_bookmark(d, -1, "Scenario Δt", 10);
    cp_hpdf_info info = {"Canvas test Δv", "An Analyst", "subject", "crashpulse test", NULL,
                         (time_t)1700000000};
    cp_hpdf_set_info(d, &info);

    char pdf[512], cmd[1200];
    snprintf(pdf, sizeof pdf, "%s/text.pdf", tmpdir);
    write_pdf(d, pdf);
    cp_hpdf_free(d);

    snprintf(cmd, sizeof cmd, "qpdf --check '%s'", pdf);
    char *out = cp_test_tool(cmd);
    assert_non_null(strstr(out, "No syntax or stream encoding errors"));
    free(out);

    /* the four faces, each embedded */
    assert_int_equal(cp_test_pdf_fonts(pdf, NULL, NULL), 4);

    snprintf(cmd, sizeof cmd, "pdftotext -layout '%s' -", pdf);
    out = cp_test_tool(cmd);
    assert_non_null(strstr(out, "Δv₁ = 0.75 m/s, ζ², 5 µs · x"));
    assert_non_null(strstr(out, "Bold heading"));
    assert_non_null(strstr(out, "mono 0123"));
    free(out);

    snprintf(cmd, sizeof cmd, "pdfinfo '%s'", pdf);
    out = cp_test_tool(cmd);
    assert_non_null(strstr(out, "Canvas test Δv"));
    assert_non_null(strstr(out, "An Analyst"));
    assert_non_null(strstr(out, "crashpulse test"));
    /* 1700000000 s after 1970 UTC is 2023-11-14 22:13:20 UTC */
    assert_non_null(strstr(out, "Nov 14 22:13:20 2023"));
    free(out);
}

/* UTF-8 of code point c (below U+10000) appended at p; returns the end. */
static char *put_utf8(char *p, unsigned c)
{
    if (c < 0x80) {
        *p++ = (char)c;
    } else if (c < 0x800) {
        *p++ = (char)(0xC0 | (c >> 6));
        *p++ = (char)(0x80 | (c & 0x3F));
    } else {
        *p++ = (char)(0xE0 | (c >> 12));
        *p++ = (char)(0x80 | ((c >> 6) & 0x3F));
        *p++ = (char)(0x80 | (c & 0x3F));
    }
    *p = '\0';
    return p;
}

/* Every character shown comes back from pdftotext, with no warning from
 * the readers, and the ToUnicode maps are bfchar/bfrange maps (libharu's
 * own was a cidrange copy of the encoding). The text has a run crossing a
 * high-byte boundary (U+00FD..U+0102, two bfranges), more than 100 lone
 * codes (every other letter of Latin Extended-A and Cyrillic: more than one
 * bfchar block) and the report's symbols. */
static void to_unicode_maps(void **state)
{
    (void)state;
    cp_hpdf *d;
    cp_error err;
    assert_int_equal(cp_hpdf_new(&d, &err), CP_OK);
    assert_int_equal(cp_hpdf_add_page(d, CP_HPDF_A4_WIDTH, CP_HPDF_A4_HEIGHT), CP_OK);
    cp_canvas *cv = cp_hpdf_canvas(d);
    char lines[4][512]; /* up to 64 letters of three bytes */
    char *p = lines[0];
    for (unsigned c = 0xFD; c <= 0x102; c++)
        p = put_utf8(p, c);
    p = lines[1];
    for (unsigned c = 0x104; c < 0x180; c += 2)
        p = put_utf8(p, c);
    p = lines[2];
    for (unsigned c = 0x400; c < 0x460; c += 2)
        p = put_utf8(p, c);
    snprintf(lines[3], sizeof lines[3], "Δv₁ = 0.75 m/s · 96 kN·s/m² − δ′");
    int n_lone = (0x180 - 0x104) / 2 + (0x460 - 0x400) / 2;
    assert_true(n_lone > 100);
    for (int i = 0; i < 4; i++)
        cp_canvas_text(cv, 40, 80 + 30 * i, lines[i], i == 3 ? CP_FONT_BOLD : CP_FONT_REGULAR, 9,
                       0);
    char pdf[512], qdf[512], cmd[1200];
    snprintf(pdf, sizeof pdf, "%s/tounicode.pdf", tmpdir);
    snprintf(qdf, sizeof qdf, "%s/tounicode-qdf.pdf", tmpdir);
    write_pdf(d, pdf);
    cp_hpdf_free(d);

    snprintf(cmd, sizeof cmd, "pdftotext '%s' -", pdf);
    char *out = cp_test_tool(cmd);
    for (int i = 0; i < 4; i++)
        if (!strstr(out, lines[i]))
            fail_msg("pdftotext lost line %d \"%s\"", i, lines[i]);
    free(out);
    snprintf(cmd, sizeof cmd, "pdffonts '%s'", pdf);
    free(cp_test_tool(cmd));
    snprintf(cmd, sizeof cmd, "pdfinfo '%s'", pdf);
    free(cp_test_tool(cmd));

    /* the uncompressed file (qpdf keeps the objects the pages use): only
     * ToUnicode syntax, one map for each of the two faces drawn */
    snprintf(cmd, sizeof cmd, "qpdf --qdf --object-streams=disable '%s' '%s'", pdf, qdf);
    free(cp_test_tool(cmd));
    size_t len;
    char *q = (char *)cp_test_slurp(qdf, &len);
    assert_non_null(q);
    q = realloc(q, len + 1);
    assert_non_null(q);
    q[len] = '\0';
    int maps = 0;
    for (const char *m = q; (m = strstr(m, "/CMapName /Adobe-Identity-UCS")) != NULL; m++)
        maps++;
    assert_int_equal(maps, 2);
    assert_null(strstr(q, "begincidrange"));
    assert_null(strstr(q, "/CMapName /UTF-8"));
    assert_non_null(strstr(q, "<00FD> <00FF> <00FD>"));
    assert_non_null(strstr(q, "<0100> <0102> <0100>"));
    assert_non_null(strstr(q, "100 beginbfchar"));
    free(q);
}

/* The same drawing twice gives the same bytes. */
static void deterministic(void **state)
{
    (void)state;
    unsigned char *buf[2];
    size_t len[2];
    for (int k = 0; k < 2; k++) {
        cp_hpdf *d;
        cp_error err;
        assert_int_equal(cp_hpdf_new(&d, &err), CP_OK);
        assert_int_equal(cp_hpdf_add_page(d, CP_HPDF_A4_WIDTH, CP_HPDF_A4_HEIGHT), CP_OK);
        cp_canvas *cv = cp_hpdf_canvas(d);
        cp_canvas_text(cv, 72, 72, "Same bytes Δt", CP_FONT_REGULAR, 10, 0);
        cp_canvas_set_color(cv, (cp_color){0.2, 0.4, 0.6, 0.5});
        cp_canvas_rectangle(cv, 72, 100, 100, 50);
        cp_canvas_fill(cv);
        cp_hpdf_bookmark(d, -1, "Only", 72);
        cp_hpdf_info info = {"t", "a", "s", "c", NULL, (time_t)86400};
        cp_hpdf_set_info(d, &info);
        if (k == 1)
        {
            struct timespec ts = {1, 100000000}; /* a clock-derived value would now differ */
            nanosleep(&ts, NULL);
        }
        assert_int_equal(cp_hpdf_finish(d, &buf[k], &len[k], &err), CP_OK);
        cp_hpdf_free(d);
    }
    assert_int_equal(len[0], len[1]);
    assert_memory_equal(buf[0], buf[1], len[0]);
    free(buf[0]);
    free(buf[1]);
}

static void errors_are_values(void **state)
{
    (void)state;
    cp_hpdf *d;
    cp_error err;
    assert_int_equal(cp_hpdf_new(&d, &err), CP_OK);
    unsigned char *buf;
    size_t len;
    /* no page yet: drawing is ignored, finishing says why */
    cp_canvas_text(cp_hpdf_canvas(d), 1, 1, "x", CP_FONT_REGULAR, 10, 0);
    assert_int_equal(cp_hpdf_finish(d, &buf, &len, &err), CP_ERR_INTERNAL);
    assert_non_null(strstr(err.msg, "no pages"));
    assert_null(buf);
    cp_hpdf_free(d);

    assert_int_equal(cp_hpdf_new(&d, &err), CP_OK);
    assert_int_equal(cp_hpdf_add_page(d, 100, 100), CP_OK);
    cp_hpdf_select_page(d, 3);
    assert_int_equal(cp_hpdf_status(d, &err), CP_ERR_INTERNAL);
    assert_int_equal(cp_hpdf_finish(d, &buf, &len, &err), CP_ERR_INTERNAL);
    assert_non_null(strstr(err.msg, "page index"));
    cp_hpdf_free(d);

    /* unbalanced clip */
    assert_int_equal(cp_hpdf_new(&d, &err), CP_OK);
    assert_int_equal(cp_hpdf_add_page(d, 100, 100), CP_OK);
    cp_canvas_clip_push(cp_hpdf_canvas(d), 0, 0, 10, 10);
    assert_int_equal(cp_hpdf_finish(d, &buf, &len, &err), CP_ERR_INTERNAL);
    assert_non_null(strstr(err.msg, "clip"));
    cp_hpdf_free(d);

    /* a page too small to be a page */
    assert_int_equal(cp_hpdf_new(&d, &err), CP_OK);
    assert_int_equal(cp_hpdf_add_page(d, 1, 1), CP_ERR_INTERNAL);
    cp_hpdf_free(d);

    /* an error raised inside libharu (font size above its limit of 600)
     * reaches the handler, is recorded with the library's code, and later
     * calls do nothing */
    assert_int_equal(cp_hpdf_new(&d, &err), CP_OK);
    assert_int_equal(cp_hpdf_add_page(d, 100, 100), CP_OK);
    cp_canvas_text(cp_hpdf_canvas(d), 1, 50, "huge", CP_FONT_REGULAR, 5000, 0);
    cp_canvas_rectangle(cp_hpdf_canvas(d), 0, 0, 10, 10);
    cp_canvas_fill(cp_hpdf_canvas(d));
    assert_int_equal(cp_hpdf_finish(d, &buf, &len, &err), CP_ERR_INTERNAL);
    assert_non_null(strstr(err.msg, "libharu"));
    assert_non_null(strstr(err.msg, "drawing text"));
    assert_null(buf);
    cp_hpdf_free(d);

    /* fonts missing */
    assert_int_equal(cp_set_data_dir("/nonexistent-crashpulse-data", &err), CP_OK);
    cp_status st = cp_hpdf_new(&d, &err);
    assert_int_equal(cp_set_data_dir(NULL, &err), CP_OK);
    assert_int_equal(st, CP_ERR_IO);
    assert_null(d);
    assert_non_null(strstr(err.msg, "DejaVuSans.ttf"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(geometry_and_clip),
        cmocka_unit_test(text_metrics),
        cmocka_unit_test(to_unicode_maps),
        cmocka_unit_test(deterministic),
        cmocka_unit_test(errors_are_values),
    };
    return cmocka_run_group_tests_name("report_hpdf_canvas", tests, setup, teardown);
}
