/* testutil.h — helpers shared by the test programs (cmocka). */
#ifndef CP_TESTUTIL_H
#define CP_TESTUTIL_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

/* Assert |got - want| <= rel * |want| (or <= rel when want == 0), printing
 * both values and the relative error on failure. */
#define assert_rel(got, want, rel) cp_assert_rel((got), (want), (rel), #got, __FILE__, __LINE__)
/* Assert |got - want| <= tol. */
#define assert_near(got, want, tol) cp_assert_near((got), (want), (tol), #got, __FILE__, __LINE__)

void cp_assert_rel(double got, double want, double rel, const char *expr,
                   const char *file, int line);
void cp_assert_near(double got, double want, double tol, const char *expr,
                    const char *file, int line);

/* Run a shell command built by the test from fixed text and test-controlled
 * paths only; return everything it wrote to stdout (caller frees) and, if
 * exit_status is not NULL, its exit status (-1 if it did not exit). */
char *cp_test_run(const char *cmd, int *exit_status);

/* As cp_test_run, with standard error kept apart: *err_text (caller frees)
 * receives everything the command wrote there. cmd must not redirect
 * standard error itself. */
char *cp_test_run_split(const char *cmd, int *exit_status, char **err_text);

/* Run a checking tool (pdftotext, pdffonts, pdfinfo, pdfimages, pdftoppm,
 * qpdf, ...) on a file and return its standard output (caller frees). The
 * test fails, printing the command, its exit status and its standard error,
 * unless the tool exits 0 and writes nothing to standard error: a warning
 * from a reader is a defect of the file it read. */
#define cp_test_tool(cmd) cp_test_tool_at((cmd), __FILE__, __LINE__)
char *cp_test_tool_at(const char *cmd, const char *file, int line);

/* Run pdffonts on pdf (through cp_test_tool: exit 0, no warning) and
 * assert that every font is embedded, subset and has a ToUnicode map (the
 * emb, sub and uni columns say "yes"); when name_has is not NULL every font name contains it, when
 * encoding is not NULL every font has that encoding. Returns the number of
 * fonts. */
int cp_test_pdf_fonts(const char *pdf, const char *name_has, const char *encoding);

/* Assert that the files at paths a and b exist and hold the same bytes. */
void cp_test_assert_same_bytes(const char *a, const char *b);

/* Whole file as a malloc'd buffer (caller frees), or NULL; a NUL byte
 * follows its *len bytes, so that text can be read as a C string. */
unsigned char *cp_test_slurp(const char *path, size_t *len);

/* Directory of the source tree's tests/ (for data files), from the build. */
const char *cp_test_dir(void);
/* Path of the crashpulse binary under test ($CP_BIN, else build/crashpulse). */
const char *cp_test_bin(void);

#endif
