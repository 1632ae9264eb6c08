/*
 * replay.c — `make test` runs each fuzz harness, built with the ordinary
 * compiler and no libFuzzer, on every input kept for it: the crashes found
 * by fuzzing (tests/fuzz/regressions/NAME/) and its seeds
 * (tests/fuzz/seeds/NAME/). A harness that aborts fails the test program;
 * under make test-asan and make test-valgrind the same inputs also meet
 * the sanitizers and valgrind. FUZZ_NAME is defined by the Makefile.
 */
#include "support/testutil.h"

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz/fuzz_input.h"

#ifndef FUZZ_NAME
#error "FUZZ_NAME must name the harness"
#endif

/* Run the harness on every regular file of tests/fuzz/SUB/FUZZ_NAME;
 * returns how many. */
static size_t replay_dir(const char *sub)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/fuzz/%s/%s", cp_test_dir(), sub, FUZZ_NAME);
    DIR *d = opendir(path);
    if (!d)
        return 0;
    /* in name order, so that a failure is reproducible from the log */
    char **names = NULL;
    size_t n = 0, cap = 0;
    struct dirent *de;
    while ((de = readdir(d))) {
        if (de->d_name[0] == '.' || strcmp(de->d_name, "README.md") == 0)
            continue;
        if (n == cap) {
            cap = cap ? 2 * cap : 16;
            names = realloc(names, cap * sizeof *names);
            assert_non_null(names);
        }
        names[n] = strdup(de->d_name);
        assert_non_null(names[n]);
        n++;
    }
    closedir(d);
    for (size_t i = 1; i < n; i++)
        for (size_t j = i; j > 0 && strcmp(names[j - 1], names[j]) > 0; j--) {
            char *t = names[j];
            names[j] = names[j - 1];
            names[j - 1] = t;
        }
    for (size_t i = 0; i < n; i++) {
        char file[8192];
        snprintf(file, sizeof file, "%s/%s", path, names[i]);
        size_t len = 0;
        unsigned char *data = cp_test_slurp(file, &len);
        if (!data)
            fail_msg("cannot read %s", file);
        print_message("replay %s %s/%s\n", FUZZ_NAME, sub, names[i]);
        LLVMFuzzerTestOneInput(data, len);
        free(data);
        free(names[i]);
    }
    free(names);
    return n;
}

static void regressions_replay(void **state)
{
    (void)state;
    size_t n = replay_dir("regressions") + replay_dir("seeds");
    print_message("%s: %zu inputs replayed\n", FUZZ_NAME, n);
    assert_true(n > 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(regressions_replay)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
