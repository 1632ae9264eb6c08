/* units.c — "<number> [unit]" into SI, and the factors of printed units
 * (see units.h).
 *
 * Conversion factors are exact by definition (NIST SP 811, appendix B;
 * international yard and pound agreement, 1959): lb = 0.45359237 kg,
 * ft = 0.3048 m, in = 0.0254 m, mph = 0.44704 m/s, and lbf = lb * g_n with
 * standard gravity g_n = 9.80665 m/s^2 (CGPM 1901). A pound-force is defined
 * with g_n, never with the case's g; only a weight given as the mass of a
 * vehicle (m = W/g) and accelerations in "g" use the g passed in.
 *
 * A unit is read in two steps. units_canonical brings the spelling to one
 * form (separators and powers normalised, each symbol through units_symbols,
 * which also holds the case rule), then units_find looks that form up in
 * units_table under the dimension expected. Both are tables: a new spelling
 * is a row, not a special case. A unit not found gets what to write instead
 * when it is a word for a unit or a unit crashpulse does not read
 * (units_alias: "pounds", "miles/hour", "minutes"), else the nearest unit
 * of the expected dimension suggested (units_suggest).
 *
 * Numbers are read by a strict scanner (sign, digits, one point, exponent),
 * and only the scanned characters are handed to strtod. strtod honours
 * LC_NUMERIC; crashpulse never calls setlocale, so that is the "C" locale and
 * the decimal point is '.'. A different locale is detected (strtod would stop
 * early) and reported instead of misreading the number.
 */
#include "crashpulse/units.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define UNITS_LB 0.45359237         /* kg, exact */
#define UNITS_GN 9.80665            /* m/s^2, standard gravity, exact */
#define UNITS_LBF (UNITS_LB * UNITS_GN) /* N */
#define UNITS_FT 0.3048             /* m, exact */
#define UNITS_IN 0.0254             /* m, exact */
#define UNITS_MPH 0.44704           /* m/s, exact */

#define UNITS_TEXT_MAX 64
#define UNITS_TOKENS_MAX 16

/* Units, each under its canonical spelling (see units_canonical): products
 * written with '.', powers as trailing digits, every symbol in its canonical
 * form. Within a dimension the preferred spelling of a quantity comes first:
 * suggestions for a misspelt unit go to the first of equally near entries.
 * A spelling may appear under two dimensions ("lb": a mass, and a force
 * where a weight is meant); the expected dimension picks the entry. */
typedef struct units_entry {
    const char *name;  /* canonical spelling */
    const char *shown; /* how messages and cp_units_us write it */
    cp_dim dim;
    double factor;     /* SI per unit */
    int is_g;          /* factor is the g passed in ("g" as acceleration) */
} units_entry;

static const units_entry units_table[] = {
    {"kg", "kg", CP_DIM_MASS, 1.0, 0},
    {"lb", "lb", CP_DIM_MASS, UNITS_LB, 0},
    {"lbm", "lbm", CP_DIM_MASS, UNITS_LB, 0},
    {"N", "N", CP_DIM_FORCE, 1.0, 0},
    {"kN", "kN", CP_DIM_FORCE, 1e3, 0},
    {"lbf", "lbf", CP_DIM_FORCE, UNITS_LBF, 0},
    {"lb", "lb", CP_DIM_FORCE, UNITS_LBF, 0}, /* "weight = 4100 lb" */
    {"m/s", "m/s", CP_DIM_SPEED, 1.0, 0},
    {"km/h", "km/h", CP_DIM_SPEED, 1.0 / 3.6, 0},
    {"mph", "mph", CP_DIM_SPEED, UNITS_MPH, 0},
    {"ft/s", "ft/s", CP_DIM_SPEED, UNITS_FT, 0},
    {"kph", "kph", CP_DIM_SPEED, 1.0 / 3.6, 0},
    {"kmh", "kmh", CP_DIM_SPEED, 1.0 / 3.6, 0},
    {"fps", "fps", CP_DIM_SPEED, UNITS_FT, 0},
    {"m", "m", CP_DIM_LENGTH, 1.0, 0},
    {"mm", "mm", CP_DIM_LENGTH, 1e-3, 0},
    {"cm", "cm", CP_DIM_LENGTH, 1e-2, 0},
    {"in", "in", CP_DIM_LENGTH, UNITS_IN, 0},
    {"ft", "ft", CP_DIM_LENGTH, UNITS_FT, 0},
    {"s", "s", CP_DIM_TIME, 1.0, 0},
    {"ms", "ms", CP_DIM_TIME, 1e-3, 0},
    {"m/s2", "m/s²", CP_DIM_ACCEL, 1.0, 0},
    {"ft/s2", "ft/s²", CP_DIM_ACCEL, UNITS_FT, 0},
    {"g", "g", CP_DIM_ACCEL, 0.0, 1},
    {"N/m", "N/m", CP_DIM_STIFFNESS, 1.0, 0},
    {"kN/m", "kN/m", CP_DIM_STIFFNESS, 1e3, 0},
    {"N/mm", "N/mm", CP_DIM_STIFFNESS, 1e3, 0},
    {"lb/ft", "lb/ft", CP_DIM_STIFFNESS, UNITS_LBF / UNITS_FT, 0},
    {"lbf/ft", "lbf/ft", CP_DIM_STIFFNESS, UNITS_LBF / UNITS_FT, 0},
    {"lb/in", "lb/in", CP_DIM_STIFFNESS, UNITS_LBF / UNITS_IN, 0},
    {"lbf/in", "lbf/in", CP_DIM_STIFFNESS, UNITS_LBF / UNITS_IN, 0},
    {"N.s/m2", "N·s/m²", CP_DIM_DAMPING, 1.0, 0},
    {"kN.s/m2", "kN·s/m²", CP_DIM_DAMPING, 1e3, 0},
    {"lb.s/ft2", "lb·s/ft²", CP_DIM_DAMPING, UNITS_LBF / (UNITS_FT * UNITS_FT), 0},
    {"lbf.s/ft2", "lbf·s/ft²", CP_DIM_DAMPING, UNITS_LBF / (UNITS_FT * UNITS_FT), 0},
    {"N.s", "N·s", CP_DIM_IMPULSE, 1.0, 0},
    {"kN.s", "kN·s", CP_DIM_IMPULSE, 1e3, 0},
    {"lb.s", "lb·s", CP_DIM_IMPULSE, UNITS_LBF, 0},
    {"lbf.s", "lbf·s", CP_DIM_IMPULSE, UNITS_LBF, 0},
    {"J", "J", CP_DIM_ENERGY, 1.0, 0},
    {"kJ", "kJ", CP_DIM_ENERGY, 1e3, 0},
    {"ft.lbf", "ft·lbf", CP_DIM_ENERGY, UNITS_LBF * UNITS_FT, 0},
    {"ft.lb", "ft·lb", CP_DIM_ENERGY, UNITS_LBF * UNITS_FT, 0},
};

/* Symbols written otherwise than canonically, and the case rule. A symbol
 * marked fold is US customary or informal (no SI symbol is spelt like it
 * in any case), so it is matched whatever its case; in a unit that has one,
 * the seconds may also be written "S" ("FT/S", "LB-S/FT^2"). Every other
 * symbol is matched exactly: SI symbols and prefixes are case-sensitive
 * ("mm" is not "Mm", "ms" not "Ms", "N" not "n", "kN" not "kn", the knot).
 * Symbols not listed are their own canonical form, matched exactly. */
typedef struct units_symbol {
    const char *spelling;
    const char *canonical;
    int fold;
} units_symbol;

static const units_symbol units_symbols[] = {
    {"lb", "lb", 1},
    {"lbs", "lb", 1},
    {"lbm", "lbm", 1},
    {"lbf", "lbf", 1},
    {"ft", "ft", 1},
    {"in", "in", 1},
    {"mph", "mph", 1},
    {"fps", "fps", 1},
    {"kph", "kph", 1},
    {"kmh", "kmh", 1},
    {"hr", "h", 1},
    {"sec", "s", 1},
    {"secs", "s", 1},
    {"msec", "ms", 0}, /* "Msec" would read as mega */
    {"KN", "kN", 0},   /* no unit is written KN; "kn" (knot) stays refused */
    {"G", "g", 0},     /* standard gravity: the only acceleration spelt G */
    {"gs", "g", 0},
    {"Gs", "g", 0},
    {"g's", "g", 0},
    {"G's", "g", 0},
};

#define UNITS_COUNT(a) (sizeof(a) / sizeof((a)[0]))

/* Words people write for a unit's symbols, matched whatever their case.
 * None is accepted as written (a word is not a symbol, and "pounds" could
 * be a mass or a force): they only turn a refused unit's message into
 * "write lb" (units_alias). "per" stands for '/'. */
typedef struct units_word {
    const char *word;
    const char *symbol;
} units_word;

static const units_word units_words[] = {
    {"pound", "lb"},        {"pounds", "lb"},
    {"kilogram", "kg"},     {"kilograms", "kg"},    {"kilo", "kg"},
    {"kilos", "kg"},        {"newton", "N"},        {"newtons", "N"},
    {"kilonewton", "kN"},   {"kilonewtons", "kN"},  {"meter", "m"},
    {"meters", "m"},        {"metre", "m"},         {"metres", "m"},
    {"millimeter", "mm"},   {"millimeters", "mm"},  {"millimetre", "mm"},
    {"millimetres", "mm"},  {"centimeter", "cm"},   {"centimeters", "cm"},
    {"centimetre", "cm"},   {"centimetres", "cm"},  {"inch", "in"},
    {"inches", "in"},       {"foot", "ft"},         {"feet", "ft"},
    {"second", "s"},        {"seconds", "s"},       {"millisecond", "ms"},
    {"milliseconds", "ms"}, {"hour", "h"},          {"hours", "h"},
    {"mile", "mi"},         {"miles", "mi"},        {"kilometer", "km"},
    {"kilometers", "km"},   {"kilometre", "km"},    {"kilometres", "km"},
    {"joule", "J"},         {"joules", "J"},        {"kilojoule", "kJ"},
    {"kilojoules", "kJ"},
};

/* Units crashpulse does not read, after units_words and units_canonical,
 * with what to write instead: a unit of the same quantity, and how to
 * convert to it where that is not a plain respelling. */
typedef struct units_instead {
    const char *unit; /* canonical */
    cp_dim dim;
    const char *write;
    const char *rule; /* NULL: the same quantity, spelt as written */
} units_instead;

static const units_instead units_insteads[] = {
    {"mi/h", CP_DIM_SPEED, "mph", NULL},
    {"mi.h", CP_DIM_SPEED, "mph", NULL}, /* "miles hour" */
    {"mps", CP_DIM_SPEED, "m/s", NULL},
    {"lb.force", CP_DIM_FORCE, "lbf", NULL}, /* "pounds-force" */
    {"lb.force", CP_DIM_MASS, "lbf", NULL},
    {"min", CP_DIM_TIME, "s", "1 min = 60 s"},
    {"mins", CP_DIM_TIME, "s", "1 min = 60 s"},
    {"minute", CP_DIM_TIME, "s", "1 min = 60 s"},
    {"minutes", CP_DIM_TIME, "s", "1 min = 60 s"},
    {"h", CP_DIM_TIME, "s", "1 h = 3600 s"},
    {"t", CP_DIM_MASS, "kg", "1 t = 1000 kg; a US short ton is 2000 lb"},
    {"ton", CP_DIM_MASS, "kg", "1 t = 1000 kg; a US short ton is 2000 lb"},
    {"tons", CP_DIM_MASS, "kg", "1 t = 1000 kg; a US short ton is 2000 lb"},
    {"tonne", CP_DIM_MASS, "kg", "1 t = 1000 kg"},
    {"tonnes", CP_DIM_MASS, "kg", "1 t = 1000 kg"},
    {"gram", CP_DIM_MASS, "kg", "1 kg = 1000 grams; g is the acceleration of gravity"},
    {"grams", CP_DIM_MASS, "kg", "1 kg = 1000 grams; g is the acceleration of gravity"},
};

/* Per dimension: what messages call it, its SI unit and its US customary
 * unit (canonical spellings in units_table; NULL when there is none). */
typedef struct units_dim_info {
    const char *accepts; /* cp_units_dim_str */
    const char *what;    /* a unit of this dimension found where another was expected */
    const char *si;
    const char *us;
} units_dim_info;

static const units_dim_info units_dims[] = {
    [CP_DIM_NONE] = {"a plain number without unit", "a plain number", NULL, NULL},
    [CP_DIM_MASS] = {"a mass (kg, lb) or weight (N, kN, lbf)", "a mass", "kg", "lb"},
    [CP_DIM_FORCE] = {"a force (N, kN, lbf)", "a force", "N", "lbf"},
    [CP_DIM_SPEED] = {"a speed (m/s, km/h, mph, ft/s)", "a speed", "m/s", "mph"},
    [CP_DIM_LENGTH] = {"a length (m, mm, cm, in, ft)", "a length", "m", "in"},
    [CP_DIM_TIME] = {"a time (s, ms)", "a time", "s", NULL},
    [CP_DIM_ACCEL] = {"an acceleration (m/s^2, ft/s^2, g)", "an acceleration", "m/s2", "ft/s2"},
    [CP_DIM_STIFFNESS] = {"a stiffness (N/m, kN/m, lb/ft, lbf/in)", "a stiffness", "N/m",
                          "lb/ft"},
    [CP_DIM_DAMPING] = {"a damping coefficient (N·s/m², kN·s/m², lb·s/ft²)",
                        "a damping coefficient", "N.s/m2", "lb.s/ft2"},
    [CP_DIM_IMPULSE] = {"an impulse (N·s, kN·s, lb·s)", "an impulse", "N.s", "lbf.s"},
    [CP_DIM_ENERGY] = {"an energy (J, kJ, ft·lbf)", "an energy", "J", "ft.lbf"},
};

static const units_dim_info *units_dim_info_of(cp_dim dim)
{
    unsigned d = (unsigned)dim;
    return d < UNITS_COUNT(units_dims) ? &units_dims[d] : NULL;
}

const char *cp_units_dim_str(cp_dim dim)
{
    const units_dim_info *i = units_dim_info_of(dim);
    return i ? i->accepts : "a value";
}

/* What a unit of dimension dim is called when it was not what was expected. */
static const char *units_found_str(cp_dim dim)
{
    const units_dim_info *i = units_dim_info_of(dim);
    return i ? i->what : "a value";
}

/* Spelling variants to one form: "N·s/m²", "N s/m^2", "N*s/m2" and
 * "kN-s/m^2" all become "N.s/m2" (resp. "kN.s/m2"). Returns 0 when the
 * text does not fit. */
static int units_normalise(const char *in, char *out, size_t n)
{
    size_t o = 0;
    const unsigned char *p = (const unsigned char *)in;
    while (*p) {
        char ch;
        size_t adv = 1;
        if (p[0] == 0xC2 && p[1] == 0xB7) { /* U+00B7 middle dot */
            ch = '.';
            adv = 2;
        } else if (p[0] == 0xE2 && p[1] == 0x8B && p[2] == 0x85) { /* U+22C5 dot operator */
            ch = '.';
            adv = 3;
        } else if (p[0] == 0xC2 && p[1] == 0xB2) { /* U+00B2 superscript two */
            ch = '2';
            adv = 2;
        } else if (p[0] == 0xE2 && p[1] == 0x80 && p[2] == 0x99) { /* U+2019 in "g’s" */
            ch = '\'';
            adv = 3;
        } else if (*p == '*' || *p == '-' || isspace(*p)) {
            ch = '.';
        } else if (*p == '^') {
            p++;
            continue;
        } else {
            ch = (char)*p;
        }
        p += adv;
        /* One separator at a time, none beside '/' or at either end. */
        if (ch == '.' && (o == 0 || out[o - 1] == '.' || out[o - 1] == '/'))
            continue;
        if (ch == '/' && o > 0 && out[o - 1] == '.')
            o--;
        if (o + 1 >= n)
            return 0;
        out[o++] = ch;
    }
    while (o > 0 && out[o - 1] == '.')
        o--;
    out[o] = '\0';
    return 1;
}

static int units_strcaseeq(const char *a, const char *b)
{
    for (; *a && *b; a++, b++)
        if (tolower((unsigned char)*a) != tolower((unsigned char)*b))
            return 0;
    return *a == *b;
}

/* One factor of a unit: what joins it to the previous one ('\0' for the
 * first, '.' or '/'), its symbol and its power as written (digits). */
typedef struct units_token {
    char sep;
    const char *sym;
    size_t sym_len;
    const char *pow;
    size_t pow_len;
} units_token;

/* The symbols table's canonical form of sym (exact match, else a fold
 * symbol in any case), or NULL when sym is not listed. */
static const units_symbol *units_symbol_find(const char *sym, size_t len)
{
    char s[UNITS_TEXT_MAX];
    if (len >= sizeof s)
        return NULL;
    memcpy(s, sym, len);
    s[len] = '\0';
    for (size_t i = 0; i < UNITS_COUNT(units_symbols); i++)
        if (strcmp(units_symbols[i].spelling, s) == 0)
            return &units_symbols[i];
    for (size_t i = 0; i < UNITS_COUNT(units_symbols); i++)
        if (units_symbols[i].fold && units_strcaseeq(units_symbols[i].spelling, s))
            return &units_symbols[i];
    return NULL;
}

/* A unit as written into its canonical spelling: separators and powers
 * normalised (units_normalise), each symbol through units_symbols, and a
 * repeated divisor as a power ("ft/s/s" is "ft/s2"). Returns 0 when the
 * text does not fit. */
static int units_canonical(const char *in, char *out, size_t n)
{
    char norm[UNITS_TEXT_MAX];
    if (!units_normalise(in, norm, sizeof norm))
        return 0;

    units_token tok[UNITS_TOKENS_MAX];
    size_t nt = 0;
    int any_fold = 0;
    for (const char *p = norm; *p;) {
        if (nt == UNITS_TOKENS_MAX)
            return 0;
        units_token *t = &tok[nt++];
        t->sep = '\0';
        if (*p == '.' || *p == '/')
            t->sep = *p++;
        t->sym = p;
        while (*p && *p != '.' && *p != '/' && !isdigit((unsigned char)*p))
            p++;
        t->sym_len = (size_t)(p - t->sym);
        t->pow = p;
        while (isdigit((unsigned char)*p))
            p++;
        t->pow_len = (size_t)(p - t->pow);
        const units_symbol *s = units_symbol_find(t->sym, t->sym_len);
        if (s) {
            t->sym = s->canonical;
            t->sym_len = strlen(s->canonical);
            any_fold |= s->fold;
        }
    }
    for (size_t i = 0; i < nt; i++) {
        units_token *t = &tok[i];
        if (any_fold && t->sym_len == 1 && t->sym[0] == 'S')
            t->sym = "s";
        /* "/X/X": the second divisor squares the first. */
        if (i > 0 && t->sep == '/' && tok[i - 1].sep == '/' && t->pow_len == 0 &&
            tok[i - 1].pow_len == 0 && t->sym_len == tok[i - 1].sym_len &&
            memcmp(t->sym, tok[i - 1].sym, t->sym_len) == 0) {
            tok[i - 1].pow = "2";
            tok[i - 1].pow_len = 1;
            memmove(&tok[i], &tok[i + 1], (nt - i - 1) * sizeof tok[0]);
            nt--;
            i--;
        }
    }
    size_t o = 0;
    for (size_t i = 0; i < nt; i++) {
        const units_token *t = &tok[i];
        if (o + 1 + t->sym_len + t->pow_len >= n)
            return 0;
        if (t->sep)
            out[o++] = t->sep;
        memcpy(out + o, t->sym, t->sym_len);
        o += t->sym_len;
        memcpy(out + o, t->pow, t->pow_len);
        o += t->pow_len;
    }
    out[o] = '\0';
    return 1;
}

/* Does entry e measure dim, directly or as a weight for a mass? */
static int units_entry_fits(const units_entry *e, cp_dim dim)
{
    return e->dim == dim || (dim == CP_DIM_MASS && e->dim == CP_DIM_FORCE);
}

/* The entry for unit as written: of dimension dim if the spelling has one,
 * else a weight for a mass, else of any dimension (for "found a speed").
 * NULL for an unknown unit. */
static const units_entry *units_find(const char *unit, cp_dim dim)
{
    char canon[UNITS_TEXT_MAX];
    if (!units_canonical(unit, canon, sizeof canon))
        return NULL;
    const units_entry *fits = NULL, *other = NULL;
    for (size_t i = 0; i < UNITS_COUNT(units_table); i++) {
        const units_entry *e = &units_table[i];
        if (strcmp(e->name, canon) != 0)
            continue;
        if (e->dim == dim)
            return e;
        if (!fits && units_entry_fits(e, dim))
            fits = e;
        if (!other)
            other = e;
    }
    return fits ? fits : other;
}

size_t cp_text_distance(const char *a, const char *b)
{
    size_t la = strlen(a), lb = strlen(b);
    if (la >= UNITS_TEXT_MAX || lb >= UNITS_TEXT_MAX)
        return (size_t)-1;
    /* optimal string alignment: insertions, deletions, substitutions and
     * transpositions of neighbours ("mhp" is one edit from "mph") */
    size_t d[UNITS_TEXT_MAX + 1][UNITS_TEXT_MAX + 1];
    for (size_t i = 0; i <= la; i++)
        d[i][0] = i;
    for (size_t j = 0; j <= lb; j++)
        d[0][j] = j;
    for (size_t i = 1; i <= la; i++)
        for (size_t j = 1; j <= lb; j++) {
            int ai = tolower((unsigned char)a[i - 1]), bj = tolower((unsigned char)b[j - 1]);
            size_t best = d[i - 1][j - 1] + (ai == bj ? 0 : 1);
            if (d[i - 1][j] + 1 < best)
                best = d[i - 1][j] + 1;
            if (d[i][j - 1] + 1 < best)
                best = d[i][j - 1] + 1;
            if (i > 1 && j > 1 && ai == tolower((unsigned char)b[j - 2]) &&
                tolower((unsigned char)a[i - 2]) == bj && d[i - 2][j - 2] + 1 < best)
                best = d[i - 2][j - 2] + 1;
            d[i][j] = best;
        }
    return d[la][lb];
}

/* unit with each word of units_words replaced by its symbol ("per" by
 * '/'), in canonical form, into out; returns how many words were replaced
 * (0: out is the canonical form of unit as it is), -1 when it does not
 * fit. */
static int units_rewrite_words(const char *unit, char *out, size_t n)
{
    char norm[UNITS_TEXT_MAX], text[UNITS_TEXT_MAX];
    if (!units_normalise(unit, norm, sizeof norm))
        return -1;
    size_t o = 0;
    int replaced = 0;
    char sep = '\0';
    for (const char *p = norm; *p;) {
        if (*p == '.' || *p == '/') {
            if (sep != '/')
                sep = *p;
            p++;
            continue;
        }
        const char *w = p;
        while (*p && *p != '.' && *p != '/')
            p++;
        size_t wl = (size_t)(p - w);
        char word[UNITS_TEXT_MAX];
        snprintf(word, sizeof word, "%.*s", (int)wl, w);
        if (units_strcaseeq(word, "per")) {
            sep = '/';
            replaced++;
            continue;
        }
        const char *sym = word;
        for (size_t i = 0; i < UNITS_COUNT(units_words); i++)
            if (units_strcaseeq(units_words[i].word, word)) {
                sym = units_words[i].symbol;
                replaced++;
                break;
            }
        int k = snprintf(text + o, sizeof text - o, "%s%s", o && sep ? (char[2]){sep, 0} : "",
                         sym);
        if (k < 0 || (size_t)k >= sizeof text - o)
            return -1;
        o += (size_t)k;
        sep = '\0';
    }
    text[o] = '\0';
    if (!units_canonical(text, out, n))
        return -1;
    return replaced;
}

/* What to write instead of a refused unit that is a known word or a unit
 * crashpulse does not read, when it measures dim ("write lb", "write s:
 * 1 min = 60 s"), into hint; returns 0 when unit is neither. */
static int units_alias(const char *unit, cp_dim dim, char *hint, size_t n)
{
    char canon[UNITS_TEXT_MAX];
    int replaced = units_rewrite_words(unit, canon, sizeof canon);
    if (replaced < 0)
        return 0;
    if (replaced > 0) {
        const units_entry *e = units_find(canon, dim);
        if (e && e->dim == dim) {
            snprintf(hint, n, " (write %s)", e->shown);
            return 1;
        }
    }
    for (size_t i = 0; i < UNITS_COUNT(units_insteads); i++) {
        const units_instead *u = &units_insteads[i];
        if (u->dim == dim && units_strcaseeq(u->unit, canon)) {
            if (u->rule)
                snprintf(hint, n, " (write %s: %s)", u->write, u->rule);
            else
                snprintf(hint, n, " (write %s)", u->write);
            return 1;
        }
    }
    return 0;
}

/* The accepted unit of dimension dim nearest to unit (case-folded edit
 * distance over canonical spellings, the unit taken both as written and in
 * canonical form), or NULL when none is within 2 edits and closer than the
 * unit's own length. *case_only is set when they differ only in case. */
static const units_entry *units_suggest(const char *unit, cp_dim dim, int *case_only)
{
    char forms[2][UNITS_TEXT_MAX];
    int nforms = 0;
    if (units_normalise(unit, forms[nforms], sizeof forms[0]))
        nforms++;
    if (units_canonical(unit, forms[nforms], sizeof forms[0]))
        nforms++;
    const units_entry *best = NULL;
    size_t best_d = (size_t)-1, best_len = 0;
    for (size_t i = 0; i < UNITS_COUNT(units_table); i++) {
        const units_entry *e = &units_table[i];
        /* only units of the quantity expected: "1 ton" for a mass is not
         * one letter from a newton */
        if (e->dim != dim)
            continue;
        for (int f = 0; f < nforms; f++) {
            size_t d = cp_text_distance(forms[f], e->name);
            if (d < best_d) {
                best = e;
                best_d = d;
                best_len = strlen(forms[f]);
            }
        }
    }
    *case_only = best_d == 0;
    if (!best || best_d > 2 || best_d >= best_len)
        return NULL;
    return best;
}

/* "unknown unit 'kmph' in "3 kmph" (did you mean 'km/h'?); expected a
 * speed (...)" with or without the suggestion; context is the whole text
 * given (NULL for a bare unit). */
static cp_status units_unknown(cp_error *err, const char *unit, const char *context, cp_dim dim)
{
    char in[UNITS_TEXT_MAX + 16] = "";
    if (context)
        snprintf(in, sizeof in, " in \"%s\"", context);
    char hint[UNITS_TEXT_MAX + 96] = "";
    int case_only = 0;
    const units_entry *s = units_alias(unit, dim, hint, sizeof hint)
                               ? NULL
                               : units_suggest(unit, dim, &case_only);
    if (s)
        snprintf(hint, sizeof hint, " (did you mean '%s'?%s)", s->shown,
                 case_only ? " SI symbols are case-sensitive" : "");
    return cp_error_set(err, CP_ERR_INPUT, "unknown unit '%s'%s%s; expected %s", unit, in, hint,
                        cp_units_dim_str(dim));
}

/* Factor of entry u for expected dimension dim, or 0 when u does not
 * measure dim. A weight stands for a mass through m = W/g. */
static double units_entry_factor(const units_entry *u, cp_dim dim, double g)
{
    if (u->dim == dim)
        return u->is_g ? g : u->factor;
    if (dim == CP_DIM_MASS && u->dim == CP_DIM_FORCE)
        return u->factor / g;
    return 0.0;
}

static cp_status units_wrong_dim(cp_error *err, const units_entry *u, const char *unit,
                                 cp_dim dim, const char *text)
{
    return cp_error_set(err, CP_ERR_INPUT, "expected %s, found %s %s (\"%s\")",
                        cp_units_dim_str(dim), units_found_str(u->dim), unit, text);
}

static int units_g_ok(double g)
{
    return isfinite(g) && g > 0.0;
}

cp_status cp_units_factor(const char *unit, cp_dim dim, double g, double *f, cp_error *err)
{
    if (!unit || !*unit) {
        *f = 1.0;
        return CP_OK;
    }
    const units_entry *u = units_find(unit, dim);
    if (!u)
        return units_unknown(err, unit, NULL, dim);
    if ((u->is_g || (dim == CP_DIM_MASS && u->dim == CP_DIM_FORCE)) && !units_g_ok(g))
        return cp_error_set(err, CP_ERR_INPUT, "unit '%s' needs a gravity g > 0, found %g",
                            unit, g);
    double v = units_entry_factor(u, dim, g);
    if (v == 0.0)
        return units_wrong_dim(err, u, unit, dim, unit);
    *f = v;
    return CP_OK;
}

const char *cp_units_si_name(cp_dim dim)
{
    const units_dim_info *i = units_dim_info_of(dim);
    const units_entry *e = i && i->si ? units_find(i->si, dim) : NULL;
    return e ? e->shown : "";
}

int cp_units_us(cp_dim dim, double si, double *value, const char **unit)
{
    const units_dim_info *i = units_dim_info_of(dim);
    const units_entry *e = i && i->us ? units_find(i->us, dim) : NULL;
    if (!e || e->dim != dim || e->is_g) {
        if (value)
            *value = si;
        if (unit)
            *unit = cp_units_si_name(dim);
        return 0;
    }
    if (value)
        *value = si / e->factor;
    if (unit)
        *unit = e->shown;
    return 1;
}

/* Length of the number at the start of s ([+-]digits[.digits][e[+-]digits]),
 * 0 when there is none. */
static size_t units_scan_number(const char *s)
{
    size_t i = 0, digits = 0;
    if (s[i] == '+' || s[i] == '-')
        i++;
    while (isdigit((unsigned char)s[i]))
        i++, digits++;
    if (s[i] == '.') {
        i++;
        while (isdigit((unsigned char)s[i]))
            i++, digits++;
    }
    if (digits == 0)
        return 0;
    if (s[i] == 'e' || s[i] == 'E') {
        size_t j = i + 1;
        if (s[j] == '+' || s[j] == '-')
            j++;
        if (isdigit((unsigned char)s[j])) {
            while (isdigit((unsigned char)s[j]))
                j++;
            i = j;
        }
    }
    return i;
}

static int units_starts_with_ci(const char *s, const char *word)
{
    for (; *word; s++, word++)
        if (tolower((unsigned char)*s) != *word)
            return 0;
    return 1;
}

cp_status cp_units_parse(const char *text, cp_dim dim, double g, double *si, cp_error *err)
{
    if (!text)
        text = "";
    const char *p = text;
    while (isspace((unsigned char)*p))
        p++;

    /* The number, with U+2212 (minus sign) read as '-'. */
    char num[80];
    size_t nlen = 0;
    if ((unsigned char)p[0] == 0xE2 && (unsigned char)p[1] == 0x88 &&
        (unsigned char)p[2] == 0x92) {
        num[nlen++] = '-';
        p += 3;
    }
    const char *q = p;
    if (nlen == 0 && (*q == '+' || *q == '-'))
        q++;
    if (units_starts_with_ci(q, "nan") || units_starts_with_ci(q, "inf"))
        return cp_error_set(err, CP_ERR_INPUT,
                            "expected a finite number, found \"%s\" (NaN and infinity are "
                            "not allowed)", text);
    size_t len = units_scan_number(p);
    if (len == 0)
        return cp_error_set(err, CP_ERR_INPUT, "expected a number%s%s, found \"%s\"",
                            dim == CP_DIM_NONE ? "" : " with ",
                            dim == CP_DIM_NONE ? "" : cp_units_dim_str(dim), text);
    if (nlen + len >= sizeof num)
        return cp_error_set(err, CP_ERR_INPUT, "number too long in \"%s\"", text);
    memcpy(num + nlen, p, len);
    nlen += len;
    num[nlen] = '\0';

    errno = 0;
    char *end = NULL;
    double v = strtod(num, &end);
    if (end != num + nlen)
        return cp_error_set(err, CP_ERR_INTERNAL,
                            "cannot read \"%s\": the number parser needs LC_NUMERIC \"C\"",
                            text);
    if (!isfinite(v))
        return cp_error_set(err, CP_ERR_INPUT, "number out of range in \"%s\"", text);

    /* The unit: the rest, without surrounding white space. */
    const char *u = p + len;
    while (isspace((unsigned char)*u))
        u++;
    char unit[UNITS_TEXT_MAX];
    size_t ulen = strlen(u);
    while (ulen > 0 && isspace((unsigned char)u[ulen - 1]))
        ulen--;
    if (ulen >= sizeof unit)
        return cp_error_set(err, CP_ERR_INPUT, "unexpected text after the number in \"%s\"",
                            text);
    memcpy(unit, u, ulen);
    unit[ulen] = '\0';

    double f = 1.0;
    if (ulen > 0) {
        if (dim == CP_DIM_NONE && !units_find(unit, dim))
            return cp_error_set(err, CP_ERR_INPUT,
                                "expected a plain number, found unexpected text '%s' after "
                                "the number in \"%s\"", unit, text);
        if (isdigit((unsigned char)unit[0]) || unit[0] == '.' || unit[0] == '+' ||
            unit[0] == '-')
            return cp_error_set(err, CP_ERR_INPUT,
                                "unexpected text '%s' after the number in \"%s\"", unit, text);
        const units_entry *e = units_find(unit, dim);
        if (!e) {
            /* "5 kg extra": a known unit followed by junk reads better as such. */
            char first[UNITS_TEXT_MAX];
            size_t k = strcspn(unit, " \t");
            memcpy(first, unit, k);
            first[k] = '\0';
            if (k < ulen && units_find(first, dim))
                return cp_error_set(err, CP_ERR_INPUT,
                                    "unexpected text '%s' after \"%.*s\"", unit + k + 1,
                                    (int)(u - text) + (int)k, text);
            return units_unknown(err, unit, text, dim);
        }
        if (dim == CP_DIM_NONE)
            return units_wrong_dim(err, e, unit, dim, text);
        if ((e->is_g || (dim == CP_DIM_MASS && e->dim == CP_DIM_FORCE)) && !units_g_ok(g))
            return cp_error_set(err, CP_ERR_INPUT,
                                "\"%s\" needs a gravity g > 0 to convert, found %g", text, g);
        f = units_entry_factor(e, dim, g);
        if (f == 0.0)
            return units_wrong_dim(err, e, unit, dim, text);
    }
    double r = v * f;
    if (!isfinite(r))
        return cp_error_set(err, CP_ERR_INPUT, "value out of range in \"%s\"", text);
    *si = r;
    return CP_OK;
}
