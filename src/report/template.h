/*
 * template.h — report templates: a small line-oriented language that
 * decides a report's layout without recompiling (README "Report
 * templates"). Private to the report layer; report.h exposes loading.
 *
 *     # comment                       @analyst Jane Roe, P.E.
 *     @paper a4                       @section scenarios
 *     @heading {scenario.title}       @results v20 dv2 v10 dv1 dt e pf
 *     Free text with {nonlinear.dv1:km/h} placeholders.
 *
 * The parser checks every directive, argument and placeholder and names
 * file:line on the first error (CP_ERR_INPUT).
 */
#ifndef CP_REPORT_TEMPLATE_H
#define CP_REPORT_TEMPLATE_H

#include <stddef.h>

#include "crashpulse/report.h"
#include "crashpulse/status.h"
#include "report/fields.h"

typedef enum cp_tmpl_section_kind {
    CP_SEC_TITLE = 0,
    CP_SEC_SCENARIOS, /* repeated for every selected scenario */
    CP_SEC_SUMMARY,
    CP_SEC_TEXT
} cp_tmpl_section_kind;

typedef enum cp_tmpl_item_kind {
    CP_ITEM_TITLE = 0,   /* large title line */
    CP_ITEM_HEADING,     /* bookmarked heading */
    CP_ITEM_SUBHEADING,  /* bookmarked below the last heading */
    CP_ITEM_PARAGRAPH,   /* free text with placeholders */
    CP_ITEM_PROVENANCE,  /* version, revision, SHA-256, solver, g, units */
    CP_ITEM_INPUTS,      /* vehicles, braking, contact model, SI and US */
    CP_ITEM_RESULTS,     /* Table 1 layout: rows x columns */
    CP_ITEM_LINEAR,      /* k_L, c_L of curves A and B, Eq 2-3 nominal values */
    CP_ITEM_FIGURE,
    CP_ITEM_NOTES,       /* events and differences from the paper */
    CP_ITEM_SUMMARY,     /* one row per scenario */
    CP_ITEM_NEWPAGE,
    CP_ITEM_SPACE,       /* vertical gap, points */
    CP_ITEM_SIGNATURE,   /* signature and date lines for the analyst */
    CP_ITEM_ASSUMPTIONS, /* assumptions and limitations, from the model and the cases */
    CP_ITEM_REFERENCES,  /* the paper and every source the cases cite */
    CP_ITEM_UNCERTAINTY  /* the scenario's Monte Carlo: tables, figures (nothing without one) */
} cp_tmpl_item_kind;

typedef enum cp_tmpl_figure {
    CP_TFIG_FORCE = 0,   /* contact force, nonlinear against linear A and B */
    CP_TFIG_ACCEL,
    CP_TFIG_VELOCITY,
    CP_TFIG_CRUSH,
    CP_TFIG_HYSTERESIS,  /* force against crush */
    CP_TFIG_SUMMARY,     /* across scenarios */
    CP_TFIG_OVERLAY,     /* struck car's acceleration pulses of all scenarios */
    CP_TFIG_COUNT
} cp_tmpl_figure;

#define CP_TMPL_MAX_ROWS 40
#define CP_TMPL_MAX_COLS CP_COL_COUNT

typedef struct cp_tmpl_item {
    cp_tmpl_item_kind kind;
    int line;
    char *text; /* title, heading, paragraph, caption; may be NULL */
    size_t n_rows;
    const cp_qty *rows[CP_TMPL_MAX_ROWS];
    size_t n_cols;
    cp_model_col cols[CP_TMPL_MAX_COLS];
    cp_tmpl_figure figure;
    double height; /* figure height or space, points; 0: default */
} cp_tmpl_item;

typedef struct cp_tmpl_section {
    cp_tmpl_section_kind kind;
    int line;
    cp_tmpl_item *items;
    size_t n_items, cap_items;
} cp_tmpl_section;

struct cp_report_template {
    char path[4096];
    char sha256[65];
    char *analyst, *firm, *title, *subject;
    char *header[3], *footer[3]; /* left, centre, right; "" for none */
    double page_w, page_h;
    int us_units; /* figures with US customary second scales */
    cp_tmpl_section *sections;
    size_t n_sections, cap_sections;
};

/* Parse template text; name is used in messages ("file:line: ..."). */
cp_status cp_tmpl_parse(const char *text, const char *name, cp_report_template **out,
                        cp_error *err);

/* Name of a figure kind as the template spells it. */
const char *cp_tmpl_figure_name(cp_tmpl_figure f);

#endif
