/*
 * fuzz_case.c — libFuzzer harness of the case file reader (caseio.h) with
 * command-line overrides: any input either loads, with every case valid,
 * or fails with a message; never a crash, a leak or undefined behaviour.
 * Input format: fuzz_input.h.
 */
#include "fuzz/fuzz_input.h"

#include <math.h>

#include "crashpulse/caseio.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_case_input in;
    if (fuzz_case_split(data, size, &in) != 0)
        return 0;
    static const char *const selects[] = {NULL, "s", CP_CASESET_BASE_ONLY};
    for (size_t k = 0; k < 3; k++) {
        cp_caseset cs;
        cp_error err;
        cp_status st = cp_caseset_load_text(&cs, "fuzz.ini", in.text, in.len, in.sets,
                                            in.n_sets, selects[k], &err);
        if (st != CP_OK) {
            FUZZ_CHECK(err.msg[0] != '\0', "an error without a message (status %d)", (int)st);
            FUZZ_CHECK(cs.n == 0 && cs.cases == NULL, "a failed load left cases");
            continue;
        }
        FUZZ_CHECK(cs.n >= 1, "a loaded set without its base case");
        for (size_t i = 0; i < cs.n; i++) {
            FUZZ_CHECK(cp_case_validate(&cs.cases[i], &err) == CP_OK,
                       "case %zu loaded but invalid: %s", i, err.msg);
            char *canon;
            size_t len;
            FUZZ_CHECK(cp_case_canonical(&cs.cases[i], &canon, &len, &err) == CP_OK,
                       "no canonical text: %s", err.msg);
            FUZZ_CHECK(strlen(canon) == len, "canonical text holds a NUL");
            free(canon);
        }
        for (size_t i = 0; i < cs.n_overrides; i++)
            FUZZ_CHECK(cs.overrides[i].case_index < cs.n, "override of a case not loaded");
        cp_caseset_free(&cs);
    }
    fuzz_case_free(&in);
    return 0;
}
