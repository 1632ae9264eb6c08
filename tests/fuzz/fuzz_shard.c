/*
 * fuzz_shard.c — libFuzzer harness of the Monte Carlo shard reader and
 * merge (mcoutput.h, cp_mc_shards_merge, what `crashpulse merge` runs):
 * the input is shard files (fuzz_files.h: the first named s0.shard unless
 * the input names it, then "=== NAME" and each further file), merged in
 * that order. So that mutations reach the payload rather than stop at its
 * digest, the harness writes each file's "payload BYTES SHA256" line (the
 * sixth) with the length and SHA-256 of what follows it, unless the file's
 * name ends in ".raw". A merge either fails with a message or gives every
 * scenario whole (samples 0 to spec.samples) and summarised, its counts
 * adding up.
 */
#include "fuzz/fuzz_files.h"

#include <openssl/evp.h>

#include "crashpulse/mcoutput.h"
#include "crashpulse/montecarlo.h"

/* buf (len bytes) with its payload line made to match the payload, into
 * a malloc'd copy (*out_len); NULL when it has fewer than six lines. */
static unsigned char *fix_digest(const uint8_t *buf, size_t len, size_t *out_len)
{
    const uint8_t *p = buf, *end = buf + len;
    for (int k = 0; k < 5; k++) {
        const uint8_t *nl = memchr(p, '\n', (size_t)(end - p));
        if (!nl)
            return NULL;
        p = nl + 1;
    }
    const uint8_t *line = p, *nl = memchr(p, '\n', (size_t)(end - p));
    if (!nl || (size_t)(nl - line) < 8 || memcmp(line, "payload ", 8) != 0)
        return NULL;
    const uint8_t *pay = nl + 1;
    size_t plen = (size_t)(end - pay);
    unsigned char md[EVP_MAX_MD_SIZE];
    unsigned md_len = 0;
    if (EVP_Digest(pay, plen, md, &md_len, EVP_sha256(), NULL) != 1 || md_len != 32)
        return NULL;
    char hdr[128];
    int w = snprintf(hdr, sizeof hdr, "payload %zu ", plen);
    for (unsigned i = 0; i < 32; i++)
        w += snprintf(hdr + w, sizeof hdr - (size_t)w, "%02x", md[i]);
    hdr[w++] = '\n';
    size_t head = (size_t)(line - buf);
    unsigned char *out = malloc(head + (size_t)w + plen + 1);
    if (!out)
        return NULL;
    memcpy(out, buf, head);
    memcpy(out + head, hdr, (size_t)w);
    memcpy(out + head + (size_t)w, pay, plen);
    *out_len = head + (size_t)w + plen;
    return out;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_files fs;
    fuzz_files_split(data, size, "s0.shard", &fs);
    unsigned char *fixed[FUZZ_MAX_FILES] = {0};
    for (size_t i = 0; i < fs.n; i++) {
        size_t nl = strlen(fs.f[i].name), fl = 0;
        if (nl > 4 && strcmp(fs.f[i].name + nl - 4, ".raw") == 0)
            continue;
        if ((fixed[i] = fix_digest(fs.f[i].data, fs.f[i].len, &fl)) != NULL) {
            fs.f[i].data = fixed[i];
            fs.f[i].len = fl;
        }
    }
    if (fuzz_files_write(&fs) == 0) {
        const char *paths[FUZZ_MAX_FILES];
        for (size_t i = 0; i < fs.n; i++)
            paths[i] = fs.path[i];
        cp_mc_result *res = NULL;
        size_t n = 0;
        cp_error err;
        cp_error_clear(&err);
        if (cp_mc_shards_merge(paths, fs.n, &res, &n, &err) != CP_OK) {
            FUZZ_CHECK(err.msg[0] != '\0', "merge: an error without a message");
            FUZZ_CHECK(res == NULL && n == 0, "merge failed with %zu results", n);
        } else {
            FUZZ_CHECK(res != NULL && n >= 1, "merge: %zu results", n);
            for (size_t s = 0; s < n; s++) {
                const cp_mc_result *r = &res[s];
                FUZZ_CHECK(r->spec.samples >= 1 && r->samples.first == 0 &&
                               r->samples.count == (size_t)r->spec.samples,
                           "scenario %zu: samples %llu + %zu of %ld", s,
                           (unsigned long long)r->samples.first, r->samples.count,
                           r->spec.samples);
                FUZZ_CHECK(r->summary != NULL, "scenario %zu not summarised", s);
                const cp_mc_summary *m = r->summary;
                size_t failed = 0;
                for (int k = 0; k < CP_MC_FAIL_COUNT; k++)
                    failed += m->failed[k];
                FUZZ_CHECK(m->total == r->samples.count && m->n_ok + failed == m->total,
                           "scenario %zu: %zu samples, %zu ok, %zu failed", s, m->total,
                           m->n_ok, failed);
            }
            for (size_t s = 0; s < n; s++)
                cp_mc_result_free(&res[s]);
            free(res);
        }
    }
    fuzz_files_remove(&fs);
    for (size_t i = 0; i < FUZZ_MAX_FILES; i++)
        free(fixed[i]);
    return 0;
}
