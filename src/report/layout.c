/* layout.c — flowing text, headings, tables and blocks down the pages of a
 * report (layout.h). */
#include "report/layout.h"

#include "crashpulse/grow.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define LEADING 1.32    /* line height / font size */
#define CELL_PAD_X 4.0  /* points */
#define CELL_PAD_Y 2.5

static const cp_color black = {0, 0, 0, 1};
static const cp_color grey = {0.45, 0.45, 0.45, 1};
static const cp_color rule = {0.6, 0.6, 0.6, 1};
static const cp_color header_fill = {0.90, 0.92, 0.95, 1};
static const cp_color group_fill = {0.96, 0.96, 0.96, 1};

void cp_layout_init(cp_layout *l, cp_hpdf *doc, double page_w, double page_h)
{
    memset(l, 0, sizeof *l);
    l->doc = doc;
    l->cv = cp_hpdf_canvas(doc);
    l->page_w = page_w;
    l->page_h = page_h;
    l->left = l->right = 56.0; /* about 2 cm */
    l->top = 66.0;
    l->bottom = 62.0;
    l->y = l->top;
    l->page_empty = 1;
}

double cp_layout_width(const cp_layout *l) { return l->page_w - l->left - l->right; }

void cp_layout_new_page(cp_layout *l)
{
    cp_hpdf_add_page(l->doc, l->page_w, l->page_h);
    l->pages++;
    l->y = l->top;
    l->page_empty = 1;
}

static double room(const cp_layout *l) { return l->page_h - l->bottom - l->y; }

void cp_layout_ensure(cp_layout *l, double need)
{
    if (l->pages == 0 || (need > room(l) && !l->page_empty))
        cp_layout_new_page(l);
}

void cp_layout_gap(cp_layout *l, double pts)
{
    if (l->page_empty)
        return; /* no gaps at the top of a page */
    l->y += pts;
}

double cp_layout_block(cp_layout *l, double h)
{
    cp_layout_ensure(l, h);
    double y = l->y;
    l->y += h;
    l->page_empty = 0;
    return y;
}

/* ---- wrapping ------------------------------------------------------------ */

typedef struct lines {
    char **v;
    size_t n, cap;
} lines;

static void lines_free(lines *ls)
{
    for (size_t i = 0; i < ls->n; i++)
        free(ls->v[i]);
    free(ls->v);
    ls->v = NULL;
    ls->n = ls->cap = 0;
}

static void lines_push(lines *ls, const char *s, size_t n)
{
    char **nv = cp_grow(ls->v, &ls->cap, ls->n + 1, sizeof *nv);
    if (!nv)
        return; /* out of memory: the line is dropped, never a crash */
    ls->v = nv;
    char *c = malloc(n + 1);
    if (!c)
        return;
    memcpy(c, s, n);
    c[n] = '\0';
    ls->v[ls->n++] = c;
}

static double width_of(cp_canvas *cv, const char *s, size_t n, cp_font_face f, double size)
{
    char buf[2048];
    if (n >= sizeof buf)
        n = sizeof buf - 1;
    memcpy(buf, s, n);
    buf[n] = '\0';
    return cp_canvas_text_width(cv, buf, f, size);
}

/* Length of the UTF-8 sequence starting at s. */
static size_t u8len(const char *s)
{
    unsigned char c = (unsigned char)*s;
    size_t n = c < 0x80 ? 1 : c < 0xE0 ? 2 : c < 0xF0 ? 3 : 4;
    for (size_t i = 1; i < n; i++)
        if (!s[i])
            return i;
    return n;
}

/* Break text into lines no wider than w: at spaces, at "\n", and inside a
 * word only when the word alone is wider than the line (hashes, paths). */
static void wrap(cp_canvas *cv, const char *text, cp_font_face f, double size, double w,
                 lines *out)
{
    const char *p = text;
    while (1) {
        const char *eol = strchr(p, '\n');
        size_t para = eol ? (size_t)(eol - p) : strlen(p);
        size_t start = 0;
        if (para == 0)
            lines_push(out, "", 0);
        while (start < para) {
            while (start < para && p[start] == ' ')
                start++;
            if (start >= para)
                break;
            size_t best = 0; /* end of the last fitting break */
            size_t i = start;
            while (i <= para) {
                if (i == para || p[i] == ' ') {
                    if (width_of(cv, p + start, i - start, f, size) <= w)
                        best = i;
                    else
                        break;
                    if (i == para)
                        break;
                }
                i++;
            }
            if (best == 0) {
                /* one word wider than the line: cut it after the last "/"
                 * that fits (a path keeps its file name whole), else by
                 * characters */
                size_t k = start, last = start, slash = start;
                while (k < para && p[k] != ' ') {
                    size_t next = k + u8len(p + k);
                    if (width_of(cv, p + start, next - start, f, size) > w && last > start)
                        break;
                    if (p[k] == '/')
                        slash = next;
                    last = k = next;
                }
                if (k < para && p[k] != ' ' && slash > start)
                    last = slash;
                best = last > start ? last : start + u8len(p + start);
            }
            lines_push(out, p + start, best - start);
            start = best;
        }
        if (!eol)
            break;
        p = eol + 1;
    }
}

/* ---- text ---------------------------------------------------------------- */

static void text_line(cp_layout *l, double x, const char *s, cp_font_face f, double size,
                      cp_color c)
{
    double asc, desc;
    cp_canvas_font_extents(l->cv, f, size, &asc, &desc);
    cp_canvas_set_color(l->cv, c);
    cp_canvas_text(l->cv, x, l->y + asc, s, f, size, 0);
}

void cp_layout_paragraph(cp_layout *l, const char *utf8, cp_font_face face, double size)
{
    lines ls = {0};
    wrap(l->cv, utf8, face, size, cp_layout_width(l), &ls);
    double lh = size * LEADING;
    for (size_t i = 0; i < ls.n; i++) {
        cp_layout_ensure(l, lh);
        text_line(l, l->left, ls.v[i], face, size, black);
        l->y += lh;
        l->page_empty = 0;
    }
    lines_free(&ls);
    l->y += size * 0.5; /* paragraph spacing */
}

int cp_layout_heading(cp_layout *l, const char *utf8, int level, int parent)
{
    double size = level <= 1 ? 14.0 : 11.0;
    cp_layout_gap(l, level <= 1 ? 10.0 : 6.0);
    /* keep the heading with what follows it */
    cp_layout_ensure(l, size * LEADING + 80.0);
    int id = cp_hpdf_bookmark(l->doc, parent, utf8, l->y > 12 ? l->y - 12 : 0);
    lines ls = {0};
    wrap(l->cv, utf8, CP_FONT_BOLD, size, cp_layout_width(l), &ls);
    for (size_t i = 0; i < ls.n; i++) {
        text_line(l, l->left, ls.v[i], CP_FONT_BOLD, size, black);
        l->y += size * LEADING;
    }
    lines_free(&ls);
    if (level <= 1) {
        cp_canvas_set_color(l->cv, rule);
        cp_canvas_set_line_width(l->cv, 0.6);
        cp_canvas_set_dash(l->cv, NULL, 0, 0);
        cp_canvas_move_to(l->cv, l->left, l->y);
        cp_canvas_line_to(l->cv, l->page_w - l->right, l->y);
        cp_canvas_stroke(l->cv);
        l->y += 6;
    } else {
        l->y += 2;
    }
    l->page_empty = 0;
    return id;
}

void cp_layout_title(cp_layout *l, const char *utf8)
{
    double size = 20.0;
    lines ls = {0};
    wrap(l->cv, utf8, CP_FONT_BOLD, size, cp_layout_width(l), &ls);
    cp_layout_ensure(l, size * LEADING * (double)ls.n);
    for (size_t i = 0; i < ls.n; i++) {
        double w = cp_canvas_text_width(l->cv, ls.v[i], CP_FONT_BOLD, size);
        text_line(l, l->left + (cp_layout_width(l) - w) / 2, ls.v[i], CP_FONT_BOLD, size, black);
        l->y += size * LEADING;
    }
    lines_free(&ls);
    l->y += 8;
    l->page_empty = 0;
}

/* ---- tables -------------------------------------------------------------- */

void cp_table_init(cp_table *t, size_t n_cols, double size)
{
    memset(t, 0, sizeof *t);
    if (n_cols > CP_TABLE_MAX_COLS)
        n_cols = CP_TABLE_MAX_COLS;
    if (n_cols == 0)
        n_cols = 1;
    t->n_cols = n_cols;
    t->size = size;
    for (size_t i = 0; i < n_cols; i++) {
        t->width[i] = 1.0 / (double)n_cols;
        t->align[i] = i == 0 ? CP_ALIGN_LEFT : CP_ALIGN_RIGHT;
    }
}

cp_status cp_table_add(cp_table *t, int style, const char *const *cells)
{
    struct cp_table_row *nr = cp_grow(t->rows, &t->cap_rows, t->n_rows + 1, sizeof *nr);
    if (!nr)
        return CP_ERR_NOMEM;
    t->rows = nr;
    struct cp_table_row *r = &t->rows[t->n_rows];
    memset(r, 0, sizeof *r);
    r->style = style;
    for (size_t i = 0; i < t->n_cols; i++) {
        const char *s = cells && cells[i] ? cells[i] : "";
        size_t n = strlen(s);
        r->cell[i] = malloc(n + 1);
        if (!r->cell[i]) {
            for (size_t k = 0; k < i; k++)
                free(r->cell[k]);
            return CP_ERR_NOMEM;
        }
        memcpy(r->cell[i], s, n + 1);
    }
    t->n_rows++;
    return CP_OK;
}

void cp_table_free(cp_table *t)
{
    for (size_t r = 0; r < t->n_rows; r++)
        for (size_t i = 0; i < t->n_cols; i++)
            free(t->rows[r].cell[i]);
    free(t->rows);
    t->rows = NULL;
    t->n_rows = t->cap_rows = 0;
}

static int spans(const struct cp_table_row *r)
{
    return r->style == CP_ROW_GROUP || r->style == CP_ROW_SPAN;
}

static cp_font_face cell_face(const cp_table *t, const struct cp_table_row *r, size_t col)
{
    if (r->style == CP_ROW_SPAN)
        return CP_FONT_ITALIC;
    if (r->style != CP_ROW_BODY)
        return CP_FONT_BOLD;
    return t->mono[col] ? CP_FONT_MONO : CP_FONT_REGULAR;
}

/* Wrap every cell of row r; returns the row height. */
static double row_lines(cp_layout *l, const cp_table *t, const struct cp_table_row *r,
                        lines *cells)
{
    double W = cp_layout_width(l);
    size_t most = 1;
    for (size_t i = 0; i < (spans(r) ? 1 : t->n_cols); i++) {
        double cw = (spans(r) ? 1.0 : t->width[i]) * W - 2 * CELL_PAD_X;
        wrap(l->cv, r->cell[i], cell_face(t, r, i), t->size, cw, &cells[i]);
        if (cells[i].n > most)
            most = cells[i].n;
    }
    return (double)most * t->size * LEADING + 2 * CELL_PAD_Y;
}

static void draw_row(cp_layout *l, const cp_table *t, const struct cp_table_row *r,
                     lines *cells, double h)
{
    double W = cp_layout_width(l);
    cp_canvas *cv = l->cv;
    if (r->style == CP_ROW_HEADER || r->style == CP_ROW_GROUP) {
        cp_canvas_set_color(cv, r->style == CP_ROW_HEADER ? header_fill : group_fill);
        cp_canvas_rectangle(cv, l->left, l->y, W, h);
        cp_canvas_fill(cv);
    }
    double x = l->left;
    double asc, desc;
    for (size_t i = 0; i < (spans(r) ? 1 : t->n_cols); i++) {
        cp_font_face f = cell_face(t, r, i);
        cp_canvas_font_extents(cv, f, t->size, &asc, &desc);
        double cw = (spans(r) ? 1.0 : t->width[i]) * W;
        for (size_t k = 0; k < cells[i].n; k++) {
            const char *s = cells[i].v[k];
            double tw = cp_canvas_text_width(cv, s, f, t->size);
            double tx = x + CELL_PAD_X;
            if (t->align[i] == CP_ALIGN_RIGHT && !spans(r))
                tx = x + cw - CELL_PAD_X - tw;
            else if (t->align[i] == CP_ALIGN_CENTER)
                tx = x + (cw - tw) / 2;
            cp_canvas_set_color(cv, black);
            cp_canvas_text(cv, tx, l->y + CELL_PAD_Y + asc + (double)k * t->size * LEADING, s,
                           f, t->size, 0);
        }
        x += cw;
    }
    cp_canvas_set_color(cv, rule);
    cp_canvas_set_line_width(cv, 0.4);
    cp_canvas_set_dash(cv, NULL, 0, 0);
    cp_canvas_move_to(cv, l->left, l->y + h);
    cp_canvas_line_to(cv, l->left + W, l->y + h);
    cp_canvas_stroke(cv);
    l->y += h;
    l->page_empty = 0;
}

void cp_layout_table(cp_layout *l, const cp_table *t)
{
    size_t n_head = 0;
    while (n_head < t->n_rows && t->rows[n_head].style == CP_ROW_HEADER)
        n_head++;
    double head_h = 0;
    for (size_t r = 0; r < n_head; r++) {
        lines cells[CP_TABLE_MAX_COLS] = {{0}};
        head_h += row_lines(l, t, &t->rows[r], cells);
        for (size_t i = 0; i < t->n_cols; i++)
            lines_free(&cells[i]);
    }
    for (size_t r = 0; r < t->n_rows; r++) {
        lines cells[CP_TABLE_MAX_COLS] = {{0}};
        double h = row_lines(l, t, &t->rows[r], cells);
        int is_head = r < n_head;
        /* the header rows stay with at least one body row */
        double need = (r == 0 && n_head > 0) ? head_h + 2 * t->size * LEADING : h;
        if (l->pages == 0) {
            cp_layout_new_page(l);
        } else if (need > room(l) && !l->page_empty) {
            cp_layout_new_page(l);
            for (size_t hr = 0; !is_head && hr < n_head; hr++) {
                lines hc[CP_TABLE_MAX_COLS] = {{0}};
                double hh = row_lines(l, t, &t->rows[hr], hc);
                draw_row(l, t, &t->rows[hr], hc, hh);
                for (size_t i = 0; i < t->n_cols; i++)
                    lines_free(&hc[i]);
            }
        }
        draw_row(l, t, &t->rows[r], cells, h);
        for (size_t i = 0; i < t->n_cols; i++)
            lines_free(&cells[i]);
    }
    l->y += t->size * 0.8;
}

/* ---- running header and footer ----------------------------------------------- */

void cp_layout_running(cp_layout *l, int footer, const char *left, const char *center,
                       const char *right)
{
    const double size = 7.5;
    cp_canvas *cv = l->cv;
    double asc, desc;
    cp_canvas_font_extents(cv, CP_FONT_REGULAR, size, &asc, &desc);
    double base = footer ? l->page_h - l->bottom + 26 : l->top - 26;
    double line_y = footer ? base - asc - 4 : base + desc + 4;
    double W = cp_layout_width(l);
    /* the centre part gets what the left and right leave free */
    const char *parts[3] = {left, center, right};
    for (int i = 0; i < 3; i++) {
        if (!parts[i] || !*parts[i])
            continue;
        char buf[512], head[512];
        snprintf(buf, sizeof buf, "%s", parts[i]);
        double limit = i == 1 ? W * 0.3 : W * 0.34;
        /* A title's mark that its inputs were overridden is kept whole: the
         * text before it is what gets shortened. */
        static const char *const marks[] = {" (overridden)", " (inputs overridden)"};
        const char *mark = "";
        size_t len = strlen(buf);
        for (int k = 0; k < 2; k++) {
            size_t ml = strlen(marks[k]);
            if (len > ml && strcmp(buf + len - ml, marks[k]) == 0)
                mark = marks[k];
        }
        snprintf(head, sizeof head, "%.*s", (int)(len - strlen(mark)), buf);
        /* shorten with an ellipsis rather than overlap */
        while (cp_canvas_text_width(cv, buf, CP_FONT_REGULAR, size) > limit && strlen(head) > 4) {
            size_t n = strlen(head) - 4;
            while (n > 0 && ((unsigned char)head[n] & 0xC0) == 0x80)
                n--;
            memcpy(head + n, "…", sizeof "…");
            snprintf(buf, sizeof buf, "%s%s", head, mark);
        }
        double w = cp_canvas_text_width(cv, buf, CP_FONT_REGULAR, size);
        double x = i == 0 ? l->left : i == 1 ? l->left + (W - w) / 2 : l->left + W - w;
        cp_canvas_set_color(cv, grey);
        cp_canvas_text(cv, x, base, buf, CP_FONT_REGULAR, size, 0);
    }
    cp_canvas_set_color(cv, rule);
    cp_canvas_set_line_width(cv, 0.4);
    cp_canvas_set_dash(cv, NULL, 0, 0);
    cp_canvas_move_to(cv, l->left, line_y);
    cp_canvas_line_to(cv, l->left + W, line_y);
    cp_canvas_stroke(cv);
}
