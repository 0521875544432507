/* SpurGearPair: dimensionless spur-gear pair with backlash and rectangular
 * mesh stiffness (seed study, "Dynamic Modeling"):
 *   X'' + 2 zeta X' + k(tau) f(X) = Fm + Fah Omega^2 sin(Omega tau + phi)
 * f is the backlash dead zone, k the mesh stiffness over the mesh period
 * T = 2 pi / Omega: 1+a on the first (eps-1) fraction of each period and 1-b
 * on the rest, or a profile of nLevels levels (common/mesh.h).
 *
 * This file is the model's half of fmu_build/common/model_api.h: identity,
 * sizes, value references and the model data. */
#ifndef SPURGEAR_CONFIG_H
#define SPURGEAR_CONFIG_H

#include <stdint.h>

#include "mesh.h"

#define MODEL_IDENTIFIER SpurGearPair
#define MODEL_IDENTIFIER_STRING "SpurGearPair"
#define MODEL_GUID "{6c1f0d2e-8a4b-4f5e-9b7a-2388099c6c0c}"
#define N_STATES 2
#define N_EVENT_INDICATORS 2
/* the stiffness profile's parameters are valid only together (model_validate_joint) */
#define MODEL_HAS_JOINT_CHECKS
#define MODEL_HAS_RANGE_CHECKS
/* Xmin, Xmax, tanLog's step and the step Jacobian are over the last doStep */
#define MODEL_HAS_STEP_DIAGNOSTICS
/* a Co-Simulation step can stop at its first contact change or stiffness switch (FMI 3.0 early return) */
#define MODEL_HAS_STEP_EVENTS
#define MODEL_PARTIALS "unknowns are der(X), der(V), k, f, Fmesh; knowns X, V"
/* |X|, |V| beyond this: outside the range on which the solvers were
 * measured to be right; a step whose state leaves it (an unbounded,
 * e.g. parametrically resonant, response) stops there with fmi2Discard and
 * the output unbounded = 1, not carried on */
#define STATE_MAX 1e6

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
    vr_communicationStepSizeMax = 32,
    vr_unbounded = 33,
    vr_nLevels = 34,
    vr_kLevel_1 = 35,         /* kLevel[i] is vr_kLevel_1 + i - 1, i = 1..64 */
    vr_levelFraction_1 = 99,  /* levelFraction[i] is vr_levelFraction_1 + i - 1 */
    N_VALUE_REFERENCES = 163
} ValueReference;

typedef enum { SOLVER_CVODE = 1, SOLVER_EXACT = 2 } SolverKind;


/* The model data, FIELD(type, name, array dimensions): every member is part
 * of the FMU state. */
#define MODEL_FIELDS(FIELD)                                                                         \
    /* parameters */                                                                                \
    FIELD(double, zeta, ) FIELD(double, Omega, ) FIELD(double, Fm, ) FIELD(double, Fah, )          \
    FIELD(double, a, ) FIELD(double, b, ) FIELD(double, eps, ) FIELD(double, phi, )                 \
    FIELD(double, rtol, ) FIELD(double, atol, )                                                     \
    /* the stiffness profile (nLevels = 0: the rectangle a, b, eps) and the                         \
     * schedule in use, derived from it (mesh.h) */                                                 \
    FIELD(int, n_levels, ) FIELD(double, k_level, [MESH_LEVELS_MAX])                                \
    FIELD(double, level_fraction, [MESH_LEVELS_MAX]) FIELD(MeshSchedule, schedule, )                \
    /* phi reduced to [-pi, pi] with libm's exact argument reduction */                             \
    FIELD(double, phi_reduced, )                                                                    \
    FIELD(int, solver, )                                                                            \
    /* continuous states */                                                                         \
    FIELD(double, X, ) FIELD(double, V, )                                                           \
    /* time as whole mesh periods plus an offset in [0, T): keeps the forcing                       \
     * phase and the switch times exact over millions of periods */                                 \
    FIELD(int64_t, period_index, ) FIELD(double, offset, )                                          \
    /* discrete states: stiffness level (index into the schedule), contact                          \
     * region the right-hand side is evaluated in (+1 drive side, 0                                 \
     * separated, -1 back side), counters */                                                        \
    FIELD(int, level, ) FIELD(int, contact, ) FIELD(int, n_contact, ) FIELD(int, n_grazing, )       \
    FIELD(double, t_contact, )                                                                      \
    /* 1 once a step's state left |X|, |V| <= STATE_MAX (then the instance is                       \
     * in StepFailed: fmi2Discard, fmi2Terminated) */                                               \
    FIELD(int, unbounded, )                                                                         \
    /* Co-Simulation diagnostics over the last doStep: extremes, the unit                           \
     * tangent vector of the flow and its log growth, and the Jacobian                              \
     * d(X, V)_end / d(X, V)_start held as step_jac * 2^step_jac_exp */                             \
    FIELD(double, x_min, ) FIELD(double, x_max, ) FIELD(double, tan_x, ) FIELD(double, tan_v, )     \
    FIELD(double, tan_log, ) FIELD(double, step_jac, [2][2]) FIELD(int, step_jac_exp, )

#endif
