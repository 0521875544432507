/* SpurGearTorsional's equations shared by its FMI hooks (model.c) and its
 * two Co-Simulation integrators of the mesh mode (mesh_exact.c, mesh_cvode.c).
 *
 * Co-Simulation splits the motion into the rigid-body mode
 *   p = rb2 I1 w1 + rb1 I2 w2,  p' = rb2 tau1 + rb1 tau2  (no mesh force),
 * integrated in closed form (the torques are linear in time over a step), and
 * the mesh mode, the dynamic transmission error x and its rate v:
 *   x'' + (ch/me) x' + (kh/me) f(x) = rb1 tau1/I1 - rb2 tau2/I2 + ea omega_h^2 sin(omega_h t + phi),
 * a linear oscillator with constant coefficients in each contact region and
 * stiffness phase. */
#ifndef TORSIONAL_H
#define TORSIONAL_H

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

double tors_period(const ModelData *m);
double tors_switch_offset(const ModelData *m);
double tors_equivalent_mass(const ModelData *m);
double tors_stiffness(const ModelData *m, StiffnessPhase phase);
StiffnessPhase tors_phase_at(const ModelData *m, double offset);
int tors_region_of(const ModelData *m, double x);
int tors_region_entered(int level, int direction);
/* absolute time of an offset in the current period */
double tors_time_at(const ModelData *m, double offset);

/* Mesh coordinates of the current state at the model's time. */
void tors_mesh_state(const ModelData *m, double *x, double *v);
/* The mesh piece starting at 'offset' in the current period. */
MeshPiece tors_mesh_piece(const ModelData *m, double offset, int region, StiffnessPhase phase);
/* Mesh state after local time s of a piece, from (x0, v0) at s = 0. */
void mesh_flow(const MeshPiece *p, double x0, double v0, double s, double *x, double *v);

/* The mesh mode over [offset, o_stop] of the current period, region updated at
 * contact changes; 0 or nonzero with a message. */
int mesh_exact_piece(ModelData *m, StiffnessPhase phase, double offset, double o_stop, double *x, double *v,
                     char *msg, int len);

typedef struct TorsCvode TorsCvode;
TorsCvode *tors_cvode_create(char *msg, int len);
void tors_cvode_free(TorsCvode *s);
int tors_cvode_piece(TorsCvode *s, ModelData *m, StiffnessPhase phase, double offset, double o_stop, double *x,
                     double *v, char *msg, int len);

void tors_note_contact_change(ModelData *m, int region);

#endif
