/* cmd_trace.c — `crashpulse trace`: a measured test without a case: its
 * channels (--list), and for each chosen channel the pulse metrics of
 * pulse.h; with a struck and a striking channel and the test's masses and
 * speeds, the two-vehicle metrics. Everything is computed before anything
 * is printed, so a bad file prints nothing but the error. */
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "crashpulse/caseio.h"
#include "crashpulse/pulse.h"
#include "crashpulse/traceio.h"
#include "crashpulse/units.h"

#define TR_MAX_CH 32
#define TR_G 9.80665 /* accelerations in g: standard gravity, as the sensors' g */

static void help(void)
{
    printf(
        "usage: crashpulse trace SOURCE [--list] [--channel C]... [--struck C] [--striking C]\n"
        "                        [--barrier struck|striking] [--invert C]... [--cfc N]\n"
        "                        [--filter sae|iso6487]\n"
        "                        [--ends reflect|hold|zero] [--t0 T] [--case CASE]\n"
        "                        [--set struck.mass=M] [--set striking.speed=V] ...\n"
        "                        [--format table|json|csv] [-o FILE]\n\n"
        "Inspect a measured crash test: an NHTSA .EV5 file, an ISO-MME folder, .mme or\n"
        ".chn file, or a CSV file (README \"Measured pulses\").\n\n"
        "  --list           list the channels and stop\n"
        "  --channel C      a channel to analyse (number, ISO code or CSV column); repeat\n"
        "  --struck C       the struck car's channel (also analysed)\n"
        "  --striking C     the striking car's channel (also analysed)\n"
        "  --barrier B      the struck (or striking) body is a rigid barrier fixed at rest,\n"
        "                   not measured: Δt and e from the other car's channel alone\n"
        "  --invert C       the sensor of channel C points backward: change its sign\n"
        "  --cfc N          SAE J211 class 60 (default), 180, 600, 1000; 0 = unfiltered\n"
        "  --filter F       sae (default) or iso6487 (25/12 in place of 2.0775)\n"
        "  --ends E         treatment of the record's ends: reflect (default), hold, zero\n"
        "  --t0 T           time of first contact in the record's clock (default: 0 with\n"
        "                   a pre-trigger part, else detected)\n"
        "  --case CASE      masses and impact speeds from CASE's base case\n"
        "  --set K=V        struck.mass, striking.mass, struck.speed, striking.speed\n"
        "  --format F       table (default), json (SI) or csv (filtered accelerations and\n"
        "                   velocity changes, units in the header)\n"
        "  -o FILE          write to FILE (complete or not at all) instead of standard\n"
        "                   output\n\n"
        "With --struck and --striking and both masses and speeds (or one of them and\n"
        "--barrier with that car's mass and speed), also the contact duration,\n"
        "restitution and impulse, and with two cars the momentum balance.\n"
        "Start and end are found on a CFC 60 copy whatever --cfc says; an unfiltered or\n"
        "lightly filtered output is flagged. A CSV that says \"# filtered: ...\" (as\n"
        "--format csv writes) is not filtered or de-biased again.\n"
        "Exit status: 0 done, 1 failure inside, 2 bad input or file (nothing printed).\n");
}

typedef struct tr_opts {
    const char *source;
    const char *ch[TR_MAX_CH];
    size_t n_ch;
    const char *inv[TR_MAX_CH];
    size_t n_inv;
    const char *struck, *striking;
    int barrier; /* 1 struck, 2 striking */
    int list;
    cp_pulse_opts po;
    int fmt; /* 0 table, 1 json, 2 csv */
    const char *out_path; /* -o FILE; NULL or "-": standard output */
    double m1, m2, v1, v2;
    int have_m1, have_m2, have_v1, have_v2;
} tr_opts;

static int tr_set(tr_opts *o, const char *kv)
{
    const char *eq = strchr(kv, '=');
    if (!eq)
        return cp_cli_usage("trace", "--set: expected KEY=VALUE, found '%s'", kv);
    char key[64];
    snprintf(key, sizeof key, "%.*s", (int)(eq - kv), kv);
    const char *v = eq + 1;
    cp_error err;
    double x;
    int mass = strcmp(key, "struck.mass") == 0 || strcmp(key, "striking.mass") == 0;
    int speed = strcmp(key, "struck.speed") == 0 || strcmp(key, "striking.speed") == 0;
    if (!mass && !speed)
        return cp_cli_usage("trace",
                            "--set %s: expected struck.mass, striking.mass, struck.speed or "
                            "striking.speed",
                            key);
    if (cp_units_parse(v, mass ? CP_DIM_MASS : CP_DIM_SPEED, TR_G, &x, &err) != CP_OK)
        return cp_cli_usage("trace", "--set %s: %s", key, err.msg);
    if (mass && !(x > 0.0))
        return cp_cli_usage("trace", "--set %s: expected a mass > 0, found %s", key, v);
    if (strcmp(key, "struck.mass") == 0)
        o->m1 = x, o->have_m1 = 1;
    else if (strcmp(key, "striking.mass") == 0)
        o->m2 = x, o->have_m2 = 1;
    else if (strcmp(key, "struck.speed") == 0)
        o->v1 = x, o->have_v1 = 1;
    else
        o->v2 = x, o->have_v2 = 1;
    return 0;
}

static int tr_case(tr_opts *o, const char *path)
{
    cp_caseset cs;
    cp_error err;
    if (cp_caseset_load(&cs, path, NULL, 0, &err) != CP_OK)
        return cp_cli_fail(&err);
    const cp_case *c = &cs.cases[0];
    if (!o->have_m1)
        o->m1 = c->struck.mass, o->have_m1 = 1;
    if (!o->have_m2)
        o->m2 = c->striking.mass, o->have_m2 = 1;
    if (!o->have_v1)
        o->v1 = c->struck.speed, o->have_v1 = 1;
    if (!o->have_v2)
        o->v2 = c->striking.speed, o->have_v2 = 1;
    cp_caseset_free(&cs);
    return 0;
}

static int tr_parse(tr_opts *o, int argc, char **argv)
{
    cp_pulse_opts_default(&o->po);
    const char *cfc = NULL, *filter = NULL, *ends = NULL, *t0 = NULL, *fmt = "table";
    const char *casefile = NULL;
    const char *sets[CP_CLI_MAX_SETS];
    size_t n_sets = 0;
    for (int i = 1; i < argc;) {
        const char *a = argv[i], *v;
        int bad;
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            help();
            return -1;
        }
        if (strcmp(a, "--list") == 0) {
            o->list = 1;
            i++;
            continue;
        }
        if ((v = cp_cli_take("--channel", argc, argv, &i, &bad))) {
            if (o->n_ch == TR_MAX_CH)
                return cp_cli_usage("trace", "at most %d channels", TR_MAX_CH);
            o->ch[o->n_ch++] = v;
        } else if (!bad && (v = cp_cli_take("--struck", argc, argv, &i, &bad))) {
            o->struck = v;
        } else if (!bad && (v = cp_cli_take("--striking", argc, argv, &i, &bad))) {
            o->striking = v;
        } else if (!bad && (v = cp_cli_take("--barrier", argc, argv, &i, &bad))) {
            if (strcmp(v, "struck") == 0)
                o->barrier = 1;
            else if (strcmp(v, "striking") == 0)
                o->barrier = 2;
            else
                return cp_cli_usage("trace", "--barrier: expected struck or striking, found '%s'",
                                    v);
        } else if (!bad && (v = cp_cli_take("--invert", argc, argv, &i, &bad))) {
            if (o->n_inv == TR_MAX_CH)
                return cp_cli_usage("trace", "at most %d --invert", TR_MAX_CH);
            o->inv[o->n_inv++] = v;
        } else if (!bad && (v = cp_cli_take("--cfc", argc, argv, &i, &bad))) {
            cfc = v;
        } else if (!bad && (v = cp_cli_take("--filter", argc, argv, &i, &bad))) {
            filter = v;
        } else if (!bad && (v = cp_cli_take("--ends", argc, argv, &i, &bad))) {
            ends = v;
        } else if (!bad && (v = cp_cli_take("--t0", argc, argv, &i, &bad))) {
            t0 = v;
        } else if (!bad && (v = cp_cli_take("--format", argc, argv, &i, &bad))) {
            fmt = v;
        } else if (!bad && (v = cp_cli_take("-o", argc, argv, &i, &bad))) {
            o->out_path = v;
        } else if (!bad && (v = cp_cli_take("--case", argc, argv, &i, &bad))) {
            casefile = v;
        } else if (!bad && (v = cp_cli_take("--set", argc, argv, &i, &bad))) {
            if (n_sets == CP_CLI_MAX_SETS)
                return cp_cli_usage("trace", "too many --set");
            sets[n_sets++] = v;
        } else if (bad) {
            return cp_cli_usage("trace", "%s needs a value", a);
        } else if (a[0] == '-' && a[1]) {
            return cp_cli_usage("trace", "unknown option '%s'", a);
        } else if (!o->source) {
            o->source = a;
            i++;
        } else {
            return cp_cli_usage("trace", "one SOURCE only, found '%s' after '%s'", a, o->source);
        }
    }
    if (!o->source)
        return cp_cli_usage("trace", "SOURCE is required (an .EV5 file, ISO-MME folder or CSV)");
    cp_error err;
    if (cfc) {
        double x;
        if (cp_units_parse(cfc, CP_DIM_NONE, TR_G, &x, &err) != CP_OK ||
            (x != 0.0 && !cp_j211_class_ok(x)))
            return cp_cli_usage("trace", "--cfc: expected 60, 180, 600, 1000 or 0, found '%s'",
                                cfc);
        o->po.cfc = x;
        o->po.cfc_set = 1;
    }
    if (filter && cp_j211_variant_parse(filter, &o->po.variant, &err) != CP_OK)
        return cp_cli_usage("trace", "--filter: %s", err.msg);
    if (ends && cp_filter_ends_parse(ends, &o->po.ends, &err) != CP_OK)
        return cp_cli_usage("trace", "--ends: %s", err.msg);
    if (t0) {
        if (cp_units_parse(t0, CP_DIM_TIME, TR_G, &o->po.t0, &err) != CP_OK)
            return cp_cli_usage("trace", "--t0: %s", err.msg);
        o->po.t0_set = 1;
    }
    if (strcmp(fmt, "table") == 0)
        o->fmt = 0;
    else if (strcmp(fmt, "json") == 0)
        o->fmt = 1;
    else if (strcmp(fmt, "csv") == 0)
        o->fmt = 2;
    else
        return cp_cli_usage("trace", "--format: expected table, json or csv, found '%s'", fmt);
    for (size_t k = 0; k < n_sets; k++)
        if (tr_set(o, sets[k]) != 0)
            return CP_EXIT_USAGE;
    if (casefile && tr_case(o, casefile) != 0)
        return CP_EXIT_USAGE;
    /* the struck and striking channels are analysed too, first */
    const char *extra[2] = {o->struck, o->striking};
    for (int k = 1; k >= 0; k--) {
        if (!extra[k])
            continue;
        size_t j = 0;
        while (j < o->n_ch && strcmp(o->ch[j], extra[k]) != 0)
            j++;
        if (j == o->n_ch) {
            if (o->n_ch == TR_MAX_CH)
                return cp_cli_usage("trace", "at most %d channels", TR_MAX_CH);
            memmove(o->ch + 1, o->ch, o->n_ch * sizeof o->ch[0]);
            o->ch[0] = extra[k];
            o->n_ch++;
        }
    }
    if (!o->list && !o->n_ch)
        return cp_cli_usage("trace", "name a channel with --channel (or --list the channels)");
    if (o->barrier == 1 && (o->struck || !o->striking))
        return cp_cli_usage("trace", "--barrier struck: expected --striking C (the car's channel) "
                                     "and no --struck (a rigid barrier is not measured)");
    if (o->barrier == 2 && (o->striking || !o->struck))
        return cp_cli_usage("trace", "--barrier striking: expected --struck C (the car's channel) "
                                     "and no --striking (a rigid barrier is not measured)");
    if (o->barrier == 1) {
        if (o->have_v1 && o->v1 != 0.0)
            return cp_cli_usage("trace", "--barrier struck: a rigid barrier is at rest; found "
                                         "struck.speed = %g m/s",
                                o->v1);
        o->v1 = 0.0, o->have_v1 = 1, o->have_m1 = 1;
    } else if (o->barrier == 2) {
        if (o->have_v2 && o->v2 != 0.0)
            return cp_cli_usage("trace", "--barrier striking: a rigid barrier is at rest; found "
                                         "striking.speed = %g m/s",
                                o->v2);
        o->v2 = 0.0, o->have_v2 = 1, o->have_m2 = 1;
    }
    return 0;
}

static const char *t0_words(int src)
{
    return src == 0 ? "given" : src == 1 ? "pre-trigger" : "detected";
}

/* --- output -------------------------------------------------------------------- */

static void list_channels(FILE *f, const cp_trace_source *src)
{
    fprintf(f, "%s test %s%s%s\n", cp_trace_format_name(cp_trace_source_format(src)),
            cp_trace_source_path(src), cp_trace_source_title(src)[0] ? ": " : "",
            cp_trace_source_title(src));
    fprintf(f, "%-18s %-13s %-8s %8s %10s  %s\n", "channel", "quantity", "unit", "samples",
            "interval_s", "description");
    for (size_t i = 0; i < cp_trace_count(src); i++) {
        const cp_trace_info *ci = cp_trace_info_at(src, i);
        char n[32] = "?", dt[32] = "?";
        if (ci->n)
            snprintf(n, sizeof n, "%zu", ci->n);
        if (ci->dt > 0)
            snprintf(dt, sizeof dt, "%g", ci->dt);
        fprintf(f, "%-18s %-13s %-8s %8s %10s  %s%s\n", ci->id,
                ci->quantity[0] ? ci->quantity : "?", ci->unit[0] ? ci->unit : "?", n, dt,
                ci->desc, ci->warning[0] ? "  (see the warning below)" : "");
    }
    for (size_t i = 0; i < cp_trace_count(src); i++) {
        const cp_trace_info *ci = cp_trace_info_at(src, i);
        if (ci->warning[0])
            fprintf(f, "warning: channel %s: %s\n", ci->id, ci->warning);
    }
}

static void row(FILE *f, const char *label, const cp_pulse *p, size_t n, double scale,
                int which, int decimals)
{
    fprintf(f, "%-24s", label);
    for (size_t k = 0; k < n; k++) {
        const double vals[] = {p[k].bias,     p[k].peak_accel, p[k].t_peak_accel, p[k].dv_peak,
                               p[k].t_dv_peak, p[k].dv_end,     p[k].t_start,      p[k].t_end,
                               p[k].duration, p[k].avg_accel,  p[k].ratio};
        double v = vals[which] * scale;
        if (!isfinite(v))
            fprintf(f, " %12s", "—");
        else
            fprintf(f, " %12.*f", decimals, v);
    }
    fprintf(f, "\n");
}

static void print_table(FILE *f, const cp_trace_source *src, const cp_pulse *p, size_t n,
                        const cp_pulse_pair *pair, const char *const *names)
{
    fprintf(f, "%s test %s%s%s\n", cp_trace_format_name(cp_trace_source_format(src)),
            cp_trace_source_path(src), cp_trace_source_title(src)[0] ? ": " : "",
            cp_trace_source_title(src));
    if (p[0].prefiltered)
        fprintf(f, "filter: %s CFC %g before the file was written (as its comment line says); "
                   "not filtered again\n",
                cp_j211_variant_name(p[0].variant), p[0].cfc);
    else if (p[0].cfc > 0)
        fprintf(f, "filter: %s CFC %g, forward and backward (ends: %s)\n",
                cp_j211_variant_name(p[0].variant), p[0].cfc, cp_filter_ends_name(p[0].ends));
    else
        fprintf(f, "filter: none\n");
    fprintf(f, "first contact: t = %g s of the record (%s); times below are from it\n", p[0].t0,
            t0_words(p[0].t0_source));
    for (size_t k = 0; k < n; k++) {
        fprintf(f, "channel %s: %s; %s, %zu samples at %g s%s; ", p[k].channel,
                p[k].desc[0] ? p[k].desc : "(no description)", p[k].unit, p[k].n, p[k].dt,
                p[k].inverted ? "; sign inverted" : "");
        if (p[k].prebiased)
            fprintf(f, "bias removed before the file was written (as it says); not again\n");
        else if (p[k].n_bias)
            fprintf(f, "bias %.4g g from %zu pre-trigger samples\n", p[k].bias / TR_G,
                    p[k].n_bias);
        else
            fprintf(f, "no pre-trigger samples: no bias removed\n");
    }
    fprintf(f, "\n%-24s", "channel");
    for (size_t k = 0; k < n; k++)
        fprintf(f, " %12s", p[k].channel);
    fprintf(f, "\n");
    row(f, "peak acceleration (g)", p, n, 1.0 / TR_G, 1, 3);
    row(f, "  at t (s)", p, n, 1.0, 2, 4);
    row(f, "Δv peak (m/s)", p, n, 1.0, 3, 3);
    row(f, "  at t (s)", p, n, 1.0, 4, 4);
    row(f, "Δv at end (m/s)", p, n, 1.0, 5, 3);
    row(f, "pulse start (s)", p, n, 1.0, 6, 4);
    row(f, "pulse end (s)", p, n, 1.0, 7, 4);
    row(f, "duration (s)", p, n, 1.0, 8, 4);
    row(f, "average accel (g)", p, n, 1.0 / TR_G, 9, 3);
    row(f, "peak / average", p, n, 1.0, 10, 2);
    fprintf(f, "(peak: the output's largest |a|; start and end: where the CFC %g acceleration "
               "crosses %g %% of its peak, dips below that shorter than %g ms counted in the "
               "pulse; Δv: ∫a dt from first contact, Δv peak its largest magnitude up to the "
               "end; average: (Δv(end) − Δv(start)) / duration; g = %g m/s²)\n",
            CP_PULSE_DETECT_CFC, 100.0 * CP_PULSE_THRESHOLD, 1e3 * CP_PULSE_HOLD, TR_G);
    for (size_t k = 0; k < n; k++)
        for (size_t w = 0; w < p[k].n_warn; w++)
            fprintf(f, "warning: %s\n", p[k].warn[w]);
    for (size_t k = 0; k < n; k++)
        if (p[k].truncated)
            fprintf(f, "warning: channel %s: the pulse lasts to the end of the record; its end "
                       "and Δv are those of the record\n",
                    p[k].channel);
    if (pair && pair->barrier == 1) {
        fprintf(f, "\nthe striking car (channel %s; m2 = %g kg, v20 = %g m/s) against a rigid "
                   "barrier at rest:\n",
                names[1], pair->m2, pair->v20);
    } else if (pair && pair->barrier == 2) {
        fprintf(f, "\nthe struck car (channel %s; m1 = %g kg, v10 = %g m/s) against a rigid "
                   "barrier at rest:\n",
                names[0], pair->m1, pair->v10);
    } else if (pair) {
        fprintf(f, "\ntwo vehicles (struck %s, striking %s; m1 = %g kg, m2 = %g kg, v10 = %g m/s, "
                   "v20 = %g m/s):\n",
                names[0], names[1], pair->m1, pair->m2, pair->v10, pair->v20);
    }
    if (pair) {
        if (isfinite(pair->t_closed))
            fprintf(f, "  stopped closing at t = %.4f s\n", pair->t_closed);
        else
            fprintf(f, "  the vehicles did not stop closing within the record\n");
        if (pair->ended)
            fprintf(f, "  Δt = %.4f s (contact force back to zero)\n", pair->dt);
        else
            fprintf(f, "  contact did not end within the record (values at t = %.4f s)\n",
                    pair->dt);
        fprintf(f, "  Δv1 = %.3f m/s, Δv2 = %.3f m/s, V1 = %.3f m/s, V2 = %.3f m/s, e = %.3f\n",
                pair->dv1, pair->dv2, pair->V1, pair->V2, pair->e);
        if (pair->barrier)
            fprintf(f, "  impulse %s = %.1f N·s (no momentum balance: the ground holds the "
                       "barrier)\n",
                    pair->barrier == 1 ? "−m2 Δv2" : "m1 Δv1", pair->impulse);
        else
            fprintf(f, "  impulse m1 Δv1 = %.1f N·s; momentum balance m1 Δv1 + m2 Δv2 = %.1f N·s "
                       "(%.1f %% of the impulse)\n",
                    pair->impulse, pair->balance, 100.0 * pair->balance_rel);
    }
}

static json_t *jnum(double v)
{
    return isfinite(v) ? json_real(v) : json_null();
}

static int print_json(FILE *f, const cp_trace_source *src, const cp_pulse *p, size_t n,
                      const cp_pulse_pair *pair, const char *const *names)
{
    json_t *root = json_object(), *chs = json_array();
    if (!root || !chs)
        return -1;
    int bad = 0;
    bad |= json_object_set_new(root, "crashpulse", json_string(CP_VERSION));
    bad |= json_object_set_new(root, "source", json_string(cp_trace_source_path(src)));
    bad |= json_object_set_new(root, "format",
                               json_string(cp_trace_format_name(cp_trace_source_format(src))));
    bad |= json_object_set_new(root, "title", json_string(cp_trace_source_title(src)));
    bad |= json_object_set_new(root, "t0", jnum(p[0].t0));
    bad |= json_object_set_new(root, "t0_source", json_string(t0_words(p[0].t0_source)));
    bad |= json_object_set_new(root, "threshold", jnum(CP_PULSE_THRESHOLD));
    for (size_t k = 0; k < n; k++) {
        json_t *c = json_object();
        if (!c)
            return -1;
        const cp_pulse *q = &p[k];
        bad |= json_object_set_new(c, "channel", json_string(q->channel));
        bad |= json_object_set_new(c, "description", json_string(q->desc));
        bad |= json_object_set_new(c, "unit", json_string(q->unit));
        bad |= json_object_set_new(c, "samples", json_integer((json_int_t)q->n));
        bad |= json_object_set_new(c, "sample_interval", jnum(q->dt));
        bad |= json_object_set_new(c, "bias", jnum(q->bias));
        bad |= json_object_set_new(c, "bias_samples", json_integer((json_int_t)q->n_bias));
        bad |= json_object_set_new(c, "inverted", json_boolean(q->inverted));
        bad |= json_object_set_new(c, "cfc", jnum(q->cfc));
        bad |= json_object_set_new(c, "filter", json_string(cp_j211_variant_name(q->variant)));
        bad |= json_object_set_new(c, "ends", json_string(cp_filter_ends_name(q->ends)));
        bad |= json_object_set_new(c, "peak_accel", jnum(q->peak_accel));
        bad |= json_object_set_new(c, "t_peak_accel", jnum(q->t_peak_accel));
        bad |= json_object_set_new(c, "dv_peak", jnum(q->dv_peak));
        bad |= json_object_set_new(c, "t_dv_peak", jnum(q->t_dv_peak));
        bad |= json_object_set_new(c, "dv_end", jnum(q->dv_end));
        bad |= json_object_set_new(c, "t_start", jnum(q->t_start));
        bad |= json_object_set_new(c, "t_end", jnum(q->t_end));
        bad |= json_object_set_new(c, "duration", jnum(q->duration));
        bad |= json_object_set_new(c, "avg_accel", jnum(q->avg_accel));
        bad |= json_object_set_new(c, "ratio", jnum(q->ratio));
        bad |= json_object_set_new(c, "truncated", json_boolean(q->truncated));
        bad |= json_object_set_new(c, "prefiltered", json_boolean(q->prefiltered));
        bad |= json_object_set_new(c, "detect_cfc", jnum(q->detect_cfc));
        bad |= json_object_set_new(c, "peak_accel_cfc60", jnum(q->peak_ref));
        bad |= json_object_set_new(c, "later_excursions", json_integer((json_int_t)q->n_later));
        json_t *wl = json_array();
        for (size_t w = 0; wl && w < q->n_warn; w++)
            bad |= json_array_append_new(wl, json_string(q->warn[w]));
        bad |= json_object_set_new(c, "warnings", wl ? wl : json_null());
        bad |= json_array_append_new(chs, c);
    }
    bad |= json_object_set_new(root, "channels", chs);
    json_t *pj = json_null();
    if (pair) {
        pj = json_object();
        if (!pj)
            return -1;
        const struct { const char *k; double v; } kv[] = {
            {"m1", pair->m1},           {"m2", pair->m2},           {"v10", pair->v10},
            {"v20", pair->v20},         {"t_closed", pair->t_closed}, {"dt", pair->dt},
            {"dv1", pair->dv1},         {"dv2", pair->dv2},         {"V1", pair->V1},
            {"V2", pair->V2},           {"e", pair->e},             {"impulse", pair->impulse},
            {"momentum_balance", pair->balance}, {"momentum_balance_rel", pair->balance_rel},
        };
        for (size_t i = 0; i < sizeof kv / sizeof kv[0]; i++)
            bad |= json_object_set_new(pj, kv[i].k, jnum(kv[i].v));
        bad |= json_object_set_new(pj, "ended", json_boolean(pair->ended));
        bad |= json_object_set_new(pj, "barrier",
                                   pair->barrier ? json_string(pair->barrier == 1 ? "struck"
                                                                                 : "striking")
                                                 : json_null());
        bad |= json_object_set_new(pj, "struck", json_string(names[0]));
        bad |= json_object_set_new(pj, "striking", json_string(names[1]));
    }
    bad |= json_object_set_new(root, "pair", pj);
    if (!bad)
        bad |= json_dumpf(root, f, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(17));
    fputc('\n', f);
    json_decref(root);
    return bad ? -1 : 0;
}

static int print_csv(FILE *f, const cp_pulse *p, size_t n, cp_error *err)
{
    for (size_t k = 1; k < n; k++)
        if (p[k].n != p[0].n || fabs(p[k].dt - p[0].dt) > 1e-9 * p[0].dt ||
            fabs(p[k].t_first - p[0].t_first) > 1e-9 * p[0].dt)
        {
            cp_error_set(err, CP_ERR_INPUT,
                         "--format csv: channels %s and %s are sampled differently; write them "
                         "one at a time",
                         p[0].channel, p[k].channel);
            return -1;
        }
    /* how the samples were treated, in the line the reader honours
     * (README "Formats"): read back, they are not filtered or de-biased
     * again */
    int all_bias = 1;
    for (size_t k = 0; k < n; k++)
        all_bias &= p[k].n_bias > 0 || p[k].prebiased;
    fprintf(f, "# crashpulse %s trace: accelerations and their velocity changes, time from "
               "first contact\n",
            CP_VERSION);
    if (p[0].cfc > 0)
        fprintf(f, "# filtered: %s CFC %g (ends: %s); bias: %s\n",
                p[0].variant == CP_J211_ISO6487 ? "ISO 6487" : "SAE J211", p[0].cfc,
                cp_filter_ends_name(p[0].ends), all_bias ? "removed" : "not removed");
    else
        fprintf(f, "# filtered: none; bias: %s\n", all_bias ? "removed" : "not removed");
    fprintf(f, "time [s]");
    for (size_t k = 0; k < n; k++)
        fprintf(f, ",%s_a [m/s^2],%s_dv [m/s]", p[k].channel, p[k].channel);
    fprintf(f, "\n");
    for (size_t i = 0; i < p[0].n; i++) {
        fprintf(f, "%.9g", cp_pulse_time(&p[0], i));
        for (size_t k = 0; k < n; k++)
            fprintf(f, ",%.9g,%.9g", p[k].a[i], p[k].v[i]);
        fprintf(f, "\n");
    }
    return 0;
}

int cp_cmd_trace(int argc, char **argv)
{
    tr_opts o;
    memset(&o, 0, sizeof o);
    int rc = tr_parse(&o, argc, argv);
    if (rc < 0)
        return CP_EXIT_OK; /* --help */
    if (rc != 0)
        return rc;
    cp_error err;
    cp_error_clear(&err);
    cp_trace_source *src = NULL;
    cp_status st = cp_trace_open(o.source, &src, &err);
    if (st != CP_OK)
        return cp_cli_fail(&err);
    char *buf = NULL;
    size_t len = 0;
    FILE *mem = open_memstream(&buf, &len);
    if (!mem) {
        cp_trace_close(src);
        cp_error_set(&err, CP_ERR_NOMEM, "out of memory");
        return cp_cli_fail(&err);
    }
    cp_pulse p[TR_MAX_CH];
    size_t np = 0;
    cp_trace tr[TR_MAX_CH];
    for (size_t k = 0; k < TR_MAX_CH; k++) {
        cp_pulse_init(&p[k]);
        cp_trace_init(&tr[k]);
    }
    cp_pulse_pair pair;
    int have_pair = 0;
    if (o.list) {
        list_channels(mem, src);
    } else {
        for (size_t k = 0; k < o.n_inv && st == CP_OK; k++) {
            size_t j = 0;
            while (j < o.n_ch && strcmp(o.ch[j], o.inv[k]) != 0)
                j++;
            if (j == o.n_ch)
                st = cp_error_set(&err, CP_ERR_INPUT,
                                  "--invert %s: not one of the channels chosen", o.inv[k]);
        }
        /* one first contact for every channel: the earlier of theirs */
        double t0 = 0.0;
        int t0_src = 0;
        for (size_t k = 0; k < o.n_ch && st == CP_OK; k++) {
            if ((st = cp_trace_read(src, o.ch[k], &tr[k], &err)) != CP_OK)
                break;
            cp_pulse_opts po = o.po;
            for (size_t j = 0; j < o.n_inv; j++)
                po.invert |= strcmp(o.inv[j], o.ch[k]) == 0;
            double tv;
            int sv;
            if ((st = cp_pulse_first_contact(&tr[k], &po, &tv, &sv, &err)) != CP_OK)
                break;
            if (k == 0 || tv < t0)
                t0 = tv;
            if (k == 0 || sv > t0_src)
                t0_src = sv;
        }
        for (size_t k = 0; k < o.n_ch && st == CP_OK; k++) {
            cp_pulse_opts po = o.po;
            for (size_t j = 0; j < o.n_inv; j++)
                po.invert |= strcmp(o.inv[j], o.ch[k]) == 0;
            po.t0_set = 1;
            po.t0 = t0;
            if ((st = cp_pulse_make(&tr[k], &po, &p[k], &err)) == CP_OK) {
                p[k].t0_source = t0_src;
                np++;
            }
        }
        size_t i1 = 0, i2 = 0;
        for (size_t k = 0; k < o.n_ch; k++) {
            if (o.struck && strcmp(o.ch[k], o.struck) == 0)
                i1 = k;
            if (o.striking && strcmp(o.ch[k], o.striking) == 0)
                i2 = k;
        }
        if (st == CP_OK && ((o.struck && o.striking) || o.barrier)) {
            if (!(o.have_m1 && o.have_m2 && o.have_v1 && o.have_v2))
                fprintf(stderr, "crashpulse trace: note: %s\n",
                        o.barrier ? "the metrics against a barrier need the car's mass and "
                                    "speed (--set striking.mass=... or --case CASE)"
                                  : "two-vehicle metrics need both masses and speeds (--set "
                                    "struck.mass=... or --case CASE)");
            else if ((st = cp_pulse_pair_make(o.barrier == 1 ? NULL : &p[i1],
                                              o.barrier == 2 ? NULL : &p[i2], o.m1, o.m2, o.v1,
                                              o.v2, &pair, &err)) == CP_OK)
                have_pair = 1;
        }
        if (st == CP_OK) {
            const char *names[2] = {p[i1].channel, p[i2].channel};
            if (o.fmt == 0)
                print_table(mem, src, p, np, have_pair ? &pair : NULL, names);
            else if (o.fmt == 1 &&
                     print_json(mem, src, p, np, have_pair ? &pair : NULL, names) != 0)
                st = cp_error_set(&err, CP_ERR_NOMEM, "out of memory writing JSON");
            else if (o.fmt == 2 && print_csv(mem, p, np, &err) != 0)
                st = err.status;
        }
    }
    fclose(mem);
    cp_cli_out out;
    if (st == CP_OK && (st = cp_cli_out_begin(&out, o.out_path, &err)) == CP_OK) {
        cp_status wst = fwrite(buf, 1, len, out.fp) == len
                            ? CP_OK
                            : cp_error_set(&err, CP_ERR_IO, "cannot write the output");
        st = cp_cli_out_end(&out, wst, &err);
    }
    free(buf);
    for (size_t k = 0; k < TR_MAX_CH; k++) {
        cp_pulse_free(&p[k]);
        cp_trace_free(&tr[k]);
    }
    cp_trace_close(src);
    return st == CP_OK ? CP_EXIT_OK : cp_cli_fail(&err);
}
