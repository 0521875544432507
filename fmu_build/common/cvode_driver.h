/* Generic CVODE Co-Simulation driver for piecewise-smooth models.
 *
 * A model's step is a sequence of smooth pieces between time events; within a
 * piece the right-hand side depends on a frozen discrete state that changes
 * only at state events (roots). cvode_driver_piece integrates one piece with
 * tstop at its end, locates the roots, lets the model update its discrete
 * state there and restarts the integrator after each change. With
 * 'variational' it integrates the variational equations Phi' = J Phi from
 * Phi = I at the piece's start alongside, giving the piece's flow matrix.
 *
 * SUNDIALS 6.x CVODE (Adams-Moulton, dense Newton) is compiled in with
 * -DFMU_WITH_CVODE; without it cvode_driver_create fails with a message and
 * cvode_driver_available() is 0. */
#ifndef FMU_CVODE_DRIVER_H
#define FMU_CVODE_DRIVER_H

typedef struct {
    int n_states, n_roots;
    int variational;
    double rtol, atol;
    /* dx = f(t, x) in the frozen discrete state */
    void (*rhs)(void *model, double t, const double *x, double *dx);
    /* J = df/dx, row-major n x n (needed with 'variational' and for Newton) */
    void (*jacobian)(void *model, double t, const double *x, double *J);
    void (*roots)(void *model, double t, const double *x, double *g);
    /* after every successful return (found = CVODE's root directions at a
     * root, NULL at the piece's end): returns 1 if the frozen discrete state
     * changed, so the integrator restarts at t */
    int (*after_return)(void *model, double t, const double *x, const int *found);
    /* FMI 3.0 early return: the piece ends at the first return after which after_return
     * reported a change (cvode_driver_piece_end says where) */
    int stop_at_change;
} CvodeProblem;

typedef struct CvodeDriver CvodeDriver;

int cvode_driver_available(void);
CvodeDriver *cvode_driver_create(int n_states, int n_roots, int variational, char *msg, int len);
void cvode_driver_free(CvodeDriver *d);

/* Integrates [t0, t1] from x (n_states values, updated in place). With
 * 'variational', phi (n x n, column-major) receives the piece's flow matrix.
 * Returns 0, or nonzero with CVODE's message in msg and the time reached in
 * *t_fail. */
int cvode_driver_piece(CvodeDriver *d, const CvodeProblem *p, void *model, double t0, double t1, double *x,
                       double *phi, double *t_fail, char *msg, int len);
/* Where the last successful cvode_driver_piece ended: t1, or with the problem's
 * stop_at_change the first discrete change before it. */
double cvode_driver_piece_end(const CvodeDriver *d);

#endif
