/* traceio.c — measured channels from NHTSA EV5, ISO-MME and CSV files
 * (traceio.h), and the measured test a case names.
 *
 * Formats, as the files of shared/data show them (README "Measured
 * pulses"):
 *   EV5: sections start with "----- NAME -----"; fields are separated by
 *     '|'. INSTRUMENTATION: VEHNO | CURNO | SENTYP | SENLOC | SENATT | AXIS |
 *     XUNITS | YUNITS | PREFIL | INSMAN | CALDAT | INSRAT | CHLMAX | INIVEL |
 *     NFP | NLP | DELT | DASTAT | CHSTAT | INSCOM; channel CURNO is in
 *     STEM.NNN (NNN = CURNO, three digits), sample k of NFP..NLP at
 *     k DELT µs, one "time<TAB>value" a line.
 *   ISO-MME: "Key<spaces>:value" header lines (split at the first colon),
 *     NOVALUE for none; a channel file's header is followed by one sample
 *     a line, at t = Time of first sample + i Sampling interval.
 * Every file is read whole (they are small) and checked for NUL bytes
 * before anything else, so a binary file is named as such.
 */
#include "crashpulse/traceio.h"

#include <ctype.h>
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include "crashpulse/csvcols.h"
#include "crashpulse/fileio.h"
#include "crashpulse/grow.h"

#define TIO_EVEN_TOL 0.01 /* of a sample interval: an even time axis */

struct cp_trace_source {
    cp_trace_format fmt;
    char path[CP_PATH_MAX]; /* the file that describes the test */
    char stem[CP_PATH_MAX]; /* channel files: stem + ".NNN" (EV5, MME) */
    char title[CP_TRACE_TEXT_MAX];
    size_t n;
    cp_trace_info *info;
    int *line;   /* line of each channel in path */
    long *num;   /* EV5 CURNO, MME channel number */
    long *nfp;   /* EV5 first sample number */
    double *delt; /* EV5 interval, s */
    double *xfac; /* EV5 time unit, s per unit */
    cp_csv_table csv;
    /* CSV: what its "# filtered: ..." comment line says (line 0: none) */
    double pre_cfc;
    int pre_iso, pre_bias, pre_line;
};

/* ---- small helpers ---------------------------------------------------------- */

static char *tio_trim(char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    size_t n = strlen(s);
    while (n > 0 && (s[n - 1] == ' ' || s[n - 1] == '\t' || s[n - 1] == '\r'))
        s[--n] = '\0';
    return s;
}

static int tio_ends_with(const char *s, const char *suffix)
{
    size_t a = strlen(s), b = strlen(suffix);
    return a >= b && strcasecmp(s + a - b, suffix) == 0;
}

static int tio_is_dir(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISDIR(st.st_mode);
}

static int tio_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

/* Valid UTF-8? */
static int tio_utf8_ok(const unsigned char *s)
{
    while (*s) {
        int k = *s < 0x80 ? 0 : (*s & 0xE0) == 0xC0 ? 1 : (*s & 0xF0) == 0xE0 ? 2
                : (*s & 0xF8) == 0xF0 ? 3 : -1;
        if (k < 0)
            return 0;
        s++;
        for (int i = 0; i < k; i++, s++)
            if ((*s & 0xC0) != 0x80)
                return 0;
    }
    return 1;
}

/* Copy in to out (size n), cut to fit. */
static void tio_copy(char *out, size_t n, const char *in)
{
    size_t l = strlen(in);
    if (l >= n)
        l = n - 1;
    memcpy(out, in, l);
    out[l] = '\0';
}

/* Copy text to out as UTF-8: as it is when it is UTF-8, else read as
 * Latin-1 (ISO-MME files may be either). */
static void tio_text(const char *in, char *out, size_t n)
{
    if (!n)
        return;
    if (tio_utf8_ok((const unsigned char *)in)) {
        tio_copy(out, n, in);
        return;
    }
    size_t o = 0;
    for (const unsigned char *p = (const unsigned char *)in; *p && o + 3 < n; p++) {
        if (*p < 0x80) {
            out[o++] = (char)*p;
        } else {
            out[o++] = (char)(0xC0 | (*p >> 6));
            out[o++] = (char)(0x80 | (*p & 0x3F));
        }
    }
    out[o] = '\0';
}

/* Read a whole text file; a NUL byte makes it a binary file. */
static cp_status tio_read_text(const char *path, const char *what, char **data, size_t *len,
                               cp_error *err)
{
    if (tio_is_dir(path))
        return cp_error_set(err, CP_ERR_INPUT, "%s: is a directory; expected %s", path, what);
    cp_status st = cp_read_file(path, data, len, err);
    if (st != CP_OK)
        return st;
    const char *nul = memchr(*data, '\0', *len);
    if (nul) {
        int line = 1;
        size_t off = (size_t)(nul - *data);
        for (const char *p = *data; p < nul; p++)
            line += *p == '\n';
        free(*data);
        *data = NULL;
        return cp_error_set(err, CP_ERR_INPUT,
                            "%s:%d: not a text file (a NUL byte at offset %zu); expected %s",
                            path, line, off, what);
    }
    return CP_OK;
}

/* Next line of *p (modified in place), or NULL at the end. */
static char *tio_next_line(char **p)
{
    if (!*p)
        return NULL;
    char *line = *p;
    char *nl = strchr(line, '\n');
    if (nl) {
        *nl = '\0';
        *p = nl + 1;
    } else {
        *p = NULL;
        if (!*line)
            return NULL;
    }
    size_t n = strlen(line);
    if (n && line[n - 1] == '\r')
        line[n - 1] = '\0';
    return line;
}

/* A whole number, all of text. */
static int tio_int(const char *text, double *v)
{
    char *end;
    if (!text[0])
        return 0;
    long x = strtol(text, &end, 10);
    if (*end || x < -100000000L || x > 100000000L)
        return 0;
    *v = (double)x;
    return 1;
}

/* One number at *p (after blanks), ending at a blank or the end; strict
 * (digits, sign, point, exponent: no nan, inf or hexadecimal). Advances *p. */
static int tio_scan(const char **p, double *v)
{
    const char *a = *p + strspn(*p, " \t");
    const char *b = a + strcspn(a, " \t");
    if (b == a || b - a > 40)
        return 0;
    double x;
    if (!cp_csv_number_span(a, (size_t)(b - a), 0, &x))
        return 0;
    *v = x;
    *p = b;
    return 1;
}

/* Room for one channel more in the parallel arrays, which share *cap: each
 * grows from it, and *cap moves only once all have (a failure leaves every
 * array valid, some perhaps larger than *cap says). */
static cp_status tio_grow(cp_trace_source *s, size_t *cap, cp_error *err)
{
    const size_t need = *cap + 1;
    size_t nc = *cap;
    cp_trace_info *info = cp_grow(s->info, &nc, need, sizeof *info);
    if (!info)
        goto nomem;
    s->info = info;
    nc = *cap;
    int *line = cp_grow(s->line, &nc, need, sizeof *line);
    if (!line)
        goto nomem;
    s->line = line;
    nc = *cap;
    long *num = cp_grow(s->num, &nc, need, sizeof *num);
    if (!num)
        goto nomem;
    s->num = num;
    nc = *cap;
    long *nfp = cp_grow(s->nfp, &nc, need, sizeof *nfp);
    if (!nfp)
        goto nomem;
    s->nfp = nfp;
    nc = *cap;
    double *delt = cp_grow(s->delt, &nc, need, sizeof *delt);
    if (!delt)
        goto nomem;
    s->delt = delt;
    nc = *cap;
    double *xfac = cp_grow(s->xfac, &nc, need, sizeof *xfac);
    if (!xfac)
        goto nomem;
    s->xfac = xfac;
    *cap = nc;
    return CP_OK;
nomem:
    return cp_error_set(err, CP_ERR_NOMEM, "%s: out of memory", s->path);
}

/* Units met while reading one description: a test lists hundreds of
 * channels in a handful of units, and looking one up tries every
 * dimension (units.h), so each is looked up once. */
typedef struct tio_units {
    size_t n;
    struct { char text[32]; int known; cp_dim dim; double f; } u[16];
} tio_units;

static int tio_unit(tio_units *c, const char *unit, cp_dim *dim, double *f)
{
    for (size_t i = 0; c && i < c->n; i++)
        if (strcmp(c->u[i].text, unit) == 0) {
            *dim = c->u[i].dim;
            *f = c->u[i].f;
            return c->u[i].known;
        }
    int known = cp_csv_unit(unit, dim, f);
    if (c && c->n < 16 && strlen(unit) < sizeof c->u[0].text) {
        snprintf(c->u[c->n].text, sizeof c->u[0].text, "%s", unit);
        c->u[c->n].known = known;
        c->u[c->n].dim = known ? *dim : CP_DIM_NONE;
        c->u[c->n].f = known ? *f : 1.0;
        c->n++;
    }
    return known;
}

static const char *tio_quantity_of(tio_units *c, const char *unit)
{
    cp_dim dim;
    double f;
    if (!tio_unit(c, unit, &dim, &f))
        return "";
    switch (dim) {
    case CP_DIM_ACCEL: return "acceleration";
    case CP_DIM_FORCE: return "force";
    case CP_DIM_LENGTH: return "displacement";
    case CP_DIM_SPEED: return "velocity";
    case CP_DIM_TIME: return "time";
    default: return "";
    }
}

static const char *tio_quantity_of_unit(const char *unit)
{
    return tio_quantity_of(NULL, unit);
}

/* The SI factor of an acceleration unit, or an error naming the channel. */
static cp_status tio_accel_unit(const char *where, const char *channel, const char *desc,
                                const char *unit, int any, double *to_si, cp_error *err)
{
    cp_dim dim = CP_DIM_NONE;
    double f = 1.0;
    int known = cp_csv_unit(unit, &dim, &f);
    if ((known && dim == CP_DIM_ACCEL) || any) {
        *to_si = known ? f : 1.0;
        return CP_OK;
    }
    const char *q = known ? tio_quantity_of_unit(unit) : "";
    char what[96] = "";
    if (!unit[0])
        snprintf(what, sizeof what, "no unit");
    else if (q[0])
        snprintf(what, sizeof what, "a %s in %s", q, unit);
    else if (strcmp(unit, "NWM") == 0 || strcmp(unit, "Nm") == 0 || strcmp(unit, "N.m") == 0)
        snprintf(what, sizeof what, "a moment in %s", unit);
    else
        snprintf(what, sizeof what, "the unit '%s', which crashpulse does not read", unit);
    return cp_error_set(err, CP_ERR_INPUT,
                        "%s: channel %s%s%s%s has %s; expected an acceleration (g, G'S, m/s², "
                        "ft/s²)",
                        where, channel, desc[0] ? " (" : "", desc, desc[0] ? ")" : "", what);
}

static int tio_cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* Check times t[0..n-1] (s) increase evenly; lines[i] for messages (or
 * NULL: first_line + i). Each step must be within TIO_EVEN_TOL of the
 * median step (a gap or a doubled row is named at the line it is on), and
 * each time within TIO_EVEN_TOL of an interval of t0 + i dt with dt the
 * mean interval (no slow drift). Sets *t0, *dt. */
static cp_status tio_even(const char *file, const double *t, size_t n, const int *lines,
                          int first_line, double *t0, double *dt, cp_error *err)
{
    if (n < 2)
        return cp_error_set(err, CP_ERR_INPUT, "%s: %zu samples; expected at least 2", file, n);
#define TIO_LINE(i) (lines ? lines[i] : first_line + (int)(i))
    for (size_t i = 1; i < n; i++)
        if (!(t[i] > t[i - 1]))
            return cp_error_set(err, CP_ERR_INPUT,
                                "%s:%d: time does not increase: %.9g s after %.9g s on the "
                                "line before",
                                file, TIO_LINE(i), t[i], t[i - 1]);
    double *steps = malloc((n - 1) * sizeof *steps);
    if (!steps)
        return cp_error_set(err, CP_ERR_NOMEM, "%s: out of memory", file);
    for (size_t i = 1; i < n; i++)
        steps[i - 1] = t[i] - t[i - 1];
    qsort(steps, n - 1, sizeof *steps, tio_cmp_double);
    double med = (n - 1) % 2 ? steps[(n - 1) / 2]
                             : 0.5 * (steps[(n - 1) / 2 - 1] + steps[(n - 1) / 2]);
    free(steps);
    for (size_t i = 1; i < n; i++) {
        double step = t[i] - t[i - 1];
        if (fabs(step - med) > TIO_EVEN_TOL * med)
            return cp_error_set(err, CP_ERR_INPUT,
                                "%s:%d: uneven time: %.9g s is %.6g s after the line before "
                                "(%.9g s at line %d); expected a step of %.6g s (the record's "
                                "usual step, within %g %%)",
                                file, TIO_LINE(i), t[i], step, t[i - 1], TIO_LINE(i - 1), med,
                                100.0 * TIO_EVEN_TOL);
    }
    double d = (t[n - 1] - t[0]) / (double)(n - 1);
    for (size_t i = 0; i < n; i++) {
        double want = t[0] + (double)i * d;
        if (fabs(t[i] - want) > TIO_EVEN_TOL * d)
            return cp_error_set(err, CP_ERR_INPUT,
                                "%s:%d: uneven time: the steps drift: expected %.9g s (sample "
                                "%zu at the mean interval of %.6g s), found %.9g s",
                                file, TIO_LINE(i), want, i, d, t[i]);
    }
#undef TIO_LINE
    *t0 = t[0];
    *dt = d;
    return CP_OK;
}

/* ---- NHTSA EV5 ---------------------------------------------------------------- */

static cp_status ev5_open(cp_trace_source *s, cp_error *err)
{
    char *data;
    size_t len, cap = 0;
    cp_status st = tio_read_text(s->path, "an NHTSA EV5 test description", &data, &len, err);
    if (st != CP_OK)
        return st;
    /* channel files: the description's name without its extension */
    snprintf(s->stem, sizeof s->stem, "%s", s->path);
    char *dot = strrchr(s->stem, '.'), *slash = strrchr(s->stem, '/');
    if (dot && (!slash || dot > slash))
        *dot = '\0';
    char section[64] = "";
    int lineno = 0, seen_instr = 0;
    tio_units units;
    units.n = 0;
    char *p = data, *line;
    while (st == CP_OK && (line = tio_next_line(&p))) {
        lineno++;
        if (strncmp(line, "-----", 5) == 0) {
            char *q = tio_trim(line + 5);
            size_t k = strlen(q);
            while (k > 0 && (q[k - 1] == '-' || q[k - 1] == ' '))
                q[--k] = '\0';
            snprintf(section, sizeof section, "%s", q);
            seen_instr |= strcmp(section, "INSTRUMENTATION") == 0;
            continue;
        }
        if (strcmp(section, "TEST") == 0 && !s->title[0]) {
            char *f1 = strchr(line, '|');
            if (f1) {
                char *f2 = strchr(f1 + 1, '|');
                if (f2)
                    *f2 = '\0';
                tio_text(tio_trim(f1 + 1), s->title, sizeof s->title);
            }
            continue;
        }
        if (strcmp(section, "INSTRUMENTATION") != 0 || !tio_trim(line)[0])
            continue;
        char *f[24];
        size_t nf = 0;
        for (char *q = line; nf < 24;) {
            char *bar = strchr(q, '|');
            if (bar)
                *bar = '\0';
            f[nf++] = tio_trim(q);
            if (!bar)
                break;
            q = bar + 1;
        }
        if (nf < 17) {
            st = cp_error_set(err, CP_ERR_INPUT,
                              "%s:%d: INSTRUMENTATION: expected 20 fields separated by '|' "
                              "(VEHNO|CURNO|...|NFP|NLP|DELT|...), found %zu",
                              s->path, lineno, nf);
            break;
        }
        double curno, nfp, nlp, delt;
        if (!tio_int(f[1], &curno) || curno < 0 || curno > 99999 || !tio_int(f[14], &nfp) ||
            !tio_int(f[15], &nlp) || !(nlp > nfp) ||
            nlp - nfp > 1e8 || !cp_csv_number(f[16], 0, &delt) || !(delt > 0.0)) {
            st = cp_error_set(err, CP_ERR_INPUT,
                              "%s:%d: INSTRUMENTATION: expected a channel number (CURNO), first "
                              "and last sample numbers NFP < NLP and a sample interval DELT > 0 "
                              "(µs), found CURNO '%s', NFP '%s', NLP '%s', DELT '%s'",
                              s->path, lineno, f[1], f[14], f[15], f[16]);
            break;
        }
        cp_dim xd;
        double xf = 1.0;
        if (!tio_unit(&units, f[6], &xd, &xf) || xd != CP_DIM_TIME) {
            st = cp_error_set(err, CP_ERR_INPUT,
                              "%s:%d: channel %s: XUNITS '%s': expected a time unit (SEC)",
                              s->path, lineno, f[1], f[6]);
            break;
        }
        if (s->n == cap && (st = tio_grow(s, &cap, err)) != CP_OK)
            break;
        cp_trace_info *ci = &s->info[s->n];
        memset(ci, 0, sizeof *ci);
        tio_copy(ci->id, sizeof ci->id, f[1]);
        char desc[CP_TRACE_TEXT_MAX];
        const char *place = nf > 19 ? f[19] : f[3];
        size_t pl = strlen(place), vl = strlen(f[0]);
        if (pl + vl + 11 < sizeof desc) {
            memcpy(desc, place, pl);
            memcpy(desc + pl, ", vehicle ", 10);
            memcpy(desc + pl + 10, f[0], vl + 1);
        } else {
            tio_copy(desc, sizeof desc, place);
        }
        tio_text(desc, ci->desc, sizeof ci->desc);
        tio_copy(ci->unit, sizeof ci->unit, f[7]);
        tio_copy(ci->quantity, sizeof ci->quantity, tio_quantity_of(&units, f[7]));
        if (!ci->quantity[0] && strcmp(f[7], "NWM") == 0)
            tio_copy(ci->quantity, sizeof ci->quantity, "moment");
        ci->n = (size_t)(nlp - nfp + 1);
        ci->dt = delt * 1e-6;
        ci->t0 = nfp * ci->dt;
        s->line[s->n] = lineno;
        s->num[s->n] = (long)curno;
        s->nfp[s->n] = (long)nfp;
        s->delt[s->n] = delt * 1e-6;
        s->xfac[s->n] = xf;
        s->n++;
    }
    free(data);
    if (st == CP_OK && !seen_instr)
        st = cp_error_set(err, CP_ERR_INPUT,
                          "%s: no \"----- INSTRUMENTATION -----\" section; expected an NHTSA EV5 "
                          "test description",
                          s->path);
    if (st == CP_OK && !s->n)
        st = cp_error_set(err, CP_ERR_INPUT, "%s: the INSTRUMENTATION section lists no channel",
                          s->path);
    return st;
}

static cp_status ev5_read(const cp_trace_source *s, size_t k, int any, cp_trace *out,
                          cp_error *err)
{
    const cp_trace_info *ci = &s->info[k];
    char where[CP_PATH_MAX + 16];
    snprintf(where, sizeof where, "%s:%d", s->path, s->line[k]);
    double to_si;
    cp_status st = tio_accel_unit(where, ci->id, ci->desc, ci->unit, any, &to_si, err);
    if (st != CP_OK)
        return st;
    char file[CP_PATH_MAX + 8];
    snprintf(file, sizeof file, "%s.%03ld", s->stem, s->num[k]);
    if (!tio_exists(file))
        return cp_error_set(err, CP_ERR_INPUT,
                            "%s: channel %s is listed (line %d) but its data file %s is missing",
                            s->path, ci->id, s->line[k], file);
    char *data;
    size_t len;
    if ((st = tio_read_text(file, "an EV5 channel file (time<TAB>value)", &data, &len, err)) !=
        CP_OK)
        return st;
    size_t n = ci->n;
    double *t = malloc(n * sizeof *t);
    if (!t || (st = cp_trace_alloc(out, n, err)) != CP_OK) {
        free(t);
        free(data);
        return st != CP_OK ? st : cp_error_set(err, CP_ERR_NOMEM, "out of memory");
    }
    size_t i = 0;
    int lineno = 0;
    char *p = data, *line;
    while (st == CP_OK && (line = tio_next_line(&p))) {
        lineno++;
        char *q = tio_trim(line);
        if (!q[0])
            continue;
        if (i == n) {
            st = cp_error_set(err, CP_ERR_INPUT,
                              "%s:%d: more samples than the description gives: expected %zu "
                              "(NFP %ld to NLP %ld at %s:%d)",
                              file, lineno, n, s->nfp[k], s->nfp[k] + (long)n - 1, s->path,
                              s->line[k]);
            break;
        }
        const char *r = q;
        double tv, av;
        if (!tio_scan(&r, &tv) || !tio_scan(&r, &av) || r[strspn(r, " \t")]) {
            st = cp_error_set(err, CP_ERR_INPUT,
                              "%s:%d: expected two finite numbers, time<TAB>value, found \"%s\"",
                              file, lineno, q);
            break;
        }
        double want = (double)(s->nfp[k] + (long)i) * s->delt[k];
        tv *= s->xfac[k];
        if (i > 0 && !(tv > t[i - 1])) {
            st = cp_error_set(err, CP_ERR_INPUT,
                              "%s:%d: time does not increase: %.9g s after %.9g s",
                              file, lineno, tv, t[i - 1]);
            break;
        }
        if (fabs(tv - want) > TIO_EVEN_TOL * s->delt[k]) {
            st = cp_error_set(err, CP_ERR_INPUT,
                              "%s:%d: expected time %.9g s (sample %ld at %.6g µs, %s:%d), found "
                              "%.9g s",
                              file, lineno, want, s->nfp[k] + (long)i, s->delt[k] * 1e6, s->path,
                              s->line[k], tv);
            break;
        }
        t[i] = tv;
        out->a[i] = av * to_si;
        i++;
    }
    if (st == CP_OK && i < n)
        st = cp_error_set(err, CP_ERR_INPUT,
                          "%s:%d: truncated: expected %zu samples (NFP %ld to NLP %ld at %s:%d), "
                          "found %zu",
                          file, lineno + 1, n, s->nfp[k], s->nfp[k] + (long)n - 1, s->path,
                          s->line[k], i);
    free(t);
    free(data);
    if (st != CP_OK)
        return st;
    snprintf(out->source, sizeof out->source, "%s", file);
    out->t0 = ci->t0;
    out->dt = ci->dt;
    return CP_OK;
}

/* ---- ISO-MME ------------------------------------------------------------------ */

/* Split "Key   :value" at the first colon; 0 when the line has none. */
static int mme_kv(char *line, char **key, char **value)
{
    char *c = strchr(line, ':');
    if (!c)
        return 0;
    *c = '\0';
    *key = tio_trim(line);
    *value = tio_trim(c + 1);
    if (strcmp(*value, "NOVALUE") == 0)
        (*value)[0] = '\0';
    return 1;
}

/* The only file in dir whose name ends in suffix (path into out), or 0. */
static int mme_find(const char *dir, const char *suffix, char *out, size_t n)
{
    DIR *d = opendir(dir);
    if (!d)
        return 0;
    int found = 0;
    char best[1024] = "";
    struct dirent *e;
    while ((e = readdir(d)))
        if (tio_ends_with(e->d_name, suffix) && (!best[0] || strcmp(e->d_name, best) < 0)) {
            snprintf(best, sizeof best, "%s", e->d_name);
            found = 1;
        }
    closedir(d);
    if (found)
        snprintf(out, n, "%s/%s", dir, best);
    return found;
}

/* The quantity a channel code names (its characters 13-14) or, failing
 * that, a header's Dimension; "" when neither is known. */
static const char *mme_dimension(const char *code, const char *dim)
{
    const char *d = strlen(code) >= 14 ? code + 12 : dim;
    static const struct { const char *k, *q; } dims[] = {
        {"AC", "acceleration"}, {"FO", "force"},        {"MO", "moment"},
        {"DS", "displacement"}, {"VE", "velocity"},
    };
    for (int pass = 0; pass < 2; pass++) {
        for (size_t i = 0; i < sizeof dims / sizeof dims[0]; i++)
            if (strncmp(d, dims[i].k, 2) == 0)
                return dims[i].q;
        d = dim;
    }
    return "";
}

/* The header of an ISO-MME channel file: the "Key :value" lines before
 * its first sample. */
typedef struct mme_hdr {
    char code[64], unit[32], dim[16], name[CP_TRACE_TEXT_MAX];
    int code_line;
    double dt, t0, count;
} mme_hdr;

/* Read the header of file (only the header: a channel file may be large).
 * 0 when the file cannot be opened. */
static int mme_peek(const char *file, mme_hdr *h)
{
    memset(h, 0, sizeof *h);
    h->dt = h->t0 = h->count = (double)NAN;
    FILE *f = fopen(file, "rb");
    if (!f)
        return 0;
    char line[512];
    for (int lineno = 1; fgets(line, sizeof line, f); lineno++) {
        if (!strchr(line, '\n')) {
            int ch;
            while ((ch = fgetc(f)) != EOF && ch != '\n')
                ;
        }
        char *q = tio_trim(line), *key, *val;
        size_t n = strlen(q);
        while (n > 0 && (q[n - 1] == '\n' || q[n - 1] == '\r'))
            q[--n] = '\0';
        if (!q[0])
            continue;
        if (!mme_kv(q, &key, &val))
            break; /* the first sample */
        char text[CP_TRACE_TEXT_MAX];
        tio_text(val, text, sizeof text);
        double x;
        if (strcasecmp(key, "Channel code") == 0) {
            tio_copy(h->code, sizeof h->code, text);
            h->code_line = lineno;
        } else if (strcasecmp(key, "Unit") == 0) {
            tio_copy(h->unit, sizeof h->unit, text);
        } else if (strcasecmp(key, "Dimension") == 0) {
            tio_copy(h->dim, sizeof h->dim, text);
        } else if (strcasecmp(key, "Name of the channel") == 0) {
            tio_copy(h->name, sizeof h->name, text);
        } else if (strcasecmp(key, "Sampling interval") == 0 && cp_csv_number(val, 0, &x)) {
            h->dt = x;
        } else if (strcasecmp(key, "Time of first sample") == 0 && cp_csv_number(val, 0, &x)) {
            h->t0 = x;
        } else if (strcasecmp(key, "Number of samples") == 0 && cp_csv_number(val, 0, &x)) {
            h->count = x;
        }
    }
    fclose(f);
    return 1;
}

static const char *tio_article(const char *word)
{
    return strchr("aeiou", word[0]) ? "an " : "a ";
}

/* The sentence for a channel file whose own code is not the list's. */
static void mme_mismatch(const cp_trace_source *s, size_t k, const char *file, const mme_hdr *h,
                         char *out, size_t n)
{
    const char *q = mme_dimension(h->code, h->dim);
    const char *lq = mme_dimension(s->info[k].id, "");
    char what[CP_TRACE_TEXT_MAX + 96];
    snprintf(what, sizeof what, "%s%s%s%s%s%s%s", q[0] ? tio_article(q) : "quantity not known",
             q, h->unit[0] ? " in " : "", h->unit, h->name[0] ? ", \"" : "", h->name,
             h->name[0] ? "\"" : "");
    snprintf(out, n,
             "%s:%d: Channel code is %s (%s), but %s:%d lists channel %03ld as %s%s%s%s%s: the "
             "channel list and the channel file disagree, so which sensor these samples come "
             "from is not known; correct the one that is wrong",
             file, h->code_line, h->code, what, s->path, s->line[k], s->num[k], s->info[k].id,
             lq[0] ? " (" : "", lq[0] ? tio_article(lq) : "", lq, lq[0] ? ")" : "");
}

/* What channel i's own file says, into its info (unit, quantity, samples,
 * times, name), with a warning when its code is not the list's. */
static void mme_list_header(cp_trace_source *s, size_t i)
{
    char file[CP_PATH_MAX + 8];
    snprintf(file, sizeof file, "%s.%03ld", s->stem, s->num[i]);
    mme_hdr h;
    if (!tio_exists(file) || !mme_peek(file, &h))
        return;
    cp_trace_info *ci = &s->info[i];
    tio_copy(ci->unit, sizeof ci->unit, h.unit);
    const char *q = mme_dimension(h.code[0] ? h.code : ci->id, h.dim);
    if (q[0])
        tio_copy(ci->quantity, sizeof ci->quantity, q);
    if (h.name[0])
        tio_copy(ci->desc, sizeof ci->desc, h.name);
    if (isfinite(h.count) && h.count >= 0 && h.count == floor(h.count))
        ci->n = (size_t)h.count;
    if (isfinite(h.dt) && h.dt > 0)
        ci->dt = h.dt;
    if (isfinite(h.t0))
        ci->t0 = h.t0;
    if (h.code[0] && strcmp(h.code, ci->id) != 0)
        mme_mismatch(s, i, file, &h, ci->warning, sizeof ci->warning);
}

static cp_status mme_open(cp_trace_source *s, const char *given, cp_error *err)
{
    char chn[CP_PATH_MAX];
    if (tio_ends_with(given, ".chn")) {
        snprintf(chn, sizeof chn, "%s", given);
    } else {
        char dir[CP_PATH_MAX], mme[CP_PATH_MAX] = "";
        if (tio_is_dir(given)) {
            snprintf(dir, sizeof dir, "%s", given);
            mme_find(dir, ".mme", mme, sizeof mme);
        } else {
            snprintf(mme, sizeof mme, "%s", given);
            const char *sl = strrchr(given, '/');
            snprintf(dir, sizeof dir, "%.*s", sl ? (int)(sl - given) : 1, sl ? given : ".");
        }
        if (mme[0]) {
            char *data;
            size_t len;
            cp_status st = tio_read_text(mme, "an ISO-MME test header", &data, &len, err);
            if (st != CP_OK)
                return st;
            char *p = data, *line, *k, *v;
            while ((line = tio_next_line(&p)))
                if (mme_kv(line, &k, &v) && (strcasecmp(k, "Title") == 0 ||
                                             strcasecmp(k, "Name of test") == 0) && v[0] &&
                    !s->title[0])
                    tio_text(v, s->title, sizeof s->title);
            free(data);
            /* NAME.mme -> Channel/NAME.chn */
            const char *base = strrchr(mme, '/');
            base = base ? base + 1 : mme;
            snprintf(chn, sizeof chn, "%s/Channel/%.*s.chn", dir, (int)(strlen(base) - 4), base);
            if (!tio_exists(chn))
                return cp_error_set(err, CP_ERR_INPUT,
                                    "%s: ISO-MME test without its channel list: expected %s", mme,
                                    chn);
        } else {
            char sub[CP_PATH_MAX + 8];
            snprintf(sub, sizeof sub, "%s/Channel", dir);
            if (!mme_find(sub, ".chn", chn, sizeof chn) && !mme_find(dir, ".chn", chn, sizeof chn))
                return cp_error_set(err, CP_ERR_INPUT,
                                    "%s: expected an ISO-MME test folder (NAME.mme and "
                                    "Channel/NAME.chn), found neither",
                                    given);
        }
    }
    snprintf(s->path, sizeof s->path, "%s", chn);
    snprintf(s->stem, sizeof s->stem, "%.*s", (int)(strlen(chn) - 4), chn);
    char *data;
    size_t len, cap = 0;
    cp_status st = tio_read_text(chn, "an ISO-MME channel list (.chn)", &data, &len, err);
    if (st != CP_OK)
        return st;
    long declared = -1;
    int lineno = 0, declared_line = 0;
    char *p = data, *line, *k, *v;
    while (st == CP_OK && (line = tio_next_line(&p))) {
        lineno++;
        if (!tio_trim(line)[0])
            continue;
        if (!mme_kv(line, &k, &v)) {
            st = cp_error_set(err, CP_ERR_INPUT,
                              "%s:%d: expected a header line \"Key :value\", found \"%s\"", chn,
                              lineno, tio_trim(line));
            break;
        }
        double num;
        if (strcasecmp(k, "Number of channels") == 0) {
            if (!cp_csv_number(v, 0, &num) || num < 0 || num != floor(num)) {
                st = cp_error_set(err, CP_ERR_INPUT,
                                  "%s:%d: Number of channels: expected a whole number, found "
                                  "\"%s\"",
                                  chn, lineno, v);
                break;
            }
            declared = (long)num;
            declared_line = lineno;
            continue;
        }
        if (strncasecmp(k, "Name of channel ", 16) != 0)
            continue;
        if (!cp_csv_number(tio_trim(k + 16), 0, &num) || num < 1 || num > 999 ||
            num != floor(num) || !v[0] || strlen(v) >= sizeof s->info[0].id) {
            st = cp_error_set(err, CP_ERR_INPUT,
                              "%s:%d: expected \"Name of channel NNN :CODE\" with NNN 001-999, "
                              "found \"%s :%s\"",
                              chn, lineno, k, v);
            break;
        }
        if (s->n == cap && (st = tio_grow(s, &cap, err)) != CP_OK)
            break;
        cp_trace_info *ci = &s->info[s->n];
        memset(ci, 0, sizeof *ci);
        tio_text(v, ci->id, sizeof ci->id);
        snprintf(ci->quantity, sizeof ci->quantity, "%s", mme_dimension(ci->id, ""));
        s->line[s->n] = lineno;
        s->num[s->n] = (long)num;
        s->n++;
    }
    /* what each channel's own file says, where it is there */
    for (size_t i = 0; st == CP_OK && i < s->n; i++)
        mme_list_header(s, i);
    free(data);
    if (st == CP_OK && declared >= 0 && (size_t)declared != s->n)
        st = cp_error_set(err, CP_ERR_INPUT,
                          "%s:%d: Number of channels is %ld, but %zu \"Name of channel\" lines "
                          "follow",
                          chn, declared_line, declared, s->n);
    if (st == CP_OK && !s->n)
        st = cp_error_set(err, CP_ERR_INPUT, "%s: lists no channel (\"Name of channel 001 :...\")",
                          chn);
    return st;
}

static cp_status mme_read(const cp_trace_source *s, size_t k, int any, cp_trace *out,
                          cp_error *err)
{
    char file[CP_PATH_MAX + 8];
    snprintf(file, sizeof file, "%s.%03ld", s->stem, s->num[k]);
    if (!tio_exists(file))
        return cp_error_set(err, CP_ERR_INPUT,
                            "%s: channel %s is listed (line %d) but its data file %s is missing",
                            s->path, s->info[k].id, s->line[k], file);
    char *data;
    size_t len;
    cp_status st = tio_read_text(file, "an ISO-MME channel file", &data, &len, err);
    if (st != CP_OK)
        return st;
    mme_hdr h;
    if (mme_peek(file, &h) && h.code[0] && strcmp(h.code, s->info[k].id) != 0) {
        char msg[CP_ERROR_MSG_MAX];
        mme_mismatch(s, k, file, &h, msg, sizeof msg);
        free(data);
        return cp_error_set(err, CP_ERR_INPUT, "%s", msg);
    }
    char unit[32] = "", name[CP_TRACE_TEXT_MAX] = "", ref[64] = "";
    double dt = (double)NAN, t0 = (double)NAN, count = (double)NAN;
    int dt_line = 0, n_line = 0, unit_line = 0, lineno = 0;
    size_t n = 0, cap = 0;
    double *a = NULL;
    char *p = data, *line, *key, *val;
    while (st == CP_OK && (line = tio_next_line(&p))) {
        lineno++;
        char *q = tio_trim(line);
        if (!q[0])
            continue;
        if (!n && strchr(q, ':')) {
            mme_kv(q, &key, &val);
            char text[CP_TRACE_TEXT_MAX];
            tio_text(val, text, sizeof text);
            if (strcasecmp(key, "Unit") == 0) {
                snprintf(unit, sizeof unit, "%s", text);
                unit_line = lineno;
            } else if (strcasecmp(key, "Name of the channel") == 0) {
                snprintf(name, sizeof name, "%s", text);
            } else if (strcasecmp(key, "Reference channel") == 0) {
                snprintf(ref, sizeof ref, "%s", text);
            } else if (strcasecmp(key, "Sampling interval") == 0 ||
                       strcasecmp(key, "Time of first sample") == 0 ||
                       strcasecmp(key, "Number of samples") == 0) {
                double x;
                if (!cp_csv_number(val, 0, &x)) {
                    st = cp_error_set(err, CP_ERR_INPUT, "%s:%d: %s: expected a number, found \"%s\"",
                                      file, lineno, key, val);
                    break;
                }
                if (strcasecmp(key, "Sampling interval") == 0)
                    dt = x, dt_line = lineno;
                else if (strcasecmp(key, "Time of first sample") == 0)
                    t0 = x;
                else
                    count = x, n_line = lineno;
            }
            continue;
        }
        double v;
        if (!cp_csv_number(q, 0, &v)) {
            st = cp_error_set(err, CP_ERR_INPUT,
                              "%s:%d: expected one finite number a line (a sample), found \"%s\"",
                              file, lineno, q);
            break;
        }
        double *na = cp_grow(a, &cap, n + 1, sizeof *na);
        if (!na) {
            st = cp_error_set(err, CP_ERR_NOMEM, "%s: out of memory", file);
            break;
        }
        a = na;
        a[n++] = v;
    }
    free(data);
    if (st == CP_OK && ref[0] && strcasecmp(ref, "implicit") != 0)
        st = cp_error_set(err, CP_ERR_INPUT,
                          "%s: Reference channel is \"%s\"; crashpulse reads an implicit time "
                          "axis only (Reference channel :implicit)",
                          file, ref);
    if (st == CP_OK && !(dt > 0.0))
        st = cp_error_set(err, CP_ERR_INPUT,
                          "%s:%d: expected a Sampling interval > 0 (s), found %s", file,
                          dt_line ? dt_line : 1, dt_line ? "a value that is not" : "none");
    if (st == CP_OK && !isfinite(t0))
        t0 = 0.0; /* NOVALUE: the record starts at time zero */
    if (st == CP_OK && (!isfinite(count) || count != floor(count) || count < 0))
        st = cp_error_set(err, CP_ERR_INPUT, "%s:%d: expected a Number of samples, found none",
                          file, n_line ? n_line : 1);
    if (st == CP_OK && (size_t)count != n)
        st = cp_error_set(err, CP_ERR_INPUT,
                          "%s:%d: %s: Number of samples is %.0f (line %d), found %zu samples",
                          file, lineno, (size_t)count > n ? "truncated" : "too many samples",
                          count, n_line, n);
    if (st == CP_OK) {
        char where[CP_PATH_MAX + 32];
        snprintf(where, sizeof where, "%s:%d", file, unit_line ? unit_line : 1);
        double to_si = 1.0;
        st = tio_accel_unit(where, s->info[k].id, name, unit, any, &to_si, err);
        if (st == CP_OK && (st = cp_trace_alloc(out, n, err)) == CP_OK)
            for (size_t i = 0; i < n; i++)
                out->a[i] = a[i] * to_si;
        snprintf(out->desc, sizeof out->desc, "%s", name);
        snprintf(out->unit, sizeof out->unit, "%s", unit);
    }
    free(a);
    if (st != CP_OK)
        return st;
    snprintf(out->source, sizeof out->source, "%s", file);
    out->t0 = t0;
    out->dt = dt;
    return CP_OK;
}

/* ---- CSV ---------------------------------------------------------------------- */

/* The comment line "# filtered: SAE J211 CFC 60 (ends: reflect); bias: removed"
 * before the header (crashpulse writes it; any CSV may): the samples were
 * filtered at that class already ("filtered: none" for raw samples) and
 * their bias removed ("bias: not removed" or no bias part: kept). */
static cp_status csv_describe(cp_trace_source *s, cp_error *err)
{
    FILE *f = fopen(s->path, "rb");
    if (!f)
        return CP_OK; /* read once already: nothing more to learn */
    char line[1024];
    cp_status st = CP_OK;
    for (int lineno = 1; lineno < s->csv.header_line && fgets(line, sizeof line, f); lineno++) {
        if (!strchr(line, '\n')) { /* a longer line: the rest of it is skipped */
            int ch;
            while ((ch = fgetc(f)) != EOF && ch != '\n')
                ;
        }
        char *q = line;
        if (lineno == 1 && memcmp(q, "\xEF\xBB\xBF", 3) == 0)
            q += 3; /* a byte order mark */
        q = tio_trim(q);
        size_t n = strlen(q);
        while (n > 0 && (q[n - 1] == '\n' || q[n - 1] == '\r'))
            q[--n] = '\0';
        if (q[0] != '#')
            continue;
        q = tio_trim(q + 1);
        if (strncasecmp(q, "filtered:", 9) != 0)
            continue;
        char *v = tio_trim(q + 9);
        char *semi = strchr(v, ';');
        char *rest = semi ? semi + 1 : NULL;
        if (semi)
            *semi = '\0';
        double cfc = -1.0;
        int iso = 0;
        if (strncasecmp(v, "none", 4) == 0) {
            cfc = 0.0;
        } else {
            const char *c = strstr(v, "CFC");
            iso = strstr(v, "ISO 6487") != NULL;
            double x;
            const char *num = c ? c + 3 : NULL;
            if (num && tio_scan(&num, &x) && cp_j211_class_ok(x) &&
                (iso || strstr(v, "SAE J211") || strstr(v, "J211")))
                cfc = x;
        }
        int bias = 0;
        if (rest) {
            char *b = tio_trim(rest);
            if (strncasecmp(b, "bias:", 5) == 0) {
                b = tio_trim(b + 5);
                if (strncasecmp(b, "removed", 7) == 0)
                    bias = 1;
                else if (strncasecmp(b, "not removed", 11) != 0)
                    cfc = -1.0;
            } else {
                cfc = -1.0;
            }
        }
        if (cfc < 0.0) {
            st = cp_error_set(err, CP_ERR_INPUT,
                              "%s:%d: expected \"# filtered: SAE J211 CFC N\" (N 60, 180, 600 "
                              "or 1000; ISO 6487 in place of SAE J211; or none), optionally "
                              "\"; bias: removed\" or \"; bias: not removed\", found \"# %s\"",
                              s->path, lineno, q);
            break;
        }
        if (s->pre_line) {
            st = cp_error_set(err, CP_ERR_INPUT,
                              "%s:%d: a second \"# filtered:\" line (the first is line %d); "
                              "expected one",
                              s->path, lineno, s->pre_line);
            break;
        }
        s->pre_cfc = cfc;
        s->pre_iso = iso;
        s->pre_bias = bias;
        s->pre_line = lineno;
    }
    fclose(f);
    return st;
}

static cp_status csv_open(cp_trace_source *s, cp_error *err)
{
    cp_status st = cp_csv_read(s->path, &s->csv, err);
    if (st != CP_OK)
        return st;
    const cp_csv_column *tc = &s->csv.col[0];
    if (!tc->unit_known || tc->dim != CP_DIM_TIME)
        return cp_error_set(err, CP_ERR_INPUT,
                            "%s:%d: the first column must be the time with its unit, as \"time "
                            "[s]\" or \"time [ms]\"; found \"%s%s%s%s\"",
                            s->path, s->csv.header_line, tc->name, tc->unit[0] ? " [" : "",
                            tc->unit, tc->unit[0] ? "]" : "");
    size_t cap = 0;
    for (size_t i = 1; i < s->csv.ncol; i++) {
        if (s->n == cap && (st = tio_grow(s, &cap, err)) != CP_OK)
            return st;
        cp_trace_info *ci = &s->info[s->n];
        memset(ci, 0, sizeof *ci);
        snprintf(ci->id, sizeof ci->id, "%s", s->csv.col[i].name);
        snprintf(ci->unit, sizeof ci->unit, "%s", s->csv.col[i].unit);
        snprintf(ci->quantity, sizeof ci->quantity, "%s", tio_quantity_of_unit(ci->unit));
        ci->n = s->csv.nrow;
        if (s->csv.nrow >= 2) {
            ci->t0 = tc->v[0];
            ci->dt = (tc->v[s->csv.nrow - 1] - tc->v[0]) / (double)(s->csv.nrow - 1);
        }
        s->line[s->n] = s->csv.header_line;
        s->num[s->n] = (long)i;
        s->n++;
    }
    return csv_describe(s, err);
}

static cp_status csv_trace_read(const cp_trace_source *s, size_t k, int any, cp_trace *out,
                                cp_error *err)
{
    const cp_csv_column *c = &s->csv.col[s->num[k]];
    char where[CP_PATH_MAX + 16];
    snprintf(where, sizeof where, "%s:%d", s->path, s->csv.header_line);
    double to_si;
    cp_status st = tio_accel_unit(where, c->name, "", c->unit, any, &to_si, err);
    if (st != CP_OK)
        return st;
    double t0 = 0.0, dt = 0.0;
    if ((st = tio_even(s->path, s->csv.col[0].v, s->csv.nrow, s->csv.line, 0, &t0, &dt, err)) !=
        CP_OK)
        return st;
    if ((st = cp_trace_alloc(out, s->csv.nrow, err)) != CP_OK)
        return st;
    memcpy(out->a, c->v, s->csv.nrow * sizeof *out->a); /* already SI (as written if unknown) */
    snprintf(out->source, sizeof out->source, "%s", s->path);
    out->filtered_cfc = s->pre_cfc;
    out->filtered_iso = s->pre_iso;
    out->bias_removed = s->pre_bias;
    out->described_line = s->pre_line;
    out->t0 = t0;
    out->dt = dt;
    return CP_OK;
}

/* ---- the source ------------------------------------------------------------------ */

cp_status cp_trace_open(const char *path, cp_trace_source **out, cp_error *err)
{
    *out = NULL;
    if (!path || !path[0])
        return cp_error_set(err, CP_ERR_INPUT, "no trace file given");
    struct stat sb;
    if (stat(path, &sb) != 0)
        return cp_error_set(err, CP_ERR_IO, "%s: no such file or folder", path);
    cp_trace_source *s = calloc(1, sizeof *s);
    if (!s)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory");
    snprintf(s->path, sizeof s->path, "%s", path);
    cp_status st;
    if (S_ISDIR(sb.st_mode) || tio_ends_with(path, ".mme") || tio_ends_with(path, ".chn")) {
        s->fmt = CP_TRACE_MME;
        st = mme_open(s, path, err);
    } else if (tio_ends_with(path, ".ev5")) {
        s->fmt = CP_TRACE_EV5;
        st = ev5_open(s, err);
    } else {
        /* by content: an EV5 description names its sections */
        char *data;
        size_t len;
        st = tio_read_text(path, "a trace (NHTSA EV5, ISO-MME or CSV)", &data, &len, err);
        if (st == CP_OK) {
            int ev5 = strstr(data, "----- INSTRUMENTATION -----") != NULL;
            int chn = strstr(data, "Name of channel") != NULL;
            free(data);
            s->fmt = ev5 ? CP_TRACE_EV5 : chn ? CP_TRACE_MME : CP_TRACE_CSV;
            st = ev5 ? ev5_open(s, err) : chn ? mme_open(s, path, err) : csv_open(s, err);
        }
    }
    if (st != CP_OK) {
        cp_trace_close(s);
        return st;
    }
    *out = s;
    return CP_OK;
}

void cp_trace_close(cp_trace_source *s)
{
    if (!s)
        return;
    free(s->info);
    free(s->line);
    free(s->num);
    free(s->nfp);
    free(s->delt);
    free(s->xfac);
    cp_csv_free(&s->csv);
    free(s);
}

cp_trace_format cp_trace_source_format(const cp_trace_source *s)
{
    return s->fmt;
}

const char *cp_trace_format_name(cp_trace_format f)
{
    return f == CP_TRACE_EV5 ? "NHTSA EV5" : f == CP_TRACE_MME ? "ISO-MME" : "CSV";
}

const char *cp_trace_source_path(const cp_trace_source *s)
{
    return s->path;
}

const char *cp_trace_source_title(const cp_trace_source *s)
{
    return s->title;
}

size_t cp_trace_count(const cp_trace_source *s)
{
    return s->n;
}

const cp_trace_info *cp_trace_info_at(const cp_trace_source *s, size_t i)
{
    return i < s->n ? &s->info[i] : NULL;
}

/* Index of channel in s, or n. */
static size_t tio_find(const cp_trace_source *s, const char *channel)
{
    for (size_t i = 0; i < s->n; i++)
        if (strcmp(s->info[i].id, channel) == 0)
            return i;
    if (s->fmt == CP_TRACE_CSV) {
        int c = cp_csv_find(&s->csv, channel);
        if (c > 0)
            return (size_t)c - 1;
        return s->n;
    }
    for (size_t i = 0; i < s->n; i++)
        if (strcasecmp(s->info[i].id, channel) == 0)
            return i;
    double num; /* "093" for 93, "001" for channel 1 of a .chn */
    if (cp_csv_number(channel, 0, &num) && num == floor(num))
        for (size_t i = 0; i < s->n; i++)
            if (s->num[i] == (long)num)
                return i;
    return s->n;
}

static cp_status tio_read(const cp_trace_source *s, const char *channel, int any,
                         cp_trace *out, cp_error *err)
{
    size_t k = tio_find(s, channel);
    if (k == s->n) {
        char some[256] = "";
        size_t o = 0;
        for (size_t i = 0; i < s->n && i < 8 && o + 70 < sizeof some; i++)
            o += (size_t)snprintf(some + o, sizeof some - o, "%s%s", i ? ", " : "",
                                  s->info[i].id);
        return cp_error_set(err, CP_ERR_INPUT,
                            "%s: no channel '%s' (%zu channels: %s%s; crashpulse trace %s --list "
                            "shows them)",
                            s->path, channel, s->n, some, s->n > 8 ? ", ..." : "", s->path);
    }
    cp_trace_free(out);
    cp_trace_init(out);
    cp_status st = s->fmt == CP_TRACE_EV5   ? ev5_read(s, k, any, out, err)
                   : s->fmt == CP_TRACE_MME ? mme_read(s, k, any, out, err)
                                            : csv_trace_read(s, k, any, out, err);
    if (st != CP_OK) {
        cp_trace_free(out);
        return st;
    }
    snprintf(out->channel, sizeof out->channel, "%s", s->info[k].id);
    if (!out->desc[0])
        snprintf(out->desc, sizeof out->desc, "%s", s->info[k].desc);
    if (!out->unit[0])
        snprintf(out->unit, sizeof out->unit, "%s", s->info[k].unit);
    return CP_OK;
}

cp_status cp_trace_read(const cp_trace_source *s, const char *channel, cp_trace *out,
                        cp_error *err)
{
    return tio_read(s, channel, 0, out, err);
}

cp_status cp_trace_read_any(const cp_trace_source *s, const char *channel, cp_trace *out,
                            cp_error *err)
{
    return tio_read(s, channel, 1, out, err);
}

/* ---- the measured test of a case ---------------------------------------------------- */

static void tio_channel_words(char *buf, size_t n, const char *who, const cp_pulse *p)
{
    size_t len = strlen(buf);
    snprintf(buf + len, n - len, "%s%s channel %s%s%s%s%s", len ? "; " : "", who, p->channel,
             p->desc[0] ? " (" : "", p->desc, p->desc[0] ? ")" : "",
             p->inverted ? ", sign inverted (its x axis points backward)" : "");
}

cp_status cp_measured_load(const cp_case *c, cp_measured *m, cp_error *err)
{
    const cp_experiment *x = &c->experiment;
    cp_trace_source *src;
    cp_status st = cp_trace_open(x->trace, &src, err);
    if (st != CP_OK)
        return cp_error_prefix(err, "experiment.trace: ");
    cp_pulse_opts o;
    cp_pulse_opts_default(&o);
    if (x->cfc.set)
        o.cfc = x->cfc.value, o.cfc_set = 1;
    cp_trace tr[2];
    cp_trace_init(&tr[0]);
    cp_trace_init(&tr[1]);
    const char *ch[2] = {x->struck_channel, x->striking_channel};
    const int inv[2] = {x->struck_invert, x->striking_invert};
    double t0 = 0.0;
    int t0_src = 1, have_t0 = 0;
    for (int v = 0; v < 2 && st == CP_OK; v++) {
        if (!ch[v][0])
            continue;
        if ((st = cp_trace_read(src, ch[v], &tr[v], err)) != CP_OK)
            break;
        cp_pulse_opts ov = o;
        ov.invert = inv[v];
        if (x->t0.set) {
            ov.t0_set = 1;
            ov.t0 = x->t0.value;
        }
        double tv;
        int sv;
        if ((st = cp_pulse_first_contact(&tr[v], &ov, &tv, &sv, err)) != CP_OK)
            break;
        /* one first contact for the test: the earlier of the channels' */
        if (!have_t0) {
            t0 = tv;
            t0_src = sv;
        } else {
            if (tv < t0)
                t0 = tv;
            if (sv > t0_src)
                t0_src = sv;
        }
        have_t0 = 1;
    }
    for (int v = 0; v < 2 && st == CP_OK; v++) {
        if (!ch[v][0])
            continue;
        cp_pulse_opts ov = o;
        ov.invert = inv[v];
        ov.t0_set = 1;
        ov.t0 = t0;
        cp_pulse *p = v == 0 ? &m->p1 : &m->p2;
        if ((st = cp_pulse_make(&tr[v], &ov, p, err)) != CP_OK)
            break;
        p->t0_source = t0_src;
        if (v == 0)
            m->have1 = 1;
        else
            m->have2 = 1;
    }
    if (st == CP_OK && ((m->have1 && m->have2) || (m->have1 && x->striking_barrier) ||
                        (m->have2 && x->struck_barrier))) {
        st = cp_pulse_pair_make(m->have1 ? &m->p1 : NULL, m->have2 ? &m->p2 : NULL,
                                c->struck.mass, c->striking.mass, c->struck.speed,
                                c->striking.speed, &m->pair, err);
        m->have_pair = st == CP_OK;
    }
    if (st == CP_OK) {
        char chans[700] = "";
        if (m->have1)
            tio_channel_words(chans, sizeof chans, "struck car", &m->p1);
        if (m->have2)
            tio_channel_words(chans, sizeof chans, "striking car", &m->p2);
        const cp_pulse *p = m->have1 ? &m->p1 : &m->p2;
        char filt[160];
        if (p->prefiltered)
            snprintf(filt, sizeof filt,
                     "filtered with %s CFC %g before the file was written (as it says), not "
                     "filtered again",
                     cp_j211_variant_name(p->variant), p->cfc);
        else if (p->cfc > 0)
            snprintf(filt, sizeof filt, "filtered with %s CFC %g (forward and backward, ends: %s)",
                     cp_j211_variant_name(p->variant), p->cfc, cp_filter_ends_name(p->ends));
        else
            snprintf(filt, sizeof filt, "unfiltered");
        char bias[160];
        if (p->prebiased)
            snprintf(bias, sizeof bias, "bias removed before the file was written (as it says)");
        else if (p->n_bias)
            snprintf(bias, sizeof bias, "bias removed as the mean of %zu pre-trigger samples",
                     p->n_bias);
        else
            snprintf(bias, sizeof bias, "no pre-trigger samples, so no bias removed");
        const char *t0w = t0_src == 0   ? "first contact as the case gives it"
                          : t0_src == 1 ? "first contact at the record's time zero"
                                        : "first contact detected where the pulse begins";
        /* the file by its name: where it lies and its SHA-256 are the
         * report's provenance table's to give */
        const char *path = cp_trace_source_path(src), *slash = strrchr(path, '/');
        const char *bar = m->have_pair && m->pair.barrier
                              ? m->pair.barrier == 1
                                    ? "; the struck body is a rigid barrier fixed at rest "
                                      "(experiment.struck.barrier), so the test's Δt and e come "
                                      "from the striking car alone"
                                    : "; the striking body is a rigid barrier fixed at rest "
                                      "(experiment.striking.barrier), so the test's Δt and e "
                                      "come from the struck car alone"
                              : "";
        snprintf(m->note, sizeof m->note, "Measured pulses from %s (%s): %s; %s; %s; %s%s.",
                 slash ? slash + 1 : path, cp_trace_format_name(cp_trace_source_format(src)),
                 chans, filt, bias, t0w, bar);
    }
    cp_trace_free(&tr[0]);
    cp_trace_free(&tr[1]);
    cp_trace_close(src);
    if (st != CP_OK) {
        cp_measured_free(m);
        cp_measured_init(m);
        return cp_error_prefix(err, "experiment.trace: ");
    }
    return CP_OK;
}

unsigned cp_measured_fill_experiment(const cp_measured *m, cp_case *c)
{
    cp_experiment *x = &c->experiment;
    unsigned got = 0;
    double dv1 = (double)NAN, dv2 = (double)NAN, dt = (double)NAN, e = (double)NAN;
    if (m->have_pair) {
        /* a barrier's speed change is not measured: it is 0 by assumption */
        if (m->pair.barrier != 1)
            dv1 = m->pair.dv1;
        if (m->pair.barrier != 2)
            dv2 = m->pair.dv2;
        if (m->pair.ended) {
            dt = m->pair.dt;
            e = m->pair.e;
        }
    } else if (m->have1) {
        dv1 = m->p1.dv_end;
        dt = m->p1.duration;
    } else if (m->have2) {
        dv2 = m->p2.dv_end;
        dt = m->p2.duration;
    }
    if (!x->dv1.set && isfinite(dv1)) {
        x->dv1.set = 1, x->dv1.value = dv1;
        got |= 1;
    }
    if (!x->dv2.set && isfinite(dv2)) {
        x->dv2.set = 1, x->dv2.value = dv2;
        got |= 2;
    }
    if (!x->dt.set && isfinite(dt) && dt > 0) {
        x->dt.set = 1, x->dt.value = dt;
        got |= 4;
    }
    if (!x->e.set && isfinite(e)) {
        x->e.set = 1, x->e.value = e;
        got |= 8;
    }
    return got;
}
