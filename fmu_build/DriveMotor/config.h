/* DriveMotor: DC motor at constant armature voltage, speed in, torque out:
 *   L di/dt = U - R i - kt w,   tau = kt i.
 * This file is the model's half of fmu_build/common/model_api.h. */
#ifndef DRIVEMOTOR_CONFIG_H
#define DRIVEMOTOR_CONFIG_H

#define MODEL_IDENTIFIER DriveMotor
#define MODEL_IDENTIFIER_STRING "DriveMotor"
#define MODEL_GUID "{8d2e4c17-5b3a-4f69-a0c2-2388099c6c0e}"
#define N_STATES 1
#define N_EVENT_INDICATORS 0
#define MODEL_PARTIALS "none"
#define MODEL_HAS_INPUT_DERIVATIVES 1
/* the model bounds the time and the states an importer may set */
#define MODEL_HAS_RANGE_CHECKS 1

typedef enum {
    vr_time = 0,
    vr_i = 1,
    vr_der_i = 2,
    vr_w = 3,
    vr_tau = 4,
    vr_U = 5,
    vr_R = 6,
    vr_L = 7,
    vr_kt = 8,
    vr_i_start = 9,
    N_VALUE_REFERENCES = 10
} ValueReference;

/* FIELD(type, name, array dimensions): every member is part of the FMU state. */
#define MODEL_FIELDS(FIELD)                                                                         \
    FIELD(double, U, ) FIELD(double, R, ) FIELD(double, L, ) FIELD(double, kt, )                    \
    /* input, its derivative for the next step only, and the time they refer to */                  \
    FIELD(double, w, ) FIELD(double, dw, ) FIELD(double, t_input, )                                 \
    /* the state and its start value (a parameter: importers such as libcosim                       \
     * set start values of parameters and inputs only) */                                           \
    FIELD(double, i, ) FIELD(double, i_start, ) FIELD(double, time, )

#endif
