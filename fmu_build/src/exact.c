/* Exact piecewise-linear integrator.
 *
 * In a contact region r (+1 drive side, 0 separated, -1 back side) and a
 * stiffness phase the equation is
 *     X'' + 2 zeta X' + kappa X = c0 + A sin(theta),  theta = Omega tau + phi,
 * with kappa = k (0 when separated), c0 = Fm + kappa r, A = Fah Omega^2.
 * Its solution from a point y0 over a local time h is
 *     y(h) = E(h) (y0 - yp(0)) + yp(h),   E(h) = exp(M h),
 * for a particular solution yp. Boundaries X = +-1 and turning points V = 0
 * are approached by "safe steps": with B a bound on |g''| over the remaining
 * piece, g cannot reach zero before the positive root of g + g' s - B s^2/2,
 * so no pair of crossings can hide inside a step, and the steps converge
 * quadratically onto a transversal crossing. */
#include "exact.h"

#include <math.h>
#include <stdio.h>

typedef struct {
    double x, v;
} State;

typedef struct {
    double e11, e12, e21, e22;
} Mat2;

enum { MAX_BISECTIONS = 200 };

/* Contact within this distance of X = +-1 is contact. */
static const double TOL_CONTACT = 1e-13;
/* |V| below this counts as a turning point for the extremes. */
static const double TOL_TURN = 1e-9;
/* Distance from the boundary after which a grazing can be counted again. */
static const double GRAZE_REARM = 1e-9;

static double phi1(double z) { return z == 0.0 ? 1.0 : expm1(z) / z; }

static double phi2(double z) {
    if (fabs(z) < 1e-2)
        return 0.5 + z * (1.0 / 6 + z * (1.0 / 24 + z * (1.0 / 120 + z * (1.0 / 720 + z / 5040))));
    return (expm1(z) - z) / (z * z);
}

void exact_setup(ExactSolver *s, const ModelData *m) {
    const double W = m->Omega, A = m->Fah * W * W, zeta = m->zeta;
    for (int p = 0; p < 2; p++) {
        const double k = p == PHASE_DOUBLE ? 1.0 + m->a : 1.0 - m->b;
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
            const double mu2 = zeta * zeta - L->kappa;
            L->underdamped = mu2 < 0.0;
            L->w = L->underdamped ? sqrt(-mu2) : 0.0;
            L->mu = L->underdamped ? 0.0 : sqrt(mu2);
        }
    }
}

static Mat2 flow_matrix(const LinearPiece *L, double zeta, double h) {
    double eC, eS;
    if (L->underdamped) {
        const double d = exp(-zeta * h);
        eC = d * cos(L->w * h);
        eS = d * sin(L->w * h) / L->w;
    } else {
        /* written with decaying exponentials only, so large damping cannot overflow */
        const double lo = exp(-(L->mu + zeta) * h);
        eC = 0.5 * (exp((L->mu - zeta) * h) + lo);
        eS = lo * h * phi1(2.0 * L->mu * h);
    }
    const Mat2 E = {eC + zeta * eS, eS, -L->kappa * eS, eC - zeta * eS};
    return E;
}

static State particular(const LinearPiece *L, const ModelData *m, double theta0, double h) {
    const double W = m->Omega, th = theta0 + W * h, sn = sin(th), cs = cos(th);
    State y;
    if (L->resonance == 0.0) {
        y.x = L->P * sn + L->Q * cs;
        y.v = W * (L->P * cs - L->Q * sn);
    } else {
        y.x = L->resonance * h * cs;
        y.v = L->resonance * (cs - W * h * sn);
    }
    if (L->kappa > 0.0) {
        y.x += L->c0 / L->kappa;
    } else {
        const double z = -2.0 * m->zeta * h;
        y.x += L->c0 * h * h * phi2(z);
        y.v += L->c0 * h * phi1(z);
    }
    return y;
}

static State apply_generator(const LinearPiece *L, double zeta, State y) {
    const State r = {y.v, -L->kappa * y.x - 2.0 * zeta * y.v};
    return r;
}

/* Bounds on |X''| (b2) and |X'''| (b3) over [0, H] from the current point. */
static void derivative_bounds(const LinearPiece *L, const ModelData *m, State yh0, double H, double *b2,
                              double *b3) {
    const double zeta = m->zeta, W = m->Omega;
    const State z1 = apply_generator(L, zeta, yh0);
    const State z2 = apply_generator(L, zeta, z1);
    const State z3 = apply_generator(L, zeta, z2);
    double smax = H;
    if (L->underdamped && 1.0 / L->w < smax) smax = 1.0 / L->w;
    double h2 = fabs(z2.x) + smax * fabs(zeta * z2.x + z2.v);
    double h3 = fabs(z3.x) + smax * fabs(zeta * z3.x + z3.v);
    if (L->resonance == 0.0) {
        const double amp = hypot(L->P, L->Q);
        h2 += W * W * amp;
        h3 += W * W * W * amp;
    } else {
        h2 += fabs(L->resonance) * (2.0 * W + W * W * H);
        h3 += fabs(L->resonance) * (3.0 * W * W + W * W * W * H);
    }
    if (L->kappa == 0.0) {
        h2 += fabs(L->c0);
        h3 += 2.0 * zeta * fabs(L->c0);
    }
    /* a relative margin covers rounding in the bound itself */
    *b2 = h2 * (1.0 + 1e-10) + 1e-300;
    *b3 = h3 * (1.0 + 1e-10) + 1e-300;
}

/* Largest s such that g + gd s - B s^2 / 2 stays positive on [0, s). */
static double safe_step(double g, double gd, double B) {
    if (g <= 0.0) g = 0.0;
    const double disc = sqrt(gd * gd + 2.0 * B * g);
    if (gd >= 0.0) return (gd + disc) / B;
    return disc - gd > 0.0 ? 2.0 * g / (disc - gd) : 0.0;
}

static State advance_state(const LinearPiece *L, const ModelData *m, double theta0, State y0, double h, Mat2 *E) {
    const State p0 = particular(L, m, theta0, 0.0), p1 = particular(L, m, theta0, h);
    const double hx = y0.x - p0.x, hv = y0.v - p0.v;
    *E = flow_matrix(L, m->zeta, h);
    const State y = {E->e11 * hx + E->e12 * hv + p1.x, E->e21 * hx + E->e22 * hv + p1.v};
    return y;
}

/* A boundary X = level of a region, oriented so that g = sign (X - level) > 0 inside. */
typedef struct {
    double level, sign;
    int target_region;
} Boundary;

static int region_boundaries(int region, Boundary out[2]) {
    if (region > 0) {
        out[0] = (Boundary){1.0, 1.0, 0};
        return 1;
    }
    if (region < 0) {
        out[0] = (Boundary){-1.0, -1.0, 0};
        return 1;
    }
    out[0] = (Boundary){1.0, -1.0, 1};
    out[1] = (Boundary){-1.0, 1.0, -1};
    return 2;
}

static void multiply_tangent(const Mat2 *E, double *tx, double *tv) {
    const double x = E->e11 * *tx + E->e12 * *tv, v = E->e21 * *tx + E->e22 * *tv;
    *tx = x;
    *tv = v;
}

/* Earliest h in (0, h_hi] where sign (X(h) - level) reaches 0, given it is >= 0 at 0 and < 0 at h_hi. */
static double locate_crossing(const LinearPiece *L, const ModelData *m, double theta0, State y0,
                              const Boundary *bd, double h_hi) {
    double lo = 0.0, hi = h_hi;
    Mat2 E;
    for (int i = 0; i < MAX_BISECTIONS && hi - lo > 0.0; i++) {
        const double mid = 0.5 * (lo + hi);
        if (mid <= lo || mid >= hi) break;
        const State y = advance_state(L, m, theta0, y0, mid, &E);
        if (bd->sign * (y.x - bd->level) >= 0.0)
            lo = mid;
        else
            hi = mid;
    }
    return hi;
}

int exact_advance(const ExactSolver *s, ModelData *m, int64_t n_end, double offset_end, char *msg, int len) {
    const double T = model_period(m), s1 = model_switch_offset(m), W = m->Omega;
    const double A = m->Fah * W * W, zeta = m->zeta;
    const double min_step = 1e-10 * T;
    State y = {m->X, m->V};
    double tx = m->tan_x, tv = m->tan_v, log_growth = 0.0;
    int armed[2] = {fabs(y.x - 1.0) > TOL_CONTACT, fabs(y.x + 1.0) > TOL_CONTACT}; /* [level +1, level -1] */
    const int64_t periods = n_end - m->period_index + 1;
    long long budget = 100000LL + 20000LL * (periods > 0 ? periods : 1);

    while (m->period_index < n_end || (m->period_index == n_end && m->offset < offset_end)) {
        double o = m->offset;
        const StiffnessPhase phase = model_phase_at(m, o);
        m->phase = phase;
        double o_stop = phase == PHASE_DOUBLE ? s1 : T;
        if (m->period_index == n_end && offset_end < o_stop) o_stop = offset_end;

        while (o < o_stop) {
            if (--budget < 0) {
                snprintf(msg, (size_t)len, "exact solver made no progress at tau = %.17g (X = %.17g, V = %.17g)",
                         (double)m->period_index * T + o, y.x, y.v);
                return 1;
            }
            const LinearPiece *L = &s->piece[phase][m->contact + 1];
            const double theta0 = W * o + m->phi, H = o_stop - o;
            const double acc = L->c0 + A * sin(theta0) - L->kappa * y.x - 2.0 * zeta * y.v;
            Boundary bd[2];
            const int nb = region_boundaries(m->contact, bd);

            int crossed = -1;
            for (int j = 0; j < nb; j++) {
                const double g = bd[j].sign * (y.x - bd[j].level), gd = bd[j].sign * y.v, gdd = bd[j].sign * acc;
                int *arm = &armed[bd[j].level > 0 ? 0 : 1];
                if (g > GRAZE_REARM) *arm = 1;
                if (g > TOL_CONTACT) continue;
                /* at the boundary: it is a crossing if the local parabola leaves the region */
                if (gd < 0.0 ? (gdd <= 0.0 || gd * gd > 2.0 * gdd * g) : gdd < 0.0 && gd == 0.0) {
                    crossed = j;
                    break;
                }
                if (*arm) {
                    m->n_grazing++;
                    *arm = 0;
                }
            }
            if (crossed >= 0) {
                const Boundary *b = &bd[crossed];
                const double g = b->sign * (y.x - b->level), gd = b->sign * y.v;
                double dt = gd < 0.0 && g > 0.0 ? g / -gd : 0.0;
                if (dt > H) dt = H;
                if (dt > 0.0) {
                    Mat2 E;
                    y = advance_state(L, m, theta0, y, dt, &E);
                    multiply_tangent(&E, &tx, &tv);
                    o += dt;
                }
                y.x = b->level;
                model_note_contact_change(m, b->target_region, o);
                armed[b->level > 0 ? 0 : 1] = 0;
                continue;
            }

            const State p0 = particular(L, m, theta0, 0.0);
            double b2, b3;
            derivative_bounds(L, m, (State){y.x - p0.x, y.v - p0.v}, H, &b2, &b3);
            double step = H;
            for (int j = 0; j < nb; j++) {
                const double sj = safe_step(bd[j].sign * (y.x - bd[j].level), bd[j].sign * y.v, b2);
                if (sj < step) step = sj;
            }
            /* turning points, so that the extremes over a step are exact */
            const double vsign = fabs(y.v) > TOL_TURN ? (y.v > 0.0 ? 1.0 : -1.0) : (acc >= 0.0 ? 1.0 : -1.0);
            const double sv = safe_step(fmax(vsign * y.v, 0.0), vsign * acc, b3);
            if (sv < step) step = sv;
            if (step < min_step) step = fmin(min_step, H);

            Mat2 E;
            State yn = advance_state(L, m, theta0, y, step, &E);
            for (int j = 0; j < nb; j++) {
                if (bd[j].sign * (yn.x - bd[j].level) < -TOL_CONTACT) {
                    /* only a forced minimum step can jump a boundary: find where */
                    step = locate_crossing(L, m, theta0, y, &bd[j], step);
                    yn = advance_state(L, m, theta0, y, step, &E);
                }
            }
            multiply_tangent(&E, &tx, &tv);
            y = yn;
            o = (o_stop - (o + step) <= 4.0 * 2.220446049250313e-16 * T) ? o_stop : o + step;
            if (y.x < m->x_min) m->x_min = y.x;
            if (y.x > m->x_max) m->x_max = y.x;
            const double norm = hypot(tx, tv);
            if (norm > 1e100 || norm < 1e-100) {
                log_growth += log(norm);
                tx /= norm;
                tv /= norm;
            }
        }
        if (o_stop >= T) {
            m->period_index++;
            m->offset = 0.0;
        } else {
            m->offset = o_stop;
        }
    }
    m->phase = model_phase_at(m, m->offset);
    m->X = y.x;
    m->V = y.v;
    const double norm = hypot(tx, tv);
    m->tan_log = log_growth + log(norm);
    m->tan_x = tx / norm;
    m->tan_v = tv / norm;
    return 0;
}
