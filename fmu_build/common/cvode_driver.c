/* Generic CVODE Co-Simulation driver (see cvode_driver.h). */
#include "cvode_driver.h"

#include <stdio.h>

#ifndef FMU_WITH_CVODE

int cvode_driver_available(void) { return 0; }

CvodeDriver *cvode_driver_create(int n_states, int n_roots, int variational, char *msg, int len) {
    (void)n_states, (void)n_roots, (void)variational;
    snprintf(msg, (size_t)len, "this binary was built without CVODE (compile with -DFMU_WITH_CVODE and link "
                               "SUNDIALS 6.x, see the FMU's documentation)");
    return NULL;
}

void cvode_driver_free(CvodeDriver *d) { (void)d; }

int cvode_driver_piece(CvodeDriver *d, const CvodeProblem *p, void *model, double t0, double t1, double *x,
                       double *phi, double *t_fail, char *msg, int len) {
    (void)d, (void)p, (void)model, (void)t1, (void)x, (void)phi;
    *t_fail = t0;
    snprintf(msg, (size_t)len, "this binary was built without CVODE");
    return 1;
}

double cvode_driver_piece_end(const CvodeDriver *d) {
    (void)d;
    return 0.0;
}

#else

#include <cvode/cvode.h>
#include <float.h>
#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdlib.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

struct CvodeDriver {
    SUNContext ctx;
    void *mem;
    N_Vector y;
    SUNMatrix jac;
    SUNLinearSolver ls;
    int n, n_total, n_roots;
    double *J;  /* n x n scratch for the model's Jacobian */
    int *found; /* root directions at a root return */
    /* the piece being integrated */
    const CvodeProblem *p;
    void *model;
    double t_end; /* where the last piece ended (before t1 only with stop_at_change) */
    char error[256];
};

int cvode_driver_available(void) { return 1; }

static int rhs(realtype t, N_Vector yv, N_Vector ydot, void *user) {
    const CvodeDriver *d = user;
    const double *y = N_VGetArrayPointer(yv);
    double *dy = N_VGetArrayPointer(ydot);
    const int n = d->n;
    d->p->rhs(d->model, t, y, dy);
    if (d->n_total > n) {
        d->p->jacobian(d->model, t, y, d->J);
        for (int col = 0; col < n; col++) {
            const double *phi = y + n + col * n;
            double *dphi = dy + n + col * n;
            for (int i = 0; i < n; i++) {
                double sum = 0.0;
                for (int k = 0; k < n; k++) sum += d->J[i * n + k] * phi[k];
                dphi[i] = sum;
            }
        }
    }
    return 0;
}

/* The system's Jacobian: the model's J on every diagonal block. */
static int jacobian(realtype t, N_Vector y, N_Vector fy, SUNMatrix Jm, void *user, N_Vector t1, N_Vector t2,
                    N_Vector t3) {
    (void)fy, (void)t1, (void)t2, (void)t3;
    const CvodeDriver *d = user;
    const int n = d->n;
    d->p->jacobian(d->model, t, N_VGetArrayPointer(y), d->J);
    SUNMatZero(Jm);
    for (int block = 0; block < d->n_total; block += n)
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n; j++) SM_ELEMENT_D(Jm, i + block, j + block) = d->J[i * n + j];
    return 0;
}

static int roots(realtype t, N_Vector yv, realtype *g, void *user) {
    const CvodeDriver *d = user;
    d->p->roots(d->model, t, N_VGetArrayPointer(yv), g);
    return 0;
}

/* Error weights: the usual 1 / (rtol |y| + atol), with the states' weights
 * raised by sqrt(n_total / n) so that the variational components, which enter
 * CVODE's RMS norm beside them, cannot dilute the error control of the states. */
static int error_weights(N_Vector yv, N_Vector ewt, void *user) {
    const CvodeDriver *d = user;
    const double *y = N_VGetArrayPointer(yv);
    double *w = N_VGetArrayPointer(ewt);
    const double state_gain = sqrt((double)d->n_total / d->n);
    for (int i = 0; i < d->n_total; i++) {
        w[i] = 1.0 / (d->p->rtol * fabs(y[i]) + d->p->atol);
        if (i < d->n) w[i] *= state_gain;
    }
    return 0;
}

static void error_handler(int code, const char *module, const char *function, char *text, void *user) {
    CvodeDriver *d = user;
    snprintf(d->error, sizeof d->error, "%s %s (%d): %s", module, function, code, text);
}

CvodeDriver *cvode_driver_create(int n_states, int n_roots, int variational, char *msg, int len) {
    CvodeDriver *d = calloc(1, sizeof *d);
    if (!d) {
        snprintf(msg, (size_t)len, "out of memory");
        return NULL;
    }
    d->n = n_states;
    d->n_total = variational ? n_states + n_states * n_states : n_states;
    d->n_roots = n_roots;
    int ok = (d->J = calloc((size_t)(n_states * n_states), sizeof *d->J)) != NULL;
    if (ok) ok = (d->found = calloc((size_t)(n_roots > 0 ? n_roots : 1), sizeof *d->found)) != NULL;
    if (ok) ok = SUNContext_Create(NULL, &d->ctx) == 0;
    if (ok) ok = (d->y = N_VNew_Serial(d->n_total, d->ctx)) != NULL;
    if (ok) ok = (d->mem = CVodeCreate(CV_ADAMS, d->ctx)) != NULL;
    if (ok) {
        N_VConst(0.0, d->y);
        ok = CVodeInit(d->mem, rhs, 0.0, d->y) == CV_SUCCESS;
    }
    if (ok) ok = CVodeSetErrHandlerFn(d->mem, error_handler, d) == CV_SUCCESS;
    if (ok) ok = CVodeSetUserData(d->mem, d) == CV_SUCCESS;
    if (ok) ok = CVodeWFtolerances(d->mem, error_weights) == CV_SUCCESS;
    if (ok) ok = (d->jac = SUNDenseMatrix(d->n_total, d->n_total, d->ctx)) != NULL;
    if (ok) ok = (d->ls = SUNLinSol_Dense(d->y, d->jac, d->ctx)) != NULL;
    if (ok) ok = CVodeSetLinearSolver(d->mem, d->ls, d->jac) == CV_SUCCESS;
    if (ok) ok = CVodeSetJacFn(d->mem, jacobian) == CV_SUCCESS;
    if (ok) ok = CVodeRootInit(d->mem, n_roots, roots) == CV_SUCCESS;
    if (ok) ok = CVodeSetNoInactiveRootWarn(d->mem) == CV_SUCCESS;
    if (ok) ok = CVodeSetMaxNumSteps(d->mem, 1000000) == CV_SUCCESS;
    if (!ok) {
        snprintf(msg, (size_t)len, "CVODE set-up failed");
        cvode_driver_free(d);
        return NULL;
    }
    return d;
}

void cvode_driver_free(CvodeDriver *d) {
    if (!d) return;
    if (d->mem) CVodeFree(&d->mem);
    if (d->ls) SUNLinSolFree(d->ls);
    if (d->jac) SUNMatDestroy(d->jac);
    if (d->y) N_VDestroy(d->y);
    if (d->ctx) SUNContext_Free(&d->ctx);
    free(d->J);
    free(d->found);
    free(d);
}

static int restart(CvodeDriver *d, double t, double t_stop, char *msg, int len) {
    if (CVodeReInit(d->mem, t, d->y) != CV_SUCCESS) {
        snprintf(msg, (size_t)len, "CVodeReInit failed: %s", d->error);
        return 1;
    }
    CVodeSetStopTime(d->mem, t_stop);
    return 0;
}

int cvode_driver_piece(CvodeDriver *d, const CvodeProblem *p, void *model, double t0, double t1, double *x,
                       double *phi, double *t_fail, char *msg, int len) {
    double *y = N_VGetArrayPointer(d->y);
    const int n = d->n;
    d->p = p;
    d->model = model;
    for (int i = 0; i < n; i++) y[i] = x[i];
    for (int i = n; i < d->n_total; i++) y[i] = (i - n) % (n + 1) == 0 ? 1.0 : 0.0;
    *t_fail = t0;
    if (restart(d, t0, t1, msg, len)) return 1;
    double t = t0;
    while (t < t1) {
        const int flag = CVode(d->mem, t1, d->y, &t, CV_NORMAL);
        if (flag < 0) {
            *t_fail = t;
            snprintf(msg, (size_t)len, "%s", d->error);
            return 1;
        }
        const int at_root = flag == CV_ROOT_RETURN;
        if (at_root) CVodeGetRootInfo(d->mem, d->found);
        else t = t1;
        /* a root a few ulps before the piece's end leaves nothing to integrate
         * (CVODE would refuse a tout that close to t0) */
        if (t1 - t <= 8.0 * DBL_EPSILON * fmax(fabs(t1), 1.0)) t = t1;
        const int changed = p->after_return(model, t, y, at_root ? d->found : NULL);
        if (changed && t < t1 && p->stop_at_change) break; /* the piece ends at the change */
        if (changed && t < t1 && restart(d, t, t1, msg, len)) {
            *t_fail = t;
            return 1;
        }
    }
    d->t_end = t;
    for (int i = 0; i < n; i++) x[i] = y[i];
    if (phi)
        for (int i = 0; i < n * n; i++) phi[i] = y[n + i];
    return 0;
}

double cvode_driver_piece_end(const CvodeDriver *d) { return d->t_end; }

#endif
