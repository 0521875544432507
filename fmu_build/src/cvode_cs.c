/* CVODE path for Co-Simulation.
 *
 * The integrator's independent variable is the offset within the current mesh
 * period, so the forcing phase stays exact over long runs. Each stiffness
 * piece is integrated with tstop at its end; contact crossings are located by
 * CVODE's root finding on X - 1 and X + 1 and the integrator is re-initialised
 * there, because the right-hand side is evaluated in a frozen contact region
 * (smooth within it). A third root function, V, finds the turning points so
 * the extremes over a step are exact. The variational equations Phi' = J Phi,
 * Phi = I at the start of each stiffness piece, are integrated alongside: the
 * piece's flow matrix gives both the tangent vector of the flow (for the
 * largest Lyapunov exponent) and the Jacobian of the step. */
#include "cvode_cs.h"

#include <cvode/cvode.h>
#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

/* y = (X, V, Phi column-major: dX/dX0, dV/dX0, dX/dV0, dV/dV0) */
enum { N_CVODE = 6, N_ROOTS = 3 };

struct CvodeSolver {
    SUNContext ctx;
    void *mem;
    N_Vector y;
    SUNMatrix jac;
    SUNLinearSolver ls;
    /* what the callbacks need: the model and the frozen piece */
    const ModelData *m;
    int region;
    StiffnessPhase phase;
    char error[256];
};

static int rhs(realtype t, N_Vector yv, N_Vector ydot, void *user) {
    const CvodeSolver *s = user;
    const double *y = N_VGetArrayPointer(yv);
    double *d = N_VGetArrayPointer(ydot);
    model_derivatives(s->m, t, y[0], y[1], s->region, s->phase, &d[0], &d[1]);
    double J[2][2];
    model_jacobian(s->m, s->region, s->phase, J);
    for (int col = 2; col < N_CVODE; col += 2) {
        d[col] = J[0][0] * y[col] + J[0][1] * y[col + 1];
        d[col + 1] = J[1][0] * y[col] + J[1][1] * y[col + 1];
    }
    return 0;
}

static int jacobian(realtype t, N_Vector y, N_Vector fy, SUNMatrix Jm, void *user, N_Vector t1, N_Vector t2,
                    N_Vector t3) {
    (void)t, (void)y, (void)fy, (void)t1, (void)t2, (void)t3;
    const CvodeSolver *s = user;
    double J[2][2];
    model_jacobian(s->m, s->region, s->phase, J);
    SUNMatZero(Jm);
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 2; j++) {
            for (int block = 0; block < N_CVODE; block += 2) SM_ELEMENT_D(Jm, i + block, j + block) = J[i][j];
        }
    return 0;
}

static int roots(realtype t, N_Vector yv, realtype *g, void *user) {
    (void)t, (void)user;
    const double *y = N_VGetArrayPointer(yv);
    g[0] = y[0] - 1.0;
    g[1] = y[0] + 1.0;
    g[2] = y[1];
    return 0;
}

/* Error weights: the usual 1 / (rtol |y| + atol), with the states' weights
 * raised by sqrt(N_CVODE / 2) so that the variational components, which enter
 * CVODE's RMS norm beside them, cannot dilute the error control of X and V. */
static int error_weights(N_Vector yv, N_Vector ewt, void *user) {
    const CvodeSolver *s = user;
    const double *y = N_VGetArrayPointer(yv);
    double *w = N_VGetArrayPointer(ewt);
    const double state_gain = sqrt(N_CVODE / 2.0);
    for (int i = 0; i < N_CVODE; i++) {
        w[i] = 1.0 / (s->m->rtol * fabs(y[i]) + s->m->atol);
        if (i < 2) w[i] *= state_gain;
    }
    return 0;
}

static void error_handler(int code, const char *module, const char *function, char *text, void *user) {
    CvodeSolver *s = user;
    snprintf(s->error, sizeof s->error, "%s %s (%d): %s", module, function, code, text);
}

CvodeSolver *cvode_solver_create(char *msg, int len) {
    CvodeSolver *s = calloc(1, sizeof *s);
    if (!s) {
        snprintf(msg, (size_t)len, "out of memory");
        return NULL;
    }
    int ok = SUNContext_Create(NULL, &s->ctx) == 0;
    if (ok) ok = (s->y = N_VNew_Serial(N_CVODE, s->ctx)) != NULL;
    if (ok) ok = (s->mem = CVodeCreate(CV_ADAMS, s->ctx)) != NULL;
    if (ok) {
        N_VConst(0.0, s->y);
        ok = CVodeInit(s->mem, rhs, 0.0, s->y) == CV_SUCCESS;
    }
    if (ok) ok = CVodeSetErrHandlerFn(s->mem, error_handler, s) == CV_SUCCESS;
    if (ok) ok = CVodeSetUserData(s->mem, s) == CV_SUCCESS;
    if (ok) ok = CVodeWFtolerances(s->mem, error_weights) == CV_SUCCESS;
    if (ok) ok = (s->jac = SUNDenseMatrix(N_CVODE, N_CVODE, s->ctx)) != NULL;
    if (ok) ok = (s->ls = SUNLinSol_Dense(s->y, s->jac, s->ctx)) != NULL;
    if (ok) ok = CVodeSetLinearSolver(s->mem, s->ls, s->jac) == CV_SUCCESS;
    if (ok) ok = CVodeSetJacFn(s->mem, jacobian) == CV_SUCCESS;
    if (ok) ok = CVodeRootInit(s->mem, N_ROOTS, roots) == CV_SUCCESS;
    if (ok) ok = CVodeSetNoInactiveRootWarn(s->mem) == CV_SUCCESS;
    if (ok) ok = CVodeSetMaxNumSteps(s->mem, 1000000) == CV_SUCCESS;
    if (!ok) {
        snprintf(msg, (size_t)len, "CVODE set-up failed");
        cvode_solver_free(s);
        return NULL;
    }
    return s;
}

void cvode_solver_free(CvodeSolver *s) {
    if (!s) return;
    if (s->mem) CVodeFree(&s->mem);
    if (s->ls) SUNLinSolFree(s->ls);
    if (s->jac) SUNMatDestroy(s->jac);
    if (s->y) N_VDestroy(s->y);
    if (s->ctx) SUNContext_Free(&s->ctx);
    free(s);
}

static void note_extreme(ModelData *m, double x) {
    if (x < m->x_min) m->x_min = x;
    if (x > m->x_max) m->x_max = x;
}

/* Region after a root of X -+ 1 in the given direction, or the current one. */
static int region_after_root(int region, const int found[N_ROOTS]) {
    if (found[0] > 0 && region == 0) return 1;
    if (found[0] < 0 && region == 1) return 0;
    if (found[1] < 0 && region == 0) return -1;
    if (found[1] > 0 && region == -1) return 0;
    return region;
}

static int restart(CvodeSolver *s, double t, char *msg, int len) {
    if (CVodeReInit(s->mem, t, s->y) != CV_SUCCESS) {
        snprintf(msg, (size_t)len, "CVodeReInit failed: %s", s->error);
        return 1;
    }
    return 0;
}

int cvode_advance(CvodeSolver *s, ModelData *m, int64_t n_end, double offset_end, char *msg, int len) {
    const double T = model_period(m);
    double *y = N_VGetArrayPointer(s->y);
    double log_growth = 0.0, tx = m->tan_x, tv = m->tan_v;
    y[0] = m->X;
    y[1] = m->V;
    s->m = m;

    while (model_before(m, n_end, offset_end)) {
        const double o_stop = model_begin_piece(m, n_end, offset_end), o0 = m->offset;
        s->phase = m->phase;
        s->region = m->contact;
        y[2] = y[5] = 1.0;
        y[3] = y[4] = 0.0;
        if (restart(s, o0, msg, len)) return 1;
        CVodeSetStopTime(s->mem, o_stop);
        double t = o0;
        while (t < o_stop) {
            const int flag = CVode(s->mem, o_stop, s->y, &t, CV_NORMAL);
            if (flag < 0) {
                snprintf(msg, (size_t)len, "CVODE failed at tau = %.17g: %s", (double)m->period_index * T + t,
                         s->error);
                return 1;
            }
            note_extreme(m, y[0]);
            if (flag == CV_ROOT_RETURN) {
                int found[N_ROOTS];
                CVodeGetRootInfo(s->mem, found);
                const int region = region_after_root(s->region, found);
                if (region != s->region) {
                    model_note_contact_change(m, region, t);
                    s->region = region;
                    if (restart(s, t, msg, len)) return 1;
                    CVodeSetStopTime(s->mem, o_stop);
                }
            } else if (flag == CV_TSTOP_RETURN) {
                t = o_stop;
            }
        }
        model_step_jacobian_apply(m, y[2], y[4], y[3], y[5]);
        const double ux = y[2] * tx + y[4] * tv, uv = y[3] * tx + y[5] * tv, norm = hypot(ux, uv);
        log_growth += log(norm);
        tx = ux / norm;
        tv = uv / norm;
        model_end_piece(m, o_stop);
    }
    m->phase = model_phase_at(m, m->offset);
    m->X = y[0];
    m->V = y[1];
    m->tan_x = tx;
    m->tan_v = tv;
    m->tan_log = log_growth;
    return 0;
}
