/* The FMI 2.0 adapter (Model Exchange and Co-Simulation): every fmi2 entry
 * point checks its row of the FMI 2.0 state table, checks its pointer
 * arguments and hands the call to the version-neutral instance (instance.h),
 * which holds all the logic the FMI 3.0 adapter (fmi3Functions.c) shares. */

#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "instance.h"

/* The instance with the importer's callbacks after it. */
typedef struct {
    Instance core;
    fmi2CallbackFunctions cb;
} Fmi2Instance;

static void fmi2_logger(const Instance *c, FmuStatus status, const char *category, const char *message) {
    const Fmi2Instance *f = (const Fmi2Instance *)c;
    if (f->cb.logger) f->cb.logger(f->cb.componentEnvironment, c->name, (fmi2Status)status, category, "%s", message);
}

/* The FMI 2.0 state table (FMI 2.0.4, sections 3.2.3 and 4.2.4, as the
 * Reference-FMUs' masks): for every entry point the modes in which it may be
 * called and the interfaces it belongs to. Every entry point checks its row in
 * ENTER, so a call in a mode the standard does not allow is refused with a
 * message, never executed. Deliberate extensions beyond the standard's rows,
 * each harmless: the getters in Instantiated (start values read back),
 * fmi2SetTime in Instantiated and fmi2SetContinuousStates in Event Mode. */
#define ST_AFTER_INIT (ST_EVENT | ST_CONTINUOUS | ST_STEP_COMPLETE | ST_STEP_FAILED | ST_TERMINATED)
#define ST_LIVE (ST_INSTANTIATED | ST_INIT | ST_AFTER_INIT | ST_ERROR)
#define ST_GET (ST_INSTANTIATED | ST_INIT | ST_AFTER_INIT | ST_ERROR)
#define ST_SET (ST_INSTANTIATED | ST_INIT | ST_EVENT | ST_CONTINUOUS | ST_STEP_COMPLETE)
#define ST_STATUS (ST_STEP_COMPLETE | ST_STEP_FAILED | ST_TERMINATED)

#define FMI2_CALLS(X)                                                                                   \
    X(SetDebugLogging, ST_LIVE, FOR_BOTH)                                                               \
    X(SetupExperiment, ST_INSTANTIATED, FOR_BOTH)                                                       \
    X(EnterInitializationMode, ST_INSTANTIATED, FOR_BOTH)                                               \
    X(ExitInitializationMode, ST_INIT, FOR_BOTH)                                                        \
    X(Terminate, ST_EVENT | ST_CONTINUOUS | ST_STEP_COMPLETE | ST_STEP_FAILED, FOR_BOTH)                \
    X(Reset, ST_LIVE, FOR_BOTH)                                                                         \
    X(GetReal, ST_GET, FOR_BOTH) X(GetInteger, ST_GET, FOR_BOTH)                                        \
    X(GetBoolean, ST_GET, FOR_BOTH) X(GetString, ST_GET, FOR_BOTH)                                      \
    X(SetReal, ST_SET, FOR_BOTH) X(SetInteger, ST_SET, FOR_BOTH)                                        \
    X(SetBoolean, ST_SET, FOR_BOTH) X(SetString, ST_SET, FOR_BOTH)                                      \
    X(GetFMUstate, ST_LIVE, FOR_BOTH) X(SetFMUstate, ST_LIVE, FOR_BOTH)                                 \
    X(FreeFMUstate, ST_LIVE, FOR_BOTH) X(SerializedFMUstateSize, ST_LIVE, FOR_BOTH)                     \
    X(SerializeFMUstate, ST_LIVE, FOR_BOTH) X(DeSerializeFMUstate, ST_LIVE, FOR_BOTH)                   \
    X(GetDirectionalDerivative, ST_INIT | ST_AFTER_INIT | ST_ERROR, FOR_BOTH)                           \
    X(EnterEventMode, ST_EVENT | ST_CONTINUOUS, FOR_ME)                                                 \
    X(NewDiscreteStates, ST_EVENT, FOR_ME)                                                              \
    X(EnterContinuousTimeMode, ST_EVENT, FOR_ME)                                                        \
    X(CompletedIntegratorStep, ST_CONTINUOUS, FOR_ME)                                                   \
    X(SetTime, ST_INSTANTIATED | ST_EVENT | ST_CONTINUOUS, FOR_ME)                                      \
    X(SetContinuousStates, ST_EVENT | ST_CONTINUOUS, FOR_ME)                                            \
    X(GetDerivatives, ST_EVENT | ST_CONTINUOUS | ST_TERMINATED | ST_ERROR, FOR_ME)                      \
    X(GetEventIndicators, ST_INIT | ST_EVENT | ST_CONTINUOUS | ST_TERMINATED | ST_ERROR, FOR_ME)        \
    X(GetContinuousStates, ST_INIT | ST_EVENT | ST_CONTINUOUS | ST_TERMINATED | ST_ERROR, FOR_ME)       \
    X(GetNominalsOfContinuousStates, ST_INSTANTIATED | ST_EVENT | ST_CONTINUOUS | ST_TERMINATED | ST_ERROR, \
      FOR_ME)                                                                                           \
    X(SetRealInputDerivatives, ST_INSTANTIATED | ST_INIT | ST_STEP_COMPLETE, FOR_CS)                    \
    X(GetRealOutputDerivatives, ST_STEP_COMPLETE | ST_STEP_FAILED | ST_TERMINATED, FOR_CS)              \
    X(DoStep, ST_STEP_COMPLETE, FOR_CS)                                                                 \
    X(CancelStep, ST_STEP_COMPLETE, FOR_CS)                                                             \
    X(GetStatus, ST_STATUS, FOR_CS) X(GetRealStatus, ST_STATUS, FOR_CS)                                 \
    X(GetIntegerStatus, ST_STATUS, FOR_CS) X(GetBooleanStatus, ST_STATUS, FOR_CS)                       \
    X(GetStringStatus, ST_STATUS, FOR_CS)

#define CALL_ID(name, allowed, interfaces) CALL_##name,
typedef enum { FMI2_CALLS(CALL_ID) N_CALLS } CallId;
#undef CALL_ID

#define CALL_RULE(name, allowed_, interfaces_) [CALL_##name] = {"fmi2" #name, (allowed_), (interfaces_)},
static const CallRule CALL_RULES[N_CALLS] = {FMI2_CALLS(CALL_RULE)};
#undef CALL_RULE

#define ENTER(c, call) INST_ENTER(c, &CALL_RULES[CALL_##call], fmi2Status)
#define FN(call) (CALL_RULES[CALL_##call].name)
#define NEED(ptr, fn, what) INST_NEED(ptr, fmi2Status, fn, what)

/* ----------------------------------------------------- common functions */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    ENTER(c, SetDebugLogging)
    if (nCategories > 0) NEED(categories, "fmi2SetDebugLogging", "categories")
    inst->logging = loggingOn ? 1 : 0;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    (void)fmuResourceLocation, (void)visible;
    if (!functions || !functions->logger) return NULL;
    Fmi2Instance proto = {.core = {.logger = fmi2_logger,
                                   .step_rule = &CALL_RULES[CALL_DoStep],
                                   .name = (char *)(instanceName ? instanceName : "?"),
                                   .type = fmuType == fmi2CoSimulation ? FMU_CO_SIMULATION : FMU_MODEL_EXCHANGE,
                                   .fmi_version = 2,
                                   .logging = loggingOn ? 1 : 0},
                          .cb = *functions};
    if (!instanceName || !*instanceName) {
        inst_refuse(&proto.core, "fmi2Instantiate", "instanceName must be a non-empty string");
        return NULL;
    }
    if (!fmuGUID || strcmp(fmuGUID, MODEL_GUID) != 0) {
        inst_refuse(&proto.core, "fmi2Instantiate", "GUID %s does not match the FMU's %s", fmuGUID ? fmuGUID : "(null)",
                    MODEL_GUID);
        return NULL;
    }
    if (fmuType != fmi2ModelExchange && fmuType != fmi2CoSimulation) {
        inst_refuse(&proto.core, "fmi2Instantiate", "fmuType %d is neither ModelExchange (0) nor CoSimulation (1)",
                    (int)fmuType);
        return NULL;
    }
    return inst_create(sizeof(Fmi2Instance), &proto.core, "fmi2Instantiate");
}

void fmi2FreeInstance(fmi2Component c) { inst_free((Instance *)c); }

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    ENTER(c, SetupExperiment)
    (void)stopTime, (void)stopTimeDefined;
    return (fmi2Status)inst_setup(inst, FN(SetupExperiment), toleranceDefined, tolerance, startTime);
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    ENTER(c, EnterInitializationMode)
    return (fmi2Status)inst_enter_initialization(inst);
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    ENTER(c, ExitInitializationMode)
    return (fmi2Status)inst_exit_initialization(inst, FN(ExitInitializationMode));
}

fmi2Status fmi2Terminate(fmi2Component c) {
    ENTER(c, Terminate)
    return (fmi2Status)inst_terminate(inst);
}

fmi2Status fmi2Reset(fmi2Component c) {
    ENTER(c, Reset)
    return (fmi2Status)inst_reset(inst);
}

/* ------------------------------------------------------- get and set */

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    ENTER(c, GetReal)
    if (nvr == 0) return fmi2OK;
    NEED(vr, "fmi2GetReal", "vr") NEED(value, "fmi2GetReal", "value")
    FmuStatus status = FMU_OK;
    for (size_t i = 0; i < nvr; i++) {
        const FmuStatus s = inst_get_real(inst, "fmi2GetReal", vr[i], &value[i]);
        if (s == FMU_ERROR) return fmi2Error;
        if (s > status) status = s;
    }
    return (fmi2Status)status;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    ENTER(c, GetInteger)
    if (nvr == 0) return fmi2OK;
    NEED(vr, "fmi2GetInteger", "vr") NEED(value, "fmi2GetInteger", "value")
    for (size_t i = 0; i < nvr; i++)
        if (inst_get_integer(inst, "fmi2GetInteger", vr[i], &value[i]) != FMU_OK) return fmi2Error;
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    ENTER(c, GetBoolean)
    (void)vr, (void)value;
    return nvr == 0 ? fmi2OK : (fmi2Status)inst_refuse(inst, "fmi2GetBoolean", "the model has no Boolean variables");
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    ENTER(c, GetString)
    (void)vr, (void)value;
    return nvr == 0 ? fmi2OK : (fmi2Status)inst_refuse(inst, "fmi2GetString", "the model has no String variables");
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    ENTER(c, SetReal)
    if (nvr == 0) return fmi2OK;
    NEED(vr, "fmi2SetReal", "vr") NEED(value, "fmi2SetReal", "value")
    return (fmi2Status)inst_set_values(inst, "fmi2SetReal", VAR_REAL, vr, nvr, value, NULL);
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    ENTER(c, SetInteger)
    if (nvr == 0) return fmi2OK;
    NEED(vr, "fmi2SetInteger", "vr") NEED(value, "fmi2SetInteger", "value")
    return (fmi2Status)inst_set_values(inst, "fmi2SetInteger", VAR_INTEGER, vr, nvr, NULL, value);
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    ENTER(c, SetBoolean)
    (void)vr, (void)value;
    return nvr == 0 ? fmi2OK : (fmi2Status)inst_refuse(inst, "fmi2SetBoolean", "the model has no Boolean variables");
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    ENTER(c, SetString)
    (void)vr, (void)value;
    return nvr == 0 ? fmi2OK : (fmi2Status)inst_refuse(inst, "fmi2SetString", "the model has no String variables");
}

/* ---------------------------------------------------------- FMU states */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    ENTER(c, GetFMUstate)
    return (fmi2Status)inst_get_state(inst, "fmi2GetFMUstate", FMUstate);
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    ENTER(c, SetFMUstate)
    return (fmi2Status)inst_set_state(inst, "fmi2SetFMUstate", FMUstate);
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    ENTER(c, FreeFMUstate)
    return (fmi2Status)inst_free_state(inst, "fmi2FreeFMUstate", FMUstate);
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    ENTER(c, SerializedFMUstateSize)
    return (fmi2Status)inst_serialized_size(inst, "fmi2SerializedFMUstateSize", FMUstate, size);
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size) {
    ENTER(c, SerializeFMUstate)
    return (fmi2Status)inst_serialize(inst, "fmi2SerializeFMUstate", FMUstate, (unsigned char *)serializedState, size);
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    ENTER(c, DeSerializeFMUstate)
    return (fmi2Status)inst_deserialize(inst, "fmi2DeSerializeFMUstate", (const unsigned char *)serializedState, size,
                                        FMUstate);
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    ENTER(c, GetDirectionalDerivative)
    if (nUnknown == 0) return fmi2OK;
    NEED(vUnknown_ref, "fmi2GetDirectionalDerivative", "vUnknown_ref")
    NEED(dvUnknown, "fmi2GetDirectionalDerivative", "dvUnknown")
    if (nKnown > 0) {
        NEED(vKnown_ref, "fmi2GetDirectionalDerivative", "vKnown_ref")
        NEED(dvKnown, "fmi2GetDirectionalDerivative", "dvKnown")
    }
    return (fmi2Status)inst_directional(inst, "fmi2GetDirectionalDerivative", vUnknown_ref, nUnknown, vKnown_ref,
                                        nKnown, dvKnown, dvUnknown);
}

/* ------------------------------------------------------ Model Exchange */

fmi2Status fmi2EnterEventMode(fmi2Component c) {
    ENTER(c, EnterEventMode)
    inst->state = ST_EVENT;
    return fmi2OK;
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    ENTER(c, NewDiscreteStates)
    NEED(info, "fmi2NewDiscreteStates", "fmi2eventInfo")
    EventUpdate update;
    inst_update_discrete_states(inst, &update);
    info->newDiscreteStatesNeeded = fmi2False;
    info->terminateSimulation = fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = fmi2False;
    info->nextEventTimeDefined = update.next_event_defined ? fmi2True : fmi2False;
    info->nextEventTime = update.next_event_time;
    return fmi2OK;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
    ENTER(c, EnterContinuousTimeMode)
    inst->state = ST_CONTINUOUS;
    return fmi2OK;
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation) {
    ENTER(c, CompletedIntegratorStep)
    (void)noSetFMUStatePriorToCurrentPoint;
    NEED(enterEventMode, "fmi2CompletedIntegratorStep", "enterEventMode")
    NEED(terminateSimulation, "fmi2CompletedIntegratorStep", "terminateSimulation")
    *enterEventMode = fmi2False;
    *terminateSimulation = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
    ENTER(c, SetTime)
    return (fmi2Status)inst_set_time(inst, "fmi2SetTime", time);
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
    ENTER(c, SetContinuousStates)
    return (fmi2Status)inst_set_states(inst, "fmi2SetContinuousStates", x, nx);
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx) {
    ENTER(c, GetDerivatives)
    return (fmi2Status)inst_get_derivatives(inst, "fmi2GetDerivatives", derivatives, nx);
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[], size_t ni) {
    ENTER(c, GetEventIndicators)
    return (fmi2Status)inst_get_event_indicators(inst, "fmi2GetEventIndicators", eventIndicators, ni);
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    ENTER(c, GetContinuousStates)
    return (fmi2Status)inst_get_states(inst, "fmi2GetContinuousStates", x, nx);
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx) {
    ENTER(c, GetNominalsOfContinuousStates)
    return (fmi2Status)inst_get_nominals(inst, "fmi2GetNominalsOfContinuousStates", x_nominal, nx);
}

/* ------------------------------------------------------ Co-Simulation */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    ENTER(c, SetRealInputDerivatives)
    return (fmi2Status)inst_set_input_derivatives(inst, "fmi2SetRealInputDerivatives", vr, nvr, order, value);
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    ENTER(c, GetRealOutputDerivatives)
    return (fmi2Status)inst_get_output_derivatives(inst, "fmi2GetRealOutputDerivatives", vr, nvr, order, value);
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    ENTER(c, DoStep)
    (void)noSetFMUStatePriorToCurrentPoint;
    int event = 0;
    return (fmi2Status)inst_do_step(inst, "fmi2DoStep", currentCommunicationPoint, communicationStepSize, 0, &event);
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    ENTER(c, CancelStep)
    return (fmi2Status)inst_refuse(inst, "fmi2CancelStep", "doStep never runs asynchronously, there is nothing to cancel");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    ENTER(c, GetStatus)
    (void)s, (void)value;
    return (fmi2Status)inst_refuse(inst, "fmi2GetStatus",
                                   "status is only defined for asynchronous steps, which this FMU does not take");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    ENTER(c, GetRealStatus)
    NEED(value, "fmi2GetRealStatus", "value")
    if (s != fmi2LastSuccessfulTime)
        return (fmi2Status)inst_refuse(inst, "fmi2GetRealStatus", "only fmi2LastSuccessfulTime is provided");
    *value = model_get_time(&inst->m);
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    ENTER(c, GetIntegerStatus)
    (void)s, (void)value;
    return (fmi2Status)inst_refuse(inst, "fmi2GetIntegerStatus", "no Integer status is provided");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    ENTER(c, GetBooleanStatus)
    NEED(value, "fmi2GetBooleanStatus", "value")
    if (s != fmi2Terminated) return (fmi2Status)inst_refuse(inst, "fmi2GetBooleanStatus", "only fmi2Terminated is provided");
    /* only a step that left the state range (fmi2Discard) ends the simulation */
    *value = inst->state == ST_STEP_FAILED ? fmi2True : fmi2False;
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    ENTER(c, GetStringStatus)
    (void)s, (void)value;
    return (fmi2Status)inst_refuse(inst, "fmi2GetStringStatus", "no String status is provided");
}
