/* tracefit.c — the model fitted to a measured pulse with GSL's nonlinear
 * least squares (tracefit.h). One residual per measured sample and vehicle
 * in the window: (a_model(t) - a_test(t)) / g_n, the model's acceleration
 * taken from its history (sampled at the trace's interval, linear between
 * samples). A parameter set the model refuses (an exponent out of range)
 * gets large residuals, so that the trust region steps back. */
#include "crashpulse/tracefit.h"
#include "crashpulse/textlist.h"

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#define TF_GN 9.80665
#define TF_PENALTY 1e3 /* g: residual of a refused parameter set */

static const char *const tf_names[CP_TF_NPARAM] = {"k", "cd", "a", "b", "c", "d"};

const char *cp_tracefit_param_name(int i)
{
    return i >= 0 && i < CP_TF_NPARAM ? tf_names[i] : "?";
}

void cp_tracefit_opts_default(cp_tracefit_opts *o)
{
    o->free = (1u << CP_TF_K) | (1u << CP_TF_CD);
    o->vehicle = 0;
    o->max_iter = 100;
}

cp_status cp_tracefit_parse_free(const char *list, unsigned *bits, cp_error *err)
{
    *bits = 0;
    const char *p = list;
    while (p && *p) {
        size_t n = strcspn(p, ",");
        int found = -1;
        for (int i = 0; i < CP_TF_NPARAM; i++)
            if (strlen(tf_names[i]) == n && strncmp(p, tf_names[i], n) == 0)
                found = i;
        if (found < 0)
            return cp_error_set(err, CP_ERR_INPUT,
                                "unknown parameter '%.*s'; expected a list of k, cd, a, b, c, d",
                                (int)n, p);
        *bits |= 1u << found;
        p += n;
        if (*p == ',')
            p++;
    }
    if (!*bits)
        return cp_error_set(err, CP_ERR_INPUT, "expected at least one of k, cd, a, b, c, d");
    return CP_OK;
}

typedef struct tf_ctx {
    cp_solver *s;
    cp_case work;
    cp_run run;
    const cp_measured *m;
    int vehicle;
    unsigned free;
    int idx[CP_TF_NPARAM]; /* parameter of each unknown */
    size_t p;
    const cp_pulse *q[2];
    size_t i0[2], cnt[2]; /* samples of each pulse in the window */
    int sims;
    cp_status last;
    cp_error *err;
} tf_ctx;

static double *tf_field(cp_contact *k, int i)
{
    double *f[CP_TF_NPARAM] = {&k->k, &k->cd, &k->a, &k->b, &k->c, &k->d};
    return f[i];
}

static void tf_set(tf_ctx *x, const gsl_vector *v)
{
    for (size_t j = 0; j < x->p; j++) {
        int i = x->idx[j];
        double u = gsl_vector_get(v, j);
        *tf_field(&x->work.contact, i) = i <= CP_TF_CD ? exp(u) : u;
    }
}

/* Model acceleration of vehicle v (1, 2) at t from the run's history. */
static double tf_model_accel(const cp_history *h, int v, double t, size_t *hint)
{
    const double *y = v == 1 ? h->a1 : h->a2;
    size_t j = *hint;
    while (j + 2 < h->n && h->t[j + 1] < t)
        j++;
    *hint = j;
    if (t <= h->t[0])
        return y[0];
    if (t >= h->t[h->n - 1])
        return y[h->n - 1];
    double t0 = h->t[j], t1 = h->t[j + 1];
    double u = t1 > t0 ? (t - t0) / (t1 - t0) : 0.0;
    return y[j] + u * (y[j + 1] - y[j]);
}

static int tf_f(const gsl_vector *v, void *data, gsl_vector *f)
{
    tf_ctx *x = data;
    tf_set(x, v);
    x->sims++;
    cp_error e2;
    cp_status st = cp_case_validate(&x->work, NULL) == CP_OK
                       ? cp_simulate(x->s, &x->work, CP_SIM_HISTORY, &x->run, &e2)
                       : CP_ERR_INPUT;
    size_t r = 0;
    for (int k = 0; k < 2; k++) {
        if (!x->q[k])
            continue;
        size_t hint = 0;
        for (size_t i = 0; i < x->cnt[k]; i++) {
            size_t si = x->i0[k] + i;
            double t = cp_pulse_time(x->q[k], si);
            double res = TF_PENALTY;
            if (st == CP_OK)
                res = (tf_model_accel(&x->run.hist, k + 1, t, &hint) - x->q[k]->a[si]) / TF_GN;
            gsl_vector_set(f, r++, res);
        }
    }
    return GSL_SUCCESS;
}

/* A sentence into the fit's warnings. */
static void tf_warn(cp_tracefit *out, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

static void tf_warn(cp_tracefit *out, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    cp_textlist_vadd(&out->warnings[0][0], CP_TF_WARN_LEN, CP_TF_MAX_WARN, &out->n_warnings, fmt,
                     ap);
    va_end(ap);
}


static double tf_rel(double model, double test)
{
    return test != 0.0 ? fabs(model - test) / fabs(test) : (double)INFINITY;
}

/* Append to why "[who ]name M unit against T unit[ measured], N % off
 * (limit L %)" when the model's value is more than limit (relative) off
 * the test's; values are shown divided by scale, with dec decimals. */
static void tf_off(char *why, size_t n, const char *who, const char *name, double model,
                     double test, double scale, int dec, const char *unit, const char *measured,
                     double limit)
{
    double rel = tf_rel(model, test);
    if (!(rel > limit))
        return;
    cp_text_append(why, n, "%s%s%s%s %.*f %s against %.*f %s%s, %.0f %% off (limit %.0f %%)",
                   why[0] ? "; " : "", who, who[0] ? " " : "", name, dec, model / scale, unit,
                   dec, test / scale, unit, measured, 100.0 * rel, 100.0 * limit);
}

/* The fitted model's pulse of car k (0, 1) measured as the test's pulse q:
 * its acceleration on q's sample grid from first contact, with q's
 * filter and first contact at 0. */
static cp_status tf_model_pulse(const cp_run *r, int k, const cp_pulse *q, cp_pulse *out,
                                cp_error *err)
{
    const cp_history *h = &r->hist;
    if (h->n < 2)
        return cp_error_set(err, CP_ERR_INTERNAL, "fit --trace: the fitted run has no history");
    double t_last = fmin(h->t[h->n - 1], cp_pulse_time(q, q->n - 1));
    size_t n = (size_t)floor(t_last / q->dt + 1e-9) + 1;
    if (n < 4)
        n = 4;
    cp_trace tr;
    cp_trace_init(&tr);
    cp_status st = cp_trace_alloc(&tr, n, err);
    if (st != CP_OK)
        return st;
    snprintf(tr.source, sizeof tr.source, "the fitted model");
    snprintf(tr.channel, sizeof tr.channel, "model");
    tr.t0 = 0.0;
    tr.dt = q->dt;
    size_t hint = 0;
    for (size_t i = 0; i < n; i++)
        tr.a[i] = tf_model_accel(h, k + 1, (double)i * q->dt, &hint);
    cp_pulse_opts o;
    cp_pulse_opts_default(&o);
    o.cfc = q->cfc;
    o.variant = q->variant;
    o.ends = q->ends;
    o.t0_set = 1;
    o.t0 = 0.0;
    st = cp_pulse_make(&tr, &o, out, err);
    cp_trace_free(&tr);
    return st;
}

/* The judgement of tracefit.h. */
static cp_status tf_judge(const tf_ctx *x, const cp_run *r, cp_tracefit *out,
                          cp_error *err)
{
    const double gn = TF_GN;
    char why[1100] = "";
    double pmax = 0.0;
    for (int k = 0; k < 2; k++) {
        out->peak_model[k] = out->peak_test[k] = (double)NAN;
        out->duration_model[k] = out->duration_test[k] = (double)NAN;
        out->dv_model[k] = out->dv_test[k] = (double)NAN;
    }
    static const char *const who[2] = {"struck car", "striking car"};
    int both = x->q[0] && x->q[1];
    for (int k = 0; k < 2; k++) {
        const cp_pulse *q = x->q[k];
        if (!q)
            continue;
        out->peak_test[k] = q->peak_accel;
        out->duration_test[k] = q->duration;
        out->dv_test[k] = q->dv_end;
        pmax = fmax(pmax, fabs(q->peak_accel));
        cp_pulse mp;
        cp_pulse_init(&mp);
        cp_error merr;
        cp_status st = tf_model_pulse(r, k, q, &mp, &merr);
        if (st == CP_ERR_NOMEM) {
            cp_pulse_free(&mp);
            *err = merr;
            return st;
        }
        if (st != CP_OK) {
            /* a model pulse with nothing to measure (no acceleration of
             * this car at all) reproduces nothing */
            cp_pulse_free(&mp);
            cp_text_append(why, sizeof why, "%sthe fitted model's %s pulse cannot be measured (%s)",
                   why[0] ? "; " : "", who[k], merr.msg);
            continue;
        }
        out->peak_model[k] = mp.peak_accel;
        out->duration_model[k] = mp.duration;
        out->dv_model[k] = mp.dv_end;
        cp_pulse_free(&mp);
        const char *w = both ? who[k] : "";
        tf_off(why, sizeof why, w, "peak", out->peak_model[k], out->peak_test[k], gn, 1, "g",
                 " measured", CP_TF_PEAK_MAX);
        tf_off(why, sizeof why, w, "pulse duration", out->duration_model[k],
                 out->duration_test[k], 1.0, 4, "s", "", CP_TF_DURATION_MAX);
        tf_off(why, sizeof why, w, "Δv", out->dv_model[k], out->dv_test[k], 1.0, 2, "m/s", "",
                 CP_TF_DV_MAX);
    }
    out->rms_rel = pmax > 0.0 ? out->residual_rms_g * gn / pmax : (double)INFINITY;
    if (out->rms_rel > CP_TF_RMS_MAX) {
        char head[200];
        snprintf(head, sizeof head, "residual RMS %.2f g, %.0f %% of the measured peak (limit %.0f %%)",
                 out->residual_rms_g, 100.0 * out->rms_rel, 100.0 * CP_TF_RMS_MAX);
        /* first in the list */
        char rest[sizeof why];
        snprintf(rest, sizeof rest, "%s", why);
        snprintf(why, sizeof why, "%s%s%s", head, rest[0] ? "; " : "", rest);
    }
    if (out->dt_test_contact && tf_rel(out->dt, out->dt_test) > CP_TF_DT_MAX)
        cp_text_append(why, sizeof why, "%scontact duration %.4f s against %.4f s, %.0f %% off (limit "
                                "%.0f %%)",
               why[0] ? "; " : "", out->dt, out->dt_test, 100.0 * tf_rel(out->dt, out->dt_test),
               100.0 * CP_TF_DT_MAX);
    if (isfinite(out->e_test) && fabs(out->e - out->e_test) > CP_TF_E_MAX)
        cp_text_append(why, sizeof why, "%se %.3f against %.3f measured (limit ± %.2f)",
               why[0] ? "; " : "",
               out->e, out->e_test, CP_TF_E_MAX);
    /* the names of the freed parameters, for the sentence */
    char names[64] = "";
    int nf = (int)x->p, k2 = 0;
    for (size_t j = 0; j < x->p; j++) {
        int i = x->idx[j];
        cp_text_append(names, sizeof names, "%s%s", k2 == 0 ? "" : k2 == nf - 1 ? " and " : ", ",
               i == CP_TF_CD ? "c′d" : tf_names[i]);
        k2++;
    }
    out->poor = why[0] != 0;
    if (out->poor)
        tf_warn(out,
                "The model does not reproduce this test: %s. The fitted %s %s the closest the "
                "model comes, not a description of the test.",
                why, names, nf == 1 ? "is" : "are");
    /* parameters not determined, or at the edge of their range */
    static const double lo[CP_TF_NPARAM] = {0.0, 0.0, CP_CASE_A_MIN, 0.0, 0.0, 0.0};
    static const double hi[CP_TF_NPARAM] = {CP_CASE_K_MAX, CP_CASE_CD_MAX, CP_CASE_A_MAX,
                                            CP_CASE_B_MAX, CP_CASE_C_MAX, CP_CASE_D_MAX};
    for (size_t j = 0; j < x->p; j++) {
        int i = x->idx[j];
        double v = out->value[i], sd = out->stderr_[i];
        const char *nm = i == CP_TF_CD ? "c′d" : tf_names[i];
        if (!(sd <= fabs(v))) {
            out->weak |= 1u << i;
            tf_warn(out,
                    "%s = %.4g is not determined by this test: its standard error (%.2g) is "
                    "larger than the value itself.",
                    nm, v, sd);
            continue;
        }
        /* k and c'd span decades: only their standard errors say what is near */
        double edge = i <= CP_TF_CD
                          ? CP_TF_BOUND_SIGMAS * sd
                          : fmax(CP_TF_BOUND_SIGMAS * sd, CP_TF_BOUND_FRAC * (hi[i] - lo[i]));
        for (int b = 0; b < 2; b++) {
            double bound = b ? hi[i] : lo[i];
            if (fabs(v - bound) <= edge) {
                out->weak |= 1u << i;
                tf_warn(out,
                        "%s = %.4g is at the edge of its range [%g, %g] (within %g standard "
                        "errors of %g): the fit pushes it as far as the model allows, so the "
                        "value says more about the range than about the test.",
                        nm, v, lo[i], hi[i], CP_TF_BOUND_SIGMAS, bound);
                break;
            }
        }
    }
    return CP_OK;
}

cp_status cp_tracefit_solve(cp_solver *s, const cp_case *c, const cp_measured *m,
                            const cp_tracefit_opts *o, cp_tracefit *out, cp_error *err)
{
    memset(out, 0, sizeof *out);
    cp_tracefit_opts def;
    cp_tracefit_opts_default(&def);
    if (!o)
        o = &def;
    int veh = o->vehicle ? o->vehicle : (m->have1 ? 1 : 0) | (m->have2 ? 2 : 0);
    if (((veh & 1) && !m->have1) || ((veh & 2) && !m->have2) || !veh)
        return cp_error_set(err, CP_ERR_INPUT,
                            "fit --trace: the %s car's pulse is not measured (give "
                            "experiment.%s.channel)",
                            (veh & 1) && !m->have1 ? "struck" : "striking",
                            (veh & 1) && !m->have1 ? "struck" : "striking");
    tf_ctx x;
    memset(&x, 0, sizeof x);
    x.s = s;
    x.work = *c;
    x.m = m;
    x.vehicle = veh;
    x.free = o->free;
    x.err = err;
    for (int i = 0; i < CP_TF_NPARAM; i++)
        if (o->free & (1u << i))
            x.idx[x.p++] = i;
    /* the window: to the measured end of contact, or of the pulses used */
    double tw = 0.0;
    if (m->have_pair && m->pair.ended && veh == 3)
        tw = m->pair.dt;
    else {
        if (veh & 1)
            tw = fmax(tw, m->p1.t_end);
        if (veh & 2)
            tw = fmax(tw, m->p2.t_end);
    }
    /* half as long again, so that a model pulse outlasting the test's costs */
    tw *= CP_TRACEFIT_WINDOW;
    size_t nres = 0;
    for (int k = 0; k < 2; k++) {
        if (!(veh & (1 << k)))
            continue;
        const cp_pulse *q = k == 0 ? &m->p1 : &m->p2;
        x.q[k] = q;
        size_t i = 0;
        while (i < q->n && cp_pulse_time(q, i) < 0.0)
            i++;
        x.i0[k] = i;
        while (i < q->n && cp_pulse_time(q, i) <= tw)
            i++;
        x.cnt[k] = i - x.i0[k];
        nres += x.cnt[k];
    }
    if (nres <= x.p)
        return cp_error_set(err, CP_ERR_INPUT,
                            "fit --trace: %zu measured samples in the pulse, fewer than needed "
                            "for %zu parameters",
                            nres, x.p);
    /* histories as fine as the data, a little past the window */
    double dts = x.q[0] ? x.q[0]->dt : x.q[1]->dt;
    x.work.sim.sample = dts;
    x.work.sim.t_end = fmax(tw + 10.0 * dts, 2.0 * dts);
    cp_run_init(&x.run);

    gsl_vector *v0 = gsl_vector_alloc(x.p);
    gsl_multifit_nlinear_parameters fp = gsl_multifit_nlinear_default_parameters();
    /* finite differences well above the integrator's relative noise (rtol) */
    fp.h_df = 1e-5;
    gsl_multifit_nlinear_workspace *w =
        v0 ? gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &fp, nres, x.p) : NULL;
    gsl_matrix *cov = gsl_matrix_alloc(x.p, x.p);
    if (!v0 || !w || !cov) {
        gsl_vector_free(v0);
        gsl_multifit_nlinear_free(w);
        gsl_matrix_free(cov);
        cp_run_free(&x.run);
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory for the fit");
    }
    for (size_t j = 0; j < x.p; j++) {
        int i = x.idx[j];
        double val = *tf_field(&x.work.contact, i);
        gsl_vector_set(v0, j, i <= CP_TF_CD ? log(val) : val);
    }
    gsl_multifit_nlinear_fdf fdf;
    memset(&fdf, 0, sizeof fdf);
    fdf.f = tf_f;
    fdf.df = NULL;
    fdf.n = nres;
    fdf.p = x.p;
    fdf.params = &x;
    gsl_error_handler_t *old = gsl_set_error_handler_off();
    int info = 0;
    int rc = gsl_multifit_nlinear_init(v0, &fdf, w);
    if (rc == GSL_SUCCESS)
        rc = gsl_multifit_nlinear_driver((size_t)o->max_iter, 1e-8, 1e-8, 1e-10, NULL, NULL,
                                         &info, w);
    cp_status st = CP_OK;
    if (rc != GSL_SUCCESS && rc != GSL_EMAXITER)
        st = cp_error_set(err, CP_ERR_UNREACHABLE,
                          "fit --trace: the least-squares search stopped after %zu iterations "
                          "without finding a law that fits better (try other starting values "
                          "of k and c'd in the case, or fewer free parameters)",
                          gsl_multifit_nlinear_niter(w));
    else if (rc == GSL_EMAXITER)
        st = cp_error_set(err, CP_ERR_UNREACHABLE,
                          "fit --trace: no convergence within %d iterations", o->max_iter);
    if (st == CP_OK) {
        const gsl_vector *xs = gsl_multifit_nlinear_position(w);
        const gsl_vector *fs = gsl_multifit_nlinear_residual(w);
        gsl_matrix *J = gsl_multifit_nlinear_jac(w);
        gsl_multifit_nlinear_covar(J, 0.0, cov);
        double rss;
        gsl_blas_ddot(fs, fs, &rss);
        double s2 = rss / (double)(nres - x.p);
        tf_set(&x, xs);
        out->contact = x.work.contact;
        for (int i = 0; i < CP_TF_NPARAM; i++)
            out->value[i] = *tf_field(&out->contact, i);
        for (size_t j = 0; j < x.p; j++) {
            int i = x.idx[j];
            double sd = sqrt(s2 * gsl_matrix_get(cov, j, j));
            out->stderr_[i] = i <= CP_TF_CD ? out->value[i] * sd : sd;
        }
        out->residual_rms_g = sqrt(rss / (double)nres);
        out->n_residuals = nres;
        out->t_window = tw;
        out->iterations = (int)gsl_multifit_nlinear_niter(w);
        out->free = x.free;
        out->vehicle = veh;
        /* the fitted model's own run, sampled as the test, over the test's
         * record after first contact: its pulse is measured as the test's */
        cp_case fin = *c;
        fin.contact = out->contact;
        fin.sim.sample = dts;
        double t_rec = 0.0;
        for (int k = 0; k < 2; k++)
            if (x.q[k])
                t_rec = fmax(t_rec, cp_pulse_time(x.q[k], x.q[k]->n - 1));
        /* to the record's end, but no longer than the judgement needs (a
         * few windows) nor than a history may hold */
        fin.sim.t_end = fmax(fmin(t_rec, fmin(4.0 * tw, 1.5e6 * dts)), 2.0 * dts);
        x.sims++;
        cp_run r;
        cp_run_init(&r);
        st = cp_simulate(s, &fin, CP_SIM_HISTORY, &r, err);
        if (st == CP_OK) {
            out->dt = r.dt;
            out->e = r.e;
        } else {
            cp_error_prefix(err, "fit --trace: the fitted law: ");
        }
        out->simulations = x.sims;
        out->dt_test_contact = m->have_pair && m->pair.ended;
        out->dt_test = m->have_pair && m->pair.ended ? m->pair.dt
                       : veh == 1                    ? m->p1.duration
                       : veh == 2                    ? m->p2.duration
                                                     : (double)NAN;
        out->e_test = m->have_pair && m->pair.ended ? m->pair.e : (double)NAN;
        if (st == CP_OK)
            st = tf_judge(&x, &r, out, err);
        cp_run_free(&r);
        if (st == CP_OK && !isfinite(out->residual_rms_g))
            st = cp_error_set(err, CP_ERR_UNREACHABLE, "fit --trace: the residual is not finite");
        if (st == CP_OK && out->residual_rms_g >= 0.5 * TF_PENALTY)
            st = cp_error_set(err, CP_ERR_UNREACHABLE,
                              "fit --trace: ended on a contact law the model cannot run");
    }
    gsl_set_error_handler(old);
    gsl_vector_free(v0);
    gsl_multifit_nlinear_free(w);
    gsl_matrix_free(cov);
    cp_run_free(&x.run);
    (void)info;
    return st;
}
