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

/* One command-line override as it applied to one case: the key, the text
 * given, and what it replaced there (the file's text for the key, or
 * "default ..." when the file did not set it). */
typedef struct cp_override {
    size_t case_index;       /* into cp_caseset.cases */
    char key[64];            /* "striking.speed" */
    char scope[CP_NAME_MAX]; /* "" for every case, else the NAME of NAME:key=value */
    char value[256];
    char replaced[256];
} cp_override;

typedef struct cp_caseset {
    size_t n;          /* number of cases, >= 1 */
    cp_case *cases;    /* [0] the base case, then scenarios in file order */
    char source[4096]; /* path read, or "(built-in default)" */
    cp_override *overrides; /* every override of every case, in order */
    size_t n_overrides;
} cp_caseset;

/* Load path (NULL: the built-in default case, cp_case_default) and apply the
 * overrides, each "section.key=value", to every case after the file's own
 * values. Every case is validated. On failure *out is empty and err names
 * file:line, section and key, what was expected and what was found, and
 * suggests the closest valid key for an unknown one. */
cp_status cp_caseset_load(cp_caseset *out, const char *path,
                          const char *const *sets, size_t n_sets, cp_error *err);
/* As cp_caseset_load, building only the cases select names. NULL or "all":
 * every case; CP_CASESET_BASE_ONLY (""), or the base case's name: the base
 * case alone; a scenario's name: the base case and that scenario, as
 * cases[1]. Every scenario of the file is still read and its sections and
 * keys checked, but values are parsed and validated only in the cases
 * built, so one scenario of a large file costs little more than reading it.
 * A name that is no case: CP_ERR_INPUT listing the scenarios. Loading is
 * linear in the size of the file and the number of overrides. */
#define CP_CASESET_BASE_ONLY ""
/* The most cases one load builds (the base case and its scenarios): each
 * takes some 17 KiB as a case and twice that once analysed, so that
 * 65536 stay within about 3.5 GiB. A file with more is refused before any
 * is built, unless one scenario is selected. */
#define CP_CASESET_MAX_BUILT 65536
cp_status cp_caseset_load_select(cp_caseset *out, const char *path,
                                 const char *const *sets, size_t n_sets, const char *select,
                                 cp_error *err);
/* As cp_caseset_load_select, from case text held in memory: text[len] must
 * be '\0'; name stands for the file in messages and in cs->source. For
 * tests and fuzzing; the same limits apply (CP_INPUT_MAX_BYTES). */
cp_status cp_caseset_load_text(cp_caseset *out, const char *name, const char *text, size_t len,
                               const char *const *sets, size_t n_sets, const char *select,
                               cp_error *err);
void cp_caseset_free(cp_caseset *cs);

/* What a load is about to build, shown to a check (cp_caseset_check_fn)
 * once the file is read and its names are known, before any case is
 * built: a command can refuse work beyond its budgets (README "Errors")
 * at the cost of reading the file. Only the [sim] values are parsed for
 * the plan (with the same messages as a build); every other value is
 * parsed and the whole case validated when it is built. */
typedef struct cp_caseset_plan {
    const char *source;       /* the file, or "(built-in default)" */
    size_t n;                 /* cases to build: [0] the base case, then as cases[] */
    const char *const *names; /* their names */
    const cp_sim_opts *sim;   /* their [sim] settings as they will be built */
} cp_caseset_plan;
/* CP_OK to build, or an error (with its message in err) that the load
 * returns without building anything. */
typedef cp_status (*cp_caseset_check_fn)(const cp_caseset_plan *plan, void *user,
                                         cp_error *err);
/* cp_caseset_load_select and cp_caseset_load_text with check (NULL: none)
 * called once, after reading and before building. */
cp_status cp_caseset_load_check(cp_caseset *out, const char *path, const char *const *sets,
                                size_t n_sets, const char *select, cp_caseset_check_fn check,
                                void *user, cp_error *err);
cp_status cp_caseset_load_text_check(cp_caseset *out, const char *name, const char *text,
                                     size_t len, const char *const *sets, size_t n_sets,
                                     const char *select, cp_caseset_check_fn check,
                                     void *user, cp_error *err);

/* Choose cases by name, as --scenario does: each of lists[0..n_lists) is a
 * name, several separated by commas (spaces around each ignored) or
 * "all". names[0..n) are the cases' names (unique; the first of a repeated
 * one is taken); sel (n entries) receives the indices asked for, each once,
 * at its first place, *n_sel their count. No list: the first case alone.
 * An empty or unknown name: CP_ERR_INPUT naming it, source and the names
 * there are. Time and memory linear in n and the lists' length: names are
 * found through a hash table. probes (NULL: not wanted) receives the table
 * slots looked at, each at most one comparison of names: at most a few per
 * name entered or looked up (the tests hold the table to that). */
cp_status cp_case_select(const char *const *names, size_t n, const char *source,
                         const char *const *lists, size_t n_lists, size_t *sel, size_t *n_sel,
                         size_t *probes, cp_error *err);

/* Every effective input of case c as canonical text (one "key = value"
 * line per case-file key, in a fixed order, numbers SI with 17 significant
 * digits), for a hash of the case as run. *out is malloc'd (caller frees). */
cp_status cp_case_canonical(const cp_case *c, char **out, size_t *len, cp_error *err);

/* The case named name, or NULL. */
const cp_case *cp_caseset_find(const cp_caseset *cs, const char *name);

/* Set one key ("struck.brake", "contact.k", "g", ...) of a case from text
 * with optional unit. Does not validate the whole case. */
cp_status cp_case_set(cp_case *c, const char *key, const char *value, cp_error *err);

#endif
