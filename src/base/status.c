/* status.c — status names, exit codes and error messages (see status.h). */
#include "crashpulse/status.h"
#include "crashpulse/version.h"

#include <stdio.h>
#include <string.h>

const char *cp_status_str(cp_status st)
{
    switch (st) {
    case CP_OK: return "ok";
    case CP_ERR_INPUT: return "input error";
    case CP_ERR_IO: return "i/o error";
    case CP_ERR_UNREACHABLE: return "target not reachable";
    case CP_ERR_SOLVER: return "solver failure";
    case CP_ERR_NOMEM: return "out of memory";
    case CP_ERR_INTERNAL: return "internal error";
    }
    return "unknown status";
}

int cp_status_exit_code(cp_status st)
{
    switch (st) {
    case CP_OK: return 0;
    case CP_ERR_INPUT:
    case CP_ERR_IO: return 2;
    default: return 1;
    }
}

cp_status cp_error_set(cp_error *err, cp_status st, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err->msg, sizeof err->msg, fmt, ap);
        va_end(ap);
        err->status = st;
    }
    return st;
}

cp_status cp_error_prefix(cp_error *err, const char *fmt, ...)
{
    if (!err)
        return CP_OK;
    char head[CP_ERROR_MSG_MAX], old[CP_ERROR_MSG_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(head, sizeof head, fmt, ap);
    va_end(ap);
    memcpy(old, err->msg, sizeof old);
    size_t n = strlen(head);
    if (n >= sizeof err->msg)
        n = sizeof err->msg - 1;
    memcpy(err->msg, head, n);
    size_t rest = strlen(old);
    if (rest > sizeof err->msg - 1 - n)
        rest = sizeof err->msg - 1 - n;
    memcpy(err->msg + n, old, rest);
    err->msg[n + rest] = '\0';
    return err->status;
}

void cp_error_clear(cp_error *err)
{
    if (err) {
        err->status = CP_OK;
        err->msg[0] = '\0';
    }
}

/* The version lives beside the status helpers, in the layer every program
 * that uses crashpulse links. */
const char *cp_version(void)
{
    return CP_VERSION_STRING;
}

int cp_version_number(void)
{
    return CP_VERSION_MAJOR * 10000 + CP_VERSION_MINOR * 100 + CP_VERSION_PATCH;
}
