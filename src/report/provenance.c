/* provenance.c — SHA-256 of inputs and the report date (provenance.h). */
#include "report/provenance.h"

#include <errno.h>
#include <limits.h>
#include <openssl/evp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void cp_prov_sha256_hex(const unsigned char *data, size_t len, char hex[65])
{
    unsigned char md[EVP_MAX_MD_SIZE];
    unsigned int md_len = 0;
    snprintf(hex, 65, "unavailable");
    EVP_MD_CTX *ctx = EVP_MD_CTX_new();
    if (!ctx)
        return;
    int good = EVP_DigestInit_ex(ctx, EVP_sha256(), NULL) == 1 &&
               EVP_DigestUpdate(ctx, data, len) == 1 &&
               EVP_DigestFinal_ex(ctx, md, &md_len) == 1 && md_len == 32;
    EVP_MD_CTX_free(ctx);
    if (!good)
        return;
    for (unsigned i = 0; i < 32; i++)
        snprintf(hex + 2 * i, 3, "%02x", md[i]);
}

cp_status cp_prov_sha256_file(const char *path, char hex[65], cp_error *err)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return cp_error_set(err, CP_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    EVP_MD_CTX *ctx = EVP_MD_CTX_new();
    int good = ctx && EVP_DigestInit_ex(ctx, EVP_sha256(), NULL) == 1;
    unsigned char buf[65536];
    size_t n;
    while (good && (n = fread(buf, 1, sizeof buf, f)) > 0)
        good = EVP_DigestUpdate(ctx, buf, n) == 1;
    int read_err = ferror(f);
    fclose(f);
    unsigned char md[EVP_MAX_MD_SIZE];
    unsigned int md_len = 0;
    if (good)
        good = EVP_DigestFinal_ex(ctx, md, &md_len) == 1 && md_len == 32;
    EVP_MD_CTX_free(ctx);
    if (read_err)
        return cp_error_set(err, CP_ERR_IO, "%s: read error", path);
    if (!good)
        return cp_error_set(err, CP_ERR_INTERNAL, "%s: SHA-256 failed in libcrypto", path);
    for (unsigned i = 0; i < 32; i++)
        snprintf(hex + 2 * i, 3, "%02x", md[i]);
    return CP_OK;
}

time_t cp_prov_report_date(int *from_env)
{
    /* reproducible-builds.org: SOURCE_DATE_EPOCH is a decimal count of
     * seconds since 1970-01-01 00:00 UTC. */
    const char *s = getenv("SOURCE_DATE_EPOCH");
    if (s && *s) {
        char *end;
        errno = 0;
        long long v = strtoll(s, &end, 10);
        if (!*end && errno == 0 && v >= 0 && v <= 253402300799LL) {
            if (from_env)
                *from_env = 1;
            return (time_t)v;
        }
    }
    if (from_env)
        *from_env = 0;
    time_t now = time(NULL);
    return now - now % 86400;
}

char *cp_prov_date_text(time_t t, char *buf, size_t n)
{
    struct tm tm;
    if (!gmtime_r(&t, &tm))
        snprintf(buf, n, "unknown date");
    else
        snprintf(buf, n, "%04d-%02d-%02d", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday);
    return buf;
}
