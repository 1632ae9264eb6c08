/*
 * crashpulse/report.h — PDF expert reports: a template (a .tmpl file in templates/,
 * README "Report templates") laid out with the results of one or more
 * analyses into pages drawn by the libharu backend (hpdf_canvas.h).
 *
 *     cp_report_template *t;
 *     if (cp_report_template_load(NULL, &t, &err) != CP_OK) ...  // report-full.tmpl
 *     cp_report_opts o;
 *     cp_report_opts_default(&o);
 *     o.case_path = "templates/brach2003.ini";
 *     o.out_path = "reports/brach2003.pdf";
 *     if (cp_report_write(t, &o, analyses, n, &err) != CP_OK) ...
 *     cp_report_template_free(t);
 *
 * Load the template before running the models, so that a template error
 * costs nothing and produces no report. Writing is atomic: a failure
 * leaves no partial PDF and any earlier file at out_path as it was.
 */
#ifndef CRASHPULSE_REPORT_H
#define CRASHPULSE_REPORT_H

#include <stddef.h>
#include <time.h>

#include "crashpulse/analysis.h"
#include "crashpulse/caseio.h"
#include "crashpulse/montecarlo.h"
#include "crashpulse/output.h"
#include "crashpulse/status.h"
#include "crashpulse/style.h"

typedef struct cp_report_template cp_report_template;

/* Read and check a template; path NULL: templates/report-full.tmpl of the
 * data directory. Errors name file:line (CP_ERR_INPUT) or the file
 * (CP_ERR_IO). *out is owned by the caller. */
cp_status cp_report_template_load(const char *path, cp_report_template **out,
                                  cp_error *err);
/* Parse template text held in memory; name appears in messages. */
cp_status cp_report_template_parse(const char *text, const char *name,
                                   cp_report_template **out, cp_error *err);
void cp_report_template_free(cp_report_template *t); /* NULL is allowed */
/* Nonzero when the template has an @uncertainty item (the caller then runs
 * the Monte Carlo of the scenarios that have distributions). */
int cp_report_template_has_uncertainty(const cp_report_template *t);

/* What a template may expand to: in one scenario's pages (its scenarios
 * sections), and in the pages laid out once, at most ..._PER_PART items and
 * ..._PER_PART figures each; in the whole report at most CP_REPORT_MAX_ITEMS
 * and CP_REPORT_MAX_FIGURES (a figure takes some 40 ms to lay out and
 * draw). A figure across scenarios (summary, overlay) counts once per
 * CP_FIGURE_MAX_ANALYSES scenarios. */
#define CP_REPORT_MAX_ITEMS_PER_PART 256
#define CP_REPORT_MAX_FIGURES_PER_PART 24
#define CP_REPORT_MAX_ITEMS 20000
#define CP_REPORT_MAX_FIGURES 1000
/* Check t against those limits for a report on n_scenarios, before any
 * analysis runs: CP_ERR_INPUT naming file:line of the item past a limit. */
cp_status cp_report_template_check(const cp_report_template *t, size_t n_scenarios,
                                   cp_error *err);

typedef struct cp_report_opts {
    const char *case_path;   /* case file, for the provenance block (NULL: built in) */
    const char *out_path;    /* PDF to write (cp_report_write) */
    const char *figures_dir; /* NULL, or a directory for every figure as PNG and PDF */
    time_t date;             /* report date and PDF dates, s since 1970 UTC */
    /* Provenance of the run: the command line as typed (NULL: not shown) and
     * the overrides it made (caseio.h), listed on the title page. */
    const char *command_line;
    const cp_override *overrides;
    size_t n_overrides;
    /* Who signs: each, when not NULL, wins over the case's [report] section
     * and the template's @analyst / @firm. Nothing anywhere: the report
     * prints "[analyst name]"-style placeholders and is marked a draft. */
    const char *analyst, *credentials, *firm, *case_number;
    /* Units of the results and summary tables: CP_UNITS_SI (default; the
     * inputs table shows US beside SI whatever this is), CP_UNITS_US (US
     * customary instead of SI), CP_UNITS_BOTH (a US row under each SI row). */
    cp_output_units units;
    /* NULL, or one Monte Carlo result per analysis (mc[k] for a[k], summarised;
     * spec.n == 0 where a scenario has none), for @uncertainty. Borrowed. */
    const cp_mc_result *mc;
    /* NULL, or how the command line changed the Monte Carlo settings of the
     * case ("--samples 500 (replaced 2000)"), shown in the provenance and
     * in the uncertainty section. */
    const char *mc_note;
    /* Look of the figures (style.h; NULL: the default). Their numbered
     * captions stay, whatever the style says of captions. */
    const cp_style *style;
} cp_report_opts;

/* case_path, out_path, figures_dir NULL; date from SOURCE_DATE_EPOCH when
 * set and valid, else today at 00:00 UTC (so that reports built on one day
 * are byte-identical). */
void cp_report_opts_default(cp_report_opts *o);

/* Lay out the report of analyses a[0..n-1] (a[0] is the base case of the
 * summary) into a PDF in memory: *pdf malloc'd (caller frees), *len bytes. */
cp_status cp_report_build(const cp_report_template *t, const cp_report_opts *o,
                          const cp_analysis *const *a, size_t n, unsigned char **pdf,
                          size_t *len, cp_error *err);

/* Build and write to o->out_path (and the figures to o->figures_dir). An
 * existing device or FIFO at out_path is written through, never replaced;
 * regular files are replaced atomically. */
cp_status cp_report_write(const cp_report_template *t, const cp_report_opts *o,
                          const cp_analysis *const *a, size_t n, cp_error *err);

#endif
