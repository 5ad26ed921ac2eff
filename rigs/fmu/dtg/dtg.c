/* Dynamically tuned gyro, two-axis, in torque feedback (20-gyros A.3).
 *
 * Case axes: x and z sensitive, y spin (H). The rebalance loop nulls the rotor deflections;
 * in steady state M_z = H w_x and M_x = -H w_z, so each torquer current measures the rate
 * about its own sensitive axis plus the g-dependent drift (eq. 3.113, spec form):
 *   drift_j = d_j0 + d_jx f_x + d_jy f_y + d_jz f_z + d_jxy f_x f_y + d_jyz f_y f_z
 *           + d_jzx f_z f_x + d_jxx f_x^2 + d_jyy f_y^2 + d_jzz f_z^2,   j in {X, Z}.
 * The closed loop is modelled by its dominant first-order lag tau_loop (exact discretisation
 * over each step); indicated rate = S_TM i. Noise: the five Allan terms of noise_terms.h per
 * channel (allan_Q/N/B/K/R in rad/s units; B as the flicker bank over [allan_B_tau_min,
 * allan_B_tau_max], or one Gauss-Markov process at allan_tau_B when allan_B_tau_max is not above
 * 0), the exact step mean added to the output samples at the end of each communication step. */
#include <math.h>
#include "fmu_common.h"
#include "noise_terms.h"

typedef struct {
    Rng rng;
    NoiseTerms n[2];
    double r[2];      /* loop states: rebalanced rate, rad/s */
} State;

size_t model_state_size(void) { return sizeof(State); }

#define DRIFT(C) (RV(d##C##0) + RV(d##C##x) * f[0] + RV(d##C##y) * f[1] + RV(d##C##z) * f[2] \
    + RV(d##C##xy) * f[0] * f[1] + RV(d##C##yz) * f[1] * f[2] + RV(d##C##zx) * f[2] * f[0] \
    + RV(d##C##xx) * f[0] * f[0] + RV(d##C##yy) * f[1] * f[1] + RV(d##C##zz) * f[2] * f[2])

static void demand(Instance *m, double out[2]) {
    const double f[3] = {RV(f_x), RV(f_y), RV(f_z)};
    out[0] = RV(w_x) + DRIFT(X);
    out[1] = RV(w_z) + DRIFT(Z);
}

static void publish(Instance *m, const double rate[2]) {
    RV(rate_x) = rate[0];
    RV(rate_z) = rate[1];
    RV(i_x) = RV(S_TM_x) != 0.0 ? rate[0] / RV(S_TM_x) : 0.0;
    RV(i_z) = RV(S_TM_z) != 0.0 ? rate[1] / RV(S_TM_z) : 0.0;
}

int model_init(Instance *m) {
    State *s = (State *)m->s;
    VAR_TABLE_USED();
    if (RV(tau_loop) < 0.0) {
        fmu_error(m, "tau_loop = %g must not be negative", RV(tau_loop));
        return 1;
    }
    rng_seed(&s->rng, (uint64_t)(uint32_t)IV(rng_seed));
    const int bank = RV(allan_B_tau_max) > 0.0;
    for (int j = 0; j < 2; j++)
        nt_init(&s->n[j], &s->rng, RV(allan_Q), RV(allan_N), RV(allan_B),
                bank ? RV(allan_B_tau_min) : RV(allan_tau_B), bank ? RV(allan_B_tau_max) : 0.0,
                RV(allan_K), RV(allan_R));
    demand(m, s->r);  /* the loop starts settled on the initial inputs */
    publish(m, s->r);
    return 0;
}

int model_step(Instance *m, double t, double h) {
    State *s = (State *)m->s;
    m->time = t;
    double d[2], out[2];
    demand(m, d);
    const double a = RV(tau_loop) > 0.0 ? 1.0 - exp(-h / RV(tau_loop)) : 1.0;
    for (int j = 0; j < 2; j++) {
        s->r[j] += a * (d[j] - s->r[j]);
        out[j] = s->r[j] + nt_sample(&s->n[j], &s->rng, h, t + h);
    }
    publish(m, out);
    return 0;
}
