/* Helpers a model folder may use for what every model writes alike: the
 * refusal message "name = value is outside the allowed range: allowed", the
 * checks of an input derivative, and a periodic clock (whole periods plus an
 * offset, snapped onto period starts and one switch inside the period, so
 * that event times stay exact over long runs and importers' accumulated
 * communication points land on them). Header only. */
#ifndef FMU_MODEL_HELPERS_H
#define FMU_MODEL_HELPERS_H

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>

/* In a function with 'char *msg, int len' that returns the message or NULL. */
#define MODEL_REFUSE(cond, name, value, allowed)                                                \
    do {                                                                                        \
        if (cond) {                                                                             \
            snprintf(msg, (size_t)len, "%s = %.17g is outside the allowed range: %s", name,      \
                     (double)(value), allowed);                                                 \
            return msg;                                                                         \
        }                                                                                       \
    } while (0)

typedef struct {
    const char *name;
    double value;
} NamedValue;

/* NULL when every value is finite, else the refusal of the first that is not. */
static inline const char *model_refuse_nonfinite(const NamedValue *values, size_t n, char *msg, int len) {
    for (size_t k = 0; k < n; k++) MODEL_REFUSE(!isfinite(values[k].value), values[k].name, values[k].value, "a finite number");
    return NULL;
}

/* 0 when a first-order derivative of 'input' may be set to 'value', else 1 with the refusal in msg. */
static inline int model_refuse_input_derivative(const char *input, int order, double value, char *msg, int len) {
    if (order != 1) {
        snprintf(msg, (size_t)len, "order = %d is outside the allowed range: 1 (maxInputDerivativeOrder)", order);
        return 1;
    }
    if (!isfinite(value)) {
        snprintf(msg, (size_t)len, "der(%s) = %.17g is outside the allowed range: a finite number", input, value);
        return 1;
    }
    return 0;
}

/* 'offset' snapped onto 0 (carrying into the next period), the switch or T within 'slack'. */
static inline void periodic_snap(double T, double switch_offset, double slack, double *whole, double *offset) {
    if (*offset >= T - slack) {
        *whole += 1.0;
        *offset = 0.0;
    } else if (*offset < slack) {
        *offset = 0.0;
    } else if (fabs(*offset - switch_offset) < slack) {
        *offset = switch_offset;
    }
}

/* Relative slack under which a time counts as lying on a period start or the switch. */
static inline double periodic_slack(double time, double T) { return 16.0 * DBL_EPSILON * fmax(fabs(time), T); }

/* time -> whole periods n and offset in [0, T) */
static inline void periodic_split(double time, double T, double switch_offset, int64_t *n, double *offset) {
    double whole = floor(time / T);
    *offset = time - whole * T;
    periodic_snap(T, switch_offset, periodic_slack(time, T), &whole, offset);
    *n = (int64_t)whole;
}

/* The end of a step of length h from (n0, offset0), taken relative to the clock's own time so that
 * whole periods land exactly on period starts. */
static inline void periodic_step_end(int64_t n0, double offset0, double h, double T, double switch_offset,
                                     int64_t *n_end, double *offset_end) {
    const double ahead = offset0 + h;
    double whole = floor(ahead / T);
    *offset_end = ahead - whole * T;
    periodic_snap(T, switch_offset, periodic_slack(ahead, T), &whole, offset_end);
    *n_end = n0 + (int64_t)whole;
}

#endif
