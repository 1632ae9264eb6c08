/* test_plot_golden.c — the Cairo backend (cairo_out.h) and the renderer:
 * golden images, PNG against PDF rasterised by poppler, identical bytes on
 * every run, PDF checked with qpdf/pdffonts/pdftotext, atomic output.
 *
 * The figures are synthetic (closed-form pulses), so the baselines do not
 * move when the engine changes. Golden images are compared block by block
 * (tests/support/imagecmp.h: every 16 x 16 px block within RMS 4 of the
 * baseline, the whole image within RMS 1, 0-255 scale); on failure a diff
 * image is written under tests/out/ and its path printed. A missing
 * baseline fails and names the candidate, to be looked at before it
 * becomes the baseline (CP_UPDATE_BASELINES=1, `make update-baselines`).
 * The PDF against the PNG uses block averages instead (below). */
#include "support/testutil.h"
#include "support/imagecmp.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cairo.h>

#include "crashpulse/cairo_out.h"
#include "crashpulse/plot.h"

#define PI 3.14159265358979323846
#define W_PT (6.4 * 72.0)
#define H_PT (4.8 * 72.0)

static char out_dir[1024];

static const char *out_path(const char *name)
{
    static char buf[2048]; /* tests run one at a time */
    snprintf(buf, sizeof buf, "%s/%s", out_dir, name);
    return buf;
}

static int setup_dir(void **state)
{
    (void)state;
    const char *b = getenv("CP_BUILD");
    snprintf(out_dir, sizeof out_dir, "%s/test-out", b ? b : "build");
    mkdir(b ? b : "build", 0777);
    mkdir(out_dir, 0777);
    return 0;
}

/* A force-like figure: half-sine pulses of known shape, two event lines, a
 * peak marker, second scale, caption with the symbols labels need. */
static cp_figure *pulse_variant(int moved)
{
    cp_figure *fig;
    cp_panel *p;
    cp_error err;
    assert_int_equal(cp_figure_new(&fig, &err), CP_OK);
    assert_int_equal(cp_figure_add_panel(fig, &p, &err), CP_OK);
    enum { N = 401 };
    static double t[N], f1[N], f2[N];
    for (int i = 0; i < N; i++) {
        t[i] = 0.3 * i / (N - 1);
        double s = t[i] / 0.185;
        f1[i] = s < 1.0 ? 8.0 * sin(PI * s) * (1.0 - 0.4 * s) : 0.0;
        f2[i] = s < 1.0 ? 6.0 * sin(PI * s) : 0.0;
    }
    assert_int_equal(cp_panel_set_labels(p, "Time t (s)", "Contact force F (kN)"), CP_OK);
    assert_int_equal(cp_panel_set_y2(p, 1000.0 / 4.4482216152605, "F (lbf)", &err), CP_OK);
    assert_int_equal(cp_panel_set_xlim(p, 0.0, 0.3, &err), CP_OK);
    assert_int_equal(cp_panel_add_series(p, t, f1, N, "nonlinear Δv₁", NULL, &err), CP_OK);
    cp_series_style st = cp_series_style_default(1);
    st.line = CP_LINE_DASHED;
    assert_int_equal(cp_panel_add_series(p, t, f2, N, "linear A (ζ = 0.43)", &st, &err), CP_OK);
    assert_int_equal(cp_panel_add_vline(p, moved ? 0.15 : 0.185, "Δt = 0.185 s", &err), CP_OK);
    assert_int_equal(cp_panel_add_vline(p, 0.09, "tₚ", &err), CP_OK);
    assert_int_equal(cp_panel_add_point(p, 0.0771, 5.55, cp_plot_color(0), "5.55 kN", &err),
                     CP_OK);
    assert_int_equal(cp_figure_set_title(fig, "Synthetic pulse", &err), CP_OK);
    assert_int_equal(cp_figure_set_caption(fig, "Δt = 0.185 s, e = 0.219, f₁ = 0.35, "
                                                "c′d = 96 kN·s/m², µ = 0.7",
                                           &err),
                     CP_OK);
    return fig;
}

static cp_figure *pulse_figure(void) { return pulse_variant(0); }

/* Two stacked panels sharing x: negative data, a tiny magnitude with its
 * scale factor, dotted and dash-dot lines with markers. */
static cp_figure *stacked_figure(void)
{
    cp_figure *fig;
    cp_panel *p1, *p2;
    cp_error err;
    assert_int_equal(cp_figure_new(&fig, &err), CP_OK);
    assert_int_equal(cp_figure_add_panel(fig, &p1, &err), CP_OK);
    assert_int_equal(cp_figure_add_panel(fig, &p2, &err), CP_OK);
    cp_figure_share_x(fig, 1);
    enum { N = 60 };
    double x[N], y1[N], y2[N];
    for (int i = 0; i < N; i++) {
        x[i] = 4.6 * i / (N - 1);
        y1[i] = -0.6 * exp(-x[i]) * cos(2.0 * x[i]);
        y2[i] = 3e-9 * (1.0 + sin(x[i]));
    }
    cp_series_style a = cp_series_style_default(2), b = cp_series_style_default(3);
    a.line = CP_LINE_DOTTED;
    b.line = CP_LINE_DASHDOT;
    b.marker = CP_MARKER_SQUARE;
    b.marker_every = 6;
    assert_int_equal(cp_panel_set_labels(p1, NULL, "Acceleration (g)"), CP_OK);
    assert_int_equal(cp_panel_add_series(p1, x, y1, N, "struck", &a, &err), CP_OK);
    cp_panel_set_minor_ticks(p1, 1);
    assert_int_equal(cp_panel_set_labels(p2, "Closing speed (m/s)", "Tiny (m)"), CP_OK);
    assert_int_equal(cp_panel_add_series(p2, x, y2, N, "tiny", &b, &err), CP_OK);
    return fig;
}

typedef cp_image image; /* tests/support/imagecmp.h */

static int load_png(const char *path, image *im) { return cp_image_load_png(path, im); }

/* RMS difference of two images (inf when the sizes differ); writes a diff
 * image (differences x 10) to diff_path when it is not NULL. */
static double rms(const image *a, const image *b, const char *diff_path)
{
    if (a->w != b->w || a->h != b->h)
        return HUGE_VAL;
    double sum = 0.0;
    size_t n = (size_t)a->w * (size_t)a->h * 3;
    cairo_surface_t *d =
        diff_path ? cairo_image_surface_create(CAIRO_FORMAT_RGB24, a->w, a->h) : NULL;
    unsigned char *dd = d ? cairo_image_surface_get_data(d) : NULL;
    int stride = d ? cairo_image_surface_get_stride(d) : 0;
    for (size_t i = 0; i < n; i++) {
        double e = (double)a->rgb[i] - (double)b->rgb[i];
        sum += e * e;
    }
    if (d) {
        for (int y = 0; y < a->h; y++)
            for (int x = 0; x < a->w; x++) {
                size_t k = 3 * ((size_t)y * (size_t)a->w + (size_t)x);
                unsigned px = 0;
                for (int c = 0; c < 3; c++) {
                    int v = abs((int)a->rgb[k + c] - (int)b->rgb[k + c]) * 10;
                    px = (px << 8) | (unsigned)(v > 255 ? 255 : v);
                }
                memcpy(dd + (size_t)y * (size_t)stride + 4 * (size_t)x, &px, 4);
            }
        cairo_surface_mark_dirty(d);
        cairo_surface_write_to_png(d, diff_path);
        cairo_surface_destroy(d);
    }
    return sqrt(sum / (double)n);
}

/* RMS after averaging bs x bs pixel blocks: blind to anti-aliasing, which
 * poppler and cairo do differently, not to anything that moved. */
static double rms_blocks(const image *a, const image *b, int bs)
{
    if (a->w != b->w || a->h != b->h)
        return HUGE_VAL;
    double sum = 0.0;
    size_t n = 0;
    for (int by = 0; by + bs <= a->h; by += bs)
        for (int bx = 0; bx + bs <= a->w; bx += bs)
            for (int c = 0; c < 3; c++) {
                double d = 0.0;
                for (int y = by; y < by + bs; y++)
                    for (int x = bx; x < bx + bs; x++) {
                        size_t k = 3 * ((size_t)y * (size_t)a->w + (size_t)x) + (size_t)c;
                        d += (double)a->rgb[k] - (double)b->rgb[k];
                    }
                d /= (double)(bs * bs);
                sum += d * d;
                n++;
            }
    return sqrt(sum / (double)n);
}

/* Whole-image RMS within 1, as this comparison always asked, and now each
 * 16 x 16 px block within 4 too. */
#define GOLDEN_TOL ((cp_image_tol){16, 4.0, 1.0})

static void compare_to_baseline(const char *name, const cp_figure *fig, double dpi)
{
    char png[2048], base[2048];
    cp_error err;
    snprintf(png, sizeof png, "%s/%s.png", out_dir, name);
    snprintf(base, sizeof base, "%s/baselines/%s.png", cp_test_dir(), name);
    assert_int_equal(cp_cairo_write(fig, png, W_PT, H_PT, dpi, &err), CP_OK);
    cp_test_assert_image_matches(png, base, name, GOLDEN_TOL);
}

static void golden_pulse(void **state)
{
    (void)state;
    cp_figure *fig = pulse_figure();
    compare_to_baseline("pulse", fig, 100.0);
    cp_figure_free(fig);
}

static void golden_stacked(void **state)
{
    (void)state;
    cp_figure *fig = stacked_figure();
    compare_to_baseline("stacked", fig, 100.0);
    cp_figure_free(fig);
}

/* The PDF, rasterised by poppler at the PNG's resolution, shows the picture
 * the PNG backend drew. Poppler anti-aliases text and lines differently
 * from cairo, so images are compared by averages over 8 x 8 pixel blocks (4 pt); an event line
 * moved by 8 pt already exceeds the tolerance (pdf_vs_png_detects_moves). */
#define PDF_PNG_TOL 5.0
#define PDF_DPI 144.0
#define BLOCK 8

static void render_pair(const cp_figure *fig, const char *name, image *png_im, image *pdf_im)
{
    char pdf[2048], png[2048], ras[2048], cmd[8192];
    cp_error err;
    snprintf(pdf, sizeof pdf, "%s/%s.pdf", out_dir, name);
    snprintf(png, sizeof png, "%s/%s-r.png", out_dir, name);
    snprintf(ras, sizeof ras, "%s/%s-pdf", out_dir, name);
    assert_int_equal(cp_cairo_write(fig, pdf, W_PT, H_PT, PDF_DPI, &err), CP_OK);
    assert_int_equal(cp_cairo_write(fig, png, W_PT, H_PT, PDF_DPI, &err), CP_OK);
    snprintf(cmd, sizeof cmd, "pdftoppm -r %g -png -singlefile '%s' '%s'", PDF_DPI, pdf, ras);
    free(cp_test_tool(cmd));
    strcat(ras, ".png");
    assert_int_equal(load_png(png, png_im), 0);
    assert_int_equal(load_png(ras, pdf_im), 0);
}

static void pdf_draws_what_png_draws(void **state)
{
    (void)state;
    cp_figure *figs[2] = {pulse_figure(), stacked_figure()};
    const char *names[2] = {"pulse", "stacked"};
    for (int k = 0; k < 2; k++) {
        image a, b;
        render_pair(figs[k], names[k], &a, &b);
        char diff[2048];
        snprintf(diff, sizeof diff, "%s/%s-pdf-diff.png", out_dir, names[k]);
        double raw = rms(&a, &b, diff), blk = rms_blocks(&a, &b, BLOCK);
        print_message("%s: PDF rasterised vs PNG at %g dpi: RMS %.3f, block RMS %.3f\n",
                      names[k], PDF_DPI, raw, blk);
        assert_true(blk <= PDF_PNG_TOL);
        free(a.rgb);
        free(b.rgb);
        cp_figure_free(figs[k]);
    }
}

/* The comparison sees a single event line moved from 0.185 s to 0.15 s. */
static void pdf_vs_png_detects_moves(void **state)
{
    (void)state;
    cp_figure *a = pulse_variant(0), *b = pulse_variant(1);
    image pa, ra, pb, rb;
    render_pair(a, "move-a", &pa, &ra);
    render_pair(b, "move-b", &pb, &rb);
    double r = rms_blocks(&pa, &rb, BLOCK);
    print_message("moved line, PNG vs other PDF: block RMS %.3f\n", r);
    assert_true(r > PDF_PNG_TOL);
    free(pa.rgb);
    free(ra.rgb);
    free(pb.rgb);
    free(rb.rgb);
    cp_figure_free(a);
    cp_figure_free(b);
}


static void same_bytes_every_time(void **state)
{
    (void)state;
    static const char *const ext[3] = {"png", "pdf", "svg"};
    cp_error err;
    for (int k = 0; k < 3; k++) {
        char p1[2048], p2[2048];
        snprintf(p1, sizeof p1, "%s/det1.%s", out_dir, ext[k]);
        snprintf(p2, sizeof p2, "%s/det2.%s", out_dir, ext[k]);
        cp_figure *fig = pulse_figure();
        assert_int_equal(cp_cairo_write(fig, p1, W_PT, H_PT, 150.0, &err), CP_OK);
        cp_figure_free(fig);
        fig = stacked_figure(); /* something else in between */
        assert_int_equal(cp_cairo_write(fig, p2, W_PT, H_PT, 150.0, &err), CP_OK);
        cp_figure_free(fig);
        fig = pulse_figure();
        assert_int_equal(cp_cairo_write(fig, p2, W_PT, H_PT, 150.0, &err), CP_OK);
        cp_figure_free(fig);
        cp_test_assert_same_bytes(p1, p2);
    }
}


/* Run cmd, which must succeed; return its output (caller frees). */
static char *run_ok(const char *cmd)
{
    int st;
    char *out = cp_test_run(cmd, &st);
    assert_int_equal(st, 0);
    return out;
}

static void pdf_passes_real_tools(void **state)
{
    (void)state;
    char pdf[2048], cmd[4096];
    cp_error err;
    snprintf(pdf, sizeof pdf, "%s/tools.pdf", out_dir);
    cp_figure *fig = pulse_figure();
    assert_int_equal(cp_cairo_write(fig, pdf, W_PT, H_PT, 72.0, &err), CP_OK);
    cp_figure_free(fig);
    snprintf(cmd, sizeof cmd, "qpdf --check '%s'", pdf);
    free(cp_test_tool(cmd));

    /* every font is a DejaVu face, embedded */
    assert_true(cp_test_pdf_fonts(pdf, "DejaVuSans", NULL) >= 1);

    snprintf(cmd, sizeof cmd, "pdftotext -enc UTF-8 '%s' -", pdf);
    char *text = cp_test_tool(cmd);
    assert_non_null(strstr(text, "Contact force F (kN)"));
    assert_non_null(strstr(text, "Time t (s)"));
    assert_non_null(strstr(text, "F (lbf)"));
    assert_non_null(strstr(text, "Δt = 0.185 s"));
    assert_non_null(strstr(text, "nonlinear Δv₁"));
    free(text);
}

static int exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

/* Count entries of out_dir whose name starts with a dot and prefix (the
 * temporary files of cp_atomic). */
static int temp_files(const char *stem)
{
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "ls -a '%s' | grep -c '^\\.%s' || true", out_dir, stem);
    char *o = run_ok(cmd);
    int n = atoi(o);
    free(o);
    return n;
}

static void bad_output_leaves_no_file(void **state)
{
    (void)state;
    cp_error err;
    cp_figure *fig = pulse_figure();
    assert_int_equal(cp_cairo_write(fig, out_path("x.gif"), W_PT, H_PT, 72, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, ".gif"));
    assert_false(exists(out_path("x.gif")));
    assert_int_equal(cp_cairo_write(fig, out_path("noext"), W_PT, H_PT, 72, &err), CP_ERR_INPUT);
    assert_int_equal(cp_cairo_write(fig, out_path("X.PNG"), W_PT, H_PT, 72, &err), CP_OK);
    assert_int_equal(cp_cairo_write(fig, out_path("missing-dir/x.png"), W_PT, H_PT, 72, &err),
                     CP_ERR_IO);
    /* 200 x 200 in at 1200 dpi would be 57.6 Gpx: refused before any allocation. */
    assert_int_equal(cp_cairo_write(fig, out_path("huge.png"), 14400, 14400, 1200, &err),
                     CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "pixels"));
    assert_false(exists(out_path("huge.png")));
    assert_int_equal(cp_cairo_write(fig, out_path("d.png"), W_PT, H_PT, 5, &err), CP_ERR_INPUT);
    assert_int_equal(cp_cairo_write(fig, out_path("z.pdf"), 0, H_PT, 72, &err), CP_ERR_INPUT);
    assert_int_equal(cp_cairo_write(fig, out_path("tiny.png"), 40, 40, 72, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "too small"));
    assert_false(exists(out_path("tiny.png")));
    cp_figure_free(fig);
}

/* A failure while drawing keeps the earlier file intact and leaves no temp. */
static void failure_keeps_earlier_file(void **state)
{
    (void)state;
    cp_error err;
    char path[2048];
    snprintf(path, sizeof path, "%s", out_path("keep.svg"));
    cp_figure *good = pulse_figure();
    assert_int_equal(cp_cairo_write(good, path, W_PT, H_PT, 72, &err), CP_OK);
    size_t n0, n1;
    unsigned char *before = cp_test_slurp(path, &n0);
    cp_figure *bad = pulse_figure();
    cp_panel *p;
    assert_int_equal(cp_figure_add_panel(bad, &p, &err), CP_OK);
    assert_int_equal(cp_panel_set_labels(p, "ok", "bad \xff\xfe text"), CP_OK);
    static const char *const ext[3] = {"keep.svg", "keep.pdf", "keep.png"};
    for (int k = 0; k < 3; k++) {
        const char *pk = out_path(ext[k]);
        char copy[2048];
        snprintf(copy, sizeof copy, "%s", pk);
        assert_int_equal(cp_cairo_write(bad, copy, W_PT, H_PT, 72, &err), CP_ERR_INPUT);
        assert_non_null(strstr(err.msg, "UTF-8"));
    }
    unsigned char *after = cp_test_slurp(path, &n1);
    assert_int_equal(n0, n1);
    assert_memory_equal(before, after, n0);
    assert_int_equal(temp_files("keep"), 0);
    free(before);
    free(after);
    cp_figure_free(good);
    cp_figure_free(bad);
}

static void builder_rejects_bad_values(void **state)
{
    (void)state;
    cp_error err;
    cp_figure *fig;
    cp_panel *p;
    assert_int_equal(cp_figure_new(&fig, &err), CP_OK);
    cp_canvas none = {0};
    assert_int_equal(cp_figure_render(fig, &none, 0, 0, 100, 100, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "no panels"));
    assert_int_equal(cp_figure_add_panel(fig, &p, &err), CP_OK);
    assert_int_equal(cp_panel_set_xlim(p, 1.0, 1.0, &err), CP_ERR_INPUT);
    assert_int_equal(cp_panel_set_ylim(p, (double)NAN, 1.0, &err), CP_ERR_INPUT);
    assert_int_equal(cp_panel_set_xstep(p, -1.0, &err), CP_ERR_INPUT);
    assert_int_equal(cp_panel_set_y2(p, HUGE_VAL, "x", &err), CP_ERR_INPUT);
    assert_int_equal(cp_panel_add_series(p, NULL, NULL, 3, "x", NULL, &err), CP_ERR_INPUT);
    cp_series_style st = cp_series_style_default(0);
    st.width = 0.0;
    double v[2] = {0, 1};
    assert_int_equal(cp_panel_add_series(p, v, v, 2, "x", &st, &err), CP_ERR_INPUT);
    assert_int_equal(cp_panel_add_vline(p, (double)NAN, "x", &err), CP_ERR_INPUT);
    assert_int_equal(cp_figure_set_grid(fig, 0, 1, &err), CP_ERR_INPUT);
    assert_int_equal(cp_figure_set_font_scale(fig, 10.0, &err), CP_ERR_INPUT);
    /* Data with gaps, all-NaN and empty series still render. */
    double x[4] = {0, 1, (double)NAN, 3}, y[4] = {1, (double)NAN, 2, 3}, nan2[2] = {(double)NAN, (double)NAN};
    assert_int_equal(cp_panel_add_series(p, x, y, 4, "gaps", NULL, &err), CP_OK);
    assert_int_equal(cp_panel_add_series(p, nan2, nan2, 2, "nan", NULL, &err), CP_OK);
    assert_int_equal(cp_panel_add_series(p, NULL, NULL, 0, "empty", NULL, &err), CP_OK);
    assert_int_equal(cp_cairo_write(fig, out_path("gaps.png"), W_PT, H_PT, 72, &err), CP_OK);
    /* The figure copied the data: changing it afterwards changes nothing. */
    x[0] = 1e300;
    assert_int_equal(cp_cairo_write(fig, out_path("gaps2.png"), W_PT, H_PT, 72, &err), CP_OK);
    char gaps[4096];
    snprintf(gaps, sizeof gaps, "%s", out_path("gaps.png"));
    cp_test_assert_same_bytes(gaps, out_path("gaps2.png"));
    cp_figure_free(fig);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(golden_pulse),
        cmocka_unit_test(golden_stacked),
        cmocka_unit_test(pdf_draws_what_png_draws),
        cmocka_unit_test(pdf_vs_png_detects_moves),
        cmocka_unit_test(same_bytes_every_time),
        cmocka_unit_test(pdf_passes_real_tools),
        cmocka_unit_test(bad_output_leaves_no_file),
        cmocka_unit_test(failure_keeps_earlier_file),
        cmocka_unit_test(builder_rejects_bad_values),
    };
    return cmocka_run_group_tests(tests, setup_dir, NULL);
}
