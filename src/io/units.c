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

typedef struct units_entry {
    const char *name; /* normalised spelling (see units_normalise) */
    cp_dim dim;
    double factor;    /* SI per unit */
    int is_g;         /* factor is the g passed in ("g" as acceleration) */
} units_entry;

/* Normalised spellings: products written with '.', powers without '^'. */
static const units_entry units_table[] = {
    {"kg", CP_DIM_MASS, 1.0, 0},
    {"lb", CP_DIM_MASS, UNITS_LB, 0},
    {"lbm", CP_DIM_MASS, UNITS_LB, 0},
    {"lbs", CP_DIM_MASS, UNITS_LB, 0},
    {"N", CP_DIM_FORCE, 1.0, 0},
    {"kN", CP_DIM_FORCE, 1e3, 0},
    {"lbf", CP_DIM_FORCE, UNITS_LBF, 0},
    {"m/s", CP_DIM_SPEED, 1.0, 0},
    {"km/h", CP_DIM_SPEED, 1.0 / 3.6, 0},
    {"km/hr", CP_DIM_SPEED, 1.0 / 3.6, 0},
    {"kph", CP_DIM_SPEED, 1.0 / 3.6, 0},
    {"mph", CP_DIM_SPEED, UNITS_MPH, 0},
    {"ft/s", CP_DIM_SPEED, UNITS_FT, 0},
    {"m", CP_DIM_LENGTH, 1.0, 0},
    {"mm", CP_DIM_LENGTH, 1e-3, 0},
    {"cm", CP_DIM_LENGTH, 1e-2, 0},
    {"in", CP_DIM_LENGTH, UNITS_IN, 0},
    {"ft", CP_DIM_LENGTH, UNITS_FT, 0},
    {"s", CP_DIM_TIME, 1.0, 0},
    {"ms", CP_DIM_TIME, 1e-3, 0},
    {"m/s2", CP_DIM_ACCEL, 1.0, 0},
    {"ft/s2", CP_DIM_ACCEL, UNITS_FT, 0},
    {"g", CP_DIM_ACCEL, 0.0, 1},
    {"N/m", CP_DIM_STIFFNESS, 1.0, 0},
    {"N/mm", CP_DIM_STIFFNESS, 1e3, 0},
    {"kN/m", CP_DIM_STIFFNESS, 1e3, 0},
    {"lb/ft", CP_DIM_STIFFNESS, UNITS_LBF / UNITS_FT, 0},
    {"lbf/ft", CP_DIM_STIFFNESS, UNITS_LBF / UNITS_FT, 0},
    {"lb/in", CP_DIM_STIFFNESS, UNITS_LBF / UNITS_IN, 0},
    {"lbf/in", CP_DIM_STIFFNESS, UNITS_LBF / UNITS_IN, 0},
    {"N.s/m2", CP_DIM_DAMPING, 1.0, 0},
    {"kN.s/m2", CP_DIM_DAMPING, 1e3, 0},
    {"lb.s/ft2", CP_DIM_DAMPING, UNITS_LBF / (UNITS_FT * UNITS_FT), 0},
    {"lbf.s/ft2", CP_DIM_DAMPING, UNITS_LBF / (UNITS_FT * UNITS_FT), 0},
    {"N.s", CP_DIM_IMPULSE, 1.0, 0},
    {"kN.s", CP_DIM_IMPULSE, 1e3, 0},
    {"lb.s", CP_DIM_IMPULSE, UNITS_LBF, 0},
    {"lbf.s", CP_DIM_IMPULSE, UNITS_LBF, 0},
    {"J", CP_DIM_ENERGY, 1.0, 0},
    {"kJ", CP_DIM_ENERGY, 1e3, 0},
    {"ft.lb", CP_DIM_ENERGY, UNITS_LBF * UNITS_FT, 0},
    {"ft.lbf", CP_DIM_ENERGY, UNITS_LBF * UNITS_FT, 0},
};

const char *cp_units_dim_str(cp_dim dim)
{
    switch (dim) {
    case CP_DIM_NONE: return "a plain number without unit";
    case CP_DIM_MASS: return "a mass (kg, lb) or weight (N, kN, lbf)";
    case CP_DIM_FORCE: return "a force (N, kN, lbf)";
    case CP_DIM_SPEED: return "a speed (m/s, km/h, mph, ft/s)";
    case CP_DIM_LENGTH: return "a length (m, mm, cm, in, ft)";
    case CP_DIM_TIME: return "a time (s, ms)";
    case CP_DIM_ACCEL: return "an acceleration (m/s^2, ft/s^2, g)";
    case CP_DIM_STIFFNESS: return "a stiffness (N/m, kN/m, lb/ft, lbf/in)";
    case CP_DIM_DAMPING: return "a damping coefficient (N·s/m², kN·s/m², lb·s/ft²)";
    case CP_DIM_IMPULSE: return "an impulse (N·s, kN·s, lb·s)";
    case CP_DIM_ENERGY: return "an energy (J, kJ, ft·lbf)";
    }
    return "a value";
}

/* What a unit of dimension dim is called when it was not what was expected. */
static const char *units_found_str(cp_dim dim)
{
    switch (dim) {
    case CP_DIM_NONE: return "a plain number";
    case CP_DIM_MASS: return "a mass";
    case CP_DIM_FORCE: return "a force";
    case CP_DIM_SPEED: return "a speed";
    case CP_DIM_LENGTH: return "a length";
    case CP_DIM_TIME: return "a time";
    case CP_DIM_ACCEL: return "an acceleration";
    case CP_DIM_STIFFNESS: return "a stiffness";
    case CP_DIM_DAMPING: return "a damping coefficient";
    case CP_DIM_IMPULSE: return "an impulse";
    case CP_DIM_ENERGY: return "an energy";
    }
    return "a value";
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

static const units_entry *units_lookup(const char *unit)
{
    char norm[UNITS_TEXT_MAX];
    if (!units_normalise(unit, norm, sizeof norm))
        return NULL;
    for (size_t i = 0; i < sizeof units_table / sizeof units_table[0]; i++)
        if (strcmp(units_table[i].name, norm) == 0)
            return &units_table[i];
    return NULL;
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
    const units_entry *u = units_lookup(unit);
    if (!u)
        return cp_error_set(err, CP_ERR_INPUT, "unknown unit '%s'; expected %s", unit,
                            cp_units_dim_str(dim));
    if ((u->is_g || (dim == CP_DIM_MASS && u->dim == CP_DIM_FORCE)) && !units_g_ok(g))
        return cp_error_set(err, CP_ERR_INPUT, "unit '%s' needs a gravity g > 0, found %g",
                            unit, g);
    double v = units_entry_factor(u, dim, g);
    if (v == 0.0)
        return units_wrong_dim(err, u, unit, dim, unit);
    *f = v;
    return CP_OK;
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
        if (dim == CP_DIM_NONE && !units_lookup(unit))
            return cp_error_set(err, CP_ERR_INPUT,
                                "expected a plain number, found unexpected text '%s' after "
                                "the number in \"%s\"", unit, text);
        if (isdigit((unsigned char)unit[0]) || unit[0] == '.' || unit[0] == '+' ||
            unit[0] == '-')
            return cp_error_set(err, CP_ERR_INPUT,
                                "unexpected text '%s' after the number in \"%s\"", unit, text);
        const units_entry *e = units_lookup(unit);
        if (!e) {
            /* "5 kg extra": a known unit followed by junk reads better as such. */
            char first[UNITS_TEXT_MAX];
            size_t k = strcspn(unit, " \t");
            memcpy(first, unit, k);
            first[k] = '\0';
            if (k < ulen && units_lookup(first))
                return cp_error_set(err, CP_ERR_INPUT,
                                    "unexpected text '%s' after \"%.*s\"", unit + k + 1,
                                    (int)(u - text) + (int)k, text);
            return cp_error_set(err, CP_ERR_INPUT, "unknown unit '%s' in \"%s\"; expected %s",
                                unit, text, cp_units_dim_str(dim));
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
