/* Environmental inputs of the floated gyro (textbook §3.5-§3.7 and the acoustic test):
 * magnetic field, acoustic pressure, shaker vibration (rectified drift, structural modes,
 * tracking-filter phasor) and a vibration dose after which passport shifts apply. Every input
 * and parameter defaults to 0 ("off"): then none of this contributes and the outputs are
 * bitwise those of the model without it. */
#ifndef GYRO_ENV_H
#define GYRO_ENV_H

#include "fmu_common.h"
#include "rng.h"

typedef struct {
    double dose;      /* integral of the mean-square acceleration, (m/s^2)^2 s */
    double re, im;    /* tracking-filter phasor of the rate at the drive frequency */
    double f;         /* drive frequency at the step end (0 without a sine or sweep) */
} EnvState;

/* whether any environmental input or damage is set (else the caller skips env_drift) */
int env_active(Instance *m, const EnvState *e);
/* mean extra drift over [t, t + h] (h = 0: at t, no state change); advances the dose */
double env_drift(Instance *m, EnvState *e, Rng *rng, double t, double h, int advance);
/* the gyro unpowered: only the vibration dose advances over [t, t + h] (no draws, no phasor) */
void env_dose_only(Instance *m, EnvState *e, double t, double h);

#endif
