/* Seeded random FMI call-sequence fuzzer.
 *
 *   fuzz --vars build/M.vars --fmu-dir build/ctest/M [--lib SO] [--seeds N] [--first S]
 *        [--jobs J] [--timeout S] [--max-calls N]
 *   fuzz --vars ... --fmu-dir ... --replay SEED [--verbose]
 *
 * Each seed is one sequence of legal and illegal calls with random (also
 * absurd) arguments, run in its own forked child. A crash, a sequence that
 * takes longer than the time limit (killed by the parent), or any breach of
 * the importer's rule (fmi2OK with a non-finite output, doStep fmi2OK without
 * time advancing, an error without a message, a refused setter that changed
 * the model, unbalanced allocator callbacks) is a failure; its seed is printed
 * with the command that replays it. On win64, which has no fork, the sequences
 * run one after another in this process (a violation ends its sequence by
 * longjmp; a watchdog thread ends a hang, a crash ends the run, each with a
 * FAIL line naming the seed). --digest prints one line per passed sequence
 * with the fingerprint of the FMU's answers (digest.h), to compare platforms. */
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#ifndef _WIN32
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#endif

#include "digest.h"
#include "importer.h"
#include "platform.h"
#include "me_loop.h"
#include "profile.h"

/* ------------------------------------------------------------ randomness */

static uint64_t rng;

static uint64_t next_u64(void) {
    uint64_t z = (rng += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

static double uniform(void) { return (double)(next_u64() >> 11) * 0x1.0p-53; }
static int below(int n) { return (int)(next_u64() % (uint64_t)n); }
static int chance(double p) { return uniform() < p; }

static const double SPECIAL[] = {0.0,    -0.0,    NAN,   INFINITY, -INFINITY, 1e-320, -1e-320, 1e-300, 1e300,
                                 -1e300, DBL_MAX, -DBL_MAX, 1e19,  -1e19,     1e20,   3.6e13,  1e18,   500.0,
                                 1000.0, 80.0,    200.0, 5.0,      -5.0,      1.0,    -1.0,    2.0,    0.5};

static double log_uniform(double lo_exp, double hi_exp) {
    const double x = pow(10.0, lo_exp + (hi_exp - lo_exp) * uniform());
    return chance(0.5) ? x : -x;
}

static double random_real(const Var *v) {
    const int pick = below(10);
    if (pick < 3 && v && v->has_start) return v->start * (1.0 + 0.5 * (uniform() - 0.5)) + (v->start == 0.0 ? uniform() - 0.5 : 0.0);
    if (pick < 5) return 4.0 * (uniform() - 0.5);
    if (pick < 7) return SPECIAL[below((int)(sizeof SPECIAL / sizeof SPECIAL[0]))];
    if (pick < 8 && v && (v->has_min || v->has_max)) return v->has_min && chance(0.5) ? v->min - uniform() : (v->has_max ? v->max + uniform() : v->min);
    return log_uniform(-320.0, 308.0);
}

static fmi2ValueReference random_vr(char type) {
    const int pick = below(10);
    if (pick < 8) {
        /* mostly a variable of the wanted type, sometimes of any */
        for (int tries = 0; tries < 8; tries++) {
            const Var *v = &IMP.vars.v[below(IMP.vars.n)];
            if (v->type == type || pick == 7) return v->vr;
        }
        return IMP.vars.v[below(IMP.vars.n)].vr;
    }
    return pick == 8 ? vars_unused_vr(&IMP.vars, below(4)) : (fmi2ValueReference)next_u64();
}

/* ------------------------------------------------------------ the sequence */

enum { MAX_INSTANCES = 2, MAX_STATES_KEPT = 4, MAX_NX = 64 };

typedef struct {
    fmi2Component c;
    fmi2Type type;
    int phase; /* 0 instantiated, 1 init, 2 running, 3 terminated */
} Slot;

typedef struct {
    fmi2FMUstate s;
    int owner;
} Kept;

static Slot slots[MAX_INSTANCES];
static int n_slots;
static Kept kept[MAX_STATES_KEPT];
static unsigned char *bytes;
static size_t n_bytes;
static int verbose;

static void trace(const char *fmt, ...) CTEST_PRINTF(1, 2);
static void trace(const char *fmt, ...) {
    if (!verbose) return;
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "  call ");
    vfprintf(stderr, fmt, ap);
    fprintf(stderr, "\n");
    va_end(ap);
}

static const char *type_name(fmi2Type t) { return t == fmi2ModelExchange ? "ME" : "CS"; }

static void check_array(const char *fn, fmi2Status s, const double *x, size_t n) {
    if (s > fmi2Warning) return;
    /* only a variable's value may be beyond the double range (as +-inf, with a warning); derivatives and
     * event indicators never */
    const int values = !strcmp(fn, "fmi2GetReal");
    for (size_t i = 0; i < n; i++)
        if (!isfinite(x[i]) && !(values && unrepresentable_read(s, x[i]))) {
            violation(V_NONFINITE, "%s returned %s with element %zu = %g", fn, status_name(s), i, x[i]);
            return;
        }
}

/* A setter call: if refused, the instance must be unchanged. */
static void set_values(Slot *sl) {
    const int kind = below(4);
    const size_t n = (size_t)below(4);
    fmi2ValueReference vr[4];
    double r[4];
    fmi2Integer iv[4];
    fmi2Boolean bv[4];
    fmi2String sv[4] = {"a", "", "x", "y"};
    const char type = "RIBS"[kind];
    for (size_t i = 0; i < n; i++) {
        vr[i] = random_vr(type);
        const int k = vars_index(&IMP.vars, vr[i], type);
        r[i] = random_real(k >= 0 ? &IMP.vars.v[k] : NULL);
        iv[i] = chance(0.7) ? below(5) - 1 : (fmi2Integer)next_u64();
        bv[i] = chance(0.5);
    }
    const int null_vr = chance(0.05), null_val = chance(0.05);
    trace("%s fmi2Set%s(n=%zu, vr[0]=%u, value[0]=%.17g%s%s)", type_name(sl->type),
          kind == 0 ? "Real" : kind == 1 ? "Integer" : kind == 2 ? "Boolean" : "String", n, n ? vr[0] : 0,
          n ? (kind == 0 ? r[0] : (double)iv[0]) : 0.0, null_vr ? ", vr NULL" : "", null_val ? ", value NULL" : "");
    const fmi2ValueReference *pv = null_vr ? NULL : vr;
    switch (kind) {
    case 0: REFUSAL_KEEPS(sl->c, "fmi2SetReal", IMP.api.SetReal(sl->c, pv, n, null_val ? NULL : r)); break;
    case 1: REFUSAL_KEEPS(sl->c, "fmi2SetInteger", IMP.api.SetInteger(sl->c, pv, n, null_val ? NULL : iv)); break;
    case 2: REFUSAL_KEEPS(sl->c, "fmi2SetBoolean", IMP.api.SetBoolean(sl->c, pv, n, null_val ? NULL : bv)); break;
    default: REFUSAL_KEEPS(sl->c, "fmi2SetString", IMP.api.SetString(sl->c, pv, n, null_val ? NULL : sv)); break;
    }
}

/* An input's value reference, mostly; sometimes any (refused unless it is an input). */
static fmi2ValueReference random_input_vr(void) {
    if (chance(0.8))
        for (int tries = 0; tries < 16; tries++) {
            const Var *v = &IMP.vars.v[below(IMP.vars.n)];
            if (v->type == 'R' && !strcmp(v->causality, "input")) return v->vr;
        }
    return random_vr('R');
}

/* fmi2SetRealInputDerivatives (refused: the instance must be unchanged) and
 * fmi2GetRealOutputDerivatives (accepted: finite) with mostly order 1. */
static void input_output_derivatives(Slot *sl) {
    const size_t n = (size_t)below(4);
    fmi2ValueReference vr[4];
    fmi2Integer order[4];
    double r[4];
    for (size_t i = 0; i < n; i++) {
        vr[i] = random_input_vr();
        order[i] = chance(0.8) ? 1 : below(4) - 1;
        const int k = vars_index(&IMP.vars, vr[i], 'R');
        r[i] = chance(0.5) ? random_real(NULL) : random_real(k >= 0 ? &IMP.vars.v[k] : NULL);
    }
    if (chance(0.7)) {
        trace("%s fmi2SetRealInputDerivatives(n=%zu, vr[0]=%u, order[0]=%d, value[0]=%.17g)", type_name(sl->type), n,
              n ? vr[0] : 0, n ? order[0] : 0, n ? r[0] : 0.0);
        REFUSAL_KEEPS(sl->c, "fmi2SetRealInputDerivatives", IMP.api.SetRealInputDerivatives(sl->c, vr, n, order, r));
    } else {
        for (size_t i = 0; i < n; i++) vr[i] = random_vr('R');
        trace("%s fmi2GetRealOutputDerivatives(n=%zu, vr[0]=%u, order[0]=%d)", type_name(sl->type), n, n ? vr[0] : 0,
              n ? order[0] : 0);
        check_array("fmi2GetRealOutputDerivatives",
                    CALL("fmi2GetRealOutputDerivatives", IMP.api.GetRealOutputDerivatives(sl->c, vr, n, order, r)), r, n);
    }
}

static void get_values(Slot *sl) {
    const size_t n = (size_t)below(4);
    fmi2ValueReference vr[4];
    for (size_t i = 0; i < n; i++) vr[i] = random_vr('R');
    double r[4];
    fmi2Integer iv[4];
    const int kind = below(3);
    trace("%s fmi2Get%s(n=%zu, vr[0]=%u)", type_name(sl->type), kind == 0 ? "Real" : kind == 1 ? "Integer" : "Boolean", n,
          n ? vr[0] : 0);
    if (kind == 0) {
        check_array("fmi2GetReal", CALL("fmi2GetReal", IMP.api.GetReal(sl->c, vr, n, r)), r, n);
    } else if (kind == 1) {
        CALL("fmi2GetInteger", IMP.api.GetInteger(sl->c, vr, n, iv));
    } else {
        fmi2Boolean b[4];
        CALL("fmi2GetBoolean", IMP.api.GetBoolean(sl->c, vr, n, b));
    }
}

/* Ordinary steps are relative to the model's default step (its time unit may
 * be seconds or a dimensionless time); the absurd ones are absolute. */
static double random_step(void) {
    const double h = IMP.vars.step_size;
    const int pick = below(10);
    if (pick < 7) return h * (0.01 + 2.0 * uniform());
    if (pick < 9) {
        static const double H[] = {0.0, 1e-300, 4.9e-324, 1e19, 1e20, 1e300, DBL_MAX, -1.0, NAN, INFINITY, -INFINITY};
        const int k = below((int)(sizeof H / sizeof H[0]) + 3);
        return k == 0 ? h : k == 1 ? 1e3 * h : k == 2 ? 1e-9 * h : H[k - 3];
    }
    return h * fabs(log_uniform(-12.0, 3.0));
}

static void do_step(Slot *sl) {
    double t = 0.0;
    get_time(sl->c, &t);
    const double point = chance(0.9) ? t : random_real(NULL);
    const double h = random_step();
    trace("%s fmi2DoStep(%.17g, %.17g)", type_name(sl->type), point, h);
    checked_do_step(sl->c, point, h);
}

static void me_calls(Slot *sl) {
    const size_t nx = (size_t)IMP.vars.n_states, nz = (size_t)IMP.vars.n_events;
    if (nx > MAX_NX || nz > MAX_NX) return;
    double x[MAX_NX + 1], z[MAX_NX + 1];
    const size_t n_wrong = chance(0.1) ? (size_t)below(MAX_NX) : 0;
    double t = 0.0;
    get_time(sl->c, &t);
    switch (below(8)) {
    case 0: {
        const double nt = chance(0.8) ? t + IMP.vars.step_size * uniform() * 0.1 : random_real(NULL);
        trace("%s fmi2SetTime(%.17g)", type_name(sl->type), nt);
        Snapshot before, after;
        snapshot(sl->c, &before);
        const fmi2Status s = CALL("fmi2SetTime", IMP.api.SetTime(sl->c, nt));
        double back = NAN;
        if (s <= fmi2Warning && get_time(sl->c, &back) && !(fabs(back - nt) <= 1e-9 * fmax(1.0, fabs(nt))))
            violation(V_WRONG, "fmi2SetTime(%.17g) returned %s but the time reads %.17g", nt, status_name(s), back);
        if (s > fmi2Warning) {
            snapshot(sl->c, &after);
            const int d = snapshot_diff(&before, &after);
            if (d >= 0) violation(V_CHANGED, "fmi2SetTime was refused but changed %s", IMP.vars.v[d].name);
        }
        break;
    }
    case 1: {
        const size_t n = n_wrong ? n_wrong : nx;
        for (size_t i = 0; i < n && i <= MAX_NX; i++) x[i] = chance(0.8) ? 3.0 * (uniform() - 0.5) : random_real(NULL);
        trace("%s fmi2SetContinuousStates(n=%zu, x[0]=%.17g)", type_name(sl->type), n, x[0]);
        REFUSAL_KEEPS(sl->c, "fmi2SetContinuousStates", IMP.api.SetContinuousStates(sl->c, x, n > MAX_NX ? MAX_NX : n));
        break;
    }
    case 2: {
        const size_t n = n_wrong ? n_wrong : nx;
        trace("%s fmi2GetDerivatives(n=%zu)", type_name(sl->type), n);
        check_array("fmi2GetDerivatives", CALL("fmi2GetDerivatives", IMP.api.GetDerivatives(sl->c, x, n)), x, n);
        break;
    }
    case 3: {
        const size_t n = n_wrong ? n_wrong : nz;
        trace("%s fmi2GetEventIndicators(n=%zu)", type_name(sl->type), n);
        check_array("fmi2GetEventIndicators", CALL("fmi2GetEventIndicators", IMP.api.GetEventIndicators(sl->c, z, n)), z, n);
        break;
    }
    case 4: {
        trace("%s fmi2EnterEventMode + event iteration", type_name(sl->type));
        if (CALL("fmi2EnterEventMode", IMP.api.EnterEventMode(sl->c)) <= fmi2Warning) {
            fmi2EventInfo info;
            me_event_iteration(sl->c, t, &info);
        }
        break;
    }
    case 5:
        trace("%s fmi2EnterContinuousTimeMode", type_name(sl->type));
        CALL("fmi2EnterContinuousTimeMode", IMP.api.EnterContinuousTimeMode(sl->c));
        break;
    case 6: {
        fmi2Boolean e, term;
        trace("%s fmi2CompletedIntegratorStep", type_name(sl->type));
        CALL("fmi2CompletedIntegratorStep", IMP.api.CompletedIntegratorStep(sl->c, fmi2True, &e, &term));
        break;
    }
    default: {
        const double te = t + IMP.vars.step_size * uniform();
        trace("%s Model Exchange run to %.17g", type_name(sl->type), te);
        if (CALL("fmi2EnterEventMode", IMP.api.EnterEventMode(sl->c)) <= fmi2Warning) me_run(sl->c, t, te, IMP.vars.step_size / 50.0);
        break;
    }
    }
}

/* Issue 23.1: a state the FMU just produced is accepted back on the same instance, directly
 * and through bytes. Checked in the modes where fmi2SetReal of no variables is allowed (the
 * probe: Instantiated, Initialization, Event, Continuous-Time, StepComplete), so not for a
 * state taken in Terminated, StepFailed or Error. */
static void own_state_accepted(Slot *sl, fmi2FMUstate s) {
    mark_log();
    if (IMP.api.SetReal(sl->c, NULL, 0, NULL) != fmi2OK) return;
    if (CALL("fmi2SetFMUstate(its own state)", IMP.api.SetFMUstate(sl->c, s)) > fmi2Warning)
        violation(V_WRONG, "fmi2SetFMUstate refused a state the FMU had just produced: %s", IMP.last_message);
    size_t n = 0;
    if (CALL("fmi2SerializedFMUstateSize", IMP.api.SerializedFMUstateSize(sl->c, s, &n)) > fmi2Warning || !n ||
        n >= (1u << 24))
        return;
    unsigned char *b = malloc(n);
    fmi2FMUstate back = NULL;
    if (CALL("fmi2SerializeFMUstate", IMP.api.SerializeFMUstate(sl->c, s, (fmi2Byte *)b, n)) <= fmi2Warning) {
        if (CALL("fmi2DeSerializeFMUstate(its own state)", IMP.api.DeSerializeFMUstate(sl->c, (fmi2Byte *)b, n, &back)) >
            fmi2Warning)
            violation(V_WRONG, "fmi2DeSerializeFMUstate refused a state the FMU had just produced: %s", IMP.last_message);
        else if (CALL("fmi2SetFMUstate(its own deserialized state)", IMP.api.SetFMUstate(sl->c, back)) > fmi2Warning)
            violation(V_WRONG, "fmi2SetFMUstate refused a deserialized state the FMU had just produced: %s",
                      IMP.last_message);
    }
    if (back) IMP.api.FreeFMUstate(sl->c, &back);
    free(b);
}

static void state_calls(Slot *sl, int self) {
    const int k = below(MAX_STATES_KEPT);
    Kept *st = &kept[k];
    switch (below(6)) {
    case 0:
        trace("%s fmi2GetFMUstate(slot %d%s)", type_name(sl->type), k, st->s ? ", reused" : "");
        if (st->s && st->owner != self) break; /* a state is reused only by its owner */
        if (CALL("fmi2GetFMUstate", IMP.api.GetFMUstate(sl->c, &st->s)) <= fmi2Warning) {
            st->owner = self;
            own_state_accepted(sl, st->s);
        }
        break;
    case 1:
        if (!st->s) break;
        trace("%s fmi2SetFMUstate(slot %d, taken by instance %d)", type_name(sl->type), k, st->owner);
        REFUSAL_KEEPS(sl->c, "fmi2SetFMUstate", IMP.api.SetFMUstate(sl->c, st->s));
        break;
    case 2:
        if (!st->s || st->owner != self) break;
        trace("%s fmi2FreeFMUstate(slot %d)", type_name(sl->type), k);
        CALL("fmi2FreeFMUstate", IMP.api.FreeFMUstate(sl->c, &st->s));
        st->s = NULL;
        break;
    case 3: {
        if (!st->s) break;
        size_t n = 0;
        trace("%s serialize slot %d", type_name(sl->type), k);
        if (CALL("fmi2SerializedFMUstateSize", IMP.api.SerializedFMUstateSize(sl->c, st->s, &n)) <= fmi2Warning && n &&
            n < (1u << 24)) {
            free(bytes);
            bytes = malloc(n);
            n_bytes = n;
            if (CALL("fmi2SerializeFMUstate", IMP.api.SerializeFMUstate(sl->c, st->s, (fmi2Byte *)bytes, n)) > fmi2Warning) {
                free(bytes);
                bytes = NULL;
                n_bytes = 0;
            }
        }
        break;
    }
    default: {
        if (!bytes) break;
        /* the kept bytes, possibly damaged or cut */
        unsigned char *b = malloc(n_bytes);
        memcpy(b, bytes, n_bytes);
        size_t n = n_bytes;
        if (chance(0.3)) b[below((int)n)] ^= (unsigned char)(1 + below(255));
        if (chance(0.2)) n = (size_t)below((int)n);
        fmi2FMUstate s = NULL;
        trace("%s fmi2DeSerializeFMUstate(%zu of %zu bytes)", type_name(sl->type), n, n_bytes);
        if (CALL("fmi2DeSerializeFMUstate", IMP.api.DeSerializeFMUstate(sl->c, (fmi2Byte *)b, n, &s)) <= fmi2Warning) {
            REFUSAL_KEEPS(sl->c, "fmi2SetFMUstate(deserialized)", IMP.api.SetFMUstate(sl->c, s));
            CALL("fmi2FreeFMUstate", IMP.api.FreeFMUstate(sl->c, &s));
        }
        free(b);
        break;
    }
    }
}

/* A stiffness profile (FMUs with nLevels) of 1..64 levels, one variable per call in either order,
 * before initialization; in one of five, one entry is made inconsistent (a fraction off, a level
 * beyond nLevels), which fmi2ExitInitializationMode must refuse. */
static void set_profile(Slot *sl) {
    static Profile p;
    /* levels modulated by up to +-0.7: a strong parametric excitation, whose step Jacobian over a
     * 1000-period step can leave the double range (seeds 717 and 1617); the FMU then reads it as +-inf
     * with fmi2Warning and a message (INTERFACE.md), which is the one non-finite read the rule accepts
     * (unrepresentable_read) */
    /* levels past those drawn (the "left out" case below) read as zero, whatever ran before in
     * this process (a sequence must not depend on the ones before it: win64 and --no-fork) */
    memset(&p, 0, sizeof p);
    profile_random(&p, 1 + below(PROFILE_LEVELS_MAX), 0.7, uniform);
    if (chance(0.2)) {
        const int i = below(PROFILE_LEVELS_MAX);
        if (i < p.n) p.fraction[i] *= 0.5; else p.n = i;  /* a sum below 1, or levels left out */
    }
    profile_settings(&p, chance(0.5));
    trace("%s set a profile of %d levels (%d calls)", type_name(sl->type), p.n, p.n_settings);
    for (int i = 0; i < p.n_settings; i++) {
        const Var *v = vars_find(&IMP.vars, p.settings[i].name);
        if (!v) continue;
        if (v->type == 'R') {
            REFUSAL_KEEPS(sl->c, "fmi2SetReal", IMP.api.SetReal(sl->c, &v->vr, 1, &p.settings[i].value));
        } else {
            const fmi2Integer n = (fmi2Integer)p.settings[i].value;
            REFUSAL_KEEPS(sl->c, "fmi2SetInteger", IMP.api.SetInteger(sl->c, &v->vr, 1, &n));
        }
    }
}

/* One setting by name, one call, before initialization (a refusal must keep the instance). */
static void set_named(Slot *sl, const char *name, double value) {
    const Var *v = vars_find(&IMP.vars, name);
    if (!v) return;
    if (v->type == 'R') {
        REFUSAL_KEEPS(sl->c, "fmi2SetReal", IMP.api.SetReal(sl->c, &v->vr, 1, &value));
    } else {
        const fmi2Integer n = (fmi2Integer)value;
        REFUSAL_KEEPS(sl->c, "fmi2SetInteger", IMP.api.SetInteger(sl->c, &v->vr, 1, &n));
    }
}

/* The angle clock (FMUs with meshClock): meshClock = 1 with CVODE, tooth counts in the default radii's
 * ratio 3 : 4 and the gears turning, in random order; in one of five, one setting the joint check must
 * refuse at fmi2ExitInitializationMode (the exact solver, a tooth count off the ratio, omega_h set). */
static void set_angle_clock(Slot *sl) {
    const int k = 1 + below(20), bad = chance(0.2) ? 1 + below(3) : 0;
    const double w1 = chance(0.8) ? 400.0 * uniform() - 100.0 : random_real(NULL);
    const Setting settings[] = {{"meshClock", 1}, {"solver", bad == 1 ? 2 : 1}, {"z1", 3 * k},
                                {"z2", 4 * k + (bad == 2)}, {"omega_h", bad == 3 ? 5000.0 : 4000.0},
                                {"w1_start", w1}, {"w2_start", 0.75 * w1}};
    const int n = (int)(sizeof settings / sizeof settings[0]), reverse = chance(0.5);
    trace("%s set the angle clock (z1 = %d, w1 = %g, bad %d)", type_name(sl->type), 3 * k, w1, bad);
    for (int i = 0; i < n; i++) {
        const Setting *st = &settings[reverse ? n - 1 - i : i];
        set_named(sl, st->name, st->value);
    }
}

/* The next call of the lifecycle, so sequences reach the running modes. */
static void lifecycle_call(Slot *sl) {
    switch (sl->phase) {
    case 0: {
        const int tol = chance(0.2);
        const double start = chance(0.9) ? 0.0 : random_real(NULL);
        trace("%s fmi2SetupExperiment(start %.17g) + EnterInitializationMode", type_name(sl->type), start);
        REFUSAL_KEEPS(sl->c, "fmi2SetupExperiment", IMP.api.SetupExperiment(sl->c, tol, tol ? random_real(NULL) : 0.0, start, fmi2False, 0.0));
        if (CALL("fmi2EnterInitializationMode", IMP.api.EnterInitializationMode(sl->c)) <= fmi2Warning) {
            sl->phase = 1;
            if (profile_available() && chance(0.3)) set_profile(sl);
            if (vars_find(&IMP.vars, "meshClock") && chance(0.3)) set_angle_clock(sl);
        }
        break;
    }
    case 1:
        trace("%s fmi2ExitInitializationMode", type_name(sl->type));
        if (CALL("fmi2ExitInitializationMode", IMP.api.ExitInitializationMode(sl->c)) <= fmi2Warning) {
            sl->phase = 2;
            check_reals_finite(sl->c, "fmi2ExitInitializationMode");
            if (sl->type == fmi2ModelExchange) {
                double t = 0.0;
                get_time(sl->c, &t);
                fmi2EventInfo info;
                if (!me_event_iteration(sl->c, t, &info)) CALL("fmi2EnterContinuousTimeMode", IMP.api.EnterContinuousTimeMode(sl->c));
            }
        }
        break;
    case 2:
        if (sl->type == fmi2CoSimulation)
            do_step(sl);
        else
            me_calls(sl);
        break;
    default:
        trace("%s fmi2Reset", type_name(sl->type));
        if (CALL("fmi2Reset", IMP.api.Reset(sl->c)) <= fmi2Warning) sl->phase = 0;
        break;
    }
}

static void random_call(Slot *sl, int self) {
    switch (below(13)) {
    case 12: input_output_derivatives(sl); break;
    case 0:
    case 1: set_values(sl); break;
    case 2: get_values(sl); break;
    case 3: do_step(sl); break;
    case 4: me_calls(sl); break;
    case 5:
    case 6: state_calls(sl, self); break;
    case 7: {
        static const char *const names[] = {"EnterInitializationMode", "ExitInitializationMode", "Terminate", "Reset",
                                            "CancelStep"};
        const int k = below(5);
        trace("%s fmi2%s", type_name(sl->type), names[k]);
        fmi2Status s = fmi2OK;
        switch (k) {
        case 0: s = CALL("fmi2EnterInitializationMode", IMP.api.EnterInitializationMode(sl->c)); if (s <= fmi2Warning) sl->phase = 1; break;
        case 1: s = CALL("fmi2ExitInitializationMode", IMP.api.ExitInitializationMode(sl->c)); if (s <= fmi2Warning) sl->phase = 2; break;
        case 2: s = CALL("fmi2Terminate", IMP.api.Terminate(sl->c)); if (s <= fmi2Warning) sl->phase = 3; break;
        case 3: s = CALL("fmi2Reset", IMP.api.Reset(sl->c)); if (s <= fmi2Warning) sl->phase = 0; break;
        default: CALL("fmi2CancelStep", IMP.api.CancelStep(sl->c)); break;
        }
        break;
    }
    case 8: {
        double r = 0.0;
        trace("%s fmi2GetRealStatus", type_name(sl->type));
        const fmi2Status s = CALL("fmi2GetRealStatus", IMP.api.GetRealStatus(sl->c, (fmi2StatusKind)below(5), chance(0.05) ? NULL : &r));
        if (s <= fmi2Warning && !isfinite(r)) violation(V_NONFINITE, "fmi2GetRealStatus returned %s with %g", status_name(s), r);
        break;
    }
    case 9: {
        fmi2ValueReference u = random_vr('R'), k = random_vr('R');
        double seed = random_real(NULL), out = 0.0;
        trace("%s fmi2GetDirectionalDerivative(%u by %u, seed %g)", type_name(sl->type), u, k, seed);
        const fmi2Status s = CALL("fmi2GetDirectionalDerivative", IMP.api.GetDirectionalDerivative(sl->c, &u, 1, &k, 1, &seed, &out));
        if (s <= fmi2Warning && isfinite(seed) && !isfinite(out))
            violation(V_NONFINITE, "fmi2GetDirectionalDerivative returned %s with %g for a finite seed", status_name(s), out);
        break;
    }
    case 10: {
        trace("%s read every variable", type_name(sl->type));
        check_reals_finite(sl->c, "a read");
        break;
    }
    default: {
        const fmi2Boolean on = chance(0.5);
        trace("%s fmi2SetDebugLogging(%d)", type_name(sl->type), on);
        CALL("fmi2SetDebugLogging", IMP.api.SetDebugLogging(sl->c, on, 0, NULL));
        break;
    }
    }
}

static void run_sequence(uint64_t seed, int max_calls) {
    rng = seed * 0x2545f4914f6cdd1dULL + 1;
    n_slots = 1 + chance(0.25);
    memset(kept, 0, sizeof kept);
    bytes = NULL;
    n_bytes = 0;
    for (int i = 0; i < n_slots; i++) {
        fmi2Type type = IMP.vars.me && IMP.vars.cs ? (chance(0.5) ? fmi2ModelExchange : fmi2CoSimulation)
                                                   : (IMP.vars.cs ? fmi2CoSimulation : fmi2ModelExchange);
        trace("fmi2Instantiate(%s) as instance %d", type_name(type), i);
        slots[i] = (Slot){instantiate(type, i ? "fuzz1" : "fuzz0"), type, 0};
        if (!slots[i].c) {
            violation(V_WRONG, "fmi2Instantiate(%s) with valid arguments returned NULL", type_name(type));
            return;
        }
    }
    const int n_calls = 1 + below(max_calls);
    for (int i = 0; i < n_calls; i++) {
        const int k = below(n_slots);
        if (chance(0.5))
            lifecycle_call(&slots[k]);
        else
            random_call(&slots[k], k);
    }
    for (int k = 0; k < MAX_STATES_KEPT; k++)
        if (kept[k].s) CALL("fmi2FreeFMUstate", IMP.api.FreeFMUstate(slots[kept[k].owner].c, &kept[k].s));
    for (int i = 0; i < n_slots; i++) {
        trace("fmi2FreeInstance(instance %d)", i);
        IMP.api.FreeInstance(slots[i].c);
    }
    free(bytes);
    if (IMP.n_alloc != IMP.n_free)
        violation(V_MEMORY, "allocateMemory/freeMemory do not balance: %ld allocations, %ld frees", IMP.n_alloc, IMP.n_free);
}

/* ------------------------------------------------------------ the driver */

static int print_digest;

/* One sequence with its own allocator count; its digest line when it passed. */
static void run_counted(uint64_t seed, int max_calls) {
    IMP.n_alloc = IMP.n_free = 0;
    IMP.bytes_live = 0;
    digest_take();
    run_sequence(seed, max_calls);
    if (print_digest) printf("digest %016llx seed %llu\n", (unsigned long long)digest_take(), (unsigned long long)seed);
}

typedef struct {
    long by_kind[N_KINDS];
    unsigned long long failed;
    int printed, max_print;
} Tally;

static void report_failure(Tally *t, uint64_t seed, ViolationKind kind, const char *detail, int argc, char **argv);

/* Without fork: every sequence in this process, a violation ends it by longjmp (the instances it
 * had stay allocated: the run is short), the watchdog ends a hang with a FAIL line. */
static void run_in_process(unsigned long long first, unsigned long long seeds, int max_calls, double timeout,
                           Tally *tally, int argc, char **argv) {
    importer_set_mode(MODE_JUMP);
    for (volatile unsigned long long seed = first; seed < first + seeds; seed++) {
        char ctx[64];
        snprintf(ctx, sizeof ctx, "seed %llu", (unsigned long long)seed);
        IMP.context = ctx;
        jmp_buf back;
        IMP.jump = &back;
        platform_watchdog_arm(timeout, ctx, KIND_EXIT_BASE + V_HANG);
        const int code = setjmp(back);
        if (code == 0) run_counted(seed, max_calls);
        platform_watchdog_disarm();
        if (code) report_failure(tally, seed, (ViolationKind)(code - KIND_EXIT_BASE), "", argc, argv);
    }
}

#ifndef _WIN32
typedef struct {
    pid_t pid;
    uint64_t seed;
    double started;
    int killed;
} Child;
#endif

static const char *replay_line(char *buf, size_t n, int argc, char **argv, uint64_t seed) {
    size_t used = (size_t)snprintf(buf, n, "%s", argv[0]);
    for (int i = 1; i < argc && used < n; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--seeds") || !strcmp(a, "--first") || !strcmp(a, "--jobs") || !strcmp(a, "--max-failures")) {
            i++;
            continue;
        }
        used += (size_t)snprintf(buf + used, n - used, " %s", a);
    }
    if (used < n) snprintf(buf + used, n - used, " --replay %llu --verbose", (unsigned long long)seed);
    return buf;
}

int main(int argc, char **argv) {
    const char *vars = NULL, *dir = NULL, *lib = NULL;
    unsigned long long seeds = 1000, first = 1, replay = 0;
    int jobs = 1, have_replay = 0, max_calls = 60, max_print = 20, fork_sequences = PLATFORM_CAN_FORK;
    double timeout = 5.0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const int more = i + 1 < argc;
        if (!strcmp(a, "--vars") && more) vars = argv[++i];
        else if (!strcmp(a, "--fmu-dir") && more) dir = argv[++i];
        else if (!strcmp(a, "--lib") && more) lib = argv[++i];
        else if (!strcmp(a, "--seeds") && more) seeds = strtoull(argv[++i], NULL, 10);
        else if (!strcmp(a, "--first") && more) first = strtoull(argv[++i], NULL, 10);
        else if (!strcmp(a, "--jobs") && more) jobs = atoi(argv[++i]);
        else if (!strcmp(a, "--timeout") && more) timeout = atof(argv[++i]);
        else if (!strcmp(a, "--max-calls") && more) max_calls = atoi(argv[++i]);
        else if (!strcmp(a, "--max-failures") && more) max_print = atoi(argv[++i]);
        else if (!strcmp(a, "--replay") && more) replay = strtoull(argv[++i], NULL, 10), have_replay = 1;
        else if (!strcmp(a, "--verbose")) verbose = 1;
        else if (!strcmp(a, "--digest")) print_digest = 1;
        else if (!strcmp(a, "--no-fork")) fork_sequences = 0;
        else {
            fprintf(stderr, "usage: fuzz --vars FILE --fmu-dir DIR [--lib SO] [--seeds N] [--first S] [--jobs J]\n"
                            "            [--timeout S] [--max-calls N] [--max-failures N] [--digest] [--no-fork] | --replay SEED [--verbose]\n");
            return 2;
        }
    }
    if (!vars || (!dir && !lib) || jobs < 1 || max_calls < 1) {
        fprintf(stderr, "fuzz: --vars and --fmu-dir (or --lib) are needed\n");
        return 2;
    }
    if (!fork_sequences && jobs > 1) {
        fprintf(stderr, "fuzz: --jobs above 1 needs fork (not with --no-fork, nor on win64: the sequences run in this process)\n");
        return 2;
    }
    if (importer_load(lib, vars, dir)) return 2;
    if (print_digest) digest_install(&IMP.api);
    setvbuf(stdout, NULL, _IOLBF, 0);
    if (have_replay) {
        IMP.echo_log = verbose;
        IMP.context = "replay";
        importer_set_mode(MODE_COUNT);
        run_counted(replay, max_calls);
        printf("seed %llu: %d violations\n", replay, IMP.n_violations);
        return IMP.n_violations ? 1 : 0;
    }
    IMP.quiet = 1;
    Tally tally = {{0}, 0, 0, max_print};
    unsigned long long done = seeds;
    const double t0 = monotonic_seconds();
    if (!fork_sequences) run_in_process(first, seeds, max_calls, timeout, &tally, argc, argv);
#ifndef _WIN32
    else {
        importer_set_mode(MODE_EXIT);
        Child *running = calloc((size_t)jobs, sizeof *running);
        unsigned long long next = first;
        int active = 0;
        done = 0;
        while (done < seeds) {
            while (active < jobs && next < first + seeds) {
                int slot = 0;
                while (running[slot].pid) slot++;
                fflush(stdout);
                const pid_t pid = fork();
                if (pid < 0) {
                    perror("fork");
                    return 2;
                }
                if (pid == 0) {
                    char ctx[64];
                    snprintf(ctx, sizeof ctx, "seed %llu", next);
                    IMP.context = ctx;
                    run_counted(next, max_calls);
                    fflush(stdout);
                    _exit(0);
                }
                running[slot] = (Child){pid, next, monotonic_seconds(), 0};
                next++;
                active++;
            }
            int status;
            const pid_t pid = waitpid(-1, &status, WNOHANG);
            if (pid == 0 || (pid < 0 && errno == EINTR)) {
                const double t = monotonic_seconds();
                for (int i = 0; i < jobs; i++)
                    if (running[i].pid && !running[i].killed && t - running[i].started > timeout) {
                        kill(running[i].pid, SIGKILL);
                        running[i].killed = 1;
                    }
                usleep(200);
                continue;
            }
            if (pid < 0) {
                perror("waitpid");
                return 2;
            }
            int slot = 0;
            while (slot < jobs && running[slot].pid != pid) slot++;
            if (slot == jobs) continue;
            const Child ch = running[slot];
            running[slot].pid = 0;
            active--;
            done++;
            ViolationKind kind = V_NONE;
            if (ch.killed) kind = V_HANG;
            else if (WIFSIGNALED(status)) kind = V_CRASH;
            else if (WEXITSTATUS(status) >= KIND_EXIT_BASE && WEXITSTATUS(status) < KIND_EXIT_BASE + N_KINDS)
                kind = (ViolationKind)(WEXITSTATUS(status) - KIND_EXIT_BASE);
            else if (WEXITSTATUS(status) != 0) kind = V_OTHER;
            if (kind == V_NONE) continue;
            report_failure(&tally, ch.seed, kind,
                           kind == V_CRASH ? (WTERMSIG(status) == SIGSEGV ? " (SIGSEGV)" : " (signal)") : "", argc, argv);
        }
        free(running);
    }
#endif
    const double elapsed = monotonic_seconds() - t0;
    const unsigned long long failed = tally.failed;
    printf("fuzz: %llu sequences (seeds %llu..%llu) in %.1f s on %d jobs, %llu failed", done, first, first + seeds - 1,
           elapsed, jobs, failed);
    for (int k = 1; k < N_KINDS; k++)
        if (tally.by_kind[k]) printf(", %s %ld", kind_names[k], tally.by_kind[k]);
    printf("\n");
    printf("%llu passed, %llu failed\n", done - failed, failed);
    return failed ? 1 : 0;
}

static void report_failure(Tally *t, uint64_t seed, ViolationKind kind, const char *detail, int argc, char **argv) {
    char line[2048];
    t->failed++;
    t->by_kind[kind]++;
    if (t->printed++ < t->max_print)
        printf("FAIL seed %llu: %s%s; replay: %s\n", (unsigned long long)seed, kind_names[kind], detail,
               replay_line(line, sizeof line, argc, argv, seed));
}
