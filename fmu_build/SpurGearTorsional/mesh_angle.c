/* SpurGearTorsional's step on the angle clock (meshClock = 1), on the generic
 * CVODE driver.
 *
 * With the mesh phase z1 phi1 the transmission error e = ea sin(z1 phi1 + phi)
 * ties the mesh mode to the pinion angle, so the rigid-body/mesh split of the
 * time clock (tors_step.c) no longer decouples and no closed form exists: CVODE
 * integrates the four rotor equations in mesh coordinates,
 *   y0 = z1 (phi1 - phi1_0)   mesh phase advanced since the piece's start [rad],
 *   y1 = z1 w1 / omega_n      mesh phase rate per natural frequency,
 *   y2 = x / bh,  y3 = v / (bh omega_n),
 * all O(1) or small, so that one absolute tolerance fits them and the phase is
 * not rounded against a large accumulated angle (phi1 itself is rebuilt once
 * per piece, phi2 and w2 from x = rb1 phi1 - rb2 phi2 - e). Roots: contact
 * x/bh = +-1 (as on the time clock) and the current stiffness level's upper and
 * lower switch angles (the mesh vocabulary's phase interval); after a root the
 * level or region changes and the driver restarts. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "cvode_driver.h"
#include "torsional.h"

static const double TWO_PI = 6.283185307179586476925286766559;
enum { N_ANGLE = 4, N_ANGLE_ROOTS = 4 };

struct TorsAngle {
    CvodeDriver *driver;
    CvodeProblem problem;
    ModelData *m;
    double omega_n;
    double base;   /* z1 phi1_0, the mesh phase at the piece's start [rad] */
    double turn;   /* whole mesh periods of the current level's interval */
    double lo, hi; /* the current level's switch phases relative to base [rad] */
    double K;      /* stiffness acting in the region (0 when separated) */
    long switches, switch_budget; /* level switches taken in this step, and the most allowed */
};

/* the frozen discrete state's coefficients: level interval and stiffness */
static void freeze(TorsAngle *s) {
    const ModelData *m = s->m;
    double lo, hi;
    mesh_phase_interval(&m->schedule, m->level, s->turn, &lo, &hi);
    s->lo = TWO_PI * lo - s->base;
    s->hi = TWO_PI * hi - s->base;
    s->K = m->contact != 0 ? tors_stiffness(m, m->level) : 0.0;
}

typedef struct {
    double sn, cs, w1, dw1, dw2;
} AngleTerms;

static AngleTerms terms(const TorsAngle *s, double t, const double *y) {
    const ModelData *m = s->m;
    const double th = s->base + y[0] + m->phi, wn = s->omega_n;
    const double x = m->bh * y[2], v = m->bh * wn * y[3];
    const double F = s->K * (x - m->contact * m->bh) + m->ch * v;
    double t1, t2;
    tors_torques_at(m, tors_time_at(m, t), &t1, &t2);
    AngleTerms a;
    a.sn = sin(th);
    a.cs = cos(th);
    a.w1 = y[1] * wn / m->z1;
    a.dw1 = (t1 - m->rb1 * F) / m->I1;
    a.dw2 = (t2 + m->rb2 * F) / m->I2;
    return a;
}

/* the level after the phase left the current one upward (direction +1) or downward (-1) */
static void cross(TorsAngle *s, int direction) {
    ModelData *m = s->m;
    s->switches++;
    const int level = mesh_level_crossed(&m->schedule, m->level, direction);
    if (direction > 0 && level == 0) s->turn += 1.0;
    if (direction < 0 && m->level == 0) s->turn -= 1.0;
    m->level = level;
}

static void rhs(void *user, double t, const double *y, double *dy) {
    const TorsAngle *s = user;
    const ModelData *m = s->m;
    const double wn = s->omega_n, z1 = m->z1;
    const AngleTerms a = terms(s, t, y);
    /* e'' = ea z1 (w1' cos - z1 w1^2 sin), v' = rb1 w1' - rb2 w2' - e'' */
    const double epp = m->ea * z1 * (a.dw1 * a.cs - z1 * a.w1 * a.w1 * a.sn);
    const double dv = m->rb1 * a.dw1 - m->rb2 * a.dw2 - epp;
    dy[0] = z1 * a.w1;
    dy[1] = z1 * a.dw1 / wn;
    dy[2] = wn * y[3];
    dy[3] = dv / (m->bh * wn);
}

static void jacobian(void *user, double t, const double *y, double *J) {
    const TorsAngle *s = user;
    const ModelData *m = s->m;
    const double wn = s->omega_n, z1 = m->z1, bh = m->bh;
    const AngleTerms a = terms(s, t, y);
    /* F depends on y2 (stiffness) and y3 (damping) only */
    const double dF[2] = {s->K * bh, m->ch * bh * wn};
    double ddv[4];
    ddv[0] = -m->ea * z1 * (-a.dw1 * a.sn - z1 * a.w1 * a.w1 * a.cs);
    ddv[1] = 2.0 * m->ea * z1 * a.w1 * wn * a.sn;
    for (int k = 0; k < 2; k++) {
        const double ddw1 = -m->rb1 / m->I1 * dF[k], ddw2 = m->rb2 / m->I2 * dF[k];
        ddv[2 + k] = m->rb1 * ddw1 - m->rb2 * ddw2 - m->ea * z1 * a.cs * ddw1;
        J[4 + 2 + k] = z1 * ddw1 / wn;
    }
    J[0] = 0.0, J[1] = wn, J[2] = 0.0, J[3] = 0.0;
    J[4] = 0.0, J[5] = 0.0;
    J[8] = 0.0, J[9] = 0.0, J[10] = 0.0, J[11] = wn;
    for (int k = 0; k < 4; k++) J[12 + k] = ddv[k] / (bh * wn);
}

static void roots(void *user, double t, const double *y, double *g) {
    (void)t;
    const TorsAngle *s = user;
    g[0] = y[2] - 1.0;
    g[1] = y[2] + 1.0;
    /* one level has no switch (its period end changes nothing) */
    const int switches = s->m->schedule.n > 1 && s->switches < s->switch_budget;
    g[2] = switches ? y[0] - s->hi : 1.0;
    g[3] = switches ? y[0] - s->lo : 1.0;
}

static int after_return(void *user, double t, const double *y, const int *found) {
    (void)t, (void)y;
    TorsAngle *s = user;
    ModelData *m = s->m;
    if (!found) return 0;
    int changed = 0;
    const int region = mesh_region_after_root(m->contact, found);
    if (region != m->contact) {
        tors_note_contact_change(m, region);
        changed = 1;
    }
    /* the phase rises through the level's upper switch or falls through its lower one */
    const int direction = found[2] > 0 ? 1 : (found[3] < 0 ? -1 : 0);
    if (direction) {
        cross(s, direction);
        changed = 1;
    }
    if (changed) freeze(s);
    return changed;
}

/* A switch that lies on the piece's end (tstop) is not reported as a root, and the next piece starts past
 * it: at the end the phase y0 itself, in the coordinates the roots used, decides whether it left the
 * level's interval (at most one switch per few ulps, so the loop is short). */
static void settle_level(TorsAngle *s, double y0) {
    ModelData *m = s->m;
    for (int k = 0; k < (int)m->schedule.n + 1 && m->schedule.n > 1; k++) {
        const int direction = y0 >= s->hi ? 1 : (y0 < s->lo ? -1 : 0);
        if (!direction) return;
        cross(s, direction);
        freeze(s);
    }
}

TorsAngle *tors_angle_create(char *msg, int len) {
    TorsAngle *s = calloc(1, sizeof *s);
    if (!s) {
        snprintf(msg, (size_t)len, "out of memory");
        return NULL;
    }
    s->driver = cvode_driver_create(N_ANGLE, N_ANGLE_ROOTS, 0, msg, len);
    if (!s->driver) {
        free(s);
        return NULL;
    }
    s->problem = (CvodeProblem){.n_states = N_ANGLE, .n_roots = N_ANGLE_ROOTS, .variational = 0, .rhs = rhs,
                                .jacobian = jacobian, .roots = roots, .after_return = after_return};
    return s;
}

void tors_angle_free(TorsAngle *s) {
    if (!s) return;
    cvode_driver_free(s->driver);
    free(s);
}

void tors_angle_begin_step(TorsAngle *s, const ModelData *m) {
    s->switches = 0;
    s->switch_budget = 4L * (long)TORS_MESH_PERIODS_PER_STEP * (long)m->schedule.n;
}

long tors_angle_switches(const TorsAngle *s) { return s->switches; }

int tors_angle_piece(TorsAngle *s, ModelData *m, double offset, double o_stop, char *msg, int len) {
    s->m = m;
    s->omega_n = sqrt(m->km / tors_equivalent_mass(m));
    const double phi1_0 = m->phi1, wn = s->omega_n, z1 = m->z1;
    /* the phase rebuilt from phi1 may lie a few ulps on the other side of a switch than the previous piece
     * ended: there the direction of motion decides, so no switch is missed or taken twice */
    const double turns = tors_turns(m, phi1_0);
    m->level = mesh_phase_level_near(&m->schedule, turns, m->w1, m->level, 64.0 * DBL_EPSILON * fmax(fabs(turns), 1.0));
    s->base = z1 * phi1_0;
    s->turn = mesh_phase_turn(&m->schedule, m->level, tors_turns(m, phi1_0));
    freeze(s);
    s->problem.rtol = m->rtol;
    s->problem.atol = m->atol;
    double x, v, t_fail;
    tors_mesh_state(m, &x, &v);
    double y[N_ANGLE] = {0.0, z1 * m->w1 / wn, x / m->bh, v / (m->bh * wn)};
    char why[256];
    if (cvode_driver_piece(s->driver, &s->problem, s, offset, o_stop, y, NULL, &t_fail, why, sizeof why)) {
        snprintf(msg, (size_t)len, "CVODE failed at t = %.17g: %s", tors_time_at(m, t_fail), why);
        return 1;
    }
    if (s->switches >= s->switch_budget) {
        snprintf(msg, (size_t)len, "the mesh phase z1 phi1 passed %ld level switches in one step (four times 256 mesh "
                 "periods; w1 = %.17g rad/s at t = %.17g): the speed grew beyond what the step was accepted for",
                 s->switches, m->w1, tors_time_at(m, o_stop));
        return 1;
    }
    settle_level(s, y[0]);
    double e, de;
    m->phi1 = phi1_0 + y[0] / z1;
    m->w1 = y[1] * wn / z1;
    tors_transmission_error_angle(m, m->phi1, m->w1, &e, &de);
    x = m->bh * y[2];
    v = m->bh * wn * y[3];
    m->phi2 = (m->rb1 * m->phi1 - x - e) / m->rb2;
    m->w2 = (m->rb1 * m->w1 - v - de) / m->rb2;
    return 0;
}
