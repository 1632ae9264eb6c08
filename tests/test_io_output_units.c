/* test_io_output_units.c — the Table 1 layout in US customary units and in
 * both systems (cp_output_table_units).
 *
 * The expected numbers are the analysis's own SI results (cp_analyze, run
 * here) divided by the exact definitions of the units (1 mile = 1609.344 m,
 * 1 in = 0.0254 m, 1 ft = 0.3048 m, 1 lb = 0.45359237 kg, 1 lbf = 1 lb x
 * 9.80665 m/s^2); a printed cell must equal them to the decimals it shows. */
#include "support/testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "crashpulse/analysis.h"
#include "crashpulse/caseio.h"
#include "crashpulse/output.h"

#define MPH (1609.344 / 3600.0) /* m/s */
#define LB 0.45359237           /* kg */
#define LBF (LB * 9.80665)      /* N */
#define FT 0.3048               /* m */
#define INCH 0.0254             /* m */

#define DASH "\xe2\x80\x94"

enum { COL_EXP, COL_NL, COL_LA, COL_LB, COL_MOM, NCOL };

typedef struct fixture {
    cp_solver *solver;
    cp_caseset cs;
    cp_analysis base, braked;
} fixture;

static int setup(void **state)
{
    fixture *fx = calloc(1, sizeof *fx);
    if (!fx)
        return -1;
    cp_error err;
    char path[1024];
    snprintf(path, sizeof path, "%s/../templates/brach2003.ini", cp_test_dir());
    cp_analysis_init(&fx->base);
    cp_analysis_init(&fx->braked);
    cp_case c;
    cp_case_default(&c); /* what `crashpulse simulate` runs without a case */
    if (cp_caseset_load(&fx->cs, path, NULL, 0, &err) != CP_OK ||
        cp_solver_new(&fx->solver, &err) != CP_OK ||
        cp_analyze(fx->solver, &c, 0, &fx->base, &err) != CP_OK ||
        cp_analyze(fx->solver, cp_caseset_find(&fx->cs, "struck-braked"), 0, &fx->braked,
                   &err) != CP_OK) {
        fprintf(stderr, "setup: %s\n", err.msg);
        return -1;
    }
    *state = fx;
    return 0;
}

static int teardown(void **state)
{
    fixture *fx = *state;
    cp_analysis_free(&fx->base);
    cp_analysis_free(&fx->braked);
    cp_solver_free(fx->solver);
    cp_caseset_free(&fx->cs);
    free(fx);
    return 0;
}

/* The table of one analysis in units u, as a malloc'd string. */
static char *table(const cp_analysis *a, cp_output_units u)
{
    FILE *f = tmpfile();
    assert_non_null(f);
    cp_error err;
    const cp_analysis *one[] = {a};
    assert_int_equal(cp_output_table_units(f, one, 1, u, &err), CP_OK);
    long n = ftell(f);
    rewind(f);
    char *s = malloc((size_t)n + 1);
    assert_non_null(s);
    size_t got = fread(s, 1, (size_t)n, f);
    s[got] = '\0';
    fclose(f);
    return s;
}

/* The line of text starting with "  <label>  " (a table row), or NULL. */
static const char *find_row(const char *text, const char *label)
{
    char key[128];
    snprintf(key, sizeof key, "\n  %s  ", label);
    const char *p = strstr(text, key);
    return p ? p + 1 : NULL;
}

/* The NCOL cells of the row labelled label, each copied into cell[j]. */
static void row_cells(const char *text, const char *label, char cell[NCOL][40])
{
    const char *p = find_row(text, label);
    if (!p)
        fail_msg("no row \"%s\" in:\n%s", label, text);
    p += 2 + strlen(label);
    for (int j = 0; j < NCOL; j++) {
        while (*p == ' ')
            p++;
        size_t len = strcspn(p, " \n");
        if (len == 0 || len >= 40)
            fail_msg("row \"%s\": cell %d missing", label, j);
        memcpy(cell[j], p, len);
        cell[j][len] = '\0';
        p += len;
    }
    while (*p == ' ')
        p++;
    if (*p != '\n')
        fail_msg("row \"%s\" has more than %d cells", label, NCOL);
}

/* A printed number equals want to the decimals it shows. */
static void check_printed(const char *s, double want, const char *what)
{
    char *end;
    double got = strtod(s, &end);
    if (end == s || *end != '\0')
        fail_msg("%s: \"%s\" is not a number", what, s);
    const char *dot = strchr(s, '.');
    int dec = dot ? (int)strlen(dot + 1) : 0;
    double tol = 0.5 * pow(10.0, -dec);
    if (fabs(got - want) > tol * (1.0 + 1e-9))
        fail_msg("%s: printed %s, expected %.9g (to %d decimals)", what, s, want, dec);
}

/* Cell j of row label is want (a dash when want is NaN, for "no value"). */
static void check_cell(const char *text, const char *label, int j, double want)
{
    char cell[NCOL][40];
    row_cells(text, label, cell);
    if (isnan(want)) {
        assert_string_equal(cell[j], DASH);
        return;
    }
    char what[160];
    snprintf(what, sizeof what, "\"%s\" column %d", label, j);
    check_printed(cell[j], want, what);
}

/* The number printed right after "<key>" on the line starting with prefix. */
static void check_after(const char *text, const char *prefix, const char *key, double want)
{
    const char *line = strstr(text, prefix);
    if (!line)
        fail_msg("no line \"%s\" in:\n%s", prefix, text);
    const char *eol = strchr(line, '\n');
    const char *p = strstr(line, key);
    if (!p || p > eol)
        fail_msg("line \"%.*s\" lacks \"%s\"", (int)(eol - line), line, key);
    p += strlen(key);
    char num[40];
    size_t len = strspn(p, "-0123456789.");
    assert_true(len > 0 && len < sizeof num);
    memcpy(num, p, len);
    num[len] = '\0';
    check_printed(num, want, key);
}

/* The default case in US units: the struck car's Δv1 in mph is the
 * analysis's Δv1 in m/s over 1609.344/3600, and so on for every
 * dimensional quantity; no SI row is left. */
static void us_table(void **state)
{
    fixture *fx = *state;
    const cp_analysis *a = &fx->base;
    const cp_run *nl = &a->nonlinear;
    char *t = table(a, CP_UNITS_US);

    check_cell(t, "Δv1, mph", COL_NL, a->nonlinear.dv1 * 3600.0 / 1609.344);
    check_cell(t, "Δv1, mph", COL_MOM, a->momentum.dv1 / MPH);
    check_cell(t, "Δv1, mph", COL_EXP, (double)NAN);
    assert_true(a->have_lin_a && a->have_lin_b);
    check_cell(t, "Δv1, mph", COL_LA, a->lin_a.run.dv1 / MPH);
    check_cell(t, "Δv1, mph", COL_LB, a->lin_b.run.dv1 / MPH);
    check_cell(t, "v20, mph", COL_NL, a->input.striking.speed / MPH);
    check_cell(t, "Δv2, mph", COL_NL, nl->dv2 / MPH);
    check_cell(t, "Δv1 peak, mph", COL_NL, nl->dv1_peak / MPH);
    check_cell(t, "Δv2 peak, mph", COL_NL, nl->dv2_peak / MPH);
    check_cell(t, "P_f1 (struck), lbf·s", COL_NL, nl->pf1 / LBF);
    check_cell(t, "max crush, in", COL_NL, nl->max_crush / INCH);
    check_cell(t, "max crush, in", COL_LA, a->lin_a.run.max_crush / INCH);
    check_cell(t, "peak force, lbf", COL_NL, nl->peak_force / LBF);
    /* times, e and accelerations in g are the same in both systems */
    check_cell(t, "Δt, s", COL_NL, nl->dt);
    check_cell(t, "e", COL_NL, nl->e);
    check_cell(t, "peak accel struck, g", COL_NL, nl->peak_accel1 / a->input.g);
    check_cell(t, "t_p, s", COL_NL, nl->t_p);

    check_after(t, "  linear A: ", "k_L = ", a->lin_a.k / (LBF / FT));
    check_after(t, "  linear A: ", "c_L = ", a->lin_a.c / (LBF / FT));
    assert_non_null(strstr(t, " lb/ft, c_L = "));
    assert_non_null(strstr(t, " lb·s/ft; Eq 2-3 give"));
    check_after(t, "  struck: ", "Shadow, ", a->input.struck.mass / LB);
    check_after(t, "  struck: ", "Bonneville, ", a->input.striking.mass / LB);
    check_after(t, "  struck: ", " lb, ", a->input.struck.speed / MPH);

    const char *si_only[] = {"m/s", "N·s", "kN", " m  ", "max crush, m", " kg"};
    for (size_t i = 0; i < sizeof si_only / sizeof si_only[0]; i++)
        if (strstr(t, si_only[i]))
            fail_msg("US table still shows \"%s\":\n%s", si_only[i], t);
    free(t);
}

/* Impulses and crush of the braked test, where they are not zero; its
 * warning lines are printed as the analysis wrote them, in every mode. */
static void us_braked(void **state)
{
    fixture *fx = *state;
    const cp_analysis *a = &fx->braked;
    char *t = table(a, CP_UNITS_US);
    char *si = table(a, CP_UNITS_SI);
    assert_true(a->nonlinear.pf1 > 100.0);
    check_cell(t, "P_f, lbf·s", COL_NL, (a->nonlinear.pf1 + a->nonlinear.pf2) / LBF);
    check_cell(t, "P_f1 (struck), lbf·s", COL_NL, a->nonlinear.pf1 / LBF);
    check_cell(t, "P_f1 (struck), lbf·s", COL_MOM, a->momentum.pf1 / LBF);
    check_cell(t, "  of which held at rest, lbf·s", COL_NL,
               (a->nonlinear.pf_static1 + a->nonlinear.pf_static2) / LBF);
    check_cell(t, "max crush, in", COL_NL, a->nonlinear.max_crush / INCH);

    assert_true(a->n_warnings > 0);
    for (size_t i = 0; i < a->n_warnings; i++) {
        char line[2048];
        snprintf(line, sizeof line, "\n  warning: %s\n", a->warnings[i]);
        assert_non_null(strstr(t, line));
        assert_non_null(strstr(si, line));
    }
    free(t);
    free(si);
}

/* Both: every dimensional row in SI (the same cells as the SI table), then
 * the same quantity in US units on the next line; rows without a US unit
 * once. */
static void both_table(void **state)
{
    fixture *fx = *state;
    const cp_analysis *list[] = {&fx->base, &fx->braked};
    static const char *const pairs[][2] = {
        {"v20, m/s", "v20, mph"}, {"Δv2, m/s", "Δv2, mph"}, {"v10, m/s", "v10, mph"},
        {"Δv1, m/s", "Δv1, mph"}, {"Δv1 peak, m/s", "Δv1 peak, mph"},
        {"Δv2 peak, m/s", "Δv2 peak, mph"}, {"P_f, N·s", "P_f, lbf·s"},
        {"P_f1 (struck), N·s", "P_f1 (struck), lbf·s"},
        {"P_f2 (striking), N·s", "P_f2 (striking), lbf·s"},
        {"  of which held at rest, N·s", "  of which held at rest, lbf·s"},
        {"max crush, m", "max crush, in"}, {"peak force, kN", "peak force, lbf"},
    };
    static const char *const single[] = {"t at Δv1 peak, s", "Δt, s", "e",
                                         "peak accel struck, g", "peak/average struck",
                                         "t_p, s"};
    for (size_t k = 0; k < 2; k++) {
        const cp_analysis *a = list[k];
        char *b = table(a, CP_UNITS_BOTH);
        char *si = table(a, CP_UNITS_SI);
        for (size_t i = 0; i < sizeof pairs / sizeof pairs[0]; i++) {
            char cb[NCOL][40], cs[NCOL][40];
            row_cells(b, pairs[i][0], cb);
            row_cells(si, pairs[i][0], cs);
            for (int j = 0; j < NCOL; j++)
                assert_string_equal(cb[j], cs[j]);
            const char *next = strchr(find_row(b, pairs[i][0]), '\n') + 1;
            if (strncmp(next + 2, pairs[i][1], strlen(pairs[i][1])) != 0)
                fail_msg("\"%s\" is not followed by \"%s\"", pairs[i][0], pairs[i][1]);
        }
        for (size_t i = 0; i < sizeof single / sizeof single[0]; i++) {
            const char *r = find_row(b, single[i]);
            assert_non_null(r);
            assert_null(find_row(r + 1, single[i]));
        }
        check_cell(b, "Δv1, mph", COL_NL, a->nonlinear.dv1 / MPH);
        check_cell(b, "Δv1, m/s", COL_NL, a->nonlinear.dv1);
        check_cell(b, "peak force, lbf", COL_NL, a->nonlinear.peak_force / LBF);
        check_cell(b, "peak force, kN", COL_NL, a->nonlinear.peak_force / 1e3);

        /* the text lines give SI with the US value in parentheses */
        check_after(b, "  linear A: ", "k_L = ", a->lin_a.k / 1e3);
        check_after(b, "  linear A: ", " kN/m (", a->lin_a.k / (LBF / FT));
        check_after(b, "  linear A: ", " kN·s/m (", a->lin_a.c / (LBF / FT));
        check_after(b, "  struck: ", " kg (", a->input.struck.mass / LB);
        check_after(b, "  striking: ", " kg (", a->input.striking.mass / LB);
        check_after(b, "  striking: ", " m/s (", a->input.striking.speed / MPH);
        free(b);
        free(si);
    }
}

/* SI through the new entry point is cp_output_table, byte for byte. */
static void si_unchanged(void **state)
{
    fixture *fx = *state;
    const cp_analysis *list[] = {&fx->base, &fx->braked};
    char *s[2];
    for (int k = 0; k < 2; k++) {
        FILE *f = tmpfile();
        assert_non_null(f);
        cp_error err;
        cp_status st = k ? cp_output_table_units(f, list, 2, CP_UNITS_SI, &err)
                         : cp_output_table(f, list, 2, &err);
        assert_int_equal(st, CP_OK);
        long n = ftell(f);
        rewind(f);
        s[k] = calloc(1, (size_t)n + 1);
        assert_non_null(s[k]);
        assert_int_equal(fread(s[k], 1, (size_t)n, f), (size_t)n);
        fclose(f);
    }
    assert_string_equal(s[0], s[1]);
    assert_non_null(strstr(s[0], "Δv1, m/s"));
    /* no US rows (the warnings' sentences may quote mph) */
    assert_null(find_row(s[0], "Δv1, mph"));
    assert_null(strstr(s[0], "lbf"));
    assert_null(strstr(s[0], "lb/ft"));
    free(s[0]);
    free(s[1]);
}

static void bad_units(void **state)
{
    fixture *fx = *state;
    const cp_analysis *one[] = {&fx->base};
    FILE *f = tmpfile();
    assert_non_null(f);
    cp_error err;
    assert_int_equal(cp_output_table_units(f, one, 1, (cp_output_units)7, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "units"));
    assert_int_equal(ftell(f), 0);
    fclose(f);

    f = fopen("/dev/full", "w");
    if (!f)
        skip();
    assert_int_equal(cp_output_table_units(f, one, 1, CP_UNITS_BOTH, &err), CP_ERR_IO);
    fclose(f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(us_table),
        cmocka_unit_test(us_braked),
        cmocka_unit_test(both_table),
        cmocka_unit_test(si_unchanged),
        cmocka_unit_test(bad_units),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
