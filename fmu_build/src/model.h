/* Spur-gear pair with backlash and rectangular mesh stiffness: the model.
 *
 * Dimensionless equation (seed study, "Dynamic Modeling"):
 *   X'' + 2 zeta X' + k(tau) f(X) = Fm + Fah Omega^2 sin(Omega tau + phi)
 * f is the backlash dead zone, k is 1+a on the first (eps-1) fraction of each
 * mesh period T = 2 pi / Omega and 1-b on the rest.
 *
 * This header holds everything model-specific: value references, the model
 * data struct and the model functions. The FMI plumbing is in fmi2.c, the
 * Co-Simulation integrators in exact.c and cvode_cs.c. */
#ifndef SPURGEAR_MODEL_H
#define SPURGEAR_MODEL_H

#include <stdint.h>

#define MODEL_IDENTIFIER SpurGearPair
#define MODEL_GUID "{6c1f0d2e-8a4b-4f5e-9b7a-2388099c6c0c}"
#define N_STATES 2
#define N_EVENT_INDICATORS 2

typedef enum {
    vr_time = 0,
    vr_X = 1,
    vr_der_X = 2,
    vr_V = 3,
    vr_der_V = 4,
    vr_zeta = 5,
    vr_Omega = 6,
    vr_Fm = 7,
    vr_Fah = 8,
    vr_a = 9,
    vr_b = 10,
    vr_eps = 11,
    vr_phi = 12,
    vr_rtol = 13,
    vr_atol = 14,
    vr_k = 15,
    vr_f = 16,
    vr_Fmesh = 17,
    vr_Xmin = 18,
    vr_Xmax = 19,
    vr_tContact = 20,
    vr_contact = 21,
    vr_solver = 22,
    vr_nContact = 23,
    vr_nGrazing = 24,
    vr_tanX = 25,
    vr_tanV = 26,
    vr_tanLog = 27,
    vr_dX_dX0 = 28,
    vr_dX_dV0 = 29,
    vr_dV_dX0 = 30,
    vr_dV_dV0 = 31,
    N_VALUE_REFERENCES = 32
} ValueReference;

typedef enum { SOLVER_CVODE = 1, SOLVER_EXACT = 2 } SolverKind;

/* Stiffness phase within a mesh period. */
typedef enum { PHASE_DOUBLE = 0, PHASE_SINGLE = 1 } StiffnessPhase;

typedef struct {
    /* parameters */
    double zeta, Omega, Fm, Fah, a, b, eps, phi, rtol, atol;
    int solver;
    /* continuous states */
    double X, V;
    /* time as whole mesh periods plus an offset in [0, T): keeps the
     * forcing phase and the switch times exact over millions of periods */
    int64_t period_index;
    double offset;
    /* discrete states */
    StiffnessPhase phase;
    int contact;           /* region the right-hand side is evaluated in */
    int n_contact, n_grazing;
    double t_contact;
    /* Co-Simulation diagnostics over the last doStep */
    double x_min, x_max;
    double tan_x, tan_v, tan_log;
    /* Jacobian d(X, V)_end / d(X, V)_start over the last doStep, held as
     * step_jac * 2^step_jac_exp so that long steps cannot overflow it */
    double step_jac[2][2];
    int step_jac_exp;
} ModelData;

/* Derived constants, recomputed whenever parameters may have changed. */
double model_period(const ModelData *m);
double model_switch_offset(const ModelData *m);
double model_time(const ModelData *m);
void model_set_time(ModelData *m, double time);

void model_set_defaults(ModelData *m);

/* Returns NULL when parameters are valid, else writes a message naming the
 * variable, its value and the allowed range into msg. */
const char *model_validate(const ModelData *m, char *msg, int len);

double model_stiffness(const ModelData *m);
double model_dead_zone(double x, int region);
int model_region_of(double x);
int model_region_after_event(double x, double v, int region);
double model_forcing(const ModelData *m, double offset);

/* Right-hand side in the frozen contact region (events handle the switch). */
void model_derivatives(const ModelData *m, double offset, double x, double v, int region,
                       StiffnessPhase phase, double *dx, double *dv);
void model_jacobian(const ModelData *m, int region, StiffnessPhase phase, double jac[2][2]);

void model_event_indicators(const ModelData *m, double z[N_EVENT_INDICATORS]);
StiffnessPhase model_phase_at(const ModelData *m, double offset);
/* Offset of the next stiffness switch strictly after 'offset' (may equal T). */
double model_next_switch(const ModelData *m, double offset);
/* Update discrete states at an event; returns 1 if contact or phase changed. */
int model_event_update(ModelData *m);

/* Piece scheduling for the Co-Simulation integrators: a piece is the time
 * between two stiffness switches, clipped to the step's end (n_end, offset_end).
 * model_before: the model's time is before the end; model_begin_piece sets the
 * phase and returns the piece's end offset; model_end_piece moves there. */
int model_before(const ModelData *m, int64_t n_end, double offset_end);
double model_begin_piece(ModelData *m, int64_t n_end, double offset_end);
void model_end_piece(ModelData *m, double stop);

void model_reset_step_diagnostics(ModelData *m);
/* step_jac <- E step_jac for the flow matrix E of one piece of the step (the
 * saltation matrices are the identity: the vector field is continuous at
 * X = +-1 and the stiffness switches are time events). */
void model_step_jacobian_apply(ModelData *m, double e11, double e12, double e21, double e22);
/* Entry (row, col) of the step Jacobian, 0 = X, 1 = V. */
double model_step_jacobian(const ModelData *m, int row, int col);
void model_note_contact_change(ModelData *m, int new_region, double offset);

#endif
