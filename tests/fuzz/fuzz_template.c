/*
 * fuzz_template.c — libFuzzer harness of the report template parser
 * (report.h): any text parses or fails with "name:line: message", and a
 * parsed template's cost check answers for any number of scenarios.
 */
#include "fuzz/fuzz_input.h"

#include "crashpulse/report.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = malloc(size + 1);
    if (!text)
        return 0;
    memcpy(text, data, size);
    text[size] = '\0';
    cp_report_template *t = NULL;
    cp_error err;
    if (cp_report_template_parse(text, "fuzz.tmpl", &t, &err) == CP_OK) {
        FUZZ_CHECK(t != NULL, "parsed without a template");
        static const size_t n[] = {1, 13, 100000};
        for (size_t k = 0; k < 3; k++)
            if (cp_report_template_check(t, n[k], &err) != CP_OK)
                FUZZ_CHECK(strncmp(err.msg, "fuzz.tmpl", 9) == 0, "message without the file: %s",
                           err.msg);
        cp_report_template_free(t);
    } else {
        FUZZ_CHECK(t == NULL, "failed but returned a template");
        FUZZ_CHECK(strncmp(err.msg, "fuzz.tmpl", 9) == 0, "message without the file: %s",
                   err.msg);
    }
    free(text);
    return 0;
}
