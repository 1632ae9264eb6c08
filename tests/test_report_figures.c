/* test_report_figures.c — the standard figures (figures.h) and the
 * `crashpulse plot` / `crashpulse figures` commands: every kind builds, the
 * unit factors are the definitions, bad input exits 2 and leaves no file,
 * and the same command gives the same bytes in another process. */
#include "support/testutil.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include "crashpulse/analysis.h"
#include "crashpulse/cairo_out.h"
#include "crashpulse/caseio.h"
#include "crashpulse/figures.h"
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
            assert_non_null(strstr(fig->caption, "Δt = "));
            if (n == 2)
                assert_non_null(strstr(fig->caption, "f₁ = 0.35")); /* the braked input */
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
    snprintf(a, sizeof a, "figures -o '%s/no-such-dir'", out_dir);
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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(kinds_parse),
        cmocka_unit_test(every_kind_builds),
        cmocka_unit_test(second_scales),
        cmocka_unit_test(bad_arguments),
        cmocka_unit_test(cli_bad_input_exit_2),
        cmocka_unit_test(cli_same_bytes_across_processes),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
