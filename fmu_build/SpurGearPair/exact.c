/* Exact piecewise-linear integrator.
 *
 * In a contact region r (+1 drive side, 0 separated, -1 back side) and a
 * stiffness level the equation is
 *     X'' + 2 zeta X' + kappa X = c0 + A sin(theta),  theta = Omega tau + phi,
 * with kappa = k (0 when separated), c0 = Fm + kappa r, A = Fah Omega^2.
 * Its solution from a point y0 over a local time h is
 *     y(h) = E(h) (y0 - yp(0)) + yp(h),   E(h) = exp(M h),
 * for a particular solution yp.
 *
 * Each piece (one region, one stiffness level) is first given to the cell
 * walk (below, "the cell walk"): the closed form from the piece's start,
 * decided cell by cell from the values at the cells' ends, with crossings and
 * turning points landed on a Taylor polynomial after one evaluation near them.
 * What it cannot decide (motion that starts at or comes within 1e-7 of a
 * boundary, cells that halving does not resolve) it leaves, from its last
 * proved point, to the certified sub-steps described next.
 *
 * Certified sub-steps: boundaries X = +-1 and turning points V = 0
 * are approached by "safe steps": a step over which a lower bound of
 * g = sign (X - level) (or of sign V) provably stays positive, so no pair of
 * crossings can hide inside a step. Two lower bounds are used, and the longer
 * of the two certified steps is taken:
 *   - g + g' s - B2 s^2 / 2 with B2 >= |g''| over the piece (robust far away);
 *   - g + g' s - (max(-g'', 0) + B3 c) s^2 / 2, valid on [0, c] because
 *     g''(t) >= g''(0) - B3 t there (B3 >= |g'''|). It uses the true
 *     curvature, so the steps converge cubically onto a crossing instead of
 *     quadratically: about 4 steps per crossing or turning point, not 6.
 *
 * Where V has a strict sign at the start (|V| > TOL_TURN), the step is sized
 * by the turning point alone: V keeps its sign over it, so X is strictly
 * monotone and each boundary is crossed at most once inside, which the sign
 * of X - level at the step's end tells. Such a crossing is located on the
 * closed form (locate_monotone: Halley's step from a parabola's root,
 * safeguarded by the bracket) instead of approached with certified steps.
 * A turning point ahead is located the same way (take_turning): a probe
 * over which the sign of acc is certified (B4 bounds the fourth derivative)
 * holds exactly one zero of V when V changes sign across it. Near turning
 * points (|V| <= TOL_TURN), at rest and for forced minimum steps the
 * certified boundary steps above are used as before.
 *
 * Cost: each step needs the forcing phase's sine and cosine at its end, which
 * are kept and reused at the start of the next step, and one exponential and
 * (in contact) one sine-cosine pair for the homogeneous flow. A whole
 * stiffness level that one certified step covers costs none of these: its
 * flow is precomputed per parameter set (exact_setup, LevelFlow), which saves
 * about a fifth of the instructions with a 64-level profile.
 *
 * exact_range_bound is a rigorous bound on X and V over a piece (Taylor and
 * modal); the walk does not use it: measured on the rectangle (Omega 0.7,
 * 0.9, 1.3) and a 64-level profile, it never certified a whole level that the
 * certified step did not, and cost 2-4 % (fmu_build/README.md, "Cost per
 * period"). It is the bracket a cheaper crossing search would start from;
 * tests/test_exact_bound.py checks it against a dense oracle scan. */
#include "exact.h"

#include <math.h>
#include <stdio.h>

typedef struct {
    double x, v;
} State;

typedef struct {
    double e11, e12, e21, e22;
} Mat2;

/* Sine and cosine of the forcing phase theta at one instant. */
typedef struct {
    double theta, sn, cs;
} Phase;

enum { MAX_BISECTIONS = 200 };

/* Contact within this distance of X = +-1 is contact. */
static const double TOL_CONTACT = 1e-13;
/* |V| below this counts as a turning point for the extremes. */
static const double TOL_TURN = 1e-9;
/* Motion of X below this within a step cannot change its extremes. */
static const double TOL_EXTREME = 1e-15;
/* Largest B2 dt^2 of a Newton step onto a boundary (twice the X error it may leave). */
static const double SNAP_TOL = 1e-16;
/* A located crossing within this distance of X = +-1 is taken there (X set onto the boundary). */
static const double ROOT_TOL = 4.0 * 2.220446049250313e-16;
/* A turning point located to |V| below this (X then within V^2 / (2 |acc|) of its extreme). */
static const double TOL_TURN_FOUND = 1e-11;
/* Distance from the boundary after which a grazing can be counted again. */
static const double GRAZE_REARM = 1e-9;

static void level_flows_setup(ExactSolver *s, const ModelData *m);
static void cells_setup(ExactSolver *s, const ModelData *m);

/* A cell of the cell walk (below) spans this many radians of the piece's fastest rate: V's
 * interpolation error over it is then about 1.45^6 / 46080 = 2e-4 of V's bound. */
static const double CELL_SPAN = 1.45;

void exact_setup(ExactSolver *s, const ModelData *m) {
    const double W = m->Omega, A = m->Fah * W * W, zeta = m->zeta;
    for (int p = 0; p < m->schedule.n; p++) {
        const double k = gear_mesh_stiffness(m, p);
        for (int r = -1; r <= 1; r++) {
            LinearPiece *L = &s->piece[p][r + 1];
            L->kappa = r != 0 ? k : 0.0;
            L->c0 = m->Fm + L->kappa * r;
            const double detune = L->kappa - W * W, damp = 2.0 * zeta * W;
            const double D = detune * detune + damp * damp;
            if (D > 0.0) {
                L->P = A * detune / D;
                L->Q = -A * damp / D;
                L->resonance = 0.0;
            } else {
                L->P = L->Q = 0.0;
                L->resonance = -A / (2.0 * W);
            }
            L->amp = hypot(L->P, L->Q);
            const double mu2 = zeta * zeta - L->kappa;
            L->underdamped = mu2 < 0.0;
            L->w = L->underdamped ? sqrt(-mu2) : 0.0;
            L->mu = L->underdamped ? 0.0 : sqrt(mu2);
        }
    }
    cells_setup(s, m);
    level_flows_setup(s, m);
}

/* Sine and cosine of one argument. In the FMU binaries musl's portm_sincos
 * (portable_math.h): one range reduction for both, and the same bits as its
 * sin and cos, which share the kernels. A build from the shipped sources
 * (without that header) calls the platform's sin and cos. */
static inline void sin_cos(double x, double *sn, double *cs) {
#ifdef PORTABLE_MATH_H
    portm_sincos(x, sn, cs);
#else
    *sn = sin(x);
    *cs = cos(x);
#endif
}

static Phase phase_at(double theta) {
    Phase p = {theta, 0.0, 0.0};
    sin_cos(theta, &p.sn, &p.cs);
    return p;
}

/* The phase at 'theta', reusing the last evaluation when it was at the same
 * instant (the end of the previous step is the start of the next). */
static const Phase *phase_cached(Phase *cache, double theta) {
    if (cache->theta != theta) *cache = phase_at(theta);
    return cache;
}

/* Periodic part of the particular solution at local time h, phase ph. */
static State periodic_particular(const LinearPiece *L, double W, const Phase *ph, double h) {
    State y;
    if (L->resonance == 0.0) {
        y.x = L->P * ph->sn + L->Q * ph->cs;
        y.v = W * (L->P * ph->cs - L->Q * ph->sn);
    } else {
        y.x = L->resonance * h * ph->cs;
        y.v = L->resonance * (ph->cs - W * h * ph->sn);
    }
    return y;
}

/* Particular solution at the start of a piece (local time 0). In free flight
 * the constant force's part starts at rest at 0, so only contact adds to it. */
static State particular_start(const LinearPiece *L, double W, const Phase *ph) {
    State y = periodic_particular(L, W, ph, 0.0);
    if (L->kappa > 0.0) y.x += L->c0 / L->kappa;
    return y;
}

/* The flow of a piece over local time h: the homogeneous flow E = exp(M h) and the
 * constant force's part (cx, cv) of the particular solution at h (in free flight its
 * response from rest, in contact the static deflection c0 / kappa). */
static void piece_flow(const LinearPiece *L, double zeta, double h, Mat2 *E, double *cx, double *cv) {
    if (L->kappa == 0.0) {
        /* free flight, X'' + 2 zeta X' = c0 + ...: one expm1 gives the flow
         * and the constant force's response, phi1 = expm1(z)/z and
         * phi2 = (expm1(z) - z)/z^2 with z = -2 zeta h */
        const double z = -2.0 * zeta * h, em = expm1(z);
        const double f1 = z == 0.0 ? 1.0 : em / z;
        const double f2 = fabs(z) < 1e-2
                              ? 0.5 + z * (1.0 / 6 + z * (1.0 / 24 + z * (1.0 / 120 + z * (1.0 / 720 + z / 5040))))
                              : (em - z) / (z * z);
        *cx = L->c0 * h * h * f2;
        *cv = L->c0 * h * f1;
        *E = (Mat2){1.0, h * f1, 0.0, 1.0 + em};
        return;
    }
    *cx = L->c0 / L->kappa;
    *cv = 0.0;
    if (L->underdamped) {
        const double d = exp(-zeta * h);
        double sn, cs;
        sin_cos(L->w * h, &sn, &cs);
        const double eC = d * cs, eS = d * sn / L->w;
        *E = (Mat2){eC + zeta * eS, eS, -L->kappa * eS, eC - zeta * eS};
    } else {
        /* Critically or overdamped: decay rates slow = kappa / (zeta + mu)
         * (written so, not zeta - mu, to avoid cancellation) and fast =
         * zeta + mu, e1 = exp(-slow h), e2 = exp(-fast h). Only decaying
         * exponentials appear, so no zeta can overflow, and
         *   E = [(fast e1 - slow e2) / d, eS; -kappa eS, (fast e2 - slow e1) / d]
         * with d = 2 mu and eS = (e1 - e2) / d; near critical damping
         * (d h small) eS = e2 h expm1(d h) / (d h) and the diagonal is
         * e1 + slow eS, e1 - fast eS, free of the division by d. */
        const double fast = zeta + L->mu, slow = L->kappa / fast, d = 2.0 * L->mu, z = d * h;
        const double e1 = exp(-slow * h), e2 = exp(-fast * h);
        double eS, e11, e22;
        if (z < 1.0) {
            eS = e2 * h * (z == 0.0 ? 1.0 : expm1(z) / z);
            e11 = e1 + slow * eS;
            e22 = e1 - fast * eS;
        } else {
            eS = (e1 - e2) / d;
            e11 = (fast * e1 - slow * e2) / d;
            e22 = (fast * e2 - slow * e1) / d;
        }
        *E = (Mat2){e11, eS, -L->kappa * eS, e22};
    }
}

/* y(h) = E (y0 - p0) + p1 for a flow E and particular solutions p0, p1 at the start and the end. */
static inline State flow_apply(const Mat2 *E, State y0, State p0, State p1) {
    const double hx = y0.x - p0.x, hv = y0.v - p0.v;
    const State y = {E->e11 * hx + E->e12 * hv + p1.x, E->e21 * hx + E->e22 * hv + p1.v};
    return y;
}

/* The product A B of two flow matrices (the flow over B's time, then over A's). */
static inline Mat2 mat2_mul(const Mat2 *A, const Mat2 *B) {
    return (Mat2){A->e11 * B->e11 + A->e12 * B->e21, A->e11 * B->e12 + A->e12 * B->e22,
                  A->e21 * B->e11 + A->e22 * B->e21, A->e21 * B->e12 + A->e22 * B->e22};
}

/* The phase theta advanced by an angle with cosine c and sine s (the angle-addition formulas). */
static inline Phase phase_rotated(const Phase *ph, double theta, double c, double s) {
    const Phase r = {theta, ph->sn * c + ph->cs * s, ph->cs * c - ph->sn * s};
    return r;
}

/* State after local time h from y0 (p0 = particular at the start); 'end' is
 * the phase at the end, which the caller keeps for the next step. */
static State advance_state(const LinearPiece *L, const ModelData *m, State y0, State p0, const Phase *end,
                           double h, Mat2 *E) {
    State p1 = periodic_particular(L, m->Omega, end, h);
    double cx, cv;
    piece_flow(L, m->zeta, h, E, &cx, &cv);
    p1.x += cx;
    p1.v += cv;
    return flow_apply(E, y0, p0, p1);
}

/* Each piece's standard cell (exact.h, LinearPiece): its length spans CELL_SPAN of the
 * fastest rate of the piece's solutions, the forcing and the flow's eigenvalues (modulus
 * sqrt(kappa) when underdamped, zeta + mu otherwise). */
static void cells_setup(ExactSolver *s, const ModelData *m) {
    const double W = m->Omega;
    for (int p = 0; p < m->schedule.n; p++)
        for (int r = 0; r < 3; r++) {
            LinearPiece *L = &s->piece[p][r];
            const double flow_rate = L->underdamped ? sqrt(L->kappa) : m->zeta + L->mu;
            L->cell = CELL_SPAN / (W > flow_rate ? W : flow_rate);
            Mat2 E;
            piece_flow(L, m->zeta, L->cell, &E, &L->cell_cx, &L->cell_cv);
            L->cell_e11 = E.e11, L->cell_e12 = E.e12, L->cell_e21 = E.e21, L->cell_e22 = E.e22;
            sin_cos(W * L->cell, &L->cell_sin, &L->cell_cos);
        }
}

/* The whole-level flows (exact.h, LevelFlow): E and the particular solution
 * at both ends as the walk's closed-form step over the whole level computes
 * them (phase at the end W (start + h) + phi, h = end - start), so a whole
 * level costs two matrix-vector operations and its result is the walk's to
 * the last bit. The offsets are computed as the clock computes them (mesh.c),
 * so the walk recognises a whole level by equality. */
static void level_flows_setup(ExactSolver *s, const ModelData *m) {
    const double T = gear_period(m), W = m->Omega;
    for (int p = 0; p < m->schedule.n; p++) {
        const double start = p == 0 ? 0.0 : m->schedule.start[p] * T;
        const double end = mesh_level_end(&m->schedule, T, p), h = end - start;
        const Phase ph0 = phase_at(W * start + m->phi_reduced), ph1 = phase_at(W * (start + h) + m->phi_reduced);
        for (int r = 0; r < 3; r++) {
            const LinearPiece *L = &s->piece[p][r];
            Mat2 E;
            const State p0 = particular_start(L, W, &ph0);
            /* from y0 = p0 the homogeneous part vanishes: the result is p1 itself */
            const State p1 = advance_state(L, m, p0, p0, &ph1, h, &E);
            s->level[p][r] = (LevelFlow){E.e11, E.e12, E.e21, E.e22, p0.x, p0.v, p1.x, p1.v, start, end,
                                         ph1.theta, ph1.sn, ph1.cs};
        }
    }
}

void exact_range_bound(const LinearPiece *L, double zeta, double W, double x0, double v0, double px0, double pv0,
                       double a0, double b2, double b3, double h, double range[4]) {
    /* Taylor: with |X''| <= b2, x0 + v0 t - b2 t^2 / 2 <= X(t) <= x0 + v0 t + b2 t^2 / 2; the upper
     * parabola is convex and the lower concave, so their extremes over [0, h] lie at the ends (V alike
     * with a0 and b3) */
    const double sx = 0.5 * b2 * h * h, sv = 0.5 * b3 * h * h;
    /* rounding of these few operations and of a0, relative to the size of their terms */
    const double ex = 1e-14 * (fabs(x0) + fabs(v0) * h + sx) + 1e-300;
    const double ev = 1e-14 * (fabs(v0) + fabs(a0) * h + sv) + 1e-12 * b2 * h + 1e-300;
    const double xl_end = x0 + v0 * h - sx, xh_end = x0 + v0 * h + sx;
    const double vl_end = v0 + a0 * h - sv, vh_end = v0 + a0 * h + sv;
    double xl = (xl_end < x0 ? xl_end : x0) - ex, xh = (xh_end > x0 ? xh_end : x0) + ex;
    double vl = (vl_end < v0 ? vl_end : v0) - ev, vh = (vh_end > v0 ? vh_end : v0) + ev;
    if (L->kappa > 0.0 && L->underdamped && L->resonance == 0.0) {
        /* modal: X = c0 / kappa + P sin(theta) + Q cos(theta) + exp(-zeta t) (a cos(w t) + b sin(w t)),
         * and exp(-zeta t) (a cos + b sin) has modulus <= sqrt(a^2 + b^2): for X's homogeneous part
         * (a, b) = (hx, (hv + zeta hx) / w), for its derivative (V's) (hv, -(kappa hx + zeta hv) / w).
         * The margins cover rounding in the particular solution at the start and in hx, hv; an
         * overflow gives an infinite, still valid, bound. */
        const double w = L->w, hx = x0 - px0, hv = v0 - pv0;
        const double err = 1e-13 * (fabs(x0) + fabs(px0) + (fabs(v0) + fabs(pv0)) / w);
        const double bx = (hv + zeta * hx) / w, bv = (L->kappa * hx + zeta * hv) / w;
        const double rx = sqrt(hx * hx + bx * bx) + err;
        const double rv = sqrt(hv * hv + bv * bv) + err * (w + zeta + L->kappa / w);
        const double cx = L->c0 / L->kappa;
        const double mx = (rx + L->amp) * (1.0 + 1e-12) + 1e-15 * fabs(cx) + 1e-300;
        const double mv = (rv + W * L->amp) * (1.0 + 1e-12) + 1e-300;
        if (cx - mx > xl) xl = cx - mx;
        if (cx + mx < xh) xh = cx + mx;
        if (-mv > vl) vl = -mv;
        if (mv < vh) vh = mv;
    }
    range[0] = xl;
    range[1] = xh;
    range[2] = vl;
    range[3] = vh;
}

static State apply_generator(const LinearPiece *L, double zeta, State y) {
    const State r = {y.v, -L->kappa * y.x - 2.0 * zeta * y.v};
    return r;
}

/* Bounds b[n] on |d^n X / dt^n|, n = n_min .. n_max (n_min >= 2), over [0, H] from the current
 * point; yh0 is the homogeneous part (state minus particular). Each
 * derivative of the homogeneous part is itself a homogeneous solution, whose
 * magnitude is at most |x0| + |zeta x0 + v0| min(t, 1/w) (underdamped) or
 * min(t, 1/(2 mu)) (overdamped). */
static void derivative_bounds(const LinearPiece *L, const ModelData *m, State yh0, double H, double *b, int n_min,
                              int n_max) {
    const double zeta = m->zeta, W = m->Omega;
    double smax = H;
    if (L->underdamped && 1.0 / L->w < smax) smax = 1.0 / L->w;
    /* Heavy damping over the piece (2 zeta H > 1; lighter damping keeps the
     * plain bounds, and with them its results to the last bit):
     * - overdamped, exp(-zeta t) sinh(mu t) / mu <= min(t, 1 / (2 mu));
     * - free flight, measured from the terminal-velocity line X = c0 t / (2 zeta),
     *   whose derivatives of order >= 2 vanish; the rest is homogeneous and
     *   decays, so the constant force adds no curvature of its own.
     * Without them heavy damping forces steps of order 1 / zeta. */
    const int heavy = 2.0 * zeta * H > 1.0;
    if (heavy && !L->underdamped && L->mu > 0.0 && 0.5 / L->mu < smax) smax = 0.5 / L->mu;
    const int terminal = heavy && L->kappa == 0.0;
    if (terminal) yh0.v -= L->c0 / (2.0 * zeta);
    State z = apply_generator(L, zeta, yh0);
    double Wn = W, decay = 1.0; /* W^n, (2 zeta)^(n-2) */
    for (int n = 2; n <= n_max; n++) {
        z = apply_generator(L, zeta, z);
        Wn *= W;
        if (n < n_min) {
            decay *= 2.0 * zeta;
            continue;
        }
        double hn = fabs(z.x) + smax * fabs(zeta * z.x + z.v);
        if (L->resonance == 0.0)
            hn += Wn * L->amp;
        else /* n-th derivative of h cos(theta): at most n W^(n-1) + W^n h */
            hn += fabs(L->resonance) * (n * Wn / W + Wn * H);
        if (L->kappa == 0.0 && !terminal) /* undamped: the constant force's response c0 t^2 / 2 */
            hn += fabs(L->c0) * decay;
        decay *= 2.0 * zeta;
        /* a relative margin covers rounding in the bound itself */
        b[n] = hn * (1.0 + 1e-10) + 1e-300;
    }
}

/* Largest s such that g + gd s - B s^2 / 2 stays positive on [0, s) (B > 0). */
static double safe_step(double g, double gd, double B) {
    if (g <= 0.0) g = 0.0;
    const double disc = sqrt(gd * gd + 2.0 * B * g);
    if (gd >= 0.0) return (gd + disc) / B;
    return disc - gd > 0.0 ? 2.0 * g / (disc - gd) : 0.0;
}

/* A step in (0, cap] over which g stays positive, given g, g', g'' at the
 * start, B2 >= |g''| and B3 >= |g'''| up to 'cap' (see the header comment).
 * 'margin' covers rounding in gdd. */
static double certified_step(double g, double gd, double gdd, double B2, double B3, double cap, double margin) {
    /* most boundaries are far: the whole of 'cap' is safe, no roots needed */
    if (g + (gd < 0.0 ? gd : 0.0) * cap - 0.5 * B2 * cap * cap > 0.0) return cap;
    const double far = safe_step(g, gd, B2);
    const double curv = (gdd < 0.0 ? -gdd : 0.0) + margin;
    double c = safe_step(g, gd, curv); /* root of the local parabola */
    if (c > cap) c = cap;
    double near = safe_step(g, gd, curv + B3 * c);
    if (near > c) near = c;
    const double best = far > near ? far : near;
    return best < cap ? best : cap;
}




/* Earliest h in (0, h_hi] where sign (X(h) - level) reaches 0, given it is >= 0 at 0 and < 0 at h_hi. */
static double locate_crossing(const LinearPiece *L, const ModelData *m, double o, State y0, State p0,
                              const MeshBoundary *bd, double h_hi) {
    double lo = 0.0, hi = h_hi;
    Mat2 E;
    for (int i = 0; i < MAX_BISECTIONS && hi - lo > 0.0; i++) {
        const double mid = 0.5 * (lo + hi);
        if (mid <= lo || mid >= hi) break;
        const Phase end = phase_at(m->Omega * (o + mid) + m->phi_reduced);
        const State y = advance_state(L, m, y0, p0, &end, mid, &E);
        if (bd->sign * (y.x - bd->level) >= 0.0)
            lo = mid;
        else
            hi = mid;
    }
    return hi;
}

/* The walk through one doStep: the state, its tangent vector, and what
 * carries over from one sub-step to the next. */
typedef struct {
    const ExactSolver *s;
    ModelData *m;
    double T, W, A, zeta, min_step;
    State y;
    double tx, tv, log_growth;
    int armed[2]; /* a grazing of level +1 / -1 may be counted */
    Phase cache;  /* forcing phase at the last sub-step's end */
    int entered;  /* a contact change happened (every crossing path goes through enter_region) */
} Walk;

/* The current point of a piece: its linear system, what is left of the piece,
 * the particular solution and acceleration there, the region's boundaries and
 * the derivative bounds over the rest of the piece. */
typedef struct {
    const LinearPiece *L;
    double o, H;
    const Phase *ph;
    State p0;
    double acc;
    MeshBoundary bd[2];
    int nb;
    double bnd[5];
} Point;

static int *armed_flag(Walk *w, const MeshBoundary *b) { return &w->armed[b->level > 0 ? 0 : 1]; }

static void point_at(Walk *w, double o, double o_stop, Point *p) {
    const ModelData *m = w->m;
    p->L = &w->s->piece[m->level][m->contact + 1];
    p->o = o;
    p->H = o_stop - o;
    p->ph = phase_cached(&w->cache, w->W * o + m->phi_reduced);
    p->p0 = particular_start(p->L, w->W, p->ph);
    p->acc = p->L->c0 + w->A * p->ph->sn - p->L->kappa * w->y.x - 2.0 * w->zeta * w->y.v;
    p->nb = mesh_region_boundaries(m->contact, 1.0, p->bd);
    derivative_bounds(p->L, m, (State){w->y.x - p->p0.x, w->y.v - p->p0.v}, p->H, p->bnd, 2, 4);
}

void exact_piece_range(const ExactSolver *s, const ModelData *m, int level, int region, double offset, double x0,
                       double v0, double h, double range[4]) {
    const LinearPiece *L = &s->piece[level][region + 1];
    const double W = m->Omega, A = m->Fah * W * W;
    const Phase ph = phase_at(W * offset + m->phi_reduced);
    const State p0 = particular_start(L, W, &ph);
    const double acc = L->c0 + A * ph.sn - L->kappa * x0 - 2.0 * m->zeta * v0;
    double bnd[5];
    derivative_bounds(L, m, (State){x0 - p0.x, v0 - p0.v}, h, bnd, 2, 4);
    exact_range_bound(L, m->zeta, W, x0, v0, p0.x, p0.v, acc, bnd[2], bnd[3], h, range);
}

/* A point of a piece's closed form: local time, state, flow and forcing phase there. */
typedef struct {
    double t;
    State y;
    Mat2 E;
    Phase ph;
} Sample;

/* The acceleration X'' at a sample of a piece. */
static double acceleration(const Walk *w, const LinearPiece *L, const Sample *s) {
    return L->c0 + w->A * s->ph.sn - L->kappa * s->y.x - 2.0 * w->zeta * s->y.v;
}

/* Halley's step for a root of f from t, given f, f', f'' there (cubic
 * convergence: the root searches need two or three evaluations instead of
 * Newton's three or four); NaN, which sends the caller to its bracket, where
 * the step is undefined or points the wrong way (f' >= 0 for the decreasing
 * functions searched here). */
static double halley(double t, double f, double fd, double fdd) {
    const double den = 2.0 * fd * fd - f * fdd;
    return fd < 0.0 && den > 0.0 ? t - 2.0 * f * fd / den : NAN;
}

/* The crossing of boundary bd within a step over which X is strictly
 * monotone (step_size, *monotone), so g = sign (X - level) has exactly one
 * root in (0, h_hi): g(0) > 0 > g(h_hi). Safeguarded Newton on the closed form
 * (g' = sign V comes with every evaluation) from a parabola's root, inside the bracket [lo, hi] with g(lo) > 0 > g(hi), regula falsi or
 * bisection when a Newton step leaves it. Returns the first sample with
 * |g| <= ROOT_TOL; or, when the bracket collapses first (a root within
 * rounding), the bracket's end with g < 0; or t = 0 if no sample was taken. */
static Sample locate_monotone(const Walk *w, const Point *p, const MeshBoundary *bd, double g0, double h_hi,
                              double g_hi) {
    const ModelData *m = w->m;
    Sample s = {0.0, w->y, {1.0, 0.0, 0.0, 1.0}, *p->ph}, best = s;
    /* first guess: the root of the parabola with g and g' at the start and g at the end (its error
     * is third order in the step), else the secant */
    const double d0 = bd->sign * w->y.v, c = (g_hi - g0 - d0 * h_hi) / (h_hi * h_hi);
    const double disc = d0 * d0 - 4.0 * c * g0;
    double lo = 0.0, g_lo = g0, hi = h_hi;
    double t = disc >= 0.0 && d0 < 0.0 ? 2.0 * g0 / (sqrt(disc) - d0) : h_hi * (g0 / (g0 - g_hi));
    for (int i = 0; i < MAX_BISECTIONS; i++) {
        if (!(t > lo && t < hi)) t = lo + (hi - lo) * (g_lo / (g_lo - g_hi));
        if (!(t > lo && t < hi)) t = 0.5 * (lo + hi);
        if (!(t > lo && t < hi)) break;
        s.t = t;
        s.ph = phase_at(w->W * (p->o + t) + m->phi_reduced);
        s.y = advance_state(p->L, m, w->y, p->p0, &s.ph, t, &s.E);
        const double g = bd->sign * (s.y.x - bd->level), gd = bd->sign * s.y.v;
        if (fabs(g) <= ROOT_TOL) return s;
        if (g > 0.0) {
            lo = t;
            g_lo = g;
        } else {
            hi = t;
            g_hi = g;
            best = s;
        }
        t = halley(t, g, gd, bd->sign * acceleration(w, p->L, &s));
    }
    return best;
}

/* Applies one sub-step's flow matrix to the tangent vector and the step Jacobian. */
static void apply_flow(Walk *w, const Mat2 *E) {
    const double x = E->e11 * w->tx + E->e12 * w->tv, v = E->e21 * w->tx + E->e22 * w->tv;
    w->tx = x;
    w->tv = v;
    gear_step_jacobian_apply(w->m, E->e11, E->e12, E->e21, E->e22);
}

/* Crossing search at the current point: the index of the boundary the
 * motion crosses now (within one certain Newton step or at the boundary
 * itself), or -1. Counts grazings (touching a boundary without crossing). */
static int search_crossing(Walk *w, const Point *p) {
    for (int j = 0; j < p->nb; j++) {
        const MeshBoundary *b = &p->bd[j];
        const double g = b->sign * (w->y.x - b->level), gd = b->sign * w->y.v, gdd = b->sign * p->acc;
        int *arm = armed_flag(w, b);
        if (g > GRAZE_REARM) *arm = 1;
        /* Close to a transversal crossing, one Newton step lands on it: with
         * g' < 0 and g'^2 > 2 B2 g, g stays decreasing until it has crossed,
         * so the crossing is certain and the first one, and the step
         * dt = g / -g' misses it by at most B2 dt^2 / 2 <= SNAP_TOL / 2 in X.
         * Without this the safe steps would creep on, below the minimum step. */
        const double B2 = p->bnd[2];
        const int newton = g > 0.0 && gd < 0.0 && g <= -gd * p->H && gd * gd > 2.0 * B2 * g &&
                           B2 * g * g <= SNAP_TOL * gd * gd;
        if (newton) return j;
        if (g > TOL_CONTACT) continue;
        /* at the boundary: it is a crossing if the local parabola leaves the region */
        if (gd < 0.0 ? (gdd <= 0.0 || gd * gd > 2.0 * gdd * g) : gdd < 0.0 && gd == 0.0) return j;
        if (*arm) {
            w->m->n_grazing++;
            *arm = 0;
        }
    }
    return -1;
}

/* On the crossed boundary at offset o: the region beyond entered, and X put
 * onto the boundary if 'snap' (after a Newton step onto it). A located
 * crossing keeps its exact state instead, within ROOT_TOL of the boundary:
 * moving it there would be an error of that size that changes non-smoothly
 * with the start (finite differences of the flow see it, tests/test_shooting.py). */
static void enter_region(Walk *w, const MeshBoundary *b, double o, int snap) {
    if (snap) w->y.x = b->level;
    gear_note_contact_change(w->m, b->target_region, o);
    *armed_flag(w, b) = 0;
    w->entered = 1;
}

/* Moves onto the crossed boundary (one Newton step, or none at it) and
 * enters the region beyond; returns the new offset. */
static double take_crossing(Walk *w, const Point *p, const MeshBoundary *b) {
    const double g = b->sign * (w->y.x - b->level), gd = b->sign * w->y.v;
    double o = p->o, dt = gd < 0.0 && g > 0.0 ? g / -gd : 0.0;
    if (dt > p->H) dt = p->H;
    if (dt > 0.0) {
        Mat2 E;
        const Phase *end = phase_cached(&w->cache, w->W * (o + dt) + w->m->phi_reduced);
        w->y = advance_state(p->L, w->m, w->y, p->p0, end, dt, &E);
        apply_flow(w, &E);
        o += dt;
    }
    enter_region(w, b, o, 1);
    return o;
}

/* Step sizing: the longest step over which no turning point is passed
 * (where X moves at all) and, unless X is certified strictly monotone over
 * the step, no boundary can be crossed; at least the minimum step.
 *
 * *monotone = 1 when V keeps a strict sign over the whole step (|V| above
 * TOL_TURN at the start and the turning-point step certified, not forced):
 * then X is strictly monotone, so each boundary is crossed at most once
 * within the step and the sign of X - level at the step's end tells whether
 * it is; the walk then locates that crossing on the closed form
 * (locate_monotone) instead of creeping onto it with certified steps. */
static double step_size(const Walk *w, const Point *p, int *monotone) {
    const LinearPiece *L = p->L;
    const State y = w->y;
    const double acc = p->acc, *bnd = p->bnd;
    const double jerk = w->A * w->W * p->ph->cs - L->kappa * y.v - 2.0 * w->zeta * acc;
    /* rounding in acc and jerk, relative to the size of their terms */
    const double margin2 = 1e-12 * bnd[2], margin3 = 1e-12 * bnd[3];
    double step = p->H;
    *monotone = 0;
    /* turning points, so that the extremes over a step are exact; moot
     * where X cannot move by TOL_EXTREME over the step (e.g. at rest,
     * where no step away from V = 0 could be certified) */
    if (fabs(y.v) > TOL_TURN && fabs(y.v) * step + 0.5 * bnd[2] * step * step > TOL_EXTREME) {
        const double vsign = y.v > 0.0 ? 1.0 : -1.0;
        step = certified_step(vsign * y.v, vsign * acc, vsign * jerk, bnd[3], bnd[4], step, margin3);
        *monotone = step >= w->min_step;
    }
    if (!*monotone) {
        step = p->H;
        for (int j = 0; j < p->nb; j++) {
            const double sg = p->bd[j].sign;
            step = certified_step(sg * (y.x - p->bd[j].level), sg * y.v, sg * acc, bnd[2], bnd[3], step, margin2);
        }
        if (fabs(y.v) * step + 0.5 * bnd[2] * step * step > TOL_EXTREME) {
            const double vsign = fabs(y.v) > TOL_TURN ? (y.v > 0.0 ? 1.0 : -1.0) : (acc >= 0.0 ? 1.0 : -1.0);
            const double gv = vsign * y.v > 0.0 ? vsign * y.v : 0.0;
            step = certified_step(gv, vsign * acc, vsign * jerk, bnd[3], bnd[4], step, margin3);
        }
    }
    if (step < w->min_step) step = fmin(w->min_step, p->H);
    return step;
}

/* The end of a step to yn with flow E: the tangent, the step Jacobian, the
 * extremes (at the step's end: a step never passes a turning point). */
static inline void note_extreme(ModelData *m, double x) {
    if (x < m->x_min) m->x_min = x;
    if (x > m->x_max) m->x_max = x;
}

static inline void finish_step(Walk *w, State yn, const Mat2 *E) {
    apply_flow(w, E);
    w->y = yn;
    note_extreme(w->m, yn.x);
    const double norm2 = w->tx * w->tx + w->tv * w->tv;
    if (norm2 > 1e200 || norm2 < 1e-200) {
        const double norm = sqrt(norm2);
        w->log_growth += log(norm);
        w->tx /= norm;
        w->tv /= norm;
    }
}

/* The precomputed flow of the current piece if the piece is a whole level
 * (from the level's start, where the piece began, to its end, longer than the
 * minimum step), else NULL. */
static const LevelFlow *whole_level(const Walk *w, const Point *p, double o_begin, double o_stop) {
    if (p->o != o_begin) return NULL;
    const LevelFlow *F = &w->s->level[w->m->level][w->m->contact + 1];
    return p->o == F->start && o_stop == F->end && p->H > w->min_step ? F : NULL;
}

/* The state at a whole level's end by its precomputed flow. */
static State level_end_state(const Walk *w, const LevelFlow *F) {
    const double hx = w->y.x - F->p0x, hv = w->y.v - F->p0v;
    const State yn = {F->e11 * hx + F->e12 * hv + F->p1x, F->e21 * hx + F->e22 * hv + F->p1v};
    return yn;
}

/* A whole level in one step (certified: no crossing, no turning point inside)
 * by its precomputed flow, bit-identical to take_step over it; returns the
 * level's end. */
static double take_level(Walk *w, const LevelFlow *F) {
    const Mat2 E = {F->e11, F->e12, F->e21, F->e22};
    const double hx = w->y.x - F->p0x, hv = w->y.v - F->p0v;
    const State yn = {E.e11 * hx + E.e12 * hv + F->p1x, E.e21 * hx + E.e22 * hv + F->p1v};
    w->cache = (Phase){F->theta_end, F->sn_end, F->cs_end};
    finish_step(w, yn, &E);
    return F->end;
}

/* Stepping: advances by 'step' (shortened onto a boundary that a forced
 * minimum step jumped, or to the crossing of a monotone step), updates the
 * tangent, extremes and Jacobian; returns the new offset. */
static double take_step(Walk *w, const Point *p, double step, double o_stop, int monotone) {
    ModelData *m = w->m;
    const double o = p->o;
    Mat2 E;
    const Phase *end = phase_cached(&w->cache, w->W * (o + step) + m->phi_reduced);
    State yn = advance_state(p->L, m, w->y, p->p0, end, step, &E);
    for (int j = 0; j < p->nb; j++) {
        const MeshBoundary *b = &p->bd[j];
        const double g_end = b->sign * (yn.x - b->level);
        if (monotone && g_end < 0.0) {
            const Sample c = locate_monotone(w, p, b, b->sign * (w->y.x - b->level), step, g_end);
            if (c.t > 0.0) {
                w->cache = c.ph;
                finish_step(w, c.y, &c.E);
                enter_region(w, b, o + c.t, 0);
                return o + c.t;
            }
            /* no point found short of the crossing (it lies within rounding of the start):
             * the bisection below ends the step on it */
        }
        if (g_end < -TOL_CONTACT) {
            /* only a forced minimum step can jump a boundary: find where */
            step = locate_crossing(p->L, m, o, w->y, p->p0, b, step);
            end = phase_cached(&w->cache, w->W * (o + step) + m->phi_reduced);
            yn = advance_state(p->L, m, w->y, p->p0, end, step, &E);
        }
    }
    finish_step(w, yn, &E);
    return (o_stop - (o + step) <= 4.0 * 2.220446049250313e-16 * w->T) ? o_stop : o + step;
}

/* A turning point ahead, located instead of crept onto. From a point where V
 * has a strict sign and decelerates (sign V acc < 0), the parabola puts the
 * turning point at |V / acc|; probe 1.5 times that (at most the rest of the
 * piece). Where acc keeps its sign over the probe, certified by
 * |acc(t) - acc(0) - jerk t| <= B4 t^2 / 2, V is strictly monotone there, so
 * a sign change of V at the probe's end means exactly one turning point
 * inside, and X is strictly monotone up to it: safeguarded Newton on V (V' =
 * acc) finds it to |V| <= TOL_TURN_FOUND, and a boundary crossed before it is
 * located as in a monotone step. Returns the new offset, or a negative value
 * when the probe proves nothing (the caller takes the certified step). */
static double take_turning(Walk *w, const Point *p, double o_stop) {
    const ModelData *m = w->m;
    const State y0 = w->y;
    const double vs = y0.v > 0.0 ? 1.0 : -1.0, a0 = vs * p->acc;
    if (!(a0 < 0.0)) return -1.0;
    const double jerk = vs * (w->A * w->W * p->ph->cs - p->L->kappa * y0.v - 2.0 * w->zeta * p->acc);
    double h = 1.5 * (vs * y0.v) / -a0;
    if (h > p->H) h = p->H;
    /* the margin covers rounding in acc and the jerk, relative to their bounds */
    if (!(a0 + (jerk > 0.0 ? jerk : 0.0) * h + 0.5 * p->bnd[4] * h * h + 1e-12 * (p->bnd[2] + p->bnd[3] * h) < 0.0))
        return -1.0;
    Sample s = {h, y0, {1.0, 0.0, 0.0, 1.0}, *p->ph};
    s.ph = phase_at(w->W * (p->o + h) + m->phi_reduced);
    s.y = advance_state(p->L, m, y0, p->p0, &s.ph, h, &s.E);
    double f_hi = vs * s.y.v;
    if (!(f_hi < 0.0)) return -1.0;
    /* f = sign V: f(0) > 0 > f(h), f' = sign acc < 0 on [0, h] */
    double lo = 0.0, f_lo = vs * y0.v, hi = h, t = halley(0.0, f_lo, a0, jerk);
    Sample best = s;
    for (int i = 0; i < MAX_BISECTIONS; i++) {
        if (!(t > lo && t < hi)) t = lo + (hi - lo) * (f_lo / (f_lo - f_hi));
        if (!(t > lo && t < hi)) t = 0.5 * (lo + hi);
        if (!(t > lo && t < hi)) break;
        s.t = t;
        s.ph = phase_at(w->W * (p->o + t) + m->phi_reduced);
        s.y = advance_state(p->L, m, y0, p->p0, &s.ph, t, &s.E);
        const double f = vs * s.y.v;
        best = s;
        if (fabs(f) <= TOL_TURN_FOUND) break;
        const double acc = acceleration(w, p->L, &s);
        const double fd = vs * acc, fdd = vs * (w->A * w->W * s.ph.cs - p->L->kappa * s.y.v - 2.0 * w->zeta * acc);
        if (f > 0.0) {
            lo = t;
            f_lo = f;
        } else {
            hi = t;
            f_hi = f;
        }
        t = halley(t, f, fd, fdd);
    }
    /* X is strictly monotone on [0, best.t]: a boundary beyond it was crossed once, before */
    for (int j = 0; j < p->nb; j++) {
        const MeshBoundary *b = &p->bd[j];
        const double g_end = b->sign * (best.y.x - b->level);
        if (g_end < 0.0) {
            const Sample c = locate_monotone(w, p, b, b->sign * (y0.x - b->level), best.t, g_end);
            if (!(c.t > 0.0)) return -1.0;
            w->cache = c.ph;
            finish_step(w, c.y, &c.E);
            enter_region(w, b, p->o + c.t, 0);
            return p->o + c.t;
        }
    }
    w->cache = best.ph;
    finish_step(w, best.y, &best.E);
    return (o_stop - (p->o + best.t) <= 4.0 * 2.220446049250313e-16 * w->T) ? o_stop : p->o + best.t;
}

/* Whether the state yn at the end of a monotone step lies beyond a boundary of the piece. */
static int beyond_boundary(const Point *p, State yn) {
    for (int j = 0; j < p->nb; j++)
        if (p->bd[j].sign * (yn.x - p->bd[j].level) < 0.0) return 1;
    return 0;
}

/* ------------------------------------------------------------------ the cell walk
 *
 * The fast path through a piece (one contact region, one stiffness level): the
 * piece's closed form from its start, evaluated at the ends of cells that tile
 * it. A cell is decided from the values at its two ends alone. The quintic
 * Hermite interpolant of f from f, f', f'' at both ends differs from f by at
 * most max |f^(6)| h^6 / 46080 over a cell of length h, and a polynomial lies
 * between the least and the largest of its Bernstein coefficients, so
 * coefficients all beyond that error on one side prove the sign of f over the
 * whole cell (cell_sign). With f = V that proves X monotone (each boundary
 * crossed at most once, which the sign at the cell's end tells); with f = acc
 * it proves V monotone (at most one turning point, which the signs of V at the
 * ends tell). A cell proved neither way is halved. Roots (crossings, turning
 * points) are guessed on the interpolant, evaluated once in closed form there
 * and finished on the Taylor polynomial at that point (cell_land), whose
 * remainder is below the state's rounding over the short distance left.
 *
 * What the cell walk does not decide it leaves to the certified sub-steps
 * above, from its last proved point: motion that starts at a boundary or
 * comes within CELL_NEAR of one (grazing, sticking), cells that halving does
 * not resolve, and landings that do not converge. */

/* A turning point or start within this distance of a boundary goes to the certified sub-steps. */
static const double CELL_NEAR = 1e-7;
/* Cells are halved down to 2^-CELL_HALVINGS of the standard cell; a cell that needs a shorter one
 * sends the rest of the piece to the certified sub-steps (a bound from the piece's start can stay
 * far above a motion that decays, as under heavy damping). */
enum { CELL_HALVINGS = 6 };

/* The closed form at local time t of the piece: state, its derivatives, flow from the piece's start, phase. */
typedef struct {
    double t;
    State y;
    double acc, jerk, snap, crackle; /* X'' .. X^(5) */
    Mat2 E;
    Phase ph;
} Node;

/* A piece the cell walk traverses: its system, start, particular solution there and the bounds
 * b[n] >= |X^(n)|, n = 6 .. 8, over all of it (derivative_bounds). */
typedef struct {
    const LinearPiece *L;
    const LevelFlow *F; /* the whole level's precomputed flow when the piece is one, else NULL */
    double o, H;
    State y0, p0;
    MeshBoundary bd[2];
    int nb;
    double b[9];
} CellPiece;

static void node_derivatives(const Walk *w, const LinearPiece *L, Node *n) {
    const double z2 = 2.0 * w->zeta, W = w->W, AW2 = w->A * W * W;
    n->acc = L->c0 + w->A * n->ph.sn - L->kappa * n->y.x - z2 * n->y.v;
    n->jerk = w->A * W * n->ph.cs - L->kappa * n->y.v - z2 * n->acc;
    n->snap = -AW2 * n->ph.sn - L->kappa * n->acc - z2 * n->jerk;
    n->crackle = NAN; /* node_crackle, where a landing needs it */
}

/* X^(5) at a node, for the Taylor polynomial of a landing. */
static void node_crackle(const Walk *w, const LinearPiece *L, Node *n) {
    n->crackle = -w->A * w->W * w->W * w->W * n->ph.cs - L->kappa * n->jerk - 2.0 * w->zeta * n->snap;
}

/* The node at the end of a piece that is a whole level, by the level's precomputed flow. */
static void node_level_end(const Walk *w, const CellPiece *c, Node *n) {
    const LevelFlow *F = c->F;
    n->t = c->H;
    n->E = (Mat2){F->e11, F->e12, F->e21, F->e22};
    n->ph = (Phase){F->theta_end, F->sn_end, F->cs_end};
    n->y = flow_apply(&n->E, c->y0, (State){F->p0x, F->p0v}, (State){F->p1x, F->p1v});
    node_derivatives(w, c->L, n);
}

/* The node at local time ref->t + d from the node ref by the flow over d and the phase rotated by
 * Omega d (ref->E composed with the flow): the two pairs of sine and cosine have arguments of at
 * most about a cell's span, for which musl needs no costly argument reduction; over a standard
 * cell (d = L->cell) both are precomputed (cells_setup). */
static void node_from(const Walk *w, const CellPiece *c, const Node *ref, double d, Node *n) {
    const LinearPiece *L = c->L;
    Mat2 F;
    double cx, cv, rs, rc;
    if (d == L->cell) {
        F = (Mat2){L->cell_e11, L->cell_e12, L->cell_e21, L->cell_e22};
        cx = L->cell_cx, cv = L->cell_cv, rs = L->cell_sin, rc = L->cell_cos;
    } else {
        piece_flow(L, w->zeta, d, &F, &cx, &cv);
        sin_cos(w->W * d, &rs, &rc);
    }
    n->t = ref->t + d;
    n->ph = phase_rotated(&ref->ph, w->W * (c->o + n->t) + w->m->phi_reduced, rc, rs);
    State p1 = periodic_particular(L, w->W, &n->ph, d);
    p1.x += cx;
    p1.v += cv;
    n->y = flow_apply(&F, ref->y, particular_start(L, w->W, &ref->ph), p1);
    n->E = mat2_mul(&F, &ref->E);
    node_derivatives(w, L, n);
}

/* The Bernstein coefficients c[0..5] over [0, 1] of the quintic Hermite interpolant of f over a cell
 * of length h, from f, f', f'' at both ends. */
static void hermite_bernstein(double f0, double d0, double dd0, double f1, double d1, double dd1, double h,
                              double c[6]) {
    const double a = 0.2 * h, q = 0.05 * h * h;
    c[0] = f0, c[1] = f0 + a * d0, c[2] = f0 + 2.0 * a * d0 + q * dd0;
    c[3] = f1 - 2.0 * a * d1 + q * dd1, c[4] = f1 - a * d1, c[5] = f1;
}

/* The sign of f over a cell of length h (+1, -1, or 0 when not proved) from f, f', f'' at both
 * ends and B >= |f^(6)| over it; the margin 1e-13 of the terms covers rounding in the end values. */
static int cell_sign(double f0, double d0, double dd0, double f1, double d1, double dd1, double h, double B) {
    const double a = 0.2 * h, q = 0.05 * h * h;
    double c[6];
    hermite_bernstein(f0, d0, dd0, f1, d1, dd1, h, c);
    const double h3 = h * h * h;
    const double err = B * (h3 * h3) * (1.0 / 46080.0) * (1.0 + 1e-10) +
                       1e-13 * (fabs(f0) + fabs(f1) + a * (fabs(d0) + fabs(d1)) + q * (fabs(dd0) + fabs(dd1))) + 1e-300;
    double lo = c[0], hi = c[0];
    for (int i = 1; i < 6; i++) {
        if (c[i] < lo) lo = c[i];
        if (c[i] > hi) hi = c[i];
    }
    return lo > err ? 1 : hi < -err ? -1 : 0;
}

/* f, f', f'', f''', f'''' of g = sign (X - level) (kind 0) or of g = sign V (kind 1) at a node. */
static void node_g(const Node *n, int kind, double sign, double level, double g[5]) {
    if (kind == 0) {
        g[0] = sign * (n->y.x - level), g[1] = sign * n->y.v, g[2] = sign * n->acc, g[3] = sign * n->jerk;
        g[4] = sign * n->snap;
    } else {
        g[0] = sign * n->y.v, g[1] = sign * n->acc, g[2] = sign * n->jerk, g[3] = sign * n->snap;
        g[4] = sign * n->crackle;
    }
}

/* Root in (0, 1) of the quintic Hermite interpolant of g over a cell of length h (g(0) > 0 > g(1)),
 * by Newton on it from the secant, safeguarded by its bracket: the guess for cell_land, needed only
 * to the interpolant's own accuracy. */
static double hermite_root(const double ga[5], const double gb[5], double h) {
    double b[6];
    hermite_bernstein(ga[0], ga[1], ga[2], gb[0], gb[1], gb[2], h, b);
    const double c0 = b[0], c1 = b[1], c2 = b[2], c3 = b[3], c4 = b[4], c5 = b[5];
    /* power basis: p(s) = sum k_i s^i */
    const double k1 = 5.0 * (c1 - c0), k2 = 10.0 * (c2 - 2.0 * c1 + c0), k3 = 10.0 * (c3 - 3.0 * c2 + 3.0 * c1 - c0);
    const double k4 = 5.0 * (c4 - 4.0 * c3 + 6.0 * c2 - 4.0 * c1 + c0);
    const double k5 = c5 - 5.0 * c4 + 10.0 * c3 - 10.0 * c2 + 5.0 * c1 - c0;
    double lo = 0.0, hi = 1.0, s = c0 / (c0 - c5);
    for (int i = 0; i < 4; i++) {
        const double p = c0 + s * (k1 + s * (k2 + s * (k3 + s * (k4 + s * k5))));
        const double dp = k1 + s * (2.0 * k2 + s * (3.0 * k3 + s * (4.0 * k4 + s * 5.0 * k5)));
        if (p > 0.0)
            lo = s;
        else
            hi = s;
        double next = dp < 0.0 ? s - p / dp : 0.5 * (lo + hi);
        if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
        const double step = next - s;
        s = next;
        if (fabs(step) < 1e-4) break;
    }
    return s;
}

/* The node at t + d from the node n by its Taylor polynomial: X to degree 5, V to 4, the phase and
 * the flow to degree 5 in d (remainders below the state's rounding for |d| <= the caller's limit). */
static Node node_shift(const Walk *w, const CellPiece *c, const Node *n, double d) {
    Node r = *n;
    const double d2 = 0.5 * d * d, d3 = d2 * d * (1.0 / 3.0), d4 = 0.25 * d3 * d, d5 = d4 * d * 0.2;
    r.t = n->t + d;
    r.y.x = n->y.x + d * n->y.v + d2 * n->acc + d3 * n->jerk + d4 * n->snap + d5 * n->crackle;
    r.y.v = n->y.v + d * n->acc + d2 * n->jerk + d3 * n->snap + d4 * n->crackle;
    /* E(t + d) = exp(M d) E(t), M = [0 1; -kappa -2 zeta] */
    const double k = c->L->kappa, z2 = 2.0 * w->zeta;
    double P[4] = {1.0, 0.0, 0.0, 1.0}, S[4] = {1.0, 0.0, 0.0, 1.0};
    const double coef[5] = {d, d2, d3, d4, d5};
    /* the terms up to the first below 2^-60 of the identity's (|M|_inf <= 1 + kappa + 2 zeta) */
    const double reach = fabs(d) * (1.0 + k + z2);
    double term = 1.0;
    for (int i = 0; i < 5 && term > 0x1p-60; i++) { /* P <- M P, S += P d^i / i! */
        term *= reach / (i + 1);
        const double p0 = P[2], p1 = P[3], p2 = -k * P[0] - z2 * P[2], p3 = -k * P[1] - z2 * P[3];
        P[0] = p0, P[1] = p1, P[2] = p2, P[3] = p3;
        S[0] += coef[i] * P[0], S[1] += coef[i] * P[1], S[2] += coef[i] * P[2], S[3] += coef[i] * P[3];
    }
    const Mat2 shift = {S[0], S[1], S[2], S[3]};
    r.E = mat2_mul(&shift, &n->E);
    const double u = w->W * d, u2 = u * u;
    const double cu = 1.0 - 0.5 * u2 * (1.0 - u2 * (1.0 / 12.0) * (1.0 - u2 * (1.0 / 30.0)));
    const double su = u * (1.0 - u2 * (1.0 / 6.0) * (1.0 - u2 * 0.05 * (1.0 - u2 * (1.0 / 42.0))));
    r.ph = phase_rotated(&n->ph, w->W * (c->o + r.t) + w->m->phi_reduced, cu, su);
    node_derivatives(w, c->L, &r);
    return r;
}

/* The root of g (node_g: kind, sign, level) in the cell [na, nb], where g is monotone with
 * g(na) > 0 > g(nb): a guess on the interpolant, a closed-form evaluation there, and Newton on the
 * Taylor polynomial of g at that evaluation, landed by node_shift once the distance left makes the
 * polynomial's remainder negligible (b[6] |d|^5 / 120 below 1e-17); else the next evaluation is at
 * the polynomial's root. Returns 1 with the root's node in *out, 0 when no landing converged. */
static int cell_land(const Walk *w, const CellPiece *c, const Node *na, const Node *nb, int kind, double sign,
                     double level, Node *out) {
    double ga[5], gb[5];
    node_g(na, kind, sign, level, ga);
    node_g(nb, kind, sign, level, gb);
    double lo = na->t, hi = nb->t;
    double t = lo + (hi - lo) * hermite_root(ga, gb, hi - lo);
    for (int attempt = 0; attempt < 4; attempt++) {
        if (!(t > lo && t < hi)) t = 0.5 * (lo + hi);
        if (!(t > lo && t < hi)) return 0;
        Node n;
        node_from(w, c, na, t - na->t, &n);
        node_crackle(w, c->L, &n);
        double g[5];
        node_g(&n, kind, sign, level, g);
        if (g[0] > 0.0)
            lo = t;
        else
            hi = t;
        /* Newton on q(d) = g0 + g1 d + g2 d^2 / 2 + g3 d^3 / 6 + g4 d^4 / 24 from d = 0 */
        const double q2 = 0.5 * g[2], q3 = g[3] * (1.0 / 6.0), q4 = g[4] * (1.0 / 24.0);
        double d = 0.0;
        int converged = 0;
        for (int i = 0; i < 6; i++) {
            const double q = g[0] + d * (g[1] + d * (q2 + d * (q3 + d * q4)));
            const double dq = g[1] + d * (2.0 * q2 + d * (3.0 * q3 + d * 4.0 * q4));
            if (!(dq < 0.0)) break;
            const double step = q / dq;
            d -= step;
            if (fabs(step) <= 1e-15 * (fabs(t) + 1.0)) {
                converged = 1;
                break;
            }
        }
        /* the landing's remainders: X's and V's below 1e-17 by the bound on X^(6), the flow's and
         * the phase's (degree 5 and 6 in d) far below it for |d| (|M| + Omega) <= 2e-3 */
        const double ad = fabs(d), reach = ad * (1.0 + c->L->kappa + 2.0 * w->zeta + w->W);
        if (converged && c->b[6] * (ad * ad) * (ad * ad) * ad <= 1.2e-15 && reach <= 2e-3 && t + d >= lo &&
            t + d <= hi) {
            *out = node_shift(w, c, &n, d);
            return 1;
        }
        t = t + d;
    }
    return 0;
}

/* Rearms the grazing count of each boundary the node lies clear of (as search_crossing does). */
static void cell_arm(Walk *w, const CellPiece *c, const Node *n) {
    for (int j = 0; j < c->nb; j++)
        if (c->bd[j].sign * (n->y.x - c->bd[j].level) > GRAZE_REARM) *armed_flag(w, &c->bd[j]) = 1;
}

/* The walk's point moved to node n of the piece (flow, tangent, Jacobian, extremes, phase). */
static double cell_commit(Walk *w, const CellPiece *c, const Node *n) {
    w->cache = n->ph;
    finish_step(w, n->y, &n->E);
    return c->o + n->t;
}

/* Over [n1, n2] of a cell X is monotone in direction dir (+1 up, -1 down): the boundary it crosses
 * there, located into *at (returns its index), -1 when none, -2 when it starts within CELL_NEAR of
 * the boundary it moves towards (left to the certified sub-steps). */
static int cell_crossing(const Walk *w, const CellPiece *c, const Node *n1, const Node *n2, double dir, Node *at) {
    for (int j = 0; j < c->nb; j++) {
        const MeshBoundary *b = &c->bd[j];
        if (b->sign * dir > 0.0) continue; /* moving away from it */
        const double g1 = b->sign * (n1->y.x - b->level), g2 = b->sign * (n2->y.x - b->level);
        if (g1 <= CELL_NEAR) return -2;
        if (g2 >= 0.0) continue;
        return cell_land(w, c, n1, n2, 0, b->sign, b->level, at) ? j : -2;
    }
    return -1;
}

/* The cell walk from the walk's point at offset o to at most o_stop (F: the whole level's flow when
 * the piece is one). Returns the offset reached: o_stop, or a located crossing with the region
 * beyond entered; or, with *declined = 1, the last proved point before what it leaves to the
 * certified sub-steps (possibly o itself, nothing done). */
static double cell_walk(Walk *w, double o, double o_stop, const LevelFlow *F, int *declined) {
    ModelData *m = w->m;
    CellPiece c = {.L = &w->s->piece[m->level][m->contact + 1], .F = F, .o = o, .H = o_stop - o, .y0 = w->y};
    const Phase *ph0 = phase_cached(&w->cache, w->W * o + m->phi_reduced);
    c.p0 = particular_start(c.L, w->W, ph0);
    c.nb = mesh_region_boundaries(m->contact, 1.0, c.bd);
    derivative_bounds(c.L, m, (State){c.y0.x - c.p0.x, c.y0.v - c.p0.v}, c.H, c.b, 6, 8);
    *declined = 1;
    const double h0 = c.L->cell;
    if (!(h0 > 0.0) || c.H > 256.0 * h0 || !(c.H > w->min_step)) return o;
    Node na = {0.0, c.y0, 0.0, 0.0, 0.0, 0.0, {1.0, 0.0, 0.0, 1.0}, *ph0};
    node_derivatives(w, c.L, &na);
    double h = h0;
    while (na.t < c.H) {
        double tb = na.t + h;
        if (tb > c.H - 1e-3 * h) tb = c.H;
        Node nb;
        if (c.F && tb == c.H)
            node_level_end(w, &c, &nb);
        else
            node_from(w, &c, &na, tb - na.t, &nb);
        nb.t = tb; /* na.t + (tb - na.t) may differ from tb in the last bit */
        const double hh = tb - na.t;
        double dir = cell_sign(na.y.v, na.acc, na.jerk, nb.y.v, nb.acc, nb.jerk, hh, c.b[7]);
        Node tp;
        int turning = 0;
        if (dir == 0.0) {
            const int sa = cell_sign(na.acc, na.jerk, na.snap, nb.acc, nb.jerk, nb.snap, hh, c.b[8]);
            if (sa != 0 && sa * na.y.v >= 0.0)
                dir = sa; /* V moves away from 0 or starts there: X monotone */
            else if (sa != 0 && sa * nb.y.v <= 0.0)
                dir = -sa;
            else if (sa != 0) {
                /* one turning point inside: V = 0 crossed upwards (sa = +1, a minimum of X) or down */
                if (!cell_land(w, &c, &na, &nb, 1, -sa, 0.0, &tp)) break;
                turning = 1;
                dir = -sa;
            } else {
                if (hh < 2.0 * h0 / (1 << CELL_HALVINGS)) break;
                h = 0.5 * hh;
                continue;
            }
        }
        Node at;
        int crossed;
        if (turning) {
            for (int j = 0; j < c.nb; j++)
                if (fabs(c.bd[j].sign * (tp.y.x - c.bd[j].level)) <= CELL_NEAR) goto decline;
            crossed = cell_crossing(w, &c, &na, &tp, dir, &at);
            if (crossed == -1) {
                note_extreme(m, tp.y.x);
                crossed = cell_crossing(w, &c, &tp, &nb, -dir, &at);
            }
        } else
            crossed = cell_crossing(w, &c, &na, &nb, dir, &at);
        if (crossed == -2) break;
        if (crossed >= 0) {
            *declined = 0;
            const double o_at = cell_commit(w, &c, &at);
            enter_region(w, &c.bd[crossed], o_at, 0);
            return o_at;
        }
        cell_arm(w, &c, &nb);
        note_extreme(m, nb.y.x);
        na = nb;
        h = 2.0 * hh < h0 ? 2.0 * hh : h0;
    }
    if (na.t >= c.H) {
        *declined = 0;
        cell_commit(w, &c, &na);
        return o_stop;
    }
decline:
    return na.t > 0.0 ? cell_commit(w, &c, &na) : o;
}

int exact_advance(const ExactSolver *s, ModelData *m, int64_t n_end, double offset_end, char *msg, int len) {
    Walk w = {.s = s, .m = m, .T = gear_period(m), .W = m->Omega, .zeta = m->zeta,
              .y = {m->X, m->V}, .tx = m->tan_x, .tv = m->tan_v, .log_growth = 0.0,
              .cache = {NAN, 0.0, 0.0}}; /* NaN never equals a phase */
    w.A = m->Fah * w.W * w.W;
    w.min_step = 1e-10 * w.T;
    w.armed[0] = fabs(w.y.x - 1.0) > TOL_CONTACT;
    w.armed[1] = fabs(w.y.x + 1.0) > TOL_CONTACT;
    const int64_t periods = n_end - m->period_index + 1;
    long long budget = 100000LL + 20000LL * (periods > 0 ? periods : 1);

    int stopped = 0; /* at a contact change, with s->stop_at_crossing */
    while (!stopped && gear_before(m, n_end, offset_end)) {
        const double o_stop = gear_begin_piece(m, n_end, offset_end);
        const double o_begin = m->offset;
        double o = o_begin;
        w.entered = 0; /* a change exactly at the piece's end is not an early stop (the step ends there anyway) */
        int cells = 1; /* the cell walk, until it leaves the rest of the piece to the certified sub-steps */
        while (o < o_stop) {
            /* with s->stop_at_crossing, a contact change inside the piece ends the step there, whichever
             * path located it (take_crossing, a monotone step or a turning-point probe) */
            if (s->stop_at_crossing && w.entered) {
                stopped = 1;
                break;
            }
            if (--budget < 0) {
                snprintf(msg, (size_t)len, "exact solver made no progress at tau = %.17g (X = %.17g, V = %.17g)",
                         (double)m->period_index * w.T + o, w.y.x, w.y.v);
                return 1;
            }
            if (cells) {
                const LevelFlow *F = &s->level[m->level][m->contact + 1];
                const int whole = o == o_begin && o == F->start && o_stop == F->end;
                /* a whole level shorter than a cell (a many-level profile): the certified step's
                 * precomputed whole-level flow is cheaper than a cell's test */
                if (whole && o_stop - o < s->piece[m->level][m->contact + 1].cell) {
                    cells = 0;
                    continue;
                }
                int declined;
                o = cell_walk(&w, o, o_stop, whole ? F : NULL, &declined);
                cells = !declined;
                continue;
            }
            Point p;
            point_at(&w, o, o_stop, &p);
            const int crossed = search_crossing(&w, &p);
            if (crossed >= 0) {
                o = take_crossing(&w, &p, &p.bd[crossed]);
                continue;
            }
            /* a whole level that the certified step covers (H > min_step, so the
             * step was not forced) by its precomputed flow */
            const LevelFlow *F = whole_level(&w, &p, o_begin, o_stop);
            int monotone;
            const double step = step_size(&w, &p, &monotone);
            if (monotone && step < p.H) {
                /* the step stops short of a turning point ahead: locate it */
                const double turned = take_turning(&w, &p, o_stop);
                if (turned >= 0.0) {
                    o = turned;
                    continue;
                }
            }
            o = F && step >= p.H && !(monotone && beyond_boundary(&p, level_end_state(&w, F)))
                    ? take_level(&w, F)
                    : take_step(&w, &p, step, o_stop, monotone);
        }
        const double o_end = stopped ? o : o_stop;
        if (gear_state_escaped(m, o_end, w.y.x, w.y.v, msg, len)) return MODEL_STEP_DISCARD;
        gear_end_piece(m, o_end);
    }
    m->level = gear_level_at(m, m->offset);
    m->X = w.y.x;
    m->V = w.y.v;
    const double norm = hypot(w.tx, w.tv);
    m->tan_log = w.log_growth + log(norm);
    m->tan_x = w.tx / norm;
    m->tan_v = w.tv / norm;
    return 0;
}
