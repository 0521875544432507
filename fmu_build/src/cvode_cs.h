/* CVODE Co-Simulation integrator: the FMU's own variable-step path. */
#ifndef SPURGEAR_CVODE_CS_H
#define SPURGEAR_CVODE_CS_H

#include "model.h"

typedef struct CvodeSolver CvodeSolver;

/* Allocates everything once; returns NULL with a message on failure. */
CvodeSolver *cvode_solver_create(char *msg, int len);
void cvode_solver_free(CvodeSolver *s);

/* Tolerances are read from the model when the step starts. */
int cvode_advance(CvodeSolver *s, ModelData *m, int64_t n_end, double offset_end, char *msg, int len);

#endif
