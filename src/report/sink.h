/*
 * sink.h — putting a finished product (a PDF in memory) at its path
 * without ever leaving half a file: regular files (and new paths) go
 * through a temporary file renamed over the target (fileio.h); an existing
 * character device or FIFO (/dev/stdout, /dev/full, a pipe) is written
 * through, so its own error (ENOSPC) is reported and the device node is
 * never replaced. Private to the report layer.
 */
#ifndef CP_REPORT_SINK_H
#define CP_REPORT_SINK_H

#include <stddef.h>

#include "crashpulse/status.h"

/* Write len bytes of data to path (see above). CP_ERR_IO naming the path
 * and the system's reason on failure. */
cp_status cp_sink_write(const char *path, const unsigned char *data, size_t len,
                        cp_error *err);

#endif
