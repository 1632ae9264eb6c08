/*
 * crashpulse/fileio.h — writing output files safely: every product is first
 * written to a temporary file in the directory of its final path and renamed
 * over it only when complete, so a failure never leaves a partial file and
 * never destroys an earlier one. An existing character device or FIFO
 * (/dev/stdout, /dev/full, a pipe) is written through instead, so that its
 * own error (ENOSPC) is reported and the device node is never replaced; a
 * symbolic link keeps pointing at the file it names, which is replaced; a
 * dangling symbolic link is refused. Replacing a file keeps its permission
 * bits and, where permitted, its owner and group.
 *
 * Signals: after cp_atomic_install_signal_cleanup (the program calls it
 * first thing), SIGTERM, SIGINT, SIGHUP and SIGXFSZ (a write past the file
 * size limit, ulimit -f) remove every temporary file that exists at that
 * moment and then end the process as the signal would have. With SIGXFSZ
 * ignored such a write fails (EFBIG) and the output is abandoned.
 * SIGKILL cannot be caught: it may leave a ".NAME.XXXXXX" file beside the
 * target, never a partial target.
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

#include <stddef.h>

#define CP_PATH_MAX 4096
/* Temporary files that can exist at once and still be removed on a signal
 * (a report's figure set takes two per figure). */
#define CP_ATOMIC_MAX_OPEN 4096

typedef struct cp_atomic {
    char path[CP_PATH_MAX];     /* final path */
    char tmp_path[CP_PATH_MAX]; /* temporary file beside it */
    FILE *fp;                   /* open for writing ("wb") on tmp_path, or on
                                 * path itself when through is set */
    int through;                /* writing straight to a device or FIFO */
    int slot;                   /* entry in the signal clean-up table, or -1 */
    int finished;               /* complete on disk and closed (cp_atomic_finish) */
} cp_atomic;

/* Install the SIGTERM, SIGINT, SIGHUP and SIGXFSZ handler that removes the
 * temporary files of every cp_atomic not yet committed or aborted, then
 * re-raises the signal (default action). A signal the process inherited as
 * ignored stays ignored. Call once, before any thread starts. */
void cp_atomic_install_signal_cleanup(void);
/* Number of temporary files registered for removal right now (tests). */
size_t cp_atomic_open_count(void);

/* Create the temporary file (or open the device). Fails with CP_ERR_IO
 * naming the directory when it does not exist or is not writable, and for
 * an existing path that is a directory or another kind of special file. */
cp_status cp_atomic_begin(cp_atomic *a, const char *path, cp_error *err);
/* Flush, fsync and close the temporary file, then rename it to the final
 * path. On any failure the temporary file is removed and the final path is
 * left as it was. A closed a->fp (set to NULL by the caller) is allowed. */
cp_status cp_atomic_commit(cp_atomic *a, cp_error *err);
/* Complete the temporary file on disk (flush, fsync, close; a->fp becomes
 * NULL) without renaming it: a set of many files then holds no descriptor
 * per file until its commit. On failure the file is removed, as by abort. */
cp_status cp_atomic_finish(cp_atomic *a, cp_error *err);
/* Close and remove the temporary file. Safe to call twice. */
void cp_atomic_abort(cp_atomic *a);

/* A set of files written all or nothing: each is begun (and written) as
 * with cp_atomic_begin, and none is renamed into place until
 * cp_atomic_set_commit, so a failure while any of them is being produced
 * leaves no new file and every earlier one as it was.
 *
 *     cp_atomic_set set;
 *     cp_atomic *a;
 *     cp_atomic_set_init(&set);
 *     for (...) {
 *         if (cp_atomic_set_begin(&set, path, &a, &err) != CP_OK) goto fail;
 *         ... write to a->fp; on failure: goto fail ...
 *     }
 *     return cp_atomic_set_commit(&set, &err);   // frees the set
 *   fail:
 *     cp_atomic_set_abort(&set);                  // frees the set
 *
 * Commit first completes every file on disk (flush, fsync, close), and only
 * when all are complete renames them: a write error in any (a full disk)
 * leaves every earlier file as it was. Renaming n files is not one atomic
 * step: when a rename itself fails (after every file was complete), the
 * files the set had newly added are removed again, but an earlier file that
 * one of the renames already replaced keeps its new content. */
typedef struct cp_atomic_set {
    cp_atomic **files;
    unsigned char *existed; /* the final path existed before the set began it */
    size_t n, cap;
} cp_atomic_set;

void cp_atomic_set_init(cp_atomic_set *s);
/* Begin one more file of the set; *out (owned by the set) is open on its
 * temporary file. On failure nothing is added and the set is unchanged. */
cp_status cp_atomic_set_begin(cp_atomic_set *s, const char *path, cp_atomic **out,
                              cp_error *err);
/* Commit the files in the order they were begun. On the first failure the
 * rest are aborted and the files committed before it that did not exist
 * before are removed. Frees the set either way. */
cp_status cp_atomic_set_commit(cp_atomic_set *s, cp_error *err);
/* Abort every file of the set and free it. Safe on an empty set. */
void cp_atomic_set_abort(cp_atomic_set *s);

/* Create directory dir and any missing parents, as mkdir -p (mode 0777
 * less the umask). *n_made (may be NULL) receives how many directories
 * were created: the last *n_made components of dir, for
 * cp_remove_made_dirs. CP_ERR_IO when a component exists and is not a
 * directory, or cannot be created. */
cp_status cp_make_dirs(const char *dir, size_t *n_made, cp_error *err);
/* Remove the n_made innermost directories of dir that cp_make_dirs
 * created, as long as they are empty (a directory holding anything stays). */
void cp_remove_made_dirs(const char *dir, size_t n_made);

/* Directory holding fonts/ and templates/ (the data directory): what the
 * program set with cp_set_data_dir, else the one the library was built for
 * (cp_data_dir_built_in: the checkout for a build in place, or
 * PREFIX/share/crashpulse for an installed one). Never NULL. The library
 * reads no environment variable: the crashpulse program looks the
 * directory up (--data-dir, CRASHPULSE_DATA_DIR, beside the executable,
 * the checkout; README "Data directory") and sets it. */
const char *cp_data_dir(void);
/* Set the data directory for the whole process (NULL: the built-in one);
 * call it before any other crashpulse call, not while other threads use
 * the library. CP_ERR_INPUT for an empty or too long path. */
cp_status cp_set_data_dir(const char *dir, cp_error *err);
/* The data directory compiled into the library: the checkout it was built
 * in while that still holds the data, else PREFIX/share/crashpulse. */
const char *cp_data_dir_built_in(void);
/* Fill buf with cp_data_dir()/sub/name; returns buf. */
char *cp_data_path(char *buf, size_t n, const char *sub, const char *name);

/* Largest file cp_read_file reads. */
#define CP_READ_MAX_BYTES ((size_t)256 << 20)
/* Largest case file or report template (a case with 60000 scenarios is
 * about 3 MiB). */
#define CP_INPUT_MAX_BYTES ((size_t)16 << 20)

/* Read a whole regular file of at most max_bytes into a NUL-terminated
 * malloc'd buffer (caller frees *data; *len may be NULL). A directory, a
 * device (/dev/zero), a FIFO or a socket is refused at once, without
 * reading (a FIFO without a writer does not block): CP_ERR_IO naming what
 * it is. A file larger than max_bytes is refused before it is read
 * (CP_ERR_INPUT naming the limit), and one that grows while being read
 * stops being read at max_bytes + 1. */
cp_status cp_read_file_max(const char *path, size_t max_bytes, char **data, size_t *len,
                           cp_error *err);
/* cp_read_file_max with CP_READ_MAX_BYTES. */
cp_status cp_read_file(const char *path, char **data, size_t *len, cp_error *err);

/* The path of the file `to` as seen from the directory from_dir
 * ("../data/test.EV5"), both resolved to their canonical names first, so
 * that a report shows where a file lies relative to its case file and not
 * where the checkout happens to be. NULL when either does not exist or the
 * result does not fit n bytes. */
char *cp_path_relative(const char *from_dir, const char *to, char *buf, size_t n);

#endif
