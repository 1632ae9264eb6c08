/* uncertainty.c — distributions of uncertain inputs, their counter-based
 * random stream and how drawn values enter a case (uncertainty.h).
 *
 * The normal CDF and its inverse are GSL's (gsl_cdf_ugaussian_*). The
 * uniform stream is written here: GSL's generators carry sequential state,
 * and seeding one per sample (the only way to make a sample independent of
 * the split) costs more than the sample's draw itself; a stateless 64-bit
 * hash of (seed, sample, slot) gives the same independence for free.
 */
#include "crashpulse/uncertainty.h"

#include <gsl/gsl_cdf.h>
#include <math.h>
#include <stddef.h>
#include <string.h>

/* ---- the stream ------------------------------------------------------------ */

/* The output function of SplitMix64 (Steele, Lea and Flood, "Fast
 * splittable pseudorandom number generators", OOPSLA 2014): a bijective
 * 64-bit mixer whose outputs for consecutive inputs pass BigCrush. */
static uint64_t unc_mix(uint64_t z)
{
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

double cp_unc_uniform(uint64_t seed, uint64_t sample, uint32_t slot)
{
    /* Three chained mixes, one per coordinate, so that nearby seeds,
     * samples and slots give unrelated words. */
    uint64_t h = unc_mix(seed + 0x9E3779B97F4A7C15ULL);
    h = unc_mix(h ^ (sample * 0x9E3779B97F4A7C15ULL + 0x632BE59BD9B4E019ULL));
    h = unc_mix(h + ((uint64_t)slot + 1u) * 0xD1B54A32D192ED03ULL);
    /* 53 bits, centred in their cell: never 0 or 1 */
    return ((double)(h >> 11) + 0.5) * 0x1.0p-53;
}

/* ---- distributions ------------------------------------------------------------ */

/* Standardised bounds of a normal (or of ln X for a lognormal). */
static void unc_norm_params(const cp_dist *d, double *mu, double *sigma)
{
    if (d->kind == CP_DIST_LOGNORMAL) {
        *mu = log(d->p[0]);
        *sigma = log(d->p[1]);
    } else {
        *mu = d->p[0];
        *sigma = d->p[1];
    }
}

static double unc_z(const cp_dist *d, double x)
{
    double mu, sigma;
    unc_norm_params(d, &mu, &sigma);
    if (d->kind == CP_DIST_LOGNORMAL) {
        if (x <= 0.0)
            return -HUGE_VAL;
        if (isinf(x))
            return HUGE_VAL;
        return (log(x) - mu) / sigma;
    }
    if (isinf(x))
        return x;
    return (x - mu) / sigma;
}

double cp_dist_cdf(const cp_dist *d, double x)
{
    switch (d->kind) {
    case CP_DIST_FIXED: return x < d->p[0] ? 0.0 : 1.0;
    case CP_DIST_UNIFORM:
        if (x <= d->p[0])
            return 0.0;
        if (x >= d->p[1])
            return 1.0;
        return (x - d->p[0]) / (d->p[1] - d->p[0]);
    case CP_DIST_TRIANGULAR: {
        double a = d->p[0], c = d->p[1], b = d->p[2];
        if (x <= a)
            return 0.0;
        if (x >= b)
            return 1.0;
        if (x <= c)
            return (x - a) * (x - a) / ((b - a) * (c - a));
        return 1.0 - (b - x) * (b - x) / ((b - a) * (b - c));
    }
    case CP_DIST_NORMAL:
    case CP_DIST_LOGNORMAL: {
        double z = unc_z(d, x);
        if (z == -HUGE_VAL)
            return 0.0;
        if (z == HUGE_VAL)
            return 1.0;
        return gsl_cdf_ugaussian_P(z);
    }
    }
    return (double)NAN;
}

/* Untruncated quantile at u in [0, 1]. */
static double unc_quantile_raw(const cp_dist *d, double u)
{
    switch (d->kind) {
    case CP_DIST_FIXED: return d->p[0];
    case CP_DIST_UNIFORM: return d->p[0] + u * (d->p[1] - d->p[0]);
    case CP_DIST_TRIANGULAR: {
        double a = d->p[0], c = d->p[1], b = d->p[2];
        double fc = (c - a) / (b - a);
        if (u <= fc)
            return a + sqrt(u * (b - a) * (c - a));
        return b - sqrt((1.0 - u) * (b - a) * (b - c));
    }
    default: return (double)NAN;
    }
}

/* Normal and lognormal: the truncated quantile in z, taken in the upper
 * tail's terms (Q = 1 - P) when the range lies above the median, so that a
 * range far out in that tail keeps its precision. */
static double unc_normal_quantile(const cp_dist *d, double p)
{
    double zlo = d->truncated ? unc_z(d, d->lo) : -HUGE_VAL;
    double zhi = d->truncated ? unc_z(d, d->hi) : HUGE_VAL;
    double z;
    if (zlo > 0.0) {
        double qlo = gsl_cdf_ugaussian_Q(zlo), qhi = zhi == HUGE_VAL ? 0.0 : gsl_cdf_ugaussian_Q(zhi);
        z = gsl_cdf_ugaussian_Qinv(qlo - p * (qlo - qhi));
    } else {
        double plo = zlo == -HUGE_VAL ? 0.0 : gsl_cdf_ugaussian_P(zlo);
        double phi = zhi == HUGE_VAL ? 1.0 : gsl_cdf_ugaussian_P(zhi);
        z = gsl_cdf_ugaussian_Pinv(plo + p * (phi - plo));
    }
    if (d->truncated) /* rounding of the CDF at the ends */
        z = fmin(fmax(z, zlo), zhi);
    double mu, sigma;
    unc_norm_params(d, &mu, &sigma);
    double x = mu + sigma * z;
    if (d->kind == CP_DIST_LOGNORMAL)
        x = exp(x);
    if (d->truncated)
        x = fmin(fmax(x, d->lo), d->hi);
    return x;
}

double cp_dist_quantile(const cp_dist *d, double p)
{
    if (d->kind == CP_DIST_NORMAL || d->kind == CP_DIST_LOGNORMAL)
        return unc_normal_quantile(d, p);
    double x = unc_quantile_raw(d, d->u_lo + p * (d->u_hi - d->u_lo));
    if (d->truncated)
        x = fmin(fmax(x, d->lo), d->hi);
    return x;
}

cp_status cp_dist_prepare(cp_dist *d, cp_error *err)
{
    for (int i = 0; i < 3; i++)
        if (!isfinite(d->p[i]))
            return cp_error_set(err, CP_ERR_INPUT, "parameters must be finite numbers");
    switch (d->kind) {
    case CP_DIST_FIXED: break;
    case CP_DIST_NORMAL:
        if (!(d->p[1] > 0.0))
            return cp_error_set(err, CP_ERR_INPUT,
                                "normal(mean, sd): expected sd > 0, found %g", d->p[1]);
        break;
    case CP_DIST_UNIFORM:
        if (!(d->p[0] < d->p[1]))
            return cp_error_set(err, CP_ERR_INPUT,
                                "uniform(lo, hi): expected lo < hi, found %g and %g", d->p[0],
                                d->p[1]);
        break;
    case CP_DIST_TRIANGULAR:
        if (!(d->p[0] <= d->p[1] && d->p[1] <= d->p[2] && d->p[0] < d->p[2]))
            return cp_error_set(err, CP_ERR_INPUT,
                                "triangular(lo, mode, hi): expected lo <= mode <= hi and lo < "
                                "hi, found %g, %g, %g", d->p[0], d->p[1], d->p[2]);
        break;
    case CP_DIST_LOGNORMAL:
        if (!(d->p[0] > 0.0))
            return cp_error_set(err, CP_ERR_INPUT,
                                "lognormal(median, factor): expected median > 0, found %g",
                                d->p[0]);
        if (!(d->p[1] > 1.0))
            return cp_error_set(err, CP_ERR_INPUT,
                                "lognormal(median, factor): expected a factor > 1 (the "
                                "geometric standard deviation), found %g", d->p[1]);
        break;
    default: return cp_error_set(err, CP_ERR_INPUT, "unknown distribution");
    }
    d->u_lo = 0.0;
    d->u_hi = 1.0;
    if (!d->truncated)
        return CP_OK;
    if (isnan(d->lo) || isnan(d->hi) || !(d->lo < d->hi))
        return cp_error_set(err, CP_ERR_INPUT,
                            "in [lo, hi]: expected lo < hi, found %g and %g", d->lo, d->hi);
    if (d->kind == CP_DIST_FIXED) {
        if (d->p[0] < d->lo || d->p[0] > d->hi)
            return cp_error_set(err, CP_ERR_INPUT,
                                "in [%g, %g]: the fixed value %g lies outside the range",
                                d->lo, d->hi, d->p[0]);
        return CP_OK;
    }
    double mass;
    if (d->kind == CP_DIST_NORMAL || d->kind == CP_DIST_LOGNORMAL) {
        double zlo = unc_z(d, d->lo), zhi = unc_z(d, d->hi);
        if (zlo > 0.0)
            mass = gsl_cdf_ugaussian_Q(zlo) - (zhi == HUGE_VAL ? 0.0 : gsl_cdf_ugaussian_Q(zhi));
        else
            mass = (zhi == HUGE_VAL ? 1.0 : gsl_cdf_ugaussian_P(zhi)) -
                   (zlo == -HUGE_VAL ? 0.0 : gsl_cdf_ugaussian_P(zlo));
    } else {
        mass = cp_dist_cdf(d, d->hi) - cp_dist_cdf(d, d->lo);
    }
    d->u_lo = cp_dist_cdf(d, d->lo);
    d->u_hi = cp_dist_cdf(d, d->hi);
    if (!(mass > 0.0))
        return cp_error_set(err, CP_ERR_INPUT,
                            "in [%g, %g]: the range holds no value of the distribution", d->lo,
                            d->hi);
    if (mass < 1e-6)
        return cp_error_set(err, CP_ERR_INPUT,
                            "in [%g, %g]: the range holds only a fraction %.2g of the "
                            "distribution; check the units and the range", d->lo, d->hi, mass);
    return CP_OK;
}

/* ---- keys ------------------------------------------------------------------ */

static const char *const unc_names[CP_UNC_KEY_COUNT] = {
    "struck.mass",   "struck.weight",   "struck.speed",   "struck.brake",
    "striking.mass", "striking.weight", "striking.speed", "striking.brake",
    "contact.k",     "contact.cd",      "contact.a",      "contact.b",
    "contact.c",     "contact.d",       "targets.dt",     "targets.e",
};

const char *cp_unc_key_name(cp_unc_key k)
{
    return (unsigned)k < CP_UNC_KEY_COUNT ? unc_names[k] : "?";
}

int cp_unc_key_find(const char *name)
{
    for (int i = 0; i < CP_UNC_KEY_COUNT; i++)
        if (strcmp(unc_names[i], name) == 0)
            return i;
    return -1;
}

/* Offset of key k's field in cp_case, or -1 for the targets. */
static long unc_off(cp_unc_key k)
{
    switch (k) {
    case CP_UNC_STRUCK_MASS:
    case CP_UNC_STRUCK_WEIGHT: return (long)offsetof(cp_case, struck.mass);
    case CP_UNC_STRUCK_SPEED: return (long)offsetof(cp_case, struck.speed);
    case CP_UNC_STRUCK_BRAKE: return (long)offsetof(cp_case, struck.brake);
    case CP_UNC_STRIKING_MASS:
    case CP_UNC_STRIKING_WEIGHT: return (long)offsetof(cp_case, striking.mass);
    case CP_UNC_STRIKING_SPEED: return (long)offsetof(cp_case, striking.speed);
    case CP_UNC_STRIKING_BRAKE: return (long)offsetof(cp_case, striking.brake);
    case CP_UNC_CONTACT_K: return (long)offsetof(cp_case, contact.k);
    case CP_UNC_CONTACT_CD: return (long)offsetof(cp_case, contact.cd);
    case CP_UNC_CONTACT_A: return (long)offsetof(cp_case, contact.a);
    case CP_UNC_CONTACT_B: return (long)offsetof(cp_case, contact.b);
    case CP_UNC_CONTACT_C: return (long)offsetof(cp_case, contact.c);
    case CP_UNC_CONTACT_D: return (long)offsetof(cp_case, contact.d);
    default: return -1;
    }
}

static int unc_is_weight(cp_unc_key k)
{
    return k == CP_UNC_STRUCK_WEIGHT || k == CP_UNC_STRIKING_WEIGHT;
}

double cp_unc_case_value(const cp_case *c, cp_unc_key k)
{
    long off = unc_off(k);
    if (off < 0)
        return (double)NAN;
    double v;
    memcpy(&v, (const char *)c + off, sizeof v);
    return unc_is_weight(k) ? v * c->g : v;
}

void cp_unc_draw(const cp_unc_spec *u, uint64_t sample, uint32_t slot0, double *x)
{
    for (size_t i = 0; i < u->n; i++) {
        const cp_dist *d = &u->in[i].dist;
        x[i] = d->kind == CP_DIST_FIXED
                   ? d->p[0]
                   : cp_dist_quantile(d, cp_unc_uniform(u->seed, sample, slot0 + (uint32_t)i));
    }
}

void cp_unc_apply(const cp_unc_spec *u, const double *x, cp_case *c, double *dt_target,
                  double *e_target)
{
    for (size_t i = 0; i < u->n; i++) {
        cp_unc_key k = u->in[i].key;
        if (k == CP_UNC_TARGET_DT) {
            if (dt_target)
                *dt_target = x[i];
            continue;
        }
        if (k == CP_UNC_TARGET_E) {
            if (e_target)
                *e_target = x[i];
            continue;
        }
        long off = unc_off(k);
        if (off < 0)
            continue;
        double v = unc_is_weight(k) ? x[i] / c->g : x[i];
        memcpy((char *)c + off, &v, sizeof v);
    }
}
