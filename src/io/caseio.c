/* caseio.c — case files (INI, read with libinih), scenarios and
 * command-line overrides (see caseio.h; every key is in the README).
 *
 * Loading happens in two steps so that every value is parsed with the case's
 * final g, wherever g is set (top of the file, a scenario, the command line):
 *   1. read: the file is split into assignments (key, text, file:line), one
 *      list for the base case and one per [scenario NAME]; keys and sections
 *      are checked here, so unknown ones are reported with their line.
 *   2. build: each case starts from the defaults, takes every "g" first, then
 *      every other assignment in order (base, scenario, command line), each
 *      parsed with its unit. A weight becomes a mass with that g.
 *
 * Scenarios and measured values: a scenario changes the physics of the base
 * test, so the base's [experiment], [paper], [linear] and [momentum] values
 * (measurements of that test, published results for it and targets derived
 * from it) do not carry over to a scenario unless it says
 * `inherit = experiment, paper, ...`. Everything else is inherited.
 *
 * Line numbers: Debian's libinih calls the handler without a line number, so
 * the reader given to ini_parse_stream counts lines itself; the handler runs
 * right after the reader returned its line. The reader also reads section
 * headers itself, so that an empty or unknown section is still seen.
 */
#include "crashpulse/grow.h"
#include "crashpulse/caseio.h"

#include <ctype.h>
#include <ini.h>
#include <limits.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "crashpulse/fileio.h"
#include "crashpulse/uncparse.h"
#include "crashpulse/units.h"

/* ---- the keys ------------------------------------------------------------ */

/* Longest value a --set may give: the largest text field (case.notes). */
#define CIO_SET_VALUE_MAX (CP_NOTES_MAX - 1)

typedef enum cio_kind {
    CIO_G,       /* gravity: an acceleration, "1 g" is standard gravity */
    CIO_NAME,    /* case name (base only) */
    CIO_STR,     /* char array of size `size` */
    CIO_NUM,     /* double of dimension dim */
    CIO_OPT,     /* cp_opt of dimension dim */
    CIO_OPT_IN_G,/* cp_opt holding an acceleration in units of the case's g */
    CIO_MASS,    /* vehicle mass: a mass or a weight */
    CIO_WEIGHT,  /* vehicle mass given as a weight only */
    CIO_LONG,    /* long integer */
    CIO_INTEGRATOR,
    CIO_PUBNOTE, /* [paper] KEY.note: explanation of a difference (name = KEY.note) */
    CIO_UNC,     /* [uncertainty] KEY = distribution: one entry for every KEY, the
                  * assignment's value is "KEY<TAB>TEXT" (uncparse.h reads them) */
    CIO_PATH,    /* a file path (char array of `size`): relative to the case file */
    CIO_BOOL     /* int: yes/no, true/false, 1/0 */
} cio_kind;

typedef struct cio_key {
    const char *section; /* "" for the top level */
    const char *name;
    cio_kind kind;
    cp_dim dim;
    size_t off;  /* offset of the field in cp_case */
    size_t size; /* CIO_STR: size of the array */
} cio_key;

#define OFF(m) offsetof(cp_case, m)
#define SZ(m) sizeof(((cp_case *)0)->m)
#define VEHICLE_KEYS(sec, v)                                                       \
    {sec, "name", CIO_STR, CP_DIM_NONE, OFF(v.name), SZ(v.name)},                  \
    {sec, "mass", CIO_MASS, CP_DIM_MASS, OFF(v.mass), 0},                          \
    {sec, "weight", CIO_WEIGHT, CP_DIM_FORCE, OFF(v.mass), 0},                     \
    {sec, "speed", CIO_NUM, CP_DIM_SPEED, OFF(v.speed), 0},                        \
    {sec, "brake", CIO_NUM, CP_DIM_NONE, OFF(v.brake), 0}

static const cio_key cio_keys[] = {
    {"", "g", CIO_G, CP_DIM_ACCEL, OFF(g), 0},
    {"", "title", CIO_STR, CP_DIM_NONE, OFF(case_title), SZ(case_title)},
    {"case", "name", CIO_NAME, CP_DIM_NONE, OFF(name), SZ(name)},
    {"case", "title", CIO_STR, CP_DIM_NONE, OFF(title), SZ(title)},
    {"case", "notes", CIO_STR, CP_DIM_NONE, OFF(notes), SZ(notes)},
    {"case", "references", CIO_STR, CP_DIM_NONE, OFF(references), SZ(references)},
    {"report", "analyst", CIO_STR, CP_DIM_NONE, OFF(report.analyst), SZ(report.analyst)},
    {"report", "credentials", CIO_STR, CP_DIM_NONE, OFF(report.credentials), SZ(report.credentials)},
    {"report", "firm", CIO_STR, CP_DIM_NONE, OFF(report.firm), SZ(report.firm)},
    {"report", "case_number", CIO_STR, CP_DIM_NONE, OFF(report.case_number), SZ(report.case_number)},
    {"report", "client", CIO_STR, CP_DIM_NONE, OFF(report.client), SZ(report.client)},
    {"report", "date", CIO_STR, CP_DIM_NONE, OFF(report.date), SZ(report.date)},
    VEHICLE_KEYS("struck", struck),
    VEHICLE_KEYS("striking", striking),
    {"contact", "k", CIO_NUM, CP_DIM_STIFFNESS, OFF(contact.k), 0},
    {"contact", "cd", CIO_NUM, CP_DIM_DAMPING, OFF(contact.cd), 0},
    {"contact", "a", CIO_NUM, CP_DIM_NONE, OFF(contact.a), 0},
    {"contact", "b", CIO_NUM, CP_DIM_NONE, OFF(contact.b), 0},
    {"contact", "c", CIO_NUM, CP_DIM_NONE, OFF(contact.c), 0},
    {"contact", "d", CIO_NUM, CP_DIM_NONE, OFF(contact.d), 0},
    {"linear", "dt", CIO_OPT, CP_DIM_TIME, OFF(linear_dt), 0},
    {"linear", "e", CIO_OPT, CP_DIM_NONE, OFF(linear_e), 0},
    {"momentum", "dt", CIO_OPT, CP_DIM_TIME, OFF(momentum_dt), 0},
    {"momentum", "e", CIO_OPT, CP_DIM_NONE, OFF(momentum_e), 0},
    {"experiment", "v10", CIO_OPT, CP_DIM_SPEED, OFF(experiment.v10), 0},
    {"experiment", "v20", CIO_OPT, CP_DIM_SPEED, OFF(experiment.v20), 0},
    {"experiment", "dv1", CIO_OPT, CP_DIM_SPEED, OFF(experiment.dv1), 0},
    {"experiment", "dv2", CIO_OPT, CP_DIM_SPEED, OFF(experiment.dv2), 0},
    {"experiment", "dt", CIO_OPT, CP_DIM_TIME, OFF(experiment.dt), 0},
    {"experiment", "e", CIO_OPT, CP_DIM_NONE, OFF(experiment.e), 0},
    {"experiment", "pf", CIO_OPT, CP_DIM_IMPULSE, OFF(experiment.pf), 0},
    {"experiment", "trace", CIO_PATH, CP_DIM_NONE, OFF(experiment.trace), SZ(experiment.trace)},
    {"experiment", "struck.channel", CIO_STR, CP_DIM_NONE, OFF(experiment.struck_channel),
     SZ(experiment.struck_channel)},
    {"experiment", "striking.channel", CIO_STR, CP_DIM_NONE, OFF(experiment.striking_channel),
     SZ(experiment.striking_channel)},
    {"experiment", "struck.invert", CIO_BOOL, CP_DIM_NONE, OFF(experiment.struck_invert), 0},
    {"experiment", "striking.invert", CIO_BOOL, CP_DIM_NONE, OFF(experiment.striking_invert), 0},
    {"experiment", "struck.barrier", CIO_BOOL, CP_DIM_NONE, OFF(experiment.struck_barrier), 0},
    {"experiment", "striking.barrier", CIO_BOOL, CP_DIM_NONE, OFF(experiment.striking_barrier), 0},
    {"experiment", "cfc", CIO_OPT, CP_DIM_NONE, OFF(experiment.cfc), 0},
    {"experiment", "t0", CIO_OPT, CP_DIM_TIME, OFF(experiment.t0), 0},
    {"experiment", "fit", CIO_STR, CP_DIM_NONE, OFF(experiment.fit), SZ(experiment.fit)},
    {"paper", "dt", CIO_OPT, CP_DIM_TIME, OFF(published.dt), 0},
    {"paper", "e", CIO_OPT, CP_DIM_NONE, OFF(published.e), 0},
    {"paper", "dv1", CIO_OPT, CP_DIM_SPEED, OFF(published.dv1), 0},
    {"paper", "dv2", CIO_OPT, CP_DIM_SPEED, OFF(published.dv2), 0},
    {"paper", "pf", CIO_OPT, CP_DIM_IMPULSE, OFF(published.pf), 0},
    {"paper", "impulse", CIO_OPT, CP_DIM_IMPULSE, OFF(published.impulse), 0},
    {"paper", "peak_accel1", CIO_OPT_IN_G, CP_DIM_ACCEL, OFF(published.peak_accel1_g), 0},
    {"paper", "peak_accel2", CIO_OPT_IN_G, CP_DIM_ACCEL, OFF(published.peak_accel2_g), 0},
    {"paper", "momentum_dt", CIO_OPT, CP_DIM_TIME, OFF(published.mom_dt), 0},
    {"paper", "momentum_e", CIO_OPT, CP_DIM_NONE, OFF(published.mom_e), 0},
    {"paper", "momentum_dv1", CIO_OPT, CP_DIM_SPEED, OFF(published.mom_dv1), 0},
    {"paper", "momentum_dv2", CIO_OPT, CP_DIM_SPEED, OFF(published.mom_dv2), 0},
    {"paper", "momentum_pf", CIO_OPT, CP_DIM_IMPULSE, OFF(published.mom_pf), 0},
    {"paper", "linear_b_dt_nominal", CIO_OPT, CP_DIM_TIME, OFF(published.lin_b_dt_nominal), 0},
    {"paper", "linear_b_e_nominal", CIO_OPT, CP_DIM_NONE, OFF(published.lin_b_e_nominal), 0},
#define PUBNOTE(k) {"paper", k ".note", CIO_PUBNOTE, CP_DIM_NONE, OFF(published.notes), 0}
    PUBNOTE("dt"), PUBNOTE("e"), PUBNOTE("dv1"), PUBNOTE("dv2"), PUBNOTE("pf"),
    PUBNOTE("impulse"), PUBNOTE("peak_accel1"), PUBNOTE("peak_accel2"),
    PUBNOTE("momentum_dt"), PUBNOTE("momentum_e"), PUBNOTE("momentum_dv1"),
    PUBNOTE("momentum_dv2"), PUBNOTE("momentum_pf"), PUBNOTE("linear_b_dt_nominal"),
    PUBNOTE("linear_b_e_nominal"),
#undef PUBNOTE
    {"sim", "end", CIO_NUM, CP_DIM_TIME, OFF(sim.t_end), 0},
    {"sim", "sample", CIO_NUM, CP_DIM_TIME, OFF(sim.sample), 0},
    {"sim", "rtol", CIO_NUM, CP_DIM_NONE, OFF(sim.rtol), 0},
    {"sim", "atol", CIO_NUM, CP_DIM_NONE, OFF(sim.atol), 0},
    {"sim", "max_steps", CIO_LONG, CP_DIM_NONE, OFF(sim.max_steps), 0},
    {"sim", "integrator", CIO_INTEGRATOR, CP_DIM_NONE, OFF(sim.integrator), 0},
    {"sim", "rkg_step", CIO_NUM, CP_DIM_TIME, OFF(sim.rkg_step), 0},
    {"sim", "rest_speed", CIO_NUM, CP_DIM_SPEED, OFF(sim.rest_speed), 0},
    {"uncertainty", "*", CIO_UNC, CP_DIM_NONE, OFF(uncertainty), SZ(uncertainty)},
};
#define CIO_NKEYS (sizeof cio_keys / sizeof cio_keys[0])

static const char *const cio_sections[] = {
    "case", "struck", "striking", "contact", "linear", "momentum", "experiment", "paper", "sim",
    "report", "uncertainty",
};
#define CIO_NSECTIONS (sizeof cio_sections / sizeof cio_sections[0])

/* Sections a scenario starts without unless it inherits them (see top). */
static const char *const cio_inheritable[] = {"experiment", "paper", "linear", "momentum"};
#define CIO_NINHERIT (sizeof cio_inheritable / sizeof cio_inheritable[0])

static int cio_is_mass_key(const cio_key *k)
{
    return k->kind == CIO_MASS || k->kind == CIO_WEIGHT;
}

static void cio_key_full(const cio_key *k, char *buf, size_t n)
{
    if (k->section[0])
        snprintf(buf, n, "%s.%s", k->section, k->name);
    else
        snprintf(buf, n, "%s", k->name);
}

/* ---- [uncertainty] assignments ------------------------------------------- */

/* The value of an [uncertainty] assignment, "KEY<TAB>TEXT", into out.
 * 0 when it does not fit or holds a tab. */
static int cio_unc_value(const char *key, const char *text, char *out, size_t n)
{
    if (strchr(key, '\t') || strchr(text, '\t'))
        return 0;
    int w = snprintf(out, n, "%s\t%s", key, text);
    return w > 0 && (size_t)w < n;
}

/* Length of the KEY part of such a value. */
static size_t cio_unc_keylen(const char *v)
{
    const char *t = strchr(v, '\t');
    return t ? (size_t)(t - v) : strlen(v);
}

/* The full name of an assignment's key: "struck.brake", or
 * "uncertainty.striking.speed" for an [uncertainty] one. */
static void cio_assign_key(const cio_key *k, const char *value, char *buf, size_t n)
{
    if (k->kind == CIO_UNC)
        snprintf(buf, n, "uncertainty.%.*s", (int)cio_unc_keylen(value), value);
    else if (k->section[0])
        snprintf(buf, n, "%s.%s", k->section, k->name);
    else
        snprintf(buf, n, "%s", k->name);
}

/* Put entry (a whole "LINE<TAB>KEY<TAB>TEXT\n" line) into a case's text:
 * in place of the line of the same KEY (length kl), else at the end; or,
 * with entry NULL, remove that line. Returns 0 when the text is full. */
static int cio_unc_put(char *text, size_t size, const char *key, size_t kl, const char *entry)
{
    char out[CP_UNCERTAINTY_MAX];
    size_t o = 0, el = entry ? strlen(entry) : 0;
    int placed = 0;
    for (const char *l = text; *l;) {
        const char *nl = strchr(l, '\n');
        size_t len = nl ? (size_t)(nl - l) + 1 : strlen(l);
        const char *t1 = memchr(l, '\t', len);
        const char *t2 = t1 ? memchr(t1 + 1, '\t', len - (size_t)(t1 + 1 - l)) : NULL;
        int same = t1 && t2 && (size_t)(t2 - t1 - 1) == kl && strncmp(t1 + 1, key, kl) == 0;
        const char *src = l;
        size_t sl = len;
        if (same) {
            src = entry;
            sl = placed ? 0 : el;
            placed = 1;
        }
        if (o + sl >= sizeof out || o + sl >= size)
            return 0;
        if (sl)
            memcpy(out + o, src, sl);
        o += sl;
        l += len;
    }
    if (entry && !placed) {
        if (o + el >= sizeof out || o + el >= size)
            return 0;
        memcpy(out + o, entry, el);
        o += el;
    }
    out[o] = '\0';
    memcpy(text, out, o + 1);
    return 1;
}

static const cio_key *cio_find_key(const char *section, const char *name)
{
    for (size_t i = 0; i < CIO_NKEYS; i++)
        if (cio_keys[i].kind == CIO_UNC && strcmp(section, cio_keys[i].section) == 0)
            return name[0] ? &cio_keys[i] : NULL;
    for (size_t i = 0; i < CIO_NKEYS; i++)
        if (strcmp(cio_keys[i].section, section) == 0 && strcmp(cio_keys[i].name, name) == 0)
            return &cio_keys[i];
    return NULL;
}

/* "struck.brake" or "g". */
static const cio_key *cio_find_full(const char *full)
{
    const char *dot = strchr(full, '.');
    if (!dot)
        return cio_find_key("", full);
    char sec[32];
    size_t n = (size_t)(dot - full);
    if (n >= sizeof sec)
        return NULL;
    memcpy(sec, full, n);
    sec[n] = '\0';
    if (!sec[0])
        return NULL;
    return cio_find_key(sec, dot + 1);
}

/* ---- suggestions: the closest valid name by edit distance --------------- */

typedef struct cio_suggest {
    const char *want;
    char best[64];
    size_t dist;
} cio_suggest;

static void cio_suggest_init(cio_suggest *s, const char *want)
{
    s->want = want;
    s->best[0] = '\0';
    s->dist = SIZE_MAX;
}

static void cio_suggest_offer(cio_suggest *s, const char *cand)
{
    size_t d = cp_text_distance(s->want, cand);
    if (d < s->dist) {
        s->dist = d;
        snprintf(s->best, sizeof s->best, "%s", cand);
    }
}

/* " did you mean 'x'?" when the best candidate is close enough, else "". */
static const char *cio_suggest_text(const cio_suggest *s, char *buf, size_t n)
{
    size_t len = strlen(s->best);
    size_t limit = len <= 2 ? 1 : len <= 5 ? 2 : 3;
    if (s->best[0] && s->dist <= limit)
        snprintf(buf, n, "; did you mean '%s'?", s->best);
    else
        buf[0] = '\0';
    return buf;
}

/* ---- assignments ---------------------------------------------------------- */

typedef struct cio_assign {
    const cio_key *key;
    char *value;             /* owned */
    int line;                /* > 0: file line; 0: command line */
    const char *cli;         /* the --set text when line == 0 */
    char scope[CP_NAME_MAX]; /* command line "NAME:key=value": the case it is for */
} cio_assign;

typedef struct cio_list {
    cio_assign *v;
    size_t n, cap;
} cio_list;

static void cio_list_free(cio_list *l)
{
    for (size_t i = 0; i < l->n; i++)
        free(l->v[i].value);
    free(l->v);
    memset(l, 0, sizeof *l);
}

static cp_status cio_list_add(cio_list *l, const cio_key *k, const char *value, int line,
                              const char *cli, cp_error *err)
{
    cio_assign *nv = cp_grow(l->v, &l->cap, l->n + 1, sizeof *nv);
    if (!nv)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory reading the case");
    l->v = nv;
    cio_assign *a = &l->v[l->n];
    memset(a, 0, sizeof *a);
    a->value = strdup(value);
    if (!a->value)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory reading the case");
    a->key = k;
    a->line = line;
    a->cli = cli;
    l->n++;
    return CP_OK;
}

typedef struct cio_scenario {
    char name[CP_NAME_MAX];
    int line;
    unsigned inherit; /* bit i: cio_inheritable[i] */
    int inherit_line;
    cio_list sets;
} cio_scenario;

/* ---- scenarios by name ---------------------------------------------------- */

/* An open-addressing hash of scenario names to their index, so that a file
 * of n scenarios is read in O(n): a case file may hold millions of them.
 * Written here because POSIX hsearch keeps one table per process (the
 * library keeps no global state) and glib's would be a dependency for 40
 * lines. FNV-1a hash, linear probing, at most half full. */
typedef struct cio_names {
    size_t *slot; /* index + 1, 0 = empty */
    size_t cap;   /* a power of two, or 0 */
    size_t n;
} cio_names;

/* FNV-1a of len bytes of s. */
static size_t cio_hash_n(const char *s, size_t len)
{
    uint64_t h = 1469598103934665603u;
    for (size_t i = 0; i < len; i++)
        h = (h ^ (unsigned char)s[i]) * 1099511628211u;
    return (size_t)h;
}

static size_t cio_hash(const char *s) { return cio_hash_n(s, strlen(s)); }

/* Index of name among scen[], or SIZE_MAX. */
static size_t cio_names_find(const cio_names *t, const cio_scenario *scen, const char *name)
{
    if (!t->cap)
        return SIZE_MAX;
    for (size_t i = cio_hash(name) & (t->cap - 1);; i = (i + 1) & (t->cap - 1)) {
        if (!t->slot[i])
            return SIZE_MAX;
        if (strcmp(scen[t->slot[i] - 1].name, name) == 0)
            return t->slot[i] - 1;
    }
}

/* Add scen[idx] (its name not yet in t). Returns 0, or -1 out of memory. */
static int cio_names_add(cio_names *t, const cio_scenario *scen, size_t idx)
{
    if (2 * (t->n + 1) > t->cap) {
        size_t nc = t->cap ? 2 * t->cap : 64;
        size_t *ns = calloc(nc, sizeof *ns);
        if (!ns)
            return -1;
        for (size_t k = 0; k < t->cap; k++)
            if (t->slot[k]) {
                size_t i = cio_hash(scen[t->slot[k] - 1].name) & (nc - 1);
                while (ns[i])
                    i = (i + 1) & (nc - 1);
                ns[i] = t->slot[k];
            }
        free(t->slot);
        t->slot = ns;
        t->cap = nc;
    }
    size_t i = cio_hash(scen[idx].name) & (t->cap - 1);
    while (t->slot[i])
        i = (i + 1) & (t->cap - 1);
    t->slot[i] = idx + 1;
    t->n++;
    return 0;
}

static void cio_names_free(cio_names *t)
{
    free(t->slot);
    memset(t, 0, sizeof *t);
}

/* ---- one value into a case ------------------------------------------------ */

/* What building a case remembers for the checks at its end. */
typedef struct cio_track {
    unsigned given;     /* CIO_GIVEN_* bits */
    int k_unit_line, cd_unit_line;     /* > 0 or -1 (command line) when given with a unit */
    char k_unit[32], cd_unit[32];
    const char *path;   /* the case file, for paths relative to it (NULL: none) */
} cio_track;

enum {
    CIO_GIVEN_M1 = 1u << 0, CIO_GIVEN_M2 = 1u << 1, CIO_GIVEN_V1 = 1u << 2,
    CIO_GIVEN_V2 = 1u << 3, CIO_GIVEN_K = 1u << 4, CIO_GIVEN_CD = 1u << 5
};

static int cio_is_bare_number(const char *text)
{
    double v;
    return cp_units_parse(text, CP_DIM_NONE, CP_G_STANDARD, &v, NULL) == CP_OK;
}

/* The unit part of a value with a number, for messages ("73 kN/m" -> "kN/m"). */
static void cio_unit_part(const char *text, char *buf, size_t n)
{
    const char *p = text;
    while (*p && (isdigit((unsigned char)*p) || strchr("+-.eE \t", *p)))
        p++;
    snprintf(buf, n, "%s", p);
}

/* Offset of the first byte of s that is not well-formed UTF-8 (RFC 3629:
 * no overlong forms, no surrogates, at most U+10FFFF), or -1. */
static long cio_utf8_bad(const char *s)
{
    const unsigned char *p = (const unsigned char *)s;
    for (size_t i = 0; p[i];) {
        unsigned c = p[i];
        size_t len = c < 0x80 ? 1 : (c & 0xE0) == 0xC0 ? 2 : (c & 0xF0) == 0xE0 ? 3
                                 : (c & 0xF8) == 0xF0 ? 4 : 0;
        if (len == 0 || (len == 2 && c < 0xC2) || (len == 4 && c > 0xF4))
            return (long)i;
        for (size_t k = 1; k < len; k++)
            if ((p[i + k] & 0xC0) != 0x80)
                return (long)i;
        if (len == 3) {
            unsigned c1 = p[i + 1];
            if ((c == 0xE0 && c1 < 0xA0) || (c == 0xED && c1 >= 0xA0))
                return (long)i;
        }
        if (len == 4) {
            unsigned c1 = p[i + 1];
            if ((c == 0xF0 && c1 < 0x90) || (c == 0xF4 && c1 >= 0x90))
                return (long)i;
        }
        i += len;
    }
    return -1;
}

static cp_status cio_set_string(char *dst, size_t size, const char *value, cp_error *err)
{
    /* text goes into reports and JSON, which are UTF-8 */
    long bad = cio_utf8_bad(value);
    if (bad >= 0)
        return cp_error_set(err, CP_ERR_INPUT,
                            "expected UTF-8 text, found the byte 0x%02X at character %ld (save "
                            "the file as UTF-8)",
                            (unsigned)(unsigned char)value[bad], bad + 1);
    size_t n = strlen(value);
    if (n >= size)
        return cp_error_set(err, CP_ERR_INPUT,
                            "text too long (%zu characters, at most %zu): nothing was cut, "
                            "shorten it", n, size - 1);
    memcpy(dst, value, n + 1);
    return CP_OK;
}

static int cio_name_ok(const char *s)
{
    if (!*s)
        return 0;
    for (; *s; s++)
        if (!isalnum((unsigned char)*s) && !strchr("_-.+", *s))
            return 0;
    return 1;
}

/* Parse value for key k into case c (with the case's current g); messages
 * say what was expected and found, the caller adds where. */
static cp_status cio_set(cp_case *c, const cio_key *k, const char *value, cio_track *t,
                         int line, cp_error *err)
{
    char *field = (char *)c + k->off;
    double v = 0.0;
    cp_status st;
    switch (k->kind) {
    case CIO_G:
        /* "1 g" means standard gravity here, not the case's own g. */
        if ((st = cp_units_parse(value, CP_DIM_ACCEL, CP_G_STANDARD, &v, err)) != CP_OK)
            return st;
        c->g = v;
        return CP_OK;
    case CIO_NAME:
        if (!cio_name_ok(value))
            return cp_error_set(err, CP_ERR_INPUT,
                                "expected a name of letters, digits and _ - . +, found \"%s\"",
                                value);
        return cio_set_string(field, k->size, value, err);
    case CIO_STR:
        return cio_set_string(field, k->size, value, err);
    case CIO_PATH: {
        /* a path written in a case file is relative to that file */
        const char *slash = t && t->path && line > 0 && value[0] != '/' ? strrchr(t->path, '/')
                                                                          : NULL;
        if (!value[0])
            return cio_set_string(field, k->size, value, err);
        if (!slash)
            return cio_set_string(field, k->size, value, err);
        int w = snprintf(field, k->size, "%.*s/%s", (int)(slash - t->path), t->path, value);
        if (w < 0 || (size_t)w >= k->size)
            return cp_error_set(err, CP_ERR_INPUT, "path too long (at most %zu bytes)",
                                k->size - 1);
        /* an existing file by its canonical name, so that reports show
         * where it is without the "dir/../" of the join; a missing one
         * stays as joined and is reported when it is read */
        char canon[PATH_MAX];
        if (realpath(field, canon) && strlen(canon) < k->size)
            memcpy(field, canon, strlen(canon) + 1);
        return CP_OK;
    }
    case CIO_BOOL: {
        static const char *const yes[] = {"yes", "true", "1", "on"};
        static const char *const no[] = {"no", "false", "0", "off"};
        int b = -1;
        for (size_t i = 0; i < 4; i++) {
            if (strcmp(value, yes[i]) == 0)
                b = 1;
            if (strcmp(value, no[i]) == 0)
                b = 0;
        }
        if (b < 0)
            return cp_error_set(err, CP_ERR_INPUT, "expected yes or no, found \"%s\"", value);
        memcpy(field, &b, sizeof b);
        break;
    }
    case CIO_NUM:
        if ((st = cp_units_parse(value, k->dim, c->g, &v, err)) != CP_OK)
            return st;
        memcpy(field, &v, sizeof v);
        break;
    case CIO_OPT:
    case CIO_OPT_IN_G: {
        if ((st = cp_units_parse(value, k->dim, c->g, &v, err)) != CP_OK)
            return st;
        cp_opt o = {1, k->kind == CIO_OPT_IN_G ? v / c->g : v};
        memcpy(field, &o, sizeof o);
        break;
    }
    case CIO_MASS:
        if ((st = cp_units_parse(value, CP_DIM_MASS, c->g, &v, err)) != CP_OK)
            return st;
        memcpy(field, &v, sizeof v);
        break;
    case CIO_WEIGHT:
        if ((st = cp_units_parse(value, CP_DIM_FORCE, c->g, &v, err)) != CP_OK)
            return cp_error_prefix(err, "a weight: ");
        if (!(c->g > 0.0 && c->g <= 100.0))
            return cp_error_set(err, CP_ERR_INPUT,
                                "a weight needs a gravity g in (0, 100] m/s^2, found %g", c->g);
        v /= c->g; /* m = W / g */
        memcpy(field, &v, sizeof v);
        if (cio_is_bare_number(value) && c->n_input_warnings < CP_INPUT_WARN_N) {
            char full[64];
            cio_key_full(k, full, sizeof full);
            snprintf(c->input_warnings[c->n_input_warnings++], CP_INPUT_WARN_MAX,
                     "%s = %s has no unit and was read as %s N, a mass of %.4g kg "
                     "(%.4g lb); write the unit (lbf, N, kN) to be sure.",
                     full, value, value, v, v / 0.45359237);
        }
        break;
    case CIO_LONG: {
        if ((st = cp_units_parse(value, CP_DIM_NONE, c->g, &v, err)) != CP_OK)
            return st;
        if (!(v >= 1.0 && v <= 1e9) || v != (double)(long)v)
            return cp_error_set(err, CP_ERR_INPUT,
                                "expected a whole number in [1, 1e9], found \"%s\"", value);
        long l = (long)v;
        memcpy(field, &l, sizeof l);
        break;
    }
    case CIO_PUBNOTE: {
        /* replace the key's line of published.notes */
        char key[64];
        snprintf(key, sizeof key, "%.*s", (int)(strlen(k->name) - 5), k->name);
        char *notes = c->published.notes;
        char rest[CP_NOTES_MAX] = "";
        size_t kl = strlen(key), o = 0;
        for (const char *l = notes; *l;) {
            const char *end = strchr(l, '\n');
            size_t len = end ? (size_t)(end - l) + 1 : strlen(l);
            if (!(strncmp(l, key, kl) == 0 && l[kl] == '\t') && o + len < sizeof rest) {
                memcpy(rest + o, l, len);
                o += len;
            }
            l += len;
        }
        rest[o] = '\0';
        if (strchr(value, '\t'))
            return cp_error_set(err, CP_ERR_INPUT, "expected text without tabs");
        /* one line per key: continuation lines join with a space */
        char text[CP_NOTES_MAX];
        snprintf(text, sizeof text, "%s", value);
        for (char *q = text; *q; q++)
            if (*q == '\n')
                *q = ' ';
        int w = snprintf(notes, CP_NOTES_MAX, "%s%s\t%s\n", rest, key, text);
        if (w < 0 || (size_t)w >= CP_NOTES_MAX)
            return cp_error_set(err, CP_ERR_INPUT,
                                "the [paper] notes together exceed %d characters",
                                CP_NOTES_MAX - 1);
        break;
    }
    case CIO_UNC: {
        size_t kl = cio_unc_keylen(value);
        const char *text = value[kl] ? value + kl + 1 : "";
        char entry[1400];
        int w = snprintf(entry, sizeof entry, "%d\t%.*s\t%s\n", line > 0 ? line : 0, (int)kl,
                         value, text);
        if (w < 0 || (size_t)w >= sizeof entry)
            return cp_error_set(err, CP_ERR_INPUT, "distribution text too long");
        if (!cio_unc_put(c->uncertainty, sizeof c->uncertainty, value, kl, entry))
            return cp_error_set(err, CP_ERR_INPUT,
                                "the [uncertainty] entries of a case exceed %d characters",
                                CP_UNCERTAINTY_MAX - 1);
        break;
    }
    case CIO_INTEGRATOR: {
        cp_integrator in;
        if (strcmp(value, "arkode") == 0)
            in = CP_INTEGRATOR_ARKODE;
        else if (strcmp(value, "rkg") == 0)
            in = CP_INTEGRATOR_RKG;
        else
            return cp_error_set(err, CP_ERR_INPUT, "expected arkode or rkg, found \"%s\"",
                                value);
        memcpy(field, &in, sizeof in);
        break;
    }
    }
    if (t) {
        if (k->off == OFF(struck.mass))
            t->given |= CIO_GIVEN_M1;
        else if (k->off == OFF(striking.mass))
            t->given |= CIO_GIVEN_M2;
        else if (k->off == OFF(struck.speed))
            t->given |= CIO_GIVEN_V1;
        else if (k->off == OFF(striking.speed))
            t->given |= CIO_GIVEN_V2;
        else if (k->off == OFF(contact.k) || k->off == OFF(contact.cd)) {
            int is_k = k->off == OFF(contact.k);
            t->given |= is_k ? CIO_GIVEN_K : CIO_GIVEN_CD;
            int *ul = is_k ? &t->k_unit_line : &t->cd_unit_line;
            char *u = is_k ? t->k_unit : t->cd_unit;
            if (cio_is_bare_number(value)) {
                *ul = 0;
            } else {
                *ul = line > 0 ? line : -1;
                cio_unit_part(value, u, sizeof t->k_unit);
            }
        }
    }
    return CP_OK;
}

cp_status cp_case_set(cp_case *c, const char *key, const char *value, cp_error *err)
{
    const cio_key *k = cio_find_full(key);
    if (!k) {
        cio_suggest s;
        cio_suggest_init(&s, key);
        char full[64], hint[96];
        for (size_t i = 0; i < CIO_NKEYS; i++) {
            cio_key_full(&cio_keys[i], full, sizeof full);
            cio_suggest_offer(&s, full);
        }
        return cp_error_set(err, CP_ERR_INPUT, "%s: unknown key%s", key,
                            cio_suggest_text(&s, hint, sizeof hint));
    }
    cp_status st = cio_set(c, k, value, NULL, 0, err);
    if (st != CP_OK)
        return cp_error_prefix(err, "%s: ", key);
    return CP_OK;
}

/* ---- reading the file ------------------------------------------------------ */

typedef struct cio_reader {
    const char *path;
    const char *buf;
    size_t len, pos;
    int lineno;
    int continuation; /* the current line continues the previous value */
    int cont_ok;      /* the previous line set title or notes */

    /* Where the lines go: the base list, or scenario[cur_scen]. */
    char section[CP_NAME_MAX + 16]; /* "" top level, "struck", ..., or "scenario" */
    int in_scenario;
    size_t cur_scen;
    int section_line;

    cio_list base;
    cio_scenario *scen;
    size_t n_scen, cap_scen;
    cio_names names; /* the scenarios by name */
    int base_name_line;

    cp_status st;
    int err_line;
    cp_error *err;
} cio_reader;

static int cio_fail(cio_reader *r, cp_status st, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Record the first error (at the current line) and stop the parse. */
static int cio_fail(cio_reader *r, cp_status st, const char *fmt, ...)
{
    if (r->st != CP_OK)
        return 0;
    char msg[CP_ERROR_MSG_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    r->st = st;
    r->err_line = r->lineno;
    cp_error_set(r->err, st, "%s:%d: %s", r->path, r->lineno, msg);
    return 0;
}

static void cio_trim(char *s)
{
    size_t n = strlen(s);
    while (n > 0 && isspace((unsigned char)s[n - 1]))
        s[--n] = '\0';
    size_t i = 0;
    while (isspace((unsigned char)s[i]))
        i++;
    if (i)
        memmove(s, s + i, n - i + 1);
}

/* A "[...]" line: check the section and make it current. */
static int cio_section_line(cio_reader *r, const char *line)
{
    const char *close = strchr(line, ']');
    if (!close)
        return cio_fail(r, CP_ERR_INPUT, "malformed section header \"%s\": expected ']'", line);
    for (const char *p = close + 1; *p; p++) {
        if (*p == ';' || *p == '#')
            break;
        if (!isspace((unsigned char)*p))
            return cio_fail(r, CP_ERR_INPUT, "unexpected text after the section header \"%s\"",
                            line);
    }
    char name[CP_NAME_MAX + 32];
    size_t n = (size_t)(close - line - 1);
    if (n >= sizeof name)
        return cio_fail(r, CP_ERR_INPUT, "section name too long");
    memcpy(name, line + 1, n);
    name[n] = '\0';
    cio_trim(name);
    r->section_line = r->lineno;
    r->cont_ok = 0;

    if (strncmp(name, "scenario", 8) == 0 && (name[8] == '\0' || isspace((unsigned char)name[8]))) {
        char *sn = name + 8;
        cio_trim(sn);
        if (!*sn)
            return cio_fail(r, CP_ERR_INPUT,
                            "[scenario] needs a name: write [scenario NAME]");
        if (!cio_name_ok(sn))
            return cio_fail(r, CP_ERR_INPUT,
                            "scenario name \"%s\": expected letters, digits and _ - . + only",
                            sn);
        if (strlen(sn) >= CP_NAME_MAX)
            return cio_fail(r, CP_ERR_INPUT, "scenario name \"%s\" is longer than %d bytes",
                            sn, CP_NAME_MAX - 1);
        size_t dup = cio_names_find(&r->names, r->scen, sn);
        if (dup != SIZE_MAX)
            return cio_fail(r, CP_ERR_INPUT,
                            "duplicate scenario '%s' (first defined at line %d)", sn,
                            r->scen[dup].line);
        cio_scenario *ns = cp_grow(r->scen, &r->cap_scen, r->n_scen + 1, sizeof *ns);
        if (!ns)
            return cio_fail(r, CP_ERR_NOMEM, "out of memory");
        r->scen = ns;
        cio_scenario *s = &r->scen[r->n_scen];
        memset(s, 0, sizeof *s);
        snprintf(s->name, sizeof s->name, "%s", sn);
        s->line = r->lineno;
        if (cio_names_add(&r->names, r->scen, r->n_scen) != 0)
            return cio_fail(r, CP_ERR_NOMEM, "out of memory");
        r->cur_scen = r->n_scen++;
        r->in_scenario = 1;
        snprintf(r->section, sizeof r->section, "scenario %s", sn);
        return 1;
    }
    for (size_t i = 0; i < CIO_NSECTIONS; i++)
        if (strcmp(name, cio_sections[i]) == 0) {
            r->in_scenario = 0;
            snprintf(r->section, sizeof r->section, "%s", name);
            return 1;
        }
    cio_suggest s;
    cio_suggest_init(&s, name);
    for (size_t i = 0; i < CIO_NSECTIONS; i++)
        cio_suggest_offer(&s, cio_sections[i]);
    cio_suggest_offer(&s, "scenario");
    char hint[96];
    cio_suggest_text(&s, hint, sizeof hint);
    return cio_fail(r, CP_ERR_INPUT,
                    "unknown section [%s]%s (sections: case, struck, striking, contact, "
                    "linear, momentum, experiment, paper, sim, report, uncertainty, "
                    "scenario NAME)",
                    name, hint);
}

/* fgets-style reader over the file in memory (see the top comment). */
static char *cio_read_line(char *str, int num, void *stream)
{
    cio_reader *r = stream;
    if (r->st != CP_OK || r->pos >= r->len || num < 4)
        return NULL;
    const char *start = r->buf + r->pos;
    const char *nl = memchr(start, '\n', r->len - r->pos);
    size_t n = nl ? (size_t)(nl - start) : r->len - r->pos;
    r->pos += n + (nl ? 1 : 0);
    r->lineno++;
    r->continuation = 0;
    if (r->lineno == 1 && n >= 3 && memcmp(start, "\xEF\xBB\xBF", 3) == 0) {
        start += 3; /* UTF-8 byte order mark */
        n -= 3;
    }
    if (n + 2 > (size_t)num) {
        cio_fail(r, CP_ERR_INPUT, "line too long (%zu characters, at most %d); continue long "
                 "notes on indented lines", n, num - 3);
        return NULL;
    }
    size_t lead = 0;
    while (lead < n && (start[lead] == ' ' || start[lead] == '\t'))
        lead++;
    const char *body = start + lead;
    size_t bn = n - lead;
    while (bn > 0 && isspace((unsigned char)body[bn - 1]))
        bn--;

    if (bn == 0 || body[0] == ';' || body[0] == '#') {
        r->cont_ok = 0; /* blank lines and comments end a continued value */
        memcpy(str, "\n", 2);
        return str;
    }
    if (body[0] == '[') {
        char line[1024];
        size_t k = bn < sizeof line - 1 ? bn : sizeof line - 1;
        memcpy(line, body, k);
        line[k] = '\0';
        if (!cio_section_line(r, line))
            return NULL;
        /* inih still sees the header, so that its own state follows. */
    } else if (lead > 0 && r->cont_ok) {
        r->continuation = 1;
        memcpy(str, start, n);
        str[n] = '\n';
        str[n + 1] = '\0';
        return str;
    }
    /* Indentation means nothing else: hand inih the line without it. */
    memcpy(str, body, bn);
    str[bn] = '\n';
    str[bn + 1] = '\0';
    return str;
}

static const char *cio_scenario_keys[] = {"title", "notes", "inherit"};

/* Unknown key: the message with the closest valid key of where it was. */
static int cio_unknown_key(cio_reader *r, const char *name)
{
    cio_suggest s;
    cio_suggest_init(&s, name);
    char full[64], hint[96];
    if (r->in_scenario) {
        for (size_t i = 0; i < sizeof cio_scenario_keys / sizeof cio_scenario_keys[0]; i++)
            cio_suggest_offer(&s, cio_scenario_keys[i]);
        for (size_t i = 0; i < CIO_NKEYS; i++) {
            if (strcmp(cio_keys[i].section, "case") == 0)
                continue;
            cio_key_full(&cio_keys[i], full, sizeof full);
            cio_suggest_offer(&s, full);
        }
        return cio_fail(r, CP_ERR_INPUT,
                        "[%s] %s: unknown key%s (a scenario takes title, notes, inherit and "
                        "overrides written section.key, e.g. struck.brake)",
                        r->section, name, cio_suggest_text(&s, hint, sizeof hint));
    }
    if (!r->section[0]) {
        const char *home = NULL;
        for (size_t i = 0; i < CIO_NKEYS; i++)
            if (strcmp(cio_keys[i].name, name) == 0 && cio_keys[i].section[0]) {
                home = cio_keys[i].section;
                break;
            }
        if (home)
            return cio_fail(r, CP_ERR_INPUT,
                            "%s: key outside any section; it belongs under [%s]", name, home);
        for (size_t i = 0; i < CIO_NKEYS; i++)
            if (!cio_keys[i].section[0])
                cio_suggest_offer(&s, cio_keys[i].name);
        return cio_fail(r, CP_ERR_INPUT,
                        "%s: unknown key before the first section (only g goes there)%s", name,
                        cio_suggest_text(&s, hint, sizeof hint));
    }
    char valid[512] = "";
    for (size_t i = 0; i < CIO_NKEYS; i++)
        if (strcmp(cio_keys[i].section, r->section) == 0) {
            cio_suggest_offer(&s, cio_keys[i].name);
            size_t l = strlen(valid);
            snprintf(valid + l, sizeof valid - l, "%s%s", l ? ", " : "", cio_keys[i].name);
        }
    return cio_fail(r, CP_ERR_INPUT, "%s.%s: unknown key%s (keys of [%s]: %s)", r->section,
                    name, cio_suggest_text(&s, hint, sizeof hint), r->section, valid);
}

/* Strip a "#" comment that follows white space (';' is inih's own). */
static void cio_strip_hash_comment(char *v)
{
    for (char *p = v; *p; p++)
        if (*p == '#' && p > v && isspace((unsigned char)p[-1])) {
            *p = '\0';
            cio_trim(v);
            return;
        }
}

static int cio_add(cio_reader *r, cio_list *l, const cio_key *k, const char *value)
{
    /* One value per key (and one of mass or weight) per section. */
    char full[160];
    cio_assign_key(k, value, full, sizeof full);
    for (size_t i = 0; i < l->n; i++) {
        const cio_key *o = l->v[i].key;
        if (o == k && k->kind == CIO_UNC &&
            (cio_unc_keylen(value) != cio_unc_keylen(l->v[i].value) ||
             strncmp(value, l->v[i].value, cio_unc_keylen(value)) != 0))
            continue; /* another key of [uncertainty] */
        if (o == k || (cio_is_mass_key(k) && cio_is_mass_key(o) && o->off == k->off)) {
            char ofull[64];
            cio_key_full(o, ofull, sizeof ofull);
            if (o == k)
                return cio_fail(r, CP_ERR_INPUT, "%s: duplicate key (first given at line %d)",
                                full, l->v[i].line);
            return cio_fail(r, CP_ERR_INPUT,
                            "%s: the %s car's mass is already given by %s at line %d; give "
                            "one of mass or weight", full, k->section, ofull, l->v[i].line);
        }
    }
    cp_error e;
    if (cio_list_add(l, k, value, r->lineno, NULL, &e) != CP_OK)
        return cio_fail(r, e.status, "%s", e.msg);
    return 1;
}

static int cio_append(cio_reader *r, cio_list *l, const char *more)
{
    if (l->n == 0)
        return cio_fail(r, CP_ERR_INPUT, "indented line continues no value");
    cio_assign *a = &l->v[l->n - 1];
    const char *sep = a->key->off == OFF(notes) ? "\n" : " ";
    size_t n = strlen(a->value), m = strlen(more);
    char *nv = realloc(a->value, n + m + 2);
    if (!nv)
        return cio_fail(r, CP_ERR_NOMEM, "out of memory");
    memcpy(nv + n, sep, 1);
    memcpy(nv + n + 1, more, m + 1);
    a->value = nv;
    return 1;
}

static int cio_inherit(cio_reader *r, cio_scenario *s, const char *value)
{
    if (s->inherit_line)
        return cio_fail(r, CP_ERR_INPUT, "inherit: duplicate key (first given at line %d)",
                        s->inherit_line);
    s->inherit_line = r->lineno;
    char buf[256];
    snprintf(buf, sizeof buf, "%s", value);
    char *save = NULL;
    for (char *tok = strtok_r(buf, ", \t", &save); tok; tok = strtok_r(NULL, ", \t", &save)) {
        size_t i;
        for (i = 0; i < CIO_NINHERIT; i++)
            if (strcmp(tok, cio_inheritable[i]) == 0)
                break;
        if (i < CIO_NINHERIT) {
            s->inherit |= 1u << i;
            continue;
        }
        cio_suggest sg;
        cio_suggest_init(&sg, tok);
        for (i = 0; i < CIO_NINHERIT; i++)
            cio_suggest_offer(&sg, cio_inheritable[i]);
        char hint[96];
        return cio_fail(r, CP_ERR_INPUT,
                        "[%s] inherit: unknown section '%s'%s (expected a list of experiment, "
                        "paper, linear, momentum)", r->section, tok,
                        cio_suggest_text(&sg, hint, sizeof hint));
    }
    return 1;
}

static int cio_handler(void *user, const char *section, const char *name, const char *value)
{
    (void)section; /* the reader keeps its own (inih truncates long names) */
    cio_reader *r = user;
    if (r->st != CP_OK)
        return 0;
    if (!name[0])
        return cio_fail(r, CP_ERR_INPUT, "a key name is missing before '='");
    char v[1024];
    snprintf(v, sizeof v, "%s", value);

    if (r->continuation) {
        cio_list *l = r->in_scenario ? &r->scen[r->cur_scen].sets : &r->base;
        return cio_append(r, l, v);
    }
    r->cont_ok = 0;

    if (r->in_scenario) {
        cio_scenario *s = &r->scen[r->cur_scen];
        if (strcmp(name, "inherit") == 0)
            return cio_inherit(r, s, v);
        const cio_key *k;
        if (strcmp(name, "title") == 0 || strcmp(name, "notes") == 0) {
            k = cio_find_key("case", name);
            r->cont_ok = 1;
        } else {
            k = cio_find_full(name);
            if (k && strcmp(k->section, "case") == 0)
                k = NULL; /* a scenario's own title and notes are plain keys */
            if (!k)
                return cio_unknown_key(r, name);
            if (k->kind == CIO_STR || k->kind == CIO_PUBNOTE)
                r->cont_ok = 1; /* text: may go on on indented lines */
            else
                cio_strip_hash_comment(v);
            if (k->kind == CIO_UNC) {
                char uv[1100];
                if (!cio_unc_value(name + strlen("uncertainty."), v, uv, sizeof uv))
                    return cio_fail(r, CP_ERR_INPUT, "%s: expected a distribution without tabs "
                                    "of at most 1000 characters", name);
                return cio_add(r, &s->sets, k, uv);
            }
        }
        return cio_add(r, &s->sets, k, v);
    }
    const cio_key *k = cio_find_key(r->section, name);
    if (!k)
        return cio_unknown_key(r, name);
    if (k->kind == CIO_STR || k->kind == CIO_PUBNOTE)
        r->cont_ok = 1;
    else
        cio_strip_hash_comment(v);
    if (k->kind == CIO_NAME)
        r->base_name_line = r->lineno;
    if (k->kind == CIO_UNC) {
        char uv[1100];
        if (!cio_unc_value(name, v, uv, sizeof uv))
            return cio_fail(r, CP_ERR_INPUT, "uncertainty.%s: expected a distribution without "
                            "tabs of at most 1000 characters", name);
        return cio_add(r, &r->base, k, uv);
    }
    return cio_add(r, &r->base, k, v);
}

/* Text of line n of buf, for the message about a line inih rejected. */
static void cio_line_text(const char *buf, size_t len, int n, char *out, size_t size)
{
    const char *p = buf, *end = buf + len;
    for (int i = 1; i < n && p < end; i++) {
        const char *nl = memchr(p, '\n', (size_t)(end - p));
        p = nl ? nl + 1 : end;
    }
    const char *nl = memchr(p, '\n', (size_t)(end - p));
    size_t k = nl ? (size_t)(nl - p) : (size_t)(end - p);
    if (k >= size)
        k = size - 1;
    memcpy(out, p, k);
    out[k] = '\0';
    cio_trim(out);
}

/* ---- building the cases ---------------------------------------------------- */

/* Which assignments of a list a case takes. */
typedef struct cio_source {
    const cio_list *list;
    int is_base_of_scenario; /* skip [case] and non-inherited sections */
    unsigned inherit;
    const char *scope;       /* command line: take global ones and those for scope */
} cio_source;

static int cio_takes(const cio_source *src, const cio_assign *a)
{
    if (src->scope && a->scope[0] && strcmp(a->scope, src->scope) != 0)
        return 0;
    if (!src->is_base_of_scenario)
        return 1;
    if (strcmp(a->key->section, "case") == 0)
        return 0;
    for (size_t i = 0; i < CIO_NINHERIT; i++)
        if (strcmp(a->key->section, cio_inheritable[i]) == 0)
            return (src->inherit >> i) & 1u;
    return 1;
}

/* A --set argument as messages quote it: whole up to 80 bytes, else its
 * start and its length, so that a long value cannot push the message's
 * point out of the message. */
static const char *cio_set_quote(const char *s, char *buf, size_t n)
{
    size_t len = strlen(s);
    if (len <= 80)
        snprintf(buf, n, "%s", s);
    else
        snprintf(buf, n, "%.60s... (%zu characters)", s, len);
    return buf;
}

static cp_status cio_where(cp_error *err, const char *path, const cio_assign *a)
{
    char full[160];
    cio_assign_key(a->key, a->value, full, sizeof full);
    if (a->line > 0)
        return cp_error_prefix(err, "%s:%d: %s: ", path, a->line, full);
    char q[128];
    if (strlen(a->cli) <= 80) /* the quote shows the key */
        return cp_error_prefix(err, "--set '%s': ", a->cli);
    return cp_error_prefix(err, "--set '%s': %s: ", cio_set_quote(a->cli, q, sizeof q), full);
}

/* "file:line: " for a file line, "--set: " for the command line (-1). */
static void cio_where_text(char *buf, size_t n, const char *path, int line)
{
    if (line > 0)
        snprintf(buf, n, "%s:%d: ", path ? path : "case", line);
    else
        snprintf(buf, n, "--set: ");
}

/* Defaults of a case read from a file: the solver settings, standard gravity
 * and the neutral exponents a = b = c = 1, d = 0. Masses, speeds, k and cd
 * have no default and must be given. */
static void cio_file_defaults(cp_case *c)
{
    memset(c, 0, sizeof *c);
    snprintf(c->name, sizeof c->name, "base");
    c->g = CP_G_STANDARD;
    snprintf(c->struck.name, sizeof c->struck.name, "struck car");
    snprintf(c->striking.name, sizeof c->striking.name, "striking car");
    c->contact.a = c->contact.b = c->contact.c = 1.0;
    c->contact.d = 0.0;
    cp_sim_opts_default(&c->sim);
}

/* What the case holds for key k before an override: the text of the last
 * assignment taken from an earlier place, else the default value. */
static void cio_prior_text(const cp_case *c, const cio_key *k, const cio_source *src,
                           size_t s_end, size_t i_end, char *buf, size_t n)
{
    const char *last = NULL;
    const char *want = src[s_end].list->v[i_end].value;
    for (size_t s = 0; s <= s_end; s++)
        for (size_t i = 0; i < src[s].list->n && (s < s_end || i < i_end); i++) {
            const cio_assign *a = &src[s].list->v[i];
            int same = a->key == k || (cio_is_mass_key(a->key) && cio_is_mass_key(k) &&
                                       a->key->off == k->off);
            if (same && k->kind == CIO_UNC)
                same = cio_unc_keylen(a->value) == cio_unc_keylen(want) &&
                       strncmp(a->value, want, cio_unc_keylen(want)) == 0;
            if (same && cio_takes(&src[s], a))
                last = a->value;
        }
    if (last) {
        if (k->kind == CIO_UNC)
            last += cio_unc_keylen(last) + (last[cio_unc_keylen(last)] ? 1 : 0);
        snprintf(buf, n, "%s", last);
        return;
    }
    const char *field = (const char *)c + k->off;
    double v;
    switch (k->kind) {
    case CIO_STR:
    case CIO_PATH:
    case CIO_NAME: snprintf(buf, n, "default \"%s\"", field); break;
    case CIO_BOOL: {
        int b;
        memcpy(&b, field, sizeof b);
        snprintf(buf, n, "default %s", b ? "yes" : "no");
        break;
    }
    case CIO_OPT:
    case CIO_OPT_IN_G: {
        cp_opt o;
        memcpy(&o, field, sizeof o);
        if (o.set)
            snprintf(buf, n, "default %.6g", o.value);
        else
            snprintf(buf, n, "not set");
        break;
    }
    case CIO_LONG: {
        long l;
        memcpy(&l, field, sizeof l);
        snprintf(buf, n, "default %ld", l);
        break;
    }
    case CIO_INTEGRATOR: snprintf(buf, n, "default"); break;
    case CIO_PUBNOTE:
    case CIO_UNC: snprintf(buf, n, "not set"); break;
    case CIO_G: snprintf(buf, n, "default %.6g m/s^2", c->g); break;
    default:
        memcpy(&v, field, sizeof v);
        snprintf(buf, n, "default %.6g (SI)", v);
        break;
    }
}

/* Text for a report's list of overrides: whole when it fits, else cut at a
 * character boundary with "..." so that a reader sees it was shortened. */
static void cio_copy_shown(char *dst, size_t n, const char *src)
{
    size_t len = strlen(src);
    if (len < n) {
        memcpy(dst, src, len + 1);
        return;
    }
    size_t k = n - 4;
    while (k > 0 && ((unsigned char)src[k] & 0xC0) == 0x80)
        k--; /* not inside a UTF-8 sequence */
    memcpy(dst, src, k);
    memcpy(dst + k, "...", 4);
}

/* Record an override of case ci in cs (and in the case's overridden list). */
static cp_status cio_note_override(cp_caseset *cs, size_t ci, cp_case *c, const cio_key *k,
                                   const cio_assign *a, const char *replaced, cp_error *err)
{
    if (!cs)
        return CP_OK;
    /* cp_caseset keeps no capacity, so it is the one cp_grow gives for
     * n_overrides entries: none for none, else 16 doubled until it holds
     * them (so that n overrides cost O(n)). */
    size_t cap = cs->n_overrides ? 16 : 0;
    while (cap < cs->n_overrides)
        cap *= 2;
    cp_override *no = cp_grow(cs->overrides, &cap, cs->n_overrides + 1, sizeof *no);
    if (!no)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory recording the overrides");
    cs->overrides = no;
    cp_override *o = &cs->overrides[cs->n_overrides++];
    memset(o, 0, sizeof *o);
    o->case_index = ci;
    cio_assign_key(k, a->value, o->key, sizeof o->key);
    snprintf(o->scope, sizeof o->scope, "%s", a->scope);
    if (k->kind == CIO_UNC)
        cio_copy_shown(o->value, sizeof o->value,
                       a->value + cio_unc_keylen(a->value) +
                           (a->value[cio_unc_keylen(a->value)] ? 1 : 0));
    else
        cio_copy_shown(o->value, sizeof o->value, a->value);
    cio_copy_shown(o->replaced, sizeof o->replaced, replaced);
    if (!strstr(c->overridden, o->key)) {
        size_t l = strlen(c->overridden);
        snprintf(c->overridden + l, sizeof c->overridden - l, "%s%s", l ? ", " : "", o->key);
    }
    return CP_OK;
}

static cp_status cio_build(cp_case *c, int from_file, const char *path, const cio_source *src,
                           size_t n_src, cp_caseset *cs, size_t ci, cp_error *err)
{
    cio_track t;
    memset(&t, 0, sizeof t);
    t.path = from_file ? path : NULL;
    if (from_file)
        cio_file_defaults(c);
    else
        cp_case_default(c);
    cp_status st;
    /* Pass 1: g, wherever it is set; pass 2: everything else with that g. */
    for (int pass = 0; pass < 2; pass++)
        for (size_t s = 0; s < n_src; s++) {
            /* A scenario or --set that gives a key a value makes it certain
             * there: the distribution it had from an earlier place goes. */
            for (size_t i = 0; pass == 1 && s > 0 && i < src[s].list->n; i++) {
                const cio_assign *a = &src[s].list->v[i];
                if (a->key->kind == CIO_UNC || a->key->kind == CIO_G || !cio_takes(&src[s], a))
                    continue;
                const char *names[2] = {NULL, NULL};
                char full[64], other[64];
                cio_key_full(a->key, full, sizeof full);
                names[0] = full;
                if (cio_is_mass_key(a->key)) {
                    snprintf(other, sizeof other, "%s.%s", a->key->section,
                             a->key->kind == CIO_MASS ? "weight" : "mass");
                    names[1] = other;
                }
                for (int m = 0; m < 2 && names[m]; m++)
                    cio_unc_put(c->uncertainty, sizeof c->uncertainty, names[m],
                                strlen(names[m]), NULL);
            }
            for (size_t i = 0; i < src[s].list->n; i++) {
                const cio_assign *a = &src[s].list->v[i];
                if ((a->key->kind == CIO_G) != (pass == 0) || !cio_takes(&src[s], a))
                    continue;
                char replaced[256] = "";
                if (a->line == 0)
                    cio_prior_text(c, a->key, src, s, i, replaced, sizeof replaced);
                if ((st = cio_set(c, a->key, a->value, &t, a->line, err)) != CP_OK)
                    return cio_where(err, path ? path : "", a);
                if (a->line == 0 &&
                    (st = cio_note_override(cs, ci, c, a->key, a, replaced, err)) != CP_OK)
                    return st;
            }
        }
    if (from_file) {
        static const struct { unsigned bit; const char *key, *what; } need[] = {
            {CIO_GIVEN_M1, "struck.mass", "the struck car's mass (kg, lb) or weight (N, kN, lbf)"},
            {CIO_GIVEN_M2, "striking.mass", "the striking car's mass (kg, lb) or weight (N, kN, lbf)"},
            {CIO_GIVEN_V1, "struck.speed", "the struck car's speed at first contact"},
            {CIO_GIVEN_V2, "striking.speed", "the striking car's speed at first contact"},
            {CIO_GIVEN_K, "contact.k", "the contact stiffness k"},
            {CIO_GIVEN_CD, "contact.cd", "the contact damping coefficient cd"},
        };
        for (size_t i = 0; i < sizeof need / sizeof need[0]; i++)
            if (!(t.given & need[i].bit))
                return cp_error_set(err, CP_ERR_INPUT, "%s: %s is missing: give %s", path,
                                    need[i].key, need[i].what);
    }
    /* Units name N/m and N s/m^2: they mean what they say only for a = 1 and
     * b = c = 1; other exponents need the coefficient in SI. */
    if (t.k_unit_line != 0 && c->contact.a != 1.0) {
        char where[CP_PATH_MAX + 32];
        cio_where_text(where, sizeof where, path, t.k_unit_line);
        return cp_error_set(err, CP_ERR_INPUT,
                            "%scontact.k: the unit '%s' is a stiffness for a = 1; with a = %g "
                            "give k as a bare SI number in N/m^a", where, t.k_unit,
                            c->contact.a);
    }
    if (t.cd_unit_line != 0 && (c->contact.b != 1.0 || c->contact.c != 1.0)) {
        char where[CP_PATH_MAX + 32];
        cio_where_text(where, sizeof where, path, t.cd_unit_line);
        return cp_error_set(err, CP_ERR_INPUT,
                            "%scontact.cd: the unit '%s' is a damping coefficient for b = c = 1; "
                            "with b = %g, c = %g give cd as a bare SI number in N s^b/m^(b+c)",
                            where, t.cd_unit, c->contact.b, c->contact.c);
    }
    return CP_OK;
}

/* "[NAME:]section.key=value" from the command line. */
static cp_status cio_parse_sets(cio_list *l, const char *const *sets, size_t n, cp_error *err)
{
    for (size_t i = 0; i < n; i++) {
        const char *s0 = sets[i];
        const char *eq = s0 ? strchr(s0, '=') : NULL;
        char s[128];
        cio_set_quote(s0 ? s0 : "", s, sizeof s);
        if (!eq)
            return cp_error_set(err, CP_ERR_INPUT,
                                "--set '%s': expected section.key=value (e.g. struck.brake=0.35)",
                                s);
        char key[160];
        size_t kn = (size_t)(eq - s0);
        if (kn >= sizeof key)
            return cp_error_set(err, CP_ERR_INPUT, "--set '%s': key too long", s);
        memcpy(key, s0, kn);
        key[kn] = '\0';
        cio_trim(key);
        char scope[CP_NAME_MAX] = "";
        char *colon = strchr(key, ':');
        char *kp = key;
        if (colon) {
            *colon = '\0';
            cio_trim(key);
            if (!cio_name_ok(key) || strlen(key) >= sizeof scope)
                return cp_error_set(err, CP_ERR_INPUT,
                                    "--set '%s': expected NAME:section.key=value with a "
                                    "scenario NAME", s);
            snprintf(scope, sizeof scope, "%s", key);
            kp = colon + 1;
            cio_trim(kp);
        }
        const cio_key *k = cio_find_full(kp);
        if (k && k->kind == CIO_NAME)
            return cp_error_set(err, CP_ERR_INPUT,
                                "--set '%s': case.name can only be set in the file's [case] "
                                "section", s);
        if (!k) {
            cio_suggest sg;
            cio_suggest_init(&sg, kp);
            char full[64], hint[96];
            for (size_t j = 0; j < CIO_NKEYS; j++) {
                cio_key_full(&cio_keys[j], full, sizeof full);
                cio_suggest_offer(&sg, full);
            }
            return cp_error_set(err, CP_ERR_INPUT, "--set '%s': unknown key '%s'%s", s, kp,
                                cio_suggest_text(&sg, hint, sizeof hint));
        }
        /* The value whole, never cut: a field too small for it says so when
         * it is set, naming the key and its limit (cio_set_string). */
        size_t vn = strlen(eq + 1);
        if (vn > CIO_SET_VALUE_MAX)
            return cp_error_set(err, CP_ERR_INPUT,
                                "--set '%s': the value of %s is %zu characters long; a value "
                                "may have at most %d", s, kp, vn, CIO_SET_VALUE_MAX);
        char *value = strdup(eq + 1);
        if (!value)
            return cp_error_set(err, CP_ERR_NOMEM, "out of memory");
        cio_trim(value);
        if (k->kind == CIO_UNC) {
            char uv[1100];
            if (!cio_unc_value(kp + strlen("uncertainty."), value, uv, sizeof uv)) {
                free(value);
                return cp_error_set(err, CP_ERR_INPUT, "--set '%s': expected a distribution "
                                    "without tabs of at most 1000 characters", s);
            }
            free(value);
            if (!(value = strdup(uv)))
                return cp_error_set(err, CP_ERR_NOMEM, "out of memory");
        }
        cp_status st = cio_list_add(l, k, value, 0, s0, err);
        free(value);
        if (st != CP_OK)
            return st;
        snprintf(l->v[l->n - 1].scope, sizeof l->v[l->n - 1].scope, "%s", scope);
    }
    return CP_OK;
}

static void cio_reader_free(cio_reader *r)
{
    cio_list_free(&r->base);
    for (size_t i = 0; i < r->n_scen; i++)
        cio_list_free(&r->scen[i].sets);
    free(r->scen);
    r->scen = NULL;
    r->n_scen = 0;
    cio_names_free(&r->names);
}

/* Parse case text data[0..len) (NUL-terminated at len) named path in
 * messages; data stays the caller's. */
static cp_status cio_parse_text(cio_reader *r, const char *path, const char *data, size_t len,
                                cp_error *err)
{
    if (memchr(data, '\0', len))
        return cp_error_set(err, CP_ERR_INPUT, "%s: not a text file (contains NUL bytes)", path);
    r->path = path;
    r->buf = data;
    r->len = len;
    r->err = err;
    r->st = CP_OK;
    int rc = ini_parse_stream(cio_read_line, r, cio_handler, r);
    cp_status st = r->st;
    if (rc > 0 && (st == CP_OK || rc < r->err_line)) {
        /* A line inih could not read: no '=' or ':', or a broken header. */
        char text[160];
        cio_line_text(data, len, rc, text, sizeof text);
        st = cp_error_set(err, CP_ERR_INPUT,
                          "%s:%d: malformed line \"%s\": expected key = value, [section] or a "
                          "comment (; or #)", path, rc, text);
    } else if (rc < 0 && st == CP_OK) {
        st = cp_error_set(err, CP_ERR_NOMEM, "%s: out of memory reading the case", path);
    }
    r->buf = NULL;
    return st;
}

static cp_status cio_read(cio_reader *r, const char *path, cp_error *err)
{
    char *data = NULL;
    size_t len = 0;
    cp_status st = cp_read_file_max(path, CP_INPUT_MAX_BYTES, &data, &len, err);
    if (st != CP_OK)
        return st;
    st = cio_parse_text(r, path, data, len, err);
    free(data);
    return st;
}

static const char *cio_base_name(const cio_list *base)
{
    const char *name = "base";
    for (size_t i = 0; i < base->n; i++)
        if (base->v[i].key->kind == CIO_NAME)
            name = base->v[i].value;
    return name;
}

/* "base, s1, s2, ..." for a message: the first names up to about 400
 * bytes, then how many more there are. */
static void cio_names_text(const char *base_name, const cio_reader *r, char *buf, size_t n)
{
    int off = snprintf(buf, n, "%s", base_name);
    size_t k = 0;
    for (; k < r->n_scen && off > 0 && (size_t)off + CP_NAME_MAX + 32 < n && off < 400; k++)
        off += snprintf(buf + off, n - (size_t)off, ", %s", r->scen[k].name);
    if (k < r->n_scen && off > 0 && (size_t)off < n)
        snprintf(buf + off, n - (size_t)off, " and %zu more", r->n_scen - k);
}

cp_status cp_caseset_load(cp_caseset *out, const char *path, const char *const *sets,
                          size_t n_sets, cp_error *err)
{
    return cp_caseset_load_select(out, path, sets, n_sets, NULL, err);
}

static cp_status cio_load(cp_caseset *out, const char *path, const char *text, size_t text_len,
                          const char *const *sets, size_t n_sets, const char *select,
                          cp_caseset_check_fn check, void *user, cp_error *err);

cp_status cp_caseset_load_select(cp_caseset *out, const char *path, const char *const *sets,
                                 size_t n_sets, const char *select, cp_error *err)
{
    return cio_load(out, path, NULL, 0, sets, n_sets, select, NULL, NULL, err);
}

cp_status cp_caseset_load_check(cp_caseset *out, const char *path, const char *const *sets,
                                size_t n_sets, const char *select, cp_caseset_check_fn check,
                                void *user, cp_error *err)
{
    return cio_load(out, path, NULL, 0, sets, n_sets, select, check, user, err);
}

cp_status cp_caseset_load_text(cp_caseset *out, const char *name, const char *text, size_t len,
                               const char *const *sets, size_t n_sets, const char *select,
                               cp_error *err)
{
    return cp_caseset_load_text_check(out, name, text, len, sets, n_sets, select, NULL, NULL,
                                      err);
}

cp_status cp_caseset_load_text_check(cp_caseset *out, const char *name, const char *text,
                                     size_t len, const char *const *sets, size_t n_sets,
                                     const char *select, cp_caseset_check_fn check,
                                     void *user, cp_error *err)
{
    memset(out, 0, sizeof *out);
    if (!name || !text || text[len] != '\0')
        return cp_error_set(err, CP_ERR_INPUT, "case text: expected a name and text ending "
                                               "in a NUL byte");
    if (len > CP_INPUT_MAX_BYTES)
        return cp_error_set(err, CP_ERR_INPUT, "%s: case text of %zu bytes is larger than "
                                               "%zu MiB", name, len, CP_INPUT_MAX_BYTES >> 20);
    return cio_load(out, name, text, len, sets, n_sets, select, check, user, err);
}

/* The [sim] settings the sources give a case, from *def, into c->sim (c
 * is scratch: nothing else of it is set). */
static cp_status cio_plan_sim(cp_case *c, const cp_sim_opts *def, const char *path,
                              const cio_source *src, size_t n_src, cp_error *err)
{
    c->sim = *def;
    for (size_t s = 0; s < n_src; s++)
        for (size_t i = 0; i < src[s].list->n; i++) {
            const cio_assign *a = &src[s].list->v[i];
            if (strcmp(a->key->section, "sim") != 0 || !cio_takes(&src[s], a))
                continue;
            if (cio_set(c, a->key, a->value, NULL, a->line, err) != CP_OK)
                return cio_where(err, path ? path : "", a);
        }
    return CP_OK;
}

/* What cio_load is about to build (nb cases: the base, then every
 * scenario or only), shown to check before anything is built. */
static cp_status cio_plan(const cio_reader *r, const cio_list *cli, const char *path,
                          const char *src_name, const char *base_name, size_t nb, int all,
                          size_t only, cp_caseset_check_fn check, void *user, cp_error *err)
{
    const char **names = malloc(nb * sizeof *names);
    cp_sim_opts *sim = malloc(nb * sizeof *sim);
    cp_case *scratch = malloc(sizeof *scratch);
    cp_status st = names && sim && scratch ? CP_OK
                                           : cp_error_set(err, CP_ERR_NOMEM, "out of memory");
    cp_sim_opts def;
    if (st == CP_OK) {
        if (path)
            cio_file_defaults(scratch);
        else
            cp_case_default(scratch);
        def = scratch->sim;
        cio_source base_src[2] = {{&r->base, 0, 0, NULL}, {cli, 0, 0, base_name}};
        names[0] = base_name;
        st = cio_plan_sim(scratch, &def, path, base_src, 2, err);
        sim[0] = scratch->sim;
    }
    for (size_t j = 1; st == CP_OK && j < nb; j++) {
        const cio_scenario *sc = &r->scen[all ? j - 1 : only];
        cio_source src[3] = {{&r->base, 1, sc->inherit, NULL},
                             {&sc->sets, 0, 0, NULL},
                             {cli, 0, 0, sc->name}};
        names[j] = sc->name;
        st = cio_plan_sim(scratch, &def, path, src, 3, err);
        sim[j] = scratch->sim;
    }
    if (st == CP_OK) {
        cp_caseset_plan plan = {src_name, nb, names, sim};
        st = check(&plan, user, err);
    }
    free(names);
    free(sim);
    free(scratch);
    return st;
}

static cp_status cio_load(cp_caseset *out, const char *path, const char *text, size_t text_len,
                          const char *const *sets, size_t n_sets, const char *select,
                          cp_caseset_check_fn check, void *user, cp_error *err)
{
    memset(out, 0, sizeof *out);
    cio_list cli;
    memset(&cli, 0, sizeof cli);
    cio_reader r;
    memset(&r, 0, sizeof r);
    cp_status st = cio_parse_sets(&cli, sets, n_sets, err);
    if (st == CP_OK && path)
        st = text ? cio_parse_text(&r, path, text, text_len, err) : cio_read(&r, path, err);
    const char *src_name = path ? path : "(built-in default)";
    const char *base_name = path ? cio_base_name(&r.base) : "base";

    /* Names: unique, and every scoped --set names a case. */
    for (size_t i = 0; st == CP_OK && i < r.n_scen; i++)
        if (strcmp(r.scen[i].name, base_name) == 0)
            st = cp_error_set(err, CP_ERR_INPUT,
                              "%s:%d: scenario '%s' has the name of the base case (case.name, "
                              "line %d)", path, r.scen[i].line, base_name, r.base_name_line);
    for (size_t i = 0; st == CP_OK && i < cli.n; i++) {
        if (!cli.v[i].scope[0] || strcmp(cli.v[i].scope, base_name) == 0)
            continue;
        if (cio_names_find(&r.names, r.scen, cli.v[i].scope) == SIZE_MAX) {
            char names[512];
            cio_names_text(base_name, &r, names, sizeof names);
            char q[128];
            st = cp_error_set(err, CP_ERR_INPUT, "--set '%s': no case named '%s' in %s (cases: %s)",
                              cio_set_quote(cli.v[i].cli, q, sizeof q), cli.v[i].scope, src_name,
                              names);
        }
    }

    /* Which scenarios to build: all, or one (SIZE_MAX: the base alone). */
    int all = !select || strcmp(select, "all") == 0;
    size_t only = SIZE_MAX;
    if (st == CP_OK && !all && select[0] && strcmp(select, base_name) != 0) {
        only = cio_names_find(&r.names, r.scen, select);
        if (only == SIZE_MAX) {
            char names[512];
            cio_names_text(base_name, &r, names, sizeof names);
            st = cp_error_set(err, CP_ERR_INPUT, "%s: no scenario named '%s' (scenarios: %s, "
                              "or all)", src_name, select, names);
        }
    }
    if (st == CP_OK && all && 1 + r.n_scen > CP_CASESET_MAX_BUILT)
        st = cp_error_set(err, CP_ERR_INPUT,
                          "%s: %zu scenarios and the base case; building all of them at once "
                          "would take about %.1f GiB of memory, and at most %d are built at "
                          "once: select one with --scenario NAME, or split the file",
                          src_name, r.n_scen,
                          (double)(1 + r.n_scen) * (double)sizeof(cp_case) / (1024.0 * 1024.0 * 1024.0),
                          CP_CASESET_MAX_BUILT);
    /* the command's own limits, before any case is built */
    if (st == CP_OK && check)
        st = cio_plan(&r, &cli, path, src_name, base_name,
                      all ? 1 + r.n_scen : only == SIZE_MAX ? 1 : 2, all, only, check, user,
                      err);
    if (st == CP_OK) {
        out->n = all ? 1 + r.n_scen : only == SIZE_MAX ? 1 : 2;
        out->cases = calloc(out->n, sizeof *out->cases);
        if (!out->cases)
            st = cp_error_set(err, CP_ERR_NOMEM, "out of memory");
    }
    if (st == CP_OK) {
        cio_source base_src[2] = {{&r.base, 0, 0, NULL}, {&cli, 0, 0, base_name}};
        st = cio_build(&out->cases[0], path != NULL, path, base_src, 2, out, 0, err);
        if (st == CP_OK) {
            cp_case *c = &out->cases[0];
            snprintf(c->name, sizeof c->name, "%s", base_name);
            cp_unc_spec u;
            if ((st = cp_case_validate(c, err)) != CP_OK)
                cp_error_prefix(err, "%s: case '%s': ", src_name, c->name);
            else
                st = cp_unc_parse_case(c, src_name, &u, err);
        }
    }
    for (size_t j = 1; st == CP_OK && j < out->n; j++) {
        const cio_scenario *s = &r.scen[all ? j - 1 : only];
        cio_source src[3] = {{&r.base, 1, s->inherit, NULL},
                             {&s->sets, 0, 0, NULL},
                             {&cli, 0, 0, s->name}};
        cp_case *c = &out->cases[j];
        st = cio_build(c, 1, path, src, 3, out, j, err);
        if (st == CP_OK) {
            snprintf(c->name, sizeof c->name, "%s", s->name);
            cp_unc_spec u;
            if ((st = cp_case_validate(c, err)) != CP_OK)
                cp_error_prefix(err, "%s: scenario '%s' (line %d): ", src_name, s->name, s->line);
            else if ((st = cp_unc_parse_case(c, src_name, &u, err)) != CP_OK)
                cp_error_prefix(err, "scenario '%s': ", s->name);
        }
    }
    if (st == CP_OK)
        snprintf(out->source, sizeof out->source, "%s", src_name);
    else
        cp_caseset_free(out);
    cio_list_free(&cli);
    cio_reader_free(&r);
    return st;
}

void cp_caseset_free(cp_caseset *cs)
{
    if (!cs)
        return;
    free(cs->cases);
    free(cs->overrides);
    memset(cs, 0, sizeof *cs);
}

const cp_case *cp_caseset_find(const cp_caseset *cs, const char *name)
{
    for (size_t i = 0; cs && name && i < cs->n; i++)
        if (strcmp(cs->cases[i].name, name) == 0)
            return &cs->cases[i];
    return NULL;
}

/* ---- choosing cases by name ------------------------------------------------- */

/* The names of a selection, hashed: slot[] holds index + 1 (0 empty), at
 * most half full, linear probing (as cio_names). */
typedef struct cio_sel_table {
    const char *const *names;
    size_t *slot;
    size_t mask;
    size_t probes;
} cio_sel_table;

/* Index of the len bytes at p among the names, or SIZE_MAX; with add, an
 * absent name's index is entered (idx) and SIZE_MAX returned. */
static size_t cio_sel_lookup(cio_sel_table *t, const char *p, size_t len, size_t add)
{
    for (size_t i = cio_hash_n(p, len) & t->mask;; i = (i + 1) & t->mask) {
        t->probes++;
        size_t k = t->slot[i];
        if (!k) {
            if (add != SIZE_MAX)
                t->slot[i] = add + 1;
            return SIZE_MAX;
        }
        const char *nm = t->names[k - 1];
        if (strncmp(nm, p, len) == 0 && nm[len] == '\0')
            return k - 1;
    }
}

/* "a, b, c" for a message: the first names up to about 400 bytes, then
 * how many more there are. */
static void cio_sel_names_text(const char *const *names, size_t n, char *buf, size_t size)
{
    size_t off = 0, k = 0;
    buf[0] = '\0';
    for (; k < n && off < 400 && off + CP_NAME_MAX + 32 < size; k++) {
        int w = snprintf(buf + off, size - off, "%s%s", k ? ", " : "", names[k]);
        if (w < 0)
            break;
        off += (size_t)w;
    }
    if (k < n && off + 32 < size)
        snprintf(buf + off, size - off, " and %zu more", n - k);
}

cp_status cp_case_select(const char *const *names, size_t n, const char *source,
                         const char *const *lists, size_t n_lists, size_t *sel, size_t *n_sel,
                         size_t *probes, cp_error *err)
{
    *n_sel = 0;
    if (probes)
        *probes = 0;
    if (n_lists == 0) {
        if (n == 0)
            return cp_error_set(err, CP_ERR_INPUT, "%s: no case to select", source);
        sel[0] = 0;
        *n_sel = 1;
        return CP_OK;
    }
    size_t cap = 64;
    while (cap / 2 < n) {
        if (cap > SIZE_MAX / 4 / sizeof(size_t))
            return cp_error_set(err, CP_ERR_NOMEM, "out of memory");
        cap *= 2;
    }
    cio_sel_table t = {names, calloc(cap, sizeof(size_t)), cap - 1, 0};
    unsigned char *seen = calloc(n ? n : 1, 1);
    cp_status st = CP_OK;
    if (!t.slot || !seen)
        st = cp_error_set(err, CP_ERR_NOMEM, "out of memory");
    for (size_t k = 0; st == CP_OK && k < n; k++)
        cio_sel_lookup(&t, names[k], strlen(names[k]), k);
    for (size_t l = 0; st == CP_OK && l < n_lists; l++) {
        const char *p = lists[l];
        for (;;) {
            const char *e = strchr(p, ',');
            size_t len = e ? (size_t)(e - p) : strlen(p);
            while (len > 0 && *p == ' ') {
                p++;
                len--;
            }
            while (len > 0 && p[len - 1] == ' ')
                len--;
            if (len == 3 && memcmp(p, "all", 3) == 0) {
                for (size_t k = 0; k < n; k++)
                    if (!seen[k]) {
                        seen[k] = 1;
                        sel[(*n_sel)++] = k;
                    }
            } else {
                size_t k = len ? cio_sel_lookup(&t, p, len, SIZE_MAX) : SIZE_MAX;
                if (k == SIZE_MAX) {
                    char text[512];
                    cio_sel_names_text(names, n, text, sizeof text);
                    st = cp_error_set(err, CP_ERR_INPUT,
                                      "%s: no scenario named '%.*s' (scenarios: %s, or all)",
                                      source, (int)(len > 200 ? 200 : len), p, text);
                    break;
                }
                if (!seen[k]) {
                    seen[k] = 1;
                    sel[(*n_sel)++] = k;
                }
            }
            if (!e)
                break;
            p = e + 1;
        }
    }
    if (probes)
        *probes = t.probes;
    if (st != CP_OK)
        *n_sel = 0;
    free(t.slot);
    free(seen);
    return st;
}

/* ---- canonical text of a case ----------------------------------------------- */

static int cio_canon_append(char **buf, size_t *len, size_t *cap, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

static int cio_canon_append(char **buf, size_t *len, size_t *cap, const char *fmt, ...)
{
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        int w = vsnprintf(*buf + *len, *cap - *len, fmt, ap);
        va_end(ap);
        if (w < 0)
            return -1;
        if ((size_t)w < *cap - *len) {
            *len += (size_t)w;
            return 0;
        }
        char *nb = cp_grow(*buf, cap, *len + (size_t)w + 1, 1);
        if (!nb)
            return -1;
        *buf = nb;
    }
}

cp_status cp_case_canonical(const cp_case *c, char **out, size_t *len_out, cp_error *err)
{
    size_t cap = 4096, len = 0;
    char *buf = malloc(cap);
    *out = NULL;
    *len_out = 0;
    if (!buf)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory");
    buf[0] = '\0';
    int bad = cio_canon_append(&buf, &len, &cap, "name = %s\n", c->name);
    for (size_t i = 0; i < CIO_NKEYS && !bad; i++) {
        const cio_key *k = &cio_keys[i];
        if (k->kind == CIO_NAME || k->kind == CIO_WEIGHT || k->kind == CIO_PUBNOTE)
            continue; /* the name leads; a weight is the mass; notes below */
        char full[64];
        cio_key_full(k, full, sizeof full);
        const char *field = (const char *)c + k->off;
        double v;
        cp_opt o;
        long l;
        switch (k->kind) {
        case CIO_BOOL: {
            int b;
            memcpy(&b, field, sizeof b);
            bad |= cio_canon_append(&buf, &len, &cap, "%s = %s\n", full, b ? "yes" : "no");
            break;
        }
        case CIO_PATH:
        case CIO_STR:
            /* text with its line breaks written as \n, so one key is one line */
            bad |= cio_canon_append(&buf, &len, &cap, "%s = \"", full);
            for (const char *p = field; *p && !bad; p++)
                bad |= *p == '\n'  ? cio_canon_append(&buf, &len, &cap, "\\n")
                       : *p == '\\' ? cio_canon_append(&buf, &len, &cap, "\\\\")
                                     : cio_canon_append(&buf, &len, &cap, "%c", *p);
            bad |= cio_canon_append(&buf, &len, &cap, "\"\n");
            break;
        case CIO_OPT:
        case CIO_OPT_IN_G:
            memcpy(&o, field, sizeof o);
            bad |= o.set ? cio_canon_append(&buf, &len, &cap, "%s = %.17g\n", full, o.value)
                         : cio_canon_append(&buf, &len, &cap, "%s = unset\n", full);
            break;
        case CIO_LONG:
            memcpy(&l, field, sizeof l);
            bad |= cio_canon_append(&buf, &len, &cap, "%s = %ld\n", full, l);
            break;
        case CIO_INTEGRATOR:
            bad |= cio_canon_append(&buf, &len, &cap, "%s = %s\n", full,
                                    c->sim.integrator == CP_INTEGRATOR_RKG ? "rkg" : "arkode");
            break;
        case CIO_UNC:
            /* KEY = TEXT of each entry, without the line it came from */
            for (const char *ul = c->uncertainty; *ul && !bad;) {
                const char *nl = strchr(ul, '\n');
                size_t n = nl ? (size_t)(nl - ul) : strlen(ul);
                const char *t1 = memchr(ul, '\t', n);
                const char *t2 = t1 ? memchr(t1 + 1, '\t', n - (size_t)(t1 + 1 - ul)) : NULL;
                if (t2)
                    bad |= cio_canon_append(&buf, &len, &cap, "uncertainty.%.*s = %.*s\n",
                                            (int)(t2 - t1 - 1), t1 + 1,
                                            (int)(n - (size_t)(t2 + 1 - ul)), t2 + 1);
                ul += n + (nl ? 1 : 0);
            }
            break;
        default:
            memcpy(&v, field, sizeof v);
            bad |= cio_canon_append(&buf, &len, &cap, "%s = %.17g\n", full, v);
            break;
        }
    }
    if (!bad)
        bad |= cio_canon_append(&buf, &len, &cap, "paper.notes = \"%s\"\n", c->published.notes);
    if (bad) {
        free(buf);
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory");
    }
    *out = buf;
    *len_out = len;
    return CP_OK;
}
