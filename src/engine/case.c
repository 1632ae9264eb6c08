/* case.c — defaults and validation of a collision case (see case.h). */
#include "crashpulse/case.h"

#include "crashpulse/j211.h"
#include "crashpulse/tracefit.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

void cp_sim_opts_default(cp_sim_opts *o)
{
    o->t_end = 0.6;
    o->sample = 0.5e-3;
    /* dt, e and dv agree with rtol 1e-12 to better than 1e-6 at these
     * (tests/test_engine_nonlinear.c); atol is relative to the engine's
     * per-state scales (closing speed, pulse time scale). */
    o->rtol = 1e-8;
    o->atol = 1e-9;
    o->max_steps = 200000;
    o->integrator = CP_INTEGRATOR_ARKODE;
    o->rkg_step = 1e-4;
    o->rest_speed = 1e-3;
}

void cp_case_default(cp_case *c)
{
    memset(c, 0, sizeof *c);
    snprintf(c->name, sizeof c->name, "base");
    snprintf(c->title, sizeof c->title,
             "Low-speed rear-end impact, no braking (Brach 2003, Table 1)");
    c->g = CP_G_STANDARD;
    /* Paper, "Experimental conditions": Dodge Shadow 12.6 kN (1287 kg) at
     * rest, struck by a Pontiac Bonneville 16.1 kN (1637 kg) at 1.08 m/s. */
    snprintf(c->struck.name, sizeof c->struck.name, "Dodge Shadow");
    c->struck.mass = 1287.0;
    c->struck.speed = 0.0;
    snprintf(c->striking.name, sizeof c->striking.name, "Pontiac Bonneville");
    c->striking.mass = 1637.0;
    c->striking.speed = 1.08;
    /* Paper, "Determination of simulation model coefficients". */
    c->contact.k = 73e3;
    c->contact.cd = 96e3;
    c->contact.a = 1.0;
    c->contact.b = 1.0;
    c->contact.c = 1.0;
    c->contact.d = 3.0;
    cp_sim_opts_default(&c->sim);
}

/* [experiment] trace keys: channels only with a trace, a known class. */
static cp_status check_experiment_trace(const cp_case *c, cp_error *err)
{
    const cp_experiment *x = &c->experiment;
    if (!x->trace[0]) {
        const char *key = x->struck_channel[0]    ? "experiment.struck.channel"
                          : x->striking_channel[0] ? "experiment.striking.channel"
                          : x->cfc.set             ? "experiment.cfc"
                          : x->t0.set              ? "experiment.t0"
                          : x->fit[0]              ? "experiment.fit"
                          : x->struck_barrier      ? "experiment.struck.barrier"
                          : x->striking_barrier    ? "experiment.striking.barrier"
                                                   : NULL;
        if (key)
            return cp_error_set(err, CP_ERR_INPUT, "%s: given without experiment.trace", key);
        return CP_OK;
    }
    if (!x->struck_channel[0] && !x->striking_channel[0])
        return cp_error_set(err, CP_ERR_INPUT,
                            "experiment.trace: expected experiment.struck.channel or "
                            "experiment.striking.channel (or both) to name what to read");
    if (x->cfc.set && x->cfc.value != 0.0 && !cp_j211_class_ok(x->cfc.value))
        return cp_error_set(err, CP_ERR_INPUT,
                            "experiment.cfc: expected 60, 180, 600 or 1000 (0 for unfiltered), "
                            "found %g",
                            x->cfc.value);
    if (x->struck_barrier && x->striking_barrier)
        return cp_error_set(err, CP_ERR_INPUT,
                            "experiment.struck.barrier, experiment.striking.barrier: expected "
                            "at most one of the bodies to be a rigid barrier, found both");
    for (int v = 0; v < 2; v++) {
        const char *who = v == 0 ? "struck" : "striking";
        int bar = v == 0 ? x->struck_barrier : x->striking_barrier;
        const char *ch = v == 0 ? x->struck_channel : x->striking_channel;
        const char *other = v == 0 ? x->striking_channel : x->struck_channel;
        double speed = v == 0 ? c->struck.speed : c->striking.speed;
        if (!bar)
            continue;
        if (ch[0])
            return cp_error_set(err, CP_ERR_INPUT,
                                "experiment.%s.barrier: a rigid barrier does not move, so it is "
                                "not measured; found experiment.%s.channel = %s",
                                who, who, ch);
        if (!other[0])
            return cp_error_set(err, CP_ERR_INPUT,
                                "experiment.%s.barrier: expected the other car's channel "
                                "(experiment.%s.channel)",
                                who, v == 0 ? "striking" : "struck");
        if (speed != 0.0)
            return cp_error_set(err, CP_ERR_INPUT,
                                "experiment.%s.barrier: a rigid barrier is at rest; expected "
                                "%s.speed = 0, found %g m/s",
                                who, who, speed);
    }
    unsigned bits;
    if (x->fit[0] && cp_tracefit_parse_free(x->fit, &bits, err) != CP_OK)
        return cp_error_prefix(err, "experiment.fit: ");
    if (x->t0.set && !isfinite(x->t0.value))
        return cp_error_set(err, CP_ERR_INPUT, "experiment.t0: expected a time, found %g",
                            x->t0.value);
    return CP_OK;
}

double cp_case_mbar(const cp_case *c)
{
    double m1 = c->struck.mass, m2 = c->striking.mass;
    return m1 * m2 / (m1 + m2);
}

static cp_status check(cp_error *err, const char *key, double v, double lo,
                       int lo_open, double hi, const char *what)
{
    if (!isfinite(v))
        return cp_error_set(err, CP_ERR_INPUT, "%s: expected %s, found %g",
                            key, what, v);
    if ((lo_open ? !(v > lo) : !(v >= lo)) || !(v <= hi))
        return cp_error_set(err, CP_ERR_INPUT, "%s: expected %s, found %.6g",
                            key, what, v);
    return CP_OK;
}

#define CHECK(key, v, lo, lo_open, hi, what)                                   \
    do {                                                                       \
        cp_status st_ = check(err, key, v, lo, lo_open, hi, what);             \
        if (st_ != CP_OK)                                                      \
            return st_;                                                        \
    } while (0)

static cp_status check_opt(cp_error *err, const char *key, const cp_opt *o)
{
    if (o->set && !isfinite(o->value))
        return cp_error_set(err, CP_ERR_INPUT, "%s: expected a finite number, found %g",
                            key, o->value);
    return CP_OK;
}

cp_status cp_case_validate(const cp_case *c, cp_error *err)
{
    CHECK("g", c->g, 0.0, 1, 100.0, "a gravity in (0, 100] m/s^2");
    CHECK("struck.mass", c->struck.mass, 0.0, 1, 1e6, "a mass in (0, 1e6] kg");
    CHECK("striking.mass", c->striking.mass, 0.0, 1, 1e6, "a mass in (0, 1e6] kg");
    CHECK("struck.speed", c->struck.speed, -100.0, 0, 100.0, "a speed in [-100, 100] m/s");
    CHECK("striking.speed", c->striking.speed, -100.0, 0, 100.0, "a speed in [-100, 100] m/s");
    CHECK("struck.brake", c->struck.brake, 0.0, 0, 2.0, "a drag coefficient in [0, 2]");
    CHECK("striking.brake", c->striking.brake, 0.0, 0, 2.0, "a drag coefficient in [0, 2]");
    CHECK("contact.k", c->contact.k, 0.0, 1, CP_CASE_K_MAX, "a stiffness > 0");
    CHECK("contact.cd", c->contact.cd, 0.0, 0, CP_CASE_CD_MAX, "a damping coefficient >= 0");
    CHECK("contact.a", c->contact.a, CP_CASE_A_MIN, 0, CP_CASE_A_MAX, "an exponent in [0.1, 5]");
    CHECK("contact.b", c->contact.b, 0.0, 0, CP_CASE_B_MAX, "an exponent in [0, 5]");
    CHECK("contact.c", c->contact.c, 0.0, 0, CP_CASE_C_MAX, "an exponent in [0, 5]");
    CHECK("contact.d", c->contact.d, 0.0, 0, CP_CASE_D_MAX, "an exponent in [0, 10]");
    if (!(c->striking.speed - c->struck.speed > 0.0))
        return cp_error_set(err, CP_ERR_INPUT,
                            "striking.speed: expected the striking car (%.6g m/s) to be faster "
                            "than the struck car (%.6g m/s): with no closing speed there is "
                            "no collision",
                            c->striking.speed, c->struck.speed);
    CHECK("sim.end", c->sim.t_end, 0.0, 1, 100.0, "an end time in (0, 100] s");
    CHECK("sim.sample", c->sim.sample, 1e-7, 0, c->sim.t_end, "a sampling interval in [1e-7 s, sim.end]");
    if (c->sim.t_end / c->sim.sample > 2e6)
        return cp_error_set(err, CP_ERR_INPUT,
                            "sim.sample: %.6g s gives more than 2e6 samples up to sim.end = %.6g s",
                            c->sim.sample, c->sim.t_end);
    CHECK("sim.rtol", c->sim.rtol, 1e-14, 0, 1e-2, "a relative tolerance in [1e-14, 1e-2]");
    CHECK("sim.atol", c->sim.atol, 0.0, 1, 1e-2, "an absolute tolerance in (0, 1e-2]");
    CHECK("sim.max_steps", (double)c->sim.max_steps, 10.0, 0, 1e8, "a step limit in [10, 1e8]");
    if (c->sim.integrator == CP_INTEGRATOR_RKG)
        CHECK("sim.rkg_step", c->sim.rkg_step, 1e-7, 0, 1e-2, "a step in [1e-7, 1e-2] s");
    CHECK("sim.rest_speed", c->sim.rest_speed, 0.0, 0, 0.1, "a speed in [0, 0.1] m/s");
    cp_status st;
    const struct { const char *key; const cp_opt *o; } opts[] = {
        {"linear.dt", &c->linear_dt}, {"linear.e", &c->linear_e},
        {"momentum.dt", &c->momentum_dt}, {"momentum.e", &c->momentum_e},
        {"experiment.v10", &c->experiment.v10}, {"experiment.v20", &c->experiment.v20},
        {"experiment.dv1", &c->experiment.dv1}, {"experiment.dv2", &c->experiment.dv2},
        {"experiment.dt", &c->experiment.dt}, {"experiment.e", &c->experiment.e},
        {"experiment.pf", &c->experiment.pf},
    };
    for (size_t i = 0; i < sizeof opts / sizeof opts[0]; i++)
        if ((st = check_opt(err, opts[i].key, opts[i].o)) != CP_OK)
            return st;
    if ((st = check_experiment_trace(c, err)) != CP_OK)
        return st;
    if (c->linear_dt.set)
        CHECK("linear.dt", c->linear_dt.value, 0.0, 1, 10.0, "a duration in (0, 10] s");
    if (c->linear_e.set)
        CHECK("linear.e", c->linear_e.value, 0.0, 1, 0.999, "a restitution in (0, 0.999]");
    if (c->momentum_dt.set)
        CHECK("momentum.dt", c->momentum_dt.value, 0.0, 1, 10.0, "a duration in (0, 10] s");
    if (c->momentum_e.set)
        CHECK("momentum.e", c->momentum_e.value, 0.0, 0, 1.0, "a restitution in [0, 1]");
    return CP_OK;
}

long cp_sim_step_limit(const cp_case *c)
{
    long limit = c->sim.max_steps;
    if (c->sim.integrator == CP_INTEGRATOR_RKG && c->sim.rkg_step > 0.0) {
        /* A fixed step takes sim.end / rkg_step steps to the end: the limit
         * is at least twice that (a contact may outlast sim.end) plus one
         * step for each restart at an event. */
        double need = 2.0 * ceil(c->sim.t_end / c->sim.rkg_step) + 2000.0;
        if (need > (double)limit)
            limit = need < 4e18 ? (long)need : (long)4e18;
    }
    return limit;
}

int cp_published_note(const cp_published *p, const char *key, char *buf, size_t n)
{
    if (n)
        buf[0] = '\0';
    size_t kl = strlen(key);
    for (const char *l = p->notes; *l;) {
        const char *end = strchr(l, '\n');
        size_t len = end ? (size_t)(end - l) : strlen(l);
        if (len > kl && strncmp(l, key, kl) == 0 && l[kl] == '\t') {
            snprintf(buf, n, "%.*s", (int)(len - kl - 1), l + kl + 1);
            return 1;
        }
        l += len + (end ? 1 : 0);
    }
    return 0;
}
