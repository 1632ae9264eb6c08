/*
 * crashpulse/csvtrace.h — time series from CSV files (a user's data, a
 * measured crash-test trace), read into SI columns.
 *
 * The file: a header row naming every column with its unit in square
 * brackets, time first, then one row per sample:
 *
 *     # sled test 14, accelerometer on the struck car's sill
 *     time [ms], a1 [g], v1 [km/h]
 *     0, 0.00, 0.0
 *     1, 0.02, 0.0
 *
 * Fields are separated by commas, semicolons or tabs (whichever the header
 * uses); with semicolons a decimal comma is read too ("0,02"). Lines whose
 * first character (after blanks) is '#' are comments, blank lines are
 * skipped, a UTF-8 byte-order mark and CRLF line ends are accepted, fields
 * may be quoted ("a1 [g]", with "" for a quote). An empty field is a
 * missing value (NaN, which a plot draws as a gap); anything else that is
 * not a number is an error. Numbers are read in the "C" locale's format
 * whatever the locale. Time must be given in every row and never decrease.
 *
 * Units are those of units.h ("s", "ms", "g", "m/s^2", "km/h", "mm", "kN",
 * ...); each column's dimension is taken from its unit. A time column
 * without a unit is in seconds; a value column without one takes
 * opts.default_unit, or else stays dimensionless (CP_DIM_NONE, values as
 * written). Errors name file, line and column, what was expected and what
 * was found.
 *
 *     cp_csvtrace tr;
 *     cp_csvtrace_opts o;
 *     cp_csvtrace_opts_default(&o);
 *     o.g = c.g;                                   // for columns in g
 *     if (cp_csvtrace_load("sled14.csv", &o, &tr, &err) != CP_OK) ...
 *     const cp_csvtrace_col *a1 = cp_csvtrace_find(&tr, "a1", &err);
 *     ... tr.t[i] (s), a1->v[i] (m/s², SI), i < tr.n ...
 *     cp_csvtrace_free(&tr);
 *
 * Ownership: the trace owns its arrays until cp_csvtrace_free. No state:
 * safe from any thread.
 */
#ifndef CRASHPULSE_CSVTRACE_H
#define CRASHPULSE_CSVTRACE_H

#include <stddef.h>

#include "crashpulse/status.h"
#include "crashpulse/units.h"

#define CP_CSVTRACE_NAME_MAX 128
#define CP_CSVTRACE_UNIT_MAX 32
#define CP_CSVTRACE_MAX_COLS 256
#define CP_CSVTRACE_MAX_BYTES (256u << 20) /* default limit of a file's size */

typedef struct cp_csvtrace_col {
    char name[CP_CSVTRACE_NAME_MAX]; /* header text before the unit, trimmed */
    char unit[CP_CSVTRACE_UNIT_MAX]; /* as written (or the default unit), "" none */
    cp_dim dim;                      /* dimension of the unit */
    double si_factor;                /* value_si = value_as_written * si_factor */
    double *v;                       /* n values in SI; NaN where missing */
} cp_csvtrace_col;

typedef struct cp_csvtrace {
    char source[1024];      /* the path (or name) read */
    size_t n;               /* rows */
    double *t;              /* n times, s */
    cp_csvtrace_col time;   /* the time column's name and unit (v is NULL) */
    size_t ncols;           /* value columns, after time */
    cp_csvtrace_col *cols;
    char sep;               /* ',', ';' or '\t' */
} cp_csvtrace;

typedef struct cp_csvtrace_opts {
    double g;                 /* for values in g (default 9.80665 m/s²) */
    const char *default_unit; /* unit of value columns without one; NULL: none */
    size_t max_bytes;         /* larger files are refused (default CP_CSVTRACE_MAX_BYTES) */
} cp_csvtrace_opts;

void cp_csvtrace_opts_default(cp_csvtrace_opts *o);

/* Read the file at path (o NULL: defaults) into *out. On failure *out is
 * empty (cp_csvtrace_free is still allowed). */
cp_status cp_csvtrace_load(const char *path, const cp_csvtrace_opts *o, cp_csvtrace *out,
                           cp_error *err);
/* The same from text of len bytes; source names it in messages. */
cp_status cp_csvtrace_parse(const char *text, size_t len, const char *source,
                            const cp_csvtrace_opts *o, cp_csvtrace *out, cp_error *err);

/* The value column named name (its header name without the unit, exact
 * match), or numbered name ("1" is the first column after time). NULL with
 * CP_ERR_INPUT listing the columns when there is none. */
const cp_csvtrace_col *cp_csvtrace_find(const cp_csvtrace *t, const char *name, cp_error *err);

void cp_csvtrace_free(cp_csvtrace *t);

#endif
