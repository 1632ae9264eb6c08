/*
 * analysis.c — every model of the paper for one case (see analysis.h): the
 * nonlinear run, linear curves A and B, and impulse and momentum, with the
 * targets chosen as the paper does (Fig 7 uses the test's dt and e, Table 1's
 * impulse-momentum column the nonlinear run's).
 */
#include "crashpulse/analysis.h"
#include "crashpulse/numfmt.h"
#include "crashpulse/textlist.h"

#include <math.h>
#include <stdlib.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

void cp_analysis_init(cp_analysis *a)
{
    memset(a, 0, sizeof *a);
    cp_run_init(&a->nonlinear);
    cp_linear_init(&a->lin_a);
    cp_linear_init(&a->lin_b);
}

void cp_analysis_free(cp_analysis *a)
{
    free(a->trace_fit);
    a->trace_fit = NULL;
    if (a->measured) {
        cp_measured_free(a->measured);
        free(a->measured);
        a->measured = NULL;
    }
    cp_run_free(&a->nonlinear);
    cp_linear_free(&a->lin_a);
    cp_linear_free(&a->lin_b);
}

/* First of: the case's own value, the experiment's, the nonlinear run's. */
static double pick(const cp_opt *own, const cp_opt *experiment, double run)
{
    if (own->set)
        return own->value;
    if (experiment && experiment->set)
        return experiment->value;
    return run;
}

/* Record why a linear curve is missing; keep the analysis going. */
static void note(char *msg, size_t n, const cp_error *err)
{
    snprintf(msg, n, "%s", err->msg);
}

static void warn(cp_analysis *a, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

static void warn(cp_analysis *a, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    cp_textlist_vadd(&a->warnings[0][0], CP_WARNING_MAX, CP_MAX_WARNINGS, &a->n_warnings, fmt,
                     ap);
    va_end(ap);
}

/* The larger of x/y and y/x (both > 0), or HUGE_VAL. */
static double factor_apart(double x, double y)
{
    if (!(x > 0.0) || !(y > 0.0))
        return HUGE_VAL;
    return x > y ? x / y : y / x;
}

/* Numbers in warnings go through the one number formatter (numfmt.h), so
 * that a warning and the text beside it print the same value alike (a time
 * of 0.1455 s is 0.146 s in both, as in the report's sentences): fixed
 * decimals, significant digits, or a round limit as written (300, 0.08).
 * buf holds at least 48 bytes. */
#define NUM_BUF 48
static const char *fixed(char *buf, double v, int decimals)
{
    return cp_format_fixed(v, decimals, 0, "—", buf, NUM_BUF);
}

static const char *sig(char *buf, double v, int digits)
{
    return cp_format_fixed(v, cp_format_sig_decimals(v, digits, 6), CP_NUM_TRIM_ZEROS, "—",
                           buf, NUM_BUF);
}

static const char *plain(char *buf, double v)
{
    return cp_format_fixed(v, 6, CP_NUM_TRIM_ZEROS, "—", buf, NUM_BUF);
}

/* m/s to mph (exact: 1 mph = 0.44704 m/s) */
#define MPH_PER_MS (3600.0 / 1609.344)

/* A linear law whose pulse is unlike the nonlinear one: its peak force or
 * its largest crush off by more than CP_IMPLAUSIBLE_FACTOR. */
static int implausible(cp_analysis *a, const char *curve, const cp_linear *l)
{
    const cp_run *nl = &a->nonlinear, *r = &l->run;
    double ff = factor_apart(r->peak_force, nl->peak_force);
    double fx = factor_apart(r->max_crush, nl->max_crush);
    if (ff <= CP_IMPLAUSIBLE_FACTOR && fx <= CP_IMPLAUSIBLE_FACTOR)
        return 0;
    char b[6][NUM_BUF];
    warn(a,
         "Linear curve %s reproduces the target duration and restitution only with "
         "k_L = %s kN/m: its peak force (%s kN against %s kN) and largest crush "
         "(%s mm against %s mm) are unlike the nonlinear pulse's (more than %s times "
         "apart), so it is not a plausible description of this contact. It is marked in "
         "the tables and kept out of the force figure's scale.",
         curve, sig(b[0], l->k / 1e3, 4), sig(b[1], r->peak_force / 1e3, 4),
         sig(b[2], nl->peak_force / 1e3, 4), sig(b[3], r->max_crush * 1e3, 3),
         sig(b[4], nl->max_crush * 1e3, 3), plain(b[5], CP_IMPLAUSIBLE_FACTOR));
    return 1;
}

static void vehicle_mass_warning(cp_analysis *a, const char *who, double m)
{
    if (m >= CP_MASS_MIN && m <= CP_MASS_MAX)
        return;
    char b[4][NUM_BUF];
    warn(a,
         "The %s's mass, %s kg (%s lb), is outside the range of road vehicles "
         "(%s kg to %s t): check its unit (a bare number for a weight is read as newtons).",
         who, sig(b[0], m, 4), sig(b[1], m / 0.45359237, 4), plain(b[2], CP_MASS_MIN),
         plain(b[3], CP_MASS_MAX / 1e3));
}

int cp_fit_target_warning(double dt, double e, char *buf, size_t n)
{
    if (n)
        buf[0] = '\0';
    if (dt >= CP_FIT_DT_MIN && dt <= CP_FIT_DT_MAX && e >= CP_FIT_E_MIN && e <= CP_FIT_E_MAX)
        return 0;
    char b[6][NUM_BUF];
    snprintf(buf, n,
             "The target (duration %s s, restitution %s) is outside the range over which "
             "the fit is tested (%s to %s s, %s to %s); check the result against the target.",
             sig(b[0], dt, 4), sig(b[1], e, 4), plain(b[2], CP_FIT_DT_MIN),
             plain(b[3], CP_FIT_DT_MAX), plain(b[4], CP_FIT_E_MIN), plain(b[5], CP_FIT_E_MAX));
    return 1;
}

/* Every warning of a finished analysis (README "Warnings"). */
static void collect_warnings(cp_analysis *a)
{
    const cp_case *c = &a->input;
    const cp_run *r = &a->nonlinear;
    for (int i = 0; i < c->n_input_warnings && i < CP_INPUT_WARN_N; i++)
        warn(a, "%s", c->input_warnings[i]);
    vehicle_mass_warning(a, "struck car", c->struck.mass);
    vehicle_mass_warning(a, "striking car", c->striking.mass);
    double vc = c->striking.speed - c->struck.speed;
    char b[4][NUM_BUF];
    if (vc > CP_CALIBRATED_SPEED)
        warn(a,
             "The closing speed, %s m/s (%s mph), is above the range of the tests the "
             "model was calibrated on (0 to %s m/s, 15 ft/s; paper Fig 3): the results "
             "are an extrapolation.",
             sig(b[0], vc, 3), sig(b[1], vc * MPH_PER_MS, 3), fixed(b[2], CP_CALIBRATED_SPEED, 1));
    /* the decimals of the report's summary sentence (fields.c) */
    if (fabs(r->dv1_peak - r->dv1) > 1e-3 + 0.01 * fabs(r->dv1_peak))
        warn(a,
             "The struck car reached a speed change of %s m/s (%s mph) at t = %s s and "
             "was then slowed by its brakes while still in contact, to %s m/s at the end "
             "of contact. The peak value is what the car and its occupants experienced; "
             "summaries use it.",
             fixed(b[0], r->dv1_peak, 3), fixed(b[1], fabs(r->dv1_peak) * MPH_PER_MS, 2),
             fixed(b[2], r->t_dv1_peak, 3), fixed(b[3], r->dv1, 3));
    if (a->extended) {
        /* each model whose contact outlasted sim.end, with its duration */
        char which[256] = "";
        const struct {
            int bit;
            const char *name;
            const cp_run *run;
        } m[3] = {{CP_EXTENDED_NONLINEAR, "nonlinear", r},
                  {CP_EXTENDED_LIN_A, "linear curve A", &a->lin_a.run},
                  {CP_EXTENDED_LIN_B, "linear curve B", &a->lin_b.run}};
        int k = 0, nm = 0;
        for (int i = 0; i < 3; i++)
            nm += (a->extended & m[i].bit) != 0;
        for (int i = 0; i < 3; i++) {
            if (!(a->extended & m[i].bit))
                continue;
            char d[NUM_BUF];
            fixed(d, m[i].run->dt, 3);
            size_t at = strlen(which);
            snprintf(which + at, sizeof which - at, "%s%s s (%s)",
                     k == 0 ? "lasted " : k == nm - 1 ? " and " : ", ", d, m[i].name);
            k++;
        }
        warn(a,
             "The contact %s, longer than the case's end time sim.end = %s s: the %s "
             "continued to the end of contact%s.",
             which, sig(b[0], c->sim.t_end, 3), nm > 1 ? "runs were" : "run was",
             r->second_impact ? "" : " and the plots extend to it");
    }
    if (r->second_impact)
        warn(a,
             "The bumpers met again at t = %s s after separating (a second impact); the "
             "results are those of the first contact.",
             fixed(b[0], r->t_second_impact, 3));
    if (r->t_cut > 0.0)
        warn(a,
             "After the contact ended, the motion could be followed only to t = %s s, "
             "where %s; the histories and figures stop there. The results of the contact "
             "are not affected.",
             fixed(b[0], r->t_cut, 3), r->cut_why);
    for (size_t i = 0; i < r->n_events && i < CP_MAX_EVENTS; i++)
        if (r->events[i].kind == CP_EV_CREEP_STOP) {
            warn(a,
                 "The %s crept on at its friction limit and was taken to be at rest below "
                 "sim.rest_speed = %s m/s at t = %s s: the contact duration depends on "
                 "that setting.",
                 r->events[i].vehicle == 1 ? "struck car" : "striking car",
                 sig(b[0], c->sim.rest_speed, 3), fixed(b[1], r->events[i].t, 3));
            break;
        }
    if (a->have_lin_a)
        a->lin_a_implausible = implausible(a, "A", &a->lin_a);
    if (a->have_lin_b)
        a->lin_b_implausible = implausible(a, "B", &a->lin_b);
}

cp_status cp_analyze(cp_solver *s, const cp_case *c, unsigned flags,
                     cp_analysis *out, cp_error *err)
{
    cp_status st = cp_case_validate(c, err);
    if (st != CP_OK)
        return st;
    out->input = *c;
    out->n_warnings = 0;
    out->lin_a_implausible = out->lin_b_implausible = 0;
    out->lin_b_detail[0] = '\0';
    if ((st = cp_simulate(s, c, flags, &out->nonlinear, err)) != CP_OK)
        return cp_error_prefix(err, "nonlinear model: ");
    const cp_run *nl = &out->nonlinear;
    /* A contact that outlasts sim.end, or ends too close to it for a plot
     * to show its end: the histories are recorded again up to a fifth past
     * the end of contact, and the linear curves use the same end time. The
     * case reported stays the one given. */
    cp_case ext;
    if (nl->dt > c->sim.t_end / 1.1 && (flags & CP_SIM_HISTORY)) {
        ext = *c;
        ext.sim.t_end = 1.2 * nl->dt;
        if ((st = cp_simulate(s, &ext, flags, &out->nonlinear, err)) != CP_OK)
            return cp_error_prefix(err, "nonlinear model (continued to the end of contact): ");
        c = &ext;
    }

    /* Linear targets: the case's [linear] values, else the test's measured
     * dt and e (as Fig 7 does) when they describe a physical pulse, else the
     * nonlinear run's. A measured e outside (0, 1) — the paper's braked test
     * reports e = -0.620 from integrated accelerometer signals — cannot be
     * the restitution of a linear oscillator, so the run's values stand in. */
    const cp_experiment *x = &c->experiment;
    int use_exp = x->dt.set && x->e.set && x->dt.value > 0.0 && x->e.value > 0.0 &&
                  x->e.value < 1.0;
    double lin_dt, lin_e;
    if (c->linear_dt.set || c->linear_e.set) {
        lin_dt = pick(&c->linear_dt, use_exp ? &x->dt : NULL, nl->dt);
        lin_e = pick(&c->linear_e, use_exp ? &x->e : NULL, nl->e);
        out->lin_target_source = "case";
    } else if (use_exp) {
        lin_dt = x->dt.value;
        lin_e = x->e.value;
        out->lin_target_source = "experiment";
    } else {
        lin_dt = nl->dt;
        lin_e = nl->e;
        out->lin_target_source = "nonlinear";
    }
    cp_error lerr;
    cp_error_clear(&lerr);

    out->have_lin_a = 0;
    out->lin_a_msg[0] = '\0';
    st = cp_linear_curve_a(s, c, lin_dt, lin_e, flags, &out->lin_a, &lerr);
    if (st == CP_OK)
        out->have_lin_a = 1;
    else if (st == CP_ERR_INPUT)
        note(out->lin_a_msg, sizeof out->lin_a_msg, &lerr);
    else {
        if (err)
            *err = lerr;
        return cp_error_prefix(err, "linear curve A: ");
    }

    out->have_lin_b = 0;
    out->lin_b_msg[0] = '\0';
    cp_error_clear(&lerr);
    st = cp_linear_curve_b(s, c, lin_dt, lin_e, flags, &out->lin_b, &lerr);
    if (st == CP_OK)
        out->have_lin_b = 1;
    else if (st == CP_ERR_INPUT || st == CP_ERR_UNREACHABLE || st == CP_ERR_SOLVER)
        note(out->lin_b_msg, sizeof out->lin_b_msg, &lerr);
    else {
        if (err)
            *err = lerr;
        return cp_error_prefix(err, "linear curve B: ");
    }
    /* the search's own account (runs, why it stopped, solver messages):
     * for JSON and --verbose only */
    snprintf(out->lin_b_detail, sizeof out->lin_b_detail, "%s", out->lin_b.detail);

    /* A linear pulse can outlast the nonlinear one (with braking, curve A's
     * simulated contact runs past the target duration): when it outlasts
     * the end time, or ends too close to it, every history (the nonlinear
     * one too, so that the curves of one figure end together) is recorded
     * again to a fifth past the longest contact. The laws are kept; only
     * the histories grow. */
    double lin_end = fmax(out->have_lin_a ? out->lin_a.run.dt : 0.0,
                          out->have_lin_b ? out->lin_b.run.dt : 0.0);
    if ((flags & CP_SIM_HISTORY) && lin_end > c->sim.t_end / 1.1) {
        cp_case longer = *c;
        longer.sim.t_end = 1.2 * fmax(lin_end, nl->dt);
        ext = longer;
        c = &ext;
        if ((st = cp_simulate(s, c, flags, &out->nonlinear, err)) != CP_OK)
            return cp_error_prefix(err, "nonlinear model (continued to the end of contact): ");
        cp_linear *lin[2] = {out->have_lin_a ? &out->lin_a : NULL,
                             out->have_lin_b ? &out->lin_b : NULL};
        for (int i = 0; i < 2; i++) {
            if (!lin[i])
                continue;
            cp_case lc;
            cp_linear_case(c, lin[i]->k, lin[i]->c, &lc);
            if ((st = cp_simulate(s, &lc, flags, &lin[i]->run, err)) != CP_OK)
                return cp_error_prefix(err, i == 0 ? "linear curve A (continued to the end "
                                                     "of contact): "
                                                   : "linear curve B (continued to the end "
                                                     "of contact): ");
        }
    }

    double mom_dt = pick(&c->momentum_dt, NULL, nl->dt);
    double mom_e = pick(&c->momentum_e, NULL, nl->e);
    /* A run's e can sit a rounding error below 0 when both cars come to
     * rest together; the algebraic model needs e in [0, 1]. */
    if (!c->momentum_e.set && mom_e < 0.0 && mom_e > -1e-9)
        mom_e = 0.0;
    /* likewise just above 1 for a purely elastic contact (cd = 0): the run's e
     * is accurate to 1e-6 (sim tolerances), so 1 + 1e-8 is 1 */
    if (!c->momentum_e.set && mom_e > 1.0 && mom_e < 1.0 + 1e-6)
        mom_e = 1.0;
    if ((st = cp_momentum_solve(c, mom_dt, mom_e, &out->momentum, err)) != CP_OK)
        return cp_error_prefix(err, "impulse and momentum model: ");
    const double t_end0 = out->input.sim.t_end;
    out->extended = (nl->dt > t_end0 ? CP_EXTENDED_NONLINEAR : 0) |
                    (out->have_lin_a && out->lin_a.run.dt > t_end0 ? CP_EXTENDED_LIN_A : 0) |
                    (out->have_lin_b && out->lin_b.run.dt > t_end0 ? CP_EXTENDED_LIN_B : 0);
    collect_warnings(out);
    return CP_OK;
}

void cp_analysis_estimate(const cp_case *c, unsigned flags, cp_analysis_cost *out)
{
    cp_analysis_estimate_sim(&c->sim, flags, out);
}

void cp_analysis_estimate_sim(const cp_sim_opts *o, unsigned flags, cp_analysis_cost *out)
{
    out->samples = 0.0;
    out->bytes = 0.0;
    out->rkg_steps = 0.0;
    if ((flags & CP_SIM_HISTORY) && o->sample > 0.0 && isfinite(o->t_end)) {
        /* one sample per interval (the few at events are not counted) */
        out->samples = floor(o->t_end / o->sample * (1.0 + 1e-12));
        out->bytes = out->samples * CP_ANALYSIS_BYTES_PER_SAMPLE;
    }
    if (o->integrator == CP_INTEGRATOR_RKG && o->rkg_step > 0.0)
        out->rkg_steps = ceil(o->t_end / o->rkg_step);
}

void cp_analysis_attach_measured(cp_analysis *a, cp_measured *m, unsigned filled)
{
    if (a->measured) {
        cp_measured_free(a->measured);
        free(a->measured);
    }
    a->measured = m;
    a->measured_filled = filled;
    if (!m)
        return;
    const cp_pulse *p[2] = {m->have1 ? &m->p1 : NULL, m->have2 ? &m->p2 : NULL};
    static const char *const who[2] = {"struck", "striking"};
    for (int v = 0; v < 2; v++)
        if (p[v] && p[v]->truncated)
            warn(a,
                          "The measured pulse of the %s car (channel %s) lasts to the end of its "
                          "record: its end and speed change are those of the record, not of "
                          "the collision.",
                          who[v], p[v]->channel);
    /* what would mislead in the pulses' metrics: an unfiltered or lightly
     * filtered output, a later excursion left out of a pulse */
    for (int v = 0; v < 2; v++)
        for (size_t w = 0; p[v] && w < p[v]->n_warn; w++)
            warn(a, "Measured %s car: %s.", who[v], p[v]->warn[w]);
    if (m->have_pair && !m->pair.ended)
        warn(a,
                      "In the measured test the contact does not end within the record, so "
                      "its duration and restitution are not known from it.");
    if (m->have_pair && !m->pair.barrier &&
        fabs(m->pair.balance_rel) > CP_MEASURED_BALANCE_WARN)
        warn(a,
                      "The measured speed changes do not balance momentum: m1 Δv1 + m2 Δv2 is "
                      "%.0f %% of the impulse (expected near 0 without braking); the masses, "
                      "the channels or their signs may be wrong.",
                      100.0 * m->pair.balance_rel);
}
