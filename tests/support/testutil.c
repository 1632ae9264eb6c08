/* testutil.c — see testutil.h. */
#include "support/testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

void cp_assert_rel(double got, double want, double rel, const char *expr,
                   const char *file, int line)
{
    double scale = want != 0.0 ? fabs(want) : 1.0;
    double err = fabs(got - want) / scale;
    if (!(err <= rel)) {
        print_error("%s = %.10g, expected %.10g (relative error %.3g > %.3g)\n",
                    expr, got, want, err, rel);
        _fail(file, line);
    }
}

void cp_assert_near(double got, double want, double tol, const char *expr,
                    const char *file, int line)
{
    if (!(fabs(got - want) <= tol)) {
        print_error("%s = %.10g, expected %.10g +- %.3g\n", expr, got, want, tol);
        _fail(file, line);
    }
}

const char *cp_test_dir(void)
{
    const char *d = getenv("CP_TEST_DIR");
    return d ? d : "tests";
}

const char *cp_test_bin(void)
{
    const char *b = getenv("CP_BIN");
    return b ? b : "build/crashpulse";
}

char *cp_test_run(const char *cmd, int *exit_status)
{
    FILE *p = popen(cmd, "r");
    assert_non_null(p);
    size_t cap = 1 << 16, n = 0, got;
    char *out = malloc(cap);
    assert_non_null(out);
    while ((got = fread(out + n, 1, cap - 1 - n, p)) > 0) {
        n += got;
        if (n + 1 >= cap) {
            cap *= 2;
            out = realloc(out, cap);
            assert_non_null(out);
        }
    }
    out[n] = '\0';
    int st = pclose(p);
    if (exit_status)
        *exit_status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return out;
}

char *cp_test_run_split(const char *cmd, int *exit_status, char **err_text)
{
    char path[] = "/tmp/cp_test_stderr_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    close(fd);
    size_t n = strlen(cmd) + sizeof path + 16;
    char *full = malloc(n);
    assert_non_null(full);
    snprintf(full, n, "{ %s\n} 2>'%s'", cmd, path);
    char *out = cp_test_run(full, exit_status);
    free(full);
    size_t len = 0;
    unsigned char *e = cp_test_slurp(path, &len);
    unlink(path);
    assert_non_null(e);
    char *text = realloc(e, len + 1);
    assert_non_null(text);
    text[len] = '\0';
    *err_text = text;
    return out;
}

char *cp_test_tool_at(const char *cmd, const char *file, int line)
{
    int st;
    char *err_text;
    char *out = cp_test_run_split(cmd, &st, &err_text);
    if (st != 0 || err_text[0] != '\0') {
        print_error("%s\n  exit status %d, standard error:\n%s%s", cmd, st, err_text,
                    err_text[0] ? "" : "(empty)\n");
        free(err_text);
        free(out);
        _fail(file, line);
        return NULL;
    }
    free(err_text);
    return out;
}

unsigned char *cp_test_slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    size_t cap = 1 << 16, n = 0, got;
    unsigned char *buf = malloc(cap);
    assert_non_null(buf);
    while ((got = fread(buf + n, 1, cap - n, f)) > 0) {
        n += got;
        if (n == cap) {
            cap *= 2;
            buf = realloc(buf, cap);
            assert_non_null(buf);
        }
    }
    fclose(f);
    buf[n] = '\0'; /* n < cap here: text readers (strstr, json_loads) stop at it */
    if (len)
        *len = n;
    return buf;
}

int cp_test_pdf_fonts(const char *pdf, const char *name_has, const char *encoding)
{
    char cmd[4200];
    snprintf(cmd, sizeof cmd, "pdffonts '%s'", pdf);
    char *out = cp_test_tool(cmd);
    int fonts = 0, line_no = 0;
    char *save = NULL;
    for (char *l = strtok_r(out, "\n", &save); l; l = strtok_r(NULL, "\n", &save)) {
        if (line_no++ < 2)
            continue; /* the header and the ---- rule */
        /* columns: name, type (may hold spaces), encoding, emb, sub, uni,
         * object number, generation: read the last six words */
        const char *w[64];
        int n = 0;
        char *save2 = NULL;
        for (char *t = strtok_r(l, " ", &save2); t && n < 64; t = strtok_r(NULL, " ", &save2))
            w[n++] = t;
        assert_true(n >= 7);
        assert_string_equal(w[n - 5], "yes"); /* emb */
        assert_string_equal(w[n - 4], "yes"); /* sub */
        assert_string_equal(w[n - 3], "yes"); /* uni */
        if (encoding)
            assert_string_equal(w[n - 6], encoding);
        if (name_has)
            assert_non_null(strstr(w[0], name_has));
        fonts++;
    }
    free(out);
    return fonts;
}

void cp_test_assert_same_bytes(const char *a, const char *b)
{
    size_t na = 0, nb = 0;
    unsigned char *da = cp_test_slurp(a, &na), *db = cp_test_slurp(b, &nb);
    assert_non_null(da);
    assert_non_null(db);
    assert_int_equal(na, nb);
    assert_memory_equal(da, db, na);
    free(da);
    free(db);
}
