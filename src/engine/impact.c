/* impact.c — equations of motion and modes of the impact (see impact.h). */
#include "engine/impact.h"

#include <math.h>

void cp_impact_setup(cp_impact *im, const cp_case *c)
{
    cp_law_init(&im->law, &c->contact);
    im->m[0] = c->struck.mass;
    im->m[1] = c->striking.mass;
    im->inv_m[0] = 1.0 / im->m[0];
    im->inv_m[1] = 1.0 / im->m[1];
    im->drag[0] = c->struck.brake * c->g;
    im->drag[1] = c->striking.brake * c->g;
    im->fmax[0] = im->drag[0] * im->m[0];
    im->fmax[1] = im->drag[1] * im->m[1];
    im->rest_speed = c->sim.rest_speed;
    im->contact = 0;
    im->tau_p = 0.0;
    for (int i = 0; i < 2; i++) {
        im->veh[i] = CP_VEH_FREE;
        im->sgn[i] = 1.0;
    }
}

static double contact_cd(const cp_impact *im, double t, double *rate)
{
    return cp_law_cd(&im->law, t, im->tau_p, rate);
}

/* Contact force with the current mode (0 out of contact). */
static double force_at(const cp_impact *im, double t, const double *y)
{
    if (!im->contact)
        return 0.0;
    double cdt = contact_cd(im, t, NULL);
    return cp_law_force(&im->law, cdt, y[CP_Y_X2] - y[CP_Y_X1], y[CP_Y_V2] - y[CP_Y_V1]);
}

/* Acceleration of vehicle i under the push from the other car (paper Eq 4,
 * 5: m x'' = push - F_B): held at rest, sliding against f m g, or free. */
static inline double veh_accel(const cp_impact *im, int i, double push)
{
    switch (im->veh[i]) {
    case CP_VEH_STUCK: return 0.0;
    case CP_VEH_SLIDE: return push * im->inv_m[i] - im->sgn[i] * im->drag[i];
    default: return push * im->inv_m[i];
    }
}

/* Paper Eq 4, 5: m1 x1'' = F - F_B1, m2 x2'' = -F - F_B2. */
static inline void accelerations(const cp_impact *im, double force, double *a1, double *a2)
{
    *a1 = veh_accel(im, 0, force);
    *a2 = veh_accel(im, 1, -force);
}

void cp_impact_start(cp_impact *im, const double *y0)
{
    im->contact = 1;
    im->tau_p = 0.0;
    double f0 = force_at(im, 0.0, y0);
    double other[2] = {f0, -f0};
    double v[2] = {y0[CP_Y_V1], y0[CP_Y_V2]};
    for (int i = 0; i < 2; i++) {
        if (im->drag[i] == 0.0) {
            im->veh[i] = CP_VEH_FREE;
        } else if (v[i] != 0.0) {
            im->veh[i] = CP_VEH_SLIDE;
            im->sgn[i] = v[i] > 0.0 ? 1.0 : -1.0;
        } else if (fabs(other[i]) <= im->fmax[i]) {
            im->veh[i] = CP_VEH_STUCK;
        } else {
            /* a linear law starts at F = c_L d' > 0, which may already
             * overcome static friction */
            im->veh[i] = CP_VEH_SLIDE;
            im->sgn[i] = other[i] > 0.0 ? 1.0 : -1.0;
        }
    }
}

int cp_impact_rhs(const cp_impact *im, double t, const double *y, double *ydot)
{
    double f = 0.0, wd = 0.0;
    if (im->contact) {
        double cdt = contact_cd(im, t, NULL);
        double d = y[CP_Y_X2] - y[CP_Y_X1], dd = y[CP_Y_V2] - y[CP_Y_V1];
        f = cp_law_force_power(&im->law, cdt, d, dd, &wd);
    }
    double a1, a2;
    accelerations(im, f, &a1, &a2);
    ydot[CP_Y_X1] = y[CP_Y_V1];
    ydot[CP_Y_V1] = a1;
    ydot[CP_Y_X2] = y[CP_Y_V2];
    ydot[CP_Y_V2] = a2;
    ydot[CP_Y_P] = f;
    ydot[CP_Y_WD] = wd;
    /* x * 0 is a zero for every finite x and NaN for +-inf and NaN, so one
     * comparison tests all six values without a branch for each */
    double probe = f * 0.0 + wd * 0.0 + y[CP_Y_X1] * 0.0 + y[CP_Y_X2] * 0.0
                   + y[CP_Y_V1] * 0.0 + y[CP_Y_V2] * 0.0;
    return probe == 0.0 ? 0 : -1;
}

int cp_impact_creeper(const cp_impact *im)
{
    if (!im->contact || im->rest_speed <= 0.0)
        return -1;
    for (int i = 0; i < 2; i++)
        if (im->veh[i] == CP_VEH_SLIDE && im->veh[1 - i] == CP_VEH_STUCK)
            return i;
    return -1;
}

/* dF/dt in contact for damping coefficient cdt (rate: its time derivative),
 * force f, crush d and rate dd. */
static double force_rate(const cp_impact *im, double cdt, double rate, double f, double d,
                         double dd)
{
    double a1, a2;
    accelerations(im, f, &a1, &a2);
    return cp_law_force_rate(&im->law, cdt, rate, d, dd, a2 - a1);
}

/* dF/dt mapped through x / (1 + |x|): that keeps the sign, is monotone and
 * maps the +-inf that exponents below 1 give at d = 0 to +-1 (NaN counts
 * as rising). */
static double peak_map(const cp_impact *im, double fr)
{
    double xr = fr / (im->law.k * 1e-3);
    return isnan(xr) ? 1.0 : isinf(xr) ? copysign(1.0, xr) : xr / (1.0 + fabs(xr));
}

double cp_impact_force_rate(const cp_impact *im, double t, const double *y)
{
    if (!im->contact)
        return 0.0;
    double d = y[CP_Y_X2] - y[CP_Y_X1], dd = y[CP_Y_V2] - y[CP_Y_V1];
    double rate;
    double cdt = contact_cd(im, t, &rate);
    return force_rate(im, cdt, rate, cp_law_force(&im->law, cdt, d, dd), d, dd);
}

double cp_impact_peak_fn(const cp_impact *im, double t, const double *y)
{
    return im->contact ? peak_map(im, cp_impact_force_rate(im, t, y)) : 1.0;
}

static void roots(const cp_impact *im, double t, const double *y, double *g, int peak)
{
    double d = y[CP_Y_X2] - y[CP_Y_X1], dd = y[CP_Y_V2] - y[CP_Y_V1];
    double v[2] = {y[CP_Y_V1], y[CP_Y_V2]};
    for (int r = 0; r < CP_NROOT; r++)
        g[r] = 1.0;
    double f = 0.0;
    if (im->contact) {
        double rate;
        double cdt = contact_cd(im, t, &rate);
        f = cp_law_force(&im->law, cdt, d, dd);
        g[CP_R_DDELTA] = dd;
        g[CP_R_FORCE] = cp_law_force_per_crush(&im->law, cdt, d, dd);
        g[CP_R_CRUSH] = d;
        if (peak)
            g[CP_R_PEAKF] = peak_map(im, force_rate(im, cdt, rate, f, d, dd));
    } else {
        /* Would the law push again? c_d(t) keeps its clock from first
         * contact (MODEL.md), so F = 0 at separation and this starts at 0. */
        g[CP_R_FORCE] = cp_law_force_per_crush(&im->law, contact_cd(im, t, NULL), d, dd);
        g[CP_R_CRUSH] = d;
    }
    for (int i = 0; i < 2; i++) {
        if (im->veh[i] == CP_VEH_SLIDE)
            g[CP_R_VEH1 + i] = v[i];
        else if (im->veh[i] == CP_VEH_STUCK && im->contact)
            g[CP_R_VEH1 + i] = fabs(f) - im->fmax[i];
    }
    int cr = cp_impact_creeper(im);
    if (cr >= 0)
        g[CP_R_REST] = fabs(v[cr]) - im->rest_speed;
}

void cp_impact_roots(const cp_impact *im, double t, const double *y, double *g)
{
    roots(im, t, y, g, 1);
}

void cp_impact_event_roots(const cp_impact *im, double t, const double *y, double *g)
{
    roots(im, t, y, g, 0);
}

void cp_impact_root_dirs(const cp_impact *im, int *dir)
{
    for (int r = 0; r < CP_NROOT; r++)
        dir[r] = 0;
    if (im->contact) {
        dir[CP_R_DDELTA] = -1;
        dir[CP_R_FORCE] = -1;
        dir[CP_R_CRUSH] = -1;
        dir[CP_R_PEAKF] = -1;
    } else {
        dir[CP_R_FORCE] = 1;
        dir[CP_R_CRUSH] = 1;
    }
    for (int i = 0; i < 2; i++) {
        if (im->veh[i] == CP_VEH_SLIDE)
            dir[CP_R_VEH1 + i] = im->sgn[i] > 0.0 ? -1 : 1;
        else if (im->veh[i] == CP_VEH_STUCK && im->contact)
            dir[CP_R_VEH1 + i] = 1;
    }
    if (cp_impact_creeper(im) >= 0)
        dir[CP_R_REST] = -1;
}

unsigned cp_impact_root_mask(const cp_impact *im)
{
    /* the same cases as cp_impact_roots */
    unsigned m = (1u << CP_R_FORCE) | (1u << CP_R_CRUSH);
    if (im->contact)
        m |= (1u << CP_R_DDELTA) | (1u << CP_R_PEAKF);
    for (int i = 0; i < 2; i++)
        if (im->veh[i] == CP_VEH_SLIDE || (im->veh[i] == CP_VEH_STUCK && im->contact))
            m |= 1u << (CP_R_VEH1 + i);
    if (cp_impact_creeper(im) >= 0)
        m |= 1u << CP_R_REST;
    return m;
}

void cp_impact_eval(const cp_impact *im, double t, const double *y, cp_impact_point *p)
{
    p->force = force_at(im, t, y);
    accelerations(im, p->force, &p->a1, &p->a2);
    p->delta = y[CP_Y_X2] - y[CP_Y_X1];
    p->ddelta = y[CP_Y_V2] - y[CP_Y_V1];
}

cp_event_kind cp_impact_vehicle_event(cp_impact *im, int i, double t, double *y)
{
    double f = force_at(im, t, y);
    double other = i == 0 ? f : -f;
    int vi = i == 0 ? CP_Y_V1 : CP_Y_V2;
    if (im->veh[i] == CP_VEH_STUCK) {
        im->veh[i] = CP_VEH_SLIDE;
        im->sgn[i] = other > 0.0 ? 1.0 : -1.0;
        return CP_EV_BREAKAWAY;
    }
    /* Speed reached 0: static friction holds while the other forces stay
     * within f m g (MODEL.md); otherwise it slides on the other way. */
    y[vi] = 0.0;
    if (fabs(other) <= im->fmax[i]) {
        im->veh[i] = CP_VEH_STUCK;
        return CP_EV_STOP;
    }
    im->veh[i] = CP_VEH_SLIDE;
    im->sgn[i] = other > 0.0 ? 1.0 : -1.0;
    return CP_EV_REVERSE;
}

int cp_impact_at_rest(const cp_impact *im, int i)
{
    return im->veh[i] == CP_VEH_STUCK;
}

int cp_impact_vehicle_due(const cp_impact *im, int i, double t, const double *y)
{
    double v = i == 0 ? y[CP_Y_V1] : y[CP_Y_V2];
    if (im->veh[i] == CP_VEH_SLIDE)
        return v * im->sgn[i] <= 0.0;
    if (im->veh[i] == CP_VEH_STUCK && im->contact)
        return fabs(force_at(im, t, y)) > im->fmax[i];
    return 0;
}

/* Free motion of vehicle i out of contact: speed v now, a constant
 * deceleration a towards rest (signed as v; 0: none) until ts (HUGE_VAL:
 * never), then at rest. */
typedef struct free_veh {
    double v, a, ts;
} free_veh;

static free_veh free_motion(const cp_impact *im, int i, double v)
{
    free_veh f = {v, 0.0, HUGE_VAL};
    if (im->veh[i] == CP_VEH_STUCK) {
        f.v = 0.0;
        f.ts = 0.0;
    } else if (im->veh[i] == CP_VEH_SLIDE && im->drag[i] > 0.0) {
        f.a = im->sgn[i] * im->drag[i];
        f.ts = fmax(0.0, v * im->sgn[i]) / im->drag[i];
    }
    return f;
}

static double free_speed(const free_veh *f, double tau)
{
    return tau < f->ts ? f->v - f->a * tau : 0.0;
}

static double free_dist(const free_veh *f, double tau)
{
    double s = tau < f->ts ? tau : f->ts;
    return f->v * s - 0.5 * f->a * s * s;
}

static double free_accel(const free_veh *f, double tau)
{
    return tau < f->ts ? -f->a : 0.0;
}

/* Smallest s in (0, len] with d0 + d1 s + d2 s^2 / 2 = 0, or -1. */
static double first_root(double d0, double d1, double d2, double len)
{
    double best = -1.0;
    if (d2 == 0.0) {
        if (d1 != 0.0) {
            double s = -d0 / d1;
            if (s > 0.0 && s <= len)
                best = s;
        }
        return best;
    }
    double a = 0.5 * d2, disc = d1 * d1 - 4.0 * a * d0;
    if (disc < 0.0)
        return -1.0;
    double q = -0.5 * (d1 + copysign(sqrt(disc), d1));
    double r[2] = {q / a, q != 0.0 ? d0 / q : -1.0};
    for (int k = 0; k < 2; k++)
        if (r[k] > 0.0 && r[k] <= len && (best < 0.0 || r[k] < best))
            best = r[k];
    return best;
}

/* Below this the crush is taken to be 0: the rounding of positions of a
 * metre or so, far below any crush the law acts on. */
#define CP_FREE_CRUSH_EPS 1e-9

double cp_impact_recontact_check(const cp_impact *im, double t, const double *y,
                                 double t_end)
{
    double H = t_end - t;
    if (!(H > 0.0))
        return -1.0;
    free_veh f[2] = {free_motion(im, 0, y[CP_Y_V1]), free_motion(im, 1, y[CP_Y_V2])};
    double d0 = y[CP_Y_X2] - y[CP_Y_X1];
    /* the pieces of constant acceleration: breaks at the stops */
    double br[4];
    int nb = 0;
    br[nb++] = 0.0;
    double s1 = fmin(f[0].ts, f[1].ts), s2 = fmax(f[0].ts, f[1].ts);
    if (s1 > 0.0 && s1 < H)
        br[nb++] = s1;
    if (s2 > 0.0 && s2 < H && s2 > s1)
        br[nb++] = s2;
    br[nb++] = H;
    if (d0 > CP_FREE_CRUSH_EPS) {
        /* Still overlapping, where the law may push again: F / d^m =
         * c_d(t) sgn(d') |d'|^b d^(c-m) + k d^(a-m), m = min(a, c), is 0 at
         * separation. With c <= a it is c_d |d'|^b - k d^(a-c) while d' < 0,
         * and it cannot rise back to 0 while c_d(t) does not fall (d >= 0)
         * and the bumpers part ever faster or as fast (d'' <= 0) as the
         * crush shrinks: then only a later approach could bring them
         * together again, which the maxima below decide. Otherwise ask
         * again where the crush reaches 0. */
        double t0 = -1.0;
        int falls = 1; /* d' < 0 and not rising up to t0 */
        for (int k = 0; k + 1 < nb && t0 < 0.0; k++) {
            double p = br[k], q = br[k + 1];
            double dp = d0 + free_dist(&f[1], p) - free_dist(&f[0], p);
            double vp = free_speed(&f[1], p) - free_speed(&f[0], p);
            double ap = free_accel(&f[1], p) - free_accel(&f[0], p);
            falls = falls && vp < 0.0 && ap <= 0.0;
            double s = first_root(dp, vp, ap, q - p);
            if (s > 0.0)
                t0 = p + s;
        }
        const cp_law *law = &im->law;
        int parts = falls && law->c <= law->a && law->b >= 0.0 &&
                    (law->d >= 0.0 || im->tau_p <= 0.0);
        if (!parts)
            return t0 > 0.0 ? t + t0 : t_end;
    }
    /* apart (or touching): the local maxima of d after t, where d' turns
     * from + to -, and the end if d still rises there */
    for (int k = 0; k + 1 < nb; k++) {
        double p = br[k], q = br[k + 1];
        double vp = free_speed(&f[1], p) - free_speed(&f[0], p);
        double vq = free_speed(&f[1], q) - free_speed(&f[0], q);
        double tau = -1.0;
        if (vp > 0.0 && vq <= 0.0)
            tau = p + (q - p) * vp / (vp - vq); /* d' is linear on the piece */
        else if (vq > 0.0 && k + 2 == nb)
            tau = q;
        if (tau > 0.0 && d0 + free_dist(&f[1], tau) - free_dist(&f[0], tau) > 0.0)
            return t_end;
    }
    return -1.0;
}
