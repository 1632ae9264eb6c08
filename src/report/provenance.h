/*
 * provenance.h — what a signed report must say about where its numbers
 * came from: SHA-256 of the input files (OpenSSL libcrypto, EVP), and the
 * report date taken from SOURCE_DATE_EPOCH for reproducible builds.
 * Private to the report layer.
 */
#ifndef CP_REPORT_PROVENANCE_H
#define CP_REPORT_PROVENANCE_H

#include <stddef.h>
#include <time.h>

#include "crashpulse/status.h"

/* Lower-case hex SHA-256 of data into hex (65 bytes with the NUL). On a
 * libcrypto failure hex is "unavailable". */
void cp_prov_sha256_hex(const unsigned char *data, size_t len, char hex[65]);
/* SHA-256 of a file's bytes; CP_ERR_IO when it cannot be read. */
cp_status cp_prov_sha256_file(const char *path, char hex[65], cp_error *err);

/* SOURCE_DATE_EPOCH when set to a valid non-negative integer (*from_env 1),
 * else today at 00:00 UTC (*from_env 0). */
time_t cp_prov_report_date(int *from_env);
/* "2024-05-01" (UTC) into buf. */
char *cp_prov_date_text(time_t t, char *buf, size_t n);

#endif
