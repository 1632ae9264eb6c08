/*
 * crashpulse/status.h — the one status type of crashpulse.
 *
 * Every fallible function returns a cp_status and, when it fails, fills a
 * caller-owned cp_error with a sentence a user can act on (file, line, key,
 * what was expected, what was found). Pass NULL for err to ignore the text.
 *
 *     cp_error err;
 *     if (cp_something(..., &err) != CP_OK) {
 *         fprintf(stderr, "crashpulse: %s\n", err.msg);
 *         return cp_status_exit_code(err.status);
 *     }
 */
#ifndef CRASHPULSE_STATUS_H
#define CRASHPULSE_STATUS_H

#include <stdarg.h>

typedef enum cp_status {
    CP_OK = 0,
    CP_ERR_INPUT,       /* bad case file, option, value or unit      -> exit 2 */
    CP_ERR_IO,          /* file cannot be read or written            -> exit 2 */
    CP_ERR_UNREACHABLE, /* a target (fit, curve B) cannot be reached -> exit 1 */
    CP_ERR_SOLVER,      /* integrator failure, step limit            -> exit 1 */
    CP_ERR_NOMEM,       /* allocation failed                         -> exit 1 */
    CP_ERR_INTERNAL     /* a library (cairo, libharu) failed         -> exit 1 */
} cp_status;

#define CP_ERROR_MSG_MAX 1024

typedef struct cp_error {
    cp_status status;
    char msg[CP_ERROR_MSG_MAX];
} cp_error;

/* Static name of a status ("input error", ...). Never NULL. */
const char *cp_status_str(cp_status st);

/* Process exit code for a status: 0 ok, 2 bad input or I/O, 1 otherwise. */
int cp_status_exit_code(cp_status st);

/* Fill err (if not NULL) with st and a printf-formatted message; returns st
 * so that callers can write `return cp_error_set(err, CP_ERR_INPUT, ...)`. */
cp_status cp_error_set(cp_error *err, cp_status st, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Prefix an existing message with context ("case.ini: ..."), keeping status. */
cp_status cp_error_prefix(cp_error *err, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* Reset err to CP_OK with an empty message. */
void cp_error_clear(cp_error *err);

#endif
