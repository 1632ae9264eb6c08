/* test_report_figures.c — the standard figures (figures.h) and the
 * `crashpulse plot` / `crashpulse figures` commands: every kind builds, the
 * unit factors are the definitions, bad input exits 2 and leaves no file,
 * the same command gives the same bytes in another process, and `figures`
 * makes its output directory, writes the whole documented set (PNGs that
 * libpng decodes, PDFs that qpdf accepts) or, on failure, nothing. */
#include "support/testutil.h"

#include <dirent.h>
#include <math.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "crashpulse/analysis.h"
#include "crashpulse/cairo_out.h"
#include "crashpulse/caseio.h"
#include "crashpulse/figures.h"
#include "crashpulse/fileio.h"
#include "crashpulse/model.h"
#include "plot/figure_impl.h"

static cp_analysis base, braked;
static char out_dir[1024];

static int setup(void **state)
{
    (void)state;
    cp_error err;
    cp_solver *s;
    if (cp_solver_new(&s, &err) != CP_OK)
        return -1;
    cp_case c;
    cp_case_default(&c);
    cp_analysis_init(&base);
    cp_analysis_init(&braked);
    if (cp_analyze(s, &c, CP_SIM_HISTORY, &base, &err) != CP_OK)
        return -1;
    c.struck.brake = 0.35;
    snprintf(c.name, sizeof c.name, "struck-braked");
    if (cp_analyze(s, &c, CP_SIM_HISTORY, &braked, &err) != CP_OK)
        return -1;
    cp_solver_free(s);
    const char *b = getenv("CP_BUILD");
    snprintf(out_dir, sizeof out_dir, "%s/test-out", b ? b : "build");
    mkdir(b ? b : "build", 0777);
    mkdir(out_dir, 0777);
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    cp_analysis_free(&base);
    cp_analysis_free(&braked);
    return 0;
}

static void kinds_parse(void **state)
{
    (void)state;
    static const char *const names[] = {"force", "accel", "velocity", "crush",
                                        "hysteresis", "summary", "overlay"};
    for (int i = 0; i < 7; i++) {
        cp_figure_kind k;
        assert_int_equal(cp_figure_kind_parse(names[i], &k, NULL), CP_OK);
        assert_string_equal(cp_figure_kind_name(k), names[i]);
    }
    cp_figure_kind k;
    cp_error err;
    assert_int_equal(cp_figure_kind_parse("forces", &k, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "forces"));
}

static void every_kind_builds(void **state)
{
    (void)state;
    const cp_analysis *one[1] = {&base}, *two[2] = {&base, &braked};
    cp_error err;
    for (int k = 0; k < CP_FIGURE_KIND_COUNT; k++)
        for (size_t n = 1; n <= 2; n++) {
            cp_figure *fig;
            cp_figure_opts o;
            cp_figure_opts_default(&o);
            o.overlay_linear = 1;
            o.us_units = (int)n - 1;
            assert_int_equal(
                cp_figure_build((cp_figure_kind)k, n == 1 ? one : two, n, &o, &fig, &err),
                CP_OK);
            assert_int_equal(cp_figure_panel_count(fig), k == CP_FIGURE_SUMMARY ? 3 : 1);
            assert_non_null(fig->caption);
            /* "Δt = " kept on one line: no-break spaces (U+00A0) around "=" */
            assert_non_null(strstr(fig->caption, "Δt\xc2\xa0=\xc2\xa0"));
            if (n == 2)
                assert_non_null(strstr(fig->caption, "f₁\xc2\xa0=\xc2\xa0" "0.35")); /* the braked input */
            char path[2048];
            snprintf(path, sizeof path, "%s/kind-%s-%zu.png", out_dir,
                     cp_figure_kind_name((cp_figure_kind)k), n);
            double w, h;
            cp_figure_default_size((cp_figure_kind)k, &w, &h);
            assert_int_equal(cp_cairo_write(fig, path, w, h, 72.0, &err), CP_OK);
            cp_figure_free(fig);
        }
}

/* Second scales are the unit definitions: 1 lbf = 4.4482216152605 N
 * (so 1 kN = 224.8089431 lbf), 1 g = the case's g in m/s². */
static void second_scales(void **state)
{
    (void)state;
    const cp_analysis *one[1] = {&base};
    cp_figure_opts o;
    cp_figure_opts_default(&o);
    cp_figure *fig;
    o.us_units = 1;
    assert_int_equal(cp_figure_build(CP_FIGURE_FORCE, one, 1, &o, &fig, NULL), CP_OK);
    assert_rel(fig->panels[0]->y2_factor, 224.8089431, 1e-9);
    cp_figure_free(fig);
    o.us_units = 0;
    assert_int_equal(cp_figure_build(CP_FIGURE_ACCEL, one, 1, &o, &fig, NULL), CP_OK);
    assert_rel(fig->panels[0]->y2_factor, base.input.g, 1e-15);
    /* Accelerations are drawn in g: the struck car's series is a1 / g. */
    const cp_series *s = &fig->panels[0]->series[0];
    size_t k = base.nonlinear.hist.n / 3;
    assert_rel(s->y[k] * base.input.g, base.nonlinear.hist.a1[k], 1e-12);
    cp_figure_free(fig);
}

/* The force figure's time axis covers every plotted model's contact: with
 * sim.end = 0.1 s the braked case's linear curve A outlasts the nonlinear
 * contact, and the axis reaches past its Δt, where its series reaches too. */
static void force_axis_covers_linear_contact(void **state)
{
    (void)state;
    cp_error err;
    cp_solver *s;
    assert_int_equal(cp_solver_new(&s, &err), CP_OK);
    cp_case c;
    cp_case_default(&c);
    c.struck.brake = 0.35;
    c.sim.t_end = 0.1;
    cp_analysis a;
    cp_analysis_init(&a);
    assert_int_equal(cp_analyze(s, &c, CP_SIM_HISTORY, &a, &err), CP_OK);
    cp_solver_free(s);
    assert_true(a.have_lin_a && !a.lin_a_implausible);
    double dta = a.lin_a.run.dt;
    assert_true(dta > a.nonlinear.dt);
    const cp_analysis *one[1] = {&a};
    cp_figure_opts o;
    cp_figure_opts_default(&o);
    o.overlay_linear = 1;
    for (int k = 0; k < 2; k++) {
        cp_figure *fig;
        cp_figure_kind kind = k == 0 ? CP_FIGURE_FORCE : CP_FIGURE_SUMMARY;
        assert_int_equal(cp_figure_build(kind, one, 1, &o, &fig, &err), CP_OK);
        const cp_panel *p = fig->panels[0];
        assert_true(p->x.fixed);
        assert_true(p->x.hi > dta);
        int found = 0;
        for (size_t i = 0; i < p->n_series; i++)
            if (p->series[i].label && strstr(p->series[i].label, "linear A")) {
                const cp_series *q = &p->series[i];
                assert_true(q->n > 1 && q->x[q->n - 1] >= dta);
                found = 1;
            }
        assert_true(found);
        cp_figure_free(fig);
    }
    cp_analysis_free(&a);
}

static void bad_arguments(void **state)
{
    (void)state;
    cp_figure *fig;
    cp_error err;
    const cp_analysis *one[1] = {&base};
    assert_int_equal(cp_figure_build(CP_FIGURE_FORCE, one, 0, NULL, &fig, &err), CP_ERR_INPUT);
    assert_int_equal(cp_figure_build((cp_figure_kind)99, one, 1, NULL, &fig, &err),
                     CP_ERR_INPUT);
    cp_analysis bare;
    cp_analysis_init(&bare);
    bare.input = base.input;
    const cp_analysis *b[1] = {&bare};
    assert_int_equal(cp_figure_build(CP_FIGURE_FORCE, b, 1, NULL, &fig, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "histories"));
    cp_analysis_free(&bare);
}

static int run_cli(const char *args)
{
    char cmd[8192];
    snprintf(cmd, sizeof cmd, "'%s' %s >/dev/null 2>&1", cp_test_bin(), args);
    int rc = system(cmd);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

static int exists(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0;
}

static void cli_bad_input_exit_2(void **state)
{
    (void)state;
    char a[4096], f[2048];
    snprintf(f, sizeof f, "%s/cli-bad.png", out_dir);
    remove(f);
    /* Options before -o, a suffix to the file name, options after it. */
    static const char *const bad[][3] = {
        {"--figure nope", "", ""},
        {"--figure force", ".gif", ""},
        {"--figure force", "", "--dpi 5"},
        {"--figure force", "", "--dpi 5000"},
        {"--figure force", "", "--size 0x3"},
        {"--figure force", "", "--size 500x4"},
        {"--figure force", "", "--size 60x60 --dpi 1200"},
        {"--figure force", "", "--units metric"},
        {"--figure force", "", "--set contact.k=-5"},
        {"--figure force", "", "--scenario nosuch"},
        {"", "", ""},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        snprintf(a, sizeof a, "plot %s -o '%s%s' %s", bad[i][0], f, bad[i][1], bad[i][2]);
        assert_int_equal(run_cli(a), 2);
        assert_false(exists(f));
    }
    snprintf(a, sizeof a, "plot --figure force -o '%s/no-such-dir/x.png'", out_dir);
    assert_int_equal(run_cli(a), 2);
    /* an output "directory" that is a file, or lies under one */
    snprintf(f, sizeof f, "%s/cli-not-a-dir", out_dir);
    FILE *fp = fopen(f, "w");
    assert_non_null(fp);
    assert_int_equal(fclose(fp), 0);
    snprintf(a, sizeof a, "figures -o '%s'", f);
    assert_int_equal(run_cli(a), 2);
    snprintf(a, sizeof a, "figures -o '%s/sub'", f);
    assert_int_equal(run_cli(a), 2);
    assert_int_equal(run_cli("figures --dpi 0"), 2);
}

/* Two processes, same command: the same bytes (PDF dates fixed, SVG ids renumbered). */
static void cli_same_bytes_across_processes(void **state)
{
    (void)state;
    static const char *const ext[3] = {"png", "pdf", "svg"};
    for (int k = 0; k < 3; k++) {
        char a[4096], p1[2048], p2[2048];
        snprintf(p1, sizeof p1, "%s/cli-det1.%s", out_dir, ext[k]);
        snprintf(p2, sizeof p2, "%s/cli-det2.%s", out_dir, ext[k]);
        snprintf(a, sizeof a, "plot --figure summary --units us --dpi 120 -o '%s'", p1);
        assert_int_equal(run_cli(a), 0);
        snprintf(a, sizeof a, "plot --figure summary --units us --dpi 120 -o '%s'", p2);
        assert_int_equal(run_cli(a), 0);
        cp_test_assert_same_bytes(p1, p2);
    }
}

/* The files `figures` writes, as figures.h and the README name them: each
 * stem as PNG and PDF, nothing else. */
static const char *const paper_stems[] = {
    "fig02_03_restitution_duration", "fig06_force",
    "fig07_linear",                  "fig08_struck_braked_f035",
    "fig09_struck_braked_f050",      "fig10_velocity_struck_braked",
    "fig13_pulse_shapes",            "fig14_striking_braked",
};
#define N_STEMS (sizeof paper_stems / sizeof paper_stems[0])

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(const char *const *)a, *(const char *const *)b);
}

/* The entries of dir (without . and ..), sorted, joined by newlines. */
static char *listing(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d)
        return NULL;
    char *names[256];
    size_t n = 0, total = 1;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        assert_true(n < 256);
        names[n] = strdup(e->d_name);
        assert_non_null(names[n]);
        total += strlen(names[n]) + 1;
        n++;
    }
    closedir(d);
    qsort(names, n, sizeof names[0], cmp_str);
    char *out = malloc(total);
    assert_non_null(out);
    out[0] = '\0';
    for (size_t i = 0; i < n; i++) {
        strcat(out, names[i]);
        strcat(out, "\n");
        free(names[i]);
    }
    return out;
}

static char *expected_listing(void)
{
    const char *names[2 * N_STEMS];
    char buf[2 * N_STEMS][64];
    for (size_t i = 0; i < N_STEMS; i++)
        for (int k = 0; k < 2; k++) {
            snprintf(buf[2 * i + (size_t)k], sizeof buf[0], "%s.%s", paper_stems[i],
                     k ? "pdf" : "png");
            names[2 * i + (size_t)k] = buf[2 * i + (size_t)k];
        }
    qsort(names, 2 * N_STEMS, sizeof names[0], cmp_str);
    char *out = malloc(2 * N_STEMS * 64 + 1);
    assert_non_null(out);
    out[0] = '\0';
    for (size_t i = 0; i < 2 * N_STEMS; i++) {
        strcat(out, names[i]);
        strcat(out, "\n");
    }
    return out;
}

/* libpng decodes path; the image is w_px wide and not blank (more than one
 * colour). */
static void assert_png_drawn(const char *path, unsigned w_px)
{
    png_image im;
    memset(&im, 0, sizeof im);
    im.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&im, path))
        fail_msg("%s: libpng: %s", path, im.message);
    im.format = PNG_FORMAT_RGBA;
    size_t size = PNG_IMAGE_SIZE(im);
    png_bytep px = malloc(size);
    assert_non_null(px);
    if (!png_image_finish_read(&im, NULL, px, 0, NULL))
        fail_msg("%s: libpng: %s", path, im.message);
    assert_int_equal(im.width, w_px);
    assert_true(im.height > 0);
    size_t other = 0;
    for (size_t i = 4; i < size; i += 4)
        other += memcmp(px + i, px, 4) != 0;
    if (other == 0)
        fail_msg("%s: every pixel has one colour", path);
    free(px);
}

/* Starts with the XML declaration and an <svg> element, ends with </svg>. */
static void assert_svg_whole(const char *path)
{
    size_t n;
    char *s = (char *)cp_test_slurp(path, &n);
    assert_non_null(s);
    s = realloc(s, n + 1);
    assert_non_null(s);
    s[n] = '\0';
    assert_memory_equal(s, "<?xml", 5);
    assert_non_null(strstr(s, "<svg"));
    while (n > 0 && (s[n - 1] == '\n' || s[n - 1] == ' '))
        s[--n] = '\0';
    assert_true(n >= 6);
    assert_string_equal(s + n - 6, "</svg>");
    free(s);
}

static void remove_tree(const char *dir)
{
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    assert_int_equal(system(cmd), 0);
}

/* `figures -o NEW/a/b`, none of which exists: made like mkdir -p, and every
 * documented file is there and reads back. */
static void cli_figures_into_new_dir(void **state)
{
    (void)state;
    char top[1200], dir[1400], a[4096], path[2048];
    snprintf(top, sizeof top, "%s/figures-new", out_dir);
    remove_tree(top);
    snprintf(dir, sizeof dir, "%s/a/b", top);
    /* 50 dpi keeps the run short: 6.4 in wide pages are 320 px */
    snprintf(a, sizeof a, "'%s' figures -o '%s' --dpi 50 2>&1", cp_test_bin(), dir);
    int rc;
    char *out = cp_test_run(a, &rc);
    if (rc != 0)
        fail_msg("figures failed (%d): %s", rc, out);
    char want_msg[64];
    snprintf(want_msg, sizeof want_msg, "wrote %zu files", 2 * N_STEMS);
    assert_non_null(strstr(out, want_msg));
    free(out);

    char *got = listing(dir), *want = expected_listing();
    assert_non_null(got);
    assert_string_equal(got, want);
    free(got);
    free(want);
    for (size_t i = 0; i < N_STEMS; i++) {
        snprintf(path, sizeof path, "%s/%s.png", dir, paper_stems[i]);
        assert_png_drawn(path, 320);
        snprintf(path, sizeof path, "%s/%s.pdf", dir, paper_stems[i]);
        snprintf(a, sizeof a, "qpdf --check '%s'", path);
        free(cp_test_tool(a));
        assert_true(cp_test_pdf_fonts(path, "DejaVuSans", NULL) >= 1);
    }
    /* the directory is an ordinary one: plot writes an SVG into it too */
    snprintf(path, sizeof path, "%s/force.svg", dir);
    snprintf(a, sizeof a, "plot --figure force -o '%s'", path);
    assert_int_equal(run_cli(a), 0);
    assert_svg_whole(path);
    /* and a second run into the existing directory replaces the set */
    snprintf(a, sizeof a, "figures -o '%s' --dpi 50", dir);
    assert_int_equal(run_cli(a), 0);
    remove_tree(top);
}

/* One figure that cannot be written (its name is taken by a directory)
 * fails the command: no figure file appears, an earlier one is untouched,
 * no temporary file stays. */
static void cli_figures_all_or_nothing(void **state)
{
    (void)state;
    char dir[1200], a[4096], path[2048];
    snprintf(dir, sizeof dir, "%s/figures-fail", out_dir);
    remove_tree(dir);
    assert_int_equal(mkdir(dir, 0777), 0);
    /* the PDF of the next-to-last figure: written late in the run */
    snprintf(path, sizeof path, "%s/fig14_striking_braked.pdf", dir);
    assert_int_equal(mkdir(path, 0777), 0);
    snprintf(path, sizeof path, "%s/fig06_force.png", dir);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs("earlier figure", f);
    assert_int_equal(fclose(f), 0);
    char *before = listing(dir);
    assert_non_null(before);

    snprintf(a, sizeof a, "'%s' figures -o '%s' --dpi 50 2>&1", cp_test_bin(), dir);
    int rc;
    char *out = cp_test_run(a, &rc);
    assert_int_equal(rc, 2);
    assert_non_null(strstr(out, "fig14_striking_braked.pdf"));
    free(out);
    char *after = listing(dir); /* dot files (temporaries) included */
    assert_string_equal(after, before);
    free(before);
    free(after);
    size_t n;
    unsigned char *old = cp_test_slurp(path, &n);
    assert_non_null(old);
    assert_int_equal(n, strlen("earlier figure"));
    assert_memory_equal(old, "earlier figure", n);
    free(old);
    remove_tree(dir);
}

/* A failure in a directory the run made removes the directories again:
 * here no fonts can be loaded (a data directory with the templates only). */
static void cli_figures_failure_removes_new_dirs(void **state)
{
    (void)state;
    char data[1200], dir[1400], a[8192], tmpl[CP_PATH_MAX];
    snprintf(data, sizeof data, "%s/figures-nofonts", out_dir);
    remove_tree(data);
    assert_int_equal(mkdir(data, 0777), 0);
    cp_data_path(tmpl, sizeof tmpl, "templates", "");
    snprintf(dir, sizeof dir, "%s/templates", data);
    assert_int_equal(symlink(tmpl, dir), 0);
    snprintf(dir, sizeof dir, "%s/out/a", data);
    snprintf(a, sizeof a, "CRASHPULSE_DATA_DIR='%s' '%s' figures -o '%s' --dpi 50 2>&1", data,
             cp_test_bin(), dir);
    int rc;
    char *out = cp_test_run(a, &rc);
    assert_true(rc != 0);
    assert_non_null(strstr(out, "DejaVuSans"));
    free(out);
    char *left = listing(data);
    assert_string_equal(left, "templates\n"); /* no out/ */
    free(left);
    remove_tree(data);
}

/* Thinning keeps short series whole, and in a long one every extreme (a
 * one-sample spike included) and both ends, in order, at most six points
 * in each 1/2048 of it. */
static void long_series_thinned(void **state)
{
    (void)state;
    size_t n = 200000, spike = 77777, dip = 150001;
    double *x = malloc(n * sizeof *x), *y = malloc(n * sizeof *y);
    size_t *keep = malloc(n * sizeof *keep);
    assert_non_null(x);
    assert_non_null(y);
    assert_non_null(keep);
    for (size_t i = 0; i < n; i++) {
        x[i] = 1e-5 * (double)i;
        y[i] = sin(40.0 * x[i]); /* |y| <= 1 */
    }
    y[spike] = 5.0;
    y[dip] = -7.0;
    size_t m = cp_figure_thin(x, y, n, keep);
    assert_true(m <= 6 * 2048);
    assert_true(m >= 2 * 2048);
    assert_int_equal(keep[0], 0);
    assert_int_equal(keep[m - 1], n - 1);
    int saw_spike = 0, saw_dip = 0;
    for (size_t i = 0; i < m; i++) {
        if (i)
            assert_true(keep[i] > keep[i - 1]);
        saw_spike |= keep[i] == spike;
        saw_dip |= keep[i] == dip;
    }
    assert_true(saw_spike);
    assert_true(saw_dip);
    /* up to 6 x 2048 points nothing is dropped */
    m = cp_figure_thin(x, y, 12288, keep);
    assert_int_equal(m, 12288);
    for (size_t i = 0; i < m; i++)
        assert_int_equal(keep[i], i);
    free(x);
    free(y);
    free(keep);
}

/* A run sampled every 10 us to 4 s (400000 samples) draws with a bounded
 * number of points, its peak force the run's own. */
static void long_run_figure_bounded(void **state)
{
    (void)state;
    cp_case c;
    cp_case_default(&c);
    c.sim.t_end = 4.0;
    c.sim.sample = 1e-5;
    cp_solver *s;
    cp_error err;
    assert_int_equal(cp_solver_new(&s, &err), CP_OK);
    cp_analysis an;
    cp_analysis_init(&an);
    assert_int_equal(cp_analyze(s, &c, CP_SIM_HISTORY, &an, &err), CP_OK);
    cp_solver_free(s);
    assert_true(an.nonlinear.hist.n > 400000);
    const cp_analysis *one[1] = {&an};
    cp_figure *fig;
    assert_int_equal(cp_figure_build(CP_FIGURE_FORCE, one, 1, NULL, &fig, &err), CP_OK);
    const cp_series *sr = &fig->panels[0]->series[0];
    assert_true(sr->n <= 6 * 2048);
    double fmax = 0.0, hmax = 0.0;
    for (size_t i = 0; i < sr->n; i++)
        fmax = fmax > sr->y[i] ? fmax : sr->y[i];
    for (size_t i = 0; i < an.nonlinear.hist.n; i++)
        hmax = hmax > an.nonlinear.hist.force[i] ? hmax : an.nonlinear.hist.force[i];
    assert_rel(fmax, hmax * 1e-3, 1e-12); /* kN in the figure */
    cp_figure_free(fig);
    cp_analysis_free(&an);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(kinds_parse),
        cmocka_unit_test(every_kind_builds),
        cmocka_unit_test(long_series_thinned),
        cmocka_unit_test(long_run_figure_bounded),
        cmocka_unit_test(second_scales),
        cmocka_unit_test(force_axis_covers_linear_contact),
        cmocka_unit_test(bad_arguments),
        cmocka_unit_test(cli_bad_input_exit_2),
        cmocka_unit_test(cli_same_bytes_across_processes),
        cmocka_unit_test(cli_figures_into_new_dir),
        cmocka_unit_test(cli_figures_all_or_nothing),
        cmocka_unit_test(cli_figures_failure_removes_new_dirs),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
