/* The mesh vocabulary both gear models (SpurGearPair, SpurGearTorsional) use.
 *
 * - The stiffness schedule over one mesh period, as levels over the mesh
 *   phase in [0, 1): phase 0 is the moment a new tooth pair comes into
 *   contact, so level 1 (index 0) starts the period. The rectangle of the
 *   seed study is the two-level case {1 + a on [0, eps - 1), 1 - b on
 *   [eps - 1, 1)}. The schedule knows phases, not times: a model maps the
 *   phase to its clock (today phase = offset / T in time; later the pinion
 *   angle z1 phi1 / (2 pi)), and every switch offset is start[i] * T, so the
 *   rectangle's switch is (eps - 1) T to the last bit as before.
 * - The clock of a periodic model: whole mesh periods plus an offset in
 *   [0, T), snapped onto the period start and every level switch, so event
 *   times stay exact over long runs and importers' accumulated communication
 *   points land on them.
 * - The pieces of a step (before, begin, end): a piece runs from the model's
 *   offset to the next level switch or the step's end, whichever is first.
 * - The contact regions (+1 drive side, 0 separated, -1 back side) of the
 *   backlash dead zone |x| <= half_backlash and the one transition law
 *   (mesh_region_entered) that Model Exchange events (after-event), the exact
 *   solvers' boundaries and CVODE's roots (after-root) all use.
 *
 * No model types here: the models include this header from their config.h. */
#ifndef FMU_MESH_H
#define FMU_MESH_H

#include <stdint.h>

/* Most levels of a stiffness profile (FMU parameter nLevels <= 64). */
#define MESH_LEVELS_MAX 64
/* X(i) for i = 1..MESH_LEVELS_MAX, e.g. for the variable tables of kLevel[i] and levelFraction[i]. */
#define MESH_FOR_EACH_LEVEL(X) \
    X(1) X(2) X(3) X(4) X(5) X(6) X(7) X(8) X(9) X(10) X(11) X(12) X(13) X(14) X(15) X(16) \
    X(17) X(18) X(19) X(20) X(21) X(22) X(23) X(24) X(25) X(26) X(27) X(28) X(29) X(30) X(31) X(32) \
    X(33) X(34) X(35) X(36) X(37) X(38) X(39) X(40) X(41) X(42) X(43) X(44) X(45) X(46) X(47) X(48) \
    X(49) X(50) X(51) X(52) X(53) X(54) X(55) X(56) X(57) X(58) X(59) X(60) X(61) X(62) X(63) X(64)
/* Largest relative stiffness of a level (1 + a with a <= 100). */
#define MESH_LEVEL_VALUE_MAX 101.0
/* The durations of levels 1..n must sum to 1 within this. */
#define MESH_FRACTION_SUM_TOL 1e-12
/* The seed study's rectangle, the defaults of a, b, eps in both models. */
#define MESH_DEFAULT_A 0.116
#define MESH_DEFAULT_B 0.414
#define MESH_DEFAULT_EPS 1.68
/* Start values of the unused profile parameters kLevel[i], levelFraction[i]. */
#define MESH_DEFAULT_K_LEVEL 1.0
#define MESH_DEFAULT_LEVEL_FRACTION 0.0

/* The schedule in use: level i (0-based) has relative stiffness value[i] on
 * phases [start[i], start[i + 1]); start[0] = 0, start[n] = 1. All members are
 * 8 bytes wide, so the struct has no padding (the FMU-state serializer packs
 * it byte for byte); entries beyond n are 0. */
typedef struct {
    double start[MESH_LEVELS_MAX + 1];
    double value[MESH_LEVELS_MAX];
    int64_t n;
} MeshSchedule;

/* The rectangle: value 1 + a on [0, eps - 1), 1 - b on [eps - 1, 1). */
void mesh_schedule_rectangle(MeshSchedule *s, double a, double b, double eps);
/* n levels (1..MESH_LEVELS_MAX) with values value[0..n-1] and durations fraction[0..n-1]: start[i] is
 * the running sum of the fractions, start[n] = 1 exactly (the last level ends at the period's end). */
void mesh_schedule_levels(MeshSchedule *s, int n, const double *value, const double *fraction);
/* The profile parameters (nLevels, kLevel[i], levelFraction[i]) one by one, as an importer sets them in
 * any order (at every set): nLevels in 0..64, kLevel[i] in (0, 101], levelFraction[i] in [0, 1]. NULL, or
 * the refusal "name = value is outside the allowed range: ..." in msg. */
const char *mesh_refuse_profile_values(int n, const double *value, const double *fraction, char *msg, int len);
/* The profile as a whole (when initialization ends): the values above, levels 1..n with positive
 * durations summing to 1 within 1e-12, every kLevel[i], levelFraction[i] with i > n at its default (a
 * setting that would be ignored). NULL or the refusal. */
const char *mesh_refuse_profile(int n, const double *value, const double *fraction, char *msg, int len);
/* NULL if the schedule is the one the parameters make (a restored FMU state), else the problem. */
const char *mesh_schedule_mismatch(const MeshSchedule *s, int n, const double *value, const double *fraction,
                                   double a, double b, double eps);

/* The level at offset (0 <= offset < T): the last i with start[i] T <= offset. */
int mesh_level_at(const MeshSchedule *s, double T, double offset);
/* The offset where level i ends, start[i + 1] T (T for the last level). */
double mesh_level_end(const MeshSchedule *s, double T, int level);
/* The offset where level i starts, start[i] T; a switch when the schedule has more than one level. */
double mesh_level_start(const MeshSchedule *s, double T, int level);

/* ---------------------------------------- the angle clock (mesh phase in turns)
 *
 * A model whose mesh runs on a gear angle (SpurGearTorsional with meshClock = 1:
 * turns = z1 phi1 / (2 pi), one turn per mesh period) finds the level from the
 * phase fraction turns - floor(turns), and its level switches are state events:
 * the current level spans turns [turn + start[level], turn + start[level + 1]),
 * and crossing an end moves to the neighbouring level (wrapping into the next or
 * previous period). The schedule is the same as in time; only its clock differs. */

/* The level at a phase fraction in [0, 1). */
int mesh_phase_level(const MeshSchedule *s, double fraction);
/* The whole periods 'turn' of the period in which 'turns' lies in level 'level' (robust to 'turns' lying
 * a rounding error outside the level's interval, as it does right after a switch). */
double mesh_phase_turn(const MeshSchedule *s, int level, double turns);
/* The level's interval [*lo, *hi) in turns within period 'turn'. */
void mesh_phase_interval(const MeshSchedule *s, int level, double turn, double *lo, double *hi);
/* The level entered when the phase crosses the upper (direction +1) or lower (-1) end of 'level'. */
int mesh_level_crossed(const MeshSchedule *s, int level, int direction);
/* The level at 'turns' with the phase moving at 'rate': within 'tol' turns of a switch the sign of the rate
 * decides (unchanged at rest), as mesh_region_after_event does for contact; used after a Model Exchange
 * event (tol = MESH_PHASE_EVENT_TOL) and at the start of an integrator piece (a few ulps). */
int mesh_phase_level_near(const MeshSchedule *s, double turns, double rate, int level, double tol);
/* An importer's root finder stops within this many turns of a switch on the angle clock. */
#define MESH_PHASE_EVENT_TOL 1e-10

/* ----------------------------------------------- the clock: periods + offset */

/* Relative slack under which a time counts as lying on a period start or a level switch. */
double mesh_clock_slack(double time, double T);
/* 'offset' snapped onto 0 (carrying into the next period), T, or a level switch within 'slack'. */
void mesh_clock_snap(const MeshSchedule *s, double T, double slack, double *whole, double *offset);
/* time -> whole periods and offset in [0, T), snapped (whole is a double: the caller bounds it). */
void mesh_clock_split(const MeshSchedule *s, double time, double T, double *whole, double *offset);
/* The end of a step of length h from (n0, offset0), taken relative to the clock's own time so that
 * whole periods land exactly on period starts. */
void mesh_clock_step_end(const MeshSchedule *s, int64_t n0, double offset0, double h, double T, int64_t *n_end,
                         double *offset_end);

/* ---------------------------------------------------------- pieces of a step */

/* before: (n, offset) is before the step's end (n_end, offset_end). */
int mesh_piece_before(int64_t n, double offset, int64_t n_end, double offset_end);
/* begin: the end offset of the piece from (n, offset) at level 'level': the level's end, or the step's
 * end when that comes first. */
double mesh_piece_begin(const MeshSchedule *s, double T, int level, int64_t n, int64_t n_end, double offset_end);
/* end: moves the clock to the piece's end offset 'stop' (the next period's start when stop >= T). */
void mesh_piece_end(double T, double stop, int64_t *n, double *offset);

/* -------------------------------------------------------------- contact regions */

/* The region of x: 1 if x > half_backlash, -1 if x < -half_backlash, else 0. */
int mesh_region_of(double x, double half_backlash);
/* The one contact-transition law: the region entered when x crosses the boundary on 'side' (+1: x =
 * +half_backlash, -1: x = -half_backlash) moving in 'direction' (+1 up, -1 down). */
int mesh_region_entered(int side, int direction);
/* A boundary of a region, oriented so that g = sign (x - level) > 0 inside; crossing it (g falling
 * through 0) enters target_region. */
typedef struct {
    double level, sign;
    int target_region;
} MeshBoundary;
/* The boundaries of 'region' (1 or 2), in the order +side first. */
int mesh_region_boundaries(int region, double half_backlash, MeshBoundary out[2]);
/* After-event: an importer's root finder stops within its tolerance (relative 1e-8 of half_backlash) of
 * a boundary, on either side; there the direction of motion decides the region (unchanged at rest). */
int mesh_region_after_event(double x, double v, double half_backlash, int region);
/* After-root: the region after CVODE's roots of x - half_backlash (found[0]) and x + half_backlash
 * (found[1]) with their directions; a crossing counts when it leaves the current region. */
int mesh_region_after_root(int region, const int found[2]);

#endif
