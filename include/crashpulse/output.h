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

/* Table 1 layout, one block per analysis. */
cp_status cp_output_table(FILE *f, const cp_analysis *const *a, size_t n, cp_error *err);
/* {"crashpulse": VERSION, "scenarios": [ ... ]}, SI. */
cp_status cp_output_json(FILE *f, const cp_analysis *const *a, size_t n, cp_error *err);
/* Nonlinear time histories; with several analyses a "scenario" column leads. */
cp_status cp_output_csv(FILE *f, const cp_analysis *const *a, size_t n, cp_error *err);
/* Fit result, table or JSON ({"k","cd","dt","e","target_dt","target_e",
 * "iterations","a","b","c","d"}, SI), for the targets the fit was given. */
cp_status cp_output_fit_result(FILE *f, const cp_case *c, double target_dt, double target_e,
                               const cp_fit *fit, int json, cp_error *err);
/* The same without the targets (JSON "target_dt"/"target_e" are null). */
cp_status cp_output_fit(FILE *f, const cp_case *c, const cp_fit *fit, int json, cp_error *err);

#endif
