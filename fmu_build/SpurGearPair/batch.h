/* Optional batch entry point of SpurGearPair, exported beside the FMI 2.0
 * functions (tools that do not know it are unaffected): advances a
 * Co-Simulation instance by whole excitation periods in one call, with the
 * same fmi2DoStep(T) per period an importer would make, and writes what a
 * Poincare-map study reads after each period into the caller's buffer. */
#ifndef SPURGEAR_BATCH_H
#define SPURGEAR_BATCH_H

#include <stddef.h>
#include <stdint.h>

#include "fmi2Functions.h"

/* One record per period, read right after that period's doStep: 56 bytes,
 * six doubles then two int32, no padding. */
typedef struct {
    double X, V;        /* Poincare point at the period's end */
    double Xmin, Xmax;  /* extremes of X over the period */
    double tanLog;      /* log growth of the tangent vector over the period (Lyapunov increment) */
    double tContact;    /* time of the last contact change since initialization */
    int32_t nContact;   /* contact changes since initialization */
    int32_t nGrazing;   /* grazings since initialization */
} SpurGearPeriod;

/* Advances by n_periods periods T = 2 pi / Omega (one fmi2DoStep(t, T) each,
 * t the FMU's time), writing out[0 .. n_periods-1]; *n_done receives the
 * number of records written. Returns fmi2OK; or the first status other than
 * fmi2OK of a doStep or of reading a record (its message logged as usual;
 * a record read with fmi2Warning, a non-finite output, is written and ends
 * the call); or fmi2Error with a message for a null instance, pointer, a
 * Model Exchange instance, a call outside StepComplete, n_periods < 0 or
 * capacity < n_periods. */
FMI2_Export fmi2Status spurgear_run_periods(fmi2Component c, int64_t n_periods, SpurGearPeriod *out,
                                            size_t capacity, int64_t *n_done);

#endif
