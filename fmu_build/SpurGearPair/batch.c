/* The batch entry point (batch.h): plain FMI calls in a C loop, so that its
 * results are those of an importer's doStep(T) per period, bit for bit. */
#include "batch.h"

#include "config.h"

static const double TWO_PI = 6.283185307179586476925286766559;

fmi2Status spurgear_run_periods(fmi2Component c, int64_t n_periods, SpurGearPeriod *out, size_t capacity,
                                int64_t *n_done) {
    if (!c || !out || !n_done || n_periods < 0 || (uint64_t)n_periods > capacity) return fmi2Error;
    *n_done = 0;
    static const fmi2ValueReference timing[2] = {vr_time, vr_Omega};
    static const fmi2ValueReference reals[6] = {vr_X, vr_V, vr_Xmin, vr_Xmax, vr_tanLog, vr_time};
    static const fmi2ValueReference integers[2] = {vr_nContact, vr_nGrazing};
    double now_omega[2];
    fmi2Status status = fmi2GetReal(c, timing, 2, now_omega);
    if (status != fmi2OK) return status;
    const double T = TWO_PI / now_omega[1];
    double now = now_omega[0];
    for (int64_t i = 0; i < n_periods; i++) {
        status = fmi2DoStep(c, now, T, fmi2True);
        if (status != fmi2OK) return status;
        double r[6];
        fmi2Integer k[2];
        status = fmi2GetReal(c, reals, 6, r);
        if (status == fmi2OK) status = fmi2GetInteger(c, integers, 2, k);
        if (status != fmi2OK) return status;
        out[i] = (SpurGearPeriod){r[0], r[1], r[2], r[3], r[4], (int32_t)k[0], (int32_t)k[1]};
        now = r[5]; /* the FMU's own time: no drift from summing T */
        *n_done = i + 1;
    }
    return fmi2OK;
}
