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

/* ---- sets of files ------------------------------------------------------ */

void cp_atomic_set_init(cp_atomic_set *s) { memset(s, 0, sizeof *s); }

static void set_free(cp_atomic_set *s)
{
    for (size_t i = 0; i < s->n; i++)
        free(s->files[i]);
    free(s->files);
    free(s->existed);
    cp_atomic_set_init(s);
}

cp_status cp_atomic_set_begin(cp_atomic_set *s, const char *path, cp_atomic **out,
                              cp_error *err)
{
    *out = NULL;
    if (s->n == s->cap) {
        size_t nc = s->cap ? s->cap * 2 : 16;
        cp_atomic **nf = realloc(s->files, nc * sizeof *nf);
        if (!nf)
            return cp_error_set(err, CP_ERR_NOMEM, "%s: out of memory", path);
        s->files = nf;
        unsigned char *ne = realloc(s->existed, nc);
        if (!ne)
            return cp_error_set(err, CP_ERR_NOMEM, "%s: out of memory", path);
        s->existed = ne;
        s->cap = nc;
    }
    cp_atomic *a = malloc(sizeof *a);
    if (!a)
        return cp_error_set(err, CP_ERR_NOMEM, "%s: out of memory", path);
    struct stat st;
    int existed = lstat(path, &st) == 0;
    cp_status rc = cp_atomic_begin(a, path, err);
    if (rc != CP_OK) {
        free(a);
        return rc;
    }
    s->files[s->n] = a;
    s->existed[s->n] = (unsigned char)existed;
    s->n++;
    *out = a;
    return CP_OK;
}

cp_status cp_atomic_set_commit(cp_atomic_set *s, cp_error *err)
{
    cp_status rc = CP_OK;
    size_t i = 0;
    for (; i < s->n && rc == CP_OK; i++)
        rc = cp_atomic_commit(s->files[i], err);
    if (rc != CP_OK) {
        /* files[i - 1] failed and was aborted by cp_atomic_commit */
        for (size_t k = i; k < s->n; k++)
            cp_atomic_abort(s->files[k]);
        for (size_t k = 0; k + 1 < i; k++)
            if (!s->existed[k] && !s->files[k]->through)
                unlink(s->files[k]->path);
    }
    set_free(s);
    return rc;
}

void cp_atomic_set_abort(cp_atomic_set *s)
{
    for (size_t i = 0; i < s->n; i++)
        cp_atomic_abort(s->files[i]);
    set_free(s);
}

/* ---- directories --------------------------------------------------------- */

/* dir without trailing slashes (but "/" stays "/"), into buf. */
static int trimmed(const char *dir, char *buf, size_t n)
{
    size_t len = strlen(dir);
    while (len > 1 && dir[len - 1] == '/')
        len--;
    if (len == 0 || len >= n)
        return -1;
    memcpy(buf, dir, len);
    buf[len] = '\0';
    return 0;
}

cp_status cp_make_dirs(const char *dir, size_t *n_made, cp_error *err)
{
    if (n_made)
        *n_made = 0;
    char buf[CP_PATH_MAX], deepest[CP_PATH_MAX] = "";
    if (!dir || trimmed(dir, buf, sizeof buf) != 0)
        return cp_error_set(err, CP_ERR_INPUT, "directory path is empty or too long");
    size_t made = 0;
    cp_status rc = CP_OK;
    /* Each prefix that ends before a '/', then the whole path, in turn. */
    for (char *p = buf + 1; rc == CP_OK; p++) {
        if (*p != '/' && *p != '\0')
            continue;
        char saved = *p;
        *p = '\0';
        struct stat st;
        if (p[-1] == '/') {
            /* an empty component ("a//b", or the root): nothing to make */
        } else if (stat(buf, &st) == 0) {
            if (!S_ISDIR(st.st_mode))
                rc = cp_error_set(err, CP_ERR_IO, "%s: exists and is not a directory", buf);
        } else if (mkdir(buf, 0777) == 0) {
            made++;
            snprintf(deepest, sizeof deepest, "%s", buf);
        } else {
            int e = errno;
            if (e == EEXIST) /* a dangling link, or made meanwhile */
                rc = stat(buf, &st) == 0 && S_ISDIR(st.st_mode)
                         ? CP_OK
                         : cp_error_set(err, CP_ERR_IO, "%s: exists and is not a directory",
                                        buf);
            else
                rc = cp_error_set(err, CP_ERR_IO, "%s: cannot create the directory: %s", buf,
                                  strerror(e));
        }
        *p = saved;
        if (saved == '\0')
            break;
    }
    if (rc != CP_OK) {
        cp_remove_made_dirs(deepest, made);
        return rc;
    }
    if (n_made)
        *n_made = made;
    return CP_OK;
}

void cp_remove_made_dirs(const char *dir, size_t n_made)
{
    char buf[CP_PATH_MAX];
    if (!dir || trimmed(dir, buf, sizeof buf) != 0)
        return;
    for (size_t i = 0; i < n_made; i++) {
        if (rmdir(buf) != 0)
            return;
        /* up one component, skipping repeated slashes */
        char *slash = strrchr(buf, '/');
        if (!slash)
            return;
        while (slash > buf && slash[-1] == '/')
            slash--;
        if (slash == buf)
            return;
        *slash = '\0';
    }
}

/* Set once by the program before any work (cp_set_data_dir), read by every
 * layer that loads fonts or templates: a process-wide setting, like the
 * locale, rather than a parameter threaded through every drawing call. */
static char data_dir[CP_PATH_MAX];

#ifndef CP_INSTALL_DATA_DIR
#define CP_INSTALL_DATA_DIR "/usr/local/share/crashpulse"
#endif

const char *cp_data_dir(void)
{
    return data_dir[0] ? data_dir : cp_data_dir_built_in();
}

cp_status cp_set_data_dir(const char *dir, cp_error *err)
{
    if (!dir) {
        data_dir[0] = '\0';
        return CP_OK;
    }
    size_t n = strlen(dir);
    if (n == 0 || n >= sizeof data_dir - 32)
        return cp_error_set(err, CP_ERR_INPUT,
                            "data directory: expected a path of 1 to %zu characters, found %zu",
                            sizeof data_dir - 33, n);
    memcpy(data_dir, dir, n + 1);
    return CP_OK;
}

/* The checkout the library was built in while it still holds the data,
 * else the installed data directory of its PREFIX. */
const char *cp_data_dir_built_in(void)
{
    return access(CP_DATA_DIR "/templates/report-full.tmpl", R_OK) == 0 ? CP_DATA_DIR
                                                                       : CP_INSTALL_DATA_DIR;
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
