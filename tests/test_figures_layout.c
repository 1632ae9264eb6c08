/* test_figures_layout.c — what a reader of a figure sees, measured on the
 * drawing itself: the standard figures of templates/brach2003.ini are
 * rendered onto a recording canvas (text measured with the real fonts of
 * the Cairo backend) that keeps, in device space, every text's box, every
 * series polyline (what is stroked inside a series group, clipped to the
 * plot area as drawn), every marker, every event line (a dashed vertical
 * line outside the series) and every legend box. The checks are geometric
 * and independent of how the layout decided anything:
 *
 *   - no text, legend box or marker label lies over a series polyline
 *     (widened by half its line width) or a marker, nor is crossed by an
 *     event line, and no two texts overlap;
 *   - every event line drawn has its label beside it (a line whose label
 *     was left out would say nothing), and with several runs every run's
 *     contact duration is written next to its name;
 *   - the plot areas take at least the share of the page README.md
 *     promises ("Figures for papers": 30 %), else the figure is refused
 *     with CP_ERR_INPUT naming a size that does fit, and does.
 */
#include "support/testutil.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "crashpulse/analysis.h"
#include "crashpulse/cairo_out.h"
#include "crashpulse/caseio.h"
#include "crashpulse/figures.h"
#include "crashpulse/model.h"
#include "crashpulse/style.h"

/* README.md, "Figures for papers": the plot areas take at least this share
 * of the page. */
#define MIN_PLOT_SHARE 0.30
/* How close (pt) an event line's label is to its line, at most. */
#define LABEL_NEAR 6.0

typedef struct box {
    double x, y, w, h;
} box;

typedef struct seg {
    double x0, y0, x1, y1, hw; /* hw: half the line width */
} seg;

typedef struct text_rec {
    box b;
    char s[160];
} text_rec;

#define MAXN 400000

typedef struct rec {
    cp_canvas self;
    cp_canvas *real; /* text metrics */
    double W, H;
    /* state */
    double lw;
    int dashed, group, fills;
    box clip[8];
    int nclip;
    /* the path being built */
    seg *path;
    size_t npath;
    int have_pt;
    double cx, cy, sx, sy;
    int path_rect; /* the path is one rectangle */
    box prect;
    int path_circle;
    /* what was drawn */
    seg *series;
    size_t nseries;
    box marks[4096];
    size_t nmarks;
    seg evl[64];
    size_t nevl;
    box frames[32];
    size_t nframes;
    text_rec texts[1024];
    size_t ntexts;
    box areas[16];
    size_t nareas;
} rec;

static rec R;

static void r_color(void *impl, cp_color c) { (void)impl; (void)c; }
static void r_lw(void *impl, double w) { ((rec *)impl)->lw = w; }
static void r_dash(void *impl, const double *d, int n, double off)
{
    (void)d;
    (void)off;
    ((rec *)impl)->dashed = n > 0;
}

static void path_add(rec *r, double x0, double y0, double x1, double y1)
{
    if (r->npath < MAXN)
        r->path[r->npath++] = (seg){x0, y0, x1, y1, 0};
}

static void r_move(void *impl, double x, double y)
{
    rec *r = impl;
    r->cx = r->sx = x;
    r->cy = r->sy = y;
    r->have_pt = 1;
    r->path_rect = 0;
}

static void r_line(void *impl, double x, double y)
{
    rec *r = impl;
    if (r->have_pt)
        path_add(r, r->cx, r->cy, x, y);
    r->cx = x;
    r->cy = y;
    r->have_pt = 1;
    r->path_rect = 0;
}

static void r_close(void *impl)
{
    rec *r = impl;
    if (r->have_pt)
        path_add(r, r->cx, r->cy, r->sx, r->sy);
    r->cx = r->sx;
    r->cy = r->sy;
}

static void r_rect(void *impl, double x, double y, double w, double h)
{
    rec *r = impl;
    int only = r->npath == 0;
    path_add(r, x, y, x + w, y);
    path_add(r, x + w, y, x + w, y + h);
    path_add(r, x + w, y + h, x, y + h);
    path_add(r, x, y + h, x, y);
    r->path_rect = only;
    r->prect = (box){x, y, w, h};
    r->have_pt = 0;
}

static void r_circle(void *impl, double cx, double cy, double rad)
{
    rec *r = impl;
    /* as its bounding square: markers are kept as boxes */
    int only = r->npath == 0;
    path_add(r, cx - rad, cy - rad, cx + rad, cy - rad);
    path_add(r, cx + rad, cy - rad, cx + rad, cy + rad);
    path_add(r, cx + rad, cy + rad, cx - rad, cy + rad);
    path_add(r, cx - rad, cy + rad, cx - rad, cy - rad);
    r->path_rect = 0;
    r->path_circle = only;
    r->have_pt = 0;
}

/* Liang-Barsky: clip s to b; 0 when outside. */
static int clip_seg(const box *b, seg *s)
{
    double t0 = 0, t1 = 1, dx = s->x1 - s->x0, dy = s->y1 - s->y0;
    double p[4] = {-dx, dx, -dy, dy};
    double q[4] = {s->x0 - b->x, b->x + b->w - s->x0, s->y0 - b->y, b->y + b->h - s->y0};
    for (int i = 0; i < 4; i++) {
        if (p[i] == 0) {
            if (q[i] < 0)
                return 0;
            continue;
        }
        double t = q[i] / p[i];
        if (p[i] < 0) {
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
    seg o = *s;
    o.x0 = s->x0 + t0 * dx;
    o.y0 = s->y0 + t0 * dy;
    o.x1 = s->x0 + t1 * dx;
    o.y1 = s->y0 + t1 * dy;
    *s = o;
    return 1;
}

static box path_bbox(const rec *r)
{
    double x0 = HUGE_VAL, y0 = HUGE_VAL, x1 = -HUGE_VAL, y1 = -HUGE_VAL;
    for (size_t i = 0; i < r->npath; i++) {
        const seg *s = &r->path[i];
        x0 = fmin(x0, fmin(s->x0, s->x1));
        x1 = fmax(x1, fmax(s->x0, s->x1));
        y0 = fmin(y0, fmin(s->y0, s->y1));
        y1 = fmax(y1, fmax(s->y0, s->y1));
    }
    return (box){x0, y0, x1 - x0, y1 - y0};
}

static void path_clear(rec *r)
{
    r->npath = 0;
    r->have_pt = 0;
    r->path_rect = 0;
    r->path_circle = 0;
}

static void r_stroke(void *impl)
{
    rec *r = impl;
    if (r->group) {
        for (size_t i = 0; i < r->npath; i++) {
            seg s = r->path[i];
            s.hw = 0.5 * r->lw;
            if (r->nclip && !clip_seg(&r->clip[r->nclip - 1], &s))
                continue;
            if (r->nseries < MAXN)
                r->series[r->nseries++] = s;
        }
        if (r->npath && r->npath <= 12) {
            /* a marker drawn as strokes (plus, cross) */
            box b = path_bbox(r);
            if (b.w < 12 && b.h < 12 && r->nmarks < 4096)
                r->marks[r->nmarks++] = b;
        }
    } else if (r->dashed && r->npath == 1 && fabs(r->path[0].x0 - r->path[0].x1) < 1e-9 &&
               fabs(r->path[0].y1 - r->path[0].y0) > 20.0) {
        if (r->nevl < 64) {
            r->evl[r->nevl] = r->path[0];
            r->evl[r->nevl].hw = 0.5 * r->lw;
            r->nevl++;
        }
    }
    path_clear(r);
}

static void r_fill(void *impl)
{
    rec *r = impl;
    r->fills++;
    box b = path_bbox(r);
    if (r->npath == 0) {
        /* nothing */
    } else if (r->path_rect && !r->group && b.w > 10 && b.h > 10) {
        /* the page's background first, then legend boxes */
        int page = b.w >= r->W - 0.01 && b.h >= r->H - 0.01;
        if (!page && r->nframes < 32)
            r->frames[r->nframes++] = b;
    } else if (r->nmarks < 4096 && b.w < 12 && b.h < 12) {
        /* a marker: of a series (in its group) or a peak (outside) */
        r->marks[r->nmarks++] = b;
    }
    path_clear(r);
}

static void r_clip_push(void *impl, double x, double y, double w, double h)
{
    rec *r = impl;
    if (r->nclip < 8)
        r->clip[r->nclip++] = (box){x, y, w, h};
    if (r->nareas < 16)
        r->areas[r->nareas++] = (box){x, y, w, h};
}

static void r_clip_pop(void *impl)
{
    rec *r = impl;
    if (r->nclip)
        r->nclip--;
}

static void r_text(void *impl, double x, double y, const char *s, cp_font_face f, double size,
                   double angle)
{
    rec *r = impl;
    double w = cp_canvas_text_width(r->real, s, f, size), asc, desc;
    cp_canvas_font_extents(r->real, f, size, &asc, &desc);
    box b;
    if (fabs(angle) < 1e-9)
        b = (box){x, y - asc, w, asc + desc};
    else /* a quarter turn, reading upwards */
        b = (box){x - asc, y - w, asc + desc, w};
    if (r->ntexts < 1024) {
        r->texts[r->ntexts].b = b;
        snprintf(r->texts[r->ntexts].s, sizeof r->texts[r->ntexts].s, "%s", s);
        r->ntexts++;
    }
}

static double r_width(void *impl, const char *s, cp_font_face f, double size)
{
    return cp_canvas_text_width(((rec *)impl)->real, s, f, size);
}

static void r_extents(void *impl, cp_font_face f, double size, double *a, double *d)
{
    cp_canvas_font_extents(((rec *)impl)->real, f, size, a, d);
}

static void r_group_begin(void *impl, const char *id)
{
    (void)id;
    ((rec *)impl)->group++;
}

static void r_group_end(void *impl) { ((rec *)impl)->group--; }

static const cp_canvas_ops rec_ops = {r_color, r_lw,     r_dash,   r_move,   r_line,
                                      r_close, r_rect,   r_circle, r_stroke, r_fill,
                                      r_clip_push, r_clip_pop, r_text, r_width, r_extents,
                                      r_group_begin, r_group_end};

/* --- geometry -------------------------------------------------------------- */

static int boxes_overlap(const box *a, const box *b, double eps)
{
    return a->x < b->x + b->w - eps && b->x < a->x + a->w - eps && a->y < b->y + b->h - eps &&
           b->y < a->y + a->h - eps;
}

static int contains(const box *outer, const box *in)
{
    return in->x >= outer->x - 0.01 && in->y >= outer->y - 0.01 &&
           in->x + in->w <= outer->x + outer->w + 0.01 &&
           in->y + in->h <= outer->y + outer->h + 0.01;
}

/* The segment, widened by its half width, meets the box. */
static int seg_hits(const seg *s, const box *b)
{
    box g = {b->x - s->hw, b->y - s->hw, b->w + 2 * s->hw, b->h + 2 * s->hw};
    seg c = *s;
    return clip_seg(&g, &c);
}

/* A grid of 8 pt cells over the page listing the series segments that
 * may touch each cell, so that a box is tested against its neighbours. */
#define CELL 8.0
static size_t *cell_start, *cell_items;
static int gcols, grows;

static void cells_of(const seg *s, int *c0, int *r0, int *c1, int *r1)
{
    double pad = s->hw + 0.5;
    *c0 = (int)floor((fmin(s->x0, s->x1) - pad) / CELL);
    *c1 = (int)floor((fmax(s->x0, s->x1) + pad) / CELL);
    *r0 = (int)floor((fmin(s->y0, s->y1) - pad) / CELL);
    *r1 = (int)floor((fmax(s->y0, s->y1) + pad) / CELL);
    *c0 = *c0 < 0 ? 0 : *c0 >= gcols ? gcols - 1 : *c0;
    *c1 = *c1 < 0 ? 0 : *c1 >= gcols ? gcols - 1 : *c1;
    *r0 = *r0 < 0 ? 0 : *r0 >= grows ? grows - 1 : *r0;
    *r1 = *r1 < 0 ? 0 : *r1 >= grows ? grows - 1 : *r1;
}

static void index_series(void)
{
    free(cell_start);
    free(cell_items);
    gcols = (int)ceil(R.W / CELL) + 1;
    grows = (int)ceil(R.H / CELL) + 1;
    size_t nc = (size_t)gcols * (size_t)grows;
    cell_start = calloc(nc + 1, sizeof *cell_start);
    assert_non_null(cell_start);
    for (int pass = 0; pass < 2; pass++) {
        if (pass == 1) {
            size_t run = 0;
            for (size_t c = 0; c <= nc; c++) {
                size_t k = cell_start[c];
                cell_start[c] = run;
                run += k;
            }
            cell_items = malloc((cell_start[nc] ? cell_start[nc] : 1) * sizeof *cell_items);
            assert_non_null(cell_items);
        }
        size_t *fill = pass == 1 ? calloc(nc, sizeof *fill) : NULL;
        for (size_t i = 0; i < R.nseries; i++) {
            int c0, r0, c1, r1;
            cells_of(&R.series[i], &c0, &r0, &c1, &r1);
            for (int r = r0; r <= r1; r++)
                for (int c = c0; c <= c1; c++) {
                    size_t cell = (size_t)r * (size_t)gcols + (size_t)c;
                    if (pass == 0)
                        cell_start[cell]++;
                    else
                        cell_items[cell_start[cell] + fill[cell]++] = i;
                }
        }
        free(fill);
    }
}

/* The first series segment over b, or SIZE_MAX. */
static size_t series_hit(const box *b)
{
    seg probe = {b->x, b->y, b->x + b->w, b->y + b->h, 0};
    int c0, r0, c1, r1;
    cells_of(&probe, &c0, &r0, &c1, &r1);
    for (int r = r0; r <= r1; r++)
        for (int c = c0; c <= c1; c++) {
            size_t cell = (size_t)r * (size_t)gcols + (size_t)c;
            for (size_t k = cell_start[cell]; k < cell_start[cell + 1]; k++)
                if (seg_hits(&R.series[cell_items[k]], b))
                    return cell_items[k];
        }
    return SIZE_MAX;
}

/* --- the figures --------------------------------------------------------------- */

static cp_caseset cs;
static cp_analysis an[16];
static size_t n_an;

static int setup(void **state)
{
    (void)state;
    char path[1200];
    snprintf(path, sizeof path, "%s/../templates/brach2003.ini", cp_test_dir());
    cp_error err;
    if (cp_caseset_load(&cs, path, NULL, 0, &err) != CP_OK) {
        fprintf(stderr, "%s\n", err.msg);
        return -1;
    }
    cp_solver *s;
    if (cp_solver_new(&s, &err) != CP_OK)
        return -1;
    n_an = cs.n < 16 ? cs.n : 16;
    for (size_t i = 0; i < n_an; i++) {
        cp_analysis_init(&an[i]);
        if (cp_analyze(s, &cs.cases[i], CP_SIM_HISTORY, &an[i], &err) != CP_OK) {
            fprintf(stderr, "%s\n", err.msg);
            return -1;
        }
    }
    cp_solver_free(s);
    R.path = malloc(MAXN * sizeof *R.path);
    R.series = malloc(MAXN * sizeof *R.series);
    return R.path && R.series ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    for (size_t i = 0; i < n_an; i++)
        cp_analysis_free(&an[i]);
    cp_caseset_free(&cs);
    free(R.path);
    free(R.series);
    free(cell_start);
    free(cell_items);
    return 0;
}

static const cp_analysis *by_name(const char *name)
{
    for (size_t i = 0; i < n_an; i++)
        if (strcmp(an[i].input.name, name) == 0)
            return &an[i];
    fail_msg("no scenario %s", name);
    return NULL;
}

/* A figure as `plot` draws it: runs a[0..n-1] (names, comma-separated, or
 * "all"), a built-in style, a base text size (0: the style's). */
typedef struct request {
    cp_figure_kind kind;
    const char *runs;
    const char *style;
    double w_in, h_in, font;
} request;

static size_t pick(const char *runs, const cp_analysis **a)
{
    if (strcmp(runs, "all") == 0) {
        for (size_t i = 0; i < n_an && i < CP_FIGURE_MAX_ANALYSES; i++)
            a[i] = &an[i];
        return n_an < CP_FIGURE_MAX_ANALYSES ? n_an : CP_FIGURE_MAX_ANALYSES;
    }
    size_t n = 0;
    char buf[256];
    snprintf(buf, sizeof buf, "%s", runs);
    for (char *t = strtok(buf, ","); t && n < CP_FIGURE_MAX_ANALYSES; t = strtok(NULL, ","))
        a[n++] = by_name(t);
    return n;
}

static char last_msg[512];

/* Render rq onto the recorder; the status of cp_figure_render. */
static cp_status render(const request *rq, double w_pt, double h_pt)
{
    const cp_analysis *a[CP_FIGURE_MAX_ANALYSES];
    size_t n = pick(rq->runs, a);
    cp_style st;
    cp_error err;
    assert_int_equal(cp_style_builtin(rq->style, &st, &err), CP_OK);
    if (rq->font > 0)
        st.font_size = rq->font;
    cp_figure_opts o;
    cp_figure_opts_default(&o);
    o.style = &st;
    cp_figure *fig = NULL;
    if (cp_figure_build(rq->kind, a, n, &o, &fig, &err) != CP_OK)
        fail_msg("build: %s", err.msg);
    FILE *fp = tmpfile();
    assert_non_null(fp);
    cp_cairo *c = NULL;
    assert_int_equal(cp_cairo_open(&c, CP_CAIRO_PNG, fp, w_pt, h_pt, 72, &err), CP_OK);
    seg *path = R.path, *series = R.series;
    memset(&R, 0, sizeof R);
    R.path = path;
    R.series = series;
    R.real = cp_cairo_canvas(c);
    R.W = w_pt;
    R.H = h_pt;
    R.self.ops = &rec_ops;
    R.self.impl = &R;
    R.self.width = w_pt;
    R.self.height = h_pt;
    cp_status s = cp_figure_render(fig, &R.self, 0, 0, w_pt, h_pt, &err);
    snprintf(last_msg, sizeof last_msg, "%s", s == CP_OK ? "" : err.msg);
    cp_cairo_free(c);
    fclose(fp);
    cp_figure_free(fig);
    return s;
}

static const char *kind_name(cp_figure_kind k) { return cp_figure_kind_name(k); }

static void describe(const request *rq, char *buf, size_t n)
{
    snprintf(buf, n, "%s of %s, style %s, %.2f x %.2f in, font %g", kind_name(rq->kind),
             rq->runs, rq->style, rq->w_in, rq->h_in, rq->font);
}

/* The properties of the figure just recorded; the number of failures
 * (each printed). */
static int check_recorded(const request *rq)
{
    char what[256];
    describe(rq, what, sizeof what);
    int bad = 0;
    index_series();
#define BAD(...)                                                                          \
    do {                                                                                  \
        if (bad++ < 4) {                                                                  \
            print_error("%s: ", what);                                                    \
            print_error(__VA_ARGS__);                                                     \
            print_error("\n");                                                            \
        }                                                                                 \
    } while (0)
    /* texts in a legend box belong to it */
    for (size_t i = 0; i < R.ntexts; i++) {
        const text_rec *t = &R.texts[i];
        int in_legend = 0;
        for (size_t k = 0; k < R.nframes; k++)
            in_legend |= contains(&R.frames[k], &t->b);
        if (t->b.x < -0.01 || t->b.y < -0.01 || t->b.x + t->b.w > R.W + 0.01 ||
            t->b.y + t->b.h > R.H + 0.01)
            BAD("\"%s\" leaves the page", t->s);
        size_t hit = series_hit(&t->b);
        if (hit != SIZE_MAX)
            BAD("\"%s\" at %.1f,%.1f lies over a curve (segment %.1f,%.1f-%.1f,%.1f)", t->s,
                t->b.x, t->b.y, R.series[hit].x0, R.series[hit].y0, R.series[hit].x1,
                R.series[hit].y1);
        for (size_t k = 0; k < R.nmarks; k++)
            if (boxes_overlap(&R.marks[k], &t->b, 0.01)) {
                BAD("\"%s\" lies over a marker", t->s);
                break;
            }
        for (size_t k = 0; k < R.nevl && !in_legend; k++)
            if (seg_hits(&R.evl[k], &t->b)) {
                BAD("\"%s\" is crossed by an event line", t->s);
                break;
            }
        for (size_t k = 0; k < R.nframes && !in_legend; k++)
            if (boxes_overlap(&R.frames[k], &t->b, 0.01))
                BAD("\"%s\" lies under a legend", t->s);
        for (size_t j = i + 1; j < R.ntexts; j++)
            if (boxes_overlap(&R.texts[j].b, &t->b, 0.01))
                BAD("\"%s\" and \"%s\" overlap", t->s, R.texts[j].s);
    }
    for (size_t k = 0; k < R.nframes; k++)
        if (series_hit(&R.frames[k]) != SIZE_MAX)
            BAD("a legend box at %.1f,%.1f (%.1f x %.1f) covers a curve", R.frames[k].x,
                R.frames[k].y, R.frames[k].w, R.frames[k].h);
    /* every event line with its label beside it */
    for (size_t k = 0; k < R.nevl; k++) {
        const seg *e = &R.evl[k];
        int labelled = 0;
        for (size_t i = 0; i < R.ntexts && !labelled; i++) {
            const box *b = &R.texts[i].b;
            double gap = b->x >= e->x0 ? b->x - e->x0 : e->x0 - (b->x + b->w);
            labelled = gap >= 0 && gap <= LABEL_NEAR && b->y >= fmin(e->y0, e->y1) - 0.01 &&
                       b->y + b->h <= fmax(e->y0, e->y1) + 0.01;
        }
        if (!labelled)
            BAD("the event line at x = %.1f pt has no label", e->x0);
    }
    double area = 0;
    for (size_t k = 0; k < R.nareas; k++)
        area += R.areas[k].w * R.areas[k].h;
    if (area < MIN_PLOT_SHARE * R.W * R.H)
        BAD("the plot areas take %.0f %% of the page", 100 * area / (R.W * R.H));
#undef BAD
    return bad;
}

/* Render rq: either it is drawn and holds every property, or it is refused
 * naming a size ("W x H in") at which it is drawn and holds them. */
static int check_request(const request *rq)
{
    char what[256];
    describe(rq, what, sizeof what);
    cp_status s = render(rq, rq->w_in * 72.0, rq->h_in * 72.0);
    if (s == CP_OK)
        return check_recorded(rq);
    const char *at = strstr(last_msg, "needs at least ");
    double w = 0, h = 0;
    if (s != CP_ERR_INPUT || !at || sscanf(at, "needs at least %lf x %lf in", &w, &h) != 2) {
        print_error("%s: refused without naming a size that fits: %s\n", what, last_msg);
        return 1;
    }
    if (!(w >= rq->w_in - 1e-9 && h >= rq->h_in - 1e-9 && (w > rq->w_in || h > rq->h_in))) {
        print_error("%s: the size named is no larger: %s\n", what, last_msg);
        return 1;
    }
    request big = *rq;
    big.w_in = w;
    big.h_in = h;
    s = render(&big, w * 72.0, h * 72.0);
    if (s != CP_OK) {
        print_error("%s: refused, naming %.2f x %.2f in, which is refused too: %s\n", what, w,
                    h, last_msg);
        return 1;
    }
    return check_recorded(&big);
}

/* --- the tests ----------------------------------------------------------------- */

/* The figures of the review: eight runs' event lines, the tₚ label over
 * the force curve at single-column width, the summary's legends. */
static void reviewed_figures(void **state)
{
    (void)state;
    const request rq[] = {
        {CP_FIGURE_ACCEL, "all", "default", 6.4, 4.8, 0},
        {CP_FIGURE_FORCE, "all", "default", 6.4, 4.8, 0},
        {CP_FIGURE_ACCEL, "all", "print", 6.4, 4.8, 0},
        {CP_FIGURE_FORCE, "all", "print", 6.4, 4.8, 0},
        {CP_FIGURE_FORCE, "nobrake", "paper", 3.5, 2.6, 0},
        {CP_FIGURE_SUMMARY, "nobrake", "default", 3.0, 3.3, 7},
        {CP_FIGURE_ACCEL, "nobrake,striking-braked", "default", 6.4, 4.8, 0},
    };
    int bad = 0;
    for (size_t i = 0; i < sizeof rq / sizeof rq[0]; i++) {
        cp_status s = render(&rq[i], rq[i].w_in * 72, rq[i].h_in * 72);
        if (s != CP_OK) {
            print_error("%s\n", last_msg);
            bad++;
            continue;
        }
        bad += check_recorded(&rq[i]);
    }
    assert_int_equal(bad, 0);
}

/* Several runs: each run's Δt is written with its name (the event lines
 * alone could not say whose they are), in every style. */
static void runs_say_their_duration(void **state)
{
    (void)state;
    const cp_figure_kind kinds[] = {CP_FIGURE_FORCE, CP_FIGURE_ACCEL, CP_FIGURE_VELOCITY,
                                    CP_FIGURE_CRUSH};
    const char *styles[] = {"default", "paper", "print"};
    const char *sets[] = {"all", "nobrake,striking-braked"};
    for (size_t k = 0; k < sizeof kinds / sizeof *kinds; k++)
        for (size_t s = 0; s < sizeof styles / sizeof *styles; s++)
            for (size_t r = 0; r < 2; r++) {
                request rq = {kinds[k], sets[r], styles[s], 6.4, 4.8, 0};
                assert_int_equal(render(&rq, 6.4 * 72, 4.8 * 72), CP_OK);
                const cp_analysis *a[CP_FIGURE_MAX_ANALYSES];
                size_t n = pick(sets[r], a);
                for (size_t i = 0; i < n; i++) {
                    /* Δt to 3 decimals, trailing zeros dropped */
                    char num[32], want[64];
                    snprintf(num, sizeof num, "%.3f", a[i]->nonlinear.dt);
                    for (size_t l = strlen(num); l > 0 && num[l - 1] == '0'; l--)
                        num[l - 1] = '\0';
                    snprintf(want, sizeof want, "Δt = %s s", num);
                    int found = 0;
                    for (size_t t = 0; t < R.ntexts && !found; t++)
                        found = strstr(R.texts[t].s, a[i]->input.name) &&
                                strstr(R.texts[t].s, want);
                    if (!found)
                        fail_msg("%s of %s, style %s: no text names %s with \"%s\"",
                                 kind_name(kinds[k]), sets[r], styles[s], a[i]->input.name,
                                 want);
                }
                assert_int_equal(check_recorded(&rq), 0);
            }
}

/* Every figure kind, one, two and eight runs, every built-in style, at
 * the sizes of the issue: drawn clear of the data, or refused naming a
 * size that is. */
static void every_figure_clear_or_refused(void **state)
{
    (void)state;
    const cp_figure_kind kinds[] = {CP_FIGURE_FORCE,      CP_FIGURE_ACCEL,
                                    CP_FIGURE_VELOCITY,   CP_FIGURE_CRUSH,
                                    CP_FIGURE_HYSTERESIS, CP_FIGURE_SUMMARY,
                                    CP_FIGURE_STRUCK_ACCEL_OVERLAY};
    const char *styles[] = {"default", "paper", "print", "slides"};
    const char *sets[] = {"nobrake", "struck-braked", "nobrake,striking-braked", "all"};
    /* w, h (in), font (0: the style's); the summary 1.5 times as tall */
    const double sizes[][3] = {{6.4, 4.8, 0}, {3.5, 2.6, 0}, {3.0, 2.2, 7}, {7.0, 5.0, 0}};
    int bad = 0;
    for (size_t k = 0; k < sizeof kinds / sizeof *kinds; k++)
        for (size_t s = 0; s < sizeof styles / sizeof *styles; s++)
            for (size_t r = 0; r < sizeof sets / sizeof *sets; r++)
                for (size_t z = 0; z < sizeof sizes / sizeof *sizes; z++) {
                    double h = sizes[z][1] * (kinds[k] == CP_FIGURE_SUMMARY ? 1.5 : 1.0);
                    request rq = {kinds[k], sets[r], styles[s], sizes[z][0], h, sizes[z][2]};
                    bad += check_request(&rq);
                }
    assert_int_equal(bad, 0);
}

/* The smallest pages README.md says fit: every figure of one run at
 * 3.0 x 2.2 in with 7 pt text (the summary 3.0 x 3.3 in) is drawn, not
 * refused. */
static void one_run_fits_smallest(void **state)
{
    (void)state;
    const cp_figure_kind kinds[] = {CP_FIGURE_FORCE,      CP_FIGURE_ACCEL,
                                    CP_FIGURE_VELOCITY,   CP_FIGURE_CRUSH,
                                    CP_FIGURE_HYSTERESIS, CP_FIGURE_SUMMARY,
                                    CP_FIGURE_STRUCK_ACCEL_OVERLAY};
    const char *sets[] = {"nobrake", "struck-braked", "striking-braked", "shape-D"};
    int bad = 0;
    for (size_t k = 0; k < sizeof kinds / sizeof *kinds; k++)
        for (size_t r = 0; r < sizeof sets / sizeof *sets; r++) {
            double h = kinds[k] == CP_FIGURE_SUMMARY ? 3.3 : 2.2;
            request rq = {kinds[k], sets[r], "default", 3.0, h, 7};
            if (render(&rq, 3.0 * 72, h * 72) != CP_OK) {
                print_error("%s of %s at 3.0 x %.1f in: %s\n", kind_name(kinds[k]), sets[r], h,
                            last_msg);
                bad++;
                continue;
            }
            bad += check_recorded(&rq);
        }
    assert_int_equal(bad, 0);
}

/* Eight runs in 3.0 x 2.2 in with 7 pt text leave a sliver of axes under
 * their legend and caption: refused, naming the size that fits. */
static void crowded_small_refused(void **state)
{
    (void)state;
    request rq = {CP_FIGURE_FORCE, "all", "default", 3.0, 2.2, 7};
    assert_int_equal(render(&rq, 3.0 * 72, 2.2 * 72), CP_ERR_INPUT);
    assert_non_null(strstr(last_msg, "needs at least "));
    assert_int_equal(check_request(&rq), 0);
}

/* An event line whose label has no free place (a series zigzags over the
 * whole plot area) is left out with its label, and a caption says so
 * (README.md: "Not marked for want of room: ..."); without a caption
 * (the paper style) both are simply left out. */
static void unplaceable_label_goes_to_caption(void **state)
{
    (void)state;
    for (int with_caption = 1; with_caption >= 0; with_caption--) {
        cp_figure *fig;
        cp_panel *p;
        cp_error err;
        assert_int_equal(cp_figure_new(&fig, &err), CP_OK);
        assert_int_equal(cp_figure_add_panel(fig, &p, &err), CP_OK);
        enum { N = 4001 };
        static double x[N], y[N];
        for (int i = 0; i < N; i++) {
            x[i] = (double)i / (N - 1);
            y[i] = i % 2 ? 1.0 : 0.0;
        }
        assert_int_equal(cp_panel_set_labels(p, "Time t (s)", "Force F (kN)"), CP_OK);
        assert_int_equal(cp_panel_add_series(p, x, y, N, "zigzag", NULL, &err), CP_OK);
        assert_int_equal(cp_panel_set_ylim(p, 0.0, 1.0, &err), CP_OK); /* no band free */
        assert_int_equal(cp_panel_add_vline(p, 0.5, "mark = 0.5 s", &err), CP_OK);
        assert_int_equal(cp_figure_set_caption(fig, "A zigzag.", &err), CP_OK);
        cp_style st;
        assert_int_equal(cp_style_builtin(with_caption ? "default" : "paper", &st, &err), CP_OK);
        assert_int_equal(cp_figure_set_style(fig, &st, &err), CP_OK);
        FILE *fp = tmpfile();
        assert_non_null(fp);
        cp_cairo *c = NULL;
        assert_int_equal(cp_cairo_open(&c, CP_CAIRO_PNG, fp, 6.4 * 72, 4.8 * 72, 72, &err), CP_OK);
        seg *path = R.path, *series = R.series;
        memset(&R, 0, sizeof R);
        R.path = path;
        R.series = series;
        R.real = cp_cairo_canvas(c);
        R.W = 6.4 * 72;
        R.H = 4.8 * 72;
        R.self.ops = &rec_ops;
        R.self.impl = &R;
        if (cp_figure_render(fig, &R.self, 0, 0, R.W, R.H, &err) != CP_OK)
            fail_msg("%s", err.msg);
        cp_cairo_free(c);
        fclose(fp);
        cp_figure_free(fig);
        assert_int_equal(R.nevl, 0);
        char all[4096] = "";
        for (size_t i = 0; i < R.ntexts; i++) {
            strncat(all, R.texts[i].s, sizeof all - strlen(all) - 2);
            strncat(all, " ", sizeof all - strlen(all) - 1);
        }
        for (size_t i = 0; i < R.ntexts; i++) /* not drawn as a label */
            assert_false(strncmp(R.texts[i].s, "mark", 4) == 0);
        /* the caption's lines, joined (no-break spaces kept) */
        const char *note = strstr(all, "Not marked for want of room:");
        if (with_caption) {
            assert_non_null(note);
            assert_non_null(strstr(note, "mark"));
            assert_non_null(strstr(note, "0.5"));
        } else {
            assert_null(note);
            assert_null(strstr(all, "mark"));
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(reviewed_figures),
        cmocka_unit_test(runs_say_their_duration),
        cmocka_unit_test(one_run_fits_smallest),
        cmocka_unit_test(crowded_small_refused),
        cmocka_unit_test(every_figure_clear_or_refused),
        cmocka_unit_test(unplaceable_label_goes_to_caption),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
