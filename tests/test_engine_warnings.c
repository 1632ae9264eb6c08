/* test_engine_warnings.c — the warnings of an analysis (README "Warnings"):
 * each rule fires on a case built to trigger it and stays silent on the
 * paper's unbraked test. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "crashpulse/analysis.h"
#include "crashpulse/numfmt.h"
#include "support/enginetest.h"
#include "support/testutil.h"

/* The warning containing text, or NULL. */
static const char *find_warning(const cp_analysis *a, const char *text)
{
    for (size_t i = 0; i < a->n_warnings; i++)
        if (strstr(a->warnings[i], text))
            return a->warnings[i];
    return NULL;
}

static void analyze_ok(cp_solver *s, const cp_case *c, unsigned flags, cp_analysis *a)
{
    cp_error err;
    cp_analysis_init(a);
    if (cp_analyze(s, c, flags, a, &err) != CP_OK)
        fail_msg("cp_analyze: %s", err.msg);
}

static void paper_test_has_no_warning(void **state)
{
    cp_case c;
    cp_case_default(&c);
    cp_analysis a;
    analyze_ok(*state, &c, 0, &a);
    for (size_t i = 0; i < a.n_warnings; i++)
        print_message("unexpected warning: %s\n", a.warnings[i]);
    assert_int_equal(a.n_warnings, 0);
    assert_false(a.lin_a_implausible || a.lin_b_implausible || a.extended);
    cp_analysis_free(&a);
}

/* The struck car braked at 0.6 and struck at 6 mph: linear curves that
 * target the nonlinear run's long, nearly plastic pulse. A law whose peak
 * force is more than 5 times the nonlinear one is flagged (the factors
 * are recomputed here from the runs). */
static void braked_case_flags_peak_and_implausible_curve(void **state)
{
    cp_case c;
    cp_case_default(&c);
    c.struck.brake = 0.6;
    c.striking.speed = 6.0 * 1609.344 / 3600.0;
    c.sim.t_end = 1.0;
    cp_analysis a;
    analyze_ok(*state, &c, 0, &a);
    assert_non_null(find_warning(&a, "reached a speed change of"));
    for (int k = 0; k < 2; k++) {
        int have = k ? a.have_lin_b : a.have_lin_a;
        const cp_run *r = k ? &a.lin_b.run : &a.lin_a.run;
        if (!have)
            continue;
        double ff = r->peak_force / a.nonlinear.peak_force;
        double fx = r->max_crush / a.nonlinear.max_crush;
        int bad = ff > 5.0 || ff < 0.2 || fx > 5.0 || fx < 0.2;
        assert_int_equal(k ? a.lin_b_implausible : a.lin_a_implausible, bad);
        if (bad)
            assert_non_null(find_warning(&a, k ? "Linear curve B" : "Linear curve A"));
    }
    cp_analysis_free(&a);
}

/* A warning prints a value as the report's sentences do (the one number
 * formatter, numfmt.h, with the same decimals): the struck car's peak speed
 * change in m/s to 3 decimals and in mph to 2 (1 mph = 0.44704 m/s), its
 * time to 3 (once "%.3f", which rounds a time of 0.1455 s down where the
 * summary sentence rounds it up), and a mass as a whole number of kg, never
 * "5e+04 kg". */
static void warning_numbers_as_the_report_prints_them(void **state)
{
    cp_case c;
    cp_analysis a;
    const char *w;
    char v[48], mph[48], t[48], want[256];
    /* the paper's speed (a peak of about 0.21 m/s, 0.479 mph to three
     * digits) and 6 mph */
    for (int k = 0; k < 2; k++) {
        cp_case_default(&c);
        c.struck.brake = 0.6;
        if (k)
            c.striking.speed = 6.0 * 1609.344 / 3600.0;
        c.sim.t_end = 1.0;
        analyze_ok(*state, &c, 0, &a);
        w = find_warning(&a, "reached a speed change of");
        assert_non_null(w);
        const cp_run *r = &a.nonlinear;
        cp_format_fixed(r->dv1_peak, 3, 0, NULL, v, sizeof v);
        cp_format_fixed(r->dv1_peak / 0.44704, 2, 0, NULL, mph, sizeof mph);
        cp_format_fixed(r->t_dv1_peak, 3, 0, NULL, t, sizeof t);
        snprintf(want, sizeof want, "of %s m/s (%s mph) at t = %s s", v, mph, t);
        if (!strstr(w, want))
            fail_msg("warning \"%s\" lacks \"%s\"", w, want);
        cp_analysis_free(&a);
    }

    /* the rule itself at a tie: 0.1455 s is 0.146 s, as in the sentences */
    cp_format_fixed(0.1455, 3, 0, NULL, t, sizeof t);
    assert_string_equal(t, "0.146");

    cp_case_default(&c);
    c.struck.mass = 50000.0;
    analyze_ok(*state, &c, 0, &a);
    w = find_warning(&a, "struck car's mass");
    assert_non_null(w);
    snprintf(want, sizeof want, "50000 kg (%.0f lb)", 50000.0 / 0.45359237);
    if (!strstr(w, want))
        fail_msg("warning \"%s\" lacks \"%s\"", w, want);
    assert_null(strstr(w, "e+"));
    assert_non_null(strstr(w, "(300 kg to 40 t)"));
    cp_analysis_free(&a);
}

static void implausible_mass_and_speed(void **state)
{
    cp_case c;
    cp_case_default(&c);
    c.striking.mass = 2450.0 / 9.80665; /* 2450 lbf read as newtons: 250 kg */
    c.striking.speed = 5.0;             /* above the paper's 4.6 m/s */
    cp_analysis a;
    analyze_ok(*state, &c, 0, &a);
    assert_non_null(find_warning(&a, "striking car's mass"));
    assert_null(find_warning(&a, "struck car's mass"));
    assert_non_null(find_warning(&a, "closing speed"));
    cp_analysis_free(&a);
}

/* A contact longer than sim.end: the history reaches past the end of
 * contact and a warning says the run was continued. */
static void contact_past_end_is_followed(void **state)
{
    cp_case c;
    cp_case_default(&c);
    c.g = 9.81;
    c.struck.brake = 0.35; /* Table 1: dt about 0.44 s */
    c.sim.t_end = 0.3;
    cp_analysis a;
    analyze_ok(*state, &c, CP_SIM_HISTORY, &a);
    assert_true(a.nonlinear.dt > 0.3);
    assert_true(a.extended);
    assert_non_null(find_warning(&a, "longer than the case's end time"));
    const cp_history *h = &a.nonlinear.hist;
    assert_true(h->n > 0 && h->t[h->n - 1] >= a.nonlinear.dt);
    assert_rel(a.input.sim.t_end, 0.3, 0.0); /* the case as given */
    cp_analysis_free(&a);
}

/* With sim.end = 0.1 s the braked case's linear curve A, simulated, lasts
 * longer than the nonlinear contact (with braking its pulse outruns the
 * Eq 2-3 target): the flag names it, the warning says its duration, and its
 * history (and the nonlinear one with it) reaches past its end of contact,
 * so that a figure can show it. */
static void linear_contact_past_end_is_followed(void **state)
{
    cp_case c;
    cp_case_default(&c);
    c.g = 9.81;
    c.struck.brake = 0.35;
    c.sim.t_end = 0.1;
    cp_analysis a;
    analyze_ok(*state, &c, CP_SIM_HISTORY, &a);
    assert_true(a.have_lin_a);
    const cp_run *la = &a.lin_a.run, *nl = &a.nonlinear;
    assert_true(la->dt > nl->dt); /* the case this test is about */
    assert_true(a.extended & CP_EXTENDED_NONLINEAR);
    assert_true(a.extended & CP_EXTENDED_LIN_A);
    const char *w = find_warning(&a, "longer than the case's end time");
    assert_non_null(w);
    assert_non_null(strstr(w, "(linear curve A)"));
    assert_non_null(strstr(w, "(nonlinear)"));
    char d[64];
    snprintf(d, sizeof d, "%.3f s (linear curve A)", la->dt);
    assert_non_null(strstr(w, d));
    assert_true(la->hist.n > 1 && la->hist.t[la->hist.n - 1] >= la->dt);
    assert_true(nl->hist.t[nl->hist.n - 1] >= la->dt);
    /* the laws are the ones found: Eq 2-3 of k_L, c_L give the target */
    assert_rel(a.lin_a.dt_nominal, nl->dt, 1e-6);
    cp_analysis_free(&a);
}

static void fit_target_range(void **state)
{
    (void)state;
    char buf[CP_WARNING_MAX];
    assert_int_equal(cp_fit_target_warning(0.186, 0.228, buf, sizeof buf), 0);
    assert_string_equal(buf, "");
    assert_int_equal(cp_fit_target_warning(0.5, 0.228, buf, sizeof buf), 1);
    assert_non_null(strstr(buf, "outside the range"));
    assert_int_equal(cp_fit_target_warning(0.186, 0.9, buf, sizeof buf), 1);
}

/* Pulse shape D (b = 0.25, Table 2) with both cars braked at 0.35: after
 * separation the cars stop and the bumpers meet again, a renewed contact
 * that costs the integrator many steps. With a step budget that covers the
 * contact and little more, the run keeps the contact's results, ends its
 * histories where the budget ran out and says so. The reference is the
 * same case followed only to just past its end of contact. */
static void motion_cut_after_contact_keeps_results(void **state)
{
    cp_case c;
    cp_case_default(&c);
    c.contact.b = 0.25;
    c.contact.k = 81.7e3;
    c.contact.cd = 95.8e3;
    c.struck.brake = 0.35;
    c.striking.brake = 0.35;
    c.sim.t_end = 0.15; /* contact ends near 0.13 s */
    cp_analysis ref;
    analyze_ok(*state, &c, CP_SIM_HISTORY, &ref);
    assert_true(ref.nonlinear.t_cut == 0.0);
    assert_true(ref.nonlinear.dt < 0.15);
    c.sim.t_end = 1.0;
    c.sim.max_steps = ref.nonlinear.steps + 100;
    cp_analysis a;
    analyze_ok(*state, &c, CP_SIM_HISTORY, &a);
    const cp_run *r = &a.nonlinear, *q = &ref.nonlinear;
    assert_true(r->t_cut > r->dt && r->t_cut < 1.0);
    assert_non_null(find_warning(&a, "the motion could be followed only to t ="));
    assert_non_null(find_warning(&a, "more than sim.max_steps"));
    assert_true(r->hist.n > 0 && r->hist.t[r->hist.n - 1] <= r->t_cut);
    const double got[] = {r->dt, r->e, r->dv1, r->dv2, r->dv1_peak, r->impulse, r->pf1, r->pf2};
    const double want[] = {q->dt, q->e, q->dv1, q->dv2, q->dv1_peak, q->impulse, q->pf1, q->pf2};
    for (size_t i = 0; i < sizeof got / sizeof got[0]; i++)
        assert_true(fabs(got[i] - want[i]) <= 1e-9 * fmax(1.0, fabs(want[i])));
    cp_analysis_free(&a);
    cp_analysis_free(&ref);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(paper_test_has_no_warning),
        cmocka_unit_test(braked_case_flags_peak_and_implausible_curve),
        cmocka_unit_test(implausible_mass_and_speed),
        cmocka_unit_test(contact_past_end_is_followed),
        cmocka_unit_test(warning_numbers_as_the_report_prints_them),
        cmocka_unit_test(linear_contact_past_end_is_followed),
        cmocka_unit_test(fit_target_range),
        cmocka_unit_test(motion_cut_after_contact_keeps_results),
    };
    return cmocka_run_group_tests_name("engine_warnings", tests, cp_test_solver_setup,
                                       cp_test_solver_teardown);
}
