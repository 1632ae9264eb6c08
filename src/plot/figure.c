/*
 * figure.c — building a figure description (plot.h): panels, series,
 * annotations. Everything given is copied; cp_figure_free releases it all.
 */
#include "plot/figure_impl.h"
#include "crashpulse/grow.h"
#include "plot/ticks.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* tab10, the palette of matplotlib's default colour cycle (sRGB). */
static const unsigned palette[10] = {0x1f77b4, 0xff7f0e, 0x2ca02c, 0xd62728, 0x9467bd,
                                     0x8c564b, 0xe377c2, 0x7f7f7f, 0xbcbd22, 0x17becf};

cp_color cp_plot_color(size_t i)
{
    unsigned c = palette[i % 10];
    cp_color out = {((c >> 16) & 0xff) / 255.0, ((c >> 8) & 0xff) / 255.0,
                    (c & 0xff) / 255.0, 1.0};
    return out;
}

cp_series_style cp_series_style_default(size_t i)
{
    cp_series_style s;
    memset(&s, 0, sizeof s);
    s.color = cp_plot_color(i);
    s.width = 1.5;
    s.line = CP_LINE_SOLID;
    s.marker = CP_MARKER_NONE;
    s.marker_size = 5.0;
    s.marker_every = 0;
    return s;
}

/* Copy of s, or NULL for NULL/"". *ok = 0 when the allocation failed. */
static char *dup_text(const char *s, int *ok)
{
    *ok = 1;
    if (!s || !*s)
        return NULL;
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (!d) {
        *ok = 0;
        return NULL;
    }
    memcpy(d, s, n);
    return d;
}

/* Replace *slot with a copy of s; on failure *slot is unchanged. */
static cp_status replace_text(char **slot, const char *s, cp_error *err)
{
    int ok;
    char *d = dup_text(s, &ok);
    if (!ok)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory for a figure label");
    free(*slot);
    *slot = d;
    return CP_OK;
}

cp_status cp_figure_new(cp_figure **out, cp_error *err)
{
    *out = NULL;
    cp_figure *f = calloc(1, sizeof *f);
    if (!f)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory for a figure");
    f->font_scale = 1.0;
    cp_style_builtin("default", &f->style, NULL);
    *out = f;
    return CP_OK;
}

static void panel_free(cp_panel *p)
{
    if (!p)
        return;
    for (size_t i = 0; i < p->n_series; i++) {
        free(p->series[i].x);
        free(p->series[i].y);
        free(p->series[i].label);
        free(p->series[i].id);
    }
    free(p->series);
    for (size_t i = 0; i < p->n_annots; i++)
        free(p->annots[i].text);
    free(p->annots);
    free(p->title);
    free(p->x.label);
    free(p->y.label);
    free(p->y2_label);
    free(p->x_short);
    free(p->y_short);
    free(p->y2_short);
    free(p);
}

void cp_figure_free(cp_figure *fig)
{
    if (!fig)
        return;
    for (size_t i = 0; i < fig->n_panels; i++)
        panel_free(fig->panels[i]);
    free(fig->panels);
    free(fig->title);
    free(fig->caption);
    free(fig);
}

cp_status cp_figure_set_title(cp_figure *fig, const char *title, cp_error *err)
{
    return replace_text(&fig->title, title, err);
}

cp_status cp_figure_set_caption(cp_figure *fig, const char *caption, cp_error *err)
{
    return replace_text(&fig->caption, caption, err);
}

cp_status cp_figure_set_grid(cp_figure *fig, size_t rows, size_t cols, cp_error *err)
{
    if (rows == 0 || cols == 0 || rows > 16 || cols > 16)
        return cp_error_set(err, CP_ERR_INPUT,
                            "figure grid: expected 1 to 16 rows and columns, found %zux%zu",
                            rows, cols);
    fig->rows = rows;
    fig->cols = cols;
    return CP_OK;
}

void cp_figure_share_x(cp_figure *fig, int share) { fig->share_x = share != 0; }

cp_status cp_figure_set_font_scale(cp_figure *fig, double scale, cp_error *err)
{
    if (!(scale >= 0.5 && scale <= 3.0))
        return cp_error_set(err, CP_ERR_INPUT,
                            "figure font scale: expected 0.5 to 3, found %g", scale);
    fig->font_scale = scale;
    return CP_OK;
}

cp_status cp_figure_set_style(cp_figure *fig, const cp_style *style, cp_error *err)
{
    if (!style)
        return cp_style_builtin("default", &fig->style, err);
    if (!(style->line_width > 0.0) || !(style->axes_width > 0.0) ||
        !(style->font_size == 0.0 || (style->font_size >= 4.0 && style->font_size <= 40.0)) ||
        style->n_colors == 0 || style->n_colors > CP_STYLE_MAX_CYCLE ||
        style->n_dashes > CP_STYLE_MAX_CYCLE || style->n_markers > CP_STYLE_MAX_CYCLE)
        return cp_error_set(err, CP_ERR_INPUT,
                            "figure style: expected widths > 0, a font size of 4 to 40 pt (or "
                            "0: automatic) and 1 to %d colours",
                            CP_STYLE_MAX_CYCLE);
    fig->style = *style;
    return CP_OK;
}

const cp_style *cp_figure_style(const cp_figure *fig) { return &fig->style; }

cp_status cp_figure_add_panel(cp_figure *fig, cp_panel **out, cp_error *err)
{
    *out = NULL;
    if (fig->n_panels >= 256)
        return cp_error_set(err, CP_ERR_INPUT, "figure: more than 256 panels");
    cp_panel **np = cp_grow(fig->panels, &fig->cap_panels, fig->n_panels + 1, sizeof *np);
    if (!np)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory for a panel");
    fig->panels = np;
    cp_panel *p = calloc(1, sizeof *p);
    if (!p)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory for a panel");
    p->x.margin = 0.0;
    p->y.margin = 0.05;
    p->grid = 1;
    p->legend = CP_LEGEND_BEST;
    fig->panels[fig->n_panels++] = p;
    *out = p;
    return CP_OK;
}

size_t cp_figure_panel_count(const cp_figure *fig) { return fig->n_panels; }

cp_panel *cp_figure_panel(cp_figure *fig, size_t i)
{
    return i < fig->n_panels ? fig->panels[i] : NULL;
}

cp_status cp_panel_set_labels(cp_panel *p, const char *xlabel, const char *ylabel)
{
    if (xlabel && replace_text(&p->x.label, xlabel, NULL) != CP_OK)
        return CP_ERR_NOMEM;
    if (ylabel && replace_text(&p->y.label, ylabel, NULL) != CP_OK)
        return CP_ERR_NOMEM;
    return CP_OK;
}

cp_status cp_panel_set_short_labels(cp_panel *p, const char *x, const char *y, const char *y2)
{
    if (x && replace_text(&p->x_short, x, NULL) != CP_OK)
        return CP_ERR_NOMEM;
    if (y && replace_text(&p->y_short, y, NULL) != CP_OK)
        return CP_ERR_NOMEM;
    if (y2 && replace_text(&p->y2_short, y2, NULL) != CP_OK)
        return CP_ERR_NOMEM;
    return CP_OK;
}

cp_status cp_panel_set_title(cp_panel *p, const char *title)
{
    return replace_text(&p->title, title, NULL);
}

static cp_status set_lim(cp_axis_desc *a, const char *name, double lo, double hi,
                         cp_error *err)
{
    if (!isfinite(lo) || !isfinite(hi) || !(lo < hi))
        return cp_error_set(err, CP_ERR_INPUT,
                            "%s limits: expected finite lo < hi, found %g, %g", name, lo, hi);
    a->fixed = 1;
    a->lo = lo;
    a->hi = hi;
    return CP_OK;
}

cp_status cp_panel_set_xlim(cp_panel *p, double lo, double hi, cp_error *err)
{
    return set_lim(&p->x, "x", lo, hi, err);
}

cp_status cp_panel_set_ylim(cp_panel *p, double lo, double hi, cp_error *err)
{
    return set_lim(&p->y, "y", lo, hi, err);
}

/* The same rules as the renderer's (render.c: limits_of, y_range). */
void cp_panel_x_limits(const cp_panel *p, double *lo, double *hi)
{
    if (p->x.fixed) {
        *lo = p->x.lo;
        *hi = p->x.hi;
        return;
    }
    double mn = HUGE_VAL, mx = -HUGE_VAL;
    for (size_t i = 0; i < p->n_series; i++)
        for (size_t k = 0; k < p->series[i].n; k++)
            if (isfinite(p->series[i].x[k])) {
                mn = fmin(mn, p->series[i].x[k]);
                mx = fmax(mx, p->series[i].x[k]);
            }
    cp_ticks_auto_limits(mn, mx, p->x.margin, 1, lo, hi);
}

int cp_panel_y_data_range(const cp_panel *p, double xlo, double xhi, double *dmin,
                          double *dmax)
{
    double mn = HUGE_VAL, mx = -HUGE_VAL;
    double tol = 1e-9 * (xhi - xlo);
    for (size_t i = 0; i < p->n_series; i++) {
        const cp_series *s = &p->series[i];
        for (size_t k = 0; k < s->n; k++)
            if (isfinite(s->x[k]) && isfinite(s->y[k]) && s->x[k] >= xlo - tol &&
                s->x[k] <= xhi + tol) {
                mn = fmin(mn, s->y[k]);
                mx = fmax(mx, s->y[k]);
            }
    }
    for (size_t i = 0; i < p->n_annots; i++)
        if (p->annots[i].kind == CP_ANNOT_POINT && p->annots[i].x >= xlo - tol &&
            p->annots[i].x <= xhi + tol) {
            mn = fmin(mn, p->annots[i].y);
            mx = fmax(mx, p->annots[i].y);
        }
    if (!(mn <= mx))
        return 0;
    *dmin = mn;
    *dmax = mx;
    return 1;
}

void cp_panel_y_auto_limits(const cp_panel *p, double dmin, double dmax, double *lo,
                            double *hi)
{
    cp_ticks_auto_limits(dmin, dmax, p->y.margin, 1, lo, hi);
}

static cp_status set_step(cp_axis_desc *a, const char *name, double step, cp_error *err)
{
    if (!isfinite(step) || step < 0.0)
        return cp_error_set(err, CP_ERR_INPUT,
                            "%s tick step: expected a number > 0 (or 0: automatic), found %g",
                            name, step);
    a->step = step;
    return CP_OK;
}

cp_status cp_panel_set_xstep(cp_panel *p, double step, cp_error *err)
{
    return set_step(&p->x, "x", step, err);
}

cp_status cp_panel_set_ystep(cp_panel *p, double step, cp_error *err)
{
    return set_step(&p->y, "y", step, err);
}

cp_status cp_panel_set_margins(cp_panel *p, double xmargin, double ymargin, cp_error *err)
{
    if (!(xmargin >= 0.0 && xmargin <= 1.0) || !(ymargin >= 0.0 && ymargin <= 1.0))
        return cp_error_set(err, CP_ERR_INPUT,
                            "axis margins: expected fractions in [0, 1], found %g, %g",
                            xmargin, ymargin);
    p->x.margin = xmargin;
    p->y.margin = ymargin;
    return CP_OK;
}

cp_status cp_panel_set_y2(cp_panel *p, double factor, const char *label, cp_error *err)
{
    if (!isfinite(factor))
        return cp_error_set(err, CP_ERR_INPUT,
                            "second y scale: expected a finite factor, found %g", factor);
    if (factor == 0.0) {
        p->y2_factor = 0.0;
        free(p->y2_label);
        p->y2_label = NULL;
        return CP_OK;
    }
    if (replace_text(&p->y2_label, label, err) != CP_OK)
        return CP_ERR_NOMEM;
    p->y2_factor = factor;
    return CP_OK;
}

void cp_panel_set_grid(cp_panel *p, int on) { p->grid = on != 0; }
void cp_panel_set_minor_ticks(cp_panel *p, int on) { p->minor = on != 0; }
void cp_panel_set_legend(cp_panel *p, cp_legend_loc loc) { p->legend = loc; }

cp_status cp_panel_add_series(cp_panel *p, const double *x, const double *y, size_t n,
                              const char *label, const cp_series_style *style,
                              cp_error *err)
{
    if (n > 0 && (!x || !y))
        return cp_error_set(err, CP_ERR_INPUT, "series: x and y must not be NULL");
    if (n > ((size_t)1 << 26))
        return cp_error_set(err, CP_ERR_INPUT, "series: more than 2^26 points (%zu)", n);
    if (style && (!(style->width > 0.0) || !isfinite(style->width) || style->width > 20.0))
        return cp_error_set(err, CP_ERR_INPUT,
                            "series style: expected a line width in (0, 20] pt, found %g",
                            style->width);
    cp_series *ns = cp_grow(p->series, &p->cap_series, p->n_series + 1, sizeof *ns);
    if (!ns)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory for a series");
    p->series = ns;
    cp_series s;
    memset(&s, 0, sizeof s);
    s.n = n;
    s.st = style ? *style : cp_series_style_default(p->n_series);
    int ok = 1;
    s.label = dup_text(label, &ok);
    if (n > 0) {
        s.x = malloc(n * sizeof *s.x);
        s.y = malloc(n * sizeof *s.y);
    }
    if (!ok || (n > 0 && (!s.x || !s.y))) {
        free(s.x);
        free(s.y);
        free(s.label);
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory for a series of %zu points", n);
    }
    if (n > 0) {
        memcpy(s.x, x, n * sizeof *s.x);
        memcpy(s.y, y, n * sizeof *s.y);
    }
    p->series[p->n_series++] = s;
    return CP_OK;
}

cp_status cp_panel_set_series_id(cp_panel *p, const char *id, cp_error *err)
{
    if (p->n_series == 0)
        return cp_error_set(err, CP_ERR_INPUT, "series id: the panel has no series yet");
    return replace_text(&p->series[p->n_series - 1].id, id, err);
}

static cp_status add_annot(cp_panel *p, cp_annot_kind kind, double x, double y,
                           cp_color c, const char *text, cp_error *err)
{
    if (!isfinite(x) || (kind != CP_ANNOT_VLINE && !isfinite(y)))
        return cp_error_set(err, CP_ERR_INPUT, "annotation: position must be finite");
    cp_annot *na = cp_grow(p->annots, &p->cap_annots, p->n_annots + 1, sizeof *na);
    if (!na)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory for an annotation");
    p->annots = na;
    int ok;
    cp_annot a = {kind, x, y, c, dup_text(text, &ok)};
    if (!ok)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory for an annotation");
    p->annots[p->n_annots++] = a;
    return CP_OK;
}

cp_status cp_panel_add_vline(cp_panel *p, double x, const char *label, cp_error *err)
{
    cp_color grey = {0.25, 0.25, 0.25, 1.0};
    return add_annot(p, CP_ANNOT_VLINE, x, 0.0, grey, label, err);
}

cp_status cp_panel_add_point(cp_panel *p, double x, double y, cp_color c,
                             const char *label, cp_error *err)
{
    return add_annot(p, CP_ANNOT_POINT, x, y, c, label, err);
}

cp_status cp_panel_add_text(cp_panel *p, double x, double y, const char *text,
                            cp_error *err)
{
    cp_color black = {0, 0, 0, 1};
    if (!text || !*text)
        return cp_error_set(err, CP_ERR_INPUT, "text annotation: empty text");
    return add_annot(p, CP_ANNOT_TEXT, x, y, black, text, err);
}
