/* uncparse.c — the [uncertainty] section of a case (uncparse.h).
 *
 *     NAME(ARG, ARG, ...) [in [LO, HI]]
 *
 * with NAME one of normal, uniform, triangular, lognormal, fixed and each
 * ARG "<number> [unit]" read by cp_units_parse with the key's dimension
 * (so "1.08 m/s", "3.9 km/h" and a bare SI number all work). Parameters
 * with the wrong unit, a bad count of parameters, sd <= 0 and empty
 * truncation ranges are errors naming file:line and the key.
 */
#include "crashpulse/uncparse.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define UP_ARG_MAX 96
#define UP_EXPECTED                                                                        \
    "expected a distribution normal(mean, sd), uniform(lo, hi), triangular(lo, mode, hi), " \
    "lognormal(median, factor) or fixed(value), optionally followed by 'in [lo, hi]'"

static const struct {
    const char *name;
    cp_dist_kind kind;
    int nargs;
    const char *form;
} up_kinds[] = {
    {"normal", CP_DIST_NORMAL, 2, "normal(mean, sd)"},
    {"uniform", CP_DIST_UNIFORM, 2, "uniform(lo, hi)"},
    {"triangular", CP_DIST_TRIANGULAR, 3, "triangular(lo, mode, hi)"},
    {"lognormal", CP_DIST_LOGNORMAL, 2, "lognormal(median, factor)"},
    {"fixed", CP_DIST_FIXED, 1, "fixed(value)"},
};
#define UP_NKINDS (sizeof up_kinds / sizeof up_kinds[0])

static const char *up_skip(const char *p)
{
    while (*p && isspace((unsigned char)*p))
        p++;
    return p;
}

/* Split "a, b, c" (the text between brackets, [s, e)) into at most max
 * trimmed arguments. Returns the count, or -1 when one is too long. */
static int up_split(const char *s, const char *e, char args[][UP_ARG_MAX], int max)
{
    int n = 0;
    const char *p = s;
    for (;;) {
        const char *c = p;
        while (c < e && *c != ',')
            c++;
        const char *a = p, *b = c;
        while (a < b && isspace((unsigned char)*a))
            a++;
        while (b > a && isspace((unsigned char)b[-1]))
            b--;
        if (n < max) {
            if ((size_t)(b - a) >= UP_ARG_MAX)
                return -1;
            memcpy(args[n], a, (size_t)(b - a));
            args[n][b - a] = '\0';
        }
        n++;
        if (c >= e)
            break;
        p = c + 1;
    }
    return n;
}

static cp_status up_number(const char *arg, cp_dim dim, double g, const char *what,
                           double *v, cp_error *err)
{
    if (!arg[0])
        return cp_error_set(err, CP_ERR_INPUT, "%s is missing", what);
    cp_error e;
    if (cp_units_parse(arg, dim, g, v, &e) != CP_OK)
        return cp_error_set(err, CP_ERR_INPUT, "%s: %s", what, e.msg);
    return CP_OK;
}

cp_status cp_unc_parse_dist(const char *text, cp_dim dim, double g, cp_dist *out,
                            cp_error *err)
{
    memset(out, 0, sizeof *out);
    if (!text)
        text = "";
    const char *p = up_skip(text);
    size_t k;
    size_t nl = 0;
    while (isalpha((unsigned char)p[nl]))
        nl++;
    for (k = 0; k < UP_NKINDS; k++)
        if (strlen(up_kinds[k].name) == nl && strncmp(p, up_kinds[k].name, nl) == 0)
            break;
    if (k == UP_NKINDS || up_skip(p + nl)[0] != '(')
        return cp_error_set(err, CP_ERR_INPUT, "%s; found \"%s\"", UP_EXPECTED, text);
    const char *open = up_skip(p + nl);
    const char *close = strchr(open, ')');
    if (!close)
        return cp_error_set(err, CP_ERR_INPUT, "%s: missing ')' in \"%s\"", up_kinds[k].form,
                            text);
    char args[4][UP_ARG_MAX];
    int na = up_split(open + 1, close, args, 4);
    if (na < 0)
        return cp_error_set(err, CP_ERR_INPUT, "a parameter is too long in \"%s\"", text);
    if (na != up_kinds[k].nargs)
        return cp_error_set(err, CP_ERR_INPUT, "%s takes %d parameter%s, found %d in \"%s\"",
                            up_kinds[k].form, up_kinds[k].nargs,
                            up_kinds[k].nargs == 1 ? "" : "s", na, text);
    out->kind = up_kinds[k].kind;
    static const char *const names[][3] = {
        {"value", "", ""},     {"mean", "sd", ""},  {"lo", "hi", ""},
        {"lo", "mode", "hi"}, {"median", "factor", ""},
    };
    cp_status st;
    for (int i = 0; i < na; i++) {
        /* a lognormal's factor is a ratio */
        cp_dim d = out->kind == CP_DIST_LOGNORMAL && i == 1 ? CP_DIM_NONE : dim;
        char what[64];
        snprintf(what, sizeof what, "%s: %s", up_kinds[k].form, names[out->kind][i]);
        if ((st = up_number(args[i], d, g, what, &out->p[i], err)) != CP_OK)
            return st;
    }
    const char *q = up_skip(close + 1);
    if (*q) {
        if (strncmp(q, "in", 2) != 0 || (q[2] && !isspace((unsigned char)q[2]) && q[2] != '['))
            return cp_error_set(err, CP_ERR_INPUT,
                                "unexpected text \"%s\" after %s: expected nothing or "
                                "'in [lo, hi]'", q, up_kinds[k].form);
        q = up_skip(q + 2);
        if (*q != '[')
            return cp_error_set(err, CP_ERR_INPUT, "'in' must be followed by [lo, hi], found \"%s\"",
                                q);
        const char *rb = strchr(q, ']');
        if (!rb)
            return cp_error_set(err, CP_ERR_INPUT, "in [lo, hi]: missing ']' in \"%s\"", text);
        if (*up_skip(rb + 1))
            return cp_error_set(err, CP_ERR_INPUT, "unexpected text \"%s\" after 'in [lo, hi]'",
                                up_skip(rb + 1));
        char r[3][UP_ARG_MAX];
        int nr = up_split(q + 1, rb, r, 3);
        if (nr != 2)
            return cp_error_set(err, CP_ERR_INPUT, "in [lo, hi] takes two bounds, found %d in "
                                "\"%s\"", nr < 0 ? 0 : nr, text);
        if ((st = up_number(r[0], dim, g, "in [lo, hi]: lo", &out->lo, err)) != CP_OK ||
            (st = up_number(r[1], dim, g, "in [lo, hi]: hi", &out->hi, err)) != CP_OK)
            return st;
        out->truncated = 1;
    }
    return cp_dist_prepare(out, err);
}

/* ---- the section ------------------------------------------------------------- */

cp_dim cp_unc_key_dim(cp_unc_key k)
{
    switch (k) {
    case CP_UNC_STRUCK_MASS:
    case CP_UNC_STRIKING_MASS: return CP_DIM_MASS;
    case CP_UNC_STRUCK_WEIGHT:
    case CP_UNC_STRIKING_WEIGHT: return CP_DIM_FORCE;
    case CP_UNC_STRUCK_SPEED:
    case CP_UNC_STRIKING_SPEED: return CP_DIM_SPEED;
    case CP_UNC_CONTACT_K: return CP_DIM_STIFFNESS;
    case CP_UNC_CONTACT_CD: return CP_DIM_DAMPING;
    case CP_UNC_TARGET_DT: return CP_DIM_TIME;
    default: return CP_DIM_NONE;
    }
}

/* Whether the text of a distribution uses a unit anywhere: every number
 * parses as a bare number when it does not. */
static int up_has_unit(const char *text)
{
    const char *o = strchr(text, '(');
    if (!o)
        return 0;
    const char *e = text + strlen(text);
    for (const char *p = o + 1; p < e;) {
        while (p < e && (*p == ' ' || *p == ',' || *p == '(' || *p == ')' || *p == '[' ||
                         *p == ']' || *p == '\t'))
            p++;
        if (strncmp(p, "in ", 3) == 0 || strncmp(p, "in[", 3) == 0) {
            p += 2;
            continue;
        }
        const char *s = p;
        while (p < e && *p != ',' && *p != ')' && *p != ']')
            p++;
        char arg[UP_ARG_MAX];
        size_t n = (size_t)(p - s) < sizeof arg - 1 ? (size_t)(p - s) : sizeof arg - 1;
        memcpy(arg, s, n);
        arg[n] = '\0';
        while (n > 0 && isspace((unsigned char)arg[n - 1]))
            arg[--n] = '\0';
        double v;
        if (n > 0 && cp_units_parse(arg, CP_DIM_NONE, CP_G_STANDARD, &v, NULL) != CP_OK)
            return 1;
    }
    return 0;
}

static cp_status up_where(cp_error *err, const char *path, int line, const char *key)
{
    if (line > 0)
        return cp_error_prefix(err, "%s:%d: uncertainty.%s: ", path ? path : "case", line, key);
    return cp_error_prefix(err, "--set uncertainty.%s: ", key);
}

static void up_key_list(char *buf, size_t n)
{
    size_t o = 0;
    buf[0] = '\0';
    for (int k = 0; k < CP_UNC_KEY_COUNT && o + 1 < n; k++) {
        int w = snprintf(buf + o, n - o, "%s%s", k ? ", " : "", cp_unc_key_name((cp_unc_key)k));
        if (w < 0)
            break;
        o += (size_t)w;
    }
}

/* "123" as a whole number in [lo, hi]. */
static int up_whole(const char *s, unsigned long long lo, unsigned long long hi,
                    unsigned long long *v)
{
    s = up_skip(s);
    if (!isdigit((unsigned char)*s))
        return -1;
    errno = 0;
    char *end;
    unsigned long long x = strtoull(s, &end, 10);
    if (errno || *up_skip(end) || x < lo || x > hi)
        return -1;
    *v = x;
    return 0;
}

cp_status cp_unc_parse_lines(const char *lines, const char *path, const cp_case *c,
                             cp_unc_spec *out, cp_error *err)
{
    memset(out, 0, sizeof *out);
    out->samples = CP_UNC_DEFAULT_SAMPLES;
    out->seed = CP_UNC_DEFAULT_SEED;
    if (!lines)
        return CP_OK;
    int have_mass[2] = {0, 0};
    int line_dt = 0, line_e = 0, line_kcd = 0;
    const char *kcd = NULL;
    for (const char *l = lines; *l;) {
        const char *nl = strchr(l, '\n');
        size_t len = nl ? (size_t)(nl - l) : strlen(l);
        char buf[1200];
        if (len >= sizeof buf)
            return cp_error_set(err, CP_ERR_INPUT, "%s: an [uncertainty] line is too long",
                                path ? path : "case");
        memcpy(buf, l, len);
        buf[len] = '\0';
        l += len + (nl ? 1 : 0);
        if (!buf[0])
            continue;
        char *t1 = strchr(buf, '\t');
        char *t2 = t1 ? strchr(t1 + 1, '\t') : NULL;
        if (!t1 || !t2)
            return cp_error_set(err, CP_ERR_INPUT, "%s: malformed [uncertainty] entry \"%s\"",
                                path ? path : "case", buf);
        *t1 = *t2 = '\0';
        const char *key = t1 + 1, *value = t2 + 1;
        unsigned long long ln;
        int line = up_whole(buf, 0, 100000000ULL, &ln) == 0 ? (int)ln : 0;
        unsigned long long v;
        if (strcmp(key, "samples") == 0) {
            if (up_whole(value, 1, (unsigned long long)CP_UNC_MAX_SAMPLES, &v) != 0) {
                cp_error_set(err, CP_ERR_INPUT,
                             "expected a whole number of samples from 1 to %ld, found \"%s\"",
                             CP_UNC_MAX_SAMPLES, value);
                return up_where(err, path, line, key);
            }
            out->samples = (long)v;
            continue;
        }
        if (strcmp(key, "seed") == 0) {
            if (up_whole(value, 0, 9007199254740991ULL, &v) != 0) {
                cp_error_set(err, CP_ERR_INPUT,
                             "expected a whole number from 0 to 2^53 - 1, found \"%s\"", value);
                return up_where(err, path, line, key);
            }
            out->seed = (uint64_t)v;
            continue;
        }
        int k = cp_unc_key_find(key);
        if (k < 0) {
            char keys[600];
            up_key_list(keys, sizeof keys);
            cp_error_set(err, CP_ERR_INPUT,
                         "not an input that can be uncertain (expected samples, seed or one "
                         "of %s)", keys);
            return up_where(err, path, line, key);
        }
        if (out->n >= CP_UNC_MAX_INPUTS) {
            cp_error_set(err, CP_ERR_INPUT, "at most %d uncertain inputs", CP_UNC_MAX_INPUTS);
            return up_where(err, path, line, key);
        }
        for (size_t i = 0; i < out->n; i++)
            if (out->in[i].key == (cp_unc_key)k) {
                cp_error_set(err, CP_ERR_INPUT, "duplicate key (first given at line %d)",
                             out->in[i].line);
                return up_where(err, path, line, key);
            }
        int veh = k <= CP_UNC_STRUCK_BRAKE ? 0 : 1;
        if (k == CP_UNC_STRUCK_MASS || k == CP_UNC_STRUCK_WEIGHT || k == CP_UNC_STRIKING_MASS ||
            k == CP_UNC_STRIKING_WEIGHT) {
            if (have_mass[veh]) {
                cp_error_set(err, CP_ERR_INPUT,
                             "the %s car's mass is already uncertain; give one of mass or "
                             "weight", veh ? "striking" : "struck");
                return up_where(err, path, line, key);
            }
            have_mass[veh] = 1;
        }
        cp_unc_input *in = &out->in[out->n];
        in->key = (cp_unc_key)k;
        in->line = line;
        snprintf(in->text, sizeof in->text, "%s", value);
        if (strlen(value) >= sizeof in->text) {
            cp_error_set(err, CP_ERR_INPUT, "distribution text longer than %d characters",
                         CP_UNC_TEXT_MAX - 1);
            return up_where(err, path, line, key);
        }
        if (cp_unc_parse_dist(value, cp_unc_key_dim(in->key), c->g, &in->dist, err) != CP_OK)
            return up_where(err, path, line, key);
        /* units of k and cd name a = 1 and b = c = 1 (as in [contact]) */
        if (k == CP_UNC_CONTACT_K && up_has_unit(value) && c->contact.a != 1.0) {
            cp_error_set(err, CP_ERR_INPUT,
                         "a unit of stiffness holds for a = 1; with a = %g give k as bare SI "
                         "numbers in N/m^a", c->contact.a);
            return up_where(err, path, line, key);
        }
        if (k == CP_UNC_CONTACT_CD && up_has_unit(value) &&
            (c->contact.b != 1.0 || c->contact.c != 1.0)) {
            cp_error_set(err, CP_ERR_INPUT,
                         "a unit of damping holds for b = c = 1; with b = %g, c = %g give cd "
                         "as bare SI numbers in N s^b/m^(b+c)", c->contact.b, c->contact.c);
            return up_where(err, path, line, key);
        }
        if (k == CP_UNC_TARGET_DT)
            line_dt = line ? line : -1;
        if (k == CP_UNC_TARGET_E)
            line_e = line ? line : -1;
        if (k == CP_UNC_CONTACT_K || k == CP_UNC_CONTACT_CD) {
            line_kcd = line ? line : -1;
            kcd = cp_unc_key_name(in->key);
        }
        out->n++;
    }
    /* exponents with units of k, cd given in the section before them */
    for (size_t i = 0; i < out->n; i++) {
        cp_unc_key k = out->in[i].key;
        int exps = 0;
        for (size_t j = 0; j < out->n; j++)
            exps |= out->in[j].key >= CP_UNC_CONTACT_A && out->in[j].key <= CP_UNC_CONTACT_D;
        if ((k == CP_UNC_CONTACT_K || k == CP_UNC_CONTACT_CD) && exps &&
            up_has_unit(out->in[i].text)) {
            cp_error_set(err, CP_ERR_INPUT,
                         "an exponent is uncertain, so the unit of %s would change with it: "
                         "give it as bare SI numbers", cp_unc_key_name(k));
            return up_where(err, path, out->in[i].line, cp_unc_key_name(k));
        }
    }
    if ((line_dt != 0) != (line_e != 0)) {
        int line = line_dt ? line_dt : line_e;
        cp_error_set(err, CP_ERR_INPUT,
                     "target mode needs both targets.dt and targets.e (write fixed(VALUE) for "
                     "one that is known)");
        return up_where(err, path, line < 0 ? 0 : line, line_dt ? "targets.dt" : "targets.e");
    }
    out->target_mode = line_dt != 0;
    if (out->target_mode && line_kcd != 0) {
        cp_error_set(err, CP_ERR_INPUT,
                     "in target mode each sample's k and cd are fitted to its drawn targets; "
                     "remove the distribution of %s", kcd);
        return up_where(err, path, line_kcd < 0 ? 0 : line_kcd, kcd);
    }
    return CP_OK;
}

cp_status cp_unc_parse_case(const cp_case *c, const char *path, cp_unc_spec *out, cp_error *err)
{
    return cp_unc_parse_lines(c->uncertainty, path, c, out, err);
}

int cp_unc_case_has(const cp_case *c)
{
    for (const char *l = c->uncertainty; *l;) {
        const char *t1 = strchr(l, '\t');
        if (!t1)
            return 0;
        const char *t2 = strchr(t1 + 1, '\t');
        if (!t2)
            return 0;
        size_t kl = (size_t)(t2 - t1 - 1);
        if (!(kl == 7 && strncmp(t1 + 1, "samples", 7) == 0) &&
            !(kl == 4 && strncmp(t1 + 1, "seed", 4) == 0))
            return 1;
        const char *nl = strchr(t2, '\n');
        if (!nl)
            return 0;
        l = nl + 1;
    }
    return 0;
}
