/* test_cli_figures.c — figures for papers as a researcher makes them with
 * `plot` and `figures`: journal sizes in in and mm (pixel counts, the PNG's
 * pHYs, the EPS bounding box and the PDF page computed here from the
 * definitions 1 in = 72 pt = 25.4 mm), nothing clipped (a page whose
 * outermost pixels are all background has no text or line cut at its
 * edge), the print style in gray, runs chosen and overlaid, a user's CSV
 * data, a page too small refused with no file, the same bytes on every run
 * for every format, and `figures` over case files and directories. */
#include "support/testutil.h"
#include "support/imagecmp.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static char out[1024];

static int setup(void **state)
{
    (void)state;
    const char *b = getenv("CP_BUILD");
    snprintf(out, sizeof out, "%s/test-out/cli-figures", b ? b : "build");
    char cmd[1200];
    snprintf(cmd, sizeof cmd, "rm -rf '%s' && mkdir -p '%s'", out, out);
    int st;
    free(cp_test_run(cmd, &st));
    return st;
}

/* Run crashpulse with args (fixed text of this file and paths under out);
 * returns stdout+stderr and the exit status. */
static char *cp(const char *args, int *status)
{
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "cd '%s' && CRASHPULSE_DATA_DIR='%s/..' '%s' %s 2>&1", out,
             cp_test_dir(), cp_test_bin(), args);
    return cp_test_run(cmd, status);
}

static void cp_ok(const char *args)
{
    int st;
    char *o = cp(args, &st);
    if (st != 0)
        print_error("crashpulse %s\n  exit %d\n  %s\n", args, st, o);
    assert_int_equal(st, 0);
    free(o);
}

static const char *at(const char *name)
{
    static char buf[2][2048];
    static int k;
    k ^= 1;
    snprintf(buf[k], sizeof buf[k], "%s/%s", out, name);
    return buf[k];
}

static int exists(const char *name)
{
    struct stat sb;
    return stat(at(name), &sb) == 0;
}

/* PNG header facts: size, colour type, and the pHYs pixels per metre (0 if
 * none), read from the chunks. */
static void png_facts(const char *name, uint32_t *w, uint32_t *h, int *ctype, uint32_t *ppm)
{
    size_t len;
    unsigned char *d = cp_test_slurp(at(name), &len);
    assert_non_null(d);
    assert_true(len > 33 && memcmp(d + 12, "IHDR", 4) == 0);
    *w = (uint32_t)d[16] << 24 | (uint32_t)d[17] << 16 | (uint32_t)d[18] << 8 | d[19];
    *h = (uint32_t)d[20] << 24 | (uint32_t)d[21] << 16 | (uint32_t)d[22] << 8 | d[23];
    *ctype = d[25];
    *ppm = 0;
    for (size_t i = 8; i + 12 <= len;) {
        uint32_t n = (uint32_t)d[i] << 24 | (uint32_t)d[i + 1] << 16 | (uint32_t)d[i + 2] << 8 |
                     d[i + 3];
        if (memcmp(d + i + 4, "pHYs", 4) == 0) {
            const unsigned char *p = d + i + 8;
            *ppm = (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
            assert_int_equal(p[8], 1); /* unit: metre */
        }
        i += 12 + n;
    }
    free(d);
}

/* Every pixel of the outermost two rows and columns is white: nothing
 * drawn reaches the edge of the page, so nothing was cut there. */
static void assert_margins_clear(const char *name)
{
    cp_image im;
    assert_int_equal(cp_image_load_png(at(name), &im), 0);
    for (int y = 0; y < im.h; y++)
        for (int x = 0; x < im.w; x++) {
            if (x >= 2 && x < im.w - 2 && y >= 2 && y < im.h - 2)
                continue;
            const unsigned char *p = im.rgb + 3 * ((size_t)y * (size_t)im.w + (size_t)x);
            if (p[0] != 255 || p[1] != 255 || p[2] != 255)
                print_error("%s: pixel (%d, %d) at the edge is %d,%d,%d\n", name, x, y, p[0],
                            p[1], p[2]);
            assert_true(p[0] == 255 && p[1] == 255 && p[2] == 255);
        }
    cp_image_free(&im);
}

static void assert_all_gray(const char *name)
{
    cp_image im;
    assert_int_equal(cp_image_load_png(at(name), &im), 0);
    for (size_t i = 0; i < (size_t)im.w * (size_t)im.h; i++) {
        const unsigned char *p = im.rgb + 3 * i;
        assert_true(p[0] == p[1] && p[1] == p[2]);
    }
    cp_image_free(&im);
}

#define CASE "../../../templates/brach2003.ini"

/* A 3.5-inch paper-style figure in every format, and the sizes each says. */
static void paper_figure_every_format(void **state)
{
    (void)state;
    const char *fmts[] = {"png", "pdf", "svg", "eps", "ps"};
    char args[512];
    for (int k = 0; k < 5; k++) {
        snprintf(args, sizeof args,
                 "plot " CASE " --figure accel --style paper --size 3.5x2.6 -o paper.%s",
                 fmts[k]);
        cp_ok(args);
        snprintf(args, sizeof args,
                 "plot " CASE " --figure accel --style paper --size 3.5x2.6 -o again.%s",
                 fmts[k]);
        cp_ok(args);
        char a[64], b[64];
        snprintf(a, sizeof a, "paper.%s", fmts[k]);
        snprintf(b, sizeof b, "again.%s", fmts[k]);
        cp_test_assert_same_bytes(at(a), at(b));
    }
    uint32_t w, h, ppm;
    int ct;
    png_facts("paper.png", &w, &h, &ct, &ppm);
    assert_int_equal(w, 700); /* 3.5 in at 200 dpi */
    assert_int_equal(h, 520);
    assert_int_equal(ct, 2);
    assert_int_equal(ppm, 7874); /* 200 / 0.0254, rounded */
    assert_margins_clear("paper.png");
    /* EPS: the page as bounding box, 252 x 187.2 pt rounded outwards */
    size_t len;
    char *eps = (char *)cp_test_slurp(at("paper.eps"), &len);
    assert_non_null(eps);
    assert_true(strncmp(eps, "%!PS-Adobe-3.0 EPSF-3.0", 23) == 0);
    assert_non_null(strstr(eps, "%%BoundingBox: 0 0 252 188\n"));
    assert_null(strstr(eps, "CreationDate: Mon")); /* no clock time */
    free(eps);
    char cmd[2300];
    snprintf(cmd, sizeof cmd, "pdfinfo '%s'", at("paper.pdf"));
    char *info = cp_test_tool(cmd);
    assert_non_null(strstr(info, "252 x 187.2 pts"));
    free(info);
    /* the EPS drawn by another reader (Ghostscript) has its margins clear too */
    snprintf(cmd, sizeof cmd,
             "gs -q -dSAFER -dBATCH -dNOPAUSE -dEPSCrop -sDEVICE=png16m -r100 "
             "-sOutputFile='%s' '%s'",
             at("paper-eps.png"), at("paper.eps"));
    free(cp_test_tool(cmd));
    png_facts("paper-eps.png", &w, &h, &ct, &ppm);
    assert_true(w >= 350 && w <= 351);
    assert_margins_clear("paper-eps.png");
    char *svg = (char *)cp_test_slurp(at("paper.svg"), &len);
    assert_non_null(strstr(svg, "width=\"252pt\""));
    free(svg);
}

/* Sizes in mm and cm, and the smallest and largest pages of the issue:
 * 3.0 x 2.2 in with 7 pt text and 7 x 5 in, every figure, nothing cut. */
static void sizes_fit(void **state)
{
    (void)state;
    uint32_t w, h, ppm;
    int ct;
    cp_ok("plot " CASE " --figure force --size 88x66mm --dpi 300 -o mm.png");
    png_facts("mm.png", &w, &h, &ct, &ppm);
    assert_int_equal(w, (uint32_t)ceil(88.0 / 25.4 * 300.0 - 1e-9)); /* 1040 */
    assert_int_equal(h, (uint32_t)ceil(66.0 / 25.4 * 300.0 - 1e-9)); /* 780 */
    assert_int_equal(ppm, 11811);
    cp_ok("plot " CASE " --figure force --size 9cmx6cm -o cm.png");
    png_facts("cm.png", &w, &h, &ct, &ppm);
    assert_int_equal(w, (uint32_t)ceil(9.0 / 2.54 * 200.0 - 1e-9));
    const char *kinds[] = {"force", "accel", "velocity", "crush", "hysteresis", "summary",
                           "overlay"};
    char args[512], name[64];
    for (int k = 0; k < 7; k++) {
        /* the summary stacks three panels: 3.0 in wide, 1.5 times as tall;
         * the overlay of the paper's Fig 13, four runs (eight need more
         * room: crowded_refused_names_size) */
        snprintf(name, sizeof name, "small-%s.png", kinds[k]);
        snprintf(args, sizeof args,
                 "plot " CASE " --scenario %s --figure %s --size %s --font-size 7 -o %s",
                 k == 6 ? "shape-A,shape-B,shape-C,shape-D" : "struck-braked", kinds[k],
                 k == 5 ? "3.0x3.3" : "3.0x2.2", name);
        cp_ok(args);
        assert_margins_clear(name);
        snprintf(name, sizeof name, "large-%s.png", kinds[k]);
        snprintf(args, sizeof args,
                 "plot " CASE " --scenario %s --figure %s --size 7x5 --dpi 100 -o %s",
                 k == 6 ? "all" : "struck-braked", kinds[k], name);
        cp_ok(args);
        assert_margins_clear(name);
    }
    /* summary at single-column width: its title wraps instead of being cut */
    cp_ok("plot --figure summary --size 3.5x5 -o sum35.png");
    assert_margins_clear("sum35.png");
    cp_ok("plot --figure summary --size 3.5x3.9 --style paper -o sum3539.png");
    assert_margins_clear("sum3539.png");
    /* three panels in 2.2 in leave no room for their data: refused, no file */
    int st;
    char *o = cp("plot --figure summary --size 3.0x2.2 --font-size 7 -o sum-flat.png", &st);
    assert_int_equal(st, 2);
    assert_non_null(strstr(o, "too small"));
    free(o);
    assert_false(exists("sum-flat.png"));
}

/* Eight runs at 3.0 x 2.2 in with 7 pt text would leave the data a sliver
 * under their legend and caption; the summary of eight runs does not fit
 * 3.0 x 3.3 in (README.md: that is the size of one run's). Each is refused
 * (exit 2, no file), naming a size; at that size it is written, nothing
 * cut. */
static void crowded_refused_names_size(void **state)
{
    (void)state;
    const char *what[][3] = {{"force", "3.0x2.2", "crowded-force"},
                             {"overlay", "3.0x2.2", "crowded-overlay"},
                             {"summary", "3.0x3.3", "crowded-summary"}};
    for (int k = 0; k < 3; k++) {
        char args[512], name[64];
        int st;
        snprintf(name, sizeof name, "%s.png", what[k][2]);
        snprintf(args, sizeof args,
                 "plot " CASE " --scenario all --figure %s --size %s --font-size 7 -o %s",
                 what[k][0], what[k][1], name);
        char *o = cp(args, &st);
        assert_int_equal(st, 2);
        assert_false(exists(name));
        const char *at_least = strstr(o, "needs at least ");
        double w = 0, h = 0;
        if (!at_least || sscanf(at_least, "needs at least %lf x %lf in", &w, &h) != 2)
            fail_msg("crashpulse %s: no size named: %s", args, o);
        free(o);
        assert_true(h > 2.2);
        snprintf(args, sizeof args,
                 "plot " CASE " --scenario all --figure %s --size %.2fx%.2f --font-size 7 -o %s",
                 what[k][0], w, h, name);
        cp_ok(args);
        assert_margins_clear(name);
    }
}

static void too_small_refused(void **state)
{
    (void)state;
    int st;
    char *o = cp("plot " CASE " --scenario all --figure overlay --size 1.2x1 --font-size 12 "
                 "-o tiny.png",
                 &st);
    assert_int_equal(st, 2);
    assert_non_null(strstr(o, "too small"));
    assert_false(exists("tiny.png"));
    free(o);
    o = cp("plot --figure force --size 88x66furlong -o x.png", &st);
    assert_int_equal(st, 2);
    assert_non_null(strstr(o, "--size"));
    free(o);
    o = cp("plot --figure force --xlim 0.3,0.1 -o x.png", &st);
    assert_int_equal(st, 2);
    free(o);
    o = cp("plot --figure force --legend top -o x.png", &st);
    assert_int_equal(st, 2);
    assert_non_null(strstr(o, "upper-right"));
    free(o);
    o = cp("plot --figure force -o x.gif", &st);
    assert_int_equal(st, 2);
    assert_non_null(strstr(o, ".eps"));
    free(o);
    assert_false(exists("x.png"));
}

/* Eight runs in print style: a gray page, the legend naming every run, and
 * a legend below the axes at single-column width. */
static void print_overlay_eight(void **state)
{
    (void)state;
    cp_ok("plot " CASE " --scenario all --figure overlay --style print --size 3.5x2.6 "
          "-o print8.png");
    assert_all_gray("print8.png");
    assert_margins_clear("print8.png");
    cp_ok("plot " CASE " --scenario all --figure overlay --style print --size 3.5x2.6 "
          "-o print8.pdf");
    char cmd[2300];
    snprintf(cmd, sizeof cmd, "pdftotext '%s' -", at("print8.pdf"));
    char *text = cp_test_tool(cmd);
    const char *runs[] = {"nobrake", "struck-braked", "struck-braked-f050", "striking-braked",
                          "shape-A", "shape-B", "shape-C", "shape-D"};
    for (int i = 0; i < 8; i++)
        assert_non_null(strstr(text, runs[i]));
    free(text);
}

static void choose_runs(void **state)
{
    (void)state;
    char cmd[2300];
    /* a list, a repeated option and another case file */
    cp_ok("plot " CASE " --scenario nobrake,struck-braked --scenario shape-C --figure overlay "
          "--with " CASE ":shape-D --title 'Four runs' --xlabel 'Time (s)' -o runs.pdf");
    snprintf(cmd, sizeof cmd, "pdftotext '%s' -", at("runs.pdf"));
    char *text = cp_test_tool(cmd);
    assert_non_null(strstr(text, "Four runs"));
    assert_non_null(strstr(text, "nobrake"));
    assert_non_null(strstr(text, "struck-braked"));
    assert_non_null(strstr(text, "shape-C"));
    assert_non_null(strstr(text, "shape-D"));
    assert_null(strstr(text, "shape-A"));
    free(text);
    int st;
    char *o = cp("plot " CASE " --scenario nobrake,nosuch --figure overlay -o r.png", &st);
    assert_int_equal(st, 2);
    assert_non_null(strstr(o, "no scenario named 'nosuch'"));
    free(o);
    o = cp("plot " CASE " --scenario all --with " CASE ":nobrake --figure overlay -o r.png", &st);
    assert_int_equal(st, 2);
    assert_non_null(strstr(o, "at most 8"));
    free(o);
}

static void user_data(void **state)
{
    (void)state;
    FILE *f = fopen(at("sled.csv"), "w");
    assert_non_null(f);
    fputs("# sled test\ntime [ms];sled a1 [g];other [kN]\n", f);
    for (int i = 0; i <= 200; i++)
        fprintf(f, "%d;%.4f;1\n", i, 0.6 * sin(3.14159265358979 * i / 190.0) * (i < 190));
    fclose(f);
    cp_ok("plot " CASE " --figure overlay --data sled.csv:'sled a1' -o data.pdf");
    char cmd[2300];
    snprintf(cmd, sizeof cmd, "pdftotext '%s' -", at("data.pdf"));
    char *text = cp_test_tool(cmd);
    assert_non_null(strstr(text, "sled a1"));
    free(text);
    int st;
    char *o = cp("plot " CASE " --figure overlay --data sled.csv:other -o d.png", &st);
    assert_int_equal(st, 2); /* a force on an acceleration figure */
    assert_non_null(strstr(o, "a force"));
    free(o);
    o = cp("plot " CASE " --figure overlay --data sled.csv:nosuch -o d.png", &st);
    assert_int_equal(st, 2);
    assert_non_null(strstr(o, "sled a1, other"));
    free(o);
    assert_false(exists("d.png"));
}

static void transparent_png(void **state)
{
    (void)state;
    cp_ok("plot --figure force --transparent --size 3x2.2 -o clear.png");
    uint32_t w, h, ppm;
    int ct;
    png_facts("clear.png", &w, &h, &ct, &ppm);
    assert_int_equal(ct, 6); /* RGBA */
    /* a corner is fully transparent: painted over white it is white */
    assert_margins_clear("clear.png");
}

/* figures: a case file's scenarios, a directory of cases, formats, sizes,
 * keep-going past a bad case file, the manifest. */
static void figures_batch(void **state)
{
    (void)state;
    cp_ok("figures " CASE " --scenario nobrake -o one/new --format png,svg,eps --size 88x66mm "
          "--style paper");
    const char *kinds[] = {"force", "accel", "velocity", "crush", "hysteresis", "summary"};
    char name[128];
    for (int k = 0; k < 6; k++) {
        snprintf(name, sizeof name, "one/new/nobrake-%s.eps", kinds[k]);
        assert_true(exists(name));
        snprintf(name, sizeof name, "one/new/nobrake-%s.png", kinds[k]);
        assert_true(exists(name));
        assert_margins_clear(name);
    }
    int st;
    char *o;
    char cmd[2300];
    snprintf(cmd, sizeof cmd, "mkdir -p '%s/cases' && cp '%s/../templates/brach2003.ini' '%s/cases/a.ini' && "
             "cp '%s/data/cases/good.ini' '%s/cases/b.ini' && cp '%s/data/cases/bad-unit.ini' '%s/bad.ini'",
             out, cp_test_dir(), out, cp_test_dir(), out, cp_test_dir(), out);
    free(cp_test_run(cmd, &st));
    assert_int_equal(st, 0);
    cp_ok("figures cases --scenario all -o many --format png --dpi 50 --manifest many.json");
    assert_true(exists("many/a/shape-D-summary.png"));
    assert_true(exists("many/b/moon-force.png"));
    /* the manifest's SHA-256 is the file's, as sha256sum computes it */
    snprintf(cmd, sizeof cmd, "sha256sum '%s' | cut -c1-64", at("many/b/moon-force.png"));
    char *sum = cp_test_run(cmd, &st);
    sum[64] = '\0';
    size_t len;
    char *man = (char *)cp_test_slurp(at("many.json"), &len);
    assert_non_null(strstr(man, sum));
    assert_non_null(strstr(man, "many/a/nobrake-accel.png"));
    free(man);
    free(sum);
    /* a bad case file: without --keep-going nothing, with it the good ones */
    o = cp("figures bad.ini cases/b.ini -o kg --format png --dpi 50", &st);
    assert_int_equal(st, 2);
    assert_non_null(strstr(o, "furlongs"));
    free(o);
    assert_false(exists("kg/b/test-force.png"));
    o = cp("figures bad.ini cases/b.ini -o kg --format png --dpi 50 --keep-going", &st);
    assert_int_equal(st, 2);
    free(o);
    assert_true(exists("kg/b/test-force.png"));
    assert_false(exists("kg/bad"));
}

/* RMS of the differences of 8 x 8 px block averages: blind to the
 * anti-aliasing two rasterisers do differently, not to anything moved (the
 * measure test_plot_golden uses for PDF against PNG). */
static double block_avg_rms(const cp_image *a, const cp_image *b)
{
    if (a->w != b->w || a->h != b->h)
        return 1e9;
    double sum = 0.0;
    size_t n = 0;
    for (int by = 0; by + 8 <= a->h; by += 8)
        for (int bx = 0; bx + 8 <= a->w; bx += 8)
            for (int c = 0; c < 3; c++) {
                double d = 0.0;
                for (int y = by; y < by + 8; y++)
                    for (int x = bx; x < bx + 8; x++) {
                        size_t k = 3 * ((size_t)y * (size_t)a->w + (size_t)x) + (size_t)c;
                        d += (double)a->rgb[k] - (double)b->rgb[k];
                    }
                d /= 64.0;
                sum += d * d;
                n++;
            }
    return sqrt(sum / (double)n);
}

/* SVG: a group per series named after its run, glyph outlines by default
 * and <text> in the font's family with --svg-text, and drawn by another
 * renderer (librsvg) as the PNG is. */
static void svg_groups_and_text(void **state)
{
    (void)state;
    cp_ok("plot " CASE " --scenario nobrake,struck-braked,shape-B --figure overlay --style print "
          "--size 3.5x2.6 -o groups.svg");
    cp_ok("plot " CASE " --scenario nobrake,struck-braked,shape-B --figure overlay --style print "
          "--size 3.5x2.6 --svg-text -o text.svg");
    cp_ok("plot " CASE " --scenario nobrake,struck-braked,shape-B --figure overlay --style print "
          "--size 3.5x2.6 --dpi 100 -o groups.png");
    size_t len;
    char *g = (char *)cp_test_slurp(at("groups.svg"), &len);
    char *t = (char *)cp_test_slurp(at("text.svg"), &len);
    assert_non_null(strstr(g, "<g id=\"nobrake\" class=\"series\">"));
    assert_non_null(strstr(g, "<g id=\"struck-braked\" class=\"series\">"));
    assert_non_null(strstr(g, "<g id=\"shape-B\" class=\"series\">"));
    assert_null(strstr(g, "<text"));
    assert_non_null(strstr(g, "<use xlink:href=\"#g0-"));
    assert_non_null(strstr(t, "<g id=\"shape-B\" class=\"series\">"));
    assert_non_null(strstr(t, "font-family=\"DejaVu Sans\""));
    assert_non_null(strstr(t, ">struck-braked</text>"));
    assert_non_null(strstr(t, ">Time t (s)</text>"));
    free(g);
    free(t);
    char cmd[2300];
    snprintf(cmd, sizeof cmd, "rsvg-convert -d 100 -p 100 -b white -o '%s' '%s'",
             at("groups-svg.png"), at("groups.svg"));
    free(cp_test_tool(cmd));
    cp_image a, b;
    assert_int_equal(cp_image_load_png(at("groups.png"), &a), 0);
    assert_int_equal(cp_image_load_png(at("groups-svg.png"), &b), 0);
    double r = block_avg_rms(&a, &b);
    print_message("SVG (librsvg) against PNG: block RMS %.3f\n", r);
    assert_true(r <= 5.0);
    cp_image_free(&a);
    cp_image_free(&b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(paper_figure_every_format),
        cmocka_unit_test(sizes_fit),
        cmocka_unit_test(too_small_refused),
        cmocka_unit_test(crowded_refused_names_size),
        cmocka_unit_test(print_overlay_eight),
        cmocka_unit_test(choose_runs),
        cmocka_unit_test(user_data),
        cmocka_unit_test(transparent_png),
        cmocka_unit_test(figures_batch),
        cmocka_unit_test(svg_groups_and_text),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
