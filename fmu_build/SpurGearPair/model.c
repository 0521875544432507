/* SpurGearPair: the model-API hooks (the model's side of model_api.h):
 * variable table, life cycle, values, Model Exchange events and the
 * Co-Simulation step. The equations are in gear_model.c, the integrators in
 * exact.c and cvode_step.c. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "cvode_driver.h"
#include "exact.h"
#include "gear_model.h"
#include "model_helpers.h"

static const double PI = 3.1415926535897932384626433832795;

/* The ranges on which both integrators were measured to be right and to
 * finish a step in bounded time (fmu_build/SpurGearPair/INTERFACE.md,
 * "Allowed ranges"; modelDescription.xml min/max). */
#define ZETA_MAX 1e4
#define OMEGA_MIN 0.01
#define OMEGA_MAX 100.0
#define FM_MAX 100.0
#define FAH_MAX 100.0
#define A_MAX 100.0
#define B_MIN (-100.0)
#define RTOL_MIN 1e-14
#define RTOL_MAX 1e-2
#define ATOL_MIN 1e-20
#define ATOL_MAX 1.0
#define REAL_PARAMETER(name) {#name, VAR_REAL, ACCESS_BEFORE_INIT, VAR_AT(name)}
#define REAL_COMPUTED(name) {name, VAR_REAL, ACCESS_READ, VAR_COMPUTED}
#define REAL_OUTPUT(name, field) {name, VAR_REAL, ACCESS_READ, VAR_AT(field)}
#define INTEGER_OUTPUT(name, field) {name, VAR_INTEGER, ACCESS_READ, VAR_AT(field)}

const ModelVariable model_variables[N_VALUE_REFERENCES] = {
    [vr_time] = REAL_COMPUTED("time"),
    [vr_X] = REAL_PARAMETER(X), /* a state; its start value is settable before initialization ends */
    [vr_der_X] = REAL_COMPUTED("der(X)"),
    [vr_V] = REAL_PARAMETER(V),
    [vr_der_V] = REAL_COMPUTED("der(V)"),
    [vr_zeta] = REAL_PARAMETER(zeta),
    [vr_Omega] = REAL_PARAMETER(Omega),
    [vr_Fm] = REAL_PARAMETER(Fm),
    [vr_Fah] = REAL_PARAMETER(Fah),
    [vr_a] = REAL_PARAMETER(a),
    [vr_b] = REAL_PARAMETER(b),
    [vr_eps] = REAL_PARAMETER(eps),
    [vr_phi] = REAL_PARAMETER(phi),
    [vr_rtol] = REAL_PARAMETER(rtol),
    [vr_atol] = REAL_PARAMETER(atol),
    [vr_k] = REAL_COMPUTED("k"),
    [vr_f] = REAL_COMPUTED("f"),
    [vr_Fmesh] = REAL_COMPUTED("Fmesh"),
    [vr_Xmin] = REAL_COMPUTED("Xmin"),
    [vr_Xmax] = REAL_COMPUTED("Xmax"),
    [vr_tContact] = REAL_OUTPUT("tContact", t_contact),
    [vr_contact] = INTEGER_OUTPUT("contact", contact),
    [vr_solver] = {"solver", VAR_INTEGER, ACCESS_BEFORE_INIT, VAR_AT(solver)},
    [vr_nContact] = INTEGER_OUTPUT("nContact", n_contact),
    [vr_nGrazing] = INTEGER_OUTPUT("nGrazing", n_grazing),
    [vr_tanX] = REAL_OUTPUT("tanX", tan_x),
    [vr_tanV] = REAL_OUTPUT("tanV", tan_v),
    [vr_tanLog] = REAL_OUTPUT("tanLog", tan_log),
    [vr_dX_dX0] = REAL_COMPUTED("dX_dX0"),
    [vr_dX_dV0] = REAL_COMPUTED("dX_dV0"),
    [vr_dV_dX0] = REAL_COMPUTED("dV_dX0"),
    [vr_dV_dV0] = REAL_COMPUTED("dV_dV0"),
    [vr_communicationStepSizeMax] = REAL_COMPUTED("communicationStepSizeMax"),
    [vr_unbounded] = INTEGER_OUTPUT("unbounded", unbounded),
    [vr_nLevels] = {"nLevels", VAR_INTEGER, ACCESS_BEFORE_INIT, VAR_AT(n_levels)},
#define LEVEL_ROWS(i)                                                                                   \
    [vr_kLevel_1 + i - 1] = {"kLevel[" #i "]", VAR_REAL, ACCESS_BEFORE_INIT, VAR_AT(k_level[i - 1])},    \
    [vr_levelFraction_1 + i - 1] = {"levelFraction[" #i "]", VAR_REAL, ACCESS_BEFORE_INIT,               \
                                    VAR_AT(level_fraction[i - 1])},
    MESH_FOR_EACH_LEVEL(LEVEL_ROWS)
#undef LEVEL_ROWS
};

/* ------------------------------------------------------------------ time */

double model_get_time(const ModelData *m) { return gear_time(m); }

void model_set_time(ModelData *m, double time) { gear_set_time(m, time); }

const char *model_check_time(const ModelData *m, double time, char *msg, int len) {
    const double limit = PERIOD_INDEX_MAX * gear_period(m);
    if (!(fabs(time) <= limit))
        snprintf(msg, (size_t)len, "time = %.17g is outside the allowed range: |time| <= %g (1e12 periods of 2 pi / Omega)",
                 time, limit);
    return fabs(time) <= limit ? NULL : msg;
}

const char *model_check_states(const double x[], char *msg, int len) {
    static const char *names[N_STATES] = {"X", "V"};
    for (int i = 0; i < N_STATES; i++)
        if (!(fabs(x[i]) <= STATE_MAX)) {
            snprintf(msg, (size_t)len, "%s = %.17g is outside the allowed range: |%s| <= %g", names[i], x[i], names[i],
                     STATE_MAX);
            return msg;
        }
    return NULL;
}

/* ------------------------------------------------------------ life cycle */

void model_set_defaults(ModelData *m) {
    m->zeta = 0.02;
    m->Omega = 0.7;
    m->Fm = 0.1;
    m->Fah = 0.2;
    m->a = MESH_DEFAULT_A;
    m->b = MESH_DEFAULT_B;
    m->eps = MESH_DEFAULT_EPS;
    m->phi = 0.0;
    m->phi_reduced = 0.0;
    m->rtol = 1e-10;
    m->atol = 1e-12;
    m->solver = SOLVER_EXACT;
    m->n_levels = 0;
    for (int i = 0; i < MESH_LEVELS_MAX; i++) {
        m->k_level[i] = MESH_DEFAULT_K_LEVEL;
        m->level_fraction[i] = MESH_DEFAULT_LEVEL_FRACTION;
    }
    gear_build_schedule(m);
    m->X = 0.0;
    m->V = 0.0;
    m->period_index = 0;
    m->offset = 0.0;
    m->level = 0;
    m->contact = 0;
    m->n_contact = 0;
    m->n_grazing = 0;
    m->t_contact = 0.0;
    m->unbounded = 0;
    m->tan_x = m->tan_v = 0.70710678118654752440; /* 1 / sqrt(2) */
    m->tan_log = 0.0;
    gear_reset_step_diagnostics(m);
}

const char *model_validate(const ModelData *m, char *msg, int len) {
    const NamedValue reals[] = {
        {"zeta", m->zeta}, {"Omega", m->Omega}, {"Fm", m->Fm},     {"Fah", m->Fah},
        {"a", m->a},       {"b", m->b},         {"eps", m->eps},   {"phi", m->phi},
        {"rtol", m->rtol}, {"atol", m->atol},   {"X", m->X},       {"V", m->V},
    };
    for (size_t i = 0; i < sizeof reals / sizeof reals[0]; i++)
        MODEL_REFUSE(!isfinite(reals[i].value), reals[i].name, reals[i].value, "a finite number");
    MODEL_REFUSE(!(m->zeta >= 0.0 && m->zeta <= ZETA_MAX), "zeta", m->zeta, "0 <= zeta <= 1e4");
    MODEL_REFUSE(!(m->Omega >= OMEGA_MIN && m->Omega <= OMEGA_MAX), "Omega", m->Omega, "0.01 <= Omega <= 100");
    MODEL_REFUSE(!(fabs(m->Fm) <= FM_MAX), "Fm", m->Fm, "|Fm| <= 100");
    MODEL_REFUSE(!(fabs(m->Fah) <= FAH_MAX), "Fah", m->Fah, "|Fah| <= 100");
    MODEL_REFUSE(!(m->eps > 1.0 && m->eps < 2.0), "eps", m->eps, "1 < eps < 2");
    MODEL_REFUSE(!(m->a > -1.0 && m->a <= A_MAX), "a", m->a,
           "-1 < a <= 100 (double-tooth stiffness 1 + a must be positive)");
    MODEL_REFUSE(!(m->b < 1.0 && m->b >= B_MIN), "b", m->b,
           "-100 <= b < 1 (single-tooth stiffness 1 - b must be positive)");
    MODEL_REFUSE(!(m->rtol >= RTOL_MIN && m->rtol <= RTOL_MAX), "rtol", m->rtol, "1e-14 <= rtol <= 0.01");
    MODEL_REFUSE(!(m->atol >= ATOL_MIN && m->atol <= ATOL_MAX), "atol", m->atol, "1e-20 <= atol <= 1");
    /* a state that left the range (unbounded = 1, only from a step's end in
     * StepFailed) may be restored as it was; no step is taken from it */
    MODEL_REFUSE(!m->unbounded && !(fabs(m->X) <= STATE_MAX), "X", m->X, "|X| <= 1e6");
    MODEL_REFUSE(!m->unbounded && !(fabs(m->V) <= STATE_MAX), "V", m->V, "|V| <= 1e6");
    MODEL_REFUSE(m->solver != SOLVER_CVODE && m->solver != SOLVER_EXACT, "solver", m->solver,
           "1 (CVODE) or 2 (exact piecewise-linear)");
    MODEL_REFUSE(m->solver == SOLVER_CVODE && !cvode_driver_available(), "solver", m->solver,
           "2 (exact piecewise-linear): this binary was built without CVODE (-DFMU_WITH_CVODE, SUNDIALS 6.x)");
    /* compared as a double: llabs(INT64_MIN) would overflow */
    MODEL_REFUSE(!(fabs((double)m->period_index) <= PERIOD_INDEX_MAX), "time / (2 pi / Omega)",
           (double)m->period_index, "at most 1e12 periods from 0");
    if (mesh_refuse_profile_values(m->n_levels, m->k_level, m->level_fraction, msg, len)) return msg;
    return NULL;
}

/* phi itself where |phi| <= pi (so that ordinary phases are used exactly as
 * given), else the same angle in [-pi, pi] from libm's exact reduction. */
static double reduced_phase(double phi) { return fabs(phi) <= PI ? phi : atan2(sin(phi), cos(phi)); }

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
    return NULL;
}

const char *model_check_restored(const ModelData *m, int states_ahead) {
    if (m->contact < -1 || m->contact > 1) return "contact outside -1, 0, 1";
    const char *schedule = mesh_schedule_mismatch(&m->schedule, m->n_levels, m->k_level, m->level_fraction, m->a,
                                                  m->b, m->eps);
    if (schedule) return schedule;
    if (m->level < 0 || m->level >= m->schedule.n) return "stiffness level outside the schedule";
    if (!(m->offset >= 0.0 && m->offset < gear_period(m))) return "time offset outside [0, 2 pi / Omega)";
    if (m->n_contact < 0 || m->n_grazing < 0) return "negative event counters";
    if (m->unbounded != 0 && m->unbounded != 1) return "unbounded outside 0, 1";
    if (!isfinite(m->t_contact) || !isfinite(m->x_min) || !isfinite(m->x_max) || !isfinite(m->tan_x) ||
        !isfinite(m->tan_v) || !isfinite(m->tan_log))
        return "non-finite diagnostics";
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 2; j++)
            if (!isfinite(m->step_jac[i][j])) return "non-finite step Jacobian";
    if (m->step_jac_exp < -1000000 || m->step_jac_exp > 1000000) return "step Jacobian exponent out of range";
    if (!isfinite(model_get_time(m))) return "time is not finite";
    if (!(fabs(hypot(m->tan_x, m->tan_v) - 1.0) <= 1e-9)) return "the tangent vector is not a unit vector";
    if (m->phi_reduced != reduced_phase(m->phi)) return "the reduced phase does not match phi";
    /* the contact region must be the one X is in, up to the distance an
     * importer's root finder may stop short of or beyond X = +-1 */
    const double reach = 1e-4;
    if (!states_ahead && ((m->contact == 0 && fabs(m->X) > 1.0 + reach) || (m->contact == 1 && m->X < 1.0 - reach) ||
        (m->contact == -1 && m->X > -1.0 + reach)))
        return "the contact state does not match X";
    if (!(m->x_min <= m->x_max)) return "Xmin > Xmax";
    return NULL;
}

void model_initialize(ModelData *m, double start_time) {
    gear_build_schedule(m);
    m->phi_reduced = reduced_phase(m->phi);
    model_set_time(m, start_time);
    m->level = gear_level_at(m, m->offset);
    m->contact = gear_region_of(m->X);
    m->t_contact = start_time;
    gear_reset_step_diagnostics(m);
}

/* the importer's tolerance tightens the FMU's own, never loosens it, and never below the
 * smallest rtol the model accepts (clamped there, with the message) */
const char *model_apply_tolerance(ModelData *m, double tolerance, char *msg, int len) {
    if (!(tolerance < m->rtol)) return NULL;
    if (tolerance >= RTOL_MIN) {
        m->rtol = tolerance;
        return NULL;
    }
    m->rtol = RTOL_MIN;
    snprintf(msg, (size_t)len, "tolerance = %.17g is below the smallest rtol this FMU accepts: rtol = %g is used",
             tolerance, RTOL_MIN);
    return msg;
}

/* ---------------------------------------------------------------- values */

static double acceleration(const ModelData *m) {
    double dx, dv;
    gear_derivatives(m, m->offset, m->X, m->V, m->contact, m->level, &dx, &dv);
    return dv;
}

static double step_jacobian(const ModelData *m, int row, int col) {
    return ldexp(m->step_jac[row][col], m->step_jac_exp);
}

int model_get_computed_real(const ModelData *m, int cosimulation, unsigned vr, double *out) {
    const double k = gear_mesh_stiffness(m, m->level);
    switch (vr) {
    case vr_time: *out = model_get_time(m); return 1;
    case vr_der_X: *out = m->V; return 1;
    case vr_der_V: *out = acceleration(m); return 1;
    case vr_k: *out = k; return 1;
    case vr_f: *out = gear_dead_zone(m->X, m->contact); return 1;
    case vr_Fmesh: *out = k * gear_dead_zone(m->X, m->contact); return 1;
    case vr_Xmin: *out = cosimulation ? m->x_min : m->X; return 1;
    case vr_Xmax: *out = cosimulation ? m->x_max : m->X; return 1;
    case vr_dX_dX0: *out = step_jacobian(m, 0, 0); return 1;
    case vr_dX_dV0: *out = step_jacobian(m, 0, 1); return 1;
    case vr_dV_dX0: *out = step_jacobian(m, 1, 0); return 1;
    case vr_dV_dV0: *out = step_jacobian(m, 1, 1); return 1;
    case vr_communicationStepSizeMax: *out = gear_step_size_max(m); return 1;
    default: return 0;
    }
}

int model_partial_derivative(const ModelData *m, unsigned unknown, unsigned known, double *out) {
    double J[2][2];
    gear_jacobian(m, m->contact, m->level, J);
    const int col = known == vr_X ? 0 : (known == vr_V ? 1 : -1);
    if (col < 0) return 0;
    const double in_contact = m->contact != 0 ? 1.0 : 0.0;
    switch (unknown) {
    case vr_der_X: *out = J[0][col]; return 1;
    case vr_der_V: *out = J[1][col]; return 1;
    case vr_f: *out = col == 0 ? in_contact : 0.0; return 1;
    case vr_Fmesh: *out = col == 0 ? in_contact * gear_mesh_stiffness(m, m->level) : 0.0; return 1;
    case vr_k: *out = 0.0; return 1;
    default: return 0;
    }
}

/* -------------------------------------------------------- Model Exchange */

void model_get_states(const ModelData *m, double x[]) {
    x[0] = m->X;
    x[1] = m->V;
}

void model_set_states(ModelData *m, const double x[]) {
    m->X = x[0];
    m->V = x[1];
}

void model_get_derivatives(const ModelData *m, double dx[]) {
    gear_derivatives(m, m->offset, m->X, m->V, m->contact, m->level, &dx[0], &dx[1]);
}

void model_get_event_indicators(const ModelData *m, double z[]) {
    z[0] = m->X - 1.0;
    z[1] = m->X + 1.0;
}

void model_update_discrete_states(ModelData *m, EventUpdate *u) {
    model_set_time(m, model_get_time(m));
    const int level = gear_level_at(m, m->offset);
    if (level != m->level) {
        m->level = level;
        u->changed = 1;
    }
    const int region = mesh_region_after_event(m->X, m->V, 1.0, m->contact);
    if (region != m->contact) {
        gear_note_contact_change(m, region, m->offset);
        u->changed = 1;
    }
    if (u->changed)
        snprintf(u->note, sizeof u->note, "event at tau = %.17g: k = %g, contact = %d", model_get_time(m),
                 gear_mesh_stiffness(m, m->level), m->contact);
    u->next_event_defined = 1;
    u->next_event_time = (double)m->period_index * gear_period(m) + gear_next_switch(m, m->offset);
}

/* --------------------------------------------------------- Co-Simulation */

typedef struct {
    ExactSolver exact;
    GearCvode *cvode; /* Co-Simulation instances of a build with CVODE */
} GearWork;

void *model_workspace_create(int cosimulation, char *msg, int len) {
    GearWork *w = calloc(1, sizeof *w);
    if (!w) {
        snprintf(msg, (size_t)len, "out of memory");
        return NULL;
    }
    if (cosimulation && cvode_driver_available() && !(w->cvode = gear_cvode_create(msg, len))) {
        free(w);
        return NULL;
    }
    return w;
}

void model_workspace_free(void *work) {
    GearWork *w = work;
    if (!w) return;
    gear_cvode_free(w->cvode);
    free(w);
}

void model_workspace_prepare(void *work, const ModelData *m) { exact_setup(&((GearWork *)work)->exact, m); }

int model_do_step(ModelData *m, void *work, double h, char *msg, int len) {
    GearWork *w = work;
    const int exact = m->solver == SOLVER_EXACT;
    const double periods_max = exact ? EXACT_STEP_PERIODS_MAX : CVODE_STEP_PERIODS_MAX;
    const double h_max = gear_step_size_max(m);
    if (!(h <= h_max)) {
        snprintf(msg, (size_t)len,
                 "communicationStepSize = %.17g is outside the allowed range: at most %.17g with solver = %d "
                 "(%g excitation periods or %g time units, whichever is shorter); take several steps",
                 h, h_max, m->solver, periods_max, exact ? EXACT_STEP_TAU_MAX : CVODE_STEP_TAU_MAX);
        return 1;
    }
    if (model_check_time(m, model_get_time(m) + h, msg, len)) return 1;
    /* the target is taken relative to the FMU's own time, so whole periods
     * land exactly on period boundaries (and a step ending on the switch
     * ends exactly there); h is bounded above, so the period count fits */
    int64_t n_end;
    double offset_end;
    gear_step_end(m, h, &n_end, &offset_end);
    gear_reset_step_diagnostics(m);
    if (exact) return exact_advance(&w->exact, m, n_end, offset_end, msg, len);
    if (!w->cvode) {
        snprintf(msg, (size_t)len, "solver = 1 (CVODE) is not available: this binary was built without CVODE");
        return 1;
    }
    return gear_cvode_advance(w->cvode, m, n_end, offset_end, msg, len);
}

/* FMI 3.0 early return: a stiffness switch before the step's end ends the step there (the mesh
 * clock lands a step on a switch exactly), and the solvers stop at the first contact change. */
int model_do_step_until_event(ModelData *m, void *work, double h, int *event, char *msg, int len) {
    GearWork *w = work;
    *event = 0;
    if (!(h <= gear_step_size_max(m))) return model_do_step(m, work, h, msg, len); /* its refusal */
    const double to_switch = gear_next_switch(m, m->offset) - m->offset;
    const int at_switch = to_switch > 0.0 && to_switch < h;
    const double h_event = at_switch ? to_switch : h;
    int64_t n_end;
    double offset_end;
    gear_step_end(m, h_event, &n_end, &offset_end);
    w->exact.stop_at_crossing = 1;
    if (w->cvode) gear_cvode_stop_at_contact(w->cvode, 1);
    const int result = model_do_step(m, work, h_event, msg, len);
    w->exact.stop_at_crossing = 0;
    if (w->cvode) gear_cvode_stop_at_contact(w->cvode, 0);
    if (result != MODEL_STEP_OK) return result;
    if (at_switch || m->period_index != n_end || m->offset != offset_end)
        *event = MODEL_EVENT_EARLY;
    else if (m->schedule.n > 1 && mesh_level_start(&m->schedule, gear_period(m), m->level) == m->offset)
        *event = MODEL_EVENT_AT_END; /* the step ended on a switch */
    return result;
}

void model_reset_step_diagnostics(ModelData *m) { gear_reset_step_diagnostics(m); }
