/* mcfigures.c — histogram, CDF and tornado chart of a Monte Carlo run
 * (mcfigures.h), in the units of the tables: speeds in m/s, accelerations
 * in g, force in kN, crush in mm.
 *
 * The plot layer draws lines, so the histogram is its outline (a step
 * line) and a tornado bar is a thick horizontal segment (butt caps end it
 * exactly at its value). The tornado's inputs are named above their bars;
 * its y axis carries no ticks, since position there is only order. The
 * run with every input at its median is marked by short dashed lines
 * across the bars only, so that it never runs through a name, and the
 * legend lies below the axes, where it covers no bar.
 */
#include "crashpulse/mcfigures.h"

#include "crashpulse/mcoutput.h"
#include "crashpulse/uncparse.h"
#include "crashpulse/units.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const struct {
    const char *label;  /* axis label */
    const char *name;   /* in captions */
    const char *unit;
    double scale;       /* 0: divide by g */
} mf_outs[CP_MC_NOUT] = {
    {"Δv₁ of the struck car (m/s)", "Δv₁ of the struck car", "m/s", 1.0},
    {"Δv₁ peak of the struck car (m/s)", "Δv₁ peak of the struck car", "m/s", 1.0},
    {"Δv₂ of the striking car (m/s)", "Δv₂ of the striking car", "m/s", 1.0},
    {"Peak acceleration of the struck car (g)", "the struck car's peak acceleration", "g", 0.0},
    {"Peak acceleration of the striking car (g)", "the striking car's peak acceleration", "g", 0.0},
    {"Average acceleration of the struck car (g)", "the struck car's average acceleration", "g", 0.0},
    {"Average acceleration of the striking car (g)", "the striking car's average acceleration", "g", 0.0},
    {"Contact duration Δt (s)", "the contact duration Δt", "s", 1.0},
    {"Restitution e", "the restitution e", "", 1.0},
    {"Peak contact force (kN)", "the peak contact force", "kN", 1e-3},
    {"Maximum crush (mm)", "the maximum crush", "mm", 1e3},
    {"Stiffness k (kN/m)", "the stiffness k", "kN/m", 1e-3},
    {"Damping c'd (kN·s/m²)", "the damping c'd", "kN·s/m²", 1e-3},
};

static const char *const mf_kind_names[CP_MC_FIG_COUNT] = {"histogram", "cdf", "tornado"};

int cp_mc_figure_kind_find(const char *name)
{
    for (int k = 0; k < CP_MC_FIG_COUNT; k++)
        if (name && strcmp(name, mf_kind_names[k]) == 0)
            return k;
    return -1;
}

const char *cp_mc_figure_kind_name(cp_mc_figure_kind k)
{
    return (unsigned)k < CP_MC_FIG_COUNT ? mf_kind_names[k] : "?";
}

const char *cp_mc_figure_label(int o)
{
    return o >= 0 && o < CP_MC_NOUT ? mf_outs[o].label : "?";
}

static double mf_shown(const cp_mc_result *r, int o, double si)
{
    return mf_outs[o].scale == 0.0 ? si / r->g : si * mf_outs[o].scale;
}

/* Three significant digits, locale-free, U+2212 minus. */
static char *mf_num(double v, char *buf, size_t n)
{
    double a = fabs(v);
    int dec = a == 0.0 ? 2 : 2 - (int)floor(log10(a));
    if (dec < 0)
        dec = 0;
    if (dec > 8)
        dec = 8;
    return cp_plot_format_number(v, dec, buf, n);
}

/* "12 345" with thin groups, for sample counts. */
static void mf_count(size_t v, char *buf, size_t n)
{
    char d[32];
    snprintf(d, sizeof d, "%zu", v);
    size_t len = strlen(d), o = 0;
    for (size_t i = 0; i < len && o + 4 < n; i++) {
        if (i && (len - i) % 3 == 0)
            buf[o++] = ' ';
        buf[o++] = d[i];
    }
    buf[o] = '\0';
}

static void mf_unit(char *buf, size_t n, const char *num, int o)
{
    snprintf(buf, n, "%s%s%s", num, mf_outs[o].unit[0] ? " " : "", mf_outs[o].unit);
}

/* The caption's common part: what, how many, the percentiles, failures. */
static void mf_caption(const cp_mc_result *r, int o, const char *prefix, const char *what,
                       char *cap, size_t n)
{
    const cp_mc_summary *s = r->summary;
    const cp_mc_stat *st = &s->out[o];
    char a[64], b[64], m[64], na[64], nb[64], nm[64], cnt[32], fl[32];
    mf_num(mf_shown(r, o, st->p[1]), na, sizeof na);
    mf_num(mf_shown(r, o, st->p[3]), nm, sizeof nm);
    mf_num(mf_shown(r, o, st->p[5]), nb, sizeof nb);
    mf_unit(a, sizeof a, na, o);
    mf_unit(m, sizeof m, nm, o);
    mf_unit(b, sizeof b, nb, o);
    mf_count(s->total, cnt, sizeof cnt);
    size_t failed = s->total - s->n_ok;
    char fails[160] = "";
    if (failed) {
        mf_count(failed, fl, sizeof fl);
        snprintf(fails, sizeof fails, " %s sample%s failed and %s left out (see the table).",
                 fl, failed == 1 ? "" : "s", failed == 1 ? "is" : "are");
    }
    snprintf(cap, n,
             "%s%s of %s in %s Monte Carlo samples (seed %llu): median %s; 90 %% of the "
             "samples lie between %s and %s (5th and 95th percentiles, dashed).%s",
             prefix ? prefix : "", what, mf_outs[o].name, cnt,
             (unsigned long long)r->spec.seed, m, a, b, fails);
}

static cp_status mf_marks(cp_panel *p, const cp_mc_result *r, int o, cp_error *err)
{
    const cp_mc_stat *st = &r->summary->out[o];
    static const char *const lab[3] = {"p5", "median", "p95"};
    const int k[3] = {1, 3, 5};
    for (int i = 0; i < 3; i++) {
        cp_status s = cp_panel_add_vline(p, mf_shown(r, o, st->p[k[i]]), lab[i], err);
        if (s != CP_OK)
            return s;
    }
    return CP_OK;
}

static cp_status mf_histogram(const cp_mc_result *r, int o, cp_panel *p, cp_error *err)
{
    double *v = NULL;
    size_t n = 0;
    cp_status st = cp_mc_sorted_output(&r->samples, o, &v, &n, err);
    if (st != CP_OK)
        return st;
    double lo = mf_shown(r, o, v[0]), hi = mf_shown(r, o, v[n - 1]);
    /* Rice's rule, 2 n^(1/3) bins, between 10 and 60 */
    size_t bins = (size_t)ceil(2.0 * cbrt((double)n));
    bins = bins < 10 ? 10 : bins > 60 ? 60 : bins;
    if (!(hi > lo)) { /* one value: a single bar around it */
        double w = fabs(lo) > 0 ? 0.01 * fabs(lo) : 0.01;
        lo -= w;
        hi += w;
        bins = 1;
    }
    size_t *cnt = calloc(bins, sizeof *cnt);
    double *x = malloc((2 * bins + 2) * sizeof *x), *y = malloc((2 * bins + 2) * sizeof *y);
    if (!cnt || !x || !y) {
        free(cnt);
        free(x);
        free(y);
        free(v);
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory drawing a histogram");
    }
    double w = (hi - lo) / (double)bins;
    for (size_t i = 0; i < n; i++) {
        double s = mf_shown(r, o, v[i]);
        size_t b = (size_t)((s - lo) / w);
        cnt[b < bins ? b : bins - 1]++;
    }
    size_t m = 0;
    x[m] = lo;
    y[m++] = 0.0;
    double ymax = 0.0;
    for (size_t b = 0; b < bins; b++) {
        double share = 100.0 * (double)cnt[b] / (double)n;
        ymax = fmax(ymax, share);
        x[m] = lo + (double)b * w;
        y[m++] = share;
        x[m] = lo + (double)(b + 1) * w;
        y[m++] = share;
    }
    x[m] = hi;
    y[m++] = 0.0;
    cp_series_style sty = cp_series_style_default(0);
    sty.width = 1.2;
    st = cp_panel_add_series(p, x, y, m, NULL, &sty, err);
    if (st == CP_OK)
        st = cp_panel_set_ylim(p, 0.0, ymax * 1.15, err);
    if (st == CP_OK)
        st = cp_panel_set_xlim(p, lo - 0.02 * (hi - lo), hi + 0.02 * (hi - lo), err);
    if (st == CP_OK)
        st = mf_marks(p, r, o, err);
    if (st == CP_OK) {
        char yl[80];
        snprintf(yl, sizeof yl, "Share of samples per bin (%%)");
        st = cp_panel_set_labels(p, mf_outs[o].label, yl);
    }
    cp_panel_set_legend(p, CP_LEGEND_NONE);
    free(cnt);
    free(x);
    free(y);
    free(v);
    return st;
}

static cp_status mf_cdf(const cp_mc_result *r, int o, cp_panel *p, cp_error *err)
{
    double *v = NULL;
    size_t n = 0;
    cp_status st = cp_mc_sorted_output(&r->samples, o, &v, &n, err);
    if (st != CP_OK)
        return st;
    /* at most 2000 points: every stride-th order statistic and the last */
    size_t stride = n > 2000 ? (n + 1999) / 2000 : 1, m = 0;
    double *x = malloc((n / stride + 2) * sizeof *x), *y = malloc((n / stride + 2) * sizeof *y);
    if (!x || !y) {
        free(x);
        free(y);
        free(v);
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory drawing a CDF");
    }
    for (size_t i = 0; i < n; i += stride) {
        x[m] = mf_shown(r, o, v[i]);
        y[m++] = 100.0 * (double)(i + 1) / (double)n;
    }
    if ((n - 1) % stride != 0) {
        x[m] = mf_shown(r, o, v[n - 1]);
        y[m++] = 100.0;
    }
    cp_series_style sty = cp_series_style_default(0);
    st = cp_panel_add_series(p, x, y, m, NULL, &sty, err);
    if (st == CP_OK)
        st = cp_panel_set_ylim(p, 0.0, 110.0, err); /* room above 100 % for the marks' labels */
    if (st == CP_OK && x[m - 1] > x[0])
        st = cp_panel_set_xlim(p, x[0] - 0.02 * (x[m - 1] - x[0]),
                               x[m - 1] + 0.02 * (x[m - 1] - x[0]), err);
    if (st == CP_OK)
        st = cp_panel_set_ystep(p, 25.0, err);
    if (st == CP_OK)
        st = mf_marks(p, r, o, err);
    if (st == CP_OK)
        st = cp_panel_set_labels(p, mf_outs[o].label, "Samples at or below (%)");
    cp_panel_set_legend(p, CP_LEGEND_NONE);
    free(x);
    free(y);
    free(v);
    return st;
}

/* Why a tornado run has no result, in a few words. */
static const char *mf_fail_short(int f)
{
    switch (f) {
    case CP_MC_FAIL_INPUT: return "outside the model's range";
    case CP_MC_FAIL_UNREACHABLE: return "the fit targets cannot be reached";
    case CP_MC_FAIL_SOLVER: return "the integrator failed";
    default: return "the run failed";
    }
}

static cp_status mf_tornado(const cp_mc_result *r, int o, cp_panel *p, char *cap, size_t ncap,
                            const char *prefix, cp_error *err)
{
    const cp_mc_tornado *t = &r->tornado;
    if (t->base_fail)
        return cp_error_set(err, CP_ERR_INPUT,
                            "the tornado chart needs the run with every input at its median, "
                            "which failed (%s)", cp_mc_fail_text(t->base_fail));
    size_t order[CP_UNC_MAX_INPUTS], ni = t->n_in;
    cp_mc_tornado_order(t, o, order);
    int any_failed = 0;
    for (size_t i = 0; i < ni; i++)
        any_failed |= t->lo_fail[i] || t->hi_fail[i];
    double base = mf_shown(r, o, t->base[o]);
    double lo = base, hi = base;
    for (size_t i = 0; i < ni; i++) {
        if (!t->lo_fail[i]) {
            lo = fmin(lo, mf_shown(r, o, t->lo[i][o]));
            hi = fmax(hi, mf_shown(r, o, t->lo[i][o]));
        }
        if (!t->hi_fail[i]) {
            lo = fmin(lo, mf_shown(r, o, t->hi[i][o]));
            hi = fmax(hi, mf_shown(r, o, t->hi[i][o]));
        }
    }
    if (!(hi > lo)) {
        double w = fabs(base) > 0 ? 0.05 * fabs(base) : 0.05;
        lo -= w;
        hi += w;
    }
    double span = hi - lo;
    cp_status st = cp_panel_set_xlim(p, lo - 0.08 * span, hi + 0.08 * span, err);
    double bar = ni <= 4 ? 16.0 : ni <= 8 ? 11.0 : 7.0;
    /* Half the length of the median marks across the bars, in y units: a
     * little more than half a bar. The axes are some 180 pt high at the
     * default size and span ni + 0.3 units, so a bar of `bar` points is
     * about bar / 180 (ni + 0.3) units high. Kept below the names, which
     * stand 0.3 above their bar's middle. */
    double half = 0.7 * bar / 180.0 * ((double)ni + 0.3);
    if (half > 0.25)
        half = 0.25;
    /* the legend names the bars of the first input that has both (its
     * entries in the order 5th, 95th, median), else of the first with any */
    size_t lk = 0;
    while (lk < ni && (t->lo_fail[order[lk]] || t->hi_fail[order[lk]]))
        lk++;
    if (lk == ni)
        lk = 0;
    int want[2] = {1, 1}; /* the 5th and 95th percentile entries still to place */
    char bn[48], bu[64], medlab[128];
    mf_num(base, bn, sizeof bn);
    mf_unit(bu, sizeof bu, bn, o);
    snprintf(medlab, sizeof medlab, "all inputs at their medians (%s)", bu);
    for (size_t k = 0; st == CP_OK && k < ni; k++) {
        size_t i = order[k];
        double yv = (double)(ni - k);
        double xs[2], ys[2] = {yv, yv};
        for (int side = 0; side < 2 && st == CP_OK; side++) {
            int failed = side ? t->hi_fail[i] : t->lo_fail[i];
            if (failed)
                continue;
            int label = k >= lk && want[side];
            want[side] &= !label;
            xs[0] = base;
            xs[1] = mf_shown(r, o, side ? t->hi[i][o] : t->lo[i][o]);
            cp_series_style sty = cp_series_style_default((size_t)side);
            sty.width = bar;
            st = cp_panel_add_series(p, xs, ys, 2,
                                     label ? (side ? "input at its 95th percentile"
                                                   : "input at its 5th percentile")
                                           : NULL,
                                     &sty, err);
        }
        char txt[320], a[48], b[48], unit[48], why[160] = "";
        double vlo = cp_mc_input_shown(r, i, t->in_lo[i], unit, sizeof unit);
        double vhi = cp_mc_input_shown(r, i, t->in_hi[i], unit, sizeof unit);
        mf_num(vlo, a, sizeof a);
        mf_num(vhi, b, sizeof b);
        if (t->lo_fail[i] && t->hi_fail[i])
            snprintf(why, sizeof why, " (no result at either end: %s)",
                     mf_fail_short(t->lo_fail[i]));
        else if (t->lo_fail[i] || t->hi_fail[i])
            snprintf(why, sizeof why, " (no result at %s%s%s: %s)", t->lo_fail[i] ? a : b,
                     unit[0] ? " " : "", unit,
                     mf_fail_short(t->lo_fail[i] ? t->lo_fail[i] : t->hi_fail[i]));
        snprintf(txt, sizeof txt, "%s, %s to %s%s%s%s", cp_unc_key_name(r->spec.in[i].key), a, b,
                 unit[0] ? " " : "", unit, why);
        if (st == CP_OK)
            st = cp_panel_add_text(p, lo - 0.06 * span, yv + 0.3, txt, err);
        /* the median run, across this bar only */
        double mx[2] = {base, base}, my[2] = {yv - half, yv + half};
        cp_series_style ms = cp_series_style_default(0);
        ms.color = (cp_color){0.25, 0.25, 0.25, 1.0};
        ms.width = 1.0;
        ms.line = CP_LINE_DASHED;
        if (st == CP_OK)
            st = cp_panel_add_series(p, mx, my, 2, k == lk ? medlab : NULL, &ms, err);
    }
    if (st == CP_OK)
        st = cp_panel_set_ylim(p, 0.45, (double)ni + 0.75, err);
    if (st == CP_OK) /* a step past the range: no y ticks, the bars are named instead */
        st = cp_panel_set_ystep(p, 1000.0, err);
    if (st == CP_OK)
        st = cp_panel_set_labels(p, mf_outs[o].label, "");
    cp_panel_set_grid(p, 0);
    cp_panel_set_legend(p, CP_LEGEND_OUTSIDE);
    snprintf(cap, ncap,
             "%sSensitivity of %s: each uncertain input moved alone to its 5th and 95th "
             "percentile (the values beside its name), the others at their medians, where "
             "it is %s (dashed). Inputs ordered by the width of their swing, widest at the "
             "top%s.",
             prefix ? prefix : "", mf_outs[o].name, bu,
             any_failed ? "; where the run at one end gave no result (named beside the input), "
                          "the swing is the one side that ran, from the median to the other "
                          "end, and an input with no result at either end comes last"
                        : "");
    return st;
}

cp_status cp_mc_figure_build(cp_mc_figure_kind kind, const cp_mc_result *r, int o,
                             const char *caption_prefix, cp_figure **out, cp_error *err)
{
    *out = NULL;
    if (o < 0 || o >= CP_MC_NOUT || (unsigned)kind >= CP_MC_FIG_COUNT)
        return cp_error_set(err, CP_ERR_INPUT, "no such Monte Carlo figure");
    if (!r->summary)
        return cp_error_set(err, CP_ERR_INTERNAL, "the Monte Carlo result is not summarised");
    if (kind != CP_MC_FIG_TORNADO && r->summary->n_ok == 0)
        return cp_error_set(err, CP_ERR_INPUT,
                            "scenario %s: no sample succeeded, so there is nothing to plot",
                            r->name);
    if (kind == CP_MC_FIG_TORNADO && r->spec.n == 0)
        return cp_error_set(err, CP_ERR_INPUT, "scenario %s has no uncertain inputs", r->name);
    cp_figure *fig = NULL;
    cp_panel *p = NULL;
    cp_status st = cp_figure_new(&fig, err);
    if (st == CP_OK)
        st = cp_figure_add_panel(fig, &p, err);
    char cap[1024] = "";
    if (st == CP_OK) {
        if (kind == CP_MC_FIG_HISTOGRAM) {
            st = mf_histogram(r, o, p, err);
            mf_caption(r, o, caption_prefix, "Histogram", cap, sizeof cap);
        } else if (kind == CP_MC_FIG_CDF) {
            st = mf_cdf(r, o, p, err);
            mf_caption(r, o, caption_prefix, "Cumulative distribution", cap, sizeof cap);
        } else {
            st = mf_tornado(r, o, p, cap, sizeof cap, caption_prefix, err);
        }
    }
    if (st == CP_OK) {
        char title[CP_NAME_MAX + CP_TITLE_MAX + 32];
        snprintf(title, sizeof title, "%s: %s", r->title[0] ? r->title : r->name,
                 kind == CP_MC_FIG_TORNADO ? "one input at a time" : "Monte Carlo samples");
        st = cp_figure_set_title(fig, title, err);
    }
    if (st == CP_OK)
        st = cp_figure_set_caption(fig, cap, err);
    if (st != CP_OK) {
        cp_figure_free(fig);
        return st;
    }
    *out = fig;
    return CP_OK;
}
