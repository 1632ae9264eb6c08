/*
 * report.c — the report builder (report.h): walks the template's sections
 * and items, fills tables from the analyses, draws figures as vector
 * graphics through the libharu canvas, then adds running headers and
 * footers ("n of N" needs the final page count), the outline and the
 * document info, and serialises the PDF.
 */
#include "crashpulse/grow.h"
#include "crashpulse/report.h"
#include "crashpulse/tracefit.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "crashpulse/cairo_out.h"
#include "crashpulse/figures.h"
#include "crashpulse/fileio.h"
#include "crashpulse/hpdf_canvas.h"
#include "crashpulse/mcfigures.h"
#include "crashpulse/mcoutput.h"
#include "crashpulse/plot.h"
#include "crashpulse/units.h"
#include "report/fields.h"
#include "report/layout.h"
#include "report/provenance.h"
#include "report/template.h"

#define BODY_SIZE 9.5
#define TABLE_SIZE 8.5
#define TEXT_MAX 16384
#define DASH "–" /* a value that does not exist for this column */

/* A figure kept for --figures until the PDF itself has been written. */
typedef struct kept_figure {
    cp_figure *fig;
    char name[160];
    double w, h;
} kept_figure;

typedef struct builder {
    const cp_report_template *t;
    const cp_report_opts *o;
    const cp_analysis *const *a;
    size_t n;
    cp_report_meta meta;
    char case_sha[65], inputs_sha[65], date[32], title[512], solver[160];
    char analyst[400], firm[CP_TITLE_MAX], case_number[CP_NAME_MAX];
    char case_shown[CP_PATH_MAX + 48], template_shown[CP_PATH_MAX + 48];
    int draft;       /* nobody named as the analyst */
    int n_table, n_figure; /* numbers given so far */
    int in_scenarios; /* laying out a scenarios section */
    cp_field_ctx ctx;
    cp_hpdf *doc;
    cp_layout lay;
    int heading_id;  /* bookmark of the last level-1 heading */
    size_t scenario; /* index into a of the scenario being laid out */
    kept_figure *kept;
    size_t n_kept, cap_kept;
    size_t *page_scenario; /* scenario current when each page was begun */
    size_t n_page_scenario, cap_page_scenario;
    int keep_figures;
    cp_status st;
    cp_error *err;
} builder;

static int failed(const builder *b) { return b->st != CP_OK; }

static void expand(builder *b, const char *text, char *out, size_t n)
{
    b->ctx.next_table = b->n_table + 1;
    b->ctx.next_figure = b->n_figure + 1;
    /* a text is printed whole or the report fails: never cut */
    if (cp_field_expand(&b->ctx, text ? text : "", out, n) && b->st == CP_OK)
        b->st = cp_error_set(b->err, CP_ERR_INPUT,
                             "%s: the text \"%.60s\" expands to more than the %zu characters "
                             "its place holds (a long case text, such as notes, in a title, "
                             "caption, header or footer): nothing was cut; shorten it or put "
                             "it in a paragraph", b->t->path, text, n - 1);
}

/* ---- formatting helpers --------------------------------------------------- */


/* "1287 kg" / "2837 lb": v in unit with decimals. */
static char *num_unit(char *buf, size_t n, double si, const char *unit, const char *shown,
                      cp_dim dim, double g, int decimals)
{
    char v[64];
    cp_field_number(cp_field_to_unit(si, dim, unit, g), decimals, v, sizeof v);
    snprintf(buf, n, "%s %s", v, shown);
    return buf;
}

static char *plain(char *buf, size_t n, double v, int decimals)
{
    return cp_field_number(v, decimals, buf, n);
}

/* ---- tables ---------------------------------------------------------------- */

static void table_add(builder *b, cp_table *t, int style, const char *c0, const char *c1,
                      const char *c2, const char *c3)
{
    const char *cells[CP_TABLE_MAX_COLS] = {c0, c1, c2, c3};
    if (!failed(b) && cp_table_add(t, style, cells) != CP_OK)
        b->st = cp_error_set(b->err, CP_ERR_NOMEM, "out of memory building a table");
}

static void put_table(builder *b, cp_table *t)
{
    if (!failed(b))
        cp_layout_table(&b->lay, t);
    cp_table_free(t);
}

/* "Table 3. caption" above the next table. */
static void table_caption(builder *b, const char *caption)
{
    char line[600];
    snprintf(line, sizeof line, "Table %d. %s", ++b->n_table, caption);
    cp_layout_paragraph(&b->lay, line, CP_FONT_BOLD, TABLE_SIZE);
}

/* A solver or library diagnostic is not for a report's reader: such text
 * is replaced by a plain sentence (the full diagnostic stays in
 * `simulate --format json` and on stderr with --verbose). */
static const char *plain_reason(const char *msg)
{
    static const char *const lib[] = {"ARKODE", "ARK_", "ERKStep", "arkStop", "SUNDIALS",
                                      "cairo", "HPDF"};
    for (size_t i = 0; i < sizeof lib / sizeof lib[0]; i++)
        if (strstr(msg, lib[i]))
            return "the search for it did not converge (a trial law could not be simulated "
                   "to its end).";
    return msg;
}

/* "Linear curve B not found: <reason>." — the reason of a curve that was not
 * found, as a sentence that ends with its full stop. */
static void curve_reason(char *buf, size_t n, int k, const char *what, const char *msg)
{
    const char *reason = plain_reason(msg);
    size_t wl = strlen(reason);
    snprintf(buf, n, "Linear curve %c %s: %s%s", k == 0 ? 'A' : 'B', what, reason,
             wl && strchr(".!?", reason[wl - 1]) ? "" : ".");
}

/* A file of the data directory (the default case, the templates) by its
 * place there, so that the same report reads the same from a checkout and
 * from an installed copy; any other file as the command line gave it. */
static const char *shown_path(const char *path, char *buf, size_t n)
{
    char rel[CP_PATH_MAX];
    if (cp_path_relative(cp_data_dir(), path, rel, sizeof rel) && strncmp(rel, "../", 3) != 0 &&
        strcmp(rel, ".") != 0) {
        snprintf(buf, n, "%s (crashpulse data directory)", rel);
        return buf;
    }
    return path;
}

static const char *integrator_name(const cp_case *c)
{
    return c->sim.integrator == CP_INTEGRATOR_RKG
               ? "Runge-Kutta-Gill, fixed step (as in the paper)"
               : "SUNDIALS explicit Runge-Kutta integrator (Cash-Karp 5(4), adaptive), events located by root finding";
}

static void item_provenance(builder *b)
{
    const cp_case *c = &b->a[0]->input;
    table_caption(b, "Provenance: the program, the inputs as run and how they were given.");
    cp_table t;
    cp_table_init(&t, 2, TABLE_SIZE);
    t.width[0] = 0.28;
    t.width[1] = 0.72;
    t.align[1] = CP_ALIGN_LEFT;
    char buf[4][512];
    table_add(b, &t, CP_ROW_HEADER, "Provenance", "", NULL, NULL);
    snprintf(buf[0], sizeof buf[0], "crashpulse %s", CP_VERSION);
    table_add(b, &t, CP_ROW_BODY, "Program version", buf[0], NULL, NULL);
    table_add(b, &t, CP_ROW_BODY, "Source revision (git)", CP_GIT_REV, NULL, NULL);
    table_add(b, &t, CP_ROW_BODY, "Case file", b->meta.case_file, NULL, NULL);
    table_add(b, &t, CP_ROW_BODY, "Case file SHA-256", b->meta.case_sha256, NULL, NULL);
    table_add(b, &t, CP_ROW_BODY, "Inputs as run, SHA-256", b->inputs_sha, NULL, NULL);
    if (b->o->command_line)
        table_add(b, &t, CP_ROW_BODY, "Command line", b->o->command_line, NULL, NULL);
    if (b->o->n_overrides == 0) {
        table_add(b, &t, CP_ROW_BODY, "Overrides (--set)", "none: every input is the case file's",
                  NULL, NULL);
    } else {
        /* each override once, with the values it replaced in the reported cases */
        for (size_t i = 0; i < b->o->n_overrides && !failed(b); i++) {
            const cp_override *ov = &b->o->overrides[i];
            int shown = 0, dup = 0;
            for (size_t j = 0; j < i; j++)
                if (strcmp(b->o->overrides[j].key, ov->key) == 0 &&
                    strcmp(b->o->overrides[j].value, ov->value) == 0 &&
                    strcmp(b->o->overrides[j].scope, ov->scope) == 0 &&
                    strcmp(b->o->overrides[j].replaced, ov->replaced) == 0)
                    dup = 1;
            if (dup)
                continue;
            char line[1024];
            snprintf(line, sizeof line, "%s%s%s = %s (replaced %s)", ov->scope,
                     ov->scope[0] ? ":" : "", ov->key, ov->value, ov->replaced);
            table_add(b, &t, CP_ROW_BODY, shown ? "" : "Override (--set)", line, NULL, NULL);
        }
    }
    if (b->o->mc_note)
        table_add(b, &t, CP_ROW_BODY, "Monte Carlo settings", b->o->mc_note, NULL, NULL);
    /* the measured data the report used, each file once, with its hash */
    for (size_t i = 0; i < b->n && !failed(b); i++) {
        const cp_measured *m = b->a[i]->measured;
        for (int v = 0; m && v < 2 && !failed(b); v++) {
            if (!(v == 0 ? m->have1 : m->have2))
                continue;
            const cp_pulse *q = v == 0 ? &m->p1 : &m->p2;
            int seen = 0;
            for (size_t j = 0; j <= i && !seen; j++) {
                const cp_measured *o = b->a[j]->measured;
                for (int w = 0; o && w < 2 && !seen; w++) {
                    if (j == i && w >= v)
                        break;
                    const cp_pulse *r = w == 0 ? &o->p1 : &o->p2;
                    seen = (w == 0 ? o->have1 : o->have2) && strcmp(r->source, q->source) == 0;
                }
            }
            if (seen)
                continue;
            char hex[65], what[CP_PATH_MAX + 128];
            if (cp_prov_sha256_file(q->source, hex, NULL) != CP_OK)
                snprintf(hex, sizeof hex, "unavailable");
            /* as seen from the case file, so that the row reads the same
             * wherever the case and its data are copied together */
            char from[CP_PATH_MAX], rel[CP_PATH_MAX];
            const char *cf = b->o->case_path, *slash = cf ? strrchr(cf, '/') : NULL;
            snprintf(from, sizeof from, "%.*s", slash ? (int)(slash - cf) : 1,
                     slash ? cf : ".");
            if (slash == cf)
                snprintf(from, sizeof from, "/");
            if (cf && cp_path_relative(from, q->source, rel, sizeof rel))
                snprintf(what, sizeof what, "%s (channel %s; path from the case file's directory)",
                         rel, q->channel);
            else
                snprintf(what, sizeof what, "%s (channel %s)", q->source, q->channel);
            table_add(b, &t, CP_ROW_BODY, "Measured data", what, NULL, NULL);
            table_add(b, &t, CP_ROW_BODY, "Measured data SHA-256", hex, NULL, NULL);
        }
    }
    table_add(b, &t, CP_ROW_BODY, "Report template", b->meta.template_file, NULL, NULL);
    table_add(b, &t, CP_ROW_BODY, "Template SHA-256", b->meta.template_sha256, NULL, NULL);
    table_add(b, &t, CP_ROW_BODY, "Solver", integrator_name(c), NULL, NULL);
    snprintf(buf[1], sizeof buf[1], "relative %.3g, absolute %.3g (scaled per state); "
             "histories sampled every %.3g ms; end of run %.3g s",
             c->sim.rtol, c->sim.atol, c->sim.sample * 1e3, c->sim.t_end);
    table_add(b, &t, CP_ROW_BODY, "Tolerances", buf[1], NULL, NULL);
    snprintf(buf[2], sizeof buf[2], "%.5f m/s²", c->g);
    table_add(b, &t, CP_ROW_BODY, "Gravity g", buf[2], NULL, NULL);
    table_add(b, &t, CP_ROW_BODY, "Units",
              "SI throughout; US customary beside the inputs (1 lb = 0.45359237 kg, "
              "1 ft = 0.3048 m); accelerations in g", NULL, NULL);
    snprintf(buf[3], sizeof buf[3], "%s%s", b->date,
             b->meta.date == b->date ? "" : "");
    table_add(b, &t, CP_ROW_BODY, "Report date", buf[3], NULL, NULL);
    /* monospace for the hashes so that they can be compared by eye */
    t.mono[1] = 0;
    put_table(b, &t);
}

static void vehicle_rows(builder *b, cp_table *t, const cp_case *c, const cp_vehicle *v,
                         const char *role)
{
    char head[200], si[4][96], us[4][96];
    snprintf(head, sizeof head, "%s: %s", role, v->name[0] ? v->name : "(unnamed)");
    table_add(b, t, CP_ROW_GROUP, head, "", "", NULL);
    double g = c->g;
    num_unit(si[0], sizeof si[0], v->mass, "kg", "kg", CP_DIM_MASS, g, 0);
    num_unit(us[0], sizeof us[0], v->mass, "lb", "lb", CP_DIM_MASS, g, 0);
    table_add(b, t, CP_ROW_BODY, "mass", si[0], us[0], NULL);
    num_unit(si[1], sizeof si[1], v->mass * g, "kN", "kN", CP_DIM_FORCE, g, 2);
    num_unit(us[1], sizeof us[1], v->mass * g, "lbf", "lbf", CP_DIM_FORCE, g, 0);
    table_add(b, t, CP_ROW_BODY, "weight m·g", si[1], us[1], NULL);
    char kmh[64], mph[64], fts[64];
    num_unit(kmh, sizeof kmh, v->speed, "km/h", "km/h", CP_DIM_SPEED, g, 2);
    snprintf(si[2], sizeof si[2], "%s m/s (%s)", plain(us[3], sizeof us[3], v->speed, 3), kmh);
    num_unit(mph, sizeof mph, v->speed, "mph", "mph", CP_DIM_SPEED, g, 2);
    num_unit(fts, sizeof fts, v->speed, "ft/s", "ft/s", CP_DIM_SPEED, g, 2);
    snprintf(us[2], sizeof us[2], "%s (%s)", mph, fts);
    table_add(b, t, CP_ROW_BODY, "speed at first contact", si[2], us[2], NULL);
    if (v->brake > 0) {
        snprintf(si[3], sizeof si[3], "f = %s (drag %s kN)", plain(us[3], 32, v->brake, 2),
                 plain(us[0], 32, v->brake * v->mass * g / 1e3, 2));
    } else {
        snprintf(si[3], sizeof si[3], "none (f = 0)");
    }
    table_add(b, t, CP_ROW_BODY, "braking, Coulomb drag (Eq 4, 5)", si[3], "", NULL);
}

static void item_inputs(builder *b, const cp_analysis *an)
{
    const cp_case *c = &an->input;
    double g = c->g;
    char cap[300];
    snprintf(cap, sizeof cap, "Inputs of scenario \"%s\".", c->name);
    table_caption(b, cap);
    cp_table t;
    cp_table_init(&t, 3, TABLE_SIZE);
    t.width[0] = 0.40;
    t.width[1] = 0.32;
    t.width[2] = 0.28;
    table_add(b, &t, CP_ROW_HEADER, "Input", "SI", "US customary", NULL);
    vehicle_rows(b, &t, c, &c->struck, "Struck car (vehicle 1, in front)");
    vehicle_rows(b, &t, c, &c->striking, "Striking car (vehicle 2, behind)");

    table_add(b, &t, CP_ROW_GROUP, "Contact force (Eq 6, 7)", "", "", NULL);
    char si[96], us[96], tmp[64];
    table_add(b, &t, CP_ROW_SPAN,
              "F = c_d sgn(δ') |δ'|^b δ^c + k δ^a, with c_d = c'_d up to tₚ and c'_d (t/tₚ)^d after",
              "", "", NULL);
    if (c->contact.a == 1.0) {
        num_unit(si, sizeof si, c->contact.k, "kN/m", "kN/m", CP_DIM_STIFFNESS, g, 2);
        num_unit(us, sizeof us, c->contact.k, "lb/ft", "lb/ft", CP_DIM_STIFFNESS, g, 0);
    } else {
        snprintf(si, sizeof si, "%s N/m^%g", plain(tmp, sizeof tmp, c->contact.k, 1),
                 c->contact.a);
        us[0] = '\0';
    }
    table_add(b, &t, CP_ROW_BODY, "stiffness k", si, us, NULL);
    if (c->contact.b == 1.0 && c->contact.c == 1.0) {
        num_unit(si, sizeof si, c->contact.cd, "kN.s/m2", "kN·s/m²", CP_DIM_DAMPING, g, 2);
        num_unit(us, sizeof us, c->contact.cd, "lb.s/ft2", "lb·s/ft²", CP_DIM_DAMPING, g, 0);
    } else {
        snprintf(si, sizeof si, "%s N·s^%g/m^%g", plain(tmp, sizeof tmp, c->contact.cd, 1),
                 c->contact.b, c->contact.b + c->contact.c);
        us[0] = '\0';
    }
    table_add(b, &t, CP_ROW_BODY, "damping c'_d", si, us, NULL);
    snprintf(si, sizeof si, "a = %g, b = %g, c = %g, d = %g", c->contact.a, c->contact.b,
             c->contact.c, c->contact.d);
    table_add(b, &t, CP_ROW_BODY, "exponents", si, "", NULL);
    num_unit(si, sizeof si, cp_case_mbar(c), "kg", "kg", CP_DIM_MASS, g, 1);
    num_unit(us, sizeof us, cp_case_mbar(c), "lb", "lb", CP_DIM_MASS, g, 0);
    table_add(b, &t, CP_ROW_BODY, "effective mass m̄ = m₁m₂/(m₁+m₂)", si, us, NULL);
    double vc = c->striking.speed - c->struck.speed;
    num_unit(si, sizeof si, vc, "m/s", "m/s", CP_DIM_SPEED, g, 3);
    num_unit(us, sizeof us, vc, "mph", "mph", CP_DIM_SPEED, g, 2);
    table_add(b, &t, CP_ROW_BODY, "closing speed v₂ − v₁", si, us, NULL);

    table_add(b, &t, CP_ROW_GROUP, "Comparison models", "", "", NULL);
    char dt[64], e[64];
    snprintf(si, sizeof si, "Δt = %s s, e = %s", plain(dt, sizeof dt, an->lin_a.dt_target, 4),
             plain(e, sizeof e, an->lin_a.e_target, 3));
    table_add(b, &t, CP_ROW_BODY,
              /* the experiment's values may come from a measured trace */
              an->lin_target_source && strcmp(an->lin_target_source, "experiment") == 0
                  ? "linear A, B targets (experiment)"
              : c->linear_dt.set ? "linear A, B targets (case)"
                                 : "linear A, B targets (nonlinear run)",
              si, "", NULL);
    snprintf(si, sizeof si, "Δt = %s s, e = %s", plain(dt, sizeof dt, an->momentum.dt, 4),
             plain(e, sizeof e, an->momentum.e, 3));
    table_add(b, &t, CP_ROW_BODY,
              c->momentum_dt.set ? "impulse & momentum (case)"
                                 : "impulse & momentum (from nonlinear run)",
              si, "", NULL);
    put_table(b, &t);
}

static int has_experiment(const cp_case *c)
{
    const cp_experiment *x = &c->experiment;
    return x->v10.set || x->v20.set || x->dv1.set || x->dv2.set || x->dt.set || x->e.set ||
           x->pf.set;
}

/* The US customary form of quantity q (label and unit), or 0 when q has
 * the same unit in both systems (time, g, plain numbers). */
static int us_qty(const cp_qty *q, cp_qty *out, char *label, size_t n)
{
    static const struct { cp_dim dim; const char *unit, *shown; int dec; } us[] = {
        {CP_DIM_SPEED, "mph", "mph", 2},     {CP_DIM_IMPULSE, "lbf.s", "lbf·s", 0},
        {CP_DIM_LENGTH, "in", "in", 2},      {CP_DIM_FORCE, "lbf", "lbf", 0},
        {CP_DIM_ENERGY, "ft.lbf", "ft·lbf", 0}, {CP_DIM_STIFFNESS, "lb/ft", "lb/ft", 0},
    };
    for (size_t i = 0; i < sizeof us / sizeof us[0]; i++) {
        if (q->dim != us[i].dim)
            continue;
        const char *comma = strrchr(q->label, ',');
        size_t keep = comma ? (size_t)(comma - q->label) : strlen(q->label);
        snprintf(label, n, "%.*s, %s", (int)keep, q->label, us[i].shown);
        *out = *q;
        out->label = label;
        out->unit = us[i].unit;
        out->decimals = us[i].dec;
        return 1;
    }
    return 0;
}

static void item_results(builder *b, const cp_tmpl_item *it, const cp_analysis *an)
{
    cp_model_col cols[CP_TMPL_MAX_COLS];
    size_t nc = 0;
    for (size_t i = 0; i < it->n_cols; i++) {
        if (it->cols[i] == CP_COL_EXPERIMENT && !has_experiment(&an->input))
            continue; /* no measured values for this scenario */
        if (nc + 1 < CP_TABLE_MAX_COLS)
            cols[nc++] = it->cols[i];
    }
    char cap[300];
    snprintf(cap, sizeof cap, "Results of scenario \"%s\" (the layout of the paper's Table 1)%s.",
             an->input.name,
             an->lin_a_implausible || an->lin_b_implausible
                 ? "; * marks a linear law that is implausible next to the nonlinear pulse"
                 : "");
    table_caption(b, cap);
    cp_table t;
    cp_table_init(&t, nc + 1, TABLE_SIZE);
    t.width[0] = nc > 4 ? 0.30 : 0.36;
    for (size_t i = 0; i < nc; i++)
        t.width[i + 1] = (1.0 - t.width[0]) / (double)nc;
    const char *cells[CP_TABLE_MAX_COLS];
    cells[0] = "quantity";
    for (size_t i = 0; i < nc; i++) {
        cells[i + 1] = cp_model_col_heading(cols[i]);
        if (cols[i] == CP_COL_LIN_A && an->lin_a_implausible)
            cells[i + 1] = "linear A*";
        if (cols[i] == CP_COL_LIN_B && an->lin_b_implausible)
            cells[i + 1] = "linear B*";
    }
    if (cp_table_add(&t, CP_ROW_HEADER, cells) != CP_OK)
        b->st = cp_error_set(b->err, CP_ERR_NOMEM, "out of memory building a table");
    char vals[CP_TABLE_MAX_COLS][64];
    cp_output_units units = b->o->units;
    /* the experiment's Δt from a trace without the contact's end: the
     * pulse's duration, marked and explained under the table */
    int dt_is_pulse = an->measured && (an->measured_filled & 4) &&
                      !(an->measured->have_pair && an->measured->pair.ended);
    int footnote = 0;
    for (size_t rr = 0; rr < 2 * it->n_rows && !failed(b); rr++) {
        size_t r = rr / 2;
        int us_row = (int)(rr % 2);
        cp_qty uq;
        char ulabel[160];
        const cp_qty *q = it->rows[r];
        int has_us = us_qty(q, &uq, ulabel, sizeof ulabel);
        if (us_row && !(has_us && units == CP_UNITS_BOTH))
            continue; /* a second row only for both, where the units differ */
        if (!us_row && has_us && units == CP_UNITS_US)
            q = &uq;
        if (us_row)
            q = &uq;
        cells[0] = q->label;
        for (size_t i = 0; i < nc; i++) {
            double v;
            if (!cp_qty_value(an, cols[i], q, &v))
                snprintf(vals[i], sizeof vals[i], DASH);
            else if (cols[i] == CP_COL_EXPERIMENT)
                cp_qty_format_measured(q, v, an->input.g, vals[i], sizeof vals[i]);
            else
                cp_qty_format(q, v, an->input.g, vals[i], sizeof vals[i]);
            if (cols[i] == CP_COL_EXPERIMENT && dt_is_pulse && strcmp(q->key, "dt") == 0) {
                size_t l = strlen(vals[i]);
                snprintf(vals[i] + l, sizeof vals[i] - l, " †");
                footnote = 1;
            }
            cells[i + 1] = vals[i];
        }
        if (cp_table_add(&t, CP_ROW_BODY, cells) != CP_OK)
            b->st = cp_error_set(b->err, CP_ERR_NOMEM, "out of memory building a table");
    }
    put_table(b, &t);
    if (footnote)
        cp_layout_paragraph(&b->lay,
                            "† Measured Δt is the pulse's duration: from where the measured "
                            "acceleration rises through 5 % of its peak to where it falls back "
                            "through it. The models' Δt is the contact time, from first contact "
                            "until the contact force returns to zero. They are different "
                            "quantities: the contact's end is measured only with both cars "
                            "measured, or one against a barrier (experiment.struck.barrier).",
                            CP_FONT_ITALIC, TABLE_SIZE);
    for (int k = 0; k < 2; k++) {
        if (k == 0 ? an->have_lin_a : an->have_lin_b)
            continue;
        char msg[1200];
        curve_reason(msg, sizeof msg, k, "could not be found",
                     k == 0 ? an->lin_a_msg : an->lin_b_msg);
        cp_layout_paragraph(&b->lay, msg, CP_FONT_ITALIC, TABLE_SIZE);
    }
}

static void pct(char *buf, size_t n, double got, double want)
{
    if (want == 0 || !isfinite(got))
        snprintf(buf, n, "%s", "");
    else {
        char p[32];
        cp_field_number(100.0 * (got - want) / fabs(want), 1, p, sizeof p);
        snprintf(buf, n, "%s%s %%", (got - want) >= 0 && p[0] != '-' ? "+" : "", p);
    }
}

static void item_linear(builder *b, const cp_analysis *an)
{
    const cp_published *pub = &an->input.published;
    int paper = pub->lin_b_dt_nominal.set || pub->lin_b_e_nominal.set;
    char cap[300];
    snprintf(cap, sizeof cap, "Linear curves of scenario \"%s\".", an->input.name);
    table_caption(b, cap);
    cp_table t;
    cp_table_init(&t, paper ? 4 : 3, TABLE_SIZE);
    t.width[0] = 0.40;
    t.width[1] = t.width[2] = t.width[3] = paper ? 0.20 : 0.30;
    table_add(b, &t, CP_ROW_HEADER, "linear model F = c_L δ' + k_L δ (Eq 1)",
              an->lin_a_implausible ? "curve A*" : "curve A",
              an->lin_b_implausible ? "curve B*" : "curve B", paper ? "paper, curve B" : NULL);
    const cp_linear *L[2] = {an->have_lin_a ? &an->lin_a : NULL, an->have_lin_b ? &an->lin_b : NULL};
    char v[3][64];
    struct {
        const char *label;
        int which; /* 0 k kN/m, 1 c N s/m, 2 target dt, 3 target e, 4 nom dt, 5 nom e, 6 sim dt, 7 sim e */
    } rows[] = {
        {"stiffness k_L, kN/m", 0},         {"damping c_L, N·s/m", 1},
        {"target Δt, s", 2},                {"target e", 3},
        {"Eq 2 nominal Δt (half period), s", 4}, {"Eq 3 nominal e", 5},
        {"simulated Δt (F back to 0), s", 6}, {"simulated e", 7},
    };
    for (size_t r = 0; r < sizeof rows / sizeof rows[0]; r++) {
        for (int k = 0; k < 2; k++) {
            const cp_linear *l = L[k];
            if (!l) {
                snprintf(v[k], sizeof v[k], DASH);
                continue;
            }
            double x = 0;
            int dec = 4;
            switch (rows[r].which) {
            case 0: x = l->k / 1e3; dec = 3; break;
            case 1: x = l->c; dec = 1; break;
            case 2: x = l->dt_target; break;
            case 3: x = l->e_target; dec = 3; break;
            case 4: x = l->dt_nominal; break;
            case 5: x = l->e_nominal; dec = 3; break;
            case 6: x = l->run.dt; break;
            default: x = l->run.e; dec = 3; break;
            }
            cp_field_number(x, dec, v[k], sizeof v[k]);
        }
        snprintf(v[2], sizeof v[2], DASH);
        if (rows[r].which == 4 && pub->lin_b_dt_nominal.set)
            cp_field_number(pub->lin_b_dt_nominal.value, 3, v[2], sizeof v[2]);
        if (rows[r].which == 5 && pub->lin_b_e_nominal.set)
            cp_field_number(pub->lin_b_e_nominal.value, 3, v[2], sizeof v[2]);
        table_add(b, &t, CP_ROW_BODY, rows[r].label, v[0], v[1], paper ? v[2] : NULL);
    }
    put_table(b, &t);
}

/* ---- notes ------------------------------------------------------------------ */

static void note(builder *b, const char *text)
{
    char line[1400];
    snprintf(line, sizeof line, "• %s", text);
    cp_layout_paragraph(&b->lay, line, CP_FONT_REGULAR, BODY_SIZE);
}

static const char *vehicle_word(int v)
{
    return v == 1 ? "struck car" : v == 2 ? "striking car" : "";
}

/* One published value against the computed one, as numbers. */
static void compare(builder *b, const cp_published *pb, const char *key, const char *what,
                    const char *model, double got, cp_opt pub, const char *unit, int dec)
{
    if (!pub.set)
        return;
    char g[64], w[64], p[64], line[1200], why[CP_NOTES_MAX];
    cp_field_number(got, dec, g, sizeof g);
    /* the paper's value as printed: no digits it does not give */
    cp_qty as_printed = {"", "", CP_DIM_NONE, "", dec};
    cp_qty_format_measured(&as_printed, pub.value, 1.0, w, sizeof w);
    pct(p, sizeof p, got, pub.value);
    /* a difference within the paper's rounding (the computed value rounded
     * to the decimals the paper prints is the paper's) needs no explanation */
    const char *pt = strchr(w, '.');
    int pdec = pt ? (int)strlen(pt + 1) : 0;
    char wr[64];
    cp_field_number(got, pdec, wr, sizeof wr);
    int same = strcmp(wr, w) == 0;
    int has_why = cp_published_note(pb, key, why, sizeof why);
    snprintf(line, sizeof line, "%s (%s) %s%s%s against the paper's %s%s%s%s%s%s%s%s", what,
             model, g, unit[0] ? " " : "", unit, w, unit[0] ? " " : "", unit, p[0] ? " (" : "",
             p, p[0] ? ")" : "", has_why ? ": " : same ? "" : ": not explained",
             has_why ? why : "");
    note(b, line);
}

static void item_notes(builder *b, const cp_analysis *an)
{
    const cp_run *r = &an->nonlinear;
    char line[1024], t1[64];
    cp_layout_paragraph(&b->lay, "Events of the nonlinear run (t from first contact):",
                        CP_FONT_BOLD, BODY_SIZE);
    size_t shown = 0;
    for (size_t i = 0; i < r->n_events && i < CP_MAX_EVENTS; i++) {
        const cp_event *ev = &r->events[i];
        cp_field_number(ev->t, 4, t1, sizeof t1);
        if (ev->vehicle)
            snprintf(line, sizeof line, "t = %s s: the %s %s.", t1, vehicle_word(ev->vehicle),
                     cp_event_str(ev->kind));
        else
            snprintf(line, sizeof line, "t = %s s: %s.", t1, cp_event_str(ev->kind));
        note(b, line);
        shown++;
    }
    if (!shown)
        note(b, "no events recorded.");
    cp_field_number(r->dt, 4, t1, sizeof t1);
    const char *why = r->end_reason == CP_END_REST    ? "both vehicles came to rest in contact (e = 0 by definition)"
                      : r->end_reason == CP_END_CRUSH ? "the crush returned to zero"
                                                      : "the contact force returned to zero";
    snprintf(line, sizeof line, "Contact ended at Δt = %s s because %s.", t1, why);
    note(b, line);
    if (r->second_impact) {
        cp_field_number(r->t_second_impact, 4, t1, sizeof t1);
        snprintf(line, sizeof line,
                 "A second impact follows at t = %s s: the vehicles touch again after "
                 "separating. Results above cover the first contact only.",
                 t1);
        note(b, line);
    }
    const cp_momentum *m = &an->momentum;
    char mwhy[768];
    if (cp_momentum_explain(m, mwhy, sizeof mwhy)) {
        if (isfinite(m->e_effective) && fabs(m->e_effective - m->e) > 1e-9) {
            char t2[64];
            cp_field_number(m->e_effective, 3, t1, sizeof t1);
            cp_field_number(m->e, 3, t2, sizeof t2);
            snprintf(line, sizeof line,
                     "Impulse & momentum: %s Its e comes out as %s, not the %s it was given.",
                     mwhy, t1, t2);
        } else {
            snprintf(line, sizeof line, "Impulse & momentum: %s", mwhy);
        }
        note(b, line);
    }
    for (int k = 0; k < 2; k++) {
        if (k == 0 ? an->have_lin_a : an->have_lin_b)
            continue;
        curve_reason(line, sizeof line, k, "not found", k == 0 ? an->lin_a_msg : an->lin_b_msg);
        note(b, line);
    }
    if (an->n_warnings) {
        cp_layout_gap(&b->lay, 4);
        cp_layout_paragraph(&b->lay, "Warnings:", CP_FONT_BOLD, BODY_SIZE);
        for (size_t i = 0; i < an->n_warnings; i++)
            note(b, an->warnings[i]);
    }
    if (an->input.overridden[0]) {
        snprintf(line, sizeof line,
                 "Inputs overridden on the command line for this scenario: %s (values on the "
                 "title page). Its title and the case file's notes were written for the file's "
                 "inputs.",
                 an->input.overridden);
        note(b, line);
    }
    if (an->measured) {
        /* where the experiment column's values come from */
        cp_layout_gap(&b->lay, 4);
        cp_layout_paragraph(&b->lay, "Measured test:", CP_FONT_BOLD, BODY_SIZE);
        note(b, an->measured->note);
        unsigned f = an->measured_filled;
        const cp_measured *mt = an->measured;
        int contact = mt->have_pair && mt->pair.ended;
        if (f) {
            snprintf(line, sizeof line,
                     "The experiment column's %s%s%s%s%s%s%s come from these pulses%s.",
                     f & 1 ? "Δv₁" : "", (f & 1) && (f & 14) ? ", " : "", f & 2 ? "Δv₂" : "",
                     (f & 2) && (f & 12) ? ", " : "", f & 4 ? "Δt" : "",
                     (f & 4) && (f & 8) ? ", " : "", f & 8 ? "e" : "",
                     contact && mt->pair.barrier
                         ? " (at the end of contact: the car stopped closing on the barrier "
                           "and its measured force returned to zero)"
                     : contact
                         ? " (at the end of contact: the vehicles stopped closing and the "
                           "measured force returned to zero)"
                         : " (Δt from the start to the end of the pulse, where it crosses 5 % "
                           "of its peak: not the models' contact time, see the note under "
                           "the results table)");
            note(b, line);
        }
        snprintf(line, sizeof line,
                 "The experiment column's peak accelerations (and their times), Δv peaks and "
                 "average accelerations come from the filtered pulses by the models' "
                 "definitions: Δv peak is the largest speed change from first contact to %s; "
                 "the average to Δv peak is that speed change over its time; %s.",
                 contact ? "the measured end of contact" : "the end of the pulse",
                 contact ? "the average over the contact is Δv/Δt"
                         : "the average over the contact needs the contact's measured end, so "
                           "it is not given");
        note(b, line);
        if (an->trace_fit) {
            const cp_tracefit *tf = an->trace_fit;
            char k1[64], k2[64], c1[64], c2[64], r1[64], d1[64], e1[64], w1[64], ex[256] = "";
            cp_field_number(tf->value[CP_TF_K] / 1e3, 2, k1, sizeof k1);
            cp_field_number(tf->stderr_[CP_TF_K] / 1e3, 2, k2, sizeof k2);
            cp_field_number(tf->value[CP_TF_CD] / 1e3, 2, c1, sizeof c1);
            cp_field_number(tf->stderr_[CP_TF_CD] / 1e3, 2, c2, sizeof c2);
            cp_field_number(tf->residual_rms_g, 3, r1, sizeof r1);
            cp_field_number(tf->dt, 4, d1, sizeof d1);
            cp_field_number(tf->e, 3, e1, sizeof e1);
            cp_field_number(tf->t_window, 3, w1, sizeof w1);
            for (int i = CP_TF_A; i < CP_TF_NPARAM; i++)
                if (tf->free & (1u << i)) {
                    char v1[64], v2[64];
                    cp_field_number(tf->value[i], 3, v1, sizeof v1);
                    cp_field_number(tf->stderr_[i], 3, v2, sizeof v2);
                    size_t l = strlen(ex);
                    snprintf(ex + l, sizeof ex - l, ", %s = %s ± %s", cp_tracefit_param_name(i),
                             v1, v2);
                }
            int si_units = !(tf->free & ((1u << CP_TF_A) | (1u << CP_TF_B) | (1u << CP_TF_C))) &&
                           an->input.contact.a == 1.0 && an->input.contact.b == 1.0 &&
                           an->input.contact.c == 1.0;
            snprintf(line, sizeof line,
                     "Contact law fitted to the measured %s acceleration (least squares over "
                     "%zu samples, 0 to %s s): k = %s ± %s %s, c′d = %s ± %s %s%s (± one "
                     "standard error of this fit); residual RMS %s g; the fitted model gives "
                     "Δt = %s s and e = %s. The simulations in this report use the case's own "
                     "k and c′d.",
                     tf->vehicle == 1 ? "struck car's" : tf->vehicle == 2 ? "striking car's"
                                                                          : "cars'",
                     tf->n_residuals, w1, k1, k2, si_units ? "kN/m" : "(thousands, SI)", c1, c2,
                     si_units ? "kN·s/m²" : "(thousands, SI)", ex, r1, d1, e1);
            note(b, line);
            /* the judgement, where the fitted law is shown */
            if (!tf->poor) {
                char q1[32];
                cp_field_number(100.0 * tf->rms_rel, 1, q1, sizeof q1);
                snprintf(line, sizeof line,
                         "The fitted model reproduces this test within crashpulse's limits "
                         "(README \"Fitting the model to a measured pulse\"): its residual is "
                         "%s %% of the measured peak, and its peak, pulse duration and speed "
                         "change are within the limits of the test's%s.",
                         q1, isfinite(tf->e_test) ? ", as are its contact duration and e" : "");
                note(b, line);
            }
            for (size_t w = 0; w < tf->n_warnings; w++)
                note(b, tf->warnings[w]);
        } else if (an->trace_fit_msg[0]) {
            snprintf(line, sizeof line,
                     "The contact law could not be fitted to the measured pulse: %s",
                     plain_reason(an->trace_fit_msg));
            note(b, line);
        }
        if (an->measured->have_pair && !an->measured->pair.barrier) {
            char t2[64], t3[64];
            cp_field_number(an->measured->pair.balance, 0, t1, sizeof t1);
            cp_field_number(100.0 * an->measured->pair.balance_rel, 1, t2, sizeof t2);
            cp_field_number(an->measured->pair.impulse, 0, t3, sizeof t3);
            snprintf(line, sizeof line,
                     "Momentum balance of the measured speed changes: m₁Δv₁ + m₂Δv₂ = %s N·s, "
                     "%s %% of the impulse m₁Δv₁ = %s N·s (0 for consistent data without "
                     "braking).",
                     t1, t2, t3);
            note(b, line);
        }
    }
    if (an->input.notes[0]) {
        cp_layout_gap(&b->lay, 4);
        cp_layout_paragraph(&b->lay, "Notes of the case file:", CP_FONT_BOLD, BODY_SIZE);
        cp_layout_paragraph(&b->lay, an->input.notes, CP_FONT_REGULAR, BODY_SIZE);
    }

    const cp_published *p = &an->input.published;
    int any = p->dt.set || p->e.set || p->dv1.set || p->dv2.set || p->pf.set || p->impulse.set ||
              p->peak_accel1_g.set || p->peak_accel2_g.set || p->mom_dt.set || p->mom_e.set ||
              p->mom_dv1.set || p->mom_dv2.set || p->mom_pf.set || p->lin_b_dt_nominal.set ||
              p->lin_b_e_nominal.set;
    if (!any)
        return;
    cp_layout_gap(&b->lay, 4);
    cp_layout_paragraph(&b->lay, "Differences from the values the paper publishes:",
                        CP_FONT_BOLD, BODY_SIZE);
    double g = an->input.g;
    compare(b, p, "dt", "Δt", "nonlinear", r->dt, p->dt, "s", 4);
    compare(b, p, "e", "e", "nonlinear", r->e, p->e, "", 3);
    compare(b, p, "dv1", "Δv₁", "nonlinear", r->dv1, p->dv1, "m/s", 3);
    compare(b, p, "dv2", "Δv₂", "nonlinear", r->dv2, p->dv2, "m/s", 3);
    compare(b, p, "pf", "P_f", "nonlinear", r->pf1 + r->pf2, p->pf, "N·s", 0);
    compare(b, p, "impulse", "P", "nonlinear", r->impulse, p->impulse, "N·s", 0);
    compare(b, p, "peak_accel1", "peak acceleration, struck", "nonlinear", r->peak_accel1 / g, p->peak_accel1_g,
            "g", 3);
    compare(b, p, "peak_accel2", "peak acceleration, striking", "nonlinear", r->peak_accel2 / g,
            p->peak_accel2_g, "g", 3);
    compare(b, p, "momentum_dt", "Δt", "impulse & momentum", m->dt, p->mom_dt, "s", 4);
    compare(b, p, "momentum_e", "e", "impulse & momentum", m->e_effective, p->mom_e, "", 3);
    compare(b, p, "momentum_dv1", "Δv₁", "impulse & momentum", m->dv1, p->mom_dv1, "m/s", 3);
    compare(b, p, "momentum_dv2", "Δv₂", "impulse & momentum", m->dv2, p->mom_dv2, "m/s", 3);
    compare(b, p, "momentum_pf", "P_f", "impulse & momentum", m->pf1 + m->pf2, p->mom_pf, "N·s", 0);
    if (an->have_lin_b) {
        compare(b, p, "linear_b_dt_nominal", "Eq 2 nominal Δt", "linear B", an->lin_b.dt_nominal, p->lin_b_dt_nominal,
                "s", 3);
        compare(b, p, "linear_b_e_nominal", "Eq 3 nominal e", "linear B", an->lin_b.e_nominal, p->lin_b_e_nominal, "",
                3);
    }
}

/* ---- summary ------------------------------------------------------------------ */

static void item_summary(builder *b, const cp_tmpl_item *it)
{
    size_t nc = it->n_rows < CP_TABLE_MAX_COLS - 1 ? it->n_rows : CP_TABLE_MAX_COLS - 1;
    table_caption(b, "Every scenario of this report, nonlinear simulation; Δv₁ peak is the "
                     "struck car's largest speed change during contact.");
    cp_table t;
    cp_table_init(&t, nc + 1, TABLE_SIZE);
    t.width[0] = 0.34;
    for (size_t i = 0; i < nc; i++)
        t.width[i + 1] = 0.66 / (double)nc;
    const char *cells[CP_TABLE_MAX_COLS];
    cells[0] = "scenario (nonlinear simulation)";
    /* US units in the summary for us and both (one row per scenario) */
    cp_qty uq[CP_TABLE_MAX_COLS];
    char ulab[CP_TABLE_MAX_COLS][160];
    const cp_qty *rowq[CP_TABLE_MAX_COLS];
    for (size_t i = 0; i < nc; i++) {
        rowq[i] = it->rows[i];
        if (b->o->units != CP_UNITS_SI && us_qty(it->rows[i], &uq[i], ulab[i], sizeof ulab[i]))
            rowq[i] = &uq[i];
        cells[i + 1] = rowq[i]->label;
    }
    if (cp_table_add(&t, CP_ROW_HEADER, cells) != CP_OK)
        b->st = cp_error_set(b->err, CP_ERR_NOMEM, "out of memory building a table");
    char vals[CP_TABLE_MAX_COLS][64];
    for (size_t s = 0; s < b->n && !failed(b); s++) {
        const cp_analysis *an = b->a[s];
        char name[CP_TITLE_MAX + 64];
        snprintf(name, sizeof name, "%s%s", an->input.title[0] ? an->input.title : an->input.name,
                 an->input.overridden[0] ? " (overridden)" : "");
        cells[0] = name;
        for (size_t i = 0; i < nc; i++) {
            double v;
            if (cp_qty_value(an, CP_COL_NONLINEAR, it->rows[i], &v))
                cp_qty_format(rowq[i], v, an->input.g, vals[i], sizeof vals[i]);
            else
                snprintf(vals[i], sizeof vals[i], DASH);
            cells[i + 1] = vals[i];
        }
        if (cp_table_add(&t, CP_ROW_BODY, cells) != CP_OK)
            b->st = cp_error_set(b->err, CP_ERR_NOMEM, "out of memory building a table");
    }
    put_table(b, &t);
}

static void item_signature(builder *b)
{
    cp_layout_gap(&b->lay, 18);
    double y = cp_layout_block(&b->lay, 46);
    cp_canvas *cv = b->lay.cv;
    double W = cp_layout_width(&b->lay), x = b->lay.left;
    cp_canvas_set_color(cv, (cp_color){0, 0, 0, 1});
    cp_canvas_set_line_width(cv, 0.5);
    cp_canvas_set_dash(cv, NULL, 0, 0);
    cp_canvas_move_to(cv, x, y + 26);
    cp_canvas_line_to(cv, x + W * 0.55, y + 26);
    cp_canvas_move_to(cv, x + W * 0.65, y + 26);
    cp_canvas_line_to(cv, x + W, y + 26);
    cp_canvas_stroke(cv);
    char who[800];
    snprintf(who, sizeof who, "%s, %s", b->analyst, b->firm);
    cp_canvas_text(cv, x, y + 37, who, CP_FONT_REGULAR, 8.5, 0);
    cp_canvas_text(cv, x + W * 0.65, y + 37, "Date", CP_FONT_REGULAR, 8.5, 0);
}

/* ---- figures -------------------------------------------------------------------- */

static void keep_figure(builder *b, cp_figure *fig, const char *name, double w, double h)
{
    kept_figure *nk = cp_grow(b->kept, &b->cap_kept, b->n_kept + 1, sizeof *nk);
    if (!nk) {
        cp_figure_free(fig);
        b->st = cp_error_set(b->err, CP_ERR_NOMEM, "out of memory keeping figures");
        return;
    }
    b->kept = nk;
    kept_figure *k = &b->kept[b->n_kept++];
    k->fig = fig;
    snprintf(k->name, sizeof k->name, "%s", name);
    k->w = w;
    k->h = h;
}

static const cp_figure_kind tfig_kinds[CP_TFIG_COUNT] = {
    CP_FIGURE_FORCE,      CP_FIGURE_ACCEL,   CP_FIGURE_VELOCITY,
    CP_FIGURE_CRUSH,      CP_FIGURE_HYSTERESIS, CP_FIGURE_SUMMARY,
    CP_FIGURE_STRUCK_ACCEL_OVERLAY};

/* Axes limits shared by the parts of a split figure (part_limits). */
#define PART_MAX_PANELS 4
typedef struct part_lim {
    double xlo, xhi;
    size_t n_panels;
    double ylo[PART_MAX_PANELS], yhi[PART_MAX_PANELS];
} part_lim;

/* One figure of analyses set[0..n-1] at the layout's position; part > 0
 * numbers the parts of a figure split across several (of parts), drawn
 * with the limits lim that all parts share (NULL: its own). */
static void one_figure(builder *b, const cp_tmpl_item *it, int per_scenario,
                       const cp_analysis *const *set, size_t n, size_t part, size_t parts,
                       size_t first, const part_lim *lim)
{
    const cp_figure_kind *kinds = tfig_kinds;
    int across = it->figure == CP_TFIG_SUMMARY || it->figure == CP_TFIG_OVERLAY;
    char caption[2048] = "", prefix[64];
    if (it->text)
        expand(b, it->text, caption, sizeof caption);
    if (parts > 1) {
        size_t k = strlen(caption);
        snprintf(caption + k, sizeof caption - k, "%sPart %zu of %zu: scenarios %zu to %zu of %zu.",
                 k ? " " : "", part, parts, first + 1, first + n, b->n);
    }
    snprintf(prefix, sizeof prefix, "Figure %d. ", ++b->n_figure);
    cp_figure_opts fo;
    cp_figure_opts_default(&fo);
    fo.us_units = b->t->us_units;
    fo.overlay_linear = it->figure == CP_TFIG_FORCE;
    fo.caption = caption[0] ? caption : NULL;
    fo.caption_prefix = prefix;
    if (lim) {
        fo.have_xlim = 1;
        fo.xlim[0] = lim->xlo;
        fo.xlim[1] = lim->xhi;
    }
    cp_style st;
    if (b->o->style) {
        st = *b->o->style;
        st.caption = 1;     /* "Figure N." is the report's reference */
        st.transparent = 0; /* on a white page */
        fo.style = &st;
    }
    cp_figure *fig = NULL;
    cp_error ferr;
    if (cp_figure_build(kinds[it->figure], set, n, &fo, &fig, &ferr) != CP_OK) {
        b->st = cp_error_set(b->err, ferr.status, "%s:%d: figure %s: %s", b->t->path, it->line,
                             cp_tmpl_figure_name(it->figure), ferr.msg);
        return;
    }
    for (size_t i = 0; lim && i < lim->n_panels && i < cp_figure_panel_count(fig); i++)
        if (cp_panel_set_ylim(cp_figure_panel(fig, i), lim->ylo[i], lim->yhi[i], &ferr) !=
            CP_OK) {
            b->st = cp_error_set(b->err, ferr.status, "figure %s: %s",
                                 cp_tmpl_figure_name(it->figure), ferr.msg);
            cp_figure_free(fig);
            return;
        }
    double W = cp_layout_width(&b->lay);
    double H = it->height > 0 ? it->height : W * 0.62;
    double y = cp_layout_block(&b->lay, H);
    if (cp_figure_render(fig, b->lay.cv, b->lay.left, y, W, H, &ferr) != CP_OK) {
        b->st = cp_error_set(b->err, ferr.status, "%s:%d: figure %s: %s", b->t->path, it->line,
                             cp_tmpl_figure_name(it->figure), ferr.msg);
        cp_figure_free(fig);
        return;
    }
    cp_layout_gap(&b->lay, 8);
    if (!b->keep_figures) {
        cp_figure_free(fig);
        return;
    }
    char name[160];
    if (across && parts > 1)
        snprintf(name, sizeof name, "all-%s-%zu", cp_tmpl_figure_name(it->figure), part);
    else if (across || !per_scenario)
        snprintf(name, sizeof name, "%s-%s", across ? "all" : b->a[b->scenario]->input.name,
                 cp_tmpl_figure_name(it->figure));
    else
        snprintf(name, sizeof name, "%s-%s", b->a[b->scenario]->input.name,
                 cp_tmpl_figure_name(it->figure));
    /* the same figure twice (two templates lines) is exported once */
    for (size_t i = 0; i < b->n_kept; i++)
        if (strcmp(b->kept[i].name, name) == 0) {
            cp_figure_free(fig);
            return;
        }
    keep_figure(b, fig, name, W, H);
}

/* The limits all parts of a split figure share, so that they can be read
 * side by side: those one figure of all their data would have. The time
 * axis is the longest of the parts'; each panel's y limits are the
 * automatic limits of every part's data within it. Each part is built
 * (not drawn) twice for this, one at a time. */
static int part_limits(builder *b, const cp_tmpl_item *it, size_t per, size_t parts,
                       part_lim *lim)
{
    double dmin[PART_MAX_PANELS], dmax[PART_MAX_PANELS];
    memset(lim, 0, sizeof *lim);
    lim->xlo = HUGE_VAL;
    lim->xhi = -HUGE_VAL;
    for (size_t i = 0; i < PART_MAX_PANELS; i++) {
        dmin[i] = HUGE_VAL;
        dmax[i] = -HUGE_VAL;
    }
    for (int pass = 0; pass < 2; pass++)
        for (size_t k = 0; k < parts; k++) {
            size_t first = k * per, n = b->n - first < per ? b->n - first : per;
            cp_figure_opts fo;
            cp_figure_opts_default(&fo);
            fo.us_units = b->t->us_units;
            if (pass == 1) {
                fo.have_xlim = 1;
                fo.xlim[0] = lim->xlo;
                fo.xlim[1] = lim->xhi;
            }
            cp_figure *fig = NULL;
            cp_error ferr;
            if (cp_figure_build(tfig_kinds[it->figure], &b->a[first], n, &fo, &fig, &ferr) !=
                CP_OK) {
                b->st = cp_error_set(b->err, ferr.status, "%s:%d: figure %s: %s", b->t->path,
                                     it->line, cp_tmpl_figure_name(it->figure), ferr.msg);
                return 0;
            }
            size_t np = cp_figure_panel_count(fig);
            if (np > PART_MAX_PANELS)
                np = PART_MAX_PANELS;
            lim->n_panels = np;
            if (pass == 0) {
                double lo, hi;
                cp_panel_x_limits(cp_figure_panel(fig, 0), &lo, &hi);
                lim->xlo = fmin(lim->xlo, lo);
                lim->xhi = fmax(lim->xhi, hi);
            } else {
                for (size_t i = 0; i < np; i++) {
                    double lo, hi;
                    if (cp_panel_y_data_range(cp_figure_panel(fig, i), lim->xlo, lim->xhi, &lo,
                                              &hi)) {
                        dmin[i] = fmin(dmin[i], lo);
                        dmax[i] = fmax(dmax[i], hi);
                    }
                }
                if (k + 1 == parts)
                    for (size_t i = 0; i < np; i++)
                        cp_panel_y_auto_limits(cp_figure_panel(fig, i), dmin[i], dmax[i],
                                               &lim->ylo[i], &lim->yhi[i]);
            }
            cp_figure_free(fig);
        }
    return 1;
}

/* A figure across scenarios takes at most CP_FIGURE_MAX_ANALYSES: more are
 * split evenly into as many figures as needed, each saying which it shows,
 * all with the same axes limits. */
static void item_figure(builder *b, const cp_tmpl_item *it, int per_scenario)
{
    int across = it->figure == CP_TFIG_SUMMARY || it->figure == CP_TFIG_OVERLAY;
    if (!across) {
        one_figure(b, it, per_scenario, &b->a[b->scenario], 1, 1, 1, b->scenario, NULL);
        return;
    }
    size_t parts = (b->n + CP_FIGURE_MAX_ANALYSES - 1) / CP_FIGURE_MAX_ANALYSES;
    size_t per = (b->n + parts - 1) / parts;
    part_lim lim;
    if (parts > 1 && !part_limits(b, it, per, parts, &lim))
        return;
    for (size_t k = 0; k < parts && !failed(b); k++) {
        size_t first = k * per, n = b->n - first < per ? b->n - first : per;
        one_figure(b, it, per_scenario, &b->a[first], n, k + 1, parts, first,
                   parts > 1 ? &lim : NULL);
    }
}

/* ---- assumptions and references -------------------------------------------- */

static void item_assumptions(builder *b)
{
    int braked = 0, fast = 0, lin_b = 0, creep = 0;
    double vmax = 0.0;
    for (size_t i = 0; i < b->n; i++) {
        const cp_case *c = &b->a[i]->input;
        double vc = c->striking.speed - c->struck.speed;
        braked |= c->struck.brake > 0.0 || c->striking.brake > 0.0;
        fast |= vc > CP_CALIBRATED_SPEED;
        vmax = fmax(vmax, vc);
        lin_b |= b->a[i]->have_lin_b;
        for (size_t k = 0; k < b->a[i]->nonlinear.n_events; k++)
            creep |= b->a[i]->nonlinear.events[k].kind == CP_EV_CREEP_STOP;
    }
    note(b, "The impact is one-dimensional and collinear: both vehicles move along one line, "
            "with no rotation, pitch or lateral motion, and each vehicle is a single rigid mass "
            "(no suspension, seat or occupant).");
    note(b, "The bumpers' contact force is the nonlinear law of the paper (Eq 6, 7); its "
            "coefficients k and c'_d and exponents a, b, c, d are inputs of the case, not "
            "measured for these vehicles unless the case says so.");
    note(b, braked ? "Braking is Coulomb tire drag (Eq 4, 5): a force f m g against the motion "
                     "while a vehicle slides, static friction up to the same limit while it is "
                     "held at rest; the coefficient does not change with speed."
                   : "No vehicle is braked: the tires exert no force during the impact.");
    char line[600];
    snprintf(line, sizeof line,
             "The model's coefficients come from tests at closing speeds of 0 to %.1f m/s "
             "(15 ft/s; paper Fig 3). %s",
             CP_CALIBRATED_SPEED,
             fast ? "At least one scenario is faster: its results are an extrapolation."
                  : "Every scenario of this report lies within that range.");
    note(b, line);
    (void)vmax;
    note(b, "Linear curve A takes k_L and c_L from the closed-form half period and restitution "
            "of a free oscillator (Eq 2, 3); curve B is the linear law whose simulated pulse, "
            "which ends when the force returns to zero, has the target duration and "
            "restitution. Neither is a description of the vehicles; they show what a linear "
            "spring-damper would imply.");
    if (lin_b || braked)
        note(b, "Impulse and momentum treats the impact as instantaneous with the given duration "
                "and restitution; tire friction acts over that duration at its sliding value.");
    if (creep)
        note(b, "Where a braked vehicle is pushed at its friction limit, the run ends the "
                "contact once it creeps slower than sim.rest_speed; the duration depends on "
                "that setting.");
    int mc = 0;
    for (size_t i = 0; b->o->mc && i < b->n; i++)
        mc |= b->o->mc[i].spec.n > 0;
    if (mc)
        note(b, "Results are those of the numerical model at the stated tolerances. Where a "
                "scenario gives distributions for uncertain inputs, its uncertainty section "
                "propagates them by Monte Carlo sampling, each sample a complete nonlinear run; "
                "every other result is for the inputs as given, without their uncertainty.");
    else
        note(b, "Results are those of the numerical model at the stated tolerances; the "
                "uncertainty of the inputs is not propagated in this report.");
}

static void item_references(builder *b)
{
    note(b, "R. M. Brach, \"Modeling of Low-Speed, Front-to-Rear Vehicle Impacts\", SAE "
            "Technical Paper 2003-01-0491, SAE International, 2003.");
    /* each source a case cites, once */
    for (size_t i = 0; i < b->n; i++) {
        const char *refs = b->a[i]->input.references;
        for (const char *l = refs; *l;) {
            const char *end = strchr(l, '\n');
            size_t len = end ? (size_t)(end - l) : strlen(l);
            int dup = 0;
            for (size_t j = 0; j < i && !dup; j++)
                if (strcmp(b->a[j]->input.references, refs) == 0)
                    dup = 1;
            if (len > 0 && !dup) {
                char line[CP_NOTES_MAX];
                snprintf(line, sizeof line, "%.*s", (int)len, l);
                note(b, line);
            }
            l += len + (end ? 1 : 0);
        }
    }
}

/* ---- uncertainty (Monte Carlo) ---------------------------------------------------- */

/* Three significant digits. */
static char *sig3(char *buf, size_t n, double v)
{
    if (!isfinite(v)) {
        snprintf(buf, n, DASH);
        return buf;
    }
    double a = fabs(v);
    int dec = a == 0.0 ? 2 : 2 - (int)floor(log10(a));
    return plain(buf, n, v, dec < 0 ? 0 : dec > 8 ? 8 : dec);
}

static void mc_figure(builder *b, const cp_mc_result *r, cp_mc_figure_kind kind, int o)
{
    char prefix[64];
    snprintf(prefix, sizeof prefix, "Figure %d. ", b->n_figure + 1);
    cp_figure *fig = NULL;
    cp_error ferr;
    cp_status st = cp_mc_figure_build(kind, r, o, prefix, &fig, &ferr);
    if (st == CP_ERR_INPUT) { /* nothing to draw: say why in words */
        char line[1200];
        snprintf(line, sizeof line, "No %s figure: %s.", cp_mc_figure_kind_name(kind), ferr.msg);
        note(b, line);
        return;
    }
    if (st != CP_OK) {
        b->st = cp_error_set(b->err, st, "uncertainty figure: %s", ferr.msg);
        return;
    }
    b->n_figure++;
    double W = cp_layout_width(&b->lay), H = W * 0.62;
    double y = cp_layout_block(&b->lay, H);
    if (cp_figure_render(fig, b->lay.cv, b->lay.left, y, W, H, &ferr) != CP_OK) {
        b->st = cp_error_set(b->err, ferr.status, "uncertainty figure: %s", ferr.msg);
        cp_figure_free(fig);
        return;
    }
    cp_layout_gap(&b->lay, 8);
    if (!b->keep_figures) {
        cp_figure_free(fig);
        return;
    }
    char name[160];
    snprintf(name, sizeof name, "%s-mc-%s-%s", r->name, cp_mc_figure_kind_name(kind),
             cp_mc_out_name(o));
    keep_figure(b, fig, name, W, H);
}

/* "0.99 ± 0.07": an index and the half-width of its 95 % interval */
static const char *mc_index_cell(char *buf, size_t n, double v, double se)
{
    char x[48], h[48];
    if (!isfinite(v))
        return DASH;
    plain(x, sizeof x, fabs(v) < 0.0005 ? 0.0 : v, 3);
    if (!isfinite(se)) {
        snprintf(buf, n, "%s", x);
        return buf;
    }
    snprintf(buf, n, "%s ± %s", x, plain(h, sizeof h, 1.96 * se, 3));
    return buf;
}

/* The Sobol indices (--sobol) with their 95 % intervals: first and total
 * order of each input for the key results. */
static void mc_sobol_tables(builder *b, const cp_mc_result *r)
{
    const cp_mc_summary *s = r->summary;
    static const int cols[4] = {CP_MC_DV1_PEAK, CP_MC_PEAK_ACCEL1, CP_MC_DT, CP_MC_E};
    char cap[600];
    for (int kind = 0; kind < 2 && !failed(b); kind++) {
        if (kind == 0)
            snprintf(cap, sizeof cap,
                     "First-order Sobol indices of scenario \"%s\": the share of each "
                     "result's variance due to the input alone, with the half-width of its 95 %% "
                     "confidence interval (Saltelli 2010 estimator with the results centred by "
                     "their mean, standard errors by the delta method; %zu samples of %zu runs "
                     "each). Not clamped to [0, 1]: a value outside it is sampling error.",
                     r->name, s->sobol_n, r->spec.n + 2);
        else
            snprintf(cap, sizeof cap,
                     "Total-order Sobol indices of scenario \"%s\": the share due to the input "
                     "with all its interactions (Jansen estimator), with the half-width of its "
                     "95 %% confidence interval.",
                     r->name);
        table_caption(b, cap);
        cp_table t;
        cp_table_init(&t, 5, TABLE_SIZE);
        t.width[0] = 0.24;
        for (int k = 1; k < 5; k++)
            t.width[k] = 0.19;
        {
            const char *h[5] = {"Input", "Δv₁ peak", "peak accel., struck", "Δt", "e"};
            if (cp_table_add(&t, CP_ROW_HEADER, h) != CP_OK)
                b->st = cp_error_set(b->err, CP_ERR_NOMEM, "out of memory building a table");
        }
        for (size_t i = 0; i < r->spec.n && !failed(b); i++) {
            char v[4][96];
            const char *row[5] = {cp_unc_key_name(r->spec.in[i].key)};
            for (int k = 0; k < 4; k++)
                row[k + 1] = kind == 0 ? mc_index_cell(v[k], sizeof v[k], s->sobol[i][cols[k]],
                                                       s->sobol_se[i][cols[k]])
                                       : mc_index_cell(v[k], sizeof v[k],
                                                       s->sobol_total[i][cols[k]],
                                                       s->sobol_total_se[i][cols[k]]);
            if (cp_table_add(&t, CP_ROW_BODY, row) != CP_OK)
                b->st = cp_error_set(b->err, CP_ERR_NOMEM, "out of memory building a table");
        }
        put_table(b, &t);
        cp_layout_gap(&b->lay, 8);
    }
}

static void item_uncertainty(builder *b)
{
    if (!b->o->mc || b->o->mc[b->scenario].spec.n == 0)
        return; /* this scenario has no uncertain inputs */
    const cp_mc_result *r = &b->o->mc[b->scenario];
    const cp_mc_summary *s = r->summary;
    if (!s) {
        b->st = cp_error_set(b->err, CP_ERR_INTERNAL, "uncertainty: result not summarised");
        return;
    }
    /* the heading is the item's own: a scenario without distributions has neither */
    cp_layout_heading(&b->lay, "Uncertainty of the inputs (Monte Carlo)", 2, b->heading_id);
    char text[2400], fails[900] = "";
    size_t nf = s->total - s->n_ok;
    if (nf == 0) {
        snprintf(fails, sizeof fails, "Every sample ran to the end of its contact.");
    } else {
        int o = snprintf(fails, sizeof fails,
                         "%zu of the %zu samples failed and are left out of every statistic:",
                         nf, s->total);
        for (int k = 1, first = 1; k < CP_MC_FAIL_COUNT && o > 0 && (size_t)o < sizeof fails; k++)
            if (s->failed[k]) {
                o += snprintf(fails + o, sizeof fails - (size_t)o, "%s %zu with %s", first ? "" : ";",
                              s->failed[k], cp_mc_fail_text(k));
                first = 0;
            }
        if (o > 0 && (size_t)o < sizeof fails - 2)
            snprintf(fails + o, sizeof fails - (size_t)o, ".");
    }
    snprintf(text, sizeof text,
             "The inputs of Table %d are uncertain. %ld samples were drawn from their "
             "distributions (random streams seeded with %llu, so that the run can be repeated "
             "exactly%s%s), and each was run as a nonlinear collision to the end of its "
             "contact%s, then followed on only as far as needed to tell whether the bumpers "
             "met again. %s The "
             "percentiles of Table %d are exact order statistics of the successful samples, "
             "interpolated linearly between neighbouring ranks; Table %d ranks the inputs by "
             "their Spearman rank correlation with the results.",
             b->n_table + 1, r->spec.samples, (unsigned long long)r->spec.seed,
             b->o->mc_note ? "; set on the command line: " : "",
             b->o->mc_note ? b->o->mc_note : "", r->spec.target_mode
                 ? " after fitting k and c'_d to the sample's drawn contact duration and "
                   "restitution (without braking, as the tests behind those values were)"
                 : "",
             fails, b->n_table + 2, b->n_table + 3);
    cp_layout_paragraph(&b->lay, text, CP_FONT_REGULAR, BODY_SIZE);
    /* how the samples' collisions ended: second impacts, and cars held at
     * rest in contact, whose dt and e are of another kind */
    {
        char end[1200];
        if (s->n_ok) {
            cp_layout_gap(&b->lay, 2);
            note(b, cp_mc_ending_text(s, CP_MC_TEXT_SECOND, r->t_end, end, sizeof end));
            if (*cp_mc_ending_text(s, CP_MC_TEXT_REST, r->t_end, end, sizeof end))
                note(b, end);
        }
    }
    cp_layout_gap(&b->lay, 4);

    char cap[300], a[48], m[48], z[48];
    snprintf(cap, sizeof cap, "Uncertain inputs of scenario \"%s\".", r->name);
    table_caption(b, cap);
    cp_table t;
    cp_table_init(&t, 5, TABLE_SIZE);
    t.width[0] = 0.17;
    t.width[1] = 0.38;
    t.width[2] = t.width[3] = t.width[4] = 0.15;
    t.align[1] = CP_ALIGN_LEFT;
    {
        const char *h[5] = {"Input", "Distribution (as given)", "5th pct.", "median", "95th pct."};
        if (!failed(b) && cp_table_add(&t, CP_ROW_HEADER, h) != CP_OK)
            b->st = cp_error_set(b->err, CP_ERR_NOMEM, "out of memory building a table");
    }
    for (size_t i = 0; i < r->spec.n && !failed(b); i++) {
        /* in the units of the rest of the report (kN/m, kN·s/m²), unit in
         * each cell */
        char unit[48], num[3][48];
        double lo_v = cp_mc_input_shown(r, i, r->tornado.in_lo[i], unit, sizeof unit);
        double md_v = cp_mc_input_shown(r, i, r->tornado.in_base[i], unit, sizeof unit);
        double hi_v = cp_mc_input_shown(r, i, r->tornado.in_hi[i], unit, sizeof unit);
        sig3(num[0], sizeof num[0], lo_v);
        sig3(num[1], sizeof num[1], md_v);
        sig3(num[2], sizeof num[2], hi_v);
        snprintf(a, sizeof a, "%s%s%s", num[0], unit[0] ? " " : "", unit);
        snprintf(m, sizeof m, "%s%s%s", num[1], unit[0] ? " " : "", unit);
        snprintf(z, sizeof z, "%s%s%s", num[2], unit[0] ? " " : "", unit);
        const char *row[5] = {cp_unc_key_name(r->spec.in[i].key), r->spec.in[i].text, a, m, z};
        if (cp_table_add(&t, CP_ROW_BODY, row) != CP_OK)
            b->st = cp_error_set(b->err, CP_ERR_NOMEM, "out of memory building a table");
    }
    put_table(b, &t);
    cp_layout_gap(&b->lay, 6);

    static const struct {
        int o;
        const char *label;
        double scale; /* 0: in g */
    } rows[] = {
        {CP_MC_DV1_PEAK, "Δv₁ peak, struck car (m/s)", 1.0},
        {CP_MC_DV1, "Δv₁ at the end of contact (m/s)", 1.0},
        {CP_MC_DV2, "Δv₂, striking car (m/s)", 1.0},
        {CP_MC_PEAK_ACCEL1, "peak acceleration, struck (g)", 0.0},
        {CP_MC_PEAK_ACCEL2, "peak acceleration, striking (g)", 0.0},
        {CP_MC_AVG_ACCEL1, "average acceleration, struck (g)", 0.0},
        {CP_MC_DT, "contact duration Δt (s)", 1.0},
        {CP_MC_E, "restitution e", 1.0},
        {CP_MC_PEAK_FORCE, "peak force (kN)", 1e-3},
        {CP_MC_MAX_CRUSH, "maximum crush (mm)", 1e3},
        {CP_MC_K, "k (kN/m)", 1e-3},
        {CP_MC_CD, "c'_d (kN·s/m²)", 1e-3},
    };
    snprintf(cap, sizeof cap, "Percentiles of the results of scenario \"%s\" over %zu "
             "successful samples.", r->name, s->n_ok);
    table_caption(b, cap);
    cp_table_init(&t, 8, TABLE_SIZE);
    t.width[0] = 0.3;
    for (int k = 1; k < 8; k++)
        t.width[k] = 0.1;
    {
        const char *h[8] = {"Result", "1st", "5th", "25th", "median", "75th", "95th", "99th"};
        if (!failed(b) && cp_table_add(&t, CP_ROW_HEADER, h) != CP_OK)
            b->st = cp_error_set(b->err, CP_ERR_NOMEM, "out of memory building a table");
    }
    for (size_t i = 0; i < sizeof rows / sizeof rows[0] && !failed(b); i++) {
        int o = rows[i].o;
        if (!cp_mc_out_shown(r, o) || (o == CP_MC_DV1 && s->out[o].n &&
                                       s->out[CP_MC_DV1].p[3] == s->out[CP_MC_DV1_PEAK].p[3] &&
                                       s->out[CP_MC_DV1].p[0] == s->out[CP_MC_DV1_PEAK].p[0] &&
                                       s->out[CP_MC_DV1].p[6] == s->out[CP_MC_DV1_PEAK].p[6]))
            continue; /* k, cd that do not vary; Δv1 when it is Δv1 peak */
        char v[7][48];
        const char *row[8] = {rows[i].label};
        for (int k = 0; k < 7; k++) {
            double x = s->out[o].p[k];
            x = rows[i].scale == 0.0 ? x / r->g : x * rows[i].scale;
            row[k + 1] = sig3(v[k], sizeof v[k], x);
        }
        if (cp_table_add(&t, CP_ROW_BODY, row) != CP_OK)
            b->st = cp_error_set(b->err, CP_ERR_NOMEM, "out of memory building a table");
    }
    put_table(b, &t);
    cp_layout_gap(&b->lay, 6);

    snprintf(cap, sizeof cap, "Spearman rank correlation of each uncertain input with the "
             "results, scenario \"%s\" (1: the result rises with the input; 0: no monotone "
             "relation).", r->name);
    table_caption(b, cap);
    cp_table_init(&t, 5, TABLE_SIZE);
    t.width[0] = 0.28;
    for (int k = 1; k < 5; k++)
        t.width[k] = 0.18;
    {
        const char *h[5] = {"Input", "Δv₁ peak", "peak accel., struck", "Δt", "e"};
        if (!failed(b) && cp_table_add(&t, CP_ROW_HEADER, h) != CP_OK)
            b->st = cp_error_set(b->err, CP_ERR_NOMEM, "out of memory building a table");
    }
    static const int cols[4] = {CP_MC_DV1_PEAK, CP_MC_PEAK_ACCEL1, CP_MC_DT, CP_MC_E};
    for (size_t i = 0; i < r->spec.n && !failed(b); i++) {
        char v[4][48];
        const char *row[5] = {cp_unc_key_name(r->spec.in[i].key)};
        for (int k = 0; k < 4; k++) {
            double x = s->spearman[i][cols[k]];
            if (isfinite(x))
                row[k + 1] = plain(v[k], sizeof v[k], fabs(x) < 0.0005 ? 0.0 : x, 3);
            else
                row[k + 1] = DASH;
        }
        if (cp_table_add(&t, CP_ROW_BODY, row) != CP_OK)
            b->st = cp_error_set(b->err, CP_ERR_NOMEM, "out of memory building a table");
    }
    put_table(b, &t);
    cp_layout_gap(&b->lay, 8);
    if (s->have_sobol)
        mc_sobol_tables(b, r);

    mc_figure(b, r, CP_MC_FIG_HISTOGRAM, CP_MC_DV1_PEAK);
    mc_figure(b, r, CP_MC_FIG_CDF, CP_MC_DV1_PEAK);
    mc_figure(b, r, CP_MC_FIG_HISTOGRAM, CP_MC_PEAK_ACCEL1);
    mc_figure(b, r, CP_MC_FIG_CDF, CP_MC_PEAK_ACCEL1);
    mc_figure(b, r, CP_MC_FIG_TORNADO, CP_MC_DV1_PEAK);
    (void)a;
}

/* ---- the walk ----------------------------------------------------------------- */

static void run_item(builder *b, const cp_tmpl_item *it, int per_scenario)
{
    const cp_analysis *an = b->a[b->scenario];
    char *text = malloc(TEXT_MAX);
    if (!text) {
        b->st = cp_error_set(b->err, CP_ERR_NOMEM, "out of memory");
        return;
    }
    text[0] = '\0';
    if (it->text)
        expand(b, it->text, text, TEXT_MAX);
    switch (it->kind) {
    case CP_ITEM_TITLE: cp_layout_title(&b->lay, text); break;
    case CP_ITEM_HEADING: b->heading_id = cp_layout_heading(&b->lay, text, 1, -1); break;
    case CP_ITEM_SUBHEADING: cp_layout_heading(&b->lay, text, 2, b->heading_id); break;
    case CP_ITEM_PARAGRAPH: cp_layout_paragraph(&b->lay, text, CP_FONT_REGULAR, BODY_SIZE); break;
    case CP_ITEM_PROVENANCE: item_provenance(b); break;
    case CP_ITEM_INPUTS: item_inputs(b, an); break;
    case CP_ITEM_RESULTS: item_results(b, it, an); break;
    case CP_ITEM_LINEAR: item_linear(b, an); break;
    case CP_ITEM_FIGURE: item_figure(b, it, per_scenario); break;
    case CP_ITEM_NOTES: item_notes(b, an); break;
    case CP_ITEM_SUMMARY: item_summary(b, it); break;
    case CP_ITEM_NEWPAGE:
        if (!b->lay.page_empty)
            cp_layout_new_page(&b->lay);
        break;
    case CP_ITEM_SPACE: cp_layout_gap(&b->lay, it->height); break;
    case CP_ITEM_SIGNATURE: item_signature(b); break;
    case CP_ITEM_ASSUMPTIONS: item_assumptions(b); break;
    case CP_ITEM_REFERENCES: item_references(b); break;
    case CP_ITEM_UNCERTAINTY: item_uncertainty(b); break;
    }
    free(text);
}

static void track_pages(builder *b);

static void run_section(builder *b, const cp_tmpl_section *s)
{
    size_t reps = s->kind == CP_SEC_SCENARIOS ? b->n : 1;
    b->in_scenarios = s->kind == CP_SEC_SCENARIOS;
    for (size_t k = 0; k < reps && !failed(b); k++) {
        b->scenario = s->kind == CP_SEC_SCENARIOS ? k : 0;
        b->ctx.a = b->a[b->scenario];
        for (size_t i = 0; i < s->n_items && !failed(b); i++) {
            const cp_tmpl_item *it = &s->items[i];
            /* a heading right before a figure goes to the figure's page */
            if ((it->kind == CP_ITEM_HEADING || it->kind == CP_ITEM_SUBHEADING) &&
                i + 1 < s->n_items && s->items[i + 1].kind == CP_ITEM_FIGURE) {
                const cp_tmpl_item *f = &s->items[i + 1];
                double W = cp_layout_width(&b->lay);
                cp_layout_ensure(&b->lay, (f->height > 0 ? f->height : W * 0.62) + 40.0);
            }
            run_item(b, it, s->kind == CP_SEC_SCENARIOS);
            track_pages(b);
            if (!failed(b))
                b->st = cp_hpdf_status(b->doc, b->err);
        }
    }
    b->scenario = 0;
    b->in_scenarios = 0;
    b->ctx.a = b->a[0];
}

/* Note the scenario of every page begun since the last call. */
static void track_pages(builder *b)
{
    size_t pages = cp_hpdf_page_count(b->doc);
    if (pages <= b->n_page_scenario)
        return;
    size_t *np = cp_grow(b->page_scenario, &b->cap_page_scenario, pages, sizeof *np);
    if (!np) {
        b->st = cp_error_set(b->err, CP_ERR_NOMEM, "out of memory");
        return;
    }
    b->page_scenario = np;
    for (size_t i = b->n_page_scenario; i < pages; i++)
        np[i] = b->in_scenarios ? b->scenario : SIZE_MAX;
    b->n_page_scenario = pages;
}

static void running_texts(builder *b)
{
    size_t pages = cp_hpdf_page_count(b->doc);
    char parts[2][3][512];
    for (size_t p = 0; p < pages && !failed(b); p++) {
        cp_hpdf_select_page(b->doc, p);
        /* scenario placeholders in headers name the page's own scenario */
        size_t ps = p < b->n_page_scenario ? b->page_scenario[p] : SIZE_MAX;
        b->ctx.outside = ps == SIZE_MAX;
        b->ctx.a = b->a[ps == SIZE_MAX ? 0 : ps];
        b->ctx.page = (int)p + 1;
        b->ctx.pages = (int)pages;
        for (int f = 0; f < 2; f++)
            for (int i = 0; i < 3; i++)
                expand(b, f ? b->t->footer[i] : b->t->header[i], parts[f][i],
                       sizeof parts[f][i]);
        cp_layout_running(&b->lay, 0, parts[0][0], parts[0][1], parts[0][2]);
        cp_layout_running(&b->lay, 1, parts[1][0], parts[1][1], parts[1][2]);
        b->st = cp_hpdf_status(b->doc, b->err);
    }
    b->ctx.page = b->ctx.pages = 0;
    b->ctx.outside = 0;
    b->ctx.a = b->a[0];
}

static void free_kept(builder *b)
{
    for (size_t i = 0; i < b->n_kept; i++)
        cp_figure_free(b->kept[i].fig);
    free(b->kept);
    b->kept = NULL;
    b->n_kept = b->cap_kept = 0;
}

static cp_status build(builder *b, unsigned char **pdf, size_t *len)
{
    const cp_report_template *t = b->t;
    const cp_report_opts *o = b->o;
    cp_report_meta *m = &b->meta;
    const cp_case *base = &b->a[0]->input;

    if (o->case_path) {
        cp_status st = cp_prov_sha256_file(o->case_path, b->case_sha, b->err);
        if (st != CP_OK)
            return st;
    } else {
        snprintf(b->case_sha, sizeof b->case_sha, "(built-in default case, no file)");
    }
    cp_prov_date_text(o->date, b->date, sizeof b->date);
    /* the inputs as run: every analysed case's canonical text, in order */
    {
        size_t tot = 0, cap = 0;
        unsigned char *all = NULL;
        for (size_t i = 0; i < b->n; i++) {
            char *txt = NULL;
            size_t tl = 0;
            cp_status st = cp_case_canonical(&b->a[i]->input, &txt, &tl, b->err);
            if (st != CP_OK) {
                free(all);
                return st;
            }
            unsigned char *na = cp_grow(all, &cap, tot + tl, 1);
            if (!na) {
                free(txt);
                free(all);
                return cp_error_set(b->err, CP_ERR_NOMEM, "out of memory");
            }
            all = na;
            memcpy(all + tot, txt, tl);
            tot += tl;
            free(txt);
        }
        cp_prov_sha256_hex(all, tot, b->inputs_sha);
        free(all);
    }
    /* who signs: the command line, else the case's [report], else the
     * template; nothing: obvious placeholders, and the report is a draft */
    const cp_report_info *ri = &base->report;
    const char *an = o->analyst ? o->analyst : ri->analyst[0] ? ri->analyst : t->analyst;
    const char *cr = o->credentials ? o->credentials : ri->credentials;
    const char *fi = o->firm ? o->firm : ri->firm[0] ? ri->firm : t->firm;
    const char *cn = o->case_number ? o->case_number : ri->case_number;
    b->draft = !an[0];
    snprintf(b->analyst, sizeof b->analyst, "%s%s%s", an[0] ? an : "[analyst name]",
             cr[0] ? ", " : "", cr);
    snprintf(b->firm, sizeof b->firm, "%s", fi[0] ? fi : "[firm]");
    snprintf(b->case_number, sizeof b->case_number, "%s", cn[0] ? cn : "[case number]");
    snprintf(b->solver, sizeof b->solver, "%s", integrator_name(base));
    m->case_title = base->case_title[0] ? base->case_title
                    : base->title[0]    ? base->title
                                        : base->name;
    int any_override = 0;
    for (size_t i = 0; i < b->n; i++)
        any_override |= b->a[i]->input.overridden[0] != '\0';
    char case_title[CP_TITLE_MAX + 64];
    if (any_override) {
        /* the file's title describes the file's inputs, not the run's */
        snprintf(case_title, sizeof case_title, "%s (inputs overridden)", m->case_title);
        m->case_title = case_title;
    }
    m->case_file = o->case_path ? shown_path(o->case_path, b->case_shown, sizeof b->case_shown)
                                : "(built-in default case)";
    m->case_sha256 = b->case_sha;
    m->template_file = shown_path(t->path, b->template_shown, sizeof b->template_shown);
    m->template_sha256 = t->sha256;
    m->analyst = b->analyst;
    m->firm = b->firm;
    m->case_number = b->case_number;
    m->draft = b->draft ? "DRAFT: no analyst is named (give [report] analyst in the case or "
                          "--analyst); not for signature."
                        : "";
    m->date = b->date;
    m->version = CP_VERSION;
    m->rev = CP_GIT_REV;
    m->solver = b->solver;
    m->rtol = base->sim.rtol;
    m->atol = base->sim.atol;
    m->g = base->g;
    m->n_scenarios = b->n;
    m->title = "";
    b->ctx.meta = m;
    b->ctx.a = b->a[0];
    expand(b, t->title, b->title, sizeof b->title);
    m->title = b->title;

    cp_status st = cp_hpdf_new(&b->doc, b->err);
    if (st != CP_OK)
        return st;
    cp_layout_init(&b->lay, b->doc, t->page_w, t->page_h);
    b->heading_id = -1;
    cp_layout_new_page(&b->lay);
    track_pages(b);
    for (size_t s = 0; s < t->n_sections && !failed(b); s++)
        run_section(b, &t->sections[s]);
    if (!failed(b))
        running_texts(b);
    if (!failed(b)) {
        char creator[64], author[600], subject[600], keywords[1024] = "";
        snprintf(creator, sizeof creator, "crashpulse %s", CP_VERSION);
        snprintf(author, sizeof author, "%s, %s", b->analyst, b->firm);
        expand(b, t->subject, subject, sizeof subject);
        for (size_t i = 0; i < b->n; i++) {
            size_t k = strlen(keywords);
            snprintf(keywords + k, sizeof keywords - k, "%s%s", i ? ", " : "",
                     b->a[i]->input.name);
        }
        cp_hpdf_info info = {b->title, author, subject, creator, keywords, o->date};
        cp_hpdf_set_info(b->doc, &info);
        b->st = cp_hpdf_finish(b->doc, pdf, len, b->err);
    }
    cp_hpdf_free(b->doc);
    b->doc = NULL;
    free(b->page_scenario);
    b->page_scenario = NULL;
    b->n_page_scenario = b->cap_page_scenario = 0;
    return b->st;
}

void cp_report_opts_default(cp_report_opts *o)
{
    memset(o, 0, sizeof *o);
    o->date = cp_prov_report_date(NULL);
}

static cp_status check_args(const cp_report_template *t, const cp_report_opts *o,
                            const cp_analysis *const *a, size_t n, cp_error *err)
{
    if (!t || !o || !a || n == 0)
        return cp_error_set(err, CP_ERR_INPUT, "report: nothing to report (no analyses)");
    for (size_t i = 0; i < n; i++)
        if (!a[i])
            return cp_error_set(err, CP_ERR_INPUT, "report: analysis %zu is missing", i);
    return CP_OK;
}

static void builder_init(builder *b, const cp_report_template *t, const cp_report_opts *o,
                         const cp_analysis *const *a, size_t n, cp_error *err)
{
    memset(b, 0, sizeof *b);
    b->t = t;
    b->o = o;
    b->a = a;
    b->n = n;
    b->err = err;
}

cp_status cp_report_build(const cp_report_template *t, const cp_report_opts *o,
                          const cp_analysis *const *a, size_t n, unsigned char **pdf,
                          size_t *len, cp_error *err)
{
    *pdf = NULL;
    *len = 0;
    cp_status st = check_args(t, o, a, n, err);
    if (st != CP_OK)
        return st;
    builder b;
    builder_init(&b, t, o, a, n, err);
    st = build(&b, pdf, len);
    free_kept(&b);
    return st;
}

/* Stage the finished PDF as one file of the command's set (fileio.h): a
 * temporary file beside path, renamed over it only with the rest. */
static cp_status stage_pdf(cp_atomic_set *set, const char *path, const unsigned char *data,
                           size_t len, cp_error *err)
{
    cp_atomic *a;
    cp_status st = cp_atomic_set_begin(set, path, &a, err);
    if (st != CP_OK)
        return st;
    if (len && fwrite(data, 1, len, a->fp) != len) {
        int e = errno;
        return cp_error_set(err, CP_ERR_IO, "%s: write failed: %s", path,
                            strerror(e ? e : EIO));
    }
    return CP_OK;
}

cp_status cp_report_write(const cp_report_template *t, const cp_report_opts *o,
                          const cp_analysis *const *a, size_t n, cp_error *err)
{
    cp_status st = check_args(t, o, a, n, err);
    if (st != CP_OK)
        return st;
    if (!o->out_path || !*o->out_path)
        return cp_error_set(err, CP_ERR_INPUT, "report: no output path");
    if ((st = cp_report_template_check(t, n, err)) != CP_OK)
        return st;
    builder b;
    builder_init(&b, t, o, a, n, err);
    b.keep_figures = o->figures_dir != NULL;
    unsigned char *pdf = NULL;
    size_t len = 0;
    st = build(&b, &pdf, &len);
    /* Every output of the command (the figures and the PDF) is written to a
     * temporary file first and all are renamed into place together, the PDF
     * last, only once every one is complete: a failure anywhere leaves the
     * earlier report and figures as they were, and no new file. */
    cp_atomic_set set;
    cp_atomic_set_init(&set);
    size_t made = 0;
    if (st == CP_OK && o->figures_dir) {
        st = cp_make_dirs(o->figures_dir, &made, err);
        if (st == CP_OK && b.n_kept * 2 + 1 > CP_ATOMIC_MAX_OPEN)
            st = cp_error_set(err, CP_ERR_INPUT,
                              "%s: %zu figures, at most %d files can be written at once",
                              o->figures_dir, b.n_kept * 2, CP_ATOMIC_MAX_OPEN - 1);
        for (size_t i = 0; i < b.n_kept && st == CP_OK; i++) {
            static const char *const ext[2] = {"png", "pdf"};
            for (int k = 0; k < 2 && st == CP_OK; k++) {
                char path[CP_PATH_MAX];
                snprintf(path, sizeof path, "%s/%s.%s", o->figures_dir, b.kept[i].name, ext[k]);
                st = cp_cairo_write_staged(b.kept[i].fig, path, b.kept[i].w, b.kept[i].h, 200,
                                           &set, err);
            }
        }
    }
    if (st == CP_OK)
        st = stage_pdf(&set, o->out_path, pdf, len, err);
    free(pdf);
    if (st == CP_OK)
        st = cp_atomic_set_commit(&set, err);
    else
        cp_atomic_set_abort(&set);
    if (st != CP_OK && made)
        cp_remove_made_dirs(o->figures_dir, made);
    free_kept(&b);
    return st;
}
