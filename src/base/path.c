/* path.c — a file's path as seen from a directory (fileio.h). */
#include "crashpulse/fileio.h"

#include <limits.h>
#include <stdlib.h>
#include <string.h>

char *cp_path_relative(const char *from_dir, const char *to, char *buf, size_t n)
{
    char a[PATH_MAX], b[PATH_MAX];
    if (!from_dir || !to || !buf || n == 0 || !realpath(from_dir, a) || !realpath(to, b))
        return NULL;
    /* the longest common prefix that ends at a component boundary */
    size_t common = 0;
    for (size_t i = 0;; i++) {
        int end_a = a[i] == '\0' || a[i] == '/';
        int end_b = b[i] == '\0' || b[i] == '/';
        if (end_a && end_b)
            common = i;
        if (a[i] != b[i] || a[i] == '\0')
            break;
    }
    if (strcmp(a, "/") == 0)
        common = 0; /* from the root everything is below */
    size_t up = 0;
    for (const char *p = a + common; *p; p++)
        up += *p == '/' && p[1] != '\0';
    const char *rest = b + common;
    if (*rest == '/')
        rest++;
    size_t len = 3 * up + strlen(rest);
    if (len == 0)
        rest = ".";
    if (len + 2 > n)
        return NULL;
    char *w = buf;
    for (size_t i = 0; i < up; i++, w += 3)
        memcpy(w, "../", 3);
    size_t r = strlen(rest);
    memcpy(w, rest, r + 1);
    if (r == 0 && up > 0)
        w[-1] = '\0'; /* "../.." rather than "../../" */
    return buf;
}
