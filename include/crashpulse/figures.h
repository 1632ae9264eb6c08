/*
 * crashpulse/figures.h — the standard figures of crashpulse, built from
 * engine results (analysis.h) as plot descriptions (plot.h): contact force,
 * accelerations, velocities, crush, force-crush hysteresis, a three-panel
 * summary, and the struck car's acceleration across scenarios; and the
 * simulation side of the paper's figures.
 *
 *     const cp_analysis *a[1] = {&an};        // run with CP_SIM_HISTORY
 *     cp_figure_opts o;
 *     cp_figure_opts_default(&o);
 *     o.overlay_linear = 1;
 *     cp_figure *fig;
 *     if (cp_figure_build(CP_FIGURE_FORCE, a, 1, &o, &fig, &err) != CP_OK) ...
 *     double w, h;
 *     cp_figure_default_size(CP_FIGURE_FORCE, &w, &h);
 *     cp_cairo_write(fig, "force.png", w, h, 200, &err);
 *     cp_figure_free(fig);
 *
 * Several analyses overlay on one figure: the first solid, the others
 * dashed, dotted, dash-dotted (as the paper's Fig 14: braking dashed
 * against no braking solid); colours tell the vehicles apart, or the
 * analyses where a figure shows one curve each. One analysis has its
 * events (tₚ, Δt) as labelled lines; with several, each one's legend entry
 * gives its Δt ("struck-braked, Δt = 0.441 s") and there are no event
 * lines. The figure copies what it needs: the analyses may be freed once
 * cp_figure_build returns.
 *
 * An analysis with a measured test (analysis.h, measured) has it drawn in
 * the force, acceleration, velocity and summary figures as light lines
 * under the model's, labelled "test (CFC 60)" (the force as m·a, or
 * (m1 a1 - m2 a2)/2 with both cars measured), and the caption says which
 * channels and filter they are.
 */
#ifndef CRASHPULSE_FIGURES_H
#define CRASHPULSE_FIGURES_H

#include <stddef.h>

#include "crashpulse/analysis.h"
#include "crashpulse/caseio.h"
#include "crashpulse/plot.h"
#include "crashpulse/status.h"
#include "crashpulse/style.h"
#include "crashpulse/units.h"

typedef enum cp_figure_kind {
    CP_FIGURE_FORCE,      /* contact force vs time, events dt and t_p */
    CP_FIGURE_ACCEL,      /* both accelerations (g; m/s² on the right), peaks marked */
    CP_FIGURE_VELOCITY,   /* both velocities */
    CP_FIGURE_CRUSH,      /* crush δ vs time */
    CP_FIGURE_HYSTERESIS, /* force vs crush during contact */
    CP_FIGURE_SUMMARY,    /* force, accelerations, velocities stacked */
    CP_FIGURE_STRUCK_ACCEL_OVERLAY, /* struck car's acceleration of each analysis */
    CP_FIGURE_SPECTRUM    /* amplitude spectra of the measured and simulated pulses (Fig 5) */
} cp_figure_kind;

#define CP_FIGURE_KIND_COUNT 8
/* At most this many analyses on one figure. */
#define CP_FIGURE_MAX_ANALYSES 8

/* A user's own data drawn on a figure (a measured trace, say): n points
 * (t in s, v in the SI unit of dim), drawn on the first panel that shows a
 * quantity of that dimension (force in kN, acceleration in g, speed in m/s,
 * length as crush in mm). Copied by cp_figure_build. */
typedef struct cp_figure_data {
    const char *label; /* legend entry */
    cp_dim dim;        /* CP_DIM_FORCE, _ACCEL, _SPEED or _LENGTH */
    const double *t, *v;
    size_t n;
} cp_figure_data;

#define CP_FIGURE_MAX_DATA 8

typedef struct cp_figure_opts {
    int us_units;       /* second scales in US units (lbf, ft/s², mph, in) */
    int overlay_linear; /* force: linear curves A and B of the first analysis */
    const char *caption; /* NULL: automatic caption with dt, e, f */
    const char *caption_prefix; /* NULL, or text put before the caption
                                 * ("Figure 3. ", a report's numbering) */
    const cp_style *style; /* NULL: the built-in "default"; kept by the figure */
    const char *title;     /* NULL: automatic; "": none */
    const char *xlabel, *ylabel; /* NULL: automatic; set on every panel */
    int have_xlim, have_ylim;    /* limits set on every panel */
    double xlim[2], ylim[2];
    const cp_figure_data *data;  /* n_data overlays, at most CP_FIGURE_MAX_DATA */
    size_t n_data;
} cp_figure_opts;

void cp_figure_opts_default(cp_figure_opts *o);

/* Build figure kind from analyses a[0..n-1] (1 <= n <= CP_FIGURE_MAX_ANALYSES),
 * each with time histories. o NULL: defaults. *out is owned by the caller
 * (cp_figure_free). CP_ERR_INPUT for a bad kind, count or missing history,
 * bad limits, or data of a dimension the figure does not show. Series
 * looks come from the style's cycles: one entry per run (up to two runs
 * of a two-car figure: one per car, the dash per run); with more than two
 * runs each car's curves of a run share its look, the striking car's
 * thinner. */
cp_status cp_figure_build(cp_figure_kind kind, const cp_analysis *const *a, size_t n,
                          const cp_figure_opts *o, cp_figure **out, cp_error *err);

/* The points of a series of n that a figure draws, as indices into x, y in
 * increasing order, into keep (room for n); returns their count. Up to
 * 12288 points every one is kept; a longer series keeps, in each of 2048
 * runs of equal length, its first and last point and those where x and y
 * are smallest and largest (at most 6 each): every extreme stays exact. */
size_t cp_figure_thin(const double *x, const double *y, size_t n, size_t *keep);

/* "force", "accel", "velocity", "crush", "hysteresis", "summary", "overlay",
 * "spectrum". */
cp_status cp_figure_kind_parse(const char *name, cp_figure_kind *kind, cp_error *err);
/* The name cp_figure_kind_parse accepts for kind (static string). */
const char *cp_figure_kind_name(cp_figure_kind kind);
/* Page size that suits kind, points (6.4 x 4.8 in; the summary 6.4 x 7.2 in). */
void cp_figure_default_size(cp_figure_kind kind, double *w_pt, double *h_pt);

/* The simulation side of the paper's figures from a case set holding the
 * scenarios of templates/brach2003.ini (nobrake as its base, struck-braked,
 * struck-braked-f050, striking-braked, shape-A..shape-D), written as PNG
 * (at dpi) and PDF into the existing directory dir:
 *   fig06_force, fig07_linear, fig08_struck_braked_f035,
 *   fig09_struck_braked_f050, fig10_velocity_struck_braked,
 *   fig13_pulse_shapes, fig14_striking_braked, fig02_03_restitution_duration.
 * The set is written all or nothing (cp_atomic_set, fileio.h): every file
 * is rendered to a temporary file first and renamed into place only when
 * all of them are complete, so a failure leaves no new file and the
 * earlier figures as they were. n_written (may be NULL) receives the
 * number of files written (0 on failure). */
cp_status cp_figures_paper(const cp_caseset *cs, const char *dir, double dpi,
                           size_t *n_written, cp_error *err);

/* How a set of figures is written. */
typedef struct cp_figures_out {
    const cp_style *style;  /* NULL: the built-in default */
    double w_pt, h_pt;      /* page size; 0: each figure's own. Figures taller
                             * than 6.4 x 4.8 in by default (stacked panels)
                             * get h_pt times as much more */
    double dpi;             /* PNG resolution */
    int transparent, svg_text;
    unsigned formats;       /* one bit (1u << cp_cairo_format) per format;
                             * 0: PNG and PDF */
    /* each file written, once all are in place (may be NULL) */
    void (*written)(void *user, const char *path);
    void *user;
} cp_figures_out;

/* cp_figures_paper with the formats, size and style of o. */
cp_status cp_figures_paper_out(const cp_caseset *cs, const char *dir, const cp_figures_out *o,
                               size_t *n_written, cp_error *err);

#endif
