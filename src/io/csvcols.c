/* csvcols.c — numeric CSV columns with units (csvcols.h).
 *
 * Written by hand: Debian has no maintained C CSV library that reports the
 * line of a bad cell (libcsv is unmaintained and counts bytes, not lines),
 * and the format here is a header plus numbers. */
#include "crashpulse/csvcols.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "crashpulse/fileio.h"
#include "crashpulse/grow.h"

#define CSV_GN 9.80665

/* Spellings of test data that units.h does not read as they are. */
static const struct {
    const char *from, *to;
} csv_alias[] = {
    {"G'S", "g"},    {"m/s**2", "m/s^2"}, {"M/S**2", "m/s^2"},
    {"m/sec^2", "m/s^2"}, {"m/sec2", "m/s^2"}, {"M/S2", "m/s^2"}, {"M/S^2", "m/s^2"},
    {"ft/s**2", "ft/s^2"}, {"FT/S2", "ft/s^2"}, {"FT/S^2", "ft/s^2"}, {"SEC", "s"},
    {"MSEC", "ms"},  {"NWT", "N"},
};

int cp_csv_unit(const char *unit, cp_dim *dim, double *to_si)
{
    static const cp_dim dims[] = {CP_DIM_TIME,   CP_DIM_ACCEL,   CP_DIM_SPEED, CP_DIM_LENGTH,
                                  CP_DIM_FORCE,  CP_DIM_MASS,    CP_DIM_IMPULSE,
                                  CP_DIM_ENERGY};
    const char *u = unit;
    for (size_t i = 0; i < sizeof csv_alias / sizeof csv_alias[0]; i++)
        if (strcmp(unit, csv_alias[i].from) == 0)
            u = csv_alias[i].to;
    if (!u[0])
        return 0;
    for (size_t i = 0; i < sizeof dims / sizeof dims[0]; i++) {
        double f;
        if (cp_units_factor(u, dims[i], CSV_GN, &f, NULL) == CP_OK) {
            *dim = dims[i];
            *to_si = f;
            return 1;
        }
    }
    return 0;
}

void cp_csv_free(cp_csv_table *t)
{
    if (t->col)
        for (size_t i = 0; i < t->ncol; i++)
            free(t->col[i].v);
    free(t->col);
    free(t->line);
    memset(t, 0, sizeof *t);
}

int cp_csv_find(const cp_csv_table *t, const char *name)
{
    for (size_t i = 0; i < t->ncol; i++)
        if (strcmp(t->col[i].name, name) == 0)
            return (int)i;
    for (size_t i = 0; i < t->ncol; i++) {
        const char *a = t->col[i].name, *b = name;
        while (*a && *b && tolower((unsigned char)*a) == tolower((unsigned char)*b))
            a++, b++;
        if (!*a && !*b)
            return (int)i;
    }
    return -1;
}

static char *csv_trim(char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    size_t n = strlen(s);
    while (n > 0 && (s[n - 1] == ' ' || s[n - 1] == '\t' || s[n - 1] == '\r'))
        s[--n] = '\0';
    return s;
}

/* Split line (modified) at sep into at most max fields. Returns the count. */
static size_t csv_split(char *line, char sep, char **f, size_t max)
{
    size_t n = 0;
    char *p = line;
    for (;;) {
        char *q = strchr(p, sep);
        if (q)
            *q = '\0';
        if (n < max)
            f[n] = csv_trim(p);
        n++;
        if (!q)
            break;
        p = q + 1;
    }
    return n;
}

/* A finite number, all of text (decimal comma allowed when comma_ok). */
/* Exact fast path for a decimal: when the digits form an integer m < 2^53
 * and the power of ten p has |p| <= 22, both m and 10^|p| are exact
 * doubles and one IEEE multiplication or division rounds correctly
 * (W. D. Clinger, "How to read floating point numbers accurately", PLDI
 * 1990). glibc's strtod takes about 800 instructions for such a number,
 * most of a 10 kHz channel's reading time; other numbers go to strtod. */
static int csv_fast(const char *a, size_t n, double *v)
{
    static const double p10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                 1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
    size_t i = 0;
    int neg = 0;
    if (i < n && (a[i] == '-' || a[i] == '+'))
        neg = a[i++] == '-';
    uint64_t m = 0;
    int digits = 0, frac = 0, dot = 0;
    for (; i < n; i++) {
        if (a[i] >= '0' && a[i] <= '9') {
            if (m > (UINT64_C(1) << 53) / 10)
                return 0;
            m = m * 10 + (uint64_t)(a[i] - '0');
            digits++;
            frac += dot;
        } else if (a[i] == '.' && !dot) {
            dot = 1;
        } else {
            break;
        }
    }
    int e = 0;
    if (i < n && (a[i] == 'e' || a[i] == 'E')) {
        i++;
        int eneg = 0;
        if (i < n && (a[i] == '-' || a[i] == '+'))
            eneg = a[i++] == '-';
        int ed = 0;
        for (; i < n && a[i] >= '0' && a[i] <= '9' && ed < 4; i++, ed++)
            e = e * 10 + (a[i] - '0');
        if (!ed)
            return 0;
        e = eneg ? -e : e;
    }
    if (i != n || !digits || m >= (UINT64_C(1) << 53))
        return 0;
    int p = e - frac;
    if (p < -22 || p > 22)
        return 0;
    double x = (double)m;
    x = p < 0 ? x / p10[-p] : x * p10[p];
    *v = neg ? -x : x;
    return 1;
}

int cp_csv_number_span(const char *text, size_t n, int comma_ok, double *v)
{
    char buf[64];
    if (n == 0 || n >= sizeof buf)
        return 0;
    memcpy(buf, text, n);
    buf[n] = '\0';
    for (size_t i = 0; i < n; i++) {
        char c = buf[i];
        if (c == ',' && comma_ok)
            buf[i] = '.';
        else if (!(isdigit((unsigned char)c) || c == '.' || c == '-' || c == '+' || c == 'e' ||
                   c == 'E'))
            return 0; /* also refuses nan, inf and hexadecimal */
    }
    if (csv_fast(buf, n, v))
        return 1;
    char *end;
    errno = 0;
    double x = strtod(buf, &end);
    if (end != buf + n || errno == ERANGE || !isfinite(x))
        return 0;
    *v = x;
    return 1;
}

int cp_csv_number(const char *text, int comma_ok, double *v)
{
    return cp_csv_number_span(text, strlen(text), comma_ok, v);
}

/* Room for one row more: the columns and the line numbers share *cap, which
 * moves only once all have grown (a failure leaves each array valid). */
static cp_status csv_grow(cp_csv_table *t, size_t *cap, cp_error *err)
{
    size_t nc = *cap;
    for (size_t i = 0; i < t->ncol; i++) {
        nc = *cap;
        double *v = cp_grow(t->col[i].v, &nc, *cap + 1, sizeof *v);
        if (!v)
            return cp_error_set(err, CP_ERR_NOMEM, "%s: out of memory", t->path);
        t->col[i].v = v;
    }
    nc = *cap;
    int *l = cp_grow(t->line, &nc, *cap + 1, sizeof *l);
    if (!l)
        return cp_error_set(err, CP_ERR_NOMEM, "%s: out of memory", t->path);
    t->line = l;
    *cap = nc;
    return CP_OK;
}

static cp_status csv_header(cp_csv_table *t, char *line, int lineno, cp_error *err)
{
    t->sep = strchr(line, ';') ? ';' : strchr(line, ',') ? ',' : strchr(line, '\t') ? '\t' : ',';
    char *f[CP_CSV_MAX_COLS];
    size_t n = csv_split(line, t->sep, f, CP_CSV_MAX_COLS);
    if (n > CP_CSV_MAX_COLS)
        return cp_error_set(err, CP_ERR_INPUT, "%s:%d: %zu columns, at most %d", t->path,
                            lineno, n, CP_CSV_MAX_COLS);
    if (n < 2)
        return cp_error_set(err, CP_ERR_INPUT,
                            "%s:%d: expected a header row of at least two columns separated by "
                            "',' or ';' (time first, e.g. \"time [s], a1 [g]\"), found \"%s\"",
                            t->path, lineno, f[0]);
    t->col = calloc(n, sizeof *t->col);
    if (!t->col)
        return cp_error_set(err, CP_ERR_NOMEM, "%s: out of memory", t->path);
    t->ncol = n;
    t->header_line = lineno;
    for (size_t i = 0; i < n; i++) {
        cp_csv_column *c = &t->col[i];
        char *name = f[i];
        char *lb = strchr(name, '[');
        c->to_si = 1.0;
        c->dim = CP_DIM_NONE;
        if (lb) {
            char *rb = strchr(lb, ']');
            if (!rb || csv_trim(rb + 1)[0])
                return cp_error_set(err, CP_ERR_INPUT,
                                    "%s:%d: column %zu \"%s\": expected the unit in square "
                                    "brackets at the end, as \"a1 [g]\"",
                                    t->path, lineno, i + 1, f[i]);
            *rb = '\0';
            *lb = '\0';
            char *u = csv_trim(lb + 1);
            if (strlen(u) >= sizeof c->unit)
                return cp_error_set(err, CP_ERR_INPUT, "%s:%d: column %zu: unit too long",
                                    t->path, lineno, i + 1);
            snprintf(c->unit, sizeof c->unit, "%s", u);
            c->unit_known = !u[0] || strcmp(u, "-") == 0 || strcmp(u, "1") == 0 ||
                            cp_csv_unit(u, &c->dim, &c->to_si);
        } else {
            c->unit_known = 1;
        }
        name = csv_trim(name);
        if (!name[0])
            return cp_error_set(err, CP_ERR_INPUT, "%s:%d: column %zu has no name", t->path,
                                lineno, i + 1);
        if (strlen(name) >= sizeof c->name)
            return cp_error_set(err, CP_ERR_INPUT, "%s:%d: column %zu: name too long",
                                t->path, lineno, i + 1);
        snprintf(c->name, sizeof c->name, "%s", name);
        for (size_t j = 0; j < i; j++)
            if (strcmp(t->col[j].name, c->name) == 0)
                return cp_error_set(err, CP_ERR_INPUT,
                                    "%s:%d: column \"%s\" appears twice (columns %zu and %zu)",
                                    t->path, lineno, c->name, j + 1, i + 1);
    }
    return CP_OK;
}

cp_status cp_csv_parse(const char *text, size_t len, const char *name, cp_csv_table *out,
                       cp_error *err)
{
    memset(out, 0, sizeof *out);
    snprintf(out->path, sizeof out->path, "%s", name);
    if (memchr(text, '\0', len))
        return cp_error_set(err, CP_ERR_INPUT,
                            "%s: not a text file (it contains NUL bytes); expected a CSV table",
                            name);
    if (len >= 3 && memcmp(text, "\xEF\xBB\xBF", 3) == 0)
        text += 3, len -= 3;
    char *buf = malloc(len + 1);
    if (!buf)
        return cp_error_set(err, CP_ERR_NOMEM, "%s: out of memory", name);
    memcpy(buf, text, len);
    buf[len] = '\0';
    cp_status st = CP_OK;
    size_t cap = 0;
    int lineno = 0;
    char *f[CP_CSV_MAX_COLS];
    for (char *p = buf; p && st == CP_OK;) {
        char *nl = strchr(p, '\n');
        if (nl)
            *nl = '\0';
        lineno++;
        char *line = csv_trim(p);
        p = nl ? nl + 1 : NULL;
        if (!line[0] || line[0] == '#')
            continue;
        if (!out->ncol) {
            st = csv_header(out, line, lineno, err);
            continue;
        }
        size_t n = csv_split(line, out->sep, f, CP_CSV_MAX_COLS);
        if (n != out->ncol) {
            char sep[4] = {out->sep, '\0', '\0', '\0'};
            if (out->sep == '\t')
                snprintf(sep, sizeof sep, "\\t");
            st = cp_error_set(err, CP_ERR_INPUT,
                              "%s:%d: expected %zu fields separated by '%s' (as the header at "
                              "line %d), found %zu",
                              name, lineno, out->ncol, sep, out->header_line, n);
            break;
        }
        if (out->nrow == cap && (st = csv_grow(out, &cap, err)) != CP_OK)
            break;
        for (size_t i = 0; i < n; i++) {
            double v;
            if (!cp_csv_number(f[i], out->sep == ';', &v)) {
                st = cp_error_set(err, CP_ERR_INPUT,
                                  "%s:%d: column %zu (%s): expected a finite number, found "
                                  "\"%s\"",
                                  name, lineno, i + 1, out->col[i].name, f[i]);
                break;
            }
            out->col[i].v[out->nrow] = v * out->col[i].to_si;
        }
        out->line[out->nrow++] = lineno;
    }
    free(buf);
    if (st == CP_OK && !out->ncol)
        st = cp_error_set(err, CP_ERR_INPUT,
                          "%s: no header row: expected a line such as \"time [s], a1 [g]\"",
                          name);
    if (st == CP_OK && !out->nrow)
        st = cp_error_set(err, CP_ERR_INPUT, "%s:%d: a header but no rows of numbers", name,
                          out->header_line);
    if (st != CP_OK)
        cp_csv_free(out);
    return st;
}

cp_status cp_csv_read(const char *path, cp_csv_table *out, cp_error *err)
{
    char *data;
    size_t len;
    memset(out, 0, sizeof *out);
    cp_status st = cp_read_file(path, &data, &len, err);
    if (st != CP_OK)
        return st;
    st = cp_csv_parse(data, len, path, out, err);
    free(data);
    return st;
}
