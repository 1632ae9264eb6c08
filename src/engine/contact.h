/*
 * contact.h — the nonlinear contact law of paper Eq 6, 7 (private to the
 * engine).
 *
 *     F = c_d(t) sgn(d') |d'|^b d^c + k d^a,
 *     c_d(t) = cd for t <= t_p, cd (t/t_p)^d after peak compression.
 *
 * The formulas here are the smooth continuation of the law, also for d < 0
 * (d^p continued as sgn(d)|d|^p): the integrator may step slightly past an
 * end-of-contact event before the root finder locates it, and a continuous
 * right-hand side keeps that location accurate. Compressive-only clipping is
 * the job of the caller's mode logic (contact ends at located events).
 * Exponents equal to 0 or 1 bypass pow(), which dominates the cost otherwise.
 */
#ifndef CP_ENGINE_CONTACT_H
#define CP_ENGINE_CONTACT_H

#include "crashpulse/case.h"

typedef struct cp_law {
    double k, cd, a, b, c, d;
    double m; /* min(a, c): F / d^m is the well-conditioned end-of-contact test */
} cp_law;

void cp_law_init(cp_law *law, const cp_contact *c);

/* Damping coefficient at time tau from first contact (Eq 7); tau_p <= 0
 * means peak compression has not been reached yet. Also its time
 * derivative in *rate (may be NULL). */
double cp_law_cd(const cp_law *law, double tau, double tau_p, double *rate);

/* Contact force (Eq 6) for damping coefficient cdt, crush d and rate dd. */
double cp_law_force(const cp_law *law, double cdt, double d, double dd);

/* F / d^min(a,c): positive in compression, crosses zero transversally where
 * the force returns to zero with d > 0 (MODEL.md end-of-contact rule). */
double cp_law_force_per_crush(const cp_law *law, double cdt, double d, double dd);

/* dF/dt for crush acceleration ddd and damping rate cdt_rate; may be +-inf
 * where an exponent below 1 meets a zero (the caller maps it through atan). */
double cp_law_force_rate(const cp_law *law, double cdt, double cdt_rate, double d,
                         double dd, double ddd);

/* Power dissipated by the damping term: c_d |d'|^(b+1) d^c >= 0 for d >= 0. */
double cp_law_damping_power(const cp_law *law, double cdt, double d, double dd);

/* The force (Eq 6) and, in *power, the damping power, from one evaluation
 * of the powers of d and d' (the right-hand side needs both at every
 * stage). Equal to cp_law_force and cp_law_damping_power up to rounding
 * (exactly for b = 0 and b = 1). */
double cp_law_force_power(const cp_law *law, double cdt, double d, double dd, double *power);

/* Elastic energy stored in the crush d >= 0: k d^(a+1) / (a+1). */
double cp_law_elastic_energy(const cp_law *law, double d);

#endif
