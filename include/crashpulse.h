/*
 * crashpulse.h — every public header of crashpulse in one include:
 *
 *     #include <crashpulse.h>
 *     // cc prog.c $(pkg-config --cflags --libs crashpulse)
 *
 * The engine (case.h, model.h, run.h, analysis.h, linear.h, momentum.h,
 * fit.h), case files and outputs (caseio.h, units.h, output.h, fileio.h),
 * plots (plot.h, canvas.h, cairo_out.h, figures.h) and reports (report.h,
 * hpdf_canvas.h). See README "Embedding crashpulse".
 */
#ifndef CRASHPULSE_H
#define CRASHPULSE_H

#include "crashpulse/version.h"
#include "crashpulse/status.h"
#include "crashpulse/case.h"
#include "crashpulse/run.h"
#include "crashpulse/model.h"
#include "crashpulse/linear.h"
#include "crashpulse/momentum.h"
#include "crashpulse/fit.h"
#include "crashpulse/analysis.h"
#include "crashpulse/units.h"
#include "crashpulse/caseio.h"
#include "crashpulse/fileio.h"
#include "crashpulse/output.h"
#include "crashpulse/plot.h"
#include "crashpulse/canvas.h"
#include "crashpulse/cairo_out.h"
#include "crashpulse/figures.h"
#include "crashpulse/hpdf_canvas.h"
#include "crashpulse/report.h"

#endif
