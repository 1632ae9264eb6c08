/*
 * crashpulse/mcoutput.h — Monte Carlo results (montecarlo.h) as a text
 * table, JSON and CSV (README "montecarlo"), and the shard files of a run
 * split across processes, with their merge.
 *
 * Every output is a function of the cp_mc_result alone (no thread count,
 * time or path), so a merged run prints the same bytes as a single one.
 *
 *     cp_mc_output_json(stdout, results, n, &err);
 */
#ifndef CRASHPULSE_MCOUTPUT_H
#define CRASHPULSE_MCOUTPUT_H

#include <stddef.h>
#include <stdio.h>

#include "crashpulse/montecarlo.h"
#include "crashpulse/status.h"

/* Per scenario: sample count, seed, mode, failures by reason, the inputs
 * as given with their 5th, 50th and 95th percentiles, mean, sd and
 * percentiles of each output (speeds m/s, accelerations g, force kN, crush
 * mm), Spearman correlations, the tornado of dv1_peak and peak_accel1, and
 * Sobol indices when run. Results must be summarised. */
cp_status cp_mc_output_table(FILE *f, const cp_mc_result *const *r, size_t n, cp_error *err);

/* {"crashpulse": VERSION, "scenarios": [{"name", "title", "samples", "seed",
 * "mode", "failed": {REASON: COUNT}, "inputs": [...], "outputs": {NAME:
 * {"mean", "sd", "p1", "p5", "p25", "p50", "p75", "p95", "p99"}},
 * "spearman": {INPUT: {OUTPUT: r}}, "tornado": {...}, "sobol": ...}]}, SI. */
cp_status cp_mc_output_json(FILE *f, const cp_mc_result *const *r, size_t n, cp_error *err);

/* One row per sample: scenario, sample index, status, the drawn inputs
 * (SI), the outputs (SI; empty for a failed sample). */
cp_status cp_mc_output_csv(FILE *f, const cp_mc_result *const *r, size_t n, cp_error *err);

/* Input i of r in the units the tables and the report show it in: si
 * scaled to them, their name into unit (UTF-8). Stiffness in kN/m, damping
 * in kN·s/m² (with other exponents, or exponents that are uncertain
 * themselves, kN/m^a and kN·s^b/m^(b+c)), a weight in kN, every other
 * quantity in its SI unit. */
double cp_mc_input_shown(const cp_mc_result *r, size_t i, double si, char *unit, size_t n);

/* ---- shards ------------------------------------------------------------------- */

/* The most shards a run is split into (montecarlo --shards, --shard I/N,
 * and the count a shard file gives). */
#define CP_MC_MAX_SHARDS 1000000u

/* What makes shards of one run: shards merge only when all of these agree. */
typedef struct cp_mc_shard_id {
    char run_sha256[65]; /* of everything that decides the samples: the case as run
                          * (canonical text of each scenario), samples, seed, --sobol */
    unsigned index, count; /* shard index of count, 0-based */
} cp_mc_shard_id;

/* The run's identity into id->run_sha256: SHA-256 of the crashpulse
 * version, then for each case its canonical text (caseio.h) and the
 * samples, seed and inputs of its spec, and the sobol flag. */
cp_status cp_mc_run_id(const cp_case *const *cases, const cp_unc_spec *specs, size_t n,
                       int sobol, cp_mc_shard_id *id, cp_error *err);

/* The samples of shard `index` of `count` out of total: [*first, *first + *n). */
void cp_mc_shard_range(size_t total, unsigned index, unsigned count, size_t *first, size_t *n);

/* Write a shard file: the id, then each scenario's result (its samples
 * range and tornado) in a binary layout that reads back bit for bit. */
cp_status cp_mc_shard_write(FILE *f, const cp_mc_shard_id *id, const cp_mc_result *const *r,
                            size_t n, cp_error *err);

/* Read the shard files paths[0..n_paths-1] and join them into the results
 * of the whole run: *out (n_out of them, malloc'd; free each with
 * cp_mc_result_free, then the array), summarised. Refuses (CP_ERR_INPUT,
 * naming the files) shards of different runs, duplicates, gaps and files
 * that are not shards or are damaged. */
cp_status cp_mc_shards_merge(const char *const *paths, size_t n_paths, cp_mc_result **out,
                             size_t *n_out, cp_error *err);

#endif
