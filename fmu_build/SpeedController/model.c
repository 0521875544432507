/* SpeedController: variable table, equations and the exact Co-Simulation step. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "model_api.h"
#include "model_helpers.h"

#define REAL_PARAMETER(name) {#name, VAR_REAL, ACCESS_BEFORE_INIT, VAR_AT(name)}
#define REAL_INPUT(name) {#name, VAR_REAL, ACCESS_INPUT, VAR_AT(name)}
#define REAL_COMPUTED(name) {name, VAR_REAL, ACCESS_READ, VAR_COMPUTED}

const ModelVariable model_variables[N_VALUE_REFERENCES] = {
    [vr_time] = REAL_COMPUTED("time"),
    [vr_xi] = {"xi", VAR_REAL, ACCESS_READ, VAR_AT(xi)}, /* the state, from xi_start */
    [vr_der_xi] = REAL_COMPUTED("der(xi)"),
    [vr_wRef] = REAL_INPUT(wRef),
    [vr_w] = REAL_INPUT(w),
    [vr_U] = REAL_COMPUTED("U"),
    [vr_kp] = REAL_PARAMETER(kp),
    [vr_ki] = REAL_PARAMETER(ki),
    [vr_Umax] = REAL_PARAMETER(Umax),
    [vr_Umin] = REAL_PARAMETER(Umin),
    [vr_xi_start] = REAL_PARAMETER(xi_start),
    [vr_limited] = REAL_COMPUTED("limited"),
};

double model_get_time(const ModelData *m) { return m->time; }

const char *model_check_time(const ModelData *m, double time, char *msg, int len) {
    (void)m;
    return model_refuse_time(time, msg, len);
}

const char *model_check_states(const double x[], char *msg, int len) {
    static const char *const names[N_STATES] = {"xi"};
    return model_refuse_states(x, names, N_STATES, msg, len);
}
void model_set_time(ModelData *m, double time) { m->time = time; }

void model_set_defaults(ModelData *m) {
    m->kp = 2.0;
    m->ki = 40.0;
    m->Umax = 150.0;
    m->Umin = -150.0;
    m->wRef = m->w = 0.0;
    m->xi = m->xi_start = 0.0;
    m->time = 0.0;
}

const char *model_validate(const ModelData *m, char *msg, int len) {
    const NamedValue reals[] = {
        {"kp", m->kp},     {"ki", m->ki}, {"Umax", m->Umax}, {"Umin", m->Umin},
        {"wRef", m->wRef}, {"w", m->w},   {"xi_start", m->xi_start},
    };
    if (model_refuse_magnitudes(reals, sizeof reals / sizeof reals[0], msg, len)) return msg;
    MODEL_REFUSE(m->kp < 0.0, "kp", m->kp, "kp >= 0");
    MODEL_REFUSE(m->ki < 0.0, "ki", m->ki, "ki >= 0");
    MODEL_REFUSE(!(m->Umin < m->Umax), "Umin", m->Umin, "Umin < Umax");
    const NamedValue derived[] = {{"kp (wRef - w)", m->kp * (m->wRef - m->w)}, {"ki xi_start", m->ki * m->xi_start}};
    return model_refuse_derived(derived, sizeof derived / sizeof derived[0], 0, msg, len);
}

const char *model_check_restored(const ModelData *m, int states_ahead) {
    (void)states_ahead; /* no discrete state */
    return isfinite(m->time) ? NULL : "time is not finite";
}

void model_initialize(ModelData *m, double start_time) {
    m->xi = m->xi_start;
    m->time = start_time;
}

/* the exact closed-form step uses no tolerance */
const char *model_apply_tolerance(ModelData *m, double tolerance, char *msg, int len) {
    (void)m, (void)tolerance, (void)msg, (void)len;
    return NULL;
}

static double error_of(const ModelData *m) { return m->wRef - m->w; }
static double unlimited(const ModelData *m) { return m->kp * error_of(m) + m->ki * m->xi; }

/* +1 / -1 while the output is held at Umax / Umin and the error drives it further (the
 * integrator then stops), else 0. */
static int clamped(const ModelData *m) {
    const double v = unlimited(m), e = error_of(m);
    if (v >= m->Umax && e >= 0.0) return 1;
    if (v <= m->Umin && e <= 0.0) return -1;
    return 0;
}

int model_get_computed_real(const ModelData *m, int cosimulation, unsigned vr, double *out) {
    (void)cosimulation;
    switch (vr) {
    case vr_time: *out = m->time; return 1;
    case vr_der_xi: *out = clamped(m) ? 0.0 : error_of(m); return 1;
    case vr_U: {
        /* comparisons, not fmin/fmax: those may return either zero of fmin(+0, -0) (C11 F.10.9.3),
         * and glibc and mingw pick differently (Umax = -0 read U = -0 on linux64, +0 on win64) */
        const double v = unlimited(m);
        *out = v > m->Umax ? m->Umax : (v < m->Umin ? m->Umin : v);
        return 1;
    }
    case vr_limited: {
        const double v = unlimited(m);
        *out = v > m->Umax ? 1.0 : (v < m->Umin ? -1.0 : 0.0);
        return 1;
    }
    default: return 0;
    }
}

int model_partial_derivative(const ModelData *m, unsigned unknown, unsigned known, double *out) {
    (void)m, (void)unknown, (void)known, (void)out;
    return 0;
}

void model_get_states(const ModelData *m, double x[]) { x[0] = m->xi; }
void model_set_states(ModelData *m, const double x[]) { m->xi = x[0]; }
void model_get_derivatives(const ModelData *m, double dx[]) { model_get_computed_real(m, 0, vr_der_xi, &dx[0]); }
/* Model Exchange: der(xi) and U change form where v reaches a limit or e changes sign; the
 * indicators let the integrator stop there (the clamping is a function of the state, so an event
 * needs no discrete-state update). */
void model_get_event_indicators(const ModelData *m, double z[]) {
    const double v = unlimited(m);
    z[0] = v - m->Umax, z[1] = v - m->Umin, z[2] = error_of(m);
}

/* discrete-state and work-space hooks: common/stateless_hooks.c */

/* Held inputs: xi grows linearly with the error until kp e + ki xi reaches the limit the error
 * drives it to, and stays there (clamping): exact, no sub-steps. */
int model_do_step(ModelData *m, void *work, double h, char *msg, int len) {
    (void)work;
    if (model_refuse_step(m->time, h, msg, len) || model_check_time(m, m->time + h, msg, len)) return 1;
    const double e = error_of(m);
    if (!clamped(m) && e != 0.0) {
        /* ki = 0: v does not move, the integrator runs for the whole step (xi' = e, as in Model
         * Exchange); the earlier condition ki > 0 froze xi (found by tests/test_drivetrain_accuracy.py) */
        const double limit = e > 0.0 ? m->Umax : m->Umin;
        const double reach = m->ki > 0.0 ? (limit - unlimited(m)) / (m->ki * e) : INFINITY; /* time to the limit, > 0 */
        m->xi += e * fmin(h, reach);
    }
    m->time += h;
    const NamedValue states[] = {{"xi", m->xi}, {"ki xi", m->ki * m->xi}};
    return model_refuse_overflow(m->time, states, 2, msg, len);
}

#ifdef MODEL_HAS_OUTPUT_DERIVATIVES
/* First time derivatives of the outputs at the current time, in closed form (the hook
 * fmi2GetRealOutputDerivatives needs; docs/drivetrain.md, "Output derivatives"). */
int model_get_output_derivative(const ModelData *m, unsigned vr, int order, double *value, char *msg, int len) {
    if (order != 1) {
        snprintf(msg, (size_t)len, "order = %d is outside the allowed range: 1 (maxOutputDerivativeOrder)", order);
        return 1;
    }
    const double dxi = clamped(m) ? 0.0 : error_of(m), v = unlimited(m);
    switch (vr) {
    case vr_xi: *value = dxi; return 0;
    case vr_U: *value = v > m->Umin && v < m->Umax ? m->ki * dxi : 0.0; return 0; /* held inputs: e' = 0 */
    case vr_limited: *value = 0.0; return 0;
    default:
        snprintf(msg, (size_t)len, "value reference %u is not an output (outputs: xi = %d, U = %d, limited = %d)", vr,
                 vr_xi, vr_U, vr_limited);
        return 1;
    }
}
#endif
