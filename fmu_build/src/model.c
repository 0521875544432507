/* The spur-gear pair's equations, stiffness schedule and events. */
#include "model.h"

#include <float.h>
#include <math.h>
#include <stdio.h>

static const double TWO_PI = 6.283185307179586476925286766559;

double model_period(const ModelData *m) { return TWO_PI / m->Omega; }

double model_switch_offset(const ModelData *m) { return (m->eps - 1.0) * model_period(m); }

double model_time(const ModelData *m) { return (double)m->period_index * model_period(m) + m->offset; }

/* Relative slack under which a time counts as lying on a period boundary or a
 * switch: importers accumulate communication points, so they arrive a few
 * ulps off the exact event times. */
static double time_slack(const ModelData *m, double time) {
    return 16.0 * DBL_EPSILON * fmax(fabs(time), model_period(m));
}

void model_set_time(ModelData *m, double time) {
    const double T = model_period(m);
    double n = floor(time / T);
    double offset = time - n * T;
    const double slack = time_slack(m, time);
    if (offset >= T - slack) {
        n += 1.0;
        offset = 0.0;
    } else if (offset < slack) {
        offset = 0.0;
    } else if (fabs(offset - model_switch_offset(m)) < slack) {
        offset = model_switch_offset(m);
    }
    m->period_index = (int64_t)n;
    m->offset = offset;
}

void model_set_defaults(ModelData *m) {
    m->zeta = 0.02;
    m->Omega = 0.7;
    m->Fm = 0.1;
    m->Fah = 0.2;
    m->a = 0.116;
    m->b = 0.414;
    m->eps = 1.68;
    m->phi = 0.0;
    m->rtol = 1e-10;
    m->atol = 1e-12;
    m->solver = SOLVER_EXACT;
    m->X = 0.0;
    m->V = 0.0;
    m->period_index = 0;
    m->offset = 0.0;
    m->phase = PHASE_DOUBLE;
    m->contact = 0;
    m->n_contact = 0;
    m->n_grazing = 0;
    m->t_contact = 0.0;
    m->x_min = 0.0;
    m->x_max = 0.0;
    m->tan_x = M_SQRT1_2;
    m->tan_v = M_SQRT1_2;
    m->tan_log = 0.0;
}

#define REFUSE(cond, name, value, allowed)                                                      \
    do {                                                                                        \
        if (cond) {                                                                             \
            snprintf(msg, (size_t)len, "%s = %.17g is outside the allowed range: %s", name,      \
                     (double)(value), allowed);                                                 \
            return msg;                                                                         \
        }                                                                                       \
    } while (0)

const char *model_validate(const ModelData *m, char *msg, int len) {
    const struct { const char *name; double value; } reals[] = {
        {"zeta", m->zeta}, {"Omega", m->Omega}, {"Fm", m->Fm},     {"Fah", m->Fah},
        {"a", m->a},       {"b", m->b},         {"eps", m->eps},   {"phi", m->phi},
        {"rtol", m->rtol}, {"atol", m->atol},   {"X", m->X},       {"V", m->V},
    };
    for (size_t i = 0; i < sizeof reals / sizeof reals[0]; i++)
        REFUSE(!isfinite(reals[i].value), reals[i].name, reals[i].value, "a finite number");
    REFUSE(m->zeta < 0.0, "zeta", m->zeta, "zeta >= 0");
    REFUSE(m->Omega <= 0.0, "Omega", m->Omega, "Omega > 0");
    REFUSE(!(m->eps > 1.0 && m->eps < 2.0), "eps", m->eps, "1 < eps < 2");
    REFUSE(m->a <= -1.0, "a", m->a, "a > -1 (double-tooth stiffness 1 + a must be positive)");
    REFUSE(m->b >= 1.0, "b", m->b, "b < 1 (single-tooth stiffness 1 - b must be positive)");
    REFUSE(m->rtol <= 0.0, "rtol", m->rtol, "rtol > 0");
    REFUSE(m->atol <= 0.0, "atol", m->atol, "atol > 0");
    REFUSE(m->solver != SOLVER_CVODE && m->solver != SOLVER_EXACT, "solver", m->solver,
           "1 (CVODE) or 2 (exact piecewise-linear)");
    return NULL;
}

double model_stiffness(const ModelData *m) { return m->phase == PHASE_DOUBLE ? 1.0 + m->a : 1.0 - m->b; }

double model_dead_zone(double x, int region) {
    if (region > 0) return x - 1.0;
    if (region < 0) return x + 1.0;
    return 0.0;
}

int model_region_of(double x) { return x > 1.0 ? 1 : (x < -1.0 ? -1 : 0); }

/* An importer's root finder stops within its tolerance of X = +-1, on either
 * side; there the direction of motion decides the region. */
int model_region_after_event(double x, double v, int region) {
    const double tol = 1e-8;
    if (fabs(x - 1.0) <= tol) return v > 0.0 ? 1 : (v < 0.0 ? 0 : region);
    if (fabs(x + 1.0) <= tol) return v < 0.0 ? -1 : (v > 0.0 ? 0 : region);
    return model_region_of(x);
}

double model_forcing(const ModelData *m, double offset) {
    return m->Fm + m->Fah * m->Omega * m->Omega * sin(m->Omega * offset + m->phi);
}

void model_derivatives(const ModelData *m, double offset, double x, double v, int region,
                       StiffnessPhase phase, double *dx, double *dv) {
    const double k = phase == PHASE_DOUBLE ? 1.0 + m->a : 1.0 - m->b;
    *dx = v;
    *dv = model_forcing(m, offset) - k * model_dead_zone(x, region) - 2.0 * m->zeta * v;
}

void model_jacobian(const ModelData *m, int region, StiffnessPhase phase, double jac[2][2]) {
    const double k = phase == PHASE_DOUBLE ? 1.0 + m->a : 1.0 - m->b;
    jac[0][0] = 0.0;
    jac[0][1] = 1.0;
    jac[1][0] = region != 0 ? -k : 0.0;
    jac[1][1] = -2.0 * m->zeta;
}

void model_event_indicators(const ModelData *m, double z[N_EVENT_INDICATORS]) {
    z[0] = m->X - 1.0;
    z[1] = m->X + 1.0;
}

StiffnessPhase model_phase_at(const ModelData *m, double offset) {
    return offset < model_switch_offset(m) ? PHASE_DOUBLE : PHASE_SINGLE;
}

double model_next_switch(const ModelData *m, double offset) {
    const double s = model_switch_offset(m);
    return offset < s ? s : model_period(m);
}

void model_note_contact_change(ModelData *m, int new_region, double offset) {
    m->contact = new_region;
    m->n_contact++;
    m->t_contact = (double)m->period_index * model_period(m) + offset;
}

int model_event_update(ModelData *m) {
    int changed = 0;
    const StiffnessPhase phase = model_phase_at(m, m->offset);
    if (phase != m->phase) {
        m->phase = phase;
        changed = 1;
    }
    const int region = model_region_after_event(m->X, m->V, m->contact);
    if (region != m->contact) {
        model_note_contact_change(m, region, m->offset);
        changed = 1;
    }
    return changed;
}

int model_before(const ModelData *m, int64_t n_end, double offset_end) {
    return m->period_index < n_end || (m->period_index == n_end && m->offset < offset_end);
}

double model_begin_piece(ModelData *m, int64_t n_end, double offset_end) {
    m->phase = model_phase_at(m, m->offset);
    const double stop = m->phase == PHASE_DOUBLE ? model_switch_offset(m) : model_period(m);
    return m->period_index == n_end && offset_end < stop ? offset_end : stop;
}

void model_end_piece(ModelData *m, double stop) {
    if (stop >= model_period(m)) {
        m->period_index++;
        m->offset = 0.0;
    } else {
        m->offset = stop;
    }
}

void model_reset_step_diagnostics(ModelData *m) {
    m->x_min = m->X;
    m->x_max = m->X;
    m->step_jac[0][0] = m->step_jac[1][1] = 1.0;
    m->step_jac[0][1] = m->step_jac[1][0] = 0.0;
    m->step_jac_exp = 0;
}

void model_step_jacobian_apply(ModelData *m, double e11, double e12, double e21, double e22) {
    double (*J)[2] = m->step_jac;
    const double j00 = e11 * J[0][0] + e12 * J[1][0], j01 = e11 * J[0][1] + e12 * J[1][1];
    const double j10 = e21 * J[0][0] + e22 * J[1][0], j11 = e21 * J[0][1] + e22 * J[1][1];
    J[0][0] = j00, J[0][1] = j01, J[1][0] = j10, J[1][1] = j11;
    const double big = fmax(fmax(fabs(j00), fabs(j01)), fmax(fabs(j10), fabs(j11)));
    /* rescaling by a power of two is exact */
    if (big > 0x1p+500 || (big < 0x1p-500 && big > 0.0)) {
        int e;
        frexp(big, &e);
        for (int i = 0; i < 2; i++)
            for (int j = 0; j < 2; j++) J[i][j] = ldexp(J[i][j], -e);
        m->step_jac_exp += e;
    }
}

double model_step_jacobian(const ModelData *m, int row, int col) {
    return ldexp(m->step_jac[row][col], m->step_jac_exp);
}
