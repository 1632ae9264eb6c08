/* contact.c — the contact law of paper Eq 6, 7 (see contact.h). */
#include "engine/contact.h"

#include <math.h>

void cp_law_init(cp_law *law, const cp_contact *c)
{
    law->k = c->k;
    law->cd = c->cd;
    law->a = c->a;
    law->b = c->b;
    law->c = c->c;
    law->d = c->d;
    law->m = c->a < c->c ? c->a : c->c;
}

/* |x|^p with the cheap exponents done by hand; p >= 0. */
static double abspow(double x, double p)
{
    double ax = fabs(x);
    if (p == 0.0)
        return 1.0;
    if (p == 1.0)
        return ax;
    if (p == 2.0)
        return ax * ax;
    return pow(ax, p);
}

/* sgn(x)|x|^p: the odd continuation, equal to x^p for x >= 0; for p = 0 it
 * is 1 (a constant factor, not a sign), so that c = 0 gives F = c_L d'. */
static double oddpow(double x, double p)
{
    if (p == 0.0)
        return 1.0;
    if (p == 1.0)
        return x;
    return copysign(abspow(x, p), x);
}

/* sgn(x)|x|^p for the damping velocity term: keeps the sign of d' for
 * every b (MODEL.md), including b = 0. */
static double sgnpow(double x, double p)
{
    if (p == 1.0)
        return x;
    if (x == 0.0)
        return 0.0;
    return copysign(abspow(x, p), x);
}

double cp_law_cd(const cp_law *law, double tau, double tau_p, double *rate)
{
    /* Eq 7: damping grows after peak compression. */
    if (tau_p <= 0.0 || tau <= tau_p || law->d == 0.0) {
        if (rate)
            *rate = 0.0;
        return law->cd;
    }
    double r = tau / tau_p;
    double f = law->d == 1.0 ? r : law->d == 3.0 ? r * r * r : pow(r, law->d);
    if (rate)
        *rate = law->cd * law->d * f / tau;
    return law->cd * f;
}

double cp_law_force(const cp_law *law, double cdt, double d, double dd)
{
    /* Eq 6 */
    return cdt * sgnpow(dd, law->b) * oddpow(d, law->c) + law->k * oddpow(d, law->a);
}

double cp_law_force_per_crush(const cp_law *law, double cdt, double d, double dd)
{
    if (law->m == 0.0)
        return cp_law_force(law, cdt, d, dd);
    /* Divide d^m out analytically: one of the two exponents below is 0. */
    return cdt * sgnpow(dd, law->b) * abspow(d, law->c - law->m)
           + law->k * abspow(d, law->a - law->m);
}

double cp_law_force_rate(const cp_law *law, double cdt, double cdt_rate, double d,
                         double dd, double ddd)
{
    double vb = sgnpow(dd, law->b);
    double dc = oddpow(d, law->c);
    double r = cdt_rate * vb * dc;
    if (law->b != 0.0) {
        double dvb = law->b == 1.0 ? 1.0 : law->b * abspow(dd, law->b - 1.0);
        r += cdt * dvb * ddd * dc;
    }
    if (law->c != 0.0) {
        double ddc = law->c == 1.0 ? 1.0 : law->c * abspow(d, law->c - 1.0);
        r += cdt * vb * ddc * dd;
    }
    double dda = law->a == 1.0 ? 1.0 : law->a * abspow(d, law->a - 1.0);
    r += law->k * dda * dd;
    return r;
}

double cp_law_damping_power(const cp_law *law, double cdt, double d, double dd)
{
    return cdt * abspow(dd, law->b + 1.0) * oddpow(d, law->c);
}

double cp_law_force_power(const cp_law *law, double cdt, double d, double dd, double *power)
{
    double vb = sgnpow(dd, law->b);
    double dc = oddpow(d, law->c);
    /* a = c (the paper's coefficients) shares the one power of d */
    double da = law->a == law->c ? dc : oddpow(d, law->a);
    /* |d'|^(b+1) = sgn(d')|d'|^b d' */
    *power = cdt * (vb * dd) * dc;
    return cdt * vb * dc + law->k * da;
}

double cp_law_elastic_energy(const cp_law *law, double d)
{
    if (!(d > 0.0))
        return 0.0;
    return law->k * abspow(d, law->a + 1.0) / (law->a + 1.0);
}
