/*
 * analysis.c — every model of the paper for one case (see analysis.h): the
 * nonlinear run, linear curves A and B, and impulse and momentum, with the
 * targets chosen as the paper does (Fig 7 uses the test's dt and e, Table 1's
 * impulse-momentum column the nonlinear run's).
 */
#include "crashpulse/analysis.h"

#include <math.h>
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

cp_status cp_analyze(cp_solver *s, const cp_case *c, unsigned flags,
                     cp_analysis *out, cp_error *err)
{
    cp_status st = cp_case_validate(c, err);
    if (st != CP_OK)
        return st;
    out->input = *c;
    if ((st = cp_simulate(s, c, flags, &out->nonlinear, err)) != CP_OK)
        return cp_error_prefix(err, "nonlinear model: ");
    const cp_run *nl = &out->nonlinear;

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
    return CP_OK;
}
