/* canvas.c — the cp_canvas_* wrappers over a backend's ops (see canvas.h). */
#include "crashpulse/canvas.h"

void cp_canvas_set_color(cp_canvas *cv, cp_color c) { cv->ops->set_color(cv->impl, c); }
void cp_canvas_set_line_width(cp_canvas *cv, double w) { cv->ops->set_line_width(cv->impl, w); }
void cp_canvas_set_dash(cp_canvas *cv, const double *d, int n, double off)
{
    cv->ops->set_dash(cv->impl, d, n, off);
}
void cp_canvas_move_to(cp_canvas *cv, double x, double y) { cv->ops->move_to(cv->impl, x, y); }
void cp_canvas_line_to(cp_canvas *cv, double x, double y) { cv->ops->line_to(cv->impl, x, y); }
void cp_canvas_close_path(cp_canvas *cv) { cv->ops->close_path(cv->impl); }
void cp_canvas_rectangle(cp_canvas *cv, double x, double y, double w, double h)
{
    cv->ops->rectangle(cv->impl, x, y, w, h);
}
void cp_canvas_circle(cp_canvas *cv, double cx, double cy, double r)
{
    cv->ops->circle(cv->impl, cx, cy, r);
}
void cp_canvas_stroke(cp_canvas *cv) { cv->ops->stroke(cv->impl); }
void cp_canvas_fill(cp_canvas *cv) { cv->ops->fill(cv->impl); }
void cp_canvas_clip_push(cp_canvas *cv, double x, double y, double w, double h)
{
    cv->ops->clip_push(cv->impl, x, y, w, h);
}
void cp_canvas_clip_pop(cp_canvas *cv) { cv->ops->clip_pop(cv->impl); }
void cp_canvas_text(cp_canvas *cv, double x, double y, const char *s, cp_font_face f,
                    double size, double angle)
{
    cv->ops->text(cv->impl, x, y, s, f, size, angle);
}
double cp_canvas_text_width(cp_canvas *cv, const char *s, cp_font_face f, double size)
{
    return cv->ops->text_width(cv->impl, s, f, size);
}
void cp_canvas_font_extents(cp_canvas *cv, cp_font_face f, double size, double *asc,
                            double *desc)
{
    cv->ops->font_extents(cv->impl, f, size, asc, desc);
}

void cp_canvas_group_begin(cp_canvas *cv, const char *id)
{
    if (cv->ops->group_begin)
        cv->ops->group_begin(cv->impl, id);
}
void cp_canvas_group_end(cp_canvas *cv)
{
    if (cv->ops->group_end)
        cv->ops->group_end(cv->impl);
}

const char *cp_font_file(cp_font_face face)
{
    switch (face) {
    case CP_FONT_BOLD: return "DejaVuSans-Bold.ttf";
    case CP_FONT_ITALIC: return "DejaVuSans-Oblique.ttf";
    case CP_FONT_MONO: return "DejaVuSansMono.ttf";
    default: return "DejaVuSans.ttf";
    }
}
