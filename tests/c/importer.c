#include "importer.h"

#include "platform.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

Importer IMP;

const char *const kind_names[N_KINDS] = {"none",     "crash",   "hang",  "nonfinite-ok", "ok-without-advance",
                                         "unlogged", "changed", "wrong", "memory",       "other"};

/* ------------------------------------------------------------ callbacks */

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    (void)env;
    char buf[sizeof IMP.last_message];
    va_list ap;
    va_start(ap, message);
    if (message)
        vsnprintf(buf, sizeof buf, message, ap);
    else
        snprintf(buf, sizeof buf, "(null message)");
    va_end(ap);
    IMP.n_messages++;
    if (status >= fmi2Discard) IMP.n_errors++;
    memcpy(IMP.last_message, buf, sizeof buf);
    if (IMP.echo_log)
        fprintf(stderr, "    log [%s] %s %s: %s\n", instance ? instance : "(null)", status_name(status),
                category ? category : "(null)", buf);
}

/* The allocator pads each block with its size so the live byte count is exact. */
static void *count_alloc(size_t n, size_t size) {
    if (n && size > ((size_t)-1 - 16) / n) return NULL;
    unsigned char *p = calloc(1, n * size + 16);
    if (!p) return NULL;
    memcpy(p, &(size_t){n * size}, sizeof(size_t));
    IMP.n_alloc++;
    IMP.bytes_live += n * size;
    return p + 16;
}

static void count_free(void *obj) {
    if (!obj) return;
    unsigned char *p = (unsigned char *)obj - 16;
    size_t size;
    memcpy(&size, p, sizeof size);
    IMP.n_free++;
    IMP.bytes_live -= size;
    free(p);
}

static void step_finished(fmi2ComponentEnvironment env, fmi2Status status) { (void)env, (void)status; }

fmi2CallbackFunctions CALLBACKS = {logger, count_alloc, count_free, step_finished, NULL};

void mark_log(void) {
    IMP.n_messages = 0;
    IMP.n_errors = 0;
    IMP.last_message[0] = 0;
}

/* ------------------------------------------------------------ violations */

void importer_set_mode(ViolationMode mode) { IMP.mode = mode; }

void violation(ViolationKind kind, const char *fmt, ...) {
    IMP.n_violations++;
    IMP.by_kind[kind]++;
    if (!IMP.quiet || IMP.mode == MODE_COUNT) {
        char buf[1024];
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(buf, sizeof buf, fmt, ap);
        va_end(ap);
        printf("  FAIL [%s] %s: %s\n", kind_names[kind], IMP.context ? IMP.context : "", buf);
        fflush(stdout);
    }
    if (IMP.mode == MODE_EXIT) _Exit(KIND_EXIT_BASE + kind);
    if (IMP.mode == MODE_JUMP) longjmp(*IMP.jump, KIND_EXIT_BASE + kind);
}

const char *status_name(fmi2Status s) {
    switch (s) {
    case fmi2OK: return "fmi2OK";
    case fmi2Warning: return "fmi2Warning";
    case fmi2Discard: return "fmi2Discard";
    case fmi2Error: return "fmi2Error";
    case fmi2Fatal: return "fmi2Fatal";
    case fmi2Pending: return "fmi2Pending";
    default: return "(not an fmi2Status)";
    }
}

fmi2Status checked(const char *fn, fmi2Status s) {
    if ((int)s < (int)fmi2OK || (int)s > (int)fmi2Pending)
        violation(V_WRONG, "%s returned %d, which is no fmi2Status", fn, (int)s);
    else if (s >= fmi2Discard && s != fmi2Pending && IMP.n_errors == 0)
        violation(V_UNLOGGED, "%s returned %s without logging a message at that level", fn, status_name(s));
    else if (s == fmi2Pending)
        violation(V_WRONG, "%s returned fmi2Pending, but the FMU cannot run asynchronously", fn);
    return s;
}

void expect_refused(const char *fn, fmi2Status s) {
    if (s < fmi2Discard) violation(V_WRONG, "%s returned %s; the call had to be refused", fn, status_name(s));
}

/* ------------------------------------------------------------ loading */

static const char *default_library(const char *unpacked, char *buf, size_t n) {
    snprintf(buf, n, "%s/binaries/%s/%s%s", unpacked, PLATFORM_BINARY_DIR, IMP.vars.model, PLATFORM_LIBRARY_SUFFIX);
    return buf;
}

int importer_load(const char *library, const char *vars_file, const char *unpacked_dir) {
    memset(&IMP, 0, sizeof IMP);
    if (vars_read(vars_file, &IMP.vars)) return -1;
    char path[1200];
    if (!library) {
        if (!unpacked_dir) {
            fprintf(stderr, "give the FMU's library or its unpacked folder\n");
            return -1;
        }
        library = default_library(unpacked_dir, path, sizeof path);
    }
    char absolute[1100];
    platform_absolute_path(unpacked_dir ? unpacked_dir : ".", absolute, sizeof absolute);
    /* a URI's path has forward slashes and starts with one (win64: file:///Z:/...) */
    for (char *p = absolute; *p; p++)
        if (*p == '\\') *p = '/';
    snprintf(IMP.resource_uri, sizeof IMP.resource_uri, "file://%s%s/resources", absolute[0] == '/' ? "" : "/", absolute);
    char why[512] = "";
    IMP.api.handle = platform_open_library(library, why, sizeof why);
    if (!IMP.api.handle) {
        fprintf(stderr, "loading %s: %s\n", library, why);
        return -1;
    }
#define CTEST_LOAD(name) IMP.api.name = (fmi2##name##TYPE *)platform_symbol(IMP.api.handle, "fmi2" #name);
    FMI2_FUNCTIONS(CTEST_LOAD)
#undef CTEST_LOAD
    /* functions every FMU has; the type-specific ones are checked where used */
    if (!IMP.api.Instantiate || !IMP.api.FreeInstance || !IMP.api.GetReal || !IMP.api.SetReal ||
        !IMP.api.GetVersion || !IMP.api.GetTypesPlatform) {
        fprintf(stderr, "%s lacks a common FMI 2.0 function\n", library);
        return -1;
    }
    return 0;
}

/* ------------------------------------------------------------ instances */

fmi2Component instantiate(fmi2Type type, const char *name) {
    mark_log();
    fmi2Component c = IMP.api.Instantiate(name, type, IMP.vars.guid, IMP.resource_uri, &CALLBACKS, fmi2False,
                                          fmi2False);
    if (!c && IMP.n_errors == 0) violation(V_UNLOGGED, "fmi2Instantiate returned NULL without logging why");
    return c;
}

fmi2Status apply_setting(fmi2Component c, const char *name, double value) {
    const Var *v = vars_find(&IMP.vars, name);
    if (!v) {
        violation(V_WRONG, "the test sets '%s', which the FMU does not have", name);
        return fmi2Error;
    }
    fmi2Status s;
    mark_log();
    if (v->type == 'R') {
        s = checked("fmi2SetReal", IMP.api.SetReal(c, &v->vr, 1, &value));
    } else if (v->type == 'I' || v->type == 'E') {
        const fmi2Integer i = (fmi2Integer)value;
        s = checked("fmi2SetInteger", IMP.api.SetInteger(c, &v->vr, 1, &i));
    } else if (v->type == 'B') {
        const fmi2Boolean b = value != 0.0;
        s = checked("fmi2SetBoolean", IMP.api.SetBoolean(c, &v->vr, 1, &b));
    } else {
        violation(V_WRONG, "the test cannot set the String variable '%s' from a number", name);
        return fmi2Error;
    }
    return s;
}

fmi2Component start_instance(fmi2Type type, double start, const Setting *settings, int n_settings) {
    fmi2Component c = instantiate(type, type == fmi2ModelExchange ? "me" : "cs");
    if (!c) return NULL;
    mark_log();
    if (checked("fmi2SetupExperiment", IMP.api.SetupExperiment(c, fmi2False, 0.0, start, fmi2False, 0.0)) > fmi2Warning)
        goto refused;
    for (int i = 0; i < n_settings; i++)
        if (apply_setting(c, settings[i].name, settings[i].value) > fmi2Warning) goto refused;
    mark_log();
    if (checked("fmi2EnterInitializationMode", IMP.api.EnterInitializationMode(c)) > fmi2Warning) goto refused;
    mark_log();
    if (checked("fmi2ExitInitializationMode", IMP.api.ExitInitializationMode(c)) > fmi2Warning) goto refused;
    return c;
refused:
    IMP.api.FreeInstance(c);
    return NULL;
}

/* ------------------------------------------------------------ values */

int get_time(fmi2Component c, double *t) {
    for (int i = 0; i < IMP.vars.n; i++)
        if (strcmp(IMP.vars.v[i].causality, "independent") == 0 && IMP.vars.v[i].type == 'R') {
            mark_log();
            return checked("fmi2GetReal(time)", IMP.api.GetReal(c, &IMP.vars.v[i].vr, 1, t)) <= fmi2Warning;
        }
    if (!IMP.api.GetRealStatus) return 0;
    mark_log();
    return checked("fmi2GetRealStatus", IMP.api.GetRealStatus(c, fmi2LastSuccessfulTime, t)) <= fmi2Warning;
}

int unrepresentable_read(fmi2Status s, double x) {
    return s == fmi2Warning && isinf(x) && IMP.n_messages > IMP.n_errors;
}

void check_reals_finite(fmi2Component c, const char *after) {
    char bad[600] = "";
    size_t used = 0;
    int n_bad = 0;
    for (int i = 0; i < IMP.vars.n; i++) {
        const Var *v = &IMP.vars.v[i];
        if (v->type != 'R') continue;
        double x = 0.0;
        mark_log();
        const fmi2Status s = checked("fmi2GetReal", IMP.api.GetReal(c, &v->vr, 1, &x));
        if (s <= fmi2Warning && !isfinite(x) && !unrepresentable_read(s, x)) {
            if (used < sizeof bad - 1)
                used += (size_t)snprintf(bad + used, sizeof bad - used, "%s%s = %g", n_bad ? ", " : "", v->name, x);
            n_bad++;
        }
    }
    if (n_bad) violation(V_NONFINITE, "after %s, fmi2GetReal returned fmi2OK/fmi2Warning with %s (only +-inf with "
                         "fmi2Warning and a logged warning may be non-finite)", after, bad);
}

fmi2Status checked_do_step(fmi2Component c, double t, double h) {
    double before = NAN;
    const int have_before = get_time(c, &before);
    mark_log();
    const fmi2Status s = checked("fmi2DoStep", IMP.api.DoStep(c, t, h, fmi2True));
    if (s > fmi2Warning) return s;
    double after = NAN;
    if (!get_time(c, &after)) {
        violation(V_WRONG, "doStep(%.17g, %.17g) returned %s but the time cannot be read", t, h, status_name(s));
        return s;
    }
    char what[120];
    snprintf(what, sizeof what, "doStep(%.17g, %.17g)", t, h);
    if (!isfinite(after))
        violation(V_NONFINITE, "%s returned %s and the time is %g", what, status_name(s), after);
    else if (!(h >= 0.0) || !isfinite(h) || !isfinite(t))
        violation(V_WRONG, "%s returned %s for a step that cannot be taken", what, status_name(s));
    else {
        /* the step ends at t + h, up to the FMU's own rounding of communication
     * points (1e-9 relative, absolute below 1) */
        const double target = t + h, tol = 1e-9 * fmax(1.0, fabs(target));
        (void)have_before;
        if (fabs(after - target) > tol)
            violation(V_STUCK, "%s returned %s but time went from %.17g to %.17g, not to %.17g", what,
                      status_name(s), before, after, target);
    }
    check_reals_finite(c, what);
    return s;
}

void snapshot(fmi2Component c, Snapshot *s) {
    s->n = IMP.vars.n;
    const int echo = IMP.echo_log;
    IMP.echo_log = 0; /* reading back is not the call under test */
    for (int i = 0; i < IMP.vars.n; i++) {
        const Var *v = &IMP.vars.v[i];
        s->bits[i] = 0;
        if (v->type == 'R') {
            double x = 0.0;
            s->status[i] = IMP.api.GetReal(c, &v->vr, 1, &x);
            if (s->status[i] <= fmi2Warning) memcpy(&s->bits[i], &x, sizeof x);
        } else if (v->type == 'I' || v->type == 'E') {
            fmi2Integer x = 0;
            s->status[i] = IMP.api.GetInteger(c, &v->vr, 1, &x);
            if (s->status[i] <= fmi2Warning) s->bits[i] = (unsigned long long)(long long)x;
        } else if (v->type == 'B') {
            fmi2Boolean x = 0;
            s->status[i] = IMP.api.GetBoolean(c, &v->vr, 1, &x);
            if (s->status[i] <= fmi2Warning) s->bits[i] = (unsigned long long)x;
        } else {
            s->status[i] = 0;
        }
    }
    IMP.echo_log = echo;
}

int snapshot_diff(const Snapshot *a, const Snapshot *b) {
    for (int i = 0; i < a->n && i < b->n; i++)
        if (a->status[i] != b->status[i] || a->bits[i] != b->bits[i]) return i;
    return -1;
}

unsigned char *serialize_current(fmi2Component c, size_t *size) {
    fmi2FMUstate st = NULL;
    *size = 0;
    if (CALL("fmi2GetFMUstate", IMP.api.GetFMUstate(c, &st)) > fmi2Warning) return NULL;
    unsigned char *buf = NULL;
    size_t n = 0;
    if (CALL("fmi2SerializedFMUstateSize", IMP.api.SerializedFMUstateSize(c, st, &n)) <= fmi2Warning && n > 0 &&
        n < (1u << 30)) {
        buf = malloc(n);
        if (buf && CALL("fmi2SerializeFMUstate", IMP.api.SerializeFMUstate(c, st, (fmi2Byte *)buf, n)) > fmi2Warning) {
            free(buf);
            buf = NULL;
        }
    }
    CALL("fmi2FreeFMUstate", IMP.api.FreeFMUstate(c, &st));
    if (buf) *size = n;
    return buf;
}

double monotonic_seconds(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
