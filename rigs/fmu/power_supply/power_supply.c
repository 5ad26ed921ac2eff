/* Programmable DC supply of the DUT, 01-equipment.md §2.12.
 *
 * V = (V_cmd (1 + gain error) + offset) when on, 0 when off, reached through a first-order lag
 * tau (0: instant); readbacks of V (white noise) and of the load current V / R_load. */
#include <math.h>
#include "fmu_common.h"
#include "rng.h"

typedef struct {
    Rng rng;
    double V;
} State;

size_t model_state_size(void) { return sizeof(State); }

static double goal(Instance *m) {
    return IV(cmd_on) ? RV(cmd_V) * (1.0 + RV(par_V_gain_error)) + RV(par_V_offset) : 0.0;
}

static void outputs(Instance *m, State *s, double h) {
    RV(true_V) = s->V;
    RV(meas_V) = s->V + (h > 0.0 ? rng_gauss(&s->rng, RV(par_V_noise)) : 0.0);
    RV(meas_I) = RV(par_R_load) > 0.0 ? s->V / RV(par_R_load) : 0.0;
    IV(sts_settled) = fabs(s->V - goal(m)) <= RV(par_settle_tol);
}

int model_init(Instance *m) {
    State *s = (State *)m->s;
    VAR_TABLE_USED();
    rng_seed(&s->rng, (uint64_t)(uint32_t)IV(par_rng_seed));
    s->V = goal(m);
    outputs(m, s, 0.0);
    return 0;
}

int model_step(Instance *m, double t, double h) {
    (void)t;
    State *s = (State *)m->s;
    double f = RV(par_tau) > 0.0 ? 1.0 - exp(-h / RV(par_tau)) : 1.0;
    s->V += (goal(m) - s->V) * f;
    outputs(m, s, h);
    return 0;
}
