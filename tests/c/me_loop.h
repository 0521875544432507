/* A Model Exchange importer loop (explicit Euler with event handling), shared
 * by the harness and the fuzzer. */
#ifndef CTEST_ME_LOOP_H
#define CTEST_ME_LOOP_H

#include "importer.h"

/* Event iteration in Event Mode; returns 0 when it settled, checks the rule
 * on nextEventTime (finite and after 'time'). */
int me_event_iteration(fmi2Component c, double time, fmi2EventInfo *info);
/* From Event Mode right after initialization (or any event), integrates to
 * t_end with steps of at most h. Returns the status of the first refused
 * call, or fmi2OK. */
fmi2Status me_run(fmi2Component c, double t0, double t_end, double h);

#endif
