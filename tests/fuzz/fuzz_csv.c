/*
 * fuzz_csv.c — libFuzzer harness of the CSV column reader (csvcols.h) that
 * measured traces and overlays read: any text parses into a table whose
 * every cell is a finite number and whose every row has its file line, or
 * fails with a message.
 */
#include "fuzz/fuzz_input.h"

#include <math.h>

#include "crashpulse/csvcols.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    cp_csv_table t;
    cp_error err;
    cp_status st = cp_csv_parse((const char *)data, size, "fuzz.csv", &t, &err);
    if (st != CP_OK) {
        FUZZ_CHECK(err.msg[0] != '\0', "an error without a message");
        return 0;
    }
    FUZZ_CHECK(t.ncol >= 1 && t.ncol <= CP_CSV_MAX_COLS, "%zu columns", t.ncol);
    for (size_t r = 0; r < t.nrow; r++) {
        FUZZ_CHECK(t.line[r] > t.header_line, "row %zu at line %d, header at %d", r, t.line[r],
                   t.header_line);
        for (size_t c = 0; c < t.ncol; c++)
            FUZZ_CHECK(isfinite(t.col[c].v[r]), "column %zu row %zu is %g", c, r,
                       t.col[c].v[r]);
    }
    cp_csv_free(&t);
    return 0;
}
