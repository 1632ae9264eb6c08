/*
 * crashpulse/csvcols.h — a CSV file of numeric columns with their units:
 * the convention crashpulse reads measured traces in (and that overlays of
 * measured data can share). A general reader: every column, with its unit
 * converted to SI where crashpulse knows the unit.
 *
 *     # comment lines start with '#'; blank lines are skipped
 *     time [ms], struck_ax [g], a2 [m/s^2]
 *     0.0, 0.01, -0.02
 *     0.1, 0.03, -0.01
 *
 * - One header row: each column's name, then its unit in square brackets
 *   (`time [s]`); a column without brackets has no unit (dimensionless).
 * - Separated by commas, or by semicolons (then a number may use a decimal
 *   comma, `0,25`), or by tabs: the header row decides.
 * - UTF-8 (a byte order mark is skipped), LF or CRLF.
 * - Every cell a finite number; NaN, infinity, empty cells and rows with
 *   another number of fields than the header are errors naming file:line.
 *
 *     cp_csv_table t;
 *     if (cp_csv_read("rig.csv", &t, &err) != CP_OK) ...
 *     int c = cp_csv_find(&t, "struck_ax");
 *     ... t.col[c].v[i] (SI), t.line[i] (file line of row i) ...
 *     cp_csv_free(&t);
 *
 * Units are read with units.h, plus the spellings test data use (G'S,
 * m/s**2, m/sec^2); g is standard gravity. No state; any thread.
 */
#ifndef CRASHPULSE_CSVCOLS_H
#define CRASHPULSE_CSVCOLS_H

#include <stddef.h>

#include "crashpulse/status.h"
#include "crashpulse/units.h"

#define CP_CSV_MAX_COLS 256

typedef struct cp_csv_column {
    char name[64];  /* header text before the unit, trimmed */
    char unit[32];  /* text inside the brackets; "" for none */
    int unit_known; /* crashpulse reads the unit: dim and to_si are set */
    cp_dim dim;     /* CP_DIM_NONE without a unit */
    double to_si;   /* SI per unit; 1 when the unit is unknown */
    double *v;      /* nrow values, SI (as written when the unit is unknown) */
} cp_csv_column;

typedef struct cp_csv_table {
    char path[1024];
    char sep;            /* ',', ';' or '\t' */
    int header_line;
    size_t ncol, nrow;
    cp_csv_column *col;
    int *line;           /* file line of each row */
} cp_csv_table;

/* Read path. On failure *out is empty and err says file:line, what was
 * expected and found (CP_ERR_INPUT), or that the file cannot be read
 * (CP_ERR_IO). The caller frees *out with cp_csv_free. */
cp_status cp_csv_read(const char *path, cp_csv_table *out, cp_error *err);
/* The same for text in memory (len bytes); name stands for the file. */
cp_status cp_csv_parse(const char *text, size_t len, const char *name, cp_csv_table *out,
                       cp_error *err);
void cp_csv_free(cp_csv_table *t);

/* Index of the column named name (exact, then ignoring case), or -1. */
int cp_csv_find(const cp_csv_table *t, const char *name);

/* The dimension and SI factor of a unit as test data write it ("G'S",
 * "m/s**2", "ms", "N"); the dimensions tried are time, acceleration,
 * speed, length, force, mass, impulse, energy. Returns 0 when unknown. */
int cp_csv_unit(const char *unit, cp_dim *dim, double *to_si);

/* Text that is one finite number and nothing else (digits, sign, point,
 * exponent; a decimal comma when decimal_comma). Returns 0 otherwise. */
int cp_csv_number(const char *text, int decimal_comma, double *v);
/* The same for the n characters at text (not NUL-terminated). */
int cp_csv_number_span(const char *text, size_t n, int decimal_comma, double *v);

#endif
