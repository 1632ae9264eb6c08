/*
 * crashpulse/units.h — units at the edges: parsing "5000 lb/ft" into SI, and
 * converting SI values to the units a report prints. Inside crashpulse every
 * number is SI.
 *
 *     double k;
 *     if (cp_units_parse("5000 lb/ft", CP_DIM_STIFFNESS, c.g, &k, &err) != CP_OK) ...
 *     // k = 72969.3... N/m; a bare number ("73000") is taken as SI.
 *
 * Spellings: products may be written with a middle dot, '*', '-' or a space
 * ("N·s/m²", "N*s/m2", "kN-s/m^2", "lb s/ft^2"); powers with or without '^',
 * or as a repeated divisor ("ft/s/s"). Informal spellings are read as the
 * unit they name: sec and secs as s, msec as ms, hr as h (km/hr), lbs as lb,
 * fps as ft/s, kph and kmh as km/h, G, gs, Gs, g's and G's as g.
 * Case: US customary and informal symbols (lb, lbs, lbm, lbf, ft, in, mph,
 * fps, kph, kmh, hr, sec, secs) are matched in any case ("MPH", "LBS/IN"),
 * and in a unit that has one the seconds may be written S ("FT/S",
 * "LB-S/FT^2"). SI symbols and prefixes are case-sensitive: "Mm", "MS", "n"
 * and "kn" (the knot) are refused, not read as mm, ms, N or kN; the one
 * exception is "KN", read as kN (no unit is written KN). msec is
 * lower-case only ("Msec" would be mega).
 * "lb" (and "lbs") is a pound mass for a mass and a pound-force for a force
 * (a weight), as in lb/ft and lb·s/ft². "g" is standard gravity's symbol for
 * an acceleration, never a gram: "5 g" for a mass is refused.
 * A refused unit's message names what was expected and what was found, lists
 * what the dimension accepts and suggests the nearest accepted unit of that
 * dimension ("unknown unit 'kmph' ... (did you mean 'km/h'?)").
 * lbf = 0.45359237 kg x 9.80665 m/s^2 always (standard gravity); the g
 * argument only converts weights given for a mass and accelerations in g.
 * Numbers are read in the "C" locale's format whatever the locale ('.' is the
 * decimal point); NaN, infinity and text after the unit are errors.
 * No state: safe from any thread.
 */
#ifndef CRASHPULSE_UNITS_H
#define CRASHPULSE_UNITS_H

#include <stddef.h>

#include "crashpulse/status.h"

typedef enum cp_dim {
    CP_DIM_NONE = 0,  /* dimensionless (exponents, e, f) */
    CP_DIM_MASS,      /* kg; also accepts a weight (N, kN, lbf): m = W/g */
    CP_DIM_FORCE,     /* N */
    CP_DIM_SPEED,     /* m/s */
    CP_DIM_LENGTH,    /* m */
    CP_DIM_TIME,      /* s */
    CP_DIM_ACCEL,     /* m/s^2 (g allowed) */
    CP_DIM_STIFFNESS, /* N/m (for a = 1) */
    CP_DIM_DAMPING,   /* N s/m^2 (for b = c = 1) */
    CP_DIM_IMPULSE,   /* N s */
    CP_DIM_ENERGY     /* J */
} cp_dim;

/* Parse "<number> [unit]" of dimension dim into SI. g converts weights to
 * masses and "g" accelerations. Errors name what was expected and found. */
cp_status cp_units_parse(const char *text, cp_dim dim, double g, double *si, cp_error *err);

/* Factor f with value_in_unit = si / f, for a unit of dimension dim
 * ("km/h" -> 1/3.6). CP_ERR_INPUT for an unknown or wrong-dimension unit. */
cp_status cp_units_factor(const char *unit, cp_dim dim, double g, double *f, cp_error *err);

/* Static description of what a dimension accepts, for messages:
 * "a speed (m/s, km/h, mph, ft/s)". Never NULL. */
const char *cp_units_dim_str(cp_dim dim);

/* The SI unit crashpulse prints for dim: "kg", "N", "m/s", "m", "s",
 * "m/s²", "N/m", "N·s/m²", "N·s", "J" (UTF-8); "" for CP_DIM_NONE or an
 * unknown dim. Never NULL. */
const char *cp_units_si_name(cp_dim dim);

/* The SI value si in the US customary unit of dim, for output:
 *
 *     mass lb, force lbf, speed mph, length in, acceleration ft/s²,
 *     stiffness lb/ft, damping lb·s/ft² (lb meaning lbf, as in the paper),
 *     impulse lbf·s, energy ft·lbf.
 *
 * Returns 1 and sets *value = si / factor and *unit to the unit's static
 * UTF-8 name (which cp_units_parse reads back). Returns 0 for a dimension
 * without a US unit of its own (CP_DIM_NONE, CP_DIM_TIME, an unknown dim),
 * with *value = si and *unit = cp_units_si_name(dim). The factors are the
 * exact ones cp_units_parse uses (lbf with standard gravity; the case's g
 * plays no part). Accelerations in g are the caller's: si / g. As with the
 * SI units, lb/ft and lb·s/ft² mean what they say only for a = 1 and
 * b = c = 1. value or unit may be NULL. */
int cp_units_us(cp_dim dim, double si, double *value, const char **unit);

/* Edit distance between a and b, case-folded, counting insertions,
 * deletions, substitutions and transpositions of neighbours (optimal string
 * alignment), for "did you mean" suggestions (units here, keys in caseio);
 * SIZE_MAX when either is 64 characters or longer. */
size_t cp_text_distance(const char *a, const char *b);

#endif
