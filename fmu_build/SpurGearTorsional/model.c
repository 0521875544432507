/* SpurGearTorsional: the model-API hooks (the model's side of model_api.h):
 * variable table, life cycle, values, Model Exchange events and the
 * Co-Simulation step's checks. The equations are in torsional.c, the mesh
 * mode's integrators in mesh_exact.c and mesh_cvode.c, the step over the
 * pieces in tors_step.c. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "cvode_driver.h"
#include "model_helpers.h"
#include "tors_step.h"
#include "torsional.h"

#define REAL_PARAMETER(name) {#name, VAR_REAL, ACCESS_BEFORE_INIT, VAR_AT(name)}
#define REAL_INPUT(name) {#name, VAR_REAL, ACCESS_INPUT, VAR_AT(name)}
#define REAL_COMPUTED(name) {name, VAR_REAL, ACCESS_READ, VAR_COMPUTED}
#define REAL_STATE(name) {#name, VAR_REAL, ACCESS_READ, VAR_AT(name)}

const ModelVariable model_variables[N_VALUE_REFERENCES] = {
    [vr_time] = REAL_COMPUTED("time"),
    /* states with causality output, initialized from the *_start parameters */
    [vr_phi1] = REAL_STATE(phi1),
    [vr_der_phi1] = REAL_COMPUTED("der(phi1)"),
    [vr_w1] = REAL_STATE(w1),
    [vr_der_w1] = REAL_COMPUTED("der(w1)"),
    [vr_phi2] = REAL_STATE(phi2),
    [vr_der_phi2] = REAL_COMPUTED("der(phi2)"),
    [vr_w2] = REAL_STATE(w2),
    [vr_der_w2] = REAL_COMPUTED("der(w2)"),
    [vr_tau1] = REAL_INPUT(tau1),
    [vr_tau2] = REAL_INPUT(tau2),
    [vr_I1] = REAL_PARAMETER(I1),
    [vr_I2] = REAL_PARAMETER(I2),
    [vr_rb1] = REAL_PARAMETER(rb1),
    [vr_rb2] = REAL_PARAMETER(rb2),
    [vr_km] = REAL_PARAMETER(km),
    [vr_a] = REAL_PARAMETER(a),
    [vr_b] = REAL_PARAMETER(b),
    [vr_eps] = REAL_PARAMETER(eps),
    [vr_ch] = REAL_PARAMETER(ch),
    [vr_bh] = REAL_PARAMETER(bh),
    [vr_ea] = REAL_PARAMETER(ea),
    [vr_omega_h] = REAL_PARAMETER(omega_h),
    [vr_phi] = REAL_PARAMETER(phi),
    [vr_rtol] = REAL_PARAMETER(rtol),
    [vr_atol] = REAL_PARAMETER(atol),
    [vr_x] = REAL_COMPUTED("x"),
    [vr_v] = REAL_COMPUTED("v"),
    [vr_kh] = REAL_COMPUTED("kh"),
    [vr_Fmesh] = REAL_COMPUTED("Fmesh"),
    [vr_contact] = {"contact", VAR_INTEGER, ACCESS_READ, VAR_AT(contact)},
    [vr_solver] = {"solver", VAR_INTEGER, ACCESS_BEFORE_INIT, VAR_AT(solver)},
    [vr_nContact] = {"nContact", VAR_INTEGER, ACCESS_READ, VAR_AT(n_contact)},
    [vr_phi1_start] = REAL_PARAMETER(phi1_start),
    [vr_w1_start] = REAL_PARAMETER(w1_start),
    [vr_phi2_start] = REAL_PARAMETER(phi2_start),
    [vr_w2_start] = REAL_PARAMETER(w2_start),
    [vr_communicationStepSizeMax] = REAL_COMPUTED("communicationStepSizeMax"),
    [vr_unbounded] = {"unbounded", VAR_INTEGER, ACCESS_READ, VAR_AT(unbounded)},
    [vr_nLevels] = {"nLevels", VAR_INTEGER, ACCESS_BEFORE_INIT, VAR_AT(n_levels)},
#define LEVEL_ROWS(i)                                                                                   \
    [vr_kLevel_1 + i - 1] = {"kLevel[" #i "]", VAR_REAL, ACCESS_BEFORE_INIT, VAR_AT(k_level[i - 1])},    \
    [vr_levelFraction_1 + i - 1] = {"levelFraction[" #i "]", VAR_REAL, ACCESS_BEFORE_INIT,               \
                                    VAR_AT(level_fraction[i - 1])},
    MESH_FOR_EACH_LEVEL(LEVEL_ROWS)
#undef LEVEL_ROWS
    [vr_meshClock] = {"meshClock", VAR_INTEGER, ACCESS_BEFORE_INIT, VAR_AT(mesh_clock)},
    [vr_z1] = {"z1", VAR_INTEGER, ACCESS_BEFORE_INIT, VAR_AT(z1)},
    [vr_z2] = {"z2", VAR_INTEGER, ACCESS_BEFORE_INIT, VAR_AT(z2)},
};

/* Defaults of the angle clock's parameters (ignored, so refused away from them, with meshClock = 0):
 * z2 / z1 = rb2 / rb1 of the default radii. */
static const double DEFAULT_OMEGA_H = 4000.0;
enum { DEFAULT_Z1 = 30, DEFAULT_Z2 = 40, Z_MAX = 100000 };
/* rb2 / rb1 must equal z2 / z1 within this (involute gears: rb = m z cos(alpha) / 2) */
static const double RADIUS_RATIO_TOL = 1e-9;

/* ------------------------------------------------------------------ time */

double model_get_time(const ModelData *m) { return tors_time_at(m, m->offset); }

void model_set_time(ModelData *m, double time) { tors_set_time(m, time); }

/* Whole mesh periods are counted exactly up to 2^52. */
static const double MAX_PERIODS = 4503599627370496.0;
const char *model_check_time(const ModelData *m, double time, char *msg, int len) {
    if (model_refuse_time(time, msg, len)) return msg;
    MODEL_REFUSE(!(fabs(time) / tors_period(m) < MAX_PERIODS), "time", time,
                 "|time| < 2^52 mesh periods 2 pi / omega_h");
    return NULL;
}

const char *model_check_states(const double x[], char *msg, int len) {
    static const char *const names[N_STATES] = {"phi1", "w1", "phi2", "w2"};
    return model_refuse_states(x, names, N_STATES, msg, len);
}

/* ------------------------------------------------------------ life cycle */

void model_set_defaults(ModelData *m) {
    m->I1 = 0.01;
    m->I2 = 0.02;
    m->rb1 = 0.03;
    m->rb2 = 0.04;
    m->km = 2e8;
    m->a = MESH_DEFAULT_A;
    m->b = MESH_DEFAULT_B;
    m->eps = MESH_DEFAULT_EPS;
    m->ch = 1400.0;
    m->bh = 5e-5;
    m->ea = 1e-5;
    m->omega_h = DEFAULT_OMEGA_H;
    m->mesh_clock = MESH_CLOCK_TIME;
    m->z1 = DEFAULT_Z1;
    m->z2 = DEFAULT_Z2;
    m->phi = 0.0;
    m->rtol = 1e-10;
    m->atol = 1e-12;
    m->solver = SOLVER_EXACT;
    m->n_levels = 0;
    for (int i = 0; i < MESH_LEVELS_MAX; i++) {
        m->k_level[i] = MESH_DEFAULT_K_LEVEL;
        m->level_fraction[i] = MESH_DEFAULT_LEVEL_FRACTION;
    }
    tors_build_schedule(m);
    m->tau1 = m->tau2 = m->dtau1 = m->dtau2 = m->t_input = 0.0;
    m->phi1 = m->w1 = m->phi2 = m->w2 = 0.0;
    m->phi1_start = m->w1_start = m->phi2_start = m->w2_start = 0.0;
    m->period_index = 0;
    m->offset = 0.0;
    m->level = 0;
    m->contact = 0;
    m->n_contact = 0;
    m->unbounded = 0;
}

const char *model_validate(const ModelData *m, char *msg, int len) {
    const NamedValue reals[] = {
        {"I1", m->I1},     {"I2", m->I2},   {"rb1", m->rb1},   {"rb2", m->rb2},     {"km", m->km},
        {"a", m->a},       {"b", m->b},     {"eps", m->eps},   {"ch", m->ch},       {"bh", m->bh},
        {"ea", m->ea},     {"omega_h", m->omega_h}, {"phi", m->phi}, {"rtol", m->rtol}, {"atol", m->atol},
        {"tau1", m->tau1}, {"tau2", m->tau2}, {"der(tau1)", m->dtau1}, {"der(tau2)", m->dtau2},
        {"phi1_start", m->phi1_start}, {"w1_start", m->w1_start}, {"phi2_start", m->phi2_start},
        {"w2_start", m->w2_start},
    };
    if (model_refuse_magnitudes(reals, sizeof reals / sizeof reals[0], msg, len)) return msg;
    if (model_refuse_positive("I1", m->I1, msg, len)) return msg;
    if (model_refuse_positive("I2", m->I2, msg, len)) return msg;
    if (model_refuse_positive("rb1", m->rb1, msg, len)) return msg;
    if (model_refuse_positive("rb2", m->rb2, msg, len)) return msg;
    if (model_refuse_positive("km", m->km, msg, len)) return msg;
    MODEL_REFUSE(m->a <= -1.0, "a", m->a, "a > -1 (double-tooth stiffness km (1 + a) must be positive)");
    MODEL_REFUSE(m->b >= 1.0, "b", m->b, "b < 1 (single-tooth stiffness km (1 - b) must be positive)");
    MODEL_REFUSE(!(m->eps > 1.0 && m->eps < 2.0), "eps", m->eps, "1 < eps < 2");
    MODEL_REFUSE(m->ch < 0.0, "ch", m->ch, "ch >= 0");
    if (model_refuse_positive("bh", m->bh, msg, len)) return msg;
    MODEL_REFUSE(m->ea < 0.0, "ea", m->ea, "ea >= 0");
    if (model_refuse_positive("omega_h", m->omega_h, msg, len)) return msg;
    if (model_refuse_positive("rtol", m->rtol, msg, len)) return msg;
    if (model_refuse_positive("atol", m->atol, msg, len)) return msg;
    MODEL_REFUSE(m->solver != SOLVER_CVODE && m->solver != SOLVER_EXACT, "solver", m->solver,
           "1 (CVODE) or 2 (exact piecewise-linear)");
    MODEL_REFUSE(m->solver == SOLVER_CVODE && !cvode_driver_available(), "solver", m->solver,
           "2 (exact piecewise-linear): this binary was built without CVODE (-DFMU_WITH_CVODE, SUNDIALS 6.x)");
    if (mesh_refuse_profile_values(m->n_levels, m->k_level, m->level_fraction, msg, len)) return msg;
    MODEL_REFUSE(m->mesh_clock != MESH_CLOCK_TIME && m->mesh_clock != MESH_CLOCK_ANGLE, "meshClock", m->mesh_clock,
                 "0 (the mesh phase runs on time, omega_h t) or 1 (on the pinion angle, z1 phi1)");
    MODEL_REFUSE(m->z1 < 1 || m->z1 > Z_MAX, "z1", m->z1, "1 <= z1 <= 100000 (teeth of gear 1)");
    MODEL_REFUSE(m->z2 < 1 || m->z2 > Z_MAX, "z2", m->z2, "1 <= z2 <= 100000 (teeth of gear 2)");
    /* the coefficients the integrators use must be doubles too */
    const double me = tors_equivalent_mass(m);
    const NamedValue derived[] = {
        {"equivalent mass 1/(rb1^2/I1 + rb2^2/I2)", me}, {"double-tooth stiffness km (1 + a)", m->km * (1.0 + m->a)},
        {"stiffness per mass km (1 + a) / me", m->km * (1.0 + m->a) / me}, {"damping per mass ch / me", m->ch / me},
        {"error acceleration ea omega_h^2", m->ea * m->omega_h * m->omega_h},
        {"force per mass rb1 tau1 / I1 - rb2 tau2 / I2", m->rb1 * m->tau1 / m->I1 - m->rb2 * m->tau2 / m->I2},
        {"force rate rb1 der(tau1) / I1 - rb2 der(tau2) / I2", m->rb1 * m->dtau1 / m->I1 - m->rb2 * m->dtau2 / m->I2},
    };
    return model_refuse_derived(derived, sizeof derived / sizeof derived[0], 3, msg, len);
}

/* The mesh clock's settings together. On the angle clock: the exact solver's closed form needs a mesh
 * equation linear in the state, which e = ea sin(z1 phi1 + phi) is not, so only CVODE; omega_h is then
 * unused; rb2 / rb1 = z2 / z1 (base radii of involute gears are proportional to the tooth counts). On the
 * time clock z1, z2 are unused. A setting that would be ignored is refused. */
static const char *refuse_mesh_clock(const ModelData *m, char *msg, int len) {
    if (m->mesh_clock == MESH_CLOCK_TIME) {
        MODEL_REFUSE(m->z1 != DEFAULT_Z1, "z1", m->z1, "30 while meshClock = 0 (the tooth counts set the mesh "
                     "phase z1 phi1 of meshClock = 1 only; the time clock runs on omega_h)");
        MODEL_REFUSE(m->z2 != DEFAULT_Z2, "z2", m->z2, "40 while meshClock = 0 (the tooth counts set the mesh "
                     "phase z1 phi1 of meshClock = 1 only; the time clock runs on omega_h)");
        return NULL;
    }
    MODEL_REFUSE(m->solver == SOLVER_EXACT, "solver", m->solver, "1 (CVODE) while meshClock = 1 (on the pinion "
                 "angle the transmission error ea sin(z1 phi1 + phi) makes the mesh equation nonlinear, so the "
                 "exact solver's closed form does not exist)");
    MODEL_REFUSE(m->omega_h != DEFAULT_OMEGA_H, "omega_h", m->omega_h, "4000 while meshClock = 1 (the mesh "
                 "phase is z1 phi1, the mesh frequency z1 w1; omega_h would be ignored)");
    const double ratio = (m->rb2 / m->rb1) / ((double)m->z2 / (double)m->z1);
    if (!(fabs(ratio - 1.0) <= RADIUS_RATIO_TOL)) {
        snprintf(msg, (size_t)len, "rb2 / rb1 = %.17g with z2 / z1 = %d / %d = %.17g is outside the allowed range: "
                 "rb2 / rb1 = z2 / z1 within 1e-9 relative (base radii of involute gears are proportional to "
                 "the tooth counts)", m->rb2 / m->rb1, m->z2, m->z1, (double)m->z2 / (double)m->z1);
        return msg;
    }
    return NULL;
}

/* The stiffness profile as a whole (mesh.h), and a, b, eps, which a profile
 * replaces, at their defaults while it is in use. */
const char *model_validate_joint(const ModelData *m, char *msg, int len) {
    if (mesh_refuse_profile(m->n_levels, m->k_level, m->level_fraction, msg, len)) return msg;
    if (m->n_levels > 0) {
        MODEL_REFUSE(m->a != MESH_DEFAULT_A, "a", m->a, "0.116 while nLevels > 0 (the profile replaces a, b, eps)");
        MODEL_REFUSE(m->b != MESH_DEFAULT_B, "b", m->b, "0.414 while nLevels > 0 (the profile replaces a, b, eps)");
        MODEL_REFUSE(m->eps != MESH_DEFAULT_EPS, "eps", m->eps,
                     "1.68 while nLevels > 0 (the profile replaces a, b, eps)");
    }
    /* the start time in mesh periods of the final omega_h (set after fmi2SetupExperiment) */
    if (!(fabs((double)m->period_index) < MAX_PERIODS)) {
        snprintf(msg, (size_t)len, "omega_h = %.17g puts the start time beyond the allowed range: |time| < 2^52 mesh "
                 "periods 2 pi / omega_h = %.17g s", m->omega_h, MAX_PERIODS * tors_period(m));
        return msg;
    }
    return refuse_mesh_clock(m, msg, len);
}

const char *model_check_restored(const ModelData *m, int states_ahead) {
    (void)states_ahead; /* the contact region is derived from the states where it is used */
    if (m->contact < -1 || m->contact > 1) return "contact outside -1, 0, 1";
    /* the rotor states: finite always, within the magnitude bound unless the step that made the
     * state stopped because they left it (unbounded = 1, StepFailed) */
    const double states[N_STATES] = {m->phi1, m->w1, m->phi2, m->w2};
    for (int i = 0; i < N_STATES; i++) {
        if (!isfinite(states[i])) return "a rotor state (phi1, w1, phi2, w2) is not finite";
        if (!m->unbounded && !(fabs(states[i]) <= MODEL_MAX_MAGNITUDE))
            return "a rotor state (phi1, w1, phi2, w2) is beyond 1e15 while unbounded = 0";
    }
    if (!(fabs((double)m->period_index) < MAX_PERIODS)) return "period index outside |n| < 2^52";
    const char *schedule = mesh_schedule_mismatch(&m->schedule, m->n_levels, m->k_level, m->level_fraction, m->a,
                                                  m->b, m->eps);
    if (schedule) return schedule;
    if (m->level < 0 || m->level >= m->schedule.n) return "stiffness level outside the schedule";
    if (!(m->offset >= 0.0 && m->offset < tors_period(m))) return "time offset outside [0, 2 pi / omega_h)";
    if (m->n_contact < 0) return "negative contact counter";
    if (m->unbounded != 0 && m->unbounded != 1) return "unbounded outside 0, 1";
    if (!isfinite(m->t_input) || !isfinite(model_get_time(m))) return "time is not finite";
    return NULL;
}

void model_initialize(ModelData *m, double start_time) {
    tors_build_schedule(m);
    m->phi1 = m->phi1_start;
    m->w1 = m->w1_start;
    m->phi2 = m->phi2_start;
    m->w2 = m->w2_start;
    model_set_time(m, start_time);
    m->level = tors_level_of_state(m);
    double x, v;
    tors_mesh_state(m, &x, &v);
    m->contact = tors_region_of(m, x);
    m->t_input = start_time;
}

/* the importer's tolerance tightens the FMU's own, never loosens it */
/* the importer's tolerance tightens the FMU's own, never loosens it, and never below the
 * smallest rtol the model accepts (clamped there, with the message) */
const char *model_apply_tolerance(ModelData *m, double tolerance, char *msg, int len) {
    if (!(tolerance < m->rtol)) return NULL;
    if (tolerance >= MODEL_MIN_POSITIVE) {
        m->rtol = tolerance;
        return NULL;
    }
    m->rtol = MODEL_MIN_POSITIVE;
    snprintf(msg, (size_t)len, "tolerance = %.17g is below the smallest rtol this FMU accepts: rtol = %g is used",
             tolerance, MODEL_MIN_POSITIVE);
    return msg;
}

int model_set_input_derivative(ModelData *m, unsigned vr, int order, double value, char *msg, int len) {
    if (vr != vr_tau1 && vr != vr_tau2) {
        snprintf(msg, (size_t)len, "value reference %u is not an input (inputs: tau1 = %d, tau2 = %d)", vr, vr_tau1,
                 vr_tau2);
        return 1;
    }
    if (model_refuse_input_derivative(vr == vr_tau1 ? "tau1" : "tau2", order, value, msg, len)) return 1;
    if (vr == vr_tau1)
        m->dtau1 = value;
    else
        m->dtau2 = value;
    m->t_input = model_get_time(m);
    return 0;
}

/* ---------------------------------------------------------------- values */

int model_get_computed_real(const ModelData *m, int cosimulation, unsigned vr, double *out) {
    (void)cosimulation;
    double x, v, dw1, dw2;
    tors_mesh_state(m, &x, &v);
    switch (vr) {
    case vr_time: *out = model_get_time(m); return 1;
    case vr_der_phi1: *out = m->w1; return 1;
    case vr_der_phi2: *out = m->w2; return 1;
    case vr_der_w1: tors_accelerations(m, &dw1, &dw2); *out = dw1; return 1;
    case vr_der_w2: tors_accelerations(m, &dw1, &dw2); *out = dw2; return 1;
    case vr_x: *out = x; return 1;
    case vr_v: *out = v; return 1;
    case vr_kh: *out = tors_stiffness(m, m->level); return 1;
    case vr_Fmesh: *out = tors_mesh_force(m); return 1;
    case vr_communicationStepSizeMax: *out = tors_step_size_max(m); return 1;
    default: return 0;
    }
}

int model_partial_derivative(const ModelData *m, unsigned unknown, unsigned known, double *out) {
    (void)m, (void)unknown, (void)known, (void)out;
    return 0;
}

/* -------------------------------------------------------- Model Exchange */

void model_get_states(const ModelData *m, double x[]) {
    x[0] = m->phi1;
    x[1] = m->w1;
    x[2] = m->phi2;
    x[3] = m->w2;
}

void model_set_states(ModelData *m, const double x[]) {
    m->phi1 = x[0];
    m->w1 = x[1];
    m->phi2 = x[2];
    m->w2 = x[3];
}

void model_get_derivatives(const ModelData *m, double dx[]) {
    dx[0] = m->w1;
    dx[2] = m->w2;
    tors_accelerations(m, &dx[1], &dx[3]);
}

void model_get_event_indicators(const ModelData *m, double z[]) {
    double x, v;
    tors_mesh_state(m, &x, &v);
    z[0] = x - m->bh; /* in metres: no division, so no overflow for any valid bh */
    z[1] = x + m->bh;
    /* the angle clock's level switches: the mesh phase z1 phi1 [rad] minus the current level's upper and
     * lower switch phase (constant 1 on the time clock, where the switches are time events, and with one
     * level, which has no switch) */
    z[2] = z[3] = 1.0;
    if (tors_angle_clock(m) && m->schedule.n > 1) {
        static const double TWO_PI = 6.283185307179586476925286766559;
        double lo, hi;
        const double turn = mesh_phase_turn(&m->schedule, m->level, tors_turns(m, m->phi1));
        mesh_phase_interval(&m->schedule, m->level, turn, &lo, &hi);
        z[2] = m->z1 * m->phi1 - TWO_PI * hi;
        z[3] = m->z1 * m->phi1 - TWO_PI * lo;
    }
}

void model_update_discrete_states(ModelData *m, EventUpdate *u) {
    model_set_time(m, model_get_time(m));
    const int level = tors_angle_clock(m) ? mesh_phase_level_near(&m->schedule, tors_turns(m, m->phi1), m->w1,
                                                                  m->level, MESH_PHASE_EVENT_TOL)
                                          : tors_level_at(m, m->offset);
    if (level != m->level) {
        m->level = level;
        u->changed = 1;
    }
    double x, v;
    tors_mesh_state(m, &x, &v);
    const int region = mesh_region_after_event(x, v, m->bh, m->contact);
    if (region != m->contact) {
        tors_note_contact_change(m, region);
        u->changed = 1;
    }
    if (u->changed)
        snprintf(u->note, sizeof u->note, "event at t = %.17g: kh = %g, contact = %d", model_get_time(m),
                 tors_stiffness(m, m->level), m->contact);
    /* on the angle clock the switches are state events (indicators 2, 3): no time event */
    u->next_event_defined = !tors_angle_clock(m);
    if (u->next_event_defined) u->next_event_time = tors_time_at(m, tors_next_switch(m, m->offset));
}

/* --------------------------------------------------------- Co-Simulation */

typedef struct {
    TorsCvode *cvode; /* Co-Simulation instances of a build with CVODE */
    TorsAngle *angle; /* the same, the angle clock's four-state problem */
} TorsWork;

void *model_workspace_create(int cosimulation, char *msg, int len) {
    TorsWork *w = calloc(1, sizeof *w);
    if (!w) {
        snprintf(msg, (size_t)len, "out of memory");
        return NULL;
    }
    if (cosimulation && cvode_driver_available() &&
        (!(w->cvode = tors_cvode_create(msg, len)) || !(w->angle = tors_angle_create(msg, len)))) {
        tors_cvode_free(w->cvode);
        free(w);
        return NULL;
    }
    return w;
}

void model_workspace_free(void *work) {
    TorsWork *w = work;
    if (!w) return;
    tors_cvode_free(w->cvode);
    tors_angle_free(w->angle);
    free(w);
}

void model_workspace_prepare(void *work, const ModelData *m) { (void)work, (void)m; }

int model_do_step(ModelData *m, void *work, double h, char *msg, int len) {
    TorsWork *w = work;
    if (model_refuse_step(model_get_time(m), h, msg, len)) return 1;
    if (h > tors_step_size_max(m)) {
        snprintf(msg, (size_t)len, "communicationStepSize = %.17g is outside the allowed range: at most 256 mesh "
                 "periods (%.17g s)", h, tors_step_size_max(m));
        return 1;
    }
    if (model_check_time(m, model_get_time(m) + h, msg, len)) return 1;
    if (tors_angle_clock(m) && tors_refuse_angle_step(m, h, msg, len)) return 1;
    if (m->solver == SOLVER_CVODE && !w->cvode) {
        snprintf(msg, (size_t)len, "solver = 1 (CVODE) is not available: this binary was built without CVODE");
        return 1;
    }
    return tors_advance(m, m->solver == SOLVER_CVODE ? w->cvode : NULL, w->angle, h, msg, len);
}

/* 1 when a step from 'before' to 'after' changed the contact or, on the angle clock, the stiffness level
 * (the angle clock counts the level switches a step takes). */
static int step_had_event(const ModelData *before, const ModelData *after, const TorsWork *w) {
    return after->n_contact != before->n_contact || (tors_angle_clock(before) && tors_angle_switches(w->angle) > 0);
}

/* FMI 3.0 early return: with the time clock a stiffness switch before the step's end ends the step
 * there (the mesh clock lands a step on a switch exactly); a contact change, and on the angle clock
 * (meshClock = 1) also a stiffness switch (where z1 phi1 crosses a switch angle), ends it at the first
 * one, found by bisection on the step length (the number of events grows with the step length) down
 * to the clock's resolution, so the step ends just after the event. A step with neither is
 * model_do_step's, bit for bit. */
int model_do_step_until_event(ModelData *m, void *work, double h, int *event, char *msg, int len) {
    *event = 0;
    double h_event = h;
    int at_switch = 0;
    if (!tors_angle_clock(m) && h <= tors_step_size_max(m)) {
        const double to_switch = mesh_level_end(&m->schedule, tors_period(m), tors_level_at(m, m->offset)) - m->offset;
        if (to_switch > 0.0 && to_switch < h) h_event = to_switch, at_switch = 1;
    }
    ModelData trial = *m;
    const TorsWork *w = work;
    const int result = model_do_step(&trial, work, h_event, msg, len);
    if (result != MODEL_STEP_OK || !step_had_event(m, &trial, w)) {
        *m = trial;
        if (result == MODEL_STEP_OK && at_switch)
            *event = MODEL_EVENT_EARLY;
        else if (result == MODEL_STEP_OK && !tors_angle_clock(m) && m->schedule.n > 1 &&
                 mesh_level_start(&m->schedule, tors_period(m), tors_level_at(m, m->offset)) == m->offset)
            *event = MODEL_EVENT_AT_END; /* the step ended on a switch */
        return result;
    }
    const double resolution = 16.0 * DBL_EPSILON * fmax(fabs(model_get_time(m)), tors_period(m));
    double lo = 0.0, hi = h_event;
    while (hi - lo > resolution) {
        const double mid = 0.5 * (lo + hi);
        if (!(mid > lo && mid < hi)) break;
        ModelData probe = *m;
        char why[400];
        if (model_do_step(&probe, work, mid, why, sizeof why) == MODEL_STEP_OK && step_had_event(m, &probe, w)) {
            hi = mid;
            trial = probe;
        } else {
            lo = mid;
        }
    }
    *m = trial;
    *event = MODEL_EVENT_EARLY;
    return MODEL_STEP_OK;
}
