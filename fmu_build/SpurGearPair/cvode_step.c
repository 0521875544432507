/* SpurGearPair's CVODE path for Co-Simulation, on the generic driver.
 *
 * The integrator's independent variable is the offset within the current mesh
 * period, so the forcing phase stays exact over long runs. Each stiffness
 * level's piece is one driver piece (tstop at its end); contact crossings are roots
 * of X - 1 and X + 1, after which the frozen contact region changes and the
 * driver restarts. A third root function, V, finds the turning points so the
 * extremes over a step are exact. The piece's flow matrix from the
 * variational equations gives the tangent vector of the flow (for the largest
 * Lyapunov exponent) and the step Jacobian. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "cvode_driver.h"
#include "gear_model.h"

enum { N_ROOTS = 3 };

struct GearCvode {
    CvodeDriver *driver;
    CvodeProblem problem;
    /* the frozen piece the callbacks evaluate */
    ModelData *m;
    int region;
    int level;
};

static void rhs(void *user, double t, const double *x, double *dx) {
    const GearCvode *s = user;
    gear_derivatives(s->m, t, x[0], x[1], s->region, s->level, &dx[0], &dx[1]);
}

static void jacobian(void *user, double t, const double *x, double *J) {
    (void)t, (void)x;
    const GearCvode *s = user;
    double jac[2][2];
    gear_jacobian(s->m, s->region, s->level, jac);
    J[0] = jac[0][0], J[1] = jac[0][1], J[2] = jac[1][0], J[3] = jac[1][1];
}

static void roots(void *user, double t, const double *x, double *g) {
    (void)user, (void)t;
    g[0] = x[0] - 1.0;
    g[1] = x[0] + 1.0;
    g[2] = x[1];
}

static void note_extreme(ModelData *m, double x) {
    if (x < m->x_min) m->x_min = x;
    if (x > m->x_max) m->x_max = x;
}

static int after_return(void *user, double t, const double *x, const int *found) {
    GearCvode *s = user;
    note_extreme(s->m, x[0]);
    if (!found) return 0;
    const int region = mesh_region_after_root(s->region, found);
    if (region == s->region) return 0;
    gear_note_contact_change(s->m, region, t);
    s->region = region;
    return 1;
}

GearCvode *gear_cvode_create(char *msg, int len) {
    GearCvode *s = calloc(1, sizeof *s);
    if (!s) {
        snprintf(msg, (size_t)len, "out of memory");
        return NULL;
    }
    s->driver = cvode_driver_create(N_STATES, N_ROOTS, 1, msg, len);
    if (!s->driver) {
        free(s);
        return NULL;
    }
    s->problem = (CvodeProblem){.n_states = N_STATES, .n_roots = N_ROOTS, .variational = 1, .rhs = rhs,
                                .jacobian = jacobian, .roots = roots, .after_return = after_return};
    return s;
}

void gear_cvode_free(GearCvode *s) {
    if (!s) return;
    cvode_driver_free(s->driver);
    free(s);
}

int gear_cvode_advance(GearCvode *s, ModelData *m, int64_t n_end, double offset_end, char *msg, int len) {
    const double T = gear_period(m);
    double x[N_STATES] = {m->X, m->V}, phi[N_STATES * N_STATES];
    double log_growth = 0.0, tx = m->tan_x, tv = m->tan_v;
    s->m = m;
    s->problem.rtol = m->rtol;
    s->problem.atol = m->atol;

    int stopped = 0; /* at a contact change, with problem.stop_at_change */
    while (!stopped && gear_before(m, n_end, offset_end)) {
        const double o_stop = gear_begin_piece(m, n_end, offset_end), o0 = m->offset;
        s->level = m->level;
        s->region = m->contact;
        /* a piece a few ulps long (a step end rounded next to a switch) moves
         * the state by nothing representable: skipped, not integrated */
        if (o_stop - o0 <= 8.0 * DBL_EPSILON * T) {
            gear_end_piece(m, o_stop);
            continue;
        }
        double t_fail;
        char why[256];
        if (cvode_driver_piece(s->driver, &s->problem, s, o0, o_stop, x, phi, &t_fail, why, sizeof why)) {
            snprintf(msg, (size_t)len, "CVODE failed at tau = %.17g: %s", (double)m->period_index * T + t_fail, why);
            return 1;
        }
        /* phi is column-major: (dX/dX0, dV/dX0, dX/dV0, dV/dV0) */
        gear_step_jacobian_apply(m, phi[0], phi[2], phi[1], phi[3]);
        const double ux = phi[0] * tx + phi[2] * tv, uv = phi[1] * tx + phi[3] * tv, norm = hypot(ux, uv);
        log_growth += log(norm);
        tx = ux / norm;
        tv = uv / norm;
        const double o_end = s->problem.stop_at_change ? cvode_driver_piece_end(s->driver) : o_stop;
        stopped = o_end < o_stop;
        if (gear_state_escaped(m, o_end, x[0], x[1], msg, len)) return MODEL_STEP_DISCARD;
        gear_end_piece(m, o_end);
    }
    m->level = gear_level_at(m, m->offset);
    m->X = x[0];
    m->V = x[1];
    m->tan_x = tx;
    m->tan_v = tv;
    m->tan_log = log_growth;
    return 0;
}

void gear_cvode_stop_at_contact(GearCvode *s, int on) { s->problem.stop_at_change = on; }
