/*
 * crashpulse/tracefit.h — fitting the nonlinear model to a measured pulse
 * (MODEL.md "Measured pulses"): the contact law's k, c'_d (and any of the
 * exponents a, b, c, d) that minimise the squared difference between the
 * model's acceleration and the filtered measured one, over the samples of
 * the pulse, for one vehicle or both, with the masses, speeds and braking
 * of the case. The least-squares solver is GSL's gsl_multifit_nlinear
 * (trust region, Levenberg-Marquardt steps, finite-difference Jacobian);
 * k and c'_d are varied as logarithms so that they stay positive.
 *
 *     cp_tracefit_opts o;
 *     cp_tracefit_opts_default(&o);           // k and cd, the cars measured
 *     cp_tracefit fit;
 *     if (cp_tracefit_solve(solver, &c, &measured, &o, &fit, &err) != CP_OK) ...
 *     ... fit.contact.k, fit.stderr[CP_TF_K], fit.residual_rms_g ...
 *
 * The window: from first contact to CP_TRACEFIT_WINDOW times the measured
 * end of contact (two cars) or the later end of the pulses used (within the
 * records), so that a model pulse that outlasts the test's costs as much
 * as one that falls short. Residuals in g (standard gravity).
 * Standard errors: the square roots of the diagonal of s² (JᵀJ)⁻¹ at the
 * solution, s² = RSS / (n - p), for k and c'_d carried from their
 * logarithms (σ_k = k σ_ln k). They describe the fit to this pulse, not
 * the spread between tests.
 *
 * Judgement (README "Fitting the model to a measured pulse"): the fitted
 * model's own pulse, filtered and measured by the same definitions as the
 * test's (pulse.h), is set against the test's. The model does not
 * reproduce the test (poor = 1) when any of these is exceeded, for any car
 * fitted:
 *   residual RMS           > CP_TF_RMS_MAX of the largest measured |peak|;
 *   peak acceleration      off by > CP_TF_PEAK_MAX of the measured;
 *   pulse duration         off by > CP_TF_DURATION_MAX of the measured;
 *   Δv at the pulse's end  off by > CP_TF_DV_MAX of the measured;
 *   and where the test gives them (two cars, or one and a barrier):
 *   contact Δt             off by > CP_TF_DT_MAX of the measured;
 *   e                      off by > CP_TF_E_MAX (absolute).
 * A freed parameter is not determined (weak bit) when its standard error
 * exceeds its magnitude, and at the edge of its range when a bound of the
 * case's range lies within CP_TF_BOUND_SIGMAS standard errors of it (or,
 * for an exponent, within CP_TF_BOUND_FRAC of its range). Each finding is
 * a plain sentence in warnings[].
 */
#ifndef CRASHPULSE_TRACEFIT_H
#define CRASHPULSE_TRACEFIT_H

#include <stddef.h>

#include "crashpulse/case.h"
#include "crashpulse/model.h"
#include "crashpulse/pulse.h"
#include "crashpulse/status.h"

#define CP_TRACEFIT_WINDOW 1.5

#define CP_TF_RMS_MAX 0.10      /* residual RMS / largest measured |peak| */
#define CP_TF_PEAK_MAX 0.20     /* peak acceleration, relative */
#define CP_TF_DURATION_MAX 0.20 /* pulse duration (5 % of peak), relative */
#define CP_TF_DV_MAX 0.10       /* Δv at the pulse's end, relative */
#define CP_TF_DT_MAX 0.20       /* contact duration, relative */
#define CP_TF_E_MAX 0.10        /* restitution, absolute */
#define CP_TF_BOUND_SIGMAS 2.0  /* standard errors from a bound: at its edge */
#define CP_TF_BOUND_FRAC 0.01   /* of the range from a bound: at its edge */
#define CP_TF_MAX_WARN 8
#define CP_TF_WARN_LEN 1200

enum { CP_TF_K = 0, CP_TF_CD, CP_TF_A, CP_TF_B, CP_TF_C, CP_TF_D, CP_TF_NPARAM };

typedef struct cp_tracefit_opts {
    unsigned free;   /* bit (1 << CP_TF_*) for each parameter fitted; default k, cd */
    int vehicle;     /* 1 struck, 2 striking, 3 both; 0: the cars measured */
    int max_iter;    /* default 100 */
} cp_tracefit_opts;

void cp_tracefit_opts_default(cp_tracefit_opts *o);

typedef struct cp_tracefit {
    cp_contact contact;          /* the fitted law (unfitted parameters as the case's) */
    unsigned free;
    int vehicle;
    double value[CP_TF_NPARAM];  /* k, cd, a, b, c, d, SI */
    double stderr_[CP_TF_NPARAM]; /* for the fitted ones, else 0 */
    double residual_rms_g;       /* g */
    size_t n_residuals;
    double t_window;             /* s: residuals over [0, t_window] */
    int iterations, simulations;
    double dt, e;                /* the fitted model's run */
    double dt_test, e_test;      /* the measured ones (NAN where not known) */
    int dt_test_contact;         /* dt_test is a contact duration (two cars, or a
                                    barrier), else the pulse duration */
    /* The judgement (above): per car (0 struck, 1 striking; NAN for one
     * not fitted) the fitted model's pulse and the test's, by the same
     * definitions on the same filter. */
    double peak_model[2], peak_test[2];         /* m/s², signed */
    double duration_model[2], duration_test[2]; /* s */
    double dv_model[2], dv_test[2];             /* Δv at the pulse's end, m/s */
    double rms_rel;              /* residual RMS / largest measured |peak| */
    int poor;                    /* the model does not reproduce the test */
    unsigned weak;               /* bit (1 << CP_TF_*): a freed parameter not
                                    determined or at the edge of its range */
    size_t n_warnings;
    char warnings[CP_TF_MAX_WARN][CP_TF_WARN_LEN];
} cp_tracefit;

/* "k,cd,a" into bits; CP_ERR_INPUT naming an unknown parameter. */
cp_status cp_tracefit_parse_free(const char *list, unsigned *bits, cp_error *err);
const char *cp_tracefit_param_name(int i); /* "k", "cd", "a", "b", "c", "d" */

/* Fit case c's contact law to measured test m. CP_ERR_INPUT when a chosen
 * vehicle is not measured or there are fewer samples than parameters;
 * CP_ERR_UNREACHABLE when the solver does not converge. */
cp_status cp_tracefit_solve(cp_solver *s, const cp_case *c, const cp_measured *m,
                            const cp_tracefit_opts *o, cp_tracefit *out, cp_error *err);

#endif
