/*
 * crashpulse/textlist.h — sentences collected into fixed arrays (base
 * layer): the warnings of an analysis, of a measured pulse, of a fit, and
 * captions built piece by piece.
 */
#ifndef CRASHPULSE_TEXTLIST_H
#define CRASHPULSE_TEXTLIST_H

#include <stdarg.h>
#include <stddef.h>

/* printf into the next of max strings of len bytes each, laid out one after
 * another from slots (a char [max][len] array), *n of them used. When the
 * array is full the last one says so instead, so that no warning is lost
 * without a word; returns 0, or -1 when the array was already full. */
int cp_textlist_vadd(char *slots, size_t len, size_t max, size_t *n, const char *fmt,
                     va_list ap)
#if defined(__GNUC__)
    __attribute__((format(printf, 5, 0)))
#endif
    ;

/* Append to buf (size n, holding a string) what printf would print, cut
 * at the end of buf; returns 0, or -1 when it did not fit whole. */
int cp_text_append(char *buf, size_t n, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

#endif
