/* Shared FMI 2.0 co-simulation boilerplate for the inertest models.
 *
 * Every model variable lives in one value-reference space: reals in m->r[vr], integers and
 * booleans in m->iv[vr]. The table (names, types, causalities, start values) is generated
 * from the model's modelDescription.xml by rigs/fmu/build.py into "model_vars.h".
 *
 * A model file provides only its physics:
 *   size_t model_state_size(void);                       size of its private state struct
 *   int    model_init(Instance *m);                      at fmi2ExitInitializationMode
 *   int    model_step(Instance *m, double t, double h);  fmi2DoStep from t to t + h
 * both returning 0 on success (or call fmu_error and return non-zero). */
#ifndef INERTEST_FMU_COMMON_H
#define INERTEST_FMU_COMMON_H

#include <stddef.h>
#include "fmi2Functions.h"
#include "model_vars.h"

typedef enum { ST_INSTANTIATED, ST_INIT, ST_STEP, ST_TERMINATED, ST_ERROR } InstState;

typedef struct Instance {
    double r[NVARS];
    int iv[NVARS];
    double time;
    InstState state;
    const fmi2CallbackFunctions *cb;
    char name[128];
    int logging;
    void *s;        /* model-private state (model_state_size() bytes, zeroed at reset) */
} Instance;

#define FMU_PI 3.14159265358979323846

#define RV(name) (m->r[VR_##name])
#define IV(name) (m->iv[VR_##name])

size_t model_state_size(void);
int model_init(Instance *m);
int model_step(Instance *m, double t, double h);

void fmu_error(Instance *m, const char *fmt, ...);
void fmu_log(Instance *m, const char *fmt, ...);

#endif
