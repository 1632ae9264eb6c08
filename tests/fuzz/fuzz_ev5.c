/*
 * fuzz_ev5.c — libFuzzer harness of the NHTSA EV5 trace reader
 * (traceio.h): the input is a test's files (fuzz_files.h: the .EV5 text
 * first, named t.EV5 unless the input names it, then "=== t.NNN" and each
 * channel file), opened and checked by fuzz_trace_check. A test that opens
 * from a file named *.EV5 must be read as EV5.
 */
#include "fuzz/fuzz_files.h"
#include "fuzz/fuzz_trace.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_files fs;
    fuzz_files_split(data, size, "t.EV5", &fs);
    if (fuzz_files_write(&fs) == 0) {
        size_t nl = strlen(fs.f[0].name);
        int ev5 = nl > 4 && strcmp(fs.f[0].name + nl - 4, ".EV5") == 0;
        fuzz_trace_check(fs.path[0], ev5 ? (int)CP_TRACE_EV5 : -1);
    }
    fuzz_files_remove(&fs);
    return 0;
}
