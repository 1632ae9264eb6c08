/* fileio.c — temporary-file-and-rename output, data directory (fileio.h). */
#include "crashpulse/fileio.h"

#include <errno.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#ifndef CP_DATA_DIR
#define CP_DATA_DIR "."
#endif

static void dir_of(const char *path, char *dir, size_t n)
{
    const char *slash = strrchr(path, '/');
    if (!slash)
        snprintf(dir, n, ".");
    else if (slash == path)
        snprintf(dir, n, "/");
    else
        snprintf(dir, n, "%.*s", (int)(slash - path), path);
}

cp_status cp_atomic_begin(cp_atomic *a, const char *path, cp_error *err)
{
    memset(a, 0, sizeof *a);
    if (!path || !*path)
        return cp_error_set(err, CP_ERR_INPUT, "output path is empty");
    if (strlen(path) + 16 >= sizeof a->path)
        return cp_error_set(err, CP_ERR_INPUT, "output path is too long: %.80s...", path);
    snprintf(a->path, sizeof a->path, "%s", path);

    char dir[CP_PATH_MAX];
    dir_of(path, dir, sizeof dir);
    struct stat st;
    if (stat(dir, &st) != 0)
        return cp_error_set(err, CP_ERR_IO, "%s: output directory %s does not exist",
                            path, dir);
    if (!S_ISDIR(st.st_mode))
        return cp_error_set(err, CP_ERR_IO, "%s: %s is not a directory", path, dir);
    if (stat(path, &st) == 0) {
        if (S_ISDIR(st.st_mode))
            return cp_error_set(err, CP_ERR_IO, "%s: is a directory, expected a file name",
                                path);
        if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode)) {
            /* a device or pipe: renaming a file over it would replace the
             * node, so write to it and let it report its own errors */
            a->fp = fopen(path, "wb");
            if (!a->fp)
                return cp_error_set(err, CP_ERR_IO, "%s: cannot open for writing: %s", path,
                                    strerror(errno));
            a->through = 1;
            return CP_OK;
        }
        if (!S_ISREG(st.st_mode))
            return cp_error_set(err, CP_ERR_IO,
                                "%s: exists and is neither a regular file nor a character "
                                "device or pipe; refusing to replace it",
                                path);
        struct stat lst;
        char real[PATH_MAX];
        if (lstat(path, &lst) == 0 && S_ISLNK(lst.st_mode) && realpath(path, real)) {
            /* replace the file the link names, keep the link */
            if (strlen(real) + 16 >= sizeof a->path)
                return cp_error_set(err, CP_ERR_INPUT, "output path is too long: %.80s...",
                                    real);
            snprintf(a->path, sizeof a->path, "%s", real);
            path = a->path;
            dir_of(path, dir, sizeof dir);
        }
    }

    snprintf(a->tmp_path, sizeof a->tmp_path, "%s/.%s.XXXXXX", dir,
             strrchr(path, '/') ? strrchr(path, '/') + 1 : path);
    int fd = mkstemp(a->tmp_path);
    if (fd < 0) {
        int e = errno;
        a->tmp_path[0] = '\0';
        return cp_error_set(err, CP_ERR_IO, "%s: cannot write in directory %s: %s", path,
                            dir, strerror(e));
    }
    /* mkstemp creates 0600; products are ordinary files. */
    mode_t mask = umask(0);
    umask(mask);
    (void)fchmod(fd, 0666 & ~mask);
    a->fp = fdopen(fd, "wb");
    if (!a->fp) {
        int e = errno;
        close(fd);
        unlink(a->tmp_path);
        a->tmp_path[0] = '\0';
        return cp_error_set(err, CP_ERR_IO, "%s: %s", path, strerror(e));
    }
    return CP_OK;
}

cp_status cp_atomic_commit(cp_atomic *a, cp_error *err)
{
    if (a->through) {
        int bad = !a->fp || fflush(a->fp) != 0 || ferror(a->fp);
        int e = errno;
        if (a->fp && fclose(a->fp) != 0 && !bad) {
            bad = 1;
            e = errno;
        }
        a->fp = NULL;
        a->through = 0;
        if (bad)
            return cp_error_set(err, CP_ERR_IO, "%s: write failed: %s", a->path,
                                strerror(e ? e : EIO));
        return CP_OK;
    }
    if (!a->tmp_path[0])
        return cp_error_set(err, CP_ERR_INTERNAL, "%s: no temporary file to commit", a->path);
    if (a->fp) {
        int bad = fflush(a->fp) != 0 || ferror(a->fp);
        int e = errno;
        if (!bad && fsync(fileno(a->fp)) != 0) {
            bad = 1;
            e = errno;
        }
        if (fclose(a->fp) != 0 && !bad) {
            bad = 1;
            e = errno;
        }
        a->fp = NULL;
        if (bad) {
            cp_atomic_abort(a);
            return cp_error_set(err, CP_ERR_IO, "%s: write failed: %s", a->path,
                                strerror(e ? e : EIO));
        }
    } else {
        /* Written by a library through tmp_path: check it made it to disk. */
        FILE *f = fopen(a->tmp_path, "rb+");
        int e = errno;
        if (!f || fsync(fileno(f)) != 0) {
            e = errno;
            if (f)
                fclose(f);
            cp_atomic_abort(a);
            return cp_error_set(err, CP_ERR_IO, "%s: write failed: %s", a->path, strerror(e));
        }
        fclose(f);
    }
    if (rename(a->tmp_path, a->path) != 0) {
        int e = errno;
        cp_atomic_abort(a);
        return cp_error_set(err, CP_ERR_IO, "%s: cannot replace: %s", a->path, strerror(e));
    }
    a->tmp_path[0] = '\0';
    return CP_OK;
}

void cp_atomic_abort(cp_atomic *a)
{
    if (a->fp) {
        fclose(a->fp);
        a->fp = NULL;
    }
    if (a->tmp_path[0]) {
        unlink(a->tmp_path);
        a->tmp_path[0] = '\0';
    }
    a->through = 0;
}

const char *cp_data_dir(void)
{
    const char *d = getenv("CRASHPULSE_DATA_DIR");
    return d && *d ? d : CP_DATA_DIR;
}

char *cp_data_path(char *buf, size_t n, const char *sub, const char *name)
{
    snprintf(buf, n, "%s/%s/%s", cp_data_dir(), sub, name);
    return buf;
}

cp_status cp_read_file(const char *path, char **data, size_t *len, cp_error *err)
{
    *data = NULL;
    if (len)
        *len = 0;
    FILE *f = fopen(path, "rb");
    if (!f)
        return cp_error_set(err, CP_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    size_t cap = 4096, n = 0;
    char *buf = malloc(cap);
    if (!buf) {
        fclose(f);
        return cp_error_set(err, CP_ERR_NOMEM, "%s: out of memory", path);
    }
    for (;;) {
        if (n + 1 >= cap) {
            if (cap > ((size_t)1 << 30)) {
                free(buf);
                fclose(f);
                return cp_error_set(err, CP_ERR_INPUT, "%s: file larger than 1 GiB", path);
            }
            char *nb = realloc(buf, cap * 2);
            if (!nb) {
                free(buf);
                fclose(f);
                return cp_error_set(err, CP_ERR_NOMEM, "%s: out of memory", path);
            }
            buf = nb;
            cap *= 2;
        }
        size_t got = fread(buf + n, 1, cap - 1 - n, f);
        n += got;
        if (got == 0)
            break;
    }
    int bad = ferror(f);
    fclose(f);
    if (bad) {
        free(buf);
        return cp_error_set(err, CP_ERR_IO, "%s: read error", path);
    }
    buf[n] = '\0';
    *data = buf;
    if (len)
        *len = n;
    return CP_OK;
}
