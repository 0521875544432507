/* The fingerprint of an FMU's answers (digest.h). */
#include "digest.h"

#include <string.h>

#include "fnv.h"

static Fmi2Api fmu; /* the FMU's own functions, behind the wrappers */
static _Thread_local uint64_t hash = FNV_OFFSET_BASIS;

static void fold(const void *data, size_t n) { hash = fnv_fold(hash, data, n); }

static fmi2Status folded(fmi2Status s) {
    const int code = (int)s;
    fold(&code, sizeof code);
    return s;
}

uint64_t digest_take(void) {
    const uint64_t h = hash;
    hash = FNV_OFFSET_BASIS;
    return h;
}

/* what a getter returned, only when it says it returned something */
#define FOLD_IF_OK(s, data, n)                                                                       \
    do {                                                                                             \
        if ((s) <= fmi2Warning && (data)) fold((data), (n));                                         \
    } while (0)

static fmi2Status get_real(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    const fmi2Status s = folded(fmu.GetReal(c, vr, n, v));
    FOLD_IF_OK(s, v, n * sizeof *v);
    return s;
}

static fmi2Status get_integer(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    const fmi2Status s = folded(fmu.GetInteger(c, vr, n, v));
    FOLD_IF_OK(s, v, n * sizeof *v);
    return s;
}

static fmi2Status get_boolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
    const fmi2Status s = folded(fmu.GetBoolean(c, vr, n, v));
    FOLD_IF_OK(s, v, n * sizeof *v);
    return s;
}

static fmi2Status get_continuous_states(fmi2Component c, fmi2Real x[], size_t n) {
    const fmi2Status s = folded(fmu.GetContinuousStates(c, x, n));
    FOLD_IF_OK(s, x, n * sizeof *x);
    return s;
}

static fmi2Status get_derivatives(fmi2Component c, fmi2Real dx[], size_t n) {
    const fmi2Status s = folded(fmu.GetDerivatives(c, dx, n));
    FOLD_IF_OK(s, dx, n * sizeof *dx);
    return s;
}

static fmi2Status get_event_indicators(fmi2Component c, fmi2Real z[], size_t n) {
    const fmi2Status s = folded(fmu.GetEventIndicators(c, z, n));
    FOLD_IF_OK(s, z, n * sizeof *z);
    return s;
}

static fmi2Status get_nominals(fmi2Component c, fmi2Real x[], size_t n) {
    const fmi2Status s = folded(fmu.GetNominalsOfContinuousStates(c, x, n));
    FOLD_IF_OK(s, x, n * sizeof *x);
    return s;
}

static fmi2Status get_directional_derivative(fmi2Component c, const fmi2ValueReference unknown[], size_t n_unknown,
                                             const fmi2ValueReference known[], size_t n_known, const fmi2Real dv_known[],
                                             fmi2Real dv_unknown[]) {
    const fmi2Status s = folded(fmu.GetDirectionalDerivative(c, unknown, n_unknown, known, n_known, dv_known, dv_unknown));
    FOLD_IF_OK(s, dv_unknown, n_unknown * sizeof *dv_unknown);
    return s;
}

static fmi2Status get_real_output_derivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                              const fmi2Integer order[], fmi2Real v[]) {
    const fmi2Status s = folded(fmu.GetRealOutputDerivatives(c, vr, n, order, v));
    FOLD_IF_OK(s, v, n * sizeof *v);
    return s;
}

static fmi2Status serialize(fmi2Component c, fmi2FMUstate st, fmi2Byte bytes[], size_t n) {
    const fmi2Status s = folded(fmu.SerializeFMUstate(c, st, bytes, n));
    FOLD_IF_OK(s, bytes, n);
    return s;
}

static fmi2Status serialized_size(fmi2Component c, fmi2FMUstate st, size_t *n) {
    const fmi2Status s = folded(fmu.SerializedFMUstateSize(c, st, n));
    if (s <= fmi2Warning && n) fold(&(uint64_t){*n}, sizeof(uint64_t));
    return s;
}

static fmi2Status get_real_status(fmi2Component c, const fmi2StatusKind kind, fmi2Real *v) {
    const fmi2Status s = folded(fmu.GetRealStatus(c, kind, v));
    FOLD_IF_OK(s, v, sizeof *v);
    return s;
}

static fmi2Status new_discrete_states(fmi2Component c, fmi2EventInfo *info) {
    const fmi2Status s = folded(fmu.NewDiscreteStates(c, info));
    if (s <= fmi2Warning && info) {
        const int flags[] = {info->newDiscreteStatesNeeded, info->terminateSimulation, info->nominalsOfContinuousStatesChanged,
                             info->valuesOfContinuousStatesChanged, info->nextEventTimeDefined};
        fold(flags, sizeof flags);
        if (info->nextEventTimeDefined) fold(&info->nextEventTime, sizeof info->nextEventTime);
    }
    return s;
}

static fmi2Status do_step(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior) {
    return folded(fmu.DoStep(c, t, h, no_prior));
}

static fmi2Status completed_integrator_step(fmi2Component c, fmi2Boolean no_set_prior, fmi2Boolean *enter_event,
                                            fmi2Boolean *terminate) {
    const fmi2Status s = folded(fmu.CompletedIntegratorStep(c, no_set_prior, enter_event, terminate));
    if (s <= fmi2Warning && enter_event && terminate) fold(&(int[]){*enter_event, *terminate}, 2 * sizeof(int));
    return s;
}

void digest_install(Fmi2Api *api) {
    fmu = *api;
#define WRAP(member, wrapper)                                                                        \
    if (api->member) api->member = wrapper;
    WRAP(GetReal, get_real)
    WRAP(GetInteger, get_integer)
    WRAP(GetBoolean, get_boolean)
    WRAP(GetContinuousStates, get_continuous_states)
    WRAP(GetDerivatives, get_derivatives)
    WRAP(GetEventIndicators, get_event_indicators)
    WRAP(GetNominalsOfContinuousStates, get_nominals)
    WRAP(GetDirectionalDerivative, get_directional_derivative)
    WRAP(GetRealOutputDerivatives, get_real_output_derivatives)
    WRAP(SerializeFMUstate, serialize)
    WRAP(SerializedFMUstateSize, serialized_size)
    WRAP(GetRealStatus, get_real_status)
    WRAP(NewDiscreteStates, new_discrete_states)
    WRAP(DoStep, do_step)
    WRAP(CompletedIntegratorStep, completed_integrator_step)
#undef WRAP
}
