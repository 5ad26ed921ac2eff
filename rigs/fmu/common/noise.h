/* Discrete noise generators of 10-accelerometers.md §1.10, one channel each:
 * white (Allan N), bias instability as one Gauss-Markov process (Allan B at tau_B),
 * random walk (Allan K) and ramp (Allan R). Units follow the coefficients given. */
#ifndef INERTEST_NOISE_H
#define INERTEST_NOISE_H

#include "rng.h"

typedef struct {
    double N, B, tau_B, K, R;   /* coefficients */
    double gm, rw;              /* states */
} NoiseChan;

static inline void noise_init(NoiseChan *c, Rng *r, double N, double B, double tau_B,
                              double K, double R) {
    c->N = N; c->B = B; c->tau_B = tau_B; c->K = K; c->R = R;
    c->rw = 0.0;
    /* start the GM process in its stationary distribution */
    c->gm = (B != 0.0 && tau_B > 0.0) ? rng_gauss(r, 1.0760 * B) : 0.0;
}

/* one sample averaged over an interval dt ending at time t */
static inline double noise_sample(NoiseChan *c, Rng *r, double dt, double t) {
    double v = 0.0;
    if (dt <= 0.0) return c->gm + c->rw + c->R * t;
    if (c->N != 0.0) v += rng_gauss(r, c->N / sqrt(dt));
    if (c->B != 0.0 && c->tau_B > 0.0) {
        double tc = c->tau_B / 1.893, phi = exp(-dt / tc), sg = 1.0760 * c->B;
        c->gm = phi * c->gm + rng_gauss(r, sg * sqrt(1.0 - phi * phi));
    }
    if (c->K != 0.0) c->rw += rng_gauss(r, c->K * sqrt(dt));
    return v + c->gm + c->rw + c->R * t;
}

#endif
