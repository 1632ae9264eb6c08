/*
 * fuzz_mme.c — libFuzzer harness of the ISO-MME trace reader (traceio.h):
 * the input is a test's files (fuzz_files.h: the first is a .chn channel
 * list, named t.chn unless the input names it, or a NAME.mme with
 * "=== Channel/NAME.chn"; then the channel files, "=== t.001" or
 * "=== Channel/NAME.001"). The first file is opened and, when it is a
 * .mme, the test folder too; each is checked by fuzz_trace_check.
 */
#include "fuzz/fuzz_files.h"
#include "fuzz/fuzz_trace.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_files fs;
    fuzz_files_split(data, size, "t.chn", &fs);
    if (fuzz_files_write(&fs) == 0) {
        size_t nl = strlen(fs.f[0].name);
        int mme = nl > 4 && (strcmp(fs.f[0].name + nl - 4, ".mme") == 0 ||
                             strcmp(fs.f[0].name + nl - 4, ".chn") == 0);
        fuzz_trace_check(fs.path[0], mme ? (int)CP_TRACE_MME : -1);
        if (nl > 4 && strcmp(fs.f[0].name + nl - 4, ".mme") == 0)
            fuzz_trace_check(fuzz_dir(), (int)CP_TRACE_MME);
    }
    fuzz_files_remove(&fs);
    return 0;
}
