/*
 * png_write.c — PNG encoder for the Cairo backend's raster pages
 * (png_write.h).
 *
 * File layout (PNG specification, ISO/IEC 15948 / W3C PNG 2nd ed., 5.2-5.3
 * and 11.2): signature, IHDR (8-bit RGB, colour type 2, no interlace), IDAT
 * chunks carrying one zlib stream, IEND; each chunk is length, type, data and
 * a CRC-32 of type and data. Every scanline starts with filter type 2 (Up,
 * section 9.2): the byte minus the byte above, the row above the first one
 * being zero.
 *
 * The zlib stream (RFC 1950: header 0x78 0x01, deflate data, Adler-32 of the
 * uncompressed bytes, big-endian) holds deflate blocks with dynamic Huffman
 * codes (RFC 1951, 3.2.7). A figure is mostly white, or flat colour, and
 * repeats the row above, so after the Up filter it is long runs of one byte
 * value (mostly zero). The only matches are such runs, copies at distance 1,
 * found by comparing whole rows and pixel pairs instead of hashing bytes;
 * everything else is a literal. That is why this is several times faster
 * than zlib's fastest level, for a file about the same size.
 *
 * Why not a library: zlib offers run-only deflate too (the Z_RLE strategy),
 * but through libpng with the same Up filter it takes 12 ms on the 200 dpi
 * summary figure (1280 x 1440 px, 213 kB) against 2.8 ms here (216 kB);
 * zlib's level 1 with its default strategy takes 12.6 ms (186 kB)
 * (bench/bench_png.c), and the whole budget of a figure is 10 ms
 * (bench/bench_plot.c). libpng still decodes every output in the tests
 * (tests/test_plot_png.c), which is what holds this encoder to the format.
 *
 * The Adler-32 is summed run by run in closed form (a run of n bytes v adds
 * n v to A and n A + v n (n + 1) / 2 to B), so the filtered image is never
 * stored: only one block of tokens (a literal byte or a run length) is.
 */
#include "plot/png_write.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define LIT_SYMS 286      /* literal/length alphabet, 0..285 (RFC 1951, 3.2.5) */
#define CL_SYMS 19        /* code length alphabet */
#define MAX_BITS 15       /* longest literal/length code */
#define MAX_CL_BITS 7     /* longest code length code */
#define MAX_MATCH 258
#define EOB 256
#define BLOCK_TOKENS (1u << 16) /* a new block (new codes) after this many */
#define IDAT_BYTES (1u << 17)   /* data bytes of one IDAT chunk */
#define ADLER_MOD 65521u

/* Lengths 3..258: base of each length code 257..285 and its extra bits
 * (RFC 1951, 3.2.5). */
static const uint16_t len_base[29] = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,
                                      15, 17, 19, 23, 27, 31, 35, 43, 51,  59,
                                      67, 83, 99, 115, 131, 163, 195, 227, 258};
static const uint8_t len_xbits[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                      2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
/* Order in which the code length code lengths are sent (RFC 1951, 3.2.7). */
static const uint8_t cl_order[CL_SYMS] = {16, 17, 18, 0, 8,  7, 9,  6, 10, 5,
                                          11, 4,  12, 3, 13, 2, 14, 1, 15};

typedef struct png_enc {
    FILE *fp;
    int err; /* first errno, 0 while none */
    uint32_t crc_table[4][256];
    uint8_t len_code[MAX_MATCH + 1]; /* length -> index into len_base */
    /* Adler-32 sums of the bytes tokenised so far, not always reduced. */
    uint64_t adler_a, adler_b;
    /* The run of equal bytes not yet tokenised, and the byte before it. */
    unsigned run_val;
    size_t run_len;
    int have_last;
    unsigned last;
    /* Tokens of the current block: < 256 a literal, else 256 + run length. */
    uint16_t *tok;
    size_t ntok;
    /* Bits not yet written, LSB first, and the current IDAT's data. */
    uint64_t bits;
    unsigned nbits;
    unsigned char *out;
    size_t nout;
} png_enc;

/* --- CRC-32 and chunks ------------------------------------------------------ */

/* CRC-32 of ISO 3309 / ITU-T V.42, reflected polynomial 0xEDB88320, as the
 * PNG specification's annex D defines it. The table lives in the encoder. */
static void crc_init(png_enc *e)
{
    for (uint32_t n = 0; n < 256; n++) {
        uint32_t c = n;
        for (int k = 0; k < 8; k++)
            c = (c & 1u) ? 0xedb88320u ^ (c >> 1) : c >> 1;
        e->crc_table[0][n] = c;
    }
    /* Tables k = 1..3: the CRC of byte n followed by k zero bytes, so four
     * bytes are folded in at once ("slicing by 4"). */
    for (int k = 1; k < 4; k++)
        for (int n = 0; n < 256; n++) {
            uint32_t c = e->crc_table[k - 1][n];
            e->crc_table[k][n] = e->crc_table[0][c & 0xffu] ^ (c >> 8);
        }
}

static uint32_t crc_update(const png_enc *e, uint32_t crc, const unsigned char *p, size_t n)
{
    uint32_t c = crc ^ 0xffffffffu;
    size_t i = 0;
    for (; i + 4 <= n; i += 4) {
        c ^= (uint32_t)p[i] | (uint32_t)p[i + 1] << 8 | (uint32_t)p[i + 2] << 16 |
             (uint32_t)p[i + 3] << 24;
        c = e->crc_table[3][c & 0xffu] ^ e->crc_table[2][(c >> 8) & 0xffu] ^
            e->crc_table[1][(c >> 16) & 0xffu] ^ e->crc_table[0][c >> 24];
    }
    for (; i < n; i++)
        c = e->crc_table[0][(c ^ p[i]) & 0xffu] ^ (c >> 8);
    return c ^ 0xffffffffu;
}

static void put_be32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)(v >> 24);
    p[1] = (unsigned char)(v >> 16);
    p[2] = (unsigned char)(v >> 8);
    p[3] = (unsigned char)v;
}

static void write_bytes(png_enc *e, const void *p, size_t n)
{
    if (!e->err && n > 0 && fwrite(p, 1, n, e->fp) != n)
        e->err = errno ? errno : EIO;
}

static void write_chunk(png_enc *e, const char type[4], const unsigned char *data, size_t n)
{
    unsigned char head[8], tail[4];
    put_be32(head, (uint32_t)n);
    memcpy(head + 4, type, 4);
    uint32_t crc = crc_update(e, 0, head + 4, 4);
    crc = crc_update(e, crc, data, n);
    put_be32(tail, crc);
    write_bytes(e, head, 8);
    write_bytes(e, data, n);
    write_bytes(e, tail, 4);
}

static void flush_idat(png_enc *e)
{
    if (e->nout > 0)
        write_chunk(e, "IDAT", e->out, e->nout);
    e->nout = 0;
}

/* --- bit output --------------------------------------------------------------- */

/* Append the n (<= 32) low bits of v, first bit first (RFC 1951, 3.1.1). */
static inline void put_bits(png_enc *e, uint32_t v, unsigned n)
{
    e->bits |= (uint64_t)v << e->nbits;
    e->nbits += n;
    if (e->nbits >= 32) {
        unsigned char *o = e->out + e->nout;
        o[0] = (unsigned char)e->bits;
        o[1] = (unsigned char)(e->bits >> 8);
        o[2] = (unsigned char)(e->bits >> 16);
        o[3] = (unsigned char)(e->bits >> 24);
        e->nout += 4;
        e->bits >>= 32;
        e->nbits -= 32;
        if (e->nout >= IDAT_BYTES)
            flush_idat(e);
    }
}

/* Pad to a byte boundary and move the remaining bits to the output. */
static void align_bits(png_enc *e)
{
    while (e->nbits > 0) {
        e->out[e->nout++] = (unsigned char)e->bits;
        e->bits >>= 8;
        e->nbits = e->nbits >= 8 ? e->nbits - 8 : 0;
    }
}

/* --- Huffman codes -------------------------------------------------------------- */

static int cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return (x > y) - (x < y);
}

/* Code lengths of a Huffman code for freq[0..n-1] (n <= LIT_SYMS), none
 * longer than maxbits: when the optimal code is too deep, the frequencies
 * are halved (never to zero) and the code is built again. Symbols of
 * frequency zero get length 0; a lone symbol is paired with another so the
 * code is complete. Ties are broken by symbol, so the result is fixed. */
static void huff_lengths(const uint32_t *freq, int n, unsigned maxbits, uint8_t *len)
{
    uint32_t f[LIT_SYMS];
    uint64_t key[LIT_SYMS];
    uint64_t w[2 * LIT_SYMS];
    int parent[2 * LIT_SYMS];
    unsigned depth[2 * LIT_SYMS];
    for (int i = 0; i < n; i++) {
        f[i] = freq[i];
        len[i] = 0;
    }
    for (;;) {
        int m = 0;
        for (int i = 0; i < n; i++)
            if (f[i])
                key[m++] = ((uint64_t)f[i] << 16) | (uint64_t)i;
        if (m == 0)
            return;
        if (m == 1) {
            int s = (int)(key[0] & 0xffffu);
            len[s] = 1;
            len[s == 0 ? 1 : 0] = 1;
            return;
        }
        qsort(key, (size_t)m, sizeof key[0], cmp_u64);
        /* Two queues: sorted leaves 0..m-1, internal nodes m.. in the order
         * made, which is also increasing weight. */
        for (int i = 0; i < m; i++)
            w[i] = key[i] >> 16;
        int li = 0, ni = m;
        for (int k = m; k < 2 * m - 1; k++) {
            int pick[2];
            for (int t = 0; t < 2; t++)
                pick[t] = (li < m && (ni >= k || w[li] <= w[ni])) ? li++ : ni++;
            w[k] = w[pick[0]] + w[pick[1]];
            parent[pick[0]] = parent[pick[1]] = k;
        }
        depth[2 * m - 2] = 0;
        unsigned maxd = 0;
        for (int k = 2 * m - 3; k >= 0; k--) {
            depth[k] = depth[parent[k]] + 1;
            if (k < m && depth[k] > maxd)
                maxd = depth[k];
        }
        if (maxd <= maxbits) {
            for (int i = 0; i < m; i++)
                len[key[i] & 0xffffu] = (uint8_t)depth[i];
            return;
        }
        for (int i = 0; i < n; i++)
            if (f[i])
                f[i] = (f[i] + 1) / 2;
    }
}

/* Canonical codes from lengths (RFC 1951, 3.2.2), bit-reversed because
 * Huffman codes are sent most significant bit first. */
static void huff_codes(const uint8_t *len, int n, uint16_t *code)
{
    unsigned count[MAX_BITS + 1] = {0}, next[MAX_BITS + 2];
    for (int i = 0; i < n; i++)
        if (len[i])
            count[len[i]]++;
    unsigned c = 0;
    for (unsigned b = 1; b <= MAX_BITS; b++) {
        c = (c + count[b - 1]) << 1;
        next[b] = c;
    }
    for (int i = 0; i < n; i++) {
        code[i] = 0;
        if (!len[i])
            continue;
        unsigned v = next[len[i]]++, r = 0;
        for (unsigned b = 0; b < len[i]; b++)
            r |= ((v >> b) & 1u) << (len[i] - 1 - b);
        code[i] = (uint16_t)r;
    }
}

/* --- blocks --------------------------------------------------------------------- */

/* Write the tokens of the current block as one deflate block with dynamic
 * codes (RFC 1951, 3.2.7). The distance code has two symbols of one bit;
 * only symbol 0 (distance 1) is used. */
static void emit_block(png_enc *e, int final)
{
    uint32_t freq[LIT_SYMS] = {0};
    for (size_t i = 0; i < e->ntok; i++) {
        unsigned t = e->tok[i];
        freq[t < 256 ? t : 257u + e->len_code[t - 256]]++;
    }
    freq[EOB] = 1;
    uint8_t len[LIT_SYMS + 2];
    uint16_t code[LIT_SYMS];
    huff_lengths(freq, LIT_SYMS, MAX_BITS, len);
    huff_codes(len, LIT_SYMS, code);
    int nlit = LIT_SYMS;
    while (nlit > 257 && len[nlit - 1] == 0)
        nlit--;
    len[nlit] = 1; /* the two distance codes follow the literal/length ones */
    len[nlit + 1] = 1;
    int nall = nlit + 2;

    /* Run-length code the lengths: 16 repeats the previous 3-6 times, 17 and
     * 18 give 3-10 and 11-138 zeros. */
    uint8_t cl_sym[LIT_SYMS + 2], cl_extra[LIT_SYMS + 2];
    int ncl = 0;
    uint32_t cl_freq[CL_SYMS] = {0};
    for (int i = 0; i < nall;) {
        int r = 1;
        while (i + r < nall && len[i + r] == len[i])
            r++;
        if (len[i] == 0 && r >= 3) {
            int k = r > 138 ? 138 : r;
            cl_sym[ncl] = k >= 11 ? 18 : 17;
            cl_extra[ncl++] = (uint8_t)(k >= 11 ? k - 11 : k - 3);
            i += k;
        } else if (len[i] != 0 && r >= 4) {
            cl_sym[ncl] = len[i];
            cl_extra[ncl++] = 0;
            int k = r - 1 > 6 ? 6 : r - 1;
            cl_sym[ncl] = 16;
            cl_extra[ncl++] = (uint8_t)(k - 3);
            i += 1 + k;
        } else {
            cl_sym[ncl] = len[i];
            cl_extra[ncl++] = 0;
            i++;
        }
    }
    for (int i = 0; i < ncl; i++)
        cl_freq[cl_sym[i]]++;
    uint8_t cl_len[CL_SYMS];
    uint16_t cl_code[CL_SYMS];
    huff_lengths(cl_freq, CL_SYMS, MAX_CL_BITS, cl_len);
    huff_codes(cl_len, CL_SYMS, cl_code);
    int nclen = CL_SYMS;
    while (nclen > 4 && cl_len[cl_order[nclen - 1]] == 0)
        nclen--;

    put_bits(e, final ? 1u : 0u, 1);
    put_bits(e, 2, 2); /* BTYPE 10: dynamic Huffman codes */
    put_bits(e, (uint32_t)(nlit - 257), 5);
    put_bits(e, 2 - 1, 5);
    put_bits(e, (uint32_t)(nclen - 4), 4);
    for (int i = 0; i < nclen; i++)
        put_bits(e, cl_len[cl_order[i]], 3);
    static const uint8_t cl_xbits[3] = {2, 3, 7};
    for (int i = 0; i < ncl; i++) {
        unsigned s = cl_sym[i];
        put_bits(e, cl_code[s], cl_len[s]);
        if (s >= 16)
            put_bits(e, cl_extra[i], cl_xbits[s - 16]);
    }
    /* The bits of every token, looked up: a literal's code, or a length
     * code, its extra bits and distance code 0 (one 0 bit), at most 21. */
    uint32_t tbits[256 + MAX_MATCH + 1];
    uint8_t tlen[256 + MAX_MATCH + 1];
    for (unsigned t = 0; t < 256; t++) {
        tbits[t] = code[t];
        tlen[t] = len[t];
    }
    for (unsigned L = 3; L <= MAX_MATCH; L++) {
        unsigned c = e->len_code[L], n = len[257 + c];
        tbits[256 + L] = code[257 + c] | (uint32_t)(L - len_base[c]) << n;
        tlen[256 + L] = (uint8_t)(n + len_xbits[c] + 1u);
    }
    for (size_t i = 0; i < e->ntok; i++) {
        unsigned t = e->tok[i];
        put_bits(e, tbits[t], tlen[t]);
    }
    put_bits(e, code[EOB], len[EOB]);
    e->ntok = 0;
}

/* --- tokens ------------------------------------------------------------------------- */

/* Turn the pending run into tokens: a literal when the byte before is a
 * different value, then copies at distance 1 of 3..258 bytes, then up to
 * two literals. Adler-32 (RFC 1950, 9) of the run in closed form. */
static void flush_run(png_enc *e)
{
    size_t n = e->run_len;
    if (n == 0)
        return;
    /* The sums are reduced only when they grow large: with A < 2^40, B <
     * 2^60 and a run shorter than 2^17 bytes nothing below overflows. */
    uint64_t v = e->run_val;
    e->adler_b += (uint64_t)n * e->adler_a + v * ((uint64_t)n * (n + 1) / 2);
    e->adler_a += (uint64_t)n * v;
    if (e->adler_a >= (1ull << 40) || e->adler_b >= (1ull << 60)) {
        e->adler_a %= ADLER_MOD;
        e->adler_b %= ADLER_MOD;
    }
    if (!e->have_last || e->last != e->run_val) {
        e->tok[e->ntok++] = (uint16_t)e->run_val;
        n--;
    }
    while (n >= 3) {
        size_t m = n > MAX_MATCH ? MAX_MATCH : n;
        if (n > MAX_MATCH && n - MAX_MATCH < 3)
            m = n - 3; /* leave a whole copy, not one or two literals */
        e->tok[e->ntok++] = (uint16_t)(256 + m);
        n -= m;
    }
    while (n-- > 0)
        e->tok[e->ntok++] = (uint16_t)e->run_val;
    e->have_last = 1;
    e->last = e->run_val;
    e->run_len = 0;
}

static inline void push_byte(png_enc *e, unsigned v)
{
    if (e->run_len > 0 && v == e->run_val) {
        e->run_len++;
        return;
    }
    flush_run(e);
    e->run_val = v;
    e->run_len = 1;
}

static inline void push_zeros(png_enc *e, size_t n)
{
    if (n == 0)
        return;
    if (e->run_len == 0 || e->run_val != 0) {
        flush_run(e);
        e->run_val = 0;
    }
    e->run_len += n;
}

static inline uint64_t load64(const unsigned char *p)
{
    uint64_t v;
    memcpy(&v, p, 8);
    return v;
}

static inline uint32_t load32(const unsigned char *p)
{
    uint32_t v;
    memcpy(&v, p, 4);
    return v;
}

/* Tokenise one scanline: filter byte 2, then each byte minus the one above
 * (prev NULL for the first row). Pixels equal to the ones above are zeros,
 * skipped eight or two at a time. */
static void encode_row(png_enc *e, const unsigned char *cur, const unsigned char *prev, int w,
                       int alpha)
{
    size_t bpp = alpha ? 4 : 3;
    push_byte(e, 2);
    if (prev && memcmp(cur, prev, (size_t)w * 4) == 0) {
        push_zeros(e, (size_t)w * bpp);
        flush_run(e);
        return;
    }
    const uint64_t mask2 = alpha ? ~0ull : 0x00ffffff00ffffffull;
    const uint32_t mask1 = alpha ? ~0u : 0x00ffffffu;
    int x = 0;
    while (x < w) {
        if (prev) {
            int x0 = x;
            while (x + 8 <= w) {
                const unsigned char *c8 = cur + 4 * (size_t)x, *p8 = prev + 4 * (size_t)x;
                uint64_t d = (load64(c8) ^ load64(p8)) | (load64(c8 + 8) ^ load64(p8 + 8)) |
                             (load64(c8 + 16) ^ load64(p8 + 16)) |
                             (load64(c8 + 24) ^ load64(p8 + 24));
                if (d & mask2)
                    break;
                x += 8;
            }
            while (x + 2 <= w && ((load64(cur + 4 * (size_t)x) ^ load64(prev + 4 * (size_t)x)) &
                                  mask2) == 0)
                x += 2;
            if (x < w && ((load32(cur + 4 * (size_t)x) ^ load32(prev + 4 * (size_t)x)) &
                          mask1) == 0)
                x++;
            push_zeros(e, (size_t)(x - x0) * bpp);
            if (x >= w)
                break;
        }
        uint32_t c = load32(cur + 4 * (size_t)x), p = prev ? load32(prev + 4 * (size_t)x) : 0;
        push_byte(e, ((c >> 16) - (p >> 16)) & 0xffu);
        push_byte(e, ((c >> 8) - (p >> 8)) & 0xffu);
        push_byte(e, (c - p) & 0xffu);
        if (alpha)
            push_byte(e, ((c >> 24) - (p >> 24)) & 0xffu);
        x++;
    }
    flush_run(e);
}

int cp_png_write_rgb24(FILE *fp, const unsigned char *data, int w, int h, int stride)
{
    return cp_png_write(fp, data, w, h, stride, NULL);
}

/* Straight (not premultiplied) alpha, as PNG stores it, of a Cairo ARGB32
 * image: each colour divided by its alpha, rounded. malloc'd rows of 4w. */
static unsigned char *unpremultiply(const unsigned char *data, int w, int h, int stride)
{
    unsigned char *out = malloc((size_t)w * (size_t)h * 4);
    if (!out)
        return NULL;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            uint32_t c = load32(data + (size_t)y * (size_t)stride + 4 * (size_t)x);
            uint32_t a = c >> 24, v = 0;
            if (a == 255) {
                v = c;
            } else if (a > 0) {
                uint32_t r = (c >> 16) & 0xff, g = (c >> 8) & 0xff, b = c & 0xff;
                r = (r * 255 + a / 2) / a;
                g = (g * 255 + a / 2) / a;
                b = (b * 255 + a / 2) / a;
                v = a << 24 | (r > 255 ? 255 : r) << 16 | (g > 255 ? 255 : g) << 8 |
                    (b > 255 ? 255 : b);
            }
            memcpy(out + ((size_t)y * (size_t)w + (size_t)x) * 4, &v, 4);
        }
    return out;
}

int cp_png_write(FILE *fp, const unsigned char *data, int w, int h, int stride,
                 const cp_png_info *info)
{
    if (!fp || !data || w <= 0 || h <= 0 || stride < 4 * w)
        return EINVAL;
    int alpha = info && info->alpha;
    double dpi = info ? info->dpi : 0.0;
    if (!(dpi >= 0.0) || dpi > 1e6)
        return EINVAL;
    unsigned char *straight = NULL;
    if (alpha) {
        if (!(straight = unpremultiply(data, w, h, stride)))
            return ENOMEM;
        data = straight;
        stride = 4 * w;
    }
    png_enc *e = calloc(1, sizeof *e);
    /* A row adds at most 4w + 1 tokens to a block of under BLOCK_TOKENS. */
    size_t cap = BLOCK_TOKENS + 4 * (size_t)w + 1;
    if (e) {
        e->tok = malloc(cap * sizeof e->tok[0]);
        e->out = malloc(IDAT_BYTES + 16);
    }
    if (!e || !e->tok || !e->out) {
        if (e) {
            free(e->tok);
            free(e->out);
        }
        free(e);
        free(straight);
        return ENOMEM;
    }
    e->fp = fp;
    crc_init(e);
    for (unsigned L = 3, c = 0; L <= MAX_MATCH; L++) {
        while (c + 1 < 29 && len_base[c + 1] <= L)
            c++;
        e->len_code[L] = (uint8_t)c;
    }
    e->adler_a = 1;

    static const unsigned char sig[8] = {137, 80, 78, 71, 13, 10, 26, 10};
    write_bytes(e, sig, sizeof sig);
    unsigned char ihdr[13];
    put_be32(ihdr, (uint32_t)w);
    put_be32(ihdr + 4, (uint32_t)h);
    ihdr[8] = 8;  /* bit depth */
    ihdr[9] = alpha ? 6 : 2; /* colour type: RGB, or RGB with alpha */
    ihdr[10] = 0; /* deflate */
    ihdr[11] = 0; /* adaptive filtering */
    ihdr[12] = 0; /* no interlace */
    write_chunk(e, "IHDR", ihdr, sizeof ihdr);
    if (dpi > 0.0) {
        /* pHYs (PNG 11.3.5.3): pixels per metre in x and y, unit 1 (metre),
         * so that word processors and LaTeX size the image as drawn */
        unsigned char phys[9];
        uint32_t ppm = (uint32_t)floor(dpi / 0.0254 + 0.5);
        put_be32(phys, ppm);
        put_be32(phys + 4, ppm);
        phys[8] = 1;
        write_chunk(e, "pHYs", phys, sizeof phys);
    }

    /* zlib header: deflate, 32 KiB window, fastest level, check bits
     * making 0x7801 a multiple of 31 (RFC 1950, 2.2). */
    e->out[e->nout++] = 0x78;
    e->out[e->nout++] = 0x01;
    for (int y = 0; y < h && !e->err; y++) {
        const unsigned char *row = data + (size_t)y * (size_t)stride;
        encode_row(e, row, y > 0 ? row - stride : NULL, w, alpha);
        if (e->ntok >= BLOCK_TOKENS && y + 1 < h)
            emit_block(e, 0);
    }
    emit_block(e, 1);
    align_bits(e);
    if (e->nout + 4 > IDAT_BYTES + 16)
        flush_idat(e);
    put_be32(e->out + e->nout,
             (uint32_t)(e->adler_b % ADLER_MOD) << 16 | (uint32_t)(e->adler_a % ADLER_MOD));
    e->nout += 4;
    flush_idat(e);
    write_chunk(e, "IEND", NULL, 0);
    int err = e->err;
    free(e->tok);
    free(e->out);
    free(e);
    free(straight);
    return err;
}
