/*
 * crashpulse/uncparse.h — reading a case's [uncertainty] section
 * (README "Uncertainty"): distributions with units for input keys, the
 * sample count and the seed, into a cp_unc_spec (uncertainty.h).
 *
 * caseio keeps the section's assignments as they apply to each case, as
 * lines "LINE<TAB>KEY<TAB>VALUE\n" in cp_case.uncertainty (LINE 0 for the
 * command line); this module gives them meaning with the case's g and
 * exponents. Every function takes plain strings, so any text may be fed
 * to them (fuzzing): malformed input is an error, never a crash.
 *
 *     cp_unc_spec u;
 *     if (cp_unc_parse_case(&c, "case.ini", &u, &err) != CP_OK) ...  // file:line: ...
 *     if (u.n == 0) ... // the case has no uncertain inputs
 */
#ifndef CRASHPULSE_UNCPARSE_H
#define CRASHPULSE_UNCPARSE_H

#include "crashpulse/case.h"
#include "crashpulse/status.h"
#include "crashpulse/uncertainty.h"
#include "crashpulse/units.h"

/* One distribution, "normal(1.08 m/s, 0.05 m/s) in [1 m/s, 1.2 m/s]", for a
 * quantity of dimension dim (a lognormal's factor is a plain number), into
 * *out (prepared: cp_dist_prepare). The message says what was expected
 * and found; the caller adds where. */
cp_status cp_unc_parse_dist(const char *text, cp_dim dim, double g, cp_dist *out,
                            cp_error *err);

/* The section's lines (the format above) for case c (its g, exponents and
 * point values) into *out. path names the file in messages
 * ("path:LINE: uncertainty.KEY: ..."; "--set uncertainty.KEY: ..." for
 * line 0). Defaults: CP_UNC_DEFAULT_SAMPLES samples, seed
 * CP_UNC_DEFAULT_SEED. */
cp_status cp_unc_parse_lines(const char *lines, const char *path, const cp_case *c,
                             cp_unc_spec *out, cp_error *err);

/* cp_unc_parse_lines of c->uncertainty. */
cp_status cp_unc_parse_case(const cp_case *c, const char *path, cp_unc_spec *out,
                            cp_error *err);

/* The dimension of key k's values (a weight: CP_DIM_FORCE). */
cp_dim cp_unc_key_dim(cp_unc_key k);

/* Nonzero when case c gives at least one distribution. */
int cp_unc_case_has(const cp_case *c);

#endif
