/* FMI 2.0 entry points (Model Exchange and Co-Simulation) for SpurGearPair.
 *
 * Plumbing only: argument and state checks, value access, FMU states. The
 * equations live in model.c, the Co-Simulation integrators in exact.c and
 * cvode_cs.c. */
#include <float.h>
#include <stdint.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cvode_cs.h"
#include "exact.h"
#include "fmi2Functions.h"
#include "model.h"

typedef enum {
    ST_INSTANTIATED = 1 << 0,
    ST_INIT = 1 << 1,
    ST_EVENT = 1 << 2,
    ST_CONTINUOUS = 1 << 3,
    ST_STEP_COMPLETE = 1 << 4,
    ST_STEP_FAILED = 1 << 5,
    ST_TERMINATED = 1 << 6,
    ST_ERROR = 1 << 7,
} ModelState;

#define ST_AFTER_INIT (ST_EVENT | ST_CONTINUOUS | ST_STEP_COMPLETE | ST_STEP_FAILED | ST_TERMINATED)
#define ST_ANY (ST_INSTANTIATED | ST_INIT | ST_AFTER_INIT | ST_ERROR)

typedef struct {
    fmi2CallbackFunctions cb;
    char *name;
    fmi2Type type;
    int logging;
    ModelState state;
    ModelData m;
    ExactSolver exact;
    CvodeSolver *cvode;
    double start_time;
} Instance;

/* What an FMU state holds: the model data and the mode it was taken in. */
typedef struct {
    ModelData m;
    ModelState state;
} SavedState;

static const char SERIAL_MAGIC[8] = "SGPAIR03";

/* FNV-1a over the payload: a serialized state that was altered is refused
 * instead of being loaded as a plausible-looking wrong state. */
static uint64_t checksum(const unsigned char *bytes, size_t n) {
    uint64_t h = 1469598103934665603ULL;
    for (size_t i = 0; i < n; i++) {
        h ^= bytes[i];
        h *= 1099511628211ULL;
    }
    return h;
}

#define SERIAL_SIZE (sizeof SERIAL_MAGIC + sizeof(SavedState) + sizeof(uint64_t))

/* Everything a restored state must satisfy besides valid parameters. */
static const char *saved_state_problem(const SavedState *s) {
    const ModelData *m = &s->m;
    const ModelState known = ST_INSTANTIATED | ST_INIT | ST_EVENT | ST_CONTINUOUS | ST_STEP_COMPLETE |
                             ST_STEP_FAILED | ST_TERMINATED | ST_ERROR;
    if (s->state == 0 || (s->state & ~known) || (s->state & (s->state - 1))) return "unknown mode";
    if (m->contact < -1 || m->contact > 1) return "contact outside -1, 0, 1";
    if (m->phase != PHASE_DOUBLE && m->phase != PHASE_SINGLE) return "stiffness phase outside 0, 1";
    if (!(m->offset >= 0.0 && m->offset < model_period(m))) return "time offset outside [0, 2 pi / Omega)";
    if (m->n_contact < 0 || m->n_grazing < 0) return "negative event counters";
    if (!isfinite(m->t_contact) || !isfinite(m->x_min) || !isfinite(m->x_max) || !isfinite(m->tan_x) ||
        !isfinite(m->tan_v) || !isfinite(m->tan_log))
        return "non-finite diagnostics";
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 2; j++)
            if (!isfinite(m->step_jac[i][j])) return "non-finite step Jacobian";
    if (m->step_jac_exp < -1000000 || m->step_jac_exp > 1000000) return "step Jacobian exponent out of range";
    if (!isfinite(model_time(m))) return "time is not finite";
    return NULL;
}

static void log_msg(const Instance *c, fmi2Status status, const char *category, const char *fmt, ...) {
    if (!c || !c->cb.logger) return;
    if (status == fmi2OK && !c->logging) return;
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    c->cb.logger(c->cb.componentEnvironment, c->name, status, category, "%s", buf);
}

static fmi2Status refuse(Instance *c, const char *fn, const char *fmt, ...) {
    char buf[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    log_msg(c, fmi2Error, "logStatusError", "%s: %s", fn, buf);
    return fmi2Error;
}

static const char *state_name(ModelState s) {
    switch (s) {
    case ST_INSTANTIATED: return "Instantiated";
    case ST_INIT: return "InitializationMode";
    case ST_EVENT: return "EventMode";
    case ST_CONTINUOUS: return "ContinuousTimeMode";
    case ST_STEP_COMPLETE: return "StepComplete";
    case ST_STEP_FAILED: return "StepFailed";
    case ST_TERMINATED: return "Terminated";
    default: return "Error";
    }
}

/* Every entry point starts here: a null instance or a call in the wrong
 * state is an error, never undefined behaviour. */
#define ENTER(c, fn, allowed)                                                                       \
    Instance *inst = (Instance *)(c);                                                               \
    if (!inst) return fmi2Error;                                                                    \
    if (!(inst->state & (allowed)))                                                                 \
        return refuse(inst, fn, "not allowed in state %s", state_name(inst->state));

#define NEED(ptr, fn, what)                                                                         \
    if ((ptr) == NULL) return refuse(inst, fn, "%s is a null pointer", what);

/* ---------------------------------------------------------------- values */

static double *real_parameter(ModelData *m, fmi2ValueReference vr) {
    switch (vr) {
    case vr_zeta: return &m->zeta;
    case vr_Omega: return &m->Omega;
    case vr_Fm: return &m->Fm;
    case vr_Fah: return &m->Fah;
    case vr_a: return &m->a;
    case vr_b: return &m->b;
    case vr_eps: return &m->eps;
    case vr_phi: return &m->phi;
    case vr_rtol: return &m->rtol;
    case vr_atol: return &m->atol;
    case vr_X: return &m->X;
    case vr_V: return &m->V;
    default: return NULL;
    }
}

static double acceleration(const ModelData *m) {
    double dx, dv;
    model_derivatives(m, m->offset, m->X, m->V, m->contact, m->phase, &dx, &dv);
    return dv;
}

static int get_real(const Instance *c, fmi2ValueReference vr, double *out) {
    const ModelData *m = &c->m;
    const int me = c->type == fmi2ModelExchange;
    switch (vr) {
    case vr_time: *out = model_time(m); return 1;
    case vr_der_X: *out = m->V; return 1;
    case vr_der_V: *out = acceleration(m); return 1;
    case vr_k: *out = model_stiffness(m); return 1;
    case vr_f: *out = model_dead_zone(m->X, m->contact); return 1;
    case vr_Fmesh: *out = model_stiffness(m) * model_dead_zone(m->X, m->contact); return 1;
    case vr_Xmin: *out = me ? m->X : m->x_min; return 1;
    case vr_Xmax: *out = me ? m->X : m->x_max; return 1;
    case vr_tContact: *out = m->t_contact; return 1;
    case vr_tanX: *out = m->tan_x; return 1;
    case vr_tanV: *out = m->tan_v; return 1;
    case vr_tanLog: *out = m->tan_log; return 1;
    case vr_dX_dX0: *out = model_step_jacobian(m, 0, 0); return 1;
    case vr_dX_dV0: *out = model_step_jacobian(m, 0, 1); return 1;
    case vr_dV_dX0: *out = model_step_jacobian(m, 1, 0); return 1;
    case vr_dV_dV0: *out = model_step_jacobian(m, 1, 1); return 1;
    default: {
        double *p = real_parameter((ModelData *)m, vr);
        if (!p) return 0;
        *out = *p;
        return 1;
    }
    }
}

static int get_integer(const ModelData *m, fmi2ValueReference vr, int *out) {
    switch (vr) {
    case vr_contact: *out = m->contact; return 1;
    case vr_solver: *out = m->solver; return 1;
    case vr_nContact: *out = m->n_contact; return 1;
    case vr_nGrazing: *out = m->n_grazing; return 1;
    default: return 0;
    }
}

static const char *variable_name(fmi2ValueReference vr) {
    static const char *names[N_VALUE_REFERENCES] = {
        "time", "X", "der(X)", "V", "der(V)", "zeta", "Omega", "Fm", "Fah", "a", "b", "eps", "phi", "rtol",
        "atol", "k", "f", "Fmesh", "Xmin", "Xmax", "tContact", "contact", "solver", "nContact", "nGrazing",
        "tanX", "tanV", "tanLog", "dX_dX0", "dX_dV0", "dV_dX0", "dV_dV0"};
    return vr < N_VALUE_REFERENCES ? names[vr] : "?";
}

/* Refreshes the discrete state and derived data after the parameters or
 * start values may have changed. */
static void settle(Instance *c) {
    ModelData *m = &c->m;
    model_set_time(m, c->start_time);
    m->phase = model_phase_at(m, m->offset);
    m->contact = model_region_of(m->X);
    m->t_contact = c->start_time;
    model_reset_step_diagnostics(m);
    exact_setup(&c->exact, m);
}

/* ----------------------------------------------------- common functions */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    ENTER(c, "fmi2SetDebugLogging", ST_ANY)
    if (nCategories > 0) NEED(categories, "fmi2SetDebugLogging", "categories")
    inst->logging = loggingOn ? 1 : 0;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    (void)fmuResourceLocation, (void)visible;
    if (!functions || !functions->logger) return NULL;
    Instance tmp = {.cb = *functions, .name = (char *)(instanceName ? instanceName : "?")};
    if (!instanceName || !*instanceName) {
        refuse(&tmp, "fmi2Instantiate", "instanceName must be a non-empty string");
        return NULL;
    }
    if (!fmuGUID || strcmp(fmuGUID, MODEL_GUID) != 0) {
        refuse(&tmp, "fmi2Instantiate", "GUID %s does not match the FMU's %s", fmuGUID ? fmuGUID : "(null)",
               MODEL_GUID);
        return NULL;
    }
    if (fmuType != fmi2ModelExchange && fmuType != fmi2CoSimulation) {
        refuse(&tmp, "fmi2Instantiate", "fmuType %d is neither ModelExchange (0) nor CoSimulation (1)",
               (int)fmuType);
        return NULL;
    }
    Instance *c = calloc(1, sizeof *c);
    if (!c) return NULL;
    c->cb = *functions;
    c->name = strdup(instanceName);
    c->type = fmuType;
    c->logging = loggingOn ? 1 : 0;
    c->state = ST_INSTANTIATED;
    model_set_defaults(&c->m);
    if (fmuType == fmi2CoSimulation) {
        char msg[256];
        c->cvode = cvode_solver_create(msg, sizeof msg);
        if (!c->cvode) {
            refuse(c, "fmi2Instantiate", "%s", msg);
            free(c->name);
            free(c);
            return NULL;
        }
    }
    if (!c->name) {
        cvode_solver_free(c->cvode);
        free(c);
        return NULL;
    }
    settle(c);
    return c;
}

void fmi2FreeInstance(fmi2Component c) {
    Instance *inst = (Instance *)c;
    if (!inst) return;
    cvode_solver_free(inst->cvode);
    free(inst->name);
    free(inst);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    ENTER(c, "fmi2SetupExperiment", ST_INSTANTIATED)
    (void)stopTime, (void)stopTimeDefined;
    if (!isfinite(startTime))
        return refuse(inst, "fmi2SetupExperiment", "startTime = %g is not a finite number", startTime);
    if (toleranceDefined && !(tolerance > 0.0 && isfinite(tolerance)))
        return refuse(inst, "fmi2SetupExperiment", "tolerance = %g is outside the allowed range: tolerance > 0",
                      tolerance);
    inst->start_time = startTime;
    /* the importer's tolerance tightens the FMU's own, never loosens it */
    if (toleranceDefined && tolerance < inst->m.rtol) inst->m.rtol = tolerance;
    settle(inst);
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    ENTER(c, "fmi2EnterInitializationMode", ST_INSTANTIATED)
    inst->state = ST_INIT;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    ENTER(c, "fmi2ExitInitializationMode", ST_INIT)
    char msg[256];
    if (model_validate(&inst->m, msg, sizeof msg)) {
        inst->state = ST_ERROR;
        return refuse(inst, "fmi2ExitInitializationMode", "%s", msg);
    }
    settle(inst);
    inst->state = inst->type == fmi2ModelExchange ? ST_EVENT : ST_STEP_COMPLETE;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    ENTER(c, "fmi2Terminate", ST_EVENT | ST_CONTINUOUS | ST_STEP_COMPLETE | ST_STEP_FAILED)
    inst->state = ST_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    ENTER(c, "fmi2Reset", ST_ANY)
    model_set_defaults(&inst->m);
    inst->start_time = 0.0;
    settle(inst);
    inst->state = ST_INSTANTIATED;
    return fmi2OK;
}

/* ------------------------------------------------------- get and set */

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    ENTER(c, "fmi2GetReal", ST_ANY)
    if (nvr == 0) return fmi2OK;
    NEED(vr, "fmi2GetReal", "vr") NEED(value, "fmi2GetReal", "value")
    for (size_t i = 0; i < nvr; i++)
        if (!get_real(inst, vr[i], &value[i]))
            return refuse(inst, "fmi2GetReal", "%u is not the value reference of a Real variable", vr[i]);
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    ENTER(c, "fmi2GetInteger", ST_ANY)
    if (nvr == 0) return fmi2OK;
    NEED(vr, "fmi2GetInteger", "vr") NEED(value, "fmi2GetInteger", "value")
    for (size_t i = 0; i < nvr; i++)
        if (!get_integer(&inst->m, vr[i], &value[i]))
            return refuse(inst, "fmi2GetInteger", "%u is not the value reference of an Integer variable", vr[i]);
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    ENTER(c, "fmi2GetBoolean", ST_ANY)
    (void)vr, (void)value;
    return nvr == 0 ? fmi2OK : refuse(inst, "fmi2GetBoolean", "the model has no Boolean variables");
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    ENTER(c, "fmi2GetString", ST_ANY)
    (void)vr, (void)value;
    return nvr == 0 ? fmi2OK : refuse(inst, "fmi2GetString", "the model has no String variables");
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    ENTER(c, "fmi2SetReal", ST_ANY)
    if (nvr == 0) return fmi2OK;
    NEED(vr, "fmi2SetReal", "vr") NEED(value, "fmi2SetReal", "value")
    for (size_t i = 0; i < nvr; i++) {
        ModelData trial = inst->m;
        double *p = real_parameter(&trial, vr[i]);
        if (!p) return refuse(inst, "fmi2SetReal", "%u (%s) is not a settable Real variable", vr[i], variable_name(vr[i]));
        if (!(inst->state & (ST_INSTANTIATED | ST_INIT)))
            return refuse(inst, "fmi2SetReal", "%s can only be set before initialization ends (state %s)",
                          variable_name(vr[i]), state_name(inst->state));
        *p = value[i];
        char msg[256];
        if (model_validate(&trial, msg, sizeof msg)) return refuse(inst, "fmi2SetReal", "%s", msg);
        inst->m = trial;
    }
    settle(inst);
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    ENTER(c, "fmi2SetInteger", ST_ANY)
    if (nvr == 0) return fmi2OK;
    NEED(vr, "fmi2SetInteger", "vr") NEED(value, "fmi2SetInteger", "value")
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] != vr_solver)
            return refuse(inst, "fmi2SetInteger", "%u (%s) is not a settable Integer variable", vr[i], variable_name(vr[i]));
        if (!(inst->state & (ST_INSTANTIATED | ST_INIT)))
            return refuse(inst, "fmi2SetInteger", "solver can only be set before initialization ends (state %s)",
                          state_name(inst->state));
        ModelData trial = inst->m;
        trial.solver = value[i];
        char msg[256];
        if (model_validate(&trial, msg, sizeof msg)) return refuse(inst, "fmi2SetInteger", "%s", msg);
        inst->m = trial;
    }
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    ENTER(c, "fmi2SetBoolean", ST_ANY)
    (void)vr, (void)value;
    return nvr == 0 ? fmi2OK : refuse(inst, "fmi2SetBoolean", "the model has no Boolean variables");
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    ENTER(c, "fmi2SetString", ST_ANY)
    (void)vr, (void)value;
    return nvr == 0 ? fmi2OK : refuse(inst, "fmi2SetString", "the model has no String variables");
}

/* ---------------------------------------------------------- FMU states */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    ENTER(c, "fmi2GetFMUstate", ST_ANY)
    NEED(FMUstate, "fmi2GetFMUstate", "FMUstate")
    SavedState *s = *FMUstate ? (SavedState *)*FMUstate : malloc(sizeof *s);
    if (!s) return refuse(inst, "fmi2GetFMUstate", "out of memory");
    s->m = inst->m;
    s->state = inst->state;
    *FMUstate = s;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    ENTER(c, "fmi2SetFMUstate", ST_ANY)
    NEED(FMUstate, "fmi2SetFMUstate", "FMUstate")
    const SavedState *s = FMUstate;
    inst->m = s->m;
    inst->state = s->state;
    exact_setup(&inst->exact, &inst->m);
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    ENTER(c, "fmi2FreeFMUstate", ST_ANY)
    NEED(FMUstate, "fmi2FreeFMUstate", "FMUstate")
    free(*FMUstate);
    *FMUstate = NULL;
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    ENTER(c, "fmi2SerializedFMUstateSize", ST_ANY)
    NEED(FMUstate, "fmi2SerializedFMUstateSize", "FMUstate") NEED(size, "fmi2SerializedFMUstateSize", "size")
    *size = SERIAL_SIZE;
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size) {
    ENTER(c, "fmi2SerializeFMUstate", ST_ANY)
    NEED(FMUstate, "fmi2SerializeFMUstate", "FMUstate") NEED(serializedState, "fmi2SerializeFMUstate", "serializedState")
    if (size != SERIAL_SIZE)
        return refuse(inst, "fmi2SerializeFMUstate", "size %zu is not the serialized size %zu", size, SERIAL_SIZE);
    unsigned char *out = (unsigned char *)serializedState;
    memcpy(out, SERIAL_MAGIC, sizeof SERIAL_MAGIC);
    memcpy(out + sizeof SERIAL_MAGIC, FMUstate, sizeof(SavedState));
    const uint64_t sum = checksum(out + sizeof SERIAL_MAGIC, sizeof(SavedState));
    memcpy(out + sizeof SERIAL_MAGIC + sizeof(SavedState), &sum, sizeof sum);
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    ENTER(c, "fmi2DeSerializeFMUstate", ST_ANY)
    NEED(serializedState, "fmi2DeSerializeFMUstate", "serializedState") NEED(FMUstate, "fmi2DeSerializeFMUstate", "FMUstate")
    const unsigned char *in = (const unsigned char *)serializedState;
    if (size != SERIAL_SIZE || memcmp(in, SERIAL_MAGIC, sizeof SERIAL_MAGIC))
        return refuse(inst, "fmi2DeSerializeFMUstate", "the bytes are not a serialized SpurGearPair state");
    uint64_t sum;
    memcpy(&sum, in + sizeof SERIAL_MAGIC + sizeof(SavedState), sizeof sum);
    if (sum != checksum(in + sizeof SERIAL_MAGIC, sizeof(SavedState)))
        return refuse(inst, "fmi2DeSerializeFMUstate", "the serialized state is corrupted (checksum mismatch)");
    SavedState candidate;
    memcpy(&candidate, in + sizeof SERIAL_MAGIC, sizeof candidate);
    char msg[256];
    const char *problem = model_validate(&candidate.m, msg, sizeof msg);
    if (!problem) problem = saved_state_problem(&candidate);
    if (problem) return refuse(inst, "fmi2DeSerializeFMUstate", "the serialized state is invalid: %s", problem);
    SavedState *s = *FMUstate ? (SavedState *)*FMUstate : malloc(sizeof *s);
    if (!s) return refuse(inst, "fmi2DeSerializeFMUstate", "out of memory");
    *s = candidate;
    *FMUstate = s;
    return fmi2OK;
}

/* Partial derivative of a Real unknown with respect to the state X or V. */
static int partial(const ModelData *m, fmi2ValueReference unknown, fmi2ValueReference known, double *out) {
    double J[2][2];
    model_jacobian(m, m->contact, m->phase, J);
    const int col = known == vr_X ? 0 : (known == vr_V ? 1 : -1);
    if (col < 0) return 0;
    const double in_contact = m->contact != 0 ? 1.0 : 0.0;
    switch (unknown) {
    case vr_der_X: *out = J[0][col]; return 1;
    case vr_der_V: *out = J[1][col]; return 1;
    case vr_f: *out = col == 0 ? in_contact : 0.0; return 1;
    case vr_Fmesh: *out = col == 0 ? in_contact * model_stiffness(m) : 0.0; return 1;
    case vr_k: *out = 0.0; return 1;
    default: return 0;
    }
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    ENTER(c, "fmi2GetDirectionalDerivative", ST_INIT | ST_AFTER_INIT)
    if (nUnknown == 0) return fmi2OK;
    NEED(vUnknown_ref, "fmi2GetDirectionalDerivative", "vUnknown_ref")
    NEED(dvUnknown, "fmi2GetDirectionalDerivative", "dvUnknown")
    if (nKnown > 0) {
        NEED(vKnown_ref, "fmi2GetDirectionalDerivative", "vKnown_ref")
        NEED(dvKnown, "fmi2GetDirectionalDerivative", "dvKnown")
    }
    for (size_t i = 0; i < nUnknown; i++) {
        double sum = 0.0;
        for (size_t j = 0; j < nKnown; j++) {
            double d;
            if (!partial(&inst->m, vUnknown_ref[i], vKnown_ref[j], &d))
                return refuse(inst, "fmi2GetDirectionalDerivative",
                              "d(%s)/d(%s) is not available: unknowns are der(X), der(V), k, f, Fmesh; knowns X, V",
                              variable_name(vUnknown_ref[i]), variable_name(vKnown_ref[j]));
            sum += d * dvKnown[j];
        }
        dvUnknown[i] = sum;
    }
    return fmi2OK;
}

/* ------------------------------------------------------ Model Exchange */

fmi2Status fmi2EnterEventMode(fmi2Component c) {
    ENTER(c, "fmi2EnterEventMode", ST_EVENT | ST_CONTINUOUS)
    inst->state = ST_EVENT;
    return fmi2OK;
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    ENTER(c, "fmi2NewDiscreteStates", ST_EVENT)
    NEED(info, "fmi2NewDiscreteStates", "fmi2eventInfo")
    ModelData *m = &inst->m;
    model_set_time(m, model_time(m));
    if (model_event_update(m))
        log_msg(inst, fmi2OK, "logEvents", "event at tau = %.17g: k = %g, contact = %d", model_time(m),
                model_stiffness(m), m->contact);
    info->newDiscreteStatesNeeded = fmi2False;
    info->terminateSimulation = fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = fmi2False;
    info->nextEventTimeDefined = fmi2True;
    info->nextEventTime = (double)m->period_index * model_period(m) + model_next_switch(m, m->offset);
    return fmi2OK;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
    ENTER(c, "fmi2EnterContinuousTimeMode", ST_EVENT)
    inst->state = ST_CONTINUOUS;
    return fmi2OK;
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation) {
    ENTER(c, "fmi2CompletedIntegratorStep", ST_CONTINUOUS)
    (void)noSetFMUStatePriorToCurrentPoint;
    NEED(enterEventMode, "fmi2CompletedIntegratorStep", "enterEventMode")
    NEED(terminateSimulation, "fmi2CompletedIntegratorStep", "terminateSimulation")
    *enterEventMode = fmi2False;
    *terminateSimulation = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
    ENTER(c, "fmi2SetTime", ST_INSTANTIATED | ST_EVENT | ST_CONTINUOUS)
    if (!isfinite(time)) return refuse(inst, "fmi2SetTime", "time = %g is not a finite number", time);
    model_set_time(&inst->m, time);
    return fmi2OK;
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
    ENTER(c, "fmi2SetContinuousStates", ST_EVENT | ST_CONTINUOUS)
    NEED(x, "fmi2SetContinuousStates", "x")
    if (nx != N_STATES) return refuse(inst, "fmi2SetContinuousStates", "nx = %zu, the model has %d states", nx, N_STATES);
    if (!isfinite(x[0]) || !isfinite(x[1]))
        return refuse(inst, "fmi2SetContinuousStates", "states (%g, %g) are not finite numbers", x[0], x[1]);
    inst->m.X = x[0];
    inst->m.V = x[1];
    return fmi2OK;
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx) {
    ENTER(c, "fmi2GetDerivatives", ST_AFTER_INIT | ST_ERROR)
    NEED(derivatives, "fmi2GetDerivatives", "derivatives")
    if (nx != N_STATES) return refuse(inst, "fmi2GetDerivatives", "nx = %zu, the model has %d states", nx, N_STATES);
    model_derivatives(&inst->m, inst->m.offset, inst->m.X, inst->m.V, inst->m.contact, inst->m.phase,
                      &derivatives[0], &derivatives[1]);
    return fmi2OK;
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[], size_t ni) {
    ENTER(c, "fmi2GetEventIndicators", ST_INIT | ST_AFTER_INIT | ST_ERROR)
    NEED(eventIndicators, "fmi2GetEventIndicators", "eventIndicators")
    if (ni != N_EVENT_INDICATORS)
        return refuse(inst, "fmi2GetEventIndicators", "ni = %zu, the model has %d event indicators", ni,
                      N_EVENT_INDICATORS);
    model_event_indicators(&inst->m, eventIndicators);
    return fmi2OK;
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    ENTER(c, "fmi2GetContinuousStates", ST_INIT | ST_AFTER_INIT | ST_ERROR)
    NEED(x, "fmi2GetContinuousStates", "x")
    if (nx != N_STATES) return refuse(inst, "fmi2GetContinuousStates", "nx = %zu, the model has %d states", nx, N_STATES);
    x[0] = inst->m.X;
    x[1] = inst->m.V;
    return fmi2OK;
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx) {
    ENTER(c, "fmi2GetNominalsOfContinuousStates", ST_ANY)
    NEED(x_nominal, "fmi2GetNominalsOfContinuousStates", "x_nominal")
    if (nx != N_STATES)
        return refuse(inst, "fmi2GetNominalsOfContinuousStates", "nx = %zu, the model has %d states", nx, N_STATES);
    x_nominal[0] = x_nominal[1] = 1.0;
    return fmi2OK;
}

/* ------------------------------------------------------ Co-Simulation */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    ENTER(c, "fmi2SetRealInputDerivatives", ST_ANY)
    (void)vr, (void)order, (void)value;
    return nvr == 0 ? fmi2OK : refuse(inst, "fmi2SetRealInputDerivatives", "the model has no inputs");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    ENTER(c, "fmi2GetRealOutputDerivatives", ST_ANY)
    (void)vr, (void)order, (void)value;
    return nvr == 0 ? fmi2OK : refuse(inst, "fmi2GetRealOutputDerivatives", "output derivatives are not provided");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    ENTER(c, "fmi2DoStep", ST_STEP_COMPLETE)
    (void)noSetFMUStatePriorToCurrentPoint;
    ModelData *m = &inst->m;
    const double T = model_period(m);
    if (!(communicationStepSize >= 0.0) || !isfinite(communicationStepSize))
        return refuse(inst, "fmi2DoStep", "communicationStepSize = %g is outside the allowed range: >= 0",
                      communicationStepSize);
    const double now = model_time(m);
    if (!isfinite(currentCommunicationPoint) ||
        fabs(currentCommunicationPoint - now) > 1e-9 * fmax(1.0, fabs(now)))
        return refuse(inst, "fmi2DoStep", "currentCommunicationPoint = %.17g differs from the FMU's time %.17g",
                      currentCommunicationPoint, now);
    /* the target is taken relative to the FMU's own time, so whole periods
     * land exactly on period boundaries */
    const double ahead = m->offset + communicationStepSize;
    double whole = floor(ahead / T), offset_end = ahead - whole * T;
    const double slack = 16.0 * DBL_EPSILON * fmax(ahead, T);
    if (offset_end >= T - slack) {
        whole += 1.0;
        offset_end = 0.0;
    } else if (offset_end < slack) {
        offset_end = 0.0;
    }
    const int64_t n_end = m->period_index + (int64_t)whole;
    model_reset_step_diagnostics(m);
    char msg[300];
    const int failed = m->solver == SOLVER_EXACT ? exact_advance(&inst->exact, m, n_end, offset_end, msg, sizeof msg)
                                                 : cvode_advance(inst->cvode, m, n_end, offset_end, msg, sizeof msg);
    if (failed) {
        inst->state = ST_ERROR;
        return refuse(inst, "fmi2DoStep", "%s", msg);
    }
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    ENTER(c, "fmi2CancelStep", ST_STEP_COMPLETE)
    return refuse(inst, "fmi2CancelStep", "doStep never runs asynchronously, there is nothing to cancel");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    ENTER(c, "fmi2GetStatus", ST_AFTER_INIT | ST_ERROR)
    (void)s, (void)value;
    return refuse(inst, "fmi2GetStatus", "status is only defined for asynchronous steps, which this FMU does not take");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    ENTER(c, "fmi2GetRealStatus", ST_AFTER_INIT | ST_ERROR)
    NEED(value, "fmi2GetRealStatus", "value")
    if (s != fmi2LastSuccessfulTime) return refuse(inst, "fmi2GetRealStatus", "only fmi2LastSuccessfulTime is provided");
    *value = model_time(&inst->m);
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    ENTER(c, "fmi2GetIntegerStatus", ST_AFTER_INIT | ST_ERROR)
    (void)s, (void)value;
    return refuse(inst, "fmi2GetIntegerStatus", "no Integer status is provided");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    ENTER(c, "fmi2GetBooleanStatus", ST_AFTER_INIT | ST_ERROR)
    NEED(value, "fmi2GetBooleanStatus", "value")
    if (s != fmi2Terminated) return refuse(inst, "fmi2GetBooleanStatus", "only fmi2Terminated is provided");
    *value = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    ENTER(c, "fmi2GetStringStatus", ST_AFTER_INIT | ST_ERROR)
    (void)s, (void)value;
    return refuse(inst, "fmi2GetStringStatus", "no String status is provided");
}
