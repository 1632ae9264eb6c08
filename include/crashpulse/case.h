/*
 * crashpulse/case.h — one collision case: two vehicles, a contact law,
 * braking, solver settings, and the optional targets and published values
 * that the comparison models and reports use. Plain data, SI units inside.
 *
 * Vehicle 1 is the struck car (in front), vehicle 2 the striking car behind
 * it; x points forward; v2 - v1 > 0 is required (MODEL.md).
 *
 *     cp_case c;
 *     cp_case_default(&c);              // the paper's test without braking
 *     c.struck.brake = 0.35;            // Table 1, struck car braked
 *     if (cp_case_validate(&c, &err) != CP_OK) ...
 *
 * Reading cases from INI files lives in the io layer (crashpulse/caseio.h).
 */
#ifndef CRASHPULSE_CASE_H
#define CRASHPULSE_CASE_H

#include "crashpulse/status.h"

#define CP_NAME_MAX 64
#define CP_TITLE_MAX 160
#define CP_NOTES_MAX 2048
#include <stddef.h>
#define CP_INPUT_WARN_N 4
#define CP_INPUT_WARN_MAX 240
/* Size of a case's [uncertainty] assignments (cp_case.uncertainty). */
#define CP_UNCERTAINTY_MAX 4096

/* Largest contact.k (N/m^a) and contact.cd (N s^b/m^(b+c)) a case may have. */
#define CP_CASE_K_MAX 1e12
#define CP_CASE_CD_MAX 1e15
/* The ranges of the exponents a, b, c, d a case may have. */
#define CP_CASE_A_MIN 0.1
#define CP_CASE_A_MAX 5.0
#define CP_CASE_B_MAX 5.0
#define CP_CASE_C_MAX 5.0
#define CP_CASE_D_MAX 10.0

/* g used when a case does not set one. */
#define CP_G_STANDARD 9.80665

/* An optional number: set is nonzero when the case gives a value. */
typedef struct cp_opt {
    int set;
    double value;
} cp_opt;

typedef struct cp_vehicle {
    char name[CP_NAME_MAX];
    double mass;  /* kg, > 0 */
    double speed; /* m/s at first contact */
    double brake; /* Coulomb drag coefficient f >= 0; 0 = no braking */
} cp_vehicle;

/* Paper Eq 6, 7: F = c_d(t) sgn(d') |d'|^b d^c + k d^a, with
 * c_d(t) = cd for t <= t_p and cd (t/t_p)^d after peak compression. */
typedef struct cp_contact {
    double k;  /* N/m^a */
    double cd; /* N s^b / m^(b+c) */
    double a, b, c, d;
} cp_contact;

typedef enum cp_integrator {
    CP_INTEGRATOR_ARKODE = 0, /* adaptive ERK with root finding (default) */
    CP_INTEGRATOR_RKG         /* fixed-step Runge-Kutta-Gill, as the paper */
} cp_integrator;

typedef struct cp_sim_opts {
    double t_end;   /* s, end of the run (after separation, for the plots) */
    double sample;  /* s, sampling interval of the histories */
    double rtol;    /* relative tolerance */
    double atol;    /* absolute tolerance (scaled per state by the engine) */
    long max_steps; /* step limit of one run */
    cp_integrator integrator;
    double rkg_step; /* s, step of the Runge-Kutta-Gill integrator */
    /* m/s. In contact, when one vehicle is held at rest and the other slides
     * slower than this, the other is taken to be at rest too and the
     * collision ends (both at rest in contact, e = 0). Without it a braked
     * car pushed at its friction limit creeps for ever: the spring keeps the
     * force just above f m g while the damping grows as (t/t_p)^d, so its
     * speed only decays like a power of t. 0 disables the rule. */
    double rest_speed;
} cp_sim_opts;

#define CP_TRACE_PATH_MAX 4096
#define CP_CHANNEL_MAX 64

/* Measured values of a test (Table 1 "experiment" column), and the
 * recorded test they may come from (README "Measured pulses"): values the
 * case does not give are taken from the trace. */
typedef struct cp_experiment {
    cp_opt v10, v20, dv1, dv2, dt, e, pf;
    /* An .EV5 file, ISO-MME folder or .mme/.chn file, or a CSV; "" for
     * none. A relative path in a case file is resolved against the case
     * file's directory when it is read. */
    char trace[CP_TRACE_PATH_MAX];
    char struck_channel[CP_CHANNEL_MAX], striking_channel[CP_CHANNEL_MAX];
    int struck_invert, striking_invert; /* the sensor's x axis points backward */
    /* The body is a rigid barrier fixed at rest, not measured: with the
     * other car's channel, the test's Δt and e come from that car alone
     * (pulse.h, cp_pulse_pair_make). */
    int struck_barrier, striking_barrier;
    cp_opt cfc; /* filter class; unset: 60; 0 = unfiltered */
    cp_opt t0;  /* record time of first contact, s; unset: detected */
    /* Parameters of the contact law the report fits to the trace
     * ("k,cd", any of k, cd, a, b, c, d); "" for no fit. */
    char fit[32];
} cp_experiment;

/* Values the paper publishes for this scenario, for the report's notes. */
typedef struct cp_published {
    cp_opt dt, e, dv1, dv2, pf, impulse;       /* nonlinear simulation */
    cp_opt peak_accel1_g, peak_accel2_g;       /* g */
    cp_opt mom_dt, mom_e, mom_dv1, mom_dv2, mom_pf; /* impulse & momentum */
    cp_opt lin_b_dt_nominal, lin_b_e_nominal;  /* Fig 7 curve B, Eq 2-3 */
    /* Explanations of differences from these values ("KEY.note = text" in
     * [paper]): lines "KEY<TAB>text\n", KEY the [paper] key ("momentum_dt").
     * Read with cp_published_note. */
    char notes[CP_NOTES_MAX];
} cp_published;

/* The explanation given for [paper] key (e.g. "momentum_dt") into buf, or
 * 0 (buf empty) when there is none. */
int cp_published_note(const cp_published *p, const char *key, char *buf, size_t n);

/* Who signs the report, from a case's [report] section (all optional). */
typedef struct cp_report_info {
    char analyst[CP_TITLE_MAX], credentials[CP_TITLE_MAX], firm[CP_TITLE_MAX];
    char case_number[CP_NAME_MAX], client[CP_TITLE_MAX], date[CP_NAME_MAX];
} cp_report_info;

typedef struct cp_case {
    char name[CP_NAME_MAX];   /* scenario name ("base" for the base case) */
    char title[CP_TITLE_MAX];      /* this scenario's title */
    char case_title[CP_TITLE_MAX]; /* the whole case file's (top-level "title"),
                                    * shared by its scenarios; "" if not given */
    char notes[CP_NOTES_MAX];
    /* Published sources the case cites ([case] references), one a line. */
    char references[CP_NOTES_MAX];
    cp_report_info report;
    /* The keys the command line overrode in this case, ", "-separated
     * ("" for none): a title written for the file's inputs may no longer
     * describe the run. */
    char overridden[256];
    double g; /* m/s^2 */
    cp_vehicle struck;   /* vehicle 1 */
    cp_vehicle striking; /* vehicle 2 */
    cp_contact contact;
    cp_opt linear_dt, linear_e;     /* targets of linear curves A and B */
    cp_opt momentum_dt, momentum_e; /* impulse & momentum; default: nonlinear run */
    cp_experiment experiment;
    cp_published published;
    cp_sim_opts sim;
    /* Warnings found while reading the case (a bare number for a weight,
     * say), passed on to the analysis's warnings. */
    int n_input_warnings;
    char input_warnings[CP_INPUT_WARN_N][CP_INPUT_WARN_MAX];
    /* The [uncertainty] assignments that apply to this case, as lines
     * "LINE<TAB>KEY<TAB>VALUE\n" (LINE 0 for the command line), in the order
     * given; "" for none. Read them with cp_unc_parse_case (uncparse.h). A
     * scenario inherits the base's, and a scenario or --set that gives a
     * key a plain value takes that key's distribution away. */
    char uncertainty[CP_UNCERTAINTY_MAX];
} cp_case;

/* The paper's test without braking: struck 1287 kg at rest, striking 1637 kg
 * at 1.08 m/s, k = 73 kN/m, cd = 96 kN s/m^2, a = b = c = 1, d = 3, with the
 * default solver settings. */
void cp_case_default(cp_case *c);

/* Default solver settings (t_end 0.6 s, sample 0.5 ms, rtol 1e-8, ...). */
void cp_sim_opts_default(cp_sim_opts *o);

/* Check every value is finite and in range (masses, stiffness > 0; damping,
 * drag >= 0; exponents in a sane range; v2 > v1; solver settings).  The
 * message names the offending key as "section.key". */
cp_status cp_case_validate(const cp_case *c, cp_error *err);

/* Step limit of one run: sim.max_steps, and with the Runge-Kutta-Gill
 * integrator at least 2 sim.end / sim.rkg_step + 2000 (the steps its fixed
 * step needs, so that every rkg_step the case allows can reach sim.end). */
long cp_sim_step_limit(const cp_case *c);

/* Effective mass m1 m2 / (m1 + m2), kg. */
double cp_case_mbar(const cp_case *c);

#endif
