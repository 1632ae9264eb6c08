/*
 * csvtrace.c — time series from CSV files (csvtrace.h).
 *
 * Written by hand rather than with a CSV library: the format is a header
 * and rows of numbers, Debian's C CSV library (libcsv) would only split
 * fields, and the rules that matter here — units in brackets, decimal
 * commas beside semicolons, file:line:column messages — are ours anyway;
 * splitting is about 60 lines of this file.
 */
#include "crashpulse/csvtrace.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "crashpulse/fileio.h"
#include "crashpulse/grow.h"

void cp_csvtrace_opts_default(cp_csvtrace_opts *o)
{
    o->g = 9.80665;
    o->default_unit = NULL;
    o->max_bytes = CP_CSVTRACE_MAX_BYTES;
}

void cp_csvtrace_free(cp_csvtrace *t)
{
    if (!t)
        return;
    for (size_t i = 0; i < t->ncols; i++)
        free(t->cols[i].v);
    free(t->cols);
    free(t->t);
    memset(t, 0, sizeof *t);
}

/* --- lines and fields -------------------------------------------------------- */

typedef struct reader {
    const char *p, *end;
    int line;
    const char *source;
    cp_error *err;
} reader;

/* The next line [*s, *e) without its line end; 0 at the end of the text. */
static int next_line(reader *r, const char **s, const char **e)
{
    if (r->p >= r->end)
        return 0;
    *s = r->p;
    const char *q = memchr(r->p, '\n', (size_t)(r->end - r->p));
    if (!q)
        q = r->end;
    *e = q;
    if (*e > *s && (*e)[-1] == '\r')
        (*e)--;
    r->p = q < r->end ? q + 1 : r->end;
    r->line++;
    return 1;
}

static int blank_or_comment(const char *s, const char *e)
{
    while (s < e && (*s == ' ' || *s == '\t'))
        s++;
    return s == e || *s == '#';
}

#define FIELD_MAX 256

/* Split [s, e) at sep into at most max fields (trimmed, quotes removed)
 * copied into buf (max x FIELD_MAX). Returns the count, -1 for a field too
 * long or an unclosed quote, -2 for too many fields. */
static int split(const char *s, const char *e, char sep, char (*buf)[FIELD_MAX], int max)
{
    int n = 0;
    for (;;) {
        while (s < e && (*s == ' ' || (*s == '\t' && sep != '\t')))
            s++;
        if (n >= max)
            return -2;
        size_t k = 0;
        if (s < e && *s == '"') {
            s++;
            for (;;) {
                if (s >= e)
                    return -1;
                if (*s == '"') {
                    if (s + 1 < e && s[1] == '"') {
                        s++;
                    } else {
                        s++;
                        break;
                    }
                }
                if (k + 1 >= FIELD_MAX)
                    return -1;
                buf[n][k++] = *s++;
            }
            while (s < e && *s != sep)
                s++; /* blanks after the closing quote */
        } else {
            while (s < e && *s != sep) {
                if (k + 1 >= FIELD_MAX)
                    return -1;
                buf[n][k++] = *s++;
            }
            while (k > 0 && (buf[n][k - 1] == ' ' || buf[n][k - 1] == '\t'))
                k--;
        }
        buf[n][k] = '\0';
        n++;
        if (s >= e)
            return n;
        s++; /* the separator */
    }
}

/* The header's separator: tab, semicolon or comma, whichever occurs most
 * outside quotes (comma on a tie). */
static char guess_sep(const char *s, const char *e)
{
    int nc = 0, ns = 0, nt = 0, q = 0;
    for (; s < e; s++) {
        if (*s == '"')
            q = !q;
        else if (!q && *s == ',')
            nc++;
        else if (!q && *s == ';')
            ns++;
        else if (!q && *s == '\t')
            nt++;
    }
    if (nt > nc && nt > ns)
        return '\t';
    return ns > nc ? ';' : ',';
}

/* A number as written; with ';' as separator one decimal comma is allowed.
 * Returns 0, 1 for an empty field (missing), -1 when it is not a number. */
static int parse_value(const char *f, char sep, double *v)
{
    if (!*f)
        return 1;
    char tmp[FIELD_MAX];
    snprintf(tmp, sizeof tmp, "%s", f);
    if (sep == ';') {
        char *c = strchr(tmp, ',');
        if (c && !strchr(tmp, '.') && !strchr(c + 1, ','))
            *c = '.';
    }
    /* plain decimal notation only: no hex, nan or inf (strtod would take
     * them); the locale is "C" (crashpulse never calls setlocale) */
    for (const char *p = tmp; *p; p++)
        if (!strchr("0123456789+-.eE", *p))
            return -1;
    char *end = NULL;
    errno = 0;
    double d = strtod(tmp, &end);
    if (end == tmp || *end != '\0' || errno == ERANGE || !isfinite(d))
        return -1;
    *v = d;
    return 0;
}

/* Split "name [unit]" into name and unit. Returns -1 when a bracket is not
 * closed or the name is empty. */
static int name_and_unit(const char *field, cp_csvtrace_col *c)
{
    const char *lb = strrchr(field, '[');
    size_t nlen = strlen(field);
    c->unit[0] = '\0';
    if (lb) {
        const char *rb = strchr(lb, ']');
        if (!rb)
            return -1;
        for (const char *q = rb + 1; *q; q++)
            if (*q != ' ' && *q != '\t')
                return -1;
        const char *us = lb + 1, *ue = rb;
        while (us < ue && *us == ' ')
            us++;
        while (ue > us && ue[-1] == ' ')
            ue--;
        if ((size_t)(ue - us) >= sizeof c->unit)
            return -1;
        memcpy(c->unit, us, (size_t)(ue - us));
        c->unit[ue - us] = '\0';
        nlen = (size_t)(lb - field);
    } else if (strchr(field, ']')) {
        return -1;
    }
    while (nlen > 0 && (field[nlen - 1] == ' ' || field[nlen - 1] == '\t'))
        nlen--;
    if (nlen == 0 || nlen >= sizeof c->name)
        return -1;
    memcpy(c->name, field, nlen);
    c->name[nlen] = '\0';
    return 0;
}

/* Dimension and SI factor of a unit: the first dimension that accepts it. */
static int unit_dim(const char *unit, double g, cp_dim *dim, double *factor)
{
    if (!*unit || strcmp(unit, "-") == 0 || strcmp(unit, "1") == 0) {
        *dim = CP_DIM_NONE;
        *factor = 1.0;
        return 0;
    }
    static const cp_dim order[] = {CP_DIM_ACCEL,  CP_DIM_FORCE,     CP_DIM_SPEED,
                                   CP_DIM_LENGTH, CP_DIM_TIME,      CP_DIM_IMPULSE,
                                   CP_DIM_ENERGY, CP_DIM_STIFFNESS, CP_DIM_DAMPING,
                                   CP_DIM_MASS};
    for (size_t i = 0; i < sizeof order / sizeof *order; i++) {
        double f;
        if (cp_units_factor(unit, order[i], g, &f, NULL) == CP_OK) {
            *dim = order[i];
            *factor = f;
            return 0;
        }
    }
    return -1;
}

static cp_status fail(reader *r, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

static cp_status fail(reader *r, const char *fmt, ...)
{
    char msg[600];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return cp_error_set(r->err, CP_ERR_INPUT, "%s:%d: %s", r->source, r->line, msg);
}

/* --- the file ------------------------------------------------------------------ */

/* Room for one sample more: the time and the columns share *cap, which
 * moves only once all have grown (a failure leaves each array valid). */
static cp_status grow(cp_csvtrace *t, size_t *cap)
{
    size_t nc = *cap;
    double *nt = cp_grow(t->t, &nc, *cap + 1, sizeof *nt);
    if (!nt)
        return CP_ERR_NOMEM;
    t->t = nt;
    for (size_t i = 0; i < t->ncols; i++) {
        nc = *cap;
        double *nv = cp_grow(t->cols[i].v, &nc, *cap + 1, sizeof *nv);
        if (!nv)
            return CP_ERR_NOMEM;
        t->cols[i].v = nv;
    }
    *cap = nc;
    return CP_OK;
}

cp_status cp_csvtrace_parse(const char *text, size_t len, const char *source,
                            const cp_csvtrace_opts *o, cp_csvtrace *out, cp_error *err)
{
    cp_csvtrace_opts def;
    cp_csvtrace_opts_default(&def);
    if (!o)
        o = &def;
    memset(out, 0, sizeof *out);
    cp_csvtrace t;
    memset(&t, 0, sizeof t);
    snprintf(t.source, sizeof t.source, "%s", source ? source : "(data)");
    reader r = {text, text + len, 0, t.source, err};
    if (len >= 3 && memcmp(text, "\xEF\xBB\xBF", 3) == 0)
        r.p += 3;
    if (memchr(text, '\0', len))
        return cp_error_set(err, CP_ERR_INPUT, "%s: holds a NUL byte; expected a text file",
                            t.source);

    char (*fields)[FIELD_MAX] = malloc((size_t)CP_CSVTRACE_MAX_COLS * sizeof *fields);
    if (!fields)
        return cp_error_set(err, CP_ERR_NOMEM, "%s: out of memory", t.source);
    cp_status st = CP_OK;
    const char *s, *e;
    int have_header = 0;
    while (next_line(&r, &s, &e))
        if (!blank_or_comment(s, e)) {
            have_header = 1;
            break;
        }
    if (!have_header) {
        st = cp_error_set(err, CP_ERR_INPUT,
                          "%s: no header row; expected a first row such as "
                          "\"time [s], a1 [g]\"",
                          t.source);
        goto done;
    }
    t.sep = guess_sep(s, e);
    int nf = split(s, e, t.sep, fields, CP_CSVTRACE_MAX_COLS);
    if (nf < 2) {
        st = nf == -2   ? fail(&r, "more than %d columns", CP_CSVTRACE_MAX_COLS)
             : nf == -1 ? fail(&r, "header: a field is longer than %d characters or a quote "
                                   "is not closed",
                               FIELD_MAX - 1)
                        : fail(&r, "header: expected a time column and at least one more, "
                                   "separated by commas or semicolons, found one column");
        goto done;
    }
    t.ncols = (size_t)nf - 1;
    t.cols = calloc(t.ncols, sizeof *t.cols);
    if (!t.cols) {
        st = cp_error_set(err, CP_ERR_NOMEM, "%s: out of memory", t.source);
        goto done;
    }
    for (int k = 0; k < nf; k++) {
        cp_csvtrace_col *c = k == 0 ? &t.time : &t.cols[k - 1];
        char col[16];
        snprintf(col, sizeof col, "%d", k + 1);
        if (name_and_unit(fields[k], c) != 0) {
            st = fail(&r, "header column %s: expected a name and an optional unit in square "
                          "brackets (\"a1 [g]\"), found '%s'",
                      col, fields[k]);
            goto done;
        }
        if (k > 0 && !c->unit[0] && o->default_unit)
            snprintf(c->unit, sizeof c->unit, "%s", o->default_unit);
        if (unit_dim(c->unit, o->g, &c->dim, &c->si_factor) != 0) {
            char what[CP_CSVTRACE_NAME_MAX + 16];
            snprintf(what, sizeof what, "%s", c->name);
            st = fail(&r, "column '%s': unknown unit '%s' (expected a unit such as s, ms, g, "
                          "m/s^2, m/s, km/h, mm, N, kN)",
                      what, c->unit);
            goto done;
        }
        if (k == 0 && !c->unit[0]) {
            c->dim = CP_DIM_TIME;
            c->si_factor = 1.0;
        }
        if (k == 0 && c->dim != CP_DIM_TIME) {
            st = fail(&r, "the first column is time: expected a unit of time (s, ms), found "
                          "'%s'",
                      c->unit);
            goto done;
        }
        for (int j = 1; j < k; j++)
            if (strcmp(t.cols[j - 1].name, c->name) == 0) {
                st = fail(&r, "header: column '%s' is named twice", c->name);
                goto done;
            }
    }

    size_t cap = 0;
    double last_t = -HUGE_VAL;
    while (st == CP_OK && next_line(&r, &s, &e)) {
        if (blank_or_comment(s, e))
            continue;
        nf = split(s, e, t.sep, fields, CP_CSVTRACE_MAX_COLS);
        if (nf != (int)t.ncols + 1) {
            char want[16], got[16];
            snprintf(want, sizeof want, "%zu", t.ncols + 1);
            snprintf(got, sizeof got, "%d", nf < 0 ? 0 : nf);
            st = nf == -1 ? fail(&r, "a field is longer than %d characters or a quote is not "
                                     "closed",
                                 FIELD_MAX - 1)
                          : fail(&r, "expected %s fields as in the header, found %s", want, got);
            break;
        }
        if (t.n == cap && (st = grow(&t, &cap)) != CP_OK) {
            st = cp_error_set(err, CP_ERR_NOMEM, "%s: out of memory at line %d", t.source,
                              r.line);
            break;
        }
        double v;
        int pv = parse_value(fields[0], t.sep, &v);
        if (pv != 0) {
            st = fail(&r, "column 1 (%s): expected a time, found '%s'", t.time.name,
                      pv == 1 ? "an empty field" : fields[0]);
            break;
        }
        v *= t.time.si_factor;
        if (v < last_t) {
            st = fail(&r, "time %s goes back: it must never decrease (column %s)", fields[0],
                      t.time.name);
            break;
        }
        last_t = v;
        t.t[t.n] = v;
        for (size_t k = 0; k < t.ncols; k++) {
            pv = parse_value(fields[k + 1], t.sep, &v);
            if (pv < 0) {
                char what[CP_CSVTRACE_NAME_MAX + 32];
                snprintf(what, sizeof what, "column %zu (%s)", k + 2, t.cols[k].name);
                st = fail(&r, "%s: expected a number or an empty field, found '%s'", what,
                          fields[k + 1]);
                break;
            }
            t.cols[k].v[t.n] = pv == 1 ? (double)NAN : v * t.cols[k].si_factor;
        }
        t.n++;
    }
    if (st == CP_OK && t.n == 0)
        st = cp_error_set(err, CP_ERR_INPUT, "%s: a header and no rows of data", t.source);
done:
    free(fields);
    if (st != CP_OK) {
        cp_csvtrace_free(&t);
        return st;
    }
    *out = t;
    return CP_OK;
}

cp_status cp_csvtrace_load(const char *path, const cp_csvtrace_opts *o, cp_csvtrace *out,
                           cp_error *err)
{
    cp_csvtrace_opts def;
    cp_csvtrace_opts_default(&def);
    if (!o)
        o = &def;
    memset(out, 0, sizeof *out);
    char *text = NULL;
    size_t len = 0;
    cp_status st = cp_read_file(path, &text, &len, err);
    if (st != CP_OK)
        return st;
    if (len > o->max_bytes) {
        free(text);
        return cp_error_set(err, CP_ERR_INPUT, "%s: %zu bytes; the limit for a data file is %zu",
                            path, len, o->max_bytes);
    }
    st = cp_csvtrace_parse(text, len, path, o, out, err);
    free(text);
    return st;
}

const cp_csvtrace_col *cp_csvtrace_find(const cp_csvtrace *t, const char *name, cp_error *err)
{
    for (size_t i = 0; name && i < t->ncols; i++)
        if (strcmp(t->cols[i].name, name) == 0)
            return &t->cols[i];
    if (name && *name) {
        char *end = NULL;
        unsigned long k = strtoul(name, &end, 10);
        if (*end == '\0' && k >= 1 && k <= t->ncols && name[0] >= '0' && name[0] <= '9')
            return &t->cols[k - 1];
    }
    char list[512];
    size_t used = 0;
    list[0] = '\0';
    for (size_t i = 0; i < t->ncols && used + 2 < sizeof list; i++) {
        int w = snprintf(list + used, sizeof list - used, "%s%s", i ? ", " : "", t->cols[i].name);
        if (w < 0)
            break;
        used += (size_t)w;
    }
    cp_error_set(err, CP_ERR_INPUT, "%s: no column '%s' (columns after time: %s; or their "
                                    "numbers 1 to %zu)",
                 t->source, name ? name : "", list, t->ncols);
    return NULL;
}
