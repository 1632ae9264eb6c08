/* imagecmp.c — see imagecmp.h. */
#include "support/imagecmp.h"

#include "support/testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int cp_image_load_png(const char *path, cp_image *im)
{
    return cp_imgcmp_load(path, im);
}

void cp_image_free(cp_image *im)
{
    cp_imgcmp_image_free(im);
}

static cp_imgcmp_tol lib_tol(cp_image_tol tol)
{
    return (cp_imgcmp_tol){tol.block, tol.block_rms, tol.rms};
}

int cp_image_compare(const cp_image *a, const cp_image *b, cp_image_tol tol, cp_image_diff *d)
{
    cp_imgcmp_result r;
    cp_imgcmp_compare(a, b, lib_tol(tol), &r);
    if (d) {
        memset(d, 0, sizeof *d);
        d->same_size = r.same_size;
        d->rms = r.rms;
        d->worst = r.worst;
        d->worst_x = r.worst_x;
        d->worst_y = r.worst_y;
        d->bad_blocks = r.bad_blocks;
        d->blocks = r.blocks;
        d->pixels = r.pixels;
    }
    return r.match;
}

int cp_image_write_diff(const cp_image *a, const cp_image *b, cp_image_tol tol,
                        const char *path)
{
    return cp_imgcmp_write_diff(a, b, lib_tol(tol), path, NULL) == CP_OK ? 0 : -1;
}

static int block_side(cp_image_tol tol) { return tol.block > 0 ? tol.block : 16; }

char *cp_image_describe(const cp_image_diff *d, cp_image_tol tol, char *buf, size_t n)
{
    if (!d->same_size) {
        snprintf(buf, n, "sizes differ");
        return buf;
    }
    int k = snprintf(buf, n,
                     "worst %dx%d px block RMS %.3f at (%d, %d) (limit %.3f), %zu of %zu blocks "
                     "above it, %zu pixels differ, whole-image RMS %.3f",
                     block_side(tol), block_side(tol), d->worst, d->worst_x, d->worst_y,
                     tol.block_rms, d->bad_blocks, d->blocks, d->pixels, d->rms);
    if (k >= 0 && (size_t)k < n && tol.rms >= 0)
        snprintf(buf + k, n - (size_t)k, " (limit %.3f)", tol.rms);
    return buf;
}

const char *cp_test_out_dir(void)
{
    static char dir[4096];
    snprintf(dir, sizeof dir, "%s/out", cp_test_dir());
    mkdir(dir, 0777); /* exists already, or made now; a failure shows when writing */
    return dir;
}

int cp_test_updating_baselines(void)
{
    const char *v = getenv("CP_UPDATE_BASELINES");
    return v && strcmp(v, "1") == 0;
}

/* Copy the file at from over to, through a temporary file beside it. */
static int copy_file(const char *from, const char *to)
{
    size_t n;
    unsigned char *data = cp_test_slurp(from, &n);
    if (!data)
        return -1;
    char tmp[4200];
    snprintf(tmp, sizeof tmp, "%s.new", to);
    FILE *f = fopen(tmp, "wb");
    int ok = f && fwrite(data, 1, n, f) == n;
    if (f && fclose(f) != 0)
        ok = 0;
    free(data);
    if (!ok || rename(tmp, to) != 0) {
        remove(tmp);
        return -1;
    }
    return 0;
}

void cp_test_assert_image_matches_at(const char *got_path, const char *base_path,
                                     const char *name, cp_image_tol tol, const char *file,
                                     int line)
{
    cp_image got, want;
    if (cp_image_load_png(got_path, &got) != 0) {
        print_error("%s: cannot read the rendered image %s\n", name, got_path);
        _fail(file, line);
        return;
    }
    int have_base = cp_image_load_png(base_path, &want) == 0;
    if (cp_test_updating_baselines()) {
        int identical = have_base && got.w == want.w && got.h == want.h &&
                        memcmp(got.rgb, want.rgb, (size_t)got.w * (size_t)got.h * 3) == 0;
        cp_image_free(&got);
        cp_image_free(&want);
        if (identical) {
            print_message("%s: baseline %s already has these pixels\n", name, base_path);
            return;
        }
        if (copy_file(got_path, base_path) != 0) {
            print_error("%s: cannot rewrite the baseline %s\n", name, base_path);
            _fail(file, line);
            return;
        }
        print_message("%s: baseline %s REWRITTEN from %s (CP_UPDATE_BASELINES=1): review it\n",
                      name, base_path, got_path);
        return;
    }
    if (!have_base) {
        cp_image_free(&got);
        print_error("%s: no baseline %s; look at %s and, if it is right, make it the baseline "
                    "(CP_UPDATE_BASELINES=1, see tests/support/imagecmp.h)\n",
                    name, base_path, got_path);
        _fail(file, line);
        return;
    }
    cp_image_diff d;
    int match = cp_image_compare(&got, &want, tol, &d);
    if (!match) {
        char diff[4200], msg[512];
        snprintf(diff, sizeof diff, "%s/%s-diff.png", cp_test_out_dir(), name);
        int wrote = cp_image_write_diff(&got, &want, tol, diff) == 0;
        if (!d.same_size)
            snprintf(msg, sizeof msg, "size %dx%d, baseline %dx%d", got.w, got.h, want.w,
                     want.h);
        else
            cp_image_describe(&d, tol, msg, sizeof msg);
        print_error("%s: the image differs from its baseline: %s\n"
                    "  rendered: %s\n  baseline: %s\n  diff:     %s\n",
                    name, msg, got_path, base_path, wrote ? diff : "(not written)");
    }
    cp_image_free(&got);
    cp_image_free(&want);
    if (!match)
        _fail(file, line);
}
