/*
 * crashpulse/version.h — the version of the crashpulse headers, and of the
 * library a program linked (which may differ when a shared library was
 * upgraded under it):
 *
 *     if (cp_version_number() / 10000 != CP_VERSION_MAJOR) ... // incompatible
 *     printf("crashpulse %s\n", cp_version());
 *
 * The Makefile reads the version from this file: it is the one place the
 * number is written.
 */
#ifndef CRASHPULSE_VERSION_H
#define CRASHPULSE_VERSION_H

#define CP_VERSION_MAJOR 0
#define CP_VERSION_MINOR 1
#define CP_VERSION_PATCH 0
#define CP_VERSION_STRING "0.1.0"

/* The linked library's version, "MAJOR.MINOR.PATCH" (static string). */
const char *cp_version(void);
/* The linked library's MAJOR * 10000 + MINOR * 100 + PATCH. */
int cp_version_number(void);

#endif
