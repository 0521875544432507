/* SpurGearTorsional: the two-rotor torsional spur-gear pair of
 * SpurGear.GearPairTorsional in SI units, with the flange torques as inputs:
 *   I1 w1' = tau1 - rb1 Fmesh,   I2 w2' = tau2 + rb2 Fmesh,
 *   x = rb1 phi1 - rb2 phi2 - ea sin(theta + phi),  Fmesh = kh(theta) f(x) + ch x',
 * with the mesh phase theta = omega_h t (meshClock = 0) or z1 phi1 (meshClock = 1).
 * This file is the model's half of fmu_build/common/model_api.h. */
#ifndef TORSIONAL_CONFIG_H
#define TORSIONAL_CONFIG_H

#include <stdint.h>

#include "mesh.h"

#define MODEL_IDENTIFIER SpurGearTorsional
#define MODEL_IDENTIFIER_STRING "SpurGearTorsional"
#define MODEL_GUID "{3f7b2a51-9c64-4d0e-b1a8-2388099c6c0d}"
#define N_STATES 4
/* contact x = +-bh; with meshClock = 1 also the pinion angle at the current level's upper and lower switch */
#define N_EVENT_INDICATORS 4
/* a Co-Simulation step can stop at its first contact change or stiffness switch (FMI 3.0 early return) */
#define MODEL_HAS_STEP_EVENTS
#define MODEL_PARTIALS "none"
/* the model takes first-order input derivatives (fmi2SetRealInputDerivatives) */
#define MODEL_HAS_INPUT_DERIVATIVES 1
/* the model bounds the time and the states an importer may set */
/* the stiffness profile's parameters are valid only together (model_validate_joint) */
#define MODEL_HAS_JOINT_CHECKS
#define MODEL_HAS_RANGE_CHECKS 1

typedef enum {
    vr_time = 0,
    vr_phi1 = 1,
    vr_der_phi1 = 2,
    vr_w1 = 3,
    vr_der_w1 = 4,
    vr_phi2 = 5,
    vr_der_phi2 = 6,
    vr_w2 = 7,
    vr_der_w2 = 8,
    vr_tau1 = 9,
    vr_tau2 = 10,
    vr_I1 = 11,
    vr_I2 = 12,
    vr_rb1 = 13,
    vr_rb2 = 14,
    vr_km = 15,
    vr_a = 16,
    vr_b = 17,
    vr_eps = 18,
    vr_ch = 19,
    vr_bh = 20,
    vr_ea = 21,
    vr_omega_h = 22,
    vr_phi = 23,
    vr_rtol = 24,
    vr_atol = 25,
    vr_x = 26,
    vr_v = 27,
    vr_kh = 28,
    vr_Fmesh = 29,
    vr_contact = 30,
    vr_solver = 31,
    vr_nContact = 32,
    vr_phi1_start = 33,
    vr_w1_start = 34,
    vr_phi2_start = 35,
    vr_w2_start = 36,
    vr_communicationStepSizeMax = 37,
    vr_unbounded = 38,
    vr_nLevels = 39,
    vr_kLevel_1 = 40,          /* kLevel[i] is vr_kLevel_1 + i - 1, i = 1..64 */
    vr_levelFraction_1 = 104,  /* levelFraction[i] is vr_levelFraction_1 + i - 1 */
    vr_meshClock = 168,
    vr_z1 = 169,
    vr_z2 = 170,
    N_VALUE_REFERENCES = 171
} ValueReference;

typedef enum { SOLVER_CVODE = 1, SOLVER_EXACT = 2 } SolverKind;
/* what the mesh phase runs on: time (omega_h t) or the pinion angle (z1 phi1) */
typedef enum { MESH_CLOCK_TIME = 0, MESH_CLOCK_ANGLE = 1 } MeshClock;

/* The model data, FIELD(type, name, array dimensions): every member is part
 * of the FMU state. */
#define MODEL_FIELDS(FIELD)                                                                         \
    /* parameters (SpurGear.GearPairTorsional) */                                                   \
    FIELD(double, I1, ) FIELD(double, I2, ) FIELD(double, rb1, ) FIELD(double, rb2, )              \
    FIELD(double, km, ) FIELD(double, a, ) FIELD(double, b, ) FIELD(double, eps, )                  \
    FIELD(double, ch, ) FIELD(double, bh, ) FIELD(double, ea, ) FIELD(double, omega_h, )            \
    FIELD(double, phi, ) FIELD(double, rtol, ) FIELD(double, atol, ) FIELD(int, solver, )           \
    /* the mesh clock (MeshClock) and the tooth counts (meshClock = 1) */                           \
    FIELD(int, mesh_clock, ) FIELD(int, z1, ) FIELD(int, z2, )                                      \
    /* the stiffness profile (nLevels = 0: the rectangle a, b, eps) and the                         \
     * schedule in use, derived from it (mesh.h) */                                                 \
    FIELD(int, n_levels, ) FIELD(double, k_level, [MESH_LEVELS_MAX])                                \
    FIELD(double, level_fraction, [MESH_LEVELS_MAX]) FIELD(MeshSchedule, schedule, )                \
    /* inputs, their first derivatives (reset to 0 after each step: zero-order                      \
     * hold unless the importer sets them) and the time they refer to */                            \
    FIELD(double, tau1, ) FIELD(double, tau2, ) FIELD(double, dtau1, ) FIELD(double, dtau2, )       \
    FIELD(double, t_input, )                                                                        \
    /* continuous states and their start values (parameters: importers such as                      \
     * libcosim set start values of parameters and inputs only) */                                  \
    FIELD(double, phi1, ) FIELD(double, w1, ) FIELD(double, phi2, ) FIELD(double, w2, )             \
    FIELD(double, phi1_start, ) FIELD(double, w1_start, ) FIELD(double, phi2_start, )               \
    FIELD(double, w2_start, )                                                                       \
    /* time as whole periods 2 pi / omega_h plus an offset in [0, Tm) (with                       \
     * meshClock = 1 only the time, the mesh phase is z1 phi1) */                                      \
    FIELD(int64_t, period_index, ) FIELD(double, offset, )                                          \
    /* discrete states: stiffness level (index into the schedule), contact                          \
     * region (+1 drive side, 0 separated, -1 back side), number of contact                         \
     * changes */                                                                                   \
    FIELD(int, level, ) FIELD(int, contact, ) FIELD(int, n_contact, )                              \
    /* 1 once a step's state left the magnitude range 1e15 (then the instance                       \
     * is in StepFailed: fmi2Discard, fmi2Terminated) */                                            \
    FIELD(int, unbounded, )

#endif
