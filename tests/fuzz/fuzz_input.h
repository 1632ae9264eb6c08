/*
 * fuzz_input.h — what the fuzz harnesses share: splitting a fuzzer's input
 * into the command-line overrides and the text of a case file, and a check
 * that aborts with a message (libFuzzer reports an abort as a crash and
 * keeps the input). Header only, so each harness is one file.
 *
 * Case input format: any number of leading lines "--set KEY=VALUE", then
 * the case file's text. A harness for a new parser follows fuzz_units.c:
 * one file tests/fuzz/fuzz_NAME.c defining LLVMFuzzerTestOneInput, its name
 * added to FUZZ_HARNESSES in the Makefile, seeds in tests/fuzz/seeds/NAME/
 * or listed in tests/fuzz/NAME.seeds, crashes kept in
 * tests/fuzz/regressions/NAME/.
 */
#ifndef CP_FUZZ_INPUT_H
#define CP_FUZZ_INPUT_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define FUZZ_MAX_SETS 16

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

typedef struct fuzz_case_input {
    char *buf;                      /* owned copy of the input, NUL-terminated */
    const char *sets[FUZZ_MAX_SETS];
    size_t n_sets;
    const char *text;               /* the case file's text, inside buf */
    size_t len;
} fuzz_case_input;

/* Split data; returns 0, or -1 when out of memory. */
static inline int fuzz_case_split(const uint8_t *data, size_t size, fuzz_case_input *in)
{
    memset(in, 0, sizeof *in);
    in->buf = malloc(size + 1);
    if (!in->buf)
        return -1;
    memcpy(in->buf, data, size);
    in->buf[size] = '\0';
    char *p = in->buf, *end = in->buf + size;
    while (in->n_sets < FUZZ_MAX_SETS && (size_t)(end - p) > 6 && memcmp(p, "--set ", 6) == 0) {
        char *nl = memchr(p, '\n', (size_t)(end - p));
        if (!nl)
            break;
        *nl = '\0';
        in->sets[in->n_sets++] = p + 6;
        p = nl + 1;
    }
    in->text = p;
    in->len = (size_t)(end - p);
    return 0;
}

static inline void fuzz_case_free(fuzz_case_input *in)
{
    free(in->buf);
    in->buf = NULL;
}

#define FUZZ_CHECK(cond, ...)                                                          \
    do {                                                                               \
        if (!(cond)) {                                                                 \
            fprintf(stderr, "fuzz: %s:%d: check failed: %s: ", __FILE__, __LINE__,     \
                    #cond);                                                            \
            fprintf(stderr, __VA_ARGS__);                                              \
            fputc('\n', stderr);                                                       \
            abort();                                                                   \
        }                                                                              \
    } while (0)

#endif
