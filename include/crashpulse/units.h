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
 * ("N·s/m²", "N*s/m2", "kN-s/m^2", "lb s/ft^2"); powers with or without '^'.
 * lbf = 0.45359237 kg x 9.80665 m/s^2 always (standard gravity); the g
 * argument only converts weights given for a mass and accelerations in g.
 * Numbers are read in the "C" locale's format whatever the locale ('.' is the
 * decimal point); NaN, infinity and text after the unit are errors.
 * No state: safe from any thread.
 */
#ifndef CRASHPULSE_UNITS_H
#define CRASHPULSE_UNITS_H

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

#endif
