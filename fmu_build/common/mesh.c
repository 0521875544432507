/* The mesh vocabulary of both gear models (mesh.h). */
#include "mesh.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

/* ------------------------------------------------------------------ schedule */

void mesh_schedule_rectangle(MeshSchedule *s, double a, double b, double eps) {
    memset(s, 0, sizeof *s);
    s->n = 2;
    s->start[0] = 0.0;
    s->start[1] = eps - 1.0;
    s->start[2] = 1.0;
    s->value[0] = 1.0 + a;
    s->value[1] = 1.0 - b;
}

void mesh_schedule_levels(MeshSchedule *s, int n, const double *value, const double *fraction) {
    memset(s, 0, sizeof *s);
    s->n = n;
    double phase = 0.0;
    for (int i = 0; i < n; i++) {
        s->start[i] = phase;
        s->value[i] = value[i];
        phase += fraction[i];
    }
    s->start[n] = 1.0;
}

const char *mesh_refuse_profile_values(int n, const double *value, const double *fraction, char *msg, int len) {
    char name[40];
    if (n < 0 || n > MESH_LEVELS_MAX) {
        snprintf(msg, (size_t)len, "nLevels = %d is outside the allowed range: 0 (the rectangle a, b, eps) to %d", n,
                 MESH_LEVELS_MAX);
        return msg;
    }
    for (int i = 0; i < MESH_LEVELS_MAX; i++) {
        if (!(value[i] > 0.0 && value[i] <= MESH_LEVEL_VALUE_MAX)) {
            snprintf(name, sizeof name, "kLevel[%d]", i + 1);
            snprintf(msg, (size_t)len, "%s = %.17g is outside the allowed range: 0 < %s <= 101 (a level's "
                     "stiffness must be positive and finite)", name, value[i], name);
            return msg;
        }
        if (!(fraction[i] >= 0.0 && fraction[i] <= 1.0)) {
            snprintf(name, sizeof name, "levelFraction[%d]", i + 1);
            snprintf(msg, (size_t)len, "%s = %.17g is outside the allowed range: 0 <= %s <= 1 (a fraction of the "
                     "mesh period)", name, fraction[i], name);
            return msg;
        }
    }
    return NULL;
}

const char *mesh_refuse_profile(int n, const double *value, const double *fraction, char *msg, int len) {
    char name[40];
    if (mesh_refuse_profile_values(n, value, fraction, msg, len)) return msg;
    double sum = 0.0;
    for (int i = 0; i < MESH_LEVELS_MAX; i++) {
        if (i < n) {
            if (!(fraction[i] > 0.0)) {
                snprintf(name, sizeof name, "levelFraction[%d]", i + 1);
                snprintf(msg, (size_t)len, "%s = %.17g is outside the allowed range: 0 < %s <= 1 (level %d of "
                         "nLevels = %d needs a duration)", name, fraction[i], name, i + 1, n);
                return msg;
            }
            /* the last level must keep a duration of its own */
            if (i == n - 1 && !(sum < 1.0)) {
                snprintf(msg, (size_t)len, "levelFraction[1] + ... + levelFraction[%d] = %.17g is outside the "
                         "allowed range: < 1 (the levels before the last fill the period, level %d of nLevels = %d "
                         "would have none)", n - 1, sum, n, n);
                return msg;
            }
            sum += fraction[i];
        } else if (value[i] != MESH_DEFAULT_K_LEVEL || fraction[i] != MESH_DEFAULT_LEVEL_FRACTION) {
            const int k = value[i] != MESH_DEFAULT_K_LEVEL;
            snprintf(name, sizeof name, k ? "kLevel[%d]" : "levelFraction[%d]", i + 1);
            snprintf(msg, (size_t)len, "%s = %.17g is outside the allowed range: %g while nLevels = %d (the "
                     "setting would be ignored)", name, k ? value[i] : fraction[i],
                     k ? MESH_DEFAULT_K_LEVEL : MESH_DEFAULT_LEVEL_FRACTION, n);
            return msg;
        }
    }
    if (n > 0 && !(fabs(sum - 1.0) <= MESH_FRACTION_SUM_TOL)) {
        snprintf(msg, (size_t)len, "levelFraction[1] + ... + levelFraction[%d] = %.17g is outside the allowed "
                 "range: 1 within 1e-12 (the levels fill one mesh period)", n, sum);
        return msg;
    }
    return NULL;
}

const char *mesh_schedule_mismatch(const MeshSchedule *s, int n, const double *value, const double *fraction,
                                   double a, double b, double eps) {
    MeshSchedule expected;
    if (n == 0)
        mesh_schedule_rectangle(&expected, a, b, eps);
    else
        mesh_schedule_levels(&expected, n, value, fraction);
    return memcmp(s, &expected, sizeof expected) ? "the stiffness schedule does not match its parameters" : NULL;
}

int mesh_level_at(const MeshSchedule *s, double T, double offset) {
    /* binary search for the last start at or before offset (start[0] = 0) */
    int lo = 0, hi = (int)s->n - 1;
    while (lo < hi) {
        const int mid = (lo + hi + 1) / 2;
        if (s->start[mid] * T <= offset)
            lo = mid;
        else
            hi = mid - 1;
    }
    return lo;
}

double mesh_level_end(const MeshSchedule *s, double T, int level) {
    return level + 1 >= s->n ? T : s->start[level + 1] * T;
}

double mesh_level_start(const MeshSchedule *s, double T, int level) { return s->start[level] * T; }

/* --------------------------------------------------------------- angle clock */

int mesh_phase_level(const MeshSchedule *s, double fraction) { return mesh_level_at(s, 1.0, fraction); }

double mesh_phase_turn(const MeshSchedule *s, int level, double turns) {
    /* nearest period whose copy of the level's midpoint is closest: exact as long as 'turns' is within
     * half the level's duration of the interval, which a rounding error always is */
    return floor(turns - 0.5 * (s->start[level] + s->start[level + 1]) + 0.5);
}

void mesh_phase_interval(const MeshSchedule *s, int level, double turn, double *lo, double *hi) {
    *lo = turn + s->start[level];
    *hi = turn + s->start[level + 1];
}

int mesh_level_crossed(const MeshSchedule *s, int level, int direction) {
    const int n = (int)s->n;
    return direction > 0 ? (level + 1) % n : (level + n - 1) % n;
}

int mesh_phase_level_near(const MeshSchedule *s, double turns, double rate, int level, double tol) {
    const double turn = floor(turns), fraction = turns - turn;
    const int direction = rate > 0.0 ? 1 : (rate < 0.0 ? -1 : 0);
    for (int i = 0; i <= s->n; i++) {
        if (fabs(fraction - s->start[i]) <= tol) {
            if (!direction) return level;
            /* on switch i: moving up enters level i, moving down the level before it */
            const int above = i % (int)s->n;
            return direction > 0 ? above : mesh_level_crossed(s, above, -1);
        }
    }
    return mesh_phase_level(s, fraction);
}

/* --------------------------------------------------------------------- clock */

double mesh_clock_slack(double time, double T) { return 16.0 * DBL_EPSILON * fmax(fabs(time), T); }

void mesh_clock_snap(const MeshSchedule *s, double T, double slack, double *whole, double *offset) {
    if (*offset >= T - slack) {
        *whole += 1.0;
        *offset = 0.0;
    } else if (*offset < slack) {
        *offset = 0.0;
    } else {
        const int i = mesh_level_at(s, T, *offset);
        /* the nearest switch is the start of this level or of the next */
        if (i > 0 && fabs(*offset - s->start[i] * T) < slack)
            *offset = s->start[i] * T;
        else if (i + 1 < s->n && fabs(*offset - s->start[i + 1] * T) < slack)
            *offset = s->start[i + 1] * T;
    }
}

void mesh_clock_split(const MeshSchedule *s, double time, double T, double *whole, double *offset) {
    *whole = floor(time / T);
    *offset = time - *whole * T;
    mesh_clock_snap(s, T, mesh_clock_slack(time, T), whole, offset);
}

void mesh_clock_step_end(const MeshSchedule *s, int64_t n0, double offset0, double h, double T, int64_t *n_end,
                         double *offset_end) {
    const double ahead = offset0 + h;
    double whole = floor(ahead / T);
    *offset_end = ahead - whole * T;
    mesh_clock_snap(s, T, mesh_clock_slack(ahead, T), &whole, offset_end);
    *n_end = n0 + (int64_t)whole;
}

/* -------------------------------------------------------------------- pieces */

int mesh_piece_before(int64_t n, double offset, int64_t n_end, double offset_end) {
    return n < n_end || (n == n_end && offset < offset_end);
}

double mesh_piece_begin(const MeshSchedule *s, double T, int level, int64_t n, int64_t n_end, double offset_end) {
    const double stop = mesh_level_end(s, T, level);
    return n == n_end && offset_end < stop ? offset_end : stop;
}

void mesh_piece_end(double T, double stop, int64_t *n, double *offset) {
    if (stop >= T) {
        ++*n;
        *offset = 0.0;
    } else {
        *offset = stop;
    }
}

/* ------------------------------------------------------------------- regions */

int mesh_region_of(double x, double half_backlash) {
    return x > half_backlash ? 1 : (x < -half_backlash ? -1 : 0);
}

int mesh_region_entered(int side, int direction) {
    if (side > 0) return direction > 0 ? 1 : 0;
    return direction < 0 ? -1 : 0;
}

static MeshBoundary boundary(int side, double sign, double half_backlash) {
    /* g = sign (x - level) falls through 0 as x moves in direction -sign */
    return (MeshBoundary){side * half_backlash, sign, mesh_region_entered(side, sign > 0.0 ? -1 : 1)};
}

int mesh_region_boundaries(int region, double half_backlash, MeshBoundary out[2]) {
    if (region > 0) {
        out[0] = boundary(1, 1.0, half_backlash);
        return 1;
    }
    if (region < 0) {
        out[0] = boundary(-1, -1.0, half_backlash);
        return 1;
    }
    out[0] = boundary(1, -1.0, half_backlash);
    out[1] = boundary(-1, 1.0, half_backlash);
    return 2;
}

int mesh_region_after_event(double x, double v, double half_backlash, int region) {
    const double tol = 1e-8, X = x / half_backlash;
    const int direction = v > 0.0 ? 1 : (v < 0.0 ? -1 : 0);
    if (fabs(X - 1.0) <= tol) return direction ? mesh_region_entered(1, direction) : region;
    if (fabs(X + 1.0) <= tol) return direction ? mesh_region_entered(-1, direction) : region;
    return mesh_region_of(x, half_backlash);
}

int mesh_region_after_root(int region, const int found[2]) {
    static const int sides[2] = {1, -1};
    for (int j = 0; j < 2; j++)
        if (found[j] != 0 && region == mesh_region_entered(sides[j], -found[j]))
            return mesh_region_entered(sides[j], found[j]);
    return region;
}
