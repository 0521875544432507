/* Closed-form Co-Simulation integrator: between stiffness level switches and contact
 * crossings the gear pair is a linear oscillator with constant coefficients
 * and sinusoidal forcing, so each piece is integrated exactly. */
#ifndef SPURGEAR_EXACT_H
#define SPURGEAR_EXACT_H

#include "gear_model.h"

typedef struct {
    double kappa;     /* stiffness acting in the region (0 when separated) */
    double c0;        /* constant forcing: Fm + kappa * region */
    double P, Q;      /* periodic particular solution P sin(theta) + Q cos(theta) */
    double amp;       /* hypot(P, Q), the periodic particular's amplitude */
    double resonance; /* undamped resonance: particular c h cos(theta), else 0 */
    int underdamped;
    double w;         /* damped frequency (underdamped) */
    double mu;        /* sqrt(zeta^2 - kappa) (critically or overdamped, or separated) */
    /* the cell walk's standard cell (exact.c, CELL_SPAN): its length, the flow over it, the
     * constant force's part of the particular solution at its end, the forcing phase's rotation */
    double cell, cell_e11, cell_e12, cell_e21, cell_e22, cell_cx, cell_cv, cell_cos, cell_sin;
} LinearPiece;

/* The flow over one whole stiffness level in one contact region, precomputed
 * per parameter set: y(end) = E (y(start) - p0) + p1 from the level's start
 * offset to its end offset (the offsets the walk's clock lands on), with the
 * particular solution p0, p1 at both ends and the forcing phase at the end;
 * the same operations as the walk's closed-form step over the whole level,
 * so the result is the same to the last bit. */
typedef struct {
    double e11, e12, e21, e22; /* homogeneous flow over the level */
    double p0x, p0v, p1x, p1v; /* particular solution at the level's start and end */
    double start, end;         /* the level's offsets, start[i] T and its end */
    double theta_end, sn_end, cs_end;
} LevelFlow;

typedef struct {
    LinearPiece piece[MESH_LEVELS_MAX][3]; /* [stiffness level][region + 1] */
    LevelFlow level[MESH_LEVELS_MAX][3];   /* [stiffness level][region + 1] */
    /* FMI 3.0 early return (model_do_step_until_event): exact_advance ends the step at the
     * first contact change, with the model's time there */
    int stop_at_crossing;
} ExactSolver;

/* The pieces' coefficients and the whole-level flows for the model's
 * parameters (model_workspace_prepare calls it after any parameter change). */
void exact_setup(ExactSolver *s, const ModelData *m);

/* Rigorous bounds on X and V over the next h of a piece from (x0, v0), given
 * the particular solution (px0, pv0) at the start, the acceleration a0 there
 * and b2 >= |d2X/dt2|, b3 >= |d3X/dt3| over [0, h]: x_lo <= X(t) <= x_hi and
 * v_lo <= V(t) <= v_hi for all t in [0, h]. The tighter of a Taylor bound and
 * (in contact, underdamped, off resonance) the modal bound: the particular
 * solution's range widened by the homogeneous part's amplitude. */
void exact_range_bound(const LinearPiece *L, double zeta, double W, double x0, double v0, double px0, double pv0,
                       double a0, double b2, double b3, double h, double range[4]);

/* The bound the walk uses for a quiet piece: exact_range_bound with the
 * piece's particular solution, acceleration and derivative bounds, for stiffness
 * level 'level' and contact region 'region' from (x0, v0) at 'offset' over h
 * (tests/c/range_bound.c, tests/test_exact_bound.py). */
void exact_piece_range(const ExactSolver *s, const ModelData *m, int level, int region, double offset, double x0,
                       double v0, double h, double range[4]);

/* Advance from the model's time by 'h' (may span many periods). Returns 0 on
 * success, nonzero with a message on failure. */
int exact_advance(const ExactSolver *s, ModelData *m, int64_t n_end, double offset_end, char *msg,
                  int len);

#endif
