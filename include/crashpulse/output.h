/*
 * crashpulse/output.h — machine- and human-readable results: the Table 1
 * layout as text, JSON with stable keys (documented in the README), and CSV
 * time histories with a header naming every column and its unit.
 */
#ifndef CRASHPULSE_OUTPUT_H
#define CRASHPULSE_OUTPUT_H

#include <stddef.h>
#include <stdio.h>

#include "crashpulse/analysis.h"
#include "crashpulse/fit.h"
#include "crashpulse/status.h"

/* Units of the table's dimensional quantities. */
typedef enum cp_output_units {
    CP_UNITS_SI,  /* m/s, N·s, m, kN; k_L in kN/m, c_L in kN·s/m */
    CP_UNITS_US,  /* mph, lbf·s, in, lbf; k_L in lb/ft, c_L in lb·s/ft; masses in lb */
    CP_UNITS_BOTH /* each such row in SI, then a row of the same quantity in US units;
                   * SI values with the US ones in parentheses in the text lines */
} cp_output_units;

/* Table 1 layout, one block per analysis, in SI. */
cp_status cp_output_table(FILE *f, const cp_analysis *const *a, size_t n, cp_error *err);
/* The same in the units u. Times stay in s, accelerations in g (the case's g)
 * and e, ratios and friction coefficients are plain numbers in every mode;
 * warnings are printed as the analysis wrote them. cp_output_table(...) is
 * cp_output_table_units(..., CP_UNITS_SI, ...). CP_ERR_INPUT for a u that is
 * none of the three. */
cp_status cp_output_table_units(FILE *f, const cp_analysis *const *a, size_t n,
                                cp_output_units u, cp_error *err);
/* {"crashpulse": VERSION, "scenarios": [ ... ]}, SI. */
cp_status cp_output_json(FILE *f, const cp_analysis *const *a, size_t n, cp_error *err);

/* Where a scenario came from and how its run went, for JSON outputs. */
typedef struct cp_output_meta {
    const char *case_path;   /* the case file; NULL: the built-in default */
    const char *case_sha256; /* SHA-256 of its bytes; NULL or "": none */
    const char *status;      /* "ok" (NULL), or "failed" */
    const char *error;       /* a failed run's message */
} cp_output_meta;

/* As cp_output_json, with "version", "git_revision" (rev) and "cases" (the
 * distinct case files with their SHA-256) at the top, and in each
 * scenario "case", "case_sha256" and "status" (meta[i]; meta NULL: none).
 * A failed scenario carries its name, case, status and "error" only
 * (a[i] must still hold its input). */
cp_status cp_output_json_meta(FILE *f, const cp_analysis *const *a, const cp_output_meta *meta,
                              size_t n, const char *rev, cp_error *err);
/* Nonlinear time histories; with several analyses a "scenario" column leads. */
cp_status cp_output_csv(FILE *f, const cp_analysis *const *a, size_t n, cp_error *err);
/* Fit result, table or JSON ({"k","cd","dt","e","target_dt","target_e",
 * "iterations","a","b","c","d"}, SI), for the targets the fit was given. */
cp_status cp_output_fit_result(FILE *f, const cp_case *c, double target_dt, double target_e,
                               const cp_fit *fit, int json, cp_error *err);
/* The same without the targets (JSON "target_dt"/"target_e" are null). */
cp_status cp_output_fit(FILE *f, const cp_case *c, const cp_fit *fit, int json, cp_error *err);

#endif
