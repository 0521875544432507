/* SpurGearPair's equations, stiffness schedule, clock and pieces (gear_model.h). */
#include "gear_model.h"

#include <math.h>
#include <stdio.h>

static const double TWO_PI = 6.283185307179586476925286766559;

/* ------------------------------------------------------------- equations */

double gear_period(const ModelData *m) { return TWO_PI / m->Omega; }

void gear_build_schedule(ModelData *m) {
    if (m->n_levels == 0)
        mesh_schedule_rectangle(&m->schedule, m->a, m->b, m->eps);
    else
        mesh_schedule_levels(&m->schedule, m->n_levels, m->k_level, m->level_fraction);
}

double gear_mesh_stiffness(const ModelData *m, int level) { return m->schedule.value[level]; }

double gear_dead_zone(double x, int region) {
    if (region > 0) return x - 1.0;
    if (region < 0) return x + 1.0;
    return 0.0;
}

/* the backlash is half-width 1 in units of X = x / bh */
int gear_region_of(double x) { return mesh_region_of(x, 1.0); }

double gear_forcing(const ModelData *m, double offset) {
    return m->Fm + m->Fah * m->Omega * m->Omega * sin(m->Omega * offset + m->phi_reduced);
}

void gear_derivatives(const ModelData *m, double offset, double x, double v, int region, int level, double *dx,
                      double *dv) {
    *dx = v;
    *dv = gear_forcing(m, offset) - gear_mesh_stiffness(m, level) * gear_dead_zone(x, region) - 2.0 * m->zeta * v;
}

void gear_jacobian(const ModelData *m, int region, int level, double jac[2][2]) {
    jac[0][0] = 0.0;
    jac[0][1] = 1.0;
    jac[1][0] = region != 0 ? -gear_mesh_stiffness(m, level) : 0.0;
    jac[1][1] = -2.0 * m->zeta;
}

int gear_level_at(const ModelData *m, double offset) { return mesh_level_at(&m->schedule, gear_period(m), offset); }

double gear_next_switch(const ModelData *m, double offset) {
    return mesh_level_end(&m->schedule, gear_period(m), gear_level_at(m, offset));
}

/* ------------------------------------------------------------------ time */

double gear_time(const ModelData *m) { return (double)m->period_index * gear_period(m) + m->offset; }

/* Importers accumulate communication points, so they arrive a few ulps off
 * the exact event times: the clock of mesh.h snaps them onto period starts
 * and the level switches. */
void gear_set_time(ModelData *m, double time) {
    double n, offset;
    mesh_clock_split(&m->schedule, time, gear_period(m), &n, &offset);
    /* out of range: clamped just beyond it, which model_validate refuses */
    if (!(fabs(n) <= PERIOD_INDEX_MAX)) n = n > 0.0 ? PERIOD_INDEX_MAX + 1.0 : -PERIOD_INDEX_MAX - 1.0;
    m->period_index = (int64_t)n;
    m->offset = offset;
}

/* the target is taken relative to the FMU's own time, so whole periods land
 * exactly on period boundaries (and a step ending on a switch ends exactly
 * there) */
void gear_step_end(const ModelData *m, double h, int64_t *n_end, double *offset_end) {
    mesh_clock_step_end(&m->schedule, m->period_index, m->offset, h, gear_period(m), n_end, offset_end);
}

double gear_step_size_max(const ModelData *m) {
    const int exact = m->solver == SOLVER_EXACT;
    const double periods_max = exact ? EXACT_STEP_PERIODS_MAX : CVODE_STEP_PERIODS_MAX;
    return fmin(periods_max * gear_period(m), exact ? EXACT_STEP_TAU_MAX : CVODE_STEP_TAU_MAX);
}

/* ----------------------------------------------------------------- pieces */

int gear_before(const ModelData *m, int64_t n_end, double offset_end) {
    return mesh_piece_before(m->period_index, m->offset, n_end, offset_end);
}

double gear_begin_piece(ModelData *m, int64_t n_end, double offset_end) {
    m->level = gear_level_at(m, m->offset);
    return mesh_piece_begin(&m->schedule, gear_period(m), m->level, m->period_index, n_end, offset_end);
}

void gear_end_piece(ModelData *m, double stop) { mesh_piece_end(gear_period(m), stop, &m->period_index, &m->offset); }

int gear_state_escaped(ModelData *m, double stop, double x, double v, char *msg, int len) {
    if (fabs(x) <= STATE_MAX && fabs(v) <= STATE_MAX) return MODEL_STEP_OK;
    snprintf(msg, (size_t)len, "the state left the allowed range |X|, |V| <= %g at tau = %.17g "
             "(X = %.17g, V = %.17g): the response is unbounded for these parameters",
             STATE_MAX, (double)m->period_index * gear_period(m) + stop, x, v);
    gear_end_piece(m, stop);
    m->level = gear_level_at(m, m->offset);
    m->X = x;
    m->V = v;
    m->unbounded = 1;
    return MODEL_STEP_DISCARD;
}

/* ------------------------------------------------------------ diagnostics */

void gear_note_contact_change(ModelData *m, int new_region, double offset) {
    m->contact = new_region;
    m->n_contact++;
    m->t_contact = (double)m->period_index * gear_period(m) + offset;
}

void gear_reset_step_diagnostics(ModelData *m) {
    m->x_min = m->X;
    m->x_max = m->X;
    m->step_jac[0][0] = m->step_jac[1][1] = 1.0;
    m->step_jac[0][1] = m->step_jac[1][0] = 0.0;
    m->step_jac_exp = 0;
}

void gear_step_jacobian_apply(ModelData *m, double e11, double e12, double e21, double e22) {
    double (*J)[2] = m->step_jac;
    const double j00 = e11 * J[0][0] + e12 * J[1][0], j01 = e11 * J[0][1] + e12 * J[1][1];
    const double j10 = e21 * J[0][0] + e22 * J[1][0], j11 = e21 * J[0][1] + e22 * J[1][1];
    J[0][0] = j00, J[0][1] = j01, J[1][0] = j10, J[1][1] = j11;
    /* the largest magnitude by comparisons: fmax is a library call on x86-64 */
    double big = fabs(j00);
    if (fabs(j01) > big) big = fabs(j01);
    if (fabs(j10) > big) big = fabs(j10);
    if (fabs(j11) > big) big = fabs(j11);
    /* rescaling by a power of two is exact */
    if (big > 0x1p+500 || (big < 0x1p-500 && big > 0.0)) {
        int e;
        frexp(big, &e);
        for (int i = 0; i < 2; i++)
            for (int j = 0; j < 2; j++) J[i][j] = ldexp(J[i][j], -e);
        m->step_jac_exp += e;
    }
}
