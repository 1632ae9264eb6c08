/*
 * fields.h — the values a report can print: every placeholder name of the
 * template language ({nonlinear.dv1:km/h}), the rows of the results table,
 * and how each is formatted. Private to the report layer.
 *
 *     cp_field_ctx ctx = {.meta = &meta, .a = analysis};
 *     if (cp_field_check_text(text, 0, &err) != CP_OK) ...   // at parse time
 *     char out[1024];
 *     cp_field_expand(&ctx, text, out, sizeof out);           // at layout time
 *
 * Numbers are SI inside; a placeholder's unit (units.h) converts only on
 * output. A value the case or the models do not have prints "n/a".
 */
#ifndef CP_REPORT_FIELDS_H
#define CP_REPORT_FIELDS_H

#include <stddef.h>

#include "crashpulse/analysis.h"
#include "crashpulse/status.h"
#include "crashpulse/units.h"

/* Text shared by every page: provenance and the template's settings. */
typedef struct cp_report_meta {
    const char *case_title, *case_file, *case_sha256;
    const char *template_file, *template_sha256;
    const char *analyst, *firm, *date, *title;
    const char *case_number;
    const char *draft; /* a sentence when no analyst is named, else "" */
    const char *version, *rev;
    const char *solver;  /* "ARKODE ERK (adaptive, root finding)" ... */
    double rtol, atol, g;
    size_t n_scenarios;
} cp_report_meta;

typedef struct cp_field_ctx {
    const cp_report_meta *meta;
    const cp_analysis *a; /* the scenario placeholders refer to */
    int page, pages;      /* > 0 only while drawing headers and footers */
    int next_table, next_figure; /* numbers the next table and figure get */
    int outside; /* a page outside the scenario sections (running texts) */
} cp_field_ctx;

/* The models of a results column. */
typedef enum cp_model_col {
    CP_COL_EXPERIMENT = 0,
    CP_COL_NONLINEAR,
    CP_COL_LIN_A,
    CP_COL_LIN_B,
    CP_COL_MOMENTUM,
    CP_COL_PUBLISHED,
    CP_COL_COUNT
} cp_model_col;

/* Table 1 quantities (rows of the results and summary tables). */
typedef struct cp_qty {
    const char *key;    /* "dv1" */
    const char *label;  /* "Δv₁, m/s" */
    cp_dim dim;
    const char *unit;   /* display unit ("m/s", "g"; "" dimensionless) */
    int decimals;       /* in that unit */
} cp_qty;

/* The quantity called key, or NULL. */
const cp_qty *cp_qty_find(const char *key);
/* All quantities, in Table 1 order; *n receives their count. */
const cp_qty *cp_qty_all(size_t *n);
/* Name of a column ("nonlinear") and its heading ("nonlinear simulation"). */
const char *cp_model_col_key(cp_model_col c);
const char *cp_model_col_heading(cp_model_col c);
/* Column called key, or -1. */
int cp_model_col_find(const char *key);

/* Value of quantity q in column c of analysis a, SI. Returns 0 when that
 * column has no such value (not measured, not computed, curve B not found). */
int cp_qty_value(const cp_analysis *a, cp_model_col c, const cp_qty *q, double *si);
/* Whether column c can ever have quantity q (e.g. experiment has no t_p). */
int cp_qty_possible(cp_model_col c, const cp_qty *q);

/* Format an SI value in q's display unit and decimals ("-0.590"); the
 * hyphen-minus is used so that copied text stays searchable. */
char *cp_qty_format(const cp_qty *q, double si, double g, char *buf, size_t n);
/* A measured value as given: the fewest decimals (up to q's) that
 * reproduce it, so "-0.57" stays "-0.57". */
char *cp_qty_format_measured(const cp_qty *q, double si, double g, char *buf, size_t n);
/* SI value si of dimension dim in unit ("" : SI); NaN (printed "n/a") when
 * the unit is not one of dim's. The one conversion for display. */
double cp_field_to_unit(double si, cp_dim dim, const char *unit, double g);
/* Fixed decimals (crashpulse/numfmt.h: half away from zero, never
 * "-0.000"); "n/a" for a non-finite v. */
char *cp_field_number(double v, int decimals, char *buf, size_t n);

/* Check every placeholder of text (unknown name, unit of the wrong kind,
 * malformed braces). pages_ok: {page} and {pages} are allowed (headers and
 * footers). The message says which placeholder and why. */
cp_status cp_field_check_text(const char *text, int pages_ok, cp_error *err);
/* Replace the placeholders of text (checked before) into out (n bytes with
 * the NUL). Returns 0, or 1 when the expansion did not fit: out then holds
 * what did, and the caller must not use it as the whole text. Every single
 * value fits (the longest, a case file's shown path or notes, is below
 * CP_PATH_MAX + 64). */
int cp_field_expand(const cp_field_ctx *ctx, const char *text, char *out, size_t n);

#endif
