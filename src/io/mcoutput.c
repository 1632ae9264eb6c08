/* mcoutput.c — Monte Carlo results as a table, JSON and CSV (mcoutput.h).
 *
 * The table is for people: four significant digits, speeds in m/s,
 * accelerations in g (the case's g), force in kN, crush in mm. JSON and
 * CSV are SI at full precision (17 significant digits; a number that is
 * not finite is null in JSON and empty in CSV).
 */
#include "crashpulse/mcoutput.h"

#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "crashpulse/numfmt.h"
#include "crashpulse/uncparse.h"
#include "crashpulse/units.h"

#ifndef CP_VERSION
#define CP_VERSION "unknown"
#endif

#define MO_DASH "\xe2\x80\x94" /* U+2014 */

typedef struct mo_out {
    const char *label;
    const char *unit;
    double scale; /* shown = SI * scale; 0: divide by g */
    const char *csv;
} mo_out;

static const mo_out mo_outs[CP_MC_NOUT] = {
    {"Δv1, struck car", "m/s", 1.0, "dv1_m_s"},
    {"Δv1 peak", "m/s", 1.0, "dv1_peak_m_s"},
    {"Δv2, striking car", "m/s", 1.0, "dv2_m_s"},
    {"peak accel., struck", "g", 0.0, "peak_accel1_m_s2"},
    {"peak accel., striking", "g", 0.0, "peak_accel2_m_s2"},
    {"avg. accel., struck", "g", 0.0, "avg_accel1_m_s2"},
    {"avg. accel., striking", "g", 0.0, "avg_accel2_m_s2"},
    {"Δt", "s", 1.0, "dt_s"},
    {"e", "", 1.0, "e"},
    {"peak force", "kN", 1e-3, "peak_force_N"},
    {"max. crush", "mm", 1e3, "max_crush_m"},
    {"k", "kN/m", 1e-3, "k_si"},
    {"c'd", "kN·s/m²", 1e-3, "cd_si"},
};

static cp_status mo_check(FILE *f, cp_error *err)
{
    if (ferror(f))
        return cp_error_set(err, CP_ERR_IO, "cannot write the Monte Carlo results");
    return CP_OK;
}

/* ---- table ----------------------------------------------------------------------- */

/* Four significant digits in fixed notation, no "-0". */
static void mo_num(char *buf, size_t n, double v)
{
    if (!isfinite(v)) {
        snprintf(buf, n, "%s", MO_DASH);
        return;
    }
    double a = fabs(v);
    int dec = a == 0.0 ? 3 : 3 - (int)floor(log10(a));
    if (dec < 0)
        dec = 0;
    if (dec > 6)
        dec = 6;
    snprintf(buf, n, "%.*f", dec, v);
    int zero = 1;
    for (const char *p = buf; *p; p++)
        if (*p >= '1' && *p <= '9')
            zero = 0;
    if (zero && buf[0] == '-')
        memmove(buf, buf + 1, strlen(buf));
}

/* Width in characters of UTF-8 text. */
static size_t mo_width(const char *s)
{
    size_t w = 0;
    for (; *s; s++)
        w += ((unsigned char)*s & 0xC0) != 0x80;
    return w;
}

static void mo_pad(FILE *f, const char *s, size_t width, int right)
{
    size_t w = mo_width(s);
    if (right)
        for (size_t i = w; i < width; i++)
            fputc(' ', f);
    fputs(s, f);
    if (!right)
        for (size_t i = w; i < width; i++)
            fputc(' ', f);
}

static double mo_shown(const cp_mc_result *r, int o, double si)
{
    return mo_outs[o].scale == 0.0 ? si / r->g : si * mo_outs[o].scale;
}

/* whether input key k of r is uncertain (not fixed) */
static int mo_uncertain(const cp_mc_result *r, cp_unc_key k)
{
    for (size_t i = 0; i < r->spec.n; i++)
        if (r->spec.in[i].key == k && r->spec.in[i].dist.kind != CP_DIST_FIXED)
            return 1;
    return 0;
}

double cp_mc_input_shown(const cp_mc_result *r, size_t i, double si, char *unit, size_t n)
{
    cp_dim d = cp_unc_key_dim(r->spec.in[i].key);
    switch (d) {
    case CP_DIM_STIFFNESS:
        if (r->exp_a == 1.0 && !mo_uncertain(r, CP_UNC_CONTACT_A))
            snprintf(unit, n, "kN/m");
        else
            snprintf(unit, n, "kN/m^a");
        return si * 1e-3;
    case CP_DIM_DAMPING:
        if (r->exp_b == 1.0 && r->exp_c == 1.0 && !mo_uncertain(r, CP_UNC_CONTACT_B) &&
            !mo_uncertain(r, CP_UNC_CONTACT_C))
            snprintf(unit, n, "kN·s/m²");
        else
            snprintf(unit, n, "kN·s^b/m^(b+c)");
        return si * 1e-3;
    case CP_DIM_FORCE:
        snprintf(unit, n, "kN");
        return si * 1e-3;
    default:
        snprintf(unit, n, "%s", cp_units_si_name(d));
        return si;
    }
}

static void mo_failures(FILE *f, const cp_mc_result *r)
{
    const cp_mc_summary *s = r->summary;
    size_t failed = s->total - s->n_ok;
    fprintf(f, "  succeeded %zu of %zu samples", s->n_ok, s->total);
    if (!failed) {
        fputs("; none failed\n", f);
        return;
    }
    fprintf(f, "; %zu failed, counted by reason and left out of every statistic:\n", failed);
    for (int k = 1; k < CP_MC_FAIL_COUNT; k++)
        if (s->failed[k])
            fprintf(f, "    %s: %zu (%s)\n", cp_mc_fail_name(k), s->failed[k], cp_mc_fail_text(k));
}

/* text wrapped at 100 characters, each line indented by two spaces */
static void mo_para(FILE *f, const char *text)
{
    const size_t width = 98;
    const char *p = text;
    while (*p) {
        const char *line = p, *brk = NULL;
        size_t w = 0;
        for (const char *q = p; *q; q++) {
            if (*q == ' ')
                brk = q;
            w += ((unsigned char)*q & 0xC0) != 0x80;
            if (w > width && brk)
                break;
            if (!q[1])
                brk = q + 1;
        }
        if (!brk)
            brk = line + strlen(line);
        fprintf(f, "  %.*s\n", (int)(brk - line), line);
        p = *brk ? brk + 1 : brk;
    }
}

/* How the collisions ended: second impacts and cars at rest in contact. */
static void mo_endings(FILE *f, const cp_mc_result *r)
{
    char text[1200];
    if (r->summary->n_ok == 0)
        return;
    mo_para(f, cp_mc_ending_text(r->summary, CP_MC_TEXT_SECOND, r->t_end, text, sizeof text));
    if (*cp_mc_ending_text(r->summary, CP_MC_TEXT_REST, r->t_end, text, sizeof text))
        mo_para(f, text);
}

/* Tornado of output o, inputs sorted by the width of their swing. */
static void mo_tornado(FILE *f, const cp_mc_result *r, int o)
{
    const cp_mc_tornado *t = &r->tornado;
    char b0[32], b1[32], b2[32], b3[32];
    mo_num(b0, sizeof b0, mo_shown(r, o, t->base[o]));
    fprintf(f, "\n  Tornado of %s (%s): each input alone at its 5th and 95th percentile, the "
               "others at their medians (all at medians: %s%s%s)\n",
            mo_outs[o].label, mo_outs[o].unit[0] ? mo_outs[o].unit : "no unit",
            t->base_fail ? "failed" : b0, t->base_fail || !mo_outs[o].unit[0] ? "" : " ",
            t->base_fail ? "" : mo_outs[o].unit);
    size_t order[CP_UNC_MAX_INPUTS];
    cp_mc_tornado_order(t, o, order);
    fputs("    ", f);
    mo_pad(f, "input", 18, 0);
    mo_pad(f, "at p5", 12, 1);
    mo_pad(f, "at p95", 12, 1);
    mo_pad(f, "output low", 12, 1);
    mo_pad(f, "output high", 12, 1);
    fputs("  input unit\n", f);
    int one_sided = 0;
    for (size_t k = 0; k < t->n_in; k++) {
        size_t i = order[k];
        char unit[48];
        fputs("    ", f);
        mo_pad(f, cp_unc_key_name(r->spec.in[i].key), 18, 0);
        mo_num(b0, sizeof b0, cp_mc_input_shown(r, i, t->in_lo[i], unit, sizeof unit));
        mo_num(b1, sizeof b1, cp_mc_input_shown(r, i, t->in_hi[i], unit, sizeof unit));
        if (t->lo_fail[i])
            snprintf(b2, sizeof b2, "failed");
        else
            mo_num(b2, sizeof b2, mo_shown(r, o, t->lo[i][o]));
        if (t->hi_fail[i])
            snprintf(b3, sizeof b3, "failed");
        else
            mo_num(b3, sizeof b3, mo_shown(r, o, t->hi[i][o]));
        mo_pad(f, b0, 12, 1);
        mo_pad(f, b1, 12, 1);
        mo_pad(f, b2, 12, 1);
        mo_pad(f, b3, 12, 1);
        fprintf(f, "  %s\n", unit);
        one_sided |= t->lo_fail[i] || t->hi_fail[i];
    }
    if (one_sided)
        fputs("    Widest swing first; an input with no result at one end is ranked by the side "
              "that ran (from the median run to its other end), one with none at either end "
              "comes last.\n", f);
}

static const int mo_key_outs[] = {CP_MC_DV1_PEAK, CP_MC_PEAK_ACCEL1, CP_MC_DV2, CP_MC_DT, CP_MC_E};
#define MO_NKEY (sizeof mo_key_outs / sizeof mo_key_outs[0])

/* "0.990±0.052": an index and the half-width of its 95 % interval */
static void mo_index(char *b, size_t n, double v, double se)
{
    if (!isfinite(v)) {
        snprintf(b, n, "%s", MO_DASH);
        return;
    }
    char x[48], h[48];
    cp_format_fixed(v, 3, 0, MO_DASH, x, sizeof x);
    if (isfinite(se))
        snprintf(b, n, "%s±%s", x, cp_format_fixed(1.96 * se, 3, 0, MO_DASH, h, sizeof h));
    else
        snprintf(b, n, "%s", x);
}

/* One row per uncertain input, one column per key output: Spearman
 * correlations (e NULL) or Sobol indices with their standard errors e
 * (m[input][output]). */
static void mo_input_table(FILE *f, const cp_mc_result *r, const double (*m)[CP_MC_NOUT],
                           const double (*e)[CP_MC_NOUT])
{
    static const char *const kh[MO_NKEY] = {"Δv1 peak", "peak acc.1", "Δv2", "Δt", "e"};
    size_t w = e ? 14 : 12;
    char b[96];
    fputs("  ", f);
    mo_pad(f, "input", 18, 0);
    for (size_t k = 0; k < MO_NKEY; k++)
        mo_pad(f, kh[k], w, 1);
    fputc('\n', f);
    for (size_t i = 0; i < r->spec.n; i++) {
        fputs("  ", f);
        mo_pad(f, cp_unc_key_name(r->spec.in[i].key), 18, 0);
        for (size_t k = 0; k < MO_NKEY; k++) {
            int o = mo_key_outs[k];
            if (e)
                mo_index(b, sizeof b, m[i][o], e[i][o]);
            else
                cp_format_fixed(m[i][o], 3, 0, MO_DASH, b, sizeof b);
            mo_pad(f, b, w, 1);
        }
        fputc('\n', f);
    }
}

static void mo_table_one(FILE *f, const cp_mc_result *r)
{
    const cp_mc_summary *s = r->summary;
    char b[32];
    fprintf(f, "Monte Carlo: %s%s%s\n", r->name, r->title[0] ? " \xe2\x80\x94 " : "", r->title);
    fprintf(f, "  %ld samples, seed %llu; %s\n", r->spec.samples,
            (unsigned long long)r->spec.seed,
            r->spec.target_mode
                ? "target mode: each sample's k and c'd are fitted to its drawn Δt and e"
                : "parameter mode: each sample runs the drawn inputs");
    mo_failures(f, r);
    mo_endings(f, r);

    fputs("\n  ", f);
    mo_pad(f, "input", 18, 0);
    mo_pad(f, "distribution (as given)", 50, 0);
    mo_pad(f, "p5", 11, 1);
    mo_pad(f, "median", 11, 1);
    mo_pad(f, "p95", 11, 1);
    fputs("  unit\n", f);
    for (size_t i = 0; i < r->spec.n; i++) {
        fputs("  ", f);
        mo_pad(f, cp_unc_key_name(r->spec.in[i].key), 18, 0);
        mo_pad(f, r->spec.in[i].text, 50, 0);
        double v[3] = {r->tornado.in_lo[i], r->tornado.in_base[i], r->tornado.in_hi[i]};
        char unit[48];
        for (int k = 0; k < 3; k++) {
            mo_num(b, sizeof b, cp_mc_input_shown(r, i, v[k], unit, sizeof unit));
            mo_pad(f, b, 11, 1);
        }
        fprintf(f, "  %s\n", unit);
    }

    fputs("\n  ", f);
    mo_pad(f, "output", 22, 0);
    mo_pad(f, "unit", 8, 0);
    mo_pad(f, "mean", 10, 1);
    mo_pad(f, "sd", 10, 1);
    static const char *const ph[CP_MC_NPCT] = {"p1", "p5", "p25", "p50", "p75", "p95", "p99"};
    for (int k = 0; k < CP_MC_NPCT; k++)
        mo_pad(f, ph[k], 10, 1);
    fputc('\n', f);
    for (int o = 0; o < CP_MC_NOUT; o++) {
        if (!cp_mc_out_shown(r, o))
            continue;
        const cp_mc_stat *st = &s->out[o];
        fputs("  ", f);
        mo_pad(f, mo_outs[o].label, 22, 0);
        mo_pad(f, mo_outs[o].unit[0] ? mo_outs[o].unit : "-", 8, 0);
        mo_num(b, sizeof b, mo_shown(r, o, st->mean));
        mo_pad(f, b, 10, 1);
        mo_num(b, sizeof b, mo_outs[o].scale == 0.0 ? st->sd / r->g : st->sd * mo_outs[o].scale);
        mo_pad(f, b, 10, 1);
        for (int k = 0; k < CP_MC_NPCT; k++) {
            mo_num(b, sizeof b, mo_shown(r, o, st->p[k]));
            mo_pad(f, b, 10, 1);
        }
        fputc('\n', f);
    }
    fputs("  Percentiles are exact order statistics of the successful samples, interpolated "
          "linearly (type 7).\n", f);

    fputs("\n  Spearman rank correlation of each input with the outputs\n", f);
    mo_input_table(f, r, s->spearman, NULL);
    if (s->have_sobol) {
        fprintf(f, "\n  First-order Sobol indices S_i, each with the half-width of its 95 %% "
                   "confidence interval (1.96 standard errors)\n  (Saltelli 2010 estimator, "
                   "outputs centred by their mean; %zu samples of %zu runs each)\n",
                s->sobol_n, r->spec.n + 2);
        mo_input_table(f, r, s->sobol, s->sobol_se);
        fputs("\n  Total-order Sobol indices ST_i (Jansen estimator), with the half-width of "
              "their 95 % intervals\n", f);
        mo_input_table(f, r, s->sobol_total, s->sobol_total_se);
        fputs("  An index is the share of an output's variance due to the input alone (S_i) or "
              "with its\n  interactions (ST_i). Estimates are not clamped to [0, 1]: a value "
              "outside it is sampling\n  error, as its interval shows.\n", f);
    }
    mo_tornado(f, r, CP_MC_DV1_PEAK);
    mo_tornado(f, r, CP_MC_PEAK_ACCEL1);
}

cp_status cp_mc_output_table(FILE *f, const cp_mc_result *const *r, size_t n, cp_error *err)
{
    for (size_t i = 0; i < n; i++) {
        if (!r[i]->summary)
            return cp_error_set(err, CP_ERR_INTERNAL, "scenario %s is not summarised",
                                r[i]->name);
        if (i)
            fputc('\n', f);
        mo_table_one(f, r[i]);
    }
    return mo_check(f, err);
}

/* ---- JSON ------------------------------------------------------------------------ */

typedef struct mo_json {
    int ok;
} mo_json;

static void mj_set(mo_json *j, json_t *o, const char *key, json_t *v)
{
    if (!o || !v || json_object_set_new(o, key, v) != 0)
        j->ok = 0;
}

static json_t *mj_num(double v)
{
    return isfinite(v) ? json_real(v) : json_null();
}

static json_t *mj_outputs(mo_json *j, const cp_mc_result *r, const double *v, int failed)
{
    json_t *o = json_object();
    for (int k = 0; k < CP_MC_NOUT; k++)
        if (cp_mc_out_shown(r, k))
            mj_set(j, o, cp_mc_out_name(k), failed ? json_null() : mj_num(v[k]));
    return o;
}

static json_t *mj_scenario(mo_json *j, const cp_mc_result *r)
{
    const cp_mc_summary *s = r->summary;
    json_t *o = json_object();
    mj_set(j, o, "name", json_string(r->name));
    mj_set(j, o, "title", json_string(r->title));
    mj_set(j, o, "samples", json_integer((json_int_t)r->spec.samples));
    mj_set(j, o, "seed", json_integer((json_int_t)r->spec.seed));
    mj_set(j, o, "mode", json_string(r->spec.target_mode ? "targets" : "parameters"));
    mj_set(j, o, "succeeded", json_integer((json_int_t)s->n_ok));
    json_t *fl = json_object();
    for (int k = 1; k < CP_MC_FAIL_COUNT; k++)
        mj_set(j, fl, cp_mc_fail_name(k), json_integer((json_int_t)s->failed[k]));
    mj_set(j, o, "failed", fl);

    /* how the collisions of the successful samples ended */
    json_t *ce = json_object();
    static const char *const end_names[4] = {NULL, "force", "crush", "rest"};
    for (int k = 1; k < 4; k++)
        mj_set(j, ce, end_names[k], json_integer((json_int_t)s->ended[k]));
    mj_set(j, o, "contact_end", ce);
    json_t *si = json_object();
    mj_set(j, si, "count", json_integer((json_int_t)s->n_second));
    mj_set(j, si, "share", mj_num(s->n_ok ? (double)s->n_second / (double)s->n_ok : (double)NAN));
    mj_set(j, si, "undetermined", json_integer((json_int_t)s->n_second_unknown));
    mj_set(j, si, "followed_to_s", mj_num(r->t_end));
    mj_set(j, o, "second_impact", si);
    json_t *ar = json_object();
    mj_set(j, ar, "struck", json_integer((json_int_t)s->at_rest[0]));
    mj_set(j, ar, "striking", json_integer((json_int_t)s->at_rest[1]));
    mj_set(j, ar, "either", json_integer((json_int_t)s->n_rest));
    mj_set(j, ar, "share", mj_num(s->n_ok ? (double)s->n_rest / (double)s->n_ok : (double)NAN));
    const double *rg[4] = {s->dt_rest, s->e_rest, s->dt_moving, s->e_moving};
    static const char *const rg_names[4] = {"dt_at_rest", "e_at_rest", "dt_moving", "e_moving"};
    for (int k = 0; k < 4; k++) {
        json_t *mm = json_object();
        mj_set(j, mm, "min", mj_num(rg[k][0]));
        mj_set(j, mm, "max", mj_num(rg[k][1]));
        mj_set(j, ar, rg_names[k], mm);
    }
    mj_set(j, o, "at_rest_at_end_of_contact", ar);

    json_t *ins = json_array();
    for (size_t i = 0; i < r->spec.n; i++) {
        json_t *in = json_object();
        mj_set(j, in, "key", json_string(cp_unc_key_name(r->spec.in[i].key)));
        mj_set(j, in, "distribution", json_string(r->spec.in[i].text));
        mj_set(j, in, "p5", mj_num(r->tornado.in_lo[i]));
        mj_set(j, in, "p50", mj_num(r->tornado.in_base[i]));
        mj_set(j, in, "p95", mj_num(r->tornado.in_hi[i]));
        if (!ins || json_array_append_new(ins, in) != 0)
            j->ok = 0;
    }
    mj_set(j, o, "inputs", ins);

    static const char *const pk[CP_MC_NPCT] = {"p1", "p5", "p25", "p50", "p75", "p95", "p99"};
    json_t *outs = json_object();
    for (int k = 0; k < CP_MC_NOUT; k++) {
        if (!cp_mc_out_shown(r, k))
            continue;
        const cp_mc_stat *st = &s->out[k];
        json_t *q = json_object();
        mj_set(j, q, "mean", mj_num(st->mean));
        mj_set(j, q, "sd", mj_num(st->sd));
        for (int p = 0; p < CP_MC_NPCT; p++)
            mj_set(j, q, pk[p], mj_num(st->p[p]));
        mj_set(j, outs, cp_mc_out_name(k), q);
    }
    mj_set(j, o, "outputs", outs);

    json_t *sp = json_object();
    for (size_t i = 0; i < r->spec.n; i++) {
        json_t *row = json_object();
        for (int k = 0; k < CP_MC_NOUT; k++)
            if (cp_mc_out_shown(r, k))
                mj_set(j, row, cp_mc_out_name(k), mj_num(s->spearman[i][k]));
        mj_set(j, sp, cp_unc_key_name(r->spec.in[i].key), row);
    }
    mj_set(j, o, "spearman", sp);

    const cp_mc_tornado *t = &r->tornado;
    json_t *tor = json_object();
    mj_set(j, tor, "base", mj_outputs(j, r, t->base, t->base_fail));
    mj_set(j, tor, "base_failed",
           t->base_fail ? json_string(cp_mc_fail_name(t->base_fail)) : json_null());
    json_t *tin = json_array();
    for (size_t i = 0; i < t->n_in; i++) {
        json_t *e = json_object();
        mj_set(j, e, "key", json_string(cp_unc_key_name(r->spec.in[i].key)));
        mj_set(j, e, "low", mj_num(t->in_lo[i]));
        mj_set(j, e, "high", mj_num(t->in_hi[i]));
        mj_set(j, e, "outputs_low", mj_outputs(j, r, t->lo[i], t->lo_fail[i]));
        mj_set(j, e, "outputs_high", mj_outputs(j, r, t->hi[i], t->hi_fail[i]));
        mj_set(j, e, "low_failed",
               t->lo_fail[i] ? json_string(cp_mc_fail_name(t->lo_fail[i])) : json_null());
        mj_set(j, e, "high_failed",
               t->hi_fail[i] ? json_string(cp_mc_fail_name(t->hi_fail[i])) : json_null());
        if (!tin || json_array_append_new(tin, e) != 0)
            j->ok = 0;
    }
    mj_set(j, tor, "inputs", tin);
    mj_set(j, o, "tornado", tor);

    if (s->have_sobol) {
        json_t *sb = json_object();
        mj_set(j, sb, "samples", json_integer((json_int_t)s->sobol_n));
        mj_set(j, sb, "method",
               json_string("first order: Saltelli et al. (2010) with outputs centred by their "
                           "mean; total order: Jansen (1999); standard errors by the delta "
                           "method; not clamped"));
        const double (*const tabs[4])[CP_MC_NOUT] = {s->sobol, s->sobol_se, s->sobol_total,
                                                    s->sobol_total_se};
        static const char *const names[4] = {"first_order", "first_order_se", "total_order",
                                             "total_order_se"};
        for (int q = 0; q < 4; q++) {
            json_t *fo = json_object();
            for (size_t i = 0; i < r->spec.n; i++) {
                json_t *row = json_object();
                for (int k = 0; k < CP_MC_NOUT; k++)
                    if (cp_mc_out_shown(r, k))
                        mj_set(j, row, cp_mc_out_name(k), mj_num(tabs[q][i][k]));
                mj_set(j, fo, cp_unc_key_name(r->spec.in[i].key), row);
            }
            mj_set(j, sb, names[q], fo);
        }
        mj_set(j, o, "sobol", sb);
    } else {
        mj_set(j, o, "sobol", json_null());
    }
    return o;
}

cp_status cp_mc_output_json(FILE *f, const cp_mc_result *const *r, size_t n, cp_error *err)
{
    mo_json j = {1};
    json_t *root = json_object();
    mj_set(&j, root, "crashpulse", json_string(CP_VERSION));
    json_t *arr = json_array();
    for (size_t i = 0; i < n; i++) {
        if (!r[i]->summary) {
            json_decref(root);
            json_decref(arr);
            return cp_error_set(err, CP_ERR_INTERNAL, "scenario %s is not summarised",
                                r[i]->name);
        }
        if (!arr || json_array_append_new(arr, mj_scenario(&j, r[i])) != 0)
            j.ok = 0;
    }
    mj_set(&j, root, "scenarios", arr);
    if (!j.ok) {
        json_decref(root);
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory building the JSON output");
    }
    int rc = json_dumpf(root, f, JSON_INDENT(2) | JSON_REAL_PRECISION(17));
    json_decref(root);
    fputc('\n', f);
    if (rc != 0)
        return cp_error_set(err, CP_ERR_IO, "cannot write the JSON output");
    return mo_check(f, err);
}

/* ---- CSV ------------------------------------------------------------------------- */

static void mo_csv_num(FILE *f, double v)
{
    if (isfinite(v))
        fprintf(f, "%.17g", v);
}

static void mo_csv_text(FILE *f, const char *s)
{
    if (!strpbrk(s, ",\"\n")) {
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

/* "striking.speed" -> "striking.speed_m_s": the SI unit in the column name. */
static void mo_csv_in_name(FILE *f, cp_unc_key k)
{
    static const char *const suffix[] = {
        [CP_DIM_NONE] = "",        [CP_DIM_MASS] = "_kg",      [CP_DIM_FORCE] = "_N",
        [CP_DIM_SPEED] = "_m_s",   [CP_DIM_LENGTH] = "_m",     [CP_DIM_TIME] = "_s",
        [CP_DIM_ACCEL] = "_m_s2",  [CP_DIM_STIFFNESS] = "_si", [CP_DIM_DAMPING] = "_si",
        [CP_DIM_IMPULSE] = "_N_s", [CP_DIM_ENERGY] = "_J",
    };
    cp_dim d = cp_unc_key_dim(k);
    fprintf(f, "%s%s", cp_unc_key_name(k),
            (size_t)d < sizeof suffix / sizeof suffix[0] && suffix[d] ? suffix[d] : "");
}

cp_status cp_mc_output_csv(FILE *f, const cp_mc_result *const *r, size_t n, cp_error *err)
{
    /* the columns: every input key of any scenario, in order of appearance */
    int cols[CP_UNC_KEY_COUNT];
    size_t nc = 0;
    for (size_t s = 0; s < n; s++)
        for (size_t i = 0; i < r[s]->spec.n; i++) {
            int k = (int)r[s]->spec.in[i].key, seen = 0;
            for (size_t c = 0; c < nc; c++)
                seen |= cols[c] == k;
            if (!seen && nc < CP_UNC_KEY_COUNT)
                cols[nc++] = k;
        }
    fputs("scenario,sample,status", f);
    for (size_t c = 0; c < nc; c++) {
        fputc(',', f);
        mo_csv_in_name(f, (cp_unc_key)cols[c]);
    }
    for (int o = 0; o < CP_MC_NOUT; o++)
        fprintf(f, ",%s", mo_outs[o].csv);
    fputs(",contact_end,struck_at_rest,striking_at_rest,second_impact\n", f);
    for (size_t s = 0; s < n; s++) {
        const cp_mc_samples *sm = &r[s]->samples;
        int where[CP_UNC_KEY_COUNT];
        for (size_t c = 0; c < nc; c++) {
            where[c] = -1;
            for (size_t i = 0; i < r[s]->spec.n; i++)
                if ((int)r[s]->spec.in[i].key == cols[c])
                    where[c] = (int)i;
        }
        for (size_t i = 0; i < sm->count; i++) {
            mo_csv_text(f, r[s]->name);
            fprintf(f, ",%llu,%s", (unsigned long long)(sm->first + i),
                    cp_mc_fail_name(sm->fail[i]));
            for (size_t c = 0; c < nc; c++) {
                fputc(',', f);
                if (where[c] >= 0)
                    mo_csv_num(f, sm->in[i * sm->n_in + (size_t)where[c]]);
            }
            for (int o = 0; o < CP_MC_NOUT; o++) {
                fputc(',', f);
                if (sm->fail[i] == CP_MC_OK)
                    mo_csv_num(f, sm->out[i * CP_MC_NOUT + (size_t)o]);
            }
            /* how it ended: empty for a failed sample, and second_impact
             * empty where it could not be told */
            if (sm->fail[i] == CP_MC_OK) {
                static const char *const ends[4] = {"", "force", "crush", "rest"};
                unsigned inf = sm->info[i];
                fprintf(f, ",%s,%d,%d,", ends[inf & CP_MC_INFO_END_MASK],
                        (inf & CP_MC_INFO_REST1) != 0, (inf & CP_MC_INFO_REST2) != 0);
                if (!(inf & CP_MC_INFO_SECOND_UNKNOWN))
                    fputc(inf & CP_MC_INFO_SECOND ? '1' : '0', f);
                fputc('\n', f);
            } else {
                fputs(",,,,\n", f);
            }
        }
        if (ferror(f))
            break;
    }
    return mo_check(f, err);
}
