/* SpurGearTorsional's equations on the mesh vocabulary of common/mesh.h,
 * implemented in torsional.c, and the mesh mode's integrators (mesh_exact.c,
 * mesh_cvode.c), which use them. The step over the pieces (tors_step.c) uses
 * both; the FMI hooks (model.c) use all. Calls point down only: model.c ->
 * tors_step.c -> mesh_exact.c, mesh_cvode.c -> torsional.c -> common/mesh.c.
 *
 * Co-Simulation splits the motion into the rigid-body mode
 *   p = rb2 I1 w1 + rb1 I2 w2,  p' = rb2 tau1 + rb1 tau2  (no mesh force),
 * integrated in closed form (the torques are linear in time over a step), and
 * the mesh mode, the dynamic transmission error x and its rate v:
 *   x'' + (ch/me) x' + (kh/me) f(x) = rb1 tau1/I1 - rb2 tau2/I2 + ea omega_h^2 sin(omega_h t + phi),
 * a linear oscillator with constant coefficients in each contact region and
 * stiffness level (meshClock = 0, the time clock).
 *
 * With meshClock = 1 (the angle clock) the mesh phase is z1 phi1: kh is the
 * level of the phase fraction z1 phi1 / (2 pi) mod 1 and e = ea sin(z1 phi1 + phi),
 * so the mesh mode depends on phi1 and the step integrates the four rotor
 * equations with CVODE (mesh_angle.c), level switches as roots on z1 phi1. */
#ifndef TORSIONAL_H
#define TORSIONAL_H

#include "mesh.h"
#include "model_api.h"

/* The mesh mode over one piece, in SI units: per unit equivalent mass me. */
typedef struct {
    double c;      /* damping ch/me */
    double w2;     /* stiffness kh/me acting in the region (0 when separated) */
    double q0, q1; /* force q0 + q1 s at local time s (torques, input ramp, kh r bh / me) */
    double A;      /* ea omega_h^2, the transmission error's acceleration amplitude */
    double wh;     /* omega_h */
    double theta0; /* forcing phase omega_h t + phi at s = 0 */
} MeshPiece;

/* 1 with meshClock = 1 (the mesh phase is z1 phi1), 0 with the time clock. */
int tors_angle_clock(const ModelData *m);
/* The period of the time clock, 2 pi / omega_h (with meshClock = 1 only the unit of the time's split). */
double tors_period(const ModelData *m);
/* A communication step spans at most this many mesh periods (on the angle clock: at the speed at its start). */
#define TORS_MESH_PERIODS_PER_STEP 256
/* On the angle clock: NULL, or the refusal of a step of length h that spans more than 256 mesh periods at
 * the current mesh frequency z1 |w1|. */
const char *tors_refuse_angle_step(const ModelData *m, double h, char *msg, int len);
double tors_equivalent_mass(const ModelData *m);
/* The schedule the parameters make (the rectangle when nLevels = 0) into m->schedule. */
void tors_build_schedule(ModelData *m);
/* The one stiffness law: kh = km times the relative stiffness of 'level'. */
double tors_stiffness(const ModelData *m, int level);
/* The schedule that snaps the time clock: the stiffness schedule (meshClock = 0), one level (meshClock = 1). */
const MeshSchedule *tors_clock_schedule(const ModelData *m);
/* The level at an offset of the time clock (meshClock = 0). */
int tors_level_at(const ModelData *m, double offset);
/* The mesh phase in turns z1 phi1 / (2 pi) (meshClock = 1). */
double tors_turns(const ModelData *m, double phi1);
/* The level of the current state on either clock (at initialization and after an event). */
int tors_level_of_state(const ModelData *m);
/* Offset of the next stiffness switch strictly after 'offset' (may equal the period). */
double tors_next_switch(const ModelData *m, double offset);
int tors_region_of(const ModelData *m, double x);
/* absolute time of an offset in the current period */
double tors_time_at(const ModelData *m, double offset);
void tors_set_time(ModelData *m, double time);
/* The longest communicationStepSize fmi2DoStep accepts. */
double tors_step_size_max(const ModelData *m);

/* The transmission error e and its rate at an offset (the error has the mesh period). */
void tors_transmission_error(const ModelData *m, double offset, double *e, double *de);
/* The transmission error on the angle clock, ea sin(z1 phi1 + phi), and its rate at pinion speed w1. */
void tors_transmission_error_angle(const ModelData *m, double phi1, double w1, double *e, double *de);
/* The torques at an absolute time from the held inputs and their derivatives. */
void tors_torques_at(const ModelData *m, double time, double *tau1, double *tau2);
/* Mesh coordinates of the current state at the model's time. */
void tors_mesh_state(const ModelData *m, double *x, double *v);
double tors_mesh_force(const ModelData *m);
/* der(w1), der(w2) at the model's time. */
void tors_accelerations(const ModelData *m, double *dw1, double *dw2);
/* The mesh piece starting at 'offset' in the current period. */
MeshPiece tors_mesh_piece(const ModelData *m, double offset, int region, int level);
/* Mesh state after local time s of a piece, from (x0, v0) at s = 0. */
void mesh_flow(const MeshPiece *p, double x0, double v0, double s, double *x, double *v);
void tors_note_contact_change(ModelData *m, int region);

/* The mesh mode over [offset, o_stop] of the current period, region updated at
 * contact changes; 0 or nonzero with a message. */
int mesh_exact_piece(ModelData *m, int level, double offset, double o_stop, double *x, double *v, char *msg,
                     int len);

/* The angle clock's step (mesh_angle.c): the four rotor equations with CVODE over [offset, o_stop] of the
 * current time period, level and contact updated at their roots; 0 or nonzero with a message. */
typedef struct TorsAngle TorsAngle;
TorsAngle *tors_angle_create(char *msg, int len);
/* Resets the step's budget of level switches (four times 256 mesh periods' worth): beyond it the step
 * fails (a speed that grew far beyond the one the step was accepted at) instead of running on. */
void tors_angle_begin_step(TorsAngle *s, const ModelData *m);
void tors_angle_free(TorsAngle *s);
/* The level switches the last step took (settled ones at piece ends included). */
long tors_angle_switches(const TorsAngle *s);
int tors_angle_piece(TorsAngle *s, ModelData *m, double offset, double o_stop, char *msg, int len);

typedef struct TorsCvode TorsCvode;
TorsCvode *tors_cvode_create(char *msg, int len);
void tors_cvode_free(TorsCvode *s);
int tors_cvode_piece(TorsCvode *s, ModelData *m, int level, double offset, double o_stop, double *x, double *v,
                     char *msg, int len);

#endif
