/* fileio.c — temporary-file-and-rename output, data directory (fileio.h). */
#include "crashpulse/fileio.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "crashpulse/grow.h"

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

/* ---- temporary files removed on SIGTERM, SIGINT, SIGHUP, SIGXFSZ ---------
 *
 * The one piece of process-wide state in crashpulse: a fixed table of the
 * temporary files that exist right now, so that a signal handler can remove
 * them with nothing but unlink (async-signal-safe, POSIX.1-2008 2.4.3). A
 * slot is claimed and released with lock-free atomics, so threads may begin
 * and commit files concurrently and the handler never reads a half-written
 * path: a slot is LIVE only after its path is complete, and is taken back
 * to FREE before its path may change. */
enum { TMP_FREE = 0, TMP_WRITING = 1, TMP_LIVE = 2 };
/* States apart from the paths, so that looking for a slot touches only the
 * states' few pages. */
static atomic_int tmp_state[CP_ATOMIC_MAX_OPEN];
static char tmp_path_of[CP_ATOMIC_MAX_OPEN][CP_PATH_MAX];

static int tmp_register(const char *path)
{
    for (int i = 0; i < CP_ATOMIC_MAX_OPEN; i++) {
        int expect = TMP_FREE;
        if (atomic_compare_exchange_strong(&tmp_state[i], &expect, TMP_WRITING)) {
            snprintf(tmp_path_of[i], sizeof tmp_path_of[i], "%s", path);
            atomic_store(&tmp_state[i], TMP_LIVE);
            return i;
        }
    }
    return -1;
}

static void tmp_release(int slot)
{
    if (slot >= 0 && slot < CP_ATOMIC_MAX_OPEN)
        atomic_store(&tmp_state[slot], TMP_FREE);
}

size_t cp_atomic_open_count(void)
{
    size_t n = 0;
    for (int i = 0; i < CP_ATOMIC_MAX_OPEN; i++)
        n += atomic_load(&tmp_state[i]) != TMP_FREE;
    return n;
}

static void tmp_on_signal(int sig)
{
    int saved = errno;
    for (int i = 0; i < CP_ATOMIC_MAX_OPEN; i++)
        if (atomic_load(&tmp_state[i]) == TMP_LIVE)
            unlink(tmp_path_of[i]);
    errno = saved;
    /* SA_RESETHAND restored the default action: the signal, unblocked when
     * the handler returns, ends the process with its usual status. */
    raise(sig);
}

void cp_atomic_install_signal_cleanup(void)
{
    /* SIGXFSZ: a write past the file size limit (ulimit -f); where it is
     * ignored, the write fails with EFBIG instead, and the failed output
     * is abandoned like any other */
    static const int sigs[] = {SIGTERM, SIGINT, SIGHUP, SIGXFSZ};
    for (size_t i = 0; i < sizeof sigs / sizeof sigs[0]; i++) {
        struct sigaction old, sa;
        if (sigaction(sigs[i], NULL, &old) != 0 || old.sa_handler == SIG_IGN)
            continue; /* ignored by whoever started us (nohup): keep it so */
        memset(&sa, 0, sizeof sa);
        sa.sa_handler = tmp_on_signal;
        sigemptyset(&sa.sa_mask);
        sa.sa_flags = SA_RESETHAND;
        (void)sigaction(sigs[i], &sa, NULL);
    }
}

/* ---- one file ------------------------------------------------------------- */

cp_status cp_atomic_begin(cp_atomic *a, const char *path, cp_error *err)
{
    memset(a, 0, sizeof *a); /* finished = 0 */
    a->slot = -1;
    if (!path || !*path)
        return cp_error_set(err, CP_ERR_INPUT, "output path is empty");
    if (strlen(path) + 16 >= sizeof a->path)
        return cp_error_set(err, CP_ERR_INPUT, "output path is too long: %.80s...", path);
    snprintf(a->path, sizeof a->path, "%s", path);

    char dir[CP_PATH_MAX];
    dir_of(path, dir, sizeof dir);
    struct stat st, lst;
    if (stat(dir, &st) != 0)
        return cp_error_set(err, CP_ERR_IO, "%s: output directory %s does not exist",
                            path, dir);
    if (!S_ISDIR(st.st_mode))
        return cp_error_set(err, CP_ERR_IO, "%s: %s is not a directory", path, dir);
    int have_old = 0; /* the regular file replaced: its mode and owner carry over */
    struct stat old;
    if (lstat(path, &lst) == 0 && S_ISLNK(lst.st_mode) && stat(path, &st) != 0)
        /* A live link is followed (its file is replaced); a dangling one is
         * refused rather than replaced by a plain file or followed into a
         * directory nobody checked. */
        return cp_error_set(err, CP_ERR_IO,
                            "%s: is a symbolic link to a file that does not exist; refusing "
                            "to write through it (remove the link or create its target)",
                            path);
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
        have_old = 1;
        old = st;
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
    a->slot = tmp_register(a->tmp_path);
    if (have_old) {
        /* Replacing a file keeps its permissions (a 0600 report stays 0600)
         * and, where permitted, its owner and group. */
        if (fchown(fd, old.st_uid, old.st_gid) != 0 && fchown(fd, (uid_t)-1, old.st_gid) != 0) {
            /* not permitted: the new file is the writer's, as any new file */
        }
        (void)fchmod(fd, old.st_mode & 07777);
    } else {
        /* mkstemp creates 0600; a new product is an ordinary file. */
        mode_t mask = umask(0);
        umask(mask);
        (void)fchmod(fd, 0666 & ~mask);
    }
    a->fp = fdopen(fd, "wb");
    if (!a->fp) {
        int e = errno;
        close(fd);
        unlink(a->tmp_path);
        a->tmp_path[0] = '\0';
        tmp_release(a->slot);
        a->slot = -1;
        return cp_error_set(err, CP_ERR_IO, "%s: %s", path, strerror(e));
    }
    return CP_OK;
}

/* Flush, fsync and close the temporary file: everything but the rename.
 * On failure the temporary file is removed. */
static cp_status atomic_finish(cp_atomic *a, cp_error *err)
{
    if (a->finished && a->tmp_path[0])
        return CP_OK;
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
    a->finished = 1;
    return CP_OK;
}

cp_status cp_atomic_finish(cp_atomic *a, cp_error *err)
{
    if (a->through)
        return CP_OK; /* a device is written through, and closed at commit */
    return atomic_finish(a, err);
}

/* Rename the finished temporary file over the final path. */
static cp_status atomic_publish(cp_atomic *a, cp_error *err)
{
    if (rename(a->tmp_path, a->path) != 0) {
        int e = errno;
        cp_atomic_abort(a);
        return cp_error_set(err, CP_ERR_IO, "%s: cannot replace: %s", a->path, strerror(e));
    }
    a->tmp_path[0] = '\0';
    tmp_release(a->slot);
    a->slot = -1;
    return CP_OK;
}

static cp_status through_commit(cp_atomic *a, cp_error *err)
{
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

cp_status cp_atomic_commit(cp_atomic *a, cp_error *err)
{
    if (a->through)
        return through_commit(a, err);
    cp_status st = atomic_finish(a, err);
    return st == CP_OK ? atomic_publish(a, err) : st;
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
    tmp_release(a->slot);
    a->slot = -1;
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
    /* files and existed share s->cap, which moves once both have grown */
    size_t cap_files = s->cap, cap_existed = s->cap;
    cp_atomic **nf = cp_grow(s->files, &cap_files, s->n + 1, sizeof *nf);
    if (!nf)
        return cp_error_set(err, CP_ERR_NOMEM, "%s: out of memory", path);
    s->files = nf;
    unsigned char *ne = cp_grow(s->existed, &cap_existed, s->n + 1, sizeof *ne);
    if (!ne)
        return cp_error_set(err, CP_ERR_NOMEM, "%s: out of memory", path);
    s->existed = ne;
    s->cap = cap_files;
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
    /* First every file is made complete on disk (a full disk shows here, at
     * fsync or close), and only then is any renamed: a write failure leaves
     * every earlier file as it was. */
    cp_status rc = CP_OK;
    for (size_t i = 0; i < s->n && rc == CP_OK; i++) {
        cp_atomic *a = s->files[i];
        if (!a->through) {
            rc = atomic_finish(a, err);
        } else if (!a->fp || fflush(a->fp) != 0 || ferror(a->fp)) {
            /* a device's own error (ENOSPC of /dev/full) shows here too */
            int e = errno;
            rc = cp_error_set(err, CP_ERR_IO, "%s: write failed: %s", a->path,
                              strerror(e ? e : EIO));
        }
    }
    if (rc != CP_OK) {
        cp_atomic_set_abort(s);
        return rc;
    }
    size_t i = 0;
    for (; i < s->n && rc == CP_OK; i++)
        rc = s->files[i]->through ? through_commit(s->files[i], err)
                                  : atomic_publish(s->files[i], err);
    if (rc != CP_OK) {
        /* files[i - 1] failed and was aborted */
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
    return cp_read_file_max(path, CP_READ_MAX_BYTES, data, len, err);
}

/* "a character device", ... for a message about a file that is not regular. */
static const char *file_kind(mode_t m)
{
    return S_ISDIR(m)    ? "a directory"
           : S_ISCHR(m)  ? "a character device"
           : S_ISBLK(m)  ? "a block device"
           : S_ISFIFO(m) ? "a pipe (FIFO)"
           : S_ISSOCK(m) ? "a socket"
                         : "not a regular file";
}

static void size_text(size_t n, char *buf, size_t size)
{
    if (n >= ((size_t)1 << 20) && n % ((size_t)1 << 20) == 0)
        snprintf(buf, size, "%zu MiB", n >> 20);
    else
        snprintf(buf, size, "%zu bytes", n);
}

cp_status cp_read_file_max(const char *path, size_t max_bytes, char **data, size_t *len,
                           cp_error *err)
{
    *data = NULL;
    if (len)
        *len = 0;
    /* O_NONBLOCK: opening a FIFO with no writer returns at once, so that it
     * is refused below instead of waiting for ever. */
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
        int e = errno;
        struct stat st;
        if (e == EISDIR || (stat(path, &st) == 0 && S_ISDIR(st.st_mode)))
            return cp_error_set(err, CP_ERR_IO, "%s: is a directory, expected a file", path);
        return cp_error_set(err, CP_ERR_IO, "%s: cannot open: %s", path, strerror(e));
    }
    struct stat st;
    if (fstat(fd, &st) != 0) {
        int e = errno;
        close(fd);
        return cp_error_set(err, CP_ERR_IO, "%s: cannot read: %s", path, strerror(e));
    }
    if (!S_ISREG(st.st_mode)) {
        close(fd);
        if (S_ISDIR(st.st_mode))
            return cp_error_set(err, CP_ERR_IO, "%s: is a directory, expected a file", path);
        return cp_error_set(err, CP_ERR_IO, "%s: is %s, expected a regular file", path,
                            file_kind(st.st_mode));
    }
    char limit[32];
    size_text(max_bytes, limit, sizeof limit);
    if (st.st_size < 0 || (unsigned long long)st.st_size > (unsigned long long)max_bytes) {
        close(fd);
        return cp_error_set(err, CP_ERR_INPUT, "%s: file of %lld bytes is larger than %s",
                            path, (long long)st.st_size, limit);
    }
    int fl = fcntl(fd, F_GETFL);
    if (fl >= 0)
        (void)fcntl(fd, F_SETFL, fl & ~O_NONBLOCK);
    /* The size from fstat, plus one byte to see a file that grew meanwhile;
     * the read never goes past max_bytes + 1. */
    size_t cap = (size_t)st.st_size + 2, n = 0;
    char *buf = malloc(cap);
    if (!buf) {
        close(fd);
        return cp_error_set(err, CP_ERR_NOMEM, "%s: out of memory", path);
    }
    for (;;) {
        if (n + 1 >= cap) {
            if (n > max_bytes) {
                free(buf);
                close(fd);
                return cp_error_set(err, CP_ERR_INPUT, "%s: file larger than %s", path, limit);
            }
            size_t nc = cap * 2 > max_bytes + 2 ? max_bytes + 2 : cap * 2;
            char *nb = realloc(buf, nc);
            if (!nb) {
                free(buf);
                close(fd);
                return cp_error_set(err, CP_ERR_NOMEM, "%s: out of memory", path);
            }
            buf = nb;
            cap = nc;
        }
        ssize_t got = read(fd, buf + n, cap - 1 - n);
        if (got < 0 && errno == EINTR)
            continue;
        if (got < 0) {
            int e = errno;
            free(buf);
            close(fd);
            return cp_error_set(err, CP_ERR_IO, "%s: read error: %s", path, strerror(e));
        }
        if (got == 0)
            break;
        n += (size_t)got;
    }
    close(fd);
    if (n > max_bytes) {
        free(buf);
        return cp_error_set(err, CP_ERR_INPUT, "%s: file larger than %s", path, limit);
    }
    buf[n] = '\0';
    *data = buf;
    if (len)
        *len = n;
    return CP_OK;
}
