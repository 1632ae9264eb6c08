/* textlist.c — sentences collected into fixed arrays (textlist.h). */
#include "crashpulse/textlist.h"

#include <stdio.h>
#include <string.h>

int cp_textlist_vadd(char *slots, size_t len, size_t max, size_t *n, const char *fmt,
                     va_list ap)
{
    if (max == 0 || len == 0)
        return -1;
    if (*n >= max) {
        snprintf(slots + (max - 1) * len, len,
                 "More warnings were raised than the %zu that can be listed; the rest are "
                 "not shown.",
                 max - 1);
        return -1;
    }
    vsnprintf(slots + (*n)++ * len, len, fmt, ap);
    return 0;
}

int cp_text_append(char *buf, size_t n, const char *fmt, ...)
{
    size_t l = strnlen(buf, n);
    if (l + 1 >= n)
        return -1;
    va_list ap;
    va_start(ap, fmt);
    int w = vsnprintf(buf + l, n - l, fmt, ap);
    va_end(ap);
    return w >= 0 && (size_t)w < n - l ? 0 : -1;
}
