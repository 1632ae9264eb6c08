/*
 * crashpulse/units.h — units at the edges: parsing "5000 lb/ft" into SI, and
 * converting SI values to the units a report prints. Inside crashpulse every
 * number is SI.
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

#endif
