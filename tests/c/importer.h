/* A plain-C FMI 2.0 importer for tests: loads an FMU's shared library with
 * dlopen, provides real callbacks (a logger that records messages, a counting
 * allocator) and applies the project's rule to every call:
 *
 *   every call returns a status with the right result, or fmi2Error /
 *   fmi2Discard with a logged message; never a crash, never fmi2OK with a
 *   non-finite output, never fmi2OK from doStep without time advancing, and a
 *   refused setter leaves the instance as it was.
 *
 * Violations are reported through violation(); what happens then (count and
 * go on, or end the process with the kind as exit code) is the caller's
 * choice, see importer_set_mode(). */
#ifndef CTEST_IMPORTER_H
#define CTEST_IMPORTER_H

#include <setjmp.h>
#include <stddef.h>

#include "fmi2FunctionTypes.h"
#include "vars.h"

#define FMI2_FUNCTIONS(X)                                                                            \
    X(GetTypesPlatform) X(GetVersion) X(SetDebugLogging) X(Instantiate) X(FreeInstance)              \
    X(SetupExperiment) X(EnterInitializationMode) X(ExitInitializationMode) X(Terminate) X(Reset)    \
    X(GetReal) X(GetInteger) X(GetBoolean) X(GetString) X(SetReal) X(SetInteger) X(SetBoolean)       \
    X(SetString) X(GetFMUstate) X(SetFMUstate) X(FreeFMUstate) X(SerializedFMUstateSize)            \
    X(SerializeFMUstate) X(DeSerializeFMUstate) X(GetDirectionalDerivative) X(EnterEventMode)       \
    X(NewDiscreteStates) X(EnterContinuousTimeMode) X(CompletedIntegratorStep) X(SetTime)           \
    X(SetContinuousStates) X(GetDerivatives) X(GetEventIndicators) X(GetContinuousStates)           \
    X(GetNominalsOfContinuousStates) X(SetRealInputDerivatives) X(GetRealOutputDerivatives)         \
    X(DoStep) X(CancelStep) X(GetStatus) X(GetRealStatus) X(GetIntegerStatus) X(GetBooleanStatus)  \
    X(GetStringStatus)

typedef struct {
    void *handle;
#define CTEST_MEMBER(name) fmi2##name##TYPE *name;
    FMI2_FUNCTIONS(CTEST_MEMBER)
#undef CTEST_MEMBER
} Fmi2Api;

/* Kinds of rule violation; the fuzzer's children exit with KIND_EXIT_BASE + kind. */
typedef enum {
    V_NONE = 0,
    V_CRASH,     /* signal other than the timeout's */
    V_HANG,      /* over the time limit */
    V_NONFINITE, /* fmi2OK (or Warning) with a NaN or infinite output */
    V_STUCK,     /* doStep fmi2OK but time did not reach t + h */
    V_UNLOGGED,  /* fmi2Error/Discard/Fatal (or a refused instantiate) without a logged message */
    V_CHANGED,   /* a refused setter changed the instance */
    V_WRONG,     /* a wrong result or an accepted call that had to be refused */
    V_MEMORY,    /* the counting allocator does not balance, or heap growth over cycles */
    V_OTHER,     /* the child ended in another unexpected way */
    N_KINDS
} ViolationKind;

enum { KIND_EXIT_BASE = 40 };

extern const char *const kind_names[N_KINDS];

/* what a violation does: count it and go on; end the process with KIND_EXIT_BASE + kind (a forked
 * child); or longjmp to IMP.jump with that value (in process, where there is no fork) */
typedef enum { MODE_COUNT, MODE_EXIT, MODE_JUMP } ViolationMode;

typedef struct {
    Fmi2Api api;
    Vars vars;
    char resource_uri[1200];
    /* logger records */
    int n_messages, n_errors; /* since the last mark_log() */
    char last_message[512];
    int echo_log;             /* print every message (replay/verbose) */
    /* counting allocator */
    long n_alloc, n_free;
    size_t bytes_live;
    /* violations */
    ViolationMode mode;
    int n_violations;
    int by_kind[N_KINDS];
    const char *context; /* printed with violations: the case or the call sequence */
    jmp_buf *jump;       /* MODE_JUMP's way back */
    int quiet;
} Importer;

extern Importer IMP;

/* Loads binaries/linux64/<model>.so below 'unpacked' (an unzipped FMU) or a
 * .so given directly, and the variable list. Returns 0, or -1 with a message. */
int importer_load(const char *library, const char *vars_file, const char *unpacked_dir);
void importer_set_mode(ViolationMode mode);

/* printf-checked arguments; on win64 the C99 printf of mingw (__USE_MINGW_ANSI_STDIO), not msvcrt's */
#ifdef _WIN32
#define CTEST_PRINTF(f, a) __attribute__((format(gnu_printf, f, a)))
#else
#define CTEST_PRINTF(f, a) __attribute__((format(printf, f, a)))
#endif
void violation(ViolationKind kind, const char *fmt, ...) CTEST_PRINTF(2, 3);

/* Logger bookkeeping: mark before a call, then ask whether it logged. */
void mark_log(void);
/* The one accepted non-finite read (INTERFACE.md of the gear models): a value beyond the double range
 * (a step Jacobian of a strongly parametric excitation over a long step) reads as +-inf with fmi2Warning
 * and a message logged at warning level since the last mark_log(). NaN, fmi2OK, or no message: not. */
int unrepresentable_read(fmi2Status s, double x);

/* ---- instances */
extern fmi2CallbackFunctions CALLBACKS;
fmi2Component instantiate(fmi2Type type, const char *name);
/* Instantiate, SetupExperiment(start), EnterInit, apply settings, ExitInit.
 * Returns NULL (after freeing) when any step is refused. */
typedef struct {
    const char *name;
    double value; /* integers are given as doubles */
} Setting;
fmi2Component start_instance(fmi2Type type, double start, const Setting *settings, int n_settings);
/* Settings are applied with the setter of the variable's type; returns the status. */
fmi2Status apply_setting(fmi2Component c, const char *name, double value);

/* ---- checked calls: apply the rule, return the status */
const char *status_name(fmi2Status s);
fmi2Status checked(const char *fn, fmi2Status s);
/* The call under test: clears the log record first, then checks the status. */
#define CALL(fn, call) (mark_log(), checked((fn), (call)))
/* A call that had to be refused: fmi2Error or fmi2Discard with a message. */
void expect_refused(const char *fn, fmi2Status s);

/* Reads the FMU's time (independent variable, else the last successful time). */
int get_time(fmi2Component c, double *t);
/* Every Real variable through fmi2GetReal one at a time: fmi2OK with a
 * non-finite value is a violation. */
void check_reals_finite(fmi2Component c, const char *after);
/* doStep with every check of the rule: status, time advance, finite outputs. */
fmi2Status checked_do_step(fmi2Component c, double t, double h);

/* A snapshot of every Real and Integer variable (status and bits), to see
 * whether a refused call changed the instance. */
typedef struct {
    int n;
    int status[VARS_MAX];
    unsigned long long bits[VARS_MAX];
} Snapshot;
void snapshot(fmi2Component c, Snapshot *s);
/* Compares; returns the index of the first variable that differs, or -1. */
int snapshot_diff(const Snapshot *a, const Snapshot *b);
/* Runs a setter-like call and checks: status per the rule, and if refused,
 * that nothing changed. */
#define REFUSAL_CHECK(c, fn, call, must)                                                            \
    do {                                                                                             \
        Snapshot before_, after_;                                                                    \
        snapshot((c), &before_);                                                                     \
        mark_log();                                                                                  \
        fmi2Status st_ = checked((fn), (call));                                                      \
        if (must) expect_refused((fn), st_);                                                         \
        if (st_ >= fmi2Discard) {                                                                    \
            snapshot((c), &after_);                                                                  \
            int d_ = snapshot_diff(&before_, &after_);                                               \
            if (d_ >= 0)                                                                             \
                violation(V_CHANGED, "%s returned %s but changed %s", (fn), status_name(st_),        \
                          IMP.vars.v[d_].name);                                                      \
        }                                                                                            \
    } while (0)
/* May be accepted; if refused, nothing changed. */
#define REFUSAL_KEEPS(c, fn, call) REFUSAL_CHECK(c, fn, call, 0)
/* Must be refused, and nothing changed. */
#define MUST_REFUSE(c, fn, call) REFUSAL_CHECK(c, fn, call, 1)

/* Wall-clock seconds for time limits and reports. */
double monotonic_seconds(void);

/* Serialized state of an instance's current state into a malloc'd buffer. */
unsigned char *serialize_current(fmi2Component c, size_t *size);

#endif
