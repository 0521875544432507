/* The version-neutral instance of an FMU (after the Modelica Association's
 * Reference-FMUs, whose model.c/fmi2Functions.c/fmi3Functions.c split this
 * follows): the state machine and its FMI 2.0 and FMI 3.0 state tables, the
 * argument and state checks, value access through the model's variable table
 * (atomic sets: copy, validate, commit), FMU states with a magic word and the
 * GUID and their serialization, directional and adjoint derivatives, the
 * Model Exchange calls and the Co-Simulation step with its refusals.
 *
 * The adapters common/fmi2Functions.c and common/fmi3Functions.c translate
 * their version's entry points onto these functions and nothing more: each
 * passes its own function name (every message names the entry point the
 * importer called) and maps FmuStatus onto its status type (the numbers are
 * the same in both versions). Nothing here includes an FMI header. */
#ifndef FMU_INSTANCE_H
#define FMU_INSTANCE_H

#include <stddef.h>

#include "model_api.h"

/* fmi2Status and fmi3Status have these values. */
typedef enum { FMU_OK = 0, FMU_WARNING = 1, FMU_DISCARD = 2, FMU_ERROR = 3, FMU_FATAL = 4 } FmuStatus;

/* fmi2Type's values (fmi2ModelExchange, fmi2CoSimulation); also what a
 * serialized FMU state records. */
typedef enum { FMU_MODEL_EXCHANGE = 0, FMU_CO_SIMULATION = 1 } FmuInterface;

/* The modes of an instance. Step Complete is FMI 3.0's Step Mode; Event Mode
 * is also FMI 3.0 Co-Simulation's (an instance instantiated with
 * eventModeUsed); Step Failed is where an fmi2DoStep/fmi3DoStep that returned
 * Discard (the state left the model's range) leaves the instance: getters,
 * status, FMU states and Terminate only. */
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

typedef enum {
    FOR_ME = 1,
    FOR_CS = 2,
    FOR_BOTH = FOR_ME | FOR_CS,
} Interfaces;

/* One row of a state table: the entry point's name, the modes in which it may
 * be called and the interfaces it belongs to. */
typedef struct {
    const char *name;
    ModelState allowed;
    Interfaces interfaces;
} CallRule;

typedef struct Instance Instance;

/* The adapter's logger: one finished message at status and category. */
typedef void (*InstanceLogger)(const Instance *c, FmuStatus status, const char *category, const char *message);

struct Instance {
    InstanceLogger logger;
    const CallRule *step_rule; /* the adapter's DoStep row, for fmu_check_step_allowed */
    char *name;
    FmuInterface type;
    int fmi_version; /* 2 or 3: the wording of value types in messages */
    int logging;
    ModelState state;
    ModelData m;
    void *work;
    double start_time;
    /* FMI 3.0 Co-Simulation: Event Mode may be entered, and fmi3DoStep may stop at the first event */
    int event_mode_used;
    int early_return_allowed;
};

/* ------------------------------------------------------------- messages */

void inst_log(const Instance *c, FmuStatus status, const char *category, const char *fmt, ...);
/* Logs "fn: message" at error level in logStatusError; FMU_ERROR. */
FmuStatus inst_refuse(const Instance *c, const char *fn, const char *fmt, ...);
const char *inst_state_name(ModelState s);

/* NULL when the call is allowed on this instance now, else the refusal. */
const char *inst_call_refusal(const Instance *c, const CallRule *rule, char *msg, size_t len);

/* Every entry point of an adapter starts here with its own table's row: a null
 * instance or a call the table does not allow (wrong interface, wrong mode) is
 * an error, never undefined behaviour. */
#define INST_ENTER(c, rule, STATUS)                                                                 \
    Instance *inst = (Instance *)(c);                                                               \
    if (!inst) return (STATUS)FMU_ERROR;                                                            \
    {                                                                                               \
        char refusal_[160];                                                                         \
        if (inst_call_refusal(inst, (rule), refusal_, sizeof refusal_))                             \
            return (STATUS)inst_refuse(inst, (rule)->name, "%s", refusal_);                         \
    }

/* A null pointer argument: refused with its name. */
#define INST_NEED(ptr, STATUS, fn, what)                                                            \
    if ((ptr) == NULL) return (STATUS)inst_refuse(inst, fn, "%s is a null pointer", what);

/* ------------------------------------------------------------ life cycle */

/* A new instance: `size` bytes (>= sizeof(Instance), an adapter keeps its
 * callbacks after the Instance) copied from `prototype` (logger, step_rule,
 * type, fmi_version, logging, the event-mode flags and the adapter's part
 * filled in, name pointing at the importer's string), with its own copy of the
 * name, the model's defaults and its work space, in Instantiated; or NULL,
 * after logging the refusal through the prototype. */
Instance *inst_create(size_t size, const Instance *prototype, const char *fn);
void inst_free(Instance *c);
FmuStatus inst_setup(Instance *c, const char *fn, int tolerance_defined, double tolerance, double start_time);
FmuStatus inst_enter_initialization(Instance *c);
FmuStatus inst_exit_initialization(Instance *c, const char *fn);
FmuStatus inst_terminate(Instance *c);
FmuStatus inst_reset(Instance *c);

/* ------------------------------------------------------- get and set */

const char *inst_variable_name(unsigned vr);
/* One Real; FMU_OK, FMU_WARNING (beyond the double range, logged) or FMU_ERROR (refused, logged). */
FmuStatus inst_get_real(Instance *c, const char *fn, unsigned vr, double *value);
FmuStatus inst_get_integer(Instance *c, const char *fn, unsigned vr, int *value);
/* Real (reals) or Integer (integers) values, the whole call on a copy: every
 * element checked, the copy validated once, committed only then. */
FmuStatus inst_set_values(Instance *c, const char *fn, VariableType type, const unsigned vr[], size_t nvr,
                          const double *reals, const int *integers);

/* ---------------------------------------------------------- FMU states */

FmuStatus inst_get_state(Instance *c, const char *fn, void **state);
FmuStatus inst_set_state(Instance *c, const char *fn, void *state);
FmuStatus inst_free_state(Instance *c, const char *fn, void **state);
FmuStatus inst_serialized_size(Instance *c, const char *fn, void *state, size_t *size);
FmuStatus inst_serialize(Instance *c, const char *fn, void *state, unsigned char *out, size_t size);
FmuStatus inst_deserialize(Instance *c, const char *fn, const unsigned char *in, size_t size, void **state);

/* ------------------------------------------------------- derivatives */

/* sensitivity[i] = sum_j d unknown_i / d known_j seed[j] */
FmuStatus inst_directional(Instance *c, const char *fn, const unsigned unknowns[], size_t n_unknowns,
                           const unsigned knowns[], size_t n_knowns, const double seed[], double sensitivity[]);
/* sensitivity[j] = sum_i seed[i] d unknown_i / d known_j (FMI 3.0 adjoint) */
FmuStatus inst_adjoint(Instance *c, const char *fn, const unsigned unknowns[], size_t n_unknowns,
                       const unsigned knowns[], size_t n_knowns, const double seed[], double sensitivity[]);

/* ------------------------------------------------------ Model Exchange */

FmuStatus inst_update_discrete_states(Instance *c, EventUpdate *update);
FmuStatus inst_set_time(Instance *c, const char *fn, double time);
FmuStatus inst_set_states(Instance *c, const char *fn, const double x[], size_t nx);
FmuStatus inst_get_derivatives(Instance *c, const char *fn, double dx[], size_t nx);
FmuStatus inst_get_event_indicators(Instance *c, const char *fn, double z[], size_t nz);
FmuStatus inst_get_states(Instance *c, const char *fn, double x[], size_t nx);
FmuStatus inst_get_nominals(Instance *c, const char *fn, double nominals[], size_t nx);

/* ------------------------------------------------------ Co-Simulation */

FmuStatus inst_set_input_derivatives(Instance *c, const char *fn, const unsigned vr[], size_t nvr,
                                     const int order[], const double value[]);
FmuStatus inst_get_output_derivatives(Instance *c, const char *fn, const unsigned vr[], size_t nvr,
                                      const int order[], double value[]);
/* Advances by h from the model's time t. stop_at_event (FMI 3.0 early
 * return): the step ends at the first event inside it (a contact change, a
 * stiffness switch; models that define MODEL_HAS_STEP_EVENTS), *event then
 * tells whether it stopped at one (MODEL_EVENT_EARLY: the model's time is the
 * event's) or an event lies exactly at its end (MODEL_EVENT_AT_END). */
FmuStatus inst_do_step(Instance *c, const char *fn, double t, double h, int stop_at_event, int *event);

#endif
