/* test_io_caseio.c — case files: a good one (units, weights resolved with the
 * final g, comments, continuation lines), scenario inheritance, command-line
 * overrides, every kind of bad file (message names file:line, the key, the
 * suggestion), and templates/brach2003.ini against the paper's published
 * values in tests/data/paper-values.json.
 *
 * Expected line numbers are found by searching the data file for the line
 * in question, and expected values are computed here from the unit
 * definitions (lb = 0.45359237 kg, ft = 0.3048 m, lbf = lb x 9.80665 m/s^2,
 * mph = 0.44704 m/s). */
#include "support/testutil.h"

#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "crashpulse/caseio.h"

#define LB 0.45359237
#define GN 9.80665
#define FT 0.3048
#define MPH 0.44704

static void data_path(char *buf, size_t n, const char *name)
{
    snprintf(buf, n, "%s/data/cases/%s", cp_test_dir(), name);
}

/* 1-based number of the first line of path containing needle, or -1. */
static int line_of(const char *path, const char *needle)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return -1;
    char line[1024];
    int n = 0, found = -1;
    while (fgets(line, sizeof line, f)) {
        n++;
        if (strstr(line, needle)) {
            found = n;
            break;
        }
    }
    fclose(f);
    return found;
}

static void load_ok(cp_caseset *cs, const char *path, const char *const *sets, size_t n)
{
    cp_error err;
    cp_error_clear(&err);
    if (cp_caseset_load(cs, path, sets, n, &err) != CP_OK)
        fail_msg("loading %s: %s", path ? path : "(default)", err.msg);
}

/* ---- the good file ---------------------------------------------------------- */

static void test_good_base(void **state)
{
    (void)state;
    char path[1024];
    data_path(path, sizeof path, "good.ini");
    cp_caseset cs;
    load_ok(&cs, path, NULL, 0);
    assert_int_equal(cs.n, 4);
    assert_string_equal(cs.source, path);
    const cp_case *c = &cs.cases[0];
    assert_string_equal(c->name, "test");
    assert_string_equal(c->title, "Good case");
    assert_string_equal(c->notes, "first line\nsecond line");
    assert_rel(c->g, 9.81, 0.0);
    assert_string_equal(c->struck.name, "Car One");
    assert_rel(c->struck.mass, 12600.0 / 9.81, 1e-15); /* weight / the file's g */
    assert_rel(c->struck.speed, 0.5, 0.0);            /* indented key line */
    assert_rel(c->struck.brake, 0.1, 0.0);
    assert_string_equal(c->striking.name, "Car Two");
    assert_rel(c->striking.mass, 3610 * LB, 1e-15);
    assert_rel(c->striking.speed, 2.41 * MPH, 1e-15);
    assert_rel(c->contact.k, 5000 * LB * GN / FT, 1e-15);
    assert_rel(c->contact.cd, 2000 * LB * GN / (FT * FT), 1e-15);
    assert_rel(c->contact.d, 3.0, 0.0);
    assert_true(c->experiment.dt.set);
    assert_rel(c->experiment.dt.value, 0.186, 1e-15);
    assert_true(c->experiment.e.set); /* "; inline comment" removed */
    assert_rel(c->experiment.e.value, 0.228, 0.0);
    assert_true(c->experiment.dv1.set); /* "# inline comment" removed */
    assert_rel(c->experiment.dv1.value, 0.76, 0.0);
    assert_false(c->experiment.dv2.set);
    assert_false(c->experiment.pf.set);
    assert_true(c->published.peak_accel2_g.set);
    assert_rel(c->published.peak_accel2_g.value, -0.5, 1e-15);
    assert_rel(c->published.impulse.value, 213 * LB * GN, 1e-15);
    assert_rel(c->sim.t_end, 0.8, 0.0);
    assert_rel(c->sim.sample, 1e-3, 1e-15);
    assert_int_equal(c->sim.integrator, CP_INTEGRATOR_RKG);
    assert_rel(c->sim.rkg_step, 1e-4, 1e-15);
    assert_int_equal(c->sim.max_steps, 50000);
    assert_false(c->linear_dt.set);
    cp_caseset_free(&cs);
    assert_int_equal(cs.n, 0);
}

static void test_scenarios(void **state)
{
    (void)state;
    char path[1024];
    data_path(path, sizeof path, "good.ini");
    cp_caseset cs;
    load_ok(&cs, path, NULL, 0);
    const cp_case *base = cp_caseset_find(&cs, "test");
    const cp_case *moon = cp_caseset_find(&cs, "moon");
    const cp_case *inh = cp_caseset_find(&cs, "inherits");
    const cp_case *quiet = cp_caseset_find(&cs, "quiet");
    assert_ptr_equal(base, &cs.cases[0]);
    assert_ptr_equal(moon, &cs.cases[1]); /* file order */
    assert_ptr_equal(inh, &cs.cases[2]);
    assert_ptr_equal(quiet, &cs.cases[3]);
    assert_null(cp_caseset_find(&cs, "nope"));

    /* moon: its own g converts the base's weight, set before g in the file. */
    assert_string_equal(moon->title, "Low gravity");
    assert_rel(moon->g, 1.62, 0.0);
    assert_rel(moon->struck.mass, 12600.0 / 1.62, 1e-15);
    assert_rel(moon->struck.brake, 0.35, 0.0);
    assert_rel(moon->striking.mass, 3610 * LB, 1e-15); /* inherited */
    assert_rel(moon->contact.k, base->contact.k, 0.0);
    assert_int_equal(moon->sim.integrator, CP_INTEGRATOR_RKG);
    /* The base test's measurements and published values stay with it. */
    assert_false(moon->experiment.dt.set);
    assert_false(moon->experiment.e.set);
    assert_false(moon->published.peak_accel2_g.set);
    assert_string_equal(moon->notes, "");

    /* inherits: takes experiment and paper, overrides one value. */
    assert_rel(inh->striking.speed, 3.0 / 3.6, 1e-15);
    assert_true(inh->experiment.dt.set);
    assert_rel(inh->experiment.dt.value, 0.186, 1e-15);
    assert_rel(inh->experiment.e.value, 0.3, 0.0);
    assert_true(inh->published.peak_accel2_g.set);
    assert_rel(inh->struck.mass, 12600.0 / 9.81, 1e-15);

    /* quiet: an empty section still makes a scenario, equal to the base
     * physics, with no title. */
    assert_string_equal(quiet->title, "");
    assert_rel(quiet->struck.mass, base->struck.mass, 0.0);
    assert_rel(quiet->striking.speed, base->striking.speed, 0.0);
    assert_false(quiet->experiment.dt.set);
    cp_caseset_free(&cs);
}

static void test_overrides(void **state)
{
    (void)state;
    char path[1024];
    data_path(path, sizeof path, "good.ini");
    const char *sets[] = {"g=9.7", "moon:struck.brake = 0.5", "experiment.pf=10 N*s",
                          "test:striking.speed=4 km/h", "struck.name=Other"};
    cp_caseset cs;
    load_ok(&cs, path, sets, 5);
    for (size_t i = 0; i < cs.n; i++) {
        const cp_case *c = &cs.cases[i];
        /* The command line's g wins everywhere and converts every weight. */
        assert_rel(c->g, 9.7, 0.0);
        assert_rel(c->struck.mass, 12600.0 / 9.7, 1e-15);
        assert_true(c->experiment.pf.set);
        assert_rel(c->experiment.pf.value, 10.0, 0.0);
        assert_string_equal(c->struck.name, "Other");
    }
    assert_rel(cp_caseset_find(&cs, "moon")->struck.brake, 0.5, 0.0);
    assert_rel(cp_caseset_find(&cs, "quiet")->struck.brake, 0.1, 0.0);
    assert_rel(cp_caseset_find(&cs, "test")->striking.speed, 4.0 / 3.6, 1e-15);
    assert_rel(cp_caseset_find(&cs, "quiet")->striking.speed, 2.41 * MPH, 1e-15);
    cp_caseset_free(&cs);

    cp_error err;
    const char *bad1[] = {"struck.brak=1"};
    assert_int_equal(cp_caseset_load(&cs, path, bad1, 1, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "--set 'struck.brak=1'"));
    assert_non_null(strstr(err.msg, "did you mean 'struck.brake'?"));
    assert_int_equal(cs.n, 0);
    assert_null(cs.cases);
    const char *bad2[] = {"mars:g=3.7"};
    assert_int_equal(cp_caseset_load(&cs, path, bad2, 1, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "no case named 'mars'"));
    assert_non_null(strstr(err.msg, "moon"));
    const char *bad3[] = {"contact.k"};
    assert_int_equal(cp_caseset_load(&cs, path, bad3, 1, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "expected section.key=value"));
    const char *bad4[] = {"striking.speed=fast"};
    assert_int_equal(cp_caseset_load(&cs, path, bad4, 1, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "--set 'striking.speed=fast'"));
    assert_non_null(strstr(err.msg, "expected a number"));
    const char *bad5[] = {"case.name=x"};
    assert_int_equal(cp_caseset_load(&cs, path, bad5, 1, &err), CP_ERR_INPUT);
    /* g = 0 cannot turn the file's weight into a mass. */
    const char *bad7[] = {"g=0"};
    assert_int_equal(cp_caseset_load(&cs, path, bad7, 1, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "struck.weight"));
    assert_non_null(strstr(err.msg, "gravity"));
    /* An override can make a case invalid: validation names the case. */
    const char *bad6[] = {"quiet:struck.speed=3 m/s"};
    assert_int_equal(cp_caseset_load(&cs, path, bad6, 1, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "scenario 'quiet'"));
    assert_non_null(strstr(err.msg, "striking.speed"));
}

static void test_default(void **state)
{
    (void)state;
    cp_caseset cs;
    load_ok(&cs, NULL, NULL, 0);
    assert_int_equal(cs.n, 1);
    cp_case d;
    cp_case_default(&d);
    const cp_case *c = &cs.cases[0];
    assert_string_equal(c->name, "base");
    assert_string_equal(cs.source, "(built-in default)");
    assert_rel(c->struck.mass, d.struck.mass, 0.0);
    assert_rel(c->striking.mass, d.striking.mass, 0.0);
    assert_rel(c->striking.speed, d.striking.speed, 0.0);
    assert_rel(c->contact.k, d.contact.k, 0.0);
    assert_rel(c->contact.cd, d.contact.cd, 0.0);
    assert_rel(c->contact.d, d.contact.d, 0.0);
    assert_rel(c->sim.t_end, d.sim.t_end, 0.0);
    assert_string_equal(c->title, d.title);
    cp_caseset_free(&cs);

    const char *sets[] = {"struck.brake=0.35", "base:striking.weight=16.1 kN", "g = 9.81"};
    load_ok(&cs, NULL, sets, 3);
    assert_rel(cs.cases[0].struck.brake, 0.35, 0.0);
    assert_rel(cs.cases[0].striking.mass, 16100.0 / 9.81, 1e-15);
    cp_caseset_free(&cs);
}

static void test_case_set(void **state)
{
    (void)state;
    cp_case c;
    cp_case_default(&c);
    cp_error err;
    assert_int_equal(cp_case_set(&c, "contact.k", "5000 lb/ft", &err), CP_OK);
    assert_rel(c.contact.k, 5000 * LB * GN / FT, 1e-15);
    assert_int_equal(cp_case_set(&c, "g", "1 g", &err), CP_OK);
    assert_rel(c.g, GN, 0.0);
    assert_int_equal(cp_case_set(&c, "struck.weight", "2837 lbf", &err), CP_OK);
    assert_rel(c.struck.mass, 2837 * LB, 1e-15); /* lbf / g_n with g = g_n */
    assert_int_equal(cp_case_set(&c, "sim.integrator", "rkg", &err), CP_OK);
    assert_int_equal(c.sim.integrator, CP_INTEGRATOR_RKG);
    assert_int_equal(cp_case_set(&c, "sim.integrator", "euler", &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "expected arkode or rkg"));
    assert_int_equal(cp_case_set(&c, "sim.max_steps", "1.5", &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "sim.max_steps"));
    assert_int_equal(cp_case_set(&c, "strikng.speed", "1", &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "did you mean 'striking.speed'?"));
    assert_int_equal(cp_case_set(&c, "experiment.dt", "inf", &err), CP_ERR_INPUT);
    assert_false(c.experiment.dt.set);
    assert_int_equal(cp_case_set(&c, "experiment.dt", "0.2 s", &err), CP_OK);
    assert_true(c.experiment.dt.set);
    assert_rel(c.experiment.dt.value, 0.2, 0.0);
}

/* ---- bad files ------------------------------------------------------------- */

typedef struct bad_file {
    const char *file;
    const char *line_needle; /* NULL: the message has no line */
    const char *want[3];
} bad_file;

static void test_bad_files(void **state)
{
    (void)state;
    const bad_file cases[] = {
        {"bad-unknown-key.ini", "brak =", {"struck.brak", "did you mean 'brake'?", "unknown key"}},
        {"bad-unknown-section.ini", "[contakt]", {"unknown section [contakt]", "did you mean 'contact'?", NULL}},
        {"bad-malformed.ini", "end 0.6", {"malformed line", "\"end 0.6\"", NULL}},
        {"bad-dup-scenario.ini", "[scenario a]\n[", {"duplicate scenario 'a'", NULL, NULL}},
        {"bad-unit.ini", "furlongs", {"striking.speed", "unknown unit 'furlongs'", NULL}},
        {"bad-dimension.ini", "3 m/s",
         {"striking.mass", "expected a mass (kg, lb) or weight (N, kN, lbf)", "found a speed m/s"}},
        {"bad-nan.ini", "= nan", {"contact.cd", "finite", NULL}},
        {"bad-validate.ini", NULL, {"scenario 'slow'", "striking.speed", "faster"}},
        {"bad-missing.ini", NULL, {"striking.mass is missing", NULL, NULL}},
        {"bad-dup-key.ini", "brake = 0.2", {"struck.brake", "duplicate key", NULL}},
        {"bad-mass-weight.ini", "weight =", {"struck.weight", "one of mass or weight", NULL}},
        {"bad-exponent-unit.ini", "k = 73 kN/m", {"contact.k", "a = 1.5", "bare SI"}},
        {"bad-toplevel.ini", "k = 73000", {"belongs under [contact]", NULL, NULL}},
        {"bad-weight-unit.ini", "weight = 1637 kg", {"striking.weight", "expected a force", "found a mass kg"}},
        {"bad-scenario-key.ini", "struck.brak", {"[scenario x]", "did you mean 'struck.brake'?", NULL}},
        {"bad-inherit.ini", "experimnt", {"did you mean 'experiment'?", NULL, NULL}},
        {"bad-long-line.ini", "title = xxx", {"line too long", NULL, NULL}},
        {"bad-junk.ini", "fast", {"striking.speed", "unexpected text 'fast'", NULL}},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char path[1024], where[1100];
        data_path(path, sizeof path, cases[i].file);
        cp_caseset cs;
        cp_error err;
        cp_error_clear(&err);
        cp_status st = cp_caseset_load(&cs, path, NULL, 0, &err);
        if (st != CP_ERR_INPUT)
            fail_msg("%s: expected an input error, got %d (%s)", cases[i].file, (int)st, err.msg);
        assert_int_equal(cs.n, 0);
        if (cases[i].line_needle) {
            int line;
            const char *nl = strchr(cases[i].line_needle, '\n');
            if (nl) { /* the second occurrence of the text before '\n' */
                char first[64];
                snprintf(first, sizeof first, "%.*s", (int)(nl - cases[i].line_needle),
                         cases[i].line_needle);
                int l1 = line_of(path, first);
                FILE *f = fopen(path, "r");
                char buf[512];
                int n = 0;
                line = -1;
                while (f && fgets(buf, sizeof buf, f))
                    if (++n > l1 && strstr(buf, first)) {
                        line = n;
                        break;
                    }
                if (f)
                    fclose(f);
            } else {
                line = line_of(path, cases[i].line_needle);
            }
            assert_true(line > 0);
            snprintf(where, sizeof where, "%s:%d: ", path, line);
        } else {
            snprintf(where, sizeof where, "%s", path);
        }
        if (strncmp(err.msg, where, strlen(where)) != 0)
            fail_msg("%s: message \"%s\" does not start with \"%s\"", cases[i].file, err.msg,
                     where);
        for (int k = 0; k < 3 && cases[i].want[k]; k++)
            if (!strstr(err.msg, cases[i].want[k]))
                fail_msg("%s: message \"%s\" lacks \"%s\"", cases[i].file, err.msg,
                         cases[i].want[k]);
    }
}

static void test_missing_file(void **state)
{
    (void)state;
    char path[1024];
    data_path(path, sizeof path, "no-such-file.ini");
    cp_caseset cs;
    cp_error err;
    assert_int_equal(cp_caseset_load(&cs, path, NULL, 0, &err), CP_ERR_IO);
    assert_non_null(strstr(err.msg, path));
    assert_int_equal(cs.n, 0);
}

/* ---- the paper's scenario set ------------------------------------------------ */

static double jnum(json_t *root, const char *p1, const char *p2, const char *p3, int idx)
{
    json_t *v = json_object_get(root, p1);
    if (v && p2)
        v = json_object_get(v, p2);
    if (v && p3)
        v = json_object_get(v, p3);
    if (v && idx >= 0)
        v = json_array_get(v, (size_t)idx);
    if (!v || !json_is_number(v))
        fail_msg("paper-values.json: %s.%s.%s[%d] missing", p1, p2 ? p2 : "", p3 ? p3 : "", idx);
    return json_number_value(v);
}

static void assert_opt(cp_opt o, double want, const char *what)
{
    if (!o.set)
        fail_msg("%s is not set", what);
    assert_rel(o.value, want, 1e-12);
}

static void test_template(void **state)
{
    (void)state;
    char path[1024], jpath[1024];
    snprintf(path, sizeof path, "%s/../templates/brach2003.ini", cp_test_dir());
    snprintf(jpath, sizeof jpath, "%s/data/paper-values.json", cp_test_dir());
    json_error_t jerr;
    json_t *pv = json_load_file(jpath, 0, &jerr);
    if (!pv)
        fail_msg("%s: %s", jpath, jerr.text);
    cp_caseset cs;
    load_ok(&cs, path, NULL, 0);

    const char *names[] = {"nobrake", "struck-braked", "struck-braked-f050", "striking-braked",
                           "shape-A", "shape-B", "shape-C", "shape-D"};
    assert_int_equal(cs.n, sizeof names / sizeof names[0]);
    for (size_t i = 0; i < cs.n; i++) {
        assert_string_equal(cs.cases[i].name, names[i]);
        assert_true(cs.cases[i].title[0] != '\0');
        assert_string_equal(cs.cases[i].struck.name, "Dodge Shadow");
        assert_string_equal(cs.cases[i].striking.name, "Pontiac Bonneville");
        assert_rel(cs.cases[i].struck.mass, jnum(pv, "vehicles", "struck", "mass_kg", -1), 0.0);
        assert_rel(cs.cases[i].striking.mass, jnum(pv, "vehicles", "striking", "mass_kg", -1), 0.0);
        assert_rel(cs.cases[i].striking.speed, jnum(pv, "vehicles", "striking", "speed_m_s", -1), 0.0);
        assert_rel(cs.cases[i].struck.speed, 0.0, 0.0);
        assert_true(cs.cases[i].sim.t_end >= 0.6);
    }

    const cp_case *b = &cs.cases[0];
    assert_rel(b->contact.k, jnum(pv, "contact_basic", "k_N_per_m", NULL, -1), 1e-12);
    assert_rel(b->contact.cd, jnum(pv, "contact_basic", "cd_N_s_per_m2", NULL, -1), 1e-12);
    assert_rel(b->contact.a, jnum(pv, "contact_basic", "a", NULL, -1), 0.0);
    assert_rel(b->contact.b, jnum(pv, "contact_basic", "b", NULL, -1), 0.0);
    assert_rel(b->contact.c, jnum(pv, "contact_basic", "c", NULL, -1), 0.0);
    assert_rel(b->contact.d, jnum(pv, "contact_basic", "d", NULL, -1), 0.0);
    assert_rel(b->struck.brake, 0.0, 0.0);
    assert_rel(b->striking.brake, 0.0, 0.0);

    /* Table 1, no braking: [0] experiment, [1] simulation, [2] impulse & momentum. */
    const char *t = "table1", *nb = "no_braking";
    assert_opt(b->experiment.v20, jnum(pv, t, nb, "v20_m_s", 0), "experiment.v20");
    assert_opt(b->experiment.dv2, jnum(pv, t, nb, "dv2_m_s", 0), "experiment.dv2");
    assert_opt(b->experiment.v10, jnum(pv, t, nb, "v10_m_s", 0), "experiment.v10");
    assert_opt(b->experiment.dv1, jnum(pv, t, nb, "dv1_m_s", 0), "experiment.dv1");
    assert_opt(b->experiment.dt, jnum(pv, t, nb, "dt_s", 0), "experiment.dt");
    assert_opt(b->experiment.e, jnum(pv, t, nb, "e", 0), "experiment.e");
    assert_opt(b->experiment.pf, jnum(pv, t, nb, "Pf_N_s", 0), "experiment.pf");
    assert_opt(b->published.dt, jnum(pv, t, nb, "dt_s", 1), "paper.dt");
    assert_opt(b->published.e, jnum(pv, t, nb, "e", 1), "paper.e");
    assert_opt(b->published.dv1, jnum(pv, t, nb, "dv1_m_s", 1), "paper.dv1");
    assert_opt(b->published.dv2, jnum(pv, t, nb, "dv2_m_s", 1), "paper.dv2");
    assert_opt(b->published.pf, jnum(pv, t, nb, "Pf_N_s", 1), "paper.pf");
    assert_opt(b->published.mom_dt, jnum(pv, t, nb, "dt_s", 2), "paper.momentum_dt");
    assert_opt(b->published.mom_e, jnum(pv, t, nb, "e", 2), "paper.momentum_e");
    assert_opt(b->published.mom_dv1, jnum(pv, t, nb, "dv1_m_s", 2), "paper.momentum_dv1");
    assert_opt(b->published.mom_dv2, jnum(pv, t, nb, "dv2_m_s", 2), "paper.momentum_dv2");
    assert_opt(b->published.mom_pf, jnum(pv, t, nb, "Pf_N_s", 2), "paper.momentum_pf");
    assert_opt(b->published.impulse,
               jnum(pv, "contact_basic", "text_says", "simulated_impulse_N_s", -1), "paper.impulse");
    assert_opt(b->published.peak_accel2_g,
               jnum(pv, "contact_basic", "text_says", "striking_peak_accel_g", -1),
               "paper.peak_accel2");
    assert_false(b->published.peak_accel1_g.set);
    /* Fig 7 */
    assert_opt(b->linear_dt, jnum(pv, "figures", "fig7_linear_A", "target_dt_s", -1), "linear.dt");
    assert_opt(b->linear_e, jnum(pv, "figures", "fig7_linear_A", "target_e", -1), "linear.e");
    assert_opt(b->published.lin_b_dt_nominal,
               jnum(pv, "figures", "fig7_linear_B", "paper_eq23_dt_s", -1), "paper.linear_b_dt_nominal");
    assert_opt(b->published.lin_b_e_nominal,
               jnum(pv, "figures", "fig7_linear_B", "paper_eq23_e", -1), "paper.linear_b_e_nominal");
    assert_false(b->momentum_dt.set); /* from the nonlinear run, as in Table 1 */

    /* Table 1, struck car braked. */
    const cp_case *sb = cp_caseset_find(&cs, "struck-braked");
    const char *bk = "struck_braked_f035";
    assert_rel(sb->struck.brake, jnum(pv, t, bk, "struck_brake_f", -1), 0.0);
    assert_rel(sb->striking.brake, 0.0, 0.0);
    assert_opt(sb->experiment.v20, jnum(pv, t, bk, "v20_m_s", 0), "experiment.v20");
    assert_opt(sb->experiment.dv2, jnum(pv, t, bk, "dv2_m_s", 0), "experiment.dv2");
    assert_opt(sb->experiment.v10, jnum(pv, t, bk, "v10_m_s", 0), "experiment.v10");
    assert_opt(sb->experiment.dv1, jnum(pv, t, bk, "dv1_m_s", 0), "experiment.dv1");
    assert_opt(sb->experiment.dt, jnum(pv, t, bk, "dt_s", 0), "experiment.dt");
    assert_opt(sb->experiment.e, jnum(pv, t, bk, "e", 0), "experiment.e");
    assert_false(sb->experiment.pf.set); /* the paper prints "-" */
    assert_opt(sb->published.dt, jnum(pv, t, bk, "dt_s", 1), "paper.dt");
    assert_opt(sb->published.e, jnum(pv, t, bk, "e", 1), "paper.e");
    assert_opt(sb->published.dv1, jnum(pv, t, bk, "dv1_m_s", 1), "paper.dv1");
    assert_opt(sb->published.dv2, jnum(pv, t, bk, "dv2_m_s", 1), "paper.dv2");
    assert_opt(sb->published.pf, jnum(pv, t, bk, "Pf_N_s", 1), "paper.pf");
    assert_opt(sb->published.mom_dt, jnum(pv, t, bk, "dt_s", 2), "paper.momentum_dt");
    assert_opt(sb->published.mom_e, jnum(pv, t, bk, "e", 2), "paper.momentum_e");
    assert_opt(sb->published.mom_dv1, jnum(pv, t, bk, "dv1_m_s", 2), "paper.momentum_dv1");
    assert_opt(sb->published.mom_dv2, jnum(pv, t, bk, "dv2_m_s", 2), "paper.momentum_dv2");
    assert_opt(sb->published.mom_pf, jnum(pv, t, bk, "Pf_N_s", 2), "paper.momentum_pf");
    assert_rel(sb->contact.k, b->contact.k, 0.0);
    assert_false(sb->linear_dt.set); /* the base test's targets stay with it */
    assert_false(sb->published.impulse.set);

    const cp_case *f5 = cp_caseset_find(&cs, "struck-braked-f050");
    assert_rel(f5->struck.brake, 0.50, 0.0);
    assert_opt(f5->published.dt, jnum(pv, "figures", "fig9_struck_braked_f050", "dt_s", -1), "paper.dt");
    assert_opt(f5->published.e, jnum(pv, "figures", "fig9_struck_braked_f050", "e", -1), "paper.e");
    assert_false(f5->experiment.dt.set);
    const cp_case *sk = cp_caseset_find(&cs, "striking-braked");
    assert_rel(sk->striking.brake, 0.35, 0.0);
    assert_rel(sk->struck.brake, 0.0, 0.0);
    assert_opt(sk->published.dt, jnum(pv, "figures", "fig14_striking_braked_f035", "dt_s", -1), "paper.dt");
    assert_opt(sk->published.e, jnum(pv, "figures", "fig14_striking_braked_f035", "e", -1), "paper.e");

    /* Table 2: a, b, c, d, k (kN/m), cd (kN s/m^2 as printed; SI for b != 1). */
    const char *shapes[] = {"A", "B", "C", "D"};
    for (int i = 0; i < 4; i++) {
        char name[16];
        snprintf(name, sizeof name, "shape-%s", shapes[i]);
        const cp_case *c = cp_caseset_find(&cs, name);
        assert_non_null(c);
        assert_rel(c->contact.a, jnum(pv, "table2_pulse_shapes", shapes[i], NULL, 0), 0.0);
        assert_rel(c->contact.b, jnum(pv, "table2_pulse_shapes", shapes[i], NULL, 1), 0.0);
        assert_rel(c->contact.c, jnum(pv, "table2_pulse_shapes", shapes[i], NULL, 2), 0.0);
        assert_rel(c->contact.d, jnum(pv, "table2_pulse_shapes", shapes[i], NULL, 3), 0.0);
        assert_rel(c->contact.k, 1e3 * jnum(pv, "table2_pulse_shapes", shapes[i], NULL, 4), 1e-12);
        assert_rel(c->contact.cd, 1e3 * jnum(pv, "table2_pulse_shapes", shapes[i], NULL, 5), 1e-12);
        assert_rel(c->struck.brake, 0.0, 0.0);
        assert_false(c->experiment.dt.set);
    }
    cp_caseset_free(&cs);
    json_decref(pv);
}

/* ---- what the file alone does not show -------------------------------------- */

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

/* A bare weight is newtons, with a warning; with a unit, none. Overrides
 * are recorded with the text they replaced, per case, and mark the cases. */
static void test_warnings_and_overrides(void **state)
{
    (void)state;
    char dir[] = "/tmp/cp_test_caseio_XXXXXX";
    assert_non_null(mkdtemp(dir));
    char p[256];
    snprintf(p, sizeof p, "%s/w.ini", dir);
    write_text(p, "[struck]\nweight = 4100\nspeed = 0\n[striking]\nweight = 4100 lbs\n"
                  "speed = 6 mph\n[contact]\nk = 73 kN/m\ncd = 96 kN*s/m^2\n"
                  "[paper]\ndt = 0.2 s\ndt.note = first line\n    and its continuation\n"
                  "[scenario fast]\nstriking.speed = 9 mph\n");
    const char *sets[] = {"striking.speed=7 mph", "fast:contact.k=80 kN/m"};
    cp_caseset cs;
    load_ok(&cs, p, sets, 2);
    const cp_case *base = &cs.cases[0], *fast = &cs.cases[1];
    assert_int_equal(base->n_input_warnings, 1);
    assert_non_null(strstr(base->input_warnings[0], "struck.weight = 4100 has no unit"));
    assert_rel(base->struck.mass, 4100.0 / GN, 1e-15);
    assert_rel(base->striking.mass, 4100.0 * LB, 1e-15); /* lbs: pounds */
    /* the note joins its lines */
    char note[256];
    assert_int_equal(cp_published_note(&base->published, "dt", note, sizeof note), 1);
    assert_string_equal(note, "first line and its continuation");
    assert_int_equal(cp_published_note(&base->published, "e", note, sizeof note), 0);
    /* overrides: the base's speed replaced the file's 6 mph; the scenario's
     * replaced its own 9 mph; k only in "fast" */
    assert_string_equal(base->overridden, "striking.speed");
    assert_string_equal(fast->overridden, "striking.speed, contact.k");
    assert_int_equal(cs.n_overrides, 3);
    assert_int_equal(cs.overrides[0].case_index, 0);
    assert_string_equal(cs.overrides[0].key, "striking.speed");
    assert_string_equal(cs.overrides[0].value, "7 mph");
    assert_string_equal(cs.overrides[0].replaced, "6 mph");
    assert_int_equal(cs.overrides[1].case_index, 1);
    assert_string_equal(cs.overrides[1].replaced, "9 mph");
    assert_string_equal(cs.overrides[2].key, "contact.k");
    assert_string_equal(cs.overrides[2].scope, "fast");
    assert_string_equal(cs.overrides[2].replaced, "73 kN/m");
    assert_rel(fast->striking.speed, 7.0 * MPH, 1e-15);
    /* canonical text: equal inputs give equal text, whatever the spelling */
    char *t0 = NULL, *t1 = NULL;
    size_t l0, l1;
    cp_error err;
    cp_case c1 = *base;
    c1.striking.speed = 7.0 * MPH;
    assert_int_equal(cp_case_canonical(base, &t0, &l0, &err), CP_OK);
    assert_int_equal(cp_case_canonical(&c1, &t1, &l1, &err), CP_OK);
    assert_int_equal(l0, l1);
    assert_memory_equal(t0, t1, l0);
    assert_non_null(strstr(t0, "contact.k = 73000\n"));
    free(t1);
    c1.contact.k = 73001.0;
    assert_int_equal(cp_case_canonical(&c1, &t1, &l1, &err), CP_OK);
    assert_true(l0 != l1 || memcmp(t0, t1, l0) != 0);
    free(t0);
    free(t1);
    cp_caseset_free(&cs);
    remove(p);
    rmdir(dir);
}

/* A file with more scenarios than one load builds is refused before any
 * is built, naming the limit; one of its scenarios can still be selected. */
static void too_many_scenarios_to_build(void **state)
{
    (void)state;
    const size_t n = CP_CASESET_MAX_BUILT; /* with the base case, one too many */
    size_t cap = 256 + n * 48, len = 0;
    char *text = malloc(cap);
    assert_non_null(text);
    len += (size_t)snprintf(text, cap,
                            "[struck]\nmass = 1287 kg\nspeed = 0\n[striking]\nmass = 1637 kg\n"
                            "speed = 1.08 m/s\n[contact]\nk = 73 kN/m\ncd = 96 kN*s/m^2\nd = 3\n");
    for (size_t i = 0; i < n; i++)
        len += (size_t)snprintf(text + len, cap - len, "[scenario s%zu]\nstriking.speed = %zu m/s\n",
                                i, 1 + i % 3);
    cp_caseset cs;
    cp_error err;
    assert_int_equal(cp_caseset_load_text(&cs, "many.ini", text, len, NULL, 0, "all", &err),
                     CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "many.ini: 65536 scenarios and the base case"));
    assert_non_null(strstr(err.msg, "at most 65536"));
    assert_non_null(strstr(err.msg, "--scenario NAME"));
    char last[32];
    snprintf(last, sizeof last, "s%zu", n - 1);
    assert_int_equal(cp_caseset_load_text(&cs, "many.ini", text, len, NULL, 0, last, &err), CP_OK);
    assert_int_equal(cs.n, 2);
    assert_string_equal(cs.cases[1].name, last);
    assert_true(cs.cases[1].striking.speed == (double)(1 + (n - 1) % 3));
    cp_caseset_free(&cs);
    free(text);
}

/* ---- choosing cases by name (cp_case_select) ---------------------------- */

/* The names base, s0, s1, ... s(n-2) into one buffer; names[k] points in. */
static char *name_table(size_t n, const char ***names)
{
    char *buf = malloc(n * 16);
    *names = malloc(n * sizeof **names);
    assert_non_null(buf);
    assert_non_null(*names);
    size_t o = 0;
    for (size_t k = 0; k < n; k++) {
        (*names)[k] = buf + o;
        o += (size_t)(k == 0 ? snprintf(buf + o, 16, "base") : snprintf(buf + o, 16, "s%zu", k - 1)) + 1;
    }
    return buf;
}

/* Order, repeats, spaces, "all" and unknown names, on a small table whose
 * indices the test knows: s3 is names[4]. */
static void case_select_picks_each_once(void **state)
{
    (void)state;
    const char **names;
    char *buf = name_table(8, &names);
    size_t sel[8], n_sel = 99;
    cp_error err;
    const char *l1[] = {" s5, s3,s5 ", "base", "all"};
    assert_int_equal(cp_case_select(names, 8, "x.ini", l1, 3, sel, &n_sel, NULL, &err), CP_OK);
    const size_t want[] = {6, 4, 0, 1, 2, 3, 5, 7};
    assert_int_equal(n_sel, 8);
    for (size_t k = 0; k < 8; k++)
        assert_int_equal(sel[k], want[k]);
    /* no list: the base case alone */
    assert_int_equal(cp_case_select(names, 8, "x.ini", NULL, 0, sel, &n_sel, NULL, &err), CP_OK);
    assert_int_equal(n_sel, 1);
    assert_int_equal(sel[0], 0);
    /* a prefix or an extension of a name is no name */
    const char *l2[] = {"s3,s", "s33", "s3,"};
    const char *bad[] = {"no scenario named 's'", "no scenario named 's33'",
                         "no scenario named ''"};
    for (size_t i = 0; i < 3; i++) {
        assert_int_equal(cp_case_select(names, 8, "x.ini", &l2[i], 1, sel, &n_sel, NULL, &err),
                         CP_ERR_INPUT);
        assert_non_null(strstr(err.msg, "x.ini: "));
        assert_non_null(strstr(err.msg, bad[i]));
        assert_non_null(strstr(err.msg, "base, s0, s1"));
        assert_int_equal(n_sel, 0);
    }
    free(names);
    free(buf);
}

/* Selecting from the most cases a command builds (CP_CASESET_MAX_BUILT) by
 * "all" and by a list of every name, reversed, does work linear in the
 * names: the table slots looked at are counted. Linear probing in a table
 * at most half full looks at 2.5 slots on average to enter a name and 1.5
 * to find one (Knuth, TAOCP vol. 3, 6.4, with load factor 1/2); 4 a name
 * leaves room for an unlucky hash. A name-by-name search with a scan for
 * repeats (the selection before) looks at some n^2 / 2 = 2e9. */
static void case_select_is_linear(void **state)
{
    (void)state;
    const size_t n = CP_CASESET_MAX_BUILT;
    const char **names;
    char *buf = name_table(n, &names);
    char *list = malloc(n * 16);
    assert_non_null(list);
    size_t o = 0;
    for (size_t k = n; k-- > 0;)
        o += (size_t)snprintf(list + o, 16, "%s%s", names[k], k ? "," : "");
    size_t *sel = malloc(n * sizeof *sel), n_sel = 0, probes = 0;
    assert_non_null(sel);
    cp_error err;
    const char *lists[2][2] = {{"all", NULL}, {list, "all"}};
    for (int t = 0; t < 2; t++) {
        assert_int_equal(cp_case_select(names, n, "big.ini", lists[t], t ? 2 : 1, sel, &n_sel,
                                        &probes, &err),
                         CP_OK);
        assert_int_equal(n_sel, n);
        for (size_t k = 0; k < n; k++)
            assert_int_equal(sel[k], t ? n - 1 - k : k);
        size_t ops = t ? 2 * n : n; /* names entered, and looked up */
        if (probes > 4 * ops)
            fail_msg("%zu slots looked at for %zu names entered or looked up", probes, ops);
    }
    free(sel);
    free(list);
    free(names);
    free(buf);
}

/* ---- the plan a load shows before it builds ---------------------------------- */

typedef struct plan_seen {
    int calls;
    size_t n;
    char names[4][CP_NAME_MAX];
    cp_sim_opts sim[4];
    cp_status answer;
} plan_seen;

static cp_status record_plan(const cp_caseset_plan *plan, void *user, cp_error *err)
{
    plan_seen *p = user;
    p->calls++;
    p->n = plan->n;
    for (size_t k = 0; k < plan->n && k < 4; k++) {
        snprintf(p->names[k], sizeof p->names[k], "%s", plan->names[k]);
        p->sim[k] = plan->sim[k];
    }
    if (p->answer != CP_OK)
        return cp_error_set(err, p->answer, "refused by the check");
    return CP_OK;
}

/* The check sees every case to be built with its [sim] values as the file
 * and --set give them, before any is built: a value that only building
 * finds wrong (a negative mass) is not reached when the check refuses. */
static void plan_is_checked_before_building(void **state)
{
    (void)state;
    static const char text[] =
        "[struck]\nmass = 1287 kg\nspeed = 0\n[striking]\nmass = 1637 kg\n"
        "speed = 1.08 m/s\n[contact]\nk = 73 kN/m\ncd = 96 kN*s/m^2\n[sim]\nsample = 1 ms\n"
        "[scenario broken]\nstruck.mass = -5 kg\n"
        "[scenario fine]\nsim.sample = 2 ms\nsim.end = 1 s\n";
    const char *sets[] = {"fine:sim.end=800 ms", "sim.rkg_step=1e-4"};
    cp_sim_opts def;
    cp_sim_opts_default(&def);
    cp_caseset cs;
    cp_error err;
    plan_seen p = {0};
    p.answer = CP_ERR_INPUT;
    assert_int_equal(cp_caseset_load_text_check(&cs, "p.ini", text, strlen(text), sets, 2, "all",
                                                record_plan, &p, &err),
                     CP_ERR_INPUT);
    assert_string_equal(err.msg, "refused by the check");
    assert_int_equal(cs.n, 0);
    assert_int_equal(p.calls, 1);
    assert_int_equal(p.n, 3);
    assert_string_equal(p.names[0], "base");
    assert_string_equal(p.names[1], "broken");
    assert_string_equal(p.names[2], "fine");
    /* base and broken: the file's 1 ms, the default end; fine: its own */
    for (int k = 0; k < 2; k++) {
        assert_true(p.sim[k].sample == 1e-3);
        assert_true(p.sim[k].t_end == def.t_end);
        assert_true(p.sim[k].rkg_step == 1e-4);
    }
    assert_true(p.sim[2].sample == 2e-3);
    assert_true(p.sim[2].t_end == 0.8);
    assert_true(p.sim[2].rkg_step == 1e-4);

    /* one scenario: the plan is the base case and it */
    memset(&p, 0, sizeof p);
    assert_int_equal(cp_caseset_load_text_check(&cs, "p.ini", text, strlen(text), sets, 2,
                                                "fine", record_plan, &p, &err),
                     CP_OK);
    assert_int_equal(p.calls, 1);
    assert_int_equal(p.n, 2);
    assert_string_equal(p.names[1], "fine");
    assert_int_equal(cs.n, 2);
    cp_caseset_free(&cs);

    /* a check that lets it through: the build finds the mass */
    memset(&p, 0, sizeof p);
    assert_int_equal(cp_caseset_load_text_check(&cs, "p.ini", text, strlen(text), sets, 2, "all",
                                                record_plan, &p, &err),
                     CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "struck.mass"));
    assert_int_equal(p.calls, 1);
    assert_int_equal(cs.n, 0);

    /* a [sim] value the plan cannot read is reported as a build would */
    static const char bad[] =
        "[struck]\nmass = 1287 kg\nspeed = 0\n[striking]\nmass = 1637 kg\n"
        "speed = 1.08 m/s\n[contact]\nk = 73 kN/m\ncd = 96 kN*s/m^2\n"
        "[scenario late]\nsim.end = 3 kg\n";
    cp_error build_err;
    assert_int_equal(cp_caseset_load_text(&cs, "b.ini", bad, strlen(bad), NULL, 0, "all",
                                          &build_err),
                     CP_ERR_INPUT);
    memset(&p, 0, sizeof p);
    assert_int_equal(cp_caseset_load_text_check(&cs, "b.ini", bad, strlen(bad), NULL, 0, "all",
                                                record_plan, &p, &err),
                     CP_ERR_INPUT);
    assert_int_equal(p.calls, 0);
    assert_string_equal(err.msg, build_err.msg);
    assert_non_null(strstr(err.msg, "b.ini:11: sim.end"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_good_base),
        cmocka_unit_test(test_scenarios),
        cmocka_unit_test(test_overrides),
        cmocka_unit_test(test_default),
        cmocka_unit_test(test_case_set),
        cmocka_unit_test(test_bad_files),
        cmocka_unit_test(test_missing_file),
        cmocka_unit_test(test_template),
        cmocka_unit_test(test_warnings_and_overrides),
        cmocka_unit_test(too_many_scenarios_to_build),
        cmocka_unit_test(case_select_picks_each_once),
        cmocka_unit_test(case_select_is_linear),
        cmocka_unit_test(plan_is_checked_before_building),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
