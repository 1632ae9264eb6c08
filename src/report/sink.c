/* sink.c — atomic or write-through output of a finished product (sink.h). */
#include "report/sink.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "crashpulse/fileio.h"

static cp_status write_through(const char *path, const unsigned char *data, size_t len,
                               cp_error *err)
{
    int fd = open(path, O_WRONLY | O_APPEND);
    if (fd < 0)
        return cp_error_set(err, CP_ERR_IO, "%s: cannot open for writing: %s", path,
                            strerror(errno));
    size_t done = 0;
    while (done < len) {
        ssize_t w = write(fd, data + done, len - done);
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0) {
            int e = w < 0 ? errno : EIO;
            close(fd);
            return cp_error_set(err, CP_ERR_IO, "%s: write failed: %s", path, strerror(e));
        }
        done += (size_t)w;
    }
    if (close(fd) != 0)
        return cp_error_set(err, CP_ERR_IO, "%s: write failed: %s", path, strerror(errno));
    return CP_OK;
}

cp_status cp_sink_write(const char *path, const unsigned char *data, size_t len,
                        cp_error *err)
{
    struct stat st;
    char real[PATH_MAX];
    const char *target = path;
    if (stat(path, &st) == 0) {
        if (S_ISDIR(st.st_mode))
            return cp_error_set(err, CP_ERR_IO, "%s: is a directory, expected a file name",
                                path);
        if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode))
            return write_through(path, data, len, err);
        if (!S_ISREG(st.st_mode))
            return cp_error_set(err, CP_ERR_IO,
                                "%s: exists and is neither a regular file nor a character "
                                "device or pipe; refusing to replace it",
                                path);
        /* through a symbolic link: replace the file it names, keep the link */
        if (realpath(path, real))
            target = real;
    }
    cp_atomic a;
    cp_status s = cp_atomic_begin(&a, target, err);
    if (s != CP_OK)
        return s;
    if (len && fwrite(data, 1, len, a.fp) != len) {
        int e = errno;
        cp_atomic_abort(&a);
        return cp_error_set(err, CP_ERR_IO, "%s: write failed: %s", path,
                            strerror(e ? e : EIO));
    }
    return cp_atomic_commit(&a, err);
}
