/* Cases every FMU gets: they read what they need from the variable list. */
#include <float.h>
#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "me_loop.h"
#include "platform.h"
#include "models.h"
#include "profile.h"
#include "trust.h"

typedef struct {
    fmi2Type type;
    const Variant *variant;
    const Var *var;
    double value;
} Arg;

static const Variant DEFAULT_VARIANT = {"default", {{0}}, 0};

static const char *type_label(fmi2Type t) { return t == fmi2ModelExchange ? "ME" : "CS"; }

static Arg *new_arg(fmi2Type type, const Variant *variant, const Var *var, double value) {
    Arg *a = calloc(1, sizeof *a);
    if (!a) exit(2);
    *a = (Arg){type, variant ? variant : &DEFAULT_VARIANT, var, value};
    return a;
}

void free_instance(fmi2Component c) {
    if (c) IMP.api.FreeInstance(c);
}

double get_real_named(fmi2Component c, const char *name) {
    const Var *v = vars_find(&IMP.vars, name);
    double x = NAN;
    if (!v || CALL("fmi2GetReal", IMP.api.GetReal(c, &v->vr, 1, &x)) > fmi2Warning) return NAN;
    return x;
}

int get_integer_named(fmi2Component c, const char *name) {
    const Var *v = vars_find(&IMP.vars, name);
    fmi2Integer x = INT_MIN;
    if (!v || CALL("fmi2GetInteger", IMP.api.GetInteger(c, &v->vr, 1, &x)) > fmi2Warning) return INT_MIN;
    return x;
}

static fmi2Component start_variant(fmi2Type type, const Variant *v) {
    fmi2Component c = start_instance(type, 0.0, v->settings, v->n_settings);
    if (!c) violation(V_WRONG, "a %s instance with the %s settings could not be started", type_label(type), v->label);
    return c;
}

fmi2Component cs_run(const Setting *settings, int n_settings, double h, int n, fmi2Status *last) {
    fmi2Component c = start_instance(fmi2CoSimulation, 0.0, settings, n_settings);
    *last = fmi2Error;
    if (!c) return NULL;
    double t = 0.0;
    *last = fmi2OK;
    for (int i = 0; i < n && *last <= fmi2Warning; i++, t += h) *last = checked_do_step(c, t, h);
    return c;
}

/* Steps a running CS instance n times; returns the time reached. */
static double cs_steps(fmi2Component c, double t, double h, int n, int must_work) {
    for (int i = 0; i < n; i++) {
        const fmi2Status s = checked_do_step(c, t, h);
        if (s > fmi2Warning) {
            if (must_work) violation(V_WRONG, "doStep(%g, %g) with default parameters was refused", t, h);
            return NAN;
        }
        get_time(c, &t);
    }
    return t;
}

static int variant_sets(const Variant *v, const char *name) {
    for (int i = 0; i < v->n_settings; i++)
        if (!strcmp(v->settings[i].name, name)) return 1;
    return 0;
}

/* Parameters and exact start values read back as their start. */
static void check_start_values(fmi2Component c, const Variant *v, const char *when) {
    for (int i = 0; i < IMP.vars.n; i++) {
        const Var *x = &IMP.vars.v[i];
        if (!x->has_start || strcmp(x->causality, "parameter") || (v && variant_sets(v, x->name))) continue;
        if (x->type == 'R') {
            const double got = get_real_named(c, x->name);
            if (got != x->start)
                violation(V_WRONG, "%s: %s = %.17g, its start value is %.17g", when, x->name, got, x->start);
        } else if (x->type == 'I' || x->type == 'E') {
            const int got = get_integer_named(c, x->name);
            if (got != (int)x->start) violation(V_WRONG, "%s: %s = %d, its start value is %g", when, x->name, got, x->start);
        }
    }
}

/* ------------------------------------------------------------ basics */

static void case_null_instance(const void *arg) {
    (void)arg;
    fmi2ValueReference vr = 0;
    double r = 0.0;
    fmi2Integer i = 0;
    fmi2Boolean b = 0, b2 = 0;
    fmi2String s = NULL;
    fmi2FMUstate st = NULL;
    size_t n = 0;
    fmi2Byte byte = 0;
    fmi2EventInfo info;
    fmi2Status status;
    const Fmi2Api *f = &IMP.api;
    /* without an instance there is no logger to tell: fmi2Error alone is right */
#define NULL_CALL(name, call)                                                                        \
    if (f->name) {                                                                                   \
        status = f->call;                                                                            \
        if (status < fmi2Error) violation(V_WRONG, "fmi2" #name "(NULL, ...) returned %s", status_name(status)); \
    }
    NULL_CALL(SetDebugLogging, SetDebugLogging(NULL, fmi2True, 0, NULL))
    NULL_CALL(SetupExperiment, SetupExperiment(NULL, fmi2False, 0, 0, fmi2False, 0))
    NULL_CALL(EnterInitializationMode, EnterInitializationMode(NULL))
    NULL_CALL(ExitInitializationMode, ExitInitializationMode(NULL))
    NULL_CALL(Terminate, Terminate(NULL))
    NULL_CALL(Reset, Reset(NULL))
    NULL_CALL(GetReal, GetReal(NULL, &vr, 1, &r))
    NULL_CALL(GetInteger, GetInteger(NULL, &vr, 1, &i))
    NULL_CALL(GetBoolean, GetBoolean(NULL, &vr, 1, &b))
    NULL_CALL(GetString, GetString(NULL, &vr, 1, &s))
    NULL_CALL(SetReal, SetReal(NULL, &vr, 1, &r))
    NULL_CALL(SetInteger, SetInteger(NULL, &vr, 1, &i))
    NULL_CALL(SetBoolean, SetBoolean(NULL, &vr, 1, &b))
    NULL_CALL(SetString, SetString(NULL, &vr, 1, &s))
    NULL_CALL(GetFMUstate, GetFMUstate(NULL, &st))
    NULL_CALL(SetFMUstate, SetFMUstate(NULL, st))
    NULL_CALL(FreeFMUstate, FreeFMUstate(NULL, &st))
    NULL_CALL(SerializedFMUstateSize, SerializedFMUstateSize(NULL, st, &n))
    NULL_CALL(SerializeFMUstate, SerializeFMUstate(NULL, st, &byte, 1))
    NULL_CALL(DeSerializeFMUstate, DeSerializeFMUstate(NULL, &byte, 1, &st))
    NULL_CALL(GetDirectionalDerivative, GetDirectionalDerivative(NULL, &vr, 1, &vr, 1, &r, &r))
    NULL_CALL(EnterEventMode, EnterEventMode(NULL))
    NULL_CALL(NewDiscreteStates, NewDiscreteStates(NULL, &info))
    NULL_CALL(EnterContinuousTimeMode, EnterContinuousTimeMode(NULL))
    NULL_CALL(CompletedIntegratorStep, CompletedIntegratorStep(NULL, fmi2True, &b, &b2))
    NULL_CALL(SetTime, SetTime(NULL, 0.0))
    NULL_CALL(SetContinuousStates, SetContinuousStates(NULL, &r, 1))
    NULL_CALL(GetDerivatives, GetDerivatives(NULL, &r, 1))
    NULL_CALL(GetEventIndicators, GetEventIndicators(NULL, &r, 1))
    NULL_CALL(GetContinuousStates, GetContinuousStates(NULL, &r, 1))
    NULL_CALL(GetNominalsOfContinuousStates, GetNominalsOfContinuousStates(NULL, &r, 1))
    NULL_CALL(SetRealInputDerivatives, SetRealInputDerivatives(NULL, &vr, 1, &i, &r))
    NULL_CALL(GetRealOutputDerivatives, GetRealOutputDerivatives(NULL, &vr, 1, &i, &r))
    NULL_CALL(DoStep, DoStep(NULL, 0.0, 1.0, fmi2True))
    NULL_CALL(CancelStep, CancelStep(NULL))
    NULL_CALL(GetStatus, GetStatus(NULL, fmi2DoStepStatus, &status))
    NULL_CALL(GetRealStatus, GetRealStatus(NULL, fmi2LastSuccessfulTime, &r))
    NULL_CALL(GetIntegerStatus, GetIntegerStatus(NULL, fmi2DoStepStatus, &i))
    NULL_CALL(GetBooleanStatus, GetBooleanStatus(NULL, fmi2Terminated, &b))
    NULL_CALL(GetStringStatus, GetStringStatus(NULL, fmi2DoStepStatus, &s))
#undef NULL_CALL
    f->FreeInstance(NULL);
}

static void case_platform(const void *arg) {
    (void)arg;
    const char *p = IMP.api.GetTypesPlatform(), *v = IMP.api.GetVersion();
    if (!p || strcmp(p, "default")) violation(V_WRONG, "fmi2GetTypesPlatform returned '%s', not 'default'", p ? p : "(null)");
    if (!v || strcmp(v, "2.0")) violation(V_WRONG, "fmi2GetVersion returned '%s', not '2.0'", v ? v : "(null)");
}

static void refused_instantiate(const char *what, fmi2String name, fmi2Type type, fmi2String guid,
                                const fmi2CallbackFunctions *cb) {
    mark_log();
    fmi2Component c = IMP.api.Instantiate(name, type, guid, IMP.resource_uri, cb, fmi2False, fmi2False);
    if (c) {
        violation(V_WRONG, "fmi2Instantiate accepted %s", what);
        IMP.api.FreeInstance(c);
    } else if (cb && cb->logger && IMP.n_errors == 0) {
        violation(V_UNLOGGED, "fmi2Instantiate refused %s without logging why", what);
    }
}

static void case_instantiate_bad(const void *arg) {
    (void)arg;
    const fmi2Type good = IMP.vars.cs ? fmi2CoSimulation : fmi2ModelExchange;
    refused_instantiate("a NULL instance name", NULL, good, IMP.vars.guid, &CALLBACKS);
    refused_instantiate("an empty instance name", "", good, IMP.vars.guid, &CALLBACKS);
    refused_instantiate("a wrong GUID", "x", good, "{00000000-0000-0000-0000-000000000000}", &CALLBACKS);
    refused_instantiate("a NULL GUID", "x", good, NULL, &CALLBACKS);
    refused_instantiate("fmuType 7", "x", (fmi2Type)7, IMP.vars.guid, &CALLBACKS);
    refused_instantiate("fmuType -1", "x", (fmi2Type)-1, IMP.vars.guid, &CALLBACKS);
    if (!IMP.vars.me) refused_instantiate("ModelExchange, which it does not provide", "x", fmi2ModelExchange, IMP.vars.guid, &CALLBACKS);
    if (!IMP.vars.cs) refused_instantiate("CoSimulation, which it does not provide", "x", fmi2CoSimulation, IMP.vars.guid, &CALLBACKS);
    /* without callbacks or logger it may refuse (silently: it cannot log) or work; never crash */
    fmi2Component c = IMP.api.Instantiate("x", good, IMP.vars.guid, IMP.resource_uri, NULL, fmi2False, fmi2False);
    if (c) IMP.api.FreeInstance(c);
    fmi2CallbackFunctions no_logger = CALLBACKS;
    no_logger.logger = NULL;
    c = IMP.api.Instantiate("x", good, IMP.vars.guid, IMP.resource_uri, &no_logger, fmi2False, fmi2False);
    if (c) IMP.api.FreeInstance(c);
    /* a NULL resource location is legal */
    mark_log();
    c = IMP.api.Instantiate("x", good, IMP.vars.guid, NULL, &CALLBACKS, fmi2False, fmi2True);
    if (!c) violation(V_WRONG, "fmi2Instantiate refused a NULL fmuResourceLocation");
    free_instance(c);
}

/* ------------------------------------------------------------ lifecycles */

static void case_cs_lifecycle(const void *arg) {
    const Arg *a = arg;
    const double h = IMP.vars.step_size;
    fmi2Component c = start_variant(fmi2CoSimulation, a->variant);
    if (!c) return;
    check_start_values(c, a->variant, "after initialization");
    check_reals_finite(c, "fmi2ExitInitializationMode");
    const int steps = OPT.quick ? 3 : 10;
    double t = cs_steps(c, 0.0, h, steps, 1);
    double last = NAN;
    if (CALL("fmi2GetRealStatus", IMP.api.GetRealStatus(c, fmi2LastSuccessfulTime, &last)) <= fmi2Warning && last != t)
        violation(V_WRONG, "fmi2GetRealStatus(fmi2LastSuccessfulTime) = %.17g, the time is %.17g", last, t);
    Snapshot first, second;
    snapshot(c, &first);
    checked("fmi2Terminate", (mark_log(), IMP.api.Terminate(c)));
    check_reals_finite(c, "fmi2Terminate");
    if (CALL("fmi2Reset", IMP.api.Reset(c)) > fmi2Warning) violation(V_WRONG, "fmi2Reset after fmi2Terminate was refused");
    check_start_values(c, NULL, "after fmi2Reset");
    for (int i = 0; i < a->variant->n_settings; i++)
        apply_setting(c, a->variant->settings[i].name, a->variant->settings[i].value);
    CALL("fmi2SetupExperiment", IMP.api.SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
    CALL("fmi2EnterInitializationMode", IMP.api.EnterInitializationMode(c));
    if (CALL("fmi2ExitInitializationMode", IMP.api.ExitInitializationMode(c)) <= fmi2Warning) {
        cs_steps(c, 0.0, h, steps, 1);
        snapshot(c, &second);
        const int d = snapshot_diff(&first, &second);
        if (d >= 0)
            violation(V_WRONG, "the same run after fmi2Reset ends with a different %s", IMP.vars.v[d].name);
    }
    /* a second instance beside it, freed first: instances are independent */
    fmi2Component other = start_variant(fmi2CoSimulation, a->variant);
    cs_steps(other, 0.0, h, 2, 1);
    free_instance(other);
    check_reals_finite(c, "freeing another instance");
    free_instance(c);
}

/* Directional derivatives of the derivatives with respect to the states,
 * against central differences of fmi2GetDerivatives. */
static void check_directional_derivatives(fmi2Component c) {
    const int nx = IMP.vars.n_states;
    if (nx <= 0 || nx > 16 || !IMP.api.GetDirectionalDerivative) return;
    double x[16], d_plus[16], d_minus[16];
    if (CALL("fmi2GetContinuousStates", IMP.api.GetContinuousStates(c, x, (size_t)nx)) > fmi2Warning) return;
    fmi2ValueReference der_vr[16], state_vr[16];
    int k = 0;
    for (int i = 0; i < IMP.vars.n && k < nx; i++)
        if (IMP.vars.v[i].der_of >= 0) {
            der_vr[k] = IMP.vars.v[i].vr;
            state_vr[k] = (fmi2ValueReference)IMP.vars.v[i].der_of;
            k++;
        }
    if (k != nx) return;
    for (int j = 0; j < nx; j++) {
        double dv[16], seed = 1.0;
        const fmi2Status s = CALL("fmi2GetDirectionalDerivative",
                                  IMP.api.GetDirectionalDerivative(c, der_vr, (size_t)nx, &state_vr[j], 1, &seed, dv));
        if (s > fmi2Warning) continue;
        const double delta = 1e-6 * fmax(1.0, fabs(x[j]));
        double xp[16];
        memcpy(xp, x, sizeof xp);
        xp[j] = x[j] + delta;
        CALL("fmi2SetContinuousStates", IMP.api.SetContinuousStates(c, xp, (size_t)nx));
        CALL("fmi2GetDerivatives", IMP.api.GetDerivatives(c, d_plus, (size_t)nx));
        xp[j] = x[j] - delta;
        CALL("fmi2SetContinuousStates", IMP.api.SetContinuousStates(c, xp, (size_t)nx));
        CALL("fmi2GetDerivatives", IMP.api.GetDerivatives(c, d_minus, (size_t)nx));
        CALL("fmi2SetContinuousStates", IMP.api.SetContinuousStates(c, x, (size_t)nx));
        for (int i = 0; i < nx; i++) {
            const double fd = (d_plus[i] - d_minus[i]) / (2.0 * delta);
            if (!isfinite(dv[i]))
                violation(V_NONFINITE, "fmi2GetDirectionalDerivative returned %s with %g", status_name(s), dv[i]);
            else if (fabs(dv[i] - fd) > 1e-5 * fmax(1.0, fabs(fd)))
                violation(V_WRONG, "directional derivative of state derivative %d along state %d is %.10g, "
                                   "central differences give %.10g", i, j, dv[i], fd);
        }
    }
}

static void case_me_lifecycle(const void *arg) {
    (void)arg;
    const double h = IMP.vars.step_size;
    fmi2Component c = start_variant(fmi2ModelExchange, &DEFAULT_VARIANT);
    if (!c) return;
    check_start_values(c, NULL, "after initialization");
    if (me_run(c, 0.0, 2.0 * h, h / 200.0) > fmi2Warning)
        violation(V_WRONG, "a Model Exchange run with default parameters was refused");
    CALL("fmi2EnterEventMode", IMP.api.EnterEventMode(c));
    fmi2EventInfo info;
    me_event_iteration(c, 2.0 * h, &info);
    CALL("fmi2EnterContinuousTimeMode", IMP.api.EnterContinuousTimeMode(c));
    check_directional_derivatives(c);
    double nominal[64];
    const size_t nx = (size_t)IMP.vars.n_states;
    if (nx <= 64) {
        const fmi2Status s = CALL("fmi2GetNominalsOfContinuousStates", IMP.api.GetNominalsOfContinuousStates(c, nominal, nx));
        for (size_t i = 0; s <= fmi2Warning && i < nx; i++)
            if (!(isfinite(nominal[i]) && nominal[i] > 0.0))
                violation(V_WRONG, "nominal of state %zu is %g, must be finite and positive", i, nominal[i]);
    }
    CALL("fmi2Terminate", IMP.api.Terminate(c));
    if (CALL("fmi2Reset", IMP.api.Reset(c)) <= fmi2Warning) check_start_values(c, NULL, "after fmi2Reset");
    free_instance(c);
}

/* ------------------------------------------------------------ call order */

static fmi2Status dummy_status;

/* Calls every function that must be refused in the instance's current mode. */
static void must_refuse_in(fmi2Component c, fmi2Type type, const char *mode) {
    const Fmi2Api *f = &IMP.api;
    fmi2EventInfo info;
    fmi2Boolean e = 0, t = 0;
    double x[64] = {0};
    const size_t nx = (size_t)IMP.vars.n_states;
    char fn[160];
#define REFUSE(name, call)                                                                           \
    if (f->name) {                                                                                   \
        snprintf(fn, sizeof fn, "fmi2" #name " in %s (%s)", mode, type_label(type));                 \
        expect_refused(fn, CALL(fn, f->call));                                                       \
    }
    const int instantiated = !strcmp(mode, "Instantiated"), init = !strcmp(mode, "InitializationMode");
    const int terminated = !strcmp(mode, "Terminated"), running = !instantiated && !init && !terminated;
    if (instantiated) {
        REFUSE(ExitInitializationMode, ExitInitializationMode(c))
        REFUSE(Terminate, Terminate(c))
    }
    if (init) {
        REFUSE(EnterInitializationMode, EnterInitializationMode(c))
        REFUSE(SetupExperiment, SetupExperiment(c, fmi2False, 0, 0, fmi2False, 0))
        REFUSE(Terminate, Terminate(c))
    }
    if (running || terminated) {
        REFUSE(EnterInitializationMode, EnterInitializationMode(c))
        REFUSE(ExitInitializationMode, ExitInitializationMode(c))
        REFUSE(SetupExperiment, SetupExperiment(c, fmi2False, 0, 0, fmi2False, 0))
    }
    if (terminated) REFUSE(Terminate, Terminate(c))
    /* stepping only in a running Co-Simulation instance */
    if (type != fmi2CoSimulation || !running) REFUSE(DoStep, DoStep(c, 0.0, 1.0, fmi2True))
    /* Model Exchange mode changes only in a running Model Exchange instance */
    if (type != fmi2ModelExchange || !running) {
        REFUSE(EnterEventMode, EnterEventMode(c))
        REFUSE(NewDiscreteStates, NewDiscreteStates(c, &info))
        REFUSE(EnterContinuousTimeMode, EnterContinuousTimeMode(c))
        REFUSE(CompletedIntegratorStep, CompletedIntegratorStep(c, fmi2True, &e, &t))
        if (nx && nx <= 64) REFUSE(SetContinuousStates, SetContinuousStates(c, x, nx))
    }
    if (type == fmi2ModelExchange && !strcmp(mode, "ContinuousTimeMode")) {
        REFUSE(NewDiscreteStates, NewDiscreteStates(c, &info))
        REFUSE(EnterContinuousTimeMode, EnterContinuousTimeMode(c))
    }
    if (type == fmi2ModelExchange && !strcmp(mode, "EventMode"))
        REFUSE(CompletedIntegratorStep, CompletedIntegratorStep(c, fmi2True, &e, &t))
#undef REFUSE
    (void)dummy_status;
}

/* Calls everything that reads or round-trips without changing the mode, with
 * valid arguments, under the rule. */
static void call_harmless(fmi2Component c) {
    const Fmi2Api *f = &IMP.api;
    check_reals_finite(c, "a read");
    for (int i = 0; i < IMP.vars.n; i++) {
        const Var *v = &IMP.vars.v[i];
        if (v->type == 'I' || v->type == 'E') {
            fmi2Integer x;
            CALL("fmi2GetInteger", f->GetInteger(c, &v->vr, 1, &x));
        } else if (v->type == 'B') {
            fmi2Boolean x;
            CALL("fmi2GetBoolean", f->GetBoolean(c, &v->vr, 1, &x));
        } else if (v->type == 'S') {
            fmi2String x;
            CALL("fmi2GetString", f->GetString(c, &v->vr, 1, &x));
        }
    }
    CALL("fmi2GetReal", f->GetReal(c, NULL, 0, NULL));
    CALL("fmi2SetReal", f->SetReal(c, NULL, 0, NULL));
    CALL("fmi2SetDebugLogging", f->SetDebugLogging(c, fmi2True, 0, NULL));
    const char *cat = "logStatusError";
    CALL("fmi2SetDebugLogging", f->SetDebugLogging(c, fmi2False, 1, &cat));
    double r[64];
    const size_t nx = (size_t)IMP.vars.n_states, nz = (size_t)IMP.vars.n_events;
    if (nx <= 64 && nz <= 64) {
        fmi2Status s;
        if (f->GetDerivatives && (s = CALL("fmi2GetDerivatives", f->GetDerivatives(c, r, nx))) <= fmi2Warning)
            for (size_t i = 0; i < nx; i++)
                if (!isfinite(r[i])) violation(V_NONFINITE, "fmi2GetDerivatives returned %s with %g", status_name(s), r[i]);
        if (f->GetEventIndicators && (s = CALL("fmi2GetEventIndicators", f->GetEventIndicators(c, r, nz))) <= fmi2Warning)
            for (size_t i = 0; i < nz; i++)
                if (!isfinite(r[i])) violation(V_NONFINITE, "fmi2GetEventIndicators returned %s with %g", status_name(s), r[i]);
        if (f->GetContinuousStates && (s = CALL("fmi2GetContinuousStates", f->GetContinuousStates(c, r, nx))) <= fmi2Warning)
            for (size_t i = 0; i < nx; i++)
                if (!isfinite(r[i])) violation(V_NONFINITE, "fmi2GetContinuousStates returned %s with %g", status_name(s), r[i]);
        if (f->GetNominalsOfContinuousStates) CALL("fmi2GetNominals", f->GetNominalsOfContinuousStates(c, r, nx));
    }
    fmi2Status st;
    fmi2Integer iv;
    fmi2Boolean bv;
    fmi2String sv;
    double rv;
    if (f->GetStatus) CALL("fmi2GetStatus", f->GetStatus(c, fmi2DoStepStatus, &st));
    if (f->GetRealStatus) {
        const fmi2Status s = CALL("fmi2GetRealStatus", f->GetRealStatus(c, fmi2LastSuccessfulTime, &rv));
        if (s <= fmi2Warning && !isfinite(rv)) violation(V_NONFINITE, "fmi2GetRealStatus returned %s with %g", status_name(s), rv);
    }
    if (f->GetIntegerStatus) CALL("fmi2GetIntegerStatus", f->GetIntegerStatus(c, fmi2DoStepStatus, &iv));
    if (f->GetBooleanStatus) CALL("fmi2GetBooleanStatus", f->GetBooleanStatus(c, fmi2Terminated, &bv));
    if (f->GetStringStatus) CALL("fmi2GetStringStatus", f->GetStringStatus(c, fmi2PendingStatus, &sv));
    if (f->CancelStep) CALL("fmi2CancelStep", f->CancelStep(c));
    /* outputs have no input derivatives to set; output derivatives may be refused */
    for (int i = 0; i < IMP.vars.n; i++) {
        const Var *v = &IMP.vars.v[i];
        if (v->type != 'R') continue;
        const fmi2Integer order = 1;
        if (strcmp(v->causality, "input") && f->SetRealInputDerivatives)
            expect_refused("fmi2SetRealInputDerivatives on a variable that is no input",
                           CALL("fmi2SetRealInputDerivatives", f->SetRealInputDerivatives(c, &v->vr, 1, &order, &rv)));
        if (!strcmp(v->causality, "output") && f->GetRealOutputDerivatives) {
            const fmi2Status s = CALL("fmi2GetRealOutputDerivatives", f->GetRealOutputDerivatives(c, &v->vr, 1, &order, &rv));
            if (s <= fmi2Warning && !isfinite(rv)) violation(V_NONFINITE, "fmi2GetRealOutputDerivatives returned %g", rv);
        }
    }
    /* an FMU state round trip in this mode */
    fmi2FMUstate state = NULL;
    if (f->GetFMUstate && CALL("fmi2GetFMUstate", f->GetFMUstate(c, &state)) <= fmi2Warning) {
        CALL("fmi2GetFMUstate (reuse)", f->GetFMUstate(c, &state));
        CALL("fmi2SetFMUstate", f->SetFMUstate(c, state));
        CALL("fmi2FreeFMUstate", f->FreeFMUstate(c, &state));
        if (state) violation(V_WRONG, "fmi2FreeFMUstate did not set the state pointer to NULL");
    }
    fmi2FMUstate none = NULL;
    if (f->FreeFMUstate) CALL("fmi2FreeFMUstate(NULL state)", f->FreeFMUstate(c, &none));
}

/* Walks an instance through its modes; in each: the refusals and the reads. */
static void case_call_order(const void *arg) {
    const Arg *a = arg;
    fmi2Component c = instantiate(a->type, "order");
    if (!c) return;
    must_refuse_in(c, a->type, "Instantiated");
    call_harmless(c);
    CALL("fmi2SetupExperiment", IMP.api.SetupExperiment(c, fmi2True, 1e-6, 0.0, fmi2True, 10.0));
    CALL("fmi2EnterInitializationMode", IMP.api.EnterInitializationMode(c));
    must_refuse_in(c, a->type, "InitializationMode");
    call_harmless(c);
    if (CALL("fmi2ExitInitializationMode", IMP.api.ExitInitializationMode(c)) > fmi2Warning) {
        violation(V_WRONG, "initialization with default parameters was refused");
        free_instance(c);
        return;
    }
    if (a->type == fmi2ModelExchange) {
        must_refuse_in(c, a->type, "EventMode");
        call_harmless(c);
        fmi2EventInfo info;
        me_event_iteration(c, 0.0, &info);
        CALL("fmi2EnterContinuousTimeMode", IMP.api.EnterContinuousTimeMode(c));
        must_refuse_in(c, a->type, "ContinuousTimeMode");
        call_harmless(c);
    } else {
        must_refuse_in(c, a->type, "StepComplete");
        call_harmless(c);
        checked_do_step(c, 0.0, IMP.vars.step_size);
        call_harmless(c);
    }
    CALL("fmi2Terminate", IMP.api.Terminate(c));
    must_refuse_in(c, a->type, "Terminated");
    call_harmless(c);
    free_instance(c);
}

/* ------------------------------------------------------------ bad arguments */

static void null_pointers(fmi2Component c, const char *mode) {
    const Fmi2Api *f = &IMP.api;
    char fn[160];
    const fmi2ValueReference vr = IMP.vars.v[0].vr;
    double r[64] = {0};
    fmi2Integer iv = 0;
    fmi2Boolean bv = 0;
    fmi2String sv = "";
    fmi2FMUstate st = NULL;
    size_t n = 0;
    fmi2Byte byte[8] = {0};
    const size_t nx = (size_t)IMP.vars.n_states, nz = (size_t)IMP.vars.n_events;
#define NULLARG(name, what, call)                                                                    \
    if (f->name) {                                                                                   \
        snprintf(fn, sizeof fn, "fmi2" #name "(%s) in %s", what, mode);                              \
        expect_refused(fn, CALL(fn, f->call));                                                       \
    }
    NULLARG(GetReal, "vr NULL", GetReal(c, NULL, 1, r))
    NULLARG(GetReal, "value NULL", GetReal(c, &vr, 1, NULL))
    NULLARG(GetInteger, "vr NULL", GetInteger(c, NULL, 1, &iv))
    NULLARG(GetInteger, "value NULL", GetInteger(c, &vr, 1, NULL))
    NULLARG(GetBoolean, "vr NULL", GetBoolean(c, NULL, 1, &bv))
    NULLARG(GetBoolean, "value NULL", GetBoolean(c, &vr, 1, NULL))
    NULLARG(GetString, "vr NULL", GetString(c, NULL, 1, &sv))
    NULLARG(GetString, "value NULL", GetString(c, &vr, 1, NULL))
    NULLARG(SetReal, "vr NULL", SetReal(c, NULL, 1, r))
    NULLARG(SetReal, "value NULL", SetReal(c, &vr, 1, NULL))
    NULLARG(SetInteger, "vr NULL", SetInteger(c, NULL, 1, &iv))
    NULLARG(SetInteger, "value NULL", SetInteger(c, &vr, 1, NULL))
    NULLARG(SetBoolean, "vr NULL", SetBoolean(c, NULL, 1, &bv))
    NULLARG(SetBoolean, "value NULL", SetBoolean(c, &vr, 1, NULL))
    NULLARG(SetString, "vr NULL", SetString(c, NULL, 1, &sv))
    NULLARG(SetString, "value NULL", SetString(c, &vr, 1, NULL))
    NULLARG(GetFMUstate, "FMUstate NULL", GetFMUstate(c, NULL))
    NULLARG(SetFMUstate, "FMUstate NULL", SetFMUstate(c, NULL))
    NULLARG(SerializedFMUstateSize, "FMUstate NULL", SerializedFMUstateSize(c, NULL, &n))
    NULLARG(SerializeFMUstate, "FMUstate NULL", SerializeFMUstate(c, NULL, byte, sizeof byte))
    NULLARG(DeSerializeFMUstate, "bytes NULL", DeSerializeFMUstate(c, NULL, 64, &st))
    NULLARG(DeSerializeFMUstate, "FMUstate NULL", DeSerializeFMUstate(c, byte, sizeof byte, NULL))
    if (f->GetFMUstate && CALL("fmi2GetFMUstate", f->GetFMUstate(c, &st)) <= fmi2Warning) {
        NULLARG(SerializedFMUstateSize, "size NULL", SerializedFMUstateSize(c, st, NULL))
        NULLARG(SerializeFMUstate, "bytes NULL", SerializeFMUstate(c, st, NULL, 64))
        CALL("fmi2FreeFMUstate", f->FreeFMUstate(c, &st));
    }
    NULLARG(GetDirectionalDerivative, "unknowns NULL", GetDirectionalDerivative(c, NULL, 1, &vr, 1, r, r))
    NULLARG(GetDirectionalDerivative, "knowns NULL", GetDirectionalDerivative(c, &vr, 1, NULL, 1, r, r))
    NULLARG(GetDirectionalDerivative, "dvKnown NULL", GetDirectionalDerivative(c, &vr, 1, &vr, 1, NULL, r))
    NULLARG(GetDirectionalDerivative, "dvUnknown NULL", GetDirectionalDerivative(c, &vr, 1, &vr, 1, r, NULL))
    NULLARG(NewDiscreteStates, "eventInfo NULL", NewDiscreteStates(c, NULL))
    NULLARG(CompletedIntegratorStep, "enterEventMode NULL", CompletedIntegratorStep(c, fmi2True, NULL, &bv))
    NULLARG(CompletedIntegratorStep, "terminateSimulation NULL", CompletedIntegratorStep(c, fmi2True, &bv, NULL))
    if (nx > 0) {
        NULLARG(SetContinuousStates, "x NULL", SetContinuousStates(c, NULL, nx))
        NULLARG(GetDerivatives, "derivatives NULL", GetDerivatives(c, NULL, nx))
        NULLARG(GetContinuousStates, "x NULL", GetContinuousStates(c, NULL, nx))
        NULLARG(GetNominalsOfContinuousStates, "x_nominal NULL", GetNominalsOfContinuousStates(c, NULL, nx))
        NULLARG(GetDerivatives, "nx + 1", GetDerivatives(c, r, nx + 1))
        NULLARG(GetContinuousStates, "nx + 1", GetContinuousStates(c, r, nx + 1))
        NULLARG(SetContinuousStates, "nx + 1", SetContinuousStates(c, r, nx + 1))
        NULLARG(GetDerivatives, "nx - 1", GetDerivatives(c, r, nx - 1))
        NULLARG(GetNominalsOfContinuousStates, "nx + 1", GetNominalsOfContinuousStates(c, r, nx + 1))
    }
    if (nz > 0) {
        NULLARG(GetEventIndicators, "eventIndicators NULL", GetEventIndicators(c, NULL, nz))
        NULLARG(GetEventIndicators, "ni + 1", GetEventIndicators(c, r, nz + 1))
    }
    NULLARG(SetRealInputDerivatives, "vr NULL", SetRealInputDerivatives(c, NULL, 1, &iv, r))
    NULLARG(GetRealOutputDerivatives, "vr NULL", GetRealOutputDerivatives(c, NULL, 1, &iv, r))
    NULLARG(GetRealStatus, "value NULL", GetRealStatus(c, fmi2LastSuccessfulTime, NULL))
    NULLARG(GetBooleanStatus, "value NULL", GetBooleanStatus(c, fmi2Terminated, NULL))
    NULLARG(GetStatus, "value NULL", GetStatus(c, fmi2DoStepStatus, NULL))
    NULLARG(GetIntegerStatus, "value NULL", GetIntegerStatus(c, fmi2DoStepStatus, NULL))
    NULLARG(GetStringStatus, "value NULL", GetStringStatus(c, fmi2DoStepStatus, NULL))
    NULLARG(SetDebugLogging, "categories NULL", SetDebugLogging(c, fmi2True, 2, NULL))
#undef NULLARG
}

static void case_null_pointers(const void *arg) {
    const Arg *a = arg;
    fmi2Component c = instantiate(a->type, "nulls");
    if (!c) return;
    null_pointers(c, "Instantiated");
    CALL("fmi2SetupExperiment", IMP.api.SetupExperiment(c, fmi2False, 0, 0, fmi2False, 0));
    CALL("fmi2EnterInitializationMode", IMP.api.EnterInitializationMode(c));
    null_pointers(c, "InitializationMode");
    if (CALL("fmi2ExitInitializationMode", IMP.api.ExitInitializationMode(c)) <= fmi2Warning) {
        null_pointers(c, "running");
        if (a->type == fmi2ModelExchange) {
            fmi2EventInfo info;
            me_event_iteration(c, 0.0, &info);
            CALL("fmi2EnterContinuousTimeMode", IMP.api.EnterContinuousTimeMode(c));
            null_pointers(c, "ContinuousTimeMode");
        }
        CALL("fmi2Terminate", IMP.api.Terminate(c));
        null_pointers(c, "Terminated");
    }
    free_instance(c);
}

/* fmi2GetRealOutputDerivatives after a step: every order up to the declared
 * maxOutputDerivativeOrder accepted and finite on every Real output, the next
 * order refused, and everything refused while the FMU declares none. */
static void case_output_derivatives(const void *arg) {
    const Arg *a = arg;
    const Fmi2Api *f = &IMP.api;
    double r = 0.0;
    fmi2Component c = instantiate(a->type, "outputderivs");
    if (!c) return;
    CALL("fmi2SetupExperiment", f->SetupExperiment(c, fmi2False, 0, 0, fmi2False, 0));
    CALL("fmi2EnterInitializationMode", f->EnterInitializationMode(c));
    for (int i = 0; i < IMP.vars.n; i++) {
        const Var *v = &IMP.vars.v[i];
        const fmi2Integer one = 1;
        if (v->type == 'R' && !strcmp(v->causality, "output"))
            expect_refused("fmi2GetRealOutputDerivatives in InitializationMode",
                           CALL("fmi2GetRealOutputDerivatives", f->GetRealOutputDerivatives(c, &v->vr, 1, &one, &r)));
    }
    free_instance(c);
    if (!(c = start_variant(a->type, a->variant))) return;
    if (checked_do_step(c, 0.0, IMP.vars.step_size) > fmi2Warning) {
        violation(V_WRONG, "doStep(0, %g) with the %s settings was refused", IMP.vars.step_size, a->variant->label);
        free_instance(c);
        return;
    }
    const int declared = IMP.vars.max_output_derivative_order;
    for (int i = 0; i < IMP.vars.n; i++) {
        const Var *v = &IMP.vars.v[i];
        if (v->type != 'R' || strcmp(v->causality, "output")) continue;
        for (fmi2Integer order = 1; order <= declared + 1; order++) {
            const fmi2Status s = CALL("fmi2GetRealOutputDerivatives", f->GetRealOutputDerivatives(c, &v->vr, 1, &order, &r));
            if (order > declared)
                expect_refused("fmi2GetRealOutputDerivatives beyond maxOutputDerivativeOrder", s);
            else if (s > fmi2Warning)
                violation(V_WRONG, "fmi2GetRealOutputDerivatives(%s, order %d) refused although maxOutputDerivativeOrder = %d",
                          v->name, (int)order, declared);
            else if (!isfinite(r))
                violation(V_NONFINITE, "fmi2GetRealOutputDerivatives(%s) returned %g", v->name, r);
        }
    }
    free_instance(c);
}

static void bad_references(fmi2Component c, const char *mode) {
    const Fmi2Api *f = &IMP.api;
    char fn[200];
    for (int w = 0; w < 4; w++) {
        const fmi2ValueReference bad = vars_unused_vr(&IMP.vars, w);
        double r = 0.5;
        fmi2Integer i = 1;
        fmi2Boolean b = 1;
        fmi2String s = "x";
        snprintf(fn, sizeof fn, "fmi2GetReal(vr %u) in %s", bad, mode);
        expect_refused(fn, CALL(fn, f->GetReal(c, &bad, 1, &r)));
        snprintf(fn, sizeof fn, "fmi2GetInteger(vr %u) in %s", bad, mode);
        expect_refused(fn, CALL(fn, f->GetInteger(c, &bad, 1, &i)));
        snprintf(fn, sizeof fn, "fmi2GetBoolean(vr %u) in %s", bad, mode);
        expect_refused(fn, CALL(fn, f->GetBoolean(c, &bad, 1, &b)));
        snprintf(fn, sizeof fn, "fmi2GetString(vr %u) in %s", bad, mode);
        expect_refused(fn, CALL(fn, f->GetString(c, &bad, 1, &s)));
        snprintf(fn, sizeof fn, "fmi2SetReal(vr %u) in %s", bad, mode);
        MUST_REFUSE(c, fn, f->SetReal(c, &bad, 1, &r));
        snprintf(fn, sizeof fn, "fmi2SetInteger(vr %u) in %s", bad, mode);
        MUST_REFUSE(c, fn, f->SetInteger(c, &bad, 1, &i));
        snprintf(fn, sizeof fn, "fmi2SetBoolean(vr %u) in %s", bad, mode);
        MUST_REFUSE(c, fn, f->SetBoolean(c, &bad, 1, &b));
        snprintf(fn, sizeof fn, "fmi2SetString(vr %u) in %s", bad, mode);
        MUST_REFUSE(c, fn, f->SetString(c, &bad, 1, &s));
    }
    /* a variable's reference through the getter of another type */
    for (int k = 0; k < IMP.vars.n; k++) {
        const Var *v = &IMP.vars.v[k];
        double r;
        fmi2Integer i;
        if (v->type != 'R' && vars_index(&IMP.vars, v->vr, 'R') < 0) {
            snprintf(fn, sizeof fn, "fmi2GetReal on %s (type %c) in %s", v->name, v->type, mode);
            expect_refused(fn, CALL(fn, f->GetReal(c, &v->vr, 1, &r)));
        }
        if (v->type != 'I' && v->type != 'E' && vars_index(&IMP.vars, v->vr, 'I') < 0 && vars_index(&IMP.vars, v->vr, 'E') < 0) {
            snprintf(fn, sizeof fn, "fmi2GetInteger on %s (type %c) in %s", v->name, v->type, mode);
            expect_refused(fn, CALL(fn, f->GetInteger(c, &v->vr, 1, &i)));
        }
    }
    /* an unknown reference in the directional derivative */
    if (f->GetDirectionalDerivative) {
        const fmi2ValueReference bad = vars_unused_vr(&IMP.vars, 0);
        double seed = 1.0, out = 0.0;
        snprintf(fn, sizeof fn, "fmi2GetDirectionalDerivative(unknown vr %u) in %s", bad, mode);
        expect_refused(fn, CALL(fn, f->GetDirectionalDerivative(c, &bad, 1, &bad, 1, &seed, &out)));
    }
}

static void case_bad_references(const void *arg) {
    const Arg *a = arg;
    fmi2Component c = instantiate(a->type, "refs");
    if (!c) return;
    bad_references(c, "Instantiated");
    CALL("fmi2SetupExperiment", IMP.api.SetupExperiment(c, fmi2False, 0, 0, fmi2False, 0));
    CALL("fmi2EnterInitializationMode", IMP.api.EnterInitializationMode(c));
    if (CALL("fmi2ExitInitializationMode", IMP.api.ExitInitializationMode(c)) <= fmi2Warning) bad_references(c, "running");
    free_instance(c);
}

/* A value of the variable's type inside its range that differs from its start. */
static double valid_other_value(const Var *v) {
    if (v->type == 'R') {
        double x = v->has_start && v->start != 0.0 ? v->start * 1.0625 : 0.0625;
        if (v->has_max && x > v->max) x = v->has_start ? 0.5 * (v->start + v->max) : v->max;
        if (v->has_min && x < v->min) x = v->min;
        return x;
    }
    if (v->has_min && v->has_max) return v->has_start && v->start == v->min ? v->max : v->min;
    return v->has_start ? v->start + 1 : 1;
}

static fmi2Status set_one(fmi2Component c, const Var *v, double x) {
    switch (v->type) {
    case 'R': return IMP.api.SetReal(c, &v->vr, 1, &x);
    case 'I':
    case 'E': {
        /* integer variables are only ever given integer values here */
        const fmi2Integer i = x >= INT_MIN && x <= INT_MAX ? (fmi2Integer)x : 0;
        return IMP.api.SetInteger(c, &v->vr, 1, &i);
    }
    case 'B': {
        const fmi2Boolean b = x != 0.0;
        return IMP.api.SetBoolean(c, &v->vr, 1, &b);
    }
    default: {
        fmi2String s = "x";
        return IMP.api.SetString(c, &v->vr, 1, &s);
    }
    }
}

static double read_one(fmi2Component c, const Var *v) {
    if (v->type == 'R') return get_real_named(c, v->name);
    if (v->type == 'I' || v->type == 'E') return get_integer_named(c, v->name);
    return NAN;
}

/* 1 if the model table lists 'name' as a variable whose allowed values depend on another setting. */
static int conditional_variable(const char *name) {
    for (int k = 0; MODEL && k < MODEL->n_conditional; k++)
        if (!strcmp(MODEL->conditional[k], name)) return 1;
    return 0;
}

static void setter_rules(fmi2Component c, int initialized) {
    char fn[200];
    const char *mode = initialized ? "after initialization" : "before initialization";
    for (int k = 0; k < IMP.vars.n; k++) {
        const Var *v = &IMP.vars.v[k];
        if (v->type == 'S') continue;
        const int settable = initialized ? var_settable_after_init(v) : var_settable_before_init(v);
        if (!settable) {
            const double current = read_one(c, v);
            snprintf(fn, sizeof fn, "setting %s (%s, %s, initial %s) %s", v->name, v->causality, v->variability,
                     v->initial, mode);
            MUST_REFUSE(c, fn, set_one(c, v, isnan(current) ? 0.0 : current));
            continue;
        }
        const double x = valid_other_value(v);
        snprintf(fn, sizeof fn, "setting %s = %.17g %s", v->name, x, mode);
        if (CALL(fn, set_one(c, v, x)) <= fmi2Warning) {
            const double got = read_one(c, v);
            if (got != x && (v->type == 'R' || v->type == 'I')) violation(V_WRONG, "%s reads back %.17g", fn, got);
        } else if (!conditional_variable(v->name)) {
            violation(V_WRONG, "%s, a valid value, was refused", fn);
        }
        if (v->has_start) CALL("restoring the start value", set_one(c, v, v->start));
        if (v->has_min) {
            const double below = v->type == 'R' ? v->min - fmax(1.0, fabs(v->min)) * 1e-3 : v->min - 1;
            snprintf(fn, sizeof fn, "setting %s = %.17g below its min %g %s", v->name, below, v->min, mode);
            MUST_REFUSE(c, fn, set_one(c, v, below));
        }
        if (v->has_max) {
            const double above = v->type == 'R' ? v->max + fmax(1.0, fabs(v->max)) * 1e-3 : v->max + 1;
            snprintf(fn, sizeof fn, "setting %s = %.17g above its max %g %s", v->name, above, v->max, mode);
            MUST_REFUSE(c, fn, set_one(c, v, above));
        }
        if (v->type == 'R') {
            const double nonfinite[] = {NAN, INFINITY, -INFINITY};
            for (int j = 0; j < 3; j++) {
                snprintf(fn, sizeof fn, "setting %s = %g %s", v->name, nonfinite[j], mode);
                REFUSAL_KEEPS(c, fn, set_one(c, v, nonfinite[j]));
                if (v->has_start) set_one(c, v, v->start);
            }
        }
    }
}

static void case_setters(const void *arg) {
    const Arg *a = arg;
    fmi2Component c = instantiate(a->type, "setters");
    if (!c) return;
    setter_rules(c, 0);
    CALL("fmi2SetupExperiment", IMP.api.SetupExperiment(c, fmi2False, 0, 0, fmi2False, 0));
    CALL("fmi2EnterInitializationMode", IMP.api.EnterInitializationMode(c));
    if (CALL("fmi2ExitInitializationMode", IMP.api.ExitInitializationMode(c)) <= fmi2Warning)
        setter_rules(c, 1);
    else
        violation(V_WRONG, "initialization after setting every variable back to its start was refused");
    free_instance(c);
}

/* Issue 12, item 7: a refused multi-element set leaves the model unchanged. */
static void case_refused_set_keeps(const void *arg) {
    const Arg *a = arg;
    fmi2Component c = instantiate(a->type, "keeps");
    if (!c) return;
    const fmi2ValueReference bad = vars_unused_vr(&IMP.vars, 1);
    for (int k = 0; k < IMP.vars.n; k++) {
        const Var *v = &IMP.vars.v[k];
        if (!var_settable_before_init(v)) continue;
        char fn[200];
        if (v->type == 'R') {
            const fmi2ValueReference vrs[2] = {v->vr, bad};
            const double values[2] = {valid_other_value(v), 1.0};
            snprintf(fn, sizeof fn, "fmi2SetReal({%s, vr %u})", v->name, bad);
            MUST_REFUSE(c, fn, IMP.api.SetReal(c, vrs, 2, values));
            const double nan_pair[2] = {valid_other_value(v), NAN};
            const fmi2ValueReference same[2] = {v->vr, v->vr};
            snprintf(fn, sizeof fn, "fmi2SetReal({%s, %s}, {valid, NaN})", v->name, v->name);
            REFUSAL_KEEPS(c, fn, IMP.api.SetReal(c, same, 2, nan_pair));
        } else if (v->type == 'I') {
            const fmi2ValueReference vrs[2] = {v->vr, bad};
            const fmi2Integer values[2] = {(fmi2Integer)valid_other_value(v), 1};
            snprintf(fn, sizeof fn, "fmi2SetInteger({%s, vr %u})", v->name, bad);
            MUST_REFUSE(c, fn, IMP.api.SetInteger(c, vrs, 2, values));
        }
        if (v->has_start) set_one(c, v, v->start);
    }
    free_instance(c);
}

/* ------------------------------------------------------------ FMU states */

static void case_state_round_trip(const void *arg) {
    const Arg *a = arg;
    const double h = IMP.vars.step_size;
    fmi2Component c = start_variant(a->type, a->variant);
    if (!c) return;
    double t = 0.0;
    if (a->type == fmi2CoSimulation) t = cs_steps(c, 0.0, h, 3, 1);
    fmi2FMUstate s = NULL;
    if (CALL("fmi2GetFMUstate", IMP.api.GetFMUstate(c, &s)) > fmi2Warning) {
        violation(V_WRONG, "fmi2GetFMUstate was refused (the FMU declares canGetAndSetFMUstate)");
        free_instance(c);
        return;
    }
    Snapshot at_s, later, restored, again;
    snapshot(c, &at_s);
    if (a->type == fmi2CoSimulation) {
        cs_steps(c, t, h, 3, 1);
    } else {
        me_run(c, 0.0, h, h / 100.0);
        CALL("fmi2EnterEventMode", IMP.api.EnterEventMode(c));
    }
    snapshot(c, &later);
    CALL("fmi2SetFMUstate", IMP.api.SetFMUstate(c, s));
    snapshot(c, &restored);
    int d = snapshot_diff(&at_s, &restored);
    if (d >= 0) violation(V_WRONG, "after fmi2SetFMUstate, %s differs from the saved state's", IMP.vars.v[d].name);
    if (a->type == fmi2CoSimulation) {
        cs_steps(c, t, h, 3, 1);
        snapshot(c, &again);
        d = snapshot_diff(&later, &again);
        if (d >= 0) violation(V_WRONG, "stepping again from a restored state ends with a different %s", IMP.vars.v[d].name);
    }
    /* the same state on a fresh instance of the same type, through bytes */
    size_t n = 0;
    if (CALL("fmi2SerializedFMUstateSize", IMP.api.SerializedFMUstateSize(c, s, &n)) <= fmi2Warning && n && n < (1u << 24)) {
        unsigned char *buf = malloc(n);
        fmi2Component fresh = instantiate(a->type, "fresh");
        fmi2FMUstate s2 = NULL;
        if (buf && fresh && CALL("fmi2SerializeFMUstate", IMP.api.SerializeFMUstate(c, s, (fmi2Byte *)buf, n)) <= fmi2Warning &&
            CALL("fmi2DeSerializeFMUstate", IMP.api.DeSerializeFMUstate(fresh, (fmi2Byte *)buf, n, &s2)) <= fmi2Warning &&
            CALL("fmi2SetFMUstate", IMP.api.SetFMUstate(fresh, s2)) <= fmi2Warning) {
            snapshot(fresh, &restored);
            d = snapshot_diff(&at_s, &restored);
            if (d >= 0) violation(V_WRONG, "a deserialized state on a fresh instance has a different %s", IMP.vars.v[d].name);
            if (a->type == fmi2CoSimulation) {
                cs_steps(fresh, t, h, 3, 1);
                snapshot(fresh, &again);
                d = snapshot_diff(&later, &again);
                if (d >= 0) violation(V_WRONG, "a fresh instance stepping from the deserialized state ends with a different %s",
                                      IMP.vars.v[d].name);
            }
        } else {
            violation(V_WRONG, "serializing a state and loading it on a fresh instance was refused");
        }
        if (s2) CALL("fmi2FreeFMUstate", IMP.api.FreeFMUstate(fresh, &s2));
        free_instance(fresh);
        free(buf);
    }
    CALL("fmi2FreeFMUstate", IMP.api.FreeFMUstate(c, &s));
    free_instance(c);
}

/* Leaves freed heap blocks of every small size filled with 'byte', so the
 * next allocations of the FMU start from that garbage instead of zeros. */
static void dirty_heap(unsigned char byte) {
    enum { PER_SIZE = 8, MAX_SIZE = 2048 };
    static void *blocks[MAX_SIZE / 16][PER_SIZE];
    for (int s = 0; s < MAX_SIZE / 16; s++)
        for (int k = 0; k < PER_SIZE; k++) {
            blocks[s][k] = malloc((size_t)(s + 1) * 16);
            if (blocks[s][k]) memset(blocks[s][k], byte, (size_t)(s + 1) * 16);
        }
    for (int s = 0; s < MAX_SIZE / 16; s++)
        for (int k = 0; k < PER_SIZE; k++) free(blocks[s][k]);
}

/* Issue 12, item 5: serialization is byte-deterministic. Each state is
 * taken on a heap dirtied with a different byte, so anything the FMU leaves
 * unwritten shows (and valgrind reports it as uninitialised). */
static void case_serialization_deterministic(const void *arg) {
    const Arg *a = arg;
    fmi2Component c = start_variant(a->type, a->variant);
    if (!c) return;
    if (a->type == fmi2CoSimulation) cs_steps(c, 0.0, IMP.vars.step_size, 2, 1);
    size_t n1 = 0, n2 = 0;
    dirty_heap(0x11);
    unsigned char *b1 = serialize_current(c, &n1);
    dirty_heap(0x5a);
    unsigned char *b2 = serialize_current(c, &n2);
    if (!b1 || !b2) {
        violation(V_WRONG, "the state could not be serialized");
    } else if (n1 != n2 || memcmp(b1, b2, n1)) {
        int differ = 0;
        for (size_t i = 0; i < n1 && i < n2; i++) differ += b1[i] != b2[i];
        violation(V_WRONG, "two serializations of one state differ (%zu and %zu bytes, %d bytes differ)", n1, n2, differ);
    } else {
        /* deserialize and serialize again: the same bytes */
        fmi2FMUstate s = NULL;
        if (CALL("fmi2DeSerializeFMUstate", IMP.api.DeSerializeFMUstate(c, (fmi2Byte *)b1, n1, &s)) <= fmi2Warning) {
            unsigned char *b3 = malloc(n1);
            if (b3 && CALL("fmi2SerializeFMUstate", IMP.api.SerializeFMUstate(c, s, (fmi2Byte *)b3, n1)) <= fmi2Warning &&
                memcmp(b1, b3, n1))
                violation(V_WRONG, "a deserialized state serializes to different bytes");
            free(b3);
            CALL("fmi2FreeFMUstate", IMP.api.FreeFMUstate(c, &s));
        } else {
            violation(V_WRONG, "a state's own serialization was refused by fmi2DeSerializeFMUstate");
        }
    }
    free(b1);
    free(b2);
    free_instance(c);
}

/* Loads a deserialized state and uses it: the rule must hold. */
static void use_state(fmi2Component c, fmi2Type type, fmi2FMUstate s, const char *what) {
    char fn[160];
    snprintf(fn, sizeof fn, "fmi2SetFMUstate(%s)", what);
    if (CALL(fn, IMP.api.SetFMUstate(c, s)) > fmi2Warning) return;
    check_reals_finite(c, fn);
    if (type == fmi2CoSimulation) {
        double t = 0.0;
        if (get_time(c, &t) && isfinite(t)) checked_do_step(c, t, IMP.vars.step_size);
    } else {
        double r[64];
        const size_t nx = (size_t)IMP.vars.n_states;
        if (nx <= 64) {
            const fmi2Status st = CALL("fmi2GetDerivatives", IMP.api.GetDerivatives(c, r, nx));
            for (size_t i = 0; st <= fmi2Warning && i < nx; i++)
                if (!isfinite(r[i])) violation(V_NONFINITE, "after %s, fmi2GetDerivatives returned %g", fn, r[i]);
        }
    }
}

static void case_state_buffers(const void *arg) {
    const Arg *a = arg;
    fmi2Component c = start_variant(a->type, a->variant);
    if (!c) return;
    if (a->type == fmi2CoSimulation) cs_steps(c, 0.0, IMP.vars.step_size, 2, 1);
    size_t n = 0;
    unsigned char *good = serialize_current(c, &n);
    if (!good) {
        violation(V_WRONG, "the state could not be serialized");
        free_instance(c);
        return;
    }
    fmi2FMUstate st = NULL;
    CALL("fmi2GetFMUstate", IMP.api.GetFMUstate(c, &st));
    unsigned char *small = malloc(n + 1);
    char fn[160];
    snprintf(fn, sizeof fn, "fmi2SerializeFMUstate into %zu bytes of %zu", n - 1, n);
    expect_refused(fn, CALL(fn, IMP.api.SerializeFMUstate(c, st, (fmi2Byte *)small, n - 1)));
    expect_refused("fmi2SerializeFMUstate into 0 bytes", CALL("fmi2SerializeFMUstate", IMP.api.SerializeFMUstate(c, st, (fmi2Byte *)small, 0)));
    CALL("fmi2SerializeFMUstate into one byte more", IMP.api.SerializeFMUstate(c, st, (fmi2Byte *)small, n + 1));
    CALL("fmi2FreeFMUstate", IMP.api.FreeFMUstate(c, &st));
    int refused = 0, accepted = 0;
    /* truncated: every shorter length, copied so a reader overrunning the length shows under valgrind/ASan */
    for (size_t len = 0; len < n; len++) {
        unsigned char *cut = malloc(len ? len : 1);
        memcpy(cut, good, len);
        fmi2FMUstate s = NULL;
        snprintf(fn, sizeof fn, "fmi2DeSerializeFMUstate of %zu of %zu bytes", len, n);
        const fmi2Status r = CALL(fn, IMP.api.DeSerializeFMUstate(c, (fmi2Byte *)cut, len, &s));
        expect_refused(fn, r);
        if (r <= fmi2Warning) use_state(c, a->type, s, fn);
        if (s) IMP.api.FreeFMUstate(c, &s);
        free(cut);
        refused += r > fmi2Warning;
    }
    /* one byte longer */
    memcpy(small, good, n);
    small[n] = 0;
    fmi2FMUstate s = NULL;
    if (CALL("fmi2DeSerializeFMUstate of one byte more", IMP.api.DeSerializeFMUstate(c, (fmi2Byte *)small, n + 1, &s)) <= fmi2Warning)
        use_state(c, a->type, s, "a buffer one byte too long");
    if (s) IMP.api.FreeFMUstate(c, &s);
    /* corrupted: each byte changed three ways; accepted ones must behave */
    const unsigned char flips[] = {0x01, 0x80, 0xff};
    unsigned char *bad = malloc(n);
    for (size_t i = 0; i < n; i++)
        for (size_t f = 0; f < (OPT.quick ? 1 : sizeof flips); f++) {
            memcpy(bad, good, n);
            bad[i] ^= flips[f];
            s = NULL;
            snprintf(fn, sizeof fn, "deserializing with byte %zu ^ 0x%02x", i, flips[f]);
            const fmi2Status r = CALL(fn, IMP.api.DeSerializeFMUstate(c, (fmi2Byte *)bad, n, &s));
            if (r <= fmi2Warning) {
                accepted++;
                use_state(c, a->type, s, fn);
            } else {
                refused++;
            }
            if (s) IMP.api.FreeFMUstate(c, &s);
        }
    /* whole garbage of the right size */
    unsigned long long x = 0x9e3779b97f4a7c15ULL;
    for (int k = 0; k < 3; k++) {
        for (size_t i = 0; i < n; i++) {
            x ^= x << 13, x ^= x >> 7, x ^= x << 17;
            bad[i] = k == 0 ? 0 : k == 1 ? 0xff : (unsigned char)x;
        }
        s = NULL;
        snprintf(fn, sizeof fn, "deserializing %s of the right size", k == 0 ? "zeros" : k == 1 ? "0xff bytes" : "random bytes");
        const fmi2Status r = CALL(fn, IMP.api.DeSerializeFMUstate(c, (fmi2Byte *)bad, n, &s));
        expect_refused(fn, r);
        if (r <= fmi2Warning) use_state(c, a->type, s, fn);
        if (s) IMP.api.FreeFMUstate(c, &s);
        refused += r > fmi2Warning;
    }
    printf("  info %s: %d damaged state buffers refused, %d accepted (and used under the rule)\n", IMP.context, refused,
           accepted);
    free(bad);
    free(small);
    free(good);
    free_instance(c);
}

/* Issue 12, item 1: a state of one FMU type set on an instance of the other. */
static void case_cross_type_state(const void *arg) {
    const Arg *a = arg;
    const double h = IMP.vars.step_size;
    fmi2Component cs = start_variant(fmi2CoSimulation, a->variant);
    fmi2Component me = start_variant(fmi2ModelExchange, &DEFAULT_VARIANT);
    if (!cs || !me) {
        free_instance(cs);
        free_instance(me);
        return;
    }
    cs_steps(cs, 0.0, h, 1, 1);
    fmi2FMUstate from_cs = NULL, from_me = NULL;
    CALL("fmi2GetFMUstate", IMP.api.GetFMUstate(cs, &from_cs));
    CALL("fmi2GetFMUstate", IMP.api.GetFMUstate(me, &from_me));
    Snapshot before, after;
    snapshot(me, &before);
    fmi2Status r = CALL("fmi2SetFMUstate(CS state on an ME instance)", IMP.api.SetFMUstate(me, from_cs));
    if (r <= fmi2Warning) violation(V_WRONG, "fmi2SetFMUstate accepted a Co-Simulation state on a Model Exchange instance");
    else {
        snapshot(me, &after);
        const int d = snapshot_diff(&before, &after);
        if (d >= 0) violation(V_CHANGED, "the refused cross-type fmi2SetFMUstate changed %s", IMP.vars.v[d].name);
    }
    expect_refused("fmi2DoStep on a Model Exchange instance", CALL("fmi2DoStep(ME)", IMP.api.DoStep(me, h, h, fmi2True)));
    call_harmless(me);
    r = CALL("fmi2SetFMUstate(ME state on a CS instance)", IMP.api.SetFMUstate(cs, from_me));
    if (r <= fmi2Warning) violation(V_WRONG, "fmi2SetFMUstate accepted a Model Exchange state on a Co-Simulation instance");
    double t = 0.0;
    if (get_time(cs, &t)) checked_do_step(cs, t, h);
    call_harmless(cs);
    /* through bytes */
    size_t n = 0;
    if (CALL("fmi2SerializedFMUstateSize", IMP.api.SerializedFMUstateSize(cs, from_cs, &n)) <= fmi2Warning && n && n < (1u << 24)) {
        unsigned char *buf = malloc(n);
        if (CALL("fmi2SerializeFMUstate", IMP.api.SerializeFMUstate(cs, from_cs, (fmi2Byte *)buf, n)) <= fmi2Warning) {
            fmi2FMUstate s = NULL;
            if (CALL("fmi2DeSerializeFMUstate(CS bytes on ME)", IMP.api.DeSerializeFMUstate(me, (fmi2Byte *)buf, n, &s)) <= fmi2Warning) {
                if (CALL("fmi2SetFMUstate(deserialized CS state on ME)", IMP.api.SetFMUstate(me, s)) <= fmi2Warning)
                    violation(V_WRONG, "a serialized Co-Simulation state was loaded on a Model Exchange instance");
                expect_refused("fmi2DoStep on a Model Exchange instance", CALL("fmi2DoStep(ME)", IMP.api.DoStep(me, h, h, fmi2True)));
                IMP.api.FreeFMUstate(me, &s);
            }
        }
        free(buf);
    }
    IMP.api.FreeFMUstate(cs, &from_cs);
    IMP.api.FreeFMUstate(me, &from_me);
    free_instance(cs);
    free_instance(me);
}

/* A state taken under one variant (e.g. another solver) set on an instance of
 * another: the state may carry the variant or be refused; stepping follows the rule. */
static void case_cross_variant_state(const void *arg) {
    (void)arg;
    if (!MODEL || MODEL->n_variants < 2) return;
    fmi2Component a = start_variant(fmi2CoSimulation, &MODEL->variants[0]);
    fmi2Component b = start_variant(fmi2CoSimulation, &MODEL->variants[1]);
    if (a && b) {
        const double h = IMP.vars.step_size;
        cs_steps(a, 0.0, h, 1, 1);
        fmi2FMUstate s = NULL;
        CALL("fmi2GetFMUstate", IMP.api.GetFMUstate(a, &s));
        if (CALL("fmi2SetFMUstate(other variant)", IMP.api.SetFMUstate(b, s)) <= fmi2Warning) cs_steps(b, h, h, 2, 0);
        IMP.api.FreeFMUstate(a, &s);
    }
    free_instance(a);
    free_instance(b);
}

/* ------------------------------------------------------------ memory */

static void one_cycle(fmi2Type type) {
    fmi2Component c = start_instance(type, 0.0, NULL, 0);
    if (!c) {
        violation(V_WRONG, "instantiation in a cycle was refused");
        return;
    }
    if (type == fmi2CoSimulation) checked_do_step(c, 0.0, IMP.vars.step_size);
    fmi2FMUstate s = NULL, s2 = NULL;
    if (CALL("fmi2GetFMUstate", IMP.api.GetFMUstate(c, &s)) <= fmi2Warning) {
        size_t n = 0;
        CALL("fmi2SerializedFMUstateSize", IMP.api.SerializedFMUstateSize(c, s, &n));
        unsigned char *buf = n && n < (1u << 24) ? malloc(n) : NULL;
        if (buf && CALL("fmi2SerializeFMUstate", IMP.api.SerializeFMUstate(c, s, (fmi2Byte *)buf, n)) <= fmi2Warning &&
            CALL("fmi2DeSerializeFMUstate", IMP.api.DeSerializeFMUstate(c, (fmi2Byte *)buf, n, &s2)) <= fmi2Warning)
            CALL("fmi2SetFMUstate", IMP.api.SetFMUstate(c, s2));
        free(buf);
        CALL("fmi2FreeFMUstate", IMP.api.FreeFMUstate(c, &s));
        if (s2) CALL("fmi2FreeFMUstate", IMP.api.FreeFMUstate(c, &s2));
    }
    /* a state left for fmi2FreeInstance to reclaim is the importer's leak, not tested */
    CALL("fmi2Terminate", IMP.api.Terminate(c));
    IMP.api.FreeInstance(c);
}

static void case_memory_cycles(const void *arg) {
    const Arg *a = arg;
    for (int i = 0; i < 20; i++) one_cycle(a->type);
    const size_t before = platform_heap_in_use();
    for (int i = 0; i < OPT.cycles; i++) one_cycle(a->type);
    const size_t after = platform_heap_in_use();
    if (OPT.heap_check && before && after > before + 4096)
        violation(V_MEMORY, "the heap in use grew by %zu bytes over %d instantiate/free and FMU-state cycles",
                  after - before, OPT.cycles);
}

/* ------------------------------------------------------------ threads */

typedef struct {
    const Variant *variant;
    int steps;
    Snapshot result;
} ThreadJob;

static void *thread_run(void *p) {
    ThreadJob *j = p;
    fmi2Component c = start_instance(fmi2CoSimulation, 0.0, j->variant->settings, j->variant->n_settings);
    double t = 0.0;
    for (int i = 0; c && i < j->steps; i++, t += IMP.vars.step_size)
        IMP.api.DoStep(c, t, IMP.vars.step_size, fmi2True);
    if (c) snapshot(c, &j->result);
    free_instance(c);
    return NULL;
}

static void case_threads(const void *arg) {
    (void)arg;
    const Variant *v0 = MODEL && MODEL->n_variants ? &MODEL->variants[0] : &DEFAULT_VARIANT;
    const Variant *v1 = MODEL && MODEL->n_variants > 1 ? &MODEL->variants[1] : v0;
    ThreadJob seq[2] = {{v0, 20, {0}}, {v1, 20, {0}}}, par[2] = {{v0, 20, {0}}, {v1, 20, {0}}};
    thread_run(&seq[0]);
    thread_run(&seq[1]);
    pthread_t th[2];
    for (int i = 0; i < 2; i++) pthread_create(&th[i], NULL, thread_run, &par[i]);
    for (int i = 0; i < 2; i++) pthread_join(th[i], NULL);
    for (int i = 0; i < 2; i++) {
        const int d = snapshot_diff(&seq[i].result, &par[i].result);
        if (d >= 0) violation(V_WRONG, "an instance run beside another in a second thread ends with a different %s", IMP.vars.v[d].name);
    }
}

/* ------------------------------------------------------------ absurd steps and values */

/* absolute sizes in STEPS; LONG_STEP stands for 100 default steps, a long but ordinary step */
#define LONG_STEP 0.5

static void case_do_step(const void *arg) {
    const Arg *a = arg;
    fmi2Component c = start_variant(fmi2CoSimulation, a->variant);
    if (!c) return;
    const double h = IMP.vars.step_size;
    double t = cs_steps(c, 0.0, h, 1, 1);
    const fmi2Status s = checked_do_step(c, t, a->value == LONG_STEP ? 100.0 * h : a->value);
    if (s <= fmi2Warning) {
        get_time(c, &t);
        checked_do_step(c, t, h);
    }
    free_instance(c);
}

static void case_communication_point(const void *arg) {
    const Arg *a = arg;
    fmi2Component c = start_variant(fmi2CoSimulation, a->variant);
    if (!c) return;
    const double h = IMP.vars.step_size;
    double t = cs_steps(c, 0.0, h, 1, 1);
    const double wrong[] = {t + 1.0, t - 1.0, -t, NAN, INFINITY, -INFINITY, 1e300};
    for (size_t i = 0; i < sizeof wrong / sizeof wrong[0]; i++) {
        char fn[120];
        snprintf(fn, sizeof fn, "fmi2DoStep(currentCommunicationPoint %g at time %g)", wrong[i], t);
        expect_refused(fn, CALL(fn, IMP.api.DoStep(c, wrong[i], h, fmi2True)));
    }
    free_instance(c);
}

/* A variable set to an absurd value before initialization: refused with the
 * model unchanged, or refused by initialization, or the runs obey the rule. */
static void case_probe(const void *arg) {
    const Arg *a = arg;
    const double h = IMP.vars.step_size;
    fmi2Component c = instantiate(a->type, "probe");
    if (!c) return;
    CALL("fmi2SetupExperiment", IMP.api.SetupExperiment(c, fmi2False, 0, 0, fmi2False, 0));
    for (int i = 0; i < a->variant->n_settings; i++)
        apply_setting(c, a->variant->settings[i].name, a->variant->settings[i].value);
    char fn[200];
    snprintf(fn, sizeof fn, "setting %s = %.17g", a->var->name, a->value);
    Snapshot before, after;
    snapshot(c, &before);
    const fmi2Status s = CALL(fn, set_one(c, a->var, a->value));
    if (s > fmi2Warning) {
        snapshot(c, &after);
        const int d = snapshot_diff(&before, &after);
        if (d >= 0) violation(V_CHANGED, "%s was refused but changed %s", fn, IMP.vars.v[d].name);
        free_instance(c);
        return;
    }
    CALL("fmi2EnterInitializationMode", IMP.api.EnterInitializationMode(c));
    if (CALL("fmi2ExitInitializationMode", IMP.api.ExitInitializationMode(c)) > fmi2Warning) {
        free_instance(c);
        return;
    }
    check_reals_finite(c, "initialization");
    const int strict = MODEL && MODEL->accepted_parameters_must_step;
    if (a->type == fmi2CoSimulation) {
        double t = 0.0;
        const double steps[2] = {1.0, h};
        for (int i = 0; i < 2; i++) {
            const fmi2Status r = checked_do_step(c, t, steps[i]);
            if (r > fmi2Warning) {
                if (strict)
                    violation(V_WRONG, "%s passed initialization, then doStep(%.17g, %g) was refused: the allowed range must be "
                                       "one the solvers handle",
                              fn, t, steps[i]);
                break;
            }
            get_time(c, &t);
        }
    } else {
        /* a refusal here may be right: the loop's explicit Euler can itself
         * diverge (stiff parameters) and the FMU refuse the states it makes */
        me_run(c, 0.0, 1.0, 0.01);
    }
    free_instance(c);
}

static const double ABSURD[] = {NAN,     INFINITY, -INFINITY, 0.0,   -0.0,    1e-320, -1e-320, 1e-300, -1e-300,
                                1e300,   -1e300,   DBL_MAX,   -DBL_MAX, 1e19, -1e19,  1e20,    -1.0,   1e6};
static const double INT_ABSURD[] = {INT_MIN, INT_MAX, -1, 0, 3, 1000};

static void register_probes(fmi2Type type, const Variant *variant) {
    char name[200];
    for (int k = 0; k < IMP.vars.n; k++) {
        const Var *v = &IMP.vars.v[k];
        if (!var_settable_before_init(v) || (v->type != 'R' && v->type != 'I')) continue;
        const double *values = v->type == 'I' ? INT_ABSURD : ABSURD;
        const int n = v->type == 'I' ? (int)(sizeof INT_ABSURD / sizeof INT_ABSURD[0]) : (int)(sizeof ABSURD / sizeof ABSURD[0]);
        for (int i = 0; i < n; i++) {
            snprintf(name, sizeof name, "%s[%s] probe %s = %g", type_label(type), variant->label, v->name, values[i]);
            register_case(name, case_probe, new_arg(type, variant, v, values[i]));
        }
        for (int i = 0; MODEL && i < MODEL->n_probes; i++)
            if (!strcmp(MODEL->probes[i].name, v->name)) {
                snprintf(name, sizeof name, "%s[%s] probe %s = %g", type_label(type), variant->label, v->name,
                         MODEL->probes[i].value);
                register_case(name, case_probe, new_arg(type, variant, v, MODEL->probes[i].value));
            }
    }
}

static const double STEPS[] = {-1.0, NAN, INFINITY, -INFINITY, 0.0, 4.9e-324, 1e-300, 1e-12, LONG_STEP,
                               1e19, 1e20, 1e300,   DBL_MAX};
static const double STEPS_QUICK[] = {NAN, 1e20};

/* ------------------------------------- stiffness profiles (FMUs with nLevels) */

/* A fixed sequence of numbers in [0, 1) for the profiles (xorshift64*). */
/* seeded at the start of each case that draws from it, so a case draws the same levels whether it
 * runs in a forked child or after other cases in one process (win64) */
#define PROFILE_SEED 0x9E3779B97F4A7C15ULL
static uint64_t profile_rng = PROFILE_SEED;
static double profile_uniform(void) {
    profile_rng ^= profile_rng >> 12, profile_rng ^= profile_rng << 25, profile_rng ^= profile_rng >> 27;
    return (double)((profile_rng * 2685821657736338717ULL) >> 11) * 0x1.0p-53;
}

enum { PROFILE_STEPS = 40 };

/* Every Real variable after PROFILE_STEPS default steps of a CS run with the variant's settings and
 * 'extra' (set one variable per call before initialization); 0 if refused. */
static int profile_run(const Variant *variant, const Setting *extra, int n_extra, double *out) {
    Setting all[4 + PROFILE_SETTINGS_MAX];
    int n = 0;
    for (int i = 0; i < variant->n_settings; i++) all[n++] = variant->settings[i];
    for (int i = 0; i < n_extra; i++) all[n++] = extra[i];
    fmi2Status last;
    fmi2Component c = cs_run(all, n, IMP.vars.step_size, PROFILE_STEPS, &last);
    if (!c) return 0;
    int k = 0;
    for (int i = 0; i < IMP.vars.n; i++)
        if (IMP.vars.v[i].type == 'R') out[k++] = get_real_named(c, IMP.vars.v[i].name);
    free_instance(c);
    if (last > fmi2Warning) violation(V_WRONG, "a run with a valid stiffness profile was refused");
    return last <= fmi2Warning;
}

static int same_reals(const double *a, const double *b) {
    for (int i = 0, k = 0; i < IMP.vars.n; i++)
        if (IMP.vars.v[i].type == 'R') {
            if (memcmp(&a[k], &b[k], sizeof a[k]) != 0) return 0;
            k++;
        }
    return 1;
}

/* 64 random levels set one variable per call, forward and reverse: accepted, run, and the two orders
 * give the same run bit for bit. */
static void case_profile_64(const void *arg) {
    const Arg *a = arg;
    static Profile p;
    static double r1[VARS_MAX], r2[VARS_MAX];
    profile_rng = PROFILE_SEED;
    profile_random(&p, 64, 0.7, profile_uniform);
    profile_settings(&p, 0);
    if (!profile_run(a->variant, p.settings, p.n_settings, r1)) return;
    profile_settings(&p, 1);
    if (!profile_run(a->variant, p.settings, p.n_settings, r2)) return;
    if (!same_reals(r1, r2)) violation(V_WRONG, "the profile set in reverse order gives another run");
}

/* The rectangle as two levels {eps - 1, 2 - eps} x {1 + a, 1 - b} gives the default run bit for bit. */
static void case_profile_rectangle(const void *arg) {
    const Arg *a = arg;
    const Var *va = vars_find(&IMP.vars, "a"), *vb = vars_find(&IMP.vars, "b"), *ve = vars_find(&IMP.vars, "eps");
    if (!va || !vb || !ve || !va->has_start || !vb->has_start || !ve->has_start) {
        violation(V_WRONG, "the FMU has nLevels but no a, b, eps with start values");
        return;
    }
    static Profile p;
    static double r1[VARS_MAX], r2[VARS_MAX];
    profile_rectangle(&p, va->start, vb->start, ve->start);
    profile_settings(&p, 0);
    if (!profile_run(a->variant, NULL, 0, r1) || !profile_run(a->variant, p.settings, p.n_settings, r2)) return;
    /* nLevels, kLevel[1..2] and levelFraction[1..2] differ by construction: compare the rest */
    for (int i = 0, k = 0; i < IMP.vars.n; i++) {
        const Var *v = &IMP.vars.v[i];
        if (v->type != 'R') continue;
        if (strncmp(v->name, "kLevel[", 7) && strncmp(v->name, "levelFraction[", 14) &&
            memcmp(&r1[k], &r2[k], sizeof r1[k]))
            violation(V_WRONG, "%s: %.17g with the rectangle, %.17g with its two-level profile", v->name, r1[k], r2[k]);
        k++;
    }
}

/* Inconsistent profiles: each value is accepted at its set, the whole refused at
 * fmi2ExitInitializationMode with a message and nothing changed; corrected, it initializes. */
static void case_profile_refused(const void *arg) {
    (void)arg;
    static const struct {
        const char *what;
        int n;
        const char *name;
        double value;
    } BAD[] = {
        {"fractions summing to 0.95", 4, "levelFraction[4]", 0.2},
        {"a level without duration", 4, "levelFraction[2]", 0.0},
        {"a level beyond nLevels", 2, "kLevel[3]", 2.0},
        {"a fraction beyond nLevels", 2, "levelFraction[9]", 0.5},
        {"a while nLevels > 0", 3, "a", 0.2},
        {"eps while nLevels > 0", 3, "eps", 1.5},
        {"kLevel while nLevels = 0", 0, "kLevel[1]", 2.0},
    };
    for (size_t b = 0; b < sizeof BAD / sizeof BAD[0]; b++) {
        const Var *v = vars_find(&IMP.vars, BAD[b].name);
        if (!v) continue;
        fmi2Component c = instantiate(fmi2CoSimulation, "profile");
        if (!c) return;
        CALL("fmi2SetupExperiment", IMP.api.SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
        CALL("fmi2EnterInitializationMode", IMP.api.EnterInitializationMode(c));
        static Profile p;
        p.n = BAD[b].n;
        for (int i = 0; i < p.n; i++) p.value[i] = 1.0, p.fraction[i] = 1.0 / p.n;
        profile_settings(&p, 0);
        if (p.n == 0) p.n_settings = 0;
        for (int i = 0; i < p.n_settings; i++) apply_setting(c, p.settings[i].name, p.settings[i].value);
        const double keep = v->type == 'R' ? get_real_named(c, v->name) : get_integer_named(c, v->name);
        if (apply_setting(c, v->name, BAD[b].value) > fmi2Warning)
            violation(V_WRONG, "profile (%s): %s = %g alone was refused at its set", BAD[b].what, v->name, BAD[b].value);
        char fn[160];
        snprintf(fn, sizeof fn, "fmi2ExitInitializationMode with %s", BAD[b].what);
        MUST_REFUSE(c, fn, IMP.api.ExitInitializationMode(c));
        apply_setting(c, v->name, keep);
        snprintf(fn, sizeof fn, "fmi2ExitInitializationMode after correcting %s", BAD[b].what);
        CALL(fn, IMP.api.ExitInitializationMode(c));
        double t = 0.0;
        if (checked_do_step(c, t, IMP.vars.step_size) > fmi2Warning)
            violation(V_WRONG, "profile (%s): no step after the correction", BAD[b].what);
        free_instance(c);
    }
}

void register_generic_cases(void) {
    char name[200];
    register_case("api: every function with a NULL instance", case_null_instance, NULL);
    register_case("api: types platform and version", case_platform, NULL);
    register_case("instantiate: bad arguments refused", case_instantiate_bad, NULL);
    const Variant *variants = MODEL && MODEL->n_variants ? MODEL->variants : &DEFAULT_VARIANT;
    const int n_variants = MODEL && MODEL->n_variants ? MODEL->n_variants : 1;
    for (int t = 0; t < 2; t++) {
        const fmi2Type type = t == 0 ? fmi2ModelExchange : fmi2CoSimulation;
        if (type == fmi2ModelExchange ? !IMP.vars.me : !IMP.vars.cs) continue;
        const char *T = type_label(type);
        /* the variants (e.g. solvers) matter in Co-Simulation only */
        const int nv = type == fmi2CoSimulation ? n_variants : 1;
        const Variant *vs = type == fmi2CoSimulation ? variants : &DEFAULT_VARIANT;
        if (type == fmi2ModelExchange) {
            register_case("ME: lifecycle, events, directional derivatives, reset", case_me_lifecycle, NULL);
        }
        for (int v = 0; v < nv; v++) {
            if (type == fmi2CoSimulation) {
                snprintf(name, sizeof name, "CS[%s]: lifecycle, reset reproduces the run", vs[v].label);
                register_case(name, case_cs_lifecycle, new_arg(type, &vs[v], NULL, 0));
            }
            snprintf(name, sizeof name, "%s[%s]: FMU state round trip (same and fresh instance)", T, vs[v].label);
            register_case(name, case_state_round_trip, new_arg(type, &vs[v], NULL, 0));
            snprintf(name, sizeof name, "%s[%s]: two serializations of one state are byte-equal (issue 12.5)", T, vs[v].label);
            register_case(name, case_serialization_deterministic, new_arg(type, &vs[v], NULL, 0));
            snprintf(name, sizeof name, "%s[%s]: truncated and corrupted state buffers", T, vs[v].label);
            register_case(name, case_state_buffers, new_arg(type, &vs[v], NULL, 0));
            if (type == fmi2CoSimulation) {
                const double *hs = OPT.quick ? STEPS_QUICK : STEPS;
                const size_t nh = OPT.quick ? sizeof STEPS_QUICK / sizeof STEPS_QUICK[0] : sizeof STEPS / sizeof STEPS[0];
                for (size_t i = 0; i < nh; i++) {
                    if (hs[i] == LONG_STEP)
                        snprintf(name, sizeof name, "CS[%s]: doStep h = 100 default steps", vs[v].label);
                    else
                        snprintf(name, sizeof name, "CS[%s]: doStep h = %g (issue 12.3)", vs[v].label, hs[i]);
                    register_case(name, case_do_step, new_arg(type, &vs[v], NULL, hs[i]));
                }
                snprintf(name, sizeof name, "CS[%s]: output derivatives up to maxOutputDerivativeOrder, the next refused",
                         vs[v].label);
                register_case(name, case_output_derivatives, new_arg(type, &vs[v], NULL, 0));
                snprintf(name, sizeof name, "CS[%s]: doStep at a wrong communication point", vs[v].label);
                register_case(name, case_communication_point, new_arg(type, &vs[v], NULL, 0));
            }
            if (type == fmi2CoSimulation && profile_available()) {
                snprintf(name, sizeof name, "CS[%s]: 64 random stiffness levels, set in either order", vs[v].label);
                register_case(name, case_profile_64, new_arg(type, &vs[v], NULL, 0));
                snprintf(name, sizeof name, "CS[%s]: the rectangle as two stiffness levels, bit for bit", vs[v].label);
                register_case(name, case_profile_rectangle, new_arg(type, &vs[v], NULL, 0));
            }
            /* quick (valgrind): no probes; they run natively and under ASan */
            if (!OPT.quick) register_probes(type, &vs[v]);
        }
        if (type == fmi2CoSimulation && profile_available())
            register_case("CS: inconsistent stiffness profiles refused at fmi2ExitInitializationMode", case_profile_refused,
                          new_arg(type, NULL, NULL, 0));
        snprintf(name, sizeof name, "%s: wrong call order", T);
        register_case(name, case_call_order, new_arg(type, NULL, NULL, 0));
        snprintf(name, sizeof name, "%s: NULL pointers and wrong sizes", T);
        register_case(name, case_null_pointers, new_arg(type, NULL, NULL, 0));
        snprintf(name, sizeof name, "%s: bad value references", T);
        register_case(name, case_bad_references, new_arg(type, NULL, NULL, 0));
        snprintf(name, sizeof name, "%s: setters follow causality, variability, min/max", T);
        register_case(name, case_setters, new_arg(type, NULL, NULL, 0));
        snprintf(name, sizeof name, "%s: a refused multi-element set leaves the model unchanged (issue 12.7)", T);
        register_case(name, case_refused_set_keeps, new_arg(type, NULL, NULL, 0));
        snprintf(name, sizeof name, "%s: instantiate/free and FMU-state cycles, memory balance", T);
        register_case(name, case_memory_cycles, new_arg(type, NULL, NULL, 0));
    }
    for (int v = 0; IMP.vars.me && IMP.vars.cs && v < n_variants; v++) {
        snprintf(name, sizeof name, "ME+CS[%s]: a state of one FMU type on an instance of the other (issue 12.1)",
                 variants[v].label);
        register_case(name, case_cross_type_state, new_arg(fmi2CoSimulation, &variants[v], NULL, 0));
    }
    if (IMP.vars.cs && MODEL && MODEL->n_variants > 1)
        register_case("CS: a state of one variant on an instance of another", case_cross_variant_state, NULL);
    if (IMP.vars.cs) register_case("CS: two instances in two threads match sequential runs", case_threads, NULL);
    register_trust_cases();
}
