/*
 * style.c — built-in figure styles and style files (style.h).
 *
 * The print style's cycles are chosen so that 8 series differ in both their
 * dash pattern and their marker (8 dashes would need patterns too alike to
 * tell apart, so 6 dashes and 8 markers, and the first 8 pairs are all
 * different), and alternate black with a mid grey that stays readable on
 * a laser print (luminance 0.45).
 */
#include "crashpulse/style.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ini.h>

#include "crashpulse/fileio.h"

static const unsigned tab10[10] = {0x1f77b4, 0xff7f0e, 0x2ca02c, 0xd62728, 0x9467bd,
                                   0x8c564b, 0xe377c2, 0x7f7f7f, 0xbcbd22, 0x17becf};

static cp_color rgb_hex(unsigned c)
{
    cp_color out = {((c >> 16) & 0xff) / 255.0, ((c >> 8) & 0xff) / 255.0, (c & 0xff) / 255.0,
                    1.0};
    return out;
}

static void set_tab10(cp_style *s)
{
    for (size_t i = 0; i < 10; i++)
        s->colors[i] = rgb_hex(tab10[i]);
    s->n_colors = 10;
}

static void set_gray(cp_style *s)
{
    s->colors[0] = (cp_color){0, 0, 0, 1};
    s->colors[1] = (cp_color){0.45, 0.45, 0.45, 1};
    s->n_colors = 2;
}

static void base_default(cp_style *s)
{
    memset(s, 0, sizeof *s);
    snprintf(s->name, sizeof s->name, "default");
    s->font_size = 0.0;
    s->line_width = 1.5;
    s->axes_width = 0.8;
    set_tab10(s);
    const cp_line_style d[4] = {CP_LINE_SOLID, CP_LINE_DASHED, CP_LINE_DOTTED, CP_LINE_DASHDOT};
    memcpy(s->dashes, d, sizeof d);
    s->n_dashes = 4;
    s->markers[0] = CP_MARKER_NONE;
    s->n_markers = 1;
    s->marker_size = 5.0;
    s->markers_per_line = 10;
    s->grid = 1;
    s->legend = CP_LEGEND_BEST;
    s->caption = 1;
    s->background = (cp_color){1, 1, 1, 1};
}

cp_status cp_style_builtin(const char *name, cp_style *out, cp_error *err)
{
    cp_style s;
    base_default(&s);
    if (!name || strcmp(name, "default") == 0) {
        /* as set */
    } else if (strcmp(name, "paper") == 0) {
        s.font_size = 8.0;
        s.line_width = 1.0;
        s.axes_width = 0.6;
        s.marker_size = 3.5;
        s.caption = 0;
    } else if (strcmp(name, "print") == 0) {
        s.font_size = 8.0;
        s.line_width = 1.0;
        s.axes_width = 0.6;
        set_gray(&s);
        s.grayscale = 1;
        const cp_line_style d[6] = {CP_LINE_SOLID,   CP_LINE_DASHED,   CP_LINE_DOTTED,
                                    CP_LINE_DASHDOT, CP_LINE_LONGDASH, CP_LINE_DASHDOTDOT};
        memcpy(s.dashes, d, sizeof d);
        s.n_dashes = 6;
        const cp_marker m[8] = {CP_MARKER_NONE,    CP_MARKER_CIRCLE, CP_MARKER_SQUARE,
                                CP_MARKER_TRIANGLE, CP_MARKER_DIAMOND, CP_MARKER_DOWN,
                                CP_MARKER_PLUS,    CP_MARKER_CROSS};
        memcpy(s.markers, m, sizeof m);
        s.n_markers = 8;
        s.marker_size = 4.0;
        s.markers_per_line = 8;
        s.caption = 0;
    } else if (strcmp(name, "slides") == 0) {
        s.font_size = 14.0;
        s.line_width = 2.5;
        s.axes_width = 1.2;
        s.marker_size = 7.0;
    } else {
        return cp_error_set(err, CP_ERR_INPUT,
                            "style '%s': expected default, paper, print, slides or the path of "
                            "a style file (.ini)",
                            name);
    }
    snprintf(s.name, sizeof s.name, "%s", name ? name : "default");
    *out = s;
    return CP_OK;
}

cp_color cp_style_color(const cp_style *s, cp_color c)
{
    if (!s || !s->grayscale)
        return c;
    /* Rec. 709 luma weights on the sRGB components: what a monochrome
     * printer driver does, close enough for telling lines apart. */
    double y = 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b;
    cp_color out = {y, y, y, c.a};
    return out;
}

cp_series_style cp_style_series(const cp_style *s, size_t i)
{
    cp_style def;
    if (!s) {
        base_default(&def);
        s = &def;
    }
    cp_series_style st = cp_series_style_default(i);
    st.color = cp_style_color(s, s->colors[i % (s->n_colors ? s->n_colors : 1)]);
    st.line = s->n_dashes ? s->dashes[i % s->n_dashes] : CP_LINE_SOLID;
    st.marker = s->n_markers ? s->markers[i % s->n_markers] : CP_MARKER_NONE;
    st.width = s->line_width;
    st.marker_size = s->marker_size;
    return st;
}

static size_t gcd(size_t a, size_t b)
{
    while (b) {
        size_t t = a % b;
        a = b;
        b = t;
    }
    return a;
}

size_t cp_style_distinct(const cp_style *s)
{
    size_t l = 1, lens[3] = {s->n_colors, s->n_dashes, s->n_markers};
    for (int k = 0; k < 3; k++) {
        size_t n = lens[k] ? lens[k] : 1;
        l = l / gcd(l, n) * n;
        if (l > 64)
            return 64;
    }
    return l;
}

/* --- names ----------------------------------------------------------------- */

static const char *const legend_names[] = {"best",       "none",        "upper-right",
                                           "upper-left", "lower-left",  "lower-right",
                                           "outside"};
static const char *const dash_names[] = {"solid",    "dashed",   "dotted",
                                         "dashdot",  "longdash", "dashdotdot"};
static const char *const marker_names[] = {"none",    "circle", "square", "triangle",
                                           "diamond", "down",   "plus",   "cross"};

cp_status cp_legend_parse(const char *text, cp_legend_loc *loc, cp_error *err)
{
    for (size_t i = 0; text && i < sizeof legend_names / sizeof *legend_names; i++)
        if (strcmp(text, legend_names[i]) == 0) {
            *loc = (cp_legend_loc)i;
            return CP_OK;
        }
    return cp_error_set(err, CP_ERR_INPUT,
                        "legend '%s': expected best, upper-right, upper-left, lower-left, "
                        "lower-right, outside or none",
                        text ? text : "");
}

const char *cp_legend_name(cp_legend_loc loc)
{
    return (unsigned)loc < sizeof legend_names / sizeof *legend_names ? legend_names[loc]
                                                                      : "best";
}

const char *cp_line_style_name(cp_line_style ls)
{
    return (unsigned)ls < sizeof dash_names / sizeof *dash_names ? dash_names[ls] : "solid";
}

const char *cp_marker_name(cp_marker m)
{
    return (unsigned)m < sizeof marker_names / sizeof *marker_names ? marker_names[m] : "none";
}

/* --- style files ----------------------------------------------------------- */

typedef struct parse_ctx {
    const char *next; /* the text not yet read */
    int line;         /* number of the line last read */
    cp_style s;
    const char *source;
    cp_error *err;
    int failed;
    int seen_key; /* a key before based_on would be overwritten by it */
} parse_ctx;

static int fail_at(parse_ctx *c, int line, const char *key, const char *expected,
                   const char *found)
{
    if (!c->failed)
        cp_error_set(c->err, CP_ERR_INPUT, "%s:%d: style.%s: expected %s, found '%s'",
                     c->source, line, key, expected, found);
    c->failed = 1;
    return 0;
}

static int parse_num(const char *v, double lo, double hi, double *out)
{
    /* strtod follows the locale's decimal point, but crashpulse never calls
     * setlocale, so the "C" locale's '.' is the one in force. */
    char *end = NULL;
    errno = 0;
    double d = strtod(v, &end);
    if (end == v || *end != '\0' || errno != 0 || !isfinite(d) || d < lo || d > hi)
        return -1;
    *out = d;
    return 0;
}

static int parse_bool(const char *v, int *out)
{
    if (!strcmp(v, "yes") || !strcmp(v, "on") || !strcmp(v, "true") || !strcmp(v, "1"))
        *out = 1;
    else if (!strcmp(v, "no") || !strcmp(v, "off") || !strcmp(v, "false") || !strcmp(v, "0"))
        *out = 0;
    else
        return -1;
    return 0;
}

static int parse_color(const char *v, cp_color *c)
{
    if (v[0] != '#' || strlen(v) != 7)
        return -1;
    for (int i = 1; i < 7; i++)
        if (!isxdigit((unsigned char)v[i]))
            return -1;
    *c = rgb_hex((unsigned)strtoul(v + 1, NULL, 16));
    return 0;
}

/* Split a comma-separated list into trimmed items; calls fn for each.
 * Returns the count, or -1 when an item is empty or there are too many. */
static int each_item(const char *v, char items[CP_STYLE_MAX_CYCLE][32])
{
    int n = 0;
    const char *p = v;
    for (;;) {
        while (*p == ' ' || *p == '\t')
            p++;
        const char *e = p;
        while (*e && *e != ',')
            e++;
        const char *t = e;
        while (t > p && (t[-1] == ' ' || t[-1] == '\t'))
            t--;
        if (t == p || n >= CP_STYLE_MAX_CYCLE || (size_t)(t - p) >= 32)
            return -1;
        memcpy(items[n], p, (size_t)(t - p));
        items[n][t - p] = '\0';
        n++;
        if (!*e)
            return n;
        p = e + 1;
    }
}

static int find_name(const char *v, const char *const *names, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (strcmp(v, names[i]) == 0)
            return (int)i;
    return -1;
}

/* fgets over the text, counting lines: this libinih gives the handler no
 * line number. */
static char *read_line(char *str, int num, void *stream)
{
    parse_ctx *c = stream;
    if (!*c->next || num < 2)
        return NULL;
    int n = 0;
    while (c->next[0] && n < num - 1) {
        char ch = *c->next++;
        str[n++] = ch;
        if (ch == '\n')
            break;
    }
    str[n] = '\0';
    c->line++;
    return str;
}

static int on_key(void *user, const char *section, const char *key, const char *value)
{
    parse_ctx *c = user;
    int line = c->line;
    if (c->failed)
        return 0;
    if (strcmp(section, "style") != 0) {
        cp_error_set(c->err, CP_ERR_INPUT,
                     "%s:%d: section [%s]: a style file has one section, [style]", c->source,
                     line, section);
        c->failed = 1;
        return 0;
    }
    char items[CP_STYLE_MAX_CYCLE][32];
    double d;
    int b, n;
    if (strcmp(key, "based_on") == 0) {
        if (c->seen_key)
            return fail_at(c, line, key, "based_on before every other key", value);
        char name[64];
        snprintf(name, sizeof name, "%s", c->s.name);
        if (cp_style_builtin(value, &c->s, NULL) != CP_OK)
            return fail_at(c, line, key, "default, paper, print or slides", value);
        snprintf(c->s.name, sizeof c->s.name, "%s", name);
        return 1;
    }
    c->seen_key = 1;
    if (strcmp(key, "font_size") == 0) {
        if (strcmp(value, "auto") == 0)
            c->s.font_size = 0.0;
        else if (parse_num(value, 4.0, 40.0, &d) == 0)
            c->s.font_size = d;
        else
            return fail_at(c, line, key, "a size in pt from 4 to 40, or auto", value);
    } else if (strcmp(key, "line_width") == 0) {
        if (parse_num(value, 0.1, 10.0, &d) != 0)
            return fail_at(c, line, key, "a width in pt from 0.1 to 10", value);
        c->s.line_width = d;
    } else if (strcmp(key, "axes_width") == 0) {
        if (parse_num(value, 0.1, 5.0, &d) != 0)
            return fail_at(c, line, key, "a width in pt from 0.1 to 5", value);
        c->s.axes_width = d;
    } else if (strcmp(key, "marker_size") == 0) {
        if (parse_num(value, 1.0, 20.0, &d) != 0)
            return fail_at(c, line, key, "a size in pt from 1 to 20", value);
        c->s.marker_size = d;
    } else if (strcmp(key, "markers_per_line") == 0) {
        if (parse_num(value, 1.0, 100.0, &d) != 0 || d != floor(d))
            return fail_at(c, line, key, "a whole number from 1 to 100", value);
        c->s.markers_per_line = (int)d;
    } else if (strcmp(key, "grid") == 0 || strcmp(key, "caption") == 0 ||
               strcmp(key, "grayscale") == 0) {
        if (parse_bool(value, &b) != 0)
            return fail_at(c, line, key, "yes or no", value);
        if (key[0] == 'g' && key[1] == 'r' && key[2] == 'i')
            c->s.grid = b;
        else if (key[0] == 'c')
            c->s.caption = b;
        else
            c->s.grayscale = b;
    } else if (strcmp(key, "legend") == 0) {
        if (cp_legend_parse(value, &c->s.legend, NULL) != CP_OK)
            return fail_at(c, line, key,
                           "best, upper-right, upper-left, lower-left, lower-right, outside "
                           "or none",
                           value);
    } else if (strcmp(key, "background") == 0) {
        cp_color col;
        if (strcmp(value, "transparent") == 0) {
            c->s.transparent = 1;
        } else if (strcmp(value, "white") == 0) {
            c->s.transparent = 0;
            c->s.background = (cp_color){1, 1, 1, 1};
        } else if (parse_color(value, &col) == 0) {
            c->s.transparent = 0;
            c->s.background = col;
        } else {
            return fail_at(c, line, key, "white, transparent or a colour #rrggbb", value);
        }
    } else if (strcmp(key, "palette") == 0) {
        if (strcmp(value, "tab10") == 0) {
            set_tab10(&c->s);
        } else if (strcmp(value, "gray") == 0 || strcmp(value, "grey") == 0) {
            set_gray(&c->s);
        } else {
            if ((n = each_item(value, items)) < 0)
                return fail_at(c, line, key, "tab10, gray or 1 to 16 colours #rrggbb", value);
            for (int i = 0; i < n; i++)
                if (parse_color(items[i], &c->s.colors[i]) != 0)
                    return fail_at(c, line, key, "colours written #rrggbb", items[i]);
            c->s.n_colors = (size_t)n;
        }
    } else if (strcmp(key, "dashes") == 0) {
        if ((n = each_item(value, items)) < 0)
            return fail_at(c, line, key, "1 to 16 dash names", value);
        for (int i = 0; i < n; i++) {
            int k = find_name(items[i], dash_names, sizeof dash_names / sizeof *dash_names);
            if (k < 0)
                return fail_at(c, line, key,
                               "solid, dashed, dotted, dashdot, longdash or dashdotdot",
                               items[i]);
            c->s.dashes[i] = (cp_line_style)k;
        }
        c->s.n_dashes = (size_t)n;
    } else if (strcmp(key, "markers") == 0) {
        if ((n = each_item(value, items)) < 0)
            return fail_at(c, line, key, "1 to 16 marker names", value);
        for (int i = 0; i < n; i++) {
            int k = find_name(items[i], marker_names, sizeof marker_names / sizeof *marker_names);
            if (k < 0)
                return fail_at(c, line, key,
                               "none, circle, square, triangle, diamond, down, plus or cross",
                               items[i]);
            c->s.markers[i] = (cp_marker)k;
        }
        c->s.n_markers = (size_t)n;
    } else {
        cp_error_set(c->err, CP_ERR_INPUT,
                     "%s:%d: unknown key style.%s (keys: based_on, font_size, line_width, "
                     "axes_width, palette, grayscale, dashes, markers, marker_size, "
                     "markers_per_line, grid, legend, caption, background)",
                     c->source, line, key);
        c->failed = 1;
        return 0;
    }
    return 1;
}

cp_status cp_style_parse(const char *text, const char *source, cp_style *out, cp_error *err)
{
    parse_ctx c;
    memset(&c, 0, sizeof c);
    base_default(&c.s);
    const char *base = source ? strrchr(source, '/') : NULL;
    snprintf(c.s.name, sizeof c.s.name, "%s", base ? base + 1 : source ? source : "style");
    c.source = source ? source : "(style)";
    c.err = err;
    c.next = text;
    int rc = ini_parse_stream(read_line, &c, on_key, &c);
    if (c.failed)
        return err ? err->status : CP_ERR_INPUT;
    if (rc != 0)
        return cp_error_set(err, CP_ERR_INPUT,
                            "%s:%d: expected [style], key = value or a ; comment", c.source,
                            rc);
    *out = c.s;
    return CP_OK;
}

cp_status cp_style_load(const char *name_or_path, cp_style *out, cp_error *err)
{
    if (!name_or_path)
        return cp_style_builtin("default", out, err);
    size_t n = strlen(name_or_path);
    int is_file = strchr(name_or_path, '/') != NULL ||
                  (n > 4 && strcmp(name_or_path + n - 4, ".ini") == 0);
    if (!is_file)
        return cp_style_builtin(name_or_path, out, err);
    char *text = NULL;
    size_t len = 0;
    cp_status st = cp_read_file(name_or_path, &text, &len, err);
    if (st != CP_OK)
        return st;
    if (strlen(text) != len) {
        free(text);
        return cp_error_set(err, CP_ERR_INPUT, "%s: style file holds a NUL byte",
                            name_or_path);
    }
    st = cp_style_parse(text, name_or_path, out, err);
    free(text);
    return st;
}
