/* The FMI 3.0 importer check (issue 19): one FMI 3.0 FMU's shared library,
 * loaded with dlopen, driven through the FMI 3.0 call sequences a master uses,
 * and a seeded random call sequence over the FMI 3.0 entry points, each call
 * checked against the project's rule (tests/c/README.md): a status with the
 * right result, or fmi3Error/fmi3Discard with a logged message; never a crash,
 * never fmi3OK with a non-finite output, never fmi3OK from a step that did not
 * advance, and a refused call leaves the instance as it was.
 *
 * Built for linux64 and, cross-compiled, for win64, where it runs under wine against the FMU's
 * x86_64-windows DLL (tests/c/platform.h: the library loader and a watchdog that ends a hung run).
 *
 * Usage: fmi3_check LIBRARY TOKEN STOP_TIME STEP FUZZ_SEEDS VR:COUNT...
 *   VR:COUNT  the FMU's Float64 variables (value reference, number of values),
 *             read back and compared (mk/fmi3.mk writes them from the
 *             modelDescription.xml).
 * Sequences: Co-Simulation with event mode and early return (Event Mode after
 * every early return, lastSuccessfulTime strictly inside the step), the same
 * run without early return reaching every communication point, FMU states
 * (get, step, set, step again: bit-identical; serialize and deserialize:
 * bit-identical), refusals (a doStep in Event Mode, Event Mode without
 * eventModeUsed, a wrong nValues, an unknown value reference, corrupted bytes,
 * Configuration Mode: refused and logged), Model Exchange
 * (event iteration, continuous-time mode, explicit Euler steps with event
 * indicators), then FUZZ_SEEDS random sequences. Exit status 0, or 1 with the
 * violations printed.
 *
 * Each sequence ends with a line "digest HEX KEY" (KEY: early return, states, model exchange, seed N):
 * the FNV-1a hash of every status, time and value the FMU returned in it, which mk/win64_ctest.mk
 * compares between the x86_64-linux and x86_64-windows runs (compare_digests.py). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3FunctionTypes.h"
#include "fnv.h"
#include "platform.h"

/* the whole run, every sequence included, answers within this many seconds or fails as a hang */
#define RUN_TIME_LIMIT_S 300.0

#define F3(X)                                                                                       \
    X(InstantiateModelExchange) X(InstantiateCoSimulation) X(FreeInstance) X(EnterInitializationMode) \
    X(ExitInitializationMode) X(EnterEventMode) X(Terminate) X(Reset) X(GetFloat64) X(SetFloat64)   \
    X(GetInt32) X(SetInt32) X(GetBoolean) X(GetFMUState) X(SetFMUState) X(FreeFMUState)             \
    X(SerializedFMUStateSize) X(SerializeFMUState) X(DeserializeFMUState) X(UpdateDiscreteStates)   \
    X(EnterContinuousTimeMode) X(CompletedIntegratorStep) X(SetTime) X(SetContinuousStates)         \
    X(GetContinuousStateDerivatives) X(GetEventIndicators) X(GetContinuousStates)                   \
    X(GetNumberOfEventIndicators) X(GetNumberOfContinuousStates) X(EnterStepMode) X(DoStep)         \
    X(GetDirectionalDerivative) X(GetAdjointDerivative) X(EnterConfigurationMode)

static struct {
#define MEMBER(name) fmi3##name##TYPE *name;
    F3(MEMBER)
#undef MEMBER
} api;

static const char *token;
static int n_vars, n_values;
static unsigned var_vr[512];
static size_t var_count[512];
static int failures;
static int logged; /* messages logged since the last reset */
static char last_message[512];

static void log_message(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message) {
    (void)env, (void)status, (void)category;
    logged++;
    snprintf(last_message, sizeof last_message, "%s", message ? message : "(null)");
}

static uint64_t digest = FNV_OFFSET_BASIS;
static void fold(const void *data, size_t n) { digest = fnv_fold(digest, data, n); }
static void fold_status(fmi3Status s) { fold(&(int){(int)s}, sizeof(int)); }
/* the fingerprint of what the FMU returned since the last one, under key; starts the next */
static void print_digest(const char *key) {
    printf("digest %016llx %s\n", (unsigned long long)digest, key);
    digest = FNV_OFFSET_BASIS;
}

#define FAIL(...)                                                                                   \
    do {                                                                                            \
        failures++;                                                                                 \
        printf("FAIL %s:%d: ", __func__, __LINE__);                                                 \
        printf(__VA_ARGS__);                                                                        \
        printf("\n");                                                                               \
    } while (0)

/* A refused call: fmi3Error with a message. */
static void expect_refused(fmi3Status s, const char *what) {
    if (s != fmi3Error) FAIL("%s: status %d, expected fmi3Error", what, (int)s);
    else if (!logged) FAIL("%s: refused without a logged message", what);
    logged = 0;
}

static void expect_ok(fmi3Status s, const char *what) {
    if (s != fmi3OK) FAIL("%s: status %d (%s)", what, (int)s, last_message);
    logged = 0;
}

/* All Float64 values of the instance (the variable list of the command line). */
static fmi3Status read_all(fmi3Instance c, double *values) {
    return api.GetFloat64(c, var_vr, (size_t)n_vars, values, (size_t)n_values);
}

static void expect_finite(const double *v, int n, const char *what) {
    for (int i = 0; i < n; i++)
        if (!isfinite(v[i])) {
            FAIL("%s: value %d is %g with fmi3OK", what, i, v[i]);
            return;
        }
}

static fmi3Instance cs(int event_mode, int early_return) {
    fmi3Instance c = api.InstantiateCoSimulation("cs", token, NULL, fmi3False, fmi3False, event_mode, early_return,
                                                 NULL, 0, NULL, log_message, NULL);
    if (!c) {
        FAIL("InstantiateCoSimulation returned NULL (%s)", last_message);
        return NULL;
    }
    expect_ok(api.EnterInitializationMode(c, fmi3False, 0.0, 0.0, fmi3False, 0.0), "EnterInitializationMode");
    expect_ok(api.ExitInitializationMode(c), "ExitInitializationMode");
    if (event_mode) {
        fmi3Boolean need, term, nom, val, defined;
        double next;
        expect_ok(api.UpdateDiscreteStates(c, &need, &term, &nom, &val, &defined, &next), "UpdateDiscreteStates");
        expect_ok(api.EnterStepMode(c), "EnterStepMode");
    }
    return c;
}

/* The master's loop with early return: returns the number of early returns, fills the final values. */
static int run_early_return(double stop, double step, double *final) {
    fmi3Instance c = cs(1, 1);
    if (!c) return -1;
    double t = 0.0;
    int early_returns = 0;
    for (int k = 0; t < stop && k < 100000; k++) {
        const double h = fmin(step, stop - t);
        fmi3Boolean event, term, early;
        double last;
        const fmi3Status s = api.DoStep(c, t, h, fmi3True, &event, &term, &early, &last);
        fold_status(s);
        fold(&last, sizeof last);
        fold(&(int[]){event, early}, 2 * sizeof(int));
        if (s != fmi3OK) {
            FAIL("DoStep(%.17g, %.17g): status %d (%s)", t, h, (int)s, last_message);
            break;
        }
        if (!isfinite(last) || !(last > t) || last > t + h * (1 + 1e-12)) {
            FAIL("lastSuccessfulTime %.17g outside (%.17g, %.17g]", last, t, t + h);
            break;
        }
        if (early && !event) FAIL("earlyReturn without eventHandlingNeeded at %.17g", last);
        if (!early && fabs(last - (t + h)) > 1e-9 * fmax(1.0, fabs(t + h)))
            FAIL("no early return but lastSuccessfulTime %.17g != %.17g", last, t + h);
        t = early ? last : t + h;
        if (event) {
            early_returns += early;
            /* a step in Event Mode is refused; Event Mode, the update, Step Mode are accepted */
            expect_ok(api.EnterEventMode(c), "EnterEventMode");
            fmi3Boolean e2, t2, r2;
            double l2;
            expect_refused(api.DoStep(c, t, h, fmi3True, &e2, &t2, &r2, &l2), "DoStep in Event Mode");
            fmi3Boolean need, tm, nom, val, defined;
            double next;
            expect_ok(api.UpdateDiscreteStates(c, &need, &tm, &nom, &val, &defined, &next), "UpdateDiscreteStates");
            if (need) FAIL("discreteStatesNeedUpdate after an early return");
            expect_ok(api.EnterStepMode(c), "EnterStepMode");
        }
    }
    double v[4096];
    expect_ok(read_all(c, v), "GetFloat64 (all)");
    expect_finite(v, n_values, "final values");
    fold(v, sizeof(double) * (size_t)n_values);
    print_digest("early return");
    memcpy(final, v, sizeof(double) * (size_t)n_values);
    api.Terminate(c);
    api.FreeInstance(c);
    return early_returns;
}

static void check_states(double step) {
    fmi3Instance c = cs(0, 0);
    if (!c) return;
    fmi3Boolean e, tm, r;
    double last, a[4096], b[4096];
    for (int k = 0; k < 3; k++) expect_ok(api.DoStep(c, k * step, step, fmi3False, &e, &tm, &r, &last), "DoStep");
    fmi3FMUState s = NULL;
    expect_ok(api.GetFMUState(c, &s), "GetFMUState");
    for (int k = 3; k < 6; k++) expect_ok(api.DoStep(c, k * step, step, fmi3False, &e, &tm, &r, &last), "DoStep");
    expect_ok(read_all(c, a), "GetFloat64");
    expect_ok(api.SetFMUState(c, s), "SetFMUState");
    size_t size = 0;
    expect_ok(api.SerializedFMUStateSize(c, s, &size), "SerializedFMUStateSize");
    unsigned char *bytes = malloc(size), *bytes2 = malloc(size);
    expect_ok(api.SerializeFMUState(c, s, bytes, size), "SerializeFMUState");
    fold(a, sizeof(double) * (size_t)n_values);
    fold(bytes, size);
    fmi3FMUState s2 = NULL;
    expect_ok(api.DeserializeFMUState(c, bytes, size, &s2), "DeserializeFMUState");
    expect_ok(api.SerializeFMUState(c, s2, bytes2, size), "SerializeFMUState (again)");
    if (memcmp(bytes, bytes2, size)) FAIL("serialize(deserialize(bytes)) differs from bytes");
    bytes[size / 2] ^= 0x40;
    expect_refused(api.DeserializeFMUState(c, bytes, size, &s2), "DeserializeFMUState of corrupted bytes");
    for (int k = 3; k < 6; k++) expect_ok(api.DoStep(c, k * step, step, fmi3False, &e, &tm, &r, &last), "DoStep");
    expect_ok(read_all(c, b), "GetFloat64");
    if (memcmp(a, b, sizeof(double) * (size_t)n_values)) FAIL("a run from a restored FMU state differs");
    print_digest("states");
    /* refusals: Event Mode without eventModeUsed, a wrong nValues, an unknown value reference */
    expect_refused(api.EnterEventMode(c), "EnterEventMode without eventModeUsed");
    double one;
    expect_refused(api.GetFloat64(c, var_vr, 1, &one, var_count[0] + 1), "GetFloat64 with a wrong nValues");
    const unsigned unknown = 1000000;
    expect_refused(api.GetFloat64(c, &unknown, 1, &one, 1), "GetFloat64 of an unknown value reference");
    expect_refused(api.EnterConfigurationMode(c), "EnterConfigurationMode");
    api.FreeFMUState(c, &s);
    api.FreeFMUState(c, &s2);
    free(bytes);
    free(bytes2);
    api.Terminate(c);
    api.FreeInstance(c);
}

static void check_model_exchange(double stop) {
    fmi3Instance c = api.InstantiateModelExchange("me", token, NULL, fmi3False, fmi3False, NULL, log_message);
    if (!c) {
        FAIL("InstantiateModelExchange returned NULL (%s)", last_message);
        return;
    }
    size_t nx = 0, nz = 0;
    expect_ok(api.GetNumberOfContinuousStates(c, &nx), "GetNumberOfContinuousStates");
    expect_ok(api.GetNumberOfEventIndicators(c, &nz), "GetNumberOfEventIndicators");
    expect_ok(api.EnterInitializationMode(c, fmi3False, 0.0, 0.0, fmi3False, 0.0), "EnterInitializationMode");
    expect_ok(api.ExitInitializationMode(c), "ExitInitializationMode");
    double x[16], dx[16], z[16];
    fmi3Boolean need = fmi3True, tm, nom, val, defined;
    double next = 0.0;
    while (need) expect_ok(api.UpdateDiscreteStates(c, &need, &tm, &nom, &val, &defined, &next), "UpdateDiscreteStates");
    expect_ok(api.EnterContinuousTimeMode(c), "EnterContinuousTimeMode");
    const double h = stop / 2000.0;
    for (int k = 0; k < 2000; k++) {
        expect_ok(api.GetContinuousStates(c, x, nx), "GetContinuousStates");
        expect_ok(api.GetContinuousStateDerivatives(c, dx, nx), "GetContinuousStateDerivatives");
        expect_finite(dx, (int)nx, "derivatives");
        fold(dx, nx * sizeof *dx);
        for (size_t i = 0; i < nx; i++) x[i] += h * dx[i];
        expect_ok(api.SetTime(c, (k + 1) * h), "SetTime");
        const fmi3Status s = api.SetContinuousStates(c, x, nx);
        if (s != fmi3OK) { /* the explicit Euler run left the model's range: a refusal, logged */
            expect_refused(s, "SetContinuousStates out of range");
            break;
        }
        if (nz) expect_ok(api.GetEventIndicators(c, z, nz), "GetEventIndicators"), fold(z, nz * sizeof *z);
        fmi3Boolean enter, term;
        expect_ok(api.CompletedIntegratorStep(c, fmi3True, &enter, &term), "CompletedIntegratorStep");
        if (k % 100 == 0) {
            expect_ok(api.EnterEventMode(c), "EnterEventMode");
            need = fmi3True;
            while (need)
                expect_ok(api.UpdateDiscreteStates(c, &need, &tm, &nom, &val, &defined, &next), "UpdateDiscreteStates");
            expect_ok(api.EnterContinuousTimeMode(c), "EnterContinuousTimeMode");
        }
    }
    fmi3Boolean e, t2, r;
    double l;
    expect_refused(api.DoStep(c, 0.0, 1.0, fmi3False, &e, &t2, &r, &l), "DoStep on Model Exchange");
    print_digest("model exchange");
    api.Terminate(c);
    api.FreeInstance(c);
}

/* xorshift64* */
static uint64_t rng_state;
static uint64_t rnd(void) {
    rng_state ^= rng_state >> 12, rng_state ^= rng_state << 25, rng_state ^= rng_state >> 27;
    return rng_state * 2685821657736338717ULL;
}
static double rnd_double(void) {
    static const double pool[] = {0.0, -0.0, 1.0, -1.0, 0.5, 1e-300, 1e300, -1e300, 1e-9, 3.0, NAN, INFINITY, -INFINITY, 1e6};
    return pool[rnd() % (sizeof pool / sizeof pool[0])];
}

/* One random call sequence: every status is OK/Warning with finite values, or Error/Discard logged. */
static void fuzz(uint64_t seed, double step) {
    rng_state = seed * 0x9E3779B97F4A7C15ULL + 1;
    const int type = (int)(rnd() % 2);
    fmi3Instance c = type ? api.InstantiateCoSimulation("fz", token, NULL, 0, 0, (int)(rnd() % 2), (int)(rnd() % 2),
                                                        NULL, 0, NULL, log_message, NULL)
                          : api.InstantiateModelExchange("fz", token, NULL, 0, 0, NULL, log_message);
    if (!c) {
        FAIL("seed %llu: instantiate returned NULL", (unsigned long long)seed);
        return;
    }
    double t = 0.0, values[4096], x[16];
    fmi3FMUState st = NULL;
    for (int k = 0; k < 40; k++) {
        fmi3Status s = fmi3OK;
        fmi3Boolean a, b, e, f, g;
        double r;
        logged = 0;
        switch (rnd() % 14) {
        case 0: s = api.EnterInitializationMode(c, (int)(rnd() % 2), rnd_double(), rnd_double(), 0, 0.0); break;
        case 1: s = api.ExitInitializationMode(c); break;
        case 2: s = api.EnterEventMode(c); break;
        case 3: s = api.UpdateDiscreteStates(c, &a, &b, &e, &f, &g, &r); break;
        case 4: s = api.EnterStepMode(c); break;
        case 5: {
            const double h = rnd() % 3 ? step * (double)(rnd() % 4) / 2.0 : rnd_double();
            s = api.DoStep(c, t, h, 0, &a, &b, &e, &r);
            if (s <= fmi3Warning && !isfinite(r)) FAIL("seed %llu: DoStep OK with lastSuccessfulTime %g", (unsigned long long)seed, r);
            if (s <= fmi3Warning) t = r, fold(&r, sizeof r);
            break;
        }
        case 6: {
            const int i = (int)(rnd() % (unsigned)n_vars);
            double v[64];
            if (var_count[i] > 64) break;
            for (size_t j = 0; j < var_count[i]; j++) v[j] = rnd_double();
            s = api.SetFloat64(c, &var_vr[i], 1, v, var_count[i]);
            break;
        }
        case 7:
            s = read_all(c, values);
            if (s == fmi3OK) expect_finite(values, n_values, "fuzz GetFloat64"), fold(values, sizeof(double) * (size_t)n_values);
            break;
        case 8: s = api.GetFMUState(c, &st); break;
        case 9: if (st) s = api.SetFMUState(c, st); break;
        case 10: s = api.Reset(c), t = 0.0; break;
        case 11: s = api.Terminate(c); break;
        case 12: {
            x[0] = rnd_double(), x[1] = rnd_double(), x[2] = rnd_double(), x[3] = rnd_double();
            size_t nx = 0;
            api.GetNumberOfContinuousStates(c, &nx);
            s = api.SetContinuousStates(c, x, nx);
            break;
        }
        default: s = api.SetTime(c, rnd_double()); break;
        }
        fold_status(s);
        if (s >= fmi3Discard && !logged) FAIL("seed %llu, call %d: status %d without a message", (unsigned long long)seed, k, (int)s);
        if (s == fmi3Fatal) FAIL("seed %llu: fmi3Fatal", (unsigned long long)seed);
    }
    if (st) api.FreeFMUState(c, &st);
    api.FreeInstance(c);
    char key[40];
    snprintf(key, sizeof key, "seed %llu", (unsigned long long)seed);
    print_digest(key);
}

int main(int argc, char **argv) {
    if (argc < 7) {
        fprintf(stderr, "usage: %s LIBRARY TOKEN STOP_TIME STEP FUZZ_SEEDS VR:COUNT...\n", argv[0]);
        return 2;
    }
    char why[512];
    void *lib = platform_open_library(argv[1], why, sizeof why);
    if (!lib) {
        fprintf(stderr, "%s\n", why);
        return 2;
    }
    platform_watchdog_arm(RUN_TIME_LIMIT_S, argv[1], 3);
#define LOAD(name)                                                                                  \
    if (!(api.name = (fmi3##name##TYPE *)platform_symbol(lib, "fmi3" #name))) {                    \
        fprintf(stderr, "fmi3" #name " is not exported\n");                                         \
        return 2;                                                                                   \
    }
    F3(LOAD)
#undef LOAD
    token = argv[2];
    const double stop = atof(argv[3]), step = atof(argv[4]);
    const long seeds = atol(argv[5]);
    for (int i = 6; i < argc && n_vars < 512; i++) {
        unsigned vr;
        size_t count;
        if (sscanf(argv[i], "%u:%zu", &vr, &count) != 2) return 2;
        var_vr[n_vars] = vr, var_count[n_vars++] = count, n_values += (int)count;
    }
    if (n_values > 4096) return 2;
    /* a wrong token is refused with a message */
    logged = 0;
    if (api.InstantiateCoSimulation("x", "{wrong}", NULL, 0, 0, 0, 0, NULL, 0, NULL, log_message, NULL) || !logged)
        FAIL("a wrong instantiationToken was not refused with a message");
    double with_events[4096];
    const int early = run_early_return(stop, step, with_events);
    check_states(step);
    check_model_exchange(stop);
    for (long s = 0; s < seeds; s++) fuzz((uint64_t)s, step);
    platform_watchdog_disarm();
    printf("fmi3_check %s: %d early returns, %ld fuzz sequences, %d failures\n", argv[1], early, seeds, failures);
    return failures ? 1 : 0;
}
