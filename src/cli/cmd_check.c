/* cmd_check.c — `crashpulse check`: run case files and compare every result
 * with stored baselines, field by field within tolerances, and (with
 * --figures) every figure with its baseline PNG; JUnit XML for CI.
 *
 * A baseline is the JSON `simulate --format json` writes for the case's
 * scenarios (DIR/<case>.json) and, with --figures, one PNG per scenario and
 * figure kind (DIR/<case>/<scenario>-<kind>.png). Numbers match when
 * |value - baseline| <= atol + rtol |baseline|; text, booleans and nulls
 * must be equal; a field on one side only is a difference. A tolerance
 * file (DIR/tolerances.ini, or --tolerances FILE) sets the defaults and
 * per-field rules:
 *
 *     [default]
 *     rtol = 1e-6
 *     atol = 1e-9
 *     [fields]
 *     nonlinear.dt = rtol 1e-4
 *     *.peak_accel1 = atol 0.01, rtol 0
 *     linear_b.* = ignore
 *
 * Field paths are those inside a scenario ("nonlinear.events[2].t"),
 * matched with shell wildcards (fnmatch), the first matching rule winning.
 * Sentences (warnings, linear_a_error, linear_b_error) are compared by
 * their presence and count, not their wording: the numbers in them are
 * fields of their own.
 */
#include <fnmatch.h>
#include <ini.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli/cli.h"
#include "crashpulse/grow.h"
#include "crashpulse/cairo_out.h"
#include "crashpulse/figures.h"
#include "crashpulse/fileio.h"
#include "crashpulse/imgcmp.h"
#include "crashpulse/output.h"

#define DEFAULT_RTOL 1e-6
#define DEFAULT_ATOL 1e-9
#define MAX_RULES 128
#define MAX_REPORTED 200 /* differences listed per scenario */

static void help(void)
{
    printf("usage: crashpulse check CASE|DIR... --baseline DIR [--update] [--rtol R]\n"
           "                        [--atol A] [--tolerances FILE] [--figures]\n"
           "                        [--artifacts DIR] [--junit FILE] [--scenario LIST]...\n"
           "                        [--set K=V]... [--strict] [--manifest FILE]\n"
           "                        [--style S] [--dpi N] [--image-tol RMS]\n\n"
           "Run every scenario of each case file (a DIR: every *.ini in it) and compare\n"
           "each numeric result with the baseline DIR/<case>.json field by field, and\n"
           "with --figures each figure with DIR/<case>/<scenario>-<kind>.png.\n\n"
           "  --baseline DIR     where the baselines are (created by --update)\n"
           "  --update           write or refresh the baselines instead of comparing\n"
           "  --rtol R --atol A  default tolerances (%g, %g): a number matches when\n"
           "                     |value - baseline| <= A + R |baseline|\n"
           "  --tolerances FILE  per-field rules (default: DIR/tolerances.ini if present)\n"
           "  --figures          also render force, accel, velocity, crush, hysteresis and\n"
           "                     summary of each scenario as PNG and compare them by the RMS\n"
           "                     of pixel differences (16 px blocks within 4, the whole\n"
           "                     image within 1, of 255; --image-tol sets the block limit)\n"
           "  --artifacts DIR    where rendered figures and diff images go\n"
           "                     (default check-artifacts)\n"
           "  --junit FILE       JUnit XML: a testsuite per case, a testcase per scenario\n"
           "                     and figure, a <failure> naming each field or image\n"
           "  --strict           warnings, second impacts, creep stops and a missing\n"
           "                     linear curve B fail their scenario too\n\n"
           "Exit status: 0 everything within tolerance (or baselines written), 1 drift or a\n"
           "failed run, 2 bad input (a case or tolerance file, a missing baseline).\n",
           DEFAULT_RTOL, DEFAULT_ATOL);
}

static const char *const fig_kinds[] = {"force", "accel", "velocity", "crush", "hysteresis",
                                        "summary"};
#define N_FIG_KINDS 6

/* --- tolerances ------------------------------------------------------------ */

typedef struct tol_rule {
    char pattern[128];
    int ignore;
    double rtol, atol;
} tol_rule;

typedef struct tolerances {
    double rtol, atol;
    tol_rule rules[MAX_RULES];
    size_t n;
    const char *path;
    int line;
    char error[512];
    const char *next; /* reader state */
} tolerances;

static char *tol_read(char *str, int num, void *stream)
{
    tolerances *t = stream;
    if (!*t->next || num < 2)
        return NULL;
    int n = 0;
    while (t->next[0] && n < num - 1) {
        char ch = *t->next++;
        str[n++] = ch;
        if (ch == '\n')
            break;
    }
    str[n] = '\0';
    t->line++;
    return str;
}

static int parse_tol_number(const char *s, double *v)
{
    char *end = NULL;
    *v = strtod(s, &end);
    while (end && (*end == ' ' || *end == '\t'))
        end++;
    return end != s && end && *end == '\0' && isfinite(*v) && *v >= 0.0 ? 0 : -1;
}

/* "rtol 1e-4, atol 1e-6" or "ignore" */
static int parse_rule(const char *v, tol_rule *r, double rtol, double atol)
{
    r->ignore = 0;
    r->rtol = rtol;
    r->atol = atol;
    if (strcmp(v, "ignore") == 0) {
        r->ignore = 1;
        return 0;
    }
    char buf[256];
    snprintf(buf, sizeof buf, "%s", v);
    for (char *part = strtok(buf, ","); part; part = strtok(NULL, ",")) {
        while (*part == ' ')
            part++;
        double x;
        if (strncmp(part, "rtol ", 5) == 0 && parse_tol_number(part + 5, &x) == 0)
            r->rtol = x;
        else if (strncmp(part, "atol ", 5) == 0 && parse_tol_number(part + 5, &x) == 0)
            r->atol = x;
        else
            return -1;
    }
    return 0;
}

static int tol_key(void *user, const char *section, const char *key, const char *value)
{
    tolerances *t = user;
    double x;
    if (strcmp(section, "default") == 0) {
        if ((strcmp(key, "rtol") == 0 || strcmp(key, "atol") == 0) &&
            parse_tol_number(value, &x) == 0) {
            if (key[0] == 'r')
                t->rtol = x;
            else
                t->atol = x;
            return 1;
        }
        snprintf(t->error, sizeof t->error,
                 "%s:%d: default.%s: expected rtol or atol = a number >= 0, found '%s'",
                 t->path, t->line, key, value);
        return 0;
    }
    if (strcmp(section, "fields") == 0) {
        if (t->n >= MAX_RULES || strlen(key) >= sizeof t->rules[0].pattern) {
            snprintf(t->error, sizeof t->error, "%s:%d: more than %d rules or a field pattern "
                     "longer than 127 characters", t->path, t->line, MAX_RULES);
            return 0;
        }
        tol_rule *r = &t->rules[t->n];
        snprintf(r->pattern, sizeof r->pattern, "%s", key);
        /* unset parts of a rule take the defaults in force at the end */
        if (parse_rule(value, r, (double)NAN, (double)NAN) != 0) {
            snprintf(t->error, sizeof t->error,
                     "%s:%d: fields.%s: expected 'ignore' or 'rtol R', 'atol A' or both "
                     "separated by a comma, found '%s'",
                     t->path, t->line, key, value);
            return 0;
        }
        t->n++;
        return 1;
    }
    snprintf(t->error, sizeof t->error,
             "%s:%d: section [%s]: expected [default] or [fields]", t->path, t->line, section);
    return 0;
}

static int load_tolerances(tolerances *t, const char *path, int required)
{
    struct stat sb;
    if (!required && stat(path, &sb) != 0)
        return CP_EXIT_OK;
    char *text = NULL;
    size_t len;
    cp_error err;
    if (cp_read_file(path, &text, &len, &err) != CP_OK)
        return cp_cli_fail(&err);
    t->path = path;
    t->next = text;
    t->line = 0;
    int rc = ini_parse_stream(tol_read, t, tol_key, t);
    free(text);
    if (t->error[0])
        return cp_cli_fail_msg(CP_EXIT_USAGE, "%s", t->error);
    if (rc != 0)
        return cp_cli_fail_msg(CP_EXIT_USAGE, "%s:%d: expected [section], key = value or a ; "
                               "comment", path, rc);
    return CP_EXIT_OK;
}

/* The rule for a field: ignore, or its rtol and atol. */
static const tol_rule *rule_for(const tolerances *t, const char *path, tol_rule *out)
{
    for (size_t i = 0; i < t->n; i++)
        if (fnmatch(t->rules[i].pattern, path, 0) == 0) {
            *out = t->rules[i];
            if (isnan(out->rtol))
                out->rtol = t->rtol;
            if (isnan(out->atol))
                out->atol = t->atol;
            return out;
        }
    out->ignore = 0;
    out->rtol = t->rtol;
    out->atol = t->atol;
    return out;
}

/* --- comparing JSON ----------------------------------------------------------- */

typedef struct diffs {
    char **lines;
    size_t n, cap, total;
    size_t fields; /* numbers and values compared */
} diffs;

static void diff_add(diffs *d, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

static void diff_add(diffs *d, const char *fmt, ...)
{
    d->total++;
    if (d->n >= MAX_REPORTED)
        return;
    char **nl = cp_grow(d->lines, &d->cap, d->n + 1, sizeof *nl);
    if (!nl)
        return;
    d->lines = nl;
    char buf[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    size_t len = strlen(buf) + 1;
    if ((d->lines[d->n] = malloc(len))) {
        memcpy(d->lines[d->n], buf, len);
        d->n++;
    }
}

static void diffs_free(diffs *d)
{
    for (size_t i = 0; i < d->n; i++)
        free(d->lines[i]);
    free(d->lines);
    memset(d, 0, sizeof *d);
}

static const char *type_name(const json_t *v)
{
    switch (json_typeof(v)) {
    case JSON_OBJECT: return "an object";
    case JSON_ARRAY: return "a list";
    case JSON_STRING: return "text";
    case JSON_INTEGER:
    case JSON_REAL: return "a number";
    case JSON_TRUE:
    case JSON_FALSE: return "true/false";
    default: return "null";
    }
}

/* Keys that say where a result came from, not what it is. */
static int metadata_key(const char *path)
{
    return strcmp(path, "case") == 0 || strcmp(path, "case_sha256") == 0 ||
           strcmp(path, "linear_b_detail") == 0;
}

/* Sentences for people, whose numbers are fields of their own: compared by
 * their presence and count (a new warning is a difference), not wording. */
static int sentence(const char *path)
{
    return fnmatch("warnings\\[*\\]", path, 0) == 0 || strcmp(path, "linear_a_error") == 0 ||
           strcmp(path, "linear_b_error") == 0;
}

static void compare(json_t *got, json_t *base, const char *path,
                    const tolerances *t, diffs *d)
{
    tol_rule r;
    if (path[0] && (metadata_key(path) || rule_for(t, path, &r)->ignore))
        return;
    if (json_is_number(got) && json_is_number(base)) {
        double a = json_number_value(got), b = json_number_value(base);
        double tol = r.atol + r.rtol * fabs(b);
        d->fields++;
        if (!(fabs(a - b) <= tol))
            diff_add(d, "%s: value %.17g, baseline %.17g, difference %.3g > tolerance %.3g "
                        "(rtol %g, atol %g)",
                     path, a, b, fabs(a - b), tol, r.rtol, r.atol);
        return;
    }
    if (json_typeof(got) != json_typeof(base) &&
        !(json_is_boolean(got) && json_is_boolean(base))) {
        d->fields++;
        char *gs = json_dumps(got, JSON_ENCODE_ANY | JSON_COMPACT);
        char *bs = json_dumps(base, JSON_ENCODE_ANY | JSON_COMPACT);
        diff_add(d, "%s: value %.80s (%s), baseline %.80s (%s)", path, gs ? gs : "?",
                 type_name(got), bs ? bs : "?", type_name(base));
        free(gs);
        free(bs);
        return;
    }
    char sub[512];
    if (json_is_object(base)) {
        const char *key;
        json_t *bv;
        json_object_foreach(base, key, bv) {
            snprintf(sub, sizeof sub, "%s%s%s", path, path[0] ? "." : "", key);
            json_t *gv = json_object_get(got, key);
            if (!gv) {
                if (!metadata_key(sub) && !rule_for(t, sub, &r)->ignore)
                    diff_add(d, "%s: missing in the result (in the baseline)", sub);
                continue;
            }
            compare(gv, bv, sub, t, d);
        }
        json_t *gv;
        json_object_foreach(got, key, gv) {
            snprintf(sub, sizeof sub, "%s%s%s", path, path[0] ? "." : "", key);
            if (!json_object_get(base, key) && !metadata_key(sub) &&
                !rule_for(t, sub, &r)->ignore)
                diff_add(d, "%s: new in the result (not in the baseline)", sub);
        }
        return;
    }
    if (json_is_array(base)) {
        size_t ng = json_array_size(got), nb = json_array_size(base);
        if (ng != nb)
            diff_add(d, "%s: %zu entries, baseline %zu", path, ng, nb);
        for (size_t i = 0; i < ng && i < nb; i++) {
            snprintf(sub, sizeof sub, "%s[%zu]", path, i);
            compare(json_array_get(got, i), json_array_get(base, i), sub, t, d);
        }
        return;
    }
    d->fields++;
    if (json_is_string(got) && sentence(path))
        return;
    if (!json_equal(got, base)) {
        char *gs = json_dumps(got, JSON_ENCODE_ANY | JSON_COMPACT);
        char *bs = json_dumps(base, JSON_ENCODE_ANY | JSON_COMPACT);
        diff_add(d, "%s: value %.120s, baseline %.120s", path, gs ? gs : "?", bs ? bs : "?");
        free(gs);
        free(bs);
    }
}

/* --- JUnit --------------------------------------------------------------------- */

static void xml_text(FILE *f, const char *s)
{
    for (; *s; s++) {
        switch (*s) {
        case '&': fputs("&amp;", f); break;
        case '<': fputs("&lt;", f); break;
        case '>': fputs("&gt;", f); break;
        case '"': fputs("&quot;", f); break;
        default:
            if ((unsigned char)*s < 0x20 && *s != '\n' && *s != '\t')
                fputc(' ', f);
            else
                fputc(*s, f);
        }
    }
}

typedef struct testcase {
    char name[CP_NAME_MAX + 32];
    int kind;          /* 0 pass, 1 failure, 2 error */
    char message[512];
    char *body;        /* malloc'd detail lines, may be NULL */
} testcase;

typedef struct suite {
    char name[CP_PATH_MAX];
    char stem[256];
    testcase *tc;
    size_t n, cap;
} suite;

static testcase *suite_add(suite *s, const char *name)
{
    testcase *nt = cp_grow(s->tc, &s->cap, s->n + 1, sizeof *nt);
    if (!nt)
        return NULL;
    s->tc = nt;
    testcase *t = &s->tc[s->n++];
    memset(t, 0, sizeof *t);
    snprintf(t->name, sizeof t->name, "%s", name);
    return t;
}

static char *join_lines(char **lines, size_t n, size_t total)
{
    size_t len = 64;
    for (size_t i = 0; i < n; i++)
        len += strlen(lines[i]) + 1;
    char *b = malloc(len);
    if (!b)
        return NULL;
    size_t o = 0;
    for (size_t i = 0; i < n; i++)
        o += (size_t)snprintf(b + o, len - o, "%s\n", lines[i]);
    if (total > n)
        snprintf(b + o, len - o, "... and %zu more\n", total - n);
    return b;
}

static int write_junit(const char *path, const suite *suites, size_t ns)
{
    cp_atomic a;
    cp_error err;
    if (cp_atomic_begin(&a, path, &err) != CP_OK)
        return cp_cli_fail(&err);
    size_t tests = 0, failures = 0, errors = 0;
    for (size_t i = 0; i < ns; i++)
        for (size_t k = 0; k < suites[i].n; k++) {
            tests++;
            failures += suites[i].tc[k].kind == 1;
            errors += suites[i].tc[k].kind == 2;
        }
    FILE *f = a.fp;
    fprintf(f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    fprintf(f, "<testsuites name=\"crashpulse check\" tests=\"%zu\" failures=\"%zu\" "
               "errors=\"%zu\">\n",
            tests, failures, errors);
    for (size_t i = 0; i < ns; i++) {
        const suite *s = &suites[i];
        size_t sf = 0, se = 0;
        for (size_t k = 0; k < s->n; k++) {
            sf += s->tc[k].kind == 1;
            se += s->tc[k].kind == 2;
        }
        fprintf(f, "  <testsuite name=\"");
        xml_text(f, s->name);
        fprintf(f, "\" tests=\"%zu\" failures=\"%zu\" errors=\"%zu\">\n", s->n, sf, se);
        for (size_t k = 0; k < s->n; k++) {
            const testcase *t = &s->tc[k];
            fprintf(f, "    <testcase classname=\"");
            xml_text(f, s->stem);
            fprintf(f, "\" name=\"");
            xml_text(f, t->name);
            if (t->kind == 0) {
                fprintf(f, "\"/>\n");
                continue;
            }
            fprintf(f, "\">\n      <%s message=\"", t->kind == 1 ? "failure" : "error");
            xml_text(f, t->message);
            fprintf(f, "\" type=\"%s\">", t->kind == 1 ? "drift" : "error");
            if (t->body)
                xml_text(f, t->body);
            fprintf(f, "</%s>\n    </testcase>\n", t->kind == 1 ? "failure" : "error");
        }
        fprintf(f, "  </testsuite>\n");
    }
    fprintf(f, "</testsuites>\n");
    if (ferror(f)) {
        cp_atomic_abort(&a);
        return cp_cli_fail_msg(CP_EXIT_USAGE, "%s: cannot write the JUnit report", path);
    }
    if (cp_atomic_commit(&a, &err) != CP_OK)
        return cp_cli_fail(&err);
    return CP_EXIT_OK;
}

/* JSON of the items of case c (metadata included), parsed. */
static json_t *case_json(const cp_cli_batch *b, size_t c, char **text_out, cp_error *err)
{
    const cp_cli_bcase *bc = &b->cases[c];
    const cp_analysis **ptrs = calloc(bc->n_items ? bc->n_items : 1, sizeof *ptrs);
    cp_output_meta *meta = calloc(bc->n_items ? bc->n_items : 1, sizeof *meta);
    char *buf = NULL;
    size_t len = 0;
    FILE *mem = ptrs && meta ? open_memstream(&buf, &len) : NULL;
    json_t *root = NULL;
    if (!mem) {
        cp_error_set(err, CP_ERR_NOMEM, "out of memory");
    } else {
        for (size_t k = 0; k < bc->n_items; k++) {
            ptrs[k] = &b->items[bc->first + k].an;
            cp_cli_batch_meta(b, bc->first + k, &meta[k]);
        }
        cp_status st = cp_output_json_meta(mem, ptrs, meta, bc->n_items, CP_GIT_REV, err);
        fclose(mem);
        if (st == CP_OK) {
            json_error_t je;
            root = json_loadb(buf, len, 0, &je);
            if (!root)
                cp_error_set(err, CP_ERR_INTERNAL, "result JSON: %s", je.text);
        }
    }
    free(ptrs);
    free(meta);
    if (text_out && root)
        *text_out = buf;
    else
        free(buf);
    return root;
}

static int write_text_atomic(const char *path, const char *text, cp_cli_manifest *m)
{
    cp_atomic a;
    cp_error err;
    if (cp_atomic_begin(&a, path, &err) != CP_OK)
        return cp_cli_fail(&err);
    fputs(text, a.fp);
    if (ferror(a.fp)) {
        cp_atomic_abort(&a);
        return cp_cli_fail_msg(CP_EXIT_USAGE, "%s: cannot write", path);
    }
    if (cp_atomic_commit(&a, &err) != CP_OK)
        return cp_cli_fail(&err);
    cp_cli_manifest_add(m, path);
    return CP_EXIT_OK;
}

/* Render figure kind k of analysis an as PNG at path. */
static cp_status render_png(const cp_analysis *an, int k, const cp_style *style,
                            const cp_cairo_opts *co, const char *path, cp_error *err)
{
    cp_figure_kind kind;
    cp_figure_kind_parse(fig_kinds[k], &kind, NULL);
    const cp_analysis *one[1] = {an};
    cp_figure_opts o;
    cp_figure_opts_default(&o);
    o.style = style;
    o.overlay_linear = kind == CP_FIGURE_FORCE;
    cp_figure *fig;
    cp_status st = cp_figure_build(kind, one, 1, &o, &fig, err);
    if (st != CP_OK)
        return st;
    double w, h;
    cp_figure_default_size(kind, &w, &h);
    st = cp_cairo_write_opts(fig, path, w, h, co, err);
    cp_figure_free(fig);
    return st;
}

int cp_cmd_check(int argc, char **argv)
{
    cp_cli_case opt = {0};
    opt.many = 1;
    const char *baseline = NULL, *junit = NULL, *tol_path = NULL, *artifacts = "check-artifacts";
    const char *manifest = NULL, *style_name = NULL;
    double rtol = (double)NAN, atol = (double)NAN, dpi = 72.0, image_tol = 4.0;
    int update = 0, figures = 0, strict = 0;
    for (int i = 1; i < argc;) {
        const char *a = argv[i], *v;
        int bad;
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            help();
            return CP_EXIT_OK;
        }
        if (strcmp(a, "--update") == 0 || strcmp(a, "--figures") == 0 ||
            strcmp(a, "--strict") == 0) {
            if (a[2] == 'u')
                update = 1;
            else if (a[2] == 'f')
                figures = 1;
            else
                strict = 1;
            i++;
            continue;
        }
        if ((v = cp_cli_take("--baseline", argc, argv, &i, &bad)))
            baseline = v;
        else if (!bad && (v = cp_cli_take("--junit", argc, argv, &i, &bad)))
            junit = v;
        else if (!bad && (v = cp_cli_take("--tolerances", argc, argv, &i, &bad)))
            tol_path = v;
        else if (!bad && (v = cp_cli_take("--artifacts", argc, argv, &i, &bad)))
            artifacts = v;
        else if (!bad && (v = cp_cli_take("--manifest", argc, argv, &i, &bad)))
            manifest = v;
        else if (!bad && (v = cp_cli_take("--style", argc, argv, &i, &bad)))
            style_name = v;
        else if (!bad && (v = cp_cli_take("--rtol", argc, argv, &i, &bad))) {
            if (cp_cli_parse_double("check", "--rtol", v, &rtol) != 0 || rtol < 0)
                return cp_cli_usage("check", "--rtol: expected a number >= 0, found '%s'", v);
        } else if (!bad && (v = cp_cli_take("--atol", argc, argv, &i, &bad))) {
            if (cp_cli_parse_double("check", "--atol", v, &atol) != 0 || atol < 0)
                return cp_cli_usage("check", "--atol: expected a number >= 0, found '%s'", v);
        } else if (!bad && (v = cp_cli_take("--dpi", argc, argv, &i, &bad))) {
            if (cp_cli_parse_double("check", "--dpi", v, &dpi) != 0 || dpi < 10 || dpi > 600)
                return cp_cli_usage("check", "--dpi: expected 10 to 600, found '%s'", v);
        } else if (!bad && (v = cp_cli_take("--image-tol", argc, argv, &i, &bad))) {
            if (cp_cli_parse_double("check", "--image-tol", v, &image_tol) != 0 ||
                image_tol < 0)
                return cp_cli_usage("check", "--image-tol: expected an RMS >= 0, found '%s'",
                                    v);
        } else if (bad)
            return cp_cli_usage("check", "%s needs a value", a);
        else {
            int r = cp_cli_case_arg(&opt, argc, argv, &i);
            if (r < 0)
                return CP_EXIT_USAGE;
            if (r == 0)
                return cp_cli_usage("check", "unknown option '%s'", a);
        }
    }
    if (!baseline)
        return cp_cli_usage("check", "--baseline DIR is required");
    if (opt.n_cases == 0)
        return cp_cli_usage("check", "give at least one case file or directory");

    tolerances *tol = calloc(1, sizeof *tol);
    if (!tol)
        return cp_cli_fail_msg(CP_EXIT_FAILURE, "out of memory");
    tol->rtol = DEFAULT_RTOL;
    tol->atol = DEFAULT_ATOL;
    char tpath[CP_PATH_MAX];
    snprintf(tpath, sizeof tpath, "%s/tolerances.ini", baseline);
    int rc = load_tolerances(tol, tol_path ? tol_path : tpath, tol_path != NULL);
    if (rc != CP_EXIT_OK) {
        free(tol);
        return rc;
    }
    if (!isnan(rtol))
        tol->rtol = rtol;
    if (!isnan(atol))
        tol->atol = atol;
    cp_style style;
    cp_cairo_opts co;
    cp_cli_fig fo;
    cp_cli_fig_init(&fo);
    fo.style = style_name;
    fo.dpi = dpi;
    if ((rc = cp_cli_fig_resolve(&fo, "check", &style, &co)) != CP_EXIT_OK) {
        free(tol);
        return rc;
    }

    cp_error err;
    size_t made = 0;
    if (update && cp_make_dirs(baseline, &made, &err) != CP_OK) {
        free(tol);
        return cp_cli_fail(&err);
    }
    cp_cli_batch b;
    rc = cp_cli_batch_run(&b, &opt, NULL, "all", figures ? CP_SIM_HISTORY : 0, 1);
    if (rc != CP_EXIT_OK) {
        cp_remove_made_dirs(baseline, made); /* nothing was written into them */
        free(tol);
        return rc;
    }
    /* the baselines are named after the case files: no two alike */
    for (size_t i = 0; i < b.n_cases; i++)
        for (size_t j = 0; j < i; j++) {
            char s1[256], s2[256];
            if (strcmp(cp_cli_stem(b.cases[i].path, s1, sizeof s1),
                       cp_cli_stem(b.cases[j].path, s2, sizeof s2)) == 0) {
                cp_cli_batch_free(&b);
                free(tol);
                cp_remove_made_dirs(baseline, made);
                return cp_cli_fail_msg(CP_EXIT_USAGE,
                                       "check: %s and %s would share the baseline %s/%s.json; "
                                       "rename one",
                                       b.cases[j].path, b.cases[i].path, baseline, s1);
            }
        }

    suite *suites = calloc(b.n_cases, sizeof *suites);
    cp_cli_manifest m;
    cp_cli_manifest_init(&m);
    size_t n_pass = 0, n_fail = 0, n_err = 0, figs_pass = 0, figs_fail = 0;
    int worst = CP_EXIT_OK;
    cp_imgcmp_tol itol = CP_IMGCMP_TOL_DEFAULT;
    itol.block_rms = image_tol;
    for (size_t c = 0; suites && c < b.n_cases; c++) {
        cp_cli_bcase *bc = &b.cases[c];
        suite *su = &suites[c];
        snprintf(su->name, sizeof su->name, "%s", bc->path);
        cp_cli_stem(bc->path, su->stem, sizeof su->stem);
        char bpath[CP_PATH_MAX];
        snprintf(bpath, sizeof bpath, "%s/%s.json", baseline, su->stem);
        if (bc->status != CP_OK) {
            testcase *t = suite_add(su, "(case file)");
            if (t) {
                t->kind = 2;
                snprintf(t->message, sizeof t->message, "%s", bc->error);
            }
            printf("ERROR %s: %s\n", bc->path, bc->error);
            n_err++;
            if (cp_status_exit_code(bc->status) > worst)
                worst = cp_status_exit_code(bc->status);
            continue;
        }
        char *text = NULL;
        cp_error_clear(&err);
        json_t *got = case_json(&b, c, update ? &text : NULL, &err);
        if (!got) {
            cp_cli_fail(&err);
            worst = CP_EXIT_FAILURE;
            continue;
        }
        json_t *base = NULL;
        if (update) {
            int w = write_text_atomic(bpath, text, &m);
            free(text);
            if (w != CP_EXIT_OK && w > worst)
                worst = w;
            printf("UPDATED %s\n", bpath);
        } else {
            json_error_t je;
            base = json_load_file(bpath, 0, &je);
            if (!base) {
                char msg[600];
                snprintf(msg, sizeof msg, "%s: no readable baseline (%s); write it with --update",
                         bpath, je.text);
                testcase *t = suite_add(su, "(baseline)");
                if (t) {
                    t->kind = 2;
                    snprintf(t->message, sizeof t->message, "%s", msg);
                }
                printf("ERROR %s\n", msg);
                cp_cli_fail_msg(CP_EXIT_USAGE, "check: %s", msg);
                n_err++;
                worst = CP_EXIT_USAGE;
                json_decref(got);
                continue;
            }
        }
        json_t *gs = json_object_get(got, "scenarios"), *bs = base ? json_object_get(base, "scenarios") : NULL;
        for (size_t k = 0; k < bc->n_items; k++) {
            cp_cli_item *it = &b.items[bc->first + k];
            const char *name = it->input->name;
            testcase *t = suite_add(su, name);
            if (!t)
                continue;
            if (it->status != CP_OK) {
                t->kind = 2;
                snprintf(t->message, sizeof t->message, "%s", it->error);
                printf("ERROR %s %s: %s\n", su->stem, name, it->error);
                n_err++;
                if (worst < CP_EXIT_FAILURE)
                    worst = CP_EXIT_FAILURE;
                continue;
            }
            diffs d;
            memset(&d, 0, sizeof d);
            if (!update) {
                json_t *gv = json_array_get(gs, k), *bv = NULL;
                for (size_t j = 0; j < json_array_size(bs); j++) {
                    json_t *cand = json_array_get(bs, j);
                    const char *bn = json_string_value(json_object_get(cand, "name"));
                    if (bn && strcmp(bn, name) == 0)
                        bv = cand;
                }
                if (!bv)
                    diff_add(&d, "scenario %s: not in the baseline %s", name, bpath);
                else
                    compare(gv, bv, "", tol, &d);
            }
            if (strict) {
                size_t issues = cp_cli_strict_issues(&it->an, bc->path);
                if (issues)
                    diff_add(&d, "strict: %zu warning(s) or events a CI gate refuses (see the "
                                 "messages on standard error)",
                             issues);
            }
            if (d.total) {
                t->kind = 1;
                /* the message names the first fields; the body has them all */
                size_t o = (size_t)snprintf(t->message, sizeof t->message,
                                            "%zu field(s) differ from the baseline:", d.total);
                for (size_t l = 0; l < d.n && l < 6 && o < sizeof t->message; l++) {
                    const char *colon = strchr(d.lines[l], ':');
                    int len = colon ? (int)(colon - d.lines[l]) : (int)strlen(d.lines[l]);
                    o += (size_t)snprintf(t->message + o, sizeof t->message - o, "%s %.*s",
                                          l ? "," : "", len, d.lines[l]);
                }
                if (d.total > 6 && o < sizeof t->message)
                    snprintf(t->message + o, sizeof t->message - o, ", ...");
                t->body = join_lines(d.lines, d.n, d.total);
                printf("FAIL %s %s: %zu field(s) differ\n", su->stem, name, d.total);
                for (size_t l = 0; l < d.n; l++)
                    printf("  %s\n", d.lines[l]);
                n_fail++;
                if (worst < CP_EXIT_FAILURE)
                    worst = CP_EXIT_FAILURE;
            } else {
                if (!update)
                    printf("ok   %s %s (%zu fields)\n", su->stem, name, d.fields);
                n_pass++;
            }
            diffs_free(&d);

            if (!figures)
                continue;
            char dir[CP_PATH_MAX], adir[CP_PATH_MAX];
            snprintf(dir, sizeof dir, "%s/%s", baseline, su->stem);
            snprintf(adir, sizeof adir, "%s/%s", artifacts, su->stem);
            if (cp_make_dirs(update ? dir : adir, NULL, &err) != CP_OK) {
                cp_cli_fail(&err);
                worst = CP_EXIT_USAGE;
                continue;
            }
            for (int fk = 0; fk < N_FIG_KINDS; fk++) {
                char png[CP_PATH_MAX], bpng[CP_PATH_MAX], diff[CP_PATH_MAX + 8];
                char tname[CP_NAME_MAX + 32];
                snprintf(bpng, sizeof bpng, "%s/%s-%s.png", dir, name, fig_kinds[fk]);
                snprintf(png, sizeof png, "%s/%s-%s.png", update ? dir : adir, name,
                         fig_kinds[fk]);
                snprintf(diff, sizeof diff, "%s/%s-%s-diff.png", adir, name, fig_kinds[fk]);
                snprintf(tname, sizeof tname, "%s/%s", name, fig_kinds[fk]);
                testcase *ft = suite_add(su, tname);
                cp_error_clear(&err);
                if (render_png(&it->an, fk, &style, &co, png, &err) != CP_OK) {
                    if (ft) {
                        ft->kind = 2;
                        snprintf(ft->message, sizeof ft->message, "%s", err.msg);
                    }
                    printf("ERROR %s %s: %s\n", su->stem, tname, err.msg);
                    n_err++;
                    if (cp_status_exit_code(err.status) > worst)
                        worst = cp_status_exit_code(err.status);
                    continue;
                }
                cp_cli_manifest_add(&m, png);
                if (update)
                    continue;
                cp_imgcmp_result ir;
                struct stat sb;
                if (stat(bpng, &sb) != 0) {
                    if (ft) {
                        ft->kind = 2;
                        snprintf(ft->message, sizeof ft->message,
                                 "%s: no baseline image; write it with --update", bpng);
                    }
                    printf("ERROR %s: no baseline image\n", bpng);
                    n_err++;
                    worst = CP_EXIT_USAGE;
                    continue;
                }
                if (cp_imgcmp_files(png, bpng, itol, diff, &ir, &err) != CP_OK) {
                    if (ft) {
                        ft->kind = 2;
                        snprintf(ft->message, sizeof ft->message, "%s", err.msg);
                    }
                    n_err++;
                    worst = CP_EXIT_USAGE;
                    continue;
                }
                if (ir.match) {
                    figs_pass++;
                    continue;
                }
                figs_fail++;
                if (worst < CP_EXIT_FAILURE)
                    worst = CP_EXIT_FAILURE;
                if (ft) {
                    ft->kind = 1;
                    if (!ir.same_size)
                        snprintf(ft->message, sizeof ft->message,
                                 "image %s is %dx%d px, baseline %s %dx%d px", png, ir.w, ir.h,
                                 bpng, ir.base_w, ir.base_h);
                    else
                        snprintf(ft->message, sizeof ft->message,
                                 "image %s differs from baseline %s: whole-image RMS %.2f "
                                 "(tolerance %.2f), worst %d px block RMS %.2f at (%d, %d) "
                                 "(tolerance %.2f), %zu of %zu blocks over; diff image %s",
                                 png, bpng, ir.rms, itol.rms, itol.block, ir.worst, ir.worst_x,
                                 ir.worst_y, itol.block_rms, ir.bad_blocks, ir.blocks, diff);
                }
                if (ir.same_size)
                    cp_cli_manifest_add(&m, diff);
                printf("FAIL %s %s: %s\n", su->stem, tname, ft ? ft->message : "");
            }
        }
        json_decref(got);
        json_decref(base);
    }
    if (!update)
        printf("check: %zu scenario(s) within tolerance, %zu drifted, %zu could not be checked",
               n_pass, n_fail, n_err);
    else
        printf("check: baselines written for %zu scenario(s), %zu could not be run", n_pass,
               n_err);
    if (figures && !update)
        printf("; figures: %zu match, %zu differ", figs_pass, figs_fail);
    printf("\n");
    fflush(stdout);
    if (junit && suites) {
        int w = write_junit(junit, suites, b.n_cases);
        if (w != CP_EXIT_OK && w > worst)
            worst = w;
        else if (w == CP_EXIT_OK)
            cp_cli_manifest_add(&m, junit);
    }
    if (manifest) {
        int w = cp_cli_manifest_write(&m, manifest);
        if (w != CP_EXIT_OK && w > worst)
            worst = w;
    }
    for (size_t c = 0; suites && c < b.n_cases; c++) {
        for (size_t k = 0; k < suites[c].n; k++)
            free(suites[c].tc[k].body);
        free(suites[c].tc);
    }
    free(suites);
    cp_cli_manifest_free(&m);
    cp_cli_batch_free(&b);
    free(tol);
    return worst;
}
