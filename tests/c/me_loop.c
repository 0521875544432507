#include "me_loop.h"

#include <math.h>
#include <string.h>

enum { MAX_STATES = 64, MAX_EVENT_ITERATIONS = 100 };

static void check_finite_array(const char *fn, fmi2Status s, const double *x, size_t n) {
    if (s > fmi2Warning) return;
    for (size_t i = 0; i < n; i++)
        if (!isfinite(x[i])) {
            violation(V_NONFINITE, "%s returned %s with element %zu = %g", fn, status_name(s), i, x[i]);
            return;
        }
}

int me_event_iteration(fmi2Component c, double time, fmi2EventInfo *info) {
    for (int i = 0; i < MAX_EVENT_ITERATIONS; i++) {
        memset(info, 0, sizeof *info);
        if (CALL("fmi2NewDiscreteStates", IMP.api.NewDiscreteStates(c, info)) > fmi2Warning) return -1;
        if (info->nextEventTimeDefined && !(isfinite(info->nextEventTime) && info->nextEventTime > time)) {
            violation(info->nextEventTime != info->nextEventTime ? V_NONFINITE : V_WRONG,
                      "fmi2NewDiscreteStates at time %.17g returned the next event time %.17g", time,
                      info->nextEventTime);
            return -1;
        }
        if (!info->newDiscreteStatesNeeded) return 0;
    }
    violation(V_WRONG, "the event iteration at time %.17g did not settle in %d iterations", time,
              MAX_EVENT_ITERATIONS);
    return -1;
}

fmi2Status me_run(fmi2Component c, double t0, double t_end, double h) {
    const size_t nx = (size_t)IMP.vars.n_states, nz = (size_t)IMP.vars.n_events;
    if (nx > MAX_STATES || nz > MAX_STATES) return fmi2OK;
    double x[MAX_STATES], dx[MAX_STATES], z[MAX_STATES], z_prev[MAX_STATES];
    fmi2EventInfo info;
    fmi2Status s;
    if (me_event_iteration(c, t0, &info)) return fmi2Error;
    if ((s = CALL("fmi2EnterContinuousTimeMode", IMP.api.EnterContinuousTimeMode(c))) > fmi2Warning) return s;
    s = CALL("fmi2GetEventIndicators", IMP.api.GetEventIndicators(c, z_prev, nz));
    check_finite_array("fmi2GetEventIndicators", s, z_prev, nz);
    if (s > fmi2Warning) return s;
    double t = t0;
    while (t < t_end) {
        double step = fmin(h, t_end - t);
        const int time_event = info.nextEventTimeDefined && info.nextEventTime <= t + step;
        if (time_event) step = info.nextEventTime - t;
        if ((s = CALL("fmi2GetContinuousStates", IMP.api.GetContinuousStates(c, x, nx))) > fmi2Warning) return s;
        check_finite_array("fmi2GetContinuousStates", s, x, nx);
        if ((s = CALL("fmi2GetDerivatives", IMP.api.GetDerivatives(c, dx, nx))) > fmi2Warning) return s;
        check_finite_array("fmi2GetDerivatives", s, dx, nx);
        const double t_next = time_event ? info.nextEventTime : t + step;
        /* the importer's own limit: a step below the time's resolution */
        if (!(t_next > t)) break;
        for (size_t i = 0; i < nx; i++) x[i] += step * dx[i];
        t = t_next;
        if ((s = CALL("fmi2SetTime", IMP.api.SetTime(c, t))) > fmi2Warning) return s;
        if ((s = CALL("fmi2SetContinuousStates", IMP.api.SetContinuousStates(c, x, nx))) > fmi2Warning) return s;
        s = CALL("fmi2GetEventIndicators", IMP.api.GetEventIndicators(c, z, nz));
        if (s > fmi2Warning) return s;
        check_finite_array("fmi2GetEventIndicators", s, z, nz);
        fmi2Boolean enter = fmi2False, terminate = fmi2False;
        if ((s = CALL("fmi2CompletedIntegratorStep", IMP.api.CompletedIntegratorStep(c, fmi2True, &enter, &terminate))) >
            fmi2Warning)
            return s;
        int crossed = 0;
        for (size_t i = 0; i < nz; i++) crossed |= (z[i] > 0.0) != (z_prev[i] > 0.0);
        if (crossed || time_event || enter) {
            if ((s = CALL("fmi2EnterEventMode", IMP.api.EnterEventMode(c))) > fmi2Warning) return s;
            if (me_event_iteration(c, t, &info)) return fmi2Error;
            if ((s = CALL("fmi2EnterContinuousTimeMode", IMP.api.EnterContinuousTimeMode(c))) > fmi2Warning) return s;
            s = CALL("fmi2GetEventIndicators", IMP.api.GetEventIndicators(c, z, nz));
            if (s > fmi2Warning) return s;
        }
        memcpy(z_prev, z, nz * sizeof z[0]);
        if (terminate) break;
    }
    check_reals_finite(c, "the Model Exchange run");
    return fmi2OK;
}
