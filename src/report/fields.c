/* fields.c — placeholder names, Table 1 quantities and their formatting
 * (fields.h). */
#include "report/fields.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "crashpulse/fileio.h"
#include "crashpulse/numfmt.h"
#include "crashpulse/pulse.h"

/* Table 1 order first (v20, dv2, v10, dv1, dt, e, Pf), then the
 * quantities the nonlinear model adds. */
static const cp_qty qtys[] = {
    {"v20", "v₂₀, m/s", CP_DIM_SPEED, "m/s", 3},
    {"dv2", "Δv₂, m/s", CP_DIM_SPEED, "m/s", 3},
    {"v10", "v₁₀, m/s", CP_DIM_SPEED, "m/s", 3},
    {"dv1", "Δv₁, m/s", CP_DIM_SPEED, "m/s", 3},
    {"dv1peak", "Δv₁ peak, m/s", CP_DIM_SPEED, "m/s", 3},
    {"tdv1peak", "time of Δv₁ peak, s", CP_DIM_TIME, "s", 4},
    {"dv2peak", "Δv₂ peak, m/s", CP_DIM_SPEED, "m/s", 3},
    {"dt", "Δt, s", CP_DIM_TIME, "s", 4},
    {"e", "e", CP_DIM_NONE, "", 3},
    {"pf", "P_f, N·s", CP_DIM_IMPULSE, "N.s", 0},
    {"peak1", "peak accel. struck car, g", CP_DIM_ACCEL, "g", 3},
    {"avg1", "average accel. struck, g", CP_DIM_ACCEL, "g", 3},
    {"ratio1", "peak / average, struck", CP_DIM_NONE, "", 2},
    {"avg1p", "avg. accel. struck to Δv₁ peak, g", CP_DIM_ACCEL, "g", 3},
    {"ratio1p", "peak / avg. to Δv₁ peak", CP_DIM_NONE, "", 2},
    {"pfheld", "P_f held at rest (static part), N·s", CP_DIM_IMPULSE, "N.s", 0},
    {"tpeak1", "time of peak, struck, s", CP_DIM_TIME, "s", 4},
    {"peak2", "peak accel. striking car, g", CP_DIM_ACCEL, "g", 3},
    {"avg2", "average accel. striking, g", CP_DIM_ACCEL, "g", 3},
    {"ratio2", "peak / average, striking", CP_DIM_NONE, "", 2},
    {"tpeak2", "time of peak, striking, s", CP_DIM_TIME, "s", 4},
    {"tp", "tₚ (peak compression), s", CP_DIM_TIME, "s", 4},
    {"crush", "maximum crush δₘₐₓ, mm", CP_DIM_LENGTH, "mm", 1},
    {"impulse", "contact impulse P, N·s", CP_DIM_IMPULSE, "N.s", 0},
    {"peak_force", "peak contact force, kN", CP_DIM_FORCE, "kN", 2},
    {"V1", "V₁ at end of contact, m/s", CP_DIM_SPEED, "m/s", 3},
    {"V2", "V₂ at end of contact, m/s", CP_DIM_SPEED, "m/s", 3},
    {"ke_lost", "kinetic energy lost, J", CP_DIM_ENERGY, "J", 0},
    {"k", "stiffness k_L, kN/m", CP_DIM_STIFFNESS, "kN/m", 2},
    {"c", "damping c_L, N·s/m", CP_DIM_NONE, "", 0},
    {"dt_nominal", "Eq 2 nominal Δt, s", CP_DIM_TIME, "s", 4},
    {"e_nominal", "Eq 3 nominal e", CP_DIM_NONE, "", 3},
};
#define N_QTY (sizeof qtys / sizeof qtys[0])

const cp_qty *cp_qty_all(size_t *n)
{
    *n = N_QTY;
    return qtys;
}

const cp_qty *cp_qty_find(const char *key)
{
    for (size_t i = 0; i < N_QTY; i++)
        if (strcmp(qtys[i].key, key) == 0)
            return &qtys[i];
    return NULL;
}

static const char *col_keys[CP_COL_COUNT] = {"experiment", "nonlinear", "lin_a",
                                             "lin_b",      "momentum",  "published"};
static const char *col_heads[CP_COL_COUNT] = {
    "experiment", "nonlinear simulation", "linear A", "linear B", "impulse & momentum",
    "paper"};

const char *cp_model_col_key(cp_model_col c) { return col_keys[c]; }
const char *cp_model_col_heading(cp_model_col c) { return col_heads[c]; }

int cp_model_col_find(const char *key)
{
    for (int i = 0; i < CP_COL_COUNT; i++)
        if (strcmp(col_keys[i], key) == 0)
            return i;
    return -1;
}

static int is(const cp_qty *q, const char *key) { return strcmp(q->key, key) == 0; }

/* Values of a simulated run (nonlinear or linear). */
static int run_value(const cp_case *c, const cp_run *r, const cp_qty *q, double *v)
{
    if (is(q, "v20")) *v = c->striking.speed;
    else if (is(q, "v10")) *v = c->struck.speed;
    else if (is(q, "dv1")) *v = r->dv1;
    else if (is(q, "dv2")) *v = r->dv2;
    else if (is(q, "dv1peak")) *v = r->dv1_peak;
    else if (is(q, "tdv1peak")) *v = r->t_dv1_peak;
    else if (is(q, "dv2peak")) *v = r->dv2_peak;
    else if (is(q, "avg1p")) *v = r->avg_accel1_pulse;
    else if (is(q, "ratio1p") && isfinite(r->ratio1_pulse)) *v = r->ratio1_pulse;
    else if (is(q, "ratio1p")) return 0;
    else if (is(q, "pfheld")) *v = r->pf_static1 + r->pf_static2;
    else if (is(q, "dt")) *v = r->dt;
    else if (is(q, "e")) *v = r->e;
    else if (is(q, "pf")) *v = r->pf1 + r->pf2;
    else if (is(q, "peak1")) *v = r->peak_accel1;
    else if (is(q, "avg1")) *v = r->avg_accel1;
    /* a ratio to a zero average (the car did not move) has no meaning */
    else if (is(q, "ratio1") && fabs(r->avg_accel1) > 1e-9) *v = r->ratio1;
    else if (is(q, "ratio1")) return 0;
    else if (is(q, "tpeak1")) *v = r->t_peak_accel1;
    else if (is(q, "peak2")) *v = r->peak_accel2;
    else if (is(q, "avg2")) *v = r->avg_accel2;
    else if (is(q, "ratio2") && fabs(r->avg_accel2) > 1e-9) *v = r->ratio2;
    else if (is(q, "ratio2")) return 0;
    else if (is(q, "tpeak2")) *v = r->t_peak_accel2;
    else if (is(q, "tp")) *v = r->t_p;
    else if (is(q, "crush")) *v = r->max_crush;
    else if (is(q, "impulse")) *v = r->impulse;
    else if (is(q, "peak_force")) *v = r->peak_force;
    else if (is(q, "V1")) *v = r->V1;
    else if (is(q, "V2")) *v = r->V2;
    else if (is(q, "ke_lost")) *v = r->ke_lost;
    else return 0;
    return 1;
}

static int opt(cp_opt o, double *v)
{
    if (!o.set)
        return 0;
    *v = o.value;
    return 1;
}

/* The largest |Δv| of pulse p from first contact to T, and its time. */
static void measured_dv_peak(const cp_pulse *p, double T, double *dv, double *t)
{
    *dv = 0.0;
    *t = 0.0;
    for (size_t i = 0; i < p->n; i++) {
        double ti = cp_pulse_time(p, i);
        if (ti >= 0.0 && ti <= T && fabs(p->v[i]) > fabs(*dv)) {
            *dv = p->v[i];
            *t = ti;
        }
    }
    double de = cp_pulse_dv_at(p, T);
    if (fabs(de) > fabs(*dv)) {
        *dv = de;
        *t = T;
    }
}

/* What the measured test gives beyond the case's experiment values, by
 * the models' definitions: peaks and their times; Δv peak over the
 * contact (to the test's contact end where it is known, else to the
 * pulse's end) and the average to it; the average over the contact
 * (Δv / Δt) only where the test gives the contact's end; V1, V2 and the
 * impulse at that end. */
static int measured_value(const cp_measured *m, const cp_qty *q, double *v)
{
    int contact = m->have_pair && m->pair.ended;
    for (int k = 0; k < 2; k++) {
        const cp_pulse *p = k == 0 ? (m->have1 ? &m->p1 : NULL) : (m->have2 ? &m->p2 : NULL);
        if (!p)
            continue;
        int one = k == 0;
        double T = contact ? m->pair.dt : p->t_end;
        double dvp, tdvp;
        if (is(q, one ? "peak1" : "peak2")) { *v = p->peak_accel; return 1; }
        if (is(q, one ? "tpeak1" : "tpeak2")) { *v = p->t_peak_accel; return 1; }
        if (is(q, one ? "dv1peak" : "dv2peak")) {
            measured_dv_peak(p, T, v, &tdvp);
            return 1;
        }
        if (one && is(q, "tdv1peak")) {
            measured_dv_peak(p, T, &dvp, v);
            return 1;
        }
        if (one && (is(q, "avg1p") || is(q, "ratio1p"))) {
            measured_dv_peak(p, T, &dvp, &tdvp);
            if (!(tdvp > 0.0) || dvp == 0.0)
                return 0;
            *v = is(q, "avg1p") ? dvp / tdvp : p->peak_accel / (dvp / tdvp);
            return 1;
        }
        if (contact && (is(q, one ? "avg1" : "avg2") || is(q, one ? "ratio1" : "ratio2"))) {
            double dv = one ? m->pair.dv1 : m->pair.dv2;
            if (!(m->pair.dt > 0.0) || dv == 0.0)
                return 0;
            double avg = dv / m->pair.dt;
            *v = is(q, one ? "avg1" : "avg2") ? avg : p->peak_accel / avg;
            return 1;
        }
    }
    if (contact && is(q, "V1")) { *v = m->pair.V1; return 1; }
    if (contact && is(q, "V2")) { *v = m->pair.V2; return 1; }
    if (contact && is(q, "impulse")) { *v = m->pair.impulse; return 1; }
    return 0;
}

int cp_qty_value(const cp_analysis *a, cp_model_col col, const cp_qty *q, double *v)
{
    const cp_case *c = &a->input;
    double g = c->g;
    switch (col) {
    case CP_COL_NONLINEAR:
        if (is(q, "k") || is(q, "c") || is(q, "dt_nominal") || is(q, "e_nominal"))
            return 0;
        return run_value(c, &a->nonlinear, q, v);
    case CP_COL_LIN_A:
    case CP_COL_LIN_B: {
        if ((col == CP_COL_LIN_B && !a->have_lin_b) || (col == CP_COL_LIN_A && !a->have_lin_a))
            return 0;
        const cp_linear *l = col == CP_COL_LIN_A ? &a->lin_a : &a->lin_b;
        if (is(q, "k")) *v = l->k;
        else if (is(q, "c")) *v = l->c;
        else if (is(q, "dt_nominal")) *v = l->dt_nominal;
        else if (is(q, "e_nominal")) *v = l->e_nominal;
        else return run_value(c, &l->run, q, v);
        return 1;
    }
    case CP_COL_MOMENTUM: {
        const cp_momentum *m = &a->momentum;
        if (is(q, "v20")) *v = c->striking.speed;
        else if (is(q, "v10")) *v = c->struck.speed;
        else if (is(q, "dv1")) *v = m->dv1;
        else if (is(q, "dv2")) *v = m->dv2;
        else if (is(q, "dt")) *v = m->dt;
        else if (is(q, "e")) *v = m->e_effective;
        else if (is(q, "pf")) *v = m->pf1 + m->pf2;
        else if (is(q, "impulse")) *v = m->impulse;
        else if (is(q, "V1")) *v = m->V1;
        else if (is(q, "V2")) *v = m->V2;
        /* average accelerations are the only ones impulse-momentum gives */
        else if (is(q, "avg1") && m->dt > 0) *v = m->dv1 / m->dt;
        else if (is(q, "avg2") && m->dt > 0) *v = m->dv2 / m->dt;
        else return 0;
        return 1;
    }
    case CP_COL_EXPERIMENT: {
        const cp_experiment *x = &a->input.experiment;
        if (is(q, "v20")) return opt(x->v20, v);
        if (is(q, "v10")) return opt(x->v10, v);
        if (is(q, "dv1")) return opt(x->dv1, v);
        if (is(q, "dv2")) return opt(x->dv2, v);
        if (is(q, "dt")) return opt(x->dt, v);
        if (is(q, "e")) return opt(x->e, v);
        if (is(q, "pf")) return opt(x->pf, v);
        return a->measured && measured_value(a->measured, q, v);
    }
    case CP_COL_PUBLISHED: {
        const cp_published *p = &a->input.published;
        if (is(q, "dt")) return opt(p->dt, v);
        if (is(q, "e")) return opt(p->e, v);
        if (is(q, "dv1")) return opt(p->dv1, v);
        if (is(q, "dv2")) return opt(p->dv2, v);
        if (is(q, "pf")) return opt(p->pf, v);
        if (is(q, "impulse")) return opt(p->impulse, v);
        /* published accelerations are in g (as the paper prints them) */
        if (is(q, "peak1") && opt(p->peak_accel1_g, v)) { *v *= g; return 1; }
        if (is(q, "peak2") && opt(p->peak_accel2_g, v)) { *v *= g; return 1; }
        if (is(q, "dt_nominal")) return opt(p->lin_b_dt_nominal, v);
        if (is(q, "e_nominal")) return opt(p->lin_b_e_nominal, v);
        return 0;
    }
    case CP_COL_COUNT: break;
    }
    return 0;
}

int cp_qty_possible(cp_model_col col, const cp_qty *q)
{
    static const char *const experiment[] = {
        "v20",    "v10",  "dv1",    "dv2",  "dt",     "e",       "pf",      "peak1",  "peak2",
        "tpeak1", "tpeak2", "dv1peak", "dv2peak", "tdv1peak", "avg1p", "ratio1p", "avg1",
        "ratio1", "avg2", "ratio2", "V1",   "V2",     "impulse", NULL};
    static const char *const momentum[] = {"v20", "v10", "dv1", "dv2", "dt",  "e",
                                           "pf",  "impulse", "V1", "V2", "avg1", "avg2", NULL};
    static const char *const published[] = {"dt", "e", "dv1", "dv2", "pf", "impulse", "peak1",
                                            "peak2", "dt_nominal", "e_nominal", NULL};
    const char *const *list = NULL;
    switch (col) {
    case CP_COL_EXPERIMENT: list = experiment; break;
    case CP_COL_MOMENTUM: list = momentum; break;
    case CP_COL_PUBLISHED: list = published; break;
    case CP_COL_NONLINEAR:
        return !(is(q, "k") || is(q, "c") || is(q, "dt_nominal") || is(q, "e_nominal"));
    default: return 1;
    }
    for (size_t i = 0; list[i]; i++)
        if (is(q, list[i]))
            return 1;
    return 0;
}

/* ---- number formatting --------------------------------------------------- */

char *cp_field_number(double v, int decimals, char *buf, size_t n)
{
    return cp_format_fixed(v, decimals, 0, "n/a", buf, n);
}

double cp_field_to_unit(double si, cp_dim dim, const char *unit, double g)
{
    double f = 1.0;
    if (unit[0] && cp_units_factor(unit, dim, g, &f, NULL) != CP_OK)
        return (double)NAN; /* printed as n/a: never a number in the wrong unit */
    return si / f;
}

static double to_unit(const cp_qty *q, double si, double g)
{
    return cp_field_to_unit(si, q->dim, q->unit, g);
}

char *cp_qty_format(const cp_qty *q, double si, double g, char *buf, size_t n)
{
    return cp_field_number(to_unit(q, si, g), q->decimals, buf, n);
}

char *cp_qty_format_measured(const cp_qty *q, double si, double g, char *buf, size_t n)
{
    double v = to_unit(q, si, g);
    int d = 0;
    for (; d < q->decimals; d++) {
        char tmp[64];
        cp_format_fixed(v, d, 0, NULL, tmp, sizeof tmp);
        if (fabs(strtod(tmp, NULL) - v) <= 1e-9 * fmax(1.0, fabs(v)))
            break;
    }
    return cp_field_number(v, d, buf, n);
}

/* ---- placeholders -------------------------------------------------------- */

/* Where a placeholder's value comes from. */
typedef enum src_kind {
    SRC_META_TEXT,  /* a string of cp_report_meta */
    SRC_META_NUM,   /* rtol, atol, g, count */
    SRC_PAGE,
    SRC_SCEN_TEXT,  /* scenario.title, struck.name, ... */
    SRC_SCEN_NUM,   /* struck.mass, contact.k, ... */
    SRC_MODEL,      /* nonlinear.dv1, ... */
    SRC_COUNTER,    /* table.next, figure.next: numbers tables and figures get */
    SRC_SENTENCE    /* summary.struck_dv: words built from the analysis */
} src_kind;

typedef struct field_def {
    const char *name;
    src_kind src;
    cp_dim dim;
    const char *unit; /* default display unit */
    int decimals;
} field_def;

static const field_def defs[] = {
    {"case.title", SRC_META_TEXT, CP_DIM_NONE, "", 0},
    {"case.file", SRC_META_TEXT, CP_DIM_NONE, "", 0},
    {"case.sha256", SRC_META_TEXT, CP_DIM_NONE, "", 0},
    {"template.file", SRC_META_TEXT, CP_DIM_NONE, "", 0},
    {"template.sha256", SRC_META_TEXT, CP_DIM_NONE, "", 0},
    {"report.analyst", SRC_META_TEXT, CP_DIM_NONE, "", 0},
    {"report.firm", SRC_META_TEXT, CP_DIM_NONE, "", 0},
    {"report.case_number", SRC_META_TEXT, CP_DIM_NONE, "", 0},
    {"report.draft", SRC_META_TEXT, CP_DIM_NONE, "", 0},
    {"summary.struck_dv", SRC_SENTENCE, CP_DIM_NONE, "", 0},
    {"table.next", SRC_COUNTER, CP_DIM_NONE, "", 0},
    {"table.next+1", SRC_COUNTER, CP_DIM_NONE, "", 1},
    {"table.next+2", SRC_COUNTER, CP_DIM_NONE, "", 2},
    {"figure.next", SRC_COUNTER, CP_DIM_NONE, "", 0},
    {"figure.next+3", SRC_COUNTER, CP_DIM_NONE, "", 3},
    {"report.date", SRC_META_TEXT, CP_DIM_NONE, "", 0},
    {"report.title", SRC_META_TEXT, CP_DIM_NONE, "", 0},
    {"crashpulse.version", SRC_META_TEXT, CP_DIM_NONE, "", 0},
    {"crashpulse.rev", SRC_META_TEXT, CP_DIM_NONE, "", 0},
    {"solver.name", SRC_META_TEXT, CP_DIM_NONE, "", 0},
    {"solver.rtol", SRC_META_NUM, CP_DIM_NONE, "", -1},
    {"solver.atol", SRC_META_NUM, CP_DIM_NONE, "", -1},
    {"g", SRC_META_NUM, CP_DIM_ACCEL, "m/s2", 5},
    {"scenario.count", SRC_META_NUM, CP_DIM_NONE, "", 0},
    {"page", SRC_PAGE, CP_DIM_NONE, "", 0},
    {"pages", SRC_PAGE, CP_DIM_NONE, "", 0},
    {"scenario.name", SRC_SCEN_TEXT, CP_DIM_NONE, "", 0},
    {"scenario.title", SRC_SCEN_TEXT, CP_DIM_NONE, "", 0},
    {"scenario.notes", SRC_SCEN_TEXT, CP_DIM_NONE, "", 0},
    {"struck.name", SRC_SCEN_TEXT, CP_DIM_NONE, "", 0},
    {"striking.name", SRC_SCEN_TEXT, CP_DIM_NONE, "", 0},
    {"struck.mass", SRC_SCEN_NUM, CP_DIM_MASS, "kg", 0},
    {"striking.mass", SRC_SCEN_NUM, CP_DIM_MASS, "kg", 0},
    {"struck.weight", SRC_SCEN_NUM, CP_DIM_FORCE, "kN", 2},
    {"striking.weight", SRC_SCEN_NUM, CP_DIM_FORCE, "kN", 2},
    {"struck.speed", SRC_SCEN_NUM, CP_DIM_SPEED, "m/s", 2},
    {"striking.speed", SRC_SCEN_NUM, CP_DIM_SPEED, "m/s", 2},
    {"struck.brake", SRC_SCEN_NUM, CP_DIM_NONE, "", 2},
    {"striking.brake", SRC_SCEN_NUM, CP_DIM_NONE, "", 2},
    {"contact.k", SRC_SCEN_NUM, CP_DIM_STIFFNESS, "kN/m", 1},
    {"contact.cd", SRC_SCEN_NUM, CP_DIM_DAMPING, "kN.s/m2", 1},
    {"contact.a", SRC_SCEN_NUM, CP_DIM_NONE, "", -1},
    {"contact.b", SRC_SCEN_NUM, CP_DIM_NONE, "", -1},
    {"contact.c", SRC_SCEN_NUM, CP_DIM_NONE, "", -1},
    {"contact.d", SRC_SCEN_NUM, CP_DIM_NONE, "", -1},
    {"closing_speed", SRC_SCEN_NUM, CP_DIM_SPEED, "m/s", 2},
};
#define N_DEFS (sizeof defs / sizeof defs[0])

/* A parsed placeholder: name, unit (may be ""), decimals (-1: default). */
typedef struct ph {
    char name[64], unit[32];
    int decimals;
    int has_unit;
    const field_def *def;
    int col;
    const cp_qty *q;
} ph;

static cp_status parse_ph(const char *body, size_t len, int pages_ok, ph *p, cp_error *err)
{
    memset(p, 0, sizeof *p);
    p->decimals = -1;
    p->col = -1;
    char tmp[160];
    if (len == 0 || len >= sizeof tmp)
        return cp_error_set(err, CP_ERR_INPUT, "placeholder {%.*s} is empty or too long",
                            (int)(len > 40 ? 40 : len), body);
    memcpy(tmp, body, len);
    tmp[len] = '\0';
    char *u = strchr(tmp, ':');
    char *dec = NULL;
    if (u) {
        *u++ = '\0';
        dec = strchr(u, ':');
        if (dec)
            *dec++ = '\0';
    }
    if (strlen(tmp) >= sizeof p->name || (u && strlen(u) >= sizeof p->unit))
        return cp_error_set(err, CP_ERR_INPUT, "placeholder {%s} is too long", tmp);
    snprintf(p->name, sizeof p->name, "%s", tmp);
    if (u && *u) {
        snprintf(p->unit, sizeof p->unit, "%s", u);
        p->has_unit = 1;
    }
    if (dec) {
        char *end;
        long dv = strtol(dec, &end, 10);
        if (!*dec || *end || dv < 0 || dv > 9)
            return cp_error_set(err, CP_ERR_INPUT,
                                "placeholder {%.*s}: expected a number of decimals 0-9 after "
                                "the second ':', found \"%s\"",
                                (int)len, body, dec);
        p->decimals = (int)dv;
    }

    cp_dim dim = CP_DIM_NONE;
    for (size_t i = 0; i < N_DEFS; i++)
        if (strcmp(defs[i].name, p->name) == 0)
            p->def = &defs[i];
    if (p->def) {
        if (p->def->src == SRC_PAGE && !pages_ok)
            return cp_error_set(err, CP_ERR_INPUT,
                                "placeholder {%s} is only available in @header and @footer",
                                p->name);
        int text = p->def->src == SRC_META_TEXT || p->def->src == SRC_SCEN_TEXT ||
                   p->def->src == SRC_PAGE || p->def->src == SRC_COUNTER ||
                   p->def->src == SRC_SENTENCE;
        if (text && (p->has_unit || p->decimals >= 0))
            return cp_error_set(err, CP_ERR_INPUT,
                                "placeholder {%.*s}: %s is text and takes no unit or decimals",
                                (int)len, body, p->name);
        dim = p->def->dim;
    } else {
        char *dot = strchr(p->name, '.');
        if (dot) {
            *dot = '\0';
            p->col = cp_model_col_find(p->name);
            p->q = cp_qty_find(dot + 1);
            *dot = '.';
        }
        if (p->col < 0 || !p->q)
            return cp_error_set(err, CP_ERR_INPUT,
                                "unknown placeholder {%s}: expected case.*, report.*, "
                                "scenario.*, struck.*, striking.*, contact.*, or MODEL.QUANTITY "
                                "with MODEL one of experiment, nonlinear, lin_a, lin_b, "
                                "momentum, published (see the README)",
                                p->name);
        if (!cp_qty_possible((cp_model_col)p->col, p->q))
            return cp_error_set(err, CP_ERR_INPUT,
                                "placeholder {%s}: the %s column has no quantity \"%s\"",
                                p->name, cp_model_col_key((cp_model_col)p->col), p->q->key);
        dim = p->q->dim;
    }
    if (p->has_unit) {
        double f;
        cp_error uerr;
        if (cp_units_factor(p->unit, dim, 9.80665, &f, &uerr) != CP_OK)
            return cp_error_set(err, CP_ERR_INPUT, "placeholder {%.*s}: %s", (int)len, body,
                                uerr.msg);
    }
    return CP_OK;
}

/* Walk text calling fn for each placeholder; "{{" and "}}" are braces. */
cp_status cp_field_check_text(const char *text, int pages_ok, cp_error *err)
{
    for (const char *s = text; *s; s++) {
        if (s[0] == '{' && s[1] == '{') {
            s++;
            continue;
        }
        if (s[0] == '}' && s[1] == '}') {
            s++;
            continue;
        }
        if (*s == '}')
            return cp_error_set(err, CP_ERR_INPUT,
                                "a '}' without its '{' (write }} for a literal brace)");
        if (*s != '{')
            continue;
        const char *end = strchr(s + 1, '}');
        const char *nested = strchr(s + 1, '{');
        if (!end || (nested && nested < end))
            return cp_error_set(err, CP_ERR_INPUT,
                                "placeholder starting at \"%.20s\" has no closing '}'", s);
        ph p;
        cp_status st = parse_ph(s + 1, (size_t)(end - s - 1), pages_ok, &p, err);
        if (st != CP_OK)
            return st;
        s = end;
    }
    return CP_OK;
}

static double scen_num(const cp_case *c, const char *name)
{
    if (strcmp(name, "struck.mass") == 0) return c->struck.mass;
    if (strcmp(name, "striking.mass") == 0) return c->striking.mass;
    if (strcmp(name, "struck.weight") == 0) return c->struck.mass * c->g;
    if (strcmp(name, "striking.weight") == 0) return c->striking.mass * c->g;
    if (strcmp(name, "struck.speed") == 0) return c->struck.speed;
    if (strcmp(name, "striking.speed") == 0) return c->striking.speed;
    if (strcmp(name, "struck.brake") == 0) return c->struck.brake;
    if (strcmp(name, "striking.brake") == 0) return c->striking.brake;
    if (strcmp(name, "contact.k") == 0) return c->contact.k;
    if (strcmp(name, "contact.cd") == 0) return c->contact.cd;
    if (strcmp(name, "contact.a") == 0) return c->contact.a;
    if (strcmp(name, "contact.b") == 0) return c->contact.b;
    if (strcmp(name, "contact.c") == 0) return c->contact.c;
    if (strcmp(name, "contact.d") == 0) return c->contact.d;
    if (strcmp(name, "closing_speed") == 0) return c->striking.speed - c->struck.speed;
    return (double)NAN;
}

static const char *scen_text(const cp_case *c, const char *name)
{
    if (strcmp(name, "scenario.name") == 0) return c->name;
    if (strcmp(name, "scenario.title") == 0) return c->title;
    if (strcmp(name, "scenario.notes") == 0) return c->notes;
    if (strcmp(name, "struck.name") == 0) return c->struck.name;
    if (strcmp(name, "striking.name") == 0) return c->striking.name;
    return "";
}

static const char *meta_text(const cp_report_meta *m, const char *name)
{
    const char *v = NULL;
    if (strcmp(name, "case.title") == 0) v = m->case_title;
    else if (strcmp(name, "case.file") == 0) v = m->case_file;
    else if (strcmp(name, "case.sha256") == 0) v = m->case_sha256;
    else if (strcmp(name, "template.file") == 0) v = m->template_file;
    else if (strcmp(name, "template.sha256") == 0) v = m->template_sha256;
    else if (strcmp(name, "report.analyst") == 0) v = m->analyst;
    else if (strcmp(name, "report.firm") == 0) v = m->firm;
    else if (strcmp(name, "report.case_number") == 0) v = m->case_number;
    else if (strcmp(name, "report.draft") == 0) v = m->draft;
    else if (strcmp(name, "report.date") == 0) v = m->date;
    else if (strcmp(name, "report.title") == 0) v = m->title;
    else if (strcmp(name, "crashpulse.version") == 0) v = m->version;
    else if (strcmp(name, "crashpulse.rev") == 0) v = m->rev;
    else if (strcmp(name, "solver.name") == 0) v = m->solver;
    return v ? v : "";
}

/* Format number v (SI) of dimension dim in unit (or default_unit). */
static void format_num(double v, cp_dim dim, const ph *p, const char *default_unit,
                       int default_dec, double g, char *out, size_t n)
{
    const char *unit = p->has_unit ? p->unit : default_unit;
    double x = cp_field_to_unit(v, dim, unit, g);
    int d = p->decimals;
    if (d < 0) {
        if (!p->has_unit && default_dec >= 0)
            d = default_dec;
        else if (x == 0 || !isfinite(x))
            d = 0;
        else {
            /* four significant digits in a unit chosen by the template */
            d = 3 - (int)floor(log10(fabs(x)));
            if (d < 0)
                d = 0;
            if (default_dec < 0 && !p->has_unit) {
                snprintf(out, n, "%g", x);
                return;
            }
        }
    }
    cp_field_number(x, d, out, n);
}

/* The struck car's speed change for a summary sentence: the peak value
 * where braking took part of it back during contact (MODEL.md). */
static void struck_dv_sentence(const cp_analysis *a, char *out, size_t n)
{
    const cp_run *r = &a->nonlinear;
    char v[32], kmh[32], mph[32], t[32], end[32];
    cp_field_number(r->dv1_peak, 3, v, sizeof v);
    cp_field_number(r->dv1_peak * 3.6, 2, kmh, sizeof kmh);
    cp_field_number(r->dv1_peak * 3600.0 / 1609.344, 2, mph, sizeof mph);
    if (fabs(r->dv1_peak - r->dv1) <= 1e-3 + 0.01 * fabs(r->dv1_peak)) {
        snprintf(out, n, "a speed change of the struck car of %s m/s (%s km/h, %s mph)", v, kmh,
                 mph);
        return;
    }
    cp_field_number(r->t_dv1_peak, 3, t, sizeof t);
    cp_field_number(r->dv1, 3, end, sizeof end);
    snprintf(out, n,
             "a peak speed change of the struck car of %s m/s (%s km/h, %s mph), reached at "
             "t = %s s; its brakes then slowed it while the bumpers were still in contact, so "
             "that its speed change at the end of contact is only %s m/s",
             v, kmh, mph, t, end);
}

static void expand_one(const cp_field_ctx *ctx, const ph *p, char *out, size_t n)
{
    const cp_report_meta *m = ctx->meta;
    const cp_analysis *a = ctx->a;
    double g = a ? a->input.g : (m ? m->g : 9.80665);
    snprintf(out, n, "n/a");
    if (p->def) {
        switch (p->def->src) {
        case SRC_META_TEXT:
            if (m)
                snprintf(out, n, "%s", meta_text(m, p->name));
            return;
        case SRC_META_NUM: {
            if (!m)
                return;
            double v = strcmp(p->name, "solver.rtol") == 0   ? m->rtol
                       : strcmp(p->name, "solver.atol") == 0 ? m->atol
                       : strcmp(p->name, "g") == 0           ? m->g
                                                             : (double)m->n_scenarios;
            format_num(v, p->def->dim, p, p->def->unit, p->def->decimals, g, out, n);
            return;
        }
        case SRC_PAGE:
            snprintf(out, n, "%d", strcmp(p->name, "page") == 0 ? ctx->page : ctx->pages);
            return;
        case SRC_SCEN_TEXT:
            /* a page outside the scenarios: its title is the case's */
            if (ctx->outside && m && strcmp(p->name, "scenario.title") == 0)
                snprintf(out, n, "%s", m->case_title);
            else if (a) {
                /* a title describes the file's inputs: a run whose inputs were
                 * overridden says so wherever its title appears (headings,
                 * running headers, figure titles of templates) */
                int mark = strcmp(p->name, "scenario.title") == 0 && a->input.overridden[0] &&
                           a->input.title[0];
                snprintf(out, n, "%s%s", scen_text(&a->input, p->name),
                         mark ? " (overridden)" : "");
            }
            return;
        case SRC_SCEN_NUM:
            if (a)
                format_num(scen_num(&a->input, p->name), p->def->dim, p, p->def->unit,
                           p->def->decimals, g, out, n);
            return;
        case SRC_MODEL: return;
        case SRC_COUNTER:
            /* the def's decimals field holds the offset from the next number */
            snprintf(out, n, "%d",
                     (p->name[0] == 't' ? ctx->next_table : ctx->next_figure) +
                         p->def->decimals);
            return;
        case SRC_SENTENCE:
            if (a)
                struck_dv_sentence(a, out, n);
            return;
        }
        return;
    }
    double v;
    if (!a || !cp_qty_value(a, (cp_model_col)p->col, p->q, &v))
        return;
    if (p->col == CP_COL_EXPERIMENT && !p->has_unit && p->decimals < 0)
        cp_qty_format_measured(p->q, v, g, out, n);
    else
        format_num(v, p->q->dim, p, p->q->unit, p->q->decimals, g, out, n);
}

int cp_field_expand(const cp_field_ctx *ctx, const char *text, char *out, size_t n)
{
    size_t o = 0;
    int cut = 0;
    if (n == 0)
        return text[0] != '\0';
    const char *s = text;
    while (*s && !cut) {
        if (o + 1 >= n) {
            cut = 1;
            break;
        }
        if ((s[0] == '{' && s[1] == '{') || (s[0] == '}' && s[1] == '}')) {
            out[o++] = *s;
            s += 2;
            continue;
        }
        const char *end = s[0] == '{' ? strchr(s + 1, '}') : NULL;
        ph p;
        if (!end || parse_ph(s + 1, (size_t)(end - s - 1), 1, &p, NULL) != CP_OK) {
            out[o++] = *s++;
            continue;
        }
        /* the longest value: a case file's path as shown, or a case's notes */
        char val[CP_PATH_MAX + 64];
        expand_one(ctx, &p, val, sizeof val);
        size_t vl = strlen(val);
        if (vl > n - 1 - o) {
            vl = n - 1 - o;
            cut = 1;
        }
        memcpy(out + o, val, vl);
        o += vl;
        s = end + 1;
    }
    out[o] = '\0';
    return cut;
}
