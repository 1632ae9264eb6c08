/*
 * crashpulse/fileio.h — writing output files safely: every product is first
 * written to a temporary file in the directory of its final path and renamed
 * over it only when complete, so a failure never leaves a partial file and
 * never destroys an earlier one. An existing character device or FIFO
 * (/dev/stdout, /dev/full, a pipe) is written through instead, so that its
 * own error (ENOSPC) is reported and the device node is never replaced; a
 * symbolic link keeps pointing at the file it names, which is replaced.
 *
 *     cp_atomic a;
 *     if (cp_atomic_begin(&a, "out/fig.png", &err) != CP_OK) return ...;
 *     ... write to a.tmp_path (or a.fp) ...
 *     if (failed) { cp_atomic_abort(&a); return ...; }
 *     return cp_atomic_commit(&a, &err);   // fsync + rename; aborts on error
 *
 * Also: where the data files (fonts/, templates/) are found.
 */
#ifndef CRASHPULSE_FILEIO_H
#define CRASHPULSE_FILEIO_H

#include <stdio.h>

#include "crashpulse/status.h"

#define CP_PATH_MAX 4096

typedef struct cp_atomic {
    char path[CP_PATH_MAX];     /* final path */
    char tmp_path[CP_PATH_MAX]; /* temporary file beside it */
    FILE *fp;                   /* open for writing ("wb") on tmp_path, or on
                                 * path itself when through is set */
    int through;                /* writing straight to a device or FIFO */
} cp_atomic;

/* Create the temporary file (or open the device). Fails with CP_ERR_IO
 * naming the directory when it does not exist or is not writable, and for
 * an existing path that is a directory or another kind of special file. */
cp_status cp_atomic_begin(cp_atomic *a, const char *path, cp_error *err);
/* Flush, fsync and close the temporary file, then rename it to the final
 * path. On any failure the temporary file is removed and the final path is
 * left as it was. A closed a->fp (set to NULL by the caller) is allowed. */
cp_status cp_atomic_commit(cp_atomic *a, cp_error *err);
/* Close and remove the temporary file. Safe to call twice. */
void cp_atomic_abort(cp_atomic *a);

/* Directory holding fonts/ and templates/: $CRASHPULSE_DATA_DIR if set, else
 * the source tree the program was built from. Never NULL. */
const char *cp_data_dir(void);
/* Fill buf with cp_data_dir()/sub/name; returns buf. */
char *cp_data_path(char *buf, size_t n, const char *sub, const char *name);

/* Read a whole file into a NUL-terminated malloc'd buffer (caller frees). */
cp_status cp_read_file(const char *path, char **data, size_t *len, cp_error *err);

#endif
