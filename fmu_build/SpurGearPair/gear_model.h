/* SpurGearPair's equations on the mesh vocabulary of common/mesh.h: the
 * stiffness of a level, the dead zone, the forcing, the right-hand side and
 * its Jacobian, the clock and the pieces of a step, and what both
 * Co-Simulation integrators (exact.c, cvode_step.c) record. Implemented in
 * gear_model.c; used by the FMI hooks (model.c) and the integrators, and
 * using neither. */
#ifndef SPURGEAR_GEAR_MODEL_H
#define SPURGEAR_GEAR_MODEL_H

#include "mesh.h"
#include "model_api.h"

/* time: |tau| up to 1e12 mesh periods, so that the period index and the
 * time as a double stay exact integers and finite */
#define PERIOD_INDEX_MAX 1e12
/* longest communication step: whole excitation periods and time units of
 * tau, per integrator (each bounds the work of one doStep) */
#define EXACT_STEP_PERIODS_MAX 1e5
#define EXACT_STEP_TAU_MAX 4e5
#define CVODE_STEP_PERIODS_MAX 1e4
#define CVODE_STEP_TAU_MAX 2e4

double gear_period(const ModelData *m);

/* The schedule the parameters make (the rectangle when nLevels = 0) into m->schedule. */
void gear_build_schedule(ModelData *m);
/* The one stiffness law: the relative stiffness of 'level' of the schedule. */
double gear_mesh_stiffness(const ModelData *m, int level);
double gear_dead_zone(double x, int region);
int gear_region_of(double x);
double gear_forcing(const ModelData *m, double offset);

/* Right-hand side in a frozen contact region and stiffness level. */
void gear_derivatives(const ModelData *m, double offset, double x, double v, int region, int level, double *dx,
                      double *dv);
void gear_jacobian(const ModelData *m, int region, int level, double jac[2][2]);

int gear_level_at(const ModelData *m, double offset);
/* Offset of the next stiffness switch strictly after 'offset' (may equal T). */
double gear_next_switch(const ModelData *m, double offset);

/* The clock: time as whole periods plus an offset, snapped onto period starts and level switches. */
double gear_time(const ModelData *m);
void gear_set_time(ModelData *m, double time);
/* The end (n_end, offset_end) of a step of length h from the model's time. */
void gear_step_end(const ModelData *m, double h, int64_t *n_end, double *offset_end);
/* The longest communicationStepSize fmi2DoStep accepts with the chosen solver and parameters. */
double gear_step_size_max(const ModelData *m);

/* Piece scheduling for the Co-Simulation integrators: a piece is the time
 * between two stiffness switches, clipped to the step's end (n_end, offset_end).
 * gear_before: the model's time is before the end; gear_begin_piece sets the
 * level and returns the piece's end offset; gear_end_piece moves there. */
int gear_before(const ModelData *m, int64_t n_end, double offset_end);
double gear_begin_piece(ModelData *m, int64_t n_end, double offset_end);
void gear_end_piece(ModelData *m, double stop);
/* Both integrators at the end of a piece (offset 'stop'): MODEL_STEP_OK, or, when the state (x, v) has
 * left |X|, |V| <= STATE_MAX (an unbounded response), MODEL_STEP_DISCARD with the message after
 * stopping there: time at the piece's end, X, V = (x, v), unbounded = 1. */
int gear_state_escaped(ModelData *m, double stop, double x, double v, char *msg, int len);

void gear_note_contact_change(ModelData *m, int new_region, double offset);
void gear_reset_step_diagnostics(ModelData *m);
/* step_jac <- E step_jac for the flow matrix E of one piece of the step (the
 * saltation matrices are the identity: the vector field is continuous at
 * X = +-1 and the stiffness switches are time events). */
void gear_step_jacobian_apply(ModelData *m, double e11, double e12, double e21, double e22);

/* The CVODE path (cvode_step.c): NULL work when CVODE is not compiled in. */
typedef struct GearCvode GearCvode;
GearCvode *gear_cvode_create(char *msg, int len);
void gear_cvode_free(GearCvode *s);
int gear_cvode_advance(GearCvode *s, ModelData *m, int64_t n_end, double offset_end, char *msg, int len);
/* FMI 3.0 early return: gear_cvode_advance ends the step at the first contact change (on = 1). */
void gear_cvode_stop_at_contact(GearCvode *s, int on);

#endif
