/*
 * render.c — laying out and drawing a figure on a cp_canvas (plot.h).
 *
 * Layout (a constrained layout, as matplotlib's): the figure title on top
 * and the caption at the bottom, each wrapped to the width, the panels in a
 * grid between. Each panel's margins are measured from its actual tick
 * labels, axis labels, title and a legend placed below the axes, then made
 * equal along a column (left, right) and a row (top, bottom), and the
 * plot areas are all the same size. Ticks depend on the plot size and the
 * margins on the ticks, so the layout is done twice; the second pass's
 * ticks are drawn. A legend left to "best" goes inside the axes when it is
 * small beside them and a place there is clear of the data, else below
 * them (one more layout).
 *
 * Placement (place_panel) works on a map of the plot area in cells of
 * about 1 pt marking where series lines, markers and the zero line are
 * drawn (occ): the legend, then the event labels, then the peak labels go
 * to the first candidate place that meets no marked cell, no event line
 * and no text placed before. An event line whose label finds no place is
 * left out with it and its label added to the caption (a new layout);
 * a peak label without a place is left out.
 *
 * Whatever cannot be laid out so (text clipped, axes too flat for their
 * tick labels, plot areas under CP_PLOT_MIN_AREA_SHARE of the page) is an
 * error naming it and the smallest larger page found that fits.
 *
 * Sizes follow the style (style.h): text from its base size (ticks 0.9x,
 * legend and caption 0.85x, figure title 1.15x), pads and tick lengths in
 * proportion to it, so a 7 pt figure is a 10 pt one scaled down.
 *
 * Style follows matplotlib's defaults: four spines of 0.8 pt, outward ticks
 * of 3.5 pt on the bottom and left, tick labels 3.5 pt from the ticks, light
 * grid lines behind the data, a legend with a translucent white box in the
 * first corner clear of the data.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plot/figure_impl.h"
#include "plot/ticks.h"

#define HALF_PI 1.57079632679489661923

/* Text sizes and the lengths that go with them (at a 10 pt base: ticks of
 * 3.5 pt, 3.5 pt from their labels, labels 4 pt from the tick labels, 3 pt
 * from the edge). */
typedef struct fonts {
    double tick, label, title, legend, caption, ftitle;
    double tick_len, tick_pad, label_pad, outer;
    double axes_w;
    double base, k; /* the base text size, and it over 10 pt */
    const cp_style *style;
} fonts;

#define TICK_LEN (f->tick_len)
#define TICK_PAD (f->tick_pad)
#define LABEL_PAD (f->label_pad)
#define OUTER_PAD (f->outer)

/* Legend geometry: entries in cols columns of colw, rows rows. */
typedef struct legend_geom {
    int mode; /* 0 none, 1 inside, 2 below the axes */
    size_t n;
    int cols, rows;
    double colw, w, h;
} legend_geom;

typedef struct rect {
    double x, y, w, h;
} rect;

typedef struct panel_lay {
    const cp_panel *p;
    rect cell, area;
    cp_ticks xt, yt, y2t;
    int show_x;
    double xdmin, xdmax;
    double left, right, top, bottom;
    double bottom_base; /* bottom margin without a legend below the axes */
    cp_legend_loc loc;  /* effective legend position */
    const char *xlab, *ylab, *y2lab; /* the labels drawn: long, or short where needed */
    legend_geom lg;
    /* what place_panel decided, which the drawing follows */
    rect lbox;                       /* the legend's box */
    rect *lab;                       /* per annotation: its label's box */
    unsigned char *lab_st;           /* per annotation: LAB_* */
    const unsigned char *force_drop; /* per annotation: event lines to leave out, or NULL */
} panel_lay;

/* What became of an annotation's label. */
enum { LAB_NONE = 0, LAB_DRAWN, LAB_DROPPED /* an event line left out with its label */ };

/* Peak markers: a dot on a white ring. */
#define PEAK_RING 3.6
#define PEAK_DOT 2.6

static const cp_color black = {0, 0, 0, 1};

/* --- data ranges ----------------------------------------------------------- */

static void x_range(const cp_panel *p, double *lo, double *hi)
{
    double mn = HUGE_VAL, mx = -HUGE_VAL;
    for (size_t i = 0; i < p->n_series; i++) {
        const cp_series *s = &p->series[i];
        for (size_t k = 0; k < s->n; k++)
            if (isfinite(s->x[k]) && isfinite(s->y[k])) {
                mn = fmin(mn, s->x[k]);
                mx = fmax(mx, s->x[k]);
            }
    }
    for (size_t i = 0; i < p->n_annots; i++)
        if (p->annots[i].kind != CP_ANNOT_TEXT) {
            mn = fmin(mn, p->annots[i].x);
            mx = fmax(mx, p->annots[i].x);
        }
    *lo = mn;
    *hi = mx;
}

/* --- ticks ----------------------------------------------------------------- */

static double max_label_width(cp_canvas *cv, const cp_ticks *t, double size)
{
    double w = 0.0;
    char buf[64];
    for (size_t i = 0; i < t->n; i++)
        w = fmax(w, cp_canvas_text_width(cv, cp_ticks_label(t, t->v[i], buf, sizeof buf),
                                         CP_FONT_REGULAR, size));
    return w;
}

/* Ticks of an axis of `len` points; horizontal axes also keep labels apart. */
static void axis_ticks(cp_canvas *cv, const cp_axis_desc *a, double lo, double hi,
                       double len, double per_tick, int horizontal, double fsize,
                       cp_ticks *t)
{
    int max_ticks = (int)floor(len / per_tick);
    if (max_ticks > 9)
        max_ticks = 9;
    if (max_ticks < 3)
        max_ticks = 3;
    for (;;) {
        if (a->step > 0.0)
            cp_ticks_fixed(lo, hi, a->step, max_ticks, t);
        else
            cp_ticks_compute(lo, hi, max_ticks, t);
        if (a->step > 0.0 || max_ticks <= 3 || t->n < 2)
            return;
        double spacing = len * t->step / (hi - lo);
        double need = horizontal ? max_label_width(cv, t, fsize) + 0.8 * fsize : 1.3 * fsize;
        if (spacing >= need)
            return;
        max_ticks--;
    }
}

static void limits_of(const cp_axis_desc *a, double dmin, double dmax, double *lo, double *hi)
{
    if (a->fixed) {
        *lo = a->lo;
        *hi = a->hi;
    } else {
        cp_ticks_auto_limits(dmin, dmax, a->margin, 1, lo, hi);
    }
}

static void make_ticks(cp_canvas *cv, panel_lay *pl, const fonts *f, double pw, double ph)
{
    const cp_panel *p = pl->p;
    double xlo, xhi, ylo, yhi, dmin, dmax;
    if (p->x.fixed) {
        xlo = p->x.lo;
        xhi = p->x.hi;
    } else {
        cp_ticks_auto_limits(pl->xdmin, pl->xdmax, p->x.margin, 1, &xlo, &xhi);
    }
    axis_ticks(cv, &p->x, xlo, xhi, pw, 3.0 * f->tick, 1, f->tick, &pl->xt);
    if (!cp_panel_y_data_range(p, xlo, xhi, &dmin, &dmax)) {
        dmin = HUGE_VAL; /* no data: limits_of takes the default range */
        dmax = -HUGE_VAL;
    }
    limits_of(&p->y, dmin, dmax, &ylo, &yhi);
    axis_ticks(cv, &p->y, ylo, yhi, ph, 2.2 * f->tick, 0, f->tick, &pl->yt);
    if (p->y2_factor != 0.0) {
        double a = ylo * p->y2_factor, b = yhi * p->y2_factor;
        cp_axis_desc auto_axis;
        memset(&auto_axis, 0, sizeof auto_axis);
        axis_ticks(cv, &auto_axis, fmin(a, b), fmax(a, b), ph, 2.2 * f->tick, 0, f->tick,
                   &pl->y2t);
    }
}

/* --- margins ----------------------------------------------------------------- */

static double text_h(cp_canvas *cv, cp_font_face face, double size, double *asc,
                     double *desc)
{
    double a = 0.0, d = 0.0;
    cp_canvas_font_extents(cv, face, size, &a, &d);
    if (asc)
        *asc = a;
    if (desc)
        *desc = d;
    return a + d;
}

static void measure(cp_canvas *cv, panel_lay *pl, const fonts *f)
{
    const cp_panel *p = pl->p;
    double tick_h = text_h(cv, CP_FONT_REGULAR, f->tick, NULL, NULL);
    double label_h = text_h(cv, CP_FONT_REGULAR, f->label, NULL, NULL);
    double title_h = text_h(cv, CP_FONT_REGULAR, f->title, NULL, NULL);
    char buf[64];

    pl->left = TICK_LEN + TICK_PAD + max_label_width(cv, &pl->yt, f->tick) + OUTER_PAD;
    if (p->y.label)
        pl->left += LABEL_PAD + label_h;
    double first_half = 0.0, last_half = 0.0;
    if (pl->show_x && pl->xt.n > 0) {
        first_half = 0.5 * cp_canvas_text_width(
                               cv, cp_ticks_label(&pl->xt, pl->xt.v[0], buf, sizeof buf),
                               CP_FONT_REGULAR, f->tick);
        last_half = 0.5 * cp_canvas_text_width(
                              cv, cp_ticks_label(&pl->xt, pl->xt.v[pl->xt.n - 1], buf, sizeof buf),
                              CP_FONT_REGULAR, f->tick);
    }
    pl->left = fmax(pl->left, first_half + OUTER_PAD);
    if (p->y2_factor != 0.0) {
        pl->right = TICK_LEN + TICK_PAD + max_label_width(cv, &pl->y2t, f->tick) + OUTER_PAD;
        if (p->y2_label)
            pl->right += LABEL_PAD + label_h;
    } else {
        pl->right = fmax(10.0, last_half + OUTER_PAD);
    }
    if (pl->show_x) {
        pl->bottom = TICK_LEN + TICK_PAD + tick_h + OUTER_PAD;
        if (p->x.label || pl->xt.exp10)
            pl->bottom += LABEL_PAD + label_h;
    } else {
        pl->bottom = TICK_LEN + 4.0 * f->tick_len / 3.5;
    }
    pl->bottom_base = pl->bottom;
    if (pl->lg.mode == 2)
        pl->bottom += 0.6 * f->legend + pl->lg.h;
    pl->top = p->title ? title_h + 6.0 : 6.0;
    if (pl->yt.exp10 || (p->y2_factor != 0.0 && pl->y2t.exp10))
        pl->top = fmax(pl->top, tick_h + 6.0);
}

/* --- legend geometry ------------------------------------------------------ */

static double legend_pad(const fonts *f) { return 0.45 * f->legend; }
static double legend_sample(const fonts *f) { return 2.0 * f->legend; }
static double legend_gap(const fonts *f) { return 0.6 * f->legend; }
static double legend_row(const fonts *f) { return 1.3 * f->legend; }
static double legend_colgap(const fonts *f) { return 1.2 * f->legend; }

/* Geometry of the legend of p in `cols` columns at most (0: one column
 * inside; otherwise as many as fit in width w, below the axes). */
static void legend_measure(cp_canvas *cv, const cp_panel *p, const fonts *f, int below,
                           double w, legend_geom *g)
{
    memset(g, 0, sizeof *g);
    double tw = 0.0;
    for (size_t i = 0; i < p->n_series; i++)
        if (p->series[i].label) {
            g->n++;
            tw = fmax(tw, cp_canvas_text_width(cv, p->series[i].label, CP_FONT_REGULAR,
                                               f->legend));
        }
    if (g->n == 0)
        return;
    double asc, desc;
    cp_canvas_font_extents(cv, CP_FONT_REGULAR, f->legend, &asc, &desc);
    double pad = legend_pad(f), row = legend_row(f);
    g->colw = legend_sample(f) + legend_gap(f) + tw;
    g->cols = 1;
    if (below) {
        double cg = legend_colgap(f);
        int fit = (int)floor((w - 2.0 * pad + cg) / (g->colw + cg));
        g->cols = fit < 1 ? 1 : fit > (int)g->n ? (int)g->n : fit;
        /* as few rows as that many columns allow, then as few columns */
        g->rows = (int)((g->n + (size_t)g->cols - 1) / (size_t)g->cols);
        g->cols = (int)((g->n + (size_t)g->rows - 1) / (size_t)g->rows);
        g->w = 2.0 * pad + g->cols * g->colw + (g->cols - 1) * cg;
    } else {
        g->rows = (int)g->n;
        g->w = 2.0 * pad + g->colw;
    }
    g->h = 2.0 * pad + (double)g->rows * row - (row - asc - desc);
    g->mode = below ? 2 : 1;
}

/* --- caption ------------------------------------------------------------------ */

#define MAX_CAPTION_LINES 16

/* Greedy word wrap of text into at most max_lines lines of width w.
 * starts[i], lens[i] index the text. Returns the line count; *fits = 0 when
 * the text needs more lines or one word alone is wider than w. */
static size_t wrap(cp_canvas *cv, const char *text, cp_font_face face, double size, double w,
                   size_t max_lines, size_t *starts, size_t *lens, int *fits)
{
    size_t nlines = 0, pos = 0, total = strlen(text);
    *fits = 1;
    char *tmp = malloc(total + 1);
    if (!tmp) {
        *fits = 0;
        return 0;
    }
    for (;;) {
        while (text[pos] == ' ')
            pos++;
        if (pos >= total)
            break;
        if (nlines == max_lines) {
            *fits = 0;
            break;
        }
        size_t best = 0, end = pos;
        while (end <= total) {
            size_t next = end;
            while (next < total && text[next] != ' ')
                next++;
            memcpy(tmp, text + pos, next - pos);
            tmp[next - pos] = '\0';
            double tw = cp_canvas_text_width(cv, tmp, face, size);
            if (best > 0 && tw > w)
                break;
            if (best == 0 && tw > w)
                *fits = 0; /* one word wider than the line */
            best = next - pos;
            if (next >= total)
                break;
            end = next + 1;
        }
        starts[nlines] = pos;
        lens[nlines] = best;
        nlines++;
        pos += best;
    }
    free(tmp);
    return nlines;
}

/* --- drawing helpers --------------------------------------------------------- */

static void set_dash_for(cp_canvas *cv, cp_line_style ls, double w)
{
    /* matplotlib's dash patterns, scaled by the line width. */
    double d[4];
    switch (ls) {
    case CP_LINE_DASHED:
        d[0] = 3.7 * w;
        d[1] = 1.6 * w;
        cp_canvas_set_dash(cv, d, 2, 0.0);
        break;
    case CP_LINE_DOTTED:
        d[0] = 1.0 * w;
        d[1] = 1.65 * w;
        cp_canvas_set_dash(cv, d, 2, 0.0);
        break;
    case CP_LINE_DASHDOT:
        d[0] = 6.4 * w;
        d[1] = 1.6 * w;
        d[2] = 1.0 * w;
        d[3] = 1.6 * w;
        cp_canvas_set_dash(cv, d, 4, 0.0);
        break;
    case CP_LINE_LONGDASH:
        d[0] = 8.0 * w;
        d[1] = 3.0 * w;
        cp_canvas_set_dash(cv, d, 2, 0.0);
        break;
    case CP_LINE_DASHDOTDOT: {
        double e[6] = {6.4 * w, 1.6 * w, 1.0 * w, 1.6 * w, 1.0 * w, 1.6 * w};
        cp_canvas_set_dash(cv, e, 6, 0.0);
        break;
    }
    default: cp_canvas_set_dash(cv, NULL, 0, 0.0); break;
    }
}

static double map_x(const panel_lay *pl, double x)
{
    return pl->area.x + (x - pl->xt.lo) / (pl->xt.hi - pl->xt.lo) * pl->area.w;
}

static double map_y(const panel_lay *pl, double y)
{
    return pl->area.y + pl->area.h - (y - pl->yt.lo) / (pl->yt.hi - pl->yt.lo) * pl->area.h;
}

/* Liang-Barsky: clip segment (x0,y0)-(x1,y1) to r; 0 when outside. */
static int clip_segment(const rect *r, double *x0, double *y0, double *x1, double *y1)
{
    double t0 = 0.0, t1 = 1.0, dx = *x1 - *x0, dy = *y1 - *y0;
    double pv[4] = {-dx, dx, -dy, dy};
    double qv[4] = {*x0 - r->x, r->x + r->w - *x0, *y0 - r->y, r->y + r->h - *y0};
    for (int i = 0; i < 4; i++) {
        if (pv[i] == 0.0) {
            if (qv[i] < 0.0)
                return 0;
        } else {
            double t = qv[i] / pv[i];
            if (pv[i] < 0.0) {
                if (t > t1)
                    return 0;
                if (t > t0)
                    t0 = t;
            } else {
                if (t < t0)
                    return 0;
                if (t < t1)
                    t1 = t;
            }
        }
    }
    double ax = *x0 + t0 * dx, ay = *y0 + t0 * dy;
    double bx = *x0 + t1 * dx, by = *y0 + t1 * dy;
    *x0 = ax;
    *y0 = ay;
    *x1 = bx;
    *y1 = by;
    return 1;
}

static void draw_marker(cp_canvas *cv, cp_marker m, double x, double y, double size)
{
    double r = 0.5 * size;
    switch (m) {
    case CP_MARKER_CIRCLE: cp_canvas_circle(cv, x, y, r); break;
    case CP_MARKER_SQUARE: cp_canvas_rectangle(cv, x - r, y - r, 2 * r, 2 * r); break;
    case CP_MARKER_TRIANGLE:
        cp_canvas_move_to(cv, x, y - r);
        cp_canvas_line_to(cv, x + r * 0.866, y + 0.5 * r);
        cp_canvas_line_to(cv, x - r * 0.866, y + 0.5 * r);
        cp_canvas_close_path(cv);
        break;
    case CP_MARKER_DOWN:
        cp_canvas_move_to(cv, x, y + r);
        cp_canvas_line_to(cv, x + r * 0.866, y - 0.5 * r);
        cp_canvas_line_to(cv, x - r * 0.866, y - 0.5 * r);
        cp_canvas_close_path(cv);
        break;
    case CP_MARKER_DIAMOND:
        cp_canvas_move_to(cv, x, y - 1.2 * r);
        cp_canvas_line_to(cv, x + 0.85 * r, y);
        cp_canvas_line_to(cv, x, y + 1.2 * r);
        cp_canvas_line_to(cv, x - 0.85 * r, y);
        cp_canvas_close_path(cv);
        break;
    case CP_MARKER_PLUS:
    case CP_MARKER_CROSS: {
        /* strokes, not areas: a plus or cross of 1/4 the marker's size */
        double a = m == CP_MARKER_PLUS ? r * 1.15 : r * 0.85;
        cp_canvas_set_line_width(cv, 0.25 * size);
        cp_canvas_set_dash(cv, NULL, 0, 0.0);
        if (m == CP_MARKER_PLUS) {
            cp_canvas_move_to(cv, x - a, y);
            cp_canvas_line_to(cv, x + a, y);
            cp_canvas_move_to(cv, x, y - a);
            cp_canvas_line_to(cv, x, y + a);
        } else {
            cp_canvas_move_to(cv, x - a, y - a);
            cp_canvas_line_to(cv, x + a, y + a);
            cp_canvas_move_to(cv, x - a, y + a);
            cp_canvas_line_to(cv, x + a, y - a);
        }
        cp_canvas_stroke(cv);
        return;
    }
    default: return;
    }
    cp_canvas_fill(cv);
}

static void draw_series(cp_canvas *cv, const panel_lay *pl, const fonts *f, const cp_series *s)
{
    /* Clip in device space to a slightly larger box first, so that far-away
     * points never reach the backend as huge coordinates. */
    rect box = {pl->area.x - 10, pl->area.y - 10, pl->area.w + 20, pl->area.h + 20};
    cp_canvas_set_color(cv, cp_style_color(f->style, s->st.color));
    cp_canvas_set_line_width(cv, s->st.width);
    set_dash_for(cv, s->st.line, s->st.width);
    int have_prev = 0, pen = 0, drawn = 0;
    double px = 0, py = 0, ex = 0, ey = 0;
    for (size_t k = 0; k < s->n; k++) {
        if (!isfinite(s->x[k]) || !isfinite(s->y[k])) {
            have_prev = 0;
            pen = 0;
            continue;
        }
        double x = map_x(pl, s->x[k]), y = map_y(pl, s->y[k]);
        if (have_prev) {
            double x0 = px, y0 = py, x1 = x, y1 = y;
            if (clip_segment(&box, &x0, &y0, &x1, &y1)) {
                if (!pen || x0 != ex || y0 != ey)
                    cp_canvas_move_to(cv, x0, y0);
                cp_canvas_line_to(cv, x1, y1);
                pen = 1;
                drawn = 1;
                ex = x1;
                ey = y1;
            } else {
                pen = 0;
            }
        }
        px = x;
        py = y;
        have_prev = 1;
    }
    if (drawn)
        cp_canvas_stroke(cv);
    cp_canvas_set_dash(cv, NULL, 0, 0.0);
    if (s->st.marker != CP_MARKER_NONE) {
        size_t every = s->st.marker_every ? s->st.marker_every : 1;
        for (size_t k = s->st.marker_start; k < s->n; k += every) {
            if (!isfinite(s->x[k]) || !isfinite(s->y[k]))
                continue;
            double x = map_x(pl, s->x[k]), y = map_y(pl, s->y[k]);
            if (x >= box.x && x <= box.x + box.w && y >= box.y && y <= box.y + box.h)
                draw_marker(cv, s->st.marker, x, y, s->st.marker_size);
        }
    }
}

static int overlaps(const rect *a, const rect *b)
{
    return a->x < b->x + b->w && b->x < a->x + a->w && a->y < b->y + b->h &&
           b->y < a->y + a->h;
}

/* --- where the data are ------------------------------------------------------- */

/* Cells of about 1 pt over a plot area, marking every cell a series line
 * or marker (or a peak marker) touches as drawn, widened by half its width
 * and OCC_PAD; a summed-area table over them answers "does this box touch
 * the data?" in constant time. Conservative: a box that meets no marked
 * cell is clear of every curve. */
typedef struct occ {
    double x, y, cell;
    int cols, rows;
    unsigned char *bits;
    uint32_t *sat; /* (cols + 1) x (rows + 1) */
} occ;

#define OCC_PAD 0.5
#define OCC_MAX_CELLS 4e6

static void occ_free(occ *o)
{
    free(o->bits);
    free(o->sat);
    o->bits = NULL;
    o->sat = NULL;
}

/* The cells (clamped to the grid) of the box x0..x1, y0..y1; 0 when it
 * misses the grid. */
static int occ_cells(const occ *o, double x0, double y0, double x1, double y1, int *c0, int *r0,
                     int *c1, int *r1)
{
    double a = floor((x0 - o->x) / o->cell), b = floor((x1 - o->x) / o->cell);
    double c = floor((y0 - o->y) / o->cell), d = floor((y1 - o->y) / o->cell);
    if (!(b >= 0.0 && d >= 0.0 && a < o->cols && c < o->rows))
        return 0;
    *c0 = a < 0.0 ? 0 : (int)a;
    *c1 = b >= o->cols ? o->cols - 1 : (int)b;
    *r0 = c < 0.0 ? 0 : (int)c;
    *r1 = d >= o->rows ? o->rows - 1 : (int)d;
    return 1;
}

static void occ_mark(occ *o, double x0, double y0, double x1, double y1)
{
    int c0, r0, c1, r1;
    if (!occ_cells(o, x0, y0, x1, y1, &c0, &r0, &c1, &r1))
        return;
    for (int r = r0; r <= r1; r++)
        memset(o->bits + (size_t)r * (size_t)o->cols + (size_t)c0, 1, (size_t)(c1 - c0 + 1));
}

/* A line from (x0, y0) to (x1, y1) widened by pad on each side, in pieces
 * no longer than a cell. */
static void occ_segment(occ *o, double x0, double y0, double x1, double y1, double pad)
{
    double len = hypot(x1 - x0, y1 - y0);
    int n = (int)ceil(len / o->cell);
    if (n < 1)
        n = 1;
    for (int i = 0; i < n; i++) {
        double a = (double)i / n, b = (double)(i + 1) / n;
        double ax = x0 + a * (x1 - x0), ay = y0 + a * (y1 - y0);
        double bx = x0 + b * (x1 - x0), by = y0 + b * (y1 - y0);
        occ_mark(o, fmin(ax, bx) - pad, fmin(ay, by) - pad, fmax(ax, bx) + pad,
                 fmax(ay, by) + pad);
    }
}

/* Number of marked cells a box meets (0: it is clear of the data). */
static uint32_t occ_count(const occ *o, const rect *r)
{
    int c0, r0, c1, r1;
    if (!o->sat || !occ_cells(o, r->x, r->y, r->x + r->w, r->y + r->h, &c0, &r0, &c1, &r1))
        return 0;
    size_t W = (size_t)o->cols + 1, a = (size_t)r0 * W, b = (size_t)(r1 + 1) * W;
    size_t lc = (size_t)c0, rc = (size_t)(c1 + 1);
    return o->sat[b + rc] - o->sat[a + rc] - o->sat[b + lc] + o->sat[a + lc];
}

/* Half the size of the box a marker of `size` covers (the diamond and the
 * plus reach furthest, with their strokes). */
static double marker_half(double size) { return 0.75 * size; }

/* Where the series of the panel, their markers, its peak markers and its
 * zero line are drawn. */
static cp_status occ_build(const panel_lay *pl, occ *o, cp_error *err)
{
    const cp_panel *p = pl->p;
    const rect *A = &pl->area;
    memset(o, 0, sizeof *o);
    double aw = fmax(A->w, 0.0), ah = fmax(A->h, 0.0); /* a squeezed layout: refused later */
    o->cell = 1.0;
    while ((aw / o->cell + 2.0) * (ah / o->cell + 2.0) > OCC_MAX_CELLS)
        o->cell *= 2.0;
    o->x = A->x;
    o->y = A->y;
    o->cols = (int)ceil(aw / o->cell) + 1;
    o->rows = (int)ceil(ah / o->cell) + 1;
    size_t nc = (size_t)o->cols * (size_t)o->rows;
    o->bits = calloc(nc, 1);
    o->sat = calloc(((size_t)o->cols + 1) * ((size_t)o->rows + 1), sizeof *o->sat);
    if (!o->bits || !o->sat) {
        occ_free(o);
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory laying out a figure");
    }
    for (size_t i = 0; i < p->n_series; i++) {
        const cp_series *s = &p->series[i];
        double pad = 0.5 * s->st.width + OCC_PAD;
        int have = 0;
        double px = 0, py = 0;
        for (size_t k = 0; k < s->n; k++) {
            if (!isfinite(s->x[k]) || !isfinite(s->y[k])) {
                have = 0;
                continue;
            }
            double x = map_x(pl, s->x[k]), y = map_y(pl, s->y[k]);
            if (have) {
                double x0 = px, y0 = py, x1 = x, y1 = y;
                if (clip_segment(A, &x0, &y0, &x1, &y1))
                    occ_segment(o, x0, y0, x1, y1, pad);
            }
            px = x;
            py = y;
            have = 1;
        }
        if (s->st.marker != CP_MARKER_NONE) {
            size_t every = s->st.marker_every ? s->st.marker_every : 1;
            double h = marker_half(s->st.marker_size) + OCC_PAD;
            for (size_t k = s->st.marker_start; k < s->n; k += every) {
                if (!isfinite(s->x[k]) || !isfinite(s->y[k]))
                    continue;
                double x = map_x(pl, s->x[k]), y = map_y(pl, s->y[k]);
                occ_mark(o, x - h, y - h, x + h, y + h);
            }
        }
    }
    for (size_t i = 0; i < p->n_annots; i++) {
        const cp_annot *a = &p->annots[i];
        if (a->kind != CP_ANNOT_POINT)
            continue;
        double x = map_x(pl, a->x), y = map_y(pl, a->y), h = PEAK_RING + OCC_PAD;
        occ_mark(o, x - h, y - h, x + h, y + h);
    }
    if (pl->yt.lo < 0.0 && pl->yt.hi > 0.0) {
        /* the zero line (draw_zero_line) */
        double y0 = map_y(pl, 0.0), h = 0.3 + OCC_PAD;
        occ_mark(o, A->x, y0 - h, A->x + A->w, y0 + h);
    }
    size_t W = (size_t)o->cols + 1;
    for (int r = 0; r < o->rows; r++) {
        uint32_t run = 0;
        for (int c = 0; c < o->cols; c++) {
            run += o->bits[(size_t)r * (size_t)o->cols + (size_t)c];
            size_t above = (size_t)r * W + (size_t)(c + 1);
            o->sat[above + W] = o->sat[above] + run;
        }
    }
    return CP_OK;
}

/* --- placing the legend and the labels ---------------------------------------- */

/* Boxes of texts placed in a panel so far (notes, the legend, labels). */
#define MAX_BOXES 256
typedef struct boxes {
    rect r[MAX_BOXES];
    size_t n;
} boxes;

static void boxes_add(boxes *b, rect r)
{
    if (b->n < MAX_BOXES)
        b->r[b->n++] = r;
}

/* r leaves a 1 pt inset of the axes. */
static int outside_axes(const rect *A, const rect *r)
{
    return r->x < A->x + 1.0 || r->x + r->w > A->x + A->w - 1.0 || r->y < A->y + 1.0 ||
           r->y + r->h > A->y + A->h - 1.0;
}

/* Event line i is drawn: a vertical line inside the axes not left out. */
static int vline_drawn(const panel_lay *pl, size_t i, double *x)
{
    const cp_annot *a = &pl->p->annots[i];
    if (a->kind != CP_ANNOT_VLINE || (pl->lab_st && pl->lab_st[i] == LAB_DROPPED))
        return 0;
    double xv = map_x(pl, a->x);
    if (xv < pl->area.x - 0.01 || xv > pl->area.x + pl->area.w + 0.01)
        return 0;
    *x = xv;
    return 1;
}

/* Number of event lines (but self) drawn across r. */
static int vlines_across(const panel_lay *pl, const fonts *f, const rect *r, size_t self)
{
    int n = 0;
    double pad = 0.5 * f->axes_w + OCC_PAD;
    for (size_t j = 0; j < pl->p->n_annots; j++) {
        double x;
        if (j != self && vline_drawn(pl, j, &x) && x >= r->x - pad && x <= r->x + r->w + pad)
            n++;
    }
    return n;
}

/* r is free for a label: inside the axes, clear of the data, of every
 * text placed and of the other event lines. */
static int spot_free(const panel_lay *pl, const fonts *f, const occ *o, const boxes *placed,
                     const rect *r, size_t self)
{
    if (outside_axes(&pl->area, r) || occ_count(o, r) != 0)
        return 0;
    for (size_t j = 0; j < placed->n; j++)
        if (overlaps(r, &placed->r[j]))
            return 0;
    return vlines_across(pl, f, r, self) == 0;
}

/* Candidate corners of an inside legend of size (w, h), matplotlib's
 * "best" order (upper right first); first..last for a fixed corner. */
static int legend_candidates(const panel_lay *pl, const fonts *f, double w, double h,
                             double cand[8][2], int *first, int *last)
{
    const rect *A = &pl->area;
    double inset = 0.5 * f->legend;
    double left = A->x + inset, right = A->x + A->w - inset - w;
    double top = A->y + inset, bottom = A->y + A->h - inset - h;
    double cx = A->x + 0.5 * (A->w - w), cy = A->y + 0.5 * (A->h - h);
    double c[8][2] = {{right, top}, {left, top}, {left, bottom}, {right, bottom},
                      {right, cy},  {left, cy},  {cx, bottom},   {cx, top}};
    memcpy(cand, c, sizeof c);
    *first = 0;
    *last = 8;
    switch (pl->loc) {
    case CP_LEGEND_UPPER_RIGHT: *first = 0; *last = 1; break;
    case CP_LEGEND_UPPER_LEFT: *first = 1; *last = 2; break;
    case CP_LEGEND_LOWER_LEFT: *first = 2; *last = 3; break;
    case CP_LEGEND_LOWER_RIGHT: *first = 3; *last = 4; break;
    default: break;
    }
    return w <= A->w - 2.0 * inset && h <= A->h - 2.0 * inset;
}

/* Where an inside legend of w x h goes. A named corner is used as named.
 * "best": matplotlib's candidates in its order, else any place on a grid
 * of a quarter of the legend text size, nearest a corner; among the places
 * clear of the data the one crossing the fewest event lines (a candidate
 * before a grid place). Returns 1 when the box is clear of the data; 0,
 * with the candidate covering the fewest data, when no place is. */
static int legend_spot(const panel_lay *pl, const fonts *f, const occ *o, double w, double h,
                       rect *out)
{
    const rect *A = &pl->area;
    double cand[8][2];
    int first, last;
    int fits = legend_candidates(pl, f, w, h, cand, &first, &last);
    *out = (rect){cand[first][0], cand[first][1], w, h};
    if (!fits)
        return 0;
    if (pl->loc != CP_LEGEND_BEST)
        return occ_count(o, out) == 0;
    double best = HUGE_VAL;
    uint32_t least = UINT32_MAX;
    rect fallback = *out;
    for (int c = first; c < last; c++) {
        rect r = {cand[c][0], cand[c][1], w, h};
        uint32_t k = occ_count(o, &r);
        if (k < least) {
            least = k;
            fallback = r;
        }
        double cost = 1e6 * vlines_across(pl, f, &r, SIZE_MAX) + 1e-3 * c;
        if (k == 0 && cost < best) {
            best = cost;
            *out = r;
        }
    }
    if (best < 1.0)
        return 1; /* a candidate clear of data and lines */
    /* at most some 400 x 400 places, whatever the page */
    double inset = 0.5 * f->legend;
    double step = fmax(fmax(o->cell, 0.25 * f->legend), fmax(A->w, A->h) / 400.0);
    for (double y = A->y + inset; y <= A->y + A->h - inset - h + 1e-9; y += step)
        for (double x = A->x + inset; x <= A->x + A->w - inset - w + 1e-9; x += step) {
            rect r = {x, y, w, h};
            if (occ_count(o, &r) != 0)
                continue;
            double dx = fmin(x - A->x, A->x + A->w - x - w);
            double dy = fmin(y - A->y, A->y + A->h - y - h);
            double cost = 1e6 * vlines_across(pl, f, &r, SIZE_MAX) + 1.0 + dx + dy;
            if (cost < best) {
                best = cost;
                *out = r;
            }
        }
    if (isfinite(best))
        return 1;
    *out = fallback;
    return 0;
}

/* Where the legend goes below the axes: under the x axis and its label,
 * centred on the axes, kept in the cell. */
static rect legend_below(const panel_lay *pl, const fonts *f)
{
    const rect *A = &pl->area;
    rect box = {0, 0, pl->lg.w, pl->lg.h};
    box.x = A->x + 0.5 * (A->w - box.w);
    box.x = fmin(box.x, pl->cell.x + pl->cell.w - box.w);
    box.x = fmax(box.x, pl->cell.x);
    box.y = A->y + A->h + pl->bottom_base - OUTER_PAD + 0.6 * f->legend;
    return box;
}

/* Where the label (w x th) of event line i at x goes: the first place
 * clear of the data, the legend, other labels and other event lines, from
 * the top of the axes down, right of the line in the upper half, else left
 * of it there, else on either side lower down. 0 when there is none. */
static int event_label_spot(const panel_lay *pl, const fonts *f, const occ *o,
                            const boxes *placed, size_t i, double x, double w, double th,
                            rect *out)
{
    const rect *A = &pl->area;
    double step = 0.25 * th, top = A->y + 3.0, half = A->y + 0.5 * A->h, end = A->y + A->h - 2.0;
    for (int pass = 0; pass < 3; pass++)
        for (double y = pass < 2 ? top : half; y + th <= (pass < 2 ? fmin(half, end) : end);
             y += step)
            for (int side = 0; side < 2; side++) {
                if ((pass == 0 && side == 1) || (pass == 1 && side == 0))
                    continue;
                rect r = {side == 0 ? x + 3.0 : x - 3.0 - w, y, w, th};
                if (spot_free(pl, f, o, placed, &r, i)) {
                    *out = r;
                    return 1;
                }
            }
    return 0;
}

/* Distance from (x, y) to the nearest point of r. */
static double dist_to(const rect *r, double x, double y)
{
    double dx = x < r->x ? r->x - x : x > r->x + r->w ? x - r->x - r->w : 0.0;
    double dy = y < r->y ? r->y - y : y > r->y + r->h ? y - r->y - r->h : 0.0;
    return hypot(dx, dy);
}

/* A label at r for peak `self` at (x, y) reads as that peak's: every other
 * peak marker is clearly further from it. */
static int nearest_peak(const panel_lay *pl, const rect *r, size_t self, double x, double y)
{
    double own = dist_to(r, x, y);
    for (size_t j = 0; j < pl->p->n_annots; j++) {
        const cp_annot *a = &pl->p->annots[j];
        if (j == self || a->kind != CP_ANNOT_POINT)
            continue;
        if (dist_to(r, map_x(pl, a->x), map_y(pl, a->y)) < 1.5 * own + 2.0)
            return 0;
    }
    return 1;
}

/* Where the label (w x th) of peak marker i at (x, y) goes: beside the
 * marker, above or below it, a little further out each round, the first
 * place clear of everything and nearer to its marker than to any other.
 * 0 when there is none: the label is left out (the marker stays). */
static int peak_label_spot(const panel_lay *pl, const fonts *f, const occ *o,
                           const boxes *placed, size_t i, double x, double y, double w,
                           double th, rect *out)
{
    const double d0 = PEAK_RING + OCC_PAD + 1.5;
    for (int round = 0; round < 3; round++) {
        double d = d0 + 3.0 * round;
        rect cand[8] = {{x + d, y - d - th, w, th},   {x + d, y + d, w, th},
                        {x - d - w, y - d - th, w, th}, {x - d - w, y + d, w, th},
                        {x + d + 2.0, y - 0.5 * th, w, th}, {x - d - 2.0 - w, y - 0.5 * th, w, th},
                        {x - 0.5 * w, y - d - th, w, th}, {x - 0.5 * w, y + d, w, th}};
        for (int k = 0; k < 8; k++)
            if (spot_free(pl, f, o, placed, &cand[k], SIZE_MAX) &&
                nearest_peak(pl, &cand[k], i, x, y)) {
                *out = cand[k];
                return 1;
            }
    }
    return 0;
}

/* Decide where everything of the panel's plot area goes, once its layout
 * is final: notes at their points, then the legend, the event labels and
 * the peak labels, each clear of the data and of what came before. An
 * event line whose label finds no free place is left out with it (a line
 * without its label would not say what it marks), and so is one in
 * pl->force_drop. */
static cp_status place_panel(cp_canvas *cv, panel_lay *pl, const fonts *f, cp_error *err)
{
    const cp_panel *p = pl->p;
    size_t na = p->n_annots;
    free(pl->lab);
    free(pl->lab_st);
    pl->lab = calloc(na ? na : 1, sizeof *pl->lab);
    pl->lab_st = calloc(na ? na : 1, 1);
    if (!pl->lab || !pl->lab_st)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory laying out a figure");
    occ o;
    cp_status st = occ_build(pl, &o, err);
    if (st != CP_OK)
        return st;
    double asc, desc;
    text_h(cv, CP_FONT_REGULAR, f->legend, &asc, &desc);
    boxes *placed = malloc(sizeof *placed);
    if (!placed) {
        occ_free(&o);
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory laying out a figure");
    }
    placed->n = 0;
    for (size_t i = 0; i < na; i++)
        if (p->annots[i].kind == CP_ANNOT_VLINE && pl->force_drop && pl->force_drop[i])
            pl->lab_st[i] = LAB_DROPPED;
    for (size_t i = 0; i < na; i++) {
        const cp_annot *a = &p->annots[i];
        if (a->kind != CP_ANNOT_TEXT || !a->text)
            continue;
        double x = map_x(pl, a->x), y = map_y(pl, a->y);
        double w = cp_canvas_text_width(cv, a->text, CP_FONT_REGULAR, f->legend);
        pl->lab[i] = (rect){x, y - asc, w, asc + desc};
        pl->lab_st[i] = LAB_DRAWN;
        boxes_add(placed, pl->lab[i]);
    }
    if (pl->lg.mode == 1 && pl->lg.n > 0) {
        legend_spot(pl, f, &o, pl->lg.w, pl->lg.h, &pl->lbox);
        boxes_add(placed, pl->lbox);
    } else if (pl->lg.mode == 2 && pl->lg.n > 0) {
        pl->lbox = legend_below(pl, f);
    }
    for (size_t i = 0; i < na; i++) {
        const cp_annot *a = &p->annots[i];
        double x;
        if (a->kind != CP_ANNOT_VLINE || !a->text || !vline_drawn(pl, i, &x))
            continue;
        double w = cp_canvas_text_width(cv, a->text, CP_FONT_REGULAR, f->legend);
        rect r;
        if (event_label_spot(pl, f, &o, placed, i, x, w, asc + desc, &r)) {
            pl->lab[i] = r;
            pl->lab_st[i] = LAB_DRAWN;
            boxes_add(placed, r);
        } else {
            pl->lab_st[i] = LAB_DROPPED;
        }
    }
    for (size_t i = 0; i < na; i++) {
        const cp_annot *a = &p->annots[i];
        if (a->kind != CP_ANNOT_POINT || !a->text)
            continue;
        double x = map_x(pl, a->x), y = map_y(pl, a->y);
        double w = cp_canvas_text_width(cv, a->text, CP_FONT_REGULAR, f->legend);
        rect r;
        if (peak_label_spot(pl, f, &o, placed, i, x, y, w, asc + desc, &r)) {
            pl->lab[i] = r;
            pl->lab_st[i] = LAB_DRAWN;
            boxes_add(placed, r);
        }
    }
    free(placed);
    occ_free(&o);
    return CP_OK;
}

/* --- drawing the annotations -------------------------------------------------- */

/* The event lines the placement kept, dashed across the axes. */
static void draw_event_lines(cp_canvas *cv, const panel_lay *pl, const fonts *f)
{
    const rect *A = &pl->area;
    double dash[2] = {4.0, 2.5};
    for (size_t i = 0; i < pl->p->n_annots; i++) {
        double x;
        if (!vline_drawn(pl, i, &x))
            continue;
        cp_canvas_set_color(cv, cp_style_color(f->style, pl->p->annots[i].color));
        cp_canvas_set_line_width(cv, f->axes_w);
        cp_canvas_set_dash(cv, dash, 2, 0.0);
        cp_canvas_move_to(cv, x, A->y);
        cp_canvas_line_to(cv, x, A->y + A->h);
        cp_canvas_stroke(cv);
    }
    cp_canvas_set_dash(cv, NULL, 0, 0.0);
}

/* The peak markers (a dot on a white ring), then every label placed:
 * notes, event labels and peak labels. */
static void draw_marks_and_labels(cp_canvas *cv, const panel_lay *pl, const fonts *f)
{
    const cp_panel *p = pl->p;
    const rect *A = &pl->area;
    double asc, desc;
    text_h(cv, CP_FONT_REGULAR, f->legend, &asc, &desc);
    for (size_t i = 0; i < p->n_annots; i++) {
        const cp_annot *a = &p->annots[i];
        if (a->kind != CP_ANNOT_POINT)
            continue;
        double x = map_x(pl, a->x), y = map_y(pl, a->y);
        if (x < A->x - 0.01 || x > A->x + A->w + 0.01 || y < A->y - 0.01 ||
            y > A->y + A->h + 0.01)
            continue;
        cp_color white = {1, 1, 1, 1};
        cp_canvas_set_color(cv, white);
        cp_canvas_circle(cv, x, y, PEAK_RING);
        cp_canvas_fill(cv);
        cp_canvas_set_color(cv, cp_style_color(f->style, a->color));
        cp_canvas_circle(cv, x, y, PEAK_DOT);
        cp_canvas_fill(cv);
    }
    for (size_t i = 0; i < p->n_annots; i++) {
        const cp_annot *a = &p->annots[i];
        if (pl->lab_st[i] != LAB_DRAWN)
            continue;
        cp_color c = a->kind == CP_ANNOT_POINT ? black
                     : a->kind == CP_ANNOT_VLINE ? cp_style_color(f->style, a->color)
                                                 : a->color;
        cp_canvas_set_color(cv, c);
        cp_canvas_text(cv, pl->lab[i].x, pl->lab[i].y + asc, a->text, CP_FONT_REGULAR,
                       f->legend, 0.0);
    }
}

static void draw_legend(cp_canvas *cv, const panel_lay *pl, const fonts *f, rect box)
{
    const cp_panel *p = pl->p;
    const legend_geom *g = &pl->lg;
    if (g->mode == 0 || g->n == 0)
        return;
    double asc, desc;
    text_h(cv, CP_FONT_REGULAR, f->legend, &asc, &desc);
    double pad = legend_pad(f), sample = legend_sample(f), gap = legend_gap(f);
    double row = legend_row(f), cg = legend_colgap(f);
    cp_color fill = {1, 1, 1, 0.8}, edge = {0.8, 0.8, 0.8, 1};
    if (g->mode == 1) {
        cp_canvas_set_color(cv, fill);
        cp_canvas_rectangle(cv, box.x, box.y, box.w, box.h);
        cp_canvas_fill(cv);
        cp_canvas_set_color(cv, edge);
        cp_canvas_set_line_width(cv, f->axes_w);
        cp_canvas_rectangle(cv, box.x, box.y, box.w, box.h);
        cp_canvas_stroke(cv);
    }
    size_t k = 0;
    for (size_t i = 0; i < p->n_series; i++) {
        const cp_series *s = &p->series[i];
        if (!s->label)
            continue;
        /* filled column by column, as matplotlib's ncol */
        int col = (int)(k / (size_t)g->rows), rw = (int)(k % (size_t)g->rows);
        k++;
        double x0 = box.x + pad + col * (g->colw + cg);
        double y = box.y + pad + rw * row;
        double mid = y + 0.5 * (asc + desc);
        cp_canvas_set_color(cv, cp_style_color(f->style, s->st.color));
        /* a thick series (a tornado bar) gets a sample that fits its row,
         * so that the samples of neighbouring rows stay apart */
        double lw = fmin(s->st.width, 0.6 * (asc + desc));
        cp_canvas_set_line_width(cv, lw);
        set_dash_for(cv, s->st.line, lw);
        cp_canvas_move_to(cv, x0, mid);
        cp_canvas_line_to(cv, x0 + sample, mid);
        cp_canvas_stroke(cv);
        cp_canvas_set_dash(cv, NULL, 0, 0.0);
        if (s->st.marker != CP_MARKER_NONE)
            draw_marker(cv, s->st.marker, x0 + 0.5 * sample, mid, s->st.marker_size);
        cp_canvas_set_color(cv, black);
        cp_canvas_text(cv, x0 + sample + gap, y + asc, s->label, CP_FONT_REGULAR, f->legend,
                       0.0);
    }
}

/* The span a y label may use: from the top of the cell to the bottom of
 * the x tick labels (beside which there is nothing), without a legend below. */
static void ylabel_span(const panel_lay *pl, double *top, double *bottom)
{
    *top = pl->cell.y;
    *bottom = pl->area.y + pl->area.h + pl->bottom_base;
}

/* Baseline end (bottom) of a y label of length w: centred on the axes,
 * moved into its span where it would leave it. */
static double ylabel_bottom(const panel_lay *pl, double w)
{
    double top, bottom;
    ylabel_span(pl, &top, &bottom);
    double b = pl->area.y + 0.5 * (pl->area.h + w);
    if (b - w < top)
        b = top + w;
    if (b > bottom)
        b = bottom;
    return b;
}

/* Id of series k of panel pi for a group: its own, else its label, else
 * "series-P-K"; characters outside [A-Za-z0-9_-] become '-'. */
static void series_id(const cp_series *s, size_t pi, size_t k, char *buf, size_t n)
{
    const char *src = s->id ? s->id : s->label;
    if (!src) {
        snprintf(buf, n, "series-%zu-%zu", pi + 1, k + 1);
        return;
    }
    size_t o = 0;
    if (!((src[0] >= 'A' && src[0] <= 'Z') || (src[0] >= 'a' && src[0] <= 'z')))
        o = (size_t)snprintf(buf, n, "s-");
    for (const unsigned char *c = (const unsigned char *)src; *c && o + 1 < n; c++) {
        int ok = (*c >= 'A' && *c <= 'Z') || (*c >= 'a' && *c <= 'z') ||
                 (*c >= '0' && *c <= '9') || *c == '_' || *c == '-';
        if (ok)
            buf[o++] = (char)*c;
        else if ((*c & 0xc0) != 0x80 && o > 0 && buf[o - 1] != '-')
            buf[o++] = '-';
    }
    while (o > 1 && buf[o - 1] == '-')
        o--;
    buf[o] = '\0';
}

/* Ascent and descent of the tick and axis label fonts of a panel. */
typedef struct panel_text {
    double tasc, tdesc, lasc, ldesc;
} panel_text;

/* Light grid lines at the major ticks, behind everything. */
static void draw_grid(cp_canvas *cv, const panel_lay *pl, const fonts *f)
{
    const rect *A = &pl->area;
    if (!(pl->p->grid && f->style->grid))
        return;
    cp_color g = {0.87, 0.87, 0.87, 1};
    cp_canvas_set_color(cv, g);
    cp_canvas_set_line_width(cv, 0.5);
    for (size_t i = 0; i < pl->xt.n; i++) {
        double x = map_x(pl, pl->xt.v[i]);
        cp_canvas_move_to(cv, x, A->y);
        cp_canvas_line_to(cv, x, A->y + A->h);
    }
    for (size_t i = 0; i < pl->yt.n; i++) {
        double y = map_y(pl, pl->yt.v[i]);
        cp_canvas_move_to(cv, A->x, y);
        cp_canvas_line_to(cv, A->x + A->w, y);
    }
    if (pl->xt.n || pl->yt.n)
        cp_canvas_stroke(cv);
}

/* A zero line helps to read signed pulses (accelerations). */
static void draw_zero_line(cp_canvas *cv, const panel_lay *pl)
{
    const rect *A = &pl->area;
    if (!(pl->yt.lo < 0.0 && pl->yt.hi > 0.0))
        return;
    cp_color z = {0.55, 0.55, 0.55, 1};
    cp_canvas_set_color(cv, z);
    cp_canvas_set_line_width(cv, 0.6);
    cp_canvas_move_to(cv, A->x, map_y(pl, 0.0));
    cp_canvas_line_to(cv, A->x + A->w, map_y(pl, 0.0));
    cp_canvas_stroke(cv);
}

/* The series of panel pi, clipped to the axes, each in a group of its id. */
static void draw_data(cp_canvas *cv, const panel_lay *pl, size_t pi, const fonts *f)
{
    const cp_panel *p = pl->p;
    const rect *A = &pl->area;
    cp_canvas_clip_push(cv, A->x, A->y, A->w, A->h);
    for (size_t i = 0; i < p->n_series; i++) {
        char id[96];
        if (p->series[i].n == 0)
            continue;
        series_id(&p->series[i], pi, i, id, sizeof id);
        cp_canvas_group_begin(cv, id);
        draw_series(cv, pl, f, &p->series[i]);
        cp_canvas_group_end(cv);
    }
    cp_canvas_clip_pop(cv);
}

/* The frame and the major ticks: bottom, left, and right for a second y axis. */
static void draw_frame(cp_canvas *cv, const panel_lay *pl, const fonts *f)
{
    const cp_panel *p = pl->p;
    const rect *A = &pl->area;
    cp_canvas_set_color(cv, black);
    cp_canvas_set_line_width(cv, f->axes_w);
    cp_canvas_rectangle(cv, A->x, A->y, A->w, A->h);
    cp_canvas_stroke(cv);
    for (size_t i = 0; i < pl->xt.n; i++) {
        double x = map_x(pl, pl->xt.v[i]);
        cp_canvas_move_to(cv, x, A->y + A->h);
        cp_canvas_line_to(cv, x, A->y + A->h + TICK_LEN);
    }
    for (size_t i = 0; i < pl->yt.n; i++) {
        double y = map_y(pl, pl->yt.v[i]);
        cp_canvas_move_to(cv, A->x, y);
        cp_canvas_line_to(cv, A->x - TICK_LEN, y);
    }
    if (p->y2_factor != 0.0)
        for (size_t i = 0; i < pl->y2t.n; i++) {
            double y = map_y(pl, pl->y2t.v[i] / p->y2_factor);
            cp_canvas_move_to(cv, A->x + A->w, y);
            cp_canvas_line_to(cv, A->x + A->w + TICK_LEN, y);
        }
    cp_canvas_stroke(cv);
}

/* Minor ticks on the x and y axes where the panel asks for them; none on
 * an axis that would get more than 200. */
static void draw_minor_ticks(cp_canvas *cv, const panel_lay *pl, const fonts *f)
{
    const rect *A = &pl->area;
    if (!pl->p->minor)
        return;
    cp_canvas_set_line_width(cv, 0.75 * f->axes_w);
    int any = 0;
    const cp_ticks *ax[2] = {&pl->xt, &pl->yt};
    for (int k = 0; k < 2; k++) {
        const cp_ticks *t = ax[k];
        if (!(t->minor_step > 0.0) || (t->hi - t->lo) / t->minor_step > 200)
            continue;
        long long m0 = (long long)ceil(t->lo / t->minor_step - 1e-9);
        long long m1 = (long long)floor(t->hi / t->minor_step + 1e-9);
        for (long long m = m0; m <= m1; m++) {
            double v = (double)m * t->minor_step;
            if (k == 0) {
                double x = map_x(pl, v);
                cp_canvas_move_to(cv, x, A->y + A->h);
                cp_canvas_line_to(cv, x, A->y + A->h + 2.0);
            } else {
                double y = map_y(pl, v);
                cp_canvas_move_to(cv, A->x, y);
                cp_canvas_line_to(cv, A->x - 2.0, y);
            }
            any = 1;
        }
    }
    if (any)
        cp_canvas_stroke(cv);
}

/* Tick labels: below the x axis where it is shown, left of the y axis and
 * right of a second one. */
static void draw_tick_labels(cp_canvas *cv, const panel_lay *pl, const fonts *f,
                             const panel_text *t)
{
    const cp_panel *p = pl->p;
    const rect *A = &pl->area;
    char buf[64];
    cp_canvas_set_color(cv, black);
    if (pl->show_x)
        for (size_t i = 0; i < pl->xt.n; i++) {
            cp_ticks_label(&pl->xt, pl->xt.v[i], buf, sizeof buf);
            double w = cp_canvas_text_width(cv, buf, CP_FONT_REGULAR, f->tick);
            cp_canvas_text(cv, map_x(pl, pl->xt.v[i]) - 0.5 * w,
                           A->y + A->h + TICK_LEN + TICK_PAD + t->tasc, buf, CP_FONT_REGULAR,
                           f->tick, 0.0);
        }
    double ymid = 0.5 * (t->tasc - t->tdesc);
    for (size_t i = 0; i < pl->yt.n; i++) {
        cp_ticks_label(&pl->yt, pl->yt.v[i], buf, sizeof buf);
        double w = cp_canvas_text_width(cv, buf, CP_FONT_REGULAR, f->tick);
        cp_canvas_text(cv, A->x - TICK_LEN - TICK_PAD - w, map_y(pl, pl->yt.v[i]) + ymid, buf,
                       CP_FONT_REGULAR, f->tick, 0.0);
    }
    if (p->y2_factor != 0.0)
        for (size_t i = 0; i < pl->y2t.n; i++) {
            cp_ticks_label(&pl->y2t, pl->y2t.v[i], buf, sizeof buf);
            cp_canvas_text(cv, A->x + A->w + TICK_LEN + TICK_PAD,
                           map_y(pl, pl->y2t.v[i] / p->y2_factor) + ymid, buf, CP_FONT_REGULAR,
                           f->tick, 0.0);
        }
}

/* Baseline of the x label, and of the x scale factor at its right. */
static double xlabel_baseline(const panel_lay *pl, const fonts *f, const panel_text *t)
{
    const rect *A = &pl->area;
    return A->y + A->h + TICK_LEN + TICK_PAD + t->tasc + t->tdesc + LABEL_PAD + t->lasc;
}

/* Scale factors (×10ⁿ) once per axis: above the y axes, right of the x label. */
static void draw_scale_factors(cp_canvas *cv, const panel_lay *pl, const fonts *f,
                               const panel_text *t)
{
    const cp_panel *p = pl->p;
    const rect *A = &pl->area;
    char buf[64];
    if (pl->yt.exp10) {
        cp_ticks_scale_text(&pl->yt, buf, sizeof buf);
        cp_canvas_text(cv, A->x, A->y - 3.0 - t->tdesc, buf, CP_FONT_REGULAR, f->tick, 0.0);
    }
    if (p->y2_factor != 0.0 && pl->y2t.exp10) {
        cp_ticks_scale_text(&pl->y2t, buf, sizeof buf);
        double w = cp_canvas_text_width(cv, buf, CP_FONT_REGULAR, f->tick);
        cp_canvas_text(cv, A->x + A->w - w, A->y - 3.0 - t->tdesc, buf, CP_FONT_REGULAR,
                       f->tick, 0.0);
    }
    if (pl->show_x && pl->xt.exp10) {
        cp_ticks_scale_text(&pl->xt, buf, sizeof buf);
        double w = cp_canvas_text_width(cv, buf, CP_FONT_REGULAR, f->tick);
        cp_canvas_text(cv, A->x + A->w - w, xlabel_baseline(pl, f, t), buf, CP_FONT_REGULAR,
                       f->tick, 0.0);
    }
}

/* The axis labels (the y labels turned a quarter) and the panel title. */
static void draw_axis_labels(cp_canvas *cv, const panel_lay *pl, const fonts *f,
                             const panel_text *t)
{
    const cp_panel *p = pl->p;
    const rect *A = &pl->area;
    if (pl->show_x && pl->xlab) {
        double w = cp_canvas_text_width(cv, pl->xlab, CP_FONT_REGULAR, f->label);
        cp_canvas_text(cv, A->x + 0.5 * (A->w - w), xlabel_baseline(pl, f, t), pl->xlab,
                       CP_FONT_REGULAR, f->label, 0.0);
    }
    if (pl->ylab) {
        double w = cp_canvas_text_width(cv, pl->ylab, CP_FONT_REGULAR, f->label);
        double lx = A->x - pl->left + OUTER_PAD + t->lasc;
        cp_canvas_text(cv, lx, ylabel_bottom(pl, w), pl->ylab, CP_FONT_REGULAR, f->label,
                       HALF_PI);
    }
    if (p->y2_factor != 0.0 && pl->y2lab) {
        double w = cp_canvas_text_width(cv, pl->y2lab, CP_FONT_REGULAR, f->label);
        double rx = A->x + A->w + pl->right - OUTER_PAD - t->ldesc;
        cp_canvas_text(cv, rx, ylabel_bottom(pl, w), pl->y2lab, CP_FONT_REGULAR, f->label,
                       HALF_PI);
    }
    if (p->title) {
        double w = cp_canvas_text_width(cv, p->title, CP_FONT_REGULAR, f->title);
        double d;
        text_h(cv, CP_FONT_REGULAR, f->title, NULL, &d);
        cp_canvas_text(cv, A->x + 0.5 * (A->w - w), A->y - 6.0 - d + 0.5 * d, p->title,
                       CP_FONT_REGULAR, f->title, 0.0);
    }
}

/* A panel, back to front: grid, data, event lines, peak markers and the
 * labels placed (place_panel), frame and ticks, texts, legend. */
static void draw_panel(cp_canvas *cv, const panel_lay *pl, size_t pi, const fonts *f)
{
    panel_text t;
    text_h(cv, CP_FONT_REGULAR, f->tick, &t.tasc, &t.tdesc);
    text_h(cv, CP_FONT_REGULAR, f->label, &t.lasc, &t.ldesc);
    draw_grid(cv, pl, f);
    draw_zero_line(cv, pl);
    draw_data(cv, pl, pi, f);
    draw_event_lines(cv, pl, f);
    draw_marks_and_labels(cv, pl, f);
    draw_frame(cv, pl, f);
    draw_minor_ticks(cv, pl, f);
    draw_tick_labels(cv, pl, f, &t);
    draw_scale_factors(cv, pl, f, &t);
    draw_axis_labels(cv, pl, f, &t);
    draw_legend(cv, pl, f, pl->lbox);
}

/* --- the figure ---------------------------------------------------------------- */

/* Base text size of the figure: the style's, or (0: automatic) 10 pt at
 * 6.4 x 4 in and above, in proportion below, never under 7 pt. */
static double base_size(const cp_figure *fig, double w, double h)
{
    double b = fig->style.font_size;
    if (!(b > 0.0)) {
        double k = fmin(w / (6.4 * 72.0), h / (4.0 * 72.0));
        b = 10.0 * fmin(1.0, fmax(0.7, k));
    }
    return b * fig->font_scale;
}

typedef struct grid_geom {
    size_t rows, cols;
    double x, y;       /* the top left corner of the first cell */
    double hgap, vgap; /* between the cells */
    double cw, ch;
    double *mleft, *mright, *mtop, *mbottom;
} grid_geom;

/* The plot size every panel gets: the grid's extent less every row's
 * (column's) margins and the gaps, shared equally, so that the plot areas
 * are the same size whatever their margins (a panel showing the x tick
 * labels and a legend below is not flattened by them). */
static void equal_plot_size(const grid_geom *g, double *pw, double *ph)
{
    double sw = 0.0, sh = 0.0;
    for (size_t c = 0; c < g->cols; c++)
        sw += g->mleft[c] + g->mright[c];
    for (size_t r = 0; r < g->rows; r++)
        sh += g->mtop[r] + g->mbottom[r];
    double gw = g->cw * (double)g->cols, gh = g->ch * (double)g->rows;
    *pw = (gw - sw) / (double)g->cols;
    *ph = (gh - sh) / (double)g->rows;
}

/* Ticks and margins of every panel (two passes), then the cells and plot
 * areas: equal plot areas, each cell its area and its row's and column's
 * margins. */
static void lay_out(cp_canvas *cv, panel_lay *lay, size_t np, const fonts *f, grid_geom *g)
{
    size_t rows = g->rows, cols = g->cols;
    for (size_t c = 0; c < cols; c++) {
        g->mleft[c] = 5.0 * f->label;
        g->mright[c] = 1.2 * f->label;
    }
    for (size_t r = 0; r < rows; r++) {
        g->mtop[r] = 0.8 * f->label;
        g->mbottom[r] = 3.4 * f->label;
    }
    double pw = 0.0, ph = 0.0;
    for (int pass = 0; pass < 2; pass++) {
        equal_plot_size(g, &pw, &ph);
        for (size_t i = 0; i < np; i++) {
            panel_lay *pl = &lay[i];
            if (pl->lg.mode == 2)
                legend_measure(cv, pl->p, f, 1, g->cw - 2.0 * OUTER_PAD, &pl->lg);
            make_ticks(cv, pl, f, fmax(pw, 10.0), fmax(ph, 10.0));
            measure(cv, pl, f);
        }
        for (size_t c = 0; c < cols; c++)
            g->mleft[c] = g->mright[c] = 0.0;
        for (size_t r = 0; r < rows; r++)
            g->mtop[r] = g->mbottom[r] = 0.0;
        for (size_t i = 0; i < np; i++) {
            size_t r = i / cols, c = i % cols;
            g->mleft[c] = fmax(g->mleft[c], lay[i].left);
            g->mright[c] = fmax(g->mright[c], lay[i].right);
            g->mtop[r] = fmax(g->mtop[r], lay[i].top);
            g->mbottom[r] = fmax(g->mbottom[r], lay[i].bottom);
        }
    }
    equal_plot_size(g, &pw, &ph);
    for (size_t i = 0; i < np; i++) {
        panel_lay *pl = &lay[i];
        size_t r = i / cols, c = i % cols;
        double cx = g->x, cy = g->y;
        for (size_t k = 0; k < c; k++)
            cx += g->mleft[k] + pw + g->mright[k] + g->hgap;
        for (size_t k = 0; k < r; k++)
            cy += g->mtop[k] + ph + g->mbottom[k] + g->vgap;
        pl->cell = (rect){cx, cy, g->mleft[c] + pw + g->mright[c], g->mtop[r] + ph + g->mbottom[r]};
        pl->left = g->mleft[c];
        pl->right = g->mright[c];
        pl->area = (rect){cx + g->mleft[c], cy + g->mtop[r], pw, ph};
    }
}

/* A legend left to "best" stays inside when it takes at most a third of
 * the plot area and a place there is clear of the data (legend_spot);
 * returns 1 when it goes below the axes instead. */
static int legend_goes_below(cp_canvas *cv, panel_lay *pl, const fonts *f)
{
    legend_geom in;
    legend_measure(cv, pl->p, f, 0, 0.0, &in);
    if (in.n == 0)
        return 0;
    double cand[8][2];
    int first, last;
    if (!legend_candidates(pl, f, in.w, in.h, cand, &first, &last))
        return 1;
    if (in.w * in.h > pl->area.w * pl->area.h / 3.0)
        return 1;
    occ o;
    if (occ_build(pl, &o, NULL) != CP_OK)
        return 0; /* out of memory: found again when the panel is placed */
    rect r;
    int clear = legend_spot(pl, f, &o, in.w, in.h, &r);
    occ_free(&o);
    return !clear;
}

/* The first text of the panel that does not fit its cell, or NULL. */
static const char *panel_overflow(cp_canvas *cv, panel_lay *pl, const fonts *f,
                                  char *buf, size_t n)
{
    const cp_panel *p = pl->p;
    const rect *A = &pl->area;
    if (A->w < 4.0 * f->tick || A->h < 2.0 * f->tick) {
        snprintf(buf, n, "the plot area keeps %.0f x %.0f pt after the labels%s", A->w, A->h,
                 pl->lg.mode == 2 ? " and the legend below it" : "");
        return buf;
    }
    /* tick labels apart: a panel too flat for even three of them */
    double tick_th = text_h(cv, CP_FONT_REGULAR, f->tick, NULL, NULL);
    const cp_ticks *yts[2] = {&pl->yt, p->y2_factor != 0.0 ? &pl->y2t : NULL};
    for (int k = 0; k < 2; k++) {
        const cp_ticks *t = yts[k];
        if (!t || t->n < 2 || !(t->hi > t->lo))
            continue;
        double span = k == 0 ? t->hi - t->lo : fabs(pl->yt.hi - pl->yt.lo) * fabs(p->y2_factor);
        double gap = A->h * t->step / span;
        if (gap < tick_th) {
            snprintf(buf, n,
                     "the %sy tick labels, %.1f pt high, are %.1f pt apart on axes %.0f pt high",
                     k ? "right " : "", tick_th, gap, A->h);
            return buf;
        }
    }
    double lw, ytop, ybot;
    ylabel_span(pl, &ytop, &ybot);
    /* each label: the long one where it fits, else the short one */
    if (pl->ylab && p->y_short &&
        cp_canvas_text_width(cv, pl->ylab, CP_FONT_REGULAR, f->label) > ybot - ytop)
        pl->ylab = p->y_short;
    if (pl->y2lab && p->y2_short &&
        cp_canvas_text_width(cv, pl->y2lab, CP_FONT_REGULAR, f->label) > ybot - ytop)
        pl->y2lab = p->y2_short;
    double xroom = A->w + fmin(pl->left, pl->right) * 2.0 - 2.0 * OUTER_PAD;
    if (pl->xlab && p->x_short &&
        cp_canvas_text_width(cv, pl->xlab, CP_FONT_REGULAR, f->label) > xroom)
        pl->xlab = p->x_short;
    if (pl->ylab && (lw = cp_canvas_text_width(cv, pl->ylab, CP_FONT_REGULAR, f->label)) >
                        ybot - ytop) {
        snprintf(buf, n, "the y label \"%.60s\" is %.0f pt long beside axes %.0f pt high",
                 pl->ylab, lw, A->h);
        return buf;
    }
    if (p->y2_factor != 0.0 && pl->y2lab &&
        (lw = cp_canvas_text_width(cv, pl->y2lab, CP_FONT_REGULAR, f->label)) > ybot - ytop) {
        snprintf(buf, n, "the right y label \"%.60s\" is %.0f pt long beside axes %.0f pt high",
                 pl->y2lab, lw, A->h);
        return buf;
    }
    if (pl->show_x && pl->xlab &&
        (lw = cp_canvas_text_width(cv, pl->xlab, CP_FONT_REGULAR, f->label)) > xroom) {
        snprintf(buf, n, "the x label \"%.60s\" is %.0f pt wide, the axes %.0f pt", pl->xlab,
                 lw, A->w);
        return buf;
    }
    if (p->title && (lw = cp_canvas_text_width(cv, p->title, CP_FONT_REGULAR, f->title)) >
                        pl->cell.w) {
        snprintf(buf, n, "the panel title \"%.60s\" is %.0f pt wide, the panel %.0f pt",
                 p->title, lw, pl->cell.w);
        return buf;
    }
    if (pl->lg.mode == 2 && pl->lg.w > pl->cell.w) {
        snprintf(buf, n, "the legend is %.0f pt wide below axes of %.0f pt", pl->lg.w,
                 pl->cell.w);
        return buf;
    }
    if (pl->lg.mode == 1) {
        double cand[8][2];
        int first, last;
        if (!legend_candidates(pl, f, pl->lg.w, pl->lg.h, cand, &first, &last)) {
            snprintf(buf, n,
                     pl->loc == CP_LEGEND_BEST
                         ? "a legend of %.0f x %.0f pt fits neither inside axes of %.0f x "
                           "%.0f pt nor below them"
                         : "a legend of %.0f x %.0f pt does not fit inside axes of %.0f x "
                           "%.0f pt (put it outside, below the axes)",
                     pl->lg.w, pl->lg.h, A->w, A->h);
            return buf;
        }
    }
    return NULL;
}

/* The figure and the rectangle can be drawn: the grid's rows and columns,
 * else an error. */
static cp_status check_request(const cp_figure *fig, const cp_canvas *cv, double x, double y,
                               double w, double h, size_t *rows, size_t *cols, cp_error *err)
{
    if (!fig || !cv)
        return cp_error_set(err, CP_ERR_INPUT, "figure render: no figure or canvas");
    if (!isfinite(x) || !isfinite(y) || !(w >= 36.0) || !(h >= 36.0) || !isfinite(w) ||
        !isfinite(h))
        return cp_error_set(err, CP_ERR_INPUT,
                            "figure render: expected a rectangle of at least 36 x 36 pt, "
                            "found %g x %g", w, h);
    size_t np = fig->n_panels;
    if (np == 0)
        return cp_error_set(err, CP_ERR_INPUT, "figure render: the figure has no panels");
    *rows = fig->rows ? fig->rows : np;
    *cols = fig->rows ? fig->cols : 1;
    if (*rows * *cols < np)
        return cp_error_set(err, CP_ERR_INPUT,
                            "figure render: a %zux%zu grid cannot hold %zu panels", *rows, *cols,
                            np);
    return CP_OK;
}

/* Text sizes and lengths of a figure of w x h pt, from its base size. */
static void fonts_init(fonts *f, const cp_figure *fig, double w, double h)
{
    double b = base_size(fig, w, h), k = b / 10.0;
    f->base = b;
    f->k = k;
    f->tick = 0.9 * b;
    f->label = b;
    f->title = b;
    f->legend = 0.85 * b;
    f->caption = 0.85 * b;
    f->ftitle = 1.15 * b;
    f->tick_len = 3.5 * k;
    f->tick_pad = 3.5 * k;
    f->label_pad = 4.0 * k;
    f->outer = 3.0 * k;
    f->axes_w = fig->style.axes_width;
    f->style = &fig->style;
}

/* The figure title and the caption, wrapped to the width, and the height
 * of the band each takes. */
typedef struct bands {
    size_t tstarts[3], tlens[3], tlines;
    double fasc, fdesc, title_row, top;
    const char *caption; /* NULL where the style shows none */
    size_t starts[MAX_CAPTION_LINES], lens[MAX_CAPTION_LINES], nlines;
    double casc, cdesc, cap_row, cap;
} bands;

static cp_status title_band(cp_canvas *cv, const cp_figure *fig, const fonts *f, double w,
                            double h, bands *bd, cp_error *err)
{
    bd->top = 2.0 * f->k;
    bd->fasc = bd->fdesc = 0.0;
    bd->tlines = 0;
    bd->title_row = 1.2 * f->ftitle;
    if (!fig->title)
        return CP_OK;
    int fits = 1;
    text_h(cv, CP_FONT_BOLD, f->ftitle, &bd->fasc, &bd->fdesc);
    bd->tlines = wrap(cv, fig->title, CP_FONT_BOLD, f->ftitle, w - 2 * OUTER_PAD, 3, bd->tstarts,
                      bd->tlens, &fits);
    if (!fits)
        return cp_error_set(err, CP_ERR_INPUT,
                            "figure of %.0f x %.0f pt is too small: the title \"%.60s\" "
                            "needs more than 3 lines of %.0f pt at %.1f pt",
                            w, h, fig->title, w - 2 * OUTER_PAD, f->ftitle);
    bd->top = bd->fasc + bd->fdesc + (double)(bd->tlines - 1) * bd->title_row + 6.0 * f->k;
    return CP_OK;
}

static cp_status caption_band(cp_canvas *cv, const char *caption, const fonts *f, double w,
                              double h, bands *bd, cp_error *err)
{
    double k = f->k;
    bd->cap = 0.0;
    bd->casc = bd->cdesc = 0.0;
    bd->nlines = 0;
    bd->cap_row = 1.25 * f->caption;
    bd->caption = caption;
    if (!bd->caption)
        return CP_OK;
    int fits = 1;
    text_h(cv, CP_FONT_REGULAR, f->caption, &bd->casc, &bd->cdesc);
    bd->nlines = wrap(cv, bd->caption, CP_FONT_REGULAR, f->caption, w - 2 * OUTER_PAD - 8.0 * k,
                      MAX_CAPTION_LINES, bd->starts, bd->lens, &fits);
    if (!fits)
        return cp_error_set(err, CP_ERR_INPUT,
                            "figure of %.0f x %.0f pt is too small: the caption needs more "
                            "than %d lines of %.0f pt at %.1f pt (shorten it, or use a "
                            "style without a caption)",
                            w, h, MAX_CAPTION_LINES, w - 2 * OUTER_PAD - 8.0 * k, f->caption);
    bd->cap = (double)bd->nlines * bd->cap_row + 4.0 * k;
    return CP_OK;
}

/* The grid of cells between the title and caption bands of a figure at
 * (x, y), w x h pt. */
static void grid_init(grid_geom *g, const cp_figure *fig, const fonts *f, size_t rows,
                      size_t cols, double x, double y, double w, double h, const bands *bd)
{
    double k = f->k;
    double gw = w - 2 * OUTER_PAD, gh = h - bd->top - bd->cap - OUTER_PAD;
    g->x = x + OUTER_PAD;
    g->y = y + bd->top;
    g->hgap = 8.0 * k;
    g->vgap = (fig->share_x ? 4.0 : 8.0) * k;
    g->rows = rows;
    g->cols = cols;
    g->cw = (gw - (double)(cols - 1) * g->hgap) / (double)cols;
    g->ch = (gh - (double)(rows - 1) * g->vgap) / (double)rows;
    g->mleft = g->mright = g->mtop = g->mbottom = NULL;
}

/* The per-column and per-row margins; an error when out of memory. */
static cp_status grid_alloc_margins(grid_geom *g, cp_error *err)
{
    g->mleft = calloc(g->cols, sizeof *g->mleft);
    g->mright = calloc(g->cols, sizeof *g->mright);
    g->mtop = calloc(g->rows, sizeof *g->mtop);
    g->mbottom = calloc(g->rows, sizeof *g->mbottom);
    if (!g->mleft || !g->mright || !g->mtop || !g->mbottom)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory laying out a figure");
    return CP_OK;
}

static void grid_free(grid_geom *g)
{
    free(g->mleft);
    free(g->mright);
    free(g->mtop);
    free(g->mbottom);
}

/* Each panel's cell, x data range, labels and legend as asked. */
static void panels_init(cp_canvas *cv, const cp_figure *fig, const fonts *f, panel_lay *lay,
                        const grid_geom *g)
{
    size_t np = fig->n_panels, cols = g->cols;
    for (size_t i = 0; i < np; i++) {
        panel_lay *pl = &lay[i];
        size_t r = i / cols, c = i % cols;
        pl->p = fig->panels[i];
        pl->cell = (rect){g->x + (double)c * (g->cw + g->hgap),
                          g->y + (double)r * (g->ch + g->vgap), g->cw, g->ch};
        pl->show_x = 1;
        if (fig->share_x) {
            /* Bottom panel of its column: no panel below it. */
            pl->show_x = i + cols >= np;
        }
        x_range(pl->p, &pl->xdmin, &pl->xdmax);
        pl->xlab = pl->p->x.label;
        pl->ylab = pl->p->y.label;
        pl->y2lab = pl->p->y2_label;
        /* the panel's own position, else the style's */
        pl->loc = pl->p->legend != CP_LEGEND_BEST ? pl->p->legend : fig->style.legend;
        if (pl->loc == CP_LEGEND_OUTSIDE)
            legend_measure(cv, pl->p, f, 1, g->cw - 2.0 * OUTER_PAD, &pl->lg);
        else if (pl->loc != CP_LEGEND_NONE)
            legend_measure(cv, pl->p, f, 0, 0.0, &pl->lg);
    }
}

/* Panels sharing x: every panel of a column gets the column's x range, or
 * the fixed limits of its first panel that has them. */
static void share_x_ranges(panel_lay *lay, size_t np, size_t cols)
{
    for (size_t c = 0; c < cols; c++) {
        double mn = HUGE_VAL, mx = -HUGE_VAL;
        const cp_panel *fixed = NULL;
        for (size_t i = c; i < np; i += cols) {
            mn = fmin(mn, lay[i].xdmin);
            mx = fmax(mx, lay[i].xdmax);
            if (lay[i].p->x.fixed && !fixed)
                fixed = lay[i].p;
        }
        for (size_t i = c; i < np; i += cols) {
            lay[i].xdmin = fixed ? fixed->x.lo : mn;
            lay[i].xdmax = fixed ? fixed->x.hi : mx;
        }
    }
}

/* The layout, with each "best" legend inside the axes where a place there
 * is clear of the data, else below them. */
static void lay_out_legends(cp_canvas *cv, panel_lay *lay, size_t np, const fonts *f,
                            grid_geom *g)
{
    lay_out(cv, lay, np, f, g);
    int moved = 0;
    for (size_t i = 0; i < np; i++)
        if (lay[i].loc == CP_LEGEND_BEST && lay[i].lg.mode == 1 &&
            legend_goes_below(cv, &lay[i], f)) {
            legend_measure(cv, lay[i].p, f, 1, g->cw - 2.0 * OUTER_PAD, &lay[i].lg);
            moved = 1;
        }
    /* one that then leaves no room for the data is refused (check_fit) */
    if (moved)
        lay_out(cv, lay, np, f, g);
}

/* Every panel's text fits its cell and the plot areas keep their share of
 * the page: else CP_ERR_INPUT, err saying what does not fit. */
static cp_status check_fit(cp_canvas *cv, panel_lay *lay, size_t np, const fonts *f, double w,
                           double h, cp_error *err)
{
    for (size_t i = 0; i < np; i++) {
        char why[256];
        if (panel_overflow(cv, &lay[i], f, why, sizeof why))
            return cp_error_set(err, CP_ERR_INPUT,
                                "figure of %.0f x %.0f pt (%.2f x %.2f in) with %.1f pt text is "
                                "too small: %s%s",
                                w, h, w / 72.0, h / 72.0, f->base, np > 1 ? "in a panel, " : "",
                                why);
    }
    double area = 0.0;
    for (size_t i = 0; i < np; i++)
        area += lay[i].area.w * lay[i].area.h;
    if (area < CP_PLOT_MIN_AREA_SHARE * w * h)
        return cp_error_set(err, CP_ERR_INPUT,
                            "figure of %.0f x %.0f pt (%.2f x %.2f in) with %.1f pt text is too "
                            "small: the legend, caption and labels leave the data %.0f %% of "
                            "the page (at least %.0f %%)",
                            w, h, w / 72.0, h / 72.0, f->base, 100.0 * area / (w * h),
                            100.0 * CP_PLOT_MIN_AREA_SHARE);
    return CP_OK;
}

/* A figure laid out on a rectangle: text sizes, title and caption bands,
 * the grid and each panel with everything placed. */
typedef struct fig_layout {
    fonts fs;
    bands bd;
    grid_geom g;
    panel_lay *lay;
    size_t np;
} fig_layout;

static void fig_layout_free(fig_layout *L)
{
    for (size_t i = 0; L->lay && i < L->np; i++) {
        free(L->lay[i].lab);
        free(L->lay[i].lab_st);
    }
    free(L->lay);
    L->lay = NULL;
    grid_free(&L->g);
}

/* Lay fig out on (x, y, w, h) with the caption text given (NULL: none),
 * leaving out the event lines drops[panel][annotation] says. CP_ERR_INPUT
 * when it does not fit. L is to be freed (fig_layout_free) either way. */
static cp_status lay_out_once(const cp_figure *fig, cp_canvas *cv, double x, double y,
                              double w, double h, size_t rows, size_t cols,
                              const char *caption, unsigned char *const *drops, fig_layout *L,
                              cp_error *err)
{
    memset(L, 0, sizeof *L);
    L->np = fig->n_panels;
    fonts_init(&L->fs, fig, w, h);
    cp_status st = title_band(cv, fig, &L->fs, w, h, &L->bd, err);
    if (st == CP_OK)
        st = caption_band(cv, caption, &L->fs, w, h, &L->bd, err);
    if (st != CP_OK)
        return st;
    L->lay = calloc(L->np, sizeof *L->lay);
    if (!L->lay)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory laying out a figure");
    grid_init(&L->g, fig, &L->fs, rows, cols, x, y, w, h, &L->bd);
    panels_init(cv, fig, &L->fs, L->lay, &L->g);
    if (fig->share_x)
        share_x_ranges(L->lay, L->np, cols);
    if ((st = grid_alloc_margins(&L->g, err)) != CP_OK)
        return st;
    lay_out_legends(cv, L->lay, L->np, &L->fs, &L->g);
    if ((st = check_fit(cv, L->lay, L->np, &L->fs, w, h, err)) != CP_OK)
        return st;
    for (size_t i = 0; i < L->np && st == CP_OK; i++) {
        L->lay[i].force_drop = drops ? drops[i] : NULL;
        st = place_panel(cv, &L->lay[i], &L->fs, err);
    }
    return st;
}

/* The caption with the values of the event lines left out appended. */
static char *caption_with_drops(const cp_figure *fig, unsigned char *const *drops)
{
    size_t len = strlen(fig->caption) + 64;
    for (size_t i = 0; i < fig->n_panels; i++)
        for (size_t k = 0; k < fig->panels[i]->n_annots; k++)
            if (drops[i][k])
                len += strlen(fig->panels[i]->annots[k].text) + 2;
    char *c = malloc(len);
    if (!c)
        return NULL;
    size_t o = (size_t)snprintf(c, len, "%s", fig->caption);
    int first = 1;
    for (size_t i = 0; i < fig->n_panels; i++)
        for (size_t k = 0; k < fig->panels[i]->n_annots; k++)
            if (drops[i][k]) {
                o += (size_t)snprintf(c + o, len - o, "%s%s",
                                      first ? (o ? " Not marked for want of room: "
                                                 : "Not marked for want of room: ")
                                            : ", ",
                                      fig->panels[i]->annots[k].text);
                first = 0;
            }
    if (!first)
        snprintf(c + o, len - o, ".");
    return c;
}

/* The whole layout. An event line whose label finds no place is left out
 * with it; when the figure shows a caption, the labels' text is added to
 * it ("Not marked for want of room: tₚ = 0.128 s.") and the figure laid out
 * again with those lines left out, until no other label is lost. *caption
 * receives the caption drawn (owned, may be NULL). */
static cp_status lay_out_figure(const cp_figure *fig, cp_canvas *cv, double x, double y,
                                double w, double h, size_t rows, size_t cols, fig_layout *L,
                                char **caption, cp_error *err)
{
    size_t np = fig->n_panels;
    *caption = NULL;
    const char *base = fig->style.caption ? fig->caption : NULL;
    unsigned char **drops = calloc(np, sizeof *drops);
    cp_status st = drops ? CP_OK
                         : cp_error_set(err, CP_ERR_NOMEM, "out of memory laying out a figure");
    for (size_t i = 0; i < np && st == CP_OK; i++) {
        size_t na = fig->panels[i]->n_annots;
        if (!(drops[i] = calloc(na ? na : 1, 1)))
            st = cp_error_set(err, CP_ERR_NOMEM, "out of memory laying out a figure");
    }
    memset(L, 0, sizeof *L);
    for (int round = 0; st == CP_OK; round++) {
        st = lay_out_once(fig, cv, x, y, w, h, rows, cols, *caption ? *caption : base,
                          base ? drops : NULL, L, err);
        if (st != CP_OK || !base)
            break;
        int more = 0;
        for (size_t i = 0; i < np; i++)
            for (size_t k = 0; k < L->lay[i].p->n_annots; k++)
                if (L->lay[i].lab_st[k] == LAB_DROPPED && !drops[i][k]) {
                    drops[i][k] = 1;
                    more = 1;
                }
        if (!more)
            break;
        /* each round leaves out one more line at least: it ends */
        fig_layout_free(L);
        free(*caption);
        if (!(*caption = caption_with_drops(fig, drops)))
            st = cp_error_set(err, CP_ERR_NOMEM, "out of memory for a caption");
    }
    for (size_t i = 0; drops && i < np; i++)
        free(drops[i]);
    free(drops);
    return st;
}

/* The smallest page, from w x h up, on which fig fits: the same width
 * and the height in steps of 0.1 in up to three times as tall, else both
 * sides scaled by 1.1 to 3 (the width up to 0.01 in, the height to 0.1 in).
 * 0 when none does. */
static int size_that_fits(const cp_figure *fig, cp_canvas *cv, size_t rows, size_t cols,
                          double w, double h, double *fw, double *fh)
{
    double tenth = 7.2, hundredth = 0.72;
    for (int pass = 0; pass < 2; pass++)
        for (int k = 1; k <= 40; k++) {
            double tw, th;
            if (pass == 0) {
                tw = w;
                th = (floor(h / tenth + 1e-9) + k) * tenth;
                if (th > 3.0 * h)
                    break;
            } else {
                double s = 1.0 + 0.1 * k;
                if (s > 3.0)
                    break;
                tw = ceil(w * s / hundredth - 1e-9) * hundredth;
                th = ceil(h * s / tenth - 1e-9) * tenth;
            }
            fig_layout L;
            char *cap = NULL;
            cp_error e;
            cp_status st = lay_out_figure(fig, cv, 0.0, 0.0, tw, th, rows, cols, &L, &cap, &e);
            fig_layout_free(&L);
            free(cap);
            if (st == CP_OK) {
                *fw = tw;
                *fh = th;
                return 1;
            }
            if (st != CP_ERR_INPUT)
                return 0;
        }
    return 0;
}

/* The figure title, its lines centred in the top band. */
static cp_status draw_title(cp_canvas *cv, const cp_figure *fig, const fonts *f,
                            const bands *bd, double x, double y, double w, cp_error *err)
{
    if (bd->tlines == 0)
        return CP_OK;
    char *line = malloc(strlen(fig->title) + 1);
    if (!line)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory for a title");
    cp_canvas_set_color(cv, black);
    double top = y + 3.0 * f->k + bd->fasc; /* the first line's baseline */
    for (size_t i = 0; i < bd->tlines; i++) {
        memcpy(line, fig->title + bd->tstarts[i], bd->tlens[i]);
        line[bd->tlens[i]] = '\0';
        double tw = cp_canvas_text_width(cv, line, CP_FONT_BOLD, f->ftitle);
        cp_canvas_text(cv, x + 0.5 * (w - tw), top + (double)i * bd->title_row, line,
                       CP_FONT_BOLD, f->ftitle, 0.0);
    }
    free(line);
    return CP_OK;
}

/* The caption in the bottom band: one line centred, more set flush left. */
static cp_status draw_caption(cp_canvas *cv, const fonts *f, const bands *bd, double x,
                              double y, double w, double h, cp_error *err)
{
    if (bd->nlines == 0)
        return CP_OK;
    char *line = malloc(strlen(bd->caption) + 1);
    if (!line)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory for a caption");
    cp_color cc = {0.15, 0.15, 0.15, 1};
    cp_canvas_set_color(cv, cc);
    size_t nlines = bd->nlines;
    double by = y + h - OUTER_PAD - (double)nlines * bd->cap_row + bd->casc;
    for (size_t i = 0; i < nlines; i++) {
        memcpy(line, bd->caption + bd->starts[i], bd->lens[i]);
        line[bd->lens[i]] = '\0';
        double lw = cp_canvas_text_width(cv, line, CP_FONT_REGULAR, f->caption);
        double lx = nlines == 1 ? x + 0.5 * (w - lw) : x + OUTER_PAD + 4.0 * f->k;
        cp_canvas_text(cv, lx, by + (double)i * bd->cap_row, line, CP_FONT_REGULAR, f->caption,
                       0.0);
    }
    free(line);
    return CP_OK;
}

cp_status cp_figure_render(const cp_figure *fig, cp_canvas *cv, double x, double y,
                           double w, double h, cp_error *err)
{
    size_t rows = 0, cols = 0;
    cp_status st = check_request(fig, cv, x, y, w, h, &rows, &cols, err);
    if (st != CP_OK)
        return st;
    fig_layout L;
    char *caption = NULL;
    st = lay_out_figure(fig, cv, x, y, w, h, rows, cols, &L, &caption, err);
    if (st == CP_ERR_INPUT) {
        /* too small: say what size would do */
        double fw = 0.0, fh = 0.0;
        fig_layout_free(&L);
        free(caption);
        caption = NULL;
        size_that_fits(fig, cv, rows, cols, w, h, &fw, &fh);
        size_t n = strlen(err ? err->msg : "");
        if (err && fw > 0.0)
            snprintf(err->msg + n, sizeof err->msg - n,
                     "; it needs at least %.2f x %.2f in at this text size (or give a smaller "
                     "font size)",
                     fw / 72.0, fh / 72.0);
        else if (err)
            snprintf(err->msg + n, sizeof err->msg - n,
                     "; give a larger size or a smaller font size");
        return CP_ERR_INPUT;
    }
    if (st == CP_OK) {
        if (!fig->style.transparent) {
            cp_canvas_set_color(cv, fig->style.background);
            cp_canvas_rectangle(cv, x, y, w, h);
            cp_canvas_fill(cv);
        }
        for (size_t i = 0; i < L.np; i++)
            draw_panel(cv, &L.lay[i], i, &L.fs);
        st = draw_title(cv, fig, &L.fs, &L.bd, x, y, w, err);
    }
    if (st == CP_OK)
        st = draw_caption(cv, &L.fs, &L.bd, x, y, w, h, err);
    fig_layout_free(&L);
    free(caption);
    return st;
}
