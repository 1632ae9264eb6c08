/* tracefit.c — the model fitted to a measured pulse with GSL's nonlinear
 * least squares (tracefit.h). One residual per measured sample and vehicle
 * in the window: (a_model(t) - a_test(t)) / g_n, the model's acceleration
 * taken from its history (sampled at the trace's interval, linear between
 * samples). A parameter set the model refuses (an exponent out of range)
 * gets large residuals, so that the trust region steps back. */
#include "crashpulse/tracefit.h"

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>
#include <math.h>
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
        /* the fitted model's own run */
        cp_case fin = *c;
        fin.contact = out->contact;
        x.sims++;
        cp_run r;
        cp_run_init(&r);
        st = cp_simulate(s, &fin, CP_SIM_CONTACT_ONLY, &r, err);
        if (st == CP_OK) {
            out->dt = r.dt;
            out->e = r.e;
        } else {
            cp_error_prefix(err, "fit --trace: the fitted law: ");
        }
        cp_run_free(&r);
        out->simulations = x.sims;
        out->dt_test = m->have_pair && m->pair.ended ? m->pair.dt
                       : veh == 1                    ? m->p1.duration
                       : veh == 2                    ? m->p2.duration
                                                     : (double)NAN;
        out->e_test = m->have_pair && m->pair.ended ? m->pair.e : (double)NAN;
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
