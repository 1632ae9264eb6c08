/*
 * fuzz_files.h — a fuzz input that stands for several files, for the
 * readers that take a path and find more files beside it (a trace's
 * channel files, a merge's shards). Header only, as fuzz_input.h.
 *
 * Input format: files one after another, each starting with a line
 * "=== NAME" (at the start of the input or after a newline); its content
 * runs to the next such line (the newline before it belongs to the
 * separator) or to the end. Text before the first such line is a file
 * named by the harness. NAME is 1 to 64 characters of letters, digits and
 * "._-", with at most one '/' between a directory and a file name (both
 * neither "." nor ".."), e.g. "Channel/t.chn"; a line with another NAME is
 * content. At most FUZZ_MAX_FILES files; a name given again replaces the
 * file.
 *
 * The files are written into one temporary directory of the process
 * (under /dev/shm where it exists, else /tmp), removed again by
 * fuzz_files_remove and the directory itself at exit.
 */
#ifndef CP_FUZZ_FILES_H
#define CP_FUZZ_FILES_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fuzz/fuzz_input.h"

#define FUZZ_MAX_FILES 16
#define FUZZ_NAME_MAX 64

typedef struct fuzz_file {
    char name[FUZZ_NAME_MAX + 1];
    const uint8_t *data;
    size_t len;
} fuzz_file;

typedef struct fuzz_files {
    fuzz_file f[FUZZ_MAX_FILES];
    size_t n;
    char path[FUZZ_MAX_FILES][4200];  /* where each was written */
    char subdir[FUZZ_MAX_FILES][4200]; /* directories made ("" none) */
    size_t n_sub;
} fuzz_files;

static char fuzz_dir_path[4096];

static void fuzz_dir_remove(void)
{
    if (fuzz_dir_path[0])
        rmdir(fuzz_dir_path);
}

/* The process's temporary directory, made on first use; NULL on failure. */
static inline const char *fuzz_dir(void)
{
    if (fuzz_dir_path[0])
        return fuzz_dir_path;
    struct stat st;
    const char *base = stat("/dev/shm", &st) == 0 && S_ISDIR(st.st_mode) ? "/dev/shm" : "/tmp";
    snprintf(fuzz_dir_path, sizeof fuzz_dir_path, "%s/cp-fuzz-XXXXXX", base);
    if (!mkdtemp(fuzz_dir_path)) {
        fuzz_dir_path[0] = '\0';
        return NULL;
    }
    atexit(fuzz_dir_remove);
    return fuzz_dir_path;
}

static inline int fuzz_name_part_ok(const char *s, size_t n)
{
    if (n == 0 || (n == 1 && s[0] == '.') || (n == 2 && s[0] == '.' && s[1] == '.'))
        return 0;
    for (size_t i = 0; i < n; i++) {
        char c = s[i];
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
              c == '.' || c == '_' || c == '-'))
            return 0;
    }
    return 1;
}

/* Whether the n bytes at s are a NAME of the format above. */
static inline int fuzz_name_ok(const char *s, size_t n)
{
    if (n == 0 || n > FUZZ_NAME_MAX)
        return 0;
    const char *slash = memchr(s, '/', n);
    if (!slash)
        return fuzz_name_part_ok(s, n);
    size_t d = (size_t)(slash - s);
    return fuzz_name_part_ok(s, d) && fuzz_name_part_ok(slash + 1, n - d - 1);
}

/* Length of a "=== NAME\n" line at p (end at end), or 0 when there is none. */
static inline size_t fuzz_sep_at(const uint8_t *p, const uint8_t *end, size_t *name_len)
{
    if ((size_t)(end - p) < 5 || memcmp(p, "=== ", 4) != 0)
        return 0;
    const uint8_t *nl = memchr(p + 4, '\n', (size_t)(end - p - 4));
    size_t n = nl ? (size_t)(nl - p - 4) : (size_t)(end - p - 4);
    if (!fuzz_name_ok((const char *)p + 4, n))
        return 0;
    *name_len = n;
    return 4 + n + (nl ? 1 : 0);
}

/* Split data into files (the text before any separator named first). */
static inline void fuzz_files_split(const uint8_t *data, size_t size, const char *first,
                                    fuzz_files *out)
{
    memset(out, 0, sizeof *out);
    const uint8_t *p = data, *end = data + size;
    fuzz_file *cur = NULL;
    size_t nl_len;
    size_t sep = fuzz_sep_at(p, end, &nl_len);
    if (!sep) {
        cur = &out->f[out->n++];
        snprintf(cur->name, sizeof cur->name, "%s", first);
        cur->data = p;
    }
    while (p < end) {
        if (sep) {
            char name[FUZZ_NAME_MAX + 1];
            memcpy(name, p + 4, nl_len);
            name[nl_len] = '\0';
            cur = NULL;
            for (size_t i = 0; i < out->n; i++)
                if (strcmp(out->f[i].name, name) == 0)
                    cur = &out->f[i];
            if (!cur && out->n == FUZZ_MAX_FILES)
                return; /* the rest is dropped */
            if (!cur)
                cur = &out->f[out->n++];
            snprintf(cur->name, sizeof cur->name, "%s", name);
            p += sep;
            cur->data = p;
            cur->len = 0;
            /* an empty file: the next separator right after this one */
            if ((sep = fuzz_sep_at(p, end, &nl_len)) != 0)
                continue;
        }
        /* the content runs to the next "\n=== NAME" */
        const uint8_t *q = p;
        sep = 0;
        while (q < end) {
            const uint8_t *nl = memchr(q, '\n', (size_t)(end - q));
            if (!nl) {
                q = end;
                break;
            }
            if ((sep = fuzz_sep_at(nl + 1, end, &nl_len)) != 0) {
                cur->len = (size_t)(nl - cur->data);
                p = nl + 1;
                break;
            }
            q = nl + 1;
        }
        if (!sep) {
            cur->len = (size_t)(end - cur->data);
            p = end;
        }
    }
}

/* Write the files; 0, or -1 when the directory or a file cannot be made
 * (the harness then skips the input). */
static inline int fuzz_files_write(fuzz_files *fs)
{
    const char *dir = fuzz_dir();
    if (!dir)
        return -1;
    for (size_t i = 0; i < fs->n; i++) {
        const char *slash = strchr(fs->f[i].name, '/');
        if (slash) {
            char sub[4200];
            snprintf(sub, sizeof sub, "%s/%.*s", dir, (int)(slash - fs->f[i].name),
                     fs->f[i].name);
            int known = 0;
            for (size_t k = 0; k < fs->n_sub; k++)
                known |= strcmp(fs->subdir[k], sub) == 0;
            if (!known) {
                if (mkdir(sub, 0700) != 0)
                    return -1;
                snprintf(fs->subdir[fs->n_sub++], sizeof fs->subdir[0], "%s", sub);
            }
        }
        snprintf(fs->path[i], sizeof fs->path[i], "%s/%s", dir, fs->f[i].name);
        FILE *f = fopen(fs->path[i], "wb");
        if (!f)
            return -1;
        size_t w = fs->f[i].len ? fwrite(fs->f[i].data, 1, fs->f[i].len, f) : 0;
        if (fclose(f) != 0 || w != fs->f[i].len)
            return -1;
    }
    return 0;
}

/* Remove what fuzz_files_write made (files, then their directories). */
static inline void fuzz_files_remove(fuzz_files *fs)
{
    for (size_t i = 0; i < fs->n; i++)
        if (fs->path[i][0])
            unlink(fs->path[i]);
    for (size_t k = 0; k < fs->n_sub; k++)
        rmdir(fs->subdir[k]);
}

#endif
