/* The contract between the generic FMI plumbing (fmu_build/common/: instance.c and the FMI 2.0 and 3.0 adapters) and a
 * model folder (fmu_build/<Model>/), in the shape of the Modelica Association's
 * Reference-FMUs: the plumbing owns the FMI entry points, the state machine,
 * the argument checks, value access through the model's variable table and
 * FMU-state handling; the model owns its data, equations, events, outputs,
 * partial derivatives and Co-Simulation step. fmu_build/README.md describes
 * every item. */
#ifndef FMU_MODEL_API_H
#define FMU_MODEL_API_H

#include <stddef.h>
#include <stdint.h>

/* The model's config.h defines MODEL_IDENTIFIER, MODEL_GUID, N_STATES,
 * N_EVENT_INDICATORS, N_VALUE_REFERENCES, its value-reference enum, the
 * X-macro MODEL_FIELDS(FIELD) listing every member of the model data and
 * MODEL_PARTIALS (a sentence naming the available partial derivatives). */
#include "config.h"

/* The model data: one struct, generated from the model's field list so that
 * the FMU-state serializer packs exactly these members and nothing else. */
#define MODEL_DECLARE_FIELD(type, name, dims) type name dims;
typedef struct {
    MODEL_FIELDS(MODEL_DECLARE_FIELD)
} ModelData;

typedef enum { VAR_REAL, VAR_INTEGER } VariableType;

typedef enum {
    ACCESS_READ,        /* computed or a state/output: read only */
    ACCESS_BEFORE_INIT, /* parameter or start value: settable until initialization ends */
    ACCESS_INPUT        /* input: settable in every mode after instantiation */
} VariableAccess;

/* One row of the model's variable table, indexed by value reference. A
 * stored variable names its member's offset (a double for Real, an int for
 * Integer); a computed one has VAR_COMPUTED and is read by
 * model_get_computed_real. */
typedef struct {
    const char *name;
    VariableType type;
    VariableAccess access;
    ptrdiff_t offset;
} ModelVariable;

#define VAR_COMPUTED ((ptrdiff_t)-1)
#define VAR_AT(field) ((ptrdiff_t)offsetof(ModelData, field))

extern const ModelVariable model_variables[N_VALUE_REFERENCES];

/* ------------------------------------------------------------ life cycle */

void model_set_defaults(ModelData *m);
/* NULL when the data are acceptable, else a message naming the variable, its
 * value and the allowed range, written into msg. */
const char *model_validate(const ModelData *m, char *msg, int len);
#ifdef MODEL_HAS_JOINT_CHECKS
/* A model whose config.h defines MODEL_HAS_JOINT_CHECKS has parameters that
 * are valid only together (an importer sets them one by one, in any order,
 * and Reals and Integers in separate calls): model_validate checks each on
 * its own at every set, this the combination, at fmi2ExitInitializationMode
 * (refused there with the message; the instance stays in Initialization Mode
 * so the importer can correct them). NULL or the message. */
const char *model_validate_joint(const ModelData *m, char *msg, int len);
#endif
/* Consistency of a restored FMU state beyond model_validate, field by field
 * (continuous states finite and in range, counters and indices in range,
 * discrete state against the continuous one, diagnostics): NULL or the
 * problem. states_ahead: the state was taken in Model Exchange's Event or
 * Continuous-Time Mode, where the importer's fmi2SetContinuousStates may have
 * moved the continuous states ahead of the discrete ones (they catch up at the
 * next fmi2NewDiscreteStates), so the two need not agree; every state the FMU
 * produced must pass. */
const char *model_check_restored(const ModelData *m, int states_ahead);
/* Derived discrete state from the parameters and start values at start_time. */
void model_initialize(ModelData *m, double start_time);
/* The importer's tolerance from fmi2SetupExperiment (> 0 and finite), a hint:
 * NULL when applied (or not used), else a message saying to what the model
 * clamped it (the plumbing logs it and returns fmi2Warning). Never leaves the
 * data in a state model_validate refuses. */
const char *model_apply_tolerance(ModelData *m, double tolerance, char *msg, int len);

double model_get_time(const ModelData *m);
void model_set_time(ModelData *m, double time);
#ifdef MODEL_HAS_RANGE_CHECKS
/* A model whose config.h defines MODEL_HAS_RANGE_CHECKS bounds the time and
 * the continuous states an importer may set: NULL if the model can represent
 * this time (fmi2SetupExperiment, fmi2SetTime) or accepts these states
 * (fmi2SetContinuousStates), else a message. Without it every finite value
 * is accepted. */
const char *model_check_time(const ModelData *m, double time, char *msg, int len);
const char *model_check_states(const double x[], char *msg, int len);
#endif

/* --------------------------------------------------------------- values */

/* A computed Real (vr of a row with VAR_COMPUTED); cosimulation tells the
 * model which interface the instance serves. Returns 0 if vr is not one. */
int model_get_computed_real(const ModelData *m, int cosimulation, unsigned vr, double *value);
/* d unknown / d known at the current point (directional derivatives); 0 if
 * the pair is not provided (MODEL_PARTIALS says which are). */
int model_partial_derivative(const ModelData *m, unsigned unknown, unsigned known, double *value);

/* ------------------------------------------------------- Model Exchange */

void model_get_states(const ModelData *m, double x[]);
void model_set_states(ModelData *m, const double x[]);
void model_get_derivatives(const ModelData *m, double dx[]);
void model_get_event_indicators(const ModelData *m, double z[]);

typedef struct {
    int changed;             /* a discrete state changed */
    int next_event_defined;  /* next_event_time is the next time event */
    double next_event_time;
    char note[160];          /* what changed, for the logEvents category */
} EventUpdate;

/* fmi2NewDiscreteStates: update the discrete states at the current time. */
void model_update_discrete_states(ModelData *m, EventUpdate *update);

/* -------------------------------------------------------- Co-Simulation */

/* Per-instance work space that is not part of the FMU state (integrator
 * memory, coefficient caches). NULL with a message on failure. */
void *model_workspace_create(int cosimulation, char *msg, int len);
void model_workspace_free(void *work);
/* Refresh caches after parameters or the restored state changed. */
void model_workspace_prepare(void *work, const ModelData *m);
/* What model_do_step reports. */
enum {
    MODEL_STEP_OK = 0,
    /* refused (the data untouched: the instance stays usable) or failed (the
     * plumbing enters the Error state); msg says why */
    MODEL_STEP_ERROR = 1,
    /* the state left the model's allowed range (an unbounded response): the
     * model stopped where it left, set its time there and its 'unbounded'
     * output; the plumbing returns fmi2Discard and enters StepFailed
     * (fmi2Terminated true, fmi2LastSuccessfulTime that time, getters work,
     * fmi2DoStep refused) */
    MODEL_STEP_DISCARD = 2
};

/* Advance by h >= 0 from the model's time: MODEL_STEP_OK, or another
 * MODEL_STEP_* with a message. */
int model_do_step(ModelData *m, void *work, double h, char *msg, int len);

#ifdef MODEL_HAS_INPUT_DERIVATIVES
/* A model whose config.h defines MODEL_HAS_INPUT_DERIVATIVES takes input
 * derivatives (fmi2SetRealInputDerivatives, canInterpolateInputs): the
 * derivative of order 'order' of input vr at the current time; 0, or nonzero
 * with a message naming what was refused. */
int model_set_input_derivative(ModelData *m, unsigned vr, int order, double value, char *msg, int len);
#endif

#ifdef MODEL_HAS_STEP_DIAGNOSTICS
/* A model whose config.h defines MODEL_HAS_STEP_DIAGNOSTICS reports outputs
 * over the last doStep (extremes, step Jacobian): fmi2DoStep with h = 0,
 * which leaves the state bit for bit as it is, calls this so that those
 * outputs describe that zero-length step (identity Jacobian, extremes at the
 * current state) and not the step before it. */
void model_reset_step_diagnostics(ModelData *m);
#endif

#ifdef MODEL_HAS_OUTPUT_DERIVATIVES
/* A model whose config.h defines MODEL_HAS_OUTPUT_DERIVATIVES serves
 * fmi2GetRealOutputDerivatives (Co-Simulation, maxOutputDerivativeOrder >= 1):
 * d^order/dt^order of output vr at the current time into *value; 0, or
 * nonzero with a message naming what was refused (an order or a value
 * reference it does not provide). The plumbing refuses a non-finite value. */
int model_get_output_derivative(const ModelData *m, unsigned vr, int order, double *value, char *msg, int len);
#endif

/* What model_do_step_until_event reports in *event (below). */
enum { MODEL_EVENT_EARLY = 1, MODEL_EVENT_AT_END = 2 };
#ifdef MODEL_HAS_STEP_EVENTS
/* A model whose config.h defines MODEL_HAS_STEP_EVENTS has events inside a
 * Co-Simulation step (contact changes, stiffness switches) and serves FMI 3.0's
 * early return: like model_do_step, but the step ends at the first event after
 * the model's time and before time + h; *event = MODEL_EVENT_EARLY when it
 * stopped at one (the model's time is then the event's, its discrete state the
 * one after the event), MODEL_EVENT_AT_END when it reached time + h and an event
 * (a stiffness switch) lies exactly there, else 0. A step that meets no event
 * before its end is bit for bit model_do_step's. */
int model_do_step_until_event(ModelData *m, void *work, double h, int *event, char *msg, int len);
#endif

/* ------------------------------------------ optional non-FMI entry points */

/* For a model's own exported functions beside the FMI ones (e.g.
 * SpurGearPair/batch.h, an FMI 2.0 extension), so they check and report like
 * every FMI entry point; c is the FMI instance (fmi2Component), the result an
 * FMI status (0 = OK, 3 = Error, as fmi2Status and fmi3Status): OK if
 * DoStep may be called on c now, else Error with the message DoStep would
 * log, under the name fn. */
int fmu_check_step_allowed(void *c, const char *fn);
/* Logs "fn: message" (printf-style) as an error of instance c; Error (3). */
int fmu_refuse(void *c, const char *fn, const char *fmt, ...);

#endif
