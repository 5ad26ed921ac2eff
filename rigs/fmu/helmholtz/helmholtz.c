/* Three-axis Helmholtz coil set, 01-equipment.md §8.
 *
 * Per pair k: a first-order current loop I_k' = (I_cmd,k - I_k)/tau (H6; tau = 0: instant), the
 * field B_k = K_k (1 + e_k) I_k + B_amb,k in the coil frame (H1, H4; the coil frame is the lab
 * frame of the rig), and a current readback with white noise (H5). The rig rotates B into the
 * DUT's body axes. */
#include <math.h>
#include "fmu_common.h"
#include "rng.h"

typedef struct {
    Rng rng;
    double I[3];
} State;

size_t model_state_size(void) { return sizeof(State); }

static void outputs(Instance *m, State *s, double h) {
    const double cmd[3] = {RV(cmd_I_1), RV(cmd_I_2), RV(cmd_I_3)};
    const double K[3] = {RV(par_coil_constant_1) * (1.0 + RV(par_coil_constant_error_1)),
                         RV(par_coil_constant_2) * (1.0 + RV(par_coil_constant_error_2)),
                         RV(par_coil_constant_3) * (1.0 + RV(par_coil_constant_error_3))};
    const double amb[3] = {RV(par_B_amb_1), RV(par_B_amb_2), RV(par_B_amb_3)};
    double *tI[3] = {&RV(true_I_1), &RV(true_I_2), &RV(true_I_3)};
    double *mI[3] = {&RV(meas_I_1), &RV(meas_I_2), &RV(meas_I_3)};
    double *tB[3] = {&RV(true_B_1), &RV(true_B_2), &RV(true_B_3)};
    int settled = 1;
    for (int k = 0; k < 3; k++) {
        *tI[k] = s->I[k];
        *mI[k] = s->I[k] + (h > 0.0 ? rng_gauss(&s->rng, RV(par_I_noise)) : 0.0);
        *tB[k] = K[k] * s->I[k] + amb[k];
        if (fabs(s->I[k] - cmd[k]) > RV(par_settle_tol)) settled = 0;
    }
    IV(sts_field_settled) = settled;
}

int model_init(Instance *m) {
    State *s = (State *)m->s;
    VAR_TABLE_USED();
    rng_seed(&s->rng, (uint64_t)(uint32_t)IV(par_rng_seed));
    s->I[0] = RV(cmd_I_1);
    s->I[1] = RV(cmd_I_2);
    s->I[2] = RV(cmd_I_3);
    outputs(m, s, 0.0);
    return 0;
}

int model_step(Instance *m, double t, double h) {
    (void)t;
    State *s = (State *)m->s;
    const double cmd[3] = {RV(cmd_I_1), RV(cmd_I_2), RV(cmd_I_3)};
    double f = RV(par_tau) > 0.0 ? 1.0 - exp(-h / RV(par_tau)) : 1.0;
    for (int k = 0; k < 3; k++) s->I[k] += (cmd[k] - s->I[k]) * f;
    outputs(m, s, h);
    return 0;
}
