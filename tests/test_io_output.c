/* test_io_output.c — JSON, CSV, table and fit output of real analyses.
 *
 * The expectations come from the analysis the test runs itself (cp_analyze)
 * and from jansson reading the JSON back: every documented key must be there
 * and equal the field it came from; the CSV must have one row per history
 * sample; the table must hold every row and the values formatted here. */
#include "support/testutil.h"

#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "crashpulse/analysis.h"
#include "crashpulse/caseio.h"
#include "crashpulse/output.h"

#define LB 0.45359237
#define GN 9.80665
#define FT 0.3048

typedef struct fixture {
    cp_solver *solver;
    cp_caseset cs;
    cp_analysis nobrake, braked;
} fixture;

static int setup(void **state)
{
    fixture *fx = calloc(1, sizeof *fx);
    if (!fx)
        return -1;
    cp_error err;
    char path[1024];
    snprintf(path, sizeof path, "%s/../templates/brach2003.ini", cp_test_dir());
    cp_analysis_init(&fx->nobrake);
    cp_analysis_init(&fx->braked);
    if (cp_caseset_load(&fx->cs, path, NULL, 0, &err) != CP_OK ||
        cp_solver_new(&fx->solver, &err) != CP_OK ||
        cp_analyze(fx->solver, cp_caseset_find(&fx->cs, "nobrake"), CP_SIM_HISTORY,
                   &fx->nobrake, &err) != CP_OK ||
        cp_analyze(fx->solver, cp_caseset_find(&fx->cs, "struck-braked"), CP_SIM_HISTORY,
                   &fx->braked, &err) != CP_OK) {
        fprintf(stderr, "setup: %s\n", err.msg);
        return -1;
    }
    *state = fx;
    return 0;
}

static int teardown(void **state)
{
    fixture *fx = *state;
    cp_analysis_free(&fx->nobrake);
    cp_analysis_free(&fx->braked);
    cp_solver_free(fx->solver);
    cp_caseset_free(&fx->cs);
    free(fx);
    return 0;
}

/* Everything written to a temporary file, as one malloc'd string. */
static char *slurp(FILE *f)
{
    long n = ftell(f);
    rewind(f);
    char *s = malloc((size_t)n + 1);
    if (!s)
        return NULL;
    size_t got = fread(s, 1, (size_t)n, f);
    s[got] = '\0';
    return s;
}

static json_t *get(json_t *o, const char *key)
{
    json_t *v = json_object_get(o, key);
    if (!v)
        fail_msg("JSON key \"%s\" missing", key);
    return v;
}

/* key present, a number, and exactly the value (17 digits round-trip). */
static void check_num(json_t *o, const char *key, double want)
{
    json_t *v = get(o, key);
    if (!isfinite(want)) {
        if (!json_is_null(v))
            fail_msg("\"%s\": expected null for a non-finite value", key);
        return;
    }
    if (!json_is_number(v))
        fail_msg("\"%s\" is not a number", key);
    if (json_number_value(v) != want)
        fail_msg("\"%s\" = %.17g, expected %.17g", key, json_number_value(v), want);
}

static void check_run(json_t *o, const cp_run *r)
{
    check_num(o, "dt", r->dt);
    check_num(o, "e", r->e);
    check_num(o, "v1_final", r->V1);
    check_num(o, "v2_final", r->V2);
    check_num(o, "dv1", r->dv1);
    check_num(o, "dv2", r->dv2);
    check_num(o, "impulse", r->impulse);
    check_num(o, "friction_impulse1", r->pf1);
    check_num(o, "friction_impulse2", r->pf2);
    check_num(o, "t_peak_compression", r->t_p);
    check_num(o, "max_crush", r->max_crush);
    check_num(o, "peak_force", r->peak_force);
    check_num(o, "t_peak_force", r->t_peak_force);
    check_num(o, "peak_accel1", r->peak_accel1);
    check_num(o, "t_peak_accel1", r->t_peak_accel1);
    check_num(o, "peak_accel2", r->peak_accel2);
    check_num(o, "t_peak_accel2", r->t_peak_accel2);
    check_num(o, "avg_accel1", r->avg_accel1);
    check_num(o, "avg_accel2", r->avg_accel2);
    check_num(o, "peak_to_average1", r->ratio1);
    check_num(o, "peak_to_average2", r->ratio2);
    check_num(o, "ke_lost", r->ke_lost);
    check_num(o, "friction_work", r->friction_work);
    check_num(o, "contact_dissipated", r->contact_dissipated);
    check_num(o, "elastic_stored", r->elastic_stored);
    const char *reason = json_string_value(get(o, "end_reason"));
    assert_non_null(reason);
    const char *want = r->end_reason == CP_END_FORCE ? "force"
                       : r->end_reason == CP_END_CRUSH ? "crush" : "rest";
    assert_string_equal(reason, want);
    assert_true(json_is_boolean(get(o, "second_impact")));
    assert_int_equal(json_is_true(get(o, "second_impact")), r->second_impact != 0);
    if (r->second_impact)
        check_num(o, "t_second_impact", r->t_second_impact);
    else
        assert_true(json_is_null(get(o, "t_second_impact")));
    json_t *ev = get(o, "events");
    assert_true(json_is_array(ev));
    assert_int_equal(json_array_size(ev), r->n_events);
    for (size_t i = 0; i < r->n_events; i++) {
        json_t *e = json_array_get(ev, i);
        check_num(e, "t", r->events[i].t);
        assert_int_equal(json_integer_value(get(e, "vehicle")), r->events[i].vehicle);
        assert_true(json_is_string(get(e, "kind")));
    }
}

static void check_linear(json_t *o, const cp_linear *l)
{
    check_num(o, "k", l->k);
    check_num(o, "c", l->c);
    check_num(o, "dt_target", l->dt_target);
    check_num(o, "e_target", l->e_target);
    check_num(o, "dt_nominal", l->dt_nominal);
    check_num(o, "e_nominal", l->e_nominal);
    check_num(o, "dt", l->run.dt);
    check_num(o, "e", l->run.e);
    check_num(o, "dv1", l->run.dv1);
    check_num(o, "dv2", l->run.dv2);
    check_num(o, "impulse", l->run.impulse);
    check_num(o, "friction_impulse1", l->run.pf1);
    check_num(o, "friction_impulse2", l->run.pf2);
    check_num(o, "peak_force", l->run.peak_force);
}

static void check_scenario(json_t *s, const cp_analysis *a)
{
    const cp_case *c = &a->input;
    assert_string_equal(json_string_value(get(s, "name")), c->name);
    assert_string_equal(json_string_value(get(s, "title")), c->title);
    json_t *in = get(s, "inputs");
    check_num(in, "g", c->g);
    const cp_vehicle *veh[2] = {&c->struck, &c->striking};
    const char *vk[2] = {"struck", "striking"};
    for (int i = 0; i < 2; i++) {
        json_t *v = get(in, vk[i]);
        assert_string_equal(json_string_value(get(v, "name")), veh[i]->name);
        check_num(v, "mass", veh[i]->mass);
        check_num(v, "speed", veh[i]->speed);
        check_num(v, "brake", veh[i]->brake);
    }
    json_t *ct = get(in, "contact");
    check_num(ct, "k", c->contact.k);
    check_num(ct, "cd", c->contact.cd);
    check_num(ct, "a", c->contact.a);
    check_num(ct, "b", c->contact.b);
    check_num(ct, "c", c->contact.c);
    check_num(ct, "d", c->contact.d);

    /* experiment: exactly the keys the case gives */
    json_t *x = get(s, "experiment");
    const struct { const char *k; cp_opt o; } xs[] = {
        {"v10", c->experiment.v10}, {"v20", c->experiment.v20}, {"dv1", c->experiment.dv1},
        {"dv2", c->experiment.dv2}, {"dt", c->experiment.dt}, {"e", c->experiment.e},
        {"pf", c->experiment.pf}};
    size_t given = 0;
    for (size_t i = 0; i < sizeof xs / sizeof xs[0]; i++) {
        if (xs[i].o.set) {
            given++;
            check_num(x, xs[i].k, xs[i].o.value);
        } else {
            assert_null(json_object_get(x, xs[i].k));
        }
    }
    assert_int_equal(json_object_size(x), given);
    json_t *p = get(s, "paper");
    if (c->published.peak_accel2_g.set)
        check_num(p, "peak_accel2", c->published.peak_accel2_g.value * c->g); /* SI */
    if (c->published.dt.set)
        check_num(p, "dt", c->published.dt.value);

    check_run(get(s, "nonlinear"), &a->nonlinear);
    if (a->have_lin_a)
        check_linear(get(s, "linear_a"), &a->lin_a);
    else
        assert_true(json_is_null(get(s, "linear_a")) && json_is_string(get(s, "linear_a_error")));
    if (a->have_lin_b) {
        check_linear(get(s, "linear_b"), &a->lin_b);
        assert_null(json_object_get(s, "linear_b_error"));
    } else {
        assert_true(json_is_null(get(s, "linear_b")));
        assert_string_equal(json_string_value(get(s, "linear_b_error")), a->lin_b_msg);
    }
    json_t *m = get(s, "momentum");
    check_num(m, "dt", a->momentum.dt);
    check_num(m, "e", a->momentum.e);
    check_num(m, "dv1", a->momentum.dv1);
    check_num(m, "dv2", a->momentum.dv2);
    check_num(m, "v1_final", a->momentum.V1);
    check_num(m, "v2_final", a->momentum.V2);
    check_num(m, "impulse", a->momentum.impulse);
    check_num(m, "friction_impulse1", a->momentum.pf1);
    check_num(m, "friction_impulse2", a->momentum.pf2);
    check_num(m, "e_effective", a->momentum.e_effective);
    assert_int_equal(json_is_true(get(m, "stopped1")), a->momentum.stopped1 != 0);
    assert_int_equal(json_is_true(get(m, "stopped2")), a->momentum.stopped2 != 0);
    assert_int_equal(json_is_true(get(m, "turned1")), a->momentum.turned1 != 0);
    assert_int_equal(json_is_true(get(m, "turned2")), a->momentum.turned2 != 0);
    assert_int_equal(json_is_null(get(m, "impulse_limit")),
                     a->momentum.limit == CP_MOMENTUM_LIMIT_NONE);
    /* which models' contacts outlasted sim.end */
    json_t *ext = get(s, "extended_models");
    assert_true(json_is_array(ext));
    int bits = 0;
    for (size_t i = 0; i < json_array_size(ext); i++) {
        const char *w = json_string_value(json_array_get(ext, i));
        assert_non_null(w);
        bits |= strcmp(w, "nonlinear") == 0  ? CP_EXTENDED_NONLINEAR
                : strcmp(w, "linear_a") == 0 ? CP_EXTENDED_LIN_A
                : strcmp(w, "linear_b") == 0 ? CP_EXTENDED_LIN_B
                                             : 1 << 8;
    }
    assert_int_equal(bits, a->extended);
    assert_int_equal(json_is_true(get(s, "extended_past_end")), a->extended != 0);
}

static void test_json(void **state)
{
    fixture *fx = *state;
    const cp_analysis *list[] = {&fx->nobrake, &fx->braked};
    FILE *f = tmpfile();
    assert_non_null(f);
    cp_error err;
    assert_int_equal(cp_output_json(f, list, 2, &err), CP_OK);
    char *text = slurp(f);
    fclose(f);
    assert_non_null(text);
    assert_null(strstr(text, "NaN"));
    json_error_t jerr;
    json_t *root = json_loads(text, 0, &jerr);
    if (!root)
        fail_msg("JSON does not parse: %s (line %d)", jerr.text, jerr.line);
    assert_string_equal(json_string_value(get(root, "crashpulse")), CP_VERSION);
    json_t *sc = get(root, "scenarios");
    assert_int_equal(json_array_size(sc), 2);
    check_scenario(json_array_get(sc, 0), &fx->nobrake);
    check_scenario(json_array_get(sc, 1), &fx->braked);
    /* The template's base case gives all seven experiment values. */
    assert_int_equal(json_object_size(get(json_array_get(sc, 0), "experiment")), 7);
    json_decref(root);
    free(text);
}

static size_t count_lines(const char *s)
{
    size_t n = 0;
    for (; *s; s++)
        n += *s == '\n';
    return n;
}

static void test_csv(void **state)
{
    fixture *fx = *state;
    const cp_history *h = &fx->nobrake.nonlinear.hist;
    assert_true(h->n > 10);
    const cp_analysis *one[] = {&fx->nobrake};
    FILE *f = tmpfile();
    cp_error err;
    assert_int_equal(cp_output_csv(f, one, 1, &err), CP_OK);
    char *text = slurp(f);
    fclose(f);
    const char *header =
        "t_s,x1_m,v1_m_s,a1_m_s2,x2_m,v2_m_s,a2_m_s2,delta_m,ddelta_m_s,force_N\n";
    assert_int_equal(strncmp(text, header, strlen(header)), 0);
    assert_int_equal(count_lines(text), h->n + 1);
    assert_null(strstr(text, ",-0,")); /* a zero is written without sign */
    assert_null(strstr(text, ",-0\n"));
    /* A row in the middle reads back to the history's values (9 digits). */
    size_t want_row = h->n / 2;
    const char *p = text;
    for (size_t i = 0; i < want_row + 1; i++)
        p = strchr(p, '\n') + 1;
    double v[10];
    int got = sscanf(p, "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &v[0], &v[1], &v[2], &v[3],
                     &v[4], &v[5], &v[6], &v[7], &v[8], &v[9]);
    assert_int_equal(got, 10);
    const double *cols[10] = {h->t, h->x1, h->v1, h->a1, h->x2, h->v2, h->a2, h->delta,
                              h->ddelta, h->force};
    for (int k = 0; k < 10; k++)
        assert_near(v[k], cols[k][want_row], 1e-8 * fabs(cols[k][want_row]) + 1e-300);
    free(text);

    /* Several scenarios: a leading scenario column, all rows of all runs. */
    const cp_analysis *two[] = {&fx->nobrake, &fx->braked};
    f = tmpfile();
    assert_int_equal(cp_output_csv(f, two, 2, &err), CP_OK);
    text = slurp(f);
    fclose(f);
    assert_int_equal(strncmp(text, "scenario,t_s,", 13), 0);
    assert_int_equal(count_lines(text), h->n + fx->braked.nonlinear.hist.n + 1);
    assert_non_null(strstr(text, "\nnobrake,"));
    assert_non_null(strstr(text, "\nstruck-braked,"));
    free(text);
}

static void test_table(void **state)
{
    fixture *fx = *state;
    const cp_analysis *list[] = {&fx->nobrake, &fx->braked};
    FILE *f = tmpfile();
    cp_error err;
    assert_int_equal(cp_output_table(f, list, 2, &err), CP_OK);
    char *text = slurp(f);
    fclose(f);
    const char *rows[] = {"v20, m/s", "Δv2, m/s", "v10, m/s", "Δv1, m/s", "Δt, s", "\n  e ",
                          "P_f, N·s", "P_f1", "P_f2", "peak accel struck, g",
                          "peak accel striking, g", "average accel struck, g",
                          "peak/average struck", "t_p, s", "max crush, m", "experiment",
                          "nonlinear", "linear A", "linear B", "impulse & momentum",
                          "nobrake \xe2\x80\x94 Test without braking", "struck-braked",
                          "Dodge Shadow", "Pontiac Bonneville"};
    for (size_t i = 0; i < sizeof rows / sizeof rows[0]; i++)
        if (!strstr(text, rows[i]))
            fail_msg("table lacks \"%s\":\n%s", rows[i], text);
    assert_null(strstr(text, "-0.000"));
    assert_null(strstr(text, "nan"));

    /* The nonlinear contact duration, rounded to milliseconds like the paper. */
    char want[64];
    snprintf(want, sizeof want, "%.3f", fx->nobrake.nonlinear.dt);
    const char *dtrow = strstr(text, "Δt, s");
    assert_non_null(dtrow);
    const char *eol = strchr(dtrow, '\n');
    char line[512];
    snprintf(line, sizeof line, "%.*s", (int)(eol - dtrow), dtrow);
    if (!strstr(line, want))
        fail_msg("Δt row \"%s\" lacks %s", line, want);
    snprintf(want, sizeof want, "%.3f", fx->nobrake.input.experiment.dt.value);
    assert_non_null(strstr(line, want));

    /* One line per event of the braked run. */
    const cp_run *r = &fx->braked.nonlinear;
    for (size_t i = 0; i < r->n_events; i++)
        if (!strstr(text, cp_event_str(r->events[i].kind)))
            fail_msg("table lacks event \"%s\"", cp_event_str(r->events[i].kind));
    /* The braked test gives no friction impulse: its experiment cell is a dash. */
    const char *braked = strstr(text, "struck-braked");
    const char *pfrow = strstr(braked, "P_f, N·s");
    assert_non_null(pfrow);
    eol = strchr(pfrow, '\n');
    snprintf(line, sizeof line, "%.*s", (int)(eol - pfrow), pfrow);
    assert_non_null(strstr(line, "\xe2\x80\x94"));
    free(text);
}

/* A linear curve whose law is overdamped has no Eq 2-3 half period: the
 * table says so in words ("no Δt" and why), never "Δt = — s". The case: a
 * braked sedan struck at 6 mph, where curve B needs a law that locks the
 * bumpers (README). */
static void test_table_overdamped_curve(void **state)
{
    fixture *fx = *state;
    static const char text[] =
        "[case]\nname = us-braked\n[struck]\nweight = 3200 lbs\nspeed = 0 mph\n"
        "brake = 0.6\n[striking]\nweight = 4100 lbs\nspeed = 6 mph\n[contact]\n"
        "k = 5000 lbs/ft\ncd = 2000 lbf-sec/ft^2\nd = 3\n";
    cp_caseset cs;
    cp_error err;
    assert_int_equal(cp_caseset_load_text(&cs, "us.ini", text, strlen(text), NULL, 0, NULL, &err),
                     CP_OK);
    cp_analysis a;
    cp_analysis_init(&a);
    assert_int_equal(cp_analyze(fx->solver, &cs.cases[0], 0, &a, &err), CP_OK);
    assert_true(a.have_lin_b);
    /* overdamped by Eq 2-3's own definition: zeta = c / (2 sqrt(k mbar)) >= 1 */
    double mbar = cp_case_mbar(&a.input);
    assert_true(a.lin_b.c / (2.0 * sqrt(a.lin_b.k * mbar)) >= 1.0);
    const cp_analysis *list[] = {&a};
    FILE *f = tmpfile();
    assert_int_equal(cp_output_table(f, list, 1, &err), CP_OK);
    char *out = slurp(f);
    fclose(f);
    const char *line = strstr(out, "  linear B: ");
    assert_non_null(line);
    const char *eol = strchr(line, '\n');
    char lb[1024];
    snprintf(lb, sizeof lb, "%.*s", (int)(eol - line), line);
    if (!strstr(lb, "Eq 2-3 give no Δt (the law is overdamped"))
        fail_msg("linear B line: %s", lb);
    assert_null(strstr(lb, "\xe2\x80\x94 s"));
    free(out);
    cp_analysis_free(&a);
    cp_caseset_free(&cs);
}

static void test_fit(void **state)
{
    (void)state;
    cp_case c;
    cp_case_default(&c);
    cp_fit fit = {.k = 73000.0, .cd = 96000.0, .dt = 0.186, .e = 0.228, .iterations = 7,
                  .simulations = 40};
    FILE *f = tmpfile();
    cp_error err;
    assert_int_equal(cp_output_fit_result(f, &c, 0.186, 0.228, &fit, 0, &err), CP_OK);
    char *text = slurp(f);
    fclose(f);
    char want[64];
    snprintf(want, sizeof want, "(%.0f lb/ft)", 73000.0 / (LB * GN / FT));
    assert_non_null(strstr(text, "73.0 kN/m"));
    assert_non_null(strstr(text, want));
    snprintf(want, sizeof want, "(%.0f lb·s/ft²)", 96000.0 / (LB * GN / (FT * FT)));
    assert_non_null(strstr(text, "96.0 kN·s/m²"));
    assert_non_null(strstr(text, want));
    assert_non_null(strstr(text, "iterations: 7"));
    free(text);

    f = tmpfile();
    assert_int_equal(cp_output_fit_result(f, &c, 0.186, 0.228, &fit, 1, &err), CP_OK);
    text = slurp(f);
    fclose(f);
    json_t *o = json_loads(text, 0, NULL);
    assert_non_null(o);
    check_num(o, "k", fit.k);
    check_num(o, "cd", fit.cd);
    check_num(o, "dt", fit.dt);
    check_num(o, "e", fit.e);
    check_num(o, "target_dt", 0.186);
    check_num(o, "target_e", 0.228);
    assert_int_equal(json_integer_value(get(o, "iterations")), 7);
    assert_int_equal(json_integer_value(get(o, "simulations")), 40);
    check_num(o, "a", c.contact.a);
    check_num(o, "b", c.contact.b);
    check_num(o, "c", c.contact.c);
    check_num(o, "d", c.contact.d);
    json_decref(o);
    free(text);

    /* Without targets they are null, never a made-up number. */
    f = tmpfile();
    assert_int_equal(cp_output_fit(f, &c, &fit, 1, &err), CP_OK);
    text = slurp(f);
    fclose(f);
    o = json_loads(text, 0, NULL);
    assert_true(json_is_null(get(o, "target_dt")));
    json_decref(o);
    free(text);

    /* b != 1: cd in SI with its own unit, no kN·s/m². */
    c.contact.b = 2.0;
    f = tmpfile();
    assert_int_equal(cp_output_fit_result(f, &c, 0.186, 0.228, &fit, 0, &err), CP_OK);
    text = slurp(f);
    fclose(f);
    assert_null(strstr(text, "kN·s/m²"));
    assert_non_null(strstr(text, "N·s^2/m^3"));
    free(text);
}

static void test_write_error(void **state)
{
    fixture *fx = *state;
    FILE *f = fopen("/dev/full", "w");
    if (!f)
        skip();
    const cp_analysis *one[] = {&fx->nobrake};
    cp_error err;
    assert_int_equal(cp_output_csv(f, one, 1, &err), CP_ERR_IO);
    fclose(f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_json),
        cmocka_unit_test(test_csv),
        cmocka_unit_test(test_table),
        cmocka_unit_test(test_table_overdamped_curve),
        cmocka_unit_test(test_fit),
        cmocka_unit_test(test_write_error),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
