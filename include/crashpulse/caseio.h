/*
 * crashpulse/caseio.h — case files: an INI file (libinih) with a base case
 * and any number of named scenarios that override keys of it, plus
 * command-line overrides ("section.key=value"). Values may carry units
 * (units.h); bare numbers are SI. The README documents every key.
 *
 *     cp_caseset cs;
 *     const char *sets[] = {"struck.brake=0.35"};
 *     if (cp_caseset_load(&cs, "templates/brach2003.ini", sets, 1, &err) != CP_OK) ...
 *     for (size_t i = 0; i < cs.n; i++) ... cs.cases[i] ...   // [0] is the base case
 *     cp_caseset_free(&cs);
 */
#ifndef CRASHPULSE_CASEIO_H
#define CRASHPULSE_CASEIO_H

#include <stddef.h>

#include "crashpulse/case.h"
#include "crashpulse/status.h"

typedef struct cp_caseset {
    size_t n;          /* number of cases, >= 1 */
    cp_case *cases;    /* [0] the base case, then scenarios in file order */
    char source[4096]; /* path read, or "(built-in default)" */
} cp_caseset;

/* Load path (NULL: the built-in default case, cp_case_default) and apply the
 * overrides, each "section.key=value", to every case after the file's own
 * values. Every case is validated. On failure *out is empty and err names
 * file:line, section and key, what was expected and what was found, and
 * suggests the closest valid key for an unknown one. */
cp_status cp_caseset_load(cp_caseset *out, const char *path,
                          const char *const *sets, size_t n_sets, cp_error *err);
void cp_caseset_free(cp_caseset *cs);

/* The case named name, or NULL. */
const cp_case *cp_caseset_find(const cp_caseset *cs, const char *name);

/* Set one key ("struck.brake", "contact.k", "g", ...) of a case from text
 * with optional unit. Does not validate the whole case. */
cp_status cp_case_set(cp_case *c, const char *key, const char *value, cp_error *err);

#endif
