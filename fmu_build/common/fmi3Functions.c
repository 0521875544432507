/* The FMI 3.0 adapter (Model Exchange and Co-Simulation with event mode and
 * early return): every fmi3 entry point checks its row of the FMI 3.0 state
 * table, checks its pointer arguments, maps FMI 3.0 value references (arrays
 * included) onto the model's scalar variables and hands the call to the
 * version-neutral instance (instance.h), which holds all the logic the FMI
 * 2.0 adapter (fmi2Functions.c) shares.
 *
 * fmi3_variables.h is generated with the FMI 3.0 modelDescription.xml from the
 * model's FMI 2.0 one and its FMI 3.0 supplement (tools/write_fmi3.py): which
 * value references are arrays and which scalars they hold, and the value
 * reference of the event-indicator array. The FMI 3.0 headers come from fmpy's
 * c-code folder at build time (mk/fmi3.mk). */
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "instance.h"
#include "fmi3_variables.h"

typedef struct {
    Instance core;
    fmi3InstanceEnvironment environment;
    fmi3LogMessageCallback log_message;
} Fmi3Instance;

static void fmi3_logger(const Instance *c, FmuStatus status, const char *category, const char *message) {
    const Fmi3Instance *f = (const Fmi3Instance *)c;
    if (f->log_message) f->log_message(f->environment, (fmi3Status)status, category, message);
}

/* The FMI 3.0 state table (FMI 3.0.1, sections 3.2 and 4.2, the state
 * machines of Model Exchange and Co-Simulation). Step Mode is ST_STEP_COMPLETE;
 * Co-Simulation's Event Mode (eventModeUsed) is ST_EVENT; after a step that
 * left the model's range (fmi3Discard, terminateSimulation) the instance is in
 * ST_STEP_FAILED, where only getters, FMU states and fmi3Terminate are allowed.
 * Deliberate extensions, each harmless and the same as FMI 2.0's: the getters
 * in Instantiated, fmi3SetTime in Instantiated, fmi3SetContinuousStates in
 * Event Mode, fmi3EnterEventMode in Event Mode. Configuration Mode, clocks and
 * Scheduled Execution are refused with a message (the models have no
 * structural parameters and no clocks). */
#define ST_AFTER_INIT (ST_EVENT | ST_CONTINUOUS | ST_STEP_COMPLETE | ST_STEP_FAILED | ST_TERMINATED)
#define ST_LIVE (ST_INSTANTIATED | ST_INIT | ST_AFTER_INIT | ST_ERROR)
#define ST_GET (ST_INSTANTIATED | ST_INIT | ST_AFTER_INIT | ST_ERROR)
#define ST_SET (ST_INSTANTIATED | ST_INIT | ST_EVENT | ST_CONTINUOUS | ST_STEP_COMPLETE)
#define ST_ME_READ (ST_INIT | ST_EVENT | ST_CONTINUOUS | ST_TERMINATED | ST_ERROR)

#define FMI3_CALLS(X)                                                                                   \
    X(SetDebugLogging, ST_LIVE, FOR_BOTH)                                                               \
    X(EnterInitializationMode, ST_INSTANTIATED, FOR_BOTH)                                               \
    X(ExitInitializationMode, ST_INIT, FOR_BOTH)                                                        \
    X(EnterEventMode, ST_EVENT | ST_CONTINUOUS | ST_STEP_COMPLETE, FOR_BOTH)                            \
    X(Terminate, ST_EVENT | ST_CONTINUOUS | ST_STEP_COMPLETE | ST_STEP_FAILED, FOR_BOTH)                \
    X(Reset, ST_LIVE, FOR_BOTH)                                                                         \
    X(GetFloat64, ST_GET, FOR_BOTH) X(GetInt32, ST_GET, FOR_BOTH) X(GetOther, ST_GET, FOR_BOTH)         \
    X(SetFloat64, ST_SET, FOR_BOTH) X(SetInt32, ST_SET, FOR_BOTH) X(SetOther, ST_SET, FOR_BOTH)         \
    X(GetFMUState, ST_LIVE, FOR_BOTH) X(SetFMUState, ST_LIVE, FOR_BOTH)                                 \
    X(FreeFMUState, ST_LIVE, FOR_BOTH) X(SerializedFMUStateSize, ST_LIVE, FOR_BOTH)                     \
    X(SerializeFMUState, ST_LIVE, FOR_BOTH) X(DeserializeFMUState, ST_LIVE, FOR_BOTH)                   \
    X(GetDirectionalDerivative, ST_INIT | ST_AFTER_INIT | ST_ERROR, FOR_BOTH)                           \
    X(GetAdjointDerivative, ST_INIT | ST_AFTER_INIT | ST_ERROR, FOR_BOTH)                               \
    X(Unsupported, ST_LIVE, FOR_BOTH)                                                                   \
    X(UpdateDiscreteStates, ST_EVENT, FOR_BOTH)                                                         \
    X(EnterContinuousTimeMode, ST_EVENT, FOR_ME)                                                        \
    X(CompletedIntegratorStep, ST_CONTINUOUS, FOR_ME)                                                   \
    X(SetTime, ST_INSTANTIATED | ST_EVENT | ST_CONTINUOUS, FOR_ME)                                      \
    X(SetContinuousStates, ST_EVENT | ST_CONTINUOUS, FOR_ME)                                            \
    X(GetContinuousStateDerivatives, ST_EVENT | ST_CONTINUOUS | ST_TERMINATED | ST_ERROR, FOR_ME)       \
    X(GetEventIndicators, ST_ME_READ, FOR_ME)                                                           \
    X(GetContinuousStates, ST_ME_READ, FOR_ME)                                                          \
    X(GetNominalsOfContinuousStates, ST_INSTANTIATED | ST_EVENT | ST_CONTINUOUS | ST_TERMINATED | ST_ERROR, \
      FOR_ME)                                                                                           \
    X(GetNumberOfEventIndicators, ST_LIVE, FOR_BOTH)                                                    \
    X(GetNumberOfContinuousStates, ST_LIVE, FOR_BOTH)                                                   \
    X(EnterStepMode, ST_EVENT, FOR_CS)                                                                  \
    X(GetOutputDerivatives, ST_STEP_COMPLETE | ST_STEP_FAILED | ST_TERMINATED, FOR_CS)                  \
    X(DoStep, ST_STEP_COMPLETE, FOR_CS)

#define CALL_ID(name, allowed, interfaces) CALL_##name,
typedef enum { FMI3_CALLS(CALL_ID) N_CALLS } CallId;
#undef CALL_ID

#define CALL_RULE(name, allowed_, interfaces_) [CALL_##name] = {"fmi3" #name, (allowed_), (interfaces_)},
static const CallRule CALL_RULES[N_CALLS] = {FMI3_CALLS(CALL_RULE)};
#undef CALL_RULE

#define ENTER(c, call) INST_ENTER(c, &CALL_RULES[CALL_##call], fmi3Status)
#define FN(call) (CALL_RULES[CALL_##call].name)
#define NEED(ptr, fn, what) INST_NEED(ptr, fmi3Status, fn, what)

/* --------------------------------------------- FMI 3.0 value references */

enum { N_ARRAYS = sizeof fmi3_array_vr / sizeof fmi3_array_vr[0] - 1 }; /* the tables end with a sentinel */

/* The scalars behind an FMI 3.0 Float64 value reference: an array's elements
 * (row-major), the scalar itself, or for the event-indicator array none (its
 * count in *n, elements NULL); 0 when vr is no FMI 3.0 variable (an array
 * element's own FMI 2.0 value reference included). */
static int float64_scalars(unsigned vr, const unsigned **elements, size_t *n, unsigned *single) {
    for (int a = 0; a < N_ARRAYS; a++)
        if (fmi3_array_vr[a] == vr) {
            *elements = &fmi3_array_elements[fmi3_array_first[a]];
            *n = fmi3_array_count[a];
            return 1;
        }
    for (int a = 0; a < N_ARRAYS; a++)
        for (unsigned k = 0; k < fmi3_array_count[a]; k++)
            if (fmi3_array_elements[fmi3_array_first[a] + k] == vr) return 0;
#if N_EVENT_INDICATORS > 0
    if (vr == FMI3_EVENT_INDICATORS_VR) {
        *elements = NULL;
        *n = N_EVENT_INDICATORS;
        return 1;
    }
#endif
    if (vr >= N_VALUE_REFERENCES) return 0;
    *single = vr;
    *elements = single;
    *n = 1;
    return 1;
}

/* The number of values the value references stand for, or a refusal. */
static fmi3Status count_values(Instance *inst, const char *fn, const fmi3ValueReference vr[], size_t nvr,
                               size_t nValues) {
    size_t total = 0;
    for (size_t i = 0; i < nvr; i++) {
        const unsigned *elements = NULL;
        size_t n = 0;
        unsigned single = 0;
        if (!float64_scalars(vr[i], &elements, &n, &single))
            return (fmi3Status)inst_refuse(inst, fn, "%u is not the value reference of a Float64 variable", vr[i]);
        total += n;
    }
    if (total != nValues)
        return (fmi3Status)inst_refuse(inst, fn, "nValues = %zu, the value references hold %zu values", nValues, total);
    return fmi3OK;
}

/* ----------------------------------------------------- common functions */

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[]) {
    ENTER(c, SetDebugLogging)
    if (nCategories > 0) NEED(categories, FN(SetDebugLogging), "categories")
    inst->logging = loggingOn ? 1 : 0;
    return fmi3OK;
}

static fmi3Instance instantiate(const char *fn, fmi3String instanceName, fmi3String token, FmuInterface type,
                                fmi3Boolean loggingOn, fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                fmi3InstanceEnvironment environment, fmi3LogMessageCallback logMessage) {
    Fmi3Instance proto = {.core = {.logger = fmi3_logger,
                                   .step_rule = &CALL_RULES[CALL_DoStep],
                                   .name = (char *)(instanceName ? instanceName : "?"),
                                   .type = type,
                                   .fmi_version = 3,
                                   .logging = loggingOn ? 1 : 0,
                                   .event_mode_used = eventModeUsed ? 1 : 0,
                                   .early_return_allowed = earlyReturnAllowed ? 1 : 0},
                          .environment = environment,
                          .log_message = logMessage};
    if (!instanceName || !*instanceName) {
        inst_refuse(&proto.core, fn, "instanceName must be a non-empty string");
        return NULL;
    }
    if (!token || strcmp(token, MODEL_GUID) != 0) {
        inst_refuse(&proto.core, fn, "instantiationToken %s does not match the FMU's %s", token ? token : "(null)",
                    MODEL_GUID);
        return NULL;
    }
    return inst_create(sizeof(Fmi3Instance), &proto.core, fn);
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
    (void)resourcePath, (void)visible;
    return instantiate("fmi3InstantiateModelExchange", instanceName, instantiationToken, FMU_MODEL_EXCHANGE,
                       loggingOn, fmi3False, fmi3False, instanceEnvironment, logMessage);
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate) {
    (void)resourcePath, (void)visible, (void)requiredIntermediateVariables, (void)intermediateUpdate;
    if (nRequiredIntermediateVariables > 0) {
        /* the FMU declares no intermediate update: no variable can be one */
        Fmi3Instance proto = {.core = {.logger = fmi3_logger, .name = (char *)(instanceName ? instanceName : "?")},
                              .environment = instanceEnvironment,
                              .log_message = logMessage};
        inst_refuse(&proto.core, "fmi3InstantiateCoSimulation",
                    "nRequiredIntermediateVariables = %zu: the FMU provides no intermediate update (0 allowed)",
                    nRequiredIntermediateVariables);
        return NULL;
    }
    return instantiate("fmi3InstantiateCoSimulation", instanceName, instantiationToken, FMU_CO_SIMULATION, loggingOn,
                       eventModeUsed, earlyReturnAllowed, instanceEnvironment, logMessage);
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption) {
    (void)instantiationToken, (void)resourcePath, (void)visible, (void)loggingOn, (void)clockUpdate;
    (void)lockPreemption, (void)unlockPreemption;
    Fmi3Instance proto = {.core = {.logger = fmi3_logger, .name = (char *)(instanceName ? instanceName : "?")},
                          .environment = instanceEnvironment,
                          .log_message = logMessage};
    inst_refuse(&proto.core, "fmi3InstantiateScheduledExecution",
                "the FMU provides Model Exchange and Co-Simulation only, not Scheduled Execution");
    return NULL;
}

void fmi3FreeInstance(fmi3Instance c) { inst_free((Instance *)c); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    ENTER(c, EnterInitializationMode)
    (void)stopTimeDefined, (void)stopTime;
    const FmuStatus status = inst_setup(inst, FN(EnterInitializationMode), toleranceDefined, tolerance, startTime);
    if (status > FMU_WARNING) return (fmi3Status)status;
    inst_enter_initialization(inst);
    return (fmi3Status)status;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance c) {
    ENTER(c, ExitInitializationMode)
    return (fmi3Status)inst_exit_initialization(inst, FN(ExitInitializationMode));
}

fmi3Status fmi3EnterEventMode(fmi3Instance c) {
    ENTER(c, EnterEventMode)
    if (inst->type == FMU_CO_SIMULATION && !inst->event_mode_used)
        return (fmi3Status)inst_refuse(inst, FN(EnterEventMode),
                                       "Co-Simulation Event Mode needs an instance instantiated with eventModeUsed");
    inst->state = ST_EVENT;
    return fmi3OK;
}

fmi3Status fmi3Terminate(fmi3Instance c) {
    ENTER(c, Terminate)
    return (fmi3Status)inst_terminate(inst);
}

fmi3Status fmi3Reset(fmi3Instance c) {
    ENTER(c, Reset)
    return (fmi3Status)inst_reset(inst);
}

/* ------------------------------------------------------- get and set */

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 values[],
                          size_t nValues) {
    ENTER(c, GetFloat64)
    const char *fn = FN(GetFloat64);
    if (nvr == 0) return fmi3OK;
    NEED(vr, fn, "valueReferences") NEED(values, fn, "values")
    const fmi3Status counted = count_values(inst, fn, vr, nvr, nValues);
    if (counted != fmi3OK) return counted;
    FmuStatus status = FMU_OK;
    size_t k = 0;
    for (size_t i = 0; i < nvr; i++) {
        const unsigned *elements = NULL;
        size_t n = 0;
        unsigned single = 0;
        float64_scalars(vr[i], &elements, &n, &single);
        if (!elements) {
            const FmuStatus s = inst_get_event_indicators(inst, fn, &values[k], n);
            if (s != FMU_OK) return (fmi3Status)s;
        } else {
            for (size_t e = 0; e < n; e++) {
                const FmuStatus s = inst_get_real(inst, fn, elements[e], &values[k + e]);
                if (s == FMU_ERROR) return fmi3Error;
                if (s > status) status = s;
            }
        }
        k += n;
    }
    return (fmi3Status)status;
}

fmi3Status fmi3GetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Int32 values[],
                        size_t nValues) {
    ENTER(c, GetInt32)
    const char *fn = FN(GetInt32);
    if (nvr == 0) return fmi3OK;
    NEED(vr, fn, "valueReferences") NEED(values, fn, "values")
    if (nValues != nvr)
        return (fmi3Status)inst_refuse(inst, fn, "nValues = %zu, the value references hold %zu values", nValues, nvr);
    for (size_t i = 0; i < nvr; i++) {
        int value = 0;
        if (inst_get_integer(inst, fn, vr[i], &value) != FMU_OK) return fmi3Error;
        values[i] = value;
    }
    return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Float64 values[],
                          size_t nValues) {
    ENTER(c, SetFloat64)
    const char *fn = FN(SetFloat64);
    if (nvr == 0) return fmi3OK;
    NEED(vr, fn, "valueReferences") NEED(values, fn, "values")
    const fmi3Status counted = count_values(inst, fn, vr, nvr, nValues);
    if (counted != fmi3OK) return counted;
    /* the arrays spelled out as their scalars, then one atomic set of all of them */
    unsigned *scalars = malloc((nValues ? nValues : 1) * sizeof *scalars);
    if (!scalars) return (fmi3Status)inst_refuse(inst, fn, "out of memory");
    size_t k = 0;
    for (size_t i = 0; i < nvr; i++) {
        const unsigned *elements = NULL;
        size_t n = 0;
        unsigned single = 0;
        float64_scalars(vr[i], &elements, &n, &single);
        if (!elements) {
            free(scalars);
            return (fmi3Status)inst_refuse(inst, fn, "%u (eventIndicators) is not a settable Float64 variable", vr[i]);
        }
        memcpy(&scalars[k], elements, n * sizeof *scalars);
        k += n;
    }
    const FmuStatus status = inst_set_values(inst, fn, VAR_REAL, scalars, nValues, values, NULL);
    free(scalars);
    return (fmi3Status)status;
}

fmi3Status fmi3SetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Int32 values[],
                        size_t nValues) {
    ENTER(c, SetInt32)
    const char *fn = FN(SetInt32);
    if (nvr == 0) return fmi3OK;
    NEED(vr, fn, "valueReferences") NEED(values, fn, "values")
    if (nValues != nvr)
        return (fmi3Status)inst_refuse(inst, fn, "nValues = %zu, the value references hold %zu values", nValues, nvr);
    int *ints = malloc(nvr * sizeof *ints);
    if (!ints) return (fmi3Status)inst_refuse(inst, fn, "out of memory");
    for (size_t i = 0; i < nvr; i++) ints[i] = values[i];
    const FmuStatus status = inst_set_values(inst, fn, VAR_INTEGER, vr, nvr, NULL, ints);
    free(ints);
    return (fmi3Status)status;
}

/* The value types the models do not have: an empty call is fine, any value
 * reference is refused; the entry points share the getters' and setters' rows
 * and name themselves. */
static fmi3Status no_variables(fmi3Instance c, CallId row, const char *fn, size_t nvr, const char *type_word) {
    Instance *inst = (Instance *)c;
    if (!inst) return fmi3Error;
    char refusal[160];
    if (inst_call_refusal(inst, &CALL_RULES[row], refusal, sizeof refusal))
        return (fmi3Status)inst_refuse(inst, fn, "%s", refusal);
    return nvr == 0 ? fmi3OK : (fmi3Status)inst_refuse(inst, fn, "the model has no %s variables", type_word);
}

#define GET_NONE(type, word)                                                                        \
    fmi3Status fmi3Get##type(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3##type values[], \
                             size_t nValues) {                                                      \
        (void)vr, (void)values, (void)nValues;                                                      \
        return no_variables(c, CALL_GetOther, "fmi3Get" #type, nvr, word);                          \
    }                                                                                               \
    fmi3Status fmi3Set##type(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3##type values[], \
                             size_t nValues) {                                                      \
        (void)vr, (void)values, (void)nValues;                                                      \
        return no_variables(c, CALL_SetOther, "fmi3Set" #type, nvr, word);                          \
    }
GET_NONE(Float32, "Float32")
GET_NONE(Int8, "Int8")
GET_NONE(UInt8, "UInt8")
GET_NONE(Int16, "Int16")
GET_NONE(UInt16, "UInt16")
GET_NONE(UInt32, "UInt32")
GET_NONE(Int64, "Int64")
GET_NONE(UInt64, "UInt64")
GET_NONE(Boolean, "Boolean")
GET_NONE(String, "String")
#undef GET_NONE

fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, size_t valueSizes[],
                         fmi3Binary values[], size_t nValues) {
    (void)vr, (void)valueSizes, (void)values, (void)nValues;
    return no_variables(c, CALL_GetOther, "fmi3GetBinary", nvr, "Binary");
}

fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const size_t valueSizes[],
                         const fmi3Binary values[], size_t nValues) {
    (void)vr, (void)valueSizes, (void)values, (void)nValues;
    return no_variables(c, CALL_SetOther, "fmi3SetBinary", nvr, "Binary");
}

fmi3Status fmi3GetClock(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Clock values[]) {
    (void)vr, (void)values;
    return no_variables(c, CALL_GetOther, "fmi3GetClock", nvr, "Clock");
}

fmi3Status fmi3SetClock(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Clock values[]) {
    (void)vr, (void)values;
    return no_variables(c, CALL_SetOther, "fmi3SetClock", nvr, "Clock");
}

/* What the models do not provide (no structural parameters, no clocks, no
 * dependency queries, no clocked partitions): refused, with what instead. */
static fmi3Status unsupported(fmi3Instance c, const char *fn, const char *why) {
    Instance *inst = (Instance *)c;
    if (!inst) return fmi3Error;
    return (fmi3Status)inst_refuse(inst, fn, "%s", why);
}

#define NO_CLOCKS "the model has no clocks"

fmi3Status fmi3GetIntervalDecimal(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 intervals[],
                                  fmi3IntervalQualifier qualifiers[]) {
    (void)vr, (void)nvr, (void)intervals, (void)qualifiers;
    return unsupported(c, "fmi3GetIntervalDecimal", NO_CLOCKS);
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3UInt64 counters[],
                                   fmi3UInt64 resolutions[], fmi3IntervalQualifier qualifiers[]) {
    (void)vr, (void)nvr, (void)counters, (void)resolutions, (void)qualifiers;
    return unsupported(c, "fmi3GetIntervalFraction", NO_CLOCKS);
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 shifts[]) {
    (void)vr, (void)nvr, (void)shifts;
    return unsupported(c, "fmi3GetShiftDecimal", NO_CLOCKS);
}

fmi3Status fmi3GetShiftFraction(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3UInt64 counters[],
                                fmi3UInt64 resolutions[]) {
    (void)vr, (void)nvr, (void)counters, (void)resolutions;
    return unsupported(c, "fmi3GetShiftFraction", NO_CLOCKS);
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                  const fmi3Float64 intervals[]) {
    (void)vr, (void)nvr, (void)intervals;
    return unsupported(c, "fmi3SetIntervalDecimal", NO_CLOCKS);
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                   const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]) {
    (void)vr, (void)nvr, (void)counters, (void)resolutions;
    return unsupported(c, "fmi3SetIntervalFraction", NO_CLOCKS);
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Float64 shifts[]) {
    (void)vr, (void)nvr, (void)shifts;
    return unsupported(c, "fmi3SetShiftDecimal", NO_CLOCKS);
}

fmi3Status fmi3SetShiftFraction(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]) {
    (void)vr, (void)nvr, (void)counters, (void)resolutions;
    return unsupported(c, "fmi3SetShiftFraction", NO_CLOCKS);
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance c, fmi3ValueReference clockReference, fmi3Float64 activationTime) {
    (void)clockReference, (void)activationTime;
    return unsupported(c, "fmi3ActivateModelPartition", "the FMU provides no Scheduled Execution");
}

fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance c) {
    return unsupported(c, "fmi3EvaluateDiscreteStates", "the model has no clocked partitions to evaluate");
}

fmi3Status fmi3EnterConfigurationMode(fmi3Instance c) {
    return unsupported(c, "fmi3EnterConfigurationMode", "the model has no structural parameters");
}

fmi3Status fmi3ExitConfigurationMode(fmi3Instance c) {
    return unsupported(c, "fmi3ExitConfigurationMode", "the model has no structural parameters");
}

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance c, fmi3ValueReference valueReference,
                                               size_t *nDependencies) {
    (void)valueReference, (void)nDependencies;
    return unsupported(c, "fmi3GetNumberOfVariableDependencies",
                       "variable dependencies are given in the modelDescription's ModelStructure only");
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance c, fmi3ValueReference dependent, size_t elementIndicesOfDependent[],
                                       fmi3ValueReference independents[], size_t elementIndicesOfIndependents[],
                                       fmi3DependencyKind dependencyKinds[], size_t nDependencies) {
    (void)dependent, (void)elementIndicesOfDependent, (void)independents, (void)elementIndicesOfIndependents;
    (void)dependencyKinds, (void)nDependencies;
    return unsupported(c, "fmi3GetVariableDependencies",
                       "variable dependencies are given in the modelDescription's ModelStructure only");
}

/* ---------------------------------------------------------- FMU states */

fmi3Status fmi3GetFMUState(fmi3Instance c, fmi3FMUState *FMUState) {
    ENTER(c, GetFMUState)
    return (fmi3Status)inst_get_state(inst, FN(GetFMUState), FMUState);
}

fmi3Status fmi3SetFMUState(fmi3Instance c, fmi3FMUState FMUState) {
    ENTER(c, SetFMUState)
    return (fmi3Status)inst_set_state(inst, FN(SetFMUState), FMUState);
}

fmi3Status fmi3FreeFMUState(fmi3Instance c, fmi3FMUState *FMUState) {
    ENTER(c, FreeFMUState)
    return (fmi3Status)inst_free_state(inst, FN(FreeFMUState), FMUState);
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance c, fmi3FMUState FMUState, size_t *size) {
    ENTER(c, SerializedFMUStateSize)
    return (fmi3Status)inst_serialized_size(inst, FN(SerializedFMUStateSize), FMUState, size);
}

fmi3Status fmi3SerializeFMUState(fmi3Instance c, fmi3FMUState FMUState, fmi3Byte serializedState[], size_t size) {
    ENTER(c, SerializeFMUState)
    return (fmi3Status)inst_serialize(inst, FN(SerializeFMUState), FMUState, serializedState, size);
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance c, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState *FMUState) {
    ENTER(c, DeserializeFMUState)
    return (fmi3Status)inst_deserialize(inst, FN(DeserializeFMUState), serializedState, size, FMUState);
}

/* ------------------------------------------------------- derivatives */

/* Directional and adjoint derivatives on scalar value references (the
 * partials the models provide are between scalars: states, derivatives,
 * outputs); nSeed and nSensitivity must match the counts. */
static fmi3Status derivative_arguments(Instance *inst, const char *fn, const fmi3ValueReference unknowns[],
                                       size_t nUnknowns, const fmi3ValueReference knowns[], size_t nKnowns,
                                       const fmi3Float64 seed[], size_t nSeed, fmi3Float64 sensitivity[],
                                       size_t nSensitivity, size_t want_seed, size_t want_sensitivity) {
    NEED(unknowns, fn, "unknowns") NEED(sensitivity, fn, "sensitivity")
    if (nKnowns > 0) {
        NEED(knowns, fn, "knowns") NEED(seed, fn, "seed")
    }
    if (nSeed != want_seed) return (fmi3Status)inst_refuse(inst, fn, "nSeed = %zu, expected %zu", nSeed, want_seed);
    if (nSensitivity != want_sensitivity)
        return (fmi3Status)inst_refuse(inst, fn, "nSensitivity = %zu, expected %zu", nSensitivity, want_sensitivity);
    (void)nUnknowns;
    return fmi3OK;
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance c, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                        const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                        size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity) {
    ENTER(c, GetDirectionalDerivative)
    const char *fn = FN(GetDirectionalDerivative);
    if (nUnknowns == 0) return fmi3OK;
    const fmi3Status ok = derivative_arguments(inst, fn, unknowns, nUnknowns, knowns, nKnowns, seed, nSeed,
                                               sensitivity, nSensitivity, nKnowns, nUnknowns);
    if (ok != fmi3OK) return ok;
    return (fmi3Status)inst_directional(inst, fn, unknowns, nUnknowns, knowns, nKnowns, seed, sensitivity);
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance c, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                    const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                    size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity) {
    ENTER(c, GetAdjointDerivative)
    const char *fn = FN(GetAdjointDerivative);
    if (nKnowns == 0) return fmi3OK;
    NEED(knowns, fn, "knowns") NEED(sensitivity, fn, "sensitivity")
    if (nUnknowns > 0) {
        NEED(unknowns, fn, "unknowns") NEED(seed, fn, "seed")
    }
    if (nSeed != nUnknowns) return (fmi3Status)inst_refuse(inst, fn, "nSeed = %zu, expected %zu", nSeed, nUnknowns);
    if (nSensitivity != nKnowns)
        return (fmi3Status)inst_refuse(inst, fn, "nSensitivity = %zu, expected %zu", nSensitivity, nKnowns);
    return (fmi3Status)inst_adjoint(inst, fn, unknowns, nUnknowns, knowns, nKnowns, seed, sensitivity);
}

/* ------------------------------------------- Event Mode (ME and CS) */

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation, fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged, fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime) {
    ENTER(c, UpdateDiscreteStates)
    const char *fn = FN(UpdateDiscreteStates);
    NEED(discreteStatesNeedUpdate, fn, "discreteStatesNeedUpdate") NEED(terminateSimulation, fn, "terminateSimulation")
    NEED(nominalsOfContinuousStatesChanged, fn, "nominalsOfContinuousStatesChanged")
    NEED(valuesOfContinuousStatesChanged, fn, "valuesOfContinuousStatesChanged")
    NEED(nextEventTimeDefined, fn, "nextEventTimeDefined") NEED(nextEventTime, fn, "nextEventTime")
    EventUpdate update = {0, 0, 0.0, ""};
    /* Model Exchange: the discrete states catch up with the continuous ones. Co-Simulation:
     * a step that stopped at an event has already entered the discrete state after it (the
     * contact region beyond the crossing, the stiffness level after the switch), so there is
     * nothing left to update; the time events of Co-Simulation are handled inside doStep */
    if (inst->type == FMU_MODEL_EXCHANGE) inst_update_discrete_states(inst, &update);
    *discreteStatesNeedUpdate = fmi3False;
    *terminateSimulation = fmi3False;
    *nominalsOfContinuousStatesChanged = fmi3False;
    *valuesOfContinuousStatesChanged = fmi3False;
    *nextEventTimeDefined = update.next_event_defined ? fmi3True : fmi3False;
    *nextEventTime = update.next_event_defined ? update.next_event_time : 0.0;
    return fmi3OK;
}

/* ------------------------------------------------------ Model Exchange */

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance c) {
    ENTER(c, EnterContinuousTimeMode)
    inst->state = ST_CONTINUOUS;
    return fmi3OK;
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance c, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation) {
    ENTER(c, CompletedIntegratorStep)
    (void)noSetFMUStatePriorToCurrentPoint;
    NEED(enterEventMode, FN(CompletedIntegratorStep), "enterEventMode")
    NEED(terminateSimulation, FN(CompletedIntegratorStep), "terminateSimulation")
    *enterEventMode = fmi3False;
    *terminateSimulation = fmi3False;
    return fmi3OK;
}

fmi3Status fmi3SetTime(fmi3Instance c, fmi3Float64 time) {
    ENTER(c, SetTime)
    return (fmi3Status)inst_set_time(inst, FN(SetTime), time);
}

fmi3Status fmi3SetContinuousStates(fmi3Instance c, const fmi3Float64 continuousStates[], size_t nContinuousStates) {
    ENTER(c, SetContinuousStates)
    return (fmi3Status)inst_set_states(inst, FN(SetContinuousStates), continuousStates, nContinuousStates);
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance c, fmi3Float64 derivatives[], size_t nContinuousStates) {
    ENTER(c, GetContinuousStateDerivatives)
    return (fmi3Status)inst_get_derivatives(inst, FN(GetContinuousStateDerivatives), derivatives, nContinuousStates);
}

fmi3Status fmi3GetEventIndicators(fmi3Instance c, fmi3Float64 eventIndicators[], size_t nEventIndicators) {
    ENTER(c, GetEventIndicators)
    return (fmi3Status)inst_get_event_indicators(inst, FN(GetEventIndicators), eventIndicators, nEventIndicators);
}

fmi3Status fmi3GetContinuousStates(fmi3Instance c, fmi3Float64 continuousStates[], size_t nContinuousStates) {
    ENTER(c, GetContinuousStates)
    return (fmi3Status)inst_get_states(inst, FN(GetContinuousStates), continuousStates, nContinuousStates);
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance c, fmi3Float64 nominals[], size_t nContinuousStates) {
    ENTER(c, GetNominalsOfContinuousStates)
    return (fmi3Status)inst_get_nominals(inst, FN(GetNominalsOfContinuousStates), nominals, nContinuousStates);
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance c, size_t *nEventIndicators) {
    ENTER(c, GetNumberOfEventIndicators)
    NEED(nEventIndicators, FN(GetNumberOfEventIndicators), "nEventIndicators")
    *nEventIndicators = N_EVENT_INDICATORS;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance c, size_t *nContinuousStates) {
    ENTER(c, GetNumberOfContinuousStates)
    NEED(nContinuousStates, FN(GetNumberOfContinuousStates), "nContinuousStates")
    *nContinuousStates = N_STATES;
    return fmi3OK;
}

/* ------------------------------------------------------ Co-Simulation */

fmi3Status fmi3EnterStepMode(fmi3Instance c) {
    ENTER(c, EnterStepMode)
    inst->state = ST_STEP_COMPLETE;
    return fmi3OK;
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                    const fmi3Int32 orders[], fmi3Float64 values[], size_t nValues) {
    ENTER(c, GetOutputDerivatives)
    const char *fn = FN(GetOutputDerivatives);
    if (nvr == 0) return fmi3OK;
    if (nValues != nvr)
        return (fmi3Status)inst_refuse(inst, fn, "nValues = %zu, the value references hold %zu values (scalar outputs only)",
                                       nValues, nvr);
    NEED(orders, fn, "orders")
    int *order = malloc(nvr * sizeof *order);
    if (!order) return (fmi3Status)inst_refuse(inst, fn, "out of memory");
    for (size_t i = 0; i < nvr; i++) order[i] = orders[i];
    const FmuStatus status = inst_get_output_derivatives(inst, fn, vr, nvr, order, values);
    free(order);
    return (fmi3Status)status;
}

fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 currentCommunicationPoint, fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean *eventHandlingNeeded,
                      fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    ENTER(c, DoStep)
    const char *fn = FN(DoStep);
    (void)noSetFMUStatePriorToCurrentPoint;
    NEED(eventHandlingNeeded, fn, "eventHandlingNeeded") NEED(terminateSimulation, fn, "terminateSimulation")
    NEED(earlyReturn, fn, "earlyReturn") NEED(lastSuccessfulTime, fn, "lastSuccessfulTime")
    /* with event mode and early return the step ends at the first event inside it (a contact
     * change or a stiffness switch), which the importer handles in Event Mode; otherwise the
     * FMU handles every event inside the step itself, as fmi2DoStep does */
    const int stop_at_event = inst->event_mode_used && inst->early_return_allowed;
    int event = 0;
    const FmuStatus status =
        inst_do_step(inst, fn, currentCommunicationPoint, communicationStepSize, stop_at_event, &event);
    const double now = model_get_time(&inst->m);
    *eventHandlingNeeded = event ? fmi3True : fmi3False;
    *terminateSimulation = status == FMU_DISCARD ? fmi3True : fmi3False;
    *earlyReturn = event == MODEL_EVENT_EARLY ? fmi3True : fmi3False;
    *lastSuccessfulTime = now;
    return (fmi3Status)status;
}
