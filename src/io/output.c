/* output.c — results as a Table 1 style text table, JSON and CSV (see
 * output.h; the README documents the JSON keys and CSV columns).
 *
 * Everything is SI except the table, which prints accelerations in g (the
 * case's g, as the paper divides by its own g) and the friction impulses and
 * coefficients in the units the paper uses; on request it prints US
 * customary units instead of or beside the SI ones (cp_output_table_units).
 * JSON carries full precision (17 significant digits) and maps a non-finite
 * number to null, since JSON has no NaN.
 */
#include "crashpulse/output.h"
#include "crashpulse/pulse.h"

#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "crashpulse/numfmt.h"
#include "crashpulse/units.h"

#ifndef CP_VERSION
#define CP_VERSION "unknown"
#endif

#define OUT_DASH "\xe2\x80\x94" /* U+2014, "no value" */

/* ---- numbers for people ------------------------------------------------------ */

/* Three significant figures as the paper prints them, with at most maxdec
 * decimals (so that 1e-17 prints as 0.000, not 1.00e-17) and no "-0.000". */
static void out_num(char *buf, size_t n, double x, int maxdec)
{
    cp_format_fixed(x, cp_format_sig_decimals(x, 3, maxdec), 0, OUT_DASH, buf, n);
}

/* Display width of UTF-8 text: one column per code point. */
static size_t out_width(const char *s)
{
    size_t w = 0;
    for (; *s; s++)
        if (((unsigned char)*s & 0xC0) != 0x80)
            w++;
    return w;
}

static void out_pad(FILE *f, const char *s, size_t width, int right)
{
    size_t w = out_width(s);
    size_t pad = w < width ? width - w : 0;
    if (right)
        fprintf(f, "%*s%s", (int)pad, "", s);
    else
        fprintf(f, "%s%*s", s, (int)pad, "");
}

/* ---- the table ----------------------------------------------------------------- */

enum { COL_EXP, COL_NL, COL_LA, COL_LB, COL_MOM, NCOL };

/* What a row measures, for its US customary row: speeds go to mph, impulses
 * to lbf·s, lengths to in, forces to lbf. Times stay in s, accelerations in
 * g and ratios are plain numbers in both systems (OUT_Q_SAME). */
typedef enum { OUT_Q_SAME, OUT_Q_SPEED, OUT_Q_IMPULSE, OUT_Q_LENGTH, OUT_Q_FORCE, OUT_NQ } out_qty;

static const char *const out_us_unit[OUT_NQ] = {NULL, "mph", "lbf·s", "in", "lbf"};

/* Factors f with value_in_unit = si / f, from cp_units_factor so that the
 * exact definitions of the units live in one place. */
typedef struct out_us {
    double q[OUT_NQ]; /* by out_qty; q[OUT_Q_SAME] = 1 */
    double mass;      /* lb */
    double stiffness; /* lb/ft */
    double damping;   /* lb·s/ft: c_L is a force per speed, lbf over ft/s */
} out_us;

static cp_status out_us_factors(out_us *u, cp_error *err)
{
    double lbf = 1.0, fts = 1.0;
    u->q[OUT_Q_SAME] = 1.0;
    cp_status st;
    if ((st = cp_units_factor("mph", CP_DIM_SPEED, 1.0, &u->q[OUT_Q_SPEED], err)) != CP_OK ||
        (st = cp_units_factor("lbf.s", CP_DIM_IMPULSE, 1.0, &u->q[OUT_Q_IMPULSE], err)) != CP_OK ||
        (st = cp_units_factor("in", CP_DIM_LENGTH, 1.0, &u->q[OUT_Q_LENGTH], err)) != CP_OK ||
        (st = cp_units_factor("lbf", CP_DIM_FORCE, 1.0, &u->q[OUT_Q_FORCE], err)) != CP_OK ||
        (st = cp_units_factor("lb", CP_DIM_MASS, 1.0, &u->mass, err)) != CP_OK ||
        (st = cp_units_factor("lb/ft", CP_DIM_STIFFNESS, 1.0, &u->stiffness, err)) != CP_OK ||
        (st = cp_units_factor("lbf", CP_DIM_FORCE, 1.0, &lbf, err)) != CP_OK ||
        (st = cp_units_factor("ft/s", CP_DIM_SPEED, 1.0, &fts, err)) != CP_OK)
        return st;
    u->damping = lbf / fts;
    return CP_OK;
}

/* One quantity: its values in SI (accelerations already in g) by column. */
typedef struct out_row {
    int has[NCOL];
    double v[NCOL];
} out_row;

static void out_set(out_row *r, int col, double v)
{
    r->has[col] = 1;
    r->v[col] = v;
}

static void out_set_opt(out_row *r, int col, cp_opt o)
{
    if (o.set)
        out_set(r, col, o.value);
}

enum {
    ROW_V20, ROW_DV2, ROW_V10, ROW_DV1, ROW_DV1P, ROW_TDV1P, ROW_DV2P, ROW_DT, ROW_E, ROW_PF,
    ROW_PF1, ROW_PF2, ROW_PFS, ROW_PEAK1, ROW_PEAK2, ROW_AVG1, ROW_RATIO1, ROW_AVG1P,
    ROW_RATIO1P, ROW_TP, ROW_CRUSH, ROW_FORCE, NROW
};

/* Label "<name>, <unit>" (or the name alone without unit); the SI row
 * prints value / si_div with at most si_dec decimals, the US row (of a
 * quantity other than OUT_Q_SAME) value / factor with at most us_dec. */
static const struct {
    const char *name, *si_unit;
    double si_div;
    int si_dec;
    out_qty qty;
    int us_dec;
} out_def[NROW] = {
    {"v20", "m/s", 1.0, 3, OUT_Q_SPEED, 3},
    {"Δv2", "m/s", 1.0, 3, OUT_Q_SPEED, 3},
    {"v10", "m/s", 1.0, 3, OUT_Q_SPEED, 3},
    {"Δv1", "m/s", 1.0, 3, OUT_Q_SPEED, 3},
    {"Δv1 peak", "m/s", 1.0, 3, OUT_Q_SPEED, 3},
    {"t at Δv1 peak", "s", 1.0, 3, OUT_Q_SAME, 0},
    {"Δv2 peak", "m/s", 1.0, 3, OUT_Q_SPEED, 3},
    {"Δt", "s", 1.0, 3, OUT_Q_SAME, 0},
    {"e", NULL, 1.0, 3, OUT_Q_SAME, 0},
    {"P_f", "N·s", 1.0, 0, OUT_Q_IMPULSE, 0},
    {"P_f1 (struck)", "N·s", 1.0, 0, OUT_Q_IMPULSE, 0},
    {"P_f2 (striking)", "N·s", 1.0, 0, OUT_Q_IMPULSE, 0},
    {"  of which held at rest", "N·s", 1.0, 0, OUT_Q_IMPULSE, 0},
    {"peak accel struck", "g", 1.0, 3, OUT_Q_SAME, 0},
    {"peak accel striking", "g", 1.0, 3, OUT_Q_SAME, 0},
    {"average accel struck", "g", 1.0, 3, OUT_Q_SAME, 0},
    {"peak/average struck", NULL, 1.0, 2, OUT_Q_SAME, 0},
    {"avg accel struck to Δv1 peak", "g", 1.0, 3, OUT_Q_SAME, 0},
    {"peak/average to Δv1 peak", NULL, 1.0, 2, OUT_Q_SAME, 0},
    {"t_p", "s", 1.0, 3, OUT_Q_SAME, 0},
    {"max crush", "m", 1.0, 4, OUT_Q_LENGTH, 3},
    {"peak force", "kN", 1e3, 3, OUT_Q_FORCE, 0},
};

/* The columns one simulated run fills. */
static void out_run_col(out_row *rows, int col, const cp_case *c, const cp_run *r)
{
    out_set(&rows[ROW_V20], col, c->striking.speed);
    out_set(&rows[ROW_DV2], col, r->dv2);
    out_set(&rows[ROW_V10], col, c->struck.speed);
    out_set(&rows[ROW_DV1], col, r->dv1);
    out_set(&rows[ROW_DV1P], col, r->dv1_peak);
    out_set(&rows[ROW_TDV1P], col, r->t_dv1_peak);
    out_set(&rows[ROW_DV2P], col, r->dv2_peak);
    out_set(&rows[ROW_DT], col, r->dt);
    out_set(&rows[ROW_E], col, r->e);
    out_set(&rows[ROW_PF], col, r->pf1 + r->pf2);
    out_set(&rows[ROW_PF1], col, r->pf1);
    out_set(&rows[ROW_PF2], col, r->pf2);
    out_set(&rows[ROW_PFS], col, r->pf_static1 + r->pf_static2);
    out_set(&rows[ROW_PEAK1], col, r->peak_accel1 / c->g);
    out_set(&rows[ROW_PEAK2], col, r->peak_accel2 / c->g);
    out_set(&rows[ROW_AVG1], col, r->avg_accel1 / c->g);
    out_set(&rows[ROW_RATIO1], col, r->ratio1);
    out_set(&rows[ROW_AVG1P], col, r->avg_accel1_pulse / c->g);
    out_set(&rows[ROW_RATIO1P], col, r->ratio1_pulse);
    out_set(&rows[ROW_TP], col, r->t_p);
    out_set(&rows[ROW_CRUSH], col, r->max_crush);
    out_set(&rows[ROW_FORCE], col, r->peak_force);
}

/* The experiment's Δt came from a trace without the contact's end (one
 * car measured, no barrier): it is the pulse's duration, not a contact
 * time (README "Measured pulses"). */
static int out_dt_is_pulse(const cp_analysis *a)
{
    return a->measured && (a->measured_filled & 4) &&
           !(a->measured->have_pair && a->measured->pair.ended);
}

static void out_table_rows(const cp_analysis *a, out_row *rows)
{
    memset(rows, 0, NROW * sizeof *rows);
    const cp_case *c = &a->input;
    const cp_experiment *x = &c->experiment;
    out_set_opt(&rows[ROW_V20], COL_EXP, x->v20);
    out_set_opt(&rows[ROW_DV2], COL_EXP, x->dv2);
    out_set_opt(&rows[ROW_V10], COL_EXP, x->v10);
    out_set_opt(&rows[ROW_DV1], COL_EXP, x->dv1);
    out_set_opt(&rows[ROW_DT], COL_EXP, x->dt);
    out_set_opt(&rows[ROW_E], COL_EXP, x->e);
    out_set_opt(&rows[ROW_PF], COL_EXP, x->pf);
    /* an average over a measured pulse's duration is not the models'
     * average over the contact (out_dt_is_pulse) */
    if (x->dv1.set && x->dt.set && x->dt.value > 0.0 && !out_dt_is_pulse(a))
        out_set(&rows[ROW_AVG1], COL_EXP, x->dv1.value / x->dt.value / c->g);

    out_run_col(rows, COL_NL, c, &a->nonlinear);
    if (a->have_lin_a)
        out_run_col(rows, COL_LA, c, &a->lin_a.run);
    if (a->have_lin_b)
        out_run_col(rows, COL_LB, c, &a->lin_b.run);

    const cp_momentum *m = &a->momentum;
    out_set(&rows[ROW_V20], COL_MOM, c->striking.speed);
    out_set(&rows[ROW_DV2], COL_MOM, m->dv2);
    out_set(&rows[ROW_V10], COL_MOM, c->struck.speed);
    out_set(&rows[ROW_DV1], COL_MOM, m->dv1);
    out_set(&rows[ROW_DT], COL_MOM, m->dt);
    out_set(&rows[ROW_E], COL_MOM, m->e_effective);
    out_set(&rows[ROW_PF], COL_MOM, m->pf1 + m->pf2);
    out_set(&rows[ROW_PF1], COL_MOM, m->pf1);
    out_set(&rows[ROW_PF2], COL_MOM, m->pf2);
    if (m->dt > 0.0)
        out_set(&rows[ROW_AVG1], COL_MOM, m->dv1 / m->dt / c->g);
}

/* One printed line of the table: a quantity in SI or in US units. */
typedef struct out_line {
    char label[64];
    char cell[NCOL][40];
} out_line;

static void out_line_fill(out_line *ln, const out_row *row, int i, int us, const out_us *fac)
{
    const char *unit = us ? out_us_unit[out_def[i].qty] : out_def[i].si_unit;
    double div = us ? fac->q[out_def[i].qty] : out_def[i].si_div;
    int dec = us ? out_def[i].us_dec : out_def[i].si_dec;
    if (unit)
        snprintf(ln->label, sizeof ln->label, "%s, %s", out_def[i].name, unit);
    else
        snprintf(ln->label, sizeof ln->label, "%s", out_def[i].name);
    for (int j = 0; j < NCOL; j++) {
        if (row->has[j])
            out_num(ln->cell[j], sizeof ln->cell[j], row->v[j] / div, dec);
        else
            snprintf(ln->cell[j], sizeof ln->cell[j], "%s", OUT_DASH);
    }
}

static const char *out_vehicle(int v)
{
    return v == 1 ? "struck car" : v == 2 ? "striking car" : "";
}

/* "<SI> <unit>", "<US> <unit>" or "<SI> <unit> (<US> <unit>)" of one value. */
static void out_both(FILE *f, cp_output_units u, double si, double si_div, const char *si_unit,
                     double us_div, const char *us_unit)
{
    char a[32], b[32];
    out_num(a, sizeof a, si / si_div, 3);
    out_num(b, sizeof b, si / us_div, 3);
    if (u == CP_UNITS_SI)
        fprintf(f, "%s %s", a, si_unit);
    else if (u == CP_UNITS_US)
        fprintf(f, "%s %s", b, us_unit);
    else
        fprintf(f, "%s %s (%s %s)", a, si_unit, b, us_unit);
}

static void out_linear_line(FILE *f, const char *curve, int have, const cp_linear *l,
                            const char *msg, const cp_published *p, cp_output_units u,
                            const out_us *fac)
{
    if (!have) {
        if (msg[0])
            fprintf(f, "  linear curve %s not computed: %s\n", curve, msg);
        else
            fprintf(f, "  linear %s: not computed\n", curve);
        return;
    }
    char dtn[32], en[32], dtt[32], et[32];
    out_num(dtn, sizeof dtn, l->dt_nominal, 3);
    out_num(en, sizeof en, l->e_nominal, 3);
    out_num(dtt, sizeof dtt, l->dt_target, 3);
    out_num(et, sizeof et, l->e_target, 3);
    fprintf(f, "  linear %s: k_L = ", curve);
    out_both(f, u, l->k, 1e3, "kN/m", fac->stiffness, "lb/ft");
    fputs(", c_L = ", f);
    out_both(f, u, l->c, 1e3, "kN·s/m", fac->damping, "lb·s/ft");
    if (isfinite(l->dt_nominal))
        fprintf(f, "; Eq 2-3 give Δt = %s s, e = %s (target Δt = %s s, e = %s)", dtn, en, dtt,
                et);
    else /* cp_linear_nominal: critically or over-damped */
        fprintf(f, "; Eq 2-3 give no Δt (the law is overdamped: it has no half period) "
                "(target Δt = %s s, e = %s)", dtt, et);
    if (curve[0] == 'B' && p->lin_b_dt_nominal.set && p->lin_b_e_nominal.set) {
        char pd[32], pe[32];
        out_num(pd, sizeof pd, p->lin_b_dt_nominal.value, 3);
        out_num(pe, sizeof pe, p->lin_b_e_nominal.value, 3);
        fprintf(f, "; the paper's Eq 2-3 values: %s s, %s", pd, pe);
    }
    fputc('\n', f);
}

/* The line naming the two cars: SI and US share one line, both units give
 * each car its own line so that it stays readable. */
static void out_vehicles(FILE *f, const cp_case *c, cp_output_units u, const out_us *fac)
{
    const cp_vehicle *v1 = &c->struck, *v2 = &c->striking;
    const double ms = fac->q[OUT_Q_SPEED];
    if (u == CP_UNITS_SI)
        fprintf(f, "  struck: %s, %.6g kg, %.3g m/s, f1 = %.3g;  striking: %s, %.6g kg, "
                "%.3g m/s, f2 = %.3g\n", v1->name, v1->mass, v1->speed, v1->brake, v2->name,
                v2->mass, v2->speed, v2->brake);
    else if (u == CP_UNITS_US)
        fprintf(f, "  struck: %s, %.6g lb, %.3g mph, f1 = %.3g;  striking: %s, %.6g lb, "
                "%.3g mph, f2 = %.3g\n", v1->name, v1->mass / fac->mass, v1->speed / ms,
                v1->brake, v2->name, v2->mass / fac->mass, v2->speed / ms, v2->brake);
    else
        fprintf(f, "  struck: %s, %.6g kg (%.6g lb), %.3g m/s (%.3g mph), f1 = %.3g\n"
                "  striking: %s, %.6g kg (%.6g lb), %.3g m/s (%.3g mph), f2 = %.3g\n",
                v1->name, v1->mass, v1->mass / fac->mass, v1->speed, v1->speed / ms,
                v1->brake, v2->name, v2->mass, v2->mass / fac->mass, v2->speed,
                v2->speed / ms, v2->brake);
}

static void out_table_one(FILE *f, const cp_analysis *a, cp_output_units u, const out_us *fac)
{
    const cp_case *c = &a->input;
    if (c->title[0])
        fprintf(f, "%s %s %s\n", c->name, OUT_DASH, c->title);
    else
        fprintf(f, "%s\n", c->name);
    out_vehicles(f, c, u, fac);

    out_row rows[NROW];
    out_table_rows(a, rows);
    const char *head[NCOL] = {"experiment", "nonlinear", "linear A", "linear B",
                              "impulse & momentum"};
    if (a->lin_a_implausible)
        head[COL_LA] = "linear A*";
    if (a->lin_b_implausible)
        head[COL_LB] = "linear B*";
    /* SI: the SI line of each quantity; US: its US line (the SI one when the
     * unit is the same in both); both: the SI line, then the US line of a
     * quantity whose units differ. */
    out_line lines[2 * NROW];
    size_t n = 0;
    for (int i = 0; i < NROW; i++) {
        int differs = out_def[i].qty != OUT_Q_SAME;
        if (u != CP_UNITS_US || !differs)
            out_line_fill(&lines[n++], &rows[i], i, 0, fac);
        if (u != CP_UNITS_SI && differs)
            out_line_fill(&lines[n++], &rows[i], i, 1, fac);
    }
    size_t wlabel = strlen("quantity"), wcol[NCOL];
    for (int j = 0; j < NCOL; j++)
        wcol[j] = out_width(head[j]);
    for (size_t i = 0; i < n; i++) {
        if (out_width(lines[i].label) > wlabel)
            wlabel = out_width(lines[i].label);
        for (int j = 0; j < NCOL; j++)
            if (out_width(lines[i].cell[j]) > wcol[j])
                wcol[j] = out_width(lines[i].cell[j]);
    }
    fputs("  ", f);
    out_pad(f, "quantity", wlabel, 0);
    for (int j = 0; j < NCOL; j++) {
        fputs("  ", f);
        out_pad(f, head[j], wcol[j], 1);
    }
    fputc('\n', f);
    for (size_t i = 0; i < n; i++) {
        fputs("  ", f);
        out_pad(f, lines[i].label, wlabel, 0);
        for (int j = 0; j < NCOL; j++) {
            fputs("  ", f);
            out_pad(f, lines[i].cell[j], wcol[j], 1);
        }
        fputc('\n', f);
    }

    if (a->lin_a_implausible || a->lin_b_implausible)
        fprintf(f, "  * implausible next to the nonlinear pulse (see the warnings)\n");
    if (out_dt_is_pulse(a))
        fprintf(f, "  note: the experiment's Δt (%.4g s) is the measured pulse's duration, from "
                   "5 %% of its peak to 5 %% again, not the contact time the models give (that "
                   "needs both cars measured, or one against a barrier)\n",
                c->experiment.dt.value);
    const cp_run *r = &a->nonlinear;
    static const char *const reason[] = {"", "contact force returned to zero",
                                         "crush returned to zero",
                                         "both vehicles at rest in contact"};
    int er = (int)r->end_reason;
    fprintf(f, "  contact ended at t = %.4g s: %s\n", r->dt,
            er >= 1 && er <= 3 ? reason[er] : "unknown");
    for (size_t i = 0; i < r->n_events && i < CP_MAX_EVENTS; i++) {
        const cp_event *ev = &r->events[i];
        const char *who = out_vehicle(ev->vehicle);
        fprintf(f, "  %s%s%s at t = %.4g s\n", who, who[0] ? " " : "", cp_event_str(ev->kind),
                ev->t);
    }
    char why[1024];
    if (cp_momentum_explain(&a->momentum, why, sizeof why))
        fprintf(f, "  impulse & momentum: %s\n", why);
    out_linear_line(f, "A", a->have_lin_a, &a->lin_a, a->lin_a_msg, &c->published, u, fac);
    out_linear_line(f, "B", a->have_lin_b, &a->lin_b, a->lin_b_msg, &c->published, u, fac);
    for (size_t i = 0; i < a->n_warnings; i++)
        fprintf(f, "  warning: %s\n", a->warnings[i]);
}

static cp_status out_check(FILE *f, cp_error *err)
{
    if (fflush(f) != 0 || ferror(f))
        return cp_error_set(err, CP_ERR_IO, "cannot write the output");
    return CP_OK;
}

cp_status cp_output_table_units(FILE *f, const cp_analysis *const *a, size_t n,
                                cp_output_units u, cp_error *err)
{
    if (u != CP_UNITS_SI && u != CP_UNITS_US && u != CP_UNITS_BOTH)
        return cp_error_set(err, CP_ERR_INPUT, "table units: expected SI, US or both, found %d",
                            (int)u);
    out_us fac;
    cp_status st = out_us_factors(&fac, err);
    if (st != CP_OK)
        return st;
    for (size_t i = 0; i < n; i++) {
        if (i)
            fputc('\n', f);
        out_table_one(f, a[i], u, &fac);
    }
    return out_check(f, err);
}

cp_status cp_output_table(FILE *f, const cp_analysis *const *a, size_t n, cp_error *err)
{
    return cp_output_table_units(f, a, n, CP_UNITS_SI, err);
}

/* ---- JSON ---------------------------------------------------------------------- */

typedef struct out_json {
    int ok; /* cleared by any failed allocation */
} out_json;

static json_t *jnum(double v)
{
    return isfinite(v) ? json_real(v) : json_null();
}

static void jset(out_json *j, json_t *obj, const char *key, json_t *v)
{
    if (!obj || !v || json_object_set_new(obj, key, v) != 0)
        j->ok = 0;
}

static void jsetn(out_json *j, json_t *obj, const char *key, double v)
{
    jset(j, obj, key, jnum(v));
}

static void jset_opt(out_json *j, json_t *obj, const char *key, cp_opt o, double scale)
{
    if (o.set)
        jsetn(j, obj, key, o.value * scale);
}

static const char *out_event_key(cp_event_kind k)
{
    switch (k) {
    case CP_EV_PEAK_COMPRESSION: return "peak_compression";
    case CP_EV_SEPARATION: return "separation";
    case CP_EV_CRUSH_ZERO: return "crush_zero";
    case CP_EV_STOP: return "stop";
    case CP_EV_REVERSE: return "reverse";
    case CP_EV_BREAKAWAY: return "breakaway";
    case CP_EV_REST_IN_CONTACT: return "rest_in_contact";
    case CP_EV_SECOND_IMPACT: return "second_impact";
    case CP_EV_ALL_AT_REST: return "all_at_rest";
    case CP_EV_CREEP_STOP: return "creep_stop";
    }
    return "unknown";
}

static const char *out_end_key(cp_end_reason r)
{
    switch (r) {
    case CP_END_FORCE: return "force";
    case CP_END_CRUSH: return "crush";
    case CP_END_REST: return "rest";
    }
    return "unknown";
}

static json_t *out_json_vehicle(out_json *j, const cp_vehicle *v)
{
    json_t *o = json_object();
    jset(j, o, "name", json_string(v->name));
    jsetn(j, o, "mass", v->mass);
    jsetn(j, o, "speed", v->speed);
    jsetn(j, o, "brake", v->brake);
    return o;
}

static json_t *out_json_inputs(out_json *j, const cp_case *c)
{
    json_t *o = json_object();
    jsetn(j, o, "g", c->g);
    jset(j, o, "struck", out_json_vehicle(j, &c->struck));
    jset(j, o, "striking", out_json_vehicle(j, &c->striking));
    json_t *ct = json_object();
    jsetn(j, ct, "k", c->contact.k);
    jsetn(j, ct, "cd", c->contact.cd);
    jsetn(j, ct, "a", c->contact.a);
    jsetn(j, ct, "b", c->contact.b);
    jsetn(j, ct, "c", c->contact.c);
    jsetn(j, ct, "d", c->contact.d);
    jset(j, o, "contact", ct);
    json_t *sim = json_object();
    jsetn(j, sim, "end", c->sim.t_end);
    jsetn(j, sim, "sample", c->sim.sample);
    jsetn(j, sim, "rtol", c->sim.rtol);
    jsetn(j, sim, "atol", c->sim.atol);
    jset(j, sim, "integrator",
         json_string(c->sim.integrator == CP_INTEGRATOR_RKG ? "rkg" : "arkode"));
    jset(j, o, "sim", sim);
    return o;
}

static json_t *out_json_experiment(out_json *j, const cp_experiment *x)
{
    json_t *o = json_object();
    jset_opt(j, o, "v10", x->v10, 1.0);
    jset_opt(j, o, "v20", x->v20, 1.0);
    jset_opt(j, o, "dv1", x->dv1, 1.0);
    jset_opt(j, o, "dv2", x->dv2, 1.0);
    jset_opt(j, o, "dt", x->dt, 1.0);
    jset_opt(j, o, "e", x->e, 1.0);
    jset_opt(j, o, "pf", x->pf, 1.0);
    return o;
}

static json_t *out_json_paper(out_json *j, const cp_published *p, double g)
{
    json_t *o = json_object();
    jset_opt(j, o, "dt", p->dt, 1.0);
    jset_opt(j, o, "e", p->e, 1.0);
    jset_opt(j, o, "dv1", p->dv1, 1.0);
    jset_opt(j, o, "dv2", p->dv2, 1.0);
    jset_opt(j, o, "pf", p->pf, 1.0);
    jset_opt(j, o, "impulse", p->impulse, 1.0);
    jset_opt(j, o, "peak_accel1", p->peak_accel1_g, g); /* stored in g, written in m/s^2 */
    jset_opt(j, o, "peak_accel2", p->peak_accel2_g, g);
    jset_opt(j, o, "momentum_dt", p->mom_dt, 1.0);
    jset_opt(j, o, "momentum_e", p->mom_e, 1.0);
    jset_opt(j, o, "momentum_dv1", p->mom_dv1, 1.0);
    jset_opt(j, o, "momentum_dv2", p->mom_dv2, 1.0);
    jset_opt(j, o, "momentum_pf", p->mom_pf, 1.0);
    jset_opt(j, o, "linear_b_dt_nominal", p->lin_b_dt_nominal, 1.0);
    jset_opt(j, o, "linear_b_e_nominal", p->lin_b_e_nominal, 1.0);
    return o;
}

/* The end-of-contact values every simulated run has (nonlinear or linear):
 * one list for both JSON objects. */
static void out_json_run_core(out_json *j, json_t *o, const cp_run *r)
{
    jsetn(j, o, "dt", r->dt);
    jsetn(j, o, "e", r->e);
    jsetn(j, o, "v1_final", r->V1);
    jsetn(j, o, "v2_final", r->V2);
    jsetn(j, o, "dv1", r->dv1);
    jsetn(j, o, "dv2", r->dv2);
    jsetn(j, o, "impulse", r->impulse);
    jsetn(j, o, "friction_impulse1", r->pf1);
    jsetn(j, o, "friction_impulse2", r->pf2);
    jsetn(j, o, "peak_force", r->peak_force);
}

static json_t *out_json_run(out_json *j, const cp_run *r)
{
    json_t *o = json_object();
    out_json_run_core(j, o, r);
    jsetn(j, o, "static_friction_impulse1", r->pf_static1);
    jsetn(j, o, "static_friction_impulse2", r->pf_static2);
    jsetn(j, o, "dv1_peak", r->dv1_peak);
    jsetn(j, o, "t_dv1_peak", r->t_dv1_peak);
    jsetn(j, o, "dv2_peak", r->dv2_peak);
    jsetn(j, o, "t_dv2_peak", r->t_dv2_peak);
    jsetn(j, o, "t_peak_compression", r->t_p);
    jsetn(j, o, "max_crush", r->max_crush);
    jsetn(j, o, "t_peak_force", r->t_peak_force);
    jsetn(j, o, "peak_accel1", r->peak_accel1);
    jsetn(j, o, "t_peak_accel1", r->t_peak_accel1);
    jsetn(j, o, "peak_accel2", r->peak_accel2);
    jsetn(j, o, "t_peak_accel2", r->t_peak_accel2);
    jsetn(j, o, "avg_accel1", r->avg_accel1);
    jsetn(j, o, "avg_accel2", r->avg_accel2);
    jsetn(j, o, "peak_to_average1", r->ratio1);
    jsetn(j, o, "peak_to_average2", r->ratio2);
    jsetn(j, o, "avg_accel1_pulse", r->avg_accel1_pulse);
    jsetn(j, o, "peak_to_average1_pulse", r->ratio1_pulse);
    jsetn(j, o, "ke_lost", r->ke_lost);
    jsetn(j, o, "friction_work", r->friction_work);
    jsetn(j, o, "contact_dissipated", r->contact_dissipated);
    jsetn(j, o, "elastic_stored", r->elastic_stored);
    jset(j, o, "end_reason", json_string(out_end_key(r->end_reason)));
    jset(j, o, "second_impact", json_boolean(r->second_impact));
    jset(j, o, "t_second_impact", r->second_impact ? jnum(r->t_second_impact) : json_null());
    json_t *evs = json_array();
    for (size_t i = 0; i < r->n_events && i < CP_MAX_EVENTS; i++) {
        json_t *ev = json_object();
        jsetn(j, ev, "t", r->events[i].t);
        jset(j, ev, "kind", json_string(out_event_key(r->events[i].kind)));
        jset(j, ev, "vehicle", json_integer(r->events[i].vehicle));
        if (!evs || json_array_append_new(evs, ev) != 0)
            j->ok = 0;
    }
    jset(j, o, "events", evs);
    jset(j, o, "steps", json_integer(r->steps));
    return o;
}

static json_t *out_json_linear(out_json *j, const cp_linear *l)
{
    json_t *o = json_object();
    jsetn(j, o, "k", l->k);
    jsetn(j, o, "c", l->c);
    jsetn(j, o, "dt_target", l->dt_target);
    jsetn(j, o, "e_target", l->e_target);
    jsetn(j, o, "dt_nominal", l->dt_nominal);
    jsetn(j, o, "e_nominal", l->e_nominal);
    out_json_run_core(j, o, &l->run);
    jsetn(j, o, "max_crush", l->run.max_crush);
    jsetn(j, o, "dv1_peak", l->run.dv1_peak);
    return o;
}

static json_t *out_json_momentum(out_json *j, const cp_momentum *m)
{
    json_t *o = json_object();
    jsetn(j, o, "dt", m->dt);
    jsetn(j, o, "e", m->e);
    jsetn(j, o, "dv1", m->dv1);
    jsetn(j, o, "dv2", m->dv2);
    jsetn(j, o, "v1_final", m->V1);
    jsetn(j, o, "v2_final", m->V2);
    jsetn(j, o, "impulse", m->impulse);
    jsetn(j, o, "friction_impulse1", m->pf1);
    jsetn(j, o, "friction_impulse2", m->pf2);
    jset(j, o, "stopped1", json_boolean(m->stopped1));
    jset(j, o, "stopped2", json_boolean(m->stopped2));
    jset(j, o, "turned1", json_boolean(m->turned1));
    jset(j, o, "turned2", json_boolean(m->turned2));
    static const char *const limit[] = {NULL, "no_pass_through", "no_energy_gain",
                                        "drag_parts_cars"};
    jset(j, o, "impulse_limit",
         m->limit > 0 && m->limit <= CP_MOMENTUM_LIMIT_DRAG_PARTS ? json_string(limit[m->limit])
                                                                 : json_null());
    jsetn(j, o, "e_effective", m->e_effective);
    return o;
}

static json_t *out_json_scenario(out_json *j, const cp_analysis *a)
{
    const cp_case *c = &a->input;
    json_t *o = json_object();
    jset(j, o, "name", json_string(c->name));
    jset(j, o, "title", json_string(c->title));
    jset(j, o, "inputs", out_json_inputs(j, c));
    jset(j, o, "experiment", out_json_experiment(j, &c->experiment));
    jset(j, o, "paper", out_json_paper(j, &c->published, c->g));
    jset(j, o, "nonlinear", out_json_run(j, &a->nonlinear));
    jset(j, o, "linear_a", a->have_lin_a ? out_json_linear(j, &a->lin_a) : json_null());
    if (!a->have_lin_a)
        jset(j, o, "linear_a_error", json_string(a->lin_a_msg));
    jset(j, o, "linear_b", a->have_lin_b ? out_json_linear(j, &a->lin_b) : json_null());
    if (!a->have_lin_b) {
        jset(j, o, "linear_b_error", json_string(a->lin_b_msg));
        if (a->lin_b_detail[0])
            jset(j, o, "linear_b_detail", json_string(a->lin_b_detail));
    }
    jset(j, o, "linear_a_implausible", json_boolean(a->lin_a_implausible));
    jset(j, o, "linear_b_implausible", json_boolean(a->lin_b_implausible));
    jset(j, o, "extended_past_end", json_boolean(a->extended));
    json_t *ext = json_array();
    static const char *const ext_name[3] = {"nonlinear", "linear_a", "linear_b"};
    for (int i = 0; i < 3 && ext; i++)
        if ((a->extended & (1 << i)) && json_array_append_new(ext, json_string(ext_name[i])))
            j->ok = 0;
    jset(j, o, "extended_models", ext);
    json_t *w = json_array();
    for (size_t i = 0; i < a->n_warnings; i++)
        if (!w || json_array_append_new(w, json_string(a->warnings[i])) != 0)
            j->ok = 0;
    jset(j, o, "warnings", w);
    jset(j, o, "momentum", out_json_momentum(j, &a->momentum));
    return o;
}

static cp_status out_json_dump(FILE *f, json_t *root, out_json *j, cp_error *err)
{
    if (!root || !j->ok) {
        json_decref(root);
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory building the JSON output");
    }
    int rc = json_dumpf(root, f, JSON_INDENT(2) | JSON_REAL_PRECISION(17));
    json_decref(root);
    if (rc != 0)
        return cp_error_set(err, CP_ERR_IO, "cannot write the JSON output");
    fputc('\n', f);
    return out_check(f, err);
}

cp_status cp_output_json_meta(FILE *f, const cp_analysis *const *a, const cp_output_meta *meta,
                              size_t n, const char *rev, cp_error *err)
{
    out_json j = {1};
    json_t *root = json_object();
    jset(&j, root, "crashpulse", json_string(CP_VERSION));
    jset(&j, root, "version", json_string(CP_VERSION));
    jset(&j, root, "git_revision", json_string(rev ? rev : "unknown"));
    json_t *cases = json_array(), *arr = json_array();
    for (size_t i = 0; i < n; i++) {
        const cp_output_meta *m = meta ? &meta[i] : NULL;
        const char *path = m ? m->case_path : NULL;
        const char *sha = m && m->case_sha256 && m->case_sha256[0] ? m->case_sha256 : NULL;
        /* the case files, each once, in the order of their scenarios */
        int seen = 0;
        for (size_t k = 0; k < i && !seen; k++) {
            const char *pk = meta[k].case_path;
            seen = (pk == NULL && path == NULL) || (pk && path && strcmp(pk, path) == 0);
        }
        if (m && !seen) {
            json_t *c = json_object();
            jset(&j, c, "path", path ? json_string(path) : json_null());
            jset(&j, c, "sha256", sha ? json_string(sha) : json_null());
            if (!cases || json_array_append_new(cases, c) != 0)
                j.ok = 0;
        }
        int failed = m && m->status && strcmp(m->status, "ok") != 0;
        json_t *o;
        if (failed) {
            o = json_object();
            jset(&j, o, "name", json_string(a[i]->input.name));
            jset(&j, o, "title", json_string(a[i]->input.title));
        } else {
            o = out_json_scenario(&j, a[i]);
        }
        if (m) {
            jset(&j, o, "case", path ? json_string(path) : json_null());
            jset(&j, o, "case_sha256", sha ? json_string(sha) : json_null());
            jset(&j, o, "status", json_string(failed ? m->status : "ok"));
            if (failed)
                jset(&j, o, "error", json_string(m->error ? m->error : ""));
        }
        if (!arr || json_array_append_new(arr, o) != 0)
            j.ok = 0;
    }
    jset(&j, root, "cases", cases);
    jset(&j, root, "scenarios", arr);
    return out_json_dump(f, root, &j, err);
}

cp_status cp_output_json(FILE *f, const cp_analysis *const *a, size_t n, cp_error *err)
{
    out_json j = {1};
    json_t *root = json_object();
    jset(&j, root, "crashpulse", json_string(CP_VERSION));
    json_t *arr = json_array();
    for (size_t i = 0; i < n; i++)
        if (!arr || json_array_append_new(arr, out_json_scenario(&j, a[i])) != 0)
            j.ok = 0;
    jset(&j, root, "scenarios", arr);
    return out_json_dump(f, root, &j, err);
}

/* ---- CSV ----------------------------------------------------------------------- */

/* A field, quoted (RFC 4180) when it holds a comma, quote or line break. */
static void out_csv_text(FILE *f, const char *s)
{
    if (!strpbrk(s, ",\"\r\n")) {
        fputs(s, f);
        return;
    }
    fputc('"', f);
    for (; *s; s++) {
        if (*s == '"')
            fputc('"', f);
        fputc(*s, f);
    }
    fputc('"', f);
}

static void out_csv_num(FILE *f, double v)
{
    if (v == 0.0)
        fputc('0', f); /* also for -0.0: "-0" reads as a sign where there is none */
    else if (isfinite(v))
        fprintf(f, "%.9g", v);
    /* else an empty field: CSV readers take it as missing */
}

cp_status cp_output_csv(FILE *f, const cp_analysis *const *a, size_t n, cp_error *err)
{
    int multi = n > 1;
    if (multi)
        fputs("scenario,", f);
    fputs("t_s,x1_m,v1_m_s,a1_m_s2,x2_m,v2_m_s,a2_m_s2,delta_m,ddelta_m_s,force_N\n", f);
    for (size_t s = 0; s < n; s++) {
        const cp_history *h = &a[s]->nonlinear.hist;
        for (size_t i = 0; i < h->n; i++) {
            if (multi) {
                out_csv_text(f, a[s]->input.name);
                fputc(',', f);
            }
            const double cols[10] = {h->t[i], h->x1[i], h->v1[i], h->a1[i], h->x2[i],
                                     h->v2[i], h->a2[i], h->delta[i], h->ddelta[i],
                                     h->force[i]};
            for (int k = 0; k < 10; k++) {
                if (k)
                    fputc(',', f);
                out_csv_num(f, cols[k]);
            }
            fputc('\n', f);
        }
    }
    return out_check(f, err);
}

/* ---- fit ----------------------------------------------------------------------- */

cp_status cp_output_fit_result(FILE *f, const cp_case *c, double target_dt, double target_e,
                               const cp_fit *fit, int json, cp_error *err)
{
    const cp_contact *ct = &c->contact;
    if (json) {
        out_json j = {1};
        json_t *o = json_object();
        jsetn(&j, o, "k", fit->k);
        jsetn(&j, o, "cd", fit->cd);
        jsetn(&j, o, "dt", fit->dt);
        jsetn(&j, o, "e", fit->e);
        jsetn(&j, o, "target_dt", target_dt); /* NaN (unknown) becomes null */
        jsetn(&j, o, "target_e", target_e);
        jset(&j, o, "iterations", json_integer(fit->iterations));
        jset(&j, o, "simulations", json_integer(fit->simulations));
        jsetn(&j, o, "a", ct->a);
        jsetn(&j, o, "b", ct->b);
        jsetn(&j, o, "c", ct->c);
        jsetn(&j, o, "d", ct->d);
        return out_json_dump(f, o, &j, err);
    }
    char b1[32], b2[32];
    fprintf(f, "fit for %s: a = %g, b = %g, c = %g, d = %g\n", c->name, ct->a, ct->b, ct->c,
            ct->d);
    double fk = 1.0;
    if (ct->a == 1.0 && cp_units_factor("lb/ft", CP_DIM_STIFFNESS, c->g, &fk, err) == CP_OK) {
        out_num(b1, sizeof b1, fit->k / 1e3, 3);
        out_num(b2, sizeof b2, fit->k / fk, 3);
        fprintf(f, "  k  = %s kN/m (%s lb/ft)\n", b1, b2);
    } else {
        fprintf(f, "  k  = %.4g N/m^%g\n", fit->k, ct->a);
    }
    if (ct->b == 1.0 && ct->c == 1.0 &&
        cp_units_factor("lb*s/ft^2", CP_DIM_DAMPING, c->g, &fk, err) == CP_OK) {
        out_num(b1, sizeof b1, fit->cd / 1e3, 3);
        out_num(b2, sizeof b2, fit->cd / fk, 3);
        fprintf(f, "  cd = %s kN·s/m² (%s lb·s/ft²)\n", b1, b2);
    } else {
        fprintf(f, "  cd = %.4g N·s^%g/m^%g\n", fit->cd, ct->b, ct->b + ct->c);
    }
    fprintf(f, "  achieved: Δt = %.4g s, e = %.4g", fit->dt, fit->e);
    if (isfinite(target_dt) && isfinite(target_e))
        fprintf(f, " (target Δt = %.4g s, e = %.4g)", target_dt, target_e);
    fprintf(f, "\n  iterations: %d (%d simulations)\n", fit->iterations, fit->simulations);
    return out_check(f, err);
}

cp_status cp_output_fit(FILE *f, const cp_case *c, const cp_fit *fit, int json, cp_error *err)
{
    return cp_output_fit_result(f, c, (double)NAN, (double)NAN, fit, json, err);
}
