/*
 * crashpulse/traceio.h — reading measured crash-test channels (trace.h)
 * from the formats test data come in, and the measured test a case names
 * (pulse.h). README "Measured pulses" describes each format.
 *
 *   NHTSA EV5 ASCII   a .EV5 description whose INSTRUMENTATION section
 *                     lists the channels (number, sensor, place, axis,
 *                     units, first and last sample, interval in µs), and
 *                     one file NAME.NNN a channel (time<TAB>value);
 *   ISO-MME           (ISO/TS 13499) a test folder NAME.mme +
 *                     Channel/NAME.chn + Channel/NAME.NNN, or a .chn file
 *                     with its channel files beside it; header lines
 *                     "Key :value", NOVALUE, implicit time axis, CRLF,
 *                     UTF-8 or Latin-1;
 *   CSV               csvcols.h: time in the first column, one column a
 *                     channel, units in square brackets.
 *
 *     cp_trace_source *src;
 *     if (cp_trace_open("v10146.EV5", &src, &err) != CP_OK) ...
 *     for (size_t i = 0; i < cp_trace_count(src); i++) ... cp_trace_info_at(src, i)->id ...
 *     cp_trace t;
 *     cp_trace_init(&t);
 *     if (cp_trace_read(src, "93", &t, &err) != CP_OK) ...   // m/s², even time
 *     cp_trace_free(&t);
 *     cp_trace_close(src);
 *
 * A channel read is checked whole: the sample count the header gives, a
 * time axis that increases evenly (each time within 1 % of a sample
 * interval of t0 + i dt), finite numbers, text not binary, and a unit of
 * acceleration (g, G'S, m/s², ft/s²; g is standard gravity). Errors name
 * file:line, what was expected and what was found, with CP_ERR_INPUT (a
 * bad file) or CP_ERR_IO (one that cannot be read): exit status 2.
 */
#ifndef CRASHPULSE_TRACEIO_H
#define CRASHPULSE_TRACEIO_H

#include <stddef.h>

#include "crashpulse/case.h"
#include "crashpulse/pulse.h"
#include "crashpulse/status.h"
#include "crashpulse/trace.h"

typedef enum cp_trace_format {
    CP_TRACE_EV5 = 0,
    CP_TRACE_MME,
    CP_TRACE_CSV
} cp_trace_format;

typedef struct cp_trace_info {
    char id[64];                  /* what --channel / *.channel names: "93", a code, a column */
    char desc[CP_TRACE_TEXT_MAX]; /* sensor, place, axis where the source says */
    char unit[32];                /* as written; "" where only the channel file says */
    char quantity[32];            /* "acceleration", "force", ... or "" if unknown */
    size_t n;                     /* samples; 0 where only the channel file says */
    double t0, dt;                /* s; 0 where only the channel file says */
    /* ISO-MME: where the channel's own file is there, unit, quantity,
     * samples, times and description are its header's; a plain sentence
     * when that header disagrees with the channel list (another channel
     * code), which makes cp_trace_read refuse the channel; else "". */
    char warning[400];
} cp_trace_info;

typedef struct cp_trace_source cp_trace_source;

/* Open a test: an .EV5 file, an ISO-MME folder or .mme or .chn file, or a
 * CSV file (the format follows the name and, failing that, the content).
 * Reads the channel list only. *out owned by the caller (cp_trace_close). */
cp_status cp_trace_open(const char *path, cp_trace_source **out, cp_error *err);
void cp_trace_close(cp_trace_source *s); /* NULL allowed */

cp_trace_format cp_trace_source_format(const cp_trace_source *s);
const char *cp_trace_format_name(cp_trace_format f); /* "NHTSA EV5", "ISO-MME", "CSV" */
/* The file that describes the test (the .EV5, the .chn, the CSV). */
const char *cp_trace_source_path(const cp_trace_source *s);
/* The test's title as the source gives it (EV5 TEST, .mme Title), or "". */
const char *cp_trace_source_title(const cp_trace_source *s);
size_t cp_trace_count(const cp_trace_source *s);
const cp_trace_info *cp_trace_info_at(const cp_trace_source *s, size_t i);

/* Read one channel, named as its id (EV5: the channel number, "93" or
 * "093"; ISO-MME: the channel code or its number in the .chn, "1" or
 * "001"; CSV: the column name). *out (initialised) receives m/s².
 * An ISO-MME channel file whose own "Channel code" is not the one the
 * channel list gives for it is refused (CP_ERR_INPUT naming both codes,
 * files and lines): which sensor its samples are from is not known. */
cp_status cp_trace_read(const cp_trace_source *s, const char *channel, cp_trace *out,
                        cp_error *err);

/* The same for a channel of any quantity (a force, a moment): values in SI
 * where crashpulse knows the unit, else as written; every other check as
 * cp_trace_read. */
cp_status cp_trace_read_any(const cp_trace_source *s, const char *channel, cp_trace *out,
                            cp_error *err);

/* The measured test of case c ([experiment] trace, struck.channel,
 * striking.channel, *.invert, cfc, t0): reads and makes the pulses, with
 * one first-contact time for both channels (given, 0 with a pre-trigger,
 * else the earlier detected start), and the pair metrics when both cars
 * are measured, with the case's masses and speeds. *m initialised by
 * cp_measured_init; free with cp_measured_free. */
cp_status cp_measured_load(const cp_case *c, cp_measured *m, cp_error *err);

/* Take the experiment values case c does not give from m: Δv1, Δv2 at the
 * end of contact (pair) or of each pulse, Δt and e (pair). Returns a bit
 * set of what was filled: 1 dv1, 2 dv2, 4 dt, 8 e. */
unsigned cp_measured_fill_experiment(const cp_measured *m, cp_case *c);

#endif
