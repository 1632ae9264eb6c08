/*
 * figures.c — the standard figures (figures.h): engine results turned into
 * plot descriptions, and the simulation side of the paper's figures.
 *
 * Units are converted here, at the edge: forces in kN, accelerations in g
 * (the case's own g), crush in mm, times in s; the second scales are linear
 * factors (1 lbf = 4.4482216152605 N, 1 ft = 0.3048 m, 1 mph = 0.44704 m/s,
 * 1 in = 25.4 mm: exact by definition, NIST SP 811 appendix B).
 */
#include "crashpulse/figures.h"
#include "figures/figures_impl.h"

#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "crashpulse/cairo_out.h"
#include "crashpulse/fileio.h"
#include "crashpulse/model.h"
#include "crashpulse/numfmt.h"
#include "crashpulse/spectrum.h"
#include "crashpulse/textlist.h"

#define LBF_N 4.4482216152605
#define FT_M 0.3048
#define MPH_MS 0.44704
#define MM_PER_IN 25.4

static const char *const kind_names[CP_FIGURE_KIND_COUNT] = {
    "force", "accel", "velocity", "crush", "hysteresis", "summary", "overlay", "spectrum"};

void cp_figure_opts_default(cp_figure_opts *o)
{
    memset(o, 0, sizeof *o);
    o->us_units = 0;
    o->overlay_linear = 0;
    o->caption = NULL;
    o->caption_prefix = NULL;
    o->style = NULL;
}

const char *cp_figure_kind_name(cp_figure_kind kind)
{
    return (unsigned)kind < CP_FIGURE_KIND_COUNT ? kind_names[kind] : "unknown";
}

cp_status cp_figure_kind_parse(const char *name, cp_figure_kind *kind, cp_error *err)
{
    for (int i = 0; name && i < CP_FIGURE_KIND_COUNT; i++)
        if (strcmp(name, kind_names[i]) == 0) {
            *kind = (cp_figure_kind)i;
            return CP_OK;
        }
    return cp_error_set(err, CP_ERR_INPUT,
                        "figure '%s': expected force, accel, velocity, crush, hysteresis, "
                        "summary, overlay or spectrum",
                        name ? name : "(none)");
}

void cp_figure_default_size(cp_figure_kind kind, double *w_pt, double *h_pt)
{
    *w_pt = 6.4 * 72.0;
    *h_pt = (kind == CP_FIGURE_SUMMARY ? 7.2 : 4.8) * 72.0;
}

/* --- helpers ------------------------------------------------------------------- */

/* The style of the figure: the caller's, or the built-in default. */
static const cp_style *style_of(const cp_figure_opts *o, cp_style *def)
{
    if (o->style)
        return o->style;
    cp_style_builtin("default", def, NULL);
    return def;
}

/* The look of cycle entry i for a series of npts points, its markers
 * (if any) spread along it, staggered from one series to the next. */
static cp_series_style look(const cp_figure_opts *o, size_t i, size_t npts)
{
    cp_style def;
    const cp_style *st = style_of(o, &def);
    cp_series_style s = cp_style_series(st, i);
    size_t per = st->markers_per_line > 0 ? (size_t)st->markers_per_line : 10;
    s.marker_every = npts > per ? npts / per : 1;
    s.marker_start = s.marker_every * (i % 4) / 4;
    return s;
}

/* A long history is thinned before it is drawn: a figure never needs more
 * points than its pixels, and a 100 s run sampled at 50 us would otherwise
 * cost seconds to stroke. The series is cut into FIG_BUCKETS runs of equal
 * index length and each keeps, in order, its first and last point and the
 * points where x and where y are smallest and largest: every peak and the
 * envelope stay exactly where they were (a min/max decimation in both
 * coordinates, so a hysteresis loop keeps its corners too). */
#define FIG_BUCKETS 2048
#define FIG_KEEP_ALL (6 * FIG_BUCKETS) /* no thinning up to this many points */

size_t cp_figure_thin(const double *x, const double *y, size_t n, size_t *keep)
{
    if (n <= FIG_KEEP_ALL) {
        for (size_t i = 0; i < n; i++)
            keep[i] = i;
        return n;
    }
    size_t m = 0;
    for (size_t b = 0; b < FIG_BUCKETS; b++) {
        size_t lo = n * b / FIG_BUCKETS, hi = n * (b + 1) / FIG_BUCKETS;
        if (lo >= hi)
            continue;
        size_t pick[6] = {lo, hi - 1, lo, lo, lo, lo}; /* first, last, xmin, xmax, ymin, ymax */
        for (size_t i = lo; i < hi; i++) {
            if (x[i] < x[pick[2]])
                pick[2] = i;
            if (x[i] > x[pick[3]])
                pick[3] = i;
            if (y[i] < y[pick[4]])
                pick[4] = i;
            if (y[i] > y[pick[5]])
                pick[5] = i;
        }
        /* in index order, each once (insertion sort of six) */
        for (int i = 1; i < 6; i++)
            for (int j = i; j > 0 && pick[j - 1] > pick[j]; j--) {
                size_t t = pick[j];
                pick[j] = pick[j - 1];
                pick[j - 1] = t;
            }
        for (int i = 0; i < 6; i++)
            if (i == 0 || pick[i] != pick[i - 1])
                keep[m++] = pick[i];
    }
    return m;
}

/* Looks of the two vehicles' curves of run i of n (npts points). Up to two
 * runs: colour and marker by vehicle, dash by run, as the paper's Fig 14.
 * More runs: colour, dash and marker by run, the striking car's curve
 * thinner (legend: one entry per run and one per vehicle). */
static void vehicle_looks(const cp_figure_opts *o, size_t i, size_t n, size_t npts,
                          cp_series_style *s1, cp_series_style *s2)
{
    if (n <= 2) {
        cp_series_style r = look(o, i, npts);
        *s1 = look(o, 0, npts);
        *s2 = look(o, 1, npts);
        s1->line = s2->line = r.line;
        return;
    }
    *s1 = look(o, i, npts);
    *s2 = *s1;
    s2->width *= 0.55;
}

/* Legend entries without data that say which line is which car: with
 * more than two runs (each run its own look) the struck car's line thick
 * and the striking car's thin; with up to two (colour by car) each car's
 * colour and marker. */
static cp_status vehicle_key(cp_panel *p, const cp_figure_opts *o, size_t n, cp_error *err)
{
    if (n <= 2) {
        cp_series_style k1 = look(o, 0, 0), k2 = look(o, 1, 0);
        k1.line = k2.line = CP_LINE_SOLID;
        TRY(cp_panel_add_series(p, NULL, NULL, 0, "struck car (1)", &k1, err));
        return cp_panel_add_series(p, NULL, NULL, 0, "striking car (2)", &k2, err);
    }
    cp_series_style k = look(o, 0, 0);
    k.color = (cp_color){0, 0, 0, 1};
    k.line = CP_LINE_SOLID;
    k.marker = CP_MARKER_NONE;
    cp_status st = cp_panel_add_series(p, NULL, NULL, 0, "struck car (1)", &k, err);
    k.width *= 0.55;
    if (st == CP_OK)
        st = cp_panel_add_series(p, NULL, NULL, 0, "striking car (2), thin", &k, err);
    return st;
}

/* The look that stands for run i of two where the colours tell the cars
 * apart: black in the run's dash, no marker. */
static cp_series_style run_key_look(const cp_figure_opts *o, size_t i)
{
    cp_series_style k = look(o, i, 0);
    k.color = (cp_color){0, 0, 0, 1};
    k.marker = CP_MARKER_NONE;
    return k;
}

/* Add points (x[i] * xs, y[i] * ys) for i < n, thinned (cp_figure_thin). */
static cp_status add_scaled(cp_panel *p, const double *x, double xs, const double *y,
                            double ys, size_t n, const char *label, const cp_series_style *st,
                            cp_error *err)
{
    size_t *keep = malloc((n ? n : 1) * sizeof *keep);
    if (!keep)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory for a figure series");
    size_t m = cp_figure_thin(x, y, n, keep);
    double *buf = malloc(2 * (m ? m : 1) * sizeof *buf);
    if (!buf) {
        free(keep);
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory for a figure series");
    }
    for (size_t i = 0; i < m; i++) {
        buf[i] = x[keep[i]] * xs;
        buf[m + i] = y[keep[i]] * ys;
    }
    free(keep);
    cp_status s = cp_panel_add_series(p, buf, buf + m, m, label, st, err);
    free(buf);
    return s;
}

/* Trimmed number: at most `dec` decimals, trailing zeros dropped. */
char *cp_fig_num(double v, int dec, char *buf, size_t n)
{
    return cp_format_fixed(v, dec, CP_NUM_TYPOGRAPHIC_MINUS | CP_NUM_TRIM_ZEROS, NULL, buf, n);
}

static const char *name_of(const cp_analysis *a)
{
    return a->input.name[0] ? a->input.name : "case";
}

static const char *title_of(const cp_analysis *a)
{
    return a->input.title[0] ? a->input.title : name_of(a);
}

/* A run's legend entry: its name, and with dt its contact duration (with
 * several runs on one figure each run's Δt is said here, where a reader
 * finds it beside the run's line, not by an event line that could be any
 * run's). */
static void run_label(char *buf, size_t n, const cp_analysis *a, int dt)
{
    char b[32];
    if (dt && a->nonlinear.dt > 0.0)
        snprintf(buf, n, "%s, Δt = %s s", name_of(a), cp_fig_num(a->nonlinear.dt, 3, b, sizeof b));
    else
        snprintf(buf, n, "%s", name_of(a));
}

static void caption_run(char *cap, size_t n, const cp_analysis *a, int with_name)
{
    char b1[32], b2[32], b3[32], b4[32];
    const cp_run *r = &a->nonlinear;
    if (with_name)
        cp_text_append(cap, n, "%s: ", name_of(a));
    cp_text_append(cap, n, "Δt = %s s, e = %s, f₁ = %s, f₂ = %s", cp_fig_num(r->dt, 3, b1, sizeof b1),
        cp_fig_num(r->e, 3, b2, sizeof b2), cp_fig_num(a->input.struck.brake, 3, b3, sizeof b3),
        cp_fig_num(a->input.striking.brake, 3, b4, sizeof b4));
}

static void caption_contact(char *cap, size_t n, const cp_analysis *a)
{
    char b1[32], b2[32], b3[32], b4[32], b5[32], b6[32];
    const cp_contact *k = &a->input.contact;
    if (k->a == 1.0 && k->b == 1.0 && k->c == 1.0)
        cp_text_append(cap, n, "; k = %s kN/m, c′d = %s kN·s/m², a = b = c = 1, d = %s",
            cp_fig_num(k->k / 1e3, 1, b1, sizeof b1), cp_fig_num(k->cd / 1e3, 1, b2, sizeof b2),
            cp_fig_num(k->d, 2, b3, sizeof b3));
    else
        cp_text_append(cap, n, "; k = %s, c′d = %s (SI), a = %s, b = %s, c = %s, d = %s",
            cp_fig_num(k->k, 0, b1, sizeof b1), cp_fig_num(k->cd, 0, b2, sizeof b2),
            cp_fig_num(k->a, 2, b3, sizeof b3), cp_fig_num(k->b, 2, b4, sizeof b4),
            cp_fig_num(k->c, 2, b5, sizeof b5), cp_fig_num(k->d, 2, b6, sizeof b6));
}

/* End of the time axis: 1.5 x the longest contact, or a little after the
 * last instant any vehicle still accelerates (sliding to rest under
 * braking), within the histories. */
static double pulse_xmax(const cp_analysis *const *a, size_t n)
{
    double dt = 0.0, tend = 0.0, active = 0.0;
    for (size_t i = 0; i < n; i++) {
        const cp_history *h = &a[i]->nonlinear.hist;
        double tiny = 1e-6 * a[i]->input.g;
        dt = fmax(dt, a[i]->nonlinear.dt);
        if (a[i]->nonlinear.second_impact)
            dt = fmax(dt, a[i]->nonlinear.t_second_impact);
        tend = fmax(tend, h->t[h->n - 1]);
        for (size_t k = 0; k < h->n; k++)
            if (fabs(h->a1[k]) > tiny || fabs(h->a2[k]) > tiny)
                active = fmax(active, h->t[k]);
    }
    double x = fmax(1.5 * dt, 1.15 * active);
    for (size_t i = 0; i < n; i++) {
        const cp_measured *m = a[i]->measured;
        if (!m)
            continue;
        double te = fmax(m->have1 ? m->p1.t_end : 0.0, m->have2 ? m->p2.t_end : 0.0);
        if (m->have_pair)
            te = fmax(te, m->pair.dt);
        x = fmax(x, 1.25 * te);
    }
    return x > 0.0 && x < tend ? x : tend;
}

/* pulse_xmax, reaching also past the contact of each linear curve a force
 * panel draws (o->overlay_linear: those of a[0] that are drawn), so that
 * the axis covers every plotted model's contact whatever sim.end is. */
static double plotted_xmax(const cp_analysis *const *a, size_t n, const cp_figure_opts *o)
{
    double x = pulse_xmax(a, n);
    if (!o->overlay_linear || n == 0)
        return x;
    const cp_linear *l[2] = {a[0]->have_lin_a && !a[0]->lin_a_implausible ? &a[0]->lin_a : NULL,
                             a[0]->have_lin_b && !a[0]->lin_b_implausible ? &a[0]->lin_b : NULL};
    for (int i = 0; i < 2; i++) {
        const cp_history *h = l[i] ? &l[i]->run.hist : NULL;
        if (!h || h->n < 2 || !(l[i]->run.dt > 0.0))
            continue;
        double want = 1.5 * l[i]->run.dt, tend = h->t[h->n - 1];
        x = fmax(x, want < tend ? want : tend);
    }
    return x;
}

/* The events of a single run as labelled lines: tₚ (with with_tp) and Δt.
 * With several runs there are none: each run's Δt is in its legend entry
 * (run_label). */
static cp_status event_lines(cp_panel *p, const cp_analysis *const *a, size_t n, int with_tp,
                             cp_error *err)
{
    char b[32], lab[64];
    if (n != 1)
        return CP_OK;
    const cp_run *r = &a[0]->nonlinear;
    if (with_tp && r->t_p > 0.0) {
        snprintf(lab, sizeof lab, "tₚ = %s s", cp_fig_num(r->t_p, 3, b, sizeof b));
        if (cp_panel_add_vline(p, r->t_p, lab, err) != CP_OK)
            return err ? err->status : CP_ERR_NOMEM;
    }
    if (r->dt > 0.0) {
        snprintf(lab, sizeof lab, "Δt = %s s", cp_fig_num(r->dt, 3, b, sizeof b));
        if (cp_panel_add_vline(p, r->dt, lab, err) != CP_OK)
            return err ? err->status : CP_ERR_NOMEM;
    }
    return CP_OK;
}

/* --- measured pulses ----------------------------------------------------------- */

/* A light line in the colour of series `color`: the model draws over it. */
static cp_series_style test_style(size_t color)
{
    cp_series_style s = cp_series_style_default(color);
    const double w = 0.55; /* share of white */
    s.color.r += w * (1.0 - s.color.r);
    s.color.g += w * (1.0 - s.color.g);
    s.color.b += w * (1.0 - s.color.b);
    s.width = 1.0;
    return s;
}

/* "test (CFC 60)", or "struck car, test (CFC 60)" with who. */
static void test_label(char *buf, size_t n, const cp_pulse *p, const char *who)
{
    char f[32];
    if (p->cfc > 0)
        snprintf(f, sizeof f, "CFC %g", p->cfc);
    else
        snprintf(f, sizeof f, "unfiltered");
    snprintf(buf, n, "%s%stest (%s)", who ? who : "", who ? ", " : "", f);
}

/* The samples of p with 0 <= t <= xmax as a series y[i] * scale + offset;
 * y NULL: p's filtered acceleration. */
static cp_status add_measured(cp_panel *pn, const cp_pulse *p, const double *y, double scale,
                              double offset, double xmax, const char *label,
                              const cp_series_style *st, cp_error *err)
{
    size_t i0 = 0;
    while (i0 < p->n && cp_pulse_time(p, i0) < 0.0)
        i0++;
    size_t i1 = i0;
    while (i1 < p->n && cp_pulse_time(p, i1) <= xmax)
        i1++;
    if (i1 <= i0 + 1)
        return CP_OK;
    size_t m = i1 - i0;
    double *buf = malloc(2 * m * sizeof *buf);
    if (!buf)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory for a figure series");
    const double *v = y ? y : p->a;
    for (size_t k = 0; k < m; k++) {
        buf[k] = cp_pulse_time(p, i0 + k);
        buf[m + k] = v[i0 + k] * scale + offset;
    }
    cp_status st2 = cp_panel_add_series(pn, buf, buf + m, m, label, st, err);
    free(buf);
    return st2;
}

/* The measured contact force on p's samples: (m1 a1 - m2 a2)/2 with both
 * cars, m1 a1 or -m2 a2 with one. malloc'd, NULL when out of memory. */
static double *measured_force(const cp_measured *m, const cp_case *c, const cp_pulse **on)
{
    const cp_pulse *p = m->have1 ? &m->p1 : &m->p2;
    double *f = malloc((p->n ? p->n : 1) * sizeof *f);
    if (!f)
        return NULL;
    for (size_t i = 0; i < p->n; i++) {
        double t = cp_pulse_time(p, i);
        if (m->have1 && m->have2)
            f[i] = 0.5 * (c->struck.mass * m->p1.a[i] -
                          c->striking.mass * cp_pulse_accel_at(&m->p2, t));
        else if (m->have1)
            f[i] = c->struck.mass * m->p1.a[i];
        else
            f[i] = -c->striking.mass * m->p2.a[i];
    }
    *on = p;
    return f;
}

/* --- panels -------------------------------------------------------------------- */


/* What the legend of a two-car panel (accelerations, velocities) says:
 * the runs and the cars; the cars only (the summary: its force panel names
 * the runs); nothing (the summary's accelerations, above the velocities
 * that say it). */
typedef enum car_key { KEY_FULL, KEY_CARS, KEY_NONE } car_key;

/* The force of every run. In the summary (summary != 0) one run's line
 * goes without a legend entry (the title says it; a measured test still
 * gets both), and two runs are drawn black in their dashes, as the
 * cars' panels below draw them. */
static cp_status force_panel(cp_panel *p, const cp_analysis *const *a, size_t n,
                             const cp_figure_opts *o, int events, int summary, cp_error *err)
{
    TRY(cp_panel_set_labels(p, "Time t (s)", "Contact force F (kN)"));
    TRY(cp_panel_set_short_labels(p, "t (s)", "F (kN)", "lbf"));
    if (o->us_units)
        TRY(cp_panel_set_y2(p, 1000.0 / LBF_N, "F (lbf)", err));
    for (size_t i = 0; i < n; i++) {
        const cp_measured *m = a[i]->measured;
        if (!m)
            continue;
        const cp_pulse *on = NULL;
        double *f = measured_force(m, &a[i]->input, &on);
        if (!f)
            return cp_error_set(err, CP_ERR_NOMEM, "out of memory for a figure series");
        char lab[96];
        test_label(lab, sizeof lab, on, NULL);
        snprintf(lab + strlen(lab), sizeof lab - strlen(lab), "%s",
                 m->have1 && m->have2 ? ", (m₁a₁ − m₂a₂)/2" : m->have1 ? ", m₁a₁" : ", −m₂a₂");
        cp_series_style st = test_style(i);
        cp_status sf = add_measured(p, on, f, 1e-3, 0.0, plotted_xmax(a, n, o), lab, &st, err);
        free(f);
        TRY(sf);
    }
    for (size_t i = 0; i < n; i++) {
        const cp_history *h = &a[i]->nonlinear.hist;
        cp_series_style st = summary && n == 2 ? run_key_look(o, i) : look(o, i, h->n);
        char lab[CP_NAME_MAX + 48];
        run_label(lab, sizeof lab, a[i], events);
        if (n == 1)
            snprintf(lab, sizeof lab, "nonlinear (Eq 6, 7)");
        int unnamed = summary && n == 1 && !a[0]->measured;
        TRY(add_scaled(p, h->t, 1.0, h->force, 1e-3, h->n, unnamed ? NULL : lab, &st, err));
        TRY(cp_panel_set_series_id(p, name_of(a[i]), err));
    }
    if (o->overlay_linear) {
        const cp_analysis *a0 = a[0];
        const cp_history *ha = &a0->lin_a.run.hist;
        cp_style def;
        const cp_style *sty = style_of(o, &def);
        size_t nd = sty->n_dashes ? sty->n_dashes : 1;
        cp_series_style st = look(o, n, ha->n);
        st.line = sty->n_dashes ? sty->dashes[1 % nd] : CP_LINE_DASHED;
        /* an implausible law (analysis.h) would set the force scale alone
         * and hide the pulse: left out, and the caption says why */
        if (a0->have_lin_a && !a0->lin_a_implausible && ha->n > 1)
            TRY(add_scaled(p, ha->t, 1.0, ha->force, 1e-3, ha->n, "linear A (Eq 2, 3)", &st,
                           err));
        const cp_history *hb = &a0->lin_b.run.hist;
        st = look(o, n + 1, hb->n);
        st.line = sty->n_dashes ? sty->dashes[3 % nd] : CP_LINE_DASHDOT;
        if (a0->have_lin_b && !a0->lin_b_implausible && hb->n > 1)
            TRY(add_scaled(p, hb->t, 1.0, hb->force, 1e-3, hb->n, "linear B (simulated Δt)",
                           &st, err));
    }
    if (events)
        TRY(event_lines(p, a, n, 1, err));
    return CP_OK;
}

/* The struck and striking car's curves y1, y2 (times ys) of run a, with
 * legend entries lab1, lab2 (NULL: none). */
static cp_status vehicle_curves(cp_panel *p, const cp_analysis *a, const double *y1,
                                const double *y2, double ys, const cp_series_style *s1,
                                const cp_series_style *s2, const char *lab1, const char *lab2,
                                cp_error *err)
{
    const cp_history *h = &a->nonlinear.hist;
    char id[CP_NAME_MAX + 16];
    TRY(add_scaled(p, h->t, 1.0, y1, ys, h->n, lab1, s1, err));
    snprintf(id, sizeof id, "%s-struck", name_of(a));
    TRY(cp_panel_set_series_id(p, id, err));
    TRY(add_scaled(p, h->t, 1.0, y2, ys, h->n, lab2, s2, err));
    snprintf(id, sizeof id, "%s-striking", name_of(a));
    return cp_panel_set_series_id(p, id, err);
}

/* Both cars' curves of every run (y1, y2 of each history, times 1/g or
 * 1) and the legend key says: one run, each car its entry; two runs
 * (colour by car, dash by run), an entry per run in black in its dash and
 * one per car in its colour; more runs (each its look), the run on its
 * struck car's line and the cars thick and thin. events: the runs' entries
 * give their Δt. */
static cp_status two_car_curves(cp_panel *p, const cp_analysis *const *a, size_t n,
                                const cp_figure_opts *o, int accel, int events, car_key key,
                                cp_error *err)
{
    for (size_t i = 0; i < n; i++) {
        const cp_history *h = &a[i]->nonlinear.hist;
        cp_series_style s1, s2;
        vehicle_looks(o, i, n, h->n, &s1, &s2);
        char lab[CP_NAME_MAX + 48];
        run_label(lab, sizeof lab, a[i], events);
        const char *l1 = NULL, *l2 = NULL;
        if (n == 1 && key != KEY_NONE) {
            l1 = "struck car (1)";
            l2 = "striking car (2)";
        } else if (n > 2 && key == KEY_FULL) {
            l1 = lab;
        }
        double ys = accel ? 1.0 / a[i]->input.g : 1.0;
        TRY(vehicle_curves(p, a[i], accel ? h->a1 : h->v1, accel ? h->a2 : h->v2, ys, &s1, &s2,
                           l1, l2, err));
    }
    if (n == 2 && key == KEY_FULL)
        for (size_t i = 0; i < n; i++) {
            char lab[CP_NAME_MAX + 48];
            run_label(lab, sizeof lab, a[i], events);
            cp_series_style k = run_key_look(o, i);
            TRY(cp_panel_add_series(p, NULL, NULL, 0, lab, &k, err));
        }
    if (n > 1 && key != KEY_NONE)
        TRY(vehicle_key(p, o, n, err));
    return CP_OK;
}

static cp_status accel_panel(cp_panel *p, const cp_analysis *const *a, size_t n,
                             const cp_figure_opts *o, int events, car_key key, cp_error *err)
{
    double g = a[0]->input.g;
    TRY(cp_panel_set_labels(p, "Time t (s)", "Acceleration (g)"));
    TRY(cp_panel_set_short_labels(p, "t (s)", "a (g)", o->us_units ? "ft/s²" : "m/s²"));
    if (o->us_units)
        TRY(cp_panel_set_y2(p, g / FT_M, "Acceleration (ft/s²)", err));
    else
        TRY(cp_panel_set_y2(p, g, "Acceleration (m/s²)", err));
    for (size_t i = 0; i < n; i++) {
        const cp_measured *m = a[i]->measured;
        if (!m)
            continue;
        double gi = a[i]->input.g, xmax = pulse_xmax(a, n);
        for (int v = 0; v < 2; v++) {
            if (!(v == 0 ? m->have1 : m->have2))
                continue;
            const cp_pulse *q = v == 0 ? &m->p1 : &m->p2;
            char tlab[96];
            test_label(tlab, sizeof tlab, q,
                       m->have1 && m->have2 ? (v == 0 ? "struck car" : "striking car") : NULL);
            cp_series_style st = test_style((size_t)v);
            TRY(add_measured(p, q, NULL, 1.0 / gi, 0.0, xmax, tlab, &st, err));
        }
    }
    TRY(two_car_curves(p, a, n, o, 1, events, key, err));
    for (size_t i = 0; i < n; i++) {
        const cp_run *r = &a[i]->nonlinear;
        double gi = a[i]->input.g;
        cp_series_style s1, s2;
        vehicle_looks(o, i, n, r->hist.n, &s1, &s2);
        int label_peaks = n <= 2;
        char lab[64], b[32];
        snprintf(lab, sizeof lab, "%s g", cp_fig_num(r->peak_accel1 / gi, 2, b, sizeof b));
        TRY(cp_panel_add_point(p, r->t_peak_accel1, r->peak_accel1 / gi, s1.color,
                               label_peaks ? lab : NULL, err));
        snprintf(lab, sizeof lab, "%s g", cp_fig_num(r->peak_accel2 / gi, 2, b, sizeof b));
        TRY(cp_panel_add_point(p, r->t_peak_accel2, r->peak_accel2 / gi, s2.color,
                               label_peaks ? lab : NULL, err));
    }
    if (events)
        TRY(event_lines(p, a, n, 0, err));
    return CP_OK;
}

static cp_status velocity_panel(cp_panel *p, const cp_analysis *const *a, size_t n,
                                const cp_figure_opts *o, int events, car_key key, cp_error *err)
{
    TRY(cp_panel_set_labels(p, "Time t (s)", "Velocity (m/s)"));
    TRY(cp_panel_set_short_labels(p, "t (s)", "v (m/s)", "mph"));
    if (o->us_units)
        TRY(cp_panel_set_y2(p, 1.0 / MPH_MS, "Velocity (mph)", err));
    for (size_t i = 0; i < n; i++) {
        const cp_measured *m = a[i]->measured;
        if (!m)
            continue;
        double xmax = pulse_xmax(a, n);
        for (int v = 0; v < 2; v++) {
            if (!(v == 0 ? m->have1 : m->have2))
                continue;
            const cp_pulse *q = v == 0 ? &m->p1 : &m->p2;
            double v0 = v == 0 ? a[i]->input.struck.speed : a[i]->input.striking.speed;
            char tlab[96];
            test_label(tlab, sizeof tlab, q,
                       m->have1 && m->have2 ? (v == 0 ? "struck car" : "striking car") : NULL);
            cp_series_style st = test_style((size_t)v);
            TRY(add_measured(p, q, q->v, 1.0, v0, xmax, tlab, &st, err));
        }
    }
    TRY(two_car_curves(p, a, n, o, 0, events, key, err));
    if (events)
        TRY(event_lines(p, a, n, 0, err));
    return CP_OK;
}

static cp_status crush_panel(cp_panel *p, const cp_analysis *const *a, size_t n,
                             const cp_figure_opts *o, cp_error *err)
{
    TRY(cp_panel_set_labels(p, "Time t (s)", "Crush δ = x₂ − x₁ (mm)"));
    TRY(cp_panel_set_short_labels(p, "t (s)", "δ (mm)", "in"));
    if (o->us_units)
        TRY(cp_panel_set_y2(p, 1.0 / MM_PER_IN, "δ (in)", err));
    for (size_t i = 0; i < n; i++) {
        const cp_history *h = &a[i]->nonlinear.hist;
        cp_series_style st = look(o, i, h->n);
        char lab[CP_NAME_MAX + 48];
        run_label(lab, sizeof lab, a[i], 1);
        TRY(add_scaled(p, h->t, 1.0, h->delta, 1e3, h->n, n == 1 ? NULL : lab, &st, err));
        TRY(cp_panel_set_series_id(p, name_of(a[i]), err));
    }
    return event_lines(p, a, n, 1, err);
}

static cp_status hysteresis_panel(cp_panel *p, const cp_analysis *const *a, size_t n,
                                  const cp_figure_opts *o, cp_error *err)
{
    TRY(cp_panel_set_labels(p, "Crush δ (mm)", "Contact force F (kN)"));
    TRY(cp_panel_set_short_labels(p, "δ (mm)", "F (kN)", "lbf"));
    TRY(cp_panel_set_margins(p, 0.05, 0.05, err));
    if (o->us_units)
        TRY(cp_panel_set_y2(p, 1000.0 / LBF_N, "F (lbf)", err));
    for (size_t i = 0; i < n; i++) {
        const cp_run *r = &a[i]->nonlinear;
        const cp_history *h = &r->hist;
        size_t m = 0;
        /* The loop of the contact only: samples up to and including t = dt. */
        while (m < h->n && h->t[m] <= r->dt * (1.0 + 1e-12))
            m++;
        cp_series_style st = look(o, i, m);
        TRY(add_scaled(p, h->delta, 1e3, h->force, 1e-3, m, n == 1 ? NULL : name_of(a[i]),
                       &st, err));
        TRY(cp_panel_set_series_id(p, name_of(a[i]), err));
    }
    return CP_OK;
}

static cp_status overlay_panel(cp_panel *p, const cp_analysis *const *a, size_t n,
                               const cp_figure_opts *o, cp_error *err)
{
    double g = a[0]->input.g;
    TRY(cp_panel_set_labels(p, "Time t (s)", "Struck car acceleration (g)"));
    TRY(cp_panel_set_short_labels(p, "t (s)", "a₁ (g)", o->us_units ? "ft/s²" : "m/s²"));
    if (o->us_units)
        TRY(cp_panel_set_y2(p, g / FT_M, "Acceleration (ft/s²)", err));
    else
        TRY(cp_panel_set_y2(p, g, "Acceleration (m/s²)", err));
    for (size_t i = 0; i < n; i++) {
        const cp_history *h = &a[i]->nonlinear.hist;
        cp_series_style st = look(o, i, h->n);
        TRY(add_scaled(p, h->t, 1.0, h->a1, 1.0 / a[i]->input.g, h->n, name_of(a[i]), &st,
                       err));
        TRY(cp_panel_set_series_id(p, name_of(a[i]), err));
    }
    return CP_OK;
}

#define SPECTRUM_FMAX 100.0 /* Hz: the pulse and its structural ringing (paper Fig 5) */

/* The amplitude spectrum of x[0..n-1] at interval T, up to fmax, in g·s. */
static cp_status spectrum_series(cp_panel *p, const double *x, size_t n, double T, double g,
                                 const char *label, const cp_series_style *st, cp_error *err)
{
    size_t N = cp_spectrum_size(n, T, 2.0);
    double *f = malloc((N / 2 + 1) * sizeof *f), *A = malloc((N / 2 + 1) * sizeof *A);
    cp_status s2 = !f || !A ? cp_error_set(err, CP_ERR_NOMEM, "out of memory for a spectrum")
                            : cp_spectrum_amplitude(x, n, T, N, f, A, err);
    size_t m = 0;
    while (s2 == CP_OK && m <= N / 2 && f[m] <= SPECTRUM_FMAX)
        m++;
    if (s2 == CP_OK)
        s2 = add_scaled(p, f, 1.0, A, 1.0 / g, m, label, st, err);
    free(f);
    free(A);
    return s2;
}

/* Model acceleration (vehicle 1 or 2) on an even grid of interval T. */
static double *model_even(const cp_history *h, int v, double T, size_t *n)
{
    const double *y = v == 1 ? h->a1 : h->a2;
    double t_end = h->t[h->n - 1];
    size_t m = (size_t)floor(t_end / T) + 1;
    double *x = malloc(m * sizeof *x);
    if (!x)
        return NULL;
    size_t j = 0;
    for (size_t i = 0; i < m; i++) {
        double t = (double)i * T;
        while (j + 2 < h->n && h->t[j + 1] < t)
            j++;
        double t0 = h->t[j], t1 = h->t[j + 1];
        double u = t1 > t0 ? (t - t0) / (t1 - t0) : 0.0;
        u = u < 0.0 ? 0.0 : u > 1.0 ? 1.0 : u;
        x[i] = y[j] + u * (y[j + 1] - y[j]);
    }
    *n = m;
    return x;
}

static cp_status spectrum_panel(cp_panel *p, const cp_analysis *const *a, size_t n,
                                const cp_figure_opts *o,
                                cp_error *err)
{
    double g = a[0]->input.g;
    TRY(cp_panel_set_labels(p, "Frequency f (Hz)", "Amplitude |A(f)| (g·s)"));
    TRY(cp_panel_set_xlim(p, 0.0, SPECTRUM_FMAX, err));
    char lab[CP_NAME_MAX + 48];
    for (size_t i = 0; i < n; i++) {
        const cp_measured *m = a[i]->measured;
        for (int v = 0; m && v < 2; v++) {
            if (!(v == 0 ? m->have1 : m->have2))
                continue;
            const cp_pulse *q = v == 0 ? &m->p1 : &m->p2;
            size_t i0 = 0;
            while (i0 < q->n && cp_pulse_time(q, i0) < 0.0)
                i0++;
            if (q->n - i0 < 2)
                continue;
            snprintf(lab, sizeof lab, "%s, test (unfiltered)", v == 0 ? "struck car" : "striking car");
            cp_series_style st = test_style((size_t)v);
            TRY(spectrum_series(p, q->raw + i0, q->n - i0, q->dt, g, lab, &st, err));
        }
    }
    for (size_t i = 0; i < n; i++) {
        const cp_history *h = &a[i]->nonlinear.hist;
        double T = a[i]->input.sim.sample;
        for (int v = 1; v <= 2; v++) {
            size_t m = 0;
            double *x = model_even(h, v, T, &m);
            if (!x)
                return cp_error_set(err, CP_ERR_NOMEM, "out of memory for a spectrum");
            snprintf(lab, sizeof lab, n == 1 ? "%s, model" : "%s, %s",
                     v == 1 ? "struck car" : "striking car", name_of(a[i]));
            cp_series_style l1, l2;
            vehicle_looks(o, i, n, m, &l1, &l2);
            cp_series_style st = v == 1 ? l1 : l2;
            cp_status s2 = spectrum_series(p, x, m, T, g, lab, &st, err);
            free(x);
            TRY(s2);
        }
    }
    return CP_OK;
}

/* --- figures ----------------------------------------------------------------------- */

static cp_status build(cp_figure *fig, cp_figure_kind kind, const cp_analysis *const *a,
                       size_t n, const cp_figure_opts *o, cp_error *err)
{
    cp_panel *p;
    TRY(cp_figure_add_panel(fig, &p, err));
    switch (kind) {
    case CP_FIGURE_FORCE:
        TRY(force_panel(p, a, n, o, 1, 0, err));
        TRY(cp_panel_set_xlim(p, 0.0, plotted_xmax(a, n, o), err));
        break;
    case CP_FIGURE_ACCEL:
        TRY(accel_panel(p, a, n, o, 1, KEY_FULL, err));
        TRY(cp_panel_set_xlim(p, 0.0, pulse_xmax(a, n), err));
        break;
    case CP_FIGURE_VELOCITY:
        TRY(velocity_panel(p, a, n, o, 1, KEY_FULL, err));
        TRY(cp_panel_set_xlim(p, 0.0, pulse_xmax(a, n), err));
        break;
    case CP_FIGURE_CRUSH:
        TRY(crush_panel(p, a, n, o, err));
        TRY(cp_panel_set_xlim(p, 0.0, pulse_xmax(a, n), err));
        break;
    case CP_FIGURE_HYSTERESIS: TRY(hysteresis_panel(p, a, n, o, err)); break;
    case CP_FIGURE_SUMMARY: {
        cp_panel *p2, *p3;
        TRY(cp_figure_add_panel(fig, &p2, err));
        TRY(cp_figure_add_panel(fig, &p3, err));
        cp_figure_share_x(fig, 1);
        /* one key for the three panels: the runs (and their Δt) on the
         * force, the cars on the velocities at the bottom */
        TRY(force_panel(p, a, n, o, 1, 1, err));
        TRY(accel_panel(p2, a, n, o, 0, KEY_NONE, err));
        TRY(velocity_panel(p3, a, n, o, 0, KEY_CARS, err));
        TRY(cp_panel_set_xlim(p, 0.0, plotted_xmax(a, n, o), err));
        break;
    }
    case CP_FIGURE_STRUCK_ACCEL_OVERLAY:
        TRY(overlay_panel(p, a, n, o, err));
        TRY(cp_panel_set_xlim(p, 0.0, pulse_xmax(a, n), err));
        break;
    case CP_FIGURE_SPECTRUM: TRY(spectrum_panel(p, a, n, o, err)); break;
    }
    return CP_OK;
}

/* Panel of fig showing quantity dim, with the factor from SI to its unit. */
static cp_panel *panel_for(cp_figure *fig, cp_figure_kind kind, cp_dim dim, double g,
                           double *scale)
{
    /* panels in build order: summary = force, accel, velocity */
    size_t idx = SIZE_MAX;
    switch (kind) {
    case CP_FIGURE_FORCE: idx = dim == CP_DIM_FORCE ? 0 : SIZE_MAX; break;
    case CP_FIGURE_ACCEL:
    case CP_FIGURE_STRUCK_ACCEL_OVERLAY: idx = dim == CP_DIM_ACCEL ? 0 : SIZE_MAX; break;
    case CP_FIGURE_VELOCITY: idx = dim == CP_DIM_SPEED ? 0 : SIZE_MAX; break;
    case CP_FIGURE_CRUSH: idx = dim == CP_DIM_LENGTH ? 0 : SIZE_MAX; break;
    case CP_FIGURE_SUMMARY:
        idx = dim == CP_DIM_FORCE ? 0 : dim == CP_DIM_ACCEL ? 1 : dim == CP_DIM_SPEED ? 2
                                                                               : SIZE_MAX;
        break;
    default: break;
    }
    *scale = dim == CP_DIM_FORCE ? 1e-3 : dim == CP_DIM_ACCEL ? 1.0 / g
             : dim == CP_DIM_LENGTH ? 1e3 : 1.0;
    if (idx == SIZE_MAX || idx >= cp_figure_panel_count(fig))
        return NULL;
    return cp_figure_panel(fig, idx);
}

static cp_status add_data(cp_figure *fig, cp_figure_kind kind, const cp_analysis *const *a,
                          size_t n, const cp_figure_opts *o, cp_error *err)
{
    for (size_t k = 0; k < o->n_data; k++) {
        const cp_figure_data *d = &o->data[k];
        double scale;
        cp_panel *p = panel_for(fig, kind, d->dim, a[0]->input.g, &scale);
        if (!p)
            return cp_error_set(err, CP_ERR_INPUT,
                                "data '%s' is %s; the %s figure shows none (force: force; "
                                "accel, overlay: acceleration; velocity: speed; crush: "
                                "length; summary: force, acceleration, speed)",
                                d->label ? d->label : "", cp_units_dim_str(d->dim),
                                kind_names[kind]);
        /* after the runs in the style's cycle, drawn with markers even in
         * a style without them, so measured data never pass for a run */
        cp_series_style st = look(o, n + 2 + k, d->n);
        if (st.marker == CP_MARKER_NONE)
            st.marker = CP_MARKER_CIRCLE;
        TRY(add_scaled(p, d->t, 1.0, d->v, scale, d->n, d->label, &st, err));
        TRY(cp_panel_set_series_id(p, d->label, err));
    }
    return CP_OK;
}

static cp_status apply_overrides(cp_figure *fig, const cp_figure_opts *o, cp_error *err)
{
    for (size_t i = 0; i < cp_figure_panel_count(fig); i++) {
        cp_panel *p = cp_figure_panel(fig, i);
        if (o->xlabel || o->ylabel) {
            /* the user's label, never swapped for a short one */
            TRY(cp_panel_set_labels(p, o->xlabel, o->ylabel));
            TRY(cp_panel_set_short_labels(p, o->xlabel ? "" : NULL, o->ylabel ? "" : NULL, NULL));
        }
        if (o->have_xlim)
            TRY(cp_panel_set_xlim(p, o->xlim[0], o->xlim[1], err));
        if (o->have_ylim)
            TRY(cp_panel_set_ylim(p, o->ylim[0], o->ylim[1], err));
    }
    return CP_OK;
}

/* No line break around "=" or between a number and its unit: the spaces
 * of " = ", of " s" (seconds) and before "kN" become no-break spaces
 * (U+00A0), which the caption's wrapping does not break at. */
static void keep_together(char *cap, size_t n)
{
    size_t len = strlen(cap);
    char *out = malloc(2 * len + 1);
    if (!out)
        return;
    size_t o = 0;
    for (size_t i = 0; i < len; i++) {
        int eq = cap[i] == ' ' && (i + 2 < len && cap[i + 1] == '=' && cap[i + 2] == ' ');
        int eq_after = cap[i] == ' ' && i >= 1 && cap[i - 1] == '=' && i >= 2 &&
                       (cap[i - 2] == ' ' || (unsigned char)cap[i - 2] == 0xa0);
        int sec = cap[i] == ' ' && i > 0 && cap[i - 1] >= '0' && cap[i - 1] <= '9' &&
                  i + 1 < len && cap[i + 1] == 's' &&
                  (i + 2 == len || strchr(",.;) ", cap[i + 2]));
        /* "73 kN/m", "96 kN·s/m²": a number and its unit */
        int kn = cap[i] == ' ' && i > 0 && cap[i - 1] >= '0' && cap[i - 1] <= '9' &&
                 strncmp(cap + i + 1, "kN", 2) == 0;
        if (eq || eq_after || sec || kn) {
            out[o++] = '\xc2';
            out[o++] = '\xa0';
        } else {
            out[o++] = cap[i];
        }
    }
    out[o] = '\0';
    if (o < n)
        memcpy(cap, out, o + 1);
    free(out);
}

static void auto_caption(char *cap, size_t n, cp_figure_kind kind, const cp_analysis *const *a,
                         size_t na, const cp_figure_opts *o)
{
    cap[0] = '\0';
    if (na == 1) {
        cp_text_append(cap, n, "%s%s: ", title_of(a[0]),
            a[0]->input.overridden[0] ? " (overridden)" : "");
        caption_run(cap, n, a[0], 0);
        caption_contact(cap, n, a[0]);
        cp_text_append(cap, n, ".");
    } else if (na == 2) {
        for (size_t i = 0; i < na; i++) {
            if (i)
                cp_text_append(cap, n, "; ");
            caption_run(cap, n, a[i], 1);
        }
        if (kind != CP_FIGURE_STRUCK_ACCEL_OVERLAY) {
            cp_text_append(cap, n, ". Line styles: ");
            for (size_t i = 0; i < na; i++)
                cp_text_append(cap, n, "%s%s %s", i ? ", " : "", name_of(a[i]),
                    cp_line_style_name(look(o, i, 0).line));
        }
        cp_text_append(cap, n, ".");
    } else {
        /* the legend tells the runs apart; the caption gives their numbers
         * (Δt is in the legend where the figure shows the pulse in time) */
        char b1[32], b2[32], b3[32], b4[32];
        int dt_in_legend = kind == CP_FIGURE_FORCE || kind == CP_FIGURE_ACCEL ||
                           kind == CP_FIGURE_VELOCITY || kind == CP_FIGURE_CRUSH ||
                           kind == CP_FIGURE_SUMMARY;
        cp_text_append(cap, n, dt_in_legend ? "e, f₁, f₂ of each run (Δt in the legend): "
                                 : "Δt, e, f₁, f₂ of each run: ");
        for (size_t i = 0; i < na; i++) {
            const cp_run *r = &a[i]->nonlinear;
            /* no-break spaces (U+00A0) within a run's numbers: lines
             * break between runs */
            cp_text_append(cap, n, "%s%s\u00a0", i ? "; " : "", name_of(a[i]));
            if (!dt_in_legend)
                cp_text_append(cap, n, "%s\u00a0s,\u00a0", cp_fig_num(r->dt, 3, b1, sizeof b1));
            cp_text_append(cap, n, "%s,\u00a0%s,\u00a0%s", cp_fig_num(r->e, 3, b2, sizeof b2),
                cp_fig_num(a[i]->input.struck.brake, 2, b3, sizeof b3),
                cp_fig_num(a[i]->input.striking.brake, 2, b4, sizeof b4));
        }
        cp_text_append(cap, n, ".");
    }
    if (kind == CP_FIGURE_SPECTRUM)
        cp_text_append(cap, n, " Amplitude spectra A(f) = |∫ a(t) e^(−2πift) dt| from first contact (at "
                    "0 Hz the speed change)%s.",
            a[0]->measured ? "; the measured accelerations unfiltered, bias removed" : "");
    for (size_t i = 0; i < na && kind != CP_FIGURE_CRUSH && kind != CP_FIGURE_HYSTERESIS &&
                       kind != CP_FIGURE_STRUCK_ACCEL_OVERLAY;
         i++) {
        const cp_measured *m = a[i]->measured;
        if (!m)
            continue;
        const cp_pulse *q = m->have1 ? &m->p1 : &m->p2;
        char f[48];
        if (q->cfc > 0)
            snprintf(f, sizeof f, "%s CFC %g", cp_j211_variant_name(q->variant), q->cfc);
        else
            snprintf(f, sizeof f, "unfiltered");
        cp_text_append(cap, n, " Light lines: the measured test%s%s (", na > 1 ? " of " : "",
            na > 1 ? name_of(a[i]) : "");
        if (m->have1)
            cp_text_append(cap, n, "struck car channel %s", m->p1.channel);
        if (m->have2)
            cp_text_append(cap, n, "%sstriking car channel %s", m->have1 ? ", " : "", m->p2.channel);
        cp_text_append(cap, n, "%s%s).", kind == CP_FIGURE_SPECTRUM ? "" : ", ",
            kind == CP_FIGURE_SPECTRUM ? "" : f);
    }
    if (kind == CP_FIGURE_FORCE && o->overlay_linear) {
        char b1[32], b2[32], b3[32], b4[32];
        const cp_linear *la = &a[0]->lin_a, *lb = &a[0]->lin_b;
        if (a[0]->have_lin_a)
            cp_text_append(cap, n, " Linear A: k_L = %s kN/m, c_L = %s kN·s/m (Eq 2, 3: Δt = %s s, e = %s)%s.",
                cp_fig_num(la->k / 1e3, 1, b1, sizeof b1), cp_fig_num(la->c / 1e3, 2, b2, sizeof b2),
                cp_fig_num(la->dt_nominal, 3, b3, sizeof b3), cp_fig_num(la->e_nominal, 3, b4, sizeof b4),
                a[0]->lin_a_implausible ? ", not drawn: its force is implausible next to "
                                          "the nonlinear pulse" : "");
        if (a[0]->have_lin_b && !isfinite(lb->dt_nominal)) {
            cp_text_append(cap, n,
                " Linear B: k_L = %s kN/m, c_L = %s kN·s/m (overdamped: Eq 2, 3 give no half "
                "period)%s.",
                cp_fig_num(lb->k / 1e3, 1, b1, sizeof b1), cp_fig_num(lb->c / 1e3, 2, b2, sizeof b2),
                a[0]->lin_b_implausible ? ", not drawn: its force is implausible next to the "
                                          "nonlinear pulse"
                                        : "");
        } else if (a[0]->have_lin_b) {
            cp_text_append(cap, n,
                " Linear B: k_L = %s kN/m, c_L = %s kN·s/m (Eq 2, 3: Δt = %s s, e = %s",
                cp_fig_num(lb->k / 1e3, 1, b1, sizeof b1), cp_fig_num(lb->c / 1e3, 2, b2, sizeof b2),
                cp_fig_num(lb->dt_nominal, 3, b3, sizeof b3), cp_fig_num(lb->e_nominal, 3, b4, sizeof b4));
            const cp_published *pb = &a[0]->input.published;
            if (pb->lin_b_dt_nominal.set && pb->lin_b_e_nominal.set)
                cp_text_append(cap, n, "; the paper gives %s s, %s",
                    cp_fig_num(pb->lin_b_dt_nominal.value, 3, b1, sizeof b1),
                    cp_fig_num(pb->lin_b_e_nominal.value, 3, b2, sizeof b2));
            cp_text_append(cap, n, ")%s.", a[0]->lin_b_implausible
                                    ? ", not drawn: its force is implausible next to the "
                                      "nonlinear pulse"
                                    : "");
        } else {
            /* the reason is a paragraph of its own in the report's notes */
            cp_text_append(cap, n, " Linear B not found.");
        }
    }
}

cp_status cp_figure_build(cp_figure_kind kind, const cp_analysis *const *a, size_t n,
                          const cp_figure_opts *o, cp_figure **out, cp_error *err)
{
    *out = NULL;
    cp_figure_opts def;
    cp_figure_opts_default(&def);
    if (!o)
        o = &def;
    if ((unsigned)kind >= CP_FIGURE_KIND_COUNT)
        return cp_error_set(err, CP_ERR_INPUT, "figure kind %d: unknown", (int)kind);
    if (!a || n == 0 || n > CP_FIGURE_MAX_ANALYSES)
        return cp_error_set(err, CP_ERR_INPUT, "figure %s: expected 1 to %d analyses, found %zu",
                            kind_names[kind], CP_FIGURE_MAX_ANALYSES, a ? n : 0);
    for (size_t i = 0; i < n; i++) {
        if (!a[i])
            return cp_error_set(err, CP_ERR_INPUT, "figure %s: analysis %zu is missing",
                                kind_names[kind], i + 1);
        if (a[i]->nonlinear.hist.n < 2)
            return cp_error_set(err, CP_ERR_INPUT,
                                "figure %s: scenario %s has no time histories (run it with "
                                "CP_SIM_HISTORY)",
                                kind_names[kind], name_of(a[i]));
    }
    if ((o->have_xlim && !(o->xlim[0] < o->xlim[1])) ||
        (o->have_ylim && !(o->ylim[0] < o->ylim[1])))
        return cp_error_set(err, CP_ERR_INPUT, "figure %s: limits must be finite with lo < hi",
                            kind_names[kind]);
    if (o->n_data > CP_FIGURE_MAX_DATA || (o->n_data && !o->data))
        return cp_error_set(err, CP_ERR_INPUT, "figure %s: at most %d data overlays",
                            kind_names[kind], CP_FIGURE_MAX_DATA);
    cp_figure *fig;
    TRY(cp_figure_new(&fig, err));
    cp_status st = build(fig, kind, a, n, o, err);
    if (st == CP_OK && o->style)
        st = cp_figure_set_style(fig, o->style, err);
    if (st == CP_OK)
        st = add_data(fig, kind, a, n, o, err);
    if (st == CP_OK)
        st = apply_overrides(fig, o, err);
    if (st == CP_OK && o->title) {
        st = cp_figure_set_title(fig, o->title, err);
    } else if (st == CP_OK && n == 1 && kind != CP_FIGURE_STRUCK_ACCEL_OVERLAY) {
        static const char *const what[CP_FIGURE_KIND_COUNT] = {
            "Contact force", "Accelerations", "Velocities", "Crush", "Force against crush",
            "Force, accelerations and velocities", "Struck car acceleration",
            "Amplitude spectra"};
        char title[CP_NAME_MAX + 64];
        snprintf(title, sizeof title, "%s — %s", what[kind], name_of(a[0]));
        st = cp_figure_set_title(fig, title, err);
    }
    if (st == CP_OK) {
        size_t cap_n = 4096;
        char *cap = malloc(cap_n);
        if (!cap) {
            st = cp_error_set(err, CP_ERR_NOMEM, "out of memory for a caption");
        } else {
            /* "Figure 3. " (a report's numbering) before the caption */
            snprintf(cap, cap_n, "%s", o->caption_prefix ? o->caption_prefix : "");
            size_t k = strlen(cap);
            if (o->caption) {
                snprintf(cap + k, cap_n - k, "%s", o->caption);
            } else {
                auto_caption(cap + k, cap_n - k, kind, a, n, o);
                keep_together(cap + k, cap_n - k);
            }
            st = cp_figure_set_caption(fig, cap, err);
            free(cap);
        }
    }
    if (st != CP_OK) {
        cp_figure_free(fig);
        return st;
    }
    *out = fig;
    return CP_OK;
}
