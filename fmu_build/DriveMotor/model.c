/* DriveMotor: variable table, equation and the closed-form Co-Simulation step. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "model_api.h"
#include "model_helpers.h"

#define REAL_PARAMETER(name) {#name, VAR_REAL, ACCESS_BEFORE_INIT, VAR_AT(name)}

const ModelVariable model_variables[N_VALUE_REFERENCES] = {
    [vr_time] = {"time", VAR_REAL, ACCESS_READ, VAR_COMPUTED},
    [vr_i] = {"i", VAR_REAL, ACCESS_READ, VAR_AT(i)}, /* the state, initialized from i_start */
    [vr_der_i] = {"der(i)", VAR_REAL, ACCESS_READ, VAR_COMPUTED},
    [vr_w] = {"w", VAR_REAL, ACCESS_INPUT, VAR_AT(w)},
    [vr_tau] = {"tau", VAR_REAL, ACCESS_READ, VAR_COMPUTED},
    [vr_U] = REAL_PARAMETER(U),
    [vr_R] = REAL_PARAMETER(R),
    [vr_L] = REAL_PARAMETER(L),
    [vr_kt] = REAL_PARAMETER(kt),
    [vr_i_start] = REAL_PARAMETER(i_start),
};

double model_get_time(const ModelData *m) { return m->time; }

const char *model_check_time(const ModelData *m, double time, char *msg, int len) {
    (void)m;
    return model_refuse_time(time, msg, len);
}

const char *model_check_states(const double x[], char *msg, int len) {
    static const char *const names[N_STATES] = {"i"};
    return model_refuse_states(x, names, N_STATES, msg, len);
}
void model_set_time(ModelData *m, double time) { m->time = time; }

void model_set_defaults(ModelData *m) {
    m->U = 81.0;
    m->R = 0.1;
    m->L = 1e-4;
    m->kt = 0.5;
    m->w = m->dw = m->t_input = 0.0;
    m->i = m->i_start = 0.0;
    m->time = 0.0;
}

const char *model_validate(const ModelData *m, char *msg, int len) {
    const NamedValue reals[] = {
        {"U", m->U}, {"R", m->R}, {"L", m->L}, {"kt", m->kt}, {"w", m->w}, {"der(w)", m->dw}, {"i_start", m->i_start},
    };
    if (model_refuse_magnitudes(reals, sizeof reals / sizeof reals[0], msg, len)) return msg;
    if (model_refuse_positive("R", m->R, msg, len)) return msg;
    if (model_refuse_positive("L", m->L, msg, len)) return msg;
    if (model_refuse_positive("kt", m->kt, msg, len)) return msg;
    const NamedValue derived[] = {{"R/L", m->R / m->L}, {"U/L", m->U / m->L}, {"kt w/L", m->kt * m->w / m->L},
                                  {"kt der(w)/L", m->kt * m->dw / m->L}, {"kt i_start", m->kt * m->i_start},
                                  {"kt U/R", m->kt * m->U / m->R}};
    return model_refuse_derived(derived, sizeof derived / sizeof derived[0], 1, msg, len);
}

const char *model_check_restored(const ModelData *m) {
    return isfinite(m->time) && isfinite(m->t_input) ? NULL : "time is not finite";
}

void model_initialize(ModelData *m, double start_time) {
    m->i = m->i_start;
    m->time = start_time;
    m->t_input = start_time;
}

void model_apply_tolerance(ModelData *m, double tolerance) { (void)m, (void)tolerance; }

int model_set_input_derivative(ModelData *m, unsigned vr, int order, double value, char *msg, int len) {
    if (vr != vr_w) {
        snprintf(msg, (size_t)len, "value reference %u is not an input (input: w = %d)", vr, vr_w);
        return 1;
    }
    if (model_refuse_input_derivative("w", order, value, msg, len)) return 1;
    m->dw = value;
    m->t_input = m->time;
    return 0;
}

static double speed_at(const ModelData *m, double time) { return m->w + m->dw * (time - m->t_input); }

int model_get_computed_real(const ModelData *m, int cosimulation, unsigned vr, double *out) {
    (void)cosimulation;
    switch (vr) {
    case vr_time: *out = m->time; return 1;
    case vr_der_i: *out = (m->U - m->R * m->i - m->kt * speed_at(m, m->time)) / m->L; return 1;
    case vr_tau: *out = m->kt * m->i; return 1;
    default: return 0;
    }
}

int model_partial_derivative(const ModelData *m, unsigned unknown, unsigned known, double *out) {
    (void)m, (void)unknown, (void)known, (void)out;
    return 0;
}

void model_get_states(const ModelData *m, double x[]) { x[0] = m->i; }
void model_set_states(ModelData *m, const double x[]) { m->i = x[0]; }
void model_get_derivatives(const ModelData *m, double dx[]) { model_get_computed_real(m, 0, vr_der_i, &dx[0]); }
void model_get_event_indicators(const ModelData *m, double z[]) { (void)m, (void)z; }

void model_update_discrete_states(ModelData *m, EventUpdate *u) {
    (void)m;
    u->next_event_defined = 0;
}

void *model_workspace_create(int cosimulation, char *msg, int len) {
    (void)cosimulation;
    void *w = calloc(1, 1); /* no work space: a token the plumbing can hold */
    if (!w) snprintf(msg, (size_t)len, "out of memory");
    return w;
}

void model_workspace_free(void *work) { free(work); }
void model_workspace_prepare(void *work, const ModelData *m) { (void)work, (void)m; }

/* i' = -a i + b0 + b1 s with a = R/L: exactly i(s) = ip(s) + (i0 - ip(0)) e^(-a s),
 * ip(s) = (b0 - b1/a)/a + (b1/a) s for the speed ramp w + dw s. */
int model_do_step(ModelData *m, void *work, double h, char *msg, int len) {
    (void)work;
    if (model_refuse_step(m->time, h, msg, len) || model_check_time(m, m->time + h, msg, len)) return 1;
    const double a = m->R / m->L, w0 = speed_at(m, m->time);
    const double b0 = (m->U - m->kt * w0) / m->L, b1 = -m->kt * m->dw / m->L;
    const double ip0 = (b0 - b1 / a) / a;
    m->i = ip0 + (b1 / a) * h + (m->i - ip0) * exp(-a * h);
    m->time += h;
    m->dw = 0.0; /* an input's slope holds only for the step it was given for */
    m->t_input = m->time;
    const NamedValue states[] = {{"i", m->i}, {"tau", m->kt * m->i}};
    return model_refuse_overflow(m->time, states, 2, msg, len);
}
