/* template.c — the report template language: parsing and checking
 * (template.h; the language is described in the README). */
#include "report/template.h"

#include <ctype.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "crashpulse/grow.h"
#include "crashpulse/figures.h"
#include "crashpulse/fileio.h"
#include "crashpulse/hpdf_canvas.h"
#include "crashpulse/report.h"
#include "report/provenance.h"

static const char *fig_names[CP_TFIG_COUNT] = {"force",      "accel",   "velocity", "crush",
                                              "hysteresis", "summary", "overlay"};

const char *cp_tmpl_figure_name(cp_tmpl_figure f) { return fig_names[f]; }

static char *dup(const char *s)
{
    size_t n = strlen(s) + 1;
    char *p = malloc(n);
    if (p)
        memcpy(p, s, n);
    return p;
}

void cp_report_template_free(cp_report_template *t)
{
    if (!t)
        return;
    for (size_t i = 0; i < t->n_sections; i++) {
        for (size_t j = 0; j < t->sections[i].n_items; j++)
            free(t->sections[i].items[j].text);
        free(t->sections[i].items);
    }
    free(t->sections);
    free(t->analyst);
    free(t->firm);
    free(t->title);
    free(t->subject);
    for (int k = 0; k < 3; k++) {
        free(t->header[k]);
        free(t->footer[k]);
    }
    free(t);
}

/* Parser state: where we are, for messages. */
typedef struct parser {
    const char *name;
    int line;
    cp_report_template *t;
    cp_tmpl_section *sec;  /* current section, NULL before the first */
    char *para;            /* paragraph being collected */
    size_t para_len, para_cap;
    int para_line;
    cp_error *err;
} parser;

#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
static cp_status perr(parser *p, const char *fmt, ...)
{
    char msg[CP_ERROR_MSG_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return cp_error_set(p->err, CP_ERR_INPUT, "%s:%d: %s", p->name, p->line, msg);
}

static cp_status nomem(parser *p)
{
    return cp_error_set(p->err, CP_ERR_NOMEM, "%s:%d: out of memory", p->name, p->line);
}

static cp_tmpl_item *new_item(parser *p, cp_tmpl_item_kind kind, int line)
{
    cp_tmpl_section *s = p->sec;
    cp_tmpl_item *ni = cp_grow(s->items, &s->cap_items, s->n_items + 1, sizeof *ni);
    if (!ni)
        return NULL;
    s->items = ni;
    cp_tmpl_item *it = &s->items[s->n_items++];
    memset(it, 0, sizeof *it);
    it->kind = kind;
    it->line = line;
    return it;
}

/* Check placeholders of text at the current line. */
static cp_status check_text(parser *p, const char *text, int pages_ok)
{
    cp_error e;
    if (cp_field_check_text(text, pages_ok, &e) != CP_OK)
        return perr(p, "%s", e.msg);
    return CP_OK;
}

static cp_status end_paragraph(parser *p)
{
    if (!p->para)
        return CP_OK;
    int line = p->line;
    p->line = p->para_line;
    cp_tmpl_item *it = new_item(p, CP_ITEM_PARAGRAPH, p->para_line);
    if (!it) {
        p->line = line;
        return nomem(p);
    }
    it->text = p->para;
    p->para = NULL;
    p->para_len = p->para_cap = 0;
    p->line = line;
    return CP_OK;
}

static cp_status add_text_line(parser *p, const char *text)
{
    if (!p->sec)
        return perr(p, "text before the first @section (settings come first, then "
                       "@section title|scenarios|summary|text)");
    cp_status st = check_text(p, text, 0);
    if (st != CP_OK)
        return st;
    size_t n = strlen(text);
    /* a line ending in a backslash breaks the line there */
    int hard = n > 0 && text[n - 1] == '\\';
    if (hard)
        n--;
    size_t need = p->para_len + n + 3; /* separator, text, line break, NUL */
    char *np = cp_grow(p->para, &p->para_cap, need, 1);
    if (!np)
        return nomem(p);
    if (!p->para) {
        p->para_line = p->line;
        np[0] = '\0';
    } else if (p->para_len > 0 && np[p->para_len - 1] != '\n') {
        np[p->para_len++] = ' ';
    }
    memcpy(np + p->para_len, text, n);
    p->para_len += n;
    if (hard)
        np[p->para_len++] = '\n';
    np[p->para_len] = '\0';
    p->para = np;
    return CP_OK;
}

/* Split "left | centre | right" into three copies. */
static cp_status set_three(parser *p, char **dst, const char *arg)
{
    char parts[3][1024] = {"", "", ""};
    int k = 0;
    size_t o = 0;
    for (const char *s = arg; *s; s++) {
        if (*s == '|') {
            if (++k > 2)
                return perr(p, "expected at most three parts \"left | centre | right\", "
                               "found more '|'");
            o = 0;
            continue;
        }
        if (o + 1 < sizeof parts[k]) {
            parts[k][o++] = *s;
            parts[k][o] = '\0';
        }
    }
    /* one part: left only; two: left and right */
    if (k == 1) {
        memcpy(parts[2], parts[1], sizeof parts[2]);
        parts[1][0] = '\0';
    }
    for (int i = 0; i < 3; i++) {
        char *a = parts[i];
        while (*a == ' ' || *a == '\t')
            a++;
        size_t n = strlen(a);
        while (n && (a[n - 1] == ' ' || a[n - 1] == '\t'))
            a[--n] = '\0';
        cp_status st = check_text(p, a, 1);
        if (st != CP_OK)
            return st;
        free(dst[i]);
        dst[i] = dup(a);
        if (!dst[i])
            return nomem(p);
    }
    return CP_OK;
}

static cp_status set_string(parser *p, char **dst, const char *arg)
{
    cp_status st = check_text(p, arg, 0);
    if (st != CP_OK)
        return st;
    free(*dst);
    *dst = dup(arg);
    return *dst ? CP_OK : nomem(p);
}

/* Next whitespace-separated word of *s into w; returns 0 at the end. */
static int word(const char **s, char *w, size_t n)
{
    const char *a = *s;
    while (*a == ' ' || *a == '\t')
        a++;
    if (!*a)
        return 0;
    size_t k = 0;
    while (*a && *a != ' ' && *a != '\t') {
        if (k + 1 < n)
            w[k++] = *a;
        a++;
    }
    w[k] = '\0';
    *s = a;
    return 1;
}

static const char *skip_ws(const char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    return s;
}

static cp_status parse_rows(parser *p, cp_tmpl_item *it, const char *arg)
{
    static const char *const table1[] = {"v20", "dv2", "v10", "dv1", "dt", "e", "pf", NULL};
    char w[64];
    const char *s = arg;
    if (!*skip_ws(s)) {
        for (size_t i = 0; table1[i]; i++)
            it->rows[it->n_rows++] = cp_qty_find(table1[i]);
        return CP_OK;
    }
    while (word(&s, w, sizeof w)) {
        const cp_qty *q = cp_qty_find(w);
        if (!q) {
            char known[1024] = "";
            size_t nq;
            const cp_qty *all = cp_qty_all(&nq);
            for (size_t i = 0; i < nq; i++) {
                strncat(known, all[i].key, sizeof known - strlen(known) - 2);
                if (i + 1 < nq)
                    strncat(known, " ", sizeof known - strlen(known) - 1);
            }
            return perr(p, "unknown table row \"%s\"; expected one of: %s", w, known);
        }
        if (it->n_rows == CP_TMPL_MAX_ROWS)
            return perr(p, "too many rows (at most 40)");
        it->rows[it->n_rows++] = q;
    }
    return CP_OK;
}

static cp_status parse_cols(parser *p, cp_tmpl_item *it, const char *arg)
{
    char w[64];
    const char *s = arg;
    while (word(&s, w, sizeof w)) {
        int c = cp_model_col_find(w);
        if (c < 0)
            return perr(p,
                        "unknown column \"%s\"; expected experiment, nonlinear, lin_a, "
                        "lin_b, momentum or published", w);
        for (size_t i = 0; i < it->n_cols; i++)
            if ((int)it->cols[i] == c)
                return perr(p, "column \"%s\" given twice", w);
        it->cols[it->n_cols++] = (cp_model_col)c;
    }
    return CP_OK;
}

/* "@results ROWS... [| COLUMNS...]" */
static cp_status parse_results(parser *p, cp_tmpl_item *it, const char *arg)
{
    char rows[1024];
    snprintf(rows, sizeof rows, "%s", arg);
    char *bar = strchr(rows, '|');
    if (bar)
        *bar++ = '\0';
    cp_status st = parse_rows(p, it, rows);
    if (st != CP_OK)
        return st;
    if (bar) {
        if (!*skip_ws(bar))
            return perr(p, "expected column names after '|'");
        return parse_cols(p, it, bar);
    }
    static const cp_model_col def[] = {CP_COL_EXPERIMENT, CP_COL_NONLINEAR, CP_COL_LIN_A,
                                       CP_COL_LIN_B, CP_COL_MOMENTUM};
    for (size_t i = 0; i < sizeof def / sizeof def[0]; i++)
        it->cols[it->n_cols++] = def[i];
    return CP_OK;
}

static cp_status parse_number(parser *p, const char *text, double lo, double hi, double *v)
{
    char *end;
    double x = strtod(text, &end);
    if (end == text || *skip_ws(end) || !(x >= lo && x <= hi)) {
        char range[64];
        snprintf(range, sizeof range, "a number of points in [%g, %g]", lo, hi);
        return perr(p, "expected %s, found \"%s\"", range, text);
    }
    *v = x;
    return CP_OK;
}

/* "@figure KIND [height=PTS] [CAPTION...]" */
static cp_status parse_figure(parser *p, cp_tmpl_item *it, const char *arg)
{
    char w[64];
    const char *s = arg;
    if (!word(&s, w, sizeof w))
        return perr(p, "@figure needs a kind: force, accel, velocity, crush, hysteresis, "
                       "summary or overlay");
    int k = -1;
    for (int i = 0; i < CP_TFIG_COUNT; i++)
        if (strcmp(w, fig_names[i]) == 0)
            k = i;
    if (k < 0)
        return perr(p, "unknown figure \"%s\"; expected force, accel, velocity, crush, "
                       "hysteresis, summary or overlay", w);
    it->figure = (cp_tmpl_figure)k;
    s = skip_ws(s);
    if (strncmp(s, "height=", 7) == 0) {
        char num[64];
        const char *q = s + 7;
        if (!word(&q, num, sizeof num))
            num[0] = '\0';
        cp_status st = parse_number(p, num, 80, 800, &it->height);
        if (st != CP_OK)
            return st;
        s = skip_ws(q);
    }
    if (*s) {
        cp_status st = check_text(p, s, 0);
        if (st != CP_OK)
            return st;
        it->text = dup(s);
        if (!it->text)
            return nomem(p);
    }
    return CP_OK;
}

typedef enum { ARG_NONE, ARG_TEXT, ARG_OPTIONAL } arg_rule;

static const struct body_directive {
    const char *name;
    cp_tmpl_item_kind kind;
    arg_rule arg;
} body[] = {
    {"title", CP_ITEM_TITLE, ARG_TEXT},          {"heading", CP_ITEM_HEADING, ARG_TEXT},
    {"subheading", CP_ITEM_SUBHEADING, ARG_TEXT}, {"provenance", CP_ITEM_PROVENANCE, ARG_NONE},
    {"inputs", CP_ITEM_INPUTS, ARG_NONE},        {"results", CP_ITEM_RESULTS, ARG_OPTIONAL},
    {"linear", CP_ITEM_LINEAR, ARG_NONE},        {"figure", CP_ITEM_FIGURE, ARG_TEXT},
    {"notes", CP_ITEM_NOTES, ARG_NONE},          {"summary", CP_ITEM_SUMMARY, ARG_OPTIONAL},
    {"newpage", CP_ITEM_NEWPAGE, ARG_NONE},      {"space", CP_ITEM_SPACE, ARG_TEXT},
    {"signature", CP_ITEM_SIGNATURE, ARG_NONE},
    {"assumptions", CP_ITEM_ASSUMPTIONS, ARG_NONE},
    {"references", CP_ITEM_REFERENCES, ARG_NONE},
    {"uncertainty", CP_ITEM_UNCERTAINTY, ARG_NONE},
};

/* A document setting (before the first section): @analyst, @firm, @paper,
 * @document, @subject, @header, @footer, @units. */
static cp_status setting(parser *p, const char *name, const char *arg)
{
    cp_report_template *t = p->t;
    if (p->sec)
        return perr(p, "@%s is a document setting and must come before the first @section",
                    name);
    /* who signs is printed whole: as long as a case file's [report] key */
    if ((strcmp(name, "analyst") == 0 || strcmp(name, "firm") == 0) &&
        strlen(arg) > CP_TITLE_MAX - 1)
        return perr(p, "@%s: the text is %zu characters long; at most %d are allowed (as for "
                    "[report] %s in a case file): nothing was cut, shorten it",
                    name, strlen(arg), CP_TITLE_MAX - 1, name);
    if (strcmp(name, "analyst") == 0)
        return set_string(p, &t->analyst, arg);
    if (strcmp(name, "firm") == 0)
        return set_string(p, &t->firm, arg);
    if (strcmp(name, "document") == 0)
        return set_string(p, &t->title, arg);
    if (strcmp(name, "subject") == 0)
        return set_string(p, &t->subject, arg);
    if (strcmp(name, "header") == 0)
        return set_three(p, t->header, arg);
    if (strcmp(name, "footer") == 0)
        return set_three(p, t->footer, arg);
    if (strcmp(name, "units") == 0) {
        if (strcmp(arg, "si") == 0)
            t->us_units = 0;
        else if (strcmp(arg, "si+us") == 0)
            t->us_units = 1;
        else
            return perr(p, "@units: expected si or si+us, found \"%s\"", arg);
        return CP_OK;
    }
    /* paper */
    if (strcmp(arg, "a4") == 0 || strcmp(arg, "A4") == 0) {
        t->page_w = CP_HPDF_A4_WIDTH;
        t->page_h = CP_HPDF_A4_HEIGHT;
    } else if (strcmp(arg, "letter") == 0 || strcmp(arg, "Letter") == 0) {
        t->page_w = CP_HPDF_LETTER_WIDTH;
        t->page_h = CP_HPDF_LETTER_HEIGHT;
    } else {
        return perr(p, "@paper: expected a4 or letter, found \"%s\"", arg);
    }
    return CP_OK;
}

/* @section KIND: a new section, which the items after it go into. */
static cp_status section(parser *p, const char *arg)
{
    cp_report_template *t = p->t;
    static const char *const kinds[] = {"title", "scenarios", "summary", "text"};
    int kind = -1;
    for (int i = 0; i < 4; i++)
        if (strcmp(arg, kinds[i]) == 0)
            kind = i;
    if (kind < 0)
        return perr(p, "unknown section \"%s\"; expected title, scenarios, summary or text", arg);
    cp_tmpl_section *ns = cp_grow(t->sections, &t->cap_sections, t->n_sections + 1, sizeof *ns);
    if (!ns)
        return nomem(p);
    t->sections = ns;
    p->sec = &t->sections[t->n_sections++];
    memset(p->sec, 0, sizeof *p->sec);
    p->sec->kind = (cp_tmpl_section_kind)kind;
    p->sec->line = p->line;
    return CP_OK;
}

/* An item of a section (body[] says which take an argument). */
static cp_status item(parser *p, const char *name, const char *arg)
{
    const struct body_directive *bd = NULL;
    for (size_t i = 0; i < sizeof body / sizeof body[0]; i++)
        if (strcmp(name, body[i].name) == 0)
            bd = &body[i];
    if (!bd)
        return perr(p,
                    "unknown directive @%s; expected a setting (@analyst @firm @paper "
                    "@document @subject @header @footer @units), @section, or one of @title "
                    "@heading @subheading @provenance @inputs @results @linear @figure @notes "
                    "@summary @newpage @space @signature @assumptions @references "
                    "@uncertainty", name);
    if (!p->sec)
        return perr(p, "@%s before the first @section", name);
    if (bd->arg == ARG_NONE && *arg)
        return perr(p, "@%s takes no argument, found \"%s\"", name, arg);
    if (bd->kind == CP_ITEM_UNCERTAINTY && p->sec->kind != CP_SEC_SCENARIOS)
        return perr(p, "@uncertainty shows one scenario's Monte Carlo run: it belongs in "
                       "@section scenarios");
    if (bd->arg == ARG_TEXT && !*arg)
        return perr(p, "@%s needs an argument", name);

    cp_tmpl_item *it = new_item(p, bd->kind, p->line);
    if (!it)
        return nomem(p);
    switch (bd->kind) {
    case CP_ITEM_TITLE:
    case CP_ITEM_HEADING:
    case CP_ITEM_SUBHEADING: {
        cp_status st = check_text(p, arg, 0);
        if (st != CP_OK)
            return st;
        it->text = dup(arg);
        return it->text ? CP_OK : nomem(p);
    }
    case CP_ITEM_RESULTS: return parse_results(p, it, arg);
    case CP_ITEM_SUMMARY: {
        if (!*arg)
            arg = "dt e dv1 dv2 peak1 ratio1";
        return parse_rows(p, it, arg);
    }
    case CP_ITEM_FIGURE: return parse_figure(p, it, arg);
    case CP_ITEM_SPACE: return parse_number(p, arg, 0, 400, &it->height);
    default: return CP_OK;
    }
}

/* A line starting with '@': a setting, a section or an item. */
static cp_status directive(parser *p, const char *line)
{
    char name[64];
    const char *s = line + 1;
    size_t k = 0;
    while (*s && (isalnum((unsigned char)*s) || *s == '_')) {
        if (k + 1 < sizeof name)
            name[k++] = *s;
        s++;
    }
    name[k] = '\0';
    if (*s && *s != ' ' && *s != '\t')
        return perr(p, "malformed directive \"%s\": expected @name followed by a space", line);
    const char *arg = skip_ws(s);
    static const char *const settings[] = {"analyst", "firm",   "paper",  "document",
                                           "subject", "header", "footer", "units", NULL};
    for (size_t i = 0; settings[i]; i++)
        if (strcmp(name, settings[i]) == 0)
            return setting(p, name, arg);
    if (strcmp(name, "section") == 0)
        return section(p, arg);
    return item(p, name, arg);
}

static cp_status set_defaults(cp_report_template *t)
{
    t->page_w = CP_HPDF_A4_WIDTH;
    t->page_h = CP_HPDF_A4_HEIGHT;
    t->us_units = 1;
    const char *def_header[3] = {"{case.title}", "", "{report.firm}"};
    const char *def_footer[3] = {"crashpulse {crashpulse.version}", "{report.date}",
                                 "{page} of {pages}"};
    for (int i = 0; i < 3; i++) {
        t->header[i] = dup(def_header[i]);
        t->footer[i] = dup(def_footer[i]);
        if (!t->header[i] || !t->footer[i])
            return CP_ERR_NOMEM;
    }
    t->analyst = dup("");
    t->firm = dup("");
    t->title = dup("{case.title}");
    t->subject = dup("Low-speed rear-end collision analysis (Brach 2003 nonlinear model)");
    if (!t->analyst || !t->firm || !t->title || !t->subject)
        return CP_ERR_NOMEM;
    return CP_OK;
}

cp_status cp_tmpl_parse(const char *text, const char *name, cp_report_template **out,
                        cp_error *err)
{
    *out = NULL;
    cp_report_template *t = calloc(1, sizeof *t);
    if (!t || set_defaults(t) != CP_OK) {
        cp_report_template_free(t);
        return cp_error_set(err, CP_ERR_NOMEM, "%s: out of memory", name);
    }
    snprintf(t->path, sizeof t->path, "%s", name);
    cp_prov_sha256_hex((const unsigned char *)text, strlen(text), t->sha256);
    parser p = {name, 0, t, NULL, NULL, 0, 0, 0, err};
    cp_status st = CP_OK;
    const char *s = text;
    char line[4096];
    while (*s && st == CP_OK) {
        p.line++;
        const char *nl = strchr(s, '\n');
        size_t n = nl ? (size_t)(nl - s) : strlen(s);
        if (n >= sizeof line) {
            st = perr(&p, "line longer than 4095 bytes");
            break;
        }
        memcpy(line, s, n);
        line[n] = '\0';
        s = nl ? nl + 1 : s + n;
        while (n && (line[n - 1] == '\r' || line[n - 1] == ' ' || line[n - 1] == '\t'))
            line[--n] = '\0';
        const char *l = skip_ws(line);
        for (const unsigned char *c = (const unsigned char *)l; *c; c++)
            if (*c < 0x20 && *c != '\t') {
                st = perr(&p, "control character in line (binary file?)");
                break;
            }
        if (st != CP_OK)
            break;
        if (*l == '#')
            continue;
        if (!*l) {
            if (p.sec)
                st = end_paragraph(&p);
            continue;
        }
        if (*l == '@') {
            if (p.sec)
                st = end_paragraph(&p);
            if (st == CP_OK)
                st = directive(&p, l);
            continue;
        }
        /* "\@" and "\#" start a text line with a literal @ or # */
        if (l[0] == '\\' && (l[1] == '@' || l[1] == '#'))
            l++;
        st = add_text_line(&p, l);
    }
    if (st == CP_OK && p.sec)
        st = end_paragraph(&p);
    free(p.para);
    if (st == CP_OK && t->n_sections == 0)
        st = cp_error_set(err, CP_ERR_INPUT,
                          "%s: the template has no @section (nothing to print)", name);
    if (st != CP_OK) {
        cp_report_template_free(t);
        return st;
    }
    *out = t;
    return CP_OK;
}

cp_status cp_report_template_parse(const char *text, const char *name,
                                   cp_report_template **out, cp_error *err)
{
    return cp_tmpl_parse(text, name, out, err);
}

cp_status cp_report_template_load(const char *path, cp_report_template **out, cp_error *err)
{
    char def[CP_PATH_MAX];
    if (!path)
        path = cp_data_path(def, sizeof def, "templates", "report-full.tmpl");
    char *text;
    size_t len;
    *out = NULL;
    cp_status st = cp_read_file_max(path, CP_INPUT_MAX_BYTES, &text, &len, err);
    if (st != CP_OK)
        return st;
    if (strlen(text) != len) {
        free(text);
        return cp_error_set(err, CP_ERR_INPUT, "%s: contains a NUL byte (not a template)", path);
    }
    st = cp_tmpl_parse(text, path, out, err);
    free(text);
    return st;
}

/* ---- what a template expands to ------------------------------------------ */

cp_status cp_report_template_check(const cp_report_template *t, size_t n_scenarios,
                                   cp_error *err)
{
    if (!t)
        return CP_OK;
    size_t n = n_scenarios ? n_scenarios : 1;
    /* a figure across scenarios is split into parts of at most
     * CP_FIGURE_MAX_ANALYSES (report.c, item_figure) */
    size_t parts = (n + CP_FIGURE_MAX_ANALYSES - 1) / CP_FIGURE_MAX_ANALYSES;
    /* [0]: the sections laid out once, [1]: one scenario's sections */
    size_t items[2] = {0, 0}, figs[2] = {0, 0};
    char parts_text[32];
    snprintf(parts_text, sizeof parts_text, "%d scenarios)", CP_FIGURE_MAX_ANALYSES);
    for (size_t i = 0; i < t->n_sections; i++) {
        const cp_tmpl_section *s = &t->sections[i];
        int per = s->kind == CP_SEC_SCENARIOS;
        for (size_t j = 0; j < s->n_items; j++) {
            const cp_tmpl_item *it = &s->items[j];
            items[per]++;
            if (it->kind == CP_ITEM_FIGURE)
                figs[per] += it->figure == CP_TFIG_SUMMARY || it->figure == CP_TFIG_OVERLAY
                                 ? parts
                                 : 1;
            const char *what = NULL;
            size_t limit = 0, have = 0;
            if (items[per] > CP_REPORT_MAX_ITEMS_PER_PART) {
                what = "items";
                limit = CP_REPORT_MAX_ITEMS_PER_PART;
                have = items[per];
            } else if (figs[per] > CP_REPORT_MAX_FIGURES_PER_PART) {
                what = "figures";
                limit = CP_REPORT_MAX_FIGURES_PER_PART;
                have = figs[per];
            }
            if (what)
                return cp_error_set(err, CP_ERR_INPUT,
                                    "%s:%d: %zu %s in %s; at most %zu are allowed%s%s", t->path,
                                    it->line, have, what,
                                    per ? "each scenario's pages"
                                        : "the pages laid out once (title, summary and text "
                                          "sections)",
                                    limit,
                                    figs[per] > CP_REPORT_MAX_FIGURES_PER_PART
                                        ? " (a figure across scenarios counts once for every "
                                        : "",
                                    figs[per] > CP_REPORT_MAX_FIGURES_PER_PART ? parts_text
                                                                               : "");
        }
    }
    double total_items = (double)items[0] + (double)n * (double)items[1];
    double total_figs = (double)figs[0] + (double)n * (double)figs[1];
    if (total_figs > CP_REPORT_MAX_FIGURES || total_items > CP_REPORT_MAX_ITEMS) {
        int f = total_figs > CP_REPORT_MAX_FIGURES;
        return cp_error_set(err, CP_ERR_INPUT,
                            "%s: with %zu scenarios the report would have %.0f %s; a report "
                            "may have at most %d (select fewer scenarios with --scenario, or "
                            "put fewer %s in the template's scenarios sections)",
                            t->path, n, f ? total_figs : total_items, f ? "figures" : "items",
                            f ? CP_REPORT_MAX_FIGURES : CP_REPORT_MAX_ITEMS,
                            f ? "@figure lines" : "items");
    }
    return CP_OK;
}

int cp_report_template_has_uncertainty(const cp_report_template *t)
{
    for (size_t i = 0; t && i < t->n_sections; i++)
        for (size_t j = 0; j < t->sections[i].n_items; j++)
            if (t->sections[i].items[j].kind == CP_ITEM_UNCERTAINTY)
                return 1;
    return 0;
}
