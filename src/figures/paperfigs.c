/*
 * paperfigs.c — the simulation side of the paper's figures (figures.h,
 * cp_figures_paper): Figs 6, 7, 8, 9, 10, 13 and 14 and the restitution and
 * duration against closing speed of Figs 2 and 3, each simulated from the
 * paper's case file and written as a set, all or nothing. Built on the
 * standard figures (figures.c); the report layer does not use it.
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
#include "crashpulse/grow.h"
#include "crashpulse/model.h"

/* --- the paper's figures --------------------------------------------------------- */

/* Paths begun in a set, to report once it is committed. */
typedef struct path_list {
    char **p;
    size_t n, cap;
} path_list;

static int path_list_add(path_list *l, const char *path)
{
    char **np = cp_grow(l->p, &l->cap, l->n + 1, sizeof *np);
    if (!np)
        return -1;
    l->p = np;
    size_t len = strlen(path) + 1;
    if (!(l->p[l->n] = malloc(len)))
        return -1;
    memcpy(l->p[l->n++], path, len);
    return 0;
}

static void path_list_free(path_list *l)
{
    for (size_t i = 0; i < l->n; i++)
        free(l->p[i]);
    free(l->p);
    memset(l, 0, sizeof *l);
}

typedef struct out_ctx {
    const cp_figures_out *o;
    cp_atomic_set *set;
    size_t *count;
    path_list paths;
} out_ctx;

/* fig in every format of the output, staged in its set (committed by the
 * caller); w, h: the figure's own size unless the output sets one. */
static cp_status write_formats(const cp_figure *fig, const char *dir, const char *stem, double w,
                               double h, out_ctx *x, cp_error *err)
{
    char path[CP_PATH_MAX];
    unsigned formats = x->o->formats ? x->o->formats
                                     : (1u << CP_CAIRO_PNG) | (1u << CP_CAIRO_PDF);
    cp_cairo_opts co;
    cp_cairo_opts_default(&co);
    co.dpi = x->o->dpi;
    co.transparent = x->o->transparent;
    co.svg_text = x->o->svg_text;
    if (x->o->w_pt > 0.0 && x->o->h_pt > 0.0) {
        /* taller figures (stacked panels) stay taller in proportion */
        h = x->o->h_pt * h / (4.8 * 72.0);
        w = x->o->w_pt;
    }
    for (int k = 0; k <= CP_CAIRO_PS; k++) {
        if (!(formats & (1u << k)))
            continue;
        int len = snprintf(path, sizeof path, "%s/%s.%s", dir, stem,
                           cp_cairo_format_ext((cp_cairo_format)k));
        if (len < 0 || (size_t)len >= sizeof path)
            return cp_error_set(err, CP_ERR_INPUT, "output directory path is too long: %.60s...",
                                dir);
        TRY(cp_cairo_write_staged_opts(fig, path, w, h, &co, x->set, err));
        if (path_list_add(&x->paths, path) != 0)
            return cp_error_set(err, CP_ERR_NOMEM, "out of memory");
        (*x->count)++;
    }
    return CP_OK;
}

/* Nonlinear run only, with histories, as an analysis (the linear models and
 * impulse-momentum are not drawn on these figures). */
static cp_status run_nonlinear(cp_solver *s, const cp_case *c, cp_analysis *an, cp_error *err)
{
    an->input = *c;
    cp_status st = cp_simulate(s, c, CP_SIM_HISTORY, &an->nonlinear, err);
    if (st != CP_OK)
        cp_error_prefix(err, "scenario %s: ", c->name);
    return st;
}

static cp_status paper_figure(cp_figure_kind kind, const cp_analysis *const *a, size_t n,
                              const cp_figure_opts *o, const char *title, const char *dir,
                              const char *stem, out_ctx *x, cp_error *err)
{
    cp_figure *fig;
    TRY(cp_figure_build(kind, a, n, o, &fig, err));
    double w, h;
    cp_figure_default_size(kind, &w, &h);
    cp_status st = cp_figure_set_title(fig, title, err);
    if (st == CP_OK)
        st = write_formats(fig, dir, stem, w, h, x, err);
    cp_figure_free(fig);
    return st;
}

/* Figs 2, 3 trend: e and dt of the no-braking case against closing speed. */
static cp_status restitution_sweep(cp_solver *s, const cp_case *base, const char *dir,
                                   out_ctx *x, cp_error *err)
{
    enum { NV = 42 };
    double v[NV], e[NV], dt[NV];
    cp_run r;
    cp_run_init(&r);
    cp_status st = CP_OK;
    for (int i = 0; i < NV && st == CP_OK; i++) {
        cp_case c = *base;
        v[i] = 0.5 + (4.6 - 0.5) * i / (NV - 1);
        c.struck.speed = 0.0;
        c.striking.speed = v[i];
        c.struck.brake = 0.0;
        c.striking.brake = 0.0;
        st = cp_simulate(s, &c, CP_SIM_CONTACT_ONLY, &r, err);
        if (st != CP_OK)
            cp_error_prefix(err, "closing speed %.2f m/s: ", v[i]);
        e[i] = r.e;
        dt[i] = r.dt;
    }
    cp_run_free(&r);
    if (st != CP_OK)
        return st;
    cp_figure *fig;
    TRY(cp_figure_new(&fig, err));
    cp_panel *pe, *pd;
    cp_series_style ms = cp_series_style_default(0);
    ms.marker = CP_MARKER_CIRCLE;
    ms.marker_size = 4.0;
    ms.width = 1.2;
    cp_series_style md = ms;
    md.color = cp_plot_color(1);
    char cap[1024], b1[32], b2[32];
    snprintf(cap, sizeof cap,
             "Nonlinear model of the test without braking (k = %s kN/m, c′d = %s kN·s/m², "
             "a = b = c = 1, d = 3), struck car at rest, closing speed 0.5 to 4.6 m/s. "
             "The paper's tests (Figs 2, 3): e falls with closing speed, roughly 0.6 to 0.2; "
             "Δt = 0.133 ± 0.031 s.",
             cp_fig_num(base->contact.k / 1e3, 1, b1, sizeof b1),
             cp_fig_num(base->contact.cd / 1e3, 1, b2, sizeof b2));
    if ((st = cp_figure_add_panel(fig, &pe, err)) == CP_OK &&
        (st = cp_figure_add_panel(fig, &pd, err)) == CP_OK &&
        (st = cp_figure_set_title(fig, "Restitution and contact duration against closing speed",
                                  err)) == CP_OK &&
        (st = cp_figure_set_caption(fig, cap, err)) == CP_OK &&
        (st = cp_panel_set_labels(pe, "Closing speed v₂ − v₁ (m/s)", "Restitution e")) ==
            CP_OK &&
        (st = cp_panel_set_labels(pd, "Closing speed v₂ − v₁ (m/s)", "Contact duration Δt (s)")) ==
            CP_OK &&
        (st = cp_panel_set_xlim(pe, 0.0, 5.0, err)) == CP_OK &&
        (st = cp_panel_set_xlim(pd, 0.0, 5.0, err)) == CP_OK &&
        (st = cp_panel_add_series(pe, v, e, NV, NULL, &ms, err)) == CP_OK &&
        (st = cp_panel_add_series(pd, v, dt, NV, NULL, &md, err)) == CP_OK) {
        cp_figure_share_x(fig, 1);
        if (x->o->style)
            st = cp_figure_set_style(fig, x->o->style, err);
        if (st == CP_OK)
            st = write_formats(fig, dir, "fig02_03_restitution_duration", 6.4 * 72, 6.0 * 72, x,
                               err);
    }
    cp_figure_free(fig);
    return st;
}

static const cp_case *need(const cp_caseset *cs, const char *name, cp_error *err)
{
    const cp_case *c = cp_caseset_find(cs, name);
    if (!c)
        cp_error_set(err, CP_ERR_INPUT,
                     "%s: no scenario '%s'; the paper's figures need the scenarios of "
                     "templates/brach2003.ini",
                     cs->source, name);
    return c;
}

cp_status cp_figures_paper(const cp_caseset *cs, const char *dir, double dpi,
                           size_t *n_written, cp_error *err)
{
    cp_figures_out o;
    memset(&o, 0, sizeof o);
    o.dpi = dpi;
    return cp_figures_paper_out(cs, dir, &o, n_written, err);
}

cp_status cp_figures_paper_out(const cp_caseset *cs, const char *dir, const cp_figures_out *out,
                               size_t *n_written, cp_error *err)
{
    size_t count = 0;
    if (n_written)
        *n_written = 0;
    struct stat sb;
    if (!dir || stat(dir, &sb) != 0 || !S_ISDIR(sb.st_mode))
        return cp_error_set(err, CP_ERR_IO, "%s: output directory does not exist",
                            dir ? dir : "(null)");
    if (access(dir, W_OK) != 0)
        return cp_error_set(err, CP_ERR_IO, "%s: output directory is not writable", dir);
    static const char *const names[] = {"struck-braked", "struck-braked-f050",
                                        "striking-braked", "shape-A", "shape-B", "shape-C",
                                        "shape-D"};
    enum { NS = sizeof names / sizeof names[0] };
    const cp_case *sc[NS];
    for (int i = 0; i < NS; i++)
        if (!(sc[i] = need(cs, names[i], err)))
            return CP_ERR_INPUT;

    cp_solver *s = NULL;
    cp_analysis base, an[NS];
    cp_analysis_init(&base);
    for (int i = 0; i < NS; i++)
        cp_analysis_init(&an[i]);
    cp_status st = cp_solver_new(&s, err);
    if (st == CP_OK)
        st = cp_analyze(s, &cs->cases[0], CP_SIM_HISTORY, &base, err);
    for (int i = 0; i < NS && st == CP_OK; i++)
        st = run_nonlinear(s, sc[i], &an[i], err);

    cp_atomic_set set; /* every file renamed into place only once all are written */
    cp_atomic_set_init(&set);
    out_ctx x;
    memset(&x, 0, sizeof x);
    x.o = out;
    x.set = &set;
    x.count = &count;
    cp_figure_opts o;
    cp_figure_opts_default(&o);
    o.style = out->style;
    const cp_analysis *one[1], *two[2], *four[4];
    if (st == CP_OK) {
        one[0] = &base;
        st = paper_figure(CP_FIGURE_FORCE, one, 1, &o,
                          "Fig 6 — nonlinear contact force, no braking", dir, "fig06_force",
                          &x, err);
    }
    if (st == CP_OK) {
        o.overlay_linear = 1;
        st = paper_figure(CP_FIGURE_FORCE, one, 1, &o,
                          "Fig 7 — linear curves A and B with the nonlinear pulse", dir,
                          "fig07_linear", &x, err);
        o.overlay_linear = 0;
    }
    if (st == CP_OK) {
        one[0] = &an[0];
        st = paper_figure(CP_FIGURE_ACCEL, one, 1, &o,
                          "Fig 8 — struck car braked, f₁ = 0.35: accelerations", dir,
                          "fig08_struck_braked_f035", &x, err);
    }
    if (st == CP_OK) {
        one[0] = &an[1];
        st = paper_figure(CP_FIGURE_ACCEL, one, 1, &o,
                          "Fig 9 — struck car braked, f₁ = 0.50: accelerations", dir,
                          "fig09_struck_braked_f050", &x, err);
    }
    if (st == CP_OK) {
        one[0] = &an[0];
        st = paper_figure(CP_FIGURE_VELOCITY, one, 1, &o,
                          "Fig 10 — velocities with the braked struck car, f₁ = 0.35", dir,
                          "fig10_velocity_struck_braked", &x, err);
    }
    if (st == CP_OK) {
        for (int i = 0; i < 4; i++)
            four[i] = &an[3 + i];
        st = paper_figure(CP_FIGURE_STRUCK_ACCEL_OVERLAY, four, 4, &o,
                          "Fig 13 — pulse shapes A to D (Table 2)", dir, "fig13_pulse_shapes",
                          &x, err);
    }
    if (st == CP_OK) {
        two[0] = &base;
        two[1] = &an[2];
        st = paper_figure(CP_FIGURE_ACCEL, two, 2, &o,
                          "Fig 14 — striking car braked, f₂ = 0.35 (dashed), no braking (solid)",
                          dir, "fig14_striking_braked", &x, err);
    }
    if (st == CP_OK)
        st = restitution_sweep(s, &cs->cases[0], dir, &x, err);

    if (st == CP_OK)
        st = cp_atomic_set_commit(&set, err);
    else
        cp_atomic_set_abort(&set);
    for (size_t i = 0; st == CP_OK && out->written && i < x.paths.n; i++)
        out->written(out->user, x.paths.p[i]);
    path_list_free(&x.paths);
    for (int i = 0; i < NS; i++)
        cp_analysis_free(&an[i]);
    cp_analysis_free(&base);
    cp_solver_free(s);
    if (n_written)
        *n_written = st == CP_OK ? count : 0;
    return st;
}
