/*
 * fuzz_physics.c — libFuzzer harness that runs every model on the cases a
 * fuzzed case file gives (input format: fuzz_input.h) and checks what must
 * hold for any valid case (MODEL.md):
 *
 *   - every result is finite and 0 <= e <= 1;
 *   - momentum: m1 dv1 = P - pf1 and m2 dv2 = -P - pf2 to rounding, a
 *     creep stop included (the friction that takes a car from below
 *     sim.rest_speed to rest is in its friction impulse);
 *   - energy: ke_lost = contact_dissipated + friction_work + elastic_stored
 *     up to the integration error;
 *   - impulse and momentum: the same balances for its own P and friction,
 *     and 0 <= e_effective <= 1 (or not defined, with the reason).
 *
 * The solver settings are held to what keeps one input fast (sim.end at
 * most 2 s, rtol at most 1e-6, at most 20000 steps); a run that cannot be
 * finished must fail with a message, not crash.
 */
#include "fuzz/fuzz_input.h"

#include <math.h>

#include "crashpulse/analysis.h"
#include "crashpulse/caseio.h"

static double fuzz_fmax(double a, double b) { return a > b ? a : b; }

static void check_case(cp_solver *s, const cp_case *given)
{
    cp_case c = *given;
    c.sim.t_end = fmin(c.sim.t_end, 2.0);
    c.sim.sample = fmin(fuzz_fmax(c.sim.sample, 1e-3), c.sim.t_end);
    c.sim.rtol = fmin(c.sim.rtol, 1e-6);
    if (c.sim.max_steps > 20000)
        c.sim.max_steps = 20000;
    c.sim.rkg_step = fuzz_fmax(c.sim.rkg_step, 1e-4);
    cp_error err;
    if (cp_case_validate(&c, &err) != CP_OK)
        return;
    cp_analysis a;
    cp_analysis_init(&a);
    cp_status st = cp_analyze(s, &c, 0, &a, &err);
    if (st != CP_OK) {
        FUZZ_CHECK(err.msg[0] != '\0', "a failed analysis without a message");
        cp_analysis_free(&a);
        return;
    }
    const cp_run *r = &a.nonlinear;
    double m1 = c.struck.mass, m2 = c.striking.mass;
    double v1 = c.struck.speed, v2 = c.striking.speed;
    FUZZ_CHECK(isfinite(r->dt) && r->dt > 0.0, "dt = %g", r->dt);
    FUZZ_CHECK(isfinite(r->e) && r->e >= -1e-9 && r->e <= 1.0 + 1e-9, "e = %.17g", r->e);
    FUZZ_CHECK(isfinite(r->dv1) && isfinite(r->dv2) && isfinite(r->impulse) &&
                   isfinite(r->pf1) && isfinite(r->pf2) && isfinite(r->peak_force),
               "non-finite result");
    double p_scale = m1 * fabs(v1) + m2 * fabs(v2) + fabs(r->impulse) + 1e-12;
    FUZZ_CHECK(fabs(m1 * r->dv1 - (r->impulse - r->pf1)) <= 1e-6 * p_scale,
               "struck car's momentum: m1 dv1 = %.17g, P - pf1 = %.17g", m1 * r->dv1,
               r->impulse - r->pf1);
    FUZZ_CHECK(fabs(m2 * r->dv2 - (-r->impulse - r->pf2)) <= 1e-6 * p_scale,
               "striking car's momentum: m2 dv2 = %.17g, -P - pf2 = %.17g", m2 * r->dv2,
               -r->impulse - r->pf2);
    double ke0 = 0.5 * (m1 * v1 * v1 + m2 * v2 * v2);
    double balance = r->contact_dissipated + r->friction_work + r->elastic_stored;
    FUZZ_CHECK(isfinite(r->ke_lost) && isfinite(balance), "non-finite energies");
    FUZZ_CHECK(fabs(r->ke_lost - balance) <= 1e-3 * ke0 + 1e-9,
               "energy: ke_lost = %.17g, dissipated + friction + elastic = %.17g (ke0 %.6g)",
               r->ke_lost, balance, ke0);
    const cp_momentum *m = &a.momentum;
    FUZZ_CHECK(isfinite(m->dv1) && isfinite(m->dv2) && isfinite(m->impulse),
               "impulse-momentum: non-finite result");
    double q_scale = m1 * fabs(v1) + m2 * fabs(v2) + fabs(m->impulse) + 1e-12;
    FUZZ_CHECK(fabs(m1 * m->dv1 - (m->impulse - m->pf1)) <= 1e-9 * q_scale,
               "impulse-momentum, struck car: %.17g vs %.17g", m1 * m->dv1,
               m->impulse - m->pf1);
    FUZZ_CHECK(fabs(m2 * m->dv2 - (-m->impulse - m->pf2)) <= 1e-9 * q_scale,
               "impulse-momentum, striking car: %.17g vs %.17g", m2 * m->dv2,
               -m->impulse - m->pf2);
    if (m->limit == CP_MOMENTUM_LIMIT_DRAG_PARTS)
        /* not defined, with its reason: the drag alone parts the cars */
        FUZZ_CHECK(isnan(m->e_effective) && m->impulse == 0.0,
                   "impulse-momentum: e = %.17g, P = %.17g with the drag parting the cars",
                   m->e_effective, m->impulse);
    else
        FUZZ_CHECK(m->e_effective >= -1e-9 && m->e_effective <= 1.0 + 1e-9,
                   "impulse-momentum e = %.17g", m->e_effective);
    cp_analysis_free(&a);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_case_input in;
    if (fuzz_case_split(data, size, &in) != 0)
        return 0;
    cp_caseset cs;
    cp_error err;
    if (cp_caseset_load_text(&cs, "fuzz.ini", in.text, in.len, in.sets, in.n_sets, NULL, &err) ==
        CP_OK) {
        cp_solver *s = NULL;
        if (cp_solver_new(&s, &err) == CP_OK)
            for (size_t i = 0; i < cs.n && i < 3; i++)
                check_case(s, &cs.cases[i]);
        cp_solver_free(s);
        cp_caseset_free(&cs);
    }
    fuzz_case_free(&in);
    return 0;
}
