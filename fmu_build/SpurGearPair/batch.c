/* The batch entry point (batch.h): the plumbing's own fmi2DoStep and value
 * readers in a C loop, so that its results are those of an importer's
 * doStep(T) per period bit for bit, with the same checks and messages. */
#include "batch.h"

#include <stdint.h>

#include "model_api.h"

static const char FN[] = "spurgear_run_periods";
static const double TWO_PI = 6.283185307179586476925286766559;

/* Read right after each period, in the order of SpurGearPeriod. */
static const fmi2ValueReference RECORD_REALS[6] = {vr_X, vr_V, vr_Xmin, vr_Xmax, vr_tanLog, vr_tContact};
static const fmi2ValueReference RECORD_INTEGERS[2] = {vr_nContact, vr_nGrazing};

static fmi2Status read_record(fmi2Component c, SpurGearPeriod *record) {
    double r[6];
    fmi2Integer k[2] = {0, 0};
    const fmi2Status real_status = fmi2GetReal(c, RECORD_REALS, 6, r);
    if (real_status > fmi2Warning) return real_status;
    const fmi2Status integer_status = fmi2GetInteger(c, RECORD_INTEGERS, 2, k);
    if (integer_status > fmi2Warning) return integer_status;
    *record = (SpurGearPeriod){r[0], r[1], r[2], r[3], r[4], r[5], (int32_t)k[0], (int32_t)k[1]};
    return real_status > integer_status ? real_status : integer_status;
}

fmi2Status spurgear_run_periods(fmi2Component c, int64_t n_periods, SpurGearPeriod *out, size_t capacity,
                                int64_t *n_done) {
    fmi2Status status = fmu_check_step_allowed(c, FN);
    if (status != fmi2OK) return status;
    if (!n_done) return fmu_refuse(c, FN, "n_done is a null pointer");
    *n_done = 0;
    if (n_periods < 0)
        return fmu_refuse(c, FN, "n_periods = %lld is outside the allowed range: >= 0", (long long)n_periods);
    if ((uint64_t)n_periods > capacity)
        return fmu_refuse(c, FN, "n_periods = %lld exceeds the capacity of out, %zu records", (long long)n_periods,
                          capacity);
    if (n_periods > 0 && !out) return fmu_refuse(c, FN, "out is a null pointer");
    static const fmi2ValueReference TIMING[2] = {vr_time, vr_Omega};
    double time_omega[2];
    status = fmi2GetReal(c, TIMING, 2, time_omega);
    if (status != fmi2OK) return status;
    const double T = TWO_PI / time_omega[1];
    static const fmi2ValueReference TIME = vr_time;
    for (int64_t i = 0; i < n_periods; i++) {
        double now = 0.0; /* set by fmi2GetReal; initialised for compilers that cannot see that (mingw LTO) */
        status = fmi2GetReal(c, &TIME, 1, &now); /* the FMU's own time: no drift from summing T */
        if (status == fmi2OK) status = fmi2DoStep(c, now, T, fmi2True);
        if (status != fmi2OK) return status;
        status = read_record(c, &out[i]);
        if (status <= fmi2Warning) *n_done = i + 1;
        if (status != fmi2OK) return status;
    }
    return fmi2OK;
}
