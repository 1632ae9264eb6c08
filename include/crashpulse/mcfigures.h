/*
 * crashpulse/mcfigures.h — the figures of a Monte Carlo run (montecarlo.h)
 * as plot descriptions (plot.h): the histogram and the cumulative
 * distribution of one output with its 5th, 50th and 95th percentiles
 * marked, and the tornado chart of one output.
 *
 *     cp_figure *fig;
 *     if (cp_mc_figure_build(CP_MC_FIG_HISTOGRAM, &result, CP_MC_DV1_PEAK, NULL, &fig, &err) ...
 *     cp_cairo_write(fig, "dv1_peak.png", 460.8, 345.6, 150, &err);
 *     cp_figure_free(fig);
 *
 * The figure copies what it needs; the result may be freed afterwards.
 */
#ifndef CRASHPULSE_MCFIGURES_H
#define CRASHPULSE_MCFIGURES_H

#include "crashpulse/montecarlo.h"
#include "crashpulse/plot.h"
#include "crashpulse/status.h"

typedef enum cp_mc_figure_kind {
    CP_MC_FIG_HISTOGRAM = 0,
    CP_MC_FIG_CDF,
    CP_MC_FIG_TORNADO,
    CP_MC_FIG_COUNT
} cp_mc_figure_kind;

/* "histogram", "cdf", "tornado"; -1 for another name. */
int cp_mc_figure_kind_find(const char *name);
const char *cp_mc_figure_kind_name(cp_mc_figure_kind k);

/* Figure kind of output o of summarised result r. caption_prefix NULL or
 * text put before the automatic caption ("Figure 7. "). *out owned by the
 * caller. CP_ERR_INPUT when no sample succeeded. */
cp_status cp_mc_figure_build(cp_mc_figure_kind kind, const cp_mc_result *r, int o,
                             const char *caption_prefix, cp_figure **out, cp_error *err);

/* The quantity of output o as figures name it, "Δv₁ peak (m/s)" (static). */
const char *cp_mc_figure_label(int o);

#endif
