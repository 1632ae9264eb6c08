/* shard.c — shard files of a Monte Carlo run split across processes, and
 * their merge (mcoutput.h).
 *
 * A shard file is a few text lines followed by a binary payload:
 *
 *     crashpulse-mc-shard 2
 *     crashpulse VERSION
 *     run SHA256           identity of the run (cp_mc_run_id)
 *     shard I N            0-based index of N
 *     scenarios K
 *     payload BYTES SHA256 length and digest of what follows
 *     <payload>
 *
 * The payload holds, per scenario, its name, title, g, spec (inputs with
 * their distributions), tornado runs and the samples of the shard's range
 * (each with its failure, how its collision ended and whether the bumpers
 * met again: cp_mc_samples.info, new in format 2), numbers as IEEE 754 doubles written little-endian byte by byte, so the
 * merge restores every value bit for bit on any machine. The digest
 * catches a truncated or damaged file.
 */
#include "crashpulse/mcoutput.h"

#include <openssl/evp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "crashpulse/caseio.h"
#include "crashpulse/fileio.h"

#ifndef CP_VERSION
#define CP_VERSION "unknown"
#endif

#define SH_MAGIC "crashpulse-mc-shard 2"
#define SH_MAGIC_PREFIX "crashpulse-mc-shard "

void cp_mc_shard_range(size_t total, unsigned index, unsigned count, size_t *first, size_t *n)
{
    /* floor(total i / count): every shard within one sample of the others */
    size_t a = (size_t)(((unsigned long long)total * index) / count);
    size_t b = (size_t)(((unsigned long long)total * (index + 1u)) / count);
    *first = a;
    *n = b - a;
}

static void sh_hex(const unsigned char *md, char out[65])
{
    static const char hx[] = "0123456789abcdef";
    for (int i = 0; i < 32; i++) {
        out[2 * i] = hx[md[i] >> 4];
        out[2 * i + 1] = hx[md[i] & 15];
    }
    out[64] = '\0';
}

/* ---- writing --------------------------------------------------------------------- */

typedef struct sh_writer {
    FILE *f;          /* NULL: only count */
    EVP_MD_CTX *md;
    size_t n;
    int bad;
} sh_writer;

static void sw_bytes(sh_writer *w, const void *p, size_t n)
{
    w->n += n;
    if (w->md && EVP_DigestUpdate(w->md, p, n) != 1)
        w->bad = 1;
    if (w->f && n && fwrite(p, 1, n, w->f) != n)
        w->bad = 1;
}

static void sw_u64(sh_writer *w, uint64_t v)
{
    unsigned char b[8];
    for (int i = 0; i < 8; i++)
        b[i] = (unsigned char)(v >> (8 * i));
    sw_bytes(w, b, 8);
}

static void sw_u8(sh_writer *w, unsigned v)
{
    unsigned char b = (unsigned char)v;
    sw_bytes(w, &b, 1);
}

static void sw_f64(sh_writer *w, double v)
{
    uint64_t u;
    memcpy(&u, &v, sizeof u);
    sw_u64(w, u);
}

static void sw_str(sh_writer *w, const char *s)
{
    size_t n = strlen(s);
    sw_u64(w, n);
    sw_bytes(w, s, n);
}

static void sw_result(sh_writer *w, const cp_mc_result *r)
{
    sw_str(w, r->name);
    sw_str(w, r->title);
    sw_f64(w, r->g);
    sw_f64(w, r->t_end);
    sw_f64(w, r->exp_a);
    sw_f64(w, r->exp_b);
    sw_f64(w, r->exp_c);
    const cp_unc_spec *u = &r->spec;
    sw_u64(w, (uint64_t)u->samples);
    sw_u64(w, u->seed);
    sw_u8(w, (unsigned)u->target_mode);
    sw_u8(w, (unsigned)r->sobol);
    sw_u64(w, u->n);
    for (size_t i = 0; i < u->n; i++) {
        const cp_unc_input *in = &u->in[i];
        sw_u64(w, (uint64_t)in->key);
        sw_str(w, in->text);
        sw_u64(w, (uint64_t)in->line);
        sw_u64(w, (uint64_t)in->dist.kind);
        for (int k = 0; k < 3; k++)
            sw_f64(w, in->dist.p[k]);
        sw_u8(w, (unsigned)in->dist.truncated);
        sw_f64(w, in->dist.lo);
        sw_f64(w, in->dist.hi);
        sw_f64(w, in->dist.u_lo);
        sw_f64(w, in->dist.u_hi);
    }
    const cp_mc_tornado *t = &r->tornado;
    for (size_t i = 0; i < u->n; i++) {
        sw_f64(w, t->in_base[i]);
        sw_f64(w, t->in_lo[i]);
        sw_f64(w, t->in_hi[i]);
    }
    for (int o = 0; o < CP_MC_NOUT; o++)
        sw_f64(w, t->base[o]);
    sw_u8(w, t->base_fail);
    sw_u8(w, t->base_info);
    for (size_t i = 0; i < u->n; i++) {
        for (int o = 0; o < CP_MC_NOUT; o++) {
            sw_f64(w, t->lo[i][o]);
            sw_f64(w, t->hi[i][o]);
        }
        sw_u8(w, t->lo_fail[i]);
        sw_u8(w, t->hi_fail[i]);
        sw_u8(w, t->lo_info[i]);
        sw_u8(w, t->hi_info[i]);
    }
    const cp_mc_samples *s = &r->samples;
    sw_u64(w, s->first);
    sw_u64(w, s->count);
    size_t ns = (s->n_in + 1) * CP_MC_NOUT;
    for (size_t i = 0; i < s->count && !w->bad; i++) {
        sw_u8(w, s->fail[i]);
        sw_u8(w, s->info[i]);
        for (size_t k = 0; k < s->n_in; k++)
            sw_f64(w, s->in[i * s->n_in + k]);
        for (int o = 0; o < CP_MC_NOUT; o++)
            sw_f64(w, s->out[i * CP_MC_NOUT + (size_t)o]);
        if (s->sobol) {
            sw_u8(w, s->sob_fail[i]);
            for (size_t k = 0; k < ns; k++)
                sw_f64(w, s->sob[i * ns + k]);
        }
    }
}

cp_status cp_mc_shard_write(FILE *f, const cp_mc_shard_id *id, const cp_mc_result *const *r,
                            size_t n, cp_error *err)
{
    /* the digest needs the payload first: a pass that only hashes, then
     * one that writes */
    sh_writer w = {NULL, EVP_MD_CTX_new(), 0, 0};
    if (!w.md || EVP_DigestInit_ex(w.md, EVP_sha256(), NULL) != 1) {
        EVP_MD_CTX_free(w.md);
        return cp_error_set(err, CP_ERR_INTERNAL, "cannot compute a SHA-256 digest");
    }
    for (size_t i = 0; i < n; i++)
        sw_result(&w, r[i]);
    unsigned char md[EVP_MAX_MD_SIZE];
    unsigned md_len = 0;
    if (EVP_DigestFinal_ex(w.md, md, &md_len) != 1 || md_len != 32)
        w.bad = 1;
    EVP_MD_CTX_free(w.md);
    if (w.bad)
        return cp_error_set(err, CP_ERR_INTERNAL, "cannot compute a SHA-256 digest");
    char hex[65];
    sh_hex(md, hex);
    fprintf(f, "%s\ncrashpulse %s\nrun %s\nshard %u %u\nscenarios %zu\npayload %zu %s\n",
            SH_MAGIC, CP_VERSION, id->run_sha256, id->index, id->count, n, w.n, hex);
    sh_writer out = {f, NULL, 0, 0};
    for (size_t i = 0; i < n && !out.bad; i++)
        sw_result(&out, r[i]);
    if (out.bad || ferror(f))
        return cp_error_set(err, CP_ERR_IO, "cannot write the shard file");
    return CP_OK;
}

cp_status cp_mc_run_id(const cp_case *const *cases, const cp_unc_spec *specs, size_t n,
                       int sobol, cp_mc_shard_id *id, cp_error *err)
{
    EVP_MD_CTX *md = EVP_MD_CTX_new();
    int good = md && EVP_DigestInit_ex(md, EVP_sha256(), NULL) == 1;
    char line[256];
    snprintf(line, sizeof line, "crashpulse %s montecarlo sobol=%d cases=%zu\n", CP_VERSION,
             sobol, n);
    good = good && EVP_DigestUpdate(md, line, strlen(line)) == 1;
    for (size_t i = 0; i < n && good; i++) {
        char *text = NULL;
        size_t len = 0;
        if (cp_case_canonical(cases[i], &text, &len, err) != CP_OK) {
            EVP_MD_CTX_free(md);
            return err ? err->status : CP_ERR_NOMEM;
        }
        good = EVP_DigestUpdate(md, text, len) == 1;
        free(text);
        snprintf(line, sizeof line, "samples=%ld seed=%llu inputs=%zu\n", specs[i].samples,
                 (unsigned long long)specs[i].seed, specs[i].n);
        good = good && EVP_DigestUpdate(md, line, strlen(line)) == 1;
    }
    unsigned char out[EVP_MAX_MD_SIZE];
    unsigned len = 0;
    good = good && EVP_DigestFinal_ex(md, out, &len) == 1 && len == 32;
    EVP_MD_CTX_free(md);
    if (!good)
        return cp_error_set(err, CP_ERR_INTERNAL, "cannot compute a SHA-256 digest");
    sh_hex(out, id->run_sha256);
    return CP_OK;
}

/* ---- reading --------------------------------------------------------------------- */

typedef struct sh_reader {
    const unsigned char *p, *end;
    int bad;
} sh_reader;

static void sr_bytes(sh_reader *r, void *out, size_t n)
{
    if (r->bad || (size_t)(r->end - r->p) < n) {
        r->bad = 1;
        memset(out, 0, n);
        return;
    }
    memcpy(out, r->p, n);
    r->p += n;
}

static uint64_t sr_u64(sh_reader *r)
{
    unsigned char b[8];
    sr_bytes(r, b, 8);
    uint64_t v = 0;
    for (int i = 7; i >= 0; i--)
        v = (v << 8) | b[i];
    return v;
}

static unsigned sr_u8(sh_reader *r)
{
    unsigned char b;
    sr_bytes(r, &b, 1);
    return b;
}

static double sr_f64(sh_reader *r)
{
    uint64_t u = sr_u64(r);
    double v;
    memcpy(&v, &u, sizeof v);
    return v;
}

static void sr_str(sh_reader *r, char *out, size_t size)
{
    uint64_t n = sr_u64(r);
    if (n >= size) {
        r->bad = 1;
        out[0] = '\0';
        return;
    }
    sr_bytes(r, out, (size_t)n);
    out[r->bad ? 0 : n] = '\0';
}

static cp_status sr_result(sh_reader *rd, cp_mc_result *r, cp_error *err)
{
    memset(r, 0, sizeof *r);
    sr_str(rd, r->name, sizeof r->name);
    sr_str(rd, r->title, sizeof r->title);
    r->g = sr_f64(rd);
    r->t_end = sr_f64(rd);
    r->exp_a = sr_f64(rd);
    r->exp_b = sr_f64(rd);
    r->exp_c = sr_f64(rd);
    cp_unc_spec *u = &r->spec;
    u->samples = (long)sr_u64(rd);
    u->seed = sr_u64(rd);
    u->target_mode = (int)sr_u8(rd);
    r->sobol = (int)sr_u8(rd);
    uint64_t nin = sr_u64(rd);
    if (rd->bad || nin > CP_UNC_MAX_INPUTS || u->samples < 1 || u->samples > CP_UNC_MAX_SAMPLES)
        return CP_ERR_INPUT;
    u->n = (size_t)nin;
    for (size_t i = 0; i < u->n; i++) {
        cp_unc_input *in = &u->in[i];
        uint64_t key = sr_u64(rd);
        if (key >= CP_UNC_KEY_COUNT)
            rd->bad = 1;
        in->key = (cp_unc_key)(key < CP_UNC_KEY_COUNT ? key : 0);
        sr_str(rd, in->text, sizeof in->text);
        in->line = (int)sr_u64(rd);
        uint64_t kind = sr_u64(rd);
        if (kind > CP_DIST_LOGNORMAL)
            rd->bad = 1;
        in->dist.kind = (cp_dist_kind)(kind <= CP_DIST_LOGNORMAL ? kind : 0);
        for (int k = 0; k < 3; k++)
            in->dist.p[k] = sr_f64(rd);
        in->dist.truncated = (int)sr_u8(rd);
        in->dist.lo = sr_f64(rd);
        in->dist.hi = sr_f64(rd);
        in->dist.u_lo = sr_f64(rd);
        in->dist.u_hi = sr_f64(rd);
    }
    cp_mc_tornado *t = &r->tornado;
    t->n_in = u->n;
    for (size_t i = 0; i < u->n; i++) {
        t->in_base[i] = sr_f64(rd);
        t->in_lo[i] = sr_f64(rd);
        t->in_hi[i] = sr_f64(rd);
    }
    for (int o = 0; o < CP_MC_NOUT; o++)
        t->base[o] = sr_f64(rd);
    t->base_fail = (unsigned char)sr_u8(rd);
    t->base_info = (unsigned char)sr_u8(rd);
    for (size_t i = 0; i < u->n; i++) {
        for (int o = 0; o < CP_MC_NOUT; o++) {
            t->lo[i][o] = sr_f64(rd);
            t->hi[i][o] = sr_f64(rd);
        }
        t->lo_fail[i] = (unsigned char)sr_u8(rd);
        t->hi_fail[i] = (unsigned char)sr_u8(rd);
        t->lo_info[i] = (unsigned char)sr_u8(rd);
        t->hi_info[i] = (unsigned char)sr_u8(rd);
    }
    uint64_t first = sr_u64(rd), count = sr_u64(rd);
    if (rd->bad || first > (uint64_t)u->samples || count > (uint64_t)u->samples - first)
        return CP_ERR_INPUT;
    size_t per = 2 + u->n * 8 + CP_MC_NOUT * 8 +
                 (r->sobol ? 1 + (u->n + 1) * CP_MC_NOUT * 8 : 0);
    if ((size_t)(rd->end - rd->p) / per < count)
        return CP_ERR_INPUT;
    cp_status st = cp_mc_samples_alloc(&r->samples, u->n, first, (size_t)count, r->sobol, err);
    if (st != CP_OK)
        return st;
    cp_mc_samples *s = &r->samples;
    size_t ns = (s->n_in + 1) * CP_MC_NOUT;
    for (size_t i = 0; i < s->count; i++) {
        s->fail[i] = (unsigned char)sr_u8(rd);
        if (s->fail[i] >= CP_MC_FAIL_COUNT)
            rd->bad = 1;
        s->info[i] = (unsigned char)sr_u8(rd);
        if (s->info[i] > 63u || (s->fail[i] != CP_MC_OK && s->info[i] != 0))
            rd->bad = 1;
        for (size_t k = 0; k < s->n_in; k++)
            s->in[i * s->n_in + k] = sr_f64(rd);
        for (int o = 0; o < CP_MC_NOUT; o++)
            s->out[i * CP_MC_NOUT + (size_t)o] = sr_f64(rd);
        if (s->sobol) {
            s->sob_fail[i] = (unsigned char)sr_u8(rd);
            for (size_t k = 0; k < ns; k++)
                s->sob[i * ns + k] = sr_f64(rd);
        }
    }
    return rd->bad ? CP_ERR_INPUT : CP_OK;
}

typedef struct sh_file {
    const char *path;
    char version[64];
    cp_mc_shard_id id;
    size_t n;
    cp_mc_result *r;
} sh_file;

static void sh_file_free(sh_file *f)
{
    for (size_t i = 0; f->r && i < f->n; i++)
        cp_mc_result_free(&f->r[i]);
    free(f->r);
    f->r = NULL;
    f->n = 0;
}

/* The next header line of buf into line; 0 at a missing newline. */
static int sh_line(const char **p, const char *end, char *line, size_t size)
{
    const char *nl = memchr(*p, '\n', (size_t)(end - *p));
    if (!nl || (size_t)(nl - *p) >= size)
        return 0;
    memcpy(line, *p, (size_t)(nl - *p));
    line[nl - *p] = '\0';
    *p = nl + 1;
    return 1;
}

static cp_status sh_read(const char *path, sh_file *out, cp_error *err)
{
    memset(out, 0, sizeof *out);
    out->path = path;
    char *data = NULL;
    size_t len = 0;
    cp_status st = cp_read_file(path, &data, &len, err);
    if (st != CP_OK)
        return st;
    const char *p = data, *end = data + len;
    char line[256], hex[65] = "", want[65];
    unsigned idx = 0, cnt = 0;
    size_t nsc = 0, plen = 0;
    int ok = sh_line(&p, end, line, sizeof line) && strcmp(line, SH_MAGIC) == 0;
    if (!ok && strncmp(data, SH_MAGIC_PREFIX, strlen(SH_MAGIC_PREFIX)) == 0) {
        free(data);
        return cp_error_set(err, CP_ERR_INPUT,
                            "%s: a shard file of another format (this crashpulse reads '%s'): "
                            "run every shard again with this version", path, SH_MAGIC);
    }
    if (!ok) {
        free(data);
        return cp_error_set(err, CP_ERR_INPUT,
                            "%s: not a crashpulse Monte Carlo shard file (write one with "
                            "'crashpulse montecarlo CASE --shard I/N -o FILE')", path);
    }
    ok = sh_line(&p, end, line, sizeof line) && sscanf(line, "crashpulse %63s", out->version) == 1;
    ok = ok && sh_line(&p, end, line, sizeof line) &&
         sscanf(line, "run %64s", out->id.run_sha256) == 1 && strlen(out->id.run_sha256) == 64;
    /* the count as montecarlo --shards takes it; a "-1", which %u reads as
     * UINT_MAX, is refused here rather than sizing a table of shards */
    ok = ok && sh_line(&p, end, line, sizeof line) && sscanf(line, "shard %u %u", &idx, &cnt) == 2 &&
         strchr(line, '-') == NULL && cnt >= 1 && cnt <= CP_MC_MAX_SHARDS && idx < cnt;
    ok = ok && sh_line(&p, end, line, sizeof line) && sscanf(line, "scenarios %zu", &nsc) == 1 &&
         nsc >= 1 && nsc <= 100000;
    ok = ok && sh_line(&p, end, line, sizeof line) &&
         sscanf(line, "payload %zu %64s", &plen, hex) == 2 && strlen(hex) == 64;
    if (!ok) {
        free(data);
        return cp_error_set(err, CP_ERR_INPUT, "%s: damaged shard file (its header cannot be read)",
                            path);
    }
    out->id.index = idx;
    out->id.count = cnt;
    if ((size_t)(end - p) != plen) {
        free(data);
        return cp_error_set(err, CP_ERR_INPUT,
                            "%s: damaged shard file (%zu bytes of data, the header says %zu: "
                            "truncated?)", path, (size_t)(end - p), plen);
    }
    unsigned char md[EVP_MAX_MD_SIZE];
    unsigned md_len = 0;
    EVP_MD_CTX *ctx = EVP_MD_CTX_new();
    int good = ctx && EVP_DigestInit_ex(ctx, EVP_sha256(), NULL) == 1 &&
               EVP_DigestUpdate(ctx, p, plen) == 1 && EVP_DigestFinal_ex(ctx, md, &md_len) == 1 &&
               md_len == 32;
    EVP_MD_CTX_free(ctx);
    if (!good) {
        free(data);
        return cp_error_set(err, CP_ERR_INTERNAL, "cannot compute a SHA-256 digest");
    }
    sh_hex(md, want);
    if (strcmp(want, hex) != 0) {
        free(data);
        return cp_error_set(err, CP_ERR_INPUT,
                            "%s: damaged shard file (its data do not match their SHA-256)", path);
    }
    out->r = calloc(nsc, sizeof *out->r);
    if (!out->r) {
        free(data);
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory reading %s", path);
    }
    sh_reader rd = {(const unsigned char *)p, (const unsigned char *)end, 0};
    for (size_t i = 0; i < nsc; i++) {
        out->n = i + 1;
        st = sr_result(&rd, &out->r[i], err);
        if (st != CP_OK)
            break;
    }
    if (st == CP_OK && rd.p != rd.end)
        st = CP_ERR_INPUT;
    free(data);
    if (st == CP_ERR_INPUT)
        cp_error_set(err, CP_ERR_INPUT, "%s: damaged shard file (its data cannot be read)", path);
    if (st != CP_OK)
        sh_file_free(out);
    return st;
}

/* Two results of one scenario from different shards: the same spec and tornado. */
static int sh_same_scenario(const cp_mc_result *a, const cp_mc_result *b)
{
    if (strcmp(a->name, b->name) != 0 || a->spec.samples != b->spec.samples ||
        a->spec.seed != b->spec.seed || a->spec.n != b->spec.n || a->sobol != b->sobol)
        return 0;
    for (size_t i = 0; i < a->spec.n; i++)
        if (a->spec.in[i].key != b->spec.in[i].key ||
            strcmp(a->spec.in[i].text, b->spec.in[i].text) != 0)
            return 0;
    return memcmp(&a->tornado, &b->tornado, sizeof a->tornado) == 0;
}

cp_status cp_mc_shards_merge(const char *const *paths, size_t n_paths, cp_mc_result **out,
                             size_t *n_out, cp_error *err)
{
    *out = NULL;
    *n_out = 0;
    if (n_paths == 0)
        return cp_error_set(err, CP_ERR_INPUT, "no shard files given");
    sh_file *fs = calloc(n_paths, sizeof *fs);
    if (!fs)
        return cp_error_set(err, CP_ERR_NOMEM, "out of memory");
    cp_status st = CP_OK;
    size_t nread = 0;
    for (; nread < n_paths && st == CP_OK; nread++)
        st = sh_read(paths[nread], &fs[nread], err);
    if (st != CP_OK)
        nread--; /* the failed one freed itself */
    /* one run, every shard once */
    for (size_t i = 1; st == CP_OK && i < n_paths; i++) {
        if (strcmp(fs[i].version, fs[0].version) != 0)
            st = cp_error_set(err, CP_ERR_INPUT,
                              "%s was written by crashpulse %s, %s by crashpulse %s: shards "
                              "merge only from one version", fs[i].path, fs[i].version,
                              fs[0].path, fs[0].version);
        else if (strcmp(fs[i].id.run_sha256, fs[0].id.run_sha256) != 0)
            st = cp_error_set(err, CP_ERR_INPUT,
                              "%s and %s are shards of different runs (the case, a scenario, "
                              "the sample count, the seed or --sobol differ)", fs[0].path,
                              fs[i].path);
        else if (fs[i].id.count != fs[0].id.count)
            st = cp_error_set(err, CP_ERR_INPUT,
                              "%s is shard %u of %u but %s is shard %u of %u: the shard counts "
                              "differ", fs[0].path, fs[0].id.index, fs[0].id.count, fs[i].path,
                              fs[i].id.index, fs[i].id.count);
    }
    unsigned count = st == CP_OK ? fs[0].id.count : 0;
    sh_file **by = NULL;
    if (st == CP_OK) {
        by = calloc(count, sizeof *by);
        if (!by)
            st = cp_error_set(err, CP_ERR_NOMEM, "out of memory");
    }
    for (size_t i = 0; st == CP_OK && i < n_paths; i++) {
        unsigned k = fs[i].id.index;
        if (by[k])
            st = cp_error_set(err, CP_ERR_INPUT, "%s and %s are both shard %u of %u",
                              by[k]->path, fs[i].path, k, count);
        else
            by[k] = &fs[i];
    }
    if (st == CP_OK) {
        char missing[512] = "";
        size_t nm = 0, o = 0;
        for (unsigned k = 0; k < count; k++)
            if (!by[k]) {
                nm++;
                if (o + 16 < sizeof missing)
                    o += (size_t)snprintf(missing + o, sizeof missing - o, "%s%u", o ? ", " : "", k);
            }
        if (nm)
            st = cp_error_set(err, CP_ERR_INPUT,
                              "%zu of %u shards %s missing (shard%s %s%s): a merge needs every "
                              "shard 0 to %u once", nm, count, nm == 1 ? "is" : "are",
                              nm == 1 ? "" : "s", missing, o + 16 >= sizeof missing ? ", ..." : "",
                              count - 1);
    }
    /* scenarios alike in every shard, ranges as the split gives them */
    for (unsigned k = 0; st == CP_OK && k < count; k++) {
        if (by[k]->n != by[0]->n) {
            st = cp_error_set(err, CP_ERR_INPUT, "%s and %s hold different scenarios",
                              by[0]->path, by[k]->path);
            break;
        }
        for (size_t s = 0; st == CP_OK && s < by[k]->n; s++) {
            const cp_mc_result *r = &by[k]->r[s];
            size_t first, n;
            cp_mc_shard_range((size_t)r->spec.samples, k, count, &first, &n);
            if (!sh_same_scenario(r, &by[0]->r[s]))
                st = cp_error_set(err, CP_ERR_INPUT, "%s and %s hold different scenarios",
                                  by[0]->path, by[k]->path);
            else if (r->samples.first != first || r->samples.count != n)
                st = cp_error_set(err, CP_ERR_INPUT,
                                  "%s: scenario %s holds samples %llu to %llu, not those of "
                                  "shard %u of %u", by[k]->path, r->name,
                                  (unsigned long long)r->samples.first,
                                  (unsigned long long)(r->samples.first + r->samples.count),
                                  k, count);
        }
    }
    cp_mc_result *res = NULL;
    size_t nres = st == CP_OK ? by[0]->n : 0;
    if (st == CP_OK) {
        res = calloc(nres, sizeof *res);
        if (!res)
            st = cp_error_set(err, CP_ERR_NOMEM, "out of memory");
    }
    for (size_t s = 0; st == CP_OK && s < nres; s++) {
        /* shard 0's result takes the others' samples in order */
        cp_mc_result *r = &res[s];
        *r = by[0]->r[s];
        memset(&by[0]->r[s].samples, 0, sizeof r->samples);
        for (unsigned k = 1; st == CP_OK && k < count; k++)
            st = cp_mc_samples_join(&r->samples, &by[k]->r[s].samples, err);
        if (st == CP_OK)
            st = cp_mc_result_summarize(r, err);
    }
    free(by);
    for (size_t i = 0; i < nread; i++)
        sh_file_free(&fs[i]);
    free(fs);
    if (st != CP_OK) {
        for (size_t s = 0; res && s < nres; s++)
            cp_mc_result_free(&res[s]);
        free(res);
        return st;
    }
    *out = res;
    *n_out = nres;
    return CP_OK;
}
