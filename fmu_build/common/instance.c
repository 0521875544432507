/* The version-neutral instance logic (instance.h): everything the FMI 2.0 and
 * FMI 3.0 adapters share. Everything about a particular model comes through
 * model_api.h. */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "instance.h"

/* ----------------------------------------------------------- messages */

void inst_log(const Instance *c, FmuStatus status, const char *category, const char *fmt, ...) {
    if (!c || !c->logger) return;
    if (status == FMU_OK && !c->logging) return;
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    c->logger(c, status, category, buf);
}

FmuStatus inst_refuse(const Instance *c, const char *fn, const char *fmt, ...) {
    char buf[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    inst_log(c, FMU_ERROR, "logStatusError", "%s: %s", fn, buf);
    return FMU_ERROR;
}

const char *inst_state_name(ModelState s) {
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

#ifndef MODEL_HAS_RANGE_CHECKS
static const char *model_check_time(const ModelData *m, double time, char *msg, int len) {
    (void)m, (void)time, (void)msg, (void)len;
    return NULL;
}

static const char *model_check_states(const double x[], char *msg, int len) {
    (void)x, (void)msg, (void)len;
    return NULL;
}
#endif

static const char *type_name(FmuInterface t) { return t == FMU_CO_SIMULATION ? "Co-Simulation" : "Model Exchange"; }

static const char *value_type_name(const Instance *c, VariableType type) {
    if (c->fmi_version >= 3) return type == VAR_REAL ? "Float64" : "Int32";
    return type == VAR_REAL ? "Real" : "Integer";
}

const char *inst_call_refusal(const Instance *c, const CallRule *rule, char *msg, size_t len) {
    const Interfaces mine = c->type == FMU_CO_SIMULATION ? FOR_CS : FOR_ME;
    if (!(rule->interfaces & mine)) {
        snprintf(msg, len, "is a %s function; this instance is %s",
                 type_name(rule->interfaces == FOR_CS ? FMU_CO_SIMULATION : FMU_MODEL_EXCHANGE), type_name(c->type));
        return msg;
    }
    if (!(c->state & rule->allowed)) {
        snprintf(msg, len, "not allowed in state %s", inst_state_name(c->state));
        return msg;
    }
    return NULL;
}

#define NEED(ptr, fn, what)                                                                         \
    if ((ptr) == NULL) return inst_refuse(c, fn, "%s is a null pointer", what);

/* ------------------------------------------------------ variable table */

const char *inst_variable_name(unsigned vr) { return vr < N_VALUE_REFERENCES ? model_variables[vr].name : "?"; }

static const ModelVariable *variable_of(unsigned vr, VariableType type) {
    return vr < N_VALUE_REFERENCES && model_variables[vr].type == type ? &model_variables[vr] : NULL;
}

static double *real_at(ModelData *m, const ModelVariable *v) { return (double *)((char *)m + v->offset); }

static int *integer_at(ModelData *m, const ModelVariable *v) { return (int *)((char *)m + v->offset); }

/* Modes in which a variable with this access may be set. */
static ModelState settable_in(VariableAccess access) {
    switch (access) {
    case ACCESS_BEFORE_INIT: return ST_INSTANTIATED | ST_INIT;
    case ACCESS_INPUT: return ST_INSTANTIATED | ST_INIT | ST_EVENT | ST_CONTINUOUS | ST_STEP_COMPLETE;
    default: return 0;
    }
}

/* Refreshes the discrete state and derived data after the parameters or
 * start values may have changed. */
static void settle(Instance *c) {
    model_initialize(&c->m, c->start_time);
    model_workspace_prepare(c->work, &c->m);
}

/* ----------------------------------------------------------- life cycle */

static char *copy_string(const char *s) {
    const size_t n = strlen(s) + 1;
    char *copy = malloc(n);
    if (copy) memcpy(copy, s, n);
    return copy;
}

Instance *inst_create(size_t size, const Instance *prototype, const char *fn) {
    Instance *c = calloc(1, size);
    if (!c) return NULL;
    memcpy(c, prototype, size);
    c->name = copy_string(prototype->name);
    c->state = ST_INSTANTIATED;
    c->work = NULL;
    c->start_time = 0.0;
    if (!c->name) {
        free(c);
        return NULL;
    }
    model_set_defaults(&c->m);
    char msg[256];
    c->work = model_workspace_create(c->type == FMU_CO_SIMULATION, msg, sizeof msg);
    if (!c->work) {
        inst_refuse(c, fn, "%s", msg);
        free(c->name);
        free(c);
        return NULL;
    }
    settle(c);
    return c;
}

void inst_free(Instance *c) {
    if (!c) return;
    model_workspace_free(c->work);
    free(c->name);
    free(c);
}

FmuStatus inst_setup(Instance *c, const char *fn, int tolerance_defined, double tolerance, double start_time) {
    if (!isfinite(start_time)) return inst_refuse(c, fn, "startTime = %g is not a finite number", start_time);
    if (tolerance_defined && !(tolerance > 0.0 && isfinite(tolerance)))
        return inst_refuse(c, fn, "tolerance = %g is outside the allowed range: tolerance > 0", tolerance);
    char msg[256];
    if (model_check_time(&c->m, start_time, msg, sizeof msg)) return inst_refuse(c, fn, "%s", msg);
    /* the importer's tolerance is a hint: one the model cannot use is clamped to its range,
     * with a warning, so initialization never fails on it later */
    ModelData trial = c->m;
    const char *clamped = tolerance_defined ? model_apply_tolerance(&trial, tolerance, msg, sizeof msg) : NULL;
    c->start_time = start_time;
    c->m = trial;
    settle(c);
    if (clamped) {
        inst_log(c, FMU_WARNING, "logStatusWarning", "%s: %s", fn, msg);
        return FMU_WARNING;
    }
    return FMU_OK;
}

FmuStatus inst_enter_initialization(Instance *c) {
    c->state = ST_INIT;
    return FMU_OK;
}

FmuStatus inst_exit_initialization(Instance *c, const char *fn) {
    char msg[256];
    if (model_validate(&c->m, msg, sizeof msg)) {
        c->state = ST_ERROR;
        return inst_refuse(c, fn, "%s", msg);
    }
#ifdef MODEL_HAS_JOINT_CHECKS
    /* parameters valid only together: refused, the instance left as it was */
    if (model_validate_joint(&c->m, msg, sizeof msg)) return inst_refuse(c, fn, "%s", msg);
#endif
    settle(c);
    /* Model Exchange, and FMI 3.0 Co-Simulation with event mode, start in Event Mode */
    c->state = c->type == FMU_MODEL_EXCHANGE || c->event_mode_used ? ST_EVENT : ST_STEP_COMPLETE;
    return FMU_OK;
}

FmuStatus inst_terminate(Instance *c) {
    c->state = ST_TERMINATED;
    return FMU_OK;
}

FmuStatus inst_reset(Instance *c) {
    model_set_defaults(&c->m);
    c->start_time = 0.0;
    settle(c);
    c->state = ST_INSTANTIATED;
    return FMU_OK;
}

/* ------------------------------------------------------- get and set */

FmuStatus inst_get_real(Instance *c, const char *fn, unsigned vr, double *value) {
    const ModelVariable *v = variable_of(vr, VAR_REAL);
    int found = v != NULL;
    if (found && v->offset == VAR_COMPUTED)
        found = model_get_computed_real(&c->m, c->type == FMU_CO_SIMULATION, vr, value);
    else if (found)
        *value = *real_at(&c->m, v);
    if (!found)
        return inst_refuse(c, fn, "%u is not the value reference of a %s variable", vr, value_type_name(c, VAR_REAL));
    if (!isfinite(*value)) {
        inst_log(c, FMU_WARNING, "logStatusWarning", "%s: %s = %g is beyond the double range", fn,
                 inst_variable_name(vr), *value);
        return FMU_WARNING;
    }
    return FMU_OK;
}

FmuStatus inst_get_integer(Instance *c, const char *fn, unsigned vr, int *value) {
    const ModelVariable *v = variable_of(vr, VAR_INTEGER);
    if (!v)
        return inst_refuse(c, fn, "%u is not the value reference of an %s variable", vr,
                           value_type_name(c, VAR_INTEGER));
    *value = *integer_at(&c->m, v);
    return FMU_OK;
}

FmuStatus inst_set_values(Instance *c, const char *fn, VariableType type, const unsigned vr[], size_t nvr,
                          const double *reals, const int *integers) {
    const char *type_name_ = value_type_name(c, type);
    ModelData trial;
    memcpy(&trial, &c->m, sizeof trial);
    for (size_t i = 0; i < nvr; i++) {
        const ModelVariable *v = variable_of(vr[i], type);
        if (!v || v->offset == VAR_COMPUTED || !settable_in(v->access))
            return inst_refuse(c, fn, "%u (%s) is not a settable %s variable", vr[i], inst_variable_name(vr[i]),
                               type_name_);
        if (!(c->state & settable_in(v->access)))
            return inst_refuse(c, fn, "%s can only be set before initialization ends (state %s)", v->name,
                               inst_state_name(c->state));
        if (type == VAR_REAL)
            *real_at(&trial, v) = reals[i];
        else
            *integer_at(&trial, v) = integers[i];
    }
    char msg[256];
    if (model_validate(&trial, msg, sizeof msg)) return inst_refuse(c, fn, "%s", msg);
    memcpy(&c->m, &trial, sizeof trial);
    /* parameters and start values re-derive the initial state; inputs set after
     * initialization only change the input */
    if (c->state & (ST_INSTANTIATED | ST_INIT)) settle(c);
    return FMU_OK;
}

/* ---------------------------------------------------------- FMU states */

/* What an FMU state holds: a magic word and the model's GUID first (so that a
 * pointer to anything else, another model's state included, is refused after
 * reading only these leading bytes), the model data, the mode it was taken in
 * and the interface of the instance it came from (a state is only valid there). */
static const char STATE_MAGIC[8] = {'F', 'M', 'U', 'S', 'T', 'M', 'E', 'M'};

typedef struct {
    char magic[8];
    char guid[sizeof MODEL_GUID];
    ModelData m;
    ModelState state;
    FmuInterface type;
} SavedState;

/* The serialized form: magic, the model's GUID, the mode, then every member
 * of the model data packed in field order (no padding, so equal states give
 * equal bytes), then an FNV-1a checksum of everything before it. */
static const char SERIAL_MAGIC[8] = {'F', 'M', 'U', 'S', 'T', 'A', 'T', '2'};

typedef struct {
    size_t offset, size;
} FieldSpan;

#define MODEL_FIELD_SPAN(type, name, dims) {offsetof(ModelData, name), sizeof(((ModelData *)0)->name)},
static const FieldSpan model_fields[] = {MODEL_FIELDS(MODEL_FIELD_SPAN)};
enum { N_MODEL_FIELDS = sizeof model_fields / sizeof model_fields[0] };

static const size_t GUID_BYTES = sizeof MODEL_GUID - 1;

static size_t packed_model_size(void) {
    size_t n = 0;
    for (int i = 0; i < N_MODEL_FIELDS; i++) n += model_fields[i].size;
    return n;
}

static size_t serial_size(void) {
    return sizeof SERIAL_MAGIC + GUID_BYTES + 2 * sizeof(int32_t) + packed_model_size() + sizeof(uint64_t);
}

static uint64_t checksum(const unsigned char *bytes, size_t n) {
    uint64_t h = 1469598103934665603ULL;
    for (size_t i = 0; i < n; i++) {
        h ^= bytes[i];
        h *= 1099511628211ULL;
    }
    return h;
}

static void serialize(const SavedState *s, unsigned char *out) {
    memcpy(out, SERIAL_MAGIC, sizeof SERIAL_MAGIC);
    out += sizeof SERIAL_MAGIC;
    memcpy(out, MODEL_GUID, GUID_BYTES);
    out += GUID_BYTES;
    const int32_t mode = (int32_t)s->state, type = (int32_t)s->type;
    memcpy(out, &mode, sizeof mode);
    out += sizeof mode;
    memcpy(out, &type, sizeof type);
    out += sizeof type;
    for (int i = 0; i < N_MODEL_FIELDS; i++) {
        memcpy(out, (const char *)&s->m + model_fields[i].offset, model_fields[i].size);
        out += model_fields[i].size;
    }
}

static void deserialize(const unsigned char *in, SavedState *s) {
    memset(s, 0, sizeof *s);
    in += sizeof SERIAL_MAGIC + GUID_BYTES;
    int32_t mode, type;
    memcpy(&mode, in, sizeof mode);
    in += sizeof mode;
    memcpy(&type, in, sizeof type);
    in += sizeof type;
    s->state = (ModelState)mode;
    s->type = (FmuInterface)type;
    for (int i = 0; i < N_MODEL_FIELDS; i++) {
        memcpy((char *)&s->m + model_fields[i].offset, in, model_fields[i].size);
        in += model_fields[i].size;
    }
}

/* Everything a restored state must satisfy besides the model's own checks,
 * for this instance. */
static const char *saved_state_problem(const SavedState *s, const Instance *c) {
    const ModelState known = ST_INSTANTIATED | ST_INIT | ST_EVENT | ST_CONTINUOUS | ST_STEP_COMPLETE |
                             ST_STEP_FAILED | ST_TERMINATED | ST_ERROR;
    /* FMI 3.0 Co-Simulation with event mode has an Event Mode of its own */
    const ModelState cs_modes_not = c->event_mode_used ? ST_CONTINUOUS : ST_EVENT | ST_CONTINUOUS;
    const ModelState me_modes_not = ST_STEP_COMPLETE | ST_STEP_FAILED;
    if (s->type != FMU_MODEL_EXCHANGE && s->type != FMU_CO_SIMULATION) return "unknown FMU type";
    if (s->type != c->type)
        return s->type == FMU_CO_SIMULATION ? "it was taken from a Co-Simulation instance, this one is Model Exchange"
                                             : "it was taken from a Model Exchange instance, this one is Co-Simulation";
    if (s->state == 0 || (s->state & ~known) || (s->state & (s->state - 1))) return "unknown mode";
    if (s->state & (s->type == FMU_CO_SIMULATION ? cs_modes_not : me_modes_not)) return "mode of the other FMU type";
    /* in Model Exchange's Event and Continuous-Time Modes the importer sets the continuous
     * states (fmi2SetContinuousStates) ahead of the discrete ones, which catch up only at
     * the next fmi2NewDiscreteStates: such a state is one the FMU holds, and is accepted */
    const int states_ahead = s->type == FMU_MODEL_EXCHANGE && (s->state & (ST_EVENT | ST_CONTINUOUS)) != 0;
    return model_check_restored(&s->m, states_ahead);
}

/* An in-memory state handed to this FMU: one it made (magic word and GUID), else NULL. Only
 * the leading bytes are read before the check passes. */
static const SavedState *own_state(const void *state) {
    const SavedState *s = state;
    if (memcmp(s->magic, STATE_MAGIC, sizeof STATE_MAGIC)) return NULL;
    if (memcmp(s->guid, MODEL_GUID, sizeof MODEL_GUID)) return NULL;
    return s;
}

#define NEED_OWN_STATE(state, fn)                                                                   \
    if (!own_state(state))                                                                          \
        return inst_refuse(c, fn, "the FMU state was not made by this FMU (%s, GUID %s)", MODEL_IDENTIFIER_STRING, \
                           MODEL_GUID);

static SavedState *new_saved_state(void) {
    SavedState *s = calloc(1, sizeof *s);
    if (s) {
        memcpy(s->magic, STATE_MAGIC, sizeof STATE_MAGIC);
        memcpy(s->guid, MODEL_GUID, sizeof MODEL_GUID);
    }
    return s;
}

FmuStatus inst_get_state(Instance *c, const char *fn, void **state) {
    NEED(state, fn, "FMUstate")
    if (*state) NEED_OWN_STATE(*state, fn)
    SavedState *s = *state ? (SavedState *)*state : new_saved_state();
    if (!s) return inst_refuse(c, fn, "out of memory");
    memcpy(&s->m, &c->m, sizeof s->m);
    s->state = c->state;
    s->type = c->type;
    *state = s;
    return FMU_OK;
}

FmuStatus inst_set_state(Instance *c, const char *fn, void *state) {
    NEED(state, fn, "FMUstate")
    NEED_OWN_STATE(state, fn)
    const SavedState *s = state;
    char msg[256];
    const char *problem = model_validate(&s->m, msg, sizeof msg);
    if (!problem) problem = saved_state_problem(s, c);
    if (problem) return inst_refuse(c, fn, "the FMU state is not valid for this instance: %s", problem);
    memcpy(&c->m, &s->m, sizeof c->m);
    c->state = s->state;
    model_workspace_prepare(c->work, &c->m);
    return FMU_OK;
}

FmuStatus inst_free_state(Instance *c, const char *fn, void **state) {
    NEED(state, fn, "FMUstate")
    if (*state) NEED_OWN_STATE(*state, fn)
    free(*state);
    *state = NULL;
    return FMU_OK;
}

FmuStatus inst_serialized_size(Instance *c, const char *fn, void *state, size_t *size) {
    NEED(state, fn, "FMUstate") NEED(size, fn, "size")
    NEED_OWN_STATE(state, fn)
    *size = serial_size();
    return FMU_OK;
}

FmuStatus inst_serialize(Instance *c, const char *fn, void *state, unsigned char *out, size_t size) {
    NEED(state, fn, "FMUstate") NEED(out, fn, "serializedState")
    NEED_OWN_STATE(state, fn)
    const size_t n = serial_size();
    if (size != n) return inst_refuse(c, fn, "size %zu is not the serialized size %zu", size, n);
    serialize(state, out);
    const uint64_t sum = checksum(out, n - sizeof(uint64_t));
    memcpy(out + n - sizeof sum, &sum, sizeof sum);
    return FMU_OK;
}

FmuStatus inst_deserialize(Instance *c, const char *fn, const unsigned char *in, size_t size, void **state) {
    NEED(in, fn, "serializedState") NEED(state, fn, "FMUstate")
    const size_t n = serial_size();
    if (size != n || memcmp(in, SERIAL_MAGIC, sizeof SERIAL_MAGIC) ||
        memcmp(in + sizeof SERIAL_MAGIC, MODEL_GUID, GUID_BYTES))
        return inst_refuse(c, fn, "the bytes are not a serialized %s state", MODEL_IDENTIFIER_STRING);
    uint64_t sum;
    memcpy(&sum, in + n - sizeof sum, sizeof sum);
    if (sum != checksum(in, n - sizeof sum))
        return inst_refuse(c, fn, "the serialized state is corrupted (checksum mismatch)");
    SavedState candidate;
    deserialize(in, &candidate);
    char msg[256];
    const char *problem = model_validate(&candidate.m, msg, sizeof msg);
    if (!problem) problem = saved_state_problem(&candidate, c);
    if (problem) return inst_refuse(c, fn, "the serialized state is invalid: %s", problem);
    if (*state) NEED_OWN_STATE(*state, fn)
    SavedState *s = *state ? (SavedState *)*state : new_saved_state();
    if (!s) return inst_refuse(c, fn, "out of memory");
    s->m = candidate.m;
    s->state = candidate.state;
    s->type = candidate.type;
    *state = s;
    return FMU_OK;
}

/* ------------------------------------------------------- derivatives */

static FmuStatus partial(Instance *c, const char *fn, unsigned unknown, unsigned known, double *d) {
    if (model_partial_derivative(&c->m, unknown, known, d)) return FMU_OK;
    return inst_refuse(c, fn, "d(%s)/d(%s) is not available: %s", inst_variable_name(unknown),
                       inst_variable_name(known), MODEL_PARTIALS);
}

FmuStatus inst_directional(Instance *c, const char *fn, const unsigned unknowns[], size_t n_unknowns,
                           const unsigned knowns[], size_t n_knowns, const double seed[], double sensitivity[]) {
    for (size_t i = 0; i < n_unknowns; i++) {
        double sum = 0.0;
        for (size_t j = 0; j < n_knowns; j++) {
            double d = 0.0;
            if (partial(c, fn, unknowns[i], knowns[j], &d) != FMU_OK) return FMU_ERROR;
            sum += d * seed[j];
        }
        sensitivity[i] = sum;
    }
    return FMU_OK;
}

FmuStatus inst_adjoint(Instance *c, const char *fn, const unsigned unknowns[], size_t n_unknowns,
                       const unsigned knowns[], size_t n_knowns, const double seed[], double sensitivity[]) {
    for (size_t j = 0; j < n_knowns; j++) {
        double sum = 0.0;
        for (size_t i = 0; i < n_unknowns; i++) {
            double d = 0.0;
            if (partial(c, fn, unknowns[i], knowns[j], &d) != FMU_OK) return FMU_ERROR;
            sum += seed[i] * d;
        }
        sensitivity[j] = sum;
    }
    return FMU_OK;
}

/* ------------------------------------------------------ Model Exchange */

FmuStatus inst_update_discrete_states(Instance *c, EventUpdate *update) {
    *update = (EventUpdate){0, 0, 0.0, ""};
    model_update_discrete_states(&c->m, update);
    if (update->changed) inst_log(c, FMU_OK, "logEvents", "%s", update->note);
    return FMU_OK;
}

FmuStatus inst_set_time(Instance *c, const char *fn, double time) {
    if (!isfinite(time)) return inst_refuse(c, fn, "time = %g is not a finite number", time);
    char msg[256];
    if (model_check_time(&c->m, time, msg, sizeof msg)) return inst_refuse(c, fn, "%s", msg);
    model_set_time(&c->m, time);
    return FMU_OK;
}

#define NEED_N_STATES(fn, nx)                                                                       \
    if ((nx) != N_STATES) return inst_refuse(c, fn, "nx = %zu, the model has %d states", (size_t)(nx), N_STATES);

FmuStatus inst_set_states(Instance *c, const char *fn, const double x[], size_t nx) {
    NEED(x, fn, "x")
    NEED_N_STATES(fn, nx)
    for (size_t i = 0; i < nx; i++)
        if (!isfinite(x[i])) return inst_refuse(c, fn, "state %zu = %g is not a finite number", i, x[i]);
    char msg[256];
    if (model_check_states(x, msg, sizeof msg)) return inst_refuse(c, fn, "%s", msg);
    model_set_states(&c->m, x);
    return FMU_OK;
}

FmuStatus inst_get_derivatives(Instance *c, const char *fn, double dx[], size_t nx) {
    NEED(dx, fn, "derivatives")
    NEED_N_STATES(fn, nx)
    model_get_derivatives(&c->m, dx);
    for (size_t i = 0; i < nx; i++)
        if (!isfinite(dx[i])) return inst_refuse(c, fn, "derivative %zu = %g is not finite", i, dx[i]);
    return FMU_OK;
}

FmuStatus inst_get_event_indicators(Instance *c, const char *fn, double z[], size_t nz) {
    NEED(z, fn, "eventIndicators")
    if (nz != N_EVENT_INDICATORS)
        return inst_refuse(c, fn, "ni = %zu, the model has %d event indicators", nz, N_EVENT_INDICATORS);
    model_get_event_indicators(&c->m, z);
    return FMU_OK;
}

FmuStatus inst_get_states(Instance *c, const char *fn, double x[], size_t nx) {
    NEED(x, fn, "x")
    NEED_N_STATES(fn, nx)
    model_get_states(&c->m, x);
    return FMU_OK;
}

FmuStatus inst_get_nominals(Instance *c, const char *fn, double nominals[], size_t nx) {
    NEED(nominals, fn, "x_nominal")
    NEED_N_STATES(fn, nx)
    for (size_t i = 0; i < nx; i++) nominals[i] = 1.0;
    return FMU_OK;
}

/* ------------------------------------------------------ Co-Simulation */

FmuStatus inst_set_input_derivatives(Instance *c, const char *fn, const unsigned vr[], size_t nvr,
                                     const int order[], const double value[]) {
#ifdef MODEL_HAS_INPUT_DERIVATIVES
    if (nvr == 0) return FMU_OK;
    NEED(vr, fn, "vr")
    NEED(order, fn, "order") NEED(value, fn, "value")
    /* applied to a copy, committed only if every element is accepted */
    ModelData trial;
    memcpy(&trial, &c->m, sizeof trial);
    char msg[256];
    for (size_t i = 0; i < nvr; i++)
        if (model_set_input_derivative(&trial, vr[i], order[i], value[i], msg, sizeof msg))
            return inst_refuse(c, fn, "%s", msg);
    memcpy(&c->m, &trial, sizeof trial);
    return FMU_OK;
#else
    (void)vr, (void)order, (void)value;
    return nvr == 0 ? FMU_OK : inst_refuse(c, fn, "the model has no inputs");
#endif
}

FmuStatus inst_get_output_derivatives(Instance *c, const char *fn, const unsigned vr[], size_t nvr,
                                      const int order[], double value[]) {
#ifdef MODEL_HAS_OUTPUT_DERIVATIVES
    /* Co-Simulation only, after a completed (or the last failed) step: the derivatives at the
     * current communication point (FMI 2.0, 4.2.3); the model's hook computes each element. */
    if (nvr == 0) return FMU_OK;
    NEED(vr, fn, "vr")
    NEED(order, fn, "order") NEED(value, fn, "value")
    char msg[256];
    for (size_t i = 0; i < nvr; i++) {
        if (model_get_output_derivative(&c->m, vr[i], order[i], &value[i], msg, sizeof msg))
            return inst_refuse(c, fn, "%s", msg);
        if (!isfinite(value[i]))
            return inst_refuse(c, fn, "the derivative of order %d of value reference %u is not finite", order[i],
                               vr[i]);
    }
    return FMU_OK;
#else
    (void)vr, (void)order, (void)value;
    return nvr == 0 ? FMU_OK : inst_refuse(c, fn, "output derivatives are not provided");
#endif
}

FmuStatus inst_do_step(Instance *c, const char *fn, double t, double h, int stop_at_event, int *event) {
    *event = 0;
    if (!(h >= 0.0) || !isfinite(h))
        return inst_refuse(c, fn, "communicationStepSize = %g is outside the allowed range: >= 0", h);
    const double now = model_get_time(&c->m);
    if (!isfinite(t) || fabs(t - now) > 1e-9 * fmax(1.0, fabs(now)))
        return inst_refuse(c, fn, "currentCommunicationPoint = %.17g differs from the FMU's time %.17g", t, now);
    /* a step of length zero advances nothing: the state stays bit for bit as it is, and the
     * outputs over the last step describe this empty step */
    if (h == 0.0) {
#ifdef MODEL_HAS_STEP_DIAGNOSTICS
        model_reset_step_diagnostics(&c->m);
#endif
        return FMU_OK;
    }
    char msg[400];
    ModelData before;
    memcpy(&before, &c->m, sizeof before);
#ifdef MODEL_HAS_STEP_EVENTS
    const int result = stop_at_event ? model_do_step_until_event(&c->m, c->work, h, event, msg, sizeof msg)
                                     : model_do_step(&c->m, c->work, h, msg, sizeof msg);
#else
    (void)stop_at_event;
    const int result = model_do_step(&c->m, c->work, h, msg, sizeof msg);
#endif
    if (result == MODEL_STEP_DISCARD) {
        /* StepFailed: the model stopped where its state left the
         * allowed range; getters and the status functions report there */
        c->state = ST_STEP_FAILED;
        inst_log(c, FMU_DISCARD, "logStatusDiscard", "%s: %s", fn, msg);
        return FMU_DISCARD;
    }
    if (result != MODEL_STEP_OK) {
        *event = 0;
        /* a refused step size leaves the instance as it was; a failed integration is an error */
        if (model_get_time(&c->m) == now && !memcmp(&before, &c->m, sizeof before))
            return inst_refuse(c, fn, "%s", msg);
        c->state = ST_ERROR;
        return inst_refuse(c, fn, "%s", msg);
    }
    double x[N_STATES];
    model_get_states(&c->m, x);
    for (int i = 0; i < N_STATES; i++)
        if (!isfinite(x[i])) {
            c->state = ST_ERROR;
            *event = 0;
            return inst_refuse(c, fn, "the step ended in a non-finite state (state %d = %g)", i, x[i]);
        }
    return FMU_OK;
}

/* ------------------------------------- a model's optional entry points */

int fmu_check_step_allowed(void *instance, const char *fn) {
    Instance *c = instance;
    if (!c) return FMU_ERROR;
    char msg[160];
    /* a model's own stepping entry point follows DoStep's row of the adapter's state table */
    if (inst_call_refusal(c, c->step_rule, msg, sizeof msg)) return inst_refuse(c, fn, "%s", msg);
    return FMU_OK;
}

int fmu_refuse(void *instance, const char *fn, const char *fmt, ...) {
    char buf[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    return instance ? inst_refuse(instance, fn, "%s", buf) : FMU_ERROR;
}
